/*
** test_free_flight_lazy.c — pending channels (dataset.h) and the free
** flight's lazy channels (free_flight.h, spec.lazy):
**  - the data-set mechanism with a filler of its own: a channel is pending
**    until read, a failed fill leaves it pending with the filler's message,
**    ds_dataset_add on a pending channel gives it storage (the filler then
**    leaves it alone), the filler is released when nothing is pending;
**  - a lazy flight equals the eager one to the bit, channel by channel,
**    whichever channel is read first (a state, an Euler angle, an air-data
**    or load channel) and when completed at once, with turbulence and wind,
**    in tunnel air and in the standard atmosphere, for a channel subset, at
**    100 Hz, 500 Hz and 5 kHz (the run's deferred samples: dop853.h), and
**    for a run the test volume ends;
**  - the flight keeps its own copies: the caller's body and model can be
**    freed before the channels are read;
**  - flights whose channels could fail at a sample are written at once: a
**    table without extrapolation, α̇ force terms, a flight that leaves the
**    standard atmosphere's range (whose error then comes from the run, as
**    without lazy channels).
*/
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "free_flight.h"
#include "unit.h"

/* ---------------------------------------------- the mechanism, alone */

typedef struct toy {
  int fail;     /* the next fill fails */
  int calls;
  int freed;
} toy;

/* Fills "a" (= 2k) and "b" (= 3k) together, as a group. */
static ds_status toy_fill(ds_dataset *ds, void *ctx, size_t channel, ds_error *err) {
  toy *t = ctx;
  t->calls++;
  if (t->fail) return ds_fail(err, DS_ERANGE, "toy filler failed on purpose");
  for (size_t i = 0; i < ds->nchannels; i++) {
    ds_channel *c = &ds->channels[i];
    if (c->values) continue;
    double m = strcmp(c->name, "a") == 0 ? 2 : 3;
    double *v = malloc(ds->nsamples * sizeof *v);
    if (!v) return ds_fail(err, DS_ENOMEM, "out of memory");
    for (size_t k = 0; k < ds->nsamples; k++) v[k] = m * (double)k;
    c->values = v;
  }
  (void)channel;
  return DS_OK;
}

static void toy_free(void *ctx) { ((toy *)ctx)->freed++; }

static void test_mechanism(void) {
  ds_error err;
  toy t = { 1, 0, 0 };
  ds_dataset *ds = ds_dataset_new(5);
  CHECK(ds_dataset_add_unset(ds, "t", "s", &err) != NULL);
  CHECK_OK(ds_dataset_add_pending(ds, "a", "m", &err), err);
  CHECK_OK(ds_dataset_add_pending(ds, "b", "m", &err), err);
  CHECK(ds_dataset_add_pending(ds, "a", "m", &err) == DS_EINVAL);   /* exists */
  ds_dataset_set_filler(ds, toy_fill, toy_free, &t, 100);
  CHECK(ds->channels[1].values == NULL && ds->channels[2].values == NULL);
  CHECK(ds_dataset_bytes(ds) == 100 + 5 * sizeof(double));
  /* a failed fill: the message, and the channels still pending */
  CHECK(ds_dataset_fill(ds, 1, &err) == DS_ERANGE);
  CHECK(strstr(err.message, "on purpose") != NULL);
  CHECK(ds->channels[1].values == NULL && ds->fill != NULL && t.freed == 0);
  /* a channel the caller replaces is no longer pending: not overwritten */
  double *b = ds_dataset_add(ds, "b", "ft", &err);
  CHECK(b != NULL && b[4] == 0 && strcmp(ds->channels[2].unit, "ft") == 0);
  b[4] = -1;
  t.fail = 0;
  CHECK_OK(ds_dataset_fill(ds, 1, &err), err);
  CHECK(ds->channels[1].values[4] == 8 && b[4] == -1);
  CHECK(ds->fill == NULL && t.freed == 1);   /* nothing pending: filler released */
  CHECK_OK(ds_dataset_fill_all(ds, &err), err);   /* nothing to do */
  CHECK(t.calls == 2);
  ds_dataset_free(ds);
  CHECK(t.freed == 1);

  /* freeing a data set with pending channels releases the filler */
  toy u = { 0, 0, 0 };
  ds = ds_dataset_new(3);
  CHECK_OK(ds_dataset_add_pending(ds, "a", "", &err), err);
  ds_dataset_set_filler(ds, toy_fill, toy_free, &u, 0);
  ds_dataset_free(ds);
  CHECK(u.freed == 1 && u.calls == 0);

  /* fill_all completes and releases */
  toy w = { 0, 0, 0 };
  ds = ds_dataset_new(3);
  CHECK_OK(ds_dataset_add_pending(ds, "a", "", &err), err);
  CHECK_OK(ds_dataset_add_pending(ds, "b", "", &err), err);
  ds_dataset_set_filler(ds, toy_fill, toy_free, &w, 0);
  CHECK_OK(ds_dataset_fill_all(ds, &err), err);
  CHECK(ds->channels[0].values[2] == 4 && ds->channels[1].values[2] == 6 && w.freed == 1 && ds->fill == NULL);
  ds_dataset_free(ds);
}

