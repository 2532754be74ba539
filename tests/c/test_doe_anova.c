/*
** test_doe_anova.c — checks of sid/doe/response_surface.h: the incomplete beta,
** F and t functions against closed forms and table values; the ANOVA of a
** textbook replicated factorial (Montgomery, Example 6.1); lack of fit
** against pure error; Lenth's method on a saturated fraction; exact recovery
** of a quadratic surface; removal of terms a design cannot estimate.
*/
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "doe.h"
#include "response_surface.h"
#include "unit.h"

static double binom_sum(int a, int b, double x) {
  /* I_x(a, b) for integers: P(Binomial(a+b-1, x) >= a) */
  int n = a + b - 1;
  double s = 0;
  for (int j = a; j <= n; j++) {
    double c = 1;
    for (int i = 0; i < j; i++) c = c * (n - i) / (i + 1);
    s += c * pow(x, j) * pow(1 - x, n - j);
  }
  return s;
}

static void test_special(void) {
  CHECK_NEAR(sid_log_gamma(1.0), 0.0, 0, 1e-15);
  CHECK_NEAR(sid_log_gamma(0.5), 0.5 * log(M_PI), 1e-14, 0);
  CHECK_NEAR(sid_log_gamma(10.0), log(362880.0), 1e-14, 0);
  CHECK_NEAR(sid_log_gamma(100.5), lgamma(100.5), 1e-14, 0);
  double maxerr = 0;
  for (int a = 1; a <= 12; a++)
    for (int b = 1; b <= 12; b++)
      for (double x = 0.05; x < 1; x += 0.1) {
        double e = fabs(sid_beta_inc(a, b, x) - binom_sum(a, b, x));
        if (e > maxerr) maxerr = e;
      }
  printf("I_x(a,b) vs binomial sums, a,b = 1..12: max error %.2e\n", maxerr);
  CHECK(maxerr < 1e-13);
  CHECK_NEAR(sid_beta_inc(2, 3, 0.4), 0.5248, 1e-13, 0);
  CHECK_NEAR(sid_beta_inc(7.3, 7.3, 0.5), 0.5, 1e-13, 0);
  CHECK_NEAR(sid_beta_inc(0.5, 0.5, 0.25), 2.0 / M_PI * asin(0.5), 1e-13, 0);   /* arcsine law */
  CHECK(isnan(sid_beta_inc(-1, 2, 0.5)) && isnan(sid_beta_inc(1, 2, 1.5)));
  /* F with d1 = 2: P(F > f) = (1 + 2 f / d2)^(-d2/2) exactly */
  maxerr = 0;
  for (double d2 = 1; d2 <= 60; d2 += 7)
    for (double f = 0.1; f < 30; f *= 1.7) {
      double e = fabs(sid_f_sf(f, 2, d2) / pow(1 + 2 * f / d2, -d2 / 2) - 1);
      if (e > maxerr) maxerr = e;
    }
  printf("F(2, d2) upper tail vs closed form: max relative error %.2e\n", maxerr);
  CHECK(maxerr < 1e-12);
  CHECK_NEAR(sid_f_cdf(3.0, 5, 2), pow(15.0 / 17.0, 2.5), 1e-13, 0);   /* d2 = 2: x^(d1/2) */
  /* table critical values (5 significant digits): upper-tail probability */
  struct { double f, d1, d2, p; } tab[] = {
    { 4.9646, 1, 10, 0.05 }, { 3.8853, 2, 12, 0.05 }, { 3.0984, 3, 20, 0.05 },
    { 5.6363, 5, 10, 0.01 }, { 13.274, 2, 5, 0.01 }, { 161.45, 1, 1, 0.05 },
  };
  for (size_t i = 0; i < sizeof tab / sizeof tab[0]; i++) {
    double p = sid_f_sf(tab[i].f, tab[i].d1, tab[i].d2);
    printf("F(%g, %g) at %g: p = %.6f (table %.2f)\n", tab[i].d1, tab[i].d2, tab[i].f, p, tab[i].p);
    CHECK_NEAR(p, tab[i].p, 2e-4, 0);
    CHECK_NEAR(sid_f_cdf(tab[i].f, tab[i].d1, tab[i].d2) + p, 1.0, 1e-14, 0);
  }
  /* t: Cauchy (nu = 1) and nu = 3 closed forms; quantiles */
  for (double t = 0.1; t < 50; t *= 1.9) {
    CHECK_NEAR(sid_t_sf2(t, 1), 1 - 2 / M_PI * atan(t), 1e-12, 0);
    double u = t / sqrt(3.0);
    CHECK_NEAR(sid_t_sf2(t, 3), 1 - 2 / M_PI * (atan(u) + u / (1 + u * u)), 1e-12, 1e-16);
  }
  CHECK_NEAR(sid_t_quantile(0.975, 10), 2.228138851986, 1e-10, 0);
  CHECK_NEAR(sid_t_quantile(0.975, 1), tan(M_PI * 0.475), 1e-10, 0);
  CHECK_NEAR(sid_t_quantile(0.025, 4), -2.776445105, 1e-9, 0);
  /* large nu: z + (z^3 + z) / (4 nu), the first Cornish-Fisher term */
  CHECK_NEAR(sid_t_quantile(0.975, 1e7), 1.959963985 + (pow(1.959963985, 3) + 1.959963985) / 4e7, 1e-9, 0);
}

