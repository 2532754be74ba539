/*
** tdt_rig.h — the physics shared by the Transonic Dynamics Tunnel's pitch
** rigs (forced oscillation, tdt_fo.c; free-to-oscillate, tdt_fto.c): the test
** gas, the aerodynamic state of a model pitching about a sting pivot, the
** loads a balance at a given station reads, and the pitch equation of motion
** about the pivot.
**
** Assumptions (stated once, used by both rigs):
** - the flow is along the tunnel axis and the model pitches about a
**   horizontal pivot axis on the body x axis, so the pitch attitude is the
**   angle of attack (α = θ) and the pitch rate is α̇ (q = α̇ = θ̇);
** - the aerodynamic state is taken from the attitude only: the CG's small
**   translation on its circle about the pivot (velocity q·d for a CG offset d)
**   is neglected in α (q d / V < 1e-3 rad for d < 3 cm at 60 m/s);
** - tunnel turbulence enters as gusts u′ (axial) and w′ (vertical) uniform
**   over the model: V_eff = V + u′, α_eff = θ + w′/V;
** - gravity acts along the tunnel z axis (down); tunnel frame flat.
**
** Body axes: x forward (out of the nose), y right, z down, origin at the
** nose (stations are negative aft of the nose). The balance rotates with the
** model, so balance axes are body axes.
*/
#ifndef DS_TDT_RIG_H
#define DS_TDT_RIG_H

#include "aero.h"
#include "air.h"
#include "body.h"
#include "ds_status.h"
#include "integrator.h"
#include <stddef.h>

#define DS_G0 9.80665   /* standard gravity, m/s² */

/* The test gas (air or R-134a, dry, at the rig's pressure and temperature)
** is air.h's: ds_air_tunnel gives its density and speed of sound. */

/* Where things are on the rig (stations along the body x axis, m). */
typedef struct ds_tdt_geometry {
  double pivot_x;     /* pitch pivot station */
  double balance_x;   /* balance moment centre station */
} ds_tdt_geometry;

/* The flow seen by the model at one instant. */
typedef struct ds_tdt_flow {
  double density;         /* kg/m³ */
  double velocity;        /* nominal V, m/s (wind off: 0) */
  double speed_of_sound;  /* m/s */
  double gust_u, gust_w;  /* m/s */
  int rolled;             /* 1: the model is rolled 90° on the sting (yaw axis, below) */
} ds_tdt_flow;

/* The yaw axis. With the model rolled +90° about its x axis on the sting,
** the rig's frame (x forward, y the pivot axis, z down) and the body's are
** related by rig y = −body z, rig z = body y: the sting's pitch θ is a yaw
** of the model, β = θ and r = −θ̇, and the balance's pitch-plane loads are
** the model's side force and yawing moment. The rig's dynamics are
** computed in the rig frame with the body rotated into it
** (ds_tdt_roll_body) and the aerodynamic loads rotated from body axes
** (ds_tdt_aero_loads with flow->rolled); what the balance records is
** rotated back to body axes (ds_tdt_rig_to_body), so the reduction and the
** data set are in body axes as for a pitch run. */
typedef enum ds_tdt_axis { DS_TDT_AXIS_PITCH = 0, DS_TDT_AXIS_YAW = 1 } ds_tdt_axis;
void ds_tdt_roll_body(const ds_body *b, ds_body *rolled);
/* v_body from v_rig for a rolled model: (x, y, z)_body = (x, z, −y)_rig. */
void ds_tdt_rig_to_body(const double rig[3], double body[3]);

/* Aerodynamic force (body axes, N) and moment about the CG (N m) at pitch
** attitude θ and rate q; zero when the wind is off (velocity 0). */
ds_status ds_tdt_aero_loads(const ds_aero *aero, const ds_body *b, const ds_tdt_flow *flow,
                            double theta, double q, double force[3], double moment_cg[3],
                            ds_error *err);

