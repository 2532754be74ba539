/*
** l_campaign.c — the campaign binding (l_campaign.h):
**
**   local mc = campaign.monte_carlo{ facility, body, aero, runs, seed, vary,
**                                    estimator | estimators, [points, kind] }
**   local res = mc:run{ threads = 2, store = "fo.sqlite", progress = true }
**   res:summary(), res.Cmq, res:values("Cmq"), res.inputs.mean_alpha,
**   res:inputs(), res.failures, res:estimates(i), #res, res.<estimator>
**   campaign.open("fo.sqlite")
**
** The campaign object holds a C spec (campaign.h) whose facility, body,
** aero and estimator pointers are borrowed from Lua objects kept alive in
** its user value. Running it is all C; this file only converts.
*/
#include "l_campaign.h"

#include <fcntl.h>
#include <lauxlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "argcheck.h"
#include "dynstab_config.h"
#include "interrupt.h"
#include "l_dist.h"
#include "l_estimate.h"
#include "l_facility.h"
#include "l_method.h"
#include "l_model.h"
#include "store.h"

/* ----------------------------------------------------------- campaign */

typedef struct l_campaign {
  dsl_campaign_spec spec;
  dsl_vary *vary;
  dsl_campaign_estimator *est;
  char **point_fields;
  double *point_values;
  char kind[32];
  char *extra;
} l_campaign;   /* user value 1: { facility, body, aero, estimators... } */

static int l_campaign_gc(lua_State *L) {
  l_campaign *c = luaL_checkudata(L, 1, DSL_CAMPAIGN);
  free(c->vary);
  free(c->est);
  if (c->point_fields)
    for (size_t i = 0; i < c->spec.npoint_fields; i++) free(c->point_fields[i]);
  free(c->point_fields);
  free(c->point_values);
  free(c->extra);
  memset(c, 0, sizeof *c);
  return 0;
}

static l_campaign *check_campaign(lua_State *L, int idx, const char *fname) {
  l_campaign *c = dsl_check_object(L, idx, DSL_CAMPAIGN, fname, "a campaign (campaign.monte_carlo{...})");
  if (!c->spec.facility) dsl_error(L, fname, "the campaign has been closed");
  return c;
}

/* Anchors the value on top of the stack in the anchor table at `anchor`
** (keeps the Lua object alive as long as the campaign) and pops it. */
static void anchor_top(lua_State *L, int anchor) {
  lua_rawseti(L, anchor, (lua_Integer)lua_rawlen(L, anchor) + 1);
}

static void read_estimators(lua_State *L, l_campaign *c, int args, int anchor, const char *fname) {
  int has_one = dsl_has_field(L, args, "estimator"), has_many = dsl_has_field(L, args, "estimators");
  if (has_one && has_many) dsl_error(L, fname, "give either 'estimator' or 'estimators', not both");
  if (!has_one && !has_many)
    dsl_error(L, fname, "field 'estimator' is required (e.g. estimator = sid.method.regression(\"Cm ~ 1 + alpha + qhat\"))");
  if (has_one) {
    dsl_push_field(L, args, "estimator");                  /* ... m */
    const sid_method *m = dsl_test_method(L, -1);
    if (!m)
      dsl_error(L, fname, "field 'estimator' must be an estimator such as sid.method.regression(...) (got %s)",
                luaL_typename(L, -1));
    c->est = calloc(1, sizeof *c->est);
    if (!c->est) dsl_error(L, fname, "out of memory");
    snprintf(c->est[0].name, sizeof c->est[0].name, "%s", m->ops->name);
    c->est[0].method = m;
    c->spec.nestimators = 1;
    anchor_top(L, anchor);                                 /* ... */
    return;
  }
  if (dsl_push_field(L, args, "estimators") != LUA_TTABLE) /* ... t */
    dsl_error(L, fname, "field 'estimators' must be a table such as { a = sid.method.regression(...), ... } (got %s)",
              luaL_typename(L, -1));
  int t = lua_gettop(L);
  /* names: string keys sorted, or array entries named by their method */
  lua_newtable(L);                                         /* ... t names */
  lua_pushnil(L);
  size_t n = 0;
  while (lua_next(L, t)) {                                 /* ... t names k v */
    lua_pop(L, 1);                                         /* ... t names k */
    lua_pushvalue(L, -1);                                  /* ... t names k k */
    lua_rawseti(L, -3, (lua_Integer)++n);                  /* ... t names k */
  }
  if (n == 0) dsl_error(L, fname, "field 'estimators' is empty");
  c->est = calloc(n, sizeof *c->est);
  if (!c->est) dsl_error(L, fname, "out of memory");
  c->spec.nestimators = n;
  for (size_t i = 1; i <= n; i++) {
    lua_rawgeti(L, -1, (lua_Integer)i);                    /* ... t names k */
    lua_pushvalue(L, -1);                                  /* ... t names k k */
    lua_gettable(L, t);                                    /* ... t names k m */
    const sid_method *m = dsl_test_method(L, -1);
    char key[64];
    if (lua_type(L, -2) == LUA_TSTRING)
      snprintf(key, sizeof key, "%s", lua_tostring(L, -2));
    else
      snprintf(key, sizeof key, "%lld", (long long)lua_tointeger(L, -2));
    if (!m)
      dsl_error(L, fname, "field 'estimators.%s' must be an estimator such as sid.method.regression(...) (got %s)", key,
                luaL_typename(L, -1));
    dsl_campaign_estimator *e = &c->est[i - 1];
    if (lua_type(L, -2) == LUA_TSTRING) {
      if (strlen(key) >= sizeof e->name) dsl_error(L, fname, "estimator name '%s' is too long", key);
      snprintf(e->name, sizeof e->name, "%s", key);
    } else {
      snprintf(e->name, sizeof e->name, "%s", m->ops->name);
    }
    e->method = m;
    anchor_top(L, anchor);                                 /* ... t names k */
    lua_pop(L, 1);                                         /* ... t names */
  }
  lua_pop(L, 2);                                           /* ... */
  /* a stable order: by name (Lua's table traversal order is not) */
  for (size_t i = 1; i < n; i++)
    for (size_t k = i; k > 0 && strcmp(c->est[k - 1].name, c->est[k].name) > 0; k--) {
      dsl_campaign_estimator tmp = c->est[k - 1];
      c->est[k - 1] = c->est[k];
      c->est[k] = tmp;
    }
  for (size_t i = 1; i < n; i++)
    if (!strcmp(c->est[i - 1].name, c->est[i].name))
      dsl_error(L, fname, "two estimators are both named '%s'; name them: estimators = { a = ..., b = ... }",
                c->est[i].name);
}

