-- input: sidecar_center_text.csv
-- input: sidecar_center_text.csv.json
-- class: doe.load
-- expect: sidecar_center_text.csv.json
-- expect: "center": an integer from 0 to 1000000, got a string
doe.load("sidecar_center_text.csv")
