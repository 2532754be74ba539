/*
** dist.c — distributions for campaign inputs (dist.h): inverse-CDF draws
** from one Philox uniform each, exact moments, canonical descriptions.
*/
#include "dist.h"

#include <math.h>
#include <stdio.h>

double dsl_normal_cdf(double x) {
  /* erfc keeps full relative accuracy in the lower tail, where 1 - Φ would
  ** cancel; the upper tail is handled by callers through symmetry. */
  return 0.5 * erfc(-x / M_SQRT2);
}

/* Wichura, "Algorithm AS 241: The percentage points of the normal
** distribution", Applied Statistics 37 (1988) 477–484, PPND16. */
double dsl_normal_quantile(double p) {
  if (!(p >= 0.0 && p <= 1.0)) return NAN;
  if (p == 0.0) return -HUGE_VAL;
  if (p == 1.0) return HUGE_VAL;
  double q = p - 0.5;
  if (fabs(q) <= 0.425) {
    double r = 0.180625 - q * q;
    double num = (((((((2.5090809287301226727e+3 * r + 3.3430575583588128105e+4) * r +
                       6.7265770927008700853e+4) * r + 4.5921953931549871457e+4) * r +
                     1.3731693765509461125e+4) * r + 1.9715909503065514427e+3) * r +
                   1.3314166789178437745e+2) * r + 3.3871328727963666080e+0);
    double den = (((((((5.2264952788528545610e+3 * r + 2.8729085735721942674e+4) * r +
                       3.9307895800092710610e+4) * r + 2.1213794301586595867e+4) * r +
                     5.3941960214247511077e+3) * r + 6.8718700749205790830e+2) * r +
                   4.2313330701600911252e+1) * r + 1.0);
    return q * num / den;
  }
  double r = q < 0 ? p : 1.0 - p;
  r = sqrt(-log(r));
  double val;
  if (r <= 5.0) {
    r -= 1.6;
    double num = (((((((7.74545014278341407640e-4 * r + 2.27238449892691845833e-2) * r +
                       2.41780725177450611770e-1) * r + 1.27045825245236838258e+0) * r +
                     3.64784832476320460504e+0) * r + 5.76949722146069140550e+0) * r +
                   4.63033784615654529590e+0) * r + 1.42343711074968357734e+0);
    double den = (((((((1.05075007164441684324e-9 * r + 5.47593808499534494600e-4) * r +
                       1.51986665636164571966e-2) * r + 1.48103976427480074590e-1) * r +
                     6.89767334985100004550e-1) * r + 1.67638483018380384940e+0) * r +
                   2.05319162663775882187e+0) * r + 1.0);
    val = num / den;
  } else {
    r -= 5.0;
    double num = (((((((2.01033439929228813265e-7 * r + 2.71155556874348757815e-5) * r +
                       1.24266094738807843860e-3) * r + 2.65321895265761230930e-2) * r +
                     2.96560571828504891230e-1) * r + 1.78482653991729133580e+0) * r +
                   5.46378491116411436990e+0) * r + 6.65790464350110377720e+0);
    double den = (((((((2.04426310338993978564e-15 * r + 1.42151175831644588870e-7) * r +
                       1.84631831751005468180e-5) * r + 7.86869131145613259100e-4) * r +
                     1.48753612908506148525e-2) * r + 1.36929880922735805310e-1) * r +
                   5.99832206555887937690e-1) * r + 1.0);
    val = num / den;
  }
  return q < 0 ? -val : val;
}

const char *dsl_dist_kind_name(dsl_dist_kind kind) {
  switch (kind) {
  case DSL_DIST_FIXED: return "fixed";
  case DSL_DIST_NORMAL: return "normal";
  case DSL_DIST_UNIFORM: return "uniform";
  case DSL_DIST_TRUNCATED_NORMAL: return "truncated_normal";
  case DSL_DIST_LOGNORMAL: return "lognormal";
  }
  return "?";
}

