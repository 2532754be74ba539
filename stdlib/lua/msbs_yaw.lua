-- msbs_yaw.lua — sid.msbs_yaw: the MSBS facility's own reduction of a yaw
-- release (the suspension from the wind-off release, then Cnβ, Cnr, Cn0 from
-- the wind-on one, fitted jointly by output error: the model of
-- sid/output_error/oe_yaw.c through sid.output_error with model = "msbs").
--
--   local fit, report = sid.msbs_yaw(ds [, opts])             -- ds made with tare = true
--   local fit, report = sid.msbs_yaw(wind_on, wind_off [, opts]) -- two records
--
-- What it adds to a plain sid.output_error call: the inputs the model needs
-- from the measured channels — the lateral velocity of the core (eps_y
-- differentiated by sid.smooth's Wiener filter: the sideslip of a core that
-- the position loop moves sideways is not −ψ) and the rig's field at the
-- core (map_Bx, map_By Wiener-smoothed: the current recorders' white noise
-- is not a field the core felt) — on a copy of the record, and the joint
-- parameter set when the wind-off release is a record of its own; and
-- bounds that carry the input noise (input_draws, default 20, bootstrap
-- refits; 0 for the output-error bounds alone; input_seed, default 1;
-- input_max_iterations, default 50: each refit's budget in Ipopt
-- iterations per solve — a count, not CPU time, so the bounds depend only
-- on the inputs). Other options are sid.output_error's (estimate, fix,
-- start, bounds, ...).

local sid = assert(rawget(_G, "sid"), "sid is installed before the Lua stdlib")

local SMOOTHED = { "eps_y", "map_Bx", "map_By" }
local JOINT = { "Cn0", "Cnb", "Cnr", "psi0", "psi_dot0", "core_moment", "magnetic_damping" }

local function is_dataset(v)
  local mt = type(v) == "userdata" and getmetatable(v)
  return mt and mt.__name == "dynstab.dataset" or false
end

local INPUT_CUTOFF_FACTOR = 3

