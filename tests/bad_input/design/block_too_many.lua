-- input: block_too_many.csv
-- class: doe.load
-- expect: block 9: a 2-run design has at most 2 blocks
doe.load("block_too_many.csv")