/* ------------------------------------------------------ the free flight */

static ds_body capsule(void) {
  ds_body b;
  ds_body_init(&b, "capsule", 0.2032, 0.953);
  b.inertia[0][0] = 2.9e-3, b.inertia[1][1] = b.inertia[2][2] = 2.2e-3;
  b.inertia[0][2] = b.inertia[2][0] = 1e-4;
  b.cg_m[0] = -0.06, b.cg_m[1] = 0.001;
  return b;
}

static ds_aero *linear_model(double CNadot) {
  ds_aero *a = ds_aero_linear_new();
  ds_error err;
  const char *names[] = { "CA", "CNa", "Cma", "Cmq", "Cnb", "Cnr", "CYb", "Clp" };
  const double values[] = { 1.05, -0.1, -0.17, -0.025, 0.17, -0.025, 0.1, -0.005 };
  for (int i = 0; i < 8; i++) ds_aero_set(a, names[i], values[i], &err);
  ds_aero_set(a, "CNadot", CNadot, &err);
  return a;
}

static void flight_spec(ds_free_flight_spec *s, const ds_body *body, const ds_aero *aero) {
  ds_free_flight_defaults(s);
  s->body = body;
  s->aero = aero;
  s->use_atmosphere = 1;
  s->position_m[2] = -100;
  s->velocity_m_s[0] = 30, s->velocity_m_s[1] = 1;
  s->euler_rad[0] = 0.03, s->euler_rad[1] = 0.09, s->euler_rad[2] = 0.02;
  s->rates_rad_s[0] = 0.2, s->rates_rad_s[1] = 0.1, s->rates_rad_s[2] = -0.1;
  s->duration_s = 1;
  s->sample_rate_hz = 500;
  s->ode.method = DS_ODE_DOP853;
}

/* Every channel of a equal to b's, to the bit (NaN nowhere expected). */
static int same_channels(const ds_dataset *a, const ds_dataset *b) {
  if (a->nchannels != b->nchannels || a->nsamples != b->nsamples) return 0;
  for (size_t i = 0; i < a->nchannels; i++) {
    const ds_channel *ca = &a->channels[i], *cb = &b->channels[i];
    if (strcmp(ca->name, cb->name) || strcmp(ca->unit, cb->unit) || !ca->values || !cb->values) return 0;
    if (memcmp(ca->values, cb->values, a->nsamples * sizeof(double)) != 0) {
      fprintf(stderr, "channel %s differs\n", ca->name);
      return 0;
    }
  }
  return a->nmeta == b->nmeta;
}

