/*
** small_linalg.h — the dense linear algebra of the camera and pose modules,
** for matrices of order <= 6: a cyclic Jacobi eigen-decomposition of a
** symmetric matrix (plane fits, Horn's quaternion fit), a Cholesky
** factorisation with solve and inverse (normal equations of the bundle
** adjustment and its covariance) through LAPACKE (dpotrf, dpotrs, dpotri;
** opened on first use, facilities/core/lazy_library.h), and the 3-vector/
** 3×3 helpers they need. Fixed sizes on the stack: no allocation, callable
** from per-frame loops. Jacobi is kept over LAPACK's dsyev because it is
** accurate to a few ulps for these sizes and its eigenvector signs and
** order are the ones the plane and quaternion fits were checked with.
*/
#ifndef DS_SMALL_LINALG_H
#define DS_SMALL_LINALG_H

#define DS_LA_MAX 6

/* Eigen-decomposition of the symmetric n×n matrix a (row-major, stride
** DS_LA_MAX; only read): eigenvalues w ascending, eigenvectors as the
** COLUMNS of v. Returns 0, or -1 when the sweeps did not converge (never
** seen for finite input; the caller reports it). */
int ds_la_sym_eigen(int n, const double a[DS_LA_MAX][DS_LA_MAX], double w[DS_LA_MAX],
                    double v[DS_LA_MAX][DS_LA_MAX]);

/* Cholesky a = L Lᵀ in place (lower triangle; the upper is left as it
** was). 0; -1 when a is not positive definite (a pivot <= 1e-14 × the
** largest diagonal entry); -2 when LAPACK could not run (library missing,
** reported on stderr by the loader, or a NaN in a). */
int ds_la_cholesky(int n, double a[DS_LA_MAX][DS_LA_MAX]);
/* Solves L Lᵀ x = b in place with the factor from ds_la_cholesky: 0, or
** -2 when LAPACK failed. */
int ds_la_cholesky_solve(int n, const double l[DS_LA_MAX][DS_LA_MAX], double b[DS_LA_MAX]);
/* inv = (L Lᵀ)⁻¹, both triangles: 0, or -2 when LAPACK failed. */
int ds_la_cholesky_inverse(int n, const double l[DS_LA_MAX][DS_LA_MAX], double inv[DS_LA_MAX][DS_LA_MAX]);

/* The same three without LAPACK, written out for these sizes: the
** textbook column-by-column Cholesky (Golub & Van Loan alg. 4.2.1), the two
** triangular solves, and inv = L⁻ᵀ L⁻¹ from the inverted factor. A LAPACK
** call on a 6×6 costs ~3,000 instructions in its argument checks and
** blocking logic, these ~100–400; the numbers differ from LAPACK's in the
** last bits (another summation order). Same contract as above, with the
** same pivot test; a NaN in a gives -1. The bundle adjustment's. */
int ds_la_cholesky_small(int n, double a[DS_LA_MAX][DS_LA_MAX]);
void ds_la_cholesky_small_solve(int n, const double l[DS_LA_MAX][DS_LA_MAX], double b[DS_LA_MAX]);
void ds_la_cholesky_small_inverse(int n, const double l[DS_LA_MAX][DS_LA_MAX], double inv[DS_LA_MAX][DS_LA_MAX]);

/* 3-vectors and 3×3 matrices. */
static inline double ds_v3_dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void ds_v3_cross(const double a[3], const double b[3], double c[3]) {
  double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
  c[0] = x, c[1] = y, c[2] = z;
}
/* y = m x */
static inline void ds_m3_mul_v(const double m[3][3], const double x[3], double y[3]) {
  double a = m[0][0] * x[0] + m[0][1] * x[1] + m[0][2] * x[2];
  double b = m[1][0] * x[0] + m[1][1] * x[1] + m[1][2] * x[2];
  double c = m[2][0] * x[0] + m[2][1] * x[1] + m[2][2] * x[2];
  y[0] = a, y[1] = b, y[2] = c;
}
/* y = mᵀ x */
static inline void ds_m3_tmul_v(const double m[3][3], const double x[3], double y[3]) {
  double a = m[0][0] * x[0] + m[1][0] * x[1] + m[2][0] * x[2];
  double b = m[0][1] * x[0] + m[1][1] * x[1] + m[2][1] * x[2];
  double c = m[0][2] * x[0] + m[1][2] * x[1] + m[2][2] * x[2];
  y[0] = a, y[1] = b, y[2] = c;
}
/* c = a b (c may not alias a or b) */
void ds_m3_mul(const double a[3][3], const double b[3][3], double c[3][3]);
/* Rotation matrix exp([θ×]) of the rotation vector θ (Rodrigues). */
void ds_m3_rotation_exp(const double theta[3], double r[3][3]);
/* Solves the 3×3 system a x = b by Gaussian elimination with partial
** pivoting; -1 when a is singular to working precision. */
int ds_m3_solve(const double a[3][3], const double b[3], double x[3]);

#endif
