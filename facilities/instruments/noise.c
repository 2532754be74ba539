/*
** noise.c — look-up and update of named noise sources (noise.h).
*/
#include "noise.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rng.h"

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

/* ---------------------------------------------------------------- tones */

static ds_status tone_spec_check(const ds_noise_source *s, int has_fan_rpm, ds_error *err) {
  if (s->kind != DS_NOISE_TONE) return ds_fail(err, DS_EINVAL, "the source is not a tone");
  int by_freq = s->frequency_hz > 0, by_blades = s->blades > 0;
  if (by_freq == by_blades)
    return ds_fail(err, DS_EINVAL, "give exactly one of 'frequency' (Hz) or 'blades' (tone at blades × rpm / 60)");
  if (by_freq && s->rpm > 0) return ds_fail(err, DS_EINVAL, "'rpm' goes with 'blades', not with 'frequency'");
  if (by_blades && !(s->rpm > 0) && !has_fan_rpm)
    return ds_fail(err, DS_EINVAL, "this facility has no fan speed of its own: give 'rpm' with 'blades', or 'frequency'");
  if (!(s->amplitude >= 0) || !(s->scale >= 0))
    return ds_fail(err, DS_EINVAL, "amplitude and scale must not be negative");
  return DS_OK;
}

ds_status ds_noise_tone_check(const ds_noise_source *s, int has_fan_rpm, ds_error *err) {
  ds_status st = tone_spec_check(s, has_fan_rpm, err);
  if (st != DS_OK && s->name[0]) ds_error_prefix(err, "noise source '%s' (tone): ", s->name);
  return st;
}

double ds_noise_tone_phase(uint64_t seed, uint64_t run_index, const char *stream) {
  ds_rng r;
  ds_rng_init_named(&r, seed, run_index, stream);
  return 2 * M_PI * ds_rng_uniform(&r);
}

/* Where a tone's frequency comes from, sample by sample. */
typedef struct tone_freq {
  const double *hz;        /* per-sample frequency, or */
  const double *rpm;       /* per-sample rpm × per_rpm, or */
  double per_rpm, constant_hz;
} tone_freq;

static double tone_freq_at(const tone_freq *f, size_t k) {
  if (f->hz) return f->hz[k];
  if (f->rpm) return f->rpm[k] * f->per_rpm;
  return f->constant_hz;
}

static ds_status tone_run(double amplitude, double phase0, const double *t, const tone_freq *f, size_t n,
                          double *x, ds_error *err) {
  /* Validate first so a bad sample leaves x untouched. */
  for (size_t k = 0; k < n; k++) {
    double fk = tone_freq_at(f, k);
    if (!(fk >= 0) || !isfinite(fk))
      return ds_fail(err, DS_EINVAL, "tone frequency at sample %zu is %g Hz (must be finite and not negative)", k, fk);
    if (k > 0) {
      double dt = t[k] - t[k - 1];
      if (!(dt > 0)) return ds_fail(err, DS_EINVAL, "tone: times must increase (sample %zu)", k);
      if (!(fk * dt < 0.5) || !(tone_freq_at(f, k - 1) * dt < 0.5))
        return ds_fail(err, DS_EINVAL,
                       "tone at %g Hz is not below the Nyquist frequency %g Hz of the record (sample %zu): "
                       "it would alias",
                       fk, 0.5 / dt, k);
    }
  }
  double phase = phase0, fprev = n ? tone_freq_at(f, 0) : 0;
  for (size_t k = 0; k < n; k++) {
    double fk = tone_freq_at(f, k);
    if (k > 0) phase += M_PI * (fprev + fk) * (t[k] - t[k - 1]);
    /* Keep the accumulated phase small so sin() keeps full precision over
    ** long records. */
    if (phase > 2 * M_PI) phase = fmod(phase, 2 * M_PI);
    x[k] *= 1 + amplitude * sin(phase);
    fprev = fk;
  }
  return DS_OK;
}

ds_status ds_noise_tone_apply(double amplitude, double phase0_rad, const double *t_s,
                              const double *frequency_hz, size_t n, double *x, ds_error *err) {
  tone_freq f = { frequency_hz, NULL, 0, 0 };
  return tone_run(amplitude, phase0_rad, t_s, &f, n, x, err);
}

ds_status ds_noise_tone_corrupt(const ds_noise_source *s, uint64_t seed, uint64_t run_index,
                                const char *stream, const double *t_s, const double *fan_rpm,
                                size_t n, double *x, ds_error *err) {
  ds_status st = ds_noise_tone_check(s, fan_rpm != NULL, err);
  if (st != DS_OK) return st;
  assert(s->name[0] || stream);
  tone_freq f = { NULL, NULL, 0, 0 };
  if (s->frequency_hz > 0) f.constant_hz = s->frequency_hz;
  else if (s->rpm > 0) f.constant_hz = s->blades * s->rpm / 60;
  else f.rpm = fan_rpm, f.per_rpm = s->blades / 60;
  double phase0 = ds_noise_tone_phase(seed, run_index, stream ? stream : s->name);
  st = tone_run(s->scale * s->amplitude, phase0, t_s, &f, n, x, err);
  if (st != DS_OK) ds_error_prefix(err, "noise source '%s' (tone): ", s->name);
  return st;
}

static const char *const kind_words[] = { "noise.white", "noise.dryden", "noise.tone", "noise.bias", "noise.drift" };

ds_status ds_noise_check_kind(const ds_noise_set *set, const char *name, unsigned allowed,
                              const char *facility, ds_error *err) {
  const ds_noise_source *s = ds_noise_find(set, name);
  if (!s || (allowed & (1u << s->kind))) return DS_OK;
  char list[128] = "";
  size_t used = 0;
  for (int k = 0; k <= DS_NOISE_DRIFT; k++)
    if (allowed & (1u << k))
      used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", used ? " or " : "", kind_words[k]);
  return ds_fail(err, DS_EINVAL, "%s: noise source '%s' is a %s, which this channel cannot take (give %s)", facility,
                 name, kind_words[s->kind], list);
}
