/*
** bench_free_flight.c — speed of the 6DOF core: a 10 s free flight of an
** 8-inch capsule with linear aerodynamics and gravity, sampled at 1 kHz,
** rtol 1e-8, one core. For CVODES Adams (the default) and DOP853 it prints
** simulated seconds per CPU second, steps and rhs evaluations for the
** integration alone, for the states sampled at 1 kHz, and for the complete
** data set (all channels); how far the two methods' states are apart and
** from a tight-tolerance reference (so that speed is not bought with
** accuracy); the CVODES output paths; and what the channel computation
** costs piece by piece (the floor of the complete run); and with lazy
** channels (spec.lazy, as sim.free_flight runs it) the time until the data
** set is returned and with every channel then computed. Target: >= 10,000x
** real time for the complete data set.
*/
#include <malloc.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "angles.h"
#include "free_flight.h"
#include "quaternion.h"
#include "record_keys.h"
#include "rigid_body.h"

static double cpu_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct rig {
  ds_rigid_body rb;
  ds_rb_gravity g;
  ds_rb_aero aero;
  ds_error err;
} rig;

static int rhs(double t, const double *y, double *yd, void *ctx) {
  rig *r = ctx;
  return ds_rb_derivatives(&r->rb, t, y, yd, NULL, &r->err) == DS_OK ? 0 : -1;
}

#define NS 10001

/* The machine is shared: each figure is the least CPU time per run over
** BATCHES batches of runs/BATCHES runs, the one least disturbed by other
** processes. `k` counts the runs of a batch inside the body. */
#define BATCHES 5
#define TIMED(per_run, ...)                                  \
  do {                                                       \
    double best_ = INFINITY;                                 \
    for (int b_ = 0; b_ < BATCHES; b_++) {                   \
      double t0_ = cpu_seconds();                            \
      for (int k = 0; k < per_batch; k++) { __VA_ARGS__ }    \
      double c_ = (cpu_seconds() - t0_) / per_batch;         \
      if (c_ < best_) best_ = c_;                            \
    }                                                        \
    per_run = best_;                                         \
  } while (0)
/* State-like channels in four groups with their units. */
static const char *const groups[4][3] = {
  { "x", "y", "z" }, { "u", "v", "w" }, { "p", "q", "r" }, { "phi", "theta", "psi" } };
static const char *const group_unit[4] = { "m", "m/s", "rad/s", "rad" };

/* Largest absolute difference of each group of state channels between two
** data sets (Euler angles compared modulo 2 pi: phi passes ±pi). */
static void max_difference(const ds_dataset *a, const ds_dataset *b, double d[4]) {
  for (int g = 0; g < 4; g++) {
    d[g] = 0;
    for (int c = 0; c < 3; c++) {
      const double *x = ds_dataset_values(a, groups[g][c], NULL), *y = ds_dataset_values(b, groups[g][c], NULL);
      if (!x || !y) continue;
      for (size_t k = 0; k < a->nsamples && k < b->nsamples; k++) {
        double e = fabs(x[k] - y[k]);
        if (g == 3) e = fmin(e, fabs(e - 2 * M_PI));
        d[g] = fmax(d[g], e);
      }
    }
  }
}

static void print_difference(const char *what, const double d[4]) {
  printf("  %-52s:", what);
  for (int g = 0; g < 4; g++) printf("%s %s..%s %.2g %s", g ? "," : "", groups[g][0], groups[g][2], d[g], group_unit[g]);
  printf("\n");
}

