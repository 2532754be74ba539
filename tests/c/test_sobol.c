/*
** test_sobol.c — checks of sid/doe/sobol.h: the Ishigami function's analytic
** first-order and total indices lie inside the bootstrap intervals; the
** 95 % intervals cover the truth about 95 % of the time over many seeds; a
** linear model's indices are its variance shares; the two-phase API equals
** the one-call form; bad input is reported.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sobol.h"
#include "unit.h"

static double ishigami(const double *x, void *ctx) {
  const double a = 7.0, b = 0.1;
  (void)ctx;
  return sin(x[0]) + a * pow(sin(x[1]), 2) + b * pow(x[2], 4) * sin(x[0]);
}

static void ishigami_truth(double *S, double *ST) {
  const double a = 7.0, b = 0.1, pi4 = pow(M_PI, 4), pi8 = pow(M_PI, 8);
  double V = a * a / 8 + b * pi4 / 5 + b * b * pi8 / 18 + 0.5;
  double V1 = 0.5 * pow(1 + b * pi4 / 5, 2), V2 = a * a / 8, V13 = b * b * pi8 * (1.0 / 18 - 1.0 / 50);
  S[0] = V1 / V, S[1] = V2 / V, S[2] = 0;
  ST[0] = (V1 + V13) / V, ST[1] = V2 / V, ST[2] = V13 / V;
}

static double linear3(const double *x, void *ctx) {
  (void)ctx;
  return 1 + 2 * x[0] + 1 * x[1] + 0.5 * x[2];
}

static void test_ishigami(void) {
  double S[3], ST[3];
  ishigami_truth(S, ST);
  /* the values quoted in the literature */
  CHECK_NEAR(S[0], 0.3139, 0, 5e-5);
  CHECK_NEAR(S[1], 0.4424, 0, 5e-5);
  CHECK_NEAR(ST[0], 0.5576, 0, 5e-5);
  CHECK_NEAR(ST[2], 0.2437, 0, 5e-5);
  double lo[3] = { -M_PI, -M_PI, -M_PI }, hi[3] = { M_PI, M_PI, M_PI };
  sid_sobol_result r;
  ds_error err;
  CHECK_OK(sid_sobol_run(3, 16384, lo, hi, ishigami, NULL, 1, 1000, 0.99, &r, &err), err);
  for (int i = 0; i < 3; i++) {
    printf("Ishigami x%d: S = %.4f [%.4f, %.4f] (analytic %.4f)   ST = %.4f [%.4f, %.4f] (analytic %.4f)\n", i + 1,
           r.S[i], r.S_lo[i], r.S_hi[i], S[i], r.ST[i], r.ST_lo[i], r.ST_hi[i], ST[i]);
    CHECK(r.S_lo[i] <= S[i] && S[i] <= r.S_hi[i]);
    CHECK(r.ST_lo[i] <= ST[i] && ST[i] <= r.ST_hi[i]);
    CHECK(fabs(r.S[i] - S[i]) < 4 * r.S_se[i]);
    CHECK(fabs(r.ST[i] - ST[i]) < 4 * r.ST_se[i]);
  }
  /* the mean and variance of the Ishigami output */
  double V = 49.0 / 8 + 0.1 * pow(M_PI, 4) / 5 + 0.01 * pow(M_PI, 8) / 18 + 0.5;
  CHECK_NEAR(r.variance, V, 0.05, 0);
  CHECK_NEAR(r.mean, 3.5, 0, 0.1);
  sid_sobol_result_free(&r);
}

