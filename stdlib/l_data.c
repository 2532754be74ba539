/*
** l_data.c — Lua binding of the data set (l_data.h): data.new{...},
** ds.alpha / ds:channel("alpha") (channel views indexing like arrays),
** ds:channels(), ds:slice(t0, t1), #ds, ds.truth, ds.meta, ds:add(name,
** values, unit), printing; files: ds:save(path, opts), data.load(path,
** opts) through facilities/dataset_csv.h. Pending channels (dataset.h,
** sim.free_flight's lazy channels) are computed here: a channel when a view
** first reads it, every one before another binding gets the data set.
*/
#include "l_data.h"

#include <lauxlib.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "dataset_csv.h"
#include "record_keys.h"
#include "vst_table1.h"

typedef struct l_dataset {
  ds_dataset *ds;
  size_t unaccounted;      /* bytes of channels filled since the collector was last told */
} l_dataset;

typedef struct l_channel {
  size_t index;            /* into the data set's channel array */
  char name[DS_NAME_MAX];  /* to detect a view outliving a removed channel */
} l_channel;               /* user value 1: the data set object */

/* A data-set object holding nothing yet: the bindings here create it before
** the data set, so that an error in between (out of memory in Lua) leaves
** the data set owned by a collectable object, never leaked. */
static l_dataset *new_dataset_ud(lua_State *L) {
  l_dataset *u = lua_newuserdatauv(L, sizeof *u, 0);   /* ud */
  u->ds = NULL;
  u->unaccounted = 0;
  luaL_setmetatable(L, DSL_DATASET);
  return u;
}

ds_dataset **dsl_new_dataset(lua_State *L) {
  return &new_dataset_ud(L)->ds;                       /* ud */
}

/* One collector step as for `bytes` of new allocation. */
static void account_bytes(lua_State *L, size_t bytes) {
  double kb = (double)bytes / 1024;
  /* LUA_GCSTEP with n: one step of the collector, as after n KB allocated */
  if (kb >= 1) lua_gc(L, LUA_GCSTEP, kb < INT_MAX ? (int)kb : INT_MAX);
}

void dsl_dataset_account(lua_State *L, const ds_dataset *ds) {
  if (ds) account_bytes(L, ds_dataset_bytes(ds));
}

/* Pending channels (dataset.h): channel i, or every one (i ==
** DS_DATASET_ALL_PENDING), computed now; a failure is fname's error. The
** memory they take is accounted as for a new data set, in steps of at
** least a megabyte or when the data set is complete: a collector step per
** channel read (a script reading all 34) cost 0.6 M instructions a flight. */
static void fill_channels(lua_State *L, l_dataset *u, size_t i, const char *fname) {
  ds_dataset *ds = u->ds;
  if (!ds->fill) return;
  size_t before = ds_dataset_bytes(ds);
  ds_error err;
  ds_status st = i == DS_DATASET_ALL_PENDING ? ds_dataset_fill_all(ds, &err) : ds_dataset_fill(ds, i, &err);
  if (st != DS_OK) dsl_raise(L, fname, &err);
  size_t after = ds_dataset_bytes(ds);
  if (after > before) u->unaccounted += after - before;
  if (u->unaccounted >= ((size_t)1 << 20) || (!ds->fill && u->unaccounted)) {
    account_bytes(L, u->unaccounted);
    u->unaccounted = 0;
  }
}

/* The data set at idx as it stands, pending channels and all: for the
** methods here that read names, units, metadata or one channel. */
static ds_dataset *check_dataset_as_is(lua_State *L, int idx, const char *fname) {
  l_dataset *u = dsl_check_object(L, idx, DSL_DATASET, fname, "a data set");
  if (!u->ds) dsl_error(L, fname, "the data set has been closed");
  return u->ds;
}

/* Every other binding reads channels[i].values directly: it gets the data
** set complete. */
ds_dataset *dsl_test_dataset(lua_State *L, int idx) {
  l_dataset *u = luaL_testudata(L, idx, DSL_DATASET);
  if (u && u->ds) fill_channels(L, u, DS_DATASET_ALL_PENDING, "data set");
  return u ? u->ds : NULL;
}

