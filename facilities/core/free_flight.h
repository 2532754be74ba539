/*
** free_flight.h — a plain-C free flight without a facility: a body with
** its aerodynamics in a gas (fixed conditions or the standard atmosphere),
** gravity on or off, optional Dryden turbulence, from an initial state for
** a duration, sampled uniformly into a data set. For checks, for
** benchmarks, and for users building their own test rigs.
**
** Channels (SI): t; x y z (CG, earth frame, z down); u v w (CG velocity,
** body axes); phi theta psi (Euler 3-2-1); p q r; alpha beta V (air-relative);
** qbar; alpha_total phi_aero mach alpha_dot beta_dot;
** X Y Z (N) and L M N (N m): total applied external loads (aerodynamic +
** gravity), body axes, moments about the CG;
** CX CY CZ Cl Cm Cn: the aerodynamic coefficients alone (body axes, CG);
** with turbulence, ug vg wg (gust velocity, earth frame). spec.channels
** limits the set to the channels asked for (and t): the per-sample work
** of the others — the equations of motion evaluated at every sample for
** the air data and loads, the Euler angles — is then not done.
** Metadata: facility = "free_flight", truth.<param> for every aerodynamic
** parameter, conditions (density, temperature, pressure, speed_of_sound,
** viscosity, gravity, mass, diameter, area), the inertia tensor about the
** CG (Ixx Iyy Izz Ixy Ixz Iyz, kg m²), the CG from the nose (cg_x cg_y
** cg_z, body axes, m), the integrator's steps and rhs_evals, and, when an
** event ended the run early, event = "left the test volume" and event_time.
**
** The earth frame need not have z down: gravity_direction points gravity
** along any earth axis (a vertical tunnel's frame has it along +x), and a
** constant wind (a tunnel's free stream, earth frame) moves the air, so a
** tunnel flight is integrated in the tunnel's own frame. Channels u v w
** are then relative to that frame, alpha beta V qbar relative to the air.
*/
#ifndef DS_FREE_FLIGHT_H
#define DS_FREE_FLIGHT_H

#include <stdint.h>

#include "aero.h"
#include "air.h"
#include "body.h"
#include "dataset.h"
#include "integrator.h"
#include "turbulence.h"

typedef struct ds_free_flight_spec {
  const ds_body *body;
  const ds_aero *aero;        /* NULL: no aerodynamics */
  ds_air air;                 /* conditions when !use_atmosphere */
  int use_atmosphere;         /* 1976 standard atmosphere at altitude_m − z */
  double altitude_m;
  double gravity_m_s2;        /* magnitude; 0 switches gravity off */
  double gravity_direction[3];/* earth frame, normalised here; all zero (default): +z */
  double wind_m_s[3];         /* constant air velocity, earth frame (default 0: still air) */
  double position_m[3];       /* CG, earth frame */
  double velocity_m_s[3];     /* CG, body axes */
  double euler_rad[3];        /* phi, theta, psi (3-2-1) */
  double rates_rad_s[3];      /* p, q, r */
  double duration_s;
  double sample_rate_hz;
  ds_ode_options ode;
  int turbulence;             /* Dryden gusts on */
  ds_dryden_spec dryden;      /* airspeed_m_s 0: the initial airspeed */
  uint64_t seed, run_index;   /* Philox stream "turbulence" */
  int has_volume;             /* the run ends when the CG leaves this box (earth frame) */
  double volume_min_m[3], volume_max_m[3];
  uint64_t channels;          /* channels to compute, an OR of ds_free_flight_channel_bit(); 0: all. t always */
  int lazy;                   /* 1: the channels other than t are pending (dataset.h), computed from the
                                 stored states when first read, the same values to the bit; a flight whose
                                 channels could fail at a sample (a table without extrapolation, α̇/β̇ force
                                 terms, samples outside the standard atmosphere) is written at once anyway.
                                 0 (default): every channel written before the run returns */
} ds_free_flight_spec;

/* The channel names in data-set order, NULL-terminated (ug vg wg are
** written only with turbulence). */
extern const char *const ds_free_flight_channel_names[];
/* The bit of a channel name for spec.channels; 0 for a name that is not a
** channel (the binding suggests the nearest of ds_free_flight_channel_names). */
uint64_t ds_free_flight_channel_bit(const char *name);

/* Defaults: sea-level standard air (15 °C, 101325 Pa, dry), g = 9.80665,
** 10 s at 1 kHz, ode defaults (Adams, rtol 1e-8). */
void ds_free_flight_defaults(ds_free_flight_spec *s);

/* Runs the flight into a new data set. `it` (may be NULL) is an
** integrator for DS_RB_NSTATE states with at least 1 root function,
** reused across runs (ds_free_flight_integrator makes one). */
ds_status ds_free_flight_run(const ds_free_flight_spec *s, ds_integrator *it, ds_dataset **out, ds_error *err);
ds_status ds_free_flight_integrator(ds_integrator **it, ds_error *err);

#endif
