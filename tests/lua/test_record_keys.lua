-- test_record_keys.lua — every metadata key of a record is spelled once:
-- in facilities/core/record_keys.h. The C sources (facilities, sid, stdlib,
-- interp, bench) are scanned, comments removed, and three things fail:
--   A. a string literal as the key of a metadata call (ds_dataset_get_number,
--      _get_text, _set_number, _set_text, ds_record_number, _text, _need);
--   B. in the engines (facilities/, sid/), a string literal equal to a
--      compound declared key (one with "_" or ".": velocity_measured,
--      truth.k_m, camera_frame_rate), except where the same name is on
--      purpose something else: a facility field's declaration (.name =
--      "release_yaw", the input recorded under its own name), a channel
--      (ds_dataset_add(ds, "qbar_measured", ...)), or an entry of NOT_A_KEY
--      below with its reason. Plain words (mass, qbar, gravity) are also
--      channel, field and quantity names everywhere, so for them rule A is
--      the check: a metadata call names them through DS_KEY_*.
--   C. a string literal starting with a declared key prefix ("truth.%s").
-- The scanner itself is checked on a known text first, so a scanner that
-- finds nothing cannot pass.
local check = require("check")

local src = os.getenv("DYNSTAB_SOURCE_DIR")
if not src then
  io.stderr:write("test_record_keys: DYNSTAB_SOURCE_DIR unset (run by ctest)\n")
  os.exit(77)
end

local function slurp(path)
  local f = assert(io.open(path, "rb"))
  local t = f:read("a")
  f:close()
  return t
end

