/*
** test_rigid_body.c — the 6DOF core against external and analytic truth:
** the NESC Atmos_02 tumbling brick, conservation of energy and angular
** momentum with products of inertia, the linear pitch oscillation (frequency
** and damping ratio), the nonlinear-damping limit cycle, the implicit α̇
** solution, constraints, quaternion/Euler round trips, and the integrator's
** error paths and output modes.
*/
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "angles.h"
#include "integrator.h"
#include "quaternion.h"
#include "rigid_body.h"
#include "unit.h"

#define DEG (M_PI / 180)

typedef struct rig {
  ds_rigid_body rb;
  ds_error err;
} rig;

static int rig_rhs(double t, const double *y, double *ydot, void *ctx) {
  rig *r = ctx;
  return ds_rb_derivatives(&r->rb, t, y, ydot, NULL, &r->err) == DS_OK ? 0 : -1;
}

static void run(rig *r, ds_integrator *it, const ds_ode_options *o, const double *y0, double dt, size_t ns,
                double *out) {
  ds_error err;
  ds_ode_result res;
  ds_error_clear(&r->err);
  ds_status st = ds_integrate(it, o, rig_rhs, NULL, r, 0, y0, dt, ns, out, &r->err, &res, &err);
  CHECK_OK(st, err);
  CHECK(res.nsamples == ns);
}

/* ---------------------------------------------------------------- NESC brick */

typedef struct table {
  size_t rows;
  double t[400], p[400], q[400], r[400];
} table;

static int read_rates(const char *path, table *tb) {
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  char line[8192];
  int ct = -1, cp = -1, cq = -1, cr = -1;
  if (!fgets(line, sizeof line, f)) return fclose(f), 0;
  int col = 0;
  for (char *tok = strtok(line, ",\r\n"); tok; tok = strtok(NULL, ",\r\n"), col++) {
    if (strcmp(tok, "time") == 0) ct = col;
    if (strcmp(tok, "bodyAngularRateWrtEi_deg_s_Roll") == 0) cp = col;
    if (strcmp(tok, "bodyAngularRateWrtEi_deg_s_Pitch") == 0) cq = col;
    if (strcmp(tok, "bodyAngularRateWrtEi_deg_s_Yaw") == 0) cr = col;
  }
  tb->rows = 0;
  while (tb->rows < 400 && fgets(line, sizeof line, f)) {
    col = 0;
    for (char *tok = strtok(line, ",\r\n"); tok; tok = strtok(NULL, ",\r\n"), col++) {
      double v = atof(tok);
      if (col == ct) tb->t[tb->rows] = v;
      if (col == cp) tb->p[tb->rows] = v;
      if (col == cq) tb->q[tb->rows] = v;
      if (col == cr) tb->r[tb->rows] = v;
    }
    tb->rows++;
  }
  fclose(f);
  return ct >= 0 && cp >= 0 && cq >= 0 && cr >= 0 && tb->rows > 0;
}

static void test_nesc_brick(ds_integrator *it, ds_ode_method method) {
  /* The brick of NASA/TM-2015-218675 check case 2 (slug ft² → kg m²; only
  ** the ratios matter for torque-free rotation). Tool 01 and 04 integrate
  ** accurately and agree with an independent RK4 to 4e-10 deg/s; tools 02
  ** and 06 used coarser integration and are ~1e-3 deg/s off, so they cannot
  ** check a core to 1e-6 deg/s: they are reported, not asserted. */
  const double slugft2 = 1.3558179483;
  ds_body b;
  ds_body_init(&b, "brick", 0.1, 5 * 0.45359237);
  b.inertia[0][0] = 0.00189422 * slugft2;
  b.inertia[1][1] = 0.006211019 * slugft2;
  b.inertia[2][2] = 0.007194665 * slugft2;
  rig r;
  ds_error err;
  CHECK_OK(ds_rb_init(&r.rb, &b, &err), err);
  double y0[13], pos[3] = { 0, 0, 0 }, vel[3] = { 0, 0, 0 }, w0[3] = { 10 * DEG, 20 * DEG, 30 * DEG };
  ds_rb_state_init(y0, pos, vel, 0, 0, 0, w0);
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = method;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  size_t ns = 301;
  double *out = malloc(ns * 13 * sizeof *out);
  run(&r, it, &o, y0, 0.1, ns, out);
  const char *tools[4] = { "01", "04", "02", "06" };
  for (int k = 0; k < 4; k++) {
    char path[1024];
    snprintf(path, sizeof path, "%s/nesc-atmos-02/Atmos_02_sim_%s.csv", DYNSTAB_REFERENCE_DIR, tools[k]);
    table tb;
    int ok = read_rates(path, &tb);
    CHECK(ok);
    if (!ok) {
      fprintf(stderr, "could not read %s\n", path);
      continue;
    }
    double worst = 0;
    for (size_t i = 0; i < tb.rows; i++) {
      size_t j = (size_t)lround(tb.t[i] / 0.1);
      if (j >= ns || fabs(tb.t[i] - 0.1 * (double)j) > 1e-9) continue;
      const double *w = out + j * 13 + DS_RB_RATE;
      double d[3] = { w[0] / DEG - tb.p[i], w[1] / DEG - tb.q[i], w[2] / DEG - tb.r[i] };
      for (int c = 0; c < 3; c++) worst = fmax(worst, fabs(d[c]));
    }
    printf("NESC Atmos_02 tool %s (%s): max |body rate difference| over 30 s = %.3g deg/s\n", tools[k],
           method == DS_ODE_DOP853 ? "DOP853" : "Adams", worst);
    /* tools 01/04 are themselves good to 4e-10 deg/s (their README: an
    ** independent RK4 agrees that far); our error at rtol 1e-12 on rates of
    ** 10–30 deg/s over 30 s is ~1e-11·30 s·… well below: the sum stays
    ** under 1e-9 deg/s */
    if (k < 2) CHECK(worst < 1e-9);
    else CHECK(worst < 1e-2); /* the coarse tools still agree to their own accuracy */
  }
  free(out);
}

