/*
** free_flight.c — the plain-C free flight (free_flight.h): composes the
** rigid body with gravity and aerodynamic providers and optional Dryden
** wind, integrates, and turns the state samples into data-set channels:
** at once, or (spec.lazy) pending, computed from the kept states when first
** read (flight_fill), by the same code and so to the same bits.
*/
#include "free_flight.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "angles.h"
#include "dop853.h"
#include "ds_limits.h"
#include "quaternion.h"
#include "record_keys.h"
#include "rigid_body.h"

void ds_free_flight_defaults(ds_free_flight_spec *s) {
  memset(s, 0, sizeof *s);
  ds_air_tunnel(&s->air, DS_GAS_AIR, 288.15, 101325.0, NAN, NULL);
  s->gravity_m_s2 = 9.80665;
  s->duration_s = 10;
  s->sample_rate_hz = 1000;
  ds_ode_options_default(&s->ode);
}

ds_status ds_free_flight_integrator(ds_integrator **it, ds_error *err) {
  return ds_integrator_new(DS_RB_NSTATE, 1, it, err);
}

/* The channels in data-set order (ds_free_flight_channel_names below). */
enum { CH_T, CH_X, CH_U = 4, CH_PHI = 7, CH_P = 10, CH_ALPHA = 13, CH_BETA, CH_V, CH_QBAR, CH_AT, CH_PHIA, CH_MACH,
       CH_ADOT, CH_BDOT, CH_FX, CH_MX = 25, CH_CX = 28, CH_UG = 34, CH_COUNT = 37 };

typedef struct flight {
  ds_rigid_body rb;
  ds_rb_gravity gravity;
  ds_rb_aero aero;
  ds_turbulence turb;
  const ds_free_flight_spec *spec;
  ds_error err;
  double *states;            /* nsamples x DS_RB_NSTATE, the integrator's output */
  ds_dop853_deferred rec;    /* lazy DOP853 runs: the samples inside steps, not yet in states (rec.used > 0) */
  size_t nsamples;
  double dt;
  int aero_index;            /* the aerodynamic provider's index, or -1 */
  int nch;                   /* channels the run can write (CH_UG, or CH_COUNT with turbulence) */
  /* A flight whose channels are pending (spec.lazy): what it needs after
  ** ds_free_flight_run has returned, copied, since the caller's spec, body
  ** and model may be gone by the time a channel is read. */
  ds_free_flight_spec spec_copy;
  ds_body body_copy;
  ds_aero *aero_copy;
  size_t channel_index[CH_COUNT];   /* each channel's index in the data set, as the run added them */
} flight;

static void flight_free(void *ctx) {
  flight *f = ctx;
  if (!f) return;
  ds_turbulence_free(&f->turb);
  free(f->states);
  free(f->rec.buf);
  ds_aero_free(f->aero_copy);
  free(f);
}

/* The air: the constant wind plus the gusts when turbulence is on. */
static void flight_wind(void *ctx, double t, const double pos_m[3], double wind[3], double wind_rate[3]) {
  const flight *f = ctx;
  if (f->spec->turbulence) {
    ds_turbulence_wind((void *)&f->turb, t, pos_m, wind, wind_rate);
  } else {
    for (int i = 0; i < 3; i++) wind[i] = wind_rate[i] = 0;
  }
  for (int i = 0; i < 3; i++) wind[i] += f->spec->wind_m_s[i];
}

/* Unit vector of gravity in the earth frame (+z when none is given). */
static void gravity_unit(const ds_free_flight_spec *s, double g[3]) {
  double n = sqrt(s->gravity_direction[0] * s->gravity_direction[0] + s->gravity_direction[1] * s->gravity_direction[1] +
                  s->gravity_direction[2] * s->gravity_direction[2]);
  if (n == 0) {
    g[0] = g[1] = 0;
    g[2] = 1;
    return;
  }
  for (int i = 0; i < 3; i++) g[i] = s->gravity_direction[i] / n;
}

static int flight_rhs(double t, const double *y, double *ydot, void *ctx) {
  flight *f = ctx;
  return ds_rb_derivatives(&f->rb, t, y, ydot, NULL, &f->err) == DS_OK ? 0 : -1;
}

