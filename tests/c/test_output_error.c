/*
** test_output_error.c — the output-error engine on pitch-model data made in
** the test (oe_fixture.h): noise-free recovery of the truth, sensitivities
** against central differences, bounds, priors, joint runs, identifiability
** warnings, failure reports, the global start, and Ctrl-C.
*/
#include <pthread.h>
#include <stdlib.h>
#include <time.h>

#include "interrupt.h"
#include "oe_fixture.h"
#include "unit.h"

static sid_oe_pitch_conditions cond;

static sid_param *param(sid_estimate *e, const char *name) {
  sid_param *p = sid_estimate_find(e, name);
  if (!p) {
    fprintf(stderr, "no parameter %s in the estimate\n", name);
    static sid_param none;
    none.value = NAN;
    return &none;
  }
  return p;
}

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

/* Noise-free data: the truth to 1e-6 relative, from a start 30 % off. */
static void test_noise_free(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 6, 500, NULL);
  sid_oe_options o;
  sid_oe_options_init(&o);
  fix_estimate(&o, (const char *[]){ "Cma", "Cmq", "alpha0", "alpha_dot0", NULL });
  o.rtol = 1e-10;   /* integration error well below the 1e-6 asked of the parameters */
  o.atol = 1e-13;
  fix_start(&o, "Cma", 1.3 * fix_Cma);   /* 14 % off in frequency: still in the basin */
  fix_start(&o, "Cmq", 0.0);
  sid_oe_setting *s = sid_oe_options_setting(&o, "Cm0");
  s->fix = 0;
  sid_estimate e;
  sid_oe_report rep;
  sid_oe_report_init(&rep);
  ds_error err;
  ds_status st = fit(ds, &o, &e, &rep, &err);
  CHECK_OK(st, err);
  CHECK(e.converged);
  CHECK_NEAR(param(&e, "Cma")->value, fix_Cma, 1e-6, 0);
  CHECK_NEAR(param(&e, "Cmq")->value, fix_Cmq, 1e-6, 0);
  CHECK_NEAR(param(&e, "alpha0")->value, 12 * FIX_DEG, 1e-6, 0);
  CHECK_NEAR(param(&e, "alpha_dot0")->value, 0, 0, 1e-6);
  CHECK_NEAR(param(&e, "Cmq")->truth, fix_Cmq, 0, 0);
  CHECK(rep.nhistory >= 2);
  CHECK(rep.cost_history[rep.nhistory - 1] <= rep.cost_history[0]);
  printf("noise-free: %s; Cma %.12g Cmq %.12g; %d iterations, %d simulations\n", e.message,
         param(&e, "Cma")->value, param(&e, "Cmq")->value, rep.iterations, rep.simulations);
  sid_estimate_clear(&e);
  sid_oe_report_free(&rep);
  ds_dataset_free(ds);
}

/* The pitch model's fused rhs_jac (what the DOP853 sensitivity integration
** calls) gives exactly what rhs and jac give, every column of B included,
** at states across the smoothed Coulomb sign and with a torque input. */
static void test_rhs_jac(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 10 * FIX_DEG, 0.3, 1, 100, NULL);
  ds_error err;
  sid_oe_model *m = sid_oe_model_for_dataset(NULL, ds, &err);
  CHECK(m != NULL && m->ops->rhs_jac != NULL);
  if (!m) return;
  double th[SID_OE_MAX_MODEL_PARAMS];
  memcpy(th, m->theta, m->np * sizeof *th);
  th[0] = 0.01, th[1] = -0.2, th[2] = -0.1;
  for (size_t i = 6; i < m->np; i++) th[i] = 1e-3 * (double)(i - 4);   /* friction, spring */
  const double states[][2] = { { 0.2, 0 }, { -0.1, 0.01 }, { 0.05, -3 }, { 1.0, 0.002 } };
  const double u[1] = { 0.01 };
  size_t nx = m->nx, np = m->np;
  for (size_t k = 0; k < sizeof states / sizeof states[0]; k++) {
    double f1[SID_OE_MAX_STATES], f2[SID_OE_MAX_STATES], A1[4], A2[4], B1[2 * SID_OE_MAX_MODEL_PARAMS],
        B2[2 * SID_OE_MAX_MODEL_PARAMS];
    CHECK(m->ops->rhs(m, 0, states[k], th, u, f1) == 0);
    CHECK(m->ops->jac(m, 0, states[k], th, u, A1, B1) == 0);
    CHECK(m->ops->rhs_jac(m, 0, states[k], th, u, f2, A2, B2) == 0);
    CHECK(memcmp(f1, f2, nx * sizeof *f1) == 0);
    CHECK(memcmp(A1, A2, nx * nx * sizeof *A1) == 0);
    CHECK(memcmp(B1, B2, nx * np * sizeof *B1) == 0);
  }
  /* the domain guard is the same */
  double f[2], A[4], B[2 * SID_OE_MAX_MODEL_PARAMS];
  CHECK(m->ops->rhs_jac(m, 0, (const double[]){ 7.0, 0 }, th, u, f, A, B) < 0);
  sid_oe_model_free(m);
  ds_dataset_free(ds);
}

