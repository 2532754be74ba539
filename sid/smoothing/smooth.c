/*
** smooth.c — Fourier sine-series smoothing with a Wiener filter and
** analytic derivatives (smooth.h).
**
** Transforms, with n' the basis length and L = 2n':
**   analysis  b_k = (2/n') Σ_j z̃_j sin(πjk/n') = −Im Z_k / n',
**             Z = real FFT of the odd extension of z̃ (length L);
**   synthesis one real FFT of u = odd(c) + even(d) gives both
**             Σ c_k sin(πjk/n') = −Im U_j / 2 and Σ d_k cos(πjk/n') = Re U_j / 2,
**             so the smoothed signal (c = Φb) and its derivative
**             (d = Φbω) come from one FFT and the second derivative
**             (c = −Φbω²) from another.
** Four real FFTs of length L in all (two analyses for the end-point pass).
*/
#include "smooth.h"

#include <assert.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <kiss_fftr.h>

/* End fits span END_WINDOW × n'/k_c samples (n'/k_c is half a period of the
** cutoff frequency). 2 was the best of 0.5, 1, 2 on two-tone test signals:
** end errors within ~1–2.5× the interior's over N = 500..100000 and noise
** 1e-4..3e-2 of the signal (the longer window averages more noise, the
** quadratic still follows a signal whose content is well below k_c). */
#ifndef END_WINDOW
#define END_WINDOW 2.0
#endif

void sid_smooth_defaults(sid_smooth_options *o) {
  o->cutoff_hz = 0;
  o->end_fit = 1;
  o->end_errors = 1;
}

/* k-th smallest of a (n values; a is reordered): Hoare's selection. */
static double select_kth(double *a, size_t n, size_t k) {
  size_t lo = 0, hi = n - 1;
  while (lo < hi) {
    double pivot = a[lo + (hi - lo) / 2];
    size_t i = lo, j = hi;
    while (i <= j) {
      while (a[i] < pivot) i++;
      while (a[j] > pivot) j--;
      if (i <= j) {
        double t = a[i];
        a[i] = a[j];
        a[j] = t;
        i++;
        if (j == 0) break;
        j--;
      }
    }
    if (k <= j) hi = j;
    else if (k >= i) lo = i;
    else break;
  }
  return a[k];
}

/* C² fade from 1 at x = 0 to 0 at x = 1 (value, slope and curvature zero
** at both ends except the value 1 at 0). */
static double fade(double x) { return 1.0 - x * x * x * (10.0 - 15.0 * x + 6.0 * x * x); }

typedef struct work {
  size_t N, n, np, L;     /* samples, intervals, basis length, FFT length */
  double dt;
  kiss_fftr_cfg cfg;
  double *buf;            /* L */
  kiss_fft_cpx *spec;     /* np + 1 */
  double *b;              /* np + 1 sine coefficients */
  double *tmp;            /* np scratch for the median */
} work;

/* The trend removed before the transform, in sample units x = 0..n: the
** cubic with p(0) = z0, p(n) = z1, p''(0) = g0, p''(n) = g1 (g0 = g1 = 0:
** the straight line). Matching the end curvatures too makes the remainder
** vanish with its second derivative at both ends, so its odd extension is
** C³ and its coefficients fall as 1/k⁵: the coefficients the filter cuts
** then leave no Gibbs-like error at the ends. */
typedef struct trend {
  double z0, beta, g0, g1, n;
} trend;

static trend make_trend(double z0, double z1, double g0, double g1, size_t n) {
  double dn = (double)n;
  trend t = { z0, (z1 - z0) / dn - dn * (2.0 * g0 + g1) / 6.0, g0, g1, dn };
  return t;
}

static double trend_value(const trend *t, double x) {
  return t->z0 + x * (t->beta + x * (0.5 * t->g0 + x * (t->g1 - t->g0) / (6.0 * t->n)));
}
static double trend_slope(const trend *t, double x) {
  return t->beta + x * (t->g0 + x * (t->g1 - t->g0) / (2.0 * t->n));
}
static double trend_curvature(const trend *t, double x) { return t->g0 + (t->g1 - t->g0) * x / t->n; }

