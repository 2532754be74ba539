/*
** l_plot.c — the `plot` module: figure kinds built from data sets, campaign
** results or plain Lua arrays (plot.time, plot.smoothing, plot.spectrum,
** plot.histogram, plot.scatter, plot.bars, plot.pareto, plot.surface,
** plot.new), returning figure objects (class dynstab.figure) with
** fig:svg(), fig:save(path) and layering methods (fig:line, fig:points,
** fig:hline, fig:vline, fig:set).
**
** Every array is read through ordinary Lua indexing (luaL_len, lua_geti,
** lua_getfield, all honouring metamethods), so data-set channels,
** campaign-result columns and plain tables are equally welcome. Temporary
** buffers are Lua userdata left on the stack, so an error raised half-way
** (a bad element, a failing surface function) leaks nothing.
*/
#include "l_plot.h"

#include <lauxlib.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "l_data.h"
#include "units.h"

typedef struct l_figure {
  plot_figure *f;
} l_figure;

plot_figure *dsl_test_figure(lua_State *L, int idx) {
  l_figure *u = luaL_testudata(L, idx, DSL_FIGURE);
  return u ? u->f : NULL;
}

static plot_figure *check_figure(lua_State *L, int idx, const char *fname) {
  l_figure *u = dsl_check_object(L, idx, DSL_FIGURE, fname, "a figure");
  if (!u->f) dsl_error(L, fname, "the figure has been closed");
  return u->f;
}

/* Pushes a new figure object; the userdata exists before the figure is
** allocated, so the figure is always owned by something collectable. */
static plot_figure *push_figure(lua_State *L, const char *fname, const char *title, double w, double h) {
  l_figure *u = lua_newuserdatauv(L, sizeof *u, 0);  /* fig */
  u->f = NULL;
  luaL_setmetatable(L, DSL_FIGURE);
  u->f = plot_new(title, w, h);
  if (!u->f) dsl_error(L, fname, "out of memory creating a figure");
  return u->f;
}

static int l_figure_gc(lua_State *L) {
  l_figure *u = luaL_checkudata(L, 1, DSL_FIGURE);
  plot_free(u->f);
  u->f = NULL;
  return 0;
}

static int l_figure_tostring(lua_State *L) {
  l_figure *u = luaL_checkudata(L, 1, DSL_FIGURE);
  if (!u->f) {
    lua_pushliteral(L, "figure (closed)");
    return 1;
  }
  double w, h;
  plot_size(u->f, &w, &h);
  const char *t = plot_title(u->f);
  if (*t)
    lua_pushfstring(L, "figure \"%s\" (%s, %dx%d px)", t, plot_kind_name(u->f), (int)w, (int)h);
  else
    lua_pushfstring(L, "figure (%s, %dx%d px)", plot_kind_name(u->f), (int)w, (int)h);
  return 1;
}

/* ------------------------------------------------------------ reading */

/* Pushes a buffer with the numbers of the array-like value at idx and
** returns it. NaN is allowed (a gap in a line); the kinds decide. */
static double *push_numbers(lua_State *L, int idx, const char *fname, const char *what, size_t *n) {
  idx = lua_absindex(L, idx);
  int t = lua_type(L, idx);
  if (t != LUA_TTABLE && t != LUA_TUSERDATA)
    dsl_error(L, fname, "%s must be an array of numbers (got %s)", what, luaL_typename(L, idx));
  lua_Integer len = luaL_len(L, idx);
  if (len < 0) len = 0;
  double *v = lua_newuserdatauv(L, (size_t)(len > 0 ? len : 1) * sizeof *v, 0); /* buf */
  for (lua_Integer i = 1; i <= len; i++) {
    lua_geti(L, idx, i);                                /* buf x */
    int isnum = 0;
    v[i - 1] = lua_tonumberx(L, -1, &isnum);
    if (!isnum || lua_type(L, -1) != LUA_TNUMBER)
      dsl_error(L, fname, "%s element %lld must be a number (got %s)", what, (long long)i, luaL_typename(L, -1));
    lua_pop(L, 1);                                      /* buf */
  }
  *n = (size_t)len;
  return v;
}

/* Channel names of a data set (its channels() method) or the array-valued
** keys of a plain table, for "no channel" messages. */
static const char *channel_list(lua_State *L, int obj) {
  obj = lua_absindex(L, obj);
  luaL_Buffer b;
  int first = 1;
  if (lua_type(L, obj) != LUA_TTABLE) {
    if (luaL_getmetafield(L, obj, "__index") == LUA_TNIL) return "";
    lua_pop(L, 1);
    lua_getfield(L, obj, "channels");                   /* fn */
    if (lua_type(L, -1) != LUA_TFUNCTION) {
      lua_pop(L, 1);
      return "";
    }
    lua_pushvalue(L, obj);                              /* fn obj */
    if (lua_pcall(L, 1, 1, 0) != LUA_OK || lua_type(L, -1) != LUA_TTABLE) { /* names */
      lua_pop(L, 1);
      return "";
    }
    luaL_buffinit(L, &b);
    lua_Integer n = luaL_len(L, -2);
    for (lua_Integer i = 1; i <= n; i++) {
      lua_geti(L, -2, i);                               /* names name */
      if (!first) luaL_addstring(&b, ", ");
      luaL_addvalue(&b);                                /* names */
      first = 0;
    }
    luaL_pushresult(&b);                                /* names list */
    lua_remove(L, -2);                                  /* list */
    return lua_tostring(L, -1);
  }
  lua_newtable(L);                                      /* keys */
  int k = 0;
  lua_pushnil(L);
  while (lua_next(L, obj)) {                            /* keys key value */
    if (lua_type(L, -2) == LUA_TSTRING && (lua_istable(L, -1) || lua_isuserdata(L, -1))) {
      lua_pushvalue(L, -2);                             /* keys key value key */
      lua_rawseti(L, -4, ++k);                          /* keys key value */
    }
    lua_pop(L, 1);                                      /* keys key */
  }
  lua_getglobal(L, "table");                            /* keys table */
  lua_getfield(L, -1, "sort");                          /* keys table sort */
  lua_remove(L, -2);                                    /* keys sort */
  lua_pushvalue(L, -2);                                 /* keys sort keys */
  lua_call(L, 1, 0);                                    /* keys */
  lua_getglobal(L, "table");                            /* keys table */
  lua_getfield(L, -1, "concat");                        /* keys table concat */
  lua_remove(L, -2);                                    /* keys concat */
  lua_pushvalue(L, -2);                                 /* keys concat keys */
  lua_pushliteral(L, ", ");                             /* keys concat keys sep */
  lua_call(L, 2, 1);                                    /* keys list */
  lua_remove(L, -2);                                    /* list */
  return lua_tostring(L, -1);
}

