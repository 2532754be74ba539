/*
** msbs.h — the NASA/ODU 6-inch Magnetic Suspension and Balance System as a
** facility (facility.h): a model with a magnetised core held at the centre
** of the hexagonal, open-circuit, ambient test section by seven coil
** circuits (coils.h) whose fields the rig knows from surveyed maps
** (field_map.h); a PID position controller with decoupling (controller.h)
** reads the Electromagnetic Position Sensor (eps.h) at every tick and
** commands the amplifiers; roll, pitch and yaw are free, so the model
** oscillates in yaw about the axial field (the compass needle, magnet.h).
**
** A run releases the model from release_yaw, wind on or off, optionally
** with a forced yaw through the saddle coils or a step in the position set
** point, and records what the rig records (coil currents, EPS positions,
** the contraction pressure difference and the q̄ from it) with the 6DOF
** truth under sim.free_flight's names. docs/msbs.md is the full
** description; docs/reference/facility.md lists the fields.
**
** The plant is the error-free fit of the Biot–Savart survey; the rig's own
** maps (its controller's decoupling, and the map values it writes into the
** record's metadata for the reduction) are the fit of the survey WITH the
** gaussmeter error (noise source "field_map"), drawn per run.
**
** Maps are built once per geometry (ds_msbs_prepare) and shared, reference
** counted, by clones; the process also keeps the last few geometries' maps
** (msbs.c), so a new spec of a known geometry, or a clone whose coils.* or
** field_map.* fields were changed (f:with{...}), finds them instead of
** building them (about 30 ms) for each run.
*/
#ifndef DS_MSBS_H
#define DS_MSBS_H

#include "coils.h"
#include "controller.h"
#include "facility.h"
#include "field_map.h"

typedef struct ds_msbs {
  ds_facility base;
  /* the test */
  double velocity, release_yaw, release_pitch, release_roll, duration, sample_rate, substeps;
  int wind, tare;
  double temperature, pressure;
  double contraction_ratio, q_calibration, q_full_scale;
  /* the core and the field */
  double core_volume, core_magnetization, bx;
  /* control */
  int control;
  double control_frequency, control_damping, control_integral_time, control_derivative_cutoff;
  double amplifier_limit, amplifier_bandwidth;
  int step_axis;   /* 0 none, 1 x, 2 y, 3 z */
  double step_size, step_time;
  double forcing_amplitude, forcing_frequency;
  double eps_resolution;
  double camera_frame_rate, camera_distance, camera_off_axis, camera_focal_length, camera_max_incidence;
  int camera_pose;
  /* maps and geometry */
  double map_half_width, map_stations, map_degree, map_survey_current;
  ds_msbs_coils coils;
  /* the shared maps and what they were built for */
  ds_field_map *map;
  ds_msbs_coils map_coils;
  ds_field_map_spec map_spec;
} ds_msbs;

extern const ds_facility_ops ds_msbs_ops;
extern const char *const ds_msbs_noise_sources[];
void ds_msbs_default_noise(ds_noise_set *ns);

/* A spec with every field at its default (maps not yet built); NULL when
** out of memory. */
ds_msbs *ds_msbs_new(void);
/* Builds the maps for the current geometry unless they are up to date. */
ds_status ds_msbs_prepare(ds_msbs *f, ds_error *err);
/* The maps a run of f uses when they are up to date, else NULL. */
const ds_field_map *ds_msbs_map(const ds_msbs *f);
/* The map specification of the spec's fields. */
void ds_msbs_map_spec(const ds_msbs *f, ds_field_map_spec *spec);

#endif
