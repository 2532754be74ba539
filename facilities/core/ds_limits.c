/*
** ds_limits.c — the process-wide size limits and the budget checks made
** before a request allocates (ds_limits.h).
*/
#include "ds_limits.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static ds_limits current = { DS_LIMIT_DEFAULT_MAX_SAMPLES, DS_LIMIT_DEFAULT_MAX_BYTES, DS_LIMIT_DEFAULT_MAX_RUNS };
static char env_problem[512];
static pthread_once_t env_once = PTHREAD_ONCE_INIT;

static int usable(double v) { return isfinite(v) && v >= 1; }

static void env_read_one(const char *name, double *slot) {
  const char *text = getenv(name);
  if (!text || !*text) return;
  char *end = NULL;
  double v = strtod(text, &end);
  while (end && (*end == ' ' || *end == '\t')) end++;
  if (end == text || (end && *end) || !usable(v)) {
    size_t used = strlen(env_problem);
    snprintf(env_problem + used, sizeof env_problem - used, "%s%s='%.40s' is not a number >= 1; the default is used",
             used ? "; " : "", name, text);
    return;
  }
  *slot = v;
}

static void env_read(void) {
  env_read_one("DYNSTAB_MAX_SAMPLES", &current.max_samples);
  env_read_one("DYNSTAB_MAX_BYTES", &current.max_bytes);
  env_read_one("DYNSTAB_MAX_RUNS", &current.max_runs);
}

void ds_limits_get(ds_limits *out) {
  pthread_once(&env_once, env_read);
  *out = current;
}

const char *ds_limits_env_problem(void) {
  pthread_once(&env_once, env_read);
  return env_problem[0] ? env_problem : NULL;
}

ds_status ds_limits_set(const ds_limits *in, ds_error *err) {
  pthread_once(&env_once, env_read);
  const double v[3] = { in->max_samples, in->max_bytes, in->max_runs };
  static const char *names[3] = { "max_samples", "max_bytes", "max_runs" };
  for (int i = 0; i < 3; i++)
    if (!isnan(v[i]) && !usable(v[i]))
      return ds_fail(err, DS_EINVAL, "limit '%s' must be a finite number >= 1 (got %g)", names[i], v[i]);
  if (!isnan(in->max_samples)) current.max_samples = in->max_samples;
  if (!isnan(in->max_bytes)) current.max_bytes = in->max_bytes;
  if (!isnan(in->max_runs)) current.max_runs = in->max_runs;
  return DS_OK;
}

/* "8.3 GB" (decimal units, as disk and memory sizes are usually quoted) */
static void format_bytes(double bytes, char *buf, size_t size) {
  static const char *unit[] = { "bytes", "kB", "MB", "GB", "TB", "PB", "EB" };
  int u = 0;
  while (bytes >= 1000 && u < 6) bytes /= 1000, u++;
  if (u == 0)
    snprintf(buf, size, "%.0f bytes", bytes);
  else
    snprintf(buf, size, "%.3g %s", bytes, unit[u]);
}

ds_status ds_check_sample_budget(double n_samples, size_t n_channels, const char *what, ds_error *err) {
  ds_limits lim;
  ds_limits_get(&lim);
  if (!(n_samples >= 0) || !isfinite(n_samples))
    return ds_fail(err, DS_ERANGE, "%s: the record length is not a finite number of samples (got %g); check the duration, "
                   "cycles, frequency and sample rate", what, n_samples);
  double bytes = n_samples * (double)(n_channels ? n_channels : 1) * (double)sizeof(double);
  char need[32], limit[32];
  format_bytes(bytes, need, sizeof need);
  format_bytes(lim.max_bytes, limit, sizeof limit);
  if (n_samples > lim.max_samples)
    return ds_fail(err, DS_ERANGE,
                   "%s would need %.4g samples on %zu channels (%s), above the limit of %.4g samples per record; "
                   "lower the sample rate or the record length, or raise the limit with "
                   "dynstab.limits{ max_samples = ... } or DYNSTAB_MAX_SAMPLES",
                   what, n_samples, n_channels, need, lim.max_samples);
  if (bytes > lim.max_bytes)
    return ds_fail(err, DS_ERANGE,
                   "%s would need %.4g samples on %zu channels (%s), above the limit of %s per request; "
                   "lower the sample rate or the record length, or raise the limit with "
                   "dynstab.limits{ max_bytes = ... } or DYNSTAB_MAX_BYTES",
                   what, n_samples, n_channels, need, limit);
  return DS_OK;
}

ds_status ds_check_run_budget(double n_runs, double bytes_per_run, const char *what, ds_error *err) {
  ds_limits lim;
  ds_limits_get(&lim);
  if (!(n_runs >= 0) || !isfinite(n_runs))
    return ds_fail(err, DS_ERANGE, "%s: the number of runs is not a finite count (got %g)", what, n_runs);
  double bytes = n_runs * bytes_per_run;
  char need[32], limit[32];
  format_bytes(bytes, need, sizeof need);
  format_bytes(lim.max_bytes, limit, sizeof limit);
  if (n_runs > lim.max_runs)
    return ds_fail(err, DS_ERANGE,
                   "%s asks for %.4g runs (%s of results), above the limit of %.4g runs; raise it with "
                   "dynstab.limits{ max_runs = ... } or DYNSTAB_MAX_RUNS",
                   what, n_runs, need, lim.max_runs);
  if (bytes > lim.max_bytes)
    return ds_fail(err, DS_ERANGE,
                   "%s asks for %.4g runs (%s of results), above the limit of %s per request; raise it with "
                   "dynstab.limits{ max_bytes = ... } or DYNSTAB_MAX_BYTES",
                   what, n_runs, need, limit);
  return DS_OK;
}
