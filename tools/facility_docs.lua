-- facility_docs.lua — writes the field tables of docs/reference from the
-- facilities' declarations (facility.field_table): every block between
-- "<!-- fields: NAME -->" and "<!-- end fields -->" is replaced by the
-- table generated from facility NAME. The file is replaced atomically
-- (temp file + rename), and only when something changed.
--
--   build/dynstab tools/facility_docs.lua docs/reference/facility.md [more.md ...]
--
-- tests/lua/test_facility_docs.lua fails when a block and its declaration
-- differ, and names this command.

if not arg or #arg == 0 then
  io.stderr:write("usage: dynstab tools/facility_docs.lua FILE.md [FILE.md ...]\n")
  os.exit(2)
end

local function regenerate(text, path)
  local out, pos, blocks = {}, 1, 0
  while true do
    local s, e, name = text:find("<!%-%- fields: ([%w_]+) %-%->\n", pos)
    if not s then break end
    local es, ee = text:find("<!%-%- end fields %-%->", e + 1)
    if not es then error(string.format("%s: block 'fields: %s' has no '<!-- end fields -->'", path, name), 0) end
    out[#out + 1] = text:sub(pos, e)
    out[#out + 1] = facility.field_table(name)
    out[#out + 1] = "<!-- end fields -->"
    pos = ee + 1
    blocks = blocks + 1
  end
  out[#out + 1] = text:sub(pos)
  return table.concat(out), blocks
end

for _, path in ipairs(arg) do
  local f = assert(io.open(path, "rb"))
  local text = f:read("a")
  f:close()
  local new, blocks = regenerate(text, path)
  if new ~= text then
    local tmp = path .. ".tmp"
    local w = assert(io.open(tmp, "wb"))
    assert(w:write(new))
    assert(w:close())
    assert(os.rename(tmp, path))
    print(string.format("%s: %d field table(s) regenerated", path, blocks))
  else
    print(string.format("%s: %d field table(s) up to date", path, blocks))
  end
end
