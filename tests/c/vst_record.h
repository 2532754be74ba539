/*
** vst_record.h — test helper: a Vertical Spin Tunnel record in the layout
** of the source paper's Table 1, made from a free flight integrated in the
** tunnel frame T (X_T down along gravity, the free stream along −X_T), for
** the free-flight reduction's tests until facility.vst exists.
**
** Channels: t; RX RY RZ (deg, the 1-2-3 sequence from T); TX TY TZ (ft,
** the nose in T); RPM; V (ft/s); Q (psf); T Tdew (degF); Pa (psf) — all
** exact (no noise) — and the truth under sim.free_flight's names (x y z
** phi theta psi p q r u v w alpha beta qbar CX CY CZ Cl Cm Cn, V_true),
** with the flight's metadata (mass, inertia, cg_x.., gravity, truth.*).
*/
#ifndef VST_RECORD_H
#define VST_RECORD_H

#include <math.h>
#include <string.h>

#include "air.h"
#include "body.h"
#include "dataset.h"
#include "ff_kinematics.h"
#include "free_flight.h"

#define VST_FT 0.3048
#define VST_PSF (0.45359237 * 9.80665 / (0.3048 * 0.3048))

/* An 8-inch capsule with a small product of inertia, so the full tensor matters. */
static inline void vst_capsule(ds_body *b) {
  ds_body_init(b, "capsule", 8 * 0.0254, 0.45);
  b->inertia[0][0] = 0.0018;
  b->inertia[1][1] = 0.0012;
  b->inertia[2][2] = 0.0013;
  b->inertia[0][2] = b->inertia[2][0] = -2e-5;
  b->inertia[0][1] = b->inertia[1][0] = 1e-5;
  b->cg_m[0] = -0.29 * 8 * 0.0254;
  b->cg_m[2] = 0.002;
}

/* The paper's VST truth (Cmq −0.125, Cmα −0.003/deg) and symmetric yaw. */
static inline ds_aero *vst_truth(void) {
  ds_aero *a = ds_aero_linear_new();
  if (!a) return NULL;
  static const struct { const char *n; double v; } p[] = {
    { "CA", 1.05 }, { "CNa", -0.15 }, { "CN0", 0.004 }, { "CYb", 0.15 }, { "Cm0", 0.002 },
    { "Cma", -0.003 * 180 / M_PI }, { "Cmq", -0.125 }, { "Cnb", 0.003 * 180 / M_PI }, { "Cnr", -0.125 },
    { "Cl0", 0.0005 }, { "Clp", -0.01 },
  };
  for (size_t i = 0; i < sizeof p / sizeof p[0]; i++)
    if (ds_aero_set(a, p[i].n, p[i].v, NULL) != DS_OK) {
      ds_aero_free(a);
      return NULL;
    }
  return a;
}

/* Flies spec (its gravity direction and wind are set here: T frame with
** the free stream V_m_s) and converts to Table 1. */
static inline ds_dataset *vst_record(ds_free_flight_spec *s, double V_m_s, ds_error *err) {
  s->gravity_direction[0] = 1, s->gravity_direction[1] = 0, s->gravity_direction[2] = 0;
  s->wind_m_s[0] = -V_m_s, s->wind_m_s[1] = 0, s->wind_m_s[2] = 0;
  ds_dataset *f = NULL;
  if (ds_free_flight_run(s, NULL, &f, err) != DS_OK) return NULL;
  size_t n = f->nsamples;
  ds_dataset *r = ds_dataset_new(n);
  if (!r) goto fail;
  static const char *const truth[] = { "x", "y", "z", "phi", "theta", "psi", "p", "q", "r", "u", "v", "w",
                                       "alpha", "beta", "qbar", "CX", "CY", "CZ", "Cl", "Cm", "Cn", NULL };
  const double *t = ds_dataset_values(f, "t", err), *phi = ds_dataset_values(f, "phi", err),
               *th = ds_dataset_values(f, "theta", err), *ps = ds_dataset_values(f, "psi", err);
  const double *x[3] = { ds_dataset_values(f, "x", err), ds_dataset_values(f, "y", err), ds_dataset_values(f, "z", err) };
  if (ds_dataset_add_copy(r, "t", "s", t, err)) goto fail;
  static const char *const tab[] = { "RX", "RY", "RZ", "TX", "TY", "TZ", "RPM", "V", "Q", "T", "Tdew", "Pa" };
  static const char *const unit[] = { "deg", "deg", "deg", "ft", "ft", "ft", "rpm", "ft/s", "psf", "degF",
                                      "degF", "psf" };
  double *c[12];
  for (int i = 0; i < 12; i++) {
    c[i] = ds_dataset_add(r, tab[i], unit[i], err);
    if (!c[i]) goto fail;
  }
  const double rho = s->air.density_kg_m3, qfree = 0.5 * rho * V_m_s * V_m_s;
  const double TdegF = (s->air.temperature_K - 273.15) * 1.8 + 32;
  for (size_t k = 0; k < n; k++) {
    double C[3][3], a[3];
    sid_ff_dcm321(phi[k], th[k], ps[k], C);
    sid_ff_angles123(C, &a[0], &a[1], &a[2]);
    for (int i = 0; i < 3; i++) {
      c[i][k] = a[i] * 180 / M_PI;
      /* nose = CG − C_bTᵀ r_cg */
      double rn = 0;
      for (int j = 0; j < 3; j++) rn += C[j][i] * s->body->cg_m[j];
      c[3 + i][k] = (x[i][k] - rn) / VST_FT;
    }
    c[6][k] = 300;
    c[7][k] = V_m_s / VST_FT;
    c[8][k] = qfree / VST_PSF;
    c[9][k] = TdegF;
    c[10][k] = TdegF - 20;
    c[11][k] = s->air.pressure_Pa / VST_PSF;
  }
  for (int i = 0; truth[i]; i++) {
    const ds_channel *tc = ds_dataset_find(f, truth[i]);
    if (!tc || ds_dataset_add_copy(r, truth[i], tc->unit, tc->values, err)) goto fail;
  }
  if (ds_dataset_add_copy(r, "V_true", "m/s", ds_dataset_find(f, "V")->values, err)) goto fail;
  for (size_t i = 0; i < f->nmeta; i++) {
    const ds_meta *m = &f->meta[i];
    if (m->text) ds_dataset_set_text(r, m->key, m->text);
    else ds_dataset_set_number(r, m->key, m->number);
  }
  ds_dataset_set_text(r, "facility", "vst_test_record");
  ds_dataset_free(f);
  return r;
fail:
  ds_dataset_free(f);
  ds_dataset_free(r);
  return NULL;
}

#endif
