/*
** test_tdt_balance.c — the balance loads in closed form, so the inertial
** couple, the gravity term and the force channels are checked directly and
** not only through the tare (where a wrong term cancels): a noise-free,
** unfiltered forced-oscillation record with the pivot, the balance centre
** and the CG all apart (and a CG below the axis, a product of inertia)
**   - the wind-off record, every component sample by sample, against
**     F = m (g_b − a_cg), M = −(I ω̇ + ω × I ω) + (r_cg − r_B) × F, written
**     out here independently of tdt_rig.c;
**   - the wind-on record reduced to coefficients, every sample against the
**     truth model (CA, CN, Cm);
**   - the untared Cmα of a wind-off record with pivot = CG = balance centre:
**     the inertial couple −I_yy q̇ = I_yy ω² (α − α0) reads as a stiffness
**     I_yy ω² / (q̄ S c̄), exactly (the anti-alias filter is on here: a
**     common linear filter keeps the proportion).
** A mutant with twice the inertial couple, the gravity sign flipped, or a
** force channel dropped fails each of these.
*/
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "regression.h"
#include "tdt_fo.h"
#include "tdt_reduce.h"
#include "unit.h"

static const double g0 = 9.80665;

static ds_body capsule(void) {
  ds_body b;
  ds_body_init(&b, "Stardust 8-in", 8 * 0.0254, 0.953);
  b.inertia[0][0] = 2.9e-3;
  b.inertia[1][1] = 2.2e-3;
  b.inertia[2][2] = 2.2e-3;
  b.inertia[0][1] = b.inertia[1][0] = 1.5e-4;   /* couples pitch into roll */
  b.inertia[1][2] = b.inertia[2][1] = -0.8e-4;  /* and into yaw */
  b.cg_m[0] = -0.30 * 8 * 0.0254;
  b.cg_m[2] = 0.004;                              /* 4 mm below the axis */
  return b;
}

static const double *chan(const ds_dataset *ds, const char *name) {
  ds_error err = { 0 };
  const double *v = ds_dataset_values(ds, name, &err);
  CHECK(v != NULL);
  return v;
}

static double meta(const ds_dataset *ds, const char *key) {
  double v = NAN;
  CHECK(ds_dataset_get_number(ds, key, &v));
  return v;
}

