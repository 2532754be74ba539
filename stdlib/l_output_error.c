/*
** l_output_error.c — Lua binding of output-error estimation:
**   sid.output_error(ds or {ds, ...}, { estimate = {...}, start = {...},
**       bounds = {...}, fix = {...}, prior = {...}, runs = {...},
**       global = "crs2" | "multistart" | false, noise_cov = "diagonal" | "full",
**       model = "pitch" | "tdt_fto" | "tdt_fo" | "free_flight" | "vst" | "msbs", tare = true | false, ... })
**   → estimate, report
**   sid.method.output_error{ same options } → a campaign estimator spec.
** The engine is sid/output_error/output_error.c; this file only checks the options (through
** argcheck.h), builds the models from the data sets, calls the engine and
** pushes the results. No Lua error is raised while the solvers run.
*/
#include <lauxlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "l_data.h"
#include "l_estimate.h"
#include "l_method.h"
#include "output_error.h"

#define MAX_SETS 16

static const char *const known_fields[] = {
  "estimate", "start", "bounds", "fix", "prior", "runs", "global", "noise_cov", "model", "tare",
  "max_iterations", "max_relaxations", "tol", "rtol", "atol", "gradient", "seed",
  "global_evaluations", "warn_correlation", "warn_condition", "max_seconds", "restart", "integrator", "max_noise_ratio",
  NULL,
};

typedef struct oe_args {
  sid_oe_options opt;
  double prior_cov[SID_MAX_PARAMS * SID_MAX_PARAMS];
  char kind[32];
  int tare;                      /* -1 auto */
} oe_args;

static sid_oe_setting *setting(lua_State *L, const char *fname, oe_args *a, const char *name) {
  sid_oe_setting *s = sid_oe_options_setting(&a->opt, name);
  if (!s) dsl_error(L, fname, "too many parameters named (at most %d)", SID_MAX_PARAMS);
  return s;
}

/* Calls fn for every string key of the table field `field` of idx. */
static void each_key(lua_State *L, int idx, const char *fname, const char *field, oe_args *a,
                     void (*fn)(lua_State *, int, const char *, const char *, const char *, oe_args *)) {
  if (!dsl_has_field(L, idx, field)) return;
  if (dsl_push_field(L, idx, field) != LUA_TTABLE)    /* ... t */
    dsl_error(L, fname, "field '%s' must be a table of parameter names (got %s)", field,
              luaL_typename(L, -1));
  lua_pushnil(L);                                     /* ... t nil */
  while (lua_next(L, -2)) {                           /* ... t k v */
    if (lua_type(L, -2) != LUA_TSTRING)
      dsl_error(L, fname, "field '%s' must be keyed by parameter names", field);
    char path[128];
    const char *name = lua_tostring(L, -2);
    snprintf(path, sizeof path, "%s.%s", field, name);
    lua_pop(L, 1);                                    /* ... t k */
    fn(L, idx, fname, path, name, a);
  }
  lua_pop(L, 1);                                      /* ... */
}

static void read_start(lua_State *L, int idx, const char *fname, const char *path, const char *name,
                       oe_args *a) {
  setting(L, fname, a, name)->start = dsl_get_number(L, idx, fname, path, 0, DSL_REQUIRED, NULL);
}

static void read_fix(lua_State *L, int idx, const char *fname, const char *path, const char *name,
                     oe_args *a) {
  setting(L, fname, a, name)->fix = dsl_get_number(L, idx, fname, path, 0, DSL_REQUIRED, NULL);
}

static void read_bounds(lua_State *L, int idx, const char *fname, const char *path, const char *name,
                        oe_args *a) {
  size_t n = 0;
  /* in a buffer Lua owns: setting() may raise while it is held */
  double *b = dsl_get_number_array_ud(L, idx, fname, path, &n, DSL_REQUIRED | DSL_ALLOW_NAN);   /* ... buf */
  if (n != 2 || !(b[0] < b[1]) || isnan(b[0]) || isnan(b[1]))
    dsl_error(L, fname, "field '%s' must be { lo, hi } with lo < hi", path);
  sid_oe_setting *s = setting(L, fname, a, name);
  s->lo = b[0];
  s->hi = b[1];
  lua_pop(L, 1);                                      /* ... */
}

