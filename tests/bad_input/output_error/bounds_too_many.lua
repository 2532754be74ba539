-- class: sid.method.output_error
-- expect: too many parameters named (at most 96)
-- Each { lo, hi } pair is read into a buffer before its parameter's setting
-- is made; the 97th setting fails while the pair is held.
local bounds = {}
for i = 1, 97 do bounds["p" .. i] = { 0, 1 } end
sid.method.output_error { bounds = bounds }
