/*
** l_noise.c — Lua binding of noise sources and sets (l_noise.h). A source is
** plain data without a name; a set gives each source its name, which is
** what a facility looks sources up by and what `set:scaled{ balance = 2 }`
** and campaign fields "noise.balance" address.
*/
#include "l_noise.h"

#include <lauxlib.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "argcheck.h"

static const char *const kind_names[] = { "white", "dryden", "tone", "bias", "drift", NULL };

static ds_noise_source *check_source(lua_State *L, int idx, const char *fname) {
  return dsl_check_object(L, idx, DSL_NOISE, fname, "a noise source (noise.white{...}, ...)");
}

const ds_noise_set *dsl_check_noise_set(lua_State *L, int idx, const char *fname, const char *what) {
  return dsl_check_object(L, idx, DSL_NOISESET, fname, what ? what : "a noise set (noise.set{...})");
}

void dsl_push_noise_set(lua_State *L, const ds_noise_set *set) {
  ds_noise_set *s = lua_newuserdatauv(L, sizeof *s, 0);   /* set */
  *s = *set;
  luaL_setmetatable(L, DSL_NOISESET);
}

static ds_noise_source *push_source(lua_State *L, ds_noise_kind kind) {
  ds_noise_source *s = lua_newuserdatauv(L, sizeof *s, 0);  /* src */
  memset(s, 0, sizeof *s);
  s->kind = kind;
  s->scale = 1;
  luaL_setmetatable(L, DSL_NOISE);
  return s;
}

