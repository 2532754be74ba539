-- test_noise_tone.lua — noise.tone from the language: its checks (neither,
-- both, rpm without blades), rpm accepted, and a tone on a TDT channel
-- changing that channel by the documented fraction (tests/c/test_noise_tone.c
-- checks the spectral line in C).
local check = require("check")

check.raises(function() noise.tone { amplitude = 0.01 } end, "noise.tone", "exactly one of 'frequency'")
check.raises(function() noise.tone { amplitude = 0.01, frequency = 30*Hz, blades = 4 } end, "exactly one of")
check.raises(function() noise.tone { amplitude = 0.01, frequency = 30*Hz, rpm = 600 } end, "'rpm' goes with 'blades'")
check.raises(function() noise.tone { amplitude = 0.01, blades = 4, rmp = 600 } end, "unknown field 'rmp'")
local t = noise.tone { amplitude = 0.01, blades = 4, rpm = 600 }
check.eq(t.kind, "tone")
check.eq(t.rpm, 600)
check.ok(tostring(t):find("rpm = 600", 1, true), "tone prints its rpm")

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = -0.17, Cmq = -0.025 }

-- a balance tone at 4 × 600 / 60 = 40 Hz: bal_MY / clean − 1 is 0.02 sin φ
local clean = facility.tdt_fo { noise = noise.none() }:run { body = capsule, aero = truth, seed = 1 }
local toned = facility.tdt_fo { noise = noise.set { balance = noise.tone { amplitude = 0.02, blades = 4, rpm = 600 } } }
  :run { body = capsule, aero = truth, seed = 1 }
local c0, c1, tt = clean.bal_MY, toned.bal_MY, clean.t
-- the DFT line of the ratio at 40 Hz over 4 s (160 whole periods)
local re, im = 0, 0
for i = 1, 4000 do
  local r, ph = c1[i] / c0[i] - 1, 2 * math.pi * 40 * tt[i]
  re, im = re + r * math.cos(ph), im + r * math.sin(ph)
end
check.near(2 * math.sqrt(re^2 + im^2) / 4000, 0.02, 1e-9, 0, "balance tone line, fraction of the signal")
check.ok(math.abs(c1[1] - c0[1]) > 0, "the tone changes the balance")

-- the TDT has no fan: blades alone is refused at the run, naming the source
check.raises(function()
  facility.tdt_fo { noise = noise.set { q = noise.tone { amplitude = 0.01, blades = 4 } } }
    :run { body = capsule, aero = truth, seed = 1 }
end, "'q'", "rpm")
check.done()