/* ----------------------------------------------- conservation, products */

static void test_conservation(ds_integrator *it, ds_ode_method method) {
  ds_body b;
  ds_body_init(&b, "lopsided", 0.2, 2.0);
  double I[3][3] = { { 0.020, -0.002, -0.003 }, { -0.002, 0.030, -0.0015 }, { -0.003, -0.0015, 0.040 } };
  memcpy(b.inertia, I, sizeof I);
  rig r;
  ds_error err;
  CHECK_OK(ds_rb_init(&r.rb, &b, &err), err);
  double y0[13], pos[3] = { 1, 2, 3 }, vel[3] = { 3, -1, 2 }, w0[3] = { 1.5, -2.0, 3.0 };
  ds_rb_state_init(y0, pos, vel, 0.3, -0.2, 1.0, w0);
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = method;
  o.rtol = 1e-12;
  o.atol = 1e-14;
  size_t ns = 1001;
  double *out = malloc(ns * 13 * sizeof *out);
  run(&r, it, &o, y0, 0.1, ns, out);
  double E0 = ds_rb_kinetic_energy(&r.rb, y0), H0[3];
  ds_rb_angular_momentum_earth(&r.rb, y0, H0);
  double h0 = sqrt(H0[0] * H0[0] + H0[1] * H0[1] + H0[2] * H0[2]);
  double dE = 0, dH = 0, dq = 0;
  for (size_t k = 0; k < ns; k++) {
    const double *y = out + k * 13;
    double H[3];
    ds_rb_angular_momentum_earth(&r.rb, y, H);
    dE = fmax(dE, fabs(ds_rb_kinetic_energy(&r.rb, y) - E0) / E0);
    dH = fmax(dH, sqrt(pow(H[0] - H0[0], 2) + pow(H[1] - H0[1], 2) + pow(H[2] - H0[2], 2)) / h0);
    double qn = sqrt(y[6] * y[6] + y[7] * y[7] + y[8] * y[8] + y[9] * y[9]);
    dq = fmax(dq, fabs(qn - 1));
  }
  printf("torque-free body with products, 100 s (%s): max relative energy error %.3g, angular momentum %.3g, "
         "| |q| - 1 | %.3g\n", method == DS_ODE_DOP853 ? "DOP853" : "Adams", dE, dH, dq);
  /* rtol 1e-12: each step keeps the invariants to ~rtol and the errors of
  ** the ~10⁴ steps of 100 s add up at most linearly, partly cancelling:
  ** 100 rtol bounds energy and angular momentum (measured 1e-11…5e-11);
  ** the quaternion norm drifts by rounding × steps (measured ≤ 5e-13) */
  CHECK(dE < 100 * o.rtol);
  CHECK(dH < 100 * o.rtol);
  CHECK(dq < 10 * o.rtol);
  /* free translation: straight line at constant earth velocity */
  const double *yl = out + (ns - 1) * 13;
  double c[3][3], ve[3];
  ds_quat_to_dcm(y0 + 6, c);
  for (int i = 0; i < 3; i++) ve[i] = c[i][0] * vel[0] + c[i][1] * vel[1] + c[i][2] * vel[2];
  for (int i = 0; i < 3; i++) CHECK_NEAR(yl[i], pos[i] + 100 * ve[i], 1e-8, 1e-8);
  free(out);
}

/* --------------------------------------------------------- quaternions */

/* ds_atan2 (atan of the quotient plus the quadrant) against libm's atan2 on
** a grid through all four quadrants, magnitudes 1e-8..1e8 and the axes:
** within the 1e-15 rad its header derives; signed zeros and infinities as
** atan2. */
static void test_atan2(void) {
  double worst = 0;
  const double mag[5] = { 1e-8, 1e-3, 1, 1e3, 1e8 };
  for (int a = 0; a < 720; a++) {
    double th = (a + 0.37) * M_PI / 360 - M_PI;
    for (int i = 0; i < 5; i++)
      for (int j = 0; j < 5; j++) {
        double y = mag[i] * sin(th), x = mag[j] * cos(th);
        worst = fmax(worst, fabs(ds_atan2(y, x) - atan2(y, x)));
      }
  }
  printf("ds_atan2 vs atan2: max difference %.3g rad\n", worst);
  CHECK(worst <= 1e-15);
  const double edge[][2] = { { 0.0, 1 }, { -0.0, 1 }, { 0.0, -1 }, { -0.0, -1 }, { 1, 0.0 }, { 1, -0.0 },
                             { -1, 0.0 }, { 0.0, 0.0 }, { -0.0, -0.0 }, { INFINITY, 1 }, { 1, -INFINITY } };
  for (size_t e = 0; e < sizeof edge / sizeof edge[0]; e++) {
    double r = ds_atan2(edge[e][0], edge[e][1]), w = atan2(edge[e][0], edge[e][1]);
    CHECK(r == w && signbit(r) == signbit(w));
  }
}