/* The sensitivities of both integrators (DOP853 on the augmented system,
** CVODES's simultaneous corrector) against central differences of the
** simulated output (tight tolerances, step 1e-4 of the parameter scale:
** truncation and integration errors both far below 1e-5). Every parameter
** kind: aero, initial states, bias, friction. */
static void test_sensitivities_with(sid_oe_integrator integrator) {
  sid_oe_pitch_conditions c = cond;
  c.friction_viscous = 2e-4;
  c.friction_coulomb = 2e-4;
  c.coulomb_epsilon = 0.05;
  ds_dataset *ds = fix_decay(&c, fix_Cma, fix_Cmq, 10 * FIX_DEG, 0.3, 3, 200, NULL);
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.rtol = 1e-12;
  o.atol = 1e-14;
  o.integrator = integrator;
  fix_estimate(&o, (const char *[]){ "Cm0", "Cma", "Cmq", "alpha0", "alpha_dot0", "alpha_bias",
                                     "friction_viscous", "friction_coulomb", NULL });
  ds_error err;
  sid_oe_model *m = sid_oe_model_for_dataset(NULL, ds, &err);
  const ds_dataset *dd[1] = { ds };
  sid_oe_problem *p = sid_oe_problem_new(&m, dd, 1, &o, &err);
  CHECK(p != NULL);
  if (!p) {
    fprintf(stderr, "%s\n", err.message);
    return;
  }
  size_t n = sid_oe_problem_nfree(p), ny = sid_oe_problem_noutputs(p);
  double th[SID_MAX_PARAMS] = { 0.01, -0.2, -0.1, 0.15, 0.3, 0.002, 2e-4, 2e-4 };
  double *y = malloc(ny * sizeof *y), *dy = malloc(ny * n * sizeof *dy);
  double *yp = malloc(ny * sizeof *yp), *ym = malloc(ny * sizeof *ym);
  CHECK_OK(sid_oe_problem_outputs(p, th, y, dy, &err), err);
  const double scale[] = { 0.01, 0.1, 0.05, 0.1, 1, 0.01, 1e-3, 1e-3 };
  for (size_t j = 0; j < n; j++) {
    double h = 1e-4 * scale[j], keep = th[j];
    th[j] = keep + h;
    sid_oe_problem_outputs(p, th, yp, NULL, &err);
    th[j] = keep - h;
    sid_oe_problem_outputs(p, th, ym, NULL, &err);
    th[j] = keep;
    double maxd = 0, maxs = 0;
    for (size_t k = 0; k < ny; k++) {
      double fd = (yp[k] - ym[k]) / (2 * h);
      double d = fabs(fd - dy[k * n + j]);
      if (d > maxd) maxd = d;
      if (fabs(dy[k * n + j]) > maxs) maxs = fabs(dy[k * n + j]);
    }
    double rel = maxd / maxs;
    printf("%s sensitivity of %-16s: relative error against central differences %.3g\n",
           integrator == SID_OE_CVODES ? "CVODES" : "DOP853", sid_oe_problem_name(p, j), rel);
    CHECK(rel < 1e-5);
    CHECK(maxs > 0);
  }
  free(y), free(dy), free(yp), free(ym);
  sid_oe_problem_free(p);
  sid_oe_model_free(m);
  ds_dataset_free(ds);
}

