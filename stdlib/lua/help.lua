-- help.lua — help(x): the reference documentation inside the binary.
--
-- The reference is docs/reference/<module>.md, compiled in (dynstab.reference).
-- Each documented name is a level-3 heading "### facility.tdt_fo{...}"; a
-- heading may name several things ("### deg rad inch"). An entry runs from
-- its heading to the next heading of level 1-3. The text of a file before its
-- first entry describes the module.
--
-- help(x) accepts a name ("units.to", "tdt_fo"), a module table (units), a
-- function (units.to: found by searching the globals and module tables for
-- it) or an object (its metatable's __name names its class). Installs the
-- global `help` and dynstab.doc, dynstab.doc_names, dynstab.name_of.

local dynstab = assert(rawget(_G, "dynstab"), "l_dynstab.c creates the dynstab table")

-- Lua's own globals: never searched for names, never listed as modules.
local STANDARD = {}
for w in ([[_G _VERSION arg assert collectgarbage coroutine debug dofile error getmetatable
  io ipairs load loadfile math next os package pairs pcall print rawequal rawget rawlen
  rawset require select setmetatable string table tonumber tostring type utf8 warn
  xpcall]]):gmatch("[%w_]+") do STANDARD[w] = true end

local LUA_MANUAL = "https://www.lua.org/manual/5.4/manual.html"

---------------------------------------------------------------- the index

-- Names in a heading: identifiers joined by "." or ":", each optionally
-- followed by an argument list, separated by spaces, commas or slashes.
-- "### units.to(value, unit)" → units.to; "### deg rad inch" → deg, rad, inch.
local function heading_names(h)
  h = h:gsub("`", "")
  local names, pos = {}, 1
  while true do
    pos = select(2, h:find("^[%s,/]*", pos)) + 1
    local name = h:match("^[%a_][%w_.:]*", pos)
    if not name then break end
    pos = pos + #name
    name = name:gsub("[.:]+$", "")
    names[#names + 1] = name
    local open = h:sub(pos, pos)
    local close = ({ ["("] = ")", ["{"] = "}", ["["] = "]" })[open]
    if close then
      local s, e = h:find("%b" .. open .. close, pos)
      if s ~= pos then break end
      pos = e + 1
    end
    if not h:find("^[%s,/]+[%a_]", pos) then break end
  end
  return names
end

local function trim_blank(lines)
  while #lines > 0 and lines[#lines]:match("^%s*$") do lines[#lines] = nil end
  while #lines > 0 and lines[1]:match("^%s*$") do table.remove(lines, 1) end
  return lines
end

local function summary_of(entry)
  for _, line in ipairs(entry.body) do
    if line:match("%S") and not line:match("^%s*```") then
      local s = line:gsub("^%s+", "")
      s = s:match("^(.-%.)%s") or s:match("^(.-%.)$") or s
      if #s > 72 then s = s:sub(1, 69) .. "..." end
      return s
    end
  end
  return ""
end

local index -- built on first use: { entries = {name → entry}, modules = {name → module}, order = {module...} }

local function parse_module(name, text)
  local mod = { name = name, entries = {}, intro = {} }
  local cur, fence = nil, false
  for line in (text:gsub("\r\n", "\n") .. "\n"):gmatch("(.-)\n") do
    if line:match("^%s*```") or line:match("^%s*~~~") then fence = not fence end
    local hashes, title
    if not fence then hashes, title = line:match("^(#+)%s+(.-)%s*$") end
    if hashes and #hashes <= 3 then
      cur = nil
      if #hashes == 3 then
        cur = { heading = title, names = heading_names(title), body = {}, module = name }
        mod.entries[#mod.entries + 1] = cur
      elseif #hashes == 1 and not mod.title then
        mod.title = title
      elseif #mod.entries == 0 then
        mod.intro[#mod.intro + 1] = line
      end
    elseif cur then
      cur.body[#cur.body + 1] = line
    elseif #mod.entries == 0 then
      mod.intro[#mod.intro + 1] = line
    end
  end
  trim_blank(mod.intro)
  for _, e in ipairs(mod.entries) do trim_blank(e.body) end
  mod.title = mod.title or name
  return mod
end

local function get_index()
  if index then return index end
  index = { entries = {}, modules = {}, order = {} }
  for _, name in ipairs(dynstab.reference()) do
    local mod = parse_module(name, assert(dynstab.reference(name)))
    index.modules[name] = mod
    index.order[#index.order + 1] = mod
    for _, e in ipairs(mod.entries) do
      for _, n in ipairs(e.names) do
        if index.entries[n] == nil then index.entries[n] = e end
      end
    end
  end
  return index
end

---------------------------------------------------------- names of values

local function module_tables()
  local mods = {}
  for k, v in pairs(_G) do
    if type(k) == "string" and type(v) == "table" and not STANDARD[k] then mods[k] = v end
  end
  return mods
end

-- A class's method table: __index, or the metatable's "methods" field when
-- __index is a function (argcheck.c dsl_new_class does that).
local function class_methods(mt)
  local idx = rawget(mt, "__index")
  if type(idx) == "table" then return idx end
  local m = rawget(mt, "methods")
  return type(m) == "table" and m or {}
end

local function short_class(tname) return (tname:gsub("^dynstab%.", "")) end

-- Every name by which v is reachable: a global, a field of a global table
-- (and of the tables inside a dynstab module: sid.method.regression), or a
-- method of a registered class ("dataset:slice"). Shortest names first.
local function names_of(v)
  local found, seen = {}, {}
  local function add(n)
    if not seen[n] then seen[n] = true; found[#found + 1] = n end
  end
  for k, g in pairs(_G) do
    if type(k) == "string" and rawequal(g, v) then add(k) end
  end
  for k, mod in pairs(module_tables()) do
    for k2, v2 in pairs(mod) do
      if type(k2) == "string" then
        if rawequal(v2, v) then add(k .. "." .. k2) end
        if type(v2) == "table" and v2 ~= mod and getmetatable(v2) == nil then
          for k3, v3 in pairs(v2) do
            if type(k3) == "string" and rawequal(v3, v) then add(k .. "." .. k2 .. "." .. k3) end
          end
        end
      end
    end
  end
  for _, lib in ipairs({ "string", "table", "math", "io", "os", "coroutine", "debug", "utf8" }) do
    local t = rawget(_G, lib)
    if type(t) == "table" then
      for k, f in pairs(t) do
        if rawequal(f, v) then add(lib .. "." .. k) end
      end
    end
  end
  if type(v) == "function" then
    for tname, mt in pairs(debug.getregistry()) do
      if type(tname) == "string" and type(mt) == "table" and rawget(mt, "__name") == tname then
        for _, t in ipairs({ class_methods(mt), mt }) do
          for k, f in pairs(t) do
            if type(k) == "string" and rawequal(f, v) then add(short_class(tname) .. ":" .. k) end
          end
        end
      end
    end
  end
  table.sort(found, function(a, b)
    local da, db = select(2, a:gsub("[.:]", "")), select(2, b:gsub("[.:]", ""))
    if da ~= db then return da < db end
    return a < b
  end)
  return found
end

------------------------------------------------------------------ texts

-- A field table of docs/reference is generated from the facility's
-- declaration between "<!-- fields: NAME -->" and "<!-- end fields -->"
-- (tools/facility_docs.lua writes it; tests/lua/test_facility_docs.lua
-- checks it). help() shows the declaration itself, so it is right even in
-- a binary whose docs were not regenerated.
local function live_field_table(name)
  local fac = rawget(_G, "facility")
  local gen = type(fac) == "table" and rawget(fac, "field_table")
  if not gen then return nil end
  local ok, text = pcall(gen, name)
  return ok and text or nil
end

local function entry_text(e)
  local out = { e.heading, "" }
  local skipping = false
  for _, l in ipairs(e.body) do
    local name = l:match("^%s*<!%-%- fields: ([%w_]+) %-%->%s*$")
    if name then
      local text = live_field_table(name)
      if text then
        for row in text:gmatch("([^\n]*)\n") do out[#out + 1] = row end
        skipping = true
      end
    elseif l:match("^%s*<!%-%- end fields %-%->%s*$") then
      skipping = false
    elseif not skipping then
      out[#out + 1] = l
    end
  end
  out[#out + 1] = ""
  out[#out + 1] = string.format("(docs/reference/%s.md)", e.module)
  return table.concat(out, "\n")
end

local function entry_list(entries, out)
  local width = 0
  for _, e in ipairs(entries) do width = math.max(width, #e.names[1]) end
  width = math.min(width, 28)
  for _, e in ipairs(entries) do
    out[#out + 1] = string.format("  %-" .. width .. "s  %s", e.names[1], summary_of(e))
  end
end

local function module_text(mod)
  local out = { mod.title, "" }
  for _, l in ipairs(mod.intro) do out[#out + 1] = l end
  if #mod.intro > 0 then out[#out + 1] = "" end
  if #mod.entries > 0 then
    out[#out + 1] = "Entries (help(\"name\") for one):"
    entry_list(mod.entries, out)
    out[#out + 1] = ""
  end
  out[#out + 1] = string.format("(docs/reference/%s.md)", mod.name)
  return table.concat(out, "\n")
end

-- Entries documenting the fields of a global table that has no reference
-- file of its own ("dist" documented inside campaign.md, say).
local function prefix_entries(prefix)
  local list = {}
  for _, mod in ipairs(get_index().order) do
    for _, e in ipairs(mod.entries) do
      for _, n in ipairs(e.names) do
        if n:sub(1, #prefix + 1) == prefix .. "." or n:sub(1, #prefix + 1) == prefix .. ":" then
          list[#list + 1] = e
          break
        end
      end
    end
  end
  return list
end

-- Documented names related to an unknown one: those containing its last
-- part, and the other entries of its module ("units.foo" → units.to, ...).
local function suggestions(name)
  local idx, list = get_index(), {}
  local last = (name:match("([%w_]+)$") or name):lower()
  local prefix = name:match("^([%w_]+)[.:]")
  for n in pairs(idx.entries) do
    local ln = n:lower()
    if ln:find(last, 1, true) or (prefix and n:sub(1, #prefix + 1):match("^" .. prefix .. "[.:]$")) then
      list[#list + 1] = n
    end
  end
  table.sort(list)
  while #list > 12 do list[#list] = nil end
  return list
end

-- Entries whose last name part is `word`: help("tdt_fo"), or a method
-- "slice" documented as "dataset:slice" or "ds:slice".
local function suffix_entries(word, prefer_module)
  local list, seen = {}, {}
  for _, mod in ipairs(get_index().order) do
    for _, e in ipairs(mod.entries) do
      for _, n in ipairs(e.names) do
        local last = n:match("[.:]([%w_]+)$")
        if last == word and not seen[e] then
          seen[e] = true
          if prefer_module and e.module == prefer_module then
            table.insert(list, 1, e)
          else
            list[#list + 1] = e
          end
        end
      end
    end
  end
  return list
end

-- exact: only the name itself (and its "."/":" spelling), as for a function
-- value, whose names are known; otherwise also the loose matches a person
-- typing a name wants.
local function text_for_name(name, exact)
  local idx = get_index()
  local e = idx.entries[name] or idx.entries[(name:gsub(":", "."))]
    or idx.entries[(name:gsub("%.([%w_]+)$", ":%1"))]
  if e then return entry_text(e) end
  if idx.modules[name] then return module_text(idx.modules[name]) end
  local g = rawget(_G, name)
  if type(g) == "table" and not STANDARD[name] then
    local list = prefix_entries(name)
    if #list > 0 then
      local out = { name, "" }
      entry_list(list, out)
      return table.concat(out, "\n")
    end
  end
  if exact then
    -- a method: documented under its class ("dataset:slice") or an example
    -- variable ("ds:slice"); prefer the class's own reference file
    local cls, m = name:match("^([%w_]+):([%w_]+)$")
    if cls then
      local list = {}
      for _, c in ipairs(suffix_entries(m, cls)) do
        for _, n in ipairs(c.names) do
          if n:match(":" .. m .. "$") then list[#list + 1] = c; break end
        end
      end
      if #list > 0 then return entry_text(list[1]) end
    end
    return nil, string.format("no reference entry for '%s'", name)
  end
  local last = name:match("([%w_]+)$")
  if last then
    local cls = name:match("^([%w_]+):")
    local list = suffix_entries(last, cls)
    if #list == 1 or (#list > 1 and cls and list[1].module == cls) then return entry_text(list[1]) end
    if #list > 1 then
      local out = { string.format("'%s' is documented in several places:", name) }
      entry_list(list, out)
      return table.concat(out, "\n")
    end
  end
  local msg = string.format("no reference entry for '%s'", name)
  local sug = suggestions(name)
  if #sug > 0 then msg = msg .. "; related: " .. table.concat(sug, ", ") end
  return nil, msg
end

-- The name a class is documented under when it is not its short name
-- (dynstab.doe_fit documented as "fit", with "fit:anova()"): the prefix
-- that most of its methods' entries share.
local function documented_alias(methods)
  local idx, votes, best, most = get_index(), {}, nil, 0
  for m in pairs(methods) do
    if type(m) == "string" then
      for n in pairs(idx.entries) do
        local alias = n:match("^([%w_]+):" .. m:gsub("%p", "%%%0") .. "$")
        if alias then
          votes[alias] = (votes[alias] or 0) + 1
          if votes[alias] > most or (votes[alias] == most and alias < best) then
            best, most = alias, votes[alias]
          end
        end
      end
    end
  end
  return best
end

local function class_text(v, tname)
  local idx, short = get_index(), short_class(tname)
  local out = {}
  local mt0 = getmetatable(v)
  local alias = type(mt0) == "table" and documented_alias(class_methods(mt0)) or nil
  local e = idx.entries[tname] or idx.entries[short] or (alias and idx.entries[alias])
  if tname == "dynstab.facility" then
    -- an object of one technique: the entry of its constructor (facility.tdt_fo{...})
    local ok, technique = pcall(function() return v.name end)
    if ok and type(technique) == "string" then e = idx.entries["facility." .. technique] or e end
  end
  if e then
    out[#out + 1] = entry_text(e)
  elseif idx.modules[short] then
    out[#out + 1] = module_text(idx.modules[short])
  elseif tname:find("^dynstab%.") then
    out[#out + 1] = string.format("%s: a dynstab object with no reference entry", tname)
  else
    out[#out + 1] = string.format("%s: an object of Lua's standard library (%s)", tname, LUA_MANUAL)
  end
  local mt = getmetatable(v)
  local methods = type(mt) == "table" and class_methods(mt)
  if methods then
    local names = {}
    for k, f in pairs(methods) do
      if type(k) == "string" and type(f) == "function" and k:sub(1, 1) ~= "_" then names[#names + 1] = k end
    end
    table.sort(names)
    if #names > 0 then
      out[#out + 1] = ""
      out[#out + 1] = "Methods:"
      for _, m in ipairs(names) do
        local me = idx.entries[short .. ":" .. m] or (alias and idx.entries[alias .. ":" .. m])
          or suffix_entries(m, short)[1]
        out[#out + 1] = string.format("  :%-20s %s", m, me and summary_of(me) or "")
      end
    end
  end
  return table.concat(out, "\n")
end

local function overview()
  local idx = get_index()
  local out = {
    string.format("dynstab %s — simulated dynamic-stability wind-tunnel tests", dynstab.version),
    "",
    "  help(units)          a module: what it is for and its entries",
    "  help(units.to)       a function (or help(\"units.to\"), help(\"to\"))",
    "  help(obj)            a dynstab object: its class and methods",
    "  dynstab.doc(x)       the same text as a string",
    "",
    "Reference documents:",
  }
  for _, mod in ipairs(idx.order) do
    out[#out + 1] = string.format("  %-12s %s", mod.name, mod.title)
  end
  local fns = {}
  for k, v in pairs(_G) do
    if type(k) == "string" and type(v) == "function" and not STANDARD[k] then fns[#fns + 1] = k end
  end
  table.sort(fns)
  out[#out + 1] = ""
  out[#out + 1] = "Global functions: " .. table.concat(fns, " ")
  out[#out + 1] = "In the REPL: Tab completes names (also after '.' and ':'), Ctrl-C stops a"
  out[#out + 1] = "computation, Ctrl-D leaves. The user guide is docs/guide.md."
  return table.concat(out, "\n")
end

--------------------------------------------------------------- public API

-- The documentation of x as text, or nil and a message saying why not.
function dynstab.doc(...)
  if select("#", ...) == 0 then return overview() end
  local x = ...
  local tx = type(x)
  if tx == "nil" then return nil, "the value is nil (a misspelt or undefined name?); help() lists what is documented" end
  if tx == "string" then return text_for_name(x) end
  local names = names_of(x)
  local mt = getmetatable(x)
  local tname = type(mt) == "table" and rawget(mt, "__name")
  if tx == "table" or tx == "userdata" then
    for _, n in ipairs(names) do
      if not n:find("[.:]") then
        if STANDARD[n] then
          return nil, string.format("%s is part of Lua's standard library: %s#6", n, LUA_MANUAL)
        end
        local t = text_for_name(n, true)
        if t then return t end
      end
    end
    if type(tname) == "string" then return class_text(x, tname) end
    if tx == "table" then
      local n = 0
      for _ in pairs(x) do n = n + 1 end
      return nil, string.format("a plain table with %d entries, not documented (help() lists what is)", n)
    end
  end
  if tx == "function" then
    for _, n in ipairs(names) do
      local t = text_for_name(n, true)
      if t then return t end
    end
    if #names > 0 then
      local top = names[1]:match("^[%w_]+")
      if STANDARD[top] then
        return nil, string.format("%s is part of Lua's standard library: %s#pdf-%s", names[1],
          LUA_MANUAL, names[1])
      end
      return nil, string.format("%s has no reference entry", names[1])
    end
    local info = debug.getinfo(x, "S")
    if info.what == "Lua" then
      return nil, string.format("a function defined at %s:%d (not part of dynstab)", info.short_src,
        info.linedefined)
    end
    return nil, "a function that is not reachable from the globals"
  end
  return nil, string.format("%s: a %s value; help() lists what is documented",
    (dynstab.format or tostring)(x), tx)
end

-- Every documented name, sorted.
function dynstab.doc_names()
  local list = {}
  for n in pairs(get_index().entries) do list[#list + 1] = n end
  table.sort(list)
  return list
end

-- The name by which v is reachable ("units.to"), or nil.
function dynstab.name_of(v)
  return names_of(v)[1]
end

-- A long entry on a terminal goes through the pager (dynstab.page: $PAGER
-- or less -FRX); otherwise, and in pipes and files, it is printed.
function help(...)
  local text, msg = dynstab.doc(...)
  text = text or ("help: " .. msg)
  if not dynstab.page(text) then
    io.stdout:write(text, "\n")
    io.stdout:flush()
  end
end

return help
