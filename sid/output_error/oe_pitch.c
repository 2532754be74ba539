/*
** oe_pitch.c — the 1-DOF pitch model of the TDT free-to-oscillate and
** torque-mode forced-oscillation rigs, as an output-error model (oe_model.h):
**
**   I α̈ = K [Cm0 + Cma α + Cmq k α̇] + g_s sin α + g_c cos α
**         − c_v α̇ − c_c tanh(α̇/ε) + T(t),       K = q̄ S c̄,  k = c̄/(2V)
**
** with the analytic Jacobians the CVODES sensitivities need. The Coulomb
** term uses a smooth sign so that the right-hand side stays differentiable;
** ε (rad/s) is small against the oscillation's rates, so the smooth and the
** true sign differ only in the last moments of a decay.
**
** Also here: the conditions read from a data set's metadata and the
** default start values guessed from the data (initial states from the first
** samples, Cma from the oscillation frequency; for an FTO record with its
** tare also the friction, Cmq and the initial rates from the two decay
** envelopes: decay_start).
*/
#include "oe_model.h"
#include "oe_yaw.h"
#include "output_error.h"
#include "record_keys.h"
#include "solve3.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The domain of the pitch model's α (see pitch_rhs). */
#define PITCH_ALPHA_MAX_RAD (2 * M_PI)

enum { P_CM0, P_CMA, P_CMQ, P_ALPHA0, P_ALPHADOT0, P_BIAS, P_CV, P_CC, P_KS, P_AS, P_COUNT };

/* The default free set is a plain pitch record's (aerodynamics and initial
** states); a TDT free-to-oscillate record fitted with its wind-off tare also
** frees its mechanism (centring spring, bearing friction), unknown and
** estimated with the aerodynamics: free_mechanism() sets those flags on the
** model's own copy of the table. */
static const sid_oe_param_info pitch_params[P_COUNT] = {
  /* name                unit         per_run free  scale  search box */
  { "Cm0",              "",          0, 0, 0.01,  -0.5, 0.5 },
  { "Cma",              "1/rad",     0, 1, 0.1,   -3.0, 0.0 },
  { "Cmq",              "1/rad",     0, 1, 0.05,  -5.0, 5.0 },
  { "alpha0",           "rad",       1, 1, 0.1,   -0.1, 0.1 },
  { "alpha_dot0",       "rad/s",     1, 1, 1.0,   -2.0, 2.0 },
  { "alpha_bias",       "rad",       1, 0, 0.01,  -0.05, 0.05 },
  { "friction_viscous", "N m s/rad", 0, 0, 1e-4,  0.0, 1e-2 },
  { "friction_coulomb", "N m",       0, 0, 1e-4,  0.0, 1e-2 },
  { "spring",           "N m/rad",   0, 0, 0.1,   0.0, 5.0 },
  { "spring_alpha",     "rad",       0, 0, 0.01,  -0.1, 0.1 },
};

/* A model rolled 90° on the sting (a record with axis = "yaw", tdt_rig.h):
** the pivot's θ is the sideslip β, θ̇ = −r, and the aerodynamic moment
** about the pivot is −q̄Sc̄ Cn with Cn = Cn0 + Cnβ β + Cnr r̂, i.e.
**   I β̈ = K [−Cn0 − Cnβ β + Cnr k β̇] + (mechanism, as above):
** the pitch equation with (Cm0, Cma, Cmq) → (−Cn0, −Cnb, Cnr), so the same
** code with the signs aero_sign[] and these names (states β, β̇; the
** recorded channel is still the sting's encoder angle "alpha"). */
static const sid_oe_param_info yaw_params[P_COUNT] = {
  { "Cn0",              "",          0, 0, 0.01,  -0.5, 0.5 },
  { "Cnb",              "1/rad",     0, 1, 0.1,   0.0, 3.0 },
  { "Cnr",              "1/rad",     0, 1, 0.05,  -5.0, 5.0 },
  { "beta0",            "rad",       1, 1, 0.1,   -0.1, 0.1 },
  { "beta_dot0",        "rad/s",     1, 1, 1.0,   -2.0, 2.0 },
  { "beta_bias",        "rad",       1, 0, 0.01,  -0.05, 0.05 },
  { "friction_viscous", "N m s/rad", 0, 0, 1e-4,  0.0, 1e-2 },
  { "friction_coulomb", "N m",       0, 0, 1e-4,  0.0, 1e-2 },
  { "spring",           "N m/rad",   0, 0, 0.1,   0.0, 5.0 },
  { "spring_alpha",     "rad",       0, 0, 0.01,  -0.1, 0.1 },
};

typedef struct pitch_model {
  sid_oe_model base;
  sid_oe_pitch_conditions c;
  double K;       /* q̄ S c̄ */
  double k;       /* c̄ / (2V) */
  double inv_I;
  int has_torque;
  int has_gravity;       /* gravity_sin_nm or gravity_cos_nm is not zero */
  double decay_sum[5];   /* the envelope's decay points (decay_rates): count, Σx, Σx², Σy, Σxy */
  double decay_w;        /* and the record's frequency, rad/s, from interpolated crossings */
  double decay_mean;     /* of this mean */
  int osc_ok;            /* α0, α̇0 from the first period (first_period; decay_start uses α̇0 only:
                            the parabola's α0 is the better one, the period's carries the centre's error) */
  double osc_alpha0, osc_alpha_dot0;
  double aero_sign[3];   /* of Cm0, Cma, Cmq: 1, 1, 1; yaw: −1, −1, 1 (Cn0, Cnb, Cnr) */
  sid_oe_param_info param[P_COUNT];   /* pitch_params or yaw_params with this model's free flags */
} pitch_model;

