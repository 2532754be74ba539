/*
** camera.h — pinhole cameras that image a model's reflective dots
** (dot_pattern.h): the camera model, a documented default layout for a
** vertical tunnel, and one frame's observations — every dot projected into
** every camera, hidden when it faces away from the camera or falls outside
** the image or behind the camera, its centroid corrupted by pixel noise.
**
** Frames. Positions and orientations are in a "world" frame W that the
** caller chooses (the VST's tunnel frame T; the MSBS's test-section frame).
** Camera axes: z_c along the optical axis (into the scene), x_c along the
** image rows (u grows with x_c), y_c down the image (v grows with y_c);
** R_cw maps world components to camera components, v_c = R_cw (p − c).
** Pixel coordinates: u = u0 + (f / pitch) x_c / z_c, v = v0 + (f / pitch)
** y_c / z_c, principal point (u0, v0) at the image centre, square pixels,
** no lens distortion (a calibrated, undistorted camera).
**
** Visibility (occlusion). A dot is seen when it is in front of the camera
** (z_c > 0), inside the image (0 <= u < width, 0 <= v < height) and its
** outward normal faces the camera within max_incidence (the angle between
** the normal and the line of sight; retro-reflective targets fade at grazing
** incidence). For a convex body — a capsule — "facing the camera" is
** exactly "not hidden by the body itself", so this is the occlusion test.
**
** Noise: each visible centroid gets independent N(0, σ_px²) in u and v from
** the caller's random stream (a frame's draws are in camera-then-dot order,
** so a run is reproducible). σ_px = 0.2 px is *assumed* (methods.md).
**
** Shared by the VST and the MSBS; facility-independent.
*/
#ifndef DS_CAMERA_H
#define DS_CAMERA_H

#include <stddef.h>

#include "dot_pattern.h"
#include "ds_status.h"
#include "rng.h"

#define DS_CAMERAS_MAX 16
#define DS_OBS_MAX (DS_CAMERAS_MAX * DS_DOTS_MAX)

typedef struct ds_camera {
  double position_m[3];     /* optical centre, world frame */
  double R_cw[3][3];        /* world → camera rotation (rows: x_c, y_c, z_c in world components) */
  double focal_length_m;
  double pixel_pitch_m;
  double width_px, height_px;
  double frame_rate_hz;
} ds_camera;

/* One dot seen by one camera in one frame. */
typedef struct ds_dot_obs {
  int camera;               /* index into the camera array */
  int dot;                  /* index into the pattern */
  double uv_px[2];          /* measured centroid */
} ds_dot_obs;

/* A camera at `position` looking at `target`, image "up" (−y_c) as close
** as possible to `up` (world); the optics as given. DS_EINVAL when the line
** of sight is zero or parallel to `up`, or the optics are not positive. */
ds_status ds_camera_look_at(ds_camera *c, const double position_m[3], const double target_m[3], const double up[3],
                            double focal_length_m, double pixel_pitch_m, double width_px, double height_px,
                            double frame_rate_hz, ds_error *err);

/* Checks one camera: finite position, orthonormal right-handed R_cw,
** positive optics. */
ds_status ds_camera_check(const ds_camera *c, ds_error *err);

/* The default layout of the Vertical Spin Tunnel's eight cameras in the
** tunnel frame T (X_T down, origin at the test-section centre; *assumed*,
** the paper gives only "eight cameras, seven see the nose pattern, one the
** back shell"): seven cameras on the walls 3.2 m BELOW the test height (the
** nose of a falling capsule points down, +X_T), at radius 2.9 m (the
** 20-ft section is 3.05 m to the flats) and azimuths 360°·k/7 + 10°, aimed
** at the origin; one camera 3.2 m ABOVE at azimuth 200°, radius 2.9 m,
** aimed at the origin, for the back shell. Optics: 12 mm lens, 5.5 µm
** pixels, 2048 × 2048 (half field of view 25°), 100 frames/s. Returns 8. */
size_t ds_camera_vst_layout(ds_camera cams[DS_CAMERAS_MAX]);

/* Projects world point p: pixel uv and, when J is not NULL, ∂uv/∂p (2×3).
** Returns 1 when the point is in front of the camera, else 0 (uv not set). */
int ds_camera_project(const ds_camera *c, const double p_m[3], double uv_px[2], double J[2][3]);

/* The world-frame unit ray through pixel uv (from the optical centre). */
void ds_camera_ray(const ds_camera *c, const double uv_px[2], double dir[3]);

/* One frame: the model's pose in the world (R_wb maps body axes to world,
** nose_w the nose position) and every dot of `pattern` in every camera.
** Visible dots are appended to obs (at most DS_OBS_MAX; returns their
** count) with centroid noise σ_px from rng (rng NULL or σ_px 0: exact).
** max_incidence_rad: see above. */
size_t ds_camera_observe(const ds_camera *cams, size_t ncams, const ds_dot_pattern *pattern, const double R_wb[3][3],
                         const double nose_w_m[3], double max_incidence_rad, double sigma_px, ds_rng *rng,
                         ds_dot_obs obs[DS_OBS_MAX]);
/* The same frame with the centroid noise drawn by the ziggurat
** (ds_rng_normals: 2 normals per observation, u then v, in the order of
** obs; the same distribution, other numbers, a fraction of the cost of the
** Box–Muller draws above). The VST's cameras (about 60 observations a
** frame); rng's stream must not be read by ds_rng_normal as well. */
size_t ds_camera_observe_ziggurat(const ds_camera *cams, size_t ncams, const ds_dot_pattern *pattern,
                                  const double R_wb[3][3], const double nose_w_m[3], double max_incidence_rad,
                                  double sigma_px, ds_rng *rng, ds_dot_obs obs[DS_OBS_MAX]);

#endif
