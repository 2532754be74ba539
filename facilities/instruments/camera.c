/*
** camera.c — pinhole cameras, the VST layout and per-frame dot
** observations with visibility and pixel noise (camera.h).
*/
#include "camera.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "small_linalg.h"

static int optics_ok(double f, double pitch, double w, double h, double rate) {
  return f > 0 && pitch > 0 && w >= 1 && h >= 1 && rate > 0 && isfinite(f) && isfinite(pitch) && isfinite(w) &&
         isfinite(h) && isfinite(rate);
}

ds_status ds_camera_look_at(ds_camera *c, const double pos[3], const double target[3], const double up[3], double f,
                            double pitch, double w, double h, double rate, ds_error *err) {
  if (!optics_ok(f, pitch, w, h, rate))
    return ds_fail(err, DS_EINVAL, "camera: focal length, pixel pitch, resolution and frame rate must be positive");
  double z[3] = { target[0] - pos[0], target[1] - pos[1], target[2] - pos[2] };
  double nz = sqrt(ds_v3_dot(z, z));
  if (!(nz > 0) || !isfinite(nz)) return ds_fail(err, DS_EINVAL, "camera: position and target coincide");
  for (int i = 0; i < 3; i++) z[i] /= nz;
  /* y_c (down the image) is −up made perpendicular to the line of sight. */
  double uz = ds_v3_dot(up, z), y[3];
  for (int i = 0; i < 3; i++) y[i] = -(up[i] - uz * z[i]);
  double ny = sqrt(ds_v3_dot(y, y));
  if (!(ny > 1e-9 * sqrt(ds_v3_dot(up, up))))
    return ds_fail(err, DS_EINVAL, "camera: the line of sight is parallel to 'up'");
  for (int i = 0; i < 3; i++) y[i] /= ny;
  double x[3];
  ds_v3_cross(y, z, x);
  memset(c, 0, sizeof *c);
  for (int i = 0; i < 3; i++) {
    c->position_m[i] = pos[i];
    c->R_cw[0][i] = x[i];
    c->R_cw[1][i] = y[i];
    c->R_cw[2][i] = z[i];
  }
  c->focal_length_m = f;
  c->pixel_pitch_m = pitch;
  c->width_px = w;
  c->height_px = h;
  c->frame_rate_hz = rate;
  return DS_OK;
}

ds_status ds_camera_check(const ds_camera *c, ds_error *err) {
  assert(c);
  if (!optics_ok(c->focal_length_m, c->pixel_pitch_m, c->width_px, c->height_px, c->frame_rate_hz))
    return ds_fail(err, DS_EINVAL, "camera: focal length, pixel pitch, resolution and frame rate must be positive");
  for (int i = 0; i < 3; i++)
    if (!isfinite(c->position_m[i])) return ds_fail(err, DS_EINVAL, "camera: position must be finite");
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      double d = ds_v3_dot(c->R_cw[i], c->R_cw[j]) - (i == j);
      if (!(fabs(d) < 1e-9)) return ds_fail(err, DS_EINVAL, "camera: orientation is not orthonormal");
    }
  double xy[3];
  ds_v3_cross(c->R_cw[0], c->R_cw[1], xy);
  if (ds_v3_dot(xy, c->R_cw[2]) < 0) return ds_fail(err, DS_EINVAL, "camera: orientation is left-handed");
  return DS_OK;
}

size_t ds_camera_vst_layout(ds_camera cams[DS_CAMERAS_MAX]) {
  assert(cams);
  const double up[3] = { -1, 0, 0 }, origin[3] = { 0, 0, 0 };
  const double f = 0.012, pitch = 5.5e-6, res = 2048, rate = 100, radius = 2.9, below = 3.2;
  size_t n = 0;
  for (int k = 0; k < 7; k++) {
    double az = (360.0 * k / 7 + 10) * M_PI / 180;
    double pos[3] = { below, radius * cos(az), radius * sin(az) };
    ds_camera_look_at(&cams[n++], pos, origin, up, f, pitch, res, res, rate, NULL);
  }
  double az = 200 * M_PI / 180;
  double pos[3] = { -below, radius * cos(az), radius * sin(az) };
  ds_camera_look_at(&cams[n++], pos, origin, up, f, pitch, res, res, rate, NULL);
  return n;
}

