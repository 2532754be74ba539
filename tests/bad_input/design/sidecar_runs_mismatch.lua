-- input: sidecar_runs_mismatch.csv
-- input: sidecar_runs_mismatch.csv.json
-- class: doe.load
-- expect: sidecar_runs_mismatch.csv.json
-- expect: "runs": 7, the table
doe.load("sidecar_runs_mismatch.csv")
