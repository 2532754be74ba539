-- test_limits.lua — size limits (dynstab.limits, facilities/core/ds_limits.h):
-- a request larger than the limits is refused before it allocates, with a
-- message giving the samples, channels and bytes it would need and how to
-- raise the limit; raising the limit lets the same request run; the limits
-- come from the environment and from dynstab.limits{}, and bad values are
-- refused. Issue 14 item 4.
local check = require("check")

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
local fo = facility.tdt_fo { velocity = 60*mps, mean_alpha = 4*deg, amplitude = 10*deg, frequency = 2*Hz,
  cycles = 8, sample_rate = 1000*Hz, noise = noise.none() }

local defaults = dynstab.limits()
check.eq(defaults.max_samples, 2e7, "default max_samples")
check.eq(defaults.max_bytes, 2^31, "default max_bytes")
check.eq(defaults.max_runs, 1e7, "default max_runs")

-- the cases of issue 14: each refused with the limit's message, never "out of memory"
local function refused(what, fn, ...)
  local ok, err = pcall(fn)
  check.ok(not ok, what .. " is refused")
  err = tostring(err)
  check.ok(not err:find("out of memory", 1, true), what .. ": not an out-of-memory message: " .. err)
  for _, pat in ipairs { ... } do check.ok(err:find(pat, 1, true), what .. ": message has '" .. pat .. "': " .. err) end
  return err
end
-- 8 cycles at 2 Hz, 5 MHz, oversample 2: 4e7 internal samples on 20 signals = 6.4 GB
refused("tdt_fo at 5 MHz", function() fo:with { sample_rate = 5e6*Hz }:run { body = capsule, aero = truth, seed = 1 } end,
  "tdt_fo run would need 4e+07 samples on 20 channels (6.4 GB)", "limit of 2e+07 samples", "max_samples",
  "DYNSTAB_MAX_SAMPLES")
refused("tdt_fo at 1 THz", function() fo:with { sample_rate = 1e12*Hz }:run { body = capsule, aero = truth, seed = 1 } end,
  "8e+12 samples")
refused("tdt_fo with 1e9 cycles", function() fo:with { cycles = 1e9 }:run { body = capsule, aero = truth, seed = 1 } end,
  "1e+12 samples")
local fto = facility.tdt_fto { velocity = 60*mps, sample_rate = 1000*Hz, noise = noise.none() }
refused("tdt_fto with duration 1e9 s", function() fto:with { duration = 1e9 }:run { body = capsule, aero = truth, seed = 1 } end,
  "tdt_fto run would need 2e+12 samples on 7 channels")
refused("sim.free_flight of 1e9 s", function()
  sim.free_flight { body = capsule, aero = truth, initial = { velocity = { 20, 0, 0 } }, duration = 1e9, sample_rate = 500 }
end, "sim.free_flight would need 5e+11 samples on 38 channels")
refused("a campaign of 1e15 runs", function()
  campaign.monte_carlo { facility = fo, body = capsule, aero = truth, runs = 1e15, seed = 1,
    estimator = sid.method.regression("Cm ~ 1 + alpha + qhat") }:run { progress = false }
end, "asks for 1e+15 runs", "limit of 1e+07 runs", "max_runs")

-- the limit is the one set: a 4001-sample run (8001 internal samples) is
-- refused under max_samples = 8000 and runs under 8001
dynstab.limits { max_samples = 8000 }
local err = refused("8001 internal samples under a limit of 8000",
  function() fo:run { body = capsule, aero = truth, seed = 1 } end, "8001 samples", "limit of 8000 samples")
dynstab.limits { max_samples = 8001 }
local ds = fo:run { body = capsule, aero = truth, seed = 1 }
check.eq(#ds.t, 4001, "runs once the limit is raised")
-- bytes: 8000 × 20 × 8 = 1.28 MB
dynstab.limits { max_samples = 1e9, max_bytes = 1e6 }
refused("1.28 MB under a byte limit of 1 MB", function() fo:run { body = capsule, aero = truth, seed = 1 } end,
  "(1.28 MB)", "limit of 1 MB per request", "max_bytes", "DYNSTAB_MAX_BYTES")
check.eq(dynstab.limits().max_bytes, 1e6, "dynstab.limits() reads back what was set")
dynstab.limits { max_samples = defaults.max_samples, max_bytes = defaults.max_bytes }

-- bad limits are refused and leave the limits unchanged
check.raises(function() dynstab.limits { max_samples = -1 } end, "dynstab.limits", "max_samples")
check.raises(function() dynstab.limits { max_samples = 0/0 } end, "dynstab.limits", "max_samples")
check.raises(function() dynstab.limits { max_samples = 1/0 } end, "dynstab.limits", "max_samples")
check.raises(function() dynstab.limits { max_samples = 0.5 } end, "dynstab.limits", "max_samples", ">= 1")
check.raises(function() dynstab.limits { max_sample = 10 } end, "unknown field 'max_sample'", "did you mean 'max_samples'")
check.raises(function() dynstab.limits { max_samples = "many" } end, "max_samples")
check.eq(dynstab.limits().max_samples, defaults.max_samples, "a refused setting changes nothing")

-- from the environment: a usable value is taken, a bad one is ignored and said
local exe = os.getenv("DYNSTAB")
if exe then
  local function run(env, chunk)
    local p = assert(io.popen(env .. " '" .. exe .. "' -e '" .. chunk .. "' 2>&1"))
    local text = p:read("a")
    p:close()
    return text
  end
  check.eq(run("DYNSTAB_MAX_SAMPLES=1234", "print(dynstab.limits().max_samples)"), "1234.0\n", "DYNSTAB_MAX_SAMPLES")
  check.eq(run("DYNSTAB_MAX_RUNS=5e3", "print(dynstab.limits().max_runs)"), "5000.0\n", "DYNSTAB_MAX_RUNS")
  local text = run("DYNSTAB_MAX_BYTES=lots", "print(dynstab.limits().max_bytes)")
  check.ok(text:find("DYNSTAB_MAX_BYTES='lots' is not a number >= 1; the default is used", 1, true), text)
  check.ok(text:find("2147483648.0", 1, true), text)
end

check.done()
