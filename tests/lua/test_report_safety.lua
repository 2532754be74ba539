-- test_report_safety.lua — reports carry nothing active in any format
-- (issue 14 item 5) and read well (issue 15 item 5): raw SVG handed to
-- r:figure is refused when it holds scripts, event attributes, foreign
-- objects or fetching links/CSS, and accepted when it only draws; the
-- Markdown export escapes title, captions, cells and stamp entries and
-- neutralises raw HTML and javascript: links in prose; captions are inline
-- Markdown; r:table(res) tabulates a campaign's summary, split into parts
-- when wider than the page.
local check = require("check")

local function slurp(path)
  local f = assert(io.open(path, "rb"))
  local s = f:read("a")
  f:close()
  return s
end

local function nfig(rep) return tonumber(tostring(rep):match("(%d+) figures?")) end

-- SVG refused, each with a message naming what and where
local refused = {
  { '<svg xmlns="http://www.w3.org/2000/svg"><script>alert(1)</script></svg>', "the element 'script'" },
  { '<svg onload="alert(1)"></svg>', "the event attribute 'onload'" },
  { "<svg>\n<g ONCLICK='alert(1)'/></svg>", "the event attribute 'ONCLICK' (line 2)" },
  { '<svg><foreignObject><div>x</div></foreignObject></svg>', "the element 'foreignObject'" },
  { '<svg><a href="javascript:alert(1)"><text>x</text></a></svg>', "the element 'a'" },
  { '<svg><use href="http://example.com/x.svg#a"/></svg>', "a link 'http://example.com/x.svg#a'" },
  { '<svg><use xlink:href=" javascript:alert(1)"/></svg>', "a link" },
  { '<svg><image href="data:image/svg+xml;base64,PHN2Zz4="/></svg>', "a link 'data:image/svg+xml" },
  { '<svg><style>@import url(http://example.com/s.css);</style></svg>', "CSS with '@import'" },
  { '<svg><rect style="fill:url(http://example.com/p)"/></svg>', "CSS with 'url() to something other than #fragment'" },
  { '<svg><rect fill="url( \'https://example.com/p\')"/></svg>', "CSS with 'url()" },
  { '<svg><!DOCTYPE x [<!ENTITY e "boom">]><text>&e;</text></svg>', "a declaration" },
  { '<svg><set attributeName="onload" to="alert(1)"/></svg>', "the element 'set'" },
  { '<svg><animate attributeName="href" to="javascript:alert(1)"/></svg>', "the element 'animate'" },
  { '<svg><svg:script>alert(1)</svg:script></svg>', "the element 'svg:script'" },
  { '<svg><iframe src="x"/></svg>', "the element 'iframe'" },
  { '<svg><?xml-stylesheet href="http://x/s.css"?></svg>', "a processing instruction" },
  { '<svg><style>rect{}</style><text>x</text><style><b>x</b></style></svg>', "markup inside '<style>'" },
  { '<svg><g style="behaviour:expression(alert(1))"/></svg>', "CSS with 'expression()'" },
  { '<svg><!-- never closed <script>alert(1)</script></svg>', "an unclosed '<!--'" },
}
for _, case in ipairs(refused) do
  local r = report.new { title = "x" }
  local ok, err = pcall(function() r:figure(case[1]) end)
  check.ok(not ok, "refused: " .. case[1])
  check.ok(tostring(err):find("r:figure: the figure's SVG has " .. case[2], 1, true),
    "message for " .. case[1] .. ": " .. tostring(err))
  check.eq(nfig(r), 0, "nothing added for " .. case[1])
end

-- SVG that only draws is accepted: dynstab's own, and hand-written drawing
local r = report.new { title = "<script>alert(1)</script> & co" }
r:figure(plot.scatter({ 1, 2, 3 }, { 2, 1, 3 }, { ref = 2 }), { caption = "**balance** and `q` <img src=x onerror=alert(1)>" })
r:figure('<?xml version="1.0"?>\n<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink">'
  .. '<defs><linearGradient id="g"><stop offset="0"/></linearGradient><clipPath id="c"><rect width="5" height="5"/></clipPath></defs>'
  .. '<!-- a comment --><rect fill="url(#g)" clip-path="url(#c)" width="10" height="10"/>'
  .. '<use xlink:href="#g"/><image href="data:image/png;base64,iVBORw0KGgo="/><style>rect{fill:url(#g)}</style>'
  .. '<text>a &lt; b</text></svg>', { caption = "hand-drawn" })
check.eq(nfig(r), 2, "drawing-only SVG accepted")

