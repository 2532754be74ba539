-- class: data.load
-- expect: '.' is a directory, expected a CSV file
data.load(".")
