/*
** test_msbs.c — the magnetic suspension facility against what its physics
** predicts independently of the simulation:
**   static levitation: the holding currents' force from direct Biot–Savart
**     (not the maps) balances the weight, and the model stays put;
**   a set-point step settles as the linearised loop (mass, magnetic
**     stiffness, amplifier lag, the discrete PID) predicts;
**   the compass needle: wind-off yaw frequency √(k_m/Izz), k_m = V M Bx, and
**     wind-on √((k_m + k_aero)/Izz), k_aero = q̄ S d Cnβ;
**   with the controller off and the fields frozen, energy is conserved to
**     the RK4 error, which falls at least 8-fold when the step is halved;
**   bad input: a model too heavy for the amplifiers, a tone where white
**     noise is read, an unknown noise source;
**   the maps shared by clones and, through the process's cache, by specs
**     of one geometry.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "magnet.h"
#include "msbs.h"
#include "quaternion.h"
#include "unit.h"

static void capsule(ds_body *b) {
  ds_body_init(b, "capsule", 0.0508, 0.1);   /* 2-inch, 100 g with its core */
  b->inertia[0][0] = 2.5e-5;
  b->inertia[1][1] = 2.0e-5;
  b->inertia[2][2] = 2.0e-5;
  b->cg_m[0] = -0.015;
}

static ds_msbs *quiet(void) {
  ds_msbs *f = ds_msbs_new();
  ds_error err;
  f->base.noise.count = 0;
  f->wind = 0;
  f->release_yaw = 0;
  CHECK_OK(ds_msbs_prepare(f, &err), err);
  return f;
}

static ds_dataset *run(ds_msbs *f, const ds_body *b, const ds_aero *a) {
  ds_run_request rq = { b, a, 1, 0 };
  ds_dataset *ds = NULL;
  ds_error err;
  ds_status st = ds_facility_run(&f->base, &rq, &ds, &err);
  CHECK_OK(st, err);
  if (st != DS_OK) {
    printf("run failed: %s\n", err.message);
    exit(1);
  }
  return ds;
}

static const double *ch(const ds_dataset *ds, const char *name) {
  const double *v = ds_dataset_values(ds, name, NULL);
  if (!v) {
    printf("missing channel %s\n", name);
    exit(1);
  }
  return v;
}

static void test_levitation(void) {
  ds_body b;
  capsule(&b);
  ds_msbs *f = quiet();
  f->duration = 1;
  ds_dataset *ds = run(f, &b, NULL);
  /* the recorded (noise-free) currents through direct Biot–Savart */
  ds_circuit c[DS_MSBS_NCIRCUITS];
  ds_msbs_circuits(&f->coils, c);
  double I[DS_MSBS_NCIRCUITS], G[3][3] = { { 0 } };
  for (int k = 0; k < DS_MSBS_NCIRCUITS; k++) {
    char name[32];
    snprintf(name, sizeof name, "I_%s", ds_msbs_circuit_names[k]);
    I[k] = ch(ds, name)[0];
  }
  const double h = 1e-5;
  for (int j = 0; j < 3; j++) {
    double a[3] = { 0, 0, 0 }, bb[3] = { 0, 0, 0 };
    a[j] = h, bb[j] = -h;
    for (int k = 0; k < DS_MSBS_NCIRCUITS; k++) {
      double Ba[3], Bb[3];
      ds_circuit_field(&c[k], a, Ba);
      ds_circuit_field(&c[k], bb, Bb);
      for (int i = 0; i < 3; i++) G[i][j] += I[k] * (Ba[i] - Bb[i]) / (2 * h);
    }
  }
  double m = f->core_volume * f->core_magnetization, W = b.mass_kg * 9.80665;
  /* F = V (M·∇)B with M along x: F_i = m ∂B_i/∂x */
  printf("levitation: currents lift %.3f A, hcs %.3f A; Biot–Savart force (%.3e, %.3e, %.6e) N, weight %.6e N\n",
         I[6], I[0], m * G[0][0], m * G[1][0], m * G[2][0], W);
  /* the maps' error at the centre (~1e-6 of the gradient) and the differences' (~1e-6) */
  CHECK_NEAR(m * G[2][0], -W, 1e-5, 0);
  CHECK(fabs(m * G[0][0]) < 1e-5 * W && fabs(m * G[1][0]) < 1e-5 * W);
  double worst = 0;
  const double *x = ch(ds, "x"), *y = ch(ds, "y"), *z = ch(ds, "z"), *psi = ch(ds, "psi"), *il = ch(ds, "I_slcs_lift");
  for (size_t k = 0; k < ds->nsamples; k++) {
    worst = fmax(worst, fmax(fabs(x[k]), fmax(fabs(y[k]), fabs(z[k]))));
    CHECK(fabs(psi[k]) < 1e-12);
    CHECK_NEAR(il[k], I[6], 1e-12, 0);
  }
  printf("levitation: largest excursion over 1 s %.2e m\n", worst);
  CHECK(worst < 1e-12);
  double km;
  CHECK(ds_dataset_get_number(ds, "truth.k_m", &km));
  CHECK_NEAR(km, m * f->bx, 1e-6, 0);
  ds_dataset_free(ds);
  ds_facility_destroy(&f->base);
}

