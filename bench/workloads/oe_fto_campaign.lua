-- oe_fto_campaign.lua — workload: five default free-to-oscillate output-error fits as
-- a campaign runs them (wind-on record with its wind-off tare, spring and
-- friction free, the FTO tolerances), one thread; includes the simulation.
-- Five runs, so that what a campaign does once (opening Ipopt, the wind-off
-- tare release it reuses) weighs as in a campaign, not as in oe_fto.lua's
-- single run.
-- unit: run
-- units: 5
-- target: 50 ms CPU per fit (issue 20)
require("bench.workloads.common.oe_fto_campaign")(5)
