/*
** names.c — nearest-name suggestions (names.h).
*/
#include "names.h"

#include <string.h>

size_t ds_edit_distance(const char *a, const char *b) {
  size_t la = strlen(a), lb = strlen(b);
  if (la > 63 || lb > 63) return 99;
  size_t row[64];
  for (size_t j = 0; j <= lb; j++) row[j] = j;
  for (size_t i = 1; i <= la; i++) {
    size_t prev = row[0];
    row[0] = i;
    for (size_t j = 1; j <= lb; j++) {
      size_t cur = row[j];
      size_t sub = prev + (a[i - 1] != b[j - 1]);
      size_t best = row[j] + 1 < row[j - 1] + 1 ? row[j] + 1 : row[j - 1] + 1;
      row[j] = sub < best ? sub : best;
      prev = cur;
    }
  }
  return row[lb];
}

const char *ds_nearest_name(const char *key, const char *const *names, size_t n) {
  const char *nearest = NULL;
  size_t best = 3;
  for (size_t i = 0; i < n && names[i]; i++) {
    size_t d = ds_edit_distance(key, names[i]);
    const char *dot = strrchr(names[i], '.');
    if (dot && strcmp(dot + 1, key) == 0) d = 1;   /* "station" for "balance.station" */
    if (d < best) best = d, nearest = names[i];
  }
  return nearest;
}
