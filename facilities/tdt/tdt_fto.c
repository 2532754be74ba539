/*
** tdt_fto.c — the TDT free-to-oscillate facility (tdt_fto.h): spec, its field
** declaration, and one run = wind-on release + wind-off tare release, each
** integrated about the pivot, filtered, sampled and corrupted.
*/
#include "tdt_fto.h"

#include <assert.h>
#include <math.h>
#include <pthread.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ds_limits.h"
#include "integrator.h"
#include "record_keys.h"
#include "rng.h"
#include "sensors.h"
#include "tdt_fields.h"
#include "turbulence.h"

const char *const ds_tdt_fto_noise_sources[] = { "encoder", "q", "turbulence", NULL };

void ds_tdt_fto_default_noise(ds_noise_set *ns) {
  memset(ns, 0, sizeof *ns);
  ds_noise_source s;
  memset(&s, 0, sizeof s);
  s.scale = 1;
  s.kind = DS_NOISE_WHITE;
  snprintf(s.name, sizeof s.name, "q");
  s.fraction_of_full_scale = 0.0005;
  ds_noise_put(ns, &s, NULL);
  snprintf(s.name, sizeof s.name, "encoder");
  s.fraction_of_full_scale = 0;
  s.sigma = 0.01 * M_PI / 180;
  ds_noise_put(ns, &s, NULL);
  /* Turbulence available by name, not in the default set (see tdt_fo.c). */
}

/* The one declaration of tdt_fto's fields (facility.h). The mechanism
** defaults are assumed (no published values): a ball-bearing pivot. */

#define FTO(member) .offset = offsetof(ds_tdt_fto, member)
#define POSITIVE (DS_FIELD_GT_MIN | DS_FIELD_VARY)
#define NONNEGATIVE (DS_FIELD_GE_MIN | DS_FIELD_VARY)
#define AUTO_POSITIVE (DS_FIELD_AUTO | DS_FIELD_GT_MIN | DS_FIELD_VARY)
static const ds_field fto_decl[] = {
  DS_TDT_AXIS_FIELD(ds_tdt_fto),
  { .name = "velocity", FTO(velocity), .unit = "mps", .default_value = 60, .flags = POSITIVE, .doc = "free-stream speed" },
  { .name = "release_alpha", FTO(release_alpha), .unit = "deg", .default_value = 12 * M_PI / 180,
    .flags = DS_FIELD_VARY, .doc = "angle the model is released from (between the stops)" },
  { .name = "duration", FTO(duration), .unit = "sec", .default_value = 6, .flags = POSITIVE, .doc = "recorded time after release" },
  { .name = "sample_rate", FTO(sample_rate), .unit = "Hz", .default_value = 1000, .flags = POSITIVE, .doc = "output sample rate" },
  DS_TDT_SAMPLING_FIELDS(ds_tdt_fto),
  { .name = "filter_cutoff", FTO(filter_cutoff), .unit = "Hz", .default_value = NAN, .flags = AUTO_POSITIVE,
    .doc = "anti-alias cut-off, below half the internal rate (auto: sample_rate / 4)" },
  DS_TDT_GAS_FIELDS(ds_tdt_fto),
  { .name = "friction.viscous", FTO(viscous), .unit = "N m s/rad", .default_value = 5e-5, .flags = NONNEGATIVE,
    .doc = "bearing viscous friction c_v (assumed)" },
  { .name = "friction.coulomb", FTO(coulomb), .unit = "N m", .default_value = 1e-4, .flags = NONNEGATIVE,
    .doc = "bearing Coulomb friction torque T_c (assumed)" },
  { .name = "friction.coulomb_rate", FTO(coulomb_rate), .unit = "rad/s", .default_value = 1e-3, .flags = POSITIVE,
    .doc = "rate ω_ε regularising the Coulomb sign as tanh(θ̇/ω_ε)" },
  { .name = "spring", FTO(spring), .unit = "N m/rad", .default_value = 0.5, .flags = NONNEGATIVE,
    .doc = "centring spring k_s (assumed; gives the wind-off tare its restoring moment)" },
  { .name = "spring_alpha", FTO(spring_alpha), .unit = "deg", .default_value = 0, .flags = DS_FIELD_VARY,
    .doc = "neutral angle θ_s of the centring spring" },
  { .name = "stops.low", FTO(stop_low), .unit = "deg", .default_value = -25 * M_PI / 180, .flags = DS_FIELD_VARY,
    .doc = "lower mechanical stop (below stops.high)" },
  { .name = "stops.high", FTO(stop_high), .unit = "deg", .default_value = 25 * M_PI / 180, .flags = DS_FIELD_VARY,
    .doc = "upper mechanical stop" },
  { .name = "stops.stiffness", FTO(stop_stiffness), .unit = "N m/rad", .default_value = 200, .flags = POSITIVE,
    .doc = "contact stiffness k_c of a stop (assumed)" },
  { .name = "stops.damping", FTO(stop_damping), .unit = "N m s/rad", .default_value = 0.05, .flags = NONNEGATIVE,
    .doc = "contact damping c_c of a stop (assumed)" },
  DS_TDT_TRANSDUCER_FIELDS(ds_tdt_fto),
};
#undef AUTO_POSITIVE
#undef NONNEGATIVE
#undef POSITIVE
#undef FTO

