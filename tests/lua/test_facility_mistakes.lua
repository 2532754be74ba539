-- test_facility_mistakes.lua — mistakes caught where they are made (issue
-- 15 item 6): "did you mean" on :with{} and campaign vary as on the
-- constructor, NaN said as NaN, units in range errors, a noise source
-- missing from the set explained with how to add it, and warnings (not
-- errors) for implausible derived quantities with the likely slip.
local check = require("check")

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
check.eq(#dynstab.warnings(), 0, "the paper's capsule and conditions warn of nothing")
local fo = facility.tdt_fo {}
local fto = facility.tdt_fto {}

-- did you mean, on every path that takes a field name
check.raises(function() fo:with { frequncy = 2*Hz } end, "tdt_fo has no field 'frequncy' (did you mean 'frequency'?)")
check.raises(function() fo:with { frequncy = "2" } end, "did you mean 'frequency'")   -- the name is refused before the value
check.raises(function() fo:with { balance = { statoin = 0 } } end, "did you mean 'balance.station'")
check.raises(function() fto:with { stops = { hihg = 0 } } end, "did you mean 'stops.high'")
check.raises(function() campaign.monte_carlo { facility = fo, body = capsule, aero = truth, runs = 2,
  vary = { amplitdue = dist.normal(10*deg, 1*deg) }, estimator = sid.method.integration() } end,
  "did you mean 'amplitude'")
check.raises(function() fo:with { ["noise.balanse"] = 2 } end, "did you mean 'balance'")
check.raises(function() fo:with { ["noise.balance.sigam"] = 2 } end, "did you mean 'sigma'")

-- a source the facility knows but the set does not hold: how to add it
check.raises(function() fo:with { ["noise.turbulence"] = 1 } end, "the noise set holds no 'turbulence'",
  "f.noise:with{ turbulence = noise.")
check.raises(function() fo:with { ["noise.camera"] = 1 } end, "tdt_fo has no noise source 'camera'")
local gusty = fo:with { noise = fo.noise:with { turbulence = noise.dryden { intensity = 0.007 } } }
check.near(gusty["noise.turbulence.intensity"], 0.007, 0, 0, "added as the message says")
check.near(gusty["noise.balance.fraction_of_full_scale"], 0.001, 0, 0, "the other sources kept")
check.eq(#fo.noise, 3, "noise_set:with is a copy")

-- NaN is said as NaN; every range error carries the field's unit
check.raises(function() facility.tdt_fo { frequency = 0/0 } end, "field 'frequency' must be finite (got NaN)")
check.raises(function() fo:with { frequency = 0/0 } end, "field 'frequency' must be a number (got NaN)")
check.raises(function() fto:with { ["stops.damping"] = -1 } end, "(got -1 N m s/rad)")
check.raises(function() fto:with { ["friction.coulomb"] = -1 } end, "(got -1 N m)")
check.raises(function() fo:with { density = -1 } end, "(got -1 kg/m^3)")
check.raises(function() fo:with { amplitude = 95*deg } end, "must lie in (0 deg, 90 deg) (got 95 deg)")

-- warnings: once, with what was computed and the likely slip
local function warned(pattern)
  for _, w in ipairs(dynstab.warnings()) do
    if w:find(pattern, 1, true) then return w end
  end
end
model.body { diameter = 6, mass = 0.62, inertia = { Ixx = 1e-3, Iyy = 1e-3, Izz = 1e-3 } }
local w = warned("model density")
check.ok(w and w:find("0.00548 kg/m^3", 1, true) and w:find("was 6*inch meant?", 1, true), "6 m, 0.62 kg: " .. tostring(w))
local before = #dynstab.warnings()
model.body { diameter = 6, mass = 0.62, inertia = { Ixx = 1e-3, Iyy = 1e-3, Izz = 1e-3 } }
check.eq(#dynstab.warnings(), before, "the same warning once")

local function campaign_of(f)
  return campaign.monte_carlo { facility = f, body = capsule, aero = truth, runs = 1, estimator = sid.method.integration() }
end
campaign_of(fo:with { frequency = 2*deg })
w = warned("reduced frequency")
check.ok(w and w:find("k = ωd/2V = 0.000371", 1, true) and w:find("it is exactly 2*deg: was 2*Hz meant?", 1, true),
  "frequency = 2*deg: " .. tostring(w))
campaign_of(fo:with { velocity = 60*rpm })
w = warned("Mach")
check.ok(w and w:find("Mach 0.0183", 1, true) and w:find("it is exactly 60*rpm: was 60*mps meant?", 1, true),
  "velocity = 60*rpm: " .. tostring(w))
campaign_of(fto:with { velocity = 400*mps })
check.ok(warned("Mach 1.17") == nil and warned("Mach 1.1") == nil, "Mach 1.17 is inside the TDT's range")
campaign_of(fto:with { velocity = 450*mps })
check.ok(warned("Mach 1.31"), "Mach 1.31 is beyond the TDT")
-- a warning is not an error: the facility still runs
local ds = fo:with { velocity = 60*rpm, cycles = 1, noise = noise.none() }:run { body = capsule, aero = truth }
check.eq(ds.meta.facility, "tdt_fo")
check.done()
