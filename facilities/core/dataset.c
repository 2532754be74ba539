/*
** dataset.c — storage and metadata of the data set (dataset.h), and its
** pending channels (computed by a producer's filler when first read).
*/
#include "dataset.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

ds_dataset *ds_dataset_new(size_t nsamples) {
  ds_dataset *ds = calloc(1, sizeof *ds);
  if (ds) ds->nsamples = nsamples;
  return ds;
}

static void release_filler(ds_dataset *ds) {
  if (ds->fill_free) ds->fill_free(ds->fill_ctx);
  ds->fill = NULL;
  ds->fill_free = NULL;
  ds->fill_ctx = NULL;
  ds->fill_bytes = 0;
}

void ds_dataset_free(ds_dataset *ds) {
  if (!ds) return;
  release_filler(ds);
  for (size_t i = 0; i < ds->nchannels; i++) free(ds->channels[i].values);
  for (size_t i = 0; i < ds->nmeta; i++) free(ds->meta[i].text);
  free(ds->channels);
  free(ds->meta);
  free(ds);
}

static void copy_name(char *dst, const char *src) {
  snprintf(dst, DS_NAME_MAX, "%s", src ? src : "");
}

const ds_channel *ds_dataset_find(const ds_dataset *ds, const char *name) {
  assert(ds && name);
  for (size_t i = 0; i < ds->nchannels; i++)
    if (strcmp(ds->channels[i].name, name) == 0) return &ds->channels[i];
  return NULL;
}

static double *add_channel(ds_dataset *ds, const char *name, const char *unit, int zero, ds_error *err) {
  if (!name || !*name || strlen(name) >= DS_NAME_MAX) {
    ds_fail(err, DS_EINVAL, "channel name must be 1 to %d characters", DS_NAME_MAX - 1);
    return NULL;
  }
  ds_channel *c = (ds_channel *)ds_dataset_find(ds, name);
  if (c && !c->values) {
    /* a pending channel being replaced: it gets its own storage now */
    size_t nv = ds->nsamples ? ds->nsamples : 1;
    c->values = zero ? calloc(nv, sizeof *c->values) : malloc(nv * sizeof *c->values);
    if (!c->values) goto nomem;
  }
  if (c) {
    copy_name(c->unit, unit);
    return c->values;
  }
  if (ds->nchannels == ds->channel_capacity) {
    size_t cap = ds->channel_capacity ? 2 * ds->channel_capacity : 16;
    ds_channel *grown = realloc(ds->channels, cap * sizeof *grown);
    if (!grown) goto nomem;
    ds->channels = grown;
    ds->channel_capacity = cap;
  }
  size_t nv = ds->nsamples ? ds->nsamples : 1;
  double *v = zero ? calloc(nv, sizeof *v) : malloc(nv * sizeof *v);
  if (!v) goto nomem;
  c = &ds->channels[ds->nchannels++];
  copy_name(c->name, name);
  copy_name(c->unit, unit);
  c->values = v;
  return v;
nomem:
  ds_fail(err, DS_ENOMEM, "out of memory adding channel '%s' (%zu samples)", name, ds->nsamples);
  return NULL;
}

ds_status ds_dataset_add_pending(ds_dataset *ds, const char *name, const char *unit, ds_error *err) {
  if (!name || !*name || strlen(name) >= DS_NAME_MAX)
    return ds_fail(err, DS_EINVAL, "channel name must be 1 to %d characters", DS_NAME_MAX - 1);
  if (ds_dataset_find(ds, name)) return ds_fail(err, DS_EINVAL, "channel '%s' exists already", name);
  if (ds->nchannels == ds->channel_capacity) {
    size_t cap = ds->channel_capacity ? 2 * ds->channel_capacity : 16;
    ds_channel *grown = realloc(ds->channels, cap * sizeof *grown);
    if (!grown) return ds_fail(err, DS_ENOMEM, "out of memory adding channel '%s'", name);
    ds->channels = grown;
    ds->channel_capacity = cap;
  }
  ds_channel *c = &ds->channels[ds->nchannels++];
  copy_name(c->name, name);
  copy_name(c->unit, unit);
  c->values = NULL;
  return DS_OK;
}

