/*
** test_oe_trust.c — output error never reports a wrong answer as converged
** (issue 13, items 3 and 12), on pitch-model data made in the test
** (oe_fixture.h):
**  - 120 noisy records fitted from poor starts drawn uniformly in the
**    model's default box (Cma in [−3, 0], Cmq in [−5, 5]): no fit may be
**    "converged" more than 5 CRB from the truth (a right fit is beyond 5σ
**    with probability 6e-7), and every fit must reach the truth (restarting
**    by itself when its first local solve ends badly);
**  - 40 of the same poor starts with restart = 0: the fits that end in a local
**    minimum say converged = 0 and why (residuals far above the noise);
**  - a record of pure noise: converged = 0, "explains no more ... than a fit
**    of noise", within the time limit;
**  - a noise-free record with α̇0 held at a wrong value: converged = 0, the
**    message names the held parameters;
**  - an information matrix that is singular by construction (Cm0 and a
**    sensor bias on a decay about the trim): converged = 0, both named;
**  - the time limit: a fit given a fifth of its time stops with converged = 0
**    and says so; a stiff fit (a sharp Coulomb sign: each simulation creeps
**    through the turning points between two samples, then falls back to
**    CVODES) stops at the limit inside a simulation, says "time limit", and
**    returns the best point it evaluated.
*/
#include <stdlib.h>
#include <time.h>

#include "oe_fixture.h"
#include "unit.h"

/* 120 poor starts with the restarts (the measurement the issue asks for);
** 40 without, enough to see local minima and failures said so */
#define NPOOR 120
#define NPOOR_NO_RESTART 40

static sid_oe_pitch_conditions cond;
static const fix_noise encoder = { 0.05 * FIX_DEG, 0, 13, 0 };

static ds_status fit(ds_dataset *ds, const sid_oe_options *o, sid_estimate *e, sid_oe_report *rep,
                     ds_error *err) {
  sid_oe_model *m = sid_oe_model_for_dataset(NULL, ds, err);
  if (!m) return err->status;
  const ds_dataset *dd[1] = { ds };
  sid_estimate_init(e, "output_error");
  ds_status st = sid_output_error(&m, dd, 1, o, e, rep, err);
  sid_oe_model_free(m);
  return st;
}

static double cpu_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Within k CRB of the truth in both Cma and Cmq. */
static int right(sid_estimate *e, double k) {
  sid_param *a = sid_estimate_find(e, "Cma"), *q = sid_estimate_find(e, "Cmq");
  if (!a || !q || !(a->crb > 0) || !(q->crb > 0)) return 0;
  return fabs(a->value - fix_Cma) < k * a->crb && fabs(q->value - fix_Cmq) < k * q->crb;
}

static void poor_starts(int restart) {
  int npoor = restart ? NPOOR : NPOOR_NO_RESTART;
  ds_rng rng;
  ds_rng_init_named(&rng, 2026, 0, "poor starts");
  int nright = 0, wrong_conv = 0, honest = 0, errors = 0, restarted = 0;
  double t0 = cpu_seconds();
  for (int i = 0; i < npoor; i++) {
    fix_noise nz = encoder;
    nz.run = (uint64_t)i + 1;
    ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 3, 250, &nz);
    double cma0 = -3.0 * ds_rng_uniform(&rng), cmq0 = -5.0 + 10.0 * ds_rng_uniform(&rng);
    sid_oe_options o;
    sid_oe_options_init(&o);
    o.restart = restart;
    fix_start(&o, "Cma", cma0);
    fix_start(&o, "Cmq", cmq0);
    sid_estimate e;
    sid_oe_report rep;
    sid_oe_report_init(&rep);
    ds_error err;
    ds_status st = fit(ds, &o, &e, &rep, &err);
    if (st != DS_OK) {
      errors++;
      if (errors <= 3) printf("  start (%.3f, %.3f): error: %s\n", cma0, cmq0, err.message);
    } else {
      int ok = right(&e, 5);
      nright += ok && e.converged;
      restarted += rep.restarts > 0 || rep.restart_message[0];
      if (e.converged && !ok) {
        wrong_conv++;
        printf("  WRONG but converged from (%.3f, %.3f): Cma %.5g Cmq %.5g: %s\n", cma0, cmq0,
               sid_estimate_find(&e, "Cma")->value, sid_estimate_find(&e, "Cmq")->value, e.message);
      }
      if (!e.converged) {
        honest++;
        if (honest <= 3) printf("  not converged from (%.3f, %.3f): %.200s\n", cma0, cmq0, e.message);
      }
      sid_estimate_clear(&e);
    }
    sid_oe_report_free(&rep);
    ds_dataset_free(ds);
  }
  double dt = cpu_seconds() - t0;
  printf("poor starts, restart %s: %d fits, right and converged %d (%.1f %%), wrong but "
         "'converged' %d, honestly not converged %d, errors %d, with a restart or another start "
         "%d; %.3f s CPU (%.1f ms a fit)\n",
         restart ? "on" : "off", npoor, nright, 100.0 * nright / npoor, wrong_conv, honest, errors,
         restarted, dt, 1e3 * dt / npoor);
  CHECK(wrong_conv == 0);
  if (restart) {
    CHECK(nright == npoor);
    CHECK(errors == 0);
  } else {
    /* without restarts some poor starts end in a local minimum or fail; the
    ** point is that none of them claims convergence */
    CHECK(honest + errors > 0);
  }
}

