-- input: sidecar_levels_unsorted.csv
-- input: sidecar_levels_unsorted.csv.json
-- class: doe.load
-- expect: sidecar_levels_unsorted.csv.json
-- expect: "levels" must be finite numbers in increasing order
doe.load("sidecar_levels_unsorted.csv")
