/*
** dop853.h — the explicit Runge–Kutta method of Dormand and Prince, order 8
** with embedded 5th- and 3rd-order error estimators and 7th-order continuous
** (dense) output (Hairer, Nørsett & Wanner, "Solving Ordinary Differential
** Equations I", 2nd ed., sec. II.10; their code DOP853). The integrator
** (integrator.h) runs it when ds_ode_options.method is DS_ODE_DOP853; callers
** use ds_integrate, not this header.
**
** Why a second method: for the smooth, non-stiff 6DOF problems the cost of
** CVODES's Adams method is its own bookkeeping (~23k instructions a step
** for 13 states), not the right-hand side. DOP853 takes few long steps at
** tight tolerances and its work is the 12 right-hand sides a step (plus 3
** for the dense output on steps that hold samples or an event).
**
** Same contract as the CVODES path: samples from the continuous extension
** at the requested times, root functions that end the run at the first
** sign change (bracketed on the dense output and refined by the Illinois
** method), the rhs callback's failure reported with its own message, and a
** workspace allocated once (ds_dop853_new) and reused by every run: nothing
** is allocated while stepping.
*/
#ifndef DS_DOP853_H
#define DS_DOP853_H

#include <stddef.h>

#include "integrator.h"

typedef struct ds_dop853 ds_dop853;

/* Workspace for n states and nroots root functions. */
ds_status ds_dop853_new(size_t n, int nroots, ds_dop853 **out, ds_error *err);
void ds_dop853_free(ds_dop853 *w);

/* One run, with ds_integrate's arguments and meaning (integrator.h). The
** caller has checked the options and written the first sample; nsamples >= 2. */
ds_status ds_dop853_integrate(ds_dop853 *w, const ds_ode_options *opt, ds_ode_rhs_fn rhs, ds_ode_root_fn roots,
                              void *ctx, double t0, const double *y0, double dt, size_t nsamples, double *out,
                              const ds_error *rhs_err, ds_ode_result *res, ds_error *err);

/* Samples deferred: a caller that may never need most of its samples (the
** free flight's lazy channels) keeps, for every step, the step's
** interpolant instead of its samples inside it, and evaluates them when it
** needs them — the same values to the bit as ds_dop853_integrate's.
** buf (capacity doubles) is the caller's; 4 + 8 n doubles a step that holds
** samples. When it is full the run evaluates the kept steps into out and
** goes on without deferring (used = 0: nothing deferred). */
typedef struct ds_dop853_deferred {
  double *buf;
  size_t capacity, used;   /* doubles */
  size_t n;                /* states (the workspace's) */
  double t0, dt;           /* the sample grid (set by the run) */
} ds_dop853_deferred;

/* ds_dop853_integrate, except that the samples strictly inside a step are
** not written to out but kept in rec (those on a step's end are written). */
ds_status ds_dop853_integrate_deferred(ds_dop853 *w, const ds_ode_options *opt, ds_ode_rhs_fn rhs,
                                       ds_ode_root_fn roots, void *ctx, double t0, const double *y0, double dt,
                                       size_t nsamples, double *out, ds_dop853_deferred *rec,
                                       const ds_error *rhs_err, ds_ode_result *res, ds_error *err);
/* The deferred samples into out (n per sample, row k for sample k): every
** component (component < 0), or only that one (the others untouched). */
void ds_dop853_deferred_eval(const ds_dop853_deferred *rec, double *out, int component);

/* Bounds of state component `component` over samples 0..nsamples-1 of a
** deferred run: the written samples exactly, the deferred ones by their
** step's interpolant (its value c0 ± the sum of its other coefficients'
** magnitudes, which holds for every θ in [0, 1]), so *lo <= every sample
** <= *hi; NaN when a value is not finite. For a range check that need not
** evaluate the samples. (Widened by 1e-12 of the magnitudes for the
** rounding of the interpolant's evaluation.) */
void ds_dop853_deferred_range(const ds_dop853_deferred *rec, const double *out, size_t nsamples, int component,
                              double *lo, double *hi);

/* Takes sample k of a run (its time t and state y, which is valid only
** during the call); returns DS_OK to go on, anything else (with err
** filled) to end the run with that status. */
typedef ds_status (*ds_dop853_sample_fn)(size_t k, double t, const double *y, void *ctx, ds_error *err);

/* One run through increasing sample times times[0..nsamples-1] (the run
** starts at times[0] from y0), each sample handed to `sample` as it is made
** (k = 0 first, with y0) instead of being stored: for callers that reduce
** every sample at once (the output-error engine's outputs and sensitivity
** gradients, output_error.c), so that no trajectory array is needed. No
** root functions; otherwise ds_dop853_integrate's contract (res is
** filled from zero here). */
ds_status ds_dop853_integrate_samples(ds_dop853 *w, const ds_ode_options *opt, ds_ode_rhs_fn rhs, void *ctx,
                                      const double *times, size_t nsamples, const double *y0,
                                      ds_dop853_sample_fn sample, void *sample_ctx, const ds_error *rhs_err,
                                      ds_ode_result *res, ds_error *err);

#endif
