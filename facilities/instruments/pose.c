/*
** pose.c — pose from dot observations: the source paper's averaging and
** plane-normal method, and triangulation + Horn fit + bundle adjustment
** with the propagated covariance (pose.h has the methods).
*/
#include "pose.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "angles.h"
#include "small_linalg.h"

const char *const ds_pose_method_names[] = { "paper", "least_squares", NULL };

void ds_pose_dcm123(double rx, double ry, double rz, double c[3][3]) {
  double sa = sin(rx), ca = cos(rx), sb = sin(ry), cb = cos(ry), sc = sin(rz), cc = cos(rz);
  /* R3(c) R2(b) R1(a), passive */
  c[0][0] = cc * cb;
  c[0][1] = sc * ca + cc * sb * sa;
  c[0][2] = sc * sa - cc * sb * ca;
  c[1][0] = -sc * cb;
  c[1][1] = cc * ca - sc * sb * sa;
  c[1][2] = cc * sa + sc * sb * ca;
  c[2][0] = sb;
  c[2][1] = -cb * sa;
  c[2][2] = cb * ca;
}

void ds_pose_angles123(const double c[3][3], double *rx, double *ry, double *rz) {
  double s = fmax(-1.0, fmin(1.0, c[2][0]));
  /* the arctangent keeps its digits near ±90°, where asin does not */
  *ry = ds_atan2(s, hypot(c[0][0], c[1][0]));
  *rx = ds_atan2(-c[2][1], c[2][2]);
  *rz = ds_atan2(-c[1][0], c[0][0]);
}

/* ------------------------------------------------------------ helpers */

/* Least-squares intersection of the rays of the observations of one dot:
** minimises Σ |(I − d dᵀ)(X − c)|². -1 when fewer than two cameras or the
** rays are parallel. */
static int triangulate(const ds_camera *cams, const ds_dot_obs *obs, const int *idx, int n, double X[3]) {
  if (n < 2) return -1;
  double A[3][3] = { { 0 } }, b[3] = { 0, 0, 0 };
  for (int k = 0; k < n; k++) {
    const ds_dot_obs *o = &obs[idx[k]];
    const ds_camera *c = &cams[o->camera];
    double d[3];
    ds_camera_ray(c, o->uv_px, d);
    /* P = I − d dᵀ, written out: its six distinct entries (d_i d_j and
    ** d_j d_i are the same number, so the mirrored sums below are the sums
    ** a full 3×3 loop makes), b += P c in the order of j */
    const double p00 = 1 - d[0] * d[0], p01 = 0 - d[0] * d[1], p02 = 0 - d[0] * d[2];
    const double p11 = 1 - d[1] * d[1], p12 = 0 - d[1] * d[2], p22 = 1 - d[2] * d[2];
    const double *cp = c->position_m;
    A[0][0] += p00, A[0][1] += p01, A[0][2] += p02, A[1][1] += p11, A[1][2] += p12, A[2][2] += p22;
    b[0] += p00 * cp[0], b[0] += p01 * cp[1], b[0] += p02 * cp[2];
    b[1] += p01 * cp[0], b[1] += p11 * cp[1], b[1] += p12 * cp[2];
    b[2] += p02 * cp[0], b[2] += p12 * cp[1], b[2] += p22 * cp[2];
  }
  A[1][0] = A[0][1], A[2][0] = A[0][2], A[2][1] = A[1][2];
  return ds_m3_solve((const double(*)[3])A, b, X);
}

