/*
** sobol.c — Saltelli/Jansen Sobol indices with bootstrap intervals
** (sobol.h). Equations in docs/doe.md, "Sobol indices".
*/
#include "sobol.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "doe_rng.h"


size_t sid_sobol_points(size_t k, size_t n) { return n * (k + 2); }

/* Rows of A and B come from the streams "sobol.A" / "sobol.B" indexed by the
** row, so any row can be regenerated alone (on any rank); the bootstrap
** draws from "sobol.bootstrap". */
static void sample_row(uint64_t seed, const char *stream, size_t row, size_t k, double *out) {
  doe_rng r;
  doe_rng_init(&r, seed, stream, (uint64_t)row);
  for (size_t j = 0; j < k; j++) out[j] = doe_rng_uniform(&r);
}

ds_status sid_sobol_sample(size_t k, size_t n, uint64_t seed, double *u, ds_error *err) {
  assert(u);
  if (k == 0) return ds_fail(err, DS_EINVAL, "Sobol indices need at least one factor");
  if (n < 2) return ds_fail(err, DS_EINVAL, "Sobol indices need a base sample of at least 2 rows (got %zu)", n);
  if (n > ((size_t)1 << 36)) return ds_fail(err, DS_EINVAL, "Sobol base sample of %zu rows is too large", n);
  for (size_t r = 0; r < n; r++) {
    double *a = u + r * k, *b = u + (n + r) * k;
    sample_row(seed, "sobol.A", r, k, a);
    sample_row(seed, "sobol.B", r, k, b);
    for (size_t i = 0; i < k; i++) {
      double *ab = u + ((2 + i) * n + r) * k;
      memcpy(ab, a, k * sizeof *ab);
      ab[i] = b[i];
    }
  }
  return DS_OK;
}

void sid_sobol_scale(size_t k, size_t rows, const double *lo, const double *hi, double *u) {
  for (size_t r = 0; r < rows; r++)
    for (size_t j = 0; j < k; j++) u[r * k + j] = lo[j] + u[r * k + j] * (hi[j] - lo[j]);
}

void sid_sobol_result_free(sid_sobol_result *res) {
  if (!res) return;
  free(res->S);   /* one block holds all eight arrays */
  memset(res, 0, sizeof *res);
}

