-- input: run_order_zero.csv
-- class: doe.load
-- expect: run_order_zero.csv:2:1: run_order 0: expected a positive integer
doe.load("run_order_zero.csv")
