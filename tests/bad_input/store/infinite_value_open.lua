-- setup: make_store.lua
-- setup: corrupt.sh sql 'UPDATE params SET value = 1e999 WHERE rowid = 4'
-- class: campaign.open
-- expect: column 'value' holds inf where a finite number is expected
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
