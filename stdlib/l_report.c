/*
** l_report.c — the `report` module's C half: report.new{ title = ... } and
** the report object (class dynstab.report) with r:text, r:table_rows,
** r:figure, r:code, r:output, r:error, r:stamp, r:html and r:save. The
** Lua half (stdlib/lua/report.lua) adds r:table (turning estimates,
** summaries and plain tables into rows) and the literate-script driver
** report.literate, which uses the line hook kept here in the registry
** under "dynstab.literate" (C, because it runs on every line the script
** executes).
*/
#include <lauxlib.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "l_plot.h"
#include "report.h"

#define DSL_REPORT "dynstab.report"

typedef struct l_report {
  rpt_report *r;
} l_report;

static rpt_report *check_report(lua_State *L, int idx, const char *fname) {
  l_report *u = dsl_check_object(L, idx, DSL_REPORT, fname, "a report");
  if (!u->r) dsl_error(L, fname, "the report has been closed");
  return u->r;
}

static void raise_if(lua_State *L, const char *fname, ds_status st, const ds_error *err) {
  if (st != DS_OK) dsl_raise(L, fname, err);
}

/* report.new{ title = "..." } */
static int l_report_new(lua_State *L) {
  const char *fname = "report.new";
  static const char *const known[] = { "title", NULL };
  const char *title = NULL;
  if (!lua_isnoneornil(L, 1)) {
    dsl_check_table(L, 1, fname);
    dsl_check_known_fields(L, 1, fname, known);
    title = dsl_get_string(L, 1, fname, "title", NULL, 0);
  }
  l_report *u = lua_newuserdatauv(L, sizeof *u, 0);   /* r */
  u->r = NULL;
  luaL_setmetatable(L, DSL_REPORT);
  u->r = rpt_new(title);
  if (!u->r) dsl_error(L, fname, "out of memory creating a report");
  return 1;
}

static int l_report_gc(lua_State *L) {
  l_report *u = luaL_checkudata(L, 1, DSL_REPORT);
  rpt_free(u->r);
  u->r = NULL;
  return 0;
}

static int l_report_tostring(lua_State *L) {
  l_report *u = luaL_checkudata(L, 1, DSL_REPORT);
  if (!u->r) {
    lua_pushliteral(L, "report (closed)");
    return 1;
  }
  size_t nb = rpt_block_count(u->r), nf = rpt_figure_count(u->r);
  lua_pushfstring(L, "report \"%s\" (%d block%s, %d figure%s)", rpt_title(u->r), (int)nb, nb == 1 ? "" : "s", (int)nf,
                  nf == 1 ? "" : "s");
  return 1;
}

static int add_string_block(lua_State *L, const char *fname,
                            ds_status (*add)(rpt_report *, const char *, ds_error *)) {
  rpt_report *r = check_report(L, 1, fname);
  const char *s = dsl_check_string_arg(L, 2, fname, "text");
  ds_error err = { 0 };
  raise_if(L, fname, add(r, s, &err), &err);
  lua_settop(L, 1);
  return 1;
}

static int l_report_text(lua_State *L) { return add_string_block(L, "r:text", rpt_text); }
static int l_report_output(lua_State *L) { return add_string_block(L, "r:output", rpt_output); }
static int l_report_error(lua_State *L) { return add_string_block(L, "r:error", rpt_error); }

/* r:code(text [, lang [, { not_run = true }]]) */
static int l_report_code(lua_State *L) {
  const char *fname = "r:code";
  rpt_report *r = check_report(L, 1, fname);
  const char *s = dsl_check_string_arg(L, 2, fname, "code");
  const char *lang = lua_isnoneornil(L, 3) ? "lua" : dsl_check_string_arg(L, 3, fname, "language");
  int flags = 0;
  if (!lua_isnoneornil(L, 4)) {
    static const char *const known[] = { "not_run", NULL };
    dsl_check_table(L, 4, fname);
    dsl_check_known_fields(L, 4, fname, known);
    if (dsl_get_boolean(L, 4, fname, "not_run", 0)) flags |= RPT_CODE_NOT_RUN;
  }
  ds_error err = { 0 };
  raise_if(L, fname, rpt_code(r, s, lang, flags, &err), &err);
  lua_settop(L, 1);
  return 1;
}