static void read_vary(lua_State *L, l_campaign *c, int args, const char *fname) {
  if (!dsl_has_field(L, args, "vary")) return;
  if (dsl_push_field(L, args, "vary") != LUA_TTABLE)       /* ... v */
    dsl_error(L, fname, "field 'vary' must be a table such as { mean_alpha = dist.normal(4*deg, 1*deg) } (got %s)",
              luaL_typename(L, -1));
  int v = lua_gettop(L);
  size_t n = 0;
  lua_pushnil(L);
  while (lua_next(L, v)) {                                 /* ... v k x */
    lua_pop(L, 1);
    if (lua_type(L, -1) != LUA_TSTRING)
      dsl_error(L, fname, "field 'vary' must be keyed by facility field names (got a %s key)", luaL_typename(L, -1));
    n++;
  }
  c->vary = calloc(n ? n : 1, sizeof *c->vary);
  if (!c->vary) dsl_error(L, fname, "out of memory");
  size_t i = 0;
  lua_pushnil(L);
  while (lua_next(L, v)) {                                 /* ... v k x */
    const char *field = lua_tostring(L, -2);
    if (strlen(field) >= DSL_FIELD_MAX) dsl_error(L, fname, "vary field name '%s' is too long", field);
    dsl_vary *dv = &c->vary[i++];
    snprintf(dv->field, sizeof dv->field, "%s", field);
    const dsl_dist *d = dsl_test_dist(L, -1);
    if (d) {
      dv->dist = *d;
    } else if (lua_type(L, -1) == LUA_TNUMBER && isfinite(lua_tonumber(L, -1))) {
      dsl_dist_make(&dv->dist, DSL_DIST_FIXED, lua_tonumber(L, -1), 0, 0, 0, NULL);
    } else {
      dsl_error(L, fname, "field 'vary.%s' must be a distribution such as dist.normal(mean, std) or a number (got %s)",
                field, luaL_typename(L, -1));
    }
    lua_pop(L, 1);                                         /* ... v k */
  }
  lua_pop(L, 1);                                           /* ... */
  c->spec.nvary = n;
  /* sorted by field: the order the facility fields are set in is fixed */
  for (size_t a = 1; a < n; a++)
    for (size_t k = a; k > 0 && strcmp(c->vary[k - 1].field, c->vary[k].field) > 0; k--) {
      dsl_vary tmp = c->vary[k - 1];
      c->vary[k - 1] = c->vary[k];
      c->vary[k] = tmp;
    }
}

/* points = { fields = { "mean_alpha", "frequency" }, values = { {a, f}, ... } } */
static size_t read_points(lua_State *L, l_campaign *c, int args, const char *fname) {
  if (!dsl_has_field(L, args, "points")) return 0;
  if (dsl_push_field(L, args, "points") != LUA_TTABLE)     /* ... p */
    dsl_error(L, fname, "field 'points' must be a table { fields = {...}, values = {{...}, ...} } (got %s)",
              luaL_typename(L, -1));
  int p = lua_gettop(L);
  if (lua_getfield(L, p, "fields") != LUA_TTABLE)          /* ... p fields */
    dsl_error(L, fname, "field 'points.fields' must be an array of facility field names");
  size_t nf = (size_t)lua_rawlen(L, -1);
  if (nf == 0) dsl_error(L, fname, "field 'points.fields' is empty");
  c->point_fields = calloc(nf, sizeof *c->point_fields);
  if (!c->point_fields) dsl_error(L, fname, "out of memory");
  c->spec.npoint_fields = nf;
  for (size_t j = 0; j < nf; j++) {
    if (lua_rawgeti(L, -1, (lua_Integer)j + 1) != LUA_TSTRING) /* ... p fields name */
      dsl_error(L, fname, "field 'points.fields[%zu]' must be a field name (got %s)", j + 1, luaL_typename(L, -1));
    if (lua_rawlen(L, -1) >= DSL_FIELD_MAX) dsl_error(L, fname, "field name '%s' is too long", lua_tostring(L, -1));
    c->point_fields[j] = strdup(lua_tostring(L, -1));
    if (!c->point_fields[j]) dsl_error(L, fname, "out of memory");
    lua_pop(L, 1);                                         /* ... p fields */
  }
  lua_pop(L, 1);                                           /* ... p */
  if (lua_getfield(L, p, "values") != LUA_TTABLE)          /* ... p values */
    dsl_error(L, fname, "field 'points.values' must be an array of rows, one per run");
  size_t nr = (size_t)lua_rawlen(L, -1);
  if (nr == 0) dsl_error(L, fname, "field 'points.values' is empty");
  c->point_values = malloc(nr * nf * sizeof *c->point_values);
  if (!c->point_values) dsl_error(L, fname, "out of memory");
  for (size_t i = 0; i < nr; i++) {
    if (lua_rawgeti(L, -1, (lua_Integer)i + 1) != LUA_TTABLE) /* ... p values row */
      dsl_error(L, fname, "field 'points.values[%zu]' must be an array of %zu numbers", i + 1, nf);
    if ((size_t)lua_rawlen(L, -1) != nf)
      dsl_error(L, fname, "field 'points.values[%zu]' has %zu values; 'points.fields' names %zu", i + 1,
                (size_t)lua_rawlen(L, -1), nf);
    for (size_t j = 0; j < nf; j++) {
      lua_rawgeti(L, -1, (lua_Integer)j + 1);              /* ... p values row x */
      if (lua_type(L, -1) != LUA_TNUMBER || !isfinite(lua_tonumber(L, -1)))
        dsl_error(L, fname, "field 'points.values[%zu][%zu]' must be a finite number (got %s)", i + 1, j + 1,
                  luaL_typename(L, -1));
      c->point_values[i * nf + j] = lua_tonumber(L, -1);
      lua_pop(L, 1);                                       /* ... p values row */
    }
    lua_pop(L, 1);                                         /* ... p values */
  }
  lua_pop(L, 2);                                           /* ... */
  c->spec.point_fields = (const char *const *)c->point_fields;
  c->spec.point_values = c->point_values;
  return nr;
}

