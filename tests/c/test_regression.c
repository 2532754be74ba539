/*
** test_regression.c — formula parsing and naming, least squares by QR and
** SVD, fit statistics against their definitions, several runs stacked, and
** Monte Carlo coverage of the conventional and colour-corrected bounds.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset.h"
#include "formula.h"
#include "regression.h"
#include "rng.h"
#include "stepwise.h"
#include "unit.h"

static void test_formula_names(void) {
  ds_error err;
  sid_formula *f = sid_formula_parse("Cm ~ 1 + alpha + qhat + alpha:qhat + I(alpha^2)", &err);
  CHECK(f != NULL);
  if (!f) return;
  CHECK(sid_formula_nterms(f) == 5);
  CHECK(strcmp(sid_formula_response(f), "Cm") == 0);
  const char *labels[] = { "1", "alpha", "qhat", "alpha:qhat", "I(alpha^2)" };
  const char *names[] = { "Cm0", "Cma", "Cmq", "Cmaq", "Cma2" };
  for (size_t i = 0; i < 5; i++) {
    CHECK(strcmp(sid_formula_term_label(f, i), labels[i]) == 0);
    CHECK(strcmp(sid_formula_param_name(f, i), names[i]) == 0);
  }
  sid_formula_free(f);

  /* a*b expands; intercept implicit; spaces do not matter */
  f = sid_formula_parse("Cn~beta*rhat+de", &err);
  CHECK(f && sid_formula_nterms(f) == 5);
  if (f) {
    CHECK(strcmp(sid_formula_param_name(f, 1), "Cnb") == 0);
    CHECK(strcmp(sid_formula_param_name(f, 2), "Cnr") == 0);
    CHECK(strcmp(sid_formula_term_label(f, 3), "beta:rhat") == 0);
    CHECK(strcmp(sid_formula_param_name(f, 3), "Cnbr") == 0);
    CHECK(strcmp(sid_formula_param_name(f, 4), "Cnde") == 0);
  }
  sid_formula_free(f);

  /* intercept removal, term removal, alpha_dot, non-monomial names */
  f = sid_formula_parse("Cm ~ alpha + alpha_dot + I(sin(alpha)) + I(alpha * qhat^2) - 1", &err);
  CHECK(f && sid_formula_nterms(f) == 4 && !sid_formula_has_intercept(f));
  if (f) {
    CHECK(strcmp(sid_formula_param_name(f, 1), "Cmadot") == 0);
    /* I() around a lone function call is redundant and dropped */
    CHECK(strcmp(sid_formula_term_label(f, 2), "sin(alpha)") == 0);
    CHECK(strcmp(sid_formula_param_name(f, 2), "Cm_sin(alpha)") == 0);
    CHECK(strcmp(sid_formula_term_label(f, 3), "I(alpha*qhat^2)") == 0);
    CHECK(strcmp(sid_formula_param_name(f, 3), "Cmaq2") == 0);
  }
  sid_formula_free(f);
  f = sid_formula_parse("Cm ~ 0 + alpha*qhat - alpha:qhat", &err);
  CHECK(f && sid_formula_nterms(f) == 2);
  sid_formula_free(f);
  f = sid_formula_parse("Cm ~ I((alpha - 0.1)^2) + I(alpha/(qhat+1))", &err);
  CHECK(f != NULL);
  if (f) {
    CHECK(strcmp(sid_formula_term_label(f, 1), "I((alpha-0.1)^2)") == 0);
    CHECK(strcmp(sid_formula_term_label(f, 2), "I(alpha/(qhat+1))") == 0);
  }
  sid_formula_free(f);

  /* errors name the column and what was expected */
  struct { const char *text, *want; } bad[] = {
    { "Cm 1 + alpha", "column 4: expected '~'" },
    { "Cm ~ 1 + ", "column 10: expected a term" },
    { "Cm ~ alpha^2", "write powers inside I()" },
    { "Cm ~ foo(alpha)", "expected a function" },
    { "Cm ~ I(alpha", "expected ')'" },
    { "Cm ~ alpha qhat", "expected '+', '-', ':' or '*'" },
    { "Cm ~ a + alpha", "would both be named Cma" },
    { "~ alpha", "expected the response" },
    { "Cm ~ 0", "has no terms" },
  };
  for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
    ds_error_clear(&err);
    f = sid_formula_parse(bad[i].text, &err);
    CHECK(f == NULL);
    if (!strstr(err.message, bad[i].want)) fprintf(stderr, "message for '%s': %s\n", bad[i].text, err.message);
    CHECK(strstr(err.message, bad[i].want) != NULL);
    sid_formula_free(f);
  }
}

