/*
** controller.c — PID position control with decoupling of the
** current-to-force map (controller.h).
*/
#include "controller.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "lazy_library.h"
#include "small_linalg.h"

void ds_msbs_field_quantities(const ds_bfield *v, double q[DS_MSBS_NQ]) {
  q[0] = v->B[0];
  q[1] = v->B[1];
  q[2] = v->B[2];
  q[3] = v->G[0][0];
  q[4] = v->G[1][0];
  q[5] = v->G[2][0];
}

static_assert(DS_MSBS_NQ <= DS_LA_MAX, "the allocation's normal matrix fits small_linalg's arrays");

/* LAPACK could not run (the loader says why) or refused a matrix with a
** NaN in it. */
static ds_status lapack_failed(const char *routine, ds_error *err) {
  ds_status st = ds_lazy_library_require(&ds_lapacke_library, err);
  if (st != DS_OK) return ds_error_prefix(err, "msbs: the coil allocation: "), st;
  return ds_fail(err, DS_ERANGE, "msbs: the coil allocation: LAPACK %s failed (a non-finite current-to-field map)",
                 routine);
}

ds_status ds_msbs_allocation(const double G[DS_MSBS_NQ][DS_MSBS_NCIRCUITS],
                             double alloc[DS_MSBS_NCIRCUITS][DS_MSBS_NQ], ds_error *err) {
  /* The quantities differ in units (T and T/m) and the circuits in
  ** strength; GGᵀ is solved column by column of the identity. */
  double GGt[DS_MSBS_NQ][DS_MSBS_NQ];
  for (int i = 0; i < DS_MSBS_NQ; i++)
    for (int j = 0; j < DS_MSBS_NQ; j++) {
      double s = 0;
      for (int c = 0; c < DS_MSBS_NCIRCUITS; c++) s += G[i][c] * G[j][c];
      GGt[i][j] = s;
    }
  /* scale rows to unit diagonal so the test of definiteness is relative */
  double sc[DS_MSBS_NQ];
  for (int i = 0; i < DS_MSBS_NQ; i++) {
    if (!(GGt[i][i] > 0))
      return ds_fail(err, DS_EINVAL, "the coils produce no field quantity %d at the centre; the suspension cannot be controlled", i);
    sc[i] = 1 / sqrt(GGt[i][i]);
  }
  /* one Cholesky factorisation (LAPACK dpotrf, small_linalg.h), then a
  ** solve per column */
  double A[DS_LA_MAX][DS_LA_MAX] = { { 0 } };
  for (int r = 0; r < DS_MSBS_NQ; r++)
    for (int s = 0; s < DS_MSBS_NQ; s++) A[r][s] = sc[r] * GGt[r][s] * sc[s];
  int rc = ds_la_cholesky(DS_MSBS_NQ, A);
  if (rc == -2) return lapack_failed("dpotrf", err);
  if (rc != 0)
    return ds_fail(err, DS_EINVAL,
                   "the coil circuits cannot set the six field quantities independently at the centre "
                   "(the current-to-field map is singular); check the coils.* geometry");
  for (int j = 0; j < DS_MSBS_NQ; j++) {
    double b[DS_LA_MAX] = { 0 };
    b[j] = sc[j];
    if (ds_la_cholesky_solve(DS_MSBS_NQ, A, b) != 0) return lapack_failed("dpotrs", err);
    /* y = (GGᵀ)⁻¹ e_j = sc ∘ b; alloc column j = Gᵀ y */
    for (int c = 0; c < DS_MSBS_NCIRCUITS; c++) {
      double s = 0;
      for (int r = 0; r < DS_MSBS_NQ; r++) s += G[r][c] * sc[r] * b[r];
      alloc[c][j] = s;
    }
  }
  return DS_OK;
}

void ds_msbs_controller_init(ds_msbs_controller *c, const ds_msbs_control_gains *g, double mass_kg,
                             double moment_Am2, double bx_T, double gravity_m_s2, const double hold_N[3]) {
  double alloc[DS_MSBS_NCIRCUITS][DS_MSBS_NQ];
  memcpy(alloc, c->alloc, sizeof alloc);
  memset(c, 0, sizeof *c);
  memcpy(c->alloc, alloc, sizeof alloc);
  c->gains = *g;
  c->mass_kg = mass_kg;
  c->moment_Am2 = moment_Am2;
  c->bx_T = bx_T;
  c->T = 1 / g->rate_hz;
  double w = 2 * M_PI * g->frequency_hz;
  c->kp = mass_kg * w * w;
  c->kd = mass_kg * 2 * g->damping * w;
  c->ki = c->kp / g->integral_time_s;
  c->alpha = exp(-2 * M_PI * g->derivative_cutoff_hz * c->T);
  c->ff_N[0] = c->ff_N[1] = 0;
  c->ff_N[2] = -mass_kg * gravity_m_s2;   /* tunnel z is down */
  /* F = F_ff − ki s at zero error: s = (F_ff − hold)/ki */
  for (int i = 0; i < 3; i++) c->s[i] = (c->ff_N[i] - hold_N[i]) / c->ki;
}

void ds_msbs_currents_for(const ds_msbs_controller *c, const double F[3], double by_T,
                          double currents_A[DS_MSBS_NCIRCUITS]) {
  const double q[DS_MSBS_NQ] = { c->bx_T, by_T, 0, F[0] / c->moment_Am2, F[1] / c->moment_Am2, F[2] / c->moment_Am2 };
  for (int k = 0; k < DS_MSBS_NCIRCUITS; k++) {
    double s = 0;
    for (int j = 0; j < DS_MSBS_NQ; j++) s += c->alloc[k][j] * q[j];
    currents_A[k] = s;
  }
}

void ds_msbs_controller_step(ds_msbs_controller *c, const double eps_m[3], const double ref_m[3], double by_T,
                             double F[3], double currents_A[DS_MSBS_NCIRCUITS]) {
  for (int i = 0; i < 3; i++) {
    double e = eps_m[i] - ref_m[i];
    double rate = c->started ? (e - c->e_prev[i]) / c->T : 0;
    c->d[i] = c->alpha * c->d[i] + (1 - c->alpha) * rate;
    c->s[i] += c->T * e;
    c->e_prev[i] = e;
    F[i] = c->ff_N[i] - (c->kp * e + c->kd * c->d[i] + c->ki * c->s[i]);
  }
  c->started = 1;
  ds_msbs_currents_for(c, F, by_T, currents_A);
}
