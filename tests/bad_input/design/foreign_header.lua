-- input: foreign_header.csv
-- class: doe.load
-- expect: expected column 'run_order'
-- expect: Minitab's StdOrder
doe.load("foreign_header.csv")