/* Distance outside the test volume's faces: the smallest margin to any face
** (positive inside), so its sign changes when the CG leaves the box. */
static int flight_roots(double t, const double *y, double *g, void *ctx) {
  const flight *f = ctx;
  const ds_free_flight_spec *s = f->spec;
  if (!s->has_volume) {
    g[0] = 1;
    return 0;
  }
  double m = INFINITY;
  for (int i = 0; i < 3; i++) {
    m = fmin(m, y[i] - s->volume_min_m[i]);
    m = fmin(m, s->volume_max_m[i] - y[i]);
  }
  g[0] = m;
  return 0;
}

const char *const ds_free_flight_channel_names[] = {
  "t", "x", "y", "z", "u", "v", "w", "phi", "theta", "psi", "p", "q", "r", "alpha", "beta", "V", "qbar",
  "alpha_total", "phi_aero", "mach", "alpha_dot", "beta_dot", "X", "Y", "Z", "L", "M", "N",
  "CX", "CY", "CZ", "Cl", "Cm", "Cn", "ug", "vg", "wg", NULL,
};
#define channel_names ds_free_flight_channel_names
static const char *const channel_units[] = {
  "s", "m", "m", "m", "m/s", "m/s", "m/s", "rad", "rad", "rad", "rad/s", "rad/s", "rad/s", "rad", "rad", "m/s", "Pa",
  "rad", "rad", "", "rad/s", "rad/s", "N", "N", "N", "N m", "N m", "N m",
  "", "", "", "", "", "", "m/s", "m/s", "m/s",
};

uint64_t ds_free_flight_channel_bit(const char *name) {
  for (int c = 0; c < CH_COUNT; c++)
    if (strcmp(name, channel_names[c]) == 0) return (uint64_t)1 << c;
  return 0;
}

#define BITS(first, count) ((((uint64_t)1 << (count)) - 1) << (first))
/* Channels that need the equations of motion evaluated at the sample (the
** kinematics through the air, the loads), and those that need the gas
** state as well; the Euler angles need only the quaternion. */
static const uint64_t NEED_EVAL = BITS(CH_ALPHA, CH_UG + 3 - CH_ALPHA);
static const uint64_t NEED_AIR = BITS(CH_QBAR, 1) | BITS(CH_MACH, 1) | BITS(CH_CX, 6);
static const uint64_t NEED_EULER = BITS(CH_PHI, 3);
static const uint64_t NEED_STATES = BITS(CH_X, 6) | BITS(CH_P, 3);

static ds_status check_spec(const ds_free_flight_spec *s, ds_error *err) {
  if (!s->body) return ds_fail(err, DS_EINVAL, "free flight needs a body");
  ds_status st = ds_body_check(s->body, err);
  if (st != DS_OK) return st;
  if (!(s->duration_s > 0) || !isfinite(s->duration_s))
    return ds_fail(err, DS_EINVAL, "duration must be positive (got %g s)", s->duration_s);
  if (!(s->sample_rate_hz > 0) || !isfinite(s->sample_rate_hz))
    return ds_fail(err, DS_EINVAL, "sample_rate must be positive (got %g Hz)", s->sample_rate_hz);
  for (int i = 0; i < 3; i++)
    if (!isfinite(s->position_m[i]) || !isfinite(s->velocity_m_s[i]) || !isfinite(s->euler_rad[i]) ||
        !isfinite(s->rates_rad_s[i]))
      return ds_fail(err, DS_EINVAL, "the initial state must be finite");
  for (int i = 0; i < 3; i++)
    if (!isfinite(s->gravity_direction[i]) || !isfinite(s->wind_m_s[i]))
      return ds_fail(err, DS_EINVAL, "gravity_direction and wind must be finite");
  return DS_OK;
}

/* The states of every sample: those a deferred run kept as its steps'
** interpolants evaluated now (dop853.h; the same values as at once). */
static void complete_states(flight *f) {
  if (!f->rec.used) return;
  ds_dop853_deferred_eval(&f->rec, f->states, -1);
  f->rec.used = 0;
}

/* The sample times: t = k dt (every writer of the t channel uses this). */
static void write_times(const flight *f, double *t) {
  for (size_t k = 0; k < f->nsamples; k++) t[k] = (double)k * f->dt;
}

