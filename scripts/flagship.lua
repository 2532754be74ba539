-- flagship.lua — dynstab's flagship study: one capsule, one truth, the
-- techniques the simulator has — TDT forced oscillation (motion and torque
-- modes), TDT free-to-oscillate, VST free flight and the MSBS yaw release —
-- each with its facility's noise, reduced by the facility's own method and
-- by dynstab's best one, over Monte Carlo campaigns; then one comparison
-- table, a recommendation computed from it, and the TDT noise-source
-- sweeps. Everything is written up as one self-contained HTML report.
--
--   dynstab scripts/flagship.lua [report.html] [--quick]
--
-- The report goes to the path given (default: flagship.html in the current
-- folder); tools/main.sh writes build/flagship.html. With --quick (or under
-- the test harness, DYNSTAB_TEST=1) the campaigns shrink from 250 runs to
-- 24 (12 for VST and MSBS) and the sweeps from 60 runs per level to 12, so
-- CI checks the whole path quickly.

local quick = os.getenv("DYNSTAB_TEST") == "1"
local out = "flagship.html"
for _, a in ipairs(arg or {}) do
  if a == "--quick" then quick = true else out = a end
end
local testing = quick
local runs = testing and 24 or 250
local runs_free = testing and 12 or 250     -- VST and MSBS runs per campaign
local runs_per_level = testing and 12 or 60
local seed = 2026

local capsule = model.body {
  name = "Stardust 8-in", diameter = 8 * inch, mass = 0.953 * kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30 * 8 * inch, 0, 0 },
}
-- One truth for every technique: the axisymmetric capsule's yaw
-- derivatives mirror its pitch ones (Cnβ = −Cmα, Cnr = Cmq).
local truth = aero.linear { CA = 1.05, CNa = -0.1, CYb = 0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025,
                            Cnb = 0.17, Cnr = -0.025 }

local fo = facility.tdt_fo { mode = "motion", velocity = 60 * mps, mean_alpha = 4 * deg,
                             amplitude = 10 * deg, frequency = 2 * Hz, cycles = 8, sample_rate = 1000 * Hz }
local fto = facility.tdt_fto { velocity = 60 * mps, release_alpha = 12 * deg, duration = 6 * sec,
                               sample_rate = 1000 * Hz }

local fo_methods = {
  regression = sid.method.regression("Cm ~ 1 + alpha + qhat"),
  integration = sid.method.integration(),
  specific_point = sid.method.specific_point(),
}
local fto_method = sid.method.decay_envelope()

local r = report.new { title = "dynstab flagship study: one capsule through every technique" }
r:text(string.format([[
Which facility and technique should measure the dynamic stability
derivatives of the 8-inch Stardust capsule? Each technique — the Transonic
Dynamics Tunnel's forced oscillation (FO, motion and torque modes) and
free-to-oscillate (FTO), the Vertical Spin Tunnel's free flight and the
magnetic suspension's yaw release — is simulated with one known truth
(Cmα = −0.17 /rad, Cmq = −0.025, Cnβ = 0.17, Cnr = −0.025), its measurements
corrupted by the facility's noise sources, reduced the way the facility does
and by dynstab's best method, and the estimates compared with the truth over
Monte Carlo campaigns (%d runs for the TDT, seed %d).

The source paper reports a mean Cmq of −0.0248 for both FO data sets and
−0.0023 for FTO, against a truth of −0.025.]], runs, seed))

-- Helpers --------------------------------------------------------------------

local function pick(rows, estimator, name)
  for _, row in ipairs(rows) do
    if row.name == name and (estimator == nil or row.estimator == estimator) then return row end
  end
end

local function std_of(values)
  local n, m, s2 = 0, 0, 0
  for _, v in ipairs(values) do n = n + 1; m = m + v end
  m = m / n
  for _, v in ipairs(values) do s2 = s2 + (v - m) ^ 2 end
  return math.sqrt(s2 / (n - 1)), m
end

