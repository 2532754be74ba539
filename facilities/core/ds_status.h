/*
** ds_status.h — status codes and error messages shared by the plain-C
** libraries (facilities/, sid/, stdlib engines). A C function that can fail
** returns a ds_status and, on failure, fills a caller-owned ds_error with a
** sentence a person understands. C code never prints and never exits; the Lua
** bindings turn a status into a Lua error naming the function and field.
*/
#ifndef DS_STATUS_H
#define DS_STATUS_H

#include <stdarg.h>

typedef enum ds_status {
  DS_OK = 0,
  DS_EINVAL,       /* an argument or field is out of its domain */
  DS_ENOMEM,       /* allocation failed */
  DS_EIO,          /* a file could not be read or written */
  DS_EPARSE,       /* a file is malformed (message names line and column) */
  DS_ESOLVER,      /* CVODES, Ipopt, NLopt or LAPACK failed (message says which) */
  DS_ENOTFOUND,    /* a named channel, parameter or source does not exist */
  DS_ERANGE,       /* a look-up left its table, a model left its envelope */
  DS_EINTERRUPTED  /* the user pressed Ctrl-C */
} ds_status;

#define DS_ERROR_MAX 1024

typedef struct ds_error {
  ds_status status;
  char message[DS_ERROR_MAX];
} ds_error;

/* A short name for a status ("invalid argument", "solver failure", ...). */
const char *ds_status_string(ds_status st);

/* Records st and a printf-style message in err (err may be NULL) and returns
** st, so that failure paths read `return ds_fail(err, DS_EINVAL, "...")`. */
ds_status ds_fail(ds_error *err, ds_status st, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 3, 4)))
#endif
  ;
ds_status ds_vfail(ds_error *err, ds_status st, const char *fmt, va_list ap);

/* Prefixes an existing message with context ("run 17: " ...), keeping status. */
ds_status ds_error_prefix(ds_error *err, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 2, 3)))
#endif
  ;

void ds_error_clear(ds_error *err);

#endif
