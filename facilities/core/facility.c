/*
** facility.c — the machinery every technique shares (facility.h): specs
** built, checked, copied and addressed by name from their one field
** declaration, and noise parameters addressed by name.
*/
#include "facility.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "units.h"

/* ------------------------------------------------------ declared fields */

static double *num_ptr(ds_facility *f, const ds_field *d) {
  assert(d->type == DS_FIELD_NUMBER || d->type == DS_FIELD_INTEGER);
  return (double *)((char *)f + d->offset);
}

static int *int_ptr(ds_facility *f, const ds_field *d) {
  assert(d->type == DS_FIELD_OPTION || d->type == DS_FIELD_BOOLEAN);
  return (int *)((char *)f + d->offset);
}

static size_t option_count(const ds_field *d) {
  size_t n = 0;
  while (d->options && d->options[n]) n++;
  return n;
}

ds_facility *ds_facility_new(const ds_facility_ops *ops) {
  assert(ops && ops->decl && ops->spec_size >= sizeof(ds_facility));
  ds_facility *f = calloc(1, ops->spec_size);
  if (!f) return NULL;
  f->ops = ops;
  for (size_t i = 0; i < ops->ndecl; i++) {
    const ds_field *d = &ops->decl[i];
    assert(d->offset + sizeof(double) <= ops->spec_size);
    if (d->type == DS_FIELD_NUMBER || d->type == DS_FIELD_INTEGER)
      *num_ptr(f, d) = d->default_value;
    else
      *int_ptr(f, d) = (int)d->default_value;
  }
  if (ops->default_noise) ops->default_noise(&f->noise);
  return f;
}

ds_facility *ds_facility_clone_plain(const ds_facility *f) {
  assert(f && f->ops->spec_size >= sizeof *f);
  ds_facility *c = malloc(f->ops->spec_size);
  if (c) memcpy(c, f, f->ops->spec_size);
  return c;
}

void ds_facility_destroy_plain(ds_facility *f) { free(f); }

const ds_field *ds_facility_find_field(const ds_facility_ops *ops, const char *name) {
  for (size_t i = 0; ops->decl && i < ops->ndecl; i++)
    if (strcmp(ops->decl[i].name, name) == 0) return &ops->decl[i];
  return NULL;
}

const char *ds_facility_field_name(const ds_facility_ops *ops, size_t i) {
  return i < ops->ndecl ? ops->decl[i].name : NULL;
}

double ds_field_value(const ds_facility *f, const ds_field *d) {
  if (d->type == DS_FIELD_NUMBER || d->type == DS_FIELD_INTEGER) return *num_ptr((ds_facility *)f, d);
  return *int_ptr((ds_facility *)f, d);
}

const char *ds_field_option_name(const ds_facility *f, const ds_field *d) {
  assert(d->type == DS_FIELD_OPTION);
  int i = *int_ptr((ds_facility *)f, d);
  return i >= 0 && (size_t)i < option_count(d) ? d->options[i] : "?";
}

