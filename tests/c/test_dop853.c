/*
** test_dop853.c — the Dormand–Prince 8(5,3) method of the integrator
** (DS_ODE_DOP853) against analytic solutions: the observed order of the
** solution (design 8) and of the dense output between steps (design 7) over
** a step-size sweep on the Kepler problem, adaptive runs meeting their
** tolerance, events located on the interpolant (earliest of several, the
** same sample count as CVODES), bit-identical reruns of a reused
** integrator, the error paths, and the sample-callback form at irregular
** times (ds_dop853_integrate_samples, output_error.c's integrator): the
** same states as the uniform form at shared times, the callback's stop;
** deferred samples (ds_dop853_integrate_deferred) equal to the bit.
** (The NESC tumbling brick and the
** conservation checks run through DOP853 in test_rigid_body.c.)
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dop853.h"
#include "integrator.h"
#include "unit.h"

/* ------------------------------------------------ Kepler, e = 0.1 */

#define ECC 0.1
#define PERIOD (2 * M_PI)

/* q'' = −q/|q|³ from pericentre (1 − e, 0) with speed √((1+e)/(1−e)):
** an orbit of period 2π whose state at time t follows from Kepler's
** equation t = E − e sin E. */
static int kepler_rhs(double t, const double *y, double *f, void *ctx) {
  (void)t, (void)ctx;
  double r2 = y[0] * y[0] + y[1] * y[1], r3 = r2 * sqrt(r2);
  f[0] = y[2];
  f[1] = y[3];
  f[2] = -y[0] / r3;
  f[3] = -y[1] / r3;
  return 0;
}

static void kepler_exact(double t, double y[4]) {
  double E = t;
  for (int i = 0; i < 50; i++) {
    double d = (E - ECC * sin(E) - t) / (1 - ECC * cos(E));
    E -= d;
    if (fabs(d) < 1e-16) break;
  }
  double b = sqrt(1 - ECC * ECC), den = 1 - ECC * cos(E);
  y[0] = cos(E) - ECC;
  y[1] = b * sin(E);
  y[2] = -sin(E) / den;
  y[3] = b * cos(E) / den;
}

/* Largest state error over the samples out[0..ns−1] at k·dt. */
static double kepler_error(const double *out, size_t ns, double dt) {
  double worst = 0;
  for (size_t k = 0; k < ns; k++) {
    double y[4];
    kepler_exact((double)k * dt, y);
    for (int i = 0; i < 4; i++) worst = fmax(worst, fabs(out[k * 4 + i] - y[i]));
  }
  return worst;
}

/* Fixed steps h = T/N: the error at the step ends (one sample per step)
** falls as h⁸, and the error of samples strictly between the step ends
** (the interpolant) as h⁷ or faster. A mild eccentricity (0.1) and the
** sweep N = 24 .. 64 keep the errors in the asymptotic range yet far above
** round-off (> 1e-12); at e = 0.5 the pericentre passage needs N > 200 before
** the order settles, and round-off arrives first. */
static void test_convergence_order(ds_integrator *it) {
  ds_error err;
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = DS_ODE_DOP853;
  double y0[4];
  kepler_exact(0, y0);
  const int steps[4] = { 24, 32, 48, 64 };
  double e_step[4], e_dense[4];
  const size_t nd = 1001;          /* dense samples: T/1000, never on a step end except t = 0, T */
  double *out = malloc(nd * 4 * sizeof *out);
  for (int m = 0; m < 4; m++) {
    double h = PERIOD / steps[m];
    o.fixed_step = h;
    ds_ode_result res;
    CHECK_OK(ds_integrate(it, &o, kepler_rhs, NULL, NULL, 0, y0, h, (size_t)steps[m] + 1, out, NULL, &res, &err), err);
    CHECK(res.steps == steps[m]);
    /* 12 evaluations a step (the 13th stage is the next step's first);
    ** samples on the step ends need no interpolant */
    CHECK(res.rhs_evals == 1 + 12L * steps[m]);
    e_step[m] = kepler_error(out, (size_t)steps[m] + 1, h);
    CHECK_OK(ds_integrate(it, &o, kepler_rhs, NULL, NULL, 0, y0, PERIOD / (double)(nd - 1), nd, out, NULL, &res,
                         &err), err);
    CHECK(res.rhs_evals == 1 + 15L * steps[m]);   /* + 3 for the interpolant of every step */
    e_dense[m] = kepler_error(out, nd, PERIOD / (double)(nd - 1));
  }
  for (int m = 1; m < 4; m++) {
    double r = log((double)steps[m] / steps[m - 1]);
    double p = log(e_step[m - 1] / e_step[m]) / r, pd = log(e_dense[m - 1] / e_dense[m]) / r;
    printf("Kepler e=0.1, N=%d->%d steps/orbit: error at steps %.3g -> %.3g (order %.2f); between steps %.3g -> "
           "%.3g (order %.2f)\n", steps[m - 1], steps[m], e_step[m - 1], e_step[m], p, e_dense[m - 1], e_dense[m], pd);
    CHECK(fabs(p - 8) < 0.5);
    CHECK(pd > 6.5);
  }
  free(out);
}