/* Sine coefficients of z − trend, with the padding of smooth.h. */
static void analyse(work *w, const double *z, const trend *tr) {
  size_t n = w->n, np = w->np, L = w->L;
  double *u = w->buf;
  u[0] = 0;
  for (size_t j = 1; j < n; j++) u[j] = z[j] - trend_value(tr, (double)j);
  u[n] = 0;
  size_t M = np - n;
  for (size_t m = 1; m < M; m++)
    u[n + m] = (m < n ? -u[n - m] : 0.0) * fade((double)m / (double)M);
  u[np] = 0;
  for (size_t j = 1; j < np; j++) u[L - j] = -u[j];
  kiss_fftr(w->cfg, u, w->spec);
  w->b[0] = 0;
  w->b[np] = 0;
  for (size_t k = 1; k < np; k++) w->b[k] = -w->spec[k].i / (double)np;
}

/* Noise floor and signal model from the coefficients: σ_b², A and k_c. */
static void fit_spectrum(work *w, double *sigma_b2, double *A, double *kc) {
  size_t np = w->np;
  size_t lo = np / 2, cnt = np - lo;
  for (size_t k = lo; k < np; k++) w->tmp[k - lo] = w->b[k] * w->b[k];
  /* white noise: b_k ~ N(0, σ_b²), so b_k² / σ_b² is χ²₁ with median 0.45494;
  ** the median ignores the odd signal harmonic that reaches the top half */
  double med = cnt ? select_kth(w->tmp, cnt, cnt / 2) : 0;
  double s2 = med / 0.454936423119572;
  *sigma_b2 = s2;
  if (!(s2 > 0)) {          /* no noise at all: keep every coefficient */
    *A = NAN;
    *kc = (double)np;
    return;
  }
  /* coefficients that stand out of the noise: above 2 ln np + 10 χ²₁ units,
  ** which np noise coefficients all stay below with probability ~0.999 */
  double thr = (2.0 * log((double)np) + 10.0) * s2;
  /* The level A of the model A/k³ is fitted to the significant
  ** coefficients by the criterion that the filter costs none of them more
  ** than the noise: with Φ_k = 1/(1 + (k/k_c)⁶) the loss (1 − Φ_k)|b_k| ≈
  ** (k/k_c)⁶ |b_k| ≤ σ_b, i.e. k_c ≥ k (|b_k|/σ_b)^(1/6) for each, so
  ** A = σ_b k_c³ = max_k k³ √(|b_k| σ_b). Measured alternatives: a least-
  ** squares fit in log space lies below half the coefficients and cut the
  ** upper tone of a two-tone signal (errors 2–7× the filter's promise); the
  ** envelope A = max |b_k| k³ kept 2.5× the optimal bandwidth (derivative
  ** error 3.7× the best hand-set cutoff); this criterion landed on the best
  ** hand-set cutoff (tests/c/test_smooth.c).
  **
  ** Which significant coefficients count: the chain starts at the strongest
  ** one (the signal's main content, which cannot be chance), takes every
  ** significant one below it, and runs up through significant ones each
  ** within two octaves of the last one kept; so an isolated chance spike or
  ** interference line far above the signal cannot open the filter. (It used
  ** to start at the lowest significant coefficient: on a record holding a
  ** whole number of periods of its tones, the tones sit on single basis
  ** coefficients and the end treatment leaves a few small ones at k = 1, 2,
  ** more than two octaves below — the chain stopped there and the cutoff
  ** collapsed, or the end fits spanned half the record.) */
  size_t kmax = 0;
  double pmax = 0;
  for (size_t k = 1; k < np; k++)
    if (w->b[k] * w->b[k] > pmax) pmax = w->b[k] * w->b[k], kmax = k;
  double amax = 0;
  size_t last = 0;
  if (pmax > thr) {
    last = kmax;
    for (size_t k = 1; k < np; k++) {
      double p = w->b[k] * w->b[k];
      if (!(p > thr)) continue;
      if (k > last && last * 4 < k) break;
      double a = sqrt(sqrt(p) * sqrt(s2)) * (double)k * (double)k * (double)k;
      if (a > amax) amax = a;
      if (k > last) last = k;
    }
  }
  if (last == 0) {          /* nothing but noise about the trend */
    *A = 0;
    *kc = 1;
    return;
  }
  *A = amax;
  double k = cbrt(*A / sqrt(s2));  /* A/k³ = σ_b */
  if (k < 1) k = 1;
  if (k > (double)np) k = (double)np;
  *kc = k;
}