ds_status ds_field_check(const ds_field *d, double v, ds_error *err) {
  char got[64], lo[64], hi[64];
  const char *u = d->unit;
  if (d->type == DS_FIELD_OPTION) {
    size_t n = option_count(d);
    if (!(v >= 0 && v < (double)n && v == floor(v)))
      return ds_fail(err, DS_EINVAL, "field '%s' must be one of its %zu options (got index %g)", d->name, n, v);
    return DS_OK;
  }
  if (d->type == DS_FIELD_BOOLEAN) {
    if (!(v == 0 || v == 1)) return ds_fail(err, DS_EINVAL, "field '%s' must be true or false (got %g)", d->name, v);
    return DS_OK;
  }
  if (isnan(v)) {
    if (d->flags & DS_FIELD_AUTO) return DS_OK;
    return ds_fail(err, DS_EINVAL, "field '%s' must be a number (got NaN)", d->name);
  }
  if (isinf(v)) return ds_fail(err, DS_EINVAL, "field '%s' must be finite (got %s)", d->name, v > 0 ? "inf" : "-inf");
  if (d->type == DS_FIELD_INTEGER && v != floor(v))
    return ds_fail(err, DS_EINVAL, "field '%s' must be a whole number (got %g)", d->name, v);
  int below = ((d->flags & DS_FIELD_GE_MIN) && !(v >= d->min)) || ((d->flags & DS_FIELD_GT_MIN) && !(v > d->min));
  int above = ((d->flags & DS_FIELD_LE_MAX) && !(v <= d->max)) || ((d->flags & DS_FIELD_LT_MAX) && !(v < d->max));
  if (!below && !above) return DS_OK;
  dsl_format_value(got, sizeof got, v, u);
  unsigned has_min = d->flags & (DS_FIELD_GE_MIN | DS_FIELD_GT_MIN), has_max = d->flags & (DS_FIELD_LE_MAX | DS_FIELD_LT_MAX);
  if (has_min && !has_max) {
    if (d->min == 0)
      return ds_fail(err, DS_EINVAL, "field '%s' must %s (got %s)", d->name,
                     (d->flags & DS_FIELD_GT_MIN) ? "be positive" : "not be negative", got);
    return ds_fail(err, DS_EINVAL, "field '%s' must be %s %s (got %s)", d->name,
                   (d->flags & DS_FIELD_GT_MIN) ? "greater than" : "at least", dsl_format_value(lo, sizeof lo, d->min, u), got);
  }
  if (has_max && !has_min)
    return ds_fail(err, DS_EINVAL, "field '%s' must be %s %s (got %s)", d->name,
                   (d->flags & DS_FIELD_LT_MAX) ? "less than" : "at most", dsl_format_value(hi, sizeof hi, d->max, u), got);
  return ds_fail(err, DS_EINVAL, "field '%s' must lie in %s%s, %s%s (got %s)", d->name,
                 (d->flags & DS_FIELD_GT_MIN) ? "(" : "[", dsl_format_value(lo, sizeof lo, d->min, u),
                 dsl_format_value(hi, sizeof hi, d->max, u), (d->flags & DS_FIELD_LT_MAX) ? ")" : "]", got);
}

ds_status ds_facility_check(const ds_facility *f, ds_error *err) {
  const ds_facility_ops *ops = f->ops;
  ds_status st;
  for (size_t i = 0; i < ops->ndecl; i++)
    if ((st = ds_field_check(&ops->decl[i], ds_field_value(f, &ops->decl[i]), err)) != DS_OK) return st;
  if (ops->check && (st = ops->check(f, err)) != DS_OK) return st;
  if (ops->noise_sources) return ds_facility_check_noise_names(&f->noise, ops->noise_sources, ops->name, err);
  return DS_OK;
}

static ds_status unknown_field(const ds_facility_ops *ops, const char *name, ds_error *err) {
  char list[512] = "";
  size_t used = 0;
  for (size_t i = 0; i < ops->ndecl && used + 48 < sizeof list; i++)
    used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", ops->decl[i].name);
  return ds_fail(err, DS_ENOTFOUND, "%s has no field '%s' (its fields: %s; noise parameters as noise.<source>[.<param>])",
                 ops->name, name, list);
}

ds_status ds_facility_set(ds_facility *f, const char *name, double value, int campaign, ds_error *err) {
  const ds_facility_ops *ops = f->ops;
  if (strncmp(name, "noise.", 6) == 0) return ds_facility_noise_set(&f->noise, name, value, err);
  const ds_field *d = ds_facility_find_field(ops, name);
  if (!d) return unknown_field(ops, name, err);
  if (campaign && !(d->flags & DS_FIELD_VARY))
    return ds_fail(err, DS_EINVAL, "%s field '%s' is fixed for a campaign (it cannot be varied)", ops->name, name);
  ds_status st = ds_field_check(d, value, err);
  if (st != DS_OK) return st;
  /* Validate the whole spec on a copy, so a value that breaks a check
  ** across fields leaves f as it was. */
  ds_facility *tmp = ds_facility_clone_plain(f);
  if (!tmp) return ds_fail(err, DS_ENOMEM, "out of memory setting field '%s'", name);
  if (d->type == DS_FIELD_NUMBER || d->type == DS_FIELD_INTEGER)
    *num_ptr(tmp, d) = value;
  else
    *int_ptr(tmp, d) = (int)value;
  st = ds_facility_check(tmp, err);
  if (st == DS_OK) memcpy(f, tmp, ops->spec_size);
  free(tmp);
  return st;
}