static const char *const campaign_fields[] = {
  "facility", "body", "aero", "runs", "seed", "vary", "estimator", "estimators", "points", "kind", "extra", NULL,
};

/* campaign.monte_carlo{...} */
static int l_campaign_monte_carlo(lua_State *L) {
  const char *fname = "campaign.monte_carlo";
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, campaign_fields);
  lua_settop(L, 1);
  l_campaign *c = lua_newuserdatauv(L, sizeof *c, 1);      /* args c */
  memset(c, 0, sizeof *c);
  luaL_setmetatable(L, DSL_CAMPAIGN);
  lua_newtable(L);                                         /* args c anchor */
  lua_pushvalue(L, -1);                                    /* args c anchor anchor */
  lua_setiuservalue(L, 2, 1);                              /* args c anchor */
  int anchor = 3;

  if (dsl_push_field(L, 1, "facility") == LUA_TNIL)        /* args c anchor f */
    dsl_error(L, fname, "field 'facility' is required (e.g. facility = facility.tdt_fo{...})");
  if (!luaL_testudata(L, -1, DSL_FACILITY))
    dsl_error(L, fname, "field 'facility' must be a facility such as facility.tdt_fo{...} (got %s)", luaL_typename(L, -1));
  const ds_facility *fac = dsl_check_facility(L, lua_gettop(L), fname, "field 'facility'");
  anchor_top(L, anchor);                                   /* args c anchor */

  if (dsl_push_field(L, 1, "body") == LUA_TNIL)            /* args c anchor b */
    dsl_error(L, fname, "field 'body' is required (a model.body{...})");
  if (!luaL_testudata(L, -1, DSL_BODY))
    dsl_error(L, fname, "field 'body' must be a model.body{...} (got %s)", luaL_typename(L, -1));
  c->spec.body = dsl_check_body(L, lua_gettop(L), fname, "field 'body'");
  anchor_top(L, anchor);                                   /* args c anchor */

  if (dsl_push_field(L, 1, "aero") == LUA_TNIL)            /* args c anchor a */
    dsl_error(L, fname, "field 'aero' is required (the truth aerodynamics, e.g. aero.linear{...})");
  c->spec.aero = dsl_test_aero(L, -1);
  if (!c->spec.aero)
    dsl_error(L, fname, "field 'aero' must be an aerodynamic model such as aero.linear{...} (got %s)",
              luaL_typename(L, -1));
  anchor_top(L, anchor);                                   /* args c anchor */

  read_estimators(L, c, 1, anchor, fname);
  read_vary(L, c, 1, fname);
  size_t npoints = read_points(L, c, 1, fname);
  lua_Integer runs = dsl_get_integer(L, 1, fname, "runs", (lua_Integer)npoints, npoints ? 0 : DSL_REQUIRED);
  if (runs < 1) dsl_error(L, fname, "field 'runs' must be at least 1 (got %lld)", (long long)runs);
  if (npoints && (size_t)runs != npoints)
    dsl_error(L, fname, "field 'runs' is %lld but 'points.values' has %zu rows (one per run)", (long long)runs, npoints);
  lua_Integer seed = dsl_get_integer(L, 1, fname, "seed", 1, 0);
  if (seed < 0) dsl_error(L, fname, "field 'seed' must not be negative (got %lld)", (long long)seed);
  const char *kind = dsl_get_string(L, 1, fname, "kind", "monte_carlo", 0);
  snprintf(c->kind, sizeof c->kind, "%s", kind);
  const char *extra = dsl_get_string(L, 1, fname, "extra", NULL, 0);
  if (extra && !(c->extra = strdup(extra))) dsl_error(L, fname, "out of memory");

  c->spec.kind = c->kind;
  c->spec.facility = fac;
  c->spec.runs = (size_t)runs;
  c->spec.seed = (uint64_t)seed;
  c->spec.vary = c->vary;
  c->spec.estimators = c->est;
  c->spec.extra = c->extra;
  /* check the fields now, not after the user has waited for the first run */
  for (size_t i = 0; i < c->spec.npoint_fields + c->spec.nvary; i++) {
    const char *field = i < c->spec.npoint_fields ? c->point_fields[i] : c->vary[i - c->spec.npoint_fields].field;
    double v;
    ds_error err;
    ds_error_clear(&err);
    if (ds_facility_get(fac, field, &v, &err) != DS_OK) {
      char list[600] = "";
      size_t len = 0;
      const char *p;
      for (size_t k = 0; (p = ds_facility_field_name(fac->ops, k)) != NULL && len + 40 < sizeof list; k++)
        len += (size_t)snprintf(list + len, sizeof list - len, "%s%s", len ? ", " : "", p);
      dsl_error(L, fname, "field '%s.%s': %s (the %s facility's fields: %s; noise as noise.<source>[.<param>])",
                i < c->spec.npoint_fields ? "points.fields" : "vary", field,
                err.message[0] ? err.message : "no such field", fac->ops->name, list);
    }
  }
  dsl_facility_warn(L, fac, c->spec.body, fname);   /* at the base point: Mach, Re, k */
  lua_settop(L, 2);                                        /* args c */
  return 1;
}

static int l_campaign_tostring(lua_State *L) {
  l_campaign *c = luaL_checkudata(L, 1, DSL_CAMPAIGN);
  if (!c->spec.facility) return lua_pushliteral(L, "campaign (closed)"), 1;
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  char line[640];
  snprintf(line, sizeof line, "campaign.%s: %zu runs of %s, seed %llu", c->kind, c->spec.runs,
           c->spec.facility->ops->name, (unsigned long long)c->spec.seed);
  luaL_addstring(&b, line);
  if (c->spec.npoint_fields) {
    snprintf(line, sizeof line, "\n  design points over");
    luaL_addstring(&b, line);
    for (size_t j = 0; j < c->spec.npoint_fields; j++) {
      luaL_addchar(&b, ' ');
      luaL_addstring(&b, c->point_fields[j]);
    }
  }
  for (size_t i = 0; i < c->spec.nvary; i++) {
    char d[256];
    dsl_dist_describe(&c->vary[i].dist, 0, d, sizeof d);
    snprintf(line, sizeof line, "\n  vary %s ~ %s", c->vary[i].field, d);
    luaL_addstring(&b, line);
  }
  for (size_t e = 0; e < c->spec.nestimators; e++) {
    char d[512] = "";
    const sid_method *m = c->est[e].method;
    if (m->ops->describe) m->ops->describe(m, d, sizeof d);
    snprintf(line, sizeof line, "\n  estimator %s: %s", c->est[e].name, d[0] ? d : m->ops->name);
    luaL_addstring(&b, line);
  }
  luaL_pushresult(&b);
  return 1;
}

