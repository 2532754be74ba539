-- common/oe_fto_campaign.lua — the free-to-oscillate output-error campaign
-- the OE workloads time (oe_fto.lua: one run, oe_fto_campaign.lua: five):
-- default tdt_fto runs (wind-on record with its wind-off tare, spring and
-- friction free, the FTO tolerances) each with the default output-error
-- fit, one thread; includes the simulation. Returns a function of the run
-- count that runs the campaign and prints the CPU per run in the form
-- bench/run.sh reads.
return function(runs)
  local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
    inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
  local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
  local fto = facility.tdt_fto { velocity = 60*mps, release_alpha = 12*deg, duration = 6*sec, sample_rate = 1000*Hz }
  local mc = campaign.monte_carlo { facility = fto, body = capsule, aero = truth, runs = runs, seed = 2026,
    estimators = { output_error = sid.method.output_error {} } }
  local t0 = os.clock()
  local res = mc:run { threads = 1 }
  assert(#res.failures == 0)
  print(string.format("cpu_ms_per_unit %.4f", 1e3 * (os.clock() - t0) / runs))
end
