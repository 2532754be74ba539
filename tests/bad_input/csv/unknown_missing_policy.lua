-- input: unknown_missing_policy.csv
-- class: data.load
-- expect: missing
data.load("unknown_missing_policy.csv", { missing = "keep" })
