/*
** test_doe_designs.c — checks of the design generators (sid/doe/doe.h) against
** the mathematics and the textbook tables: factorial orthogonality, the
** alias structure of a known fraction and minimum-aberration word length
** patterns, CCD rotatability and orthogonality, Box–Behnken and Plackett–
** Burman tables, Latin-hypercube stratification, D-optimality.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "doe.h"
#include "unit.h"

static doe_factor factors[12];

static void make_factors(size_t k) {
  for (size_t i = 0; i < k; i++) {
    memset(&factors[i], 0, sizeof factors[i]);
    snprintf(factors[i].name, sizeof factors[i].name, "x%zu", i + 1);
    factors[i].low = -1.0 - (double)i;   /* natural ranges differ from coded */
    factors[i].high = 2.0 + (double)i;
  }
}

static doe_common plain(void) {
  doe_common c;
  doe_common_defaults(&c);
  c.randomize = 0;
  return c;
}

/* Max |off-diagonal| and min/max diagonal of X'X for the model matrix. */
static void xtx_stats(const doe_design *d, doe_model_kind kind, double *offmax, double *dmin, double *dmax) {
  doe_model m;
  ds_error err;
  doe_model_build(d->k, kind, &m, &err);
  double *X = malloc(d->n * m.p * sizeof *X);
  doe_model_matrix(&m, d->coded, d->n, X);
  *offmax = 0, *dmin = HUGE_VAL, *dmax = 0;
  for (size_t a = 0; a < m.p; a++)
    for (size_t b = 0; b < m.p; b++) {
      double s = 0;
      for (size_t i = 0; i < d->n; i++) s += X[i * m.p + a] * X[i * m.p + b];
      if (a == b) {
        if (s < *dmin) *dmin = s;
        if (s > *dmax) *dmax = s;
      } else if (fabs(s) > *offmax) *offmax = fabs(s);
    }
  free(X);
  doe_model_free(&m);
}

/* Solves A x = b in place by Gauss-Jordan with partial pivoting (p small). */
static void invert(double *A, size_t p, double *inv) {
  for (size_t i = 0; i < p; i++)
    for (size_t j = 0; j < p; j++) inv[i * p + j] = i == j;
  for (size_t c = 0; c < p; c++) {
    size_t piv = c;
    for (size_t r = c + 1; r < p; r++)
      if (fabs(A[r * p + c]) > fabs(A[piv * p + c])) piv = r;
    for (size_t j = 0; j < p; j++) {
      double t = A[c * p + j]; A[c * p + j] = A[piv * p + j]; A[piv * p + j] = t;
      t = inv[c * p + j]; inv[c * p + j] = inv[piv * p + j]; inv[piv * p + j] = t;
    }
    double d = A[c * p + c];
    for (size_t j = 0; j < p; j++) A[c * p + j] /= d, inv[c * p + j] /= d;
    for (size_t r = 0; r < p; r++)
      if (r != c) {
        double f = A[r * p + c];
        for (size_t j = 0; j < p; j++) A[r * p + j] -= f * A[c * p + j], inv[r * p + j] -= f * inv[c * p + j];
      }
  }
}

