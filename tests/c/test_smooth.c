/*
** test_smooth.c — Fourier sine-series smoothing: derivative errors against
** what the Wiener filter promises from the noise it retains, the noise
** estimate, the cutoff across noise levels and record lengths, end points,
** padding of awkward lengths, hand-set cutoffs, the data-set form; and the
** Savitzky–Golay filter (exact on polynomials, noise gain as derived).
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset.h"
#include "rng.h"
#include "savgol.h"
#include "smooth.h"
#include "unit.h"

/* Two tones and a ramp, not aligned with the record: 0.2 sin(2π 0.73 t + 0.3)
** + 0.08 cos(2π 1.91 t) + 0.05 t, and its exact derivatives. */
static const double f1 = 0.73, f2 = 1.91;
static void signal_at(double t, double *s, double *d, double *dd) {
  double w1 = 2 * M_PI * f1, w2 = 2 * M_PI * f2;
  *s = 0.2 * sin(w1 * t + 0.3) + 0.08 * cos(w2 * t) + 0.05 * t;
  *d = 0.2 * w1 * cos(w1 * t + 0.3) - 0.08 * w2 * sin(w2 * t) + 0.05;
  *dd = -0.2 * w1 * w1 * sin(w1 * t + 0.3) - 0.08 * w2 * w2 * cos(w2 * t);
}

typedef struct errs {
  double interior[3], ends[3], all[3];   /* rms error / promised sigma */
  sid_smooth_result res;
} errs;

/* Smooths one noisy record of N samples over 10 s and measures the errors
** against the truth, in units of the sigma the filter promises. Interior:
** 5 % in from each end; ends: the first and last 1 %. */
static int measure(size_t N, double sigma, uint64_t seed, const sid_smooth_options *opt, errs *out) {
  double dt = 10.0 / (double)(N - 1);
  double *z = malloc(N * sizeof *z), *y = malloc(3 * N * sizeof *y), *tr = malloc(3 * N * sizeof *tr);
  ds_rng r;
  ds_rng_init(&r, seed, N, 11);
  for (size_t i = 0; i < N; i++) {
    signal_at((double)i * dt, &tr[i], &tr[N + i], &tr[2 * N + i]);
    z[i] = tr[i] + sigma * ds_rng_normal(&r);
  }
  ds_error err;
  ds_status st = sid_smooth(z, N, dt, opt, y, y + N, y + 2 * N, &out->res, &err);
  CHECK_OK(st, err);
  if (st) return 0;
  const double promise[3] = { out->res.sigma_smooth, out->res.sigma_dot, out->res.sigma_ddot };
  size_t m5 = N / 20, m1 = N / 100 + 1;
  for (int d = 0; d < 3; d++) {
    double si = 0, se = 0, sa = 0;
    size_t ni = 0, ne = 0;
    for (size_t i = 0; i < N; i++) {
      double e = y[d * N + i] - tr[d * N + i];
      sa += e * e;
      if (i >= m5 && i + m5 < N) si += e * e, ni++;
      if (i < m1 || i + m1 >= N) se += e * e, ne++;
    }
    out->interior[d] = sqrt(si / ni) / promise[d];
    out->ends[d] = sqrt(se / ne) / promise[d];
    out->all[d] = sqrt(sa / N) / promise[d];
  }
  free(z);
  free(y);
  free(tr);
  return 1;
}

