-- input: unit_unclosed.csv
-- class: data.load
-- expect: unit_unclosed.csv:1:5: expected ']' to close the unit of channel 't'
data.load("unit_unclosed.csv")