/* Loads the balance reads, in balance (= body) axes about the balance
** centre: F = F_aero + m g_b − m a_cg and M = M_aero,cg − (I ω̇ + ω × I ω)
** + (r_cg − r_B) × F, i.e. the model's aerodynamic, gravity and d'Alembert
** inertia loads transmitted to the sting. out[6] = FX FY FZ MX MY MZ. */
void ds_tdt_balance_loads(const ds_body *b, const ds_tdt_geometry *geo, double theta, double q,
                          double qdot, const double force[3], const double moment_cg[3],
                          double out[6]);

/* The same with sin θ and cos θ supplied (the time loops compute them once
** for the wind-on and the wind-off records). */
void ds_tdt_balance_loads_sc(const ds_body *b, const ds_tdt_geometry *geo, double sin_theta, double cos_theta,
                             double q, double qdot, const double force[3], const double moment_cg[3], double out[6]);
/* Both records of one instant at once: the wind-on loads from the
** aerodynamic force and moment given, and the wind-off loads (no flow:
** ds_tdt_aero_loads gives zero) of the same motion — the same numbers as
** two ds_tdt_balance_loads_sc calls, with gravity and inertia computed once. */
void ds_tdt_balance_loads_pair(const ds_body *b, const ds_tdt_geometry *geo, double sin_theta, double cos_theta,
                               double q, double qdot, const double force[3], const double moment_cg[3],
                               double out_on[6], double out_off[6]);

/* Pitch moment about the pivot of the aerodynamic and gravity loads (the
** drive and the bearing act separately), and the pitch inertia about the
** pivot I_P = I_yy + m (r_x² + r_z²). */
double ds_tdt_pivot_moment(const ds_body *b, const ds_tdt_geometry *geo, double theta,
                           const double force[3], const double moment_cg[3]);
double ds_tdt_pivot_inertia(const ds_body *b, const ds_tdt_geometry *geo);

/* Tared balance loads (wind-on minus wind-off, balance axes about the
** balance centre) → aerodynamic coefficients about the CG:
** F_a = ΔF, M_a,cg = ΔM − (r_cg − r_B) × ΔF; C = F/(q̄S), Cm = M/(q̄Sc̄).
** coeff[6] = CX CY CZ Cl Cm Cn. */
void ds_tdt_loads_to_coefficients(const ds_body *b, const ds_tdt_geometry *geo, double qbar,
                                  const double tared[6], double coeff[6]);
/* The same for n samples of whole records: coeff[c][k] from on[c][k] −
** off[c][k] (the wind-on and wind-off balance channels), the numbers
** ds_tdt_loads_to_coefficients gives sample by sample, to the bit. */
void ds_tdt_tared_coefficients(const ds_body *b, const ds_tdt_geometry *geo, double qbar, const double *const on[6],
                               const double *const off[6], size_t n, double *const coeff[6]);

/* ---- pitch ODE integration shared by the torque-driven FO mode and the
** free-to-oscillate rig's stiff fallback: ds_integrate_at (integrator.h)
** with the rig's set-up. */

typedef struct ds_tdt_ode_opts {
  int stiff;          /* 1: BDF (contact with the stops); 0: Adams; both with a dense Newton iteration */
  double rtol, atol;
  double max_step;    /* 0: unlimited; set below the shortest feature (stop contact) */
} ds_tdt_ode_opts;

/* Integrates the integrator's n (>= 2: θ, θ̇ first) states from y0 at t0
** and stores y at the nt non-decreasing output times `times` (>= t0) into
** out[k*n + i]. rhs returns < 0 after recording its failure in rhs_err
** (may be NULL), whose message is then the error. A solver failure is the
** layer's message plus what the state says (a diverging motion, a stiff
** contact) and, for t < 0, that the run was still settling. */
ds_status ds_tdt_ode_solve(ds_integrator *it, ds_ode_rhs_fn rhs, void *user, const ds_error *rhs_err,
                           const double *y0, double t0, const double *times, size_t nt,
                           const ds_tdt_ode_opts *opts, double *out, ds_error *err);

#endif
