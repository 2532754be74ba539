/*
** test_tdt_fto.c — the TDT free-to-oscillate facility and the decay
** envelope: noise-free viscous decay returns the truth; the wind-off tare
** removes the mechanism's damping; Coulomb friction biases the viscous
** envelope and the Coulomb-aware fit removes the bias; the stops hold the
** model; default noise keeps the mean Cmq within 5 % of the truth.
*/
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fo_methods.h"
#include "tdt_fto.h"
#include "unit.h"

static ds_body capsule(void) {
  ds_body b;
  ds_body_init(&b, "Stardust 8-in", 8 * 0.0254, 0.953);
  b.inertia[0][0] = 2.9e-3, b.inertia[1][1] = 2.2e-3, b.inertia[2][2] = 2.2e-3;
  b.cg_m[0] = -0.30 * 8 * 0.0254;
  return b;
}

static double decay_cmq(ds_tdt_fto *f, const ds_body *b, const ds_aero *a, uint64_t idx, int coulomb, int drop_tare) {
  ds_run_request rq = { b, a, 9, idx };
  ds_dataset *ds = NULL;
  ds_error err = { 0 };
  CHECK_OK(ds_facility_run(&f->base, &rq, &ds, &err), err);
  if (!ds) return NAN;
  if (drop_tare) ds_dataset_remove(ds, "tare_alpha");   /* a record without its tare */
  sid_fo_opts o;
  sid_fo_opts_default(&o);
  o.coulomb = coulomb;
  sid_estimate e;
  sid_estimate_init(&e, "decay_envelope");
  ds_status st = sid_fto_decay(ds, &o, &e, &err);
  CHECK_OK(st, err);
  double v = st == DS_OK ? sid_estimate_find(&e, "Cmq")->value : NAN;
  sid_estimate_clear(&e);
  ds_dataset_free(ds);
  return v;
}

