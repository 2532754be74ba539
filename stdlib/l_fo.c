/*
** l_fo.c — Lua face of the oscillatory-test reductions (sid/forced_oscillation/fo_methods.h):
** sid.integration_method(ds), sid.specific_point(ds), sid.decay_envelope(ds),
** sid.tdt_reduce(ds) (re-runs the facility's tare subtraction and
** coefficient conversion, e.g. after editing channels or on loaded tunnel
** data) and the campaign specs sid.method.integration(),
** sid.method.specific_point(), sid.method.decay_envelope().
*/
#include <lauxlib.h>
#include <string.h>

#include "argcheck.h"
#include "fo_methods.h"
#include "l_data.h"
#include "l_estimate.h"
#include "l_method.h"
#include "method_fo.h"
#include "tdt_reduce.h"

/* Options { moment = "Cm", trim = true, window = 0.025 } at idx (may be
** absent). The moment string stays owned by the Lua state. */
static void get_opts(lua_State *L, int idx, const char *fname, sid_fo_opts *o) {
  sid_fo_opts_default(o);
  if (lua_isnoneornil(L, idx)) return;
  static const char *const known[] = { "moment", "trim", "window", "coulomb", "tare", "smooth_cutoff", NULL };
  dsl_check_table(L, idx, fname);
  dsl_check_known_fields(L, idx, fname, known);
  o->moment = dsl_get_string(L, idx, fname, "moment", "Cm", 0);
  o->trim = dsl_get_boolean(L, idx, fname, "trim", 1);
  o->window = dsl_get_number_range(L, idx, fname, "window", 0, DSL_NONNEGATIVE, NULL, 0, 0.2);
  o->coulomb = dsl_get_boolean(L, idx, fname, "coulomb", 0);
  o->tare = dsl_get_boolean(L, idx, fname, "tare", 1);
  o->smooth_cutoff = dsl_get_number(L, idx, fname, "smooth_cutoff", 0, DSL_NONNEGATIVE, "Hz");
}

typedef ds_status (*fo_fn)(const ds_dataset *, const sid_fo_opts *, sid_estimate *, ds_error *);

static int run_method(lua_State *L, const char *fname, const char *method, fo_fn fn) {
  const ds_dataset *ds = dsl_check_dataset(L, 1, fname);
  sid_fo_opts o;
  get_opts(L, 2, fname, &o);
  sid_estimate *e = dsl_new_estimate(L, method);     /* ... est (empty until fitted) */
  ds_error err;
  ds_error_clear(&err);
  if (fn(ds, &o, e, &err) != DS_OK) dsl_raise(L, fname, &err);
  return 1;
}

static int l_sid_integration_method(lua_State *L) {
  return run_method(L, "sid.integration_method", "integration", sid_fo_integration);
}
static int l_sid_specific_point(lua_State *L) {
  return run_method(L, "sid.specific_point", "specific_point", sid_fo_specific_point);
}
static int l_sid_decay_envelope(lua_State *L) { return run_method(L, "sid.decay_envelope", "decay_envelope", sid_fto_decay); }
static int l_sid_fto_regression(lua_State *L) {
  return run_method(L, "sid.fto_regression", "fto_regression", sid_fto_regression);
}

static int l_sid_tdt_reduce(lua_State *L) {
  ds_dataset *ds = dsl_check_dataset(L, 1, "sid.tdt_reduce");
  ds_error err;
  ds_error_clear(&err);
  if (ds_tdt_fo_reduce(ds, &err) != DS_OK) dsl_raise(L, "sid.tdt_reduce", &err);
  lua_settop(L, 1);                                   /* ds */
  return 1;
}

static int push_spec(lua_State *L, const char *fname, int which) {
  sid_fo_opts o;
  get_opts(L, 1, fname, &o);
  ds_error err;
  ds_error_clear(&err);
  sid_method **m = dsl_new_method(L);                 /* ... method (empty until made) */
  if (!(*m = sid_method_fo_new(which, &o, &err))) dsl_raise(L, fname, &err);
  return 1;
}

static int l_sid_method_integration(lua_State *L) { return push_spec(L, "sid.method.integration", SID_FO_INTEGRATION); }
static int l_sid_method_specific_point(lua_State *L) { return push_spec(L, "sid.method.specific_point", SID_FO_SPECIFIC_POINT); }
static int l_sid_method_decay_envelope(lua_State *L) { return push_spec(L, "sid.method.decay_envelope", SID_FO_DECAY); }
static int l_sid_method_fto_regression(lua_State *L) { return push_spec(L, "sid.method.fto_regression", SID_FTO_REGRESSION); }

int dsl_open_fo(lua_State *L) {
  static const luaL_Reg funcs[] = {
    { "integration_method", l_sid_integration_method }, { "specific_point", l_sid_specific_point },
    { "decay_envelope", l_sid_decay_envelope }, { "fto_regression", l_sid_fto_regression }, { "tdt_reduce", l_sid_tdt_reduce },
    { NULL, NULL },
  };
  dsl_push_module(L, "sid");                          /* sid */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);
  static const luaL_Reg specs[] = {
    { "integration", l_sid_method_integration }, { "specific_point", l_sid_method_specific_point }, { "decay_envelope", l_sid_method_decay_envelope },
    { "fto_regression", l_sid_method_fto_regression },
    { NULL, NULL },
  };
  dsl_push_module(L, "sid.method");                   /* sid.method */
  luaL_setfuncs(L, specs, 0);
  lua_pop(L, 1);
  return 0;
}