int sid_oe_model_param_index(const sid_oe_model *m, const char *name) {
  for (size_t i = 0; i < m->np; i++)
    if (strcmp(m->param[i].name, name) == 0) return (int)i;
  return -1;
}

void sid_oe_pitch_conditions_init(sid_oe_pitch_conditions *c) {
  memset(c, 0, sizeof *c);
  /* wider than the facility's 1e-3 rad/s: the Coulomb moment is small against
  ** the spring and aerodynamic moments, and a sharp tanh makes every turning
  ** point a stiff event the integrator must creep through */
  c->coulomb_epsilon = 0.02;
  snprintf(c->alpha_channel, sizeof c->alpha_channel, "alpha");
}

/* The first of several metadata keys present (facilities name the same
** condition slightly differently; real files more so). */
static int meta_number(const ds_dataset *ds, const char *const keys[], double *v) {
  for (size_t i = 0; keys[i]; i++)
    if (ds_dataset_get_number(ds, keys[i], v)) return 1;
  return 0;
}

ds_status sid_oe_pitch_conditions_from_dataset(sid_oe_pitch_conditions *c, const ds_dataset *ds,
                                               ds_error *err) {
  /* measured first (what an analyst has: the mean of the q transducer's
  ** record), then the set values */
  /* the facilities' keys (record_keys.h) first, then other files' spellings */
  static const char *const k_qbar[] = { DS_KEY_QBAR_MEASURED, DS_KEY_QBAR, "conditions.qbar",
                                        "dynamic_pressure", NULL };
  static const char *const k_vel[] = { DS_KEY_VELOCITY_MEASURED, DS_KEY_VELOCITY, "conditions.velocity",
                                       "V", NULL };
  static const char *const k_rho[] = { DS_KEY_DENSITY, "conditions.density", "rho", NULL };
  static const char *const k_diam[] = { DS_KEY_DIAMETER, DS_KEY_REFERENCE_LENGTH, "body.diameter", "cbar", NULL };
  static const char *const k_area[] = { DS_KEY_AREA, "body.area", DS_KEY_REFERENCE_AREA, NULL };
  /* about the pivot first: the CG's Iyy is only right for a pivot at the CG */
  static const char *const k_inertia[] = { DS_KEY_PIVOT_INERTIA, "inertia_pivot", "Iyy_pivot",
                                           "inertia", DS_KEY_IYY, "body.Iyy", NULL };
  static const char *const k_cv[] = { "friction_viscous", "friction.viscous", NULL };
  static const char *const k_cc[] = { "friction_coulomb", "friction.coulomb", NULL };
  static const char *const k_eps[] = { "friction_epsilon", "friction.epsilon", NULL };
  static const char *const k_gs[] = { "gravity_sin", "gravity.sin", NULL };
  static const char *const k_gc[] = { "gravity_cos", "gravity.cos", NULL };
  static const char *const k_ks[] = { "spring", "mechanism.spring", NULL };
  static const char *const k_as[] = { "spring_alpha", "mechanism.spring_alpha", NULL };
  double v, rho;
  if (meta_number(ds, k_vel, &v)) c->velocity_mps = v;
  if (meta_number(ds, k_qbar, &v)) c->qbar_pa = v;
  else if (meta_number(ds, k_rho, &rho) && c->velocity_mps > 0)
    c->qbar_pa = 0.5 * rho * c->velocity_mps * c->velocity_mps;
  if (meta_number(ds, k_diam, &v)) c->diameter_m = v;
  if (meta_number(ds, k_area, &v)) c->area_m2 = v;
  else if (c->area_m2 <= 0 && c->diameter_m > 0) c->area_m2 = M_PI * c->diameter_m * c->diameter_m / 4;
  if (meta_number(ds, k_inertia, &v)) c->inertia_kgm2 = v;
  if (meta_number(ds, k_cv, &v)) c->friction_viscous = v;
  if (meta_number(ds, k_cc, &v)) c->friction_coulomb = v;
  if (meta_number(ds, k_eps, &v)) c->coulomb_epsilon = v;
  if (meta_number(ds, k_gs, &v)) c->gravity_sin_nm = v;
  if (meta_number(ds, k_gc, &v)) c->gravity_cos_nm = v;
  if (meta_number(ds, k_ks, &v)) c->spring_nm_per_rad = v;
  if (meta_number(ds, k_as, &v)) c->spring_alpha_rad = v;
  const char *missing = !(c->velocity_mps > 0)   ? DS_KEY_VELOCITY
                        : !(c->qbar_pa > 0)      ? DS_KEY_QBAR " (or " DS_KEY_DENSITY ")"
                        : !(c->diameter_m > 0)   ? DS_KEY_DIAMETER
                        : !(c->inertia_kgm2 > 0) ? "inertia_pivot (or " DS_KEY_IYY ")"
                                                 : NULL;
  if (missing)
    return ds_fail(err, DS_EINVAL,
                   "the pitch model needs the data set's condition '%s' (metadata), which is "
                   "missing or not positive", missing);
  return DS_OK;
}

