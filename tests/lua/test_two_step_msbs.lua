-- test_two_step_msbs.lua — sid.two_step on facility.msbs records: the
-- camera's angles are frames every 4 samples (250 Hz in a 1 kHz record),
-- linearly interpolated between frames, and step 1 takes only the frames
-- as measurements (sid/two_step/two_step.c, read_inputs). Noise-free, the
-- regression on the smoothed states returns the truth; taking every
-- interpolated sample as a measurement (angle_stride = 1, the old step 1)
-- biases Cnβ by −4 % noise-free (+32 % with the default noise); step 2
-- leaves out the record's ends, where the smoother's accelerations are
-- systematically off (trim); step 1's
-- smoothed yaw rate holds the 6DOF truth within its stated covariance;
-- the option's mistakes are named. Step 1 on these records has the
-- magnetic moment in its dynamics (dynamics = "known_moments"): the yaw
-- prior it fits is the aerodynamic stiffness, and the Cnr bias of the
-- kinematic model is gone (checked on 10 records against 3 SE). (The smoother against batch least
-- squares: tests/c/test_kalman.c; VST records: test_two_step.lua.)
local check = require("check")

local capsule = model.body { diameter = 2*inch, mass = 0.1*kg,
  inertia = { Ixx = 2.5e-5, Iyy = 2e-5, Izz = 2e-5 }, cg = { -0.015, 0, 0 } }
local truth = aero.linear { CA = 1.05, Cnb = 0.2, Cnr = -0.5 }
local ms = facility.msbs { velocity = 30*mps, release_yaw = 4*deg, duration = 3*sec, noise = noise.none() }
local F = "Cn ~ 1 + beta + rhat"

-- Noise-free, 250 Hz camera: the frames alone, the record's ends left out
-- of step 2 (trim, the default). What is left is the smoother's path
-- between frames (measured: Cnβ 5e-5, Cnr 4e-6 relative; 3e-4 and 2e-4
-- with the ends in); 5e-4 catches the interpolated samples taken as
-- measurements (Cnβ 2.4 % low with the ends trimmed, 4.3 % without).
local ds = ms:run { body = capsule, aero = truth, seed = 1 }
local fit, states, info = sid.two_step(ds, { formula = F, samples = 0, magnetic = "truth" })
print(string.format("noise-free, 250 Hz camera: Cnb %.6f Cnr %.6f, angles every %d samples, q_rot %.3g, NIS %.3f",
  fit.Cnb.value, fit.Cnr.value, info.angle_stride, info.q_rot, info.nis_rot))
check.ok(info.angle_stride == 4, "the camera's frames: every 4 samples (" .. tostring(info.angle_stride) .. ")")
check.near(fit.Cnb.value, 0.2, 5e-4, 0, "Cnb from the frames")
check.near(fit.Cnr.value, -0.5, 5e-4, 0, "Cnr from the frames")
-- the ends left out: where step 1's σ of the angular accelerations rises
-- (tens of samples at each end of this record)
print(string.format("step 2 on %.3f-%.3f s of 0-3 s", info.fit_t0, info.fit_t1))
check.ok(info.fit_t0 > 0 and info.fit_t0 < 0.1 and info.fit_t1 < 3 and info.fit_t1 > 2.9, "the ends trimmed, a little")
local untrimmed, _, ui = sid.two_step(ds, { formula = F, samples = 0, magnetic = "truth", trim = false })
check.ok(ui.fit_t0 == 0 and ui.fit_t1 == 3, "trim = false: every sample")
check.near(untrimmed.Cnb.value, 0.2, 1.5e-3, 0, "untrimmed, noise-free: Cnb near the truth still")
check.ok(fit.message:find("every 4 samples", 1, true) ~= nil, "the estimate says so: " .. fit.message)
-- the smoothed yaw rate against the 6DOF truth, within the stated σ
local worst = 0
for k = 101, #ds.t - 100 do worst = math.max(worst, math.abs(states.r[k] - ds.r[k]) / states.sigma_r[k]) end
print(string.format("noise-free: max |r_s - r| / sigma_r %.3f (mid-record)", worst))
check.ok(worst < 4, "noise-free smoothed r within 4 sigma of the truth: " .. worst)

