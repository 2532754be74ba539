/*
** small_linalg.c — Jacobi eigen-decomposition, Cholesky and 3×3 helpers
** for the camera and pose modules (small_linalg.h).
*/
#include "small_linalg.h"

#include <lapacke.h>

#include <assert.h>
#include <math.h>
#include <string.h>

int ds_la_sym_eigen(int n, const double a_in[DS_LA_MAX][DS_LA_MAX], double w[DS_LA_MAX],
                    double v[DS_LA_MAX][DS_LA_MAX]) {
  assert(n >= 1 && n <= DS_LA_MAX);
  double a[DS_LA_MAX][DS_LA_MAX];
  memcpy(a, a_in, sizeof a);
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) v[i][j] = i == j;
  int converged = 0;
  for (int sweep = 0; sweep < 60 && !converged; sweep++) {
    double off = 0, diag = 0;
    for (int i = 0; i < n; i++) {
      diag += a[i][i] * a[i][i];
      for (int j = i + 1; j < n; j++) off += a[i][j] * a[i][j];
    }
    /* Off-diagonal mass below rounding of the diagonal: done. */
    if (off <= 1e-36 * diag || off == 0) {
      converged = 1;
      break;
    }
    for (int p = 0; p < n; p++)
      for (int q = p + 1; q < n; q++) {
        if (a[p][q] == 0) continue;
        /* The rotation that zeroes a[p][q] (Golub & Van Loan, sym.schur2). */
        double tau = (a[q][q] - a[p][p]) / (2 * a[p][q]);
        double t = (tau >= 0 ? 1 : -1) / (fabs(tau) + sqrt(1 + tau * tau));
        double c = 1 / sqrt(1 + t * t), s = t * c;
        for (int k = 0; k < n; k++) {
          double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < n; k++) {
          double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < n; k++) {
          double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  for (int i = 0; i < n; i++) w[i] = a[i][i];
  /* Sort ascending (insertion sort; n <= 6), columns of v with them. */
  for (int i = 1; i < n; i++)
    for (int j = i; j > 0 && w[j] < w[j - 1]; j--) {
      double t = w[j];
      w[j] = w[j - 1], w[j - 1] = t;
      for (int k = 0; k < n; k++) t = v[k][j], v[k][j] = v[k][j - 1], v[k][j - 1] = t;
    }
  return converged ? 0 : -1;
}

/* The factorisation is LAPACK's (dpotrf/dpotrs/dpotri), called on the
** row-major array read as column-major: the row-major lower triangle is
** the column-major upper one, so 'U' in column-major order factors
** A = L Lᵀ in place with L in the row-major lower triangle, as callers
** expect, and needs no transposed copy (LAPACKE's row-major path would
** allocate one in per-frame loops). */
int ds_la_cholesky(int n, double a[DS_LA_MAX][DS_LA_MAX]) {
  assert(n >= 1 && n <= DS_LA_MAX);
  double dmax = 0;
  for (int i = 0; i < n; i++) dmax = fmax(dmax, fabs(a[i][i]));
  lapack_int info = LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'U', (lapack_int)n, &a[0][0], DS_LA_MAX);
  if (info < 0) return -2;            /* LAPACK could not run (a missing library is reported by it) */
  if (info > 0) return -1;            /* a non-positive pivot */
  /* LAPACK takes any positive pivot; one below 1e-14 of the largest
  ** diagonal entry means a direction the data do not fix */
  for (int j = 0; j < n; j++)
    if (!(a[j][j] * a[j][j] > 1e-14 * dmax)) return -1;
  return 0;
}

int ds_la_cholesky_solve(int n, const double l[DS_LA_MAX][DS_LA_MAX], double b[DS_LA_MAX]) {
  assert(n >= 1 && n <= DS_LA_MAX);
  lapack_int info = LAPACKE_dpotrs(LAPACK_COL_MAJOR, 'U', (lapack_int)n, 1, &l[0][0], DS_LA_MAX, b, DS_LA_MAX);
  return info == 0 ? 0 : -2;
}

int ds_la_cholesky_inverse(int n, const double l[DS_LA_MAX][DS_LA_MAX], double inv[DS_LA_MAX][DS_LA_MAX]) {
  assert(n >= 1 && n <= DS_LA_MAX);
  memcpy(inv, l, sizeof(double[DS_LA_MAX][DS_LA_MAX]));
  lapack_int info = LAPACKE_dpotri(LAPACK_COL_MAJOR, 'U', (lapack_int)n, &inv[0][0], DS_LA_MAX);
  if (info != 0) return -2;
  /* dpotri fills the triangle it factored (row-major lower); mirror it */
  for (int i = 0; i < n; i++)
    for (int j = i + 1; j < n; j++) inv[i][j] = inv[j][i];
  return 0;
}

int ds_la_cholesky_small(int n, double a[DS_LA_MAX][DS_LA_MAX]) {
  assert(n >= 1 && n <= DS_LA_MAX);
  double dmax = 0;
  for (int i = 0; i < n; i++) dmax = fmax(dmax, fabs(a[i][i]));
  for (int j = 0; j < n; j++) {
    double d = a[j][j];
    for (int k = 0; k < j; k++) d -= a[j][k] * a[j][k];
    /* the pivot test of ds_la_cholesky (d = L_jj²); NaN fails it */
    if (!(d > 0) || !(d > 1e-14 * dmax)) return -1;
    const double ljj = sqrt(d), inv = 1 / ljj;
    a[j][j] = ljj;
    for (int i = j + 1; i < n; i++) {
      double s = a[i][j];
      for (int k = 0; k < j; k++) s -= a[i][k] * a[j][k];
      a[i][j] = s * inv;
    }
  }
  return 0;
}

void ds_la_cholesky_small_solve(int n, const double l[DS_LA_MAX][DS_LA_MAX], double b[DS_LA_MAX]) {
  assert(n >= 1 && n <= DS_LA_MAX);
  for (int i = 0; i < n; i++) {   /* L y = b */
    double s = b[i];
    for (int k = 0; k < i; k++) s -= l[i][k] * b[k];
    b[i] = s / l[i][i];
  }
  for (int i = n - 1; i >= 0; i--) {   /* Lᵀ x = y */
    double s = b[i];
    for (int k = i + 1; k < n; k++) s -= l[k][i] * b[k];
    b[i] = s / l[i][i];
  }
}

void ds_la_cholesky_small_inverse(int n, const double l[DS_LA_MAX][DS_LA_MAX], double inv[DS_LA_MAX][DS_LA_MAX]) {
  assert(n >= 1 && n <= DS_LA_MAX);
  /* M = L⁻¹ (lower), column by column by forward substitution */
  double m[DS_LA_MAX][DS_LA_MAX] = { { 0 } };
  for (int j = 0; j < n; j++) {
    m[j][j] = 1 / l[j][j];
    for (int i = j + 1; i < n; i++) {
      double s = 0;
      for (int k = j; k < i; k++) s -= l[i][k] * m[k][j];
      m[i][j] = s / l[i][i];
    }
  }
  /* (L Lᵀ)⁻¹ = Mᵀ M */
  for (int i = 0; i < n; i++)
    for (int j = 0; j <= i; j++) {
      double s = 0;
      for (int k = i; k < n; k++) s += m[k][i] * m[k][j];
      inv[i][j] = inv[j][i] = s;
    }
}

void ds_m3_mul(const double a[3][3], const double b[3][3], double c[3][3]) {
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
}

void ds_m3_rotation_exp(const double th[3], double r[3][3]) {
  double a = sqrt(ds_v3_dot(th, th));
  /* sin(a)/a and (1 − cos a)/a² by their series near 0, where the closed
  ** forms lose digits. */
  double s, c;
  if (a < 1e-4) {
    s = 1 - a * a / 6;
    c = 0.5 - a * a / 24;
  } else {
    s = sin(a) / a;
    c = (1 - cos(a)) / (a * a);
  }
  double k[3][3] = { { 0, -th[2], th[1] }, { th[2], 0, -th[0] }, { -th[1], th[0], 0 } };
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      double k2 = k[i][0] * k[0][j] + k[i][1] * k[1][j] + k[i][2] * k[2][j];
      r[i][j] = (i == j) + s * k[i][j] + c * k2;
    }
}

int ds_m3_solve(const double a_in[3][3], const double b_in[3], double x[3]) {
  double a[3][4];
  double amax = 0;
  for (int i = 0; i < 3; i++) {
    for (int j = 0; j < 3; j++) a[i][j] = a_in[i][j], amax = fmax(amax, fabs(a_in[i][j]));
    a[i][3] = b_in[i];
  }
  for (int c = 0; c < 3; c++) {
    int p = c;
    for (int r = c + 1; r < 3; r++)
      if (fabs(a[r][c]) > fabs(a[p][c])) p = r;
    if (!(fabs(a[p][c]) > 1e-14 * amax)) return -1;
    if (p != c)
      for (int j = 0; j < 4; j++) {
        double t = a[c][j];
        a[c][j] = a[p][j], a[p][j] = t;
      }
    for (int r = c + 1; r < 3; r++) {
      double f = a[r][c] / a[c][c];
      for (int j = c; j < 4; j++) a[r][j] -= f * a[c][j];
    }
  }
  for (int i = 2; i >= 0; i--) {
    double s = a[i][3];
    for (int j = i + 1; j < 3; j++) s -= a[i][j] * x[j];
    x[i] = s / a[i][i];
  }
  return 0;
}
