-- test_solver_messages.lua — issue 13 item 10: a rig whose aerodynamics make
-- it diverge (Cma = +1e6) fails with a message about the cause — the
-- translator's sentence, the hint that fits (an unstable aerodynamic
-- stiffness, not "chattering on a stop"), the time CVODES reached (in the
-- settling phase for the torque rig, said so), and CVODES's own words
-- routed into the error instead of stderr (tests/sh/test_bad_input.sh
-- style: the stderr of a child process is checked below).
local check = require("check")

local capsule = model.body { name = "Stardust 8-in", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local bad = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = 1e6, Cmq = -0.025 }

local ok, msg = pcall(function() return facility.tdt_fto{}:run { body = capsule, aero = bad, seed = 1 } end)
print(msg)
check.ok(not ok, "the diverging free-to-oscillate rig must fail")
check.ok(msg:find("unstable aerodynamic stiffness", 1, true), "FTO: no stiffness hint")
check.ok(not msg:find("chattering", 1, true), "FTO: a stop hint for a diverging motion")
check.ok(msg:find("mxstep", 1, true), "FTO: CVODES's own message is not in the error")

ok, msg = pcall(function() return facility.tdt_fo{ mode = "torque" }:run { body = capsule, aero = bad, seed = 1 } end)
print(msg)
check.ok(not ok, "the diverging torque rig must fail")
check.ok(msg:find("unstable aerodynamic stiffness", 1, true), "torque: no stiffness hint")
check.ok(not msg:find("chattering", 1, true), "torque: a stop hint on a rig without stops")
check.ok(msg:find("settling before the record", 1, true), "torque: a negative time not explained")

-- nothing of CVODES on stderr: run the torque case in a child dynstab
local dynstab = os.getenv("DYNSTAB")
if dynstab then
  local script = os.tmpname()
  local f = assert(io.open(script, "w"))
  f:write([[
local capsule = model.body { name = "c", diameter = 0.2, mass = 0.953,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.06, 0, 0 } }
pcall(function() return facility.tdt_fo{ mode = "torque" }:run { body = capsule,
  aero = aero.linear { CA = 1.05, CNa = -0.1, Cm0 = 0, Cma = 1e6, Cmq = -0.025 }, seed = 1 } end)
]])
  f:close()
  local err = os.tmpname()
  os.execute(string.format("%q %q 2> %q", dynstab, script, err))
  local e = assert(io.open(err)):read("a")
  os.remove(script)
  os.remove(err)
  print("child stderr: [" .. e .. "]")
  check.ok(not e:find("CVODE", 1, true), "CVODES printed on stderr")
end

check.done()
