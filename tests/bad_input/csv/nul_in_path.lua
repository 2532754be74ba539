-- class: data.load
-- expect: contains a NUL byte after 'run.csv'
data.load("run.csv\0.txt")
