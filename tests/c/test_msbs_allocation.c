/*
** test_msbs_allocation.c — the MSBS controller's current allocation
** (controller.h: ds_msbs_allocation), the minimum-norm right inverse
** alloc = Gᵀ (G Gᵀ)⁻¹ of the current-to-field map G, solved by LAPACK's
** Cholesky. Checked independently of that factorisation:
**  - G · alloc = I (the six field quantities are set independently), to
**    a tolerance from the conditioning: κ(GGᵀ) · ε;
**  - alloc is orthogonal to G's null space (the null vector found here by
**    Gaussian elimination with pivoting, not by Cholesky): minimum norm;
**  - a map with two equal rows (singular GGᵀ) is refused with the
**    message naming the coils' geometry, and a quantity no circuit makes
**    is refused with its index.
*/
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "controller.h"
#include "unit.h"

enum { NQ = DS_MSBS_NQ, NC = DS_MSBS_NCIRCUITS };

/* A fixed, well-conditioned map with the rig's scales: field rows in T/A
** (1e-3), gradient rows in T/(A m) (1e-2). */
static void sample_map(double G[NQ][NC]) {
  unsigned s = 12345;
  for (int i = 0; i < NQ; i++)
    for (int c = 0; c < NC; c++) {
      s = s * 1103515245u + 12345u;
      double u = (double)((s >> 8) & 0xffff) / 65536.0 - 0.5;
      G[i][c] = (i < 3 ? 1e-3 : 1e-2) * (u + (i == c ? 2.0 : 0.0));
    }
}

/* n with G n = 0, n[NC-1] = 1: G[:, :NQ] x = −G[:, NQ] by elimination
** with partial pivoting. */
static void null_vector(const double G[NQ][NC], double n[NC]) {
  double a[NQ][NQ + 1];
  for (int i = 0; i < NQ; i++) {
    for (int j = 0; j < NQ; j++) a[i][j] = G[i][j];
    a[i][NQ] = -G[i][NQ];
  }
  for (int k = 0; k < NQ; k++) {
    int p = k;
    for (int i = k + 1; i < NQ; i++)
      if (fabs(a[i][k]) > fabs(a[p][k])) p = i;
    for (int j = 0; j <= NQ; j++) {
      double t = a[k][j];
      a[k][j] = a[p][j], a[p][j] = t;
    }
    for (int i = k + 1; i < NQ; i++) {
      double f = a[i][k] / a[k][k];
      for (int j = k; j <= NQ; j++) a[i][j] -= f * a[k][j];
    }
  }
  for (int i = NQ; i-- > 0;) {
    double s = a[i][NQ];
    for (int j = i + 1; j < NQ; j++) s -= a[i][j] * n[j];
    n[i] = s / a[i][i];
  }
  n[NQ] = 1;
}

static void test_right_inverse(void) {
  double G[NQ][NC], alloc[NC][NQ];
  sample_map(G);
  ds_error err = { 0 };
  ds_status st = ds_msbs_allocation(G, alloc, &err);
  CHECK_OK(st, err);
  /* the row-scaled GGᵀ of this map has κ of order 10; 1e-12 is ε · κ with
  ** a wide margin, and a wrong triangle or a missed column is O(1) */
  double worst = 0;
  for (int i = 0; i < NQ; i++)
    for (int j = 0; j < NQ; j++) {
      double s = 0;
      for (int c = 0; c < NC; c++) s += G[i][c] * alloc[c][j];
      worst = fmax(worst, fabs(s - (i == j)));
    }
  printf("allocation: max |G alloc - I| = %.3g\n", worst);
  CHECK(worst < 1e-12);
  double n[NC], nn = 0;
  null_vector(G, n);
  for (int c = 0; c < NC; c++) nn += n[c] * n[c];
  double worst_null = 0, scale = 0;
  for (int j = 0; j < NQ; j++) {
    double s = 0, a = 0;
    for (int c = 0; c < NC; c++) s += n[c] * alloc[c][j], a += alloc[c][j] * alloc[c][j];
    worst_null = fmax(worst_null, fabs(s) / sqrt(nn * a));
    scale = fmax(scale, sqrt(a));
  }
  printf("allocation: max |cos(null vector, column)| = %.3g\n", worst_null);
  CHECK(worst_null < 1e-12);
  CHECK(scale > 0);
}

static void test_refused(void) {
  double G[NQ][NC], alloc[NC][NQ];
  sample_map(G);
  memcpy(G[4], G[3], sizeof G[3]);   /* two gradients made alike */
  ds_error err = { 0 };
  ds_status st = ds_msbs_allocation(G, alloc, &err);
  printf("singular map: %s\n", err.message);
  CHECK(st == DS_EINVAL);
  CHECK(strstr(err.message, "singular") && strstr(err.message, "coils.*"));
  sample_map(G);
  memset(G[2], 0, sizeof G[2]);
  memset(&err, 0, sizeof err);
  st = ds_msbs_allocation(G, alloc, &err);
  printf("no Bz: %s\n", err.message);
  CHECK(st == DS_EINVAL);
  CHECK(strstr(err.message, "field quantity 2") != NULL);
}

int main(void) {
  test_right_inverse();
  test_refused();
  return unit_done();
}
