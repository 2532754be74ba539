-- test_sid_free_flight.lua — sid.free_flight from Lua: a Table-1 record made
-- from sim.free_flight in the tunnel frame (gravity along +X, free stream
-- along -X), its reduction against the simulator's own coefficients, the
-- regression on the result (the contract's sid.regression(coeffs, "Cm ~ 1 +
-- alpha + qhat")), a data.save / data.load (format "vst") round trip giving
-- the same estimates, options, and error messages.
local check = require("check")

local capsule = model.body { name = "capsule 8-in", diameter = 8*inch, mass = 0.45*kg,
                             inertia = { Ixx = 1.8e-3, Iyy = 1.2e-3, Izz = 1.3e-3, Ixz = -2e-5 },
                             cg = { -0.29*8*inch, 0, 0.002 } }
local truth = aero.linear { CA = 1.05, CNa = -0.15, CYb = 0.15, Cm0 = 0.002, Cma = -0.003/deg, Cmq = -0.125,
                            Cnb = 0.003/deg, Cnr = -0.125, Clp = -0.01 }
local tunnel = air.tunnel { temperature = degF(68), pressure = 101325*Pa }
local V = math.sqrt(2 * capsule.mass * 9.80665 / (tunnel.density * capsule.area * 1.05))   -- drag = weight

local flight = sim.free_flight { body = capsule, aero = truth, air = tunnel,
                                 gravity_direction = { 1, 0, 0 }, wind = { -V, 0, 0 },
                                 initial = { attitude = { phi = 20*deg, theta = 10*deg, psi = 5*deg },
                                             rates = { 0.5, 0.3, 0 } },
                                 duration = 5, sample_rate = 400, method = "dop853", rtol = 1e-11, atol = 1e-13 }
check.eq(flight.meta.cg_x, capsule.cg[1], "sim.free_flight writes the CG")

-- Table 1 from the truth: C_bT of the 3-2-1 angles, then the 1-2-3 angles of it
local function table1(f)
  local n = #f
  local t, RX, RY, RZ, TX, TY, TZ, Vc, Q = {}, {}, {}, {}, {}, {}, {}, {}, {}
  local cg = capsule.cg
  for k = 1, n do
    local sf, cf = math.sin(f.phi[k]), math.cos(f.phi[k])
    local st, ct = math.sin(f.theta[k]), math.cos(f.theta[k])
    local sp, cp = math.sin(f.psi[k]), math.cos(f.psi[k])
    local C = { { ct * cp, ct * sp, -st },
                { sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct },
                { cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct } }
    t[k] = f.t[k]
    RY[k] = math.asin(C[3][1]) / deg
    RX[k] = math.atan(-C[3][2], C[3][3]) / deg
    RZ[k] = math.atan(-C[2][1], C[1][1]) / deg
    local pos = { f.x[k], f.y[k], f.z[k] }
    local out = { TX, TY, TZ }
    for i = 1, 3 do
      out[i][k] = (pos[i] - (C[1][i] * cg[1] + C[2][i] * cg[2] + C[3][i] * cg[3])) / ft
    end
    Vc[k] = V / ft
    Q[k] = tunnel:qbar(V) / psf
  end
  local meta = {}
  for k, v in pairs(f.meta) do meta[k] = v end
  return data.new { t = t, RX = RX, RY = RY, RZ = RZ, TX = TX, TY = TY, TZ = TZ, V = Vc, Q = Q,
                    units = { RX = "deg", RY = "deg", RZ = "deg", TX = "ft", TY = "ft", TZ = "ft", V = "ft/s", Q = "psf" },
                    meta = meta }
end
local rec = table1(flight)

local coeffs, info = sid.free_flight(rec, { trim = 0 })
check.eq(#coeffs, #rec, "full length")
check.eq(info.first, 1)
local auto, ainfo = sid.free_flight(rec)
local lowest = math.huge
for _, f in pairs(info.cutoff) do lowest = math.min(lowest, f) end
check.near(ainfo.trim, 1 / lowest, 1e-15, 0, "automatic trim: one period of the lowest cutoff")
check.eq(#auto, #rec - 2 * (ainfo.first - 1), "trimmed at both ends")
check.eq(ainfo.count, #auto)
check.eq(sid.free_flight(rec, { trim = "auto" }).t[1], auto.t[1], "trim = 'auto' is the default")
for _, c in ipairs { "RX", "RY", "RZ", "TX", "TY", "TZ" } do
  check.ok(info.cutoff[c] > 20, "Wiener cutoff of " .. c .. " reported: " .. info.cutoff[c])
end
-- cutoff = "highest": every channel at the highest of the six Wiener
-- cutoffs, which equals giving that frequency by hand
local highest = 0
for _, f in pairs(info.cutoff) do highest = math.max(highest, f) end
local hi, hinfo = sid.free_flight(rec, { trim = 0, cutoff = "highest" })
local byhand = sid.free_flight(rec, { trim = 0, cutoff = highest })
for _, c in ipairs { "RX", "RY", "RZ", "TX", "TY", "TZ" } do
  check.eq(hinfo.cutoff[c], highest, "cutoff 'highest' for " .. c)
end
for _, c in ipairs { "Cm", "q", "alpha" } do
  local same = true
  for k = 1, #hi do same = same and hi[c][k] == byhand[c][k] end
  check.ok(same, "cutoff 'highest' is the highest Wiener cutoff given by hand: " .. c)
end
check.ok(highest > lowest, "the six cutoffs differ, so 'highest' changes something")
check.eq(coeffs:unit("q_dot"), "rad/s^2")
check.eq(coeffs:unit("RX_ddot"), "rad/s^2")
check.eq(coeffs:unit("M"), "N m")
check.eq(coeffs.meta.reduction, "free_flight")
check.near(coeffs.truth.Cmq, -0.125, 0, 0)

-- the interior (0.5 s from each end) against the simulator's coefficients:
-- at 400 Hz the noise-free chain is good to ~2e-8 (tests/c/test_free_flight_reduce.c)
local n, m = #rec, 201
for _, c in ipairs { "CX", "CY", "CZ", "Cl", "Cm", "Cn", "alpha", "beta", "p", "q", "r" } do
  local worst = 0
  for k = m, n - m do worst = math.max(worst, math.abs(coeffs[c][k] - flight[c][k])) end
  check.ok(worst < 1e-6, c .. " matches the simulator: " .. worst)
end

-- regression on the trimmed histories
local trimmed = sid.free_flight(rec, { trim = 0.5*sec })
check.eq(#trimmed, n - 2 * 200, "trim drops 0.5 s at each end")
local fit = sid.regression(trimmed, "Cm ~ 1 + alpha + qhat")
check.near(fit.Cmq.value, -0.125, 1e-6, 0, "Cmq")
check.near(fit.Cma.value, -0.003 / deg, 1e-6, 0, "Cma")
check.near(fit.Cm0.value, 0.002, 1e-6, 0, "Cm0")
local fitn = sid.regression(trimmed, "Cn ~ 1 + beta + rhat")
check.near(fitn.Cnr.value, -0.125, 1e-6, 0, "Cnr")
check.near(fitn.Cnb.value, 0.003 / deg, 1e-6, 0, "Cnb")

-- stepwise regression on a record with camera-like pose noise (0.1 deg,
-- 0.5 mm): from a pool with spurious terms it keeps alpha and qhat
local seed = 4242
local function gauss()  -- a small LCG + Box-Muller: reproducible test noise
  seed = (seed * 1103515245 + 12345) % 2147483648
  local u1 = (seed + 1) / 2147483649
  seed = (seed * 1103515245 + 12345) % 2147483648
  local u2 = (seed + 1) / 2147483649
  return math.sqrt(-2 * math.log(u1)) * math.cos(2 * math.pi * u2)
end
local noisy = rec:copy()
for _, c in ipairs { "RX", "RY", "RZ", "TX", "TY", "TZ" } do
  local sd = c:sub(1, 1) == "R" and 0.1 or 0.5e-3 / ft
  local ch = noisy[c]
  for k = 1, #noisy do ch[k] = ch[k] + sd * gauss() end
end
local nc = sid.free_flight(noisy)
local sw = sid.stepwise(nc, "Cm ~ 1 + alpha + qhat + beta + I(alpha^2) + phat", { quiet = true })
check.ok(sw.Cma and sw.Cmq, "stepwise keeps alpha and qhat: " .. sw.model)
print("stepwise selected: " .. sw.model)
check.near(sw.Cmq.value, -0.125, 0.05, 0, "Cmq from the noisy record")

-- save / load as a VST CSV (engineering units converted to SI on loading)
local path = "vst_record.csv"
rec:save(path)
local back = data.load(path, { format = "vst" })
check.eq(back:unit("RX"), "rad", "loaded in SI")
local t2 = sid.free_flight(back, { trim = 0.5*sec })
local fit2 = sid.regression(t2, "Cm ~ 1 + alpha + qhat")
for _, p in ipairs { "Cm0", "Cma", "Cmq" } do
  check.near(fit2[p].value, fit[p].value, 1e-12, 0, p .. " the same from the file")
end
os.remove(path)

-- options: measured q̄ (the paper's) differs by (V_a/V)², a hand cutoff, body overrides
local meas = sid.free_flight(rec, { qbar = "measured", trim = 0 })
local k = 1000
check.near(meas.qbar[k], tunnel:qbar(V), 1e-12, 0, "qbar = measured Q")
check.near(coeffs.qbar[k], tunnel:qbar(V) * (coeffs.V[k] / V)^2, 1e-12, 0, "qbar scaled to the model's airspeed")
local _, info3 = sid.free_flight(rec, { cutoff = { RX = 5*Hz } })
check.near(info3.cutoff.RX, 5, 1e-12, 0, "hand cutoff")
check.ok(info3.cutoff.RY > 20, "the others chosen")
local heavy = sid.free_flight(rec, { mass = 0.9*kg, trim = 0 })
check.near(heavy.X[k], 2 * coeffs.X[k], 1e-12, 0, "mass override scales the force")
local _, info4 = sid.free_flight(rec, { cg = { 0, 0, 0 } })
check.eq(info4.cg[1], 0, "cg override")

-- 6DOF output error on the first 2 s of the noise-free record: the truth
-- (tests/c/test_oe_free_flight.c has the full checks)
local short = rec:slice(0, 2)
local names = { "CA", "CNa", "CYb", "Clp", "Cm0", "Cma", "Cmq", "Cnb", "Cnr",
                "x0", "y0", "z0", "u0", "v0", "w0", "RX0", "RY0", "RZ0", "p0", "q0", "r0" }
local oe = sid.output_error(short, { model = "free_flight", estimate = names, rtol = 1e-10, atol = 1e-12 })
check.ok(oe.converged, "output error converged")
check.near(oe.Cmq.value, -0.125, 1e-6, 0, "output error Cmq")
check.near(oe.Cma.value, -0.003 / deg, 1e-6, 0, "output error Cma")
check.raises(function() sid.output_error(short, { model = "msbs" }) end, "sid.output_error", "free_flight")

-- errors
check.raises(function() sid.free_flight(rec, { cutof = 1 }) end, "sid.free_flight", "cutoff")
check.raises(function() sid.free_flight(rec, { qbar = "wrong" }) end, "sid.free_flight", "qbar")
check.raises(function() sid.free_flight(rec, { cutoff = "lowest" }) end, "sid.free_flight", "highest")
check.raises(function() sid.free_flight(rec, { cg = { 1, 2 } }) end, "sid.free_flight", "cg")
check.raises(function() sid.free_flight(rec, { trim = 3*sec }) end, "sid.free_flight", "trim")
check.raises(function() sid.free_flight(rec, { trim = "some" }) end, "sid.free_flight", "auto")
check.raises(function() sid.free_flight(flight) end, "sid.free_flight", "RX")
local nomass = data.new { t = rec.t:totable(), RX = rec.RX:totable(), RY = rec.RY:totable(), RZ = rec.RZ:totable(),
                          TX = rec.TX:totable(), TY = rec.TY:totable(), TZ = rec.TZ:totable(), V = rec.V:totable(),
                          Q = rec.Q:totable(),
                          units = { RX = "deg", RY = "deg", RZ = "deg", TX = "ft", TY = "ft", TZ = "ft", V = "ft/s", Q = "psf" } }
check.raises(function() sid.free_flight(nomass) end, "sid.free_flight", "mass")
check.done()
