/*
** magnet.c — force, torque and energy of the magnetised core as a point
** dipole in the interpolated field (magnet.h).
*/
#include "magnet.h"

void ds_core_loads(const ds_bfield *v, const double m[3], double F[3], double T[3]) {
  for (int i = 0; i < 3; i++) F[i] = v->G[i][0] * m[0] + v->G[i][1] * m[1] + v->G[i][2] * m[2];
  T[0] = m[1] * v->B[2] - m[2] * v->B[1];
  T[1] = m[2] * v->B[0] - m[0] * v->B[2];
  T[2] = m[0] * v->B[1] - m[1] * v->B[0];
}

double ds_core_energy(const ds_bfield *v, const double m[3]) {
  return -(m[0] * v->B[0] + m[1] * v->B[1] + m[2] * v->B[2]);
}
