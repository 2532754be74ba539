-- test_two_step.lua — the two-step method (sid.two_step, sid/two_step/):
-- step 1's smoothed states against the 6DOF truth within the smoother's
-- stated covariance, step 2's estimates of Cnβ and Cnr against the truth
-- within the bounds it reports (noise-free and over noisy records:
-- bias within 3 standard errors of the mean, ±2σ coverage inside the
-- binomial band), and the error messages for bad records and options.
local check = require("check")

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cma = -0.17, Cmq = -0.025, Cnb = 0.17, Cnr = -0.025 }
local ds0 = sim.free_flight { body = capsule, aero = truth, gravity = 0,
  initial = { position = { 0, 0, 0 }, velocity = { 30, 0, 0 }, attitude = { 0, 5*deg, 8*deg }, rates = { 0, 0.2, 0.5 } },
  duration = 3*sec, sample_rate = 200*Hz }
local n = #ds0.t
local meta_keys = { "mass", "diameter", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "cg_x", "cg_y", "cg_z", "density" }

-- A measured record: the truth's angles and CG position with white noise.
local function record(seed, sigma_angle, sigma_pos)
  math.randomseed(seed)
  local function g()
    local u1, u2 = math.random(), math.random()
    return math.sqrt(-2 * math.log(1 - u1)) * math.cos(2 * math.pi * u2)
  end
  local cols = { t = {} }
  for _, c in ipairs { "phi", "theta", "psi", "x", "y", "z" } do cols[c] = {} end
  for i = 1, n do
    cols.t[i] = ds0.t[i]
    for _, c in ipairs { "phi", "theta", "psi" } do cols[c][i] = ds0[c][i] + sigma_angle * g() end
    for _, c in ipairs { "x", "y", "z" } do cols[c][i] = ds0[c][i] + sigma_pos * g() end
  end
  local d = data.new(cols)
  for _, k in ipairs(meta_keys) do d:set_meta(k, ds0.meta[k]) end
  d:set_meta("truth.Cnb", 0.17)
  d:set_meta("truth.Cnr", -0.025)
  return d
end

-- Noise-free: the estimates hold the truth inside their own bounds, and
-- the coefficient history follows the simulator's.
do
  local fit, st, info = sid.two_step(record(1, 0, 0), { formula = "Cn ~ 1 + beta + rhat", samples = 20 })
  check.eq(info.sequence, 321, "sequence from phi theta psi")
  for _, p in ipairs { "Cnb", "Cnr" } do
    check.ok(math.abs(fit[p].value - fit[p].truth) < 3 * fit[p].std_error,
             string.format("noise-free %s %.6g vs truth %.6g (±%.3g)", p, fit[p].value, fit[p].truth, fit[p].std_error))
  end
  check.near(fit.Cnb.value, 0.17, 1e-3, 0, "noise-free Cnb within 0.1 %")
  local e = 0
  for i = 20, n - 20 do e = math.max(e, math.abs(st.Cn[i] - ds0.Cn[i])) end
  check.ok(e < 1e-3 * 0.17 * 8*deg, "noise-free Cn history within 0.1 % of Cnβ·8°: " .. e)
end

-- Noisy records (0.1° on the angles, 1 mm on the positions): over R
-- records, at the middle sample the smoothed r and rdot lie within 2σ of
-- the truth as often as a 95 % bound should (binomial band, 3σ), and so do
-- Cnβ's ±2σ bounds; Cnβ's mean is within 3 standard errors of the truth.
do
  local R = 24
  local mid = (n + 1) // 2
  local rdot_true = (ds0.r[mid + 1] - ds0.r[mid - 1]) / (ds0.t[mid + 1] - ds0.t[mid - 1])
  local hits = { r = 0, rdot = 0, Cnb = 0 }
  local cnb = {}
  for s = 1, R do
    local fit, st = sid.two_step(record(100 + s, 0.1*deg, 0.001), { formula = "Cn ~ 1 + beta + rhat", samples = 30, seed = s })
    if math.abs(st.r[mid] - ds0.r[mid]) <= 2 * st.sigma_r[mid] then hits.r = hits.r + 1 end
    if math.abs(st.rdot[mid] - rdot_true) <= 2 * st.sigma_rdot[mid] then hits.rdot = hits.rdot + 1 end
    if math.abs(fit.Cnb.value - 0.17) <= 2 * fit.Cnb.std_error then hits.Cnb = hits.Cnb + 1 end
    cnb[s] = fit.Cnb.value
  end
  local lo = math.floor(R * 0.95 - 3 * math.sqrt(R * 0.95 * 0.05))
  for k, h in pairs(hits) do check.ok(h >= lo, string.format("%s within its 2σ bound in %d of %d records (band >= %d)", k, h, R, lo)) end
  local m, v = 0, 0
  for _, x in ipairs(cnb) do m = m + x end
  m = m / R
  for _, x in ipairs(cnb) do v = v + (x - m)^2 end
  local sem = math.sqrt(v / (R - 1) / R)
  check.ok(math.abs(m - 0.17) < 3 * sem, string.format("Cnb mean %.5f vs 0.17 (sem %.3g)", m, sem))
