-- input: sidecar_center_too_many.csv
-- input: sidecar_center_too_many.csv.json
-- class: doe.load
-- expect: sidecar_center_too_many.csv.json
-- expect: "center" 9
doe.load("sidecar_center_too_many.csv")
