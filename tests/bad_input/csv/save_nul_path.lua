-- class: ds:save
-- expect: contains a NUL byte
data.new{ t = { 0, 1 }, a = { 1, 2 } }:save("out.csv\0x")
