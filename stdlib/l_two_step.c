/*
** l_two_step.c — sid.two_step(ds, { formula = "Cn ~ 1 + beta + rhat", ... })
** and sid.two_step_states(ds, {...}): the two-step method of
** sid/two_step/two_step.h from a script. Returns the estimate and the
** step-1 data set (smoothed states, coefficient histories, their sigmas).
*/
#include <lauxlib.h>
#include <math.h>
#include <string.h>

#include "argcheck.h"
#include "l_data.h"
#include "l_estimate.h"
#include "two_step.h"

static void get_triple_names(lua_State *L, int idx, const char *fname, const char *field, const char *names[3]) {
  if (dsl_push_field(L, idx, field) == LUA_TNIL) {     /* ... v */
    lua_pop(L, 1);
    return;
  }
  if (!lua_istable(L, -1) || lua_rawlen(L, -1) != 3)
    dsl_error(L, fname, "field '%s' must be a list of three channel names", field);
  for (int i = 0; i < 3; i++) {
    lua_geti(L, -1, i + 1);                            /* ... v name */
    if (lua_type(L, -1) != LUA_TSTRING) dsl_error(L, fname, "field '%s' element %d must be a channel name", field, i + 1);
    names[i] = lua_tostring(L, -1);                    /* kept alive by the options table */
    lua_pop(L, 1);                                     /* ... v */
  }
  lua_pop(L, 1);                                       /* ... */
}

static void get_vector(lua_State *L, int idx, const char *fname, const char *field, double v[3], const char *unit) {
  if (dsl_push_field(L, idx, field) == LUA_TNIL) {     /* ... v */
    lua_pop(L, 1);
    return;
  }
  if (!lua_istable(L, -1) || lua_rawlen(L, -1) != 3) dsl_error(L, fname, "field '%s' must be { x, y, z } (%s)", field, unit);
  for (int i = 0; i < 3; i++) {
    lua_geti(L, -1, i + 1);                            /* ... v x */
    int isnum = 0;
    v[i] = lua_tonumberx(L, -1, &isnum);
    if (!isnum || !isfinite(v[i])) dsl_error(L, fname, "field '%s' element %d must be a finite number (%s)", field, i + 1, unit);
    lua_pop(L, 1);                                     /* ... v */
  }
  lua_pop(L, 1);                                       /* ... */
}