/* The linearised z loop: m z̈ = L + k z, L̇ = (F_d − L)/τ, F_d from the
** documented discrete PID at each tick (controller.h), integrated with 200
** RK4 steps per tick. Returns z at each tick. */
static void linear_loop(const ds_msbs *f, double mass, double k_stiff, double step, double t_step, size_t n, double *zout) {
  double T = 1 / f->sample_rate, w = 2 * M_PI * f->control_frequency, tau = 1 / (2 * M_PI * f->amplifier_bandwidth);
  double kp = mass * w * w, kd = mass * 2 * f->control_damping * w, ki = kp / f->control_integral_time;
  double alpha = exp(-2 * M_PI * f->control_derivative_cutoff * T);
  double z = 0, v = 0, L = 0, d = 0, s = 0, eprev = 0;
  for (size_t k = 0; k < n; k++) {
    double t = k * T;
    zout[k] = z;
    double ref = t >= t_step ? step : 0, e = z - ref;
    d = alpha * d + (1 - alpha) * (k ? (e - eprev) / T : 0);
    s += T * e;
    eprev = e;
    double Fd = -(kp * e + kd * d + ki * s);
    const int nsub = 200;
    double hh = T / nsub;
    for (int j = 0; j < nsub; j++) {
      double y0[3] = { z, v, L }, kk[4][3], yy[3];
      for (int st = 0; st < 4; st++) {
        const double c = st == 0 ? 0 : st == 3 ? 1 : 0.5;
        for (int i = 0; i < 3; i++) yy[i] = y0[i] + (st ? c * hh * kk[st - 1][i] : 0);
        kk[st][0] = yy[1];
        kk[st][1] = (yy[2] + k_stiff * yy[0]) / mass;
        kk[st][2] = (Fd - yy[2]) / tau;
      }
      z += hh / 6 * (kk[0][0] + 2 * kk[1][0] + 2 * kk[2][0] + kk[3][0]);
      v += hh / 6 * (kk[0][1] + 2 * kk[1][1] + 2 * kk[2][1] + kk[3][1]);
      L += hh / 6 * (kk[0][2] + 2 * kk[1][2] + 2 * kk[2][2] + kk[3][2]);
    }
  }
}

