-- input: run_order_repeats.csv
-- class: doe.load
-- expect: run_order_repeats.csv:3:1: run_order 1 repeats line 2
doe.load("run_order_repeats.csv")
