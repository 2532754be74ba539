-- test_plot_svg.lua — plot options checked against their pictures: the SVG
-- is read back into data coordinates (tests/lua/svgread.lua: the axis
-- mapping from the tick labels) and every drawn element must land where
-- the option says, to the 0.1 px the SVG prints. Issue 15 item 4; the
-- first case is the ref = { slope, intercept } bug (it drew y = 0).
local check = require("check")
local svgread = require("svgread")

local function near(got, want, tol, msg)
  check.ok(type(got) == "number" and math.abs(got - want) <= tol,
    string.format("%s: got %s, want %.10g (tol %.3g)", msg, tostring(got), want, tol))
end

-- the reader itself: ticks fit a line to the printed precision
local x, y = { 1, 2, 3, 4.5 }, { 2, 4, 7, 5 }
local r = svgread.read(plot.scatter(x, y):svg())
check.ok(r.tick_fit_px <= 0.1, "tick labels and positions agree to 0.1 px (" .. r.tick_fit_px .. ")")
local pts = svgread.points(r)
check.eq(#pts, 4, "one marker per point")
for i, p in ipairs(pts) do
  near(p.x, x[i], r.tol_x, "scatter x[" .. i .. "]")
  near(p.y, y[i], r.tol_y, "scatter y[" .. i .. "]")
end

-- ref = { slope, intercept }: a line on y = slope x + intercept over the data
for _, ref in ipairs { { slope = 1, intercept = 0 }, { slope = 2, intercept = -1 }, { slope = -0.5, intercept = 3 } } do
  local f = plot.scatter(x, y, { ref = ref })
  r = svgread.read(f:svg())
  local lines = svgread.lines(r)
  check.eq(#svgread.hlines(r), 0, "a sloped ref is not a horizontal line")
  check.eq(#lines, 1, "one reference line")
  local l = lines[1] or {}
  check.eq(#l, 2, "a straight segment")
  for _, v in ipairs(l) do
    near(v.y, ref.slope * v.x + ref.intercept, r.tol_y + math.abs(ref.slope) * r.tol_x,
      string.format("ref slope %g intercept %g: vertex on the line", ref.slope, ref.intercept))
  end
  if l[1] and l[2] then
    near(math.min(l[1].x, l[2].x), 1, r.tol_x, "ref line starts at the smallest x")
    near(math.max(l[1].x, l[2].x), 4.5, r.tol_x, "ref line ends at the largest x")
  end
end
-- only a slope: intercept 0; only an intercept: horizontal at it
r = svgread.read(plot.scatter(x, y, { ref = { slope = 1.5 } }):svg())
local l = svgread.lines(r)[1] or {}
for _, v in ipairs(l) do near(v.y, 1.5 * v.x, r.tol_y + 1.5 * r.tol_x, "ref slope only") end
r = svgread.read(plot.scatter(x, y, { ref = { intercept = 3 } }):svg())
near(svgread.hlines(r)[1], 3, r.tol_y, "ref intercept only: horizontal at 3")
-- ref = number: horizontal at it, labelled truth; ref_label names it
r = svgread.read(plot.scatter(x, y, { ref = 4.25 }):svg())
near(svgread.hlines(r)[1], 4.25, r.tol_y, "ref = 4.25")
check.eq(svgread.legend(r)[2], "truth", "a numeric ref is labelled truth")
r = svgread.read(plot.scatter(x, y, { ref = { slope = 1, intercept = 0 }, ref_label = "y = x" }):svg())
check.eq(svgread.legend(r)[2], "y = x", "ref_label")
-- a mistyped or non-finite ref is an error, not a line at 0
check.raises(function() plot.scatter(x, y, { ref = { slop = 1 } }) end, "plot.scatter", "slop", "did you mean 'slope'")
check.raises(function() plot.scatter(x, y, { ref = {} }) end, "plot.scatter", "ref", "slope", "intercept")
check.raises(function() plot.scatter(x, y, { ref = { slope = 0/0 } }) end, "plot.scatter", "ref.slope")
check.raises(function() plot.scatter(x, y, { ref = "x" }) end, "plot.scatter", "ref")

-- fit = true: the least-squares line, computed here independently
do
  local n, sx, sy, sxx, sxy = #x, 0, 0, 0, 0
  for i = 1, n do sx, sy, sxx, sxy = sx + x[i], sy + y[i], sxx + x[i]^2, sxy + x[i] * y[i] end
  local b = (n * sxy - sx * sy) / (n * sxx - sx^2)
  local a = (sy - b * sx) / n
  r = svgread.read(plot.scatter(x, y, { fit = true }):svg())
  local fl = svgread.lines(r)[1] or {}
  check.eq(#fl, 2, "fit line drawn")
  for _, v in ipairs(fl) do near(v.y, a + b * v.x, r.tol_y + math.abs(b) * r.tol_x, "fit line on a + b x") end
end

-- xunit / yunit: values in SI shown in the unit, the ref converted alike
do
  local xr, yr = { 0.1, 0.2, 0.3 }, { -0.05, 0.0, 0.08 }      -- rad
  local f = plot.scatter(xr, yr, { xunit = "deg", yunit = "deg", ref = { slope = 2, intercept = 0.01 } })
  r = svgread.read(f:svg())
  local p = svgread.points(r)
  for i = 1, 3 do
    near(p[i].x, xr[i] / deg, r.tol_x, "xunit deg")
    near(p[i].y, yr[i] / deg, r.tol_y, "yunit deg")
  end
  for _, v in ipairs(svgread.lines(r)[1] or {}) do
    -- y/deg = 2 (x/deg) + 0.01/deg
    near(v.y, 2 * v.x + 0.01 / deg, r.tol_y + 2 * r.tol_x, "ref in display units")
  end
end

-- width, height, title
local svg = plot.scatter(x, y, { width = 500, height = 300, title = "T <1>" }):svg()
check.ok(svg:find('width="500" height="300" viewBox="0 0 500 300"', 1, true), "width and height")
check.ok(svg:find("T &lt;1&gt;", 1, true), "title escaped")

-- figure:line, :points, :hline, :vline
local f = plot.new {}
f:line({ 0, 1, 2 }, { 0, 1, 4 }, { label = "l" })
f:points({ 0.5, 1.5 }, { 3, 0.5 })
f:hline(2)
f:vline(1.5)
r = svgread.read(f:svg())
local ln = svgread.lines(r)[1] or {}
check.eq(#ln, 3, "line vertices")
for i, v in ipairs(ln) do
  near(v.x, ({ 0, 1, 2 })[i], r.tol_x, "line x")
  near(v.y, ({ 0, 1, 4 })[i], r.tol_y, "line y")
end
local pp = svgread.points(r)
near(pp[1] and pp[1].x, 0.5, r.tol_x, "points x")
near(pp[2] and pp[2].y, 0.5, r.tol_y, "points y")
near(svgread.hlines(r)[1], 2, r.tol_y, "hline")
near(svgread.vlines(r)[1], 1.5, r.tol_x, "vline")

-- histogram: bar heights are the counts, bars tile the bins
do
  local v = { 1, 2, 2, 3, 3, 3, 4 }
  r = svgread.read(plot.histogram(v, { bins = 4, normal_fit = false }):svg())
  local bars = svgread.rects(r)
  check.eq(#bars, 4, "four bins")
  local total = 0
  for i, b in ipairs(bars) do
    near(b.y0, 0, r.tol_y, "bar " .. i .. " starts at 0")
    total = total + b.y1
    if i > 1 then near(b.x0, bars[i - 1].x1, 2 * r.tol_x, "bars tile") end
  end
  near(total, #v, 4 * r.tol_y, "bar heights sum to the count")
  local want = { 1, 2, 3, 1 }
  for i, b in ipairs(bars) do near(b.y1, want[i], r.tol_y, "count in bin " .. i) end
  -- truth line where it is said to be
  r = svgread.read(plot.histogram(v, { bins = 4, truth = 2.5, normal_fit = false }):svg())
  near(svgread.vlines(r)[1], 2.5, r.tol_x, "histogram truth")
end

check.done()
