/*
** l_dynstab.c — the `dynstab` global table: facts about this build and the
** embedded reference documentation, for scripts, reports (reproducibility
** stamps) and the REPL. The Lua-side stdlib adds to the same table
** (pretty.lua: dynstab.pretty/format; help.lua: dynstab.doc and friends).
**
**   dynstab.version            "0.1.0"
**   dynstab.git                the git revision the binary was built from
**   dynstab.versions           { dynstab = ..., Lua = ..., SUNDIALS = ..., ... }
**   dynstab.reference(name)    text of docs/reference/<name>.md, or nil
**   dynstab.reference()        sorted array of the reference document names
**   dynstab.mpi                true when built with MPI support
**   dynstab.limits{ max_samples, max_bytes, max_runs }
**                              sets the size limits (ds_limits.h); returns them
**   dynstab.page(text)         shows text through $PAGER (or less -FRX) when
**                              stdout is a terminal and text is longer than
**                              the screen; true when it did (help() uses it)
*/
#include <lauxlib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "argcheck.h"
#include "dynstab_config.h"
#include "ds_limits.h"
#include "stdlib_registry.h"
#include "versions.h"

/* after argcheck.h: <signal.h> defines si_value, a parameter name there */
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <unistd.h>

/* dynstab.warnings(): the warnings given so far (dsl_warning), oldest first. */
static int l_dynstab_warnings(lua_State *L) {
  dsl_push_warnings(L);                            /* list */
  return 1;
}

static int l_dynstab_reference(lua_State *L) {
  if (lua_isnoneornil(L, 1)) {
    lua_newtable(L);                               /* names */
    lua_Integer n = 0;
    /* the build sorts the list (CMakeLists.txt), so the array is sorted */
    for (const dsl_embedded_file *f = dsl_reference_docs; f->name; f++) {
      lua_pushstring(L, f->name);                  /* names name */
      lua_rawseti(L, -2, ++n);                     /* names */
    }
    return 1;
  }
  const char *name = dsl_check_string_arg(L, 1, "dynstab.reference", "document name");
  const dsl_embedded_file *f = dsl_find_reference(name);
  if (!f) {
    lua_pushnil(L);                                /* nil */
    lua_pushfstring(L, "no reference document '%s'", name); /* nil msg */
    return 2;
  }
  lua_pushlstring(L, f->text, f->size);            /* text */
  return 1;
}

/* Rows text takes on a terminal `cols` wide (a long line wraps). */
static size_t screen_rows(const char *text, size_t len, size_t cols) {
  size_t rows = 0, col = 0;
  for (size_t i = 0; i < len; i++) {
    if (text[i] == '\n') {
      rows++;
      col = 0;
    } else if (((unsigned char)text[i] & 0xC0) != 0x80 && ++col > cols) { /* UTF-8 lead bytes only */
      rows++;
      col = 1;
    }
  }
  return rows + (col > 0);
}

/* dynstab.page(text) → true when text went to a pager, false when the
** caller should print it: stdout is not a terminal (a pipe, a file, a
** test), the text fits the screen, or the pager could not be run (exit
** 127: not found). Ctrl-C and a pager quitting early (SIGPIPE) belong to
** the pager while it runs; the REPL's handlers are back afterwards. */
static int l_dynstab_page(lua_State *L) {
  size_t len;
  dsl_check_string_arg(L, 1, "dynstab.page", "text");
  const char *text = lua_tolstring(L, 1, &len);
  struct winsize ws;
  size_t rows = 24, cols = 80;
  if (!isatty(STDOUT_FILENO)) {
    lua_pushboolean(L, 0);                         /* text false */
    return 1;
  }
  if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_row > 0 && ws.ws_col > 0) {
    rows = ws.ws_row;
    cols = ws.ws_col;
  }
  if (screen_rows(text, len, cols) < rows) {       /* the prompt needs a row too */
    lua_pushboolean(L, 0);                         /* text false */
    return 1;
  }
  const char *pager = getenv("PAGER");
  if (!pager || !*pager) pager = "less -FRX";
  fflush(stdout);
  struct sigaction ignore, old_int, old_pipe;
  memset(&ignore, 0, sizeof ignore);
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGINT, &ignore, &old_int);
  sigaction(SIGPIPE, &ignore, &old_pipe);
  int paged = 0;
  FILE *p = popen(pager, "w");
  if (p) {
    fwrite(text, 1, len, p);                       /* a short write: the pager quit, fine */
    if (len == 0 || text[len - 1] != '\n') fputc('\n', p);
    int status = pclose(p);
    paged = status != -1 && !(WIFEXITED(status) && WEXITSTATUS(status) == 127);
  }
  sigaction(SIGPIPE, &old_pipe, NULL);
  sigaction(SIGINT, &old_int, NULL);
  lua_pushboolean(L, paged);                       /* text paged */
  return 1;
}