static void pitch_destroy(sid_oe_model *m) { free(m); }

static int pitch_rhs(const sid_oe_model *mm, double t, const double *x, const double *th,
                     const double *u, double *f) {
  const pitch_model *m = (const pitch_model *)mm;
  double a = x[0], ad = x[1];
  /* beyond a turn either way the parameters have made the motion explode
  ** (a positive damping or stiffness far from the record): an unrecoverable
  ** failure ends the simulation at once instead of integrating e^30 growth
  ** (a recoverable one would let CVODES creep up to the edge in ever
  ** smaller steps) */
  if (fabs(a) > PITCH_ALPHA_MAX_RAD) return -1;
  if (!isfinite(a) || !isfinite(ad)) return 1;
  double eps = m->c.coulomb_epsilon;
  const double *sg = m->aero_sign;   /* ±1: exact, so a pitch model's sums are unchanged */
  double sa = 0, ca = 1;   /* as in pitch_rhs_jac */
  if (m->has_gravity) sa = sin(a), ca = cos(a);
  double moment = m->K * (sg[0] * th[P_CM0] + sg[1] * th[P_CMA] * a + sg[2] * th[P_CMQ] * m->k * ad) +
                  m->c.gravity_sin_nm * sa + m->c.gravity_cos_nm * ca -
                  th[P_KS] * (a - th[P_AS]) - th[P_CV] * ad - th[P_CC] * tanh(ad / eps) +
                  (m->has_torque ? u[0] : 0.0);
  f[0] = ad;
  f[1] = moment * m->inv_I;
  return 0;
}

/* A = ∂f/∂x and B = ∂f/∂θ (B may be NULL) at (α, α̇), given sin α, cos α
** and tanh(α̇/ε): shared by pitch_jac and pitch_rhs_jac. */
static void pitch_jacobians(const pitch_model *m, const double *th, double a, double ad, double sa, double ca,
                            double th_, double *A, double *B) {
  double eps = m->c.coulomb_epsilon, iI = m->inv_I;
  double sech2 = 1.0 - th_ * th_;
  const double *sg = m->aero_sign;
  A[0] = 0;
  A[1] = 1;
  A[2] = (m->K * (sg[1] * th[P_CMA]) + m->c.gravity_sin_nm * ca - m->c.gravity_cos_nm * sa - th[P_KS]) * iI;
  A[3] = (m->K * (sg[2] * th[P_CMQ]) * m->k - th[P_CV] - th[P_CC] * sech2 / eps) * iI;
  if (!B) return;
  double *b1 = B + P_COUNT;   /* row 0 (∂α̇/∂θ) is zero */
  memset(B, 0, 2 * P_COUNT * sizeof *B);
  b1[P_CM0] = sg[0] * m->K * iI;
  b1[P_CMA] = sg[1] * m->K * a * iI;
  b1[P_CMQ] = sg[2] * m->K * m->k * ad * iI;
  b1[P_CV] = -ad * iI;
  b1[P_CC] = -th_ * iI;
  b1[P_KS] = -(a - th[P_AS]) * iI;
  b1[P_AS] = th[P_KS] * iI;
}

static int pitch_jac(const sid_oe_model *mm, double t, const double *x, const double *th,
                     const double *u, double *A, double *B) {
  const pitch_model *m = (const pitch_model *)mm;
  double a = x[0], ad = x[1];
  double sa = 0, ca = 1;   /* as in pitch_rhs_jac */
  if (m->has_gravity) sa = sin(a), ca = cos(a);
  pitch_jacobians(m, th, a, ad, sa, ca, tanh(ad / m->c.coulomb_epsilon), A, B);
  return 0;
}

/* pitch_rhs and pitch_jac in one: sin α, cos α and tanh(α̇/ε) once. */
static int pitch_rhs_jac(const sid_oe_model *mm, double t, const double *x, const double *th,
                         const double *u, double *f, double *A, double *B) {
  const pitch_model *m = (const pitch_model *)mm;
  double a = x[0], ad = x[1];
  if (fabs(a) > PITCH_ALPHA_MAX_RAD) return -1;   /* as pitch_rhs */
  if (!isfinite(a) || !isfinite(ad)) return 1;
  /* sin α, cos α only when gravity acts (the pivot off the CG): they are
  ** multiplied by zero otherwise, and were a sixth of the rhs */
  double sa = 0, ca = 1;
  if (m->has_gravity) sa = sin(a), ca = cos(a);
  double th_ = tanh(ad / m->c.coulomb_epsilon);
  const double *sg = m->aero_sign;
  double moment = m->K * (sg[0] * th[P_CM0] + sg[1] * th[P_CMA] * a + sg[2] * th[P_CMQ] * m->k * ad) +
                  m->c.gravity_sin_nm * sa + m->c.gravity_cos_nm * ca -
                  th[P_KS] * (a - th[P_AS]) - th[P_CV] * ad - th[P_CC] * th_ +
                  (m->has_torque ? u[0] : 0.0);
  f[0] = ad;
  f[1] = moment * m->inv_I;
  pitch_jacobians(m, th, a, ad, sa, ca, th_, A, B);
  return 0;
}

