/*
** test_turbulence.c — Dryden gust grids: variance, autocorrelation and
** spectrum against the continuous forms within their sampling error;
** reproducibility from the Philox stream; the C¹ interpolation; the
** interval polynomials (ds_turbulence_piece) against the interpolation and
** the signal between grid points against its variance and the Dryden
** spectrum; the TDT's u′/w′ gust pair (ds_gust_generate) against the same
** Dryden u spectrum.
*/
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "turbulence.h"
#include "unit.h"

/* Averaged Hann-windowed periodogram of x (n points, step h) at angular
** frequency w: one-sided PSD per rad/s, averaged over non-overlapping
** segments of length m and over the bins w − Δ .. w + Δ, Δ = 2 bins. */
static double psd_estimate(const double *x, size_t n, double h, size_t m, double w) {
  double *win = malloc(m * sizeof *win), sw2 = 0;
  for (size_t j = 0; j < m; j++) {
    win[j] = 0.5 - 0.5 * cos(2 * M_PI * (double)j / (double)m);
    sw2 += win[j] * win[j];
  }
  double dw = 2 * M_PI / ((double)m * h), sum = 0;
  int count = 0;
  for (int b = -2; b <= 2; b++) {
    double om = w + b * dw, cr = cos(om * h), ci = -sin(om * h);
    for (size_t s = 0; s + m <= n; s += m) {
      double re = 0, im = 0, mean = 0, zr = 1, zi = 0;
      for (size_t j = 0; j < m; j++) mean += x[s + j];
      mean /= (double)m;
      for (size_t j = 0; j < m; j++) {
        double v = (x[s + j] - mean) * win[j];
        re += v * zr;
        im += v * zi;
        double t = zr * cr - zi * ci; /* z *= e^{-i om h}: the DFT phase by rotation */
        zi = zr * ci + zi * cr;
        zr = t;
      }
      sum += h * (re * re + im * im) / (M_PI * sw2);
      count++;
    }
  }
  free(win);
  return sum / count;
}

static void test_statistics(void) {
  ds_dryden_spec spec = { .airspeed_m_s = 20, .intensity = 0.01, .length_m = { 1.0, 0, 0 } };
  double sigma[3], L[3];
  ds_error err;
  CHECK_OK(ds_dryden_resolve(&spec, sigma, L, &err), err);
  CHECK_NEAR(sigma[0], 0.2, 1e-15, 0);
  CHECK_NEAR(L[1], 0.5, 1e-15, 0);
  ds_rng rng;
  ds_rng_init_named(&rng, 7, 0, "turbulence");
  ds_turbulence tb;
  double h = 0.001, T = 2000;
  CHECK_OK(ds_turbulence_generate(&tb, &spec, T, h, NULL, &rng, &err), err);
  size_t n = tb.n;
  for (int c = 0; c < 3; c++) {
    const double *g = tb.g[c];
    double mean = 0, var = 0;
    for (size_t k = 0; k < n; k++) mean += g[k];
    mean /= (double)n;
    for (size_t k = 0; k < n; k++) var += (g[k] - mean) * (g[k] - mean);
    var /= (double)(n - 1);
    /* var(ŝ²)/σ⁴ ≈ (2/T) ∫ρ² dτ over (−∞, ∞): 2τ/T for u (ρ = e^{−|t|/τ}),
    ** and below 4τ/T for v, w (ρ decays more slowly at first). 5 σ bounds. */
    double tau = L[c] / spec.airspeed_m_s, rel_sd = sqrt((c == 0 ? 2 : 4) * tau / T);
    printf("component %d: variance %.6g (Dryden %.6g, rel diff %.3g, sampling sd %.3g)\n", c, var,
           sigma[c] * sigma[c], var / (sigma[c] * sigma[c]) - 1, rel_sd);
    CHECK_NEAR(var, sigma[c] * sigma[c], 5 * rel_sd, 0);
    CHECK_NEAR(mean, 0, 0, 5 * sigma[c] * sqrt(2 * tau / T));
    /* spectrum at frequencies around the corner V/L */
    const double ws[5] = { 3, 10, 20, 50, 100 };
    size_t m = 8192;
    size_t segs = n / m;
    /* 5 adjacent Hann bins ≈ 2.5 independent estimates per segment */
    double sd = 1 / sqrt((double)segs * 2.5);
    for (int i = 0; i < 5; i++) {
      double est = psd_estimate(g, n, h, m, ws[i]), want = ds_dryden_psd(&spec, c, ws[i]);
      printf("  PSD at %5.1f rad/s: %.5g (Dryden %.5g, ratio %.4f, sd %.3f)\n", ws[i], est, want, est / want, sd);
      CHECK_NEAR(est, want, 5 * sd, 0);
    }
  }
  /* u's autocorrelation at lag τ is e^{−1} */
  {
    const double *g = tb.g[0];
    size_t lag = (size_t)lround(L[0] / spec.airspeed_m_s / h);
    double c0 = 0, c1 = 0;
    for (size_t k = 0; k + lag < n; k++) c0 += g[k] * g[k], c1 += g[k] * g[k + lag];
    CHECK_NEAR(c1 / c0, exp(-1.0), 0, 0.03);
  }
  ds_turbulence_free(&tb);
}

