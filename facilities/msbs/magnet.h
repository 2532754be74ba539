/*
** magnet.h — the levitated core: a magnetised cylinder of volume V with
** uniform magnetisation M along the body x axis, treated as a point dipole
** m = V M x_b at the CG (the core is centred on the CG, *assumed*). In the
** field B with gradient G (∂Bi/∂xj) at the core:
**   force  F = V (M·∇)B,  F_i = Σ_j m_j G_ij
**   torque T = V M × B = m × B
**   energy U = −m·B (so F = ∇(m·B) when the field is curl-free, which the
**   interpolated maps are exactly: field_map.h).
** The compass needle: in an axial field Bx a yaw (or pitch) ψ of the core
** gives T_z = −m Bx sin ψ, a magnetic spring k_m = V M Bx.
*/
#ifndef DS_MAGNET_H
#define DS_MAGNET_H

#include "field_map.h"

/* Force and torque (tunnel frame) on the dipole moment_e (A m², tunnel
** frame) in the field v. */
void ds_core_loads(const ds_bfield *v, const double moment_e[3], double force_N[3], double torque_Nm[3]);
/* The dipole's potential energy −m·B (J). */
double ds_core_energy(const ds_bfield *v, const double moment_e[3]);

#endif
