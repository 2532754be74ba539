-- class: design:save
-- expect: format
doe.full_factorial{ factors = { A = { 1, 2 } } }:save("x.csv", { format = "excel" })