ds_tdt_fto *ds_tdt_fto_new(void) { return (ds_tdt_fto *)ds_facility_new(&ds_tdt_fto_ops); }

/* What the declaration cannot say: checks across fields. */
static ds_status fto_check(const ds_facility *fac, ds_error *err) {
  const ds_tdt_fto *f = (const ds_tdt_fto *)fac;
  ds_status st = ds_tdt_check_filter_order(f->filter_order, err);
  if (st != DS_OK) return st;
  if (!isnan(f->filter_cutoff) && !(f->filter_cutoff < 0.5 * f->sample_rate * f->oversample))
    return ds_fail(err, DS_EINVAL, "field 'filter_cutoff' must lie below half the internal rate (got %g Hz)", f->filter_cutoff);
  if (!(f->stop_low < f->stop_high)) return ds_fail(err, DS_EINVAL, "field 'stops': low (%g deg) must be below high (%g deg)",
                                                    f->stop_low * 180 / M_PI, f->stop_high * 180 / M_PI);
  if (!(f->release_alpha > f->stop_low && f->release_alpha < f->stop_high))
    return ds_fail(err, DS_EINVAL, "field 'release_alpha' (%g deg) must lie between the stops (%g deg, %g deg)",
                   f->release_alpha * 180 / M_PI, f->stop_low * 180 / M_PI, f->stop_high * 180 / M_PI);
  return ds_tdt_check_gas(f->gas, f->temperature, f->pressure, f->dewpoint, err);
}

ds_status ds_tdt_fto_check(const ds_tdt_fto *f, ds_error *err) { return ds_facility_check(&f->base, err); }

static void fto_plausibility(const ds_facility *fac, const ds_body *b, ds_note_fn note, void *ctx) {
  const ds_tdt_fto *f = (const ds_tdt_fto *)fac;
  ds_tdt_plausibility(b, f->gas, f->temperature, f->pressure, f->dewpoint, f->density, f->speed_of_sound, f->velocity,
                      0, note, ctx);
}

typedef struct fto_ctx {
  const ds_tdt_fto *f;
  const ds_body *b;
  const ds_aero *aero;
  ds_tdt_geometry geo;
  ds_tdt_flow flow;
  double IP;
  const double *gu, *gw;
  double t0, dt;
  size_t n;
  ds_error err;
} fto_ctx;

/* Mechanism moment: spring, bearing friction, stops. */
static double mechanism(const ds_tdt_fto *f, double th, double q) {
  double M = -f->spring * (th - f->spring_alpha) - f->viscous * q - f->coulomb * tanh(q / f->coulomb_rate);
  if (th > f->stop_high) {
    double c = -f->stop_stiffness * (th - f->stop_high) - f->stop_damping * q;
    if (c < 0) M += c;   /* a stop pushes, never pulls */
  } else if (th < f->stop_low) {
    double c = -f->stop_stiffness * (th - f->stop_low) - f->stop_damping * q;
    if (c > 0) M += c;
  }
  return M;
}

