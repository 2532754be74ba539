/*
** savgol.c — Savitzky–Golay filter (savgol.h). The coefficients are the
** rows of the least-squares pseudo-inverse of the window's Vandermonde
** matrix (abscissae scaled to [−1, 1] for conditioning), computed by QR
** (dgels) once per call; applying them is a correlation, O(n × window).
*/
#include "savgol.h"

#include <assert.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* coef[p * W + i]: weight of sample i of the window for the estimate at
** window position p (p = 0 .. W−1), derivative `deriv`, per sample^deriv. */
static ds_status coefficients(size_t W, int order, int deriv, double *coef, ds_error *err) {
  size_t m = (size_t)order + 1;
  double h = 0.5 * (double)(W - 1);
  double *V = malloc(W * m * sizeof *V);
  double *P = calloc(W * W, sizeof *P);
  if (!V || !P) {
    free(V);
    free(P);
    return ds_fail(err, DS_ENOMEM, "out of memory for a Savitzky-Golay window of %zu", W);
  }
  for (size_t i = 0; i < W; i++) {
    double u = ((double)i - h) / h, x = 1;
    for (size_t k = 0; k < m; k++, x *= u) V[k * W + i] = x;   /* column-major W × m */
  }
  for (size_t i = 0; i < W; i++) P[i * W + i] = 1;               /* identity right-hand sides */
  lapack_int info = LAPACKE_dgels(LAPACK_COL_MAJOR, 'N', (lapack_int)W, (lapack_int)m, (lapack_int)W, V,
                                  (lapack_int)W, P, (lapack_int)W);
  if (info) {
    free(V);
    free(P);
    return ds_fail(err, DS_ESOLVER, "LAPACK dgels failed for the Savitzky-Golay window (info %d)", (int)info);
  }
  /* P's first m rows: polynomial coefficients a_k = Σ_i P[i*W + k] z_i */
  for (size_t p = 0; p < W; p++) {
    double u = ((double)p - h) / h;
    for (size_t i = 0; i < W; i++) {
      double acc = 0;
      for (size_t k = (size_t)deriv; k < m; k++) {
        double f = 1;                                              /* k!/(k−d)! u^(k−d) */
        for (int j = 0; j < deriv; j++) f *= (double)(k - (size_t)j);
        acc += P[i * W + k] * f * pow(u, (double)(k - (size_t)deriv));
      }
      coef[p * W + i] = acc / pow(h, (double)deriv);             /* d/dx = (1/h) d/du */
    }
  }
  free(V);
  free(P);
  return DS_OK;
}

static ds_status check(size_t n, double dt, size_t window, int order, int deriv, ds_error *err) {
  if (window % 2 == 0 || window < 3) return ds_fail(err, DS_EINVAL, "window must be odd and at least 3 (got %zu)", window);
  if (order < 0 || (size_t)order >= window)
    return ds_fail(err, DS_EINVAL, "order must be 0 to window-1 = %zu (got %d)", window - 1, order);
  if (order > 12) return ds_fail(err, DS_EINVAL, "order %d is too high for a local fit (at most 12)", order);
  if (deriv < 0 || deriv > order)
    return ds_fail(err, DS_EINVAL, "derivative %d needs a polynomial order of at least %d (order is %d)", deriv, deriv,
                   order);
  if (n && window > n) return ds_fail(err, DS_EINVAL, "window of %zu samples is longer than the record (%zu)", window, n);
  if (!(dt > 0)) return ds_fail(err, DS_EINVAL, "sample interval must be positive (got %g s)", dt);
  return DS_OK;
}

ds_status sid_savgol(const double *z, size_t n, double dt, size_t window, int order, int deriv, double *out,
                     ds_error *err) {
  assert(z && out);
  /* check() skips the length test for n = 0 (the noise-gain call has no
  ** record); an empty record here would index z[n - W] */
  if (n == 0) return ds_fail(err, DS_EINVAL, "Savitzky-Golay smoothing of an empty record");
  ds_status st = check(n, dt, window, order, deriv, err);
  if (st) return st;
  size_t W = window, h = W / 2;
  double *coef = malloc(W * W * sizeof *coef);
  if (!coef) return ds_fail(err, DS_ENOMEM, "out of memory for a Savitzky-Golay window of %zu", W);
  st = coefficients(W, order, deriv, coef, err);
  if (st) {
    free(coef);
    return st;
  }
  double scale = 1.0 / pow(dt, (double)deriv);
  const double *c = coef + h * W;                                  /* centred row */
  for (size_t j = h; j + h < n; j++) {
    const double *zz = z + j - h;
    double acc = 0;
    for (size_t i = 0; i < W; i++) acc += c[i] * zz[i];
    out[j] = acc * scale;
  }
  for (size_t j = 0; j < h; j++) {                                 /* first window, off-centre */
    double a = 0, b = 0;
    const double *ca = coef + j * W, *cb = coef + (W - 1 - j) * W;
    for (size_t i = 0; i < W; i++) {
      a += ca[i] * z[i];
      b += cb[i] * z[n - W + i];
    }
    out[j] = a * scale;
    out[n - 1 - j] = b * scale;
  }
  free(coef);
  return DS_OK;
}

ds_status sid_savgol_noise_gain(size_t window, int order, int deriv, size_t p, double dt, double *gain,
                                ds_error *err) {
  ds_status st = check(0, dt, window, order, deriv, err);
  if (st) return st;
  if (p >= window) return ds_fail(err, DS_EINVAL, "position %zu is outside the window of %zu", p, window);
  double *coef = malloc(window * window * sizeof *coef);
  if (!coef) return ds_fail(err, DS_ENOMEM, "out of memory");
  st = coefficients(window, order, deriv, coef, err);
  if (!st) {
    double s = 0;
    for (size_t i = 0; i < window; i++) s += coef[p * window + i] * coef[p * window + i];
    *gain = sqrt(s) / pow(dt, (double)deriv);
  }
  free(coef);
  return st;
}