static void pitch_output(const sid_oe_model *mm, double t, const double *x, const double *th,
                         const double *u, double *y, double *C, double *D) {
  y[0] = x[0] + th[P_BIAS];
  if (C) {
    C[0] = 1;
    C[1] = 0;
  }
  if (D) {
    memset(D, 0, P_COUNT * sizeof *D);
    D[P_BIAS] = 1;
  }
}

static void pitch_initial(const sid_oe_model *mm, const double *th, double *x0, double *X0) {
  x0[0] = th[P_ALPHA0];
  x0[1] = th[P_ALPHADOT0];
  if (X0) {
    memset(X0, 0, 2 * P_COUNT * sizeof *X0);
    X0[0 * P_COUNT + P_ALPHA0] = 1;
    X0[1 * P_COUNT + P_ALPHADOT0] = 1;
  }
}

static const sid_oe_model_ops pitch_ops = {
  .name = "pitch",
  .destroy = pitch_destroy,
  .rhs = pitch_rhs,
  .jac = pitch_jac,
  .output = pitch_output,
  .initial = pitch_initial,
  .rhs_jac = pitch_rhs_jac,
};

/* The decay of the envelope of a free oscillation about `mean` (a record
** of frequency w): the extreme of every half cycle (the excursions between
** crossings of ±h; the last one is left out, it may be cut short), the
** amplitude of each pair of consecutive extremes A = |e_k − e_{k+1}|/2 (at
** the mean of their times: peak to peak, so that an error of `mean` —
** the mean of the second half of a decay is not its trim — does not make
** the amplitudes alternate), and over consecutive amplitudes the points
** x = (A_j + A_{j+1})/2, y = (A_{j+1} − A_j)/(τ_{j+1} − τ_j), for which
**     y = −(c/2I) x − 2 T_c/(π I w)
** with c the viscous damping (mechanism and aerodynamics) and T_c the
** Coulomb torque (which takes 2 T_c/(I w²) off the amplitude every half
** cycle). The sums of x, x², y, x y are kept in the model for decay_start,
** with the envelope's centre and w from the upward crossings of that centre
** interpolated between the samples; best effort (a count below 3: too few
** extremes). */
static void decay_rates(pitch_model *m, const double *t, const double *z, size_t n, double mean, double h,
                        double w) {
  double *S = m->decay_sum;   /* count, Σx, Σx², Σy, Σxy */
  memset(S, 0, sizeof m->decay_sum);
  double prev_e = NAN, prev_te = NAN, prev_a = NAN, prev_ta = NAN, ext = 0, t_ext = 0, e2 = NAN;
  double csum = 0;
  size_t ccnt = 0;
  int state = 0;
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(z[i])) continue;
    double d = z[i] - mean;
    int s = d > h ? 1 : d < -h ? -1 : state;
    if (s != state && state != 0) {
      /* an excursion ended at its extreme ext */
      if (isfinite(prev_e)) {
        double amp = 0.5 * fabs(ext - prev_e), ta = 0.5 * (t_ext + prev_te);
        if (isfinite(prev_a) && ta > prev_ta) {
          double x = 0.5 * (prev_a + amp), y = (amp - prev_a) / (ta - prev_ta);
          S[0] += 1, S[1] += x, S[2] += x * x, S[3] += y, S[4] += x * y;
        }
        prev_a = amp, prev_ta = ta;
        /* the centre from three consecutive extremes, (e1 + 2 e2 + e3)/4,
        ** in which a linear decay of the amplitude cancels */
        if (isfinite(e2)) csum += 0.25 * (e2 + 2 * prev_e + ext), ccnt++;
      }
      e2 = prev_e;
      prev_e = ext, prev_te = t_ext;
      ext = 0;
    }
    state = s;
    if (state != 0 && fabs(d) > fabs(ext)) ext = d, t_ext = t[i];
  }
  double centre = ccnt ? mean + csum / (double)ccnt : mean;
  /* the frequency from the upward crossings of the centre, each
  ** interpolated between the samples around it (the ±h crossings move as
  ** the amplitude decays, and so do a wrong centre's) */
  double t_up_first = NAN, t_up_last = NAN;
  int ups = 0;
  size_t last_below = 0;
  state = 0;
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(z[i])) continue;
    double d = z[i] - centre;
    int s = d > h ? 1 : d < -h ? -1 : state;
    if (state == -1 && s == 1 && last_below + 1 < n && isfinite(z[last_below + 1])) {
      size_t j = last_below;
      double d0 = z[j] - centre, d1 = z[j + 1] - centre;
      double tc = d1 > d0 ? t[j] + (t[j + 1] - t[j]) * (-d0) / (d1 - d0) : t[j];
      if (ups == 0) t_up_first = tc;
      t_up_last = tc;
      ups++;
    }
    if (d <= 0) last_below = i;
    state = s;
  }
  m->decay_mean = centre;
  m->decay_w = ups >= 3 && t_up_last > t_up_first ? 2 * M_PI * (ups - 1) / (t_up_last - t_up_first) : w;
}