static doe_design *design_2k(size_t k, size_t reps) {
  doe_factor f[8];
  memset(f, 0, sizeof f);
  for (size_t i = 0; i < k; i++) snprintf(f[i].name, sizeof f[i].name, "%c", (char)('A' + i)), f[i].low = -1, f[i].high = 1;
  doe_common c;
  doe_common_defaults(&c);
  c.randomize = 0;
  c.replicates = reps;
  doe_design *d = NULL;
  ds_error err;
  CHECK_OK(doe_full_factorial(f, k, &c, &d, &err), err);
  return d;
}

static const sid_anova_row *row(const sid_rs_fit *f, const char *name) {
  for (size_t i = 0; i < f->nanova; i++) {
    const char *s = f->anova[i].source;
    while (*s == ' ') s++;
    if (strcmp(s, name) == 0) return &f->anova[i];
  }
  return NULL;
}

static void test_montgomery_6_1(void) {
  /* 2^2 with 3 replicates: A reactant concentration, B catalyst; yield.
  ** Standard order (1), a, b, ab; replicate r after replicate r-1. */
  doe_design *d = design_2k(2, 3);
  double y[12] = { 28, 36, 18, 31, 25, 32, 19, 30, 27, 32, 23, 29 };
  sid_rs_fit f;
  ds_error err;
  CHECK_OK(sid_rs_fit_design(d, y, DOE_MODEL_INTERACTIONS, 0.05, &f, &err), err);
  CHECK(f.p == 4 && f.n == 12 && f.nremoved == 0);
  CHECK_NEAR(f.terms[1].effect, 25.0 / 3.0, 1e-12, 0);    /* A = 8.33 */
  CHECK_NEAR(f.terms[2].effect, -5.0, 1e-12, 0);          /* B = -5.00 */
  CHECK_NEAR(f.terms[3].effect, 5.0 / 3.0, 1e-12, 0);     /* AB = 1.67 */
  const sid_anova_row *a = row(&f, "A"), *b = row(&f, "B"), *ab = row(&f, "A:B"), *e = row(&f, "Error"), *t = row(&f, "Total");
  CHECK(a && b && ab && e && t);
  if (a && b && ab && e && t) {
    printf("Montgomery 6.1: SS A %.2f B %.2f AB %.2f E %.2f T %.2f; F A %.2f B %.2f AB %.2f; p B %.4f AB %.4f\n", a->ss,
           b->ss, ab->ss, e->ss, t->ss, a->f, b->f, ab->f, b->p, ab->p);
    CHECK_NEAR(a->ss, 208.33333333, 1e-9, 0);
    CHECK_NEAR(b->ss, 75.0, 1e-12, 0);
    CHECK_NEAR(ab->ss, 8.33333333, 1e-9, 0);
    CHECK_NEAR(e->ss, 31.33333333, 1e-9, 0);
    CHECK_NEAR(t->ss, 323.0, 1e-12, 0);
    CHECK(e->df == 8 && t->df == 11);
    CHECK_NEAR(a->f, 53.19, 1e-3, 0);     /* table: 53.15 from rounded MS; exact 208.33/3.9167 */
    CHECK_NEAR(b->f, 19.15, 1e-3, 0);
    CHECK_NEAR(ab->f, 2.13, 2e-3, 0);
    CHECK_NEAR(b->p, 0.0024, 0.03, 0);
    CHECK_NEAR(ab->p, 0.1826, 0.01, 0);
  }
  CHECK(!f.has_lof);   /* 4 distinct points, 4 terms: no lack-of-fit df */
  /* Pareto: A, B, AB; reference t(0.975, 8) */
  CHECK(f.npareto == 3 && strcmp(f.terms[f.pareto[0]].name, "A") == 0 && strcmp(f.terms[f.pareto[2]].name, "A:B") == 0);
  CHECK_NEAR(f.pareto_ref, 2.306004135, 1e-8, 0);
  sid_rs_fit_free(&f);
  doe_free(d);
}

