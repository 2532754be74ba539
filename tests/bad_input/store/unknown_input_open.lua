-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE inputs SET field = 'bogus' WHERE rowid = 1"
-- class: campaign.open
-- expect: column 'field' holds text 'bogus' where one of the campaign's inputs
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