/* prior = { Cmq = { mean, sigma }, ... } (independent), or
** prior = { names = { "Cma", "Cmq" }, mean = { ... }, cov = { {..}, {..} } }. */
static void read_prior_one(lua_State *L, int idx, const char *fname, const char *path,
                           const char *name, oe_args *a) {
  if (!strcmp(name, "names") || !strcmp(name, "mean") || !strcmp(name, "cov")) return;
  size_t n = 0;
  double *b = dsl_get_number_array_ud(L, idx, fname, path, &n, DSL_REQUIRED);   /* ... buf */
  if (n != 2 || !(b[1] > 0)) dsl_error(L, fname, "field '%s' must be { mean, sigma } with sigma > 0", path);
  sid_oe_setting *s = setting(L, fname, a, name);
  s->prior_mean = b[0];
  s->prior_sigma = b[1];
  lua_pop(L, 1);                                      /* ... */
}

static void read_prior(lua_State *L, int idx, const char *fname, oe_args *a) {
  if (!dsl_has_field(L, idx, "prior")) return;
  if (!dsl_has_field(L, idx, "prior.names")) {
    each_key(L, idx, fname, "prior", a, read_prior_one);
    return;
  }
  if (dsl_has_field(L, idx, "prior.cov") == 0 || dsl_has_field(L, idx, "prior.mean") == 0)
    dsl_error(L, fname, "field 'prior' with 'names' needs 'mean' and 'cov'");
  dsl_push_field(L, idx, "prior.names");              /* ... names */
  lua_Integer n = luaL_len(L, -1);
  lua_pop(L, 1);                                      /* ... */
  if (n < 1 || n > SID_MAX_PARAMS) dsl_error(L, fname, "field 'prior.names' must name 1..%d parameters", SID_MAX_PARAMS);
  size_t nm = 0;
  /* held by Lua while the names and the covariance are checked */
  double *mean = dsl_get_number_array_ud(L, idx, fname, "prior.mean", &nm, DSL_REQUIRED);   /* ... mean */
  if ((lua_Integer)nm != n) dsl_error(L, fname, "field 'prior.mean' has %zu values for %d names", nm, (int)n);
  /* the settings of the prior's parameters must come first, in its order,
  ** so that the covariance rows line up with them (output_error.h) */
  if (a->opt.nsettings)
    dsl_error(L, fname, "internal: the prior must be read before the other settings");
  dsl_push_field(L, idx, "prior.names");              /* ... mean names */
  dsl_push_field(L, idx, "prior.cov");                /* ... mean names cov */
  if (!lua_istable(L, -1) || luaL_len(L, -1) != n)
    dsl_error(L, fname, "field 'prior.cov' must be a %d × %d table of tables", (int)n, (int)n);
  for (lua_Integer i = 1; i <= n; i++) {
    lua_rawgeti(L, -2, i);                            /* ... mean names cov name */
    if (lua_type(L, -1) != LUA_TSTRING) dsl_error(L, fname, "field 'prior.names' must hold parameter names");
    sid_oe_setting *s = setting(L, fname, a, lua_tostring(L, -1));
    lua_pop(L, 1);                                    /* ... mean names cov */
    s->prior_mean = mean[i - 1];
    lua_rawgeti(L, -1, i);                            /* ... mean names cov row */
    if (!lua_istable(L, -1) || luaL_len(L, -1) != n)
      dsl_error(L, fname, "field 'prior.cov' row %d must have %d numbers", (int)i, (int)n);
    for (lua_Integer j = 1; j <= n; j++) {
      lua_rawgeti(L, -1, j);                          /* ... mean names cov row v */
      if (lua_type(L, -1) != LUA_TNUMBER)
        dsl_error(L, fname, "field 'prior.cov[%d][%d]' must be a number", (int)i, (int)j);
      a->prior_cov[(i - 1) * n + (j - 1)] = lua_tonumber(L, -1);
      lua_pop(L, 1);                                  /* ... mean names cov row */
    }
    lua_pop(L, 1);                                    /* ... mean names cov */
  }
  lua_pop(L, 3);                                      /* ... */
  a->opt.prior_cov = a->prior_cov;
  a->opt.nprior_cov = (size_t)n;
}

