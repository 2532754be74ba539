/*
** tdt_fto.c — the TDT free-to-oscillate facility (tdt_fto.h): spec, fields
** by name, and one run = wind-on release + wind-off tare release, each
** integrated about the pivot, filtered, sampled and corrupted.
*/
#include "tdt_fto.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ds_limits.h"
#include "rng.h"
#include "sensors.h"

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

typedef struct field_def {
  const char *name;
  size_t offset;
  const char *unit;
} field_def;

#define F(name, member, unit) { name, offsetof(ds_tdt_fto, member), unit }
static const field_def fields[] = {
  F("velocity", velocity, "mps"),
  F("release_alpha", release_alpha, "deg"),
  F("duration", duration, "sec"),
  F("sample_rate", sample_rate, "Hz"),
  F("oversample", oversample, ""),
  F("filter_order", filter_order, ""),
  F("filter_cutoff", filter_cutoff, "Hz"),
  F("pressure", pressure, "Pa"),
  F("temperature", temperature, "K"),
  F("density", density, ""),
  F("speed_of_sound", speed_of_sound, "mps"),
  F("pivot", pivot, "meter"),
  F("friction.viscous", viscous, ""),
  F("friction.coulomb", coulomb, ""),
  F("friction.coulomb_rate", coulomb_rate, ""),
  F("spring", spring, ""),
  F("spring_alpha", spring_alpha, "deg"),
  F("stops.low", stop_low, "deg"),
  F("stops.high", stop_high, "deg"),
  F("stops.stiffness", stop_stiffness, ""),
  F("stops.damping", stop_damping, ""),
  F("q_full_scale", q_full_scale, "Pa"),
  F("turbulence_length", turbulence_length, "meter"),
};
#undef F
#define NFIELDS (sizeof fields / sizeof fields[0])
static const char *field_names[NFIELDS + 1];
static const char *field_units[NFIELDS + 1];

static const field_def *find_field(const char *name) {
  for (size_t i = 0; i < NFIELDS; i++)
    if (strcmp(fields[i].name, name) == 0) return &fields[i];
  return NULL;
}

static ds_facility *fto_clone(const ds_facility *f) {
  ds_tdt_fto *c = malloc(sizeof *c);
  if (c) memcpy(c, f, sizeof *c);
  return &c->base;
}

static void fto_destroy(ds_facility *f) { free(f); }

ds_tdt_fto *ds_tdt_fto_new(void) {
  ds_tdt_fto *f = calloc(1, sizeof *f);
  if (!f) return NULL;
  for (size_t i = 0; i < NFIELDS; i++) field_names[i] = fields[i].name, field_units[i] = fields[i].unit;
  f->base.ops = &ds_tdt_fto_ops;
  ds_tdt_fto_default_noise(&f->base.noise);
  f->gas = DS_GAS_AIR;
  f->velocity = 60;
  f->release_alpha = 12 * M_PI / 180;
  f->duration = 6;
  f->sample_rate = 1000;
  /* Internal rate twice the sample rate: room for the anti-alias filter's
  ** roll-off above its fs/4 cut-off, at half the cost of 4×. */
  f->oversample = 2;
  f->filter_order = 4;
  f->filter_cutoff = NAN;
  f->pressure = 101325;
  f->temperature = 293.15;
  f->density = NAN;
  f->speed_of_sound = NAN;
  f->pivot = NAN;
  /* Assumed mechanism (no published values): a ball-bearing pivot. */
  f->viscous = 5e-5;
  f->coulomb = 1e-4;
  f->coulomb_rate = 1e-3;
  f->spring = 0.5;
  f->spring_alpha = 0;
  f->stop_low = -25 * M_PI / 180;
  f->stop_high = 25 * M_PI / 180;
  f->stop_stiffness = 200;
  f->stop_damping = 0.05;
  f->q_full_scale = NAN;
  f->turbulence_length = 0.5;
  return f;
}

