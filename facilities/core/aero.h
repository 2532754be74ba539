/*
** aero.h — aerodynamic models: the "true" aerodynamics of a simulation.
** A model maps the aerodynamic state (α, β, αT, φA, non-dimensional rates,
** α̇ and β̇, Mach) to body-axis force and moment coefficients about the CG.
**
** Kinds: linear derivatives (aero.linear), α-dependent tables (aero.table,
** total angle of attack), and the nonlinear capsule damping option
** Cmq(αT) = C0 [1 − (αT/αz)²] that produces a limit cycle.
**
** α̇ and β̇ enter linearly, so ds_aero_eval also returns the partial
** derivatives of the coefficients with respect to α̇ĉ = α̇ c̄/(2V) and
** β̇ĉ; the equations of motion solve the resulting small linear system
** (implicit, nothing lagged from the previous step).
**
** Parameters are named (CA, CNa, Cm0, Cma, Cmq, Cnb, Cnr, Clp, ...) so that
** estimators and campaigns address them by name; see docs/reference/aero.md.
*/
#ifndef DS_AERO_H
#define DS_AERO_H

#include <math.h>
#include <stddef.h>

#include "angles.h"
#include "ds_status.h"

typedef struct ds_aero_state {
  double alpha_rad;        /* atan2(w, u) */
  double beta_rad;         /* asin(v / V) */
  double alpha_total_rad;  /* acos(u / V) */
  double phi_aero_rad;     /* aerodynamic roll atan2(v, w) */
  double phat, qhat, rhat; /* p c̄/(2V), q c̄/(2V), r c̄/(2V) */
  double alpha_dot_hat;    /* α̇ c̄/(2V) */
  double beta_dot_hat;     /* β̇ c̄/(2V) */
  double mach;
} ds_aero_state;

typedef struct ds_aero_coeffs {
  double CX, CY, CZ;       /* body-axis force coefficients (CA = −CX, CN = −CZ) */
  double Cl, Cm, Cn;       /* roll, pitch, yaw moment coefficients about the CG */
} ds_aero_coeffs;

typedef struct ds_aero ds_aero;   /* opaque */

void ds_aero_free(ds_aero *a);
ds_aero *ds_aero_clone(const ds_aero *a);

/* Named parameters: set/get by name (DS_ENOTFOUND for an unknown name). */
ds_status ds_aero_set(ds_aero *a, const char *name, double value, ds_error *err);
int ds_aero_get(const ds_aero *a, const char *name, double *value);
size_t ds_aero_param_count(const ds_aero *a);
const char *ds_aero_param_name(const ds_aero *a, size_t i);
/* Value of parameter i (NaN past the end): with the names, every number the
** model computes from (a cache's key). */
double ds_aero_param_value(const ds_aero *a, size_t i);

/* Coefficients at s. d_dadot and d_dbdot (either may be NULL) receive the
** partials with respect to alpha_dot_hat and beta_dot_hat; c includes the
** α̇/β̇ terms evaluated at s->alpha_dot_hat, s->beta_dot_hat. Fails (for a
** table without extrapolation) when the state leaves the table. */
ds_status ds_aero_eval(const ds_aero *a, const ds_aero_state *s, ds_aero_coeffs *c,
                       ds_aero_coeffs *d_dadot, ds_aero_coeffs *d_dbdot, ds_error *err);

/* ---- construction (added by the core: the kinds of aero.h's header) ---- */

typedef enum ds_aero_kind { DS_AERO_LINEAR, DS_AERO_TABLE } ds_aero_kind;

/* A linear model with every derivative zero (set them by name). Parameters,
** per radian, q̂ = q c̄/(2V):
**   CX = −CA
**   CY = CY0 + CYb β + CYbdot β̇̂
**   CZ = −(CN0 + CNa α + CNadot α̇̂)
**   Cl = Cl0 + Clp p̂
**   Cm = Cm0 + Cma α + Cmq q̂ + Cmadot α̇̂
**   Cn = Cn0 + Cnb β + Cnr r̂ + Cnbdot β̇̂
** Cmq is the combined damping Cmq + Cmα̇ unless Cmadot is also given (then
** the two are separate). Optional nonlinear capsule damping, enabled when
** alpha_z > 0: Cmq and Cnr are replaced by C0 [1 − (αT/αz)²]. NULL only when
** out of memory. */
ds_aero *ds_aero_linear_new(void);

