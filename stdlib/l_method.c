/*
** l_method.c — the estimator spec as a Lua object ("dynstab.method",
** l_method.h). The constructors (sid.method.regression(formula), ...) live
** with their estimators; this file gives every spec the same face: printing
** through ops->describe, m.name, m:describe(), and m:apply(ds), which runs
** the spec on one data set exactly as a campaign worker would.
*/
#include "l_method.h"

#include <lauxlib.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "l_data.h"
#include "l_estimate.h"

typedef struct l_method {
  sid_method *m;
} l_method;

static int l_method_gc(lua_State *L) {
  l_method *u = luaL_checkudata(L, 1, DSL_METHOD);
  sid_method_destroy(u->m);
  u->m = NULL;
  return 0;
}

static const sid_method *check_open(lua_State *L, int idx, const char *fname) {
  l_method *u = dsl_check_object(L, idx, DSL_METHOD, fname, "an estimator (sid.method.*)");
  if (!u->m) dsl_error(L, fname, "the estimator has been closed");
  return u->m;
}

static void describe(const sid_method *m, char *buf, size_t size) {
  buf[0] = '\0';
  if (m->ops->describe) m->ops->describe(m, buf, size);
  if (!buf[0]) snprintf(buf, size, "%s", m->ops->name);
}

static int l_method_tostring(lua_State *L) {
  l_method *u = luaL_checkudata(L, 1, DSL_METHOD);
  if (!u->m) {
    lua_pushliteral(L, "estimator (closed)");
    return 1;
  }
  char buf[512];
  describe(u->m, buf, sizeof buf);
  lua_pushfstring(L, "estimator %s", buf);
  return 1;
}

/* m:describe() — the one-line description campaigns store with their spec. */
static int l_method_describe(lua_State *L) {
  const sid_method *m = check_open(L, 1, "m:describe");
  char buf[512];
  describe(m, buf, sizeof buf);
  lua_pushstring(L, buf);
  return 1;
}

/* m:apply(ds) — estimates from one data set; returns an estimate object. */
static int l_method_apply(lua_State *L) {
  const char *fname = "m:apply";
  const sid_method *m = check_open(L, 1, fname);
  const ds_dataset *ds = dsl_check_dataset(L, 2, fname);
  /* the estimate object first (the estimate is large, SID_MAX_PARAMS
  ** parameters: off the C stack), filled by the estimator; on failure its
  ** __gc frees what the estimator left */
  sid_estimate *e = dsl_new_estimate(L, m->ops->name);     /* m ds est */
  ds_error err;
  ds_error_clear(&err);
  if (m->ops->run(m, ds, e, &err)) dsl_raise(L, fname, &err);
  return 1;
}

static int l_method_index(lua_State *L) {
  const sid_method *m = check_open(L, 1, "estimator");
  const char *key = dsl_index_key(L, 2);
  if (!key) return 0;                                 /* nil */
  if (strcmp(key, "name") == 0) {
    lua_pushstring(L, m->ops->name);
    return 1;
  }
  luaL_getmetafield(L, 1, "methods");                     /* m key methods */
  lua_getfield(L, -1, key);                               /* m key methods fn|nil */
  return 1;
}

static void ensure_class(lua_State *L) {
  if (luaL_getmetatable(L, DSL_METHOD) != LUA_TNIL) {     /* mt */
    lua_pop(L, 1);
    return;
  }
  lua_pop(L, 1);                                          /* (empty) */
  static const luaL_Reg methods[] = {
    { "apply", l_method_apply }, { "describe", l_method_describe }, { NULL, NULL },
  };
  static const luaL_Reg meta[] = {
    { "__index", l_method_index }, { "__tostring", l_method_tostring }, { "__gc", l_method_gc }, { NULL, NULL },
  };
  dsl_new_class(L, DSL_METHOD, methods, meta);
}

sid_method **dsl_new_method(lua_State *L) {
  /* Modules open in name order; a constructor in a module opened before
  ** this one may push a method first, so the class is made on demand. */
  ensure_class(L);
  l_method *u = lua_newuserdatauv(L, sizeof *u, 0);       /* ud */
  u->m = NULL;
  luaL_setmetatable(L, DSL_METHOD);
  return &u->m;
}

const sid_method *dsl_test_method(lua_State *L, int idx) {
  l_method *u = luaL_testudata(L, idx, DSL_METHOD);
  return u ? u->m : NULL;
}

const sid_method *dsl_check_method(lua_State *L, int idx, const char *fname, const char *what) {
  l_method *u = dsl_check_object(L, idx, DSL_METHOD, fname, what);
  if (!u->m) dsl_error(L, fname, "%s has been closed", what);
  return u->m;
}

int dsl_open_method(lua_State *L) {
  ensure_class(L);
  return 0;
}
