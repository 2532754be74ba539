-- input: sidecar_generator_empty.csv
-- input: sidecar_generator_empty.csv.json
-- class: doe.load
-- expect: sidecar_generator_empty.csv.json
-- expect: generator '='
doe.load("sidecar_generator_empty.csv")
