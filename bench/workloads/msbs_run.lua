-- msbs_run.lua — workload: the magnetic suspension's own run as
-- scripts/msbs_yaw.lua makes it (30 m/s, 4 deg yaw release, 3 s at the
-- 1 kHz controller rate with its wind-off tare: two simulations; default
-- noise and the least-squares camera pose), record handed to Lua. The
-- facility (its field maps: survey and harmonic fit) is built once per
-- process, as a study builds it, so its cost (~0.16 G instructions) is
-- counted here once over the runs.
-- The target below is issue 20's 10,000x real time for the 3 s record. It
-- is not reachable by this physics at the 1 kHz controller rate: a run is
-- 2 x 3,001 ticks, so 0.3 ms (~2.2 M instructions) is ~370 instructions a
-- tick, less than a tick's noise draws or one rigid-body derivative; a tick
-- costs ~47,000 without the camera and ~37,000 more for the pose at 250
-- frames/s (docs/msbs.md §9, "The floor, and the target").
-- unit: run (3 s at 1 kHz with tare)
-- units: 2
-- target: 0.3 ms CPU per run = 10,000x real time (issue 20.2, "the same for the MSBS")
local capsule = model.body { name = "2-in capsule with its core", diameter = 2 * inch, mass = 0.1 * kg,
  inertia = { Ixx = 2.5e-5, Iyy = 2e-5, Izz = 2e-5 }, cg = { -0.015, 0, 0 } }
local truth = aero.linear { CA = 1.05, Cnb = 0.2, Cnr = -0.5 }
local ms = facility.msbs { velocity = 30 * mps, release_yaw = 4 * deg, duration = 3 * sec, tare = true }
local t0 = os.clock()
for i = 0, 1 do
  local ds = ms:run { body = capsule, aero = truth, seed = 2026, run_index = i }
  assert(#ds > 0)
end
print(string.format("cpu_ms_per_unit %.4f", 1e3 * (os.clock() - t0) / 2))
