-- input: header_is_numbers.csv
-- class: data.load
-- expect: header_is_numbers.csv:1:1: expected a header line of channel names
data.load("header_is_numbers.csv")
