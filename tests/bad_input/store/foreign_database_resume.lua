-- input: store_spec.lua
-- setup: make_store.lua
-- setup: corrupt.sh foreign
-- class: mc:run
-- expect: 'fo.sqlite' is not a dynstab campaign store: it is an SQLite database with tables 'customers'
-- expect: Refusing to read or write it
-- A damaged store resumed: refused before anything is written (the file stays as it was).
local res = require("store_spec"):run { store = "fo.sqlite", progress = false }
print("computed " .. res.computed .. ", resumed " .. res.resumed)   -- not reached
