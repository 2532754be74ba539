/*
** test_oe_yaw.c — the MSBS yaw model of the output-error engine
** (sid/output_error/oe_yaw.c) on records made in the test by the model
** itself (sid_oe_simulate), with field and lateral-velocity inputs that
** vary as the rig's do: the joint wind-on + wind-off fit returns the truth
** to the integration's precision from the data-derived start, the
** sensitivities agree with central differences, the wind-on record alone
** returns it when the suspension is at its nominal, and the conditions'
** and channels' errors name what is missing; a camera record slower than
** the record has its noise measured on the frames. (The facility's own records,
** whose 6DOF suspension holds more than the 1-DOF model, are the Lua test
** tests/lua/test_msbs_reduce.lua.)
*/
#include <math.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

#include "oe_yaw.h"
#include "output_error.h"
#include "rng.h"
#include "unit.h"

enum { N = 601 };
static const double rate_hz = 200, qbar = 541.8, V = 30, d = 0.0508, Izz = 2e-5, km = 5.655;
static const double truth_Cn0 = 0.002, truth_Cnb = 0.2, truth_Cnr = -0.5, truth_cm = 3e-6;

/* Inputs of one release (wind-off ones with their own phases). */
static void fill_inputs(ds_dataset *ds, const char *prefix, double phase, ds_error *err) {
  char name[DS_NAME_MAX];
  snprintf(name, sizeof name, "%smap_Bx", prefix);
  double *bx = ds_dataset_add(ds, name, "T", err);
  snprintf(name, sizeof name, "%smap_By", prefix);
  double *by = ds_dataset_add(ds, name, "T", err);
  snprintf(name, sizeof name, "%seps_y_dot", prefix);
  double *vy = ds_dataset_add(ds, name, "m/s", err);
  snprintf(name, sizeof name, "%scam_psi", prefix);
  double *psi = ds_dataset_add(ds, name, "rad", err);
  const double *t = ds_dataset_values(ds, "t", err);
  CHECK(bx && by && vy && psi && t);
  if (!(bx && by && vy && psi && t)) return;
  for (size_t k = 0; k < N; k++) {
    /* the axial field sags and swings by 1 %, the transverse one as the
    ** position loops and the drag winding tilt it, the core moves sideways */
    bx[k] = 4e-3 * (1 + 0.01 * sin(2 * M_PI * 3 * t[k] + phase));
    by[k] = 2e-5 * sin(2 * M_PI * 11 * t[k] + 0.3 + phase);
    vy[k] = 0.01 * sin(2 * M_PI * 7 * t[k] + phase);
    psi[k] = 0;
  }
}

/* A record with its wind-off release, cam_psi and tare_cam_psi simulated
** by the model at the truth. */
static ds_dataset *make_record(int with_tare) {
  ds_error err;
  ds_dataset *ds = ds_dataset_new(N);
  double *t = ds_dataset_add(ds, "t", "s", &err);
  for (size_t k = 0; k < N; k++) t[k] = (double)k / rate_hz;
  fill_inputs(ds, "", 0, &err);
  if (with_tare) fill_inputs(ds, "tare_", 1.1, &err);
  ds_dataset_set_text(ds, "facility", "msbs");
  ds_dataset_set_number(ds, "wind", 1);
  ds_dataset_set_number(ds, "qbar_measured", qbar);
  ds_dataset_set_number(ds, "velocity_measured", V);
  ds_dataset_set_number(ds, "diameter", d);
  ds_dataset_set_number(ds, "area", M_PI * d * d / 4);
  ds_dataset_set_number(ds, "Izz", Izz);
  ds_dataset_set_number(ds, "core_moment", km);
  sid_oe_model *m[2] = { NULL, NULL };
  size_t nm = sid_oe_yaw_models_for_dataset(ds, with_tare, m, &err);
  CHECK(nm == (size_t)(with_tare ? 2 : 1));
  if (nm == 0) {
    fprintf(stderr, "%s\n", err.message);
    return ds;
  }
  for (size_t i = 0; i < nm; i++) {
    double th[SID_OE_MAX_MODEL_PARAMS] = { 0 };
    const double psi0[2] = { 0.07, 0.065 }, rate0[2] = { 0.02, -0.05 };
    th[sid_oe_model_param_index(m[i], "Cn0")] = truth_Cn0;
    th[sid_oe_model_param_index(m[i], "Cnb")] = truth_Cnb;
    th[sid_oe_model_param_index(m[i], "Cnr")] = truth_Cnr;
    th[sid_oe_model_param_index(m[i], "psi0")] = psi0[i];
    th[sid_oe_model_param_index(m[i], "psi_dot0")] = rate0[i];
    th[sid_oe_model_param_index(m[i], "core_moment")] = km;
    th[sid_oe_model_param_index(m[i], "magnetic_damping")] = with_tare ? truth_cm : 0;
    double *y = malloc(N * sizeof *y);
    CHECK_OK(sid_oe_simulate(m[i], th, t, N, ds, 1e-12, 1e-15, y, &err), err);
    memcpy((double *)ds_dataset_values(ds, m[i]->output[0], &err), y, N * sizeof *y);
    free(y);
    sid_oe_model_free(m[i]);
  }
  return ds;
}

