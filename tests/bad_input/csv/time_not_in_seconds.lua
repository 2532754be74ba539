-- input: time_not_in_seconds.csv
-- class: data.load
-- expect: the time column 't' has unit 'deg'
data.load("time_not_in_seconds.csv")
