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

#include "names.h"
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

/* v in the field's unit, %.6g, without the unit. */
static const char *in_unit(char *buf, size_t size, double v, const char *unit) {
  double shown = v;
  if (unit && *unit) dsl_unit_from_si(unit, v, &shown);
  snprintf(buf, size, "%.6g", shown);
  return buf;
}

const char *ds_field_default_text(const ds_field *d, char *buf, size_t size) {
  if (d->type == DS_FIELD_OPTION) {
    size_t i = (size_t)d->default_value;
    snprintf(buf, size, "\"%s\"", i < option_count(d) ? d->options[i] : "?");
  } else if (d->type == DS_FIELD_BOOLEAN) {
    snprintf(buf, size, "%s", d->default_value != 0 ? "true" : "false");
  } else if (isnan(d->default_value)) {
    snprintf(buf, size, "auto");
  } else {
    in_unit(buf, size, d->default_value, d->unit);
  }
  return buf;
}

const char *ds_field_range_text(const ds_field *d, char *buf, size_t size) {
  char lo[40], hi[40];
  size_t used = 0;
  buf[0] = '\0';
  if (d->type == DS_FIELD_OPTION) {
    for (size_t i = 0; i < option_count(d) && used < size; i++)
      used += (size_t)snprintf(buf + used, size - used, "%s\"%s\"", i ? ", " : "", d->options[i]);
    return buf;
  }
  if (d->type == DS_FIELD_BOOLEAN) {
    snprintf(buf, size, "true, false");
    return buf;
  }
  unsigned has_min = d->flags & (DS_FIELD_GE_MIN | DS_FIELD_GT_MIN), has_max = d->flags & (DS_FIELD_LE_MAX | DS_FIELD_LT_MAX);
  in_unit(lo, sizeof lo, d->min, d->unit);
  in_unit(hi, sizeof hi, d->max, d->unit);
  if (has_min && has_max)
    snprintf(buf, size, "%s%s, %s%s", (d->flags & DS_FIELD_GT_MIN) ? "(" : "[", lo, hi, (d->flags & DS_FIELD_LT_MAX) ? ")" : "]");
  else if (has_min)
    snprintf(buf, size, "%s %s", (d->flags & DS_FIELD_GT_MIN) ? ">" : "≥", lo);
  else if (has_max)
    snprintf(buf, size, "%s %s", (d->flags & DS_FIELD_LT_MAX) ? "<" : "≤", hi);
  else
    snprintf(buf, size, "any");
  if (d->type == DS_FIELD_INTEGER) {
    used = strlen(buf);
    snprintf(buf + used, size - used, ", whole");
  }
  return buf;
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
  const char *names[256] = { NULL };
  size_t n = 0;
  for (; n < ops->ndecl && n < 256; n++) names[n] = ops->decl[n].name;
  const char *nearest = ds_nearest_name(name, names, n);
  if (nearest) return ds_fail(err, DS_ENOTFOUND, "%s has no field '%s' (did you mean '%s'?)", ops->name, name, nearest);
  char list[512] = "";
  size_t used = 0;
  for (size_t i = 0; i < n && used + 48 < sizeof list; i++)
    used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", names[i]);
  return ds_fail(err, DS_ENOTFOUND, "%s has no field '%s' (its fields: %s; noise parameters as noise.<source>[.<param>])",
                 ops->name, name, list);
}

/* 1 when the <source> of "noise.<source>[.<param>]" is in the set. */
static int has_source(const ds_noise_set *set, const char *field) {
  char source[32];
  const char *dot = strchr(field + 6, '.');
  snprintf(source, sizeof source, "%.*s", dot ? (int)(dot - field - 6) : 31, field + 6);
  return ds_noise_find(set, source) != NULL;
}

/* "noise.<source>..." of a source the set does not hold: what it holds,
** the nearest name, and how to add one the facility knows. */
static ds_status missing_source(const ds_facility_ops *ops, const ds_noise_set *set, const char *field, ds_status st,
                                ds_error *err) {
  char source[32];
  const char *dot = strchr(field + 6, '.');
  snprintf(source, sizeof source, "%.*s", dot ? (int)(dot - field - 6) : 31, field + 6);
  int known = 0;
  for (const char *const *k = ops->noise_sources; k && *k; k++) known |= strcmp(*k, source) == 0;
  char held[256] = "";
  size_t used = 0;
  const char *names[DS_NOISE_MAX_SOURCES] = { NULL };
  for (size_t i = 0; i < set->count && used + 40 < sizeof held; i++) {
    names[i] = set->source[i].name;
    used += (size_t)snprintf(held + used, sizeof held - used, "%s%s", i ? ", " : "", set->source[i].name);
  }
  const char *nearest = ds_nearest_name(source, names, set->count);
  if (!nearest && ops->noise_sources) nearest = ds_nearest_name(source, ops->noise_sources, (size_t)-1);
  if (nearest && strcmp(nearest, source) != 0 && !known)
    return ds_fail(err, st, "%s: the noise set has no source '%s' (did you mean '%s'? it holds: %s)", field, source, nearest,
                   set->count ? held : "nothing");
  if (known)
    return ds_fail(err, st,
                   "%s: the noise set holds no '%s' (it holds: %s); add the source first, e.g. "
                   "f:with{ noise = f.noise:with{ %s = noise.white{...} } } (docs/reference/noise.md)",
                   field, source, set->count ? held : "nothing", source);
  return ds_fail(err, st, "%s: %s has no noise source '%s' (it takes: %s)", field, ops->name, source, held);
}