static void test_promise(void) {
  /* lengths: 2(N−1) fast (501, 2001), padded (10000, 100000) */
  const size_t Ns[] = { 501, 2001, 10000, 100000 };
  const double sig[] = { 1e-4, 1e-3, 1e-2, 3e-2 };
  double worst_int = 0, worst_end = 0, worst_noise = 0;
  for (int a = 0; a < 4; a++) {
    double prev_cut = HUGE_VAL;
    for (int b = 0; b < 4; b++) {
      /* average the error ratios over a few records: one record's rms
      ** error is itself random (a few % for the longest, more for short) */
      int reps = Ns[a] >= 100000 ? 1 : Ns[a] >= 10000 ? 3 : 10;
      double ri[3] = { 0 }, re[3] = { 0 }, cut = 0, noise = 0;
      for (int k = 0; k < reps; k++) {
        errs e;
        if (!measure(Ns[a], sig[b], (uint64_t)(100 * a + 10 * b + k), NULL, &e)) return;
        for (int d = 0; d < 3; d++) ri[d] += e.interior[d] * e.interior[d] / reps, re[d] += e.ends[d] * e.ends[d] / reps;
        cut += e.res.cutoff_hz / reps;
        noise += e.res.noise_std / sig[b] / reps;
      }
      printf("N %6zu sigma %.0e: cutoff %6.2f Hz, noise %.3f sigma, rms error / promised: interior %.2f %.2f %.2f, "
             "ends %.2f %.2f %.2f\n", Ns[a], sig[b], cut, noise, sqrt(ri[0]), sqrt(ri[1]), sqrt(ri[2]), sqrt(re[0]),
             sqrt(re[1]), sqrt(re[2]));
      for (int d = 0; d < 3; d++) {
        /* interior: the filter's promise holds — retained noise explains
        ** the error. The measured rms is itself random: the error is noise
        ** band-limited to the cutoff B, about 2 B T independent values per
        ** record of span T (9 s of interior), so over `reps` records the
        ** ratio scatters by 1/√(2 · 2BT · reps) relative: 4 of those. */
        double dof = 2.0 * cut * 9.0 * reps, tol = 4.0 / sqrt(2.0 * dof);
        CHECK(fabs(sqrt(ri[d]) - 1) < tol);
        if (fabs(log(sqrt(ri[d]))) > worst_int) worst_int = fabs(log(sqrt(ri[d])));
        /* ends (first and last 1 %): the end fits are noisier than the
        ** interior, most for the derivatives of short, nearly noise-free
        ** records (measured up to ~5× for the value, ~13× for the
        ** derivatives; raw end points are worse, test_options_and_errors) */
        CHECK(sqrt(re[d]) < (d == 0 ? 6.0 : 20.0));
        if (sqrt(re[d]) > worst_end) worst_end = sqrt(re[d]);
      }
      CHECK(noise > 0.93 && noise < 1.07);
      if (fabs(noise - 1) > worst_noise) worst_noise = fabs(noise - 1);
      /* the cutoff keeps the signal (both tones), stays below Nyquist, and
      ** falls as the noise rises */
      CHECK(cut > 1.2 * f2);
      CHECK(cut <= 0.5 / (10.0 / (double)(Ns[a] - 1)) + 1e-9);
      CHECK(cut < prev_cut);
      prev_cut = cut;
    }
  }
  printf("worst interior ratio %.2f, worst end ratio %.2f, worst noise estimate error %.1f %%\n", exp(worst_int),
         worst_end, 100 * worst_noise);
}

/* Three signal families for the end-error checks, each with random phases
** and levels per record: two tones + ramp; a chirp 0.3 → 2 Hz over the
** record; a decaying oscillation on an offset. */
static void family_at(int fam, double t, double span, const double *p, double *s, double *d) {
  if (fam == 0) {
    double w1 = 2 * M_PI * 0.7, w2 = 2 * M_PI * 1.9;
    *s = sin(w1 * t + p[0]) + p[2] * sin(w2 * t + p[1]) + p[3] * t;
    *d = w1 * cos(w1 * t + p[0]) + p[2] * w2 * cos(w2 * t + p[1]) + p[3];
  } else if (fam == 1) {
    double rate = 1.7 / span, ph = 2 * M_PI * (0.3 * t + 0.5 * rate * t * t) + p[0];
    *s = sin(ph);
    *d = cos(ph) * 2 * M_PI * (0.3 + rate * t);
  } else {
    double w = 2 * M_PI * 1.3, a = 0.15;
    *s = exp(-a * t) * sin(w * t + p[0]) + p[3];
    *d = exp(-a * t) * (w * cos(w * t + p[0]) - a * sin(w * t + p[0]));
  }
}

/* rms derivative error over the end zones and the interior (5 % in), and
** the figures reported, summed in squares over `reps` records. */
typedef struct end_stats { double actual_end2, reported_end2, actual_int2, reported_int2, cutoff; } end_stats;

