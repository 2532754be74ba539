-- flagship.lua — dynstab's flagship study, "which facility should I book?":
-- one capsule, two truths (the linear model and a nonlinear capsule whose
-- pitch damping is destabilising near zero angle), every technique the
-- simulator has — TDT forced oscillation (motion and torque modes), TDT
-- free-to-oscillate, the same two rigs with the model rolled 90° (yaw),
-- VST free flight and the MSBS yaw release — each with its facility's error
-- sources on, reduced by the facility's own method and by dynstab's best
-- one, over Monte Carlo campaigns; one comparison table, a recommendation
-- computed from it, its sensitivity to the assumed error magnitudes (all
-- halved, all doubled), and the noise-source ranking. Written up as one
-- self-contained HTML report (docs/flagship.md describes the study).
--
--   dynstab scripts/flagship.lua [report.html] [--quick] [--no-store]
--
-- The report goes to the path given (default: flagship.html in the current
-- folder); tools/main.sh writes build/flagship.html. Finished runs are kept
-- in a folder beside the report (REPORT_store/: one SQLite store per
-- campaign, keyed by the campaign's spec, and one results file per
-- free-flight loop), so running the script again reuses them; --no-store
-- turns that off. With --quick (or under the test harness, DYNSTAB_TEST=1)
-- the run counts shrink so the whole path is checked in a few minutes, and
-- nothing is stored.
--
-- Extending it: a technique is one entry of `techniques` below; its
-- estimators are a list, each naming the derivatives it gives.

local quick = os.getenv("DYNSTAB_TEST") == "1"
local use_store = true
local out = "flagship.html"
for _, a in ipairs(arg or {}) do
  if a == "--quick" then quick = true
  elseif a == "--no-store" then use_store = false
  else out = a end
end
if quick then use_store = false end
local progress = not quick
local seed = 2026
-- Run counts: TDT campaigns, free-flight loops (VST, MSBS), the repeats at
-- halved and doubled error magnitudes, and the noise-ranking designs.
-- (free-to-oscillate by output error costs ~10 s a run with turbulence on,
-- so its campaign is smaller.)
local N_quick = { tdt = 16, fto = 3, free = 6, scaled_tdt = 8, scaled_fto = 2, scaled_free = 3, sweep = 6,
                  sobol = 4, sobol_free = 2, bootstrap = 200 }
local N_full = { tdt = 200, fto = 40, free = 100, scaled_tdt = 60, scaled_fto = 16, scaled_free = 30, sweep = 30,
                 sobol = 32, sobol_free = 8, bootstrap = 1000 }
local N = quick and N_quick or N_full

