-- input: utf16.csv
-- class: data.load
-- expect: utf16.csv:1:1
-- expect: UTF-16
data.load("utf16.csv")
