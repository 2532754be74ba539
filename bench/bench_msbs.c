/*
** bench_msbs.c — the magnetic suspension: building the field maps (survey
** by Biot–Savart and the harmonic fit; ds_field_map_build itself, then a
** spec's ds_msbs_prepare, which after the first finds them in the
** process's cache of geometries), and one 10 s
** wind-on yaw release at the 1 kHz controller rate with default noise
** (2 RK4 steps per tick). Target: a 250-run campaign under 30 s on 2
** cores, i.e. < 0.24 s CPU per 10 s run. Prints median and minimum CPU
** times over repeats (BENCH_N, default 5).
*/
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "msbs.h"

static double cpu(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

int main(void) {
  ds_body b;
  ds_body_init(&b, "capsule 2-in", 0.0508, 0.1);
  b.inertia[0][0] = 2.5e-5, b.inertia[1][1] = 2e-5, b.inertia[2][2] = 2e-5;
  b.cg_m[0] = -0.015;
  ds_aero *a = ds_aero_linear_new();
  ds_aero_set(a, "CA", 1.05, NULL);
  ds_aero_set(a, "CYb", -0.1, NULL);
  ds_aero_set(a, "Cnb", 0.1, NULL);
  ds_aero_set(a, "Cnr", -0.1, NULL);
  int nrep = getenv("BENCH_N") ? atoi(getenv("BENCH_N")) : 5;
  if (nrep < 1) nrep = 1;
  double *tb = malloc(nrep * sizeof *tb), *tr = malloc(nrep * sizeof *tr);
  ds_error err;
  ds_msbs *f = NULL;
  double *tm = malloc(nrep * sizeof *tm);
  {
    ds_msbs_coils g;
    ds_circuit c[DS_MSBS_NCIRCUITS];
    ds_msbs_coils_default(&g);
    ds_msbs_circuits(&g, c);
    ds_field_map_spec spec = { 0.015, 7, 8 };
    for (int i = 0; i < nrep; i++) {
      ds_field_map *m = NULL;
      double t0 = cpu();
      if (ds_field_map_build(c, DS_MSBS_NCIRCUITS, &spec, &m, &err) != DS_OK) {
        fprintf(stderr, "%s\n", err.message);
        return 1;
      }
      tm[i] = cpu() - t0;
      ds_field_map_release(m);
    }
  }
  for (int i = 0; i < nrep; i++) {
    ds_facility_destroy(&f->base);
    f = ds_msbs_new();
    double t0 = cpu();
    if (ds_msbs_prepare(f, &err) != DS_OK) {
      fprintf(stderr, "%s\n", err.message);
      return 1;
    }
    tb[i] = cpu() - t0;
  }
  f->duration = 10;
  for (int i = 0; i < nrep; i++) {
    ds_run_request rq = { &b, a, 1, (uint64_t)i };
    ds_dataset *ds = NULL;
    double t0 = cpu();
    if (ds_facility_run(&f->base, &rq, &ds, &err) != DS_OK) {
      fprintf(stderr, "%s\n", err.message);
      return 1;
    }
    tr[i] = cpu() - t0;
    ds_dataset_free(ds);
  }
  double tb0 = tb[0];
  qsort(tm, nrep, sizeof *tm, cmp);
  qsort(tb, nrep, sizeof *tb, cmp);
  qsort(tr, nrep, sizeof *tr, cmp);
  printf("msbs field maps (7 circuits, 7^3 stations, degree 8), ds_field_map_build: median %.1f ms, min %.1f ms CPU\n",
         1e3 * tm[nrep / 2], 1e3 * tm[0]);
  printf("msbs spec's maps (ds_msbs_prepare: the first builds, the others find the cache): first %.1f ms, "
         "median %.3f ms CPU\n", 1e3 * tb0, 1e3 * tb[nrep / 2]);
  printf("msbs 10 s run (10,000 ticks, 2 RK4 steps each, default noise): median %.1f ms, min %.1f ms CPU; "
         "250 runs on 2 cores ≈ %.1f s (target < 30 s)\n",
         1e3 * tr[nrep / 2], 1e3 * tr[0], 250 * tr[nrep / 2] / 2);
  ds_facility_destroy(&f->base);
  ds_aero_free(a);
  free(tb);
  free(tm);
  free(tr);
  return 0;
}
