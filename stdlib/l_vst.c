/*
** l_vst.c — the constructor of the Vertical Spin Tunnel's free-flight
** technique, facility.vst{...}, built by the facility framework from the
** declaration in facilities/vst/vst.c (dsl_facility_construct), plus the
** one field a declaration cannot hold: `dots`, the model's reflective
** targets, { { pos = {x, y, z}, normal = {nx, ny, nz}, group = "nose" |
** "back" }, ... } with positions from the nose in body axes (metres, or
** with units: 2*inch). facility.vst_noise() returns the default noise set.
*/
#include <lauxlib.h>
#include <stdio.h>
#include <string.h>

#include "argcheck.h"
#include "l_facility.h"
#include "l_noise.h"
#include "vst.h"

/* Reads a 3-vector field of the table at idx. */
static void get_vec3(lua_State *L, int idx, const char *fname, const char *what, const char *field, double v[3]) {
  if (dsl_push_field(L, idx, field) != LUA_TTABLE)    /* vec */
    dsl_error(L, fname, "%s: field '%s' must be a table of 3 numbers", what, field);
  if (luaL_len(L, -1) != 3) dsl_error(L, fname, "%s: field '%s' must have 3 numbers", what, field);
  for (int i = 0; i < 3; i++) {
    lua_rawgeti(L, -1, i + 1);                         /* vec x */
    int isnum = 0;
    v[i] = lua_tonumberx(L, -1, &isnum);
    if (!isnum) dsl_error(L, fname, "%s: field '%s' entry %d must be a number", what, field, i + 1);
    lua_pop(L, 1);                                     /* vec */
  }
  lua_pop(L, 1);
}

static void read_dots(lua_State *L, ds_facility *fb, const char *fname) {
  ds_vst *f = (ds_vst *)fb;
  int t = dsl_push_field(L, 1, "dots");               /* dots */
  if (t == LUA_TNIL) {
    lua_pop(L, 1);
    return;
  }
  if (t != LUA_TTABLE) dsl_error(L, fname, "field 'dots' must be a list of { pos, normal, group }");
  static const char *const known[] = { "pos", "normal", "group", NULL };
  static const char *const groups[] = { "nose", "back", NULL };
  lua_Integer n = luaL_len(L, -1);
  memset(&f->dots, 0, sizeof f->dots);
  for (lua_Integer i = 1; i <= n; i++) {
    char what[48];
    snprintf(what, sizeof what, "dots[%lld]", (long long)i);
    lua_rawgeti(L, -1, i);                             /* dots dot */
    const int di = lua_absindex(L, -1);
    if (!lua_istable(L, di)) dsl_error(L, fname, "%s must be a table { pos, normal, group }", what);
    char where[96];
    snprintf(where, sizeof where, "%s: %s", fname, what);
    dsl_check_known_fields(L, di, where, known);
    double pos[3], nrm[3];
    get_vec3(L, di, fname, what, "pos", pos);
    get_vec3(L, di, fname, what, "normal", nrm);
    int g = dsl_get_option(L, di, where, "group", groups, 0);
    ds_error err;
    ds_error_clear(&err);
    if (ds_dot_pattern_add(&f->dots, pos, nrm, g, &err) != DS_OK) dsl_raise(L, where, &err);
    lua_pop(L, 1);                                     /* dots */
  }
  lua_pop(L, 1);
}

static int l_facility_vst(lua_State *L) {
  static const char *const extra[] = { "dots", NULL };
  dsl_facility_construct(L, &ds_vst_ops, "facility.vst", extra, read_dots);   /* fac */
  return 1;
}

static int l_facility_vst_noise(lua_State *L) {
  ds_noise_set ns;
  ds_vst_default_noise(&ns);
  dsl_push_noise_set(L, &ns);
  return 1;
}

int dsl_open_vst(lua_State *L) {
  static const luaL_Reg funcs[] = { { "vst", l_facility_vst }, { "vst_noise", l_facility_vst_noise }, { NULL, NULL } };
  dsl_push_module(L, "facility");                     /* facility */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);
  dsl_register_facility(L, &ds_vst_ops);
  return 0;
}
