#!/usr/bin/env bash
# test_self_contained.sh — the tests stand on their own: the reference data
# they read is inside the repository (tests/reference/, with a README giving
# sources and terms for every folder), no test or script reaches outside the
# source tree for it, and a skipped test exits 77 (SKIP_RETURN_CODE), never 0.
set -euo pipefail
: "${DYNSTAB_SOURCE_DIR:?run by ctest}"
: "${DYNSTAB_REFERENCE_DIR:?run by ctest}"
fail() { echo "FAIL: $*" >&2; exit 1; }
src=$DYNSTAB_SOURCE_DIR
ref=$(cd "$DYNSTAB_REFERENCE_DIR" && pwd -P)
case "$ref/" in "$(cd "$src" && pwd -P)/"*) ;; *) fail "DYNSTAB_REFERENCE_DIR=$ref lies outside the source tree";; esac
[ -f "$src/tests/reference/README.md" ] || fail "tests/reference/README.md is missing"
for d in "$src"/tests/reference/*/; do
  name=$(basename "$d")
  grep -q "\`$name/\`" "$src/tests/reference/README.md" || fail "tests/reference/README.md does not describe $name/"
done
# no test or script reads the shared folder beside the repository
hits=$(grep -rln --exclude=README.md --exclude=test_self_contained.sh -e '\.\./shared' -e 'shared/reference' \
  "$src/tests" "$src/scripts" "$src/CMakeLists.txt" || true)
[ -z "$hits" ] || fail "these read ../shared: $hits"
# a skip is exit 77, never a silent pass
bad=$(grep -ln 'skip' "$src"/tests/sh/*.sh | grep -v test_self_contained | xargs grep -ln 'exit 0' || true)
for f in $bad; do
  if grep -n -A1 'skip' "$f" | grep -q 'exit 0'; then fail "$f skips with exit 0"; fi
done
echo "reference data in $ref; no test reads ../shared; skips exit 77"