static double value(sid_estimate *e, const char *name) {
  sid_param *p = sid_estimate_find(e, name);
  CHECK(p != NULL);
  return p ? p->value : NAN;
}

static void fit(ds_dataset *ds, int tare, sid_estimate *e, sid_oe_report *rep) {
  ds_error err;
  sid_oe_model *m[2] = { NULL, NULL };
  size_t nm = sid_oe_models_for_dataset("msbs", ds, tare, m, &err);
  CHECK(nm > 0);
  const ds_dataset *dd[2] = { ds, ds };
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.rtol = 1e-10;   /* the data's 1e-12: parameters to ~1e-7 */
  o.atol = 1e-13;
  o.restart = 0;
  /* CVODES: with the engine's default DOP853 at these tolerances the
  ** joint fit stops at the iteration limit (measured; the model's round
  ** trip is what this test checks, not the integrator) */
  o.integrator = SID_OE_CVODES;
  sid_estimate_init(e, "output_error");
  sid_oe_report_init(rep);
  CHECK_OK(sid_output_error(m, dd, nm, &o, e, rep, &err), err);
  for (size_t i = 0; i < nm; i++) sid_oe_model_free(m[i]);
}

/* The joint fit: the truth from the data-derived start. */
static void test_joint(void) {
  ds_dataset *ds = make_record(1);
  sid_estimate e;
  sid_oe_report rep;
  fit(ds, 1, &e, &rep);
  CHECK(e.converged);
  printf("joint, noise-free: Cnb %.10f (0.2), Cnr %.10f (-0.5), Cn0 %.3e (2e-3), core moment %.10f (%.4f), "
         "damping %.4e (3e-6), %d iterations\n",
         value(&e, "Cnb"), value(&e, "Cnr"), value(&e, "Cn0"), value(&e, "core_moment"), km,
         value(&e, "magnetic_damping"), rep.iterations);
  CHECK_NEAR(value(&e, "Cnb"), truth_Cnb, 1e-7, 0);
  CHECK_NEAR(value(&e, "Cnr"), truth_Cnr, 1e-6, 0);
  CHECK_NEAR(value(&e, "Cn0"), truth_Cn0, 1e-6, 0);
  CHECK_NEAR(value(&e, "core_moment"), km, 1e-8, 0);
  CHECK_NEAR(value(&e, "magnetic_damping"), truth_cm, 1e-5, 0);
  CHECK_NEAR(value(&e, "psi0_tare"), 0.065, 1e-8, 0);
  sid_estimate_clear(&e);
  sid_oe_report_free(&rep);
  ds_dataset_free(ds);
}

/* The wind-on release alone: the suspension held at the nominal (the
** record's truth here), the aerodynamics back. */
static void test_alone(void) {
  ds_dataset *ds = make_record(0);
  sid_estimate e;
  sid_oe_report rep;
  fit(ds, 0, &e, &rep);
  if (!e.converged) fprintf(stderr, "alone: %s\n", e.message);
  CHECK(e.converged);
  CHECK(sid_estimate_find(&e, "core_moment") == NULL);
  CHECK_NEAR(value(&e, "Cnb"), truth_Cnb, 1e-7, 0);
  CHECK_NEAR(value(&e, "Cnr"), truth_Cnr, 1e-6, 0);
  sid_estimate_clear(&e);
  sid_oe_report_free(&rep);
  ds_dataset_free(ds);
}

