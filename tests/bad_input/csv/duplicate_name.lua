-- input: duplicate_name.csv
-- class: data.load
-- expect: duplicate_name.csv:1:7: duplicate channel name 'a' (also column 2
data.load("duplicate_name.csv")
