/*
** l_estimate.c — the estimate as a Lua object (l_estimate.h). Every
** estimator's result: prints as a table (parameter, value, standard errors,
** truth, error, percent error), indexes by parameter name (fit.Cmq) and by
** regressor name (fit.qhat, fit["alpha:qhat"]) to a plain table with value,
** std_error, std_error_colored, crb, truth, error; fit statistics as fields
** (fit.fit_error, fit.r2, fit.f, fit.press, fit.pse, fit.nsamples);
** fit:params(), fit:correlation(), fit:totable(), fit:with_uncertainty();
** fit[i] is parameter i.
*/
#include "l_estimate.h"

#include <lauxlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"

typedef struct l_estimate {
  sid_estimate e;
  int valid;
} l_estimate;

sid_estimate *dsl_new_estimate(lua_State *L, const char *method) {
  l_estimate *u = lua_newuserdatauv(L, sizeof *u, 0); /* ud */
  sid_estimate_init(&u->e, method);
  u->valid = 1;
  luaL_setmetatable(L, DSL_ESTIMATE);
  return &u->e;
}

static l_estimate *check_ud(lua_State *L, int idx, const char *fname) {
  return dsl_check_object(L, idx, DSL_ESTIMATE, fname, "an estimate");
}

const sid_estimate *dsl_check_estimate(lua_State *L, int idx, const char *fname) {
  return &check_ud(L, idx, fname)->e;
}

static int l_estimate_gc(lua_State *L) {
  l_estimate *u = luaL_checkudata(L, 1, DSL_ESTIMATE);
  if (u->valid) sid_estimate_clear(&u->e);
  u->valid = 0;
  return 0;
}

/* NaN means "not known / not computed": nil in Lua. */
static void set_num(lua_State *L, const char *key, double v) {
  if (isnan(v)) return;
  lua_pushnumber(L, v);                               /* t v */
  lua_setfield(L, -2, key);                           /* t */
}

static void push_param(lua_State *L, const sid_param *p) {
  lua_createtable(L, 0, 10);                          /* t */
  lua_pushstring(L, p->name);                         /* t name */
  lua_setfield(L, -2, "name");                        /* t */
  if (p->regressor[0]) {
    lua_pushstring(L, p->regressor);                  /* t reg */
    lua_setfield(L, -2, "regressor");                 /* t */
  }
  set_num(L, "value", p->value);
  set_num(L, "std_error", p->std_error);
  set_num(L, "std_error_colored", p->std_error_colored);
  set_num(L, "crb", p->crb);
  set_num(L, "truth", p->truth);
  if (!isnan(p->truth)) {
    set_num(L, "error", p->value - p->truth);
    if (p->truth != 0) set_num(L, "percent_error", 100.0 * (p->value - p->truth) / fabs(p->truth));
  }
}

static const sid_param *find_param(const sid_estimate *e, const char *key) {
  for (size_t i = 0; i < e->nparams; i++)
    if (strcmp(e->param[i].name, key) == 0) return &e->param[i];
  for (size_t i = 0; i < e->nparams; i++)
    if (e->param[i].regressor[0] && strcmp(e->param[i].regressor, key) == 0) return &e->param[i];
  return NULL;
}

