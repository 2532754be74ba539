-- input: no_time_column.csv
-- class: data.load
-- expect: no_time_column.csv:1:
-- expect: expected a time column
data.load("no_time_column.csv")
