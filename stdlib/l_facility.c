/*
** l_facility.c — the generic facility object (l_facility.h): whatever the
** technique, f:run{ body, aero, seed, run_index } runs one test into a data
** set, f.<field> reads a field (SI), f:with{ field = value, noise = set }
** returns a modified copy, f:fields() lists the addressable fields, and
** printing shows every field with its unit. Techniques only declare their
** fields and call dsl_facility_construct, which makes the object before
** the spec it owns.
*/
#include "l_facility.h"

#include <assert.h>
#include <lauxlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "l_data.h"
#include "l_model.h"
#include "l_noise.h"
#include "units.h"

typedef struct l_facility {
  ds_facility *f;
} l_facility;

/* ------------------------------------------------ declared construction */

/* Refuses keys of the (nested) table at idx that no declared field, extra
** field or "noise" names; `prefix` is the dotted path to that table. */
static void check_declared_keys(lua_State *L, int idx, const ds_facility_ops *ops, const char *fname,
                                const char *prefix, const char *const *extra_fields) {
  const char *known[160];
  char storage[160][64];
  size_t nk = 0, plen = strlen(prefix);
  for (size_t i = 0; i < ops->ndecl && nk < 150; i++) {
    const char *n = ops->decl[i].name;
    if (strncmp(n, prefix, plen) != 0) continue;
    const char *rest = n + plen;
    size_t len = strcspn(rest, ".");
    if (len == 0 || len >= sizeof storage[0]) continue;
    int dup = 0;
    for (size_t k = 0; k < nk; k++) dup |= strlen(known[k]) == len && strncmp(known[k], rest, len) == 0;
    if (dup) continue;
    memcpy(storage[nk], rest, len);
    storage[nk][len] = '\0';
    known[nk] = storage[nk];
    nk++;
  }
  if (!plen) {
    known[nk++] = "noise";
    for (const char *const *e = extra_fields; e && *e && nk < 158; e++) known[nk++] = *e;
  }
  known[nk] = NULL;
  char where[160];
  if (plen)
    snprintf(where, sizeof where, "%s: %.*s", fname, (int)(plen - 1), prefix);
  else
    snprintf(where, sizeof where, "%s", fname);
  dsl_check_known_fields(L, idx, where, known);
  /* Recurse into nested tables that are groups of declared fields. */
  idx = lua_absindex(L, idx);
  lua_pushnil(L);                                     /* key */
  while (lua_next(L, idx)) {                          /* key value */
    if (lua_type(L, -2) == LUA_TSTRING && lua_type(L, -1) == LUA_TTABLE) {
      char sub[128];
      snprintf(sub, sizeof sub, "%s%s.", prefix, lua_tostring(L, -2));
      int group = 0;
      for (size_t i = 0; i < ops->ndecl; i++) group |= strncmp(ops->decl[i].name, sub, strlen(sub)) == 0;
      if (group) check_declared_keys(L, -1, ops, fname, sub, NULL);
    }
    lua_pop(L, 1);                                    /* key */
  }
}

/* Reads one declared field from the table at idx into f (absent: kept). */
static void read_declared(lua_State *L, int idx, ds_facility *f, const ds_field *d, const char *fname) {
  int t = dsl_push_field(L, idx, d->name);           /* value */
  lua_pop(L, 1);
  if (t == LUA_TNIL) return;
  double v;
  switch (d->type) {
  case DS_FIELD_OPTION:
    v = dsl_get_option(L, idx, fname, d->name, d->options, 0);
    break;
  case DS_FIELD_BOOLEAN:
    v = dsl_get_boolean(L, idx, fname, d->name, 0);
    break;
  default:
    v = dsl_get_number(L, idx, fname, d->name, 0, (d->flags & DS_FIELD_AUTO) ? DSL_ALLOW_NAN : 0, d->unit);
    break;
  }
  ds_error err;
  ds_error_clear(&err);
  if (ds_field_check(d, v, &err) != DS_OK) dsl_raise(L, fname, &err);
  if (d->type == DS_FIELD_NUMBER || d->type == DS_FIELD_INTEGER)
    *(double *)((char *)f + d->offset) = v;
  else
    *(int *)((char *)f + d->offset) = (int)v;
}