/* Spread (max - min) / mean of the scaled prediction variance f'(X'X)^-1 f
** of the quadratic model over `nd` directions at coded radius r. */
static double variance_spread(const doe_design *d, double r, int nd) {
  doe_model m;
  ds_error err;
  doe_model_build(d->k, DOE_MODEL_QUADRATIC, &m, &err);
  size_t p = m.p;
  double *X = malloc(d->n * p * sizeof *X), *M = calloc(p * p, sizeof *M), *Mi = malloc(p * p * sizeof *Mi);
  doe_model_matrix(&m, d->coded, d->n, X);
  for (size_t a = 0; a < p; a++)
    for (size_t b = 0; b < p; b++)
      for (size_t i = 0; i < d->n; i++) M[a * p + b] += X[i * p + a] * X[i * p + b];
  invert(M, p, Mi);
  double lo = HUGE_VAL, hi = 0, sum = 0;
  double x[12], f[128];
  unsigned s = 12345;
  for (int t = 0; t < nd; t++) {
    double norm = 0;
    for (size_t j = 0; j < d->k; j++) {
      s = s * 1103515245u + 12345u;
      x[j] = ((double)(s >> 8) / 16777216.0) - 0.5;
      norm += x[j] * x[j];
    }
    norm = sqrt(norm);
    for (size_t j = 0; j < d->k; j++) x[j] *= r / norm;
    doe_model_row(&m, x, f);
    double v = 0;
    for (size_t a = 0; a < p; a++)
      for (size_t b = 0; b < p; b++) v += f[a] * Mi[a * p + b] * f[b];
    if (v < lo) lo = v;
    if (v > hi) hi = v;
    sum += v;
  }
  free(X), free(M), free(Mi);
  doe_model_free(&m);
  return (hi - lo) / (sum / nd);
}

static void test_full_factorial(void) {
  ds_error err;
  for (size_t k = 2; k <= 6; k++) {
    make_factors(k);
    doe_common c = plain();
    doe_design *d = NULL;
    CHECK_OK(doe_full_factorial(factors, k, &c, &d, &err), err);
    CHECK(d->n == ((size_t)1 << k));
    double off, dmin, dmax;
    xtx_stats(d, DOE_MODEL_INTERACTIONS, &off, &dmin, &dmax);
    CHECK(off == 0.0);                       /* X'X diagonal for the +-1 model matrix */
    CHECK(dmin == (double)d->n && dmax == (double)d->n);
    double ld, eff;
    CHECK_OK(doe_d_efficiency(d, DOE_MODEL_LINEAR, &ld, &eff, &err), err);
    CHECK_NEAR(eff, 100.0, 1e-12, 0);
    /* natural values: coded -1/+1 give low/high exactly */
    CHECK(d->x[0] == factors[0].low && d->x[1 * k] == factors[0].high);
    doe_free(d);
  }
  /* multi-level: 3 x 4 levels, explicit levels for the second factor */
  make_factors(2);
  factors[0].nlevels = 3;
  factors[1].nlevels = 4;
  factors[1].levels_given = 1;
  double lv[4] = { 1, 2, 4, 8 };
  memcpy(factors[1].levels, lv, sizeof lv);
  factors[1].low = 1, factors[1].high = 8;
  doe_common c = plain();
  doe_design *d = NULL;
  CHECK_OK(doe_full_factorial(factors, 2, &c, &d, &err), err);
  CHECK(d->n == 12);
  CHECK(d->x[1] == 1.0 && d->x[3 * 2 + 1] == 2.0 && d->x[11 * 2 + 1] == 8.0);
  CHECK(d->coded[1 * 2] == 0.0 && d->coded[2 * 2] == 1.0);
  doe_free(d);
  /* blocks: 2^3 in two blocks confounds ABC */
  make_factors(3);
  c.blocks = 2;
  CHECK_OK(doe_full_factorial(factors, 3, &c, &d, &err), err);
  CHECK(d->ngen == 1 && strcmp(d->generators[0], "b1=ABC") == 0);
  for (size_t r = 0; r < d->n; r++) {
    double abc = d->coded[r * 3] * d->coded[r * 3 + 1] * d->coded[r * 3 + 2];
    CHECK(d->block[r] == (abc > 0 ? 2 : 1));
  }
  doe_free(d);
  factors[0].nlevels = 3;
  CHECK(doe_full_factorial(factors, 3, &c, &d, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "two-level") != NULL);
}

