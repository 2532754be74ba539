-- input: store_spec.lua
-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE meta SET value = 'many' WHERE key = 'runs'"
-- class: mc:run
-- expect: table 'meta', key 'runs' holds 'many'
-- A damaged store resumed: refused before anything is written (the file stays as it was).
local res = require("store_spec"):run { store = "fo.sqlite", progress = false }
print("computed " .. res.computed .. ", resumed " .. res.resumed)   -- not reached
