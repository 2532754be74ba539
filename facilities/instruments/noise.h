/*
** noise.h — a facility's noise set: named noise sources as plain data, so a
** spec can be copied to worker threads, scaled by name for sensitivity
** studies (noise_set:scaled{ balance = 2 }) and switched off (noise.none()).
** The facility that owns the set decides how each named source corrupts its
** measurements; every draw comes from the run's Philox stream for that
** source's name (rng.h).
*/
#ifndef DS_NOISE_H
#define DS_NOISE_H

#include <stddef.h>
#include "ds_status.h"

#define DS_NOISE_MAX_SOURCES 16

typedef enum ds_noise_kind {
  DS_NOISE_WHITE,     /* Gaussian white: sigma, or fraction_of_full_scale */
  DS_NOISE_DRYDEN,    /* turbulence: intensity (σ/V), length_scale_m */
  DS_NOISE_TONE,      /* periodic: amplitude (fraction), blades, or frequency_hz */
  DS_NOISE_BIAS,      /* constant offset: sigma of the per-run draw */
  DS_NOISE_DRIFT      /* linear drift: sigma of the per-run rate */
} ds_noise_kind;

typedef struct ds_noise_source {
  char name[32];                  /* balance, q, turbulence, encoder, ... */
  ds_noise_kind kind;
  double sigma;                   /* SI units of the measured quantity */
  double fraction_of_full_scale;  /* white noise given relative to full scale */
  double intensity;               /* Dryden σ_u / V */
  double length_scale_m;          /* Dryden L */
  double amplitude;               /* tone amplitude (fraction of the signal) */
  double blades;                  /* tone: blades × rpm / 60 */
  double frequency_hz;            /* tone frequency when not from blades */
  double scale;                   /* multiplier applied to the magnitude; 1 by default */
} ds_noise_source;

typedef struct ds_noise_set {
  size_t count;
  ds_noise_source source[DS_NOISE_MAX_SOURCES];
} ds_noise_set;

/* The source named `name`, or NULL. */
const ds_noise_source *ds_noise_find(const ds_noise_set *set, const char *name);
ds_noise_source *ds_noise_find_mut(ds_noise_set *set, const char *name);
/* Adds or replaces a source. */
ds_status ds_noise_put(ds_noise_set *set, const ds_noise_source *src, ds_error *err);
/* Effective magnitude factor of a source (scale; 0 when absent). */
double ds_noise_scale(const ds_noise_set *set, const char *name);

#endif