/* noise.white{ sigma = x } or { fraction_of_full_scale = f } or, for a
** camera's centroids, { px = x } (sigma in pixels; dsl.md's name). */
static int noise_white_kind(lua_State *L, const char *fname, ds_noise_kind kind) {
  static const char *const known[] = { "sigma", "fraction_of_full_scale", "px", "scale", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  int has_s = dsl_has_field(L, 1, "sigma"), has_f = dsl_has_field(L, 1, "fraction_of_full_scale");
  int has_px = dsl_has_field(L, 1, "px");
  if (has_s + has_f + has_px != 1)
    dsl_error(L, fname,
              "give exactly one of 'sigma' (in the measured quantity's units), 'px' (pixels) or 'fraction_of_full_scale'");
  double sigma = has_px ? dsl_get_number(L, 1, fname, "px", 0, DSL_NONNEGATIVE, NULL)
                        : dsl_get_number(L, 1, fname, "sigma", 0, DSL_NONNEGATIVE, NULL);
  double frac = dsl_get_number_range(L, 1, fname, "fraction_of_full_scale", 0, DSL_NONNEGATIVE, NULL, 0, 1);
  double scale = dsl_get_number(L, 1, fname, "scale", 1, DSL_NONNEGATIVE, NULL);
  ds_noise_source *s = push_source(L, kind);
  s->sigma = sigma, s->fraction_of_full_scale = frac, s->scale = scale;
  return 1;
}

static int l_noise_white(lua_State *L) { return noise_white_kind(L, "noise.white", DS_NOISE_WHITE); }
static int l_noise_bias(lua_State *L) { return noise_white_kind(L, "noise.bias", DS_NOISE_BIAS); }
static int l_noise_drift(lua_State *L) { return noise_white_kind(L, "noise.drift", DS_NOISE_DRIFT); }

static int l_noise_dryden(lua_State *L) {
  const char *fname = "noise.dryden";
  static const char *const known[] = { "intensity", "length_scale", "scale", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  double in = dsl_get_number_range(L, 1, fname, "intensity", 0, DSL_REQUIRED | DSL_NONNEGATIVE, NULL, 0, 0.5);
  double Ls = dsl_get_number(L, 1, fname, "length_scale", 0, DSL_NONNEGATIVE, "meter");
  double scale = dsl_get_number(L, 1, fname, "scale", 1, DSL_NONNEGATIVE, NULL);
  ds_noise_source *s = push_source(L, DS_NOISE_DRYDEN);
  s->intensity = in, s->length_scale_m = Ls, s->scale = scale;
  return 1;
}

/* noise.tone{ amplitude = a, frequency = f } or { amplitude = a, blades = n
** [, rpm = r] }: without rpm the facility's fan speed drives the tone. */
static int l_noise_tone(lua_State *L) {
  const char *fname = "noise.tone";
  static const char *const known[] = { "amplitude", "blades", "rpm", "frequency", "scale", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  double amp = dsl_get_number(L, 1, fname, "amplitude", 0, DSL_REQUIRED | DSL_NONNEGATIVE, NULL);
  double blades = dsl_get_number(L, 1, fname, "blades", 0, DSL_NONNEGATIVE, NULL);
  double rpm = dsl_get_number(L, 1, fname, "rpm", 0, DSL_NONNEGATIVE, NULL);
  double fr = dsl_get_number(L, 1, fname, "frequency", 0, DSL_NONNEGATIVE, "Hz");
  double scale = dsl_get_number(L, 1, fname, "scale", 1, DSL_NONNEGATIVE, NULL);
  ds_noise_source *s = push_source(L, DS_NOISE_TONE);
  s->amplitude = amp, s->blades = blades, s->rpm = rpm, s->frequency_hz = fr, s->scale = scale;
  ds_error err;
  /* Whether a fan speed is needed is the facility's to say (at its run):
  ** here only the combinations that can never be right. */
  if (ds_noise_tone_check(s, 1, &err) != DS_OK) dsl_error(L, fname, "%s", err.message);
  return 1;
}

/* Puts every named source of the table at idx into *set (replacing a
** source of the same name): noise.set{...} and set:with{...}. */
static void put_sources(lua_State *L, int idx, ds_noise_set *set, const char *fname) {
  lua_pushnil(L);                                     /* nil */
  while (lua_next(L, idx)) {                          /* key value */
    if (lua_type(L, -2) != LUA_TSTRING) dsl_error(L, fname, "sources are named: use name = noise.white{...}");
    const char *name = lua_tostring(L, -2);
    if (strlen(name) >= sizeof set->source[0].name) dsl_error(L, fname, "source name '%s' is too long", name);
    ds_noise_source *src = luaL_testudata(L, -1, DSL_NOISE);
    if (!src) dsl_error(L, fname, "field '%s' must be a noise source such as noise.white{...} (got %s)", name, luaL_typename(L, -1));
    ds_noise_source s = *src;
    snprintf(s.name, sizeof s.name, "%s", name);
    ds_error err;
    if (ds_noise_put(set, &s, &err) != DS_OK) dsl_raise(L, fname, &err);
    lua_pop(L, 1);                                    /* key */
  }
}

/* noise.set{ balance = noise.white{...}, q = ..., ... } */
static int l_noise_set(lua_State *L) {
  const char *fname = "noise.set";
  dsl_check_table(L, 1, fname);
  ds_noise_set set;
  memset(&set, 0, sizeof set);
  put_sources(L, 1, &set, fname);
  dsl_push_noise_set(L, &set);                        /* args set */
  return 1;
}

static int l_noise_none(lua_State *L) {
  ds_noise_set set;
  memset(&set, 0, sizeof set);
  dsl_push_noise_set(L, &set);
  return 1;
}

/* set:scaled{ balance = 2, q = 0 }: a copy with those sources' scales
** multiplied. */
static int l_noise_set_scaled(lua_State *L) {
  const char *fname = "noise_set:scaled";
  const ds_noise_set *set = dsl_check_noise_set(L, 1, fname, NULL);
  dsl_check_table(L, 2, fname);
  ds_noise_set copy = *set;
  lua_pushnil(L);
  while (lua_next(L, 2)) {                            /* key value */
    const char *name = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : "?";
    ds_noise_source *s = ds_noise_find_mut(&copy, name);
    if (!s) {
      char list[256] = "";
      size_t used = 0;
      for (size_t i = 0; i < copy.count && used < sizeof list - 40; i++)
        used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", copy.source[i].name);
      dsl_error(L, fname, "the set has no source '%s' (it has: %s)", name, used ? list : "none");
    }
    double f = dsl_check_number_arg(L, -1, fname, "scale factor");
    if (!(f >= 0)) dsl_error(L, fname, "scale of '%s' must not be negative (got %g)", name, f);
    s->scale *= f;
    lua_pop(L, 1);                                    /* key */
  }
  dsl_push_noise_set(L, &copy);
  return 1;
}

/* set:with{ turbulence = noise.dryden{ intensity = 0.007 } }: a copy with
** those sources added, or replaced when the set holds them already. */
static int l_noise_set_with(lua_State *L) {
  const char *fname = "noise_set:with";
  const ds_noise_set *set = dsl_check_noise_set(L, 1, fname, NULL);
  dsl_check_table(L, 2, fname);
  ds_noise_set copy = *set;
  put_sources(L, 2, &copy, fname);
  dsl_push_noise_set(L, &copy);                       /* set */
  return 1;
}

static int l_noise_set_sources(lua_State *L) {
  const ds_noise_set *set = dsl_check_noise_set(L, 1, "noise_set:sources", NULL);
  lua_createtable(L, (int)set->count, 0);            /* names */
  for (size_t i = 0; i < set->count; i++) {
    lua_pushstring(L, set->source[i].name);
    lua_rawseti(L, -2, (lua_Integer)i + 1);
  }
  return 1;
}

static void describe_source(const ds_noise_source *s, char *buf, size_t size) {
  size_t u = (size_t)snprintf(buf, size, "noise.%s{ ", kind_names[s->kind]);
  switch (s->kind) {
  case DS_NOISE_DRYDEN:
    u += (size_t)snprintf(buf + u, size - u, "intensity = %g", s->intensity);
    if (s->length_scale_m > 0) u += (size_t)snprintf(buf + u, size - u, ", length_scale = %g m", s->length_scale_m);
    break;
  case DS_NOISE_TONE:
    u += (size_t)snprintf(buf + u, size - u, "amplitude = %g", s->amplitude);
    if (s->blades > 0) u += (size_t)snprintf(buf + u, size - u, ", blades = %g", s->blades);
    if (s->rpm > 0) u += (size_t)snprintf(buf + u, size - u, ", rpm = %g", s->rpm);
    if (s->frequency_hz > 0) u += (size_t)snprintf(buf + u, size - u, ", frequency = %g Hz", s->frequency_hz);
    break;
  default:
    if (s->fraction_of_full_scale > 0)
      u += (size_t)snprintf(buf + u, size - u, "fraction_of_full_scale = %g", s->fraction_of_full_scale);
    else
      u += (size_t)snprintf(buf + u, size - u, "sigma = %g", s->sigma);
  }
  if (u < size && s->scale != 1) u += (size_t)snprintf(buf + u, size - u, ", scale = %g", s->scale);
  if (u < size) snprintf(buf + u, size - u, " }");
}

static int l_noise_set_tostring(lua_State *L) {
  const ds_noise_set *set = dsl_check_noise_set(L, 1, "noise set", NULL);
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  if (set->count == 0) {
    luaL_addstring(&b, "noise.none()");
  } else {
    luaL_addstring(&b, "noise.set {\n");
    for (size_t i = 0; i < set->count; i++) {
      char line[256];
      describe_source(&set->source[i], line, sizeof line);
      lua_pushfstring(L, "  %s = %s,\n", set->source[i].name, line);
      luaL_addvalue(&b);
    }
    luaL_addstring(&b, "}");
  }
  luaL_pushresult(&b);
  return 1;
}

static int l_noise_set_len(lua_State *L) {
  lua_pushinteger(L, (lua_Integer)dsl_check_noise_set(L, 1, "noise set", NULL)->count);
  return 1;
}

static int l_noise_set_index(lua_State *L) {
  const ds_noise_set *set = dsl_check_noise_set(L, 1, "noise set", NULL);
  const char *key = dsl_index_key(L, 2);
  if (!key) return 0;                                 /* nil */
  luaL_getmetafield(L, 1, "methods");                 /* methods */
  if (lua_getfield(L, -1, key) != LUA_TNIL) return 1; /* methods fn */
  lua_pop(L, 2);
  const ds_noise_source *s = ds_noise_find(set, key);
  if (!s) return 0;                                   /* nil: no such source */
  ds_noise_source *c = push_source(L, s->kind);
  *c = *s;
  return 1;
}

static int l_noise_source_index(lua_State *L) {
  ds_noise_source *s = check_source(L, 1, "noise source");
  const char *key = dsl_index_key(L, 2);
  if (!key) return 0;                                 /* nil */
  if (strcmp(key, "kind") == 0) lua_pushstring(L, kind_names[s->kind]);
  else if (strcmp(key, "sigma") == 0) lua_pushnumber(L, s->sigma);
  else if (strcmp(key, "fraction_of_full_scale") == 0) lua_pushnumber(L, s->fraction_of_full_scale);
  else if (strcmp(key, "intensity") == 0) lua_pushnumber(L, s->intensity);
  else if (strcmp(key, "length_scale") == 0) lua_pushnumber(L, s->length_scale_m);
  else if (strcmp(key, "amplitude") == 0) lua_pushnumber(L, s->amplitude);
  else if (strcmp(key, "blades") == 0) lua_pushnumber(L, s->blades);
  else if (strcmp(key, "rpm") == 0) lua_pushnumber(L, s->rpm);
  else if (strcmp(key, "frequency") == 0) lua_pushnumber(L, s->frequency_hz);
  else if (strcmp(key, "scale") == 0) lua_pushnumber(L, s->scale);
  else lua_pushnil(L);
  return 1;
}

static int l_noise_source_tostring(lua_State *L) {
  char buf[256];
  describe_source(check_source(L, 1, "noise source"), buf, sizeof buf);
  lua_pushstring(L, buf);
  return 1;
}


int dsl_open_noise(lua_State *L) {
  static const luaL_Reg set_methods[] = { { "scaled", l_noise_set_scaled }, { "with", l_noise_set_with }, { "sources", l_noise_set_sources }, { NULL, NULL } };
  static const luaL_Reg set_meta[] = {
    { "__index", l_noise_set_index }, { "__tostring", l_noise_set_tostring }, { "__len", l_noise_set_len }, { NULL, NULL }
  };
  dsl_new_class(L, DSL_NOISESET, set_methods, set_meta);
  static const luaL_Reg src_meta[] = { { "__index", l_noise_source_index }, { "__tostring", l_noise_source_tostring }, { NULL, NULL } };
  dsl_new_class(L, DSL_NOISE, NULL, src_meta);
  static const luaL_Reg funcs[] = {
    { "white", l_noise_white }, { "dryden", l_noise_dryden }, { "tone", l_noise_tone }, { "bias", l_noise_bias },
    { "drift", l_noise_drift }, { "set", l_noise_set }, { "none", l_noise_none }, { NULL, NULL },
  };
  dsl_push_module(L, "noise");                        /* noise */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);
  return 0;
}