static void test_step(void) {
  ds_body b;
  capsule(&b);
  ds_msbs *f = quiet();
  f->duration = 1.5;
  f->step_axis = 3;
  f->step_size = 0.5e-3;
  f->step_time = 0.2;
  f->substeps = 8;
  ds_dataset *ds = run(f, &b, NULL);
  /* the magnetic stiffness ∂Fz/∂z at the holding currents, from the maps */
  const ds_field_map *map = ds_msbs_map(f);
  size_t nc = ds_field_map_ncoeffs(map);
  double I[DS_MSBS_NCIRCUITS], *pot = malloc(nc * sizeof *pot);
  for (int k = 0; k < DS_MSBS_NCIRCUITS; k++) {
    char name[32];
    snprintf(name, sizeof name, "I_%s", ds_msbs_circuit_names[k]);
    I[k] = ch(ds, name)[0];
  }
  ds_field_map_combine(map, ds_field_map_true_coeffs(map), I, pot);
  double m = f->core_volume * f->core_magnetization, dz = 1e-4, mv[3] = { m, 0, 0 }, Fa[3], Fb[3], Tq[3];
  double pa[3] = { 0, 0, dz }, pb[3] = { 0, 0, -dz };
  ds_bfield va, vb;
  ds_field_map_eval(map, pot, pa, &va);
  ds_field_map_eval(map, pot, pb, &vb);
  ds_core_loads(&va, mv, Fa, Tq);
  ds_core_loads(&vb, mv, Fb, Tq);
  double kz = (Fa[2] - Fb[2]) / (2 * dz), F0[3], po[3] = { 0, 0, 0 };
  ds_bfield vo;
  ds_field_map_eval(map, pot, po, &vo);
  ds_core_loads(&vo, mv, F0, Tq);
  /* the field's curvature: the holding force varies as F0 (1 + a z²) */
  double a2 = (Fa[2] + Fb[2] - 2 * F0[2]) / (2 * dz * dz * F0[2]);
  size_t n = ds->nsamples;
  double *zl = malloc(n * sizeof *zl);
  linear_loop(f, b.mass_kg, kz, f->step_size, f->step_time, n, zl);
  const double *z = ch(ds, "z");
  double worst = 0, peak = 0;
  for (size_t k = 0; k < n; k++) worst = fmax(worst, fabs(z[k] - zl[k])), peak = fmax(peak, z[k]);
  /* What the linearisation leaves out: the curvature term F0 a z² of the
  ** holding force, against the loop's stiffness m ω² — a displacement of
  ** order |F0 a| z_peak² / (m ω²). The x and y couplings vanish at the
  ** centre by the coils' symmetry. */
  double kloop = b.mass_kg * pow(2 * M_PI * f->control_frequency, 2);
  double bound = fabs(F0[2] * a2) * peak * peak / kloop;
  printf("step %.2f mm in z: magnetic stiffness %.2e N/m (controller %.1f N/m); overshoot %.1f %%; "
         "largest difference from the linearised loop %.2e of the step, the curvature term's size %.2e; final %.6f mm\n",
         f->step_size * 1e3, kz, kloop, 100 * (peak / f->step_size - 1), worst / f->step_size, bound / f->step_size,
         z[n - 1] * 1e3);
  CHECK(worst < 2 * bound + 1e-6 * f->step_size);
  CHECK(bound < 2e-3 * f->step_size);   /* and the check is sharp: 1e-3 of the step */
  CHECK_NEAR(z[n - 1], f->step_size, 1e-3, 0);
  free(zl);
  free(pot);
  ds_dataset_free(ds);
  ds_facility_destroy(&f->base);
}

/* Mean frequency from the upward zero crossings of x (linear
** interpolation between samples), first to last. */
static double crossing_frequency(const double *t, const double *x, size_t n, double *decay) {
  double first = -1, last = -1;
  int count = 0;
  for (size_t k = 1; k < n; k++)
    if (x[k - 1] < 0 && x[k] >= 0) {
      double tc = t[k - 1] + (t[k] - t[k - 1]) * (-x[k - 1]) / (x[k] - x[k - 1]);
      if (first < 0) first = tc;
      last = tc;
      count++;
    }
  if (decay) *decay = 0;
  return count > 1 ? (count - 1) / (last - first) : 0;
}

