-- vst_free_flight.lua — the source paper's Vertical Spin Tunnel study,
-- redone: 250 free-flight runs of the 8-inch capsule with randomised
-- release roll, pitch and yaw, the paper's truth (Cmq = −0.125,
-- Cmα = −0.003/deg), reduced by the paper's chain (its pose method, Fourier
-- smoothing with the Wiener cutoff, Eq. 1–10, regression with the measured
-- Q), by the same chain on the least-squares pose, by the two-step method
-- (Kalman smoother, then regression) and by 6DOF output error; per
-- parameter truth, mean, std, bias, RMSE and ±2σ coverage; then where the
-- paper's chain's error comes from, each candidate source switched off on
-- its own over the same runs (paired); and the coverage of the
-- regression's colour-corrected bounds, source by source. Written up as
-- one HTML report.
--
--   dynstab scripts/vst_free_flight.lua [report.html] [--quick]
--
-- With --quick (or under the test harness, DYNSTAB_TEST=1) every campaign
-- has 12 runs and output error is left out, so CI runs the whole path in
-- about a minute; the checks at the end (every cell computed and finite, the best
-- method unbiased within 3 standard errors of the mean) hold at either
-- count. docs/free_flight.md quotes the 250-run figures.

local quick = os.getenv("DYNSTAB_TEST") == "1"
local out = "vst_free_flight.html"
for _, a in ipairs(arg or {}) do
  if a == "--quick" then quick = true else out = a end
end
local runs = quick and 12 or 250
local cov_runs = quick and 12 or 100     -- section 5 (three noise settings, four regressions each)
-- Output error (sid.free_flight_oe: the 6DOF fitted on 7 segments of the
-- record) costs seconds to minutes of CPU per fit: its Monte Carlo is
-- scripts/vst_free_flight_oe.lua (same runs, split over processes); here
-- it runs on the first VST_OE_RUNS runs (default none), beside the
-- one-cutoff chain on the same runs.
local oe_runs = tonumber(os.getenv("VST_OE_RUNS") or 0)
-- VST_REDUCTIONS_ONLY=1: sections 1, 2 and 5 only (the reductions and the
-- answer), for checking them on another seed without the breakdowns' cost.
local reductions_only = os.getenv("VST_REDUCTIONS_ONLY") == "1"
-- VST_SEED: the study's seed (default 2026, the figures in docs/free_flight.md);
-- another seed is an independent set of runs for checking a result.
local seed = tonumber(os.getenv("VST_SEED") or 2026)
local cpu_start = os.clock()

-- The paper's capsule and truth. CNa > 0 (normal force growing with α,
-- as for a blunt capsule): with the reduction tests' CNa = −0.15 the free
-- flight diverges in this tunnel (docs/vst.md). Cnβ = −Cmα and Cnr = Cmq:
-- the capsule is axisymmetric.
local capsule = model.body { name = "Stardust 8-in (VST)", diameter = 8 * inch, mass = 0.45 * kg,
                             inertia = { Ixx = 1.8e-3, Iyy = 1.2e-3, Izz = 1.3e-3 }, cg = { -0.29 * 8 * inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = 0.1, Cma = -0.003 / deg, Cmq = -0.125, CYb = 0.15,
                            Cnb = 0.003 / deg, Cnr = -0.125, Clp = -0.01 }
local truth_of = { Cma = -0.003 / deg, Cmq = -0.125, Cnb = 0.003 / deg, Cnr = -0.125 }
local params = { "Cma", "Cmq", "Cnb", "Cnr" }

-- 10 s records at 100 Hz, the facility's default noise (cameras 0.2 px,
-- probe with the fan tone, Dryden turbulence, operator, release spreads).
local vst = facility.vst { pose = "paper", duration = 10 * sec, sample_rate = 100 * Hz }
local vst_ls = vst:with { pose = "least_squares" }
local default_noise = facility.vst_noise()

