/*
** pose.h — a model's pose (attitude and nose position in the world frame)
** from one frame of dot observations (camera.h), by two methods, so a study
** can show how much of a tracking system's error the algorithm causes.
**
** DS_POSE_PAPER — the source paper's method ("Simulation Design"):
**   1. each dot seen by two or more cameras gets one world position, the
**      average over the cameras of the dot's position "relative to each
**      camera" — here the point on that camera's ray through the measured
**      centroid nearest the dot. (The paper does not say how one camera
**      gives a 3-D position; with the foot of the perpendicular, the average
**      over cameras IS the least-squares intersection of the rays, since
**      that point satisfies Σ (X − P_i) = 0. Dots seen by one camera — the
**      back shell's — cannot be placed and are not used.)
**   2. the attitude from the planes of the nose pattern: the normal of the
**      least-squares plane through the nose dots (the body x axis for a
**      heat-shield pattern) and, for the roll about it, the in-plane
**      direction to one reference dot (the nose dot farthest from the
**      pattern's centroid) — the angle between the pattern's zero-attitude
**      vectors and the current ones (a two-vector, TRIAD-like solution);
**   3. the nose from the dots' centroid and that attitude.
**   No covariance (the paper gives none).
**
** DS_POSE_LEAST_SQUARES — a proper estimate: the triangulated dots fitted
**   by the rigid motion that minimises the squared distances (Horn's
**   quaternion method, the closed form of the Kabsch problem), then a
**   bundle adjustment: Gauss–Newton on the 6 pose parameters minimising
**   the squared reprojection errors of EVERY observation in pixels (dots
**   seen by one camera included), which is the maximum-likelihood pose for
**   independent Gaussian centroid noise. Its covariance is propagated
**   through the projection: Σ = σ_px² (JᵀJ)⁻¹, J the Jacobian of all
**   centroids with respect to (δθ, nose), δθ a small rotation about the
**   world axes (R ← exp([δθ×]) R); the covariance of RX RY RZ follows by
**   the Jacobian of the 1-2-3 angles with respect to δθ.
**
** Attitude convention (shared with sid/free_flight/ff_kinematics.h): the
** X-Y-Z (1-2-3) sequence from the world frame to body axes, about X by RX,
** the new Y by RY, the new Z by RZ, C_bw = R3(RZ) R2(RY) R1(RX) with passive
** elementary rotations, v_body = C_bw v_world; R_wb = C_bwᵀ. Singular at
** RY = ±90°. Facility-independent (the VST and the MSBS use it).
*/
#ifndef DS_POSE_H
#define DS_POSE_H

#include <stddef.h>

#include "camera.h"
#include "dot_pattern.h"
#include "ds_status.h"

typedef enum ds_pose_method { DS_POSE_PAPER = 0, DS_POSE_LEAST_SQUARES = 1 } ds_pose_method;

/* NULL-ended names in enum order ("paper", "least_squares"). */
extern const char *const ds_pose_method_names[];

typedef struct ds_pose {
  double R_wb[3][3];          /* body → world */
  double nose_m[3];           /* nose, world frame */
  double angles123_rad[3];    /* RX RY RZ */
  int has_covariance;         /* least squares */
  double cov[6][6];           /* (δθ about the world axes, rad; nose, m) */
  double cov_angles[3][3];    /* RX RY RZ, rad² */
  size_t ndots;               /* dots placed in 3-D (paper) / observed (least squares) */
  size_t nobs;                /* observations used */
  double rms_px;              /* RMS reprojection residual at the estimate */
  int iterations;             /* Gauss–Newton iterations (least squares) */
} ds_pose;

/* C_bw of the 1-2-3 sequence, and its angles (ry in [−π/2, π/2]). */
void ds_pose_dcm123(double rx, double ry, double rz, double c_bw[3][3]);
void ds_pose_angles123(const double c_bw[3][3], double *rx, double *ry, double *rz);

/* The pose from observations obs[0..nobs) of `pattern` in `cams`.
** sigma_px scales the least-squares covariance (the centroid noise the
** caller assumes; 0 gives a zero covariance). Errors (DS_ERANGE) when too
** few dots are seen to fix a pose ("3 nose dots seen by two cameras", or
** for the bundle adjustment at least 4 observations of 3 dots), or the
** geometry is degenerate; the message says how many were seen. No
** allocation. */
ds_status ds_pose_estimate(ds_pose_method method, const ds_camera *cams, size_t ncams, const ds_dot_pattern *pattern,
                           const ds_dot_obs *obs, size_t nobs, double sigma_px, ds_pose *out, ds_error *err);

#endif
