-- test_free_flight_oe.lua — sid.free_flight_oe (stdlib/lua/free_flight_oe.lua):
-- the segmented 6DOF output error on a VST record. Checks that it is the
-- joint sid.output_error fit of the record's consecutive slices (the same
-- estimate to the bit as that call made by hand), that the segments tile
-- the record, that the caller's record is not changed, and the error
-- messages (the new engine option max_noise_ratio's among them). Its noise-free fit to
-- solver precision is tests/c/test_oe_free_flight.c (segmented test); its
-- Monte Carlo is scripts/vst_free_flight_oe.lua (docs/free_flight.md).
local check = require("check")

local capsule = model.body { name = "Stardust 8-in (VST)", diameter = 8 * inch, mass = 0.45 * kg,
                             inertia = { Ixx = 1.8e-3, Iyy = 1.2e-3, Izz = 1.3e-3 }, cg = { -0.29 * 8 * inch, 0, 0 } }
local truth = aero.linear { CA = 1.05, CNa = 0.1, Cma = -0.003 / deg, Cmq = -0.125, CYb = 0.15,
                            Cnb = 0.003 / deg, Cnr = -0.125, Clp = -0.01 }
-- a short, noise-free record with the fan held (cheap: ~2 s of CPU a fit)
local vst = facility.vst { pose = "least_squares", duration = 4 * sec, sample_rate = 50 * Hz }
vst = vst:with { noise = facility.vst_noise():scaled { camera = 0, turbulence = 0, fan_tone = 0, q = 0, operator = 0 },
                 ["operator.closed"] = false }
local ds = vst:run { body = capsule, aero = truth, seed = 7, run_index = 0 }
local t = ds:channel("t"):totable()
local N = #t

-- noise-free data: at the engine's default rtol 1e-7 the integration error
-- in the cost exceeds the last Gauss–Newton steps' change and Ipopt's line
-- search wanders (as sid.msbs_yaw notes); 1e-10 as in nf fits elsewhere
-- Two Ipopt iterations per fit keep the test cheap (a converged fit of this
-- record costs minutes of CPU on the shared machine); the identity with the
-- hand-made call holds at any iteration count.
local tight = { rtol = 1e-10, atol = 1e-12 }
local short = { max_iterations = 2, max_relaxations = 1 }
local fit, rep, info = sid.free_flight_oe(ds, { segments = 2, smooth_v = false, rtol = tight.rtol, atol = tight.atol,
                                                max_iterations = short.max_iterations,
                                                max_relaxations = short.max_relaxations })
check.eq(info.segments, 2, "info.segments")
check.near(info.segment_s, (t[N] - t[1]) / 2, 1e-12, 0, "info.segment_s")
-- the segments tile the record: first sample, last sample, no gap, no overlap
check.eq(info.t[1][1], t[1], "segment 1 starts at the first sample")
check.eq(info.t[2][2], t[N], "segment 2 ends at the last sample")
check.eq(info.t[1][2], t[N // 2], "segment 1 ends at sample N/2")
check.eq(info.t[2][1], t[N // 2 + 1], "segment 2 starts at the next sample")
check.eq(type(fit.converged), "boolean", "the estimate says whether it converged")
check.ok(fit.RX0_run1 and fit.RX0_run2 and not fit.RX0_run3, "one initial state per segment")
check.ok(fit.Clp and fit.Cl0 and fit.CN0, "all derivatives free by default (Clp, Cl0, CN0 too)")

-- the same fit by hand: the joint fit of the two slices
local half = 0.5 * (t[N] - t[1]) / (N - 1)
local s1, s2 = ds:slice(t[1] - half, t[N // 2] + half), ds:slice(t[N // 2 + 1] - half, t[N] + half)
check.eq(#s1 + #s2, N, "the hand slices hold every sample once")
local all = { "CA", "CN0", "CNa", "CYb", "Cl0", "Clp", "Cm0", "Cma", "Cmq", "Cnb", "Cnr", "x0", "y0", "z0",
              "u0", "v0", "w0", "RX0", "RY0", "RZ0", "p0", "q0", "r0" }
local ref = sid.output_error({ s1, s2 }, { model = "free_flight", estimate = all, max_noise_ratio = math.huge,
                                            restart = false, rtol = tight.rtol, atol = tight.atol,
                                            max_iterations = short.max_iterations,
                                            max_relaxations = short.max_relaxations })
for _, p in ipairs { "Cma", "Cmq", "Cnb", "Cnr", "CA", "RY0_run2", "q0_run2" } do
  check.eq(fit[p].value, ref[p].value, "sid.free_flight_oe = sid.output_error on the slices: " .. p)
  check.eq(fit[p].std_error_colored, ref[p].std_error_colored, "same coloured bound: " .. p)
end

-- smooth_v (the default) works on a copy: the caller's V is untouched
local V0 = ds:channel("V"):totable()
local fs = sid.free_flight_oe(ds, { segments = 2, max_iterations = 1, max_relaxations = 1, rtol = tight.rtol,
                                     atol = tight.atol })
check.ok(fs ~= nil, "smooth_v = true runs")
local V1 = ds:channel("V"):totable()
local same = #V0 == #V1
for k = 1, #V0 do same = same and V0[k] == V1[k] end
check.ok(same, "the caller's V channel is not changed")
check.ok(not pcall(ds.channel, ds, "V_smooth"), "the caller's record gets no V_smooth channel")

-- errors
local function err_of(f, ...)
  local ok, e = pcall(f, ...)
  return not ok and tostring(e) or ""
end
check.ok(err_of(sid.free_flight_oe, 3):find("argument 1 must be a VST data set", 1, true), "non-data-set argument")
check.ok(err_of(sid.free_flight_oe, ds, 3):find("options must be a table", 1, true), "options not a table")
for _, bad in ipairs { 0, 8, 2.5, "4" } do
  check.ok(err_of(sid.free_flight_oe, ds, { segments = bad }):find("field 'segments' must be an integer 1..7", 1, true),
           "segments = " .. tostring(bad) .. " refused")
end
check.ok(err_of(sid.free_flight_oe, ds, { smooth_v = "yes" }):find("field 'smooth_v' must be a boolean", 1, true), "smooth_v")
check.ok(err_of(sid.free_flight_oe, ds, { model = "pitch" }):find("field 'model' is \"free_flight\"", 1, true), "model")
check.ok(err_of(sid.free_flight_oe, ds, { runs = { ds } }):find("field 'runs' is not used", 1, true), "runs")
check.ok(err_of(sid.free_flight_oe, ds:slice(0, 0.5), { segments = 7 }):find("cannot make 7 segments", 1, true),
         "too few samples for the segments")
for _, bad in ipairs { 0, -1, 0 / 0 } do
  check.ok(err_of(sid.output_error, s1, { model = "free_flight", max_noise_ratio = bad }):find("max_noise_ratio", 1, true),
           "max_noise_ratio = " .. tostring(bad) .. " refused")
end
check.done()
