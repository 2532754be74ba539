-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE estimates SET estimator = 'bogus' WHERE run = 3"
-- class: campaign.open
-- expect: column 'estimator' holds text 'bogus' where one of the campaign's estimators
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
