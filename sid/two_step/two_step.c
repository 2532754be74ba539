/*
** two_step.c — the two-step method (two_step.h): kinematic state
** estimation by EKF + RTS smoother, then regression with bounds that carry
** the state estimate's uncertainty.
*/
#include "two_step.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ff_kinematics.h"
#include "kalman.h"
#include "record_keys.h"
#include "regression.h"
#include "rng.h"
#include "smooth.h"
#include "units_si.h"

void sid_two_step_defaults(sid_two_step_options *o) {
  memset(o, 0, sizeof *o);
  o->position_is_nose = -1;
  for (int i = 0; i < 3; i++) o->gravity_direction[i] = o->wind_m_s[i] = o->cg_m[i] = NAN;
  o->sigma_angle_rad = o->sigma_position_m = o->q_rot = o->q_trans = NAN;
  o->samples = 40;
  o->trim = 1;
  o->seed = 1;
  o->mass_kg = o->diameter_m = o->density_kg_m3 = NAN;
  for (int i = 0; i < 6; i++) o->inertia[i] = NAN;
  o->magnetic = SID_TS_MAGNETIC_AUTO;
  o->core_moment_Am2 = NAN;
  o->moment_noise = -1;
}

/* ------------------------------------------------------------ inputs */

/* The channel's values in SI through the project's unit conversion
** (units_si.h). `si` names the SI unit the quantity must have ("rad", "m",
** "m/s", "N m"); a channel without a unit is taken as already SI. */
static ds_status channel_si(const ds_dataset *in, const char *name, const char *si, const char *kind, double *out,
                            ds_error *err) {
  const ds_channel *c = ds_dataset_find(in, name);
  if (!c) {
    ds_dataset_values(in, name, err);
    ds_error_prefix(err, "two-step: ");
    return DS_ENOTFOUND;
  }
  for (size_t k = 0; k < in->nsamples; k++) {
    if (!isfinite(c->values[k]))
      return ds_fail(err, DS_EINVAL, "two-step: channel '%s' sample %zu is not finite (the smoother takes NaN "
                     "dropouts only through the C API's missing values)", name, k + 1);
    out[k] = c->values[k];
  }
  ds_unit_si u;
  ds_status st = ds_unit_convert_to_si(c->unit, out, in->nsamples, &u, err);
  if (st != DS_OK) {
    ds_error_prefix(err, "two-step: channel '%s': ", name);
    return st;
  }
  if (!u.dimensionless && strcmp(u.si_unit, si) != 0)
    return ds_fail(err, DS_EINVAL, "two-step: channel '%s' has unit '%s', which is not %s", name, c->unit, kind);
  return DS_OK;
}

static ds_status meta_or(const ds_dataset *in, double option, const char *key, double *v, ds_error *err) {
  if (isfinite(option)) {
    *v = option;
    return DS_OK;
  }
  if (ds_dataset_get_number(in, key, v) && isfinite(*v)) return DS_OK;
  return ds_fail(err, DS_ENOTFOUND, "two-step: the record has no metadata '%s' (give it as an option)", key);
}

/* ------------------------------------------------------- the inputs */

typedef struct inputs {
  size_t n;
  const double *t;
  double *z_rot, *z_trans;        /* n×3 each, SI */
  double *V;                      /* measured airspeed, or NULL */
  double *known[3];               /* known moments, or NULL */
  double *bmap[3];                /* the rig's field at the core (tunnel axes, T) for the MAPS moment, or NULL */
  double core_moment;             /* m̂ of the MAPS moment, A m² */
  int moment_error_modelled;      /* the known moment's error is in the model (acc_noise), or it has none
                                  ** (magnetic = "truth"): the draws then carry all of step 1's error */
  double acc_noise[3][3];         /* covariance of the known moment's white error through I⁻¹, per sample
                                  ** ((rad/s²)²; zero: the known moment taken as exact), see moment_noise_of */
  int sequence, nose;
  size_t angle_stride, angle_phase; /* the angles are measurements at k % stride = phase only */
  double g_dir[3], wind[3], g;
  double m, I[3][3], Iinv[3][3], cg[3], d, S, rho;
  int dynamics;                   /* sid_two_step_dynamics, resolved (KINEMATIC or KNOWN) */
  size_t passes;                  /* the rotational model's passes (1 with KINEMATIC) */
  double osc[3][3];               /* KNOWN: the aerodynamic prior of each axis, osc[i][0] + osc[i][1] angle_i +
                                  ** osc[i][2] ω_i (rad/s²), fitted by the previous pass (zero on the first) */
  char angle_name[3][DS_NAME_MAX];
} inputs;

static void inputs_free(inputs *in) {
  free(in->z_rot);
  free(in->z_trans);
  free(in->V);
  for (int i = 0; i < 3; i++) free(in->known[i]), free(in->bmap[i]);
}

/* ------------------------------------------------- rotational model */

typedef struct rot_model {
  int sequence;
  double q;            /* jerk density (of ω̇, or of its aerodynamic part with KNOWN dynamics) */
  const inputs *in;    /* the known moments, for KNOWN dynamics */
} rot_model;

static void dcm(int seq, const double *a, double C[3][3]) {
  if (seq == 123)
    sid_ff_dcm123(a[0], a[1], a[2], C);
  else
    sid_ff_dcm321(a[0], a[1], a[2], C);
}

/* A channel between samples k and k + 1 (frac in [0, 1]): the cubic
** Catmull–Rom curve through k − 1 … k + 2 (clamped at the record's ends).
** Linear interpolation of the known moment inside a step is a model error
** of (ω Δt)²/12 per step in phase with the stiffness — 3e-4 of Cnβ and 5e-4
** of Cnr on a noise-free MSBS record, whatever the jerk density; the cubic
** is good to (ω Δt)⁴. At frac = 0 it is the sample itself. */
static double interp_cubic(const double *v, size_t n, size_t k, double f) {
  if (f == 0) return v[k];
  const size_t km = k > 0 ? k - 1 : k, k1 = k + 1 < n ? k + 1 : k, k2 = k1 + 1 < n ? k1 + 1 : k1;
  const double p0 = v[km], p1 = v[k], p2 = v[k1], p3 = v[k2];
  return p1 + 0.5 * f * (p2 - p0 + f * (2 * p0 - 5 * p1 + 4 * p2 - p3 + f * (3 * (p1 - p2) + p3 - p0)));
}

/* The known (non-aerodynamic) moment, body axes, N m, at the time
** t[k] + frac (t[k+1] − t[k]) (the channels interpolated by interp_cubic) and
** attitude `ang`: the known_moments channels, or the core's torque
** m̂ x_b × B_b with B_b = C_bT(ang) B, B the rig's field from the maps. */
static void known_moment(const inputs *in, size_t k, double frac, const double *ang, double T[3]) {
  for (int i = 0; i < 3; i++) T[i] = in->known[i] ? interp_cubic(in->known[i], in->n, k, frac) : 0;
  if (in->bmap[0]) {
    double C[3][3], B[3], Bb[3];
    dcm(in->sequence, ang, C);
    for (int i = 0; i < 3; i++) B[i] = interp_cubic(in->bmap[i], in->n, k, frac);
    for (int i = 0; i < 3; i++) Bb[i] = C[i][0] * B[0] + C[i][1] * B[1] + C[i][2] * B[2];
    T[1] += -in->core_moment * Bb[2];
    T[2] += in->core_moment * Bb[1];
  }
}

/* The modelled part of ω̇ with KNOWN dynamics: I⁻¹ times the known
** moment, plus the previous pass's aerodynamic prior. */
static void model_accel(const inputs *in, size_t k, double frac, const double *ang, const double *w, double acc[3]) {
  double T[3];
  known_moment(in, k, frac, ang, T);
  for (int i = 0; i < 3; i++)
    acc[i] = in->Iinv[i][0] * T[0] + in->Iinv[i][1] * T[1] + in->Iinv[i][2] * T[2] + in->osc[i][0] +
             in->osc[i][1] * ang[i] + in->osc[i][2] * w[i];
}

