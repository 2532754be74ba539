-- setup: make_store.lua
-- setup: corrupt.sh sql 'UPDATE runs SET run = -3 WHERE run = 0'
-- class: campaign.open
-- expect: table 'runs', row -3, column 'run' holds -3 where a whole number from 0 to 19 is expected
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