static const char *const run_fields[] = { "threads", "store", "progress", "mpi", NULL };

static void note_failures(const dsl_campaign_result *r) {
  /* under MPI every rank holds the result; one note is enough */
  if (!r->nfailed || dsl_campaign_mpi_rank_from_env() != 0) return;
  for (size_t run = 0; run < r->runs; run++) {
    if (!r->finished[run]) continue;
    for (size_t e = 0; e < r->nestimators; e++) {
      const dsl_run_estimate *re = &r->est[run * r->nestimators + e];
      if (!re->status) continue;
      fprintf(stderr, "campaign: %zu of %zu runs failed (listed in res.failures); first, run %zu: %s\n", r->nfailed,
              r->nfinished, run + 1, re->reason ? re->reason : "?");
      return;
    }
  }
}

/* mc:run{ threads = N, store = "file.sqlite", progress = true, mpi = true } */
static int l_campaign_run(lua_State *L) {
  const char *fname = "mc:run";
  l_campaign *c = check_campaign(L, 1, fname);
  dsl_campaign_options o;
  dsl_campaign_options_init(&o);
  if (!lua_isnoneornil(L, 2)) {
    dsl_check_table(L, 2, fname);
    dsl_check_known_fields(L, 2, fname, run_fields);
    lua_Integer th = dsl_get_integer(L, 2, fname, "threads", 0, 0);
    if (th < 0 || th > 4096) dsl_error(L, fname, "field 'threads' must be between 1 and 4096 (got %lld)", (long long)th);
    o.threads = (int)th;
    o.store = dsl_get_string(L, 2, fname, "store", NULL, 0);
    o.progress = dsl_get_boolean(L, 2, fname, "progress", 1);
    o.mpi = dsl_get_boolean(L, 2, fname, "mpi", 1);
  }
  dsl_campaign_result **slot = dsl_new_campaign_result(L);   /* ... res (empty until run) */
  ds_error err;
  ds_error_clear(&err);
  if (dsl_campaign_run(&c->spec, &o, slot, &err)) dsl_raise(L, fname, &err);
  dsl_campaign_result *r = *slot;
  if (r->interrupted) {
    size_t done = r->nfinished, total = r->runs;
    dsl_campaign_result_free(r);
    *slot = NULL;
    /* The campaign has handled this Ctrl-C. The host's SIGINT hook would
    ** otherwise fire at the next call (the error handler itself) and replace
    ** the message below by a bare "interrupted!"; take the interrupt over as
    ** the hook would (hook off, flag cleared) and say what was kept. */
    if (ds_interrupt_pending() && lua_gethook(L)) {
      lua_sethook(L, NULL, 0, 0);
      ds_interrupt_clear();
    }
    if (o.store)
      dsl_error(L, fname, "interrupted: %zu of %zu runs finished and are kept in '%s'; run again to resume", done, total,
                o.store);
    dsl_error(L, fname, "interrupted after %zu of %zu runs (give store = \"file.sqlite\" to keep runs across sessions)",
              done, total);
  }
  note_failures(r);
  return 1;
}

static int l_campaign_index(lua_State *L) {
  l_campaign *c = check_campaign(L, 1, "campaign");
  const char *k = dsl_index_key(L, 2);
  if (!k) return 0;                                   /* nil */
  if (!strcmp(k, "runs")) return lua_pushinteger(L, (lua_Integer)c->spec.runs), 1;
  if (!strcmp(k, "seed")) return lua_pushinteger(L, (lua_Integer)c->spec.seed), 1;
  if (!strcmp(k, "kind")) return lua_pushstring(L, c->kind), 1;
  if (!strcmp(k, "spec")) {
    char *json = NULL;
    uint64_t h;
    ds_error err;
    if (dsl_campaign_canonical(&c->spec, &json, &h, &err)) dsl_raise(L, "campaign.spec", &err);
    lua_pushstring(L, json);
    free(json);
    return 1;
  }
  luaL_getmetafield(L, 1, "methods");                      /* c k methods */
  lua_getfield(L, -1, k);                                  /* c k methods fn|nil */
  return 1;
}

/* ------------------------------------------------------------- results */

typedef struct l_result {
  dsl_campaign_result *r;
  int owner;               /* frees r; views share it through user value 1 */
  int est;                 /* estimator of a view, or -1 */
} l_result;

dsl_campaign_result **dsl_new_campaign_result(lua_State *L) {
  l_result *u = lua_newuserdatauv(L, sizeof *u, 1);        /* res */
  u->r = NULL;
  u->owner = 1;
  u->est = -1;
  luaL_setmetatable(L, DSL_CAMPAIGN_RESULT);
  return &u->r;
}

static l_result *check_result(lua_State *L, int idx, const char *fname) {
  l_result *u = dsl_check_object(L, idx, DSL_CAMPAIGN_RESULT, fname, "a campaign result");
  if (!u->r) dsl_error(L, fname, "the campaign result has been closed");
  return u;
}

const dsl_campaign_result *dsl_check_campaign_result(lua_State *L, int idx, const char *fname) {
  return check_result(L, idx, fname)->r;
}

static int l_campaign_result_gc(lua_State *L) {
  l_result *u = luaL_checkudata(L, 1, DSL_CAMPAIGN_RESULT);
  if (u->owner) dsl_campaign_result_free(u->r);
  u->r = NULL;
  return 0;
}

static void push_names(lua_State *L, const dsl_campaign_result *r) {
  lua_createtable(L, (int)r->nestimators, 0);
  for (size_t e = 0; e < r->nestimators; e++) {
    lua_pushstring(L, r->estimator_name[e]);
    lua_rawseti(L, -2, (lua_Integer)e + 1);
  }
}

