/*
** test_free_flight_reduce.c — the free-flight reduction (sid/free_flight):
**  - the 1-2-3 kinematics: angle/DCM round trip (also at RY → 90°), the DCM
**    against the source paper's Eq. 8 typed independently, ω and ω̇ against
**    finite differences of the DCM itself ([ω×] = −Ċ Cᵀ), the inverse rates;
**  - against the 6DOF truth: ω from finite differences of the simulated
**    attitude, also for a tumble that passes close to RY = 90°;
**  - the whole chain on a noise-free Table-1 record: coefficient histories
**    equal to the simulator's own in the interior, and regression giving
**    the truth; bad input paths.
*/
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dataset_csv.h"
#include "estimate.h"
#include "ff_kinematics.h"
#include "ff_reduce.h"
#include "regression.h"
#include "rng.h"
#include "unit.h"
#include "vst_record.h"

static double maxabs_diff(const double *a, const double *b, size_t from, size_t to) {
  double m = 0;
  for (size_t k = from; k < to; k++) m = fmax(m, fabs(a[k] - b[k]));
  return m;
}

/* The paper's Eq. 8, T1 = C_Tb, as printed (its rows). */
static void paper_T1(double X, double Y, double Z, double T[3][3]) {
  T[0][0] = cos(Z) * cos(Y), T[0][1] = -sin(Z) * cos(Y), T[0][2] = sin(Y);
  T[1][0] = cos(Z) * sin(Y) * sin(X) + sin(Z) * cos(X);
  T[1][1] = cos(Z) * cos(X) - sin(Z) * sin(Y) * sin(X);
  T[1][2] = -cos(Y) * sin(X);
  T[2][0] = sin(Z) * sin(X) - cos(Z) * sin(Y) * cos(X);
  T[2][1] = sin(Z) * sin(Y) * cos(X) + cos(Z) * sin(X);
  T[2][2] = cos(Y) * cos(X);
}

/* angles a(t) = a0 + a1 t + a2 t² + a3 sin t: smooth, with known derivatives */
static void traj(const double c[4][3], double t, double a[3], double d[3], double dd[3]) {
  for (int i = 0; i < 3; i++) {
    a[i] = c[0][i] + c[1][i] * t + c[2][i] * t * t + c[3][i] * sin(t);
    d[i] = c[1][i] + 2 * c[2][i] * t + c[3][i] * cos(t);
    dd[i] = 2 * c[2][i] - c[3][i] * sin(t);
  }
}