static const char *get_options(lua_State *L, int idx, const char *fname, sid_two_step_options *o, int need_formula) {
  static const char *const fields[] = { "formula", "angles", "sequence", "positions", "position_is", "gravity_direction",
                                        "wind", "known_moments", "sigma_angle", "sigma_position", "q_rot", "q_trans",
                                        "samples", "seed", "mass", "inertia", "cg", "diameter", "density", "magnetic",
                                        "core_moment", "angle_stride", "trim", "dynamics", "passes", "moment_noise", NULL };
  static const char *const inertia_keys[] = { "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", NULL };
  static const char *const position_kinds[] = { "cg", "nose", NULL };
  sid_two_step_defaults(o);
  if (lua_isnoneornil(L, idx)) {
    if (need_formula) dsl_error(L, fname, "expected an options table with field 'formula' (\"Cn ~ 1 + beta + rhat\")");
    return NULL;
  }
  dsl_check_table(L, idx, fname);
  dsl_check_known_fields(L, idx, fname, fields);
  const char *formula = dsl_get_string(L, idx, fname, "formula", NULL, need_formula ? DSL_REQUIRED : 0);
  get_triple_names(L, idx, fname, "angles", o->angles);
  get_triple_names(L, idx, fname, "positions", o->positions);
  get_triple_names(L, idx, fname, "known_moments", o->known_moments);
  static const char *const magnetic_kinds[] = { "none", "maps", "truth", NULL };
  /* (the enum's AUTO is 0, the options' "none" is its NONE = 1) */
  if (dsl_has_field(L, idx, "magnetic")) o->magnetic = 1 + dsl_get_option(L, idx, fname, "magnetic", magnetic_kinds, 0);
  static const char *const dynamics_kinds[] = { "kinematic", "known_moments", NULL };
  /* (the enum's AUTO is 0, "kinematic" its KINEMATIC = 1) */
  if (dsl_has_field(L, idx, "dynamics")) o->dynamics = 1 + dsl_get_option(L, idx, fname, "dynamics", dynamics_kinds, 0);
  o->passes = (size_t)dsl_get_integer(L, idx, fname, "passes", 0, DSL_POSITIVE);
  o->core_moment_Am2 = dsl_get_number(L, idx, fname, "core_moment", NAN, DSL_POSITIVE | DSL_ALLOW_NAN, NULL);
  o->sequence = (int)dsl_get_integer(L, idx, fname, "sequence", 0, DSL_NONNEGATIVE);
  if (o->sequence && o->sequence != 123 && o->sequence != 321)
    dsl_error(L, fname, "field 'sequence' must be 123 (X-Y-Z, the VST's RX RY RZ) or 321 (phi theta psi) (got %d)", o->sequence);
  if (dsl_has_field(L, idx, "position_is")) o->position_is_nose = dsl_get_option(L, idx, fname, "position_is", position_kinds, 0);
  get_vector(L, idx, fname, "gravity_direction", o->gravity_direction, "a direction in the record's frame");
  get_vector(L, idx, fname, "wind", o->wind_m_s, "m/s in the record's frame");
  o->sigma_angle_rad = dsl_get_number(L, idx, fname, "sigma_angle", NAN, DSL_POSITIVE | DSL_ALLOW_NAN, "deg");
  o->sigma_position_m = dsl_get_number(L, idx, fname, "sigma_position", NAN, DSL_POSITIVE | DSL_ALLOW_NAN, "mm");
  if (dsl_has_field(L, idx, "trim")) o->trim = dsl_get_boolean(L, idx, fname, "trim", 1);
  if (dsl_has_field(L, idx, "moment_noise")) o->moment_noise = dsl_get_boolean(L, idx, fname, "moment_noise", 1);
  /* 0 (not given): the record's camera frames decide (two_step.h) */
  o->angle_stride = (size_t)dsl_get_integer(L, idx, fname, "angle_stride", 0, DSL_POSITIVE);
  o->q_rot = dsl_get_number(L, idx, fname, "q_rot", NAN, DSL_POSITIVE | DSL_ALLOW_NAN, NULL);
  o->q_trans = dsl_get_number(L, idx, fname, "q_trans", NAN, DSL_POSITIVE | DSL_ALLOW_NAN, NULL);
  o->samples = (size_t)dsl_get_integer(L, idx, fname, "samples", (lua_Integer)o->samples, DSL_NONNEGATIVE);
  if (o->samples == 1) dsl_error(L, fname, "field 'samples' must be 0 (no step-1 bounds) or at least 2 (got 1)");
  if (o->samples > 10000) dsl_error(L, fname, "field 'samples' must be at most 10000 (got %zu)", o->samples);
  o->seed = (uint64_t)dsl_get_integer(L, idx, fname, "seed", 1, DSL_NONNEGATIVE);
  o->mass_kg = dsl_get_number(L, idx, fname, "mass", NAN, DSL_POSITIVE | DSL_ALLOW_NAN, "kg");
  o->diameter_m = dsl_get_number(L, idx, fname, "diameter", NAN, DSL_POSITIVE | DSL_ALLOW_NAN, "inch");
  o->density_kg_m3 = dsl_get_number(L, idx, fname, "density", NAN, DSL_POSITIVE | DSL_ALLOW_NAN, NULL);
  if (dsl_push_field(L, idx, "inertia") != LUA_TNIL) {  /* ... I */
    if (!lua_istable(L, -1)) dsl_error(L, fname, "field 'inertia' must be a table { Ixx = .., Iyy = .., ... } (kg m^2)");
    dsl_check_known_fields(L, -1, fname, inertia_keys);
    for (int i = 0; i < 6; i++) {
      char path[32];
      snprintf(path, sizeof path, "inertia.%s", inertia_keys[i]);
      if (dsl_has_field(L, idx, path)) o->inertia[i] = dsl_get_number(L, idx, fname, path, 0, 0, NULL);
    }
  }
  lua_pop(L, 1);                                       /* ... */
  get_vector(L, idx, fname, "cg", o->cg_m, "the CG from the nose, body axes, m");
  return formula;
}

