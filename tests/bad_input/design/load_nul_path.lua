-- class: doe.load
-- expect: contains a NUL byte
doe.load("x.csv\0y")
