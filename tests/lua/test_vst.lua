-- test_vst.lua — facility.vst from Lua: the dsl.md contract (fields,
-- noise by name, :with, printing), a run's Table-1 channels with units and
-- the truth beside them, noise.none() giving the truth back through the
-- cameras, the "vst" CSV round trip (same channels, units and values; SI on
-- request), the free-flight reduction reading the record, and errors.
local check = require("check")

local capsule = model.body { name = "capsule 8-in", diameter = 8*inch, mass = 0.45*kg,
                             inertia = { Ixx = 1.8e-3, Iyy = 1.2e-3, Izz = 1.3e-3, Ixz = -2e-5 },
                             cg = { -0.29*8*inch, 0, 0.002 } }
local truth = aero.linear { CA = 1.05, CNa = 0.1, CYb = 0.15, Cm0 = 0.002, Cma = -0.003/deg, Cmq = -0.125,
                            Cnb = 0.003/deg, Cnr = -0.125, Clp = -0.01 }

-- the contract of dsl.md
local vst = facility.vst {
  velocity = 14*mps, pose = "least_squares", duration = 3*sec, sample_rate = 100*Hz,
  noise = noise.set { camera = noise.white { px = 0.2 }, q = noise.white { fraction_of_full_scale = 0.0005 },
                      fan_tone = noise.tone { blades = 4, amplitude = 0.01 },
                      turbulence = noise.dryden { intensity = 0.007, length_scale = 1.5 },
                      operator = noise.white { sigma = 0.05 }, release = noise.white { sigma = 1 } },
}
check.eq(vst.name, "vst", "name")
check.eq(vst.pose, "least_squares", "option field")
check.near(vst.velocity, 14, 1e-15, 0, "velocity (SI)")
check.ok(tostring(vst):find("operator.delay", 1, true), "printing lists the fields")
check.ok(vst.noise.camera ~= nil, "noise by name")

local ds = vst:run { body = capsule, aero = truth, seed = 3 }
for _, c in ipairs { "t", "RX", "RY", "RZ", "TX", "TY", "TZ", "RPM", "V", "Q", "T", "Tdew", "Pa",
                     "x", "y", "z", "phi", "theta", "psi", "p", "q", "r", "u", "v", "w",
                     "alpha", "beta", "qbar", "CX", "CY", "CZ", "Cl", "Cm", "Cn", "V_true" } do
  check.ok(ds[c] ~= nil, "channel " .. c)
end
check.eq(ds:unit("RX"), "deg", "RX in deg")
check.eq(ds:unit("TX"), "ft", "TX in ft")
check.eq(ds:unit("V"), "ft/s", "V in ft/s")
check.eq(ds:unit("Q"), "psf", "Q in psf")
check.eq(ds:unit("Tdew"), "degF", "Tdew in degF")
check.eq(ds.meta.facility, "vst", "facility")
check.near(ds.truth.Cmq, -0.125, 0, 0, "ds.truth")
check.eq(ds.meta.pose, "least_squares", "pose method recorded")
check.near(ds.meta.release_speed, 14, 1e-15, 0, "release speed")
check.ok(ds.sd_RX ~= nil, "least squares: the propagated standard deviations")

-- noise.none(): the cameras give the truth back (the 1-2-3 angles of the 3-2-1 truth)
local exact = vst:with { noise = noise.none(), pose = "paper" }:run { body = capsule, aero = truth, seed = 3 }
local worst = 0
for k = 1, #exact, 7 do
  local sf, cf = math.sin(exact.phi[k]), math.cos(exact.phi[k])
  local st, ct = math.sin(exact.theta[k]), math.cos(exact.theta[k])
  local sp, cp = math.sin(exact.psi[k]), math.cos(exact.psi[k])
  -- C_bT rows of R1(φ) R2(θ) R3(ψ); RY = asin(C[3][1]), RX = atan2(-C[3][2], C[3][3])
  local c31, c32, c33 = cf*st*cp + sf*sp, cf*st*sp - sf*cp, cf*ct
  worst = math.max(worst, math.abs(math.deg(math.asin(c31)) - exact.RY[k]),
                   math.abs(math.deg(math.atan(-c32, c33)) - exact.RX[k]))
end
check.ok(worst < 1e-6, "noise off: RX, RY from the cameras equal the truth (" .. worst .. " deg)")
check.near(exact.V[1] * 0.3048, 14, 1e-12, 0, "noise off: V is the tunnel speed")

-- the Table-1 CSV: same channels, units, values; SI on request
local path = "vst_run3.csv"
ds:save(path, { format = "vst" })
local back = data.load(path, { format = "vst", convert = false })
check.eq(#back, #ds, "samples")
check.eq(#back:channels(), #ds:channels(), "channels")
for _, c in ipairs(ds:channels()) do
  check.eq(back:unit(c), ds:unit(c), "unit of " .. c)
  local same = true
  for k = 1, #ds do same = same and back[c][k] == ds[c][k] end
  check.ok(same, "values of " .. c)
end
check.eq(back:channels()[2], "RX", "Table-1 order")
local si = data.load(path, { format = "vst" })
check.eq(si:unit("RX"), "rad", "converted to SI by default")
check.near(si.RX[5], math.rad(ds.RX[5]), 1e-15, 0, "deg -> rad")
os.remove(path)
check.raises(function() data.new { t = { 0, 1 }, x = { 1, 2 } }:save(path, { format = "vst" }) end,
             "not a VST record", "RX")

-- the free-flight reduction reads the record as it is
local coeffs = sid.free_flight(exact, { trim = 0.3*sec })
check.ok(#coeffs > 0 and coeffs.Cm ~= nil, "sid.free_flight reduces a facility.vst record")

-- errors name the field
check.raises(function() facility.vst { pose = "kabsch" } end, "facility.vst", "pose")
check.raises(function() facility.vst { velocity = 40*mps } end, "velocity")
check.raises(function() facility.vst { operator = { gain = -1 } } end, "operator.gain")
check.raises(function() facility.vst { noise = noise.set { balance = noise.white { sigma = 1 } } } end, "balance")
check.raises(function() facility.vst { dots = { { pos = { 0, 0, 0 }, normal = { 0, 0, 0 } } } } end, "dots[1]", "normal")
check.raises(function() facility.vst { dots = { { pos = { 0, 0 }, normal = { 1, 0, 0 } } } } end, "dots[1]", "pos")
-- three collinear nose dots: no roll
check.raises(function()
  facility.vst { dots = { { pos = { 0, 0, 0 }, normal = { 1, 0, 0 } }, { pos = { 0, 0.01, 0 }, normal = { 1, 0, 0 } },
                          { pos = { 0, 0.02, 0 }, normal = { 1, 0, 0 } } } }
end, "collinear")
check.raises(function() vst:run { body = capsule } end, "aero")

check.done()
