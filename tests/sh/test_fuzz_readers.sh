#!/usr/bin/env bash
# test_fuzz_readers.sh — a short, time-boxed libFuzzer run over the readers
# of untrusted files: the CSV data-set reader and the design-file reader
# (table and sidecar), built with clang under ASan and UBSan from
# tests/fuzz/fuzz_readers.c, seeded with tests/fuzz/corpus/. Any crash,
# sanitizer report or leak fails the test and leaves the input that caused
# it in the work folder (crash-*, leak-*).
#
# Skipped (exit 77) when clang or its libFuzzer runtime (Debian's clang and
# libclang-rt-14-dev) is missing. FUZZ_SECONDS sets the run length (default
# 20 s, which the tests use); the longer run of docs/testing.md is
#   FUZZ_SECONDS=1800 bash tests/sh/test_fuzz_readers.sh
set -u
src=${DYNSTAB_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
seconds=${FUZZ_SECONDS:-20}
cc=${FUZZ_CC:-clang}
command -v "$cc" >/dev/null 2>&1 || { echo "SKIP: $cc not found (apt-get install clang libclang-rt-14-dev)"; exit 77; }

work=$(pwd)/fuzz-readers
rm -rf "$work"
mkdir -p "$work/corpus"
cd "$work"
cp "$src"/tests/fuzz/corpus/* corpus/

# a libFuzzer runtime at all? (clang without libclang-rt-*-dev links nothing)
printf 'int LLVMFuzzerTestOneInput(const unsigned char *d, unsigned long n) { (void)d; (void)n; return 0; }\n' > probe.c
if ! "$cc" -fsanitize=fuzzer probe.c -o probe 2>/dev/null; then
  echo "SKIP: $cc has no libFuzzer runtime (apt-get install libclang-rt-14-dev)"
  exit 77
fi

incs=()
for d in "$src"/facilities/* "$src"/sid/* "$src/stdlib"; do [ -d "$d" ] && incs+=(-I "$d"); done
gen=$(mktemp -d)
# dataset.h and friends need no generated config; doe needs nothing else
sources=(
  "$src"/tests/fuzz/fuzz_readers.c
  "$src"/facilities/core/dataset_csv.c "$src"/facilities/core/dataset.c "$src"/facilities/core/ds_status.c
  "$src"/facilities/core/units_si.c "$src"/facilities/core/rng.c "$src"/facilities/core/atomic_file.c
  "$src"/facilities/core/text_buf.c
  "$src"/stdlib/doe_file.c "$src"/sid/doe/doe_core.c "$src"/sid/doe/doe_factorial.c
)
echo "building the fuzzer with $cc"
if ! "$cc" -g -O1 -std=c17 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -I "$gen" "${incs[@]}" \
    -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    "${sources[@]}" -lcjson -ludunits2 -lm -lpthread -o fuzz_readers 2> build.log; then
  cat build.log
  echo "FAIL: the fuzzer did not build"
  exit 1
fi
rm -rf "$gen"

export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1"
# the one leak inside a library (udunits2's lexer on a unit string with a
# syntax error) is suppressed by name; every other leak still fails
export LSAN_OPTIONS="suppressions=$src/tests/fuzz/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
echo "fuzzing the readers for $seconds s"
./fuzz_readers -max_total_time="$seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 corpus > fuzz.log 2>&1
status=$?
grep -E "^(stat::number_of_executed_units|stat::new_units_added|stat::peak_rss_mb)" fuzz.log
tail -3 fuzz.log | grep -E "Done|exec/s" || true
if [ $status -ne 0 ] || ls crash-* leak-* timeout-* oom-* >/dev/null 2>&1; then
  grep -E "ERROR|SUMMARY|runtime error" fuzz.log | head -20
  echo "FAIL: the fuzzer found an input that breaks a reader (kept in $work)"
  exit 1
fi
echo "PASS: no crash, sanitizer report or leak"
