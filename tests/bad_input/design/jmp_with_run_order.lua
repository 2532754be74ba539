-- input: jmp_with_run_order.csv
-- class: doe.load
-- expect: a JMP table (with Pattern) has no order
doe.load("jmp_with_run_order.csv")
