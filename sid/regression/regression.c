/*
** regression.c — least squares with conventional and colour-corrected
** bounds (regression.h).
**
** QR path: X = QR by Householder (dgeqrf), θ = R⁻¹ Qᵀy (dormqr, dtrtrs),
** (XᵀX)⁻¹ = R⁻¹R⁻ᵀ, leverages h_ii = |row_i(X R⁻¹)|² for PRESS. Never forms
** XᵀX, whose condition number is the square of X's. SVD path: X = UΣVᵀ
** (dgesdd), singular values below rcond·σ_max dropped (minimum-norm θ).
*/
#include "regression.h"

#include <assert.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <kiss_fftr.h>

#include "formula.h"

void sid_regression_defaults(sid_regression_options *o) {
  memset(o, 0, sizeof *o);
  o->colored_bounds = 1;
  o->solver = SID_SOLVER_QR;
  o->rcond = 1e-10;
}

void sid_ls_result_free(sid_ls_result *res) {
  free(res->theta);
  free(res->xtx_inv);
  free(res->cov);
  free(res->cov_colored);
  free(res->residual);
  memset(res, 0, sizeof *res);
}

static const char *label_of(const char *const *labels, size_t j, char *buf, size_t size) {
  if (labels && labels[j]) return labels[j];
  snprintf(buf, size, "column %zu", j + 1);
  return buf;
}

typedef double v2d __attribute__((vector_size(16)));
/* Compiled for AVX2 and for the baseline, the one to run picked at load
** time: the four-sample vectors are one register there and two here. No
** fused multiply-add in either (AVX2 does not enable it): the same bits. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define REG_HOT __attribute__((target_clones("avx2", "default")))
#else
#define REG_HOT
#endif
typedef double v4d __attribute__((vector_size(32)));

/* h_i = Σ_k (Σ_{j≤k} x_j(i) R⁻¹_jk)², Q's row norms: for each sample the
** columns of Q and their squares summed in the order k = 0..p−1, j = 0..k
** (the order of a column-at-a-time pass, so the same numbers), in one pass
** over the samples, four at a time in vector registers. */
REG_HOT static void leverages(const double *X, size_t n, size_t p, const double *Rinv, double *restrict h) {
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    v4d hh = { 0, 0, 0, 0 };
    for (size_t k = 0; k < p; k++) {
      v4d col = { 0, 0, 0, 0 };
      for (size_t j = 0; j <= k; j++) {
        v4d x;
        memcpy(&x, X + j * n + i, sizeof x);
        col += x * Rinv[k * p + j];
      }
      hh += col * col;
    }
    memcpy(h + i, &hh, sizeof hh);
  }
  for (; i < n; i++) {
    double hi = 0;
    for (size_t k = 0; k < p; k++) {
      double col = 0;
      for (size_t j = 0; j <= k; j++) col += X[j * n + i] * Rinv[k * p + j];
      hi += col * col;
    }
    h[i] = hi;
  }
}

