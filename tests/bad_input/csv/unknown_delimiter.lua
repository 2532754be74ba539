-- input: unknown_delimiter.csv
-- class: data.load
-- expect: delimiter
data.load("unknown_delimiter.csv", { delimiter = "|" })