static void test_fraction_alias(void) {
  ds_error err;
  make_factors(7);
  doe_common c = plain();
  const char *gens[] = { "D=AB", "E=AC", "F=BC", "G=ABC" };
  doe_design *d = NULL;
  CHECK_OK(doe_fractional_factorial(factors, 7, gens, 4, 0, 0, &c, &d, &err), err);
  CHECK(d->n == 8);
  /* every generated column equals its product */
  for (size_t r = 0; r < d->n; r++) {
    const double *x = d->coded + r * 7;
    CHECK(x[3] == x[0] * x[1] && x[4] == x[0] * x[2] && x[5] == x[1] * x[2] && x[6] == x[0] * x[1] * x[2]);
  }
  doe_word g[4], w[15];
  for (int i = 0; i < 4; i++) CHECK_OK(doe_parse_generator(gens[i], 7, &g[i], &err), err);
  doe_defining_relation(g, 4, w);
  size_t wlp[8];
  doe_word_length_pattern(w, 15, 7, wlp);
  /* The 2^(7-4)_III design: 7 words of length 3, 7 of length 4, 1 of 7. */
  CHECK(wlp[3] == 7 && wlp[4] == 7 && wlp[7] == 1 && wlp[5] == 0 && wlp[6] == 0);
  CHECK(doe_resolution(w, 15) == 3);
  /* The defining relation holds in the design: each word's column is +1. */
  for (int i = 0; i < 15; i++) {
    char s[32];
    doe_word_string(w[i], s, sizeof s);
    int holds = 1;
    for (size_t r = 0; r < d->n; r++) {
      double prod = 1;
      for (int j = 0; j < 7; j++)
        if (w[i].mask & (1u << j)) prod *= d->coded[r * 7 + j];
      if (prod != w[i].sign) holds = 0;
    }
    CHECK(holds);
  }
  /* I = ABD: main effect A aliased with BD */
  CHECK(g[0].mask == 0xB);
  doe_free(d);

  /* Minimum-aberration fractions: word length patterns of the literature
  ** (Chen, Sun & Wu 1993; Montgomery Table 8.14). */
  struct { size_t k, runs; size_t a3, a4, a5; } ma[] = {
    { 5, 16, 0, 0, 1 },    /* 2^(5-1)_V  I=ABCDE */
    { 6, 16, 0, 3, 0 },    /* 2^(6-2)_IV */
    { 7, 16, 0, 7, 0 },    /* 2^(7-3)_IV */
    { 8, 16, 0, 14, 0 },   /* 2^(8-4)_IV */
    { 7, 32, 0, 1, 2 },    /* 2^(7-2)_IV I=ABCF=ABDEG=CDEFG */
    { 6, 32, 0, 0, 0 },    /* 2^(6-1)_VI */
    { 9, 16, 4, 14, 8 },   /* 2^(9-5)_III */
    { 8, 32, 0, 3, 4 },    /* 2^(8-3)_IV */
  };
  for (size_t t = 0; t < sizeof ma / sizeof ma[0]; t++) {
    make_factors(ma[t].k);
    CHECK_OK(doe_fractional_factorial(factors, ma[t].k, NULL, 0, ma[t].runs, 0, &c, &d, &err), err);
    if (!d) continue;
    size_t p = d->ngen;
    doe_word gw[8], words[255];
    for (size_t i = 0; i < p; i++) doe_parse_generator(d->generators[i], d->k, &gw[i], &err);
    doe_defining_relation(gw, p, words);
    size_t wl[16];
    doe_word_length_pattern(words, ((size_t)1 << p) - 1, d->k, wl);
    printf("2^(%zu-%zu) in %zu runs: A3=%zu A4=%zu A5=%zu (gens %s ...)\n", ma[t].k, p, d->n, wl[3], wl[4], wl[5],
           d->generators[0]);
    CHECK(d->n == ma[t].runs);
    CHECK(wl[3] == ma[t].a3 && wl[4] == ma[t].a4 && wl[5] == ma[t].a5);
    doe_free(d);
  }
  /* by resolution: 7 factors at resolution IV needs 16 runs */
  make_factors(7);
  CHECK_OK(doe_fractional_factorial(factors, 7, NULL, 0, 0, 4, &c, &d, &err), err);
  CHECK(d && d->n == 16);
  doe_free(d);
  make_factors(5);
  CHECK_OK(doe_fractional_factorial(factors, 5, NULL, 0, 0, 5, &c, &d, &err), err);
  CHECK(d && d->n == 16 && strcmp(d->generators[0], "E=ABCD") == 0);
  doe_free(d);
  /* bad input */
  const char *bad1[] = { "D=AD" }, *bad2[] = { "D=A" }, *bad3[] = { "Q=ABC" }, *bad4[] = { "D=ABC", "E=ABD" };
  make_factors(4);
  CHECK(doe_fractional_factorial(factors, 4, bad1, 1, 0, 0, &c, &d, &err) == DS_EINVAL && strstr(err.message, "own factor"));
  CHECK(doe_fractional_factorial(factors, 4, bad2, 1, 0, 0, &c, &d, &err) == DS_EINVAL && strstr(err.message, "at least two"));
  CHECK(doe_fractional_factorial(factors, 4, bad3, 1, 0, 0, &c, &d, &err) == DS_EINVAL && strstr(err.message, "'Q'"));
  make_factors(5);
  CHECK(doe_fractional_factorial(factors, 5, bad4, 2, 0, 0, &c, &d, &err) == DS_EINVAL && strstr(err.message, "generated factor D"));
  CHECK(doe_fractional_factorial(factors, 5, NULL, 0, 4, 0, &c, &d, &err) == DS_EINVAL && strstr(err.message, "cannot hold"));
  CHECK(doe_fractional_factorial(factors, 5, NULL, 0, 12, 0, &c, &d, &err) == DS_EINVAL && strstr(err.message, "power of two"));
  CHECK(doe_fractional_factorial(factors, 5, NULL, 0, 8, 4, &c, &d, &err) == DS_EINVAL && strstr(err.message, "resolution 4"));
}