/* Output gradients from the sensitivities against central differences. */
static void test_sensitivities(void) {
  ds_dataset *ds = make_record(1);
  ds_error err;
  sid_oe_model *m[2] = { NULL, NULL };
  size_t nm = sid_oe_models_for_dataset("msbs", ds, 1, m, &err);
  const ds_dataset *dd[2] = { ds, ds };
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.rtol = 1e-12;
  o.atol = 1e-15;
  o.integrator = SID_OE_CVODES;
  sid_oe_problem *p = sid_oe_problem_new(m, dd, nm, &o, &err);
  CHECK(p != NULL);
  if (!p) {
    fprintf(stderr, "%s\n", err.message);
    return;
  }
  size_t n = sid_oe_problem_nfree(p), ny = sid_oe_problem_noutputs(p);
  double th[SID_MAX_PARAMS], scale[SID_MAX_PARAMS];
  sid_oe_problem_start(p, th);
  for (size_t j = 0; j < n; j++) {
    /* the step: 1e-4 of the parameter's size or of its typical magnitude */
    char base[SID_NAME_MAX];
    snprintf(base, sizeof base, "%s", sid_oe_problem_name(p, j));
    char *tag = strstr(base, "_tare");
    if (tag) *tag = '\0';
    int idx = sid_oe_model_param_index(m[0], base);
    double typical = idx >= 0 ? m[0]->param[idx].scale : 1;
    scale[j] = fabs(th[j]) > typical ? fabs(th[j]) : typical;
  }
  double *y = malloc(ny * sizeof *y), *dy = malloc(ny * n * sizeof *dy);
  double *yp = malloc(ny * sizeof *yp), *ym = malloc(ny * sizeof *ym);
  CHECK_OK(sid_oe_problem_outputs(p, th, y, dy, &err), err);
  for (size_t j = 0; j < n; j++) {
    double h = 1e-4 * scale[j], keep = th[j];
    th[j] = keep + h;
    sid_oe_problem_outputs(p, th, yp, NULL, &err);
    th[j] = keep - h;
    sid_oe_problem_outputs(p, th, ym, NULL, &err);
    th[j] = keep;
    double maxd = 0, maxs = 0;
    for (size_t k = 0; k < ny; k++) {
      double fd = (yp[k] - ym[k]) / (2 * h);
      if (fabs(fd - dy[k * n + j]) > maxd) maxd = fabs(fd - dy[k * n + j]);
      if (fabs(dy[k * n + j]) > maxs) maxs = fabs(dy[k * n + j]);
    }
    /* central differences: truncation h² y'''/(6 y') ~ 1e-8 relative; the
    ** integrations' own errors (~1e-11 of ψ after the kinks of the
    ** interpolated inputs) over 2h: ~1e-5 of the smallest sensitivity. A
    ** wrong Jacobian entry is an O(1) error. */
    if (!(maxd <= 1e-4 * maxs)) fprintf(stderr, "sensitivity of %s: relative error %.3g\n", sid_oe_problem_name(p, j), maxd / maxs);
    CHECK(maxd <= 1e-4 * maxs);
    CHECK(maxs > 0);
  }
  free(y), free(dy), free(yp), free(ym);
  sid_oe_problem_free(p);
  for (size_t i = 0; i < nm; i++) sid_oe_model_free(m[i]);
  ds_dataset_free(ds);
}

