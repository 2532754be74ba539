/*
** l_dist.c — distributions as Lua objects ("dynstab.dist"): dist.normal,
** dist.uniform, dist.truncated_normal, dist.lognormal, dist.fixed. They are
** what a campaign's `vary` table holds; each prints itself, knows its exact
** mean and std, and can be sampled (d:sample(n, seed)) from the same Philox
** streams the campaign uses, for checking a choice before a long run.
*/
#include <lauxlib.h>
#include <math.h>
#include <string.h>

#include "argcheck.h"
#include "dist.h"
#include "l_dist.h"

const dsl_dist *dsl_test_dist(lua_State *L, int idx) { return luaL_testudata(L, idx, DSL_DIST); }

static int push_dist(lua_State *L, const char *fname, dsl_dist_kind kind, double a, double b, double c, double d) {
  dsl_dist *u = lua_newuserdatauv(L, sizeof *u, 0);   /* ... ud */
  ds_error err;
  if (dsl_dist_make(u, kind, a, b, c, d, &err)) {
    /* the C message starts with "dist.<kind>: "; the binding names the function itself */
    const char *msg = err.message;
    size_t n = strlen(fname);
    if (strncmp(msg, fname, n) == 0 && msg[n] == ':') msg += n + 2;
    dsl_error(L, fname, "%s", msg);
  }
  luaL_setmetatable(L, DSL_DIST);
  return 1;
}

/* A number argument; ±inf allowed (truncation limits), NaN never. */
static double num_arg(lua_State *L, int arg, const char *fname, const char *what, int allow_inf) {
  if (lua_type(L, arg) != LUA_TNUMBER)
    dsl_error(L, fname, "argument #%d (%s) must be a number (got %s)", arg, what, luaL_typename(L, arg));
  double v = lua_tonumber(L, arg);
  if (isnan(v) || (!allow_inf && isinf(v)))
    dsl_error(L, fname, "argument #%d (%s) must be finite (got %g)", arg, what, v);
  return v;
}

static int l_dist_normal(lua_State *L) {
  const char *f = "dist.normal";
  return push_dist(L, f, DSL_DIST_NORMAL, num_arg(L, 1, f, "mean", 0), num_arg(L, 2, f, "std", 0), 0, 0);
}
static int l_dist_uniform(lua_State *L) {
  const char *f = "dist.uniform";
  return push_dist(L, f, DSL_DIST_UNIFORM, num_arg(L, 1, f, "lo", 0), num_arg(L, 2, f, "hi", 0), 0, 0);
}
static int l_dist_truncated_normal(lua_State *L) {
  const char *f = "dist.truncated_normal";
  return push_dist(L, f, DSL_DIST_TRUNCATED_NORMAL, num_arg(L, 1, f, "mean", 0), num_arg(L, 2, f, "std", 0),
                   num_arg(L, 3, f, "lo", 1), num_arg(L, 4, f, "hi", 1));
}
static int l_dist_lognormal(lua_State *L) {
  const char *f = "dist.lognormal";
  return push_dist(L, f, DSL_DIST_LOGNORMAL, num_arg(L, 1, f, "mu", 0), num_arg(L, 2, f, "sigma", 0), 0, 0);
}
static int l_dist_fixed(lua_State *L) {
  const char *f = "dist.fixed";
  return push_dist(L, f, DSL_DIST_FIXED, num_arg(L, 1, f, "value", 0), 0, 0, 0);
}

static int l_dist_tostring(lua_State *L) {
  const dsl_dist *d = luaL_checkudata(L, 1, DSL_DIST);
  char buf[256];
  dsl_dist_describe(d, 0, buf, sizeof buf);
  lua_pushfstring(L, "dist.%s", buf);
  return 1;
}

