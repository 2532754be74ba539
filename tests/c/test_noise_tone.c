/*
** test_noise_tone.c — noise.tone is a real sinusoid (noise.h): the phase is
** the integral of 2π f(t) (exact for a linear chirp), the start phase comes
** from the source's stream (per run, reproducible), a tone at or above the
** Nyquist frequency and an under-specified tone are errors, and on the TDT
** channels it is attached to (q, balance, encoder) its line appears in the
** spectrum of the corrupted channel at the right frequency with amplitude
** `amplitude` × the signal.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "noise.h"
#include "tdt_fo.h"
#include "tdt_fto.h"
#include "unit.h"

/* Complex amplitude of the line at f_hz over x[0..n) sampled at rate fs:
** the DFT bin, exact for a whole number of periods in n samples. Returns
** the sinusoid's amplitude (|X| 2/n). */
static double line_amplitude(const double *x, size_t n, double fs, double f_hz) {
  double re = 0, im = 0;
  for (size_t k = 0; k < n; k++) {
    double ph = 2 * M_PI * f_hz * (double)k / fs;
    re += x[k] * cos(ph), im += x[k] * sin(ph);
  }
  return 2 * hypot(re, im) / (double)n;
}

static double mean(const double *x, size_t n) {
  double s = 0;
  for (size_t k = 0; k < n; k++) s += x[k];
  return s / (double)n;
}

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
  ds_aero_set(a, "Cma", -0.17, NULL);
  ds_aero_set(a, "Cmq", -0.025, NULL);
  return a;
}

static ds_noise_source tone(const char *name, double amplitude, double f_hz, double blades, double rpm) {
  ds_noise_source s;
  memset(&s, 0, sizeof s);
  snprintf(s.name, sizeof s.name, "%s", name);
  s.kind = DS_NOISE_TONE;
  s.amplitude = amplitude, s.frequency_hz = f_hz, s.blades = blades, s.rpm = rpm, s.scale = 1;
  return s;
}

static ds_dataset *run_fo(const ds_noise_set *ns, uint64_t idx, ds_error *err, ds_status *st) {
  ds_body b = capsule();
  ds_aero *a = truth();
  ds_tdt_fo *f = ds_tdt_fo_new();
  f->base.noise = *ns;
  ds_run_request rq = { &b, a, 5, idx };
  ds_dataset *ds = NULL;
  *st = ds_facility_run(&f->base, &rq, &ds, err);
  ds_facility_destroy(&f->base);
  ds_aero_free(a);
  return ds;
}