/* A campaign runs each design point `replicates` times (doe_run_points) and
** attaches one response per campaign run to the expanded design: the
** analysis must equal that of the design generated with replicates. */
static void test_campaign_layout(void) {
  doe_design *d = design_2k(2, 1);
  double *pts = NULL;
  size_t runs = 0;
  ds_error err;
  CHECK_OK(doe_run_points(d, 3, &pts, &runs, &err), err);
  CHECK(runs == 12);
  for (size_t q = 0; q < runs; q++)
    for (size_t j = 0; j < 2; j++) CHECK(pts[q * 2 + j] == d->x[(q / 3) * 2 + j]);
  doe_design *e = doe_expand_replicates(d, 3);
  CHECK(e && e->n == 12 && e->replicates == 3);
  double ys[12] = { 28, 36, 18, 31, 25, 32, 19, 30, 27, 32, 23, 29 }, y[12];
  for (size_t i = 0; i < 4; i++)
    for (size_t r = 0; r < 3; r++) y[i * 3 + r] = ys[r * 4 + i];
  for (size_t q = 0; q < 12; q++) {
    CHECK(e->run_order[q] == (int)q + 1 && memcmp(e->x + q * 2, pts + q * 2, 2 * sizeof(double)) == 0);
    CHECK(e->std_order[q] == (int)(q % 3) * 4 + d->std_order[q / 3]);
  }
  CHECK_OK(doe_add_response(e, "yield", y, &err), err);
  sid_rs_fit f;
  CHECK_OK(sid_rs_fit_design(e, e->resp, DOE_MODEL_INTERACTIONS, 0.05, &f, &err), err);
  CHECK_NEAR(row(&f, "A")->ss, 208.33333333, 1e-9, 0);
  CHECK_NEAR(row(&f, "Error")->ss, 31.33333333, 1e-9, 0);
  sid_rs_fit_free(&f);
  CHECK_OK(sid_rs_fit_design(e, e->resp, DOE_MODEL_LINEAR, 0.05, &f, &err), err);
  CHECK(f.has_lof && f.df_pe == 8 && f.df_lof == 1);
  CHECK_NEAR(f.ss_lof, 8.33333333, 1e-9, 0);   /* the AB interaction left out is the lack of fit */
  sid_rs_fit_free(&f);
  free(pts);
  doe_free(e);
  doe_free(d);
}

