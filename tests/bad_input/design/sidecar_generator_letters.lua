-- input: sidecar_generator_letters.csv
-- input: sidecar_generator_letters.csv.json
-- class: doe.load
-- expect: sidecar_generator_letters.csv.json
-- expect: generator 'Z=QQ'
doe.load("sidecar_generator_letters.csv")