/* Rotation R (w = R b) minimising Σ |w_k − R b_k|² for centred point sets
** (Horn 1987: the unit quaternion is the eigenvector of the largest
** eigenvalue of the symmetric 4×4 matrix N built from S = Σ b wᵀ). */
static int horn_fit(const double (*b)[3], const double (*w)[3], int n, double R[3][3]) {
  double S[3][3] = { { 0 } };
  for (int k = 0; k < n; k++)
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) S[i][j] += b[k][i] * w[k][j];
  double N[DS_LA_MAX][DS_LA_MAX] = { { 0 } };
  const double sxx = S[0][0], sxy = S[0][1], sxz = S[0][2], syx = S[1][0], syy = S[1][1], syz = S[1][2],
               szx = S[2][0], szy = S[2][1], szz = S[2][2];
  N[0][0] = sxx + syy + szz;
  N[0][1] = N[1][0] = syz - szy;
  N[0][2] = N[2][0] = szx - sxz;
  N[0][3] = N[3][0] = sxy - syx;
  N[1][1] = sxx - syy - szz;
  N[1][2] = N[2][1] = sxy + syx;
  N[1][3] = N[3][1] = szx + sxz;
  N[2][2] = -sxx + syy - szz;
  N[2][3] = N[3][2] = syz + szy;
  N[3][3] = -sxx - syy + szz;
  double ev[DS_LA_MAX], V[DS_LA_MAX][DS_LA_MAX];
  if (ds_la_sym_eigen(4, (const double(*)[DS_LA_MAX])N, ev, V) != 0) return -1;
  const double q0 = V[0][3], q1 = V[1][3], q2 = V[2][3], q3 = V[3][3];
  R[0][0] = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3;
  R[0][1] = 2 * (q1 * q2 - q0 * q3);
  R[0][2] = 2 * (q1 * q3 + q0 * q2);
  R[1][0] = 2 * (q1 * q2 + q0 * q3);
  R[1][1] = q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3;
  R[1][2] = 2 * (q2 * q3 - q0 * q1);
  R[2][0] = 2 * (q1 * q3 - q0 * q2);
  R[2][1] = 2 * (q2 * q3 + q0 * q1);
  R[2][2] = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3;
  return 0;
}

/* The triangulated dots of a frame: for every dot seen by >= 2 cameras, its
** world position; returns how many (index in dots[], position in X[]). */
static int triangulate_all(const ds_camera *cams, const ds_dot_pattern *pat, const ds_dot_obs *obs, size_t nobs,
                           int group, int dots[DS_DOTS_MAX], double X[DS_DOTS_MAX][3]) {
  /* each dot's observations in their order in obs (its first
  ** DS_CAMERAS_MAX), gathered in one pass */
  int idx[DS_DOTS_MAX][DS_CAMERAS_MAX], count[DS_DOTS_MAX] = { 0 };
  for (size_t k = 0; k < nobs; k++) {
    const int j = obs[k].dot;
    if (count[j] < DS_CAMERAS_MAX) idx[j][count[j]++] = (int)k;
  }
  int n = 0;
  for (size_t j = 0; j < pat->n; j++) {
    if (group >= 0 && pat->dot[j].group != group) continue;
    if (count[j] >= 2 && triangulate(cams, obs, idx[j], count[j], X[n]) == 0) dots[n++] = (int)j;
  }
  return n;
}

/* Residuals' RMS (px) of the observations at pose (R, nose). */
static double reprojection_rms(const ds_camera *cams, const ds_dot_pattern *pat, const ds_dot_obs *obs, size_t nobs,
                               const double R[3][3], const double nose[3]) {
  double ss = 0;
  for (size_t k = 0; k < nobs; k++) {
    double p[3], uv[2];
    ds_m3_mul_v(R, pat->dot[obs[k].dot].pos_m, p);
    for (int i = 0; i < 3; i++) p[i] += nose[i];
    if (!ds_camera_project(&cams[obs[k].camera], p, uv, NULL)) return INFINITY;
    ss += (uv[0] - obs[k].uv_px[0]) * (uv[0] - obs[k].uv_px[0]) + (uv[1] - obs[k].uv_px[1]) * (uv[1] - obs[k].uv_px[1]);
  }
  return nobs ? sqrt(ss / (double)(2 * nobs)) : 0;
}

static void finish_angles(ds_pose *p) {
  double c[3][3];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) c[i][j] = p->R_wb[j][i];
  ds_pose_angles123((const double(*)[3])c, &p->angles123_rad[0], &p->angles123_rad[1], &p->angles123_rad[2]);
}

