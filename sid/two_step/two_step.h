/*
** two_step.h — the two-step method (estimation before modelling, after
** Cox and after Klein & Morelli's "flight path reconstruction" + regression)
** for free-flight and magnetically suspended records (VST, MSBS, or any
** record with measured attitude angles and positions).
**
** Step 1, state estimation: an extended Kalman filter with a
** Rauch–Tung–Striebel smoother (kalman.h) on two kinematic models —
** rotational: [three attitude angles of the record's sequence, body rates
** p q r, their derivatives], the angles driven by the rates through the
** sequence's kinematics, the rate derivatives a random walk (white angular
** jerk); translational: [position, velocity, acceleration] of the tracked
** point in the record's frame, white jerk. Measurements: the angles and
** the positions. The measurement noise is estimated from each channel's
** spectrum (smooth.h) unless given, and each model's jerk density is the
** maximum of the innovations' likelihood (a golden-section search in log q)
** unless given. From the smoothed states: the CG's air-relative velocity
** in body axes, α, β, V, p̂ q̂ r̂, q̄ = ½ ρ V², the total moment about the
** CG M = I ω̇ + ω × I ω less any known (e.g. magnetic) moments, the
** aerodynamic force m C_bT (a_cg − g ĝ), and their coefficients.
**
** Step 2, modelling: regression of a coefficient on the smoothed states
** (regression.h). The bounds carry step 1's uncertainty: `samples`
** trajectories are drawn from the smoother's posterior (both models),
** each turned into coefficient histories and regressed; the scatter of
** those estimates is the step-1 standard error. std_error is that scatter
** combined (in quadrature) with the regression's own conventional bound;
** std_error_colored combines it with the colour-corrected bound.
**
** Conventions: sequence 123 (a VST record's RX RY RZ, ff_kinematics.h) or
** 321 (phi theta psi); gravity along +X of the record's frame for 123 (the
** VST's tunnel frame) and +Z for 321 (earth axes) unless given. The first and
** third angles are unwrapped where they cross ±180°; a jump in the middle
** angle (±90°) is refused.
*/
#ifndef SID_TWO_STEP_H
#define SID_TWO_STEP_H

#include <stddef.h>
#include <stdint.h>

#include "dataset.h"
#include "ds_status.h"
#include "estimate.h"

typedef struct sid_two_step_options {
  const char *angles[3];        /* NULL: RX RY RZ when present (sequence 123), else phi theta psi (321) */
  int sequence;                 /* 123 or 321; 0: 123 for RX.., 321 otherwise */
  const char *positions[3];     /* NULL: TX TY TZ (the tracked nose) when present, else x y z (the CG) */
  int position_is_nose;         /* -1 (default): 1 for TX TY TZ, 0 otherwise */
  double gravity_direction[3];  /* NaN: +X for sequence 123, +Z for 321 */
  double wind_m_s[3];           /* air velocity in the record's frame; NaN: for a VST record (RX RY RZ) −V
                                ** along X from its V channel (the upward flow), else 0 */
  const char *known_moments[3]; /* channels of non-aerodynamic moments (N m, body axes, about the CG), or NULL */
  int magnetic;                 /* an MSBS record's magnetic moment (sid_two_step_magnetic); AUTO: MAPS for a
                                ** record of facility.msbs unless known_moments are given, else NONE */
  double core_moment_Am2;       /* m̂ for MAPS; NaN: the record's metadata core_moment */
  int moment_noise;             /* the MAPS moment's error from the current recorders' noise as a process noise
                                ** of step 1's KNOWN dynamics (two_step.c, moment_noise_of): -1 (default) when the
                                ** record states it (metadata current_noise and the maps), 0 never, 1 always
                                ** (an error when the record cannot say) */
  double sigma_angle_rad, sigma_position_m;   /* NaN: estimated per channel */
  size_t angle_stride;          /* the angles are measured every this many samples (camera frames, linearly
                                ** interpolated between them in the record; the samples between are not
                                ** measurements); 0 (default): the record's camera_frame_rate when the angles
                                ** are its camera channels (cam_*), else 1; 1: every sample */
  int dynamics;                 /* the rotational model (sid_two_step_dynamics); AUTO (default): KNOWN when the
                                ** record has known moments (an MSBS record's magnetic moment, known_moments),
                                ** else KINEMATIC */
  size_t passes;                /* step 1's rotational passes with KNOWN dynamics: the first without an aerodynamic
                                ** prior, each later one with the prior fitted to the one before (two_step.c,
                                ** fit_prior); 0 (default): SID_TS_KNOWN_PASSES with KNOWN dynamics, else 1 */
  double q_rot, q_trans;        /* jerk densities (rad²/s⁵, m²/s⁵); NaN: maximum likelihood */
  size_t samples;               /* posterior draws for the step-1 bounds (default 40; 0: none) */
  int trim;                     /* 1 (default): step 2 leaves out the record's ends, where step 1's σ of an
                                ** angular acceleration is more than SID_TS_EDGE_RATIO times its median (the
                                ** smoother has data on one side only there, and its accelerations are
                                ** systematically off: two_step.c, edge_window); 0: every sample */
  uint64_t seed;                /* for the draws (Philox stream "two_step") */
  double mass_kg, inertia[6], cg_m[3], diameter_m, density_kg_m3;   /* NaN: the record's metadata */
} sid_two_step_options;

