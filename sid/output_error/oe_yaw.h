/*
** oe_yaw.h — the MSBS's own reduction as an output-error model
** (oe_model.h): the yaw dynamics of the magnetically suspended model, the
** compass needle with its aerodynamics,
**
**   Izz ψ̈ = m̂ (By cos ψ − Bx sin ψ) − c_m ψ̇ + q̄ S d [Cn0 + Cnβ β + Cnr r̂],
**   β = asin(−sin ψ + (ẏ/V) cos ψ),   r̂ = ψ̇ d/(2V),
**
** The magnetic yaw moment is the core's (a dipole m̂ along body x in the
** field B: T = m̂ x_b × B, its body-z component for a model at zero pitch
** and roll) with Bx(t), By(t) the field at the core as the rig knows it:
** its maps at the EPS position with the recorded currents (channels map_Bx,
** map_By of facility.msbs; the model's inputs). So the controller's effect
** on yaw — the drag winding's field tilting as the position loops move the
** core sideways, the saddle coils' decoupling errors — is in the measured
** inputs, not in the aerodynamics. (The inputs are the model's own C²
** cubic splines through the samples, not the engine's linear
** interpolation, whose kinks at every sample cost CVODES its accuracy.
** The Wiener-smoothed channels map_Bx_smooth, map_By_smooth are taken when
** the record has them.) ẏ is the lateral velocity of the core
** (input channel eps_y_dot, from a smoothing differentiator of the EPS:
** sid.msbs_yaw adds it; absent, zero): the sideslip of a model that moves
** sideways at ẏ is not −ψ. States ψ, ψ̇; output the camera's yaw (cam_psi)
** plus a bias. Parameters: Cn0, Cnb, Cnr (aerodynamics), psi0, psi_dot0,
** psi_bias (per run), core_moment m̂ (A m²) and magnetic_damping c_m
** (N m s/rad; zero in the simulator, which has no eddy currents: a
** nonzero estimate is a defect of the model or the data). q̄ = V = 0 is a
** wind-off release: the suspension alone.
**
** A wind-on record that carries its wind-off release (facility.msbs with
** tare = true: channel tare_cam_psi) is fitted jointly with it, as the TDT
** free-to-oscillate record with its tare: the wind-off release fixes m̂ and
** c_m, the wind-on one Cnβ, Cnr, Cn0 (alone, a wind-on release determines
** only m̂ Bx + q̄ S d Cnβ and c_m − q̄ S d² Cnr/(2V); then m̂ stays at the
** rig's nominal V M from the metadata and c_m at zero). docs/msbs.md §11.
*/
#ifndef SID_OE_YAW_H
#define SID_OE_YAW_H

#include "oe_model.h"

typedef struct sid_oe_yaw_conditions {
  double qbar_pa, velocity_mps, diameter_m, area_m2, inertia_kgm2;
  double core_moment_Am2;        /* default m̂ (the rig's nominal V M, metadata core_moment) */
  char psi_channel[DS_NAME_MAX]; /* measured yaw; "cam_psi" */
  char bx_channel[DS_NAME_MAX], by_channel[DS_NAME_MAX];   /* the rig's field at the core: "map_Bx", "map_By" */
  char vy_channel[DS_NAME_MAX];  /* lateral velocity of the core, m/s ("eps_y_dot"); "" when the record has none */
} sid_oe_yaw_conditions;

/* Conditions from an MSBS record's metadata (qbar_measured,
** velocity_measured, diameter, area, Izz, core_moment); wind_off takes the
** record's wind-off release (q̄ = V = 0, channels tare_<name>). A record
** made with wind = false is wind off too. */
ds_status sid_oe_yaw_conditions_from_dataset(sid_oe_yaw_conditions *c, const ds_dataset *ds, int wind_off,
                                             ds_error *err);
/* A yaw model; joint = 1 makes the suspension (m̂, c_m) free by default
** (a fit with the wind-off release). Start values from the data when ds is
** given (initial states from the first samples, m̂ (wind off) or Cnβ (wind
** on) from the oscillation's frequency). */
sid_oe_model *sid_oe_yaw_new(const sid_oe_yaw_conditions *c, const ds_dataset *ds, int joint, ds_error *err);
/* The models of one MSBS data set: its record, and its wind-off release
** (labelled "tare") when it has one and tare != 0 (tare < 0: when present). */
size_t sid_oe_yaw_models_for_dataset(const ds_dataset *ds, int tare, sid_oe_model **models, ds_error *err);

#endif