static void test_plackett_burman(void) {
  ds_error err;
  static const char row12[] = "++-+++---+-";   /* Plackett & Burman (1946), N = 12 */
  size_t sizes[] = { 8, 12, 16, 20, 24 };
  for (size_t t = 0; t < 5; t++) {
    size_t n = sizes[t], k = n - 1;
    doe_factor *f = calloc(k, sizeof *f);
    for (size_t i = 0; i < k; i++) snprintf(f[i].name, sizeof f[i].name, "f%zu", i + 1), f[i].low = 0, f[i].high = 1;
    doe_common c = plain();
    doe_design *d = NULL;
    CHECK_OK(doe_plackett_burman(f, k, n, &c, &d, &err), err);
    double off, dmin, dmax;
    xtx_stats(d, DOE_MODEL_LINEAR, &off, &dmin, &dmax);
    CHECK(off == 0.0 && dmin == (double)n && dmax == (double)n);   /* orthogonal, balanced */
    if (n == 12) {
      for (size_t j = 0; j < k; j++) CHECK(d->coded[j] == (row12[j] == '+' ? 1.0 : -1.0));
      /* second row: shifted one place right */
      for (size_t j = 0; j < k; j++) CHECK(d->coded[k + j] == (row12[(j + k - 1) % k] == '+' ? 1.0 : -1.0));
      for (size_t j = 0; j < k; j++) CHECK(d->coded[11 * k + j] == -1.0);
    }
    doe_free(d);
    free(f);
  }
}