ds_facility *dsl_facility_construct(lua_State *L, const ds_facility_ops *ops, const char *fname,
                                    const char *const *extra_fields,
                                    void (*extra)(lua_State *L, ds_facility *f, const char *fname)) {
  if (lua_isnoneornil(L, 1)) lua_newtable(L), lua_replace(L, 1);
  dsl_check_table(L, 1, fname);
  check_declared_keys(L, 1, ops, fname, "", extra_fields);
  /* The userdata exists before the spec does, so an error below frees the
  ** spec through __gc. */
  l_facility *u = lua_newuserdatauv(L, sizeof *u, 0);   /* fac */
  u->f = NULL;
  luaL_setmetatable(L, DSL_FACILITY);
  u->f = ds_facility_new(ops);
  if (!u->f) dsl_error(L, fname, "out of memory");
  for (size_t i = 0; i < ops->ndecl; i++) read_declared(L, 1, u->f, &ops->decl[i], fname);
  if (dsl_push_field(L, 1, "noise") != LUA_TNIL)    /* fac noise */
    u->f->noise = *dsl_check_noise_set(L, -1, fname, "field 'noise' (a noise set)");
  lua_pop(L, 1);                                      /* fac */
  if (extra) extra(L, u->f, fname);
  ds_error err;
  ds_error_clear(&err);
  if (ds_facility_check(u->f, &err) != DS_OK) dsl_raise(L, fname, &err);
  return u->f;
}

static l_facility *check_ud(lua_State *L, int idx, const char *fname) {
  l_facility *u = dsl_check_object(L, idx, DSL_FACILITY, fname, "a facility (facility.tdt_fo{...}, ...)");
  if (!u->f) dsl_error(L, fname, "the facility has been closed");
  return u;
}

const ds_facility *dsl_check_facility(lua_State *L, int idx, const char *fname, const char *what) {
  l_facility *u = dsl_check_object(L, idx, DSL_FACILITY, fname, what ? what : "a facility");
  if (!u->f) dsl_error(L, fname, "the facility has been closed");
  return u->f;
}

static int l_facility_gc(lua_State *L) {
  l_facility *u = luaL_checkudata(L, 1, DSL_FACILITY);
  ds_facility_destroy(u->f);
  u->f = NULL;
  return 0;
}

typedef struct warn_ctx {
  lua_State *L;
  const char *fname;
} warn_ctx;

static void warn_note(void *ctx, const char *message) {
  warn_ctx *w = ctx;
  dsl_warning(w->L, w->fname, "%s", message);
}

void dsl_facility_warn(lua_State *L, const ds_facility *f, const ds_body *b, const char *fname) {
  warn_ctx w = { L, fname };
  if (f->ops->plausibility && b) f->ops->plausibility(f, b, warn_note, &w);
}

void dsl_body_warn(lua_State *L, const ds_body *b, const char *fname) {
  warn_ctx w = { L, fname };
  ds_note_body(b, warn_note, &w);
}

/* f:run{ body = capsule, aero = truth, seed = 1, run_index = 0 } */
static int l_facility_run(lua_State *L) {
  const char *fname = "facility:run";
  l_facility *u = check_ud(L, 1, fname);
  static const char *const known[] = { "body", "aero", "seed", "run_index", NULL };
  dsl_check_table(L, 2, fname);
  dsl_check_known_fields(L, 2, fname, known);
  if (dsl_push_field(L, 2, "body") == LUA_TNIL) dsl_error(L, fname, "field 'body' is required (a model.body{...})");
  const ds_body *b = dsl_check_body(L, -1, fname, "field 'body'");   /* body */
  if (dsl_push_field(L, 2, "aero") == LUA_TNIL) dsl_error(L, fname, "field 'aero' is required (the truth, aero.linear{...})");
  const ds_aero *a = dsl_check_aero(L, -1, fname, "field 'aero'");   /* body aero */
  lua_Integer seed = dsl_get_integer(L, 2, fname, "seed", 1, DSL_NONNEGATIVE);
  lua_Integer idx = dsl_get_integer(L, 2, fname, "run_index", 0, DSL_NONNEGATIVE);
  ds_run_request rq = { b, a, (uint64_t)seed, (uint64_t)idx };
  char name[64];
  snprintf(name, sizeof name, "facility.%s:run", u->f->ops->name);
  dsl_facility_warn(L, u->f, b, name);
  ds_dataset **ds = dsl_new_dataset(L);               /* body aero ds (empty until run) */
  ds_error err;
  ds_error_clear(&err);
  ds_status st = ds_facility_run(u->f, &rq, ds, &err);
  if (st != DS_OK) dsl_raise(L, name, &err);
  dsl_dataset_account(L, *ds);
  return 1;
}

