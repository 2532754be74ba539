-- test_effective_damping.lua — the effective pitch damping a linear fit
-- measures on the nonlinear capsule, Cmq(αT) = C0 [1 − (αT/αz)²]
-- (docs/flagship.md §2, used by scripts/flagship.lua as the reference):
--
-- 1. the closed form for a planar oscillation α = α0 + A sin ωt,
--    Cmq,eff = C0 [1 − (α0² + A²/4)/αz²], equals the energy-equivalent
--    average ∫ Cmq(α) α̇² dt / ∫ α̇² dt by quadrature over one period (the
--    algebra of the derivation; catches a wrong factor such as A²/2);
-- 2. a noise-free forced-oscillation run of the nonlinear truth, reduced by
--    regression on Cm ~ 1 + alpha + qhat, gives that value — in pitch and
--    on the rolled (yaw) rig for Cnr — within the record's truncation bound
--    (catches a simulator or reference that uses |α| wrongly, the wrong
--    plane, or a fit that is not the energy projection);
-- 3. the rate²-weighted form the script uses for free records reproduces
--    the closed form on the sampled planar motion, and gives the circular
--    coning value C0 [1 − αT²/αz²] for constant αT.

local C0, az = 0.025, 5 * deg
local function cmq(aT) return C0 * (1 - (aT / az) ^ 2) end
local function closed(a0, A) return C0 * (1 - (a0 ^ 2 + A ^ 2 / 4) / az ^ 2) end
local failures = 0
local function check(ok, msg)
  if not ok then failures = failures + 1; print("FAIL: " .. msg) else print("ok: " .. msg) end
end

-- 1. Quadrature: the trapezoidal rule over a whole period of a periodic
-- trigonometric polynomial (degree 4 here) is exact with more than 4 points,
-- so 64 points leave rounding only.
for _, c in ipairs { { 4 * deg, 10 * deg }, { 0, 10 * deg }, { 0, 4 * deg }, { 8 * deg, 3 * deg }, { -6 * deg, 12 * deg } } do
  local a0, A = c[1], c[2]
  local num, den, M = 0, 0, 64
  for k = 0, M - 1 do
    local ph = 2 * math.pi * k / M
    local w = math.cos(ph) ^ 2
    num = num + w * cmq(math.abs(a0 + A * math.sin(ph)))
    den = den + w
  end
  local q = num / den
  check(math.abs(q - closed(a0, A)) < 1e-15, string.format("quadrature %.3g/%.3g deg: %.15g vs closed form %.15g",
    a0 / deg, A / deg, q, closed(a0, A)))
end
check(math.abs(closed(0, 2 * az)) < 1e-18, "the effective damping vanishes at A = 2 alpha_z (the limit cycle)")

-- 2. Noise-free forced oscillation. The record is sampled at N points over
-- whole cycles plus one endpoint; the higher harmonics of Cmq(α) q̂ (cos 3ωt)
-- are orthogonal to the regressors over whole cycles, and the extra sample
-- breaks that by at most O(1/N) of the nonlinear part's size: the bound is
-- 4/N × |C0| (α0² + A²/4)/αz² (N = 4000 here).
local capsule = model.body { name = "c", diameter = 8 * inch, mass = 0.953 * kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30 * 8 * inch, 0, 0 } }
local nl = aero.linear { CA = 1.05, CNa = -0.1, Cma = -0.17, damping = { C0 = C0, alpha_z = az } }
local has_axis = false
for _, f in ipairs(facility.declaration("tdt_fo")) do has_axis = has_axis or f.name == "axis" end
for _, c in ipairs { { 4 * deg, 10 * deg }, { 0, 10 * deg }, { 0, 4 * deg }, { 8 * deg, 3 * deg } } do
  local fo = facility.tdt_fo { mode = "motion", velocity = 60 * mps, mean_alpha = c[1], amplitude = c[2],
    frequency = 2 * Hz, cycles = 8, sample_rate = 1000 * Hz, noise = noise.none() }
  local ds = fo:run { body = capsule, aero = nl, seed = 1 }
  local n = #ds.t - 1
  local bound = 4 / n * math.abs(C0) * (c[1] ^ 2 + c[2] ^ 2 / 4) / az ^ 2
  local fit = sid.regression(ds, "Cm ~ 1 + alpha + qhat")
  local want = closed(c[1], c[2])
  check(math.abs(fit.Cmq.value - want) < bound, string.format(
    "FO %.3g/%.3g deg: regression Cmq %.8g vs effective %.8g (|diff| %.2g < %.2g)", c[1] / deg, c[2] / deg,
    fit.Cmq.value, want, math.abs(fit.Cmq.value - want), bound))
  check(math.abs(fit.Cma.value + 0.17) < 1e-6, string.format("FO %.3g/%.3g deg: Cma %.8g stays linear", c[1] / deg,
    c[2] / deg, fit.Cma.value))
  if has_axis then
    local y = fo:with { axis = "yaw" }:run { body = capsule, aero = nl, seed = 1 }
    local fy = sid.regression(y, "Cn ~ 1 + beta + rhat")
    check(math.abs(fy.Cnr.value - want) < bound, string.format("FO yaw %.3g/%.3g deg: regression Cnr %.8g vs effective %.8g",
      c[1] / deg, c[2] / deg, fy.Cnr.value, want))
    check(math.abs(fy.Cnb.value - 0.17) < 1e-6, string.format("FO yaw: Cnb %.8g (the axisymmetric mirror of Cma)", fy.Cnb.value))
  end
  -- 3. the rate²-weighted mean on the sampled record = the closed form
  -- within the same truncation bound
  local aT, rate = {}, {}
  for i = 1, #ds.t do
    local ph = 2 * math.pi * 2 * ds.t[i]
    aT[i] = math.abs(c[1] + c[2] * math.sin(ph))
    rate[i] = math.cos(ph)
  end
  local num, den = 0, 0
  for i = 1, #rate do num = num + rate[i] ^ 2 * cmq(aT[i]); den = den + rate[i] ^ 2 end
  check(math.abs(num / den - want) < bound, string.format("rate^2-weighted mean %.8g vs %.8g", num / den, want))
end
-- circular coning at constant total angle: the weight is constant, so the
-- mean is Cmq(αT) itself — four times the planar A²-term
local coning = cmq(6 * deg)
check(math.abs(coning - C0 * (1 - (6 * deg) ^ 2 / az ^ 2)) < 1e-15 and coning < closed(0, 6 * deg),
  "coning at 6 deg: " .. coning .. " (planar of the same amplitude: " .. closed(0, 6 * deg) .. ")")

if failures > 0 then error(failures .. " check(s) failed") end
print("all effective-damping checks passed")