/* r:figure(fig_or_svg, { caption = "..." }) */
static int l_report_figure(lua_State *L) {
  const char *fname = "r:figure";
  rpt_report *r = check_report(L, 1, fname);
  const char *caption = NULL;
  if (!lua_isnoneornil(L, 3)) {
    static const char *const known[] = { "caption", NULL };
    dsl_check_table(L, 3, fname);
    dsl_check_known_fields(L, 3, fname, known);
    caption = dsl_get_string(L, 3, fname, "caption", NULL, 0);
  }
  ds_error err = { 0 };
  plot_figure *f = dsl_test_figure(L, 2);
  if (f) {
    ds_buf b;
    ds_buf_init(&b);
    ds_status st = plot_svg(f, 0, &b, &err);
    if (st == DS_OK) st = rpt_figure(r, b.data, caption, &err);
    ds_buf_free(&b);
    raise_if(L, fname, st, &err);
  } else if (lua_type(L, 2) == LUA_TSTRING) {
    raise_if(L, fname, rpt_figure(r, lua_tostring(L, 2), caption, &err), &err);
  } else {
    const char *got = luaL_typename(L, 2);
    if (luaL_getmetafield(L, 2, "__name") == LUA_TSTRING) got = lua_tostring(L, -1);
    dsl_error(L, fname, "argument #2 must be a figure (from plot.*) or SVG text (got %s)", got);
  }
  lua_settop(L, 1);
  return 1;
}

/* One table cell from the Lua value at idx: numbers, strings, booleans,
** nil, and anything with a numeric `value` (and optional `std_error`),
** such as an estimate's parameter table. Text is left on the stack. */
static rpt_cell to_cell(lua_State *L, int idx) {
  idx = lua_absindex(L, idx);
  rpt_cell c = { RPT_CELL_EMPTY, NULL, 0, 0 };
  switch (lua_type(L, idx)) {
  case LUA_TNIL: break;
  case LUA_TNUMBER:
    c.kind = RPT_CELL_NUMBER;
    c.value = lua_tonumber(L, idx);
    break;
  case LUA_TSTRING:
    c.kind = RPT_CELL_TEXT;
    c.text = lua_tostring(L, idx);
    break;
  case LUA_TBOOLEAN:
    c.kind = RPT_CELL_TEXT;
    c.text = lua_toboolean(L, idx) ? "true" : "false";
    break;
  default: {
    int has_value = 0;
    if (lua_istable(L, idx) || luaL_getmetafield(L, idx, "__index") != LUA_TNIL) {
      if (!lua_istable(L, idx)) lua_pop(L, 1);
      if (lua_getfield(L, idx, "value") == LUA_TNUMBER) { /* v */
        has_value = 1;
        c.kind = RPT_CELL_NUMBER;
        c.value = lua_tonumber(L, -1);
        if (lua_getfield(L, idx, "std_error") == LUA_TNUMBER) { /* v se */
          c.kind = RPT_CELL_UNCERTAIN;
          c.unc = lua_tonumber(L, -1);
        }
        lua_pop(L, 1);                                 /* v */
      }
      lua_pop(L, 1);                                   /* (empty) */
    }
    if (!has_value) {
      c.kind = RPT_CELL_TEXT;
      c.text = luaL_tolstring(L, idx, NULL);           /* text (stays: anchors the string) */
    }
  }
  }
  return c;
}

