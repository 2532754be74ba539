/*
** field_map.h — the MSBS's field maps as the rig uses them: each coil
** circuit's field surveyed at a grid of stations (the gaussmeter survey),
** and a smooth interpolant of field and gradient in position, linear in the
** circuit currents, evaluated wherever the core is.
**
** The interpolant is a least-squares fit of a harmonic scalar potential to
** the surveyed field: B = −∇Φ with Φ a polynomial of degree `degree` in the
** scaled position ξ = x / half_width that satisfies ∇²Φ = 0 exactly (a basis
** of (degree+1)² − 1 harmonic polynomials, built by the Cauchy–Kovalevskaya
** recurrence h = Σk (−1)^k z^{2k}/(2k)! Δxy^k f + z^{2k+1}/(2k+1)! Δxy^k g).
** So the interpolated field is divergence- and curl-free to rounding, its
** gradient ∂Bi/∂xj = −∂i∂jΦ is the exact derivative of the interpolated
** field (symmetric, traceless), and the force on a dipole F = (m·∇)B is the
** gradient of the energy m·B: a core moving in a frozen field conserves
** energy. The price is a truncation error that grows towards the corners of
** the surveyed cube (the series converges like (r / distance to the nearest
** conductor)^degree); tests/c/test_msbs_maps.c measures it against direct
** Biot–Savart and docs/msbs.md states it.
**
** A map is built once per geometry (it is the expensive part: one
** Biot–Savart evaluation per station and circuit and a QR factorisation),
** shared read-only by every clone of a spec and by campaign threads, and
** reference-counted (ds_field_map_retain/release, atomic).
**
** Survey error (noise source "field_map"): each reading gets white noise σ
** (T, per component) and each probe axis a gain error (fraction, drawn once
** per survey); the measured map is the fit of those readings — the true fit
** plus the fit of the error, computed from the stored Householder factors
** without refitting.
*/
#ifndef DS_FIELD_MAP_H
#define DS_FIELD_MAP_H

#include <stddef.h>

#include "coils.h"
#include "ds_status.h"
#include "rng.h"

#define DS_FIELD_MAP_MAX_DEGREE 10

typedef struct ds_field_map ds_field_map;

typedef struct ds_field_map_spec {
  double half_width_m;   /* the surveyed cube is [−h, h]³ about the test-section centre */
  int stations;          /* per axis (>= 3) */
  int degree;            /* of the potential, 2..DS_FIELD_MAP_MAX_DEGREE */
} ds_field_map_spec;

/* Field and gradient at a point: G[i][j] = ∂B_i/∂x_j (T/m). */
typedef struct ds_bfield {
  double B[3];
  double G[3][3];
} ds_bfield;

/* Surveys the circuits (1 A each) and fits the maps. DS_EINVAL for a spec
** that cannot be fitted (fewer readings than basis functions) or a station
** closer than 20 mm to a conductor. */
ds_status ds_field_map_build(const ds_circuit *circuits, size_t ncircuits, const ds_field_map_spec *spec,
                             ds_field_map **out, ds_error *err);
void ds_field_map_retain(ds_field_map *m);
void ds_field_map_release(ds_field_map *m);   /* frees at the last release; NULL is fine */

size_t ds_field_map_ncircuits(const ds_field_map *m);
/* Coefficients of one circuit's potential (ds_field_map_ncoeffs per circuit). */
size_t ds_field_map_ncoeffs(const ds_field_map *m);
/* The fit of the error-free survey: ncircuits × ncoeffs values, circuit-major. */
const double *ds_field_map_true_coeffs(const ds_field_map *m);
const ds_field_map_spec *ds_field_map_get_spec(const ds_field_map *m);
/* Largest residual of the error-free fit at the stations, T per A (a
** figure of the truncation error). */
double ds_field_map_fit_residual(const ds_field_map *m);

/* The measured maps of one survey: out (ncircuits × ncoeffs) = the true fit
** plus the fit of readings errors (σ_T white per component, gain[3] per
** probe axis) drawn from rng. No allocation beyond a per-call scratch
** vector; DS_ENOMEM if that fails. */
ds_status ds_field_map_survey(const ds_field_map *m, double sigma_T, const double gain[3], ds_rng *rng,
                              double *out, ds_error *err);

/* Σ_c currents[c] × coeffs[c] into out (one potential). */
void ds_field_map_combine(const ds_field_map *m, const double *coeffs, const double *currents_A, double *out);
/* Field and gradient of the potential `pot` (ncoeffs values) at x (m,
** tunnel frame). No allocation. */
void ds_field_map_eval(const ds_field_map *m, const double *pot, const double x_m[3], ds_bfield *v);
/* The fast path for many evaluations of one potential (or of a weighted
** sum of two): its nine derivative polynomials (B and the six distinct
** gradient components), ds_field_map_nderivs values, computed once with
** ds_field_map_derivs; then field and gradient of wa·a + wb·b at x (b may
** be NULL) by ds_field_map_eval_derivs. No allocation. */
size_t ds_field_map_nderivs(const ds_field_map *m);
void ds_field_map_derivs(const ds_field_map *m, const double *pot, double *derivs);
void ds_field_map_eval_derivs(const ds_field_map *m, const double *da, double wa, const double *db, double wb,
                              const double x_m[3], ds_bfield *v);
/* Per-tick updates of derivative tables of a decaying combination (only
** the slots the evaluator reads; the others are left as they are):
** d = a − b, and out = b + w d. */
void ds_field_map_derivs_difference(const ds_field_map *m, const double *a, const double *b, double *d);
void ds_field_map_derivs_decayed(const ds_field_map *m, const double *b, double w, const double *d, double *out);
/* The field alone (G left zero), for one evaluation of a potential. */
void ds_field_map_eval_point(const ds_field_map *m, const double *pot, const double x_m[3], ds_bfield *v);
/* Is x inside the surveyed cube? */
int ds_field_map_contains(const ds_field_map *m, const double x_m[3]);

#endif
