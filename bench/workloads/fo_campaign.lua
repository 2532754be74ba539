-- fo_campaign.lua — workload: TDT forced-oscillation runs as a campaign
-- runs them (simulate + tare + reduce + regression, integration and
-- specific-point methods), one thread.
-- unit: run
-- units: 20
-- target: 1 ms CPU per run (issue 20)
require("bench.workloads.common.fo_campaign")(20)
