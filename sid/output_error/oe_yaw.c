/*
** oe_yaw.c — the MSBS yaw model of the output-error engine (oe_yaw.h):
** right-hand side, analytic Jacobians, conditions from the metadata and
** start values from the data.
*/
#include "oe_yaw.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "record_keys.h"

enum { P_CN0, P_CNB, P_CNR, P_PSI0, P_PSIDOT0, P_BIAS, P_KM, P_CM, P_COUNT };
enum { U_BX, U_BY, U_VY };

/* The parameters as the joint fit (wind-on with its wind-off release)
** frees them. A wind-on record alone keeps the suspension at the rig's
** nominal (its stiffness and Cnβ, its damping and Cnr, are not separable
** from one release); a wind-off record alone has no aerodynamics to
** estimate. yaw_model_create copies this table and clears those flags. */
static const sid_oe_param_info yaw_params[P_COUNT] = {
  /* name                   unit          per_run free scale  search box */
  { "Cn0",                  "",           0, 1, 0.01,  -0.5, 0.5 },
  { "Cnb",                  "1/rad",      0, 1, 0.1,   -2.0, 3.0 },
  { "Cnr",                  "1/rad",      0, 1, 0.05,  -5.0, 5.0 },
  { "psi0",                 "rad",        1, 1, 0.01,  -0.1, 0.1 },
  { "psi_dot0",             "rad/s",      1, 1, 0.1,   -2.0, 2.0 },
  { "psi_bias",             "rad",        1, 0, 0.01,  -0.05, 0.05 },
  { "core_moment",          "A m^2",      0, 1, 1.0,   0.5, 20.0 },
  { "magnetic_damping",     "N m s/rad",  0, 1, 1e-5,  -1e-4, 1e-4 },
};
typedef struct yaw_model {
  sid_oe_model base;
  sid_oe_param_info param[P_COUNT];  /* yaw_params with this case's free flags */
  sid_oe_yaw_conditions c;
  double K;       /* q̄ S d, N m */
  double k;       /* d/(2V), s */
  double inv_V;   /* 1/V (0 wind off) */
  double inv_I;   /* 1/Izz */
  int has_vy;
  /* The inputs as natural cubic splines through the record's samples (the
  ** model's own, nu = 0 for the engine): the engine's linear interpolation
  ** has a kink at every sample, and at each kink CVODES's error estimate
  ** fails — measured: sensitivities good to only ~1e-3 and a noise-free
  ** fit taking 80 s of CPU. The spline is C², the states C⁴. */
  size_t n;
  double t0, dt;          /* a uniform grid (checked): index = (t − t0)/dt */
  double *t, *val[3], *d2[3];
} yaw_model;

static void yaw_destroy(sid_oe_model *mm) {
  yaw_model *m = (yaw_model *)mm;
  free(m->t);
  for (int j = 0; j < 3; j++) free(m->val[j]), free(m->d2[j]);
  free(m);
}

/* Natural cubic spline second derivatives of y on x (Thomas algorithm;
** work: n scratch values). */
static void spline_d2(const double *x, const double *y, size_t n, double *d2, double *work) {
  d2[0] = work[0] = 0;
  for (size_t i = 1; i + 1 < n; i++) {
    double sig = (x[i] - x[i - 1]) / (x[i + 1] - x[i - 1]), p = sig * d2[i - 1] + 2;
    d2[i] = (sig - 1) / p;
    double dy = (y[i + 1] - y[i]) / (x[i + 1] - x[i]) - (y[i] - y[i - 1]) / (x[i] - x[i - 1]);
    work[i] = (6 * dy / (x[i + 1] - x[i - 1]) - sig * work[i - 1]) / p;
  }
  d2[n - 1] = 0;
  for (size_t i = n - 1; i-- > 0;) d2[i] = d2[i] * d2[i + 1] + work[i];
}

