-- input: semicolon_as_comma.csv
-- class: data.load
-- expect: the header has a single column
-- expect: seems separated by ';'
data.load("semicolon_as_comma.csv", { delimiter = "," })