int main(void) {
  /* glibc returns freed memory at the top of the heap to the kernel (trim
  ** threshold 128 kB), so every run's fresh 2.7 MB data set would be
  ** page-faulted in again: ~10 ms per run on these machines, more than the
  ** simulation. A process that runs many simulations keeps the memory; so
  ** does this benchmark (BENCH_TRIM=1 measures without). */
  int keep = !getenv("BENCH_TRIM");
  if (keep) {
    mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
    mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);
  }
  ds_error err;
  ds_body b;
  ds_body_init(&b, "Stardust 8-in", 8 * 0.0254, 0.953);
  b.inertia[0][0] = 2.9e-3;
  b.inertia[1][1] = b.inertia[2][2] = 2.2e-3;
  b.cg_m[0] = -0.3 * 8 * 0.0254;
  ds_aero *a = ds_aero_linear_new();
  const char *names[] = { "CA", "CNa", "CYb", "Cma", "Cmq", "Cnb", "Cnr", "Clp" };
  const double vals[] = { 1.05, -0.1, 0.1, -0.17, -0.025, 0.17, -0.025, -0.005 };
  for (int i = 0; i < 8; i++) ds_aero_set(a, names[i], vals[i], &err);

  ds_free_flight_spec s;
  ds_free_flight_defaults(&s);
  s.body = &b;
  s.aero = a;
  s.velocity_m_s[0] = 20;
  s.euler_rad[1] = 10 * M_PI / 180;
  s.euler_rad[2] = 5 * M_PI / 180;
  s.rates_rad_s[1] = 0.5;
  s.duration_s = 10;
  s.sample_rate_hz = 1000;
  s.ode.rtol = 1e-8;
  ds_integrator *it = NULL;
  if (ds_free_flight_integrator(&it, &err) != DS_OK) return fprintf(stderr, "%s\n", err.message), 1;
  int runs = getenv("BENCH_RUNS") ? atoi(getenv("BENCH_RUNS")) : 200;
  const int per_batch = runs / BATCHES > 0 ? runs / BATCHES : 1;

  rig r;
  ds_rb_init(&r.rb, &b, &err);
  r.g = (ds_rb_gravity){ { 0, 0, 9.80665 } };
  ds_rb_add_provider(&r.rb, "gravity", ds_rb_gravity_provider, &r.g, &err);
  r.aero.aero = a;
  r.aero.air = s.air;
  r.aero.use_atmosphere = 0;
  ds_rb_add_provider(&r.rb, "aero", ds_rb_aero_provider, &r.aero, &err);
  double y0[13];
  ds_rb_state_init(y0, s.position_m, s.velocity_m_s, 0, s.euler_rad[1], s.euler_rad[2], s.rates_rad_s);
  static double out[NS * 13];

  printf("free flight 10 s @ 1 kHz, rtol 1e-8, linear aero + gravity, %d runs each%s:\n", runs,
         keep ? "" : " (heap trimmed after every run)");
  const ds_ode_method methods[2] = { DS_ODE_ADAMS, DS_ODE_DOP853 };
  const char *mname[2] = { "CVODES Adams", "DOP853" };
  ds_dataset *last[2] = { NULL, NULL };
  double complete_ms[2], states_ms[2];
  for (int m = 0; m < 2; m++) {
    ds_ode_options o = s.ode;
    o.method = methods[m];
    for (int mode = 0; mode < 2; mode++) {
      /* mode 0: integration alone (the end point only); 1: states at 1 kHz */
      size_t nsamp = mode == 0 ? 2 : NS;
      ds_ode_result res;
      double c;
      TIMED(c, if (ds_integrate(it, &o, rhs, NULL, &r, 0, y0, mode == 0 ? 10.0 : 0.001, nsamp, out, &r.err, &res,
                                &err) != DS_OK) return fprintf(stderr, "%s\n", err.message), 1;);
      if (mode == 1) states_ms[m] = 1e3 * c;
      printf("  %-12s %-34s: %5ld steps, %6ld rhs, %7.3f ms -> %6.0fx real time\n", mname[m],
             mode == 0 ? "integration alone" : "states at 1 kHz (no channels)", res.steps, res.rhs_evals, 1e3 * c,
             10.0 / c);
    }
    s.ode.method = methods[m];
    double steps = 0, nfe = 0;
    double c;
    TIMED(c, {
      ds_dataset *ds = NULL;
      if (ds_free_flight_run(&s, it, &ds, &err) != DS_OK) return fprintf(stderr, "%s\n", err.message), 1;
      ds_dataset_free(last[m]);
      last[m] = ds;
    });
    complete_ms[m] = 1e3 * c;
    ds_dataset_get_number(last[m], DS_KEY_STEPS, &steps);
    ds_dataset_get_number(last[m], DS_KEY_RHS_EVALS, &nfe);
    printf("  %-12s %-34s: %5.0f steps, %6.0f rhs, %7.3f ms -> %6.0fx real time\n", mname[m],
           "complete data set (34 channels)", steps, nfe, 1e3 * c, 10.0 / c);
    if (methods[m] != DS_ODE_DOP853) continue;
    /* lazy channels (sim.free_flight's way): until the data set is
    ** returned, and when every channel is then computed */
    ds_free_flight_spec lz = s;
    lz.lazy = 1;
    for (int all = 0; all < 2; all++) {
      TIMED(c, {
        ds_dataset *ds = NULL;
        if (ds_free_flight_run(&lz, it, &ds, &err) != DS_OK) return fprintf(stderr, "%s\n", err.message), 1;
        if (all && ds_dataset_fill_all(ds, &err) != DS_OK) return fprintf(stderr, "%s\n", err.message), 1;
        ds_dataset_free(ds);
      });
      printf("  %-12s %-34s: %7.3f ms -> %6.0fx real time\n", mname[m],
             all ? "lazy, then every channel computed" : "lazy channels, until returned", 1e3 * c, 10.0 / c);
    }
  }

  /* Accuracy: the two methods against each other and against DOP853 at
  ** rtol 1e-12 (atol 1e-14), which is ~1e4 times more accurate than either. */
  double d[4];
  max_difference(last[0], last[1], d);
  print_difference("agreement, max |DOP853 - Adams| over 10,001 samples", d);
  ds_free_flight_spec sr = s;
  sr.ode.method = DS_ODE_DOP853;
  sr.ode.rtol = 1e-12;
  sr.ode.atol = 1e-14;
  ds_dataset *ref = NULL;
  if (ds_free_flight_run(&sr, it, &ref, &err) != DS_OK) return fprintf(stderr, "%s\n", err.message), 1;
  for (int m = 0; m < 2; m++) {
    char what[96];
    snprintf(what, sizeof what, "error of %s (vs DOP853 at rtol 1e-12)", mname[m]);
    max_difference(last[m], ref, d);
    print_difference(what, d);
  }
  /* the reference checked by the other method at the same tolerance */
  sr.ode.method = DS_ODE_ADAMS;
  ds_dataset *ref2 = NULL;
  if (ds_free_flight_run(&sr, it, &ref2, &err) != DS_OK) return fprintf(stderr, "%s\n", err.message), 1;
  max_difference(ref2, ref, d);
  print_difference("reference check, |Adams - DOP853| both at rtol 1e-12", d);
  ds_dataset_free(ref2);
  ds_dataset_free(ref);

  /* CVODES output paths (states at 1 kHz). */
  const char *mode_name[3] = { "quintic Hermite per step", "Taylor polynomial per step", "CVodeGetDky per sample" };
  const ds_ode_output modes[3] = { DS_OUTPUT_HERMITE, DS_OUTPUT_TAYLOR, DS_OUTPUT_DKY };
  for (int mode = 0; mode < 3; mode++) {
    ds_ode_options o = s.ode;
    o.method = DS_ODE_ADAMS;
    o.output = modes[mode];
    ds_ode_result res;
    double c;
    TIMED(c, if (ds_integrate(it, &o, rhs, NULL, &r, 0, y0, 0.001, NS, out, &r.err, &res, &err) != DS_OK)
                 return fprintf(stderr, "%s\n", err.message), 1;);
    printf("  CVODES output %-28s: %7.3f ms -> %6.0fx real time\n", mode_name[mode], 1e3 * c, 10.0 / c);
  }

  /* The floor of the channel computation, piece by piece, on the 10,001
  ** sampled states (DOP853's): one model evaluation per sample; the seven
  ** angles (alpha, beta, alpha_total, phi_aero, phi, theta, psi: five
  ** ds_atan2 and two asin, as the channels compute them); writing 34 x 10,001 doubles (2.7 MB) into fresh
  ** channel arrays. */
  memcpy(out, y0, sizeof y0);
  {
    ds_ode_options o = s.ode;
    o.method = DS_ODE_DOP853;
    ds_ode_result res;
    ds_integrate(it, &o, rhs, NULL, &r, 0, y0, 0.001, NS, out, &r.err, &res, &err);
  }
  ds_rb_eval ev;
  double yd[13], sink = 0;
  double c_rhs, c_ang, c_wr;
  TIMED(c_rhs, for (size_t i = 0; i < NS; i++) {
    ds_rb_derivatives(&r.rb, 0.001 * (double)i, out + 13 * i, yd, &ev, &err);
    sink += yd[12];
  });
  TIMED(c_ang, for (size_t i = 0; i < NS; i++) {
      const double *y = out + 13 * i, *v = y + 3;
      double ph, th, ps, V = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
      ds_quat_to_euler321(y + 6, &ph, &th, &ps);
      sink += ph + th + ps + ds_atan2(v[2], v[0]) + asin(v[1] / V) +
              ds_atan2(sqrt(v[1] * v[1] + v[2] * v[2]), v[0]) + ds_atan2(v[1], v[2]);
  });
  double *ch[34];
  TIMED(c_wr, {
    for (int c = 0; c < 34; c++) ch[c] = malloc(NS * sizeof(double));
    for (size_t i = 0; i < NS; i++)
      for (int c = 0; c < 34; c++) ch[c][i] = (double)i;
    for (int c = 0; c < 34; c++) sink += ch[c][NS / 2], free(ch[c]);
  });
  printf("  channel floor per run (10,001 samples): model evaluation %.3f ms (%.0f ns/sample), 7 angles %.3f ms "
         "(%.0f ns/sample), writing 34 channels (2.7 MB) %.3f ms%s\n", 1e3 * c_rhs, 1e9 * c_rhs / NS, 1e3 * c_ang,
         1e9 * c_ang / NS, 1e3 * c_wr, sink == 12345 ? "!" : "");
  printf("  DOP853 complete run %.3f ms = states at 1 kHz %.3f ms + channels %.3f ms\n", complete_ms[1], states_ms[1],
         complete_ms[1] - states_ms[1]);
  ds_dataset_free(last[0]);
  ds_dataset_free(last[1]);
  ds_integrator_free(it);
  ds_aero_free(a);
  return 0;
}