static size_t index_of(const ds_dataset *ds, const char *name) {
  for (size_t i = 0; i < ds->nchannels; i++)
    if (strcmp(ds->channels[i].name, name) == 0) return i;
  return (size_t)-1;
}

/* The eager flight, then lazy ones read in different orders: the same. */
static void check_lazy_equals_eager(const ds_free_flight_spec *s0, const char *what) {
  ds_error err;
  ds_free_flight_spec s = *s0;
  ds_dataset *eager = NULL;
  s.lazy = 0;
  CHECK_OK(ds_free_flight_run(&s, NULL, &eager, &err), err);
  CHECK(eager && eager->fill == NULL);
  const char *first[] = { NULL, "q", "theta", "Cm", "alpha_total", "x", "mach" };
  for (size_t o = 0; o < sizeof first / sizeof first[0]; o++) {
    ds_dataset *lazy = NULL;
    s.lazy = 1;
    CHECK_OK(ds_free_flight_run(&s, NULL, &lazy, &err), err);
    if (!lazy || !eager) break;
    CHECK(lazy->fill != NULL);   /* these flights cannot fail at a sample: pending */
    CHECK(lazy->channels[0].values != NULL);   /* t is written at once */
    if (first[o]) {
      size_t i = index_of(lazy, first[o]);
      if (i != (size_t)-1) {
        CHECK_OK(ds_dataset_fill(lazy, i, &err), err);
        CHECK(lazy->channels[i].values != NULL);
        CHECK(lazy->fill != NULL);   /* one group, not everything */
      }
    }
    CHECK_OK(ds_dataset_fill_all(lazy, &err), err);
    int same = same_channels(lazy, eager);
    if (!same) fprintf(stderr, "%s: lazy (first read %s) differs from eager\n", what, first[o] ? first[o] : "none");
    CHECK(same);
    ds_dataset_free(lazy);
  }
  ds_dataset_free(eager);
}

