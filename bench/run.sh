#!/usr/bin/env bash
# Runs every benchmark and prints its figures: builds the tree (build/),
# runs each build/bench/bench_* executable (bench/bench_*.c, whoever added
# it) and the start-up script, then the workload table.
#
# The workload table (bench/workloads/*.lua, each a small dynstab script
# whose header names its unit, how many units it does, and its target)
# gives, per workload, the CPU time per unit and the instructions per unit
# counted by callgrind (start-up, empty.lua, subtracted), beside the
# previous figures recorded in bench/baseline.tsv and the target. Instruction
# counts are what a shared, loaded machine does not move: they are what
# --check compares.
#
# Usage: bench/run.sh [name-filter]   all benchmarks, then the workload table
#        bench/run.sh --check         workload table only; exit 1 when a
#                                     workload's instructions per unit grew
#                                     more than 20 % over the baseline
#        bench/run.sh --update        workload table, then record it as the
#                                     new baseline (commit bench/baseline.tsv)
# Figures are for people; the tests never assert on them.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
mode=all filter=
case "${1:-}" in
  --check) mode=check ;;
  --update) mode=update ;;
  *) filter=${1:-} ;;
esac
jobs=${DYNSTAB_JOBS:-2}
cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build -j"$jobs" >/dev/null
status=0
if [ "$mode" = all ]; then
  echo "dynstab benchmarks — $(build/dynstab --version | head -n 1), $(nproc) cores, $(date -u '+%Y-%m-%d %H:%M UTC')"
  if [ -z "$filter" ] || [[ startup == *"$filter"* ]]; then
    bash bench/startup.sh build/dynstab || status=1
  fi
  shopt -s nullglob
  for b in build/bench/bench_*; do
    [ -x "$b" ] && [ -f "$b" ] || continue
    name=$(basename "$b")
    [ -n "$filter" ] && [[ $name != *"$filter"* ]] && continue
    echo "== $name"
    "$b" || { echo "$name failed (status $?)"; status=1; }
  done
fi

command -v valgrind >/dev/null || { echo "workloads: valgrind not found (tools/setup-deps.sh installs it)"; exit $status; }
baseline=bench/baseline.tsv
# Instructions of one dynstab run of a script, as callgrind counts them.
instructions() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null build/dynstab "$1" 2>&1 >/dev/null |
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
header() { sed -n "s/^-- $2: //p" "$1" | head -n 1; }
prev_field() { [ -f "$baseline" ] && awk -F'\t' -v w="$1" -v c="$2" '$1 == w { print $c }' "$baseline" || true; }

empty_ir=$(instructions bench/workloads/empty.lua)
rev=$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
new_rows=()
echo "== workloads (instructions by callgrind, start-up of ${empty_ir} subtracted; previous: $baseline)"
printf '  %-13s %-26s %14s %14s %8s %10s %10s  %s\n' workload unit "instr/unit" previous change "CPU ms" previous target
for w in bench/workloads/*.lua; do
  name=$(basename "$w" .lua)
  [ "$name" = empty ] && continue
  [ -n "$filter" ] && [[ $name != *"$filter"* ]] && continue
  units=$(header "$w" units)
  cpu=$(build/dynstab "$w" | sed -n 's/^cpu_ms_per_unit //p')
  ir=$(instructions "$w")
  per=$(( (ir - empty_ir) / units ))
  prev=$(prev_field "$name" 2)
  prev_cpu=$(prev_field "$name" 3)
  change=—
  if [ -n "$prev" ] && [ "$prev" -gt 0 ]; then
    change=$(awk -v a="$per" -v b="$prev" 'BEGIN { printf "%+.1f%%", 100 * (a - b) / b }')
    if awk -v a="$per" -v b="$prev" 'BEGIN { exit !(a > 1.2 * b) }'; then
      change="$change REGRESSION"
      [ "$mode" = check ] && status=1
    fi
  fi
  printf '  %-13s %-26s %14s %14s %8s %10s %10s  %s\n' "$name" "$(header "$w" unit)" "$per" "${prev:-—}" "$change" \
    "$cpu" "${prev_cpu:-—}" "$(header "$w" target)"
  new_rows+=("$name	$per	$cpu	$rev	$(date -u +%Y-%m-%d)")
done
if [ "$mode" = update ]; then
  tmp=$(mktemp "$baseline.XXXXXX")
  { printf 'workload\tinstructions_per_unit\tcpu_ms_per_unit\tcommit\tdate\n'; printf '%s\n' "${new_rows[@]}"; } > "$tmp"
  mv "$tmp" "$baseline"
  echo "baseline written to $baseline"
fi
[ "$mode" = check ] && [ $status -ne 0 ] && echo "bench --check: a workload grew more than 20 % in instructions"
exit $status