/* The channels other than t of every sample into ch[] (CH_COUNT entries,
** NULL for a channel not asked for): only those with storage and only the
** work they need (need_states: the state channels; need_eval: the
** equations of motion at the sample; need_air: the gas; need_euler: the
** Euler angles). `full` (a compile-time constant where it is inlined, as
** are the needs): channels known to have storage, written without a test
** per channel and sample. The arithmetic is the same either way, so a
** channel has the same values whichever others are asked for, and
** whenever (pending channels). */
static inline __attribute__((always_inline)) ds_status write_samples(flight *f, double *const *ch, const uint64_t full,
                                                                    const int turbulence, const int need_states,
                                                                    const int need_eval, const int need_air,
                                                                    const int need_euler, ds_error *err) {
  const ds_free_flight_spec *s = f->spec;
  const size_t n = f->nsamples;
#define HAS(c) ((full >> (c) & 1) || ch[c])
#define PUT(c, k, v)            \
  do {                          \
    if (HAS(c)) ch[c][k] = (v); \
  } while (0)
  ds_rb_sample ev;
  const double S = s->body->area_m2, cbar = s->body->diameter_m;
  assert(ds_rb_sample_applies(&f->rb));   /* gravity and the aerodynamics only */
  double rho = f->aero.air.density_kg_m3, sound = f->aero.air.speed_of_sound_m_s;
  ds_status st;
  for (size_t k = 0; k < n; k++) {
    const double *y = f->states + k * DS_RB_NSTATE;
    double t = (double)k * f->dt;
    if (need_states)
      for (int i = 0; i < 3; i++) {
        PUT(CH_X + i, k, y[DS_RB_POS + i]);
        PUT(CH_U + i, k, y[DS_RB_VEL + i]);
        PUT(CH_P + i, k, y[DS_RB_RATE + i]);
      }
    if (need_euler) {
      double e[3];
      ds_quat_to_euler321(y + DS_RB_QUAT, &e[0], &e[1], &e[2]);
      for (int i = 0; i < 3; i++) PUT(CH_PHI + i, k, e[i]);
    }
    if (!need_eval) continue;
    /* kinematics and loads only (ds_rb_derivatives' numbers, rigid_body.h):
    ** the state derivatives are the integrator's business */
    if ((st = ds_rb_sample_eval(&f->rb, t, y, &ev, err)) != DS_OK) return st;
    const ds_rb_sample *kin = &ev;
    for (int i = 0; i < 3; i++) {
      PUT(CH_FX + i, k, ev.force[i]);
      PUT(CH_MX + i, k, ev.moment[i]);
    }
    const double V = kin->airspeed;
    PUT(CH_ALPHA, k, kin->alpha);
    PUT(CH_BETA, k, kin->beta);
    PUT(CH_V, k, V);
    PUT(CH_ADOT, k, kin->alpha_dot);
    PUT(CH_BDOT, k, kin->beta_dot);
    const double *va = kin->v_air_body;
    if (HAS(CH_AT)) ch[CH_AT][k] = ds_atan2(sqrt(va[1] * va[1] + va[2] * va[2]), va[0]);
    if (HAS(CH_PHIA)) ch[CH_PHIA][k] = ds_atan2(va[1], va[2]);
    if (turbulence)
      for (int i = 0; i < 3; i++) PUT(CH_UG + i, k, kin->wind_earth[i]);
    if (!need_air) continue;
    if (ev.has_aero) {
      /* the aerodynamic provider has just evaluated the gas at this sample */
      rho = ev.density_kg_m3, sound = ev.speed_of_sound_m_s;
    } else if (s->use_atmosphere &&
               (st = ds_air_standard_flow(f->aero.altitude0_m - y[DS_RB_POS + 2], &rho, &sound, err)) != DS_OK) {
      return st;
    }
    const double qbar = 0.5 * rho * V * V;
    PUT(CH_QBAR, k, qbar);
    PUT(CH_MACH, k, V / sound);
    if (ev.has_aero) {
      /* The aerodynamic provider's loads (α̇, β̇ terms included) over q̄S and
      ** q̄Sc̄: the coefficients the model produced, without evaluating it again. */
      double iqS = 1 / (qbar * S), iqSc = iqS / cbar;
      for (int i = 0; i < 3; i++) {
        PUT(CH_CX + i, k, ev.aero_force[i] * iqS);
        PUT(CH_CX + 3 + i, k, ev.aero_moment[i] * iqSc);
      }
    } else {
      for (int i = 0; i < 6; i++) PUT(CH_CX + i, k, 0);
    }
  }
#undef PUT
#undef HAS
  return DS_OK;
}

