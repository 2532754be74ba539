/*
** l_sid.c — Lua binding of data reduction and equation-error identification
** (module `sid`): sid.smooth(ds, channels, opts), sid.savgol(ds,
** channels, opts), sid.regression(ds or {ds, ...}, formula, opts),
** sid.stepwise(ds or {ds, ...}, formula, opts),
** sid.method.regression(formula, opts). The C
** engines are sid/regression/regression.c and friends; this file only checks
** arguments, calls them and pushes results.
*/
#include <lauxlib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "l_data.h"
#include "l_estimate.h"
#include "l_method.h"
#include "regression.h"
#include "savgol.h"
#include "smooth.h"
#include "stepwise.h"

/* Collects the data sets of argument idx (one data set, or an array of
** them) into a malloc'ed array; *n gets their number. */
static const ds_dataset **check_runs(lua_State *L, int idx, const char *fname, size_t *n) {
  ds_dataset *one = dsl_test_dataset(L, idx);
  if (one) {
    const ds_dataset **runs = malloc(sizeof *runs);
    if (!runs) dsl_error(L, fname, "out of memory");
    runs[0] = one;
    *n = 1;
    return runs;
  }
  if (lua_type(L, idx) != LUA_TTABLE)
    dsl_error(L, fname, "argument #%d must be a data set or an array of data sets (got %s)", idx,
              luaL_typename(L, idx));
  lua_Integer len = luaL_len(L, idx);
  if (len < 1) dsl_error(L, fname, "argument #%d is an empty array; give at least one data set", idx);
  const ds_dataset **runs = malloc((size_t)len * sizeof *runs);
  if (!runs) dsl_error(L, fname, "out of memory");
  for (lua_Integer i = 1; i <= len; i++) {
    lua_geti(L, idx, i);                              /* ... v */
    ds_dataset *ds = dsl_test_dataset(L, -1);
    if (!ds) {
      const char *tn = luaL_typename(L, -1);
      free(runs);
      dsl_error(L, fname, "element %lld of argument #%d must be a data set (got %s)", (long long)i, idx, tn);
    }
    runs[i - 1] = ds;
    lua_pop(L, 1);                                    /* ... */
  }
  *n = (size_t)len;
  return runs;
}

/* The channel names of argument idx (a string or an array of strings) as
** a malloc'ed array of pointers into Lua-owned strings (kept alive by the
** argument). */
static const char **check_channel_list(lua_State *L, int idx, const char *fname, size_t *n) {
  if (lua_type(L, idx) == LUA_TSTRING) {
    const char **names = malloc(sizeof *names);
    if (!names) dsl_error(L, fname, "out of memory");
    names[0] = lua_tostring(L, idx);
    *n = 1;
    return names;
  }
  if (lua_type(L, idx) != LUA_TTABLE)
    dsl_error(L, fname, "argument #%d must be a channel name or an array of channel names (got %s)", idx,
              luaL_typename(L, idx));
  lua_Integer len = luaL_len(L, idx);
  if (len < 1) dsl_error(L, fname, "argument #%d names no channels", idx);
  const char **names = malloc((size_t)len * sizeof *names);
  if (!names) dsl_error(L, fname, "out of memory");
  for (lua_Integer i = 1; i <= len; i++) {
    if (lua_geti(L, idx, i) != LUA_TSTRING) {        /* ... name */
      const char *tn = luaL_typename(L, -1);
      free(names);
      dsl_error(L, fname, "element %lld of argument #%d must be a channel name (got %s)", (long long)i, idx, tn);
    }
    names[i - 1] = lua_tostring(L, -1);               /* the table keeps the string alive */
    lua_pop(L, 1);                                    /* ... */
  }
  *n = (size_t)len;
  return names;
}

static void set_number(lua_State *L, const char *key, double v) {
  lua_pushnumber(L, v);                               /* t v */
  lua_setfield(L, -2, key);                           /* t */
}