const ds_dataset *dsl_test_dataset_as_is(lua_State *L, int idx) {
  l_dataset *u = luaL_testudata(L, idx, DSL_DATASET);
  return u ? u->ds : NULL;
}

const ds_channel *dsl_test_dataset_channel(lua_State *L, int idx, const char *name, const char *fname,
                                           size_t *nsamples) {
  l_dataset *u = luaL_testudata(L, idx, DSL_DATASET);
  if (!u || !u->ds) return NULL;
  const ds_channel *c = ds_dataset_find(u->ds, name);
  if (!c) return NULL;
  size_t i = (size_t)(c - u->ds->channels);
  fill_channels(L, u, i, fname);   /* that channel (and its group), if pending */
  *nsamples = u->ds->nsamples;
  return &u->ds->channels[i];
}

ds_dataset *dsl_check_dataset(lua_State *L, int idx, const char *fname) {
  ds_dataset *ds = check_dataset_as_is(L, idx, fname);
  fill_channels(L, lua_touserdata(L, idx), DS_DATASET_ALL_PENDING, fname);
  return ds;
}

static int l_dataset_gc(lua_State *L) {
  l_dataset *u = luaL_checkudata(L, 1, DSL_DATASET);
  ds_dataset_free(u->ds);
  u->ds = NULL;
  return 0;
}

static void push_channel(lua_State *L, int ds_idx, size_t index, const char *name) {
  ds_idx = lua_absindex(L, ds_idx);
  l_channel *c = lua_newuserdatauv(L, sizeof *c, 1);  /* view */
  c->index = index;
  snprintf(c->name, sizeof c->name, "%s", name);
  lua_pushvalue(L, ds_idx);                           /* view ds */
  lua_setiuservalue(L, -2, 1);                        /* view */
  luaL_setmetatable(L, DSL_CHANNEL);
}

static const ds_channel *check_channel(lua_State *L, int idx, const ds_dataset **out) {
  l_channel *c = dsl_check_object(L, idx, DSL_CHANNEL, "channel", "a channel");
  lua_getiuservalue(L, idx, 1);                       /* ... ds */
  l_dataset *u = luaL_testudata(L, -1, DSL_DATASET);
  lua_pop(L, 1);                                      /* ... */
  if (!u || !u->ds || c->index >= u->ds->nchannels || strcmp(u->ds->channels[c->index].name, c->name) != 0)
    dsl_error(L, "channel", "channel '%s' no longer exists in its data set", c->name);
  fill_channels(L, u, c->index, "channel");   /* a pending channel: computed on its first read */
  if (out) *out = u->ds;
  return &u->ds->channels[c->index];
}

/* Pushes the channel view for `name`, or nil. */
static int push_named_channel(lua_State *L, int ds_idx, const char *name) {
  ds_dataset *ds = check_dataset_as_is(L, ds_idx, "data set");
  for (size_t i = 0; i < ds->nchannels; i++)
    if (strcmp(ds->channels[i].name, name) == 0) {
      push_channel(L, ds_idx, i, name);
      return 1;
    }
  return 0;
}

static void push_meta_table(lua_State *L, const ds_dataset *ds, const char *prefix) {
  size_t plen = prefix ? strlen(prefix) : 0;
  lua_newtable(L);                                    /* t */
  for (size_t i = 0; i < ds->nmeta; i++) {
    const ds_meta *m = &ds->meta[i];
    if (plen && strncmp(m->key, prefix, plen) != 0) continue;
    if (m->text)
      lua_pushstring(L, m->text);                     /* t v */
    else
      lua_pushnumber(L, m->number);                   /* t v */
    lua_setfield(L, -2, m->key + plen);               /* t */
  }
}

