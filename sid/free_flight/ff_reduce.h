/*
** ff_reduce.h — the free-flight data reduction (the source paper's Eq. 1–10,
** after Sykes; docs/free_flight.md): from a Vertical Spin Tunnel record in
** the layout of the paper's Table 1 to time histories of the aerodynamic
** coefficients, every intermediate quantity kept as a channel.
**
**  1. smooth RX RY RZ (attitude, the 1-2-3 sequence of ff_kinematics.h)
**     and TX TY TZ (the tracked nose in the tunnel frame T) by the Fourier
**     sine series with a Wiener cutoff chosen per channel (smooth.h), with
**     analytic first and second derivatives;
**  2. body rates ω and accelerations ω̇ from the angle rates (Eq. 1–2);
**  3. the nose's velocity in body axes U0 = C_bT Ṫ (Eq. 6) and its
**     derivative U̇0 = Ċ_bT Ṫ + C_bT T̈ with Ċ_bT = −[ω×] C_bT (Eq. 7); the
**     CG's U = U0 + ω × r_cg, U̇ = U̇0 + ω̇ × r_cg (Eq. 3–5), r_cg the CG
**     from the nose in body axes;
**  4. total force F = m (U̇ + ω × U) and moment about the CG
**     M = I ω̇ + ω × I ω with the full inertia tensor (Eq. 9–10); gravity
**     m g C_bT ĝ removed from F (it has no moment about the CG);
**  5. the air-relative velocity U_a = U − C_bT w_T with the free stream
**     w_T = (−V, 0, 0) (the air moves up, along −X_T, at the measured V),
**     V_a = |U_a|, α = atan2(w_a, u_a),
**     β = asin(v_a/V_a), p̂ q̂ r̂ = (p q r) c̄/(2 V_a);
**  6. coefficients: aerodynamic force over q̄S, moment over q̄Sc̄, with q̄
**     from the measured Q (which carries the fan tone): Q (V_a/V)² by
**     default (the free-stream probe's reading carried to the model's own
**     airspeed), or Q itself as the paper does.
**
** Input channels and units (converted by the unit label of each channel):
** t (s); RX RY RZ (deg or rad); TX TY TZ (ft, inch, mm, cm or m);
** V (ft/s, fps or m/s); Q (psf, Pa, kPa or psi). Metadata read (each can be
** overridden in the options): mass (kg), Ixx Iyy Izz Ixy Ixz Iyz (kg m²,
** tensor entries about the CG, products with the sign I_xy = −∫xy dm, as
** body.h), cg_x cg_y cg_z (CG from the nose, body axes, m), diameter (m),
** area (m², default π d²/4), gravity (m/s², along +X_T).
**
** Plain C, no global state.
*/
#ifndef SID_FF_REDUCE_H
#define SID_FF_REDUCE_H

#include <stddef.h>

#include "dataset.h"
#include "ds_status.h"
#include "smooth.h"

enum { SID_FF_NSMOOTH = 6 };   /* RX RY RZ TX TY TZ, in that order */
extern const char *const sid_ff_smoothed_names[SID_FF_NSMOOTH];

typedef enum sid_ff_qbar {
  SID_FF_QBAR_SCALED = 0,    /* Q (V_a / V)²: the measured Q at the model's airspeed (default) */
  SID_FF_QBAR_MEASURED = 1   /* Q as measured (the source paper) */
} sid_ff_qbar;

typedef struct sid_ff_options {
  double cutoff_hz[SID_FF_NSMOOTH]; /* > 0: set by hand; 0 (default): the Wiener cutoff */
  int cutoff_highest;               /* 1: every channel at the highest of the six Wiener cutoffs
                                    ** (cutoff_hz ignored); 0 (default): each its own */
  int end_fit;                      /* smoothing's end fits (default 1, smooth.h) */
  sid_ff_qbar qbar;
  double trim_s;                    /* output leaves out the first and last trim_s; < 0 (default):
                                    ** automatic, one period of the lowest cutoff frequency of the
                                    ** six channels (where the smoothing's end effects have died
                                    ** out; docs/free_flight.md, "End effects") */
  /* Body and tunnel; NaN (the default) reads the record's metadata. */
  double mass_kg;
  double inertia[6];                /* Ixx Iyy Izz Ixy Ixz Iyz */
  double cg_m[3];
  double diameter_m, area_m2, gravity_m_s2;
} sid_ff_options;

void sid_ff_defaults(sid_ff_options *o);

typedef struct sid_ff_result {
  sid_smooth_result smooth[SID_FF_NSMOOTH]; /* cutoff, noise estimate, ... per smoothed channel */
  size_t first, count;              /* input samples the output covers */
  double trim_s;                    /* the trim applied */
  /* what was used */
  double mass_kg, inertia[3][3], cg_m[3], diameter_m, area_m2, gravity_m_s2;
} sid_ff_result;

/* The body and tunnel values of a record (o's overrides, else its
** metadata; o may be NULL) into r's mass_kg … gravity_m_s2, checked
** (positive mass and lengths, positive-definite inertia). For other users
** of VST records (the output-error model). */
ds_status sid_ff_read_body(const ds_dataset *in, const sid_ff_options *o, sid_ff_result *r, ds_error *err);

/* The values of channel `name` and the factor from its unit label to SI,
** through the project's unit converter (facilities/core/units_si.h).
** quantity: 0 angle (SI rad: deg, rad, ...), 1 length (m: ft, inch, mm,
** ...), 2 speed (m/s: ft/s, fps, knots, ...), 3 pressure (Pa: psf, psi,
** kPa, ...). A channel without a unit, or with a unit of another dimension,
** is refused; errors name the channel and its unit. */
ds_status sid_ff_channel(const ds_dataset *in, const char *name, int quantity, const double **values, double *scale,
                         ds_error *err);

/* Reduces `in` into a new data set *out (channels listed in
** docs/reference/sid.md, SI units; every metadata entry of `in` copied,
** plus reduction = "free_flight" and cutoff.<channel> in Hz). res may be
** NULL. Errors name the channel, the metadata key or the sample. */
ds_status sid_free_flight(const ds_dataset *in, const sid_ff_options *opt, ds_dataset **out, sid_ff_result *res,
                          ds_error *err);

#endif
