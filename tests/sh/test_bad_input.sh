#!/usr/bin/env bash
# test_bad_input.sh — the bad-input corpus: malformed scripts and argument
# lists fed to the dynstab binary. Each must give one clear message on
# stderr ("dynstab: file:line: ..."; a traceback after a runtime error) and
# the documented exit status (0 success, 1 script error, 2 bad command line
# or unreadable script), never a crash (a status of 128 or more is a signal)
# and never a sanitizer report.
#
# Runs against $DYNSTAB, and also against $DYNSTAB_SANITIZED when that names
# an ASan/UBSan build of the binary (tools/sanitize.sh, tools/test.sh).
set -u
: "${DYNSTAB:?DYNSTAB must name the dynstab binary}"
source_dir=${DYNSTAB_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}

work=$(pwd)/bad-input
rm -rf "$work"
mkdir -p "$work/lib" "$work/other"
cd "$work"

# Sanitizer findings must not pass for a script error (ASan's default exit
# status is 1): give them statuses of their own, and fail on their reports.
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}exitcode=97:detect_leaks=1"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:+$UBSAN_OPTIONS:}halt_on_error=1:exitcode=98:print_stacktrace=1"
export HOME=$work DYNSTAB_HISTORY=$work/history

# ---------------------------------------------------------------- corpus
printf 'x = = 1\n' > syntax.lua
printf 'local function f(\n  print(1)\n' > unfinished.lua
cat > runtime.lua <<'EOF'
local function inner(v)
  local q = nil
  return q.field + v
