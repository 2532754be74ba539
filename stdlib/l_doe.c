/*
** l_doe.c — Lua binding of designed experiments (l_doe.h): the `doe` table
** (doe.full_factorial, doe.fractional_factorial, doe.plackett_burman,
** doe.central_composite, doe.box_behnken, doe.latin_hypercube,
** doe.d_optimal, doe.load, doe.analyze), the design object (rows index like
** an array, coded values, responses, save, alias structure, printing), the
** fit object of doe.analyze (coefficients, effects, ANOVA, Pareto,
** prediction), and sensitivity.sobol for a Lua function with its two-phase
** form sensitivity.sample / sensitivity.indices (campaign.doe and
** doe.responses are in stdlib/lua/doe.lua). The engines are
** plain C: sid/doe/doe.h, sid/doe/response_surface.h, sid/doe/sobol.h, stdlib/doe_file.h.
*/
#include "l_doe.h"

#include <lauxlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "doe_file.h"
#include "response_surface.h"
#include "sobol.h"
#include "units.h"
#include "units_si.h"

typedef struct l_design {
  doe_design *d;
} l_design;

typedef struct l_fit {
  sid_rs_fit fit;
  int valid;
  doe_design *d;           /* a copy: factor definitions for predict and names */
  char response[DOE_NAME_MAX];
} l_fit;

/* ---------------------------------------------------------------- helpers */

doe_design *dsl_test_design(lua_State *L, int idx) {
  l_design *u = luaL_testudata(L, idx, DSL_DESIGN);
  return u ? u->d : NULL;
}

doe_design *dsl_check_design(lua_State *L, int idx, const char *fname) {
  l_design *u = dsl_check_object(L, idx, DSL_DESIGN, fname, "a design");
  if (!u->d) dsl_error(L, fname, "the design has been closed");
  return u->d;
}

/* A new design object with no design yet: created before the engine runs so
** that a failure to allocate the object cannot leak the design. */
static l_design *new_design_ud(lua_State *L) {
  l_design *u = lua_newuserdatauv(L, sizeof *u, 0);   /* ud */
  u->d = NULL;
  luaL_setmetatable(L, DSL_DESIGN);
  return u;
}

/* Scratch memory the garbage collector frees if an error unwinds past it:
** pushes a userdata of n bytes. */
static void *scratch(lua_State *L, size_t n) {
  return lua_newuserdatauv(L, n ? n : 1, 0);        /* buf */
}

static double shown_value(const doe_factor *f, double si) {
  double v = si;
  if (f->unit[0] && dsl_unit_from_si(f->unit, si, &v)) return v;
  return si;
}

/* Reads a number that may sit at t[key] or t[pos] of the table on top. */
static int opt_number(lua_State *L, const char *key, int pos, double *v) {
  int t = lua_getfield(L, -1, key);                  /* t v */
  if (t == LUA_TNIL) {
    lua_pop(L, 1);                                   /* t */
    t = lua_geti(L, -1, pos);                        /* t v */
  }
  int ok = t == LUA_TNUMBER;
  if (ok) *v = lua_tonumber(L, -1);
  lua_pop(L, 1);                                     /* t */
  return t == LUA_TNIL ? 0 : ok ? 1 : -1;
}

/* One factor from the table on top of the stack (name already known). */
static void read_factor(lua_State *L, const char *fname, const char *name, int positional_offset, doe_factor *f) {
  memset(f, 0, sizeof *f);
  if (strlen(name) >= DOE_NAME_MAX || !doe_valid_name(name))
    dsl_error(L, fname, "factor name '%s' must be letters, digits, '_' or '.' (not starting with a digit, not a design column name)", name);
  snprintf(f->name, sizeof f->name, "%s", name);
  if (lua_getfield(L, -1, "unit") != LUA_TNIL) {     /* t unit */
    if (lua_type(L, -1) != LUA_TSTRING) dsl_error(L, fname, "factor '%s': field 'unit' must be a unit name string", name);
    const char *u = lua_tostring(L, -1);
    double probe;
    if (strlen(u) >= DOE_UNIT_MAX || !dsl_unit_from_si(u, 1.0, &probe)) dsl_error(L, fname, "factor '%s': unknown unit '%s'", name, u);
    snprintf(f->unit, sizeof f->unit, "%s", u);
  }
  lua_pop(L, 1);                                     /* t */
  int lt = lua_getfield(L, -1, "levels");            /* t levels */
  if (lt == LUA_TTABLE) {
    lua_Integer n = luaL_len(L, -1);
    if (n < 2 || n > DOE_MAX_LEVELS) dsl_error(L, fname, "factor '%s': 'levels' needs 2 to %d values (got %lld)", name, DOE_MAX_LEVELS, (long long)n);
    for (lua_Integer i = 1; i <= n; i++) {
      lua_geti(L, -1, i);                            /* t levels v */
      if (lua_type(L, -1) != LUA_TNUMBER || !isfinite(lua_tonumber(L, -1)))
        dsl_error(L, fname, "factor '%s': levels[%lld] must be a finite number", name, (long long)i);
      f->levels[i - 1] = lua_tonumber(L, -1);
      lua_pop(L, 1);                                 /* t levels */
      if (i > 1 && !(f->levels[i - 1] > f->levels[i - 2]))
        dsl_error(L, fname, "factor '%s': levels must increase", name);
    }
    f->nlevels = (size_t)n;
    f->levels_given = n > 2;
    f->low = f->levels[0];
    f->high = f->levels[n - 1];
    lua_pop(L, 1);                                   /* t */
    return;
  }
  if (lt != LUA_TNIL && lt != LUA_TNUMBER) dsl_error(L, fname, "factor '%s': 'levels' must be a count or an array of values", name);
  if (lt == LUA_TNUMBER) {
    lua_Integer n = lua_tointeger(L, -1);
    if (n < 2 || n > DOE_MAX_LEVELS || (double)n != lua_tonumber(L, -1))
      dsl_error(L, fname, "factor '%s': 'levels' must be an integer from 2 to %d", name, DOE_MAX_LEVELS);
    f->nlevels = (size_t)n;
  }
  lua_pop(L, 1);                                     /* t */
  int a = opt_number(L, "low", 1 + positional_offset, &f->low), b = opt_number(L, "high", 2 + positional_offset, &f->high);
  if (a <= 0 || b <= 0) dsl_error(L, fname, "factor '%s' needs its range as {low, high} (numbers in SI units, e.g. {1*Hz, 3*Hz})", name);
  if (!isfinite(f->low) || !isfinite(f->high) || !(f->low < f->high)) {
    char x[64], y[64];
    dsl_error(L, fname, "factor '%s' needs low < high (got %s, %s)", name, dsl_format_value(x, sizeof x, f->low, f->unit),
              dsl_format_value(y, sizeof y, f->high, f->unit));
  }
}

static int cmp_names(const void *a, const void *b) {
  return strcmp(((const doe_factor *)a)->name, ((const doe_factor *)b)->name);
}

/* The `factors` field of the spec at idx: { name = {low, high, unit=}, ... }
** (ordered by name: the letters A, B, ... of generators follow that order) or
** { {"name", low, high}, {name = "x", low = .., high = ..}, ... } (as given).
** Leaves a scratch userdata holding the array on the stack. */
static doe_factor *read_factors(lua_State *L, int idx, const char *fname, size_t *k) {
  idx = lua_absindex(L, idx);
  if (dsl_push_field(L, idx, "factors") != LUA_TTABLE)   /* factors */
    dsl_error(L, fname, "field 'factors' is required (a table such as { frequency = {1*Hz, 3*Hz} })");
  int ft = lua_gettop(L);
  size_t n = 0;
  lua_pushnil(L);
  while (lua_next(L, ft)) n++, lua_pop(L, 1);
  if (n == 0) dsl_error(L, fname, "field 'factors' is empty");
  if (n > DOE_MAX_FACTORS) dsl_error(L, fname, "at most %d factors (got %zu)", DOE_MAX_FACTORS, n);
  doe_factor *f = scratch(L, n * sizeof *f);          /* factors buf */
  lua_insert(L, ft);                                  /* buf factors */
  ft = lua_gettop(L);
  lua_Integer len = luaL_len(L, ft);
  size_t i = 0;
  if (len > 0) {
    if ((size_t)len != n) dsl_error(L, fname, "field 'factors' mixes an array of factors with named ones");
    for (lua_Integer j = 1; j <= len; j++) {
      if (lua_geti(L, ft, j) != LUA_TTABLE)           /* buf factors t */
        dsl_error(L, fname, "factors[%lld] must be a table {\"name\", low, high}", (long long)j);
      int off = 0;
      const char *name = NULL;
      if (lua_getfield(L, -1, "name") == LUA_TSTRING) name = lua_tostring(L, -1);   /* .. t name */
      lua_pop(L, 1);                                  /* buf factors t */
      if (!name) {
        if (lua_geti(L, -1, 1) == LUA_TSTRING) name = lua_tostring(L, -1), off = 1;   /* .. t name */
        lua_pop(L, 1);
      }
      if (!name) dsl_error(L, fname, "factors[%lld] needs a name (\"name\" first, or name = \"...\")", (long long)j);
      char nm[DOE_NAME_MAX * 2];
      snprintf(nm, sizeof nm, "%s", name);            /* the string may be collected once popped */
      read_factor(L, fname, nm, off, &f[i++]);
      lua_pop(L, 1);                                  /* buf factors */
    }
  } else {
    lua_pushnil(L);                                   /* buf factors nil */
    while (lua_next(L, ft)) {                         /* buf factors key value */
      if (lua_type(L, -2) != LUA_TSTRING) dsl_error(L, fname, "field 'factors': keys must be factor names");
      if (lua_type(L, -1) != LUA_TTABLE)
        dsl_error(L, fname, "factor '%s' needs its range as {low, high} (got %s)", lua_tostring(L, -2), luaL_typename(L, -1));
      char nm[DOE_NAME_MAX * 2];
      snprintf(nm, sizeof nm, "%s", lua_tostring(L, -2));
      read_factor(L, fname, nm, 0, &f[i++]);
      lua_pop(L, 1);                                  /* buf factors key */
    }
    qsort(f, n, sizeof *f, cmp_names);
  }
  for (size_t a = 0; a < n; a++)
    for (size_t b = a + 1; b < n; b++)
      if (strcmp(f[a].name, f[b].name) == 0) dsl_error(L, fname, "factor '%s' appears twice", f[a].name);
  lua_pop(L, 1);                                      /* buf */
  *k = n;
  return f;
}