/* Adaptive runs: the global error over one orbit, sampled densely, follows
** the tolerance. Hairer's norm holds each step's local error below
** rtol·|y| (|y| <= 1.1 here); at most ~100 steps, each error carried with a
** growth factor below 10 (the phase sensitivity of a near-circular orbit
** over one period), bound the global error by 1000·rtol. Checked at rtol
** 1e-8 .. 1e-12, and that it decreases with rtol. */
static void test_adaptive_accuracy(ds_integrator *it) {
  ds_error err;
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = DS_ODE_DOP853;
  double y0[4];
  kepler_exact(0, y0);
  const size_t ns = 2001;
  double *out = malloc(ns * 4 * sizeof *out), prev = INFINITY;
  for (double rtol = 1e-8; rtol >= 1e-12; rtol *= 0.01) {
    o.rtol = rtol;
    o.atol = rtol * 1e-2;
    ds_ode_result res;
    CHECK_OK(ds_integrate(it, &o, kepler_rhs, NULL, NULL, 0, y0, PERIOD / (double)(ns - 1), ns, out, NULL, &res, &err),
             err);
    double e = kepler_error(out, ns, PERIOD / (double)(ns - 1));
    printf("Kepler adaptive rtol %.0e: %ld steps, %ld rejected, %ld rhs, max error %.3g\n", rtol, res.steps,
           res.error_test_failures, res.rhs_evals, e);
    CHECK(e < 1000 * rtol);
    CHECK(e < prev);
    prev = e;
  }
  free(out);
}

/* ------------------------------------------------------------ events */

/* x'' = −x from x = 1: x = cos t. g0 = x + 0.9 (crosses at acos(−0.9)),
** g1 = x − 0.29 and g2 = x − 0.3 (acos(0.3) first, in the same step as
** acos(0.29) at any tolerance used here). */
static int osc_rhs(double t, const double *y, double *f, void *ctx) {
  (void)t, (void)ctx;
  f[0] = y[1];
  f[1] = -y[0];
  return 0;
}
static int osc_roots(double t, const double *y, double *g, void *ctx) {
  (void)t, (void)ctx;
  g[0] = y[0] + 0.9;
  g[1] = y[0] - 0.29;
  g[2] = y[0] - 0.3;
  return 0;
}

static void test_events(void) {
  ds_error err;
  ds_integrator *it = NULL;
  CHECK_OK(ds_integrator_new(2, 3, &it, &err), err);
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.rtol = 1e-10;
  o.atol = 1e-12;
  const size_t ns = 5001;
  const double dt = 1e-3, tr = acos(0.3);
  double y0[2] = { 1, 0 }, *out = malloc(ns * 2 * sizeof *out);
  ds_ode_result res[2];
  const ds_ode_method methods[2] = { DS_ODE_DOP853, DS_ODE_ADAMS };
  for (int m = 0; m < 2; m++) {
    o.method = methods[m];
    CHECK_OK(ds_integrate(it, &o, osc_rhs, osc_roots, NULL, 0, y0, dt, ns, out, NULL, &res[m], &err), err);
    /* the samples up to the event carry the solution's error; the event
    ** time can be off by that error over |x'| = sin t (plus the root
    ** finder's 100 ε (|t| + |h|)) */
    double e = 0;
    for (size_t k = 0; k < res[m].nsamples; k++)
      e = fmax(e, fmax(fabs(out[2 * k] - cos((double)k * dt)), fabs(out[2 * k + 1] + sin((double)k * dt))));
    double tol = 10 * e / sin(tr) + 1e-12;
    printf("%s event: root %d at t = %.15f (exact %.15f, |dt| %.2g, bound %.2g), %zu samples, %ld steps\n",
           m ? "Adams" : "DOP853", res[m].root, res[m].t_end, tr, fabs(res[m].t_end - tr), tol, res[m].nsamples,
           res[m].steps);
    CHECK(res[m].root == 2);
    CHECK(fabs(res[m].t_end - tr) <= tol);
    CHECK(res[m].nsamples == (size_t)floor(tr / dt) + 1);
  }
  CHECK(res[0].nsamples == res[1].nsamples);
  /* a run that starts on a boundary (g2 = 0 at t = 0 for x0 = 0.3) does not
  ** stop there: the next crossing, x = −0.9, ends it */
  double y1[2] = { 0.3, 0 };
  for (int m = 0; m < 2; m++) {
    o.method = methods[m];
    CHECK_OK(ds_integrate(it, &o, osc_rhs, osc_roots, NULL, 0, y1, dt, ns, out, NULL, &res[m], &err), err);
    /* x = 0.3 cos t: x = 0.29 first, at acos(0.29/0.3) */
    CHECK(res[m].root == 1);
    CHECK_NEAR(res[m].t_end, acos(0.29 / 0.3), 0, 1e-7);
  }
  free(out);
  ds_integrator_free(it);
}

