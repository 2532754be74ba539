/*
** test_rng.c — the random streams (rng.h): reproducibility and independence
** of the Philox streams, and the ziggurat normal sampler against the normal
** distribution (its constants, its moments, its CDF, its tails), beside the
** Box–Muller sampler it replaces for the forced-oscillation noise.
**
** The draws are from fixed streams, so every statistic below is one
** deterministic number; each bound is the statistic's sampling spread under
** a correct sampler (5 standard errors, or the Kolmogorov–Smirnov critical
** value at α = 1e-3), so a correct sampler passes with that margin and a
** wrong one — a table entry off, a layer's probability off by 1e-3, a lost
** tail, a sign bit reused — fails.
*/
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rng.h"
#include "unit.h"

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double normal_cdf(double x) { return 0.5 * erfc(-x / M_SQRT2); }

/* Moments, Kolmogorov–Smirnov distance and tail counts of n draws. */
static void check_normal(const char *name, double *z, size_t n) {
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  size_t beyond_r = 0, beyond_4 = 0;
  for (size_t i = 0; i < n; i++) {
    double x = z[i];
    CHECK(isfinite(x));
    s1 += x, s2 += x * x, s3 += x * x * x, s4 += x * x * x * x;
    beyond_r += fabs(x) > 3.6541528853610088;
    beyond_4 += fabs(x) > 4;
  }
  double N = (double)n, mean = s1 / N, var = s2 / N - mean * mean, skew = s3 / N, kurt = s4 / N;
  /* standard errors of the sample mean, variance, third and fourth moments
  ** of N(0,1): √(1/N), √(2/N), √(15/N), √(96/N) */
  printf("%s: n %zu mean %.3g var %.6f m3 %.3g m4 %.5f\n", name, n, mean, var, skew, kurt);
  CHECK(fabs(mean) < 5 * sqrt(1 / N));
  CHECK(fabs(var - 1) < 5 * sqrt(2 / N));
  CHECK(fabs(skew) < 5 * sqrt(15 / N));
  CHECK(fabs(kurt - 3) < 5 * sqrt(96 / N));
  /* tails: binomial counts (the ziggurat's tail layer starts at r = 3.654) */
  double p_r = erfc(3.6541528853610088 / M_SQRT2), p_4 = erfc(4 / M_SQRT2);
  printf("%s: |x| > r: %zu (expected %.1f), |x| > 4: %zu (expected %.1f)\n", name, beyond_r, N * p_r, beyond_4, N * p_4);
  CHECK(fabs((double)beyond_r - N * p_r) < 5 * sqrt(N * p_r));
  CHECK(fabs((double)beyond_4 - N * p_4) < 5 * sqrt(N * p_4) + 1);
  /* Kolmogorov–Smirnov: √N D < 1.95 (α = 1e-3) */
  qsort(z, n, sizeof *z, cmp_double);
  double D = 0;
  for (size_t i = 0; i < n; i++) {
    double F = normal_cdf(z[i]);
    D = fmax(D, fmax(fabs(F - (double)i / N), fabs((double)(i + 1) / N - F)));
  }
  printf("%s: Kolmogorov-Smirnov sqrt(n) D = %.3f (1e-3 critical value 1.95)\n", name, sqrt(N) * D);
  CHECK(sqrt(N) * D < 1.95);
}

