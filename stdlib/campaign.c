/*
** campaign.c — the campaign engine (campaign.h): spec checking and its
** canonical text, worker threads pulling run indices from an atomic
** counter, the calling thread collecting results (store, progress bar),
** and, when built with MPI and launched by mpirun, the split of runs over
** ranks with the results gathered on rank 0 and broadcast back so that
** every rank's script continues with the same result.
*/
#include "campaign_internal.h"

#include <cJSON.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dynstab_config.h"
#include "interrupt.h"
#include "ds_limits.h"
#include "rng.h"
#include "store.h"

#include "mpi_transport.h"

void dsl_campaign_options_init(dsl_campaign_options *o) {
  memset(o, 0, sizeof *o);
  o->threads = 0;
  o->store = NULL;
  o->progress = 1;
  o->mpi = 1;
}

static double now_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ------------------------------------------------------- canonical spec */

static const char *noise_kind_name(ds_noise_kind k) {
  switch (k) {
  case DS_NOISE_WHITE: return "white";
  case DS_NOISE_DRYDEN: return "dryden";
  case DS_NOISE_TONE: return "tone";
  case DS_NOISE_BIAS: return "bias";
  case DS_NOISE_DRIFT: return "drift";
  }
  return "?";
}

static cJSON *facility_json(const ds_facility *f) {
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "name", f->ops->name);
  cJSON *fields = cJSON_AddObjectToObject(o, "fields");
  const char *name;
  for (size_t fi = 0; (name = ds_facility_field_name(f->ops, fi)) != NULL; fi++) {
    double v;
    ds_error err;
    if (ds_facility_get(f, name, &v, &err) == DS_OK) cJSON_AddNumberToObject(fields, name, v);
  }
  cJSON *noise = cJSON_AddArrayToObject(o, "noise");
  for (size_t i = 0; i < f->noise.count; i++) {
    const ds_noise_source *s = &f->noise.source[i];
    cJSON *n = cJSON_CreateObject();
    cJSON_AddStringToObject(n, "name", s->name);
    cJSON_AddStringToObject(n, "kind", noise_kind_name(s->kind));
    cJSON_AddNumberToObject(n, "sigma", s->sigma);
    cJSON_AddNumberToObject(n, "fraction_of_full_scale", s->fraction_of_full_scale);
    cJSON_AddNumberToObject(n, "intensity", s->intensity);
    cJSON_AddNumberToObject(n, "length_scale", s->length_scale_m);
    cJSON_AddNumberToObject(n, "amplitude", s->amplitude);
    cJSON_AddNumberToObject(n, "blades", s->blades);
    cJSON_AddNumberToObject(n, "frequency", s->frequency_hz);
    if (s->kind == DS_NOISE_TONE) cJSON_AddNumberToObject(n, "rpm", s->rpm);
    cJSON_AddNumberToObject(n, "scale", s->scale);
    cJSON_AddItemToArray(noise, n);
  }
  return o;
}

static cJSON *body_json(const ds_body *b) {
  if (!b) return cJSON_CreateNull();
  cJSON *o = cJSON_CreateObject();
  cJSON_AddStringToObject(o, "name", b->name);
  cJSON_AddNumberToObject(o, "diameter", b->diameter_m);
  cJSON_AddNumberToObject(o, "area", b->area_m2);
  cJSON_AddNumberToObject(o, "mass", b->mass_kg);
  cJSON_AddItemToObject(o, "inertia", cJSON_CreateDoubleArray(&b->inertia[0][0], 9));
  cJSON_AddItemToObject(o, "cg", cJSON_CreateDoubleArray(b->cg_m, 3));
  return o;
}

static cJSON *aero_json(const ds_aero *a) {
  if (!a) return cJSON_CreateNull();
  cJSON *o = cJSON_CreateObject();
  size_t n = ds_aero_param_count(a);
  for (size_t i = 0; i < n; i++) {
    const char *name = ds_aero_param_name(a, i);
    double v;
    if (name && ds_aero_get(a, name, &v)) cJSON_AddNumberToObject(o, name, v);
  }
  return o;
}

static int cmp_vary(const void *a, const void *b) {
  return strcmp((*(const dsl_vary *const *)a)->field, (*(const dsl_vary *const *)b)->field);
}
static int cmp_est(const void *a, const void *b) {
  return strcmp((*(const dsl_campaign_estimator *const *)a)->name, (*(const dsl_campaign_estimator *const *)b)->name);
}

static uint64_t fnv1a(const char *s) {
  uint64_t h = 1469598103934665603ULL;
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    h ^= *p;
    h *= 1099511628211ULL;
  }
  return h;
}

