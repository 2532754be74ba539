-- report.lua — the Lua half of the report module (the C half is
-- stdlib/l_report.c):
--
--   r:table(t, opts)        tables from estimates, campaign summaries, any
--                           object with a __report_table metamethod or a
--                           rows() method, and plain Lua tables
--   report.literate(path)   the driver of `dynstab --report script.lua`
--   report.figure/table/text/stamp/current
--                           add to the literate report being written (and
--                           do nothing outside one, so the same script also
--                           runs as a plain script)
--
-- Literate scripts follow knitr's spin: lines starting with --' are
-- Markdown prose, the code between them is a chunk, --+ starts a new chunk
-- without prose. The whole script runs as one chunk (so locals carry from
-- chunk to chunk, exactly as when it runs as a plain script); a line hook
-- in C records which line of the script's main function is executing, and
-- output, figures and tables are filed under the chunk holding that line.

local report = assert(rawget(_G, "report"), "l_report.c creates the report table")
local lit = assert(debug.getregistry()["dynstab.literate"], "l_report.c registers the line hook")
local methods = assert(debug.getregistry()["dynstab.report"], "the report class").__index

---------------------------------------------------------------- r:table

-- Columns first in this order when present, then the rest alphabetically.
local PREFERRED = { "name", "parameter", "param", "estimator", "regressor", "factor", "source", "level",
  "value", "std_error", "std_error_colored", "crb", "truth", "error", "percent_error", "mean", "std",
  "bias", "bias_truth", "rmse", "coverage", "coverage_colored", "n", "failed" }
local RANK = {}
for i, k in ipairs(PREFERRED) do RANK[k] = i end

local function is_cell(v)
  local t = type(v)
  if t == "number" or t == "string" or t == "boolean" then return true end
  if t == "table" or t == "userdata" then
    local ok, value = pcall(function() return v.value end)
    return ok and type(value) == "number"
  end
  return false
end

local function method_of(obj, name)
  local ok, m = pcall(function() return obj[name] end)
  if ok and type(m) == "function" then return m end
  return nil
end