static int l_estimate_index(lua_State *L) {
  l_estimate *u = check_ud(L, 1, "estimate");
  const sid_estimate *e = &u->e;
  int isint = 0;
  lua_Integer i = lua_tointegerx(L, 2, &isint);
  if (isint) {
    if (i >= 1 && (size_t)i <= e->nparams) {
      push_param(L, &e->param[i - 1]);
      return 1;
    }
    return 0;
  }
  if (lua_type(L, 2) != LUA_TSTRING) return 0;
  const char *key = lua_tostring(L, 2);
  const sid_param *p = find_param(e, key);
  const char *renamed = p ? NULL : sid_param_renamed(key);
  if (renamed && (p = find_param(e, renamed)))
    dsl_warning(L, "estimate", "'%s' is now spelled '%s' (one name in every estimator); the old name will go",
                key, renamed);
  if (p) {
    push_param(L, p);
    return 1;
  }
  luaL_getmetafield(L, 1, "methods");                 /* methods */
  if (lua_getfield(L, -1, key) != LUA_TNIL) return 1; /* methods fn */
  lua_pop(L, 2);                                      /* (empty) */
  struct { const char *name; double v; } nums[] = {
    { "fit_error", e->fit_error }, { "r2", e->r2 },   { "f", e->f_statistic }, { "f_statistic", e->f_statistic },
    { "press", e->press },         { "pse", e->pse },
  };
  for (size_t k = 0; k < sizeof nums / sizeof *nums; k++)
    if (strcmp(key, nums[k].name) == 0) {
      if (isnan(nums[k].v)) return 0;
      lua_pushnumber(L, nums[k].v);
      return 1;
    }
  if (strcmp(key, "nsamples") == 0) return lua_pushinteger(L, (lua_Integer)e->nsamples), 1;
  if (strcmp(key, "nparams") == 0) return lua_pushinteger(L, (lua_Integer)e->nparams), 1;
  if (strcmp(key, "iterations") == 0) return lua_pushinteger(L, e->iterations), 1;
  if (strcmp(key, "converged") == 0) return lua_pushboolean(L, e->converged), 1;
  if (strcmp(key, "method") == 0) return lua_pushstring(L, e->method), 1;
  if (strcmp(key, "model") == 0) return lua_pushstring(L, e->model), 1;
  if (strcmp(key, "message") == 0) {
    if (!e->message[0]) return 0;
    return lua_pushstring(L, e->message), 1;
  }
  return 0;
}

static int l_estimate_len(lua_State *L) {
  lua_pushinteger(L, (lua_Integer)check_ud(L, 1, "#estimate")->e.nparams);
  return 1;
}

static int l_estimate_params(lua_State *L) {
  const sid_estimate *e = &check_ud(L, 1, "fit:params")->e;
  lua_createtable(L, (int)e->nparams, 0);             /* names */
  for (size_t i = 0; i < e->nparams; i++) {
    lua_pushstring(L, e->param[i].name);              /* names name */
    lua_rawseti(L, -2, (lua_Integer)i + 1);           /* names */
  }
  return 1;
}

/* fit:correlation() → matrix as nested arrays, with .names; nil when the
** estimator computed none. */
static int l_estimate_correlation(lua_State *L) {
  const sid_estimate *e = &check_ud(L, 1, "fit:correlation")->e;
  if (!e->correlation) return 0;
  size_t p = e->nparams;
  lua_createtable(L, (int)p, 1);                      /* m */
  for (size_t a = 0; a < p; a++) {
    lua_createtable(L, (int)p, 0);                    /* m row */
    for (size_t b = 0; b < p; b++) {
      lua_pushnumber(L, e->correlation[a * p + b]);   /* m row v */
      lua_rawseti(L, -2, (lua_Integer)b + 1);         /* m row */
    }
    lua_rawseti(L, -2, (lua_Integer)a + 1);           /* m */
  }
  l_estimate_params(L);                                 /* m names */
  lua_setfield(L, -2, "names");                       /* m */
  return 1;
}

/* fit:totable() → array of parameter tables plus the statistics: the plain
** form that reports and stores take. */
static int l_estimate_totable(lua_State *L) {
  const sid_estimate *e = &check_ud(L, 1, "fit:totable")->e;
  lua_createtable(L, (int)e->nparams, 8);             /* t */
  for (size_t i = 0; i < e->nparams; i++) {
    push_param(L, &e->param[i]);                      /* t p */
    lua_rawseti(L, -2, (lua_Integer)i + 1);           /* t */
  }
  set_num(L, "fit_error", e->fit_error);
  set_num(L, "r2", e->r2);
  set_num(L, "f", e->f_statistic);
  set_num(L, "press", e->press);
  set_num(L, "pse", e->pse);
  lua_pushinteger(L, (lua_Integer)e->nsamples);       /* t n */
  lua_setfield(L, -2, "nsamples");                    /* t */
  lua_pushstring(L, e->method);                       /* t m */
  lua_setfield(L, -2, "method");                      /* t */
  lua_pushstring(L, e->model);                        /* t m */
  lua_setfield(L, -2, "model");                       /* t */
  return 1;
}