/* d:sample(n [, seed [, run]]) — n draws of one stream, as a Lua array. The
** campaign itself takes one draw per run from stream (seed, run,
** "vary.<field>"); this uses (seed, run, "dist.sample"). */
static int l_dist_sample(lua_State *L) {
  const char *fname = "d:sample";
  const dsl_dist *d = dsl_check_object(L, 1, DSL_DIST, fname, "a distribution");
  lua_Integer n = dsl_check_integer_arg(L, 2, fname, "sample size");
  if (n < 0 || n > 100000000) dsl_error(L, fname, "the sample size must be between 0 and 1e8 (got %lld)", (long long)n);
  lua_Integer seed = dsl_opt_integer_arg(L, 3, fname, "seed", 1), run = dsl_opt_integer_arg(L, 4, fname, "run", 0);
  ds_rng r;
  ds_rng_init_named(&r, (uint64_t)seed, (uint64_t)run, "dist.sample");
  lua_createtable(L, (int)n, 0);                            /* d n seed t */
  for (lua_Integer i = 1; i <= n; i++) {
    lua_pushnumber(L, dsl_dist_draw(d, &r));                /* ... t x */
    lua_rawseti(L, -2, i);                                  /* ... t */
  }
  return 1;
}

/* d:quantile(p) */
static int l_dist_quantile(lua_State *L) {
  const char *fname = "d:quantile";
  const dsl_dist *d = dsl_check_object(L, 1, DSL_DIST, fname, "a distribution");
  double p = dsl_check_number_arg(L, 2, fname, "probability");
  if (!(p > 0 && p < 1)) dsl_error(L, fname, "the probability must be in (0, 1) (got %g)", p);
  lua_pushnumber(L, dsl_dist_quantile(d, p));
  return 1;
}

static int l_dist_index(lua_State *L) {
  const dsl_dist *d = luaL_checkudata(L, 1, DSL_DIST);
  const char *k = dsl_index_key(L, 2);
  if (!k) return 0;                                         /* nil */
  if (!strcmp(k, "kind")) return lua_pushstring(L, dsl_dist_kind_name(d->kind)), 1;
  if (!strcmp(k, "mean")) return lua_pushnumber(L, dsl_dist_mean(d)), 1;
  if (!strcmp(k, "std")) return lua_pushnumber(L, sqrt(dsl_dist_variance(d))), 1;
  if (!strcmp(k, "variance")) return lua_pushnumber(L, dsl_dist_variance(d)), 1;
  if (!strcmp(k, "params")) {
    lua_createtable(L, 4, 0);                               /* d k t */
    int n = d->kind == DSL_DIST_FIXED ? 1 : d->kind == DSL_DIST_TRUNCATED_NORMAL ? 4 : 2;
    double v[4] = { d->a, d->b, d->c, d->d };
    for (int i = 0; i < n; i++) {
      lua_pushnumber(L, v[i]);                              /* d k t v */
      lua_rawseti(L, -2, i + 1);                            /* d k t */
    }
    return 1;
  }
  luaL_getmetafield(L, 1, "methods");                       /* d k methods */
  lua_getfield(L, -1, k);                                   /* d k methods fn|nil */
  return 1;
}

static int l_dist_eq(lua_State *L) {
  const dsl_dist *a = luaL_testudata(L, 1, DSL_DIST), *b = luaL_testudata(L, 2, DSL_DIST);
  lua_pushboolean(L, a && b && a->kind == b->kind && a->a == b->a && a->b == b->b && a->c == b->c && a->d == b->d);
  return 1;
}

int dsl_open_dist(lua_State *L) {
  static const luaL_Reg methods[] = { { "sample", l_dist_sample }, { "quantile", l_dist_quantile }, { NULL, NULL } };
  static const luaL_Reg meta[] = { { "__index", l_dist_index }, { "__tostring", l_dist_tostring }, { "__eq", l_dist_eq }, { NULL, NULL } };
  dsl_new_class(L, DSL_DIST, methods, meta);
  static const luaL_Reg funcs[] = {
    { "normal", l_dist_normal },   { "uniform", l_dist_uniform }, { "truncated_normal", l_dist_truncated_normal },
    { "lognormal", l_dist_lognormal }, { "fixed", l_dist_fixed },   { NULL, NULL },
  };
  dsl_push_module(L, "dist");                               /* dist */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);                                            /* (empty) */
  return 0;
}