/* Pushes the numbers of channel `name` of obj (a data set or a table of
** arrays). */
static double *push_channel(lua_State *L, int obj, const char *name, const char *fname, size_t *n) {
  obj = lua_absindex(L, obj);
  /* a data set: copy the channel straight from its storage (element by
  ** element through the channel view's __index costs 5x the render); a
  ** pending channel is computed, the others the plot does not show are not */
  size_t ns = 0;
  const ds_channel *c = dsl_test_dataset_channel(L, obj, name, fname, &ns);
  if (c) {
    double *v = lua_newuserdatauv(L, sizeof *v * (ns ? ns : 1), 0); /* buf */
    if (ns) memcpy(v, c->values, ns * sizeof *v);
    *n = ns;
    return v;
  }
  lua_getfield(L, obj, name);                           /* ch */
  if (lua_isnil(L, -1)) {
    const char *list = channel_list(L, obj);
    dsl_error(L, fname, "no channel '%s'%s%s%s", name, *list ? " (channels: " : "", list, *list ? ")" : "");
  }
  char what[160];
  snprintf(what, sizeof what, "channel '%s'", name);
  double *v = push_numbers(L, -1, fname, what, n);     /* ch buf */
  lua_remove(L, -2);                                    /* buf */
  return v;
}

/* The SI value of one display unit (opts field holding a unit name), 1 when
** the field is absent; *unit gets the name or NULL. */
static double unit_scale(lua_State *L, int opts, const char *fname, const char *field, const char **unit) {
  *unit = NULL;
  if (opts == 0) return 1;
  const char *u = dsl_get_string(L, opts, fname, field, NULL, 0);
  if (!u) return 1;
  double si = dsl_unit_si(u);
  if (si == 0) dsl_error(L, fname, "field '%s': unknown unit '%s'", field, u);
  if (strcmp(u, "degF") == 0 || strcmp(u, "degC") == 0 || strcmp(u, "K") == 0)
    dsl_error(L, fname, "field '%s': temperatures cannot be a display unit (offset scale)", field);
  *unit = u;
  return si;
}

static void scale_values(double *v, size_t n, double si) {
  if (si == 1) return;
  for (size_t i = 0; i < n; i++) v[i] /= si;
}

static int opt_index(lua_State *L, int idx) {
  if (lua_isnoneornil(L, idx)) return 0;
  return lua_absindex(L, idx);
}

static void check_opts(lua_State *L, int opts, const char *fname, const char *const known[]) {
  if (!opts) return;
  if (!lua_istable(L, opts))
    dsl_error(L, fname, "argument #%d (options) must be a table (got %s)", opts, luaL_typename(L, opts));
  dsl_check_known_fields(L, opts, fname, known);
}

/* title, width, height from opts. */
static plot_figure *figure_from_opts(lua_State *L, int opts, const char *fname, double defw, double defh) {
  const char *title = opts ? dsl_get_string(L, opts, fname, "title", NULL, 0) : NULL;
  double w = opts ? dsl_get_number_range(L, opts, fname, "width", defw, DSL_POSITIVE, NULL, 200, 4000) : defw;
  double h = opts ? dsl_get_number_range(L, opts, fname, "height", defh, DSL_POSITIVE, NULL, 150, 4000) : defh;
  return push_figure(L, fname, title, w, h);            /* ... fig */
}

static void raise_if(lua_State *L, const char *fname, ds_status st, const ds_error *err) {
  if (st != DS_OK) dsl_raise(L, fname, err);
}

/* Labels from opts: xlabel/ylabel of panel 0 (and ylabel2 of panel 1). */
static void labels_from_opts(lua_State *L, plot_figure *f, int opts, const char *fname) {
  if (!opts) return;
  const char *x = dsl_get_string(L, opts, fname, "xlabel", NULL, 0);
  const char *y = dsl_get_string(L, opts, fname, "ylabel", NULL, 0);
  if (x) plot_set_xlabel(f, plot_panel_count(f) - 1, x);
  if (y) plot_set_ylabel(f, 0, y);
}

/* A label "name [unit]" pushed on the stack (anchored there). */
static const char *push_label(lua_State *L, const char *name, const char *unit) {
  if (unit && *unit) return lua_pushfstring(L, "%s [%s]", name, unit);
  return lua_pushstring(L, name);
}

/* The unit a data set records for a channel (ds:unit(name)), or NULL. */
static const char *object_unit(lua_State *L, int obj, const char *name) {
  obj = lua_absindex(L, obj);
  if (lua_type(L, obj) != LUA_TUSERDATA) return NULL;
  lua_getfield(L, obj, "unit");                         /* fn */
  if (lua_type(L, -1) != LUA_TFUNCTION) {
    lua_pop(L, 1);
    return NULL;
  }
  lua_pushvalue(L, obj);
  lua_pushstring(L, name);                              /* fn obj name */
  if (lua_pcall(L, 2, 1, 0) != LUA_OK || lua_type(L, -1) != LUA_TSTRING) { /* unit */
    lua_pop(L, 1);
    return NULL;
  }
  const char *u = lua_tostring(L, -1);                  /* left on the stack: anchored */
  /* "1" marks a dimensionless coefficient: "Cm [1]" says nothing */
  return *u && strcmp(u, "1") != 0 && strcmp(u, "-") != 0 ? u : NULL;
}

/* Channel names: a string or an array of strings (or absent). Returns
** their count and pushes nothing: names stay anchored in the argument. */
static size_t channel_names(lua_State *L, int idx, const char *fname, const char *what, const char **names, size_t max) {
  if (lua_isnoneornil(L, idx)) return 0;
  if (lua_type(L, idx) == LUA_TSTRING) {
    names[0] = lua_tostring(L, idx);
    return 1;
  }
  if (!lua_istable(L, idx))
    dsl_error(L, fname, "%s must be a channel name or an array of names (got %s)", what, luaL_typename(L, idx));
  lua_Integer n = luaL_len(L, idx);
  if ((size_t)n > max) dsl_error(L, fname, "%s: at most %zu channels in one panel (got %lld)", what, max, (long long)n);
  for (lua_Integer i = 1; i <= n; i++) {
    lua_geti(L, idx, i);                                /* name */
    if (lua_type(L, -1) != LUA_TSTRING)
      dsl_error(L, fname, "%s element %lld must be a channel name (got %s)", what, (long long)i, luaL_typename(L, -1));
    names[i - 1] = lua_tostring(L, -1);
    lua_pop(L, 1);                                      /* (anchored by the table) */
  }
  return (size_t)n;
}

/* ---------------------------------------------------------------- kinds */

enum { MAX_CHANNELS = 16 };

static void read_channels(lua_State *L, int obj, int opts, int units, const char *fname, const char *const *names,
                          size_t nch, size_t n, plot_channel *ch) {
  for (size_t c = 0; c < nch; c++) {
    size_t m;
    double *y = push_channel(L, obj, names[c], fname, &m);      /* ... buf */
    if (m != n)
      dsl_error(L, fname, "channel '%s' has %zu samples but the time channel has %zu", names[c], m, n);
    const char *unit = NULL;
    double si = 1;
    if (units) {
      lua_getfield(L, units, names[c]);                         /* ... buf u */
      if (!lua_isnil(L, -1)) {
        if (lua_type(L, -1) != LUA_TSTRING)
          dsl_error(L, fname, "field 'units.%s' must be a unit name (got %s)", names[c], luaL_typename(L, -1));
        unit = lua_tostring(L, -1);
        si = dsl_unit_si(unit);
        if (si == 0) dsl_error(L, fname, "field 'units.%s': unknown unit '%s'", names[c], unit);
      }
      lua_pop(L, 1);                                            /* ... buf */
    }
    if (!unit) unit = object_unit(L, obj, names[c]);            /* ... buf [u] */
    scale_values(y, n, si);
    ch[c].y = y;
    ch[c].name = push_label(L, names[c], unit);                 /* ... label */
  }
  (void)opts;
}