/* α0 and α̇0 from the first period of a free oscillation, for decay_start:
** z − mean ≈ e^(−a τ) (A cos wτ + B sin wτ), τ = t − t0, by linear least
** squares over one period of samples, with w the record's frequency and a
** its envelope's decay rate (decay_rates: −Σxy/Σx², Coulomb neglected);
** then α0 = mean + A, α̇0 = w B − a A. A period of samples averages the
** noise that the first few samples' parabola (guess_from_data) cannot (the
** anti-alias filter's lag, which the fitted α̇0 absorbs, is in both). */
static void first_period(pitch_model *m, const double *t, const double *z, size_t n) {
  m->osc_ok = 0;
  const double mean = m->decay_mean;
  const double *S = m->decay_sum, w = m->decay_w;
  double a = S[0] >= 3 && S[2] > 0 ? -S[4] / S[2] : 0;
  if (!isfinite(a) || !(w > 0)) return;
  double scc = 0, scs = 0, sss = 0, szc = 0, szs = 0, span = 2 * M_PI / w;
  for (size_t i = 0; i < n && t[i] - t[0] <= span; i++) {
    if (!isfinite(z[i])) continue;
    double tau = t[i] - t[0], e = exp(-a * tau), c = e * cos(w * tau), sn = e * sin(w * tau), d = z[i] - mean;
    scc += c * c, scs += c * sn, sss += sn * sn, szc += d * c, szs += d * sn;
  }
  double det = scc * sss - scs * scs;
  if (!(det > 0)) return;
  double A = (szc * sss - scs * szs) / det, B = (scc * szs - scs * szc) / det;
  if (!isfinite(A) || !isfinite(B)) return;
  m->osc_alpha0 = mean + A;
  m->osc_alpha_dot0 = w * B - a * A;
  m->osc_ok = 1;
}

/* Start values from the data: α0 and α̇0 from a least-squares parabola
** through the first samples (a few percent of a period; Ipopt removes what
** error is left), and Cma from the oscillation frequency,
** counted by zero crossings with hysteresis so that noise near the mean
** cannot add crossings. Best effort: a record too short leaves the defaults. */
static void guess_from_data(pitch_model *m, const ds_dataset *ds) {
  const double *t = ds_dataset_values(ds, "t", NULL);
  const double *z = ds_dataset_values(ds, m->c.alpha_channel, NULL);
  size_t n = ds->nsamples;
  if (!t || !z || n < 8) return;
  /* quadratic least squares α ≈ c0 + c1 τ + c2 τ² through the first
  ** samples: a straight line would take the mean rate of the first
  ** milliseconds, and a released model accelerates hard */
  size_t nl = n < 9 ? n : 9;
  double S[5] = { 0 }, Tz[3] = { 0 };
  size_t cnt = 0;
  double span = t[nl - 1] - t[0];   /* τ in units of the span: a well-conditioned system */
  for (size_t i = 0; i < nl; i++) {
    if (!isfinite(z[i])) continue;
    double tau = (t[i] - t[0]) / span, pw = 1;
    for (int k = 0; k < 5; k++) {
      S[k] += pw;
      if (k < 3) Tz[k] += pw * z[i];
      pw *= tau;
    }
    cnt++;
  }
  if (cnt >= 3) {
    /* 3 × 3 normal equations by Cramer's rule */
    double a[3][3] = { { S[0], S[1], S[2] }, { S[1], S[2], S[3] }, { S[2], S[3], S[4] } };
    double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                 a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                 a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    if (det != 0) {
      double d0 = Tz[0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                  a[0][1] * (Tz[1] * a[2][2] - a[1][2] * Tz[2]) +
                  a[0][2] * (Tz[1] * a[2][1] - a[1][1] * Tz[2]);
      double d1 = a[0][0] * (Tz[1] * a[2][2] - a[1][2] * Tz[2]) -
                  Tz[0] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                  a[0][2] * (a[1][0] * Tz[2] - Tz[1] * a[2][0]);
      m->base.theta[P_ALPHA0] = d0 / det;
      m->base.theta[P_ALPHADOT0] = d1 / det / span;
    }
  }
  /* frequency from zero crossings of the deviation from the mean of the
  ** second half (closer to the trim than the release) */
  double mean = 0, var = 0;
  size_t nh = 0;
  for (size_t i = n / 2; i < n; i++)
    if (isfinite(z[i])) mean += z[i], nh++;
  if (nh < 4) return;
  mean /= nh;
  for (size_t i = 0; i < n; i++)
    if (isfinite(z[i])) var += (z[i] - mean) * (z[i] - mean);
  double h = 0.2 * sqrt(var / n);
  int state = 0, ups = 0;
  double t_first = 0, t_last = 0;
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(z[i])) continue;
    double d = z[i] - mean;
    if (d < -h) state = -1;
    else if (d > h && state == -1) {
      state = 1;
      if (ups == 0) t_first = t[i];
      t_last = t[i];
      ups++;
    }
  }
  if (ups >= 3 && t_last > t_first) {
    decay_rates(m, t, z, n, mean, h, 2 * M_PI * (ups - 1) / (t_last - t_first));
    first_period(m, t, z, n);
  }
  if (ups >= 3 && t_last > t_first) {
    double w = 2 * M_PI * (ups - 1) / (t_last - t_first);
      double dmg = m->c.gravity_sin_nm * cos(mean) - m->c.gravity_cos_nm * sin(mean) -
                 m->base.theta[P_KS];
    if (m->K > 0) m->base.theta[P_CMA] = -m->aero_sign[1] * (w * w / m->inv_I + dmg) / m->K;
    else if (m->base.theta[P_KS] == 0) m->base.theta[P_KS] = w * w / m->inv_I;
  }
}

