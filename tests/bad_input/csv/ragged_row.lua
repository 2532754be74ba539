-- input: ragged_row.csv
-- class: data.load
-- expect: ragged_row.csv:3:4: expected 3 fields as in the header, found 2
data.load("ragged_row.csv")