ds_status dsl_campaign_canonical(const dsl_campaign_spec *spec, char **json, uint64_t *hash, ds_error *err) {
  *json = NULL;
  const dsl_vary **vs = NULL;
  const dsl_campaign_estimator **es = NULL;
  ds_status st = DS_OK;
  cJSON *root = cJSON_CreateObject();
  vs = malloc((spec->nvary ? spec->nvary : 1) * sizeof *vs);
  es = malloc((spec->nestimators ? spec->nestimators : 1) * sizeof *es);
  if (!root || !vs || !es) {
    st = ds_fail(err, DS_ENOMEM, "out of memory describing the campaign");
    goto cleanup;
  }
  char num[32];
  cJSON_AddStringToObject(root, "kind", spec->kind ? spec->kind : "monte_carlo");
  snprintf(num, sizeof num, "%llu", (unsigned long long)spec->seed);
  cJSON_AddStringToObject(root, "seed", num);
  cJSON_AddItemToObject(root, "facility", facility_json(spec->facility));
  cJSON_AddItemToObject(root, "body", body_json(spec->body));
  cJSON_AddItemToObject(root, "aero", aero_json(spec->aero));
  /* vary and estimators by name: Lua tables have no order */
  for (size_t i = 0; i < spec->nvary; i++) vs[i] = &spec->vary[i];
  qsort(vs, spec->nvary, sizeof *vs, cmp_vary);
  cJSON *vary = cJSON_AddObjectToObject(root, "vary");
  for (size_t i = 0; i < spec->nvary; i++) {
    char d[256];
    dsl_dist_describe(&vs[i]->dist, 1, d, sizeof d);
    cJSON_AddStringToObject(vary, vs[i]->field, d);
  }
  if (spec->npoint_fields) {
    cJSON *pts = cJSON_AddObjectToObject(root, "points");
    cJSON *names = cJSON_AddArrayToObject(pts, "fields");
    for (size_t j = 0; j < spec->npoint_fields; j++) cJSON_AddItemToArray(names, cJSON_CreateString(spec->point_fields[j]));
    cJSON *rows = cJSON_AddArrayToObject(pts, "values");
    for (size_t i = 0; i < spec->runs; i++)
      cJSON_AddItemToArray(rows, cJSON_CreateDoubleArray(&spec->point_values[i * spec->npoint_fields],
                                                         (int)spec->npoint_fields));
  }
  for (size_t i = 0; i < spec->nestimators; i++) es[i] = &spec->estimators[i];
  qsort(es, spec->nestimators, sizeof *es, cmp_est);
  cJSON *ests = cJSON_AddObjectToObject(root, "estimators");
  for (size_t i = 0; i < spec->nestimators; i++) {
    char d[512] = "";
    const sid_method *m = es[i]->method;
    if (m->ops->describe) m->ops->describe(m, d, sizeof d);
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "method", m->ops->name);
    cJSON_AddStringToObject(o, "spec", d);
    cJSON_AddItemToObject(ests, es[i]->name, o);
  }
  if (spec->extra) cJSON_AddStringToObject(root, "extra", spec->extra);
  *json = cJSON_PrintUnformatted(root);
  if (!*json) {
    st = ds_fail(err, DS_ENOMEM, "out of memory describing the campaign");
    goto cleanup;
  }
  *hash = fnv1a(*json);
cleanup:
  cJSON_Delete(root);
  free(vs);
  free(es);
  return st;
}

/* ------------------------------------------------------------ checking */

