-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE params SET value = 'abc' WHERE rowid = 3"
-- class: campaign.open
-- expect: table 'params', row 3, column 'value' holds text 'abc' where a number is expected
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