/* sid.smooth(ds, "alpha" | { "alpha", ... } [, { cutoff = 5*Hz, end_fit = true }])
** adds <name>_smooth, _dot, _ddot; returns ds and { alpha = { cutoff_hz, ... } }. */
static int sid_smooth_l(lua_State *L) {
  const char *fname = "sid.smooth";
  ds_dataset *ds = dsl_check_dataset(L, 1, fname);
  sid_smooth_options o;
  sid_smooth_defaults(&o);
  if (!lua_isnoneornil(L, 3)) {
    static const char *const fields[] = { "cutoff", "end_fit", NULL };
    dsl_check_table(L, 3, fname);
    dsl_check_known_fields(L, 3, fname, fields);
    o.cutoff_hz = dsl_get_number(L, 3, fname, "cutoff", 0, DSL_POSITIVE, "Hz");
    o.end_fit = dsl_get_boolean(L, 3, fname, "end_fit", 1);
  }
  size_t n = 0;
  const char **names = check_channel_list(L, 2, fname, &n);
  sid_smooth_result *res = malloc(n * sizeof *res);
  if (!res) {
    free(names);
    dsl_error(L, fname, "out of memory");
  }
  ds_error err;
  ds_status st = sid_smooth_channels(ds, names, n, &o, res, &err);
  if (st) {
    free(names);
    free(res);
    dsl_raise(L, fname, &err);
  }
  lua_settop(L, 2);                                   /* ds names */
  lua_createtable(L, 0, (int)n);                      /* ds names info */
  for (size_t i = 0; i < n; i++) {
    lua_createtable(L, 0, 10);                        /* ds names info t */
    set_number(L, "cutoff_hz", res[i].cutoff_hz);
    set_number(L, "cutoff_index", res[i].cutoff_index);
    set_number(L, "noise_std", res[i].noise_std);
    set_number(L, "sigma_smooth", res[i].sigma_smooth);
    set_number(L, "sigma_dot", res[i].sigma_dot);
    set_number(L, "sigma_ddot", res[i].sigma_ddot);
    set_number(L, "retained", res[i].retained);
    set_number(L, "end_window", res[i].end_window_s);
    lua_pushinteger(L, (lua_Integer)res[i].basis_length); /* ds names info t n */
    lua_setfield(L, -2, "basis_length");              /* ds names info t */
    lua_setfield(L, -2, names[i]);                    /* ds names info */
  }
  free(names);
  free(res);
  lua_remove(L, 2);                                   /* ds info */
  return 2;
}

/* sid.savgol(ds, channels, { window = 21, order = 3 }) adds <name>_sg,
** <name>_sg_dot and (order >= 2) <name>_sg_ddot; returns ds. */
static int sid_savgol_l(lua_State *L) {
  const char *fname = "sid.savgol";
  ds_dataset *ds = dsl_check_dataset(L, 1, fname);
  static const char *const fields[] = { "window", "order", NULL };
  lua_Integer window = 21, order = 3;
  if (!lua_isnoneornil(L, 3)) {
    dsl_check_table(L, 3, fname);
    dsl_check_known_fields(L, 3, fname, fields);
    window = dsl_get_integer(L, 3, fname, "window", 21, DSL_POSITIVE);
    order = dsl_get_integer(L, 3, fname, "order", 3, DSL_NONNEGATIVE);
  }
  size_t n = 0;
  const char **names = check_channel_list(L, 2, fname, &n);
  ds_error err;
  double dt;
  if (ds_dataset_sample_interval(ds, &dt, &err)) {
    free(names);
    dsl_raise(L, fname, &err);
  }
  size_t N = ds->nsamples;
  double *out = malloc((N ? N : 1) * sizeof *out);
  if (!out) {
    free(names);
    dsl_error(L, fname, "out of memory");
  }
  ds_status st = DS_OK;
  for (size_t i = 0; i < n && !st; i++) {
    const ds_channel *c = ds_dataset_find(ds, names[i]);
    if (!c) {
      ds_dataset_values(ds, names[i], &err);
      st = DS_ENOTFOUND;
      break;
    }
    char unit[DS_NAME_MAX];
    snprintf(unit, sizeof unit, "%s", c->unit);
    const char *suffix[] = { "_sg", "_sg_dot", "_sg_ddot" };
    for (int d = 0; d < 3 && d <= order && !st; d++) {
      st = sid_savgol(ds_dataset_find(ds, names[i])->values, N, dt, (size_t)window, (int)order, d, out, &err);
      if (st) break;
      char cname[2 * DS_NAME_MAX], cunit[2 * DS_NAME_MAX];
      snprintf(cname, sizeof cname, "%s%s", names[i], suffix[d]);
      if (d == 0)
        snprintf(cunit, sizeof cunit, "%s", unit);
      else
        snprintf(cunit, sizeof cunit, "%s/%s", unit[0] && strcmp(unit, "-") ? unit : "1", d == 1 ? "s" : "s^2");
      if (strlen(cname) >= DS_NAME_MAX) st = ds_fail(&err, DS_EINVAL, "channel name '%s' would be too long", cname);
      if (!st) st = ds_dataset_add_copy(ds, cname, cunit, out, &err);
    }
  }
  free(out);
  free(names);
  if (st) dsl_raise(L, fname, &err);
  lua_settop(L, 1);
  return 1;
}

static const char *const regression_fields[] = { "colored", "solver", "rcond", NULL };

static void get_regression_options(lua_State *L, int idx, const char *fname, sid_regression_options *o) {
  sid_regression_defaults(o);
  if (lua_isnoneornil(L, idx)) return;
  dsl_check_table(L, idx, fname);
  dsl_check_known_fields(L, idx, fname, regression_fields);
  o->colored_bounds = dsl_get_boolean(L, idx, fname, "colored", 1);
  static const char *const solvers[] = { "qr", "svd", NULL };
  o->solver = (sid_ls_solver)dsl_get_option(L, idx, fname, "solver", solvers, 0);
  o->rcond = dsl_get_number_range(L, idx, fname, "rcond", o->rcond, DSL_POSITIVE, NULL, 0, 1);
}