-- the old step 1: every interpolated sample a measurement
local old, old_states = sid.two_step(ds, { formula = F, samples = 0, magnetic = "truth", angle_stride = 1, trim = false })
-- (its smoothed r misses the truth by ~23 of its σ: 0.14 rad/s; the frames: 9e-8 rad/s)
local old_worst = 0
for k = 101, #ds.t - 100 do
  old_worst = math.max(old_worst, math.abs(old_states.r[k] - ds.r[k]) / old_states.sigma_r[k])
end
check.ok(old_worst > 4, "every sample a measurement: smoothed r outside its covariance (" .. old_worst .. " sigma)")
print(string.format("every sample a measurement (angle_stride = 1): Cnb %.6f Cnr %.6f", old.Cnb.value, old.Cnr.value))
check.ok(math.abs(old.Cnb.value - 0.2) > 0.02 * 0.2, "the interpolated samples bias Cnb (the cause, kept visible)")

-- a 1 kHz camera: every sample is a frame, nothing changes
local fast = ms:with { camera = { frame_rate = 1000*Hz } }:run { body = capsule, aero = truth, seed = 1 }
local ff, _, fi = sid.two_step(fast, { formula = F, samples = 0, magnetic = "truth" })
check.ok(fi.angle_stride == 1, "1 kHz camera: every sample")
check.near(ff.Cnb.value, 0.2, 1e-4, 0, "1 kHz camera: Cnb")
check.near(ff.Cnr.value, -0.5, 1e-4, 0, "1 kHz camera: Cnr")

-- With the default noise: the smoothed yaw rate against the truth, in
-- units of step 1's σ over the middle of the record (the samples are
-- correlated: a loose check that catches a covariance too small by 2×),
-- and the estimates near the truth (one record: within 5 % and 25 %).
local noisy = facility.msbs { velocity = 30*mps, release_yaw = 4*deg, duration = 3*sec }
local dn = noisy:run { body = capsule, aero = truth, seed = 2026, run_index = 0 }
local fn, sn, inf = sid.two_step(dn, { formula = F, samples = 0, magnetic = "truth" })
local ss, cover, m = 0, 0, 0
for k = 101, #dn.t - 100 do
  local z = (sn.r[k] - dn.r[k]) / sn.sigma_r[k]
  ss, m = ss + z * z, m + 1
  if math.abs(z) <= 2 then cover = cover + 1 end
end
print(string.format("default noise: Cnb %.5f Cnr %.4f; smoothed r: rms z %.3f, |z| <= 2 on %.1f %% of the samples; "
  .. "q_rot %.3g NIS %.3f", fn.Cnb.value, fn.Cnr.value, math.sqrt(ss / m), 100 * cover / m, inf.q_rot, inf.nis_rot))
check.ok(math.sqrt(ss / m) < 1.5, "smoothed r within its stated covariance (rms z)")
check.ok(cover / m > 0.9, "smoothed r within 2 sigma on most samples")
check.near(fn.Cnb.value, 0.2, 0.05, 0, "default noise: Cnb")
check.near(fn.Cnr.value, -0.5, 0.25, 0, "default noise: Cnr")