/* __complete: the names ds.<name> reads, for the REPL's completion
** (interp/repl_complete.c): the channels, then truth, meta and n. */
static int l_dataset_complete(lua_State *L) {
  ds_dataset *ds = check_dataset_as_is(L, 1, "data set");
  static const char *const extra[] = { "truth", "meta", "n" };
  lua_createtable(L, (int)ds->nchannels + 3, 0);     /* ds names */
  for (size_t i = 0; i < ds->nchannels; i++) {
    lua_pushstring(L, ds->channels[i].name);          /* ds names name */
    lua_rawseti(L, -2, (lua_Integer)i + 1);           /* ds names */
  }
  for (int i = 0; i < 3; i++) {
    lua_pushstring(L, extra[i]);                      /* ds names name */
    lua_rawseti(L, -2, (lua_Integer)ds->nchannels + i + 1); /* ds names */
  }
  return 1;
}

static int l_dataset_index(lua_State *L) {
  ds_dataset *ds = check_dataset_as_is(L, 1, "data set");
  if (lua_type(L, 2) == LUA_TSTRING) {
    const char *key = lua_tostring(L, 2);
    if (push_named_channel(L, 1, key)) return 1;
    luaL_getmetafield(L, 1, "methods");               /* methods */
    if (lua_getfield(L, -1, key) != LUA_TNIL) return 1; /* methods fn */
    lua_pop(L, 2);
    if (strcmp(key, "truth") == 0) {
      push_meta_table(L, ds, DS_KEY_TRUTH_PREFIX);
      return 1;
    }
    if (strcmp(key, "meta") == 0) {
      push_meta_table(L, ds, NULL);
      return 1;
    }
    if (strcmp(key, "n") == 0) {
      lua_pushinteger(L, (lua_Integer)ds->nsamples);
      return 1;
    }
  }
  return 0;                                           /* nil: no such channel */
}

static int l_dataset_channel(lua_State *L) {
  ds_dataset *ds = check_dataset_as_is(L, 1, "ds:channel");
  const char *name = dsl_check_string_arg(L, 2, "ds:channel", "channel name");
  if (push_named_channel(L, 1, name)) return 1;
  ds_error err;
  ds_dataset_values(ds, name, &err);
  dsl_raise(L, "ds:channel", &err);
}

static int l_dataset_channels(lua_State *L) {
  ds_dataset *ds = check_dataset_as_is(L, 1, "ds:channels");
  lua_createtable(L, (int)ds->nchannels, 0);          /* names */
  for (size_t i = 0; i < ds->nchannels; i++) {
    lua_pushstring(L, ds->channels[i].name);          /* names name */
    lua_rawseti(L, -2, (lua_Integer)i + 1);           /* names */
  }
  return 1;
}

static int l_dataset_unit(lua_State *L) {
  ds_dataset *ds = check_dataset_as_is(L, 1, "ds:unit");
  const char *name = dsl_check_string_arg(L, 2, "ds:unit", "channel name");
  const ds_channel *c = ds_dataset_find(ds, name);
  if (!c) {
    ds_error err;
    ds_dataset_values(ds, name, &err);
    dsl_raise(L, "ds:unit", &err);
  }
  lua_pushstring(L, c->unit);
  return 1;
}

static int l_dataset_len(lua_State *L) {
  ds_dataset *ds = check_dataset_as_is(L, 1, "#ds");
  lua_pushinteger(L, (lua_Integer)ds->nsamples);
  return 1;
}

