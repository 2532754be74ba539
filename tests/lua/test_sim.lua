-- test_sim.lua — sim.free_flight and air from Lua: channels and metadata,
-- gravity off / no aerodynamics (exact ballistic and torque-free answers),
-- turbulence reproducible and independent of the solver tolerance,
-- the test volume event, and the error messages.
local check = require("check")

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
                             inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025,
                            Cnb = 0.17, Cnr = -0.025, Clp = -0.005 }
local tunnel = air.tunnel { temperature = degF(70), pressure = 101325*Pa, dewpoint = degF(50) }

-- air objects
check.near(tunnel.temperature, 294.261, 1e-5)
check.ok(tunnel.density < air.tunnel{ temperature = degF(70) }.density, "moist air is lighter")
check.near(tunnel:qbar(20), 0.5 * tunnel.density * 400, 1e-12)
check.near(tunnel:mach(tunnel.speed_of_sound), 1, 1e-12)
check.near(tunnel:reynolds(20, 0.2), tunnel.density * 20 * 0.2 / tunnel.viscosity, 1e-12)
check.eq(air.tunnel{ gas = "r134a" }.gas, "r134a")
check.near(air.tunnel{ gas = "r134a", temperature = 298.15 }.gamma, 1.12, 1e-12)
check.near(air.standard(11000).temperature, 216.774, 1e-5)
check.raises(function() air.standard(40000) end, "air.standard", "32 km")
check.raises(function() air.tunnel{ gas = "helium" } end, "air.tunnel", "gas")
check.raises(function() air.tunnel{ temperature = degF(50), dewpoint = degF(70) } end, "supersaturated")

-- a flight with aerodynamics
local ds = sim.free_flight { body = capsule, aero = truth, air = tunnel,
                             initial = { velocity = { 20, 0, 0 }, attitude = { phi = 0, theta = 10*deg, psi = 0 },
                                         rates = { 0, 0.5, 0 } },
                             duration = 2, sample_rate = 500 }
for _, name in ipairs { "t", "x", "y", "z", "u", "v", "w", "phi", "theta", "psi", "p", "q", "r",
                        "alpha", "beta", "V", "qbar", "X", "Y", "Z", "L", "M", "N", "Cm", "alpha_dot" } do
  check.ok(ds[name] ~= nil, "channel " .. name)