#define EVERY(turbulence) BITS(1, (turbulence) ? CH_COUNT - 1 : CH_UG - 1)
static ds_status write_samples_all(flight *f, double *const *ch, ds_error *err) {
  return write_samples(f, ch, EVERY(0), 0, 1, 1, 1, 1, err);
}
static ds_status write_samples_all_turb(flight *f, double *const *ch, ds_error *err) {
  return write_samples(f, ch, EVERY(1), 1, 1, 1, 1, 1, err);
}
/* the channels of the equations of motion at the sample, all of them */
static ds_status write_samples_eval(flight *f, double *const *ch, ds_error *err) {
  return write_samples(f, ch, NEED_EVAL & EVERY(0), 0, 0, 1, 1, 0, err);
}
static ds_status write_samples_eval_turb(flight *f, double *const *ch, ds_error *err) {
  return write_samples(f, ch, NEED_EVAL & EVERY(1), 1, 0, 1, 1, 0, err);
}
static ds_status write_samples_some(flight *f, double *const *ch, int need_states, int need_eval, int need_air,
                                    int need_euler, ds_error *err) {
  return write_samples(f, ch, 0, f->spec->turbulence, need_states, need_eval, need_air, need_euler, err);
}

/* The channels of mask `want` (bits of the channel enum, t excluded) into
** ch[]: a whole group (all, the equations of motion's, the Euler angles, a
** state) by its own loop without a test per channel, else only the work
** those channels need. */
static ds_status write_channels(flight *f, double *const *ch, uint64_t want, ds_error *err) {
  const int turb = f->spec->turbulence;
  const uint64_t every = EVERY(turb);
  assert(!(want & ~every));
  if (want == every) return turb ? write_samples_all_turb(f, ch, err) : write_samples_all(f, ch, err);
  if (want == (NEED_EVAL & every)) return turb ? write_samples_eval_turb(f, ch, err) : write_samples_eval(f, ch, err);
  if (want == NEED_EULER) {
    const double *q = f->states + DS_RB_QUAT;
    double *phi = ch[CH_PHI], *theta = ch[CH_PHI + 1], *psi = ch[CH_PHI + 2];
    for (size_t k = 0, n = f->nsamples; k < n; k++)
      ds_quat_to_euler321(q + k * DS_RB_NSTATE, &phi[k], &theta[k], &psi[k]);
    return DS_OK;
  }
  if ((want & (want - 1)) == 0 && (want & NEED_STATES)) {
    /* one state: a column of the states */
    int c = __builtin_ctzll(want), j = c < CH_PHI ? c - CH_X : DS_RB_RATE + c - CH_P;
    const double *restrict from = f->states + j;
    double *restrict to = ch[c];
    for (size_t k = 0, n = f->nsamples; k < n; k++) to[k] = from[k * DS_RB_NSTATE];
    return DS_OK;
  }
  const int need_states = (want & NEED_STATES) != 0, need_eval = (want & NEED_EVAL) != 0;
  const int need_air = (want & NEED_AIR) != 0, need_euler = (want & NEED_EULER) != 0;
  return write_samples_some(f, ch, need_states, need_eval, need_air, need_euler, err);
}

/* Channel id (the enum) of a name, or -1. */
static int channel_id(const char *name) {
  for (int c = 0; c < CH_COUNT; c++)
    if (strcmp(name, channel_names[c]) == 0) return c;
  return -1;
}