-- The cost ledger: what each part of the study computed (runs, process CPU
-- seconds, whether it ran in the campaign's worker threads) and how many
-- runs the full study does of it, so that the quick variant can state what
-- the full run costs (per-run CPU × full-run count) and the full run what it
-- cost. Runs taken from the store are not counted.
local ledger = {}
local function account(what, runs, cpu_s, parallel, full_runs)
  ledger[#ledger + 1] = { what = what, runs = runs, cpu_s = cpu_s, parallel = parallel, full_runs = full_runs }
end
local store_dir = out:gsub("%.html$", "") .. "_store"
if use_store then os.execute("mkdir -p '" .. store_dir .. "'") end
local wall0, cpu0_all = os.time(), os.clock()

local function note(fmt, ...)   -- progress on the terminal (stderr)
  io.stderr:write(string.format("[flagship %5.0fs] " .. fmt .. "\n", os.clock() - cpu0_all, ...))
end

-- The capsule and the two truths -----------------------------------------------

local capsule = model.body {
  name = "Stardust 8-in", diameter = 8 * inch, mass = 0.953 * kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30 * 8 * inch, 0, 0 },
}
-- The 8-in model does not fit the MSBS's 6¼-in test section: it flies the
-- same shape at 2 in with its magnet core; the non-dimensional truth is the same.
local capsule_ms = model.body { name = "Stardust 2-in with core (MSBS)", diameter = 2 * inch, mass = 0.1 * kg,
  inertia = { Ixx = 2.5e-5, Iyy = 2e-5, Izz = 2e-5 }, cg = { -0.30 * 2 * inch, 0, 0 } }

-- Linear: the axisymmetric capsule's yaw derivatives mirror its pitch ones
-- (Cnβ = −Cmα, Cnr = Cmq).
local linear = aero.linear { CA = 1.05, CNa = -0.1, CYb = 0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025,
                             Cnb = 0.17, Cnr = -0.025 }
-- Nonlinear: Cmq(αT) = C0 [1 − (αT/αz)²] in pitch and yaw (aero.linear's
-- `damping`), destabilising below αz, a free limit cycle near 2αz = 10°
-- (Stardust's ~10°). C0 is chosen so that the forced oscillation's
-- effective damping is of the linear truth's order.
local C0, alpha_z = 0.025, 5 * deg
local nonlinear = aero.linear { CA = 1.05, CNa = -0.1, CYb = 0.1, Cm0 = 0, Cma = -0.17, Cnb = 0.17,
                                damping = { C0 = C0, alpha_z = alpha_z } }
local function cmq_at(alpha_total) return C0 * (1 - (alpha_total / alpha_z) ^ 2) end
-- The effective derivative a linear fit converges to (docs/flagship.md §2):
-- planar α = α0 + A sin ωt gives C0 [1 − (α0² + A²/4)/αz²] …
local function cmq_planar(mean_alpha, amplitude)
  return C0 * (1 - (mean_alpha ^ 2 + amplitude ^ 2 / 4) / alpha_z ^ 2)
end
-- … and any record the rate²-weighted mean of Cmq(αT(t)) (the same number
-- for the planar case; a circular coning at αT gives C0 [1 − αT²/αz²]).
local function rate_weighted(alpha_total, rate)
  local num, den = 0, 0
  for i = 1, #rate do
    local w = rate[i] * rate[i]
    num = num + w * cmq_at(alpha_total[i])
    den = den + w
  end
  return num / den
end

local truths = {
  { key = "linear", label = "linear", aero = linear },
  { key = "nonlinear", label = "nonlinear capsule", aero = nonlinear },
}
local truth_value = { Cma = -0.17, Cmq = -0.025, Cnb = 0.17, Cnr = -0.025 }

-- Small helpers -------------------------------------------------------------------

local function std_of(values)
  local n, m, s2 = 0, 0, 0
  for _, v in ipairs(values) do n = n + 1; m = m + v end
  m = m / n
  for _, v in ipairs(values) do s2 = s2 + (v - m) ^ 2 end
  return math.sqrt(s2 / (n - 1)), m
end

-- 64-bit FNV-1a of a text: names a stored campaign by its spec, so a changed
-- spec gets a store of its own instead of being refused by the old one.
local function fnv(text)
  local h = -3750763034362895579   -- 14695981039346656037 as a signed 64-bit integer
  for i = 1, #text do h = (h ~ text:byte(i)) * 1099511628211 end
  return string.format("%016x", h)
end

-- Results of a free-flight loop, kept as a Lua data file written through a
-- temporary file and a rename (a killed run leaves the previous file whole).
local function load_cache(path)
  if not use_store then return {} end
  local f = io.open(path, "rb")
  if not f then return {} end
  local text = f:read("a"); f:close()
  local chunk = load(text, path, "t", {})
  local ok, t = pcall(chunk or function() end)
  return ok and type(t) == "table" and t or {}
end
local function serialise(v)
  if type(v) == "table" then
    local parts = {}
    for k, x in pairs(v) do
      local key = type(k) == "number" and string.format("[%d]", k) or string.format("[%q]", k)
      parts[#parts + 1] = key .. "=" .. serialise(x)
    end
    return "{" .. table.concat(parts, ",") .. "}"
  elseif type(v) == "number" then
    if v ~= v then return "0/0" end
    return string.format("%.17g", v)
  elseif type(v) == "string" then return string.format("%q", v)
  else return tostring(v) end
end
local function save_cache(path, t)
  if not use_store then return end
  local tmp = path .. ".tmp"
  local f = assert(io.open(tmp, "wb"))
  assert(f:write("return " .. serialise(t) .. "\n"))
  assert(f:close())
  assert(os.rename(tmp, path))
end

-- Error sources: the facilities' defaults plus tunnel turbulence, and a
-- scale on every assumed magnitude (1: as documented; 0.5, 2: the repeats).
local tdt_turbulence = 0.007   -- intensity, *assumed* (methods.md: 0.5–1.5 % typical)
local function scaled_noise(set, scale)
  if scale == 1 then return set end
  local k = {}
  for _, s in ipairs(set:sources()) do k[s] = scale end
  return set:scaled(k)
end

-- The facilities -----------------------------------------------------------------

local function declares(rig, field)
  for _, f in ipairs(facility.declaration(rig)) do if f.name == field then return true end end
  return false
end
local has_axis = declares("tdt_fo", "axis")
-- the free-to-oscillate rig rolled for yaw (engineer fto's `axis`, when this
-- build has it)
local has_fto_axis = declares("tdt_fto", "axis")

local fo_base = facility.tdt_fo { mode = "motion", velocity = 60 * mps, mean_alpha = 4 * deg, amplitude = 10 * deg,
  frequency = 2 * Hz, cycles = 8, sample_rate = 1000 * Hz,
  noise = facility.tdt_fo_noise():with { turbulence = noise.dryden { intensity = tdt_turbulence } } }
local fto_base = facility.tdt_fto { velocity = 60 * mps, release_alpha = 12 * deg, duration = 6 * sec,
  sample_rate = 1000 * Hz,
  noise = facility.tdt_fto_noise():with { turbulence = noise.dryden { intensity = tdt_turbulence } } }
local vst_base = facility.vst { pose = "paper", duration = 8 * sec, sample_rate = 100 * Hz }
local msbs_base = facility.msbs and facility.msbs { velocity = 20 * mps, release_yaw = 8 * deg, duration = 3 * sec,
  wind = true, tare = true, sample_rate = 1000 * Hz }   -- tare: the wind-off release sid.msbs_yaw fits with it

local function tdt_scaled(f, scale)
  return scale == 1 and f or f:with { noise = scaled_noise(f.noise, scale) }
end
local function fto_scaled(f, scale)
  if scale == 1 then return f end
  -- the bearing's friction is an assumed error source too
  return f:with { noise = scaled_noise(f.noise, scale), ["friction.viscous"] = scale * f["friction.viscous"],
                  ["friction.coulomb"] = scale * f["friction.coulomb"] }
end

-- The error sources, as the report lists them: value and basis. No magnitude
-- here is a measurement of the facility itself: each is *assumed* (typical
-- practice or this simulator's choice); the basis says which.
local error_sources = {
  { "TDT (FO, FTO)", "balance", "0.1 % FS per component, white", "*assumed* (calibration practice 0.1–0.25 % FS, methods.md)" },
  { "TDT (FO, FTO)", "encoder", "0.01°, white", "*assumed* (docs/tdt.md §9)" },
  { "TDT (FO, FTO)", "q transducer", "0.05 % of 2 q̄, white", "*assumed* (typical scanner, methods.md)" },
  { "TDT (FO, FTO)", "turbulence", string.format("%.1f %% intensity, Dryden, L = 0.5 m", 100 * tdt_turbulence),
    "*assumed* (methods.md: 0.5–1.5 % typical; no TDT survey in the sources)" },
  { "TDT FTO", "bearing friction", "viscous 5e-5 N m s/rad, Coulomb 1e-4 N m", "*assumed* (docs/tdt.md §9)" },
  { "VST", "cameras", "0.2 px per dot centroid", "*assumed* (methods.md)" },
  { "VST", "fan", "4-blade tone, 1 % of q; lag 1 s", "*assumed* (docs/vst.md)" },
  { "VST", "airspeed operator", "command noise 0.05 m/s, delay 0.3 s, dead band 0.15 m", "*assumed* (docs/vst.md)" },
  { "VST", "release operator", "attitude 1σ: roll 30°, pitch and yaw 3°; rates 5°/s", "*assumed* (docs/vst.md)" },
  { "VST", "turbulence", "0.7 %, L = 1.5 m", "*assumed* (methods.md)" },
  { "VST", "air data", "T 0.1 K, dew point 0.2 K, p 5 Pa, q 0.05 % FS", "*assumed* (docs/vst.md)" },
  { "MSBS", "amplifiers", "input 0.02 A, output 0.01 A, ripple 0.1 % at 360 Hz", "*assumed* (docs/msbs.md)" },
  { "MSBS", "field map", "1e-5 T per reading, probe gain 0.2 %", "*assumed* (docs/msbs.md)" },
  { "MSBS", "EPS, cameras, q", "10 µm; 0.2 px; 0.1 % FS", "*assumed* (methods.md, docs/msbs.md)" },
  { "MSBS", "frame vibration", "2 µm at 29.5 Hz", "*assumed* (docs/msbs.md)" },
}

-- Estimators that are Lua functions of one VST/MSBS record: each is called
-- as fn(ds, i, state) and returns { param = { value, sigma } } (sigma: the
-- colour-corrected bound where the method gives one). `state` is the
-- estimator's own table for one loop (technique, truth, error scale), kept
-- in the loop's store file: the two-step's jerk densities are tuned by
-- maximum likelihood on the first run reduced and then held (as
-- scripts/vst_free_flight.lua does), and a resumed loop holds the same ones.
local function vs(e)
  return { e.value, e.std_error_colored == e.std_error_colored and e.std_error_colored or e.std_error }
end
local function coeffs_fits(coeffs)
  local m = sid.regression(coeffs, "Cm ~ 1 + alpha + qhat")
  local n = sid.regression(coeffs, "Cn ~ 1 + beta + rhat")
  return { Cma = vs(m.Cma), Cmq = vs(m.Cmq), Cnb = vs(n.Cnb), Cnr = vs(n.Cnr) }
end
-- The facility's own chain as the paper ran it: paper pose, untrimmed
-- Fourier end effects, measured dynamic pressure (issue 17's "paper chain").
local function vst_paper_chain(ds) return coeffs_fits(sid.free_flight(ds, { trim = 0, qbar = "measured" })) end
-- dynstab's smallest-RMSE VST reduction (docs/free_flight.md, "The VST
-- study"): least-squares pose, every channel smoothed at the highest of its
-- Wiener cutoffs (a low per-channel cutoff clips the pitch–yaw motion mixed
-- into the roll channel), default trim and q̄.
local function vst_ls_highest(ds) return coeffs_fits(sid.free_flight(ds, { cutoff = "highest" })) end
local function vst_two_step(ds, i, state)
  local opts = { formula = "Cm ~ 1 + alpha + qhat", samples = 20, seed = i + 1 }
  if state.q_rot then opts.q_rot, opts.q_trans = state.q_rot, state.q_trans end
  local fm, states, info = sid.two_step(ds, opts)
  if not state.q_rot then state.q_rot, state.q_trans = info.q_rot, info.q_trans end
  local n = sid.regression(states, "Cn ~ 1 + beta + rhat")
  return { Cma = vs(fm.Cma), Cmq = vs(fm.Cmq), Cnb = vs(n.Cnb), Cnr = vs(n.Cnr) }
end
-- The MSBS facility's own reduction: the grey-box 1-DOF yaw model fitted
-- jointly to the wind-on release and its wind-off tare (sid.msbs_yaw,
-- sid/output_error/oe_yaw.c), its defaults: the bounds carry the input
-- noise by 20 bootstrap refits, each with a budget of Ipopt iterations (no
-- CPU limit, so the tables do not depend on the machine's load). restart
-- = false keeps each run to one local solve: a right MSBS fit converges
-- without one (the residual check measures the camera's noise on its
-- frames, docs/msbs.md §11), and a restart's global search would only add
-- cost to the Sobol design's noisiest runs.
local function msbs_facility(ds)
  local fit = sid.msbs_yaw(ds, { restart = false })
  return { Cnb = vs(fit.Cnb), Cnr = vs(fit.Cnr) }
end
-- The two-step method on the MSBS record as a facility has it: the
-- magnetic moment from the recorded currents through the rig's field maps
-- (`magnetic = "maps"`, the default for MSBS records), cameras and EPS.
local function msbs_two_step(ds, i, state)
  local opts = { formula = "Cn ~ 1 + beta + rhat", samples = 20, seed = i + 1 }
  if state.q_rot then opts.q_rot, opts.q_trans = state.q_rot, state.q_trans end
  local fit, _, info = sid.two_step(ds, opts)
  if not state.q_rot then state.q_rot, state.q_trans = info.q_rot, info.q_trans end
  return { Cnb = vs(fit.Cnb), Cnr = vs(fit.Cnr) }
end

-- The reference a linear fit is judged against, per run, from the truth
-- channels of a free-flight record: the rate²-weighted effective damping.
local function record_reference(ds, diameter)
  local a, b, q, r = ds.alpha, ds.beta, ds.q, ds.r
  local V = ds.V_true or ds.V
  local aT, qh, rh = {}, {}, {}
  for i = 1, #a do
    aT[i] = math.acos(math.max(-1, math.min(1, math.cos(a[i]) * math.cos(b[i]))))
    qh[i] = q[i] * diameter / (2 * V[i])
    rh[i] = r[i] * diameter / (2 * V[i])
  end
  return { Cma = -0.17, Cnb = 0.17, Cmq = rate_weighted(aT, qh), Cnr = rate_weighted(aT, rh) }
end

-- The free-to-oscillate reference: the noise-free decay's rate²-weighted
-- damping (the rig's own angle; the bearing only changes how the amplitude
-- decays, not which Cmq(αT) the flow gives at each angle).
local fto_reference_cache = {}
local function fto_reference(fac, scale, yaw)
  local key = tostring(scale) .. (yaw and " yaw" or "")
  if fto_reference_cache[key] then return fto_reference_cache[key] end
  local ds = fac:with { noise = noise.none() }:run { body = capsule, aero = nonlinear, seed = seed }
  -- the rolled rig swings the model in sideslip: its angle channel (alpha,
  -- the rig's θ) is then β
  local a, t = ds.alpha, ds.t
  local aT, rate = {}, {}
  for i = 2, #a - 1 do
    aT[#aT + 1] = math.abs(a[i])
    rate[#rate + 1] = (a[i + 1] - a[i - 1]) / (t[i + 1] - t[i - 1])
  end
  local c = rate_weighted(aT, rate)
  fto_reference_cache[key] = c
  return c
end

-- The techniques ----------------------------------------------------------------
-- kind "campaign": a facility spec run by campaign.monte_carlo with C
-- estimators; kind "loop": a Lua loop over runs with Lua estimators.
-- `map` renames a rig's pitch-plane estimate for the rolled (yaw) rigs when
-- the facility reports it that way (not needed: the rolled rigs give Cn, β, r̂).

local regression_pitch = sid.method.regression("Cm ~ 1 + alpha + qhat")
local techniques = {
  { name = "TDT FO motion", kind = "campaign", base = fo_base, scale_fn = tdt_scaled, seed = seed, occupancy_s = 120,
    estimators = { { key = "regression", label = "regression", method = regression_pitch, params = { "Cma", "Cmq" } },
                   { key = "integration", label = "integration", method = sid.method.integration(), params = { "Cmq" } } },
    reference = function(fac, p) return p == "Cmq" and cmq_planar(fac.mean_alpha, fac.amplitude) or truth_value[p] end },
  { name = "TDT FO torque", kind = "campaign", base = fo_base:with { mode = "torque" }, scale_fn = tdt_scaled,
    seed = seed + 3, occupancy_s = 120,
    estimators = { { key = "regression", label = "regression", method = regression_pitch, params = { "Cma", "Cmq" } } },
    reference = function(fac, p) return p == "Cmq" and cmq_planar(fac.mean_alpha, fac.amplitude) or truth_value[p] end },
  { name = "TDT FTO", kind = "campaign", base = fto_base, scale_fn = fto_scaled, seed = seed, occupancy_s = 120,
    runs = function(counts) return { counts.fto, counts.scaled_fto } end,
    estimators = { { key = "decay_envelope", label = "decay envelope", method = sid.method.decay_envelope(),
                     params = { "Cma", "Cmq" } },
                   -- the bearing's Coulomb friction modelled: the half-cycle amplitude
                   -- recurrence, whose residuals are the turbulence's new forcing in each
                   -- half cycle (independent), instead of ln|peak| against t, whose
                   -- residuals accumulate it (docs/flagship.md §4)
                   { key = "decay_envelope_coulomb", label = "decay envelope (Coulomb)",
                     method = sid.method.decay_envelope { coulomb = true }, params = { "Cma", "Cmq" } },
                   { key = "output_error", label = "output error", method = sid.method.output_error { global = false, restart = false, max_iterations = 30 },
                     params = { "Cma", "Cmq" } } },
    reference = function(fac, p, scale) return p == "Cmq" and fto_reference(fac, scale) or truth_value[p] end },
}
if has_axis then
  local regression_yaw = sid.method.regression("Cn ~ 1 + beta + rhat")
  techniques[#techniques + 1] = {
    name = "TDT FO motion, yaw", kind = "campaign", base = fo_base:with { axis = "yaw" }, scale_fn = tdt_scaled,
    seed = seed + 10, occupancy_s = 120,
    estimators = { { key = "regression", label = "regression", method = regression_yaw, params = { "Cnb", "Cnr" } } },
    reference = function(fac, p) return p == "Cnr" and cmq_planar(fac.mean_alpha, fac.amplitude) or truth_value[p] end }
end
if has_fto_axis then
  techniques[#techniques + 1] = {
    name = "TDT FTO, yaw", kind = "campaign", base = fto_base:with { axis = "yaw" }, scale_fn = fto_scaled, seed = seed + 11,
    occupancy_s = 120, runs = function(counts) return { counts.fto, counts.scaled_fto } end,
    estimators = { { key = "decay_envelope", label = "decay envelope", method = sid.method.decay_envelope(),
                     params = { "Cnb", "Cnr" } },
                   { key = "decay_envelope_coulomb", label = "decay envelope (Coulomb)",
                     method = sid.method.decay_envelope { coulomb = true }, params = { "Cnb", "Cnr" } } },
    reference = function(fac, p, scale) return p == "Cnr" and fto_reference(fac, scale, true) or truth_value[p] end }
end
techniques[#techniques + 1] = {
  name = "VST free flight", kind = "loop", body = capsule, seed = seed + 5, occupancy_s = 180,
  make = function(scale) return vst_base:with { noise = scaled_noise(vst_base.noise, scale) } end,
  estimators = {
    { label = "paper chain (paper pose)", params = { "Cma", "Cmq", "Cnb", "Cnr" }, fn = vst_paper_chain, pose = "paper" },
    { label = "chain (least-squares pose, one cutoff)", params = { "Cma", "Cmq", "Cnb", "Cnr" }, fn = vst_ls_highest,
      pose = "least_squares" },
    { label = "two-step", params = { "Cma", "Cmq", "Cnb", "Cnr" }, fn = vst_two_step, pose = "least_squares" } } }
if msbs_base then
  techniques[#techniques + 1] = {
    name = "MSBS", kind = "loop", body = capsule_ms, seed = seed + 6, occupancy_s = 60,
    make = function(scale) return msbs_base:with { noise = scaled_noise(msbs_base.noise, scale) } end,
    estimators = { { label = "facility (grey-box yaw)", params = { "Cnb", "Cnr" }, fn = msbs_facility },
                   { label = "two-step (field maps)", params = { "Cnb", "Cnr" }, fn = msbs_two_step } } }
end

-- Running a technique: one call per (technique, truth, error scale), cached
-- so the narrative sections and the comparison share the runs. --------------

-- Figures of merit of estimates against per-run references.
local function merit(values, sigmas, refs)
  local n = #values
  if n == 0 then return nil end
  local m, mr = 0, 0
  for i = 1, n do m = m + values[i]; mr = mr + refs[i] end
  m, mr = m / n, mr / n
  local s2, e2, covered, sig2 = 0, 0, 0, 0
  for i = 1, n do
    s2 = s2 + (values[i] - m) ^ 2
    e2 = e2 + (values[i] - refs[i]) ^ 2
    sig2 = sig2 + sigmas[i] ^ 2
    if math.abs(values[i] - refs[i]) <= 2 * sigmas[i] then covered = covered + 1 end
  end
  local std = n > 1 and math.sqrt(s2 / (n - 1)) or 0 / 0
  -- the bounds judged: coverage below 95 % by more than 3 binomial standard
  -- deviations for n runs is a shortfall (the reported σ is too small); a
  -- scatter under half the rms reported σ makes the bounds merely wide
  local coverage = covered / n
  local band = 3 * math.sqrt(0.95 * 0.05 / n)
  local sigma_ratio = std / math.sqrt(sig2 / n)
  local bounds = coverage < 0.95 - band and "short" or (sigma_ratio < 0.5 and "wide" or "ok")
  return { mean = m, reference = mr, std = std, bias_pct = 100 * (m - mr) / math.abs(mr), rmse = math.sqrt(e2 / n),
           coverage = coverage, n = n, sigma_ratio = sigma_ratio, bounds = bounds, band = band }
end

-- One row of the comparison table: the figures of merit (nil when no run
-- gave an estimate, so the row is left out) with what it is and what it cost.
local function table_row(values, sigmas, refs, tech, e, p, truth, scale, nruns, nfail, cpu_s)
  local mrow = merit(values, sigmas, refs)
  if not mrow then return nil end
  mrow.technique, mrow.method, mrow.name, mrow.truth_model, mrow.scale = tech.name, e.label, p, truth.key, scale
  mrow.runs, mrow.failed = nruns, nfail
  mrow.cpu_s = cpu_s
  mrow.occupancy_min = tech.occupancy_s * nruns / 60
  mrow.values = values
  return mrow
end

local results = {}   -- results[tech][truth][scale] = { rows = {...}, raw = ... }

-- Runs per campaign or loop for a technique at an error scale, with the
-- counts of the quick (N_quick) or the full (N_full) study.
local function run_count(tech, scale, counts)
  local c = tech.kind == "campaign" and { counts.tdt, counts.scaled_tdt } or { counts.free, counts.scaled_free }
  if tech.runs then c = tech.runs(counts) end
  return scale == 1 and c[1] or c[2]
end
local function full_count(tech, scale) return run_count(tech, scale, N_full) end

local function run_campaign(tech, truth, scale, nruns)
  local fac = tech.scale_fn(tech.base, scale)
  local est, keys = {}, {}
  for _, e in ipairs(tech.estimators) do est[e.key] = e.method; keys[#keys + 1] = e.key end
  local mc = campaign.monte_carlo { facility = fac, body = capsule, aero = truth.aero, runs = nruns, seed = tech.seed,
                                    estimators = est }
  local store, cpu_file
  if use_store then
    local id = fnv(mc.spec)
    store = string.format("%s/%s.sqlite", store_dir, id)
    cpu_file = string.format("%s/%s.cpu.lua", store_dir, id)
  end
  note("%s, %s truth, errors x%g: %d runs%s", tech.name, truth.key, scale, nruns, store and (" (store " .. store .. ")") or "")
  local t0 = os.clock()
  local res = mc:run { progress = progress, store = store }
  local cpu = os.clock() - t0
  -- CPU per run, kept with the store so a resumed campaign still reports
  -- what its runs cost when they were computed.
  local per_run = res.computed > 0 and cpu / res.computed or nil
  account(string.format("%s, %s truth, x%g", tech.name, truth.key, scale), res.computed, cpu, true,
          full_count(tech, scale))
  if cpu_file then
    local c = load_cache(cpu_file)
    if per_run then c.per_run = per_run; save_cache(cpu_file, c) else per_run = c.per_run end
  end
  per_run = per_run or 0 / 0
  local out_rows = {}
  for _, e in ipairs(tech.estimators) do
    for _, p in ipairs(e.params) do
      local values, sigmas, refs = {}, {}, {}
      for i = 1, res.runs do
        local fit = #keys > 1 and res:estimates(i, e.key) or res:estimates(i)
        if fit and fit[p] and fit[p].value == fit[p].value then
          values[#values + 1] = fit[p].value
          local s = fit[p].std_error_colored
          sigmas[#sigmas + 1] = (s == s and s) or fit[p].std_error
          refs[#refs + 1] = truth.key == "linear" and truth_value[p] or tech.reference(fac, p, scale)
        end
      end
      out_rows[#out_rows + 1] = table_row(values, sigmas, refs, tech, e, p, truth, scale, nruns, nruns - #values,
                                          per_run * nruns)
    end
  end
  return { rows = out_rows, result = res, facility = fac }
end

local function run_loop(tech, truth, scale, nruns)
  local fac = tech.make(scale)
  local facs, by_pose = {}, {}
  for _, e in ipairs(tech.estimators) do
    if e.pose then by_pose[e.pose] = by_pose[e.pose] or fac:with { pose = e.pose } end
    facs[e] = e.pose and by_pose[e.pose] or fac
  end
  local cache_file = use_store and string.format("%s/%s.lua", store_dir,
    fnv(table.concat({ tech.name, truth.key, tostring(scale), tostring(fac), tostring(truth.aero), tostring(tech.seed) }, "|")))
  local cache = cache_file and load_cache(cache_file) or {}
  cache.runs = cache.runs or {}
  note("%s, %s truth, errors x%g: %d runs%s", tech.name, truth.key, scale, nruns,
       cache_file and string.format(" (%d kept in %s)", #cache.runs, cache_file) or "")
  cache.state = cache.state or {}
  local example
  local loop_cpu0, computed = os.clock(), 0
  -- A run is kept per estimator: an estimator added to the study (or one
  -- whose reduction failed to run at all) is computed on the kept runs
  -- without redoing the others.
  for i = 0, nruns - 1 do
    local run = cache.runs[i + 1] or { est = {}, cpu = {}, failed = {}, sim_cpu = {} }
    run.sim_cpu = run.sim_cpu or {}
    local ds_by_fac, changed = {}, false
    for _, e in ipairs(tech.estimators) do
      if run.est[e.label] == nil and run.failed[e.label] == nil then
        changed = true
        cache.state[e.label] = cache.state[e.label] or {}
        local t0 = os.clock()
        local ok, err = pcall(function()
          local f = facs[e]
          local ds = ds_by_fac[f]
          if not ds then
            local ts = os.clock()
            ds = f:run { body = tech.body, aero = truth.aero, seed = tech.seed, run_index = i }
            ds_by_fac[f] = ds
            run.sim_cpu[e.pose or "record"] = os.clock() - ts
            if i == 0 then example = example or ds end
            run.ref = run.ref or record_reference(ds, tech.body.diameter)
          end
          t0 = os.clock()
          run.est[e.label] = e.fn(ds, i, cache.state[e.label])
        end)
        run.cpu[e.label] = os.clock() - t0
        if not ok then run.failed[e.label] = tostring(err) end
      end
    end
    if changed then
      computed = computed + 1
      cache.runs[i + 1] = run
      save_cache(cache_file, cache)
      if progress and (i + 1) % math.max(1, nruns // 10) == 0 then
        note("  %s: %d of %d runs", tech.name, i + 1, nruns)
      end
    end
  end
  account(string.format("%s, %s truth, x%g", tech.name, truth.key, scale), computed, os.clock() - loop_cpu0, false,
          full_count(tech, scale))
  -- a resumed loop still shows run 0 (the record is cheap to simulate again)
  if not example then
    example = facs[tech.estimators[1]]:run { body = tech.body, aero = truth.aero, seed = tech.seed, run_index = 0 }
  end
  local out_rows, failures = {}, {}
  for _, e in ipairs(tech.estimators) do
    local cpu, nfail = 0, 0
    for i = 1, nruns do
      -- the answer's cost: its reduction and the simulation of its record
      cpu = cpu + (cache.runs[i].cpu[e.label] or 0) + (cache.runs[i].sim_cpu[e.pose or "record"] or 0)
      if cache.runs[i].failed[e.label] then
        nfail = nfail + 1
        failures[#failures + 1] = string.format("run %d, %s: %s", i - 1, e.label, cache.runs[i].failed[e.label])
      end
    end
    for _, p in ipairs(e.params) do
      local values, sigmas, refs = {}, {}, {}
      for i = 1, nruns do
        local r = cache.runs[i]
        local v = r.est[e.label] and r.est[e.label][p]
        if v and v[1] == v[1] and v[2] == v[2] then
          values[#values + 1], sigmas[#sigmas + 1] = v[1], v[2]
          refs[#refs + 1] = truth.key == "linear" and truth_value[p] or r.ref[p]
        end
      end
      out_rows[#out_rows + 1] = table_row(values, sigmas, refs, tech, e, p, truth, scale, nruns, nfail, cpu)
    end
  end
  return { rows = out_rows, example = example, failures = failures }
end

local function run_technique(tech, truth, scale)
  results[tech.name] = results[tech.name] or {}
  results[tech.name][truth.key] = results[tech.name][truth.key] or {}
  local slot = results[tech.name][truth.key]
  if slot[scale] then return slot[scale] end
  local nruns = run_count(tech, scale, N)
  slot[scale] = tech.kind == "campaign" and run_campaign(tech, truth, scale, nruns) or run_loop(tech, truth, scale, nruns)
  return slot[scale]
end

-- The report ----------------------------------------------------------------------

local r = report.new { title = "dynstab flagship study: one capsule through every technique" }
r:text(string.format([[
Which facility and technique should measure the dynamic stability
derivatives of the 8-inch Stardust capsule? Each technique — the Transonic
Dynamics Tunnel's forced oscillation (FO, motion and torque modes) and
free-to-oscillate (FTO), the FO rig with the model rolled 90° on the sting
(yaw), the Vertical Spin Tunnel's free flight and the magnetic suspension's
yaw release — is simulated with a known truth, its measurements corrupted by
the facility's error sources (tunnel turbulence included), reduced the way
the facility does and by dynstab's best method, and the estimates compared
with the truth over Monte Carlo campaigns (%d runs per TDT campaign, %d for
the free-to-oscillate, %d per free-flight technique, seed %d).

Two truths: the **linear** capsule (Cmα = −0.17 /rad, Cmq = −0.025,
Cnβ = 0.17, Cnr = −0.025) and a **nonlinear capsule** whose damping is
Cmq(αT) = C0 [1 − (αT/αz)²] with C0 = %.3g, αz = %.3g° (in pitch and yaw):
destabilising below αz, with a free limit cycle near 2αz = %.3g° like
Stardust's. A linear fit to the nonlinear truth is judged against the
**effective derivative** at the test's motion (section 4).

The source paper reports a mean Cmq of −0.0248 for both FO data sets and
−0.0023 for FTO, against a truth of −0.025.]], N.tdt, N.fto, N.free, seed, C0, alpha_z / deg, 2 * alpha_z / deg))

r:text "## 1. Error sources\n\nEvery source is on in every run of the study (the TDT's tunnel turbulence too). No magnitude is a measurement of the facility: each is *assumed*, on the basis given; section 7 repeats the study with all of them halved and all doubled."
local es_rows = {}
for _, e in ipairs(error_sources) do es_rows[#es_rows + 1] = { facility = e[1], source = e[2], value = e[3], basis = e[4] } end
r:table(es_rows, { caption = "Error sources on by default in the study, with their magnitudes and basis.",
  columns = { "facility", "source", "value", "basis" } })

-- 2. One forced-oscillation run ----------------------------------------------

r:text [[
## 2. Forced oscillation: one run

The sting drives the model in pitch, α = α0 + A sin ωt (α0 = 4°, A = 10°,
2 Hz, 8 cycles, 1 kHz sampling). The balance measures the total loads; the
wind-off companion run with the same motion is subtracted (the tare removes
gravity and inertia) and the remainder is reduced to coefficients. The
tunnel's turbulence tilts the relative wind (w′/V) and changes the speed (u′).]]
local ds = fo_base:run { body = capsule, aero = linear, seed = seed }
print(ds)
r:figure(plot.time(ds, { "alpha" }, { panel2 = { "Cm" }, units = { alpha = "deg" },
  title = "FO run 0: motion and reduced pitching moment" }),
  { caption = "Angle of attack (top) and the tared, reduced pitching-moment coefficient (bottom), turbulence on." })
local fit = sid.regression(ds, "Cm ~ 1 + alpha + qhat")
print(fit)
r:table(fit, { caption = "Linear dynamic derivative model by regression, run 0 (value ± conventional standard error)." })

-- 3. The techniques, linear truth --------------------------------------------

local function section_rows(tech_name, truth_key)
  local rows = {}
  for _, c in ipairs(results[tech_name][truth_key][1].rows) do
    rows[#rows + 1] = { method = c.method, name = c.name, reference = c.reference, mean = c.mean, std = c.std,
      ["bias %"] = c.bias_pct, rmse = c.rmse, ["±2σ cover"] = c.coverage, ["std/σ"] = c.sigma_ratio, bounds = c.bounds, n = c.n }
  end
  return rows
end
local cols = { "method", "name", "reference", "mean", "std", "bias %", "rmse", "±2σ cover", "std/σ", "bounds", "n" }

r:text [[
## 3. The techniques with the linear truth

Each technique's campaign; *coverage* is the fraction of runs whose ±2σ
interval (colour-corrected where the method gives one) contains the
reference: near 95 % when the reported uncertainty is honest.]]
for _, tech in ipairs(techniques) do
  local res = run_technique(tech, truths[1], 1)
  r:text("### " .. tech.name)
  r:table(section_rows(tech.name, "linear"), { caption = string.format("%s, linear truth, %d runs.", tech.name,
    res.rows[1] and res.rows[1].runs or 0), columns = cols })
  if tech.name == "TDT FO motion" then
    r:figure(plot.histogram(res.result.regression.Cmq, { truth = -0.025, xlabel = "Cmq",
      title = "FO motion: Cmq by regression" }),
      { caption = "Regression estimates of Cmq with the truth (dashed) and a normal fit; the spread is the turbulence's." })
  elseif tech.name == "TDT FTO" then
    r:figure(plot.histogram(res.result.output_error.Cmq, { truth = -0.025, xlabel = "Cmq",
      title = "FTO: Cmq by output error" }),
      { caption = "Output-error estimates of Cmq (joint fit with the wind-off decay) with the truth (dashed)." })
  elseif res.example then
    local ex = res.example
    if ex.RY then
      r:figure(plot.time(ex, { "RY", "RZ" }, { panel2 = { "Q" }, title = "VST run 0: pitch and yaw, measured q" }),
        { caption = "The recovered attitude and the probe's dynamic pressure with the fan tone." })
    elseif ex.cam_psi then
      r:figure(plot.time(ex, { "cam_psi" }, { panel2 = { "I_scs_1" }, units = { cam_psi = "deg" },
        title = "MSBS run 0: yaw from the cameras, a saddle-coil current" }),
        { caption = "The compass-needle yaw oscillation after release and the controller's response in one coil." })
    end
  end
  if res.failures and #res.failures > 0 then
    r:text(string.format("Failed reductions: %d (first: %s).", #res.failures, res.failures[1]))
  end
end
if not msbs_base then
  r:text "This build of dynstab has no `facility.msbs`: the MSBS rows are missing from the comparison."
end

-- The paper's two FO data sets: data set 2 draws the conditions per run.
r:text [[
### The paper's FO data set 2

Data set 1 is the FO motion campaign above (constant conditions). Data set 2
draws the mean angle, amplitude and frequency from normal distributions for
every run (α0 ~ N(4°, 2°), A ~ N(10°, 1°), f ~ N(2, 0.2) Hz), reduced by
regression, integration and the specific point method.]]
local set2 = campaign.monte_carlo { facility = fo_base, body = capsule, aero = linear, runs = N.tdt, seed = seed + 1,
  vary = { mean_alpha = dist.normal(4 * deg, 2 * deg), amplitude = dist.normal(10 * deg, 1 * deg),
           frequency = dist.normal(2 * Hz, 0.2 * Hz) },
  estimators = { regression = regression_pitch, integration = sid.method.integration(),
                 specific_point = sid.method.specific_point() } }
local set2_cpu0 = os.clock()
local set2_res = set2:run { progress = progress, store = use_store and string.format("%s/%s.sqlite", store_dir, fnv(set2.spec)) or nil }
account("TDT FO motion, data set 2", set2_res.computed, os.clock() - set2_cpu0, true, N_full.tdt)
local s2 = set2_res:summary()
print(s2)
r:table(s2, { caption = string.format("Data set 2 (conditions varied), %d runs, linear truth.", N.tdt) })
r:figure(plot.scatter(set2_res.inputs.mean_alpha, set2_res.regression.Cmq, { xunit = "deg", xlabel = "mean alpha",
  ylabel = "Cmq", label = "runs", title = "FO data set 2: Cmq against the drawn mean angle" }),
  { caption = "No trend with the mean angle: the linear truth's damping does not depend on it." })

-- 4. The nonlinear truth -------------------------------------------------------

r:text(string.format([[
## 4. The nonlinear capsule

The same campaigns with Cmq(αT) = C0 [1 − (αT/αz)²]. A linear model fitted
to these records measures an **effective** damping that depends on the
motion, so each estimate is judged against the reference for its own run
(docs/flagship.md §2 derives it; `tests/lua/test_effective_damping.lua`
checks it against noise-free runs):

- a planar oscillation α = α0 + A sin ωt: Cmq,eff = C0 [1 − (α0² + A²/4)/αz²]
  — the energy-equivalent (and least-squares) damping; at the FO condition
  (α0 = 4°, A = 10°) it is **%.5f**; with α0 = 0 it vanishes at A = 2αz, the
  limit cycle;
- any other record (the FTO decay, the free flights): the rate²-weighted
  mean of Cmq(αT(t)) over the record, from the run's true motion
  (a circular coning at constant αT gives C0 [1 − αT²/αz²]).

Cmα and Cnβ stay linear (−0.17 and 0.17).]], cmq_planar(4 * deg, 10 * deg)))
for _, tech in ipairs(techniques) do
  run_technique(tech, truths[2], 1)
  r:table(section_rows(tech.name, "nonlinear"), { caption = string.format(
    "%s, nonlinear truth: `reference` is the mean of the runs' effective derivatives.", tech.name), columns = cols })
end

-- 5. The comparison and the answer -------------------------------------------

local paper = { ["TDT FO motion/Cmq"] = "−0.0248", ["TDT FTO/Cmq"] = "−0.0023", ["VST free flight/Cmq"] = "≈ −0.0001",
                ["VST free flight/Cma"] = "−0.0039/deg (−0.223/rad)", ["MSBS/Cnb"] = "not achieved", ["MSBS/Cnr"] = "not achieved" }
local params = { "Cma", "Cmq", "Cnb", "Cnr" }
local function comparison_at(scale)
  local rows = {}
  for _, truth in ipairs(truths) do
    for _, tech in ipairs(techniques) do
      local res = run_technique(tech, truth, scale)
      for _, c in ipairs(res.rows) do rows[#rows + 1] = c end
    end
  end
  return rows
end
local comparison = comparison_at(1)

-- Numbers as the table shows them: the recommendation quotes these very
-- strings, so its numbers are the table's (checked below and by the test).
local function f3(x) return string.format("%.3g", x) end
local function pct(x) return string.format("%.1f", x) end
local function cov(x) return string.format("%.0f %%", 100 * x) end

local table_rows = {}
for _, c in ipairs(comparison) do
  table_rows[#table_rows + 1] = { truth = c.truth_model, technique = c.technique, method = c.method, name = c.name,
    reference = f3(c.reference), mean = f3(c.mean), std = f3(c.std), ["bias %"] = pct(c.bias_pct), rmse = f3(c.rmse),
    ["±2σ cover"] = cov(c.coverage), ["std/σ"] = string.format("%.2f", c.sigma_ratio),
    bounds = c.bounds == "short" and "short ✗" or c.bounds, runs = string.format("%d", c.runs), ["tunnel min"] = string.format("%.0f", c.occupancy_min),
    ["CPU s"] = string.format("%.1f", c.cpu_s), paper = c.truth_model == "linear" and paper[c.technique .. "/" .. c.name] or "" }
end
if not has_fto_axis then
  -- the row the study cannot fill, shown rather than dropped
  local row = { truth = "both", technique = "TDT FTO, yaw", method = "not available: FTO rig has no yaw axis", name = "Cnb, Cnr" }
  for _, k in ipairs { "reference", "mean", "std", "bias %", "rmse", "±2σ cover", "std/σ", "bounds", "runs", "tunnel min", "CPU s", "paper" } do
    row[k] = "—"
  end
  table_rows[#table_rows + 1] = row
end
r:text [[
## 5. Which facility should I book?

Every technique and method, one row per truth and derivative: the reference
(the truth; for the nonlinear capsule the mean effective derivative of the
runs), the mean of the estimates, their scatter, bias, RMSE against each
run's reference and the fraction of runs whose ±2σ bound holds it, with the
cost of the answer — runs, tunnel occupancy (*assumed* per run: forced
oscillation and free-to-oscillate 2 min with their wind-off runs, a VST drop
3 min, an MSBS release 1 min) and the simulation's CPU time — and, where it
reports one, the source paper's mean. `std/σ` is the scatter over the rms
reported standard error (1 when the bounds are honest); `bounds` is
**short ✗** when the coverage falls below 95 % by more than three binomial
standard deviations for the run count (the reported σ is too small: such a
row's ±2σ interval must not be quoted as a 95 % interval), *wide* when the
scatter is under half the reported σ, *ok* otherwise.]]
r:table(table_rows, { caption = "One capsule, two truths, every technique (per-rad derivatives).",
  columns = { "truth", "technique", "method", "name", "reference", "mean", "std", "bias %", "rmse", "±2σ cover", "std/σ", "bounds", "runs",
              "tunnel min", "CPU s", "paper" } })

-- The shortfalls, listed (not only marked in the table).
do
  local short = {}
  for _, c in ipairs(comparison) do
    if c.bounds == "short" then
      short[#short + 1] = string.format("%s %s (%s, %s truth): coverage %s, std/σ %.2f", c.technique, c.name, c.method,
        c.truth_model, cov(c.coverage), c.sigma_ratio)
    end
  end
  r:text(#short == 0 and "No row's bounds fall short of their coverage." or string.format(
    "**Coverage shortfalls** (%d of %d rows; docs/flagship.md §4 explains the free-to-oscillate ones): %s.",
    #short, #comparison, table.concat(short, "; ")))
end

-- The recommendation, from the table: per truth and derivative, the
-- technique and method with the smallest RMSE among those whose bounds are
-- not short (coverage no lower than 3σ below 95 % for its run count).
local function recommend(rows)
  local rec = {}
  for _, truth in ipairs(truths) do
    rec[truth.key] = {}
    for _, p in ipairs(params) do
      local best, best_any
      for _, c in ipairs(rows) do
        if c.truth_model == truth.key and c.name == p and c.rmse == c.rmse then
          local honest = c.bounds ~= "short"
          if honest and (not best or c.rmse < best.rmse) then best = c end
          if not best_any or c.rmse < best_any.rmse then best_any = c end
        end
      end
      rec[truth.key][p] = { best = best, any = best_any }
    end
  end
  return rec
end
local recommendation = recommend(comparison)
local lines = {}
for _, truth in ipairs(truths) do
  for _, p in ipairs(params) do
    local b, a = recommendation[truth.key][p].best, recommendation[truth.key][p].any
    if b then
      lines[#lines + 1] = string.format("- **%s**, %s truth: %s (%s) — RMSE %s (%s %% of the reference), bias %s %%, coverage %s over %d runs%s.",
        p, truth.key, b.technique, b.method, f3(b.rmse), pct(100 * b.rmse / math.abs(b.reference)), pct(b.bias_pct), cov(b.coverage), b.runs,
        b.bounds == "wide" and string.format(" (its bounds are wide: std/σ %.2f, so its ±2σ interval overstates the error)", b.sigma_ratio) or "")
      if a ~= b then
        lines[#lines + 1] = string.format("  The smallest RMSE overall is %s (%s, %s), but its bounds are not honest (coverage %s).",
          a.technique, a.method, f3(a.rmse), cov(a.coverage))
      end
    elseif a then
      lines[#lines + 1] = string.format("- **%s**, %s truth: no technique's bounds were honest; the smallest RMSE is %s (%s, %s, coverage %s).",
        p, truth.key, a.technique, a.method, f3(a.rmse), cov(a.coverage))
    end
  end
end
r:text("**The answer, computed from the table above** (smallest RMSE among the estimators whose bounds are not short: ±2σ coverage no more than three binomial standard deviations below 95 % for its run count):\n\n" ..
  table.concat(lines, "\n"))
for _, l in ipairs(lines) do print(l) end

-- Checks the tests rely on (the script runs under ctest in the quick
-- variant): every technique has rows for both truths, no cell is missing or
-- NaN, and each recommended row is a row of the table with the same numbers.
for _, tech in ipairs(techniques) do
  for _, truth in ipairs(truths) do
    local found = false
    for _, c in ipairs(comparison) do found = found or (c.technique == tech.name and c.truth_model == truth.key) end
    assert(found, "the comparison has no row for " .. tech.name .. " with the " .. truth.key .. " truth")
  end
end
for _, c in ipairs(comparison) do
  for _, k in ipairs { "reference", "mean", "std", "bias_pct", "rmse", "coverage", "cpu_s", "occupancy_min" } do
    assert(type(c[k]) == "number" and c[k] == c[k] and math.abs(c[k]) < math.huge,
      string.format("%s %s %s (%s truth): %s is %s", c.technique, c.method, c.name, c.truth_model, k, tostring(c[k])))
  end
end
for tk, per in pairs(recommendation) do
  for p, rec in pairs(per) do
    for _, which in ipairs { rec.best, rec.any } do
      local row
      for i, c in ipairs(comparison) do if c == which then row = table_rows[i] end end
      assert(row, "the recommendation for " .. p .. " (" .. tk .. ") is not a row of the table")
      assert(row.rmse == f3(which.rmse) and row["±2σ cover"] == cov(which.coverage),
        "the recommendation's numbers for " .. p .. " differ from its table row")
    end
  end
end

-- 6. Yaw from the TDT ------------------------------------------------------------

if has_axis then
  r:text [[
## 6. Yaw from the TDT rigs

For the yaw rows the model is rolled 90° on the sting (`axis = "yaw"`), as
tunnels do: the rig's pitch oscillation becomes a yaw oscillation of the
model, β = θ and r = −θ̇, and the balance's pitch-plane loads are the
model's side force and yawing moment. The facility reduces them to body
axes (Cn, CY with β and r̂), so the same regression `Cn ~ 1 + beta + rhat`
gives Cnβ and Cnr; `tests/c/test_tdt_fo.c` checks that a rolled run of a
model whose yaw derivatives carry the pitch values gives the pitch run's
numbers on the yaw channels.]]
  r:text(has_fto_axis and [[
The free-to-oscillate rig is rolled the same way (`facility.tdt_fto{ axis =
"yaw" }`): the model swings free in yaw on the pivot, the angle channel is
β, and the decay envelope reports Cnβ and Cnr from the decay's frequency and
rate (both variants, as in pitch). The output error is not run on the yaw
decays: it is the pitch fit on the rolled record, with the same optimistic
bounds under turbulence, and it would be the study's largest single cost.]]
    or "The free-to-oscillate rig is **not available** rolled: this build's `facility.tdt_fto` has no `axis` field (FTO rig has no yaw axis).")
else
  r:text "## 6. Yaw from the TDT rigs\n\nThis build's `facility.tdt_fo` has no `axis` field: the TDT gives no yaw rows."
end

-- 7. Sensitivity of the answer to the assumed magnitudes ----------------------

r:text(string.format([[
## 7. How the answer depends on the assumed error magnitudes

Every error source above is *assumed*, so the study is repeated with all of
their magnitudes halved and all doubled (the FTO bearing friction too; %d
runs per TDT campaign, %d for the free-to-oscillate, %d per free-flight
technique) and the recommendation
computed again the same way.]], N.scaled_tdt, N.scaled_fto, N.scaled_free))
local sens_rows = {}
local recs = { [1] = recommendation }
for _, scale in ipairs { 0.5, 2 } do
  recs[scale] = recommend(comparison_at(scale))
end
for _, truth in ipairs(truths) do
  for _, p in ipairs(params) do
    local row = { truth = truth.key, name = p }
    for _, scale in ipairs { 0.5, 1, 2 } do
      local rec = recs[scale][truth.key][p]
      local c = rec.best or rec.any
      row["x" .. scale] = c and string.format("%s (%s): RMSE %s%s", c.technique, c.method, f3(c.rmse),
        rec.best and "" or ", bounds not honest") or "none"
    end
    sens_rows[#sens_rows + 1] = row
  end
end
r:table(sens_rows, { caption = "The recommended technique (method, RMSE) with every assumed error magnitude halved (x0.5), as documented (x1) and doubled (x2).",
  columns = { "truth", "name", "x0.5", "x1", "x2" } })
local changed = 0
for _, row in ipairs(sens_rows) do
  local function tech_of(s) return (s:match("^(.-) %(") or s) end
  if tech_of(row["x0.5"]) ~= tech_of(row["x1"]) or tech_of(row["x2"]) ~= tech_of(row["x1"]) then changed = changed + 1 end
end
r:text(string.format("The recommended technique changes with the assumed magnitudes for **%d of %d** truth–derivative pairs.",
  changed, #sens_rows))

-- 8. Which noise source drives the error? -----------------------------------

r:text(string.format([[
## 8. Which noise source drives the error (TDT FO)?

Each noise source of the forced-oscillation rig's set is scaled by 0, 0.5, 1, 2 and 4 with the
others at their study values (linear truth), and the standard deviation of
the estimates is measured over %d runs per level (same seeds at every level,
so the comparison is paired).]], N.sweep))

local levels = { 0, 0.5, 1, 2, 4 }
local function sweep(facility_spec, method, params_)
  local sources = facility_spec.noise:sources()
  local spread = {}
  for _, p in ipairs(params_) do spread[p] = {} end
  for _, src in ipairs(sources) do
    for _, p in ipairs(params_) do spread[p][src] = {} end
    for li, k in ipairs(levels) do
      local sweep_cpu0 = os.clock()
      local res = campaign.monte_carlo { facility = facility_spec, body = capsule, aero = linear,
        runs = N.sweep, seed = seed + 7, vary = { ["noise." .. src] = k },
        estimator = method }:run { progress = false }
      account("TDT FO motion, one-at-a-time sweep", res.computed, os.clock() - sweep_cpu0, true,
              N_full.sweep)
      for _, p in ipairs(params_) do
        spread[p][src][li] = std_of(res:values(p))
      end
    end
  end
  return spread, sources
end

local level_names = {}
for i, k in ipairs(levels) do level_names[i] = string.format("x%g", k) end
note("noise-source sweeps")
local fo_spread, fo_sources = sweep(fo_base, regression_pitch, { "Cma", "Cmq" })

for _, case in ipairs {
  { "Forced oscillation (regression)", fo_spread, fo_sources },
} do
  local label, spread, sources = case[1], case[2], case[3]
  for _, p in ipairs { "Cma", "Cmq" } do
    local series = {}
    local worst, v = nil, -1
    for _, src in ipairs(sources) do
      series[src] = spread[p][src]
      if spread[p][src][#levels] > v then worst, v = src, spread[p][src][#levels] end
    end
    print(string.format("%s, %s: at 4x its default the %s noise gives std %.3g", label, p, worst, v))
    r:figure(plot.bars(level_names, series, { series = sources, xlabel = "noise level (multiple of the study value)",
      ylabel = "std of " .. p, title = label .. ": sensitivity of " .. p }),
      { caption = string.format("%s: standard deviation of %s against each source's magnitude. At four times its study value the **%s** noise spreads %s the most (std %.3g).",
        label, p, worst, p, v) })
  end
end

-- 9. Variance-based ranking per technique ------------------------------------

r:text(string.format([[
## 9. Which source to improve first: variance-based ranking

For every technique, the magnitudes of all its error sources are drawn
together, each uniformly between half and twice its study value (a Saltelli
design: n (k + 2) runs for k sources, n = %d for the TDT campaigns, %d for
the free-flight loops), and the response is the run's reported standard
error of the damping derivative (Cmq; Cnr for the yaw rows and the MSBS) by
the technique's first estimator. The first-order index S of a source is the
share of that response's variance its magnitude explains alone, the total
index ST with its interactions; the intervals are %d-resample percentile
bootstraps (95 %%). The TDT campaigns draw each run's noise afresh
(`campaign.sensitivity`); the free-flight loops use the same noise draw
(run 0) at every design point, so the response varies only through the
magnitudes. The change that most reduces the damping uncertainty is the
source with the largest total index.]], N.sobol, N.sobol_free, N.bootstrap))

local function damping_param(e)
  for _, p in ipairs(e.params) do if p == "Cmq" then return p end end
  for _, p in ipairs(e.params) do if p == "Cnr" then return p end end
end
local function ci(x) return string.format("[%.2f, %.2f]", x[1], x[2]) end
local changes = {}
for _, tech in ipairs(techniques) do
  local e = tech.estimators[1]
  local p = damping_param(e)
  local idx, sources
  if tech.kind == "campaign" then
    sources = tech.base.noise:sources()
    note("Sobol ranking: %s", tech.name)
    local study = campaign.sensitivity { sources = sources, levels = { 0.5, 2 }, replicates = 2,
      sobol = { n = N.sobol, bootstrap = N.bootstrap }, facility = tech.base, body = capsule, aero = linear,
      estimator = e.method, seed = seed + 20 }
    local store = use_store and string.format("%s/%s.sqlite", store_dir, fnv(study.campaign.spec)) or nil
    local sobol_cpu0 = os.clock()
    local res = study:run { progress = progress, store = store }
    -- the study's size: the one-at-a-time part (2 levels x 2 replicates per
    -- source) and the Saltelli design, n (k + 2)
    local k = #sources
    local done = res.result.computed
    account(tech.name .. ", Sobol design", done, os.clock() - sobol_cpu0, true,
            4 * k + N_full.sobol * (k + 2))
    idx = res.sobol[p]
  else
    local base = tech.make(1)
    if e.pose then base = base:with { pose = e.pose } end
    sources = base.noise:sources()
    local factors = {}
    for _, src in ipairs(sources) do factors[src] = { 0.5, 2 } end
    local sample = sensitivity.sample { factors = factors, n = N.sobol_free, seed = seed + 21 }
    local cache_file = use_store and string.format("%s/%s.lua", store_dir,
      fnv(table.concat({ "sobol", tech.name, tostring(base), tostring(N.sobol_free), e.label }, "|")))
    local cache = cache_file and load_cache(cache_file) or {}
    note("Sobol ranking: %s, %d runs", tech.name, #sample.points)
    local sobol_cpu0, computed = os.clock(), 0
    for i, x in ipairs(sample.points) do
      if not cache[i] then
        computed = computed + 1
        local k = {}
        for _, src in ipairs(sources) do k[src] = x[src] end
        local f = base:with { noise = base.noise:scaled(k) }
        local ok, v, why = false, nil, nil
        for attempt = 0, 2 do   -- a failed release is retried with the next noise draw
          ok, v = pcall(function()
            local ds = f:run { body = tech.body, aero = linear, seed = tech.seed, run_index = attempt }
            return e.fn(ds, 0, {})[p][2]
          end)
          if ok and v == v then break end
          why = v
        end
        if not (ok and v == v) then error(string.format("%s: Sobol design point %d failed three times: %s", tech.name, i, tostring(why))) end
        cache[i] = v
        save_cache(cache_file, cache)
      end
    end
    account(tech.name .. ", Sobol design", computed, os.clock() - sobol_cpu0, false,
            #sample.points * N_full.sobol_free / N.sobol_free)
    idx = sensitivity.indices(sample, cache, { bootstrap = N.bootstrap })
  end
  local rows, best, best_st = {}, nil, -math.huge
  for _, src in ipairs(sources) do
    rows[#rows + 1] = { source = src, S = string.format("%.2f", idx.S[src]), ["S 95 % CI"] = ci(idx.S_ci[src]),
                        ST = string.format("%.2f", idx.ST[src]), ["ST 95 % CI"] = ci(idx.ST_ci[src]) }
    if idx.ST[src] > best_st then best, best_st = src, idx.ST[src] end
  end
  table.sort(rows, function(a, b) return tonumber(a.ST) > tonumber(b.ST) end)
  r:table(rows, { caption = string.format("%s (%s): Sobol indices of the standard error of %s over the error magnitudes.",
    tech.name, e.label, p), columns = { "source", "S", "S 95 % CI", "ST", "ST 95 % CI" } })
  changes[#changes + 1] = string.format("- **%s**: reduce the **%s** (ST = %.2f, 95 %% CI %s) — it drives the %s uncertainty most.",
    tech.name, best, best_st, ci(idx.ST_ci[best]), p)
end
r:text("**The one change per technique that most reduces the damping uncertainty** (largest total index):\n\n" ..
  table.concat(changes, "\n"))
for _, l in ipairs(changes) do print(l) end

do
  local missing = {}
  if not has_fto_axis then
    missing[#missing + 1] = "- **The free-to-oscillate rig rolled for yaw: not available: FTO rig has no yaw axis** " ..
      "(this build's `facility.tdt_fto` has no `axis` field), so the TDT's Cnβ and Cnr come from the forced-oscillation rig only."
  end
  missing[#missing + 1] = "- Honest Cmα bounds from the decay envelope: its damped frequency is a straight line through the extrema " ..
    "times, whose residuals accumulate the gusts' phase changes (docs/flagship.md §4); the fix belongs in the reduction, not here."
  missing[#missing + 1] = "- Bounds on the MSBS that carry the recorded-current noise: it enters the facility fit's field input " ..
    "(errors in variables, docs/msbs.md §11; see its rows' `bounds` column); the two-step's posterior-draw bounds are wide instead."
  missing[#missing + 1] = "- The output error on turbulent records has no process noise in its model: the gust response counts " ..
    "as measurement error and its bounds are optimistic."
  r:text("## 10. What is not in this study yet\n\n" .. table.concat(missing, "\n"))
end

-- 11. What this report cost, and what the full study costs ---------------------

local cpu_total = os.clock() - cpu0_all
do
  local rows, sum, par, ser, full_par, full_ser = {}, 0, 0, 0, 0, 0
  -- one line per part (the sweep's campaigns are one part)
  local merged, by_what = {}, {}
  for _, l in ipairs(ledger) do
    local m = by_what[l.what]
    if not m then
      m = { what = l.what, runs = 0, cpu_s = 0, parallel = l.parallel, full_runs = 0 }
      by_what[l.what] = m
      merged[#merged + 1] = m
    end
    m.runs, m.cpu_s, m.full_runs = m.runs + l.runs, m.cpu_s + l.cpu_s, m.full_runs + l.full_runs
  end
  local reused = 0
  for _, l in ipairs(merged) do
    local per = l.runs > 0 and l.cpu_s / l.runs or 0
    local full = per * l.full_runs
    if l.runs == 0 then reused = reused + 1 end
    sum = sum + l.cpu_s
    if l.parallel then par, full_par = par + l.cpu_s, full_par + full else ser, full_ser = ser + l.cpu_s, full_ser + full end
    if l.runs > 0 then
      rows[#rows + 1] = { part = l.what, threads = l.parallel and "campaign" or "one", runs = string.format("%d", l.runs),
        ["CPU s"] = string.format("%.1f", l.cpu_s), ["CPU s / run"] = string.format("%.3f", per),
        ["full-run runs"] = string.format("%.0f", l.full_runs), ["full-run CPU s"] = string.format("%.0f", full) }
    end
  end
  -- the rest (single runs, the FTO references, bootstraps, plots) does not
  -- grow with the run counts: counted once, in one thread
  local rest = math.max(0, cpu_total - sum)
  local full_cpu = full_par + full_ser + rest
  -- on two dedicated cores the campaigns' worker threads share both, the
  -- free-flight loops and the rest run in one
  local wall2 = full_par / 2 + full_ser + rest
  r:text(string.format([[
## 11. Cost

What this run computed (runs taken from the store are not counted), its
process CPU time per part, and the same per-run cost multiplied by the full
study's run counts. On two dedicated cores the campaigns' worker threads use
both cores and the free-flight loops one, so the full study's wall time is
about (campaign CPU)/2 + (loop CPU) + the rest.

This run: **%.0f s CPU** (campaigns %.0f s, loops %.0f s, rest %.0f s), wall %d s.
%s: **%.0f s CPU**, about **%.1f min** wall on two dedicated cores.]],
    cpu_total, par, ser, rest, os.time() - wall0,
    quick and "The full study, extrapolated from this quick run's per-run costs" or "The full study, from this run's per-run costs",
    full_cpu, wall2 / 60) .. (reused > 0 and string.format(
    " (%d parts were read whole from the store and are not in this estimate: their cost was paid by an earlier run.)", reused) or ""))
  if #rows > 0 then
    r:table(rows, { caption = "CPU time per part of the study (process CPU, all threads).",
      columns = { "part", "threads", "runs", "CPU s", "CPU s / run", "full-run runs", "full-run CPU s" } })
  end
  note("cost: this run %.0f s CPU; the full study %.0f s CPU, ~%.1f min on two dedicated cores", cpu_total, full_cpu, wall2 / 60)
end
r:stamp { seeds = { single_run = seed, fo = seed, fo_set2 = seed + 1, fto = seed, torque = seed + 3, fo_yaw = seed + 10,
                    vst = seed + 5, msbs = seed + 6, sweeps = seed + 7 },
          script = arg and arg[0] or "scripts/flagship.lua" }
r:save(out)
print("report written to " .. out)
note("done: CPU %.0f s, wall %d s", cpu_total, os.time() - wall0)
