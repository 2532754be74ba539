/*
** turbulence.c — Dryden gust grids (turbulence.h).
**
** u: first-order Gauss–Markov, τ = L_u/V: g_{k+1} = e^{−h/τ} g_k + σ √(1 − e^{−2h/τ}) n_k.
** v, w: the shaping filter (1 + √3 τ s)/(1 + τ s)², τ = L/V, as the
** companion system x1' = x2, x2' = −x1/τ² − 2 x2/τ + ξ (unit white noise),
** output c·x with c = (1, √3 τ). Its stationary covariance is
** P = diag(τ³/4, τ/4), so c P cᵀ = τ³ and g = σ c·x / τ^{3/2}. The exact
** one-step transition is Φ = e^{−h/τ} (I + N h), N = A + I/τ (nilpotent),
** and the exact one-step noise covariance is Q = P − Φ P Φᵀ.
*/
#include "turbulence.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ds_limits.h"

ds_status ds_dryden_resolve(const ds_dryden_spec *in, double sigma[3], double length[3], ds_error *err) {
  assert(in && sigma && length);
  if (!(in->airspeed_m_s > 0))
    return ds_fail(err, DS_EINVAL, "turbulence needs a positive airspeed (got %g m/s)", in->airspeed_m_s);
  if (!(in->length_m[0] > 0))
    return ds_fail(err, DS_EINVAL, "turbulence length scale must be positive (got %g m)", in->length_m[0]);
  if (in->intensity < 0 || !isfinite(in->intensity))
    return ds_fail(err, DS_EINVAL, "turbulence intensity must be >= 0 (got %g)", in->intensity);
  for (int i = 0; i < 3; i++) {
    sigma[i] = in->sigma_m_s[i] > 0 ? in->sigma_m_s[i] : in->intensity * in->airspeed_m_s;
    length[i] = i == 0 || !(in->length_m[i] > 0) ? (i == 0 ? in->length_m[0] : in->length_m[0] / 2) : in->length_m[i];
  }
  return DS_OK;
}

double ds_dryden_psd(const ds_dryden_spec *spec, int axis, double omega) {
  double sigma[3], L[3];
  if (ds_dryden_resolve(spec, sigma, L, NULL) != DS_OK) return NAN;
  double V = spec->airspeed_m_s, x = L[axis] * omega / V, x2 = x * x;
  if (axis == 0) return sigma[0] * sigma[0] * 2 * L[0] / (M_PI * V) / (1 + x2);
  return sigma[axis] * sigma[axis] * L[axis] / (M_PI * V) * (1 + 3 * x2) / ((1 + x2) * (1 + x2));
}

void ds_turbulence_free(ds_turbulence *tb) {
  for (int i = 0; i < 3; i++) {
    free(tb->g[i]);
    tb->g[i] = NULL;
  }
  tb->n = 0;
}

/* The exact one-step coefficients of the first-order process: decay a and
** innovation b (expm1: accurate when h << τ). */
static void first_order_coefficients(double sigma, double tau, double h, double *a, double *b) {
  *a = exp(-h / tau);
  *b = sigma * sqrt(-expm1(-2 * h / tau));
}

static void first_order(double *g, size_t n, double sigma, double tau, double h, ds_rng *rng) {
  double a, b;
  first_order_coefficients(sigma, tau, h, &a, &b);
  g[0] = sigma * ds_rng_normal(rng);
  for (size_t k = 1; k < n; k++) g[k] = a * g[k - 1] + b * ds_rng_normal(rng);
}