/* A data set with broadband regressors: alpha, qhat as low-passed noise. */
static ds_dataset *make_run(size_t n, uint64_t seed, double dt) {
  ds_dataset *ds = ds_dataset_new(n);
  double *t = ds_dataset_add(ds, "t", "s", NULL);
  double *a = ds_dataset_add(ds, "alpha", "rad", NULL);
  double *q = ds_dataset_add(ds, "qhat", "", NULL);
  double *de = ds_dataset_add(ds, "de", "rad", NULL);
  ds_rng r;
  ds_rng_init(&r, seed, 0, 1);
  double xa = 0, xq = 0;
  for (size_t i = 0; i < n; i++) {
    xa = 0.95 * xa + 0.02 * ds_rng_normal(&r);
    xq = 0.8 * xq + 0.001 * ds_rng_normal(&r);
    t[i] = (double)i * dt;
    a[i] = 0.05 + xa;
    q[i] = xq;
    de[i] = (i / 50) % 2 ? 0.02 : -0.02;
  }
  return ds;
}

static const double truth[] = { 0.01, -0.17, -0.9, 0.3, 1.5 }; /* Cm0 Cma Cmq Cmaq Cma2 */
static const char *const formula5 = "Cm ~ 1 + alpha + qhat + alpha:qhat + I(alpha^2)";

static void fill_cm(ds_dataset *ds) {
  double *cm = ds_dataset_add(ds, "Cm", "", NULL);
  const double *a = ds_dataset_find(ds, "alpha")->values, *q = ds_dataset_find(ds, "qhat")->values;
  for (size_t i = 0; i < ds->nsamples; i++)
    cm[i] = truth[0] + truth[1] * a[i] + truth[2] * q[i] + truth[3] * a[i] * q[i] + truth[4] * a[i] * a[i];
  ds_dataset_set_number(ds, "truth.Cma", truth[1]);
  ds_dataset_set_number(ds, "truth.Cmq", truth[2]);
}

static void test_noise_free(void) {
  ds_dataset *ds = make_run(800, 7, 0.01);
  fill_cm(ds);
  for (int solver = 0; solver < 2; solver++) {
    sid_regression_options o;
    sid_regression_defaults(&o);
    o.solver = (sid_ls_solver)solver;
    sid_estimate e;
    sid_estimate_init(&e, "regression");
    ds_error err;
    const ds_dataset *runs[] = { ds };
    ds_status st = sid_regression(runs, 1, formula5, &o, &e, &err);
    CHECK_OK(st, err);
    CHECK(e.nparams == 5);
    for (size_t j = 0; j < 5 && j < e.nparams; j++) CHECK_NEAR(e.param[j].value, truth[j], 1e-10, 0);
    CHECK(strcmp(e.param[3].name, "Cmaq") == 0 && strcmp(e.param[3].regressor, "alpha:qhat") == 0);
    CHECK_NEAR(e.param[1].truth, truth[1], 0, 0);
    CHECK(isnan(e.param[0].truth));
    CHECK_NEAR(e.r2, 1.0, 0, 1e-12);
    CHECK(e.fit_error < 1e-12);
    CHECK(e.nsamples == 800);
    CHECK(e.correlation != NULL && e.correlation[0] == 1.0);
    sid_estimate_clear(&e);
  }
  ds_dataset_free(ds);
}