ds_status ds_facility_get(const ds_facility *f, const char *name, double *value, ds_error *err) {
  const ds_facility_ops *ops = f->ops;
  if (strncmp(name, "noise.", 6) == 0) return ds_facility_noise_get(&f->noise, name, value, err);
  const ds_field *d = ds_facility_find_field(ops, name);
  if (!d) return unknown_field(ops, name, err);
  *value = ds_field_value(f, d);
  return DS_OK;
}

/* ------------------------------------------------------------ noise fields */

static double *noise_param(ds_noise_source *s, const char *param) {
  if (!param || strcmp(param, "scale") == 0) return &s->scale;
  if (strcmp(param, "sigma") == 0) return &s->sigma;
  if (strcmp(param, "fraction_of_full_scale") == 0) return &s->fraction_of_full_scale;
  if (strcmp(param, "intensity") == 0) return &s->intensity;
  if (strcmp(param, "length_scale") == 0) return &s->length_scale_m;
  if (strcmp(param, "amplitude") == 0) return &s->amplitude;
  if (strcmp(param, "blades") == 0) return &s->blades;
  if (strcmp(param, "rpm") == 0) return &s->rpm;
  if (strcmp(param, "frequency") == 0) return &s->frequency_hz;
  return NULL;
}

/* Splits "noise.<source>[.<param>]"; returns 0 when field is not of that form. */
static int split_noise_field(const char *field, char source[32], const char **param) {
  if (strncmp(field, "noise.", 6) != 0) return 0;
  const char *s = field + 6;
  const char *dot = strchr(s, '.');
  size_t len = dot ? (size_t)(dot - s) : strlen(s);
  if (len == 0 || len >= 32) return 0;
  memcpy(source, s, len);
  source[len] = '\0';
  *param = dot ? dot + 1 : NULL;
  return 1;
}

ds_status ds_facility_noise_set(ds_noise_set *set, const char *field, double value, ds_error *err) {
  char source[32];
  const char *param;
  if (!split_noise_field(field, source, &param)) return DS_ENOTFOUND;
  ds_noise_source *s = ds_noise_find_mut(set, source);
  if (!s) return ds_fail(err, DS_ENOTFOUND, "the noise set has no source '%s'", source);
  double *p = noise_param(s, param);
  if (!p) return ds_fail(err, DS_ENOTFOUND, "noise source '%s' has no parameter '%s'", source, param);
  if (!(value >= 0)) return ds_fail(err, DS_EINVAL, "%s must not be negative (got %g)", field, value);
  *p = value;
  return DS_OK;
}

ds_status ds_facility_noise_get(const ds_noise_set *set, const char *field, double *value, ds_error *err) {
  char source[32];
  const char *param;
  if (!split_noise_field(field, source, &param)) return DS_ENOTFOUND;
  ds_noise_source *s = ds_noise_find_mut((ds_noise_set *)set, source);
  if (!s) return ds_fail(err, DS_ENOTFOUND, "the noise set has no source '%s'", source);
  double *p = noise_param(s, param);
  if (!p) return ds_fail(err, DS_ENOTFOUND, "noise source '%s' has no parameter '%s'", source, param);
  *value = *p;
  return DS_OK;
}

ds_status ds_facility_check_noise_names(const ds_noise_set *set, const char *const known[],
                                        const char *facility, ds_error *err) {
  for (size_t i = 0; i < set->count; i++) {
    const char *n = set->source[i].name;
    int found = 0;
    for (const char *const *k = known; *k; k++) found |= strcmp(*k, n) == 0;
    if (found) continue;
    char list[256] = "";
    size_t used = 0;
    for (const char *const *k = known; *k && used < sizeof list - 40; k++)
      used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", k == known ? "" : ", ", *k);
    return ds_fail(err, DS_EINVAL, "%s has no noise source '%s' (%s)", facility, n, list);
  }
  return DS_OK;
}
