-- input: sidecar_seed_text.csv
-- input: sidecar_seed_text.csv.json
-- class: doe.load
-- expect: sidecar_seed_text.csv.json
-- expect: "seed": a decimal integer below 2^64, got "12x"
doe.load("sidecar_seed_text.csv")