static void end_errors(size_t N, double dt, double sigma, int fam, int reps, end_stats *st) {
  memset(st, 0, sizeof *st);
  double *z = malloc(N * sizeof *z), *y = malloc(N * sizeof *y), *d = malloc(N * sizeof *d);
  for (int k = 0; k < reps; k++) {
    ds_rng r;
    ds_rng_init(&r, (uint64_t)k + 1, N, (uint64_t)(30 + fam));
    double p[4] = { 2 * M_PI * ds_rng_uniform(&r), 2 * M_PI * ds_rng_uniform(&r), 0.2 + 0.6 * ds_rng_uniform(&r),
                    0.1 * ds_rng_normal(&r) };
    for (size_t i = 0; i < N; i++) {
      double sv;
      family_at(fam, (double)i * dt, (double)(N - 1) * dt, p, &sv, &d[i]);
      z[i] = sv + sigma * ds_rng_normal(&r);
    }
    sid_smooth_result res;
    ds_error err;
    ds_status s = sid_smooth(z, N, dt, NULL, NULL, y, NULL, &res, &err);
    CHECK_OK(s, err);
    if (s) break;
    size_t m = res.end_samples, m5 = N / 20, ni = 0;
    double se = 0, si = 0;
    for (size_t i = 0; i < m; i++) {
      double e0 = y[i] - d[i], e1 = y[N - 1 - i] - d[N - 1 - i];
      se += e0 * e0 + e1 * e1;
    }
    for (size_t i = m5; i + m5 < N; i++) si += (y[i] - d[i]) * (y[i] - d[i]), ni++;
    st->actual_end2 += se / (2.0 * (double)m) / reps;
    st->reported_end2 += res.sigma_dot_end * res.sigma_dot_end / reps;
    st->actual_int2 += si / (double)ni / reps;
    st->reported_int2 += res.sigma_dot * res.sigma_dot / reps;
    st->cutoff += res.cutoff_hz / reps;
  }
  free(z);
  free(y);
  free(d);
}

static void test_end_error_is_true(void) {
  /* The record that broke it: 0.7 Hz + 1.9 Hz at 100 Hz, noise 0.01, 3001
  ** samples (a whole number of periods of both tones: each sits on one sine
  ** coefficient). The cutoff chain used to stop at the small coefficients
  ** the end treatment leaves at k = 1, 2 — 9.3 Hz or 0.05 Hz depending on
  ** the end pass, ends 26× the reported sigma_dot — while 3000 and 3002
  ** samples gave 6.7 Hz. Now the length does not matter. */
  end_stats a[3];
  const size_t lens[3] = { 3000, 3001, 3002 };
  for (int i = 0; i < 3; i++) {
    end_errors(lens[i], 0.01, 0.01, 0, 8, &a[i]);
    printf("two tones, N %zu: cutoff %.2f Hz, derivative rms ends %.3f (reported %.3f), interior %.3f (reported %.3f)\n",
           lens[i], a[i].cutoff, sqrt(a[i].actual_end2), sqrt(a[i].reported_end2), sqrt(a[i].actual_int2),
           sqrt(a[i].reported_int2));
  }
  for (int i = 0; i < 3; i++) {
    CHECK(a[i].cutoff / a[0].cutoff > 0.75 && a[i].cutoff / a[0].cutoff < 1.33);   /* was 1.4× up or 100× down */
    /* ends: a few times the interior (one-sided support), not 26× */
    CHECK(sqrt(a[i].actual_end2 / a[i].actual_int2) < 5);
  }
  /* Many lengths (fast, padded, whole-period), noise levels and signals:
  ** the reported end error is the actual one within the bootstrap's
  ** accuracy (smooth.c: 0.5–1.4× measured; 10 records per case, so the
  ** ratio itself scatters by ~10 %). */
  const size_t Ns[] = { 501, 1001, 2999, 3001, 4097, 8000 };
  const double sig[] = { 1e-3, 3e-2 };
  double lo = HUGE_VAL, hi = 0;
  for (int fam = 0; fam < 3; fam++)
    for (int a2 = 0; a2 < 6; a2++)
      for (int b = 0; b < 2; b++) {
        end_stats e;
        end_errors(Ns[a2], 0.01, sig[b], fam, 10, &e);
        double ratio = sqrt(e.actual_end2 / e.reported_end2);
        lo = fmin(lo, ratio), hi = fmax(hi, ratio);
        if (!(ratio > 0.4 && ratio < 1.7))
          printf("family %d, N %zu, sigma %g: end actual / reported %.3f\n", fam, Ns[a2], sig[b], ratio);
        CHECK(ratio > 0.4 && ratio < 1.7);
      }
  printf("end error actual / reported over 36 cases: %.3f … %.3f\n", lo, hi);
}

