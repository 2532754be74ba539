-- svgread.lua — reads a dynstab plot's SVG back into data coordinates, for
-- tests that check a plot option against its picture. The axis mapping is
-- recovered from the tick marks and their labels (a least-squares line
-- through (pixel, label value) pairs, which must fit to the 0.1 px the SVG
-- prints), so the reading is independent of the plotting code's scale.
local M = {}

local function attr(tag, name)
  return tonumber(tag:match("%s" .. name .. '="([^"]*)"'))
end

-- the tick (pixel, value) pairs of the axis group `class` ("axis x" / "axis y")
local function ticks(svg, class, coord)
  local group = svg:match('<g class="' .. class .. '"[^>]*>(.-)</g>')
  assert(group, "no " .. class .. " group")
  local pairs_ = {}
  for tick, label in group:gmatch('(<line[^>]*class="tick"/>)<text[^>]*>([^<]*)</text>') do
    local v = tonumber((label:gsub("\226\136\146", "-")))   -- U+2212 minus, if used
    if v then pairs_[#pairs_ + 1] = { px = attr(tick, coord), v = v } end
  end
  return pairs_
end

-- value = a + b * pixel, fitted; the worst residual in pixels is returned too
local function fit(p)
  assert(#p >= 2, "fewer than two numeric tick labels")
  local n, sx, sy, sxx, sxy = #p, 0, 0, 0, 0
  for _, q in ipairs(p) do sx, sy, sxx, sxy = sx + q.px, sy + q.v, sxx + q.px^2, sxy + q.px * q.v end
  local b = (n * sxy - sx * sy) / (n * sxx - sx^2)
  local a = (sy - b * sx) / n
  local worst = 0
  for _, q in ipairs(p) do worst = math.max(worst, math.abs((q.v - a) / b - q.px)) end
  return a, b, worst
end

-- A reader: r.x(px), r.y(px) map pixels to data; r.tol_x, r.tol_y are the
-- data-space size of the 0.1 px rounding (plus the tick fit's own error).
function M.read(svg)
  local ax, bx, wx = fit(ticks(svg, "axis x", "x1"))
  local ay, by, wy = fit(ticks(svg, "axis y", "y1"))
  local r = { svg = svg }
  r.x = function(px) return ax + bx * px end
  r.y = function(px) return ay + by * px end
  r.tol_x = math.abs(bx) * (0.1 + wx)
  r.tol_y = math.abs(by) * (0.1 + wy)
  r.tick_fit_px = math.max(wx, wy)
  return r
end

-- points of the `series points` groups, in data coordinates
function M.points(r)
  local out = {}
  for group in r.svg:gmatch('<g class="series points"[^>]*>(.-)</g>') do
    for c in group:gmatch("<circle[^>]*>") do out[#out + 1] = { x = r.x(attr(c, "cx")), y = r.y(attr(c, "cy")) } end
  end
  return out
end

-- every `series line` path as a list of vertices in data coordinates
function M.lines(r)
  local out = {}
  for d in r.svg:gmatch('<path class="series line"[^>]*d="([^"]*)"') do
    local v = {}
    for px, py in d:gmatch("[ML]([%-%d%.]+) ([%-%d%.]+)") do v[#v + 1] = { x = r.x(tonumber(px)), y = r.y(tonumber(py)) } end
    out[#out + 1] = v
  end
  return out
end

-- horizontal and vertical reference lines: their data y (resp. x)
function M.hlines(r)
  local out = {}
  for tag in r.svg:gmatch('<line[^>]*class="series hline"[^>]*>') do out[#out + 1] = r.y(attr(tag, "y1")) end
  return out
end
function M.vlines(r)
  local out = {}
  for tag in r.svg:gmatch('<line[^>]*class="series vline"[^>]*>') do out[#out + 1] = r.x(attr(tag, "x1")) end
  return out
end

-- bars of `series rects` groups: { x0, x1, y0, y1 } in data coordinates
function M.rects(r)
  local out = {}
  for group in r.svg:gmatch('<g class="series rects"[^>]*>(.-)</g>') do
    for t in group:gmatch("<rect[^>]*>") do
      local x, y, w, h = attr(t, "x"), attr(t, "y"), attr(t, "width"), attr(t, "height")
      out[#out + 1] = { x0 = r.x(x), x1 = r.x(x + w), y0 = r.y(y + h), y1 = r.y(y) }
    end
  end
  return out
end

-- legend texts in order
function M.legend(r)
  local out = {}
  local g = r.svg:match('<g class="legend"[^>]*>(.*)</g>')
  for t in (g or ""):gmatch("<text[^>]*>([^<]*)</text>") do out[#out + 1] = t end
  return out
end

return M