static void test_lack_of_fit(void) {
  doe_factor fx = { .name = "x", .low = -1, .high = 1, .nlevels = 3 };
  doe_common c;
  doe_common_defaults(&c);
  c.randomize = 0;
  c.replicates = 2;
  doe_design *d = NULL;
  ds_error err;
  CHECK_OK(doe_full_factorial(&fx, 1, &c, &d, &err), err);
  /* x = -1, 0, 1, -1, 0, 1 */
  double y[6] = { 1.0, 0.1, 1.1, 1.2, -0.1, 0.9 };
  sid_rs_fit f;
  CHECK_OK(sid_rs_fit_design(d, y, DOE_MODEL_LINEAR, 0.05, &f, &err), err);
  CHECK(f.has_lof);
  CHECK_NEAR(f.sse, 1.53, 1e-12, 0);
  CHECK_NEAR(f.ss_pe, 0.06, 1e-12, 0);
  CHECK_NEAR(f.ss_lof, 1.47, 1e-12, 0);
  CHECK(f.df_lof == 1 && f.df_pe == 3);
  CHECK_NEAR(f.f_lof, 73.5, 1e-10, 0);
  double u = sqrt(73.5) / sqrt(3.0);   /* F(1,3) = t(3)^2 */
  double p_exact = 1 - 2 / M_PI * (atan(u) + u / (1 + u * u));
  printf("lack of fit: F = %.4f, p = %.6g (closed form %.6g)\n", f.f_lof, f.p_lof, p_exact);
  CHECK_NEAR(f.p_lof, p_exact, 1e-10, 0);
  sid_rs_fit_free(&f);
  /* the quadratic model fits the three means exactly: no lack-of-fit df */
  CHECK_OK(sid_rs_fit_design(d, y, DOE_MODEL_QUADRATIC, 0.05, &f, &err), err);
  CHECK(!f.has_lof && f.p == 3);
  CHECK_NEAR(f.sse, 0.06, 1e-12, 0);
  sid_rs_fit_free(&f);
  doe_free(d);
}

static void test_lenth(void) {
  doe_factor f[7];
  memset(f, 0, sizeof f);
  for (int i = 0; i < 7; i++) snprintf(f[i].name, sizeof f[i].name, "%c", 'A' + i), f[i].low = -1, f[i].high = 1;
  const char *g[] = { "D=AB", "E=AC", "F=BC", "G=ABC" };
  doe_common c;
  doe_common_defaults(&c);
  doe_design *d = NULL;
  ds_error err;
  CHECK_OK(doe_fractional_factorial(f, 7, g, 4, 0, 0, &c, &d, &err), err);
  double y[8], coef[7] = { 4, 2, 0.5, -0.25, 0.1, -0.3, 0.2 };
  for (size_t r = 0; r < 8; r++) {
    y[r] = 10;
    for (int j = 0; j < 7; j++) y[r] += coef[j] * d->coded[r * 7 + j];
  }
  sid_rs_fit fit;
  CHECK_OK(sid_rs_fit_design(d, y, DOE_MODEL_LINEAR, 0.05, &fit, &err), err);
  /* effects 8, 4, 1, -0.5, 0.2, -0.6, 0.4: s0 = 1.5 * 0.6, PSE = 1.5 * 0.5 */
  CHECK(fit.lenth && fit.df_error == 0);
  CHECK_NEAR(fit.lenth_pse, 0.75, 1e-12, 0);
  CHECK_NEAR(fit.pareto_ref, sid_t_quantile(0.975, 7.0 / 3.0), 1e-12, 0);
  const char order[] = "ABCFDGE";
  for (int i = 0; i < 7; i++) CHECK(fit.terms[fit.pareto[i]].name[0] == order[i]);
  CHECK_NEAR(fit.pareto_t[0], 8 / 0.75, 1e-10, 0);
  CHECK(isnan(fit.terms[1].p));
  sid_rs_fit_free(&fit);
  /* interactions are aliased with main effects in this fraction: removed */
  CHECK_OK(sid_rs_fit_design(d, y, DOE_MODEL_INTERACTIONS, 0.05, &fit, &err), err);
  CHECK(fit.p == 8 && fit.nremoved == 21);
  sid_rs_fit_free(&fit);
  doe_free(d);
}

