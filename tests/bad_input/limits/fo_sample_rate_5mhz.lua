-- class: facility.tdt_fo:run
-- expect: tdt_fo run would need 4e+07 samples on 20 channels (6.4 GB), above the limit of 2e+07 samples per record
-- expect: dynstab.limits{ max_samples = ... }
-- A 5 MHz forced-oscillation record (issue 14 item 4: ran 65 s and took 8.3 GB).
local capsule = model.body { diameter = 8*inch, mass = 0.953*kg, inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 } }
local fo = facility.tdt_fo { velocity = 60*mps, frequency = 2*Hz, cycles = 8, sample_rate = 5e6*Hz }
fo:run { body = capsule, aero = aero.linear { Cma = -0.17, Cmq = -0.025 }, seed = 1 }
