-- setup: corrupt.sh foreign
-- class: campaign.open
-- expect: 'fo.sqlite' is not a dynstab campaign store: it is an SQLite database with tables 'customers'
-- A damaged store read by campaign.open: an error naming what is wrong, never "0 runs".
local res = campaign.open("fo.sqlite")
print("read " .. res.finished .. " runs")   -- not reached
