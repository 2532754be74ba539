/*
** tdt_fo.c — the TDT forced-oscillation facility (tdt_fo.h): spec, its field
** declaration, and one run = wind-on record + wind-off tare record with the same
** motion, filtered, sampled, corrupted and reduced to coefficient histories.
*/
#include "tdt_fo.h"

#include <assert.h>
#include <complex.h>
#include <math.h>
#include <pthread.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "balance.h"
#include "ds_limits.h"
#include "record_keys.h"
#include "rng.h"
#include "sensors.h"
#include "text_buf.h"
#include "tdt_fields.h"
#include "turbulence.h"
#include "tdt_reduce.h"

const char *const ds_tdt_fo_noise_sources[] = {
  "balance", "balance_bias", "balance_drift", "balance_interaction", "encoder", "q", "turbulence", NULL
};

void ds_tdt_fo_default_noise(ds_noise_set *ns) {
  memset(ns, 0, sizeof *ns);
  ds_noise_source s;
  memset(&s, 0, sizeof s);
  s.scale = 1;
  s.kind = DS_NOISE_WHITE;
  snprintf(s.name, sizeof s.name, "balance");
  s.fraction_of_full_scale = 0.001;          /* 0.1 % FS, 1σ: calibration practice */
  ds_noise_put(ns, &s, NULL);
  snprintf(s.name, sizeof s.name, "q");
  s.fraction_of_full_scale = 0.0005;         /* 0.05 % FS: electronic pressure scanners */
  ds_noise_put(ns, &s, NULL);
  snprintf(s.name, sizeof s.name, "encoder");
  s.fraction_of_full_scale = 0;
  s.sigma = 0.01 * M_PI / 180;               /* assumed: 0.01° 1σ (encoder + mounting) */
  ds_noise_put(ns, &s, NULL);
  /* Turbulence is a source of this facility (noise.dryden{ intensity =
  ** 0.007 } is methods.md's assumed 0.7 %), but not in the default set: the
  ** source paper's data sets carry white measurement noise only, and 0.7 %
  ** gusts on α alone make the per-run scatter of Cmq ~130 % (docs/tdt.md). */
}

/* ------------------------------------------------------------ fields */

/* The one declaration of tdt_fo's fields: the constructor, :with, a
** campaign's vary, printing, help() and docs/reference/facility.md all
** come from it (facility.h). Defaults marked "assumed" have no published
** value behind them (docs/tdt.md). */
static const char *const fo_modes[] = { "motion", "torque", NULL };

#define FO(member) .offset = offsetof(ds_tdt_fo, member)
#define POSITIVE (DS_FIELD_GT_MIN | DS_FIELD_VARY)
#define AUTO_POSITIVE (DS_FIELD_AUTO | DS_FIELD_GT_MIN | DS_FIELD_VARY)
#define FULL_SCALE(c, i, u)                                                                  \
  { .name = "balance.full_scale." c, FO(full_scale[i]), .unit = u, .default_value = NAN,    \
    .flags = AUTO_POSITIVE, .doc = "balance full scale, " c " (auto: assumed sizing from q̄ and the model)" }
static const ds_field fo_decl[] = {
  { .name = "mode", .type = DS_FIELD_OPTION, FO(mode), .default_value = DS_FO_MOTION, .options = fo_modes,
    .doc = "\"motion\": α = α0 + A sin ωt prescribed; \"torque\": drive torque prescribed" },
  DS_TDT_AXIS_FIELD(ds_tdt_fo),
  { .name = "velocity", FO(velocity), .unit = "mps", .default_value = 60, .flags = POSITIVE, .doc = "free-stream speed" },
  { .name = "mean_alpha", FO(mean_alpha), .unit = "deg", .default_value = 4 * M_PI / 180, .min = -M_PI / 2,
    .max = M_PI / 2, .flags = DS_FIELD_GT_MIN | DS_FIELD_LT_MAX | DS_FIELD_VARY,
    .doc = "mean angle of attack α0 (torque mode: the drive is sized and trimmed until the recorded α has this mean)" },
  { .name = "amplitude", FO(amplitude), .unit = "deg", .default_value = 10 * M_PI / 180, .max = M_PI / 2,
    .flags = DS_FIELD_GT_MIN | DS_FIELD_LT_MAX | DS_FIELD_VARY,
    .doc = "oscillation amplitude A (torque mode: the first-harmonic amplitude the drive is trimmed to)" },
  { .name = "frequency", FO(frequency), .unit = "Hz", .default_value = 2, .flags = POSITIVE, .doc = "drive frequency" },
  { .name = "cycles", FO(cycles), .default_value = 8, .min = 1, .flags = DS_FIELD_GE_MIN | DS_FIELD_VARY,
    .doc = "recorded cycles (a fraction is allowed: the methods trim)" },
  { .name = "sample_rate", FO(sample_rate), .unit = "Hz", .default_value = 1000, .flags = POSITIVE,
    .doc = "output sample rate (more than 8 × the frequency)" },
  DS_TDT_SAMPLING_FIELDS(ds_tdt_fo),
  { .name = "filter_cutoff", FO(filter_cutoff), .unit = "Hz", .default_value = NAN, .flags = AUTO_POSITIVE,
    .doc = "anti-alias cut-off, between the frequency and half the internal rate (auto: sample_rate / 4)" },
  DS_TDT_GAS_FIELDS(ds_tdt_fo),
  { .name = "balance.station", FO(balance_station), .unit = "meter", .default_value = NAN,
    .flags = DS_FIELD_AUTO | DS_FIELD_VARY, .doc = "balance moment centre (auto: the pivot)" },
  FULL_SCALE("FX", 0, "N"), FULL_SCALE("FY", 1, "N"), FULL_SCALE("FZ", 2, "N"),
  FULL_SCALE("MX", 3, "N m"), FULL_SCALE("MY", 4, "N m"), FULL_SCALE("MZ", 5, "N m"),
  DS_TDT_TRANSDUCER_FIELDS(ds_tdt_fo),
  { .name = "harmonics", .type = DS_FIELD_INTEGER, FO(harmonics), .default_value = 3, .min = 1, .max = 7,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY, .doc = "harmonics of the reduction's encoder fit (rates)" },
  { .name = "settle_cycles", FO(settle_cycles), .default_value = 2, .flags = DS_FIELD_GE_MIN | DS_FIELD_VARY,
    .doc = "torque mode: cycles simulated before recording" },
  /* assumed: 5 ms current-loop/motor lag */
  { .name = "motor_time_constant", FO(motor_time_constant), .unit = "sec", .default_value = 0.005,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_VARY, .doc = "torque mode: first-order motor lag (assumed)" },
  { .name = "torque_mean", FO(torque_mean), .unit = "N m", .default_value = NAN, .flags = DS_FIELD_AUTO | DS_FIELD_VARY,
    .doc = "torque mode: mean drive torque τ0 (auto: a linearised prediction, trimmed to the requested motion; a value given is used untrimmed)" },
  { .name = "torque_amplitude", FO(torque_amplitude), .unit = "N m", .default_value = NAN,
    .flags = DS_FIELD_AUTO | DS_FIELD_VARY, .doc = "torque mode: drive torque amplitude τA (auto: sized and trimmed as torque_mean)" },
  { .name = "torque_limit", FO(torque_limit), .unit = "N m", .default_value = NAN, .flags = AUTO_POSITIVE,
    .doc = "torque mode: drive torque limit (auto: 3 × the sized peak)" },
  { .name = "rate_limit", FO(rate_limit), .unit = "rad/s", .default_value = NAN, .flags = AUTO_POSITIVE,
    .doc = "torque mode: drive rate limit (auto: 2 × A ω)" },
};
#undef FULL_SCALE
#undef AUTO_POSITIVE
#undef POSITIVE
#undef FO