/* Angle rates of the sequence from body rates; nonzero at the singularity. */
static int angle_rates(int seq, const double *ang, const double *w, double *d) {
  if (seq == 123) {
    if (fabs(cos(ang[1])) < 1e-6) return -1;
    sid_ff_angle_rates123(ang[1], ang[2], w, d);
    return 0;
  }
  double sf = sin(ang[0]), cf = cos(ang[0]), ct = cos(ang[1]), tt = tan(ang[1]);
  if (fabs(ct) < 1e-6) return -1;
  d[0] = w[0] + (w[1] * sf + w[2] * cf) * tt;
  d[1] = w[1] * cf - w[2] * sf;
  d[2] = (w[1] * sf + w[2] * cf) / ct;
  return 0;
}

typedef struct rot_step {
  const rot_model *m;
  double dt;
  size_t k;            /* the step runs from sample k to k + 1 */
} rot_step;

/* One step: ω̇ constant, ω linear in time, the angles by one RK4 step. */
static int rot_advance(void *u, const double *x, double *y) {
  const rot_step *s = u;
  const int seq = s->m->sequence;
  const double dt = s->dt;
  double k[4][3], a[3], w[3];
  for (int st = 0; st < 4; st++) {
    double tau = st == 0 ? 0 : st == 3 ? dt : dt / 2;
    for (int i = 0; i < 3; i++) {
      const double *prev = st ? k[st - 1] : NULL;
      double h = st == 0 ? 0 : st == 3 ? dt : dt / 2;
      a[i] = x[i] + (prev ? h * prev[i] : 0);
      w[i] = x[3 + i] + tau * x[6 + i];
    }
    if (angle_rates(seq, a, w, k[st])) return -1;
  }
  for (int i = 0; i < 3; i++) {
    y[i] = x[i] + dt / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    y[3 + i] = x[3 + i] + dt * x[6 + i];
    y[6 + i] = x[6 + i];
  }
  return 0;
}

/* KNOWN dynamics: the state's last three components are the aerodynamic
** part a of ω̇ (constant across the step, a random walk like ω̇ above);
** ω̇ = a + I⁻¹ T_known(attitude, t), the angles and rates by one RK4 step
** of the coupled equations. With the magnetic moment from the maps this is
** the compass needle's stiffness, in the model: the smoother no longer has
** to follow the oscillation with a random walk, which is what left its ṙ
** systematically off at the record's ends (docs/two_step.md). */
static int rot_advance_known(void *u, const double *x, double *y) {
  const rot_step *s = u;
  const inputs *in = s->m->in;
  const double dt = s->dt;
  double k[4][6], y6[6], acc[3];
  for (int st = 0; st < 4; st++) {
    const double h = st == 0 ? 0 : st == 3 ? dt : dt / 2, frac = st == 0 ? 0 : st == 3 ? 1 : 0.5;
    for (int i = 0; i < 6; i++) y6[i] = x[i] + (st ? h * k[st - 1][i] : 0);
    if (angle_rates(s->m->sequence, y6, y6 + 3, k[st])) return -1;
    model_accel(in, s->k, frac, y6, y6 + 3, acc);
    for (int i = 0; i < 3; i++) k[st][3 + i] = x[6 + i] + acc[i];
  }
  for (int i = 0; i < 6; i++) y[i] = x[i] + dt / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
  for (int i = 0; i < 3; i++) y[6 + i] = x[6 + i];
  return 0;
}

/* The sample whose time is t (the filter steps from sample to sample). */
static size_t sample_at(const inputs *in, double t) {
  size_t lo = 0, hi = in->n - 1;
  while (lo < hi) {
    size_t mid = lo + (hi - lo + 1) / 2;
    if (in->t[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

static int rot_propagate(void *u, double t, double dt, const double *x, double *xn, double *F) {
  const rot_model *m = u;
  if (m->in->dynamics == SID_TS_DYNAMICS_KNOWN) {
    rot_step s = { m, dt, sample_at(m->in, t) };
    if (rot_advance_known(&s, x, xn)) return -1;
    return sid_kf_numeric_jacobian(rot_advance_known, &s, 9, 9, x, F);
  }
  rot_step s = { m, dt, 0 };
  if (rot_advance(&s, x, xn)) return -1;
  return sid_kf_numeric_jacobian(rot_advance, &s, 9, 9, x, F);
}

static int first3_measure(void *u, double t, const double *x, double *z, double *H) {
  (void)u, (void)t;
  memset(H, 0, 3 * 9 * sizeof *H);
  for (int i = 0; i < 3; i++) z[i] = x[i], H[i * 9 + i] = 1;
  return 0;
}

/* White jerk of density q on each axis's (value, rate, acceleration)
** triple at indices i, 3+i, 6+i: the exact constant-acceleration
** discretisation (for the angles an approximation: their rates are the
** body rates only to first order). */
static void triple_Q(double q, double dt, double *Q) {
  memset(Q, 0, 81 * sizeof *Q);
  double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
  double m[3][3] = { { d5 / 20, d4 / 8, d3 / 6 }, { d4 / 8, d3 / 3, d2 / 2 }, { d3 / 6, d2 / 2, dt } };
  for (int i = 0; i < 3; i++)
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) Q[(3 * a + i) * 9 + 3 * b + i] = q * m[a][b];
}

/* With KNOWN dynamics and a known moment that has white error (the MAPS
** moment's current recorders), that error drives ω̇ as a process noise of
** its own beside the jerk: per step δω = Δt I⁻¹δT̄ and δangle = Δt²/2 I⁻¹δT̄,
** where δT̄ is the step's cubic-weighted mean of the samples' errors. Its
** weights sum to one and each sample's error is shared by the steps whose
** curve reads it, so over the many steps of an oscillation the sum is as
** if each step had the variance of one sample: Q gains dt² Σ for the rates,
** dt³/2 Σ between angle and rate, dt⁴/4 Σ for the angles (Σ = acc_noise). */
static void rot_Q(void *u, double dt, double *Q) {
  const rot_model *m = u;
  triple_Q(m->q, dt, Q);
  if (m->in->dynamics != SID_TS_DYNAMICS_KNOWN) return;
  const double g[2][2] = { { dt * dt * dt * dt / 4, dt * dt * dt / 2 }, { dt * dt * dt / 2, dt * dt } };
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      const double s = m->in->acc_noise[i][j];
      if (s == 0) continue;
      for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++) Q[(3 * a + i) * 9 + 3 * b + j] += s * g[a][b];
    }
}

/* --------------------------------------------- translational model */

typedef struct trans_model {
  double q;
} trans_model;

static int trans_propagate(void *u, double t, double dt, const double *x, double *xn, double *F) {
  (void)u, (void)t;
  memset(F, 0, 81 * sizeof *F);
  for (int i = 0; i < 9; i++) F[i * 9 + i] = 1;
  for (int i = 0; i < 3; i++) {
    F[i * 9 + 3 + i] = dt, F[i * 9 + 6 + i] = dt * dt / 2;
    F[(3 + i) * 9 + 6 + i] = dt;
  }
  for (int i = 0; i < 9; i++) {
    double s = 0;
    for (int j = 0; j < 9; j++) s += F[i * 9 + j] * x[j];
    xn[i] = s;
  }
  return 0;
}

static void trans_Q(void *u, double dt, double *Q) { triple_Q(((trans_model *)u)->q, dt, Q); }

/* The MAPS moment's white error, through I⁻¹: the recorded currents carry
** the recorders' noise (metadata current_noise, A), which the maps
** (map.Bx.<circuit> ... T/A) turn into a field error δB = Σ_c b_c δI_c the
** core never felt, and the torque m̂ x_b × δB is then an error of the known
** moment. In body axes δB_b = C_bT δB; the attitude is taken as level here
** (the releases are a few degrees: C_bT = I to the square of the angles,
** a fraction of a per cent of the variance). Fills in->acc_noise; returns 0
** when the record lacks the specification (nothing filled). */
static int moment_noise_of(const ds_dataset *ds, inputs *in) {
  double sigma_i;
  if (!ds_dataset_get_number(ds, DS_KEY_CURRENT_NOISE, &sigma_i) || !(sigma_i >= 0) || !isfinite(sigma_i)) return 0;
  enum { MAX_CIRCUITS = 32 };
  char circuit[MAX_CIRCUITS][DS_NAME_MAX];
  double b[MAX_CIRCUITS][3] = { { 0 } };
  size_t nc = 0;
  const size_t plen = strlen(DS_KEY_MAP_PREFIX);
  for (size_t k = 0; k < ds->nmeta; k++) {
    const ds_meta *e = &ds->meta[k];
    if (e->text || strncmp(e->key, DS_KEY_MAP_PREFIX, plen) != 0) continue;
    const char *q = e->key + plen;
    if (q[0] != 'B' || (q[1] != 'x' && q[1] != 'y' && q[1] != 'z') || q[2] != '.') continue;
    const char *name = q + 3;
    size_t c = 0;
    while (c < nc && strcmp(circuit[c], name) != 0) c++;
    if (c == nc) {
      if (nc == MAX_CIRCUITS) return 0;
      snprintf(circuit[nc++], DS_NAME_MAX, "%s", name);
    }
    b[c][q[1] - 'x'] = e->number;
  }
  if (nc == 0) return 0;
  double SB[3][3] = { { 0 } };
  for (size_t c = 0; c < nc; c++)
    for (int p = 0; p < 3; p++)
      for (int r = 0; r < 3; r++) SB[p][r] += sigma_i * sigma_i * b[c][p] * b[c][r];
  const double m2 = in->core_moment * in->core_moment;
  /* δT = m̂ (0, −δB_z, δB_y) */
  double ST[3][3] = { { 0 } };
  ST[1][1] = m2 * SB[2][2], ST[2][2] = m2 * SB[1][1];
  ST[1][2] = ST[2][1] = -m2 * SB[2][1];
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      double s = 0;
      for (int p = 0; p < 3; p++)
        for (int r = 0; r < 3; r++) s += in->Iinv[i][p] * ST[p][r] * in->Iinv[j][r];
      in->acc_noise[i][j] = s;
    }
  return 1;
}

