/*
** test_host_parts.c — the pieces of the foundation that C code uses without
** the interpreter: the Ctrl-C flag (facilities/core/interrupt.h), the version
** table (versions.h), the embedded reference docs and the module list
** (stdlib_registry.h), and dsl_open_all opening the whole language in a
** bare Lua state, as the host does.
*/
#include <lauxlib.h>
#include <lualib.h>
#include <pthread.h>
#include <string.h>

#include "interrupt.h"
#include "stdlib_registry.h"
#include "unit.h"
#include "versions.h"

/* A long loop in a worker thread polls the flag, as campaigns do. */
static void *worker(void *arg) {
  long *iterations = arg;
  while (!ds_interrupt_pending()) (*iterations)++;
  return NULL;
}

int main(void) {
  /* interrupt flag */
  ds_interrupt_clear();
  CHECK(!ds_interrupt_pending());
  ds_interrupt_request();
  CHECK(ds_interrupt_pending());
  ds_interrupt_clear();
  CHECK(!ds_interrupt_pending());
  long iterations = 0;
  pthread_t th;
  CHECK(pthread_create(&th, NULL, worker, &iterations) == 0);
  ds_interrupt_request(); /* seen by the other thread: the join returns */
  pthread_join(th, NULL);
  CHECK(ds_interrupt_pending());
  ds_interrupt_clear();

  /* versions */
  dsl_version_entry v[DSL_NVERSIONS];
  dsl_versions(v);
  const char *names[DSL_NVERSIONS] = { "dynstab", "git", "Lua", "SUNDIALS", "Ipopt",
                                       "NLopt", "SQLite", "LAPACK", "kissfft" };
  for (int i = 0; i < DSL_NVERSIONS; i++) {
    CHECK(strcmp(v[i].name, names[i]) == 0);
    CHECK(v[i].version[0] != '\0');
  }
  CHECK(strncmp(v[2].version, "5.4", 3) == 0);
  CHECK(strncmp(v[3].version, "6.", 2) == 0);

  /* embedded reference docs: sorted, each starting with a title */
  int ndocs = 0;
  for (const dsl_embedded_file *f = dsl_reference_docs; f->name; f++, ndocs++) {
    CHECK(f->size == strlen(f->text));
    CHECK(f->text[0] == '#');
    if (f != dsl_reference_docs) CHECK(strcmp(f[-1].name, f->name) < 0);
  }
  CHECK(ndocs >= 3);
  CHECK(dsl_find_reference("units") != NULL);
  CHECK(dsl_find_reference("help") != NULL);
  CHECK(dsl_find_reference("no-such-doc") == NULL);

  /* C modules are listed in name order; the dynstab module is one of them */
  int have_dynstab = 0;
  for (const dsl_c_module *m = dsl_c_modules; m->name; m++) {
    if (m != dsl_c_modules) CHECK(strcmp(m[-1].name, m->name) < 0);
    have_dynstab |= strcmp(m->name, "dynstab") == 0;
  }
  CHECK(have_dynstab);

  /* the whole language opens in a bare state */
  lua_State *L = luaL_newstate();
  luaL_openlibs(L);
  lua_pushcfunction(L, dsl_open_all);
  int rc = lua_pcall(L, 0, 0, 0);
  CHECK(rc == LUA_OK);
  if (rc != LUA_OK) fprintf(stderr, "dsl_open_all: %s\n", lua_tostring(L, -1));
  CHECK(lua_getglobal(L, "dynstab") == LUA_TTABLE);
  CHECK(lua_getfield(L, -1, "pretty") == LUA_TFUNCTION);
  lua_pop(L, 2);
  CHECK(lua_getglobal(L, "help") == LUA_TFUNCTION);
  lua_pop(L, 1);
  CHECK(luaL_dostring(L, "return dynstab.format({ 1, { x = 2 } })") == LUA_OK);
  CHECK(strcmp(lua_tostring(L, -1), "{ 1, { x = 2 } }") == 0);
  lua_close(L);
  return unit_done();
}