static int fto_rhs(double t, const double *y, double *ydot, void *user) {
  fto_ctx *c = user;
  ds_tdt_flow flow = c->flow;
  if (c->gu && flow.velocity > 0) {
    double x = (t - c->t0) / c->dt;
    size_t i = x <= 0 ? 0 : (size_t)x;
    if (i >= c->n - 1) i = c->n - 2;
    double fr = x - (double)i;
    if (fr < 0) fr = 0;
    if (fr > 1) fr = 1;
    flow.gust_u = c->gu[i] + fr * (c->gu[i + 1] - c->gu[i]);
    flow.gust_w = c->gw[i] + fr * (c->gw[i + 1] - c->gw[i]);
  }
  double F[3], Mc[3];
  if (ds_tdt_aero_loads(c->aero, c->b, &flow, y[0], y[1], F, Mc, &c->err) != DS_OK) return 1;
  double M = ds_tdt_pivot_moment(c->b, &c->geo, y[0], F, Mc) + mechanism(c->f, y[0], y[1]);
  ydot[0] = y[1];
  ydot[1] = M / c->IP;
  return 0;
}

/* fto_rhs for the integrators (DOP853 and the BDF fallback): a failure of
** the aerodynamic model (recorded in c->err) is unrecoverable, not a reason
** to shorten the step. */
static int fto_rhs_dop853(double t, const double *y, double *ydot, void *user) {
  return fto_rhs(t, y, ydot, user) ? -1 : 0;
}

/* DOP853's step limit for one release: a default release takes ~2500 steps
** (rejected ones included); far more means the problem has become stiff (a
** very sharp Coulomb sign, a very stiff stop) or the motion diverges, and
** CVODES's BDF takes over. */
#define FTO_DOP853_MAX_STEPS 200000

/* Whether a release integrated without the contact step limit may have
** touched a stop: the samples (the dense output, every dti) came within a
** degree of one, or within what the motion can travel between two samples
** (at most max|θ̈| dti²/8 past the sampled extreme, bounded by the largest
** second difference). A contact that falls between a step's stages leaves
** the computed motion passing through the stop, so its samples reach the
** stop and the test catches it too. */
static int may_touch_stop(const ds_tdt_fto *f, const double *ys, size_t nint) {
  double hi = -INFINITY, lo = INFINITY, d2 = 0;
  for (size_t i = 0; i < nint; i++) {
    double th = ys[2 * i];
    hi = fmax(hi, th), lo = fmin(lo, th);
    if (i > 0 && i + 1 < nint) d2 = fmax(d2, fabs(ys[2 * i + 2] - 2 * th + ys[2 * i - 2]));
  }
  double margin = M_PI / 180 + d2 / 8;
  return !(hi < f->stop_high - margin && lo > f->stop_low + margin);
}

