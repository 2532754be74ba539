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
--   C. a string literal starting with a declared key prefix ("truth.%s"),
--      except an entry of NOT_A_PREFIX (an option path that looks alike);
--   D. a metadata call whose key is computed (not DS_KEY_* nor a literal)
--      and cannot be traced to a declared key. The key expression must be
--        - an element of an array initialised in the same file, whose
--          entries are DS_KEY_* or literals that are no declared key at all
--          (other files' spellings: "dynamic_pressure", "cbar") — this is
--          where a plain-word key (mass, qbar) would hide, so here every
--          declared key counts, plain words included;
--        - a buffer filled by snprintf from a DS_KEY_*_PREFIX;
--        - a parameter of the function around the call: the function is then
--          a key helper, and its calls in the file are checked the same way
--          (rules A and D at that argument);
--        - or an entry of PASSTHROUGH (keys copied from another record, a
--          file or the user's table), with its reason.
--      A helper is followed within its file (a static function); a helper
--      exported to other files would need its callers listed here — there
--      is none (record_keys.c's ds_record_* are the metadata calls above).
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

-- Rule D's list: keys that come from data, not from the code.
local PASSTHROUGH = {
  ["facilities/core/dataset.c"] = { ["m->key"] = "ds_dataset_copy_meta: every key of the source record" },
  ["facilities/core/dataset_csv.c"] = { key = "data.load: the keys of the file's metadata lines" },
  ["stdlib/l_data.c"] = { key = "data.new{ meta = }: the user's own keys", k = "ds:set_meta(key, value): the user's key" },
  ["sid/core/estimate.c"] = { ["renamed[k].truth_key"] = "the renamed parameters' table: DS_KEY_TRUTH_* constants" },
}

-- Rule C's exceptions: file → literal → why it is not a key.
local NOT_A_PREFIX = {
  ["stdlib/l_sid.c"] = { ["cutoff.%s"] = "the option path cutoff.<channel> of sid.free_flight's opts table" },
}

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

-- The arguments of the call whose "(" ends at `open` (code is lexed: no
-- commas inside strings or comments): { text, pos } each, trimmed.
local function call_args(code, open)
  local args, depth, j, start = {}, 0, open + 1, open + 1
  while j <= #code do
    local c = code:sub(j, j)
    if c == "(" or c == "{" or c == "[" then depth = depth + 1
    elseif c == ")" or c == "}" or c == "]" then
      if depth == 0 then break end
      depth = depth - 1
    elseif c == "," and depth == 0 then
      args[#args + 1] = { start = start, stop = j - 1 }
      start = j + 1
    end
    j = j + 1
  end
  args[#args + 1] = { start = start, stop = j - 1 }
  for _, a in ipairs(args) do
    local raw = code:sub(a.start, a.stop)
    local lead = raw:find("%S") or 1
    a.text = raw:match("^%s*(.-)%s*$")
    a.pos = a.start + lead - 1
  end
  return args
end

-- The function definition around pos: its name and parameter names (in order).
local function enclosing_function(code, pos)
  local best
  -- a definition starts a line (the first line too: "\n" is put before it)
  for s, name, open in ("\n" .. code):gmatch("()\n[%a_][%w_ %*]-[%s%*]([%a_][%w_]*)%s*()%(") do
    if s - 1 >= pos then break end
    best = { name = name, open = open - 1 }
  end
  if not best then return nil end
  local params = {}
  for _, a in ipairs(call_args(code, best.open)) do
    params[#params + 1] = a.text:match("([%a_][%w_]*)%s*[%[%]%d]*$")
  end
  return best.name, params
end

-- The text of the initialiser of array `name` in the file (code lexed),
-- and its span; nil when the file does not initialise one.
local function array_init(code, name)
  local s, e = code:find("[%s%*]" .. name .. "%s*%[[^%]]*%]%s*=%s*{")
  if not s then return nil end
  local depth, j = 0, e
  while j <= #code do
    local c = code:sub(j, j)
    if c == "{" then depth = depth + 1 elseif c == "}" then depth = depth - 1; if depth == 0 then break end end
    j = j + 1
  end
  return code:sub(e + 1, j - 1), e + 1, j - 1
end

-- Rule D for one file: the problems found (strings).
local function computed_keys(path, code, lits, keys)
  local problems, checked_arrays = {}, {}
  local calls = {}
  for _, fn in ipairs(META_CALLS) do calls[#calls + 1] = { fn = fn, arg = 2 } end
  local helpers_seen = {}
  local i = 1
  while i <= #calls do
    local call = calls[i]
    i = i + 1
    local from = 1
    while true do
      local s, e = code:find(call.fn .. "%s*%(", from)
      if not s then break end
      from = e + 1
      local before = s > 1 and code:sub(s - 1, s - 1) or " "
      local args = not before:match("[%w_]") and call_args(code, e) or {}
      local a = args[call.arg]
      -- a definition or prototype (its arguments have types), not a call
      local is_decl = a and (a.text:match("^const%s") or a.text:match("^char[%s%*]") or a.text:match("[%w_]+%s*%*%s*[%w_]+$"))
      if a and not is_decl and a.text ~= "" then
        local where = string.format("%s:%d: %s", path, line_of(code, a.pos), call.fn)
        local t = a.text
        local arr = t:match("^([%a_][%w_]*)%s*%[[^%]]*%]$")
        local ident = t:match("^([%a_][%w_]*)$")
        if t:match("^DS_KEY_[%w_]+$") or t:sub(1, 1) == '"' then
          -- a declared key, or rule A's case (reported there for the meta calls)
          if t:sub(1, 1) == '"' and call.helper then
            problems[#problems + 1] = where .. " with a literal key (a key helper)"
          end
        elseif PASSTHROUGH[path] and PASSTHROUGH[path][t] then
          -- keys from data
        elseif (arr or ident) and array_init(code, arr or ident) then
          arr = arr or ident   -- an element, or the whole array handed to a helper
          if not checked_arrays[arr] then
            checked_arrays[arr] = true
            local body, b0, b1 = array_init(code, arr)
            for entry in (body .. ","):gmatch("([^,]*),") do
              local x = entry:match("^%s*(.-)%s*$")
              if x ~= "" and x ~= "NULL" and not x:match("^DS_KEY_[%w_]+$") and x:sub(1, 1) ~= '"' then
                problems[#problems + 1] = string.format("%s: array %s holds %s, neither DS_KEY_* nor a literal", where, arr, x)
              end
            end
            for _, l in ipairs(lits) do
              if l.at >= b0 and l.at <= b1 and keys[l.text] then
                problems[#problems + 1] = string.format('%s:%d: "%s" in key array %s is %s (record_keys.h)', path,
                  l.line, l.text, arr, keys[l.text])
              end
            end
          end
        else
          local fname, params = enclosing_function(code, a.pos)
          local name = ident or arr
          local k
          for idx, pn in ipairs(params or {}) do if pn == name then k = idx end end
          if k and fname then
            if not helpers_seen[fname] then
              helpers_seen[fname] = true
              calls[#calls + 1] = { fn = fname, arg = k, helper = true }
            end
          elseif ident and code:find("snprintf%s*%(%s*" .. ident .. "%s*,%s*sizeof%s*%(?%s*" .. ident .. "%s*%)?%s*,%s*DS_KEY_[%w_]*_PREFIX") then
            -- built from a declared prefix
          else
            problems[#problems + 1] = where .. ": the key '" .. t .. "' is computed and cannot be traced to record_keys.h"
          end
        end
      end
    end
  end
  return problems, helpers_seen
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
  -- rule D on a sample: a helper's literal, a key array with a plain-word
  -- key, a prefix buffer, an untraceable key
  local dcode, dlits = lex([[
static int get(const ds_dataset *ds, const char *key, double *v) { return ds_dataset_get_number(ds, key, v); }
static const char *const alts[] = { DS_KEY_QBAR, "dynamic_pressure", "mass", NULL };
void f(ds_dataset *ds) {
  get(ds, "velocity", &v); get(ds, DS_KEY_MASS, &v); ds_dataset_get_number(ds, alts[i], &v);
  char key[8]; snprintf(key, sizeof key, DS_KEY_TRUTH_PREFIX "%s", n); ds_record_number(&rec, key, 1);
  ds_dataset_get_number(ds, other, &v);
}]])
  local dprob, dhelpers = computed_keys("sample.c", dcode, dlits, keys)
  check.ok(dhelpers.get, "scanner D: the helper is found")
  check.eq(#dprob, 3, "scanner D: three problems in the sample: " .. table.concat(dprob, " | "))
  local joined = table.concat(dprob, "\n")
  check.ok(joined:find("sample.c:4: get with a literal key", 1, true), "scanner D: the helper's literal")
  check.ok(joined:find('"mass" in key array alts is DS_KEY_MASS', 1, true), "scanner D: the plain word in a key array")
  check.ok(joined:find("the key 'other' is computed", 1, true), "scanner D: the untraceable key")
  local has_truth = false
  for _, p in ipairs(prefixes) do has_truth = has_truth or p == "truth." end
  check.ok(has_truth, "the truth prefix is declared")
end

local p = io.popen('cd "' .. src .. '" && find facilities sid stdlib interp bench -name "*.[ch]" | sort')
local files = {}
for f in p:lines() do files[#files + 1] = f end
p:close()
check.ok(#files > 100, "the sources are found (" .. #files .. " files)")

local bad_calls, bad_literals, bad_prefixes, bad_computed, scanned = {}, {}, {}, {}, 0
local helpers = {}
for _, path in ipairs(files) do
  if not path:match("record_keys%.[ch]$") then
    scanned = scanned + 1
    local text = slurp(src .. "/" .. path)
    local code, lits = lex(text)
    for _, hit in ipairs(literal_key_calls(code)) do
      bad_calls[#bad_calls + 1] = string.format("%s:%d: %s with a literal key", path, line_of(code, hit.pos), hit.fn)
    end
    if path:match("%.c$") then
      local probs, hs = computed_keys(path, code, lits, keys)
      for _, pr in ipairs(probs) do bad_computed[#bad_computed + 1] = pr end
      for h in pairs(hs) do helpers[#helpers + 1] = path .. ":" .. h end
    end
    local engine = path:match("^facilities/") or path:match("^sid/")
    for _, l in ipairs(lits) do
      for _, pre in ipairs(prefixes) do
        if #l.text > #pre and l.text:sub(1, #pre) == pre and not (NOT_A_PREFIX[path] and NOT_A_PREFIX[path][l.text]) then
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
check.ok(#bad_computed == 0, "every computed key traced to record_keys.h:\n  " .. table.concat(bad_computed, "\n  "))
table.sort(helpers)
print("key helpers (their calls checked like the metadata calls): " .. table.concat(helpers, ", "))
check.ok(#helpers >= 5, "the key helpers are found (" .. #helpers .. ")")
print(string.format("%d declared keys, %d prefixes; %d files scanned", nkeys, #prefixes, scanned))
check.done()
