/*
** l_model.c — Lua binding of the test model and its true aerodynamics
** (l_model.h): model.body{...} ("dynstab.body"), aero.linear{...} and
** aero.table{...} ("dynstab.aero"), with a:get(name), a:with{...},
** a:params(), parameter access by name (a.Cmq) and printing.
**
** For an axisymmetric capsule (the default) the yaw-plane derivatives that a
** script leaves out mirror the pitch plane: CYb = −CNa, Cnb = −Cma,
** Cnr = Cmq, Cnbdot = −Cmadot, CYbdot = −CNadot (w→v, q→−r, M→−N).
*/
#include "l_model.h"

#include <lauxlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "l_facility.h"

typedef struct l_body {
  ds_body b;
} l_body;

typedef struct l_aero {
  ds_aero *a;
} l_aero;

/* ------------------------------------------------------------------ body */

const ds_body *dsl_check_body(lua_State *L, int idx, const char *fname, const char *what) {
  l_body *u = dsl_check_object(L, idx, DSL_BODY, fname, what ? what : "a body (model.body{...})");
  return &u->b;
}

void dsl_push_body(lua_State *L, const ds_body *b) {
  l_body *u = lua_newuserdatauv(L, sizeof *u, 0);   /* ud */
  u->b = *b;
  luaL_setmetatable(L, DSL_BODY);
}