/* Integrates one release on the internal grid ti[k] = k dti (ti[0] = 0 =
** release) into ys (θ, θ̇ per sample). The motion is not stiff with the
** rig's defaults (the stiffest rate is the bearing's Coulomb slope
** T_c/(ω_ε I_P) ≈ 45 1/s; the stop contact's frequency √(k_c/I_P) ≈
** 300 rad/s), so the explicit DOP853 with its dense output takes it, at
** rtol 1e-9 as before: ~8× fewer instructions than CVODES's BDF with its
** contact step limit (bench/workloads/fto_sim.lua). First without a step
** limit; a release that may have touched a stop (may_touch_stop) is
** integrated again with no step longer than a tenth of the contact period
** 2π √(I_P/k_c), so that the contact is resolved. When DOP853 fails (its
** step limit: the problem has turned stiff, or the motion diverges) the
** release is integrated by CVODES's BDF, whose messages explain the cause
** (ds_tdt_ode_solve, tdt_rig.h). */
static ds_status release(fto_ctx *c, ds_integrator *it, const double *ti, size_t nint, double dti, double *theta,
                         double *ys, ds_error *err) {
  double y0[2] = { c->f->release_alpha, 0 };
  double tc = 2 * M_PI * sqrt(c->IP / c->f->stop_stiffness);
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = DS_ODE_DOP853;
  o.rtol = 1e-9, o.atol = 1e-11;
  o.max_steps = FTO_DOP853_MAX_STEPS;
  ds_ode_result res;
  memset(&c->err, 0, sizeof c->err);
  ds_status st = DS_OK;
  if (c->gu) {
    /* Gusts: interpolated linearly between the grid's samples, so the
    ** right-hand side has a kink at every one, and a step across a kink
    ** would be cut down by the error control to a fraction of the grid
    ** spacing (~40× the work). One integration per grid interval instead:
    ** the forcing is smooth inside each, and one step of the spacing
    ** (ω dti ≈ 0.02) meets the tolerance except at a turning point, where
    ** the error control shortens it for the bearing's Coulomb sign. Steps
    ** never exceed dti (0.5 ms by default) nor a tenth of the contact period
    ** (2 ms by default; the bound acts at low sample rates): no second pass. */
    o.initial_step = fmin(dti, tc / 10);
    o.max_step = tc / 10;
    memcpy(ys, y0, sizeof y0);
    for (size_t i = 0; i + 1 < nint && st == DS_OK; i++) {
      double yi[2] = { ys[2 * i], ys[2 * i + 1] };
      st = ds_integrate(it, &o, fto_rhs_dop853, NULL, c, ti[i], yi, dti, 2, ys + 2 * i, &c->err, &res, err);
    }
  } else {
    st = ds_integrate(it, &o, fto_rhs_dop853, NULL, c, ti[0], y0, dti, nint, ys, &c->err, &res, err);
  }
  if (st == DS_OK && !c->gu && may_touch_stop(c->f, ys, nint)) {
    o.max_step = tc / 10;
    st = ds_integrate(it, &o, fto_rhs_dop853, NULL, c, ti[0], y0, dti, nint, ys, &c->err, &res, err);
  }
  if (st == DS_ESOLVER && c->err.status == DS_OK) {
    ds_tdt_ode_opts bdf = { 1, 1e-9, 1e-11, tc / 20 };
    st = ds_tdt_ode_solve(it, fto_rhs_dop853, c, &c->err, y0, ti[0], ti, nint, &bdf, ys, err);
  }
  if (st == DS_OK)
    for (size_t i = 0; i < nint; i++) theta[i] = ys[2 * i];
  return st;
}

/* The wind-off release (the tare) depends on the mechanism, the release,
** the body's mass, CG and pivot inertia and the internal grid, but not on
** the flow, the noise or the run's seed: in a campaign that varies none of
** those it is the same in every run (half of a run's simulation). So the
** last one is kept, process-wide (campaign workers run on their own copies
** of the facility), under a lock, and reused when every input is equal
** bit for bit; the stored θ(t) is the release the integration gave, so the
** records are identical to integrating it again. One entry: a study that
** alternates mechanisms integrates each time, as before. */
enum { TARE_KEY_N = 18 };
static struct {
  double key[TARE_KEY_N];
  size_t nint;
  double *theta;   /* nint internal samples; NULL: empty */
  size_t cap;
} tare_cache;
static pthread_mutex_t tare_cache_lock = PTHREAD_MUTEX_INITIALIZER;

static void tare_key(const fto_ctx *c, size_t nint, double dti, double key[TARE_KEY_N]) {
  const ds_tdt_fto *f = c->f;
  const double k[TARE_KEY_N] = { f->release_alpha, f->viscous, f->coulomb, f->coulomb_rate, f->spring,
                                 f->spring_alpha, f->stop_low, f->stop_high, f->stop_stiffness, f->stop_damping,
                                 c->b->mass_kg, c->b->cg_m[0], c->b->cg_m[2], c->geo.pivot_x, c->IP, dti,
                                 (double)nint, (double)f->axis };
  memcpy(key, k, sizeof k);
}