static void test_kinematics(void) {
  ds_rng rng;
  ds_rng_init_named(&rng, 7, 0, "kinematics");
  double worst_rt = 0, worst_paper = 0, worst_orth = 0, worst_w = 0, worst_wd = 0, worst_inv = 0;
  for (int trial = 0; trial < 400; trial++) {
    double a[3] = { (2 * ds_rng_uniform(&rng) - 1) * 3.1, (2 * ds_rng_uniform(&rng) - 1) * 1.55,
                    (2 * ds_rng_uniform(&rng) - 1) * 3.1 };
    if (trial % 4 == 0) a[1] = copysign(M_PI / 2 - pow(10, -2 - 4 * ds_rng_uniform(&rng)), a[1]);
    double C[3][3], T[3][3], b[3];
    sid_ff_dcm123(a[0], a[1], a[2], C);
    paper_T1(a[0], a[1], a[2], T);
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        worst_paper = fmax(worst_paper, fabs(C[i][j] - T[j][i]));
        double dot = 0;
        for (int k = 0; k < 3; k++) dot += C[i][k] * C[j][k];
        worst_orth = fmax(worst_orth, fabs(dot - (i == j)));
      }
    sid_ff_angles123(C, &b[0], &b[1], &b[2]);
    /* away from the singularity the angles come back; near it only the matrix is defined */
    double Cb[3][3];
    sid_ff_dcm123(b[0], b[1], b[2], Cb);
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) worst_rt = fmax(worst_rt, fabs(Cb[i][j] - C[i][j]));
    if (fabs(a[1]) < 1.5)
      for (int i = 0; i < 3; i++) CHECK_NEAR(b[i], a[i], 0, 1e-13);

    /* ω and ω̇ against finite differences of C along a trajectory through a */
    double cf[4][3];
    for (int i = 0; i < 3; i++) {
      cf[0][i] = a[i];
      cf[1][i] = 2 * ds_rng_uniform(&rng) - 1;
      cf[2][i] = ds_rng_uniform(&rng) - 0.5;
      cf[3][i] = 0.5 * (ds_rng_uniform(&rng) - 0.5);
    }
    const double h = 1e-4;
    double w[3], wd[3], wp[3], wm[3], x[3], d[3], dd[3];
    traj((const double(*)[3])cf, 0, x, d, dd);
    sid_ff_rates123(x[1], x[2], d, w);
    sid_ff_rate_derivs123(x[1], x[2], d, dd, wd);
    /* [ω×] = −Ċ Cᵀ, Ċ by a 4th-order central difference */
    double Cm2[3][3], Cm1[3][3], Cp1[3][3], Cp2[3][3], y[3], yd[3], ydd[3];
    traj((const double(*)[3])cf, -2 * h, y, yd, ydd), sid_ff_dcm123(y[0], y[1], y[2], Cm2);
    traj((const double(*)[3])cf, -h, y, yd, ydd), sid_ff_dcm123(y[0], y[1], y[2], Cm1);
    traj((const double(*)[3])cf, h, y, yd, ydd), sid_ff_dcm123(y[0], y[1], y[2], Cp1);
    traj((const double(*)[3])cf, 2 * h, y, yd, ydd), sid_ff_dcm123(y[0], y[1], y[2], Cp2);
    double W[3][3];
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        W[i][j] = 0;
        for (int k = 0; k < 3; k++) {
          double Cd = (Cm2[i][k] - 8 * Cm1[i][k] + 8 * Cp1[i][k] - Cp2[i][k]) / (12 * h);
          W[i][j] -= Cd * C[j][k];
        }
      }
    /* [ω×] = [[0, −r, q], [r, 0, −p], [−q, p, 0]] */
    double wfd[3] = { W[2][1], W[0][2], W[1][0] };
    for (int i = 0; i < 3; i++) worst_w = fmax(worst_w, fabs(wfd[i] - w[i]));
    traj((const double(*)[3])cf, h, y, yd, ydd), sid_ff_rates123(y[1], y[2], yd, wp);
    traj((const double(*)[3])cf, -h, y, yd, ydd), sid_ff_rates123(y[1], y[2], yd, wm);
    for (int i = 0; i < 3; i++) worst_wd = fmax(worst_wd, fabs((wp[i] - wm[i]) / (2 * h) - wd[i]));
    /* the inverse rates */
    if (fabs(a[1]) < 1.5) {
      double dback[3];
      sid_ff_angle_rates123(x[1], x[2], w, dback);
      for (int i = 0; i < 3; i++) worst_inv = fmax(worst_inv, fabs(dback[i] - d[i]));
    }
  }
  printf("kinematics: DCM vs paper Eq. 8 %.2e, orthonormal %.2e, round trip %.2e, omega vs -Cdot C^T %.2e, "
         "omega_dot vs FD %.2e, inverse %.2e\n",
         worst_paper, worst_orth, worst_rt, worst_w, worst_wd, worst_inv);
  CHECK(worst_paper < 1e-15);
  CHECK(worst_orth < 1e-15);
  CHECK(worst_rt < 1e-14);
  /* 4th-order difference: h⁴ C⁽⁵⁾/30 ≈ 1e-16 × O(10) plus rounding eps/h ≈ 2e-12 */
  CHECK(worst_w < 1e-10);
  /* 2nd-order: h² ω⃛/6 ≈ 1e-8 × O(10) */
  CHECK(worst_wd < 1e-6);
  CHECK(worst_inv < 1e-13);

  /* 3-2-1 round trip */
  double C[3][3], f[3];
  sid_ff_dcm321(0.3, -0.4, 2.0, C);
  sid_ff_angles321(C, &f[0], &f[1], &f[2]);
  CHECK_NEAR(f[0], 0.3, 0, 1e-15);
  CHECK_NEAR(f[1], -0.4, 0, 1e-15);
  CHECK_NEAR(f[2], 2.0, 0, 1e-15);
}