/* ds_sincos_turn against sin/cos of 2πu in long double (64-bit mantissa,
** with the whole turns removed exactly first, so the reference is ~500×
** finer than a double's rounding) over a grid of
** turns through every quadrant, the quadrant boundaries, random fractions
** and large turn counts: within 3e-16 absolute, the bound its header
** derives (0.5 ulp of |x| <= π/4 from rounding 2π·r, plus the Horner sum's
** roundings, a little over 1 ulp of 1). Exactly 0 and ±1 at the quadrant
** points, where the reduction leaves x = 0. */
static void test_sincos_turn(void) {
  const long double two_pi = 6.283185307179586476925286766559005768L;
  double worst = 0;
  uint64_t state = 0x9e3779b97f4a7c15u;
  for (int k = -40000; k <= 40000; k++) {
    double u;
    if (k % 2 == 0) u = k / 8192.0 + 1e-9 * (k % 7);   /* grid with small offsets off the boundaries */
    else {                                          /* random turns, up to 1e6 of them */
      state = state * 6364136223846793005u + 1442695040888963407u;
      u = (double)(state >> 11) * 0x1p-53 * (k % 3 == 0 ? 1e6 : 1.0);
    }
    double s, c;
    ds_sincos_turn(u, &s, &c);
    long double a = two_pi * ((long double)u - nearbyintl((long double)u));   /* exact fraction first */
    worst = fmax(worst, fmax(fabs(s - (double)sinl(a)), fabs(c - (double)cosl(a))));
  }
  printf("ds_sincos_turn vs long-double sin/cos of 2*pi*u: max difference %.3g\n", worst);
  CHECK(worst <= 3e-16);
  const double quarter[] = { 0, 0.25, 0.5, 0.75, 1, -0.25, 12.5 };
  const double want_s[] = { 0, 1, 0, -1, 0, -1, 0 }, want_c[] = { 1, 0, -1, 0, 1, 0, -1 };
  for (int i = 0; i < 7; i++) {
    double s, c;
    ds_sincos_turn(quarter[i], &s, &c);
    CHECK(s == want_s[i] && c == want_c[i]);
  }
  double s, c;   /* past 2^50 turns there is no fraction: libm's answer for 2π·u */
  ds_sincos_turn(0x1p52, &s, &c);
  CHECK(s == sin(2 * M_PI * 0x1p52) && c == cos(2 * M_PI * 0x1p52));
}

static void test_quaternion(void) {
  double angles[4][3] = { { 0.1, 0.2, 0.3 }, { -2.5, 1.2, -3.0 }, { 3.0, -1.4, 2.0 }, { 0, 0, 0 } };
  for (int k = 0; k < 4; k++) {
    double q[4], phi, th, psi;
    ds_quat_from_euler321(angles[k][0], angles[k][1], angles[k][2], q);
    ds_quat_to_euler321(q, &phi, &th, &psi);
    CHECK_NEAR(phi, angles[k][0], 1e-12, 1e-12);
    CHECK_NEAR(th, angles[k][1], 1e-12, 1e-12);
    CHECK_NEAR(psi, angles[k][2], 1e-12, 1e-12);
    /* The DCM equals Rz(ψ) Ry(θ) Rx(φ). */
    double c[3][3];
    ds_quat_to_dcm(q, c);
    double f = angles[k][0], t = angles[k][1], s = angles[k][2];
    CHECK_NEAR(c[2][0], -sin(t), 1e-14, 1e-14);
    CHECK_NEAR(c[0][0], cos(t) * cos(s), 1e-14, 1e-14);
    CHECK_NEAR(c[2][1], sin(f) * cos(t), 1e-14, 1e-14);
    CHECK_NEAR(c[1][2], cos(f) * sin(t) * sin(s) - sin(f) * cos(s), 1e-14, 1e-14);
  }
  /* Euler rates vs differentiated angles along a numerically rotated q. */
  double q[4], w[3] = { 0.3, -0.4, 0.5 }, qd[4], h = 1e-6;
  ds_quat_from_euler321(0.2, 0.3, 0.4, q);
  ds_quat_derivative(q, w, 0, qd);
  double qp[4], qm[4], a1[3], a0[3], rates[3];
  for (int i = 0; i < 4; i++) qp[i] = q[i] + h * qd[i], qm[i] = q[i] - h * qd[i];
  ds_quat_to_euler321(qp, &a1[0], &a1[1], &a1[2]);
  ds_quat_to_euler321(qm, &a0[0], &a0[1], &a0[2]);
  ds_euler321_rates(0.2, 0.3, w, rates);
  for (int i = 0; i < 3; i++) CHECK_NEAR((a1[i] - a0[i]) / (2 * h), rates[i], 1e-7, 1e-9);
}

/* ------------------------------------------------- pitch oscillation */

typedef struct pitch_rig {
  rig r;
  ds_rb_aero aero;
  double qbar, S, c, Iyy, V;
} pitch_rig;

