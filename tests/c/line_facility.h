/*
** line_facility.h — a small synthetic facility and estimator for testing the
** campaign engine without a wind tunnel: the "line" facility measures
** y = a·x + b + σ·scale·N(0,1) at n points x in [0, span] (noise source
** "meas", drawn from the run's Philox stream), and fails, as a diverging
** model would, when a > fail_above. The "linefit" method estimates a and b
** by least squares with the conventional standard errors s²(XᵀX)⁻¹, so
** ±2σ coverage of the truth is 95 % up to the t-distribution correction.
** Header-only because each C test is one source file.
*/
#ifndef TEST_LINE_FACILITY_H
#define TEST_LINE_FACILITY_H

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "facility.h"
#include "interrupt.h"
#include "method.h"
#include "rng.h"

typedef struct line_facility {
  ds_facility base;
  double a, b, n, span, fail_above;
  double interrupt_at;   /* run index at which to simulate Ctrl-C; -1: never */
  double delay;          /* seconds each run takes (sleeps), for kill tests */
} line_facility;

/* The declaration is all the facility says about its fields: defaults,
** ranges, docs and which a campaign may vary (the framework, facility.h). */
#define LINE_F(member) .offset = offsetof(line_facility, member)
static const ds_field line_decl[] = {
  { .name = "a", LINE_F(a), .flags = DS_FIELD_VARY, .doc = "slope" },
  { .name = "b", LINE_F(b), .flags = DS_FIELD_VARY, .doc = "intercept" },
  { .name = "n", LINE_F(n), .default_value = 10, .min = 3,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_VARY, .doc = "points measured (a run takes the whole part)" },
  { .name = "span", LINE_F(span), .default_value = 1, .min = 0, .flags = DS_FIELD_GT_MIN | DS_FIELD_VARY,
    .doc = "x range" },
  { .name = "fail_above", LINE_F(fail_above), .default_value = NAN, .flags = DS_FIELD_AUTO | DS_FIELD_VARY,
    .doc = "a run fails when a exceeds this (NaN: never)" },
  { .name = "delay", .unit = "sec", LINE_F(delay), .min = 0, .flags = DS_FIELD_GE_MIN | DS_FIELD_VARY,
    .doc = "seconds each run sleeps" },
};
#undef LINE_F

static ds_status line_run(const ds_facility *fb, const ds_run_request *req, ds_dataset **out, ds_error *err) {
  const line_facility *f = (const line_facility *)fb;
  *out = NULL;
  if ((double)req->run_index == f->interrupt_at) ds_interrupt_request();
  if (f->delay > 0) {
    struct timespec ts = { (time_t)f->delay, (long)(fmod(f->delay, 1.0) * 1e9) };
    nanosleep(&ts, NULL);
  }
  if (f->a > f->fail_above)
    return ds_fail(err, DS_ERANGE, "model diverged: slope a = %g exceeds %g", f->a, f->fail_above);
  size_t n = (size_t)f->n;
  ds_dataset *ds = ds_dataset_new(n);
  if (!ds) return ds_fail(err, DS_ENOMEM, "out of memory");
  double *t = ds_dataset_add(ds, "t", "s", err), *x = ds_dataset_add(ds, "x", "", err),
         *y = ds_dataset_add(ds, "y", "", err);
  if (!t || !x || !y) {
    ds_dataset_free(ds);
    return DS_ENOMEM;
  }
  const ds_noise_source *src = ds_noise_find(&fb->noise, "meas");
  double sigma = src ? src->sigma * src->scale : 0;
  ds_rng r;
  ds_rng_init_named(&r, req->seed, req->run_index, "meas");
  for (size_t i = 0; i < n; i++) {
    t[i] = (double)i;
    x[i] = f->span * (double)i / (double)(n - 1);
    y[i] = f->a * x[i] + f->b + sigma * ds_rng_normal(&r);
  }
  ds_dataset_set_number(ds, "truth.a", f->a);
  ds_dataset_set_number(ds, "truth.b", f->b);
  ds_dataset_set_text(ds, "facility", "line");
  *out = ds;
  return DS_OK;
}

static const ds_facility_ops line_ops = {
  .name = "line", .clone = ds_facility_clone_plain, .destroy = ds_facility_destroy_plain, .run = line_run,
  .decl = line_decl, .ndecl = sizeof line_decl / sizeof line_decl[0], .spec_size = sizeof(line_facility),
  .doc = "a straight line measured with white noise (campaign tests)",
};

static line_facility *line_new(double a, double b, size_t n, double sigma) {
  line_facility *f = (line_facility *)ds_facility_new(&line_ops);
  f->a = a;
  f->b = b;
  f->n = (double)n;
  f->interrupt_at = -1;   /* test-harness state, not a declared field */
  ds_noise_source s;
  memset(&s, 0, sizeof s);
  strcpy(s.name, "meas");
  s.kind = DS_NOISE_WHITE;
  s.sigma = sigma;
  s.scale = 1;
  ds_noise_put(&f->base.noise, &s, NULL);
  return f;
}

/* -------------------------------------------------------- linefit method */

static sid_method *linefit_clone(const sid_method *m) {
  sid_method *c = malloc(sizeof *c);
  if (c) *c = *m;
  return c;
}
static void linefit_destroy(sid_method *m) { free(m); }

static ds_status linefit_run(const sid_method *m, const ds_dataset *ds, sid_estimate *e, ds_error *err) {
  (void)m;
  const double *x = ds_dataset_values(ds, "x", err), *y = ds_dataset_values(ds, "y", err);
  if (!x || !y) return DS_ENOTFOUND;
  size_t n = ds->nsamples;
  double sx = 0, sy = 0;
  for (size_t i = 0; i < n; i++) sx += x[i], sy += y[i];
  double mx = sx / (double)n, my = sy / (double)n, sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; i++) sxx += (x[i] - mx) * (x[i] - mx), sxy += (x[i] - mx) * (y[i] - my);
  double a = sxy / sxx, b = my - a * mx, ss = 0;
  for (size_t i = 0; i < n; i++) {
    double res = y[i] - a * x[i] - b;
    ss += res * res;
  }
  double s2 = ss / (double)(n - 2);
  sid_param *pa = sid_estimate_add(e, "a"), *pb = sid_estimate_add(e, "b");
  pa->value = a;
  pa->std_error = sqrt(s2 / sxx);
  pb->value = b;
  pb->std_error = sqrt(s2 * (1.0 / (double)n + mx * mx / sxx));
  strcpy(pa->regressor, "x");
  strcpy(pb->regressor, "1");
  e->nsamples = n;
  e->fit_error = sqrt(s2);
  snprintf(e->model, sizeof e->model, "y ~ 1 + x");
  sid_estimate_set_truth(e, ds);
  return DS_OK;
}

static void linefit_describe(const sid_method *m, char *buf, size_t size) {
  (void)m;
  snprintf(buf, size, "linefit(y ~ 1 + x)");
}

static const sid_method_ops linefit_ops = { "linefit", linefit_clone, linefit_destroy, linefit_run, linefit_describe };

static sid_method *linefit_new(void) {
  sid_method *m = malloc(sizeof *m);
  m->ops = &linefit_ops;
  return m;
}

#endif
