/*
** l_air.c — Lua binding of the test gas (l_air.h): air.tunnel{ temperature,
** pressure, dewpoint, gas = "air" | "r134a" } and air.standard(altitude),
** objects with density, viscosity, speed_of_sound, ... and the methods
** a:mach(V), a:reynolds(V, L), a:qbar(V).
*/
#include "l_air.h"

#include <lauxlib.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "argcheck.h"

const dsl_air *dsl_test_air(lua_State *L, int idx) { return luaL_testudata(L, idx, DSL_AIR); }

const dsl_air *dsl_check_air(lua_State *L, int idx, const char *fname, const char *what) {
  return dsl_check_object(L, idx, DSL_AIR, fname, what ? what : "a gas (air.tunnel{...} or air.standard(h))");
}

void dsl_push_air(lua_State *L, const dsl_air *a) {
  dsl_air *u = lua_newuserdatauv(L, sizeof *u, 0);   /* ud */
  *u = *a;
  luaL_setmetatable(L, DSL_AIR);
}

static int l_air_tunnel(lua_State *L) {
  static const char *fname = "air.tunnel";
  static const char *const known[] = { "temperature", "pressure", "dewpoint", "gas", NULL };
  static const char *const gases[] = { "air", "r134a", NULL };
  if (lua_isnoneornil(L, 1)) lua_newtable(L), lua_replace(L, 1);
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  dsl_air a;
  memset(&a, 0, sizeof a);
  double T = dsl_get_number(L, 1, fname, "temperature", 288.15, DSL_POSITIVE, "K");
  double p = dsl_get_number(L, 1, fname, "pressure", 101325.0, DSL_POSITIVE, "Pa");
  double Td = dsl_has_field(L, 1, "dewpoint") ? dsl_get_number(L, 1, fname, "dewpoint", 0, DSL_POSITIVE, "K") : NAN;
  int gas = dsl_get_option(L, 1, fname, "gas", gases, 0);
  ds_error err;
  if (ds_air_tunnel(&a.air, gas == 1 ? DS_GAS_R134A : DS_GAS_AIR, T, p, Td, &err) != DS_OK) dsl_raise(L, fname, &err);
  dsl_push_air(L, &a);
  return 1;
}

static int l_air_standard(lua_State *L) {
  static const char *fname = "air.standard";
  double h = lua_isnoneornil(L, 1) ? 0 : dsl_check_number_arg(L, 1, fname, "altitude (m)");
  dsl_air a;
  memset(&a, 0, sizeof a);
  a.standard = 1;
  a.altitude_m = h;
  ds_error err;
  if (ds_air_standard(&a.air, h, &err) != DS_OK) dsl_raise(L, fname, &err);
  dsl_push_air(L, &a);
  return 1;
}

static int l_air_mach(lua_State *L) {
  const dsl_air *a = dsl_check_air(L, 1, "air:mach", NULL);
  lua_pushnumber(L, ds_air_mach(&a->air, dsl_check_number_arg(L, 2, "air:mach", "speed (m/s)")));
  return 1;
}

static int l_air_reynolds(lua_State *L) {
  const dsl_air *a = dsl_check_air(L, 1, "air:reynolds", NULL);
  double V = dsl_check_number_arg(L, 2, "air:reynolds", "speed (m/s)");
  double len = dsl_check_number_arg(L, 3, "air:reynolds", "length (m)");
  lua_pushnumber(L, ds_air_reynolds(&a->air, V, len));
  return 1;
}

static int l_air_qbar(lua_State *L) {
  const dsl_air *a = dsl_check_air(L, 1, "air:qbar", NULL);
  lua_pushnumber(L, ds_air_dynamic_pressure(&a->air, dsl_check_number_arg(L, 2, "air:qbar", "speed (m/s)")));
  return 1;
}

static int l_air_index(lua_State *L) {
  const dsl_air *u = dsl_check_air(L, 1, "air", NULL);
  const ds_air *a = &u->air;
  if (lua_type(L, 2) != LUA_TSTRING) return 0;
  const char *k = lua_tostring(L, 2);
  luaL_getmetafield(L, 1, "methods");                 /* methods */
  if (lua_getfield(L, -1, k) != LUA_TNIL) return 1;   /* methods fn */
  lua_pop(L, 2);                                      /* (empty) */
  static const struct { const char *name; size_t off; } fields[] = {
    { "temperature", offsetof(ds_air, temperature_K) },     { "pressure", offsetof(ds_air, pressure_Pa) },
    { "density", offsetof(ds_air, density_kg_m3) },         { "viscosity", offsetof(ds_air, viscosity_Pa_s) },
    { "speed_of_sound", offsetof(ds_air, speed_of_sound_m_s) }, { "gamma", offsetof(ds_air, gamma) },
    { "gas_constant", offsetof(ds_air, gas_constant_J_kgK) }, { "vapour_pressure", offsetof(ds_air, vapour_pressure_Pa) },
  };
  for (size_t i = 0; i < sizeof fields / sizeof fields[0]; i++)
    if (strcmp(k, fields[i].name) == 0) {
      lua_pushnumber(L, *(const double *)((const char *)a + fields[i].off));
      return 1;
    }
  if (strcmp(k, "dewpoint") == 0) {
    if (isnan(a->dewpoint_K)) return 0;
    lua_pushnumber(L, a->dewpoint_K);
    return 1;
  }
  if (strcmp(k, "gas") == 0) {
    lua_pushstring(L, a->gas == DS_GAS_R134A ? "r134a" : "air");
    return 1;
  }
  if (strcmp(k, "altitude") == 0 && u->standard) {
    lua_pushnumber(L, u->altitude_m);
    return 1;
  }
  return 0;
}

static int l_air_tostring(lua_State *L) {
  const dsl_air *u = dsl_check_air(L, 1, "air", NULL);
  const ds_air *a = &u->air;
  char buf[384], where[64] = "";
  if (u->standard) snprintf(where, sizeof where, "standard atmosphere at %.6g m, ", u->altitude_m);
  snprintf(buf, sizeof buf,
           "air{ %s%s, T = %.6g K, p = %.6g Pa, density = %.6g kg/m^3, viscosity = %.4g Pa s, "
           "speed of sound = %.6g m/s }",
           where, a->gas == DS_GAS_R134A ? "R-134a" : isnan(a->dewpoint_K) ? "dry air" : "moist air",
           a->temperature_K, a->pressure_Pa, a->density_kg_m3, a->viscosity_Pa_s, a->speed_of_sound_m_s);
  lua_pushstring(L, buf);
  return 1;
}

int dsl_open_air(lua_State *L) {
  static const luaL_Reg methods[] = {
    { "mach", l_air_mach }, { "reynolds", l_air_reynolds }, { "qbar", l_air_qbar }, { NULL, NULL },
  };
  static const luaL_Reg meta[] = {
    { "__index", l_air_index }, { "__tostring", l_air_tostring }, { NULL, NULL },
  };
  dsl_new_class(L, DSL_AIR, methods, meta);
  dsl_push_module(L, "air");                          /* air */
  lua_pushcfunction(L, l_air_tunnel);                   /* air fn */
  lua_setfield(L, -2, "tunnel");                      /* air */
  lua_pushcfunction(L, l_air_standard);                 /* air fn */
  lua_setfield(L, -2, "standard");                    /* air */
  lua_pop(L, 1);                                      /* (empty) */
  return 0;
}