/* A capsule held at its CG in a uniform 60 m/s stream (translation fixed):
** α = θ exactly, so the pitch equation is exactly linear:
** Iyy θ̈ = q̄ S c̄ (Cmα θ + (Cmq + Cmα̇) θ̇ c̄/(2V)). */
static void setup_pitch(pitch_rig *pr, ds_aero *a, double theta0) {
  ds_body b;
  ds_body_init(&b, "Stardust 8-in", 0.2032, 0.953);
  b.inertia[0][0] = 2.9e-3;
  b.inertia[1][1] = b.inertia[2][2] = 2.2e-3;
  b.cg_m[0] = -0.3 * 0.2032;
  ds_error err;
  CHECK_OK(ds_rb_init(&pr->r.rb, &b, &err), err);
  int lock[3] = { 1, 0, 1 };
  CHECK_OK(ds_rb_set_constraints(&pr->r.rb, 1, lock, &err), err);
  pr->aero.aero = a;
  pr->aero.use_atmosphere = 0;
  CHECK_OK(ds_air_tunnel(&pr->aero.air, DS_GAS_AIR, 293.15, 101325, NAN, &err), err);
  CHECK_OK(ds_rb_add_provider(&pr->r.rb, "aero", ds_rb_aero_provider, &pr->aero, &err), err);
  pr->V = 60;
  pr->qbar = 0.5 * pr->aero.air.density_kg_m3 * pr->V * pr->V;
  pr->S = b.area_m2;
  pr->c = b.diameter_m;
  pr->Iyy = b.inertia[1][1];
  (void)theta0;
}

static void pitch_initial(const pitch_rig *pr, double theta0, double y0[13]) {
  /* earth velocity (V, 0, 0): body components Cᵀ (V, 0, 0) */
  double vel[3] = { pr->V * cos(theta0), 0, pr->V * sin(theta0) };
  double pos[3] = { 0, 0, 0 }, w0[3] = { 0, 0, 0 };
  ds_rb_state_init(y0, pos, vel, 0, theta0, 0, w0);
}

/* Least squares of θ_{k+1} = a1 θ_k + a2 θ_{k−1}, which the sampled free
** response of a linear 2nd-order system satisfies exactly; the poles
** z = e^{λ dt} give ωn = |λ| and ζ = −Re λ / |λ|. */
static void identify(const double *theta, size_t n, double dt, double *wn, double *zeta) {
  double s11 = 0, s12 = 0, s22 = 0, b1 = 0, b2 = 0;
  for (size_t k = 1; k + 1 < n; k++) {
    double x1 = theta[k], x2 = theta[k - 1], yk = theta[k + 1];
    s11 += x1 * x1, s12 += x1 * x2, s22 += x2 * x2, b1 += x1 * yk, b2 += x2 * yk;
  }
  double det = s11 * s22 - s12 * s12;
  double a1 = (b1 * s22 - b2 * s12) / det, a2 = (s11 * b2 - s12 * b1) / det;
  /* z² − a1 z − a2 = 0, complex pair: |z|² = −a2, cos(arg z) = a1 / (2|z|) */
  double r = sqrt(-a2), th = acos(a1 / (2 * r));
  double re = log(r) / dt, im = th / dt;
  *wn = sqrt(re * re + im * im);
  *zeta = -re / *wn;
}

static void test_pitch_oscillation(ds_integrator *it) {
  ds_error err;
  ds_aero *a = ds_aero_linear_new();
  ds_aero_set(a, "CA", 1.05, &err);
  ds_aero_set(a, "Cma", -0.17, &err);
  ds_aero_set(a, "Cmq", -0.02, &err);
  ds_aero_set(a, "Cmadot", -0.005, &err);   /* implicit α̇ term: total damping −0.025 */
  pitch_rig pr;
  setup_pitch(&pr, a, 0);
  double y0[13];
  pitch_initial(&pr, 2 * DEG, y0);
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.rtol = 1e-10;
  o.atol = 1e-12;
  double dt = 0.001;
  size_t ns = 3001;
  double *out = malloc(ns * 13 * sizeof *out), *theta = malloc(ns * sizeof *theta);
  run(&pr.r, it, &o, y0, dt, ns, out);
  double k1 = pr.qbar * pr.S * pr.c / pr.Iyy;
  double wn = sqrt(0.17 * k1), zeta = 0.025 * k1 * pr.c / (2 * pr.V) / (2 * wn);
  double wd = wn * sqrt(1 - zeta * zeta), worst = 0;
  for (size_t k = 0; k < ns; k++) {
    double phi, th, psi, t = (double)k * dt;
    ds_quat_to_euler321(out + k * 13 + 6, &phi, &th, &psi);
    theta[k] = th;
    double exact = 2 * DEG * exp(-zeta * wn * t) * (cos(wd * t) + zeta * wn / wd * sin(wd * t));
    worst = fmax(worst, fabs(th - exact));
  }
  double wn_id, zeta_id;
  identify(theta, ns, dt, &wn_id, &zeta_id);
  printf("pitch oscillation: wn %.9g rad/s (analytic %.9g, rel err %.2g), zeta %.9g (analytic %.9g, rel err %.2g), "
         "max |theta - analytic| %.2g rad\n", wn_id, wn, fabs(wn_id / wn - 1), zeta_id, zeta, fabs(zeta_id / zeta - 1),
         worst);
  /* The record is noise-free: the identified ωn and ζ are off only by
  ** the trajectory's own error, at most worst / amplitude relative in ωn
  ** and worst / amplitude absolute in ζ (a perturbation δθ of a damped
  ** sinusoid moves its pole by ~δθ/θ0 · ωn). */
  double rel = worst / (2 * DEG);
  CHECK_NEAR(wn_id, wn, 3 * rel, 0);
  CHECK_NEAR(zeta_id, zeta, 0, 3 * rel);
  CHECK(worst < 1e-6 * 2 * DEG);
  free(out);
  free(theta);
  ds_aero_free(a);
}