static void test_compass_needle(void) {
  ds_body b;
  capsule(&b);
  ds_msbs *f = quiet();
  const double psi0 = 1 * M_PI / 180;
  f->release_yaw = psi0;
  f->duration = 5;
  ds_dataset *ds = run(f, &b, NULL);
  double km;
  CHECK(ds_dataset_get_number(ds, "truth.k_m", &km));
  const double Izz = b.inertia[2][2];
  /* the pendulum's amplitude correction: ω = ω0 (1 − ψ0²/16) */
  double want = sqrt(km / Izz) / (2 * M_PI) * (1 - psi0 * psi0 / 16);
  double got = crossing_frequency(ch(ds, "t"), ch(ds, "psi"), ds->nsamples, NULL);
  printf("compass needle, wind off: %.6f Hz, √(k_m/Izz) = %.6f Hz (k_m = V M Bx = %.5f N m/rad)\n", got, want, km);
  /* zero crossings of a noise-free sinusoid sampled 190 times a period:
  ** interpolation error (ωT)²/8 per crossing ≈ 1e-4 of the sample interval,
  ** ~1e-8 in frequency over 27 cycles; what remains is the ψ0⁴ term (1e-9)
  ** and the coupling to the position loops (the lift varies with cos ψ) */
  CHECK_NEAR(got, want, 1e-5, 0);
  ds_dataset_free(ds);

  /* wind on: k_aero = q̄ S d Cnβ, Cnβ > 0 restoring (β = −ψ for a model
  ** yawed nose-right in the stream: N = q̄ S d Cnβ β = −k_aero ψ) */
  ds_aero *a = ds_aero_linear_new();
  ds_error err;
  const double Cnb = 0.3;
  CHECK_OK(ds_aero_set(a, "Cnb", Cnb, &err), err);
  f->wind = 1;
  f->velocity = 30;
  ds = run(f, &b, a);
  double rho, q;
  CHECK(ds_dataset_get_number(ds, "density", &rho));
  q = 0.5 * rho * f->velocity * f->velocity;
  double ka = q * b.area_m2 * b.diameter_m * Cnb;
  /* the amplitude correction applies to the magnetic (sin ψ) part alone */
  double w2 = (km * (1 - psi0 * psi0 / 8) + ka) / Izz;
  want = sqrt(w2) / (2 * M_PI);
  got = crossing_frequency(ch(ds, "t"), ch(ds, "psi"), ds->nsamples, NULL);
  printf("compass needle, wind on (q̄ = %.1f Pa): %.6f Hz, √((k_m + k_aero)/Izz) = %.6f Hz (k_aero = %.5f N m/rad; "
         "magnetic alone %.6f Hz)\n",
         q, got, want, ka, sqrt(km / Izz) / (2 * M_PI));
  CHECK_NEAR(got, want, 1e-5, 0);
  /* and it is not the wind-off frequency: the check can tell k_aero */
  CHECK(fabs(got - sqrt(km / Izz) / (2 * M_PI)) > 100 * 1e-5 * want);
  ds_aero_free(a);
  ds_dataset_free(ds);
  ds_facility_destroy(&f->base);
}

