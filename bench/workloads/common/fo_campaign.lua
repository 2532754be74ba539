-- common/fo_campaign.lua — the forced-oscillation campaign the FO workloads
-- time (fo_campaign.lua: 20 runs, fo_paper.lua: the paper's 250): default
-- tdt_fo motion runs (simulate + tare + reduce) with the three estimators
-- (regression, integration, specific point) on one thread. Returns a
-- function of the run count that runs the campaign and prints the CPU per
-- run in the form bench/run.sh reads.
return function(runs)
  local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
    inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
  local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
  local fo = facility.tdt_fo { mode = "motion", velocity = 60*mps, mean_alpha = 4*deg, amplitude = 10*deg,
                               frequency = 2*Hz, cycles = 8, sample_rate = 1000*Hz }
  local mc = campaign.monte_carlo { facility = fo, body = capsule, aero = truth, runs = runs, seed = 2026,
    estimators = { regression = sid.method.regression("Cm ~ 1 + alpha + qhat"),
                   integration = sid.method.integration(), specific_point = sid.method.specific_point() } }
  local t0 = os.clock()
  local res = mc:run { threads = 1, progress = false }
  assert(#res.failures == 0)
  print(string.format("cpu_ms_per_unit %.4f", 1e3 * (os.clock() - t0) / runs))
end
