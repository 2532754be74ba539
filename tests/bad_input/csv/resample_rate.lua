-- class: ds:resample
-- expect: rate in Hz
-- expect: must be a positive number
data.new{ t = { 0, 1 }, a = { 1, 2 } }:resample(0)
