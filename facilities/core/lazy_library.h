/*
** lazy_library.h — heavy numerical libraries loaded on first use.
**
** dynstab links Ipopt (with MUMPS, METIS/Scotch, libstdc++ and libgfortran
** behind it) and LAPACKE (with OpenBLAS) for the estimators, but most
** invocations — `dynstab -e ''`, the REPL, a script that only simulates —
** never call them. Linking them eagerly made the dynamic loader map ~25
** extra shared objects and resolve ~20,000 relocations on every start, three
** quarters of the start-up time. sid/core/lazy_ipopt.c and facilities/core/lazy_lapacke.c
** define the functions dynstab calls under the libraries' own names; the
** first call opens the real library (dlopen, RTLD_LOCAL so that MUMPS's
** single-process MPI library (libmpiseq) never shadows a real MPI) and every later call goes
** straight through a function pointer. Callers keep the libraries' headers
** and APIs unchanged.
**
** The loader and LAPACKE live in facilities/core because the facilities'
** small dense algebra (facilities/instruments/small_linalg.c) factors
** through LAPACKE too; Ipopt's forwarders stay with the estimators.
**
** The library file can be overridden per library with an environment
** variable (DYNSTAB_IPOPT_LIBRARY, DYNSTAB_LAPACKE_LIBRARY): an engineer can
** point dynstab at an Ipopt build with the HSL solvers, for example.
*/
#ifndef DS_LAZY_LIBRARY_H
#define DS_LAZY_LIBRARY_H

#include <stddef.h>

#include "ds_status.h"

typedef struct ds_lazy_library {
  const char *what;               /* "Ipopt": for messages */
  const char *env;                /* environment variable naming the file */
  const char *const *files;       /* file names tried in order (NULL-ended) */
  const char *package;            /* Debian package that provides it */
  const char *const *symbols;     /* symbols to resolve, NULL-ended */
  void **slots;                   /* where each resolved address goes */
  int tried;                      /* loading was attempted (under a lock) */
  int ready;                      /* 1 once every symbol is resolved */
  int reported;                   /* the failure was printed once */
  char path[256];                 /* the file that was opened */
  char message[DS_ERROR_MAX];     /* why loading failed */
} ds_lazy_library;

/* Opens the library and resolves every symbol, once per process (thread
** safe). Returns 1 when ready; 0 when loading failed, after printing the
** reason on stderr the first time (the caller then fails the way the
** library itself would, e.g. a LAPACK info code). */
int ds_lazy_library_ready(ds_lazy_library *lib);

/* DS_OK when the library is usable, else DS_EIO with the reason in err:
** for callers that want a proper error before starting work. */
ds_status ds_lazy_library_require(ds_lazy_library *lib, ds_error *err);

/* The two libraries (defined in lazy_ipopt.c and lazy_lapacke.c). */
extern ds_lazy_library ds_ipopt_library;
extern ds_lazy_library ds_lapacke_library;

/* Which file was opened, or NULL when not (yet) loaded. */
const char *ds_lazy_library_path(const ds_lazy_library *lib);

#endif
