-- input: pt_type_99.csv
-- class: doe.load
-- expect: pt_type_99.csv:2:7: pt_type 99: expected -1 (axial)
doe.load("pt_type_99.csv")
