/*
** kalman.c — extended Kalman filter and Rauch–Tung–Striebel smoother
** (kalman.h). Covariance update in Joseph form, which stays symmetric and
** positive definite with the rounding of long records.
*/
#include "kalman.h"

#include <assert.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* C = A B (A m×k, B k×n), or A Bᵀ when bt (B n×k). */
static void mul(size_t m, size_t k, size_t n, const double *A, const double *B, int bt, double *C) {
  for (size_t i = 0; i < m; i++)
    for (size_t j = 0; j < n; j++) {
      double s = 0;
      for (size_t l = 0; l < k; l++) s += A[i * k + l] * (bt ? B[j * k + l] : B[l * n + j]);
      C[i * n + j] = s;
    }
}

static void symmetrise(size_t n, double *P) {
  for (size_t i = 0; i < n; i++)
    for (size_t j = i + 1; j < n; j++) P[i * n + j] = P[j * n + i] = 0.5 * (P[i * n + j] + P[j * n + i]);
}

/* Solves S X = B for X (S n×n SPD, overwritten by its factor; B n×nrhs). */
static int chol_solve(size_t n, double *S, size_t nrhs, double *B) {
  if (LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', (lapack_int)n, S, (lapack_int)n) != 0) return -1;
  if (LAPACKE_dpotrs(LAPACK_ROW_MAJOR, 'L', (lapack_int)n, (lapack_int)nrhs, S, (lapack_int)n, B, (lapack_int)nrhs) != 0)
    return -1;
  return 0;
}

void sid_kf_result_free(sid_kf_result *r) {
  if (!r) return;
  free(r->x_filtered);
  free(r->P_filtered);
  free(r->x_smoothed);
  free(r->P_smoothed);
  free(r->gain);
  free(r->x_predicted);
  free(r->P_predicted);
  memset(r, 0, sizeof *r);
}

/* The filter, and the smoother unless `smooth` is 0: then nothing is stored
** per sample (one F buffer), and only the likelihood, NIS and update count
** are returned — the same arithmetic in the same order, so the same bits. */
static ds_status kf_run(const sid_kf_model *m, size_t n, const double *t, const double *z, const double *R,
                        const double *m0, const double *P0, int smooth, sid_kf_result *res, ds_error *err) {
  assert(m && res && t && z && R && m0 && P0);
  memset(res, 0, sizeof *res);
  const size_t nx = m->nx, nz = m->nz, nx2 = nx * nx;
  if (nx == 0 || nx > SID_KF_MAX_STATES || nz == 0 || nz > SID_KF_MAX_MEAS)
    return ds_fail(err, DS_EINVAL, "Kalman smoother: %zu states and %zu measurements (1..%d and 1..%d)", nx, nz,
                   SID_KF_MAX_STATES, SID_KF_MAX_MEAS);
  if (n < 2) return ds_fail(err, DS_EINVAL, "Kalman smoother: %zu samples (at least 2)", n);
  ds_status st = DS_OK;
  res->n = n, res->nx = nx;
  double *F = NULL;   /* F(k): from k−1 to k (filter only: the current one) */
  if (smooth) {
    res->x_filtered = malloc(n * nx * sizeof(double));
    res->P_filtered = malloc(n * nx2 * sizeof(double));
    res->x_smoothed = malloc(n * nx * sizeof(double));
    res->P_smoothed = malloc(n * nx2 * sizeof(double));
    res->gain = calloc(n * nx2, sizeof(double));
    res->x_predicted = malloc(n * nx * sizeof(double));
    res->P_predicted = malloc(n * nx2 * sizeof(double));
    F = malloc(n * nx2 * sizeof(double));
  } else {
    F = malloc(nx2 * sizeof(double));
  }
  if ((smooth && (!res->x_filtered || !res->P_filtered || !res->x_smoothed || !res->P_smoothed || !res->gain ||
                  !res->x_predicted || !res->P_predicted)) || !F) {
    st = ds_fail(err, DS_ENOMEM, "Kalman smoother: out of memory for %zu samples of %zu states", n, nx);
    goto cleanup;
  }
  double x[SID_KF_MAX_STATES], P[SID_KF_MAX_STATES * SID_KF_MAX_STATES], Q[SID_KF_MAX_STATES * SID_KF_MAX_STATES];
  double T1[SID_KF_MAX_STATES * SID_KF_MAX_STATES], T2[SID_KF_MAX_STATES * SID_KF_MAX_STATES];
  double zp[SID_KF_MAX_MEAS], Hf[SID_KF_MAX_MEAS * SID_KF_MAX_STATES];
  double H[SID_KF_MAX_MEAS * SID_KF_MAX_STATES], S[SID_KF_MAX_MEAS * SID_KF_MAX_MEAS];
  double PHt[SID_KF_MAX_STATES * SID_KF_MAX_MEAS], K[SID_KF_MAX_STATES * SID_KF_MAX_MEAS];
  double nu[SID_KF_MAX_MEAS], Kt[SID_KF_MAX_MEAS * SID_KF_MAX_STATES];
  size_t use[SID_KF_MAX_MEAS];
  memcpy(x, m0, nx * sizeof(double));
  memcpy(P, P0, nx2 * sizeof(double));
  double nis = 0, loglik = 0;
  size_t nupd = 0;
  for (size_t k = 0; k < n; k++) {
    if (k > 0) {
      double dt = t[k] - t[k - 1];
      if (!(dt > 0)) {
        st = ds_fail(err, DS_EINVAL, "Kalman smoother: sample times must increase (t[%zu] = %g after %g)", k, t[k], t[k - 1]);
        goto cleanup;
      }
      double xn[SID_KF_MAX_STATES];
      double *Fk = smooth ? F + k * nx2 : F;
      if (m->propagate(m->user, t[k - 1], dt, x, xn, Fk) != 0) {
        st = ds_fail(err, DS_ERANGE, "Kalman smoother: the state model failed at t = %g s (sample %zu): the state "
                     "left its domain (an attitude at the sequence's singularity?)", t[k - 1], k - 1);
        goto cleanup;
      }
      m->process_noise(m->user, dt, Q);
      mul(nx, nx, nx, Fk, P, 0, T1);          /* F P */
      mul(nx, nx, nx, T1, Fk, 1, P);          /* F P Fᵀ */
      for (size_t i = 0; i < nx2; i++) P[i] += Q[i];
      symmetrise(nx, P);
      memcpy(x, xn, nx * sizeof(double));
    }
    if (smooth) {
      memcpy(res->x_predicted + k * nx, x, nx * sizeof(double));
      memcpy(res->P_predicted + k * nx2, P, nx2 * sizeof(double));
    }
    /* Update with the components present at this sample. */
    if (m->measure(m->user, t[k], x, zp, Hf) != 0) {
      st = ds_fail(err, DS_ERANGE, "Kalman smoother: the measurement model failed at t = %g s (sample %zu)", t[k], k);
      goto cleanup;
    }
    size_t nu_n = 0;
    for (size_t j = 0; j < nz; j++)
      if (!isnan(z[k * nz + j])) use[nu_n++] = j;
    if (nu_n > 0) {
      for (size_t a = 0; a < nu_n; a++) {
        nu[a] = z[k * nz + use[a]] - zp[use[a]];
        memcpy(H + a * nx, Hf + use[a] * nx, nx * sizeof(double));
      }
      mul(nx, nx, nu_n, P, H, 1, PHt);        /* P Hᵀ (nx×nu) */
      mul(nu_n, nx, nu_n, H, PHt, 0, S);      /* H P Hᵀ */
      for (size_t a = 0; a < nu_n; a++)
        for (size_t b = 0; b < nu_n; b++) S[a * nu_n + b] += R[use[a] * nz + use[b]];
      /* K = P Hᵀ S⁻¹: solve S Kᵀ = H P. */
      for (size_t a = 0; a < nu_n; a++)
        for (size_t i = 0; i < nx; i++) Kt[a * nx + i] = PHt[i * nu_n + a];
      double w[SID_KF_MAX_MEAS];
      memcpy(w, nu, nu_n * sizeof(double));
      double Sf[SID_KF_MAX_MEAS * SID_KF_MAX_MEAS];
      memcpy(Sf, S, nu_n * nu_n * sizeof(double));
      if (chol_solve(nu_n, Sf, nx, Kt) != 0) {
        st = ds_fail(err, DS_ESOLVER, "Kalman smoother: LAPACKE dpotrf: the innovation covariance is not positive "
                     "definite at t = %g s (sample %zu): R has a zero or negative variance?", t[k], k);
        goto cleanup;
      }
      for (size_t i = 0; i < nx; i++)
        for (size_t a = 0; a < nu_n; a++) K[i * nu_n + a] = Kt[a * nx + i];
      /* Normalised innovation squared and log-likelihood: S⁻¹ν with the factor in Sf. */
      if (LAPACKE_dpotrs(LAPACK_ROW_MAJOR, 'L', (lapack_int)nu_n, 1, Sf, (lapack_int)nu_n, w, 1) != 0) {
        st = ds_fail(err, DS_ESOLVER, "Kalman smoother: LAPACKE dpotrs failed on the innovation covariance at sample %zu",
                     k);
        goto cleanup;
      }
      double q = 0, logdet = 0;
      for (size_t a = 0; a < nu_n; a++) q += nu[a] * w[a], logdet += 2 * log(Sf[a * nu_n + a]);
      nis += q, nupd += nu_n;
      loglik -= 0.5 * (q + logdet + (double)nu_n * log(2 * M_PI));
      for (size_t i = 0; i < nx; i++)
        for (size_t a = 0; a < nu_n; a++) x[i] += K[i * nu_n + a] * nu[a];
      /* Joseph form: (I − K H) P (I − K H)ᵀ + K R Kᵀ. */
      double IKH[SID_KF_MAX_STATES * SID_KF_MAX_STATES];
      mul(nx, nu_n, nx, K, H, 0, IKH);
      for (size_t i = 0; i < nx2; i++) IKH[i] = -IKH[i];
      for (size_t i = 0; i < nx; i++) IKH[i * nx + i] += 1;
      mul(nx, nx, nx, IKH, P, 0, T1);
      mul(nx, nx, nx, T1, IKH, 1, T2);
      double Ru[SID_KF_MAX_MEAS * SID_KF_MAX_MEAS], KR[SID_KF_MAX_STATES * SID_KF_MAX_MEAS];
      for (size_t a = 0; a < nu_n; a++)
        for (size_t b = 0; b < nu_n; b++) Ru[a * nu_n + b] = R[use[a] * nz + use[b]];
      mul(nx, nu_n, nu_n, K, Ru, 0, KR);
      mul(nx, nu_n, nx, KR, K, 1, T1);
      for (size_t i = 0; i < nx2; i++) P[i] = T2[i] + T1[i];
      symmetrise(nx, P);
    }
    if (smooth) {
      memcpy(res->x_filtered + k * nx, x, nx * sizeof(double));
      memcpy(res->P_filtered + k * nx2, P, nx2 * sizeof(double));
    }
  }
  res->log_likelihood = loglik;
  res->nis_mean = nupd ? nis / (double)nupd : NAN;
  res->updates = nupd;
  if (!smooth) goto cleanup;

  /* RTS: C(k) = P_f(k) F(k+1)ᵀ P_p(k+1)⁻¹;
  ** x_s(k) = x_f(k) + C (x_s(k+1) − x_p(k+1)); P_s(k) = P_f(k) + C (P_s(k+1) − P_p(k+1)) Cᵀ. */
  memcpy(res->x_smoothed + (n - 1) * nx, res->x_filtered + (n - 1) * nx, nx * sizeof(double));
  memcpy(res->P_smoothed + (n - 1) * nx2, res->P_filtered + (n - 1) * nx2, nx2 * sizeof(double));
  for (size_t kk = n - 1; kk-- > 0;) {
    const double *Pf = res->P_filtered + kk * nx2, *Pp = res->P_predicted + (kk + 1) * nx2;
    const double *Fk = F + (kk + 1) * nx2;
    double *C = res->gain + kk * nx2;
    /* Solve Pp Cᵀ = F Pf (Pp, Pf symmetric) for Cᵀ. */
    mul(nx, nx, nx, Fk, Pf, 0, T1);            /* F Pf = (Pf Fᵀ)ᵀ */
    memcpy(T2, Pp, nx2 * sizeof(double));
    if (chol_solve(nx, T2, nx, T1) != 0) {
      st = ds_fail(err, DS_ESOLVER, "Kalman smoother: LAPACKE dpotrf: the predicted covariance is not positive "
                   "definite at t = %g s (sample %zu): give the process noise Q a positive variance on every state",
                   t[kk + 1], kk + 1);
      goto cleanup;
    }
    for (size_t i = 0; i < nx; i++)
      for (size_t j = 0; j < nx; j++) C[i * nx + j] = T1[j * nx + i];
    const double *xf = res->x_filtered + kk * nx, *xp = res->x_predicted + (kk + 1) * nx;
    const double *xs1 = res->x_smoothed + (kk + 1) * nx;
    double *xs = res->x_smoothed + kk * nx;
    for (size_t i = 0; i < nx; i++) {
      double s = xf[i];
      for (size_t j = 0; j < nx; j++) s += C[i * nx + j] * (xs1[j] - xp[j]);
      xs[i] = s;
    }
    const double *Ps1 = res->P_smoothed + (kk + 1) * nx2;
    double D[SID_KF_MAX_STATES * SID_KF_MAX_STATES];
    for (size_t i = 0; i < nx2; i++) D[i] = Ps1[i] - Pp[i];
    mul(nx, nx, nx, C, D, 0, T1);
    mul(nx, nx, nx, T1, C, 1, T2);
    double *Ps = res->P_smoothed + kk * nx2;
    for (size_t i = 0; i < nx2; i++) Ps[i] = Pf[i] + T2[i];
    symmetrise(nx, Ps);
  }
cleanup:
  free(F);
  if (st != DS_OK) sid_kf_result_free(res);
  return st;
}

ds_status sid_kf_smooth(const sid_kf_model *m, size_t n, const double *t, const double *z, const double *R,
                        const double *m0, const double *P0, sid_kf_result *res, ds_error *err) {
  return kf_run(m, n, t, z, R, m0, P0, 1, res, err);
}

ds_status sid_kf_filter(const sid_kf_model *m, size_t n, const double *t, const double *z, const double *R,
                        const double *m0, const double *P0, sid_kf_result *res, ds_error *err) {
  return kf_run(m, n, t, z, R, m0, P0, 0, res, err);
}

/* Lower Cholesky factor of the SPD matrix A (n×n) into L; a matrix that is
** only semidefinite (a state the data fix exactly) gets a jitter of
** 1e-12 × its largest diagonal. */
static int chol_lower(size_t n, const double *A, double *L) {
  double dmax = 0;
  for (size_t i = 0; i < n; i++) dmax = fmax(dmax, A[i * n + i]);
  for (int attempt = 0; attempt < 2; attempt++) {
    memcpy(L, A, n * n * sizeof(double));
    if (attempt) for (size_t i = 0; i < n; i++) L[i * n + i] += 1e-12 * dmax + 1e-300;
    if (LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', (lapack_int)n, L, (lapack_int)n) == 0) {
      for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++) L[i * n + j] = 0;
      return 0;
    }
  }
  return -1;
}