/* QR solve; fills theta, xtx_inv and leverages h (n). */
static ds_status solve_qr(const double *X, const double *y, size_t n, size_t p, const char *const *labels,
                          double rcond, int finite, double *theta, double *xtx_inv, double *h, ds_error *err) {
  assert(X && y && theta && xtx_inv && p >= 1 && n > p);   /* sid_ls_fit refused the rest */
  ds_status st = DS_OK;
  double *A = malloc(n * p * sizeof *A);
  double *qty = malloc(n * sizeof *qty);
  double *tau = malloc(p * sizeof *tau);
  double *Rinv = calloc(p * p, sizeof *Rinv);
  if (!A || !qty || !tau || !Rinv) {
    st = ds_fail(err, DS_ENOMEM, "out of memory in least squares (%zu × %zu)", n, p);
    goto done;
  }
  memcpy(A, X, n * p * sizeof *A);
  memcpy(qty, y, n * sizeof *qty);
  /* finite (X and y checked by the caller, as sid_regression's formula
  ** evaluation does): the _work forms, with the workspace LAPACKE's own
  ** wrappers would query and allocate — the same LAPACK calls, the same
  ** numbers, without the wrappers' NaN scan of X, which would repeat that
  ** check (a tenth of a forced-oscillation run's least squares). Otherwise
  ** the wrappers, whose scan reports a NaN as LAPACK's info. */
  double wq = 0;
  lapack_int info = finite ? LAPACKE_dgeqrf_work(LAPACK_COL_MAJOR, (lapack_int)n, (lapack_int)p, A, (lapack_int)n, tau, &wq, -1)
                           : LAPACKE_dgeqrf(LAPACK_COL_MAJOR, (lapack_int)n, (lapack_int)p, A, (lapack_int)n, tau);
  if (info == 0 && finite) {
    lapack_int lwork = (lapack_int)wq;
    double *wg = malloc((size_t)(lwork > 1 ? lwork : 1) * sizeof *wg);
    info = wg ? LAPACKE_dgeqrf_work(LAPACK_COL_MAJOR, (lapack_int)n, (lapack_int)p, A, (lapack_int)n, tau, wg, lwork)
              : LAPACK_WORK_MEMORY_ERROR;
    free(wg);
  }
  if (info) {
    st = ds_fail(err, DS_ESOLVER, "LAPACK dgeqrf failed (info %d)", (int)info);
    goto done;
  }
  /* Rank: |R_jj| is the norm of column j's part orthogonal to columns 0..j-1
  ** (scaled by that column's norm to be independent of units). */
  for (size_t j = 0; j < p; j++) {
    double cn = 0;
    for (size_t i = 0; i < n; i++) cn += X[j * n + i] * X[j * n + i];
    cn = sqrt(cn);
    if (!(fabs(A[j * n + j]) > rcond * cn) || cn == 0) {
      char b[32];
      st = ds_fail(err, DS_EINVAL,
                   "regressor '%s' is %s the other regressors: the parameters cannot be "
                   "separated (use more varied data, drop a term, or solver = \"svd\")",
                   label_of(labels, j, b, sizeof b), cn == 0 ? "identically zero, collinear with" : "a linear combination of");
      goto done;
    }
  }
  info = finite ? LAPACKE_dormqr_work(LAPACK_COL_MAJOR, 'L', 'T', (lapack_int)n, 1, (lapack_int)p, A, (lapack_int)n, tau,
                                      qty, (lapack_int)n, &wq, -1)
                : LAPACKE_dormqr(LAPACK_COL_MAJOR, 'L', 'T', (lapack_int)n, 1, (lapack_int)p, A, (lapack_int)n, tau, qty,
                                 (lapack_int)n);
  if (info == 0 && finite) {
    lapack_int lwork = (lapack_int)wq;
    double *wo = malloc((size_t)(lwork > 1 ? lwork : 1) * sizeof *wo);
    info = wo ? LAPACKE_dormqr_work(LAPACK_COL_MAJOR, 'L', 'T', (lapack_int)n, 1, (lapack_int)p, A, (lapack_int)n, tau,
                                    qty, (lapack_int)n, wo, lwork)
              : LAPACK_WORK_MEMORY_ERROR;
    free(wo);
  }
  if (info) {
    st = ds_fail(err, DS_ESOLVER, "LAPACK dormqr failed (info %d)", (int)info);
    goto done;
  }
  memcpy(theta, qty, p * sizeof *theta);
  info = LAPACKE_dtrtrs(LAPACK_COL_MAJOR, 'U', 'N', 'N', (lapack_int)p, 1, A, (lapack_int)n, theta, (lapack_int)p);
  if (info) {
    st = ds_fail(err, DS_ESOLVER, "LAPACK dtrtrs failed (info %d)", (int)info);
    goto done;
  }
  for (size_t j = 0; j < p; j++)
    for (size_t i = 0; i <= j; i++) Rinv[j * p + i] = A[j * n + i];
  info = LAPACKE_dtrtri(LAPACK_COL_MAJOR, 'U', 'N', (lapack_int)p, Rinv, (lapack_int)p);
  if (info) {
    st = ds_fail(err, DS_ESOLVER, "LAPACK dtrtri failed (info %d)", (int)info);
    goto done;
  }
  /* (XᵀX)⁻¹ = R⁻¹ R⁻ᵀ */
  for (size_t a = 0; a < p; a++)
    for (size_t b = 0; b < p; b++) {
      double s = 0;
      for (size_t k = (a > b ? a : b); k < p; k++) s += Rinv[k * p + a] * Rinv[k * p + b];
      xtx_inv[b * p + a] = s;
    }
  /* leverages: h_i = |x_i R⁻¹|², the thin Q's row norms */
  if (h) leverages(X, n, p, Rinv, h);
done:
  free(A);
  free(qty);
  free(tau);
  free(Rinv);
  return st;
}