/* Statistics against their definitions, computed naively. */
static void test_statistics(void) {
  size_t n = 300;
  ds_dataset *ds = make_run(n, 3, 0.02);
  double *cm = ds_dataset_add(ds, "Cm", "", NULL);
  const double *a = ds_dataset_find(ds, "alpha")->values;
  ds_rng r;
  ds_rng_init(&r, 5, 0, 2);
  for (size_t i = 0; i < n; i++) cm[i] = 0.02 - 0.2 * a[i] + 0.003 * ds_rng_normal(&r);
  sid_estimate e;
  sid_estimate_init(&e, "regression");
  ds_error err;
  const ds_dataset *runs[] = { ds };
  CHECK_OK(sid_regression(runs, 1, "Cm ~ alpha", NULL, &e, &err), err);
  /* closed form of simple linear regression */
  double ma = 0, mc = 0;
  for (size_t i = 0; i < n; i++) ma += a[i], mc += cm[i];
  ma /= n, mc /= n;
  double sxx = 0, sxy = 0, syy = 0;
  for (size_t i = 0; i < n; i++) sxx += (a[i] - ma) * (a[i] - ma), sxy += (a[i] - ma) * (cm[i] - mc),
                                  syy += (cm[i] - mc) * (cm[i] - mc);
  double b1 = sxy / sxx, b0 = mc - b1 * ma;
  double sse = 0, press = 0;
  for (size_t i = 0; i < n; i++) {
    double v = cm[i] - b0 - b1 * a[i];
    double h = 1.0 / n + (a[i] - ma) * (a[i] - ma) / sxx;
    sse += v * v;
    press += (v / (1 - h)) * (v / (1 - h));
  }
  double s2 = sse / (n - 2);
  CHECK_NEAR(e.param[0].value, b0, 1e-10, 0);
  CHECK_NEAR(e.param[1].value, b1, 1e-10, 0);
  CHECK_NEAR(e.param[1].std_error, sqrt(s2 / sxx), 1e-10, 0);
  CHECK_NEAR(e.param[0].std_error, sqrt(s2 * (1.0 / n + ma * ma / sxx)), 1e-10, 0);
  CHECK_NEAR(e.fit_error, sqrt(s2), 1e-10, 0);
  CHECK_NEAR(e.r2, 1 - sse / syy, 1e-10, 0);
  CHECK_NEAR(e.f_statistic, (syy - sse) / s2, 1e-9, 0);
  CHECK_NEAR(e.press, press, 1e-9, 0);
  CHECK_NEAR(e.pse, sse / n + (syy / n) * 2 / n, 1e-10, 0);
  CHECK_NEAR(e.correlation[1], e.correlation[2], 1e-15, 0);
  CHECK_NEAR(e.correlation[1], -ma / sqrt(1.0 / n * sxx + ma * ma), 1e-9, 0);
  sid_estimate_clear(&e);

  /* colour correction by its definition, an explicit double sum */
  sid_ls_result res;
  double *X = malloc(2 * n * sizeof *X);
  for (size_t i = 0; i < n; i++) X[i] = 1, X[n + i] = a[i];
  sid_regression_options o;
  sid_regression_defaults(&o);
  for (int pass = 0; pass < 2; pass++) {
  /* pass 0: every lag (SIDPAC's sum), which sid_colored_covariance sums by
  ** FFT; pass 1: lag window of 5, summed in the time domain (the cheaper
  ** way for a short window, regression.c middle_direct). Both are the
  ** double sum below reordered: they agree with it to the rounding of N²
  ** terms of mixed sign (~1e-13 relative here), so 1e-11. */
  size_t window = pass == 0 ? n - 1 : 5;
  o.max_lag = pass == 0 ? SID_ALL_LAGS : window;
  CHECK_OK(sid_ls_fit(X, cm, n, 2, NULL, 0, 1, NULL, &o, &res, &err), err);
  CHECK(res.max_lag == window);
  double Rvv[300];
  for (size_t k = 0; k < n; k++) {
    double acc = 0;
    for (size_t i = 0; i + k < n; i++) acc += res.residual[i] * res.residual[i + k];
    Rvv[k] = acc / n;
  }
  double M[4] = { 0 };
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < n; j++) {
      size_t lag = i > j ? i - j : j - i;
      double rv = lag <= window ? Rvv[lag] : 0;
      for (int u = 0; u < 2; u++)
        for (int w = 0; w < 2; w++) M[u * 2 + w] += X[u * n + i] * rv * X[w * n + j];
    }
  double C[4] = { 0 };
  const double *P = res.xtx_inv;
  for (int u = 0; u < 2; u++)
    for (int w = 0; w < 2; w++)
      for (int k = 0; k < 2; k++)
        for (int l = 0; l < 2; l++) C[u * 2 + w] += P[u * 2 + k] * M[k * 2 + l] * P[l * 2 + w];
  for (int k = 0; k < 4; k++) CHECK_NEAR(res.cov_colored[k], C[k], 1e-11, 1e-18);
  sid_ls_result_free(&res);
  }
  free(X);
  ds_dataset_free(ds);
}

