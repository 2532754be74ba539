-- input: drop_everything.csv
-- class: data.load
-- expect: every row has a missing value
data.load("drop_everything.csv", { missing = "drop" })