/* The inputs at t (held at the ends). */
static void inputs_at(const yaw_model *m, double t, double *u) {
  size_t n = m->n, i;
  if (t <= m->t[0] || t >= m->t[n - 1]) {
    size_t e = t <= m->t[0] ? 0 : n - 1;
    for (int j = 0; j < 3; j++) u[j] = m->val[j] ? m->val[j][e] : 0;
    return;
  }
  double fi = floor((t - m->t0) / m->dt);
  i = fi < 0 ? 0 : (size_t)fi;
  if (i > n - 2) i = n - 2;
  /* rounding of the index near a sample: step to the right interval */
  while (i > 0 && m->t[i] > t) i--;
  while (i + 2 < n && m->t[i + 1] <= t) i++;
  double h = m->t[i + 1] - m->t[i], a = (m->t[i + 1] - t) / h, b = 1 - a;
  for (int j = 0; j < 3; j++)
    u[j] = m->val[j] ? a * m->val[j][i] + b * m->val[j][i + 1] +
                           ((a * a * a - a) * m->d2[j][i] + (b * b * b - b) * m->d2[j][i + 1]) * h * h / 6
                     : 0;
}

/* The sideslip of the model yawed by ψ moving sideways at vy, and dβ/dψ. */
static int sideslip(const yaw_model *m, double psi, double vy, double *beta, double *dbeta) {
  double s = -sin(psi) + vy * m->inv_V * cos(psi);
  if (!(fabs(s) < 1)) return 1;
  *beta = asin(s);
  *dbeta = (-cos(psi) - vy * m->inv_V * sin(psi)) / sqrt(1 - s * s);
  return 0;
}

static int yaw_rhs(const sid_oe_model *mm, double t, const double *x, const double *th, const double *u_engine,
                   double *f) {
  const yaw_model *m = (const yaw_model *)mm;
  (void)u_engine;
  double u[3];
  inputs_at(m, t, u);
  double psi = x[0], r = x[1];
  if (!isfinite(psi) || !isfinite(r)) return 1;
  double moment = th[P_KM] * (u[U_BY] * cos(psi) - u[U_BX] * sin(psi)) - th[P_CM] * r;
  if (m->K > 0) {
    double beta, db;
    if (sideslip(m, psi, u[U_VY], &beta, &db)) return 1;
    moment += m->K * (th[P_CN0] + th[P_CNB] * beta + th[P_CNR] * m->k * r);
  }
  f[0] = r;
  f[1] = moment * m->inv_I;
  return 0;
}

static int yaw_jac(const sid_oe_model *mm, double t, const double *x, const double *th, const double *u_engine,
                   double *A, double *B) {
  const yaw_model *m = (const yaw_model *)mm;
  (void)u_engine;
  double u[3];
  inputs_at(m, t, u);
  double psi = x[0], r = x[1], iI = m->inv_I, beta = 0, db = 0;
  if (m->K > 0 && sideslip(m, psi, u[U_VY], &beta, &db)) return 1;
  double mag = u[U_BY] * cos(psi) - u[U_BX] * sin(psi);
  A[0] = 0;
  A[1] = 1;
  A[2] = (-th[P_KM] * (u[U_BY] * sin(psi) + u[U_BX] * cos(psi)) + m->K * th[P_CNB] * db) * iI;
  A[3] = (-th[P_CM] + m->K * th[P_CNR] * m->k) * iI;
  if (B) {
    double *b1 = B + P_COUNT;
    memset(B, 0, 2 * P_COUNT * sizeof *B);
    b1[P_CN0] = m->K * iI;
    b1[P_CNB] = m->K * beta * iI;
    b1[P_CNR] = m->K * m->k * r * iI;
    b1[P_KM] = mag * iI;
    b1[P_CM] = -r * iI;
  }
  return 0;
}