/* ------------------------------------------------------------ paper */

/* Unit normal of the least-squares plane through pts (the eigenvector of
** the smallest eigenvalue of their scatter), the centroid, and the sign
** fixed by the circulation Σ (p_k − c) × (p_{k+1} − c) of the points in
** the given order, which turns with the body and so fixes the same side in
** body and world. */
static int plane_normal(const double (*pts)[3], int n, double c[3], double nrm[3]) {
  c[0] = c[1] = c[2] = 0;
  for (int k = 0; k < n; k++)
    for (int i = 0; i < 3; i++) c[i] += pts[k][i] / n;
  double S[DS_LA_MAX][DS_LA_MAX] = { { 0 } }, w[DS_LA_MAX], V[DS_LA_MAX][DS_LA_MAX];
  for (int k = 0; k < n; k++)
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) S[i][j] += (pts[k][i] - c[i]) * (pts[k][j] - c[j]);
  if (ds_la_sym_eigen(3, (const double(*)[DS_LA_MAX])S, w, V) != 0) return -1;
  if (!(w[1] > 1e-12 * w[2])) return -1;   /* collinear */
  for (int i = 0; i < 3; i++) nrm[i] = V[i][0];
  double circ[3] = { 0, 0, 0 };
  for (int k = 0; k < n; k++) {
    const double *a = pts[k], *b = pts[(k + 1) % n];
    double ra[3] = { a[0] - c[0], a[1] - c[1], a[2] - c[2] }, rb[3] = { b[0] - c[0], b[1] - c[1], b[2] - c[2] }, x[3];
    ds_v3_cross(ra, rb, x);
    for (int i = 0; i < 3; i++) circ[i] += x[i];
  }
  if (ds_v3_dot(circ, nrm) < 0)
    for (int i = 0; i < 3; i++) nrm[i] = -nrm[i];
  return 0;
}

/* Orthonormal triad (n, e, n × e) with e the in-plane direction to ref. */
static void triad(const double n[3], const double c[3], const double ref[3], double T[3][3]) {
  double e[3] = { ref[0] - c[0], ref[1] - c[1], ref[2] - c[2] };
  double d = ds_v3_dot(e, n);
  for (int i = 0; i < 3; i++) e[i] -= d * n[i];
  double ne = sqrt(ds_v3_dot(e, e));
  for (int i = 0; i < 3; i++) e[i] /= ne;
  double f[3];
  ds_v3_cross(n, e, f);
  for (int i = 0; i < 3; i++) T[i][0] = n[i], T[i][1] = e[i], T[i][2] = f[i];
}