static ds_status read_inputs(const ds_dataset *ds, const sid_two_step_options *o, inputs *in, ds_error *err) {
  memset(in, 0, sizeof *in);
  size_t n = ds->nsamples;
  in->n = n;
  in->t = ds_dataset_values(ds, "t", err);
  if (!in->t) return DS_ENOTFOUND;
  if (n < 16) return ds_fail(err, DS_EINVAL, "two-step: %zu samples (at least 16)", n);
  int vst = ds_dataset_find(ds, "RX") != NULL;
  const char *fac = ds_dataset_get_text(ds, DS_KEY_FACILITY);
  const int msbs = fac && strcmp(fac, "msbs") == 0;
  const char *ang[3], *pos[3];
  for (int i = 0; i < 3; i++) {
    static const char *const a123[3] = { "RX", "RY", "RZ" }, *const a321[3] = { "phi", "theta", "psi" };
    static const char *const p_vst[3] = { "TX", "TY", "TZ" }, *const p_cg[3] = { "x", "y", "z" };
    static const char *const a_cam[3] = { "cam_phi", "cam_theta", "cam_psi" }, *const p_eps[3] = { "eps_x", "eps_y", "eps_z" };
    ang[i] = o->angles[i] ? o->angles[i] : vst ? a123[i] : msbs ? a_cam[i] : a321[i];
    pos[i] = o->positions[i] ? o->positions[i] : ds_dataset_find(ds, "TX") ? p_vst[i] : msbs ? p_eps[i] : p_cg[i];
    snprintf(in->angle_name[i], sizeof in->angle_name[i], "%s", ang[i]);
  }
  in->sequence = o->sequence ? o->sequence : (o->angles[0] ? 321 : vst ? 123 : 321);
  if (in->sequence != 123 && in->sequence != 321)
    return ds_fail(err, DS_EINVAL, "two-step: sequence must be 123 or 321 (got %d)", in->sequence);
  in->nose = o->position_is_nose >= 0 ? o->position_is_nose : !strcmp(pos[0], "TX");
  in->z_rot = malloc(3 * n * sizeof(double));
  in->z_trans = malloc(3 * n * sizeof(double));
  double *col = malloc(n * sizeof(double));
  ds_status st = DS_OK;
  if (!in->z_rot || !in->z_trans || !col) {
    st = ds_fail(err, DS_ENOMEM, "two-step: out of memory for %zu samples", n);
    goto done;
  }
  for (int i = 0; i < 3; i++) {
    if ((st = channel_si(ds, ang[i], "rad", "an angle (deg or rad)", col, err))) goto done;
    /* The first and third angles of a sequence wrap at ±180° when the body
    ** turns past it (a VST capsule rolling through 180°): unwrapped here,
    ** which the model does not notice (it reads them through sines and
    ** cosines only), so the smoothed angles run on past ±180°. The middle
    ** angle stays within ±90°: a jump there is a bad channel, not a wrap. */
    double turns = 0;
    for (size_t k = 0; k < n; k++) {
      if (k && fabs(col[k] - col[k - 1]) > M_PI) {
        if (i == 1) {
          st = ds_fail(err, DS_EINVAL, "two-step: channel '%s' jumps by %.4g deg between samples %zu and %zu (the "
                       "sequence's middle angle stays within ±90 deg: a jump there is not a wrap)", ang[i],
                       (col[k] - col[k - 1]) * 180 / M_PI, k, k + 1);
          goto done;
        }
        turns -= 2 * M_PI * round((col[k] - col[k - 1]) / (2 * M_PI));
      }
      in->z_rot[3 * k + i] = col[k] + turns;
    }
    if ((st = channel_si(ds, pos[i], "m", "a length (m, ft, inch, mm, cm)", col, err))) goto done;
    for (size_t k = 0; k < n; k++) in->z_trans[3 * k + i] = col[k];
  }
  /* The camera's angles: a frame every s samples, linearly interpolated
  ** between frames in the record (the facility's post-processing). The
  ** interpolated samples are not measurements: taken as such (each with
  ** the frames' white noise) they tell the filter the angle moves on
  ** straight lines with kinks at the frames, the likelihood's jerk density
  ** rises to follow the kinks (10^7.5 against 10^4 with a 1 kHz camera) and
  ** the smoothed angular acceleration with it — measured on MSBS releases
  ** with the default 250 Hz camera: Cnβ +32 %, Cnr +17 % (truth magnetic
  ** moment), against −2.6 % and +4.6 % with a 1 kHz camera and the truth
  ** noise-free (docs/two_step.md). So only the frames are measurements;
  ** their phase is where the second differences are largest (between
  ** frames they vanish to rounding). */
  in->angle_stride = o->angle_stride ? o->angle_stride : 1;
  double frame_rate;
  if (!o->angle_stride && !strncmp(ang[0], "cam_", 4) && !strncmp(ang[1], "cam_", 4) && !strncmp(ang[2], "cam_", 4) &&
      ds_dataset_get_number(ds, DS_KEY_CAMERA_FRAME_RATE, &frame_rate) && frame_rate > 0 && in->t[1] > in->t[0]) {
    double every = 1 / ((in->t[1] - in->t[0]) * frame_rate);
    if (every > 1.5 && fabs(every - nearbyint(every)) < 1e-6 * every) in->angle_stride = (size_t)nearbyint(every);
  }
  if (in->angle_stride > n / 16) {
    st = ds_fail(err, DS_EINVAL, "two-step: angles measured every %zu samples leave fewer than 16 of the %zu samples",
                 in->angle_stride, n);
    goto done;
  }
  if (in->angle_stride > 1) {
    double best = -1;
    for (size_t ph = 0; ph < in->angle_stride; ph++) {
      double sum = 0;
      for (size_t k = ph > 0 ? ph : in->angle_stride; k + 1 < n; k += in->angle_stride)
        for (int i = 0; i < 3; i++)
          sum += fabs(in->z_rot[3 * (k + 1) + i] - 2 * in->z_rot[3 * k + i] + in->z_rot[3 * (k - 1) + i]);
      if (sum > best) best = sum, in->angle_phase = ph;
    }
  }
  /* the magnetic moment: maps (an MSBS record's default), truth, or none */
  int magnetic = o->magnetic;
  const char *known_names[3] = { o->known_moments[0], o->known_moments[1], o->known_moments[2] };
  if (magnetic != SID_TS_MAGNETIC_AUTO && magnetic != SID_TS_MAGNETIC_NONE && known_names[0]) {
    st = ds_fail(err, DS_EINVAL, "two-step: give either known_moments or magnetic = \"maps\" / \"truth\", not both");
    goto done;
  }
  if (magnetic == SID_TS_MAGNETIC_AUTO) magnetic = msbs && !known_names[0] ? SID_TS_MAGNETIC_MAPS : SID_TS_MAGNETIC_NONE;
  if (magnetic == SID_TS_MAGNETIC_TRUTH) {
    known_names[0] = "mag_L", known_names[1] = "mag_M", known_names[2] = "mag_N";
  } else if (magnetic == SID_TS_MAGNETIC_MAPS) {
    static const char *const bn[3] = { "map_Bx", "map_By", "map_Bz" };
    in->core_moment = o->core_moment_Am2;
    if (isnan(in->core_moment) && !ds_dataset_get_number(ds, DS_KEY_CORE_MOMENT, &in->core_moment)) in->core_moment = NAN;
    if (!(in->core_moment > 0)) {
      st = ds_fail(err, DS_EINVAL, "two-step: the magnetic moment from the maps needs the core's moment (metadata "
                   "'" DS_KEY_CORE_MOMENT "' or option core_moment, A m^2, positive)");
      goto done;
    }
    for (int i = 0; i < 3; i++) {
      if (!(in->bmap[i] = malloc(n * sizeof(double)))) {
        st = ds_fail(err, DS_ENOMEM, "two-step: out of memory");
        goto done;
      }
      if ((st = channel_si(ds, bn[i], "T", "a magnetic field (T)", in->bmap[i], err))) {
        ds_error_prefix(err, "two-step: the magnetic moment from the maps (magnetic = \"maps\") needs the rig's field: ");
        goto done;
      }
    }
  }
  for (int i = 0; i < 3; i++) {
    if (!known_names[i]) continue;
    if (!(in->known[i] = malloc(n * sizeof(double)))) {
      st = ds_fail(err, DS_ENOMEM, "two-step: out of memory");
      goto done;
    }
    if ((st = channel_si(ds, known_names[i], "N m", "a moment (N m)", in->known[i], err))) goto done;
  }
  /* Air: a V channel is the free stream along −X (the VST's upward flow). */
  int have_wind = isfinite(o->wind_m_s[0]) && isfinite(o->wind_m_s[1]) && isfinite(o->wind_m_s[2]);
  for (int i = 0; i < 3; i++) in->wind[i] = have_wind ? o->wind_m_s[i] : 0;
  /* an MSBS record: the air moves along −x at the measured speed */
  double vm;
  if (!have_wind && msbs && ds_dataset_get_number(ds, DS_KEY_VELOCITY_MEASURED, &vm) && isfinite(vm)) in->wind[0] = -vm;
  if (!have_wind && vst && ds_dataset_find(ds, "V")) {
    if (!(in->V = malloc(n * sizeof(double)))) {
      st = ds_fail(err, DS_ENOMEM, "two-step: out of memory");
      goto done;
    }
    if ((st = channel_si(ds, "V", "m/s", "a speed (ft/s, fps, m/s)", in->V, err))) goto done;
  }
  int have_g = isfinite(o->gravity_direction[0]) && isfinite(o->gravity_direction[1]) && isfinite(o->gravity_direction[2]);
  for (int i = 0; i < 3; i++) in->g_dir[i] = have_g ? o->gravity_direction[i] : (in->sequence == 123 ? i == 0 : i == 2);
  double gn = sqrt(in->g_dir[0] * in->g_dir[0] + in->g_dir[1] * in->g_dir[1] + in->g_dir[2] * in->g_dir[2]);
  if (!(gn > 0)) {
    st = ds_fail(err, DS_EINVAL, "two-step: gravity_direction must not be zero");
    goto done;
  }
  for (int i = 0; i < 3; i++) in->g_dir[i] /= gn;
  if (!ds_dataset_get_number(ds, DS_KEY_GRAVITY, &in->g)) in->g = 9.80665;
  static const char *const ikeys[6] = { DS_KEY_IXX, DS_KEY_IYY, DS_KEY_IZZ, DS_KEY_IXY, DS_KEY_IXZ, DS_KEY_IYZ };
  static const char *const cgkeys[3] = { DS_KEY_CG_X, DS_KEY_CG_Y, DS_KEY_CG_Z };
  double Iv[6];
  if ((st = meta_or(ds, o->mass_kg, DS_KEY_MASS, &in->m, err)) || (st = meta_or(ds, o->diameter_m, DS_KEY_DIAMETER, &in->d, err)))
    goto done;
  for (int i = 0; i < 6; i++)
    if ((st = meta_or(ds, o->inertia[i], ikeys[i], &Iv[i], err))) goto done;
  for (int i = 0; i < 3; i++)
    if ((st = meta_or(ds, o->cg_m[i], cgkeys[i], &in->cg[i], err))) goto done;
  if ((st = meta_or(ds, o->density_kg_m3, DS_KEY_DENSITY, &in->rho, err))) goto done;
  double I[3][3] = { { Iv[0], Iv[3], Iv[4] }, { Iv[3], Iv[1], Iv[5] }, { Iv[4], Iv[5], Iv[2] } };
  memcpy(in->I, I, sizeof I);
  in->S = M_PI * in->d * in->d / 4;
  if (!(in->m > 0 && in->d > 0 && in->rho > 0 && Iv[0] > 0 && Iv[1] > 0 && Iv[2] > 0)) {
    st = ds_fail(err, DS_EINVAL, "two-step: mass, diameter, density and the principal inertias must be positive");
    goto done;
  }
  /* I⁻¹ by cofactors (the inertia tensor is symmetric positive definite) */
  double det = I[0][0] * (I[1][1] * I[2][2] - I[1][2] * I[2][1]) - I[0][1] * (I[1][0] * I[2][2] - I[1][2] * I[2][0]) +
               I[0][2] * (I[1][0] * I[2][1] - I[1][1] * I[2][0]);
  if (!(det > 0)) {
    st = ds_fail(err, DS_EINVAL, "two-step: the inertia tensor is not positive definite (determinant %g)", det);
    goto done;
  }
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) {
      const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
      in->Iinv[i][j] = (I[i1][j1] * I[i2][j2] - I[i1][j2] * I[i2][j1]) / det;
    }
  /* the rotational model: the known moments in its dynamics when there are any */
  const int have_known = in->bmap[0] || in->known[0] || in->known[1] || in->known[2];
  in->dynamics = o->dynamics != SID_TS_DYNAMICS_AUTO ? o->dynamics : have_known ? SID_TS_DYNAMICS_KNOWN : SID_TS_DYNAMICS_KINEMATIC;
  if (in->dynamics == SID_TS_DYNAMICS_KNOWN && !have_known) {
    st = ds_fail(err, DS_EINVAL, "two-step: dynamics = \"known_moments\" needs known moments (an MSBS record's magnetic "
                 "moment, or known_moments)");
    goto done;
  }
  /* the MAPS moment's error in the model (moment_noise_of); an exact
  ** moment has none */
  const int maps_known = in->dynamics == SID_TS_DYNAMICS_KNOWN && in->bmap[0];
  if (o->moment_noise == 1 && !maps_known) {
    st = ds_fail(err, DS_EINVAL, "two-step: moment_noise = true needs the magnetic moment from the maps "
                 "(magnetic = \"maps\", dynamics = \"known_moments\")");
    goto done;
  }
  if (in->dynamics == SID_TS_DYNAMICS_KNOWN && magnetic == SID_TS_MAGNETIC_TRUTH) in->moment_error_modelled = 1;
  if (maps_known && o->moment_noise != 0) {
    in->moment_error_modelled = moment_noise_of(ds, in);
    if (o->moment_noise == 1 && !in->moment_error_modelled) {
      st = ds_fail(err, DS_EINVAL, "two-step: moment_noise = true needs the record's current recorders' noise and maps "
                   "(metadata '" DS_KEY_CURRENT_NOISE "' and '" DS_KEY_MAP_PREFIX "Bx.<circuit>' ..., an MSBS record's)");
      goto done;
    }
  }
  in->passes = o->passes ? o->passes : in->dynamics == SID_TS_DYNAMICS_KNOWN ? SID_TS_KNOWN_PASSES : 1;
  if (in->passes > 1 && in->dynamics != SID_TS_DYNAMICS_KNOWN)
    st = ds_fail(err, DS_EINVAL, "two-step: passes = %zu needs dynamics = \"known_moments\" (the aerodynamic prior is "
                 "part of that model)", in->passes);
  else if (in->passes > 20)
    st = ds_fail(err, DS_EINVAL, "two-step: passes = %zu (at most 20)", in->passes);
