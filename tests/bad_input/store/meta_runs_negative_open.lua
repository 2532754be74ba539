-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE meta SET value = '-1' WHERE key = 'runs'"
-- class: campaign.open
-- expect: key 'runs' holds '-1' where a whole number >= 1 is expected
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
