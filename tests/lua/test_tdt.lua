-- test_tdt.lua — the TDT facilities from the language: constructors and
-- their checks, fields, copies, noise sets by name, runs, and the
-- oscillatory reductions (noise-free → truth; estimator specs).
local check = require("check")

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }

-- constructor checks, messages naming the field
check.raises(function() facility.tdt_fo { frequency = -2*Hz } end,
  "facility.tdt_fo: field 'frequency' must be positive (got -2 Hz)")
check.raises(function() facility.tdt_fo { frequncy = 2*Hz } end, "unknown field 'frequncy'", "did you mean 'frequency'")
check.raises(function() facility.tdt_fo { mode = "torqe" } end, "mode")
check.raises(function() facility.tdt_fo { noise = noise.set { camera = noise.white { sigma = 1 } } } end,
  "no noise source 'camera'")
check.raises(function() facility.tdt_fo { balance = { statoin = 0 } } end, "did you mean 'station'")
check.raises(function() facility.tdt_fto { stops = { low = 10*deg, high = 5*deg } } end, "stops")

-- fields, copies
local fo = facility.tdt_fo { velocity = 60*mps, mean_alpha = 4*deg, amplitude = 10*deg, frequency = 2*Hz,
  cycles = 8, sample_rate = 1000*Hz }
check.near(fo.frequency, 2, 0, 0, "f.frequency")
check.near(fo.mean_alpha, 4*deg, 1e-15, 0, "f.mean_alpha")
check.eq(fo.name, "tdt_fo")
local f3 = fo:with { frequency = 3*Hz }
check.near(f3.frequency, 3, 0, 0, "with: copy changed")
check.near(fo.frequency, 2, 0, 0, "with: original unchanged")
check.raises(function() fo:with { frequency = -1 } end, "frequency", "positive")
check.ok(tostring(fo):find("frequency = 2 Hz", 1, true), "tostring lists fields with units")
local names = {}
for _, n in ipairs(fo:fields()) do names[n] = true end
check.ok(names.mean_alpha and names["balance.full_scale.MY"], "fields()")
-- one declaration: the constructor, :with and a campaign's vary check a field alike
check.raises(function() facility.tdt_fo { velocity = 0 } end, "field 'velocity' must be positive (got 0 mps)")
check.raises(function() fo:with { velocity = 0 } end, "field 'velocity' must be positive (got 0 mps)")
check.raises(function() facility.tdt_fto {}:with { velocity = 0 } end, "field 'velocity' must be positive (got 0 mps)")
check.raises(function() facility.tdt_fo { oversample = 2.5 } end, "field 'oversample' must be a whole number")
check.raises(function() fo:with { oversample = 2.5 } end, "field 'oversample' must be a whole number")
check.raises(function() fo:with { settle_cycles = -1 } end, "field 'settle_cycles' must not be negative")
check.raises(function() fo:with { filter_order = 3 } end, "field 'filter_order' must be 0 (off), 2, 4, 6 or 8")
check.raises(function() fo:with { ["balance.full_scale.MY"] = -1 } end, "must be positive (got -1 N m)")
check.near(fo:with { balance = { full_scale = { MY = 2 } } }["balance.full_scale.MY"], 2, 0, 0, "nested with")
-- mode and gas are fields like any other: read, printed, set by name
check.eq(fo.mode, "motion")
check.eq(fo.gas, "air")
check.eq(fo:with { gas = "r134a" }.gas, "r134a")
check.eq(facility.tdt_fto { gas = "r134a" }.gas, "r134a")
check.ok(tostring(fo):find('mode = "motion"', 1, true) and tostring(fo):find('gas = "air"', 1, true), "tostring: mode, gas")
check.raises(function() fo:with { gas = "helium" } end, "field 'gas' must be one of 'air', 'r134a' (got 'helium')")
check.near(fo["noise.balance"], 1, 0, 0, "noise scale by field name")
check.near(fo:with { ["noise.balance"] = 2 }["noise.balance"], 2, 0, 0, "noise scale set by name")

