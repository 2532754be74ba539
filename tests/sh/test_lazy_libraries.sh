#!/usr/bin/env bash
# test_lazy_libraries.sh — the heavy numerical libraries are opened on first
# use, not at start-up (facilities/core/lazy_library.h, stdlib/mpi_transport.h):
#  - dynstab's executable does not link Ipopt, LAPACK/BLAS/OpenBLAS or MPI;
#  - a plain start does not load them (the loader's own list of objects);
#  - the first regression loads LAPACKE and gives the right answer;
#  - a missing library is one clear error, exit 1, no crash, for LAPACKE (a
#    regression, and the MSBS's coil allocation in the facilities layer) and for Ipopt (DYNSTAB_*_LIBRARY pointing at a file that does not exist);
#  - the VST's least-squares pose needs no LAPACK (its 6×6 Cholesky is
#    written out, small_linalg.h): a run works with LAPACKE missing;
#  - the BLAS runs on the calling thread: after a regression and an
#    output-error fit the process still has one thread (OpenBLAS's worker
#    pool would add one per core and, left spinning, count as dynstab's CPU),
#    unless the user set OPENBLAS_NUM_THREADS (interp/main.c).
set -euo pipefail
bin="$DYNSTAB_BINARY_DIR/dynstab"
fail() { echo "FAIL: $*" >&2; exit 1; }

needed=$(readelf -d "$bin" | awk '/NEEDED/ {print $5}' | tr -d '[]')
echo "NEEDED: $(echo $needed)"
for lib in ipopt lapack blas openblas mpi gfortran mumps; do
  if echo "$needed" | grep -qi "$lib"; then fail "dynstab links $lib at start-up"; fi
done

# the objects the dynamic loader maps for an empty chunk
loaded=$(LD_DEBUG=files "$bin" -e '' 2>&1 | awk '/file=/ {print $2}' | sed 's/^file=//' | sort -u)
echo "loaded by -e '': $(echo $loaded)"
for lib in ipopt lapack openblas libmpi; do
  if echo "$loaded" | grep -qi "$lib"; then fail "an empty chunk loaded $lib"; fi
done