static void read_common(lua_State *L, int idx, const char *fname, doe_common *c, size_t center_default) {
  doe_common_defaults(c);
  lua_Integer seed = dsl_get_integer(L, idx, fname, "seed", 1, DSL_NONNEGATIVE);
  c->seed = (uint64_t)seed;
  c->randomize = dsl_get_boolean(L, idx, fname, "randomize", 1);
  c->center = (size_t)dsl_get_integer(L, idx, fname, "center", (lua_Integer)center_default, DSL_NONNEGATIVE);
  c->blocks = (size_t)dsl_get_integer(L, idx, fname, "blocks", 1, DSL_POSITIVE);
  c->replicates = (size_t)dsl_get_integer(L, idx, fname, "replicates", 1, DSL_POSITIVE);
  if (c->center > 1000 || c->replicates > 1000 || c->blocks > 64)
    dsl_error(L, fname, "center, replicates and blocks are limited to 1000, 1000 and 64");
}

/* Generator strings of field `generators`, anchored by the spec table. */
static size_t read_generators(lua_State *L, int idx, const char *fname, const char **g, size_t max) {
  int t = dsl_push_field(L, idx, "generators");      /* gens */
  size_t n = 0;
  if (t == LUA_TNIL) {
    lua_pop(L, 1);
    return 0;
  }
  if (t != LUA_TTABLE) dsl_error(L, fname, "field 'generators' must be an array of strings such as {\"D=ABC\"}");
  lua_Integer len = luaL_len(L, -1);
  if ((size_t)len > max) dsl_error(L, fname, "at most %zu generators", max);
  for (lua_Integer i = 1; i <= len; i++) {
    if (lua_geti(L, -1, i) != LUA_TSTRING)           /* gens g */
      dsl_error(L, fname, "generators[%lld] must be a string such as \"D=ABC\"", (long long)i);
    g[n++] = lua_tostring(L, -1);                    /* anchored by the gens table */
    lua_pop(L, 1);                                   /* gens */
  }
  lua_pop(L, 1);                                     /* (empty) */
  return n;
}

#define KNOWN_COMMON "factors", "seed", "randomize", "center", "blocks", "replicates"

static int finish_ctor(lua_State *L, l_design *u, ds_status st, doe_design *d, const ds_error *err, const char *fname) {
  if (st) dsl_raise(L, fname, err);
  u->d = d;
  return 1;
}

/* ------------------------------------------------------------ generators */

