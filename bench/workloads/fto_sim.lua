-- fto_sim.lua — workload: the TDT free-to-oscillate facility's own run
-- (wind-on release and wind-off tare integrated, filtered, sampled and
-- corrupted; default 6 s at 1 kHz, default bearing and noise), as a
-- campaign's output-error run makes it before fitting it.
-- unit: run
-- units: 5
-- target: 30e6 instructions per run (issue 20.1: the 250-run FTO output-error campaign under 10 s on 2 cores)
local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
local fto = facility.tdt_fto { velocity = 60*mps, release_alpha = 12*deg, duration = 6*sec, sample_rate = 1000*Hz }
local t0 = os.clock()
for i = 1, 5 do
  local ds = fto:run { body = capsule, aero = truth, seed = 2026, run_index = i - 1 }
  assert(#ds.t == 6001)
end
print(string.format("cpu_ms_per_unit %.4f", 1e3 * (os.clock() - t0) / 5))
