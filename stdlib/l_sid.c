/*
** l_sid.c — Lua binding of data reduction and equation-error identification
** (module `sid`): sid.smooth(ds, channels, opts), sid.savgol(ds,
** channels, opts), sid.regression(ds or {ds, ...}, formula, opts),
** sid.stepwise(ds or {ds, ...}, formula, opts),
** sid.method.regression(formula, opts), sid.free_flight(ds, opts). The C
** engines are sid/regression/regression.c and friends; this file only checks
** arguments, calls them and pushes results.
*/
#include <lauxlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "l_data.h"
#include "l_estimate.h"
#include "ff_reduce.h"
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
static int l_sid_smooth(lua_State *L) {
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
    lua_createtable(L, 0, 14);                        /* ds names info t */
    set_number(L, "cutoff_hz", res[i].cutoff_hz);
    set_number(L, "cutoff_index", res[i].cutoff_index);
    set_number(L, "noise_std", res[i].noise_std);
    set_number(L, "sigma_smooth", res[i].sigma_smooth);
    set_number(L, "sigma_dot", res[i].sigma_dot);
    set_number(L, "sigma_ddot", res[i].sigma_ddot);
    set_number(L, "retained", res[i].retained);
    set_number(L, "end_window", res[i].end_window_s);
    set_number(L, "sigma_smooth_end", res[i].sigma_smooth_end);
    set_number(L, "sigma_dot_end", res[i].sigma_dot_end);
    set_number(L, "sigma_ddot_end", res[i].sigma_ddot_end);
    lua_pushinteger(L, (lua_Integer)res[i].basis_length); /* ds names info t n */
    lua_setfield(L, -2, "basis_length");              /* ds names info t */
    lua_pushinteger(L, (lua_Integer)res[i].end_samples); /* ds names info t m */
    lua_setfield(L, -2, "end_samples");               /* ds names info t */
    lua_setfield(L, -2, names[i]);                    /* ds names info */
  }
  free(names);
  free(res);
  lua_remove(L, 2);                                   /* ds info */
  return 2;
}