/* Reads every option of the table at idx (may be absent: defaults). */
static void read_options(lua_State *L, int idx, const char *fname, oe_args *a) {
  sid_oe_options_init(&a->opt);
  a->kind[0] = '\0';
  a->tare = -1;
  a->opt.rtol = a->opt.atol = NAN;
  if (lua_isnoneornil(L, idx)) return;
  dsl_check_table(L, idx, fname);
  dsl_check_known_fields(L, idx, fname, known_fields);
  read_prior(L, idx, fname, a);
  if (dsl_has_field(L, idx, "estimate")) {
    dsl_push_field(L, idx, "estimate");               /* ... est */
    if (!lua_istable(L, -1)) dsl_error(L, fname, "field 'estimate' must be an array of parameter names");
    lua_Integer n = luaL_len(L, -1);
    for (lua_Integer i = 1; i <= n; i++) {
      lua_rawgeti(L, -1, i);                          /* ... est name */
      if (lua_type(L, -1) != LUA_TSTRING)
        dsl_error(L, fname, "field 'estimate[%d]' must be a parameter name (got %s)", (int)i,
                  luaL_typename(L, -1));
      ds_error err;
      if (sid_oe_options_estimate(&a->opt, lua_tostring(L, -1), &err)) dsl_raise(L, fname, &err);
      lua_pop(L, 1);                                  /* ... est */
    }
    lua_pop(L, 1);                                    /* ... */
  }
  each_key(L, idx, fname, "start", a, read_start);
  each_key(L, idx, fname, "bounds", a, read_bounds);
  each_key(L, idx, fname, "fix", a, read_fix);
  if (dsl_has_field(L, idx, "global")) {
    dsl_push_field(L, idx, "global");                 /* ... g */
    int is_false = lua_isboolean(L, -1) && !lua_toboolean(L, -1);
    lua_pop(L, 1);                                    /* ... */
    if (!is_false) {
      static const char *const g[] = { "crs2", "multistart", NULL };
      a->opt.global = dsl_get_option(L, idx, fname, "global", g, 0) == 0 ? SID_OE_GLOBAL_CRS2
                                                                         : SID_OE_GLOBAL_MULTISTART;
    }
  }
  static const char *const nc[] = { "diagonal", "full", NULL };
  a->opt.noise_cov = dsl_get_option(L, idx, fname, "noise_cov", nc, 0) ? SID_OE_NOISE_FULL
                                                                        : SID_OE_NOISE_DIAGONAL;
  static const char *const gr[] = { "sensitivities", "finite_difference", NULL };
  a->opt.gradient = dsl_get_option(L, idx, fname, "gradient", gr, 0) ? SID_OE_FINITE_DIFFERENCE
                                                                      : SID_OE_SENSITIVITIES;
  static const char *const integ[] = { "dop853", "cvodes", NULL };
  a->opt.integrator = dsl_get_option(L, idx, fname, "integrator", integ, 0) ? SID_OE_CVODES
                                                                             : SID_OE_DOP853;
  static const char *const models[] = { "pitch", "tdt_fto", "tdt_fo", "free_flight", "vst", "msbs", NULL };
  if (dsl_has_field(L, idx, "model"))
    snprintf(a->kind, sizeof a->kind, "%s", models[dsl_get_option(L, idx, fname, "model", models, 0)]);
  if (dsl_has_field(L, idx, "tare")) a->tare = dsl_get_boolean(L, idx, fname, "tare", 0);
  a->opt.max_iterations = (int)dsl_get_integer(L, idx, fname, "max_iterations", a->opt.max_iterations, DSL_POSITIVE);
  a->opt.max_relaxations = (int)dsl_get_integer(L, idx, fname, "max_relaxations", a->opt.max_relaxations, DSL_POSITIVE);
  a->opt.global_max_evaluations = (int)dsl_get_integer(L, idx, fname, "global_evaluations", 0, DSL_NONNEGATIVE);
  a->opt.global_seed = (unsigned)dsl_get_integer(L, idx, fname, "seed", a->opt.global_seed, DSL_NONNEGATIVE);
  a->opt.tol = dsl_get_number(L, idx, fname, "tol", a->opt.tol, DSL_POSITIVE, NULL);
  /* NaN: not given; the models decide (sid_oe_models_default_tolerances) */
  a->opt.rtol = dsl_get_number(L, idx, fname, "rtol", NAN, DSL_POSITIVE, NULL);
  a->opt.atol = dsl_get_number(L, idx, fname, "atol", NAN, DSL_POSITIVE, NULL);
  a->opt.warn_correlation = dsl_get_number_range(L, idx, fname, "warn_correlation", a->opt.warn_correlation, 0, NULL, 0, 1);
  a->opt.warn_condition = dsl_get_number(L, idx, fname, "warn_condition", a->opt.warn_condition, DSL_POSITIVE, NULL);
  a->opt.max_seconds = dsl_get_number(L, idx, fname, "max_seconds", a->opt.max_seconds, DSL_NONNEGATIVE, NULL);
  a->opt.max_noise_ratio = dsl_get_number(L, idx, fname, "max_noise_ratio", a->opt.max_noise_ratio,
                                         DSL_POSITIVE | DSL_ALLOW_NAN, NULL);   /* math.huge: no test */
  if (dsl_has_field(L, idx, "restart")) a->opt.restart = dsl_get_boolean(L, idx, fname, "restart", 1);
}

