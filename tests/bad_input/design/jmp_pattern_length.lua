-- input: jmp_pattern_length.csv
-- class: doe.load
-- expect: jmp_pattern_length.csv:4:1: pattern '+-' has 2 characters for 1 factor
doe.load("jmp_pattern_length.csv")