static void test_errors(void) {
  ds_dataset *ds = make_run(100, 1, 0.01);
  fill_cm(ds);
  double *a2 = ds_dataset_add(ds, "alpha2", "rad", NULL);
  const double *a = ds_dataset_find(ds, "alpha")->values;
  for (size_t i = 0; i < 100; i++) a2[i] = 2 * a[i];
  sid_estimate e;
  ds_error err;
  const ds_dataset *runs[] = { ds };
  sid_estimate_init(&e, "regression");
  CHECK(sid_regression(runs, 1, "Cm ~ alpha + alpha2", NULL, &e, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "regressor 'alpha2' is a linear combination") != NULL);
  CHECK(sid_regression(runs, 1, "Cm ~ alpha + beta", NULL, &e, &err) == DS_ENOTFOUND);
  CHECK(strstr(err.message, "no channel 'beta'") != NULL);
  CHECK(sid_regression(runs, 1, "Cm ~ I(log(alpha - 1))", NULL, &e, &err) == DS_ERANGE);
  CHECK(strstr(err.message, "term 'log(alpha-1)' is NaN (not a number) at sample 1 (t = 0 s)") != NULL);
  /* SVD: minimum-norm solution and a warning, not an error */
  sid_regression_options o;
  sid_regression_defaults(&o);
  o.solver = SID_SOLVER_SVD;
  CHECK_OK(sid_regression(runs, 1, "Cm ~ alpha + alpha2", &o, &e, &err), err);
  CHECK(strstr(e.message, "rank deficient: 2 of 3") != NULL);
  sid_estimate_clear(&e);
  ds_dataset_free(ds);
}