static int l_facility_fields(lua_State *L) {
  l_facility *u = check_ud(L, 1, "facility:fields");
  lua_newtable(L);                                    /* names */
  int i = 0;
  const ds_facility_ops *ops = u->f->ops;
  for (size_t k = 0; k < ops->ndecl; k++) {
    lua_pushstring(L, ops->decl[k].name);               /* names name */
    lua_rawseti(L, -2, ++i);                            /* names */
  }
  return 1;
}

/* Applies every key of the table at idx to f: numeric fields by name
** (dotted names address nested ones: "balance.full_scale.MY" is given as
** ["balance.full_scale.MY"] or as a nested table), noise = a noise set. */
static void apply_fields(lua_State *L, ds_facility *f, int idx, const char *fname, const char *prefix) {
  idx = lua_absindex(L, idx);
  lua_pushnil(L);                                     /* nil */
  while (lua_next(L, idx)) {                          /* key value */
    if (lua_type(L, -2) != LUA_TSTRING) dsl_error(L, fname, "fields are named (got a %s key)", luaL_typename(L, -2));
    char name[128];
    snprintf(name, sizeof name, "%s%s", prefix, lua_tostring(L, -2));
    if (!prefix[0] && strcmp(name, "noise") == 0) {
      f->noise = *dsl_check_noise_set(L, -1, fname, "field 'noise' (a noise set)");
    } else if (lua_type(L, -1) == LUA_TTABLE) {
      char sub[136];
      snprintf(sub, sizeof sub, "%s.", name);
      apply_fields(L, f, -1, fname, sub);
    } else {
      const ds_field *d = ds_facility_find_field(f->ops, name);
      double v;
      ds_error err;
      ds_error_clear(&err);
      /* an unknown name is refused (with a suggestion) before its value is looked at */
      if (!d && strncmp(name, "noise.", 6) != 0 && ds_facility_get(f, name, &v, &err) != DS_OK) dsl_raise(L, fname, &err);
      if (d && d->type == DS_FIELD_OPTION && lua_type(L, -1) == LUA_TSTRING) {
        const char *o = lua_tostring(L, -1);
        int k = 0;
        while (d->options[k] && strcmp(d->options[k], o) != 0) k++;
        if (!d->options[k]) {
          char list[256] = "";
          size_t used = 0;
          for (int j = 0; d->options[j] && used < sizeof list - 40; j++)
            used += (size_t)snprintf(list + used, sizeof list - used, "%s'%s'", j ? ", " : "", d->options[j]);
          dsl_error(L, fname, "field '%s' must be one of %s (got '%s')", name, list, o);
        }
        v = k;
      } else if (d && d->type == DS_FIELD_BOOLEAN && lua_isboolean(L, -1)) {
        v = lua_toboolean(L, -1);
      } else {
        int isnum = 0;
        v = lua_tonumberx(L, -1, &isnum);
        if (!isnum) dsl_error(L, fname, "field '%s' must be a number (got %s)", name, luaL_typename(L, -1));
      }
      if (ds_facility_set(f, name, v, 0, &err) != DS_OK) dsl_raise(L, fname, &err);
    }
    lua_pop(L, 1);                                    /* key */
  }
}

/* f:with{ frequency = 3*Hz, noise = noise.none() }: a modified copy. */
static int l_facility_with(lua_State *L) {
  const char *fname = "facility:with";
  l_facility *u = check_ud(L, 1, fname);
  dsl_check_table(L, 2, fname);
  l_facility *c = lua_newuserdatauv(L, sizeof *c, 0);   /* copy */
  c->f = NULL;
  luaL_setmetatable(L, DSL_FACILITY);
  c->f = ds_facility_clone(u->f);
  if (!c->f) dsl_error(L, fname, "out of memory copying the facility");
  apply_fields(L, c->f, 2, fname, "");
  return 1;
}

