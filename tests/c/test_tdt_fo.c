/*
** test_tdt_fo.c — the TDT forced-oscillation facility and its reductions:
** noise-free records give the truth to solver precision by all three
** methods; the tare removes gravity and inertia; whole cycles are enforced;
** the torque mode agrees with the motion mode (also test_tdt_torque.c);
** the Monte Carlo bias and coverage are in test_fo_coverage.c.
*/
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fo_methods.h"
#include "regression.h"
#include "tdt_fo.h"
#include "tdt_reduce.h"
#include "unit.h"

static ds_body capsule(void) {
  ds_body b;
  ds_body_init(&b, "Stardust 8-in", 8 * 0.0254, 0.953);
  b.inertia[0][0] = 2.9e-3;
  b.inertia[1][1] = 2.2e-3;
  b.inertia[2][2] = 2.2e-3;
  b.cg_m[0] = -0.30 * 8 * 0.0254;
  return b;
}

static ds_aero *truth(void) {
  ds_aero *a = ds_aero_linear_new();
  ds_aero_set(a, "CA", 1.05, NULL);
  ds_aero_set(a, "CNa", -0.1, NULL);
  ds_aero_set(a, "Cm0", 0, NULL);
  ds_aero_set(a, "Cma", -0.17, NULL);
  ds_aero_set(a, "Cmq", -0.025, NULL);
  return a;
}

static ds_dataset *run(ds_tdt_fo *f, const ds_body *b, const ds_aero *a, uint64_t seed, uint64_t idx) {
  ds_run_request rq = { b, a, seed, idx };
  ds_dataset *ds = NULL;
  ds_error err = { 0 };
  ds_status st = ds_facility_run(&f->base, &rq, &ds, &err);
  CHECK_OK(st, err);
  return ds;
}

static double param(sid_estimate *e, const char *name) {
  sid_param *p = sid_estimate_find(e, name);
  return p ? p->value : NAN;
}

typedef struct three { double cmq[3], cma[3], se[3], se_a[3]; } three;

static void reduce_all(const ds_dataset *ds, three *r) {
  ds_error err = { 0 };
  sid_estimate e;
  sid_estimate_init(&e, "regression");
  sid_regression_options ro;
  sid_regression_defaults(&ro);
  ro.colored_bounds = 0;
  CHECK_OK(sid_regression(&ds, 1, "Cm ~ 1 + alpha + qhat", &ro, &e, &err), err);
  r->cmq[0] = param(&e, "Cmq"), r->cma[0] = param(&e, "Cma"), r->se[0] = sid_estimate_find(&e, "Cmq")->std_error;
  r->se_a[0] = sid_estimate_find(&e, "Cma")->std_error;
  sid_estimate_clear(&e);
  sid_estimate_init(&e, "integration");
  CHECK_OK(sid_fo_integration(ds, NULL, &e, &err), err);
  r->cmq[1] = param(&e, "Cmq"), r->cma[1] = param(&e, "Cma"), r->se[1] = sid_estimate_find(&e, "Cmq")->std_error;
  r->se_a[1] = sid_estimate_find(&e, "Cma")->std_error;
  sid_estimate_clear(&e);
  sid_estimate_init(&e, "specific_point");
  CHECK_OK(sid_fo_specific_point(ds, NULL, &e, &err), err);
  r->cmq[2] = param(&e, "Cmq"), r->cma[2] = param(&e, "Cma"), r->se[2] = sid_estimate_find(&e, "Cmq")->std_error;
  r->se_a[2] = sid_estimate_find(&e, "Cma")->std_error;
  sid_estimate_clear(&e);
}


/* Largest |difference| over every channel of two records of the same
** facility (the same channels in the same order); 1e300 when they differ
** in shape. */
static double record_diff(const ds_dataset *x, const ds_dataset *y) {
  if (!x || !y || x->nsamples != y->nsamples || x->nchannels != y->nchannels) return 1e300;
  double d = 0;
  for (size_t c = 0; c < x->nchannels; c++) {
    if (strcmp(x->channels[c].name, y->channels[c].name) != 0) return 1e300;
    for (size_t k = 0; k < x->nsamples; k++) d = fmax(d, fabs(x->channels[c].values[k] - y->channels[c].values[k]));
  }
  return d;
}