/* SVD solve (truncated at rcond·σ_max); *rank gets the rank kept. */
static ds_status solve_svd(const double *X, const double *y, size_t n, size_t p, double rcond, double *theta,
                           double *xtx_inv, double *h, int *rank, ds_error *err) {
  assert(X && y && theta && xtx_inv && rank && p >= 1 && n > p);
  ds_status st = DS_OK;
  double *A = malloc(n * p * sizeof *A);
  double *s = malloc(p * sizeof *s);
  double *VT = malloc(p * p * sizeof *VT);
  double *uty = calloc(p, sizeof *uty);
  if (!A || !s || !VT || !uty) {
    st = ds_fail(err, DS_ENOMEM, "out of memory in least squares (%zu × %zu)", n, p);
    goto done;
  }
  memcpy(A, X, n * p * sizeof *A);
  /* jobz 'O': U overwrites A (n×p), Vᵀ in VT */
  lapack_int info = LAPACKE_dgesdd(LAPACK_COL_MAJOR, 'O', (lapack_int)n, (lapack_int)p, A, (lapack_int)n, s, NULL,
                                   (lapack_int)n, VT, (lapack_int)p);
  if (info) {
    st = ds_fail(err, DS_ESOLVER, "LAPACK dgesdd failed to converge (info %d)", (int)info);
    goto done;
  }
  int r = 0;
  for (size_t k = 0; k < p; k++)
    if (s[k] > rcond * s[0]) r++;
  *rank = r;
  for (int k = 0; k < r; k++) {
    double acc = 0;
    const double *u = A + (size_t)k * n;
    for (size_t i = 0; i < n; i++) acc += u[i] * y[i];
    uty[k] = acc / s[k];
  }
  for (size_t j = 0; j < p; j++) {
    double acc = 0;
    for (int k = 0; k < r; k++) acc += VT[j * p + (size_t)k] * uty[k];
    theta[j] = acc;
  }
  for (size_t a = 0; a < p; a++)
    for (size_t b = 0; b < p; b++) {
      double acc = 0;
      for (int k = 0; k < r; k++) acc += VT[a * p + (size_t)k] * VT[b * p + (size_t)k] / (s[k] * s[k]);
      xtx_inv[b * p + a] = acc;
    }
  if (h) {
    for (size_t i = 0; i < n; i++) h[i] = 0;
    for (int k = 0; k < r; k++) {
      const double *u = A + (size_t)k * n;
      for (size_t i = 0; i < n; i++) h[i] += u[i] * u[i];
    }
  }
done:
  free(A);
  free(s);
  free(VT);
  free(uty);
  return st;
}

/* The automatic lag window: where an AR(1) process with the residuals'
** lag-one correlation has decayed to 10⁻³ (see regression.h for why). */
static size_t auto_lag(const double *v, const size_t *run_start, size_t nruns) {
  double r0 = 0, r1 = 0;
  for (size_t r = 0; r < nruns; r++)
    for (size_t i = run_start[r]; i < run_start[r + 1]; i++) {
      r0 += v[i] * v[i];
      if (i + 1 < run_start[r + 1]) r1 += v[i] * v[i + 1];
    }
  double rho = r0 > 0 ? r1 / r0 : 0;
  size_t m = 8;
  if (rho > 0.42) { /* 0.42^8 ≈ 1e-3 */
    double lag = rho < 1 ? log(1e-3) / log(rho) : HUGE_VAL;
    m = lag < 1e9 ? (size_t)ceil(lag) : (size_t)1e9;
  }
  return m;
}

