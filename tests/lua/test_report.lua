-- The report module from Lua: report.new and its methods, tables from the
-- shapes scripts have (estimate-like rows, maps, arrays, __report_table,
-- rows()), the stamp, HTML and Markdown output, and literate scripts run
-- through `dynstab --report` (prose, code and output in order; errors).
local check = require("check")

local function slurp(path)
  local f = assert(io.open(path, "rb"))
  local s = f:read("a")
  f:close()
  return s
end

local function write(path, text)
  local f = assert(io.open(path, "wb"))
  f:write(text)
  f:close()
end

local function in_order(s, ...)
  local pos = 1
  for _, needle in ipairs({ ... }) do
    local a = s:find(needle, pos, true)
    if not a then return false, needle end
    pos = a + #needle
  end
  return true
end

---------------------------------------------------------------- the object
local r = report.new { title = "Unit <test>" }
check.ok(tostring(r):find('report "Unit <test>" (0 blocks, 0 figures)', 1, true), tostring(r))
check.eq(r:title(), "Unit <test>", "title")
r:text("Some *Markdown* with `code`.")
 :code("local x = 1\nprint(x)")
 :output("1\n")
local est = {}
for i = 1, 100 do est[i] = -0.025 + 0.001 * math.sin(i) end
r:figure(plot.histogram(est, { truth = -0.025, xlabel = "Cmq" }), { caption = "Cmq estimates" })

-- estimate-like rows: value ± std_error in one column, columns in a sensible order
r:table({
  { name = "Cmq", value = -0.025034, std_error = 0.00041, truth = -0.025 },
  { name = "Cma", value = -0.1702, std_error = 0.0021, truth = -0.17 },
}, { caption = "Estimates" })
-- a summary keyed by parameter
r:table({ Cmq = { mean = -0.0251, std = 0.0004, bias = -0.0001 }, Cma = { mean = -0.17, std = 0.002, bias = 0 } })
-- name -> value
r:table({ runs = 250, seed = 2026 })
-- array of arrays with a header row
r:table({ { "source", "level" }, { "balance", 1 }, { "camera", 2 } })
-- an object presenting itself
local obj = setmetatable({}, { __report_table = function() return { "a", "b" }, { { 1, "x" }, { 2, "y" } } end })
r:table(obj, { caption = "custom" })
-- cells that are parameter tables
r:table_rows({ "parameter", "estimate" }, { { "Cmq", { value = -0.025, std_error = 0.0004 } } })
r:stamp { seeds = { campaign = 2026, noise = 7 }, notes = { runs = 250 } }
check.ok(tostring(r):find("(10 blocks, 1 figure)", 1, true), tostring(r))

local html = r:html()
check.ok(html:find("^<!DOCTYPE html>"), "doctype")
check.ok(html:find("<title>Unit &lt;test&gt;</title>", 1, true), "escaped title")
check.ok(html:find("<em>Markdown</em>", 1, true), "Markdown rendered")
check.ok(html:find("-0.02503 ± 0.00041", 1, true), "value ± std_error")
check.ok(html:find("<th style=\"text-align:right\">value ± std_error</th>", 1, true), "merged column header")
check.ok(in_order(html, ">name</th>", ">value ± std_error</th>", ">truth</th>"), "column order")
check.ok(in_order(html, ">name</th>", ">mean</th>", ">std</th>", ">bias</th>"), "summary column order")
check.ok(in_order(html, "<td>Cma</td>", "<td>Cmq</td>"), "summary rows sorted by name")
check.ok(html:find("<td>runs</td><td class=\"n\">250</td>", 1, true), "map table")
check.ok(html:find("<th>source</th>", 1, true), "header row from an array of arrays")
check.ok(html:find("<b>Table 5.</b> custom", 1, true), "__report_table and numbering")
check.ok(html:find("-0.02500 ± 0.00040", 1, true), "uncertain cell")
check.ok(html:find("campaign = 2026, noise = 7", 1, true), "seeds in the stamp, sorted")
check.ok(html:find("<td>runs</td><td>250</td>", 1, true), "notes in the stamp")
check.ok(html:find("<b>Figure 1.</b> Cmq estimates", 1, true), "figure caption")
check.ok(in_order(html, "<em>Markdown</em>", 'class="code', 'class="output"', "<svg", "Table 1.", "Reproducibility"),
  "blocks in order")

-- files
check.eq(r:save("unit.html"), "unit.html", "save returns the path")
check.ok(slurp("unit.html"):find("</html>", 1, true), "HTML file complete")
r:save("unit.md")
local md = slurp("unit.md")
check.ok(md:find("^# Unit &lt;test&gt;"), "Markdown title, escaped")
check.ok(md:find("![Figure 1](unit-fig1.svg)\n\n**Figure 1.** Cmq estimates", 1, true), "figure link and caption")
check.ok(slurp("unit-fig1.svg"):find("^<%?xml"), "figure file beside the Markdown")
check.ok(md:find("| Cmq | -0.02503 ± 0.00041 | -0.025 |", 1, true), "Markdown table row")

