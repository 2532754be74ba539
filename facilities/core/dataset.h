/*
** dataset.h — the data set: named channels of equal length with units, one of
** them the sample time "t", plus metadata (facility, conditions, and the truth
** parameters when simulated, stored under keys "truth.<name>").
**
** It is what a facility's data acquisition produces and what every reduction
** and estimator in sid/ consumes; real tunnel files read from disk are data
** sets too. Values are SI; units are labels for files and printing.
*/
#ifndef DS_DATASET_H
#define DS_DATASET_H

#include <stddef.h>
#include "ds_status.h"

#define DS_NAME_MAX 64

typedef struct ds_channel {
  char name[DS_NAME_MAX];
  char unit[DS_NAME_MAX];
  double *values;            /* nsamples values, owned by the data set */
} ds_channel;

typedef struct ds_meta {
  char key[DS_NAME_MAX];
  char *text;                /* NULL for a number */
  double number;
} ds_meta;

typedef struct ds_dataset ds_dataset;

/* Computes pending channels (see "Pending channels" below): channel
** `channel` (an index, pending), or every pending channel when channel is
** DS_DATASET_ALL_PENDING. It may fill more than asked (channels that cost
** the same work). It sets channels[i].values only to complete storage: on
** failure the channels it was asked for stay pending. */
typedef ds_status (*ds_dataset_fill_fn)(ds_dataset *ds, void *ctx, size_t channel, ds_error *err);
#define DS_DATASET_ALL_PENDING ((size_t)-1)

struct ds_dataset {
  size_t nsamples;
  size_t nchannels, channel_capacity;
  ds_channel *channels;        /* values NULL: a pending channel (a filler is set) */
  size_t nmeta, meta_capacity;
  ds_meta *meta;
  ds_dataset_fill_fn fill;     /* NULL: every channel has its values */
  void (*fill_free)(void *ctx);
  void *fill_ctx;
  size_t fill_bytes;           /* memory the filler holds (for the Lua collector's accounting) */
};

ds_dataset *ds_dataset_new(size_t nsamples);
void ds_dataset_free(ds_dataset *ds);
ds_dataset *ds_dataset_copy(const ds_dataset *ds);

/* Adds a channel (values zeroed) and returns its storage; if the channel
** exists its storage is returned and its unit replaced (a pending channel
** gets storage and is no longer pending). NULL on failure. */
double *ds_dataset_add(ds_dataset *ds, const char *name, const char *unit, ds_error *err);
/* As ds_dataset_add, but a new channel's values are not initialised: for a
** producer that writes every sample (saves a zeroing pass over the data). */
double *ds_dataset_add_unset(ds_dataset *ds, const char *name, const char *unit, ds_error *err);
/* Adds a channel with a copy of values. */
ds_status ds_dataset_add_copy(ds_dataset *ds, const char *name, const char *unit,
                              const double *values, ds_error *err);
const ds_channel *ds_dataset_find(const ds_dataset *ds, const char *name);
/* Values of a channel or NULL (with err filled, naming the missing channel
** and listing those present). */
const double *ds_dataset_values(const ds_dataset *ds, const char *name, ds_error *err);
ds_status ds_dataset_remove(ds_dataset *ds, const char *name);

/* Pending channels. A producer whose channels are functions of a smaller
** stored result (the free flight: every channel from its 13 states) may
** add them pending — name and unit known, values NULL — with a filler that
** computes them on first read, so that a script reading four channels pays
** for four. The Lua binding is the only reader that sees pending
** channels: it fills a channel before a view reads it and completes the
** data set (ds_dataset_fill_all) before any other code gets it, so
** everything else keeps reading channels[i].values directly. Values are
** the same to the bit whichever channels are read first (the filler's
** contract). */
ds_status ds_dataset_add_pending(ds_dataset *ds, const char *name, const char *unit, ds_error *err);
/* The filler and its context (freed with free_fn when the data set no
** longer needs it: all channels filled, or the data set freed); bytes is
** the memory the context holds. */
void ds_dataset_set_filler(ds_dataset *ds, ds_dataset_fill_fn fn, void (*free_fn)(void *ctx), void *ctx,
                           size_t bytes);
/* Computes channel i if it is pending (nothing otherwise). */
ds_status ds_dataset_fill(ds_dataset *ds, size_t i, ds_error *err);
/* Computes every pending channel and releases the filler. */
ds_status ds_dataset_fill_all(ds_dataset *ds, ds_error *err);
/* Bytes of memory the data set holds in channel values and its filler. */
size_t ds_dataset_bytes(const ds_dataset *ds);

/* Samples with t0 <= t <= t1 (needs a "t" channel), metadata copied. */
ds_dataset *ds_dataset_slice(const ds_dataset *ds, double t0, double t1, ds_error *err);

/* Metadata. Setting an existing key replaces it. */
ds_status ds_dataset_set_number(ds_dataset *ds, const char *key, double value);
ds_status ds_dataset_set_text(ds_dataset *ds, const char *key, const char *text);
int ds_dataset_get_number(const ds_dataset *ds, const char *key, double *value);
const char *ds_dataset_get_text(const ds_dataset *ds, const char *key);
/* Every metadata entry of src into dst, in src's order (a key dst has is
** overwritten); DS_ENOMEM at the first one that cannot be stored. */
ds_status ds_dataset_copy_meta(ds_dataset *dst, const ds_dataset *src);

/* Sample times within this fraction of a step of the uniform grid count as
** uniform: stamps rounded to the digits a file prints (6 decimals at 600 Hz
** are 0.03 % of a step off) pass, a missing sample (a whole step) does not. */
#define DS_UNIFORM_STEP_FRACTION 0.01

/* Sample interval h = (t_last - t_0)/(n - 1) of a uniformly sampled "t"
** channel; DS_EINVAL if t is missing, has < 2 samples or a sample lies
** farther than DS_UNIFORM_STEP_FRACTION * h from t_0 + i h (the message
** says which sample and how far). */
ds_status ds_dataset_sample_interval(const ds_dataset *ds, double *dt, ds_error *err);

/* A new data set on the grid t_0, t_0 + dt, ... (up to the last sample),
** every channel interpolated linearly; metadata copied. */
ds_dataset *ds_dataset_resample(const ds_dataset *ds, double dt, ds_error *err);

#endif