void ds_gust_generate(ds_rng *r, double intensity, double velocity, double length_scale_m,
                      double dt, size_t n, double *u, double *w) {
  double sigma = intensity * velocity;
  if (!(sigma > 0) || !(length_scale_m > 0) || n == 0) {
    for (size_t i = 0; i < n; i++) u[i] = w[i] = 0;
    return;
  }
  double a, b;
  first_order_coefficients(sigma, length_scale_m / velocity, dt, &a, &b);
  /* started from the stationary distribution; u and w draw alternately, so
  ** a record's gusts do not depend on its length */
  u[0] = sigma * ds_rng_normal(r);
  w[0] = sigma * ds_rng_normal(r);
  for (size_t i = 1; i < n; i++) {
    u[i] = a * u[i - 1] + b * ds_rng_normal(r);
    w[i] = a * w[i - 1] + b * ds_rng_normal(r);
  }
}

static void second_order(double *g, size_t n, double sigma, double tau, double h, ds_rng *rng) {
  double e = exp(-h / tau);
  /* Φ = e (I + N h), N = [[1/τ, 1], [−1/τ², −1/τ]] */
  double F[2][2] = { { e * (1 + h / tau), e * h }, { -e * h / (tau * tau), e * (1 - h / tau) } };
  double P11 = tau * tau * tau / 4, P22 = tau / 4;
  /* Q = P − Φ P Φᵀ */
  double Q11 = P11 - (F[0][0] * F[0][0] * P11 + F[0][1] * F[0][1] * P22);
  double Q12 = -(F[0][0] * F[1][0] * P11 + F[0][1] * F[1][1] * P22);
  double Q22 = P22 - (F[1][0] * F[1][0] * P11 + F[1][1] * F[1][1] * P22);
  /* Cholesky (guarded against round-off for very small h/τ) */
  double l11 = sqrt(fmax(Q11, 0)), l21 = l11 > 0 ? Q12 / l11 : 0, l22 = sqrt(fmax(Q22 - l21 * l21, 0));
  double c1 = 1, c2 = sqrt(3.0) * tau, scale = sigma / pow(tau, 1.5);
  double x1 = sqrt(P11) * ds_rng_normal(rng), x2 = sqrt(P22) * ds_rng_normal(rng);
  g[0] = scale * (c1 * x1 + c2 * x2);
  for (size_t k = 1; k < n; k++) {
    double z1 = ds_rng_normal(rng), z2 = ds_rng_normal(rng);
    double y1 = F[0][0] * x1 + F[0][1] * x2 + l11 * z1;
    double y2 = F[1][0] * x1 + F[1][1] * x2 + l21 * z1 + l22 * z2;
    x1 = y1, x2 = y2;
    g[k] = scale * (c1 * x1 + c2 * x2);
  }
}

ds_status ds_turbulence_generate(ds_turbulence *tb, const ds_dryden_spec *spec, double duration_s, double dt,
                                 const double axes[3][3], ds_rng *rng, ds_error *err) {
  memset(tb, 0, sizeof *tb);
  double sigma[3], L[3];
  ds_status st = ds_dryden_resolve(spec, sigma, L, err);
  if (st != DS_OK) return st;
  if (!(dt > 0) || !(duration_s >= 0))
    return ds_fail(err, DS_EINVAL, "turbulence grid step and duration must be positive (got %g s, %g s)", dt,
                   duration_s);
  double steps = ceil(duration_s / dt - 1e-9);
  if ((st = ds_check_sample_budget(steps + 3, 3, "turbulence grid", err)) != DS_OK) return st;
  tb->n = (size_t)steps + 3; /* one point either side for the cubic's end slopes */
  tb->dt = dt;
  for (int i = 0; i < 3; i++) {
    tb->g[i] = malloc(tb->n * sizeof *tb->g[i]);
    if (!tb->g[i]) {
      ds_turbulence_free(tb);
      return ds_fail(err, DS_ENOMEM, "out of memory for a turbulence grid of %zu points", tb->n);
    }
  }
  double V = spec->airspeed_m_s;
  first_order(tb->g[0], tb->n, sigma[0], L[0] / V, dt, rng);
  second_order(tb->g[1], tb->n, sigma[1], L[1] / V, dt, rng);
  second_order(tb->g[2], tb->n, sigma[2], L[2] / V, dt, rng);
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) tb->axes[i][j] = axes ? axes[i][j] : (i == j);
  return DS_OK;
}