/* --------------------------------------------------- reuse and errors */

static int fail_rhs(double t, const double *y, double *f, void *ctx) {
  ds_error *e = ctx;
  if (t > 0.5) {
    ds_fail(e, DS_ERANGE, "aero.table: the test left its table");
    return -1;
  }
  return osc_rhs(t, y, f, NULL);
}

static void test_reuse_and_errors(ds_integrator *it) {
  ds_error err;
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = DS_ODE_DOP853;
  double y0[4];
  kepler_exact(0, y0);
  const size_t ns = 1001;
  double *a = malloc(ns * 4 * sizeof *a), *b = malloc(ns * 4 * sizeof *b);
  ds_ode_result ra, rb, rc;
  CHECK_OK(ds_integrate(it, &o, kepler_rhs, NULL, NULL, 0, y0, 0.01, ns, a, NULL, &ra, &err), err);
  /* something else in between: CVODES, another length, a fixed step */
  ds_ode_options oc = o;
  oc.method = DS_ODE_ADAMS;
  CHECK_OK(ds_integrate(it, &oc, kepler_rhs, NULL, NULL, 0, y0, 0.01, ns, b, NULL, &rc, &err), err);
  ds_ode_options of = o;
  of.fixed_step = 0.1;
  CHECK_OK(ds_integrate(it, &of, kepler_rhs, NULL, NULL, 0, y0, 0.003, 300, b, NULL, &rc, &err), err);
  memset(b, 0, ns * 4 * sizeof *b);
  CHECK_OK(ds_integrate(it, &o, kepler_rhs, NULL, NULL, 0, y0, 0.01, ns, b, NULL, &rb, &err), err);
  CHECK(memcmp(a, b, ns * 4 * sizeof *a) == 0);
  CHECK(ra.steps == rb.steps && ra.rhs_evals == rb.rhs_evals && ra.error_test_failures == rb.error_test_failures);
  CHECK(ra.nsamples == ns && ra.root == -1 && ra.last_order == 8);
  CHECK_NEAR(ra.t_end, 10.0, 1e-15, 0);
  free(a);
  free(b);

  /* the rhs's own message, with the time */
  ds_integrator *i2 = NULL;
  CHECK_OK(ds_integrator_new(2, 0, &i2, &err), err);
  ds_error rhs_err;
  ds_error_clear(&rhs_err);
  double y2[2] = { 1, 0 }, out[2 * 101];
  ds_status st = ds_integrate(i2, &o, fail_rhs, NULL, &rhs_err, 0, y2, 0.01, 101, out, &rhs_err, &ra, &err);
  CHECK(st == DS_ERANGE);
  CHECK(strstr(err.message, "left its table") != NULL);
  /* fixed_step is DOP853's alone; bad values are named */
  ds_ode_options ob = o;
  ob.method = DS_ODE_BDF;
  ob.fixed_step = 0.01;
  st = ds_integrate(i2, &ob, osc_rhs, NULL, NULL, 0, y2, 0.01, 101, out, NULL, &ra, &err);
  CHECK(st == DS_EINVAL && strstr(err.message, "fixed_step") != NULL);
  ob = o;
  ob.fixed_step = -1;
  st = ds_integrate(i2, &ob, osc_rhs, NULL, NULL, 0, y2, 0.01, 101, out, NULL, &ra, &err);
  CHECK(st == DS_EINVAL && strstr(err.message, "fixed_step") != NULL);
  ob = o;
  ob.method = (ds_ode_method)7;
  st = ds_integrate(i2, &ob, osc_rhs, NULL, NULL, 0, y2, 0.01, 101, out, NULL, &ra, &err);
  CHECK(st == DS_EINVAL && strstr(err.message, "method") != NULL);
  /* too few steps allowed */
  ob = o;
  ob.max_steps = 3;
  st = ds_integrate(i2, &ob, osc_rhs, NULL, NULL, 0, y2, 0.01, 101, out, NULL, &ra, &err);
  CHECK(st == DS_ESOLVER && strstr(err.message, "more than 3 steps") != NULL);
  ds_integrator_free(i2);
}