static int l_dataset_tostring(lua_State *L) {
  l_dataset *u = luaL_checkudata(L, 1, DSL_DATASET);
  if (!u->ds) {
    lua_pushliteral(L, "data set (closed)");
    return 1;
  }
  ds_dataset *ds = u->ds;
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  const char *facility = ds_dataset_get_text(ds, DS_KEY_FACILITY);
  lua_pushfstring(L, "data set%s%s: %d samples", facility ? " from " : "", facility ? facility : "",
                  (int)ds->nsamples);
  luaL_addvalue(&b);
  const ds_channel *t = ds_dataset_find(ds, "t");
  if (t && t->values && ds->nsamples >= 2) {   /* (a producer's t is never pending: see l_sim.c) */
    char span[128];
    double dt = (t->values[ds->nsamples - 1] - t->values[0]) / (double)(ds->nsamples - 1);
    snprintf(span, sizeof span, ", t = %.6g to %.6g s (%.6g Hz)", t->values[0], t->values[ds->nsamples - 1],
             dt > 0 ? 1.0 / dt : 0.0);
    luaL_addstring(&b, span);
  }
  lua_pushfstring(L, ", %d channels:", (int)ds->nchannels);
  luaL_addvalue(&b);
  for (size_t i = 0; i < ds->nchannels; i++) {
    luaL_addchar(&b, ' ');
    luaL_addstring(&b, ds->channels[i].name);
    if (ds->channels[i].unit[0]) {
      luaL_addchar(&b, '[');
      luaL_addstring(&b, ds->channels[i].unit);
      luaL_addchar(&b, ']');
    }
  }
  luaL_pushresult(&b);
  return 1;
}

static int l_dataset_slice(lua_State *L) {
  ds_dataset *ds = dsl_check_dataset(L, 1, "ds:slice");
  double t0 = dsl_check_number_arg(L, 2, "ds:slice", "start time");
  double t1 = dsl_check_number_arg(L, 3, "ds:slice", "end time");
  ds_error err;
  l_dataset *u = new_dataset_ud(L);                   /* ... slice */
  u->ds = ds_dataset_slice(ds, t0, t1, &err);
  if (!u->ds) dsl_raise(L, "ds:slice", &err);
  return 1;
}

/* ds:add(name, values [, unit]): adds or replaces a channel. */
static int l_dataset_add(lua_State *L) {
  ds_dataset *ds = check_dataset_as_is(L, 1, "ds:add");
  const char *name = dsl_check_string_arg(L, 2, "ds:add", "channel name");
  const char *unit = dsl_opt_string_arg(L, 4, "ds:add", "unit", "");
  lua_settop(L, 4);
  lua_newtable(L);                                    /* ... {} */
  lua_pushvalue(L, 3);                                /* ... {} values */
  lua_setfield(L, -2, "values");                      /* ... {values=} */
  size_t n = 0;
  double *v = dsl_get_number_array_ud(L, -1, "ds:add", "values", &n, DSL_REQUIRED | DSL_ALLOW_NAN);   /* ... {values=} buf */
  if (n != ds->nsamples)
    dsl_error(L, "ds:add", "channel '%s' has %zu values; the data set has %zu samples", name, n, ds->nsamples);
  ds_error err;
  if (ds_dataset_add_copy(ds, name, unit, v, &err)) dsl_raise(L, "ds:add", &err);
  lua_settop(L, 1);
  return 1;
}

/* ds:set_meta(key, value) */
static int l_dataset_set_meta(lua_State *L) {
  ds_dataset *ds = check_dataset_as_is(L, 1, "ds:set_meta");
  const char *key = dsl_check_string_arg(L, 2, "ds:set_meta", "key");
  if (lua_type(L, 3) != LUA_TNUMBER && lua_type(L, 3) != LUA_TSTRING)
    dsl_error(L, "ds:set_meta", "argument #3 (value) must be a number or a string (got %s)", luaL_typename(L, 3));
  ds_status st = lua_type(L, 3) == LUA_TNUMBER ? ds_dataset_set_number(ds, key, lua_tonumber(L, 3))
                                               : ds_dataset_set_text(ds, key, lua_tostring(L, 3));
  if (st) dsl_error(L, "ds:set_meta", "out of memory");
  lua_settop(L, 1);
  return 1;
}

static int l_dataset_copy(lua_State *L) {
  ds_dataset *ds = dsl_check_dataset(L, 1, "ds:copy");
  l_dataset *u = new_dataset_ud(L);                   /* ... copy */
  u->ds = ds_dataset_copy(ds);
  if (!u->ds) dsl_error(L, "ds:copy", "out of memory");
  return 1;
}