/* α replaced by uniform noise of ±0.005 rad. */
static void pure_noise(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 6, 1000, NULL);
  ds_error err;
  double *a = (double *)ds_dataset_values(ds, "alpha", &err);
  ds_rng rng;
  ds_rng_init_named(&rng, 99, 0, "pure noise");
  for (size_t i = 0; i < ds->nsamples; i++) a[i] = 0.005 * (2 * ds_rng_uniform(&rng) - 1);
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.max_seconds = 5;
  fix_start(&o, "Cma", -0.1);
  fix_start(&o, "Cmq", 0);
  sid_estimate e;
  double t0 = cpu_seconds();
  ds_status st = fit(ds, &o, &e, NULL, &err);
  double dt = cpu_seconds() - t0;
  printf("pure noise (%.2f s CPU): %s\n", dt, st ? err.message : e.message);
  /* either an honest "not converged" or a solver error: never converged */
  if (st == DS_OK) {
    CHECK(!e.converged);
    CHECK(strstr(e.message, "NOT CONVERGED") != NULL);
    sid_estimate_clear(&e);
  }
  CHECK(dt < 3 * o.max_seconds);
  ds_dataset_free(ds);
}

/* Noise-free, only Cma and Cmq free, α̇0 held at a rough value. */
static void held_wrong(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0.3, 6, 500, NULL);
  sid_oe_options o;
  sid_oe_options_init(&o);
  fix_estimate(&o, (const char *[]){ "Cma", "Cmq", NULL });
  sid_oe_options_setting(&o, "alpha0")->fix = 12 * FIX_DEG;
  sid_oe_options_setting(&o, "alpha_dot0")->fix = 0.0;   /* the truth is 0.3 rad/s */
  sid_estimate e;
  ds_error err;
  sid_oe_report rep;
  sid_oe_report_init(&rep);
  ds_status st = fit(ds, &o, &e, &rep, &err);
  CHECK_OK(st, err);
  if (st) return;
  printf("held wrong: Cmq %.5g (truth %.5g), %d iterations, %d simulations: %s\n",
         sid_estimate_find(&e, "Cmq")->value, fix_Cmq, rep.iterations, rep.simulations, e.message);
  sid_oe_report_free(&rep);
  CHECK(!e.converged);
  CHECK(strstr(e.message, "times the measured noise") != NULL);
  CHECK(strstr(e.message, "alpha_dot0 = 0") != NULL);
  sid_estimate_clear(&e);
  ds_dataset_free(ds);
}

static void singular(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 6, 500, &encoder);
  sid_oe_options o;
  sid_oe_options_init(&o);
  fix_estimate(&o, (const char *[]){ "Cm0", "Cma", "Cmq", "alpha0", "alpha_dot0", "alpha_bias", NULL });
  sid_estimate e;
  ds_error err;
  ds_status st = fit(ds, &o, &e, NULL, &err);
  CHECK_OK(st, err);
  if (st) return;
  printf("singular: %s\n", e.message);
  CHECK(!e.converged);
  CHECK(strstr(e.message, "singular") != NULL);
  CHECK(strstr(e.message, "Cm0") != NULL && strstr(e.message, "alpha_bias") != NULL);
  sid_estimate_clear(&e);
  ds_dataset_free(ds);
}

/* A limit of a fifth of what the same fit takes without one (measured
** here: a fixed limit would pass or fail with the speed of the engine and
** the machine) ends it with converged = false and says so. */
static void time_limit(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 6, 1000, &encoder);
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.max_seconds = 0;
  o.rtol = 1e-11;   /* slow on purpose */
  o.atol = 1e-14;
  fix_start(&o, "Cma", -0.3);
  sid_estimate e;
  ds_error err;
  double t0 = cpu_seconds();
  CHECK_OK(fit(ds, &o, &e, NULL, &err), err);
  double full = cpu_seconds() - t0;
  CHECK(e.converged);
  sid_estimate_clear(&e);
  o.max_seconds = full / 5;
  t0 = cpu_seconds();
  ds_status st = fit(ds, &o, &e, NULL, &err);
  double dt = cpu_seconds() - t0;
  printf("time limit %.4f s (the fit alone %.4f s; this one %.4f s CPU): %s\n", o.max_seconds, full, dt,
         st ? err.message : e.message);
  if (st == DS_OK) {
    CHECK(!e.converged);
    CHECK(strstr(e.message, "time limit") != NULL);
    sid_estimate_clear(&e);
  } else {
    CHECK(strstr(err.message, "time limit") != NULL);
  }
  CHECK(dt < 1.0);
  ds_dataset_free(ds);
}