static ds_status check_spec(const dsl_campaign_spec *spec, ds_error *err) {
  if (!spec->facility) return ds_fail(err, DS_EINVAL, "field 'facility' is required");
  if (spec->runs == 0) return ds_fail(err, DS_EINVAL, "field 'runs' must be at least 1");
  /* the result holds every run's inputs and estimates, plus the work list */
  double per_run = (double)(spec->nestimators * sizeof(dsl_run_estimate) +
                            (spec->npoint_fields + spec->nvary) * sizeof(double) + sizeof(size_t) + 1);
  ds_status budget = ds_check_run_budget((double)spec->runs, per_run, "the campaign", err);
  if (budget) return budget;
  if (spec->nestimators == 0) return ds_fail(err, DS_EINVAL, "an estimator is required ('estimator' or 'estimators')");
  if (spec->npoint_fields && !spec->point_values)
    return ds_fail(err, DS_EINVAL, "design points have %zu fields but no values", spec->npoint_fields);
  for (size_t e = 0; e < spec->nestimators; e++) {
    if (!spec->estimators[e].method) return ds_fail(err, DS_EINVAL, "estimator %zu is missing", e + 1);
    if (!spec->estimators[e].name[0]) return ds_fail(err, DS_EINVAL, "estimator %zu has no name", e + 1);
    for (size_t k = 0; k < e; k++)
      if (strcmp(spec->estimators[k].name, spec->estimators[e].name) == 0)
        return ds_fail(err, DS_EINVAL, "two estimators are named '%s'", spec->estimators[e].name);
  }
  /* every input must be a field the facility can set: ask it by name */
  size_t n = spec->npoint_fields + spec->nvary;
  for (size_t i = 0; i < n; i++) {
    const char *field = i < spec->npoint_fields ? spec->point_fields[i] : spec->vary[i - spec->npoint_fields].field;
    double v;
    ds_error ferr;
    ds_error_clear(&ferr);
    if (ds_facility_get(spec->facility, field, &v, &ferr) != DS_OK) {
      char list[512] = "";
      size_t len = 0;
      const char *p;
      for (size_t k = 0; (p = ds_facility_field_name(spec->facility->ops, k)) != NULL && len + 40 < sizeof list; k++)
        len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", len ? ", " : "", p);
      return ds_fail(err, DS_ENOTFOUND, "%s '%s': %s (the %s facility's fields: %s; noise sources as noise.<source>)",
                     i < spec->npoint_fields ? "design field" : "vary", field,
                     ferr.message[0] ? ferr.message : "no such field", spec->facility->ops->name, list);
    }
    for (size_t k = 0; k < i; k++) {
      const char *other = k < spec->npoint_fields ? spec->point_fields[k] : spec->vary[k - spec->npoint_fields].field;
      if (strcmp(other, field) == 0) return ds_fail(err, DS_EINVAL, "field '%s' is given twice in the campaign's inputs", field);
    }
  }
  return DS_OK;
}

/* --------------------------------------------------------------- engine */

typedef struct run_msg {
  struct run_msg *next;
  size_t run;
  double seconds;
  int interrupted;         /* the run was cut short by Ctrl-C: not a result */
  double *inputs;
  dsl_run_estimate *est;
} run_msg;

typedef struct engine {
  const dsl_campaign_spec *spec;
  size_t ninputs;
  const size_t *todo;      /* this rank's run indices */
  size_t ntodo;
  atomic_size_t next;
  atomic_int stop;         /* the collector hit an error: hand out no more runs */
  pthread_mutex_t mu;
  pthread_cond_t cv;
  run_msg *head, *tail;
  int live;                /* workers still running */
  ds_status fatal;         /* a worker could not start (out of memory) */
  ds_error fatal_err;
} engine;

static void msg_free(run_msg *m, size_t nest) {
  if (!m) return;
  if (m->est)
    for (size_t e = 0; e < nest; e++) dsl_run_estimate_clear(&m->est[e]);
  free(m->est);
  free(m->inputs);
  free(m);
}

static run_msg *msg_new(size_t ninputs, size_t nest) {
  run_msg *m = calloc(1, sizeof *m);
  if (!m) return NULL;
  m->inputs = malloc((ninputs ? ninputs : 1) * sizeof *m->inputs);
  m->est = calloc(nest ? nest : 1, sizeof *m->est);
  if (!m->inputs || !m->est) {
    msg_free(m, 0);
    return NULL;
  }
  return m;
}

static void fail_all(run_msg *m, size_t nest, ds_status st, const char *reason) {
  for (size_t e = 0; e < nest; e++) {
    dsl_run_estimate_clear(&m->est[e]);
    dsl_run_estimate_fail(&m->est[e], st, reason);
  }
}

/* One run: a pure function of (spec, run). The worker's facility copy is
** fully re-set from this run's inputs, so what earlier runs set on it does
** not matter. */
static run_msg *compute_run(const engine *E, ds_facility *f, sid_method **methods, size_t run) {
  const dsl_campaign_spec *spec = E->spec;
  size_t np = spec->npoint_fields, nest = spec->nestimators;
  run_msg *m = msg_new(E->ninputs, nest);
  if (!m) return NULL;
  double t0 = now_seconds();
  m->run = run;
  for (size_t j = 0; j < np; j++) m->inputs[j] = spec->point_values[run * np + j];
  for (size_t v = 0; v < spec->nvary; v++) {
    char source[DSL_FIELD_MAX + 8];
    snprintf(source, sizeof source, "vary.%s", spec->vary[v].field);
    ds_rng r;
    ds_rng_init_named(&r, spec->seed, run, source);
    m->inputs[np + v] = dsl_dist_draw(&spec->vary[v].dist, &r);
  }
  ds_error err;
  ds_error_clear(&err);
  ds_status st = DS_OK;
  for (size_t i = 0; i < E->ninputs && !st; i++) {
    const char *field = i < np ? spec->point_fields[i] : spec->vary[i - np].field;
    st = ds_facility_set(f, field, m->inputs[i], 1, &err);
    if (st) ds_error_prefix(&err, "setting %s = %.6g: ", field, m->inputs[i]);
  }
  ds_dataset *ds = NULL;
  if (!st) {
    ds_run_request req = { spec->body, spec->aero, spec->seed, (uint64_t)run };
    st = ds_facility_run(f, &req, &ds, &err);
  }
  if (st == DS_EINTERRUPTED) {
    m->interrupted = 1;
  } else if (st) {
    fail_all(m, nest, st, err.message);
  } else {
    for (size_t e = 0; e < nest; e++) {
      sid_estimate est;
      sid_estimate_init(&est, methods[e]->ops->name);
      ds_error_clear(&err);
      ds_status es = methods[e]->ops->run(methods[e], ds, &est, &err);
      if (es == DS_EINTERRUPTED) {
        m->interrupted = 1;
      } else if (es) {
        dsl_run_estimate_fail(&m->est[e], es, err.message);
      } else if (dsl_run_estimate_take(&m->est[e], &est, &err)) {
        dsl_run_estimate_fail(&m->est[e], DS_ENOMEM, err.message);
      }
      sid_estimate_clear(&est);
    }
  }
  ds_dataset_free(ds);
  m->seconds = now_seconds() - t0;
  return m;
}