/* Nonlinear damping Cmq(αT) = C0 [1 − (αT/αz)²], C0 > 0: energy balance over
** one cycle of α = A sin ωt, ∫ Cmq(α) α̇² dt = 0, gives A = 2 αz. It is a
** first-harmonic (slowly varying amplitude) result, exact as the damping
** per cycle goes to zero; here |C0| q̄Sc̄²/(2V Iyy)/(2ωn) ≈ 0.008, so the
** amplitude is within a fraction of a percent of 2αz: checked to 1 %,
** approached from below (2°) and from above (16°). */
static void test_limit_cycle(ds_integrator *it) {
  ds_error err;
  ds_aero *a = ds_aero_linear_new();
  ds_aero_set(a, "Cma", -0.17, &err);
  ds_aero_set(a, "C0", 0.05, &err);
  ds_aero_set(a, "alpha_z", 5 * DEG, &err);
  double starts[2] = { 2 * DEG, 16 * DEG };
  for (int s = 0; s < 2; s++) {
    pitch_rig pr;
    setup_pitch(&pr, a, 0);
    double y0[13];
    pitch_initial(&pr, starts[s], y0);
    ds_ode_options o;
    ds_ode_options_default(&o);
    double dt = 0.001;
    size_t ns = 60001;
    double *out = malloc(ns * 13 * sizeof *out);
    run(&pr.r, it, &o, y0, dt, ns, out);
    double amp = 0;
    for (size_t k = ns - 2000; k < ns; k++) {
      double phi, th, psi;
      ds_quat_to_euler321(out + k * 13 + 6, &phi, &th, &psi);
      amp = fmax(amp, fabs(th));
    }
    printf("limit cycle from %.0f deg: amplitude %.4f deg (2 alpha_z = 10 deg)\n", starts[s] / DEG, amp / DEG);
    CHECK_NEAR(amp, 10 * DEG, 0.01, 0);
    free(out);
  }
  ds_aero_free(a);
}

/* α̇ terms are solved, not lagged: with a large CNadot the α̇ the
** equations used equals ∇α · V̇ of the derivative they return. */
static void test_implicit_alpha_dot(void) {
  ds_error err;
  ds_aero *a = ds_aero_linear_new();
  ds_aero_set(a, "CA", 1.0, &err);
  ds_aero_set(a, "CNa", 2.0, &err);
  ds_aero_set(a, "CNadot", 3.0, &err);
  ds_aero_set(a, "CYbdot", -2.0, &err);
  ds_aero_set(a, "Cmadot", -0.3, &err);
  pitch_rig pr;
  setup_pitch(&pr, a, 0);
  int lock[3] = { 0, 0, 0 };
  CHECK_OK(ds_rb_set_constraints(&pr.r.rb, 0, lock, &err), err);
  double y0[13], pos[3] = { 0, 0, 0 }, vel[3] = { 20, 3, 4 }, w0[3] = { 0.5, 2, -1 }, yd[13];
  ds_rb_state_init(y0, pos, vel, 0.1, 0.2, 0.3, w0);
  ds_rb_eval ev;
  CHECK_OK(ds_rb_derivatives(&pr.r.rb, 0, y0, yd, &ev, &err), err);
  const double *v = y0 + 3, *vd = yd + 3;
  double uw2 = v[0] * v[0] + v[2] * v[2], V2 = uw2 + v[1] * v[1];
  double adot = (v[0] * vd[2] - v[2] * vd[0]) / uw2;
  double bdot = (vd[1] * uw2 - v[1] * (v[0] * vd[0] + v[2] * vd[2])) / (V2 * sqrt(uw2));
  CHECK_NEAR(ev.kin.alpha_dot, adot, 1e-12, 1e-12);
  CHECK_NEAR(ev.kin.beta_dot, bdot, 1e-12, 1e-12);
  CHECK(fabs(ev.kin.alpha_dot) > 0.1);
  /* Output code asks for the kinematics and loads alone (ydot NULL): the
  ** same numbers to the bit as with the state derivatives (it would catch
  ** an early return before the α̇/β̇ solution or the per-provider α̇ terms). */
  ds_rb_eval ev2;
  CHECK_OK(ds_rb_derivatives(&pr.r.rb, 0, y0, NULL, &ev2, &err), err);
  CHECK(ev2.kin.alpha_dot == ev.kin.alpha_dot && ev2.kin.beta_dot == ev.kin.beta_dot);
  CHECK(ev2.kin.alpha == ev.kin.alpha && ev2.kin.beta == ev.kin.beta && ev2.kin.airspeed == ev.kin.airspeed);
  for (int i = 0; i < 3; i++) {
    CHECK(ev2.force[i] == ev.force[i] && ev2.moment[i] == ev.moment[i]);
    for (size_t j = 0; j < pr.r.rb.nproviders; j++)
      CHECK(ev2.each[j].force[i] == ev.each[j].force[i] && ev2.each[j].moment[i] == ev.each[j].moment[i]);
  }
  ds_aero_free(a);
}


static ds_status sample_other_provider(void *ctx, const ds_rb_kin *k, ds_rb_loads *out, ds_error *err) {
  (void)ctx, (void)k, (void)err;
  out->force[0] = 1;
  return DS_OK;
}

