/*
** quaternion.c — quaternion kinematics and Euler 3-2-1 conversions
** (quaternion.h). The formulas are the standard ones for a scalar-first
** body-to-earth quaternion; test_rigid_body.c checks them by round trip.
*/
#include "quaternion.h"

#include <math.h>

#include "angles.h"
void ds_quat_from_euler321(double phi, double theta, double psi, double q[4]) {
  double cf = cos(phi / 2), sf = sin(phi / 2), ct = cos(theta / 2), st = sin(theta / 2);
  double cp = cos(psi / 2), sp = sin(psi / 2);
  q[0] = cf * ct * cp + sf * st * sp;
  q[1] = sf * ct * cp - cf * st * sp;
  q[2] = cf * st * cp + sf * ct * sp;
  q[3] = cf * ct * sp - sf * st * cp;
}

void ds_quat_to_euler321(const double q[4], double *phi, double *theta, double *psi) {
  double n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  double s = 2 * (q[0] * q[2] - q[3] * q[1]) / n;
  *phi = ds_atan2(2 * (q[0] * q[1] + q[2] * q[3]), n - 2 * (q[1] * q[1] + q[2] * q[2]));
  *theta = asin(s > 1 ? 1 : s < -1 ? -1 : s);
  *psi = ds_atan2(2 * (q[0] * q[3] + q[1] * q[2]), n - 2 * (q[2] * q[2] + q[3] * q[3]));
}

void ds_quat_to_dcm(const double q[4], double c[3][3]) { ds_quat_to_dcm_inline(q, c); }

void ds_quat_derivative(const double q[4], const double w[3], double gain, double qd[4]) {
  ds_quat_derivative_inline(q, w, gain, qd);
}

void ds_quat_normalize(double q[4]) {
  double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (n > 0)
    for (int i = 0; i < 4; i++) q[i] /= n;
}

void ds_euler321_rates(double phi, double theta, const double w[3], double r[3]) {
  double sf = sin(phi), cf = cos(phi), ct = cos(theta);
  double a = w[1] * sf + w[2] * cf;
  r[0] = w[0] + a * tan(theta);
  r[1] = w[1] * cf - w[2] * sf;
  r[2] = a / ct;
}
