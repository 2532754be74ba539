/*
** test_pose.c — the camera, dot-pattern and pose modules (camera.h,
** dot_pattern.h, pose.h) against independent facts:
**  - the small linear algebra: A v = λ v, A A⁻¹ = I;
**  - a pixel's back-projected ray passes through the point that made it;
**    the projection Jacobian equals central differences;
**  - the default VST layout: seven cameras see the nose pattern and one the
**    back shell of a capsule at zero attitude (nose down);
**  - the 1-2-3 angles agree with the free-flight reduction's own
**    (sid/free_flight/ff_kinematics.h), written independently;
**  - noise-free round trip through the cameras: both methods give the pose
**    back, angles to 1e-6 deg and nose to 1e-6 m (the tolerance;
**    the arithmetic gives ~1e-10);
**  - with centroid noise, the least-squares scatter matches its propagated
**    covariance (variance ratio and mean Mahalanobis distance within their
**    sampling bands; bias within 3 standard errors), and the paper's method
**    scatters more (it cannot beat the maximum-likelihood estimate); the
**    ratio is printed for the note.
*/
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "camera.h"
#include "dot_pattern.h"
#include "ff_kinematics.h"
#include "pose.h"
#include "rng.h"
#include "small_linalg.h"
#include "unit.h"

static void test_linalg(void) {
  ds_rng r;
  ds_rng_init_named(&r, 7, 0, "linalg");
  for (int n = 3; n <= 6; n++) {
    double A[DS_LA_MAX][DS_LA_MAX] = { { 0 } }, w[DS_LA_MAX], V[DS_LA_MAX][DS_LA_MAX];
    for (int i = 0; i < n; i++)
      for (int j = 0; j <= i; j++) A[i][j] = A[j][i] = ds_rng_normal(&r) + (i == j) * 2.0 * n;
    CHECK(ds_la_sym_eigen(n, (const double(*)[DS_LA_MAX])A, w, V) == 0);
    double worst = 0;
    for (int k = 0; k < n; k++)
      for (int i = 0; i < n; i++) {
        double s = 0;
        for (int j = 0; j < n; j++) s += A[i][j] * V[j][k];
        worst = fmax(worst, fabs(s - w[k] * V[i][k]));
      }
    CHECK(worst < 1e-12 * n * 4);
    for (int k = 1; k < n; k++) CHECK(w[k] >= w[k - 1]);
    double L[DS_LA_MAX][DS_LA_MAX], inv[DS_LA_MAX][DS_LA_MAX];
    memcpy(L, A, sizeof L);
    CHECK(ds_la_cholesky(n, L) == 0);
    ds_la_cholesky_inverse(n, (const double(*)[DS_LA_MAX])L, inv);
    double e = 0;
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) {
        double s = 0;
        for (int k = 0; k < n; k++) s += A[i][k] * inv[k][j];
        e = fmax(e, fabs(s - (i == j)));
      }
    CHECK(e < 1e-12);
  }
  /* A matrix that is not positive definite is refused. */
  double N[DS_LA_MAX][DS_LA_MAX] = { { 1, 2 }, { 2, 1 } };
  CHECK(ds_la_cholesky(2, N) == -1);
  /* Rodrigues: exp of θ n rotates n⊥ by θ. */
  double th[3] = { 0, 0, 0.3 }, R[3][3];
  ds_m3_rotation_exp(th, R);
  CHECK_NEAR(R[1][0], sin(0.3), 0, 1e-15);
  CHECK_NEAR(R[0][0], cos(0.3), 0, 1e-15);
}

