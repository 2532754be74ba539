-- Design files: every field validated (issue 14 item 3) and designs from
-- Minitab and JMP read and written (issue 15 item 3), with the example
-- files of tests/data compared with their known content.
local check = require("check")
local deg = math.pi / 180
local src = os.getenv("DYNSTAB_SOURCE_DIR")

local function write(name, text) local h = assert(io.open(name, "wb")); h:write(text); h:close() end
local function slurp(p) local fh = assert(io.open(p, "rb")); local s = fh:read("a"); fh:close(); return s end
local head = "run_order,std_order,block,pt_type,x\n"

-- --------------------------------------------------- the CSV table itself
write("nul.csv", head .. "1,1,1,1,0\n2,2,1,1,1\n3,3,1,1\0,2\n4,4,1,1,3\n")
check.raises(function() doe.load("nul.csv") end, "nul.csv:4:8", "NUL byte")
write("dup_run.csv", head .. "1,1,1,1,0\n1,2,1,1,1\n")
check.raises(function() doe.load("dup_run.csv") end, "dup_run.csv:3:1", "run_order 1", "line 2")
write("zero_run.csv", head .. "0,1,1,1,0\n2,2,1,1,1\n")
check.raises(function() doe.load("zero_run.csv") end, "zero_run.csv:2:1", "run_order", "positive")
write("neg_run.csv", head .. "-3,1,1,1,0\n2,2,1,1,1\n")
check.raises(function() doe.load("neg_run.csv") end, "neg_run.csv:2:1", "run_order", "positive")
write("zero_std.csv", head .. "1,0,1,1,0\n2,2,1,1,1\n")
check.raises(function() doe.load("zero_std.csv") end, "zero_std.csv:2:3", "std_order", "positive")
write("neg_block.csv", head .. "1,1,-5,1,0\n2,2,1,1,1\n")
check.raises(function() doe.load("neg_block.csv") end, "neg_block.csv:2:5", "block", "positive")
write("pt99.csv", head .. "1,1,1,99,0\n2,2,1,1,1\n")
check.raises(function() doe.load("pt99.csv") end, "pt99.csv:2:7", "pt_type", "99", "-1")
write("inf_factor.csv", head .. "1,1,1,1,1e400\n2,2,1,1,1\n")
check.raises(function() doe.load("inf_factor.csv") end, "inf_factor.csv:2:9", "finite")

