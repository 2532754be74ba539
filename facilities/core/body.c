/*
** body.c — construction and physical checks of a test model (body.h).
*/
#include "body.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

void ds_body_init(ds_body *b, const char *name, double diameter_m, double mass_kg) {
  assert(b);
  memset(b, 0, sizeof *b);
  snprintf(b->name, sizeof b->name, "%s", name ? name : "body");
  b->diameter_m = diameter_m;
  b->area_m2 = M_PI * diameter_m * diameter_m / 4.0;
  b->mass_kg = mass_kg;
}

/* Eigenvalues of a symmetric 3x3 matrix (trigonometric method), ascending. */
static void sym3_eigenvalues(const double a[3][3], double ev[3]) {
  double p1 = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
  double q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
  if (p1 == 0.0) {
    ev[0] = a[0][0];
    ev[1] = a[1][1];
    ev[2] = a[2][2];
  } else {
    double p2 = (a[0][0] - q) * (a[0][0] - q) + (a[1][1] - q) * (a[1][1] - q) +
                (a[2][2] - q) * (a[2][2] - q) + 2.0 * p1;
    double p = sqrt(p2 / 6.0);
    double bm[3][3];
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) bm[i][j] = (a[i][j] - (i == j ? q : 0.0)) / p;
    double detb = bm[0][0] * (bm[1][1] * bm[2][2] - bm[1][2] * bm[2][1]) -
                  bm[0][1] * (bm[1][0] * bm[2][2] - bm[1][2] * bm[2][0]) +
                  bm[0][2] * (bm[1][0] * bm[2][1] - bm[1][1] * bm[2][0]);
    double r = detb / 2.0;
    double phi = r <= -1 ? M_PI / 3.0 : r >= 1 ? 0.0 : acos(r) / 3.0;
    ev[2] = q + 2.0 * p * cos(phi);
    ev[0] = q + 2.0 * p * cos(phi + 2.0 * M_PI / 3.0);
    ev[1] = 3.0 * q - ev[0] - ev[2];
  }
  for (int i = 0; i < 2; i++)
    for (int j = i + 1; j < 3; j++)
      if (ev[j] < ev[i]) {
        double t = ev[i];
        ev[i] = ev[j];
        ev[j] = t;
      }
}

ds_status ds_body_check(const ds_body *b, ds_error *err) {
  assert(b);
  if (!(b->mass_kg > 0)) return ds_fail(err, DS_EINVAL, "mass must be positive (got %g kg)", b->mass_kg);
  if (!(b->diameter_m > 0)) return ds_fail(err, DS_EINVAL, "diameter must be positive (got %g m)", b->diameter_m);
  if (!(b->area_m2 > 0)) return ds_fail(err, DS_EINVAL, "reference area must be positive (got %g m^2)", b->area_m2);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      if (!isfinite(b->inertia[i][j])) return ds_fail(err, DS_EINVAL, "inertia is not finite");
      if (fabs(b->inertia[i][j] - b->inertia[j][i]) > 1e-12 * (fabs(b->inertia[i][j]) + 1e-30))
        return ds_fail(err, DS_EINVAL, "inertia tensor must be symmetric");
    }
  double ev[3];
  sym3_eigenvalues(b->inertia, ev);
  if (!(ev[0] > 0))
    return ds_fail(err, DS_EINVAL,
                   "inertia tensor is not positive definite (smallest principal moment %g kg m^2)", ev[0]);
  double tol = 1e-9 * ev[2];
  if (ev[0] + ev[1] < ev[2] - tol)
    return ds_fail(err, DS_EINVAL,
                   "principal moments %g, %g, %g kg m^2 violate the triangle inequality: no rigid body has them",
                   ev[0], ev[1], ev[2]);
  return DS_OK;
}