static void test_camera(void) {
  ds_camera cams[DS_CAMERAS_MAX];
  size_t nc = ds_camera_vst_layout(cams);
  CHECK(nc == 8);
  ds_error err;
  for (size_t c = 0; c < nc; c++) CHECK_OK(ds_camera_check(&cams[c], &err), err);
  /* the optical axis points at the origin; image up is towards −X_T */
  for (size_t c = 0; c < nc; c++) {
    double uv[2];
    const double o[3] = { 0, 0, 0 };
    CHECK(ds_camera_project(&cams[c], o, uv, NULL));
    CHECK_NEAR(uv[0], 1024, 0, 1e-9);
    CHECK_NEAR(uv[1], 1024, 0, 1e-9);
    const double above[3] = { -0.5, 0, 0 };   /* up the tunnel: higher in the image (smaller v) */
    CHECK(ds_camera_project(&cams[c], above, uv, NULL) && uv[1] < 1024);
  }
  /* ray through the projection passes through the point; Jacobian */
  const double p[3] = { 0.31, -0.42, 0.27 };
  for (size_t c = 0; c < nc; c++) {
    double uv[2], J[2][3], d[3];
    CHECK(ds_camera_project(&cams[c], p, uv, J));
    ds_camera_ray(&cams[c], uv, d);
    double r[3] = { p[0] - cams[c].position_m[0], p[1] - cams[c].position_m[1], p[2] - cams[c].position_m[2] }, x[3];
    ds_v3_cross(r, d, x);
    CHECK(sqrt(ds_v3_dot(x, x)) < 1e-12);
    CHECK(ds_v3_dot(r, d) > 0);
    for (int j = 0; j < 3; j++) {
      double pp[3] = { p[0], p[1], p[2] }, pm[3] = { p[0], p[1], p[2] }, up[2], um[2];
      pp[j] += 1e-6, pm[j] -= 1e-6;
      ds_camera_project(&cams[c], pp, up, NULL);
      ds_camera_project(&cams[c], pm, um, NULL);
      for (int i = 0; i < 2; i++) CHECK_NEAR(J[i][j], (up[i] - um[i]) / 2e-6, 1e-6, 1e-3);
    }
  }
  /* bad input */
  const double z[3] = { 0, 0, 0 }, up[3] = { -1, 0, 0 }, below[3] = { 2, 0, 0 };
  ds_camera c;
  CHECK(ds_camera_look_at(&c, z, z, up, 0.012, 5.5e-6, 2048, 2048, 100, &err) == DS_EINVAL);
  CHECK(ds_camera_look_at(&c, below, z, up, 0.012, 5.5e-6, 2048, 2048, 100, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "parallel") != NULL);
  CHECK(ds_camera_look_at(&c, below, z, (const double[3]){ 0, 0, 1 }, -1, 5.5e-6, 2048, 2048, 100, &err) == DS_EINVAL);

  /* Default layout and pattern at zero attitude (nose down, body x = +X_T):
  ** cameras 1-7 see nose dots only, camera 8 back-shell dots only. */
  ds_dot_pattern pat;
  ds_dot_pattern_default(&pat, 0.2032);
  CHECK_OK(ds_dot_pattern_check(&pat, &err), err);
  const double I[3][3] = { { 1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } }, nose[3] = { 0, 0, 0 };
  ds_dot_obs obs[DS_OBS_MAX];
  size_t n = ds_camera_observe(cams, nc, &pat, I, nose, 80 * M_PI / 180, 0, NULL, obs);
  int nose_seen[8] = { 0 }, back_seen[8] = { 0 };
  for (size_t k = 0; k < n; k++) {
    if (pat.dot[obs[k].dot].group == DS_DOT_NOSE) nose_seen[obs[k].camera]++;
    else back_seen[obs[k].camera]++;
  }
  for (int k = 0; k < 7; k++) CHECK(nose_seen[k] == 8 && back_seen[k] == 0);
  CHECK(nose_seen[7] == 0 && back_seen[7] >= 2);
  /* pattern checks */
  ds_dot_pattern bad;
  memset(&bad, 0, sizeof bad);
  for (int k = 0; k < 4; k++) {
    const double q[3] = { 0, 0.01 * k, 0 }, nn[3] = { 1, 0, 0 };
    CHECK_OK(ds_dot_pattern_add(&bad, q, nn, DS_DOT_NOSE, &err), err);
  }
  CHECK(ds_dot_pattern_check(&bad, &err) == DS_EINVAL && strstr(err.message, "collinear"));
  const double q[3] = { 0, 0, 0 }, zero[3] = { 0, 0, 0 };
  CHECK(ds_dot_pattern_add(&bad, q, zero, DS_DOT_NOSE, &err) == DS_EINVAL);
}

