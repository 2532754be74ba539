-- test_binding_style.lua — the bindings speak one style (issue 12 item 5):
-- argument errors name the function, the argument and what was expected
-- (never Lua's "bad argument #2 to '?'"), a non-string key reads nil, every
-- class prints itself, and __gc exists exactly where something is freed.
local check = require("check")

local function no_lua_style(fn, ...)
  local ok, msg = pcall(fn, ...)
  check.ok(not ok, "an error")
  check.ok(not tostring(msg):find("bad argument", 1, true), "not Lua's argument style: " .. tostring(msg))
  return tostring(msg)
end

local d = dist.normal(0, 1)
check.ok(no_lua_style(d.sample, d, "x"):find("d:sample: argument #2 (sample size) must be an integer (got string)", 1, true))
check.ok(no_lua_style(d.sample, d, 2.5):find("must be an integer (got 2.5)", 1, true))
check.ok(no_lua_style(d.sample, d, 3, "s"):find("argument #3 (seed)", 1, true))
check.ok(no_lua_style(d.sample, d, 3, 1, {}):find("argument #4 (run)", 1, true))
check.ok(no_lua_style(d.quantile, d, "x"):find("d:quantile: argument #2 (probability)", 1, true))
check.eq(#d:sample(4, 7), 4, "good arguments still work")

local ds = data.new { t = { 0, 1 }, a = { 1, 2 } }
check.ok(no_lua_style(ds.add, ds, "b", { 1, 2 }, 5):find("ds:add: argument #4 (unit) must be a string", 1, true))
check.ok(no_lua_style(ds.set_meta, ds, "k", {}):find("ds:set_meta: argument #3 (value) must be a number or a string", 1, true))
check.ok(no_lua_style(function() ds.a[1.5] = 2 end):find("channel: argument #2 (index) must be an integer", 1, true))
check.ok(no_lua_style(function() ds.a[1] = "x" end):find("channel: argument #3 (value) must be a number", 1, true))
check.ok(no_lua_style(ds.a.totable, 5):find("must be a channel (got number)", 1, true))
check.ok(no_lua_style(data.new, { t = { 0, 1 }, meta = { k = {} } }):find("field 'meta.k' must be a number or a string", 1, true))
local aero = aero.linear { Cma = -0.1 }
check.ok(no_lua_style(aero.with, aero, 5):find("aero:with: expected a table of fields as argument #2", 1, true))

-- a non-string key reads nil, as in a table
local fo = facility.tdt_fo {}
check.eq(fo[1], nil, "facility[1]")
check.eq(d[1], nil, "dist[1]")
check.eq(fo.noise[1], nil, "noise set[1]")
check.eq(model.body { diameter = 0.2, mass = 1, inertia = { Ixx = 1, Iyy = 1, Izz = 1 } }[true], nil, "body[true]")

-- __tostring on every class, __gc only where something is freed
local body = model.body { diameter = 0.2, mass = 1, inertia = { Ixx = 1, Iyy = 1, Izz = 1 } }
local plain = { body, d, air.tunnel {}, fo.noise, fo.noise.balance }
for _, v in ipairs(plain) do
  local mt = getmetatable(v)
  check.ok(type(mt.__tostring) == "function", mt.__name .. " has __tostring")
  check.eq(mt.__gc, nil, mt.__name .. " owns nothing to free: no __gc")
  check.eq(mt.__close, nil, mt.__name .. ": no __close either")
end
local owning = { ds, fo, aero, sid.method.regression("Cm ~ alpha"), report.new {}, plot.histogram({ 1, 2, 3 }) }
for _, v in ipairs(owning) do
  local mt = getmetatable(v)
  check.ok(type(mt.__tostring) == "function", mt.__name .. " has __tostring")
  check.ok(type(mt.__gc) == "function" and mt.__close == mt.__gc, mt.__name .. " frees through __gc = __close")
end
-- One naming scheme for the C functions behind Lua functions (docs/
-- contributing.md, "Conventions"): l_<where>_<name>, where <where> is the
-- module (sid, sid_method, facility, plot, ...) or the class (dataset,
-- figure, noise_set, ...) and <name> the Lua name without its leading
-- underscores: data.new → l_data_new, ds:slice → l_dataset_slice, __index
-- → l_dataset_index, sid.method.regression → l_sid_method_regression.
-- Every luaL_Reg row and every lua_pushcfunction + lua_setfield pair of
-- stdlib/l_*.c is read; the Lua names themselves are dsl.md's and stay.
local function escape(s) return (s:gsub("%p", "%%%0")) end
local function scheme_ok(lua_name, c_name)
  local base = lua_name:gsub("^_+", "")
  return c_name:match("^l_[%l%d][%l%d_]*_" .. escape(base) .. "$") ~= nil
end
check.ok(scheme_ok("slice", "l_dataset_slice") and scheme_ok("__index", "l_dataset_index")
  and scheme_ok("regression", "l_sid_method_regression"), "the scheme accepts its examples")
check.ok(not scheme_ok("slice", "dataset_slice") and not scheme_ok("new", "l_new")
  and not scheme_ok("regression", "sid_regression_l") and not scheme_ok("sample", "l_dist_samples"),
  "the scheme refuses the old spellings")
local src = os.getenv("DYNSTAB_SOURCE_DIR")
if src then
  local p = io.popen('cd "' .. src .. '" && ls stdlib/l_*.c')
  local registered, wrong = 0, {}
  for path in p:lines() do
    local f = assert(io.open(src .. "/" .. path, "rb"))
    local text = f:read("a"):gsub("/%*.-%*/", "")
    f:close()
    local function seen(lua_name, c_name)
      registered = registered + 1
      if not scheme_ok(lua_name, c_name) then
        wrong[#wrong + 1] = string.format("%s: %s behind Lua's %s", path, c_name, lua_name)
      end
    end
    for lua_name, c_name in text:gmatch('{%s*"([%w_]+)"%s*,%s*([%a_][%w_]*)%s*}') do
      if c_name ~= "NULL" then seen(lua_name, c_name) end
    end
    for c_name, lua_name in text:gmatch('lua_pushcfunction%(L,%s*([%w_]+)%);[^\n]*\n%s*lua_setfield%(L,%s*%-2,%s*"([%w_]+)"%)') do
      seen(lua_name, c_name)
    end
  end
  p:close()
  -- userdata before the resource: the objects that own an engine's
  -- product are pushed empty and the product made into their slot
  -- (dsl_new_dataset, dsl_new_estimate, dsl_new_method,
  -- dsl_new_campaign_result); the old "wrap a resource made before"
  -- helpers must not come back
  local q = io.popen('cd "' .. src .. '" && grep -nE "dsl_push_(dataset|estimate|method|design|facility|campaign_result) *\\(" stdlib/*.c stdlib/*.h tests/c/*.c')
  local back = q:read("a")
  q:close()
  check.eq(back, "", "no binding wraps a resource made before its object")
  check.ok(registered > 150, "the bindings' registrations are read (" .. registered .. ")")
  check.ok(#wrong == 0, "every C function behind a Lua function is l_<where>_<name>:\n  " .. table.concat(wrong, "\n  "))
end
check.done()