/* --------------------------------------------------------------- spec */

ds_tdt_fo *ds_tdt_fo_new(void) { return (ds_tdt_fo *)ds_facility_new(&ds_tdt_fo_ops); }

/* What the declaration cannot say: checks across fields. */
static ds_status fo_check(const ds_facility *fac, ds_error *err) {
  const ds_tdt_fo *f = (const ds_tdt_fo *)fac;
  if (!(f->sample_rate > 8 * f->frequency))
    return ds_fail(err, DS_EINVAL, "field 'sample_rate' (%g Hz) must exceed 8 × the frequency (%g Hz)", f->sample_rate, f->frequency);
  ds_status st = ds_tdt_check_filter_order(f->filter_order, err);
  if (st != DS_OK) return st;
  if (!isnan(f->filter_cutoff) && !(f->filter_cutoff > f->frequency && f->filter_cutoff < 0.5 * f->sample_rate * f->oversample))
    return ds_fail(err, DS_EINVAL, "field 'filter_cutoff' must lie between the frequency and half the internal rate (got %g Hz)", f->filter_cutoff);
  return ds_tdt_check_gas(f->gas, f->temperature, f->pressure, f->dewpoint, err);
}

ds_status ds_tdt_fo_check(const ds_tdt_fo *f, ds_error *err) { return ds_facility_check(&f->base, err); }

static void fo_plausibility(const ds_facility *fac, const ds_body *b, ds_note_fn note, void *ctx) {
  const ds_tdt_fo *f = (const ds_tdt_fo *)fac;
  ds_tdt_plausibility(b, f->gas, f->temperature, f->pressure, f->dewpoint, f->density, f->speed_of_sound, f->velocity,
                      f->frequency, note, ctx);
}

/* ---------------------------------------------------------------- run */

#define DEG(x) ((x) * 180 / M_PI)

/* Everything a run resolves from spec + body before simulating. */
typedef struct fo_setup {
  const ds_tdt_fo *f;
  const ds_body *b;
  const ds_aero *aero;
  ds_tdt_geometry geo;
  double rho, a, qbar, fs[6], qfs;
  double omega;
} fo_setup;

typedef struct torque_ctx {
  const fo_setup *s;
  double IP, tau0, tauA, Tm, tlim, rlim;
  const double *gu, *gw;      /* gusts on the internal grid */
  double t0, dt;
  size_t n;
  ds_integrator *ode;   /* one CVODES memory for the shooting, the trims and the record */
  ds_error err;
} torque_ctx;

static void gust_at(const torque_ctx *c, double t, double *u, double *w) {
  if (!c->gu) {
    *u = *w = 0;
    return;
  }
  double x = (t - c->t0) / c->dt;
  if (x <= 0) {
    *u = c->gu[0], *w = c->gw[0];
    return;
  }
  size_t i = (size_t)x;
  if (i >= c->n - 1) {
    *u = c->gu[c->n - 1], *w = c->gw[c->n - 1];
    return;
  }
  double fr = x - (double)i;
  *u = c->gu[i] + fr * (c->gu[i + 1] - c->gu[i]);
  *w = c->gw[i] + fr * (c->gw[i + 1] - c->gw[i]);
}

/* Aerodynamic + gravity pitch moment about the pivot at (θ, q, gusts). */
static ds_status pivot_moment(const fo_setup *s, double theta, double q, double gu, double gw,
                              double *M, ds_error *err) {
  ds_tdt_flow flow = { s->rho, s->f->velocity, s->a, gu, gw, s->f->axis == DS_TDT_AXIS_YAW };
  double F[3], Mc[3];
  ds_status st = ds_tdt_aero_loads(s->aero, s->b, &flow, theta, q, F, Mc, err);
  if (st != DS_OK) return st;
  *M = ds_tdt_pivot_moment(s->b, &s->geo, theta, F, Mc);
  return DS_OK;
}

/* Drive torque the motor delivers: its state τ, rolled off linearly between
** 90 % and 100 % of the rate limit when it pushes in the direction of motion
** (the constant-torque region and knee of a servo motor's torque–speed
** curve). */
static double delivered_torque(const torque_ctx *c, double tau, double q) {
  if (tau * q <= 0) return tau;
  double r = fabs(q) / c->rlim;
  if (r <= 0.9) return tau;
  if (r >= 1) return 0;
  return tau * (1 - r) / 0.1;
}

