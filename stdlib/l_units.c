/*
** l_units.c — the unit globals (deg, inch, Hz, ...), degF()/degC() and the
** `units` table with units.to(value, "deg") for printing in a chosen unit.
*/
#include <lauxlib.h>
#include <string.h>

#include "argcheck.h"
#include "units.h"

static int l_units_to(lua_State *L) {
  double v = dsl_check_number_arg(L, 1, "units.to", "value");
  const char *unit = dsl_check_string_arg(L, 2, "units.to", "unit name");
  double out;
  if (!dsl_unit_from_si(unit, v, &out)) dsl_error(L, "units.to", "unknown unit '%s'", unit);
  lua_pushnumber(L, out);
  return 1;
}

static int l_units_si(lua_State *L) {
  const char *unit = dsl_check_string_arg(L, 1, "units.si", "unit name");
  double si = dsl_unit_si(unit);
  if (si == 0.0) dsl_error(L, "units.si", "unknown unit '%s'", unit);
  lua_pushnumber(L, si);
  return 1;
}

static int deg_f(lua_State *L) {
  double f = dsl_check_number_arg(L, 1, "degF", "temperature in degrees Fahrenheit");
  lua_pushnumber(L, (f + 459.67) * 5.0 / 9.0);
  return 1;
}

static int deg_c(lua_State *L) {
  double c = dsl_check_number_arg(L, 1, "degC", "temperature in degrees Celsius");
  lua_pushnumber(L, c + 273.15);
  return 1;
}

int dsl_open_units(lua_State *L) {
  static const luaL_Reg funcs[] = { { "to", l_units_to }, { "si", l_units_si }, { NULL, NULL } };
  luaL_newlib(L, funcs);                           /* units */
  lua_newtable(L);                                 /* units list */
  for (const dsl_unit *u = dsl_units; u->name; u++) {
    lua_pushnumber(L, u->si);                      /* units list si */
    lua_pushvalue(L, -1);                          /* units list si si */
    lua_setglobal(L, u->name);                     /* units list si */
    lua_setfield(L, -2, u->name);                  /* units list */
  }
  lua_setfield(L, -2, "list");                     /* units */
  lua_setglobal(L, "units");                       /* (empty) */
  lua_register(L, "degF", deg_f);
  lua_register(L, "degC", deg_c);
  return 0;
}