int ds_camera_project(const ds_camera *c, const double p[3], double uv[2], double J[2][3]) {
  double d[3] = { p[0] - c->position_m[0], p[1] - c->position_m[1], p[2] - c->position_m[2] }, pc[3];
  ds_m3_mul_v(c->R_cw, d, pc);
  if (!(pc[2] > 0)) return 0;
  const double k = c->focal_length_m / c->pixel_pitch_m, iz = 1 / pc[2];
  uv[0] = 0.5 * c->width_px + k * pc[0] * iz;
  uv[1] = 0.5 * c->height_px + k * pc[1] * iz;
  if (J) {
    /* ∂u/∂pc = k (1/z, 0, −x/z²), ∂v/∂pc = k (0, 1/z, −y/z²), then ∘ R_cw. */
    const double du[3] = { k * iz, 0, -k * pc[0] * iz * iz }, dv[3] = { 0, k * iz, -k * pc[1] * iz * iz };
    for (int j = 0; j < 3; j++) {
      J[0][j] = du[0] * c->R_cw[0][j] + du[2] * c->R_cw[2][j];
      J[1][j] = dv[1] * c->R_cw[1][j] + dv[2] * c->R_cw[2][j];
    }
  }
  return 1;
}

void ds_camera_ray(const ds_camera *c, const double uv[2], double dir[3]) {
  const double ik = c->pixel_pitch_m / c->focal_length_m;
  double pc[3] = { (uv[0] - 0.5 * c->width_px) * ik, (uv[1] - 0.5 * c->height_px) * ik, 1 };
  ds_m3_tmul_v(c->R_cw, pc, dir);
  double n = sqrt(ds_v3_dot(dir, dir));
  for (int i = 0; i < 3; i++) dir[i] /= n;
}

/* ziggurat: 0 Box–Muller noise per observation as it is found, 1 all of
** a frame's noise by ds_rng_normals after the visibility tests. */
static size_t observe(const ds_camera *cams, size_t ncams, const ds_dot_pattern *pattern, const double R_wb[3][3],
                      const double nose_w[3], double max_incidence, double sigma_px, ds_rng *rng, int ziggurat,
                      ds_dot_obs obs[DS_OBS_MAX]) {
  size_t n = 0;
  const double cos_max = cos(max_incidence);
  double pw[DS_DOTS_MAX][3], nw[DS_DOTS_MAX][3];
  for (size_t j = 0; j < pattern->n; j++) {
    ds_m3_mul_v(R_wb, pattern->dot[j].pos_m, pw[j]);
    for (int i = 0; i < 3; i++) pw[j][i] += nose_w[i];
    ds_m3_mul_v(R_wb, pattern->dot[j].normal, nw[j]);
  }
  for (size_t c = 0; c < ncams; c++)
    for (size_t j = 0; j < pattern->n && n < DS_OBS_MAX; j++) {
      double los[3] = { cams[c].position_m[0] - pw[j][0], cams[c].position_m[1] - pw[j][1],
                        cams[c].position_m[2] - pw[j][2] };
      double dist = sqrt(ds_v3_dot(los, los));
      if (!(ds_v3_dot(nw[j], los) > cos_max * dist)) continue;   /* faces away */
      double uv[2];
      if (!ds_camera_project(&cams[c], pw[j], uv, NULL)) continue;   /* behind */
      if (!(uv[0] >= 0 && uv[0] < cams[c].width_px && uv[1] >= 0 && uv[1] < cams[c].height_px)) continue;
      if (rng && sigma_px > 0 && !ziggurat) {
        uv[0] += sigma_px * ds_rng_normal(rng);
        uv[1] += sigma_px * ds_rng_normal(rng);
      }
      obs[n].camera = (int)c;
      obs[n].dot = (int)j;
      obs[n].uv_px[0] = uv[0];
      obs[n].uv_px[1] = uv[1];
      n++;
    }
  if (ziggurat && rng && sigma_px > 0 && n > 0) {
    double z[2 * DS_OBS_MAX];
    ds_rng_normals(rng, z, 2 * n);
    for (size_t k = 0; k < n; k++) {
      obs[k].uv_px[0] += sigma_px * z[2 * k];
      obs[k].uv_px[1] += sigma_px * z[2 * k + 1];
    }
  }
  return n;
}

size_t ds_camera_observe(const ds_camera *cams, size_t ncams, const ds_dot_pattern *pattern, const double R_wb[3][3],
                         const double nose_w[3], double max_incidence, double sigma_px, ds_rng *rng,
                         ds_dot_obs obs[DS_OBS_MAX]) {
  return observe(cams, ncams, pattern, R_wb, nose_w, max_incidence, sigma_px, rng, 0, obs);
}

size_t ds_camera_observe_ziggurat(const ds_camera *cams, size_t ncams, const ds_dot_pattern *pattern,
                                  const double R_wb[3][3], const double nose_w[3], double max_incidence,
                                  double sigma_px, ds_rng *rng, ds_dot_obs obs[DS_OBS_MAX]) {
  return observe(cams, ncams, pattern, R_wb, nose_w, max_incidence, sigma_px, rng, 1, obs);
}
