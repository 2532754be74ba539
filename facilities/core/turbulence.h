/*
** turbulence.h — Dryden turbulence (MIL-F-8785C / MIL-HDBK-1797 forms) as
** a fixed time grid generated before integration, so the gusts a model
** meets do not depend on the integrator's steps or tolerance.
**
** Frozen turbulence carried past the model at the nominal airspeed V
** (Taylor's hypothesis): spatial frequency Ω = ω / V. One-sided temporal
** power spectra (ω in rad/s, ∫0^∞ Φ dω = σ²):
**
**   Φ_u(ω) = σ_u² (2 L_u / (π V)) / (1 + (L_u ω / V)²)
**   Φ_v(ω) = σ_v² (L_v / (π V)) (1 + 3 (L_v ω / V)²) / (1 + (L_v ω / V)²)²   (w alike)
**
** The components are filtered white noise from the run's Philox stream,
** discretised exactly (the discrete process has exactly the continuous
** process's covariance at the grid times, whatever the grid step) and
** started from the stationary distribution. Between grid points the
** signal is a C¹ cubic (Catmull–Rom), so the gust rate needed for α̇ is
** continuous.
*/
#ifndef DS_TURBULENCE_H
#define DS_TURBULENCE_H

#include <stddef.h>

#include "ds_status.h"
#include "rng.h"

typedef struct ds_dryden_spec {
  double airspeed_m_s;    /* V carrying the frozen field past the model */
  double intensity;       /* σ / V for every component (σ_u = σ_v = σ_w) */
  double sigma_m_s[3];    /* σ_u, σ_v, σ_w overriding intensity when > 0 */
  double length_m[3];     /* L_u, L_v, L_w; L_v, L_w default to L_u / 2 (MIL-F-8785C: L_u = 2 L_v = 2 L_w) */
} ds_dryden_spec;

typedef struct ds_turbulence {
  size_t n;               /* grid points */
  double dt;              /* grid step (s) */
  double *g[3];           /* gust velocities u, v, w at t = k dt (m/s) */
  double axes[3][3];      /* rows: earth-frame unit vectors of the u, v, w directions */
} ds_turbulence;

/* Resolved σ and L of a spec (defaults applied); DS_EINVAL for bad values. */
ds_status ds_dryden_resolve(const ds_dryden_spec *in, double sigma[3], double length[3], ds_error *err);
/* One-sided PSD of component axis (0 u, 1 v, 2 w) at ω (rad/s), (m/s)² s/rad. */
double ds_dryden_psd(const ds_dryden_spec *spec, int axis, double omega);

/* Generates a grid covering [0, duration_s] with step dt (plus end points
** for the cubic). axes = NULL: u, v, w along earth x, y, z. */
ds_status ds_turbulence_generate(ds_turbulence *tb, const ds_dryden_spec *spec, double duration_s, double dt,
                                 const double axes[3][3], ds_rng *rng, ds_error *err);
void ds_turbulence_free(ds_turbulence *tb);

/* Gust velocity (body-independent, earth frame) and its time derivative at
** t; outside the grid the end values hold. */
void ds_turbulence_sample(const ds_turbulence *tb, double t, double gust_earth[3], double rate_earth[3]);
/* One interval of the grid's cubic as a polynomial in the earth frame: on
** [t0, t0 + dt], s = (t − t0)/dt, gust_j = c[j][0] + s (c[j][1] + s (c[j][2]
** + s c[j][3])), the same C¹ Catmull–Rom cubic as ds_turbulence_sample (to
** rounding). Within one interval the gust is a polynomial in t, so an
** integrator whose steps end on the grid points sees a smooth (analytic)
** right-hand side; across them the cubic's second derivative jumps, which
** is what makes an error-controlled step straddling a grid point fail.
** Evaluated outside its interval the polynomial is continued (the caller
** chooses the interval). */
typedef struct ds_turbulence_piece {
  double t0, dt;          /* s */
  double c[3][4];         /* m/s, earth frame */
} ds_turbulence_piece;
/* The interval [k dt, (k + 1) dt] (k clamped to the last interval). */
void ds_turbulence_piece_at(const ds_turbulence *tb, size_t k, ds_turbulence_piece *p);
void ds_turbulence_piece_eval(const ds_turbulence_piece *p, double t, double gust_earth[3], double rate_earth[3]);

/* The same with the signature of ds_rb_wind_fn (ctx = const ds_turbulence *). */
/* The TDT's gusts: two independent first-order (Dryden longitudinal)
** Gauss–Markov series u′, w′ (m/s) of standard deviation intensity ×
** velocity and time constant L/V, sampled at dt, drawn from r alternately;
** zeros when intensity, velocity or L is not positive. The same process as
** the u component of ds_turbulence_generate. */
void ds_gust_generate(ds_rng *r, double intensity, double velocity, double length_scale_m,
                      double dt, size_t n, double *u, double *w);

void ds_turbulence_wind(void *ctx, double t, const double pos_m[3], double wind[3], double wind_rate[3]);

#endif
