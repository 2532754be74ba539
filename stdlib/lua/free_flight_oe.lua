-- free_flight_oe.lua — sid.free_flight_oe: 6DOF output error on a
-- Vertical Spin Tunnel record in turbulence, fitted on segments.
--
--   local fit, report, info = sid.free_flight_oe(ds [, opts])
--
-- The 6DOF output-error model (sid/output_error/oe_free_flight.c) has no
-- process noise: the tunnel's Dryden gusts (cutoff V/(2πL) ≈ 1.5 Hz, at the
-- pitch–yaw frequency) drive the capsule off any deterministic trajectory
-- within a few cycles, and a fit of a whole 10 s record finds none
-- (docs/free_flight.md). The classic remedy short of a filter-error method
-- (Jategaonkar, Flight Vehicle System Identification: output error on
-- several manoeuvres with common derivatives and their own initial
-- conditions; Klein & Morelli ch. 6) is to fit the record as several short
-- manoeuvres: the drift the gusts cause then grows over one segment only.
-- This function cuts the record into `segments` equal pieces and fits them
-- jointly with sid.output_error (model "free_flight"): all 11 derivatives
-- free (CN0, Cl0, Clp too: a rolling capsule cannot be fitted with Clp
-- held), 12 initial states per segment.
--
-- The measured airspeed V (the model's input) is Wiener-smoothed first
-- (sid.smooth): the probe's white noise is not a flow the capsule felt, and
-- a noisy piecewise-linear input makes the integrator step at every sample
-- (measured: 6× the CPU of the smoothed input).
--
-- opts: segments (default 7: 1.4 s of a 10 s record), smooth_v (default
-- true), and any option of sid.output_error (estimate, fix, start, bounds,
-- max_seconds, ...; here max_noise_ratio defaults to math.huge and restart to
-- false, see below); model is "free_flight". Returns sid.output_error's estimate and report, and
-- info = { segments = n, segment_s = length (s), t = { {first, last}, ... } }.

local sid = assert(rawget(_G, "sid"), "sid is installed before the Lua stdlib")

local ALL = { "CA", "CN0", "CNa", "CYb", "Cl0", "Clp", "Cm0", "Cma", "Cmq", "Cnb", "Cnr",
              "x0", "y0", "z0", "u0", "v0", "w0", "RX0", "RY0", "RZ0", "p0", "q0", "r0" }
-- 11 derivatives + 12 initial states per segment within sid.output_error's
-- parameter limit (SID_MAX_PARAMS = 96, sid/core/estimate.h)
local MAX_SEGMENTS = 7

local function is_dataset(v)
  local mt = type(v) == "userdata" and getmetatable(v)
  return mt and mt.__name == "dynstab.dataset" or false
end

function sid.free_flight_oe(ds, opts)
  local fname = "sid.free_flight_oe"
  if not is_dataset(ds) then error(fname .. ": argument 1 must be a VST data set (facility.vst run or a Table-1 record)", 2) end
  if opts ~= nil and type(opts) ~= "table" then error(fname .. ": the options must be a table", 2) end
  local o = {}
  for k, v in pairs(opts or {}) do o[k] = v end
  local n = o.segments
  if n == nil then n = MAX_SEGMENTS end
  if math.type(n) ~= "integer" or n < 1 or n > MAX_SEGMENTS then
    error(string.format("%s: field 'segments' must be an integer 1..%d (got %s)", fname, MAX_SEGMENTS, tostring(n)), 2)
  end
  local smooth_v = o.smooth_v
  if smooth_v == nil then smooth_v = true end
  if type(smooth_v) ~= "boolean" then error(fname .. ": field 'smooth_v' must be a boolean (got " .. type(smooth_v) .. ")", 2) end
  if o.model ~= nil and o.model ~= "free_flight" and o.model ~= "vst" then
    error(fname .. ": field 'model' is \"free_flight\" here", 2)
  end
  if o.runs ~= nil then error(fname .. ": field 'runs' is not used (the segments are the runs)", 2) end
  o.segments, o.smooth_v = nil, nil
  o.model = "free_flight"
  if o.estimate == nil then o.estimate = ALL end
  -- The engine's test of a missed response (a residual variance above 100
  -- measurement-noise variances) cannot tell a missed response from the
  -- gusts' drift, which leaves 10³–10⁴ noise variances in the positions of
  -- a right fit (measured, 7 segments of 1.4 s): the fit is judged by
  -- Ipopt's convergence, a regular information matrix and the explained
  -- variance instead (docs/free_flight.md). A restart from a global search
  -- over 11 + 12 n parameters is no remedy here: off by default.
  if o.max_noise_ratio == nil then o.max_noise_ratio = math.huge end
  if o.restart == nil then o.restart = false end

  local work = ds
  if smooth_v then
    work = ds:copy()
    sid.smooth(work, { "V" })
    local v, vs = work:channel("V"), work:channel("V_smooth"):totable()
    for k = 1, #vs do v[k] = vs[k] end   -- the model's input is channel V
  end
  local t = work:channel("t"):totable()
  if #t < 16 * n then
    error(string.format("%s: %d samples cannot make %d segments of at least 16", fname, #t, n), 2)
  end
  -- segment s: samples k_s .. k_(s+1) − 1 with k_s = ⌊s N / n⌋; each slice
  -- is cut half a sample outside its first and last sample
  local half = 0.5 * (t[#t] - t[1]) / (#t - 1)
  local sets, spans = {}, {}
  for s = 0, n - 1 do
    local k0, k1 = (s * #t) // n + 1, ((s + 1) * #t) // n   -- 1-based, inclusive
    sets[#sets + 1] = work:slice(t[k0] - half, t[k1] + half)
    spans[#spans + 1] = { t[k0], t[k1] }
  end
  local fit, report = sid.output_error(sets, o)
  return fit, report, { segments = n, segment_s = (t[#t] - t[1]) / n, t = spans }
end
