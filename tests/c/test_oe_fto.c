/*
** test_oe_fto.c — output error on TDT free-to-oscillate records fitted
** jointly with their wind-off tare (sid_oe_models_for_dataset, tare on):
** the two runs have different models (wind on: aerodynamics + mechanism;
** wind off: mechanism only), so the sensitivities of each run must come from
** its own model. Checked against central differences, run by run: this is
** what caught the CVODES user-data capture (the sensitivity callback kept
** the first run's model, so the tare got the wind-on sensitivities and the
** joint fit could not converge). Also: the tare is part of the default fit,
** and a fit with a tare gets the tighter default tolerances.
** The yaw axis (test_yaw): the truth from a noise-free yaw record, and the
** yaw fit equal to the mirrored pitch fit.
** The 250-run bias check is tests/lua/test_oe_fto_bias.lua.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "oe_model.h"
#include "output_error.h"
#include "tdt_fto.h"
#include "record_keys.h"
#include "unit.h"

static ds_body capsule(void) {
  ds_body b;
  ds_body_init(&b, "Stardust 8-in", 8 * 0.0254, 0.953);
  b.inertia[0][0] = 2.9e-3, b.inertia[1][1] = 2.2e-3, b.inertia[2][2] = 2.2e-3;
  b.cg_m[0] = -0.30 * 8 * 0.0254;
  return b;
}

/* One default-noise tdt_fto record (wind on + tare), 3 s to keep it short. */
static ds_dataset *fto_record(void) {
  ds_body b = capsule();
  ds_aero *a = ds_aero_linear_new();
  ds_aero_set(a, "CA", 1.05, NULL);
  ds_aero_set(a, "Cma", -0.17, NULL);
  ds_aero_set(a, "Cmq", -0.025, NULL);
  ds_tdt_fto *f = ds_tdt_fto_new();
  f->duration = 3;
  ds_run_request rq = { &b, a, 2026, 3 };
  ds_dataset *ds = NULL;
  ds_error err = { 0 };
  CHECK_OK(ds_facility_run(&f->base, &rq, &ds, &err), err);
  ds_facility_destroy(&f->base);
  ds_aero_free(a);
  return ds;
}