/* The wind-off release into theta: from the cache when its inputs match
** (tare_key), else integrated (release) and stored. */
static ds_status tare_release(fto_ctx *c, ds_integrator *it, const double *ti, size_t nint, double dti, double *theta,
                              double *ys, ds_error *err) {
  double key[TARE_KEY_N];
  tare_key(c, nint, dti, key);
  int rc = pthread_mutex_lock(&tare_cache_lock);
  assert(rc == 0);
  int hit = tare_cache.theta && tare_cache.nint == nint && memcmp(tare_cache.key, key, sizeof key) == 0;
  if (hit) memcpy(theta, tare_cache.theta, nint * sizeof *theta);
  rc = pthread_mutex_unlock(&tare_cache_lock);
  assert(rc == 0);
  if (hit) return DS_OK;
  ds_status st = release(c, it, ti, nint, dti, theta, ys, err);
  if (st != DS_OK) return st;
  rc = pthread_mutex_lock(&tare_cache_lock);
  assert(rc == 0);
  if (tare_cache.cap < nint) {
    /* a failed allocation leaves the cache empty: the next run integrates */
    free(tare_cache.theta);
    tare_cache.theta = malloc(nint * sizeof *tare_cache.theta);
    tare_cache.cap = tare_cache.theta ? nint : 0;
  }
  if (tare_cache.theta) {
    memcpy(tare_cache.theta, theta, nint * sizeof *theta);
    memcpy(tare_cache.key, key, sizeof key);
    tare_cache.nint = nint;
  }
  rc = pthread_mutex_unlock(&tare_cache_lock);
  assert(rc == 0);
  return DS_OK;
}