/* r:table_rows(header, rows, { caption = "..." }): header an array of
** column names, rows an array of arrays of cells. */
static int l_report_table_rows(lua_State *L) {
  const char *fname = "r:table_rows";
  rpt_report *r = check_report(L, 1, fname);
  if (!lua_istable(L, 2)) dsl_error(L, fname, "argument #2 (header) must be an array of column names (got %s)", luaL_typename(L, 2));
  if (!lua_istable(L, 3)) dsl_error(L, fname, "argument #3 (rows) must be an array of rows (got %s)", luaL_typename(L, 3));
  const char *caption = NULL;
  if (!lua_isnoneornil(L, 4)) {
    static const char *const known[] = { "caption", NULL };
    dsl_check_table(L, 4, fname);
    dsl_check_known_fields(L, 4, fname, known);
    caption = dsl_get_string(L, 4, fname, "caption", NULL, 0);
  }
  lua_Integer ncol = luaL_len(L, 2), nrow = luaL_len(L, 3);
  if (ncol <= 0) dsl_error(L, fname, "the header names no column");
  if (ncol > 200) dsl_error(L, fname, "%lld columns is too many for a report table (at most 200)", (long long)ncol);
  const char **hdr = lua_newuserdatauv(L, sizeof *hdr * (size_t)ncol, 0);
  for (lua_Integer c = 1; c <= ncol; c++) {
    lua_geti(L, 2, c);                                 /* name */
    if (lua_type(L, -1) != LUA_TSTRING && lua_type(L, -1) != LUA_TNUMBER)
      dsl_error(L, fname, "header element %lld must be a column name (got %s)", (long long)c, luaL_typename(L, -1));
    hdr[c - 1] = lua_tostring(L, -1);                  /* left on the stack: anchored */
  }
  rpt_cell *cells = lua_newuserdatauv(L, sizeof *cells * (size_t)(ncol * (nrow > 0 ? nrow : 1)), 0);
  lua_newtable(L);                                     /* ... cells anchor */
  int anchor = lua_gettop(L), a = 0;
  for (lua_Integer i = 1; i <= nrow; i++) {
    lua_geti(L, 3, i);                                 /* ... anchor row */
    int row = lua_gettop(L);
    if (!lua_istable(L, row)) dsl_error(L, fname, "row %lld must be an array of cells (got %s)", (long long)i, luaL_typename(L, row));
    if (luaL_len(L, row) > ncol)
      dsl_error(L, fname, "row %lld has %lld cells but the header has %lld columns", (long long)i, (long long)luaL_len(L, row), (long long)ncol);
    for (lua_Integer c = 1; c <= ncol; c++) {
      lua_geti(L, row, c);                             /* ... row cell */
      cells[(i - 1) * ncol + (c - 1)] = to_cell(L, -1); /* ... row cell [text] */
      /* strings are anchored in the anchor table so rows can be dropped */
      lua_pushvalue(L, -1);
      lua_rawseti(L, anchor, ++a);
      lua_settop(L, row);                              /* ... anchor row */
    }
    lua_pop(L, 1);                                     /* ... anchor */
  }
  ds_error err = { 0 };
  raise_if(L, fname, rpt_table(r, hdr, (size_t)ncol, cells, (size_t)nrow, caption, &err), &err);
  lua_settop(L, 1);
  return 1;
}

/* Converts the Lua value at idx to the text of a seed or note. */
static const char *stamp_text(lua_State *L, int idx) {
  if (lua_type(L, idx) == LUA_TNUMBER && lua_isinteger(L, idx)) return lua_pushfstring(L, "%I", lua_tointeger(L, idx));
  return luaL_tolstring(L, idx, NULL);
}

typedef struct kvp {
  const char *k, *v;
} kvp;

static int cmp_kvp(const void *a, const void *b) { return strcmp(((const kvp *)a)->k, ((const kvp *)b)->k); }