void ds_dataset_set_filler(ds_dataset *ds, ds_dataset_fill_fn fn, void (*free_fn)(void *ctx), void *ctx,
                           size_t bytes) {
  assert(ds && fn && !ds->fill);
  ds->fill = fn;
  ds->fill_free = free_fn;
  ds->fill_ctx = ctx;
  ds->fill_bytes = bytes;
}

static int any_pending(const ds_dataset *ds) {
  for (size_t i = 0; i < ds->nchannels; i++)
    if (!ds->channels[i].values) return 1;
  return 0;
}

ds_status ds_dataset_fill(ds_dataset *ds, size_t i, ds_error *err) {
  assert(i < ds->nchannels);
  if (ds->channels[i].values) return DS_OK;
  assert(ds->fill);   /* a pending channel has a filler */
  ds_status st = ds->fill(ds, ds->fill_ctx, i, err);
  if (st != DS_OK) return st;
  assert(ds->channels[i].values);
  if (!any_pending(ds)) release_filler(ds);
  return DS_OK;
}

ds_status ds_dataset_fill_all(ds_dataset *ds, ds_error *err) {
  if (!ds->fill) return DS_OK;
  if (any_pending(ds)) {
    ds_status st = ds->fill(ds, ds->fill_ctx, DS_DATASET_ALL_PENDING, err);
    if (st != DS_OK) return st;
    assert(!any_pending(ds));
  }
  release_filler(ds);
  return DS_OK;
}

size_t ds_dataset_bytes(const ds_dataset *ds) {
  size_t b = ds->fill_bytes;
  for (size_t i = 0; i < ds->nchannels; i++)
    if (ds->channels[i].values) b += ds->nsamples * sizeof(double);
  return b;
}

double *ds_dataset_add(ds_dataset *ds, const char *name, const char *unit, ds_error *err) {
  return add_channel(ds, name, unit, 1, err);
}

double *ds_dataset_add_unset(ds_dataset *ds, const char *name, const char *unit, ds_error *err) {
  return add_channel(ds, name, unit, 0, err);
}

ds_status ds_dataset_add_copy(ds_dataset *ds, const char *name, const char *unit,
                              const double *values, ds_error *err) {
  double *v = ds_dataset_add(ds, name, unit, err);
  if (!v) return err ? err->status : DS_ENOMEM;
  if (ds->nsamples) memmove(v, values, ds->nsamples * sizeof *v);
  return DS_OK;
}

const double *ds_dataset_values(const ds_dataset *ds, const char *name, ds_error *err) {
  const ds_channel *c = ds_dataset_find(ds, name);
  if (c) return c->values;
  char list[512] = "";
  size_t used = 0;
  for (size_t i = 0; i < ds->nchannels && used + DS_NAME_MAX + 4 < sizeof list; i++)
    used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", ds->channels[i].name);
  ds_fail(err, DS_ENOTFOUND, "no channel '%s' in the data set (channels: %s)", name,
          ds->nchannels ? list : "none");
  return NULL;
}

ds_status ds_dataset_remove(ds_dataset *ds, const char *name) {
  for (size_t i = 0; i < ds->nchannels; i++) {
    if (strcmp(ds->channels[i].name, name) == 0) {
      free(ds->channels[i].values);
      memmove(&ds->channels[i], &ds->channels[i + 1], (ds->nchannels - i - 1) * sizeof *ds->channels);
      ds->nchannels--;
      return DS_OK;
    }
  }
  return DS_ENOTFOUND;
}

static ds_meta *meta_slot(ds_dataset *ds, const char *key) {
  for (size_t i = 0; i < ds->nmeta; i++)
    if (strcmp(ds->meta[i].key, key) == 0) return &ds->meta[i];
  if (ds->nmeta == ds->meta_capacity) {
    size_t cap = ds->meta_capacity ? 2 * ds->meta_capacity : 16;
    ds_meta *grown = realloc(ds->meta, cap * sizeof *grown);
    if (!grown) return NULL;
    ds->meta = grown;
    ds->meta_capacity = cap;
  }
  ds_meta *m = &ds->meta[ds->nmeta++];
  memset(m, 0, sizeof *m);
  copy_name(m->key, key);
  return m;
}

