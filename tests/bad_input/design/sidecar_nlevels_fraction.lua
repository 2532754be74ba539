-- input: sidecar_nlevels_fraction.csv
-- input: sidecar_nlevels_fraction.csv.json
-- class: doe.load
-- expect: sidecar_nlevels_fraction.csv.json
-- expect: factor 'A': expected "nlevels": an integer from 2 to 64, got 2.5
doe.load("sidecar_nlevels_fraction.csv")