-- Rows that are keyed tables: the union of their cell-valued keys.
local function columns_of(rows)
  local seen, cols = {}, {}
  for _, row in ipairs(rows) do
    for k, v in pairs(row) do
      if type(k) == "string" and not seen[k] and is_cell(v) then
        seen[k] = true
        cols[#cols + 1] = k
      end
    end
  end
  table.sort(cols, function(a, b)
    local ra, rb = RANK[a] or math.huge, RANK[b] or math.huge
    if ra ~= rb then return ra < rb end
    return a < b
  end)
  return cols
end

local function keyed_rows(rows, opts, fname)
  local cols = opts.columns or columns_of(rows)
  if #cols == 0 then error(fname .. ": the rows have no column to show (no number or string fields)", 3) end
  -- value ± std_error in one column when the rows carry both (estimates)
  local merge = false
  if not opts.columns then
    local has_value, has_se = false, false
    for _, c in ipairs(cols) do
      if c == "value" then has_value = true elseif c == "std_error" then has_se = true end
    end
    merge = has_value and has_se
  end
  local header, out = {}, {}
  for _, c in ipairs(cols) do
    if not (merge and c == "std_error") then
      header[#header + 1] = (merge and c == "value") and "value ± std_error" or c
    end
  end
  for i, row in ipairs(rows) do
    local r = {}
    for _, c in ipairs(cols) do
      if not (merge and c == "std_error") then
        local v = row[c]
        if merge and c == "value" and type(v) == "number" and type(row.std_error) == "number" then
          v = { value = v, std_error = row.std_error }
        end
        r[#r + 1] = v == nil and "" or v
      end
    end
    out[i] = r
  end
  return header, out
end

-- Turns anything table-like into header + rows of cells.
local function normalize(t, opts, fname)
  local mt = getmetatable(t)
  local hook = type(mt) == "table" and rawget(mt, "__report_table")
  if type(hook) == "function" then
    local header, rows = hook(t)
    return header, rows
  end
  local rows_m = method_of(t, "rows")
  if rows_m then return rows_m(t) end
  -- a campaign result presents itself by its summary: one row per
  -- estimator and parameter (r:table(res) once said "the table is empty")
  local summary = type(t) == "userdata" and method_of(t, "summary")
  if summary then
    local rows = summary(t)
    if type(rows) == "table" and #rows == 0 then
      error(fname .. ": the campaign has no finished run with estimates to tabulate", 3)
    end
    return keyed_rows(rows, opts, fname)
  end
  if type(t) == "userdata" then
    local totable = method_of(t, "totable")
    if totable then
      t = totable(t)
    else
      -- an array-like object (fit[i], #fit)
      local ok, n = pcall(function() return #t end)
      if not ok or type(n) ~= "number" then
        error(fname .. ": cannot make a table of " .. tostring(t) ..
          " (give it a __report_table metamethod or a rows() method)", 3)
      end
      local arr = {}
      for i = 1, n do arr[i] = t[i] end
      t = arr
    end
  end
  if type(t) ~= "table" then
    error(fname .. ": argument #2 must be a table of rows (got " .. type(t) .. ")", 3)
  end
  if #t > 0 then
    local first = t[1]
    if type(first) == "table" and #first > 0 and not is_cell(first) then
      -- array of arrays: the first row is the header when it is all strings
      local header = opts.header
      local start = 1
      if not header then
        local all = true
        for _, v in ipairs(first) do if type(v) ~= "string" then all = false end end
        if all then header, start = first, 2
        else
          header = {}
          for i = 1, #first do header[i] = tostring(i) end
        end
      end
      local rows = {}
      for i = start, #t do rows[#rows + 1] = t[i] end
      return header, rows
    elseif type(first) == "table" then
      return keyed_rows(t, opts, fname)
    else
      local rows = {}
      for i, v in ipairs(t) do rows[i] = { v } end
      return { opts.header and opts.header[1] or "value" }, rows
    end
  end
  -- a map: name -> row table, or name -> value
  local keys = {}
  for k in pairs(t) do keys[#keys + 1] = k end
  if #keys == 0 then error(fname .. ": the table is empty", 3) end
  table.sort(keys, function(a, b) return tostring(a) < tostring(b) end)
  local tables = 0
  for _, k in ipairs(keys) do if type(t[k]) == "table" and not is_cell(t[k]) then tables = tables + 1 end end
  if tables == 0 then
    local rows = {}
    for i, k in ipairs(keys) do rows[i] = { tostring(k), t[k] } end
    return opts.header or { "name", "value" }, rows
  end
  local rows = {}
  for _, k in ipairs(keys) do
    local v = t[k]
    if type(v) == "table" then
      local row = {}
      for kk, vv in pairs(v) do row[kk] = vv end
      if row.name == nil then row.name = tostring(k) end
      rows[#rows + 1] = row
    end
  end
  return keyed_rows(rows, opts, fname)
end

local TABLE_OPTS = { caption = true, columns = true, header = true }

-- r:table(t, { caption = ..., columns = {...}, header = {...} })
function methods.table(r, t, opts)
  local fname = "r:table"
  opts = opts or {}
  if type(opts) ~= "table" then error(fname .. ": argument #3 (options) must be a table", 2) end
  for k in pairs(opts) do
    if not TABLE_OPTS[k] then
      error(fname .. ": unknown field '" .. tostring(k) .. "' (known fields: caption, columns, header)", 2)
    end
  end
  if t == nil then error(fname .. ": argument #2 must be a table of rows (got nil)", 2) end
  local header, rows = normalize(t, opts, fname)
  if type(header) ~= "table" or type(rows) ~= "table" then
    error(fname .. ": the table's rows()/__report_table must return a header array and an array of rows", 2)
  end
  return r:table_rows(header, rows, { caption = opts.caption })
end

---------------------------------------------------------------- literate

local state = nil -- the literate run in progress

-- Splits the script into segments { kind = "prose"|"code", text, first, last }.
local function split(src)
  local lines = {}
  for line in (src:gsub("\r\n", "\n") .. (src:sub(-1) == "\n" and "" or "\n")):gmatch("([^\n]*)\n") do
    lines[#lines + 1] = line
  end
  local segs, cur = {}, nil
  local function close()
    if cur then segs[#segs + 1] = cur end
    cur = nil
  end
  for i, line in ipairs(lines) do
    local prose = line:match("^%-%-' ?(.*)$")
    if prose then
      if not cur or cur.kind ~= "prose" then close(); cur = { kind = "prose", lines = {}, first = i } end
      cur.lines[#cur.lines + 1] = prose
      cur.last = i
    elseif line:match("^%-%-%+") then
      close() -- a chunk break without prose
    else
      if i == 1 and line:match("^#") then line = nil end -- a shebang is not shown
      if not cur or cur.kind ~= "code" then close(); cur = { kind = "code", lines = {}, first = i } end
      if line then cur.lines[#cur.lines + 1] = line end
      cur.last = i
    end
  end
  close()
  -- code: trim blank lines at both ends; drop chunks that are all blank
  local out = {}
  for _, s in ipairs(segs) do
    if s.kind == "code" then
      while #s.lines > 0 and s.lines[1]:match("^%s*$") do table.remove(s.lines, 1) end
      while #s.lines > 0 and s.lines[#s.lines]:match("^%s*$") do table.remove(s.lines) end
      s.text = table.concat(s.lines, "\n")
      if #s.lines > 0 then out[#out + 1] = s end
    else
      s.text = table.concat(s.lines, "\n")
      out[#out + 1] = s
    end
  end
  return out, #lines
end

local function flush_output()
  if #state.pending > 0 then
    state.r:output(table.concat(state.pending))
    state.pending = {}
  end
end

-- Emits segments up to and including segment k.
local function emit_to(k, not_run)
  while state.next <= k do
    local s = state.segs[state.next]
    if s.kind == "prose" then
      if s.text:match("%S") then state.r:text(s.text) end
    else
      state.r:code(s.text, "lua", not_run and { not_run = true } or nil)
    end
    state.next = state.next + 1
  end
end

-- Brings the report up to the chunk now executing.
local function sync()
  local k = state.seg_of_line[lit.line()]
  if k and k >= state.next then
    flush_output()
    emit_to(k)
  end
end

local function capture(s)
  sync()
  state.pending[#state.pending + 1] = s
end

local function current_or_nil()
  if state then sync(); flush_output(); return state.r end
  return nil
end

local function check_figure(fig, fname)
  if type(fig) == "string" then return end
  local mt = getmetatable(fig)
  if not (type(fig) == "userdata" and type(mt) == "table" and rawget(mt, "__name") == "dynstab.figure") then
    error(fname .. ": argument #1 must be a figure (from plot.*) or SVG text (got " .. type(fig) .. ")", 3)
  end
end

-- report.figure(fig, { caption = ... }): adds to the literate report.
function report.figure(fig, opts)
  check_figure(fig, "report.figure")
  local r = current_or_nil()
  if r then r:figure(fig, opts) end
  return fig
end

-- report.table(t, opts): adds to the literate report.
function report.table(t, opts)
  if t == nil then error("report.table: argument #1 must be a table of rows (got nil)", 2) end
  local r = current_or_nil()
  if r then r:table(t, opts) end
  return t
end

-- report.text(md): Markdown computed by the script (a sentence with numbers).
function report.text(md)
  if type(md) ~= "string" then error("report.text: argument #1 must be a Markdown string (got " .. type(md) .. ")", 2) end
  local r = current_or_nil()
  if r then r:text(md) end
end

-- report.stamp{ seeds = ..., notes = ... }: adds to the literate report's stamp.
function report.stamp(t)
  if type(t) ~= "table" then error("report.stamp: argument #1 must be a table such as { seeds = { campaign = 2026 } }", 2) end
  if state then state.r:stamp(t) end
end

-- report.current(): the literate report being written, or nil.
function report.current()
  return current_or_nil()
end

local function output_path(path)
  local stem = path:match("^(.*)%.[Ll][Uu][Aa]$") or path
  return stem .. ".html"
end

-- report.literate(path [, out]): runs the literate script and writes
-- out (default: the script's name with .html) beside it. Returns the path.
function report.literate(path, out)
  if type(path) ~= "string" then error("report.literate: argument #1 must be the script's file name", 2) end
  if state then error("report.literate: a literate report is already being written", 2) end
  local f, why = io.open(path, "rb")
  if not f then error("report.literate: cannot open " .. tostring(why), 2) end
  local src = f:read("a")
  f:close()
  out = out or output_path(path)

  local segs, nlines = split(src)
  local title = path:match("([^/]+)$")
  -- a leading "# Title" line of prose is the report's title
  if segs[1] and segs[1].kind == "prose" then
    local first, rest = segs[1].text:match("^#%s+([^\n]+)\n?(.*)$")
    if first then
      title = first
      segs[1].text = rest
    end
  end
  local r = report.new { title = title }
  r:stamp_text(path, src)
  local seg_of_line = {}
  for k, s in ipairs(segs) do
    if s.kind == "code" then for l = s.first, s.last do seg_of_line[l] = k end end
  end
  state = { r = r, segs = segs, next = 1, pending = {}, seg_of_line = seg_of_line }

  -- a shebang line would not compile with load(); keep the line count
  local code = src:gsub("^#[^\n]*", "--")
  local fn, cerr = load(code, "@" .. path, "t")

  -- capture print, io.write and io.stdout:write for the report, echoing them
  local real_print, real_write = print, io.write
  local file_methods = getmetatable(io.stdout).__index
  local real_fwrite = file_methods.write
  local function fmt(...)
    local n = select("#", ...)
    local parts = {}
    for i = 1, n do
      local v = select(i, ...)
      parts[i] = type(v) == "number" and tostring(v) or v
    end
    return table.concat(parts)
  end
  print = function(...)
    local n = select("#", ...)
    local parts = {}
    for i = 1, n do parts[i] = tostring((select(i, ...))) end
    local s = table.concat(parts, "\t") .. "\n"
    capture(s)
    real_fwrite(io.stdout, s)
  end
  io.write = function(...)
    if io.output() ~= io.stdout then return real_write(...) end
    capture(fmt(...))
    return real_write(...)
  end
  file_methods.write = function(file, ...)
    if file == io.stdout then capture(fmt(...)) end
    return real_fwrite(file, ...)
  end
  local function restore()
    print, io.write, file_methods.write = real_print, real_write, real_fwrite
    lit.unhook()
  end

  local ok, err, trace = true, nil, nil
  if not fn then
    ok, err, trace = false, cerr, cerr
  else
    lit.hook(fn)
    ok, err = xpcall(fn, function(e)
      local msg = tostring(e)
      -- the script's frames only: cut at our xpcall
      trace = debug.traceback(msg, 2):gsub("\n%s*%[C%]: in function 'xpcall'.*$", "")
      return msg
    end)
  end
  restore()
  local success, werr = pcall(function()
    if ok then
      flush_output()
      emit_to(#segs)
    else
      sync()
      -- the chunk that failed is the one executing; a compile error has none
      if fn then emit_to(math.max(state.next - 1, 0)) end
      flush_output()
      r:error(err)
      emit_to(#segs, true)
    end
    r:save(out)
  end)
  state = nil
  if not success then error(werr, 0) end
  if not ok then
    -- the host prints this as is: the script's own traceback, not ours
    error(setmetatable({}, { __tostring = function() return trace or err end }), 0)
  end
  io.stderr:write(string.format("report: wrote %s (%d lines of script)\n", out, nlines))
  return out
end

return report
