/*
** smooth.h — Fourier sine-series smoothing and differentiation of a
** uniformly sampled channel (Morelli's approach, as in SIDPAC's smoo):
**
**  1. remove the straight line through the end values, so the record
**     starts and ends at zero and its odd periodic extension is smooth
**     (continuous value and slope: coefficients fall as 1/k³);
**  2. sine-series transform (a DST-I computed by one real FFT of the odd
**     extension, O(N log N));
**  3. Wiener filter Φ_k = S_k²/(S_k² + σ_b²) with the signal model
**     S_k = A/k³ fitted to the low-frequency coefficients that stand out
**     of the noise and the noise floor σ_b² (white noise: flat) estimated
**     from the high-frequency half; then Φ_k = 1/(1 + (k/k_c)⁶), the
**     cutoff k_c = (A/σ_b)^(1/3) being where model and floor meet — or
**     k_c set by hand from a cutoff frequency;
**  4. the smoothed signal, its first and second time derivatives from the
**     filtered series differentiated analytically, plus the line.
**
** End points: the trend passes through the raw end samples; with end_fit
** (default) it is a cubic whose end curvatures come from local quadratic
** least-squares fits over one cutoff period at each end (a second pass), so
** the remainder's odd extension has no kink. The ends are still worse than
** the interior (one-sided support; the end samples' noise is carried by
** the trend): sigma_*_end report the error there, measured by a parametric
** bootstrap, and sigma_* the interior's.
**
** Record lengths: the FFT wants n = N−1 with factors 2, 3, 5 only. Other
** lengths are padded to the next such n' with the odd reflection of the
** detrended record about its last sample, faded to zero by a C² taper:
** locally the same odd extension as the unpadded series, so the padded
** series is no less smooth, and any N costs O(N log N).
**
** Plain C, no global state; workspace is allocated per call or held in a
** plan (below).
*/
#ifndef SID_SMOOTH_H
#define SID_SMOOTH_H

#include <stddef.h>
#include "dataset.h"
#include "ds_status.h"

typedef struct sid_smooth_options {
  double cutoff_hz;   /* > 0: cutoff set by hand (the Wiener roll-off keeps its shape); 0: chosen (default) */
  int end_fit;        /* 1 (default): end values from local quadratic fits; 0: raw end samples */
  int end_errors;     /* 1 (default): the end-zone error figures (sigma_*_end) by the bootstrap below,
                      ** which costs 2–8 more smoothing passes; 0: skipped (they are NaN, end_samples
                      ** 0) for callers that do not report them (the free-flight reduction) */
} sid_smooth_options;

void sid_smooth_defaults(sid_smooth_options *o);

typedef struct sid_smooth_result {
  double cutoff_hz;       /* frequency of the cutoff k_c: k_c / (2 n' Δt) */
  double cutoff_index;    /* k_c, in the sine basis of n' half-periods (may be fractional) */
  size_t basis_length;    /* n' (= N−1 unless padded) */
  double noise_std;       /* estimated standard deviation of the (white) measurement noise */
  double signal_level;    /* A of the signal model A/k³ (NaN when the cutoff was set by hand) */
  double retained;        /* Σ Φ_k²: the number of noise coefficients effectively kept */
  /* standard deviations of the error that the retained noise leaves in the
  ** smoothed signal and its derivatives, σ²ΣΦ_k²ω_k^(2d)/n' (ω_k = πk/(n'Δt)):
  ** what the filter promises, bias from the cut signal not included */
  double sigma_smooth, sigma_dot, sigma_ddot;
  double end_window_s;    /* length of the end fits (0 when end_fit is off) */
  /* rms error in the end zones (the first and last end_samples =
  ** ceil(N/100) samples), where the interior figures above understate it:
  ** from a parametric bootstrap (smooth.c), so it includes the end
  ** treatment's bias on this signal as well as the noise */
  double sigma_smooth_end, sigma_dot_end, sigma_ddot_end;
  size_t end_samples;
} sid_smooth_result;

/* Smooths z (n samples at interval dt). Any of smooth, dot, ddot may be NULL.
** Needs n >= 8. */
ds_status sid_smooth(const double *z, size_t n, double dt, const sid_smooth_options *opt, double *smooth,
                     double *dot, double *ddot, sid_smooth_result *res, ds_error *err);

/* A plan holds the FFT set-up and workspace for one record length, so that
** many channels of the same length (or many runs) are smoothed without
** re-computing twiddle factors. A plan is used by one thread at a time. */
typedef struct sid_smooth_plan sid_smooth_plan;
sid_smooth_plan *sid_smooth_plan_new(size_t n, ds_error *err);
void sid_smooth_plan_free(sid_smooth_plan *p);
size_t sid_smooth_plan_length(const sid_smooth_plan *p);
ds_status sid_smooth_run(sid_smooth_plan *p, const double *z, double dt, const sid_smooth_options *opt,
                         double *smooth, double *dot, double *ddot, sid_smooth_result *res, ds_error *err);

/* Smooths channel `name` of ds (uniform "t" required) and adds the channels
** <name>_smooth, <name>_dot and <name>_ddot (units: the channel's unit, per
** s, per s²). */
ds_status sid_smooth_channel(ds_dataset *ds, const char *name, const sid_smooth_options *opt,
                             sid_smooth_result *res, ds_error *err);
/* Several channels sharing one plan; res (may be NULL) has count entries. */
ds_status sid_smooth_channels(ds_dataset *ds, const char *const *names, size_t count,
                              const sid_smooth_options *opt, sid_smooth_result *res, ds_error *err);

#endif
