-- input: sidecar_generator_repeats.csv
-- input: sidecar_generator_repeats.csv.json
-- class: doe.load
-- expect: sidecar_generator_repeats.csv.json
-- expect: generator 'b1=AB' appears twice
doe.load("sidecar_generator_repeats.csv")
