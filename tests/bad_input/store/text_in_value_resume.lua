-- input: store_spec.lua
-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE params SET value = 'abc' WHERE rowid = 3"
-- class: mc:run
-- expect: table 'params', row 3, column 'value' holds text 'abc'
-- A damaged store resumed: refused before anything is written (the file stays as it was).
local res = require("store_spec"):run { store = "fo.sqlite", progress = false }
print("computed " .. res.computed .. ", resumed " .. res.resumed)   -- not reached
