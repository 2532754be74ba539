-- test_fo_reference.lua — forced-oscillation campaign estimates against a
-- stored reference (tests/data/fo_campaign_estimates.tsv), so that a change
-- made for speed (or anything else) that moves an estimate is caught: every
-- run's Cm0, Cma, Cmq and their standard errors for the three estimators
-- the flagship applies (regression, integration, specific point), in
-- motion mode with conditions varied per run and in torque mode.
--
-- Tolerances. Motion mode has no solver: the motion is prescribed, the noise
-- drawn from fixed Philox streams, and the reduction and estimators are
-- direct arithmetic, so only a reordering of floating-point operations can
-- move a result, by a few rounding errors amplified by the fits'
-- conditioning: 1e-9 relative (the rounding level is ~1e-13) catches any
-- change in what is computed while allowing a reordered sum. Torque mode
-- integrates the rig with CVODES at rtol 1e-10 and trims the drive until
-- the motion's mean and amplitude are within 1e-9 of the amplitude: the
-- motion itself is known to ~1e-9 relative, which moves Cma by about as
-- much and Cmq — the out-of-phase part, k·Cmq/Cma ≈ 2e-3 of the in-phase
-- moment — by up to ~5e-7 relative: 2e-6 relative.
--
-- The reference pins the noise draws, not physics: its values are one set of
-- noisy estimates. It was written by the code before the speed work of
-- issue 20 (commit 3c56f4d) and written again when the balance, encoder and
-- q̄ noise moved from Box–Muller to the ziggurat sampler (rng.h
-- ds_rng_normals: the same distribution, other numbers from the same
-- streams). Why the new values are right: the noise-free runs still give
-- the truth (tests/c/test_tdt_fo.c, test_tdt.lua, to 1e-6 and better), the
-- sampler passes its distribution tests (tests/c/test_rng.c), and 8,500
-- campaign runs before and after agree in mean, std and coverage of every
-- estimate within their standard errors (docs/campaigns.md); here, each
-- run's new estimate differs from its old one by ~√2 of its σ, as two
-- independent draws do, and the regression/integration bounds by ~2 %.
-- Written a third time when the ziggurat came to make two normals of each
-- Philox output (32 bits each) and the balance to draw its components'
-- noise one after the other (issue 20, third round): the same checks, and
-- 27,000 campaign runs before and after within their standard errors
-- (docs/campaigns.md); per run the estimates moved by 1.2–1.75 of their σ
-- (rms), the regression/integration bounds by ≤ 1.5 % (motion) and ≤ 5 %
-- (torque).
-- Regenerate: `dynstab tests/lua/test_fo_reference.lua --write FILE`.
local check = require("check")

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
local estimators = { regression = sid.method.regression("Cm ~ 1 + alpha + qhat"),
                     integration = sid.method.integration(), specific_point = sid.method.specific_point() }
local cases = {
  { name = "motion", rtol = 1e-9, runs = 8,
    fo = facility.tdt_fo { mode = "motion", velocity = 60*mps, mean_alpha = 4*deg, amplitude = 10*deg,
                           frequency = 2*Hz, cycles = 8, sample_rate = 1000*Hz },
    vary = { mean_alpha = dist.normal(4*deg, 2*deg), amplitude = dist.normal(10*deg, 1*deg),
             frequency = dist.normal(2*Hz, 0.2*Hz) } },
  { name = "torque", rtol = 2e-6, runs = 2,
    fo = facility.tdt_fo { mode = "torque", velocity = 60*mps, mean_alpha = 4*deg, amplitude = 10*deg,
                           frequency = 2*Hz, cycles = 4, sample_rate = 1000*Hz } },
}
local params = { "Cm0", "Cma", "Cmq" }

-- rows: case, estimator, run, then value and standard error of each parameter
local rows = {}
for _, c in ipairs(cases) do
  local res = campaign.monte_carlo { facility = c.fo, body = capsule, aero = truth, runs = c.runs, seed = 2026,
                                     vary = c.vary, estimators = estimators }:run { threads = 1, progress = false }
  check.eq(#res.failures, 0, c.name .. ": failed runs")
  for _, est in ipairs { "integration", "regression", "specific_point" } do
    for i = 1, c.runs do
      local e = res[est]:estimates(i)
      local row = { case = c.name, estimator = est, run = i, rtol = c.rtol, v = {} }
      for _, p in ipairs(params) do
        row.v[#row.v + 1] = e[p].value
        row.v[#row.v + 1] = e[p].std_error
      end
      rows[#rows + 1] = row
    end
  end
end

local function key(r) return r.case .. " " .. r.estimator .. " " .. r.run end

if arg and arg[1] == "--write" then
  local f = assert(io.open(assert(arg[2], "--write FILE"), "w"))
  f:write("# forced-oscillation campaign estimates (tests/lua/test_fo_reference.lua); hexadecimal floats, exact\n")
  f:write("# case\testimator\trun\tCm0\tse_Cm0\tCma\tse_Cma\tCmq\tse_Cmq\n")
  for _, r in ipairs(rows) do
    local hex = {}
    for _, v in ipairs(r.v) do hex[#hex + 1] = string.format("%a", v) end
    f:write(string.format("%s\t%s\t%d\t%s\n", r.case, r.estimator, r.run, table.concat(hex, "\t")))
  end
  f:close()
  print(string.format("wrote %d rows to %s", #rows, arg[2]))
  return
end

local path = assert(os.getenv("DYNSTAB_SOURCE_DIR"), "run by ctest (DYNSTAB_SOURCE_DIR)") .. "/tests/data/fo_campaign_estimates.tsv"
local want = {}
for line in io.lines(path) do
  if line:sub(1, 1) ~= "#" then
    local f = {}
    for field in line:gmatch("[^\t]+") do f[#f + 1] = field end
    local v = {}
    for j = 4, #f do v[#v + 1] = tonumber(f[j]) end
    want[f[1] .. " " .. f[2] .. " " .. f[3]] = v
  end
end
local names = { "Cm0", "se(Cm0)", "Cma", "se(Cma)", "Cmq", "se(Cmq)" }
local compared, worst = 0, 0
for _, r in ipairs(rows) do
  local w = want[key(r)]
  if check.ok(w ~= nil, key(r) .. " is in the reference") then
    for j = 1, #names do
      check.near(r.v[j], w[j], r.rtol, 1e-15, key(r) .. " " .. names[j])
      if w[j] ~= 0 then worst = math.max(worst, math.abs(r.v[j] - w[j]) / math.abs(w[j])) end
      compared = compared + 1
    end
  end
end
check.eq(compared, 6 * (8 + 2) * 3, "values compared")
print(string.format("%d estimates compared with the reference; largest relative difference %.3g", compared, worst))
check.done()