sid_oe_model *sid_oe_pitch_new(const sid_oe_pitch_conditions *c, const ds_dataset *ds,
                               ds_error *err) {
  /* qbar = V = 0 is a wind-off record (the tare): mechanism only */
  if (!(c->qbar_pa >= 0) || !(c->velocity_mps >= 0) || (c->qbar_pa > 0) != (c->velocity_mps > 0) ||
      !(c->diameter_m > 0) || !(c->inertia_kgm2 > 0) || !(c->coulomb_epsilon > 0)) {
    ds_fail(err, DS_EINVAL,
            "pitch model: diameter, inertia and the Coulomb smoothing must be positive, qbar "
            "and velocity both positive or both zero (wind off) (got qbar %g Pa, V %g m/s, d %g "
            "m, I %g kg m², eps %g rad/s)",
            c->qbar_pa, c->velocity_mps, c->diameter_m, c->inertia_kgm2, c->coulomb_epsilon);
    return NULL;
  }
  pitch_model *m = calloc(1, sizeof *m);
  if (!m) {
    ds_fail(err, DS_ENOMEM, "pitch model: out of memory");
    return NULL;
  }
  m->c = *c;
  if (!(m->c.area_m2 > 0)) m->c.area_m2 = M_PI * c->diameter_m * c->diameter_m / 4;
  m->K = c->qbar_pa * m->c.area_m2 * c->diameter_m;
  m->k = c->velocity_mps > 0 ? c->diameter_m / (2 * c->velocity_mps) : 0.0;
  m->inv_I = 1.0 / c->inertia_kgm2;
  m->has_torque = c->torque_channel[0] != '\0';
  m->has_gravity = c->gravity_sin_nm != 0 || c->gravity_cos_nm != 0;
  m->aero_sign[0] = c->yaw ? -1 : 1;
  m->aero_sign[1] = c->yaw ? -1 : 1;
  m->aero_sign[2] = 1;
  sid_oe_model *b = &m->base;
  b->ops = &pitch_ops;
  b->nx = 2;
  b->np = P_COUNT;
  b->nu = m->has_torque ? 1 : 0;
  b->ny = 1;
  memcpy(m->param, c->yaw ? yaw_params : pitch_params, sizeof m->param);
  b->param = m->param;
  b->theta[P_CM0] = 0;
  b->theta[P_CMA] = -0.1 * m->aero_sign[1];
  b->theta[P_CMQ] = 0;
  b->theta[P_CV] = c->friction_viscous;
  b->theta[P_CC] = c->friction_coulomb;
  b->theta[P_KS] = c->spring_nm_per_rad;
  b->theta[P_AS] = c->spring_alpha_rad;
  snprintf(b->output[0], DS_NAME_MAX, "%s", c->alpha_channel);
  if (m->has_torque) snprintf(b->input[0], DS_NAME_MAX, "%s", c->torque_channel);
  snprintf(b->description, sizeof b->description,
           "1-DOF %s: qbar %.6g Pa, V %.6g m/s, d %.6g m, I %.6g kg m^2%s", c->yaw ? "yaw" : "pitch", c->qbar_pa,
           c->velocity_mps, c->diameter_m, c->inertia_kgm2, m->has_torque ? ", drive torque" : "");
  if (ds) guess_from_data(m, ds);
  return b;
}

