-- input: empty_cell.csv
-- class: data.load
-- expect: empty_cell.csv:2:3: empty cell for channel 'a'
-- issue 14.2: the empty cell was filled from the next line
data.load("empty_cell.csv")