static void test_several_runs(void) {
  ds_dataset *r1 = make_run(400, 11, 0.01), *r2 = make_run(600, 12, 0.01);
  ds_rng r;
  ds_rng_init(&r, 9, 0, 3);
  ds_dataset *runs[] = { r1, r2 };
  for (int k = 0; k < 2; k++) {
    fill_cm(runs[k]);
    double *cm = ds_dataset_find(runs[k], "Cm")->values;
    for (size_t i = 0; i < runs[k]->nsamples; i++) cm[i] += 0.002 * ds_rng_normal(&r);
  }
  /* the same samples concatenated into one data set */
  ds_dataset *cat = ds_dataset_new(1000);
  const char *ch[] = { "t", "alpha", "qhat", "de", "Cm" };
  for (int c = 0; c < 5; c++) {
    double *v = ds_dataset_add(cat, ch[c], "", NULL);
    memcpy(v, ds_dataset_find(r1, ch[c])->values, 400 * sizeof *v);
    memcpy(v + 400, ds_dataset_find(r2, ch[c])->values, 600 * sizeof *v);
  }
  sid_estimate e1, e2;
  ds_error err;
  sid_estimate_init(&e1, "regression");
  sid_estimate_init(&e2, "regression");
  CHECK_OK(sid_regression((const ds_dataset *const *)runs, 2, formula5, NULL, &e1, &err), err);
  const ds_dataset *one[] = { cat };
  CHECK_OK(sid_regression(one, 1, formula5, NULL, &e2, &err), err);
  CHECK(e1.nsamples == 1000);
  for (size_t j = 0; j < 5; j++) {
    CHECK_NEAR(e1.param[j].value, e2.param[j].value, 1e-12, 1e-15);
    CHECK_NEAR(e1.param[j].std_error, e2.param[j].std_error, 1e-12, 0);
    /* colour correction per run differs from one across the seam, but only
    ** by the few lags that straddle it */
    CHECK_NEAR(e1.param[j].std_error_colored, e2.param[j].std_error_colored, 0.2, 0);
  }
  /* per-run colour correction = correction of the two blocks summed */
  sid_estimate_clear(&e1);
  sid_estimate_clear(&e2);
  ds_dataset_free(r1);
  ds_dataset_free(r2);
  ds_dataset_free(cat);
}

/* Monte Carlo of `nmc` fits with fixed regressors and fresh noise each fit:
** white (rho = 0) or AR(1) (rho) residuals of standard deviation sigma.
** Coverage: fraction of (fit, parameter) pairs with |θ̂ − θ| ≤ 2σ̂. */
static void coverage(double rho, int nmc, size_t max_lag, double *cov_conv, double *cov_col, double *ratio,
                     double *cov_intercept) {
  size_t n = 5000;
  ds_dataset *ds = make_run(n, 21, 0.01);
  fill_cm(ds);
  double *clean = malloc(n * sizeof *clean);
  double *cm = ds_dataset_find(ds, "Cm")->values;
  memcpy(clean, cm, n * sizeof *clean);
  ds_rng r;
  ds_rng_init(&r, 77, (uint64_t)(rho * 100), 4);
  int hit_conv = 0, hit_col = 0, total = 0, hit_icpt = 0;
  sid_regression_options o;
  sid_regression_defaults(&o);
  o.max_lag = max_lag;
  double sum_ratio = 0;
  const ds_dataset *runs[] = { ds };
  double sigma = 0.003, innov = sigma * sqrt(1 - rho * rho);
  for (int k = 0; k < nmc; k++) {
    double v = sigma * ds_rng_normal(&r);
    for (size_t i = 0; i < n; i++) {
      cm[i] = clean[i] + v;
      v = rho * v + innov * ds_rng_normal(&r);
    }
    sid_estimate e;
    ds_error err;
    sid_estimate_init(&e, "regression");
    if (sid_regression(runs, 1, formula5, &o, &e, &err)) {
      CHECK_OK(DS_EINVAL, err);
      break;
    }
    hit_icpt += fabs(e.param[0].value - truth[0]) <= 2 * e.param[0].std_error_colored;
    for (size_t j = 0; j < 5; j++) {
      double d = fabs(e.param[j].value - truth[j]);
      hit_conv += d <= 2 * e.param[j].std_error;
      hit_col += d <= 2 * e.param[j].std_error_colored;
      sum_ratio += e.param[j].std_error_colored / e.param[j].std_error;
      total++;
    }
    sid_estimate_clear(&e);
  }
  *cov_conv = (double)hit_conv / total;
  *cov_col = (double)hit_col / total;
  *ratio = sum_ratio / total;
  *cov_intercept = (double)hit_icpt / nmc;
  free(clean);
  ds_dataset_free(ds);
}

