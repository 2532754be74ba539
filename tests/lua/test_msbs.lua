-- test_msbs.lua — facility.msbs from the language: the dsl.md example, the
-- record's channels and metadata, reproducibility by seed and noise
-- source, :with, field errors naming the field, noise-source errors, and a
-- campaign on two threads (clones share the field maps).
local check = require("check")

local capsule = model.body { name = "capsule 2-in", diameter = 2*inch, mass = 0.1*kg,
  inertia = { Ixx = 2.5e-5, Iyy = 2e-5, Izz = 2e-5 }, cg = { -0.015, 0, 0 } }
local truth = aero.linear { CA = 1.05, CYb = -0.1, Cnb = 0.1, Cnr = -0.1 }

local ms = facility.msbs { velocity = 20*mps, release_yaw = 8*deg, duration = 5*sec, wind = true }
check.eq(ms.name, "msbs")
check.near(ms.release_yaw, 8 * math.pi / 180, 1e-15, 0, "release_yaw in SI")
check.ok(tostring(ms):find("coils.hcs_radius = 160 mm", 1, true), tostring(ms))
local ds = ms:run { body = capsule, aero = truth, seed = 1 }
check.eq(#ds.t, 5001)
for _, name in ipairs { "I_hcs", "I_hcs_grad", "I_scs_1", "I_scs_2", "I_scs_3", "I_slcs_side", "I_slcs_lift",
  "eps_x", "eps_y", "eps_z", "cam_phi", "cam_theta", "cam_psi", "dp_contraction", "qbar_measured",
  "x", "y", "z", "phi", "theta", "psi", "p", "q", "r", "u", "v", "w", "alpha", "beta", "qbar",
  "CX", "CY", "CZ", "Cl", "Cm", "Cn", "mag_N" } do
  check.ok(ds[name] ~= nil, "channel " .. name)
end
check.near(ds.psi[1], 8 * math.pi / 180, 1e-12, 0, "released from release_yaw")
check.eq(ds.truth.Cnb, 0.1)
check.ok(ds.truth.k_m > 0, "truth.k_m")
check.eq(ds.meta.facility, "msbs")
-- q from the contraction: Δp = q (1 − 1/20²), calibrated back
local rho = ds.meta.density
local q = 0.5 * rho * 20^2
local mean = 0
for i = 1, #ds.qbar_measured do mean = mean + ds.qbar_measured[i] end
mean = mean / #ds.qbar_measured
-- 0.1 % of a 2q range per sample, 5001 samples: standard error 4e-5 q
check.near(mean, q, 3 * 0.002 / math.sqrt(#ds.t), 0, "mean measured q")

-- the same seed gives the same record; another seed another; noise off
-- gives the EPS the truth
local again = ms:run { body = capsule, aero = truth, seed = 1 }
check.eq(again.eps_x[777], ds.eps_x[777], "reproducible")
local other = ms:run { body = capsule, aero = truth, seed = 2 }
check.ok(other.eps_x[777] ~= ds.eps_x[777], "seeded")
local clean = ms:with { noise = noise.none(), duration = 0.5*sec }:run { body = capsule, aero = truth }
check.eq(clean.eps_z[300], clean.z[300], "EPS without noise is the position")
-- switching one source off leaves the others' draws alone
local no_q = ms:with { noise = facility.msbs_noise():scaled { q = 0 } }:run { body = capsule, aero = truth, seed = 1 }
check.eq(no_q.eps_x[100], ds.eps_x[100], "EPS draws independent of the q source")

-- the camera: every tick and noise-free, the dots give back the truth to
-- rounding; at 250 frames/s the angles between frames are interpolated
-- linearly, within max|ψ̈| Δt²/8 of the truth; with 0.2 px of centroid
-- noise the yaw error is a fraction of a degree
local exact = ms:with { noise = noise.none(), duration = 0.5*sec, camera = { frame_rate = 1000*Hz } }
  :run { body = capsule, aero = truth }
local worst = 0
for i = 1, #exact.t do
  worst = math.max(worst, math.abs(exact.cam_psi[i] - exact.psi[i]), math.abs(exact.cam_theta[i] - exact.theta[i]),
    math.abs(exact.cam_phi[i] - exact.phi[i]))
end
check.ok(worst < 1e-12, "camera every tick, noise-free: " .. worst)
local interp = ms:with { noise = noise.none(), duration = 0.5*sec }:run { body = capsule, aero = truth }
local acc, dt, err = 0, 1e-3, 0
for i = 2, #interp.t do acc = math.max(acc, math.abs(interp.r[i] - interp.r[i - 1]) / dt) end
for i = 1, #interp.t do err = math.max(err, math.abs(interp.cam_psi[i] - interp.psi[i])) end
local bound = acc * (4e-3)^2 / 8
check.ok(err <= 1.05 * bound and err > 0.5 * bound, string.format("interpolated camera yaw %.3g, bound %.3g", err, bound))
check.eq(interp.meta.camera_frames, 126)
local e2 = 0
for i = 1, #ds.t do e2 = e2 + (ds.cam_psi[i] - ds.psi[i])^2 end
e2 = math.sqrt(e2 / #ds.t)
check.ok(e2 > 0.005*deg and e2 < 0.2*deg, "camera yaw rms error " .. e2 / deg .. " deg")
check.raises(function() return facility.msbs { camera = { frame_rate = 300*Hz } } end, "facility.msbs", "must divide")

-- the wind-off release recorded with the run (tare = true), and the rig's
-- field at the core: noise-free, the maps' Bx at the centre is bx
local tr = ms:with { tare = true, duration = 0.2*sec, noise = noise.none() }:run { body = capsule, aero = truth }
check.ok(tr.tare_cam_psi ~= nil and tr.tare_I_hcs ~= nil, "tare channels")
check.eq(tr.tare_qbar_measured[50], 0, "the tare is wind off")
check.near(tr.tare_psi[1], 8 * math.pi / 180, 1e-12, 0, "the tare from the same yaw")
check.ok(tr.qbar_measured[50] > 0, "the record itself is wind on")
check.near(tr.map_Bx[1], ms.bx, 1e-9, 0, "the rig's field at the core")

-- wind off
local off = ms:with { wind = false, noise = noise.none(), duration = 1*sec }:run { body = capsule, aero = truth }
check.eq(off.qbar_measured[10], 0)
check.eq(off.meta.wind, 0)

-- fields and errors
local names = {}
for _, n in ipairs(ms:fields()) do names[n] = true end
check.ok(names["coils.slcs_turns"] and names["control.frequency"] and names["field_map.degree"], "fields()")
check.raises(function() return facility.msbs { velocity = 20*mps, yaw = 8*deg } end, "facility.msbs", "yaw")
check.raises(function() return facility.msbs { release_yaw = 40*deg } end, "facility.msbs", "release_yaw", "30 deg")
check.raises(function() return facility.msbs { control = { frequency = -1*Hz } } end, "facility.msbs",
  "control.frequency", "positive")
check.raises(function() return facility.msbs { coils = { scs_radius = 80*mm } } end, "facility.msbs",
  "inside the hexagonal test section")
check.raises(function() return facility.msbs { noise = noise.set { turbulence = noise.dryden { intensity = 0.01 } } } end,
  "facility.msbs", "no noise source 'turbulence'")
check.raises(function() return facility.msbs { noise = noise.set { ripple = noise.white { sigma = 0.1 } } } end,
  "facility.msbs", "'ripple' is a noise.white", "noise.tone")
check.raises(function() return facility.msbs { noise = noise.set { vibration = noise.tone { amplitude = 1e-6, blades = 4 } } } end,
  "facility.msbs", "vibration")
local heavy = model.body { diameter = 8*inch, mass = 2*kg, inertia = { Ixx = 3e-3, Iyy = 2e-3, Izz = 2e-3 } }
check.raises(function() return ms:run { body = heavy, aero = truth } end, "facility.msbs:run", "amplifier limit of 120 A")
local ns = facility.msbs_noise()
check.ok(tostring(ns):find("vibration", 1, true) and tostring(ns):find("field_map", 1, true), tostring(ns))

-- a campaign: every thread's clone shares the maps; the result does not
-- depend on the thread count
local reg = sid.method.regression("Cn ~ 1 + beta")
local mc = campaign.monte_carlo {
  facility = ms:with { duration = 0.5*sec }, body = capsule, aero = aero.linear { CA = 1.05, Cnb = 0.1 }, runs = 4, seed = 5,
  vary = { release_yaw = dist.uniform(4*deg, 8*deg) }, estimator = reg,
}
local r1 = mc:run { threads = 1, progress = false }
local r2 = mc:run { threads = 2, progress = false }
check.eq(r1.finished, 4)
local same = true
for i = 1, 4 do same = same and r1.Cnb[i] == r2.Cnb[i] end
check.ok(same, "1 and 2 threads agree")
check.near(r1.Cnb[1], 0.1, 1e-9, 0, "the truth channels (Cn = Cnb β) regress to the truth")
check.done()
