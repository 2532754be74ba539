-- class: design:save
-- expect: contains a NUL byte
doe.full_factorial{ factors = { A = { 1, 2 } } }:save("x.csv\0y")