/* ------------------------------------------------------------------ files */

/* File formats by name. A named format is a CSV dialect plus, optionally, a
** function that adapts the data set after loading (renaming a facility's
** columns, checking its layout) and one that prepares a copy before saving;
** a facility registers its layout here by filling those two hooks with a
** function of facilities/<name>/ (plain C, no Lua). "vst" is the VST
** acquisition's CSV in engineering units (deg, ft, ft/s, psf, degF, rpm),
** which the reader converts to SI like any other file. */
typedef struct file_format {
  const char *name;
  char delimiter;      /* 0: detected on loading, ',' on saving */
  ds_status (*after_load)(ds_dataset *ds, ds_error *err);
  ds_status (*before_save)(const ds_dataset *ds, ds_dataset **out, ds_error *err);
} file_format;

static const file_format file_formats[] = {
  { "csv", 0, NULL, NULL },
  { "tsv", '\t', NULL, NULL },
  { "vst", 0, ds_vst_table1_after_load, ds_vst_table1_before_save },   /* facilities/vst/vst_table1.h */
  { NULL, 0, NULL, NULL },
};

static const char *const *format_names(void) {
  static const char *names[sizeof file_formats / sizeof file_formats[0]];
  for (size_t i = 0; file_formats[i].name; i++) names[i] = file_formats[i].name;
  return names;
}

static const char *const missing_names[] = { "error", "drop", "interpolate", NULL };

/* Reads { format, delimiter } (and, for loading, time / convert / missing)
** from the options table at idx into o; returns the format. */
static const file_format *get_csv_options(lua_State *L, int idx, const char *fname, int loading, ds_csv_options *o) {
  static const char *const save_fields[] = { "format", "delimiter", NULL };
  static const char *const load_fields[] = { "format", "delimiter", "time", "convert", "missing", NULL };
  ds_csv_defaults(o);
  if (lua_isnoneornil(L, idx)) return &file_formats[0];
  dsl_check_table(L, idx, fname);
  dsl_check_known_fields(L, idx, fname, loading ? load_fields : save_fields);
  const file_format *fmt = &file_formats[dsl_get_option(L, idx, fname, "format", format_names(), 0)];
  o->delimiter = fmt->delimiter;
  if (dsl_has_field(L, idx, "delimiter")) {
    const char *d = dsl_get_string(L, idx, fname, "delimiter", ",", 0);
    if (strcmp(d, "tab") == 0 || strcmp(d, "\t") == 0) o->delimiter = '\t';
    else if (strcmp(d, ",") == 0 || strcmp(d, ";") == 0) o->delimiter = d[0];
    else dsl_error(L, fname, "field 'delimiter' must be \",\", \";\" or \"tab\" (got '%s')", d);
  }
  if (loading) {
    if (dsl_push_field(L, idx, "time") == LUA_TSTRING) {   /* ... time */
      o->time_name = lua_tostring(L, -1);   /* kept alive by the options table */
      if (!o->time_name[0]) dsl_error(L, fname, "field 'time' must name the time column (got \"\")");
    } else if (!lua_isnil(L, -1)) {
      o->require_time = dsl_get_boolean(L, idx, fname, "time", 1);
    }
    lua_pop(L, 1);                                       /* ... */
    o->convert_units = dsl_get_boolean(L, idx, fname, "convert", 1);
    o->missing = (ds_csv_missing)dsl_get_option(L, idx, fname, "missing", missing_names, 0);
  }
  return fmt;
}

/* ds:save(path [, { format = "csv" | "tsv" | "vst", delimiter = "," | ";" | "tab" }]) */
static int l_dataset_save(lua_State *L) {
  const char *fname = "ds:save";
  ds_dataset *ds = dsl_check_dataset(L, 1, fname);
  const char *path = dsl_check_path_arg(L, 2, fname);
  ds_csv_options o;
  const file_format *fmt = get_csv_options(L, 3, fname, 0, &o);
  ds_error err;
  ds_dataset *prepared = NULL;
  if (fmt->before_save && fmt->before_save(ds, &prepared, &err)) dsl_raise(L, fname, &err);
  ds_status st = ds_csv_save(prepared ? prepared : ds, path, &o, &err);
  ds_dataset_free(prepared);
  if (st) dsl_raise(L, fname, &err);
  lua_settop(L, 1);
  return 1;
}