/* Estimates over the rows listed in idx (a bootstrap resample or 0..n-1).
** V from the 2n values of A and B; S_i = mean((fB - m) (fABi - fA)) / V
** (Saltelli 2010, centred); ST_i = mean((fA - fABi)^2) / (2 V) (Jansen 1999). */
static double estimate(size_t k, size_t n, const double *y, const size_t *idx, double *S, double *ST,
                       double *mean_out) {
  const double *fa = y, *fb = y + n;
  /* two-pass variance about the mean for accuracy */
  double mean = 0.0;
  for (size_t t = 0; t < n; t++) mean += fa[idx[t]] + fb[idx[t]];
  mean /= (double)(2 * n);
  double v = 0.0;
  for (size_t t = 0; t < n; t++) {
    double da = fa[idx[t]] - mean, db = fb[idx[t]] - mean;
    v += da * da + db * db;
  }
  v /= (double)(2 * n - 1);
  for (size_t i = 0; i < k; i++) {
    const double *fab = y + (2 + i) * n;
    double s1 = 0.0, st = 0.0;
    for (size_t t = 0; t < n; t++) {
      size_t j = idx[t];
      /* f_B centred on the sample mean: the same expectation (the mean of
      ** f_ABi - f_A is zero) with far less variance when |E f| >> sd f */
      s1 += (fb[j] - mean) * (fab[j] - fa[j]);
      double d = fa[j] - fab[j];
      st += d * d;
    }
    S[i] = v > 0 ? s1 / (double)n / v : NAN;
    ST[i] = v > 0 ? st / (2.0 * (double)n) / v : NAN;
  }
  if (mean_out) *mean_out = mean;
  return v;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Percentile of sorted v (linear interpolation between order statistics). */
static double percentile(const double *v, size_t n, double q) {
  double h = q * (double)(n - 1);
  size_t lo = (size_t)floor(h);
  if (lo + 1 >= n) return v[n - 1];
  return v[lo] + (h - (double)lo) * (v[lo + 1] - v[lo]);
}

ds_status sid_sobol_indices(size_t k, size_t n, const double *y, size_t nboot, double confidence,
                            uint64_t seed, sid_sobol_result *res, ds_error *err) {
  assert(y && res);
  memset(res, 0, sizeof *res);
  if (k == 0 || n < 2) return ds_fail(err, DS_EINVAL, "Sobol indices need k >= 1 factors and n >= 2 base rows");
  if (!(confidence > 0 && confidence < 1)) return ds_fail(err, DS_EINVAL, "confidence must be between 0 and 1 (got %g)", confidence);
  size_t np = sid_sobol_points(k, n);
  for (size_t r = 0; r < np; r++)
    if (!isfinite(y[r])) {
      const char *which = r < n ? "A" : r < 2 * n ? "B" : "AB";
      return ds_fail(err, DS_EINVAL, "model value at sample point %zu (matrix %s) is not finite (%g)", r + 1, which, y[r]);
    }
  double *block = calloc(8 * k, sizeof *block);
  size_t *idx = malloc(n * sizeof *idx);
  double *boot = nboot ? malloc(nboot * 2 * k * sizeof *boot) : NULL, *col = nboot ? malloc(nboot * sizeof *col) : NULL;
  if (!block || !idx || (nboot && (!boot || !col))) {
    free(block), free(idx), free(boot), free(col);
    return ds_fail(err, DS_ENOMEM, "out of memory");
  }
  res->k = k, res->n = n, res->nboot = nboot, res->confidence = confidence;
  res->S = block, res->ST = block + k, res->S_lo = block + 2 * k, res->S_hi = block + 3 * k;
  res->ST_lo = block + 4 * k, res->ST_hi = block + 5 * k, res->S_se = block + 6 * k, res->ST_se = block + 7 * k;
  for (size_t t = 0; t < n; t++) idx[t] = t;
  res->variance = estimate(k, n, y, idx, res->S, res->ST, &res->mean);
  if (!(res->variance > 0)) {
    free(idx), free(boot), free(col);
    sid_sobol_result_free(res);
    return ds_fail(err, DS_EINVAL, "the model output does not vary over the sample: Sobol indices are undefined");
  }
  for (size_t i = 0; i < 6 * k; i++) block[2 * k + i] = NAN;
  if (nboot) {
    /* Resample whole rows (the A, B and AB_i values of one row stay
    ** together, as the estimators pair them). */
    doe_rng r;
    doe_rng_init(&r, seed, "sobol.bootstrap", 0);
    for (size_t b = 0; b < nboot; b++) {
      for (size_t t = 0; t < n; t++) idx[t] = doe_rng_below(&r, n);
      estimate(k, n, y, idx, boot + b * 2 * k, boot + b * 2 * k + k, NULL);
    }
    double lo_q = (1.0 - confidence) / 2.0, hi_q = 1.0 - lo_q;
    for (size_t q = 0; q < 2 * k; q++) {
      double m = 0.0, s2 = 0.0;
      for (size_t b = 0; b < nboot; b++) col[b] = boot[b * 2 * k + q], m += col[b];
      m /= (double)nboot;
      for (size_t b = 0; b < nboot; b++) s2 += (col[b] - m) * (col[b] - m);
      qsort(col, nboot, sizeof *col, cmp_double);
      size_t i = q % k;
      int total = q >= k;
      (total ? res->ST_lo : res->S_lo)[i] = percentile(col, nboot, lo_q);
      (total ? res->ST_hi : res->S_hi)[i] = percentile(col, nboot, hi_q);
      (total ? res->ST_se : res->S_se)[i] = nboot > 1 ? sqrt(s2 / (double)(nboot - 1)) : NAN;
    }
  }
  free(idx), free(boot), free(col);
  return DS_OK;
}

ds_status sid_sobol_run(size_t k, size_t n, const double *lo, const double *hi, sid_sobol_fn f,
                        void *ctx, uint64_t seed, size_t nboot, double confidence,
                        sid_sobol_result *res, ds_error *err) {
  assert(lo && hi && f && res);
  memset(res, 0, sizeof *res);
  if (k == 0 || n < 2) return ds_fail(err, DS_EINVAL, "Sobol indices need k >= 1 factors and n >= 2 base rows");
  size_t np = sid_sobol_points(k, n);
  double *u = malloc(np * k * sizeof *u), *y = malloc(np * sizeof *y);
  if (!u || !y) {
    free(u), free(y);
    return ds_fail(err, DS_ENOMEM, "out of memory for %zu Sobol sample points", np);
  }
  ds_status st = sid_sobol_sample(k, n, seed, u, err);
  if (st == DS_OK) {
    sid_sobol_scale(k, np, lo, hi, u);
    for (size_t r = 0; r < np; r++) y[r] = f(u + r * k, ctx);
    st = sid_sobol_indices(k, n, y, nboot, confidence, seed, res, err);
  }
  free(u), free(y);
  return st;
}
