-- vst_run.lua — workload: the Vertical Spin Tunnel facility's own run as
-- scripts/vst_free_flight.lua makes it (10 s at 100 Hz, the paper's pose,
-- default noise: cameras, probe with the fan tone, Dryden turbulence,
-- operator, release spreads), record handed to Lua.
-- unit: run (10 s at 100 Hz)
-- units: 2
-- target: 1 ms CPU per run = 10,000x real time (issue 20.2, "the same for the VST")
local capsule = model.body { name = "Stardust 8-in (VST)", diameter = 8 * inch, mass = 0.45 * kg,
                             inertia = { Ixx = 1.8e-3, Iyy = 1.2e-3, Izz = 1.3e-3 }, cg = { -0.29 * 8 * inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = 0.1, Cma = -0.003 / deg, Cmq = -0.125, CYb = 0.15,
                            Cnb = 0.003 / deg, Cnr = -0.125, Clp = -0.01 }
local vst = facility.vst { pose = "paper", duration = 10 * sec, sample_rate = 100 * Hz }
local t0 = os.clock()
for i = 0, 1 do
  local ds = vst:run { body = capsule, aero = truth, seed = 2026, run_index = i }
  assert(#ds > 0)
end
print(string.format("cpu_ms_per_unit %.4f", 1e3 * (os.clock() - t0) / 2))
