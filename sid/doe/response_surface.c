/*
** response_surface.c — response-surface fit, ANOVA, lack-of-fit, effects
** and Pareto (response_surface.h), and the incomplete beta / F / t
** functions behind the p-values. Equations in docs/doe.md.
*/
#include "response_surface.h"

#include <assert.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------ special functions */

double sid_log_gamma(double x) {
  /* Lanczos approximation, g = 7, nine coefficients (relative error ~1e-15
  ** for x > 0.5); the reflection formula covers 0 < x < 0.5. */
  static const double c[9] = { 0.99999999999980993, 676.5203681218851, -1259.1392167224028,
                               771.32342877765313, -176.61502916214059, 12.507343278686905,
                               -0.13857109526572012, 9.9843695780195716e-6, 1.5056327351493116e-7 };
  if (!(x > 0)) return NAN;
  if (x < 0.5) return log(M_PI / sin(M_PI * x)) - sid_log_gamma(1.0 - x);
  x -= 1.0;
  double a = c[0], t = x + 7.5;
  for (int i = 1; i < 9; i++) a += c[i] / (x + (double)i);
  return 0.5 * log(2.0 * M_PI) + (x + 0.5) * log(t) - t + log(a);
}

/* Continued fraction of I_x(a,b) (the expansion with d_{2m+1} =
** -(a+m)(a+b+m)x / ((a+2m)(a+2m+1)), d_{2m} = m(b-m)x / ((a+2m-1)(a+2m))),
** evaluated by the modified Lentz method; converges fast for
** x < (a+1)/(a+b+2), which the caller arranges by symmetry. */
static double beta_cf(double a, double b, double x) {
  const double tiny = 1e-300, eps = 1e-16;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (fabs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 10000; m++) {
    double m2 = 2.0 * m;
    double num = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + num * d;
    if (fabs(d) < tiny) d = tiny;
    c = 1.0 + num / c;
    if (fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    num = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + num * d;
    if (fabs(d) < tiny) d = tiny;
    c = 1.0 + num / c;
    if (fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    double del = d * c;
    h *= del;
    if (fabs(del - 1.0) < eps) break;
  }
  return h;
}

double sid_beta_inc(double a, double b, double x) {
  if (!(a > 0) || !(b > 0) || !(x >= 0) || !(x <= 1)) return NAN;
  if (x == 0) return 0.0;
  if (x == 1) return 1.0;
  /* front factor x^a (1-x)^b / (a B(a,b)), in logs against overflow */
  double lf = sid_log_gamma(a + b) - sid_log_gamma(a) - sid_log_gamma(b) + a * log(x) + b * log1p(-x);
  if (x < (a + 1.0) / (a + b + 2.0)) return exp(lf) * beta_cf(a, b, x) / a;
  return 1.0 - exp(lf) * beta_cf(b, a, 1.0 - x) / b;
}

double sid_f_cdf(double f, double d1, double d2) {
  if (!(d1 > 0) || !(d2 > 0) || isnan(f)) return NAN;
  if (f <= 0) return 0.0;
  if (isinf(f)) return 1.0;
  return sid_beta_inc(d1 / 2.0, d2 / 2.0, d1 * f / (d1 * f + d2));
}

double sid_f_sf(double f, double d1, double d2) {
  if (!(d1 > 0) || !(d2 > 0) || isnan(f)) return NAN;
  if (f <= 0) return 1.0;
  if (isinf(f)) return 0.0;
  /* the upper tail directly, so small p-values keep their digits */
  return sid_beta_inc(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * f));
}

double sid_t_sf2(double t, double nu) {
  if (!(nu > 0) || isnan(t)) return NAN;
  if (isinf(t)) return 0.0;
  return sid_beta_inc(nu / 2.0, 0.5, nu / (nu + t * t));
}

double sid_t_quantile(double p, double nu) {
  if (!(p > 0) || !(p < 1) || !(nu > 0)) return NAN;
  if (p == 0.5) return 0.0;
  double q = p > 0.5 ? 2.0 * (1.0 - p) : 2.0 * p;   /* two-sided tail */
  /* P(|T| > t) falls monotonically in t: bisect on a bracket grown until
  ** it holds the root (t can reach 1e10 for nu near 1e-2). */
  double lo = 0.0, hi = 1.0;
  while (sid_t_sf2(hi, nu) > q && hi < 1e300) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; i++) {
    double mid = 0.5 * (lo + hi);
    if (sid_t_sf2(mid, nu) > q) lo = mid;
    else hi = mid;
  }
  double t = 0.5 * (lo + hi);
  return p > 0.5 ? t : -t;
}