end
local function outer() return inner(1) + 1 end
print(outer())
EOF
printf 'local function f()\n  error("boom")\nend\nf()\n' > raise.lua
printf 'error({ code = 2 })\n' > table_error.lua
printf 'error(setmetatable({}, { __tostring = function() return "custom error text" end }))\n' > tostring_error.lua
printf 'error(setmetatable({}, { __tostring = function() error("nested") end }))\n' > bad_tostring_error.lua
printf 'error(nil)\n' > nil_error.lua
printf 'error(true)\n' > bool_error.lua
printf 'local function f(n) return 1 + f(n + 1) end\nf(1)\n' > recursion.lua
printf 'local t = setmetatable({}, { __index = function(t, k) return t[k] end })\nreturn t.x\n' > c_recursion.lua
printf 'local s = string.rep("x", 1 << 40)\n' > huge.lua
printf -- '-- caf\xe9 au lait\nprint(1)\n' > latin1.lua
printf 'print("ok")\n-- \xe2\x82 truncated sequence\n' > truncated_utf8.lua
printf '\xef\xbb\xbfprint("bom")\nerror("after bom")\n' > bom.lua
printf '#!/usr/bin/env dynstab\nprint("shebang")\nerror("line three")\n' > shebang.lua
: > empty.lua
printf 'setmetatable({}, { __gc = function() error("in gc") end })\nprint("gc script done")\n' > gc_error.lua
printf 'x = 21\n' > set_x.lua
cat > lib/helper_ok.lua <<'EOF'
return { value = 42 }
EOF
cat > lib/helper_bad.lua <<'EOF'
local M = {}
local broken = nil + 1
return M
EOF
cat > lib/uses_ok.lua <<'EOF'
local h = require("helper_ok")
print("value", h.value, "nargs", #arg, "arg1", arg[1], "arg2", arg[2], "script", arg[0])
EOF
printf 'local h = require("helper_bad")\n' > lib/uses_bad.lua
printf 'local h = require("no_such_module_anywhere")\n' > lib/uses_missing.lua

# binary inputs: a precompiled chunk written by dynstab itself, and
# pseudo-random bytes (fixed seed: the same corpus every run), once with NUL
# bytes and once without
"$DYNSTAB" -e 'local f = assert(io.open("chunk.luac", "wb")); f:write(string.dump(load("print(1)"))); f:close()
math.randomseed(7)
local t, u = {}, {}
for i = 1, 4096 do t[i] = string.char(math.random(0, 255)); u[i] = string.char(math.random(128, 255)) end
local g = assert(io.open("random.bin", "wb")); g:write(table.concat(t)); g:close()
local h = assert(io.open("random_high.bin", "wb")); h:write(table.concat(u)); h:close()' ||
  { echo "could not write the binary corpus"; exit 1; }

# ---------------------------------------------------------------- checks
pass=0
fail=0
out=$work/out.txt
err=$work/err.txt

failed() {
  fail=$((fail + 1))
  echo "FAIL [$bin_label] $name: $*"
  echo "    stdout: $(head -c 600 "$out")"
  echo "    stderr: $(head -c 1200 "$err")"
}

# run NAME STATUS [--stdin TEXT] -- ARGS...; then checks on $out and $err
run() {
  name=$1 want=$2
  shift 2
  local input=""
  if [ "${1:-}" = "--stdin" ]; then input=$2; shift 2; fi
  [ "${1:-}" = "--" ] && shift
  printf '%s' "$input" | timeout 60 "$BIN" "$@" >"$out" 2>"$err"
  status=$?
  local ok=1
  if [ "$status" -ge 124 ]; then
    failed "crashed, hung or was killed (status $status)"
    ok=0
  elif [ "$status" -ne "$want" ]; then
    failed "exit status $status, want $want"
    ok=0
  fi
  if grep -qE 'Sanitizer|runtime error:|LeakSanitizer' "$err"; then
    failed "sanitizer report"
    ok=0
  fi
  if [ "$want" -ne 0 ]; then
    # one clear message: the first line says what went wrong, and it is
    # the only "dynstab:" line (the rest is a traceback)
    if ! head -n 1 "$err" | grep -q '^dynstab: .'; then
      failed "stderr does not start with one 'dynstab: ...' message"
      ok=0
    elif [ "$(grep -c '^dynstab:' "$err")" -ne 1 ]; then
      failed "more than one message"
      ok=0
    fi
  fi
  [ "$ok" -eq 1 ] && pass=$((pass + 1))
  return 0
}

err_has() { # the message or traceback contains a text
  if grep -qF -- "$1" "$err"; then pass=$((pass + 1)); else failed "stderr lacks '$1'"; fi
}
err_lacks() {
  if grep -qF -- "$1" "$err"; then failed "stderr has '$1'"; else pass=$((pass + 1)); fi
}
out_has() {
  if grep -qF -- "$1" "$out"; then pass=$((pass + 1)); else failed "stdout lacks '$1'"; fi
}
traceback() { err_has "stack traceback:"; }

corpus() {
  run "syntax error" 1 -- syntax.lua
  err_has "dynstab: syntax.lua:1: unexpected symbol near '='"
  err_lacks "stack traceback"
  run "unfinished statement" 1 -- unfinished.lua
  err_has "unfinished.lua:"
  run "runtime error" 1 -- runtime.lua
  err_has "dynstab: runtime.lua:3: attempt to index a nil value (local 'q')"
  traceback
  err_has "runtime.lua:5: in"
  run "error()" 1 -- raise.lua
  err_has "dynstab: raise.lua:2: boom"
  traceback
  err_has "raise.lua:4: in main chunk"
  run "missing script file" 2 -- missing.lua
  err_has "dynstab: cannot open missing.lua: No such file or directory"
  run "a folder given as the script" 2 -- other
  err_has "cannot read other: Is a directory"
  run "empty script name" 2 -- ""
  err_has "cannot open"
  run "unknown option" 2 -- --frobnicate
  err_has "dynstab: unknown option '--frobnicate'"
  err_has "--help"
  run "unknown short option" 2 -- -z empty.lua
  err_has "unknown option '-z'"
  run "-e without a chunk" 2 -- -e
  err_has "option '-e' needs a chunk"
  run "--report without a script" 2 -- --report
  err_has "--report needs a script"
  run "-e syntax error" 1 -- -e 'x = = 1'
  err_has "dynstab: (command line):1:"
  run "-e runtime error" 1 -- -e 'local t = nil; return t.x'
  err_has "(command line):1: attempt to index a nil value"
  traceback
  run "precompiled chunk" 1 -- chunk.luac
  err_has "chunk.luac: is a precompiled or binary file"
  run "random bytes" 1 -- random.bin
  err_has "random.bin:"
  err_has "binary file"
  run "random high bytes" 1 -- random_high.bin
  err_has "random_high.bin:1: is not UTF-8 text"
  run "Latin-1 file" 1 -- latin1.lua
  err_has "latin1.lua:1: is not UTF-8 text (byte 0xE9)"
  run "truncated UTF-8 sequence" 1 -- truncated_utf8.lua
  err_has "truncated_utf8.lua:2: is not UTF-8 text"
  run "error object: a table" 1 -- table_error.lua
  err_has "(error object is a table value: { code = 2 })"
  traceback
  run "error object: __tostring" 1 -- tostring_error.lua
  err_has "dynstab: custom error text"
  traceback
  run "error object: failing __tostring" 1 -- bad_tostring_error.lua
  err_has "whose __tostring failed"
  run "error object: nil" 1 -- nil_error.lua
  err_has "(error object is a nil value)"
  traceback
  run "error object: boolean" 1 -- bool_error.lua
  err_has "(error object is a boolean value)"
  run "stack overflow" 1 -- recursion.lua
  err_has "recursion.lua:1: stack overflow"
  traceback
  run "C stack overflow" 1 -- c_recursion.lua
  err_has "c_recursion.lua:1:"
  err_has "stack overflow"
  run "huge allocation" 1 -- huge.lua
  err_has "huge.lua:1: resulting string too large"
  run "byte-order mark" 1 -- bom.lua
  out_has "bom"
  err_has "bom.lua:2: after bom"
  run "#! line keeps line numbers" 1 -- shebang.lua
  out_has "shebang"
  err_has "shebang.lua:3: line three"
  run "empty script" 0 -- empty.lua
  run "error in __gc at exit" 0 -- gc_error.lua
  out_has "gc script done"
  run "module beside the script, and arg" 0 -- lib/uses_ok.lua a "b c"
  out_has $'value\t42\tnargs\t2\targ1\ta\targ2\tb c\tscript\tlib/uses_ok.lua'
  run "error in a module required beside the script" 1 -- lib/uses_bad.lua
  err_has "lib/helper_bad.lua:2: attempt to perform arithmetic on a nil value"
  traceback
  err_has "lib/uses_bad.lua:1: in main chunk"
  run "missing module" 1 -- lib/uses_missing.lua
  err_has "lib/uses_missing.lua:1: module 'no_such_module_anywhere' not found"
  run "script from stdin" 0 --stdin 'print("from stdin")' -- -
  out_has "from stdin"
  run "-i: run, then the REPL" 0 --stdin 'print("x is", x * 2)' -- -i set_x.lua
  out_has $'x is\t42'
  run "-e chunks then -i" 0 --stdin 'print(y + 1)' -- -e 'y = 1' -e 'y = y * 10' -i
  out_has "11"
  run "REPL on a pipe, with an error inside" 0 --stdin $'error("in repl")\nprint("still here")\n'
  err_has "stdin:1: in repl"
  out_has "still here"
  run "--help" 0 -- --help
  out_has "usage: dynstab"
  out_has "Exit status"
  run "--version" 0 -- --version
  for lib in dynstab Lua SUNDIALS Ipopt NLopt; do out_has "$lib"; done
  run "arguments after --" 0 -- -e 'print(#arg)' -- empty.lua -z
  run "-e sees arg" 0 -- -e 'print(arg[1])' empty.lua first
  out_has ""

  # Ctrl-C in script mode: "interrupted!" and status 1, not death by SIGINT
  name="SIGINT interrupts a script"
  "$BIN" -e 'io.stdout:write("started\n"); io.stdout:flush(); while true do end' >"$out" 2>"$err" &
  local pid=$! i
  for ((i = 0; i < 100; i++)); do grep -q started "$out" && break; sleep 0.1; done
  kill -INT "$pid"
  wait "$pid"
  status=$?
  if [ "$status" -eq 1 ] && grep -q "interrupted!" "$err"; then pass=$((pass + 1)); else
    failed "status $status, want 1 with 'interrupted!'"; fi
}

# ------------------------------------------------- tests/bad_input/ cases
# The file corpus (tests/bad_input/README.md): one case per <area>/<name>.lua,
# directives in its leading comments; each run in a fresh working directory,
# which must be unchanged afterwards unless the case names what it writes.
cases_dir=$source_dir/tests/bad_input

directive() { # directive NAME FILE: the values of "-- NAME: value" lines
  sed -n "s/^-- $1: //p" "$2"
}

snapshot() { # the working directory's files and their hashes
  (cd "$1" && find . -type f ! -name '.snapshot*' -exec sha256sum {} + | sort -k 2)
}

file_cases() {
  local case area dir want class text f
  for case in "$cases_dir"/*/*.lua; do
    [ -e "$case" ] || continue
    area=$(basename "$(dirname "$case")")
    case "$(basename "$case")" in setup_*|make_*|gen_*|*_spec.lua) continue ;; esac
    name="$area/$(basename "$case" .lua)"
    dir=$work/case/$area/$(basename "$case" .lua)
    rm -rf "$dir"
    mkdir -p "$dir"
    cp "$case" "$dir/"
    while IFS= read -r f; do cp "$(dirname "$case")/$f" "$dir/" ||
      { failed "input '$f' is missing"; continue 2; }; done < <(directive input "$case")
    local setup_ok=1
    local script rest
    while read -r script rest; do
      # a setup is a Lua script run by the binary under test, or a shell
      # script; words after its name are its arguments
      local runner=("$BIN")
      case "$script" in *.sh) runner=(bash) ;; esac
      local args=()
      eval "args=($rest)"   # the arguments as the shell would split them (quotes kept)
      if ! (cd "$dir" && timeout 120 "${runner[@]}" "$(dirname "$case")/$script" "${args[@]}" >"$out" 2>"$err"); then
        failed "setup '$script $rest' failed"
        setup_ok=0
      fi
    done < <(directive setup "$case")
    [ "$setup_ok" -eq 1 ] || continue
    snapshot "$dir" >"$work/before.txt"
    want=$(directive status "$case" | head -n 1)
    cd "$dir"
    run "$name" "${want:-1}" -- "$(basename "$case")"
    cd "$work"
    class=$(directive class "$case" | head -n 1)
    if [ -n "$class" ]; then
      if head -n 1 "$err" | grep -qF -- "$class: "; then pass=$((pass + 1)); else failed "first line does not name '$class'"; fi
    fi
    while IFS= read -r text; do
      if head -n 1 "$err" | grep -qF -- "$text"; then pass=$((pass + 1)); else failed "first line lacks '$text'"; fi
    done < <(directive expect "$case")
    snapshot "$dir" >"$work/after.txt"
    local allowed
    allowed=$(directive writes "$case" | head -n 1)
    if [ -z "$allowed" ] || [ "$allowed" = nothing ]; then
      if diff "$work/before.txt" "$work/after.txt" >"$work/diff.txt"; then pass=$((pass + 1)); else
        failed "the working directory changed: $(tr '\n' ' ' <"$work/diff.txt")"; fi
    else
      local extra
      extra=$(diff "$work/before.txt" "$work/after.txt" | sed -n 's/^> [0-9a-f]*  \.\///p' | grep -vxF -- "$allowed")
      if [ -z "$extra" ]; then pass=$((pass + 1)); else failed "wrote more than '$allowed': $extra"; fi
    fi
    ncases=$((ncases + 1))
  done
}

ncases=0
for BIN in "$DYNSTAB" ${DYNSTAB_SANITIZED:+"$DYNSTAB_SANITIZED"}; do
  bin_label=$(basename "$(dirname "$BIN")")/$(basename "$BIN")
  corpus
  file_cases
done
echo "tests/bad_input: $ncases case runs"
# an empty corpus would pass silently
if [ "$ncases" -lt 1 ]; then echo "FAIL: no case found in $cases_dir"; fail=$((fail + 1)); fi

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