/* The data sets: argument 1 (one or an array) and the option `runs`. */
static size_t collect_sets(lua_State *L, const char *fname, const ds_dataset **sets) {
  size_t n = 0;
  ds_dataset *one = dsl_test_dataset(L, 1);
  if (one) sets[n++] = one;
  else if (lua_istable(L, 1)) {
    lua_Integer len = luaL_len(L, 1);
    if (len < 1) dsl_error(L, fname, "argument #1 is an empty array; give at least one data set");
    for (lua_Integer i = 1; i <= len; i++) {
      lua_rawgeti(L, 1, i);                           /* ... ds */
      if (n == MAX_SETS) dsl_error(L, fname, "at most %d data sets in one fit", MAX_SETS);
      sets[n++] = dsl_check_dataset(L, -1, fname);
      lua_pop(L, 1);                                  /* ... */
    }
  } else
    dsl_error(L, fname, "argument #1 must be a data set or an array of data sets (got %s)",
              luaL_typename(L, 1));
  if (lua_istable(L, 2) && dsl_has_field(L, 2, "runs")) {
    dsl_push_field(L, 2, "runs");                     /* ... runs */
    if (!lua_istable(L, -1)) dsl_error(L, fname, "field 'runs' must be an array of data sets");
    lua_Integer len = luaL_len(L, -1);
    for (lua_Integer i = 1; i <= len; i++) {
      lua_rawgeti(L, -1, i);                          /* ... runs ds */
      if (n == MAX_SETS) dsl_error(L, fname, "at most %d data sets in one fit", MAX_SETS);
      sets[n++] = dsl_check_dataset(L, -1, fname);
      lua_pop(L, 1);                                  /* ... runs */
    }
    lua_pop(L, 1);                                    /* ... */
  }
  return n;
}

