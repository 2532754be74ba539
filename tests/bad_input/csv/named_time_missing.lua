-- input: named_time_missing.csv
-- class: data.load
-- expect: expected the time column 'Zeit' (option time)
data.load("named_time_missing.csv", { time = "Zeit" })