ds_status ds_dataset_set_number(ds_dataset *ds, const char *key, double value) {
  assert(ds && key);
  ds_meta *m = meta_slot(ds, key);
  if (!m) return DS_ENOMEM;
  free(m->text);
  m->text = NULL;
  m->number = value;
  return DS_OK;
}

ds_status ds_dataset_set_text(ds_dataset *ds, const char *key, const char *text) {
  assert(ds && key);   /* text NULL is the empty text */
  char *copy = strdup(text ? text : "");
  if (!copy) return DS_ENOMEM;
  ds_meta *m = meta_slot(ds, key);
  if (!m) {
    free(copy);
    return DS_ENOMEM;
  }
  free(m->text);
  m->text = copy;
  return DS_OK;
}

int ds_dataset_get_number(const ds_dataset *ds, const char *key, double *value) {
  assert(ds && key);   /* value NULL: only whether the key is there */
  for (size_t i = 0; i < ds->nmeta; i++)
    if (!ds->meta[i].text && strcmp(ds->meta[i].key, key) == 0) {
      if (value) *value = ds->meta[i].number;
      return 1;
    }
  return 0;
}

const char *ds_dataset_get_text(const ds_dataset *ds, const char *key) {
  assert(ds && key);
  for (size_t i = 0; i < ds->nmeta; i++)
    if (ds->meta[i].text && strcmp(ds->meta[i].key, key) == 0) return ds->meta[i].text;
  return NULL;
}

ds_status ds_dataset_copy_meta(ds_dataset *dst, const ds_dataset *src) {
  assert(dst && src && dst != src);
  for (size_t i = 0; i < src->nmeta; i++) {
    const ds_meta *m = &src->meta[i];
    ds_status st = m->text ? ds_dataset_set_text(dst, m->key, m->text)
                           : ds_dataset_set_number(dst, m->key, m->number);
    if (st) return st;
  }
  return DS_OK;
}

static ds_dataset *copy_range(const ds_dataset *ds, size_t first, size_t count, ds_error *err) {
  assert(!ds->fill);   /* completed by its reader (ds_dataset_fill_all) */
  ds_dataset *out = ds_dataset_new(count);
  if (!out) goto nomem;
  for (size_t c = 0; c < ds->nchannels; c++) {
    double *v = ds_dataset_add(out, ds->channels[c].name, ds->channels[c].unit, err);
    if (!v) {
      ds_dataset_free(out);
      return NULL;
    }
    if (count) memcpy(v, ds->channels[c].values + first, count * sizeof *v);
  }
  if (ds_dataset_copy_meta(out, ds)) {
    ds_dataset_free(out);
    goto nomem;
  }
  return out;
nomem:
  ds_fail(err, DS_ENOMEM, "out of memory copying a data set");
  return NULL;
}

ds_dataset *ds_dataset_copy(const ds_dataset *ds) {
  return copy_range(ds, 0, ds->nsamples, NULL);
}

ds_dataset *ds_dataset_slice(const ds_dataset *ds, double t0, double t1, ds_error *err) {
  const double *t = ds_dataset_values(ds, "t", err);
  if (!t) return NULL;
  if (!(t1 >= t0)) {
    ds_fail(err, DS_EINVAL, "slice end %g s is before its start %g s", t1, t0);
    return NULL;
  }
  size_t first = 0, last = ds->nsamples;
  while (first < ds->nsamples && t[first] < t0) first++;
  while (last > first && t[last - 1] > t1) last--;
  return copy_range(ds, first, last - first, err);
}