/* ω from the 1-2-3 rates of the 6DOF truth's attitude, differentiated by a
** 4th-order central difference, against the integrated body rates. */
static void check_rates_vs_truth(const ds_dataset *rec, const char *what, double tol, double *max_ry_deg) {
  size_t n = rec->nsamples;
  const double *t = ds_dataset_values(rec, "t", NULL);
  const double *R[3] = { ds_dataset_values(rec, "RX", NULL), ds_dataset_values(rec, "RY", NULL),
                         ds_dataset_values(rec, "RZ", NULL) };
  const double *pq[3] = { ds_dataset_values(rec, "p", NULL), ds_dataset_values(rec, "q", NULL),
                          ds_dataset_values(rec, "r", NULL) };
  double h = t[1] - t[0], worst = 0, worst_wd = 0, ry_max = 0;
  const double d2r = M_PI / 180;
  for (size_t k = 3; k + 3 < n; k++) {
    double a[3], d[3], dd[3], w[3];
    for (int i = 0; i < 3; i++) {
      a[i] = R[i][k] * d2r;
      d[i] = (R[i][k - 2] - 8 * R[i][k - 1] + 8 * R[i][k + 1] - R[i][k + 2]) * d2r / (12 * h);
      dd[i] = (-R[i][k - 2] + 16 * R[i][k - 1] - 30 * R[i][k] + 16 * R[i][k + 1] - R[i][k + 2]) * d2r / (12 * h * h);
    }
    ry_max = fmax(ry_max, fabs(R[1][k]));
    sid_ff_rates123(a[1], a[2], d, w);
    for (int i = 0; i < 3; i++) worst = fmax(worst, fabs(w[i] - pq[i][k]));
    double wd[3];
    sid_ff_rate_derivs123(a[1], a[2], d, dd, wd);
    for (int i = 0; i < 3; i++) {
      double wfd = (pq[i][k - 2] - 8 * pq[i][k - 1] + 8 * pq[i][k + 1] - pq[i][k + 2]) / (12 * h);
      worst_wd = fmax(worst_wd, fabs(wd[i] - wfd));
    }
  }
  printf("%s: |omega(angle rates) - truth| %.2e rad/s, |omega_dot - FD of truth| %.2e rad/s^2, max |RY| %.4f deg\n",
         what, worst, worst_wd, ry_max);
  CHECK(worst < tol);
  CHECK(worst_wd < 100 * tol);
  *max_ry_deg = ry_max;
}

static void base_spec(ds_free_flight_spec *s, ds_body *b, ds_aero *a) {
  ds_free_flight_defaults(s);
  vst_capsule(b);
  s->body = b;
  s->aero = a;
  ds_air_tunnel(&s->air, DS_GAS_AIR, 293.15, 101325.0, NAN, NULL);
  s->ode.rtol = 1e-11;
  s->ode.atol = 1e-13;
  s->ode.method = DS_ODE_DOP853;
  s->duration_s = 10;
  s->sample_rate_hz = 100;
  s->euler_rad[0] = 20 * M_PI / 180;
  s->euler_rad[1] = 10 * M_PI / 180;
  s->euler_rad[2] = 5 * M_PI / 180;
  s->rates_rad_s[0] = 0.5;
  s->rates_rad_s[1] = 0.3;
}

static double trim_speed(const ds_free_flight_spec *s) {
  double CA = 0;
  ds_aero_get(s->aero, "CA", &CA);
  return sqrt(2 * s->body->mass_kg * s->gravity_m_s2 / (s->air.density_kg_m3 * s->body->area_m2 * CA));
}