static ds_status pose_paper(const ds_camera *cams, const ds_dot_pattern *pat, const ds_dot_obs *obs, size_t nobs,
                            ds_pose *out, ds_error *err) {
  int dots[DS_DOTS_MAX];
  double X[DS_DOTS_MAX][3], B[DS_DOTS_MAX][3];
  int n = triangulate_all(cams, pat, obs, nobs, DS_DOT_NOSE, dots, X);
  if (n < 3)
    return ds_fail(err, DS_ERANGE, "pose (paper): %d nose dot(s) seen by two or more cameras; the planes need 3", n);
  for (int k = 0; k < n; k++) memcpy(B[k], pat->dot[dots[k]].pos_m, sizeof B[k]);
  /* The body side depends on the dots seen alone, the same set frame after
  ** frame: kept per thread with the points it was made from, and reused
  ** when they are equal to the bit (so the result is what recomputing gives). */
  static _Thread_local struct {
    int n, ok, ref;
    double B[DS_DOTS_MAX][3], cb[3], nb[3], Tb[3][3];
  } body;
  if (!(body.n == n && memcmp(body.B, B, (size_t)n * sizeof B[0]) == 0)) {
    body.n = n;
    memcpy(body.B, B, (size_t)n * sizeof B[0]);
    body.ok = plane_normal((const double(*)[3])B, n, body.cb, body.nb) == 0;
    if (body.ok) {
      /* reference dot: the one farthest from the centroid in the body */
      int ref = 0;
      double best = -1;
      for (int k = 0; k < n; k++) {
        double r[3] = { B[k][0] - body.cb[0], B[k][1] - body.cb[1], B[k][2] - body.cb[2] }, d = ds_v3_dot(r, body.nb);
        double in_plane = ds_v3_dot(r, r) - d * d;
        if (in_plane > best) best = in_plane, ref = k;
      }
      body.ref = ref;
      triad(body.nb, body.cb, B[ref], body.Tb);
    }
  }
  double cw[3], nw[3];
  if (!body.ok || plane_normal((const double(*)[3])X, n, cw, nw) != 0)
    return ds_fail(err, DS_ERANGE, "pose (paper): the %d nose dots seen are collinear", n);
  const int ref = body.ref;
  const double *cb = body.cb;
  const double(*Tb)[3] = (const double(*)[3])body.Tb;
  double Tw[3][3];
  triad(nw, cw, X[ref], Tw);
  /* R_wb Tb = Tw */
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) out->R_wb[i][j] = Tw[i][0] * Tb[j][0] + Tw[i][1] * Tb[j][1] + Tw[i][2] * Tb[j][2];
  double rc[3];
  ds_m3_mul_v((const double(*)[3])out->R_wb, cb, rc);
  for (int i = 0; i < 3; i++) out->nose_m[i] = cw[i] - rc[i];
  out->ndots = (size_t)n;
  unsigned char placed[DS_DOTS_MAX] = { 0 };
  for (int j = 0; j < n; j++) placed[dots[j]] = 1;
  size_t used = 0;
  for (size_t k = 0; k < nobs; k++) used += placed[obs[k].dot];
  out->nobs = used;
  return DS_OK;
}

/* ------------------------------------------------------- least squares */

/* J (2 × 6) of one observation's centroid with respect to (δθ, nose) at
** pose (R, nose), and its predicted centroid; 0 when behind the camera. */
static int obs_jacobian(const ds_camera *cam, const double d_b[3], const double R[3][3], const double nose[3],
                        double uv[2], double J[2][6]) {
  double v[3], p[3], Jc[2][3];
  ds_m3_mul_v(R, d_b, v);
  for (int i = 0; i < 3; i++) p[i] = nose[i] + v[i];
  if (!ds_camera_project(cam, p, uv, Jc)) return 0;
  /* ∂p/∂δθ = −[v×] = [[0, v2, −v1], [−v2, 0, v0], [v1, −v0, 0]]: Jc times
  ** it with the zero terms left out (adding a zero product changes no
  ** finite sum) */
  for (int r = 0; r < 2; r++) {
    J[r][0] = Jc[r][1] * -v[2] + Jc[r][2] * v[1];
    J[r][1] = Jc[r][0] * v[2] + Jc[r][2] * -v[0];
    J[r][2] = Jc[r][0] * -v[1] + Jc[r][1] * v[0];
    for (int j = 0; j < 3; j++) J[r][3 + j] = Jc[r][j];
  }
  return 1;
}