local r = report.new { title = "VST free flight: the paper's 250-run study and where its error comes from" }
r:text(string.format([[
The source paper's Vertical Spin Tunnel simulation gave, over 250 runs
with randomised release roll, pitch and yaw, a mean **Cmq ≈ −0.0001**
against a truth of −0.125 (≈ 100 %% error) and **Cmα = −0.0039/deg**
against −0.003/deg (30 %%). Here the same study runs on dynstab's
`facility.vst` (eight cameras and the dot pattern, the paper's or the
least-squares pose, the operator holding the model in the test section by
the fan speed, the fan's blade tone on the dynamic-pressure probe, Dryden
turbulence; docs/vst.md), %d runs of 10 s at 100 Hz (seed %d), each
reduced by:

- **paper chain**: the paper's pose method, Fourier smoothing with the
  Wiener cutoff, the kinematics and equations of motion of its Eq. 1–10,
  coefficients on the measured Q, regression `Cm ~ 1 + alpha + qhat` and
  `Cn ~ 1 + beta + rhat` over the whole record (`sid.free_flight` with
  `trim = 0, qbar = "measured"`);
- **chain, least-squares pose, trimmed**: the same chain on the
  bundle-adjusted pose, the smoothing's end effects trimmed (one period of
  the lowest cutoff at each end) and q̄ carried to the model's airspeed
  (`sid.free_flight` defaults);
- **the same with one cutoff**: as above, but every channel smoothed
  with the highest of the six Wiener cutoffs (a channel with little
  motion, the roll, otherwise gets a cutoff below the oscillation's
  frequency);
- **two-step**: extended Kalman filter and smoother on the least-squares
  pose, then regression; bounds from posterior draws (`sid.two_step`),
  once over the whole record (`trim = false`) and once **trimmed**
  (`trim = true`, the default: the regression leaves out the record's
  ends, where the smoother's estimates are one-sided);
- **output error on segments**: the 6DOF fitted to the measured angles
  and positions themselves (`sid.free_flight_oe`: the record cut into 7
  segments of 1.4 s fitted jointly, common derivatives, each segment its
  own initial state, so the gusts' drift grows over one segment only; all
  derivatives free; the smoothed V as the model's input), %s; beside it the
  one-cutoff chain on the same runs.

Bounds: the regressions' colour-corrected standard errors (conventional
where the correction is not positive), the two-step's combined bound, the
output error's colour-corrected bound (its Cramér–Rao bound ignores the
gust-coloured residuals and is 3–5 times too small). *Coverage* is the fraction of runs whose
±2σ interval holds the truth (95 %% when the bounds are honest; the
binomial band at %d runs is ±%.1f %%).]], runs, seed,
  oe_runs >= 2 and string.format("on the first %d runs", oe_runs)
    or "not run in this report (VST_OE_RUNS below 2; its Monte Carlo is scripts/vst_free_flight_oe.lua, docs/free_flight.md)", runs,
  300 * math.sqrt(0.9545 * 0.0455 / runs)))

-- Helpers ----------------------------------------------------------------------

local function new_store()
  local s = { values = {}, sigmas = {}, cpu = 0, failed = 0, reasons = {} }
  for _, p in ipairs(params) do s.values[p], s.sigmas[p] = {}, {} end
  return s
end

-- The bound a regression reports: colour-corrected when it is defined.
local function bound(e)
  local c = e.std_error_colored
  if c and c == c and c > 0 then return c end
  return e.std_error
end

local function keep(store, i, fit, names)
  for _, p in ipairs(names) do
    store.values[p][i] = fit[p].value
    store.sigmas[p][i] = bound(fit[p])
  end
end

local function mark_failed(store, i, err)
  store.failed = store.failed + 1
  if #store.reasons < 3 then store.reasons[#store.reasons + 1] = string.format("run %d: %s", i, tostring(err)) end
  for _, p in ipairs(params) do store.values[p][i], store.sigmas[p][i] = 0 / 0, 0 / 0 end
end

local function stats(values, sigmas, tv, n)
  local k, m = 0, 0
  for i = 1, n do
    local v = values[i]
    if v and v == v then k = k + 1; m = m + v end
  end
  if k < 2 then return { n = k, mean = 0 / 0, std = 0 / 0, bias = 0 / 0, bias_pct = 0 / 0, rmse = 0 / 0,
                         coverage = 0 / 0, sem = 0 / 0, sigma_ratio = 0 / 0 } end
  m = m / k
  local s2, e2, cov, sig2 = 0, 0, 0, 0
  for i = 1, n do
    local v = values[i]
    if v and v == v then
      s2 = s2 + (v - m) ^ 2
      e2 = e2 + (v - tv) ^ 2
      local sg = sigmas and sigmas[i]
      if sg and math.abs(v - tv) <= 2 * sg then cov = cov + 1 end
      if sg then sig2 = sig2 + sg * sg end
    end
  end
  local std = math.sqrt(s2 / (k - 1))
  return { n = k, mean = m, std = std, bias = m - tv, bias_pct = 100 * (m - tv) / math.abs(tv),
           rmse = math.sqrt(e2 / k), coverage = cov / k, sem = std / math.sqrt(k),
           sigma_ratio = std / math.sqrt(sig2 / k) }