-- noise sets
local ns = noise.set { balance = noise.white { fraction_of_full_scale = 0.001 }, q = noise.white { sigma = 0.5*Pa } }
check.eq(#ns, 2)
check.near(ns.balance.fraction_of_full_scale, 0.001, 0, 0, "set.balance")
check.near(ns:scaled { balance = 2 }.balance.scale, 2, 0, 0, "scaled")
check.near(ns.balance.scale, 1, 0, 0, "scaled is a copy")
check.raises(function() ns:scaled { camera = 2 } end, "no source 'camera'")
check.eq(#noise.none(), 0)
check.ok(tostring(ns):find("balance = noise.white", 1, true), "set prints")

-- dewpoint (a field added through the declaration alone): moist air reaches the run's gas state.
-- Expected density by Dalton with the Buck saturation pressure, computed here
-- independently of air.c: e_s(T) = 611.21 exp((18.678 - t/234.5) t / (257.14 + t)), t in degC.
local Td, T, p = 283.15, 293.15, 101325
local tc = Td - 273.15
local pv = 611.21 * math.exp((18.678 - tc / 234.5) * tc / (257.14 + tc))
local rho_moist = (p - pv) / (287.05 * T) + pv / (461.5 * T)
local moist = fo:with { dewpoint = Td, cycles = 1, noise = noise.none() }:run { body = capsule, aero = truth }
check.near(moist.meta.density, rho_moist, 2e-3 * rho_moist, 0, "moist-air density from the dewpoint field")
check.near(moist.meta.density, air.tunnel { temperature = T, pressure = p, dewpoint = Td }.density, 1e-12, 0,
  "the run's gas is air.tunnel's")
check.raises(function() facility.tdt_fo { dewpoint = 300 } end, "dew point 300.00 K is above the temperature")
check.raises(function() facility.tdt_fo { gas = "r134a", dewpoint = 280 } end, "not to R-134a")
check.raises(function() fo:with { dewpoint = 283.15 }:with { temperature = 280 } end, "above the temperature")

-- noise-free runs: the three methods return the truth
local clean = fo:with { noise = noise.none() }
local ds = clean:run { body = capsule, aero = truth, seed = 1 }
check.eq(#ds.t, 4001)
check.eq(ds.meta.facility, "tdt_fo")
check.near(ds.truth.Cmq, -0.025, 0, 0, "truth in metadata")
local fits = {
  sid.regression(ds, "Cm ~ 1 + alpha + qhat"),
  sid.integration_method(ds),
  sid.specific_point(ds),
  sid.method.integration():apply(ds),
  sid.method.specific_point():apply(ds),
}
for i, fit in ipairs(fits) do
  check.near(fit.Cmq.value, -0.025, 1e-6, 0, "Cmq, method " .. i)
  check.near(fit.Cma.value, -0.17, 1e-6, 0, "Cma, method " .. i)
end
-- re-reduction of the raw channels gives the same coefficients
local cm5 = ds.Cm[5]
sid.tdt_reduce(ds)
check.near(ds.Cm[5], cm5, 1e-14, 0, "tdt_reduce reproduces the run's reduction")

-- noisy run: the same seed reproduces the run; another seed differs
local a1 = fo:run { body = capsule, aero = truth, seed = 3, run_index = 5 }
local a2 = fo:run { body = capsule, aero = truth, seed = 3, run_index = 5 }
local a3 = fo:run { body = capsule, aero = truth, seed = 3, run_index = 6 }
check.eq(a1.bal_MY[100], a2.bal_MY[100], "reproducible")
check.ok(a1.bal_MY[100] ~= a3.bal_MY[100], "run index changes the draws")
-- switching q noise off leaves the balance draws unchanged
local a4 = fo:with { ["noise.q"] = 0 }:run { body = capsule, aero = truth, seed = 3, run_index = 5 }
check.eq(a1.bal_MY[100], a4.bal_MY[100], "independent streams per source")

-- torque mode runs and reduces
local tq = facility.tdt_fo { mode = "torque", noise = noise.none() }
local dt = tq:run { body = capsule, aero = truth }
check.near(sid.regression(dt, "Cm ~ 1 + alpha + qhat").Cmq.value, -0.025, 1e-6, 0, "torque mode")
check.ok(dt.drive_torque ~= nil, "drive torque channel")

-- free-to-oscillate, no friction, noise-free: the decay envelope returns the truth
local fto = facility.tdt_fto { friction = { viscous = 2e-5, coulomb = 0 }, noise = noise.none() }
local d2 = fto:run { body = capsule, aero = truth }
local est = sid.decay_envelope(d2)
check.near(est.Cmq.value, -0.025, 2e-3, 0, "FTO decay, viscous friction only")
check.near(est.Cma.value, -0.17, 1e-4, 0, "FTO decay Cma")
local reg = sid.fto_regression(d2)
check.near(reg.Cmq.value, -0.025, 1e-5, 0, "FTO regression, viscous friction only")
check.near(sid.method.fto_regression():apply(d2).Cmq.value, reg.Cmq.value, 1e-12, 0, "FTO regression spec")
check.near(sid.method.decay_envelope():apply(d2).Cmq.value, est.Cmq.value, 1e-12, 0, "decay spec")
check.done()