static ds_status pose_least_squares(const ds_camera *cams, const ds_dot_pattern *pat, const ds_dot_obs *obs,
                                    size_t nobs, double sigma_px, ds_pose *out, ds_error *err) {
  int dots[DS_DOTS_MAX];
  double X[DS_DOTS_MAX][3], B[DS_DOTS_MAX][3];
  int n = triangulate_all(cams, pat, obs, nobs, -1, dots, X);
  if (n < 3)
    return ds_fail(err, DS_ERANGE, "pose (least squares): %d dot(s) seen by two or more cameras; the start needs 3", n);
  /* Start: Horn fit of the triangulated dots. */
  double cb[3] = { 0, 0, 0 }, cw[3] = { 0, 0, 0 };
  for (int k = 0; k < n; k++)
    for (int i = 0; i < 3; i++) cb[i] += pat->dot[dots[k]].pos_m[i] / n, cw[i] += X[k][i] / n;
  for (int k = 0; k < n; k++)
    for (int i = 0; i < 3; i++) B[k][i] = pat->dot[dots[k]].pos_m[i] - cb[i], X[k][i] -= cw[i];
  double R[3][3], nose[3], rc[3];
  if (horn_fit((const double(*)[3])B, (const double(*)[3])X, n, R) != 0)
    return ds_fail(err, DS_ERANGE, "pose (least squares): the rigid fit's eigenproblem did not converge");
  ds_m3_mul_v((const double(*)[3])R, cb, rc);
  for (int i = 0; i < 3; i++) nose[i] = cw[i] - rc[i];

  /* Bundle adjustment: Gauss–Newton on (δθ, nose). From the Horn start
  ** the residuals are small and GN converges quadratically, so full steps
  ** are taken; a run-away shows as no convergence in 30 iterations (an
  ** error, not a pose). */
  double L[DS_LA_MAX][DS_LA_MAX];
  int it, converged = 0;
  double ss = 0;   /* the squared residuals of the last pass, for the RMS */
  for (it = 0; it < 30; it++) {
    double A[DS_LA_MAX][DS_LA_MAX] = { { 0 } }, g[DS_LA_MAX] = { 0 };
    ss = 0;
    for (size_t k = 0; k < nobs; k++) {
      double uv[2], J[2][6];
      if (!obs_jacobian(&cams[obs[k].camera], pat->dot[obs[k].dot].pos_m, (const double(*)[3])R, nose, uv, J))
        return ds_fail(err, DS_ERANGE, "pose (least squares): a dot left the front of camera %d", obs[k].camera + 1);
      double r[2] = { obs[k].uv_px[0] - uv[0], obs[k].uv_px[1] - uv[1] };
      ss += r[0] * r[0] + r[1] * r[1];
      /* the whole square, in loops of fixed length the compiler
      ** vectorises: A[b][a] is the sum of the same products as A[a][b]
      ** (x y = y x), so the matrix comes out symmetric to the bit */
      for (int a = 0; a < 6; a++) g[a] += J[0][a] * r[0] + J[1][a] * r[1];
      for (int a = 0; a < 6; a++)
        for (int b = 0; b < 6; b++) A[a][b] += J[0][a] * J[0][b] + J[1][a] * J[1][b];
    }
    memcpy(L, A, sizeof L);
    if (!isfinite(A[0][0] + A[1][1] + A[2][2] + A[3][3] + A[4][4] + A[5][5]))
      return ds_fail(err, DS_ERANGE, "pose (least squares): a non-finite normal matrix (a non-finite centroid?)");
    if (ds_la_cholesky_small(6, L) != 0)
      return ds_fail(err, DS_ERANGE, "pose (least squares): the %zu observations do not fix all six pose parameters",
                     nobs);
    ds_la_cholesky_small_solve(6, (const double(*)[DS_LA_MAX])L, g);
    double E[3][3], Rn[3][3];
    ds_m3_rotation_exp(g, E);
    ds_m3_mul((const double(*)[3])E, (const double(*)[3])R, Rn);
    memcpy(R, Rn, sizeof R);
    for (int i = 0; i < 3; i++) nose[i] += g[3 + i];
    double dth = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    double dx = sqrt(g[3] * g[3] + g[4] * g[4] + g[5] * g[5]);
    /* 1e-11 rad and m: far below any centroid noise, and the noise-free
    ** round trip's 1e-6 */
    if (dth < 1e-11 && dx < 1e-11) {
      /* L and the residuals are those of the pass before this step, under
      ** 1e-11 from the solution: the covariance and the RMS they give
      ** differ from the solution's by that relatively (~1e-11), far inside
      ** the first-order propagation's own O(σ) approximation, and a pass of
      ** projections is saved */
      converged = 1;
      break;
    }
  }
  if (!converged)
    return ds_fail(err, DS_ERANGE, "pose (least squares): the bundle adjustment did not converge in %d iterations", it);
  memcpy(out->R_wb, R, sizeof R);
  memcpy(out->nose_m, nose, sizeof nose);
  double inv[DS_LA_MAX][DS_LA_MAX];
  ds_la_cholesky_small_inverse(6, (const double(*)[DS_LA_MAX])L, inv);
  for (int a = 0; a < 6; a++)
    for (int b = 0; b < 6; b++) out->cov[a][b] = sigma_px * sigma_px * inv[a][b];
  out->has_covariance = 1;
  out->iterations = converged ? it + 1 : it;   /* the Gauss–Newton steps taken */
  /* reprojection_rms's sums, at the last pass's pose (see above) */
  out->rms_px = nobs ? sqrt(ss / (double)(2 * nobs)) : 0;
  unsigned char any[DS_DOTS_MAX] = { 0 };
  for (size_t k = 0; k < nobs; k++) any[obs[k].dot] = 1;
  size_t seen = 0;
  for (size_t j = 0; j < pat->n; j++) seen += any[j];
  out->ndots = seen;
  out->nobs = nobs;
  return DS_OK;
}

