-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE runs SET status = 'maybe' WHERE run = 4"
-- class: campaign.open
-- expect: table 'runs', row 4, column 'status' holds text 'maybe' where 'ok' or 'failed' is expected
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
