-- oe_fto.lua — workload: the default free-to-oscillate output-error fit as
-- a campaign runs it (wind-on record with its wind-off tare, spring and
-- friction free, the FTO tolerances), one thread; includes the simulation.
-- unit: run
-- units: 1
-- target: 50 ms CPU per fit (issue 20)
require("bench.workloads.common.oe_fto_campaign")(1)