/* The estimator a call addresses: a view's, the only one, or an error. */
static size_t pick_estimator(lua_State *L, const l_result *u, const char *fname, const char *what) {
  if (u->est >= 0) return (size_t)u->est;
  if (u->r->nestimators == 1) return 0;
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  for (size_t e = 0; e < u->r->nestimators; e++) {
    if (e) luaL_addstring(&b, ", ");
    luaL_addstring(&b, u->r->estimator_name[e]);
  }
  luaL_pushresult(&b);
  dsl_error(L, fname, "the campaign has several estimators (%s): name one, as in res.%s.%s", lua_tostring(L, -1),
            u->r->estimator_name[0], what);
}

/* Parameter index in run `run` by derivative or regressor name, or -1. */
static int find_param(const dsl_run_estimate *re, const char *name) {
  for (size_t p = 0; p < re->nparams; p++)
    if (!strcmp(re->param[p].name, name)) return (int)p;
  for (size_t p = 0; p < re->nparams; p++)
    if (re->param[p].regressor[0] && !strcmp(re->param[p].regressor, name)) return (int)p;
  return -1;
}

/* 1 when any successful run of estimator e has parameter `name`. */
static int has_param(const dsl_campaign_result *r, size_t e, const char *name) {
  for (size_t run = 0; run < r->runs; run++) {
    const dsl_run_estimate *re = &r->est[run * r->nestimators + e];
    if (r->finished[run] && !re->status && find_param(re, name) >= 0) return 1;
  }
  return 0;
}

/* Pushes the estimates of `name` in run order: NaN where a run failed (or
** did not run); with skip_failed, only the finite values. */
static void push_values(lua_State *L, const dsl_campaign_result *r, size_t e, const char *name, int skip_failed) {
  lua_createtable(L, (int)r->runs, 0);                     /* t */
  lua_Integer k = 0;
  for (size_t run = 0; run < r->runs; run++) {
    const dsl_run_estimate *re = &r->est[run * r->nestimators + e];
    double v = NAN;
    if (r->finished[run] && !re->status) {
      int p = find_param(re, name);
      if (p >= 0) v = re->param[p].value;
    }
    if (skip_failed && !isfinite(v)) continue;
    lua_pushnumber(L, v);                                  /* t v */
    lua_rawseti(L, -2, ++k);                               /* t */
  }
}

static void push_param_list(lua_State *L, const dsl_campaign_result *r, size_t e, char *buf, size_t size) {
  size_t len = 0;
  buf[0] = '\0';
  for (size_t run = 0; run < r->runs; run++) {
    const dsl_run_estimate *re = &r->est[run * r->nestimators + e];
    if (!r->finished[run] || re->status) continue;
    for (size_t p = 0; p < re->nparams && len + 50 < size; p++)
      len += (size_t)snprintf(buf + len, size - len, "%s%s", len ? ", " : "", re->param[p].name);
    break;
  }
  (void)L;
}

/* res:values("Cmq") — the finite estimates of the successful runs. */
static int l_campaign_result_values(lua_State *L) {
  const char *fname = "res:values";
  l_result *u = check_result(L, 1, fname);
  const char *name = dsl_check_string_arg(L, 2, fname, "parameter name");
  size_t e = pick_estimator(L, u, fname, "values(...)");
  if (!has_param(u->r, e, name) && u->r->nfinished > u->r->nfailed) {
    char list[512];
    push_param_list(L, u->r, e, list, sizeof list);
    dsl_error(L, fname, "no parameter '%s' (the estimates have %s)", name, list);
  }
  push_values(L, u->r, e, name, 1);
  return 1;
}

/* The inputs table: res.inputs.mean_alpha is the array of drawn values;
** calling it, res:inputs(), gives one row per run. */
static int l_inputs_call(lua_State *L) {
  /* inputs_tbl res */
  l_result *u = check_result(L, 2, "res:inputs");
  const dsl_campaign_result *r = u->r;
  lua_createtable(L, (int)r->runs, 0);                     /* tbl res rows */
  for (size_t run = 0; run < r->runs; run++) {
    lua_createtable(L, 0, (int)r->ninputs + 2);            /* ... rows row */
    lua_pushinteger(L, (lua_Integer)run + 1);
    lua_setfield(L, -2, "run");
    lua_pushboolean(L, r->finished[run]);
    lua_setfield(L, -2, "finished");
    for (size_t i = 0; i < r->ninputs; i++) {
      lua_pushnumber(L, r->inputs[run * r->ninputs + i]);  /* ... rows row v */
      lua_setfield(L, -2, r->input_name[i]);               /* ... rows row */
    }
    lua_rawseti(L, -2, (lua_Integer)run + 1);              /* tbl res rows */
  }
  return 1;
}

static void push_inputs(lua_State *L, const dsl_campaign_result *r) {
  lua_createtable(L, 0, (int)r->ninputs);                  /* t */
  for (size_t i = 0; i < r->ninputs; i++) {
    lua_createtable(L, (int)r->runs, 0);                   /* t arr */
    for (size_t run = 0; run < r->runs; run++) {
      lua_pushnumber(L, r->inputs[run * r->ninputs + i]);  /* t arr v */
      lua_rawseti(L, -2, (lua_Integer)run + 1);            /* t arr */
    }
    lua_setfield(L, -2, r->input_name[i]);                 /* t */
  }
  lua_newtable(L);                                         /* t mt */
  lua_pushcfunction(L, l_inputs_call);
  lua_setfield(L, -2, "__call");
  lua_setmetatable(L, -2);                                 /* t */
}

static void push_failures(lua_State *L, const l_result *u) {
  const dsl_campaign_result *r = u->r;
  lua_newtable(L);                                         /* t */
  lua_Integer k = 0;
  for (size_t run = 0; run < r->runs; run++) {
    if (!r->finished[run]) continue;
    for (size_t e = 0; e < r->nestimators; e++) {
      if (u->est >= 0 && (size_t)u->est != e) continue;
      const dsl_run_estimate *re = &r->est[run * r->nestimators + e];
      if (!re->status) continue;
      lua_createtable(L, 0, 3);                            /* t f */
      lua_pushinteger(L, (lua_Integer)run + 1);
      lua_setfield(L, -2, "run");
      lua_pushstring(L, re->reason ? re->reason : ds_status_string(re->status));
      lua_setfield(L, -2, "reason");
      lua_pushstring(L, r->estimator_name[e]);
      lua_setfield(L, -2, "estimator");
      lua_rawseti(L, -2, ++k);                             /* t */
    }
  }
}

