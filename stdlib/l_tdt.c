/*
** l_tdt.c — constructors of the Transonic Dynamics Tunnel techniques:
** facility.tdt_fo{...} (forced oscillation, motion or torque mode) and
** facility.tdt_fto{...} (free-to-oscillate), both built by
** dsl_facility_construct from the facilities' one field declaration
** (tdt_fo.c, tdt_fto.c): the constructor, :with and a campaign's vary
** check a field the same way, "facility.tdt_fo: field 'frequency' must be
** positive (got -2 Hz)", and unknown fields are refused with a suggestion.
*/
#include <lauxlib.h>

#include "argcheck.h"
#include "l_facility.h"
#include "l_noise.h"
#include "tdt_fo.h"
#include "tdt_fto.h"

static int l_facility_tdt_fo(lua_State *L) {
  dsl_facility_construct(L, &ds_tdt_fo_ops, "facility.tdt_fo", NULL, NULL);   /* args fac */
  return 1;
}

static int l_facility_tdt_fto(lua_State *L) {
  dsl_facility_construct(L, &ds_tdt_fto_ops, "facility.tdt_fto", NULL, NULL); /* args fac */
  return 1;
}

/* The default noise sets, for scripts that start from them:
** facility.tdt_fo_noise() */
static int l_facility_tdt_fo_noise(lua_State *L) {
  ds_noise_set ns;
  ds_tdt_fo_default_noise(&ns);
  dsl_push_noise_set(L, &ns);                         /* set */
  return 1;
}

static int l_facility_tdt_fto_noise(lua_State *L) {
  ds_noise_set ns;
  ds_tdt_fto_default_noise(&ns);
  dsl_push_noise_set(L, &ns);                         /* set */
  return 1;
}

int dsl_open_tdt(lua_State *L) {
  static const luaL_Reg funcs[] = {
    { "tdt_fo", l_facility_tdt_fo }, { "tdt_fto", l_facility_tdt_fto }, { "tdt_fo_noise", l_facility_tdt_fo_noise }, { "tdt_fto_noise", l_facility_tdt_fto_noise },
    { NULL, NULL },
  };
  dsl_push_module(L, "facility");                     /* facility */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);
  dsl_register_facility(L, &ds_tdt_fo_ops);
  dsl_register_facility(L, &ds_tdt_fto_ops);
  return 0;
}
