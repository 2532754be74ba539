-- setup: make_store.lua
-- setup: corrupt.sh sql 'UPDATE estimates SET nparams = 100000 WHERE run = 1'
-- class: campaign.open
-- expect: column 'nparams' holds 100000 where a whole number from 0 to
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