/* res:estimates(i [, estimator]) — run i's estimate object, or nil and
** the reason when the run failed. */
static int l_campaign_result_estimates(lua_State *L) {
  const char *fname = "res:estimates";
  l_result *u = check_result(L, 1, fname);
  lua_Integer i = dsl_check_integer_arg(L, 2, fname, "run");
  size_t e;
  if (lua_type(L, 3) == LUA_TSTRING) {
    int k = dsl_campaign_result_estimator(u->r, lua_tostring(L, 3));
    if (k < 0) dsl_error(L, fname, "no estimator '%s'", lua_tostring(L, 3));
    e = (size_t)k;
  } else {
    e = pick_estimator(L, u, fname, "estimates(i)");
  }
  if (i < 1 || (size_t)i > u->r->runs)
    dsl_error(L, fname, "run %lld is outside the campaign (1..%zu)", (long long)i, u->r->runs);
  sid_estimate *est = dsl_new_estimate(L, "");        /* ... est (filled below) */
  ds_error err;
  ds_status st = dsl_campaign_result_estimate(u->r, (size_t)i - 1, e, est, &err);
  if (st) {
    lua_pushnil(L);                                   /* ... est nil */
    lua_pushstring(L, err.message);                   /* ... est nil message */
    return 2;
  }
  return 1;
}

/* ------------------------------------------------------------- summary */

static void set_num(lua_State *L, const char *key, double v) {
  if (isnan(v)) return;                                    /* NaN: not available → nil */
  lua_pushnumber(L, v);
  lua_setfield(L, -2, key);
}

static void push_summary(lua_State *L, const l_result *u) {
  const dsl_campaign_result *r = u->r;
  lua_newtable(L);                                         /* rows */
  lua_Integer k = 0;
  for (size_t e = 0; e < r->nestimators; e++) {
    if (u->est >= 0 && (size_t)u->est != e) continue;
    dsl_summary_row *rows = NULL;
    size_t n = 0;
    ds_error err;
    if (dsl_campaign_summary(r, e, &rows, &n, &err)) dsl_raise(L, "res:summary", &err);
    for (size_t i = 0; i < n; i++) {
      const dsl_summary_row *w = &rows[i];
      lua_createtable(L, 0, 16);                           /* rows row */
      lua_pushstring(L, r->estimator_name[e]);
      lua_setfield(L, -2, "estimator");
      lua_pushstring(L, w->name);
      lua_setfield(L, -2, "name");
      set_num(L, "truth", w->truth);
      set_num(L, "mean", w->mean);
      set_num(L, "std", w->std);
      set_num(L, "bias", w->bias);
      set_num(L, "bias_truth", w->bias_rel);
      set_num(L, "rmse", w->rmse);
      set_num(L, "coverage", w->coverage);
      set_num(L, "coverage_colored", w->coverage_colored);
      set_num(L, "std_error", w->mean_std_error);
      set_num(L, "std_error_colored", w->mean_std_error_colored);
      lua_pushinteger(L, (lua_Integer)w->n);
      lua_setfield(L, -2, "n");
      lua_pushinteger(L, (lua_Integer)w->failed);
      lua_setfield(L, -2, "failed");
      lua_rawseti(L, -2, ++k);                             /* rows */
    }
    free(rows);
  }
  luaL_setmetatable(L, DSL_CAMPAIGN_SUMMARY);
}

static int l_campaign_result_summary(lua_State *L) {
  l_result *u = check_result(L, 1, "res:summary");
  push_summary(L, u);
  return 1;
}

/* Columns of the printed and reported summary: key, header, kind. */
static const struct {
  const char *key, *header;
  char kind;   /* 's' string, 'g' number, 'p' percentage, 'i' integer */
} summary_cols[] = {
  { "estimator", "estimator", 's' }, { "name", "param", 's' },     { "truth", "truth", 'g' },
  { "mean", "mean", 'g' },           { "std", "std", 'g' },        { "bias", "bias", 'g' },
  { "bias_truth", "bias/truth", 'p' }, { "rmse", "rmse", 'g' },    { "coverage", "±2σ cover", 'p' },
  { "coverage_colored", "±2σ cover (col)", 'p' }, { "std_error", "mean σ", 'g' },
  { "std_error_colored", "mean σ (col)", 'g' }, { "n", "n", 'i' }, { "failed", "failed", 'i' },
};
enum { NCOLS = sizeof summary_cols / sizeof summary_cols[0] };

/* Which columns carry something: the estimator column only with several
** estimators, the coloured columns only when some estimator computes them. */
static void summary_shown(lua_State *L, int rows, int shown[NCOLS]) {
  lua_Integer n = (lua_Integer)lua_rawlen(L, rows);
  char first[SID_NAME_MAX] = "";
  int several = 0;
  for (int c = 0; c < NCOLS; c++) shown[c] = c != 0 && summary_cols[c].kind != 'p' && summary_cols[c].kind != 'g';
  for (lua_Integer i = 1; i <= n; i++) {
    lua_rawgeti(L, rows, i);                               /* row */
    lua_getfield(L, -1, "estimator");                      /* row est */
    const char *est = lua_tostring(L, -1);
    if (est && !first[0]) snprintf(first, sizeof first, "%s", est);
    else if (est && strcmp(est, first)) several = 1;
    lua_pop(L, 1);                                         /* row */
    for (int c = 1; c < NCOLS; c++) {
      lua_getfield(L, -1, summary_cols[c].key);            /* row v */
      if (!lua_isnil(L, -1)) shown[c] = 1;
      lua_pop(L, 1);                                       /* row */
    }
    lua_pop(L, 1);                                         /* (rows) */
  }
  shown[0] = several;
}

static void format_cell(lua_State *L, int row, int c, char *buf, size_t size) {
  lua_getfield(L, row, summary_cols[c].key);
  buf[0] = '\0';
  if (lua_isnil(L, -1)) {
    snprintf(buf, size, "—");
  } else if (summary_cols[c].kind == 's') {
    snprintf(buf, size, "%s", lua_tostring(L, -1));
  } else if (summary_cols[c].kind == 'i') {
    snprintf(buf, size, "%lld", (long long)lua_tointeger(L, -1));
  } else if (summary_cols[c].kind == 'p') {
    snprintf(buf, size, "%.1f%%", 100.0 * lua_tonumber(L, -1));
  } else {
    snprintf(buf, size, "%.4g", lua_tonumber(L, -1));
  }
  lua_pop(L, 1);
}

