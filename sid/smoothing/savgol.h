/*
** savgol.h — the Savitzky–Golay smoothing-differentiating filter, the local
** alternative to Fourier smoothing (smooth.h) kept for comparison: at each
** sample, the least-squares polynomial of degree `order` through the
** `window` samples centred on it, evaluated (or differentiated) there.
**
** End handling: within half a window of an end, the window is the first
** (last) `window` samples and the same polynomial is evaluated off-centre,
** so every sample gets a full-order, full-window least-squares estimate —
** no shortened windows, no padding or mirroring (which bias derivatives).
** Off-centre estimates are noisier: the noise gain grows towards the end.
*/
#ifndef SID_SAVGOL_H
#define SID_SAVGOL_H

#include <stddef.h>
#include "ds_status.h"

/* out[n] = d-th time derivative (deriv = 0, 1, 2, ...) of the local fits of
** z (n samples at interval dt); window odd, order < window <= n. */
ds_status sid_savgol(const double *z, size_t n, double dt, size_t window, int order, int deriv, double *out,
                     ds_error *err);

/* The filter's noise gain at sample position p of a window (0 .. window−1;
** (window−1)/2 is the centre): sqrt(Σ c_i²)/dt^deriv, so that white noise of
** standard deviation σ leaves σ × gain in the output. */
ds_status sid_savgol_noise_gain(size_t window, int order, int deriv, size_t p, double dt, double *gain,
                                ds_error *err);

#endif
