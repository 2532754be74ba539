-- input: interpolate_leading_nan.csv
-- class: data.load
-- expect: interpolate_leading_nan.csv:2:3
-- expect: no valid sample before
data.load("interpolate_leading_nan.csv", { missing = "interpolate" })