-- prose with raw HTML and a javascript: link; a table and stamp with markup
r:text("Prose with <script>alert(1)</script> inline, a [link](javascript:alert(1)) and *emphasis*.\n\n"
  .. "<div onclick=\"alert(1)\">a block of HTML</div>\n")
r:table({ { name = "<b>Cmq</b>", note = "*not emphasis* | pipe" } }, { caption = "cells <i>raw</i>" })
r:stamp { notes = { ["<key>"] = "<script>alert(2)</script>" } }
r:save("safety.md")
local md = slurp("safety.md")
check.ok(md:find("^# &lt;script&gt;alert\\%(1\\%)&lt;/script&gt; &amp; co\n"), "title escaped: " .. md:sub(1, 60))
check.ok(not md:find("<script", 1, true), "no <script> anywhere in the Markdown")
check.ok(not md:find("<img", 1, true) and not md:find("<div", 1, true) and not md:find("<b>", 1, true)
  and not md:find("<i>", 1, true), "no raw tag anywhere in the Markdown")
check.ok(not md:find("javascript:", 1, true), "javascript: link removed from the Markdown")
check.ok(md:find("**Figure 1.** **balance** and `q` &lt;img src=x onerror=alert(1)>", 1, true),
  "caption: Markdown kept, HTML neutralised")
check.ok(md:find("| &lt;b&gt;Cmq&lt;/b&gt; | \\*not emphasis\\* \\| pipe |", 1, true), "cells escaped")
check.ok(md:find("**cells &lt;i>raw&lt;/i>**", 1, true) or md:find("**Table 1.** cells &lt;i>raw&lt;/i>", 1, true),
  "table caption neutralised")
check.ok(md:find("- **&lt;key&gt;**: &lt;script&gt;alert\\(2\\)&lt;/script&gt;", 1, true), "stamp note escaped")
check.ok(md:find("*emphasis*", 1, true), "prose Markdown kept")
check.ok(md:find("a block of HTML", 1, true), "the HTML block's text is kept, as text")
-- the figures beside the Markdown are the checked SVG
check.ok(not slurp("safety-fig2.svg"):find("<script", 1, true), "figure file")

-- HTML: captions as inline Markdown, nothing active
r:save("safety.html")
local html = slurp("safety.html")
check.ok(html:find("<b>Figure 1.</b> <strong>balance</strong> and <code>q</code> <!-- raw HTML omitted -->", 1, true),
  "figure caption rendered as inline Markdown, raw HTML in it dropped (cmark's safe mode, as for prose)")
check.ok(html:find("<b>Table 1.</b> cells", 1, true), "table caption")
check.ok(not html:find("<script", 1, true) and not html:find("onclick", 1, true) and not html:find("<img", 1, true)
  and not html:find("javascript:", 1, true), "nothing active in the HTML")

-- r:table(res): a campaign result presents its summary
local capsule = model.body { name = "capsule", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local fo = facility.tdt_fo { velocity = 60*mps, mean_alpha = 4*deg, amplitude = 10*deg, frequency = 2*Hz,
  cycles = 2, sample_rate = 200*Hz }
local res = campaign.monte_carlo { facility = fo, body = capsule,
  aero = aero.linear { CA = 1.05, CNa = -0.1, Cma = -0.17, Cmq = -0.025 }, runs = 8, seed = 3,
  vary = { mean_alpha = dist.normal(4*deg, 1*deg) },
  estimator = sid.method.regression("Cm ~ 1 + alpha + qhat") }:run { progress = false }
local t = report.new { title = "campaign" }
t:table(res, { caption = "summary" })
t:save("campaign.html")
html = slurp("campaign.html")
local summary = res:summary()
check.ok(#summary >= 3, "the summary has a row per parameter")
for _, row in ipairs(summary) do
  check.ok(html:find("<td>" .. row.name .. "</td>", 1, true), "row " .. row.name .. " in the table")
end
local ncol = 0
for k, v in pairs(summary[1]) do if type(v) == "number" or type(v) == "string" then ncol = ncol + 1 end end
-- a dozen columns do not fit 700 px: the table comes in parts, each with the name column
local parts = select(2, html:gsub('<table class="data">', ""))
check.ok(ncol < 8 or parts >= 2, string.format("%d columns in %d part(s)", ncol, parts))
check.eq(select(2, html:gsub("<th>name</th>", "")), parts, "every part repeats the name column")
check.ok(html:find("(part 1 of " .. parts .. ": the table is wider than the page)", 1, true) or parts == 1, "parts said")
-- a campaign whose every run failed has nothing to tabulate, and says so
check.raises(function() t:table(setmetatable({}, {})) end, "r:table", "empty")

check.done()
