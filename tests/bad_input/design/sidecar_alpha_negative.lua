-- input: sidecar_alpha_negative.csv
-- input: sidecar_alpha_negative.csv.json
-- class: doe.load
-- expect: sidecar_alpha_negative.csv.json
-- expect: "alpha": null or a positive number
doe.load("sidecar_alpha_negative.csv")