done:
  free(col);
  if (st != DS_OK) inputs_free(in);
  return st;
}

/* Noise level of each measured column from its spectrum (smooth.h), on
** the samples k = phase, phase + stride, ... (the measured ones). */
static ds_status noise_levels(const inputs *in, const double *z, size_t stride, size_t phase, double out[3],
                              ds_error *err) {
  const size_t n = (in->n - phase + stride - 1) / stride;
  double *col = malloc(n * sizeof(double));
  if (!col) return ds_fail(err, DS_ENOMEM, "two-step: out of memory");
  double dt = (double)stride * (in->t[in->n - 1] - in->t[0]) / (double)(in->n - 1);
  sid_smooth_options so;
  sid_smooth_defaults(&so);
  ds_status st = DS_OK;
  for (int i = 0; i < 3 && st == DS_OK; i++) {
    for (size_t k = 0; k < n; k++) col[k] = z[3 * (phase + k * stride) + i];
    sid_smooth_result r;
    st = sid_smooth(col, n, dt, &so, NULL, NULL, NULL, &r, err);
    /* A noise-free channel still needs a positive variance for the filter:
    ** the rounding of the record's printed digits. */
    out[i] = st == DS_OK ? fmax(r.noise_std, 1e-9 * (fabs(col[0]) + 1e-6)) : NAN;
  }
  free(col);
  return st;
}