/* Quadratic least-squares fit of z[first .. first+m-1] evaluated at
** sample `at` (on centred abscissae, well conditioned); *curv gets its
** second derivative (per sample²). */
static double end_value(const double *z, size_t first, size_t m, double at, double *curv) {
  double c = (double)first + 0.5 * (double)(m - 1);
  double S[5] = { 0 }, T[3] = { 0 };
  for (size_t i = 0; i < m; i++) {
    double x = (double)(first + i) - c, x2 = x * x;
    S[0] += 1, S[1] += x, S[2] += x2, S[3] += x2 * x, S[4] += x2 * x2;
    T[0] += z[first + i], T[1] += x * z[first + i], T[2] += x2 * z[first + i];
  }
  /* solve the 3×3 normal equations by Cramer's rule (symmetric, m ≥ 5) */
  double a = S[0], b = S[1], cc = S[2], d = S[3], e = S[4];
  double det = a * (cc * e - d * d) - b * (b * e - d * cc) + cc * (b * d - cc * cc);
  *curv = 0;
  if (fabs(det) < 1e-300) return z[first];
  double p0 = (T[0] * (cc * e - d * d) - b * (T[1] * e - d * T[2]) + cc * (T[1] * d - cc * T[2])) / det;
  double p1 = (a * (T[1] * e - d * T[2]) - T[0] * (b * e - d * cc) + cc * (b * T[2] - T[1] * cc)) / det;
  double p2 = (a * (cc * T[2] - T[1] * d) - b * (b * T[2] - T[1] * cc) + T[0] * (b * d - cc * cc)) / det;
  double x = at - c;
  *curv = 2.0 * p2;
  return p0 + p1 * x + p2 * x * x;
}

struct sid_smooth_plan {
  work w;
  double *phi;
  double *est;    /* 3N: the smoothed record and its derivatives */
  double *boot;   /* 3N: a bootstrap replicate's */
  double *zb;     /* N: a bootstrap record */
  double *pilot;  /* 3N: the bootstrap's pilot (twice the cutoff) */
};

/* Standard normal from a 64-bit state (SplitMix64 + Box–Muller; the
** bootstrap only needs a fixed, decent stream, not the facilities' Philox
** streams). */
static double gauss(uint64_t *s) {
  double u[2];
  for (int i = 0; i < 2; i++) {
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    u[i] = ((double)(z >> 11) + 0.5) * 0x1.0p-53;
  }
  return sqrt(-2.0 * log(u[0])) * cos(2.0 * M_PI * u[1]);
}

void sid_smooth_plan_free(sid_smooth_plan *p) {
  if (!p) return;
  kiss_fftr_free(p->w.cfg);
  free(p->w.buf);
  free(p->w.spec);
  free(p->w.b);
  free(p->w.tmp);
  free(p->phi);
  free(p->est);
  free(p->boot);
  free(p->zb);
  free(p->pilot);
  free(p);
}

sid_smooth_plan *sid_smooth_plan_new(size_t N, ds_error *err) {
  if (N < 8) {
    ds_fail(err, DS_EINVAL, "smoothing needs at least 8 samples (got %zu)", N);
    return NULL;
  }
  if (N > (size_t)1 << 29) {
    ds_fail(err, DS_EINVAL, "record of %zu samples is too long to smooth", N);
    return NULL;
  }
  sid_smooth_plan *p = calloc(1, sizeof *p);
  if (!p) goto nomem;
  work *w = &p->w;
  w->N = N;
  w->n = N - 1;
  w->np = (size_t)kiss_fft_next_fast_size((int)w->n);
  if (w->np != w->n) w->np = (size_t)kiss_fft_next_fast_size((int)(w->n + 8 + w->n / 64));
  w->L = 2 * w->np;
  w->cfg = kiss_fftr_alloc((int)w->L, 0, NULL, NULL);
  w->buf = malloc(w->L * sizeof *w->buf);
  w->spec = malloc((w->np + 1) * sizeof *w->spec);
  w->b = malloc((w->np + 1) * sizeof *w->b);
  w->tmp = malloc(w->np * sizeof *w->tmp);
  p->phi = malloc((w->np + 1) * sizeof *p->phi);
  p->est = malloc(3 * N * sizeof *p->est);
  p->boot = malloc(3 * N * sizeof *p->boot);
  p->zb = malloc(N * sizeof *p->zb);
  p->pilot = malloc(3 * N * sizeof *p->pilot);
  if (!w->cfg || !w->buf || !w->spec || !w->b || !w->tmp || !p->phi || !p->est || !p->boot || !p->zb ||
      !p->pilot)
    goto nomem;
  return p;
nomem:
  sid_smooth_plan_free(p);
  ds_fail(err, DS_ENOMEM, "out of memory smoothing %zu samples", N);
  return NULL;
}

