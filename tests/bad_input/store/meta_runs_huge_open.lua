-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE meta SET value = '1e14' WHERE key = 'runs'"
-- class: campaign.open
-- expect: asks for 1e+14 runs
-- expect: max_runs
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
