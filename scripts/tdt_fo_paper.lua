-- tdt_fo_paper.lua — the source paper's two TDT forced-oscillation data
-- sets, 250 runs each, reduced by the linear dynamic derivative model
-- (regression), the integration method and the specific point method:
--   data set 1: constant conditions (mean α 4°, amplitude 10°, 2 Hz), white
--               measurement noise only (the facility's default noise set);
--   data set 2: mean α, amplitude and frequency normally varied per run.
-- Prints, per method and parameter: truth, mean, std, bias, RMSE and the
-- ±2σ coverage (fraction of runs whose estimate ± 2 std errors holds the
-- truth). The paper reports a mean Cmq of −0.0248 (truth −0.025) for both.
-- Under the test harness (DYNSTAB_TEST=1) each data set has 25 runs; the
-- accuracy asserts at the end are statistical and hold at either count.
-- Each data set is one campaign (campaign.monte_carlo): runs in parallel on
-- every core, the three estimators applied to every run.

local runs = os.getenv("DYNSTAB_TEST") and 25 or 250

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }

local fo = facility.tdt_fo { mode = "motion", velocity = 60*mps, mean_alpha = 4*deg, amplitude = 10*deg,
                             frequency = 2*Hz, cycles = 8, sample_rate = 1000*Hz }

-- The three reductions, as estimator specs applied to every run in C.
local estimators = {
  regression = sid.method.regression("Cm ~ 1 + alpha + qhat"),
  integration = sid.method.integration(),
  specific_point = sid.method.specific_point(),
}

local function study(label, vary)
  local mc = campaign.monte_carlo { facility = fo, body = capsule, aero = truth, runs = runs, seed = 2026,
                                    vary = vary, estimators = estimators }
  local res = mc:run {}
  print(string.format("\n%s — %d runs (%.2f s on %d threads)", label, runs, res.seconds, res.threads))
  print(res:summary())
  return res
end

local set1 = study("Data set 1: constant conditions (alpha0 4 deg, A 10 deg, 2 Hz), white noise", nil)

-- Data set 2: conditions drawn per run (reproducibly: run i of field f draws
-- from the Philox stream (2026, i, "vary.f")).
local set2 = study("Data set 2: mean alpha ~ N(4, 2) deg, amplitude ~ N(10, 1) deg, frequency ~ N(2, 0.2) Hz", {
  mean_alpha = dist.normal(4*deg, 2*deg), amplitude = dist.normal(10*deg, 1*deg), frequency = dist.normal(2*Hz, 0.2*Hz),
})

-- The figure the paper quotes, then what holds at any run count (so the
-- 25-run ctest version asserts it too): every method's mean Cmq and Cma
-- within 3 standard errors of the mean of the truth, and the ±2σ coverage
-- inside the binomial band 0.9545 ± 3 √(0.9545 · 0.0455 / n) (the specific
-- point bound is the Student interval of its cycles, sid/forced_oscillation/fo_methods.h).
for label, res in pairs { ["data set 1"] = set1, ["data set 2"] = set2 } do
  assert(#res.failures == 0, "a run failed: " .. (res.failures[1] and res.failures[1].reason or ""))
  for _, method in ipairs { "regression", "integration", "specific_point" } do
    for _, r in ipairs(res[method]:summary()) do
      if r.name == "Cmq" and method == "regression" then
        print(string.format("%s: mean Cmq (regression) %.5f vs truth %.3f: %.2f %% (paper: -0.0248)", label, r.mean,
                            r.truth, 100 * r.bias_truth))
      end
      if r.name == "Cmq" or r.name == "Cma" then
        local sem, pc = r.std / math.sqrt(r.n), 0.954499736
        local band = 3 * math.sqrt(pc * (1 - pc) / r.n)
        assert(math.abs(r.bias) < 3 * sem, string.format("%s %s %s: bias %.3g is %.1f standard errors of the mean",
                                                          label, method, r.name, r.bias, r.bias / sem))
        assert(math.abs(r.coverage - pc) < band, string.format("%s %s %s: coverage %.3f outside %.3f ± %.3f",
                                                               label, method, r.name, r.coverage, pc, band))
      end
    end
  end
end