/* One run's middle matrix Σ_{|k|≤m} R_vv(k) C(k) in the time domain: R_vv
** at lags 0..m, each column filtered by the even kernel R_vv(|k|) (u_b(i) =
** Σ_k R_vv(k) x_b(i+k), zero outside the run), then M_ab += Σ_i x_a(i)
** u_b(i). The same double sum as the FFTs' (Parseval), in O(N m p) instead
** of p + 3 transforms of length L ≥ N + m: for the automatic window (m ≈ 8
** on white residuals) a tenth of the work. r and u are scratch (m + 1 and
** N). The two agree to rounding (relative ~1e-15, tests/c/test_regression.c).
** Each sum is added in the order of the plain loops (lag by lag, sample by
** sample), so the loops' shapes, chosen for the vector registers, do not
** move a bit. */
/* u(j) of middle_direct for a sample near the run's ends: each lag's two
** sides, or the one inside the run, in increasing lag order. */
static double lag_filter_edge(const double *xb, size_t nr, const double *r, size_t m, size_t j) {
  double s = r[0] * xb[j];
  for (size_t k = 1; k <= m; k++) {
    const int left = j >= k, right = j + k < nr;
    if (left && right) s += r[k] * (xb[j + k] + xb[j - k]);
    else if (right) s += r[k] * xb[j + k];
    else if (left) s += r[k] * xb[j - k];
  }
  return s;
}

REG_HOT static void middle_direct(const double *X, const double *v, size_t n, size_t p, size_t a0, size_t nr, size_t m,
                          double *r, double *restrict u, double *M) {
  assert(m < nr);
  const double *vr = v + a0;
  /* R_vv at lags 0..m, eight lags a pass over the samples: lag k's
  ** products still summed from i = 0 up (the vector lanes hold
  ** neighbouring lags), then each lag's last samples one by one */
  for (size_t k0 = 0; k0 <= m; k0 += 8) {
    v4d acc0 = { 0, 0, 0, 0 }, acc1 = { 0, 0, 0, 0 };
    const size_t imain = nr > k0 + 7 ? nr - (k0 + 7) : 0;   /* i + k0 + 7 < nr */
    for (size_t i = 0; i < imain; i++) {
      const double vi = vr[i];
      v4d w0, w1;
      memcpy(&w0, vr + i + k0, sizeof w0);
      memcpy(&w1, vr + i + k0 + 4, sizeof w1);
      acc0 += vi * w0;
      acc1 += vi * w1;
    }
    for (size_t l = 0; l < 8 && k0 + l <= m; l++) {
      const size_t k = k0 + l;
      double s = l < 4 ? acc0[l] : acc1[l - 4];
      for (size_t i = imain; i + k < nr; i++) s += vr[i] * vr[i + k];
      r[k] = s / (double)nr;
    }
  }
  const size_t mid_lo = m, mid_hi = nr > m ? nr - m : 0;   /* i − m ≥ 0 and i + m < nr: every lag both sides */
  /* the vector loop's end: u is set on [mid_lo, mid_end) there */
  const size_t mid_end = mid_hi > mid_lo ? mid_lo + (mid_hi - mid_lo) / 4 * 4 : mid_lo;
  const size_t skip_lo = mid_end > mid_lo ? mid_lo : nr, skip_hi = mid_end > mid_lo ? mid_end : nr;
  for (size_t b = 0; b < p; b++) {
    const double *restrict xb = X + b * n + a0;
    /* u(i) = R(0) x(i) + Σ_{k=1..m} R(k) (x(i+k) + x(i−k)), the lags added
    ** in increasing order, a side outside the run left out. Inside, four
    ** samples at a time, sixteen lags a pass (their R(k) in vector
    ** registers) */
    for (size_t i = mid_lo; i < mid_end; i += 4) {
      v4d x0, acc;
      memcpy(&x0, xb + i, sizeof x0);
      acc = r[0] * x0;
      memcpy(u + i, &acc, sizeof acc);
    }
    for (size_t k0 = 1; k0 <= m; k0 += 16) {
      const size_t kn = m + 1 - k0 < 16 ? m + 1 - k0 : 16;
      v4d rr[16];
      for (size_t q = 0; q < kn; q++) rr[q] = (v4d){ r[k0 + q], r[k0 + q], r[k0 + q], r[k0 + q] };
      for (size_t i = mid_lo; i < mid_end; i += 4) {
        v4d acc;
        memcpy(&acc, u + i, sizeof acc);
        const double *xr = xb + i + k0, *xl = xb + i - k0;
        size_t q = 0;
        for (; q + 2 <= kn; q += 2) {
          v4d e0, c0, e1, c1;
          memcpy(&e0, xr + q, sizeof e0);
          memcpy(&c0, xl - q, sizeof c0);
          memcpy(&e1, xr + q + 1, sizeof e1);
          memcpy(&c1, xl - q - 1, sizeof c1);
          acc += rr[q] * (e0 + c0);
          acc += rr[q + 1] * (e1 + c1);
        }
        for (; q < kn; q++) {
          v4d e, c;
          memcpy(&e, xr + q, sizeof e);
          memcpy(&c, xl - q, sizeof c);
          acc += rr[q] * (e + c);
        }
        memcpy(u + i, &acc, sizeof acc);
      }
    }
    /* the edges (and a run too short for the vector loop), sample by sample */
    for (size_t j = 0; j < skip_lo; j++) u[j] = lag_filter_edge(xb, nr, r, m, j);
    for (size_t j = skip_hi; j < nr; j++) u[j] = lag_filter_edge(xb, nr, r, m, j);
    for (size_t a = 0; a <= b; a++) {
      const double *xa = X + a * n + a0;
      double acc = 0;
      for (size_t i2 = 0; i2 < nr; i2++) acc += xa[i2] * u[i2];
      M[b * p + a] += acc;
      if (a != b) M[a * p + b] += acc;
    }
  }
}