static int torque_rhs(double t, const double *y, double *ydot, void *user) {
  torque_ctx *c = user;
  double gu, gw, M;
  gust_at(c, t, &gu, &gw);
  if (pivot_moment(c->s, y[0], y[1], gu, gw, &M, &c->err) != DS_OK) return -1;   /* unrecoverable (integrator.h) */
  double cmd = c->tau0 + c->tauA * sin(c->s->omega * t);
  if (cmd > c->tlim) cmd = c->tlim;
  if (cmd < -c->tlim) cmd = -c->tlim;
  ydot[0] = y[1];
  ydot[1] = (M + delivered_torque(c, y[2], y[1])) / c->IP;
  ydot[2] = c->Tm > 0 ? (cmd - y[2]) / c->Tm : 0;
  return 0;
}

/* Pre-test prediction: linearised stiffness k, damping c and the moment at
** the mean attitude, by central differences of the truth model (what a test
** engineer's prediction would supply to size the drive). */
static ds_status linearise(const fo_setup *s, double *k, double *c, double *M0, ds_error *err) {
  double h = 1e-5, hq = 1e-3, Mp, Mm;
  ds_status st;
  double a0 = s->f->mean_alpha;
  if ((st = pivot_moment(s, a0, 0, 0, 0, M0, err))) return st;
  if ((st = pivot_moment(s, a0 + h, 0, 0, 0, &Mp, err)) || (st = pivot_moment(s, a0 - h, 0, 0, 0, &Mm, err))) return st;
  *k = -(Mp - Mm) / (2 * h);
  if ((st = pivot_moment(s, a0, hq, 0, 0, &Mp, err)) || (st = pivot_moment(s, a0, -hq, 0, 0, &Mm, err))) return st;
  *c = -(Mp - Mm) / (2 * hq);
  return DS_OK;
}

/* Refines y0 onto the periodic solution through t0 by shooting: the lightly
** damped pitch mode (ζ ≈ 0.5 %) would otherwise carry any mismatch
** (gravity's cos θ with an offset pivot, limits, the motor) as a free
** oscillation at its own frequency through the whole record. Newton on
** y(t0 + T) − y0 = 0, Jacobian by forward differences, without gusts (the
** turbulence is switched on for the run itself). */
static ds_status shoot_periodic(torque_ctx *c, double y0[3], double t0, const double scale[3],
                                const ds_tdt_ode_opts *o, ds_error *err) {
  const double *sgu = c->gu, *sgw = c->gw;
  c->gu = c->gw = NULL;
  double tT = t0 + 2 * M_PI / c->s->omega;
  ds_status st = DS_OK;
  for (int it = 0; it < 6; it++) {
    double P[3], Pj[3], J[9], r[3];
    if ((st = ds_tdt_ode_solve(c->ode, torque_rhs, c, &c->err, y0, t0, &tT, 1, o, P, err)) != DS_OK) break;
    double res = 0;
    for (int i = 0; i < 3; i++) r[i] = -(P[i] - y0[i]), res = fmax(res, fabs(r[i]) / scale[i]);
    if (res < 1e-11) break;
    for (int j = 0; j < 3; j++) {
      double yp[3] = { y0[0], y0[1], y0[2] }, h = 1e-6 * scale[j];
      yp[j] += h;
      if ((st = ds_tdt_ode_solve(c->ode, torque_rhs, c, &c->err, yp, t0, &tT, 1, o, Pj, err)) != DS_OK) break;
      for (int i = 0; i < 3; i++) J[i * 3 + j] = (Pj[i] - P[i]) / h - (i == j);
    }
    if (st != DS_OK) break;
    if (ds_small_solve(J, r, 3, NULL) != DS_OK) break;   /* keep the start */
    for (int i = 0; i < 3; i++) y0[i] += r[i];
  }
  c->gu = sgu, c->gw = sgw;
  return st;
}

/* Mean and first-harmonic amplitude of θ over one period from y0 (gusts
** off): the trapezoidal rule over a whole period of a smooth periodic
** function converges spectrally, so 256 points give them to rounding. */
static ds_status period_moments(torque_ctx *c, const double y0[3], double t0, const ds_tdt_ode_opts *o,
                                double *mean, double *amplitude, ds_error *err) {
  enum { NP = 256 };
  double times[NP], ys[3 * NP];
  const double T = 2 * M_PI / c->s->omega;
  for (int k = 0; k < NP; k++) times[k] = t0 + T * (k + 1) / NP;   /* t0 + T ≡ t0 */
  const double *sgu = c->gu, *sgw = c->gw;
  c->gu = c->gw = NULL;
  ds_status st = ds_tdt_ode_solve(c->ode, torque_rhs, c, &c->err, y0, t0, times, NP, o, ys, err);
  c->gu = sgu, c->gw = sgw;
  if (st != DS_OK) return st;
  double m = 0, re = 0, im = 0;
  for (int k = 0; k < NP; k++) {
    double th = ys[3 * k], ph = c->s->omega * times[k];
    m += th, re += th * cos(ph), im += th * sin(ph);
  }
  *mean = m / NP;
  *amplitude = 2 * hypot(re, im) / NP;
  return DS_OK;
}