static void test_coverage(void) {
  double cc, ck, ratio, ci;
  coverage(0.0, 500, 0, &cc, &ck, &ratio, &ci);
  printf("white residuals, 500 fits x 5 parameters: coverage conventional %.1f %%, colour-corrected %.1f %% "
         "(intercept %.1f %%), mean sigma ratio %.3f\n", 100 * cc, 100 * ck, 100 * ci, ratio);
  CHECK(cc >= 0.93 && cc <= 0.97);
  CHECK(ck >= 0.93 && ck <= 0.97);
  CHECK(ci >= 0.92);
  coverage(0.9, 500, 0, &cc, &ck, &ratio, &ci);
  printf("AR(1) rho 0.9 residuals, 500 fits x 5 parameters: coverage conventional %.1f %%, colour-corrected "
         "%.1f %% (intercept %.1f %%), mean sigma ratio %.3f\n", 100 * cc, 100 * ck, 100 * ci, ratio);
  CHECK(ck >= 0.93 && ck <= 0.97);
  CHECK(ci >= 0.92);
  CHECK(cc < 0.80);
  CHECK(ratio > 2);
  /* why the lag window: summed over every lag, R_vv sums to zero when the
  ** model has an intercept, and the intercept's corrected bound is too small */
  coverage(0.9, 500, SID_ALL_LAGS, &cc, &ck, &ratio, &ci);
  printf("AR(1) rho 0.9, every lag (SIDPAC sum): colour-corrected %.1f %%, intercept %.1f %%\n", 100 * ck,
         100 * ci);
  CHECK(ci < 0.90);
}

/* Stepwise regression on a case with a known answer: Cm depends on alpha,
** qhat and de; beta (unrelated noise), alpha², alpha·qhat and qhat² are
** decoys. Over 20 noise draws the true model must be picked every time. */
static void test_stepwise(void) {
  int right = 0;
  for (int k = 0; k < 20; k++) {
    size_t n = 1500;
    ds_dataset *ds = make_run(n, 40 + (uint64_t)k, 0.01);
    double *cm = ds_dataset_add(ds, "Cm", "", NULL), *b = ds_dataset_add(ds, "beta", "rad", NULL);
    const double *a = ds_dataset_find(ds, "alpha")->values, *q = ds_dataset_find(ds, "qhat")->values,
                 *de = ds_dataset_find(ds, "de")->values;
    ds_rng r;
    ds_rng_init(&r, 60 + (uint64_t)k, 0, 5);
    for (size_t i = 0; i < n; i++) {
      b[i] = 0.02 * ds_rng_normal(&r);
      cm[i] = 0.01 - 0.17 * a[i] - 0.9 * q[i] - 0.4 * de[i] + 0.002 * ds_rng_normal(&r);
    }
    sid_estimate e;
    sid_estimate_init(&e, "stepwise");
    ds_error err;
    char *trace = NULL;
    const ds_dataset *runs[] = { ds };
    ds_status st = sid_stepwise(runs, 1, "Cm ~ 1 + alpha + qhat + de + beta + I(alpha^2) + alpha:qhat + I(qhat^2)", NULL,
                                &e, &trace, &err);
    CHECK_OK(st, err);
    if (!st) {
      int ok = e.nparams == 4 && sid_estimate_find(&e, "Cma") && sid_estimate_find(&e, "Cmq") &&
               sid_estimate_find(&e, "Cmde") && sid_estimate_find(&e, "Cm0");
      right += ok;
      if (k == 0 || !ok) printf("%s", trace);
      CHECK(strcmp(e.method, "stepwise") == 0);
      CHECK(trace && strstr(trace, "selected: Cm ~ 1 + "));
    }
    free(trace);
    sid_estimate_clear(&e);
    ds_dataset_free(ds);
  }
  printf("stepwise picked the true model in %d of 20 noise draws\n", right);
  CHECK(right == 20);
}

int main(void) {
  test_formula_names();
  test_noise_free();
  test_statistics();
  test_errors();
  test_several_runs();
  test_stepwise();
  test_coverage();
  return unit_done();
}