/* ds_rb_sample_eval (output code's evaluation at a sample) gives what
** ds_rb_derivatives with ev gives, to the bit (memcmp: the sign of a zero
** too), over the compositions a free flight makes (gravity, aerodynamics,
** both, either order, none), the models (linear, α̇/β̇ terms, nonlinear
** damping, a table), the gases (tunnel, standard atmosphere), wind with a
** rate, the translation fixed, and states with exact zeros (planar
** motion, zero airspeed) as well as random ones. It catches the wrong
** provider's loads as the aerodynamic ones (tried: 1,264 failed checks), a
** skipped α̇ solution or gas. (A provider's α̇ terms summed as
** (F + a α̇) + b β̇ instead of F + (a α̇ + b β̇) it cannot see: no model has
** both partials in one component, so the two orders agree.) */
static void sample_wind(void *ctx, double t, const double pos_m[3], double wind[3], double wind_rate[3]) {
  (void)ctx;
  wind[0] = 3 + 0.5 * sin(t) + 0.01 * pos_m[0], wind[1] = -1 + 0.2 * cos(2 * t), wind[2] = 0.7 * t;
  wind_rate[0] = 0.5 * cos(t), wind_rate[1] = -0.4 * sin(2 * t), wind_rate[2] = 0.7;
}

static int same_bits(const double *a, const double *b, size_t n) { return memcmp(a, b, n * sizeof *a) == 0; }

static void test_sample_eval(void) {
  ds_error err;
  ds_aero *models[4];
  models[0] = ds_aero_linear_new();
  models[1] = ds_aero_linear_new();
  models[2] = ds_aero_linear_new();
  const char *lin[] = { "CA", "CN0", "CNa", "CY0", "CYb", "Cl0", "Clp", "Cm0", "Cma", "Cmq", "Cn0", "Cnb", "Cnr" };
  const double val[] = { 1.05, 0.01, -0.1, 0.002, -0.1, 1e-4, -0.005, 0.001, -0.17, -0.025, -0.001, 0.17, -0.025 };
  for (int m = 0; m < 3; m++)
    for (size_t i = 0; i < sizeof lin / sizeof *lin; i++) CHECK_OK(ds_aero_set(models[m], lin[i], val[i], &err), err);
  CHECK_OK(ds_aero_set(models[1], "CNadot", 0.3, &err), err);
  CHECK_OK(ds_aero_set(models[1], "CYbdot", -0.2, &err), err);
  CHECK_OK(ds_aero_set(models[1], "Cmadot", -0.05, &err), err);
  CHECK_OK(ds_aero_set(models[1], "Cnbdot", 0.04, &err), err);
  CHECK_OK(ds_aero_set(models[2], "C0", -0.03, &err), err);
  CHECK_OK(ds_aero_set(models[2], "alpha_z", 0.5, &err), err);
  const double ta[] = { 0, 0.2, 0.5, 1.6 }, tca[] = { 1.05, 1.0, 0.9, 0.3 }, tcn[] = { 0, 0.05, 0.12, 0.4 },
               tcm[] = { 0, -0.02, -0.05, -0.08 }, tcmq[] = { -0.02, -0.025, -0.03, -0.03 };
  CHECK_OK(ds_aero_table_new(4, ta, tca, tcn, tcm, tcmq, 1, &models[3], &err), err);
  CHECK_OK(ds_aero_set(models[3], "Cmadot", -0.01, &err), err);
  ds_body b;
  ds_body_init(&b, "capsule", 0.2032, 0.953);
  b.inertia[0][0] = 2.9e-3, b.inertia[1][1] = 2.2e-3, b.inertia[2][2] = 2.3e-3;
  b.inertia[0][2] = b.inertia[2][0] = 1e-4;
  b.cg_m[0] = -0.06, b.cg_m[2] = 0.002;
  uint64_t rng = 0x9e3779b97f4a7c15u;
  size_t compared = 0, zero_sign = 0;
  for (int comp = 0; comp < 5; comp++)          /* none, gravity, aero, gravity + aero, aero + gravity */
    for (int m = 0; m < 4; m++)
      for (int gas = 0; gas < 2; gas++)
        for (int wind = 0; wind < 2; wind++)
          for (int fix = 0; fix < 2; fix++) {
            ds_rigid_body rb;
            CHECK_OK(ds_rb_init(&rb, &b, &err), err);
            int lock[3] = { 0, 0, 0 };
            CHECK_OK(ds_rb_set_constraints(&rb, fix, lock, &err), err);
            ds_rb_gravity g = { { 0.3, -0.2, 9.80665 } };
            ds_rb_aero a = { .aero = models[m], .use_atmosphere = gas, .altitude0_m = 1000 };
            CHECK_OK(ds_air_tunnel(&a.air, DS_GAS_AIR, 293.15, 101325, NAN, &err), err);
            if (comp == 1 || comp == 3) CHECK_OK(ds_rb_add_provider(&rb, "gravity", ds_rb_gravity_provider, &g, &err), err);
            if (comp >= 2) CHECK_OK(ds_rb_add_provider(&rb, "aero", ds_rb_aero_provider, &a, &err), err);
            if (comp == 4) CHECK_OK(ds_rb_add_provider(&rb, "gravity", ds_rb_gravity_provider, &g, &err), err);
            if (wind) rb.wind = sample_wind;
            CHECK(ds_rb_sample_applies(&rb));
            int aero_index = comp == 2 || comp == 4 ? 0 : comp == 3 ? 1 : -1;
            for (int trial = 0; trial < 40; trial++) {
              double y[13], pos[3], vel[3], w[3], e[3];
              for (int i = 0; i < 3; i++) {
                double u[4];
                for (int j = 0; j < 4; j++) {
                  rng = rng * 6364136223846793005u + 1442695040888963407u;
                  u[j] = (double)(rng >> 11) * 0x1p-53 * 2 - 1;
                }
                pos[i] = 50 * u[0], vel[i] = (i == 0 ? 40 : 8) * u[1] + (i == 0 ? 20 : 0), w[i] = 2 * u[2], e[i] = 1.2 * u[3];
              }
              if (trial == 0) vel[1] = vel[2] = w[0] = w[2] = e[0] = e[2] = 0;   /* planar: exact zeros */
              if (trial == 1) vel[0] = vel[1] = vel[2] = 0;                       /* no airspeed without wind */
              if (trial == 2) w[0] = w[1] = w[2] = 0, e[0] = e[1] = e[2] = 0, vel[1] = vel[2] = 0;
              ds_rb_state_init(y, pos, vel, e[0], e[1], e[2], w);
              double t = 0.37 * trial;
              ds_rb_eval ev;
              ds_rb_sample sm;
              ds_error e1, e2;
              ds_status s1 = ds_rb_derivatives(&rb, t, y, NULL, &ev, &e1);
              ds_status s2 = ds_rb_sample_eval(&rb, t, y, &sm, &e2);
              CHECK(s1 == s2);
              if (s1 != DS_OK) {
                CHECK(strcmp(e1.message, e2.message) == 0);
                continue;
              }
              const ds_rb_kin *k = &ev.kin;
              int ok = same_bits(&sm.alpha, &k->alpha, 1) && same_bits(&sm.beta, &k->beta, 1) &&
                       same_bits(&sm.airspeed, &k->airspeed, 1) && same_bits(&sm.alpha_dot, &k->alpha_dot, 1) &&
                       same_bits(&sm.beta_dot, &k->beta_dot, 1) && same_bits(sm.v_air_body, k->v_air_body, 3) &&
                       same_bits(sm.wind_earth, k->wind_earth, 3) && same_bits(sm.force, ev.force, 3) &&
                       same_bits(sm.moment, ev.moment, 3);
              int has_aero = aero_index >= 0 && k->airspeed > 0;
              ok = ok && sm.has_aero == has_aero;
              if (has_aero)
                ok = ok && same_bits(sm.aero_force, ev.each[aero_index].force, 3) &&
                     same_bits(sm.aero_moment, ev.each[aero_index].moment, 3) &&
                     same_bits(&sm.density_kg_m3, &a.last_density_kg_m3, 1) &&
                     same_bits(&sm.speed_of_sound_m_s, &a.last_speed_of_sound_m_s, 1);
              CHECK(ok);
              compared++;
              for (int i = 0; i < 3; i++) zero_sign += (ev.force[i] == 0 || ev.moment[i] == 0);
              zero_sign += k->alpha_dot == 0 || k->beta_dot == 0;
            }
          }
  /* every configuration evaluated (none fails here), and exact zeros among the outputs */
  CHECK(compared == 5 * 4 * 2 * 2 * 2 * 40);
  CHECK(zero_sign > 0);
  /* a rigid body with another provider is not for ds_rb_sample_eval */
  ds_rigid_body rb;
  CHECK_OK(ds_rb_init(&rb, &b, &err), err);
  ds_rb_gravity g = { { 0, 0, 9.80665 } };
  CHECK_OK(ds_rb_add_provider(&rb, "gravity", ds_rb_gravity_provider, &g, &err), err);
  CHECK_OK(ds_rb_add_provider(&rb, "other", sample_other_provider, NULL, &err), err);
  CHECK(!ds_rb_sample_applies(&rb));
  for (int m = 0; m < 4; m++) ds_aero_free(models[m]);
}

