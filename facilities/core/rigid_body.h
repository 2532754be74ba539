/*
** rigid_body.h — the fixed-mass 6DOF equations of motion every facility
** composes. 13 states:
**
**   y[0..2]   x, y, z     CG position in the tunnel/earth frame (m; z down)
**   y[3..5]   u, v, w     CG velocity relative to that frame, body axes (m/s)
**   y[6..9]   q0..q3      body-to-earth attitude quaternion, scalar first
**   y[10..12] p, q, r     body rates relative to the (inertial) frame (rad/s)
**
**   F = m (V̇ + ω×V),  M_cg = I ω̇ + ω×Iω  (full inertia tensor about the CG)
**
** Forces and moments come from providers — aerodynamics, gravity, a
** constraint or drive (sting, pivot), magnetic suspension — each a function
** pointer and a context, composed by the facility and evaluated with no
** allocation. A provider sees the kinematics (ds_rb_kin) and returns body-axis
** force and moment about the CG; one acting at another point uses
** ds_rb_force_at(), which is where the CG offset from the geometric origin
** (body.h: cg from the nose) enters.
**
** Aerodynamic α̇ and β̇ terms are implicit: providers return the partial
** derivatives of their loads with respect to α̇ and β̇ and ds_rb_derivatives
** solves the 2×2 linear system for α̇, β̇ exactly (nothing lagged).
**
** Constraints: fix_translation keeps the CG's earth velocity constant (a
** rig: wind-tunnel sting or pivot at the CG); lock_rotation[i] holds body
** rate i constant (a 1- or 2-DOF rotational rig; the free rates solve the
** corresponding rows of the inertia equation, products included).
*/
#ifndef DS_RIGID_BODY_H
#define DS_RIGID_BODY_H

#include <stddef.h>

#include "aero.h"
#include "air.h"
#include "body.h"
#include "ds_status.h"

enum { DS_RB_POS = 0, DS_RB_VEL = 3, DS_RB_QUAT = 6, DS_RB_RATE = 10, DS_RB_NSTATE = 13 };
#define DS_RB_MAX_PROVIDERS 8

/* Everything a provider may need, computed once per evaluation. */
typedef struct ds_rb_kin {
  double t;
  const ds_body *body;
  double pos_m[3];        /* CG, earth frame */
  double vel_body[3];     /* CG velocity, body axes */
  double quat[4];         /* normalised */
  double omega[3];        /* p, q, r */
  double dcm[3][3];       /* body → earth: v_earth = dcm v_body */
  double vel_earth[3];
  double wind_earth[3];   /* air velocity at the CG, earth frame */
  double v_air_body[3];   /* CG velocity relative to the air, body axes */
  double airspeed;        /* |v_air_body| */
  double alpha, beta;     /* atan2(w_a, u_a), asin(v_a / V) (0 at zero airspeed) */
  double alpha_dot, beta_dot;  /* 0 while providers run (they return partials);
                                  the solved values in ds_rb_eval */
} ds_rb_kin;

typedef struct ds_rb_loads {
  double force[3];         /* N, body axes */
  double moment[3];        /* N m about the CG, body axes */
  double dforce_dadot[3];  /* ∂force/∂α̇ (N per rad/s); likewise below */
  double dforce_dbdot[3];
  double dmoment_dadot[3];
  double dmoment_dbdot[3];
} ds_rb_loads;

/* A provider adds nothing itself: it fills *out (zeroed by the caller).
** It may fail (an aerodynamic table left its range): return the status and
** fill err; the integrator stops with that message. */
typedef ds_status (*ds_rb_provider_fn)(void *ctx, const ds_rb_kin *k, ds_rb_loads *out, ds_error *err);

typedef struct ds_rb_provider {
  const char *name;        /* "aero", "gravity", "sting", ... (static string) */
  ds_rb_provider_fn fn;
  void *ctx;
} ds_rb_provider;

/* Air motion in the earth frame at the CG: velocity and its time derivative
** along the path (turbulence, a tunnel's free stream). */
typedef void (*ds_rb_wind_fn)(void *ctx, double t, const double pos_m[3], double wind[3], double wind_rate[3]);

typedef struct ds_rigid_body {
  ds_body body;
  double inertia_inv_free[3][3];   /* inverse of the free-rate block of I (zero rows for locked rates) */
  size_t nproviders;
  ds_rb_provider provider[DS_RB_MAX_PROVIDERS];
  ds_rb_wind_fn wind;              /* NULL: still air */
  void *wind_ctx;
  int fix_translation;
  int lock_rotation[3];
  double quat_gain;                /* quaternion norm control k (1/s), default 1 */
} ds_rigid_body;

/* Result of one evaluation when the caller wants more than ẏ. */
typedef struct ds_rb_eval {
  ds_rb_kin kin;                           /* with the solved alpha_dot, beta_dot */
  ds_rb_loads each[DS_RB_MAX_PROVIDERS];   /* per provider, α̇/β̇ terms included */
  double force[3], moment[3];              /* totals, body axes, about the CG */
} ds_rb_eval;