/* Start values of an FTO fit with its tare from the two records' decay
** envelopes (decay_rates): the bearing's viscous c_v and Coulomb T_c and
** the wind-on record's Cmq by linear least squares over the peaks of both
** records, the tare's y = −(c_v/2I) x − 2T_c/(πIw_off) and the wind-on
** record's y = −((c_v − K k Cmq)/2I) x − 2T_c/(πIw_on) (yaw: Cnr, the same
** sign): the first simulation then starts near the data instead of at zero
** damping, and the fit needs fewer Gauss–Newton iterations, each one a
** simulation with sensitivities. The estimate is the same minimum (the
** start only moves where the iterations begin). On one record the
** viscous and Coulomb parts hardly differ (the amplitude changes little):
** when the three-term fit gives T_c < 0, T_c = 0 and the two others are
** refitted; a c_v below zero or a singular fit leaves the default start. */
static void decay_start(sid_oe_model *on_b, sid_oe_model *off_b) {
  pitch_model *on = (pitch_model *)on_b, *off = (pitch_model *)off_b;
  /* each record's initial state from its first period */
  pitch_model *both[2] = { on, off };
  for (int j = 0; j < 2; j++)
    if (both[j]->osc_ok) {
      both[j]->base.theta[P_ALPHADOT0] = both[j]->osc_alpha_dot0;
    }
  const double *Sf = off->decay_sum, *Sn = on->decay_sum;
  if (Sf[0] < 3 || Sn[0] < 3 || !(on->K > 0) || !(on->k > 0)) return;
  double I = 1.0 / on->inv_I;
  /* unknowns (c_v, T_c, Cmq); per record the coefficients of x, 1, x */
  const double *S[2] = { Sf, Sn };
  double al = -1 / (2 * I), be[2] = { -2 / (M_PI * I * off->decay_w), -2 / (M_PI * I * on->decay_w) },
         ga[2] = { 0, on->K * on->k * on->aero_sign[2] / (2 * I) };
  double N[3][3] = { { 0 } }, r[3] = { 0 };
  for (int j = 0; j < 2; j++) {
    const double *q = S[j];
    double b = be[j], g = ga[j];
    N[0][0] += al * al * q[2], N[0][1] += al * b * q[1], N[0][2] += al * g * q[2];
    N[1][1] += b * b * q[0], N[1][2] += b * g * q[1], N[2][2] += g * g * q[2];
    r[0] += al * q[4], r[1] += b * q[3], r[2] += g * q[4];
  }
  N[1][0] = N[0][1], N[2][0] = N[0][2], N[2][1] = N[1][2];
  double u[3];
  int ok = ds_solve3((const double(*)[3])N, r, u);
  if (!ok || !(u[1] >= 0)) {
    /* T_c = 0: the 2 × 2 system of (c_v, Cmq) */
    double d2 = N[0][0] * N[2][2] - N[0][2] * N[2][0];
    if (!(d2 != 0) || !isfinite(d2)) return;
    u[0] = (r[0] * N[2][2] - N[0][2] * r[2]) / d2;
    u[1] = 0;
    u[2] = (N[0][0] * r[2] - r[0] * N[2][0]) / d2;
  }
  /* the stiffnesses from the frequencies of the interpolated crossings,
  ** as guess_from_data does from the sampled ones */
  double ks = off->decay_w * off->decay_w * I;
  double dmg = on->c.gravity_sin_nm * cos(on->decay_mean) - on->c.gravity_cos_nm * sin(on->decay_mean) - ks;
  double cma = -on->aero_sign[1] * (on->decay_w * on->decay_w * I + dmg) / on->K;
  if (!off->has_gravity && isfinite(ks) && isfinite(cma)) on_b->theta[P_KS] = ks, on_b->theta[P_CMA] = cma;
  if (!(u[0] >= 0) || !isfinite(u[1]) || !isfinite(u[2])) return;
  on_b->theta[P_CV] = u[0];
  on_b->theta[P_CC] = u[1];
  on_b->theta[P_CMQ] = u[2];
}

/* The mechanism's spring and friction free by default (a pitch model made by
** sid_oe_pitch_new, whose table is its own copy). */
static void free_mechanism(sid_oe_model *b) {
  assert(b->ops == &pitch_ops);
  pitch_model *m = (pitch_model *)b;
  m->param[P_CV].default_free = m->param[P_CC].default_free = m->param[P_KS].default_free = 1;
}

static sid_oe_model *model_for(const char *kind, const ds_dataset *ds, int wind_off,
                               sid_oe_model *on, ds_error *err) {
  if (strcmp(kind, "free_flight") == 0 || strcmp(kind, "vst") == 0) return sid_oe_free_flight_new(ds, err);
  sid_oe_pitch_conditions c;
  sid_oe_pitch_conditions_init(&c);
  if (strcmp(kind, "tdt_fo") == 0) {
    const char *mode = ds_dataset_get_text(ds, DS_KEY_MODE);
    if (mode && strcmp(mode, "torque") != 0) {
      ds_fail(err, DS_EINVAL,
              "output error on a forced-oscillation run needs the torque mode (the motion "
              "responds); in motion mode α is prescribed: use sid.regression or the "
              "forced-oscillation methods");
      return NULL;
    }
    snprintf(c.torque_channel, sizeof c.torque_channel, "drive_torque");
  }
  if (sid_oe_pitch_conditions_from_dataset(&c, ds, err)) return NULL;
  const char *axis = ds_dataset_get_text(ds, DS_KEY_AXIS);
  c.yaw = axis && strcmp(axis, "yaw") == 0;
  if (wind_off) {
    c.qbar_pa = 0;
    c.velocity_mps = 0;
    snprintf(c.alpha_channel, sizeof c.alpha_channel, "tare_alpha");
  }
  /* the wind-on model starts its spring where the tare's frequency puts it,
  ** so that its Cma guess does not absorb the mechanism's stiffness (and
  ** the friction and Cmq where the two decays put them: decay_start) */
  if (on) c.spring_nm_per_rad = on->theta[P_KS];
  sid_oe_model *m = sid_oe_pitch_new(&c, ds, err);
  if (!m) return NULL;
  /* the mechanism is free by default only when its tare is in the fit */
  if (strcmp(kind, "tdt_fto") == 0 && (wind_off || on)) free_mechanism(m);
  /* the shared parameters start from the wind-on model's values */
  if (strcmp(kind, "tdt_fto") == 0 && on) decay_start(m, on);
  if (wind_off) snprintf(m->label, sizeof m->label, "tare");
  return m;
}

