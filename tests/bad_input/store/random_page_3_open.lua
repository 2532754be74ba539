-- setup: make_store.lua
-- setup: make_damaged_page.lua 3
-- class: campaign.open
-- expect: fo.sqlite
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