-- C text → code with comments and string contents blanked (same length,
-- newlines kept) and the list of string literals { text, pos, line }.
local function lex(text)
  local out, lits = {}, {}
  local i, n, line = 1, #text, 1
  while i <= n do
    local c = text:sub(i, i)
    local c2 = text:sub(i, i + 1)
    if c2 == "/*" then
      local j = text:find("*/", i + 2, true) or n - 1
      local seg = text:sub(i, j + 1)
      out[#out + 1] = seg:gsub("[^\n]", " ")
      for _ in seg:gmatch("\n") do line = line + 1 end
      i = j + 2
    elseif c2 == "//" then
      local j = text:find("\n", i, true) or n + 1
      out[#out + 1] = string.rep(" ", j - i)
      i = j
    elseif c == '"' or c == "'" then
      local j = i + 1
      while j <= n do
        local d = text:sub(j, j)
        if d == "\\" then j = j + 2
        elseif d == c or d == "\n" then break
        else j = j + 1 end
      end
      if c == '"' then
        lits[#lits + 1] = { text = text:sub(i + 1, j - 1), line = line, at = i }
      end
      out[#out + 1] = c .. string.rep(" ", j - i - 1) .. c
      i = j + 1
    else
      if c == "\n" then line = line + 1 end
      out[#out + 1] = c
      i = i + 1
    end
  end
  return table.concat(out), lits
end

-- The declared keys: #define DS_KEY_NAME "text" or a concatenation of
-- literals and earlier DS_KEY_ names, one a line.
local function declared_keys(header)
  local value, keys, prefixes = {}, {}, {}
  for line in header:gmatch("[^\n]+") do
    local name, body = line:match("^#define%s+(DS_KEY_[%w_]+)%s+(.-)%s*$")
    if name then
      body = body:gsub("/%*.*$", "")
      local v = ""
      for part in body:gmatch("%S+") do
        local lit = part:match('^"(.*)"$')
        if lit then v = v .. lit
        elseif value[part] then v = v .. value[part]
        else v = nil; break end
      end
      check.ok(v ~= nil, "record_keys.h: " .. name .. " is a literal or a concatenation of declared keys")
      if v then
        value[name] = v
        if name:match("_PREFIX$") then prefixes[#prefixes + 1] = v else keys[v] = name end
      end
    end
  end
  return keys, prefixes, value
end

local META_CALLS = { "ds_dataset_get_number", "ds_dataset_get_text", "ds_dataset_set_number",
                     "ds_dataset_set_text", "ds_record_number", "ds_record_text", "ds_record_need" }

-- a channel of the same name as a key (qbar_measured: the transducer's
-- record and its mean) is named in these calls
local CHANNEL_CALLS = { "ds_dataset_add", "ds_dataset_add_unset", "ds_dataset_add_copy", "ds_dataset_find",
                        "ds_dataset_values", "ds_dataset_remove" }

local function line_of(text, pos)
  local l = 1
  for _ in text:sub(1, pos):gmatch("\n") do l = l + 1 end
  return l
end

-- Rule A: the key argument (the second) of a metadata call is a literal.
local function literal_key_calls(code)
  local found = {}
  for _, fn in ipairs(META_CALLS) do
    local from = 1
    while true do
      local s, e = code:find(fn .. "%s*%(", from)
      if not s then break end
      from = e + 1
      local before = s > 1 and code:sub(s - 1, s - 1) or " "
      if not before:match("[%w_]") then
        -- skip the first argument: to the first comma at depth 0
        local depth, j = 0, e + 1
        while j <= #code do
          local c = code:sub(j, j)
          if c == "(" then depth = depth + 1
          elseif c == ")" then if depth == 0 then break end; depth = depth - 1
          elseif c == "," and depth == 0 then break end
          j = j + 1
        end
        if code:sub(j, j) == "," then
          local k = code:find("%S", j + 1)
          if k and code:sub(k, k) == '"' then found[#found + 1] = { fn = fn, pos = k } end
        end
      end
    end
  end
  return found
end

-- Words that are declared keys but also, on purpose, other things in the
-- engines; file → word → why. Anything else equal to a key fails.
local NOT_A_KEY = {
  ["sid/output_error/oe_yaw.c"] = { core_moment = "the estimated parameter of that name (its start is the key's value)" },
}

local keys, prefixes = declared_keys(slurp(src .. "/facilities/core/record_keys.h"))
local nkeys = 0
for _ in pairs(keys) do nkeys = nkeys + 1 end

-- the scanner on a known text: each rule finds what it must and only that
do
  local code, lits = lex([[
/* "velocity" in a comment */ x = ds_dataset_get_number(ds, "qbar", &v); // "mass"
y = ds_record_number(&rec, DS_KEY_MASS, f(a, "b")); snprintf(k, 8, "truth.%s", n);
{ .name = "velocity", F(velocity) }, "velocity" ]])
  local a = literal_key_calls(code)
  check.eq(#a, 1, "scanner: one literal-key call in the sample")
  check.eq(a[1] and line_of(code, a[1].pos), 1, "scanner: on line 1")
  local strs = {}
  for _, l in ipairs(lits) do strs[#strs + 1] = l.text end
  check.eq(table.concat(strs, "|"), "qbar|b|truth.%s|velocity|velocity", "scanner: literals outside comments")
  check.ok(keys.qbar == "DS_KEY_QBAR" and keys["truth.friction.viscous"] == "DS_KEY_TRUTH_FRICTION_VISCOUS",
    "declared keys parsed, concatenations resolved")
  check.ok(nkeys >= 60, "the header declares the keys (" .. nkeys .. ")")
  local has_truth = false
  for _, p in ipairs(prefixes) do has_truth = has_truth or p == "truth." end
  check.ok(has_truth, "the truth prefix is declared")
end

local p = io.popen('cd "' .. src .. '" && find facilities sid stdlib interp bench -name "*.[ch]" | sort')
local files = {}
for f in p:lines() do files[#files + 1] = f end
p:close()
check.ok(#files > 100, "the sources are found (" .. #files .. " files)")

local bad_calls, bad_literals, bad_prefixes, scanned = {}, {}, {}, 0
for _, path in ipairs(files) do
  if not path:match("record_keys%.[ch]$") then
    scanned = scanned + 1
    local text = slurp(src .. "/" .. path)
    local code, lits = lex(text)
    for _, hit in ipairs(literal_key_calls(code)) do
      bad_calls[#bad_calls + 1] = string.format("%s:%d: %s with a literal key", path, line_of(code, hit.pos), hit.fn)
    end
    local engine = path:match("^facilities/") or path:match("^sid/")
    for _, l in ipairs(lits) do
      for _, pre in ipairs(prefixes) do
        if #l.text > #pre and l.text:sub(1, #pre) == pre then
          bad_prefixes[#bad_prefixes + 1] = string.format('%s:%d: "%s" spells the prefix of %s', path, l.line, l.text, pre)
        end
      end
      if engine and keys[l.text] and l.text:find("[_.]") then
        local lstart = text:sub(1, l.at):match(".*\n()") or 1
        local before = text:sub(lstart, l.at - 1)
        local is_field = before:match("%.name%s*=%s*$")
        local is_channel = false
        for _, fn in ipairs(CHANNEL_CALLS) do
          is_channel = is_channel or before:match(fn .. "%s*%([^,]*,%s*$") ~= nil
        end
        local why = NOT_A_KEY[path] and NOT_A_KEY[path][l.text]
        if not is_field and not is_channel and not why then
          bad_literals[#bad_literals + 1] = string.format('%s:%d: "%s" is %s (record_keys.h)', path, l.line, l.text,
            keys[l.text])
        end
      end
    end
  end
end
check.ok(#bad_calls == 0, "no metadata call with a literal key:\n  " .. table.concat(bad_calls, "\n  "))
check.ok(#bad_literals == 0, "no declared key spelled in an engine:\n  " .. table.concat(bad_literals, "\n  "))
check.ok(#bad_prefixes == 0, "no key prefix spelled:\n  " .. table.concat(bad_prefixes, "\n  "))
print(string.format("%d declared keys, %d prefixes; %d files scanned", nkeys, #prefixes, scanned))
check.done()