/* Filler of a flight's pending channels (dataset.h): a state channel
** alone; an Euler angle with the other two (one quaternion conversion);
** any channel of the equations of motion at the sample (air data, loads,
** coefficients, gusts) with all of them, since that evaluation is most of
** their cost and the rest is arithmetic on it. Only channels still pending
** are written (one the script replaced with ds:add stays as it is). */
static ds_status flight_fill(ds_dataset *ds, void *ctx, size_t channel, ds_error *err) {
  flight *f = ctx;
  size_t *index = f->channel_index;
  uint64_t pending = 0;
  for (int c = 1; c < f->nch; c++) {
    /* where the run put it, unless the data set's channels have moved since */
    size_t i = index[c];
    if (i >= ds->nchannels || strcmp(ds->channels[i].name, channel_names[c]) != 0) {
      for (i = 0; i < ds->nchannels && strcmp(ds->channels[i].name, channel_names[c]) != 0; i++) continue;
      index[c] = i;
    }
    if (i < ds->nchannels && !ds->channels[i].values) pending |= (uint64_t)1 << c;
  }
  uint64_t want = pending;
  if (channel != DS_DATASET_ALL_PENDING) {
    int c = channel_id(ds->channels[channel].name);
    assert(c > 0 && (pending >> c & 1));
    uint64_t bit = (uint64_t)1 << c;
    want = bit & NEED_EULER ? NEED_EULER & pending : bit & NEED_EVAL ? NEED_EVAL & pending : bit;
  }
  complete_states(f);
  double *ch[CH_COUNT] = { NULL };
  ds_status st = DS_OK;
  for (int c = 1; c < f->nch; c++) {
    if (!(want >> c & 1)) continue;
    if (!(ch[c] = malloc(f->nsamples * sizeof *ch[c]))) {
      st = ds_fail(err, DS_ENOMEM, "out of memory for channel '%s' (%zu samples)", channel_names[c], f->nsamples);
      goto done;
    }
  }
  if ((st = write_channels(f, ch, want, err)) != DS_OK) {
    ds_error_prefix(err, "sim.free_flight: ");
    goto done;
  }
  /* complete: the storage becomes the channels' */
  for (int c = 1; c < f->nch; c++)
    if (ch[c]) ds->channels[index[c]].values = ch[c], ch[c] = NULL;
done:
  for (int c = 1; c < f->nch; c++) free(ch[c]);
  return st;
}

/* Can every sample's channels be computed? The integrator has evaluated
** the model only at its stages, so a sample could still fail where the
** model has a range: an aerodynamic table without extrapolation, the
** standard atmosphere's altitudes, α̇/β̇ force terms (their 2×2 solution
** may be singular). Such flights are written at once, as before, so that
** an error comes from sim.free_flight itself, never from a later read. */
static int channels_cannot_fail(const flight *f) {
  const ds_aero *a = f->spec->aero;
  if (a) {
    double v;
    if (ds_aero_kind_of(a) == DS_AERO_TABLE && !ds_aero_table_extrapolates(a)) return 0;
    if ((ds_aero_get(a, "CNadot", &v) && v != 0) || (ds_aero_get(a, "CYbdot", &v) && v != 0)) return 0;
  }
  if (f->spec->use_atmosphere) {
    double zmin, zmax, rho, sound;
    /* A deferred run: bounds of the heights from its steps' interpolants
    ** decide without evaluating them, unless they come near a limit; then
    ** the heights themselves. */
    if (f->rec.used) {
      ds_dop853_deferred_range(&f->rec, f->states, f->nsamples, DS_RB_POS + 2, &zmin, &zmax);
      if (isfinite(zmin) && isfinite(zmax) &&
          ds_air_standard_flow(f->aero.altitude0_m - zmin, &rho, &sound, NULL) == DS_OK &&
          ds_air_standard_flow(f->aero.altitude0_m - zmax, &rho, &sound, NULL) == DS_OK)
        return 1;   /* (the last check) */
      ds_dop853_deferred_eval(&f->rec, f->states, DS_RB_POS + 2);
    }
    zmin = INFINITY, zmax = -INFINITY;
    for (size_t k = 0; k < f->nsamples; k++) {
      double z = f->states[k * DS_RB_NSTATE + DS_RB_POS + 2];
      if (!isfinite(z)) return 0;
      if (z < zmin) zmin = z;   /* (comparisons: fmin/fmax are calls here) */
      if (z > zmax) zmax = z;
    }
    /* the atmosphere's range is an interval of altitude: its two ends decide */
    if (ds_air_standard_flow(f->aero.altitude0_m - zmin, &rho, &sound, NULL) != DS_OK ||
        ds_air_standard_flow(f->aero.altitude0_m - zmax, &rho, &sound, NULL) != DS_OK)
      return 0;
  }
  return 1;
}

