-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE inputs SET value = 'x' WHERE rowid = 2"
-- class: campaign.open
-- expect: table 'inputs', row 2, column 'value' holds text 'x' where a number is expected
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