/* The magnetic moment of an MSBS record (the core, a dipole m̂ along body
** x at the CG, in the field B: T = m̂ x_b × B, body axes):
**   MAPS  — from the measured data: B the rig's maps at the EPS position
**           with the recorded currents (channels map_Bx map_By map_Bz,
**           tunnel axes), turned into body axes by the smoothed attitude
**           (each posterior draw's own), m̂ from the metadata or the option;
**   TRUTH — the simulator's own magnetic moment (channels mag_L mag_M
**           mag_N): a diagnostic, free of the map, current, EPS and camera
**           errors the rig's reduction has;
**   NONE  — nothing subtracted (or the known_moments channels). */
/* The edge trim's threshold: σ of an angular acceleration above this
** many times its median marks a sample at the record's ends. */
#define SID_TS_EDGE_RATIO 1.1
/* The aerodynamic prior of an axis (KNOWN dynamics, two_step.c fit_prior)
** is kept when its attitude and rate explain at least this share of its
** smoothed aerodynamic angular acceleration's variance. */
#define SID_TS_PRIOR_R2 0.5
/* The default number of step-1 passes with KNOWN dynamics. */
#define SID_TS_KNOWN_PASSES 3

/* Step 1's rotational model:
**   KINEMATIC — ω̇ a random walk (white angular jerk): the model knows
**               nothing of the moments;
**   KNOWN     — ω̇ = a + I⁻¹ T_known(attitude, t): the known moments (the
**               MAPS magnetic moment as a function of the attitude state,
**               or the TRUTH / known_moments channels) in the dynamics,
**               the aerodynamic part a a random walk (white jerk of
**               density q_rot). Nothing of the aerodynamic model is in
**               step 1: a is what the data make it. */
enum sid_two_step_dynamics { SID_TS_DYNAMICS_AUTO, SID_TS_DYNAMICS_KINEMATIC, SID_TS_DYNAMICS_KNOWN };

enum sid_two_step_magnetic { SID_TS_MAGNETIC_AUTO, SID_TS_MAGNETIC_NONE, SID_TS_MAGNETIC_MAPS, SID_TS_MAGNETIC_TRUTH };

/* An MSBS record (metadata facility = "msbs") also defaults to its
** measured channels: angles cam_phi cam_theta cam_psi (sequence 321),
** positions eps_x eps_y eps_z (the CG), the wind −velocity_measured along
** x, and the MAPS magnetic moment. */
void sid_two_step_defaults(sid_two_step_options *o);

typedef struct sid_two_step_info {
  double q_rot, q_trans;                 /* the jerk densities used */
  double sigma_angle_rad[3], sigma_position_m[3];
  double nis_rot, nis_trans;             /* mean normalised innovation squared (≈ 1 when the models fit) */
  size_t angle_stride, angle_phase;      /* the angles' samples used: those k with k % stride = phase */
  double fit_t0, fit_t1;                 /* step 2's window (s): the record's ends left out (trim) */
  int sequence;
  int dynamics;                          /* the rotational model used (KINEMATIC or KNOWN) */
  size_t passes;                         /* step 1's rotational passes */
  double prior[3][3];                    /* the last pass's aerodynamic prior of each axis: c0 + k angle + c rate
                                         ** (rad/s², per rad, per rad/s); zero without one */
  int moment_error_modelled;             /* 1: the known moment's error is in step 1's model (moment_noise) or it
                                         ** has none (magnetic = "truth"); the bounds are then the larger of the
                                         ** draws' and the regression's, else their quadrature sum */
  double moment_noise[3];                /* σ of that error per sample through I⁻¹ on each body axis (rad/s²);
                                         ** zero when none is modelled */
} sid_two_step_info;

/* Step 1: the smoothed states and coefficient histories as a new data set
** (channels: t, the smoothed angles <name>_s, p q r pdot qdot rdot, u v w
** (air-relative, CG, body axes), V alpha beta phat qhat rhat qbar,
** L M N (aerodynamic moments, N m), X Y Z (aerodynamic force, N), Cl Cm Cn
** CX CY CZ and sigma_p sigma_q sigma_r sigma_pdot sigma_qdot sigma_rdot
** (the smoother's standard deviations); the input's metadata copied). */
ds_status sid_two_step_states(const ds_dataset *in, const sid_two_step_options *o, ds_dataset **states,
                              sid_two_step_info *info, ds_error *err);

/* Steps 1 and 2: the regression `formula` ("Cn ~ 1 + beta + rhat") on the
** smoothed states, with the step-1 bounds. *states (may be NULL) receives
** the step-1 data set. */
ds_status sid_two_step(const ds_dataset *in, const char *formula, const sid_two_step_options *o, sid_estimate *e,
                       ds_dataset **states, sid_two_step_info *info, ds_error *err);

#endif