ds_status sid_kf_sample(const sid_kf_result *r, double (*normal)(void *rng), void *rng, double *xs, ds_error *err) {
  const size_t n = r->n, nx = r->nx, nx2 = nx * nx;
  double L[SID_KF_MAX_STATES * SID_KF_MAX_STATES], Sig[SID_KF_MAX_STATES * SID_KF_MAX_STATES];
  double T1[SID_KF_MAX_STATES * SID_KF_MAX_STATES], e[SID_KF_MAX_STATES];
  /* x(n−1) ~ N(x_f, P_f); then x(k) | x(k+1) ~ N(x_f + C (x(k+1) − x_p(k+1)), P_f − C P_p(k+1) Cᵀ). */
  for (size_t kk = n; kk-- > 0;) {
    const double *Pf = r->P_filtered + kk * nx2, *xf = r->x_filtered + kk * nx;
    double mean[SID_KF_MAX_STATES];
    memcpy(mean, xf, nx * sizeof(double));
    memcpy(Sig, Pf, nx2 * sizeof(double));
    if (kk < n - 1) {
      const double *C = r->gain + kk * nx2, *Pp = r->P_predicted + (kk + 1) * nx2, *xp = r->x_predicted + (kk + 1) * nx;
      for (size_t i = 0; i < nx; i++)
        for (size_t j = 0; j < nx; j++) mean[i] += C[i * nx + j] * (xs[(kk + 1) * nx + j] - xp[j]);
      mul(nx, nx, nx, C, Pp, 0, T1);
      double CPC[SID_KF_MAX_STATES * SID_KF_MAX_STATES];
      mul(nx, nx, nx, T1, C, 1, CPC);
      for (size_t i = 0; i < nx2; i++) Sig[i] -= CPC[i];
      symmetrise(nx, Sig);
    }
    if (chol_lower(nx, Sig, L) != 0)
      return ds_fail(err, DS_ESOLVER, "Kalman sampling: LAPACKE dpotrf: the conditional covariance at sample %zu is "
                     "not positive semidefinite", kk);
    for (size_t i = 0; i < nx; i++) e[i] = normal(rng);
    for (size_t i = 0; i < nx; i++) {
      double s = mean[i];
      for (size_t j = 0; j <= i; j++) s += L[i * nx + j] * e[j];
      xs[kk * nx + i] = s;
    }
  }
  return DS_OK;
}

int sid_kf_numeric_jacobian(int (*g)(void *user, const double *x, double *y), void *user, size_t nx, size_t ny,
                            const double *x, double *J) {
  assert(nx <= SID_KF_MAX_STATES && ny <= SID_KF_MAX_STATES);
  double xp[SID_KF_MAX_STATES], yp[SID_KF_MAX_STATES], ym[SID_KF_MAX_STATES];
  memcpy(xp, x, nx * sizeof(double));
  for (size_t j = 0; j < nx; j++) {
    double h = 1e-6 * (1 + fabs(x[j]));
    xp[j] = x[j] + h;
    if (g(user, xp, yp)) return -1;
    xp[j] = x[j] - h;
    if (g(user, xp, ym)) return -1;
    xp[j] = x[j];
    for (size_t i = 0; i < ny; i++) J[i * nx + j] = (yp[i] - ym[i]) / (2 * h);
  }
  return 0;
}