/* Grid index k holds time (k − 1) dt: point 0 is the extra one before t = 0. */
void ds_turbulence_sample(const ds_turbulence *tb, double t, double gust[3], double rate[3]) {
  double loc[3] = { 0, 0, 0 }, dloc[3] = { 0, 0, 0 };
  if (tb->n >= 4) {
    double x = t / tb->dt + 1;
    if (x < 1) x = 1;
    if (x > (double)(tb->n - 2)) x = (double)(tb->n - 2);
    size_t k = (size_t)x;
    if (k > tb->n - 3) k = tb->n - 3;
    double s = x - (double)k;
    double s2 = s * s, s3 = s2 * s;
    double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
    for (int i = 0; i < 3; i++) {
      const double *g = tb->g[i];
      double p0 = g[k], p1 = g[k + 1];
      double m0 = 0.5 * (g[k + 1] - g[k - 1]), m1 = 0.5 * (g[k + 2] - g[k]);   /* Catmull–Rom slopes */
      loc[i] = h00 * p0 + h10 * m0 + h01 * p1 + h11 * m1;
      dloc[i] = (d00 * p0 + d10 * m0 + d01 * p1 + d11 * m1) / tb->dt;
    }
  }
  for (int j = 0; j < 3; j++) {
    gust[j] = tb->axes[0][j] * loc[0] + tb->axes[1][j] * loc[1] + tb->axes[2][j] * loc[2];
    rate[j] = tb->axes[0][j] * dloc[0] + tb->axes[1][j] * dloc[1] + tb->axes[2][j] * dloc[2];
  }
}

void ds_turbulence_piece_at(const ds_turbulence *tb, size_t k, ds_turbulence_piece *p) {
  memset(p, 0, sizeof *p);
  p->dt = tb->dt;
  if (tb->n < 4) {
    p->t0 = (double)k * tb->dt;
    return;
  }
  if (k > tb->n - 4) k = tb->n - 4;
  p->t0 = (double)k * tb->dt;
  const size_t g0 = k + 1;   /* grid index of the interval's start (index 0 is the point before t = 0) */
  double a[3][4];
  for (int i = 0; i < 3; i++) {
    const double *g = tb->g[i];
    double p0 = g[g0], p1 = g[g0 + 1];
    double m0 = 0.5 * (g[g0 + 1] - g[g0 - 1]), m1 = 0.5 * (g[g0 + 2] - g[g0]);   /* Catmull–Rom slopes */
    /* the Hermite basis h00 p0 + h10 m0 + h01 p1 + h11 m1 in powers of s */
    a[i][0] = p0;
    a[i][1] = m0;
    a[i][2] = 3 * (p1 - p0) - 2 * m0 - m1;
    a[i][3] = 2 * (p0 - p1) + m0 + m1;
  }
  for (int j = 0; j < 3; j++)
    for (int q = 0; q < 4; q++) p->c[j][q] = tb->axes[0][j] * a[0][q] + tb->axes[1][j] * a[1][q] + tb->axes[2][j] * a[2][q];
}

void ds_turbulence_piece_eval(const ds_turbulence_piece *p, double t, double gust[3], double rate[3]) {
  const double s = (t - p->t0) / p->dt, idt = 1 / p->dt;
  for (int j = 0; j < 3; j++) {
    const double *c = p->c[j];
    gust[j] = c[0] + s * (c[1] + s * (c[2] + s * c[3]));
    rate[j] = (c[1] + s * (2 * c[2] + s * (3 * c[3]))) * idt;
  }
}

void ds_turbulence_wind(void *ctx, double t, const double pos_m[3], double wind[3], double wind_rate[3]) {
  ds_turbulence_sample(ctx, t, wind, wind_rate);
}
