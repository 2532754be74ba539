-- input: sidecar_seed_negative.csv
-- input: sidecar_seed_negative.csv.json
-- class: doe.load
-- expect: sidecar_seed_negative.csv.json
-- expect: "seed": an integer from 0 to 2^53
doe.load("sidecar_seed_negative.csv")
