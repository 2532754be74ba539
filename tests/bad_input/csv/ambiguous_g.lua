-- input: ambiguous_g.csv
-- class: data.load
-- expect: channel 'az'
-- expect: 'g' is ambiguous
data.load("ambiguous_g.csv")
