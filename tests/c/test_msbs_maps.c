/*
** test_msbs_maps.c — the MSBS coils and field maps against independent
** results: the Biot–Savart field of a loop against the closed form on the
** axis and the elliptic-integral form off it, a Helmholtz pair on its axis,
** a square loop at its centre, the divergence and curl of every circuit's
** Biot–Savart field (which catch a path that does not close); the
** interpolated maps against direct Biot–Savart inside the surveyed cube,
** their gradients against finite differences of their own field, their
** divergence and curl, and the survey error's linearity.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "coils.h"
#include "field_map.h"
#include "rng.h"
#include "unit.h"

/* Complete elliptic integrals K(k), E(k) by the arithmetic–geometric mean
** (Abramowitz & Stegun 17.6), to machine precision. */
static void ellipke(double k, double *K, double *E) {
  double a = 1, b = sqrt(1 - k * k), c = k, sum = 0.5 * c * c, pw = 0.5;
  for (int n = 0; n < 40 && fabs(c) > 1e-17; n++) {
    double an = 0.5 * (a + b);
    c = 0.5 * (a - b);
    b = sqrt(a * b);
    a = an;
    pw *= 2;
    sum += pw * c * c;
  }
  *K = M_PI / (2 * a);
  *E = *K * (1 - sum);
}

/* The field of a loop of radius R in the plane z = 0 (axis z), 1 A-turn,
** at cylindrical (rho, z): Smythe's closed form in K and E. */
static void loop_elliptic(double R, double rho, double z, double *Brho, double *Bz) {
  double q = (R + rho) * (R + rho) + z * z, k = sqrt(4 * R * rho / q), K, E;
  ellipke(k, &K, &E);
  double d = (R - rho) * (R - rho) + z * z, c = DS_MU0 / (2 * M_PI * sqrt(q));
  *Bz = c * (K + (R * R - rho * rho - z * z) / d * E);
  *Brho = rho > 0 ? c * z / rho * (-K + (R * R + rho * rho + z * z) / d * E) : 0;
}

static double rel(const double a[3], const double b[3]) {
  double d = 0, n = 0;
  for (int i = 0; i < 3; i++) d += (a[i] - b[i]) * (a[i] - b[i]), n += b[i] * b[i];
  return sqrt(d / n);
}

static void test_loop(void) {
  ds_circuit c;
  memset(&c, 0, sizeof c);
  ds_error err;
  const double centre[3] = { 0, 0, 0 }, axis[3] = { 0, 0, 1 }, R = 0.1;
  CHECK_OK(ds_circuit_add_loop(&c, centre, axis, R, 1, &err), err);
  double worst = 0;
  for (double z = -0.3; z <= 0.3001; z += 0.05) {
    double p[3] = { 0, 0, z }, B[3];
    ds_circuit_field(&c, p, B);
    double want = DS_MU0 * R * R / (2 * pow(R * R + z * z, 1.5));
    worst = fmax(worst, fabs(B[2] - want) / want);
    CHECK(fabs(B[0]) < 1e-12 * want && fabs(B[1]) < 1e-12 * want);
  }
  printf("loop on axis: worst relative error %.2e\n", worst);
  CHECK(worst < 1e-9);
  /* off the axis, where the quadrature does the work: the elliptic form */
  worst = 0;
  const double pts[][2] = { { 0.02, 0.0 }, { 0.05, 0.03 }, { 0.06, -0.04 }, { 0.03, 0.1 }, { 0.15, 0.05 }, { 0.2, 0.0 } };
  for (size_t i = 0; i < sizeof pts / sizeof pts[0]; i++) {
    double rho = pts[i][0], z = pts[i][1], Br, Bz, B[3];
    /* along a direction 30° round from x, so both x and y components are tested */
    double p[3] = { rho * cos(M_PI / 6), rho * sin(M_PI / 6), z };
    ds_circuit_field(&c, p, B);
    loop_elliptic(R, rho, z, &Br, &Bz);
    double want[3] = { Br * cos(M_PI / 6), Br * sin(M_PI / 6), Bz };
    worst = fmax(worst, rel(B, want));
  }
  printf("loop off axis vs elliptic integrals: worst relative error %.2e\n", worst);
  CHECK(worst < 1e-9);
}

