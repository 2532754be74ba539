/*
** body.h — the rigid test model: mass properties about the CG and the
** aerodynamic reference geometry (reference length c̄ = diameter, reference
** area S = π d²/4 unless set). Geometry is in body axes with the origin at
** the nose, x forward (out of the nose), y right, z down.
*/
#ifndef DS_BODY_H
#define DS_BODY_H

#include "ds_status.h"

typedef struct ds_body {
  char name[64];
  double diameter_m;      /* reference length c̄ */
  double area_m2;         /* reference area S */
  double mass_kg;
  double inertia[3][3];   /* kg m² about the CG, body axes; symmetric, products
                             entered with the sign convention I_xy = -∫xy dm */
  double cg_m[3];         /* CG position from the nose, body axes */
} ds_body;

/* A body with diameter d: S = π d²/4, everything else zero. */
void ds_body_init(ds_body *b, const char *name, double diameter_m, double mass_kg);

/* Checks positivity, symmetry and that the inertia tensor is physically
** realisable (positive definite, principal moments obey the triangle
** inequality). */
ds_status ds_body_check(const ds_body *b, ds_error *err);

#endif