static void push_msg(engine *E, run_msg *m) {
  pthread_mutex_lock(&E->mu);
  if (E->tail)
    E->tail->next = m;
  else
    E->head = m;
  E->tail = m;
  pthread_cond_signal(&E->cv);
  pthread_mutex_unlock(&E->mu);
}

static void *worker_main(void *arg) {
  engine *E = arg;
  const dsl_campaign_spec *spec = E->spec;
  ds_facility *f = ds_facility_clone(spec->facility);
  sid_method **methods = calloc(spec->nestimators, sizeof *methods);
  int ok = f && methods;
  for (size_t e = 0; ok && e < spec->nestimators; e++) ok = (methods[e] = sid_method_clone(spec->estimators[e].method)) != NULL;
  if (!ok) {
    pthread_mutex_lock(&E->mu);
    E->fatal = ds_fail(&E->fatal_err, DS_ENOMEM, "out of memory copying the facility and estimators to a worker");
    pthread_mutex_unlock(&E->mu);
    atomic_store(&E->stop, 1);
    goto cleanup;
  }
  for (;;) {
    /* Ctrl-C: take no new run; the one in flight has finished */
    if (ds_interrupt_pending() || atomic_load(&E->stop)) break;
    size_t k = atomic_fetch_add(&E->next, 1);
    if (k >= E->ntodo) break;
    run_msg *m = compute_run(E, f, methods, E->todo[k]);
    if (!m) {
      pthread_mutex_lock(&E->mu);
      E->fatal = ds_fail(&E->fatal_err, DS_ENOMEM, "out of memory in run %zu", E->todo[k] + 1);
      pthread_mutex_unlock(&E->mu);
      atomic_store(&E->stop, 1);
      break;
    }
    push_msg(E, m);
  }
cleanup:
  if (methods)
    for (size_t e = 0; e < spec->nestimators; e++) sid_method_destroy(methods[e]);
  free(methods);
  ds_facility_destroy(f);
  pthread_mutex_lock(&E->mu);
  E->live--;
  pthread_cond_signal(&E->cv);
  pthread_mutex_unlock(&E->mu);
  return NULL;
}

/* ------------------------------------------------------------- progress */

typedef struct progress {
  int on;
  double t0, last;
  size_t total;
} progress;

static void progress_draw(progress *p, const dsl_campaign_result *r, int final) {
  if (!p->on) return;
  double t = now_seconds();
  if (!final && t - p->last < 0.1) return;
  p->last = t;
  double el = t - p->t0;
  double rate = el > 0 ? (double)r->computed / el : 0;
  size_t left = p->total > r->nfinished ? p->total - r->nfinished : 0;
  char bar[31];
  size_t fill = p->total ? 30 * r->nfinished / p->total : 30;
  for (size_t i = 0; i < 30; i++) bar[i] = i < fill ? '#' : '.';
  bar[30] = '\0';
  char eta[32] = "";
  if (rate > 0 && left && !final) {
    double s = (double)left / rate;
    if (s < 60)
      snprintf(eta, sizeof eta, "  ETA %.0f s", ceil(s));
    else
      snprintf(eta, sizeof eta, "  ETA %d:%02d", (int)(s / 60), (int)fmod(s, 60));
  } else if (final) {
    snprintf(eta, sizeof eta, "  %.1f s", el);
  }
  char failed[32] = "";
  if (r->nfailed) snprintf(failed, sizeof failed, "  %zu failed", r->nfailed);
  fprintf(stderr, "\r\033[Kcampaign [%s] %zu/%zu  %.1f runs/s%s%s%s", bar, r->nfinished, p->total, rate, eta, failed,
          final ? "\n" : "");
  fflush(stderr);
}

