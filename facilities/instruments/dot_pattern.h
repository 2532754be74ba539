/*
** dot_pattern.h — the reflective targets a camera system tracks on a model:
** each dot's position relative to the model's NOSE in body axes (body.h: x
** out of the nose, y right, z down) and the outward surface normal there,
** with the group it belongs to (the forebody "nose" pattern or the back
** shell). A pattern is plain data (copied into facility specs).
**
** The default pattern (ds_dot_pattern_default) is *assumed* (the source
** paper says only "a standard asymmetric dot pattern"): eight forebody dots
** on a spherical heat-shield cap of radius equal to the diameter d, at
** irregular radii and azimuths so that no rotation of the pattern maps it
** onto itself, and three back-shell dots on a 40° aft cone. It is scaled to
** the body's diameter. docs/vst.md lists the positions.
**
** Used by the camera model (camera.h) and the pose estimators (pose.h),
** which the VST and the MSBS share; nothing here is facility-specific.
*/
#ifndef DS_DOT_PATTERN_H
#define DS_DOT_PATTERN_H

#include <stddef.h>

#include "ds_status.h"

#define DS_DOTS_MAX 32

typedef enum ds_dot_group { DS_DOT_NOSE = 0, DS_DOT_BACK = 1 } ds_dot_group;

typedef struct ds_dot {
  double pos_m[3];    /* from the nose, body axes */
  double normal[3];   /* outward unit normal, body axes */
  int group;          /* ds_dot_group */
} ds_dot;

typedef struct ds_dot_pattern {
  size_t n;
  ds_dot dot[DS_DOTS_MAX];
} ds_dot_pattern;

/* The default pattern for a capsule of diameter d (see above). */
void ds_dot_pattern_default(ds_dot_pattern *p, double diameter_m);

/* Adds a dot (the normal is normalised here). DS_EINVAL when the pattern
** is full, a value is not finite or the normal is zero. */
ds_status ds_dot_pattern_add(ds_dot_pattern *p, const double pos_m[3], const double normal[3], int group,
                             ds_error *err);

/* Checks a pattern for pose recovery: at least three dots of the nose group,
** not collinear (the smallest singular direction of their spread must be
** resolvable), unit normals, finite values. */
ds_status ds_dot_pattern_check(const ds_dot_pattern *p, ds_error *err);

#endif
