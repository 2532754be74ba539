#!/usr/bin/env bash
# test_campaign_progress.sh — the progress bar: drawn on stderr when it is
# a terminal (a pseudo-terminal from script(1)), with done/total, runs per
# second and the failure count; absent when stderr is a file.
set -euo pipefail
fail() { echo "FAIL: $*" >&2; exit 1; }
script_fo="$DYNSTAB_SOURCE_DIR/tests/sh/campaign_fo.lua"
if ! command -v script >/dev/null; then echo "skipped: no script(1)"; exit 77; fi   # ctest: skipped
script -qc "\"$DYNSTAB\" \"$script_fo\" 60 2 - > /dev/null" /dev/null > tty.txt
grep -q "campaign \[" tty.txt || fail "no progress bar on a terminal: $(head -c 300 tty.txt)"
grep -q "60/60 " tty.txt || fail "the bar does not reach 60/60"
grep -q "runs/s" tty.txt || fail "no rate"
"$DYNSTAB" "$script_fo" 60 2 - > /dev/null 2> file.txt
grep -q "campaign \[" file.txt && fail "progress bar written to a file"
grep -q "rank 0: computed 60" file.txt || fail "the script did not run: $(cat file.txt)"
rm -f tty.txt file.txt
echo "ok"