static void test_rates_vs_6dof(void) {
  ds_body b;
  ds_aero *a = vst_truth();
  ds_free_flight_spec s;
  base_spec(&s, &b, a);
  s.sample_rate_hz = 1000;
  s.duration_s = 3;
  ds_error err;
  ds_dataset *rec = vst_record(&s, trim_speed(&s), &err);
  CHECK_OK(rec ? DS_OK : err.status, err);
  double ry;
  /* 4th-order differences at h = 1 ms of angles oscillating at ~2 Hz:
  ** h⁴ a⁽⁵⁾/30 ≈ 1e-12 × (2π·2)⁵ × 0.3 /30 ≈ 1e-8, plus the record's
  ** own integration error (rtol 1e-11) */
  if (rec) check_rates_vs_truth(rec, "free flight", 1e-7, &ry);
  ds_dataset_free(rec);

  /* torque-free tumble that sweeps RY close to 90°: the rates formula has no
  ** singularity, the angle rates do (ȧ, ċ ~ 1/cos RY) */
  ds_free_flight_defaults(&s);
  s.body = &b;
  s.aero = NULL;
  s.gravity_m_s2 = 0;
  s.ode.rtol = 1e-12;
  s.ode.atol = 1e-14;
  s.ode.method = DS_ODE_DOP853;
  s.duration_s = 1.5;
  s.sample_rate_hz = 4000;
  /* nose horizontal (RY = 90°) is pitch θ = 90° in 3-2-1 from T with a roll
  ** of −90°: start a little short and pitch through slowly */
  s.euler_rad[1] = 80 * M_PI / 180;
  s.rates_rad_s[1] = 0.2;
  s.rates_rad_s[0] = 0.05;
  s.rates_rad_s[2] = 0.05;
  rec = vst_record(&s, 1.0, &err);
  CHECK_OK(rec ? DS_OK : err.status, err);
  if (rec) {
    check_rates_vs_truth(rec, "tumble near RY = 90 deg", 1e-6, &ry);
    CHECK(ry > 85);
  }
  ds_dataset_free(rec);
  ds_aero_free(a);
}

static const char *const coeff_names[] = { "CX", "CY", "CZ", "Cl", "Cm", "Cn", "alpha", "beta", "p", "q", "r",
                                           "u", "v", "w", "x", "y", "z", "qbar", "phi", "theta", "psi", NULL };

static void explore(const ds_dataset *rec, const sid_ff_options *o, const char *what) {
  ds_dataset *red = NULL;
  ds_error err;
  sid_ff_result res;
  ds_status st = sid_free_flight(rec, o, &red, &res, &err);
  CHECK_OK(st, err);
  if (st) return;
  printf("%s\n", what);
  size_t n = red->nsamples;
  for (int c = 0; c < SID_FF_NSMOOTH; c++)
    printf("  %s: cutoff %.2f Hz, noise %.2e\n", sid_ff_smoothed_names[c], res.smooth[c].cutoff_hz, res.smooth[c].noise_std);
  double edges[] = { 0, 0.1, 0.2, 0.5, 1.0 };
  for (int i = 0; coeff_names[i]; i++) {
    const double *got = ds_dataset_values(red, coeff_names[i], NULL), *want = ds_dataset_values(rec, coeff_names[i], NULL);
    printf("  %-5s", coeff_names[i]);
    for (size_t e = 0; e < sizeof edges / sizeof edges[0]; e++) {
      size_t m = (size_t)lround(edges[e] / (ds_dataset_values(rec, "t", NULL)[1]));
      printf(" %9.2e", maxabs_diff(got, want, m, n - m));
    }
    printf("\n");
  }
  ds_dataset_free(red);
}

static void exploration(void) {
  {
    ds_body b;
    ds_aero *a = vst_truth();
    ds_free_flight_spec s;
    base_spec(&s, &b, a);
    ds_error err;
    ds_dataset *rec = vst_record(&s, trim_speed(&s), &err);
    sid_ff_options o;
    sid_ff_defaults(&o);
    o.end_fit = 0;
    explore(rec, &o, "end_fit 0");
    sid_ff_defaults(&o);
    for (int i = 0; i < 6; i++) o.cutoff_hz[i] = 50;
    explore(rec, &o, "cutoff 50");
    o.end_fit = 0;
    explore(rec, &o, "cutoff 50, end_fit 0");
    ds_dataset_free(rec);
    s.sample_rate_hz = 400;
    rec = vst_record(&s, trim_speed(&s), &err);
    sid_ff_defaults(&o);
    explore(rec, &o, "400 Hz default");
    o.end_fit = 0;
    explore(rec, &o, "400 Hz end_fit 0");
    ds_dataset_free(rec);
    ds_aero_free(a);
  }
}