static ds_status torque_run(const fo_setup *s, ds_integrator *ode, const double *ti, size_t nint, const double *gu,
                            const double *gw, double *theta, double *q, double *qd, double *tau, ds_error *err) {
  const ds_tdt_fo *f = s->f;
  torque_ctx c;
  memset(&c, 0, sizeof c);
  c.s = s;
  c.ode = ode;
  c.IP = ds_tdt_pivot_inertia(s->b, &s->geo);
  c.Tm = f->motor_time_constant;
  c.gu = gu, c.gw = gw, c.t0 = ti[0], c.dt = ti[1] - ti[0], c.n = nint;
  double k, cd, M0;
  ds_status st = linearise(s, &k, &cd, &M0, err);
  if (st != DS_OK) return st;
  double w = s->omega;
  double complex D = k - c.IP * w * w + I * cd * w;     /* θ/τ = 1/D */
  double complex Gm = 1.0 / (1.0 + I * w * c.Tm);      /* motor lag */
  /* linearise() expands the pivot moment about the mean attitude α0:
  ** M(θ) ≈ M0 − k (θ − α0), so the mean torque that holds α0 is −M0 (not
  ** k α0 − M0, which is the expansion about θ = 0 and put the motion at
  ** twice the requested mean angle). */
  const int trim_mean = isnan(f->torque_mean), trim_amplitude = isnan(f->torque_amplitude);
  c.tau0 = trim_mean ? -M0 : f->torque_mean;
  c.tauA = trim_amplitude ? f->amplitude * cabs(D) / cabs(Gm) : f->torque_amplitude;
  c.tlim = isnan(f->torque_limit) ? 3 * (fabs(c.tau0) + fabs(c.tauA)) : f->torque_limit;
  /* Mean attitude the linear prediction gives for the mean torque. */
  double Theta_mean = f->mean_alpha;
  if (k != 0) Theta_mean += (c.tau0 + M0) / k;
  double complex Th = c.tauA * Gm / D;
  c.rlim = isnan(f->rate_limit) ? 2 * cabs(Th) * w : f->rate_limit;
  /* Start on the linear periodic solution at the first internal time:
  ** x(t) = Im(X e^{iωt}). */
  double complex e = cexp(I * w * ti[0]);
  double y0[3] = { Theta_mean + cimag(Th * e), cimag(I * w * Th * e), c.tau0 + cimag(c.tauA * Gm * e) };
  ds_tdt_ode_opts o = { 0, 1e-10, 1e-12, 0 };
  double scale[3] = { fmax(cabs(Th), 1e-3), fmax(cabs(Th) * w, 1e-3), fmax(fabs(c.tauA) + fabs(c.tau0), 1e-6) };
  if ((st = shoot_periodic(&c, y0, ti[0], scale, &o, err)) != DS_OK) return st;
  /* Trim the drive as the test engineer does until the encoder shows the
  ** requested motion: the linear prediction misses the mean and amplitude
  ** by the model's nonlinearity (gravity's cos θ, a table whose Cmq varies
  ** with α). Newton on (mean − α0, first harmonic − A) with the linear
  ** sensitivities 1/k and |Gm/D|; converges linearly at the rate of the
  ** nonlinearity. A torque the user gave is not trimmed. */
  if (trim_mean || trim_amplitude) {
    const double tol = 1e-9 * f->amplitude;
    double mean = NAN, amp = NAN;
    int it = 0;
    for (;; it++) {
      if ((st = period_moments(&c, y0, ti[0], &o, &mean, &amp, err)) != DS_OK) return st;
      double em = f->mean_alpha - mean, ratio = f->amplitude / amp;
      int ok = (!trim_mean || fabs(em) < tol) && (!trim_amplitude || fabs(amp - f->amplitude) < tol);
      if (ok) break;
      if (it == 30 || !(amp > 0) || !(k > 0))
        return ds_fail(err, DS_ESOLVER,
                       "torque mode: the drive could not be trimmed to mean %g deg, amplitude %g deg (reached %g "
                       "and %g deg after %d trims; stiffness %g N m/rad); a torque_limit or rate_limit may be "
                       "holding it back — give torque_mean and torque_amplitude to run the drive untrimmed",
                       DEG(f->mean_alpha), DEG(f->amplitude), DEG(mean), DEG(amp), it, k);
      /* New drive, and the start moved the same way (mean shifted, the
      ** oscillating part scaled) so the shooting starts close. */
      double target_mean = trim_mean ? f->mean_alpha : mean, r = trim_amplitude ? ratio : 1;
      double tau0_before = c.tau0;
      if (trim_mean) c.tau0 += k * em;
      if (trim_amplitude) c.tauA *= ratio;
      y0[0] = target_mean + (y0[0] - mean) * r;
      y0[1] *= r;
      y0[2] = c.tau0 + (y0[2] - tau0_before) * r;
      if ((st = shoot_periodic(&c, y0, ti[0], scale, &o, err)) != DS_OK) return st;
    }
  }
  double *ys = malloc(nint * 3 * sizeof *ys);
  if (!ys) return ds_fail(err, DS_ENOMEM, "out of memory for the torque-mode states");
  st = ds_tdt_ode_solve(ode, torque_rhs, &c, &c.err, y0, ti[0], ti, nint, &o, ys, err);
  if (st == DS_OK) {
    for (size_t i = 0; i < nint; i++) {
      double yd[3];
      if (torque_rhs(ti[i], ys + 3 * i, yd, &c)) {
        st = ds_fail(err, c.err.status, "%s", c.err.message);
        break;
      }
      theta[i] = ys[3 * i];
      q[i] = ys[3 * i + 1];
      qd[i] = yd[1];
      tau[i] = delivered_torque(&c, ys[3 * i + 2], ys[3 * i + 1]);
    }
  }
  free(ys);
  return st;
}

/* The torque-driven run with its integrator (3 states: θ, q, the motor's
** torque), made once for every integration of the run. */
static ds_status simulate_torque(const fo_setup *s, const double *ti, size_t nint, const double *gu,
                                 const double *gw, double *theta, double *q, double *qd, double *tau,
                                 ds_error *err) {
  ds_integrator *ode = NULL;
  ds_status st = ds_integrator_new(3, 0, &ode, err);
  if (st == DS_OK) st = torque_run(s, ode, ti, nint, gu, gw, theta, q, qd, tau, err);
  ds_integrator_free(ode);
  return st;
}


/* The balance rotates with the model: a rolled model's loads, computed in
** the rig frame, are recorded in body axes. */
static void to_body_axes(double L6[6]) {
  double f[3], m[3];
  ds_tdt_rig_to_body(L6, f);
  ds_tdt_rig_to_body(L6 + 3, m);
  for (int i = 0; i < 3; i++) L6[i] = f[i], L6[3 + i] = m[i];
}

/* The internal and output grids of a run (fo_run). */
typedef struct fo_grid {
  const ds_aa_filter *flt;
  size_t M, npre, nint, nout;   /* oversampling, pre-roll samples, internal and output samples */
  double dti;                   /* internal step, s */
} fo_grid;

/* The noise-free record's channels: encoder α, the wind-on balance
** (6), the wind-off balance (6), the drive torque (torque mode; NULL
** otherwise). */
enum { CLEAN_NCHAN = 14, CLEAN_DRIVE = 13 };

