-- setup: make_store.lua
-- setup: corrupt.sh sql 'DELETE FROM estimates WHERE run = 5'
-- class: campaign.open
-- expect: run 5 is in table 'runs' but table 'estimates' has no row for it
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
