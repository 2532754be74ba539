-- tdt_fto.lua — TDT free-to-oscillate, 250 runs with the default noise
-- and (assumed) bearing, reduced by the decay envelope (viscous, and
-- Coulomb-aware), by regression on the smoothed records, and by output
-- error (each record fitted jointly with its wind-off tare, the mechanism
-- estimated with the aerodynamics); then the investigation of the source paper's FTO result
-- (mean Cmq −0.0023 for a truth of −0.025): noise-free runs under the
-- candidate causes, one at a time, to see which can produce a ~10× too
-- small damping. Under the test harness (DYNSTAB_TEST=1): 25 runs (the
-- accuracy asserts hold at either count).

local runs = os.getenv("DYNSTAB_TEST") and 25 or 250
-- DYNSTAB_FTO_PART=candidates runs the last part alone (the noise-free
-- candidate study that docs/tdt.md §7 quotes and tests/sh/test_doc_results.sh
-- regenerates).
local candidates_only = os.getenv("DYNSTAB_FTO_PART") == "candidates"

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
local fto = facility.tdt_fto { velocity = 60*mps, release_alpha = 12*deg, duration = 6*sec, sample_rate = 1000*Hz }
print(fto)

if not candidates_only then
  -- The Monte Carlo is one campaign: every reduction applied to every run.
  local mc = campaign.monte_carlo {
    facility = fto, body = capsule, aero = truth, runs = runs, seed = 2026,
    estimators = {
      decay_envelope = sid.method.decay_envelope { coulomb = false },
      decay_coulomb = sid.method.decay_envelope { coulomb = true },     -- Coulomb-aware
      regression = sid.method.fto_regression { coulomb = true },
      output_error = sid.method.output_error {},   -- with the tare, FTO tolerances
    },
  }
  local res = mc:run {}
  print(string.format("\nFree-to-oscillate, %d runs (release 12 deg, 6 s, default noise and bearing; %.2f s on %d threads)",
                      runs, res.seconds, res.threads))
  print(res:summary())
  local function cmq_row(est)
    for _, r in ipairs(res[est]:summary()) do if r.name == "Cmq" then return r end end
  end
  print(string.format("\n  %-15s %9s %11s %10s %10s %10s %10s %10s", "Cmq by", "truth", "mean", "std", "bias",
                      "bias/truth", "rmse", "±2σ cover"))
  for _, est in ipairs { "decay_envelope", "decay_coulomb", "regression", "output_error" } do
    local r = cmq_row(est)
    print(string.format("  %-15s %9.4g %11.7g %10.3g %10.3g %9.3f%% %10.3g %9.1f%%", est, r.truth, r.mean, r.std,
                        r.bias, 100 * r.bias_truth, r.rmse, 100 * r.coverage))
  end
  local mq = cmq_row("decay_envelope")
  print(string.format("mean Cmq (decay envelope) %.5f vs truth -0.025: %.2f %% (paper: -0.0023)", mq.mean,
                      100 * (mq.mean + 0.025) / 0.025))
  assert(#res.failures == 0, "a run failed: " .. (res.failures[1] and res.failures[1].reason or ""))
  -- At any run count (so under ctest's 25 too): the plain envelope's bias is
  -- the bearing's Coulomb friction (2.8 %, far above its scatter: docs/tdt.md
  -- §6), so it is asserted as a bound, 5 %; output error, which models the
  -- bearing, is unbiased within 3 standard errors of the mean. (The
  -- Coulomb-aware envelope's 250-run bias is 2.6 of its standard errors:
  -- not asserted, noted in docs/tdt.md.)
  assert(math.abs(mq.mean + 0.025) <= 0.05 * 0.025, "FTO mean Cmq (decay envelope) not within 5 % of the truth")
  local oe = cmq_row("output_error")
  assert(math.abs(oe.bias) < 3 * oe.std / math.sqrt(oe.n),
         string.format("output error: bias %.3g is %.1f standard errors of the mean", oe.bias,
                       oe.bias / (oe.std / math.sqrt(oe.n))))

end

-- Where could −0.0023 come from? One candidate at a time, noise-free.
print("\nCandidate causes of the paper's FTO result (noise-free runs, decay envelope):")
local clean = fto:with { noise = noise.none() }
local function show(label, f, opts)
  local est = sid.decay_envelope(f:run { body = capsule, aero = truth }, opts)
  print(string.format("  %-62s Cmq %9.5f (%6.1f %% of truth)", label, est.Cmq.value, 100 * est.Cmq.value / -0.025))
end
show("default bearing, tare subtracted", clean, {})
show("default bearing, wind-off damping not removed", clean, { tare = false })
show("frictionless bearing", clean:with { friction = { viscous = 0, coulomb = 0 } }, {})
for _, c in ipairs { 3e-4, 1e-3, 1.25e-3, 1.5e-3 } do
  show(string.format("Coulomb %.2f mN m, viscous envelope (exponential) fit", c * 1e3), clean:with { friction = { coulomb = c } }, {})
  show(string.format("Coulomb %.2f mN m, Coulomb-aware fit", c * 1e3), clean:with { friction = { coulomb = c } }, { coulomb = true })
end
show("stiffer centring spring (2 N m/rad), Coulomb 1 mN m", clean:with { spring = 2, friction = { coulomb = 1e-3 } }, {})
show("anti-alias filter at 5 Hz (common lag on alpha)", clean:with { filter_cutoff = 5*Hz }, {})