/* ---------------------------------------------------------- errors */

static void test_errors(ds_integrator *it) {
  ds_error err;
  ds_body b;
  ds_body_init(&b, "bad", 0.2, 1.0);
  b.inertia[0][0] = 1, b.inertia[1][1] = 1, b.inertia[2][2] = 1, b.inertia[0][1] = b.inertia[1][0] = 1.5;
  rig r;
  CHECK(ds_rb_init(&r.rb, &b, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "positive definite") != NULL);
  /* A table model driven past its range: the integrator stops with the
  ** table's message (status DS_ERANGE), not a bare solver flag. */
  double al[3] = { 0, 5 * DEG, 10 * DEG }, CA[3] = { 1, 1, 1 }, CN[3] = { 0, 0, 0 }, Cm[3] = { 0, -0.02, -0.04 };
  ds_aero *t = NULL;
  CHECK_OK(ds_aero_table_new(3, al, CA, CN, Cm, NULL, 0, &t, &err), err);
  pitch_rig pr;
  setup_pitch(&pr, t, 0);
  double y0[13];
  pitch_initial(&pr, 8 * DEG, y0);
  y0[DS_RB_RATE + 1] = 10.0;   /* pitching up fast: amplitude ~16 deg leaves the 10 deg table */
  ds_ode_options o;
  ds_ode_options_default(&o);
  double *out = malloc(1001 * 13 * sizeof *out);
  ds_ode_result res;
  ds_error_clear(&pr.r.err);
  ds_status st = ds_integrate(it, &o, rig_rhs, NULL, &pr.r, 0, y0, 0.001, 1001, out, &pr.r.err, &res, &err);
  CHECK(st == DS_ERANGE);
  CHECK(strstr(err.message, "outside the table (0 to 10 deg)") != NULL);
  printf("table error: %s\n", err.message);
  /* Solver failure: the translator's sentences. */
  ds_cvode_check(-3, "CVode", 3.2, &err);
  CHECK(strstr(err.message, "step size underflow at t=3.2 s") != NULL);
  CHECK(err.status == DS_ESOLVER);
  ds_cvode_check(-1, "CVode", 1.0, &err);
  CHECK(strstr(err.message, "too many steps") != NULL);
  ds_cvode_check(-99, "CVodeFoo", 1.0, &err);
  CHECK(strstr(err.message, "CVodeFoo") != NULL);
  /* max_steps: a forced failure inside a real run */
  o.max_steps = 5;
  st = ds_integrate(it, &o, rig_rhs, NULL, &pr.r, 0, y0, 0.001, 1001, out, &pr.r.err, &res, &err);
  CHECK(st == DS_ESOLVER && strstr(err.message, "more than 5 steps") != NULL);
  free(out);
  ds_aero_free(t);
}

