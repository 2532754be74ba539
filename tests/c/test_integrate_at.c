/*
** test_integrate_at.c — ds_integrate_at (integrator.h), the layer's output
** at given times (CVODES in CV_NORMAL mode) that the TDT rigs integrate
** through: an oscillator against its analytic solution at irregular times
** for Adams (fixed point and Newton) and BDF; repeated and equal times;
** memory shared with ds_integrate (a stop time survives CVodeReInit, so a
** reused integrator must give the same bits as a fresh one); the error
** paths: bad times, a non-CVODES method, a failed right-hand side, and a
** solution that blows up (the solver's failure with its time, CVODES's own
** words and the state there).
*/
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "integrator.h"
#include "unit.h"

#define OMEGA (2 * M_PI * 1.3)   /* rad/s */

/* y'' = −ω² y as (y, y'/ω): the flow is a rotation, so errors made in one
** step are carried, not amplified. */
static int oscillator(double t, const double *y, double *f, void *ctx) {
  (void)t, (void)ctx;
  f[0] = OMEGA * y[1];
  f[1] = -OMEGA * y[0];
  return 0;
}

/* y' = y² from y(0) = 1: y = 1/(1 − t), infinite at t = 1. */
static int blow_up(double t, const double *y, double *f, void *ctx) {
  (void)t, (void)ctx;
  f[0] = y[0] * y[0];
  return 0;
}

typedef struct failing {
  double t_fail;
  ds_error err;
} failing;

/* fails, unrecoverably (< 0), past t_fail, after saying why */
static int fails_late(double t, const double *y, double *f, void *ctx) {
  failing *c = ctx;
  if (t > c->t_fail) {
    ds_fail(&c->err, DS_ERANGE, "the model left its table at t=%g s", t);
    return -1;
  }
  return oscillator(t, y, f, NULL);
}

#define NT 40

static void irregular_times(double *t) {
  for (int k = 0; k < NT; k++) t[k] = 0.05 * pow(k, 1.4);   /* 0 … ~8.4 s, uneven gaps */
  t[7] = t[6];                                              /* an equal time: the same state */
}

static void oscillator_against_truth(ds_ode_method method, int newton, const char *name) {
  ds_integrator *it = NULL;
  ds_error err = { 0 };
  CHECK_OK(ds_integrator_new(2, 0, &it, &err), err);
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = method, o.newton = newton, o.rtol = 1e-10, o.atol = 1e-12;
  double times[NT], out[2 * NT], y0[2] = { 1, 0 };
  irregular_times(times);
  ds_ode_result res;
  CHECK_OK(ds_integrate_at(it, &o, oscillator, NULL, 0, y0, times, NT, out, NULL, &res, &err), err);
  CHECK(res.nsamples == NT && !res.solver_failed);
  /* CVODES keeps each step's local error below rtol |y| + atol (|y| ≤ 1 on
  ** the circle); a rotation neither grows nor damps the errors, so after
  ** `steps` steps the global error is at most steps (rtol + atol) (the
  ** interpolation to an output time is of the same order as a step's
  ** error). A sample taken at a wrong time is off by O(1). */
  const double bound = (double)res.steps * (o.rtol + o.atol);
  double worst = 0;
  for (int k = 0; k < NT; k++) {
    double e0 = fabs(out[2 * k] - cos(OMEGA * times[k])), e1 = fabs(out[2 * k + 1] + sin(OMEGA * times[k]));
    worst = fmax(worst, fmax(e0, e1));
  }
  printf("%s: %ld steps, max error %.3g (bound %.3g)\n", name, res.steps, worst, bound);
  CHECK(worst <= bound);
  CHECK(out[14] == out[12] && out[15] == out[13]);   /* the equal time */
  CHECK(out[0] == 1 && out[1] == 0);                 /* times[0] = t0: the start itself */
  ds_integrator_free(it);
}

