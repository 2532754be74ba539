-- input: sidecar_blocks_huge.csv
-- input: sidecar_blocks_huge.csv.json
-- class: doe.load
-- expect: sidecar_blocks_huge.csv.json
-- expect: "blocks": an integer from 1 to 1000000, got 1e+300
doe.load("sidecar_blocks_huge.csv")