/* Regression on the reduced histories: the fitted derivative against the
** truth, relative. */
static void check_fit(const ds_dataset *red, const char *formula, const char *const *names, const double *truth,
                      double rtol) {
  sid_estimate e;
  sid_estimate_init(&e, "regression");
  ds_error err;
  const ds_dataset *runs[1] = { red };
  ds_status st = sid_regression(runs, 1, formula, NULL, &e, &err);
  CHECK_OK(st, err);
  for (size_t i = 0; names[i] && !st; i++) {
    sid_param *p = sid_estimate_find(&e, names[i]);
    CHECK(p != NULL);
    if (!p) continue;
    printf("  %-5s %.10g (truth %.10g, rel %.1e)\n", names[i], p->value, truth[i], fabs(p->value / truth[i] - 1));
    CHECK_NEAR(p->value, truth[i], rtol, 0);
  }
  sid_estimate_clear(&e);
}

/* Noise-free chain at 400 Hz (a record the sine series resolves; at 100 Hz
** the end fits of 7 samples span 0.06 s, an eighth of the pitch period,
** and the interior error is ~5e-6: the figures are in docs/free_flight.md). */
static void test_chain_noise_free(void) {
  ds_body b;
  ds_aero *a = vst_truth();
  ds_free_flight_spec s;
  base_spec(&s, &b, a);
  s.sample_rate_hz = 400;
  ds_error err;
  ds_dataset *rec = vst_record(&s, trim_speed(&s), &err), *red = NULL, *trimmed = NULL;
  CHECK_OK(rec ? DS_OK : err.status, err);
  if (!rec) goto done;
  sid_ff_result res;
  sid_ff_options o;
  sid_ff_defaults(&o);
  o.trim_s = 0;
  ds_status st = sid_free_flight(rec, &o, &red, &res, &err);
  CHECK_OK(st, err);
  if (st) goto done;
  size_t n = red->nsamples, m = (size_t)lround(0.5 * s.sample_rate_hz);
  CHECK(n == rec->nsamples);
  CHECK(res.first == 0 && res.count == n && res.trim_s == 0);
  for (int c = 0; c < SID_FF_NSMOOTH; c++) {
    printf("  %s: Wiener cutoff %.2f Hz\n", sid_ff_smoothed_names[c], res.smooth[c].cutoff_hz);
    CHECK(res.smooth[c].cutoff_hz > 20);
  }
  /* the interior: 0.5 s from either end */
  for (int i = 0; coeff_names[i]; i++) {
    const double *got = ds_dataset_values(red, coeff_names[i], NULL), *want = ds_dataset_values(rec, coeff_names[i], NULL);
    double d = maxabs_diff(got, want, m, n - m), scale = 1;
    if (strcmp(coeff_names[i], "qbar") == 0) scale = ds_dataset_values(rec, "qbar", NULL)[0];
    printf("  %-5s max |reduced - truth| in the interior %.2e\n", coeff_names[i], d);
    CHECK(d < 1e-6 * scale);
  }
  /* the truth channels are not copied; the metadata is */
  double v;
  CHECK(ds_dataset_get_number(red, "truth.Cmq", &v) && v == -0.125);
  CHECK(ds_dataset_get_text(red, "reduction") && strcmp(ds_dataset_get_text(red, "reduction"), "free_flight") == 0);

  /* the automatic trim: one period of the lowest cutoff */
  {
    ds_dataset *auto_trim = NULL;
    sid_ff_result ra;
    st = sid_free_flight(rec, NULL, &auto_trim, &ra, &err);
    CHECK_OK(st, err);
    double want = 0;
    for (int c = 0; c < SID_FF_NSMOOTH; c++) want = fmax(want, 1 / ra.smooth[c].cutoff_hz);
    CHECK_NEAR(ra.trim_s, want, 1e-15, 0);
    size_t first = (size_t)ceil(want * s.sample_rate_hz - 0.5);
    CHECK(ra.first == first && auto_trim && auto_trim->nsamples == n - 2 * first && ra.count == n - 2 * first);
    double tv;
    CHECK(auto_trim && ds_dataset_get_number(auto_trim, "trim", &tv) && tv == want);
    ds_dataset_free(auto_trim);
  }

  /* regression on the trimmed histories: the interior errors above (≤ 2e-8
  ** against coefficients varying by ~1e-2) allow ~1e-6 relative; the issue
  ** asks 1e-4 */
  o.trim_s = 0.5;
  st = sid_free_flight(rec, &o, &trimmed, &res, &err);
  CHECK_OK(st, err);
  if (st) goto done;
  CHECK(trimmed->nsamples == n - 2 * m);
  CHECK(res.first == m && res.count == n - 2 * m);
  CHECK_NEAR(ds_dataset_values(trimmed, "t", NULL)[0], 0.5, 0, 1e-12);
  {
    const char *nm[] = { "Cm0", "Cma", "Cmq", NULL };
    double tr[] = { 0.002, -0.003 * 180 / M_PI, -0.125 };
    check_fit(trimmed, "Cm ~ 1 + alpha + qhat", nm, tr, 1e-6);
  }
  {
    const char *nm[] = { "Cnb", "Cnr", NULL };
    double tr[] = { 0.003 * 180 / M_PI, -0.125 };
    check_fit(trimmed, "Cn ~ 1 + beta + rhat", nm, tr, 1e-6);
  }
  {
    const char *nm[] = { "CZ0", "CZa", NULL };
    double tr[] = { -0.004, 0.15 };
    check_fit(trimmed, "CZ ~ 1 + alpha", nm, tr, 1e-6);
  }
  {
    const char *nm[] = { "CYb", NULL };
    double tr[] = { 0.15 };
    check_fit(trimmed, "CY ~ 1 + beta", nm, tr, 1e-6);
  }
  {
    const char *nm[] = { "CX0", NULL };
    double tr[] = { -1.05 };
    check_fit(trimmed, "CX ~ 1", nm, tr, 1e-6);
  }
  {
    const char *nm[] = { "Cl0", "Clp", NULL };
    double tr[] = { 0.0005, -0.01 };
    check_fit(trimmed, "Cl ~ 1 + phat", nm, tr, 1e-6);
  }
done:
  ds_dataset_free(rec);
  ds_dataset_free(red);
  ds_dataset_free(trimmed);
  ds_aero_free(a);
}