ds_status ds_tdt_fto_check(const ds_tdt_fto *f, ds_error *err) {
  if (!(f->velocity >= 0)) return ds_fail(err, DS_EINVAL, "field 'velocity' must not be negative (got %g m/s)", f->velocity);
  if (!(f->duration > 0)) return ds_fail(err, DS_EINVAL, "field 'duration' must be positive (got %g s)", f->duration);
  if (!(f->sample_rate > 0)) return ds_fail(err, DS_EINVAL, "field 'sample_rate' must be positive (got %g Hz)", f->sample_rate);
  if (!(f->oversample >= 1 && f->oversample <= 64 && f->oversample == floor(f->oversample)))
    return ds_fail(err, DS_EINVAL, "field 'oversample' must be an integer 1..64 (got %g)", f->oversample);
  int order = (int)f->filter_order;
  if (!(f->filter_order == order && order >= 0 && order <= 8 && order % 2 == 0))
    return ds_fail(err, DS_EINVAL, "field 'filter_order' must be 0 (off), 2, 4, 6 or 8 (got %g)", f->filter_order);
  if (!isnan(f->filter_cutoff) && !(f->filter_cutoff > 0 && f->filter_cutoff < 0.5 * f->sample_rate * f->oversample))
    return ds_fail(err, DS_EINVAL, "field 'filter_cutoff' must lie below half the internal rate (got %g Hz)", f->filter_cutoff);
  if (!(f->viscous >= 0)) return ds_fail(err, DS_EINVAL, "field 'friction.viscous' must not be negative (got %g N m s/rad)", f->viscous);
  if (!(f->coulomb >= 0)) return ds_fail(err, DS_EINVAL, "field 'friction.coulomb' must not be negative (got %g N m)", f->coulomb);
  if (!(f->coulomb_rate > 0)) return ds_fail(err, DS_EINVAL, "field 'friction.coulomb_rate' must be positive (got %g rad/s)", f->coulomb_rate);
  if (!(f->spring >= 0)) return ds_fail(err, DS_EINVAL, "field 'spring' must not be negative (got %g N m/rad)", f->spring);
  if (!(f->stop_low < f->stop_high)) return ds_fail(err, DS_EINVAL, "field 'stops': low (%g deg) must be below high (%g deg)",
                                                    f->stop_low * 180 / M_PI, f->stop_high * 180 / M_PI);
  if (!(f->release_alpha > f->stop_low && f->release_alpha < f->stop_high))
    return ds_fail(err, DS_EINVAL, "field 'release_alpha' (%g deg) must lie between the stops", f->release_alpha * 180 / M_PI);
  if (!(f->stop_stiffness > 0) || !(f->stop_damping >= 0))
    return ds_fail(err, DS_EINVAL, "field 'stops': stiffness must be positive and damping not negative");
  if (!(f->turbulence_length > 0)) return ds_fail(err, DS_EINVAL, "field 'turbulence_length' must be positive (got %g m)", f->turbulence_length);
  return ds_facility_check_noise_names(&f->base.noise, ds_tdt_fto_noise_sources, "tdt_fto", err);
}

static ds_status fto_set(ds_facility *fac, const char *field, double value, ds_error *err) {
  ds_tdt_fto *f = (ds_tdt_fto *)fac;
  ds_status st = ds_facility_noise_set(&f->base.noise, field, value, err);
  if (st != DS_ENOTFOUND || strncmp(field, "noise.", 6) == 0) return st;
  const field_def *d = find_field(field);
  if (!d) return ds_fail(err, DS_ENOTFOUND, "tdt_fto has no field '%s'", field);
  ds_tdt_fto tmp = *f;
  *(double *)((char *)&tmp + d->offset) = value;
  if ((st = ds_tdt_fto_check(&tmp, err)) != DS_OK) return st;
  *f = tmp;
  return DS_OK;
}

