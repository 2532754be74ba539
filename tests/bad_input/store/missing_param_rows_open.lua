-- setup: make_store.lua
-- setup: corrupt.sh sql 'DELETE FROM params WHERE run = 2 AND ord = 1'
-- class: campaign.open
-- expect: run 2, estimator 'regression' has nparams = 3 in table 'estimates' but 2 rows in table 'params'
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
