/*
** ff_kinematics.h — the rigid-body kinematics of the free-flight reduction
** (docs/free_flight.md, "Kinematics"): the Vertical Spin Tunnel's X-Y-Z
** (1-2-3) attitude sequence, its direction-cosine matrix, body rates and
** their derivatives from the angle rates, the inverse relation, and the
** Euler 3-2-1 angles of the same matrix.
**
** Sequence (the VST record's RX RY RZ): from the tunnel frame T rotate
** about X by a = RX, then about the new Y by b = RY, then about the new Z
** by c = RZ. With the passive elementary rotations R1, R2, R3,
**   C_bT = R3(c) R2(b) R1(a),   v_body = C_bT v_T,
** and the source paper's T1 (its Eq. 8) is C_bTᵀ = C_Tb. Body rates:
**   ω = R3(c) R2(b) [ȧ 0 0]ᵀ + R3(c) [0 ḃ 0]ᵀ + [0 0 ċ]ᵀ = E(b, c) [ȧ ḃ ċ]ᵀ,
**   E = [  cb cc   sc  0 ]
**       [ −cb sc   cc  0 ]
**       [  sb      0   1 ],
**   ω̇ = E [ä b̈ c̈]ᵀ + Ė [ȧ ḃ ċ]ᵀ,
**   Ė = [ −ḃ sb cc − ċ cb sc   ċ cc  0 ]
**       [  ḃ sb sc − ċ cb cc  −ċ sc  0 ]
**       [  ḃ cb                 0    0 ].
** (The paper's printed Eq. 1 has −cb cc in row 2; Eq. 2 matches the above.)
** det E = cb: the sequence is singular at RY = ±90°, where the inverse
** (angle rates from body rates) does not exist; the forward formulas above
** stay exact there.
*/
#ifndef SID_FF_KINEMATICS_H
#define SID_FF_KINEMATICS_H

/* C_bT of the 1-2-3 sequence (angles in rad). */
void sid_ff_dcm123(double rx, double ry, double rz, double c[3][3]);
/* The 1-2-3 angles of C_bT: ry in [−π/2, π/2], rx and rz in (−π, π]. */
void sid_ff_angles123(const double c[3][3], double *rx, double *ry, double *rz);
/* ω from the angle rates d = [ȧ ḃ ċ]. */
void sid_ff_rates123(double ry, double rz, const double d[3], double omega[3]);
/* ω̇ from the angle rates d and accelerations dd. */
void sid_ff_rate_derivs123(double ry, double rz, const double d[3], const double dd[3], double omega_dot[3]);
/* The angle rates from ω (the inverse of E; singular at ry = ±π/2). */
void sid_ff_angle_rates123(double ry, double rz, const double omega[3], double d[3]);

/* C_bT of the Euler 3-2-1 sequence (yaw ψ, pitch θ, roll φ) and back:
** θ in [−π/2, π/2]. */
void sid_ff_dcm321(double phi, double theta, double psi, double c[3][3]);
void sid_ff_angles321(const double c[3][3], double *phi, double *theta, double *psi);

#endif
