-- input: nul_in_file.csv
-- class: data.load
-- expect: nul_in_file.csv:3:2: expected text, found a NUL byte
data.load("nul_in_file.csv")