/* The noise-free record: the motion (prescribed, or the torque-driven rig
** integrated), the gusts when the turbulence source is on, the balance
** loads wind on and wind off at the internal rate, every channel through
** the anti-alias filter and sampled into out[] (nout each). */
static ds_status simulate_record(const fo_setup *sp, const ds_run_request *req, const fo_grid *g,
                                 double *const out[CLEAN_NCHAN], ds_error *err) {
  const fo_setup s = *sp;
  const ds_tdt_fo *f = s.f;
  const size_t nint = g->nint, npre = g->npre, M = g->M, nout = g->nout;
  const double dti = g->dti;
  ds_status st = DS_OK;
  /* One allocation for all internal-rate signals. */
  enum { TI, TH, Q, QD, TAU, GU, GW, ON0, OFF0 = ON0 + 6, NSIG = OFF0 + 6 };
  double *work = malloc((size_t)NSIG * nint * sizeof *work);
  if (!work) return ds_fail(err, DS_ENOMEM, "out of memory for %zu internal samples", nint);
  double *sig[NSIG];
  for (int i = 0; i < NSIG; i++) sig[i] = work + (size_t)i * nint;
  for (size_t i = 0; i < nint; i++) sig[TI][i] = ((double)i - (double)npre) * dti;

  /* Turbulence: gusts on the internal grid from the "turbulence" stream. */
  const ds_noise_source *turb = ds_noise_find(&f->base.noise, "turbulence");
  double intensity = turb ? turb->scale * turb->intensity : 0;
  int gusty = intensity > 0;
  if (gusty) {
    ds_rng r;
    ds_rng_init_named(&r, req->seed, req->run_index, "turbulence");
    double L = turb->length_scale_m > 0 ? turb->length_scale_m : f->turbulence_length;
    ds_gust_generate(&r, intensity, f->velocity, L, dti, nint, sig[GU], sig[GW]);
  } else {
    memset(sig[GU], 0, nint * sizeof(double));
    memset(sig[GW], 0, nint * sizeof(double));
  }

  if (f->mode == DS_FO_MOTION) {
    const double A = f->amplitude, w = s.omega;
    /* sin/cos of ωt by rotating the phasor one internal step at a time,
    ** re-anchored on the exact values every 64 steps (rounding stays
    ** ~1e-15). */
    const double cd = cos(w * dti), sd = sin(w * dti);
    double sn = 0, cs = 1;
    for (size_t i = 0; i < nint; i++) {
      if ((i & 63) == 0) {
        sn = sin(w * sig[TI][i]), cs = cos(w * sig[TI][i]);
      } else {
        double s2 = sn * cd + cs * sd;
        cs = cs * cd - sn * sd;
        sn = s2;
      }
      sig[TH][i] = f->mean_alpha + A * sn;
      sig[Q][i] = A * w * cs;
      sig[QD][i] = -A * w * w * sn;
      sig[TAU][i] = 0;
    }
  } else {
    st = simulate_torque(&s, sig[TI], nint, gusty ? sig[GU] : NULL, gusty ? sig[GW] : NULL, sig[TH], sig[Q],
                         sig[QD], sig[TAU], err);
    if (st != DS_OK) goto done;
  }

  /* Balance loads, wind on (aero + gravity + inertia) and wind off (the
  ** same motion, no flow: gravity + inertia). */
  const int rolled = f->axis == DS_TDT_AXIS_YAW;
  ds_tdt_flow on = { s.rho, f->velocity, s.a, 0, 0, rolled };
  for (size_t i = 0; i < nint; i++) {
    double F[3], Mc[3], L6on[6], L6off[6];
    on.gust_u = sig[GU][i], on.gust_w = sig[GW][i];
    if ((st = ds_tdt_aero_loads(s.aero, s.b, &on, sig[TH][i], sig[Q][i], F, Mc, err)) != DS_OK) goto done;
    double sth = sin(sig[TH][i]), cth = cos(sig[TH][i]);
    /* the wind-off record: the same motion without flow (no aerodynamic load) */
    ds_tdt_balance_loads_pair(s.b, &s.geo, sth, cth, sig[Q][i], sig[QD][i], F, Mc, L6on, L6off);
    if (rolled) to_body_axes(L6on), to_body_axes(L6off);
    for (int c = 0; c < 6; c++) sig[ON0 + c][i] = L6on[c], sig[OFF0 + c][i] = L6off[c];
  }

  /* Every analogue channel through the same anti-alias filter, then
  ** sampled: the wind-on and wind-off encoder see the same motion. */
  ds_aa_filter_decimate(g->flt, sig[TH], nint, npre, M, nout, out[0]);
  for (int c = 0; c < 6; c++) {
    ds_aa_filter_decimate(g->flt, sig[ON0 + c], nint, npre, M, nout, out[1 + c]);
    ds_aa_filter_decimate(g->flt, sig[OFF0 + c], nint, npre, M, nout, out[7 + c]);
  }
  if (out[CLEAN_DRIVE]) ds_aa_filter_decimate(g->flt, sig[TAU], nint, npre, M, nout, out[CLEAN_DRIVE]);
done:
  free(work);
  return st;
}

/* Everything the noise-free record is computed from, as bytes: every
** declared field of the spec (the declaration lists them all, so a field
** added later is in the key without touching this), the body's mass
** properties and reference geometry, and the truth model (kind, every
** named parameter with its value, the table's angles). 0 when the record
** cannot be reused: with gusts it depends on the run's turbulence stream,
** and when the key could not be built (out of memory). */
static int clean_key(const ds_tdt_fo *f, const ds_body *b, const ds_aero *a, ds_buf *key) {
  const ds_noise_source *turb = ds_noise_find(&f->base.noise, "turbulence");
  if (turb && turb->scale * turb->intensity > 0) return 0;
  const ds_facility_ops *ops = f->base.ops;
  for (size_t i = 0; i < ops->ndecl; i++) {
    double v = ds_field_value(&f->base, &ops->decl[i]);
    ds_buf_add(key, &v, sizeof v);
  }
  const double body[] = { b->diameter_m, b->area_m2, b->mass_kg, b->inertia[0][0], b->inertia[0][1],
                          b->inertia[0][2], b->inertia[1][0], b->inertia[1][1], b->inertia[1][2],
                          b->inertia[2][0], b->inertia[2][1], b->inertia[2][2], b->cg_m[0], b->cg_m[1], b->cg_m[2] };
  ds_buf_add(key, body, sizeof body);
  const size_t np = ds_aero_param_count(a), nt = ds_aero_table_size(a);
  const double shape[] = { (double)ds_aero_kind_of(a), (double)np, (double)nt, (double)ds_aero_table_extrapolates(a) };
  ds_buf_add(key, shape, sizeof shape);
  for (size_t i = 0; i < np; i++) {
    double v = ds_aero_param_value(a, i);
    ds_buf_add(key, &v, sizeof v);
    ds_buf_add(key, ds_aero_param_name(a, i), strlen(ds_aero_param_name(a, i)) + 1);
  }
  if (nt) ds_buf_add(key, ds_aero_table_alpha(a), nt * sizeof(double));
  return !key->oom;
}