static void add_cell(luaL_Buffer *b, double v, int width) {
  char cell[48];
  if (isnan(v))
    snprintf(cell, sizeof cell, "%*s", width, "-");
  else
    snprintf(cell, sizeof cell, "%*.5g", width, v);
  luaL_addstring(b, cell);
}

static int l_estimate_tostring(lua_State *L) {
  l_estimate *u = luaL_checkudata(L, 1, DSL_ESTIMATE);
  const sid_estimate *e = &u->e;
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  char line[512];
  snprintf(line, sizeof line, "estimate (%s%s%s), %zu samples\n", e->method, e->model[0] ? ": " : "", e->model,
           e->nsamples);
  luaL_addstring(&b, line);
  int have_col = 0, have_crb = 0, have_truth = 0;
  size_t wname = 9;
  for (size_t i = 0; i < e->nparams; i++) {
    have_col |= !isnan(e->param[i].std_error_colored);
    have_crb |= !isnan(e->param[i].crb);
    have_truth |= !isnan(e->param[i].truth);
    size_t l = strlen(e->param[i].name);
    if (l > wname) wname = l;
  }
  snprintf(line, sizeof line, "  %-*s %12s %12s", (int)wname, "parameter", "value", "std error");
  luaL_addstring(&b, line);
  if (have_col) luaL_addstring(&b, "   colored se");
  if (have_crb) luaL_addstring(&b, "          crb");
  if (have_truth) luaL_addstring(&b, "        truth        error  error %");
  luaL_addchar(&b, '\n');
  for (size_t i = 0; i < e->nparams; i++) {
    const sid_param *p = &e->param[i];
    snprintf(line, sizeof line, "  %-*s", (int)wname, p->name);
    luaL_addstring(&b, line);
    luaL_addchar(&b, ' ');
    add_cell(&b, p->value, 12);
    luaL_addchar(&b, ' ');
    add_cell(&b, p->std_error, 12);
    if (have_col) luaL_addchar(&b, ' '), add_cell(&b, p->std_error_colored, 12);
    if (have_crb) luaL_addchar(&b, ' '), add_cell(&b, p->crb, 12);
    if (have_truth) {
      luaL_addchar(&b, ' ');
      add_cell(&b, p->truth, 12);
      luaL_addchar(&b, ' ');
      add_cell(&b, p->value - p->truth, 12);
      double pct = !isnan(p->truth) && p->truth != 0 ? 100.0 * (p->value - p->truth) / fabs(p->truth) : NAN;
      if (isnan(pct))
        snprintf(line, sizeof line, " %8s", "-");
      else
        snprintf(line, sizeof line, " %8.2f", pct);
      luaL_addstring(&b, line);
    }
    luaL_addchar(&b, '\n');
  }
  size_t used = 0;
  line[0] = 0;
#define STAT(label, v) \
  if (!isnan(v)) used += (size_t)snprintf(line + used, sizeof line - used, "%s%s %.5g", used ? ", " : "  ", label, v)
  STAT("fit error", e->fit_error);
  STAT("R2", e->r2);
  STAT("F", e->f_statistic);
  STAT("PRESS", e->press);
  STAT("PSE", e->pse);
#undef STAT
  if (used) {
    luaL_addstring(&b, line);
    luaL_addchar(&b, '\n');
  }
  if (!e->converged || e->iterations) {
    snprintf(line, sizeof line, "  %s after %d iterations\n", e->converged ? "converged" : "NOT converged",
             e->iterations);
    luaL_addstring(&b, line);
  }
  if (e->message[0]) {
    luaL_addstring(&b, "  note: ");
    luaL_addstring(&b, e->message);
    luaL_addchar(&b, '\n');
  }
  luaL_pushresult(&b);
  return 1;
}

