-- input: units_unknown.csv
-- class: doe.load
-- expect: factor 'temp'
-- expect: unknown unit 'blargs'
doe.load("units_unknown.csv", { units = { temp = "blargs" } })
