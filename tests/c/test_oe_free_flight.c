/*
** test_oe_free_flight.c — the 6DOF free-flight output-error model
** (sid/output_error/oe_free_flight.c) on Table-1 records:
**  - its dual-number Jacobians ∂f/∂x, ∂f/∂θ, ∂h/∂x against central
**    differences of its own right-hand side and outputs;
**  - simulated at the true parameters and initial state it reproduces the
**    independent 6DOF core's record (quaternions, CVODES/DOP853) — a check
**    of the model's equations, not of the fit;
**  - a noise-free fit from a start 20–100 % off returns the truth;
**  - the same record cut into three segments fitted jointly (common
**    derivatives, each segment its own initial state: sid.free_flight_oe's
**    fit) returns the truth, and each segment's initial state is the
**    record's true state at the segment's first sample.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "estimate.h"
#include "oe_model.h"
#include "output_error.h"
#include "unit.h"
#include "vst_record.h"

static ds_dataset *record(double duration_s, double rate_hz) {
  static ds_body b;
  ds_aero *a = vst_truth();
  ds_free_flight_spec s;
  ds_free_flight_defaults(&s);
  vst_capsule(&b);
  s.body = &b;
  s.aero = a;
  ds_air_tunnel(&s.air, DS_GAS_AIR, 293.15, 101325.0, NAN, NULL);
  s.ode.rtol = 1e-12;
  s.ode.atol = 1e-14;
  s.ode.method = DS_ODE_DOP853;
  s.duration_s = duration_s;
  s.sample_rate_hz = rate_hz;
  s.euler_rad[0] = 20 * M_PI / 180;
  s.euler_rad[1] = 10 * M_PI / 180;
  s.euler_rad[2] = 5 * M_PI / 180;
  s.rates_rad_s[0] = 0.5;
  s.rates_rad_s[1] = 0.3;
  s.velocity_m_s[1] = 0.05;
  double CA;
  ds_aero_get(a, "CA", &CA);
  double V = sqrt(2 * b.mass_kg * s.gravity_m_s2 / (s.air.density_kg_m3 * b.area_m2 * CA));
  ds_error err;
  ds_dataset *r = vst_record(&s, V, &err);
  if (!r) fprintf(stderr, "%s\n", err.message);
  ds_aero_free(a);
  return r;
}

/* The true parameter vector: truth.* and the record's first truth sample. */
static void true_theta(const sid_oe_model *m, const ds_dataset *r, double *th) {
  static const char *const st[12] = { "x", "y", "z", "u", "v", "w", "RX", "RY", "RZ", "p", "q", "r" };
  for (size_t i = 0; i < m->np; i++) {
    char key[DS_NAME_MAX];
    snprintf(key, sizeof key, "truth.%s", m->param[i].name);
    th[i] = 0;
    if (!ds_dataset_get_number(r, key, &th[i])) th[i] = 0;
  }
  int x0 = sid_oe_model_param_index(m, "x0");
  for (int i = 0; i < 12; i++) {
    double v = ds_dataset_values(r, st[i], NULL)[0];
    th[x0 + i] = i >= 6 && i < 9 ? v * M_PI / 180 : v;
  }
}