/* The noise-free record is reused across runs whose inputs are equal
** (tdt_fo.c, clean_record). Wrong code this catches: an input missing from
** the key (a changed field, body or truth model would be given the old
** record: the difference below would be 0), a hit that is not the record a
** simulation gives (the re-simulated run after a replacement would differ
** from the hit), noise that leaked into the stored record (runs with other
** seeds would carry the first run's noise). */
static void test_clean_cache(const ds_body *b, const ds_aero *a) {
  ds_tdt_fo *f = ds_tdt_fo_new();
  f->cycles = 2;
  ds_dataset *ref = run(f, b, a, 7, 0), *hit = run(f, b, a, 7, 1);
  CHECK(record_diff(ref, hit) > 0);   /* another run index: other noise */
  /* every input changed in turn: a record of its own */
  const char *fields[] = { "amplitude", "mean_alpha", "frequency", "velocity", "pivot", "filter_order", "temperature" };
  const double values[] = { 5 * M_PI / 180, 2 * M_PI / 180, 2.5, 50, -0.05, 8, 300 };
  ds_error err = { 0 };
  for (size_t i = 0; i < sizeof fields / sizeof *fields; i++) {
    ds_tdt_fo *g = (ds_tdt_fo *)ds_facility_clone(&f->base);
    CHECK_OK(ds_facility_set(&g->base, fields[i], values[i], 0, &err), err);
    ds_dataset *other = run(g, b, a, 7, 1);
    const double *m0 = ds_dataset_values(hit, "bal_MY", NULL), *m1 = ds_dataset_values(other, "bal_MY", NULL);
    printf("clean-record cache: %s changed: bal_MY[100] %.9g -> %.9g\n", fields[i], m0[100], m1[100]);
    CHECK(m0[100] != m1[100]);
    ds_dataset_free(other);
    ds_facility_destroy(&g->base);
  }
  ds_body heavy = *b;
  heavy.mass_kg *= 1.2;
  ds_dataset *other = run(f, &heavy, a, 7, 1);
  CHECK(ds_dataset_values(other, "tare_MY", NULL)[100] != ds_dataset_values(hit, "tare_MY", NULL)[100]);
  ds_dataset_free(other);
  ds_aero *a2 = ds_aero_clone(a);
  ds_aero_set(a2, "Cmq", -0.03, NULL);
  other = run(f, b, a2, 7, 1);
  CHECK(ds_dataset_values(other, "bal_MY", NULL)[100] != ds_dataset_values(hit, "bal_MY", NULL)[100]);
  ds_dataset_free(other);
  ds_aero_free(a2);
  /* the reference inputs again after the replacements: simulated afresh,
  ** then a hit; both the records the first runs gave */
  ds_dataset *again = run(f, b, a, 7, 1), *again0 = run(f, b, a, 7, 0);
  CHECK(record_diff(hit, again) == 0);
  CHECK(record_diff(ref, again0) == 0);
  ds_dataset_free(ref), ds_dataset_free(hit), ds_dataset_free(again), ds_dataset_free(again0);
  ds_facility_destroy(&f->base);
}

