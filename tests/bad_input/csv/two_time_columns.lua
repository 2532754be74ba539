-- input: two_time_columns.csv
-- class: data.load
-- expect: two_time_columns.csv:1:6: two time columns, 'Time' (column 1) and 'TIME'
data.load("two_time_columns.csv")