static void test_angles(void) {
  ds_rng r;
  ds_rng_init_named(&r, 3, 0, "angles");
  for (int k = 0; k < 200; k++) {
    double a = (2 * ds_rng_uniform(&r) - 1) * M_PI, b = (2 * ds_rng_uniform(&r) - 1) * 1.5,
           c = (2 * ds_rng_uniform(&r) - 1) * M_PI;
    double C1[3][3], C2[3][3];
    ds_pose_dcm123(a, b, c, C1);
    sid_ff_dcm123(a, b, c, C2);
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) CHECK_NEAR(C1[i][j], C2[i][j], 0, 1e-15);
    double x, y, z;
    ds_pose_angles123((const double(*)[3])C1, &x, &y, &z);
    CHECK_NEAR(x, a, 0, 1e-12);
    CHECK_NEAR(y, b, 0, 1e-12);
    CHECK_NEAR(z, c, 0, 1e-12);
  }
}

/* Random pose with the nose within ±0.4 m of the centre, RX and RY within
** ±35° (the nose towards the lower cameras, as in flight), RZ any. */
static void random_pose(ds_rng *r, double ang[3], double R_wb[3][3], double nose[3]) {
  ang[0] = (2 * ds_rng_uniform(r) - 1) * M_PI;
  ang[1] = (2 * ds_rng_uniform(r) - 1) * 35 * M_PI / 180;
  ang[2] = (2 * ds_rng_uniform(r) - 1) * 35 * M_PI / 180;
  double C[3][3];
  ds_pose_dcm123(ang[0], ang[1], ang[2], C);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) R_wb[i][j] = C[j][i];
  for (int i = 0; i < 3; i++) nose[i] = (2 * ds_rng_uniform(r) - 1) * 0.4;
}

static double angle_diff(double a, double b) {
  double d = a - b;
  while (d > M_PI) d -= 2 * M_PI;
  while (d < -M_PI) d += 2 * M_PI;
  return d;
}

static void test_round_trip(void) {
  ds_camera cams[DS_CAMERAS_MAX];
  size_t nc = ds_camera_vst_layout(cams);
  ds_dot_pattern pat;
  ds_dot_pattern_default(&pat, 0.2032);
  ds_rng r;
  ds_rng_init_named(&r, 11, 0, "poses");
  ds_error err;
  double worst_ang[2] = { 0, 0 }, worst_pos[2] = { 0, 0 };
  /* the default occlusion (80° incidence) and every dot visible to every
  ** camera it is in front of (incidence 180°) */
  for (int vis = 0; vis < 2; vis++)
    for (int k = 0; k < 300; k++) {
      double ang[3], R[3][3], nose[3];
      random_pose(&r, ang, R, nose);
      ds_dot_obs obs[DS_OBS_MAX];
      size_t n = ds_camera_observe(cams, nc, &pat, (const double(*)[3])R, nose, vis ? M_PI : 80 * M_PI / 180, 0,
                                   NULL, obs);
      for (int m = 0; m < 2; m++) {
        ds_pose p;
        ds_status st = ds_pose_estimate((ds_pose_method)m, cams, nc, &pat, obs, n, 0.2, &p, &err);
        CHECK_OK(st, err);
        if (st != DS_OK) continue;
        for (int i = 0; i < 3; i++) {
          worst_ang[m] = fmax(worst_ang[m], fabs(angle_diff(p.angles123_rad[i], ang[i])) * 180 / M_PI);
          worst_pos[m] = fmax(worst_pos[m], fabs(p.nose_m[i] - nose[i]));
        }
        CHECK(p.rms_px < 1e-6);
        CHECK(m == 0 || p.has_covariance);
      }
    }
  printf("round trip (noise-free, 600 poses): paper %.2e deg %.2e m; least squares %.2e deg %.2e m\n", worst_ang[0],
         worst_pos[0], worst_ang[1], worst_pos[1]);
  for (int m = 0; m < 2; m++) {
    CHECK(worst_ang[m] < 1e-6);
    CHECK(worst_pos[m] < 1e-6);
  }
  /* too few observations: a clear error, not a pose */
  double ang[3], R[3][3], nose[3];
  random_pose(&r, ang, R, nose);
  ds_dot_obs obs[DS_OBS_MAX];
  size_t n = ds_camera_observe(cams, 1, &pat, (const double(*)[3])R, nose, M_PI / 2, 0, NULL, obs);
  ds_pose p;
  CHECK(ds_pose_estimate(DS_POSE_PAPER, cams, 1, &pat, obs, n, 0.2, &p, &err) == DS_ERANGE);
  CHECK(strstr(err.message, "need") != NULL);
  CHECK(ds_pose_estimate(DS_POSE_LEAST_SQUARES, cams, 1, &pat, obs, n, 0.2, &p, &err) == DS_ERANGE);
  obs[0].camera = 9;
  CHECK(ds_pose_estimate(DS_POSE_LEAST_SQUARES, cams, 1, &pat, obs, n, 0.2, &p, &err) == DS_EINVAL);
}