-- The frequency (Hz) of an oscillating record: upward crossings of its
-- mean over the first half (a damped release's large swings; in the second
-- half the camera's noise can outgrow them and add crossings), with a
-- hysteresis of a tenth of that half's rms; 0 when it does not oscillate.
local function crossing_rate(t, v)
  local n = #v // 2
  local mean, ss = 0, 0
  for k = 1, n do mean = mean + v[k] end
  mean = mean / n
  for k = 1, n do ss = ss + (v[k] - mean) ^ 2 end
  local h = 0.1 * math.sqrt(ss / n)
  local below, first, last, count = false, nil, nil, 0
  for k = 1, n do
    local x = v[k] - mean
    if x < -h then below = true
    elseif x > h and below then
      below = false
      if first then count = count + 1 else first = t[k] end
      last = t[k]
    end
  end
  if count == 0 or not (last > first) then return 0 end
  return count / (last - first)
end

-- A copy of ds with the smoothed inputs added (and those of its tare),
-- the names smoothed and sid.smooth's report on each.
local function prepared(ds, fname)
  local have = {}
  for _, n in ipairs(ds:channels()) do have[n] = true end
  local list = {}
  for _, base in ipairs(SMOOTHED) do
    for _, name in ipairs { base, "tare_" .. base } do
      if have[name] then list[#list + 1] = name end
    end
    if not have[base] then
      error(string.format("%s: the record has no channel '%s' (an MSBS record of facility.msbs has it)", fname, base), 3)
    end
  end
  local work = ds:copy()
  local _, info = sid.smooth(work, list)
  -- The Wiener filter sets each cutoff where the channel's spectrum meets
  -- its noise floor, and a field that varies little can get one below the
  -- compass needle's frequency (measured: 0.4–2.7 Hz on wind-off records,
  -- needle 5.35 Hz): the real field at the needle — the amplifiers' input
  -- noise through the coils, which the core felt and which drives it at
  -- resonance — would be smoothed away (Cnβ −1 %, Cnr ±8 % on single
  -- records with that source alone). So no input is smoothed below
  -- INPUT_CUTOFF_FACTOR times the release's yaw frequency.
  for _, name in ipairs(list) do
    local psi = ds[name:match("^tare_") and "tare_cam_psi" or "cam_psi"]
    local floor = psi and INPUT_CUTOFF_FACTOR * crossing_rate(ds.t, psi) or 0
    if info[name].cutoff_hz < floor then
      local _, again = sid.smooth(work, name, { cutoff = floor })
      again[name].noise_std = info[name].noise_std
      info[name] = again[name]
    end
  end
  return work, list, info
end

-- The errors in variables: the recorded currents' (and the EPS's) white
-- noise reaches the model through its inputs, the smoothed field and
-- lateral velocity, as a torque the core never felt — an error the
-- output-error bounds do not carry (they assume exact inputs). A
-- parametric bootstrap over that input noise: each draw takes the smoothed
-- inputs as the truth, adds white noise at the level sid.smooth measured
-- on each channel (noise_std), smooths it again with the same cutoff and
-- refits from the estimate; the scatter of the refits is the inputs'
-- share of the estimate's error. (Smoothing the redrawn record leaves
-- S(ŝ + e*) − ŝ ≈ S e*, distributed as the smoothed record's own error
-- S e.) Returns the scatter per free parameter, the draws that fitted, the
-- draws cut (not converged within the budget, or failed) and the scatter
-- with the cut refits' last points counted too (what leaving them out did).
local function input_scatter(sets, o, fit0, draws, seed, max_iterations)
  local names = fit0:params()
  local start = {}
  for _, n in ipairs(names) do start[n] = fit0[n].value end
  local refit = {}
  for k, v in pairs(o) do refit[k] = v end
  -- refits start at the estimate; at the fit's 1e-9 a noisier redrawn
  -- input costs DOP853's line search 3× the simulations for a change of
  -- ~1e-6 of the input scatter (measured), so they integrate at 1e-7
  refit.start, refit.restart = start, false
  refit.rtol, refit.atol = math.max(o.rtol, 1e-7), math.max(o.atol, 1e-10)
  -- The refit's budget is a count of Ipopt iterations, never CPU time: a
  -- CPU limit cuts a refit short on a loaded machine and not on an idle
  -- one, and the bounds then differ between two runs of the same script
  -- (seen in the flagship's Sobol table when the limit was 20 times the
  -- fit's CPU). Converged refits take 3–15 iterations (3 s records, seed
  -- 2026), so the budget only stops a refit that stalls. Such a refit, and
  -- any that did not converge, is left out of the scatter, counted, and
  -- its last point kept to say what leaving it out did to the bound.
  refit.max_iterations, refit.max_seconds = max_iterations, 0
  local values, cut_values = {}, {}
  for _, n in ipairs(names) do values[n], cut_values[n] = {}, {} end
  -- the smoothed inputs as fitted: the bootstrap's truth
  for _, set in ipairs(sets) do
    set.truth = {}
    for _, name in ipairs(set.list) do set.truth[name] = set.work[name .. "_smooth"]:totable() end
  end
  -- The noise level of each input. The field: the current recorders' noise
  -- (metadata current_noise, the data system's specification) through the
  -- rig's maps at the centre (map.Bx.<circuit>, ...): what of the recorded
  -- field is an error. sid.smooth's noise_std of map_B would also count
  -- the real high-frequency field (the amplifiers' input noise, the supply
  -- ripple) that the core did feel — 2.5 times the variance with the
  -- default noise — and it is the fallback for a record without the
  -- specification. The EPS position: sid.smooth's noise_std.
  for _, set in ipairs(sets) do
    set.noise_std = {}
    local meta = set.work.meta
    local sigma_i = meta.current_noise
    for _, name in ipairs(set.list) do
      local q = name:match("map_(B[xy])$")
      local sd = set.info[name].noise_std
      if q and sigma_i then
        local g2 = 0
        for key, v in pairs(meta) do
          if type(key) == "string" and key:match("^map%." .. q .. "%.") then g2 = g2 + v * v end
        end
        if g2 > 0 then sd = sigma_i * math.sqrt(g2) end
      end
      set.noise_std[name] = sd
    end
  end
  local fitted, cut = 0, 0
  for d = 1, draws do
    local stream = 0
    for _, set in ipairs(sets) do
      for _, name in ipairs(set.list) do
        stream = stream + 1
        local base, inf = set.truth[name], set.info[name]
        local sd = set.noise_std[name]
        local v = {}
        if sd > 0 then
          local e = dist.normal(0, sd):sample(#base, seed, 64 * d + stream)
          for k = 1, #base do v[k] = base[k] + e[k] end
        else
          for k = 1, #base do v[k] = base[k] end
        end
        set.work:add(name, v, set.work:unit(name))
        sid.smooth(set.work, name, { cutoff = inf.cutoff_hz })
      end
    end
    local ok, f = pcall(sid.output_error, #sets == 1 and sets[1].work or { sets[1].work, sets[2].work }, refit)
    if ok and f.converged then
      fitted = fitted + 1
      for _, n in ipairs(names) do values[n][fitted] = f[n].value end
    else
      cut = cut + 1
      for _, n in ipairs(names) do
        local v = ok and f[n].value
        if v and v == v then table.insert(cut_values[n], v) end
      end
    end
  end
  local function sd(v)
    local m, ss = 0, 0
    for k = 1, #v do m = m + v[k] end
    m = m / math.max(#v, 1)
    for k = 1, #v do ss = ss + (v[k] - m) ^ 2 end
    return #v > 1 and math.sqrt(ss / (#v - 1)) or 0 / 0
  end
  local scatter, with_cut = {}, {}
  for _, n in ipairs(names) do
    scatter[n] = sd(values[n])
    local all = table.move(values[n], 1, #values[n], 1, {})
    table.move(cut_values[n], 1, #cut_values[n], #all + 1, all)
    with_cut[n] = sd(all)
  end
  return scatter, fitted, cut, with_cut
end

-- The fit, and with draws > 0 its bounds widened by the input scatter.
local function fit_with_inputs(sets, o, draws, seed, max_iterations)
  local fit, rep = sid.output_error(#sets == 1 and sets[1].work or { sets[1].work, sets[2].work }, o)
  -- a fit that did not converge has no bounds worth widening
  if draws == 0 or not rep.converged then return fit, rep end
  local scatter, fitted, cut, with_cut = input_scatter(sets, o, fit, draws, seed, max_iterations)
  local terms = {}
  for n, v in pairs(scatter) do
    if v == v then terms[n] = v end
  end
  rep.input_std, rep.input_draws, rep.input_cut, rep.input_std_with_cut = scatter, fitted, cut, with_cut
  local note = string.format("bounds include the input noise (errors in variables): %d of %d bootstrap draws "
    .. "refitted and converged; Cnb +-%.3g, Cnr +-%.3g", fitted, draws, scatter.Cnb or 0 / 0, scatter.Cnr or 0 / 0)
  if cut > 0 then
    -- what leaving the cut refits out did to the bound, in the fit's words
    note = note .. string.format("; %d refit(s) not converged within the budget (input_max_iterations = %d) "
      .. "left out: with their last points the input scatter would be Cnb +-%.3g, Cnr +-%.3g", cut, max_iterations,
      with_cut.Cnb or 0 / 0, with_cut.Cnr or 0 / 0)
  end
  if fitted < 2 then
    rep.converged = false
    note = string.format("NOT CONVERGED: the input-noise bootstrap: %d of %d draws refitted", fitted, draws)
  end
  return fit:with_uncertainty(terms, note), rep
end

function sid.msbs_yaw(a, b, c)
  local fname = "sid.msbs_yaw"
  local on, off, opts
  if is_dataset(b) then on, off, opts = a, b, c else on, opts = a, b end
  if not is_dataset(on) then error(fname .. ": argument 1 must be an MSBS data set (facility.msbs run)", 2) end
  if opts ~= nil and type(opts) ~= "table" then error(fname .. ": the options must be a table", 2) end
  local o = {}
  for k, v in pairs(opts or {}) do o[k] = v end
  if o.model ~= nil and o.model ~= "msbs" then error(fname .. ": field 'model' is \"msbs\" here", 2) end
  o.model = "msbs"
  -- at the engine's 1e-7 the integration's error in the cost is larger
  -- than the last Gauss–Newton steps' change near a good fit, and Ipopt's
  -- line search fails (measured on a noise-free record: the time limit
  -- after 3000 simulations; at 1e-9, converged after 16)
  o.rtol = o.rtol or 1e-9
  o.atol = o.atol or 1e-12
  local draws = o.input_draws == nil and 20 or o.input_draws
  local seed = o.input_seed == nil and 1 or o.input_seed
  local max_iterations = o.input_max_iterations == nil and 50 or o.input_max_iterations
  if math.type(draws) ~= "integer" or draws < 0 or draws == 1 or draws > 10000 then
    error(fname .. ": field 'input_draws' must be 0 (no input-noise bootstrap) or a whole number from 2 to 10000", 2)
  end
  if math.type(seed) ~= "integer" then error(fname .. ": field 'input_seed' must be a whole number", 2) end
  if math.type(max_iterations) ~= "integer" or max_iterations < 1 then
    error(fname .. ": field 'input_max_iterations' must be a whole number of at least 1 (Ipopt iterations per refit)", 2)
  end
  o.input_draws, o.input_seed, o.input_max_iterations = nil, nil, nil
  local work, list, info = prepared(on, fname)
  local sets = { { work = work, list = list, info = info } }
  if off then
    if off.meta.wind ~= 0 then error(fname .. ": argument 2 must be the wind-off release (a record with wind = false)", 2) end
    if o.tare then error(fname .. ": a wind-off record is given: field 'tare' must not be true", 2) end
    o.tare = false
    if o.estimate == nil then o.estimate = JOINT end
    local w2, l2, i2 = prepared(off, fname)
    sets[2] = { work = w2, list = l2, info = i2 }
  end
  return fit_with_inputs(sets, o, draws, seed, max_iterations)
end