-- Step 1's rotational model (dynamics, default "known_moments" on MSBS
-- records): the known magnetic moment in the dynamics, the aerodynamic part
-- of ω̇ a random walk, and after the first pass an aerodynamic prior per
-- axis (stiffness and damping fitted to the previous pass's smoothed
-- output). Noise-free, the yaw prior is the aerodynamic stiffness the
-- equations give: Izz ṙ = q̄ S d Cnβ β with β ≈ −ψ, i.e. −q̄ S d Cnβ / Izz
-- per rad of ψ (−558.7 s⁻² here); the sideways motion of the core (ẏ/V in
-- β, 0.2 mm) and the damping term move the fitted value by well under 1 %.
check.ok(info.dynamics == "known_moments" and info.passes == 3, "MSBS default: known moments in the dynamics, 3 passes ("
  .. tostring(info.dynamics) .. ", " .. tostring(info.passes) .. ")")
do
  local qSd = ds.meta.qbar * math.pi * 0.0508^2 / 4 * 0.0508
  local expect = -qSd * 0.2 / 2e-5
  print(string.format("noise-free yaw prior: stiffness %.2f (expected %.2f), damping %.4f", info.prior[3].stiffness, expect,
    info.prior[3].damping))
  check.near(info.prior[3].stiffness, expect, 0.01, 0, "the yaw prior is the aerodynamic stiffness")
  check.ok(info.prior[1].stiffness == 0, "roll does not move: no prior on it")
end