static int l_facility_index(lua_State *L) {
  l_facility *u = check_ud(L, 1, "facility");
  const char *key = dsl_index_key(L, 2);
  if (!key) return 0;                                 /* nil */
  luaL_getmetafield(L, 1, "methods");                 /* methods */
  if (lua_getfield(L, -1, key) != LUA_TNIL) return 1; /* methods fn */
  lua_pop(L, 2);
  if (strcmp(key, "name") == 0) {
    lua_pushstring(L, u->f->ops->name);
    return 1;
  }
  if (strcmp(key, "noise") == 0) {
    dsl_push_noise_set(L, &u->f->noise);
    return 1;
  }
  const ds_field *d = ds_facility_find_field(u->f->ops, key);
  if (d && d->type == DS_FIELD_OPTION) {
    lua_pushstring(L, ds_field_option_name(u->f, d));
    return 1;
  }
  if (d && d->type == DS_FIELD_BOOLEAN) {
    lua_pushboolean(L, ds_field_value(u->f, d) != 0);
    return 1;
  }
  double v;
  ds_error err;
  ds_error_clear(&err);
  ds_status st = ds_facility_get(u->f, key, &v, &err);
  if (st == DS_ENOTFOUND && strncmp(key, "noise.", 6) != 0) return 0;   /* nil */
  if (st != DS_OK) dsl_raise(L, "facility", &err);
  lua_pushnumber(L, v);
  return 1;
}

/* __complete: the names f.<name> reads, for the REPL's completion
** (interp/repl_complete.c): name, noise and the undotted declared fields
** (a dotted one, balance.station, is read as f["balance.station"]). */
static int l_facility_complete(lua_State *L) {
  l_facility *u = check_ud(L, 1, "facility");
  const ds_facility_ops *ops = u->f->ops;
  lua_newtable(L);                                    /* f names */
  lua_pushstring(L, "name");                          /* f names "name" */
  lua_rawseti(L, -2, 1);                              /* f names */
  lua_pushstring(L, "noise");                         /* f names "noise" */
  lua_rawseti(L, -2, 2);                              /* f names */
  for (size_t i = 0; i < ops->ndecl; i++) {
    if (strchr(ops->decl[i].name, '.')) continue;
    lua_pushstring(L, ops->decl[i].name);             /* f names field */
    lua_rawseti(L, -2, (lua_Integer)luaL_len(L, -2) + 1); /* f names */
  }
  return 1;
}

static int l_facility_tostring(lua_State *L) {
  l_facility *u = check_ud(L, 1, "facility");
  const ds_facility_ops *ops = u->f->ops;
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  lua_pushfstring(L, "facility.%s {\n", ops->name);
  luaL_addvalue(&b);
  for (size_t i = 0; i < ops->ndecl; i++) {
    const ds_field *d = &ops->decl[i];
    double v = ds_field_value(u->f, d);
    char val[64];
    if (d->type == DS_FIELD_OPTION)
      snprintf(val, sizeof val, "\"%s\"", ds_field_option_name(u->f, d));
    else if (d->type == DS_FIELD_BOOLEAN)
      snprintf(val, sizeof val, "%s", v != 0 ? "true" : "false");
    else if (isnan(v))
      snprintf(val, sizeof val, "auto");
    else
      dsl_format_value(val, sizeof val, v, d->unit);
    lua_pushfstring(L, "  %s = %s\n", d->name, val);
    luaL_addvalue(&b);
  }
  lua_pushfstring(L, "  noise: %d source(s)", (int)u->f->noise.count);
  luaL_addvalue(&b);
  for (size_t i = 0; i < u->f->noise.count; i++) {
    lua_pushfstring(L, "%s %s", i ? "," : "", u->f->noise.source[i].name);
    luaL_addvalue(&b);
  }
  luaL_addstring(&b, "\n}");
  luaL_pushresult(&b);
  return 1;
}

/* ------------------------------------------- the declarations, for help */

#define FACILITY_REGISTRY "dynstab.facility.registry"

void dsl_register_facility(lua_State *L, const ds_facility_ops *ops) {
  assert(ops && ops->decl && ops->name);
  luaL_getsubtable(L, LUA_REGISTRYINDEX, FACILITY_REGISTRY);   /* reg */
  lua_pushlightuserdata(L, (void *)ops);              /* reg ops */
  lua_setfield(L, -2, ops->name);                     /* reg */
  lua_pop(L, 1);
}