/* sid.regression(ds | {ds...}, formula [, { colored, solver, rcond }]) */
static int sid_regression_l(lua_State *L) {
  const char *fname = "sid.regression";
  const char *formula = dsl_check_string_arg(L, 2, fname, "formula");
  sid_regression_options o;
  get_regression_options(L, 3, fname, &o);
  size_t n = 0;
  const ds_dataset **runs = check_runs(L, 1, fname, &n);
  sid_estimate e;
  sid_estimate_init(&e, "regression");
  ds_error err;
  ds_status st = sid_regression(runs, n, formula, &o, &e, &err);
  free(runs);
  if (st) {
    sid_estimate_clear(&e);
    dsl_raise(L, fname, &err);
  }
  dsl_push_estimate(L, &e);                           /* fit */
  return 1;
}

/* sid.stepwise(ds | {ds...}, formula [, { f_in, f_out, quiet, colored, solver, rcond }])
** prints the trace (unless quiet) and returns the fit of the selected model
** and the trace text. */
static int sid_stepwise_l(lua_State *L) {
  const char *fname = "sid.stepwise";
  const char *formula = dsl_check_string_arg(L, 2, fname, "formula");
  sid_stepwise_options o;
  sid_stepwise_defaults(&o);
  int quiet = 0;
  if (!lua_isnoneornil(L, 3)) {
    static const char *const fields[] = { "f_in", "f_out", "quiet", "colored", "solver", "rcond", NULL };
    dsl_check_table(L, 3, fname);
    dsl_check_known_fields(L, 3, fname, fields);
    o.f_in = dsl_get_number(L, 3, fname, "f_in", o.f_in, DSL_NONNEGATIVE, NULL);
    o.f_out = dsl_get_number(L, 3, fname, "f_out", o.f_out, DSL_NONNEGATIVE, NULL);
    quiet = dsl_get_boolean(L, 3, fname, "quiet", 0);
    o.reg.colored_bounds = dsl_get_boolean(L, 3, fname, "colored", 1);
    static const char *const solvers[] = { "qr", "svd", NULL };
    o.reg.solver = (sid_ls_solver)dsl_get_option(L, 3, fname, "solver", solvers, 0);
    o.reg.rcond = dsl_get_number_range(L, 3, fname, "rcond", o.reg.rcond, DSL_POSITIVE, NULL, 0, 1);
    if (o.f_out > o.f_in)
      dsl_error(L, fname, "f_out (%g) must not exceed f_in (%g), or a term could enter and leave forever", o.f_out,
                o.f_in);
  }
  size_t n = 0;
  const ds_dataset **runs = check_runs(L, 1, fname, &n);
  sid_estimate *e = lua_newuserdatauv(L, sizeof *e, 0);   /* ... scratch */
  sid_estimate_init(e, "stepwise");
  ds_error err;
  char *trace = NULL;
  ds_status st = sid_stepwise(runs, n, formula, &o, e, &trace, &err);
  free(runs);
  if (st) {
    sid_estimate_clear(e);
    dsl_raise(L, fname, &err);
  }
  lua_pushstring(L, trace ? trace : "");              /* ... scratch trace */
  free(trace);
  if (!quiet) {
    lua_getglobal(L, "print");                        /* ... scratch trace print */
    lua_pushvalue(L, -2);                             /* ... scratch trace print trace */
    lua_call(L, 1, 0);                                /* ... scratch trace */
  }
  dsl_push_estimate(L, e);                            /* ... scratch trace fit */
  lua_insert(L, -2);                                  /* ... scratch fit trace */
  return 2;
}

/* sid.method.regression(formula [, opts]) — the spec a campaign applies to
** each run; the formula is checked now, so a typo fails before the runs. */
static int sid_method_regression_l(lua_State *L) {
  const char *fname = "sid.method.regression";
  const char *formula = dsl_check_string_arg(L, 1, fname, "formula");
  sid_regression_options o;
  get_regression_options(L, 2, fname, &o);
  ds_error err;
  sid_method *m = sid_method_regression_new(formula, &o, &err);
  if (!m) dsl_raise(L, fname, &err);
  dsl_push_method(L, m);                              /* m */
  return 1;
}

int dsl_open_sid(lua_State *L) {
  static const luaL_Reg funcs[] = {
    { "regression", sid_regression_l },
    { "smooth", sid_smooth_l },
    { "savgol", sid_savgol_l },
    { "stepwise", sid_stepwise_l },
    { NULL, NULL },
  };
  dsl_push_module(L, "sid");                          /* sid */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);                                      /* (empty) */
  static const luaL_Reg methods[] = {
    { "regression", sid_method_regression_l },
    { NULL, NULL },
  };
  dsl_push_module(L, "sid.method");                   /* sid.method */
  luaL_setfuncs(L, methods, 0);
  lua_pop(L, 1);                                      /* (empty) */
  return 0;
}
