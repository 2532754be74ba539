-- test_oe_fto_bias.lua — issue 6's free-to-oscillate check: output error on
-- 250 facility.tdt_fto runs with the facility's default noise (encoder
-- 0.01°, q 0.05 % FS) and default bearing (viscous + Coulomb friction,
-- centring spring), each record fitted jointly with its wind-off tare
-- (the default), so that the mechanism is estimated, not absorbed into Cma
-- and Cmq. Checks, with tolerances from the sampling error of 250 runs:
--   - every fit succeeds and converges;
--   - |mean − truth| < 3 standard errors of the mean (std/√250) for Cmq and
--     Cma (issue 13 item 6; the 1 % it had was 282 standard errors);
--   - the mean σ̂ over the sample std within 1 ± 3/√(2·250);
--   - the ±2σ coverage of the bounds (Cmq, and Cma, whose bound includes
--     the error of the measured q̄) lies in the 3σ binomial band of 250
--     draws around the Gaussian 95.45 % (the bounds are honest).
-- About 0.75 s CPU per run (two 6 s records at 1 kHz, 9 free parameters),
-- in two threads.
local check = require("check")

local runs = 250
local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
local fto = facility.tdt_fto { velocity = 60*mps, release_alpha = 12*deg, duration = 6*sec,
                               sample_rate = 1000*Hz }

-- One fit through sid.output_error with every default: the tare is in the
-- fit, the tolerances are the FTO ones, it converges, and Cmq is within 4
-- CRB of the truth (a 4σ check of one Gaussian draw fails 6e-5 of the time).
local ds = fto:run { body = capsule, aero = truth, seed = 7 }
local fit, rep = sid.output_error(ds)
print(fit)
check.ok(fit.converged, "default FTO fit did not converge")
check.ok(fit.alpha0_tare ~= nil, "the tare is not in the default fit")
check.ok(math.abs(fit.Cmq.value - fit.Cmq.truth) < 4 * fit.Cmq.crb, "one fit's Cmq beyond 4 CRB")
print(string.format("one default fit: %d iterations, %d simulations", rep.iterations, rep.simulations))

local mc = campaign.monte_carlo {
  facility = fto, body = capsule, aero = truth, runs = runs, seed = 2026,
  estimators = { output_error = sid.method.output_error {} },
}
local res = mc:run { threads = 2 }
print(res:summary())
check.eq(#res.failures, 0, "failed fits")
local nonconv = 0
for i = 1, runs do
  local e = res:estimates(i)
  if e and not e.converged then nonconv = nonconv + 1 end
end
check.eq(nonconv, 0, "fits that did not converge")

local row = {}
for _, r in ipairs(res:summary()) do row[r.name] = r end
local q = row.Cmq
check.eq(q.n, runs, "Cmq estimates")
local se = q.std / math.sqrt(q.n)
print(string.format("Cmq: truth %.6g, mean %.8g, bias %.3g (%.4f %% of truth, %.2f standard errors), std %.3g, " ..
                    "standard error of the mean %.3g (%.4f %%)",
                    q.truth, q.mean, q.bias, 100 * q.bias / math.abs(q.truth), q.bias / se, q.std, se,
                    100 * se / math.abs(q.truth)))
-- issue 13 item 6: the bias within 3 standard errors of the mean (not 1 %,
-- which was 282 of them), and the bounds the right size: the mean σ̂ over
-- the sample std within 1 ± 3/√(2n) (the sampling error of a std from n
-- Gaussian draws is std/√(2n))
check.ok(math.abs(q.bias) < 3 * se, "mean Cmq more than 3 standard errors from the truth")
local band = 3 / math.sqrt(2 * q.n)
for _, name in ipairs { "Cmq", "Cma" } do
  local r = row[name]
  local ratio = r.std_error / r.std
  print(string.format("%s: mean std_error %.4g, sample std %.4g, ratio %.4f (band 1 ± %.4f)", name,
                      r.std_error, r.std, ratio, band))
  check.ok(math.abs(ratio - 1) < band, name .. ": mean std_error / std outside 1 ± 3/sqrt(2n)")
end
local sea = row.Cma.std / math.sqrt(row.Cma.n)
print(string.format("Cma: bias %.3g (%.2f standard errors)", row.Cma.bias, row.Cma.bias / sea))
check.ok(math.abs(row.Cma.bias) < 3 * sea, "mean Cma more than 3 standard errors from the truth")

-- coverage: Binomial(250, 0.9545), 3σ band
local p0 = 0.9545
local sd = math.sqrt(p0 * (1 - p0) / runs)
local lo, hi = p0 - 3 * sd, math.min(1, p0 + 3 * sd)
print(string.format("Cmq ±2σ coverage %.1f %% (band %.1f–%.1f %%)", 100 * q.coverage, 100 * lo, 100 * hi))
check.ok(q.coverage >= lo and q.coverage <= hi, "Cmq ±2σ coverage outside the binomial band")
-- Cma's error is mostly the measured q̄'s (the CRB alone would cover ~12 %):
-- its bound must carry that part too
print(string.format("Cma ±2σ coverage %.1f %% (std %.3g, mean bound %.3g)", 100 * row.Cma.coverage,
                    row.Cma.std, row.Cma.std_error))
check.ok(row.Cma.coverage >= lo and row.Cma.coverage <= hi, "Cma ±2σ coverage outside the binomial band")

check.done()