/* Checks the body (ds_body_check) and sets up a free body, still air, no
** providers. */
ds_status ds_rb_init(ds_rigid_body *rb, const ds_body *body, ds_error *err);
ds_status ds_rb_add_provider(ds_rigid_body *rb, const char *name, ds_rb_provider_fn fn, void *ctx, ds_error *err);
/* Applies fix_translation / lock_rotation after they are changed. */
ds_status ds_rb_set_constraints(ds_rigid_body *rb, int fix_translation, const int lock_rotation[3], ds_error *err);

/* ẏ at (t, y). ev (may be NULL) receives the kinematics and the loads. With
** ev given, ydot may be NULL: only ev is filled (the kinematics with the
** solved α̇, β̇ and the loads, the same numbers as with ydot), for output
** code that evaluates the model at a sample. No allocation. */
ds_status ds_rb_derivatives(const ds_rigid_body *rb, double t, const double *y, double *ydot, ds_rb_eval *ev,
                            ds_error *err);

/* What output code reads at a sample of a body whose providers are only
** gravity and the aerodynamics (a free flight): the numbers
** ds_rb_derivatives(rb, t, y, NULL, ev) gives for them, to the bit. */
#define DS_RB_SAMPLE_PROVIDERS 2
typedef struct ds_rb_sample {
  double alpha, beta, airspeed, alpha_dot, beta_dot;   /* ev.kin's */
  double v_air_body[3], wind_earth[3];                 /* ev.kin's */
  double force[3], moment[3];                          /* ev.force, ev.moment: totals, α̇/β̇ terms included */
  int has_aero;                                        /* an aerodynamic provider, and V > 0: */
  double aero_force[3], aero_moment[3];                /* its loads (ev.each[its index], α̇/β̇ terms included) */
  double density_kg_m3, speed_of_sound_m_s;            /* and the gas they used */
} ds_rb_sample;
/* Does ds_rb_sample_eval apply to rb: every provider ds_rb_gravity_provider
** or ds_rb_aero_provider (at most one), at most DS_RB_SAMPLE_PROVIDERS? */
int ds_rb_sample_applies(const ds_rigid_body *rb);
/* ds_rb_derivatives' evaluation for output (ev, no ydot) of such a body,
** on locals and without what the sample's channels do not read (the
** normalised quaternion, the earth velocity, every provider's loads):
** the same code for the kinematics, loads and α̇/β̇ solution, so the same
** values (tests/c/test_rigid_body.c compares them to the bit). */
ds_status ds_rb_sample_eval(const ds_rigid_body *rb, double t, const double *y, ds_rb_sample *out, ds_error *err);

/* Initial state from CG position (earth), body velocity, Euler 3-2-1 angles
** (rad) and body rates. */
void ds_rb_state_init(double y[DS_RB_NSTATE], const double pos_m[3], const double vel_body[3], double phi,
                      double theta, double psi, const double omega[3]);

/* Adds a force F (body axes, N) acting at point_from_nose_m (body axes, from
** the geometric origin) to loads: force += F, moment += (r − r_cg) × F. */
void ds_rb_force_at(const ds_body *body, const double force[3], const double point_from_nose_m[3], ds_rb_loads *loads);

/* Kinetic energy ½ m V² + ½ ωᵀIω (J) and angular momentum about the CG in
** the earth frame, C_be I ω (kg m²/s). */
double ds_rb_kinetic_energy(const ds_rigid_body *rb, const double *y);
void ds_rb_angular_momentum_earth(const ds_rigid_body *rb, const double *y, double h[3]);

/* ---------------------------------------------------------- providers */

/* Uniform gravity: ctx is a ds_rb_gravity (earth-frame acceleration,
** (0, 0, 9.80665) m/s² for z down). */
typedef struct ds_rb_gravity {
  double g_earth[3];
} ds_rb_gravity;
ds_status ds_rb_gravity_provider(void *ctx, const ds_rb_kin *k, ds_rb_loads *out, ds_error *err);

/* Aerodynamics from a ds_aero model in a gas: constant conditions (air), or
** the standard atmosphere at altitude altitude0_m − z when use_atmosphere. */
typedef struct ds_rb_aero {
  const ds_aero *aero;
  ds_air air;
  int use_atmosphere;
  double altitude0_m;
  /* Written by every evaluation with V > 0: the density and speed of sound
  ** it used, so output code that evaluated the provider at a sample need
  ** not evaluate the standard atmosphere there again. */
  double last_density_kg_m3, last_speed_of_sound_m_s;
} ds_rb_aero;
ds_status ds_rb_aero_provider(void *ctx, const ds_rb_kin *k, ds_rb_loads *out, ds_error *err);
/* Gas at the body's position for this provider (the standard atmosphere when
** use_atmosphere). */
ds_status ds_rb_aero_air(const ds_rb_aero *a, const ds_rb_kin *k, ds_air *air, ds_error *err);
/* The aerodynamic state and coefficients at the kinematics k (with its
** alpha_dot/beta_dot), for output channels. */
ds_status ds_rb_aero_coeffs(const ds_rb_aero *a, const ds_rb_kin *k, ds_aero_state *s, ds_aero_coeffs *c,
                            ds_error *err);

#endif
