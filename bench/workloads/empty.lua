-- empty.lua — the start-up and model set-up every workload shares; its
-- instruction count is subtracted from the others'.
-- unit: start-up
-- units: 1
local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
print(string.format("cpu_ms_per_unit %.4f", 1e3 * os.clock()))