/* Sensitivities of the joint wind-on + tare problem against central
** differences, for each run separately. The step of parameter j makes the
** rms output change 1e-4 of the rms output: with CVODES at rtol 1e-12 the
** integration noise in the difference quotient is ~1e-8 relative, and the
** truncation error (second order in a change of 1e-4) ~1e-8, both far below
** the 1e-5 required. A per-run parameter must have exactly zero sensitivity
** in the other run. */
static void test_joint_sensitivities(const ds_dataset *ds) {
  ds_error err = { 0 };
  sid_oe_model *m[2] = { NULL, NULL };
  size_t nm = sid_oe_models_for_dataset(NULL, ds, -1, m, &err);
  CHECK(nm == 2);   /* the tare is fitted by default */
  if (nm != 2) {
    fprintf(stderr, "%s\n", err.message);
    for (size_t i = 0; i < nm; i++) sid_oe_model_free(m[i]);
    return;
  }
  CHECK(strcmp(m[1]->label, "tare") == 0);
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.rtol = 1e-12;
  o.atol = 1e-15;
  const ds_dataset *dd[2] = { ds, ds };
  sid_oe_problem *p = sid_oe_problem_new(m, dd, 2, &o, &err);
  CHECK(p != NULL);
  if (!p) {
    fprintf(stderr, "%s\n", err.message);
    sid_oe_model_free(m[0]), sid_oe_model_free(m[1]);
    return;
  }
  size_t n = sid_oe_problem_nfree(p), ny = sid_oe_problem_noutputs(p), N = ds->nsamples;
  CHECK(ny == 2 * N);
  double th[SID_MAX_PARAMS];
  sid_oe_problem_start(p, th);
  /* off the start's zero friction, so that the Coulomb term is active */
  for (size_t j = 0; j < n; j++) {
    const char *nm_j = sid_oe_problem_name(p, j);
    if (!strcmp(nm_j, "friction_viscous")) th[j] = 1e-4;
    if (!strcmp(nm_j, "friction_coulomb")) th[j] = 2e-4;
    if (!strcmp(nm_j, "Cmq")) th[j] = -0.03;
  }
  double *y = malloc(ny * sizeof *y), *dy = malloc(ny * n * sizeof *dy);
  double *yp = malloc(ny * sizeof *yp), *ym = malloc(ny * sizeof *ym);
  CHECK_OK(sid_oe_problem_outputs(p, th, y, dy, &err), err);
  double yrms = 0;
  for (size_t k = 0; k < ny; k++) yrms += y[k] * y[k];
  yrms = sqrt(yrms / (double)ny);
  for (size_t j = 0; j < n; j++) {
    const char *name = sid_oe_problem_name(p, j);
    double jrms = 0;
    for (size_t k = 0; k < ny; k++) jrms += dy[k * n + j] * dy[k * n + j];
    jrms = sqrt(jrms / (double)ny);
    CHECK(jrms > 0);
    if (!(jrms > 0)) continue;
    double h = 1e-4 * yrms / jrms, keep = th[j];
    th[j] = keep + h;
    CHECK_OK(sid_oe_problem_outputs(p, th, yp, NULL, &err), err);
    th[j] = keep - h;
    CHECK_OK(sid_oe_problem_outputs(p, th, ym, NULL, &err), err);
    th[j] = keep;
    for (size_t r = 0; r < 2; r++) {
      double d2 = 0, s2 = 0, f2 = 0;
      for (size_t k = r * N; k < (r + 1) * N; k++) {
        double fd = (yp[k] - ym[k]) / (2 * h);
        d2 += (fd - dy[k * n + j]) * (fd - dy[k * n + j]);
        s2 += dy[k * n + j] * dy[k * n + j];
        f2 += fd * fd;
      }
      int other_run = (strstr(name, "_tare") != NULL) != (r == 1) &&
                      (!strncmp(name, "alpha0", 6) || !strncmp(name, "alpha_dot0", 10));
      int wind_only = r == 1 && (!strcmp(name, "Cma") || !strcmp(name, "Cmq"));
      if (other_run || wind_only) {
        /* no influence at all: exactly zero, in both the differences and J */
        CHECK(s2 == 0 && f2 == 0);
        continue;
      }
      double rel = sqrt(d2 / s2);
      printf("  d y_%s / d %-18s relative error %.2e\n", r ? "tare" : "on  ", name, rel);
      CHECK(rel < 1e-5);
    }
  }
  free(y), free(dy), free(yp), free(ym);
  sid_oe_problem_free(p);
  sid_oe_model_free(m[0]);
  sid_oe_model_free(m[1]);
}

/* Tolerances: tight with a tare run, the engine's otherwise, given kept. */
static void test_tolerances(const ds_dataset *ds) {
  ds_error err = { 0 };
  sid_oe_model *m[2] = { NULL, NULL };
  size_t nm = sid_oe_models_for_dataset(NULL, ds, -1, m, &err);
  CHECK(nm == 2);
  if (nm != 2) return;
  sid_oe_options def;
  sid_oe_options_init(&def);
  double r = NAN, a = NAN;
  sid_oe_models_default_tolerances(m, 2, &r, &a);
  CHECK(r == 1e-9 && a == 1e-12);
  r = NAN, a = NAN;
  sid_oe_models_default_tolerances(m, 1, &r, &a);   /* the wind-on record alone */
  CHECK(r == def.rtol && a == def.atol);
  r = 1e-6, a = NAN;
  sid_oe_models_default_tolerances(m, 2, &r, &a);
  CHECK(r == 1e-6 && a == 1e-12);
  sid_oe_model_free(m[0]);
  sid_oe_model_free(m[1]);
}

/* One record of the rolled (axis = "yaw") or upright rig: body b, truth a. */
static ds_dataset *rig_record(ds_tdt_fto *f, const ds_body *b, const ds_aero *a, int yaw) {
  ds_error err = { 0 };
  ds_dataset *ds = NULL;
  ds_run_request rq = { b, a, 2026, 5 };
  CHECK_OK(ds_facility_set(&f->base, "axis", yaw ? DS_TDT_AXIS_YAW : DS_TDT_AXIS_PITCH, 0, &err), err);
  CHECK_OK(ds_facility_run(&f->base, &rq, &ds, &err), err);
  return ds;
}