static void test_ccd(void) {
  ds_error err;
  for (size_t k = 2; k <= 5; k++) {
    make_factors(k);
    doe_common c = plain();
    c.center = 4;
    doe_ccd_options o = { DOE_ALPHA_ROTATABLE, 0, 0, NULL, 0, 0, 0 };
    doe_design *d = NULL;
    CHECK_OK(doe_central_composite(factors, k, &o, &c, &d, &err), err);
    CHECK_NEAR(d->alpha, pow(pow(2.0, (double)k), 0.25), 1e-14, 0);
    CHECK(d->n == ((size_t)1 << k) + 2 * k + 4);
    /* rotatable: equal prediction variance at equal radius */
    double s1 = variance_spread(d, 1.0, 200), s2 = variance_spread(d, d->alpha, 200);
    printf("CCD k=%zu rotatable alpha=%.6f: variance spread at r=1 %.2e, at r=alpha %.2e\n", k, d->alpha, s1, s2);
    CHECK(s1 < 1e-10 && s2 < 1e-10);
    doe_free(d);
    /* face-centred is not rotatable: the check must see the difference */
    o.alpha_kind = DOE_ALPHA_FACE;
    CHECK_OK(doe_central_composite(factors, k, &o, &c, &d, &err), err);
    double sf = variance_spread(d, 1.0, 200);
    CHECK(sf > 1e-3);
    for (size_t r = 0; r < d->n; r++)
      for (size_t j = 0; j < k; j++) CHECK(fabs(d->coded[r * k + j]) <= 1.0);
    doe_free(d);
    /* orthogonal: centred square columns orthogonal */
    o.alpha_kind = DOE_ALPHA_ORTHOGONAL;
    CHECK_OK(doe_central_composite(factors, k, &o, &c, &d, &err), err);
    double maxdot = 0;
    for (size_t a = 0; a < k; a++)
      for (size_t b = a + 1; b < k; b++) {
        double ma = 0, mb = 0, dot = 0;
        for (size_t r = 0; r < d->n; r++) ma += pow(d->coded[r * k + a], 2), mb += pow(d->coded[r * k + b], 2);
        ma /= d->n, mb /= d->n;
        for (size_t r = 0; r < d->n; r++) dot += (pow(d->coded[r * k + a], 2) - ma) * (pow(d->coded[r * k + b], 2) - mb);
        if (fabs(dot) > maxdot) maxdot = fabs(dot);
      }
    CHECK(maxdot < 1e-12);
    doe_free(d);
    /* inscribed: axial points at +-1, core at +-1/alpha */
    o.alpha_kind = DOE_ALPHA_ROTATABLE;
    o.inscribed = 1;
    CHECK_OK(doe_central_composite(factors, k, &o, &c, &d, &err), err);
    double amax = 0;
    for (size_t r = 0; r < d->n; r++)
      for (size_t j = 0; j < k; j++) amax = fmax(amax, fabs(d->coded[r * k + j]));
    CHECK(amax == 1.0);
    CHECK_NEAR(fabs(d->coded[0]), 1.0 / d->alpha, 1e-15, 0);
    CHECK(variance_spread(d, 0.8, 100) < 1e-10);
    doe_free(d);
  }
  /* fractional core: 2^(5-1)_V, alpha = 16^(1/4) = 2 */
  make_factors(5);
  doe_common c = plain();
  c.center = 2;
  doe_ccd_options o = { DOE_ALPHA_ROTATABLE, 0, 0, NULL, 0, 5, 0 };
  doe_design *d = NULL;
  CHECK_OK(doe_central_composite(factors, 5, &o, &c, &d, &err), err);
  CHECK(d->n == 16 + 10 + 2 && d->alpha == 2.0);
  CHECK(variance_spread(d, 1.3, 100) < 1e-10);
  doe_free(d);
  /* blocks: orthogonal blocking with two blocks, 3 centre points each, k = 2: alpha = sqrt(2) */
  make_factors(2);
  c.center = 3;
  c.blocks = 2;
  o = (doe_ccd_options){ DOE_ALPHA_ORTHOGONAL, 0, 0, NULL, 0, 0, 0 };
  CHECK_OK(doe_central_composite(factors, 2, &o, &c, &d, &err), err);
  CHECK_NEAR(d->alpha, sqrt(2.0), 1e-15, 0);
  size_t nb2 = 0;
  for (size_t r = 0; r < d->n; r++) nb2 += d->block[r] == 2;
  CHECK(d->n == 14 && nb2 == 7);
  doe_free(d);
  const char *g3[] = { "D=ABC" };
  make_factors(4);
  c.blocks = 1;
  o = (doe_ccd_options){ DOE_ALPHA_ROTATABLE, 0, 0, g3, 1, 0, 0 };
  CHECK(doe_central_composite(factors, 4, &o, &c, &d, &err) == DS_EINVAL && strstr(err.message, "resolution 4"));
}

