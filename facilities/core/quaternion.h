/*
** quaternion.h — attitude kinematics of the 6DOF core: unit quaternions
** (scalar first, q = [q0, q1, q2, q3]) rotating body axes into the
** tunnel/earth frame, their direction-cosine matrices, the kinematic
** equation with norm control, and Euler 3-2-1 angles.
**
** Euler sequence (docs/methods.md, "Conventions"): from the earth frame,
** yaw ψ about z, then pitch θ about the new y, then roll φ about the new x;
** C_be = Rz(ψ) Ry(θ) Rx(φ) maps body-axis components to earth components
** (v_earth = C_be v_body).
*/
#ifndef DS_QUATERNION_H
#define DS_QUATERNION_H

void ds_quat_from_euler321(double phi, double theta, double psi, double q[4]);
/* θ is in [−π/2, π/2]; φ, ψ in (−π, π]. q need not be normalised. */
void ds_quat_to_euler321(const double q[4], double *phi, double *theta, double *psi);
/* C_be of q / |q| (robust to a slightly denormalised integrated q). */
void ds_quat_to_dcm(const double q[4], double c[3][3]);
/* q̇ = ½ q ⊗ (0, ω) + k (1 − |q|²) q: the second term pulls the norm back to 1
** with rate 2k without changing the rotation (gain k in 1/s; 0 = none). */
void ds_quat_derivative(const double q[4], const double omega[3], double gain, double qdot[4]);

/* The same two as inline functions (the same expressions, so the same
** bits), for the equations of motion, which call them at every right-hand
** side evaluation and every output sample: a call and its argument
** spills cost about as much as the arithmetic. */
static inline void ds_quat_to_dcm_inline(const double q[4], double c[3][3]) {
  double n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  double s = 2.0 / n;
  double a = q[0], b = q[1], cc = q[2], d = q[3];
  c[0][0] = 1 - s * (cc * cc + d * d);
  c[0][1] = s * (b * cc - a * d);
  c[0][2] = s * (b * d + a * cc);
  c[1][0] = s * (b * cc + a * d);
  c[1][1] = 1 - s * (b * b + d * d);
  c[1][2] = s * (cc * d - a * b);
  c[2][0] = s * (b * d - a * cc);
  c[2][1] = s * (cc * d + a * b);
  c[2][2] = 1 - s * (b * b + cc * cc);
}

static inline void ds_quat_derivative_inline(const double q[4], const double w[3], double gain, double qd[4]) {
  double k = gain * (1.0 - (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]));
  qd[0] = 0.5 * (-q[1] * w[0] - q[2] * w[1] - q[3] * w[2]) + k * q[0];
  qd[1] = 0.5 * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]) + k * q[1];
  qd[2] = 0.5 * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2]) + k * q[2];
  qd[3] = 0.5 * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]) + k * q[3];
}
void ds_quat_normalize(double q[4]);

/* Euler 3-2-1 angle rates from body rates (singular at θ = ±90°):
** φ̇ = p + (q sin φ + r cos φ) tan θ, θ̇ = q cos φ − r sin φ,
** ψ̇ = (q sin φ + r cos φ) / cos θ. */
void ds_euler321_rates(double phi, double theta, const double omega[3], double rates[3]);

#endif