/* ------------------------------------------------------------------ MPI */

enum { TAG_RESULT = 101, TAG_DONE = 102 };

typedef struct world {
  int rank, size;
  const dsl_mpi_transport *mpi;   /* NULL in a single process */
} world;

/* MPI starts lazily, on the first campaign of a process that mpirun
** launched: plain scripts never load or initialise MPI. */
static ds_status world_get(int want_mpi, world *w, ds_error *err) {
  w->rank = 0;
  w->size = 1;
  w->mpi = NULL;
  if (!want_mpi || !dsl_mpi_launched()) return DS_OK;
  const dsl_mpi_transport *t = dsl_mpi_transport_get(err);
  if (!t) return err->status;
  char msg[256];
  if (t->start(&w->rank, &w->size, msg, sizeof msg)) return ds_fail(err, DS_EIO, "%s", msg);
  w->mpi = t;
  return DS_OK;
}

/* Rank 0's status (and message) reaches every rank, so they fail together. */
static ds_status world_agree(const world *w, ds_status st, ds_error *err) {
  if (w->size > 1) {
    int code = (int)st;
    w->mpi->bcast(&code, sizeof code, 0);
    if (code) {
      char msg[DS_ERROR_MAX];
      if (w->rank == 0) snprintf(msg, sizeof msg, "%s", err->message);
      w->mpi->bcast(msg, sizeof msg, 0);
      if (w->rank != 0) ds_fail(err, (ds_status)code, "%s", msg);
    }
    return (ds_status)code;
  }
  return st;
}

/* ------------------------------------------------------------ collecting */

/* Moves a finished run into the result (rank 0 or single process). */
static void absorb(dsl_campaign_result *r, size_t run, const double *inputs, dsl_run_estimate *est) {
  if (r->finished[run]) {          /* cannot happen: each index is handed out once */
    for (size_t e = 0; e < r->nestimators; e++) dsl_run_estimate_clear(&est[e]);
    return;
  }
  memcpy(&r->inputs[run * r->ninputs], inputs, r->ninputs * sizeof *inputs);
  int failed = 0;
  for (size_t e = 0; e < r->nestimators; e++) {
    r->est[run * r->nestimators + e] = est[e];
    memset(&est[e], 0, sizeof est[e]);
    failed |= r->est[run * r->nestimators + e].status != DS_OK;
  }
  r->finished[run] = 1;
  r->nfinished++;
  r->computed++;
  r->nfailed += (size_t)failed;
}

typedef struct collector {
  dsl_campaign_result *r;
  dsl_store *store;
  ds_status st;               /* first store error */
  ds_error err;
  int in_txn;
  double last_commit;
  size_t pending;             /* runs written in the open transaction */
  size_t kept;                /* runs safely in the store: resumed plus committed */
} collector;

static void collect_one(collector *c, size_t run, double *inputs, dsl_run_estimate *est, double seconds) {
  dsl_campaign_result *r = c->r;
  absorb(r, run, inputs, est);
  if (c->store && !c->st) {
    if (!c->in_txn) {
      c->st = dsl_store_begin(c->store, &c->err);
      c->in_txn = !c->st;
    }
    if (!c->st) c->st = dsl_store_put(c->store, r, run, seconds, &c->err);
    if (!c->st) c->pending++;
  }
}

/* Commits the open transaction, at most every 0.2 s unless forced: runs
** that finish close together share a commit (each costs a WAL write), and
** a kill loses at most the last 0.2 s of work. */
static void collect_commit(collector *c, int force) {
  double t = now_seconds();
  if (c->in_txn && (force || t - c->last_commit >= 0.2)) {
    c->last_commit = t;
    ds_status st = dsl_store_commit(c->store, &c->err);
    if (st && !c->st) c->st = st;
    if (!st) c->kept += c->pending;
    c->pending = 0;
    c->in_txn = 0;
  }
}

