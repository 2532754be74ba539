-- input: sidecar_low_overflow.csv
-- input: sidecar_low_overflow.csv.json
-- class: doe.load
-- expect: sidecar_low_overflow.csv.json
-- expect: factor 'A': expected finite numbers
doe.load("sidecar_low_overflow.csv")