/* Runs a smoother at jerk density q; returns the log-likelihood. */
typedef struct smooth_job {
  sid_kf_model *m;
  double *q;                 /* the model's q, set before each run */
  const inputs *in;
  const double *z, *R, *m0, *P0;
} smooth_job;

static ds_status run_at(const smooth_job *j, double q, sid_kf_result *res, ds_error *err) {
  *j->q = q;
  return sid_kf_smooth(j->m, j->in->n, j->in->t, j->z, j->R, j->m0, j->P0, res, err);
}

/* The likelihood at q: the forward filter alone (its likelihood is the
** smoother's to the bit; half the work, no per-sample storage). */
static ds_status likelihood_at(const smooth_job *j, double q, sid_kf_result *res, ds_error *err) {
  *j->q = q;
  return sid_kf_filter(j->m, j->in->n, j->in->t, j->z, j->R, j->m0, j->P0, res, err);
}

/* Maximum-likelihood jerk density: a scan in log10 q, then golden section;
** with a finite `near` (a previous pass's q) the golden section alone, in
** the two decades about it. */
static ds_status tune_q(const smooth_job *j, double near, double *q_best, ds_error *err) {
  double best = -INFINITY, lq_best = 0;
  if (isfinite(near) && near > 0) {
    best = 0, lq_best = log10(near);   /* (best: only that a centre is known) */
  } else {
    for (double lq = -4; lq <= 10.01; lq += 1) {
      sid_kf_result r;
      ds_error e2;
      if (likelihood_at(j, pow(10, lq), &r, &e2) != DS_OK) continue;
      if (r.log_likelihood > best) best = r.log_likelihood, lq_best = lq;
      sid_kf_result_free(&r);
    }
  }
  if (!isfinite(best)) return ds_fail(err, DS_ESOLVER, "two-step: no process-noise level gave a usable Kalman smoother");
  double a = lq_best - 1, b = lq_best + 1, gr = (sqrt(5) - 1) / 2;
  double c = b - gr * (b - a), d = a + gr * (b - a), fc, fd;
  sid_kf_result r;
  ds_status st;
  if ((st = likelihood_at(j, pow(10, c), &r, err))) return st;
  fc = r.log_likelihood, sid_kf_result_free(&r);
  if ((st = likelihood_at(j, pow(10, d), &r, err))) return st;
  fd = r.log_likelihood, sid_kf_result_free(&r);
  for (int it = 0; it < 12; it++) {
    if (fc > fd) {
      b = d, d = c, fd = fc, c = b - gr * (b - a);
      if ((st = likelihood_at(j, pow(10, c), &r, err))) return st;
      fc = r.log_likelihood, sid_kf_result_free(&r);
    } else {
      a = c, c = d, fc = fd, d = a + gr * (b - a);
      if ((st = likelihood_at(j, pow(10, d), &r, err))) return st;
      fd = r.log_likelihood, sid_kf_result_free(&r);
    }
  }
  *q_best = pow(10, fc > fd ? c : d);
  return DS_OK;
}

/* Channels of the step-1 data set, in order. */
enum {
  C_T, C_A0, C_A1, C_A2, C_P, C_Q, C_R, C_PD, C_QD, C_RD, C_U, C_V, C_W, C_VA, C_ALPHA, C_BETA, C_PH, C_QH, C_RH,
  C_QBAR, C_L, C_M, C_N, C_X, C_Y, C_Z, C_CL, C_CM, C_CN, C_CX, C_CY, C_CZ, C_SP, C_SQ, C_SR, C_SPD, C_SQD, C_SRD,
  C_COUNT
};
static const char *const out_names[C_COUNT] = {
  "t", NULL, NULL, NULL, "p", "q", "r", "pdot", "qdot", "rdot", "u", "v", "w", "V", "alpha", "beta", "phat", "qhat",
  "rhat", "qbar", "L", "M", "N", "X", "Y", "Z", "Cl", "Cm", "Cn", "CX", "CY", "CZ", "sigma_p", "sigma_q", "sigma_r",
  "sigma_pdot", "sigma_qdot", "sigma_rdot"
};
static const char *const out_units[C_COUNT] = {
  "s", "rad", "rad", "rad", "rad/s", "rad/s", "rad/s", "rad/s^2", "rad/s^2", "rad/s^2", "m/s", "m/s", "m/s", "m/s",
  "rad", "rad", "", "", "", "Pa", "N m", "N m", "N m", "N", "N", "N", "", "", "", "", "", "", "rad/s", "rad/s", "rad/s",
  "rad/s^2", "rad/s^2", "rad/s^2"
};

