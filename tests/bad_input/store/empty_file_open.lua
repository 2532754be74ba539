-- setup: corrupt.sh empty
-- class: campaign.open
-- expect: is not a dynstab campaign store (it is an SQLite database with no tables)
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