static void test_sensitivities(void) {
  test_sensitivities_with(SID_OE_DOP853);
  test_sensitivities_with(SID_OE_CVODES);
}

/* A stiff model (a sharp Coulomb sign: ε = 1e-5 rad/s with 0.05 N m, an
** eigenvalue of ~2e6 /s near α̇ = 0) makes DOP853 reach its step limit; the
** simulation is then CVODES's, and equals the one made with CVODES alone to
** the bit (a DOP853 result would differ at the tolerance: equality shows
** that the fallback ran). */
static void test_stiff_fallback(void) {
  sid_oe_pitch_conditions c = cond;
  ds_dataset *ds = fix_decay(&c, fix_Cma, fix_Cmq, 10 * FIX_DEG, 0, 1, 100, NULL);
  ds_dataset_set_number(ds, "friction_coulomb", 0.05);
  ds_dataset_set_number(ds, "friction_epsilon", 1e-5);
  ds_error err;
  double y[2][101];
  for (int k = 0; k < 2; k++) {
    sid_oe_options o;
    sid_oe_options_init(&o);
    o.integrator = k == 0 ? SID_OE_DOP853 : SID_OE_CVODES;
    fix_estimate(&o, (const char *[]){ "Cma", "Cmq", NULL });
    sid_oe_model *m = sid_oe_model_for_dataset(NULL, ds, &err);
    const ds_dataset *dd[1] = { ds };
    sid_oe_problem *p = m ? sid_oe_problem_new(&m, dd, 1, &o, &err) : NULL;
    CHECK(p != NULL);
    if (!p) {
      fprintf(stderr, "%s\n", err.message);
      sid_oe_model_free(m);
      break;
    }
    double th[2] = { fix_Cma, fix_Cmq };
    CHECK(sid_oe_problem_noutputs(p) == 101);
    CHECK_OK(sid_oe_problem_outputs(p, th, y[k], NULL, &err), err);
    sid_oe_problem_free(p);
    sid_oe_model_free(m);
  }
  double d = 0;
  for (int i = 0; i < 101; i++) d = fmax(d, fabs(y[0][i] - y[1][i]));
  printf("stiff model: DOP853 (falling back to CVODES) against CVODES alone: max difference %.3g rad\n", d);
  CHECK(d == 0);
  ds_dataset_free(ds);
}

#ifndef POOR_CMA
#define POOR_CMA -0.01   /* a third of the true frequency */
#endif
static const fix_noise encoder = { 0.05 * FIX_DEG, 0, 7, 0 };

/* A wrong stiffness is a wrong frequency: from Cma = -0.01 (a quarter of
** the true frequency) the local solve settles in a wrong minimum; the CRS2 and
** multistart searches find the right basin and Ipopt finishes there. */
static void test_global_start(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 3, 250, &encoder);
  sid_oe_options o;
  sid_oe_options_init(&o);
  fix_estimate(&o, (const char *[]){ "Cma", "Cmq", "alpha0", "alpha_dot0", NULL });
  o.restart = 0;   /* the engine's own global start, not the automatic restarts */
  sid_oe_setting *s = sid_oe_options_setting(&o, "Cma");
  s->start = POOR_CMA, s->lo = -2.0, s->hi = -0.01;
  s = sid_oe_options_setting(&o, "Cmq");
  s->start = 0.0, s->lo = -1.0, s->hi = 1.0;
  sid_estimate e;
  sid_oe_report rep;
  ds_error err;
  sid_oe_report_init(&rep);
  CHECK_OK(fit(ds, &o, &e, &rep, &err), err);
  double local_Cma = param(&e, "Cma")->value, local_cost = e.fit_error * e.fit_error;
  printf("local from a poor start: Cma %.6g Cmq %.6g residual variance %.6g (%s)\n", local_Cma,
         param(&e, "Cmq")->value, local_cost, e.message);
  CHECK(fabs(local_Cma - fix_Cma) > 0.1 * fabs(fix_Cma));
  /* and it says it is not to be trusted (issue 13: it said converged) */
  CHECK(!e.converged);
  sid_estimate_clear(&e);
  sid_oe_report_free(&rep);
  for (int g = 0; g < 2; g++) {
    o.global = g == 0 ? SID_OE_GLOBAL_CRS2 : SID_OE_GLOBAL_MULTISTART;
    sid_oe_report_init(&rep);
    CHECK_OK(fit(ds, &o, &e, &rep, &err), err);
    sid_param *cma = param(&e, "Cma"), *cmq = param(&e, "Cmq");
    printf("%s: Cma %.6g ± %.2g, Cmq %.6g ± %.2g, residual variance %.6g (local %.6g); %s; %s\n",
           g == 0 ? "crs2" : "multistart", cma->value, cma->crb, cmq->value, cmq->crb,
           e.fit_error * e.fit_error,
           local_cost, rep.global_message, e.message);
    CHECK(e.converged);
    CHECK(fabs(cma->value - fix_Cma) < 4 * cma->crb);
    CHECK(fabs(cmq->value - fix_Cmq) < 4 * cmq->crb);
    /* the residual variance falls to the noise's: (0.05°)² */
    CHECK(e.fit_error * e.fit_error < 0.1 * local_cost);
    CHECK_NEAR(e.fit_error, encoder.sigma, 0.05, 0);
    CHECK(rep.global_evaluations > 0);
    sid_estimate_clear(&e);
    sid_oe_report_free(&rep);
  }
  ds_dataset_free(ds);
}