static void test_noise_free_and_pure_noise(void) {
  size_t N = 2001;
  double dt = 0.005;
  double *z = malloc(N * sizeof *z), *y = malloc(3 * N * sizeof *y);
  double maxe[3] = { 0 };
  for (size_t i = 0; i < N; i++) {
    double s, d, dd;
    signal_at((double)i * dt, &s, &d, &dd);
    z[i] = s;
  }
  sid_smooth_result res;
  ds_error err;
  CHECK_OK(sid_smooth(z, N, dt, NULL, y, y + N, y + 2 * N, &res, &err), err);
  for (size_t i = 0; i < N; i++) {
    double tr[3];
    signal_at((double)i * dt, &tr[0], &tr[1], &tr[2]);
    for (int d = 0; d < 3; d++)
      if (fabs(y[d * N + i] - tr[d]) > maxe[d]) maxe[d] = fabs(y[d * N + i] - tr[d]);
  }
  printf("noise-free: max error %.2g, %.2g /s, %.2g /s^2 (signal derivative scale 1, 10, 100); noise %.2g\n",
         maxe[0], maxe[1], maxe[2], res.noise_std);
  /* the error is the end fits' (a quadratic over a few samples of a signal
  ** that is not one), at the end samples: 1e-5 of the value, 1e-3 and 1e-2
  ** of the derivatives' scales */
  CHECK(maxe[0] < 1e-4 && maxe[1] < 1e-2 && maxe[2] < 2.0);
  /* pure noise about a line: nothing stands out, the result is the line */
  ds_rng r;
  ds_rng_init(&r, 4, 0, 12);
  for (size_t i = 0; i < N; i++) z[i] = 1.0 + 0.5 * (double)i * dt + 0.01 * ds_rng_normal(&r);
  CHECK_OK(sid_smooth(z, N, dt, NULL, y, y + N, y + 2 * N, &res, &err), err);
  printf("pure noise: cutoff index %.2f, noise %.4g\n", res.cutoff_index, res.noise_std);
  /* What opens the filter on pure noise is the trend's end error: the end
  ** samples' noise δ ~ σ is a step in the odd extension, coefficients
  ** 2δ/(πk) against a floor σ_b = σ √(2/n'), significant up to k ≈
  ** (2/π)(δ/σ)√(n'/2)/√(2 ln n' + 10), i.e. k ≈ 4 δ/σ here, and k_c = k
  ** (|b_k|/σ_b)^(1/6) a little above: below 16 for δ < 3σ. */
  CHECK(res.cutoff_index < 16.0);
  CHECK_NEAR(res.noise_std, 0.01, 0.1, 0);
  double worst = 0;
  for (size_t i = 0; i < N; i++) worst = fmax(worst, fabs(y[N + i] - 0.5));
  CHECK(worst < 0.05);   /* slope of the line, ±(end-fit noise) */
  free(z);
  free(y);
}