/* Rank 0: receives whatever the other ranks have sent; returns the number
** of DONE messages seen. */
static int mpi_poll(const world *w, collector *c, size_t nest, int *interrupted) {
  int done = 0;
  for (;;) {
    int source = 0, tag = 0;
    size_t count = 0;
    if (!w->mpi->probe(&source, &tag, &count)) break;
    unsigned char *buf = malloc(count ? count : 1);
    if (!buf) {
      /* cannot drop the message; receive into nothing is impossible */
      buf = NULL;
      break;
    }
    w->mpi->recv(buf, count, source, tag);
    if (tag == TAG_DONE) {
      done++;
      if (count >= 1 && buf[0]) *interrupted = 1;
    } else {
      dsl_reader rd = { buf, count, 0 };
      size_t run;
      double seconds;
      double *inputs = malloc((c->r->ninputs ? c->r->ninputs : 1) * sizeof *inputs);
      dsl_run_estimate *est = calloc(nest ? nest : 1, sizeof *est);
      if (inputs && est && dsl_wire_get_run(&rd, &run, c->r->ninputs, inputs, nest, est, &seconds) && run < c->r->runs)
        collect_one(c, run, inputs, est, seconds);
      else if (!c->st)
        c->st = ds_fail(&c->err, DS_ENOMEM, "a result sent by rank %d could not be decoded", source);
      if (est)
        for (size_t e = 0; e < nest; e++) dsl_run_estimate_clear(&est[e]);
      free(est);
      free(inputs);
    }
    free(buf);
  }
  return done;
}

/* Rank 0 sends every finished run to all ranks; the others rebuild the
** result from it, so all ranks continue with identical results. */
static ds_status mpi_share_result(const world *w, dsl_campaign_result *r, int *interrupted, ds_error *err) {
  ds_buf b = { 0 };
  ds_status st = DS_OK;
  uint64_t len = 0;
  if (w->rank == 0) {
    dsl_wire_put_u64(&b, (uint64_t)*interrupted);
    dsl_wire_put_u64(&b, r->computed);
    for (size_t run = 0; run < r->runs; run++)
      if (r->finished[run])
        dsl_wire_put_run(&b, run, r->ninputs, &r->inputs[run * r->ninputs], r->nestimators,
                         &r->est[run * r->nestimators], 0.0);
    len = b.oom ? UINT64_MAX : b.len;
  }
  w->mpi->bcast(&len, sizeof len, 0);
  if (len == UINT64_MAX) {
    st = ds_fail(err, DS_ENOMEM, "out of memory sharing the campaign's results between MPI ranks");
    goto cleanup;
  }
  /* a rank that cannot hold the results cannot take part in the collective
  ** broadcast either, and leaving it would hang the others: abort, as for
  ** the run lists */
  if (w->rank != 0 && !(b.data = malloc(len ? len : 1))) abort();
  if (w->mpi->bcast(b.data, (size_t)len, 0)) {
    st = ds_fail(err, DS_EIO, "MPI broadcast of the campaign's results failed");
    goto cleanup;
  }
  if (w->rank != 0) {
    dsl_reader rd = { (const unsigned char *)b.data, (size_t)len, 0 };
    uint64_t flag = 0, computed = 0;
    dsl_wire_get_u64(&rd, &flag);
    dsl_wire_get_u64(&rd, &computed);
    *interrupted = (int)flag;
    while (rd.pos < rd.len) {
      size_t run;
      double seconds;
      double *inputs = malloc((r->ninputs ? r->ninputs : 1) * sizeof *inputs);
      dsl_run_estimate *est = calloc(r->nestimators ? r->nestimators : 1, sizeof *est);
      int ok = inputs && est && dsl_wire_get_run(&rd, &run, r->ninputs, inputs, r->nestimators, est, &seconds) &&
               run < r->runs;
      if (ok) absorb(r, run, inputs, est);
      if (est)
        for (size_t e = 0; e < r->nestimators; e++) dsl_run_estimate_clear(&est[e]);
      free(est);
      free(inputs);
      if (!ok) {
        st = ds_fail(err, DS_EPARSE, "the results broadcast by rank 0 could not be decoded");
        break;
      }
    }
    r->computed = (size_t)computed;
    r->resumed = r->nfinished - r->computed;
  }
cleanup:
  ds_buf_free(&b);
  return st;
}

/* ----------------------------------------------------------------- run */

static int default_threads(int ranks) {
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  if (n < 1) n = 1;
  /* ranks sharing a machine share its cores */
  const char *local = getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
  long per = local ? atol(local) : 1;
  if (ranks > 1 && per > 1) n = n / per > 0 ? n / per : 1;
  return (int)n;
}

static ds_status fill_shape(const dsl_campaign_spec *spec, dsl_campaign_result *r, ds_error *err) {
  for (size_t e = 0; e < spec->nestimators; e++) {
    const sid_method *m = spec->estimators[e].method;
    char d[512] = "";
    if (m->ops->describe) m->ops->describe(m, d, sizeof d);
    snprintf(r->estimator_name[e], sizeof r->estimator_name[e], "%s", spec->estimators[e].name);
    snprintf(r->estimator_method[e], sizeof r->estimator_method[e], "%s", m->ops->name);
    r->estimator_model[e] = strdup(d);
    if (!r->estimator_model[e]) return ds_fail(err, DS_ENOMEM, "out of memory");
  }
  for (size_t i = 0; i < spec->npoint_fields; i++)
    snprintf(r->input_name[i], sizeof r->input_name[i], "%s", spec->point_fields[i]);
  for (size_t v = 0; v < spec->nvary; v++)
    snprintf(r->input_name[spec->npoint_fields + v], sizeof r->input_name[0], "%s", spec->vary[v].field);
  r->seed = spec->seed;
  return DS_OK;
}