static void test_box_behnken(void) {
  ds_error err;
  /* Box & Behnken (1960), 3 factors: the 12 edge midpoints (+-1, +-1, 0),
  ** (+-1, 0, +-1), (0, +-1, +-1) and the centre. */
  static const double bb3[12][3] = {
    { -1, -1, 0 }, { 1, -1, 0 }, { -1, 1, 0 }, { 1, 1, 0 },
    { -1, 0, -1 }, { 1, 0, -1 }, { -1, 0, 1 }, { 1, 0, 1 },
    { 0, -1, -1 }, { 0, 1, -1 }, { 0, -1, 1 }, { 0, 1, 1 },
  };
  make_factors(7);
  doe_common c = plain();
  c.center = 3;
  doe_design *d = NULL;
  CHECK_OK(doe_box_behnken(factors, 3, &c, &d, &err), err);
  CHECK(d->n == 15);
  for (int r = 0; r < 12; r++)
    for (int j = 0; j < 3; j++) CHECK(d->coded[r * 3 + j] == bb3[r][j]);
  for (int r = 12; r < 15; r++) CHECK(d->pt_type[r] == DOE_PT_CENTER && d->coded[r * 3] == 0);
  doe_free(d);
  size_t runs[] = { 0, 0, 0, 12, 24, 40, 48, 56 }, per[] = { 0, 0, 0, 2, 2, 2, 3, 3 };
  for (size_t k = 3; k <= 7; k++) {
    c.center = 0;
    CHECK_OK(doe_box_behnken(factors, k, &c, &d, &err), err);
    CHECK(d->n == runs[k]);
    for (size_t r = 0; r < d->n; r++) {
      size_t nz = 0;
      for (size_t j = 0; j < k; j++) nz += d->coded[r * k + j] != 0;
      CHECK(nz == per[k]);
    }
    /* each factor at +-1 equally often: main effects balanced */
    double off, dmin, dmax;
    xtx_stats(d, DOE_MODEL_LINEAR, &off, &dmin, &dmax);
    CHECK(off == 0.0);
    doe_free(d);
    /* the 4- and 7-factor designs are rotatable (Box & Behnken 1960) */
    if (k == 4 || k == 7) {
      c.center = 3;
      CHECK_OK(doe_box_behnken(factors, k, &c, &d, &err), err);
      CHECK(variance_spread(d, 1.0, 200) < 1e-10);
      doe_free(d);
    }
  }
  /* 7 factors: every pair of factors varies together in exactly one triple */
  c.center = 0;
  CHECK_OK(doe_box_behnken(factors, 7, &c, &d, &err), err);
  for (size_t a = 0; a < 7; a++)
    for (size_t b = a + 1; b < 7; b++) {
      size_t together = 0;
      for (size_t r = 0; r < d->n; r++) together += d->coded[r * 7 + a] != 0 && d->coded[r * 7 + b] != 0;
      CHECK(together == 8);
    }
  doe_free(d);
  CHECK(doe_box_behnken(factors, 8, &c, &d, &err) == DS_EINVAL && strstr(err.message, "3 to 7"));
}