/* Display width of UTF-8 text (σ and — are one column each). */
static size_t text_width(const char *s) {
  size_t w = 0;
  for (; *s; s++) w += ((unsigned char)*s & 0xC0) != 0x80;
  return w;
}

/* A growing C string: the rows are read from the Lua stack while the text
** is built, which a luaL_Buffer (itself on the stack) does not allow. */
typedef struct text {
  char *s;
  size_t len, cap;
} text;

static void text_add(text *t, const char *s, size_t n) {
  if (t->len + n + 1 > t->cap) {
    size_t cap = t->cap ? t->cap : 1024;
    while (cap < t->len + n + 1) cap *= 2;
    char *p = realloc(t->s, cap);
    if (!p) return;             /* out of memory: the text is cut short */
    t->s = p;
    t->cap = cap;
  }
  memcpy(t->s + t->len, s, n);
  t->len += n;
  t->s[t->len] = '\0';
}

static void text_pad(text *t, size_t n) {
  for (size_t k = 0; k < n; k++) text_add(t, " ", 1);
}

static int l_summary_tostring(lua_State *L) {
  dsl_check_table(L, 1, "summary");
  lua_settop(L, 1);
  int shown[NCOLS];
  lua_Integer n = (lua_Integer)lua_rawlen(L, 1);
  summary_shown(L, 1, shown);
  lua_settop(L, 1);
  if (n == 0) return lua_pushliteral(L, "campaign summary: no finished run has estimates"), 1;
  size_t width[NCOLS];
  char cell[64];
  for (int c = 0; c < NCOLS; c++) width[c] = text_width(summary_cols[c].header);
  for (lua_Integer i = 1; i <= n; i++) {
    lua_rawgeti(L, 1, i);                                  /* rows row */
    for (int c = 0; c < NCOLS; c++)
      if (shown[c]) {
        format_cell(L, 2, c, cell, sizeof cell);
        if (text_width(cell) > width[c]) width[c] = text_width(cell);
      }
    lua_pop(L, 1);                                         /* rows */
  }
  text t = { 0 };
  for (lua_Integer i = 0; i <= n; i++) {
    if (i > 0) lua_rawgeti(L, 1, i);                       /* rows row */
    int first = 1;
    for (int c = 0; c < NCOLS; c++) {
      if (!shown[c]) continue;
      if (i == 0)
        snprintf(cell, sizeof cell, "%s", summary_cols[c].header);
      else
        format_cell(L, 2, c, cell, sizeof cell);
      if (!first) text_add(&t, "  ", 2);
      size_t pad = width[c] - text_width(cell);
      if (summary_cols[c].kind != 's') text_pad(&t, pad);
      text_add(&t, cell, strlen(cell));
      if (summary_cols[c].kind == 's' && c + 1 < NCOLS) text_pad(&t, pad);
      first = 0;
    }
    if (i > 0) lua_pop(L, 1);                              /* rows */
    if (i < n) text_add(&t, "\n", 1);
  }
  lua_pushstring(L, t.s ? t.s : "");
  free(t.s);
  return 1;
}

/* __report_table: header and rows of cells for report r:table(res:summary()). */
static int l_summary_report_table(lua_State *L) {
  dsl_check_table(L, 1, "summary");
  lua_settop(L, 1);
  int shown[NCOLS];
  summary_shown(L, 1, shown);
  lua_settop(L, 1);
  lua_Integer n = (lua_Integer)lua_rawlen(L, 1);
  lua_newtable(L);                                         /* tbl header */
  int h = 0;
  for (int c = 0; c < NCOLS; c++)
    if (shown[c]) {
      lua_pushstring(L, summary_cols[c].header);
      lua_rawseti(L, 2, ++h);
    }
  lua_createtable(L, (int)n, 0);                           /* tbl header rows */
  for (lua_Integer i = 1; i <= n; i++) {
    lua_rawgeti(L, 1, i);                                  /* tbl header rows row */
    lua_newtable(L);                                       /* tbl header rows row cells */
    int k = 0;
    for (int c = 0; c < NCOLS; c++) {
      if (!shown[c]) continue;
      if (summary_cols[c].kind == 'p') {
        char cell[64];
        format_cell(L, 4, c, cell, sizeof cell);
        lua_pushstring(L, cell);
      } else {
        lua_getfield(L, 4, summary_cols[c].key);
        if (lua_isnil(L, -1)) {
          lua_pop(L, 1);
          lua_pushliteral(L, "—");
        }
      }
      lua_rawseti(L, 5, ++k);
    }
    lua_rawseti(L, 3, i);                                  /* tbl header rows row */
    lua_pop(L, 1);                                         /* tbl header rows */
  }
  return 2;
}

/* ------------------------------------------------------ result object */

