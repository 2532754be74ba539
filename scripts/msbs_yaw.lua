-- msbs_yaw.lua — the MSBS yaw study: Monte Carlo yaw releases in the
-- magnetic suspension with the default noise, Cnβ and Cnr by the facility's
-- own reduction (sid.msbs_yaw: the wind-off release for the suspension, the
-- wind-on one for the aerodynamics, joint output error), by the two-step
-- method (the magnetic moment from the rig's maps and measured currents —
-- the default — and, as a diagnostic, the simulator's true magnetic moment)
-- and by least squares on the smoothed states (the two-step's regression
-- without its step-1 bounds); per parameter truth, mean, std, bias, RMSE,
-- ±2σ coverage; the noise-source ranking (each source switched off in turn);
-- the compass-needle mode with roll and pitch disturbed, and the paper's
-- workaround; the CPU of one reduction of a 10 s record. One HTML report.
--
--   dynstab scripts/msbs_yaw.lua [report.html] [--quick] [--runs N] [--tsv runs.tsv] [--facility-only]
--                                [--two-step-only] [--first N] [--table-only] [--from-tsv a.tsv,b.tsv]
--                                [--rank-runs N] [--rank-only]
--
-- --quick (and under ctest, DYNSTAB_TEST=1): 4 runs, 1 per ranking case, a
-- 3 s benchmark record, the report's path and the checks below (about 30 s
-- CPU); the full study is 250 runs and a 10 s benchmark record. --runs N
-- sets the number of Monte Carlo runs; --tsv writes every run's estimates
-- and bounds (run, method, parameter, value, bound), one line each as the
-- runs finish; --facility-only leaves out the two-step methods (the table's
-- expensive part: a study of the facility's bounds alone), --two-step-only
-- the facility's reduction (its 20 refits are the other). --first N
-- starts at run index N (parts of one study in parallel processes);
-- --table-only stops after the table (no ranking, needle, benchmark);
-- --from-tsv a.tsv,b.tsv makes the table from such files instead of
-- running; --rank-runs N sets the runs per noise-ranking case (25);
-- --rank-only runs the noise-source ranking alone (no table, needle or
-- benchmark), with --tsv writing each ranking fit as it finishes (method
-- "ranking: <case>") and --from-tsv taking the fits already there (a
-- stopped ranking resumes where it was). The ranking's fits are
-- sid.msbs_yaw with input_draws = 0: it compares the estimates' errors,
-- which the input-noise refits do not change (they widen the bounds only),
-- so it costs a fit per run and case, not 21.
-- Cmα and Cmq: a yaw release does not excite pitch (θ stays within 1 mrad,
-- the pitch compass needle is not released), so they are not estimated.

local quick = os.getenv("DYNSTAB_TEST") == "1"
local out = "msbs_yaw.html"
local runs_asked, tsv_path, facility_only, two_step_only, first, table_only, from_tsv, rank_asked, rank_only
do
  local args, k = arg or {}, 1
  -- the value after option `a`, a whole number of at least `least`
  local function whole_after(a, least, wants)
    k = k + 1
    local v = math.tointeger(tonumber(args[k]))
    assert(v and v >= least, "msbs_yaw.lua: " .. a .. " wants " .. wants)
    return v
  end
  while args[k] do
    local a = args[k]
    if a == "--quick" then quick = true
    elseif a == "--facility-only" then facility_only = true
    elseif a == "--two-step-only" then two_step_only = true
    elseif a == "--runs" then runs_asked = whole_after(a, 1, "a whole number of at least 1")
    elseif a == "--tsv" then
      k = k + 1
      tsv_path = assert(args[k], "msbs_yaw.lua: --tsv wants a file name")
    elseif a == "--first" then first = whole_after(a, 0, "a run index >= 0")
    elseif a == "--table-only" then table_only = true
    elseif a == "--rank-only" then rank_only = true
    elseif a == "--rank-runs" then rank_asked = whole_after(a, 1, "a whole number of at least 1")
    elseif a == "--from-tsv" then
      k = k + 1
      from_tsv = assert(args[k], "msbs_yaw.lua: --from-tsv wants file names, comma-separated")
    else out = a end
    k = k + 1
  end
end
local runs = runs_asked or (quick and 4 or 250)
first = first or 0
local FORMULA = "Cn ~ 1 + beta + rhat"
local rank_runs = rank_asked or (quick and 1 or 25)
local seed = 2026

local capsule = model.body { name = "2-in capsule with its core", diameter = 2 * inch, mass = 0.1 * kg,
  inertia = { Ixx = 2.5e-5, Iyy = 2e-5, Izz = 2e-5 }, cg = { -0.015, 0, 0 } }
-- Cnr −0.5 (ζ ≈ 1.4 % at 30 m/s): a damping the 3 s record resolves; the
-- flagship's −0.025 is 20× smaller, below what any method here resolves.
local truth = aero.linear { CA = 1.05, Cnb = 0.2, Cnr = -0.5 }
local TRUTH = { Cnb = 0.2, Cnr = -0.5 }
local ms = facility.msbs { velocity = 30 * mps, release_yaw = 4 * deg, duration = 3 * sec, tare = true }

local r = report.new { title = "MSBS yaw: the facility's reduction, the two-step method and least squares" }
r:text(string.format([[
## 1. The study

A 2-inch capsule (0.1 kg with its magnet core) is held by the NASA/ODU
6-inch MSBS at 30 m/s and released from 4° of yaw; with no closed-loop
attitude control it oscillates about the axial field (the compass needle,
5.35 Hz wind off, 6.5 Hz wind on). Each run records the wind-on release and
the wind-off release from the same yaw (`tare = true`), with the default
noise (`facility.msbs_noise()`: EPS, camera, q, amplifier input and
output, ripple, field-map survey, vibration). Truth Cnβ = 0.2, Cnr = −0.5
per rad. %d runs, seed %d.

Methods:

- **facility** — `sid.msbs_yaw`: the 1-DOF yaw model with the core's
  magnetic moment in the rig's measured field (its maps at the EPS position
  with the recorded currents), the sideslip of the sideways-moving core
  from the EPS, the wind-off release fitted jointly (output error, DOP853
  sensitivities, Ipopt); bounds: the colour-corrected ones combined with
  the scatter of 20 refits over redrawn input noise (the recorded
  currents' noise in the field: errors in variables).
- **two-step (maps)** — `sid.two_step`, Kalman smoother and regression of
  Cn on β and r̂, the magnetic moment m̂ x_b × B from the same measured
  field (the default for MSBS records).
- **two-step (truth)** — the same with the simulator's own magnetic
  moment (`magnetic = "truth"`): a diagnostic, what perfect field and
  current knowledge would give.
- **least squares** — the two-step's regression on the smoothed states
  (`sid.regression` on its step-1 data set, what `samples = 0` gives)
  with the regression's own colour-corrected bounds: the smoothed states
  taken as exact.]], runs, seed))

assert(not (facility_only and two_step_only), "msbs_yaw.lua: --facility-only and --two-step-only exclude each other")
assert(not (table_only and rank_only), "msbs_yaw.lua: --table-only and --rank-only exclude each other")
local methods = facility_only and { "facility", "facility, OE bounds" }
  or two_step_only and { "two-step (maps)", "two-step (truth)", "least squares" }
  or { "facility", "facility, OE bounds", "two-step (maps)", "two-step (truth)", "least squares" }
local est, sig = {}, {}
for _, m in ipairs(methods) do
  est[m], sig[m] = { Cnb = {}, Cnr = {} }, { Cnb = {}, Cnr = {} }
end
local not_converged, failed = 0, {}
local cpu = { sim = 0 }
for _, m in ipairs { "facility", "facility, OE bounds", "two-step (maps)", "two-step (truth)", "least squares" } do cpu[m] = 0 end

local tsv = tsv_path and assert(io.open(tsv_path, "w"))
if tsv then tsv:write("run\tmethod\tparameter\tvalue\tbound\n") end
local run_now
local function keep(m, fit)
  for _, p in ipairs { "Cnb", "Cnr" } do
    local e = est[m][p]
    e[#e + 1] = fit[p].value
    -- (an estimate leaves out a bound that is not a number)
    sig[m][p][#e] = fit[p].std_error_colored or fit[p].std_error or 0 / 0
    if tsv then tsv:write(string.format("%d\t%s\t%s\t%.17g\t%.17g\n", run_now, m, p, e[#e], sig[m][p][#e])) end
  end
  if tsv then tsv:flush() end
end

local example
-- --from-tsv: the estimates and bounds of earlier runs (their --tsv files,
-- e.g. of parallel parts run with --first/--runs), instead of running; a
-- run counts for a method when both parameters are there
local from_rows = {}
local rank_done = {}   -- [case][run] = { Cnb = value, Cnr = value }: ranking fits of --from-tsv files
if from_tsv then
  local seen = {}
  for path in from_tsv:gmatch("[^,]+") do
    local f = assert(io.open(path, "r"))
    for line in f:lines() do
      local run, m, p, v, b = line:match("^(%d+)\t([^\t]+)\t([^\t]+)\t([^\t]+)\t([^\t]+)$")
      local case = m and m:match("^ranking: (.+)$")
      if run and case then
        rank_done[case] = rank_done[case] or {}
        local row = rank_done[case][tonumber(run)] or {}
        row[p] = tonumber(v)
        rank_done[case][tonumber(run)] = row
      elseif run and est[m] then
        local key = m .. "\0" .. run
        seen[key] = seen[key] or {}
        seen[key][p] = { tonumber(v), tonumber(b) }
        if seen[key].Cnb and seen[key].Cnr and not seen[key].done then
          seen[key].done = true
          from_rows[#from_rows + 1] = { m = m, run = tonumber(run), Cnb = seen[key].Cnb, Cnr = seen[key].Cnr }
        end
      end
    end
    f:close()
  end
  table.sort(from_rows, function(a, b) return a.run < b.run or (a.run == b.run and a.m < b.m) end)
  for _, row in ipairs(from_rows) do
    for _, p in ipairs { "Cnb", "Cnr" } do
      local e = est[row.m][p]
      e[#e + 1] = row[p][1]
      sig[row.m][p][#e] = row[p][2]
    end
  end
end

for i = first, (from_tsv or rank_only) and -1 or first + runs - 1 do
  run_now = i
  local ok, err = pcall(function()
    local t0 = os.clock()
    local ds = ms:run { body = capsule, aero = truth, seed = seed, run_index = i }
    cpu.sim = cpu.sim + os.clock() - t0
    example = example or ds
    t0 = os.clock()
    if not two_step_only then
    -- the defaults, as a user gets them: bounds that carry the input
    -- noise (20 bootstrap refits)
    local fit, rep = sid.msbs_yaw(ds)
    if not rep.converged then not_converged = not_converged + 1 end
    cpu.facility = cpu.facility + os.clock() - t0
    -- one line per run: a slow run shows itself (its simulations say why)
    print(string.format("run %d: facility %.2f s CPU, %d simulations, converged %s, %d of %d refits cut", i,
      os.clock() - t0, rep.simulations or -1, tostring(rep.converged), rep.input_cut or 0, (rep.input_draws or 0) + (rep.input_cut or 0)))
    keep("facility", fit)
    -- the same estimates with the output-error bounds alone (what the
    -- bootstrap's scatter was added to): the errors-in-variables shortfall
    local oe = {}
    for _, p in ipairs { "Cnb", "Cnr" } do
      local total, inp = fit[p].std_error_colored, rep.input_std and rep.input_std[p] or 0
      oe[p] = { value = fit[p].value, std_error_colored = math.sqrt(math.max(total ^ 2 - inp ^ 2, 0)) }
    end
    keep("facility, OE bounds", oe)
    end
    if facility_only then return end
    -- one step 1 serves the three: least squares is the regression on the
    -- smoothed states over step 2's window (the record's ends left out:
    -- what samples = 0 computes, without a second smoother), and the
    -- truth-moment diagnostic reuses step 1's jerk
    -- densities (the likelihood search is most of a two-step's CPU; the
    -- magnetic moment does not enter step 1's filter)
    t0 = os.clock()
    local f2, states, info = sid.two_step(ds, { formula = FORMULA, samples = 20, seed = i + 1 })
    cpu["two-step (maps)"] = cpu["two-step (maps)"] + os.clock() - t0
    keep("two-step (maps)", f2)
    t0 = os.clock()
    keep("least squares", sid.regression(states:slice(info.fit_t0, info.fit_t1), FORMULA))
    cpu["least squares"] = cpu["least squares"] + os.clock() - t0
    t0 = os.clock()
    keep("two-step (truth)", sid.two_step(ds, { formula = FORMULA, samples = 20, seed = i + 1, magnetic = "truth",
                                                q_rot = info.q_rot, q_trans = info.q_trans }))
    cpu["two-step (truth)"] = cpu["two-step (truth)"] + os.clock() - t0
  end)
  if not ok then failed[#failed + 1] = string.format("run %d: %s", i, tostring(err)) end
end

-- the statistics of one method and parameter
local function stats(m, p)
  local v, s, t = est[m][p], sig[m][p], TRUTH[p]
  local n, sum, cover = #v, 0, 0
  for k = 1, n do
    sum = sum + v[k]
    if math.abs(v[k] - t) <= 2 * s[k] then cover = cover + 1 end
  end
  local mean, ss, se2 = sum / n, 0, 0
  for k = 1, n do
    ss = ss + (v[k] - mean) ^ 2
    se2 = se2 + (v[k] - t) ^ 2
  end
  local std = n > 1 and math.sqrt(ss / (n - 1)) or 0
  return { method = m, name = p, truth = t, mean = mean, std = std, bias = mean - t,
           bias_pct = 100 * (mean - t) / t, bias_sem = n > 1 and (mean - t) / (std / math.sqrt(n)) or 0,
           rmse = math.sqrt(se2 / n), coverage = 100 * cover / n, n = n }
end

-- the 95 % binomial band of the coverage of ±2σ bounds (p = 0.9545) for n runs
local function band(n)
  local p = 0.9545
  local h = 1.96 * math.sqrt(p * (1 - p) / n)
  return 100 * math.max(0, p - h), 100 * math.min(1, p + h)
end

local rows = {}
if not rank_only then
for _, m in ipairs(methods) do
  for _, p in ipairs { "Cnb", "Cnr" } do
    local s = stats(m, p)
    rows[#rows + 1] = { method = m, name = p, truth = s.truth, mean = s.mean, std = s.std,
                        ["bias %"] = s.bias_pct, ["bias/sem"] = s.bias_sem, rmse = s.rmse,
                        ["±2σ cover %"] = s.coverage, runs = s.n }
    print(string.format("%-17s %-4s truth %6.3f mean %9.5f std %8.5f bias %7.3f %% (%5.1f sem) rmse %8.5f cover %5.1f %%",
      m, p, s.truth, s.mean, s.std, s.bias_pct, s.bias_sem, s.rmse, s.coverage))
  end
end
if from_tsv then runs = #est[methods[1]].Cnb end
local lo, hi = band(runs)
r:text(string.format([[
## 2. Results

The ±2σ coverage of honest bounds lies in [%.1f %%, %.1f %%] for %d runs
(95 %% binomial band). CPU: simulation %.2f s per run (both releases);
facility reduction %.2f s, two-step %.2f s (maps), %.2f s (truth),
least squares %.2f s per run. Facility fits that the engine marked not
converged: %d of %d. Failed runs: %d. *facility, OE bounds*: the facility's
estimates with the output-error bounds alone, without the input-noise
bootstrap's share (the errors-in-variables shortfall, docs/msbs.md §11).]], lo, hi, runs, cpu.sim / runs, cpu.facility / runs, cpu["two-step (maps)"] / runs,
  cpu["two-step (truth)"] / runs, cpu["least squares"] / runs, not_converged, runs, #failed))
r:table(rows, { caption = string.format("Cnβ and Cnr, %d runs with the default noise.", runs),
  columns = { "method", "name", "truth", "mean", "std", "bias %", "bias/sem", "rmse", "±2σ cover %", "runs" } })
for _, f in ipairs(failed) do print(f) end
if example then
  r:figure(plot.time(example, { "cam_psi", "tare_cam_psi" }, { panel2 = { "map_By" }, units = { cam_psi = "deg", tare_cam_psi = "deg" },
    title = "Run 0: the wind-on and wind-off yaw releases, the rig's transverse field at the core" }),
    { caption = "The compass needle wind on and wind off; below, the field the reduction's magnetic moment uses." })
end

end   -- not rank_only
if table_only then
  r:save(out)
  print("wrote " .. out)
  return
end

-- 3. Noise-source ranking ----------------------------------------------------
-- Each case's fits are kept per run (the same seeds in every case, and
-- every source draws from its own stream, so the cases are paired run by
-- run): the share of a source, 1 − B/A with A, B the mean squared errors
-- with all sources and without it, then has a standard error from the
-- paired runs, √(Σ(bᵢ − R aᵢ)² / (n(n−1))) / A with R = B/A (the ratio
-- estimator's delta method), and so has the difference of two shares.
local sources = facility.msbs_noise():sources()
local rank_tsv = rank_only and tsv
local function rank_case(case, spec)
  local done, fits = rank_done[case] or {}, {}
  for i = 0, rank_runs - 1 do
    local row = done[i]
    if not (row and row.Cnb and row.Cnr) then
      local ok, fit = pcall(function()
        return (sid.msbs_yaw(spec:run { body = capsule, aero = truth, seed = seed + 1, run_index = i }, { input_draws = 0 }))
      end)
      row = ok and { Cnb = fit.Cnb.value, Cnr = fit.Cnr.value } or nil
      if row and rank_tsv then
        for _, p in ipairs { "Cnb", "Cnr" } do
          rank_tsv:write(string.format("%d\tranking: %s\t%s\t%.17g\tnan\n", i, case, p, row[p]))
        end
        rank_tsv:flush()
      end
      if not ok then failed[#failed + 1] = string.format("ranking %s, run %d: %s", case, i, tostring(fit)) end
    end
    fits[i] = row
  end
  return fits
end
local cases = { { name = "all sources", spec = ms } }
for _, src in ipairs(sources) do
  cases[#cases + 1] = { name = "without " .. src, src = src, spec = ms:with { noise = facility.msbs_noise():scaled { [src] = 0 } } }
end
for _, c in ipairs(cases) do c.fits = rank_case(c.name, c.spec) end
-- the runs every case fitted (the pairs)
local paired = {}
for i = 0, rank_runs - 1 do
  local all_there = true
  for _, c in ipairs(cases) do all_there = all_there and c.fits[i] ~= nil end
  if all_there then paired[#paired + 1] = i end
end
local npair = #paired
local function sq(c, p, i) return (c.fits[i][p] - TRUTH[p]) ^ 2 end
local function mean_sq(c, p)
  local s2 = 0
  for _, i in ipairs(paired) do s2 = s2 + sq(c, p, i) end
  return s2 / math.max(npair, 1)
end
-- share of case c, and of c minus that of d (d optional), with standard errors
local function share(c, p, d)
  local A, B = mean_sq(cases[1], p), mean_sq(c, p)
  local R = B / A
  local Rd = d and mean_sq(d, p) / A or 0
  local ss = 0
  for _, i in ipairs(paired) do
    local a, b = sq(cases[1], p, i), sq(c, p, i)
    local e = b - R * sq(cases[1], p, i)
    if d then e = e - (sq(d, p, i) - Rd * a) end
    ss = ss + e * e
  end
  local se = npair > 1 and math.sqrt(ss / (npair * (npair - 1))) / A or 0 / 0
  -- share(c) − share(d) = R_d − R_c
  return d and 100 * (Rd - R) or 100 * (1 - R), 100 * se
end
-- a standard error for print ("n/a" from a single run)
local function se_text(se) return se == se and string.format("%4.1f", se) or "n/a" end
local rank_rows = {}
local all_b, all_r = math.sqrt(mean_sq(cases[1], "Cnb")), math.sqrt(mean_sq(cases[1], "Cnr"))
print(string.format("ranking: %d runs per case paired (input-noise refits off: input_draws = 0; the ranking compares "
  .. "the estimates, which they do not change)", npair))
print(string.format("ranking: all sources              Cnb rmse %.5f  Cnr rmse %.4f", all_b, all_r))
for k = 2, #cases do
  local c = cases[k]
  local b, rr = math.sqrt(mean_sq(c, "Cnb")), math.sqrt(mean_sq(c, "Cnr"))
  local sb, seb = share(c, "Cnb")
  local sr, ser = share(c, "Cnr")
  c.share = { Cnb = sb, Cnr = sr }
  rank_rows[#rank_rows + 1] = { case = c.name, ["Cnb rmse"] = b, ["Cnr rmse"] = rr, ["Cnb share %"] = sb,
    ["Cnb share se"] = seb, ["Cnr share %"] = sr, ["Cnr share se"] = ser, runs = npair }
  print(string.format("ranking: without %-17s Cnb rmse %.5f (share %6.1f ± %s %%)  Cnr rmse %.4f (share %6.1f ± %s %%)  %d runs",
    c.src, b, sb, se_text(seb), rr, sr, se_text(ser), npair))
end
table.sort(rank_rows, function(a, b) return a["Cnr share %"] > b["Cnr share %"] end)
table.insert(rank_rows, 1, { case = "all sources", ["Cnb rmse"] = all_b, ["Cnr rmse"] = all_r, runs = npair })
-- neighbours in each parameter's ranking: is their order resolved (the
-- difference of their shares over 2 of its standard errors)?
for _, p in ipairs { "Cnb", "Cnr" } do
  local order = {}
  for k = 2, #cases do order[#order + 1] = cases[k] end
  table.sort(order, function(a, b) return a.share[p] > b.share[p] end)
  for k = 1, #order - 1 do
    local d, se = share(order[k], p, order[k + 1])
    print(string.format("ranking: %s: %-17s - %-17s share difference %6.1f ± %s %% (%s)", p, order[k].src,
      order[k + 1].src, d, se_text(se), math.abs(d) > 2 * se and "resolved" or "not resolved"))
  end
end
r:text(string.format([[
## 3. Which noise source drives the error?

The facility reduction over %d runs (the same seeds) with every source,
then with each source switched off in turn (`facility.msbs_noise():scaled
{ source = 0 }`); the share is 1 − (RMSE without / RMSE with all)², the
fraction of the mean squared error that source carries (variance-based,
one at a time: interactions are not separated), with its standard error
from the paired runs. The fits have the input-noise refits off
(`input_draws = 0`): the ranking compares the estimates, which the refits
do not change.%s]], npair,
  quick and " **Quick run: one run per case, the ranking is not significant.**" or ""))
r:table(rank_rows, { caption = "MSBS noise sources ranked by their share of Cnr's mean squared error.",
  columns = { "case", "Cnb rmse", "Cnr rmse", "Cnb share %", "Cnb share se", "Cnr share %", "Cnr share se", "runs" } })
if rank_only then
  r:save(out)
  print("wrote " .. out)
  assert(#failed == 0, "a ranking fit failed: " .. (failed[1] or ""))
  return
end

-- 5 (before the benchmark). The compass-needle mode --------------------------
local needle_runs = facility_only and 0 or quick and 2 or 25
local needle = ms:with { release_pitch = 2 * deg, release_roll = 3 * deg }
local nmethods = { "two-step, mode modelled", "two-step, paper's workaround", "facility (1-DOF yaw)" }
local nest = {}
for _, m in ipairs(nmethods) do nest[m] = { Cnb = {}, Cnr = {} } end
local needle_example
for i = 0, needle_runs - 1 do
  local ds = needle:run { body = capsule, aero = truth, seed = seed + 3, run_index = i }
  needle_example = needle_example or ds
  local o = { formula = FORMULA, samples = 0 }
  local f1 = sid.two_step(ds, o)
  -- the workaround: roll and pitch replaced by their bias angles (the
  -- record's means), which removes the pitch needle from the kinematics
  local w = ds:copy()
  for _, c in ipairs { "cam_phi", "cam_theta" } do
    local v, sum = w[c], 0
    for k = 1, #v do sum = sum + v[k] end
    local flat = {}
    for k = 1, #v do flat[k] = sum / #v end
    w:add(c .. "_bias", flat, "rad")
  end
  local f2 = sid.two_step(w, { formula = FORMULA, samples = 0,
    angles = { "cam_phi_bias", "cam_theta_bias", "cam_psi" }, sequence = 321 })
  local f3 = sid.msbs_yaw(ds, { input_draws = 0 })
  for m, f in pairs { [nmethods[1]] = f1, [nmethods[2]] = f2, [nmethods[3]] = f3 } do
    for _, p in ipairs { "Cnb", "Cnr" } do table.insert(nest[m][p], f[p].value) end
  end
end
if needle_runs > 0 then
local nrows = {}
for _, m in ipairs(nmethods) do
  for _, p in ipairs { "Cnb", "Cnr" } do
    local v, sum, se2 = nest[m][p], 0, 0
    for k = 1, #v do sum, se2 = sum + v[k], se2 + (v[k] - TRUTH[p]) ^ 2 end
    nrows[#nrows + 1] = { method = m, name = p, truth = TRUTH[p], mean = sum / #v, ["bias %"] = 100 * (sum / #v - TRUTH[p]) / TRUTH[p],
                          rmse = math.sqrt(se2 / #v), runs = #v }
    print(string.format("compass needle: %-30s %s mean %.5f rmse %.5f", m, p, sum / #v, math.sqrt(se2 / #v)))
  end
end
r:text(string.format([[
## 5. The compass-needle mode

With no closed-loop attitude control the core's moment seeks the axial
field in pitch as in yaw — a restoring torque −m̂ Bx sin θ, the same 5.35 Hz
needle — and feels none in roll (the moment lies along the body axis), so
a roll angle stays and mixes the two needles in body axes. Here the model
is released from 4° yaw, 2° pitch and 3° roll (%d runs, default noise).
*Mode modelled*: the two-step method with the magnetic pitch and yaw
moments from the maps and the measured attitude (the default). *Paper's
workaround*: roll and pitch replaced by their bias angles (the record's
means) before the reduction, which removes the mode from the data.
*Facility (1-DOF yaw)*: `sid.msbs_yaw`, whose model assumes zero pitch and
roll.%s]], needle_runs, quick and " **Quick run: two runs.**" or ""))
r:table(nrows, { caption = "Cnβ and Cnr with the pitch needle released and the model rolled.",
  columns = { "method", "name", "truth", "mean", "bias %", "rmse", "runs" } })
if needle_example then
  r:figure(plot.time(needle_example, { "cam_psi", "cam_theta" }, { units = { cam_psi = "deg", cam_theta = "deg" },
    title = "Compass needles: yaw and pitch after a release from 4° yaw, 2° pitch, 3° roll" }),
    { caption = "Both needles oscillate; roll (not shown) stays near its release angle." })
end
end

-- 4. Benchmark: one reduction of a 10 s record -------------------------------
local bench_s = quick and 3 or 10
local ms10 = ms:with { duration = bench_s * sec }
local t0 = os.clock()
local ds10 = ms10:run { body = capsule, aero = truth, seed = seed + 2 }
local t_sim = os.clock() - t0
t0 = os.clock()
local fit10 = sid.msbs_yaw(ds10)
local t_fit = os.clock() - t0
t0 = os.clock()
if not facility_only then sid.two_step(ds10, { formula = FORMULA, seed = 1 }) end
local t_ts = facility_only and 0 / 0 or os.clock() - t0
print(string.format("%g s record: simulation %.3f s CPU, facility grey-box fit %.3f s, two-step %.3f s (40 draws)",
  bench_s, t_sim, t_fit, t_ts))
r:text(string.format([[
## 4. Cost of one reduction (a %g s record at 1 kHz, both releases)

Simulation %.3f s CPU; the facility's grey-box fit (joint wind-on + wind-off
output error) %.3f s; the two-step method (40 posterior draws) %.3f s.
(Cnβ %.5f, Cnr %.4f from this record.)]], bench_s, t_sim, t_fit, t_ts, fit10.Cnb.value, fit10.Cnr.value))

r:stamp { seeds = { runs = seed, ranking = seed + 1, benchmark = seed + 2 }, script = arg and arg[0] }
r:save(out)
print("wrote " .. out)

-- Checks (quick and full): every method present for every run, no NaN.
assert(#failed == 0, "a run failed: " .. (failed[1] or ""))
for _, row in ipairs(rows) do
  assert(from_tsv or row.runs == runs, row.method .. " " .. row.name .. ": missing runs")
  assert(row.mean == row.mean and row.std == row.std, row.method .. " " .. row.name .. ": NaN")
end