/* Rotation vector of R_est R_trueᵀ (small): the δθ of pose.h. */
static void rotation_error(const double Re[3][3], const double Rt[3][3], double th[3]) {
  double D[3][3];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) D[i][j] = Re[i][0] * Rt[j][0] + Re[i][1] * Rt[j][1] + Re[i][2] * Rt[j][2];
  double c = fmax(-1.0, fmin(1.0, 0.5 * (D[0][0] + D[1][1] + D[2][2] - 1))), a = acos(c);
  double f = a < 1e-8 ? 0.5 : a / (2 * sin(a));
  th[0] = f * (D[2][1] - D[1][2]);
  th[1] = f * (D[0][2] - D[2][0]);
  th[2] = f * (D[1][0] - D[0][1]);
}

static void test_noise(void) {
  ds_camera cams[DS_CAMERAS_MAX];
  size_t nc = ds_camera_vst_layout(cams);
  ds_dot_pattern pat;
  ds_dot_pattern_default(&pat, 0.2032);
  const double sigma = 0.2, ang[3] = { 0.4, 0.15, -0.2 }, nose[3] = { 0.1, -0.2, 0.15 };
  double C[3][3], R[3][3];
  ds_pose_dcm123(ang[0], ang[1], ang[2], C);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) R[i][j] = C[j][i];
  ds_rng r;
  ds_rng_init_named(&r, 5, 0, "camera");
  ds_error err;
  enum { M = 3000 };
  double sum[6] = { 0 }, sumsq[6] = { 0 }, maha = 0, cov[6][6], cov_ang[3][3];
  double ss_ang[2][3] = { { 0 } }, ss_pos[2] = { 0 };
  int ok = 1;
  for (int k = 0; k < M && ok; k++) {
    ds_dot_obs obs[DS_OBS_MAX];
    size_t n = ds_camera_observe(cams, nc, &pat, (const double(*)[3])R, nose, 80 * M_PI / 180, sigma, &r, obs);
    ds_pose p[2];
    for (int m = 0; m < 2; m++)
      if (ds_pose_estimate((ds_pose_method)m, cams, nc, &pat, obs, n, sigma, &p[m], &err) != DS_OK) ok = 0;
    if (!ok) break;
    double e[6];
    rotation_error((const double(*)[3])p[1].R_wb, (const double(*)[3])R, e);
    for (int i = 0; i < 3; i++) e[3 + i] = p[1].nose_m[i] - nose[i];
    if (k == 0) memcpy(cov, p[1].cov, sizeof cov), memcpy(cov_ang, p[1].cov_angles, sizeof cov_ang);
    for (int i = 0; i < 6; i++) sum[i] += e[i], sumsq[i] += e[i] * e[i];
    /* eᵀ Σ⁻¹ e with Σ of this frame (its own geometry) */
    double L[DS_LA_MAX][DS_LA_MAX], b[DS_LA_MAX];
    for (int i = 0; i < 6; i++)
      for (int j = 0; j < 6; j++) L[i][j] = p[1].cov[i][j];
    CHECK(ds_la_cholesky(6, L) == 0);
    memcpy(b, e, sizeof e);
    ds_la_cholesky_solve(6, (const double(*)[DS_LA_MAX])L, b);
    for (int i = 0; i < 6; i++) maha += e[i] * b[i];
    for (int m = 0; m < 2; m++) {
      for (int i = 0; i < 3; i++) {
        double d = angle_diff(p[m].angles123_rad[i], ang[i]);
        ss_ang[m][i] += d * d;
        ss_pos[m] += (p[m].nose_m[i] - nose[i]) * (p[m].nose_m[i] - nose[i]);
      }
    }
  }
  CHECK_OK(ok ? DS_OK : DS_ERANGE, err);
  if (!ok) return;
  /* variance ratio s²/σ² per parameter: standard error √(2/(M−1)) */
  const double band = 4 * sqrt(2.0 / (M - 1));
  for (int i = 0; i < 6; i++) {
    double mean = sum[i] / M, var = (sumsq[i] - M * mean * mean) / (M - 1);
    double ratio = var / cov[i][i];
    printf("param %d: sd %.3e, propagated %.3e, ratio %.3f (band ±%.3f), bias/se %.2f\n", i, sqrt(var),
           sqrt(cov[i][i]), ratio, band, mean / sqrt(var / M));
    CHECK(fabs(ratio - 1) < band);
    CHECK(fabs(mean) < 3 * sqrt(var / M));
  }
  /* mean of a χ²₆ over M frames: 6 ± √(12/M) */
  double mm = maha / M;
  printf("mean Mahalanobis distance² %.3f (chi2_6: 6 ± %.3f)\n", mm, sqrt(12.0 / M));
  CHECK(fabs(mm - 6) < 4 * sqrt(12.0 / M));
  double rms_ang[2], rms_pos[2];
  for (int m = 0; m < 2; m++) {
    rms_ang[m] = sqrt((ss_ang[m][0] + ss_ang[m][1] + ss_ang[m][2]) / (3.0 * M)) * 180 / M_PI;
    rms_pos[m] = sqrt(ss_pos[m] / (3.0 * M));
    printf("%s: RMS angle error RX %.4f RY %.4f RZ %.4f deg, nose %.3f mm\n", ds_pose_method_names[m],
           sqrt(ss_ang[m][0] / M) * 180 / M_PI, sqrt(ss_ang[m][1] / M) * 180 / M_PI,
           sqrt(ss_ang[m][2] / M) * 180 / M_PI, rms_pos[m] * 1e3);
  }
  printf("propagated sd of RX RY RZ: %.4f %.4f %.4f deg\n", sqrt(cov_ang[0][0]) * 180 / M_PI,
         sqrt(cov_ang[1][1]) * 180 / M_PI, sqrt(cov_ang[2][2]) * 180 / M_PI);
  printf("paper / least squares: angles %.2f x, nose %.2f x\n", rms_ang[0] / rms_ang[1], rms_pos[0] / rms_pos[1]);
  CHECK(rms_ang[0] > rms_ang[1]);
  /* the angle covariance is the rotation covariance seen through the 1-2-3
  ** Jacobian: the RMS of the angles matches its trace within the band */
  double tr = cov_ang[0][0] + cov_ang[1][1] + cov_ang[2][2], s = 0;
  for (int i = 0; i < 3; i++) s += ss_ang[1][i] / M;
  CHECK(fabs(s / tr - 1) < band);
}