/* The time limit inside the simulations: a pitch model whose Coulomb sign is
** sharp (ε = 1e-5 rad/s against rates of ~1 rad/s, friction 0.05 N m: a
** slope T_c/(ε I) of 2e6 1/s, stiff) so that every simulation spends its time
** between two samples — DOP853 shrinking its steps at a turning point up to
** its step limit, then CVODES — where the per-sample check cannot look. The
** fit, given a small fraction of what it needs, must end with converged =
** 0, say "time limit", and return the best point it evaluated: relative to
** the start its cost is at most every iterate's in the history (the history
** is Ipopt's objective, scaled by a constant, so ratios are compared; the
** costs here are recomputed by a problem of the same fit through the same
** simulations with sensitivities, so they are the fit's own numbers). The
** limit is a fifth of what the same fit takes without one, measured here.
** (The time it took is printed, for the record; tests never assert on
** time.) */
/* Σ (z − y)² of a one-output problem at θ, simulated with sensitivities
** as the fit simulates every point it evaluates. */
static double sum_squares(sid_oe_problem *p, const ds_dataset *ds, const double *theta) {
  size_t ny = sid_oe_problem_noutputs(p), nf = sid_oe_problem_nfree(p);
  double *y = malloc(ny * sizeof *y), *dy = malloc(ny * nf * sizeof *dy), s = NAN;
  ds_error err;
  const double *z = ds_dataset_values(ds, "alpha", &err);
  if (y && dy && z && sid_oe_problem_outputs(p, theta, y, dy, &err) == DS_OK) {
    s = 0;
    for (size_t k = 0; k < ny; k++) s += (z[k] - y[k]) * (z[k] - y[k]);
  }
  free(y);
  free(dy);
  return s;
}

static void time_limit_stiff(void) {
  sid_oe_pitch_conditions stiff = cond;
  stiff.coulomb_epsilon = 1e-5;
  stiff.friction_coulomb = 0.05;
  ds_dataset *ds = fix_decay(&stiff, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 3, 500, &encoder);
  ds_dataset_set_number(ds, "friction_epsilon", stiff.coulomb_epsilon);
  sid_oe_options o;
  sid_oe_options_init(&o);
  fix_estimate(&o, (const char *[]){ "Cma", "Cmq", "alpha0", "alpha_dot0", "friction_coulomb", NULL });
  fix_start(&o, "Cma", -0.2);
  fix_start(&o, "friction_coulomb", 0.03);
  o.restart = 0;
  o.max_iterations = 1000;
  o.max_seconds = 0;
  sid_estimate e;
  ds_error err;
  sid_oe_report rep;
  sid_oe_report_init(&rep);
  double t0 = cpu_seconds();
  ds_status st = fit(ds, &o, &e, &rep, &err);
  double full = cpu_seconds() - t0;
  CHECK_OK(st, err);
  if (st == DS_OK) sid_estimate_clear(&e);
  o.max_seconds = full / 5;
  t0 = cpu_seconds();
  st = fit(ds, &o, &e, &rep, &err);
  double dt = cpu_seconds() - t0;
  printf("stiff fit, time limit %.3g s (the fit alone %.3f s): %.3f s CPU, %d iterations, %d simulations: %s\n",
         o.max_seconds, full, dt, rep.iterations, rep.simulations, st ? err.message : e.message);
  CHECK_OK(st, err);
  if (st == DS_OK) {
    CHECK(!e.converged);
    CHECK(strstr(e.message, "stopped at the time limit") != NULL);
    CHECK(rep.nhistory >= 1);
    double lowest = INFINITY;
    for (size_t i = 0; i < rep.nhistory; i++) lowest = fmin(lowest, rep.cost_history[i] / rep.cost_history[0]);
    sid_oe_model *m = sid_oe_model_for_dataset(NULL, ds, &err);
    const ds_dataset *dd[1] = { ds };
    sid_oe_problem *p = m ? sid_oe_problem_new(&m, dd, 1, &o, &err) : NULL;
    double c_start = NAN, c_end = NAN;
    CHECK(p != NULL);
    if (p) {
      CHECK(sid_oe_problem_nfree(p) == rep.nfree);
      c_start = sum_squares(p, ds, rep.start);
      c_end = sum_squares(p, ds, rep.last);
      printf("  returned/start cost %.12g, lowest iterate/start %.12g (%zu iterates)\n", c_end / c_start, lowest,
             rep.nhistory);
      /* the same costs by another path (a fresh simulation): round-off apart */
      CHECK(c_end / c_start <= lowest * (1 + 1e-9));
    }
    sid_oe_problem_free(p);
    sid_oe_model_free(m);
    sid_estimate_clear(&e);
  }
  sid_oe_report_free(&rep);
  ds_dataset_free(ds);
}

int main(void) {
  fix_conditions(&cond);
  held_wrong();
  singular();
  time_limit();
  time_limit_stiff();
  pure_noise();
  poor_starts(0);
  poor_starts(1);
  return unit_done();
}