static void yaw_output(const sid_oe_model *mm, double t, const double *x, const double *th, const double *u, double *y,
                       double *C, double *D) {
  (void)mm, (void)t, (void)u;
  y[0] = x[0] + th[P_BIAS];
  if (C) C[0] = 1, C[1] = 0;
  if (D) {
    memset(D, 0, P_COUNT * sizeof *D);
    D[P_BIAS] = 1;
  }
}

static void yaw_initial(const sid_oe_model *mm, const double *th, double *x0, double *X0) {
  (void)mm;
  x0[0] = th[P_PSI0];
  x0[1] = th[P_PSIDOT0];
  if (X0) {
    memset(X0, 0, 2 * P_COUNT * sizeof *X0);
    X0[P_PSI0] = 1;
    X0[P_COUNT + P_PSIDOT0] = 1;
  }
}

static const sid_oe_model_ops yaw_ops = {
  .name = "msbs", .destroy = yaw_destroy, .rhs = yaw_rhs, .jac = yaw_jac, .output = yaw_output,
  .initial = yaw_initial,
};

static void channel_name(char *dst, const char *base, int wind_off) {
  snprintf(dst, DS_NAME_MAX, "%s%s", wind_off ? "tare_" : "", base);
}

ds_status sid_oe_yaw_conditions_from_dataset(sid_oe_yaw_conditions *c, const ds_dataset *ds, int wind_off,
                                             ds_error *err) {
  memset(c, 0, sizeof *c);
  channel_name(c->psi_channel, "cam_psi", wind_off);
  /* the field as recorded carries the current recorders' white noise,
  ** which the core never felt: the Wiener-smoothed record (sid.smooth's
  ** map_Bx_smooth, which sid.msbs_yaw adds) when there is one */
  channel_name(c->bx_channel, "map_Bx_smooth", wind_off);
  channel_name(c->by_channel, "map_By_smooth", wind_off);
  if (!ds_dataset_find(ds, c->bx_channel) || !ds_dataset_find(ds, c->by_channel)) {
    channel_name(c->bx_channel, "map_Bx", wind_off);
    channel_name(c->by_channel, "map_By", wind_off);
  }
  channel_name(c->vy_channel, "eps_y_dot", wind_off);
  if (!ds_dataset_find(ds, c->vy_channel)) c->vy_channel[0] = '\0';
  double wind = 1;
  ds_dataset_get_number(ds, DS_KEY_WIND, &wind);
  /* the measured q̄ of a wind-off record is the mean of the transducer's
  ** noise, not a dynamic pressure */
  if (!wind_off && wind != 0) {
    c->qbar_pa = c->velocity_mps = NAN;
    ds_dataset_get_number(ds, DS_KEY_QBAR_MEASURED, &c->qbar_pa);
    ds_dataset_get_number(ds, DS_KEY_VELOCITY_MEASURED, &c->velocity_mps);
  }
  double d = NAN, izz = NAN, km = NAN;
  ds_dataset_get_number(ds, DS_KEY_DIAMETER, &d);
  ds_dataset_get_number(ds, DS_KEY_IZZ, &izz);
  ds_dataset_get_number(ds, DS_KEY_CORE_MOMENT, &km);
  c->diameter_m = d, c->inertia_kgm2 = izz, c->core_moment_Am2 = km;
  if (!ds_dataset_get_number(ds, DS_KEY_AREA, &c->area_m2)) c->area_m2 = M_PI * d * d / 4;
  const int on = !wind_off && wind != 0;
  const char *bad = !(d > 0)                           ? DS_KEY_DIAMETER
                    : !(izz > 0)                       ? DS_KEY_IZZ
                    : !(km > 0)                        ? DS_KEY_CORE_MOMENT
                    : on && !(c->qbar_pa > 0)          ? DS_KEY_QBAR_MEASURED
                    : on && !(c->velocity_mps > 0)     ? DS_KEY_VELOCITY_MEASURED
                                                       : NULL;
  if (bad)
    return ds_fail(err, DS_EINVAL,
                   "the MSBS yaw model needs a positive '%s' in the data set's metadata (an MSBS record of "
                   "facility.msbs has it)", bad);
  const char *need[3] = { c->psi_channel, c->bx_channel, c->by_channel };
  for (int i = 0; i < 3; i++)
    if (!ds_dataset_find(ds, need[i]))
      return ds_fail(err, DS_ENOTFOUND,
                     "the MSBS yaw model needs the channel '%s' (the camera's yaw and the rig's field at the core)",
                     need[i]);
  return DS_OK;
}

