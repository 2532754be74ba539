/*
** sobol.h — variance-based sensitivity: first-order and total Sobol indices
** by the Saltelli (2010) sampling scheme (matrices A, B and the k matrices
** AB_i = A with column i taken from B), the Saltelli (2010) estimator for
** the first-order and Jansen (1999) estimator for the total index, and
** percentile-bootstrap confidence intervals over the N sample rows.
**
** Two phases, so that the evaluations can be anything, including whole
** simulation runs on a campaign's threads and ranks:
**
**   1. sid_sobol_sample()  -> N (k + 2) points in (0,1)^k (map them to the
**                             factor ranges or distributions yourself, or
**                             use sid_sobol_scale() for uniform ranges)
**   2. the caller evaluates the model at every point, in any order
**   3. sid_sobol_indices() -> S_i, ST_i with confidence intervals
**
** sid_sobol_run() does all three for a C callback. Points are a pure
** function of (seed, row), so a point can be regenerated on any rank.
*/
#ifndef SID_SOBOL_H
#define SID_SOBOL_H

#include <stddef.h>
#include <stdint.h>

#include "ds_status.h"

/* N (k + 2): rows of the sample matrix. */
size_t sid_sobol_points(size_t k, size_t n);

/* Fills u (sid_sobol_points(k, n) x k, row-major) with uniform (0,1)
** numbers: rows [0, n) are A, [n, 2n) are B, rows [(2+i) n, (3+i) n) are
** AB_i (A with column i from B), i = 0..k-1. */
ds_status sid_sobol_sample(size_t k, size_t n, uint64_t seed, double *u, ds_error *err);

/* x = lo + u (hi - lo) column by column, in place, for `rows` rows. */
void sid_sobol_scale(size_t k, size_t rows, const double *lo, const double *hi, double *u);

typedef struct sid_sobol_result {
  size_t k, n, nboot;
  double confidence;         /* e.g. 0.95 */
  double mean, variance;     /* of f over A and B */
  double *S, *ST;            /* k each: first-order and total indices */
  double *S_lo, *S_hi, *ST_lo, *ST_hi;   /* percentile-bootstrap intervals */
  double *S_se, *ST_se;      /* bootstrap standard errors */
} sid_sobol_result;

/* y holds sid_sobol_points(k, n) model values in the order of the sample.
** nboot = 0 skips the bootstrap (intervals NaN). Fails on a non-finite y
** (naming the row) or zero variance. */
ds_status sid_sobol_indices(size_t k, size_t n, const double *y, size_t nboot, double confidence,
                            uint64_t seed, sid_sobol_result *res, ds_error *err);
void sid_sobol_result_free(sid_sobol_result *res);

/* One-call form over uniform ranges [lo_i, hi_i]. f returns NaN to fail. */
typedef double (*sid_sobol_fn)(const double *x, void *ctx);
ds_status sid_sobol_run(size_t k, size_t n, const double *lo, const double *hi, sid_sobol_fn f,
                        void *ctx, uint64_t seed, size_t nboot, double confidence,
                        sid_sobol_result *res, ds_error *err);

#endif
