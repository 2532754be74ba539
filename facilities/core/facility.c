/*
** facility.c — the parts of the facility interface shared by every
** technique (facility.h): addressing noise parameters by name.
*/
#include "facility.h"

#include <stdio.h>
#include <string.h>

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
