-- input: time_repeats.csv
-- class: data.load
-- expect: time_repeats.csv:3:1: expected the sample time to increase
data.load("time_repeats.csv")