static void test_options_and_errors(void) {
  ds_error err0;
  sid_smooth_options o;
  sid_smooth_defaults(&o);
  o.cutoff_hz = 6.0;
  errs e;
  if (measure(4001, 1e-3, 9, &o, &e)) {
    CHECK_NEAR(e.res.cutoff_hz, 6.0, 1e-12, 0);
    CHECK(isnan(e.res.signal_level));
    for (int d = 0; d < 3; d++) CHECK(e.interior[d] > 0.8 && e.interior[d] < 1.25);
  }
  /* raw end points (SIDPAC's line) are worse at the ends than the end fits */
  sid_smooth_defaults(&o);
  o.end_fit = 0;
  double raw = 0, fit = 0;
  for (int k = 0; k < 10; k++) {
    errs a, b;
    measure(10000, 3e-2, 50 + k, &o, &a);
    measure(10000, 3e-2, 50 + k, NULL, &b);
    raw += a.ends[1] / 10;
    fit += b.ends[1] / 10;
  }
  printf("end error of the derivative / promise: raw end points %.2f, end fits %.2f\n", raw, fit);
  CHECK(fit < raw);
  /* end_errors = 0 skips only the bootstrap: the same smoothed record and
  ** derivatives to the bit, the same interior figures, the end figures NaN */
  {
    size_t n = 1001;
    double *zz = malloc(n * sizeof *zz), *y1 = malloc(3 * n * sizeof *y1), *y2 = malloc(3 * n * sizeof *y2);
    if (zz && y1 && y2) {
      ds_rng rr;
      ds_rng_init(&rr, 77, n, 12);
      for (size_t i = 0; i < n; i++) zz[i] = sin(0.03 * (double)i) + 1e-3 * ds_rng_normal(&rr);
      sid_smooth_result r1, r2;
      sid_smooth_defaults(&o);
      CHECK(sid_smooth(zz, n, 0.01, &o, y1, y1 + n, y1 + 2 * n, &r1, &err0) == DS_OK);
      o.end_errors = 0;
      CHECK(sid_smooth(zz, n, 0.01, &o, y2, y2 + n, y2 + 2 * n, &r2, &err0) == DS_OK);
      CHECK(memcmp(y1, y2, 3 * n * sizeof *y1) == 0);
      CHECK(r1.cutoff_hz == r2.cutoff_hz && r1.sigma_dot == r2.sigma_dot && r1.noise_std == r2.noise_std);
      CHECK(r1.sigma_dot_end > 0 && isnan(r2.sigma_dot_end) && isnan(r2.sigma_smooth_end) && r2.end_samples == 0);
    }
    free(zz);
    free(y1);
    free(y2);
  }
  double z[10] = { 0 }, y[10];
  ds_error err;
  CHECK(sid_smooth(z, 7, 0.1, NULL, y, NULL, NULL, NULL, &err) == DS_EINVAL && strstr(err.message, "at least 8"));
  z[3] = NAN;
  CHECK(sid_smooth(z, 10, 0.1, NULL, y, NULL, NULL, NULL, &err) == DS_EINVAL && strstr(err.message, "sample 4 is nan"));
  z[3] = 0;
  CHECK(sid_smooth(z, 10, 0, NULL, y, NULL, NULL, NULL, &err) == DS_EINVAL);
}

static void test_dataset_form(void) {
  size_t N = 1000;
  ds_dataset *ds = ds_dataset_new(N);
  double *t = ds_dataset_add(ds, "t", "s", NULL), *a = ds_dataset_add(ds, "alpha", "rad", NULL);
  double *q = ds_dataset_add(ds, "qbar", "", NULL);
  for (size_t i = 0; i < N; i++) {
    t[i] = 0.01 * (double)i;
    a[i] = 0.1 * sin(t[i]);
    q[i] = 100 + t[i];
  }
  sid_smooth_result res[2];
  ds_error err;
  const char *names[] = { "alpha", "qbar" };
  CHECK_OK(sid_smooth_channels(ds, names, 2, NULL, res, &err), err);
  const ds_channel *d = ds_dataset_find(ds, "alpha_dot"), *dd = ds_dataset_find(ds, "alpha_ddot");
  CHECK(d && dd && ds_dataset_find(ds, "alpha_smooth"));
  if (d && dd) {
    CHECK(strcmp(d->unit, "rad/s") == 0 && strcmp(dd->unit, "rad/s^2") == 0);
    CHECK_NEAR(d->values[500], 0.1 * cos(5.0), 0, 1e-6);
  }
  CHECK(strcmp(ds_dataset_find(ds, "qbar_dot")->unit, "1/s") == 0);
  CHECK(sid_smooth_channel(ds, "beta", NULL, NULL, &err) == DS_ENOTFOUND && strstr(err.message, "no channel 'beta'"));
  t[10] += 0.003;
  CHECK(sid_smooth_channel(ds, "alpha", NULL, NULL, &err) == DS_EINVAL && strstr(err.message, "not uniform"));
  ds_dataset_free(ds);
}