static ds_status fto_run(const ds_facility *fac, const ds_run_request *req, ds_dataset **out, ds_error *err) {
  const ds_tdt_fto *f = (const ds_tdt_fto *)fac;
  *out = NULL;
  ds_status st = ds_tdt_fto_check(f, err);
  if (st != DS_OK) return st;
  /* before anything is allocated: the internal grid holds 7 signals (work below) */
  if ((st = ds_check_sample_budget(f->duration * f->sample_rate * f->oversample + 1, 7, "tdt_fto run", err))) return st;
  if (!req->body) return ds_fail(err, DS_EINVAL, "a run needs a body");
  if (!req->aero) return ds_fail(err, DS_EINVAL, "a run needs the truth aerodynamics (aero)");
  if ((st = ds_body_check(req->body, err)) != DS_OK) return st;
  if (!(f->velocity > 0)) return ds_fail(err, DS_EINVAL, "field 'velocity' must be positive for a wind-on run (got %g m/s)", f->velocity);
  static const char *const noise_channels[] = { "q", "encoder", NULL };
  if ((st = ds_tdt_check_noise_kinds(&f->base.noise, noise_channels, "tdt_fto", err)) != DS_OK) return st;

  fto_ctx c;
  memset(&c, 0, sizeof c);
  c.f = f, c.b = req->body, c.aero = req->aero;
  ds_body rolled_body;   /* the yaw axis: the body as the rig frame sees it */
  const int rolled = f->axis == DS_TDT_AXIS_YAW;
  if (rolled) {
    ds_tdt_roll_body(req->body, &rolled_body);
    c.b = &rolled_body;
  }
  ds_air gas;
  if ((st = ds_air_tunnel(&gas, f->gas, f->temperature, f->pressure, f->dewpoint, err)) != DS_OK) {
    ds_error_prefix(err, "tdt_fto gas: ");
    return st;
  }
  double rho = gas.density_kg_m3, a = gas.speed_of_sound_m_s;
  if (!isnan(f->density)) rho = f->density;
  if (!isnan(f->speed_of_sound)) a = f->speed_of_sound;
  c.geo.pivot_x = isnan(f->pivot) ? c.b->cg_m[0] : f->pivot;
  c.geo.balance_x = c.geo.pivot_x;
  c.IP = ds_tdt_pivot_inertia(c.b, &c.geo);
  double qbar = 0.5 * rho * f->velocity * f->velocity;
  double qfs = isnan(f->q_full_scale) ? 2 * qbar : f->q_full_scale;

  const size_t M = (size_t)f->oversample;
  const double fsr = f->sample_rate, fi = fsr * (double)M, dti = 1 / fi;
  const size_t nout = (size_t)floor(f->duration * fsr + 1e-9) + 1;
  const size_t nint = (nout - 1) * M + 1;
  ds_aa_filter flt;
  double cutoff = isnan(f->filter_cutoff) ? 0.25 * fsr : f->filter_cutoff;
  if ((st = ds_aa_filter_design(&flt, (int)f->filter_order, cutoff, fi, err)) != DS_OK) return st;

  double *work = malloc(7 * nint * sizeof *work);
  if (!work) return ds_fail(err, DS_ENOMEM, "out of memory for %zu internal samples", nint);
  double *ti = work, *gu = work + nint, *gw = work + 2 * nint, *th_on = work + 3 * nint, *th_off = work + 4 * nint;
  double *states = work + 5 * nint;   /* (θ, θ̇) of one release: 2 nint */
  ds_integrator *integ = NULL;
  for (size_t i = 0; i < nint; i++) ti[i] = (double)i * dti;
  const ds_noise_source *turb = ds_noise_find(&f->base.noise, "turbulence");
  double intensity = turb ? turb->scale * turb->intensity : 0;
  if (intensity > 0) {
    ds_rng r;
    ds_rng_init_named(&r, req->seed, req->run_index, "turbulence");
    double L = turb->length_scale_m > 0 ? turb->length_scale_m : f->turbulence_length;
    ds_gust_generate(&r, intensity, f->velocity, L, dti, nint, gu, gw);
    c.gu = gu, c.gw = gw;
  }
  c.t0 = 0, c.dt = dti, c.n = nint;
  c.flow = (ds_tdt_flow){ rho, f->velocity, a, 0, 0, rolled };
  if ((st = ds_integrator_new(2, 0, &integ, err)) != DS_OK) goto fail;
  if ((st = release(&c, integ, ti, nint, dti, th_on, states, err)) != DS_OK) goto fail;
  c.flow.velocity = 0;
  c.gu = c.gw = NULL;
  if ((st = tare_release(&c, integ, ti, nint, dti, th_off, states, err)) != DS_OK) {
    ds_error_prefix(err, "wind-off tare: ");
    goto fail;
  }
  ds_integrator_free(integ);
  integ = NULL;

  ds_dataset *ds = ds_dataset_new(nout);
  double *t = ds ? ds_dataset_add(ds, "t", "s", err) : NULL;
  double *alpha = t ? ds_dataset_add(ds, "alpha", "rad", err) : NULL;
  double *tare = alpha ? ds_dataset_add(ds, "tare_alpha", "rad", err) : NULL;
  double *qc = tare ? ds_dataset_add(ds, "qbar", "Pa", err) : NULL;
  if (!qc) {
    ds_dataset_free(ds);
    st = ds_fail(err, DS_ENOMEM, "out of memory for the data set");
    goto fail;
  }
  for (size_t k = 0; k < nout; k++) t[k] = (double)k / fsr;
  /* Before release the model is held still, so the filter starts in its
  ** steady state at the release angle: no pre-roll is needed. */
  ds_aa_filter_decimate(&flt, th_on, nint, 0, M, nout, alpha);
  ds_aa_filter_decimate(&flt, th_off, nint, 0, M, nout, tare);
  free(work);
  work = NULL;

  const ds_noise_set *ns = &f->base.noise;
  ds_rng r;
  double enc = ds_noise_magnitude(ns, "encoder", 0);
  if (enc > 0) {
    ds_rng_init_named(&r, req->seed, req->run_index, "encoder");
    for (size_t k = 0; k < nout; k++) alpha[k] += enc * ds_rng_normal(&r);
    ds_rng_init_named(&r, req->seed, req->run_index, "encoder:tare");
    for (size_t k = 0; k < nout; k++) tare[k] += enc * ds_rng_normal(&r);
  }
  double qs = ds_noise_magnitude(ns, "q", qfs), qm = 0;
  ds_rng_init_named(&r, req->seed, req->run_index, "q");
  for (size_t k = 0; k < nout; k++) qc[k] = qbar + (qs > 0 ? qs * ds_rng_normal(&r) : 0);
  /* Tones: a channel whose source is a noise.tone carries it instead of
  ** white noise (noise.h); the wind-off record has its own phase. */
  const ds_noise_source *tone = ds_noise_find(ns, "encoder");
  if (tone && tone->kind == DS_NOISE_TONE) {
    st = ds_noise_tone_corrupt(tone, req->seed, req->run_index, NULL, t, NULL, nout, alpha, err);
    if (st == DS_OK) st = ds_noise_tone_corrupt(tone, req->seed, req->run_index, "encoder:tare", t, NULL, nout, tare, err);
  }
  tone = ds_noise_find(ns, "q");
  if (st == DS_OK && tone && tone->kind == DS_NOISE_TONE)
    st = ds_noise_tone_corrupt(tone, req->seed, req->run_index, NULL, t, NULL, nout, qc, err);
  if (st != DS_OK) {
    ds_error_prefix(err, "tdt_fto: ");
    ds_dataset_free(ds);
    return st;
  }
  for (size_t k = 0; k < nout; k++) qm += qc[k];
  qm /= (double)nout;

  ds_record rec = { ds, DS_OK };
  ds_record_text(&rec, DS_KEY_FACILITY, "tdt_fto");
  ds_record_text(&rec, DS_KEY_AXIS, rolled ? "yaw" : "pitch");
  ds_record_text(&rec, DS_KEY_GAS, f->gas == DS_GAS_R134A ? "r134a" : "air");
  ds_record_number(&rec, DS_KEY_VELOCITY, f->velocity);
  ds_record_number(&rec, DS_KEY_RELEASE_ALPHA, f->release_alpha);
  ds_record_number(&rec, DS_KEY_DURATION, f->duration);
  ds_record_number(&rec, DS_KEY_SAMPLE_RATE, fsr);
  ds_record_number(&rec, DS_KEY_DENSITY, rho);
  ds_record_number(&rec, DS_KEY_SPEED_OF_SOUND, a);
  ds_record_number(&rec, DS_KEY_MACH, f->velocity / a);
  ds_record_number(&rec, DS_KEY_QBAR, qbar);
  ds_record_number(&rec, DS_KEY_QBAR_MEASURED, qm);
  ds_record_number(&rec, DS_KEY_VELOCITY_MEASURED, sqrt(2 * qm / rho));
  ds_record_body(&rec, req->body);   /* in body axes, as the model was given */
  ds_record_number(&rec, DS_KEY_PIVOT, c.geo.pivot_x);
  ds_record_number(&rec, DS_KEY_PIVOT_INERTIA, c.IP);
  ds_record_number(&rec, DS_KEY_FILTER_CUTOFF, flt.nsections ? cutoff : 0);
  ds_record_number(&rec, DS_KEY_SEED, (double)req->seed);
  ds_record_number(&rec, DS_KEY_RUN_INDEX, (double)req->run_index);
  /* The mechanism's truth, so studies can check the tare identification. */
  ds_record_number(&rec, DS_KEY_TRUTH_FRICTION_VISCOUS, f->viscous);
  ds_record_number(&rec, DS_KEY_TRUTH_FRICTION_COULOMB, f->coulomb);
  ds_record_number(&rec, DS_KEY_TRUTH_SPRING, f->spring);
  ds_record_truth(&rec, c.aero);
  if ((st = ds_record_done(&rec, "tdt_fto", err)) != DS_OK) {
    ds_dataset_free(ds);
    return st;
  }
  *out = ds;
  return DS_OK;
fail:
  ds_integrator_free(integ);
  free(work);
  return st;
}

const ds_facility_ops ds_tdt_fto_ops = {
  .name = "tdt_fto",
  .clone = ds_facility_clone_plain,
  .destroy = ds_facility_destroy_plain,
  .run = fto_run,
  .decl = fto_decl,
  .ndecl = sizeof fto_decl / sizeof fto_decl[0],
  .spec_size = sizeof(ds_tdt_fto),
  .doc = "TDT free-to-oscillate: a model released on a pitch bearing decays freely; wind-off tare release",
  .noise_sources = ds_tdt_fto_noise_sources,
  .default_noise = ds_tdt_fto_default_noise,
  .check = fto_check,
  .plausibility = fto_plausibility,
};
