-- class: ds:resample
-- expect: would need
-- expect: limit
data.new{ t = { 0, 1e6 }, a = { 1, 2 } }:resample(1e6)
