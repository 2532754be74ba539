/*
** response_surface.h — analysis of a designed experiment, plain C: the
** least-squares fit of a linear / interactions / quadratic model in the
** coded factors (LAPACK dgelsd), coefficients with standard errors, t and p,
** effects, an ANOVA table with adjusted (Type III) sums of squares by term
** and by term group, lack-of-fit against pure error when points are
** replicated, R^2 (adjusted, predicted), and the Pareto ranking of effects
** (Lenth's pseudo standard error when no error degrees of freedom remain).
**
** Also the distribution functions it needs, written here from the
** mathematics: log-gamma (Lanczos), the regularised incomplete beta function
** (continued fraction), F and Student t tail probabilities and t quantiles.
*/
#ifndef SID_RESPONSE_SURFACE_H
#define SID_RESPONSE_SURFACE_H

#include <stddef.h>

#include "doe.h"
#include "ds_status.h"

/* ln Gamma(x), x > 0, relative accuracy ~1e-15. */
double sid_log_gamma(double x);
/* Regularised incomplete beta I_x(a, b), a, b > 0, 0 <= x <= 1; NaN outside. */
double sid_beta_inc(double a, double b, double x);
/* F distribution with (d1, d2) degrees of freedom: P(F <= f) and P(F > f). */
double sid_f_cdf(double f, double d1, double d2);
double sid_f_sf(double f, double d1, double d2);
/* Student t with nu degrees of freedom: two-sided P(|T| > |t|), and the
** quantile t with P(T <= t) = p (0 < p < 1). */
double sid_t_sf2(double t, double nu);
double sid_t_quantile(double p, double nu);

#define SID_RS_NAME_MAX 132

typedef struct sid_rs_term {
  char name[SID_RS_NAME_MAX];   /* "intercept", "frequency", "a:b", "a^2" */
  doe_term term;
  double coef, se, t, p;        /* se, t, p NaN when no error df */
  double effect;                /* 2 coef for main effects and interactions
                                ** (change from coded -1 to +1); NaN otherwise */
  double ss;                    /* adjusted SS (1 df) */
} sid_rs_term;

typedef struct sid_anova_row {
  char source[SID_RS_NAME_MAX]; /* "Model", "  Linear", "    frequency", "Error", ... */
  int level;                    /* 0 model/error/total, 1 group, 2 term */
  double ss, ms, f, p;          /* ms, f, p NaN where they do not apply */
  double df;
} sid_anova_row;

typedef struct sid_rs_fit {
  doe_model_kind model;
  doe_model m;                  /* estimable terms kept (aliased ones removed) */
  size_t n;                     /* runs used (rows with a response) */
  size_t p;                     /* terms kept */
  sid_rs_term *terms;           /* p */
  size_t nremoved;
  char (*removed)[SID_RS_NAME_MAX];   /* aliased with earlier terms: not estimable */
  sid_anova_row *anova;
  size_t nanova;
  double sse, sst, df_error, mse, s, r2, r2_adj, r2_pred, press;
  int has_lof;
  double ss_lof, ss_pe, df_lof, df_pe, f_lof, p_lof;
  double *fitted, *residuals;   /* d->n each (NaN for rows without a response) */
  /* Pareto of effects: terms (not the intercept) by |t| descending; t is
  ** coef/se, or effect/PSE (Lenth) when df_error = 0. */
  size_t npareto;
  size_t *pareto;               /* indices into terms */
  double *pareto_t;             /* standardised effects, same order */
  double pareto_ref;            /* critical |t| at level alpha */
  int lenth;                    /* 1: Lenth's method was used */
  double lenth_pse;
  double alpha_level;
} sid_rs_fit;

/* Fits y (d->n values, NaN = missing, row dropped) over the design's coded
** factors. Terms confounded with earlier ones are removed and listed. */
ds_status sid_rs_fit_design(const doe_design *d, const double *y, doe_model_kind model,
                            double alpha_level, sid_rs_fit *fit, ds_error *err);
void sid_rs_fit_free(sid_rs_fit *fit);
/* Prediction at a coded point. */
double sid_rs_predict(const sid_rs_fit *fit, const double *coded);

#endif
