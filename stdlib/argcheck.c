/*
** argcheck.c — argument and field checking, error positions and class
** registration for every binding (argcheck.h).
*/
#include "argcheck.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "names.h"
#include "units.h"

/* Embedded stdlib chunks are named "=[dynstab] <module>"; errors should point
** at the user's script line that called into them, not into the stdlib. */
static int is_user_frame(const lua_Debug *ar) {
  if (ar->currentline <= 0) return 0;
  return strncmp(ar->source, "=[dynstab]", 10) != 0;
}

static void push_where(lua_State *L) {
  lua_Debug ar;
  for (int level = 1; lua_getstack(L, level, &ar); level++) {
    if (!lua_getinfo(L, "Sl", &ar)) break;
    if (is_user_frame(&ar)) {
      lua_pushfstring(L, "%s:%d: ", ar.short_src, ar.currentline);
      return;
    }
  }
  lua_pushliteral(L, "");
}

int dsl_error(lua_State *L, const char *fname, const char *fmt, ...) {
  char msg[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  push_where(L);                                   /* where */
  lua_pushfstring(L, "%s: %s", fname, msg);        /* where msg */
  lua_concat(L, 2);                                /* "where: fname: msg" */
  lua_error(L);
  abort(); /* not reached: lua_error does not return */
}

#define WARNINGS_REGISTRY "dynstab.warnings"

void dsl_warning(lua_State *L, const char *fname, const char *fmt, ...) {
  char msg[1024];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  luaL_getsubtable(L, LUA_REGISTRYINDEX, WARNINGS_REGISTRY);   /* w */
  /* once per message, whichever function says it: a campaign of 250 runs
  ** of one slip, or the run after it, says it once */
  lua_pushstring(L, msg);                          /* w msg */
  if (lua_rawget(L, -2) == LUA_TNIL) {             /* w seen */
    lua_pop(L, 1);                                 /* w */
    lua_pushstring(L, msg);                        /* w msg */
    lua_pushboolean(L, 1);                         /* w msg true */
    lua_rawset(L, -3);                             /* w */
    lua_pushfstring(L, "%s: %s", fname, msg);      /* w text */
    lua_rawseti(L, -2, (lua_Integer)lua_rawlen(L, -2) + 1);   /* w */
    push_where(L);                                 /* w where */
    fprintf(stderr, "%swarning: %s: %s\n", lua_tostring(L, -1), fname, msg);
    fflush(stderr);
    lua_pop(L, 1);                                 /* w */
  } else {
    lua_pop(L, 1);                                 /* w */
  }
  lua_pop(L, 1);                                   /* (empty) */
}

void dsl_push_warnings(lua_State *L) {
  luaL_getsubtable(L, LUA_REGISTRYINDEX, WARNINGS_REGISTRY);   /* w */
  lua_Integer n = (lua_Integer)lua_rawlen(L, -1);
  lua_createtable(L, (int)n, 0);                   /* w list */
  for (lua_Integer i = 1; i <= n; i++) {
    lua_rawgeti(L, -2, i);                         /* w list text */
    lua_rawseti(L, -2, i);                         /* w list */
  }
  lua_remove(L, -2);                               /* list */
}

int dsl_raise(lua_State *L, const char *fname, const ds_error *err) {
  dsl_error(L, fname, "%s", err && err->message[0] ? err->message : ds_status_string(err ? err->status : DS_EINVAL));
}

void dsl_check_table(lua_State *L, int idx, const char *fname) {
  if (lua_type(L, idx) != LUA_TTABLE)
    dsl_error(L, fname, "expected a table of fields as argument #%d (got %s)", idx, luaL_typename(L, idx));
}

void dsl_check_known_fields(lua_State *L, int idx, const char *fname, const char *const known[]) {
  idx = lua_absindex(L, idx);
  lua_pushnil(L);                                  /* nil */
  while (lua_next(L, idx)) {                       /* key value */
    if (lua_type(L, -2) == LUA_TSTRING) {
      const char *key = lua_tostring(L, -2);
      int found = 0;
      for (int i = 0; known[i] && !found; i++) found = strcmp(key, known[i]) == 0;
      const char *nearest = found ? NULL : ds_nearest_name(key, known, (size_t)-1);
      if (!found) {
        if (nearest) dsl_error(L, fname, "unknown field '%s' (did you mean '%s'?)", key, nearest);
        char list[512] = "";
        size_t used = 0;
        for (int i = 0; known[i] && used < sizeof list - 70; i++)
          used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", known[i]);
        dsl_error(L, fname, "unknown field '%s' (known fields: %s)", key, list);
      }
    }
    lua_pop(L, 1);                                 /* key */
  }
}

int dsl_push_field(lua_State *L, int idx, const char *field) {
  idx = lua_absindex(L, idx);
  lua_pushvalue(L, idx);                           /* t */
  const char *p = field;
  for (;;) {
    const char *dot = strchr(p, '.');
    size_t len = dot ? (size_t)(dot - p) : strlen(p);
    if (!lua_istable(L, -1) && !luaL_getmetafield(L, -1, "__index")) {
      lua_pop(L, 1);
      lua_pushnil(L);                              /* nil */
      return LUA_TNIL;
    } else if (!lua_istable(L, -1)) {
      lua_pop(L, 1);                               /* t (drop __index) */
    }
    lua_pushlstring(L, p, len);                    /* t key */
    lua_gettable(L, -2);                           /* t value */
    lua_remove(L, -2);                             /* value */
    if (!dot) break;
    p = dot + 1;
  }
  return lua_type(L, -1);
}

int dsl_has_field(lua_State *L, int idx, const char *field) {
  int t = dsl_push_field(L, idx, field);
  lua_pop(L, 1);
  return t != LUA_TNIL;
}

static void missing(lua_State *L, const char *fname, const char *field, const char *what) {
  dsl_error(L, fname, "field '%s' is required (%s)", field, what);
}

double dsl_get_number_range(lua_State *L, int idx, const char *fname, const char *field,
                            double def, int flags, const char *unit, double lo, double hi) {
  char got[64], a[64], b[64];
  int t = dsl_push_field(L, idx, field);           /* value */
  if (t == LUA_TNIL) {
    lua_pop(L, 1);
    if (flags & DSL_REQUIRED) missing(L, fname, field, "a number");
    return def;
  }
  int isnum = 0;
  double v = lua_tonumberx(L, -1, &isnum);
  if (!isnum || t != LUA_TNUMBER) {
    const char *tn = luaL_typename(L, -1);
    dsl_error(L, fname, "field '%s' must be a number (got %s)", field, tn);
  }
  lua_pop(L, 1);
  if (!(flags & DSL_ALLOW_NAN) && !isfinite(v))
    dsl_error(L, fname, "field '%s' must be finite (got %s)", field, dsl_format_value(got, sizeof got, v, unit));
  if ((flags & DSL_POSITIVE) && !(v > 0))
    dsl_error(L, fname, "field '%s' must be positive (got %s)", field, dsl_format_value(got, sizeof got, v, unit));
  if ((flags & DSL_NONNEGATIVE) && !(v >= 0))
    dsl_error(L, fname, "field '%s' must not be negative (got %s)", field, dsl_format_value(got, sizeof got, v, unit));
  if (v < lo || v > hi)
    dsl_error(L, fname, "field '%s' must be between %s and %s (got %s)", field,
              dsl_format_value(a, sizeof a, lo, unit), dsl_format_value(b, sizeof b, hi, unit),
              dsl_format_value(got, sizeof got, v, unit));
  return v;
}

double dsl_get_number(lua_State *L, int idx, const char *fname, const char *field,
                      double def, int flags, const char *unit) {
  return dsl_get_number_range(L, idx, fname, field, def, flags, unit, -HUGE_VAL, HUGE_VAL);
}

lua_Integer dsl_get_integer(lua_State *L, int idx, const char *fname, const char *field,
                            lua_Integer def, int flags) {
  int t = dsl_push_field(L, idx, field);           /* value */
  if (t == LUA_TNIL) {
    lua_pop(L, 1);
    if (flags & DSL_REQUIRED) missing(L, fname, field, "an integer");
    return def;
  }
  int isint = 0;
  lua_Integer v = lua_tointegerx(L, -1, &isint);
  if (!isint || t != LUA_TNUMBER) {
    if (t == LUA_TNUMBER)
      dsl_error(L, fname, "field '%s' must be an integer (got %.6g)", field, lua_tonumber(L, -1));
    dsl_error(L, fname, "field '%s' must be an integer (got %s)", field, luaL_typename(L, -1));
  }
  lua_pop(L, 1);
  if ((flags & DSL_POSITIVE) && v <= 0)
    dsl_error(L, fname, "field '%s' must be positive (got %lld)", field, (long long)v);
  if ((flags & DSL_NONNEGATIVE) && v < 0)
    dsl_error(L, fname, "field '%s' must not be negative (got %lld)", field, (long long)v);
  return v;
}

int dsl_get_boolean(lua_State *L, int idx, const char *fname, const char *field, int def) {
  int t = dsl_push_field(L, idx, field);
  if (t == LUA_TNIL) {
    lua_pop(L, 1);
    return def;
  }
  if (t != LUA_TBOOLEAN) dsl_error(L, fname, "field '%s' must be true or false (got %s)", field, luaL_typename(L, -1));
  int v = lua_toboolean(L, -1);
  lua_pop(L, 1);
  return v;
}

const char *dsl_get_string(lua_State *L, int idx, const char *fname, const char *field,
                           const char *def, int flags) {
  idx = lua_absindex(L, idx);
  int t = dsl_push_field(L, idx, field);
  if (t == LUA_TNIL) {
    lua_pop(L, 1);
    if (flags & DSL_REQUIRED) missing(L, fname, field, "a string");
    return def;
  }
  if (t != LUA_TSTRING) dsl_error(L, fname, "field '%s' must be a string (got %s)", field, luaL_typename(L, -1));
  /* The string stays alive while the table holds it; keep a reference in the
  ** registry-free way Lua allows: leave nothing on the stack and rely on the
  ** table (the caller's argument) to anchor it. */
  const char *s = lua_tostring(L, -1);
  lua_pop(L, 1);
  return s;
}

int dsl_get_option(lua_State *L, int idx, const char *fname, const char *field,
                   const char *const options[], int def) {
  const char *s = dsl_get_string(L, idx, fname, field, NULL, def < 0 ? DSL_REQUIRED : 0);
  if (!s) return def;
  for (int i = 0; options[i]; i++)
    if (strcmp(s, options[i]) == 0) return i;
  char list[256] = "";
  size_t used = 0;
  for (int i = 0; options[i] && used < sizeof list - 40; i++)
    used += (size_t)snprintf(list + used, sizeof list - used, "%s'%s'", i ? ", " : "", options[i]);
  dsl_error(L, fname, "field '%s' must be one of %s (got '%s')", field, list, s);
}

double *dsl_get_number_array_ud(lua_State *L, int idx, const char *fname, const char *field, size_t *n,
                                int flags) {
  int t = dsl_push_field(L, idx, field);           /* array */
  *n = 0;
  if (t == LUA_TNIL) {
    lua_pop(L, 1);                                 /* (empty) */
    if (flags & DSL_REQUIRED) missing(L, fname, field, "an array of numbers");
    return NULL;
  }
  if (t != LUA_TTABLE && t != LUA_TUSERDATA)
    dsl_error(L, fname, "field '%s' must be an array of numbers (got %s)", field, luaL_typename(L, -1));
  lua_Integer len = luaL_len(L, -1);
  double *v = lua_newuserdatauv(L, (size_t)(len > 0 ? len : 1) * sizeof *v, 0);   /* array buf */
  for (lua_Integer i = 1; i <= len; i++) {
    lua_geti(L, -2, i);                            /* array buf value */
    int isnum = 0;
    v[i - 1] = lua_tonumberx(L, -1, &isnum);
    if (!isnum || lua_type(L, -1) != LUA_TNUMBER)
      dsl_error(L, fname, "field '%s' element %lld must be a number (got %s)", field, (long long)i, luaL_typename(L, -1));
    if (!(flags & DSL_ALLOW_NAN) && !isfinite(v[i - 1]))
      dsl_error(L, fname, "field '%s' element %lld must be finite (got %g)", field, (long long)i, v[i - 1]);
    lua_pop(L, 1);                                 /* array buf */
  }
  lua_remove(L, -2);                               /* buf */
  *n = (size_t)len;
  return v;
}

double dsl_check_number_arg(lua_State *L, int arg, const char *fname, const char *what) {
  int isnum = 0;
  double v = lua_tonumberx(L, arg, &isnum);
  if (!isnum || lua_type(L, arg) != LUA_TNUMBER)
    dsl_error(L, fname, "argument #%d (%s) must be a number (got %s)", arg, what, luaL_typename(L, arg));
  return v;
}

const char *dsl_check_string_arg(lua_State *L, int arg, const char *fname, const char *what) {
  if (lua_type(L, arg) != LUA_TSTRING)
    dsl_error(L, fname, "argument #%d (%s) must be a string (got %s)", arg, what, luaL_typename(L, arg));
  return lua_tostring(L, arg);
}

lua_Integer dsl_check_integer_arg(lua_State *L, int arg, const char *fname, const char *what) {
  if (lua_type(L, arg) != LUA_TNUMBER)
    dsl_error(L, fname, "argument #%d (%s) must be an integer (got %s)", arg, what, luaL_typename(L, arg));
  int isint = 0;
  lua_Integer v = lua_tointegerx(L, arg, &isint);
  if (!isint) {
    char num[64];
    dsl_format_value(num, sizeof num, lua_tonumber(L, arg), NULL);
    dsl_error(L, fname, "argument #%d (%s) must be an integer (got %s)", arg, what, num);
  }
  return v;
}

lua_Integer dsl_opt_integer_arg(lua_State *L, int arg, const char *fname, const char *what, lua_Integer def) {
  return lua_isnoneornil(L, arg) ? def : dsl_check_integer_arg(L, arg, fname, what);
}

const char *dsl_opt_string_arg(lua_State *L, int arg, const char *fname, const char *what, const char *def) {
  return lua_isnoneornil(L, arg) ? def : dsl_check_string_arg(L, arg, fname, what);
}

const char *dsl_index_key(lua_State *L, int arg) {
  return lua_type(L, arg) == LUA_TSTRING ? lua_tostring(L, arg) : NULL;
}

const char *dsl_check_path_arg(lua_State *L, int arg, const char *fname) {
  if (lua_type(L, arg) != LUA_TSTRING)
    dsl_error(L, fname, "argument #%d (file name) must be a string (got %s)", arg, luaL_typename(L, arg));
  size_t len;
  const char *s = lua_tolstring(L, arg, &len);
  if (strlen(s) != len)
    dsl_error(L, fname, "argument #%d (file name) contains a NUL byte after '%s': a file name cannot hold one", arg, s);
  if (len == 0) dsl_error(L, fname, "argument #%d (file name) is empty", arg);
  return s;
}

void *dsl_check_object(lua_State *L, int arg, const char *tname, const char *fname, const char *what) {
  void *p = luaL_testudata(L, arg, tname);
  if (!p) {
    const char *got = luaL_typename(L, arg);
    if (luaL_getmetafield(L, arg, "__name") == LUA_TSTRING) got = lua_tostring(L, -1);
    dsl_error(L, fname, "argument #%d must be %s (got %s)", arg, what, got);
  }
  return p;
}

void dsl_new_class(lua_State *L, const char *tname, const luaL_Reg *methods, const luaL_Reg *meta) {
  /* every class prints itself (docs/contributing.md, "Conventions") */
  int has_tostring = 0;
  for (const luaL_Reg *r = meta; r && r->name; r++) has_tostring |= strcmp(r->name, "__tostring") == 0;
  assert(has_tostring && "a class without __tostring");
  (void)has_tostring;
  luaL_newmetatable(L, tname);                     /* mt */
  if (meta) luaL_setfuncs(L, meta, 0);
  if (methods) {
    lua_newtable(L);                               /* mt methods */
    luaL_setfuncs(L, methods, 0);
    if (lua_getfield(L, -2, "__index") == LUA_TNIL) {  /* mt methods idx */
      lua_pop(L, 1);                               /* mt methods */
      lua_setfield(L, -2, "__index");              /* mt */
    } else {
      /* A custom __index (e.g. channels by name) finds methods through
      ** the metatable's "methods" field. */
      lua_pop(L, 1);                               /* mt methods */
      lua_setfield(L, -2, "methods");              /* mt */
    }
  }
  if (lua_getfield(L, -1, "__gc") != LUA_TNIL) {   /* mt gc */
    lua_setfield(L, -2, "__close");                /* mt */
  } else {
    lua_pop(L, 1);                                 /* mt */
  }
  lua_pop(L, 1);                                   /* (empty) */
}

void dsl_push_module(lua_State *L, const char *name) {
  lua_pushglobaltable(L);                          /* _G */
  const char *p = name;
  for (;;) {
    const char *dot = strchr(p, '.');
    size_t len = dot ? (size_t)(dot - p) : strlen(p);
    lua_pushlstring(L, p, len);                    /* parent key */
    if (lua_rawget(L, -2) != LUA_TTABLE) {         /* parent value */
      lua_pop(L, 1);                               /* parent */
      lua_newtable(L);                             /* parent t */
      lua_pushlstring(L, p, len);                  /* parent t key */
      lua_pushvalue(L, -2);                        /* parent t key t */
      lua_rawset(L, -4);                           /* parent t */
    }
    lua_remove(L, -2);                             /* t */
    if (!dot) break;
    p = dot + 1;
  }
}
