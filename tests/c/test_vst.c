/*
** test_vst.c — the Vertical Spin Tunnel facility (facilities/vst/) against
** independent facts:
**  - noise off: the record's RX RY RZ / TX TY TZ, recovered through the
**    eight cameras by either pose method, equal the 6DOF truth converted
**    independently (sid's 3-2-1 → 1-2-3 kinematics, nose = CG − C_bTᵀ r_cg):
**    1e-6 deg, 1e-6 m; V, Q and RPM are the tunnel flow's exactly;
**  - the fan tone: with a constant fan the spectrum of Q is one line at
**    blades × rpm / 60 of the set amplitude (a least-squares sinusoid at
**    that frequency leaves nothing; a frequency scan peaks there); with
**    the operator moving the fan, the tone's phase is the integral of the
**    recorded rpm;
**  - the airspeed operator: released at the trim speed with a pitch, the
**    model stays near its release height with the loop closed and sinks out
**    of the test section with it open — the run ends at the floor event with
**    its reason; a displaced release hits the wall;
**  - reproducibility: the same (seed, run) gives the same record, another
**    run another release; no release noise: the same release;
**  - the Table-1 CSV: save then load gives the same channels, units, values;
**  - bad input: clear errors.
*/
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "dataset.h"
#include "ff_kinematics.h"
#include "pose.h"
#include "unit.h"
#include "vst.h"
#include "vst_record.h"
#include "vst_table1.h"

static ds_dataset *run(const ds_vst *f, const ds_body *b, const ds_aero *a, uint64_t seed, uint64_t idx) {
  ds_run_request rq = { b, a, seed, idx };
  ds_dataset *ds = NULL;
  ds_error err;
  ds_error_clear(&err);
  ds_status st = ds_facility_run(&f->base, &rq, &ds, &err);
  CHECK_OK(st, err);
  return st == DS_OK ? ds : NULL;
}

static const double *ch(const ds_dataset *ds, const char *name) {
  const ds_channel *c = ds_dataset_find(ds, name);
  CHECK(c != NULL);
  return c ? c->values : NULL;
}

static void test_round_trip(const ds_body *b, const ds_aero *a) {
  for (int m = 0; m < 2; m++) {
    ds_vst *f = ds_vst_new();
    memset(&f->base.noise, 0, sizeof f->base.noise);
    f->pose = m;
    f->duration = 4;
    f->release_pitch = 15 * M_PI / 180;
    ds_dataset *ds = run(f, b, a, 1, 0);
    if (!ds) continue;
    const double *phi = ch(ds, "phi"), *th = ch(ds, "theta"), *ps = ch(ds, "psi");
    const double *x[3] = { ch(ds, "x"), ch(ds, "y"), ch(ds, "z") };
    const double *R[3] = { ch(ds, "RX"), ch(ds, "RY"), ch(ds, "RZ") }, *T[3] = { ch(ds, "TX"), ch(ds, "TY"), ch(ds, "TZ") };
    const double *V = ch(ds, "V"), *Q = ch(ds, "Q"), *rpm = ch(ds, "RPM"), *vt = ch(ds, "V_tunnel");
    double rho = 0, worst_a = 0, worst_x = 0, worst_q = 0;
    CHECK(ds_dataset_get_number(ds, "density", &rho));
    for (size_t k = 0; k < ds->nsamples; k++) {
      double C[3][3], ang[3];
      sid_ff_dcm321(phi[k], th[k], ps[k], C);
      sid_ff_angles123(C, &ang[0], &ang[1], &ang[2]);
      for (int i = 0; i < 3; i++) {
        double d = R[i][k] - ang[i] * 180 / M_PI;
        worst_a = fmax(worst_a, fabs(remainder(d, 360)));
        double rn = C[0][i] * b->cg_m[0] + C[1][i] * b->cg_m[1] + C[2][i] * b->cg_m[2];
        worst_x = fmax(worst_x, fabs(T[i][k] * 0.3048 - (x[i][k] - rn)));
      }
      CHECK_NEAR(V[k] * 0.3048, vt[k], 1e-12, 0);
      CHECK_NEAR(rpm[k], 12 * vt[k], 1e-14, 0);
      worst_q = fmax(worst_q, fabs(Q[k] * 47.880258980335840 / (0.5 * rho * vt[k] * vt[k]) - 1));
    }
    printf("facility round trip (%s): %.2e deg, %.2e m; Q %.1e relative\n", ds_pose_method_names[m], worst_a, worst_x,
           worst_q);
    CHECK(worst_a < 1e-6);
    CHECK(worst_x < 1e-6);
    CHECK(worst_q < 1e-12);
    /* the record's units */
    CHECK(strcmp(ds_dataset_find(ds, "RX")->unit, "deg") == 0);
    CHECK(strcmp(ds_dataset_find(ds, "TX")->unit, "ft") == 0);
    CHECK(strcmp(ds_dataset_find(ds, "Q")->unit, "psf") == 0);
    CHECK(strcmp(ds_dataset_find(ds, "T")->unit, "degF") == 0);
    CHECK(strcmp(ds_dataset_get_text(ds, "pose"), ds_pose_method_names[m]) == 0);
    /* default air: 70 degF, dew point 50 degF, 101325 Pa */
    CHECK_NEAR(ch(ds, "T")[0], 70, 0, 1e-3);
    CHECK_NEAR(ch(ds, "Tdew")[0], 50, 0, 1e-9);
    CHECK_NEAR(ch(ds, "Pa")[0] * 47.880258980335840, 101325, 1e-12, 0);
    ds_dataset_free(ds);
    ds_facility_destroy(&f->base);
  }
}