static void test_helmholtz_and_square(void) {
  ds_msbs_coils g;
  ds_msbs_coils_default(&g);
  ds_circuit c[DS_MSBS_NCIRCUITS];
  ds_msbs_circuits(&g, c);
  double R = g.hcs_radius, a = g.hcs_separation / 2, N = g.hcs_turns, worst = 0;
  for (double x = -0.2; x <= 0.2001; x += 0.025) {
    double p[3] = { x, 0, 0 }, B[3];
    ds_circuit_field(&c[0], p, B);
    double want = DS_MU0 * N * R * R / 2 * (pow(R * R + (x - a) * (x - a), -1.5) + pow(R * R + (x + a) * (x + a), -1.5));
    worst = fmax(worst, fabs(B[0] - want) / want);
  }
  printf("Helmholtz pair on axis: worst relative error %.2e\n", worst);
  CHECK(worst < 1e-9);
  const double o[3] = { 0, 0, 0 };
  double B[3];
  ds_circuit_field(&c[0], o, B);
  CHECK_NEAR(B[0], pow(0.8, 1.5) * DS_MU0 * N / R, 1e-12, 0);
  /* a square loop of side s: B = 2√2 μ0 I / (π s) at its centre */
  ds_circuit sq;
  memset(&sq, 0, sizeof sq);
  ds_error err;
  double s = 0.2, h = s / 2, v[5][3] = { { -h, -h, 0 }, { h, -h, 0 }, { h, h, 0 }, { -h, h, 0 }, { -h, -h, 0 } };
  for (int k = 0; k < 4; k++) CHECK_OK(ds_circuit_add_segment(&sq, v[k], v[k + 1], 1, &err), err);
  ds_circuit_field(&sq, o, B);
  CHECK_NEAR(B[2], 2 * M_SQRT2 * DS_MU0 / (M_PI * s), 1e-13, 0);
}

/* Gradient by central differences: truncation h²/6 × B''' (relative
** (h/L)² for a field varying on the length L ~ 0.03 m: 1e-7 at h = 10 µm)
** and rounding ε|B|/h ~ 3e-14 T/m. */
static void fd_gradient(const ds_circuit *c, const double p[3], double h, double G[3][3]) {
  for (int j = 0; j < 3; j++) {
    double a[3] = { p[0], p[1], p[2] }, b[3] = { p[0], p[1], p[2] }, Ba[3], Bb[3];
    a[j] += h, b[j] -= h;
    ds_circuit_field(c, a, Ba);
    ds_circuit_field(c, b, Bb);
    for (int i = 0; i < 3; i++) G[i][j] = (Ba[i] - Bb[i]) / (2 * h);
  }
}

static double gnorm(const double G[3][3]) {
  double n = 0;
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) n += G[i][j] * G[i][j];
  return sqrt(n);
}

static void test_biot_savart_div_curl(void) {
  ds_msbs_coils g;
  ds_msbs_coils_default(&g);
  ds_circuit c[DS_MSBS_NCIRCUITS];
  ds_msbs_circuits(&g, c);
  const double pts[][3] = { { 0.01, 0.005, -0.007 }, { -0.012, 0.01, 0.008 }, { 0.004, -0.013, 0.011 } };
  double worst = 0;
  for (int k = 0; k < DS_MSBS_NCIRCUITS; k++)
    for (int i = 0; i < 3; i++) {
      double G[3][3];
      fd_gradient(&c[k], pts[i], 1e-5, G);
      double n = gnorm(G), div = G[0][0] + G[1][1] + G[2][2];
      double curl = sqrt(pow(G[2][1] - G[1][2], 2) + pow(G[0][2] - G[2][0], 2) + pow(G[1][0] - G[0][1], 2));
      worst = fmax(worst, fmax(fabs(div), curl) / n);
    }
  printf("Biot–Savart fields: worst |div|, |curl| / |grad B| = %.2e (central differences, h = 10 µm)\n", worst);
  CHECK(worst < 1e-5);
  /* an open path (a saddle without its back arc) is not curl-free: the check can fail */
  ds_circuit open;
  memset(&open, 0, sizeof open);
  ds_error err;
  CHECK_OK(ds_circuit_add_saddle(&open, 0.115, 0.24, 0, 2.0, 1, &err), err);
  open.npaths = 3;
  double G[3][3];
  fd_gradient(&open, pts[0], 1e-4, G);
  double curl = sqrt(pow(G[2][1] - G[1][2], 2) + pow(G[0][2] - G[2][0], 2) + pow(G[1][0] - G[0][1], 2));
  CHECK(curl / gnorm(G) > 1e-3);
}

