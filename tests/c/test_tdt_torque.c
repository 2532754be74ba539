/*
** test_tdt_torque.c — torque mode reproduces the motion it is asked for: the
** trimmed drive gives a recorded α(t) with the motion mode's mean and
** first-harmonic amplitude (the same anti-alias filter acts on both, so the
** recorded records are compared directly), for a linear model, an offset
** pivot (gravity's cos θ) and a table whose Cmq varies with α — where the
** old drive sizing (mean at 2 α0) showed up as a wrong Cmq. A torque the
** user gives is used as given.
*/
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fo_methods.h"
#include "tdt_fo.h"
#include "unit.h"

#define DEG (M_PI / 180)

static ds_body capsule(void) {
  ds_body b;
  ds_body_init(&b, "Stardust 8-in", 8 * 0.0254, 0.953);
  b.inertia[0][0] = 2.9e-3;
  b.inertia[1][1] = 2.2e-3;
  b.inertia[2][2] = 2.2e-3;
  b.cg_m[0] = -0.30 * 8 * 0.0254;
  return b;
}

/* Mean and first-harmonic amplitude of α over the record's whole cycles
** (n − 1 samples: the last sample repeats the first phase). */
static void moments(const ds_dataset *ds, double f_hz, double *mean, double *amp, double *distortion) {
  ds_error err;
  const double *t = ds_dataset_values(ds, "t", &err), *al = ds_dataset_values(ds, "alpha", &err);
  size_t n = ds->nsamples - 1;
  double m = 0, re = 0, im = 0;
  for (size_t k = 0; k < n; k++) {
    double ph = 2 * M_PI * f_hz * t[k];
    m += al[k], re += al[k] * cos(ph), im += al[k] * sin(ph);
  }
  m /= (double)n, re *= 2.0 / (double)n, im *= 2.0 / (double)n;
  /* rms of what the mean and first harmonic leave: the higher harmonics */
  double r2 = 0;
  for (size_t k = 0; k < n; k++) {
    double ph = 2 * M_PI * f_hz * t[k];
    double d = al[k] - m - re * cos(ph) - im * sin(ph);
    r2 += d * d;
  }
  *mean = m, *amp = hypot(re, im), *distortion = sqrt(r2 / (double)n);
}

static ds_dataset *run(ds_tdt_fo *f, const ds_body *b, const ds_aero *a) {
  ds_run_request rq = { b, a, 1, 0 };
  ds_dataset *ds = NULL;
  ds_error err = { 0 };
  CHECK_OK(ds_facility_run(&f->base, &rq, &ds, &err), err);
  return ds;
}

static double cmq_integration(const ds_dataset *ds) {
  ds_error err = { 0 };
  sid_estimate e;
  sid_estimate_init(&e, "integration");
  CHECK_OK(sid_fo_integration(ds, NULL, &e, &err), err);
  sid_param *p = sid_estimate_find(&e, "Cmq");
  double v = p ? p->value : NAN;
  sid_estimate_clear(&e);
  return v;
}

/* Runs both modes and checks the torque-mode record's mean and amplitude
** against the motion mode's. Returns the two integration-method Cmq. */
static void compare(const char *label, ds_tdt_fo *f, const ds_body *b, const ds_aero *a, double cmq[2]) {
  double mean[2], amp[2], dist[2];
  for (int mode = 0; mode < 2; mode++) {
    f->mode = mode ? DS_FO_TORQUE : DS_FO_MOTION;
    ds_dataset *ds = run(f, b, a);
    if (!ds) return;
    moments(ds, f->frequency, &mean[mode], &amp[mode], &dist[mode]);
    cmq[mode] = cmq_integration(ds);
    double meta = NAN;
    ds_dataset_get_number(ds, "mean_alpha", &meta);
    CHECK(meta == f->mean_alpha);
    ds_dataset_free(ds);
  }
  printf("%s: mean %.12g / %.12g deg, amplitude %.12g / %.12g deg (motion / torque), "
         "torque harmonics %.3g deg rms; Cmq %.6g / %.6g\n",
         label, mean[0] / DEG, mean[1] / DEG, amp[0] / DEG, amp[1] / DEG, dist[1] / DEG, cmq[0], cmq[1]);
  /* The motion mode is the request through the filter (unit DC gain). */
  CHECK_NEAR(mean[0], f->mean_alpha, 1e-12, 0);
  /* The trim stops at 1e-9 A on the periodic orbit; the record adds the
  ** integrator's tolerance (rtol 1e-10). */
  CHECK_NEAR(mean[1], mean[0], 0, 2e-9 * f->amplitude);
  CHECK_NEAR(amp[1], amp[0], 0, 2e-9 * f->amplitude);
}