/* A bound that excludes the truth holds the estimate on it, and the fit
** converges there. */
static void test_bounds(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 6, 500, &encoder);
  sid_oe_options o;
  sid_oe_options_init(&o);
  sid_oe_setting *s = sid_oe_options_setting(&o, "Cmq");
  s->start = 0.5, s->lo = -0.01, s->hi = 1;
  sid_estimate e;
  ds_error err;
  CHECK_OK(fit(ds, &o, &e, NULL, &err), err);
  /* stopped by the Gauss–Newton test on the parameters the bound leaves
  ** free, not at the iteration limit, and said so; and since the bound
  ** excludes the truth the model misses the record (residuals far above the
  ** noise): not converged, naming the held parameter */
  printf("bound excluding the truth: %s\n", e.message);
  CHECK(!e.converged);
  CHECK(strstr(e.message, "maximum number of iterations") == NULL);
  CHECK(strstr(e.message, "times the measured noise") != NULL);
  CHECK(strstr(e.message, "Cmq is held on its lower bound") != NULL);
  CHECK_NEAR(param(&e, "Cmq")->value, -0.01, 1e-6, 0);
  CHECK(fabs(param(&e, "Cma")->value - fix_Cma) < 0.01);
  sid_estimate_clear(&e);
  ds_dataset_free(ds);
}

/* A prior adds its information: with prior σp the CRB obeys
** 1/σ² = 1/σ0² + 1/σp² for an uncorrelated parameter (Cmq nearly is: 5 %),
** and a tight prior holds the estimate at the prior mean. */
static void test_prior(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 6, 500, &encoder);
  sid_oe_options o;
  sid_oe_options_init(&o);
  sid_estimate e0, e1, e2;
  ds_error err;
  CHECK_OK(fit(ds, &o, &e0, NULL, &err), err);
  double s0 = param(&e0, "Cmq")->crb, v0 = param(&e0, "Cmq")->value;
  /* a prior one data-σ away, as informative as the data: the posterior is
  ** the midpoint (a prior in conflict with the data would inflate R through
  ** the relaxation instead) */
  double pm = v0 + s0;
  sid_oe_setting *s = sid_oe_options_setting(&o, "Cmq");
  s->prior_mean = pm;
  s->prior_sigma = s0;
  CHECK_OK(fit(ds, &o, &e1, NULL, &err), err);
  double want = 1 / sqrt(1 / (s0 * s0) + 1 / (s0 * s0));
  CHECK_NEAR(param(&e1, "Cmq")->crb, want, 0.05, 0);
  CHECK_NEAR(param(&e1, "Cmq")->value, v0 + 0.5 * s0, 0, 0.1 * s0);
  s->prior_sigma = 1e-3 * s0;
  CHECK_OK(fit(ds, &o, &e2, NULL, &err), err);
  CHECK_NEAR(param(&e2, "Cmq")->value, pm, 0, 0.01 * s0);
  printf("prior: Cmq %.6g ± %.3g alone; %.6g ± %.3g with an equal prior one sigma away\n",
         param(&e0, "Cmq")->value, s0, param(&e1, "Cmq")->value, param(&e1, "Cmq")->crb);
  sid_estimate_clear(&e0), sid_estimate_clear(&e1), sid_estimate_clear(&e2);
  ds_dataset_free(ds);
}

