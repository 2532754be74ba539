-- test_facility_docs.lua — the field tables of docs/reference are the
-- facilities' declarations: every declared technique has a generated block
-- ("<!-- fields: NAME -->" … "<!-- end fields -->") in a reference file,
-- the block equals facility.field_table(NAME) (so a field added, renamed or
-- re-ranged without regenerating the docs fails here), and help() shows the
-- table. Also the table generator itself on a known declaration.
local check = require("check")

local REGEN = "build/dynstab tools/facility_docs.lua docs/reference/facility.md"

-- The reference text: the source file when the tests know the source tree
-- (what a contributor edits), else the copy compiled into the binary.
local function reference(name)
  local src = os.getenv("DYNSTAB_SOURCE_DIR")
  if src then
    local f = io.open(src .. "/docs/reference/" .. name .. ".md", "rb")
    if f then
      local t = f:read("a")
      f:close()
      return t
    end
  end
  return dynstab.reference(name)
end

local blocks = {}
for _, doc in ipairs(dynstab.reference()) do
  local text = reference(doc)
  for name, body in text:gmatch("<!%-%- fields: ([%w_]+) %-%->\n(.-)<!%-%- end fields %-%->") do
    check.ok(blocks[name] == nil, "one field table for " .. name)
    blocks[name] = { doc = doc, body = body }
  end
end

local names = facility.list()
check.ok(#names >= 2, "facility.list() names the declared techniques")
for _, name in ipairs(names) do
  local b = blocks[name]
  check.ok(b ~= nil, string.format("docs/reference has a field table for %s (add <!-- fields: %s --> and run %s)",
    name, name, REGEN))
  if b then
    local want = facility.field_table(name)
    if b.body ~= want then
      io.stderr:write(string.format("docs/reference/%s.md, table of %s, expected:\n%s\n", b.doc, name, want))
    end
    check.ok(b.body == want, string.format("docs/reference/%s.md: the %s field table matches its declaration (else run %s)",
      b.doc, name, REGEN))
  end
end

-- The generator on tdt_fo's declaration: one row per field, in order,
-- default, range and vary from the declaration.
local decl = facility.declaration("tdt_fo")
local fo_table = facility.field_table(facility.tdt_fo)
local rows = 0
for _ in fo_table:gmatch("\n| `") do rows = rows + 1 end
check.eq(rows, #decl + 1, "a row per field, and one for noise")
check.eq(#decl, #facility.tdt_fo {}:fields(), "declaration = :fields()")
check.ok(fo_table:find("| `frequency` | Hz | 2 | > 0 | yes | drive frequency |", 1, true), "frequency row")
check.ok(fo_table:find("| `mean_alpha` | deg | 4 | (-90, 90) | yes |", 1, true), "a two-sided open range, in deg")
check.ok(fo_table:find("| `oversample` | – | 2 | [1, 64], whole | yes |", 1, true), "an integer range")
check.ok(fo_table:find('| `mode` | – | "motion" | "motion", "torque" | no |', 1, true), "an option")
check.ok(fo_table:find("| `filter_cutoff` | Hz | auto | > 0 | yes |", 1, true), "an auto field")
local by = {}
for _, d in ipairs(decl) do by[d.name] = d end
check.eq(by.frequency.unit, "Hz")
check.near(by.mean_alpha.default, 4 * deg, 0, 0, "default in SI")
check.near(by.mean_alpha.max, 90 * deg, 0, 0, "max in SI")
check.eq(by.filter_cutoff.default, nil, "auto default is nil")
check.ok(by.filter_cutoff.auto and by.velocity.vary and not by.mode.vary, "flags")
check.eq(by.gas.options[2], "r134a")
check.eq(facility.declaration("facility.tdt_fto")[1].name, "axis", "by dotted name")
check.raises(function() facility.declaration("tdt_foo") end, "no facility 'tdt_foo' is declared")
check.raises(function() facility.field_table(42) end, "must name a facility")

-- help() shows the live table, by constructor, name and object
local function printed(x)
  local out = {}
  local real = io.stdout
  io.stdout = setmetatable({}, { __index = {
    write = function(self, ...) for _, s in ipairs({ ... }) do out[#out + 1] = tostring(s) end return self end,
    flush = function(self) return self end } })
  local ok, err = pcall(help, x)
  io.stdout = real
  assert(ok, err)
  return table.concat(out)
end
for _, x in ipairs { facility.tdt_fo, "facility.tdt_fo", facility.tdt_fo {} } do
  local t = printed(x)
  check.ok(t:find("| `settle_cycles` | – | 2 | ≥ 0 | yes |", 1, true), "help shows the declared fields")
  check.ok(not t:find("<!-- fields", 1, true), "help hides the markers")
end
check.ok(printed(facility.tdt_fto):find("| `stops.high` | deg | 25 | any | yes |", 1, true), "help(facility.tdt_fto)")
check.done()