static void test_latin_hypercube(void) {
  ds_error err;
  make_factors(4);
  doe_common c;
  doe_common_defaults(&c);
  c.seed = 4;
  size_t n = 20;
  doe_design *d = NULL, *d0 = NULL;
  CHECK_OK(doe_latin_hypercube(factors, 4, n, 5, 4000, 0, &c, &d, &err), err);
  for (size_t j = 0; j < 4; j++) {
    int seen[20] = { 0 };
    for (size_t r = 0; r < n; r++) {
      double u = (d->x[r * 4 + j] - factors[j].low) / (factors[j].high - factors[j].low);
      int s = (int)floor(u * (double)n);
      CHECK(s >= 0 && s < (int)n);
      if (s >= 0 && s < (int)n) seen[s]++;
    }
    for (size_t s = 0; s < n; s++) CHECK(seen[s] == 1);   /* one point per stratum */
  }
  /* the exchange improves the maximin distance over a plain random hypercube */
  CHECK_OK(doe_latin_hypercube(factors, 4, n, 1, 0, 0, &c, &d0, &err), err);
  printf("LHS n=20 k=4: min distance %.4f (random start %.4f)\n", doe_min_distance(d), doe_min_distance(d0));
  CHECK(doe_min_distance(d) > doe_min_distance(d0));
  /* same seed, same design */
  doe_design *d2 = NULL;
  CHECK_OK(doe_latin_hypercube(factors, 4, n, 5, 4000, 0, &c, &d2, &err), err);
  CHECK(memcmp(d->x, d2->x, n * 4 * sizeof(double)) == 0);
  CHECK(memcmp(d->run_order, d2->run_order, n * sizeof(int)) == 0);
  doe_free(d), doe_free(d0), doe_free(d2);
}

static void test_d_optimal(void) {
  ds_error err;
  doe_common c;
  doe_common_defaults(&c);
  c.seed = 7;
  for (size_t k = 2; k <= 4; k++) {
    make_factors(k);
    size_t n = (size_t)1 << k;
    doe_design *d = NULL;
    CHECK_OK(doe_d_optimal(factors, k, n, DOE_MODEL_LINEAR, NULL, 0, 3, 10, &c, &d, &err), err);
    double ld, eff;
    CHECK_OK(doe_d_efficiency(d, DOE_MODEL_LINEAR, &ld, &eff, &err), err);
    /* the 2^k factorial is D-optimal for a first-order model: det = n^(k+1) */
    printf("D-optimal linear k=%zu n=%zu: log det %.6f (2^k factorial %.6f), D-efficiency %.4f%%\n", k, n, ld,
           (double)(k + 1) * log((double)n), eff);
    CHECK_NEAR(ld, (double)(k + 1) * log((double)n), 1e-12, 0);
    CHECK_NEAR(eff, 100.0, 1e-10, 0);
    doe_free(d);
  }
  /* quadratic in one factor with 3 runs: -1, 0, 1 */
  make_factors(1);
  doe_design *d = NULL;
  CHECK_OK(doe_d_optimal(factors, 1, 3, DOE_MODEL_QUADRATIC, NULL, 0, 21, 10, &c, &d, &err), err);
  double pts[3];
  for (int i = 0; i < 3; i++) pts[i] = d->coded[i];
  for (int i = 1; i < 3; i++)
    for (int j = i; j > 0 && pts[j - 1] > pts[j]; j--) {
      double t = pts[j]; pts[j] = pts[j - 1]; pts[j - 1] = t;
    }
  CHECK(pts[0] == -1.0 && pts[1] == 0.0 && pts[2] == 1.0);
  doe_free(d);
  make_factors(3);
  CHECK(doe_d_optimal(factors, 3, 5, DOE_MODEL_QUADRATIC, NULL, 0, 0, 1, &c, &d, &err) == DS_EINVAL &&
        strstr(err.message, "at least 10 runs"));
  CHECK(doe_d_optimal(factors, 3, 12, DOE_MODEL_QUADRATIC, NULL, 0, 2, 1, &c, &d, &err) == DS_EINVAL &&
        strstr(err.message, "3 levels"));
}

int main(void) {
  test_full_factorial();
  test_fraction_alias();
  test_plackett_burman();
  test_ccd();
  test_box_behnken();
  test_latin_hypercube();
  test_d_optimal();
  return unit_done();
}
