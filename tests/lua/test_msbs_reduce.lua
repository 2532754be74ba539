-- test_msbs_reduce.lua — the MSBS's own reduction, sid.msbs_yaw
-- (stdlib/lua/msbs_yaw.lua over sid/output_error/oe_yaw.c), on a
-- facility.msbs record with its wind-off release: noise-free, the joint
-- fit returns the truth to what the 1-DOF yaw model leaves out of the 6DOF
-- suspension; with the default noise (the rig's 250 Hz camera) the fit is
-- converged and its bounds carry the input noise (the bootstrap); a wrong
-- held parameter is caught; a fit whose line search stalls at the
-- integration's precision ends at once, at the right point; the binding's
-- mistakes are named. (The model's round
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

-- Noise-free, the recorders add no noise (current_noise 0): the input
-- bootstrap's scatter is the EPS smoother's residue alone, far below the
-- fit's bounds.
check.ok(report.input_draws == 20, "20 input-noise draws refitted")
check.ok(report.input_std.Cnb < 1e-3 * 0.2 and report.input_std.Cnr < 1e-3 * 0.5, "no input noise, no input scatter")

-- With the default noise and the rig's 250 Hz camera (frames every 4
-- samples, interpolated): the engine measures the camera's noise on the
-- frames, so a right fit is converged (it was not, when the noise was
-- measured on every sample: 1/124 of it); its bounds carry the input
-- noise: std_error_colored = √(output-error bound² + input scatter²), and
-- the input scatter is the larger (the recorded currents' noise near the
-- compass needle's resonance).
local noisy = facility.msbs { velocity = 30*mps, release_yaw = 4*deg, duration = 1.5*sec, tare = true }
local dn = noisy:run { body = capsule, aero = truth, seed = 3 }
local oe_only, rep0 = sid.msbs_yaw(dn, { input_draws = 0 })
check.ok(rep0.converged, "noisy record, 250 Hz camera: converged (" .. tostring(oe_only.message) .. ")")
check.ok(rep0.noise_ratio < 100, "residuals within the check's ratio: " .. tostring(rep0.noise_ratio))
check.ok(rep0.input_std == nil, "no bootstrap with input_draws = 0")
local fit_n, rep_n = sid.msbs_yaw(dn, { input_draws = 8, input_seed = 4 })
check.ok(rep_n.converged and rep_n.input_draws == 8, "bootstrap refits")
for _, p in ipairs { "Cnb", "Cnr" } do
  check.near(fit_n[p].value, oe_only[p].value, 0, 0, p .. ": the bootstrap leaves the estimate")
  local want = math.sqrt(oe_only[p].std_error_colored ^ 2 + rep_n.input_std[p] ^ 2)
  check.near(fit_n[p].std_error_colored, want, 1e-12, 0, p .. ": bounds combined in quadrature")
  check.ok(rep_n.input_std[p] > oe_only[p].std_error_colored, p .. ": the input noise is the larger share")
end
print(string.format("default noise, 1.5 s: Cnb %.5f ± %.5f (output error ± %.5f, inputs ± %.5f), Cnr %.4f ± %.4f "
  .. "(± %.4f, ± %.4f); residual/noise %.2f", fit_n.Cnb.value, fit_n.Cnb.std_error_colored, oe_only.Cnb.std_error_colored,
  rep_n.input_std.Cnb, fit_n.Cnr.value, fit_n.Cnr.std_error_colored, oe_only.Cnr.std_error_colored, rep_n.input_std.Cnr,
  rep0.noise_ratio))
-- The refits' budget is a count (input_max_iterations Ipopt iterations),
-- never CPU time: the bounds depend only on the inputs. (A limit of 20×
-- the fit's CPU cut refits short on a loaded machine and changed the
-- bounds between runs of the same script.) The refits are handed no time
-- limit and the budget as max_iterations — a CPU-derived max_seconds fails
-- here whatever the machine's load — and a fit repeated with os.clock
-- running wild gives the same bits.
local engine, calls = sid.output_error, {}
sid.output_error = function(d, o)
  calls[#calls + 1] = { max_seconds = o.max_seconds, max_iterations = o.max_iterations }
  return engine(d, o)
end
local clock = os.clock
local ok_spy, spied, spied_rep = pcall(sid.msbs_yaw, dn, { input_draws = 8, input_seed = 4 })
local jump = 0
os.clock = function() jump = jump + 1000; return clock() + jump end
local ok_wild, wild, wild_rep = pcall(sid.msbs_yaw, dn, { input_draws = 8, input_seed = 4 })
os.clock, sid.output_error = clock, engine
check.ok(ok_spy and ok_wild, "the spied fits ran: " .. tostring(ok_spy and wild or spied))
check.ok(#calls == 18, "one fit and 8 refits, twice: " .. #calls .. " calls")
check.ok(calls[1].max_seconds == nil and calls[1].max_iterations == nil, "the fit itself gets the caller's options")
for k = 2, 9 do
  check.ok(calls[k].max_seconds == 0, "refit " .. (k - 1) .. ": no CPU limit (max_seconds " .. tostring(calls[k].max_seconds) .. ")")
  check.ok(calls[k].max_iterations == 50, "refit " .. (k - 1) .. ": the default budget of 50 Ipopt iterations")
end
for _, p in ipairs { "Cnb", "Cnr" } do
  check.near(wild[p].std_error_colored, fit_n[p].std_error_colored, 0, 0, p .. ": the same bounds, bit for bit")
  check.near(spied[p].std_error, fit_n[p].std_error, 0, 0, p .. ": std_error the same, bit for bit")
  check.near(wild_rep.input_std[p], rep_n.input_std[p], 0, 0, p .. ": the same input scatter")
end
check.ok(rep_n.input_cut == 0, "no refit cut at the default budget: " .. tostring(rep_n.input_cut))
-- A budget that cuts refits (converged refits take 3–6 iterations on this
-- record): the same bits twice; the cut refits are counted, left out, and
-- the scatter with their last points is reported and named in the note.
local tight = { input_draws = 8, input_seed = 4, input_max_iterations = 3 }
local t1, r1 = sid.msbs_yaw(dn, tight)
local t2, r2 = sid.msbs_yaw(dn, tight)
print(string.format("budget of 3 Ipopt iterations: %d of 8 refits converged, %d cut; input scatter Cnb %.3g (with the cut %.3g), "
  .. "Cnr %.3g (%.3g)", r1.input_draws, r1.input_cut, r1.input_std.Cnb, r1.input_std_with_cut.Cnb, r1.input_std.Cnr,
  r1.input_std_with_cut.Cnr))
check.ok(r1.input_cut > 0 and r1.input_draws + r1.input_cut == 8, "a tight budget cuts refits, all counted")
for _, p in ipairs { "Cnb", "Cnr" } do
  check.near(t2[p].std_error_colored, t1[p].std_error_colored, 0, 0, p .. ": a cut budget gives the same bits twice")
  check.near(r2.input_std_with_cut[p], r1.input_std_with_cut[p], 0, 0, p .. ": the scatter with the cut refits, twice")
end
if r1.input_draws >= 2 then
  check.ok(t1.message:find("left out", 1, true) ~= nil, "the note says refits were cut: " .. t1.message)
else
  check.ok(not r1.converged, "fewer than 2 refits: not converged")
end
check.raises(function() return sid.msbs_yaw(dn, { input_max_iterations = 0 }) end, "sid.msbs_yaw", "input_max_iterations")
check.raises(function() return sid.msbs_yaw(dn, { input_max_iterations = 2.5 }) end, "sid.msbs_yaw", "input_max_iterations")

-- the check still catches a fit that misses the response: Cnβ held wrong
local _, bad = sid.msbs_yaw(dn, { input_draws = 0, restart = false, tare = false,
  estimate = { "Cn0", "Cnr", "psi0", "psi_dot0" }, fix = { Cnb = 0.1 } })
check.ok(not bad.converged, "a held wrong Cnb is not converged")

-- A stalled line search (sid/output_error/output_error.c, ip_intermediate):
-- on some records (3 s study runs of scripts/msbs_yaw.lua, seed 2026) the
-- fit at the default 1e-9 reaches a point whose Gauss–Newton step no longer
-- lowers the computed cost; the engine before the fix backtracked 45 times
-- from the same point, iteration after iteration, until Ipopt's watchdog
-- took the step: 800–900 simulations (run 45: 920; run 79 of an earlier
-- build: 890, checked by building the old engine) where ~20 do at 1e-11.
-- The engine now takes the step at the first stalled search: every fit
-- below stays within one stalled search's simulations (~90 trials), which
-- the old code fails on any stalled record; the first stalled record's end
-- point is checked against the same fit at 1e-11, where the cost is
-- resolved and the line search does not stall, to the Gauss–Newton test's
-- own 1e-2 σ. Which records stall depends on the simulator's last bits
-- (any rounding-level change anywhere in the run picks others: about 1 in
-- 18 does), so 80 runs are fitted and at least one must stall (a stall
-- costs > 60 simulations; else the check would test nothing): the chance
-- that none of 80 does is ~1 %.
local study = facility.msbs { velocity = 30*mps, release_yaw = 4*deg, duration = 3*sec, tare = true }
local capsule_s = model.body { diameter = 2*inch, mass = 0.1*kg, inertia = { Ixx = 2.5e-5, Iyy = 2e-5, Izz = 2e-5 },
  cg = { -0.015, 0, 0 } }
local stalled, most = nil, 0
for run = 0, 79 do
  local d = study:run { body = capsule_s, aero = truth, seed = 2026, run_index = run }
  local f, r = sid.msbs_yaw(d, { input_draws = 0 })
  check.ok(r.converged, "run " .. run .. ": converged")
  check.ok(r.simulations <= 200, "run " .. run .. ": at most one stalled line search's simulations (" .. r.simulations .. ")")
  most = math.max(most, r.simulations)
  if not stalled and r.simulations > 60 then stalled = { run = run, d = d, f = f, r = r } end
end
check.ok(stalled ~= nil, "at least one of 80 runs stalls (most simulations " .. most .. "; an unstalled fit takes ~20)")
if stalled then
  local ref, rref = sid.msbs_yaw(stalled.d, { input_draws = 0, rtol = 1e-11, atol = 1e-14 })
  print(string.format("stalled line search (run %d): %d iterations, %d simulations (800-900 before), Cnr %.9f; at 1e-11: "
    .. "%d iterations, %d simulations, Cnr %.9f", stalled.run, stalled.r.iterations, stalled.r.simulations,
    stalled.f.Cnr.value, rref.iterations, rref.simulations, ref.Cnr.value))
  check.ok(rref.converged, "the stalled record at 1e-11: converged")
  for _, p in ipairs(ref:params()) do
    check.near(stalled.f[p].value, ref[p].value, 0, 1e-2 * ref[p].std_error, p .. ": the end point of the stalled fit")
  end
end

-- estimate:with_uncertainty: a copy, the named bounds combined in quadrature
local before = oe_only.Cnb.std_error
local wider = oe_only:with_uncertainty({ Cnb = 1e-3 }, "a test term")
check.near(wider.Cnb.std_error, math.sqrt(oe_only.Cnb.std_error ^ 2 + 1e-6), 1e-14, 0, "with_uncertainty: std_error")
check.near(wider.Cnr.std_error, oe_only.Cnr.std_error, 0, 0, "with_uncertainty: other parameters unchanged")
check.near(oe_only.Cnb.std_error, before, 0, 0, "with_uncertainty: the original unchanged")
check.ok(wider.message:find("a test term", 1, true) ~= nil, "with_uncertainty: the note")
check.raises(function() return oe_only:with_uncertainty({ Cmq = 1 }) end, "estimate:with_uncertainty", "Cmq")
check.raises(function() return oe_only:with_uncertainty({ Cnb = -1 }) end, "estimate:with_uncertainty", "finite")
check.raises(function() return sid.msbs_yaw(dn, { input_draws = 1 }) end, "sid.msbs_yaw", "input_draws")
check.raises(function() return sid.msbs_yaw(dn, { input_draws = 2.5 }) end, "sid.msbs_yaw", "input_draws")

-- the facility's own channels are there; the binding's errors
check.raises(function() return sid.msbs_yaw(42) end, "sid.msbs_yaw", "MSBS data set")
check.raises(function() return sid.msbs_yaw(ds, { model = "pitch" }) end, "sid.msbs_yaw", "model")
check.raises(function() return sid.msbs_yaw(ds, ds) end, "sid.msbs_yaw", "wind-off")
check.raises(function() return sid.msbs_yaw(data.new { t = { 0, 1, 2, 3 } }) end, "sid.msbs_yaw", "eps_y")
local plain = ms:with { tare = false }:run { body = capsule, aero = truth, seed = 1 }
check.raises(function() return sid.msbs_yaw(plain, { tare = true }) end, "sid.output_error", "tare_cam_psi")
check.done()