/* Rough operation counts of the two ways to one run's middle matrix: the
** time domain's (m + 1) N + p N (m + 1) + p² N / 2 multiply-adds against
** p + 3 real FFTs of length L (~2.5 L log2 L each, kissfft's radix-4/2
** work measured by callgrind) plus the p² L / 4 spectral products. */
static int direct_is_cheaper(size_t nr, size_t m, size_t p, int L) {
  double direct = (double)(m + 1) * (double)nr * (1.0 + (double)p) + 0.5 * (double)(p * p) * (double)nr;
  double fft = (double)(p + 3) * 2.5 * L * log2((double)L) + 0.25 * (double)(p * p) * L;
  return direct < fft;
}

ds_status sid_colored_covariance(const double *X, const double *v, size_t n, size_t p,
                                 const size_t *run_start, size_t nruns, const double *xtx_inv,
                                 size_t max_lag, double *cov, size_t *lag_used, ds_error *err) {
  size_t one_run[2] = { 0, n };
  if (!run_start) {
    run_start = one_run;
    nruns = 1;
  }
  double *M = calloc(p * p, sizeof *M);
  if (!M) return ds_fail(err, DS_ENOMEM, "out of memory in the colour correction");
  ds_status st = DS_OK;
  size_t maxrun = 0;
  for (size_t r = 0; r < nruns; r++)
    if (run_start[r + 1] - run_start[r] > maxrun) maxrun = run_start[r + 1] - run_start[r];
  /* One FFT length for all runs, set by the longest. */
  if (max_lag == 0) max_lag = auto_lag(v, run_start, nruns);
  if (max_lag > maxrun - 1) max_lag = maxrun - 1;
  if (lag_used) *lag_used = max_lag;
  /* Circular correlations of records zero-padded to L equal the linear ones
  ** for lags |k| <= L − N, and R_vv is zero beyond max_lag: L ≥ N + max_lag
  ** suffices (about N, not 2N, for the automatic window). */
  int L = kiss_fftr_next_fast_size_real((int)(maxrun + max_lag + 1));
  size_t nf = (size_t)L / 2 + 1;
  kiss_fftr_cfg cfg = NULL;
  double *buf = malloc((size_t)L * sizeof *buf);
  double *pv = malloc(nf * sizeof *pv);                      /* |V(f)|² × weight */
  kiss_fft_cpx *F = NULL;                                    /* column spectra */
  kiss_fft_cpx *tmp = malloc(nf * sizeof *tmp);
  if (!buf || !pv || !tmp) {
    st = ds_fail(err, DS_ENOMEM, "out of memory in the colour correction (FFT length %d)", L);
    goto done;
  }
  for (size_t r = 0; r < nruns; r++) {
    size_t a0 = run_start[r], nr = run_start[r + 1] - a0;
    if (nr == 0) continue;
    size_t m = max_lag < nr - 1 ? max_lag : nr - 1;
    if (direct_is_cheaper(nr, m, p, L)) {
      /* buf (L ≥ N + m) holds the filtered column, pv (≥ m + 1 when the
      ** direct way is cheaper, which needs m < L / 2) the correlations */
      assert(m + 1 <= nf);
      middle_direct(X, v, n, p, a0, nr, m, pv, buf, M);
      continue;
    }
    if (!cfg) {
      cfg = kiss_fftr_alloc(L, 0, NULL, NULL);
      F = malloc(nf * p * sizeof *F);
      if (!cfg || !F) {
        st = ds_fail(err, DS_ENOMEM, "out of memory in the colour correction (FFT length %d)", L);
        goto done;
      }
    }
    memset(buf, 0, (size_t)L * sizeof *buf);
    memcpy(buf, v + a0, nr * sizeof *buf);
    kiss_fftr(cfg, buf, tmp);
    /* weights: bins 0 and L/2 appear once in the full spectrum, others twice
    ** (f and L−f are conjugate); 1/(L·N) from Parseval and R_vv's 1/N */
    double scale = 1.0 / ((double)L * (double)nr);
    for (size_t f = 0; f < nf; f++) pv[f] = tmp[f].r * tmp[f].r + tmp[f].i * tmp[f].i;
    if (max_lag < nr - 1) {
      /* lag window: inverse FFT of |V|² is L·N·R_vv(k) for k = 0..L−1
      ** (circular, lag −k at L−k); zero it beyond ±max_lag and transform
      ** back. The result is real and even; with the window it may dip
      ** slightly below zero at some frequencies, which is kept (the sum is
      ** still the lag-windowed double sum, exactly). */
      /* |V|² is real and even in f, so its inverse DFT is its forward DFT
      ** over L: one forward plan serves both directions */
      for (size_t f = 0; f < nf; f++) buf[f] = pv[f];
      for (size_t f = nf; f < (size_t)L; f++) buf[f] = pv[(size_t)L - f];
      kiss_fftr(cfg, buf, tmp);                      /* tmp[k].r = L·N·R_vv(k) */
      for (size_t k = 0; k < nf; k++) buf[k] = k <= max_lag ? tmp[k].r : 0;
      for (size_t k = nf; k < (size_t)L; k++) buf[k] = (size_t)L - k <= max_lag ? tmp[(size_t)L - k].r : 0;
      kiss_fftr(cfg, buf, tmp);
      for (size_t f = 0; f < nf; f++) pv[f] = tmp[f].r / (double)L;
    }
    for (size_t f = 0; f < nf; f++) pv[f] *= ((f == 0 || f == nf - 1) ? 1.0 : 2.0) * scale;
    for (size_t j = 0; j < p; j++) {
      memset(buf, 0, (size_t)L * sizeof *buf);
      memcpy(buf, X + j * n + a0, nr * sizeof *buf);
      kiss_fftr(cfg, buf, F + j * nf);
    }
    for (size_t a = 0; a < p; a++)
      for (size_t b = a; b < p; b++) {
        const kiss_fft_cpx *fa = F + a * nf, *fb = F + b * nf;
        double acc = 0;
        for (size_t f = 0; f < nf; f++) acc += pv[f] * (fa[f].r * fb[f].r + fa[f].i * fb[f].i);
        M[b * p + a] += acc;
        if (a != b) M[a * p + b] += acc;
      }
  }
  /* Cov = (XᵀX)⁻¹ M (XᵀX)⁻¹ */
  for (size_t a = 0; a < p; a++)
    for (size_t b = 0; b < p; b++) {
      double acc = 0;
      for (size_t k = 0; k < p; k++) {
        double mk = 0;
        for (size_t l = 0; l < p; l++) mk += M[l * p + k] * xtx_inv[b * p + l];
        acc += xtx_inv[k * p + a] * mk;
      }
      cov[b * p + a] = acc;
    }
done:
  kiss_fftr_free(cfg);
  free(buf);
  free(pv);
  free(F);
  free(tmp);
  free(M);
  return st;
}