end
check.eq(#ds.p, 1001)
check.near(ds.t[#ds.t], 2, 1e-12)
check.eq(ds.truth.Cmq, -0.025)
check.eq(ds.meta.facility, "free_flight")
check.near(ds.theta[1], 10*deg, 1e-12)
-- the aerodynamic pitching moment channel is q̄ S c̄ Cm (gravity acts at the CG)
local k = 400
check.near(ds.M[k], ds.qbar[k] * capsule.area * capsule.diameter * ds.Cm[k], 1e-9, 1e-12)
-- qbar = ½ ρ V²
check.near(ds.qbar[k], 0.5 * tunnel.density * ds.V[k]^2, 1e-12)

-- no aerodynamics, no gravity: straight line, torque-free spin
local free = sim.free_flight { body = capsule, gravity = 0,
                               initial = { position = { 1, 2, 3 }, velocity = 5, rates = { 1, 0, 0 } },
                               duration = 1, sample_rate = 100 }
check.near(free.x[#free.x], 6, 1e-9)
check.near(free.z[#free.z], 3, 0, 1e-9)
check.near(free.phi[#free.phi], 1, 1e-8)
-- gravity only: z = g t²/2
local drop = sim.free_flight { body = capsule, initial = { velocity = 0 }, duration = 1, sample_rate = 10 }
check.near(drop.z[#drop.z], 9.80665 / 2, 1e-8)
check.near(drop.Z[1], 0.953 * 9.80665, 1e-12)

-- turbulence: same seed, same answer; different seed, different; the gusts
-- are generated before integration, so the tolerance does not change them
local function gusty(seed, rtol)
  return sim.free_flight { body = capsule, aero = truth, air = tunnel, seed = seed, rtol = rtol,
                           turbulence = { intensity = 0.01, length_scale = 0.5*meter },
                           initial = { velocity = 20 }, duration = 1, sample_rate = 200 }
end
local g1, g2, g3, g4 = gusty(5, 1e-8), gusty(5, 1e-8), gusty(6, 1e-8), gusty(5, 1e-11)
local same, differs, gust_same, max_dq = true, false, true, 0
for i = 1, #g1.q do
  same = same and g1.q[i] == g2.q[i]
  differs = differs or g1.wg[i] ~= g3.wg[i]
  gust_same = gust_same and g1.wg[i] == g4.wg[i] and g1.ug[i] == g4.ug[i]
  max_dq = math.max(max_dq, math.abs(g1.q[i] - g4.q[i]))
end
check.ok(same, "same seed gives identical output")
check.ok(differs, "another seed gives other gusts")
check.ok(gust_same, "gusts do not depend on the solver tolerance")
-- the response differs only by integration error (rtol 1e-8 against 1e-11)
local qmax = 0
for i = 1, #g1.q do qmax = math.max(qmax, math.abs(g4.q[i])) end
check.ok(max_dq < 1e-5 * qmax, string.format("response changes by %.3g rad/s (max q %.3g)", max_dq, qmax))

-- the explicit Runge-Kutta method gives the same flight to the tolerance
-- (rtol 1e-10 both; the difference is the two global errors, each well
-- below 1e-7 of the state over 2 s) and ends on the same event
local rk = sim.free_flight { body = capsule, aero = truth, air = tunnel, method = "dop853", rtol = 1e-10,
                             initial = { velocity = { 20, 0, 0 }, attitude = { phi = 0, theta = 10*deg, psi = 0 },
                                         rates = { 0, 0.5, 0 } },
                             duration = 2, sample_rate = 500 }
local am = sim.free_flight { body = capsule, aero = truth, air = tunnel, method = "adams", rtol = 1e-10,
                             initial = { velocity = { 20, 0, 0 }, attitude = { phi = 0, theta = 10*deg, psi = 0 },
                                         rates = { 0, 0.5, 0 } },
                             duration = 2, sample_rate = 500 }
check.eq(#rk.q, #am.q)
for _, name in ipairs { "x", "z", "u", "w", "theta", "q", "alpha", "M" } do
  local worst, scale = 0, 0
  for i = 1, #rk.q do
    worst = math.max(worst, math.abs(rk[name][i] - am[name][i]))
    scale = math.max(scale, math.abs(am[name][i]))
  end
  check.ok(worst <= 1e-7 * scale + 1e-12, string.format("dop853 vs adams, %s: %.3g (scale %.3g)", name, worst, scale))
end
local short_rk = sim.free_flight { body = capsule, initial = { velocity = 0 }, duration = 2, sample_rate = 100,
                                   volume = { z = { -1, 1 } }, method = "dop853" }
check.near(short_rk.meta.event_time, math.sqrt(2 / 9.80665), 1e-7)
check.eq(short_rk.meta.event, "left the test volume")

-- the test volume ends the run
local short = sim.free_flight { body = capsule, initial = { velocity = 0 }, duration = 2, sample_rate = 100,
                                volume = { z = { -1, 1 } }, method = "adams" }
check.near(short.meta.event_time, math.sqrt(2 / 9.80665), 1e-7)
check.eq(short.meta.event, "left the test volume")
check.ok(#short.t < 201 and #short.t > 40, "truncated at the event")

-- the default integrator is DOP853: the same samples as method = "dop853", to the bit
local flight = { body = capsule, aero = truth, initial = { position = { 0, 0, -100 }, velocity = { 30, 0, 0 },
                 attitude = { 0, 5*deg, 0 }, rates = { 0, 0.1, 0.05 } }, duration = 1, sample_rate = 200,
                 turbulence = { intensity = 0.01 } }
local function with(extra)
  local spec = {}
  for k, v in pairs(flight) do spec[k] = v end
  for k, v in pairs(extra) do spec[k] = v end
  return sim.free_flight(spec)
end
local full = with {}
local full_rk = with { method = "dop853" }
check.eq(#full:channels(), 37, "complete data set with turbulence")
for _, name in ipairs(full:channels()) do
  local same = true
  for i = 1, #full.t do same = same and full[name][i] == full_rk[name][i] end
  check.ok(same, "default method is dop853: channel " .. name)
end
-- channels = {...}: only those (and t), each to the bit what the complete run
-- gives; asking for one of a group (Euler angles, air data, loads) must not
-- change or drop the others' values
for _, list in ipairs { { "theta" }, { "q", "x" }, { "Cm", "mach" }, { "alpha_dot", "psi", "wg" }, { "qbar" },
                        { "t", "N", "phi_aero", "ug", "w" } } do
  local part = with { channels = list }
  local want = { t = true }
  for _, name in ipairs(list) do want[name] = true end
  local n = 0
  for _ in pairs(want) do n = n + 1 end
  check.eq(#part:channels(), n, "channels = {" .. table.concat(list, ", ") .. "}")
  for name in pairs(want) do
    local same = part[name] ~= nil and #part[name] == #full[name]
    for i = 1, same and #full.t or 0 do same = same and part[name][i] == full[name][i] end
    check.ok(same, "channels subset, " .. name .. " as in the complete data set")
  end
  check.eq(part.meta.steps, full.meta.steps, "the integration does not depend on the channels")
end
check.raises(function() with { channels = { "theta", "alpah" } } end, "sim.free_flight", "no channel 'alpah'", "did you mean 'alpha'")
check.raises(function() sim.free_flight { body = capsule, channels = { "ug" } } end, "'ug'", "only with turbulence")
check.raises(function() sim.free_flight { body = capsule, channels = {} } end, "channels", "at least one")
check.raises(function() sim.free_flight { body = capsule, channels = "theta" } end, "channels", "list")
check.raises(function() sim.free_flight { body = capsule, channels = { 3 } } end, "channels", "element 1")

-- errors
check.raises(function() sim.free_flight { aero = truth } end, "sim.free_flight", "body")
check.raises(function() sim.free_flight { body = capsule, duration = -1 } end, "sim.free_flight", "duration")
check.raises(function() sim.free_flight { body = capsule, aero = capsule } end, "sim.free_flight", "aero")
check.raises(function() sim.free_flight { body = capsule, method = "rk4" } end, "method")
check.raises(function() sim.free_flight { body = capsule, initial = { attitude = { theta = 1, tehta = 2 } } } end, "tehta")
local tab = aero.table { alpha = { 0, 5, 10 }, alpha_unit = deg, CA = { 1, 1, 1 }, CN = { 0, 0, 0 }, Cm = { 0, -0.02, -0.04 } }
check.raises(function()
  sim.free_flight { body = capsule, aero = tab, air = tunnel, initial = { velocity = 20, attitude = { 0, 8*deg, 0 },
                    rates = { 0, 10, 0 } }, duration = 1 }
end, "sim.free_flight", "outside the table (0 to 10 deg)")
check.done()
