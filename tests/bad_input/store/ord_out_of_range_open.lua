-- setup: make_store.lua
-- setup: corrupt.sh sql 'UPDATE params SET ord = 40 WHERE run = 1 AND ord = 2'
-- class: campaign.open
-- expect: column 'ord' holds 40
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
