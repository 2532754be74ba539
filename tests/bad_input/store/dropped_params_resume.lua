-- input: store_spec.lua
-- setup: make_store.lua
-- setup: corrupt.sh sql 'DROP TABLE params'
-- class: mc:run
-- expect: has no table 'params'
-- A damaged store resumed: refused before anything is written (the file stays as it was).
local res = require("store_spec"):run { store = "fo.sqlite", progress = false }
print("computed " .. res.computed .. ", resumed " .. res.resumed)   -- not reached