/* A camera slower than the record: frames every 2 samples (100 Hz, at
** the odd samples), white noise σ on each, interpolated linearly between,
** as the rig records cam_psi. The engine measures the noise on the frames
** (the model's output_stride from the metadata camera_frame_rate) plus the
** interpolation's error, so the residuals of the right fit are ~0.74 of it
** ((1 + ½)/2 of σ² on the samples, and the interpolation error, ~0.13 σ²
** here, on both sides), inside [0.35, 2] — the fourth differences of 300
** frames give the variance to ±13 % (1σ). Measured on every sample the
** noise would be 1/20 of the frames' (Δ⁴ of the interpolated record): a
** ratio ≈ 15; at the rig's 4 samples a frame, 1/124 and ≈ 86. */
static void test_interpolated_camera(void) {
  ds_dataset *ds = make_record(0);
  ds_error err;
  ds_dataset_set_number(ds, "camera_frame_rate", rate_hz / 2);
  double *psi = (double *)ds_dataset_values(ds, "cam_psi", &err);
  ds_rng r;
  ds_rng_init(&r, 5, 0, 1);
  const double sigma = 2e-3;
  for (size_t k = 1; k < N; k += 2) psi[k] += sigma * ds_rng_normal(&r);
  psi[0] = psi[1];
  for (size_t k = 2; k < N; k += 2) psi[k] = k + 1 < N ? 0.5 * (psi[k - 1] + psi[k + 1]) : psi[k - 1];
  sid_oe_model *m[1] = { NULL };
  CHECK(sid_oe_models_for_dataset("msbs", ds, 0, m, &err) == 1);
  if (!m[0]) return;
  CHECK(m[0]->output_stride[0] == 2);
  const ds_dataset *dd[1] = { ds };
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.rtol = 1e-9, o.atol = 1e-12, o.restart = 0;
  sid_estimate e;
  sid_oe_report rep;
  sid_estimate_init(&e, "output_error");
  sid_oe_report_init(&rep);
  CHECK_OK(sid_output_error(m, dd, 1, &o, &e, &rep, &err), err);
  printf("camera frames every 2 samples, sigma %.1e rad: residual / measured noise %.3f (expected ~0.74), converged %d, "
         "Cnb %.5f\n", sigma, rep.noise_ratio, e.converged, value(&e, "Cnb"));
  CHECK(rep.noise_ratio > 0.35 && rep.noise_ratio < 2);
  CHECK(e.converged);
  sid_estimate_clear(&e);
  sid_oe_report_free(&rep);
  sid_oe_model_free(m[0]);
  ds_dataset_free(ds);
}

static void test_errors(void) {
  ds_error err;
  sid_oe_model *m[2] = { NULL, NULL };
  ds_dataset *ds = make_record(0);
  /* asking for the wind-off release a record does not have */
  CHECK(sid_oe_models_for_dataset("msbs", ds, 1, m, &err) == 0);
  CHECK(strstr(err.message, "tare_cam_psi") != NULL);
  /* missing metadata: named */
  ds_dataset_set_number(ds, "Izz", 0);
  CHECK(sid_oe_models_for_dataset("msbs", ds, 0, m, &err) == 0);
  CHECK(strstr(err.message, "'Izz'") != NULL);
  ds_dataset_set_number(ds, "Izz", Izz);
  ds_dataset_set_number(ds, "qbar_measured", -1);
  CHECK(sid_oe_models_for_dataset("msbs", ds, 0, m, &err) == 0);
  CHECK(strstr(err.message, "'qbar_measured'") != NULL);
  /* wind off: q̄ is not read at all */
  ds_dataset_set_number(ds, "wind", 0);
  CHECK(sid_oe_models_for_dataset("msbs", ds, 0, m, &err) == 1);
  CHECK(sid_oe_model_param_index(m[0], "core_moment") >= 0 && m[0]->param[sid_oe_model_param_index(m[0], "core_moment")].default_free);
  CHECK(!m[0]->param[sid_oe_model_param_index(m[0], "Cnb")].default_free);
  sid_oe_model_free(m[0]);
  ds_dataset_free(ds);
  /* a record without the field channels */
  ds = ds_dataset_new(16);
  double *t = ds_dataset_add(ds, "t", "s", &err), *psi = ds_dataset_add(ds, "cam_psi", "rad", &err);
  for (size_t k = 0; k < 16; k++) t[k] = (double)k * 1e-3, psi[k] = 0;
  ds_dataset_set_number(ds, "wind", 0);
  ds_dataset_set_number(ds, "diameter", d);
  ds_dataset_set_number(ds, "Izz", Izz);
  ds_dataset_set_number(ds, "core_moment", km);
  CHECK(sid_oe_models_for_dataset("msbs", ds, 0, m, &err) == 0);
  CHECK(strstr(err.message, "'map_Bx'") != NULL);
  ds_dataset_free(ds);
}

int main(void) {
  clock_t c0 = clock();
  test_joint();
  clock_t c1 = clock();
  test_alone();
  clock_t c2 = clock();
  test_sensitivities();
  clock_t c3 = clock();
  test_errors();
  test_interpolated_camera();
  printf("CPU: joint fit %.2f s, wind-on fit %.2f s, sensitivities %.2f s\n", (double)(c1 - c0) / CLOCKS_PER_SEC,
         (double)(c2 - c1) / CLOCKS_PER_SEC, (double)(c3 - c2) / CLOCKS_PER_SEC);
  return unit_done();
}