/* Two runs jointly, each with its own initial states: noise-free, every
** parameter to 1e-6; named alpha0_run1, alpha0_run2. */
static void test_joint_runs(void) {
  ds_dataset *d1 = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 4, 500, NULL);
  ds_dataset *d2 = fix_decay(&cond, fix_Cma, fix_Cmq, -8 * FIX_DEG, 0.5, 4, 500, NULL);
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.rtol = 1e-10;
  o.atol = 1e-13;
  ds_error err;
  sid_oe_model *m[2] = { sid_oe_model_for_dataset(NULL, d1, &err),
                         sid_oe_model_for_dataset(NULL, d2, &err) };
  const ds_dataset *dd[2] = { d1, d2 };
  sid_estimate e;
  sid_estimate_init(&e, "output_error");
  CHECK_OK(sid_output_error(m, dd, 2, &o, &e, NULL, &err), err);
  CHECK(e.nparams == 6);
  CHECK_NEAR(param(&e, "Cma")->value, fix_Cma, 1e-6, 0);
  CHECK_NEAR(param(&e, "Cmq")->value, fix_Cmq, 1e-6, 0);
  CHECK_NEAR(param(&e, "alpha0_run1")->value, 12 * FIX_DEG, 1e-6, 0);
  CHECK_NEAR(param(&e, "alpha0_run2")->value, -8 * FIX_DEG, 1e-6, 0);
  CHECK_NEAR(param(&e, "alpha_dot0_run2")->value, 0.5, 1e-6, 0);
  CHECK_NEAR(param(&e, "alpha0_run2")->truth, -8 * FIX_DEG, 0, 0);
  sid_estimate_clear(&e);
  sid_oe_model_free(m[0]), sid_oe_model_free(m[1]);
  ds_dataset_free(d1), ds_dataset_free(d2);
}

/* Cm0 and a sensor bias do the same thing to a free decay about the trim:
** the information matrix is singular and the estimate says so. */
static void test_identifiability(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 6, 500, &encoder);
  sid_oe_options o;
  sid_oe_options_init(&o);
  fix_estimate(&o, (const char *[]){ "Cm0", "Cma", "Cmq", "alpha0", "alpha_dot0", "alpha_bias", NULL });
  sid_estimate e;
  ds_error err;
  CHECK_OK(fit(ds, &o, &e, NULL, &err), err);
  printf("identifiability: %s\n", e.message);
  CHECK(strstr(e.message, "warning") != NULL);
  CHECK(strstr(e.message, "Cm0") != NULL || strstr(e.message, "singular") != NULL);
  sid_estimate_clear(&e);
  /* the well-posed problem carries no warning */
  sid_oe_options_init(&o);
  CHECK_OK(fit(ds, &o, &e, NULL, &err), err);
  CHECK(strstr(e.message, "warning") == NULL);
  sid_estimate_clear(&e);
  ds_dataset_free(ds);
}