ds_status dsl_dist_make(dsl_dist *d, dsl_dist_kind kind, double a, double b, double c, double dd, ds_error *err) {
  const char *name = dsl_dist_kind_name(kind);
  switch (kind) {
  case DSL_DIST_FIXED:
    if (!isfinite(a)) return ds_fail(err, DS_EINVAL, "dist.fixed: the value must be finite (got %g)", a);
    break;
  case DSL_DIST_NORMAL:
  case DSL_DIST_LOGNORMAL:
    if (!isfinite(a)) return ds_fail(err, DS_EINVAL, "dist.%s: %s must be finite (got %g)", name,
                                     kind == DSL_DIST_NORMAL ? "the mean" : "mu", a);
    if (!(b > 0 && isfinite(b)))
      return ds_fail(err, DS_EINVAL, "dist.%s: %s must be positive (got %g)", name,
                     kind == DSL_DIST_NORMAL ? "the standard deviation" : "sigma", b);
    /* a draw is exp(mu + sigma z) with |z| < 8.3 for every u a double
    ** resolves: it must stay finite (exp overflows past 709.78) */
    if (kind == DSL_DIST_LOGNORMAL && !(fabs(a) + 8.3 * b < 709.0))
      return ds_fail(err, DS_EINVAL,
                     "dist.lognormal: exp(mu \u00b1 8.3 sigma) overflows (mu = %g, sigma = %g): draws would be "
                     "infinite; |mu| + 8.3 sigma must stay below 709", a, b);
    break;
  case DSL_DIST_UNIFORM:
    if (!(isfinite(a) && isfinite(b) && a < b))
      return ds_fail(err, DS_EINVAL, "dist.uniform: need finite lo < hi (got %g, %g)", a, b);
    break;
  case DSL_DIST_TRUNCATED_NORMAL:
    if (!isfinite(a)) return ds_fail(err, DS_EINVAL, "dist.truncated_normal: the mean must be finite (got %g)", a);
    if (!(b > 0 && isfinite(b)))
      return ds_fail(err, DS_EINVAL, "dist.truncated_normal: the standard deviation must be positive (got %g)", b);
    if (!(c < dd) || isnan(c) || isnan(dd))
      return ds_fail(err, DS_EINVAL, "dist.truncated_normal: need lo < hi (got %g, %g)", c, dd);
    /* An interval so far in a tail that its probability underflows cannot
    ** be sampled by inverse CDF; say so instead of returning garbage. */
    if ((c - a) / b > 37.0 || (dd - a) / b < -37.0)
      return ds_fail(err, DS_EINVAL,
                     "dist.truncated_normal: the interval [%g, %g] lies more than 37 standard deviations from the mean %g",
                     c, dd, a);
    break;
  default:
    return ds_fail(err, DS_EINVAL, "unknown distribution kind %d", (int)kind);
  }
  d->kind = kind;
  d->a = a;
  d->b = b;
  d->c = c;
  d->d = dd;
  return DS_OK;
}

/* Standardised truncation limits and the probability mass in between,
** computed in whichever tail keeps the CDF differences accurate. */
static double truncated_quantile(const dsl_dist *d, double u) {
  double alpha = (d->c - d->a) / d->b, beta = (d->d - d->a) / d->b;
  double z;
  if (alpha > 0) {
    /* both limits in the upper tail: use Q(x) = Φ(−x), small and exact */
    double qa = dsl_normal_cdf(-alpha), qb = dsl_normal_cdf(-beta);
    z = -dsl_normal_quantile(qa - u * (qa - qb));
  } else {
    double pa = dsl_normal_cdf(alpha), pb = dsl_normal_cdf(beta);
    z = dsl_normal_quantile(pa + u * (pb - pa));
  }
  double x = d->a + d->b * z;
  /* rounding may put x a hair outside [lo, hi]; the contract is inside */
  if (x < d->c) x = d->c;
  if (x > d->d) x = d->d;
  return x;
}