static ds_status fto_get(const ds_facility *fac, const char *field, double *value, ds_error *err) {
  const ds_tdt_fto *f = (const ds_tdt_fto *)fac;
  ds_status st = ds_facility_noise_get(&f->base.noise, field, value, err);
  if (st != DS_ENOTFOUND || strncmp(field, "noise.", 6) == 0) return st;
  const field_def *d = find_field(field);
  if (!d) return ds_fail(err, DS_ENOTFOUND, "tdt_fto has no field '%s'", field);
  *value = *(const double *)((const char *)f + d->offset);
  return DS_OK;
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

/* Integrates one release on the internal grid (ti[0] = 0 = release). */
static ds_status release(fto_ctx *c, const double *ti, size_t nint, double *theta, ds_error *err) {
  double y0[2] = { c->f->release_alpha, 0 };
  double *ys = malloc(2 * nint * sizeof *ys);
  if (!ys) return ds_fail(err, DS_ENOMEM, "out of memory");
  /* Contact with a stop: period 2π √(I/k_c); resolve it with ≥ 20 steps. */
  double tc = 2 * M_PI * sqrt(c->IP / c->f->stop_stiffness);
  ds_tdt_ode_opts o = { 1, 1e-9, 1e-11, tc / 20 };
  ds_status st = ds_tdt_ode_solve(fto_rhs, c, &c->err, 2, y0, ti[0], ti, nint, &o, ys, err);
  if (st == DS_OK)
    for (size_t i = 0; i < nint; i++) theta[i] = ys[2 * i];
  free(ys);
  return st;
}

/* Every source is read by its channel in the way its kind says: a kind the
** channel cannot take would otherwise be silently ignored. */
static ds_status check_noise_kinds(const ds_noise_set *ns, ds_error *err) {
  const unsigned white_or_tone = DS_NOISE_KIND(DS_NOISE_WHITE) | DS_NOISE_KIND(DS_NOISE_TONE);
  static const char *const channels[] = { "q", "encoder" };
  ds_status st = DS_OK;
  for (int c = 0; c < 2 && st == DS_OK; c++) {
    st = ds_noise_check_kind(ns, channels[c], white_or_tone, "tdt_fto", err);
    const ds_noise_source *src = ds_noise_find(ns, channels[c]);
    if (st == DS_OK && src && src->kind == DS_NOISE_TONE && (st = ds_noise_tone_check(src, 0, err)) != DS_OK)
      ds_error_prefix(err, "tdt_fto: ");
  }
  if (st == DS_OK) st = ds_noise_check_kind(ns, "turbulence", DS_NOISE_KIND(DS_NOISE_DRYDEN), "tdt_fto", err);
  return st;
}

static ds_status fto_run(const ds_facility *fac, const ds_run_request *req, ds_dataset **out, ds_error *err) {
  const ds_tdt_fto *f = (const ds_tdt_fto *)fac;
  *out = NULL;
  ds_status st = ds_tdt_fto_check(f, err);
  if (st != DS_OK) return st;
  /* before anything is allocated: the internal grid holds 5 signals (work below) */
  if ((st = ds_check_sample_budget(f->duration * f->sample_rate * f->oversample + 1, 5, "tdt_fto run", err))) return st;
  if (!req->body) return ds_fail(err, DS_EINVAL, "a run needs a body");
  if (!req->aero) return ds_fail(err, DS_EINVAL, "a run needs the truth aerodynamics (aero)");
  if ((st = ds_body_check(req->body, err)) != DS_OK) return st;
  if (!(f->velocity > 0)) return ds_fail(err, DS_EINVAL, "field 'velocity' must be positive for a wind-on run (got %g m/s)", f->velocity);
  if ((st = check_noise_kinds(&f->base.noise, err)) != DS_OK) return st;

  fto_ctx c;
  memset(&c, 0, sizeof c);
  c.f = f, c.b = req->body, c.aero = req->aero;
  ds_air gas;
  if ((st = ds_air_tunnel(&gas, f->gas, f->temperature, f->pressure, NAN, err)) != DS_OK) {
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

  double *work = malloc(5 * nint * sizeof *work);
  if (!work) return ds_fail(err, DS_ENOMEM, "out of memory for %zu internal samples", nint);
  double *ti = work, *gu = work + nint, *gw = work + 2 * nint, *th_on = work + 3 * nint, *th_off = work + 4 * nint;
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
  c.flow = (ds_tdt_flow){ rho, f->velocity, a, 0, 0 };
  if ((st = release(&c, ti, nint, th_on, err)) != DS_OK) goto fail;
  c.flow.velocity = 0;
  c.gu = c.gw = NULL;
  if ((st = release(&c, ti, nint, th_off, err)) != DS_OK) {
    ds_error_prefix(err, "wind-off tare: ");
    goto fail;
  }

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

  ds_dataset_set_text(ds, "facility", "tdt_fto");
  ds_dataset_set_text(ds, "gas", f->gas == DS_GAS_R134A ? "r134a" : "air");
  ds_dataset_set_number(ds, "velocity", f->velocity);
  ds_dataset_set_number(ds, "release_alpha", f->release_alpha);
  ds_dataset_set_number(ds, "duration", f->duration);
  ds_dataset_set_number(ds, "sample_rate", fsr);
  ds_dataset_set_number(ds, "density", rho);
  ds_dataset_set_number(ds, "speed_of_sound", a);
  ds_dataset_set_number(ds, "mach", f->velocity / a);
  ds_dataset_set_number(ds, "qbar", qbar);
  ds_dataset_set_number(ds, "qbar_measured", qm);
  ds_dataset_set_number(ds, "velocity_measured", sqrt(2 * qm / rho));
  ds_dataset_set_number(ds, "reference_length", c.b->diameter_m);
  ds_dataset_set_number(ds, "reference_area", c.b->area_m2);
  ds_dataset_set_number(ds, "mass", c.b->mass_kg);
  ds_dataset_set_number(ds, "Iyy", c.b->inertia[1][1]);
  ds_dataset_set_number(ds, "cg_x", c.b->cg_m[0]);
  ds_dataset_set_number(ds, "cg_y", c.b->cg_m[1]);
  ds_dataset_set_number(ds, "cg_z", c.b->cg_m[2]);
  ds_dataset_set_number(ds, "pivot", c.geo.pivot_x);
  ds_dataset_set_number(ds, "pivot_inertia", c.IP);
  ds_dataset_set_number(ds, "filter_cutoff", flt.nsections ? cutoff : 0);
  ds_dataset_set_number(ds, "seed", (double)req->seed);
  ds_dataset_set_number(ds, "run_index", (double)req->run_index);
  /* The mechanism's truth, so studies can check the tare identification. */
  ds_dataset_set_number(ds, "truth.friction.viscous", f->viscous);
  ds_dataset_set_number(ds, "truth.friction.coulomb", f->coulomb);
  ds_dataset_set_number(ds, "truth.spring", f->spring);
  size_t np = ds_aero_param_count(c.aero);
  for (size_t i = 0; i < np; i++) {
    const char *name = ds_aero_param_name(c.aero, i);
    double v;
    char key[DS_NAME_MAX];
    if (ds_aero_get(c.aero, name, &v)) {
      snprintf(key, sizeof key, "truth.%s", name);
      ds_dataset_set_number(ds, key, v);
    }
  }
  *out = ds;
  return DS_OK;
fail:
  free(work);
  return st;
}

const ds_facility_ops ds_tdt_fto_ops = {
  .name = "tdt_fto",
  .fields = field_names,
  .clone = fto_clone,
  .destroy = fto_destroy,
  .set = fto_set,
  .get = fto_get,
  .run = fto_run,
  .field_units = field_units,
};