static void reuse_is_bit_identical(void) {
  ds_error err = { 0 };
  ds_integrator *fresh = NULL, *used = NULL;
  CHECK_OK(ds_integrator_new(2, 0, &fresh, &err), err);
  CHECK_OK(ds_integrator_new(2, 0, &used, &err), err);
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = DS_ODE_BDF, o.rtol = 1e-9, o.atol = 1e-11;
  double times[NT], a[2 * NT], b[2 * NT], c[2 * NT], u[2 * 50], y0[2] = { 1, 0 };
  irregular_times(times);
  ds_ode_result res;
  /* ds_integrate first (it sets a stop time at its last sample, 2.45 s,
  ** inside the later run's span), then ds_integrate_at twice */
  CHECK_OK(ds_integrate(used, &o, oscillator, NULL, NULL, 0, y0, 0.05, 50, u, NULL, &res, &err), err);
  CHECK_OK(ds_integrate_at(used, &o, oscillator, NULL, 0, y0, times, NT, a, NULL, &res, &err), err);
  CHECK_OK(ds_integrate_at(used, &o, oscillator, NULL, 0, y0, times, NT, b, NULL, &res, &err), err);
  CHECK_OK(ds_integrate_at(fresh, &o, oscillator, NULL, 0, y0, times, NT, c, NULL, &res, &err), err);
  CHECK(memcmp(a, c, sizeof a) == 0);
  CHECK(memcmp(b, c, sizeof b) == 0);
  ds_integrator_free(fresh);
  ds_integrator_free(used);
}

static void errors(void) {
  ds_error err = { 0 };
  ds_integrator *it = NULL;
  CHECK_OK(ds_integrator_new(2, 0, &it, &err), err);
  ds_ode_options o;
  ds_ode_options_default(&o);
  double times[3] = { 0.1, 0.3, 0.2 }, out[6], y0[2] = { 1, 0 };
  ds_ode_result res;
  CHECK(ds_integrate_at(it, &o, oscillator, NULL, 0, y0, times, 3, out, NULL, &res, &err) == DS_EINVAL);
  printf("decreasing: %s\n", err.message);
  CHECK(strstr(err.message, "output time 2 (0.2 s) is before") != NULL);
  double before[1] = { -1 };
  CHECK(ds_integrate_at(it, &o, oscillator, NULL, 0, y0, before, 1, out, NULL, &res, &err) == DS_EINVAL);
  o.method = DS_ODE_DOP853;
  CHECK(ds_integrate_at(it, &o, oscillator, NULL, 0, y0, times, 1, out, NULL, &res, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "CVODES method") != NULL);

  /* a right-hand side that fails says why; the layer passes that on */
  o.method = DS_ODE_ADAMS;
  failing f = { 0.25, { 0 } };
  double later[2] = { 0.2, 0.5 };
  CHECK(ds_integrate_at(it, &o, fails_late, &f, 0, y0, later, 2, out, &f.err, &res, &err) == DS_ERANGE);
  printf("rhs: %s\n", err.message);
  CHECK(strstr(err.message, "left its table") != NULL && !res.solver_failed);
  /* without its ds_error: the layer's own sentence with the time (a failed
  ** evaluation ends the run at once, it is not retried on shorter steps) */
  o.newton = 1;
  f.err.status = DS_OK;
  CHECK(ds_integrate_at(it, &o, fails_late, &f, 0, y0, later, 2, out, NULL, &res, &err) == DS_ESOLVER);
  printf("rhs, no message: %s (%ld steps)\n", err.message, res.steps);
  CHECK(strstr(err.message, "the equations of motion failed at t=0.25") != NULL);
  ds_integrator_free(it);

  /* a solution that blows up at t = 1: CVODES cannot follow it to 2 s */
  CHECK_OK(ds_integrator_new(1, 0, &it, &err), err);
  ds_ode_options_default(&o);
  o.method = DS_ODE_BDF, o.newton = 1, o.max_steps = 5000;
  double one[1] = { 1 }, end[1] = { 2 }, yo[1];
  ds_status st = ds_integrate_at(it, &o, blow_up, NULL, 0, one, end, 1, yo, NULL, &res, &err);
  printf("blow-up: %s (t_end %.17g, y %.3g)\n", err.message, res.t_end, ds_integrator_state(it)[0]);
  CHECK(st == DS_ESOLVER && res.solver_failed);
  /* it stops short of the singularity, where y = 1/(1 − t) is huge */
  CHECK(res.t_end > 0.99 && res.t_end <= 1.0);
  CHECK(!(fabs(ds_integrator_state(it)[0]) < 100));
  CHECK(strstr(err.message, "CVODES: ") == err.message);
  CHECK(strstr(err.message, "; CVODES: CVode: ") != NULL);   /* CVODES's own words, not on stderr */
  ds_integrator_free(it);
}

int main(void) {
  oscillator_against_truth(DS_ODE_ADAMS, 0, "adams, fixed point");
  oscillator_against_truth(DS_ODE_ADAMS, 1, "adams, newton");
  oscillator_against_truth(DS_ODE_BDF, 1, "bdf");
  reuse_is_bit_identical();
  errors();
  return unit_done();
}
