#!/usr/bin/env bash
# test_campaign_mpi.sh — a campaign split over MPI ranks (mpirun -n 4 and
# -n 3 on one machine, oversubscribed) gives bit-identical results to one
# process, on every rank; a store written under MPI resumes in one process;
# the same for a dynstab script on the TDT facility, printed by rank 0 only.
# Skipped (exit 77, which ctest reports as skipped) when dynstab was built
# without MPI.
set -euo pipefail
cli="$DYNSTAB_BINARY_DIR/tests/test_campaign_cli"
fail() { echo "FAIL: $*" >&2; exit 1; }
if ! grep -q "DYNSTAB_HAVE_MPI 1" "$DYNSTAB_BINARY_DIR/generated/dynstab_config.h" || ! command -v mpirun >/dev/null; then
  echo "skipped: built without MPI"
  exit 77   # ctest's SKIP_RETURN_CODE: reported as skipped, not passed
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi() { timeout 120 mpirun --allow-run-as-root --oversubscribe -n "$@"; }
store=mpi.sqlite
rm -f "$store" "$store-wal" "$store-shm"

want=$("$cli" run - 200 2 0)
echo "one process: $want"
for n in 4 3; do
  got=$(mpi "$n" "$cli" run - 200 1 0 2> ranks.txt)
  echo "$n ranks:     $got"
  [ "$(echo "$got" | cut -d' ' -f1-6)" = "$(echo "$want" | cut -d' ' -f1-6)" ] || fail "$n ranks differ from one process"
  [ "$(echo "$got" | awk '{print $12}')" = "$n" ] || fail "expected $n ranks: $got"
  # every other rank ends with the same result (broadcast from rank 0)
  d=$(echo "$want" | awk '{print $2}')
  [ "$(grep -c "rank digest $d" ranks.txt)" -eq $((n - 1)) ] || fail "a rank's result differs: $(cat ranks.txt)"
done

# the store is written by rank 0 only; one process then finds every run
mpi 4 "$cli" run "$store" 200 1 0 > /dev/null 2> ranks.txt
again=$("$cli" run "$store" 200 2 0)
[ "$(echo "$again" | awk '{print $8, $10}')" = "0 200" ] || fail "the MPI store did not hold every run: $again"
[ "$(echo "$again" | cut -d' ' -f1-6)" = "$(echo "$want" | cut -d' ' -f1-6)" ] || fail "MPI store differs"
rm -f "$store" "$store-wal" "$store-shm" ranks.txt

# A script: `mpirun -n 4 dynstab campaign.lua` prints once (rank 0) exactly
# what one process prints; the store written under MPI resumes in one process.
script="$DYNSTAB_SOURCE_DIR/tests/sh/campaign_fo.lua"
"$DYNSTAB" "$script" 120 2 - > one.txt 2> /dev/null
mpi 4 "$DYNSTAB" "$script" 120 1 fo_mpi.sqlite > four.txt 2> four_err.txt
cmp -s one.txt four.txt || fail "mpirun -n 4 dynstab printed something else than one process: $(diff one.txt four.txt | head)"
[ "$(grep -c "computed" four_err.txt)" -eq 4 ] || fail "expected a line from each of 4 ranks: $(cat four_err.txt)"
grep -q "rank 0: computed 120 resumed 0 ranks 4" four_err.txt || fail "$(cat four_err.txt)"
"$DYNSTAB" "$script" 120 2 fo_mpi.sqlite > again.txt 2> again_err.txt
cmp -s one.txt again.txt || fail "the MPI store resumed to another result"
grep -q "computed 0 resumed 120" again_err.txt || fail "$(cat again_err.txt)"
rm -f fo_mpi.sqlite fo_mpi.sqlite-wal fo_mpi.sqlite-shm one.txt four.txt four_err.txt again.txt again_err.txt
echo "ok"