/* Covariance of RX RY RZ: J_a Σ_θθ J_aᵀ with J_a = ∂(angles)/∂δθ by central
** differences (step 1e-6 rad: truncation ~1e-12, rounding ~1e-10 relative). */
static void angle_covariance(ds_pose *p) {
  double Ja[3][3];
  const double h = 1e-6;
  for (int j = 0; j < 3; j++) {
    double a[2][3];
    for (int s = 0; s < 2; s++) {
      double th[3] = { 0, 0, 0 }, E[3][3], Rn[3][3], c[3][3];
      th[j] = s ? -h : h;
      ds_m3_rotation_exp(th, E);
      ds_m3_mul((const double(*)[3])E, (const double(*)[3])p->R_wb, Rn);
      for (int r = 0; r < 3; r++)
        for (int q = 0; q < 3; q++) c[r][q] = Rn[q][r];
      ds_pose_angles123((const double(*)[3])c, &a[s][0], &a[s][1], &a[s][2]);
    }
    for (int i = 0; i < 3; i++) {
      double d = a[0][i] - a[1][i];
      /* wrap across ±π */
      if (d > M_PI) d -= 2 * M_PI;
      if (d < -M_PI) d += 2 * M_PI;
      Ja[i][j] = d / (2 * h);
    }
  }
  for (int i = 0; i < 3; i++)
    for (int k = 0; k < 3; k++) {
      double s = 0;
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) s += Ja[i][a] * p->cov[a][b] * Ja[k][b];
      p->cov_angles[i][k] = s;
    }
}

ds_status ds_pose_estimate(ds_pose_method method, const ds_camera *cams, size_t ncams, const ds_dot_pattern *pattern,
                           const ds_dot_obs *obs, size_t nobs, double sigma_px, ds_pose *out, ds_error *err) {
  assert(cams && pattern && out && (obs || nobs == 0));
  memset(out, 0, sizeof *out);
  for (size_t k = 0; k < nobs; k++)
    if (obs[k].camera < 0 || (size_t)obs[k].camera >= ncams || obs[k].dot < 0 || (size_t)obs[k].dot >= pattern->n)
      return ds_fail(err, DS_EINVAL, "pose: observation %zu names camera %d / dot %d, which do not exist", k + 1,
                     obs[k].camera + 1, obs[k].dot + 1);
  ds_status st;
  if (method == DS_POSE_PAPER)
    st = pose_paper(cams, pattern, obs, nobs, out, err);
  else if (method == DS_POSE_LEAST_SQUARES)
    st = pose_least_squares(cams, pattern, obs, nobs, sigma_px, out, err);
  else
    return ds_fail(err, DS_EINVAL, "pose: unknown method %d", (int)method);
  if (st != DS_OK) return st;
  if (method != DS_POSE_LEAST_SQUARES)   /* the bundle adjustment's last pass has it */
    out->rms_px = reprojection_rms(cams, pattern, obs, nobs, (const double(*)[3])out->R_wb, out->nose_m);
  finish_angles(out);
  if (out->has_covariance) angle_covariance(out);
  return DS_OK;
}