static void test_maps(void) {
  ds_msbs_coils g;
  ds_msbs_coils_default(&g);
  ds_circuit c[DS_MSBS_NCIRCUITS];
  ds_msbs_circuits(&g, c);
  ds_field_map_spec spec = { 0.015, 7, 8 };
  ds_field_map *m = NULL;
  ds_error err;
  CHECK_OK(ds_field_map_build(c, DS_MSBS_NCIRCUITS, &spec, &m, &err), err);
  if (!m) return;
  size_t nc = ds_field_map_ncoeffs(m);
  const double *co = ds_field_map_true_coeffs(m);
  ds_rng r;
  ds_rng_init(&r, 7, 0, 1);
  double worst_b = 0, worst_b_core = 0, worst_g = 0, worst_g_core = 0, worst_div = 0, worst_cons = 0;
  for (int k = 0; k < DS_MSBS_NCIRCUITS; k++) {
    /* the circuit's scale: its largest field and gradient in the cube */
    double bmax = 0, gmax = 0;
    for (int i = 0; i < 8; i++) {
      double p[3] = { (i & 1 ? 1 : -1) * 0.015, (i & 2 ? 1 : -1) * 0.015, (i & 4 ? 1 : -1) * 0.015 }, B[3], G[3][3];
      ds_circuit_field(&c[k], p, B);
      fd_gradient(&c[k], p, 1e-5, G);
      bmax = fmax(bmax, sqrt(B[0] * B[0] + B[1] * B[1] + B[2] * B[2]));
      gmax = fmax(gmax, gnorm(G));
    }
    for (int n = 0; n < 100; n++) {
      double p[3], B[3], G[3][3];
      double span = n < 50 ? 0.015 : 0.003;   /* the whole cube, then where the core flies */
      for (int i = 0; i < 3; i++) p[i] = span * (2 * ds_rng_uniform(&r) - 1);
      ds_bfield v;
      ds_field_map_eval(m, co + k * nc, p, &v);
      ds_circuit_field(&c[k], p, B);
      fd_gradient(&c[k], p, 1e-5, G);
      double e = 0, eg = 0;
      for (int i = 0; i < 3; i++) {
        e = fmax(e, fabs(v.B[i] - B[i]));
        for (int j = 0; j < 3; j++) eg = fmax(eg, fabs(v.G[i][j] - G[i][j]));
      }
      if (n < 50)
        worst_b = fmax(worst_b, e / bmax), worst_g = fmax(worst_g, eg / gmax);
      else
        worst_b_core = fmax(worst_b_core, e / bmax), worst_g_core = fmax(worst_g_core, eg / gmax);
      /* div and curl of the interpolant, and its gradient against central
      ** differences of its own field (a polynomial: h² × third derivative) */
      double div = v.G[0][0] + v.G[1][1] + v.G[2][2];
      double curl = fabs(v.G[0][1] - v.G[1][0]) + fabs(v.G[0][2] - v.G[2][0]) + fabs(v.G[1][2] - v.G[2][1]);
      worst_div = fmax(worst_div, (fabs(div) + curl) / gmax);
      for (int j = 0; j < 3; j++) {
        double a[3] = { p[0], p[1], p[2] }, b[3] = { p[0], p[1], p[2] };
        ds_bfield va, vb;
        a[j] += 1e-6, b[j] -= 1e-6;
        ds_field_map_eval(m, co + k * nc, a, &va);
        ds_field_map_eval(m, co + k * nc, b, &vb);
        for (int i = 0; i < 3; i++) worst_cons = fmax(worst_cons, fabs((va.B[i] - vb.B[i]) / 2e-6 - v.G[i][j]) / gmax);
      }
    }
  }
  printf("maps (degree 8, 7³ stations, ±15 mm): field error %.2e of the largest field (whole cube), %.2e (±3 mm); "
         "gradient error %.2e of the largest gradient (%.2e within ±3 mm; Biot–Savart by central differences); "
         "|div| + |curl| %.2e; gradient vs differences of the map's field %.2e\n",
         worst_b, worst_b_core, worst_g, worst_g_core, worst_div, worst_cons);
  /* the bounds docs/msbs.md states */
  CHECK(worst_b < 1e-6);
  CHECK(worst_b_core < 1e-7);
  CHECK(worst_g < 2e-4);
  CHECK(worst_g_core < 5e-6);   /* the differenced reference itself is good to ~1e-6 (its div and curl above) */
  CHECK(worst_div < 1e-12);
  CHECK(worst_cons < 1e-8);

  /* the survey error: none gives the true maps; a common probe gain g on
  ** every axis is a field (1 + g) B, which the fit represents exactly */
  double *meas = malloc(DS_MSBS_NCIRCUITS * nc * sizeof *meas);
  const double zero[3] = { 0, 0, 0 }, g3[3] = { 0.01, 0.01, 0.01 };
  CHECK_OK(ds_field_map_survey(m, 0, zero, &r, meas, &err), err);
  CHECK(memcmp(meas, co, DS_MSBS_NCIRCUITS * nc * sizeof *meas) == 0);
  CHECK_OK(ds_field_map_survey(m, 0, g3, &r, meas, &err), err);
  double worst_gain = 0, cmax = 0;
  for (size_t i = 0; i < DS_MSBS_NCIRCUITS * nc; i++) cmax = fmax(cmax, fabs(co[i]));
  for (size_t i = 0; i < DS_MSBS_NCIRCUITS * nc; i++) worst_gain = fmax(worst_gain, fabs(meas[i] - 1.01 * co[i]) / cmax);
  CHECK(worst_gain < 1e-10);
  /* reading noise moves the maps, by about σ at the centre */
  CHECK_OK(ds_field_map_survey(m, 1e-6, zero, &r, meas, &err), err);
  ds_bfield a, b;
  ds_field_map_eval(m, co, zero, &a);
  ds_field_map_eval(m, meas, zero, &b);
  double d = fabs(a.B[0] - b.B[0]);
  CHECK(d > 1e-9 && d < 1e-6);
  free(meas);

  /* shared maps: retained twice, released three times, freed once (ASan) */
  ds_field_map_retain(m);
  ds_field_map_retain(m);
  ds_field_map_release(m);
  ds_field_map_release(m);
  ds_field_map_release(m);

  /* a survey that cannot determine the potential, a station on a coil */
  ds_field_map_spec bad = { 0.015, 3, 8 };
  CHECK(ds_field_map_build(c, DS_MSBS_NCIRCUITS, &bad, &m, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "more stations") != NULL);
  ds_circuit through = c[0];
  const double centre[3] = { 0.01, 0, 0 }, ax[3] = { 0, 0, 1 };
  through.npaths = 0;
  CHECK_OK(ds_circuit_add_loop(&through, centre, ax, 0.01, 1, &err), err);   /* a loop inside the cube */
  CHECK(ds_field_map_build(&through, 1, &spec, &m, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "within 20 mm") != NULL);
}

