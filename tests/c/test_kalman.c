/*
** test_kalman.c — the Kalman filter and RTS smoother (sid/two_step/kalman.h)
** against the closed form it must equal on a linear Gaussian model: the
** batch least-squares (maximum a-posteriori) trajectory and the blocks of
** the inverse of its Hessian, solved densely. Also: missing measurements,
** posterior sampling (its scatter against the smoothed covariance), and
** the errors for non-increasing times and a singular innovation covariance.
*/
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kalman.h"
#include "rng.h"
#include "unit.h"

/* Constant-acceleration model: x = [position, velocity, acceleration],
** white jerk of spectral density q; measured position and velocity. */
typedef struct ca_model {
  double q;
} ca_model;

static void ca_F(double dt, double *F) {
  double f[9] = { 1, dt, dt * dt / 2, 0, 1, dt, 0, 0, 1 };
  memcpy(F, f, sizeof f);
}

static int ca_propagate(void *u, double t, double dt, const double *x, double *xn, double *F) {
  (void)u, (void)t;
  ca_F(dt, F);
  for (int i = 0; i < 3; i++) xn[i] = F[3 * i] * x[0] + F[3 * i + 1] * x[1] + F[3 * i + 2] * x[2];
  return 0;
}

static int ca_measure(void *u, double t, const double *x, double *z, double *H) {
  (void)u, (void)t;
  double h[6] = { 1, 0, 0, 0, 1, 0 };
  memcpy(H, h, sizeof h);
  z[0] = x[0], z[1] = x[1];
  return 0;
}

/* Q of a white jerk of density q over dt (the exact discretisation). */
static void ca_Q(void *u, double dt, double *Q) {
  double q = ((ca_model *)u)->q;
  double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
  double m[9] = { d5 / 20, d4 / 8, d3 / 6, d4 / 8, d3 / 3, d2 / 2, d3 / 6, d2 / 2, dt };
  for (int i = 0; i < 9; i++) Q[i] = q * m[i];
}

static void inv3(const double *A, double *Ai) {
  double L[9];
  memcpy(L, A, sizeof L);
  LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', 3, L, 3);
  LAPACKE_dpotri(LAPACK_ROW_MAJOR, 'L', 3, L, 3);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j <= i; j++) Ai[3 * i + j] = Ai[3 * j + i] = L[3 * i + j];
}

static double unit_normal(void *r) { return ds_rng_normal((ds_rng *)r); }

