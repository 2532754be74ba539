-- test_msbs_reduce.lua — the MSBS's own reduction, sid.msbs_yaw
-- (stdlib/lua/msbs_yaw.lua over sid/output_error/oe_yaw.c), on a
-- facility.msbs record with its wind-off release: noise-free, the joint
-- fit returns the truth to what the 1-DOF yaw model leaves out of the 6DOF
-- suspension, and the binding's mistakes are named. (The model's round
-- trip to the integration's precision and its sensitivities:
-- tests/c/test_oe_yaw.c.)
local check = require("check")

local capsule = model.body { diameter = 2*inch, mass = 0.1*kg,
  inertia = { Ixx = 2.5e-5, Iyy = 2e-5, Izz = 2e-5 }, cg = { -0.015, 0, 0 } }
local truth = aero.linear { CA = 1.05, Cnb = 0.2, Cnr = -0.5 }
local ms = facility.msbs { velocity = 30*mps, release_yaw = 4*deg, duration = 1.5*sec, tare = true,
  noise = noise.none(), camera = { frame_rate = 1000*Hz } }
local ds = ms:run { body = capsule, aero = truth, seed = 1 }

local t0 = os.clock()
local fit, report = sid.msbs_yaw(ds)
print(string.format("noise-free joint fit: Cnb %.8f (0.2), Cnr %.7f (-0.5), Cn0 %.2e, core moment %.8f (%.6f), "
  .. "damping %.2e; %.2f s CPU", fit.Cnb.value, fit.Cnr.value, fit.Cn0.value, fit.core_moment.value,
  ds.meta["truth.core_moment"], fit.magnetic_damping.value, os.clock() - t0))
check.ok(report.converged, "converged: " .. tostring(report.status))
-- What the 1-DOF model leaves out of the 6DOF record: pitch (to 1 mrad
-- wind on), ψ̇ ≠ r, the sideslip from a smoothed EPS velocity (measured on
-- a 3 s record: Cnb 7e-6, Cnr 5e-5 relative). Without the lateral velocity
-- input Cnr is 4 % off (the yaw-sideways coupling), so these tolerances
-- catch a model without it.
check.near(fit.Cnb.value, 0.2, 1e-4, 0, "Cnb")
check.near(fit.Cnr.value, -0.5, 2e-3, 0, "Cnr")
check.near(fit.core_moment.value, ds.meta["truth.core_moment"], 1e-5, 0, "core moment from the wind-off release")
check.ok(math.abs(fit.Cn0.value) < 1e-5, "Cn0 zero")

-- the facility's own channels are there; the binding's errors
check.raises(function() return sid.msbs_yaw(42) end, "sid.msbs_yaw", "MSBS data set")
check.raises(function() return sid.msbs_yaw(ds, { model = "pitch" }) end, "sid.msbs_yaw", "model")
check.raises(function() return sid.msbs_yaw(ds, ds) end, "sid.msbs_yaw", "wind-off")
check.raises(function() return sid.msbs_yaw(data.new { t = { 0, 1, 2, 3 } }) end, "sid.msbs_yaw", "eps_y")
local plain = ms:with { tare = false }:run { body = capsule, aero = truth, seed = 1 }
check.raises(function() return sid.msbs_yaw(plain, { tare = true }) end, "sid.output_error", "tare_cam_psi")
check.done()