/* Coefficient histories from rotational and translational state
** trajectories xr, xt (n×9) into the channel arrays ch. */
static ds_status compose(const inputs *in, const double *xr, const double *xt, double *const *ch, ds_error *err) {
  for (size_t k = 0; k < in->n; k++) {
    const double *a = xr + 9 * k, *w = a + 3, *p = xt + 9 * k, *v = p + 3, *acc = p + 6;
    /* ω̇: the state, or with KNOWN dynamics its aerodynamic part plus the known moments' */
    double wd[3] = { a[6], a[7], a[8] };
    if (in->dynamics == SID_TS_DYNAMICS_KNOWN) {
      double kn[3];
      model_accel(in, k, 0, a, w, kn);
      for (int i = 0; i < 3; i++) wd[i] += kn[i];
    }
    double C[3][3];   /* C_bT */
    dcm(in->sequence, a, C);
    /* CG velocity and acceleration in the frame: the tracked point's plus
    ** the rigid-body terms of the CG offset r (C_Tb r_cg). */
    double r[3] = { 0, 0, 0 }, wT[3], wdT[3];
    for (int i = 0; i < 3; i++) {
      wT[i] = C[0][i] * w[0] + C[1][i] * w[1] + C[2][i] * w[2];
      wdT[i] = C[0][i] * wd[0] + C[1][i] * wd[1] + C[2][i] * wd[2];
      if (in->nose) r[i] = C[0][i] * in->cg[0] + C[1][i] * in->cg[1] + C[2][i] * in->cg[2];
    }
    double wxr[3] = { wT[1] * r[2] - wT[2] * r[1], wT[2] * r[0] - wT[0] * r[2], wT[0] * r[1] - wT[1] * r[0] };
    double wdxr[3] = { wdT[1] * r[2] - wdT[2] * r[1], wdT[2] * r[0] - wdT[0] * r[2], wdT[0] * r[1] - wdT[1] * r[0] };
    double wwr[3] = { wT[1] * wxr[2] - wT[2] * wxr[1], wT[2] * wxr[0] - wT[0] * wxr[2], wT[0] * wxr[1] - wT[1] * wxr[0] };
    double vcg[3], acg[3], air[3];
    for (int i = 0; i < 3; i++) {
      vcg[i] = v[i] + wxr[i];
      acg[i] = acc[i] + wdxr[i] + wwr[i];
      double wind = in->V ? (i == 0 ? -in->V[k] : 0) : in->wind[i];
      air[i] = vcg[i] - wind;
    }
    double ub[3], fb[3];
    for (int i = 0; i < 3; i++) {
      ub[i] = C[i][0] * air[0] + C[i][1] * air[1] + C[i][2] * air[2];
      double spec = 0;   /* m (a_cg − g ĝ) in body axes */
      for (int j = 0; j < 3; j++) spec += C[i][j] * (acg[j] - in->g * in->g_dir[j]);
      fb[i] = in->m * spec;
    }
    double Va = sqrt(ub[0] * ub[0] + ub[1] * ub[1] + ub[2] * ub[2]);
    if (!(Va > 0)) return ds_fail(err, DS_ERANGE, "two-step: zero airspeed at t = %g s: no coefficients", in->t[k]);
    double Iw[3], Iwd[3];
    for (int i = 0; i < 3; i++) {
      Iw[i] = in->I[i][0] * w[0] + in->I[i][1] * w[1] + in->I[i][2] * w[2];
      Iwd[i] = in->I[i][0] * wd[0] + in->I[i][1] * wd[1] + in->I[i][2] * wd[2];
    }
    double M[3] = { Iwd[0] + w[1] * Iw[2] - w[2] * Iw[1], Iwd[1] + w[2] * Iw[0] - w[0] * Iw[2],
                    Iwd[2] + w[0] * Iw[1] - w[1] * Iw[0] };
    for (int i = 0; i < 3; i++)
      if (in->known[i]) M[i] -= in->known[i][k];
    if (in->bmap[0]) {
      /* the core's torque m̂ x_b × B_b, B_b = C_bT B with this trajectory's attitude */
      double Bb[3];
      for (int i = 0; i < 3; i++) Bb[i] = C[i][0] * in->bmap[0][k] + C[i][1] * in->bmap[1][k] + C[i][2] * in->bmap[2][k];
      M[1] -= -in->core_moment * Bb[2];
      M[2] -= in->core_moment * Bb[1];
    }
    double qbar = 0.5 * in->rho * Va * Va, qs = qbar * in->S, half = in->d / (2 * Va);
    ch[C_T][k] = in->t[k];
    for (int i = 0; i < 3; i++) {
      ch[C_A0 + i][k] = a[i], ch[C_P + i][k] = w[i], ch[C_PD + i][k] = wd[i], ch[C_U + i][k] = ub[i];
      ch[C_PH + i][k] = w[i] * half, ch[C_L + i][k] = M[i], ch[C_X + i][k] = fb[i];
      ch[C_CL + i][k] = M[i] / (qs * in->d), ch[C_CX + i][k] = fb[i] / qs;
    }
    ch[C_VA][k] = Va, ch[C_QBAR][k] = qbar;
    ch[C_ALPHA][k] = atan2(ub[2], ub[0]);
    ch[C_BETA][k] = asin(ub[1] / Va);
  }
  return DS_OK;
}

typedef struct step1 {
  inputs in;
  sid_kf_result rot, trans;
  double *wd_var;      /* n×3: the smoother's variance of ω̇ (p q r dot) */
  sid_two_step_info info;
} step1;