static void test_savgol(void) {
  size_t n = 300, W = 21;
  double dt = 0.01;
  double *z = malloc(n * sizeof *z), *y = malloc(n * sizeof *y);
  /* exact on a polynomial of the filter's order, ends included */
  for (size_t i = 0; i < n; i++) {
    double t = (double)i * dt;
    z[i] = 1 - 2 * t + 3 * t * t - 0.5 * t * t * t;
  }
  ds_error err;
  double maxe[3] = { 0 };
  for (int d = 0; d < 3; d++) {
    CHECK_OK(sid_savgol(z, n, dt, W, 3, d, y, &err), err);
    for (size_t i = 0; i < n; i++) {
      double t = (double)i * dt;
      double want = d == 0 ? z[i] : d == 1 ? -2 + 6 * t - 1.5 * t * t : 6 - 3 * t;
      maxe[d] = fmax(maxe[d], fabs(y[i] - want));
    }
  }
  CHECK(maxe[0] < 1e-12 && maxe[1] < 1e-9 && maxe[2] < 1e-7);
  /* white noise: output standard deviation = σ × the noise gain */
  ds_rng r;
  ds_rng_init(&r, 8, 0, 13);
  size_t N = 20000;
  double *e = malloc(N * sizeof *e), *o = malloc(N * sizeof *o);
  for (size_t i = 0; i < N; i++) e[i] = ds_rng_normal(&r);
  CHECK_OK(sid_savgol(e, N, dt, W, 3, 1, o, &err), err);
  double s = 0;
  for (size_t i = W; i + W < N; i++) s += o[i] * o[i];
  double gain;
  CHECK_OK(sid_savgol_noise_gain(W, 3, 1, W / 2, dt, &gain, &err), err);
  CHECK_NEAR(sqrt(s / (double)(N - 2 * W)), gain, 0.03, 0);
  double g_end;
  sid_savgol_noise_gain(W, 3, 1, 0, dt, &g_end, &err);
  CHECK(g_end > 3 * gain); /* the off-centre end estimate is much noisier */
  /* argument errors */
  CHECK(sid_savgol(z, n, dt, 20, 3, 0, y, &err) == DS_EINVAL && strstr(err.message, "odd"));
  CHECK(sid_savgol(z, n, dt, 5, 5, 0, y, &err) == DS_EINVAL && strstr(err.message, "order must be"));
  CHECK(sid_savgol(z, n, dt, 5, 2, 3, y, &err) == DS_EINVAL && strstr(err.message, "derivative 3"));
  CHECK(sid_savgol(z, 4, dt, 5, 2, 0, y, &err) == DS_EINVAL && strstr(err.message, "longer than the record"));
  CHECK(sid_savgol(z, 0, dt, 5, 2, 0, y, &err) == DS_EINVAL && strstr(err.message, "empty record"));
  free(z);
  free(y);
  free(e);
  free(o);
}

/* Fourier smoothing against Savitzky–Golay on the same noisy record: the
** global Wiener-filtered series is at least as accurate as a local cubic
** whose window is chosen well for this signal. */
static void test_compare(void) {
  size_t N = 4001;
  double dt = 10.0 / (double)(N - 1), sigma = 1e-2;
  double *z = malloc(N * sizeof *z), *y = malloc(3 * N * sizeof *y), *sg = malloc(N * sizeof *sg);
  ds_rng r;
  ds_rng_init(&r, 21, 0, 14);
  for (size_t i = 0; i < N; i++) {
    double s, d, dd;
    signal_at((double)i * dt, &s, &d, &dd);
    z[i] = s + sigma * ds_rng_normal(&r);
  }
  ds_error err;
  sid_smooth_result res;
  CHECK_OK(sid_smooth(z, N, dt, NULL, y, y + N, y + 2 * N, &res, &err), err);
  double best_sg = HUGE_VAL;
  size_t best_w = 0;
  for (size_t W = 21; W <= 401; W += 20) {
    sid_savgol(z, N, dt, W, 3, 1, sg, &err);
    double s = 0;
    for (size_t i = 0; i < N; i++) {
      double a, d, dd;
      signal_at((double)i * dt, &a, &d, &dd);
      s += (sg[i] - d) * (sg[i] - d);
    }
    if (sqrt(s / N) < best_sg) best_sg = sqrt(s / N), best_w = W;
  }
  double sf = 0;
  for (size_t i = 0; i < N; i++) {
    double a, d, dd;
    signal_at((double)i * dt, &a, &d, &dd);
    sf += (y[N + i] - d) * (y[N + i] - d);
  }
  printf("derivative rms error: Fourier/Wiener %.4g, best Savitzky-Golay (cubic, window %zu) %.4g\n", sqrt(sf / N),
         best_w, best_sg);
  CHECK(sqrt(sf / N) < 1.2 * best_sg);
  free(z);
  free(y);
  free(sg);
}

int main(void) {
  test_end_error_is_true();
  test_promise();
  test_noise_free_and_pure_noise();
  test_options_and_errors();
  test_dataset_form();
  test_savgol();
  test_compare();
  return unit_done();
}