size_t sid_smooth_plan_length(const sid_smooth_plan *p) { return p->w.N; }

ds_status sid_smooth(const double *z, size_t N, double dt, const sid_smooth_options *opt, double *smooth,
                     double *dot, double *ddot, sid_smooth_result *res, ds_error *err) {
  sid_smooth_plan *p = sid_smooth_plan_new(N, err);
  if (!p) return err ? err->status : DS_EINVAL;
  ds_status st = sid_smooth_run(p, z, dt, opt, smooth, dot, ddot, res, err);
  sid_smooth_plan_free(p);
  return st;
}

/* One smoothing of z (checked finite) into smooth, dot, ddot (all N long)
** and the filter's figures into res (the end figures are the caller's). */
static void smooth_pass(sid_smooth_plan *plan, const double *z, double dt, const sid_smooth_options *opt,
                        double *smooth, double *dot, double *ddot, sid_smooth_result *res) {
  work w = plan->w;
  size_t N = w.N;
  w.dt = dt;
  double *phi = plan->phi;
  size_t n = w.n, np = w.np;
  double T = (double)np * dt;            /* the basis' half-period span */
  trend tr = make_trend(z[0], z[n], 0, 0, n);
  double sigma_b2 = 0, A = NAN, kc = 1;
  /* The first pass only sets the end fits' window, which a hand-set cutoff
  ** gives directly (the bootstrap's passes save an FFT here). */
  if (!(opt->cutoff_hz > 0 && opt->end_fit && N / 2 >= 7)) {
    analyse(&w, z, &tr);
    fit_spectrum(&w, &sigma_b2, &A, &kc);
  }
  double end_window = 0;
  if (opt->end_fit) {
    /* pass 2: end curvatures from quadratic fits over a window set by the
    ** first pass' cutoff, then the series again. The end values stay the
    ** raw end samples: the fits' values extrapolated to the record's edge
    ** were both noisier and biased (a quadratic over one cutoff period
    ** does not follow a signal with content at a third of the cutoff): on
    ** two tones with random phases over N = 1001…8000 and noise 1e-3…3e-2
    ** the derivative's end error was 1.1–1.5× lower with the raw values;
    ** the fitted curvature still takes the kink out of the odd extension
    ** (smooth.h). */
    double kc_e = opt->cutoff_hz > 0 ? opt->cutoff_hz * 2.0 * T : kc;
    size_t m = (size_t)lround(END_WINDOW * (double)np / (kc_e > 1 ? kc_e : 1));
    if (m < 7) m = 7;
    if (m > N / 2) m = N / 2;
    if (m >= 7) {
      double g0, g1;
      end_value(z, 0, m, 0.0, &g0);
      end_value(z, N - m, m, (double)n, &g1);
      tr = make_trend(z[0], z[n], g0, g1, n);
      end_window = (double)(m - 1) * dt;
      analyse(&w, z, &tr);
      fit_spectrum(&w, &sigma_b2, &A, &kc);
    }
  }
  if (opt->cutoff_hz > 0) {
    kc = opt->cutoff_hz * 2.0 * T;
    A = NAN;
  }
  /* Wiener filter of the model: S²/(S² + σ_b²) with S = σ_b (k_c/k)³ */
  double retained = 0, r1 = 0, r2 = 0;
  phi[0] = 0;
  phi[np] = 0;
  for (size_t k = 1; k < np; k++) {
    double x = (double)k / kc, x3 = x * x * x;
    phi[k] = 1.0 / (1.0 + x3 * x3);
    double om = M_PI * (double)k / T, p2 = phi[k] * phi[k];
    retained += p2;
    r1 += p2 * om * om;
    r2 += p2 * om * om * om * om;
  }
  double *u = w.buf;
  size_t L = w.L;
  if (smooth || dot) {
    u[0] = 0;
    u[np] = 0;
    for (size_t k = 1; k < np; k++) {
      double c = phi[k] * w.b[k], d = c * M_PI * (double)k / T;
      u[k] = c + d;
      u[L - k] = -c + d;
    }
    kiss_fftr(w.cfg, u, w.spec);
    for (size_t j = 0; j < N; j++) {
      if (smooth) smooth[j] = -0.5 * w.spec[j].i + trend_value(&tr, (double)j);
      if (dot) dot[j] = 0.5 * w.spec[j].r + trend_slope(&tr, (double)j) / dt;
    }
  }
  if (ddot) {
    u[0] = 0;
    u[np] = 0;
    for (size_t k = 1; k < np; k++) {
      double om = M_PI * (double)k / T;
      double c = -phi[k] * w.b[k] * om * om;
      u[k] = c;
      u[L - k] = -c;
    }
    kiss_fftr(w.cfg, u, w.spec);
    for (size_t j = 0; j < N; j++) ddot[j] = -0.5 * w.spec[j].i + trend_curvature(&tr, (double)j) / (dt * dt);
  }
  if (res) {
    res->cutoff_index = kc;
    res->cutoff_hz = kc / (2.0 * T);
    res->basis_length = np;
    res->noise_std = sqrt(sigma_b2 * (double)np / 2.0);
    res->signal_level = A;
    res->retained = retained;
    res->sigma_smooth = sqrt(0.5 * sigma_b2 * retained);
    res->sigma_dot = sqrt(0.5 * sigma_b2 * r1);
    res->sigma_ddot = sqrt(0.5 * sigma_b2 * r2);
    res->end_window_s = end_window;
  }
}

