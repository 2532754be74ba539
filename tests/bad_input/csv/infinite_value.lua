-- input: infinite_value.csv
-- class: data.load
-- expect: infinite_value.csv:2:3: expected a finite number for channel 'a', found '-inf'
data.load("infinite_value.csv")
