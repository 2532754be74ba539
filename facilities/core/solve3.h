/*
** solve3.h — ds_solve3, a 3 × 3 linear system by Cramer's rule, for the
** small normal equations solved inline where LAPACK's call overhead would
** be most of the cost (the MSBS controller's coil demand at every tick; the
** free-to-oscillate decay start's three damping terms). Cramer's rule is
** fine for these well-scaled systems; an ill-conditioned one shows as a
** determinant near zero, which the callers' fallbacks handle.
*/
#ifndef DS_SOLVE3_H
#define DS_SOLVE3_H

#include <math.h>
#include <string.h>

static inline double ds_det3(const double A[3][3]) {
  return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
         A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
}

/* x = A⁻¹ b; returns 0 (x untouched) when the determinant is zero or not
** finite, 1 otherwise. */
static inline int ds_solve3(const double A[3][3], const double b[3], double x[3]) {
  const double det = ds_det3(A);
  if (!(det != 0 && isfinite(det))) return 0;
  for (int k = 0; k < 3; k++) {
    double M[3][3];
    memcpy(M, A, sizeof M);
    for (int i = 0; i < 3; i++) M[i][k] = b[i];
    x[k] = ds_det3((const double(*)[3])M) / det;
  }
  return 1;
}

#endif