/* The end zones of smooth.h: the first and last ceil(N/100) samples. */
static size_t end_zone(size_t N) { return (N + 99) / 100; }

ds_status sid_smooth_run(sid_smooth_plan *plan, const double *z, double dt, const sid_smooth_options *opt,
                         double *smooth, double *dot, double *ddot, sid_smooth_result *res, ds_error *err) {
  assert(plan && z);
  sid_smooth_options defaults;
  if (!opt) {
    sid_smooth_defaults(&defaults);
    opt = &defaults;
  }
  const size_t N = plan->w.N;
  if (!(dt > 0) || !isfinite(dt)) return ds_fail(err, DS_EINVAL, "sample interval must be positive (got %g s)", dt);
  for (size_t i = 0; i < N; i++)
    if (!isfinite(z[i])) return ds_fail(err, DS_EINVAL, "sample %zu is %g; smoothing needs finite values", i + 1, z[i]);
  double *est = plan->est, *boot = plan->boot, *zb = plan->zb;
  sid_smooth_result r;
  smooth_pass(plan, z, dt, opt, est, est + N, est + 2 * N, &r);
  if (smooth) memcpy(smooth, est, N * sizeof *est);
  if (dot) memcpy(dot, est + N, N * sizeof *est);
  if (ddot) memcpy(ddot, est + 2 * N, N * sizeof *est);
  if (!opt->end_errors) {
    r.sigma_smooth_end = r.sigma_dot_end = r.sigma_ddot_end = NAN;
    r.end_samples = 0;
    if (res) *res = r;
    return DS_OK;
  }
  /* The end error, by a parametric bootstrap: a pilot (the record smoothed
  ** with twice the cutoff) plus white noise of the estimated level,
  ** smoothed with the cutoff and end treatment used, 2 to BOOT times; the rms
  ** error against the pilot over the end zones. It holds what the filter's
  ** figures leave out at the ends — the one-sided support, the end samples'
  ** noise carried by the trend, and the end treatment's bias on a signal
  ** like this one — which the interior figures understate by 2–12× there.
  ** The pilot is less smoothed than the result because the result is
  ** nearly a fixed point of the smoother: bootstrapping from it saw almost
  ** none of the bias (1.1–4.5× too small); from the 2× pilot the truth is
  ** 0.5–1.4× the figure over N = 1001…8000, noise 1e-3…3e-2 and three
  ** signal families (tests/c/test_smooth.c) — conservative when the noise
  ** dominates (the pilot's own noise between k_c and 2 k_c is counted as
  ** error). The draws come from a fixed stream: the same record gives the
  ** same figures. */
  enum { BOOT = 8 };
  sid_smooth_options bo = *opt, po = *opt;
  bo.cutoff_hz = r.cutoff_hz;
  po.cutoff_hz = 2 * r.cutoff_hz;
  sid_smooth_result rp;
  double *pilot = plan->pilot;
  smooth_pass(plan, z, dt, &po, pilot, pilot + N, pilot + 2 * N, &rp);
  const size_t m = end_zone(N);
  double sum[3] = { 0, 0, 0 };
  uint64_t state = 0x9E3779B97F4A7C15ull ^ (uint64_t)N;
  /* Replicates: enough for ~128 end samples in all (long records have
  ** wide end zones), 2 to BOOT. */
  int reps = (int)((128 + 2 * m - 1) / (2 * m));
  if (reps < 2) reps = 2;
  if (reps > BOOT) reps = BOOT;
  if (!(r.noise_std > 0)) reps = 1;
  for (int b = 0; b < reps; b++) {
    for (size_t i = 0; i < N; i++) zb[i] = pilot[i] + r.noise_std * gauss(&state);
    sid_smooth_result rb;
    smooth_pass(plan, zb, dt, &bo, boot, boot + N, boot + 2 * N, &rb);
    for (int d = 0; d < 3; d++)
      for (size_t i = 0; i < m; i++) {
        double e0 = boot[d * N + i] - pilot[d * N + i], e1 = boot[d * N + N - 1 - i] - pilot[d * N + N - 1 - i];
        sum[d] += e0 * e0 + e1 * e1;
      }
  }
  double cnt = (double)reps * 2.0 * (double)m;
  r.sigma_smooth_end = sqrt(sum[0] / cnt);
  r.sigma_dot_end = sqrt(sum[1] / cnt);
  r.sigma_ddot_end = sqrt(sum[2] / cnt);
  r.end_samples = m;
  if (res) *res = r;
  return DS_OK;
}

