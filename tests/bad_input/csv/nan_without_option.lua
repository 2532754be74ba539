-- input: nan_without_option.csv
-- class: data.load
-- expect: nan_without_option.csv:3:3
-- expect: 'NaN'
-- expect: missing = 
data.load("nan_without_option.csv")
