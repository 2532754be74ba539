-- input: minitab_no_blocks.csv
-- class: doe.load
-- expect: expected column 'block'
doe.load("minitab_no_blocks.csv")