-- 1. One forced-oscillation run ----------------------------------------------

r:text [[
## 1. Forced oscillation: one run

The sting drives the model in pitch, α = α0 + A sin ωt (α0 = 4°, A = 10°,
2 Hz, 8 cycles, 1 kHz sampling). The balance measures the total loads; the
wind-off companion run with the same motion is subtracted (the tare removes
gravity and inertia) and the remainder is reduced to coefficients.]]
local ds = fo:run { body = capsule, aero = truth, seed = seed }
print(ds)
r:figure(plot.time(ds, { "alpha" }, { panel2 = { "Cm" }, units = { alpha = "deg" },
  title = "FO run 0: motion and reduced pitching moment" }),
  { caption = "Angle of attack (top) and the tared, reduced pitching-moment coefficient (bottom)." })
local fit = sid.regression(ds, "Cm ~ 1 + alpha + qhat")
print(fit)
r:table(fit, { caption = "Linear dynamic derivative model by regression, run 0 (value ± conventional standard error)." })

-- 2. FO campaigns: the paper's two data sets ---------------------------------

r:text [[
## 2. Forced oscillation: the paper's two data sets

Data set 1 keeps the conditions constant; data set 2 draws the mean angle,
amplitude and frequency from normal distributions for every run
(α0 ~ N(4°, 2°), A ~ N(10°, 1°), f ~ N(2, 0.2) Hz). Each run is reduced by
the three methods: the linear dynamic derivative model (regression), the
integration method over whole cycles and the specific point method.
*Coverage* is the fraction of runs whose ±2σ interval contains the truth: it
should be near 95 % when the reported uncertainty is honest.]]

local cpu0 = os.clock()
local set1 = campaign.monte_carlo { facility = fo, body = capsule, aero = truth, runs = runs, seed = seed,
                                    estimators = fo_methods }:run { progress = not testing }
local cpu_set1 = os.clock() - cpu0   -- process CPU time, every thread
local set2 = campaign.monte_carlo { facility = fo, body = capsule, aero = truth, runs = runs, seed = seed + 1,
  vary = { mean_alpha = dist.normal(4 * deg, 2 * deg), amplitude = dist.normal(10 * deg, 1 * deg),
           frequency = dist.normal(2 * Hz, 0.2 * Hz) },
  estimators = fo_methods }:run { progress = not testing }

local s1, s2 = set1:summary(), set2:summary()
print(s1)
print(s2)
r:table(s1, { caption = string.format("Data set 1 (constant conditions), %d runs.", runs) })
r:table(s2, { caption = string.format("Data set 2 (conditions varied), %d runs.", runs) })
r:figure(plot.histogram(set1.regression.Cmq, { truth = -0.025, xlabel = "Cmq",
  title = "FO data set 1: Cmq by regression" }),
  { caption = "Regression estimates of Cmq over data set 1 with the truth (dashed) and a normal fit." })
r:figure(plot.scatter(set2.inputs.mean_alpha, set2.regression.Cmq, { xunit = "deg", xlabel = "mean alpha",
  ylabel = "Cmq", label = "runs", title = "FO data set 2: Cmq against the drawn mean angle" }),
  { caption = "No trend with the mean angle: the linear model holds over the drawn conditions." })

local cmq1, cmq2 = pick(s1, "regression", "Cmq"), pick(s2, "regression", "Cmq")
r:text(string.format([[
Mean Cmq by regression: **%.5f** (data set 1) and **%.5f** (data set 2)
against the truth −0.025 (the paper: −0.0248). Bias/truth: %.2f %% and
%.2f %%; coverage %.0f %% and %.0f %%.]], cmq1.mean, cmq2.mean, 100 * cmq1.bias_truth,
  100 * cmq2.bias_truth, 100 * cmq1.coverage, 100 * cmq2.coverage))

-- 3. FTO campaign --------------------------------------------------------------