/* Energy of the core in the frozen field: ½ m v² + ½ ωᵀIω − m g z − m·B. */
static double energy_drift(ds_msbs *f, const ds_body *b, double *swing) {
  ds_dataset *ds = run(f, b, NULL);
  const ds_field_map *map = ds_msbs_map(f);
  size_t nc = ds_field_map_ncoeffs(map);
  double I[DS_MSBS_NCIRCUITS], *pot = malloc(nc * sizeof *pot);
  for (int k = 0; k < DS_MSBS_NCIRCUITS; k++) {
    char name[32];
    snprintf(name, sizeof name, "I_%s", ds_msbs_circuit_names[k]);
    I[k] = ch(ds, name)[0];
  }
  ds_field_map_combine(map, ds_field_map_true_coeffs(map), I, pot);
  const char *names[] = { "x", "y", "z", "u", "v", "w", "p", "q", "r", "phi", "theta", "psi" };
  const double *c[12];
  for (int i = 0; i < 12; i++) c[i] = ch(ds, names[i]);
  double m = f->core_volume * f->core_magnetization, E0 = 0, worst = 0, kmax = 0;
  for (size_t k = 0; k < ds->nsamples; k++) {
    double pos[3] = { c[0][k], c[1][k], c[2][k] }, om[3] = { c[6][k], c[7][k], c[8][k] }, q4[4], dcm[3][3];
    ds_quat_from_euler321(c[9][k], c[10][k], c[11][k], q4);
    ds_quat_to_dcm(q4, dcm);
    double mv[3] = { m * dcm[0][0], m * dcm[1][0], m * dcm[2][0] };
    ds_bfield v;
    ds_field_map_eval(map, pot, pos, &v);
    double ke = 0.5 * b->mass_kg * (c[3][k] * c[3][k] + c[4][k] * c[4][k] + c[5][k] * c[5][k]);
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) ke += 0.5 * om[i] * b->inertia[i][j] * om[j];
    double E = ke - b->mass_kg * 9.80665 * pos[2] + ds_core_energy(&v, mv);
    if (k == 0) E0 = E;
    worst = fmax(worst, fabs(E - E0));
    kmax = fmax(kmax, ke);
  }
  *swing = kmax;
  free(pot);
  ds_dataset_free(ds);
  return worst;
}

static void test_energy(void) {
  ds_body b;
  capsule(&b);
  ds_msbs *f = quiet();
  f->control = 0;
  f->release_yaw = 8 * M_PI / 180;
  f->duration = 0.5;
  double ke2, ke4;
  f->substeps = 1;
  double d1 = energy_drift(f, &b, &ke2);
  f->substeps = 2;
  double d2 = energy_drift(f, &b, &ke4);
  printf("energy, controller off, fields frozen: largest change %.2e J (1 RK4 step per tick), %.2e J (2 steps); "
         "kinetic energy swings to %.2e J; ratio %.1f\n",
         d1, d2, ke2, d1 / d2);
  /* RK4 is 4th order: the change must fall at least 2^3-fold when the step
  ** halves (it falls faster: the energy error of an oscillation partly
  ** cancels over a cycle). A force that is not the gradient of −m·B, or a
  ** torque of the wrong sign, leaves a drift that does not fall with h. */
  CHECK(d1 < 1e-6 * ke2);
  CHECK(d1 / d2 > 8);
  ds_facility_destroy(&f->base);
}

static void test_bad_input(void) {
  ds_body b;
  capsule(&b);
  ds_msbs *f = quiet();
  ds_run_request rq = { &b, NULL, 1, 0 };
  ds_dataset *ds = NULL;
  ds_error err;
  b.mass_kg = 2.0;   /* an 8-inch model on a 6-inch core */
  CHECK(ds_facility_run(&f->base, &rq, &ds, &err) == DS_ERANGE);
  CHECK(strstr(err.message, "beyond the amplifier limit of 120 A") != NULL);
  CHECK(ds == NULL);
  printf("too heavy: %s\n", err.message);
  /* a tone on the EPS */
  ds_noise_source s;
  memset(&s, 0, sizeof s);
  strcpy(s.name, "eps");
  s.kind = DS_NOISE_TONE;
  s.amplitude = 0.1;
  s.frequency_hz = 10;
  s.scale = 1;
  ds_noise_put(&f->base.noise, &s, NULL);
  CHECK(ds_facility_check(&f->base, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "'eps' is a noise.tone") != NULL);
  /* ripple above the record's Nyquist frequency */
  f->base.noise.count = 0;
  strcpy(s.name, "ripple");
  s.frequency_hz = 720;
  ds_noise_put(&f->base.noise, &s, NULL);
  CHECK(ds_facility_check(&f->base, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "Nyquist") != NULL);
  /* an unknown source */
  f->base.noise.count = 0;
  strcpy(s.name, "turbulence");
  ds_noise_put(&f->base.noise, &s, NULL);
  CHECK(ds_facility_check(&f->base, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "no noise source 'turbulence'") != NULL);
  ds_facility_destroy(&f->base);
}