/* Failures in words with the last values: an iteration limit gives an
** unconverged estimate; a start whose simulation blows up gives an error. */
static void test_failures(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 6, 500, &encoder);
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.max_iterations = 2;
  o.restart = 0;
  fix_start(&o, "Cma", -0.3);
  sid_estimate e;
  ds_error err;
  CHECK_OK(fit(ds, &o, &e, NULL, &err), err);
  CHECK(!e.converged);
  CHECK(strstr(e.message, "maximum number of iterations") != NULL);
  printf("iteration limit: %s\n", e.message);
  sid_estimate_clear(&e);
  sid_oe_options_init(&o);
  o.restart = 0;
  fix_start(&o, "Cma", 80);   /* divergent: e^(600 t) overflows within the record */
  ds_status st = fit(ds, &o, &e, NULL, &err);
  CHECK(st == DS_ESOLVER);
  /* the message names the integrator that failed and why */
  CHECK(strstr(err.message, "DOP853") != NULL);
  CHECK(strstr(err.message, "left the pitch model's domain") != NULL);
  CHECK(strstr(err.message, "Cma = 80") != NULL);
  printf("blown-up start: %s\n", err.message);
  /* with the restarts (the default) the fit starts from the data instead */
  sid_oe_options_init(&o);
  fix_start(&o, "Cma", 80);
  CHECK_OK(fit(ds, &o, &e, NULL, &err), err);
  printf("blown-up start, restarts on: %s\n", e.message);
  CHECK(e.converged);
  CHECK(strstr(e.message, "data-derived start") != NULL);
  CHECK(fabs(param(&e, "Cma")->value - fix_Cma) < 4 * param(&e, "Cma")->crb);
  sid_estimate_clear(&e);
  /* unknown names and contradictions */
  sid_oe_options_init(&o);
  sid_oe_options_estimate(&o, "Cnr", NULL);
  CHECK(fit(ds, &o, &e, NULL, &err) == DS_ENOTFOUND);
  CHECK(strstr(err.message, "Cnr") && strstr(err.message, "Cmq"));
  sid_oe_options_init(&o);
  sid_oe_options_estimate(&o, "Cmq", NULL);
  sid_oe_options_setting(&o, "Cmq")->fix = 0;
  CHECK(fit(ds, &o, &e, NULL, &err) == DS_EINVAL);
  /* an option Ipopt refuses (its tol must be positive) is an error naming
  ** it, not a solve with Ipopt's default in its place */
  sid_oe_options_init(&o);
  o.tol = -1;
  o.restart = 0;
  CHECK(fit(ds, &o, &e, NULL, &err) == DS_ESOLVER);
  CHECK(strstr(err.message, "Ipopt refused the option tol") != NULL);
  printf("refused option: %s\n", err.message);
  ds_dataset_free(ds);
}

static void *press_ctrl_c(void *arg) {
  struct timespec ts = { 0, 30 * 1000 * 1000 };
  nanosleep(&ts, NULL);
  ds_interrupt_request();
  return NULL;
}

/* Ctrl-C from another thread stops a long global search cleanly. */
static void test_interrupt(void) {
  ds_dataset *ds = fix_decay(&cond, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 6, 500, &encoder);
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.global = SID_OE_GLOBAL_CRS2;
  o.global_max_evaluations = 1000000;
  sid_oe_setting *s = sid_oe_options_setting(&o, "Cma");
  s->lo = -2, s->hi = -0.01;
  s = sid_oe_options_setting(&o, "Cmq");
  s->lo = -1, s->hi = 1;
  pthread_t th;
  ds_interrupt_clear();
  pthread_create(&th, NULL, press_ctrl_c, NULL);
  sid_estimate e;
  ds_error err;
  ds_status st = fit(ds, &o, &e, NULL, &err);
  pthread_join(th, NULL);
  CHECK(st == DS_EINTERRUPTED);
  CHECK(strstr(err.message, "interrupted") != NULL);
  printf("interrupt: %s\n", err.message);
  /* and during the Ipopt iterations */
  sid_oe_options_init(&o);
  fix_start(&o, "Cma", -0.25);
  ds_interrupt_request();
  st = fit(ds, &o, &e, NULL, &err);
  CHECK(st == DS_EINTERRUPTED);
  ds_interrupt_clear();
  /* and the next fit runs normally */
  st = fit(ds, &o, &e, NULL, &err);
  CHECK_OK(st, err);
  sid_estimate_clear(&e);
  ds_dataset_free(ds);
}

int main(void) {
  fix_conditions(&cond);
  test_noise_free();
  test_rhs_jac();
  test_sensitivities();
  test_stiff_fallback();
  test_global_start();
  test_bounds();
  test_prior();
  test_joint_runs();
  test_identifiability();
  test_failures();
  test_interrupt();
  return unit_done();
}