static void test_quadratic_recovery(void) {
  doe_factor f[3];
  memset(f, 0, sizeof f);
  for (int i = 0; i < 3; i++) snprintf(f[i].name, sizeof f[i].name, "x%d", i + 1), f[i].low = 0, f[i].high = 2 + i;
  doe_common c;
  doe_common_defaults(&c);
  c.center = 3;
  doe_ccd_options o = { DOE_ALPHA_ROTATABLE, 0, 0, NULL, 0, 0, 0 };
  doe_design *d = NULL;
  ds_error err;
  CHECK_OK(doe_central_composite(f, 3, &o, &c, &d, &err), err);
  /* y in coded units: b0 + b1 x1 + ... + b11 x1^2 + ... + b12 x1 x2 + ... */
  double y[40];
  for (size_t r = 0; r < d->n; r++) {
    const double *x = d->coded + r * 3;
    y[r] = 5 + 1.5 * x[0] - 2 * x[1] + 0.25 * x[2] - 1.2 * x[0] * x[0] + 0.3 * x[1] * x[1] + 0.7 * x[0] * x[1] - 0.4 * x[1] * x[2];
  }
  sid_rs_fit fit;
  CHECK_OK(sid_rs_fit_design(d, y, DOE_MODEL_QUADRATIC, 0.05, &fit, &err), err);
  double want[10] = { 5, 1.5, -2, 0.25, -1.2, 0.3, 0, 0.7, 0, -0.4 };   /* Minitab order */
  for (int j = 0; j < 10; j++) CHECK_NEAR(fit.terms[j].coef, want[j], 0, 1e-12);
  CHECK(strcmp(fit.terms[4].name, "x1^2") == 0 && strcmp(fit.terms[7].name, "x1:x2") == 0);
  CHECK_NEAR(fit.r2, 1.0, 0, 1e-12);
  double xc[3] = { 0.3, -0.2, 0.5 };
  CHECK_NEAR(sid_rs_predict(&fit, xc), 5 + 0.45 + 0.4 + 0.125 - 0.108 + 0.012 - 0.042 + 0.04, 0, 1e-12);
  sid_rs_fit_free(&fit);
  /* quadratic on a two-level design: the squares are removed */
  doe_design *ff = design_2k(3, 1);
  CHECK_OK(sid_rs_fit_design(ff, y, DOE_MODEL_QUADRATIC, 0.05, &fit, &err), err);
  CHECK(fit.nremoved == 3 && strcmp(fit.removed[0], "A^2") == 0);
  sid_rs_fit_free(&fit);
  /* NaN responses are left out */
  double yn[8] = { 1, 2, NAN, 4, 5, 6, 7, 8 };
  CHECK_OK(sid_rs_fit_design(ff, yn, DOE_MODEL_LINEAR, 0.05, &fit, &err), err);
  CHECK(fit.n == 7 && isnan(fit.fitted[2]));
  sid_rs_fit_free(&fit);
  double y1[8] = { NAN, NAN, NAN, NAN, NAN, NAN, NAN, 1 };
  CHECK(sid_rs_fit_design(ff, y1, DOE_MODEL_LINEAR, 0.05, &fit, &err) == DS_EINVAL && strstr(err.message, "at least 2 runs"));
  doe_free(ff);
  doe_free(d);
}

int main(void) {
  test_special();
  test_montgomery_6_1();
  test_lack_of_fit();
  test_campaign_layout();
  test_lenth();
  test_quadratic_recovery();
  return unit_done();
}