static void derived_unit(char *out, size_t size, const char *unit, const char *per) {
  if (!unit[0] || strcmp(unit, "-") == 0)
    snprintf(out, size, "1/%s", per);
  else
    snprintf(out, size, "%.40s/%s", unit, per);
}

/* One channel with a given plan (NULL: a plan of its own). */
static ds_status smooth_channel(ds_dataset *ds, sid_smooth_plan *plan, const char *name, double dt,
                                const sid_smooth_options *opt, sid_smooth_result *res, ds_error *err) {
  const ds_channel *c = ds_dataset_find(ds, name);
  if (!c) {
    ds_dataset_values(ds, name, err);
    return DS_ENOTFOUND;
  }
  size_t N = ds->nsamples;
  double *out = malloc(3 * N * sizeof *out);
  if (!out) return ds_fail(err, DS_ENOMEM, "out of memory smoothing '%s'", name);
  char unit[DS_NAME_MAX];
  snprintf(unit, sizeof unit, "%s", c->unit);
  ds_status st = plan ? sid_smooth_run(plan, c->values, dt, opt, out, out + N, out + 2 * N, res, err)
                      : sid_smooth(c->values, N, dt, opt, out, out + N, out + 2 * N, res, err);
  if (st) {
    ds_error_prefix(err, "channel '%s': ", name);
    free(out);
    return st;
  }
  char cname[2 * DS_NAME_MAX], cunit[2 * DS_NAME_MAX];
  const char *suffix[] = { "_smooth", "_dot", "_ddot" };
  const char *per[] = { NULL, "s", "s^2" };
  for (int d = 0; d < 3 && !st; d++) {
    if (strlen(name) + strlen(suffix[d]) >= DS_NAME_MAX) {
      st = ds_fail(err, DS_EINVAL, "channel name '%s%s' would be too long", name, suffix[d]);
      break;
    }
    snprintf(cname, sizeof cname, "%s%s", name, suffix[d]);
    if (per[d])
      derived_unit(cunit, sizeof cunit, unit, per[d]);
    else
      snprintf(cunit, sizeof cunit, "%s", unit);
    st = ds_dataset_add_copy(ds, cname, cunit, out + (size_t)d * N, err);
  }
  free(out);
  return st;
}

ds_status sid_smooth_channel(ds_dataset *ds, const char *name, const sid_smooth_options *opt,
                             sid_smooth_result *res, ds_error *err) {
  return sid_smooth_channels(ds, &name, 1, opt, res, err);
}

ds_status sid_smooth_channels(ds_dataset *ds, const char *const *names, size_t count,
                              const sid_smooth_options *opt, sid_smooth_result *res, ds_error *err) {
  assert(ds && (names || count == 0));
  double dt;
  ds_status st = ds_dataset_sample_interval(ds, &dt, err);
  if (st) return st;
  for (size_t i = 0; i < count; i++)
    if (!ds_dataset_find(ds, names[i])) {
      ds_dataset_values(ds, names[i], err);
      return DS_ENOTFOUND;
    }
  sid_smooth_plan *plan = sid_smooth_plan_new(ds->nsamples, err);
  if (!plan) return err ? err->status : DS_EINVAL;
  for (size_t i = 0; i < count && !st; i++) st = smooth_channel(ds, plan, names[i], dt, opt, res ? &res[i] : NULL, err);
  sid_smooth_plan_free(plan);
  return st;
}
