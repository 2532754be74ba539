/*
** bench_vst.c — the Vertical Spin Tunnel facility's cost: one 10 s run at
** the camera frame rate (100 Hz) with cameras and pose recovery, its CPU
** time split into flight (6DOF + operator + truth channels), projection
** (dots into the eight cameras) and pose (each method); then 250 runs on
** 2 threads (the simulation part of a 250-run campaign; the reduction is
** sid's and not counted), wall and CPU time. Prints its figures.
*/
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "pose.h"
#include "vst.h"

static double wall_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static ds_body body;
static ds_aero *truth;

static void setup(void) {
  ds_body_init(&body, "capsule", 8 * 0.0254, 0.45);
  body.inertia[0][0] = 0.0018;
  body.inertia[1][1] = 0.0012;
  body.inertia[2][2] = 0.0013;
  body.cg_m[0] = -0.29 * 8 * 0.0254;
  truth = ds_aero_linear_new();
  static const struct { const char *n; double v; } p[] = {
    { "CA", 1.05 }, { "CNa", 0.1 }, { "CYb", 0.15 }, { "Cma", -0.003 * 180 / M_PI }, { "Cmq", -0.125 },
    { "Cnb", 0.003 * 180 / M_PI }, { "Cnr", -0.125 }, { "Clp", -0.01 },
  };
  for (size_t i = 0; i < sizeof p / sizeof p[0]; i++) ds_aero_set(truth, p[i].n, p[i].v, NULL);
}

typedef struct job {
  const ds_vst *spec;
  size_t first, count;
  size_t samples, failed;
} job;

static void *worker(void *arg) {
  job *j = arg;
  ds_vst *mine = (ds_vst *)ds_facility_clone(&j->spec->base);
  for (size_t i = j->first; i < j->first + j->count; i++) {
    ds_run_request rq = { &body, truth, 17, i };
    ds_dataset *ds = NULL;
    ds_error err;
    if (ds_facility_run(&mine->base, &rq, &ds, &err) != DS_OK) {
      j->failed++;
      continue;
    }
    j->samples += ds->nsamples;
    ds_dataset_free(ds);
  }
  ds_facility_destroy(&mine->base);
  return NULL;
}

int main(int argc, char **argv) {
  /* --single: the one-run split only */
  const int single = argc > 1 && strcmp(argv[1], "--single") == 0;
  setup();
  printf("bench_vst: 8-inch capsule, 10 s at 100 Hz, 8 cameras, 11 dots, default noise\n");
  for (int m = 0; m < 2; m++) {
    ds_vst *f = ds_vst_new();
    f->pose = m;
    f->release_pitch = 8 * M_PI / 180;
    double best[4] = { INFINITY, INFINITY, INFINITY, INFINITY };
    size_t n = 0;
    for (int rep = 0; rep < 5; rep++) {
      ds_run_request rq = { &body, truth, 3, (uint64_t)rep };
      ds_dataset *ds = NULL;
      ds_error err;
      ds_vst_timing tm;
      double c0 = cpu_now();
      if (ds_vst_run_timed(f, &rq, &ds, &tm, &err) != DS_OK) {
        printf("run failed: %s\n", err.message);
        return 1;
      }
      double total = cpu_now() - c0;
      n = ds->nsamples;
      ds_dataset_free(ds);
      best[0] = fmin(best[0], total);
      best[1] = fmin(best[1], tm.flight_s);
      best[2] = fmin(best[2], tm.projection_s);
      best[3] = fmin(best[3], tm.pose_s);
    }
    printf("  pose %-13s %zu frames: total %.1f ms = flight %.1f + projection %.1f + pose %.1f (+ rest) ms"
           " (best of 5)\n",
           ds_pose_method_names[m], n, 1e3 * best[0], 1e3 * best[1], 1e3 * best[2], 1e3 * best[3]);
    ds_facility_destroy(&f->base);
  }
  for (int m = 0; m < 2 && !single; m++) {
    ds_vst *f = ds_vst_new();
    f->pose = m;
    f->release_pitch = 8 * M_PI / 180;
    enum { RUNS = 250, THREADS = 2 };
    job jobs[THREADS];
    pthread_t th[THREADS];
    double w0 = wall_now(), c0 = cpu_now();
    for (int k = 0; k < THREADS; k++) {
      jobs[k] = (job){ f, (size_t)k * RUNS / THREADS, RUNS / THREADS, 0, 0 };
      pthread_create(&th[k], NULL, worker, &jobs[k]);
    }
    size_t samples = 0, failed = 0;
    for (int k = 0; k < THREADS; k++) {
      pthread_join(th[k], NULL);
      samples += jobs[k].samples;
      failed += jobs[k].failed;
    }
    double wall = wall_now() - w0, cpu = cpu_now() - c0;
    printf("  %d runs, pose %s, %d threads: wall %.2f s, CPU %.2f s, %zu frames, %zu failed (target < 10 s wall)\n",
           RUNS, ds_pose_method_names[m], THREADS, wall, cpu, samples, failed);
    ds_facility_destroy(&f->base);
  }
  ds_aero_free(truth);
  return 0;
}