/* The noise-free record is the same in every run of a campaign that varies
** none of its inputs (clean_key) — the measurement noise, drawn afterwards
** from the run's own streams, is all that differs — and computing it is
** two thirds of a motion-mode run (the loads at the internal rate and the
** anti-alias filters) and nearly all of a torque-mode run (the shooting
** and trims). So the last one is kept, process-wide (campaign workers run
** on their own copies of the facility), and reused when the key is equal
** byte for byte: the run's noise is added to the record the simulation
** gave, so the run is identical to simulating it again. One entry: a
** campaign that varies a field simulates every run, as before. Runs read
** the entry while others may replace it, so it is counted (refs) and freed
** by its last reader once it is no longer the cache's (live). */
typedef struct clean_rec {
  size_t refs;
  int live;        /* the cache's entry */
  ds_buf key;
  size_t nout;
  double *chan;    /* CLEAN_NCHAN × nout (the drive only in torque mode) */
} clean_rec;
static clean_rec *clean_entry;
static pthread_mutex_t clean_lock = PTHREAD_MUTEX_INITIALIZER;

static void clean_free(clean_rec *c) {
  ds_buf_free(&c->key);
  free(c->chan);
  free(c);
}

static void clean_release(clean_rec *c) {
  int rc = pthread_mutex_lock(&clean_lock);
  assert(rc == 0);
  assert(c->refs > 0);
  if (--c->refs == 0 && !c->live) clean_free(c);
  rc = pthread_mutex_unlock(&clean_lock);
  assert(rc == 0);
}

/* The run's noise-free record: the cache's when its key matches, else
** simulated (and made the cache's entry when it can be reused). Give it
** back with clean_release. */
static ds_status clean_acquire(const fo_setup *s, const ds_run_request *req, const fo_grid *g, clean_rec **out,
                               ds_error *err) {
  *out = NULL;
  const size_t nout = g->nout;
  ds_buf key;
  ds_buf_init(&key);
  const int cacheable = clean_key(s->f, req->body, s->aero, &key);
  int rc;
  if (cacheable) {
    rc = pthread_mutex_lock(&clean_lock);
    assert(rc == 0);
    clean_rec *e = clean_entry;
    if (e && e->nout == nout && e->key.len == key.len && memcmp(e->key.data, key.data, key.len) == 0) {
      e->refs++;
      *out = e;
    }
    rc = pthread_mutex_unlock(&clean_lock);
    assert(rc == 0);
    if (*out) {
      ds_buf_free(&key);
      return DS_OK;
    }
  }
  clean_rec *c = calloc(1, sizeof *c);
  if (c) c->chan = malloc(CLEAN_NCHAN * nout * sizeof *c->chan);
  if (!c || !c->chan) {
    free(c);
    ds_buf_free(&key);
    return ds_fail(err, DS_ENOMEM, "out of memory for the noise-free record (%zu samples)", nout);
  }
  c->nout = nout;
  c->refs = 1;
  double *dst[CLEAN_NCHAN];
  for (int k = 0; k < CLEAN_NCHAN; k++) dst[k] = c->chan + (size_t)k * nout;
  if (s->f->mode != DS_FO_TORQUE) dst[CLEAN_DRIVE] = NULL;
  ds_status st = simulate_record(s, req, g, dst, err);
  if (st != DS_OK) {
    clean_free(c);
    ds_buf_free(&key);
    return st;
  }
  if (cacheable) {
    c->key = key;   /* the record keeps the key's bytes */
    rc = pthread_mutex_lock(&clean_lock);
    assert(rc == 0);
    clean_rec *old = clean_entry;
    if (old) {
      old->live = 0;
      if (old->refs == 0) clean_free(old);
    }
    c->live = 1;
    clean_entry = c;
    rc = pthread_mutex_unlock(&clean_lock);
    assert(rc == 0);
  } else {
    ds_buf_free(&key);
  }
  *out = c;
  return DS_OK;
}

/* y[k] = x[k] + sigma · z_k, z the stream's standard normals (the ziggurat
** of rng.h), drawn a block at a time. */
static void add_white(ds_rng *r, double sigma, const double *x, double *y, size_t n) {
  typedef double v2d __attribute__((vector_size(16)));
  enum { BLOCK = 512 };
  double z[BLOCK];
  for (size_t k0 = 0; k0 < n; k0 += BLOCK) {
    const size_t m = n - k0 < BLOCK ? n - k0 : BLOCK;
    ds_rng_normals(r, z, m);
    size_t k = 0;
    for (; k + 2 <= m; k += 2) {   /* two samples at a time, the same operations on each */
      v2d xv, zv, out;
      memcpy(&xv, x + k0 + k, sizeof xv);
      memcpy(&zv, z + k, sizeof zv);
      out = xv + sigma * zv;
      memcpy(y + k0 + k, &out, sizeof out);
    }
    for (; k < m; k++) y[k0 + k] = x[k0 + k] + sigma * z[k];
  }
}

