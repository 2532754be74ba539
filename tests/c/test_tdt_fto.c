/*
** test_tdt_fto.c — the TDT free-to-oscillate facility and the decay
** envelope: noise-free viscous decay returns the truth; the wind-off tare
** removes the mechanism's damping; Coulomb friction biases the viscous
** envelope and the Coulomb-aware fit removes the bias; the stops hold the
** model; default noise keeps the mean Cmq within 5 % of the truth; the yaw
** axis (model rolled on the sting) records the pitch run's numbers and the
** reductions give Cnb, Cnr; the wind-off release reused across runs only
** when its inputs are the same.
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

/* The yaw axis: the model rolled 90° on the sting. The yaw run of a model
** whose yaw derivatives carry the pitch model's values (Cnβ = −Cmα,
** Cnr = Cmq, CYβ = −CNα) and no pitch derivatives, on a body whose Izz is
** the pitch body's Iyy, must record the pitch run's numbers: the same
** pivot moment (−q̄Sc̄ Cn = q̄Sc̄ Cm), the same inertia about the pivot and the
** same force through the pivot offset — with every noise source on (the same
** seeds draw the same gusts and encoder noise). Then the decay envelope and
** the FTO regression give Cnb = −Cma and Cnr = Cmq of the pitch run. A body
** with Izz ≠ Iyy so that the rolled inertia is exercised; the pivot 5 mm aft
** of the CG so that the side force and gravity reach the pivot moment.
** Catches a wrong sign or axis in the aerodynamic state, the loads, the
** body's rotation, or the reductions' yaw names and signs. */
static void test_yaw_axis(void) {
  ds_error err = { 0 };
  ds_body by = capsule(), bp = capsule();
  by.inertia[2][2] = 2.6e-3;                           /* yawed: Izz ≠ Iyy */
  bp.inertia[1][1] = 2.6e-3, bp.inertia[2][2] = 2.2e-3; /* pitched: its Iyy is by's Izz */
  ds_aero *pitch = ds_aero_linear_new(), *yaw = ds_aero_linear_new();
  ds_aero_set(pitch, "CA", 1.05, NULL);
  ds_aero_set(pitch, "CNa", -0.1, NULL);
  ds_aero_set(pitch, "Cma", -0.17, NULL);
  ds_aero_set(pitch, "Cmq", -0.025, NULL);
  ds_aero_set(yaw, "CA", 1.05, NULL);
  ds_aero_set(yaw, "CYb", 0.1, NULL);   /* CY = CZ of the pitch model: CZ = −CN */
  ds_aero_set(yaw, "Cnb", 0.17, NULL);
  ds_aero_set(yaw, "Cnr", -0.025, NULL);
  ds_tdt_fto *f = ds_tdt_fto_new();
  ds_tdt_fto_default_noise(&f->base.noise);
  ds_noise_source turb;
  memset(&turb, 0, sizeof turb);
  snprintf(turb.name, sizeof turb.name, "turbulence");
  turb.kind = DS_NOISE_DRYDEN, turb.scale = 1, turb.intensity = 0.007;
  CHECK_OK(ds_noise_put(&f->base.noise, &turb, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "pivot", capsule().cg_m[0] - 0.005, 0, &err), err);
  ds_run_request rp = { &bp, pitch, 31, 2 }, ry = { &by, yaw, 31, 2 };
  ds_dataset *P = NULL, *Y = NULL;
  CHECK_OK(ds_facility_run(&f->base, &rp, &P, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "axis", DS_TDT_AXIS_YAW, 0, &err), err);
  CHECK_OK(ds_facility_run(&f->base, &ry, &Y, &err), err);
  if (!P || !Y) goto done;
  CHECK(strcmp(ds_dataset_get_text(Y, "axis"), "yaw") == 0 && strcmp(ds_dataset_get_text(P, "axis"), "pitch") == 0);
  double IPp = 0, IPy = 0;
  CHECK(ds_dataset_get_number(P, "pivot_inertia", &IPp) && ds_dataset_get_number(Y, "pivot_inertia", &IPy));
  CHECK(IPp == IPy);
  static const char *const ch[] = { "alpha", "tare_alpha", "qbar" };
  for (int c = 0; c < 3; c++) {
    const double *p = ds_dataset_values(P, ch[c], &err), *y = ds_dataset_values(Y, ch[c], &err);
    double worst = 0, scale = 0;
    for (size_t k = 0; k < P->nsamples; k++) worst = fmax(worst, fabs(p[k] - y[k])), scale = fmax(scale, fabs(p[k]));
    printf("yaw axis: %-10s max |yaw - pitch| %.3g (of %.3g)\n", ch[c], worst, scale);
    /* the same arithmetic up to the sign of the moment and the order of the
    ** rotations' sums: rounding, amplified by the integrator's error control */
    CHECK(worst <= 1e-10 * scale);
  }
  sid_fo_opts o;
  sid_fo_opts_default(&o);
  for (int coulomb = 0; coulomb < 2; coulomb++) {
    o.coulomb = coulomb;
    sid_estimate ep, ey;
    sid_estimate_init(&ep, "decay_envelope");
    sid_estimate_init(&ey, "decay_envelope");
    CHECK_OK(sid_fto_decay(P, &o, &ep, &err), err);
    CHECK_OK(sid_fto_decay(Y, &o, &ey, &err), err);
    sid_param *cma = sid_estimate_find(&ep, "Cma"), *cmq = sid_estimate_find(&ep, "Cmq");
    sid_param *cnb = sid_estimate_find(&ey, "Cnb"), *cnr = sid_estimate_find(&ey, "Cnr");
    CHECK(cma && cmq && cnb && cnr && !sid_estimate_find(&ey, "Cma") && !sid_estimate_find(&ey, "Cmq"));
    if (cma && cmq && cnb && cnr) {
      printf("yaw axis, decay envelope (coulomb %d): Cnb %.10g (Cma %.10g), Cnr %.10g (Cmq %.10g)\n", coulomb, cnb->value,
             cma->value, cnr->value, cmq->value);
      CHECK_NEAR(cnb->value, -cma->value, 1e-9, 0);
      CHECK_NEAR(cnr->value, cmq->value, 1e-9, 0);
      CHECK_NEAR(cnb->std_error, cma->std_error, 1e-6, 0);
      CHECK(cnb->truth == 0.17 && cnr->truth == -0.025);   /* the record's truth, by the yaw names */
    }
    sid_estimate_clear(&ep);
    sid_estimate_clear(&ey);
  }
  {
    sid_estimate ep, ey;
    sid_estimate_init(&ep, "fto_regression");
    sid_estimate_init(&ey, "fto_regression");
    o.coulomb = 0;
    CHECK_OK(sid_fto_regression(P, &o, &ep, &err), err);
    CHECK_OK(sid_fto_regression(Y, &o, &ey, &err), err);
    sid_param *cma = sid_estimate_find(&ep, "Cma"), *cmq = sid_estimate_find(&ep, "Cmq");
    sid_param *cnb = sid_estimate_find(&ey, "Cnb"), *cnr = sid_estimate_find(&ey, "Cnr");
    sid_param *cm0 = sid_estimate_find(&ep, "Cm0"), *cn0 = sid_estimate_find(&ey, "Cn0");
    CHECK(cma && cmq && cnb && cnr && cm0 && cn0);
    if (cma && cmq && cnb && cnr && cm0 && cn0) {
      printf("yaw axis, FTO regression: Cnb %.10g (Cma %.10g), Cnr %.10g (Cmq %.10g), Cn0 %.3g (Cm0 %.3g)\n", cnb->value,
             cma->value, cnr->value, cmq->value, cn0->value, cm0->value);
      CHECK_NEAR(cnb->value, -cma->value, 1e-9, 0);
      CHECK_NEAR(cnr->value, cmq->value, 1e-9, 0);
      CHECK_NEAR(cn0->value, -cm0->value, 0, 1e-12);
      CHECK(strcmp(cnr->regressor, "rhat") == 0);
    }
    sid_estimate_clear(&ep);
    sid_estimate_clear(&ey);
  }
done:
  ds_dataset_free(P);
  ds_dataset_free(Y);
  ds_facility_destroy(&f->base);
  ds_aero_free(pitch);
  ds_aero_free(yaw);
}