ds_status dsl_campaign_run(const dsl_campaign_spec *spec, const dsl_campaign_options *opt_in,
                           dsl_campaign_result **out, ds_error *err) {
  dsl_campaign_options opt;
  if (opt_in)
    opt = *opt_in;
  else
    dsl_campaign_options_init(&opt);
  *out = NULL;
  double t0 = now_seconds();
  dsl_campaign_result *r = NULL;
  dsl_store *store = NULL;
  size_t *todo = NULL, *mine = NULL;
  pthread_t *threads = NULL;
  int nthreads = 0, started = 0;
  char *json = NULL;
  uint64_t hash = 0;
  engine E;
  memset(&E, 0, sizeof E);
  pthread_mutex_init(&E.mu, NULL);
  pthread_cond_init(&E.cv, NULL);
  collector c;
  memset(&c, 0, sizeof c);
  world w;

  ds_status st = check_spec(spec, err);
  if (!st) st = dsl_campaign_canonical(spec, &json, &hash, err);
  if (st) goto cleanup;
  if ((st = world_get(opt.mpi, &w, err))) goto cleanup;
  size_t ninputs = spec->npoint_fields + spec->nvary;
  r = dsl_campaign_result_new(spec->runs, spec->nestimators, ninputs);
  todo = malloc(spec->runs * sizeof *todo);
  if (!r || !todo) {
    st = ds_fail(err, DS_ENOMEM, "out of memory for a campaign of %zu runs", spec->runs);
    goto cleanup;
  }
  if ((st = fill_shape(spec, r, err))) goto cleanup;
  snprintf(r->spec_hash, sizeof r->spec_hash, "%016llx", (unsigned long long)hash);
  r->spec_json = json;
  json = NULL;
  nthreads = opt.threads > 0 ? opt.threads : default_threads(w.size);
  r->threads = nthreads;
  r->ranks = w.size;

  /* rank 0 opens the store and learns which runs are already finished */
  ds_status st0 = DS_OK;
  if (w.rank == 0 && opt.store) {
    st0 = dsl_store_open(opt.store, r->spec_json, hash, r, nthreads, w.size, &store, err);
    if (!st0) st0 = dsl_store_load(store, r, err);
    if (!st0) st0 = dsl_store_start(store, err);   /* the first write: after every check */
  }
  if ((st = world_agree(&w, st0, err))) goto cleanup;
  size_t ntodo = 0;
  for (size_t i = 0; i < spec->runs; i++)
    if (!r->finished[i]) todo[ntodo++] = i;
  if (w.size > 1) {
    uint64_t n64 = ntodo;
    w.mpi->bcast(&n64, sizeof n64, 0);
    ntodo = (size_t)n64;
    uint64_t *t64 = malloc((ntodo ? ntodo : 1) * sizeof *t64);
    /* an allocation failure here would deadlock the other ranks; a
    ** campaign too large for a few bytes per run cannot run anyway */
    if (!t64) abort();
    for (size_t i = 0; w.rank == 0 && i < ntodo; i++) t64[i] = todo[i];
    w.mpi->bcast(t64, ntodo * sizeof *t64, 0);
    for (size_t i = 0; i < ntodo; i++) todo[i] = (size_t)t64[i];
    free(t64);
  }
  /* this rank's share: every size-th run of the list, so ranks start on
  ** neighbouring runs and finish together when run times drift */
  mine = malloc((ntodo ? ntodo : 1) * sizeof *mine);
  if (!mine) abort();
  size_t nmine = 0;
  for (size_t k = (size_t)w.rank; k < ntodo; k += (size_t)w.size) mine[nmine++] = todo[k];

  E.spec = spec;
  E.ninputs = ninputs;
  E.todo = mine;
  E.ntodo = nmine;
  atomic_init(&E.next, 0);
  atomic_init(&E.stop, 0);
  if ((size_t)nthreads > nmine) nthreads = nmine ? (int)nmine : 0;
  threads = calloc(nthreads ? (size_t)nthreads : 1, sizeof *threads);
  if (!threads) abort();
  E.live = nthreads;
  for (int i = 0; i < nthreads; i++) {
    if (pthread_create(&threads[i], NULL, worker_main, &E) != 0) {
      pthread_mutex_lock(&E.mu);
      E.live -= nthreads - i;
      pthread_mutex_unlock(&E.mu);
      if (i == 0) {
        E.fatal = ds_fail(&E.fatal_err, DS_ENOMEM, "could not start a worker thread");
      }
      break;
    }
    started++;
  }

  progress pg = { opt.progress && w.rank == 0 && isatty(2), now_seconds(), 0, spec->runs };
  c.r = r;
  c.store = store;
  c.kept = r->nfinished;   /* the runs read back from the store */
  int remote_done = 0, interrupted = 0;
  for (;;) {
    pthread_mutex_lock(&E.mu);
    if (!E.head && E.live > 0) {
      struct timespec ts;
      clock_gettime(CLOCK_REALTIME, &ts);
      long wait_ns = w.size > 1 ? 2000000L : 100000000L;  /* poll MPI often */
      ts.tv_nsec += wait_ns;
      if (ts.tv_nsec >= 1000000000L) ts.tv_sec++, ts.tv_nsec -= 1000000000L;
      pthread_cond_timedwait(&E.cv, &E.mu, &ts);
    }
    run_msg *list = E.head;
    E.head = E.tail = NULL;
    int live = E.live;
    pthread_mutex_unlock(&E.mu);
    for (run_msg *m = list; m;) {
      run_msg *next = m->next;
      if (m->interrupted) {
        interrupted = 1;
      } else if (w.rank == 0) {
        collect_one(&c, m->run, m->inputs, m->est, m->seconds);
      }
      else {
        ds_buf b = { 0 };
        dsl_wire_put_run(&b, m->run, ninputs, m->inputs, spec->nestimators, m->est, m->seconds);
        /* a lost result would make rank 0 wait forever */
        if (b.oom || w.mpi->send(b.data, b.len, 0, TAG_RESULT)) abort();
        ds_buf_free(&b);
      }
      msg_free(m, spec->nestimators);
      m = next;
    }
    if (c.st) atomic_store(&E.stop, 1);
    if (w.rank == 0) collect_commit(&c, 0);
    if (w.size > 1 && w.rank == 0) {
      remote_done += mpi_poll(&w, &c, spec->nestimators, &interrupted);
      collect_commit(&c, 0);
    }
    progress_draw(&pg, r, 0);
    if (live == 0 && !list) {
      pthread_mutex_lock(&E.mu);
      int empty = E.head == NULL;
      pthread_mutex_unlock(&E.mu);
      if (!empty) continue;
      if (w.size == 1 || w.rank != 0 || remote_done == w.size - 1) break;
      struct timespec nap = { 0, 1000000L };   /* waiting for other ranks only */
      nanosleep(&nap, NULL);
    }
  }
  for (int i = 0; i < started; i++) pthread_join(threads[i], NULL);
  collect_commit(&c, 1);
  if (ds_interrupt_pending() && r->nfinished < spec->runs) interrupted = 1;
  if (w.size > 1 && w.rank != 0) {
    unsigned char flag = (unsigned char)interrupted;
    if (w.mpi->send(&flag, 1, 0, TAG_DONE)) abort();
  }
  progress_draw(&pg, r, 1);
  /* errors that stop the campaign: a worker could not start, the store
  ** failed; the finished runs are committed either way */
  ds_status st1 = E.fatal ? E.fatal : c.st;
  if (st1 && w.rank == 0) {
    if (E.fatal)
      ds_fail(err, st1, "%s", E.fatal_err.message);
    else   /* the store failed (disk full, file-size limit): say what is safe */
      ds_fail(err, st1, "%s. %zu of %zu runs are finished and kept in '%s'; run the same campaign again to resume "
              "from them", c.err.message, c.kept, spec->runs, opt.store);
  }
  if ((st = world_agree(&w, st1, err))) goto cleanup;
  if (w.size > 1 && (st = mpi_share_result(&w, r, &interrupted, err))) goto cleanup;
  r->interrupted = interrupted;
  r->seconds = now_seconds() - t0;
  *out = r;
  r = NULL;
cleanup:
  dsl_store_close(store);
  dsl_campaign_result_free(r);
  for (run_msg *m = E.head; m;) {
    run_msg *next = m->next;
    msg_free(m, spec->nestimators);
    m = next;
  }
  pthread_mutex_destroy(&E.mu);
  pthread_cond_destroy(&E.cv);
  free(threads);
  free(todo);
  free(mine);
  free(json);
  return st;
}

int dsl_campaign_mpi_rank_from_env(void) {
  const char *v = getenv("OMPI_COMM_WORLD_RANK");
  if (!v) v = getenv("PMIX_RANK");
  if (!v) v = getenv("PMI_RANK");
  return v ? atoi(v) : 0;
}