static void test_reproducible(void) {
  ds_dryden_spec spec = { .airspeed_m_s = 60, .intensity = 0.007, .length_m = { 0.5, 0, 0 } };
  ds_error err;
  ds_turbulence a, b, c;
  ds_rng r1, r2, r3;
  ds_rng_init_named(&r1, 42, 3, "turbulence");
  ds_rng_init_named(&r2, 42, 3, "turbulence");
  ds_rng_init_named(&r3, 42, 4, "turbulence");
  CHECK_OK(ds_turbulence_generate(&a, &spec, 2, 0.001, NULL, &r1, &err), err);
  CHECK_OK(ds_turbulence_generate(&b, &spec, 2, 0.001, NULL, &r2, &err), err);
  CHECK_OK(ds_turbulence_generate(&c, &spec, 2, 0.001, NULL, &r3, &err), err);
  CHECK(a.n == b.n);
  int same = 1, differs = 0;
  for (int i = 0; i < 3; i++) {
    same &= memcmp(a.g[i], b.g[i], a.n * sizeof(double)) == 0;
    differs |= memcmp(a.g[i], c.g[i], a.n * sizeof(double)) != 0;
  }
  CHECK(same);
  CHECK(differs);
  /* interpolation passes through the grid and its derivative matches a
  ** finite difference of itself (C¹ cubic) */
  double g0[3], d0[3], gp[3], gm[3], dd[3];
  ds_turbulence_sample(&a, 0.5, g0, d0);
  CHECK_NEAR(g0[0], a.g[0][501], 1e-12, 1e-15);
  double t = 0.50037, e = 1e-7;
  ds_turbulence_sample(&a, t + e, gp, dd);
  ds_turbulence_sample(&a, t - e, gm, dd);
  ds_turbulence_sample(&a, t, g0, d0);
  for (int i = 0; i < 3; i++) CHECK_NEAR((gp[i] - gm[i]) / (2 * e), d0[i], 1e-5, 1e-6);
  /* bad specs */
  ds_dryden_spec bad = spec;
  bad.length_m[0] = 0;
  ds_turbulence_free(&c); /* generate starts from an empty grid: release c's first */
  CHECK(ds_turbulence_generate(&c, &bad, 1, 0.001, NULL, &r3, &err) == DS_EINVAL);
  ds_turbulence_free(&a);
  ds_turbulence_free(&b);
  ds_turbulence_free(&c);
}