static ds_status fit_record(const ds_dataset *ds, const sid_oe_options *o, sid_estimate *e, ds_error *err) {
  sid_oe_model *m[2] = { NULL, NULL };
  size_t nm = sid_oe_models_for_dataset(NULL, ds, -1, m, err);
  if (nm != 2) return err->status;
  const ds_dataset *dd[2] = { ds, ds };
  sid_estimate_init(e, "output_error");
  ds_status st = sid_output_error(m, dd, 2, o, e, NULL, err);
  sid_oe_model_free(m[0]);
  sid_oe_model_free(m[1]);
  return st;
}

static double value(sid_estimate *e, const char *name) {
  sid_param *p = sid_estimate_find(e, name);
  CHECK(p != NULL);
  return p ? p->value : NAN;
}

/* The yaw axis (the model rolled 90° on the sting, facilities/tdt/tdt_rig.h).
** (1) A noise-free yaw record of the facility whose mechanism is the
** model's (Coulomb friction off, no anti-alias filter: the record is the
** sampled solution of the model's own equation) gives back the truth Cnb,
** Cnr, spring and viscous friction to the integrators' precision (the
** record matches the model integrated at rtol 1e-12 to 6e-10 rad; 1e-8 to
** 1e-7 relative asked of the parameters). (2) With default noise and
** turbulence, the yaw fit of the rolled body equals the pitch fit of the
** upright body with the same inertia about the pivot and the pitch-valued
** truth (Cnb = −Cma, Cnr = Cmq): the records are the same numbers
** (test_tdt_fto.c), and the yaw model only flips signs, which is exact.
** Catches a wrong sign, name or start of the yaw model. */
static void test_yaw(void) {
  ds_error err = { 0 };
  ds_body by = capsule(), bp = capsule();
  by.inertia[2][2] = 2.6e-3;
  bp.inertia[1][1] = 2.6e-3, bp.inertia[2][2] = 2.2e-3;
  ds_aero *pitch = ds_aero_linear_new(), *yaw = ds_aero_linear_new();
  ds_aero_set(pitch, "CA", 1.05, NULL);
  ds_aero_set(pitch, "Cma", -0.17, NULL);
  ds_aero_set(pitch, "Cmq", -0.025, NULL);
  ds_aero_set(yaw, "CA", 1.05, NULL);
  ds_aero_set(yaw, "Cnb", 0.17, NULL);
  ds_aero_set(yaw, "Cnr", -0.025, NULL);
  ds_tdt_fto *f = ds_tdt_fto_new();
  f->duration = 3;
  memset(&f->base.noise, 0, sizeof f->base.noise);
  CHECK_OK(ds_facility_set(&f->base, "friction.coulomb", 0, 0, &err), err);
  CHECK_OK(ds_facility_set(&f->base, "filter_order", 0, 0, &err), err);
  ds_dataset *Y = rig_record(f, &by, yaw, 1);
  if (Y) {
    /* The facility's integration (DOP853 at rtol 1e-9, tdt_fto.c) against
    ** the model's own, 1000× tighter: the record is the sampled solution. */
    sid_oe_model *m = sid_oe_model_for_dataset(NULL, Y, &err);
    CHECK(m != NULL);
    if (m) {
      double th[SID_OE_MAX_MODEL_PARAMS];
      memcpy(th, m->theta, m->np * sizeof *th);
      th[sid_oe_model_param_index(m, "Cnb")] = 0.17;
      th[sid_oe_model_param_index(m, "Cnr")] = -0.025;
      th[sid_oe_model_param_index(m, "beta0")] = f->release_alpha;
      th[sid_oe_model_param_index(m, "beta_dot0")] = 0;
      th[sid_oe_model_param_index(m, "friction_viscous")] = f->viscous;
      th[sid_oe_model_param_index(m, "friction_coulomb")] = 0;
      th[sid_oe_model_param_index(m, "spring")] = f->spring;
      const double *t = ds_dataset_values(Y, "t", &err), *a = ds_dataset_values(Y, "alpha", &err);
      double *ys = malloc(Y->nsamples * sizeof *ys), worst = 0;
      CHECK_OK(sid_oe_simulate(m, th, t, Y->nsamples, NULL, 1e-12, 1e-15, ys, &err), err);
      for (size_t k = 0; k < Y->nsamples; k++) worst = fmax(worst, fabs(ys[k] - a[k]));
      printf("yaw record vs the model at rtol 1e-12: max |d alpha| %.3g rad\n", worst);
      /* global error of rtol 1e-9 over ~18 cycles of a 0.2 rad swing:
      ** ~18 · 2π · 1e-9 · 0.2 rad */
      CHECK(worst < 2e-8);
      free(ys);
      sid_oe_model_free(m);
    }
    sid_oe_options o;
    sid_oe_options_init(&o);
    o.rtol = 1e-11, o.atol = 1e-14;
    /* the default free set without the Coulomb friction (off in this record) */
    static const char *const free_set[] = { "Cnb", "Cnr", "beta0", "beta_dot0", "beta0_tare", "beta_dot0_tare",
                                            "friction_viscous", "spring" };
    for (size_t i = 0; i < sizeof free_set / sizeof free_set[0]; i++)
      CHECK_OK(sid_oe_options_estimate(&o, free_set[i], &err), err);
    sid_estimate e;
    ds_status st = fit_record(Y, &o, &e, &err);
    CHECK_OK(st, err);
    if (st == DS_OK) {
      printf("yaw, noise-free: Cnb %.12g Cnr %.12g spring %.12g viscous %.12g; %s\n", value(&e, "Cnb"), value(&e, "Cnr"),
             value(&e, "spring"), value(&e, "friction_viscous"), e.message);
      CHECK(e.converged);
      CHECK(sid_estimate_find(&e, "Cma") == NULL && sid_estimate_find(&e, "alpha0") == NULL);
      CHECK_NEAR(value(&e, "Cnb"), 0.17, 1e-8, 0);
      CHECK_NEAR(value(&e, "Cnr"), -0.025, 1e-7, 0);
      CHECK_NEAR(value(&e, "spring"), f->spring, 1e-8, 0);
      CHECK_NEAR(value(&e, "friction_viscous"), f->viscous, 1e-5, 0);
      CHECK_NEAR(value(&e, "beta0"), f->release_alpha, 1e-7, 0);
      CHECK(sid_estimate_find(&e, "Cnr")->truth == -0.025);
    }
    sid_estimate_clear(&e);
    ds_dataset_free(Y);
  }
  /* default mechanism and noise, with turbulence */
  ds_facility_destroy(&f->base);
  f = ds_tdt_fto_new();
  f->duration = 3;
  ds_noise_source turb;
  memset(&turb, 0, sizeof turb);
  snprintf(turb.name, sizeof turb.name, "turbulence");
  turb.kind = DS_NOISE_DRYDEN, turb.scale = 1, turb.intensity = 0.007;
  CHECK_OK(ds_noise_put(&f->base.noise, &turb, &err), err);
  ds_dataset *P = rig_record(f, &bp, pitch, 0);
  Y = rig_record(f, &by, yaw, 1);
  if (P && Y) {
    sid_oe_options o;
    sid_oe_options_init(&o);
    sid_estimate ep, ey;
    CHECK_OK(fit_record(P, &o, &ep, &err), err);
    CHECK_OK(fit_record(Y, &o, &ey, &err), err);
    sid_param *cma = sid_estimate_find(&ep, "Cma"), *cmq = sid_estimate_find(&ep, "Cmq");
    sid_param *cnb = sid_estimate_find(&ey, "Cnb"), *cnr = sid_estimate_find(&ey, "Cnr");
    CHECK(cma && cmq && cnb && cnr);
    if (cma && cmq && cnb && cnr) {
      printf("yaw vs pitch, default noise + turbulence: Cnb %.12g (-Cma %.12g), Cnr %.12g (Cmq %.12g), "
             "std errors %.6g %.6g (%.6g %.6g)\n", cnb->value, -cma->value, cnr->value, cmq->value, cnb->std_error,
             cnr->std_error, cma->std_error, cmq->std_error);
      CHECK(ey.converged == ep.converged);
      /* Same records, mirrored arithmetic — but not the same rounding (the
      ** barrier of Cnb's box [0, 3] against Cma's [−3, 0]), so the two
      ** iterations stop at different points of the stopping rule's region:
      ** each ends where the remaining Gauss–Newton step is below 1e-2 σ
      ** (output_error.c, gn_step_negligible), so they agree within 2e-2 σ. */
      CHECK_NEAR(cnb->value, -cma->value, 0, 2e-2 * cma->std_error);
      CHECK_NEAR(cnr->value, cmq->value, 0, 2e-2 * cmq->std_error);
      CHECK_NEAR(cnr->std_error, cmq->std_error, 1e-4, 0);
      sid_param *b0 = sid_estimate_find(&ey, "beta0"), *a0 = sid_estimate_find(&ep, "alpha0");
      CHECK(b0 && a0);
      if (b0 && a0) CHECK_NEAR(b0->value, a0->value, 0, 2e-2 * a0->std_error);
      printf("  differences in standard errors: Cnb %.2e, Cnr %.2e\n", fabs(cnb->value + cma->value) / cma->std_error,
             fabs(cnr->value - cmq->value) / cmq->std_error);
    }
    sid_estimate_clear(&ep);
    sid_estimate_clear(&ey);
  }
  ds_dataset_free(P);
  ds_dataset_free(Y);
  ds_facility_destroy(&f->base);
  ds_aero_free(pitch);
  ds_aero_free(yaw);
}

