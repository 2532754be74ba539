-- test_sim_lazy.lua — sim.free_flight's channels are computed when first
-- read (lazy channels): to a script the data set must look the same as one
-- written at once — the channel list and its order, units, tostring, #ds,
-- metadata, iteration, ds:add over a channel not yet read, save and load,
-- slices and copies, other bindings — and every value must be the same to
-- the bit whichever channel is read first.
local check = require("check")

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
                             inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3, Ixz = 1e-4 },
                             cg = { -0.30*8*inch, 0.001, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cma = -0.17, Cmq = -0.025, Cnb = 0.17, Cnr = -0.025,
                            CYb = 0.1, Clp = -0.005 }
local spec = { body = capsule, aero = truth, duration = 1, sample_rate = 200,
               initial = { position = { 0, 0, -100 }, velocity = { 30, 1, 0 }, attitude = { 2*deg, 5*deg, 1*deg },
                           rates = { 0.2, 0.1, -0.1 } } }
local function flight(extra)
  local s = {}
  for k, v in pairs(spec) do s[k] = v end
  for k, v in pairs(extra or {}) do s[k] = v end
  return sim.free_flight(s)
end

-- the reference: completed at once (ds:copy() hands the data set to code
-- that reads every channel)
local ref = flight():copy()
local names = ref:channels()
check.eq(#names, 34, "complete data set")

local function same(a, b, name)
  local ca, cb = a[name], b[name]
  if ca == nil or cb == nil or #ca ~= #cb then return false end
  for i = 1, #ca do
    if ca[i] ~= cb[i] then return false end
  end
  return true
end

-- what a script sees before reading any channel
local fresh = flight()
local listed = fresh:channels()
check.eq(#listed, #names, "channels() lists every channel before any is read")
for i = 1, #names do check.eq(listed[i], names[i], "channel order") end
check.eq(tostring(fresh), tostring(ref), "tostring before any channel is read")
check.eq(#fresh, #ref, "#ds")
check.eq(fresh.n, ref.n, "ds.n")
check.eq(fresh:unit("Cm"), "", "unit of a channel not yet read")
check.eq(fresh:unit("M"), "N m", "unit of a channel not yet read")
check.eq(fresh.meta.steps, ref.meta.steps, "metadata")
check.eq(fresh.truth.Cma, -0.17, "truth")
check.eq(tostring(fresh.q):match("^channel q %[rad/s%] %(201 samples%)") ~= nil, true, "channel tostring")
check.eq(fresh.alphaa, nil, "a channel that does not exist is nil")

-- values: the same to the bit, whichever channel comes first
for _, first in ipairs { "x", "theta", "alpha", "Cm", "qbar", "alpha_total", "M", "r" } do
  local ds = flight()
  local _ = ds[first][1]
  local all = true
  for i = #names, 1, -1 do all = same(ds, ref, names[i]) and all end
  check.ok(all, "every channel to the bit after reading " .. first .. " first")
end
-- iterating with ipairs over channels, reading through totable and stats
local it = flight()
local iterated = true
for _, name in ipairs(it:channels()) do
  local t = it[name]:totable()
  for i = 1, #t do iterated = iterated and t[i] == ref[name][i] end
  iterated = iterated and it[name]:stats().max == ref[name]:stats().max
end
check.ok(iterated, "totable and stats")

-- turbulence and a channel subset
local gusty = { turbulence = { intensity = 0.01, length_scale = 2 }, seed = 3 }
local gref = flight(gusty):copy()
local g = flight(gusty)
local _ = g.wg[1]
local gall = #g:channels() == 37
for _, name in ipairs(gref:channels()) do gall = same(g, gref, name) and gall end
check.ok(gall, "turbulence: every channel to the bit")
local part = flight { channels = { "theta", "Cm" } }
check.eq(#part:channels(), 3, "a subset lists only its channels")
check.ok(same(part, ref, "Cm") and same(part, ref, "theta") and same(part, ref, "t"), "a subset's values")

-- ds:add over a channel not yet read replaces it; the others are unaffected
local added = flight()
local zeros = {}
for i = 1, #added do zeros[i] = 0 end
added:add("Cm", zeros, "")
check.eq(added.Cm[5], 0, "ds:add replaced a pending channel")
local _ = added.alpha[1]   -- fills the group Cm belonged to
check.eq(added.Cm[5], 0, "the replaced channel stays replaced")
check.ok(same(added, ref, "Cn") and same(added, ref, "alpha"), "the rest of its group as computed")
check.eq(#added:channels(), 34, "no channel added twice")

-- a view may be written before it was read
local w = flight()
w.q[3] = 42
check.eq(w.q[3], 42, "a write to a channel not yet read")
check.eq(w.q[4], ref.q[4], "the rest of it computed")

-- other code gets the data set complete: slice, resample, save and load
local sl = flight():slice(0.1, 0.5)
local rsl = ref:slice(0.1, 0.5)
local sall = #sl:channels() == #rsl:channels()
for _, name in ipairs(rsl:channels()) do sall = same(sl, rsl, name) and sall end
check.ok(sall, "slice of a data set not yet read")
local rs = flight():resample(100)
check.ok(same(rs, ref:resample(100), "Cm"), "resample of a data set not yet read")
local path = "lazy_flight.csv"
flight():save(path)
local back = data.load(path)
local ball = #back:channels() == #names
for _, name in ipairs(names) do ball = same(back, ref, name) and ball end
check.ok(ball, "save of a data set not yet read reads back the same values (%.17g)")
check.eq(back:unit("M"), "N m", "units through the file")
os.remove(path)
-- a binding that reads channels itself (the regression) sees the same numbers
local fit1 = sid.regression(flight(), "Cm ~ 1 + alpha + q")
local fit2 = sid.regression(ref, "Cm ~ 1 + alpha + q")
check.eq(fit1.alpha.value, fit2.alpha.value, "regression on a data set not yet read")
check.eq(fit1.q.value, fit2.q.value, "regression on a data set not yet read")

check.done()
