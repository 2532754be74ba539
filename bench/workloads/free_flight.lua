-- free_flight.lua — workload: sim.free_flight of a capsule, 10 s at 1 kHz,
-- rtol 1e-8 (the default), complete data set handed to Lua: until the data
-- set is returned (its channels other than t are computed when first read;
-- free_flight_all.lua reads them all).
-- unit: flight (10 s at 1 kHz)
-- units: 3
-- target: 1 ms CPU per flight = 10,000x real time (issue 20)
require("bench.workloads.common.free_flight")(function(ds) assert(#ds.t == 10001) end)