static void test_flights(void) {
  ds_body body = capsule();
  ds_aero *aero = linear_model(0);
  ds_free_flight_spec s;
  flight_spec(&s, &body, aero);
  check_lazy_equals_eager(&s, "standard atmosphere");
  ds_free_flight_spec t = s;
  t.use_atmosphere = 0;
  check_lazy_equals_eager(&t, "tunnel air");
  t = s;
  t.turbulence = 1;
  t.dryden.intensity = 0.01;
  t.dryden.length_m[0] = 2;
  t.seed = 3;
  check_lazy_equals_eager(&t, "turbulence");
  t = s;
  t.wind_m_s[0] = 1, t.wind_m_s[1] = 2, t.wind_m_s[2] = 0.5;
  t.gravity_direction[0] = 1;
  check_lazy_equals_eager(&t, "wind, gravity along x");
  t = s;
  t.aero = NULL;
  check_lazy_equals_eager(&t, "no aerodynamics");
  /* the lazy DOP853 run keeps its steps' interpolants (dop853.h, deferred):
  ** ~5 samples a step do not fit its buffer (the run writes them at once),
  ** ~250 do (several blocks of 64 a step), and a run the test volume ends
  ** inside a step */
  t = s;
  t.sample_rate_hz = 100;
  check_lazy_equals_eager(&t, "100 Hz");
  t = s;
  t.sample_rate_hz = 5000;
  check_lazy_equals_eager(&t, "5 kHz");
  t = s;
  t.has_volume = 1;
  for (int i = 0; i < 3; i++) t.volume_min_m[i] = -INFINITY, t.volume_max_m[i] = INFINITY;
  t.volume_max_m[0] = 12.3;   /* about 0.4 s at 30 m/s */
  check_lazy_equals_eager(&t, "leaving the test volume");
  t = s;
  t.channels = ds_free_flight_channel_bit("theta") | ds_free_flight_channel_bit("q") |
               ds_free_flight_channel_bit("alpha") | ds_free_flight_channel_bit("Cm");
  check_lazy_equals_eager(&t, "channel subset");

  /* the flight's own copies: the caller's model and body go before the read */
  ds_error err;
  ds_dataset *eager = NULL, *lazy = NULL;
  ds_aero *lent = ds_aero_clone(aero);
  ds_body *lent_body = malloc(sizeof *lent_body);
  *lent_body = body;
  ds_free_flight_spec u = s;
  u.aero = lent, u.body = lent_body, u.lazy = 1;
  CHECK_OK(ds_free_flight_run(&u, NULL, &lazy, &err), err);
  ds_aero_set(lent, "Cma", 5, &err);   /* a changed model must not reach the channels */
  ds_aero_free(lent);
  memset(lent_body, 0xff, sizeof *lent_body);
  free(lent_body);
  memset(&u, 0xff, sizeof u);
  CHECK_OK(ds_free_flight_run(&s, NULL, &eager, &err), err);
  CHECK_OK(ds_dataset_fill_all(lazy, &err), err);
  CHECK(same_channels(lazy, eager));
  ds_dataset_free(lazy);
  ds_dataset_free(eager);

  /* flights whose channels could fail at a sample: written at once */
  ds_dataset *ds = NULL;
  ds_aero *dot = linear_model(0.02);
  t = s;
  t.aero = dot, t.lazy = 1;
  CHECK_OK(ds_free_flight_run(&t, NULL, &ds, &err), err);
  CHECK(ds && ds->fill == NULL);
  ds_dataset_free(ds);
  const double al[] = { 0, 0.2, 0.4 }, CA[] = { 1, 1, 1 }, CN[] = { 0, 0.05, 0.1 }, Cm[] = { 0, -0.01, -0.02 };
  for (int extrapolate = 0; extrapolate <= 1; extrapolate++) {
    ds_aero *tab = NULL;
    CHECK_OK(ds_aero_table_new(3, al, CA, CN, Cm, NULL, extrapolate, &tab, &err), err);
    t = s;
    t.aero = tab, t.lazy = 1;
    CHECK_OK(ds_free_flight_run(&t, NULL, &ds, &err), err);
    CHECK(ds && (ds->fill != NULL) == extrapolate);   /* a table that extrapolates cannot fail: pending */
    ds_dataset_free(ds);
    ds_aero_free(tab);
  }
  /* climbing to 31.9 km: inside the atmosphere at every sample, pending;
  ** its last samples beyond 32 km (geopotential): written at once */
  t = s;
  t.aero = NULL, t.gravity_m_s2 = 0, t.lazy = 1;
  t.altitude_m = 31500;
  t.velocity_m_s[0] = 0, t.euler_rad[0] = t.euler_rad[1] = t.euler_rad[2] = 0;
  t.position_m[2] = 0, t.velocity_m_s[2] = -100;   /* body z = earth z: climbing at 100 m/s */
  t.duration_s = 1;
  CHECK_OK(ds_free_flight_run(&t, NULL, &ds, &err), err);
  CHECK(ds && ds->fill != NULL);
  ds_dataset_free(ds);
  /* geopotential 31.94 km at the start, above 32 km within the second: the
  ** integration never needs the gas (no aerodynamics), q̄ does; the error
  ** comes from the run itself, lazy or not */
  t.altitude_m = 32100;
  ds_error eager_err;
  t.lazy = 0;
  CHECK(ds_free_flight_run(&t, NULL, &ds, &eager_err) == DS_ERANGE && ds == NULL);
  t.lazy = 1;
  CHECK(ds_free_flight_run(&t, NULL, &ds, &err) == DS_ERANGE && ds == NULL);
  CHECK(strcmp(err.message, eager_err.message) == 0 && strstr(err.message, "32 km") != NULL);
  ds_aero_free(dot);
  ds_aero_free(aero);
}

int main(void) {
  test_mechanism();
  test_flights();
  return unit_done();
}