/* Clones share the maps (one build), outlive the original, and a clone
** whose geometry changed builds its own for each run. */
static void test_sharing(void) {
  ds_body b;
  capsule(&b);
  ds_msbs *f = quiet();
  f->duration = 0.05;
  ds_facility *c1 = ds_facility_clone(&f->base), *c2 = ds_facility_clone(&f->base);
  CHECK(ds_msbs_map((ds_msbs *)c1) == ds_msbs_map(f));
  ds_facility_destroy(&f->base);
  ds_error err;
  CHECK_OK(ds_facility_set(c2, "coils.scs_turns", 160, 0, &err), err);
  CHECK(ds_msbs_map((ds_msbs *)c2) == NULL);
  ds_dataset *d1 = run((ds_msbs *)c1, &b, NULL), *d2 = run((ds_msbs *)c2, &b, NULL);
  CHECK(d1->nsamples == d2->nsamples);
  CHECK(ds_facility_set(c2, "coils.scs_turns", 160, 1, &err) == DS_EINVAL);   /* fixed for campaigns */
  ds_dataset_free(d1);
  ds_dataset_free(d2);
  ds_facility_destroy(c1);
  ds_facility_destroy(c2);
}

/* Specs made apart with one geometry share one build of the maps (the
** process's cache); another geometry has its own, with other numbers; once
** more geometries than the cache holds were used, the first is built again,
** to the same bits (the build is a pure function of the geometry). */
static void test_map_cache(void) {
  ds_error err;
  ds_msbs *a = ds_msbs_new(), *b = ds_msbs_new();
  CHECK_OK(ds_msbs_prepare(a, &err), err);
  CHECK_OK(ds_msbs_prepare(b, &err), err);
  CHECK(ds_msbs_map(a) != NULL && ds_msbs_map(a) == ds_msbs_map(b));
  const ds_field_map *ma = ds_msbs_map(a);
  const size_t n = DS_MSBS_NCIRCUITS * ds_field_map_ncoeffs(ma);
  double *first = malloc(n * sizeof *first);
  memcpy(first, ds_field_map_true_coeffs(ma), n * sizeof *first);
  ds_msbs *other[4];
  for (int k = 0; k < 4; k++) {
    other[k] = ds_msbs_new();
    other[k]->coils.hcs_turns = 310 + 10 * k;
    CHECK_OK(ds_msbs_prepare(other[k], &err), err);
    CHECK(ds_msbs_map(other[k]) != ma);
  }
  CHECK(memcmp(ds_field_map_true_coeffs(ds_msbs_map(other[0])), first, n * sizeof *first) != 0);
  ds_facility_destroy(&a->base);
  ds_facility_destroy(&b->base);   /* the default geometry's maps: only the freed spec held them now */
  ds_msbs *c = ds_msbs_new();
  CHECK_OK(ds_msbs_prepare(c, &err), err);
  CHECK(memcmp(ds_field_map_true_coeffs(ds_msbs_map(c)), first, n * sizeof *first) == 0);
  ds_msbs *d = ds_msbs_new();
  CHECK_OK(ds_msbs_prepare(d, &err), err);
  CHECK(ds_msbs_map(d) == ds_msbs_map(c));
  for (int k = 0; k < 4; k++) ds_facility_destroy(&other[k]->base);
  ds_facility_destroy(&c->base);
  ds_facility_destroy(&d->base);
  free(first);
}

int main(void) {
  test_levitation();
  test_step();
  test_compass_needle();
  test_energy();
  test_bad_input();
  test_sharing();
  test_map_cache();
  return unit_done();
}