/* fit:with_uncertainty({ Cnb = s1, ... } [, note]) → a copy whose named
** parameters' std_error and std_error_colored are combined in quadrature
** with s (a further error source the estimator's own bounds leave out, as
** the two-step method adds its step-1 scatter); note is appended to the
** message. Unknown names and non-finite or negative terms are refused. */
static int l_estimate_with_uncertainty(lua_State *L) {
  const char *fname = "estimate:with_uncertainty";
  const sid_estimate *src = &check_ud(L, 1, fname)->e;
  luaL_checktype(L, 2, LUA_TTABLE);
  const char *note = luaL_optstring(L, 3, NULL);
  double extra[SID_MAX_PARAMS];
  for (size_t i = 0; i < SID_MAX_PARAMS; i++) extra[i] = 0;
  lua_pushnil(L);                                     /* est terms [note] nil */
  while (lua_next(L, 2)) {                            /* est terms [note] key value */
    if (lua_type(L, -2) != LUA_TSTRING) dsl_error(L, fname, "the terms are keyed by parameter name");
    const char *key = lua_tostring(L, -2);
    const sid_param *p = find_param(src, key);
    if (!p) dsl_error(L, fname, "the estimate has no parameter '%s'", key);
    int isnum = 0;
    double v = lua_tonumberx(L, -1, &isnum);
    if (!isnum || !isfinite(v) || v < 0)
      dsl_error(L, fname, "the term of '%s' must be a finite standard error >= 0", key);
    extra[p - src->param] = v;
    lua_pop(L, 1);                                    /* est terms [note] key */
  }                                                   /* est terms [note] */
  l_estimate *u = lua_newuserdatauv(L, sizeof *u, 0); /* ... ud */
  u->valid = 0;
  luaL_setmetatable(L, DSL_ESTIMATE);
  u->e = *src;
  u->e.correlation = NULL;
  if (src->correlation) {
    size_t nn = src->nparams * src->nparams;
    u->e.correlation = malloc(nn * sizeof *u->e.correlation);
    if (!u->e.correlation) dsl_error(L, fname, "out of memory");
    memcpy(u->e.correlation, src->correlation, nn * sizeof *u->e.correlation);
  }
  u->valid = 1;
  for (size_t i = 0; i < u->e.nparams; i++) {
    sid_param *p = &u->e.param[i];
    if (extra[i] == 0) continue;
    p->std_error = sqrt(p->std_error * p->std_error + extra[i] * extra[i]);
    if (isfinite(p->std_error_colored))
      p->std_error_colored = sqrt(p->std_error_colored * p->std_error_colored + extra[i] * extra[i]);
  }
  if (note && note[0]) {
    size_t used = strlen(u->e.message);
    snprintf(u->e.message + used, sizeof u->e.message - used, "%s%s", used ? "; " : "", note);
  }
  return 1;
}

int dsl_open_estimate(lua_State *L) {
  static const luaL_Reg methods[] = {
    { "params", l_estimate_params },
    { "correlation", l_estimate_correlation },
    { "totable", l_estimate_totable },
    { "with_uncertainty", l_estimate_with_uncertainty },
    { NULL, NULL },
  };
  static const luaL_Reg meta[] = {
    { "__index", l_estimate_index },
    { "__len", l_estimate_len },
    { "__tostring", l_estimate_tostring },
    { "__gc", l_estimate_gc },
    { NULL, NULL },
  };
  dsl_new_class(L, DSL_ESTIMATE, methods, meta);
  return 0;
}