/* The wind-off release of the last run is reused when its inputs are the
** same (tdt_fto.c, tare_release): a run after another mechanism, body or
** release angle must get its own tare, never the stored one, and a run
** whose tare inputs are those stored gets the tare integrated for them (bit
** for bit; the wind-on flow is not one of them). Noise off, so equal inputs
** mean equal records. Catches a cache key that misses an input (a stale
** tare) and a hit that returns anything but the integrated release. */
static ds_dataset *tare_run(ds_tdt_fto *f, const ds_body *b, const ds_aero *a) {
  ds_run_request rq = { b, a, 5, 0 };
  ds_dataset *ds = NULL;
  ds_error err = { 0 };
  CHECK_OK(ds_facility_run(&f->base, &rq, &ds, &err), err);
  return ds;
}

static double tare_diff(const ds_dataset *x, const ds_dataset *y) {
  if (!x || !y || x->nsamples != y->nsamples) return INFINITY;
  const double *tx = ds_dataset_values(x, "tare_alpha", NULL), *ty = ds_dataset_values(y, "tare_alpha", NULL);
  double d = 0;
  for (size_t k = 0; k < x->nsamples; k++) d = fmax(d, fabs(tx[k] - ty[k]));
  return d;
}

static void test_tare_cache(const ds_aero *a) {
  ds_body b = capsule();
  ds_tdt_fto *f = ds_tdt_fto_new();
  memset(&f->base.noise, 0, sizeof f->base.noise);
  f->duration = 2;
  ds_dataset *ref = tare_run(f, &b, a);
  /* each input changed in turn: a tare of its own (and the stored one
  ** replaced), then the reference inputs again */
  double *fields[] = { &f->spring, &f->viscous, &f->coulomb, &f->release_alpha, &f->spring_alpha };
  for (size_t i = 0; i < sizeof fields / sizeof *fields; i++) {
    double keep = *fields[i];
    *fields[i] = keep * 1.2 + 1e-3;
    ds_dataset *other = tare_run(f, &b, a);
    *fields[i] = keep;
    double d = tare_diff(ref, other);
    printf("tare cache: field %zu changed: max |d tare_alpha| %.3g rad\n", i, d);
    CHECK(d > 1e-6);
    ds_dataset_free(other);
  }
  ds_body heavy = b;
  heavy.inertia[1][1] *= 1.3;
  ds_dataset *other = tare_run(f, &heavy, a);
  CHECK(tare_diff(ref, other) > 1e-6);
  ds_dataset_free(other);
  f->duration = 3;   /* a longer grid: its own tare, equal to ref over ref's samples */
  other = tare_run(f, &b, a);
  f->duration = 2;
  CHECK(other && other->nsamples > ref->nsamples);
  ds_dataset_free(other);
  /* the reference inputs, twice (a miss, then a hit), and once more with
  ** another wind speed (the tare is wind-off: a hit) */
  ds_dataset *again = tare_run(f, &b, a), *hit = tare_run(f, &b, a);
  f->velocity = 45;
  ds_dataset *windy = tare_run(f, &b, a);
  CHECK(tare_diff(ref, again) == 0);
  CHECK(tare_diff(ref, hit) == 0);
  CHECK(tare_diff(ref, windy) == 0 && ds_dataset_values(windy, "alpha", NULL)[500] != ds_dataset_values(ref, "alpha", NULL)[500]);
  ds_dataset_free(ref), ds_dataset_free(again), ds_dataset_free(hit), ds_dataset_free(windy);
  ds_facility_destroy(&f->base);
}

int main(void) {
  test_yaw_axis();
  ds_body b = capsule();
  ds_aero *a = ds_aero_linear_new();
  ds_aero_set(a, "CA", 1.05, NULL);
  ds_aero_set(a, "CNa", -0.1, NULL);
  ds_aero_set(a, "Cma", -0.17, NULL);
  ds_aero_set(a, "Cmq", -0.025, NULL);
  test_tare_cache(a);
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