/* Adds the pairs of the table at idx through add, sorted by key so the
** stamp reads the same every run (array entries are named "1", "2", ...).
** A plain value is one entry named `field`. */
static void stamp_pairs(lua_State *L, rpt_report *r, int idx, const char *fname, const char *field,
                        ds_status (*add)(rpt_report *, const char *, const char *, ds_error *)) {
  idx = lua_absindex(L, idx);
  ds_error err = { 0 };
  if (lua_type(L, idx) != LUA_TTABLE) {
    const char *v = stamp_text(L, idx);                /* text */
    raise_if(L, fname, add(r, field, v, &err), &err);
    lua_pop(L, 1);
    return;
  }
  size_t n = 0;
  lua_pushnil(L);
  while (lua_next(L, idx)) {                           /* key value */
    n++;
    lua_pop(L, 1);                                     /* key */
  }
  lua_newtable(L);                                     /* anchor: keeps the texts alive */
  int anchor = lua_gettop(L);
  kvp *p = lua_newuserdatauv(L, sizeof *p * (n ? n : 1), 0); /* anchor buf */
  size_t i = 0;
  int a = 0;
  lua_pushnil(L);
  while (lua_next(L, idx) && i < n) {                  /* anchor buf key value */
    p[i].k = stamp_text(L, -2);                        /* ... key value ktext */
    lua_rawseti(L, anchor, ++a);                       /* ... key value */
    p[i].v = stamp_text(L, -1);                        /* ... key value vtext */
    lua_rawseti(L, anchor, ++a);                       /* ... key value */
    i++;
    lua_pop(L, 1);                                     /* anchor buf key */
  }
  qsort(p, i, sizeof *p, cmp_kvp);
  for (size_t k = 0; k < i; k++) raise_if(L, fname, add(r, p[k].k, p[k].v, &err), &err);
  lua_settop(L, anchor - 1);
}

/* r:stamp{ seeds = { campaign = 2026 }, script = "study.lua", notes = { runs = 250 } } */
static int l_report_stamp(lua_State *L) {
  const char *fname = "r:stamp";
  static const char *const known[] = { "seeds", "seed", "script", "notes", NULL };
  rpt_report *r = check_report(L, 1, fname);
  dsl_check_table(L, 2, fname);
  dsl_check_known_fields(L, 2, fname, known);
  ds_error err = { 0 };
  const char *script = dsl_get_string(L, 2, fname, "script", NULL, 0);
  if (script) raise_if(L, fname, rpt_stamp_script(r, script, &err), &err);
  if (dsl_push_field(L, 2, "seed") != LUA_TNIL) stamp_pairs(L, r, -1, fname, "seed", rpt_stamp_seed);
  lua_pop(L, 1);
  if (dsl_push_field(L, 2, "seeds") != LUA_TNIL) {
    if (!lua_istable(L, -1)) dsl_error(L, fname, "field 'seeds' must be a table such as { campaign = 2026 } (got %s)", luaL_typename(L, -1));
    stamp_pairs(L, r, -1, fname, "seeds", rpt_stamp_seed);
  }
  lua_pop(L, 1);
  if (dsl_push_field(L, 2, "notes") != LUA_TNIL) {
    if (!lua_istable(L, -1)) dsl_error(L, fname, "field 'notes' must be a table of key = value (got %s)", luaL_typename(L, -1));
    stamp_pairs(L, r, -1, fname, "notes", rpt_stamp_note);
  }
  lua_pop(L, 1);
  lua_settop(L, 1);
  return 1;
}

/* r:stamp_text(name, text): records the hash of a script already read. */
static int l_report_stamp_text(lua_State *L) {
  const char *fname = "r:stamp_text";
  rpt_report *r = check_report(L, 1, fname);
  const char *name = dsl_check_string_arg(L, 2, fname, "script name");
  size_t len;
  dsl_check_string_arg(L, 3, fname, "script text");
  const char *text = lua_tolstring(L, 3, &len);
  ds_error err = { 0 };
  raise_if(L, fname, rpt_stamp_script_text(r, name, text, len, &err), &err);
  lua_settop(L, 1);
  return 1;
}

static int l_report_html(lua_State *L) {
  rpt_report *r = check_report(L, 1, "r:html");
  ds_buf b;
  ds_buf_init(&b);
  ds_error err = { 0 };
  ds_status st = rpt_render_html(r, &b, &err);
  if (st != DS_OK) {
    ds_buf_free(&b);
    dsl_raise(L, "r:html", &err);
  }
  lua_pushlstring(L, b.data, b.len);
  ds_buf_free(&b);
  return 1;
}

