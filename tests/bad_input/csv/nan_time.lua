-- input: nan_time.csv
-- class: data.load
-- expect: nan_time.csv:3:1: expected a sample time
data.load("nan_time.csv", { missing = "drop" })