/* data.load(path [, { format, delimiter, time = true | false | "name",
** convert = true, missing = "error" | "drop" | "interpolate" }]) */
static int l_data_load(lua_State *L) {
  const char *fname = "data.load";
  const char *path = dsl_check_path_arg(L, 1, fname);
  ds_csv_options o;
  const file_format *fmt = get_csv_options(L, 2, fname, 1, &o);
  ds_error err;
  l_dataset *u = new_dataset_ud(L);                   /* ... ds */
  u->ds = ds_csv_load(path, &o, &err);
  if (!u->ds) dsl_raise(L, fname, &err);
  if (fmt->after_load && fmt->after_load(u->ds, &err)) dsl_raise(L, fname, &err);   /* __gc frees it */
  return 1;
}

/* ds:resample(rate_hz): a new data set on the uniform grid t0, t0 + 1/rate,
** ... up to the last sample, every channel interpolated linearly: for a
** record with real gaps that a smoother (which needs uniform times) refuses. */
static int l_dataset_resample(lua_State *L) {
  const char *fname = "ds:resample";
  ds_dataset *ds = dsl_check_dataset(L, 1, fname);
  double rate_hz = dsl_check_number_arg(L, 2, fname, "rate in Hz");
  if (!(rate_hz > 0) || !isfinite(rate_hz))
    dsl_error(L, fname, "argument #2 (rate in Hz) must be a positive number (got %g)", rate_hz);
  ds_error err;
  l_dataset *u = new_dataset_ud(L);                   /* ... resampled */
  u->ds = ds_dataset_resample(ds, 1.0 / rate_hz, &err);
  if (!u->ds) dsl_raise(L, fname, &err);
  return 1;
}

/* ----------------------------------------------------------- channel views */

static int l_channel_index(lua_State *L) {
  const ds_dataset *ds;
  const ds_channel *c = check_channel(L, 1, &ds);
  int isint = 0;
  lua_Integer i = lua_tointegerx(L, 2, &isint);
  if (isint) {
    if (i >= 1 && (size_t)i <= ds->nsamples) {
      lua_pushnumber(L, c->values[i - 1]);
      return 1;
    }
    return 0;
  }
  if (lua_type(L, 2) == LUA_TSTRING) {
    const char *k = lua_tostring(L, 2);
    if (strcmp(k, "name") == 0) return lua_pushstring(L, c->name), 1;
    if (strcmp(k, "unit") == 0) return lua_pushstring(L, c->unit), 1;
    luaL_getmetafield(L, 1, "methods");
    lua_getfield(L, -1, k);
    return 1;
  }
  return 0;
}

static int l_channel_newindex(lua_State *L) {
  const ds_dataset *ds;
  const ds_channel *c = check_channel(L, 1, &ds);
  lua_Integer i = dsl_check_integer_arg(L, 2, "channel", "index");
  double v = dsl_check_number_arg(L, 3, "channel", "value");
  if (i < 1 || (size_t)i > ds->nsamples)
    dsl_error(L, "channel", "index %lld is outside channel '%s' (1..%zu)", (long long)i, c->name, ds->nsamples);
  c->values[i - 1] = v;
  return 0;
}

static int l_channel_len(lua_State *L) {
  const ds_dataset *ds;
  check_channel(L, 1, &ds);
  lua_pushinteger(L, (lua_Integer)ds->nsamples);
  return 1;
}