static int l_campaign_result_index(lua_State *L) {
  l_result *u = check_result(L, 1, "campaign result");
  const dsl_campaign_result *r = u->r;
  if (lua_type(L, 2) != LUA_TSTRING) return 0;
  const char *k = lua_tostring(L, 2);
  luaL_getmetafield(L, 1, "methods");                      /* res k methods */
  if (lua_getfield(L, -1, k) != LUA_TNIL) return 1;        /* res k methods fn */
  lua_pop(L, 2);                                           /* res k */
  if (!strcmp(k, "inputs")) return push_inputs(L, r), 1;
  if (!strcmp(k, "failures")) return push_failures(L, u), 1;
  if (!strcmp(k, "runs")) return lua_pushinteger(L, (lua_Integer)r->runs), 1;
  if (!strcmp(k, "finished")) return lua_pushinteger(L, (lua_Integer)r->nfinished), 1;
  if (!strcmp(k, "failed")) return lua_pushinteger(L, (lua_Integer)r->nfailed), 1;
  if (!strcmp(k, "computed")) return lua_pushinteger(L, (lua_Integer)r->computed), 1;
  if (!strcmp(k, "resumed")) return lua_pushinteger(L, (lua_Integer)r->resumed), 1;
  if (!strcmp(k, "threads")) return lua_pushinteger(L, r->threads), 1;
  if (!strcmp(k, "ranks")) return lua_pushinteger(L, r->ranks), 1;
  if (!strcmp(k, "seconds")) return lua_pushnumber(L, r->seconds), 1;
  if (!strcmp(k, "seed")) return lua_pushinteger(L, (lua_Integer)r->seed), 1;
  if (!strcmp(k, "spec_hash")) return lua_pushstring(L, r->spec_hash), 1;
  if (!strcmp(k, "spec")) return lua_pushstring(L, r->spec_json ? r->spec_json : ""), 1;
  if (!strcmp(k, "estimators")) return push_names(L, r), 1;
  if (!strcmp(k, "estimator")) {
    if (u->est >= 0) return lua_pushstring(L, r->estimator_name[u->est]), 1;
    if (r->nestimators == 1) return lua_pushstring(L, r->estimator_name[0]), 1;
    return 0;
  }
  if (u->est < 0 && r->nestimators > 1) {
    int e = dsl_campaign_result_estimator(r, k);
    if (e >= 0) {
      l_result *v = lua_newuserdatauv(L, sizeof *v, 1);    /* res k view */
      v->r = u->r;
      v->owner = 0;
      v->est = e;
      lua_pushvalue(L, 1);                                 /* res k view res */
      lua_setiuservalue(L, -2, 1);                         /* res k view */
      luaL_setmetatable(L, DSL_CAMPAIGN_RESULT);
      return 1;
    }
  }
  size_t e = pick_estimator(L, u, "campaign result", k);
  if (has_param(r, e, k) || r->nfinished == r->nfailed) return push_values(L, r, e, k, 0), 1;
  char list[512];
  push_param_list(L, r, e, list, sizeof list);
  dsl_error(L, "campaign result", "no parameter or field '%s' (parameters: %s; fields: inputs, failures, runs, "
            "finished, failed, estimators, seconds)", k, list);
}

static int l_campaign_result_len(lua_State *L) {
  l_result *u = check_result(L, 1, "#res");
  lua_pushinteger(L, (lua_Integer)u->r->runs);
  return 1;
}

static int l_campaign_result_tostring(lua_State *L) {
  l_result *u = luaL_checkudata(L, 1, DSL_CAMPAIGN_RESULT);
  if (!u->r) return lua_pushliteral(L, "campaign result (closed)"), 1;
  const dsl_campaign_result *r = u->r;
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  char line[512];
  snprintf(line, sizeof line, "campaign result: %zu runs, %zu finished, %zu failed", r->runs, r->nfinished, r->nfailed);
  luaL_addstring(&b, line);
  if (!r->computed && r->resumed) {
    snprintf(line, sizeof line, " (all from the store)");
    luaL_addstring(&b, line);
  } else if (r->computed) {
    snprintf(line, sizeof line, " (%zu computed in %.3g s on %d thread%s%s%s, %zu from the store)", r->computed,
             r->seconds, r->threads, r->threads == 1 ? "" : "s", r->ranks > 1 ? " × " : "",
             r->ranks > 1 ? "MPI ranks" : "", r->resumed);
    luaL_addstring(&b, line);
  }
  luaL_addchar(&b, '\n');
  push_summary(L, u);                                      /* res b? summary */
  lua_pushcfunction(L, l_summary_tostring);
  lua_insert(L, -2);
  lua_call(L, 1, 1);                                       /* ... text */
  luaL_addvalue(&b);
  luaL_pushresult(&b);
  return 1;
}

/* campaign.open("fo.sqlite") — a stored campaign's result, without rerunning. */
static int l_campaign_open(lua_State *L) {
  const char *fname = "campaign.open";
  const char *path = dsl_check_string_arg(L, 1, fname, "store file name");
  dsl_campaign_result **r = dsl_new_campaign_result(L);   /* res (empty until read) */
  ds_error err;
  if (dsl_store_read(path, r, &err)) dsl_raise(L, fname, &err);
  return 1;
}

int dsl_open_campaign(lua_State *L) {
#if DYNSTAB_HAVE_MPI
  /* Under mpirun every rank runs the script; only rank 0 prints (stdout of
  ** the others goes to /dev/null from the first line; errors stay on stderr). */
  if (dsl_campaign_mpi_rank_from_env() > 0) {
    fflush(stdout);
    int fd = open("/dev/null", O_WRONLY);
    if (fd >= 0) {
      dup2(fd, 1);
      close(fd);
    }
  }
#endif
  static const luaL_Reg c_methods[] = { { "run", l_campaign_run }, { NULL, NULL } };
  static const luaL_Reg c_meta[] = {
    { "__index", l_campaign_index }, { "__tostring", l_campaign_tostring }, { "__gc", l_campaign_gc }, { NULL, NULL },
  };
  dsl_new_class(L, DSL_CAMPAIGN, c_methods, c_meta);
  static const luaL_Reg r_methods[] = {
    { "summary", l_campaign_result_summary }, { "values", l_campaign_result_values }, { "estimates", l_campaign_result_estimates }, { NULL, NULL },
  };
  static const luaL_Reg r_meta[] = {
    { "__index", l_campaign_result_index }, { "__len", l_campaign_result_len }, { "__tostring", l_campaign_result_tostring },
    { "__gc", l_campaign_result_gc },       { NULL, NULL },
  };
  dsl_new_class(L, DSL_CAMPAIGN_RESULT, r_methods, r_meta);
  luaL_newmetatable(L, DSL_CAMPAIGN_SUMMARY);              /* mt */
  lua_pushcfunction(L, l_summary_tostring);
  lua_setfield(L, -2, "__tostring");
  lua_pushcfunction(L, l_summary_report_table);
  lua_setfield(L, -2, "__report_table");
  lua_pushliteral(L, DSL_CAMPAIGN_SUMMARY);
  lua_setfield(L, -2, "__name");
  lua_pop(L, 1);                                           /* (empty) */
  static const luaL_Reg funcs[] = { { "monte_carlo", l_campaign_monte_carlo }, { "open", l_campaign_open }, { NULL, NULL } };
  dsl_push_module(L, "campaign");                          /* campaign */
  luaL_setfuncs(L, funcs, 0);
  /* which MPI rank this process is (0 without mpirun): scripts that write
  ** files of their own under mpirun do it on rank 0 only */
  lua_pushinteger(L, dsl_campaign_mpi_rank_from_env());    /* campaign rank */
  lua_setfield(L, -2, "rank");                             /* campaign */
  lua_pop(L, 1);                                           /* (empty) */
  return 0;
}