/* Bad input: each error names what is wrong, and nothing is returned. */
static void test_bad_input(void) {
  ds_body b;
  ds_aero *a = vst_truth();
  ds_free_flight_spec s;
  base_spec(&s, &b, a);
  s.duration_s = 1;
  ds_error err;
  ds_dataset *rec = vst_record(&s, trim_speed(&s), &err), *red = NULL;
  CHECK_OK(rec ? DS_OK : err.status, err);
  if (!rec) goto done;
  ds_dataset *bad = ds_dataset_copy(rec);
  ds_dataset_remove(bad, "RY");
  CHECK(sid_free_flight(bad, NULL, &red, NULL, &err) == DS_ENOTFOUND && red == NULL);
  CHECK(strstr(err.message, "RY") != NULL);
  ds_dataset_free(bad);

  bad = ds_dataset_copy(rec);
  snprintf(bad->channels[1].unit, DS_NAME_MAX, "furlong");
  CHECK(sid_free_flight(bad, NULL, &red, NULL, &err) == DS_EINVAL && red == NULL);
  CHECK(strstr(err.message, "'RX'") && strstr(err.message, "furlong"));
  ds_dataset_free(bad);

  /* units through the project's converter: a length is not an angle, a
  ** channel without a unit is refused, other spellings of the same
  ** dimension reduce to the same numbers (knots for ft/s, inch for ft) */
  bad = ds_dataset_copy(rec);
  snprintf(bad->channels[1].unit, DS_NAME_MAX, "ft");
  CHECK(sid_free_flight(bad, NULL, &red, NULL, &err) == DS_EINVAL && red == NULL);
  CHECK(strstr(err.message, "'RX'") && strstr(err.message, "an angle"));
  ds_dataset_free(bad);
  bad = ds_dataset_copy(rec);
  for (size_t c = 0; c < bad->nchannels; c++)
    if (strcmp(bad->channels[c].name, "Q") == 0) bad->channels[c].unit[0] = 0;
  CHECK(sid_free_flight(bad, NULL, &red, NULL, &err) == DS_EINVAL && red == NULL);
  CHECK(strstr(err.message, "'Q'") && strstr(err.message, "no unit"));
  ds_dataset_free(bad);
  {
    ds_dataset *red_ref = NULL, *red_alt = NULL;
    ds_dataset *alt = ds_dataset_copy(rec);
    ds_channel *cv = NULL, *ctx = NULL;
    for (size_t c = 0; c < alt->nchannels; c++) {
      if (strcmp(alt->channels[c].name, "V") == 0) cv = &alt->channels[c];
      if (strcmp(alt->channels[c].name, "TX") == 0) ctx = &alt->channels[c];
    }
    assert(cv && ctx);
    CHECK(strcmp(cv->unit, "ft/s") == 0 && strcmp(ctx->unit, "ft") == 0);
    for (size_t k = 0; k < alt->nsamples; k++) {
      cv->values[k] *= 0.3048 / (1852.0 / 3600.0);   /* ft/s -> international knots */
      ctx->values[k] *= 12;                           /* ft -> inch */
    }
    snprintf(cv->unit, DS_NAME_MAX, "knots");
    snprintf(ctx->unit, DS_NAME_MAX, "inch");
    CHECK_OK(sid_free_flight(rec, NULL, &red_ref, NULL, &err), err);
    CHECK_OK(sid_free_flight(alt, NULL, &red_alt, NULL, &err), err);
    if (red_ref && red_alt) {
      const double *cm_ref = ds_dataset_find(red_ref, "Cm")->values, *cm_alt = ds_dataset_find(red_alt, "Cm")->values;
      const double *va = ds_dataset_find(red_ref, "V")->values, *vb = ds_dataset_find(red_alt, "V")->values;
      double worst = 0, scale = 0;
      for (size_t k = 0; k < red_ref->nsamples; k++) {
        worst = fmax(worst, fabs(cm_ref[k] - cm_alt[k]) + fabs(va[k] - vb[k]) / va[k]);
        scale = fmax(scale, fabs(cm_ref[k]));
      }
      /* the two records differ only by rounding of the rescaled values */
      CHECK(worst < 1e-9 * fmax(scale, 1));
    }
    ds_dataset_free(red_ref);
    ds_dataset_free(red_alt);
    ds_dataset_free(alt);
  }

  bad = ds_dataset_copy(rec);
  ds_dataset_add(bad, "V", "ft/s", NULL)[5] = 0;
  CHECK(sid_free_flight(bad, NULL, &red, NULL, &err) == DS_EINVAL && red == NULL);
  CHECK(strstr(err.message, "'V'") && strstr(err.message, "sample 6"));
  ds_dataset_free(bad);

  bad = ds_dataset_copy(rec);
  ds_dataset_set_number(bad, "Ixy", 1.0);
  CHECK(sid_free_flight(bad, NULL, &red, NULL, &err) == DS_EINVAL && red == NULL);
  CHECK(strstr(err.message, "positive definite") != NULL);
  ds_dataset_free(bad);

  /* a record without the inertia: the message names the key and the option */
  bad = ds_dataset_new(rec->nsamples);
  for (size_t c = 0; c < rec->nchannels; c++)
    ds_dataset_add_copy(bad, rec->channels[c].name, rec->channels[c].unit, rec->channels[c].values, NULL);
  ds_dataset_set_number(bad, "mass", 0.45);
  CHECK(sid_free_flight(bad, NULL, &red, NULL, &err) == DS_EINVAL && red == NULL);
  CHECK(strstr(err.message, "Ixx") != NULL);
  ds_dataset_free(bad);

  sid_ff_options o;
  sid_ff_defaults(&o);
  o.trim_s = 0.6;
  CHECK(sid_free_flight(rec, &o, &red, NULL, &err) == DS_EINVAL && red == NULL);
  CHECK(strstr(err.message, "trim") != NULL);
  o.trim_s = NAN;
  CHECK(sid_free_flight(rec, &o, &red, NULL, &err) == DS_EINVAL && red == NULL);
  CHECK(strstr(err.message, "trim") != NULL);
done:
  ds_dataset_free(rec);
  ds_aero_free(a);
}

int main(void) {
  test_kinematics();
  test_rates_vs_6dof();
  test_chain_noise_free();
  test_bad_input();
  if (getenv("FF_EXPLORE")) exploration();
  return unit_done();
}
