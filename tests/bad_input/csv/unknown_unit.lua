-- input: unknown_unit.csv
-- class: data.load
-- expect: unknown_unit.csv:1:7: channel 'x': unknown unit 'blargs'
data.load("unknown_unit.csv")