/* sid_ls_fit; finite: the caller has checked that X and y are finite. */
static ds_status ls_fit(const double *X, const double *y, size_t n, size_t p, const size_t *run_start, size_t nruns,
                        int has_intercept, const char *const *labels, const sid_regression_options *opt, int finite,
                        sid_ls_result *res, ds_error *err) {
  sid_regression_options defaults;
  if (!opt) {
    sid_regression_defaults(&defaults);
    opt = &defaults;
  }
  memset(res, 0, sizeof *res);
  if (p == 0) return ds_fail(err, DS_EINVAL, "least squares needs at least one regressor");
  if (n <= p)
    return ds_fail(err, DS_EINVAL, "%zu samples cannot determine %zu parameters (need more samples than parameters)",
                   n, p);
  res->n = n;
  res->p = p;
  res->rank = (int)p;
  res->theta = malloc(p * sizeof *res->theta);
  res->xtx_inv = malloc(p * p * sizeof *res->xtx_inv);
  res->cov = malloc(p * p * sizeof *res->cov);
  res->residual = malloc(n * sizeof *res->residual);
  double *h = malloc(n * sizeof *h);
  if (opt->colored_bounds) res->cov_colored = malloc(p * p * sizeof *res->cov_colored);
  ds_status st = DS_OK;
  if (!res->theta || !res->xtx_inv || !res->cov || !res->residual || !h ||
      (opt->colored_bounds && !res->cov_colored)) {
    st = ds_fail(err, DS_ENOMEM, "out of memory in least squares (%zu × %zu)", n, p);
    goto fail;
  }
  double rcond = opt->rcond > 0 ? opt->rcond : 1e-10;
  if (opt->solver == SID_SOLVER_SVD)
    st = solve_svd(X, y, n, p, rcond, res->theta, res->xtx_inv, h, &res->rank, err);
  else
    st = solve_qr(X, y, n, p, labels, rcond, finite, res->theta, res->xtx_inv, h, err);
  if (st) goto fail;

  /* residuals from the data (not from Qᵀy) so they are exact to rounding */
  double ybar = 0;
  for (size_t i = 0; i < n; i++) ybar += y[i];
  ybar /= (double)n;
  memcpy(res->residual, y, n * sizeof *res->residual);
  for (size_t j = 0; j < p; j++) {
    double t = res->theta[j];
    const double *xj = X + j * n;
    for (size_t i = 0; i < n; i++) res->residual[i] -= xj[i] * t;
  }
  double sse = 0, sst = 0, syy = 0, press = 0;
  for (size_t i = 0; i < n; i++) {
    double v = res->residual[i];
    sse += v * v;
    sst += (y[i] - ybar) * (y[i] - ybar);
    syy += y[i] * y[i];
    /* PRESS: the residual sample i would have if it were left out */
    double d = 1.0 - h[i];
    press += d > 1e-14 ? (v / d) * (v / d) : HUGE_VAL;
  }
  size_t k = (size_t)res->rank;
  res->sse = sse;
  res->sst = sst;
  res->s2 = sse / (double)(n - k);
  res->r2 = sst > 0 ? 1.0 - sse / sst : NAN;
  if (has_intercept)
    res->f = k > 1 ? ((sst - sse) / (double)(k - 1)) / res->s2 : NAN;
  else
    res->f = ((syy - sse) / (double)k) / res->s2;
  res->press = press;
  /* Morelli's PSE: mean squared fit error plus a penalty σ²_max p/N, with
  ** σ²_max = the variance of the response about its mean (the residual
  ** variance of the constant model, an upper bound for any model) */
  res->pse = sse / (double)n + (sst / (double)n) * (double)k / (double)n;
  for (size_t i = 0; i < p * p; i++) res->cov[i] = res->s2 * res->xtx_inv[i];
  if (opt->colored_bounds) {
    st = sid_colored_covariance(X, res->residual, n, p, run_start, nruns, res->xtx_inv, opt->max_lag,
                                res->cov_colored, &res->max_lag, err);
    if (st) goto fail;
  }
  free(h);
  return DS_OK;
fail:
  free(h);
  sid_ls_result_free(res);
  return st;
}

