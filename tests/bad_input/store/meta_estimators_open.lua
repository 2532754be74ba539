-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE meta SET value = '{' WHERE key = 'estimators'"
-- class: campaign.open
-- expect: key 'estimators' is missing or malformed
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
