/*
** ff_kinematics.c — the 1-2-3 and 3-2-1 attitude kinematics of the
** free-flight reduction (ff_kinematics.h has the derivation).
*/
#include "ff_kinematics.h"

#include <math.h>

#include "angles.h"

void sid_ff_dcm123(double rx, double ry, double rz, double c[3][3]) {
  double sa = sin(rx), ca = cos(rx), sb = sin(ry), cb = cos(ry), sc = sin(rz), cc = cos(rz);
  c[0][0] = cc * cb;
  c[0][1] = sc * ca + cc * sb * sa;
  c[0][2] = sc * sa - cc * sb * ca;
  c[1][0] = -sc * cb;
  c[1][1] = cc * ca - sc * sb * sa;
  c[1][2] = cc * sa + sc * sb * ca;
  c[2][0] = sb;
  c[2][1] = -cb * sa;
  c[2][2] = cb * ca;
}

void sid_ff_angles123(const double c[3][3], double *rx, double *ry, double *rz) {
  double s = c[2][0];
  if (s > 1) s = 1;
  if (s < -1) s = -1;
  /* asin loses digits near ±90°; the arctangent of sb over the norm of
  ** the two other entries of the column does not */
  *ry = ds_atan2(s, hypot(c[0][0], c[1][0]));
  *rx = ds_atan2(-c[2][1], c[2][2]);
  *rz = ds_atan2(-c[1][0], c[0][0]);
}

void sid_ff_rates123(double ry, double rz, const double d[3], double omega[3]) {
  double sb = sin(ry), cb = cos(ry), sc = sin(rz), cc = cos(rz);
  omega[0] = cb * cc * d[0] + sc * d[1];
  omega[1] = -cb * sc * d[0] + cc * d[1];
  omega[2] = sb * d[0] + d[2];
}

void sid_ff_rate_derivs123(double ry, double rz, const double d[3], const double dd[3], double omega_dot[3]) {
  double sb = sin(ry), cb = cos(ry), sc = sin(rz), cc = cos(rz);
  double bd = d[1], cd = d[2];
  omega_dot[0] = cb * cc * dd[0] + sc * dd[1] + (-bd * sb * cc - cd * cb * sc) * d[0] + cd * cc * d[1];
  omega_dot[1] = -cb * sc * dd[0] + cc * dd[1] + (bd * sb * sc - cd * cb * cc) * d[0] - cd * sc * d[1];
  omega_dot[2] = sb * dd[0] + dd[2] + bd * cb * d[0];
}

void sid_ff_angle_rates123(double ry, double rz, const double omega[3], double d[3]) {
  double sb = sin(ry), cb = cos(ry), sc = sin(rz), cc = cos(rz);
  /* rows 1–2 of E: [cb cc, sc; −cb sc, cc] [ȧ; ḃ] = [p; q], determinant cb */
  d[0] = (cc * omega[0] - sc * omega[1]) / cb;
  d[1] = sc * omega[0] + cc * omega[1];
  d[2] = omega[2] - sb * d[0];
}

void sid_ff_dcm321(double phi, double theta, double psi, double c[3][3]) {
  double sf = sin(phi), cf = cos(phi), st = sin(theta), ct = cos(theta), sp = sin(psi), cp = cos(psi);
  /* R1(φ) R2(θ) R3(ψ) */
  c[0][0] = ct * cp;
  c[0][1] = ct * sp;
  c[0][2] = -st;
  c[1][0] = sf * st * cp - cf * sp;
  c[1][1] = sf * st * sp + cf * cp;
  c[1][2] = sf * ct;
  c[2][0] = cf * st * cp + sf * sp;
  c[2][1] = cf * st * sp - sf * cp;
  c[2][2] = cf * ct;
}

void sid_ff_angles321(const double c[3][3], double *phi, double *theta, double *psi) {
  *theta = ds_atan2(-c[0][2], hypot(c[0][0], c[0][1]));
  *phi = ds_atan2(c[1][2], c[2][2]);
  *psi = ds_atan2(c[0][1], c[0][0]);
}
