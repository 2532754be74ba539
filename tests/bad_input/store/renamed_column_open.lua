-- setup: make_store.lua
-- setup: corrupt.sh sql 'ALTER TABLE params RENAME COLUMN value TO val'
-- class: campaign.open
-- expect: table 'params' has no column 'value'
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