/* ----------------------------------------- samples through a callback */

typedef struct collect {
  double *t, *y;     /* times and states received */
  size_t n, stop_at; /* stop_at: end the run at this sample (0: never) */
} collect;

static ds_status collect_sample(size_t k, double t, const double *y, void *ctx, ds_error *err) {
  collect *c = ctx;
  CHECK(k == c->n);   /* in order, each once */
  c->t[k] = t;
  memcpy(c->y + 4 * k, y, 4 * sizeof *y);
  c->n++;
  if (c->stop_at && k == c->stop_at) return ds_fail(err, DS_EINTERRUPTED, "stopped at sample %zu", k);
  return DS_OK;
}

/* Irregular times (uniform with every third sample moved by a fraction of
** the spacing): each state within the tolerance of Kepler's solution; at
** the times shared with a uniform grid, equal to ds_integrate's samples
** (the same steps: the step sequence does not depend on the sample times)
** to round-off of the interpolant; a callback's failure ends the run with
** its status. Times that do not increase are refused. */
static void test_samples_callback(ds_integrator *it) {
  ds_error err;
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = DS_ODE_DOP853;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  double y0[4];
  kepler_exact(0, y0);
  const size_t ns = 1001;
  const double dt = PERIOD / (double)(ns - 1);
  double *times = malloc(ns * sizeof *times), *uni = malloc(ns * 4 * sizeof *uni);
  collect c = { malloc(ns * sizeof(double)), malloc(ns * 4 * sizeof(double)), 0, 0 };
  for (size_t k = 0; k < ns; k++) times[k] = (double)k * dt + (k % 3 == 1 && k + 1 < ns ? 0.37 * dt : 0);
  ds_dop853 *w = NULL;
  CHECK_OK(ds_dop853_new(4, 0, &w, &err), err);
  ds_ode_result res, ru;
  CHECK_OK(ds_dop853_integrate_samples(w, &o, kepler_rhs, NULL, times, ns, y0, collect_sample, &c, NULL, &res, &err),
           err);
  CHECK(c.n == ns && res.nsamples == ns);
  double worst = 0;
  for (size_t k = 0; k < ns; k++) {
    double ye[4];
    kepler_exact(times[k], ye);
    for (int i = 0; i < 4; i++) worst = fmax(worst, fabs(c.y[4 * k + i] - ye[i]));
  }
  printf("samples callback, irregular times: %ld steps, max error %.3g\n", res.steps, worst);
  CHECK(worst < 1000 * o.rtol);
  CHECK_OK(ds_integrate(it, &o, kepler_rhs, NULL, NULL, 0, y0, dt, ns, uni, NULL, &ru, &err), err);
  CHECK(ru.steps == res.steps);
  double diff = 0;
  for (size_t k = 0; k < ns; k += 3)
    for (int i = 0; i < 4; i++) diff = fmax(diff, fabs(c.y[4 * k + i] - uni[4 * k + i]));
  printf("samples callback against ds_integrate at the shared times: max difference %.3g\n", diff);
  CHECK(diff < 1e-13);
  /* the callback ends the run */
  c.n = 0;
  c.stop_at = 500;
  CHECK(ds_dop853_integrate_samples(w, &o, kepler_rhs, NULL, times, ns, y0, collect_sample, &c, NULL, &res, &err) ==
        DS_EINTERRUPTED);
  CHECK(c.n == 501 && strstr(err.message, "stopped at sample 500") != NULL);
  /* times that do not increase */
  times[10] = times[9];
  c.n = 0;
  c.stop_at = 0;
  CHECK(ds_dop853_integrate_samples(w, &o, kepler_rhs, NULL, times, ns, y0, collect_sample, &c, NULL, &res, &err) ==
        DS_EINVAL);
  CHECK(strstr(err.message, "increase") != NULL);
  ds_dop853_free(w);
  free(times);
  free(uni);
  free(c.t);
  free(c.y);
}

