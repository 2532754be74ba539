-- test_param_names.lua — one spelling per parameter across estimators
-- (issue 15 item 8): the decay envelope and the FTO regression name the
-- mechanism as output error does (friction_viscous, friction_coulomb), find
-- the facility's truth (truth.friction.viscous) for it, and still answer
-- the old dotted spelling with a deprecation warning.
local check = require("check")

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }
local viscous = 2e-5
local fto = facility.tdt_fto { friction = { viscous = viscous, coulomb = 0 }, noise = noise.none() }
local d = fto:run { body = capsule, aero = truth }
check.eq(d.truth["friction.viscous"], viscous, "the facility's truth key")

for _, est in ipairs { sid.decay_envelope(d), sid.fto_regression(d),
                       sid.method.decay_envelope():apply(d) } do
  local names = table.concat(est:params(), ",")
  check.ok(names:find("friction_viscous", 1, true), est.method .. " names friction_viscous: " .. names)
  check.ok(not names:find("friction.", 1, true), est.method .. " has no dotted name: " .. names)
  check.eq(est.friction_viscous.truth, viscous, est.method .. ": truth found under the facility's key")
  -- the mechanism as the wind-off tare shows it: the bearing's viscous
  -- friction. Noise-free, the error is the sampling's: extrema found by
  -- parabolas (and derivatives smoothed) at 1 kHz of a few-Hz oscillation
  -- err by about (omega dt)^2 ~ 2e-4 relative; 1e-3 allows a few of that.
  check.near(est.friction_viscous.value, viscous, 1e-3, 0, est.method .. " friction_viscous value")
end

-- the old spelling still finds the parameter, and says so once
local est = sid.decay_envelope(d)
local before = #dynstab.warnings()
check.eq(est["friction.viscous"].value, est.friction_viscous.value, "old spelling is an alias")
local w = dynstab.warnings()
check.eq(#w, before + 1, "one deprecation warning")
check.ok(w[#w]:find("'friction.viscous' is now spelled 'friction_viscous'", 1, true), w[#w])
check.eq(est["friction.nothing"], nil, "an unknown dotted name is still nil")
check.done()
