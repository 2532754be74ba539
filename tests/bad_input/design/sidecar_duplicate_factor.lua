-- input: sidecar_duplicate_factor.csv
-- input: sidecar_duplicate_factor.csv.json
-- class: doe.load
-- expect: sidecar_duplicate_factor.csv.json
-- expect: factor 'A' appears twice
doe.load("sidecar_duplicate_factor.csv")