int main(void) {
  /* The constants close the ziggurat: after 255 layers of area V from the
  ** base up, the top layer's area is V too. With V given to 12 digits and
  ** each step of the recursion well conditioned, it closes to ~1e-9. */
  double top = ds_rng_ziggurat_top_area();
  printf("ziggurat top layer area %.12g (every layer 4.92867323399e-3)\n", top);
  CHECK_NEAR(top, 4.92867323399e-3, 1e-8, 0);

  /* Reproducible, independent streams. */
  enum { NREP = 1000 };
  double a[NREP], b[NREP], c[NREP];
  ds_rng r;
  ds_rng_init_named(&r, 2026, 5, "balance");
  ds_rng_normals(&r, a, NREP);
  /* in pieces: the same sequence, whatever the pieces (whole Philox
  ** blocks, the buffered part of one, both) */
  const size_t pieces[][3] = { { 400, 600, 0 }, { 401, 2, 597 }, { 3, 994, 3 }, { 1, 1, 998 } };
  for (size_t pc = 0; pc < sizeof pieces / sizeof *pieces; pc++) {
    ds_rng_init_named(&r, 2026, 5, "balance");
    memset(b, 0, sizeof b);
    size_t at = 0;
    for (int q = 0; q < 3; q++) ds_rng_normals(&r, b + at, pieces[pc][q]), at += pieces[pc][q];
    CHECK(at == NREP && memcmp(a, b, sizeof a) == 0);
  }
  /* the rejections draw from the auxiliary counters: the main stream's
  ** outputs after 2n normals (two from each output) are its outputs n,
  ** n + 1, ...; and normals 2k, 2k + 1 are the low and high halves of
  ** output k, whatever a rejection drew */
  ds_rng_init_named(&r, 2026, 5, "balance");
  ds_rng_normals(&r, b, 10);
  uint64_t after = ds_rng_u64(&r);
  ds_rng_init_named(&r, 2026, 5, "balance");
  for (int i = 0; i < 5; i++) (void)ds_rng_u64(&r);
  CHECK(ds_rng_u64(&r) == after);
  ds_rng_init_named(&r, 2026, 6, "balance");
  ds_rng_normals(&r, c, NREP);
  int same = 0;
  for (int i = 0; i < NREP; i++) same += a[i] == c[i];
  CHECK(same == 0);

  /* The distribution: 2 million draws from each sampler. */
  const size_t n = 2000000;
  double *z = malloc(n * sizeof *z);
  CHECK(z != NULL);
  if (!z) return unit_done();
  ds_rng_init(&r, 12345, 0, 1);
  ds_rng_normals(&r, z, n);
  check_normal("ziggurat", z, n);
  /* the sign bit and the layer bits are separate: positive and negative
  ** halves the same size within binomial spread, in every layer region */
  ds_rng_init(&r, 12345, 1, 1);
  ds_rng_normals(&r, z, n);
  size_t pos = 0;
  for (size_t i = 0; i < n; i++) pos += z[i] > 0;
  CHECK(fabs((double)pos - 0.5 * (double)n) < 5 * sqrt(0.25 * (double)n));
  /* the two halves of an output are independent draws: the correlation
  ** of normals 2k and 2k + 1, and of 2k + 1 and 2k + 2 (neighbouring
  ** outputs), within 5 standard errors (1/√pairs) of 0, and the signs of a
  ** pair agree half the time */
  double c_in = 0, c_across = 0;
  size_t agree = 0;
  const double pairs = (double)(n / 2);
  for (size_t i = 0; i + 1 < n; i += 2) {
    c_in += z[i] * z[i + 1];
    if (i + 2 < n) c_across += z[i + 1] * z[i + 2];
    agree += (z[i] > 0) == (z[i + 1] > 0);
  }
  printf("ziggurat halves: correlation within an output %.2e, across outputs %.2e (se %.2e); signs agree %zu of %.0f\n",
         c_in / pairs, c_across / pairs, 1 / sqrt(pairs), agree, pairs);
  CHECK(fabs(c_in / pairs) < 5 / sqrt(pairs));
  CHECK(fabs(c_across / pairs) < 5 / sqrt(pairs));
  CHECK(fabs((double)agree - 0.5 * pairs) < 5 * sqrt(0.25 * pairs));
  ds_rng_init(&r, 12345, 0, 2);
  for (size_t i = 0; i < n; i++) z[i] = ds_rng_normal(&r);
  check_normal("Box-Muller", z, n);
  free(z);
  return unit_done();
}
