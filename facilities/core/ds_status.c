/*
** ds_status.c — status names and the error-message helpers of ds_status.h.
*/
#include "ds_status.h"

#include <stdio.h>
#include <string.h>

const char *ds_status_string(ds_status st) {
  switch (st) {
    case DS_OK: return "success";
    case DS_EINVAL: return "invalid argument";
    case DS_ENOMEM: return "out of memory";
    case DS_EIO: return "input/output error";
    case DS_EPARSE: return "malformed file";
    case DS_ESOLVER: return "solver failure";
    case DS_ENOTFOUND: return "not found";
    case DS_ERANGE: return "out of range";
    case DS_EINTERRUPTED: return "interrupted";
  }
  return "unknown status";
}

ds_status ds_vfail(ds_error *err, ds_status st, const char *fmt, va_list ap) {
  if (err) {
    err->status = st;
    vsnprintf(err->message, sizeof err->message, fmt, ap);
  }
  return st;
}

ds_status ds_fail(ds_error *err, ds_status st, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  ds_vfail(err, st, fmt, ap);
  va_end(ap);
  return st;
}

ds_status ds_error_prefix(ds_error *err, const char *fmt, ...) {
  if (!err) return DS_OK;
  char prefix[256], old[DS_ERROR_MAX];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(prefix, sizeof prefix, fmt, ap);
  va_end(ap);
  memcpy(old, err->message, sizeof old);
  snprintf(err->message, sizeof err->message, "%s%.*s", prefix, (int)(sizeof err->message - strlen(prefix) - 1), old);
  return err->status;
}

void ds_error_clear(ds_error *err) {
  if (err) {
    err->status = DS_OK;
    err->message[0] = '\0';
  }
}