/* The TDT's pair: each series has the Dryden u variance and spectrum (the
** same estimates and 5 σ bounds as above), and the two are uncorrelated
** (sample correlation of independent AR(1) series with lag-1 coefficient a:
** sd ≈ √((1 + a²)/((1 − a²) n))). */
static void test_gust_pair(void) {
  const double V = 20, intensity = 0.01, L = 1.0, h = 0.001, T = 2000;
  ds_dryden_spec spec = { .airspeed_m_s = V, .intensity = intensity, .length_m = { L, 0, 0 } };
  size_t n = (size_t)(T / h);
  double *u = malloc(n * sizeof *u), *w = malloc(n * sizeof *w);
  ds_rng rng;
  ds_rng_init_named(&rng, 11, 0, "turbulence");
  ds_gust_generate(&rng, intensity, V, L, h, n, u, w);
  double sigma = intensity * V, tau = L / V, rel_sd = sqrt(2 * tau / T);
  const double *g[2] = { u, w };
  double cuw = 0, cuu = 0, cww = 0;
  for (int c = 0; c < 2; c++) {
    double var = 0;
    for (size_t k = 0; k < n; k++) var += g[c][k] * g[c][k];
    var /= (double)n;
    printf("gust pair %c: variance %.6g (Dryden %.6g, sampling sd %.3g)\n", "uw"[c], var, sigma * sigma, rel_sd);
    CHECK_NEAR(var, sigma * sigma, 5 * rel_sd, 0);
    size_t m = 8192;
    double sd = 1 / sqrt((double)(n / m) * 2.5);
    const double ws[3] = { 3, 20, 100 };
    for (int i = 0; i < 3; i++) {
      double est = psd_estimate(g[c], n, h, m, ws[i]), want = ds_dryden_psd(&spec, 0, ws[i]);
      printf("  PSD at %5.1f rad/s: %.5g (Dryden %.5g, ratio %.4f, sd %.3f)\n", ws[i], est, want, est / want, sd);
      CHECK_NEAR(est, want, 5 * sd, 0);
    }
  }
  for (size_t k = 0; k < n; k++) cuw += u[k] * w[k], cuu += u[k] * u[k], cww += w[k] * w[k];
  double a = exp(-h / tau), rho_sd = sqrt((1 + a * a) / ((1 - a * a) * (double)n));
  printf("gust pair: correlation u,w %.4g (sd %.3g)\n", cuw / sqrt(cuu * cww), rho_sd);
  CHECK_NEAR(cuw / sqrt(cuu * cww), 0, 0, 5 * rho_sd);
  /* no turbulence: zeros */
  ds_gust_generate(&rng, 0, V, L, h, 10, u, w);
  CHECK(u[9] == 0 && w[0] == 0);
  free(u);
  free(w);
}