static void test_jacobians(const ds_dataset *r) {
  ds_error err;
  sid_oe_model *m = sid_oe_free_flight_new(r, &err);
  CHECK_OK(m ? DS_OK : err.status, err);
  if (!m) return;
  size_t nx = m->nx, np = m->np;
  CHECK(nx == 12 && np == 23 && m->ny == 6 && m->nu == 1);
  double th[32], x[12] = { 0.01, -0.02, 0.005, 0.03, -0.04, 0.05, 0.3, -0.2, 0.4, 0.5, -0.3, 0.2 };
  true_theta(m, r, th);
  double u[1] = { ds_dataset_values(r, "V", NULL)[0] };
  double A[12 * 12], B[12 * 32], f0[12], fp[12], fm[12];
  CHECK(m->ops->jac(m, 0, x, th, u, A, B) == 0);
  CHECK(m->ops->rhs(m, 0, x, th, u, f0) == 0);
  double worst_a = 0, worst_b = 0, worst_c = 0;
  for (size_t j = 0; j < nx; j++) {
    double xp[12], xm[12], h = 1e-6;
    memcpy(xp, x, sizeof xp), memcpy(xm, x, sizeof xm);
    xp[j] += h, xm[j] -= h;
    m->ops->rhs(m, 0, xp, th, u, fp);
    m->ops->rhs(m, 0, xm, th, u, fm);
    for (size_t i = 0; i < nx; i++) {
      double fd = (fp[i] - fm[i]) / (2 * h);
      worst_a = fmax(worst_a, fabs(fd - A[i * nx + j]) / (1 + fabs(fd)));
    }
  }
  for (size_t j = 0; j < np; j++) {
    double tp[32], tm[32], h = 1e-6;
    memcpy(tp, th, sizeof tp), memcpy(tm, th, sizeof tm);
    tp[j] += h, tm[j] -= h;
    m->ops->rhs(m, 0, x, tp, u, fp);
    m->ops->rhs(m, 0, x, tm, u, fm);
    for (size_t i = 0; i < nx; i++) {
      double fd = (fp[i] - fm[i]) / (2 * h);
      worst_b = fmax(worst_b, fabs(fd - B[i * np + j]) / (1 + fabs(fd)));
    }
  }
  double y0[6], yp[6], ym[6], C[6 * 12], D[6 * 32];
  m->ops->output(m, 0, x, th, u, y0, C, D);
  for (size_t j = 0; j < nx; j++) {
    double xp[12], xm[12], h = 1e-6;
    memcpy(xp, x, sizeof xp), memcpy(xm, x, sizeof xm);
    xp[j] += h, xm[j] -= h;
    m->ops->output(m, 0, xp, th, u, yp, NULL, NULL);
    m->ops->output(m, 0, xm, th, u, ym, NULL, NULL);
    for (size_t i = 0; i < 6; i++) {
      double fd = (yp[i] - ym[i]) / (2 * h);
      worst_c = fmax(worst_c, fabs(fd - C[i * nx + j]) / (1 + fabs(fd)));
    }
  }
  printf("Jacobians against central differences (h = 1e-6): df/dx %.1e, df/dtheta %.1e, dh/dx %.1e\n", worst_a,
         worst_b, worst_c);
  /* truncation h² f'''/6 ~ 1e-12 × O(10²), rounding eps |f|/h ~ 1e-10 × O(10) */
  CHECK(worst_a < 1e-7 && worst_b < 1e-7 && worst_c < 1e-7);
  sid_oe_model_free(m);
}

/* The model at the truth against the 6DOF core's record. */
static void test_model_vs_core(const ds_dataset *r) {
  ds_error err;
  sid_oe_model *m = sid_oe_free_flight_new(r, &err);
  CHECK_OK(m ? DS_OK : err.status, err);
  if (!m) return;
  double th[32];
  true_theta(m, r, th);
  size_t n = r->nsamples;
  double *y = malloc(n * 6 * sizeof *y);
  ds_status st = sid_oe_simulate(m, th, ds_dataset_values(r, "t", NULL), n, r, 1e-12, 1e-14, y, &err);
  CHECK_OK(st, err);
  static const char *const out[6] = { "RX", "RY", "RZ", "TX", "TY", "TZ" };
  double worst[6] = { 0 };
  for (size_t k = 0; k < n && !st; k++)
    for (int i = 0; i < 6; i++) worst[i] = fmax(worst[i], fabs(y[k * 6 + i] - ds_dataset_values(r, out[i], NULL)[k]));
  printf("model at the truth against the 6DOF core: RX %.1e RY %.1e RZ %.1e deg, TX %.1e TY %.1e TZ %.1e ft\n",
         worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]);
  /* both integrations at rtol 1e-12 over 5 s: agreement to ~1e-9 */
  for (int i = 0; i < 3; i++) CHECK(worst[i] < 1e-7);
  for (int i = 3; i < 6; i++) CHECK(worst[i] < 1e-8);
  free(y);
  sid_oe_model_free(m);
}