# a regression opens LAPACKE on demand: y = 1 + 2x exactly
out=$(LD_DEBUG=files "$bin" -e '
  local d = data.new{ t = {0, 1, 2, 3, 4}, x = {0, 1, 2, 3, 4}, y = {1, 3, 5, 7, 9} }
  local f = sid.regression(d, "y ~ 1 + x")
  local c = {}
  for _, p in ipairs(f:params()) do c[#c + 1] = f[p].value end
  print(string.format("coef %.12f %.12f", c[1], c[2]))' 2>loader.txt)
echo "$out"
[ "$out" = "coef 1.000000000000 2.000000000000" ] || fail "regression through the lazily loaded LAPACKE: $out"
grep -q "liblapacke" loader.txt || fail "the regression did not load liblapacke"

# a missing library: one clear message naming it and the variable, exit 1
expect_missing() {   # variable what chunk
  set +e
  env "$1=/nonexistent/lib$2.so" "$bin" -e "$3" >out.txt 2>err.txt
  local rc=$?
  set -e
  echo "$1 missing: exit $rc; stderr: $(head -c 600 err.txt)"
  [ $rc -eq 1 ] || fail "$2 missing: exit $rc (want 1)"
  grep -q "cannot load $2" err.txt || fail "$2 missing: the message does not say so"
  grep -q "/nonexistent/lib$2.so" err.txt || fail "$2 missing: the message does not name the file"
  grep -q "$1" err.txt || fail "$2 missing: the message does not name $1"
  if grep -qiE "segmentation|core dumped|AddressSanitizer|runtime error" err.txt; then fail "$2 missing: crashed"; fi
}
expect_missing DYNSTAB_LAPACKE_LIBRARY LAPACKE '
  local d = data.new{ t = {0, 1, 2}, x = {0, 1, 2}, y = {1, 3, 5} }
  print(sid.regression(d, "y ~ 1 + x"))'
# the VST's bundle adjustment (pose = "least_squares") factors its 6×6
# normal matrix by hand (ds_la_cholesky_small): no LAPACKE needed
out=$(DYNSTAB_LAPACKE_LIBRARY=/nonexistent/libLAPACKE.so "$bin" -e '
  local capsule = model.body { diameter = 8*inch, mass = 0.953*kg, inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 } }
  local vst = facility.vst { duration = 0.2*sec, sample_rate = 50*Hz, pose = "least_squares" }
  local ds = vst:run { body = capsule, aero = aero.linear { CA = 1, CNa = -0.1, Cma = -0.17, Cmq = -0.025 }, seed = 1 }
  print("vst samples " .. #ds .. " " .. ds.meta.pose)' 2>err.txt) || fail "VST least-squares pose with LAPACKE missing: $(head -c 600 err.txt)"
echo "$out"
[ "$out" = "vst samples 11 least_squares" ] || fail "VST least-squares pose with LAPACKE missing: $out"
# the facilities factor through LAPACKE too: the MSBS's coil allocation
# (facilities/msbs/controller.c), with the cameras' pose by the paper's
# method
expect_missing DYNSTAB_LAPACKE_LIBRARY LAPACKE '
  local capsule = model.body { diameter = 2*inch, mass = 0.1*kg, inertia = { Ixx = 2.5e-5, Iyy = 2e-5, Izz = 2e-5 } }
  local ms = facility.msbs { velocity = 20*mps, duration = 0.1*sec, camera = { pose = "paper" } }
  print(ms:run { body = capsule, aero = aero.linear { CA = 1.05, Cnb = 0.1 }, seed = 1 })'
grep -q "coil allocation" err.txt || fail "MSBS with LAPACKE missing: the message does not name the coil allocation"
# a damped decay fitted by output error (the Ipopt path)
expect_missing DYNSTAB_IPOPT_LIBRARY Ipopt '
  local t, a = {}, {}
  for i = 1, 200 do t[i] = (i - 1) / 100; a[i] = 0.2 * math.exp(-0.3 * t[i]) * math.cos(9 * t[i]) end
  local ds = data.new{ t = t, alpha = a, units = { t = "s", alpha = "rad" },
    meta = { facility = "pitch", velocity = 60, qbar = 2160, diameter = 0.2032, area = 0.0324, pivot_inertia = 2.2e-3 } }
  print(sid.output_error(ds, { estimate = { "Cma", "Cmq" }, start = { Cma = -0.2, Cmq = 0 }, fix = { Cm0 = 0 } }))'
# the BLAS on the calling thread (Linux: /proc/<pid>/task lists the threads)
if [ -d /proc/self/task ]; then
  threads_chunk='
    local t, a = {}, {}
    for i = 1, 200 do t[i] = (i - 1) / 100; a[i] = 0.2 * math.exp(-0.3 * t[i]) * math.cos(9 * t[i]) end
    local ds = data.new{ t = t, alpha = a, units = { t = "s", alpha = "rad" },
      meta = { facility = "pitch", velocity = 60, qbar = 2160, diameter = 0.2032, area = 0.0324, pivot_inertia = 2.2e-3 } }
    local fit = sid.output_error(ds, { estimate = { "Cma", "Cmq" }, start = { Cma = -0.2, Cmq = 0 }, fix = { Cm0 = 0 } })
    local d = data.new{ t = {0, 1, 2, 3, 4}, x = {0, 1, 2, 3, 4}, y = {1, 3, 5, 7, 9} }
    sid.regression(d, "y ~ 1 + x")
    local pid = io.open("/proc/self/stat"):read("l"):match("^(%d+)")
    local n = 0
    for _ in io.popen("ls /proc/" .. pid .. "/task"):lines() do n = n + 1 end
    print("threads " .. n)'
  got=$(env -u OPENBLAS_NUM_THREADS "$bin" -e "$threads_chunk")
  echo "after output error and a regression: $got"
  [ "$got" = "threads 1" ] || fail "the BLAS left worker threads: $got (want threads 1)"
  if [ "$(nproc)" -gt 1 ]; then
    got=$(OPENBLAS_NUM_THREADS=2 "$bin" -e "$threads_chunk")
    echo "with OPENBLAS_NUM_THREADS=2: $got"
    [ "$got" != "threads 1" ] || fail "OPENBLAS_NUM_THREADS=2 given by the user was not kept: $got"
  fi
fi
echo "ok"
