-- input: sidecar_type_unknown.csv
-- input: sidecar_type_unknown.csv.json
-- class: doe.load
-- expect: sidecar_type_unknown.csv.json
-- expect: unknown design type 'magic'
doe.load("sidecar_type_unknown.csv")