static void push_report(lua_State *L, const sid_oe_report *r, const sid_estimate *e) {
  lua_createtable(L, 0, 12);                          /* rep */
  lua_pushstring(L, r->solver_message);
  lua_setfield(L, -2, "status");
  lua_pushboolean(L, e->converged);
  lua_setfield(L, -2, "converged");
  lua_pushinteger(L, r->iterations);
  lua_setfield(L, -2, "iterations");
  lua_pushinteger(L, r->relaxations);
  lua_setfield(L, -2, "relaxations");
  lua_pushinteger(L, r->simulations);
  lua_setfield(L, -2, "simulations");
  lua_pushnumber(L, r->cost);
  lua_setfield(L, -2, "cost");
  lua_pushnumber(L, r->condition);
  lua_setfield(L, -2, "condition");
  lua_pushinteger(L, (lua_Integer)r->max_colour_lag);
  lua_setfield(L, -2, "colour_lags");
  lua_pushinteger(L, (lua_Integer)r->colour_ar_order);
  lua_setfield(L, -2, "colour_ar_order");
  lua_pushinteger(L, r->restarts);
  lua_setfield(L, -2, "restarts");
  lua_pushstring(L, r->restart_message);
  lua_setfield(L, -2, "restart");
  lua_pushnumber(L, r->noise_ratio);
  lua_setfield(L, -2, "noise_ratio");
  lua_createtable(L, (int)r->nhistory, 0);            /* rep hist */
  for (size_t i = 0; i < r->nhistory; i++) {
    lua_pushnumber(L, r->cost_history[i]);
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  lua_setfield(L, -2, "cost_history");                /* rep */
  lua_createtable(L, (int)(r->ny * r->ny), 0);        /* rep R */
  for (size_t i = 0; i < r->ny * r->ny; i++) {
    lua_pushnumber(L, r->R[i]);
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  lua_setfield(L, -2, "R");                           /* rep */
  lua_createtable(L, 0, (int)r->nfree);               /* rep start */
  for (size_t i = 0; i < r->nfree && i < e->nparams; i++) {
    lua_pushnumber(L, r->start[i]);
    lua_setfield(L, -2, e->param[i].name);
  }
  lua_setfield(L, -2, "start");                       /* rep */
  if (r->global_message[0]) {
    lua_pushstring(L, r->global_message);
    lua_setfield(L, -2, "global");
    lua_pushnumber(L, r->global_cost);
    lua_setfield(L, -2, "global_cost");
  }
}

/* sid.output_error(ds or {ds, ...}, opts) → estimate, report */
static int l_sid_output_error(lua_State *L) {
  const char *fname = "sid.output_error";
  oe_args a;
  read_options(L, 2, fname, &a);
  const ds_dataset *sets[MAX_SETS];
  size_t nsets = collect_sets(L, fname, sets);
  sid_oe_model *models[2 * MAX_SETS];
  const ds_dataset *data[2 * MAX_SETS];
  size_t nruns = 0;
  ds_error err;
  for (size_t i = 0; i < nsets; i++) {
    size_t k = sid_oe_models_for_dataset(a.kind[0] ? a.kind : NULL, sets[i], a.tare, models + nruns, &err);
    if (k == 0) {
      for (size_t j = 0; j < nruns; j++) sid_oe_model_free(models[j]);
      if (nsets > 1) ds_error_prefix(&err, "data set %zu: ", i + 1);
      dsl_raise(L, fname, &err);
    }
    for (size_t j = 0; j < k; j++) {
      data[nruns + j] = sets[i];
      /* several data sets, each with its tare: tare1, tare2, ... */
      if (nsets > 1 && models[nruns + j]->label[0])
        snprintf(models[nruns + j]->label, sizeof models[nruns + j]->label, "tare%zu", i + 1);
    }
    nruns += k;
  }
  sid_oe_models_default_tolerances(models, nruns, &a.opt.rtol, &a.opt.atol);
  sid_estimate *e = dsl_new_estimate(L, "output_error");   /* ... fit (empty until fitted) */
  sid_oe_report rep;
  sid_oe_report_init(&rep);
  /* no Lua error from here until the solvers have returned */
  ds_status st = sid_output_error(models, data, nruns, &a.opt, e, &rep, &err);
  for (size_t j = 0; j < nruns; j++) sid_oe_model_free(models[j]);
  if (st) {
    sid_oe_report_free(&rep);
    dsl_raise(L, fname, &err);
  }
  /* one data set: its measured q̄'s error into the bounds (several: the
  ** encoder's bounds only, documented) */
  if (nsets == 1) sid_oe_pitch_add_condition_variance(sets[0], e);
  push_report(L, &rep, e);                            /* ... fit rep */
  sid_oe_report_free(&rep);
  return 2;
}

/* sid.method.output_error{ opts } → a spec campaigns apply to each run */
static int l_sid_method_output_error(lua_State *L) {
  const char *fname = "sid.method.output_error";
  if (lua_istable(L, 1) && dsl_has_field(L, 1, "runs"))
    dsl_error(L, fname, "field 'runs' has no meaning in a campaign spec (each run is fitted on its own)");
  oe_args a;
  read_options(L, 1, fname, &a);
  ds_error err;
  sid_method **m = dsl_new_method(L);                 /* ... m (empty until made) */
  if (!(*m = sid_method_output_error_new(a.kind, a.tare, &a.opt, &err))) dsl_raise(L, fname, &err);
  return 1;
}

int dsl_open_output_error(lua_State *L) {
  static const luaL_Reg funcs[] = {
    { "output_error", l_sid_output_error },
    { NULL, NULL },
  };
  dsl_push_module(L, "sid");                          /* sid */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);                                      /* (empty) */
  static const luaL_Reg methods[] = {
    { "output_error", l_sid_method_output_error },
    { NULL, NULL },
  };
  dsl_push_module(L, "sid.method");                   /* sid.method */
  luaL_setfuncs(L, methods, 0);
  lua_pop(L, 1);                                      /* (empty) */
  return 0;
}
