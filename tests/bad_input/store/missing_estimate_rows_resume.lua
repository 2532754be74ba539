-- input: store_spec.lua
-- setup: make_store.lua
-- setup: corrupt.sh sql 'DELETE FROM estimates WHERE run = 5'
-- class: mc:run
-- expect: run 5 is in table 'runs' but table 'estimates' has no row for it
-- A damaged store resumed: refused before anything is written (the file stays as it was).
local res = require("store_spec"):run { store = "fo.sqlite", progress = false }
print("computed " .. res.computed .. ", resumed " .. res.resumed)   -- not reached
