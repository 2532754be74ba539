-- setup: make_store.lua
-- setup: corrupt.sh sql "UPDATE runs SET status = 'failed' WHERE run = 4"
-- class: campaign.open
-- expect: run 4 has status 'failed' in table 'runs' but its estimates say 'ok'
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