end

-- A record of the study's facility for run i (paired: the same seed and
-- run index under every setting, so each source's noise and the release
-- are the same draws wherever they are on).
local function record(f, i) return f:run { body = capsule, aero = truth, seed = seed, run_index = i } end

local function chain(store, i, ds, opts)
  local t0 = os.clock()
  local coeffs = sid.free_flight(ds, opts)
  keep(store, i, sid.regression(coeffs, "Cm ~ 1 + alpha + qhat"), { "Cma", "Cmq" })
  keep(store, i, sid.regression(coeffs, "Cn ~ 1 + beta + rhat"), { "Cnb", "Cnr" })
  store.cpu = store.cpu + os.clock() - t0
end

local paper_opts = { trim = 0, qbar = "measured" }

-- `cutoff = "highest"` smooths all six channels with the highest of their
-- Wiener cutoffs. Per channel, the Wiener cutoff of a channel that carries
-- little of the motion (RX, the roll, when the capsule hardly rolls) falls
-- below the pitch–yaw frequency (0.4–0.9 Hz against 1.7 Hz in some runs)
-- and cuts the part of the oscillation that the 1-2-3 angles mix into it.

-- 1. One run -------------------------------------------------------------------

r:text [[
## 1. One run

Run 0 with the default noise and the paper's pose: the recovered attitude,
the probe's dynamic pressure with the fan tone, and the pitching moment the
paper's chain reduces from them.]]
local ds0 = record(vst, 0)
local c0, info0 = sid.free_flight(ds0, paper_opts)
print(ds0)
r:figure(plot.time(ds0, { "RY", "RZ" }, { panel2 = { "Q" }, title = "VST run 0: pitch and yaw (paper pose) and the probe's Q" }),
  { caption = "Measured RY, RZ (deg) and Q (psf): the pitch–yaw oscillation of the released capsule and the fan's blade tone on the probe." })
r:figure(plot.time(c0, { "Cm" }, { panel2 = { "alpha" }, title = "VST run 0: Cm reduced by the paper's chain" }),
  { caption = string.format("Cm and α reduced by the paper's chain (Wiener cutoffs: RY %.1f Hz, TX %.1f Hz). The spikes at the ends are the Fourier series' end effects, which the paper's chain keeps.",
    info0.cutoff.RY, info0.cutoff.TX) })

-- 2. The reductions ---------------------------------------------------------

local est = { paper = new_store(), ls = new_store(), ls_common = new_store(), two_step = new_store(),
              two_step_trim = new_store(), oe = new_store() }
local q_two_step   -- the two-step's jerk densities: maximum likelihood on run 0, then held
for i = 0, runs - 1 do
  local ok, err = pcall(function() chain(est.paper, i + 1, record(vst, i), paper_opts) end)
  if not ok then mark_failed(est.paper, i + 1, err) end
  local ds_ls
  ok, err = pcall(function()
    ds_ls = record(vst_ls, i)
    chain(est.ls, i + 1, ds_ls, {})
  end)
  if not ok then mark_failed(est.ls, i + 1, err) end
  if ds_ls then
    ok, err = pcall(function() chain(est.ls_common, i + 1, ds_ls, { cutoff = "highest" }) end)
    if not ok then mark_failed(est.ls_common, i + 1, err) end
  end
  if ds_ls then
    ok, err = pcall(function()
      local t0 = os.clock()
      local opts = { formula = "Cm ~ 1 + alpha + qhat", samples = 20, seed = i + 1, trim = false }
      if q_two_step then opts.q_rot, opts.q_trans = q_two_step[1], q_two_step[2] end
      local fit, states, info = sid.two_step(ds_ls, opts)
      q_two_step = q_two_step or { info.q_rot, info.q_trans }
      keep(est.two_step, i + 1, fit, { "Cma", "Cmq" })
      keep(est.two_step, i + 1, sid.regression(states, "Cn ~ 1 + beta + rhat"), { "Cnb", "Cnr" })
      est.two_step.cpu = est.two_step.cpu + os.clock() - t0
    end)
    if not ok then mark_failed(est.two_step, i + 1, err) end
    -- The same with the smoother's one-sided end samples left out of the
    -- regression (the Cn regression on the same window of the states).
    ok, err = pcall(function()
      local t0 = os.clock()
      local opts = { formula = "Cm ~ 1 + alpha + qhat", samples = 20, seed = i + 1, trim = true,
                     q_rot = q_two_step[1], q_trans = q_two_step[2] }
      local fit, states, info = sid.two_step(ds_ls, opts)
      keep(est.two_step_trim, i + 1, fit, { "Cma", "Cmq" })
      local window = states:slice(info.fit_t0, info.fit_t1)
      keep(est.two_step_trim, i + 1, sid.regression(window, "Cn ~ 1 + beta + rhat"), { "Cnb", "Cnr" })
      est.two_step_trim.cpu = est.two_step_trim.cpu + os.clock() - t0
    end)
    if not ok then mark_failed(est.two_step_trim, i + 1, err) end
  end
  if not quick and (i + 1) % 25 == 0 then
    print(string.format("  %d of %d runs (%.0f s CPU)", i + 1, runs, os.clock() - cpu_start))
  end
end

-- Output error on the same (turbulent) records, on segments. A fit that
-- does not converge is counted as failed (with its reason), never used.
est.ls_sub = new_store()
local oe_converged, oe_iterations = 0, 0
for i = 0, oe_runs - 1 do
  local ds
  local ok, err = pcall(function()
    ds = record(vst_ls, i)
    chain(est.ls_sub, i + 1, ds, { cutoff = "highest" })
  end)
  if not ok then mark_failed(est.ls_sub, i + 1, err) end
  if ds then
    ok, err = pcall(function()
      local t0 = os.clock()
      local fit, rep = sid.free_flight_oe(ds, { segments = 7, max_iterations = 40, max_relaxations = 3 })
      est.oe.cpu = est.oe.cpu + os.clock() - t0
      oe_iterations = oe_iterations + (rep.iterations or 0)
      if not fit.converged then error("not converged: " .. tostring(fit.message)) end
      oe_converged = oe_converged + 1
      for _, p in ipairs(params) do
        est.oe.values[p][i + 1] = fit[p].value
        est.oe.sigmas[p][i + 1] = bound(fit[p])
      end
    end)
    if not ok then mark_failed(est.oe, i + 1, err) end
  end
  if not quick and (i + 1) % 10 == 0 then
    print(string.format("  output error: %d of %d runs (%.0f s CPU)", i + 1, oe_runs, os.clock() - cpu_start))
  end
end

local method_label = {
  paper = "paper chain (paper pose, untrimmed, measured Q)",
  ls = "chain, least-squares pose, trimmed",
  ls_common = "chain, least-squares pose, trimmed, one cutoff (highest Wiener)",
  two_step = "two-step (least-squares pose)",
  two_step_trim = "two-step (least-squares pose), trimmed",
  ls_sub = "chain, ls pose, one cutoff — the output error's runs",
  oe = "6DOF output error on 7 segments (sid.free_flight_oe)",
}
local methods = { "paper", "ls", "ls_common", "two_step", "two_step_trim" }
if oe_runs >= 2 then methods[#methods + 1] = "ls_sub"; methods[#methods + 1] = "oe" end
local summary = {}
for _, m in ipairs(methods) do
  local n = (m == "oe" or m == "ls_sub") and oe_runs or runs
  for _, p in ipairs(params) do
    local s = stats(est[m].values[p], est[m].sigmas[p], truth_of[p], n)
    s.method, s.name, s.truth, s.runs, s.failed = m, p, truth_of[p], n, est[m].failed
    summary[#summary + 1] = s
  end
end

local function pct(x) return string.format("%.2f %%", x) end
local rows = {}
for _, s in ipairs(summary) do
  rows[#rows + 1] = { method_label[s.method], s.name, s.truth, s.mean, s.std, s.bias, pct(s.bias_pct),
                      string.format("%.2f", s.bias / s.sem), s.rmse, pct(100 * s.coverage),
                      string.format("%.2f", s.sigma_ratio), string.format("%d/%d", s.n, s.runs) }
end
local header = { "method", "parameter", "truth", "mean", "std", "bias", "bias/|truth|", "bias/SE", "RMSE", "±2σ coverage",
                 "std/rms bound", "runs used" }
r:text(string.format([[
## 2. The reductions

%d runs (output error and the chain beside it: the first %d). *bias/SE* is the bias in standard errors of the
mean (beyond ±3 it is real); *std/rms bound* the runs' scatter over the rms
of the bounds the method reported (1 when the bounds are honest).]], runs, oe_runs))
r:table_rows(header, rows, { caption = "Per method and parameter: truth, mean, standard deviation, bias, RMSE and ±2σ coverage." })
print(string.format("\n%-48s %5s %10s %10s %9s %9s %9s %8s %7s", "method", "param", "truth", "mean", "std", "bias %",
                    "bias/SE", "cover", "std/σ"))
for _, s in ipairs(summary) do
  print(string.format("%-48s %5s %10.5f %10.5f %9.5f %8.2f%% %9.2f %7.1f%% %7.2f  (%d runs)", method_label[s.method],
                      s.name, s.truth, s.mean, s.std, s.bias_pct, s.bias / s.sem, 100 * s.coverage, s.sigma_ratio, s.n))
end
for _, m in ipairs(methods) do
  if est[m].failed > 0 then
    print(string.format("%s: %d failed runs, e.g. %s", m, est[m].failed, est[m].reasons[1]))
  end
end
r:text(string.format("CPU per run (this machine, shared): paper chain %.1f ms, least-squares chain %.1f ms, two-step %.0f ms, output error %.1f s (%d of %d converged, %.1f Ipopt iterations on average). Failed runs: %s.",
  1e3 * est.paper.cpu / runs, 1e3 * est.ls.cpu / runs, 1e3 * est.two_step.cpu / runs, est.oe.cpu / math.max(oe_runs, 1),
  oe_converged, oe_runs, oe_iterations / math.max(oe_runs, 1),
  (function()
    local t = {}
    for _, m in ipairs(methods) do t[#t + 1] = string.format("%s %d", m, est[m].failed) end
    return table.concat(t, ", ")
  end)()))
for _, m in ipairs(methods) do
  for _, reason in ipairs(est[m].reasons) do r:text("- " .. method_label[m] .. ", " .. reason) end
end
for _, p in ipairs { "Cmq", "Cma" } do
  r:figure(plot.histogram(est.paper.values[p], { truth = truth_of[p], xlabel = p, title = "Paper chain: " .. p }),
    { caption = string.format("%s by the paper's chain over %d runs, the truth dashed.", p, runs) })
end

-- The best method: the smallest RMSE of Cmq among the methods with every
-- run used whose bounds are honest — ±2σ coverage of Cmq and Cma inside
-- the binomial band around 95.45 % at this run count (3 binomial standard
-- deviations): a method whose bounds do not hold the truth as often as
-- they say cannot be recommended for its small scatter alone. When no
-- method's bounds are honest, the smallest RMSE, and the answer says so.
local function row_of(m, p)
  for _, s in ipairs(summary) do if s.method == m and s.name == p then return s end end
end
local band = 3 * math.sqrt(0.9545 * 0.0455 / runs)
local function honest(m)
  for _, p in ipairs { "Cmq", "Cma" } do
    if math.abs(row_of(m, p).coverage - 0.9545) > band then return false end
  end
  return true
end
local best, best_rmse, best_honest = nil, math.huge, false
for pass = 1, 2 do
  for _, m in ipairs(methods) do
    local s = row_of(m, "Cmq")
    if s.n == s.runs and s.runs == runs and s.rmse < best_rmse and (pass == 2 or honest(m)) then
      best, best_rmse = m, s.rmse
    end
  end
  if best then best_honest = pass == 1; break end
end
assert(best, "no method reduced every run")

-- 3. Where the paper's chain's error comes from -----------------------------------

r:text(string.format([[
## 3. Where the paper's chain's error comes from

The paper's chain again, over the same %d runs (same seeds, so each
source's noise and each release are the same draws), with one source of
error switched off at a time. *Δ mean* is the change of the mean estimate
against the paper's chain with everything on, with its paired standard
error (the standard deviation of the per-run differences over √runs).]], runs))

local nz0 = default_noise
local cases = {
  { "paper chain, everything on", vst, paper_opts },
  { "pose algorithm: least-squares pose instead of the paper's", vst_ls, paper_opts },
  { "pose noise: cameras exact (0 px)", vst:with { noise = nz0:scaled { camera = 0 } }, paper_opts },
  { "smoothing: end effects trimmed (one cutoff period at each end)", vst, { trim = "auto", qbar = "measured" } },
  { "smoothing cutoff: one cutoff for all six channels (the highest Wiener cutoff)", vst,
    { trim = 0, qbar = "measured", cutoff = "highest" } },
  { "fan tone off in Q", vst:with { noise = nz0:scaled { fan_tone = 0 } }, paper_opts },
  { "q: Q carried to the model's airspeed", vst, { trim = 0, qbar = "scaled" } },
  { "operator: fan held at the release speed", vst:with { ["operator.closed"] = false }, paper_opts },
  { "operator: no command noise", vst:with { noise = nz0:scaled { operator = 0 } }, paper_opts },
  { "turbulence off", vst:with { noise = nz0:scaled { turbulence = 0 } }, paper_opts },
  { "all of the above off (least-squares pose, exact cameras, trimmed, no tone, fan held, no turbulence)",
    vst_ls:with { noise = nz0:scaled { camera = 0, fan_tone = 0, turbulence = 0, operator = 0 }, ["operator.closed"] = false },
    { trim = "auto", qbar = "scaled" } },
}
if reductions_only then cases = {} end
local breakdown = {}
for ci, case in ipairs(cases) do
  local store = ci == 1 and est.paper or new_store()
  if ci > 1 then
    for i = 0, runs - 1 do
      local ok, err = pcall(function()
        local ds = record(case[2], i)
        local opts = case[3]
        chain(store, i + 1, ds, opts)
      end)
      if not ok then mark_failed(store, i + 1, err) end
    end
  end
  breakdown[ci] = store
end

local brows = {}
print("\nWhere the paper's chain's error comes from (paired, " .. runs .. " runs):")
local bsum = {}
for ci, case in ipairs(cases) do
  bsum[ci] = {}
  local cells = { case[1] }
  for _, p in ipairs { "Cmq", "Cma", "Cnr" } do
    local s = stats(breakdown[ci].values[p], breakdown[ci].sigmas[p], truth_of[p], runs)
    -- paired difference against the baseline
    local d, k = {}, 0
    for i = 1, runs do
      local a, b = breakdown[ci].values[p][i], est.paper.values[p][i]
      if a == a and b == b then k = k + 1; d[k] = a - b end
    end
    local ds_ = stats(d, nil, 0, k)
    s.delta, s.delta_se = ci == 1 and 0 or ds_.mean, ci == 1 and 0 or ds_.sem
    bsum[ci][p] = s
    cells[#cells + 1] = string.format("%.5f", s.mean)
    cells[#cells + 1] = pct(s.bias_pct)
    cells[#cells + 1] = string.format("%.5f", s.std)
    cells[#cells + 1] = ci == 1 and "—" or string.format("%+.5f ± %.5f", s.delta, s.delta_se)
    cells[#cells + 1] = pct(100 * s.coverage)
  end
  cells[#cells + 1] = string.format("%d", breakdown[ci].failed)
  brows[#brows + 1] = cells
  print(string.format("  %-60s Cmq %9.5f (%6.2f%%, std %.5f, Δ %+.5f ± %.5f, cover %3.0f%%)  Cma %9.5f (%6.2f%%, std %.5f, Δ %+.5f ± %.5f, cover %3.0f%%)  failed %d",
    case[1]:sub(1, 60), bsum[ci].Cmq.mean, bsum[ci].Cmq.bias_pct, bsum[ci].Cmq.std, bsum[ci].Cmq.delta, bsum[ci].Cmq.delta_se,
    100 * bsum[ci].Cmq.coverage, bsum[ci].Cma.mean, bsum[ci].Cma.bias_pct, bsum[ci].Cma.std, bsum[ci].Cma.delta,
    bsum[ci].Cma.delta_se, 100 * bsum[ci].Cma.coverage, breakdown[ci].failed))
  print(string.format("  %-60s Cnr %9.5f (%6.2f%%, std %.5f, Δ %+.5f ± %.5f, cover %3.0f%%)", "", bsum[ci].Cnr.mean,
    bsum[ci].Cnr.bias_pct, bsum[ci].Cnr.std, bsum[ci].Cnr.delta, bsum[ci].Cnr.delta_se, 100 * bsum[ci].Cnr.coverage))
end
r:table_rows({ "switched off", "Cmq mean", "Cmq bias", "Cmq std", "Cmq Δ mean", "Cmq cover", "Cma mean", "Cma bias", "Cma std",
               "Cma Δ mean", "Cma cover", "Cnr mean", "Cnr bias", "Cnr std", "Cnr Δ mean", "Cnr cover", "failed" }, brows,
  { caption = "The paper's chain with one source of error switched off at a time (same runs, paired differences)." })
local labels, std_cmq = {}, {}
for ci, case in ipairs(cases) do
  labels[ci] = string.format("%d", ci)
  std_cmq[ci] = bsum[ci].Cmq.std
end
if #labels > 0 then r:figure(plot.bars(labels, { ["std of Cmq"] = std_cmq }, { xlabel = "case (row of the table above)", ylabel = "std of Cmq",
  title = "Scatter of Cmq by the paper's chain, one source off at a time" }),
  { caption = "Standard deviation of Cmq over the runs for each row of the table above (row 1: everything on)." }) end

-- 4. Why the colour-corrected bounds are optimistic ---------------------------------

r:text(string.format([[
## 4. Why the chain's colour-corrected bounds are optimistic

The least-squares chain over the first %d runs under three noise settings,
each record regressed four ways: **A** the reduction as it is (reduced Cm
on the reduced α and q̂); **B** the reduced Cm on the simulator's true,
air-relative α and q̂ (only the regressand's errors left); **C** the
simulator's true Cm on the reduced α and q̂ (only the regressors' errors
left); **D** as A with one cutoff for all six channels. *std/rms bound*
is the runs' scatter over the rms of the colour-corrected bounds: 1 when
they are honest.]], cov_runs))

local cbar = 8 * inch   -- the reference length: the capsule's diameter
local cov_cases = {
  { "default noise", vst_ls },
  { "turbulence only", vst_ls:with { noise = default_noise:scaled { camera = 0, fan_tone = 0, q = 0, operator = 0 } } },
  { "cameras only", vst_ls:with { noise = default_noise:scaled { turbulence = 0, fan_tone = 0, q = 0, operator = 0 } } },
}
local ways = { "A", "B", "C", "D" }
if reductions_only then cov_cases = {} end
local cov_rows, cov_sum = {}, {}
for ci, case in ipairs(cov_cases) do
  local st = { A = new_store(), B = new_store(), C = new_store(), D = new_store() }
  for i = 0, cov_runs - 1 do
    local ok, err = pcall(function()
      local ds = record(case[2], i)
      local coeffs = sid.free_flight(ds)
      local t = coeffs:channel("t"):totable()
      local tr = ds:slice(t[1] - 1e-9, t[#t] + 1e-9)
      local alpha, q, V, Cm = tr:channel("alpha"):totable(), tr:channel("q"):totable(), tr:channel("V_true"):totable(),
                              tr:channel("Cm"):totable()
      assert(#alpha == #t, "truth and reduction do not line up")
      local qhat = {}
      for k = 1, #q do qhat[k] = q[k] * cbar / (2 * V[k]) end
      local both = coeffs:copy()
      both:add("alpha_true", alpha, "rad")
      both:add("qhat_true", qhat, "")
      both:add("Cm_true", Cm, "")
      keep(st.A, i + 1, sid.regression(coeffs, "Cm ~ 1 + alpha + qhat"), { "Cma", "Cmq" })
      local fb = sid.regression(both, "Cm ~ 1 + alpha_true + qhat_true")
      keep(st.B, i + 1, { Cma = fb.alpha_true, Cmq = fb.qhat_true }, { "Cma", "Cmq" })
      local fc = sid.regression(both, "Cm_true ~ 1 + alpha + qhat")
      keep(st.C, i + 1, { Cma = fc.alpha, Cmq = fc.qhat }, { "Cma", "Cmq" })
      keep(st.D, i + 1, sid.regression(sid.free_flight(ds, { cutoff = "highest" }), "Cm ~ 1 + alpha + qhat"),
           { "Cma", "Cmq" })
    end)
    if not ok then for _, w in ipairs(ways) do mark_failed(st[w], i + 1, err) end end
  end
  cov_sum[ci] = {}
  for _, w in ipairs(ways) do
    cov_sum[ci][w] = {}
    local cells = { case[1], w }
    for _, p in ipairs { "Cma", "Cmq" } do
      local x = stats(st[w].values[p], st[w].sigmas[p], truth_of[p], cov_runs)
      cov_sum[ci][w][p] = x
      cells[#cells + 1] = string.format("%.2f %% (%.1f SE)", x.bias_pct, x.bias / x.sem)
      cells[#cells + 1] = string.format("%.2e", x.std)
      cells[#cells + 1] = string.format("%.2f", x.sigma_ratio)
      cells[#cells + 1] = pct(100 * x.coverage)
    end
    cells[#cells + 1] = string.format("%d", st[w].failed)
    cov_rows[#cov_rows + 1] = cells
    print(string.format("coverage %-16s %s  Cma bias %6.2f%% (%5.1f SE) std %.2e std/σ %5.2f cover %5.1f%%   Cmq bias %6.2f%% (%5.1f SE) std %.2e std/σ %5.2f cover %5.1f%%",
      case[1], w, cov_sum[ci][w].Cma.bias_pct, cov_sum[ci][w].Cma.bias / cov_sum[ci][w].Cma.sem, cov_sum[ci][w].Cma.std,
      cov_sum[ci][w].Cma.sigma_ratio, 100 * cov_sum[ci][w].Cma.coverage, cov_sum[ci][w].Cmq.bias_pct,
      cov_sum[ci][w].Cmq.bias / cov_sum[ci][w].Cmq.sem, cov_sum[ci][w].Cmq.std, cov_sum[ci][w].Cmq.sigma_ratio,
      100 * cov_sum[ci][w].Cmq.coverage))
  end
end
r:table_rows({ "noise", "regression", "Cma bias", "Cma std", "Cma std/rms bound", "Cma cover", "Cmq bias", "Cmq std",
               "Cmq std/rms bound", "Cmq cover", "failed" }, cov_rows,
  { caption = "Least-squares chain: A as reduced, B true regressors, C true regressand (same runs)." })

-- 5. The checks -----------------------------------------------------------------------

-- At any run count (so the 12-run ctest version asserts them too): every
-- cell of both tables computed and finite, every run reduced by the chains,
-- and the best method's mean Cmq and Cma within 3 standard errors of the
-- mean of the truth.
for _, s in ipairs(summary) do
  for _, k in ipairs { "mean", "std", "bias", "rmse", "coverage", "sigma_ratio" } do
    assert(type(s[k]) == "number" and s[k] == s[k], string.format("%s %s: %s is %s", s.method, s.name, k, tostring(s[k])))
  end
end
for ci, case in ipairs(cases) do
  for _, p in ipairs { "Cmq", "Cma", "Cnr" } do
    for _, k in ipairs { "mean", "std", "delta", "delta_se", "coverage" } do
      local v = bsum[ci][p][k]
      assert(type(v) == "number" and v == v, string.format("breakdown '%s' %s: %s is %s", case[1], p, k, tostring(v)))
    end
  end
  assert(breakdown[ci].failed == 0, string.format("breakdown '%s': %d runs failed: %s", case[1], breakdown[ci].failed,
                                                   tostring(breakdown[ci].reasons[1])))
end
for ci, case in ipairs(cov_cases) do
  for _, w in ipairs(ways) do
    for _, p in ipairs { "Cma", "Cmq" } do
      for _, k in ipairs { "mean", "std", "sigma_ratio", "coverage" } do
        local v = cov_sum[ci][w][p][k]
        assert(type(v) == "number" and v == v, string.format("coverage '%s' %s %s: %s is %s", case[1], w, p, k, tostring(v)))
      end
    end
  end
end
assert(est.paper.failed == 0 and est.ls.failed == 0, "a chain reduction failed: " ..
       tostring(est.paper.reasons[1] or est.ls.reasons[1]))
for _, p in ipairs { "Cmq", "Cma" } do
  local s = row_of(best, p)
  assert(math.abs(s.bias) < 3 * s.sem, string.format("best method (%s) %s: bias %.3g is %.1f standard errors of the mean",
                                                     best, p, s.bias, s.bias / s.sem))
end

local bq, ba = row_of(best, "Cmq"), row_of(best, "Cma")
local pq, pa = row_of("paper", "Cmq"), row_of("paper", "Cma")
local answer = string.format(
  "Best method (smallest RMSE of Cmq%s): %s. Cmq mean %.5f (bias %.2f %%, %.1f SE), coverage %.1f %%; Cma mean %.5f (bias %.2f %%, %.1f SE), coverage %.1f %%. Paper chain: Cmq %.5f (%.2f %%), Cma %.5f (%.2f %%) [paper: Cmq -0.0001, Cma -0.0039/deg = -0.223/rad].",
  best_honest and string.format(" among the methods whose coverage of Cmq and Cma is within 95.45 ± %.1f %%", 100 * band)
    or string.format("; no method has its coverage of Cmq and Cma within 95.45 ± %.1f %%", 100 * band),
  method_label[best], bq.mean, bq.bias_pct, bq.bias / bq.sem, 100 * bq.coverage, ba.mean, ba.bias_pct, ba.bias / ba.sem,
  100 * ba.coverage, pq.mean, pq.bias_pct, pa.mean, pa.bias_pct)
print("\n" .. answer)
r:text("## 5. The answer\n\n" .. answer)
print(string.format("total CPU %.1f s", os.clock() - cpu_start))

r:stamp { seeds = { vst = seed }, script = arg and arg[0] or "scripts/vst_free_flight.lua" }
r:save(out)
print("report written to " .. out)
