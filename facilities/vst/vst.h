/*
** vst.h — the NASA Langley Vertical Spin Tunnel's free-flight technique
** (facility "vst"): a model released into the upward flow of the 12-sided,
** 20-ft test section flies freely on the nonlinear 6DOF core under gravity
** and its aerodynamics in the moving, moist air; a release operator lets it
** go with an attitude and rates drawn per run; an airspeed operator watches
** its height and moves the fan (delay, gain, dead band, command noise; the
** flow follows through a lag); eight cameras image its dots and the pose is
** recovered by the paper's method or by least squares (pose.h); the
** dynamic-pressure probe sees the fan's blade-passing tone. The record is
** the source paper's Table 1 with the 6DOF truth alongside (docs/vst.md).
**
** Frame contract (shared with sid.free_flight; docs/vst.md):
**   tunnel frame T — origin at the test-section centre at the nominal test
**   height; X_T vertical DOWNWARD (along gravity), Y_T, Z_T horizontal,
**   right-handed. Gravity = +g X_T; the air moves along −X_T at the tunnel
**   speed V(t).
**   RX RY RZ (deg): the X-Y-Z (1-2-3) sequence from T to body axes (nose
**   down = all zero; singular at RY = ±90°), as recovered by the pose method.
**   TX TY TZ (ft): the NOSE in T, as recovered.
**
** Plain C; the Lua constructor is stdlib/l_vst.c (dsl_facility_construct).
*/
#ifndef DS_VST_H
#define DS_VST_H

#include "dot_pattern.h"
#include "facility.h"

/* The spec: plain data (byte-copied to worker threads). Every numeric field
** is declared in vst.c (name, unit, default, range, doc). SI units. */
typedef struct ds_vst {
  ds_facility base;
  double velocity;             /* release airspeed (m/s); NaN: the trim speed (drag = weight) */
  int pose;                    /* ds_pose_method */
  double duration, sample_rate;   /* s; Hz = the cameras' frame rate */
  double temperature, dewpoint, pressure;   /* K, K (NaN: dry), Pa */
  double max_speed;            /* m/s, the fan's limit */
  double across_flats, length; /* test section (m) */
  /* release operator: the 1-2-3 angles at release ~ N(mean, sd), rates
  ** and velocity in T ~ N(0, sd), all sd × the "release" noise factor */
  double release_roll_sd, release_pitch, release_pitch_sd, release_yaw, release_yaw_sd;
  double release_rate_sd, release_speed_sd;
  /* airspeed operator */
  int operator_closed;
  double operator_delay, operator_gain, operator_rate_gain, operator_integral, operator_dead_band, operator_period;
  /* fan */
  double fan_time_constant, fan_rpm_per_speed;
  /* cameras and probe */
  double camera_max_incidence;
  double q_full_scale;
  /* the model's dots (n = 0: the default pattern scaled to the body) */
  ds_dot_pattern dots;
} ds_vst;

extern const ds_facility_ops ds_vst_ops;

/* A spec with every field at its default (NULL: out of memory). */
ds_vst *ds_vst_new(void);
void ds_vst_default_noise(ds_noise_set *ns);

/* One run with the CPU time (s, this thread) of its stages: the flight
** (6DOF, operator, truth channels), the cameras' projection of the dots,
** and the pose recovery. timing may be NULL (ds_vst_ops.run is this). */
typedef struct ds_vst_timing {
  double flight_s, projection_s, pose_s;
} ds_vst_timing;
ds_status ds_vst_run_timed(const ds_vst *f, const ds_run_request *req, ds_dataset **out, ds_vst_timing *timing,
                           ds_error *err);

/* The trim speed of body in air of density rho: drag = weight at zero
** incidence, √(2 m g / (ρ S CA(0))). DS_EINVAL when the model has no drag
** at zero incidence. */
ds_status ds_vst_trim_speed(const ds_body *body, const ds_aero *aero, double rho_kg_m3, double *v_m_s,
                            ds_error *err);

#endif