int main(void) {
  enum { N = 40, NX = 3, NZ = 2 };
  ca_model cm = { 1 };
  sid_kf_model m = { NX, NZ, ca_propagate, ca_measure, ca_Q, &cm };
  double t[N], z[N * NZ];
  double R[4] = { 0.04, 0.01, 0.01, 0.09 };   /* correlated measurement errors */
  double m0[3] = { 0.1, -0.2, 0.05 }, P0[9] = { 1, 0.1, 0, 0.1, 2, 0.2, 0, 0.2, 0.5 };
  ds_rng rng;
  ds_rng_init_named(&rng, 7, 0, "kalman");
  /* Non-uniform times, a truth from the model, noisy measurements, a few missing. */
  double x[3] = { 0.3, 1.0, -0.4 };
  for (int k = 0; k < N; k++) {
    t[k] = k == 0 ? 0 : t[k - 1] + 0.5 + 0.3 * (k % 3);   /* Q not tiny: a well-conditioned batch problem */
    if (k) {
      double dt = t[k] - t[k - 1];
      x[0] += dt * x[1] + dt * dt / 2 * x[2], x[1] += dt * x[2], x[2] += sqrt(cm.q * dt) * ds_rng_normal(&rng);
    }
    z[k * NZ] = x[0] + 0.2 * ds_rng_normal(&rng);
    z[k * NZ + 1] = x[1] + 0.3 * ds_rng_normal(&rng);
  }
  z[5 * NZ + 1] = NAN;              /* velocity missing at one sample */
  z[17 * NZ] = z[17 * NZ + 1] = NAN; /* both missing at another */

  sid_kf_result res;
  ds_error err;
  ds_error_clear(&err);
  CHECK_OK(sid_kf_smooth(&m, N, t, z, R, m0, P0, &res, &err), err);

  /* Batch MAP: Hessian A (3N×3N) and gradient right-hand side b. */
  const int n = NX * N;
  double *A = calloc((size_t)n * n, sizeof *A), *b = calloc((size_t)n, sizeof *b);
  double P0i[9], Ri[4];
  inv3(P0, P0i);
  double det = R[0] * R[3] - R[1] * R[2];
  Ri[0] = R[3] / det, Ri[3] = R[0] / det, Ri[1] = Ri[2] = -R[1] / det;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      A[i * n + j] += P0i[3 * i + j];
      b[i] += P0i[3 * i + j] * m0[j];
    }
  for (int k = 1; k < N; k++) {
    double F[9], Q[9], Qi[9];
    double dt = t[k] - t[k - 1];
    ca_F(dt, F);
    ca_Q(&cm, dt, Q);
    inv3(Q, Qi);
    /* r = x_k − F x_{k−1}: J = [−F  I] over (x_{k−1}, x_k); A += Jᵀ Qi J. */
    double J[3][6];
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) J[i][j] = -F[3 * i + j], J[i][3 + j] = i == j;
    for (int a = 0; a < 6; a++)
      for (int c = 0; c < 6; c++) {
        double s = 0;
        for (int i = 0; i < 3; i++)
          for (int j = 0; j < 3; j++) s += J[i][a] * Qi[3 * i + j] * J[j][c];
        int ra = (k - 1) * 3 + a, rc = (k - 1) * 3 + c;
        A[ra * n + rc] += s;
      }
  }
  for (int k = 0; k < N; k++) {
    int have0 = !isnan(z[k * NZ]), have1 = !isnan(z[k * NZ + 1]);
    if (!have0 && !have1) continue;
    double Rk[4];
    if (have0 && have1) memcpy(Rk, Ri, sizeof Rk);
    else {
      memset(Rk, 0, sizeof Rk);
      if (have0) Rk[0] = 1 / R[0];
      if (have1) Rk[3] = 1 / R[3];
    }
    for (int a = 0; a < 2; a++)
      for (int c = 0; c < 2; c++) {
        A[(3 * k + a) * n + 3 * k + c] += Rk[2 * a + c];
        double zc = isnan(z[k * NZ + c]) ? 0 : z[k * NZ + c];
        b[3 * k + a] += Rk[2 * a + c] * zc;
      }
  }
  double *Af = malloc((size_t)n * n * sizeof *Af);
  memcpy(Af, A, (size_t)n * n * sizeof *Af);
  CHECK(LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', n, Af, n) == 0);
  CHECK(LAPACKE_dpotrs(LAPACK_ROW_MAJOR, 'L', n, 1, Af, n, b, 1) == 0);
  CHECK(LAPACKE_dpotri(LAPACK_ROW_MAJOR, 'L', n, Af, n) == 0);   /* lower triangle of A⁻¹ */
  double max_dx = 0, max_dP = 0, xscale = 0, Pscale = 0;
  for (int k = 0; k < N; k++)
    for (int i = 0; i < 3; i++) {
      xscale = fmax(xscale, fabs(b[3 * k + i]));
      Pscale = fmax(Pscale, fabs(Af[(3 * k + i) * n + 3 * k + i]));
      max_dx = fmax(max_dx, fabs(res.x_smoothed[k * 3 + i] - b[3 * k + i]));
      for (int j = 0; j <= i; j++)
        max_dP = fmax(max_dP, fabs(res.P_smoothed[k * 9 + 3 * i + j] - Af[(3 * k + i) * n + 3 * k + j]));
    }
  printf("RTS vs batch MAP: max |dx| = %.3g (states up to %.3g), max |dP| = %.3g (variances up to %.3g)\n", max_dx,
         xscale, max_dP, Pscale);
  /* Both are exact solutions of the same linear problem and differ only by
  ** rounding, amplified by the batch Hessian's modest condition number: 1e-10
  ** relative to the largest state and variance. */
  CHECK(max_dx < 1e-10 * xscale);
  CHECK(max_dP < 1e-10 * Pscale);
  CHECK(res.updates == 2 * N - 3);

  /* Posterior sampling: over many draws, the sample covariance at a few
  ** samples matches P_smoothed within sampling error (the variance of a
  ** sample variance of M normal draws is 2σ⁴/(M−1): 5 standard errors). */
  enum { M = 4000 };
  double *xs = malloc(sizeof(double) * N * NX);
  double s1[N][3], s2[N][3];
  memset(s1, 0, sizeof s1), memset(s2, 0, sizeof s2);
  for (int d = 0; d < M; d++) {
    CHECK_OK(sid_kf_sample(&res, unit_normal, &rng, xs, &err), err);
    for (int k = 0; k < N; k++)
      for (int i = 0; i < 3; i++) {
        double e = xs[k * 3 + i] - res.x_smoothed[k * 3 + i];
        s1[k][i] += e, s2[k][i] += e * e;
      }
  }
  int bad = 0;
  for (int k = 0; k < N; k += 13)
    for (int i = 0; i < 3; i++) {
      double var = res.P_smoothed[k * 9 + 4 * i];
      double mean = s1[k][i] / M, v = s2[k][i] / M;
      if (fabs(mean) > 5 * sqrt(var / M)) bad++;
      if (fabs(v - var) > 5 * var * sqrt(2.0 / (M - 1))) bad++;
    }
  CHECK(bad == 0);
  free(xs);

  /* Errors: times that do not increase; a zero measurement variance with a
  ** state the prior fixes exactly (innovation covariance singular). */
  double t_bad[N];
  memcpy(t_bad, t, sizeof t_bad);
  t_bad[9] = t_bad[8];
  sid_kf_result r2;
  CHECK(sid_kf_smooth(&m, N, t_bad, z, R, m0, P0, &r2, &err) == DS_EINVAL && strstr(err.message, "t[9]"));
  double R0[4] = { 0, 0, 0, 0.09 }, P00[9] = { 0, 0, 0, 0, 2, 0, 0, 0, 0.5 };
  CHECK(sid_kf_smooth(&m, N, t, z, R0, m0, P00, &r2, &err) == DS_ESOLVER && strstr(err.message, "sample 0"));
  sid_kf_result_free(&res);
  free(A), free(b), free(Af);
  return unit_done();
}