ds_status ds_free_flight_run(const ds_free_flight_spec *s, ds_integrator *it_in, ds_dataset **out, ds_error *err) {
  *out = NULL;
  ds_status st = check_spec(s, err);
  if (st != DS_OK) return st;
  /* the states, then the output's 25 channels (ds_free_flight_run below) */
  if ((st = ds_check_sample_budget(s->duration_s * s->sample_rate_hz + 1, DS_RB_NSTATE + 25, "sim.free_flight", err)))
    return st;
  flight *f = calloc(1, sizeof *f);
  if (!f) return ds_fail(err, DS_ENOMEM, "out of memory");
  f->spec = s;
  ds_integrator *it = it_in;
  ds_dataset *ds = NULL;
  int f_in_ds = 0;
  size_t ns = (size_t)floor(s->duration_s * s->sample_rate_hz + 1e-9) + 1;
  double dt = 1.0 / s->sample_rate_hz;
  f->dt = dt;

  if ((st = ds_rb_init(&f->rb, s->body, err)) != DS_OK) goto done;
  double gdir[3];
  gravity_unit(s, gdir);
  if (s->gravity_m_s2 != 0) {
    for (int i = 0; i < 3; i++) f->gravity.g_earth[i] = s->gravity_m_s2 * gdir[i];
    if ((st = ds_rb_add_provider(&f->rb, "gravity", ds_rb_gravity_provider, &f->gravity, err)) != DS_OK) goto done;
  }
  f->aero.aero = s->aero;
  f->aero.air = s->air;
  f->aero.use_atmosphere = s->use_atmosphere;
  f->aero.altitude0_m = s->altitude_m;
  if (s->use_atmosphere) {
    double z0 = s->position_m[2];
    if ((st = ds_air_standard(&f->aero.air, s->altitude_m - z0, err)) != DS_OK) goto done;
  }
  f->aero_index = -1;
  if (s->aero) {
    f->aero_index = (int)f->rb.nproviders;
    if ((st = ds_rb_add_provider(&f->rb, "aero", ds_rb_aero_provider, &f->aero, err)) != DS_OK) goto done;
  }

  double y0[DS_RB_NSTATE];
  ds_rb_state_init(y0, s->position_m, s->velocity_m_s, s->euler_rad[0], s->euler_rad[1], s->euler_rad[2],
                   s->rates_rad_s);
  if (s->turbulence) {
    /* Gust axes: u along the initial flight direction through the air
    ** (earth frame), w towards gravity as nearly as possible, v completing
    ** the triad. */
    double c[3][3], ve[3], ax[3][3];
    ds_quat_to_dcm(y0 + DS_RB_QUAT, c);
    /* air-relative: the body's earth velocity less the constant wind */
    for (int i = 0; i < 3; i++)
      ve[i] = c[i][0] * s->velocity_m_s[0] + c[i][1] * s->velocity_m_s[1] + c[i][2] * s->velocity_m_s[2] - s->wind_m_s[i];
    double V0 = sqrt(ve[0] * ve[0] + ve[1] * ve[1] + ve[2] * ve[2]);
    ds_dryden_spec dry = s->dryden;
    if (!(dry.airspeed_m_s > 0)) dry.airspeed_m_s = V0;
    if (!(V0 > 0)) {
      st = ds_fail(err, DS_EINVAL, "turbulence needs a moving body (initial airspeed is 0)");
      goto done;
    }
    for (int i = 0; i < 3; i++) ax[0][i] = ve[i] / V0;
    /* near-vertical flight: w along the next earth axis after gravity's */
    double zref[3] = { gdir[0], gdir[1], gdir[2] };
    if (fabs(ax[0][0] * gdir[0] + ax[0][1] * gdir[1] + ax[0][2] * gdir[2]) > 0.9)
      zref[0] = gdir[2], zref[1] = gdir[0], zref[2] = gdir[1];
    double d = zref[0] * ax[0][0] + zref[1] * ax[0][1] + zref[2] * ax[0][2], n = 0;
    for (int i = 0; i < 3; i++) ax[2][i] = zref[i] - d * ax[0][i], n += ax[2][i] * ax[2][i];
    for (int i = 0; i < 3; i++) ax[2][i] /= sqrt(n);
    ax[1][0] = ax[2][1] * ax[0][2] - ax[2][2] * ax[0][1];
    ax[1][1] = ax[2][2] * ax[0][0] - ax[2][0] * ax[0][2];
    ax[1][2] = ax[2][0] * ax[0][1] - ax[2][1] * ax[0][0];
    ds_rng rng;
    ds_rng_init_named(&rng, s->seed, s->run_index, "turbulence");
    /* Grid: the sample interval, refined to resolve the shortest time scale
    ** L/V (10 points per τ); independent of the integrator's steps. */
    double sig[3], L[3];
    if ((st = ds_dryden_resolve(&dry, sig, L, err)) != DS_OK) goto done;
    double tau = fmin(L[0], fmin(L[1], L[2])) / dry.airspeed_m_s, h = fmin(dt, tau / 10);
    if ((st = ds_turbulence_generate(&f->turb, &dry, s->duration_s, h, (const double(*)[3])ax, &rng, err)) != DS_OK)
      goto done;
  }
  if (s->turbulence || s->wind_m_s[0] != 0 || s->wind_m_s[1] != 0 || s->wind_m_s[2] != 0) {
    f->rb.wind = flight_wind;
    f->rb.wind_ctx = f;
  }

  /* A lazy DOP853 run keeps its steps' interpolants instead of the samples
  ** inside them (dop853.h, deferred), evaluated when a channel is first
  ** read: the run itself then costs little more than the integration.
  ** Options ds_integrate would refuse go to it for its message. */
  const ds_ode_options *o = &s->ode;
  const int defer = s->lazy && o->method == DS_ODE_DOP853 && ns >= 2 && o->rtol > 0 && (o->atol > 0 || o->atol_vec) &&
                    o->fixed_step >= 0 && isfinite(o->fixed_step);
  if (!it && !defer) {
    if ((st = ds_free_flight_integrator(&it, err)) != DS_OK) goto done;
  }
  f->states = malloc(ns * DS_RB_NSTATE * sizeof *f->states);
  if (!f->states) {
    st = ds_fail(err, DS_ENOMEM, "out of memory for %zu samples", ns);
    goto done;
  }
  ds_ode_result res;
  ds_error_clear(&f->err);
  if (defer) {
    /* as much room as the states take (untouched pages cost nothing): ~8
    ** samples a step or more fit, fewer make the run write them at once */
    f->rec.n = DS_RB_NSTATE;
    f->rec.capacity = ns * DS_RB_NSTATE;
    if (!(f->rec.buf = malloc(f->rec.capacity * sizeof *f->rec.buf))) {
      st = ds_fail(err, DS_ENOMEM, "out of memory for %zu samples", ns);
      goto done;
    }
    ds_dop853 *w = NULL;
    if ((st = ds_dop853_new(DS_RB_NSTATE, 1, &w, err)) != DS_OK) goto done;
    /* what ds_integrate does before it hands a run to DOP853 */
    memset(&res, 0, sizeof res);
    res.root = -1;
    memcpy(f->states, y0, sizeof y0);
    res.nsamples = 1;
    st = ds_dop853_integrate_deferred(w, o, flight_rhs, flight_roots, f, 0.0, y0, dt, ns, f->states, &f->rec,
                                      &f->err, &res, err);
    ds_dop853_free(w);
  } else {
    st = ds_integrate(it, o, flight_rhs, flight_roots, f, 0.0, y0, dt, ns, f->states, &f->err, &res, err);
  }
  if (st != DS_OK) {
    ds_error_prefix(err, "free flight: ");
    goto done;
  }

  size_t n = f->nsamples = res.nsamples;
  f->nch = s->turbulence ? CH_COUNT : CH_UG;
  ds = ds_dataset_new(n);
  if (!ds) {
    st = ds_fail(err, DS_ENOMEM, "out of memory for the data set");
    goto done;
  }
  /* Only the channels asked for (t always): a script that reads four
  ** channels does not pay for 34. */
  const uint64_t want = (s->channels ? s->channels : ~(uint64_t)0) & BITS(1, f->nch - 1);
  double *t = ds_dataset_add_unset(ds, channel_names[CH_T], channel_units[CH_T], err);
  if (!t) {
    st = err ? err->status : DS_ENOMEM;
    goto done;
  }
  write_times(f, t);
  if (s->lazy && channels_cannot_fail(f)) {
    /* Pending: computed from the states when first read (flight_fill).
    ** The flight keeps copies of what the caller lent it. */
    f->spec_copy = *s;
    f->body_copy = *s->body;
    f->spec_copy.body = &f->body_copy;
    if (s->aero && !(f->aero_copy = ds_aero_clone(s->aero))) {
      st = ds_fail(err, DS_ENOMEM, "out of memory for the aerodynamic model");
      goto done;
    }
    f->spec_copy.aero = f->aero_copy;
    f->aero.aero = f->aero_copy;
    f->spec = &f->spec_copy;
    for (int c = 1; c < f->nch; c++) {
      f->channel_index[c] = ds->nchannels;
      if ((want >> c & 1) && (st = ds_dataset_add_pending(ds, channel_names[c], channel_units[c], err)) != DS_OK)
        goto done;
    }
    size_t bytes = sizeof *f + (n * DS_RB_NSTATE + f->rec.used + 3 * f->turb.n) * sizeof(double);
    ds_dataset_set_filler(ds, flight_fill, flight_free, f, bytes);
    f_in_ds = 1;   /* the data set frees it */
  } else {
    double *ch[CH_COUNT] = { NULL };
    for (int c = 1; c < f->nch; c++) {
      if (!(want >> c & 1)) continue;
      /* every sample of every channel is written below: no zeroing pass */
      ch[c] = ds_dataset_add_unset(ds, channel_names[c], channel_units[c], err);
      if (!ch[c]) {
        st = err ? err->status : DS_ENOMEM;
        goto done;
      }
    }
    /* One evaluation of the equations of motion per sample gives the
    ** kinematics (α, β, V, α̇, β̇), the total loads and the aerodynamic
    ** provider's own loads; the channels are arithmetic on it. Constant
    ** conditions are read once, the standard atmosphere per sample (its
    ** density and speed of sound only). */
    complete_states(f);
    if (want && (st = write_channels(f, ch, want, err)) != DS_OK) goto done;
  }

  ds_record rec = { ds, DS_OK };
  ds_record_text(&rec, DS_KEY_FACILITY, "free_flight");
  ds_record_truth(&rec, s->aero);   /* a parameter the model cannot give is left out, as every facility does */
  ds_record_text(&rec, DS_KEY_AERO, s->aero ? (ds_aero_kind_of(s->aero) == DS_AERO_TABLE ? "table" : "linear") : "none");
  ds_record_text(&rec, DS_KEY_GAS, s->air.gas == DS_GAS_R134A ? "r134a" : "air");
  ds_record_number(&rec, DS_KEY_DENSITY, f->aero.air.density_kg_m3);
  ds_record_number(&rec, DS_KEY_TEMPERATURE, f->aero.air.temperature_K);
  ds_record_number(&rec, DS_KEY_PRESSURE, f->aero.air.pressure_Pa);
  ds_record_number(&rec, DS_KEY_SPEED_OF_SOUND, f->aero.air.speed_of_sound_m_s);
  ds_record_number(&rec, DS_KEY_VISCOSITY, f->aero.air.viscosity_Pa_s);
  ds_record_number(&rec, DS_KEY_GRAVITY, s->gravity_m_s2);
  ds_record_free_body(&rec, s->body);
  ds_record_inertia_cg(&rec, s->body);
  ds_record_number(&rec, DS_KEY_SAMPLE_RATE, s->sample_rate_hz);
  ds_record_number(&rec, DS_KEY_SEED, (double)s->seed);
  ds_record_number(&rec, DS_KEY_STEPS, (double)res.steps);
  ds_record_number(&rec, DS_KEY_RHS_EVALS, (double)res.rhs_evals);
  if (res.root >= 0) {
    ds_record_text(&rec, DS_KEY_EVENT, "left the test volume");
    ds_record_number(&rec, DS_KEY_EVENT_TIME, res.t_end);
  }
  if ((st = ds_record_done(&rec, "sim.free_flight", err)) != DS_OK) goto done;
  *out = ds;
  ds = NULL;
  st = DS_OK;
done:
  ds_dataset_free(ds);
  if (!f_in_ds) flight_free(f);
  if (it != it_in) ds_integrator_free(it);
  return st;
}