r:text [[
## 3. Free-to-oscillate

The model is released at 12° and decays freely on its pitch bearing
(viscous and Coulomb friction). The wind-off decay gives the mechanical
damping, which is removed; the decay envelope gives Cmα
from the frequency and Cmq from the aerodynamic part of the damping. The
same runs are also reduced by output error: the pitch model, with the
wind-off decay fitted jointly so that the bearing's spring and friction are
estimated with the aerodynamics instead of being absorbed into them.]]
local ds_fto = fto:run { body = capsule, aero = truth, seed = seed }
r:figure(plot.time(ds_fto, { "alpha" }, { units = { alpha = "deg" }, title = "FTO run 0: free decay" }),
  { caption = "Angle of attack after release, with the bearing's friction and the noise." })
local cpu_fto0 = os.clock()
local fto_res = campaign.monte_carlo { facility = fto, body = capsule, aero = truth, runs = runs, seed = seed,
  estimators = { decay_envelope = fto_method, output_error = sid.method.output_error {} } }:run { progress = not testing }
local cpu_fto = os.clock() - cpu_fto0
local s3 = fto_res:summary()
print(s3)
r:table(s3, { caption = string.format("Free-to-oscillate, %d runs.", runs) })
r:figure(plot.histogram(fto_res.decay_envelope.Cmq, { truth = -0.025, xlabel = "Cmq",
  title = "FTO: Cmq by the decay envelope" }),
  { caption = "Decay-envelope estimates of Cmq with the truth (dashed)." })
r:figure(plot.histogram(fto_res.output_error.Cmq, { truth = -0.025, xlabel = "Cmq",
  title = "FTO: Cmq by output error" }),
  { caption = "Output-error estimates of Cmq (joint fit with the wind-off decay) with the truth (dashed)." })
local cmq3 = pick(s3, "decay_envelope", "Cmq")
local cmq3_oe = pick(s3, "output_error", "Cmq")
local fto_clean = fto:with { noise = noise.none() }
local untared = sid.decay_envelope(fto_clean:run { body = capsule, aero = truth }, { tare = false })
r:text(string.format([[
Mean Cmq: **%.5f** (bias/truth %.2f %%). The paper's −0.0023 is about a tenth
of the truth; docs/tdt.md works through the candidate causes with the
simulator. For example, if the wind-off (mechanical) damping is *not*
removed, a noise-free run gives Cmq = %.5f here.

Output error on the same runs: mean Cmq **%.6f** (bias/truth %.3f %%),
±2σ coverage %.0f %% — the decay envelope's bound (coverage %.0f %%) does not
include its friction bias; output error estimates the friction instead.]],
  cmq3.mean, 100 * cmq3.bias_truth, untared.Cmq.value, cmq3_oe.mean, 100 * cmq3_oe.bias_truth,
  100 * cmq3_oe.coverage, 100 * cmq3.coverage))

-- 4. Torque mode --------------------------------------------------------------

r:text [[
## 4. Forced oscillation in torque mode

The drive prescribes the torque instead of the motion (first-order motor lag,
torque and rate limits); the pitch motion responds. The drive is trimmed to
the same mean angle and amplitude as the motion-mode runs, and each run is
reduced by the linear dynamic derivative model.]]
local fo_torque = fo:with { mode = "torque" }
local t_torque = os.clock()
local torque_res = campaign.monte_carlo { facility = fo_torque, body = capsule, aero = truth, runs = runs, seed = seed + 3,
  estimators = { regression = fo_methods.regression } }:run { progress = not testing }
local cpu_torque = os.clock() - t_torque
local s4 = torque_res:summary()
print(s4)
r:table(s4, { caption = string.format("Forced oscillation, torque mode, %d runs.", runs) })

-- Cross-technique bookkeeping ---------------------------------------------------

