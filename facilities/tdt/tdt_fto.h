/*
** tdt_fto.h — the TDT free-to-oscillate test: the model on a pitch pivot
** bearing is held at release_alpha in the flow, released, and decays freely;
** the encoder records α(t). A wind-off release from the same angle (the
** tare) records the mechanism alone: bearing friction and the centring
** spring, whose damping the reduction removes.
**
** Pitch about the pivot (1-DOF; DOP853, CVODES BDF when that fails: tdt_fto.c):
**   I_P θ̈ = M_aero,P(θ, θ̇) + M_gravity,P(θ) − k_s (θ − θ_s)
**           − c_v θ̇ − T_c tanh(θ̇ / ω_ε) + M_stop(θ, θ̇)
** - bearing friction: viscous c_v plus Coulomb T_c, the Coulomb sign
**   function regularised as tanh(θ̇/ω_ε) (ω_ε = coulomb_rate, default
**   1e-3 rad/s: below it the bearing acts as a stiff viscous damper
**   T_c/ω_ε, which stands in for stiction without a switching event);
** - centring spring k_s (assumed 0.5 N m/rad, neutral θ_s = 0): without it a
**   model pivoted at its CG has no wind-off restoring moment and the tare
**   run could not oscillate;
** - mechanical stops at stop_low/stop_high: stiff contact, a one-sided
**   spring–damper k_c (θ − θ_stop) + c_c θ̇ that only pushes (never pulls),
**   integrated with the step limited to resolve the contact (chosen
**   over root-finding events because an impact with a restitution law would
**   need a model for the restitution coefficient anyway; the contact
**   stiffness gives it implicitly).
** Yaw: with axis = "yaw" the model is rolled 90° on the sting (tdt_rig.h,
** "The yaw axis"): the pivot's θ is the model's sideslip β, θ̇ = −r, the
** aerodynamic moment about the pivot is −q̄Sc̄ Cn and the inertia is the
** rolled body's (I_zz about the pivot). The recorded channels alpha and
** tare_alpha are the sting's angle θ (= β) and the metadata says
** axis = "yaw"; the reductions then report Cnb, Cnr (and Cn0).
** Noise sources: encoder (white, rad), q (white, fraction of FS),
** turbulence (gusts). The balance is not modelled here: the bearing passes no
** pitch moment, so the balance's pitch component carries no damping data.
*/
#ifndef DS_TDT_FTO_H
#define DS_TDT_FTO_H

#include "facility.h"
#include "tdt_rig.h"

typedef struct ds_tdt_fto {
  ds_facility base;
  int axis;                    /* ds_tdt_axis: pitch, or yaw (rolled 90°, tdt_rig.h) */
  int gas;                     /* ds_gas: air or R-134a (air.h) */
  double velocity, release_alpha, duration, sample_rate, oversample;
  double filter_order, filter_cutoff;
  double pressure, temperature, dewpoint, density, speed_of_sound;   /* Pa, K, K (NaN: dry), kg/m^3, m/s */
  double pivot;
  double viscous, coulomb, coulomb_rate;      /* N m s/rad, N m, rad/s */
  double spring, spring_alpha;                /* N m/rad, rad */
  double stop_low, stop_high;                 /* rad */
  double stop_stiffness, stop_damping;        /* N m/rad, N m s/rad */
  double q_full_scale, turbulence_length;
} ds_tdt_fto;

ds_tdt_fto *ds_tdt_fto_new(void);
void ds_tdt_fto_default_noise(ds_noise_set *ns);
extern const char *const ds_tdt_fto_noise_sources[];
ds_status ds_tdt_fto_check(const ds_tdt_fto *f, ds_error *err);
extern const ds_facility_ops ds_tdt_fto_ops;

#endif
