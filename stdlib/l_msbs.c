/*
** l_msbs.c — the constructor of the magnetic suspension facility,
** facility.msbs{...} (facilities/msbs/msbs.h), and its default noise set,
** facility.msbs_noise(). Fields come from the declaration (checked and
** converted by dsl_facility_construct); the field maps are built here,
** once, and shared by every copy the object makes.
*/
#include <lauxlib.h>

#include "argcheck.h"
#include "l_facility.h"
#include "l_noise.h"
#include "msbs.h"

/* facility.msbs{ velocity = 20*mps, release_yaw = 8*deg, duration = 5*sec, wind = true, ... } */
static int l_facility_msbs(lua_State *L) {
  const char *fname = "facility.msbs";
  ds_facility *f = dsl_facility_construct(L, &ds_msbs_ops, fname, NULL, NULL);   /* fac */
  ds_error err;
  ds_error_clear(&err);
  if (ds_msbs_prepare((ds_msbs *)f, &err) != DS_OK) dsl_raise(L, fname, &err);
  return 1;
}

/* facility.msbs_noise(): the default noise set, to start from. */
static int l_facility_msbs_noise(lua_State *L) {
  ds_noise_set ns;
  ds_msbs_default_noise(&ns);
  dsl_push_noise_set(L, &ns);                         /* set */
  return 1;
}

int dsl_open_msbs(lua_State *L) {
  static const luaL_Reg funcs[] = { { "msbs", l_facility_msbs }, { "msbs_noise", l_facility_msbs_noise }, { NULL, NULL } };
  dsl_push_module(L, "facility");                     /* facility */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);
  dsl_register_facility(L, &ds_msbs_ops);   /* for help() and the generated docs */
  return 0;
}
