-- setup: make_store.lua
-- setup: corrupt.sh root params
-- class: campaign.open
-- expect: is damaged
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
