/*
** test_method_binding.c — the generic estimator-spec object (l_method.c):
** a synthetic method made into dsl_new_method's slot prints through its
** describe(), exposes m.name, is found by dsl_check_method / dsl_test_method
** runs on a data set through m:apply(ds), and is destroyed by the garbage collector exactly once.
*/
#include <lauxlib.h>
#include <lualib.h>
#include <stdlib.h>
#include <string.h>

#include "l_method.h"
#include "stdlib_registry.h"
#include "unit.h"

static int destroyed;

typedef struct toy_method {
  sid_method base;
  double k;
} toy_method;

static sid_method *toy_clone(const sid_method *m) {
  toy_method *c = malloc(sizeof *c);
  if (c) *c = *(const toy_method *)m;
  return &c->base;
}
static void toy_destroy(sid_method *m) {
  destroyed++;
  free(m);
}
static ds_status toy_run(const sid_method *m, const ds_dataset *ds, sid_estimate *e, ds_error *err) {
  sid_param *p = sid_estimate_add(e, "k");
  p->value = ((const toy_method *)m)->k * (double)ds->nsamples;
  return DS_OK;
}
static void toy_describe(const sid_method *m, char *buf, size_t size) {
  snprintf(buf, size, "toy(k = %g)", ((const toy_method *)m)->k);
}
static const sid_method_ops toy_ops = { "toy", toy_clone, toy_destroy, toy_run, toy_describe };

static int push_toy(lua_State *L) {
  double k = luaL_checknumber(L, 1);
  sid_method **slot = dsl_new_method(L);   /* the object before the spec it owns */
  toy_method *t = malloc(sizeof *t);
  if (!t) return luaL_error(L, "toy: out of memory");
  t->base.ops = &toy_ops;
  t->k = k;
  *slot = &t->base;
  return 1;
}

static int check_toy(lua_State *L) {
  const sid_method *m = dsl_check_method(L, 1, "check_toy", "an estimator");
  lua_pushstring(L, m->ops->name);
  return 1;
}

int main(void) {
  lua_State *L = luaL_newstate();
  luaL_openlibs(L);
  CHECK(dsl_open_all(L) == LUA_OK);
  lua_register(L, "toy", push_toy);
  lua_register(L, "check_toy", check_toy);
  const char *chunk =
    "local m = toy(2)\n"
    "assert(tostring(m) == 'estimator toy(k = 2)', tostring(m))\n"
    "assert(m.name == 'toy')\n"
    "assert(m:describe() == 'toy(k = 2)')\n"
    "assert(check_toy(m) == 'toy')\n"
    "local ok, err = pcall(check_toy, 42)\n"
    "assert(not ok and err:find('must be an estimator', 1, true), err)\n"
    "local ds = data.new{ t = {0, 1, 2}, x = {1, 2, 3} }\n"
    "local fit = m:apply(ds)\n"
    "assert(fit.k.value == 6, tostring(fit.k.value))\n"
    "local ok2, err2 = pcall(m.apply, m, 3)\n"
    "assert(not ok2 and err2:find('m:apply', 1, true), err2)\n";
  int rc = luaL_dostring(L, chunk);
  if (rc != LUA_OK) fprintf(stderr, "%s\n", lua_tostring(L, -1));
  CHECK(rc == LUA_OK);
  lua_gc(L, LUA_GCCOLLECT);
  CHECK(destroyed == 1);
  lua_close(L);
  CHECK(destroyed == 1);
  return unit_done();
}