/* The hand-sized Cholesky (ds_la_cholesky_small*) against LAPACK's
** (ds_la_cholesky*) on random positive definite matrices of order 1–6,
** among them ill-conditioned ones: the factor, a solve and the inverse
** agree to rounding (relative to the condition number), the upper
** triangle is left as it was, and what LAPACK's wrapper refuses
** (indefinite, a pivot below 1e-14 of the diagonal, a NaN) is refused. */
static void test_small_cholesky(void) {
  ds_rng r;
  ds_rng_init_named(&r, 11, 0, "linalg");
  double worst_l = 0, worst_x = 0, worst_inv = 0;
  for (int trial = 0; trial < 400; trial++) {
    int n = 1 + trial % 6;
    double scale = pow(10, -(trial % 5));   /* conditioning up to ~1e8 */
    double B[DS_LA_MAX][DS_LA_MAX], A[DS_LA_MAX][DS_LA_MAX] = { { 0 } };
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) B[i][j] = ds_rng_normal(&r) * (j == n - 1 ? scale : 1);
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++)
        for (int k = 0; k < n; k++) A[i][j] += B[k][i] * B[k][j];
    for (int i = 0; i < n; i++) A[i][i] += 1e-3;
    double L1[DS_LA_MAX][DS_LA_MAX], L2[DS_LA_MAX][DS_LA_MAX], b1[DS_LA_MAX], b2[DS_LA_MAX];
    memcpy(L1, A, sizeof L1);
    memcpy(L2, A, sizeof L2);
    CHECK(ds_la_cholesky(n, L1) == 0);
    CHECK(ds_la_cholesky_small(n, L2) == 0);
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) {
        if (j > i) CHECK(L2[i][j] == A[i][j]);   /* the upper triangle untouched */
        if (j <= i) worst_l = fmax(worst_l, fabs(L1[i][j] - L2[i][j]));
      }
    for (int i = 0; i < n; i++) b1[i] = b2[i] = ds_rng_normal(&r);
    CHECK(ds_la_cholesky_solve(n, (const double(*)[DS_LA_MAX])L1, b1) == 0);
    ds_la_cholesky_small_solve(n, (const double(*)[DS_LA_MAX])L2, b2);
    double xmax = 0, dx = 0;
    for (int i = 0; i < n; i++) xmax = fmax(xmax, fabs(b1[i])), dx = fmax(dx, fabs(b1[i] - b2[i]));
    double inv1[DS_LA_MAX][DS_LA_MAX], inv2[DS_LA_MAX][DS_LA_MAX], imax = 0, di = 0;
    CHECK(ds_la_cholesky_inverse(n, (const double(*)[DS_LA_MAX])L1, inv1) == 0);
    ds_la_cholesky_small_inverse(n, (const double(*)[DS_LA_MAX])L2, inv2);
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) {
        imax = fmax(imax, fabs(inv1[i][j])), di = fmax(di, fabs(inv1[i][j] - inv2[i][j]));
        CHECK(inv2[i][j] == inv2[j][i]);
      }
    /* relative to the condition number (≤ ~1e9 here): 1e-16 × κ */
    double kappa = 1e9;
    worst_x = fmax(worst_x, dx / xmax / kappa);
    worst_inv = fmax(worst_inv, di / imax / kappa);
  }
  printf("small Cholesky vs LAPACK: factor max |dL| %.3g; solve %.3g, inverse %.3g (relative, per unit condition)\n",
         worst_l, worst_x, worst_inv);
  CHECK(worst_l < 1e-13 && worst_x < 1e-15 && worst_inv < 1e-15);
  double N[DS_LA_MAX][DS_LA_MAX] = { { 1, 2 }, { 2, 1 } };
  CHECK(ds_la_cholesky_small(2, N) == -1);
  double S[DS_LA_MAX][DS_LA_MAX] = { { 1, 1 }, { 1, 1 + 1e-15 } };   /* pivot 1e-15 < 1e-14 of the diagonal */
  CHECK(ds_la_cholesky_small(2, S) == -1);
  double Q[DS_LA_MAX][DS_LA_MAX] = { { 4, 0 }, { 0, NAN } };
  CHECK(ds_la_cholesky_small(2, Q) == -1);
}

int main(void) {
  test_linalg();
  test_small_cholesky();
  test_camera();
  test_angles();
  test_round_trip();
  test_noise();
  return unit_done();
}
