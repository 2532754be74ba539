/*
** controller.h — the MSBS position controller and its power amplifiers.
**
** The control law (documented in docs/msbs.md; gains *assumed*, all
** settable). At each tick k of the controller (rate 1/T, *assumed* 1 kHz)
** with the EPS position p_k and set point r_k, per tunnel axis:
**   e_k = p_k − r_k
**   d_k = α d_{k−1} + (1 − α)(e_k − e_{k−1})/T     α = exp(−2π f_d T)
**   s_k = s_{k−1} + T e_k
**   F_k = F_ff − m (ω² e_k + 2ζω d_k + ω² s_k / T_i)     ω = 2π f_c
** a PID on a filtered derivative giving the force demand (tunnel frame) for
** a model of mass m, with the weight fed forward (F_ff = −m g). The demand
** becomes field demands through the nominal current-to-force map of a core
** with moment m_c along +x (zero yaw: the controller does not know the
** attitude): ∂Bx/∂x = Fx/m_c, ∂By/∂x = Fy/m_c, ∂Bz/∂x = Fz/m_c, with the
** axial field held at Bx (the magnetic spring), By from the optional yaw
** forcing and Bz = 0 (no pitch control: the compass needle). Decoupling:
** the six field quantities q = (Bx, By, Bz, ∂Bx/∂x, ∂By/∂x, ∂Bz/∂x) at the
** centre are linear in the seven currents, q = G I, from the facility's
** measured maps; the currents are the minimum-norm solution I = Gᵀ(GGᵀ)⁻¹ q.
** There is no control of roll, pitch or yaw.
**
** Amplifiers: each current command is clipped to ± the limit (120 A
** continuous) and the coil current follows it as a first-order lag of
** bandwidth f_a (*assumed* 200 Hz); the command is held for the tick, so
** the response is exact: I(t) = c + (I_k − c) e^{−(t − t_k)/τ}.
*/
#ifndef DS_MSBS_CONTROLLER_H
#define DS_MSBS_CONTROLLER_H

#include "coils.h"
#include "ds_status.h"
#include "field_map.h"

enum { DS_MSBS_NQ = 6 };

typedef struct ds_msbs_control_gains {
  double rate_hz;             /* controller tick 1/T */
  double frequency_hz;        /* f_c */
  double damping;             /* ζ */
  double integral_time_s;     /* T_i */
  double derivative_cutoff_hz;/* f_d */
} ds_msbs_control_gains;

typedef struct ds_msbs_controller {
  ds_msbs_control_gains gains;
  double mass_kg, moment_Am2, bx_T;
  double kp, kd, ki, alpha, T;
  double alloc[DS_MSBS_NCIRCUITS][DS_MSBS_NQ];   /* I = alloc q */
  double ff_N[3];
  double e_prev[3], d[3], s[3];
  int started;
} ds_msbs_controller;

/* The six quantities q of a field value (see above). */
void ds_msbs_field_quantities(const ds_bfield *v, double q[DS_MSBS_NQ]);

/* Allocation from the quantities of each circuit at the centre per ampere
** (G[q][c]); DS_EINVAL when the circuits cannot produce all six
** quantities independently (GGᵀ singular). */
ds_status ds_msbs_allocation(const double G[DS_MSBS_NQ][DS_MSBS_NCIRCUITS],
                             double alloc[DS_MSBS_NCIRCUITS][DS_MSBS_NQ], ds_error *err);

/* Sets the gains and the model; the integral state starts at the value
** whose output is the force `hold_N` (tunnel frame) at zero error. */
void ds_msbs_controller_init(ds_msbs_controller *c, const ds_msbs_control_gains *g, double mass_kg,
                             double moment_Am2, double bx_T, double gravity_m_s2, const double hold_N[3]);
/* One tick: the force demand and the current commands for it. */
void ds_msbs_controller_step(ds_msbs_controller *c, const double eps_m[3], const double ref_m[3], double by_T,
                             double force_N[3], double currents_A[DS_MSBS_NCIRCUITS]);
/* The current commands of a force demand (used for the initial currents). */
void ds_msbs_currents_for(const ds_msbs_controller *c, const double force_N[3], double by_T,
                          double currents_A[DS_MSBS_NCIRCUITS]);

#endif