-- One row per technique, method and derivative, in the units of the truth.
local comparison = {}
local function add_row(technique, method, name, tv, values, sigmas, nruns, cpu_s, occupancy_s)
  local n, m = 0, 0
  for _, v in ipairs(values) do n = n + 1; m = m + v end
  if n == 0 then return end
  m = m / n
  local s2, e2, covered = 0, 0, 0
  for i, v in ipairs(values) do
    s2 = s2 + (v - m) ^ 2
    e2 = e2 + (v - tv) ^ 2
    if sigmas and sigmas[i] and math.abs(v - tv) <= 2 * sigmas[i] then covered = covered + 1 end
  end
  comparison[#comparison + 1] = {
    technique = technique, method = method, name = name, truth = tv, mean = m,
    std = n > 1 and math.sqrt(s2 / (n - 1)) or 0 / 0, bias_pct = 100 * (m - tv) / tv,
    rmse = math.sqrt(e2 / n), coverage = sigmas and covered / n or 0 / 0, runs = nruns,
    occupancy_min = occupancy_s * nruns / 60, cpu_s = cpu_s,
  }
end
local function add_campaign(technique, res, estimator, params, cpu_s, occupancy_s)
  for _, p in ipairs(params) do
    local row = pick(res:summary(), estimator, p)
    if row then
      comparison[#comparison + 1] = {
        technique = technique, method = estimator, name = p, truth = row.truth, mean = row.mean, std = row.std,
        bias_pct = 100 * row.bias_truth, rmse = row.rmse, coverage = row.coverage, runs = row.runs or runs,
        occupancy_min = occupancy_s * (row.runs or runs) / 60, cpu_s = cpu_s,
      }
    end
  end
end

-- Tunnel occupancy per run (assumed, documented in the report): a forced-
-- oscillation point with its wind-off tare ~2 min, a free-to-oscillate
-- release with its wind-off decay ~2 min, a VST drop ~3 min (recovering and
-- re-hanging the model), an MSBS release ~1 min (the model stays levitated).
local occupancy = { fo = 120, fto = 120, vst = 180, msbs = 60 }
add_campaign("TDT FO motion", set1, "regression", { "Cma", "Cmq" }, cpu_set1, occupancy.fo)
add_campaign("TDT FO motion", set1, "integration", { "Cmq" }, cpu_set1, occupancy.fo)
add_campaign("TDT FO torque", torque_res, "regression", { "Cma", "Cmq" }, cpu_torque, occupancy.fo)
add_campaign("TDT FTO", fto_res, "decay_envelope", { "Cma", "Cmq" }, cpu_fto, occupancy.fto)
add_campaign("TDT FTO", fto_res, "output_error", { "Cma", "Cmq" }, cpu_fto, occupancy.fto)

-- 5. VST free flight ----------------------------------------------------------

r:text(string.format([[
## 5. Vertical Spin Tunnel free flight

The model is released into the upward flow, tracked by eight cameras from
its dots, its pose recovered, the airspeed held by the (simulated) operator.
The facility's own chain is the source paper's: the pose by the paper's
averaging method, Fourier smoothing with a Wiener cutoff, the kinematics of
its Eq. 1–10 and regression (`sid.free_flight`). dynstab's alternatives: the
same chain on the least-squares pose, and the two-step method (Kalman
smoother, then regression, `sid.two_step`) on the least-squares pose. %d
runs, each with its own release attitude drawn as the release operator
would.]], runs_free))

local vst_paper = facility.vst { pose = "paper", duration = 8 * sec, sample_rate = 100 * Hz }
local vst_ls = vst_paper:with { pose = "least_squares" }
local vst_est = { paper = { Cma = {}, Cmq = {}, Cnb = {}, Cnr = {} }, ls = { Cma = {}, Cmq = {}, Cnb = {}, Cnr = {} },
                  two_step = { Cma = {}, Cmq = {}, Cnb = {}, Cnr = {} } }
local vst_sig = { paper = { Cma = {}, Cmq = {}, Cnb = {}, Cnr = {} }, ls = { Cma = {}, Cmq = {}, Cnb = {}, Cnr = {} },
                  two_step = { Cma = {}, Cmq = {}, Cnb = {}, Cnr = {} } }
