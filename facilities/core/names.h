/*
** names.h — "did you mean": the nearest of a list of names to a misspelt
** one, for every error that refuses an unknown name (table fields in
** argcheck.c, facility fields and noise sources in facility.c, campaign
** vary fields), so that all of them suggest alike.
*/
#ifndef DS_NAMES_H
#define DS_NAMES_H

#include <stddef.h>

/* Levenshtein distance between a and b (99 for names longer than 63). */
size_t ds_edit_distance(const char *a, const char *b);

/* The name of names[0..n) (n = (size_t)-1: until a NULL entry) nearest to
** key and within 2 edits, or NULL. A name that `key` is the last dotted
** part of ("station" for "balance.station") also counts as near. */
const char *ds_nearest_name(const char *key, const char *const *names, size_t n);

#endif