static void only_source(ds_noise_set *ns, const char *name) {
  ds_noise_set full;
  ds_vst_default_noise(&full);
  memset(ns, 0, sizeof *ns);
  ds_noise_put(ns, ds_noise_find(&full, name), NULL);
}

static void test_fan_tone(const ds_body *b, const ds_aero *a) {
  ds_vst *f = ds_vst_new();
  only_source(&f->base.noise, "fan_tone");
  f->operator_closed = 0;   /* a constant fan */
  f->duration = 8;
  f->pose = DS_POSE_PAPER;
  ds_dataset *ds = run(f, b, a, 4, 2);
  if (!ds) return;
  const double *t = ch(ds, "t"), *Q = ch(ds, "Q"), *rpm = ch(ds, "RPM");
  const size_t n = ds->nsamples;
  const double f0 = 4 * rpm[0] / 60;
  CHECK_NEAR(rpm[n - 1], rpm[0], 1e-14, 0);
  double q0 = 0;
  for (size_t k = 0; k < n; k++) q0 += Q[k] / (double)n;
  /* least squares Q = c + A cos + B sin at f0 */
  double S[3][3] = { { 0 } }, r[3] = { 0 };
  for (size_t k = 0; k < n; k++) {
    double bsis[3] = { 1, cos(2 * M_PI * f0 * t[k]), sin(2 * M_PI * f0 * t[k]) };
    for (int i = 0; i < 3; i++) {
      r[i] += bsis[i] * Q[k];
      for (int j = 0; j < 3; j++) S[i][j] += bsis[i] * bsis[j];
    }
  }
  double c[3];
  /* 3×3 solve by Cramer's rule: the system is well conditioned */
  double det = S[0][0] * (S[1][1] * S[2][2] - S[1][2] * S[2][1]) - S[0][1] * (S[1][0] * S[2][2] - S[1][2] * S[2][0]) +
               S[0][2] * (S[1][0] * S[2][1] - S[1][1] * S[2][0]);
  for (int col = 0; col < 3; col++) {
    double M[3][3];
    memcpy(M, S, sizeof M);
    for (int i = 0; i < 3; i++) M[i][col] = r[i];
    c[col] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
              M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
  }
  double amp = hypot(c[1], c[2]), res = 0;
  for (size_t k = 0; k < n; k++) {
    double e = Q[k] - c[0] - c[1] * cos(2 * M_PI * f0 * t[k]) - c[2] * sin(2 * M_PI * f0 * t[k]);
    res = fmax(res, fabs(e));
  }
  printf("fan tone: %.4f Hz, amplitude %.6f of q, residual %.1e psf\n", f0, amp / c[0], res);
  CHECK_NEAR(amp / c[0], 0.01, 1e-9, 0);
  CHECK(res < 1e-9 * q0);   /* one line: nothing else in the spectrum */
  /* a scan of the periodogram peaks at f0 (grid 0.002 Hz) */
  double best = 0, fbest = 0;
  for (double fr = 0.8 * f0; fr <= 1.2 * f0; fr += 0.002) {
    double sc = 0, ss = 0;
    for (size_t k = 0; k < n; k++) sc += (Q[k] - q0) * cos(2 * M_PI * fr * t[k]), ss += (Q[k] - q0) * sin(2 * M_PI * fr * t[k]);
    if (sc * sc + ss * ss > best) best = sc * sc + ss * ss, fbest = fr;
  }
  CHECK(fabs(fbest - f0) <= 0.002);
  ds_dataset_free(ds);
  /* A moving fan (the operator's loop closed, release noise on so he has
  ** work): Q / (½ρV²) − 1 is a sin(φ0 + ∫ 2π blades rpm/60 dt) with the
  ** RECORDED rpm, integrated here by the trapezoidal rule; a least-squares
  ** fit of cos and sin of that phase leaves nothing and gives a. */
  ds_noise_set ns;
  ds_vst_default_noise(&ns);
  ds_noise_put(&f->base.noise, ds_noise_find(&ns, "release"), NULL);
  f->operator_closed = 1;
  ds = run(f, b, a, 4, 3);
  if (!ds) return;
  const double *t2 = ch(ds, "t"), *Q2 = ch(ds, "Q"), *rpm2 = ch(ds, "RPM"), *vt = ch(ds, "V_tunnel");
  double rho;
  CHECK(ds_dataset_get_number(ds, "density", &rho));
  double phi = 0, scc = 0, sss = 0, scs = 0, syc = 0, sys = 0, rmin = INFINITY, rmax = -INFINITY;
  for (size_t k = 0; k < ds->nsamples; k++) {
    if (k) phi += M_PI * 4 * (rpm2[k - 1] + rpm2[k]) / 60 * (t2[k] - t2[k - 1]);
    double y = Q2[k] * 47.880258980335840 / (0.5 * rho * vt[k] * vt[k]) - 1, cs = cos(phi), sn = sin(phi);
    scc += cs * cs, sss += sn * sn, scs += cs * sn, syc += y * cs, sys += y * sn;
    rmin = fmin(rmin, rpm2[k]), rmax = fmax(rmax, rpm2[k]);
  }
  double det2 = scc * sss - scs * scs, A = (syc * sss - sys * scs) / det2, B = (sys * scc - syc * scs) / det2;
  double worst = 0;
  phi = 0;
  for (size_t k = 0; k < ds->nsamples; k++) {
    if (k) phi += M_PI * 4 * (rpm2[k - 1] + rpm2[k]) / 60 * (t2[k] - t2[k - 1]);
    double y = Q2[k] * 47.880258980335840 / (0.5 * rho * vt[k] * vt[k]) - 1;
    worst = fmax(worst, fabs(y - A * cos(phi) - B * sin(phi)));
  }
  printf("moving fan: rpm %.2f..%.2f, tone amplitude %.6f, residual %.1e\n", rmin, rmax, hypot(A, B), worst);
  CHECK(rmax - rmin > 0.5);
  CHECK_NEAR(hypot(A, B), 0.01, 1e-9, 0);
  CHECK(worst < 1e-10);
  ds_dataset_free(ds);
  ds_facility_destroy(&f->base);
}

