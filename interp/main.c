/*
** main.c — the dynstab command line:
**
**   dynstab                      REPL
**   dynstab script.lua a b c     run a script (arguments in `arg`)
**   dynstab -e CHUNK             run a chunk
**   dynstab -i script.lua        run a script, then the REPL
**   dynstab --report script.lua  literate report beside the script
**   dynstab --version | --help
**
** Exit status: 0 success, 1 script error, 2 bad command line (including a
** script file that cannot be opened or read).
*/
#include <lauxlib.h>
#include <lualib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "host.h"
#include "versions.h"

enum { EXIT_SCRIPT_ERROR = 1, EXIT_USAGE = 2 };

static void print_usage(FILE *out, const char *prog) {
  fprintf(out,
          "usage: %s [options] [script.lua [args...]]\n"
          "Simulates dynamic-stability wind-tunnel tests and estimates the derivatives.\n\n"
          "  (no arguments)       start the interactive REPL\n"
          "  script.lua [args]    run a script; its arguments are in the global 'arg'\n"
          "  -e CHUNK             run the Lua chunk CHUNK (may be repeated)\n"
          "  -i                   enter the REPL after running the script or chunks\n"
          "  --report script.lua  run a literate script and write script.html beside it\n"
          "  --version            print the versions of dynstab and its libraries\n"
          "  -h, --help           print this help\n"
          "  --                   stop handling options\n\n"
          "Exit status: 0 success, 1 script error, 2 bad command line or unreadable script.\n"
          "Documentation: docs/guide.md and docs/reference/ (or help() in the REPL).\n",
          prog);
}

static void print_version(void) {
  dsl_version_entry v[DSL_NVERSIONS];
  dsl_versions(v);
  printf("dynstab %s (git %s)\n", v[0].version, v[1].version);
  for (int i = 2; i < DSL_NVERSIONS; i++) printf("  %-9s %s\n", v[i].name, v[i].version);
}

/* Builds the global `arg` like lua.c: arg[0] = script, arg[1..] = its
** arguments, negative indices for the interpreter and options. */
static void create_arg_table(lua_State *L, char **argv, int argc, int script) {
  int narg = argc - (script + 1);
  lua_createtable(L, narg, script + 1);            /* arg */
  for (int i = 0; i < argc; i++) {
    lua_pushstring(L, argv[i]);                    /* arg argv[i] */
    lua_rawseti(L, -2, i - script);                /* arg */
  }
  lua_setglobal(L, "arg");                         /* (empty) */
}

/* Runs the literate-report driver of the stdlib (report.literate). */
static int run_report(lua_State *L, const char *script) {
  lua_getglobal(L, "report");                      /* report */
  if (!lua_istable(L, -1) || lua_getfield(L, -1, "literate") != LUA_TFUNCTION) { /* report fn */
    lua_settop(L, 0);
    lua_pushstring(L, "--report: this build has no report.literate");
    return LUA_ERRRUN;
  }
  lua_remove(L, -2);                               /* fn */
  lua_pushstring(L, script);                       /* fn script */
  return host_docall(L, 1, 0);
}

int main(int argc, char **argv) {
  const char *prog = "dynstab";
  /* OpenBLAS, loaded on first use under LAPACKE and under Ipopt's MUMPS,
  ** starts a pool of worker threads when it loads; dynstab's matrices are
  ** tiny and campaigns parallelise across runs, so the BLAS belongs on the
  ** calling thread. The openblas_set_num_threads(1) that lazy_library.c
  ** makes after loading does not reach every copy (Debian's libblas.so.3,
  ** liblapack.so.3 and libopenblas.so.0 are each a whole OpenBLAS): after an
  ** output-error fit the pool's worker still cost a 10 s free flight 9–10 ms
  ** of CPU instead of 5.5 ms (issue 20). The variable, read by every copy
  ** as it loads, starts them all single-threaded. Set here, before any
  ** thread exists (setenv is not thread-safe); a value the user gave wins. */
  setenv("OPENBLAS_NUM_THREADS", "1", 0);
  int interactive = 0, script = 0, has_chunk = 0, report = 0;
  int i;
  for (i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (a[0] != '-') break;
    if (strcmp(a, "--") == 0) {
      i++;
      break;
    } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      print_usage(stdout, prog);
      return 0;
    } else if (strcmp(a, "--version") == 0 || strcmp(a, "-v") == 0) {
      print_version();
      return 0;
    } else if (strcmp(a, "-i") == 0) {
      interactive = 1;
    } else if (strcmp(a, "--report") == 0) {
      report = 1;
    } else if (strcmp(a, "-e") == 0) {
      if (i + 1 >= argc) {
        fprintf(stderr, "%s: option '-e' needs a chunk to run (%s --help lists the options)\n", prog, prog);
        return EXIT_USAGE;
      }
      has_chunk = 1;
      i++;
    } else if (strcmp(a, "-") == 0) {
      break;
    } else {
      fprintf(stderr, "%s: unknown option '%s' (%s --help lists the options)\n", prog, a, prog);
      return EXIT_USAGE;
    }
  }
  script = i < argc ? i : 0;
  if (report && !script) {
    fprintf(stderr, "%s: --report needs a script file\n", prog);
    return EXIT_USAGE;
  }

  lua_State *L = host_new_state(prog);
  if (!L) return EXIT_SCRIPT_ERROR;
  create_arg_table(L, argv, argc, script ? script : argc - 1);

  int status = LUA_OK;
  /* -e chunks, in order */
  for (int k = 1; k < (script ? script : argc) && status == LUA_OK; k++) {
    if (strcmp(argv[k], "-e") == 0) {
      status = host_dostring(L, argv[++k], "=(command line)");
    }
  }
  if (status == LUA_OK && script) {
    host_set_script_dir(L, argv[script]);
    if (report)
      status = run_report(L, argv[script]);
    else if (strcmp(argv[script], "-") == 0)
      status = host_dofile(L, "/dev/stdin");
    else
      status = host_dofile(L, argv[script]);
  }
  if (status != LUA_OK) {
    /* a script that cannot be opened or read is a bad command line; one
    ** that loads but fails (syntax, runtime, binary) is a script error */
    int code = status == LUA_ERRFILE ? EXIT_USAGE : EXIT_SCRIPT_ERROR;
    host_report(L, status);
    lua_close(L);
    return code;
  }
  if (interactive || (!script && !has_chunk)) {
    if (!script) host_set_script_dir(L, "./");
    host_repl(L);
  }
  lua_close(L);
  return 0;
}
