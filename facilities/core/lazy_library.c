/*
** lazy_library.c — open a shared library and resolve its symbols on first
** use (see lazy_library.h for why dynstab does this).
*/
#include "lazy_library.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One lock for every library: loading happens once per process and may
** take tens of milliseconds, so contention does not matter; after it the
** fast path is one atomic load. */
static pthread_mutex_t load_lock = PTHREAD_MUTEX_INITIALIZER;

/* OpenBLAS (under LAPACKE, and under Ipopt's MUMPS) runs its routines on a
** pool of worker threads that keep spinning after each call and count as the
** process's CPU; dynstab's matrices are tiny and its campaigns parallelise
** across runs, so the BLAS runs on the calling thread — unless the user set
** OPENBLAS_NUM_THREADS. Any library of the dependency tree may bring it. */
static void blas_on_calling_thread(void *h) {
  if (getenv("OPENBLAS_NUM_THREADS")) return;
  dlerror();
  void *f = dlsym(h, "openblas_set_num_threads");
  if (f) ((void (*)(int))f)(1);
}

static void load(ds_lazy_library *lib) {
  void *h = NULL;
  char tried[DS_ERROR_MAX / 2] = "";
  size_t used = 0;
  const char *override = lib->env ? getenv(lib->env) : NULL;
  const char *one[2] = { override, NULL };
  const char *const *files = override && *override ? one : lib->files;
  const char *last_error = "no file to try";
  for (const char *const *f = files; *f && !h; f++) {
    h = dlopen(*f, RTLD_NOW | RTLD_LOCAL);
    if (h) {
      snprintf(lib->path, sizeof lib->path, "%s", *f);
    } else {
      last_error = dlerror();
      used += (size_t)snprintf(tried + used, used < sizeof tried ? sizeof tried - used : 0, "%s%s",
                               used ? ", " : "", *f);
    }
  }
  if (h) blas_on_calling_thread(h);
  if (!h) {
    snprintf(lib->message, sizeof lib->message, "cannot load %s (tried %s%s%s): %s; install the Debian package %s%s%s",
             lib->what, tried, override && *override ? " from " : "", override && *override ? lib->env : "",
             last_error ? last_error : "unknown error", lib->package,
             lib->env ? " or set " : "", lib->env ? lib->env : "");
    return;
  }
  for (size_t i = 0; lib->symbols[i]; i++) {
    dlerror();
    void *addr = dlsym(h, lib->symbols[i]);
    if (!addr) {
      const char *why = dlerror();
      snprintf(lib->message, sizeof lib->message, "%s in %s has no symbol %s (%s): the library is too old or not %s",
               lib->what, lib->path, lib->symbols[i], why ? why : "not found", lib->what);
      dlclose(h);
      lib->path[0] = 0;
      return;
    }
    lib->slots[i] = addr;
  }
  /* the handle stays open for the life of the process */
  __atomic_store_n(&lib->ready, 1, __ATOMIC_RELEASE);
}

static int ensure(ds_lazy_library *lib) {
  if (__atomic_load_n(&lib->ready, __ATOMIC_ACQUIRE)) return 1;
  pthread_mutex_lock(&load_lock);
  if (!lib->tried) {
    lib->tried = 1;
    load(lib);
  }
  int ready = lib->ready;
  pthread_mutex_unlock(&load_lock);
  return ready;
}

int ds_lazy_library_ready(ds_lazy_library *lib) {
  if (ensure(lib)) return 1;
  if (!__atomic_exchange_n(&lib->reported, 1, __ATOMIC_ACQ_REL))
    fprintf(stderr, "dynstab: %s\n", lib->message);
  return 0;
}

ds_status ds_lazy_library_require(ds_lazy_library *lib, ds_error *err) {
  if (ensure(lib)) return DS_OK;
  return ds_fail(err, DS_EIO, "%s", lib->message);
}

const char *ds_lazy_library_path(const ds_lazy_library *lib) { return lib->ready ? lib->path : NULL; }
