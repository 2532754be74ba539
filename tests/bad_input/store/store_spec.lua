-- store_spec.lua — the small campaign of the store cases (helper, not a
-- case): 20 forced-oscillation runs of 2 cycles at 200 Hz with a regression,
-- quick enough to make and resume under the sanitizers.
local capsule = model.body { name = "capsule", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local fo = facility.tdt_fo { velocity = 60*mps, mean_alpha = 4*deg, amplitude = 10*deg, frequency = 2*Hz,
  cycles = 2, sample_rate = 200*Hz }
return campaign.monte_carlo {
  facility = fo, body = capsule, aero = aero.linear { CA = 1.05, CNa = -0.1, Cma = -0.17, Cmq = -0.025 },
  runs = 20, seed = 14, vary = { mean_alpha = dist.normal(4*deg, 1*deg) },
  estimator = sid.method.regression("Cm ~ 1 + alpha + qhat"),
}