static int l_channel_totable(lua_State *L) {
  const ds_dataset *ds;
  const ds_channel *c = check_channel(L, 1, &ds);
  lua_createtable(L, (int)ds->nsamples, 0);           /* t */
  for (size_t i = 0; i < ds->nsamples; i++) {
    lua_pushnumber(L, c->values[i]);                  /* t v */
    lua_rawseti(L, -2, (lua_Integer)i + 1);           /* t */
  }
  return 1;
}

static int l_channel_stats(lua_State *L) {
  const ds_dataset *ds;
  const ds_channel *c = check_channel(L, 1, &ds);
  double mn = HUGE_VAL, mx = -HUGE_VAL, sum = 0;
  for (size_t i = 0; i < ds->nsamples; i++) {
    double v = c->values[i];
    if (v < mn) mn = v;
    if (v > mx) mx = v;
    sum += v;
  }
  lua_newtable(L);
  lua_pushnumber(L, mn);
  lua_setfield(L, -2, "min");
  lua_pushnumber(L, mx);
  lua_setfield(L, -2, "max");
  lua_pushnumber(L, ds->nsamples ? sum / (double)ds->nsamples : NAN);
  lua_setfield(L, -2, "mean");
  return 1;
}

static int l_channel_tostring(lua_State *L) {
  const ds_dataset *ds;
  const ds_channel *c = check_channel(L, 1, &ds);
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  lua_pushfstring(L, "channel %s%s%s%s (%d samples):", c->name, c->unit[0] ? " [" : "", c->unit,
                  c->unit[0] ? "]" : "", (int)ds->nsamples);
  luaL_addvalue(&b);
  size_t shown = ds->nsamples < 6 ? ds->nsamples : 6;
  char num[32];
  for (size_t i = 0; i < shown; i++) {
    snprintf(num, sizeof num, " %.6g", c->values[i]);
    luaL_addstring(&b, num);
  }
  if (shown < ds->nsamples) {
    snprintf(num, sizeof num, " ... %.6g", c->values[ds->nsamples - 1]);
    luaL_addstring(&b, num);
  }
  luaL_pushresult(&b);
  return 1;
}

/* ------------------------------------------------------------- data.new */