/* The harmonic fits share a basis per time grid, kept in a few slots
** (tdt_reduce.c). Wrong code this catches: a basis reused for another grid
** or ω (the fits below would differ from the first), a slot freed while in
** use or not rebuilt after eviction, rates from the basis that are not
** ds_harmonic_eval's (compared to the bit). */
static void test_harmonic_basis(void) {
  enum { N = 801 };
  static double t[N], x[N], t2[N], rate[N], accel[N];
  for (int k = 0; k < N; k++) {
    t[k] = k / 200.0, t2[k] = k / 250.0;
    x[k] = 0.07 + 0.17 * sin(2 * M_PI * 2 * t[k] + 0.3) + 0.01 * cos(2 * M_PI * 6 * t[k]) + 1e-3 * sin(0.37 * k * k);
  }
  const double w = 2 * M_PI * 2;
  double first[15], again[15], other[15];
  ds_error err = { 0 };
  CHECK_OK(ds_harmonic_fit(t, x, N, w, 3, first, &err), err);
  /* more grids and ω than there are slots: the first basis is evicted */
  for (int g = 0; g < 6; g++) {
    CHECK_OK(ds_harmonic_fit(t2, x, N - g, w * (1 + 0.1 * g), 2 + g % 3, other, &err), err);
  }
  CHECK_OK(ds_harmonic_fit(t, x, N, w, 3, again, &err), err);
  CHECK(memcmp(first, again, 7 * sizeof *first) == 0);
  /* another ω on the same times: its own basis */
  CHECK_OK(ds_harmonic_fit(t, x, N, w * 1.01, 3, other, &err), err);
  CHECK(other[1] != first[1]);
  /* the fit with rates: the same coefficients, ds_harmonic_eval's rates */
  double coef[15];
  CHECK_OK(ds_harmonic_fit_rates(t, x, N, w, 3, coef, rate, accel, &err), err);
  CHECK(memcmp(first, coef, 7 * sizeof *coef) == 0);
  int same = 1;
  for (int k = 0; k < N; k++) {
    double d[3];
    ds_harmonic_eval(coef, 3, w, t[k], d);
    same &= d[1] == rate[k] && d[2] == accel[k];
  }
  CHECK(same);
  printf("harmonic basis: refit after eviction equal to the bit; rates equal to ds_harmonic_eval's\n");
}

