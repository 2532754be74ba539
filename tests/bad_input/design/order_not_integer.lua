-- input: order_not_integer.csv
-- class: doe.load
-- expect: order_not_integer.csv:2:1: expected an integer in column 'run_order'
doe.load("order_not_integer.csv")
