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
-- parameter set when the wind-off release is a record of its own. Other
-- options are sid.output_error's (estimate, fix, start, bounds, ...).

local sid = assert(rawget(_G, "sid"), "sid is installed before the Lua stdlib")

local SMOOTHED = { "eps_y", "map_Bx", "map_By" }
local JOINT = { "Cn0", "Cnb", "Cnr", "psi0", "psi_dot0", "core_moment", "magnetic_damping" }

local function is_dataset(v)
  local mt = type(v) == "userdata" and getmetatable(v)
  return mt and mt.__name == "dynstab.dataset" or false
end

-- A copy of ds with the smoothed inputs added (and those of its tare).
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
  sid.smooth(work, list)
  return work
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
  local data = prepared(on, fname)
  if off then
    if off.meta.wind ~= 0 then error(fname .. ": argument 2 must be the wind-off release (a record with wind = false)", 2) end
    if o.tare then error(fname .. ": a wind-off record is given: field 'tare' must not be true", 2) end
    o.tare = false
    if o.estimate == nil then o.estimate = JOINT end
    return sid.output_error({ data, prepared(off, fname) }, o)
  end
  return sid.output_error(data, o)
end