/* Start values: ψ0, ψ̇0 from a quadratic through the first samples, and
** m̂ (wind off) or Cnβ (wind on) from the frequency counted by upward
** crossings, with hysteresis, of the second half's mean, while they are
** regular. */
static void guess_from_data(yaw_model *m, const ds_dataset *ds) {
  const double *t = ds_dataset_values(ds, "t", NULL), *z = ds_dataset_values(ds, m->c.psi_channel, NULL);
  const double *bx = ds_dataset_values(ds, m->c.bx_channel, NULL);
  size_t n = ds->nsamples;
  if (!t || !z || !bx || n < 32) return;
  const size_t nl = 9;
  double S[5] = { 0 }, Tz[3] = { 0 }, span = t[nl - 1] - t[0];
  if (!(span > 0)) return;
  for (size_t i = 0; i < nl; i++) {
    double tau = (t[i] - t[0]) / span, pw = 1;
    for (int k = 0; k < 5; k++) {
      S[k] += pw;
      if (k < 3) Tz[k] += pw * z[i];
      pw *= tau;
    }
  }
  /* Cramer's rule on the 3 × 3 normal equations */
  double a[3][3] = { { S[0], S[1], S[2] }, { S[1], S[2], S[3] }, { S[2], S[3], S[4] } };
  double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
               a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  if (det != 0) {
    double d0 = Tz[0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (Tz[1] * a[2][2] - a[1][2] * Tz[2]) +
                a[0][2] * (Tz[1] * a[2][1] - a[1][1] * Tz[2]);
    double d1 = a[0][0] * (Tz[1] * a[2][2] - a[1][2] * Tz[2]) - Tz[0] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                a[0][2] * (a[1][0] * Tz[2] - Tz[1] * a[2][0]);
    m->base.theta[P_PSI0] = d0 / det;
    m->base.theta[P_PSIDOT0] = d1 / det / span;
  }
  double mean = 0, var = 0;
  for (size_t i = n / 2; i < n; i++) mean += z[i];
  mean /= (double)(n - n / 2);
  for (size_t i = 0; i < n; i++) var += (z[i] - mean) * (z[i] - mean);
  double h = 0.2 * sqrt(var / (double)n), up[64];
  int state = 0, ups = 0;
  for (size_t i = 0; i < n && ups < 64; i++) {
    double dz = z[i] - mean;
    if (dz < -h) state = -1;
    else if (dz > h && state == -1) {
      state = 1;
      up[ups++] = t[i];
    }
  }
  if (ups < 3) return;
  /* the period: the crossings' intervals from the release on while they
  ** stay within ±40 % of the first two's mean — once a damped swing has
  ** fallen to the hysteresis, a crossing is missed or the camera's noise
  ** makes one (measured: a record counted 3.8 Hz for its 6.4 Hz) */
  double p0 = 0.5 * (up[2] - up[0]), sum = up[2] - up[0];
  int used = 2;
  if (!(p0 > 0)) return;
  for (int k = 3; k < ups; k++) {
    double dt = up[k] - up[k - 1];
    if (dt < 0.6 * p0 || dt > 1.4 * p0) break;
    sum += dt, used++;
  }
  double w = 2 * M_PI * used / sum, ktot = w * w / m->inv_I, bm = 0;
  for (size_t i = 0; i < n; i++) bm += bx[i] / (double)n;
  /* the magnetic spring is m̂ Bx, the aerodynamic one q̄ S d Cnβ */
  if (m->K > 0) m->base.theta[P_CNB] = (ktot - m->base.theta[P_KM] * bm) / m->K;
  else if (bm > 0) m->base.theta[P_KM] = ktot / bm;
}

/* The input channels of ds as splines (a copy: the model outlives nothing
** but must not depend on the data set's lifetime). */
static ds_status load_inputs(yaw_model *m, const ds_dataset *ds, ds_error *err) {
  if (!ds) return ds_fail(err, DS_EINVAL, "MSBS yaw model: the record is needed (its field and velocity inputs)");
  size_t n = ds->nsamples;
  const double *t = ds_dataset_values(ds, "t", err);
  if (!t) return err ? err->status : DS_ENOTFOUND;
  if (n < 4) return ds_fail(err, DS_EINVAL, "MSBS yaw model: %zu samples (at least 4)", n);
  for (size_t k = 1; k < n; k++)
    if (!(t[k] > t[k - 1]))
      return ds_fail(err, DS_EINVAL, "MSBS yaw model: the times must increase (sample %zu: %g after %g)", k + 1, t[k],
                     t[k - 1]);
  const char *names[3] = { m->c.bx_channel, m->c.by_channel, m->has_vy ? m->c.vy_channel : NULL };
  m->n = n;
  m->t0 = t[0];
  m->dt = (t[n - 1] - t[0]) / (double)(n - 1);
  double *work = malloc(n * sizeof *work);
  if (!(m->t = malloc(n * sizeof *m->t)) || !work) goto nomem;
  memcpy(m->t, t, n * sizeof *t);
  for (int j = 0; j < 3; j++) {
    if (!names[j]) continue;
    const double *v = ds_dataset_values(ds, names[j], err);
    if (!v) {
      free(work);
      return err ? err->status : DS_ENOTFOUND;
    }
    for (size_t k = 0; k < n; k++)
      if (!isfinite(v[k])) {
        free(work);
        return ds_fail(err, DS_EINVAL, "MSBS yaw model: channel '%s' has a missing value at sample %zu", names[j],
                       k + 1);
      }
    if (!(m->val[j] = malloc(n * sizeof *v)) || !(m->d2[j] = malloc(n * sizeof *v))) goto nomem;
    memcpy(m->val[j], v, n * sizeof *v);
    spline_d2(m->t, m->val[j], n, m->d2[j], work);
  }
  free(work);
  return DS_OK;
nomem:
  free(work);
  return ds_fail(err, DS_ENOMEM, "MSBS yaw model: out of memory for %zu samples", n);
}

sid_oe_model *sid_oe_yaw_new(const sid_oe_yaw_conditions *c, const ds_dataset *ds, int joint, ds_error *err) {
  if (!(c->qbar_pa >= 0) || !(c->velocity_mps >= 0) || (c->qbar_pa > 0) != (c->velocity_mps > 0) ||
      !(c->diameter_m > 0) || !(c->area_m2 > 0) || !(c->inertia_kgm2 > 0) || !(c->core_moment_Am2 > 0)) {
    ds_fail(err, DS_EINVAL,
            "MSBS yaw model: diameter, area, Izz and the core moment must be positive, qbar and velocity both "
            "positive or both zero (wind off) (got qbar %g Pa, V %g m/s, d %g m, S %g m², Izz %g kg m², "
            "core moment %g A m²)",
            c->qbar_pa, c->velocity_mps, c->diameter_m, c->area_m2, c->inertia_kgm2, c->core_moment_Am2);
    return NULL;
  }
  yaw_model *m = calloc(1, sizeof *m);
  if (!m) {
    ds_fail(err, DS_ENOMEM, "MSBS yaw model: out of memory");
    return NULL;
  }
  m->c = *c;
  m->K = c->qbar_pa * c->area_m2 * c->diameter_m;
  m->k = c->velocity_mps > 0 ? c->diameter_m / (2 * c->velocity_mps) : 0;
  m->inv_V = c->velocity_mps > 0 ? 1 / c->velocity_mps : 0;
  m->inv_I = 1 / c->inertia_kgm2;
  m->has_vy = c->vy_channel[0] != '\0';
  sid_oe_model *b = &m->base;
  b->ops = &yaw_ops;
  b->nx = 2;
  b->np = P_COUNT;
  b->nu = 0;   /* the inputs are the model's own splines */
  if (load_inputs(m, ds, err) != DS_OK) {
    yaw_destroy(b);
    return NULL;
  }
  b->ny = 1;
  memcpy(m->param, yaw_params, sizeof m->param);
  if (m->K == 0) {
    m->param[P_CN0].default_free = m->param[P_CNB].default_free = m->param[P_CNR].default_free = 0;
  } else if (!joint) {
    m->param[P_KM].default_free = m->param[P_CM].default_free = 0;
  }
  b->param = m->param;
  b->theta[P_CNB] = 0.1;
  b->theta[P_KM] = c->core_moment_Am2;
  snprintf(b->output[0], DS_NAME_MAX, "%s", c->psi_channel);
  /* the camera's yaw is a frame every sample_rate / camera_frame_rate
  ** samples, interpolated linearly between frames: its noise is the
  ** frames' (the engine's residual-vs-noise check measures it there) */
  double frame_rate = NAN;
  const double *tt = ds ? ds_dataset_values(ds, "t", NULL) : NULL;
  if (tt && ds->nsamples > 1 && ds_dataset_get_number(ds, DS_KEY_CAMERA_FRAME_RATE, &frame_rate) && frame_rate > 0 &&
      tt[1] > tt[0]) {
    double every = 1 / ((tt[1] - tt[0]) * frame_rate);
    if (every > 1.5 && fabs(every - nearbyint(every)) < 1e-6 * every) b->output_stride[0] = (size_t)nearbyint(every);
  }
  snprintf(b->description, sizeof b->description, "MSBS yaw: qbar %.6g Pa, V %.6g m/s, d %.6g m, Izz %.6g kg m^2%s",
           c->qbar_pa, c->velocity_mps, c->diameter_m, c->inertia_kgm2, m->has_vy ? ", lateral velocity" : "");
  if (ds) guess_from_data(m, ds);
  return b;
}

size_t sid_oe_yaw_models_for_dataset(const ds_dataset *ds, int tare, sid_oe_model **models, ds_error *err) {
  int has_tare = ds_dataset_find(ds, "tare_cam_psi") != NULL;
  if (tare > 0 && !has_tare) {
    ds_fail(err, DS_ENOTFOUND,
            "the data set has no wind-off release (channel 'tare_cam_psi'; run facility.msbs with tare = true)");
    return 0;
  }
  if (tare < 0) tare = has_tare;
  sid_oe_yaw_conditions c;
  if (sid_oe_yaw_conditions_from_dataset(&c, ds, 0, err)) return 0;
  if (!tare) {
    models[0] = sid_oe_yaw_new(&c, ds, 0, err);
    return models[0] ? 1 : 0;
  }
  sid_oe_yaw_conditions co;
  if (sid_oe_yaw_conditions_from_dataset(&co, ds, 1, err)) return 0;
  models[1] = sid_oe_yaw_new(&co, ds, 1, err);
  if (!models[1]) return 0;
  snprintf(models[1]->label, sizeof models[1]->label, "tare");
  /* the wind-on model starts from the moment the wind-off frequency gives,
  ** so that its Cnβ guess does not absorb the magnetic spring */
  c.core_moment_Am2 = models[1]->theta[P_KM];
  models[0] = sid_oe_yaw_new(&c, ds, 1, err);
  if (!models[0]) {
    sid_oe_model_free(models[1]);
    models[1] = NULL;
    return 0;
  }
  return 2;
}