static const char *model_kind(const char *kind, const ds_dataset *ds, ds_error *err) {
  const char *fac = ds_dataset_get_text(ds, DS_KEY_FACILITY);
  if (!kind || !*kind) kind = fac ? fac : "pitch";
  if (strcmp(kind, "pitch") && strcmp(kind, "tdt_fto") && strcmp(kind, "tdt_fo") && strcmp(kind, "free_flight") &&
      strcmp(kind, "vst") && strcmp(kind, "msbs")) {
    ds_fail(err, DS_EINVAL, "no output-error model for '%s' (known: pitch, tdt_fto, tdt_fo, free_flight, vst, msbs)",
            kind);
    return NULL;
  }
  return kind;
}

sid_oe_model *sid_oe_model_for_dataset(const char *kind, const ds_dataset *ds, ds_error *err) {
  if (!(kind = model_kind(kind, ds, err))) return NULL;
  if (strcmp(kind, "msbs") == 0) {   /* the MSBS yaw model, oe_yaw.c: the record alone */
    sid_oe_model *m = NULL;
    return sid_oe_yaw_models_for_dataset(ds, 0, &m, err) ? m : NULL;
  }
  return model_for(kind, ds, 0, NULL, err);
}

size_t sid_oe_models_for_dataset(const char *kind, const ds_dataset *ds, int tare,
                                 sid_oe_model **models, ds_error *err) {
  if (!(kind = model_kind(kind, ds, err))) return 0;
  if (strcmp(kind, "msbs") == 0) return sid_oe_yaw_models_for_dataset(ds, tare, models, err);
  int has_tare = ds_dataset_find(ds, "tare_alpha") != NULL && strcmp(kind, "tdt_fo") != 0;
  if (tare > 0 && !has_tare) {
    ds_fail(err, DS_ENOTFOUND, "the data set has no wind-off tare channel 'tare_alpha'");
    return 0;
  }
  /* by default a record with its tare is fitted jointly with it: without
  ** the wind-off release the mechanism is not identifiable from the wind-on
  ** record alone (the spring adds to Cma's stiffness, the viscous friction
  ** to Cmq's damping, exactly), and fixing it at assumed values biases both */
  if (tare < 0) tare = has_tare;
  if (!tare) {
    models[0] = model_for(kind, ds, 0, NULL, err);
    return models[0] ? 1 : 0;
  }
  models[1] = model_for(kind, ds, 1, NULL, err);
  if (!models[1]) return 0;
  models[0] = model_for(kind, ds, 0, models[1], err);
  if (!models[0]) {
    sid_oe_model_free(models[1]);
    return 0;
  }
  return 2;
}

void sid_oe_models_default_tolerances(sid_oe_model *const *models, size_t n, double *rtol,
                                      double *atol) {
  sid_oe_options def;
  sid_oe_options_init(&def);
  int tare = 0;
  for (size_t i = 0; i < n; i++) tare |= strncmp(models[i]->label, "tare", 4) == 0;
  /* the last Gauss–Newton steps of the joint FTO fit change the cost by
  ** less than a 1e-7 integration's error in it, and Ipopt's line search
  ** backtracks (measured on one record: the 100-iteration limit after 6112
  ** simulations at 1e-7; converged after 14 at 1e-9) */
  if (isnan(*rtol)) *rtol = tare ? 1e-9 : def.rtol;
  if (isnan(*atol)) *atol = tare ? 1e-12 : def.atol;
}

void sid_oe_pitch_add_condition_variance(const ds_dataset *ds, sid_estimate *e) {
  double qm;
  size_t n = ds->nsamples;
  const double *q = ds_dataset_find(ds, "qbar") ? ds_dataset_values(ds, "qbar", NULL) : NULL;
  if (!q || n < 2 || !ds_dataset_get_number(ds, DS_KEY_QBAR_MEASURED, &qm) || !(qm > 0)) return;
  double mean = 0, ss = 0;
  size_t cnt = 0;
  for (size_t k = 0; k < n; k++)
    if (isfinite(q[k])) mean += q[k], cnt++;
  if (cnt < 2) return;
  mean /= (double)cnt;
  for (size_t k = 0; k < n; k++)
    if (isfinite(q[k])) ss += (q[k] - mean) * (q[k] - mean);
  /* relative variance of the mean of a white record */
  double rel2 = ss / (double)(cnt - 1) / (double)cnt / (qm * qm);
  for (size_t i = 0; i < e->nparams; i++) {
    sid_param *p = &e->param[i];
    /* Cm0, Cma ∝ 1/q̄; Cmq ∝ V/q̄ ∝ q̄^(-1/2) with V from q̄ */
    double f = !strcmp(p->name, "Cm0") || !strcmp(p->name, "Cma") || !strcmp(p->name, "Cn0") || !strcmp(p->name, "Cnb") ? 1.0
               : !strcmp(p->name, "Cmq") || !strcmp(p->name, "Cnr")                                                  ? 0.5
                                                                                                                     : 0.0;
    if (f == 0) continue;
    double add = f * f * p->value * p->value * rel2;
    if (isfinite(p->std_error)) p->std_error = sqrt(p->std_error * p->std_error + add);
    if (isfinite(p->std_error_colored))
      p->std_error_colored = sqrt(p->std_error_colored * p->std_error_colored + add);
  }
}
