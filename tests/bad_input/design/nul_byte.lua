-- input: nul_byte.csv
-- class: doe.load
-- expect: nul_byte.csv:4:8: expected text, found a NUL byte
-- issue 14.3: loading stopped at the NUL (2 of 4 rows)
doe.load("nul_byte.csv")
