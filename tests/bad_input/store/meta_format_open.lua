-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE meta SET value = '7' WHERE key = 'format'"
-- class: campaign.open
-- expect: key 'format' holds '7'; this dynstab reads store format 1
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
