/*
** noise.c — look-up and update of named noise sources (noise.h).
*/
#include "noise.h"

#include <string.h>

const ds_noise_source *ds_noise_find(const ds_noise_set *set, const char *name) {
  for (size_t i = 0; i < set->count; i++)
    if (strcmp(set->source[i].name, name) == 0) return &set->source[i];
  return NULL;
}

ds_noise_source *ds_noise_find_mut(ds_noise_set *set, const char *name) {
  return (ds_noise_source *)ds_noise_find(set, name);
}

ds_status ds_noise_put(ds_noise_set *set, const ds_noise_source *src, ds_error *err) {
  if (!src->name[0]) return ds_fail(err, DS_EINVAL, "a noise source needs a name");
  ds_noise_source *slot = ds_noise_find_mut(set, src->name);
  if (!slot) {
    if (set->count == DS_NOISE_MAX_SOURCES)
      return ds_fail(err, DS_EINVAL, "a noise set holds at most %d sources", DS_NOISE_MAX_SOURCES);
    slot = &set->source[set->count++];
  }
  *slot = *src;
  return DS_OK;
}

double ds_noise_scale(const ds_noise_set *set, const char *name) {
  const ds_noise_source *s = ds_noise_find(set, name);
  return s ? s->scale : 0.0;
}
