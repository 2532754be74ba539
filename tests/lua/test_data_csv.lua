-- ds:save and data.load: round trip, metadata, options, malformed files,
-- engineering units converted on request, the Twin Otter reference file.
local check = require("check")

local t, a, cm = {}, {}, {}
for i = 1, 200 do
  t[i] = (i - 1) / 1000 + 1e-10 * i * i
  a[i] = math.sin(i / 7) / 3
  cm[i] = -0.17 * a[i] + 1e-17 * i
end
local ds = data.new { t = t, alpha = a, Cm = cm, units = { alpha = "rad" },
                      meta = { facility = "TDT", ["truth.Cmq"] = -0.025, run = 3 } }
check.eq(ds:save("run.csv"), ds, "save returns the data set")
local back = data.load("run.csv")
check.eq(#back, 200, "samples")
check.eq(table.concat(back:channels(), ","), "t,Cm,alpha", "channels in order")
check.eq(back:unit("alpha"), "rad", "unit kept")
local exact = true
for i = 1, 200 do
  if back.t[i] ~= t[i] or back.alpha[i] ~= a[i] or back.Cm[i] ~= cm[i] then exact = false end
end
check.ok(exact, "bit-exact round trip")
check.eq(back.truth.Cmq, -0.025, "truth metadata")
check.eq(back.meta.facility, "TDT", "text metadata")
check.eq(back.meta.run, 3, "number metadata")

ds:save("run.tsv", { format = "tsv" })
check.eq(data.load("run.tsv", { format = "tsv" }).alpha[5], a[5], "tsv")
local f = io.open("run.tsv"); local line2 = (f:read("a")):match("\n(t[^\n]*)"); f:close()
check.ok(line2:find("\t", 1, true), "tsv header uses tabs")

-- malformed files: file:line:column and what was expected
local function write(name, text) local h = assert(io.open(name, "w")); h:write(text); h:close() end
write("bad.csv", "t [s],alpha [rad]\n0,1\n0.01,abc\n")
check.raises(function() data.load("bad.csv") end, "data.load", "bad.csv:3:6: expected a number for channel 'alpha', found 'abc'")
write("ragged.csv", "t,alpha,Cm\n0,1,2\n1,2\n")
check.raises(function() data.load("ragged.csv") end, "ragged.csv:3:4: expected 3 fields as in the header, found 2")
write("empty.csv", "")
check.raises(function() data.load("empty.csv") end, "empty.csv:1:1", "empty file")
write("nant.csv", "t,alpha\n0,nan\n")
check.raises(function() data.load("nant.csv") end, "nant.csv:2:3: expected a finite number")
write("dup.csv", "t,a,a\n0,1,2\n")
check.raises(function() data.load("dup.csv") end, "dup.csv:1:5: duplicate channel name 'a'")
write("back.csv", "t\n0\n1\n0.5\n")
check.raises(function() data.load("back.csv") end, "back.csv:4:1: expected the sample time to increase")
write("nohdr.csv", "0,1\n")
check.raises(function() data.load("nohdr.csv") end, "nohdr.csv:1:1: expected a header line")
check.raises(function() data.load("missing.csv") end, "data.load", "cannot open 'missing.csv'")
check.raises(function() data.load("bad.csv", { fromat = "csv" }) end, "unknown field 'fromat'", "format")
check.raises(function() data.load("bad.csv", { format = "xls" }) end, "data.load", "format")
write("notime.csv", "x,y\n2,1\n1,2\n")
check.eq(#data.load("notime.csv", { time = false }), 2, "time = false")

-- a failed save leaves the old file whole
local bad = data.new { t = { 0, 1 }, x = { 1, 0 / 0 } }
check.raises(function() bad:save("run.csv") end, "ds:save", "channel 'x' sample 2 is")
check.eq(#data.load("run.csv"), 200, "old file intact")
check.raises(function() ds:save("no/such/dir/x.csv") end, "ds:save", "cannot create a temporary file")

-- engineering units converted to SI
write("vst.csv", "t [s],theta [deg],V [fps],Q [psf],T [degF]\n0,90,10,1,32\n0.1,45,20,2,212\n")
local v = data.load("vst.csv", { convert = true })
check.near(v.theta[1], math.pi / 2, 1e-15, 0, "deg -> rad")
check.eq(v:unit("theta"), "rad", "relabelled")
check.near(v.V[2], 20 * 0.3048, 1e-15, 0, "fps -> m/s")
check.near(v.Q[1], psf, 1e-15, 0, "psf -> Pa")
check.near(v.T[1], 273.15, 1e-12, 0, "degF -> K")
check.near(v.T[2], 373.15, 1e-12, 0, "degF -> K")
check.near(data.load("vst.csv").theta[1], math.pi / 2, 1e-15, 0, "converted by default (issue 15)")
check.eq(data.load("vst.csv", { convert = false }).theta[1], 90, "kept as written when asked")
check.near(data.load("vst.csv", { format = "vst" }).theta[1], math.pi / 2, 1e-15, 0, "format vst converts")

-- the Twin Otter reference data
local dir = os.getenv("DYNSTAB_REFERENCE_DIR")
local to = data.load(dir .. "/twin-otter/twin_otter_lon_018.csv")
check.eq(#to, 401, "twin otter samples")
check.eq(to:unit("alpha"), "rad", "twin otter units")
check.done()