int main(void) {
  ds_error err = { 0 };

  /* 1. Low level, constant frequency: x = 1 → 1 + a sin(φ0 + 2π f t). */
  enum { N = 2000 };
  static double t[N], x[N], fr[N];
  const double fs = 200, a = 0.02;
  for (size_t k = 0; k < N; k++) t[k] = (double)k / fs, x[k] = 1, fr[k] = 13;
  CHECK_OK(ds_noise_tone_apply(a, 0.4, t, fr, N, x, &err), err);
  double worst = 0;
  for (size_t k = 0; k < N; k++) worst = fmax(worst, fabs(x[k] - (1 + a * sin(0.4 + 2 * M_PI * 13 * t[k]))));
  printf("constant tone: max error %.3g\n", worst);
  CHECK(worst < 1e-13);

  /* 2. Linear chirp 5 → 45 Hz: the trapezoidal phase is exact, φ = φ0 +
  ** 2π (f0 t + ½ ḟ t²). A phase from f(t_k)·t_k (the usual mistake) is off
  ** by π ḟ t², about 60 rad at the end. */
  const double f0 = 5, fdot = 40.0 / t[N - 1];
  for (size_t k = 0; k < N; k++) x[k] = 2, fr[k] = f0 + fdot * t[k];
  CHECK_OK(ds_noise_tone_apply(a, 1.1, t, fr, N, x, &err), err);
  worst = 0;
  for (size_t k = 0; k < N; k++) {
    double ph = 1.1 + 2 * M_PI * (f0 * t[k] + 0.5 * fdot * t[k] * t[k]);
    worst = fmax(worst, fabs(x[k] - 2 * (1 + a * sin(ph))));
  }
  printf("chirp tone: max error %.3g\n", worst);
  CHECK(worst < 1e-11);

  /* 3. rpm history through the facility call: blades × rpm / 60 per sample;
  ** the start phase is the first uniform of the named stream. */
  static double rpm[N], y[N], z[N];
  for (size_t k = 0; k < N; k++) rpm[k] = 300 + 50 * t[k], y[k] = z[k] = 1, fr[k] = 4 * rpm[k] / 60;
  ds_noise_source fan = tone("fan_tone", 0.01, 0, 4, 0);
  CHECK_OK(ds_noise_tone_corrupt(&fan, 9, 3, "fan_tone", t, rpm, N, y, &err), err);
  double ph0 = ds_noise_tone_phase(9, 3, "fan_tone");
  CHECK(ph0 >= 0 && ph0 < 2 * M_PI);
  CHECK_OK(ds_noise_tone_apply(0.01, ph0, t, fr, N, z, &err), err);
  worst = 0;
  for (size_t k = 0; k < N; k++) worst = fmax(worst, fabs(y[k] - z[k]));
  CHECK(worst < 1e-12);
  /* another run index: another phase; the same one: the same */
  CHECK(fabs(ds_noise_tone_phase(9, 4, "fan_tone") - ph0) > 1e-6);
  CHECK(ds_noise_tone_phase(9, 3, "fan_tone") == ph0);

  /* 4. Bad specifications and aliasing: errors, x untouched. */
  for (size_t k = 0; k < N; k++) x[k] = 1, fr[k] = k < N - 1 ? 20 : 150;
  CHECK(ds_noise_tone_apply(a, 0, t, fr, N, x, &err) == DS_EINVAL);
  printf("nyquist: %s\n", err.message);
  CHECK(strstr(err.message, "Nyquist") != NULL);
  CHECK(x[N - 2] == 1 && x[0] == 1);
  ds_noise_source bad = tone("q", 0.01, 0, 0, 0);
  CHECK(ds_noise_tone_check(&bad, 1, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "'q'") && strstr(err.message, "frequency"));
  bad = tone("q", 0.01, 30, 4, 0);
  CHECK(ds_noise_tone_check(&bad, 1, &err) == DS_EINVAL);
  bad = tone("q", 0.01, 30, 0, 600);
  CHECK(ds_noise_tone_check(&bad, 1, &err) == DS_EINVAL);
  bad = tone("q", 0.01, 0, 4, 0);
  CHECK(ds_noise_tone_check(&bad, 1, &err) == DS_OK);
  CHECK(ds_noise_tone_check(&bad, 0, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "rpm") != NULL);
  ds_noise_source fixed_rpm = tone("q", 0.01, 0, 4, 600);
  CHECK(ds_noise_tone_check(&fixed_rpm, 0, &err) == DS_OK);

  /* 5. TDT forced oscillation, a tone on q (from blades × rpm): q̄ is
  ** constant, so the line at 4 × 555 / 60 = 37 Hz has amplitude a q̄ to
  ** rounding. 8 cycles at 2 Hz = 4 s: 148 whole periods in 4000 samples. */
  ds_noise_set ns;
  memset(&ns, 0, sizeof ns);
  ds_noise_source tq = tone("q", 0.01, 0, 4, 555);
  CHECK_OK(ds_noise_put(&ns, &tq, &err), err);
  ds_status st;
  ds_dataset *ds = run_fo(&ns, 0, &err, &st);
  CHECK_OK(st, err);
  if (ds) {
    const double *q = ds_dataset_values(ds, "qbar", &err);
    double qbar = NAN;
    ds_dataset_get_number(ds, "qbar", &qbar);
    double A = line_amplitude(q, 4000, 1000, 37);
    printf("q tone: line %.10g Pa, want %.10g Pa; at 36 Hz %.3g Pa\n", A, 0.01 * qbar, line_amplitude(q, 4000, 1000, 36));
    CHECK_NEAR(A, 0.01 * qbar, 1e-9, 0);
    CHECK(line_amplitude(q, 4000, 1000, 36) < 1e-9 * qbar);
    ds_dataset_free(ds);
  }

  /* 6. A tone on the balance: every component is multiplied by the same
  ** 1 + a sin φ, so corrupted / clean − 1 is the sinusoid itself; its line
  ** at 37 Hz is a (a = 0.02) and the wind-off record has another phase. */
  memset(&ns, 0, sizeof ns);
  ds_dataset *clean = run_fo(&ns, 0, &err, &st);
  CHECK_OK(st, err);
  ds_noise_source tb = tone("balance", 0.02, 37, 0, 0);
  CHECK_OK(ds_noise_put(&ns, &tb, &err), err);
  ds = run_fo(&ns, 0, &err, &st);
  CHECK_OK(st, err);
  if (ds && clean) {
    const double *on = ds_dataset_values(ds, "bal_FX", &err), *on0 = ds_dataset_values(clean, "bal_FX", &err);
    const double *off = ds_dataset_values(ds, "tare_FX", &err), *off0 = ds_dataset_values(clean, "tare_FX", &err);
    const double *my = ds_dataset_values(ds, "bal_MY", &err), *my0 = ds_dataset_values(clean, "bal_MY", &err);
    static double r_on[4000], r_off[4000], d_my[4000];
    for (size_t k = 0; k < 4000; k++) {
      r_on[k] = on[k] / on0[k] - 1, r_off[k] = off[k] / off0[k] - 1;
      d_my[k] = my[k] - my0[k];
    }
    double Aon = line_amplitude(r_on, 4000, 1000, 37), Aoff = line_amplitude(r_off, 4000, 1000, 37);
    printf("balance tone: FX ratio line %.10g (wind off %.10g), want 0.02\n", Aon, Aoff);
    CHECK_NEAR(Aon, 0.02, 1e-9, 0);
    CHECK_NEAR(Aoff, 0.02, 1e-9, 0);
    /* the phases of the two records differ (their own streams) */
    CHECK(fabs(r_on[0] - r_off[0]) > 1e-6);
    /* In the corrupted MY itself the line sits at 37 Hz with amplitude
    ** a × mean(MY) (the oscillation's own harmonics move it to 37 ± 2k Hz,
    ** other bins). */
    double Amy = line_amplitude(d_my, 4000, 1000, 37), want = 0.02 * fabs(mean(my0, 4000));
    printf("balance tone: MY line %.10g N m, want %.10g N m\n", Amy, want);
    CHECK_NEAR(Amy, want, 1e-6, 0);
  }
  ds_dataset_free(ds);
  ds_dataset_free(clean);

  /* 7. The encoder: α × (1 + a sin φ). */
  memset(&ns, 0, sizeof ns);
  clean = run_fo(&ns, 2, &err, &st);
  ds_noise_source te = tone("encoder", 0.01, 0, 3, 740);   /* 37 Hz */
  CHECK_OK(ds_noise_put(&ns, &te, &err), err);
  ds = run_fo(&ns, 2, &err, &st);
  CHECK_OK(st, err);
  if (ds && clean) {
    const double *al = ds_dataset_values(ds, "alpha", &err), *al0 = ds_dataset_values(clean, "alpha", &err);
    static double d[4000];
    for (size_t k = 0; k < 4000; k++) d[k] = al[k] - al0[k];
    double A = line_amplitude(d, 4000, 1000, 37), want = 0.01 * fabs(mean(al0, 4000));
    printf("encoder tone: line %.10g rad, want %.10g rad\n", A, want);
    CHECK_NEAR(A, want, 1e-6, 0);
  }
  ds_dataset_free(ds);
  ds_dataset_free(clean);

  /* 8. The TDT has no fan: a blades-only tone, a tone above Nyquist and a
  ** tone on the turbulence source are errors that say so. */
  memset(&ns, 0, sizeof ns);
  ds_noise_source tn = tone("q", 0.01, 0, 4, 0);
  CHECK_OK(ds_noise_put(&ns, &tn, &err), err);
  ds = run_fo(&ns, 0, &err, &st);
  printf("no fan: %s\n", err.message);
  CHECK(st == DS_EINVAL && ds == NULL && strstr(err.message, "rpm"));
  memset(&ns, 0, sizeof ns);
  tn = tone("balance", 0.01, 700, 0, 0);
  CHECK_OK(ds_noise_put(&ns, &tn, &err), err);
  ds = run_fo(&ns, 0, &err, &st);
  printf("above Nyquist: %s\n", err.message);
  CHECK(st == DS_EINVAL && ds == NULL && strstr(err.message, "Nyquist"));
  memset(&ns, 0, sizeof ns);
  tn = tone("turbulence", 0.01, 30, 0, 0);
  CHECK_OK(ds_noise_put(&ns, &tn, &err), err);
  ds = run_fo(&ns, 0, &err, &st);
  printf("turbulence tone: %s\n", err.message);
  CHECK(st == DS_EINVAL && ds == NULL && strstr(err.message, "noise.dryden"));

  /* 9. Free to oscillate: a tone on q, line at a q̄. */
  {
    ds_body b = capsule();
    ds_aero *aero = truth();
    ds_tdt_fto *g = ds_tdt_fto_new();
    memset(&g->base.noise, 0, sizeof g->base.noise);
    ds_noise_source tf = tone("q", 0.01, 25, 0, 0);
    CHECK_OK(ds_noise_put(&g->base.noise, &tf, &err), err);
    ds_run_request rq = { &b, aero, 5, 0 };
    ds_dataset *d = NULL;
    CHECK_OK(ds_facility_run(&g->base, &rq, &d, &err), err);
    if (d) {
      const double *q = ds_dataset_values(d, "qbar", &err);
      double rate = NAN, qbar = NAN;
      ds_dataset_get_number(d, "sample_rate", &rate);
      ds_dataset_get_number(d, "qbar", &qbar);
      size_t n = (size_t)floor((double)(d->nsamples - 1) / rate) * (size_t)rate;   /* whole seconds */
      double A = line_amplitude(q, n, rate, 25);
      printf("fto q tone: line %.10g Pa, want %.10g Pa\n", A, 0.01 * qbar);
      CHECK_NEAR(A, 0.01 * qbar, 1e-9, 0);
    }
    ds_dataset_free(d);
    ds_facility_destroy(&g->base);
    ds_aero_free(aero);
  }
  return unit_done();
}
