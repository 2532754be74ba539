-- setup: corrupt.sh text
-- class: campaign.open
-- expect: file is not a database
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