local vst_cpu = { paper = 0, ls = 0, two_step = 0 }
local vst_q = nil        -- the two-step's jerk densities, tuned on the first run
local vst_failed = 0
local function keep(store, sig, fit, names)
  for _, p in ipairs(names) do
    store[p][#store[p] + 1] = fit[p].value
    sig[p][#sig[p] + 1] = fit[p].std_error_colored == fit[p].std_error_colored and fit[p].std_error_colored
                          or fit[p].std_error
  end
end
local vst_example
for i = 0, runs_free - 1 do
  local ok, err = pcall(function()
    for _, case in ipairs { { "paper", vst_paper }, { "ls", vst_ls } } do
      local t0 = os.clock()
      local ds_v = case[2]:run { body = capsule, aero = truth, seed = seed + 5, run_index = i }
      local coeffs = sid.free_flight(ds_v)
      keep(vst_est[case[1]], vst_sig[case[1]], sid.regression(coeffs, "Cm ~ 1 + alpha + qhat"), { "Cma", "Cmq" })
      keep(vst_est[case[1]], vst_sig[case[1]], sid.regression(coeffs, "Cn ~ 1 + beta + rhat"), { "Cnb", "Cnr" })
      vst_cpu[case[1]] = vst_cpu[case[1]] + os.clock() - t0
      if case[1] == "ls" then
        if i == 0 then vst_example = ds_v end
        t0 = os.clock()
        local opts = { formula = "Cm ~ 1 + alpha + qhat", samples = 20, seed = i + 1 }
        if vst_q then opts.q_rot, opts.q_trans = vst_q[1], vst_q[2] end
        local fm, states, info = sid.two_step(ds_v, opts)
        vst_q = vst_q or { info.q_rot, info.q_trans }
        keep(vst_est.two_step, vst_sig.two_step, fm, { "Cma", "Cmq" })
        keep(vst_est.two_step, vst_sig.two_step, sid.regression(states, "Cn ~ 1 + beta + rhat"), { "Cnb", "Cnr" })
        vst_cpu.two_step = vst_cpu.two_step + os.clock() - t0
      end
    end
  end)
  if not ok then
    vst_failed = vst_failed + 1
    print("VST run " .. i .. " failed: " .. tostring(err))
  end
end
if vst_example then
  r:figure(plot.time(vst_example, { "RY", "RZ" }, { panel2 = { "Q" }, title = "VST run 0: pitch and yaw, measured q" }),
    { caption = "The recovered attitude (least-squares pose) and the probe's dynamic pressure with the fan tone." })
end
local vst_labels = { paper = "paper chain (paper pose)", ls = "paper chain (least-squares pose)", two_step = "two-step" }
for _, m in ipairs { "paper", "ls", "two_step" } do
  for _, p in ipairs { "Cma", "Cmq", "Cnb", "Cnr" } do
    local tv = p == "Cma" and -0.17 or p == "Cnb" and 0.17 or -0.025
    add_row("VST free flight", vst_labels[m], p, tv, vst_est[m][p], vst_sig[m][p], #vst_est[m][p], vst_cpu[m], occupancy.vst)
  end
end
r:text(string.format("VST runs that failed (the model left the cameras' view too soon to reduce, or a fit failed): %d of %d.",
  vst_failed, runs_free))

-- 6. MSBS yaw release ---------------------------------------------------------

if facility.msbs then   -- (not indented: the prose strings below are Markdown)

r:text(string.format([[
## 6. Magnetic suspension: the yaw release

The model is held at the centre by the controller and released in yaw;
with no closed-loop attitude control it oscillates about the axial field —
the compass-needle mode — and the aerodynamic stiffness and damping add to
the magnetic spring. The two-step method smooths the camera angles and the
EPS positions and regresses the aerodynamic yaw moment, the magnetic moment
being **known**: here it is the simulator's own magnetic moment (the
channels `mag_L mag_M mag_N`), i.e. the moment the facility would compute
from its measured currents through error-free field maps — the map and
current errors therefore do not reach these estimates (a stated
limitation). The 8-inch model is larger than the 6¼-inch test section, so
the MSBS flies the same shape at 2 inches with its magnet core (0.1 kg);
the non-dimensional truth is the same. %d releases at 20 m/s from 8°.]], runs_free))

-- The 8-in model does not fit the 6¼-in test section: the MSBS flies the
-- same shape at 2 in with its magnet core (mass and inertia of the rig's
-- documented example); the non-dimensional truth is the same.
local capsule_ms = model.body { name = "Stardust 2-in with core (MSBS)", diameter = 2 * inch, mass = 0.1 * kg,
  inertia = { Ixx = 2.5e-5, Iyy = 2e-5, Izz = 2e-5 }, cg = { -0.30 * 2 * inch, 0, 0 } }
local msbs = facility.msbs { velocity = 20 * mps, release_yaw = 8 * deg, duration = 3 * sec, wind = true,
                             sample_rate = 1000 * Hz }
local ms_est, ms_sig = { Cnb = {}, Cnr = {} }, { Cnb = {}, Cnr = {} }
local ms_cpu, ms_failed, ms_q = 0, 0, nil
local ms_example
for i = 0, runs_free - 1 do
  local ok, err = pcall(function()
    local t0 = os.clock()
    local ds_m = msbs:run { body = capsule_ms, aero = truth, seed = seed + 6, run_index = i }
    if i == 0 then ms_example = ds_m end
    local opts = { formula = "Cn ~ 1 + beta + rhat", angles = { "cam_phi", "cam_theta", "cam_psi" }, sequence = 321,
                   positions = { "eps_x", "eps_y", "eps_z" }, position_is = "cg",
                   wind = { -ds_m.meta.velocity, 0, 0 }, known_moments = { "mag_L", "mag_M", "mag_N" },
                   samples = 20, seed = i + 1 }
    if ms_q then opts.q_rot, opts.q_trans = ms_q[1], ms_q[2] end
    local fit, _, info = sid.two_step(ds_m, opts)
    ms_q = ms_q or { info.q_rot, info.q_trans }
    keep(ms_est, ms_sig, fit, { "Cnb", "Cnr" })
    ms_cpu = ms_cpu + os.clock() - t0
  end)
  if not ok then
    ms_failed = ms_failed + 1
    print("MSBS run " .. i .. " failed: " .. tostring(err))
  end
end
if ms_example then
  r:figure(plot.time(ms_example, { "cam_psi" }, { panel2 = { "I_scs_1" }, units = { cam_psi = "deg" },
    title = "MSBS run 0: yaw from the cameras, a saddle-coil current" }),
    { caption = "The compass-needle yaw oscillation after release and the controller's response in one coil." })
end
add_row("MSBS", "two-step (known magnetic moment)", "Cnb", 0.17, ms_est.Cnb, ms_sig.Cnb, #ms_est.Cnb, ms_cpu, occupancy.msbs)
add_row("MSBS", "two-step (known magnetic moment)", "Cnr", -0.025, ms_est.Cnr, ms_sig.Cnr, #ms_est.Cnr, ms_cpu, occupancy.msbs)
r:text(string.format("MSBS runs that failed: %d of %d.", ms_failed, runs_free))
else
  r:text "## 6. Magnetic suspension\n\nThis build of dynstab has no `facility.msbs`: the MSBS rows are missing from the comparison."
end

-- 7. The comparison and the answer ---------------------------------------------

local paper = { ["TDT FO motion/Cmq"] = "−0.0248", ["TDT FTO/Cmq"] = "−0.0023", ["VST free flight/Cmq"] = "≈ −0.0001",
                ["VST free flight/Cma"] = "−0.0039/deg (−0.223/rad)", ["MSBS/Cnb"] = "not achieved", ["MSBS/Cnr"] = "not achieved" }
local table_rows = {}
for _, c in ipairs(comparison) do
  table_rows[#table_rows + 1] = { technique = c.technique, method = c.method, name = c.name, truth = c.truth,
    mean = c.mean, std = c.std, ["bias %"] = c.bias_pct, rmse = c.rmse, ["±2σ cover"] = c.coverage, runs = c.runs,
    ["tunnel min"] = c.occupancy_min, ["CPU s"] = c.cpu_s, paper = paper[c.technique .. "/" .. c.name] or "" }
end
r:text [[
## 7. Which facility should I book?

Every technique and method above, one row per derivative: the mean of the
estimates, their scatter, bias, RMSE and the fraction of runs whose ±2σ
bound holds the truth, with the cost of the answer — runs, tunnel
occupancy (assumed per run: forced oscillation and free-to-oscillate 2 min
with their wind-off runs, a VST drop 3 min, an MSBS release 1 min) and the
simulation's CPU time — and, where it reports one, the source paper's mean.]]
r:table(table_rows, { caption = "One capsule, one truth (Cmα −0.17, Cmq −0.025, Cnβ 0.17, Cnr −0.025 per rad), every technique.",
  columns = { "technique", "method", "name", "truth", "mean", "std", "bias %", "rmse", "±2σ cover", "runs",
              "tunnel min", "CPU s", "paper" } })

-- The recommendation, from the table: per derivative, the technique and
-- method with the smallest RMSE among those whose bounds are honest
-- (coverage within the 95 % binomial band for its run count).
local recommendation = {}
for _, p in ipairs { "Cma", "Cmq", "Cnb", "Cnr" } do
  local best, best_any
  for _, c in ipairs(comparison) do
    if c.name == p and c.rmse == c.rmse then
      local band = 3 * math.sqrt(0.95 * 0.05 / c.runs)
      local honest = c.coverage == c.coverage and math.abs(c.coverage - 0.95) <= band
      if honest and (not best or c.rmse < best.rmse) then best = c end
      if not best_any or c.rmse < best_any.rmse then best_any = c end
    end
  end
  recommendation[p] = { best = best, any = best_any }
end
local lines = {}
for _, p in ipairs { "Cma", "Cmq", "Cnb", "Cnr" } do
  local b, a = recommendation[p].best, recommendation[p].any
  if b then
    lines[#lines + 1] = string.format("- **%s**: %s (%s) — RMSE %.3g (%.1f %% of the truth), bias %.2f %%, coverage %.0f %% over %d runs.",
      p, b.technique, b.method, b.rmse, 100 * b.rmse / math.abs(b.truth), b.bias_pct, 100 * b.coverage, b.runs)
    if a ~= b then
      lines[#lines + 1] = string.format("  The smallest RMSE overall is %s (%s, %.3g), but its bounds are not honest (coverage %.0f %%).",
        a.technique, a.method, a.rmse, 100 * a.coverage)
    end
  elseif a then
    lines[#lines + 1] = string.format("- **%s**: no technique's bounds were honest; the smallest RMSE is %s (%s, %.3g).",
      p, a.technique, a.method, a.rmse)
  end
end
r:text("**The answer, computed from the table above** (smallest RMSE among the estimators whose ±2σ coverage lies in the 95 % binomial band):\n\n" ..
  table.concat(lines, "\n"))
for _, l in ipairs(lines) do print(l) end
-- Checks the tests rely on (scripts run under ctest in the quick variant):
-- every technique is in the table, no cell is missing or NaN, and each
-- recommended row is a row of the table.
for _, tech in ipairs { "TDT FO motion", "TDT FO torque", "TDT FTO", "VST free flight", facility.msbs and "MSBS" or nil } do
  local found = false
  for _, c in ipairs(comparison) do found = found or c.technique == tech end
  assert(found, "the comparison has no row for " .. tech)
end
for _, c in ipairs(comparison) do
  for _, k in ipairs { "mean", "std", "bias_pct", "rmse", "coverage", "cpu_s" } do
    assert(type(c[k]) == "number" and c[k] == c[k], string.format("%s %s %s: %s is %s", c.technique, c.method, c.name, k,
                                                                    tostring(c[k])))
  end
end
for p, rec in pairs(recommendation) do
  local inside = false
  for _, c in ipairs(comparison) do inside = inside or c == rec.best or c == rec.any end
  assert(inside, "the recommendation for " .. p .. " is not a row of the table")
end
r:text [[
What this study does not yet contain (so the answer above is about the
linear capsule and the white and facility-specific sources simulated):
the nonlinear capsule truth (pitch damping destabilising near zero angle),
yaw derivatives from the TDT rigs (the model rolled 90° on the sting), the
MSBS's own wind-off/wind-on grey-box reduction, and variance-based noise
rankings for the VST and the MSBS with confidence intervals (section 8
ranks the TDT sources by one-at-a-time sweeps).]]

-- 8. Which noise source drives the error? -----------------------------------

r:text(string.format([[
## 8. Which noise source drives the error (TDT)?

Each noise source of the facility's default set is scaled by 0, 0.5, 1, 2 and
4 with the others at their defaults, and the standard deviation of the
estimates is measured over %d runs per level (same seeds at every level, so
the comparison is paired).]], runs_per_level))

local levels = { 0, 0.5, 1, 2, 4 }
local function sweep(facility_spec, sources, method, params)
  local spread = {}
  for _, p in ipairs(params) do spread[p] = {} end
  for _, src in ipairs(sources) do
    for _, p in ipairs(params) do spread[p][src] = {} end
    for li, k in ipairs(levels) do
      local res = campaign.monte_carlo { facility = facility_spec, body = capsule, aero = truth,
        runs = runs_per_level, seed = seed + 7, vary = { ["noise." .. src] = k },
        estimator = method }:run { progress = false }
      for _, p in ipairs(params) do
        spread[p][src][li] = std_of(res:values(p))
      end
    end
  end
  return spread
end

local level_names = {}
for i, k in ipairs(levels) do level_names[i] = string.format("x%g", k) end

local fo_sources = facility.tdt_fo_noise():sources()
local fo_spread = sweep(fo, fo_sources, fo_methods.regression, { "Cma", "Cmq" })
local fto_sources = facility.tdt_fto_noise():sources()
local fto_spread = sweep(fto, fto_sources, fto_method, { "Cma", "Cmq" })

local function rank_sentence(spread, param, sources)
  local best, best_v = nil, -1
  for _, src in ipairs(sources) do
    local v = spread[param][src][#levels]
    if v > best_v then best, best_v = src, v end
  end
  return best, best_v
end

for _, case in ipairs {
  { "Forced oscillation (regression)", fo_spread, fo_sources },
  { "Free-to-oscillate (decay envelope)", fto_spread, fto_sources },
} do
  local label, spread, sources = case[1], case[2], case[3]
  for _, p in ipairs { "Cma", "Cmq" } do
    local series = {}
    for _, src in ipairs(sources) do series[src] = spread[p][src] end
    local worst, v = rank_sentence(spread, p, sources)
    print(string.format("%s, %s: at 4x its default the %s noise gives std %.3g", label, p, worst, v))
    r:figure(plot.bars(level_names, series, { series = sources, xlabel = "noise level (multiple of the default)",
      ylabel = "std of " .. p, title = label .. ": sensitivity of " .. p }),
      { caption = string.format("%s: standard deviation of %s against each source's magnitude. At four times its default the **%s** noise spreads %s the most (std %.3g).",
        label, p, worst, p, v) })
  end
end

r:stamp { seeds = { single_run = seed, fo_set1 = seed, fo_set2 = seed + 1, fto = seed, torque = seed + 3, vst = seed + 5,
                    msbs = seed + 6, sweeps = seed + 7 },
          script = arg and arg[0] or "scripts/flagship.lua" }
r:save(out)
print("report written to " .. out)
