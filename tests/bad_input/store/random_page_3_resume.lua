-- input: store_spec.lua
-- setup: make_store.lua
-- setup: make_damaged_page.lua 3
-- class: mc:run
-- expect: fo.sqlite
-- A damaged store resumed: refused before anything is written (the file stays as it was).
local res = require("store_spec"):run { store = "fo.sqlite", progress = false }
print("computed " .. res.computed .. ", resumed " .. res.resumed)   -- not reached
