-- input: sidecar_center_huge.csv
-- input: sidecar_center_huge.csv.json
-- class: doe.load
-- expect: sidecar_center_huge.csv.json
-- expect: "center": an integer from 0 to 1000000, got 1e+19
doe.load("sidecar_center_huge.csv")