/* ------------------------------------------------------------ the fit */

/* Least squares by LAPACK dgelsd on a copy of X (n x p, row-major); returns
** the residual sum of squares and the coefficients in b (p). */
static ds_status lsq(const double *X, const double *y, size_t n, size_t p, double *b, double *sse,
                     ds_error *err) {
  size_t ldb = n > p ? n : p;
  double *A = malloc((n ? n : 1) * (p ? p : 1) * sizeof *A), *B = malloc(ldb * sizeof *B);
  double *sv = malloc((p ? p : 1) * sizeof *sv);
  if (!A || !B || !sv) {
    free(A), free(B), free(sv);
    return ds_fail(err, DS_ENOMEM, "out of memory");
  }
  memcpy(A, X, n * p * sizeof *A);
  memset(B, 0, ldb * sizeof *B);
  memcpy(B, y, n * sizeof *B);
  lapack_int rank = 0;
  lapack_int info = p ? LAPACKE_dgelsd(LAPACK_ROW_MAJOR, (lapack_int)n, (lapack_int)p, 1, A, (lapack_int)p, B, 1, sv,
                                       -1.0, &rank)
                      : 0;
  ds_status st = DS_OK;
  if (info != 0) st = ds_fail(err, DS_ESOLVER, "LAPACK dgelsd failed (info %d): the least-squares SVD did not converge", (int)info);
  else {
    for (size_t j = 0; j < p; j++) b[j] = B[j];
    double s = 0.0;
    for (size_t i = 0; i < n; i++) {
      double r = y[i];
      for (size_t j = 0; j < p; j++) r -= X[i * p + j] * b[j];
      s += r * r;
    }
    *sse = s;
  }
  free(A), free(B), free(sv);
  return st;
}

