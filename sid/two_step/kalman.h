/*
** kalman.h — the extended Kalman filter with the Rauch–Tung–Striebel
** smoother: step 1 of the two-step method (two_step.h), and a building
** block for any state estimation on a uniformly or non-uniformly sampled
** record.
**
** Model, discrete in time (the caller discretises):
**   x(k+1) = f(x(k), t(k), dt) + w(k),   w ~ N(0, Q(dt))
**   z(k)   = h(x(k), t(k))     + v(k),   v ~ N(0, R)
** with the Jacobians F = ∂f/∂x and H = ∂h/∂x supplied by the model (or
** by sid_kf_numeric_jacobian). For a linear model the filter is the Kalman
** filter and the smoother's mean is the maximum a-posteriori trajectory:
** the minimiser of the batch least-squares cost
**   |x0 − m0|²_P0⁻¹ + Σ |x(k+1) − F x(k)|²_Q⁻¹ + Σ |z(k) − H x(k)|²_R⁻¹,
** and its covariance the corresponding blocks of the inverse Hessian —
** which is how the tests check it. A measurement component that is NaN is
** missing at that sample (the update skips it).
**
** Every factorisation is a Cholesky through LAPACKE; a covariance that is
** not positive definite is an error naming the sample. Plain C, no global
** state; the work space is allocated once per call, never per sample.
*/
#ifndef SID_KALMAN_H
#define SID_KALMAN_H

#include <stddef.h>

#include "ds_status.h"

enum { SID_KF_MAX_STATES = 32, SID_KF_MAX_MEAS = 16 };

typedef struct sid_kf_model {
  size_t nx, nz;
  /* x_next = f(x, t, dt); F (nx×nx, row-major) = ∂f/∂x at x. Returns 0, or
  ** nonzero when the state left the model's domain. */
  int (*propagate)(void *user, double t, double dt, const double *x, double *x_next, double *F);
  /* z = h(x, t); H (nz×nx) = ∂h/∂x. */
  int (*measure)(void *user, double t, const double *x, double *z, double *H);
  /* Q (nx×nx) for a step dt. */
  void (*process_noise)(void *user, double dt, double *Q);
  void *user;
} sid_kf_model;

typedef struct sid_kf_result {
  size_t n, nx;
  double *x_filtered, *P_filtered;   /* n×nx, n×nx×nx */
  double *x_smoothed, *P_smoothed;   /* n×nx, n×nx×nx */
  double *gain;                      /* n×nx×nx: the smoother gains C(k) (last unused), for sampling */
  double *x_predicted, *P_predicted; /* n×nx, n×nx×nx: prediction into sample k (k ≥ 1) */
  double log_likelihood;             /* of the innovations (prediction error decomposition) */
  double nis_mean;                   /* mean normalised innovation squared ÷ nz (≈ 1 when Q, R are right) */
  size_t updates;                    /* measurement components used */
} sid_kf_result;

/* Filters and smooths n samples: t (n), z (n×nz, NaN = missing), R
** (nz×nz), prior m0 (nx) and P0 (nx×nx). Fills *res (free with
** sid_kf_result_free). */
ds_status sid_kf_smooth(const sid_kf_model *m, size_t n, const double *t, const double *z, const double *R,
                        const double *m0, const double *P0, sid_kf_result *res, ds_error *err);
void sid_kf_result_free(sid_kf_result *res);
/* The forward filter alone, for a likelihood search: fills log_likelihood,
** nis_mean, updates, n and nx of *res (the arrays NULL), equal to the bit
** to sid_kf_smooth's, with no per-sample storage and no backward pass. */
ds_status sid_kf_filter(const sid_kf_model *m, size_t n, const double *t, const double *z, const double *R,
                        const double *m0, const double *P0, sid_kf_result *res, ds_error *err);

/* Draws one trajectory from the smoother's posterior (backward sampling
** with the stored gains; exact for a linear model): xs (n×nx). `normal`
** returns standard normal deviates from the caller's stream. */
ds_status sid_kf_sample(const sid_kf_result *res, double (*normal)(void *rng), void *rng, double *xs, ds_error *err);

/* Central-difference Jacobian of g: R^nx → R^ny at x (step h_j = 1e-6
** (1 + |x_j|)), for models without analytic Jacobians. */
int sid_kf_numeric_jacobian(int (*g)(void *user, const double *x, double *y), void *user, size_t nx, size_t ny,
                            const double *x, double *J);

#endif
