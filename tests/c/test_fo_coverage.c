/*
** test_fo_coverage.c — the forced-oscillation reductions are unbiased and
** their bounds honest: 250 default-noise motion-mode runs, each reduced by
** regression, the integration method and the specific point method; for
** Cmq and Cma of each, |mean − truth| < 3 standard errors of the mean, and
** the share of runs whose ±2 std_error interval holds the truth inside the
** binomial band 0.9545 ± 3 √(0.9545 · 0.0455 / 250) = [0.915, 0.994]. A
** bias of a third of the scatter, or bounds 20 % too small or too large,
** fail it. Also Student's t quantile (response_surface.h), which the
** specific point bound uses.
*/
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fo_methods.h"
#include "regression.h"
#include "response_surface.h"
#include "tdt_fo.h"
#include "unit.h"

static ds_body capsule(void) {
  ds_body b;
  ds_body_init(&b, "Stardust 8-in", 8 * 0.0254, 0.953);
  b.inertia[0][0] = 2.9e-3;
  b.inertia[1][1] = 2.2e-3;
  b.inertia[2][2] = 2.2e-3;
  b.cg_m[0] = -0.30 * 8 * 0.0254;
  return b;
}

enum { NMETHOD = 3, NPAR = 2, RUNS = 250 };
static const char *const method_names[NMETHOD] = { "regression", "integration", "specific point" };
static const char *const par_names[NPAR] = { "Cmq", "Cma" };
static const double truth[NPAR] = { -0.025, -0.17 };

static void take(sid_estimate *e, int m, double v[NMETHOD][NPAR], double se[NMETHOD][NPAR]) {
  for (int p = 0; p < NPAR; p++) {
    sid_param *q = sid_estimate_find(e, par_names[p]);
    v[m][p] = q ? q->value : NAN;
    se[m][p] = q ? q->std_error : NAN;
  }
  sid_estimate_clear(e);
}

int main(void) {
  /* Student's t against tabled values */
  CHECK_NEAR(sid_t_quantile(0.975, 7), 2.364624252, 1e-8, 0);
  CHECK_NEAR(sid_t_quantile(0.975, 1), 12.70620474, 1e-8, 0);
  CHECK_NEAR(sid_t_sf2(2.0, 7), 2 * (1 - 0.957190), 0, 4e-6);   /* P(|t7| > 2) */

  ds_body b = capsule();
  ds_aero *a = ds_aero_linear_new();
  ds_aero_set(a, "CA", 1.05, NULL);
  ds_aero_set(a, "CNa", -0.1, NULL);
  ds_aero_set(a, "Cma", -0.17, NULL);
  ds_aero_set(a, "Cmq", -0.025, NULL);
  ds_tdt_fo *f = ds_tdt_fo_new();   /* default noise: the paper's data set 1 */
  double sum[NMETHOD][NPAR] = { { 0 } }, sum2[NMETHOD][NPAR] = { { 0 } };
  int covered[NMETHOD][NPAR] = { { 0 } };
  for (int i = 0; i < RUNS; i++) {
    ds_run_request rq = { &b, a, 2026, (uint64_t)i };
    ds_dataset *ds = NULL;
    ds_error err = { 0 };
    CHECK_OK(ds_facility_run(&f->base, &rq, &ds, &err), err);
    if (!ds) break;
    double v[NMETHOD][NPAR], se[NMETHOD][NPAR];
    sid_estimate e;
    sid_estimate_init(&e, "regression");
    sid_regression_options ro;
    sid_regression_defaults(&ro);
    ro.colored_bounds = 0;   /* the balance and encoder noise is white */
    const ds_dataset *one = ds;
    CHECK_OK(sid_regression(&one, 1, "Cm ~ 1 + alpha + qhat", &ro, &e, &err), err);
    take(&e, 0, v, se);
    sid_estimate_init(&e, "integration");
    CHECK_OK(sid_fo_integration(ds, NULL, &e, &err), err);
    take(&e, 1, v, se);
    sid_estimate_init(&e, "specific_point");
    CHECK_OK(sid_fo_specific_point(ds, NULL, &e, &err), err);
    take(&e, 2, v, se);
    ds_dataset_free(ds);
    for (int m = 0; m < NMETHOD; m++)
      for (int p = 0; p < NPAR; p++) {
        sum[m][p] += v[m][p], sum2[m][p] += v[m][p] * v[m][p];
        covered[m][p] += fabs(v[m][p] - truth[p]) <= 2 * se[m][p];
      }
  }
  const double pc = 0.954499736, band = 3 * sqrt(pc * (1 - pc) / RUNS);
  for (int m = 0; m < NMETHOD; m++)
    for (int p = 0; p < NPAR; p++) {
      double mean = sum[m][p] / RUNS, sd = sqrt((sum2[m][p] - RUNS * mean * mean) / (RUNS - 1));
      double sem = sd / sqrt(RUNS), cover = (double)covered[m][p] / RUNS;
      printf("%-14s %s: mean %.6g (truth %g), bias %.3g = %.2f SEM, std %.3g, +-2 se coverage %.1f %% (band %.1f-%.1f %%)\n",
             method_names[m], par_names[p], mean, truth[p], mean - truth[p], (mean - truth[p]) / sem, sd, 100 * cover,
             100 * (pc - band), 100 * (pc + band));
      CHECK(fabs(mean - truth[p]) < 3 * sem);
      CHECK(cover > pc - band && cover < pc + band);
    }
  ds_facility_destroy(&f->base);
  ds_aero_free(a);
  return unit_done();
}
