/*
** tdt_reduce.h — the TDT's own data reduction of a forced-oscillation
** record, the step that turns what the data system recorded into
** aerodynamic coefficient histories: tare subtraction (wind-on minus the
** wind-off run with the same motion removes gravity and inertia), transfer of
** the moments from the balance centre to the CG, division by q̄S(c̄), and the
** angular rate from the encoder.
**
** The rate comes from a least-squares harmonic (Fourier-series) fit of the
** encoder angle at the drive frequency and its first `harmonics` multiples:
** a forced oscillation is periodic at the known drive frequency, so its
** Fourier series over the record has energy only at those harmonics and the
** fit is the matched smoother. Derivatives are the analytic derivatives of
** the series, so a noise-free sinusoid gives α̇ and α̈ to rounding.
**
** Everything it needs is in the data set (channels and metadata written by
** facility.tdt_fo, or by whoever loads real tunnel data): channels t, alpha,
** qbar, bal_FX..bal_MZ, tare_FX..tare_MZ; metadata frequency, density,
** reference_length, reference_area, cg_x, cg_y, cg_z, balance_station,
** harmonics (optional, default 3).
*/
#ifndef DS_TDT_REDUCE_H
#define DS_TDT_REDUCE_H

#include <stddef.h>
#include "dataset.h"
#include "ds_status.h"

/* Least squares x(t) ≈ c0 + Σ_h (a_h sin hωt + b_h cos hωt), h = 1..H;
** coef[0] = c0, coef[2h-1] = a_h, coef[2h] = b_h. */
ds_status ds_harmonic_fit(const double *t, const double *x, size_t n, double omega, int H,
                          double *coef, ds_error *err);
/* The fit, and the series' first and second derivatives at every t_k into
** rate[k] and accel[k] (what ds_harmonic_eval gives at t_k, to the bit).
** The sines and cosines of a grid are computed once per process and
** reused (tdt_reduce.c), so a fit on a grid seen before costs 2H + 1 sums. */
ds_status ds_harmonic_fit_rates(const double *t, const double *x, size_t n, double omega, int H, double *coef,
                                double *rate, double *accel, ds_error *err);
/* Value, first and second derivative of the fitted series at t. */
void ds_harmonic_eval(const double *coef, int H, double omega, double t, double d[3]);

/* Adds CX CY CZ Cl Cm Cn CA CN (about the CG), alpha_dot, alpha_ddot, qhat and
** V channels, and metadata qbar_measured, velocity_measured. */
ds_status ds_tdt_fo_reduce(ds_dataset *ds, ds_error *err);

/* Small dense solve A x = b (n ≤ 16) by Gaussian elimination with partial
** pivoting; A and b are overwritten. DS_EINVAL when singular. */
ds_status ds_small_solve(double *A, double *b, int n, ds_error *err);

#endif
