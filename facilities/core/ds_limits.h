/*
** ds_limits.h — size limits checked before a request allocates: how many
** samples one simulated record may hold, how many bytes one request may
** allocate for them, how many runs one campaign may hold.
**
** A request that would exceed a limit is refused with a message saying what
** it would need (samples, channels, bytes) and how to raise the limit —
** instead of running for minutes into swap, aborting in the allocator or
** printing "out of memory for 8000000000081 samples". The limits are
** process-wide: read once from the environment (DYNSTAB_MAX_SAMPLES,
** DYNSTAB_MAX_BYTES, DYNSTAB_MAX_RUNS) and settable from Lua with
** `dynstab.limits{ max_samples = ..., max_bytes = ..., max_runs = ... }`.
** Set them before starting runs: campaign threads read them without a lock.
** Documented in docs/reference/dynstab.md.
**
** Every facility's run function calls ds_check_sample_budget once, near its
** top, with the samples and channels the run will allocate.
*/
#ifndef DS_SIZE_LIMITS_H
#define DS_SIZE_LIMITS_H

#include <stddef.h>

#include "ds_status.h"

typedef struct ds_limits {
  double max_samples;   /* samples per channel in one record (internal grid included) */
  double max_bytes;     /* bytes one request may allocate for its samples or runs */
  double max_runs;      /* runs in one campaign */
} ds_limits;

#define DS_LIMIT_DEFAULT_MAX_SAMPLES 2e7
#define DS_LIMIT_DEFAULT_MAX_BYTES 2147483648.0 /* 2 GiB */
#define DS_LIMIT_DEFAULT_MAX_RUNS 1e7

/* The limits in force (defaults, then the environment, then ds_limits_set).
** An unusable environment value is ignored and reported by
** ds_limits_env_problem. */
void ds_limits_get(ds_limits *out);
/* Sets the limits; each must be a finite number >= 1 (or NAN: keep the
** current value). Leaves the limits unchanged on error. */
ds_status ds_limits_set(const ds_limits *in, ds_error *err);
/* A sentence about an environment variable that was set but not used
** ("DYNSTAB_MAX_SAMPLES='lots' is not a number >= 1; the default is used"),
** or NULL. */
const char *ds_limits_env_problem(void);

/* Refuses a record of n_samples samples (per channel) on n_channels
** channels of doubles when it exceeds max_samples or max_bytes, or when
** n_samples is not a finite non-negative number. `what` names the request
** ("tdt_fo run"). DS_ERANGE on refusal. */
ds_status ds_check_sample_budget(double n_samples, size_t n_channels, const char *what, ds_error *err);
/* Refuses n_runs runs of bytes_per_run bytes each when above max_runs or
** max_bytes. DS_ERANGE on refusal. */
ds_status ds_check_run_budget(double n_runs, double bytes_per_run, const char *what, ds_error *err);

#endif
