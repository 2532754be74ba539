-- input: std_order_zero.csv
-- class: doe.load
-- expect: std_order_zero.csv:2:3: std_order 0
doe.load("std_order_zero.csv")