-- errors
check.raises(function() r:text(42) end, "r:text", "must be a string")
check.raises(function() r:figure({}) end, "r:figure", "must be a figure")
check.raises(function() r:figure("<p>no</p>") end, "not SVG")
check.raises(function() r:table(nil) end, "r:table", "got nil")
check.raises(function() r:table({}) end, "r:table", "empty")
check.raises(function() r:table({ { name = "x" } }, { colour = 1 }) end, "unknown field 'colour'")
check.raises(function() r:table_rows({}, {}) end, "names no column")
check.raises(function() r:table_rows({ "a" }, { { 1, 2 } }) end, "row 1 has 2 cells")
check.raises(function() r:stamp { seed = 1, script = "/nonexistent/x.lua" } end, "cannot read the script")
check.raises(function() r:stamp { sedes = 1 } end, "unknown field 'sedes'", "did you mean 'seeds'")
check.raises(function() r:save("x.pdf") end, "cannot tell the format")
check.raises(function() report.new { titel = "x" } end, "did you mean 'title'")
check.raises(function() r.save(42, "x.html") end, "must be a report")

-- outside a literate run the literate helpers do nothing (scripts run plain too)
check.eq(report.current(), nil, "no current report")
local fig = plot.histogram(est)
check.eq(report.figure(fig), fig, "report.figure passes the figure through")
check.raises(function() report.figure(42) end, "report.figure", "must be a figure")
check.raises(function() report.text(1) end, "report.text")

---------------------------------------------------------------- literate
local dynstab_bin = assert(os.getenv("DYNSTAB"), "DYNSTAB is set by ctest")
write("lit.lua", [[
--' # Literate test
--' First **prose**.
local n = 3
print("chunk one says", n)

--' Second prose, then a figure and a table.
local t, y = {}, {}
for i = 1, 50 do t[i] = i / 50; y[i] = t[i] ^ 2 end
io.write("chunk two writes\n")
report.figure(plot.time({ t = t, y = y }, "y", { title = "parabola" }), { caption = "y against t" })
report.table({ { name = "Cmq", value = -0.025, std_error = 0.0004 } }, { caption = "fit" })
io.stdout:write("after the table\n")
--+
local function later() print("called from chunk three") end
later()
report.text("Computed: n = " .. n)
report.stamp { seeds = { campaign = 99 } }
--' Closing prose.
]])
local ok = os.execute(dynstab_bin .. " --report lit.lua > lit.out 2> lit.err")
check.ok(ok, "--report succeeded: " .. slurp("lit.err"))
local lh = slurp("lit.html")
check.ok(lh:find("<title>Literate test</title>", 1, true), "title from the first heading")
check.ok(not lh:find("<h1>Literate test</h1>.-<h1>Literate test</h1>"), "title shown once")
local good, missing = in_order(lh,
  "First <strong>prose</strong>",
  "chunk one says", -- the code
  "<pre class=\"output\">chunk one says\t3",
  "Second prose",
  "chunk two writes", -- the code
  "<pre class=\"output\">chunk two writes",
  "<svg", "y against t",
  "Table 1.",
  "<pre class=\"output\">after the table",
  "later", -- chunk three's code
  "<pre class=\"output\">called from chunk three",
  "Computed: n = 3",
  "Closing prose",
  "Reproducibility")
check.ok(good, "prose, code, output, figures in order (missing or out of order: " .. tostring(missing) .. ")")
check.ok(lh:find("campaign = 99", 1, true), "report.stamp in a literate script")
check.ok(lh:find("script SHA%-256</td><td>%x+</td>"), "script hash in the stamp")
-- the hash is the script's own SHA-256
local sha = lh:match("script SHA%-256</td><td>(%x+)</td>")
local sums = io.popen("sha256sum lit.lua 2>/dev/null")
local want = sums and sums:read("a"):match("^(%x+)")
if sums then sums:close() end
if want then check.eq(sha, want, "stamp hash matches sha256sum") end
check.ok(slurp("lit.out"):find("chunk one says\t3", 1, true), "output still reaches the terminal")

-- a failing chunk: shown in the report, later chunks not run, exit status 1
write("fail.lua", [[
--' # Failing
print("ran")
--' The next chunk fails.
local x = nil
local y = x.field
--' Never reached.
print("not printed")
]])
local ok2, how, code = os.execute(dynstab_bin .. " --report fail.lua > fail.out 2> fail.err")
check.ok(not ok2 and how == "exit" and code == 1, "exit status 1 on a failing chunk")
local err = slurp("fail.err")
check.ok(err:find("fail.lua:5: attempt to index a nil value", 1, true), "error on stderr: " .. err)
local fh = slurp("fail.html")
check.ok(in_order(fh, "<pre class=\"output\">ran", "The next chunk fails", "x.field",
  "<pre class=\"error\">fail.lua:5: attempt to index a nil value", "Never reached",
  "<pre class=\"code not-run\">"), "error after its chunk, the rest not run")

-- a syntax error still writes a report that says so
write("syntax.lua", "print(1)\nlocal = 2\n")
local ok3 = os.execute(dynstab_bin .. " --report syntax.lua > /dev/null 2> syntax.err")
check.ok(not ok3, "syntax error fails")
check.ok(slurp("syntax.html"):find("syntax.lua:2:", 1, true), "syntax error in the report")

-- the same literate script also runs as a plain script
local ok4 = os.execute(dynstab_bin .. " lit.lua > plain.out 2>&1")
check.ok(ok4, "a literate script runs as a plain script: " .. slurp("plain.out"))

check.raises(function() report.literate("/nonexistent/x.lua") end, "report.literate", "cannot open")
check.done()