/* Taylor output and one CVodeGetDky per sample give the same samples, and
** a root ends the run at the crossing. */
static double g_root_x;
static int root_x(double t, const double *y, double *g, void *ctx) {
  g[0] = y[0] - g_root_x;
  return 0;
}

static void test_outputs_and_roots(void) {
  ds_error err;
  ds_integrator *it = NULL;
  CHECK_OK(ds_integrator_new(13, 1, &it, &err), err);
  ds_body b;
  ds_body_init(&b, "b", 0.1, 1.0);
  b.inertia[0][0] = 1, b.inertia[1][1] = 2, b.inertia[2][2] = 2.5;
  rig r;
  CHECK_OK(ds_rb_init(&r.rb, &b, &err), err);
  ds_rb_gravity g = { { 0, 0, 9.80665 } };
  CHECK_OK(ds_rb_add_provider(&r.rb, "gravity", ds_rb_gravity_provider, &g, &err), err);
  double y0[13], pos[3] = { 0, 0, 0 }, vel[3] = { 10, 0, 0 }, w0[3] = { 1, 2, 3 };
  ds_rb_state_init(y0, pos, vel, 0, 0, 0, w0);
  ds_ode_options o;
  ds_ode_options_default(&o);
  size_t ns = 2001;
  double *a = malloc(ns * 13 * sizeof *a), *bb = malloc(ns * 13 * sizeof *bb);
  ds_ode_result res;
  g_root_x = 1e9;
  double *c = malloc(ns * 13 * sizeof *c);
  o.output = DS_OUTPUT_TAYLOR;
  CHECK_OK(ds_integrate(it, &o, rig_rhs, root_x, &r, 0, y0, 0.001, ns, c, &r.err, &res, &err), err);
  o.output = DS_OUTPUT_DKY;
  CHECK_OK(ds_integrate(it, &o, rig_rhs, root_x, &r, 0, y0, 0.001, ns, bb, &r.err, &res, &err), err);
  o.output = DS_OUTPUT_HERMITE;
  CHECK_OK(ds_integrate(it, &o, rig_rhs, root_x, &r, 0, y0, 0.001, ns, a, &r.err, &res, &err), err);
  /* Taylor evaluates CVODES's own interpolant: equal to CVodeGetDky to
  ** round-off. The quintic Hermite is a different interpolant through the
  ** same step ends: it agrees to the solver's accuracy (rtol 1e-8 on states
  ** of order 1-20), far below the integration error itself. */
  double worst = 0, worst_h = 0;
  for (size_t i = 0; i < ns * 13; i++) {
    worst = fmax(worst, fabs(c[i] - bb[i]));
    worst_h = fmax(worst_h, fabs(a[i] - bb[i]) / (1 + fabs(bb[i])));
  }
  printf("output paths: |Taylor - Dky| %.2g, |Hermite - Dky| / (1 + |y|) %.2g\n", worst, worst_h);
  CHECK(worst < 1e-12);
  CHECK(worst_h < 1e-8);
  free(c);
  /* gravity: z = g t² / 2 */
  CHECK_NEAR(a[(ns - 1) * 13 + 2], 0.5 * 9.80665 * 4, 1e-6, 0); /* global error of rtol 1e-8 over 2 s of tumbling */
  /* BDF reaches the same answer to the tolerance */
  o.method = DS_ODE_BDF;
  o.output = DS_OUTPUT_TAYLOR;
  CHECK_OK(ds_integrate(it, &o, rig_rhs, root_x, &r, 0, y0, 0.001, ns, bb, &r.err, &res, &err), err);
  CHECK_NEAR(bb[(ns - 1) * 13 + 2], a[(ns - 1) * 13 + 2], 1e-6, 0);
  /* root: x crosses 7 m at t = 0.7 s */
  o.method = DS_ODE_ADAMS;
  g_root_x = 7;
  CHECK_OK(ds_integrate(it, &o, rig_rhs, root_x, &r, 0, y0, 0.001, ns, a, &r.err, &res, &err), err);
  CHECK(res.root == 0);
  CHECK_NEAR(res.t_end, 0.7, 1e-8, 0);
  CHECK(res.nsamples == 701);
  free(a);
  free(bb);
  ds_integrator_free(it);
}

int main(void) {
  ds_error err;
  ds_integrator *it = NULL;
  CHECK_OK(ds_integrator_new(13, 0, &it, &err), err);
  test_atan2();
  test_sincos_turn();
  test_quaternion();
  /* the external and conservation checks hold for both non-stiff methods */
  test_nesc_brick(it, DS_ODE_ADAMS);
  test_nesc_brick(it, DS_ODE_DOP853);
  test_conservation(it, DS_ODE_ADAMS);
  test_conservation(it, DS_ODE_DOP853);
  test_pitch_oscillation(it);
  test_limit_cycle(it);
  test_implicit_alpha_dot();
  test_sample_eval();
  test_errors(it);
  test_outputs_and_roots();
  ds_integrator_free(it);
  return unit_done();
}
