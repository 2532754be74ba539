-- input: last_line_empty_cell.csv
-- class: data.load
-- expect: last_line_empty_cell.csv:3:3: empty cell for channel 'a'
-- read uninitialised heap past the file
data.load("last_line_empty_cell.csv")