static double max_abs(const double *x, size_t n) {
  double m = 0;
  for (size_t k = 0; k < n; k++) m = fmax(m, fabs(x[k]));
  return m;
}

static void test_operator(const ds_body *b, const ds_aero *a_unstable) {
  /* The reduction's truth (CNa < 0, as blunt capsules have) is dynamically
  ** unstable in free flight: its oscillation grows to 30° in 20 s. The
  ** operator's check uses the same model with CNa > 0, whose oscillation
  ** stays near its release amplitude. */
  ds_aero *a = ds_aero_clone(a_unstable);
  ds_aero_set(a, "CNa", 0.1, NULL);
  ds_aero_set(a, "Cl0", 0, NULL);   /* no roll torque: no spin-up and coning */
  ds_vst *f = ds_vst_new();
  f->duration = 25;
  f->sample_rate = 50;
  f->pose = DS_POSE_PAPER;
  f->release_pitch = 10 * M_PI / 180;   /* at incidence the drag along X_T is less than the weight */
  ds_dataset *closed = run(f, b, a, 9, 0);
  f->operator_closed = 0;
  ds_dataset *open = run(f, b, a, 9, 0);
  if (closed && open) {
    double xc = max_abs(ch(closed, "x"), closed->nsamples);
    double xo = max_abs(ch(open, "x"), open->nsamples);
    const char *ev = ds_dataset_get_text(open, "event");
    double te = 0;
    printf("operator: closed loop |x| <= %.3f m over %.1f s; open loop %s at %.2f s\n", xc,
           (double)(closed->nsamples - 1) / 50, ev ? ev : "(no event)",
           ds_dataset_get_number(open, "event_time", &te) ? te : NAN);
    CHECK(ds_dataset_get_text(closed, "event") == NULL);
    CHECK(closed->nsamples == 1251);
    CHECK(xc < 0.5);
    /* it sinks: the cameras below lose its nose before it reaches the floor
    ** (or it reaches the floor), and the event says which */
    CHECK(ev != NULL && (strncmp(ev, "left the cameras' view", 22) == 0 ||
                         strcmp(ev, "fell to the floor of the test section") == 0));
    CHECK(open->nsamples < 1251);
    const double x_end = ch(open, "x")[open->nsamples - 1];
    printf("open loop: sank to x = %.3f m\n", x_end);
    CHECK(x_end > 1.0 && x_end > 2 * xc && xo == x_end);
    /* RPM constant with the loop open, moving with it closed */
    const double *ro = ch(open, "RPM"), *rc = ch(closed, "RPM");
    CHECK_NEAR(ro[open->nsamples - 1], ro[0], 1e-14, 0);
    CHECK(fabs(rc[closed->nsamples - 1] - rc[0]) > 0.5);
  }
  ds_dataset_free(closed);
  ds_dataset_free(open);
  /* a release with a sideways velocity: the wall */
  f->operator_closed = 1;
  f->duration = 20;
  memset(&f->base.noise, 0, sizeof f->base.noise);
  f->release_speed_sd = 1.5;   /* release noise off: sd unused */
  ds_noise_set ns;
  ds_vst_default_noise(&ns);
  ds_noise_source rs = *ds_noise_find(&ns, "release");
  ds_noise_put(&f->base.noise, &rs, NULL);
  f->release_roll_sd = f->release_pitch_sd = f->release_yaw_sd = f->release_rate_sd = 0;
  int walls = 0;
  for (uint64_t i = 0; i < 4 && !walls; i++) {
    ds_dataset *w = run(f, b, a, 2, i);
    const char *ev = w ? ds_dataset_get_text(w, "event") : NULL;
    walls += ev && strcmp(ev, "hit the wall") == 0;
    if (ev && walls) {
      const double *y = ch(w, "y"), *z = ch(w, "z");
      double r = hypot(y[w->nsamples - 1], z[w->nsamples - 1]);
      printf("wall event at radius %.3f m (flats at %.3f m)\n", r, 10 * 0.3048);
      CHECK(r > 10 * 0.3048 - 0.5 * b->diameter_m - 0.1 && r < 10 * 0.3048 / cos(M_PI / 12));
    }
    ds_dataset_free(w);
  }
  CHECK(walls == 1);
  ds_facility_destroy(&f->base);
  ds_aero_free(a);
}

