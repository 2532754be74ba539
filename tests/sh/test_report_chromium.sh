#!/usr/bin/env bash
# test_report_chromium.sh — renders a literate report holding every figure
# kind in headless Chromium (Debian's chromium package, installed by
# tools/setup-deps.sh) and checks what a reader would see: the page loads
# with no console message at all (a blocked fetch, a CSP violation or a
# script error would each log one; a negative control proves the check
# sees them), every figure's <svg> reaches the DOM with its content, each
# SVG is well-formed XML (xmllint), and a screenshot is written to
# $DYNSTAB_BINARY_DIR/report.png for a person to look at. Then the same
# checks on the flagship study's quick report, and that its
# recommendation's numbers are its table's.
set -euo pipefail

: "${DYNSTAB:?run by ctest, which sets DYNSTAB}"
: "${DYNSTAB_BINARY_DIR:?run by ctest}"
work=$(pwd)
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "check failed: $*" >&2; }

chrome=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$chrome" ]; then
  echo "chromium is not installed: run tools/setup-deps.sh" >&2
  exit 1
fi

# Flags: no sandbox (root in CI), no GPU, and nothing that phones home.
run_chrome() {
  local profile
  profile=$(mktemp -d "$work/profile.XXXXXX")
  timeout 120 "$chrome" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$profile" "$@"
  local rc=$?
  rm -rf "$profile"
  return $rc
}

# ---------------------------------------------------------------- the report
cat > gallery.lua <<'EOF'
--' # Figure gallery
--' Every figure kind a dynstab report uses, from synthetic numbers. The
--' campaigns and estimators that produce real ones feed the same calls.
local t, alpha, q, meas, smooth = {}, {}, {}, {}, {}
for i = 1, 10000 do
  t[i] = (i - 1) * 1e-3
  alpha[i] = 10 * deg * math.sin(2 * math.pi * 2 * t[i]) * math.exp(-0.05 * t[i])
  q[i] = 10 * deg * 4 * math.pi * math.cos(2 * math.pi * 2 * t[i]) * math.exp(-0.05 * t[i])
  smooth[i] = alpha[i]
  meas[i] = alpha[i] + 0.2 * deg * math.sin(i * 12.9898) * math.cos(i * 78.233)
end
local ds = { t = t, alpha = alpha, q = q }
report.figure(plot.time(ds, { "alpha" }, { title = "Time history (10,000 samples)", panel2 = { "q" },
  units = { alpha = "deg" } }), { caption = "alpha and q" })
--' ## Smoothing and spectrum
local n = 1000
local ts, ms, ss = {}, {}, {}
for i = 1, n do ts[i], ms[i], ss[i] = t[i], meas[i], smooth[i] end
report.figure(plot.smoothing(ts, ms, ss, { name = "alpha", unit = "deg", title = "Fourier smoothing" }),
  { caption = "fit and residual" })
local fr, pw = {}, {}
for i = 1, 500 do fr[i] = i * 0.5; pw[i] = 1 / (1 + (fr[i] / 4) ^ 6) + 1e-7 end
report.figure(plot.spectrum(fr, pw, { cutoff = 6 * Hz, title = "Spectrum of alpha" }), { caption = "Wiener cutoff" })
--' ## Monte Carlo
local est = {}
for i = 1, 250 do
  local s = 0
  for k = 1, 12 do s = s + ((i * 7919 + k * 104729) % 1000) / 1000 end
  est[i] = -0.025 + 0.002 * (s - 6)
end
report.figure(plot.histogram(est, { truth = -0.025, xlabel = "Cmq", title = "Cmq over 250 runs" }),
  { caption = "histogram with truth and normal fit" })
local x, y = {}, {}
for i = 1, 25 do x[i] = (i - 1) * 0.5 * deg; y[i] = -0.025 + 0.00005 * i + 0.0003 * math.sin(i) end
report.figure(plot.scatter(x, y, { ref = -0.025, fit = true, xlabel = "mean alpha", xunit = "deg",
  ylabel = "Cmq", title = "Estimate against factor" }), { caption = "scatter" })
report.table({ { name = "Cmq", value = -0.02503, std_error = 0.00041, truth = -0.025 },
               { name = "Cma", value = -0.1702, std_error = 0.0021, truth = -0.17 } }, { caption = "estimates" })