/* sid.savgol(ds, channels, { window = 21, order = 3 }) adds <name>_sg,
** <name>_sg_dot and (order >= 2) <name>_sg_ddot; returns ds. */
static int l_sid_savgol(lua_State *L) {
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
static int l_sid_regression(lua_State *L) {
  const char *fname = "sid.regression";
  const char *formula = dsl_check_string_arg(L, 2, fname, "formula");
  sid_regression_options o;
  get_regression_options(L, 3, fname, &o);
  size_t n = 0;
  const ds_dataset **runs = check_runs(L, 1, fname, &n);
  sid_estimate *e = dsl_new_estimate(L, "regression");   /* fit (empty until fitted) */
  ds_error err;
  ds_status st = sid_regression(runs, n, formula, &o, e, &err);
  free(runs);
  if (st) dsl_raise(L, fname, &err);
  return 1;
}

/* sid.stepwise(ds | {ds...}, formula [, { f_in, f_out, quiet, colored, solver, rcond }])
** prints the trace (unless quiet) and returns the fit of the selected model
** and the trace text. */
static int l_sid_stepwise(lua_State *L) {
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
  sid_estimate *e = dsl_new_estimate(L, "stepwise");  /* ... fit (empty until fitted) */
  ds_error err;
  char *trace = NULL;
  ds_status st = sid_stepwise(runs, n, formula, &o, e, &trace, &err);
  free(runs);
  if (st) {
    free(trace);
    dsl_raise(L, fname, &err);
  }
  /* the trace into a Lua string through a protected buffer: a memory
  ** error while copying it must not leak it */
  luaL_Buffer b;
  luaL_buffinit(L, &b);                               /* ... fit buf */
  luaL_addstring(&b, trace ? trace : "");
  free(trace);
  luaL_pushresult(&b);                                /* ... fit trace */
  if (!quiet) {
    lua_getglobal(L, "print");                        /* ... fit trace print */
    lua_pushvalue(L, -2);                             /* ... fit trace print trace */
    lua_call(L, 1, 0);                                /* ... fit trace */
  }
  return 2;
}

/* sid.method.regression(formula [, opts]) — the spec a campaign applies to
** each run; the formula is checked now, so a typo fails before the runs. */
static int l_sid_method_regression(lua_State *L) {
  const char *fname = "sid.method.regression";
  const char *formula = dsl_check_string_arg(L, 1, fname, "formula");
  sid_regression_options o;
  get_regression_options(L, 2, fname, &o);
  ds_error err;
  sid_method **m = dsl_new_method(L);                 /* m (empty until made) */
  if (!(*m = sid_method_regression_new(formula, &o, &err))) dsl_raise(L, fname, &err);
  return 1;
}

/* ------------------------------------------------ free-flight reduction */

/* opts.cutoff: a frequency for all six channels, { RX = .., TZ = .. }, or
** "highest" (every channel at the highest of the six Wiener cutoffs). */
static void get_cutoffs(lua_State *L, int idx, const char *fname, double cutoff[SID_FF_NSMOOTH], int *highest) {
  int t = dsl_push_field(L, idx, "cutoff");           /* ... c */
  if (t == LUA_TSTRING) {
    int is_highest = strcmp(lua_tostring(L, -1), "highest") == 0;
    lua_pop(L, 1);                                    /* ... */
    if (!is_highest)
      dsl_error(L, fname, "field 'cutoff' must be a frequency, a table { RX = 5*Hz, ..., TZ = 3*Hz } or \"highest\"");
    *highest = 1;
    return;
  }
  lua_pop(L, 1);                                      /* ... */
  if (t == LUA_TNIL) return;
  if (t == LUA_TNUMBER) {
    double c = dsl_get_number(L, idx, fname, "cutoff", 0, DSL_POSITIVE, "Hz");
    for (int i = 0; i < SID_FF_NSMOOTH; i++) cutoff[i] = c;
    return;
  }
  if (t != LUA_TTABLE)
    dsl_error(L, fname, "field 'cutoff' must be a frequency, a table { RX = 5*Hz, ..., TZ = 3*Hz } or \"highest\"");
  const char *known[SID_FF_NSMOOTH + 1];
  for (int i = 0; i < SID_FF_NSMOOTH; i++) known[i] = sid_ff_smoothed_names[i];
  known[SID_FF_NSMOOTH] = NULL;
  dsl_push_field(L, idx, "cutoff");                   /* ... c */
  dsl_check_known_fields(L, -1, fname, known);
  lua_pop(L, 1);                                      /* ... */
  for (int i = 0; i < SID_FF_NSMOOTH; i++) {
    char path[32];
    snprintf(path, sizeof path, "cutoff.%s", sid_ff_smoothed_names[i]);
    cutoff[i] = dsl_get_number(L, idx, fname, path, 0, DSL_POSITIVE, "Hz");
  }
}

static void get_ff_options(lua_State *L, int idx, const char *fname, sid_ff_options *o) {
  static const char *const fields[] = { "cutoff", "end_fit", "qbar", "trim", "mass", "inertia", "cg",
                                        "diameter", "area", "gravity", NULL };
  static const char *const inertia_keys[] = { "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", NULL };
  static const char *const qbar_modes[] = { "scaled", "measured", NULL };
  sid_ff_defaults(o);
  if (lua_isnoneornil(L, idx)) return;
  dsl_check_table(L, idx, fname);
  dsl_check_known_fields(L, idx, fname, fields);
  get_cutoffs(L, idx, fname, o->cutoff_hz, &o->cutoff_highest);
  o->end_fit = dsl_get_boolean(L, idx, fname, "end_fit", 1);
  o->qbar = (sid_ff_qbar)dsl_get_option(L, idx, fname, "qbar", qbar_modes, 0);
  if (dsl_push_field(L, idx, "trim") == LUA_TSTRING) {  /* ... trim */
    if (strcmp(lua_tostring(L, -1), "auto") != 0)
      dsl_error(L, fname, "field 'trim' must be a time >= 0 or \"auto\" (got \"%s\")", lua_tostring(L, -1));
  } else {
    o->trim_s = dsl_get_number(L, idx, fname, "trim", -1, DSL_NONNEGATIVE, "s");
  }
  lua_pop(L, 1);                                      /* ... */
  if (dsl_has_field(L, idx, "mass")) o->mass_kg = dsl_get_number(L, idx, fname, "mass", 0, DSL_POSITIVE, "kg");
  if (dsl_has_field(L, idx, "diameter"))
    o->diameter_m = dsl_get_number(L, idx, fname, "diameter", 0, DSL_POSITIVE, "m");
  if (dsl_has_field(L, idx, "area")) o->area_m2 = dsl_get_number(L, idx, fname, "area", 0, DSL_POSITIVE, "m^2");
  if (dsl_has_field(L, idx, "gravity"))
    o->gravity_m_s2 = dsl_get_number(L, idx, fname, "gravity", 0, DSL_NONNEGATIVE, "m/s^2");
  if (dsl_has_field(L, idx, "inertia")) {
    if (dsl_push_field(L, idx, "inertia") != LUA_TTABLE) /* ... I */
      dsl_error(L, fname, "field 'inertia' must be a table { Ixx = .., Iyy = .., Izz = .., Ixy = .., Ixz = .., Iyz = .. }");
    dsl_check_known_fields(L, -1, fname, inertia_keys);
    lua_pop(L, 1);                                    /* ... */
    for (int i = 0; i < 6; i++) {
      char path[32];
      snprintf(path, sizeof path, "inertia.%s", inertia_keys[i]);
      /* a diagonal entry given alone leaves the others to the metadata */
      if (dsl_has_field(L, idx, path)) o->inertia[i] = dsl_get_number(L, idx, fname, path, 0, 0, "kg*m^2");
    }
  }
  if (dsl_has_field(L, idx, "cg")) {
    if (dsl_push_field(L, idx, "cg") != LUA_TTABLE || lua_rawlen(L, -1) != 3) /* ... cg */
      dsl_error(L, fname, "field 'cg' must be { x, y, z } (the CG from the nose, body axes, m)");
    for (int i = 0; i < 3; i++) {
      lua_geti(L, -1, i + 1);                         /* ... cg v */
      int isnum = 0;
      double v = lua_tonumberx(L, -1, &isnum);
      if (!isnum || !isfinite(v)) dsl_error(L, fname, "field 'cg' element %d must be a finite number (m)", i + 1);
      o->cg_m[i] = v;
      lua_pop(L, 1);                                  /* ... cg */
    }
    lua_pop(L, 1);                                    /* ... */
  }
}

/* sid.free_flight(ds [, { cutoff, end_fit, qbar, trim, mass, inertia, cg,
** diameter, area, gravity }]) → reduced data set, info */
static int l_sid_free_flight(lua_State *L) {
  const char *fname = "sid.free_flight";
  ds_dataset *in = dsl_check_dataset(L, 1, fname);
  sid_ff_options o;
  get_ff_options(L, 2, fname, &o);
  sid_ff_result res;
  ds_dataset **out = dsl_new_dataset(L);              /* out (empty until reduced) */
  ds_error err;
  if (sid_free_flight(in, &o, out, &res, &err)) dsl_raise(L, fname, &err);
  lua_createtable(L, 0, 8);                           /* out info */
  lua_createtable(L, 0, SID_FF_NSMOOTH);              /* out info cutoff */
  for (int i = 0; i < SID_FF_NSMOOTH; i++) set_number(L, sid_ff_smoothed_names[i], res.smooth[i].cutoff_hz);
  lua_setfield(L, -2, "cutoff");                      /* out info */
  lua_createtable(L, 0, SID_FF_NSMOOTH);              /* out info noise */
  for (int i = 0; i < SID_FF_NSMOOTH; i++) set_number(L, sid_ff_smoothed_names[i], res.smooth[i].noise_std);
  lua_setfield(L, -2, "noise");                       /* out info */
  lua_createtable(L, 0, SID_FF_NSMOOTH);              /* out info end */
  for (int i = 0; i < SID_FF_NSMOOTH; i++) set_number(L, sid_ff_smoothed_names[i], res.smooth[i].end_window_s);
  lua_setfield(L, -2, "end_window");                  /* out info */
  lua_pushinteger(L, (lua_Integer)res.first + 1);     /* out info first */
  lua_setfield(L, -2, "first");                       /* out info */
  lua_pushinteger(L, (lua_Integer)res.count);         /* out info count */
  lua_setfield(L, -2, "count");                       /* out info */
  set_number(L, "trim", res.trim_s);
  set_number(L, "mass", res.mass_kg);
  set_number(L, "diameter", res.diameter_m);
  set_number(L, "area", res.area_m2);
  set_number(L, "gravity", res.gravity_m_s2);
  lua_createtable(L, 3, 0);                           /* out info cg */
  for (int i = 0; i < 3; i++) {
    lua_pushnumber(L, res.cg_m[i]);                   /* out info cg v */
    lua_rawseti(L, -2, i + 1);                        /* out info cg */
  }
  lua_setfield(L, -2, "cg");                          /* out info */
  return 2;
}

int dsl_open_sid(lua_State *L) {
  static const luaL_Reg funcs[] = {
    { "regression", l_sid_regression },
    { "free_flight", l_sid_free_flight },
    { "smooth", l_sid_smooth },
    { "savgol", l_sid_savgol },
    { "stepwise", l_sid_stepwise },
    { NULL, NULL },
  };
  dsl_push_module(L, "sid");                          /* sid */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);                                      /* (empty) */
  static const luaL_Reg methods[] = {
    { "regression", l_sid_method_regression },
    { NULL, NULL },
  };
  dsl_push_module(L, "sid.method");                   /* sid.method */
  luaL_setfuncs(L, methods, 0);
  lua_pop(L, 1);                                      /* (empty) */
  return 0;
}
