/*
** sensors.c — anti-alias filter and noise magnitudes
** (sensors.h).
*/
#include "sensors.h"

#include <assert.h>
#include <math.h>

ds_status ds_aa_filter_design(ds_aa_filter *f, int order, double cutoff_hz, double rate_hz,
                              ds_error *err) {
  f->nsections = 0;
  f->cutoff_hz = cutoff_hz;
  f->rate_hz = rate_hz;
  if (order == 0) return DS_OK;
  if (order < 0 || order % 2 || order > 2 * DS_AA_MAX_SECTIONS)
    return ds_fail(err, DS_EINVAL, "anti-alias filter order must be 0, 2, 4, 6 or 8 (got %d)", order);
  if (!(cutoff_hz > 0 && cutoff_hz < 0.5 * rate_hz))
    return ds_fail(err, DS_EINVAL,
                   "anti-alias cut-off must lie between 0 and half the internal rate %g Hz (got %g Hz)",
                   rate_hz, cutoff_hz);
  /* Bilinear transform with the cut-off pre-warped: s = (1/K)(1 − z⁻¹)/(1 + z⁻¹). */
  double K = tan(M_PI * cutoff_hz / rate_hz);
  int n = order / 2;
  for (int k = 0; k < n; k++) {
    /* Normalised Butterworth quadratic factor s² + a s + 1, a = 2 cos(π(2k+1)/(2N)). */
    double a = 2 * cos(M_PI * (2 * k + 1) / (2.0 * order));
    double d0 = 1 + a * K + K * K;
    f->b[k][0] = K * K / d0;
    f->b[k][1] = 2 * K * K / d0;
    f->b[k][2] = K * K / d0;
    f->a[k][0] = (2 * K * K - 2) / d0;
    f->a[k][1] = (1 - a * K + K * K) / d0;
  }
  f->nsections = n;
  return DS_OK;
}

double ds_aa_filter_preroll(const ds_aa_filter *f) {
  if (f->nsections == 0) return 0;
  /* Slowest Butterworth pole: real part ωc sin(π/(2N)); 24 time constants. */
  int order = 2 * f->nsections;
  return 24.0 / (2 * M_PI * f->cutoff_hz * sin(M_PI / (2.0 * order)));
}

/* The cascade over x with NS sections, NS a constant where it is inlined
** (the switch below): the coefficients and the states stay in registers
** instead of being reloaded from the filter and the state arrays for every
** sample and section. The arithmetic is the same, in the same order. */
static inline __attribute__((always_inline)) void cascade(const ds_aa_filter *f, const double *x, size_t n,
                                                          size_t offset, size_t step, size_t nout, double *y,
                                                          const int NS) {
  double b0[DS_AA_MAX_SECTIONS], b1[DS_AA_MAX_SECTIONS], b2[DS_AA_MAX_SECTIONS];
  double a1[DS_AA_MAX_SECTIONS], a2[DS_AA_MAX_SECTIONS];
  double s1[DS_AA_MAX_SECTIONS], s2[DS_AA_MAX_SECTIONS];
  /* Transposed direct form II, started in the DC steady state of x[0] (each
  ** section has unit DC gain): s2 = (b2 − a2) x, s1 = (b1 − a1) x + s2. */
#pragma GCC unroll 4
  for (int k = 0; k < NS; k++) {
    b0[k] = f->b[k][0], b1[k] = f->b[k][1], b2[k] = f->b[k][2];
    a1[k] = f->a[k][0], a2[k] = f->a[k][1];
    s2[k] = (b2[k] - a2[k]) * x[0];
    s1[k] = (b1[k] - a1[k]) * x[0] + s2[k];
  }
  size_t next = offset, kout = 0;
  for (size_t i = 0; i < n && kout < nout; i++) {
    double v = x[i];
#pragma GCC unroll 4
    for (int k = 0; k < NS; k++) {
      double out = b0[k] * v + s1[k];
      s1[k] = b1[k] * v - a1[k] * out + s2[k];
      s2[k] = b2[k] * v - a2[k] * out;
      v = out;
    }
    if (i == next) {
      y[kout++] = v;
      next += step;
    }
  }
}

void ds_aa_filter_decimate(const ds_aa_filter *f, const double *x, size_t n, size_t offset,
                           size_t step, size_t nout, double *y) {
  if (f->nsections == 0) {
    for (size_t k = 0; k < nout; k++) y[k] = x[offset + k * step];
    return;
  }
  /* A constant channel (side force, roll and yaw of a pure pitch motion)
  ** passes a unit-DC-gain filter unchanged: skip the recursion. */
  size_t last = offset + (nout ? (nout - 1) * step : 0);
  int constant = 1;
  for (size_t i = 1; i <= last && i < n && constant; i++) constant = x[i] == x[0];
  if (constant) {
    for (size_t k = 0; k < nout; k++) y[k] = x[0];
    return;
  }
  assert(f->nsections >= 1 && f->nsections <= DS_AA_MAX_SECTIONS);
  switch (f->nsections) {
  case 1: cascade(f, x, n, offset, step, nout, y, 1); break;
  case 2: cascade(f, x, n, offset, step, nout, y, 2); break;
  case 3: cascade(f, x, n, offset, step, nout, y, 3); break;
  default: cascade(f, x, n, offset, step, nout, y, 4); break;
  }
}

double ds_noise_magnitude(const ds_noise_set *set, const char *name, double full_scale) {
  const ds_noise_source *s = ds_noise_find(set, name);
  if (!s) return 0;
  double base = s->fraction_of_full_scale > 0 ? s->fraction_of_full_scale * full_scale : s->sigma;
  return s->scale * base;
}
