-- input: factor_overflow.csv
-- class: doe.load
-- expect: factor_overflow.csv:2:9: expected a finite number
doe.load("factor_overflow.csv")