static void push_info(lua_State *L, const sid_two_step_info *info) {
  lua_createtable(L, 0, 14);                           /* ... info */
  lua_pushnumber(L, info->q_rot);                      /* ... info v */
  lua_setfield(L, -2, "q_rot");                        /* ... info */
  lua_pushnumber(L, info->q_trans);
  lua_setfield(L, -2, "q_trans");
  lua_pushnumber(L, info->nis_rot);
  lua_setfield(L, -2, "nis_rot");
  lua_pushnumber(L, info->nis_trans);
  lua_setfield(L, -2, "nis_trans");
  lua_pushinteger(L, (lua_Integer)info->angle_stride);
  lua_setfield(L, -2, "angle_stride");
  lua_pushnumber(L, info->fit_t0);
  lua_setfield(L, -2, "fit_t0");
  lua_pushnumber(L, info->fit_t1);
  lua_setfield(L, -2, "fit_t1");
  lua_pushinteger(L, info->sequence);
  lua_setfield(L, -2, "sequence");
  lua_pushstring(L, info->dynamics == SID_TS_DYNAMICS_KNOWN ? "known_moments" : "kinematic");
  lua_setfield(L, -2, "dynamics");
  lua_pushinteger(L, (lua_Integer)info->passes);
  lua_setfield(L, -2, "passes");
  lua_createtable(L, 3, 0);                            /* ... info prior */
  for (int i = 0; i < 3; i++) {
    lua_createtable(L, 0, 3);                          /* ... info prior axis */
    lua_pushnumber(L, info->prior[i][0]);
    lua_setfield(L, -2, "c0");
    lua_pushnumber(L, info->prior[i][1]);
    lua_setfield(L, -2, "stiffness");
    lua_pushnumber(L, info->prior[i][2]);
    lua_setfield(L, -2, "damping");
    lua_rawseti(L, -2, i + 1);                         /* ... info prior */
  }
  lua_setfield(L, -2, "prior");                        /* ... info */
  lua_createtable(L, 3, 0);                            /* ... info sa */
  for (int i = 0; i < 3; i++) lua_pushnumber(L, info->sigma_angle_rad[i]), lua_rawseti(L, -2, i + 1);
  lua_setfield(L, -2, "sigma_angle");                  /* ... info */
  lua_createtable(L, 3, 0);                            /* ... info sp */
  for (int i = 0; i < 3; i++) lua_pushnumber(L, info->sigma_position_m[i]), lua_rawseti(L, -2, i + 1);
  lua_setfield(L, -2, "sigma_position");               /* ... info */
  lua_pushboolean(L, info->moment_error_modelled);     /* ... info b */
  lua_setfield(L, -2, "moment_error_modelled");        /* ... info */
  lua_createtable(L, 3, 0);                            /* ... info mn */
  for (int i = 0; i < 3; i++) lua_pushnumber(L, info->moment_noise[i]), lua_rawseti(L, -2, i + 1);
  lua_setfield(L, -2, "moment_noise");                 /* ... info */
}

/* sid.two_step(ds, { formula = ..., ... }) → estimate, states, info */
static int l_sid_two_step(lua_State *L) {
  const char *fname = "sid.two_step";
  ds_dataset *in = dsl_check_dataset(L, 1, fname);
  sid_two_step_options o;
  const char *formula = get_options(L, 2, fname, &o, 1);
  sid_estimate *e = dsl_new_estimate(L, "two_step");  /* ... fit (empty until fitted) */
  ds_dataset **states = dsl_new_dataset(L);            /* ... fit states (empty) */
  sid_two_step_info info;
  ds_error err;
  ds_error_clear(&err);
  if (sid_two_step(in, formula, &o, e, states, &info, &err) != DS_OK) dsl_raise(L, fname, &err);
  push_info(L, &info);                                 /* ... fit states info */
  return 3;
}

/* sid.two_step_states(ds [, {...}]) → states, info: step 1 alone. */
static int l_sid_two_step_states(lua_State *L) {
  const char *fname = "sid.two_step_states";
  ds_dataset *in = dsl_check_dataset(L, 1, fname);
  sid_two_step_options o;
  get_options(L, 2, fname, &o, 0);
  ds_dataset **states = dsl_new_dataset(L);            /* ... states (empty until made) */
  sid_two_step_info info;
  ds_error err;
  ds_error_clear(&err);
  if (sid_two_step_states(in, &o, states, &info, &err) != DS_OK) dsl_raise(L, fname, &err);
  push_info(L, &info);                                 /* ... states info */
  return 2;
}

int dsl_open_two_step(lua_State *L) {
  static const luaL_Reg funcs[] = { { "two_step", l_sid_two_step }, { "two_step_states", l_sid_two_step_states }, { NULL, NULL } };
  dsl_push_module(L, "sid");                           /* sid */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);                                       /* */
  return 0;
}