static double start_of(const sid_oe_model *m, const char *name) {
  int i = sid_oe_model_param_index(m, name);
  CHECK(i >= 0);
  return i >= 0 ? m->theta[i] : NAN;
}

/* The start of an FTO fit with its tare from the two records' decay
** envelopes (oe_pitch.c, decay_start), on records that are exact damped
** cosines α = A e^(−a t) cos(w t) of a linear oscillator (the metadata of a
** default record, the channels replaced): the tare's rate a_off = c_v/2I and
** w_off² = k_s/I − a_off², the wind-on record's a_on = (c_v − K k Cmq)/2I and
** w_on² = (k_s − K Cma)/I − a_on². The envelope points of an exponential
** give the rate to (aT)²/12 of itself (T a half period: < 2e-5) and the
** sampled peaks to (w Δt/2)²/2 (2e-4 at 1 kHz), so c_v and Cmq to 1e-3,
** the frequencies (interpolated crossings of the mean) Cma and the spring to
** 1e-4, the Coulomb torque (none) to 1 % of the default 1e-4 N m, α̇0 to
** 1e-3 of the release's rate scale A w. Catches a wrong sign or factor of
** the envelope's least squares, of the stiffness or of the initial state. */
static void test_decay_start(const ds_dataset *like) {
  ds_dataset *ds = ds_dataset_copy(like);
  CHECK(ds != NULL);
  if (!ds) return;
  /* the conditions as the pitch model reads them */
  sid_oe_pitch_conditions c;
  sid_oe_pitch_conditions_init(&c);
  ds_error err = { 0 };
  CHECK_OK(sid_oe_pitch_conditions_from_dataset(&c, ds, &err), err);
  double I = c.inertia_kgm2, d = c.diameter_m, S = c.area_m2 > 0 ? c.area_m2 : M_PI * d * d / 4;
  double K = c.qbar_pa * S * d, k = d / (2 * c.velocity_mps);
  const double cv = 5e-5, ks = 0.5, cma = -0.17, cmq = -0.025, A = 0.2;
  double a_off = cv / (2 * I), w_off = sqrt(ks / I - a_off * a_off);
  double a_on = (cv - K * k * cmq) / (2 * I), w_on = sqrt((ks - K * cma) / I - a_on * a_on);
  double *al = (double *)ds_dataset_values(ds, "alpha", NULL), *ta = (double *)ds_dataset_values(ds, "tare_alpha", NULL);
  const double *t = ds_dataset_values(ds, "t", NULL);
  for (size_t i = 0; i < ds->nsamples; i++) {
    al[i] = A * exp(-a_on * t[i]) * cos(w_on * t[i]);
    ta[i] = A * exp(-a_off * t[i]) * cos(w_off * t[i]);
  }
  sid_oe_model *m[2] = { NULL, NULL };
  CHECK(sid_oe_models_for_dataset(NULL, ds, -1, m, &err) == 2);
  if (m[0] && m[1]) {
    double g_cv = start_of(m[0], "friction_viscous"), g_cc = start_of(m[0], "friction_coulomb");
    double g_cmq = start_of(m[0], "Cmq"), g_cma = start_of(m[0], "Cma"), g_ks = start_of(m[0], "spring");
    printf("decay start on exact cosines: friction_viscous %.6g (%.6g), friction_coulomb %.3g (0), Cmq %.6g (%.6g), "
           "Cma %.7g (%.7g), spring %.7g (%.7g), alpha_dot0 %.4g (%.4g), alpha_dot0_tare %.4g (%.4g)\n",
           g_cv, cv, g_cc, g_cmq, cmq, g_cma, cma, g_ks, ks, start_of(m[0], "alpha_dot0"), -a_on * A,
           start_of(m[1], "alpha_dot0"), -a_off * A);
    CHECK_NEAR(g_cv, cv, 1e-3, 0);
    CHECK(fabs(g_cc) <= 1e-6);
    CHECK_NEAR(g_cmq, cmq, 1e-3, 0);
    CHECK_NEAR(g_cma, cma, 1e-4, 0);
    CHECK_NEAR(g_ks, ks, 1e-4, 0);
    CHECK_NEAR(start_of(m[0], "alpha_dot0"), -a_on * A, 0, 1e-3 * A * w_on);
    CHECK_NEAR(start_of(m[1], "alpha_dot0"), -a_off * A, 0, 1e-3 * A * w_off);
  }
  sid_oe_model_free(m[0]);
  sid_oe_model_free(m[1]);
  ds_dataset_free(ds);
}