/* ------------------------------------------------- deferred samples */

/* ds_dop853_integrate_deferred + ds_dop853_deferred_eval give the samples
** of ds_integrate to the bit: with room for every step, with room for a
** few (the run evaluates the kept steps and goes on without deferring),
** with many samples a step (more than one block of 64), with an event
** ending the run inside a step, and one component alone. */
static void test_deferred(void) {
  ds_error err;
  ds_integrator *it = NULL;
  ds_dop853 *w = NULL;
  CHECK_OK(ds_integrator_new(2, 3, &it, &err), err);
  CHECK_OK(ds_dop853_new(2, 3, &w, &err), err);
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = DS_ODE_DOP853;
  o.rtol = 1e-9;
  o.atol = 1e-12;
  const size_t ns = 20001;
  double *ref = malloc(ns * 2 * sizeof *ref), *out = malloc(ns * 2 * sizeof *out);
  double *buf = malloc(ns * 2 * sizeof *buf);
  const double dts[] = { 1e-4, 1e-3 };
  const size_t rooms[] = { ns * 2, 3 * (4 + 16), 4 + 16 - 1 };   /* every step, three steps, none */
  for (int roots = 0; roots < 2; roots++)
    for (int d = 0; d < 2; d++)
      for (int r = 0; r < 3; r++) {
        double y0[2] = { 1, 0 };
        ds_ode_result a, b;
        ds_ode_root_fn fn = roots ? osc_roots : NULL;
        CHECK_OK(ds_integrate(it, &o, osc_rhs, fn, NULL, 0, y0, dts[d], ns, ref, NULL, &a, &err), err);
        ds_dop853_deferred rec = { buf, rooms[r], 0, 2, 0, 0 };
        memset(&b, 0, sizeof b);
        b.root = -1;
        for (size_t i = 0; i < ns * 2; i++) out[i] = NAN;
        memcpy(out, y0, sizeof y0);
        b.nsamples = 1;
        CHECK_OK(ds_dop853_integrate_deferred(w, &o, osc_rhs, fn, NULL, 0, y0, dts[d], ns, out, &rec, NULL, &b, &err),
                 err);
        CHECK(b.nsamples == a.nsamples && b.steps == a.steps && b.rhs_evals == a.rhs_evals && b.root == a.root);
        CHECK(r == 0 ? rec.used > 0 : rec.used == 0);   /* deferred / given up (then everything is in out) */
        if (rec.used) {
          /* bounds without evaluating: they hold every sample, and are close */
          double lo, hi, xmin = INFINITY, xmax = -INFINITY;
          ds_dop853_deferred_range(&rec, out, b.nsamples, 0, &lo, &hi);
          for (size_t k = 0; k < b.nsamples; k++) xmin = fmin(xmin, ref[2 * k]), xmax = fmax(xmax, ref[2 * k]);
          CHECK(lo <= xmin && hi >= xmax && lo > xmin - 1 && hi < xmax + 1);
          /* one component first, as the free flight reads its heights */
          ds_dop853_deferred_eval(&rec, out, 1);
          int x_pending = 0;
          for (size_t k = 0; k < b.nsamples; k++) x_pending |= isnan(out[2 * k]);
          CHECK(x_pending);   /* some samples were deferred, and component 0 left alone */
          ds_dop853_deferred_eval(&rec, out, -1);
        }
        CHECK(memcmp(out, ref, b.nsamples * 2 * sizeof *out) == 0);
      }
  free(ref);
  free(out);
  free(buf);
  ds_dop853_free(w);
  ds_integrator_free(it);
}

int main(void) {
  ds_error err;
  ds_integrator *it = NULL;
  CHECK_OK(ds_integrator_new(4, 0, &it, &err), err);
  test_convergence_order(it);
  test_adaptive_accuracy(it);
  test_events();
  test_reuse_and_errors(it);
  test_samples_callback(it);
  test_deferred();
  ds_integrator_free(it);
  return unit_done();
}