ds_status sid_ls_fit(const double *X, const double *y, size_t n, size_t p, const size_t *run_start,
                     size_t nruns, int has_intercept, const char *const *labels,
                     const sid_regression_options *opt, sid_ls_result *res, ds_error *err) {
  return ls_fit(X, y, n, p, run_start, nruns, has_intercept, labels, opt, 0, res, err);
}

ds_status sid_regression_matrix(const sid_formula *f, const ds_dataset *const *runs, size_t nruns,
                                double **Xout, double **yout, size_t **run_out, size_t *nout,
                                ds_error *err) {
  *Xout = NULL;
  *yout = NULL;
  *run_out = NULL;
  if (nruns == 0) return ds_fail(err, DS_EINVAL, "regression needs at least one data set");
  size_t p = sid_formula_nterms(f);
  size_t *rs = malloc((nruns + 1) * sizeof *rs);
  if (!rs) return ds_fail(err, DS_ENOMEM, "out of memory");
  rs[0] = 0;
  for (size_t r = 0; r < nruns; r++) rs[r + 1] = rs[r] + runs[r]->nsamples;
  size_t n = rs[nruns];
  double *X = malloc((n ? n : 1) * p * sizeof *X);
  double *y = malloc((n ? n : 1) * sizeof *y);
  if (!X || !y) {
    free(rs);
    free(X);
    free(y);
    return ds_fail(err, DS_ENOMEM, "out of memory building the regressors (%zu samples × %zu)", n, p);
  }
  ds_status st = DS_OK;
  for (size_t r = 0; r < nruns && !st; r++) {
    st = sid_formula_eval_response(f, runs[r], y + rs[r], err);
    for (size_t j = 0; j < p && !st; j++) st = sid_formula_eval_term(f, j, runs[r], X + j * n + rs[r], err);
    if (st && nruns > 1) ds_error_prefix(err, "data set %zu of %zu: ", r + 1, nruns);
  }
  if (st) {
    free(rs);
    free(X);
    free(y);
    return st;
  }
  *Xout = X;
  *yout = y;
  *run_out = rs;
  *nout = n;
  return DS_OK;
}