static void test_coverage(void) {
  /* Over 40 seeds at N = 1024, the 95 % percentile intervals of the six
  ** indices should cover the truth ~95 % of the time: 240 intervals, expect
  ** 228; below 210 (a 5-sigma shortfall for binomial sampling) would mean
  ** the interval method is wrong. */
  double S[3], ST[3];
  ishigami_truth(S, ST);
  double lo[3] = { -M_PI, -M_PI, -M_PI }, hi[3] = { M_PI, M_PI, M_PI };
  int covered = 0, total = 0;
  for (uint64_t seed = 100; seed < 140; seed++) {
    sid_sobol_result r;
    ds_error err;
    if (sid_sobol_run(3, 1024, lo, hi, ishigami, NULL, seed, 400, 0.95, &r, &err) != DS_OK) {
      CHECK(0);
      continue;
    }
    for (int i = 0; i < 3; i++) {
      covered += r.S_lo[i] <= S[i] && S[i] <= r.S_hi[i];
      covered += r.ST_lo[i] <= ST[i] && ST[i] <= r.ST_hi[i];
      total += 2;
    }
    sid_sobol_result_free(&r);
  }
  printf("Ishigami N=1024: 95%% bootstrap intervals covered the truth %d of %d times (%.1f%%)\n", covered, total,
         100.0 * covered / total);
  CHECK(covered >= 210);
}

static void test_linear_and_two_phase(void) {
  /* f = 1 + 2 x1 + x2 + 0.5 x3 on [0,1]^3: S_i = ST_i = c_i^2 / sum c^2 */
  size_t k = 3, n = 8192, np = sid_sobol_points(k, n);
  double *u = malloc(np * k * sizeof *u), *y = malloc(np * sizeof *y);
  ds_error err;
  CHECK_OK(sid_sobol_sample(k, n, 5, u, &err), err);
  /* the AB_i rows are A with column i from B */
  CHECK(u[(2 * n + 7) * k + 0] == u[(n + 7) * k + 0] && u[(2 * n + 7) * k + 1] == u[7 * k + 1]);
  for (size_t r = 0; r < np; r++) {
    double ok = 1;
    for (size_t j = 0; j < k; j++) ok *= u[r * k + j] > 0 && u[r * k + j] < 1;
    if (!ok) CHECK(ok);
    y[r] = linear3(u + r * k, NULL);
  }
  sid_sobol_result a, b;
  CHECK_OK(sid_sobol_indices(k, n, y, 200, 0.95, 5, &a, &err), err);
  double lo[3] = { 0, 0, 0 }, hi[3] = { 1, 1, 1 };
  CHECK_OK(sid_sobol_run(k, n, lo, hi, linear3, NULL, 5, 200, 0.95, &b, &err), err);
  double c2 = 4 + 1 + 0.25, want[3] = { 4 / c2, 1 / c2, 0.25 / c2 };
  for (size_t i = 0; i < k; i++) {
    CHECK(a.S[i] == b.S[i] && a.ST[i] == b.ST[i] && a.S_lo[i] == b.S_lo[i]);
    CHECK_NEAR(a.S[i], want[i], 0, 4 * a.S_se[i] + 1e-12);
    /* additive model: Jansen's total estimator is exact row by row up to V */
    CHECK_NEAR(a.ST[i], want[i], 0, 4 * a.ST_se[i] + 1e-12);
  }
  sid_sobol_result_free(&a);
  sid_sobol_result_free(&b);
  /* errors */
  y[17] = NAN;
  CHECK(sid_sobol_indices(k, n, y, 10, 0.95, 5, &a, &err) == DS_EINVAL && strstr(err.message, "point 18"));
  for (size_t r = 0; r < np; r++) y[r] = 2.0;
  CHECK(sid_sobol_indices(k, n, y, 10, 0.95, 5, &a, &err) == DS_EINVAL && strstr(err.message, "does not vary"));
  CHECK(sid_sobol_sample(k, 1, 5, u, &err) == DS_EINVAL && strstr(err.message, "at least 2"));
  CHECK(sid_sobol_indices(k, n, y, 10, 1.5, 5, &a, &err) == DS_EINVAL && strstr(err.message, "confidence"));
  free(u), free(y);
}

int main(void) {
  test_ishigami();
  test_coverage();
  test_linear_and_two_phase();
  return unit_done();
}