double dsl_dist_quantile(const dsl_dist *d, double u) {
  switch (d->kind) {
  case DSL_DIST_FIXED: return d->a;
  case DSL_DIST_NORMAL: return d->a + d->b * dsl_normal_quantile(u);
  case DSL_DIST_UNIFORM: return d->a + (d->b - d->a) * u;
  case DSL_DIST_TRUNCATED_NORMAL: return truncated_quantile(d, u);
  case DSL_DIST_LOGNORMAL: return exp(d->a + d->b * dsl_normal_quantile(u));
  }
  return NAN;
}

double dsl_dist_draw(const dsl_dist *d, ds_rng *r) {
  if (d->kind == DSL_DIST_FIXED) return d->a;
  return dsl_dist_quantile(d, ds_rng_uniform(r));
}

static double phi(double x) { return exp(-0.5 * x * x) / sqrt(2.0 * M_PI); }

/* Moments of the truncated normal, standardised: mean shift and variance
** factor. Infinite limits contribute φ = 0 and x φ(x) = 0. */
static void truncated_moments(const dsl_dist *d, double *mean, double *var) {
  double alpha = (d->c - d->a) / d->b, beta = (d->d - d->a) / d->b;
  double z = alpha > 0 ? dsl_normal_cdf(-alpha) - dsl_normal_cdf(-beta) : dsl_normal_cdf(beta) - dsl_normal_cdf(alpha);
  double pa = isinf(alpha) ? 0 : phi(alpha), pb = isinf(beta) ? 0 : phi(beta);
  double apa = isinf(alpha) ? 0 : alpha * pa, bpb = isinf(beta) ? 0 : beta * pb;
  double shift = (pa - pb) / z;
  *mean = d->a + d->b * shift;
  *var = d->b * d->b * (1.0 + (apa - bpb) / z - shift * shift);
}

double dsl_dist_mean(const dsl_dist *d) {
  double m, v;
  switch (d->kind) {
  case DSL_DIST_FIXED: return d->a;
  case DSL_DIST_NORMAL: return d->a;
  case DSL_DIST_UNIFORM: return 0.5 * (d->a + d->b);
  case DSL_DIST_TRUNCATED_NORMAL: truncated_moments(d, &m, &v); return m;
  case DSL_DIST_LOGNORMAL: return exp(d->a + 0.5 * d->b * d->b);
  }
  return NAN;
}

double dsl_dist_variance(const dsl_dist *d) {
  double m, v, s2;
  switch (d->kind) {
  case DSL_DIST_FIXED: return 0.0;
  case DSL_DIST_NORMAL: return d->b * d->b;
  case DSL_DIST_UNIFORM: return (d->b - d->a) * (d->b - d->a) / 12.0;
  case DSL_DIST_TRUNCATED_NORMAL: truncated_moments(d, &m, &v); return v;
  case DSL_DIST_LOGNORMAL:
    s2 = d->b * d->b;
    return expm1(s2) * exp(2.0 * d->a + s2);
  }
  return NAN;
}

void dsl_dist_describe(const dsl_dist *d, int exact, char *buf, size_t size) {
  const char *f = exact ? "%.17g" : "%.6g";
  char a[32], b[32], c[32], e[32];
  snprintf(a, sizeof a, f, d->a);
  snprintf(b, sizeof b, f, d->b);
  snprintf(c, sizeof c, f, d->c);
  snprintf(e, sizeof e, f, d->d);
  switch (d->kind) {
  case DSL_DIST_FIXED: snprintf(buf, size, "fixed(%s)", a); break;
  case DSL_DIST_NORMAL: snprintf(buf, size, "normal(mean = %s, std = %s)", a, b); break;
  case DSL_DIST_UNIFORM: snprintf(buf, size, "uniform(lo = %s, hi = %s)", a, b); break;
  case DSL_DIST_TRUNCATED_NORMAL:
    snprintf(buf, size, "truncated_normal(mean = %s, std = %s, lo = %s, hi = %s)", a, b, c, e);
    break;
  case DSL_DIST_LOGNORMAL: snprintf(buf, size, "lognormal(mu = %s, sigma = %s)", a, b); break;
  }
}