-- ------------------------------------------------------------ sidecars
local d = doe.full_factorial { factors = { A = { 1, 2 }, B = { 3, 4 } }, randomize = false }
d:save("good.csv")
local good = slurp("good.csv.json")
check.eq(#doe.load("good.csv"), 4, "a good sidecar loads")
local function with_sidecar(name, from, to)
  write(name, slurp("good.csv"))
  local changed, n = good:gsub(from, to, 1)
  assert(n == 1, "pattern " .. from .. " not in the sidecar")
  write(name .. ".json", changed)
end
with_sidecar("gen1.csv", '"generators":%s*%[%]', '"generators": ["Z=QQ"]')
check.raises(function() doe.load("gen1.csv") end, "gen1.csv.json", "generator 'Z=QQ'")
with_sidecar("gen2.csv", '"generators":%s*%[%]', '"generators": ["="]')
check.raises(function() doe.load("gen2.csv") end, "gen2.csv.json", "generator '='")
local many = {}
for i = 1, 1000 do many[i] = '"C=AB"' end
with_sidecar("gen3.csv", '"generators":%s*%[%]', '"generators": [' .. table.concat(many, ",") .. ']')
check.raises(function() doe.load("gen3.csv") end, "gen3.csv.json", "generators")
with_sidecar("gen4.csv", '"generators":%s*%[%]', '"generators": [3]')
check.raises(function() doe.load("gen4.csv") end, "gen4.csv.json", "generators[1]", "string")
with_sidecar("low.csv", '"low":%s*1', '"low": -1e400')
check.raises(function() doe.load("low.csv") end, "low.csv.json", "factor 'A'", "low")
with_sidecar("blocks.csv", '"blocks":%s*1', '"blocks": 1e300')
check.raises(function() doe.load("blocks.csv") end, "blocks.csv.json", "blocks", "1e+300")
with_sidecar("center.csv", '"center":%s*0', '"center": 1e19')
check.raises(function() doe.load("center.csv") end, "center.csv.json", "center", "1e+19")
with_sidecar("frac.csv", '"replicates":%s*1', '"replicates": 1.5')
check.raises(function() doe.load("frac.csv") end, "frac.csv.json", "replicates", "1.5")
with_sidecar("seed.csv", '"seed":%s*%d+', '"seed": -4')
check.raises(function() doe.load("seed.csv") end, "seed.csv.json", "seed")
with_sidecar("seedtxt.csv", '"seed":%s*%d+', '"seed": "12x"')
check.raises(function() doe.load("seedtxt.csv") end, "seedtxt.csv.json", "seed", "12x")
with_sidecar("nlev.csv", '"coding":%s*"linear"', '"coding": "linear", "nlevels": 2.5')
check.raises(function() doe.load("nlev.csv") end, "nlev.csv.json", "nlevels")
with_sidecar("runs.csv", '"runs":%s*4', '"runs": 7')
check.raises(function() doe.load("runs.csv") end, "runs.csv.json", "runs", "7", "4")

-- the documented units option, affine temperatures included
write("temp.csv", "run_order,std_order,block,pt_type,temp,alpha\n1,1,1,1,20,0\n2,2,1,1,80,10\n")
local tc = doe.load("temp.csv", { units = { temp = "degC", alpha = "deg" } })
check.near(tc[1].temp, 293.15, 1e-14, 0, "degC -> K")
check.near(tc[2].temp, 353.15, 1e-14, 0, "degC -> K (high)")
check.near(tc[2].alpha, 10 * deg, 1e-15, 0, "deg -> rad")
check.eq(tc:factor("temp").unit, "degC", "display unit kept")
check.raises(function() doe.load("temp.csv", { units = { temp = "blargs" } }) end, "doe.load", "factor 'temp'",
  "unknown unit 'blargs'")
check.raises(function() doe.load("temp.csv\0x") end, "doe.load", "NUL")

-- ------------------------------------------------------ Minitab and JMP
-- a Minitab CCD export (CRLF, rows in run order): known content
local mt = doe.load(src .. "/tests/data/minitab_ccd.csv", { responses = { "Yield" } })
check.eq(#mt, 13, "Minitab: 13 runs")
check.eq(mt.type, "external", "Minitab: a foreign design")
check.eq(mt[1].run_order, 1, "rows keep file order (here run order)")
check.eq(mt[1].std_order, 9, "StdOrder read")
check.eq(mt[2].pt_type, -1, "PtType read (axial)")
check.eq(mt[3].pt_type, 1, "corner")
check.eq(mt[1].pt_type, 0, "centre")
check.eq(mt[12].Temp, 139.645, "factor value")
check.eq(mt[13].Yield, 80.2, "response value")
check.eq(mt:factor("Speed").low, 7.92893, "low from the column range")
local n_ax = 0
for i = 1, #mt do if mt[i].pt_type == -1 then n_ax = n_ax + 1 end end
check.eq(n_ax, 4, "four axial points")
-- case-insensitive headers, CenterPt, no PtType
write("mt_lower.csv", "stdorder,runorder,centerpt,blocks,A,B\n2,1,1,1,1,-1\n1,2,1,1,-1,-1\n3,3,0,1,0,0\n")
local ml = doe.load("mt_lower.csv")
check.ok(ml[1].std_order == 2 and ml[3].pt_type == 0 and ml[2].block == 1, "lower-case Minitab header, CenterPt")
-- a JMP table: Pattern, factors, responses; rows are the run order
local jp = doe.load(src .. "/tests/data/jmp_factorial.csv", { responses = { "Cm" } })
check.eq(#jp, 9, "JMP: 9 runs")
check.eq(jp[1].run_order, 1, "JMP row order is the run order")
check.eq(jp[9].run_order, 9, "JMP row order is the run order (last)")
check.eq(jp[3].pt_type, 0, "pattern 000 is a centre point")
check.eq(jp[1].pt_type, 1, "pattern +-+ is a corner")
check.eq(jp[1].Re, 3000000, "factor value")
check.eq(jp[4].Cm, -0.131, "response")
check.near(jp[1].coded.Mach, -1, 0, 1e-15, "coded from the range")
check.near(jp[3].coded.Mach, 0, 0, 1e-15, "centre coded 0")
write("jmp_bad.csv", "Pattern,A\n+,1\n-,0\n+-,1\n")
check.raises(function() doe.load("jmp_bad.csv") end, "jmp_bad.csv:4:1", "pattern", "1 factor")

-- writing them: Minitab and JMP files read back to the same design
local ccd = doe.central_composite { factors = { alpha = { 0, 10 * deg }, f = { 1, 2 } }, seed = 5, center = 3 }
ccd:save("ccd_mt.csv", { format = "minitab" })
local mtext = slurp("ccd_mt.csv")
check.ok(mtext:find("^StdOrder,RunOrder,PtType,Blocks,alpha,f\n"), "Minitab header: " .. mtext:sub(1, 40))
local ccd_back = doe.load("ccd_mt.csv")
check.eq(#ccd_back, #ccd, "Minitab round trip: runs")
local by_run = {}
for i = 1, #ccd do by_run[ccd[i].run_order] = ccd[i] end
local same = true
for i = 1, #ccd_back do
  local r, o = ccd_back[i], by_run[i]
  same = same and r.run_order == i and r.std_order == o.std_order and r.pt_type == o.pt_type and
    r.block == o.block and r.alpha == o.alpha and r.f == o.f and r.coded.alpha == o.coded.alpha
end
check.ok(same, "Minitab round trip: rows in run order, every value and the coding exact")
ccd:save("ccd_jmp.csv", { format = "jmp" })
local jtext = slurp("ccd_jmp.csv")
check.ok(jtext:find("^Pattern,alpha,f\n"), "JMP header")
local jb = doe.load("ccd_jmp.csv")
local jsame = true
for i = 1, #jb do
  local o = by_run[i]
  jsame = jsame and jb[i].alpha == o.alpha and jb[i].f == o.f and jb[i].pt_type == o.pt_type
end
check.ok(jsame, "JMP round trip: rows in run order, values and point types")
check.ok(jtext:find("\na0,") or jtext:find("\n0a,") or jtext:find("\nA0,") or jtext:find("\n0A,"), "axial patterns")
check.raises(function() ccd:save("x.csv", { format = "excel" }) end, "design:save", "format")
check.done()
