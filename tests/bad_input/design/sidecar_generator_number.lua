-- input: sidecar_generator_number.csv
-- input: sidecar_generator_number.csv.json
-- class: doe.load
-- expect: sidecar_generator_number.csv.json
-- expect: generators[1]: expected a string
doe.load("sidecar_generator_number.csv")