/* The ops named by argument idx: a technique's name ("tdt_fo",
** "facility.tdt_fo"), a facility object, or its constructor function. */
static const ds_facility_ops *check_ops(lua_State *L, int idx, const char *fname) {
  if (lua_type(L, idx) == LUA_TUSERDATA) return check_ud(L, idx, fname)->f->ops;
  luaL_getsubtable(L, LUA_REGISTRYINDEX, FACILITY_REGISTRY);   /* reg */
  const char *name = NULL;
  if (lua_type(L, idx) == LUA_TSTRING) {
    name = lua_tostring(L, idx);
    if (strncmp(name, "facility.", 9) == 0) name += 9;
  } else if (lua_type(L, idx) == LUA_TFUNCTION) {
    dsl_push_module(L, "facility");                   /* reg facility */
    lua_pushnil(L);                                   /* reg facility key */
    while (lua_next(L, -2)) {                         /* reg facility key value */
      if (lua_type(L, -2) == LUA_TSTRING && lua_rawequal(L, -1, idx)) name = lua_tostring(L, -2);
      lua_pop(L, 1);                                  /* reg facility key */
      if (name) {
        lua_pop(L, 1);                                /* reg facility */
        break;
      }
    }
    lua_pop(L, 1);                                    /* reg */
  }
  if (!name) {
    lua_pop(L, 1);
    dsl_error(L, fname, "argument #%d must name a facility (\"tdt_fo\", facility.tdt_fo or a facility object; got %s)", idx,
              luaL_typename(L, idx));
  }
  lua_getfield(L, -1, name);                          /* reg ops */
  const ds_facility_ops *ops = lua_touserdata(L, -1);
  lua_pop(L, 2);
  if (!ops) dsl_error(L, fname, "no facility '%s' is declared (facility.list() names them)", name);
  return ops;
}

static int compare_names(const void *a, const void *b) { return strcmp(*(const char *const *)a, *(const char *const *)b); }

/* facility.list(): the names of the declared techniques, sorted. */
static int l_facility_list(lua_State *L) {
  luaL_getsubtable(L, LUA_REGISTRYINDEX, FACILITY_REGISTRY);   /* reg */
  const char *names[64];   /* the strings are the registry's keys, alive while reg is on the stack */
  size_t n = 0;
  lua_pushnil(L);                                     /* reg key */
  while (lua_next(L, -2)) {                           /* reg key value */
    if (n < 64) names[n++] = lua_tostring(L, -2);
    lua_pop(L, 1);                                    /* reg key */
  }
  qsort(names, n, sizeof names[0], compare_names);
  lua_createtable(L, (int)n, 0);                      /* reg list */
  for (size_t i = 0; i < n; i++) lua_pushstring(L, names[i]), lua_rawseti(L, -2, (lua_Integer)i + 1);
  return 1;
}

static const char *type_name(ds_field_type t) {
  switch (t) {
  case DS_FIELD_NUMBER: return "number";
  case DS_FIELD_INTEGER: return "integer";
  case DS_FIELD_OPTION: return "option";
  case DS_FIELD_BOOLEAN: return "boolean";
  }
  return "?";
}

