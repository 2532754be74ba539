#!/usr/bin/env bash
# test_fuzz_store.sh — a short, time-boxed libFuzzer run of the campaign
# store reader (tests/fuzz/fuzz_store.c) under ASan/UBSan, seeded with a
# real store and a text file. Any crash, leak, sanitizer report or broken
# invariant fails the test (libFuzzer writes the input as crash-*).
# Skipped (exit 77, ctest's SKIP_RETURN_CODE) when clang with libFuzzer is
# not installed. FUZZ_SECONDS sets the run's length (default 20); a longer
# run: FUZZ_SECONDS=3600 ctest -R fuzz_store (see tests/bad_input/README.md).
set -euo pipefail
: "${DYNSTAB:?run by ctest, which sets DYNSTAB}"
: "${DYNSTAB_SOURCE_DIR:?run by ctest}"
: "${DYNSTAB_BINARY_DIR:?run by ctest}"
src=$DYNSTAB_SOURCE_DIR
seconds=${FUZZ_SECONDS:-20}
work=$(pwd)/fuzz-store
rm -rf "$work"
mkdir -p "$work/seeds"
cd "$work"

if ! command -v clang >/dev/null; then echo "SKIP: clang is not installed (tools/setup-deps.sh)"; exit 77; fi
printf 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n) { (void)d; (void)n; return 0; }\n' > probe.c
if ! clang -fsanitize=fuzzer probe.c -o probe 2>/dev/null; then echo "SKIP: clang has no libFuzzer"; exit 77; fi

includes=()
for d in "$src"/facilities/* "$src"/sid/* "$src"/stdlib; do [ -d "$d" ] && includes+=("-I$d"); done
cflags=(-g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined "${includes[@]}"
        "-I$DYNSTAB_BINARY_DIR/generated" $(pkg-config --cflags libcjson 2>/dev/null || echo -I/usr/include/cjson))
# the reader and what it links to: the result type, statuses, limits, estimates, data sets
for f in tests/fuzz/fuzz_store.c stdlib/store.c stdlib/campaign_result.c facilities/core/ds_status.c \
         facilities/core/ds_limits.c sid/core/estimate.c facilities/core/dataset.c facilities/core/text_buf.c; do
  clang "${cflags[@]}" -c "$src/$f" -o "$(basename "$f" .c).o"
done
clang -fsanitize=fuzzer,address,undefined ./*.o -lsqlite3 -lcjson -lm -o fuzz_store

# seeds: a real store (the bad-input corpus's small campaign) and text
(cd seeds && "$DYNSTAB" "$src/tests/bad_input/store/make_store.lua")
printf 'not a database\n' > seeds/text
[ -s seeds/fo.sqlite ] || { echo "FAIL: the seed store was not written"; exit 1; }

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
./fuzz_store -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=30 -close_fd_mask=3 \
  -artifact_prefix="$work/" seeds > fuzz.log 2>&1 || status=$?
tail -n 3 fuzz.log
runs=$(sed -n 's/^Done \([0-9]*\) runs.*/\1/p' fuzz.log)
if [ "$status" -ne 0 ] || ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* >/dev/null 2>&1; then
  echo "FAIL: the store reader failed under the fuzzer (status $status); inputs: $(ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* 2>/dev/null | tr '\n' ' ')"
  grep -m 5 -E 'ERROR|SUMMARY|runtime error' fuzz.log || true
  exit 1
fi
[ "${runs:-0}" -gt 0 ] || { echo "FAIL: the fuzzer ran no input"; exit 1; }
echo "fuzz_store: $runs inputs in ${seconds} s, no finding"
