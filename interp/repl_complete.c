/*
** repl_complete.c — tab completion (repl_complete.h). The word before the
** cursor is split at its last "." or ":"; the prefix is evaluated as a chain
** of field look-ups (never as code, so completion cannot run anything) and
** the keys of the resulting table, or of its metatable's __index table, are
** offered. An object whose keys are computed (a data set's channels, a
** facility's fields) lists them through its metatable's __complete(obj),
** a side-effect-free C function of the class returning an array of names:
** the one piece of the object's own code completion calls.
*/
#include "repl_complete.h"

#include <editline/readline.h>
#include <lauxlib.h>
#include <stdlib.h>
#include <string.h>

static lua_State *complete_L = NULL;

/* Looks key (on top) up in the value below it without running code: a raw
** get in a table, then the metatable's __index table and "methods" table
** (argcheck.c's classes keep their methods there when __index is a
** function). Replaces value and key by the result, or nil. */
static void lookup_raw(lua_State *L) {
  int v = lua_gettop(L) - 1;                       /* v key */
  if (lua_istable(L, v)) {
    lua_pushvalue(L, -1);                          /* v key key */
    if (lua_rawget(L, v) != LUA_TNIL) {            /* v key found */
      lua_replace(L, v);                           /* found key */
      lua_pop(L, 1);                               /* found */
      return;
    }
    lua_pop(L, 1);                                 /* v key */
  }
  static const char *const fields[] = { "__index", "methods" };
  for (int i = 0; i < 2; i++) {
    if (luaL_getmetafield(L, v, fields[i]) == LUA_TTABLE) { /* v key t */
      lua_pushvalue(L, -2);                        /* v key t key */
      if (lua_rawget(L, -2) != LUA_TNIL) {         /* v key t found */
        lua_replace(L, v);                         /* found key t */
        lua_pop(L, 2);                             /* found */
        return;
      }
      lua_pop(L, 2);                               /* v key */
    } else if (lua_gettop(L) > v + 1) {
      lua_pop(L, 1);                               /* v key */
    }
  }
  lua_pop(L, 2);                                   /* (empty) */
  lua_pushnil(L);                                  /* nil */
}

/* Pushes the value named by the dotted path `path` of length len (globals
** when len == 0); returns 0 and pushes nothing when a link is missing. */
static int push_path(lua_State *L, const char *path, size_t len) {
  lua_pushglobaltable(L);                          /* _G */
  size_t i = 0;
  while (i < len) {
    size_t j = i;
    while (j < len && path[j] != '.' && path[j] != ':') j++;
    lua_pushlstring(L, path + i, j - i);           /* v key */
    lookup_raw(L);                                 /* v' */
    if (lua_isnil(L, -1)) {
      lua_pop(L, 1);                               /* (empty) */
      return 0;
    }
    i = j + 1;
  }
  return 1;
}

/* Collects keys of the table at -1 starting with `stem` into the Lua array
** at index `out`, prefixed with `head`. */
static void collect_keys(lua_State *L, int out, const char *head, size_t headlen, const char *stem) {
  size_t stemlen = strlen(stem);
  lua_pushnil(L);                                  /* t nil */
  while (lua_next(L, -2)) {                        /* t key value */
    lua_pop(L, 1);                                 /* t key */
    if (lua_type(L, -1) == LUA_TSTRING) {
      const char *k = lua_tostring(L, -1);
      if (strncmp(k, stem, stemlen) == 0 && k[0] != '_') {
        lua_pushlstring(L, head, headlen);         /* t key head */
        lua_pushstring(L, k);                      /* t key head k */
        lua_concat(L, 2);                          /* t key full */
        lua_rawseti(L, out, (lua_Integer)luaL_len(L, out) + 1); /* t key */
      }
    }
  }
}

/* Adds the names the object at -1 lists through its metatable's
** __complete (see the file comment) that start with `stem`. An error in the
** hook offers nothing rather than breaking the line being edited. */
static void collect_computed(lua_State *L, int out, const char *head, size_t headlen, const char *stem) {
  int t = luaL_getmetafield(L, -1, "__complete"); /* v [hook] */
  if (t != LUA_TFUNCTION) {
    if (t != LUA_TNIL) lua_pop(L, 1);              /* v */
    return;
  }
  lua_pushvalue(L, -2);                            /* v fn v */
  if (lua_pcall(L, 1, 1, 0) != LUA_OK || !lua_istable(L, -1)) { /* v names|err */
    lua_pop(L, 1);                                 /* v */
    return;
  }
  size_t stemlen = strlen(stem);
  lua_Integer n = luaL_len(L, -1);
  for (lua_Integer i = 1; i <= n; i++) {
    if (lua_rawgeti(L, -1, i) == LUA_TSTRING) {    /* v names k */
      const char *k = lua_tostring(L, -1);
      if (strncmp(k, stem, stemlen) == 0) {
        lua_pushlstring(L, head, headlen);         /* v names k head */
        lua_rotate(L, -2, 1);                      /* v names head k */
        lua_concat(L, 2);                          /* v names full */
        lua_rawseti(L, out, (lua_Integer)luaL_len(L, out) + 1); /* v names */
        continue;
      }
    }
    lua_pop(L, 1);                                 /* v names */
  }
  lua_pop(L, 1);                                   /* v */
}

