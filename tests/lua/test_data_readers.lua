-- data.load reads exactly what is in the file (issue 14 item 2) and reads
-- measured files as data systems write them (issue 15 items 1 and 2):
-- empty cells, the last line, BOM, quoted headers, delimiters, line ends,
-- directories and NUL bytes in paths; units in brackets or parentheses
-- converted to SI (UDUNITS-2) or refused; the time column by option or
-- recognised; NaN dropouts dropped or interpolated with a count; rounded
-- time stamps; ds:resample.
local check = require("check")
local deg = math.pi / 180

local function write(name, text) local h = assert(io.open(name, "wb")); h:write(text); h:close() end

-- ------------------------------------------------------------ empty cells
-- the empty cell must not be filled from the next line (strtod skipped the
-- newline and read row 3's "1")
write("empty.csv", "t,a\n0,\n1,5\n")
check.raises(function() data.load("empty.csv") end, "empty.csv:2:3: empty cell for channel 'a'", "missing")
write("empty_crlf.csv", "t,a\r\n0, \r\n1,5\r\n")
check.raises(function() data.load("empty_crlf.csv") end, "empty_crlf.csv:2:3: empty cell for channel 'a'")
write("empty_mid.csv", "t,a,b\n0,,2\n1,5,6\n")
check.raises(function() data.load("empty_mid.csv") end, "empty_mid.csv:2:3: empty cell for channel 'a'")
-- the last line ends in an empty cell and has no newline (read past the buffer)
write("last.csv", "t,a\n0,1\n1,")
check.raises(function() data.load("last.csv") end, "last.csv:3:3: empty cell for channel 'a'")
write("last2.csv", "t,a\n0,1\n1")
check.raises(function() data.load("last2.csv") end, "last2.csv:3:2: expected 2 fields as in the header, found 1")
-- a number cut by the end of the file is read as written
write("cut.csv", "t,a\n0,1\n1,2.5")
check.eq(data.load("cut.csv").a[2], 2.5, "last value without a newline")

-- ------------------------------------------------ encodings and delimiters
write("bom.csv", "\239\187\191t,a\n0,1\n1,2\n")
local b = data.load("bom.csv")
check.eq(table.concat(b:channels(), ","), "t,a", "BOM skipped")
write("utf16.csv", "\255\254t\0,\0a\0\n\0")
check.raises(function() data.load("utf16.csv") end, "utf16.csv:1:1", "UTF-16")
write("quoted.csv", "\"t\",\"alpha [rad]\",\"x, y\"\n0,1,2\n1,2,3\n")
local qd = data.load("quoted.csv")
check.eq(table.concat(qd:channels(), "|"), "t|alpha|x, y", "quoted header")
check.eq(qd:unit("alpha"), "rad", "quoted header unit")
write("quoted_cells.csv", "t,a\n\"0\",\"1.5\"\n\"1\",\"2\"\n")
check.eq(data.load("quoted_cells.csv").a[1], 1.5, "quoted numbers")
write("unterminated.csv", "\"t,a\n0,1\n")
check.raises(function() data.load("unterminated.csv") end, "unterminated.csv:1:1", "closing '\"'")
write("tab.csv", "t\ta\n0\t1\n1\t2\n")
check.eq(data.load("tab.csv").a[2], 2, "tab delimiter detected")
write("semi.csv", "t;a\n0;1\n1;2\n")
check.eq(data.load("semi.csv").a[2], 2, "semicolon delimiter detected")
check.eq(data.load("semi.csv", { delimiter = ";" }).a[1], 1, "semicolon named")
check.raises(function() data.load("semi.csv", { delimiter = "," }) end, "semi.csv:1:", "';'", "delimiter")
write("comma_decimal.csv", "t;a\n0;1,5\n1;2\n")
check.raises(function() data.load("comma_decimal.csv") end, "comma_decimal.csv:2:3", "'1,5'", "decimal comma")
check.raises(function() data.load("semi.csv", { delimiter = "|" }) end, "data.load", "delimiter")
write("cr.csv", "t,a\r0,1\r1,2\r")
local cr = data.load("cr.csv")
check.eq(#cr, 2, "CR-only line ends")
check.eq(cr.a[2], 2, "CR-only values")
-- a directory and a NUL inside a path
check.raises(function() data.load(".") end, "data.load", "'.' is a directory")
write("run.csv", "t,a\n0,1\n1,2\n")
check.raises(function() data.load("run.csv\0junk") end, "data.load", "NUL")
check.raises(function() data.load("run.csv", { time = "Time", convert = false, missing = "keep" }) end,
  "data.load", "missing")

-- ------------------------------------------------ wide headers (linear time)
local names = { "t" }
for i = 2, 100000 do names[i] = "c" .. i end
local row = {}
for i = 1, 100000 do row[i] = tostring(i - 1) end
write("wide.csv", table.concat(names, ",") .. "\n" .. table.concat(row, ",") .. "\n")
local t0 = os.clock()
local wide = data.load("wide.csv")
print(string.format("100000-column file: %.2f s CPU", os.clock() - t0))
check.eq(#wide:channels(), 100000, "100000 channels")
check.eq(wide.c100000[1], 99999, "last channel")
names[100000] = "c7"
write("wide_dup.csv", table.concat(names, ",") .. "\n" .. table.concat(row, ",") .. "\n")
check.raises(function() data.load("wide_dup.csv") end, "duplicate channel name 'c7' (also column 7")

-- ------------------------------------------------------- units in headers
write("daq.csv", "Time (s),Alpha (deg),q (deg/s),Cm\n0,4,56.5,0.01\n0.01,5,-10,0.02\n")
local daq = data.load("daq.csv")
check.eq(table.concat(daq:channels(), ","), "t,Alpha,q,Cm", "names before the unit, time becomes t")
check.near(daq.Alpha[1], 4 * deg, 1e-15, 0, "deg -> rad")
check.eq(daq:unit("Alpha"), "rad", "Alpha relabelled")
check.near(daq.q[1], 56.5 * deg, 1e-15, 0, "deg/s -> rad/s")
check.eq(daq:unit("q"), "rad/s", "q relabelled")
check.eq(daq:unit("Cm"), "", "no unit")
write("brackets.csv", "t [s],alpha [deg],q [deg/s]\n0,1,2\n1,3,4\n")
local br = data.load("brackets.csv", { convert = true })
check.near(br.q[2], 4 * deg, 1e-15, 0, "q converted with convert = true")
check.eq(br:unit("q"), "rad/s", "q unit")
local kept = data.load("brackets.csv", { convert = false })
check.eq(kept.q[2], 4, "convert = false keeps values")
check.eq(kept:unit("q"), "deg/s", "convert = false keeps the unit")
write("unknown.csv", "t [s],x [blargs]\n0,1\n1,2\n")
check.raises(function() data.load("unknown.csv") end, "unknown.csv:1:7", "channel 'x'", "unknown unit 'blargs'")
check.eq(data.load("unknown.csv", { convert = false }):unit("x"), "blargs", "kept when asked")
-- every kind of unit a test engineer's files carry
local psf, ft, lbf = 0.45359237 * 9.80665 / 0.3048 ^ 2, 0.3048, 0.45359237 * 9.80665
write("eng.csv", "t [ms],RX [deg],TX [ft],RPM [rpm],V [ft/s],Vk [knots],Q [psf],Pa [psf],T [degF],Tc [degC],TK [K]," ..
  "d [in],p [psi],F [lbf],M [lbf ft],w [fps],r [deg/s^2],c [-],n [1]\n" ..
  "0,90,10,60,100,1,1,2,32,100,300,1,1,1,1,1,1,0.5,7\n" ..
  "10,45,20,120,200,2,3,4,212,0,301,2,2,2,2,2,2,0.25,8\n")
local e = data.load("eng.csv")
check.near(e.t[2], 0.010, 1e-15, 0, "ms -> s")
check.eq(e:unit("t"), "s", "time unit")
check.near(e.RX[2], 45 * deg, 1e-15, 0, "RX deg")
check.near(e.TX[1], 10 * ft, 1e-15, 0, "TX ft"); check.eq(e:unit("TX"), "m", "ft -> m")
check.near(e.RPM[1], 2 * math.pi, 1e-14, 0, "60 rpm = 2 pi rad/s"); check.eq(e:unit("RPM"), "rad/s", "rpm -> rad/s")
check.near(e.V[1], 100 * ft, 1e-15, 0, "ft/s"); check.eq(e:unit("V"), "m/s", "ft/s -> m/s")
check.near(e.Vk[2], 2 * 1852 / 3600, 1e-15, 0, "knots")
check.near(e.Q[2], 3 * psf, 1e-14, 0, "psf"); check.eq(e:unit("Q"), "Pa", "psf -> Pa")
check.near(e.T[1], 273.15, 1e-13, 0, "32 degF"); check.near(e.T[2], 373.15, 1e-13, 0, "212 degF")
check.eq(e:unit("T"), "K", "degF -> K")
check.near(e.Tc[1], 373.15, 1e-13, 0, "degC"); check.eq(e.TK[1], 300, "K kept")
check.near(e.d[2], 0.0508, 1e-15, 0, "in"); check.near(e.p[1], lbf / 0.0254 ^ 2, 1e-14, 0, "psi")
check.near(e.F[2], 2 * lbf, 1e-15, 0, "lbf"); check.eq(e:unit("F"), "N", "lbf -> N")
check.near(e.M[1], lbf * ft, 1e-15, 0, "lbf ft"); check.eq(e:unit("M"), "N m", "moment")
check.near(e.w[2], 2 * ft, 1e-15, 0, "fps")
check.near(e.r[1], deg, 1e-15, 0, "deg/s^2"); check.eq(e:unit("r"), "rad/s^2", "angular acceleration")
check.eq(e.c[1], 0.5, "[-] dimensionless"); check.eq(e.n[2], 8, "[1] dimensionless")
write("ambiguous.csv", "t [s],az [g]\n0,1\n1,2\n")
check.raises(function() data.load("ambiguous.csv") end, "channel 'az'", "'g'")
-- a file dynstab wrote reads back bit for bit, units included
local sim = data.new { t = { 0, 0.1, 0.2 }, alpha = { 0.1, 0.2, 0.3 }, M = { 1, 2, 3 },
  units = { alpha = "rad", M = "N m" } }
sim:save("sim.csv")
local simb = data.load("sim.csv")
check.eq(simb.alpha[2], 0.2, "SI units untouched"); check.eq(simb:unit("M"), "N m", "N m kept")
-- names the header could not hold are refused on saving, not garbled on reading
local odd = data.new { t = { 0, 1 }, ["a (b)"] = { 1, 2 } }
check.raises(function() odd:save("odd.csv") end, "ds:save", "channel name 'a (b)'", "ends in ')'")
local paren = data.new { t = { 0, 1 }, Q = { 1, 2 }, units = { Q = "lbf/(ft^2)" } }
paren:save("paren.csv")
check.near(data.load("paren.csv").Q[2], 2 * psf, 1e-14, 0, "a unit with parentheses written and read back")

-- ------------------------------------------------------------ time column
write("named.csv", "Zeit [s],a\n0,1\n1,2\n")
check.raises(function() data.load("named.csv") end, "named.csv:1:", "time column", "time = \"...\"")
local z = data.load("named.csv", { time = "Zeit" })
check.eq(table.concat(z:channels(), ","), "t,a", "named time column becomes t")
check.raises(function() data.load("named.csv", { time = "Uhr" }) end, "named.csv:1:", "'Uhr'", "Zeit")
write("lower.csv", "time,a\n0,1\n1,2\n")
check.eq(data.load("lower.csv").t[2], 1, "'time' recognised")
write("two_times.csv", "Time,TIME,a\n0,0,1\n1,1,2\n")
check.raises(function() data.load("two_times.csv") end, "two_times.csv:1:6", "'Time'", "'TIME'", "time = ")
-- "t" wins over "time": a data set with a channel called time reads back
local tt = data.new { t = { 0, 1 }, time = { 5, 7 } }
tt:save("t_and_time.csv")
local ttb = data.load("t_and_time.csv")
check.ok(ttb.t[2] == 1 and ttb.time[2] == 7, "t is the time, time an ordinary channel")
check.eq(#data.load("named.csv", { time = false }), 2, "time = false")
write("time_unit.csv", "t [deg],a\n0,1\n1,2\n")
check.raises(function() data.load("time_unit.csv") end, "time_unit.csv:1:1", "'deg'", "time")

-- -------------------------------------------------------- NaN dropouts
write("drop.csv", "t,a,b\n0,1,10\n1,NaN,11\n2,3,\n3,4,13\n4,5,14\n")
check.raises(function() data.load("drop.csv") end, "drop.csv:3:3", "channel 'a'", "missing")
local d = data.load("drop.csv", { missing = "drop" })
check.eq(#d, 3, "two rows dropped")
check.ok(d.t[1] == 0 and d.t[2] == 3 and d.t[3] == 4 and d.b[2] == 13, "the rows kept")
check.eq(d.meta["load.dropped_rows"], 2, "drop count reported")
local ip = data.load("drop.csv", { missing = "interpolate" })
check.eq(#ip, 5, "no rows dropped")
check.eq(ip.a[2], 2, "a interpolated linearly in t")
check.eq(ip.b[3], 12, "b interpolated")
check.eq(ip.meta["load.interpolated_samples"], 2, "interpolation count reported")
-- no time column: the rows are the abscissa (the time column's index was
-- read as (size_t)-1 here before: an out-of-bounds read the fuzzer found)
write("drop_untimed.csv", "a,b\n1,10\nNaN,11\n3,\n4,13\n")
local iu = data.load("drop_untimed.csv", { time = false, missing = "interpolate" })
check.eq(iu.a[2], 2, "untimed: a interpolated in the row number")
check.eq(iu.b[3], 12, "untimed: b interpolated in the row number")
check.eq(iu.meta["load.interpolated_samples"], 2, "untimed: interpolation count reported")
write("lead.csv", "t,a\n0,nan\n1,2\n2,3\n")
check.raises(function() data.load("lead.csv", { missing = "interpolate" }) end, "lead.csv:2:3", "channel 'a'",
  "no valid sample before")
write("tnan.csv", "t,a\n0,1\nnan,2\n2,3\n")
check.raises(function() data.load("tnan.csv", { missing = "drop" }) end, "tnan.csv:3:1", "time")

-- ------------------------------------------------- rounded time stamps
local lines = { "t [s],x" }
for i = 0, 1199 do lines[#lines + 1] = string.format("%.6f,%.17g", i / 600, math.sin(2 * math.pi * 3 * i / 600)) end
write("r600.csv", table.concat(lines, "\n") .. "\n")
local r600 = data.load("r600.csv")
local ok, info = pcall(sid.smooth, r600, { "x" })
check.ok(ok, "6-decimal stamps at 600 Hz accepted: " .. tostring(info))
-- a real gap: refused, saying how far from uniform; ds:resample mends it
table.remove(lines, 600)
write("gap.csv", table.concat(lines, "\n") .. "\n")
local gap = data.load("gap.csv")
check.raises(function() sid.smooth(gap, { "x" }) end, "not uniform", "steps", "ds:resample")
local rs = gap:resample(600)
check.eq(#rs, 1199, "resampled onto the uniform grid of the span")
check.near(rs.t[2] - rs.t[1], 1 / 600, 1e-12, 0, "step")
check.near(rs.x[599], math.sin(2 * math.pi * 3 * 598 / 600), 1e-3, 1e-3, "the gap interpolated")
-- stamps rounded to 5e-7 s move a 3 Hz sine by at most 2 pi 3 5e-7 < 1e-5
check.near(rs.x[10], gap.x[10], 0, 1e-5, "samples near the grid nearly unchanged")
local exact = data.new { t = { 0, 1, 2, 4, 5 }, y = { 0, 10, 20, 40, 50 } }:resample(1)
check.eq(#exact, 6, "integer grid")
check.ok(exact.y[2] == 10 and exact.y[4] == 30 and exact.y[6] == 50, "on-grid samples kept, gap linear")
check.ok(pcall(sid.smooth, rs, { "x" }), "resampled data smooth")
check.raises(function() gap:resample(-1) end, "ds:resample", "rate")
-- --------------------------------------- the example DAQ file of tests/data
local src = os.getenv("DYNSTAB_SOURCE_DIR")
check.raises(function() data.load(src .. "/tests/data/daq_units.csv") end, "daq_units.csv:6:", "channel 'q'", "'NaN'")
local dq = data.load(src .. "/tests/data/daq_units.csv", { missing = "interpolate" })
check.eq(table.concat(dq:channels(), ","), "t,Alpha,q,Q,V,T,Cm", "DAQ channels")
check.eq(#dq, 5, "DAQ samples")
check.eq(dq.meta["load.interpolated_samples"], 1, "one dropout interpolated")
local want = {
  t = { 0, 0.002, 0.004, 0.006, 0.008 },
  Alpha = { 2.0 * deg, 2.1 * deg, 2.2 * deg, 2.3 * deg, 2.4 * deg },
  q = { 10 * deg, 9.5 * deg, 9 * deg, 8.5 * deg, 8 * deg },
  Q = { 50 * psf, 50.1 * psf, 50.2 * psf, 50.3 * psf, 50.4 * psf },
  V = { 100 * ft, 100.2 * ft, 100.4 * ft, 100.6 * ft, 100.8 * ft },
  T = { 288.15, 288.15, (59.1 + 459.67) * 5 / 9, (59.1 + 459.67) * 5 / 9, (59.2 + 459.67) * 5 / 9 },
  Cm = { -0.0100, -0.0105, -0.0110, -0.0115, -0.0120 },
}
local units = { t = "s", Alpha = "rad", q = "rad/s", Q = "Pa", V = "m/s", T = "K", Cm = "" }
for name, values in pairs(want) do
  check.eq(dq:unit(name), units[name], "DAQ unit of " .. name)
  for i = 1, 5 do check.near(dq[name][i], values[i], 1e-14, 1e-14, "DAQ " .. name .. "[" .. i .. "]") end
end
check.eq(dq.meta["load.interpolated_samples"] and #dq:channels(), 7, "nothing else added")
check.done()