static void test_repro_and_csv(const ds_body *b, const ds_aero *a) {
  ds_vst *f = ds_vst_new();
  f->duration = 2;
  ds_dataset *d1 = run(f, b, a, 5, 3), *d2 = run(f, b, a, 5, 3), *d3 = run(f, b, a, 5, 4);
  if (d1 && d2 && d3) {
    int same = 1;
    for (size_t c = 0; c < d1->nchannels; c++)
      same &= memcmp(d1->channels[c].values, d2->channels[c].values, d1->nsamples * sizeof(double)) == 0;
    CHECK(same);
    double r1, r3;
    ds_dataset_get_number(d1, "release.RX", &r1);
    ds_dataset_get_number(d3, "release.RX", &r3);
    CHECK(r1 != r3);
    /* Table-1 CSV round trip */
    char path[64];
    snprintf(path, sizeof path, "test_vst_%d.csv", (int)getpid());
    ds_error err;
    CHECK_OK(ds_vst_record_save(d1, path, ',', &err), err);
    ds_dataset *back = ds_vst_record_load(path, ',', 1, &err);
    CHECK(back != NULL);
    if (back) {
      CHECK(back->nchannels == d1->nchannels && back->nsamples == d1->nsamples);
      for (int c = 0; c < VST_TABLE1_COUNT; c++) CHECK(strcmp(back->channels[c].name, ds_vst_table1_names[c]) == 0);
      for (size_t c = 0; c < d1->nchannels; c++) {
        const ds_channel *o = &d1->channels[c], *l = ds_dataset_find(back, o->name);
        CHECK(l != NULL);
        if (!l) continue;
        CHECK(strcmp(o->unit, l->unit) == 0);
        CHECK(memcmp(o->values, l->values, d1->nsamples * sizeof(double)) == 0);
      }
      double v;
      CHECK(ds_dataset_get_number(back, "truth.Cmq", &v) && v == -0.125);
      ds_dataset_free(back);
    }
    remove(path);
    /* not a Table-1 record: refused, naming what is missing */
    ds_dataset_remove(d2, "RX");
    ds_dataset_remove(d2, "Q");
    CHECK(ds_vst_record_save(d2, path, ',', &err) == DS_ENOTFOUND);
    CHECK(strstr(err.message, "RX, Q") != NULL);
    CHECK(access(path, F_OK) != 0);
    /* a measured file without units gets Table-1's */
    FILE *fp = fopen(path, "w");
    fprintf(fp, "t,RX,RY,RZ,TX,TY,TZ,RPM,V,Q,T,Tdew,Pa\n0,1,2,3,4,5,6,150,40,1.8,70,50,2116\n0.01,1,2,3,4,5,6,150,40,1.8,70,50,2116\n");
    fclose(fp);
    ds_dataset *m = ds_vst_record_load(path, ',', 1, &err);
    CHECK(m && strcmp(ds_dataset_find(m, "RX")->unit, "deg") == 0 && strcmp(ds_dataset_find(m, "V")->unit, "ft/s") == 0);
    ds_dataset_free(m);
    remove(path);
  }
  ds_dataset_free(d1);
  ds_dataset_free(d2);
  ds_dataset_free(d3);
  /* no release noise: every run is released identically */
  memset(&f->base.noise, 0, sizeof f->base.noise);
  d1 = run(f, b, a, 5, 3);
  d3 = run(f, b, a, 8, 4);
  if (d1 && d3) {
    double r1, r3;
    ds_dataset_get_number(d1, "release.RY", &r1);
    ds_dataset_get_number(d3, "release.RY", &r3);
    CHECK(r1 == r3 && r1 == f->release_pitch);
  }
  ds_dataset_free(d1);
  ds_dataset_free(d3);
  ds_facility_destroy(&f->base);
}

