-- input: two_time_columns.csv
-- class: data.load
-- expect: two_time_columns.csv:1:3: two time columns, 't' (column 1) and 'Time'
data.load("two_time_columns.csv")