int main(void) {
  ds_body b = capsule();
  ds_aero *a = ds_aero_linear_new();
  ds_aero_set(a, "CA", 1.05, NULL);
  ds_aero_set(a, "CNa", 0.12, NULL);
  ds_aero_set(a, "Cma", -0.17, NULL);
  ds_aero_set(a, "Cmq", -0.025, NULL);
  ds_error err = { 0 };
  ds_tdt_fo *f = ds_tdt_fo_new();
  memset(&f->base.noise, 0, sizeof f->base.noise);
  const double pivot = b.cg_m[0] + 0.02, balance = b.cg_m[0] - 0.03;
  CHECK_OK(ds_facility_set(&f->base, "pivot", pivot, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "balance.station", balance, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "filter_order", 0, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "oversample", 1, 0, &err), err);
  ds_run_request rq = { &b, a, 1, 0 };
  ds_dataset *ds = NULL;
  CHECK_OK(ds_facility_run(&f->base, &rq, &ds, &err), err);
  if (!ds) return unit_done();

  /* 1. Wind off, sample by sample. */
  const double A = f->amplitude, w = 2 * M_PI * f->frequency, a0 = f->mean_alpha, m = b.mass_kg;
  const double *t = chan(ds, "t");
  static const char *const off[6] = { "tare_FX", "tare_FY", "tare_FZ", "tare_MX", "tare_MY", "tare_MZ" };
  const double *rec[6];
  for (int c = 0; c < 6; c++) rec[c] = chan(ds, off[c]);
  const double r[3] = { b.cg_m[0] - pivot, b.cg_m[1], b.cg_m[2] };      /* CG from the pivot */
  const double rB[3] = { b.cg_m[0] - balance, b.cg_m[1], b.cg_m[2] };   /* CG from the balance centre */
  double worst_F = 0, worst_M = 0, scale_F = m * g0, scale_M = m * g0 * b.diameter_m;
  for (size_t k = 0; k < ds->nsamples; k++) {
    double th = a0 + A * sin(w * t[k]), q = A * w * cos(w * t[k]), qd = -A * w * w * sin(w * t[k]);
    double gb[3] = { -g0 * sin(th), 0, g0 * cos(th) };
    /* a_cg = ω̇ × r + ω × (ω × r), ω = (0, q, 0) */
    double acg[3] = { qd * r[2] - q * q * r[0], 0, -qd * r[0] - q * q * r[2] };
    double F[3], M[3];
    for (int i = 0; i < 3; i++) F[i] = m * (gb[i] - acg[i]);
    double om[3] = { 0, q, 0 }, omd[3] = { 0, qd, 0 }, Iw[3], Iwd[3];
    for (int i = 0; i < 3; i++) {
      Iw[i] = Iwd[i] = 0;
      for (int j = 0; j < 3; j++) Iw[i] += b.inertia[i][j] * om[j], Iwd[i] += b.inertia[i][j] * omd[j];
    }
    double wxIw[3] = { om[1] * Iw[2] - om[2] * Iw[1], om[2] * Iw[0] - om[0] * Iw[2], om[0] * Iw[1] - om[1] * Iw[0] };
    double rxF[3] = { rB[1] * F[2] - rB[2] * F[1], rB[2] * F[0] - rB[0] * F[2], rB[0] * F[1] - rB[1] * F[0] };
    for (int i = 0; i < 3; i++) M[i] = -(Iwd[i] + wxIw[i]) + rxF[i];
    for (int i = 0; i < 3; i++) {
      worst_F = fmax(worst_F, fabs(rec[i][k] - F[i]));
      worst_M = fmax(worst_M, fabs(rec[3 + i][k] - M[i]));
    }
  }
  printf("wind off vs closed form: worst force error %.3g N (mg = %.3g N), moment %.3g N m\n", worst_F, scale_F, worst_M);
  /* rounding of a handful of products of O(mg) terms */
  CHECK(worst_F < 1e-12 * scale_F);
  CHECK(worst_M < 1e-12 * scale_M);
  /* the roll and yaw channels carry the products of inertia (not zero) */
  CHECK(fabs(rec[3][0]) > 1e-6 && fabs(rec[5][0]) > 1e-6);

  /* 2. Wind on, tared and reduced: every sample of CA, CN, Cm against the
  ** truth model at α = θ, q̂ = q c̄ / (2V). */
  const double *CA = chan(ds, "CA"), *CN = chan(ds, "CN"), *Cm = chan(ds, "Cm"), *al = chan(ds, "alpha");
  double worst[3] = { 0, 0, 0 };
  const double V = f->velocity, c = b.diameter_m;
  for (size_t k = 0; k < ds->nsamples; k++) {
    double th = a0 + A * sin(w * t[k]), qhat = A * w * cos(w * t[k]) * c / (2 * V);
    worst[0] = fmax(worst[0], fabs(CA[k] - 1.05));
    worst[1] = fmax(worst[1], fabs(CN[k] - 0.12 * th));
    worst[2] = fmax(worst[2], fabs(Cm[k] - (-0.17 * th - 0.025 * qhat)));
    CHECK(fabs(al[k] - th) < 1e-14);   /* the motion phasor's rounding */
  }
  printf("wind on, reduced vs truth: CA %.3g, CN %.3g, Cm %.3g\n", worst[0], worst[1], worst[2]);
  /* the tare subtracts loads ~ m g / (q̄ S) ≈ 0.2 in coefficient terms:
  ** rounding of that */
  CHECK(worst[0] < 1e-12 && worst[1] < 1e-12 && worst[2] < 1e-12);
  ds_dataset_free(ds);

  /* 3. Untared Cmα of a wind-off record, pivot = CG = balance centre, the
  ** default anti-alias filter on. */
  CHECK_OK(ds_facility_set(&f->base, "pivot", NAN, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "balance.station", NAN, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "filter_order", 4, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "oversample", 2, 0, &err), err);
  b.cg_m[2] = 0;                           /* gravity then has no arm about the CG */
  ds_dataset *on = NULL, *wo = NULL;
  CHECK_OK(ds_facility_run(&f->base, &rq, &on, &err), err);
  rq.run_index = 1;
  CHECK_OK(ds_facility_run(&f->base, &rq, &wo, &err), err);
  if (on && wo) {
    static const char *const bal[6] = { "bal_FX", "bal_FY", "bal_FZ", "bal_MX", "bal_MY", "bal_MZ" };
    for (int k = 0; k < 6; k++) {
      memcpy((double *)chan(on, bal[k]), chan(wo, off[k]), on->nsamples * sizeof(double));
      memset((double *)chan(on, off[k]), 0, on->nsamples * sizeof(double));
    }
    CHECK_OK(ds_tdt_fo_reduce(on, &err), err);
    sid_estimate e;
    sid_estimate_init(&e, "regression");
    sid_regression_options ro;
    sid_regression_defaults(&ro);
    ro.colored_bounds = 0;
    const ds_dataset *reduced = on;
    CHECK_OK(sid_regression(&reduced, 1, "Cm ~ 1 + alpha + qhat", &ro, &e, &err), err);
    sid_param *pa = sid_estimate_find(&e, "Cma"), *pq = sid_estimate_find(&e, "Cmq");
    double want = b.inertia[1][1] * w * w / (meta(on, "qbar") * b.area_m2 * b.diameter_m);
    printf("untared wind-off Cma %.12g, I_yy w^2/(q S c) %.12g; Cmq %.3g\n", pa ? pa->value : NAN, want,
           pq ? pq->value : NAN);
    CHECK(pa && fabs(pa->value - want) < 1e-9 * want);
    CHECK(pq && fabs(pq->value) < 1e-9 * want);
    sid_estimate_clear(&e);
  }
  ds_dataset_free(on);
  ds_dataset_free(wo);
  ds_facility_destroy(&f->base);
  ds_aero_free(a);
  return unit_done();
}