/* The survey's batch evaluation gives the one-point functions' numbers to
** the bit (the map build relies on it to be unchanged by the batch), for
** every default circuit (arcs and segments) and points inside and outside
** the cube, near and far. */
static void test_field_many(void) {
  ds_msbs_coils g;
  ds_msbs_coils_default(&g);
  ds_circuit c[DS_MSBS_NCIRCUITS];
  ds_msbs_circuits(&g, c);
  enum { NP = 64 };
  double pts[NP][3], B[NP][3], clear[NP];
  ds_rng r;
  ds_rng_init(&r, 11, 0, 1);
  for (int j = 0; j < NP; j++)
    for (int i = 0; i < 3; i++) pts[j][i] = (j < NP / 2 ? 0.015 : 0.2) * (2 * ds_rng_uniform(&r) - 1);
  int same = 1;
  ds_error err;
  for (int k = 0; k < DS_MSBS_NCIRCUITS; k++) {
    CHECK_OK(ds_circuit_field_many(&c[k], NP, (const double(*)[3])pts, B, clear, &err), err);
    for (int j = 0; j < NP; j++) {
      double one[3];
      ds_circuit_field(&c[k], pts[j], one);
      double d = ds_circuit_clearance(&c[k], pts[j]);
      if (memcmp(one, B[j], sizeof one) != 0 || memcmp(&d, &clear[j], sizeof d) != 0) same = 0;
    }
  }
  CHECK(same);
}

static void test_geometry_check(void) {
  ds_msbs_coils g;
  ds_msbs_coils_default(&g);
  ds_error err;
  CHECK_OK(ds_msbs_coils_check(&g, &err), err);
  g.scs_radius = 0.08;   /* inside the hexagon */
  CHECK(ds_msbs_coils_check(&g, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "inside the hexagonal test section") != NULL);
}

int main(void) {
  test_loop();
  test_helmholtz_and_square();
  test_biot_savart_div_curl();
  test_field_many();
  test_maps();
  test_geometry_check();
  return unit_done();
}
