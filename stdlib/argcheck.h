/*
** argcheck.h — the one helper every binding uses to check its arguments and
** table fields, and to raise errors that name the script position, the
** function and the field:
**
**   study.lua:12: facility.tdt_fo: field 'frequency' must be positive (got -2 Hz)
**
** Field names may be dotted paths into nested tables ("release.theta").
** Values are SI; `unit` (may be NULL) only says how to show a bad value.
** Also here: the class helpers (methods and metamethods in tables,
** __gc = __close where something is freed, __tostring on every class) and
** status-to-error translation.
*/
#ifndef DSL_CHECK_H
#define DSL_CHECK_H

#include <lua.h>
#include <lauxlib.h>
#include "ds_status.h"
#include "units.h"

enum {
  DSL_OPTIONAL = 0,
  DSL_REQUIRED = 1 << 0,
  DSL_POSITIVE = 1 << 1,     /* > 0 */
  DSL_NONNEGATIVE = 1 << 2,  /* >= 0 */
  DSL_ALLOW_NAN = 1 << 3,    /* by default a NaN or infinity is an error */
};

/* Raises "where: fname: message". `where` is the innermost frame of the
** user's script (embedded stdlib frames are skipped). Never returns. */
int dsl_error(lua_State *L, const char *fname, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 3, 4), noreturn))
#endif
  ;

/* A warning, not an error ("study.lua:12: warning: facility.tdt_fo:
** reduced frequency ..."): written to stderr once per distinct text per
** Lua state, and kept for dynstab.warnings(). For what is probably a slip
** but could be meant (a 6 m model of 0.62 kg). */
void dsl_warning(lua_State *L, const char *fname, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 3, 4)))
#endif
  ;
/* Pushes the list of the warnings given so far, oldest first. */
void dsl_push_warnings(lua_State *L);

/* Translates a failed ds_status into a Lua error carrying err's message. */
int dsl_raise(lua_State *L, const char *fname, const ds_error *err)
#if defined(__GNUC__)
  __attribute__((noreturn))
#endif
  ;

/* Argument idx must be a table. */
void dsl_check_table(lua_State *L, int idx, const char *fname);

/* Every string key of the table at idx must appear in `known` (NULL-ended);
** an unknown key is an error suggesting the nearest known name. */
void dsl_check_known_fields(lua_State *L, int idx, const char *fname, const char *const known[]);

/* Pushes t[field] (following dots) and returns its Lua type. */
int dsl_push_field(lua_State *L, int idx, const char *field);
/* 1 when the field is present and not nil. */
int dsl_has_field(lua_State *L, int idx, const char *field);

double dsl_get_number(lua_State *L, int idx, const char *fname, const char *field,
                      double def, int flags, const char *unit);
double dsl_get_number_range(lua_State *L, int idx, const char *fname, const char *field,
                            double def, int flags, const char *unit, double lo, double hi);
lua_Integer dsl_get_integer(lua_State *L, int idx, const char *fname, const char *field,
                            lua_Integer def, int flags);
int dsl_get_boolean(lua_State *L, int idx, const char *fname, const char *field, int def);
/* The returned string is owned by the Lua state; copy it if it must outlive
** the table. */
const char *dsl_get_string(lua_State *L, int idx, const char *fname, const char *field,
                           const char *def, int flags);
/* Index into `options` (NULL-ended) of a string field. */
int dsl_get_option(lua_State *L, int idx, const char *fname, const char *field,
                   const char *const options[], int def);
/* Reads a numeric array field (a Lua sequence or a data-set channel) into a
** userdata buffer left on the stack (*n gets its length), made before the
** values are read: Lua frees it, so an error in a later check leaks nothing
** and the caller frees nothing (pop it when done). NULL, and nothing
** pushed, when absent and optional. (There is no malloc'ed variant: any
** error raised while such a buffer is held would leak it.) */
double *dsl_get_number_array_ud(lua_State *L, int idx, const char *fname, const char *field, size_t *n, int flags);

/* Positional argument checks with the same message style. */
double dsl_check_number_arg(lua_State *L, int arg, const char *fname, const char *what);
const char *dsl_check_string_arg(lua_State *L, int arg, const char *fname, const char *what);
/* A number with an integer value ("must be an integer (got 2.5)"). */
lua_Integer dsl_check_integer_arg(lua_State *L, int arg, const char *fname, const char *what);
/* Optional positional arguments: def when the argument is absent or nil. */
lua_Integer dsl_opt_integer_arg(lua_State *L, int arg, const char *fname, const char *what, lua_Integer def);
const char *dsl_opt_string_arg(lua_State *L, int arg, const char *fname, const char *what, const char *def);
/* The key of an __index metamethod when it is a string, else NULL: a
** non-string key reads nil, as in a table (obj[1] is not an error). */
const char *dsl_index_key(lua_State *L, int arg);
/* A file name argument: a string without NUL bytes (C would silently open
** the shorter name before the NUL). */
const char *dsl_check_path_arg(lua_State *L, int arg, const char *fname);
void *dsl_check_object(lua_State *L, int arg, const char *tname, const char *fname, const char *what);

/* Registers a class: metatable `tname` with __index = methods, the given
** metamethods, __name = tname, and __close = __gc when __gc is given.
** `meta` must hold __tostring (asserted); __gc only when the object owns
** something to free (plain-data userdata such as a body needs none). */
void dsl_new_class(lua_State *L, const char *tname, const luaL_Reg *methods, const luaL_Reg *meta);

/* Pushes the global module table `name` ("sid", or a dotted path like
** "sid.method"), creating it when absent, so that several bindings can add
** functions to one module regardless of the order they are opened in. */
void dsl_push_module(lua_State *L, const char *name);

/* dsl_format_value (units.h) formats a value in its unit for messages. */

#endif
