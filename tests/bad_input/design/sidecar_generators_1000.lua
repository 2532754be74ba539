-- input: sidecar_generators_1000.csv
-- input: sidecar_generators_1000.csv.json
-- class: doe.load
-- expect: sidecar_generators_1000.csv.json
-- expect: 1000 generators (at most 64
doe.load("sidecar_generators_1000.csv")