static void test_noise_free_fit(const ds_dataset *r) {
  ds_error err;
  sid_oe_model *m = sid_oe_model_for_dataset("free_flight", r, &err);
  CHECK_OK(m ? DS_OK : err.status, err);
  if (!m) return;
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.rtol = 1e-11;
  o.atol = 1e-13;
  /* every parameter (the record's truth has CN0, Cl0, Clp nonzero, which
  ** the default set holds at zero), from the model's own start: the
  ** equation-error chain's estimates, which on this 100 Hz record are off
  ** the truth by ~1e-5 (its interior error), and the initial state from
  ** parabolas through the first 0.1 s; Cmq is moved 20 % off as well */
  for (size_t i = 0; i < m->np; i++) sid_oe_options_estimate(&o, m->param[i].name, NULL);
  int iq = sid_oe_model_param_index(m, "Cmq");
  printf("  start: Cma %.6g Cmq %.6g Cnb %.6g Cnr %.6g CA %.6g\n", m->theta[sid_oe_model_param_index(m, "Cma")],
         m->theta[iq], m->theta[sid_oe_model_param_index(m, "Cnb")], m->theta[sid_oe_model_param_index(m, "Cnr")],
         m->theta[sid_oe_model_param_index(m, "CA")]);
  sid_oe_options_setting(&o, "Cmq")->start = 0.8 * m->theta[iq];
  sid_estimate e;
  sid_estimate_init(&e, "output_error");
  sid_oe_report rep;
  sid_oe_report_init(&rep);
  const ds_dataset *dd[1] = { r };
  ds_status st = sid_output_error(&m, dd, 1, &o, &e, &rep, &err);
  CHECK_OK(st, err);
  printf("noise-free fit: %s; %d iterations, %d simulations, cost %.3g\n", e.message, rep.iterations, rep.simulations,
         rep.cost);
  CHECK(e.converged);
  static const char *const names[] = { "CA", "CN0", "CNa", "CYb", "Cl0", "Clp", "Cm0", "Cma", "Cmq", "Cnb", "Cnr", NULL };
  for (int i = 0; names[i] && !st; i++) {
    sid_param *p = sid_estimate_find(&e, names[i]);
    CHECK(p != NULL);
    if (!p) continue;
    printf("  %-4s %.10g (truth %.10g, rel %.1e)\n", names[i], p->value, p->truth, fabs(p->value / p->truth - 1));
    CHECK_NEAR(p->value, p->truth, 1e-7, 0);   /* measured ~1e-9: Ipopt tol 1e-10, CVODES rtol 1e-11 */
  }
  sid_estimate_clear(&e);
  sid_oe_report_free(&rep);
  sid_oe_model_free(m);
}