print("mean of the estimates:", string.format("%.5f", (function() local s = 0 for _, v in ipairs(est) do s = s + v end return s / #est end)()))
--' ## Sensitivity and DOE
report.figure(plot.bars({ "balance", "q", "turbulence", "blade_pass", "camera" },
  { Cma = { 0.1, 0.4, 0.2, 0.05, 0.3 }, Cmq = { 0.5, 0.9, 0.3, 0.1, 0.2 } },
  { err = { Cma = { 0.01, 0.03, 0.02, 0.01, 0.02 }, Cmq = { 0.04, 0.05, 0.02, 0.01, 0.02 } },
    ylabel = "std / nominal std", title = "Noise-source sensitivity" }), { caption = "grouped bars" })
report.figure(plot.pareto({ "A", "B", "C", "AB", "AC", "BC" }, { 0.8, -2.4, 1.3, 0.1, -0.05, 0.4 },
  { significance = 0.9, title = "Effects on Cmq" }), { caption = "Pareto" })
report.figure(plot.surface(function(a, f) return -0.025 + 0.02 * (a - 5 * deg) ^ 2 - 0.0008 * (f - 2) * a / deg end,
  { x = { 0, 10 * deg }, y = { 1, 3 }, xunit = "deg", xlabel = "mean alpha", ylabel = "frequency [Hz]",
    zlabel = "Cmq", title = "Response surface",
    points = { { 0, 1 }, { 10 * deg, 1 }, { 0, 3 }, { 10 * deg, 3 }, { 5 * deg, 2 } } }), { caption = "surface" })
--' ## A campaign's summary
--' `r:table(res)` on a campaign result: its summary, one row per parameter
--' with a dozen columns, which must fit the page.
local capsule = model.body { name = "capsule", diameter = 8*inch, mass = 0.953*kg,
  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }
local fo = facility.tdt_fo { velocity = 60*mps, mean_alpha = 4*deg, amplitude = 10*deg, frequency = 2*Hz,
  cycles = 2, sample_rate = 200*Hz }
local res = campaign.monte_carlo { facility = fo, body = capsule,
  aero = aero.linear { CA = 1.05, CNa = -0.1, Cma = -0.17, Cmq = -0.025 }, runs = 12, seed = 15,
  vary = { mean_alpha = dist.normal(4*deg, 1*deg) },
  estimator = sid.method.regression("Cm ~ 1 + alpha + qhat") }:run { progress = false }
report.table(res, { caption = "campaign summary with **bold** caption" })
report.stamp { seeds = { campaign = 2026 } }
EOF

start=$(date +%s%N)
"$DYNSTAB" --report gallery.lua > gallery.out 2> gallery.err || { cat gallery.err >&2; bad "dynstab --report gallery.lua failed"; }
end=$(date +%s%N)
echo "report written in $(( (end - start) / 1000000 )) ms ($(wc -c < gallery.html) bytes)"
[ -s gallery.html ] && ok || bad "gallery.html was not written"
nfig=$(grep -o '<figure class="figure"' gallery.html | wc -l)
[ "$nfig" -eq 8 ] && ok || bad "expected 8 figures in the HTML, found $nfig"

# ------------------------------------------------------ SVG well-formedness
"$DYNSTAB" -e '
  local f = assert(io.open("gallery.html", "rb")); local h = f:read("a"); f:close()
  local k = 0
  for svg in h:gmatch("<svg.-</svg>") do
    k = k + 1
    local o = assert(io.open(string.format("fig%d.svg", k), "wb")); o:write(svg); o:close()
  end'
if command -v xmllint >/dev/null; then
  for f in fig*.svg; do
    if xmllint --noout "$f" 2> "$f.lint"; then ok; else bad "$f is not well-formed XML: $(head -3 "$f.lint")"; fi
  done
else
  bad "xmllint is not installed: run tools/setup-deps.sh"
fi

# ----------------------------------------------------- negative control
# A page that tries a fetch must log a console message, or the check below
# would prove nothing.
cat > control.html <<'EOF'
<!DOCTYPE html><html><head><meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src data:"/></head>
<body><img src="http://127.0.0.1:9/blocked.png" alt=""/></body></html>
EOF
run_chrome --enable-logging=stderr --v=0 --dump-dom "file://$work/control.html" > control.dom 2> control.log || true
grep -q ':CONSOLE' control.log && ok || bad "the negative control logged no console message: the console check is blind"

# -------------------------------------------------------- the real page
run_chrome --enable-logging=stderr --v=0 --dump-dom "file://$work/gallery.html" > gallery.dom 2> chrome.log \
  || bad "chromium failed to load the report"
if grep ':CONSOLE' chrome.log > console.txt; then
  bad "console messages while loading the report: $(head -5 console.txt)"
else
  ok
fi
grep -qi 'Uncaught' chrome.log && bad "an uncaught error in the page" || ok
ndom=$(grep -o '<svg' gallery.dom | wc -l)
[ "$ndom" -eq 8 ] && ok || bad "expected 8 <svg> elements in the rendered DOM, found $ndom"
# every figure has its drawing: a panel with at least one series in the DOM
nseries=$(grep -o 'class="panel"' gallery.dom | wc -l)
[ "$nseries" -ge 8 ] && ok || bad "expected a panel per figure in the DOM, found $nseries"
grep -q 'Reproducibility' gallery.dom && ok || bad "the stamp is missing from the rendered page"

# ------------------------------------------- nothing wider than the page
# A copy of the report with a measuring script (the report itself runs no
# script, and its CSP forbids one): every element's right edge must stay
# inside main's content box, and the page must not scroll sideways, at the
# 1200 px window of the screenshot and at a narrower 800 px one.
grep -q '<table class="data"' gallery.html && ok || bad "the campaign table is missing"
grep -q 'campaign summary with <strong>bold</strong> caption' gallery.html && ok ||
  bad "the caption's Markdown was not rendered inline"
cat > measure.js <<'EOF'
<script>
(function () {
  var main = document.querySelector("main"), cs = getComputedStyle(main);
  var right = main.getBoundingClientRect().right - parseFloat(cs.paddingRight) + 0.5, bad = [];
  document.querySelectorAll("main *").forEach(function (e) {
    var r = e.getBoundingClientRect();
    if (r.width > 0 && r.right > right && !e.closest("svg")) bad.push(e.tagName + ":" + Math.round(r.right - right) + "px");
  });
  if (document.documentElement.scrollWidth > document.documentElement.clientWidth) bad.push("page-scrolls");
  document.body.setAttribute("data-overflow", bad.length ? bad.slice(0, 8).join(",") : "none");
})();
</script>
EOF
"$DYNSTAB" -e '
  local f = assert(io.open("gallery.html", "rb")); local h = f:read("a"); f:close()
  local j = assert(io.open("measure.js", "rb")); local js = j:read("a"); j:close()
  h = h:gsub("<meta http%-equiv=\"Content%-Security%-Policy\"[^>]*>", "")
  local wide = h:gsub("<main>", "<main><div style=\"width:3000px\">wide</div>", 1)
  for name, text in pairs { ["measure.html"] = h, ["control_wide.html"] = wide } do
    text = text:gsub("</body>", function() return js .. "</body>" end)
    local o = assert(io.open(name, "wb")); o:write(text); o:close()
  end'
for width in 1200 800; do
  run_chrome --window-size=$width,3000 --virtual-time-budget=5000 --dump-dom "file://$work/measure.html" \
    > measure_$width.dom 2> measure.log || true
  over=$(sed -n 's/.*data-overflow="\([^"]*\)".*/\1/p' measure_$width.dom | head -n 1)
  if [ "$over" = none ]; then ok; else bad "at $width px, elements overflow the content width: ${over:-(not measured)}"; fi
done
# and the check can see an overflow: a 3000 px wide element is caught
run_chrome --window-size=1200,3000 --virtual-time-budget=5000 --dump-dom "file://$work/control_wide.html" \
  > control_wide.dom 2> /dev/null || true
grep -q 'data-overflow="DIV:' control_wide.dom && ok || bad "the overflow check did not see a 3000 px element: it is blind"

# --------------------------------------------------------- the screenshot
shot="$DYNSTAB_BINARY_DIR/report.png"
rm -f "$shot"
run_chrome --hide-scrollbars --screenshot="$shot" --window-size=1200,3000 "file://$work/gallery.html" \
  > /dev/null 2> shot.log || true
if [ -s "$shot" ] && [ "$(head -c 8 "$shot" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; then
  ok
  echo "screenshot: $shot ($(wc -c < "$shot") bytes)"
else
  bad "no screenshot written to $shot: $(tail -3 shot.log)"
fi

# ------------------------------------------------ the flagship quick report
# scripts/flagship.lua in its quick variant (the script_flagship test, this
# test's fixture, writes it): it loads without a console message, every
# figure's <svg> reaches the DOM, nothing is wider than the page at 1200 and
# 800 px, and the recommendation's numbers are the comparison table's: each
# recommended technique, method, derivative, RMSE and coverage string is one
# row of the table.
flag="$DYNSTAB_BINARY_DIR/test-work/script_flagship/flagship.html"
if [ ! -s "$flag" ]; then
  bad "the flagship quick report $flag is missing (the script_flagship test writes it)"
else
  cp "$flag" flagship.html
  run_chrome --enable-logging=stderr --v=0 --dump-dom "file://$work/flagship.html" > flagship.dom 2> flagship.log \
    || bad "chromium failed to load the flagship report"
  if grep ':CONSOLE' flagship.log > flagship_console.txt; then
    bad "console messages while loading the flagship report: $(head -5 flagship_console.txt)"
  else
    ok
  fi
  nfig=$(grep -o '<figure class="figure"' flagship.html | wc -l)
  nsvg=$(grep -o '<svg' flagship.dom | wc -l)
  [ "$nfig" -ge 1 ] && [ "$nsvg" -eq "$nfig" ] && ok || bad "flagship: $nfig figures in the HTML, $nsvg <svg> in the DOM"
  "$DYNSTAB" -e '
    local f = assert(io.open("flagship.html", "rb")); local h = f:read("a"); f:close()
    local j = assert(io.open("measure.js", "rb")); local js = j:read("a"); j:close()
    h = h:gsub("<meta http%-equiv=\"Content%-Security%-Policy\"[^>]*>", "")
    h = h:gsub("</body>", function() return js .. "</body>" end)
    local o = assert(io.open("flagship_measure.html", "wb")); o:write(h); o:close()'
  for width in 1200 800; do
    run_chrome --window-size=$width,3000 --virtual-time-budget=5000 --dump-dom "file://$work/flagship_measure.html" \
      > flagship_measure_$width.dom 2> /dev/null || true
    over=$(sed -n 's/.*data-overflow="\([^"]*\)".*/\1/p' flagship_measure_$width.dom | head -n 1)
    if [ "$over" = none ]; then ok; else bad "flagship at $width px, elements overflow the content width: ${over:-(not measured)}"; fi
  done
  if "$DYNSTAB" -e '
    local f = assert(io.open("flagship.html", "rb")); local h = f:read("a"); f:close()
    -- the comparison table; the report splits a wide table into column
    -- groups (each repeating the first column), so consecutive tables with
    -- the same rows are joined back first
    local groups = {}
    for tbl in h:gmatch("<table.-</table>") do
      local t = {}
      for tr in tbl:gmatch("<tr>(.-)</tr>") do
        local cells = {}
        for td in tr:gmatch("<t[hd][^>]*>(.-)</t[hd]>") do cells[#cells + 1] = td end
        t[#t + 1] = cells
      end
      local last = groups[#groups]
      local joins = last and #last == #t and #t > 0
      if joins then for i = 1, #t do joins = joins and last[i][1] == t[i][1] end end
      if joins then
        for i = 1, #t do for k = 2, #t[i] do last[i][#last[i] + 1] = t[i][k] end end
      else
        groups[#groups + 1] = t
      end
    end
    local rows, header
    for _, g in ipairs(groups) do
      local head = {}
      for _, v in ipairs(g[1] or {}) do head[v] = true end
      if head.technique and head.rmse and head.paper then rows, header = { table.unpack(g, 2) }, g[1] end
    end
    rows = rows or {}
    -- every computed cell has a finite value (the paper column is empty
    -- where the paper reports nothing)
    for _, c in ipairs(rows) do
      for k, v in ipairs(c) do
        local x = v:lower()
        assert(header[k] == "paper" or (x ~= "nan" and x ~= "-nan" and x ~= "inf" and x ~= "-inf" and x ~= ""),
          "comparison cell " .. tostring(header[k]) .. " is \"" .. v .. "\"")
      end
    end
    assert(#rows > 0, "no comparison table in the flagship report")
    local n = 0
    local col = {}
    for k, v in ipairs(header or {}) do col[v] = k end
    for name, truth, tech, method, rmse, coverage in
        h:gmatch("<li><strong>(%w+)</strong>, (%w+) truth: ([^<]-) %(([^<]-)%) — RMSE (%S+) %(.-coverage (%d+ %%)") do
      n = n + 1
      local found = false
      for _, c in ipairs(rows) do
        if c[col.truth] == truth and c[col.technique] == tech and c[col.method] == method and c[col.name] == name and
           c[col.rmse] == rmse and c[col["±2σ cover"]] == coverage then found = true end
      end
      assert(found, string.format("recommendation %s (%s truth): %s (%s) RMSE %s coverage %s is not a row of the table",
        name, truth, tech, method, rmse, coverage))
    end
    assert(n >= 4, "expected a recommendation per derivative, found " .. n)
    print(n .. " recommendations checked against " .. #rows .. " table rows")'; then ok; else bad "the flagship recommendation does not match its table"; fi
fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