/* A total-angle-of-attack table for an axisymmetric capsule: CA(αT), CN(αT),
** Cm(αT) and optionally Cmq(αT) (NULL: zero) at n >= 2 strictly increasing
** angles alpha_rad[] (αT >= 0), linearly interpolated. The normal force and
** the moment are resolved along the aerodynamic roll angle φA:
**   CY = −CN sin φA, CZ = −CN cos φA, Cm = Cm(αT) cos φA, Cn = −Cm(αT) sin φA,
** the damping Cmq(αT) acts on q̂ (pitch) and r̂ (yaw), and the scalar
** parameters Cl0, Clp, Cmadot, C0, alpha_z act as in the linear model.
** Outside the table a look-up is a DS_ERANGE error naming the angle and the
** table's range unless `extrapolate` (then the end segments extend). */
ds_status ds_aero_table_new(size_t n, const double *alpha_rad, const double *CA, const double *CN,
                            const double *Cm, const double *Cmq, int extrapolate,
                            ds_aero **out, ds_error *err);

ds_aero_kind ds_aero_kind_of(const ds_aero *a);
/* Table geometry (0 / NULL for a linear model). */
size_t ds_aero_table_size(const ds_aero *a);
const double *ds_aero_table_alpha(const ds_aero *a);
int ds_aero_table_extrapolates(const ds_aero *a);

/* One-line description ("aero.linear{ CA = 1.05, ... }"), truncated to size. */
void ds_aero_describe(const ds_aero *a, char *buf, size_t size);

/* The aerodynamic state from the air-relative body velocity (m/s), body
** rates (rad/s), reference length c̄ (m), α̇, β̇ (rad/s) and Mach number.
** At zero airspeed the angles and non-dimensional rates are zero. */
void ds_aero_state_from_motion(const double v_air_body[3], const double omega_body[3],
                               double cbar_m, double alpha_dot, double beta_dot, double mach,
                               ds_aero_state *s);

/* Does the model read alpha_total_rad / phi_aero_rad (a table, or the
** nonlinear damping)? A linear model without alpha_z does not, and the
** equations of motion then skip those two arctangents. */
int ds_aero_uses_total_angle(const ds_aero *a);

/* The aerodynamic state when airspeed V > 0, α and β are already known (the
** same formulas as ds_aero_state_from_motion, so the result is identical);
** αT and φA are computed only when total_angles, else left 0. */
void ds_aero_state_from_angles(const double v_air_body[3], const double omega_body[3], double V, double alpha,
                               double beta, double cbar_m, double alpha_dot, double beta_dot, double mach,
                               int total_angles, ds_aero_state *s);
/* The same, inline (the equations of motion call it at every evaluation). */
static inline void ds_aero_state_from_angles_inline(const double v[3], const double w[3], double V, double alpha,
                                                    double beta, double cbar_m, double alpha_dot, double beta_dot,
                                                    double mach, int total_angles, ds_aero_state *s) {
  double k = cbar_m / (2.0 * V);
  s->mach = mach;
  s->alpha_rad = alpha;
  s->beta_rad = beta;
  if (total_angles) {
    s->alpha_total_rad = ds_atan2(sqrt(v[1] * v[1] + v[2] * v[2]), v[0]);
    s->phi_aero_rad = ds_atan2(v[1], v[2]);
  } else {
    s->alpha_total_rad = s->phi_aero_rad = 0;
  }
  s->phat = w[0] * k;
  s->qhat = w[1] * k;
  s->rhat = w[2] * k;
  s->alpha_dot_hat = alpha_dot * k;
  s->beta_dot_hat = beta_dot * k;
}

#endif