end

-- Errors name the cause.
-- An angle that wraps at ±180°: the same flight seen from a frame turned
-- 170° about z (ψ + 170°, x and y turned with it; no gravity, no wind),
-- once with ψ running on past 180° and once wrapped into (−180°, 180°] as
-- a data system writes it. The two-step unwraps the first and third angles
-- (it read the wrap as a bad channel before), so the two records give the
-- same estimates but for the rounding of ψ ± 360° (measured 1e-13 relative);
-- a jump in the middle angle is still refused.
do
  local turn = 170 * deg
  local c, sn = math.cos(turn), math.sin(turn)
  local function rotated(wrap)
    local cols = { t = {}, phi = {}, theta = {}, psi = {}, x = {}, y = {}, z = {} }
    local wrapped = 0
    for i = 1, n do
      cols.t[i], cols.phi[i], cols.theta[i], cols.z[i] = ds0.t[i], ds0.phi[i], ds0.theta[i], ds0.z[i]
      cols.x[i] = c * ds0.x[i] - sn * ds0.y[i]
      cols.y[i] = sn * ds0.x[i] + c * ds0.y[i]
      local p = ds0.psi[i] + turn
      if wrap and p > math.pi then p, wrapped = p - 2 * math.pi, wrapped + 1 end
      cols.psi[i] = p
    end
    local d = data.new(cols)
    for _, k in ipairs(meta_keys) do d:set_meta(k, ds0.meta[k]) end
    return d, wrapped
  end
  local a = rotated(false)
  local b, wrapped = rotated(true)
  check.ok(wrapped > 10 and wrapped < n - 10, "the wrapped record crosses 180 deg (" .. wrapped .. " samples past it)")
  local o = { formula = "Cn ~ 1 + beta + rhat", samples = 0 }
  local fa, sa = sid.two_step(a, o)
  local fb, sb = sid.two_step(b, o)
  print(string.format("psi + 170 deg: Cnb %.10f / %.10f wrapped, Cnr %.10f / %.10f", fa.Cnb.value, fb.Cnb.value,
    fa.Cnr.value, fb.Cnr.value))
  check.near(fb.Cnb.value, fa.Cnb.value, 1e-9, 0, "wrapped psi: the same Cnb")
  check.near(fb.Cnr.value, fa.Cnr.value, 1e-9, 0, "wrapped psi: the same Cnr")
  check.near(sb.psi_s[n], sa.psi_s[n], 1e-9, 0, "the smoothed psi runs on past 180 deg")
  local th = {}
  for i = 1, n do th[i] = ds0.theta[i] end
  th[n // 2] = th[n // 2] + 2 * math.pi
  local bad = data.new { t = ds0.t, phi = ds0.phi, theta = th, psi = ds0.psi, x = ds0.x, y = ds0.y, z = ds0.z }
  for _, k in ipairs(meta_keys) do bad:set_meta(k, ds0.meta[k]) end
  check.raises(function() sid.two_step(bad, o) end, "theta", "middle angle")
end

check.raises(function() sid.two_step(ds0, {}) end, "formula")
check.raises(function() sid.two_step(ds0, { formula = "Cn ~ 1 + beta", sequence = 213 }) end, "sequence")
check.raises(function() sid.two_step(data.new { t = ds0.t, phi = ds0.phi }, { formula = "Cn ~ 1 + beta" }) end, "two-step", "no channel")
check.raises(function()
  local d = data.new { t = ds0.t, phi = ds0.phi, theta = ds0.theta, psi = ds0.psi, x = ds0.x, y = ds0.y, z = ds0.z }
  sid.two_step(d, { formula = "Cn ~ 1 + beta" })
end, "metadata 'mass'")
check.done()