/* dynstab.limits{ ... } sets any of the limits and returns them all;
** dynstab.limits() only returns them. */
static int l_dynstab_limits(lua_State *L) {
  static const char *fname = "dynstab.limits";
  static const char *const known[] = { "max_samples", "max_bytes", "max_runs", NULL };
  if (!lua_isnoneornil(L, 1)) {
    dsl_check_table(L, 1, fname);
    dsl_check_known_fields(L, 1, fname, known);
    ds_limits want;
    want.max_samples = dsl_get_number(L, 1, fname, "max_samples", NAN, DSL_POSITIVE, NULL);
    want.max_bytes = dsl_get_number(L, 1, fname, "max_bytes", NAN, DSL_POSITIVE, NULL);
    want.max_runs = dsl_get_number(L, 1, fname, "max_runs", NAN, DSL_POSITIVE, NULL);
    ds_error err;
    if (ds_limits_set(&want, &err) != DS_OK) dsl_raise(L, fname, &err);
  }
  ds_limits now;
  ds_limits_get(&now);
  lua_createtable(L, 0, 3);                        /* t */
  lua_pushnumber(L, now.max_samples);              /* t n */
  lua_setfield(L, -2, "max_samples");              /* t */
  lua_pushnumber(L, now.max_bytes);                /* t n */
  lua_setfield(L, -2, "max_bytes");                /* t */
  lua_pushnumber(L, now.max_runs);                 /* t n */
  lua_setfield(L, -2, "max_runs");                 /* t */
  return 1;
}

/* dynstab.versions is filled on first use: the LAPACK version is asked of
** the library itself, and opening LAPACK at every start would cost more than
** the rest of start-up (facilities/core/lazy_library.h). */
static void versions_fill(lua_State *L, int t) {
  dsl_version_entry v[DSL_NVERSIONS];
  dsl_versions(v);
  for (int i = 0; i < DSL_NVERSIONS; i++) {
    lua_pushstring(L, v[i].version);               /* ... v */
    lua_setfield(L, t, v[i].name);                 /* ... */
  }
  lua_pushnil(L);                                  /* ... nil */
  lua_setmetatable(L, t);                          /* ... (now a plain table) */
}

static int l_versions_index(lua_State *L) {          /* versions key */
  versions_fill(L, 1);
  lua_rawget(L, 1);                                /* versions value */
  return 1;
}

static int versions_next(lua_State *L) {           /* versions key */
  lua_settop(L, 2);
  if (lua_next(L, 1)) return 2;                    /* versions key' value */
  lua_pushnil(L);                                  /* versions nil */
  return 1;
}

static int l_versions_pairs(lua_State *L) {          /* versions */
  versions_fill(L, 1);
  lua_pushcfunction(L, versions_next);             /* versions next */
  lua_pushvalue(L, 1);                             /* versions next versions */
  lua_pushnil(L);                                  /* versions next versions nil */
  return 3;
}

int dsl_open_dynstab(lua_State *L) {
  /* Another module opened earlier may already have put something in the
  ** table: extend it rather than replace it. */
  if (lua_getglobal(L, "dynstab") != LUA_TTABLE) { /* nil */
    lua_pop(L, 1);                                 /* (empty) */
    lua_newtable(L);                               /* dynstab */
    lua_pushvalue(L, -1);                          /* dynstab dynstab */
    lua_setglobal(L, "dynstab");                   /* dynstab */
  }
  lua_pushstring(L, DYNSTAB_VERSION);              /* dynstab version */
  lua_setfield(L, -2, "version");                  /* dynstab */
  lua_pushstring(L, DYNSTAB_GIT_REV);              /* dynstab git */
  lua_setfield(L, -2, "git");                      /* dynstab */
  lua_createtable(L, 0, DSL_NVERSIONS);            /* dynstab versions */
  lua_createtable(L, 0, 2);                        /* dynstab versions mt */
  lua_pushcfunction(L, l_versions_index);            /* dynstab versions mt f */
  lua_setfield(L, -2, "__index");                  /* dynstab versions mt */
  lua_pushcfunction(L, l_versions_pairs);            /* dynstab versions mt f */
  lua_setfield(L, -2, "__pairs");                  /* dynstab versions mt */
  lua_setmetatable(L, -2);                         /* dynstab versions */
  lua_setfield(L, -2, "versions");                 /* dynstab */
  lua_pushboolean(L, DYNSTAB_HAVE_MPI);            /* dynstab mpi */
  lua_setfield(L, -2, "mpi");                      /* dynstab */
  lua_pushcfunction(L, l_dynstab_reference);         /* dynstab fn */
  lua_setfield(L, -2, "reference");                /* dynstab */
  /* A file-size limit (ulimit -f) must give a write error that the store
  ** and the report writers turn into a message, not kill the process with
  ** SIGXFSZ and no word: ignored once, here, for the whole process. */
  signal(SIGXFSZ, SIG_IGN);
  /* a limit set in the environment but unusable is said once, at start */
  const char *problem = ds_limits_env_problem();
  if (problem) fprintf(stderr, "warning: %s\n", problem);
  lua_pushcfunction(L, l_dynstab_warnings);          /* dynstab fn */
  lua_setfield(L, -2, "warnings");                 /* dynstab */
  lua_pushcfunction(L, l_dynstab_limits);            /* dynstab fn */
  lua_setfield(L, -2, "limits");                   /* dynstab */
  lua_pushcfunction(L, l_dynstab_page);              /* dynstab fn */
  lua_setfield(L, -2, "page");                     /* dynstab */
  lua_pop(L, 1);                                   /* (empty) */
  return 0;
}
