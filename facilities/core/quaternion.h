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
void ds_quat_normalize(double q[4]);

/* Euler 3-2-1 angle rates from body rates (singular at θ = ±90°):
** φ̇ = p + (q sin φ + r cos φ) tan θ, θ̇ = q cos φ − r sin φ,
** ψ̇ = (q sin φ + r cos φ) / cos θ. */
void ds_euler321_rates(double phi, double theta, const double omega[3], double rates[3]);

#endif