/* What to type after a unique completion: "." after a module table, "("
** after a function, nothing after an object (both "." and ":" make sense),
** a space otherwise. */
static int append_for(lua_State *L, const char *word) {
  int c = ' ';
  if (push_path(L, word, strlen(word))) {          /* v */
    int t = lua_type(L, -1);
    if (t == LUA_TFUNCTION)
      c = '(';
    else if ((t == LUA_TTABLE || t == LUA_TUSERDATA) && lua_getmetatable(L, -1)) { /* v mt */
      lua_pop(L, 1);                               /* v */
      c = '\0';
    } else if (t == LUA_TTABLE)
      c = '.';
    lua_pop(L, 1);                                 /* (empty) */
  }
  return c;
}

static char **complete(const char *text, int start, int end) {
  (void)start;
  (void)end;
  lua_State *L = complete_L;
  if (!L) return NULL;
  rl_attempted_completion_over = 1;
  rl_completion_append_character = ' ';
  int top = lua_gettop(L);
  size_t len = strlen(text);
  size_t cut = len;
  while (cut > 0 && text[cut - 1] != '.' && text[cut - 1] != ':') cut--;
  const char *stem = text + cut;
  lua_newtable(L);                                 /* out */
  int out = lua_gettop(L);
  if (push_path(L, text, cut ? cut - 1 : 0)) {     /* out v */
    if (lua_istable(L, -1)) collect_keys(L, out, text, cut, stem);
    if (luaL_getmetafield(L, -1, "__index") != LUA_TNIL) { /* out v idx */
      if (lua_istable(L, -1)) collect_keys(L, out, text, cut, stem);
      lua_pop(L, 1);                               /* out v */
    }
    if (luaL_getmetafield(L, -1, "methods") != LUA_TNIL) {
      if (lua_istable(L, -1)) collect_keys(L, out, text, cut, stem);
      lua_pop(L, 1);
    }
    if (cut > 0 && text[cut - 1] == '.') collect_computed(L, out, text, cut, stem); /* out v */
    if (cut == 0) {                                /* keywords too */
      static const char *const kw[] = { "and", "break", "do", "else", "elseif", "end", "false",
                                        "for", "function", "goto", "if", "in", "local", "nil",
                                        "not", "or", "repeat", "return", "then", "true", "until",
                                        "while", NULL };
      for (int i = 0; kw[i]; i++)
        if (strncmp(kw[i], stem, strlen(stem)) == 0) {
          lua_pushstring(L, kw[i]);
          lua_rawseti(L, out, (lua_Integer)luaL_len(L, out) + 1);
        }
    }
  }
  lua_Integer n = luaL_len(L, out);
  char **matches = NULL;
  if (n > 0) {
    matches = calloc((size_t)n + 2, sizeof *matches);
    if (matches) {
      /* matches[0] is the longest common prefix, as readline expects */
      const char *first = (lua_rawgeti(L, out, 1), lua_tostring(L, -1));
      size_t common = strlen(first);
      lua_pop(L, 1);
      for (lua_Integer i = 1; i <= n; i++) {
        lua_rawgeti(L, out, i);
        const char *s = lua_tostring(L, -1);
        matches[i] = strdup(s);
        lua_rawgeti(L, out, 1);
        const char *f = lua_tostring(L, -1);
        size_t c = 0;
        while (c < common && s[c] && s[c] == f[c]) c++;
        common = c;
        lua_pop(L, 2);
      }
      matches[0] = strndup(matches[1], common);
      if (n == 1) {
        free(matches[0]);
        matches[0] = matches[1];
        matches[1] = NULL;
        rl_completion_append_character = append_for(L, matches[0]);
      }
    }
  }
  lua_settop(L, top);
  return matches;
}

void repl_complete_install(lua_State *L) {
  complete_L = L;
  if (L) {
    rl_basic_word_break_characters = " \t\n\"\\'`@$><=;|&{(,+-*/%^#[]~";
    rl_attempted_completion_function = complete;
  } else {
    rl_attempted_completion_function = NULL;
  }
}