int main(void) {
  ds_body b = capsule();
  ds_aero *a = ds_aero_linear_new();
  ds_aero_set(a, "CA", 1.05, NULL);
  ds_aero_set(a, "CNa", -0.1, NULL);
  ds_aero_set(a, "Cma", -0.17, NULL);
  ds_aero_set(a, "Cmq", -0.025, NULL);
  ds_tdt_fto *f = ds_tdt_fto_new();
  memset(&f->base.noise, 0, sizeof f->base.noise);
  ds_error err = { 0 };

  /* Viscous bearing only, noise-free: the envelope of a linear decay is
  ** exactly exponential; the tare removes the bearing's damping. */
  f->coulomb = 0;
  double v = decay_cmq(f, &b, a, 0, 0, 0);
  printf("viscous bearing, tared: Cmq %.8g\n", v);
  CHECK_NEAR(v, -0.025, 1e-4, 0);
  double untared = decay_cmq(f, &b, a, 0, 0, 1);
  double rho = 101325 / (DS_R_DRY_AIR * 293.15);
  double mech = -f->viscous * 2 * 60.0 / (0.5 * rho * 3600 * b.area_m2 * b.diameter_m * b.diameter_m);
  printf("viscous bearing, no tare: Cmq %.6g (truth + mechanism %.6g)\n", untared, -0.025 + mech);
  CHECK_NEAR(untared, -0.025 + mech, 2e-3, 0);

  /* The FTO regression (smoothed α, mechanism from the tare) on the same
  ** noise-free viscous decay: the Fourier–Wiener derivatives are exact to
  ** ~1e-8 here. */
  {
    ds_run_request rq0 = { &b, a, 9, 0 };
    ds_dataset *d0 = NULL;
    CHECK_OK(ds_facility_run(&f->base, &rq0, &d0, &err), err);
    sid_estimate e;
    sid_estimate_init(&e, "fto_regression");
    CHECK_OK(sid_fto_regression(d0, NULL, &e, &err), err);
    printf("FTO regression, viscous bearing: Cmq %.8g Cma %.8g\n", sid_estimate_find(&e, "Cmq")->value,
           sid_estimate_find(&e, "Cma")->value);
    CHECK_NEAR(sid_estimate_find(&e, "Cmq")->value, -0.025, 1e-5, 0);
    CHECK_NEAR(sid_estimate_find(&e, "Cma")->value, -0.17, 1e-6, 0);
    CHECK_NEAR(sid_estimate_find(&e, "friction.viscous")->value, f->viscous, 1e-5, 0);
    sid_estimate_clear(&e);
    ds_dataset_free(d0);
  }

  /* Coulomb friction: the viscous envelope over-subtracts the wind-off
  ** decay (where the spring is soft and friction dominates); the
  ** Coulomb-aware fit returns the truth. */
  CHECK_OK(ds_facility_set(&f->base, "friction.coulomb", 1e-3, 0, &err), err);
  double biased = decay_cmq(f, &b, a, 0, 0, 0), fixed = decay_cmq(f, &b, a, 0, 1, 0);
  printf("Coulomb 1 mN m: viscous envelope %.5g, Coulomb-aware %.5g\n", biased, fixed);
  CHECK(fabs(biased + 0.025) > 0.2 * 0.025);
  CHECK_NEAR(fixed, -0.025, 5e-3, 0);
  {
    ds_run_request rq0 = { &b, a, 9, 0 };
    ds_dataset *d0 = NULL;
    CHECK_OK(ds_facility_run(&f->base, &rq0, &d0, &err), err);
    sid_fo_opts o;
    sid_fo_opts_default(&o);
    o.coulomb = 1;
    sid_estimate e;
    sid_estimate_init(&e, "fto_regression");
    CHECK_OK(sid_fto_regression(d0, &o, &e, &err), err);
    printf("Coulomb 1 mN m, FTO regression with a Coulomb term: Cmq %.6g, T_c %.4g\n", sid_estimate_find(&e, "Cmq")->value,
           sid_estimate_find(&e, "friction.coulomb")->value);
    CHECK_NEAR(sid_estimate_find(&e, "Cmq")->value, -0.025, 0.01, 0);   /* tanh width ≠ the bearing's: ~0.5 % */
    CHECK_NEAR(sid_estimate_find(&e, "friction.coulomb")->value, 1e-3, 0.02, 0);
    sid_estimate_clear(&e);
    ds_dataset_free(d0);
  }

  /* Stops: released beyond a stop's reach, the model bounces off it and
  ** never goes far past it (contact stiffness 200 N m/rad). */
  CHECK_OK(ds_facility_set(&f->base, "friction.coulomb", 1e-4, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "stops.high", 12.5 * M_PI / 180, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "stops.low", -10 * M_PI / 180, 0, &err), err);
  ds_run_request rq = { &b, a, 9, 0 };
  ds_dataset *ds = NULL;
  CHECK_OK(ds_facility_run(&f->base, &rq, &ds, &err), err);
  const double *al = ds_dataset_values(ds, "alpha", &err);
  double lo = 0;
  for (size_t k = 0; k < ds->nsamples; k++) lo = fmin(lo, al[k]);
  printf("stops at -10 deg: lowest alpha %.4g deg\n", lo * 180 / M_PI);
  CHECK(lo < -10 * M_PI / 180 && lo > -11 * M_PI / 180);
  ds_dataset_free(ds);
  CHECK(ds_facility_set(&f->base, "release_alpha", 20 * M_PI / 180, 0, &err) == DS_EINVAL);   /* beyond a stop */
  CHECK_OK(ds_facility_set(&f->base, "stops.high", 25 * M_PI / 180, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "stops.low", -25 * M_PI / 180, 0, &err), err);

  /* Default noise and mechanism: mean Cmq of 16 runs within 5 % (the
  ** run-to-run scatter is ~0.1 %, the bias is the default Coulomb
  ** friction's ~3 %). */
  ds_tdt_fto_default_noise(&f->base.noise);
  double s = 0, sc = 0;
  const int n = 16;
  for (int i = 0; i < n; i++) s += decay_cmq(f, &b, a, (uint64_t)i, 0, 0), sc += decay_cmq(f, &b, a, (uint64_t)i, 1, 0);
  printf("default noise, %d runs: mean Cmq %.5g (viscous envelope), %.5g (Coulomb-aware)\n", n, s / n, sc / n);
  CHECK_NEAR(s / n, -0.025, 0.05, 0);
  CHECK_NEAR(sc / n, -0.025, 0.05, 0);

  ds_facility_destroy(&f->base);
  ds_aero_free(a);
  return unit_done();
}
