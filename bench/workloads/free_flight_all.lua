-- free_flight_all.lua — workload: sim.free_flight of a capsule, 10 s at
-- 1 kHz, rtol 1e-8 (the default), then every channel read. The channels are
-- computed when first read (lazy channels), so free_flight.lua (the data set
-- returned, t read) does not pay for them; this is the complete data set's
-- cost as a script that uses all of it sees it.
-- unit: flight, all channels read
-- units: 3
-- target: 1 ms CPU per flight = 10,000x real time (issue 20)
require("bench.workloads.common.free_flight")(function(ds)
  local names = ds:channels()
  assert(#names == 34)
  for _, name in ipairs(names) do assert(#ds[name] == 10001 and ds[name][10001] == ds[name][10001]) end
end)
