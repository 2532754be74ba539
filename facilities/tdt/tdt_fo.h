/*
** tdt_fo.h — the Transonic Dynamics Tunnel forced-oscillation test: a
** sting-mounted model driven in pitch about a pivot, a 6-component balance,
** an angle encoder and a dynamic-pressure transducer, each channel through
** the data system's anti-alias filter, plus the wind-off tare run with the
** same motion; the facility's own reduction (tdt_reduce.h) then gives the
** coefficient histories that the forced-oscillation methods (sid/forced_oscillation/fo_methods.h)
** and regression use.
**
** Modes:
**   motion  α = α0 + A sin ωt is prescribed: the motion, rate and
**           acceleration are analytic, no ODE is integrated;
**   torque  the drive torque is prescribed, τ_c = τ0 + τA sin ωt, through a
**           first-order motor lag with torque and rate limits; the pitch
**           motion about the pivot responds (1-DOF ODE, CVODES). Unless given,
**           τ0 and τA are sized from a linearised pre-test prediction so the
**           response has mean α0 and amplitude ≈ A; the run starts on the
**           predicted periodic solution and settles `settle_cycles` cycles
**           before recording (the damping ratio is ~0.5 %, so starting from
**           rest would need tens of seconds to settle).
**
** Noise sources (names of the facility's noise set, defaults in
** ds_tdt_fo_default_noise): balance, balance_bias, balance_drift,
** balance_interaction (balance.h), encoder (white, rad), q (white, fraction
** of the transducer full scale), turbulence (gusts, sensors.h).
*/
#ifndef DS_TDT_FO_H
#define DS_TDT_FO_H

#include "facility.h"
#include "tdt_rig.h"

typedef enum ds_fo_mode { DS_FO_MOTION = 0, DS_FO_TORQUE = 1 } ds_fo_mode;

typedef struct ds_tdt_fo {
  ds_facility base;
  int mode;                    /* ds_fo_mode */
  int axis;                    /* ds_tdt_axis: pitch, or yaw (rolled 90°, tdt_rig.h) */
  int gas;                     /* ds_gas: air or R-134a (air.h) */
  double velocity;             /* m/s */
  double mean_alpha, amplitude;/* rad */
  double frequency;            /* Hz */
  double cycles;               /* recorded cycles (may be fractional: the methods trim) */
  double sample_rate;          /* Hz */
  double oversample;           /* internal rate = oversample × sample_rate (integer) */
  double filter_order;         /* anti-alias Butterworth order: 0 (off), 2, 4, 6, 8 */
  double filter_cutoff;        /* Hz; NaN: sample_rate / 4 */
  double pressure, temperature;/* Pa, K: gas state (density, speed of sound) */
  double dewpoint;             /* K; NaN: dry air */
  double density, speed_of_sound; /* NaN: from the gas state */
  double pivot;                /* pivot station, m from the nose (NaN: the CG) */
  double balance_station;      /* balance moment centre (NaN: the pivot) */
  double full_scale[6];        /* balance full scale per component (NaN: default) */
  double q_full_scale;         /* Pa (NaN: 2 × nominal q̄) */
  double turbulence_length;    /* gust length scale, m */
  double harmonics;            /* harmonics of the reduction's encoder fit */
  /* torque mode */
  double settle_cycles;
  double motor_time_constant;  /* s */
  double torque_mean, torque_amplitude;   /* N m (NaN: sized) */
  double torque_limit;         /* N m (NaN: 3 × the sized peak) */
  double rate_limit;           /* rad/s (NaN: 2 × A ω) */
} ds_tdt_fo;

/* A spec with the declared defaults (motion mode, 60 m/s air, α0 = 4°,
** A = 10°, 2 Hz, 8 cycles, 1 kHz, default noise; the field table is in
** tdt_fo.c and help(facility.tdt_fo)). Free with ds_facility_destroy. */
ds_tdt_fo *ds_tdt_fo_new(void);
/* The default noise set: the white measurement sources of methods.md: balance 0.1 % FS, q 0.05 % FS,
** encoder 0.01° (assumed); turbulence by name only (see tdt_fo.c). */
void ds_tdt_fo_default_noise(ds_noise_set *ns);
/* Names a noise set of tdt_fo may contain, NULL-ended. */
extern const char *const ds_tdt_fo_noise_sources[];
/* ds_facility_check: every declared field in its range, then the checks
** across fields, then the noise-source names; messages name the field. */
ds_status ds_tdt_fo_check(const ds_tdt_fo *f, ds_error *err);

extern const ds_facility_ops ds_tdt_fo_ops;

#endif
