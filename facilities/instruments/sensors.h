/*
** sensors.h — the data-acquisition chain of a tunnel test, independent of
** the technique: the anti-alias low-pass filter every analogue channel passes
** through before it is sampled, tunnel-turbulence gusts, and the magnitude of
** a named noise source.
**
** Anti-alias filter: a Butterworth low-pass of even order, designed by the
** bilinear transform (cut-off pre-warped) for an internal rate that is an
** integer multiple of the sample rate; signals are simulated at the internal
** rate, filtered, then decimated. The same filter on every channel keeps the
** linear relations between channels (a common LTI filter commutes with a
** linear aerodynamic model), which is why the forced-oscillation phase, and so
** the damping, survives the filter's lag. Default cut-off: a quarter of the
** sample rate, 4th order (−24 dB at the Nyquist frequency); see docs/tdt.md.
**
** Turbulence: first-order Gauss–Markov gusts (the Dryden longitudinal form,
** H(s) = σ √(2L/(πV)) / (1 + L s / V)) for both the axial u′ and vertical w′
** components, σ = intensity · V, drawn from the source's Philox stream.
*/
#ifndef DS_SENSORS_H
#define DS_SENSORS_H

#include <stddef.h>
#include "ds_status.h"
#include "noise.h"
#include "rng.h"

#define DS_AA_MAX_SECTIONS 4

typedef struct ds_aa_filter {
  int nsections;                        /* 0: the filter is off (pass-through) */
  double b[DS_AA_MAX_SECTIONS][3];      /* numerator of each biquad */
  double a[DS_AA_MAX_SECTIONS][2];      /* denominator a1, a2 (a0 = 1) */
  double cutoff_hz, rate_hz;
} ds_aa_filter;

/* order: 0 (off), 2, 4, 6 or 8; 0 < cutoff < rate/2. */
ds_status ds_aa_filter_design(ds_aa_filter *f, int order, double cutoff_hz, double rate_hz,
                              ds_error *err);

/* Filters x[0..n) (internal rate) and writes y[k] = filtered x[offset + k·step]
** for k = 0..nout-1. The sections start in their steady state for x[0], so
** a record that starts after a pre-roll of ~10/cutoff has no start transient.
** x and y may not overlap. */
void ds_aa_filter_decimate(const ds_aa_filter *f, const double *x, size_t n, size_t offset,
                           size_t step, size_t nout, double *y);

/* Pre-roll that lets the filter's transient die out (e^-24 of the slowest
** pole); 0 when the filter is off. */
double ds_aa_filter_preroll(const ds_aa_filter *f);

/* 1σ magnitude of a source in the measured quantity's units: scale ×
** (fraction_of_full_scale × full_scale when a fraction is given, else sigma).
** 0 when the source is absent. */
double ds_noise_magnitude(const ds_noise_set *set, const char *name, double full_scale);

#endif