/* The decay start changes where the iterations begin, not the minimum:
** the default fit of a default-noise record equals the fit started where
** the engine started before (Cmq and friction at zero, the initial states
** from the first samples' parabola, Cma and the spring from the sampled
** crossings), each to the Gauss–Newton stopping rule (remaining step below
** 1e-2 σ), so to 2e-2 σ of each other. Catches a start that leads to
** another minimum or to a fit that ends elsewhere. */
static void test_start_same_minimum(const ds_dataset *ds) {
  sid_oe_options o;
  sid_oe_options_init(&o);
  sid_estimate e_new, e_old;
  ds_error err = { 0 };
  CHECK_OK(fit_record(ds, &o, &e_new, &err), err);
  struct { const char *name; double v; } old[] = {
    { "Cmq", 0 }, { "friction_viscous", 0 }, { "friction_coulomb", 0 },
  };
  o.restart = 0;   /* the given start, not the lower-cost one of the two */
  for (size_t i = 0; i < sizeof old / sizeof *old; i++) {
    sid_oe_setting *st = sid_oe_options_setting(&o, old[i].name);
    CHECK(st != NULL);
    if (st) st->start = old[i].v;
  }
  CHECK_OK(fit_record(ds, &o, &e_old, &err), err);
  printf("  default fit: %d iterations (%s); from the zero-damping start: %d iterations (%s)\n", e_new.iterations,
         e_new.message, e_old.iterations, e_old.message);
  CHECK(e_new.converged && e_old.converged);
  for (size_t i = 0; i < e_new.nparams; i++) {
    const sid_param *a = &e_new.param[i], *b = sid_estimate_find(&e_old, a->name);
    CHECK(b != NULL);
    if (!b) continue;
    double r = fabs(a->value - b->value) / a->std_error;
    printf("  decay start vs zero-damping start: %-18s |d| = %.2e sigma\n", a->name, r);
    CHECK(r < 2e-2);
  }
  sid_estimate_clear(&e_new);
  sid_estimate_clear(&e_old);
}

int main(void) {
  test_yaw();
  ds_dataset *ds = fto_record();
  if (ds) {
    test_tolerances(ds);
    test_joint_sensitivities(ds);
    test_decay_start(ds);
    test_start_same_minimum(ds);
    ds_dataset_free(ds);
  }
  return unit_done();
}