static double median(double *v, size_t n) {
  for (size_t i = 1; i < n; i++)
    for (size_t j = i; j > 0 && v[j - 1] > v[j]; j--) {
      double t = v[j]; v[j] = v[j - 1]; v[j - 1] = t;
    }
  if (n == 0) return NAN;
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static void add_row(sid_rs_fit *f, const char *source, int level, double ss, double df, double mse, double df_e) {
  sid_anova_row *r = &f->anova[f->nanova++];
  snprintf(r->source, sizeof r->source, "%s", source);
  r->level = level;
  r->ss = ss;
  r->df = df;
  r->ms = df > 0 ? ss / df : NAN;
  r->f = (df > 0 && df_e > 0 && mse > 0) ? r->ms / mse : NAN;
  r->p = isnan(r->f) ? NAN : sid_f_sf(r->f, df, df_e);
}

void sid_rs_fit_free(sid_rs_fit *f) {
  if (!f) return;
  doe_model_free(&f->m);
  free(f->terms), free(f->removed), free(f->anova), free(f->fitted), free(f->residuals);
  free(f->pareto), free(f->pareto_t);
  memset(f, 0, sizeof *f);
}

double sid_rs_predict(const sid_rs_fit *f, const double *coded) {
  assert(f && coded);
  double s = 0.0;
  for (size_t j = 0; j < f->p; j++) {
    const doe_term *q = &f->terms[j].term;
    double v = f->terms[j].coef;
    if (q->a >= 0) v *= coded[q->a];
    if (q->b >= 0) v *= coded[q->b];
    s += v;
  }
  return s;
}

static int term_group(const doe_term *t) {
  if (t->a < 0) return -1;
  if (t->b < 0) return 0;      /* linear */
  if (t->a == t->b) return 1;  /* square */
  return 2;                    /* two-way interaction */
}

ds_status sid_rs_fit_design(const doe_design *d, const double *y, doe_model_kind model,
                            double alpha_level, sid_rs_fit *f, ds_error *err) {
  assert(d && y && f);
  memset(f, 0, sizeof *f);
  f->model = model;
  f->alpha_level = alpha_level > 0 && alpha_level < 1 ? alpha_level : 0.05;
  doe_model full;
  ds_status st = doe_model_build(d->k, model, &full, err);
  if (st) return st;
  size_t N = d->n, pf = full.p, n = 0;
  size_t *use = malloc((N ? N : 1) * sizeof *use);
  double *Xf = malloc((N ? N : 1) * pf * sizeof *Xf), *yu = malloc((N ? N : 1) * sizeof *yu);
  double *Q = malloc((N ? N : 1) * pf * sizeof *Q), *v = malloc((N ? N : 1) * sizeof *v);
  int *keep = calloc(pf, sizeof *keep);
  double *X = NULL, *C = NULL, *b = NULL, *Xr = NULL, *br = NULL;
  f->fitted = malloc((N ? N : 1) * sizeof *f->fitted);
  f->residuals = malloc((N ? N : 1) * sizeof *f->residuals);
  f->removed = malloc(pf * sizeof *f->removed);
  f->terms = malloc(pf * sizeof *f->terms);
  f->anova = malloc((pf + 10) * sizeof *f->anova);
  f->pareto = malloc(pf * sizeof *f->pareto);
  f->pareto_t = malloc(pf * sizeof *f->pareto_t);
  if (!use || !Xf || !yu || !Q || !v || !keep || !f->fitted || !f->residuals || !f->removed || !f->terms ||
      !f->anova || !f->pareto || !f->pareto_t) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto done;
  }
  for (size_t i = 0; i < N; i++) {
    f->fitted[i] = f->residuals[i] = NAN;
    if (isfinite(y[i])) {
      use[n] = i;
      yu[n] = y[i];
      doe_model_row(&full, d->coded + i * d->k, Xf + n * pf);
      n++;
    }
  }
  f->n = n;
  if (n < 2) {
    st = ds_fail(err, DS_EINVAL, "a fit needs at least 2 runs with a response (got %zu)", n);
    goto done;
  }
  /* Estimable terms: Gram–Schmidt in model order; a column (nearly) in the
  ** span of the earlier ones is confounded with them in this design (x^2 in
  ** a two-level design, aliased interactions in a fraction) and removed. */
  size_t q = 0;
  for (size_t j = 0; j < pf; j++) {
    double nrm0 = 0.0;
    for (size_t i = 0; i < n; i++) v[i] = Xf[i * pf + j], nrm0 += v[i] * v[i];
    for (int pass = 0; pass < 2; pass++)
      for (size_t c = 0; c < q; c++) {
        double dot = 0.0;
        for (size_t i = 0; i < n; i++) dot += Q[c * n + i] * v[i];
        for (size_t i = 0; i < n; i++) v[i] -= dot * Q[c * n + i];
      }
    double nrm = 0.0;
    for (size_t i = 0; i < n; i++) nrm += v[i] * v[i];
    if (q < n && nrm > 1e-18 * (nrm0 > 1 ? nrm0 : 1) && nrm > 0) {
      nrm = sqrt(nrm);
      for (size_t i = 0; i < n; i++) Q[q * n + i] = v[i] / nrm;
      q++;
      keep[j] = 1;
    } else {
      doe_term_name(d, &full.terms[j], f->removed[f->nremoved], SID_RS_NAME_MAX);
      f->nremoved++;
    }
  }
  size_t p = q;
  f->p = p;
  f->m.k = d->k;
  f->m.p = p;
  f->m.terms = malloc(p * sizeof *f->m.terms);
  X = malloc(n * p * sizeof *X);
  C = malloc(p * p * sizeof *C);
  b = malloc(p * sizeof *b);
  Xr = malloc(n * p * sizeof *Xr);
  br = malloc(p * sizeof *br);
  if (!f->m.terms || !X || !C || !b || !Xr || !br) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto done;
  }
  for (size_t j = 0, c = 0; j < pf; j++)
    if (keep[j]) f->m.terms[c++] = full.terms[j];
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0, c = 0; j < pf; j++)
      if (keep[j]) X[i * p + c++] = Xf[i * pf + j];
  double sse;
  st = lsq(X, yu, n, p, b, &sse, err);
  if (st) goto done;
  /* (X'X)^-1 for standard errors and leverages */
  for (size_t a = 0; a < p; a++)
    for (size_t c = 0; c <= a; c++) {
      double s = 0.0;
      for (size_t i = 0; i < n; i++) s += X[i * p + a] * X[i * p + c];
      C[a * p + c] = C[c * p + a] = s;
    }
  if (LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', (lapack_int)p, C, (lapack_int)p) != 0 ||
      LAPACKE_dpotri(LAPACK_ROW_MAJOR, 'L', (lapack_int)p, C, (lapack_int)p) != 0) {
    st = ds_fail(err, DS_ESOLVER, "LAPACK could not invert X'X: the design is too close to singular for the %s model",
                 doe_model_name(model));
    goto done;
  }
  for (size_t a = 0; a < p; a++)
    for (size_t c = a + 1; c < p; c++) C[a * p + c] = C[c * p + a];
  double mean = 0.0;
  for (size_t i = 0; i < n; i++) mean += yu[i];
  mean /= (double)n;
  double sst = 0.0;
  for (size_t i = 0; i < n; i++) sst += (yu[i] - mean) * (yu[i] - mean);
  double df_e = (double)(n - p);
  double mse = df_e > 0 ? sse / df_e : NAN;
  f->sse = sse, f->sst = sst, f->df_error = df_e, f->mse = mse, f->s = sqrt(mse);
  f->r2 = sst > 0 ? 1.0 - sse / sst : NAN;
  f->r2_adj = (sst > 0 && df_e > 0) ? 1.0 - (sse / df_e) / (sst / (double)(n - 1)) : NAN;
  double press = 0.0;
  for (size_t i = 0; i < n; i++) {
    const double *xi = X + i * p;
    double fit = 0.0, h = 0.0;
    for (size_t a = 0; a < p; a++) {
      fit += xi[a] * b[a];
      double s = 0.0;
      for (size_t c = 0; c < p; c++) s += C[a * p + c] * xi[c];
      h += xi[a] * s;
    }
    f->fitted[use[i]] = fit;
    f->residuals[use[i]] = yu[i] - fit;
    press += h < 1.0 - 1e-10 ? pow((yu[i] - fit) / (1.0 - h), 2) : NAN;
  }
  f->press = press;
  f->r2_pred = sst > 0 ? 1.0 - press / sst : NAN;
  /* terms */
  for (size_t j = 0; j < p; j++) {
    sid_rs_term *t = &f->terms[j];
    t->term = f->m.terms[j];
    doe_term_name(d, &t->term, t->name, sizeof t->name);
    t->coef = b[j];
    t->se = df_e > 0 ? sqrt(mse * C[j * p + j]) : NAN;
    t->t = t->coef / t->se;
    t->p = df_e > 0 ? sid_t_sf2(t->t, df_e) : NAN;
    t->ss = b[j] * b[j] / C[j * p + j];
    t->effect = (term_group(&t->term) == 0 || term_group(&t->term) == 2) ? 2.0 * b[j] : NAN;
  }
  /* ANOVA: Model, then each term group with its adjusted (extra) SS from the
  ** fit without the group, each term's adjusted SS, Error (split into lack
  ** of fit and pure error when points repeat), Total. */
  add_row(f, "Model", 0, sst - sse, (double)(p - 1), mse, df_e);
  static const char *const group_names[3] = { "Linear", "Square", "2-Way Interaction" };
  for (int g = 0; g < 3; g++) {
    size_t cnt = 0, pr = 0;
    for (size_t j = 0; j < p; j++) cnt += term_group(&f->m.terms[j]) == g;
    if (cnt == 0) continue;
    for (size_t i = 0; i < n; i++)
      for (size_t j = 0, c = 0; j < p; j++)
        if (term_group(&f->m.terms[j]) != g) Xr[i * (p - cnt) + c++] = X[i * p + j];
    pr = p - cnt;
    double sse_r;
    st = lsq(Xr, yu, n, pr, br, &sse_r, err);
    if (st) goto done;
    char src[SID_RS_NAME_MAX];
    snprintf(src, sizeof src, "  %s", group_names[g]);
    add_row(f, src, 1, sse_r - sse, (double)cnt, mse, df_e);
    for (size_t j = 0; j < p; j++)
      if (term_group(&f->m.terms[j]) == g) {
        snprintf(src, sizeof src, "    %.120s", f->terms[j].name);
        add_row(f, src, 2, f->terms[j].ss, 1.0, mse, df_e);
      }
  }
  /* pure error: replicated points have identical factor settings */
  double ss_pe = 0.0;
  size_t distinct = 0;
  int *grp = malloc(n * sizeof *grp);
  if (!grp) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto done;
  }
  for (size_t i = 0; i < n; i++) grp[i] = -1;
  for (size_t i = 0; i < n; i++) {
    if (grp[i] >= 0) continue;
    grp[i] = (int)distinct;
    double sum = yu[i];
    size_t cnt = 1;
    for (size_t j = i + 1; j < n; j++)
      if (grp[j] < 0 && memcmp(d->x + use[i] * d->k, d->x + use[j] * d->k, d->k * sizeof(double)) == 0) {
        grp[j] = (int)distinct;
        sum += yu[j];
        cnt++;
      }
    double gm = sum / (double)cnt;
    for (size_t j = i; j < n; j++)
      if (grp[j] == (int)distinct) ss_pe += (yu[j] - gm) * (yu[j] - gm);
    distinct++;
  }
  free(grp);
  add_row(f, "Error", 0, sse, df_e, mse, df_e);
  f->anova[f->nanova - 1].f = f->anova[f->nanova - 1].p = NAN;
  f->df_pe = (double)(n - distinct);
  f->df_lof = (double)distinct - (double)p;
  if (f->df_pe > 0 && f->df_lof > 0) {
    f->has_lof = 1;
    f->ss_pe = ss_pe;
    f->ss_lof = sse - ss_pe;
    double ms_pe = ss_pe / f->df_pe;
    f->f_lof = ms_pe > 0 ? (f->ss_lof / f->df_lof) / ms_pe : NAN;
    f->p_lof = isnan(f->f_lof) ? NAN : sid_f_sf(f->f_lof, f->df_lof, f->df_pe);
    add_row(f, "  Lack-of-Fit", 1, f->ss_lof, f->df_lof, NAN, 0);
    f->anova[f->nanova - 1].f = f->f_lof;
    f->anova[f->nanova - 1].p = f->p_lof;
    add_row(f, "  Pure Error", 1, ss_pe, f->df_pe, NAN, 0);
  }
  add_row(f, "Total", 0, sst, (double)(n - 1), NAN, 0);
  /* Pareto */
  size_t np = 0;
  double *abs_eff = malloc(p * sizeof *abs_eff);
  if (!abs_eff) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto done;
  }
  for (size_t j = 0; j < p; j++)
    if (f->terms[j].term.a >= 0) f->pareto[np++] = j;
  if (df_e > 0) {
    for (size_t i = 0; i < np; i++) f->pareto_t[i] = f->terms[f->pareto[i]].t;
    f->pareto_ref = sid_t_quantile(1.0 - f->alpha_level / 2.0, df_e);
  } else if (np > 0) {
    /* Lenth (1989): with no error df, the pseudo standard error of the
    ** contrasts c_j = 2 b_j, PSE = 1.5 median{|c_j| : |c_j| < 2.5 s0},
    ** s0 = 1.5 median |c_j|; reference t at m/3 degrees of freedom. */
    for (size_t i = 0; i < np; i++) abs_eff[i] = fabs(2.0 * f->terms[f->pareto[i]].coef);
    double s0 = 1.5 * median(abs_eff, np);
    size_t nk = 0;
    for (size_t i = 0; i < np; i++) {
      double c = fabs(2.0 * f->terms[f->pareto[i]].coef);
      if (c < 2.5 * s0) abs_eff[nk++] = c;
    }
    double pse = 1.5 * median(abs_eff, nk);
    f->lenth = 1;
    f->lenth_pse = pse;
    for (size_t i = 0; i < np; i++) f->pareto_t[i] = 2.0 * f->terms[f->pareto[i]].coef / pse;
    f->pareto_ref = sid_t_quantile(1.0 - f->alpha_level / 2.0, (double)np / 3.0);
  }
  free(abs_eff);
  /* sort by |t| descending (stable: model order breaks ties) */
  for (size_t i = 1; i < np; i++)
    for (size_t j = i; j > 0 && fabs(f->pareto_t[j - 1]) < fabs(f->pareto_t[j]); j--) {
      double t = f->pareto_t[j]; f->pareto_t[j] = f->pareto_t[j - 1]; f->pareto_t[j - 1] = t;
      size_t u = f->pareto[j]; f->pareto[j] = f->pareto[j - 1]; f->pareto[j - 1] = u;
    }
  f->npareto = np;
done:
  free(use), free(Xf), free(yu), free(Q), free(v), free(keep), free(X), free(C), free(b), free(Xr), free(br);
  doe_model_free(&full);
  if (st) sid_rs_fit_free(f);
  return st;
}