static int l_report_save(lua_State *L) {
  rpt_report *r = check_report(L, 1, "r:save");
  const char *path = dsl_check_string_arg(L, 2, "r:save", "file name");
  ds_error err = { 0 };
  raise_if(L, "r:save", rpt_save(r, path, &err), &err);
  lua_settop(L, 2);
  return 1;
}

static int l_report_title(lua_State *L) {
  rpt_report *r = check_report(L, 1, "r:title");
  if (!lua_isnoneornil(L, 2)) rpt_set_title(r, dsl_check_string_arg(L, 2, "r:title", "title"));
  lua_pushstring(L, rpt_title(r));
  return 1;
}

/* ------------------------------------------------ literate line tracking */

/* Registry keys (addresses of constants: no mutable C state). */
static const char MAIN_KEY = 'm';
static const char LINE_KEY = 'l';

/* On every line event: when the line belongs to the script's main chunk,
** record it. A function defined early and called later reports the line of
** the call, which is the chunk its output belongs to. */
static void literate_hook(lua_State *L, lua_Debug *ar) {
  if (ar->event != LUA_HOOKLINE) return;
  if (!lua_getinfo(L, "f", ar)) return;                /* fn */
  lua_rawgetp(L, LUA_REGISTRYINDEX, &MAIN_KEY);        /* fn main */
  if (lua_rawequal(L, -1, -2)) {
    lua_pushinteger(L, ar->currentline);               /* fn main line */
    lua_rawsetp(L, LUA_REGISTRYINDEX, &LINE_KEY);      /* fn main */
  }
  lua_pop(L, 2);                                       /* (empty) */
}

static int l_literate_hook(lua_State *L) {
  if (lua_type(L, 1) != LUA_TFUNCTION)
    dsl_error(L, "report literate hook", "argument #1 must be a function (got %s)", luaL_typename(L, 1));
  lua_pushvalue(L, 1);
  lua_rawsetp(L, LUA_REGISTRYINDEX, &MAIN_KEY);
  lua_pushinteger(L, 0);
  lua_rawsetp(L, LUA_REGISTRYINDEX, &LINE_KEY);
  lua_sethook(L, literate_hook, LUA_MASKLINE, 0);
  return 0;
}

static int l_literate_unhook(lua_State *L) {
  lua_sethook(L, NULL, 0, 0);
  lua_pushnil(L);
  lua_rawsetp(L, LUA_REGISTRYINDEX, &MAIN_KEY);
  return 0;
}

static int l_literate_line(lua_State *L) {
  lua_rawgetp(L, LUA_REGISTRYINDEX, &LINE_KEY);
  if (lua_isnil(L, -1)) {
    lua_pop(L, 1);
    lua_pushinteger(L, 0);
  }
  return 1;
}

int dsl_open_report(lua_State *L) {
  static const luaL_Reg methods[] = { { "text", l_report_text },     { "table_rows", l_report_table_rows }, { "figure", l_report_figure },
                                      { "code", l_report_code },     { "output", l_report_output },         { "error", l_report_error },
                                      { "stamp", l_report_stamp },   { "stamp_text", l_report_stamp_text }, { "html", l_report_html },
                                      { "save", l_report_save },     { "title", l_report_title },           { NULL, NULL } };
  static const luaL_Reg meta[] = { { "__gc", l_report_gc }, { "__tostring", l_report_tostring }, { NULL, NULL } };
  dsl_new_class(L, DSL_REPORT, methods, meta);
  static const luaL_Reg funcs[] = { { "new", l_report_new }, { NULL, NULL } };
  luaL_newlib(L, funcs);                               /* report */
  lua_setglobal(L, "report");                          /* (empty) */
  static const luaL_Reg lit[] = { { "hook", l_literate_hook }, { "unhook", l_literate_unhook }, { "line", l_literate_line }, { NULL, NULL } };
  luaL_newlib(L, lit);                                 /* lit */
  lua_setfield(L, LUA_REGISTRYINDEX, "dynstab.literate"); /* (empty) */
  return 0;
}
