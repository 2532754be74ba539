-- sid.smooth and sid.savgol on a data set: channels added with units, the
-- per-channel report, accuracy on a noisy analytic signal, errors.
local check = require("check")

local n, dt = 2001, 0.005
local t, a, q = {}, {}, {}
local seed = 12345
local function gauss()  -- a small LCG + Box-Muller: reproducible test noise
  seed = (seed * 1103515245 + 12345) % 2147483648
  local u1 = (seed + 1) / 2147483649
  seed = (seed * 1103515245 + 12345) % 2147483648
  local u2 = (seed + 1) / 2147483649
  return math.sqrt(-2 * math.log(u1)) * math.cos(2 * math.pi * u2)
end
for i = 1, n do
  t[i] = (i - 1) * dt
  a[i] = 0.1 * math.sin(3 * t[i]) + 1e-3 * gauss()
  q[i] = 2 + t[i]
end
local ds = data.new { t = t, alpha = a, q = q, units = { alpha = "rad" } }
local ds2, info = sid.smooth(ds, { "alpha", "q" })
check.eq(ds2, ds, "returns the data set")
check.ok(ds.alpha_smooth and ds.alpha_dot and ds.alpha_ddot, "channels added")
check.eq(ds:unit("alpha_dot"), "rad/s", "derivative unit")
check.eq(ds:unit("alpha_ddot"), "rad/s^2", "second derivative unit")
check.eq(ds:unit("q_dot"), "1/s", "unitless derivative")
local i = info.alpha
check.ok(i.cutoff_hz > 3 / (2 * math.pi) and i.cutoff_hz < 100, "cutoff above the signal: " .. i.cutoff_hz)
check.near(i.noise_std, 1e-3, 0.15, 0, "noise estimate")
local se = 0
for k = 101, n - 100 do se = se + (ds.alpha_dot[k] - 0.3 * math.cos(3 * t[k]))^2 end
local rms = math.sqrt(se / (n - 200))
check.ok(rms < 2 * i.sigma_dot and rms > 0.5 * i.sigma_dot, "derivative error as promised: " .. rms .. " vs " .. i.sigma_dot)
check.near(ds.q_dot[1000], 1, 0, 1e-9, "ramp derivative")
-- the end figures reach the language: larger than the interior's, and a
-- zone of ceil(N/100) samples at each end
check.eq(i.end_samples, (n + 99) // 100, "end zone")
check.ok(i.sigma_dot_end > i.sigma_dot and i.sigma_dot_end < 100 * i.sigma_dot, "end sigma above the interior's")
check.ok(i.sigma_smooth_end > 0 and i.sigma_ddot_end > 0, "end figures for value and second derivative")

-- hand-set cutoff
local _, info2 = sid.smooth(ds, "alpha", { cutoff = 5 * Hz })
check.near(info2.alpha.cutoff_hz, 5, 1e-12, 0, "hand cutoff")

-- Savitzky-Golay for comparison
sid.savgol(ds, "alpha", { window = 41, order = 3 })
check.ok(ds.alpha_sg and ds.alpha_sg_dot and ds.alpha_sg_ddot, "savgol channels")
check.near(ds.alpha_sg_dot[1000], 0.3 * math.cos(3 * t[1000]), 0, 0.05, "savgol derivative")

check.raises(function() sid.smooth(ds, "beta") end, "sid.smooth", "no channel 'beta'")
check.raises(function() sid.smooth(ds, { "alpha", 3 }) end, "sid.smooth", "element 2")
check.raises(function() sid.smooth(ds, "alpha", { cuttoff = 3 }) end, "unknown field 'cuttoff'", "cutoff")
check.raises(function() sid.smooth(ds, "alpha", { cutoff = -1 }) end, "field 'cutoff' must be positive")
check.raises(function() sid.savgol(ds, "alpha", { window = 20 }) end, "sid.savgol", "odd")
local tiny = data.new { t = { 0, 1, 2 }, x = { 1, 2, 3 } }
check.raises(function() sid.smooth(tiny, "x") end, "sid.smooth", "at least 8 samples")
check.done()