/* facility.declaration(x): one record per field, in declaration order:
** { name, type, unit, default (SI; nil when auto), auto, min, max, range,
** vary, options, doc }. */
static int l_facility_declaration(lua_State *L) {
  const ds_facility_ops *ops = check_ops(L, 1, "facility.declaration");
  lua_createtable(L, (int)ops->ndecl, 0);             /* decl */
  for (size_t i = 0; i < ops->ndecl; i++) {
    const ds_field *d = &ops->decl[i];
    char buf[160];
    lua_createtable(L, 0, 11);                        /* decl rec */
    lua_pushstring(L, d->name), lua_setfield(L, -2, "name");
    lua_pushstring(L, type_name(d->type)), lua_setfield(L, -2, "type");
    lua_pushstring(L, d->unit ? d->unit : ""), lua_setfield(L, -2, "unit");
    if (d->type == DS_FIELD_OPTION)
      lua_pushstring(L, d->options[(size_t)d->default_value]);
    else if (d->type == DS_FIELD_BOOLEAN)
      lua_pushboolean(L, d->default_value != 0);
    else if (isnan(d->default_value))
      lua_pushnil(L);
    else
      lua_pushnumber(L, d->default_value);
    lua_setfield(L, -2, "default");                   /* decl rec */
    lua_pushboolean(L, (d->flags & DS_FIELD_AUTO) != 0), lua_setfield(L, -2, "auto");
    if (d->flags & (DS_FIELD_GE_MIN | DS_FIELD_GT_MIN)) lua_pushnumber(L, d->min), lua_setfield(L, -2, "min");
    if (d->flags & (DS_FIELD_LE_MAX | DS_FIELD_LT_MAX)) lua_pushnumber(L, d->max), lua_setfield(L, -2, "max");
    lua_pushstring(L, ds_field_range_text(d, buf, sizeof buf)), lua_setfield(L, -2, "range");
    lua_pushboolean(L, (d->flags & DS_FIELD_VARY) != 0), lua_setfield(L, -2, "vary");
    if (d->options) {
      lua_newtable(L);                                /* decl rec opts */
      for (int k = 0; d->options[k]; k++) lua_pushstring(L, d->options[k]), lua_rawseti(L, -2, k + 1);
      lua_setfield(L, -2, "options");                 /* decl rec */
    }
    lua_pushstring(L, d->doc ? d->doc : ""), lua_setfield(L, -2, "doc");
    lua_rawseti(L, -2, (lua_Integer)i + 1);           /* decl */
  }
  return 1;
}

/* Appends s to b with Markdown table cells' '|' escaped. */
static void add_cell(luaL_Buffer *b, const char *s) {
  for (; *s; s++) {
    if (*s == '|') luaL_addchar(b, '\\');
    luaL_addchar(b, *s);
  }
}

/* facility.field_table(x): the Markdown field table of docs/reference,
** generated from the declaration (help() shows it, a test compares the
** docs with it, tools/facility_docs.lua writes it). */
static int l_facility_field_table(lua_State *L) {
  const ds_facility_ops *ops = check_ops(L, 1, "facility.field_table");
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  luaL_addstring(&b, "| field | unit | default | valid | vary | meaning |\n|---|---|---|---|---|---|\n");
  for (size_t i = 0; i < ops->ndecl; i++) {
    const ds_field *d = &ops->decl[i];
    char def[64], range[160];
    luaL_addstring(&b, "| `");
    add_cell(&b, d->name);
    luaL_addstring(&b, "` | ");
    add_cell(&b, d->unit && *d->unit ? d->unit : "–");
    luaL_addstring(&b, " | ");
    add_cell(&b, ds_field_default_text(d, def, sizeof def));
    luaL_addstring(&b, " | ");
    add_cell(&b, ds_field_range_text(d, range, sizeof range));
    luaL_addstring(&b, (d->flags & DS_FIELD_VARY) ? " | yes | " : " | no | ");
    add_cell(&b, d->doc ? d->doc : "");
    luaL_addstring(&b, " |\n");
  }
  luaL_addstring(&b, "| `noise` | | `facility.");
  luaL_addstring(&b, ops->name);
  luaL_addstring(&b, "_noise()` | sources: ");
  for (const char *const *k = ops->noise_sources; k && *k; k++) {
    if (k != ops->noise_sources) luaL_addstring(&b, ", ");
    luaL_addchar(&b, '`');
    luaL_addstring(&b, *k);
    luaL_addchar(&b, '`');
  }
  luaL_addstring(&b, " | no | noise set; parameters as `noise.<source>[.<param>]`, which campaigns may vary |\n");
  luaL_pushresult(&b);                                /* args text */
  return 1;
}

int dsl_open_facility(lua_State *L) {
  static const luaL_Reg methods[] = {
    { "run", l_facility_run }, { "with", l_facility_with }, { "fields", l_facility_fields }, { NULL, NULL }
  };
  static const luaL_Reg meta[] = {
    { "__index", l_facility_index }, { "__tostring", l_facility_tostring }, { "__gc", l_facility_gc },
    { "__complete", l_facility_complete }, { NULL, NULL }
  };
  dsl_new_class(L, DSL_FACILITY, methods, meta);
  static const luaL_Reg funcs[] = {
    { "list", l_facility_list }, { "declaration", l_facility_declaration }, { "field_table", l_facility_field_table },
    { NULL, NULL }
  };
  dsl_push_module(L, "facility");                     /* facility */
  luaL_setfuncs(L, funcs, 0);
  lua_pop(L, 1);
  return 0;
}