/* data.new{ t = {...}, alpha = {...}, units = { alpha = "rad" }, meta = {...} } */
static int l_data_new(lua_State *L) {
  const char *fname = "data.new";
  dsl_check_table(L, 1, fname);
  if (!dsl_has_field(L, 1, "t")) dsl_error(L, fname, "field 't' (the sample times) is required");
  lua_settop(L, 1);
  l_dataset *u = new_dataset_ud(L);                   /* args ds (empty until made) */
  size_t n = 0;
  /* the arrays are read into userdata buffers (collected by Lua), so a
  ** later error in this function leaks none of them */
  double *t = dsl_get_number_array_ud(L, 1, fname, "t", &n, DSL_REQUIRED);   /* args ds tbuf */
  for (size_t i = 1; i < n; i++)
    if (!(t[i] > t[i - 1]))
      dsl_error(L, fname, "field 't' must increase: t[%zu] = %g is not after t[%zu] = %g", i + 1, t[i], i, t[i - 1]);
  u->ds = ds_dataset_new(n);
  if (!u->ds) dsl_error(L, fname, "out of memory");
  ds_dataset *ds = u->ds;
  ds_error err;
  const char *tunit = "s";
  if (ds_dataset_add_copy(ds, "t", tunit, t, &err)) dsl_raise(L, fname, &err);
  lua_pop(L, 1);                                      /* args ds */
  /* other channels in a stable (sorted) order: collect names first */
  lua_newtable(L);                                    /* args ds names */
  lua_pushnil(L);
  while (lua_next(L, 1)) {                            /* args ds names k v */
    lua_pop(L, 1);                                    /* args ds names k */
    if (lua_type(L, -1) == LUA_TSTRING) {
      const char *k = lua_tostring(L, -1);
      if (strcmp(k, "t") && strcmp(k, "units") && strcmp(k, "meta")) {
        lua_pushvalue(L, -1);                         /* args ds names k k */
        lua_rawseti(L, -3, (lua_Integer)luaL_len(L, -3) + 1); /* args ds names k */
      }
    }
  }
  lua_getglobal(L, "table");                          /* args ds names table */
  lua_getfield(L, -1, "sort");                        /* args ds names table sort */
  lua_pushvalue(L, -3);                               /* args ds names table sort names */
  lua_call(L, 1, 0);                                  /* args ds names table */
  lua_pop(L, 1);                                      /* args ds names */
  lua_Integer nn = luaL_len(L, -1);
  for (lua_Integer i = 1; i <= nn; i++) {
    lua_rawgeti(L, -1, i);                            /* args ds names name */
    const char *name = lua_tostring(L, -1);
    size_t m = 0;
    double *v = dsl_get_number_array_ud(L, 1, fname, name, &m, DSL_REQUIRED | DSL_ALLOW_NAN);   /* args ds names name buf */
    if (m != n) dsl_error(L, fname, "channel '%s' has %zu values; 't' has %zu", name, m, n);
    lua_pushfstring(L, "units.%s", name);             /* args ds names name buf key */
    const char *unit = dsl_get_string(L, 1, fname, lua_tostring(L, -1), "", 0);
    if (ds_dataset_add_copy(ds, name, unit, v, &err)) dsl_raise(L, fname, &err);
    lua_pop(L, 3);                                    /* args ds names */
  }
  lua_pop(L, 1);                                      /* args ds */
  if (lua_getfield(L, 1, "meta") == LUA_TTABLE) {     /* args ds meta */
    lua_pushnil(L);
    while (lua_next(L, -2)) {                         /* args ds meta k v */
      if (lua_type(L, -2) == LUA_TSTRING) {
        const char *k = lua_tostring(L, -2);
        ds_status st;
        if (lua_type(L, -1) == LUA_TNUMBER)
          st = ds_dataset_set_number(ds, k, lua_tonumber(L, -1));
        else if (lua_type(L, -1) == LUA_TSTRING)
          st = ds_dataset_set_text(ds, k, lua_tostring(L, -1));
        else
          dsl_error(L, fname, "field 'meta.%s' must be a number or a string (got %s)", k, luaL_typename(L, -1));
        if (st != DS_OK) dsl_error(L, fname, "field 'meta.%s': out of memory", k);
      }
      lua_pop(L, 1);                                  /* args ds meta k */
    }
  }
  lua_pop(L, 1);                                      /* args ds */
  return 1;
}

int dsl_open_data(lua_State *L) {
  static const luaL_Reg dataset_methods[] = {
    { "channel", l_dataset_channel }, { "channels", l_dataset_channels }, { "unit", l_dataset_unit },
    { "slice", l_dataset_slice },     { "add", l_dataset_add },           { "set_meta", l_dataset_set_meta },
    { "copy", l_dataset_copy },       { "save", l_dataset_save },         { "resample", l_dataset_resample },
    { NULL, NULL },
  };
  static const luaL_Reg dataset_meta[] = {
    { "__index", l_dataset_index }, { "__len", l_dataset_len }, { "__tostring", l_dataset_tostring },
    { "__gc", l_dataset_gc },       { "__complete", l_dataset_complete }, { NULL, NULL },
  };
  static const luaL_Reg channel_methods[] = {
    { "totable", l_channel_totable }, { "stats", l_channel_stats }, { NULL, NULL },
  };
  static const luaL_Reg channel_meta[] = {
    { "__index", l_channel_index }, { "__newindex", l_channel_newindex }, { "__len", l_channel_len },
    { "__tostring", l_channel_tostring }, { NULL, NULL },
  };
  dsl_new_class(L, DSL_DATASET, dataset_methods, dataset_meta);
  dsl_new_class(L, DSL_CHANNEL, channel_methods, channel_meta);
  static const luaL_Reg funcs[] = { { "new", l_data_new }, { "load", l_data_load }, { NULL, NULL } };
  luaL_newlib(L, funcs);                              /* data */
  lua_setglobal(L, "data");                           /* (empty) */
  return 0;
}