/* The record cut into three segments, fitted jointly as sid.free_flight_oe
** does (one model per segment: common derivatives, per-segment initial
** states): the truth to solver precision, derivatives and initial states. */
static void test_segmented_noise_free_fit(const ds_dataset *r) {
  enum { NSEG = 3 };
  ds_error err;
  const double *t = ds_dataset_values(r, "t", NULL);
  size_t n = r->nsamples;
  double dt = t[1] - t[0];
  ds_dataset *seg[NSEG] = { NULL };
  sid_oe_model *m[NSEG] = { NULL };
  size_t first[NSEG];
  int ok = 1;
  for (int s = 0; s < NSEG && ok; s++) {
    size_t k0 = (size_t)s * n / NSEG, k1 = (size_t)(s + 1) * n / NSEG - 1;
    first[s] = k0;
    seg[s] = ds_dataset_slice(r, t[k0] - 0.5 * dt, t[k1] + 0.5 * dt, &err);
    CHECK_OK(seg[s] ? DS_OK : err.status, err);
    if (seg[s]) m[s] = sid_oe_model_for_dataset("free_flight", seg[s], &err);
    CHECK_OK(m[s] ? DS_OK : err.status, err);
    ok = seg[s] && m[s];
  }
  if (ok) {
    sid_oe_options o;
    sid_oe_options_init(&o);
    o.rtol = 1e-11;
    o.atol = 1e-13;
    o.restart = 0;
    for (size_t i = 0; i < m[0]->np; i++) sid_oe_options_estimate(&o, m[0]->param[i].name, NULL);
    sid_estimate e;
    sid_estimate_init(&e, "output_error");
    sid_oe_report rep;
    sid_oe_report_init(&rep);
    const ds_dataset *dd[NSEG] = { seg[0], seg[1], seg[2] };
    ds_status st = sid_output_error(m, dd, NSEG, &o, &e, &rep, &err);
    CHECK_OK(st, err);
    printf("segmented noise-free fit (%d segments, %zu free): %d iterations, %d simulations\n", NSEG, e.nparams,
           rep.iterations, rep.simulations);
    CHECK(st == DS_OK && e.converged);
    static const char *const names[] = { "CA", "CN0", "CNa", "CYb", "Cl0", "Clp", "Cm0", "Cma", "Cmq", "Cnb", "Cnr", NULL };
    double worst = 0;
    for (int i = 0; names[i] && !st; i++) {
      sid_param *p = sid_estimate_find(&e, names[i]);
      CHECK(p != NULL);
      if (!p) continue;
      worst = fmax(worst, fabs(p->value / p->truth - 1));
      CHECK_NEAR(p->value, p->truth, 1e-7, 0);   /* as the one-record fit: Ipopt tol 1e-10, rtol 1e-11 */
    }
    /* each segment's initial pitch angle and pitch rate against the record's truth channels */
    static const char *const truth_ch[2] = { "RY", "q" }, *const est_base[2] = { "RY0", "q0" };
    for (int s = 0; s < NSEG && !st; s++) {
      for (int j = 0; j < 2; j++) {
        char name[SID_NAME_MAX];
        snprintf(name, sizeof name, "%s_run%d", est_base[j], s + 1);
        sid_param *p = sid_estimate_find(&e, name);
        CHECK(p != NULL);
        const double *tv = ds_dataset_values(r, truth_ch[j], NULL);
        CHECK(tv != NULL);
        if (!p || !tv) continue;
        double truth = j == 0 ? tv[first[s]] * M_PI / 180 : tv[first[s]];
        CHECK_NEAR(p->value, truth, 1e-8, 0);
      }
    }
    printf("  derivatives: worst relative error %.1e\n", worst);
    sid_estimate_clear(&e);
    sid_oe_report_free(&rep);
  }
  for (int s = 0; s < NSEG; s++) {
    sid_oe_model_free(m[s]);
    ds_dataset_free(seg[s]);
  }
}

#include <time.h>
static double cpu_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* FF_OE_PROBE=1: the cost of one simulation with and without sensitivities */
static void probe(const ds_dataset *r) {
  ds_error err;
  sid_oe_model *m = sid_oe_model_for_dataset("free_flight", r, &err);
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.rtol = getenv("FF_RTOL") ? atof(getenv("FF_RTOL")) : 1e-11;
  o.atol = 1e-13;
  for (size_t i = 0; i < m->np; i++) sid_oe_options_estimate(&o, m->param[i].name, NULL);
  const ds_dataset *dd[1] = { r };
  sid_oe_problem *p = sid_oe_problem_new(&m, dd, 1, &o, &err);
  if (!p) {
    printf("%s\n", err.message);
    return;
  }
  size_t nf = sid_oe_problem_nfree(p), ny = sid_oe_problem_noutputs(p);
  double *th = calloc(nf, sizeof *th), *y = malloc(ny * sizeof *y), *dy = malloc(ny * nf * sizeof *dy);
  sid_oe_problem_start(p, th);
  double c0 = cpu_s();
  ds_status st = sid_oe_problem_outputs(p, th, y, NULL, &err);
  double c1 = cpu_s();
  ds_status st2 = sid_oe_problem_outputs(p, th, y, dy, &err);
  double c2 = cpu_s();
  double J;
  sid_oe_problem_cost(p, th, &J, &err);
  printf("probe: %zu free, %zu outputs; simulation %.3f s (st %d), with sensitivities %.3f s (st %d); start cost %.3g\n", nf, ny,
         c1 - c0, st, c2 - c1, st2, J);
  free(th), free(y), free(dy);
  sid_oe_problem_free(p);
  sid_oe_model_free(m);
}

int main(void) {
  if (getenv("FF_OE_PROBE")) {
    ds_dataset *r = record(5, 100);
    probe(r);
    ds_dataset_free(r);
    return 0;
  }
  ds_dataset *r = record(5, 100);
  CHECK(r != NULL);
  if (r) {
    test_jacobians(r);
    test_model_vs_core(r);
    test_noise_free_fit(r);
    test_segmented_noise_free_fit(r);
  }
  ds_dataset_free(r);
  return unit_done();
}