int main(void) {
  ds_body b = capsule();
  ds_error err = { 0 };
  ds_tdt_fo *f = ds_tdt_fo_new();
  memset(&f->base.noise, 0, sizeof f->base.noise);
  f->mean_alpha = 6 * DEG;
  f->amplitude = 5 * DEG;
  double cmq[2];

  /* 1. Linear model: both modes give the truth. */
  ds_aero *lin = ds_aero_linear_new();
  ds_aero_set(lin, "CA", 1.05, NULL);
  ds_aero_set(lin, "CNa", -0.1, NULL);
  ds_aero_set(lin, "Cma", -0.17, NULL);
  ds_aero_set(lin, "Cmq", -0.025, NULL);
  compare("linear", f, &b, lin, cmq);
  CHECK_NEAR(cmq[1], -0.025, 1e-6, 0);

  /* 2. Pivot 2 cm ahead of the CG: gravity's cos θ is a nonlinearity the
  ** linear prediction misses; the trim takes it out. */
  CHECK_OK(ds_facility_set(&f->base, "pivot", b.cg_m[0] + 0.02, 0, &err), err);
  compare("offset pivot", f, &b, lin, cmq);
  CHECK_OK(ds_facility_set(&f->base, "pivot", NAN, 0, &err), err);

  /* 3. Table with Cmq linear in α: −0.02 at 0°, +0.1 at 20° (6 × 10⁻³ per
  ** degree). For α = α0 + A sin ωt the integration method's damping,
  ** ∫Cmq(α) q² dt / ∫q² dt, is exactly Cmq(α0) = +0.016 when Cmq(α) is
  ** linear (the odd part averages out); at the old 2 α0 it was Cmq(12°) =
  ** +0.052. The torque mode's harmonics move its estimate by about
  ** Cmq′ × (harmonic rms): bounded below. */
  double al[5] = { 0, 5 * DEG, 10 * DEG, 15 * DEG, 20 * DEG };
  double CA[5] = { 1.05, 1.05, 1.05, 1.05, 1.05 }, CN[5], Cm[5], Cq[5];
  for (int i = 0; i < 5; i++) CN[i] = 0.1 * al[i], Cm[i] = -0.17 * al[i], Cq[i] = -0.02 + 0.006 * al[i] / DEG;
  ds_aero *tab = NULL;
  CHECK_OK(ds_aero_table_new(5, al, CA, CN, Cm, Cq, 0, &tab, &err), err);
  compare("table Cmq(alpha)", f, &b, tab, cmq);
  const double cmq_at_mean = -0.02 + 0.006 * 6;
  CHECK_NEAR(cmq[0], cmq_at_mean, 1e-6, 0);
  f->mode = DS_FO_TORQUE;
  ds_dataset *ds = run(f, &b, tab);
  double m = NAN, A = NAN, h = NAN;
  if (ds) moments(ds, f->frequency, &m, &A, &h);
  ds_dataset_free(ds);
  double bound = 3 * 0.006 / DEG * h;
  printf("table: torque Cmq %.6g vs Cmq(alpha0) %.6g, bound %.3g\n", cmq[1], cmq_at_mean, bound);
  CHECK(fabs(cmq[1] - cmq_at_mean) < bound);
  CHECK(fabs(cmq[1] - cmq_at_mean) < 0.1 * fabs(0.052 - cmq_at_mean));

  /* 4. A torque the user gives is not trimmed: a zero mean torque leaves
  ** the model at the equilibrium of the aerodynamic moment, α ≈ 0. */
  CHECK_OK(ds_facility_set(&f->base, "torque_mean", 0, 0, &err), err);
  ds = run(f, &b, lin);
  if (ds) moments(ds, f->frequency, &m, &A, &h);
  printf("given torque_mean = 0: mean %.4g deg\n", m / DEG);
  CHECK(fabs(m) < 0.05 * DEG);
  ds_dataset_free(ds);

  ds_aero_free(tab);
  ds_aero_free(lin);
  ds_facility_destroy(&f->base);
  return unit_done();
}
