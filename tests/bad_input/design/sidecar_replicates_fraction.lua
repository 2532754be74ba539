-- input: sidecar_replicates_fraction.csv
-- input: sidecar_replicates_fraction.csv.json
-- class: doe.load
-- expect: sidecar_replicates_fraction.csv.json
-- expect: "replicates": an integer from 1 to 1000000, got 1.5
doe.load("sidecar_replicates_fraction.csv")