/* plot.time(ds, {"alpha", "Cm"}, { panel2 = {"q"}, units = { alpha = "deg" } }) */
static int l_plot_time(lua_State *L) {
  const char *fname = "plot.time";
  static const char *const known[] = { "title", "width", "height", "x", "xlabel", "ylabel", "ylabel2", "panel2",
                                       "units", NULL };
  int t = lua_type(L, 1);
  if (t != LUA_TTABLE && t != LUA_TUSERDATA)
    dsl_error(L, fname, "argument #1 must be a data set or a table of channels (got %s)", luaL_typename(L, 1));
  if (lua_isnoneornil(L, 2)) dsl_error(L, fname, "argument #2 must name the channels to plot, e.g. {\"alpha\", \"Cm\"}");
  int opts = opt_index(L, 3);
  check_opts(L, opts, fname, known);
  luaL_checkstack(L, 4 * MAX_CHANNELS + 20, fname);
  const char *names[MAX_CHANNELS] = { NULL }, *names2[MAX_CHANNELS] = { NULL };
  size_t nch = channel_names(L, 2, fname, "argument #2", names, MAX_CHANNELS);
  if (nch == 0) dsl_error(L, fname, "argument #2 names no channel");
  size_t nch2 = 0;
  if (opts) {
    lua_getfield(L, opts, "panel2");                            /* panel2 */
    nch2 = channel_names(L, lua_gettop(L), fname, "field 'panel2'", names2, MAX_CHANNELS);
  }
  int units = 0;
  if (opts && dsl_push_field(L, opts, "units") != LUA_TNIL) {   /* units */
    if (!lua_istable(L, -1)) dsl_error(L, fname, "field 'units' must be a table such as { alpha = \"deg\" }");
    units = lua_gettop(L);
  } else if (opts) {
    lua_pop(L, 1);
  }
  const char *xname = opts ? dsl_get_string(L, opts, fname, "x", "t", 0) : "t";
  size_t n;
  double *tv = push_channel(L, 1, xname, fname, &n);            /* tbuf */
  plot_channel *ch = lua_newuserdatauv(L, sizeof *ch * MAX_CHANNELS * 2, 0);
  read_channels(L, 1, opts, units, fname, names, nch, n, ch);
  read_channels(L, 1, opts, units, fname, names2, nch2, n, ch + MAX_CHANNELS);
  plot_figure *f = figure_from_opts(L, opts, fname, 0, nch2 ? 560 : 0); /* ... fig */
  ds_error err = { 0 };
  raise_if(L, fname, plot_time_history(f, tv, n, ch, nch, ch + MAX_CHANNELS, nch2, &err), &err);
  if (strcmp(xname, "t") != 0) plot_set_xlabel(f, plot_panel_count(f) - 1, xname);
  labels_from_opts(L, f, opts, fname);
  if (opts && nch2) {
    const char *y2 = dsl_get_string(L, opts, fname, "ylabel2", NULL, 0);
    if (y2) plot_set_ylabel(f, 1, y2);
  }
  return 1;
}

/* plot.smoothing(t, measured, smoothed, opts) or
** plot.smoothing(raw_ds, smooth_ds, "alpha", opts) */
static int l_plot_smoothing(lua_State *L) {
  const char *fname = "plot.smoothing";
  static const char *const known[] = { "title", "width", "height", "name", "unit", "x", "xlabel", NULL };
  int opts = opt_index(L, 4);
  check_opts(L, opts, fname, known);
  const char *unit = NULL;
  double si = unit_scale(L, opts, fname, "unit", &unit);
  size_t n, nm, ns;
  double *t, *m, *s;
  const char *name;
  if (lua_type(L, 3) == LUA_TSTRING) {
    const char *ch = lua_tostring(L, 3);
    const char *xname = opts ? dsl_get_string(L, opts, fname, "x", "t", 0) : "t";
    t = push_channel(L, 1, xname, fname, &n);
    m = push_channel(L, 1, ch, fname, &nm);
    s = push_channel(L, 2, ch, fname, &ns);
    name = ch;
    if (!unit) unit = object_unit(L, 1, ch);
  } else {
    t = push_numbers(L, 1, fname, "argument #1 (time)", &n);
    m = push_numbers(L, 2, fname, "argument #2 (measured)", &nm);
    s = push_numbers(L, 3, fname, "argument #3 (smoothed)", &ns);
    name = "signal";
  }
  if (nm != n || ns != n)
    dsl_error(L, fname, "time, measured and smoothed must have the same length (got %zu, %zu, %zu)", n, nm, ns);
  if (opts) name = dsl_get_string(L, opts, fname, "name", name, 0);
  scale_values(m, n, si);
  scale_values(s, n, si);
  const char *label = push_label(L, name, unit);
  plot_figure *f = figure_from_opts(L, opts, fname, 0, 520);
  ds_error err = { 0 };
  raise_if(L, fname, plot_smoothing(f, t, m, s, n, label, &err), &err);
  if (opts) {
    const char *x = dsl_get_string(L, opts, fname, "xlabel", NULL, 0);
    if (x) plot_set_xlabel(f, 1, x);
  }
  return 1;
}

static int has_field(lua_State *L, int idx, const char *k) {
  if (lua_type(L, idx) != LUA_TTABLE && lua_type(L, idx) != LUA_TUSERDATA) return 0;
  if (lua_type(L, idx) == LUA_TUSERDATA && luaL_getmetafield(L, idx, "__index") == LUA_TNIL) return 0;
  if (lua_type(L, idx) == LUA_TUSERDATA) lua_pop(L, 1);
  int t = lua_getfield(L, idx, k);
  lua_pop(L, 1);
  return t != LUA_TNIL;
}