static void test_bad_input(const ds_body *b, const ds_aero *a) {
  ds_vst *f = ds_vst_new();
  ds_error err;
  CHECK(ds_facility_set(&f->base, "dewpoint", 300, 0, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "dewpoint") != NULL);
  CHECK(ds_facility_set(&f->base, "velocity", 30, 0, &err) == DS_EINVAL);
  CHECK(ds_facility_set(&f->base, "operator.gain", -1, 0, &err) == DS_EINVAL);
  CHECK(ds_facility_set(&f->base, "nonsense", 1, 0, &err) == DS_ENOTFOUND);
  CHECK(ds_facility_set(&f->base, "tunnel.length", 10, 1, &err) != DS_OK);   /* not for campaigns */
  /* a white source where the tone belongs */
  ds_noise_source s;
  memset(&s, 0, sizeof s);
  snprintf(s.name, sizeof s.name, "fan_tone");
  s.kind = DS_NOISE_WHITE;
  s.sigma = 1;
  s.scale = 1;
  ds_noise_put(&f->base.noise, &s, NULL);
  CHECK(ds_facility_check(&f->base, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "fan_tone") != NULL);
  ds_vst_default_noise(&f->base.noise);
  snprintf(s.name, sizeof s.name, "balance");
  ds_noise_put(&f->base.noise, &s, NULL);
  CHECK(ds_facility_check(&f->base, &err) == DS_EINVAL);
  CHECK(strstr(err.message, "balance") != NULL);
  ds_vst_default_noise(&f->base.noise);
  /* no body; a body too heavy for the fan */
  ds_run_request rq = { NULL, a, 1, 0 };
  ds_dataset *ds = NULL;
  CHECK(ds_facility_run(&f->base, &rq, &ds, &err) == DS_EINVAL && ds == NULL);
  ds_body heavy = *b;
  heavy.mass_kg *= 10;
  rq.body = &heavy;
  CHECK(ds_facility_run(&f->base, &rq, &ds, &err) == DS_ERANGE && ds == NULL);
  CHECK(strstr(err.message, "trim speed") != NULL);
  ds_facility_destroy(&f->base);
}

int main(void) {
  ds_body b;
  vst_capsule(&b);
  ds_aero *a = vst_truth();
  double v;
  ds_error err;
  CHECK_OK(ds_vst_trim_speed(&b, a, 1.19, &v, &err), err);
  /* drag = weight by hand */
  CHECK_NEAR(0.5 * 1.19 * v * v * b.area_m2 * 1.05, b.mass_kg * 9.80665, 1e-12, 0);
  test_round_trip(&b, a);
  test_fan_tone(&b, a);
  test_operator(&b, a);
  test_repro_and_csv(&b, a);
  test_bad_input(&b, a);
  ds_aero_free(a);
  return unit_done();
}