static int l_model_body(lua_State *L) {
  static const char *fname = "model.body";
  static const char *const known[] = { "name", "diameter", "mass", "inertia", "cg", "area", NULL };
  static const char *const known_inertia[] = { "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  ds_body b;
  const char *name = dsl_get_string(L, 1, fname, "name", "body", 0);
  double d = dsl_get_number(L, 1, fname, "diameter", 0, DSL_REQUIRED | DSL_POSITIVE, "m");
  double mass = dsl_get_number(L, 1, fname, "mass", 0, DSL_REQUIRED | DSL_POSITIVE, "kg");
  ds_body_init(&b, name, d, mass);
  b.area_m2 = dsl_get_number(L, 1, fname, "area", b.area_m2, DSL_POSITIVE, "m^2");
  if (dsl_push_field(L, 1, "inertia") != LUA_TTABLE)  /* inertia */
    dsl_error(L, fname, "field 'inertia' must be a table { Ixx = ..., Iyy = ..., Izz = ... } (kg m^2)");
  dsl_check_known_fields(L, -1, fname, known_inertia);
  lua_pop(L, 1);                                      /* (empty) */
  b.inertia[0][0] = dsl_get_number(L, 1, fname, "inertia.Ixx", 0, DSL_REQUIRED | DSL_POSITIVE, "kg m^2");
  b.inertia[1][1] = dsl_get_number(L, 1, fname, "inertia.Iyy", 0, DSL_REQUIRED | DSL_POSITIVE, "kg m^2");
  b.inertia[2][2] = dsl_get_number(L, 1, fname, "inertia.Izz", 0, DSL_REQUIRED | DSL_POSITIVE, "kg m^2");
  /* Products are the tensor's off-diagonal elements (I_xy = −∫xy dm, body.h). */
  b.inertia[0][1] = b.inertia[1][0] = dsl_get_number(L, 1, fname, "inertia.Ixy", 0, 0, "kg m^2");
  b.inertia[0][2] = b.inertia[2][0] = dsl_get_number(L, 1, fname, "inertia.Ixz", 0, 0, "kg m^2");
  b.inertia[1][2] = b.inertia[2][1] = dsl_get_number(L, 1, fname, "inertia.Iyz", 0, 0, "kg m^2");
  if (dsl_has_field(L, 1, "cg")) {
    size_t n = 0;
    double *cg = dsl_get_number_array_ud(L, 1, fname, "cg", &n, 0);   /* ... buf */
    if (n != 3) dsl_error(L, fname, "field 'cg' must hold 3 numbers {x, y, z} (m, body axes from the nose), got %zu", n);
    memcpy(b.cg_m, cg, sizeof b.cg_m);
    lua_pop(L, 1);                                    /* ... */
  }
  ds_error err;
  if (ds_body_check(&b, &err) != DS_OK) dsl_raise(L, fname, &err);
  dsl_body_warn(L, &b, fname);   /* 6 m and 0.62 kg: diameter = 6 without *inch */
  dsl_push_body(L, &b);
  return 1;
}

static void push_vec3(lua_State *L, const double v[3]) {
  lua_createtable(L, 3, 0);                           /* t */
  for (int i = 0; i < 3; i++) {
    lua_pushnumber(L, v[i]);                          /* t v */
    lua_rawseti(L, -2, i + 1);                        /* t */
  }
}

static int l_body_index(lua_State *L) {
  const ds_body *b = dsl_check_body(L, 1, "body", NULL);
  const char *k = dsl_index_key(L, 2);
  if (!k) return 0;                                   /* nil */
  if (strcmp(k, "name") == 0) lua_pushstring(L, b->name);
  else if (strcmp(k, "diameter") == 0) lua_pushnumber(L, b->diameter_m);
  else if (strcmp(k, "area") == 0) lua_pushnumber(L, b->area_m2);
  else if (strcmp(k, "mass") == 0) lua_pushnumber(L, b->mass_kg);
  else if (strcmp(k, "cg") == 0) push_vec3(L, b->cg_m);
  else if (strcmp(k, "inertia") == 0) {
    static const char *const names[3][3] = { { "Ixx", "Ixy", "Ixz" }, { NULL, "Iyy", "Iyz" }, { NULL, NULL, "Izz" } };
    lua_createtable(L, 0, 6);                         /* t */
    for (int i = 0; i < 3; i++)
      for (int j = i; j < 3; j++) {
        lua_pushnumber(L, b->inertia[i][j]);          /* t v */
        lua_setfield(L, -2, names[i][j]);             /* t */
      }
  } else
    lua_pushnil(L);
  return 1;
}

static int l_body_tostring(lua_State *L) {
  const ds_body *b = dsl_check_body(L, 1, "body", NULL);
  char buf[512];
  snprintf(buf, sizeof buf,
           "model.body{ name = \"%s\", diameter = %.6g m, mass = %.6g kg, inertia = { Ixx = %.6g, Iyy = %.6g, "
           "Izz = %.6g, Ixy = %.6g, Ixz = %.6g, Iyz = %.6g } kg m^2, cg = { %.6g, %.6g, %.6g } m }",
           b->name, b->diameter_m, b->mass_kg, b->inertia[0][0], b->inertia[1][1], b->inertia[2][2],
           b->inertia[0][1], b->inertia[0][2], b->inertia[1][2], b->cg_m[0], b->cg_m[1], b->cg_m[2]);
  lua_pushstring(L, buf);
  return 1;
}

/* ------------------------------------------------------------------ aero */

const ds_aero *dsl_test_aero(lua_State *L, int idx) {
  l_aero *u = luaL_testudata(L, idx, DSL_AERO);
  return u ? u->a : NULL;
}

const ds_aero *dsl_check_aero(lua_State *L, int idx, const char *fname, const char *what) {
  l_aero *u = dsl_check_object(L, idx, DSL_AERO, fname, what ? what : "an aerodynamic model (aero.linear{...})");
  if (!u->a) dsl_error(L, fname, "the aerodynamic model has been closed");
  return u->a;
}

/* A new empty aero object on the stack (userdata before the resource). */
static l_aero *new_aero_ud(lua_State *L) {
  l_aero *u = lua_newuserdatauv(L, sizeof *u, 0);   /* ud */
  u->a = NULL;
  luaL_setmetatable(L, DSL_AERO);
  return u;
}

void dsl_push_aero(lua_State *L, ds_aero *a) {
  l_aero *u = new_aero_ud(L);                        /* ud */
  u->a = a;
}

static int l_aero_gc(lua_State *L) {
  l_aero *u = luaL_checkudata(L, 1, DSL_AERO);
  ds_aero_free(u->a);
  u->a = NULL;
  return 0;
}

static void set_param(lua_State *L, ds_aero *a, const char *fname, const char *name, double v) {
  ds_error err;
  if (ds_aero_set(a, name, v, &err) != DS_OK) dsl_raise(L, fname, &err);
}

/* damping = { C0 = ..., alpha_z = ... } (nonlinear capsule damping). */
static void read_damping(lua_State *L, ds_aero *a, const char *fname) {
  static const char *const known[] = { "C0", "alpha_z", NULL };
  if (!dsl_has_field(L, 1, "damping")) return;
  if (dsl_push_field(L, 1, "damping") != LUA_TTABLE) /* damping */
    dsl_error(L, fname, "field 'damping' must be a table { C0 = ..., alpha_z = ... }");
  dsl_check_known_fields(L, -1, fname, known);
  lua_pop(L, 1);                                      /* (empty) */
  set_param(L, a, fname, "C0", dsl_get_number(L, 1, fname, "damping.C0", 0, DSL_REQUIRED, NULL));
  set_param(L, a, fname, "alpha_z",
            dsl_get_number(L, 1, fname, "damping.alpha_z", 0, DSL_REQUIRED | DSL_POSITIVE, "deg"));
}

static int l_aero_linear(lua_State *L) {
  static const char *fname = "aero.linear";
  static const char *const known[] = { "CA",  "CN0", "CNa", "CNadot", "CY0", "CYb", "CYbdot", "Cl0",
                                       "Clp", "Cm0", "Cma", "Cmq",    "Cmadot", "Cn0", "Cnb",
                                       "Cnr", "Cnbdot", "damping", "axisymmetric", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  l_aero *u = new_aero_ud(L);                         /* ud */
  u->a = ds_aero_linear_new();
  if (!u->a) dsl_error(L, fname, "out of memory");
  for (size_t i = 0; known[i] && strcmp(known[i], "damping") != 0; i++)
    set_param(L, u->a, fname, known[i], dsl_get_number(L, 1, fname, known[i], 0, 0, NULL));
  if (dsl_get_boolean(L, 1, fname, "axisymmetric", 1)) {
    static const struct { const char *yaw, *pitch; double sign; } mirror[] = {
      { "CYb", "CNa", -1 }, { "Cnb", "Cma", -1 }, { "Cnr", "Cmq", 1 }, { "Cnbdot", "Cmadot", -1 },
      { "CYbdot", "CNadot", -1 },
    };
    for (size_t i = 0; i < sizeof mirror / sizeof mirror[0]; i++)
      if (!dsl_has_field(L, 1, mirror[i].yaw)) {
        double v = 0;
        ds_aero_get(u->a, mirror[i].pitch, &v);
        set_param(L, u->a, fname, mirror[i].yaw, mirror[i].sign * v);
      }
  }
  read_damping(L, u->a, fname);
  return 1;
}

/* Reads numeric array `field` of exactly n values into a userdata buffer
** left on the stack (so a later Lua error cannot leak it); NULL when absent
** and optional. */
static double *get_column(lua_State *L, const char *fname, const char *field, size_t n, int required) {
  size_t got = 0;
  double *buf = dsl_get_number_array_ud(L, 1, fname, field, &got, required ? DSL_REQUIRED : 0);   /* ... buf */
  if (buf && got != n) dsl_error(L, fname, "field '%s' has %zu values but 'alpha' has %zu", field, got, n);
  return buf;
}

static int l_aero_table(lua_State *L) {
  static const char *fname = "aero.table";
  static const char *const known[] = { "alpha", "alpha_unit", "CA",  "CN",      "Cm",     "Cmq",
                                       "Cl0",   "Clp",        "Cmadot", "damping", "extrapolate", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  int top = lua_gettop(L);
  size_t n = 0;
  double *alpha = dsl_get_number_array_ud(L, 1, fname, "alpha", &n, DSL_REQUIRED);   /* buf */
  double unit = dsl_get_number(L, 1, fname, "alpha_unit", 1, DSL_POSITIVE, NULL);
  for (size_t i = 0; i < n; i++) alpha[i] *= unit;
  double *CA = get_column(L, fname, "CA", n, 1);
  double *CN = get_column(L, fname, "CN", n, 1);
  double *Cm = get_column(L, fname, "Cm", n, 1);
  double *Cmq = get_column(L, fname, "Cmq", n, 0);
  int extrapolate = dsl_get_boolean(L, 1, fname, "extrapolate", 0);
  l_aero *u = new_aero_ud(L);                         /* bufs... ud */
  ds_error err;
  if (ds_aero_table_new(n, alpha, CA, CN, Cm, Cmq, extrapolate, &u->a, &err) != DS_OK)
    dsl_raise(L, fname, &err);
  static const char *const scalars[] = { "Cl0", "Clp", "Cmadot", NULL };
  for (size_t i = 0; scalars[i]; i++)
    set_param(L, u->a, fname, scalars[i], dsl_get_number(L, 1, fname, scalars[i], 0, 0, NULL));
  read_damping(L, u->a, fname);
  lua_replace(L, top + 1);                            /* ud bufs... */
  lua_settop(L, top + 1);                             /* ud */
  return 1;
}

static int l_aero_get(lua_State *L) {
  const ds_aero *a = dsl_check_aero(L, 1, "aero:get", NULL);
  const char *name = dsl_check_string_arg(L, 2, "aero:get", "parameter name");
  double v;
  if (!ds_aero_get(a, name, &v)) {
    ds_error err;
    ds_aero *tmp = ds_aero_clone(a);
    ds_aero_set(tmp, name, 0, &err);   /* builds the "no parameter" message */
    ds_aero_free(tmp);
    dsl_raise(L, "aero:get", &err);
  }
  lua_pushnumber(L, v);
  return 1;
}

/* a:with{ Cmq = -0.03, ... }: a modified copy; the original is unchanged. */
static int l_aero_with(lua_State *L) {
  static const char *fname = "aero:with";
  const ds_aero *a = dsl_check_aero(L, 1, fname, NULL);
  dsl_check_table(L, 2, fname);
  l_aero *u = new_aero_ud(L);                         /* a t ud */
  u->a = ds_aero_clone(a);
  if (!u->a) dsl_error(L, fname, "out of memory");
  lua_pushnil(L);                                     /* a t ud nil */
  while (lua_next(L, 2)) {                            /* a t ud k v */
    if (lua_type(L, -2) != LUA_TSTRING) dsl_error(L, fname, "parameter names must be strings");
    const char *k = lua_tostring(L, -2);
    int isnum = 0;
    double v = lua_tonumberx(L, -1, &isnum);
    if (!isnum) dsl_error(L, fname, "parameter '%s' must be a number (got %s)", k, luaL_typename(L, -1));
    set_param(L, u->a, fname, k, v);
    lua_pop(L, 1);                                    /* a t ud k */
  }
  return 1;                                           /* a t ud */
}

/* a:params(): { name = value, ... } and, second, the names in order. */
static int l_aero_params(lua_State *L) {
  const ds_aero *a = dsl_check_aero(L, 1, "aero:params", NULL);
  size_t n = ds_aero_param_count(a);
  lua_createtable(L, 0, (int)n);                      /* t */
  lua_createtable(L, (int)n, 0);                      /* t names */
  for (size_t i = 0; i < n; i++) {
    const char *name = ds_aero_param_name(a, i);
    double v = 0;
    ds_aero_get(a, name, &v);
    lua_pushnumber(L, v);                             /* t names v */
    lua_setfield(L, -3, name);                        /* t names */
    lua_pushstring(L, name);                          /* t names name */
    lua_rawseti(L, -2, (lua_Integer)i + 1);           /* t names */
  }
  return 2;
}

static int l_aero_index(lua_State *L) {
  const ds_aero *a = dsl_check_aero(L, 1, "aero", NULL);
  if (lua_type(L, 2) != LUA_TSTRING) return 0;
  const char *k = lua_tostring(L, 2);
  luaL_getmetafield(L, 1, "methods");                 /* methods */
  if (lua_getfield(L, -1, k) != LUA_TNIL) return 1;   /* methods fn */
  lua_pop(L, 2);                                      /* (empty) */
  if (strcmp(k, "kind") == 0) {
    lua_pushstring(L, ds_aero_kind_of(a) == DS_AERO_TABLE ? "table" : "linear");
    return 1;
  }
  if (strcmp(k, "alpha") == 0 && ds_aero_kind_of(a) == DS_AERO_TABLE) {
    const double *al = ds_aero_table_alpha(a);
    size_t n = ds_aero_table_size(a);
    lua_createtable(L, (int)n, 0);                    /* t */
    for (size_t i = 0; i < n; i++) {
      lua_pushnumber(L, al[i]);                       /* t v */
      lua_rawseti(L, -2, (lua_Integer)i + 1);         /* t */
    }
    return 1;
  }
  double v;
  if (ds_aero_get(a, k, &v)) {
    lua_pushnumber(L, v);
    return 1;
  }
  return 0;
}

static int l_aero_tostring(lua_State *L) {
  const ds_aero *a = dsl_check_aero(L, 1, "aero", NULL);
  char buf[1024];
  ds_aero_describe(a, buf, sizeof buf);
  lua_pushstring(L, buf);
  return 1;
}

int dsl_open_model(lua_State *L) {
  static const luaL_Reg body_meta[] = { { "__index", l_body_index }, { "__tostring", l_body_tostring }, { NULL, NULL } };
  static const luaL_Reg aero_methods[] = {
    { "get", l_aero_get }, { "with", l_aero_with }, { "params", l_aero_params }, { NULL, NULL },
  };
  static const luaL_Reg aero_meta[] = {
    { "__index", l_aero_index }, { "__tostring", l_aero_tostring }, { "__gc", l_aero_gc }, { NULL, NULL },
  };
  dsl_new_class(L, DSL_BODY, NULL, body_meta);
  dsl_new_class(L, DSL_AERO, aero_methods, aero_meta);
  dsl_push_module(L, "model");                        /* model */
  lua_pushcfunction(L, l_model_body);                   /* model fn */
  lua_setfield(L, -2, "body");                        /* model */
  lua_pop(L, 1);                                      /* (empty) */
  dsl_push_module(L, "aero");                         /* aero */
  lua_pushcfunction(L, l_aero_linear);                  /* aero fn */
  lua_setfield(L, -2, "linear");                      /* aero */
  lua_pushcfunction(L, l_aero_table);                   /* aero fn */
  lua_setfield(L, -2, "table");                       /* aero */
  lua_pop(L, 1);                                      /* (empty) */
  return 0;
}