/* plot.spectrum(freq, power, { cutoff = 12*Hz }) or plot.spectrum(spec, opts)
** with spec.freq (or .f / .frequency), spec.power (or .psd), spec.cutoff */
static int l_plot_spectrum(lua_State *L) {
  const char *fname = "plot.spectrum";
  static const char *const known[] = { "title", "width", "height", "cutoff", "xlabel", "ylabel", NULL };
  size_t n, np;
  double *fr, *pw;
  double cutoff = NAN;
  int opts;
  if (has_field(L, 1, "power") || has_field(L, 1, "psd")) {
    opts = opt_index(L, 2);
    check_opts(L, opts, fname, known);
    const char *fk = has_field(L, 1, "freq") ? "freq" : has_field(L, 1, "f") ? "f" : "frequency";
    const char *pk = has_field(L, 1, "power") ? "power" : "psd";
    fr = push_channel(L, 1, fk, fname, &n);
    pw = push_channel(L, 1, pk, fname, &np);
    if (has_field(L, 1, "cutoff")) {
      lua_getfield(L, 1, "cutoff");
      if (lua_type(L, -1) != LUA_TNUMBER) dsl_error(L, fname, "the spectrum's cutoff must be a number (got %s)", luaL_typename(L, -1));
      cutoff = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
  } else {
    opts = opt_index(L, 3);
    check_opts(L, opts, fname, known);
    fr = push_numbers(L, 1, fname, "argument #1 (frequencies)", &n);
    pw = push_numbers(L, 2, fname, "argument #2 (power)", &np);
  }
  if (n != np) dsl_error(L, fname, "frequencies and power must have the same length (got %zu and %zu)", n, np);
  if (opts) cutoff = dsl_get_number(L, opts, fname, "cutoff", cutoff, DSL_ALLOW_NAN, "Hz");
  if (!isnan(cutoff) && !(cutoff > 0 && isfinite(cutoff)))
    dsl_error(L, fname, "field 'cutoff' must be a positive frequency (got %g Hz)", cutoff);
  plot_figure *f = figure_from_opts(L, opts, fname, 0, 0);
  ds_error err = { 0 };
  raise_if(L, fname, plot_spectrum(f, fr, pw, n, cutoff, &err), &err);
  labels_from_opts(L, f, opts, fname);
  return 1;
}

/* plot.histogram(values, { truth = -0.025, xlabel = "Cmq", bins = 20, normal_fit = true }) */
static int l_plot_histogram(lua_State *L) {
  const char *fname = "plot.histogram";
  static const char *const known[] = { "title", "width", "height", "truth", "bins", "normal_fit", "density",
                                       "xlabel", "ylabel", "unit", NULL };
  int opts = opt_index(L, 2);
  check_opts(L, opts, fname, known);
  size_t n;
  double *v = push_numbers(L, 1, fname, "argument #1 (values)", &n);
  if (n == 0) dsl_error(L, fname, "argument #1 has no values");
  plot_hist_opts o = { 0, NAN, 1, 0 };
  const char *unit = NULL;
  double si = unit_scale(L, opts, fname, "unit", &unit);
  if (opts) {
    o.bins = (int)dsl_get_integer(L, opts, fname, "bins", 0, DSL_NONNEGATIVE);
    if (o.bins > 10000) dsl_error(L, fname, "field 'bins' must be at most 10000 (got %d)", o.bins);
    o.truth = dsl_get_number(L, opts, fname, "truth", NAN, DSL_ALLOW_NAN, NULL);
    o.normal_fit = dsl_get_boolean(L, opts, fname, "normal_fit", 1);
    o.density = dsl_get_boolean(L, opts, fname, "density", 0);
  }
  scale_values(v, n, si);
  if (isfinite(o.truth)) o.truth /= si;
  plot_figure *f = figure_from_opts(L, opts, fname, 0, 0);
  ds_error err = { 0 };
  raise_if(L, fname, plot_histogram(f, v, n, &o, NULL, NULL, &err), &err);
  labels_from_opts(L, f, opts, fname);
  if (unit) {
    const char *x = opts ? dsl_get_string(L, opts, fname, "xlabel", "value", 0) : "value";
    plot_set_xlabel(f, 0, push_label(L, x, unit));
    lua_insert(L, -2); /* keep the figure on top */
  }
  return 1;
}

/* plot.scatter(x, y, { ref = -0.025, fit = true, xlabel = ..., ylabel = ... }) */
static int l_plot_scatter(lua_State *L) {
  const char *fname = "plot.scatter";
  static const char *const known[] = { "title", "width", "height", "label", "ref", "ref_label", "fit",
                                       "xlabel", "ylabel", "xunit", "yunit", NULL };
  int opts = opt_index(L, 3);
  check_opts(L, opts, fname, known);
  size_t n, ny;
  double *x = push_numbers(L, 1, fname, "argument #1 (x)", &n);
  double *y = push_numbers(L, 2, fname, "argument #2 (y)", &ny);
  if (n != ny) dsl_error(L, fname, "x and y must have the same length (got %zu and %zu)", n, ny);
  const char *xu = NULL, *yu = NULL;
  double xs = unit_scale(L, opts, fname, "xunit", &xu), ys = unit_scale(L, opts, fname, "yunit", &yu);
  scale_values(x, n, xs);
  scale_values(y, n, ys);
  int has_ref = 0, fit = 0;
  double slope = 0, icpt = 0;
  const char *label = "estimate", *ref_label = NULL;
  if (opts) {
    label = dsl_get_string(L, opts, fname, "label", label, 0);
    ref_label = dsl_get_string(L, opts, fname, "ref_label", NULL, 0);
    fit = dsl_get_boolean(L, opts, fname, "fit", 0);
    int t = dsl_push_field(L, opts, "ref");                     /* ref */
    if (t == LUA_TNUMBER) {
      has_ref = 1;
      icpt = lua_tonumber(L, -1) / ys;
      if (!ref_label) ref_label = "truth";
    } else if (t == LUA_TTABLE) {
      /* the fields are read from opts by their dotted names: reading
      ** "ref.slope" from the ref table itself looked for ref.ref.slope and
      ** drew every sloped reference as y = 0 */
      static const char *const ref_known[] = { "slope", "intercept", NULL };
      dsl_check_known_fields(L, -1, fname, ref_known);
      if (!dsl_has_field(L, opts, "ref.slope") && !dsl_has_field(L, opts, "ref.intercept"))
        dsl_error(L, fname, "field 'ref' needs a slope, an intercept or both ({ slope = 1, intercept = 0 })");
      has_ref = 1;
      slope = dsl_get_number(L, opts, fname, "ref.slope", 0, 0, NULL) * xs / ys;
      icpt = dsl_get_number(L, opts, fname, "ref.intercept", 0, 0, NULL) / ys;
    } else if (t != LUA_TNIL) {
      dsl_error(L, fname, "field 'ref' must be a number (a horizontal line) or { slope = ..., intercept = ... } (got %s)",
                luaL_typename(L, -1));
    }
    lua_pop(L, 1);
  }
  plot_figure *f = figure_from_opts(L, opts, fname, 0, 0);
  int fig = lua_gettop(L);
  ds_error err = { 0 };
  raise_if(L, fname, plot_scatter(f, x, y, n, label, has_ref, slope, icpt, ref_label, fit, &err), &err);
  if (opts) {
    const char *xl = dsl_get_string(L, opts, fname, "xlabel", NULL, 0);
    const char *yl = dsl_get_string(L, opts, fname, "ylabel", NULL, 0);
    if (xl) plot_set_xlabel(f, 0, push_label(L, xl, xu));
    if (yl) plot_set_ylabel(f, 0, push_label(L, yl, yu));
    lua_settop(L, fig); /* the engine copied the labels */
  }
  return 1;
}

/* A table with keys but no array part: { balance = 0.1, q = 0.4 }. */
static int is_map(lua_State *L, int idx) {
  if (!lua_istable(L, idx) || luaL_len(L, idx) > 0) return 0;
  lua_pushnil(L);
  if (lua_next(L, idx)) {
    lua_pop(L, 2);
    return 1;
  }
  return 0;
}

/* Sorted string keys of the table at idx, pushed as an array; returns n. */
static size_t push_sorted_keys(lua_State *L, int idx, const char *fname, const char *what) {
  idx = lua_absindex(L, idx);
  lua_newtable(L);                                      /* keys */
  size_t k = 0;
  lua_pushnil(L);
  while (lua_next(L, idx)) {                            /* keys key value */
    if (lua_type(L, -2) != LUA_TSTRING)
      dsl_error(L, fname, "%s: keys must be names (got a %s key)", what, luaL_typename(L, -2));
    lua_pushvalue(L, -2);                               /* keys key value key */
    lua_rawseti(L, -4, (lua_Integer)++k);               /* keys key value */
    lua_pop(L, 1);                                      /* keys key */
  }
  lua_getglobal(L, "table");
  lua_getfield(L, -1, "sort");
  lua_remove(L, -2);                                    /* keys sort */
  lua_pushvalue(L, -2);
  lua_call(L, 1, 0);                                    /* keys */
  return k;
}

/* Names from an array of strings at idx into a pushed buffer of pointers
** (the strings stay anchored by the array). */
static const char **push_names(lua_State *L, int idx, const char *fname, const char *what, size_t *n) {
  idx = lua_absindex(L, idx);
  if (!lua_istable(L, idx)) dsl_error(L, fname, "%s must be an array of names (got %s)", what, luaL_typename(L, idx));
  lua_Integer len = luaL_len(L, idx);
  const char **v = lua_newuserdatauv(L, sizeof *v * (size_t)(len > 0 ? len : 1), 0);
  for (lua_Integer i = 1; i <= len; i++) {
    lua_geti(L, idx, i);
    if (lua_type(L, -1) != LUA_TSTRING && lua_type(L, -1) != LUA_TNUMBER)
      dsl_error(L, fname, "%s element %lld must be a name (got %s)", what, (long long)i, luaL_typename(L, -1));
    v[i - 1] = lua_tostring(L, -1); /* a number converts in place: still anchored */
    lua_pop(L, 1);
  }
  *n = (size_t)len;
  return v;
}

/* plot.bars(names, values, opts) | plot.bars(names, { Cma = {...}, Cmq = {...} }, opts) |
** plot.bars({ balance = 0.1, q = 0.4 }, opts) */
static int l_plot_bars(lua_State *L) {
  const char *fname = "plot.bars";
  static const char *const known[] = { "title", "width", "height", "xlabel", "ylabel", "series", "err", NULL };
  size_t ncat, nser = 1;
  const char **cats;
  double *values, *errs = NULL;
  const char **sers = NULL;
  int opts;
  luaL_checkstack(L, 40, fname);
  if (is_map(L, 1)) {
    /* a map name -> value */
    opts = opt_index(L, 2);
    check_opts(L, opts, fname, known);
    ncat = push_sorted_keys(L, 1, fname, "argument #1");        /* keys */
    int keys = lua_gettop(L);
    cats = push_names(L, keys, fname, "keys", &ncat);
    values = lua_newuserdatauv(L, sizeof *values * ncat, 0);
    for (size_t c = 0; c < ncat; c++) {
      lua_getfield(L, 1, cats[c]);
      if (lua_type(L, -1) != LUA_TNUMBER) dsl_error(L, fname, "value of '%s' must be a number (got %s)", cats[c], luaL_typename(L, -1));
      values[c] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
  } else {
    opts = opt_index(L, 3);
    check_opts(L, opts, fname, known);
    cats = push_names(L, 1, fname, "argument #1 (category names)", &ncat);
    if (ncat == 0) dsl_error(L, fname, "argument #1 has no category");
    if (!lua_istable(L, 2) && !lua_isuserdata(L, 2))
      dsl_error(L, fname, "argument #2 must be an array of values or a table of series (got %s)", luaL_typename(L, 2));
    if (luaL_len(L, 2) > 0 || lua_isuserdata(L, 2)) {
      size_t nv;
      values = push_numbers(L, 2, fname, "argument #2 (values)", &nv);
      if (nv != ncat) dsl_error(L, fname, "%zu categories but %zu values", ncat, nv);
    } else {
      /* grouped: series name -> array, in opts.series order or sorted */
      int order;
      if (opts && dsl_push_field(L, opts, "series") != LUA_TNIL) {
        order = lua_gettop(L);
      } else {
        if (opts) lua_pop(L, 1);
        push_sorted_keys(L, 2, fname, "argument #2");
        order = lua_gettop(L);
      }
      sers = push_names(L, order, fname, "series", &nser);
      if (nser == 0) dsl_error(L, fname, "argument #2 has no series");
      values = lua_newuserdatauv(L, sizeof *values * ncat * nser, 0);
      for (size_t s = 0; s < nser; s++) {
        lua_getfield(L, 2, sers[s]);                            /* arr */
        if (lua_isnil(L, -1)) dsl_error(L, fname, "no series '%s' in argument #2", sers[s]);
        char what[128];
        snprintf(what, sizeof what, "series '%s'", sers[s]);
        size_t nv;
        double *v = push_numbers(L, -1, fname, what, &nv);
        if (nv != ncat) dsl_error(L, fname, "series '%s' has %zu values for %zu categories", sers[s], nv, ncat);
        memcpy(values + s * ncat, v, ncat * sizeof *v);
        lua_pop(L, 2);
      }
    }
  }
  if (opts && dsl_push_field(L, opts, "err") != LUA_TNIL) {     /* err */
    int e = lua_gettop(L);
    errs = lua_newuserdatauv(L, sizeof *errs * ncat * nser, 0);
    for (size_t s = 0; s < nser; s++) {
      if (sers) {
        lua_getfield(L, e, sers[s]);
        if (lua_isnil(L, -1)) dsl_error(L, fname, "field 'err' has no series '%s'", sers[s]);
      } else {
        lua_pushvalue(L, e);
      }
      size_t nv;
      double *v = push_numbers(L, -1, fname, "field 'err'", &nv);
      if (nv != ncat) dsl_error(L, fname, "field 'err' has %zu values for %zu categories", nv, ncat);
      memcpy(errs + s * ncat, v, ncat * sizeof *v);
      lua_pop(L, 2);
    }
  } else if (opts) {
    lua_pop(L, 1);
  }
  plot_figure *f = figure_from_opts(L, opts, fname, 0, 0);
  ds_error err = { 0 };
  raise_if(L, fname, plot_bars(f, cats, ncat, sers, nser, values, errs, &err), &err);
  labels_from_opts(L, f, opts, fname);
  return 1;
}

/* plot.pareto(names, effects, { significance = 0.9 }) | plot.pareto({ A = 0.8, B = -2.4 }, opts) */
static int l_plot_pareto(lua_State *L) {
  const char *fname = "plot.pareto";
  static const char *const known[] = { "title", "width", "height", "ylabel", "xlabel", "significance", "cumulative", NULL };
  size_t n;
  const char **names;
  double *eff;
  int opts;
  luaL_checkstack(L, 30, fname);
  if (is_map(L, 1)) {
    opts = opt_index(L, 2);
    check_opts(L, opts, fname, known);
    push_sorted_keys(L, 1, fname, "argument #1");
    names = push_names(L, -1, fname, "keys", &n);
    eff = lua_newuserdatauv(L, sizeof *eff * (n ? n : 1), 0);
    for (size_t i = 0; i < n; i++) {
      lua_getfield(L, 1, names[i]);
      if (lua_type(L, -1) != LUA_TNUMBER) dsl_error(L, fname, "effect '%s' must be a number (got %s)", names[i], luaL_typename(L, -1));
      eff[i] = lua_tonumber(L, -1);
      lua_pop(L, 1);
    }
  } else {
    opts = opt_index(L, 3);
    check_opts(L, opts, fname, known);
    names = push_names(L, 1, fname, "argument #1 (effect names)", &n);
    size_t ne;
    eff = push_numbers(L, 2, fname, "argument #2 (effects)", &ne);
    if (ne != n) dsl_error(L, fname, "%zu names but %zu effects", n, ne);
  }
  if (n == 0) dsl_error(L, fname, "no effects to plot");
  double sig = opts ? dsl_get_number(L, opts, fname, "significance", NAN, DSL_ALLOW_NAN, NULL) : NAN;
  if (!isnan(sig) && !(sig > 0 && isfinite(sig)))
    dsl_error(L, fname, "field 'significance' must be a positive number (got %g)", sig);
  int cum = opts ? dsl_get_boolean(L, opts, fname, "cumulative", 1) : 1;
  plot_figure *f = figure_from_opts(L, opts, fname, 0, 0);
  ds_error err = { 0 };
  raise_if(L, fname, plot_pareto(f, names, eff, n, sig, cum, &err), &err);
  labels_from_opts(L, f, opts, fname);
  return 1;
}

/* Reads {lo, hi} at opts.field. */
static void get_range(lua_State *L, int opts, const char *fname, const char *field, double *lo, double *hi) {
  int t = dsl_push_field(L, opts, field);
  if (t != LUA_TTABLE) dsl_error(L, fname, "field '%s' must be a range { lo, hi } (got %s)", field, luaL_typename(L, -1));
  lua_geti(L, -1, 1);
  lua_geti(L, -2, 2);
  if (lua_type(L, -2) != LUA_TNUMBER || lua_type(L, -1) != LUA_TNUMBER)
    dsl_error(L, fname, "field '%s' must be a range { lo, hi } of numbers", field);
  *lo = lua_tonumber(L, -2);
  *hi = lua_tonumber(L, -1);
  lua_pop(L, 3);
  if (!(*hi > *lo) || !isfinite(*lo) || !isfinite(*hi))
    dsl_error(L, fname, "field '%s' must be an increasing range (got { %g, %g })", field, *lo, *hi);
}

/* plot.surface(fn, { x = {lo, hi}, y = {lo, hi}, n = 41, points = ... }) |
** plot.surface({ x = {...}, y = {...}, z = { row1, row2, ... } }, opts) */
static int l_plot_surface(lua_State *L) {
  const char *fname = "plot.surface";
  static const char *const known[] = { "title", "width", "height", "x", "y", "n", "points", "factors", "xlabel",
                                       "ylabel", "zlabel", "contours", "xunit", "yunit", NULL };
  int opts = opt_index(L, 2);
  check_opts(L, opts, fname, known);
  luaL_checkstack(L, 40, fname);
  size_t nx, ny;
  double *x, *y, *z;
  if (lua_isfunction(L, 1)) {
    if (!opts) dsl_error(L, fname, "a surface function needs the ranges: plot.surface(fn, { x = {lo, hi}, y = {lo, hi} })");
    double x0, x1, y0, y1;
    get_range(L, opts, fname, "x", &x0, &x1);
    get_range(L, opts, fname, "y", &y0, &y1);
    lua_Integer g = dsl_get_integer(L, opts, fname, "n", 41, DSL_POSITIVE);
    if (g < 2 || g > 400) dsl_error(L, fname, "field 'n' must be between 2 and 400 grid points (got %lld)", (long long)g);
    nx = ny = (size_t)g;
    x = lua_newuserdatauv(L, sizeof *x * nx, 0);
    y = lua_newuserdatauv(L, sizeof *y * ny, 0);
    z = lua_newuserdatauv(L, sizeof *z * nx * ny, 0);
    for (size_t i = 0; i < nx; i++) x[i] = x0 + (x1 - x0) * (double)i / (double)(nx - 1);
    for (size_t j = 0; j < ny; j++) y[j] = y0 + (y1 - y0) * (double)j / (double)(ny - 1);
    for (size_t j = 0; j < ny; j++)
      for (size_t i = 0; i < nx; i++) {
        lua_pushvalue(L, 1);
        lua_pushnumber(L, x[i]);
        lua_pushnumber(L, y[j]);
        lua_call(L, 2, 1);                                      /* z */
        if (lua_type(L, -1) != LUA_TNUMBER)
          dsl_error(L, fname, "the surface function returned %s at (%g, %g); it must return a number",
                    luaL_typename(L, -1), x[i], y[j]);
        z[j * nx + i] = lua_tonumber(L, -1);
        lua_pop(L, 1);
      }
  } else if (lua_istable(L, 1)) {
    lua_getfield(L, 1, "x");
    x = push_numbers(L, -1, fname, "field 'x'", &nx);
    lua_getfield(L, 1, "y");
    y = push_numbers(L, -1, fname, "field 'y'", &ny);
    lua_getfield(L, 1, "z");                                    /* z rows */
    int zi = lua_gettop(L);
    if (!lua_istable(L, zi)) dsl_error(L, fname, "field 'z' must be an array of rows, z[j][i] at (x[i], y[j])");
    if ((size_t)luaL_len(L, zi) != ny) dsl_error(L, fname, "field 'z' has %lld rows but y has %zu values", (long long)luaL_len(L, zi), ny);
    z = lua_newuserdatauv(L, sizeof *z * (nx * ny > 0 ? nx * ny : 1), 0);
    for (size_t j = 0; j < ny; j++) {
      lua_geti(L, zi, (lua_Integer)j + 1);
      char what[64];
      snprintf(what, sizeof what, "row %zu of field 'z'", j + 1);
      size_t m;
      double *row = push_numbers(L, -1, fname, what, &m);
      if (m != nx) dsl_error(L, fname, "%s has %zu values but x has %zu", what, m, nx);
      memcpy(z + j * nx, row, nx * sizeof *row);
      lua_pop(L, 2);
    }
  } else {
    dsl_error(L, fname, "argument #1 must be a function f(x, y) or a grid { x = ..., y = ..., z = ... } (got %s)",
              luaL_typename(L, 1));
  }
  const char *xu = NULL, *yu = NULL;
  double xs = unit_scale(L, opts, fname, "xunit", &xu), ys = unit_scale(L, opts, fname, "yunit", &yu);
  scale_values(x, nx, xs);
  scale_values(y, ny, ys);
  /* design points */
  double *px = NULL, *py = NULL;
  size_t np = 0;
  if (opts && dsl_push_field(L, opts, "points") != LUA_TNIL) {  /* pts */
    int pi = lua_gettop(L);
    if (has_field(L, pi, "x") && has_field(L, pi, "y")) {
      size_t n2;
      lua_getfield(L, pi, "x");
      px = push_numbers(L, -1, fname, "field 'points.x'", &np);
      lua_getfield(L, pi, "y");
      py = push_numbers(L, -1, fname, "field 'points.y'", &n2);
      if (n2 != np) dsl_error(L, fname, "points.x and points.y differ in length (%zu and %zu)", np, n2);
    } else {
      /* an array of rows: {x, y} pairs, or design runs named by opts.factors */
      const char *fx = NULL, *fy = NULL;
      if (dsl_push_field(L, opts, "factors") == LUA_TTABLE) {
        lua_geti(L, -1, 1);
        lua_geti(L, -2, 2);
        if (lua_type(L, -2) != LUA_TSTRING || lua_type(L, -1) != LUA_TSTRING)
          dsl_error(L, fname, "field 'factors' must name two factors, e.g. { \"mean_alpha\", \"frequency\" }");
        fx = lua_tostring(L, -2);
        fy = lua_tostring(L, -1);                               /* anchored by the table */
        lua_pop(L, 2);
      }
      lua_pop(L, 1);
      if (lua_type(L, pi) != LUA_TTABLE && lua_type(L, pi) != LUA_TUSERDATA)
        dsl_error(L, fname, "field 'points' must be { x = ..., y = ... } or an array of points (got %s)", luaL_typename(L, pi));
      lua_Integer len = luaL_len(L, pi);
      np = (size_t)(len > 0 ? len : 0);
      px = lua_newuserdatauv(L, sizeof *px * (np ? np : 1), 0);
      py = lua_newuserdatauv(L, sizeof *py * (np ? np : 1), 0);
      for (size_t i = 0; i < np; i++) {
        lua_geti(L, pi, (lua_Integer)i + 1);                    /* row */
        if (fx) {
          lua_getfield(L, -1, fx);
          lua_getfield(L, -2, fy);
        } else {
          lua_geti(L, -1, 1);
          lua_geti(L, -2, 2);
        }
        if (lua_type(L, -2) != LUA_TNUMBER || lua_type(L, -1) != LUA_TNUMBER)
          dsl_error(L, fname, "point %zu needs two numbers%s", i + 1, fx ? " named by 'factors'" : " {x, y}");
        px[i] = lua_tonumber(L, -2);
        py[i] = lua_tonumber(L, -1);
        lua_pop(L, 3);
      }
    }
    scale_values(px, np, xs);
    scale_values(py, np, ys);
  } else if (opts) {
    lua_pop(L, 1);
  }
  int contours = opts ? (int)dsl_get_integer(L, opts, fname, "contours", 8, DSL_NONNEGATIVE) : 8;
  const char *zlabel = opts ? dsl_get_string(L, opts, fname, "zlabel", NULL, 0) : NULL;
  plot_figure *f = figure_from_opts(L, opts, fname, 0, 480);
  ds_error err = { 0 };
  raise_if(L, fname, plot_surface(f, x, nx, y, ny, z, zlabel, contours, px, py, np, &err), &err);
  if (opts) {
    const char *xl = dsl_get_string(L, opts, fname, "xlabel", NULL, 0);
    const char *yl = dsl_get_string(L, opts, fname, "ylabel", NULL, 0);
    int fig = lua_gettop(L);
    if (xl) plot_set_xlabel(f, 0, push_label(L, xl, xu));
    if (yl) plot_set_ylabel(f, 0, push_label(L, yl, yu));
    lua_settop(L, fig);
  }
  return 1;
}

/* plot.new{ title =, width =, height =, panels = 2, xlabel =, ylabel = } */
static int l_plot_new(lua_State *L) {
  const char *fname = "plot.new";
  static const char *const known[] = { "title", "width", "height", "panels", "xlabel", "ylabel", "share_x", NULL };
  int opts = opt_index(L, 1);
  check_opts(L, opts, fname, known);
  lua_Integer np = opts ? dsl_get_integer(L, opts, fname, "panels", 1, DSL_POSITIVE) : 1;
  if (np > PLOT_MAX_PANELS) dsl_error(L, fname, "field 'panels' must be at most %d (got %lld)", PLOT_MAX_PANELS, (long long)np);
  plot_figure *f = figure_from_opts(L, opts, fname, 0, 0);
  for (lua_Integer i = 1; i < np; i++) plot_add_panel(f, 1);
  plot_set_kind(f, "figure");
  if (np > 1) plot_share_x(f, opts ? dsl_get_boolean(L, opts, fname, "share_x", 1) : 1);
  labels_from_opts(L, f, opts, fname);
  return 1;
}

/* -------------------------------------------------------------- methods */

static int l_figure_svg(lua_State *L) {
  plot_figure *f = check_figure(L, 1, "fig:svg");
  ds_buf b;
  ds_buf_init(&b);
  ds_error err = { 0 };
  ds_status st = plot_svg(f, 0, &b, &err);
  if (st != DS_OK) {
    ds_buf_free(&b);
    dsl_raise(L, "fig:svg", &err);
  }
  lua_pushlstring(L, b.data, b.len);
  ds_buf_free(&b);
  return 1;
}

static int l_figure_save(lua_State *L) {
  plot_figure *f = check_figure(L, 1, "fig:save");
  const char *path = dsl_check_string_arg(L, 2, "fig:save", "file name");
  ds_error err = { 0 };
  if (plot_save(f, path, &err) != DS_OK) dsl_raise(L, "fig:save", &err);
  lua_settop(L, 1);
  return 1;
}

static int get_panel(lua_State *L, int opts, plot_figure *f, const char *fname) {
  if (!opts) return 0;
  lua_Integer p = dsl_get_integer(L, opts, fname, "panel", 1, DSL_POSITIVE);
  if (p > plot_panel_count(f))
    dsl_error(L, fname, "field 'panel' is %lld but the figure has %d panel%s", (long long)p, plot_panel_count(f),
              plot_panel_count(f) == 1 ? "" : "s");
  return (int)p - 1;
}

/* Colours go into attributes: only "#rgb", "#rrggbb" or a CSS name. */
static void apply_style(lua_State *L, int opts, plot_series *s, const char *fname) {
  if (!opts || !s) return;
  const char *c = dsl_get_string(L, opts, fname, "color", NULL, 0);
  if (c) {
    size_t n = strlen(c);
    int ok = n > 0 && n < sizeof s->color;
    if (ok && c[0] == '#') {
      ok = n == 4 || n == 7;
      for (size_t i = 1; i < n && ok; i++)
        ok = (c[i] >= '0' && c[i] <= '9') || (c[i] >= 'a' && c[i] <= 'f') || (c[i] >= 'A' && c[i] <= 'F');
    } else {
      for (size_t i = 0; i < n && ok; i++) ok = (c[i] >= 'a' && c[i] <= 'z') || (c[i] >= 'A' && c[i] <= 'Z');
    }
    if (!ok) dsl_error(L, fname, "field 'color' must be \"#rrggbb\", \"#rgb\" or a colour name like \"black\" (got '%s')", c);
    snprintf(s->color, sizeof s->color, "%s", c);
  }
  static const char *const dashes[] = { "solid", "dashed", "dotted", NULL };
  s->dash = dsl_get_option(L, opts, fname, "dash", dashes, s->dash);
  s->width = dsl_get_number_range(L, opts, fname, "width", s->width, DSL_POSITIVE, NULL, 0, 20);
  s->opacity = dsl_get_number_range(L, opts, fname, "opacity", s->opacity, 0, NULL, 0, 1);
  static const char *const markers[] = { "circle", "square", "diamond", "triangle", NULL };
  s->marker = dsl_get_option(L, opts, fname, "marker", markers, s->marker);
  s->marker_size = dsl_get_number_range(L, opts, fname, "size", s->marker_size, DSL_POSITIVE, NULL, 0, 30);
  s->y2 = dsl_get_boolean(L, opts, fname, "y2", s->y2);
}

static const char *const series_known[] = { "label", "color", "dash", "width", "opacity", "marker", "size",
                                            "panel", "y2", NULL };

static int fig_xy(lua_State *L, int points) {
  const char *fname = points ? "fig:points" : "fig:line";
  plot_figure *f = check_figure(L, 1, fname);
  int opts = opt_index(L, 4);
  check_opts(L, opts, fname, series_known);
  size_t n, ny;
  double *x = push_numbers(L, 2, fname, "argument #2 (x)", &n);
  double *y = push_numbers(L, 3, fname, "argument #3 (y)", &ny);
  if (n != ny) dsl_error(L, fname, "x and y must have the same length (got %zu and %zu)", n, ny);
  int panel = get_panel(L, opts, f, fname);
  const char *label = opts ? dsl_get_string(L, opts, fname, "label", NULL, 0) : NULL;
  plot_series *s = points ? plot_points(f, panel, x, y, n, label) : plot_line(f, panel, x, y, n, label);
  if (!s) dsl_error(L, fname, "out of memory adding a series");
  apply_style(L, opts, s, fname);
  lua_settop(L, 1);
  return 1;
}

static int l_figure_line(lua_State *L) { return fig_xy(L, 0); }
static int l_figure_points(lua_State *L) { return fig_xy(L, 1); }

static int fig_refline(lua_State *L, int vertical) {
  const char *fname = vertical ? "fig:vline" : "fig:hline";
  plot_figure *f = check_figure(L, 1, fname);
  double v = dsl_check_number_arg(L, 2, fname, vertical ? "x" : "y");
  if (!isfinite(v)) dsl_error(L, fname, "argument #2 must be finite (got %g)", v);
  int opts = opt_index(L, 3);
  check_opts(L, opts, fname, series_known);
  int panel = get_panel(L, opts, f, fname);
  const char *label = opts ? dsl_get_string(L, opts, fname, "label", NULL, 0) : NULL;
  plot_series *s = vertical ? plot_vline(f, panel, v, label) : plot_hline(f, panel, v, label);
  if (!s) dsl_error(L, fname, "out of memory adding a line");
  apply_style(L, opts, s, fname);
  lua_settop(L, 1);
  return 1;
}

static int l_figure_hline(lua_State *L) { return fig_refline(L, 0); }
static int l_figure_vline(lua_State *L) { return fig_refline(L, 1); }

/* fig:set{ title =, xlabel =, ylabel =, y2label =, xlim = {lo, hi}, ylim =, ylog =, legend =, panel = } */
static int l_figure_set(lua_State *L) {
  const char *fname = "fig:set";
  static const char *const known[] = { "title", "xlabel", "ylabel", "y2label", "xlim", "ylim", "y2lim", "ylog",
                                       "legend", "panel", NULL };
  plot_figure *f = check_figure(L, 1, fname);
  dsl_check_table(L, 2, fname);
  dsl_check_known_fields(L, 2, fname, known);
  int p = get_panel(L, 2, f, fname);
  const char *s;
  if ((s = dsl_get_string(L, 2, fname, "title", NULL, 0))) plot_set_title(f, s);
  if ((s = dsl_get_string(L, 2, fname, "xlabel", NULL, 0))) plot_set_xlabel(f, p, s);
  if ((s = dsl_get_string(L, 2, fname, "ylabel", NULL, 0))) plot_set_ylabel(f, p, s);
  if ((s = dsl_get_string(L, 2, fname, "y2label", NULL, 0))) plot_set_y2label(f, p, s);
  double lo, hi;
  if (dsl_has_field(L, 2, "xlim")) {
    get_range(L, 2, fname, "xlim", &lo, &hi);
    plot_set_xlim(f, p, lo, hi);
  }
  if (dsl_has_field(L, 2, "ylim")) {
    get_range(L, 2, fname, "ylim", &lo, &hi);
    plot_set_ylim(f, p, lo, hi);
  }
  if (dsl_has_field(L, 2, "y2lim")) {
    get_range(L, 2, fname, "y2lim", &lo, &hi);
    plot_set_y2lim(f, p, lo, hi);
  }
  if (dsl_has_field(L, 2, "ylog")) plot_set_ylog(f, p, dsl_get_boolean(L, 2, fname, "ylog", 0));
  if (dsl_has_field(L, 2, "legend")) plot_set_legend(f, p, dsl_get_boolean(L, 2, fname, "legend", 1));
  lua_settop(L, 1);
  return 1;
}

int dsl_open_plot(lua_State *L) {
  static const luaL_Reg methods[] = { { "svg", l_figure_svg },     { "save", l_figure_save },   { "line", l_figure_line },
                                      { "points", l_figure_points }, { "hline", l_figure_hline }, { "vline", l_figure_vline },
                                      { "set", l_figure_set },     { NULL, NULL } };
  static const luaL_Reg meta[] = { { "__gc", l_figure_gc }, { "__tostring", l_figure_tostring }, { NULL, NULL } };
  dsl_new_class(L, DSL_FIGURE, methods, meta);
  static const luaL_Reg funcs[] = { { "time", l_plot_time },         { "smoothing", l_plot_smoothing }, { "spectrum", l_plot_spectrum },
                                    { "histogram", l_plot_histogram }, { "scatter", l_plot_scatter },     { "bars", l_plot_bars },
                                    { "pareto", l_plot_pareto },     { "surface", l_plot_surface },     { "new", l_plot_new },
                                    { NULL, NULL } };
  luaL_newlib(L, funcs);                                        /* plot */
  lua_setglobal(L, "plot");                                     /* (empty) */
  return 0;
}