ds_status ds_facility_set(ds_facility *f, const char *name, double value, int campaign, ds_error *err) {
  const ds_facility_ops *ops = f->ops;
  if (strncmp(name, "noise.", 6) == 0) {
    ds_status st = ds_facility_noise_set(&f->noise, name, value, err);
    return st == DS_ENOTFOUND && !has_source(&f->noise, name) ? missing_source(ops, &f->noise, name, st, err) : st;
  }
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
  if (strncmp(name, "noise.", 6) == 0) {
    ds_status st = ds_facility_noise_get(&f->noise, name, value, err);
    return st == DS_ENOTFOUND && !has_source(&f->noise, name) ? missing_source(ops, &f->noise, name, st, err) : st;
  }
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

static ds_status no_param(const char *source, const char *param, ds_error *err) {
  static const char *const params[] = { "scale",     "sigma", "fraction_of_full_scale", "intensity", "length_scale",
                                        "amplitude", "blades", "rpm", "frequency", NULL };
  const char *nearest = ds_nearest_name(param, params, (size_t)-1);
  if (nearest) return ds_fail(err, DS_ENOTFOUND, "noise source '%s' has no parameter '%s' (did you mean '%s'?)", source, param, nearest);
  return ds_fail(err, DS_ENOTFOUND, "noise source '%s' has no parameter '%s' (parameters: scale, sigma, "
                 "fraction_of_full_scale, intensity, length_scale, amplitude, blades, rpm, frequency)", source, param);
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
  if (!p) return no_param(source, param, err);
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
  if (!p) return no_param(source, param, err);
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

/* ------------------------------------------------ plausibility warnings */

int ds_unit_slip(double v, const char *const suspects[], const char *intended, char *buf, size_t size) {
  buf[0] = '\0';
  for (const char *const *u = suspects; *u; u++) {
    double per = dsl_unit_si(*u);
    if (strcmp(*u, "meter") == 0 || strcmp(*u, "sec") == 0) per = 1;
    if (!(per > 0)) continue;
    double n = v / per, n10 = n * 10;
    /* a number a person types: whole, or with one decimal, between 0.1 and 1e5 */
    if (!(fabs(n) >= 0.1 && fabs(n) <= 1e5) || fabs(n10 - round(n10)) > 1e-9 * fabs(n10)) continue;
    char num[32];
    snprintf(num, sizeof num, "%.6g", n);
    if (strcmp(*u, "meter") == 0)
      snprintf(buf, size, " (a bare %s is metres: was %s*%s meant?)", num, num, intended);
    else
      snprintf(buf, size, " (it is exactly %s*%s: was %s*%s meant?)", num, *u, num, intended);
    return 1;
  }
  return 0;
}

void ds_note_body(const ds_body *b, ds_note_fn note, void *ctx) {
  double d = b->diameter_m, volume = M_PI / 6 * d * d * d;
  if (!(d > 0) || !(b->mass_kg > 0)) return;
  double rho = b->mass_kg / volume;
  if (rho >= 10 && rho <= 20000) return;
  char msg[512], slip[128];
  static const char *const lengths[] = { "meter", NULL };
  ds_unit_slip(d, lengths, "inch", slip, sizeof slip);
  snprintf(msg, sizeof msg,
           "model density %.3g kg/m^3 (mass %.4g kg over the volume of a %.4g m sphere) is %s any wind-tunnel model "
           "(10 to 20000 kg/m^3): is the diameter or the mass in the wrong unit?%s",
           rho, b->mass_kg, d, rho < 10 ? "lighter than" : "denser than", slip);
  note(ctx, msg);
}

void ds_note_tunnel(const char *facility, const ds_tunnel_range *r, const ds_body *b, double V, double rho, double a,
                    double mu, double frequency_hz, ds_note_fn note, void *ctx) {
  char msg[512], slip[128];
  static const char *const speeds[] = { "rpm", NULL };   /* not Hz: 1 Hz and 1 m/s are the same number */
  static const char *const rates[] = { "deg", "rpm", NULL };
  double d = b->diameter_m;
  double mach = V / a;
  if (a > 0 && !(mach >= r->mach_min && mach <= r->mach_max)) {
    ds_unit_slip(V, speeds, "mps", slip, sizeof slip);
    snprintf(msg, sizeof msg, "Mach %.3g (velocity %.4g m/s over a speed of sound of %.4g m/s) is outside the %s's "
             "range (%.3g to %.3g)%s", mach, V, a, facility, r->mach_min, r->mach_max, slip);
    note(ctx, msg);
  }
  double re = rho * V * d / mu;
  if (mu > 0 && !(re >= r->reynolds_min && re <= r->reynolds_max)) {
    static const char *const lengths[] = { "meter", NULL };
    ds_unit_slip(d, lengths, "inch", slip, sizeof slip);
    snprintf(msg, sizeof msg, "Reynolds number %.3g (ρVd/μ on the %.4g m diameter at %.4g m/s) is outside the %s's "
             "range (%.3g to %.3g): is the diameter or the velocity in the wrong unit?%s", re, d, V, facility,
             r->reynolds_min, r->reynolds_max, slip);
    note(ctx, msg);
  }
  if (frequency_hz > 0 && V > 0) {
    double k = 2 * M_PI * frequency_hz * d / (2 * V);
    if (!(k >= r->k_min && k <= r->k_max)) {
      ds_unit_slip(frequency_hz, rates, "Hz", slip, sizeof slip);
      snprintf(msg, sizeof msg, "reduced frequency k = ωd/2V = %.3g (%.4g Hz, %.4g m, %.4g m/s) is outside the %.3g to "
               "%.3g of dynamic-stability tests%s", k, frequency_hz, d, V, r->k_min, r->k_max, slip);
      note(ctx, msg);
    }
  }
}
