-- input: block_negative.csv
-- class: doe.load
-- expect: block_negative.csv:2:5: block -5: expected a positive integer
doe.load("block_negative.csv")