ds_status ds_dataset_sample_interval(const ds_dataset *ds, double *dt, ds_error *err) {
  const double *t = ds_dataset_values(ds, "t", err);
  if (!t) return DS_EINVAL;
  size_t n = ds->nsamples;
  if (n < 2) return ds_fail(err, DS_EINVAL, "data set has %zu samples; need at least 2", n);
  double h = (t[n - 1] - t[0]) / (double)(n - 1);
  if (!(h > 0)) return ds_fail(err, DS_EINVAL, "sample times do not increase");
  /* Stamps printed with few digits (6 decimals at 600 Hz) sit off the grid
  ** by up to half their last digit: accept any stamp within a stated
  ** fraction of a step of t0 + i h, and say how far the worst one is. */
  size_t worst = 0;
  double dev = 0;
  for (size_t i = 1; i < n; i++) {
    double d = fabs(t[i] - (t[0] + (double)i * h));
    if (d > dev) dev = d, worst = i;
  }
  if (dev > DS_UNIFORM_STEP_FRACTION * h)
    return ds_fail(err, DS_EINVAL,
                   "sample times are not uniform: sample %zu (t = %.9g s) is %.3g steps (%.3g s) from the uniform "
                   "grid of step %.9g s (accepted: %g of a step, for stamps rounded to the printed digits); for "
                   "gaps, resample onto a uniform grid first (ds:resample(rate_hz))",
                   worst + 1, t[worst], dev / h, dev, h, DS_UNIFORM_STEP_FRACTION);
  *dt = h;
  return DS_OK;
}

ds_dataset *ds_dataset_resample(const ds_dataset *ds, double dt, ds_error *err) {
  assert(!ds->fill);
  const double *t = ds_dataset_values(ds, "t", err);
  if (!t) return NULL;
  size_t n = ds->nsamples;
  if (n < 2) {
    ds_fail(err, DS_EINVAL, "data set has %zu samples; need at least 2 to resample", n);
    return NULL;
  }
  if (!(dt > 0) || !isfinite(dt)) {
    ds_fail(err, DS_EINVAL, "resampling step must be positive (got %g s)", dt);
    return NULL;
  }
  for (size_t i = 1; i < n; i++)
    if (!(t[i] > t[i - 1])) {
      ds_fail(err, DS_EINVAL, "sample times must increase to resample: t[%zu] = %g is not after t[%zu] = %g", i + 1,
              t[i], i, t[i - 1]);
      return NULL;
    }
  double span = t[n - 1] - t[0];
  /* the grid ends at the last sample, allowing for the rounding of span/dt */
  double steps = floor(span / dt * (1 + 1e-12) + 1e-9);
  if (steps > 1e9) {
    ds_fail(err, DS_EINVAL, "resampling %g s at %g s steps would need %.3g samples (limit 1e9)", span, dt, steps + 1);
    return NULL;
  }
  size_t m = (size_t)steps + 1;
  ds_dataset *out = ds_dataset_new(m);
  if (!out) goto nomem;
  double *tn = ds_dataset_add_unset(out, "t", ds_dataset_find(ds, "t")->unit, err);
  if (!tn) goto fail;
  for (size_t j = 0; j < m; j++) tn[j] = t[0] + (double)j * dt;
  for (size_t c = 0; c < ds->nchannels; c++) {
    const ds_channel *ch = &ds->channels[c];
    if (strcmp(ch->name, "t") == 0) continue;
    double *v = ds_dataset_add_unset(out, ch->name, ch->unit, err);
    if (!v) goto fail;
    size_t i = 0;   /* t[i] <= tn[j] < t[i + 1]: one pass, both grids increase */
    for (size_t j = 0; j < m; j++) {
      while (i + 2 < n && t[i + 1] <= tn[j]) i++;
      double s = (tn[j] - t[i]) / (t[i + 1] - t[i]);
      v[j] = s == 0 ? ch->values[i] : ch->values[i] + s * (ch->values[i + 1] - ch->values[i]);
    }
  }
  if (ds_dataset_copy_meta(out, ds)) goto nomem;
  return out;
nomem:
  ds_fail(err, DS_ENOMEM, "out of memory resampling %zu samples", n);
fail:
  ds_dataset_free(out);
  return NULL;
}