-- The bias the kinematic model (ω̇ a random walk, the model of VST
-- records) leaves on MSBS releases: at the release its smoothed ṙ is
-- systematically off (the one-sided smoother at the extreme of ṙ), and the
-- largest-amplitude samples take Cnr ~5 % towards zero (docs/two_step.md).
-- Records with the camera's noise alone and the true magnetic moment (the
-- scatter is then small enough for 10 runs to show it): the default model
-- within 3 standard errors of the truth, the kinematic one outside
-- (measured on 10 runs: kinematic Cnr −0.4686 ± 0.0066, 4.7 SE; known
-- moments −0.4927 ± 0.0065, 1.1 SE).
do
  local nz = facility.msbs_noise():scaled { eps = 0, q = 0, amplifier_input = 0, amplifier_output = 0, ripple = 0,
                                            field_map = 0, vibration = 0 }
  local cam = facility.msbs { velocity = 30*mps, release_yaw = 4*deg, duration = 3*sec, noise = nz }
  local R = 10
  local est = { known_moments = { Cnb = {}, Cnr = {} }, kinematic = { Cnb = {}, Cnr = {} } }
  for i = 0, R - 1 do
    local d = cam:run { body = capsule, aero = truth, seed = 7, run_index = i }
    for dyn, e in pairs(est) do
      local f = sid.two_step(d, { formula = F, samples = 0, magnetic = "truth", dynamics = dyn })
      e.Cnb[#e.Cnb + 1], e.Cnr[#e.Cnr + 1] = f.Cnb.value, f.Cnr.value
    end
  end
  local function mean_se(v)
    local m, s = 0, 0
    for _, x in ipairs(v) do m = m + x end
    m = m / #v
    for _, x in ipairs(v) do s = s + (x - m)^2 end
    return m, math.sqrt(s / (#v - 1) / #v)
  end
  local T = { Cnb = 0.2, Cnr = -0.5 }
  for _, p in ipairs { "Cnb", "Cnr" } do
    local m, se = mean_se(est.known_moments[p])
    print(string.format("camera noise only, %d runs, known moments: %s %.5f ± %.5f (%.1f SE)", R, p, m, se, (m - T[p]) / se))
    check.ok(math.abs(m - T[p]) < 3 * se, string.format("known moments: %s mean within 3 SE of the truth", p))
  end
  local m, se = mean_se(est.kinematic.Cnr)
  print(string.format("camera noise only, %d runs, kinematic: Cnr %.5f ± %.5f (%.1f SE)", R, m, se, (m - T.Cnr) / se))
  check.ok(math.abs(m - T.Cnr) > 3 * se, "the kinematic model's Cnr bias is visible on these records (the defect)")
end

-- The maps' moment carries the current recorders' white noise: step 1's
-- known dynamics take it as a process noise of its own (moment_noise,
-- default when the record states it). Its size per sample, recomputed here
-- from the record's metadata: δT_z = m̂ δB_y, δT_y = −m̂ δB_z with
-- Var δB_q = σ_I² Σ_c (map.Bq.c)², through the diagonal inertia. A wrong
-- component, a missing m̂ or σ², or the inertia left out fails it.
do
  local meta = dn.meta
  local function field_sd(q)
    local g2 = 0
    for key, v in pairs(meta) do
      if type(key) == "string" and key:match("^map%." .. q .. "%.") then g2 = g2 + v * v end
    end
    return meta.current_noise * math.sqrt(g2)
  end
  local fm, _, im = sid.two_step(dn, { formula = F, samples = 4 })
  local yaw = meta.core_moment * field_sd("By") / 2e-5
  local pitch = meta.core_moment * field_sd("Bz") / 2e-5
  print(string.format("moment noise per sample: yaw %.4g rad/s^2 (expected %.4g), pitch %.4g (%.4g), roll %.3g",
    im.moment_noise[3], yaw, im.moment_noise[2], pitch, im.moment_noise[1]))
  check.ok(im.moment_error_modelled, "maps, default noise: the moment's error is in step 1's model")
  check.near(im.moment_noise[3], yaw, 1e-12, 0, "yaw: m By-noise / Izz")
  check.near(im.moment_noise[2], pitch, 1e-12, 0, "pitch: m Bz-noise / Iyy")
  check.ok(im.moment_noise[1] == 0, "roll: the core's moment along x has no torque about x")
  check.ok(yaw > 0 and pitch > 0, "the default noise has recorder noise")
  check.ok(fm.message:find("the larger of", 1, true) ~= nil, "the bounds say how they combine: " .. fm.message)
  check.ok(inf.moment_error_modelled and inf.moment_noise[3] == 0,
    "magnetic = \"truth\": an exact moment, no noise to model, the draws carry step 1's error")
  local mo, _, moi = sid.two_step(dn, { formula = F, samples = 4, moment_noise = false, q_rot = im.q_rot,
                                        q_trans = im.q_trans })
  check.ok(not moi.moment_error_modelled and moi.moment_noise[3] == 0, "moment_noise = false: the moment taken as exact")
  check.ok(mo.message:find("in quadrature", 1, true) ~= nil, "and the bounds are the sum: " .. mo.message)
end
check.raises(function() return sid.two_step(ds, { formula = F, moment_noise = true, dynamics = "kinematic" }) end,
  "moment_noise = true", "maps")
check.raises(function() return sid.two_step(ds, { formula = F, moment_noise = 1 }) end, "sid.two_step", "moment_noise")

-- the option's mistakes
check.raises(function() return sid.two_step(ds, { formula = F, angle_stride = 0 }) end, "sid.two_step", "angle_stride")
check.raises(function() return sid.two_step(ds, { formula = F, angle_stride = 1.5 }) end, "sid.two_step", "angle_stride")
check.raises(function() return sid.two_step(ds, { formula = F, angle_stride = 1000 }) end, "sid.two_step", "fewer than 16")
check.raises(function() return sid.two_step(ds, { formula = F, trim = 1 }) end, "sid.two_step", "trim")
check.raises(function() return sid.two_step(ds, { formula = F, dynamics = "oscillator" }) end, "sid.two_step", "dynamics")
check.raises(function() return sid.two_step(ds, { formula = F, passes = 0 }) end, "sid.two_step", "passes")
check.raises(function() return sid.two_step(ds, { formula = F, passes = 2, dynamics = "kinematic" }) end, "passes = 2",
  "known_moments")
check.raises(function() return sid.two_step(ds, { formula = F, magnetic = "none", dynamics = "known_moments" }) end,
  "needs known moments")
check.raises(function() return sid.two_step(ds, { formula = F, passes = 21 }) end, "at most 20")
check.done()
