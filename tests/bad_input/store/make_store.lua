-- make_store.lua — setup of the store cases: fo.sqlite with the 20 finished
-- runs of store_spec.lua (the WAL is checkpointed when the store closes).
local mc = require("store_spec")
local res = mc:run { store = "fo.sqlite", progress = false }
assert(res.finished == 20 and res.failed == 0, "the campaign of the store cases did not finish")