int main(void) {
  ds_body b = capsule();
  ds_aero *a = truth();
  test_harmonic_basis();
  test_clean_cache(&b, a);

  /* 1. Noise-free motion mode: all three methods to 1e-6 relative. */
  ds_tdt_fo *f = ds_tdt_fo_new();
  memset(&f->base.noise, 0, sizeof f->base.noise);
  ds_dataset *ds = run(f, &b, a, 1, 0);
  three r;
  reduce_all(ds, &r);
  for (int m = 0; m < 3; m++) {
    printf("noise-free method %d: Cmq %.10g Cma %.10g\n", m, r.cmq[m], r.cma[m]);
    CHECK_NEAR(r.cmq[m], -0.025, 1e-6, 0);
    CHECK_NEAR(r.cma[m], -0.17, 1e-6, 0);
  }
  ds_dataset_free(ds);

  /* 2. Pivot ahead of the CG, balance centre elsewhere: gravity and inertia
  ** now load the balance heavily; tare and transfer to the CG must still
  ** give the truth. */
  ds_error err = { 0 };
  CHECK_OK(ds_facility_set(&f->base, "pivot", b.cg_m[0] + 0.02, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "balance.station", b.cg_m[0] - 0.03, 0, &err), err);
  ds = run(f, &b, a, 1, 0);
  reduce_all(ds, &r);
  for (int m = 0; m < 3; m++) {
    printf("offset pivot, method %d: Cmq %.10g Cma %.10g\n", m, r.cmq[m], r.cma[m]);
    CHECK_NEAR(r.cmq[m], -0.025, 1e-6, 0);
    CHECK_NEAR(r.cma[m], -0.17, 1e-6, 0);
  }
  ds_dataset_free(ds);

  /* 3. Tare check: a wind-off record reduced as if it were wind-on must give
  ** zero aerodynamics within its noise. Default noise, offset pivot (large
  ** gravity and inertia loads). */
  ds_tdt_fo_default_noise(&f->base.noise);
  ds_dataset *A = run(f, &b, a, 7, 0), *B = run(f, &b, a, 7, 1);
  static const char *const on[6] = { "bal_FX", "bal_FY", "bal_FZ", "bal_MX", "bal_MY", "bal_MZ" };
  static const char *const off[6] = { "tare_FX", "tare_FY", "tare_FZ", "tare_MX", "tare_MY", "tare_MZ" };
  for (int c = 0; c < 6; c++) {
    double *dst = (double *)ds_dataset_values(A, on[c], &err);
    const double *src = ds_dataset_values(B, off[c], &err);
    memcpy(dst, src, A->nsamples * sizeof *dst);
  }
  CHECK_OK(ds_tdt_fo_reduce(A, &err), err);
  reduce_all(A, &r);
  for (int m = 0; m < 3; m++) {
    printf("wind-off as wind-on, method %d: Cmq %.3g ± %.3g, Cma %.3g\n", m, r.cmq[m], r.se[m], r.cma[m]);
    /* zero aerodynamics within the noise: 4 standard errors (a 1-in-16 000
    ** chance each for an honest bound), for damping and stiffness alike */
    printf("  Cma %.3g = %.2f std errors\n", r.cma[m], r.cma[m] / r.se_a[m]);
    CHECK(fabs(r.cmq[m]) < 4 * r.se[m]);
    CHECK(fabs(r.cma[m]) < 4 * r.se_a[m]);
  }
  /* ... and without the tare (the wind-off record replaced by zeros) the
  ** inertia and gravity leak into the coefficients. */
  for (int c = 0; c < 6; c++) memset((double *)ds_dataset_values(A, off[c], &err), 0, A->nsamples * sizeof(double));
  CHECK_OK(ds_tdt_fo_reduce(A, &err), err);
  reduce_all(A, &r);
  printf("wind-off, untared: Cma %.4g (inertia + gravity seen as stiffness)\n", r.cma[0]);
  CHECK(fabs(r.cma[0]) > 0.01);
  ds_dataset_free(A);
  ds_dataset_free(B);

  /* 4. Whole cycles only: 8.5 cycles are trimmed (noted) or refused. */
  memset(&f->base.noise, 0, sizeof f->base.noise);
  CHECK_OK(ds_facility_set(&f->base, "cycles", 8.5, 0, &err), err);
  ds = run(f, &b, a, 1, 0);
  sid_fo_opts o;
  sid_fo_opts_default(&o);
  o.trim = 0;
  sid_estimate e;
  sid_estimate_init(&e, "integration");
  CHECK(sid_fo_integration(ds, &o, &e, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "whole cycles") != NULL);
  o.trim = 1;
  sid_estimate_init(&e, "integration");
  CHECK_OK(sid_fo_integration(ds, &o, &e, &err), err);
  CHECK(strstr(e.message, "trimmed") != NULL);
  CHECK_NEAR(param(&e, "Cmq"), -0.025, 1e-6, 0);
  sid_estimate_clear(&e);
  ds_dataset_free(ds);
  /* A frequency whose period is not a whole number of samples. */
  CHECK_OK(ds_facility_set(&f->base, "cycles", 8, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "frequency", 2.37, 0, &err), err);
  ds = run(f, &b, a, 1, 0);
  reduce_all(ds, &r);
  for (int m = 0; m < 3; m++) {
    printf("2.37 Hz, method %d: Cmq %.10g Cma %.10g\n", m, r.cmq[m], r.cma[m]);
    CHECK_NEAR(r.cmq[m], -0.025, 1e-6, 0);
    CHECK_NEAR(r.cma[m], -0.17, 1e-6, 0);
  }
  ds_dataset_free(ds);
  CHECK_OK(ds_facility_set(&f->base, "frequency", 2, 0, &err), err);

  /* 5. Torque mode, noise-free: the motion responds to the drive; the
  ** reductions still return the truth to integration precision. */
  f->mode = DS_FO_TORQUE;
  CHECK_OK(ds_facility_set(&f->base, "pivot", NAN, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "balance.station", NAN, 0, &err), err);
  ds = run(f, &b, a, 1, 0);
  reduce_all(ds, &r);
  for (int m = 0; m < 3; m++) {
    printf("torque mode noise-free, method %d: Cmq %.10g Cma %.10g\n", m, r.cmq[m], r.cma[m]);
    CHECK_NEAR(r.cmq[m], -0.025, 1e-6, 0);
    CHECK_NEAR(r.cma[m], -0.17, 1e-6, 0);
  }
  ds_dataset_free(ds);

  /* With the pivot 2 cm ahead of the CG gravity (cos θ) makes the torque-
  ** mode motion slightly non-sinusoidal: regression and integration still
  ** return the truth (they use the measured motion / whole cycles), the
  ** specific point method, which assumes a pure sinusoid, is off by ~1e-4. */
  CHECK_OK(ds_facility_set(&f->base, "pivot", b.cg_m[0] + 0.02, 0, &err), err);
  ds = run(f, &b, a, 1, 0);
  reduce_all(ds, &r);
  printf("torque mode, offset pivot: Cmq %.10g (regression) %.10g (integration) %.10g (specific point)\n", r.cmq[0], r.cmq[1], r.cmq[2]);
  CHECK_NEAR(r.cmq[0], -0.025, 1e-6, 0);
  CHECK_NEAR(r.cmq[1], -0.025, 1e-5, 0);
  CHECK_NEAR(r.cmq[2], -0.025, 1e-3, 0);
  ds_dataset_free(ds);
  CHECK_OK(ds_facility_set(&f->base, "pivot", NAN, 0, &err), err);

  /* 6. Default noise: torque and motion modes agree within their
  ** uncertainties (means of 40 runs each, compared with the standard error
  ** of the difference). */
  ds_tdt_fo_default_noise(&f->base.noise);
  CHECK_OK(ds_facility_set(&f->base, "pivot", NAN, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "balance.station", NAN, 0, &err), err);
  double sum[2] = { 0, 0 }, sum2[2] = { 0, 0 };
  const int nmode = 40;
  for (int mode = 0; mode < 2; mode++) {
    f->mode = mode;
    for (int i = 0; i < nmode; i++) {
      ds = run(f, &b, a, 11, (uint64_t)i);
      reduce_all(ds, &r);
      sum[mode] += r.cmq[0], sum2[mode] += r.cmq[0] * r.cmq[0];
      ds_dataset_free(ds);
    }
  }
  double m0 = sum[0] / nmode, m1 = sum[1] / nmode;
  double v0 = (sum2[0] - nmode * m0 * m0) / (nmode - 1), v1 = (sum2[1] - nmode * m1 * m1) / (nmode - 1);
  double sed = sqrt(v0 / nmode + v1 / nmode);
  printf("motion mean Cmq %.5g, torque mean Cmq %.5g, difference %.3g, its std error %.3g\n", m0, m1, m1 - m0, sed);
  CHECK(fabs(m1 - m0) < 3 * sed);

  /* 7. The yaw axis: the model rolled 90° on the sting. A model whose yaw
  ** derivatives carry the pitch model's values (Cnβ = −Cmα, Cnr = Cmq,
  ** CYβ = −CNα) and no pitch derivatives must give, on the yaw channels,
  ** the pitch run's numbers sample by sample — β = α, r̂ = −q̂, Cn = −Cm,
  ** CY = CZ — and so the same regression estimates. A body with Izz ≠ Iyy:
  ** the wind-off record (balance at the CG = pivot, so inertia only) shows
  ** the yaw inertia, tare_MZ(yaw) = −(Izz/Iyy) tare_MY(pitch), and gravity
  ** along the rolled body's y axis, tare_FY(yaw) = tare_FZ(pitch). Catches
  ** a wrong sign or axis in the state, the loads or the body's rotation. */
  {
    ds_body b2 = b;
    b2.inertia[2][2] = 2.6e-3;
    ds_aero *yaw = ds_aero_linear_new();
    ds_aero_set(yaw, "CA", 1.05, NULL);
    ds_aero_set(yaw, "CYb", 0.1, NULL);
    ds_aero_set(yaw, "Cnb", 0.17, NULL);
    ds_aero_set(yaw, "Cnr", -0.025, NULL);
    memset(&f->base.noise, 0, sizeof f->base.noise);
    f->mode = DS_FO_MOTION;
    ds_dataset *P = run(f, &b2, a, 3, 0);
    CHECK_OK(ds_facility_set(&f->base, "axis", DS_TDT_AXIS_YAW, 0, &err), err);
    ds_dataset *Y = run(f, &b2, yaw, 3, 0);
    CHECK(strcmp(ds_dataset_get_text(Y, "axis"), "yaw") == 0);
    const double *al = ds_dataset_values(P, "alpha", &err), *qh = ds_dataset_values(P, "qhat", &err);
    const double *Cm = ds_dataset_values(P, "Cm", &err), *CZ = ds_dataset_values(P, "CZ", &err);
    const double *be = ds_dataset_values(Y, "beta", &err), *rh = ds_dataset_values(Y, "rhat", &err);
    const double *Cn = ds_dataset_values(Y, "Cn", &err), *CY = ds_dataset_values(Y, "CY", &err);
    const double *Cmy = ds_dataset_values(Y, "Cm", &err);
    const double *tMY = ds_dataset_values(P, "tare_MY", &err), *tMZ = ds_dataset_values(Y, "tare_MZ", &err);
    const double *tFZ = ds_dataset_values(P, "tare_FZ", &err), *tFY = ds_dataset_values(Y, "tare_FY", &err);
    CHECK(al && qh && Cm && CZ && be && rh && Cn && CY && Cmy && tMY && tMZ && tFZ && tFY);
    double worst[6] = { 0 }, scale_cm = 0, scale_m = 0, scale_f = 0;
    for (size_t k = 0; k < P->nsamples; k++) {
      scale_cm = fmax(scale_cm, fabs(Cm[k]));
      scale_m = fmax(scale_m, fabs(tMY[k]));
      scale_f = fmax(scale_f, fabs(tFZ[k]));
    }
    for (size_t k = 0; k < P->nsamples; k++) {
      worst[0] = fmax(worst[0], fabs(be[k] - al[k]));
      worst[1] = fmax(worst[1], fabs(rh[k] + qh[k]));
      worst[2] = fmax(worst[2], fabs(Cn[k] + Cm[k]) / scale_cm);
      worst[3] = fmax(worst[3], fabs(CY[k] - CZ[k]) / scale_cm);
      worst[4] = fmax(worst[4], fabs(tMZ[k] + 2.6 / 2.2 * tMY[k]) / scale_m);
      worst[5] = fmax(worst[5], fabs(tFY[k] - tFZ[k]) / scale_f);
    }
    printf("yaw axis: max |beta - alpha| %.3g, |rhat + qhat| %.3g, |Cn + Cm|/max %.3g, |CY - CZ|/max %.3g, "
           "inertia %.3g, gravity %.3g\n", worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]);
    /* the same arithmetic on the same numbers, up to rounding in the
    ** rotations and the tare difference */
    for (int i = 0; i < 6; i++) CHECK(worst[i] < 1e-10);
    double pitch_moment_in_yaw = 0;
    for (size_t k = 0; k < Y->nsamples; k++) pitch_moment_in_yaw = fmax(pitch_moment_in_yaw, fabs(Cmy[k]));
    CHECK(pitch_moment_in_yaw < 1e-10 * scale_cm);   /* no pitching moment on a yawing model */
    sid_estimate ey;
    sid_regression_options ro;
    sid_regression_defaults(&ro);
    sid_estimate_init(&ey, "regression");
    const ds_dataset *Yc = Y;
    CHECK_OK(sid_regression(&Yc, 1, "Cn ~ 1 + beta + rhat", &ro, &ey, &err), err);
    printf("yaw axis regression: Cnb %.10g Cnr %.10g\n", param(&ey, "Cnb"), param(&ey, "Cnr"));
    CHECK_NEAR(param(&ey, "Cnb"), 0.17, 1e-6, 0);
    CHECK_NEAR(param(&ey, "Cnr"), -0.025, 1e-6, 0);
    sid_estimate_clear(&ey);
    /* torque mode rolled: the drive swings Izz, trimmed to the same motion */
    f->mode = DS_FO_TORQUE;
    ds_dataset *T = run(f, &b2, yaw, 3, 0);
    const ds_dataset *Tc = T;
    sid_estimate_init(&ey, "regression");
    CHECK_OK(sid_regression(&Tc, 1, "Cn ~ 1 + beta + rhat", &ro, &ey, &err), err);
    printf("yaw axis, torque mode: Cnb %.10g Cnr %.10g\n", param(&ey, "Cnb"), param(&ey, "Cnr"));
    CHECK_NEAR(param(&ey, "Cnb"), 0.17, 1e-6, 0);
    CHECK_NEAR(param(&ey, "Cnr"), -0.025, 1e-6, 0);
    sid_estimate_clear(&ey);
    ds_dataset_free(T);
    f->mode = DS_FO_MOTION;
    CHECK_OK(ds_facility_set(&f->base, "axis", DS_TDT_AXIS_PITCH, 0, &err), err);
    ds_dataset_free(P);
    ds_dataset_free(Y);
    ds_aero_free(yaw);
  }

  /* The 250-run bias and coverage of the three methods:
  ** tests/c/test_fo_coverage.c. */
  ds_facility_destroy(&f->base);
  ds_aero_free(a);
  return unit_done();
}
