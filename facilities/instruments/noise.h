/*
** noise.h — a facility's noise set: named noise sources as plain data, so a
** spec can be copied to worker threads, scaled by name for sensitivity
** studies (noise_set:scaled{ balance = 2 }) and switched off (noise.none()).
** The facility that owns the set decides how each named source corrupts its
** measurements; every draw comes from the run's Philox stream for that
** source's name (rng.h).
**
** Tones (noise.tone): a sinusoid that multiplies the channel it is attached
** to, x ← x (1 + a sin φ(t)), so `amplitude` a is a fraction of the signal
** (1 % of q for the VST fan's blade-passing tone in q, methods.md). Its
** frequency is `frequency_hz`, or blades × rpm / 60 with the source's own
** `rpm` or, when it has none, the fan speed the facility supplies per sample
** (the VST fan, whose rpm varies in time). The phase is the integral of
** 2π f(t) (trapezoidal, exact for a piecewise-linear f) plus a start phase
** drawn uniformly on [0, 2π) from the source's Philox stream, so each run
** has its own phase and the same run index gives the same tone. A tone is
** applied to the samples as recorded (like white noise, after the
** anti-alias filter); a tone at or above the record's Nyquist frequency is
** an error rather than a silent alias.
*/
#ifndef DS_NOISE_H
#define DS_NOISE_H

#include <stddef.h>
#include <stdint.h>
#include "ds_status.h"

#define DS_NOISE_MAX_SOURCES 16

typedef enum ds_noise_kind {
  DS_NOISE_WHITE,     /* Gaussian white: sigma, or fraction_of_full_scale */
  DS_NOISE_DRYDEN,    /* turbulence: intensity (σ/V), length_scale_m */
  DS_NOISE_TONE,      /* periodic: amplitude (fraction), frequency_hz or blades [× rpm] */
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
  double rpm;                     /* tone: fan speed; 0 = the facility's (per sample) */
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

/* Which kinds a channel takes: bit (1u << kind). */
#define DS_NOISE_KIND(k) (1u << (k))
/* DS_OK when the set has no source `name` or its kind is in `allowed`;
** otherwise an error naming the facility, the source and the kinds it takes
** (a source no channel would read must not be silently ignored). */
ds_status ds_noise_check_kind(const ds_noise_set *set, const char *name, unsigned allowed,
                              const char *facility, ds_error *err);

/* ---- tones ---- */

/* Checks a tone's frequency specification: exactly one of frequency_hz > 0
** or blades > 0; rpm only with blades; and, when has_fan_rpm is 0 (the
** facility supplies no fan speed), blades need the source's own rpm. The
** message names the source. */
ds_status ds_noise_tone_check(const ds_noise_source *s, int has_fan_rpm, ds_error *err);

/* Start phase (rad, uniform on [0, 2π)) of the tone of source `stream`
** for run (seed, run_index): the first draw of that Philox stream. */
double ds_noise_tone_phase(uint64_t seed, uint64_t run_index, const char *stream);

/* Low level: x[k] ← x[k] (1 + amplitude sin φ_k), φ_0 = phase0_rad,
** φ_k = φ_{k−1} + π (f_{k−1} + f_k)(t_k − t_{k−1}), with f = frequency_hz[k]
** per sample (Hz). t must increase. Errors (nothing written) when any f is
** negative or not below the Nyquist frequency 1 / (2 Δt) of its interval. */
ds_status ds_noise_tone_apply(double amplitude, double phase0_rad, const double *t_s,
                              const double *frequency_hz, size_t n, double *x, ds_error *err);

/* One call for a facility: corrupts x[0..n) (times t_s) with tone source s
** (amplitude × scale; a source of another kind is an error). Frequency from
** the source (frequency_hz, or blades × rpm / 60), else blades × fan_rpm[k]
** / 60 per sample; fan_rpm may be NULL when the source does not need it.
** The start phase comes from stream `stream` (NULL: the source's name), so
** a facility names the wind-off record's stream differently (e.g.
** "balance:tare"). No allocation. */
ds_status ds_noise_tone_corrupt(const ds_noise_source *s, uint64_t seed, uint64_t run_index,
                                const char *stream, const double *t_s, const double *fan_rpm,
                                size_t n, double *x, ds_error *err);

#endif