static int l_doe_full_factorial(lua_State *L) {
  const char *fname = "doe.full_factorial";
  static const char *const known[] = { KNOWN_COMMON, NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  size_t k;
  doe_factor *f = read_factors(L, 1, fname, &k);     /* buf */
  doe_common c;
  read_common(L, 1, fname, &c, 0);
  l_design *u = new_design_ud(L);                     /* buf ud */
  doe_design *d = NULL;
  ds_error err;
  ds_status st = doe_full_factorial(f, k, &c, &d, &err);
  return finish_ctor(L, u, st, d, &err, fname);
}

static int l_doe_fractional_factorial(lua_State *L) {
  const char *fname = "doe.fractional_factorial";
  static const char *const known[] = { KNOWN_COMMON, "generators", "runs", "resolution", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  size_t k;
  doe_factor *f = read_factors(L, 1, fname, &k);     /* buf */
  doe_common c;
  read_common(L, 1, fname, &c, 0);
  const char *g[32];
  size_t ng = read_generators(L, 1, fname, g, 32);
  size_t runs = (size_t)dsl_get_integer(L, 1, fname, "runs", 0, DSL_POSITIVE);
  int res = (int)dsl_get_integer(L, 1, fname, "resolution", 0, DSL_POSITIVE);
  if (!ng && !runs && !res) dsl_error(L, fname, "give 'generators' (e.g. {\"D=ABC\"}), 'runs' or 'resolution'");
  if (ng && (runs || res)) dsl_error(L, fname, "give either 'generators' or 'runs'/'resolution', not both");
  l_design *u = new_design_ud(L);                     /* buf ud */
  doe_design *d = NULL;
  ds_error err;
  ds_status st = doe_fractional_factorial(f, k, g, ng, runs, res, &c, &d, &err);
  return finish_ctor(L, u, st, d, &err, fname);
}

static int l_doe_plackett_burman(lua_State *L) {
  const char *fname = "doe.plackett_burman";
  static const char *const known[] = { KNOWN_COMMON, "runs", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  size_t k;
  doe_factor *f = read_factors(L, 1, fname, &k);
  doe_common c;
  read_common(L, 1, fname, &c, 0);
  size_t runs = (size_t)dsl_get_integer(L, 1, fname, "runs", 0, DSL_POSITIVE);
  l_design *u = new_design_ud(L);
  doe_design *d = NULL;
  ds_error err;
  ds_status st = doe_plackett_burman(f, k, runs, &c, &d, &err);
  return finish_ctor(L, u, st, d, &err, fname);
}

static int l_doe_central_composite(lua_State *L) {
  const char *fname = "doe.central_composite";
  static const char *const known[] = { KNOWN_COMMON, "alpha", "inscribed", "generators", "resolution", "axial_center", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  size_t k;
  doe_factor *f = read_factors(L, 1, fname, &k);
  doe_common c;
  read_common(L, 1, fname, &c, 3);
  doe_ccd_options o;
  memset(&o, 0, sizeof o);
  int at = dsl_push_field(L, 1, "alpha");            /* alpha */
  lua_pop(L, 1);
  if (at == LUA_TNUMBER) {
    o.alpha_kind = DOE_ALPHA_VALUE;
    o.alpha = dsl_get_number(L, 1, fname, "alpha", 0, DSL_POSITIVE, NULL);
  } else {
    static const char *const kinds[] = { "rotatable", "face", "orthogonal", NULL };
    o.alpha_kind = (doe_alpha_kind)dsl_get_option(L, 1, fname, "alpha", kinds, 0);
  }
  o.inscribed = dsl_get_boolean(L, 1, fname, "inscribed", 0);
  const char *g[32];
  o.ngen = read_generators(L, 1, fname, g, 32);
  o.generators = g;
  o.core_resolution = (int)dsl_get_integer(L, 1, fname, "resolution", 0, DSL_POSITIVE);
  o.axial_center = (size_t)dsl_get_integer(L, 1, fname, "axial_center", 0, DSL_NONNEGATIVE);
  l_design *u = new_design_ud(L);
  doe_design *d = NULL;
  ds_error err;
  ds_status st = doe_central_composite(f, k, &o, &c, &d, &err);
  return finish_ctor(L, u, st, d, &err, fname);
}

static int l_doe_box_behnken(lua_State *L) {
  const char *fname = "doe.box_behnken";
  static const char *const known[] = { KNOWN_COMMON, NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  size_t k;
  doe_factor *f = read_factors(L, 1, fname, &k);
  doe_common c;
  read_common(L, 1, fname, &c, 3);
  l_design *u = new_design_ud(L);
  doe_design *d = NULL;
  ds_error err;
  ds_status st = doe_box_behnken(f, k, &c, &d, &err);
  return finish_ctor(L, u, st, d, &err, fname);
}

static int l_doe_latin_hypercube(lua_State *L) {
  const char *fname = "doe.latin_hypercube";
  static const char *const known[] = { "factors", "seed", "randomize", "runs", "starts", "iterations", "centered", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  size_t k;
  doe_factor *f = read_factors(L, 1, fname, &k);
  doe_common c;
  read_common(L, 1, fname, &c, 0);
  size_t runs = (size_t)dsl_get_integer(L, 1, fname, "runs", 0, DSL_REQUIRED | DSL_POSITIVE);
  size_t starts = (size_t)dsl_get_integer(L, 1, fname, "starts", 5, DSL_POSITIVE);
  size_t iters = (size_t)dsl_get_integer(L, 1, fname, "iterations", (lua_Integer)(200 * runs), DSL_NONNEGATIVE);
  int centred = dsl_get_boolean(L, 1, fname, "centered", 0);
  l_design *u = new_design_ud(L);
  doe_design *d = NULL;
  ds_error err;
  ds_status st = doe_latin_hypercube(f, k, runs, starts, iters, centred, &c, &d, &err);
  return finish_ctor(L, u, st, d, &err, fname);
}

static const char *const model_opts[] = { "linear", "interactions", "quadratic", NULL };

static int l_doe_d_optimal(lua_State *L) {
  const char *fname = "doe.d_optimal";
  static const char *const known[] = { "factors", "seed", "randomize", "runs", "model", "candidates", "levels", "tries", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  size_t k;
  doe_factor *f = read_factors(L, 1, fname, &k);     /* buf */
  doe_common c;
  read_common(L, 1, fname, &c, 0);
  size_t runs = (size_t)dsl_get_integer(L, 1, fname, "runs", 0, DSL_REQUIRED | DSL_POSITIVE);
  doe_model_kind model = (doe_model_kind)dsl_get_option(L, 1, fname, "model", model_opts, -1);
  size_t levels = (size_t)dsl_get_integer(L, 1, fname, "levels", 0, DSL_NONNEGATIVE);
  size_t tries = (size_t)dsl_get_integer(L, 1, fname, "tries", 10, DSL_POSITIVE);
  double *cand = NULL;
  size_t ncand = 0;
  int ct = dsl_push_field(L, 1, "candidates");        /* buf cands */
  if (ct != LUA_TNIL) {
    doe_design *cd = dsl_test_design(L, -1);
    if (cd) {
      /* candidates from another design: its natural values, coded on ours */
      ncand = cd->n;
      cand = scratch(L, ncand * k * sizeof *cand);    /* buf cands cbuf */
      for (size_t j = 0; j < k; j++) {
        int q = doe_find_factor(cd, f[j].name);
        if (q < 0) dsl_error(L, fname, "the candidate design has no factor '%s'", f[j].name);
        for (size_t r = 0; r < ncand; r++) cand[r * k + j] = doe_to_coded(&f[j], cd->x[r * cd->k + (size_t)q]);
      }
    } else if (ct == LUA_TTABLE) {
      ncand = (size_t)luaL_len(L, -1);
      if (ncand == 0) dsl_error(L, fname, "field 'candidates' is empty");
      cand = scratch(L, ncand * k * sizeof *cand);    /* buf cands cbuf */
      for (size_t r = 0; r < ncand; r++) {
        if (lua_geti(L, -2, (lua_Integer)r + 1) != LUA_TTABLE)   /* .. cands cbuf pt */
          dsl_error(L, fname, "candidates[%zu] must be a table of factor values by name", r + 1);
        for (size_t j = 0; j < k; j++) {
          if (lua_getfield(L, -1, f[j].name) != LUA_TNUMBER)       /* .. pt v */
            dsl_error(L, fname, "candidates[%zu] lacks a number for factor '%s'", r + 1, f[j].name);
          cand[r * k + j] = doe_to_coded(&f[j], lua_tonumber(L, -1));
          lua_pop(L, 1);
        }
        lua_pop(L, 1);                                 /* buf cands cbuf */
      }
    } else
      dsl_error(L, fname, "field 'candidates' must be a design or an array of points (got %s)", luaL_typename(L, -1));
  }
  l_design *u = new_design_ud(L);
  doe_design *d = NULL;
  ds_error err;
  ds_status st = doe_d_optimal(f, k, runs, model, cand, ncand, levels, tries, &c, &d, &err);
  return finish_ctor(L, u, st, d, &err, fname);
}

static int l_doe_load(lua_State *L) {
  const char *fname = "doe.load";
  const char *path = dsl_check_path_arg(L, 1, fname);
  const char *resp[64];
  size_t nresp = 0;
  int has_opts = lua_type(L, 2) == LUA_TTABLE;
  if (!lua_isnoneornil(L, 2) && !has_opts) dsl_error(L, fname, "argument #2 (options) must be a table");
  if (has_opts) {
    static const char *const known[] = { "responses", "units", NULL };
    dsl_check_known_fields(L, 2, fname, known);
    int t = dsl_push_field(L, 2, "responses");        /* resp */
    if (t == LUA_TTABLE) {
      lua_Integer n = luaL_len(L, -1);
      if (n > 64) dsl_error(L, fname, "at most 64 response columns");
      for (lua_Integer i = 1; i <= n; i++) {
        if (lua_geti(L, -1, i) != LUA_TSTRING) dsl_error(L, fname, "responses[%lld] must be a column name", (long long)i);
        resp[nresp++] = lua_tostring(L, -1);          /* anchored by the table */
        lua_pop(L, 1);
      }
    } else if (t != LUA_TNIL)
      dsl_error(L, fname, "field 'responses' must be an array of column names");
    lua_pop(L, 1);
  }
  l_design *u = new_design_ud(L);                     /* ud */
  int ud = lua_gettop(L);
  doe_design *d = NULL;
  ds_error err;
  int had_sidecar = 0;
  ds_status st = doe_file_load(path, resp, nresp, &d, &had_sidecar, &err);
  if (st) dsl_raise(L, fname, &err);
  u->d = d;
  /* units = { mean_alpha = "deg" }: columns of a foreign file written in
  ** those units are converted to SI (a sidecar already says they are SI) */
  if (has_opts && dsl_push_field(L, 2, "units") == LUA_TTABLE) {   /* ud units */
    if (had_sidecar) dsl_error(L, fname, "field 'units' applies to files without a sidecar (values in a dynstab design file are SI)");
    lua_pushnil(L);
    while (lua_next(L, -2)) {                        /* ud units name unit */
      const char *fn = lua_tostring(L, -2), *un = lua_tostring(L, -1);
      int j = lua_type(L, -2) == LUA_TSTRING ? doe_find_factor(d, fn) : -1;
      if (j < 0) dsl_error(L, fname, "units: '%s' is not a factor column", lua_type(L, -2) == LUA_TSTRING ? fn : "?");
      if (lua_type(L, -1) != LUA_TSTRING) dsl_error(L, fname, "units.%s must be a unit name such as \"deg\"", fn);
      /* UDUNITS-2 conversion (affine units such as degC included): the
      ** column and its range become SI; the coding, linear, is unchanged */
      doe_factor *fa = &d->factors[j];
      double *col = malloc((d->n + 2) * sizeof *col);
      if (!col) dsl_error(L, fname, "out of memory");
      for (size_t r = 0; r < d->n; r++) col[r] = d->x[r * d->k + (size_t)j];
      col[d->n] = fa->low, col[d->n + 1] = fa->high;
      ds_unit_si si;
      ds_error uerr;
      if (ds_unit_convert_to_si(un, col, d->n + 2, &si, &uerr)) {
        free(col);
        dsl_error(L, fname, "units: factor '%s': %s", fn, uerr.message);
      }
      for (size_t r = 0; r < d->n; r++) d->x[r * d->k + (size_t)j] = col[r];
      fa->low = col[d->n], fa->high = col[d->n + 1];
      free(col);
      /* the unit shown is the file's when the display table knows it, else SI */
      double shown;
      int displayable = strlen(un) < DOE_UNIT_MAX && dsl_unit_from_si(un, 1.0, &shown);
      snprintf(fa->unit, sizeof fa->unit, "%s", displayable ? un : strlen(si.si_unit) < DOE_UNIT_MAX ? si.si_unit : "");
      lua_pop(L, 1);                                 /* ud units name */
    }
  }
  lua_pushvalue(L, ud);                              /* ... ud */
  return 1;
}

/* ------------------------------------------------------------- the design */

static int l_design_gc(lua_State *L) {
  l_design *u = luaL_checkudata(L, 1, DSL_DESIGN);
  doe_free(u->d);
  u->d = NULL;
  return 0;
}

static int l_design_len(lua_State *L) {
  doe_design *d = dsl_check_design(L, 1, "#design");
  lua_pushinteger(L, (lua_Integer)d->n);
  return 1;
}

static void push_coded_table(lua_State *L, const doe_design *d, size_t r) {
  lua_createtable(L, 0, (int)d->k);                  /* coded */
  for (size_t j = 0; j < d->k; j++) {
    lua_pushnumber(L, d->coded[r * d->k + j]);       /* coded v */
    lua_setfield(L, -2, d->factors[j].name);         /* coded */
  }
}

static void push_row(lua_State *L, const doe_design *d, size_t r) {
  lua_createtable(L, 0, (int)(d->k + d->nresp + 5)); /* row */
  lua_pushinteger(L, d->run_order[r]), lua_setfield(L, -2, "run_order");
  lua_pushinteger(L, d->std_order[r]), lua_setfield(L, -2, "std_order");
  lua_pushinteger(L, d->block[r]), lua_setfield(L, -2, "block");
  lua_pushinteger(L, d->pt_type[r]), lua_setfield(L, -2, "pt_type");
  for (size_t j = 0; j < d->k; j++) {
    lua_pushnumber(L, d->x[r * d->k + j]);           /* row v */
    lua_setfield(L, -2, d->factors[j].name);         /* row */
  }
  for (size_t j = 0; j < d->nresp; j++) {
    double v = d->resp[j * d->n + r];
    if (isnan(v)) continue;                          /* not measured: nil */
    lua_pushnumber(L, v);
    lua_setfield(L, -2, d->resp_name[j]);
  }
  push_coded_table(L, d, r);                         /* row coded */
  lua_setfield(L, -2, "coded");                      /* row */
}

static size_t check_run(lua_State *L, const doe_design *d, int arg, const char *fname) {
  int isint = 0;
  lua_Integer i = lua_tointegerx(L, arg, &isint);
  if (!isint) dsl_error(L, fname, "argument #%d (run) must be an integer (got %s)", arg, luaL_typename(L, arg));
  if (i < 1 || (size_t)i > d->n) dsl_error(L, fname, "run %lld is outside 1..%zu", (long long)i, d->n);
  return (size_t)(i - 1);
}

static int l_design_coded(lua_State *L) {
  doe_design *d = dsl_check_design(L, 1, "design:coded");
  push_coded_table(L, d, check_run(L, d, 2, "design:coded"));
  return 1;
}

static int l_design_column(lua_State *L) {
  const char *fname = "design:column";
  doe_design *d = dsl_check_design(L, 1, fname);
  const char *name = dsl_check_string_arg(L, 2, fname, "column name");
  int j = doe_find_factor(d, name), r = doe_find_response(d, name);
  const int *ints = strcmp(name, "run_order") == 0 ? d->run_order : strcmp(name, "std_order") == 0 ? d->std_order
                  : strcmp(name, "block") == 0 ? d->block : strcmp(name, "pt_type") == 0 ? d->pt_type : NULL;
  if (j < 0 && r < 0 && !ints) dsl_error(L, fname, "no column '%s' (factors, responses, run_order, std_order, block, pt_type)", name);
  lua_createtable(L, (int)d->n, 0);                  /* arr */
  for (size_t i = 0; i < d->n; i++) {
    if (ints) lua_pushinteger(L, ints[i]);
    else lua_pushnumber(L, j >= 0 ? d->x[i * d->k + (size_t)j] : d->resp[(size_t)r * d->n + i]);   /* arr v (NaN: not measured) */
    lua_rawseti(L, -2, (lua_Integer)i + 1);          /* arr */
  }
  return 1;
}

static int l_design_add_response(lua_State *L) {
  const char *fname = "design:add_response";
  doe_design *d = dsl_check_design(L, 1, fname);
  const char *name = dsl_check_string_arg(L, 2, fname, "response name");
  if (lua_type(L, 3) != LUA_TTABLE && lua_type(L, 3) != LUA_TUSERDATA)
    dsl_error(L, fname, "argument #3 (values) must be an array of %zu numbers", d->n);
  lua_Integer len = luaL_len(L, 3);
  if ((size_t)len != d->n) dsl_error(L, fname, "response '%s' needs %zu values, one per run in run order (got %lld)", name, d->n, (long long)len);
  double *v = scratch(L, d->n * sizeof *v);          /* buf */
  for (size_t i = 0; i < d->n; i++) {
    int t = lua_geti(L, 3, (lua_Integer)i + 1);      /* buf v */
    if (t != LUA_TNUMBER) dsl_error(L, fname, "values[%zu] must be a number (0/0 for a run not measured; got %s)", i + 1, luaL_typename(L, -1));
    v[i] = lua_tonumber(L, -1);
    lua_pop(L, 1);                                   /* buf */
  }
  ds_error err;
  if (doe_add_response(d, name, v, &err) != DS_OK) dsl_raise(L, fname, &err);
  lua_settop(L, 1);                                  /* design, for chaining */
  return 1;
}

/* design:save(path [, { format = "dynstab" | "minitab" | "jmp" }]) */
static int l_design_save(lua_State *L) {
  const char *fname = "design:save";
  doe_design *d = dsl_check_design(L, 1, fname);
  const char *path = dsl_check_path_arg(L, 2, fname);
  doe_file_layout layout = DOE_LAYOUT_DYNSTAB;
  if (!lua_isnoneornil(L, 3)) {
    static const char *const known[] = { "format", NULL };
    static const char *const layouts[] = { "dynstab", "minitab", "jmp", NULL };
    dsl_check_table(L, 3, fname);
    dsl_check_known_fields(L, 3, fname, known);
    layout = (doe_file_layout)dsl_get_option(L, 3, fname, "format", layouts, 0);
  }
  ds_error err;
  if (doe_file_save_as(d, path, layout, &err) != DS_OK) dsl_raise(L, fname, &err);
  lua_settop(L, 1);
  return 1;
}

static int l_design_d_efficiency(lua_State *L) {
  const char *fname = "design:d_efficiency";
  doe_design *d = dsl_check_design(L, 1, fname);
  int m = DOE_MODEL_LINEAR;
  if (!lua_isnoneornil(L, 2)) {
    const char *s = dsl_check_string_arg(L, 2, fname, "model");
    if (!doe_model_from_name(s, (doe_model_kind *)&m)) dsl_error(L, fname, "model must be 'linear', 'interactions' or 'quadratic' (got '%s')", s);
  }
  double ld, eff;
  ds_error err;
  if (doe_d_efficiency(d, (doe_model_kind)m, &ld, &eff, &err) != DS_OK) dsl_raise(L, fname, &err);
  lua_pushnumber(L, eff);
  lua_pushnumber(L, ld);
  return 2;
}

static int l_design_min_distance(lua_State *L) {
  doe_design *d = dsl_check_design(L, 1, "design:min_distance");
  lua_pushnumber(L, d->n > 1 ? doe_min_distance(d) : NAN);
  return 1;
}

/* Alias structure of a two-level fraction from its generators: the
** defining relation, word length pattern, resolution, and for each main
** effect and two-factor interaction the effects it is aliased with (up to
** three factors), e.g. "A = BD = CE". */
static int l_design_aliases(lua_State *L) {
  const char *fname = "design:aliases";
  doe_design *d = dsl_check_design(L, 1, fname);
  doe_word g[24];
  size_t p = 0;
  ds_error err;
  for (size_t i = 0; i < d->ngen; i++) {
    if (d->generators[i][0] == 'b') continue;        /* block words */
    if (p == 16) dsl_error(L, fname, "more than 16 generators");
    if (doe_parse_generator(d->generators[i], d->k, &g[p], &err) != DS_OK) dsl_raise(L, fname, &err);
    p++;
  }
  size_t nw = ((size_t)1 << p) - 1;
  doe_word *w = scratch(L, (nw ? nw : 1) * sizeof *w);   /* buf */
  doe_defining_relation(g, p, w);
  lua_createtable(L, 0, 4);                          /* buf t */
  lua_createtable(L, (int)nw + 1, 0);                /* buf t def */
  lua_pushstring(L, "I");
  lua_rawseti(L, -2, 1);
  char s[64];
  for (size_t i = 0; i < nw; i++) {
    doe_word_string(w[i], s, sizeof s);
    lua_pushstring(L, s);
    lua_rawseti(L, -2, (lua_Integer)i + 2);
  }
  lua_setfield(L, -2, "defining_relation");          /* buf t */
  size_t wlp[DOE_MAX_FACTORS + 1];
  doe_word_length_pattern(w, nw, d->k, wlp);
  lua_createtable(L, (int)d->k, 0);
  for (size_t l = 1; l <= d->k; l++) lua_pushinteger(L, (lua_Integer)wlp[l]), lua_rawseti(L, -2, (lua_Integer)l);
  lua_setfield(L, -2, "word_length_pattern");
  int res = doe_resolution(w, nw);
  if (res > 0) lua_pushinteger(L, res), lua_setfield(L, -2, "resolution");
  lua_createtable(L, 0, 0);                          /* buf t aliases */
  int na = 0;
  /* main effects first, then the two-factor interactions */
  if (d->k <= DOE_MAX_LETTERS)
    for (size_t pass = 0; pass < 2; pass++)
    for (size_t a = 0; a < d->k; a++)
      for (size_t b = a + pass; b < (pass ? d->k : a + 1); b++) {
        uint32_t e = ((uint32_t)1 << a) | ((uint32_t)1 << b);
        luaL_Buffer buf;
        luaL_buffinit(L, &buf);
        doe_word_string((doe_word){ e, 1 }, s, sizeof s);
        luaL_addstring(&buf, s);
        int any = 0;
        for (size_t i = 0; i < nw; i++) {
          doe_word x = { e ^ w[i].mask, w[i].sign };
          if (__builtin_popcount(x.mask) > 3) continue;
          doe_word_string(x, s, sizeof s);
          luaL_addstring(&buf, " = ");
          luaL_addstring(&buf, s);
          any = 1;
        }
        luaL_pushresult(&buf);                       /* ... aliases str */
        if (any) lua_rawseti(L, -2, ++na);
        else lua_pop(L, 1);
      }
  lua_setfield(L, -2, "aliases");                    /* buf t */
  return 1;
}

/* design:replicate(r): every run repeated r times, in the layout of a
** campaign's runs (doe_expand_replicates). */
static int l_design_replicate(lua_State *L) {
  const char *fname = "design:replicate";
  doe_design *d = dsl_check_design(L, 1, fname);
  int isint = 0;
  lua_Integer r = lua_tointegerx(L, 2, &isint);
  if (!isint || r < 1 || r > 100000) dsl_error(L, fname, "argument #2 (replicates) must be an integer from 1 to 100000");
  l_design *u = new_design_ud(L);                     /* ud */
  u->d = doe_expand_replicates(d, (size_t)r);
  if (!u->d) dsl_error(L, fname, "out of memory");
  return 1;
}

/* design:serialize(): the CSV and sidecar text design:save would write. */
static int l_design_serialize(lua_State *L) {
  const char *fname = "design:serialize";
  doe_design *d = dsl_check_design(L, 1, fname);
  char *csv = NULL, *json = NULL;
  ds_error err;
  if (doe_file_format(d, &csv, &json, &err) != DS_OK) dsl_raise(L, fname, &err);
  /* copy into scratch first so that a memory error in Lua cannot leak them */
  size_t lc = strlen(csv), lj = strlen(json);
  char *buf = scratch(L, lc + lj + 2);                /* buf */
  memcpy(buf, csv, lc + 1);
  memcpy(buf + lc + 1, json, lj + 1);
  free(csv), free(json);
  lua_pushlstring(L, buf, lc);                        /* buf csv */
  lua_pushlstring(L, buf + lc + 1, lj);               /* buf csv json */
  return 2;
}

static int l_design_factor(lua_State *L) {
  const char *fname = "design:factor";
  doe_design *d = dsl_check_design(L, 1, fname);
  const char *name = dsl_check_string_arg(L, 2, fname, "factor name");
  int j = doe_find_factor(d, name);
  if (j < 0) dsl_error(L, fname, "no factor '%s'", name);
  const doe_factor *f = &d->factors[j];
  lua_createtable(L, 0, 6);
  lua_pushstring(L, f->name), lua_setfield(L, -2, "name");
  if (f->unit[0]) lua_pushstring(L, f->unit), lua_setfield(L, -2, "unit");
  lua_pushnumber(L, f->low), lua_setfield(L, -2, "low");
  lua_pushnumber(L, f->high), lua_setfield(L, -2, "high");
  lua_pushstring(L, "linear"), lua_setfield(L, -2, "coding");
  if (f->nlevels > 2) {
    lua_pushinteger(L, (lua_Integer)f->nlevels), lua_setfield(L, -2, "nlevels");
    if (f->levels_given) {
      lua_createtable(L, (int)f->nlevels, 0);
      for (size_t i = 0; i < f->nlevels; i++) lua_pushnumber(L, f->levels[i]), lua_rawseti(L, -2, (lua_Integer)i + 1);
      lua_setfield(L, -2, "levels");
    }
  }
  return 1;
}

static int l_design_index(lua_State *L) {
  doe_design *d = dsl_check_design(L, 1, "design");
  int isint = 0;
  lua_Integer i = lua_tointegerx(L, 2, &isint);
  if (isint) {
    if (i < 1 || (size_t)i > d->n) return 0;
    push_row(L, d, (size_t)(i - 1));
    return 1;
  }
  if (lua_type(L, 2) != LUA_TSTRING) return 0;
  const char *key = lua_tostring(L, 2);
  luaL_getmetafield(L, 1, "methods");                 /* methods */
  if (lua_getfield(L, -1, key) != LUA_TNIL) return 1; /* methods fn */
  lua_pop(L, 2);
  if (strcmp(key, "type") == 0) return lua_pushstring(L, doe_type_name(d->type)), 1;
  if (strcmp(key, "runs") == 0) return lua_pushinteger(L, (lua_Integer)d->n), 1;
  if (strcmp(key, "seed") == 0) return lua_pushinteger(L, (lua_Integer)d->seed), 1;
  if (strcmp(key, "randomized") == 0) return lua_pushboolean(L, d->randomized), 1;
  if (strcmp(key, "center") == 0) return lua_pushinteger(L, (lua_Integer)d->center), 1;
  if (strcmp(key, "blocks") == 0) return lua_pushinteger(L, (lua_Integer)d->nblocks), 1;
  if (strcmp(key, "replicates") == 0) return lua_pushinteger(L, (lua_Integer)d->replicates), 1;
  if (strcmp(key, "inscribed") == 0) return lua_pushboolean(L, d->inscribed), 1;
  if (strcmp(key, "alpha") == 0) {
    if (isnan(d->alpha)) return 0;
    return lua_pushnumber(L, d->alpha), 1;
  }
  if (strcmp(key, "model") == 0) {
    if (!d->model[0]) return 0;
    return lua_pushstring(L, d->model), 1;
  }
  if (strcmp(key, "factors") == 0 || strcmp(key, "responses") == 0 || strcmp(key, "generators") == 0) {
    size_t n = key[0] == 'f' ? d->k : key[0] == 'r' ? d->nresp : d->ngen;
    lua_createtable(L, (int)n, 0);
    for (size_t j = 0; j < n; j++) {
      lua_pushstring(L, key[0] == 'f' ? d->factors[j].name : key[0] == 'r' ? d->resp_name[j] : d->generators[j]);
      lua_rawseti(L, -2, (lua_Integer)j + 1);
    }
    return 1;
  }
  return 0;
}

static int l_design_tostring(lua_State *L) {
  doe_design *d = dsl_check_design(L, 1, "design");
  /* column headers carry the display unit: "frequency [Hz]"; the scratch
  ** buffers go on the stack before the luaL_Buffer, which must stay on top */
  size_t ncol = d->k + d->nresp;
  char (*head)[96] = scratch(L, (ncol ? ncol : 1) * sizeof *head);   /* buf */
  int *w = scratch(L, (ncol ? ncol : 1) * sizeof *w);                /* buf buf */
  for (size_t j = 0; j < ncol; j++) {
    if (j < d->k) {
      const doe_factor *f = &d->factors[j];
      if (f->unit[0]) snprintf(head[j], sizeof head[j], "%s [%s]", f->name, f->unit);
      else snprintf(head[j], sizeof head[j], "%s", f->name);
    } else
      snprintf(head[j], sizeof head[j], "%s", d->resp_name[j - d->k]);
    w[j] = (int)strlen(head[j]) < 11 ? 11 : (int)strlen(head[j]);
  }
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  char line[512];
  snprintf(line, sizeof line, "%s design: %zu factor%s, %zu runs", doe_type_name(d->type), d->k, d->k == 1 ? "" : "s", d->n);
  luaL_addstring(&b, line);
  if (!isnan(d->alpha)) snprintf(line, sizeof line, ", alpha %.6g%s", d->alpha, d->inscribed ? " (inscribed)" : ""), luaL_addstring(&b, line);
  if (d->nblocks > 1) snprintf(line, sizeof line, ", %zu blocks", d->nblocks), luaL_addstring(&b, line);
  for (size_t i = 0; i < d->ngen; i++) luaL_addstring(&b, i ? " " : ", generators "), luaL_addstring(&b, d->generators[i]);
  if (d->type != DOE_EXTERNAL) {
    snprintf(line, sizeof line, d->randomized ? ", run order randomised (seed %llu)" : ", standard order", (unsigned long long)d->seed);
    luaL_addstring(&b, line);
  }
  luaL_addstring(&b, "\n");
  luaL_addstring(&b, "run_order std_order block pt_type");
  for (size_t j = 0; j < ncol; j++) snprintf(line, sizeof line, "  %*s", w[j], head[j]), luaL_addstring(&b, line);
  luaL_addstring(&b, "\n");
  size_t shown = d->n > 200 ? 200 : d->n;
  for (size_t r = 0; r < shown; r++) {
    snprintf(line, sizeof line, "%9d %9d %5d %7d", d->run_order[r], d->std_order[r], d->block[r], d->pt_type[r]);
    luaL_addstring(&b, line);
    for (size_t j = 0; j < ncol; j++) {
      double v = j < d->k ? shown_value(&d->factors[j], d->x[r * d->k + j]) : d->resp[(j - d->k) * d->n + r];
      if (isnan(v)) snprintf(line, sizeof line, "  %*s", w[j], "-");
      else snprintf(line, sizeof line, "  %*.6g", w[j], v);
      luaL_addstring(&b, line);
    }
    luaL_addstring(&b, "\n");
  }
  if (shown < d->n) snprintf(line, sizeof line, "... %zu more runs\n", d->n - shown), luaL_addstring(&b, line);
  luaL_pushresult(&b);
  return 1;
}

/* ------------------------------------------------------------- analysis */

static l_fit *check_fit(lua_State *L, int idx, const char *fname) {
  l_fit *u = dsl_check_object(L, idx, DSL_DOE_FIT, fname, "a design fit");
  if (!u->valid) dsl_error(L, fname, "the fit has been closed");
  return u;
}

static int l_fit_gc(lua_State *L) {
  l_fit *u = luaL_checkudata(L, 1, DSL_DOE_FIT);
  if (u->valid) sid_rs_fit_free(&u->fit);
  doe_free(u->d);
  u->d = NULL;
  u->valid = 0;
  return 0;
}

static void set_num(lua_State *L, const char *key, double v) {
  if (isnan(v)) return;                              /* not applicable: nil */
  lua_pushnumber(L, v);
  lua_setfield(L, -2, key);
}

static void push_term(lua_State *L, const sid_rs_term *t) {
  lua_createtable(L, 0, 7);
  lua_pushstring(L, t->name), lua_setfield(L, -2, "name");
  set_num(L, "coef", t->coef);
  set_num(L, "effect", t->effect);
  set_num(L, "se", t->se);
  set_num(L, "t", t->t);
  set_num(L, "p", t->p);
  set_num(L, "ss", t->ss);
}

static doe_model_kind default_model(const doe_design *d) {
  switch (d->type) {
    case DOE_CENTRAL_COMPOSITE:
    case DOE_BOX_BEHNKEN: return DOE_MODEL_QUADRATIC;
    case DOE_PLACKETT_BURMAN: return DOE_MODEL_LINEAR;
    case DOE_D_OPTIMAL: {
      doe_model_kind m;
      if (doe_model_from_name(d->model, &m)) return m;
      return DOE_MODEL_LINEAR;
    }
    case DOE_LATIN_HYPERCUBE: return d->n > (d->k + 1) * (d->k + 2) / 2 ? DOE_MODEL_QUADRATIC : DOE_MODEL_LINEAR;
    default: return d->n > 1 + d->k + d->k * (d->k - 1) / 2 ? DOE_MODEL_INTERACTIONS : DOE_MODEL_LINEAR;
  }
}

static int l_doe_analyze(lua_State *L) {
  const char *fname = "doe.analyze";
  doe_design *d = dsl_check_design(L, 1, fname);
  doe_model_kind model = default_model(d);
  double alpha = 0.05;
  if (!lua_isnoneornil(L, 3)) {
    static const char *const known[] = { "model", "alpha", NULL };
    dsl_check_table(L, 3, fname);
    dsl_check_known_fields(L, 3, fname, known);
    model = (doe_model_kind)dsl_get_option(L, 3, fname, "model", model_opts, (int)model);
    alpha = dsl_get_number_range(L, 3, fname, "alpha", 0.05, 0, NULL, 1e-6, 0.5);
  }
  char rname[DOE_NAME_MAX] = "response";
  const double *y = NULL;
  if (lua_type(L, 2) == LUA_TSTRING) {
    const char *name = lua_tostring(L, 2);
    int j = doe_find_response(d, name);
    if (j < 0) dsl_error(L, fname, "the design has no response '%s' (add it with design:add_response)", name);
    y = d->resp + (size_t)j * d->n;
    snprintf(rname, sizeof rname, "%s", name);
  } else if (lua_type(L, 2) == LUA_TTABLE) {
    lua_Integer len = luaL_len(L, 2);
    if ((size_t)len != d->n) dsl_error(L, fname, "argument #2 needs %zu response values, one per run (got %lld)", d->n, (long long)len);
    double *v = scratch(L, d->n * sizeof *v);        /* buf */
    for (size_t i = 0; i < d->n; i++) {
      if (lua_geti(L, 2, (lua_Integer)i + 1) != LUA_TNUMBER)
        dsl_error(L, fname, "response value %zu must be a number (got %s)", i + 1, luaL_typename(L, -1));
      v[i] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
    y = v;
  } else
    dsl_error(L, fname, "argument #2 must be a response name or an array of values (got %s)", luaL_typename(L, 2));
  l_fit *u = lua_newuserdatauv(L, sizeof *u, 0);      /* .. fit */
  u->valid = 0;
  u->d = NULL;
  luaL_setmetatable(L, DSL_DOE_FIT);
  snprintf(u->response, sizeof u->response, "%s", rname);
  ds_error err;
  if (sid_rs_fit_design(d, y, model, alpha, &u->fit, &err) != DS_OK) dsl_raise(L, fname, &err);
  u->valid = 1;
  u->d = doe_copy(d);
  if (!u->d) dsl_error(L, fname, "out of memory");
  return 1;
}

static int l_fit_anova(lua_State *L) {
  l_fit *u = check_fit(L, 1, "fit:anova");
  const sid_rs_fit *f = &u->fit;
  lua_createtable(L, (int)f->nanova, 0);
  for (size_t i = 0; i < f->nanova; i++) {
    const sid_anova_row *r = &f->anova[i];
    lua_createtable(L, 0, 7);
    const char *s = r->source;
    while (*s == ' ') s++;
    lua_pushstring(L, s), lua_setfield(L, -2, "source");
    lua_pushinteger(L, r->level), lua_setfield(L, -2, "level");
    lua_pushnumber(L, r->df), lua_setfield(L, -2, "df");
    set_num(L, "ss", r->ss);
    set_num(L, "ms", r->ms);
    set_num(L, "f", r->f);
    set_num(L, "p", r->p);
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  return 1;
}

static int l_fit_pareto(lua_State *L) {
  l_fit *u = check_fit(L, 1, "fit:pareto");
  const sid_rs_fit *f = &u->fit;
  lua_createtable(L, (int)f->npareto, 3);            /* t */
  for (size_t i = 0; i < f->npareto; i++) {
    const sid_rs_term *t = &f->terms[f->pareto[i]];
    lua_createtable(L, 0, 4);
    lua_pushstring(L, t->name), lua_setfield(L, -2, "name");
    lua_pushnumber(L, f->pareto_t[i]), lua_setfield(L, -2, "t");
    lua_pushnumber(L, fabs(f->pareto_t[i])), lua_setfield(L, -2, "abs_t");
    set_num(L, "effect", t->effect);
    lua_pushboolean(L, fabs(f->pareto_t[i]) > f->pareto_ref), lua_setfield(L, -2, "significant");
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  set_num(L, "reference", f->pareto_ref);
  lua_pushstring(L, f->lenth ? "lenth" : "t"), lua_setfield(L, -2, "method");
  set_num(L, "alpha", f->alpha_level);
  if (f->lenth) set_num(L, "pse", f->lenth_pse);
  return 1;
}

static int l_fit_predict(lua_State *L) {
  const char *fname = "fit:predict";
  l_fit *u = check_fit(L, 1, fname);
  dsl_check_table(L, 2, fname);
  const doe_design *d = u->d;
  double x[DOE_MAX_FACTORS];
  for (size_t j = 0; j < d->k; j++) {
    char field[DOE_NAME_MAX];
    snprintf(field, sizeof field, "%s", d->factors[j].name);
    double v = dsl_get_number(L, 2, fname, field, 0, DSL_REQUIRED, d->factors[j].unit[0] ? d->factors[j].unit : NULL);
    x[j] = doe_to_coded(&d->factors[j], v);
  }
  lua_pushnumber(L, sid_rs_predict(&u->fit, x));
  return 1;
}

static int l_fit_index(lua_State *L) {
  l_fit *u = check_fit(L, 1, "fit");
  const sid_rs_fit *f = &u->fit;
  int isint = 0;
  lua_Integer i = lua_tointegerx(L, 2, &isint);
  if (isint) {
    if (i < 1 || (size_t)i > f->p) return 0;
    push_term(L, &f->terms[i - 1]);
    return 1;
  }
  if (lua_type(L, 2) != LUA_TSTRING) return 0;
  const char *key = lua_tostring(L, 2);
  for (size_t j = 0; j < f->p; j++)
    if (strcmp(f->terms[j].name, key) == 0) return push_term(L, &f->terms[j]), 1;
  luaL_getmetafield(L, 1, "methods");
  if (lua_getfield(L, -1, key) != LUA_TNIL) return 1;
  lua_pop(L, 2);
  struct { const char *name; double v; } nums[] = {
    { "r2", f->r2 }, { "r2_adj", f->r2_adj }, { "r2_pred", f->r2_pred }, { "s", f->s }, { "sse", f->sse },
    { "sst", f->sst }, { "press", f->press }, { "df_error", f->df_error }, { "mse", f->mse },
  };
  for (size_t k = 0; k < sizeof nums / sizeof *nums; k++)
    if (strcmp(key, nums[k].name) == 0) {
      if (isnan(nums[k].v)) return 0;
      return lua_pushnumber(L, nums[k].v), 1;
    }
  if (strcmp(key, "n") == 0) return lua_pushinteger(L, (lua_Integer)f->n), 1;
  if (strcmp(key, "model") == 0) return lua_pushstring(L, doe_model_name(f->model)), 1;
  if (strcmp(key, "response") == 0) return lua_pushstring(L, u->response), 1;
  if (strcmp(key, "terms") == 0) {
    lua_createtable(L, (int)f->p, 0);
    for (size_t j = 0; j < f->p; j++) push_term(L, &f->terms[j]), lua_rawseti(L, -2, (lua_Integer)j + 1);
    return 1;
  }
  if (strcmp(key, "removed") == 0) {
    lua_createtable(L, (int)f->nremoved, 0);
    for (size_t j = 0; j < f->nremoved; j++) lua_pushstring(L, f->removed[j]), lua_rawseti(L, -2, (lua_Integer)j + 1);
    return 1;
  }
  if (strcmp(key, "lack_of_fit") == 0) {
    if (!f->has_lof) return 0;
    lua_createtable(L, 0, 6);
    set_num(L, "ss", f->ss_lof);
    set_num(L, "df", f->df_lof);
    set_num(L, "f", f->f_lof);
    set_num(L, "p", f->p_lof);
    set_num(L, "pure_error_ss", f->ss_pe);
    set_num(L, "pure_error_df", f->df_pe);
    return 1;
  }
  if (strcmp(key, "anova") == 0) {
    lua_pushcfunction(L, l_fit_anova);
    lua_pushvalue(L, 1);
    lua_call(L, 1, 1);
    return 1;
  }
  if (strcmp(key, "fitted") == 0 || strcmp(key, "residuals") == 0) {
    const double *v = key[0] == 'f' ? f->fitted : f->residuals;
    lua_createtable(L, (int)u->d->n, 0);
    for (size_t j = 0; j < u->d->n; j++) lua_pushnumber(L, v[j]), lua_rawseti(L, -2, (lua_Integer)j + 1);
    return 1;
  }
  return 0;
}

static int l_fit_len(lua_State *L) {
  lua_pushinteger(L, (lua_Integer)check_fit(L, 1, "#fit")->fit.p);
  return 1;
}

static void add_g(luaL_Buffer *b, const char *fmt, double v, int width) {
  char s[64];
  if (isnan(v)) snprintf(s, sizeof s, "%*s", width, "");
  else snprintf(s, sizeof s, fmt, width, v);
  luaL_addstring(b, s);
}

static int l_fit_tostring(lua_State *L) {
  l_fit *u = check_fit(L, 1, "fit");
  const sid_rs_fit *f = &u->fit;
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  char line[512];
  snprintf(line, sizeof line, "Response surface of %s: %s model in coded factors, %zu runs\n\n", u->response,
           doe_model_name(f->model), f->n);
  luaL_addstring(&b, line);
  snprintf(line, sizeof line, "%-28s %12s %12s %12s %9s %9s\n", "term", "coef", "effect", "se", "t", "p");
  luaL_addstring(&b, line);
  for (size_t j = 0; j < f->p; j++) {
    const sid_rs_term *t = &f->terms[j];
    snprintf(line, sizeof line, "%-28.28s ", t->name);
    luaL_addstring(&b, line);
    add_g(&b, "%*.6g", t->coef, 12), luaL_addstring(&b, " ");
    add_g(&b, "%*.6g", t->effect, 12), luaL_addstring(&b, " ");
    add_g(&b, "%*.6g", t->se, 12), luaL_addstring(&b, " ");
    add_g(&b, "%*.3f", t->t, 9), luaL_addstring(&b, " ");
    add_g(&b, "%*.4f", t->p, 9), luaL_addstring(&b, "\n");
  }
  if (f->nremoved) {
    luaL_addstring(&b, "not estimable in this design (aliased with earlier terms):");
    for (size_t j = 0; j < f->nremoved; j++) luaL_addstring(&b, " "), luaL_addstring(&b, f->removed[j]);
    luaL_addstring(&b, "\n");
  }
  snprintf(line, sizeof line, "\nS = %.6g   R-sq = %.2f%%   R-sq(adj) = %.2f%%   R-sq(pred) = %.2f%%\n", f->s, 100 * f->r2,
           100 * f->r2_adj, 100 * f->r2_pred);
  luaL_addstring(&b, line);
  luaL_addstring(&b, "\nAnalysis of variance\n");
  snprintf(line, sizeof line, "%-28s %5s %12s %12s %10s %9s\n", "source", "df", "adj SS", "adj MS", "F", "p");
  luaL_addstring(&b, line);
  for (size_t i = 0; i < f->nanova; i++) {
    const sid_anova_row *r = &f->anova[i];
    snprintf(line, sizeof line, "%-28.28s %5.0f ", r->source, r->df);
    luaL_addstring(&b, line);
    add_g(&b, "%*.6g", r->ss, 12), luaL_addstring(&b, " ");
    add_g(&b, "%*.6g", r->ms, 12), luaL_addstring(&b, " ");
    add_g(&b, "%*.3f", r->f, 10), luaL_addstring(&b, " ");
    add_g(&b, "%*.4f", r->p, 9), luaL_addstring(&b, "\n");
  }
  if (f->lenth) {
    snprintf(line, sizeof line, "\nNo error degrees of freedom: the Pareto uses Lenth's PSE = %.6g\n", f->lenth_pse);
    luaL_addstring(&b, line);
  }
  luaL_pushresult(&b);
  return 1;
}

/* ------------------------------------------------------------------ Sobol */

static int l_sobol_tostring(lua_State *L) {
  /* argument 1: the result table of sensitivity.sobol; one line per factor */
  lua_getfield(L, 1, "factors");                     /* names */
  lua_Integer n = lua_istable(L, -1) ? luaL_len(L, -1) : 0;
  size_t cap = (size_t)(n + 3) * 160, used = 0;
  char *out = scratch(L, cap);                        /* names buf */
  lua_getfield(L, 1, "n");
  lua_getfield(L, 1, "confidence");                   /* names buf n conf */
  used += (size_t)snprintf(out + used, cap - used, "Sobol indices (Saltelli/Jansen), N = %lld base rows, %g%% bootstrap intervals\n",
                           (long long)lua_tointeger(L, -2), 100 * lua_tonumber(L, -1));
  lua_pop(L, 2);                                      /* names buf */
  used += (size_t)snprintf(out + used, cap - used, "%-20s %8s %20s %8s %20s\n", "factor", "S", "interval", "ST", "interval");
  for (lua_Integer i = 1; i <= n; i++) {
    lua_geti(L, -2, i);                               /* names buf name */
    const char *nm = lua_tostring(L, -1);
    double v[6] = { NAN, NAN, NAN, NAN, NAN, NAN };
    const char *keys[2] = { "S", "ST" };
    for (int q = 0; q < 2 && nm; q++) {
      lua_getfield(L, 1, keys[q]);                    /* .. name S */
      if (lua_istable(L, -1)) lua_getfield(L, -1, nm), v[q * 3] = lua_tonumber(L, -1), lua_pop(L, 1);
      lua_pop(L, 1);                                  /* .. name */
      char ck[8];
      snprintf(ck, sizeof ck, "%s_ci", keys[q]);
      lua_getfield(L, 1, ck);                         /* .. name ci_table */
      if (lua_istable(L, -1) && lua_getfield(L, -1, nm) == LUA_TTABLE) {   /* .. name ci_table ci */
        lua_geti(L, -1, 1), lua_geti(L, -2, 2);       /* .. ci lo hi */
        v[q * 3 + 1] = lua_tonumber(L, -2), v[q * 3 + 2] = lua_tonumber(L, -1);
        lua_pop(L, 2);                                /* .. name ci_table ci */
      }
      lua_settop(L, 4);                               /* t names buf name */
    }
    if (nm && used < cap)
      used += (size_t)snprintf(out + used, cap - used, "%-20.20s %8.4f   [%7.4f, %7.4f] %8.4f   [%7.4f, %7.4f]\n", nm, v[0], v[1],
                               v[2], v[3], v[4], v[5]);
    lua_pop(L, 1);                                    /* names buf */
  }
  lua_pushstring(L, out);                             /* names buf str */
  return 1;
}

/* Computes the indices of y (sid_sobol_points(k, n) values) and pushes the
** result table; names are the k factor names. */
static void push_sobol(lua_State *L, const char *fname, const char (*names)[DOE_NAME_MAX], size_t k, size_t n,
                       const double *y, size_t nboot, double conf, uint64_t seed) {
  sid_sobol_result res;
  ds_error err;
  if (sid_sobol_indices(k, n, y, nboot, conf, seed, &res, &err) != DS_OK) dsl_raise(L, fname, &err);
  /* copy out before anything can raise, then free the C result */
  double *vals = scratch(L, 8 * k * sizeof *vals);    /* vals */
  memcpy(vals, res.S, 8 * k * sizeof *vals);
  double mean = res.mean, var = res.variance;
  sid_sobol_result_free(&res);
  lua_createtable(L, 0, 12);                          /* vals t */
  const char *keys[2] = { "S", "ST" };
  for (int q = 0; q < 2; q++) {
    lua_createtable(L, 0, (int)k);
    for (size_t j = 0; j < k; j++) lua_pushnumber(L, vals[q * k + j]), lua_setfield(L, -2, names[j]);
    lua_setfield(L, -2, keys[q]);
    char ck[8];
    snprintf(ck, sizeof ck, "%s_ci", keys[q]);
    if (nboot) {
      lua_createtable(L, 0, (int)k);
      for (size_t j = 0; j < k; j++) {
        lua_createtable(L, 2, 0);
        lua_pushnumber(L, vals[(2 + 2 * q) * k + j]), lua_rawseti(L, -2, 1);
        lua_pushnumber(L, vals[(3 + 2 * q) * k + j]), lua_rawseti(L, -2, 2);
        lua_setfield(L, -2, names[j]);
      }
      lua_setfield(L, -2, ck);
      snprintf(ck, sizeof ck, "%s_se", keys[q]);
      lua_createtable(L, 0, (int)k);
      for (size_t j = 0; j < k; j++) lua_pushnumber(L, vals[(6 + q) * k + j]), lua_setfield(L, -2, names[j]);
      lua_setfield(L, -2, ck);
    }
  }
  lua_createtable(L, (int)k, 0);
  for (size_t j = 0; j < k; j++) lua_pushstring(L, names[j]), lua_rawseti(L, -2, (lua_Integer)j + 1);
  lua_setfield(L, -2, "factors");
  lua_pushinteger(L, (lua_Integer)n), lua_setfield(L, -2, "n");
  lua_pushinteger(L, (lua_Integer)sid_sobol_points(k, n)), lua_setfield(L, -2, "evaluations");
  lua_pushinteger(L, (lua_Integer)nboot), lua_setfield(L, -2, "bootstrap");
  lua_pushnumber(L, conf), lua_setfield(L, -2, "confidence");
  lua_pushnumber(L, mean), lua_setfield(L, -2, "mean");
  lua_pushnumber(L, var), lua_setfield(L, -2, "variance");
  lua_createtable(L, 0, 2);                           /* vals t mt */
  lua_pushcfunction(L, l_sobol_tostring);
  lua_setfield(L, -2, "__tostring");
  lua_pushstring(L, "dynstab.sobol");
  lua_setfield(L, -2, "__name");
  lua_setmetatable(L, -2);                            /* vals t */
  lua_remove(L, -2);                                  /* t */
}

static void read_sobol_options(lua_State *L, int idx, const char *fname, size_t *nboot, double *conf) {
  *nboot = (size_t)dsl_get_integer(L, idx, fname, "bootstrap", 1000, DSL_NONNEGATIVE);
  *conf = dsl_get_number_range(L, idx, fname, "confidence", 0.95, 0, NULL, 0.5, 0.999);
  if (*nboot > 100000) dsl_error(L, fname, "field 'bootstrap' is limited to 100000 resamples");
}

/* The Saltelli sample over uniform factor ranges, natural units, rows
** ordered as sid_sobol_sample (A, B, AB_1 .. AB_k). */
static double *sobol_points(lua_State *L, const char *fname, const doe_factor *fac, size_t k, size_t n, uint64_t seed) {
  if (n < 2 || n > 10000000) dsl_error(L, fname, "field 'n' must be between 2 and 1e7 (got %zu)", n);
  size_t np = sid_sobol_points(k, n);
  double *u = scratch(L, np * k * sizeof *u);         /* u */
  ds_error err;
  if (sid_sobol_sample(k, n, seed, u, &err) != DS_OK) dsl_raise(L, fname, &err);
  double lo[DOE_MAX_FACTORS], hi[DOE_MAX_FACTORS];
  for (size_t j = 0; j < k; j++) lo[j] = fac[j].low, hi[j] = fac[j].high;
  sid_sobol_scale(k, np, lo, hi, u);
  return u;
}

static void push_point(lua_State *L, const doe_factor *fac, size_t k, const double *x) {
  lua_createtable(L, (int)k, (int)k);                 /* pt */
  for (size_t j = 0; j < k; j++) {
    lua_pushnumber(L, x[j]);
    lua_rawseti(L, -2, (lua_Integer)j + 1);
    lua_pushnumber(L, x[j]);
    lua_setfield(L, -2, fac[j].name);
  }
}

static int l_doe_sobol(lua_State *L) {
  const char *fname = "sensitivity.sobol";
  static const char *const known[] = { "f", "factors", "n", "seed", "bootstrap", "confidence", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  if (dsl_push_field(L, 1, "f") != LUA_TFUNCTION)     /* fn */
    dsl_error(L, fname, "field 'f' is required (a function of a point x, x.name or x[i], returning a number)");
  int fidx = lua_gettop(L);
  size_t k, nboot;
  double conf;
  doe_factor *fac = read_factors(L, 1, fname, &k);   /* fn buf */
  size_t n = (size_t)dsl_get_integer(L, 1, fname, "n", 1024, DSL_POSITIVE);
  uint64_t seed = (uint64_t)dsl_get_integer(L, 1, fname, "seed", 1, DSL_NONNEGATIVE);
  read_sobol_options(L, 1, fname, &nboot, &conf);
  double *u = sobol_points(L, fname, fac, k, n, seed);   /* fn buf u */
  size_t np = sid_sobol_points(k, n);
  double *y = scratch(L, np * sizeof *y);             /* fn buf u y */
  /* Phase 2 of the two-phase API: the model is evaluated here in Lua, one
  ** point at a time, outside any C engine frame. */
  for (size_t r = 0; r < np; r++) {
    lua_pushvalue(L, fidx);                           /* .. f */
    push_point(L, fac, k, u + r * k);                 /* .. f x */
    lua_call(L, 1, 1);                                /* .. v */
    int isnum = 0;
    y[r] = lua_tonumberx(L, -1, &isnum);
    if (!isnum || lua_type(L, -1) != LUA_TNUMBER) dsl_error(L, fname, "f returned %s at sample point %zu; it must return a number", luaL_typename(L, -1), r + 1);
    lua_pop(L, 1);
  }
  char (*names)[DOE_NAME_MAX] = scratch(L, k * sizeof *names);
  for (size_t j = 0; j < k; j++) memcpy(names[j], fac[j].name, DOE_NAME_MAX);
  push_sobol(L, fname, (const char (*)[DOE_NAME_MAX])names, k, n, y, nboot, conf, seed);
  return 1;
}

/* sensitivity.sample{factors, n, seed}: phase 1 for models evaluated
** elsewhere (in chunks, by a campaign, by another program). */
static int l_sobol_sample(lua_State *L) {
  const char *fname = "sensitivity.sample";
  static const char *const known[] = { "factors", "n", "seed", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  size_t k;
  doe_factor *fac = read_factors(L, 1, fname, &k);   /* buf */
  size_t n = (size_t)dsl_get_integer(L, 1, fname, "n", 1024, DSL_POSITIVE);
  uint64_t seed = (uint64_t)dsl_get_integer(L, 1, fname, "seed", 1, DSL_NONNEGATIVE);
  double *u = sobol_points(L, fname, fac, k, n, seed);   /* buf u */
  size_t np = sid_sobol_points(k, n);
  lua_createtable(L, 0, 6);                           /* buf u s */
  lua_createtable(L, (int)np, 0);                     /* buf u s pts */
  for (size_t r = 0; r < np; r++) {
    push_point(L, fac, k, u + r * k);
    lua_rawseti(L, -2, (lua_Integer)r + 1);
  }
  lua_setfield(L, -2, "points");
  lua_createtable(L, (int)k, 0);
  for (size_t j = 0; j < k; j++) lua_pushstring(L, fac[j].name), lua_rawseti(L, -2, (lua_Integer)j + 1);
  lua_setfield(L, -2, "factors");
  lua_pushinteger(L, (lua_Integer)n), lua_setfield(L, -2, "n");
  lua_pushinteger(L, (lua_Integer)seed), lua_setfield(L, -2, "seed");
  return 1;
}

/* sensitivity.indices(sample, y, {bootstrap, confidence}): phase 3. */
static int l_sobol_indices(lua_State *L) {
  const char *fname = "sensitivity.indices";
  dsl_check_table(L, 1, fname);
  size_t n = (size_t)dsl_get_integer(L, 1, fname, "n", 0, DSL_REQUIRED | DSL_POSITIVE);
  lua_Integer seed = dsl_get_integer(L, 1, fname, "seed", 1, DSL_NONNEGATIVE);
  if (dsl_push_field(L, 1, "factors") != LUA_TTABLE)  /* names */
    dsl_error(L, fname, "argument #1 must be the table of sensitivity.sample (it lacks 'factors')");
  size_t k = (size_t)luaL_len(L, -1);
  if (k == 0 || k > DOE_MAX_FACTORS) dsl_error(L, fname, "the sample has %zu factors", k);
  char (*names)[DOE_NAME_MAX] = scratch(L, k * sizeof *names);   /* names nbuf */
  for (size_t j = 0; j < k; j++) {
    if (lua_geti(L, -2, (lua_Integer)j + 1) != LUA_TSTRING) dsl_error(L, fname, "sample factor %zu is not a name", j + 1);
    snprintf(names[j], DOE_NAME_MAX, "%s", lua_tostring(L, -1));
    lua_pop(L, 1);
  }
  size_t np = sid_sobol_points(k, n), ny = 0;
  if (lua_type(L, 2) != LUA_TTABLE) dsl_error(L, fname, "argument #2 must be the array of %zu model values, one per sample point", np);
  ny = (size_t)luaL_len(L, 2);
  if (ny != np) dsl_error(L, fname, "argument #2 has %zu values; the sample has %zu points (n (k + 2))", ny, np);
  double *y = scratch(L, np * sizeof *y);
  for (size_t r = 0; r < np; r++) {
    if (lua_geti(L, 2, (lua_Integer)r + 1) != LUA_TNUMBER) dsl_error(L, fname, "value %zu must be a number (got %s)", r + 1, luaL_typename(L, -1));
    y[r] = lua_tonumber(L, -1);
    lua_pop(L, 1);
  }
  size_t nboot = 1000;
  double conf = 0.95;
  if (!lua_isnoneornil(L, 3)) {
    static const char *const known[] = { "bootstrap", "confidence", NULL };
    dsl_check_table(L, 3, fname);
    dsl_check_known_fields(L, 3, fname, known);
    read_sobol_options(L, 3, fname, &nboot, &conf);
  }
  push_sobol(L, fname, (const char (*)[DOE_NAME_MAX])names, k, n, y, nboot, conf, (uint64_t)seed);
  return 1;
}

/* ------------------------------------------------------------------ open */

int dsl_open_doe(lua_State *L) {
  static const luaL_Reg funcs[] = {
    { "full_factorial", l_doe_full_factorial },
    { "fractional_factorial", l_doe_fractional_factorial },
    { "plackett_burman", l_doe_plackett_burman },
    { "central_composite", l_doe_central_composite },
    { "box_behnken", l_doe_box_behnken },
    { "latin_hypercube", l_doe_latin_hypercube },
    { "d_optimal", l_doe_d_optimal },
    { "load", l_doe_load },
    { "analyze", l_doe_analyze },
    { NULL, NULL },
  };
  static const luaL_Reg design_methods[] = {
    { "coded", l_design_coded },
    { "column", l_design_column },
    { "add_response", l_design_add_response },
    { "save", l_design_save },
    { "factor", l_design_factor },
    { "aliases", l_design_aliases },
    { "d_efficiency", l_design_d_efficiency },
    { "min_distance", l_design_min_distance },
    { "replicate", l_design_replicate },
    { "serialize", l_design_serialize },
    { NULL, NULL },
  };
  static const luaL_Reg design_meta[] = {
    { "__index", l_design_index },
    { "__len", l_design_len },
    { "__tostring", l_design_tostring },
    { "__gc", l_design_gc },
    { NULL, NULL },
  };
  static const luaL_Reg fit_methods[] = {
    { "anova", l_fit_anova },
    { "pareto", l_fit_pareto },
    { "predict", l_fit_predict },
    { NULL, NULL },
  };
  static const luaL_Reg fit_meta[] = {
    { "__index", l_fit_index },
    { "__len", l_fit_len },
    { "__tostring", l_fit_tostring },
    { "__gc", l_fit_gc },
    { NULL, NULL },
  };
  dsl_new_class(L, DSL_DESIGN, design_methods, design_meta);
  dsl_new_class(L, DSL_DOE_FIT, fit_methods, fit_meta);
  luaL_newlib(L, funcs);                              /* doe */
  lua_setglobal(L, "doe");                            /* (empty) */
  static const luaL_Reg sens[] = {
    { "sobol", l_doe_sobol }, { "sample", l_sobol_sample }, { "indices", l_sobol_indices }, { NULL, NULL },
  };
  luaL_newlib(L, sens);                               /* sensitivity */
  lua_setglobal(L, "sensitivity");                    /* (empty) */
  return 0;
}
