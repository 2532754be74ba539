-- input: decimal_comma.csv
-- class: data.load
-- expect: decimal_comma.csv:2:3
-- expect: '1,5'
-- expect: decimal comma
data.load("decimal_comma.csv")
