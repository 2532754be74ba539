-- input: empty_cell_crlf.csv
-- class: data.load
-- expect: empty_cell_crlf.csv:2:3: empty cell for channel 'a'
data.load("empty_cell_crlf.csv")