/* ds_turbulence_piece: the interval's polynomial is the interpolation of
** ds_turbulence_sample (to rounding), with non-trivial axes; continuous in
** value and slope from one interval to the next; and the signal between
** the grid points (sampled 4 times an interval, as a flight's stages see
** it) has the variance the Catmull–Rom weights give from the continuous
** autocorrelation, and the Dryden spectrum. */
static void test_pieces(void) {
  ds_dryden_spec spec = { .airspeed_m_s = 20, .intensity = 0.01, .length_m = { 1.0, 0, 0 } };
  const double axes[3][3] = { { -1, 0, 0 }, { 0, 0.6, 0.8 }, { 0, -0.8, 0.6 } };
  double sigma[3], L[3];
  ds_error err;
  CHECK_OK(ds_dryden_resolve(&spec, sigma, L, &err), err);
  ds_rng rng;
  ds_rng_init_named(&rng, 5, 1, "turbulence");
  ds_turbulence tb;
  const double tau_v = L[1] / spec.airspeed_m_s, h = tau_v / 10, T = 1000;
  CHECK_OK(ds_turbulence_generate(&tb, &spec, T, h, axes, &rng, &err), err);
  double worst = 0, worst_rate = 0, jump = 0, jump_rate = 0;
  for (size_t k = 0; k < 2000; k++) {
    ds_turbulence_piece p, q;
    ds_turbulence_piece_at(&tb, k, &p);
    ds_turbulence_piece_at(&tb, k + 1, &q);
    for (int j = 0; j < 8; j++) {
      double t = ((double)k + j / 8.0 + 0.01) * h, g0[3], d0[3], g1[3], d1[3];
      ds_turbulence_sample(&tb, t, g0, d0);
      ds_turbulence_piece_eval(&p, t, g1, d1);
      for (int i = 0; i < 3; i++) {
        worst = fmax(worst, fabs(g1[i] - g0[i]));
        worst_rate = fmax(worst_rate, fabs(d1[i] - d0[i]));
      }
    }
    double te = (double)(k + 1) * h, a[3], da[3], b[3], db[3];
    ds_turbulence_piece_eval(&p, te, a, da);
    ds_turbulence_piece_eval(&q, te, b, db);
    for (int i = 0; i < 3; i++) jump = fmax(jump, fabs(a[i] - b[i])), jump_rate = fmax(jump_rate, fabs(da[i] - db[i]));
  }
  printf("pieces: |piece - sample| %.3g m/s, rate %.3g m/s^2; across the grid points %.3g, rate %.3g\n", worst,
         worst_rate, jump, jump_rate);
  /* rounding: ds_turbulence_sample's s = t/h + 1 − k carries an error of
  ** ~ε t/h (t/h up to 2000 here), times the cubic's terms (~σ = 0.2 m/s);
  ** the rate that over h. 16 ε t/h σ bounds both with room. */
  const double tol = 16 * DBL_EPSILON * 2001 * 0.2;
  CHECK(worst < tol && worst_rate < tol / h && jump < tol && jump_rate < tol / h);
  /* beyond the last interval the last one is continued */
  ds_turbulence_piece last, beyond;
  ds_turbulence_piece_at(&tb, tb.n - 4, &last);
  ds_turbulence_piece_at(&tb, tb.n + 10, &beyond);
  CHECK(memcmp(&last, &beyond, sizeof last) == 0);

  /* between the grid points: the gust along each generated axis */
  size_t nint = tb.n - 4, m = 4 * nint;
  double *x = malloc(m * sizeof *x);
  for (int c = 0; c < 3; c++) {
    for (size_t k = 0; k < nint; k++) {
      ds_turbulence_piece p;
      ds_turbulence_piece_at(&tb, k, &p);
      for (int j = 0; j < 4; j++) {
        double g[3], d[3];
        ds_turbulence_piece_eval(&p, ((double)k + j / 4.0) * h, g, d);
        x[4 * k + (size_t)j] = axes[c][0] * g[0] + axes[c][1] * g[1] + axes[c][2] * g[2];
      }
    }
    double var = 0;
    for (size_t k = 0; k < m; k++) var += x[k] * x[k];
    var /= (double)m;
    /* expected: Σ w_i w_j R((i − j) h) averaged over the 4 phases, R the
    ** continuous autocorrelation (u: σ² e^{−t/τ}; v, w: σ² (1 − t/2τ) e^{−t/τ}) */
    double tau = L[c] / spec.airspeed_m_s, want = 0;
    for (int j = 0; j < 4; j++) {
      double s = j / 4.0, s2 = s * s, s3 = s2 * s;
      double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
      double w[4] = { -h10 / 2, h00 - h11 / 2, h01 + h10 / 2, h11 / 2 };
      for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++) {
          double lag = fabs((double)(a - b)) * h / tau;
          want += w[a] * w[b] * sigma[c] * sigma[c] * exp(-lag) * (c == 0 ? 1 : 1 - lag / 2) / 4;
        }
    }
    double rel_sd = sqrt((c == 0 ? 2 : 4) * tau / T);
    printf("between grid points, component %d: variance %.6g (Catmull-Rom from the Dryden autocorrelation %.6g = "
           "%.4f sigma^2; sampling sd %.3g)\n", c, var, want, want / (sigma[c] * sigma[c]), rel_sd);
    CHECK_NEAR(var, want, 5 * rel_sd, 0);
    size_t seg = 8192;
    double sd = 1 / sqrt((double)(m / seg) * 2.5);
    const double ws[4] = { 3, 10, 20, 50 };
    for (int i = 0; i < 4; i++) {
      double est = psd_estimate(x, m, h / 4, seg, ws[i]), pw = ds_dryden_psd(&spec, c, ws[i]);
      printf("  PSD at %5.1f rad/s: %.5g (Dryden %.5g, ratio %.4f, sd %.3f)\n", ws[i], est, pw, est / pw, sd);
      CHECK_NEAR(est, pw, 5 * sd, 0);
    }
  }
  free(x);
  ds_turbulence_free(&tb);
}

int main(void) {
  test_statistics();
  test_pieces();
  test_gust_pair();
  test_reproducible();
  return unit_done();
}
