-- common/free_flight.lua — the free flight the free-flight workloads time
-- (free_flight.lua: the data set returned; free_flight_all.lua: every
-- channel then read): three sim.free_flight runs of a capsule, 10 s at
-- 1 kHz, rtol 1e-8 (the default). Returns a function that takes what to do
-- with each data set and prints the CPU per flight in the form
-- bench/run.sh reads.
return function(use)
  local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
    inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
  local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025, Cnb = 0.17, Cnr = -0.025 }
  local t0 = os.clock()
  for _ = 1, 3 do
    local ds = sim.free_flight { body = capsule, aero = truth,
      initial = { position = { 0, 0, -100 }, velocity = { 30, 0, 0 }, attitude = { 0, 5*deg, 0 }, rates = { 0, 0.1, 0 } },
      duration = 10*sec, sample_rate = 1000*Hz }
    use(ds)
  end
  print(string.format("cpu_ms_per_unit %.4f", 1e3 * (os.clock() - t0) / 3))
end
