-- input: run_order_negative.csv
-- class: doe.load
-- expect: run_order_negative.csv:2:1: run_order -3: expected a positive integer
doe.load("run_order_negative.csv")