static ds_status fo_run(const ds_facility *fac, const ds_run_request *req, ds_dataset **out, ds_error *err) {
  const ds_tdt_fo *f = (const ds_tdt_fo *)fac;
  *out = NULL;
  ds_status st = ds_tdt_fo_check(f, err);
  if (st != DS_OK) return st;
  /* before anything is allocated: the internal grid holds 20 signals (NSIG below) */
  if ((st = ds_check_sample_budget(f->cycles / f->frequency * f->sample_rate * f->oversample + 1, 20, "tdt_fo run", err))) return st;
  if (!req->body) return ds_fail(err, DS_EINVAL, "a run needs a body");
  if (!req->aero) return ds_fail(err, DS_EINVAL, "a run needs the truth aerodynamics (aero)");
  if ((st = ds_body_check(req->body, err)) != DS_OK) return st;
  static const char *const noise_channels[] = { "balance", "q", "encoder", NULL };
  if ((st = ds_tdt_check_noise_kinds(&f->base.noise, noise_channels, "tdt_fo", err)) != DS_OK) return st;

  fo_setup s;
  memset(&s, 0, sizeof s);
  s.f = f, s.b = req->body, s.aero = req->aero;
  ds_body rolled_body;   /* the yaw axis: the body as the rig frame sees it */
  if (f->axis == DS_TDT_AXIS_YAW) {
    ds_tdt_roll_body(req->body, &rolled_body);
    s.b = &rolled_body;
  }
  ds_air gas;
  if ((st = ds_air_tunnel(&gas, f->gas, f->temperature, f->pressure, f->dewpoint, err)) != DS_OK) {
    ds_error_prefix(err, "tdt_fo gas: ");
    return st;
  }
  s.rho = isnan(f->density) ? gas.density_kg_m3 : f->density;
  s.a = isnan(f->speed_of_sound) ? gas.speed_of_sound_m_s : f->speed_of_sound;
  s.qbar = 0.5 * s.rho * f->velocity * f->velocity;
  s.geo.pivot_x = isnan(f->pivot) ? s.b->cg_m[0] : f->pivot;
  s.geo.balance_x = isnan(f->balance_station) ? s.geo.pivot_x : f->balance_station;
  double fsd[6];
  ds_balance_default_full_scale(req->body, s.qbar, fsd);
  for (int i = 0; i < 6; i++) s.fs[i] = isnan(f->full_scale[i]) ? fsd[i] : f->full_scale[i];
  s.qfs = isnan(f->q_full_scale) ? (s.qbar > 0 ? 2 * s.qbar : 1000) : f->q_full_scale;
  s.omega = 2 * M_PI * f->frequency;
  if (!(s.qbar > 0)) return ds_fail(err, DS_EINVAL, "field 'velocity' must be positive for a wind-on run (got %g m/s)", f->velocity);

  /* Time grids: output t_k = k / fs covering `cycles` periods; internal grid
  ** M times finer, starting early enough for the filter (and, in torque
  ** mode, the settling) so the record begins in steady state. */
  const size_t M = (size_t)f->oversample;
  const double fsr = f->sample_rate, fi = fsr * (double)M, dti = 1 / fi;
  const double duration = f->cycles / f->frequency;
  const size_t nout = (size_t)ceil(duration * fsr - 1e-9) + 1;
  ds_aa_filter flt;
  double cutoff = isnan(f->filter_cutoff) ? 0.25 * fsr : f->filter_cutoff;
  if ((st = ds_aa_filter_design(&flt, (int)f->filter_order, cutoff, fi, err)) != DS_OK) return st;
  double pre = ds_aa_filter_preroll(&flt) + (f->mode == DS_FO_TORQUE ? f->settle_cycles / f->frequency : 0);
  const size_t npre = (size_t)ceil(pre * fi);
  const size_t nint = npre + (nout - 1) * M + 1;

  ds_dataset *ds = ds_dataset_new(nout);
  if (!ds) return ds_fail(err, DS_ENOMEM, "out of memory for the data set");
  /* every sample of these is written below (t, the filter outputs, q̄): no zeroing pass */
  double *t = ds_dataset_add_unset(ds, "t", "s", err);
  double *alpha = ds_dataset_add_unset(ds, "alpha", "rad", err);
  double *tare_alpha = ds_dataset_add_unset(ds, "tare_alpha", "rad", err);
  double *qbar = ds_dataset_add_unset(ds, "qbar", "Pa", err);
  double *chon[6], *choff[6], *drive = NULL;
  int ok = t && alpha && tare_alpha && qbar;
  for (int c = 0; c < 6 && ok; c++) {
    chon[c] = ds_dataset_add_unset(ds, ds_channel_balance[c], c < 3 ? "N" : "N m", err);
    choff[c] = ds_dataset_add_unset(ds, ds_channel_tare[c], c < 3 ? "N" : "N m", err);
    ok = chon[c] && choff[c];
  }
  if (ok && f->mode == DS_FO_TORQUE) ok = (drive = ds_dataset_add_unset(ds, "drive_torque", "N m", err)) != NULL;
  if (!ok) {
    ds_dataset_free(ds);
    return DS_ENOMEM;
  }
  for (size_t k = 0; k < nout; k++) t[k] = (double)k / fsr;
  const fo_grid grid = { &flt, M, npre, nint, nout, dti };
  clean_rec *clean = NULL;
  if ((st = clean_acquire(&s, req, &grid, &clean, err)) != DS_OK) {
    ds_dataset_free(ds);
    return st;
  }
  /* the noise-free channels; the noise below writes record = clean + noise */
  const double *const clean_alpha = clean->chan;
  const double *clean_on[6], *clean_off[6];
  for (int c = 0; c < 6; c++) clean_on[c] = clean->chan + (size_t)(1 + c) * nout, clean_off[c] = clean->chan + (size_t)(7 + c) * nout;
  if (drive) memcpy(drive, clean->chan + (size_t)CLEAN_DRIVE * nout, nout * sizeof *drive);

  /* Measurement noise, each source from its own stream (wind-on and tare
  ** records draw separately). */
  const ds_noise_set *ns = &f->base.noise;
  ds_rng r;
  double enc = ds_noise_magnitude(ns, "encoder", 0);
  if (enc > 0) {
    ds_rng_init_named(&r, req->seed, req->run_index, "encoder");
    add_white(&r, enc, clean_alpha, alpha, nout);
    ds_rng_init_named(&r, req->seed, req->run_index, "encoder:tare");
    add_white(&r, enc, clean_alpha, tare_alpha, nout);
  } else {
    memcpy(alpha, clean_alpha, nout * sizeof *alpha);
    memcpy(tare_alpha, clean_alpha, nout * sizeof *alpha);
  }
  double qs = ds_noise_magnitude(ns, "q", s.qfs);
  for (size_t k = 0; k < nout; k++) qbar[k] = s.qbar;
  if (qs > 0) {
    ds_rng_init_named(&r, req->seed, req->run_index, "q");
    add_white(&r, qs, qbar, qbar, nout);
  }
  ds_balance_errors be;
  ds_balance_draw_errors(ns, s.fs, req->seed, req->run_index, "on", &be);
  ds_rng_init_named(&r, req->seed, req->run_index, "balance");
  ds_balance_corrupt(ns, s.fs, &be, &r, t, nout, clean_on, chon);
  ds_balance_draw_errors(ns, s.fs, req->seed, req->run_index, "tare", &be);
  ds_rng_init_named(&r, req->seed, req->run_index, "balance:tare");
  ds_balance_corrupt(ns, s.fs, &be, &r, t, nout, clean_off, choff);
  clean_release(clean);
  /* Tones: a channel whose source is a noise.tone carries it instead of
  ** white noise; the wind-off record is another time, so its own phase.
  ** One disturbance on the balance: the same phase on every component. */
  const double *const tone_on[] = { alpha, qbar, chon[0], chon[1], chon[2], chon[3], chon[4], chon[5] };
  const double *const tone_off[] = { tare_alpha, NULL, choff[0], choff[1], choff[2], choff[3], choff[4], choff[5] };
  static const char *const tone_src[] = { "encoder", "q", "balance", "balance", "balance", "balance", "balance", "balance" };
  for (int c = 0; c < 8 && st == DS_OK; c++) {
    const ds_noise_source *tone = ds_noise_find(ns, tone_src[c]);
    if (!tone || tone->kind != DS_NOISE_TONE) continue;
    char tare_stream[48];
    snprintf(tare_stream, sizeof tare_stream, "%s:tare", tone_src[c]);
    st = ds_noise_tone_corrupt(tone, req->seed, req->run_index, NULL, t, NULL, nout, (double *)tone_on[c], err);
    if (st == DS_OK && tone_off[c])
      st = ds_noise_tone_corrupt(tone, req->seed, req->run_index, tare_stream, t, NULL, nout, (double *)tone_off[c], err);
  }
  if (st != DS_OK) {
    ds_error_prefix(err, "tdt_fo: ");
    ds_dataset_free(ds);
    return st;
  }

  /* Conditions and geometry: what the reduction (and a user) needs. */
  ds_record rec = { ds, DS_OK };
  ds_record_text(&rec, DS_KEY_FACILITY, "tdt_fo");
  ds_record_text(&rec, DS_KEY_MODE, f->mode == DS_FO_TORQUE ? "torque" : "motion");
  ds_record_text(&rec, DS_KEY_GAS, f->gas == DS_GAS_R134A ? "r134a" : "air");
  ds_record_text(&rec, DS_KEY_AXIS, f->axis == DS_TDT_AXIS_YAW ? "yaw" : "pitch");
  ds_record_number(&rec, DS_KEY_VELOCITY, f->velocity);
  ds_record_number(&rec, DS_KEY_MEAN_ALPHA, f->mean_alpha);
  ds_record_number(&rec, DS_KEY_AMPLITUDE, f->amplitude);
  ds_record_number(&rec, DS_KEY_FREQUENCY, f->frequency);
  ds_record_number(&rec, DS_KEY_CYCLES, f->cycles);
  ds_record_number(&rec, DS_KEY_SAMPLE_RATE, fsr);
  ds_record_number(&rec, DS_KEY_DENSITY, s.rho);
  ds_record_number(&rec, DS_KEY_SPEED_OF_SOUND, s.a);
  ds_record_number(&rec, DS_KEY_MACH, f->velocity / s.a);
  ds_record_number(&rec, DS_KEY_QBAR, s.qbar);
  ds_record_number(&rec, DS_KEY_REDUCED_FREQUENCY, s.omega * s.b->diameter_m / (2 * f->velocity));
  ds_record_body(&rec, req->body);   /* body axes, as the balance records */
  ds_record_number(&rec, DS_KEY_PIVOT, s.geo.pivot_x);
  ds_record_number(&rec, DS_KEY_BALANCE_STATION, s.geo.balance_x);
  ds_record_number(&rec, DS_KEY_FILTER_CUTOFF, flt.nsections ? cutoff : 0);
  ds_record_number(&rec, DS_KEY_FILTER_ORDER, f->filter_order);
  ds_record_number(&rec, DS_KEY_HARMONICS, f->harmonics);
  ds_record_number(&rec, DS_KEY_SEED, (double)req->seed);
  ds_record_number(&rec, DS_KEY_RUN_INDEX, (double)req->run_index);
  for (int c = 0; c < 6; c++) {
    char key[32];
    snprintf(key, sizeof key, DS_KEY_FULL_SCALE_PREFIX "%s", ds_balance_components[c]);
    ds_record_number(&rec, key, s.fs[c]);
  }
  ds_record_truth(&rec, s.aero);
  if ((st = ds_record_done(&rec, "tdt_fo", err)) != DS_OK) {
    ds_dataset_free(ds);
    return st;
  }

  if ((st = ds_tdt_fo_reduce(ds, err)) != DS_OK) {
    ds_error_prefix(err, "tdt_fo reduction: ");
    ds_dataset_free(ds);
    return st;
  }
  *out = ds;
  return DS_OK;
}

const ds_facility_ops ds_tdt_fo_ops = {
  .name = "tdt_fo",
  .clone = ds_facility_clone_plain,
  .destroy = ds_facility_destroy_plain,
  .run = fo_run,
  .decl = fo_decl,
  .ndecl = sizeof fo_decl / sizeof fo_decl[0],
  .spec_size = sizeof(ds_tdt_fo),
  .doc = "TDT forced oscillation: a sting-mounted model driven in pitch, 6-component balance, wind-off tare",
  .noise_sources = ds_tdt_fo_noise_sources,
  .default_noise = ds_tdt_fo_default_noise,
  .check = fo_check,
  .plausibility = fo_plausibility,
};