static void step1_free(step1 *s) {
  free(s->wd_var);
  inputs_free(&s->in);
  sid_kf_result_free(&s->rot);
  sid_kf_result_free(&s->trans);
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

typedef struct accel_at {
  const inputs *in;
  size_t k;
} accel_at;

static int accel_of_state(void *u, const double *x, double *acc) {
  const accel_at *a = u;
  model_accel(a->in, a->k, 0, x, x + 3, acc);
  return 0;
}

/* The smoother's variance of ω̇ at every sample: the state's own
** (KINEMATIC), or that of a + I⁻¹ T_known(attitude) linearised in the
** attitude (KNOWN: the magnetic stiffness carries the attitude's
** uncertainty into ω̇, though little — its σ is 1e-3 of a's on MSBS
** records). */
static ds_status wdot_variances(step1 *s, ds_error *err) {
  const size_t n = s->in.n;
  if (!(s->wd_var = malloc(3 * n * sizeof(double)))) return ds_fail(err, DS_ENOMEM, "two-step: out of memory");
  for (size_t k = 0; k < n; k++) {
    const double *P = s->rot.P_smoothed + 81 * k;
    if (s->in.dynamics != SID_TS_DYNAMICS_KNOWN) {
      for (int i = 0; i < 3; i++) s->wd_var[3 * k + i] = P[10 * (6 + i)];
      continue;
    }
    double J[18];   /* ∂(modelled ω̇)/∂(angles, ω) */
    accel_at at = { &s->in, k };
    if (sid_kf_numeric_jacobian(accel_of_state, &at, 6, 3, s->rot.x_smoothed + 9 * k, J))
      return ds_fail(err, DS_ERANGE, "two-step: the known moments' Jacobian failed at sample %zu", k + 1);
    for (int i = 0; i < 3; i++) {
      double v = P[10 * (6 + i)];
      for (int j = 0; j < 6; j++) {
        v += 2 * J[6 * i + j] * P[9 * j + 6 + i];
        for (int l = 0; l < 6; l++) v += J[6 * i + j] * J[6 * i + l] * P[9 * j + l];
      }
      s->wd_var[3 * k + i] = v;
    }
  }
  return DS_OK;
}

/* Step 2's window [*t0, *t1]: the record without its ends, where step 1's
** σ of an angular acceleration (any axis) is above SID_TS_EDGE_RATIO
** times its median. At the ends the smoother has data on one side only:
** its σ there rises (2.3× at the first sample of an MSBS release) and its
** accelerations are systematically off — measured on a default-noise MSBS
** release: ṙ −94 rad/s² against the truth's −121…−103 over the first 15
** samples (1.6–2.3 σ, all one sign), where the yaw amplitude is largest.
** A regression that weighs every sample alike then takes Cnβ 4 % low and
** Cnr 7 % high (16 records, magnetic moment from the simulator); without
** the ends, within 0.5 % and 4 % (docs/two_step.md). */
static ds_status edge_indices(const step1 *s, size_t *k0_out, size_t *k1_out, ds_error *err) {
  const size_t n = s->in.n;
  double *sd = malloc(n * sizeof(double)), med[3];
  if (!sd) return ds_fail(err, DS_ENOMEM, "two-step: out of memory");
  for (int i = 0; i < 3; i++) {
    for (size_t k = 0; k < n; k++) sd[k] = s->wd_var[3 * k + i];
    qsort(sd, n, sizeof *sd, cmp_double);
    med[i] = sd[n / 2];   /* variances: the ratio is squared below */
  }
  free(sd);
  const double r2 = SID_TS_EDGE_RATIO * SID_TS_EDGE_RATIO;
  size_t k0 = 0, k1 = n - 1;
  for (;;) {
    int edge = 0;
    for (int i = 0; i < 3; i++) edge |= s->wd_var[3 * k0 + i] > r2 * med[i];
    if (!edge || k0 + 1 >= n) break;
    k0++;
  }
  for (;;) {
    int edge = 0;
    for (int i = 0; i < 3; i++) edge |= s->wd_var[3 * k1 + i] > r2 * med[i];
    if (!edge || k1 == 0) break;
    k1--;
  }
  /* the median is an interior sample, so a window is left; a record too
  ** short to have an interior keeps half of it at least */
  if (k1 < k0 || k1 - k0 + 1 < n / 2) {
    size_t keep = n / 2, cut = (n - keep) / 2;
    k0 = cut, k1 = cut + keep - 1;
  }
  *k0_out = k0, *k1_out = k1;
  return DS_OK;
}

static ds_status edge_window(const step1 *s, double *t0, double *t1, ds_error *err) {
  size_t k0, k1;
  ds_status st = edge_indices(s, &k0, &k1, err);
  if (st) return st;
  *t0 = s->in.t[k0], *t1 = s->in.t[k1];
  return DS_OK;
}

/* The aerodynamic prior for the next pass (KNOWN dynamics): each axis's
** smoothed aerodynamic angular acceleration (a + the current prior)
** regressed on [1, its angle, its rate] over the window without the ends
** — a linear stiffness and damping per axis, fitted to step 1's own output,
** nothing of step 2's formula or of the truth. An axis whose attitude and
** rate explain less than SID_TS_PRIOR_R2 of that acceleration's variance
** (one that hardly moves: roll and pitch of a yaw release) keeps no prior:
** a stiffness fitted to noise could be an unstable one. */
static ds_status fit_prior(step1 *s, ds_error *err) {
  size_t k0, k1;
  ds_status st = edge_indices(s, &k0, &k1, err);
  if (st) return st;
  inputs *in = &s->in;
  double next[3][3] = { { 0 } };
  for (int i = 0; i < 3; i++) {
    /* centred sums: the normal equations of [1, angle, rate] */
    double m[3] = { 0, 0, 0 }, cnt = 0;
    for (size_t k = k0; k <= k1; k++) {
      const double *x = s->rot.x_smoothed + 9 * k;
      double acc = x[6 + i] + in->osc[i][0] + in->osc[i][1] * x[i] + in->osc[i][2] * x[3 + i];
      m[0] += acc, m[1] += x[i], m[2] += x[3 + i], cnt += 1;
    }
    for (int j = 0; j < 3; j++) m[j] /= cnt;
    double saa = 0, sab = 0, sbb = 0, say = 0, sby = 0, syy = 0;
    for (size_t k = k0; k <= k1; k++) {
      const double *x = s->rot.x_smoothed + 9 * k;
      double y = x[6 + i] + in->osc[i][0] + in->osc[i][1] * x[i] + in->osc[i][2] * x[3 + i] - m[0];
      double a = x[i] - m[1], b = x[3 + i] - m[2];
      saa += a * a, sab += a * b, sbb += b * b, say += a * y, sby += b * y, syy += y * y;
    }
    double det = saa * sbb - sab * sab;
    if (!(det > 1e-12 * saa * sbb) || !(syy > 0)) continue;
    double ka = (say * sbb - sby * sab) / det, kb = (sby * saa - say * sab) / det;
    double r2 = (ka * say + kb * sby) / syy;
    if (!(r2 >= SID_TS_PRIOR_R2) || !isfinite(ka) || !isfinite(kb)) continue;
    next[i][0] = m[0] - ka * m[1] - kb * m[2], next[i][1] = ka, next[i][2] = kb;
  }
  memcpy(in->osc, next, sizeof next);
  return DS_OK;
}

static ds_status run_step1(const ds_dataset *ds, const sid_two_step_options *o, step1 *s, ds_error *err) {
  memset(s, 0, sizeof *s);
  ds_status st = read_inputs(ds, o, &s->in, err);
  if (st) return st;
  const inputs *in = &s->in;
  const size_t n = in->n;
  double sa[3], sp[3];
  if (isfinite(o->sigma_angle_rad)) sa[0] = sa[1] = sa[2] = o->sigma_angle_rad;
  else if ((st = noise_levels(in, in->z_rot, in->angle_stride, in->angle_phase, sa, err))) goto fail;
  if (isfinite(o->sigma_position_m)) sp[0] = sp[1] = sp[2] = o->sigma_position_m;
  else if ((st = noise_levels(in, in->z_trans, 1, 0, sp, err))) goto fail;
  double Rr[9] = { 0 }, Rt[9] = { 0 };
  for (int i = 0; i < 3; i++) Rr[4 * i] = sa[i] * sa[i], Rt[4 * i] = sp[i] * sp[i];
  /* Priors: the first sample, rates from the first few samples, wide. */
  double dt = (in->t[n - 1] - in->t[0]) / (double)(n - 1);
  double m0r[9] = { 0 }, m0t[9] = { 0 }, P0r[81] = { 0 }, P0t[81] = { 0 };
  for (int i = 0; i < 3; i++) {
    m0r[i] = in->z_rot[i], m0t[i] = in->z_trans[i];
    m0t[3 + i] = (in->z_trans[3 * 4 + i] - in->z_trans[i]) / (in->t[4] - in->t[0]);
    P0r[i * 10] = 100 * Rr[4 * i] + 1e-12, P0t[i * 10] = 100 * Rt[4 * i] + 1e-12;
    P0r[(3 + i) * 10] = 100.0, P0r[(6 + i) * 10] = 1e4;    /* rad/s, rad/s² */
    P0t[(3 + i) * 10] = 100.0, P0t[(6 + i) * 10] = 1e4;    /* m/s, m/s² */
  }
  (void)dt;
  /* The body rates at the start from the angle rates of the first samples. */
  {
    double d[3], w[3];
    for (int i = 0; i < 3; i++) d[i] = (in->z_rot[3 * 4 + i] - in->z_rot[i]) / (in->t[4] - in->t[0]);
    if (in->sequence == 123)
      sid_ff_rates123(m0r[1], m0r[2], d, w);
    else {
      double sf = sin(m0r[0]), cf = cos(m0r[0]), st0 = sin(m0r[1]), ct = cos(m0r[1]);
      w[0] = d[0] - st0 * d[2], w[1] = cf * d[1] + sf * ct * d[2], w[2] = -sf * d[1] + cf * ct * d[2];
    }
    for (int i = 0; i < 3; i++) m0r[3 + i] = w[i];
  }
  /* (the prior above reads the interpolated samples too: it is wide) the
  ** angles' samples between camera frames are missing measurements */
  if (in->angle_stride > 1)
    for (size_t k = 0; k < n; k++)
      if (k % in->angle_stride != in->angle_phase)
        for (int i = 0; i < 3; i++) s->in.z_rot[3 * k + i] = NAN;
  rot_model rm = { in->sequence, 1, in };
  trans_model tm = { 1 };
  sid_kf_model mr = { 9, 3, rot_propagate, first3_measure, rot_Q, &rm };
  sid_kf_model mt = { 9, 3, trans_propagate, first3_measure, trans_Q, &tm };
  smooth_job jr = { &mr, &rm.q, in, in->z_rot, Rr, m0r, P0r }, jt = { &mt, &tm.q, in, in->z_trans, Rt, m0t, P0t };
  double qr = o->q_rot, qt = o->q_trans;
  if (!isfinite(qt) && (st = tune_q(&jt, NAN, &qt, err))) goto fail;
  if ((st = run_at(&jt, qt, &s->trans, err))) goto fail;
  for (size_t pass = 0; pass < in->passes; pass++) {
    if (pass > 0) {
      if ((st = fit_prior(s, err))) goto fail;
      sid_kf_result_free(&s->rot);
      free(s->wd_var);
      s->wd_var = NULL;
    }
    double q = pass > 0 ? s->info.q_rot : qr;
    if (!isfinite(q) && (st = tune_q(&jr, NAN, &q, err))) goto fail;
    if ((st = run_at(&jr, q, &s->rot, err))) goto fail;
    if ((st = wdot_variances(s, err))) goto fail;
    s->info.q_rot = q;
  }
  s->info.q_trans = qt, s->info.sequence = in->sequence, s->info.dynamics = in->dynamics;
  s->info.passes = in->passes;
  memcpy(s->info.prior, in->osc, sizeof in->osc);
  s->info.moment_error_modelled = in->moment_error_modelled;
  for (int i = 0; i < 3; i++) s->info.moment_noise[i] = sqrt(in->acc_noise[i][i]);
  s->info.angle_stride = in->angle_stride, s->info.angle_phase = in->angle_phase;
  s->info.nis_rot = s->rot.nis_mean, s->info.nis_trans = s->trans.nis_mean;
  memcpy(s->info.sigma_angle_rad, sa, sizeof sa);
  memcpy(s->info.sigma_position_m, sp, sizeof sp);
  return DS_OK;
fail:
  step1_free(s);
  return st;
}

/* A new data set with the step-1 channels of trajectories xr, xt. */
static ds_status states_dataset(const ds_dataset *src, const step1 *s, const double *xr, const double *xt, int with_sigma,
                                ds_dataset **out, ds_error *err) {
  const size_t n = s->in.n;
  ds_dataset *ds = ds_dataset_new(n);
  if (!ds) return ds_fail(err, DS_ENOMEM, "two-step: out of memory");
  double *ch[C_COUNT];
  ds_status st = DS_OK;
  size_t nch = with_sigma ? C_COUNT : C_SP;
  for (size_t c = 0; c < nch; c++) {
    char name[DS_NAME_MAX];
    if (!out_names[c]) snprintf(name, sizeof name, "%s_s", s->in.angle_name[c - C_A0]);
    else snprintf(name, sizeof name, "%s", out_names[c]);
    if (!(ch[c] = ds_dataset_add_unset(ds, name, out_units[c], err))) {
      st = DS_ENOMEM;
      goto fail;
    }
  }
  if ((st = compose(&s->in, xr, xt, ch, err))) goto fail;
  if (with_sigma)
    for (size_t k = 0; k < n; k++)
      for (int i = 0; i < 3; i++) {
        ch[C_SP + i][k] = sqrt(s->rot.P_smoothed[81 * k + 10 * (3 + i)]);
        ch[C_SPD + i][k] = sqrt(s->wd_var[3 * k + i]);
      }
  if (src && (st = ds_dataset_copy_meta(ds, src))) {
    ds_fail(err, st, "two-step: out of memory copying the record's metadata");
    goto fail;
  }
  if ((st = ds_dataset_set_text(ds, DS_KEY_REDUCTION, "two_step"))) {
    ds_fail(err, st, "two-step: out of memory writing the record's metadata");
    goto fail;
  }
  *out = ds;
  return DS_OK;
fail:
  ds_dataset_free(ds);
  return st;
}

ds_status sid_two_step_states(const ds_dataset *in, const sid_two_step_options *o, ds_dataset **states,
                              sid_two_step_info *info, ds_error *err) {
  step1 s;
  ds_status st = run_step1(in, o, &s, err);
  if (st) return st;
  st = states_dataset(in, &s, s.rot.x_smoothed, s.trans.x_smoothed, 1, states, err);
  /* the window sid_two_step would regress on (info.fit_t0, fit_t1) */
  s.info.fit_t0 = s.in.t[0], s.info.fit_t1 = s.in.t[s.in.n - 1];
  if (st == DS_OK && o->trim && (st = edge_window(&s, &s.info.fit_t0, &s.info.fit_t1, err))) {
    ds_dataset_free(*states);
    *states = NULL;
  }
  if (st == DS_OK && info) *info = s.info;
  if (st == DS_OK) {
    ds_record rec = { *states, DS_OK };
    ds_record_number(&rec, DS_KEY_TWO_STEP_Q_ROT, s.info.q_rot);
    ds_record_number(&rec, DS_KEY_TWO_STEP_Q_TRANS, s.info.q_trans);
    ds_record_number(&rec, DS_KEY_TWO_STEP_NIS_ROT, s.info.nis_rot);
    ds_record_number(&rec, DS_KEY_TWO_STEP_NIS_TRANS, s.info.nis_trans);
    if ((st = ds_record_done(&rec, "two-step", err))) {
      ds_dataset_free(*states);
      *states = NULL;
    }
  }
  step1_free(&s);
  return st;
}

static double rng_normal(void *r) { return ds_rng_normal((ds_rng *)r); }



ds_status sid_two_step(const ds_dataset *in, const char *formula, const sid_two_step_options *o, sid_estimate *e,
                       ds_dataset **states, sid_two_step_info *info, ds_error *err) {
  step1 s;
  ds_status st = run_step1(in, o, &s, err);
  if (st) return st;
  ds_dataset *smoothed = NULL, *fitted = NULL, *draw_ds = NULL, *draw_cut = NULL;
  double *xr = NULL, *xt = NULL, *draws = NULL;
  sid_regression_options ro;
  sid_regression_defaults(&ro);
  if ((st = states_dataset(in, &s, s.rot.x_smoothed, s.trans.x_smoothed, 1, &smoothed, err))) goto done;
  double t0 = s.in.t[0], t1 = s.in.t[s.in.n - 1];
  if (o->trim && (st = edge_window(&s, &t0, &t1, err))) goto done;
  s.info.fit_t0 = t0, s.info.fit_t1 = t1;
  if (!(fitted = ds_dataset_slice(smoothed, t0, t1, err))) {
    st = err->status ? err->status : DS_ENOMEM;
    goto done;
  }
  const ds_dataset *runs[1] = { fitted };
  sid_estimate_init(e, "two_step");
  if ((st = sid_regression(runs, 1, formula, &ro, e, err))) goto done;
  snprintf(e->method, sizeof e->method, "two_step");
  /* Step-1 bounds: the regression repeated on trajectories drawn from
  ** the smoother's posterior. */
  size_t K = o->samples, p = e->nparams, n = s.in.n;
  if (K >= 2) {
    xr = malloc(9 * n * sizeof(double)), xt = malloc(9 * n * sizeof(double));
    draws = malloc(K * p * sizeof(double));
    if (!xr || !xt || !draws) {
      st = ds_fail(err, DS_ENOMEM, "two-step: out of memory for the posterior draws");
      goto done;
    }
    ds_rng rng;
    ds_rng_init_named(&rng, o->seed, 0, "two_step");
    for (size_t d = 0; d < K; d++) {
      if ((st = sid_kf_sample(&s.rot, rng_normal, &rng, xr, err)) || (st = sid_kf_sample(&s.trans, rng_normal, &rng, xt, err)))
        goto done;
      if ((st = states_dataset(NULL, &s, xr, xt, 0, &draw_ds, err))) goto done;
      if (!(draw_cut = ds_dataset_slice(draw_ds, t0, t1, err))) {
        st = err->status ? err->status : DS_ENOMEM;
        goto done;
      }
      sid_estimate ed;
      sid_regression_options rq = ro;
      rq.colored_bounds = 0;
      const ds_dataset *dr[1] = { draw_cut };
      sid_estimate_init(&ed, "two_step_draw");
      st = sid_regression(dr, 1, formula, &rq, &ed, err);
      ds_dataset_free(draw_ds);
      ds_dataset_free(draw_cut);
      draw_ds = draw_cut = NULL;
      if (st) {
        sid_estimate_clear(&ed);
        ds_error_prefix(err, "two-step posterior draw: ");
        goto done;
      }
      for (size_t j = 0; j < p; j++) draws[d * p + j] = ed.param[j].value;
      sid_estimate_clear(&ed);
    }
    for (size_t j = 0; j < p; j++) {
      double m = 0, v = 0;
      for (size_t d = 0; d < K; d++) m += draws[d * p + j];
      m /= (double)K;
      for (size_t d = 0; d < K; d++) v += (draws[d * p + j] - m) * (draws[d * p + j] - m);
      double s1 = sqrt(v / (double)(K - 1));
      sid_param *pp = &e->param[j];
      if (s.in.moment_error_modelled) {
        /* Every error of step 1 is in its model: the draws carry it, and
        ** the regression's residual sees the same error again (docs/two_step.md,
        ** "How wide are the bounds"): the larger of the two, not their sum
        ** (the regression's when the residual shows more than the draws). */
        pp->std_error = fmax(pp->std_error, s1);
        if (isfinite(pp->std_error_colored)) pp->std_error_colored = fmax(pp->std_error_colored, s1);
      } else {
        pp->std_error = sqrt(pp->std_error * pp->std_error + s1 * s1);
        if (isfinite(pp->std_error_colored)) pp->std_error_colored = sqrt(pp->std_error_colored * pp->std_error_colored + s1 * s1);
      }
    }
  }
  sid_estimate_set_truth(e, in);
  char frames[128] = "";
  int used = 0;
  if (s.info.angle_stride > 1)
    used = snprintf(frames, sizeof frames, ", angles every %zu samples (camera frames)", s.info.angle_stride);
  if (o->trim && used >= 0 && (size_t)used < sizeof frames)
    snprintf(frames + used, sizeof frames - (size_t)used, ", regression on %.4g-%.4g s (ends left out)", t0, t1);
  snprintf(e->message, sizeof e->message, "step 1: EKF+RTS, q_rot %.3g, q_trans %.3g, NIS %.3g/%.3g%s; %zu posterior draws%s",
           s.info.q_rot, s.info.q_trans, s.info.nis_rot, s.info.nis_trans, frames, K,
           K >= 2 ? (s.in.moment_error_modelled ? " (bounds: the larger of the draws' and the regression's, the known "
                                                   "moment's error in step 1's model)"
                                                 : " (bounds: the draws' and the regression's in quadrature)")
                  : "");
  if (info) *info = s.info;
  if (states) {
    *states = smoothed;
    smoothed = NULL;
  }
done:
  ds_dataset_free(smoothed);
  ds_dataset_free(fitted);
  ds_dataset_free(draw_ds);
  ds_dataset_free(draw_cut);
  free(xr), free(xt), free(draws);
  step1_free(&s);
  if (st != DS_OK) sid_estimate_clear(e);
  return st;
}