ds_status sid_regression(const ds_dataset *const *runs, size_t nruns, const char *formula,
                         const sid_regression_options *opt, sid_estimate *e, ds_error *err) {
  sid_formula *f = sid_formula_parse(formula, err);
  if (!f) return err ? err->status : DS_EINVAL;
  double *X = NULL, *y = NULL;
  size_t *rs = NULL, n = 0;
  sid_ls_result res = { 0 };
  ds_status st = sid_regression_matrix(f, runs, nruns, &X, &y, &rs, &n, err);
  if (st) goto done;
  size_t p = sid_formula_nterms(f);
  const char *labels[SID_FORMULA_MAX_TERMS] = { 0 };
  for (size_t j = 0; j < p; j++) labels[j] = sid_formula_term_label(f, j);
  /* every response and term value was checked finite by the formula's evaluation */
  st = ls_fit(X, y, n, p, rs, nruns, sid_formula_has_intercept(f), labels, opt, 1, &res, err);
  if (st) goto done;
  if (p > SID_MAX_PARAMS) {
    st = ds_fail(err, DS_EINVAL, "a formula may have at most %d terms", SID_MAX_PARAMS);
    goto done;
  }
  snprintf(e->model, sizeof e->model, "%s", formula);
  e->nparams = 0;
  for (size_t j = 0; j < p; j++) {
    sid_param *pr = sid_estimate_add(e, sid_formula_param_name(f, j));
    snprintf(pr->regressor, sizeof pr->regressor, "%s", labels[j]);
    pr->value = res.theta[j];
    pr->std_error = sqrt(res.cov[j * p + j]);
    /* a lag-windowed estimate can in principle lose positive definiteness;
    ** a negative variance is reported as not computed rather than hidden */
    if (res.cov_colored) pr->std_error_colored = res.cov_colored[j * p + j] >= 0 ? sqrt(res.cov_colored[j * p + j]) : NAN;
  }
  e->nsamples = n;
  e->fit_error = sqrt(res.s2);
  e->r2 = res.r2;
  e->f_statistic = res.f;
  e->press = res.press;
  e->pse = res.pse;
  free(e->correlation);
  e->correlation = malloc(p * p * sizeof *e->correlation);
  if (e->correlation)
    for (size_t a = 0; a < p; a++)
      for (size_t b = 0; b < p; b++) {
        double d = sqrt(res.cov[a * p + a] * res.cov[b * p + b]);
        e->correlation[a * p + b] = d > 0 ? res.cov[b * p + a] / d : (a == b ? 1.0 : 0.0);
      }
  if (res.rank < (int)p)
    snprintf(e->message, sizeof e->message,
             "rank deficient: %d of %zu parameters determined (minimum-norm solution); bounds are not meaningful",
             res.rank, p);
  /* truth: the first data set that carries a truth value for the parameter */
  for (size_t r = nruns; r-- > 0;) sid_estimate_set_truth(e, runs[r]);
done:
  sid_ls_result_free(&res);
  free(X);
  free(y);
  free(rs);
  sid_formula_free(f);
  return st;
}
