/*
** bench_ff_reduce.c — the free-flight reduction (sid.free_flight) on a 10 s
** VST record:
**  - CPU time of one reduction (smoothing of six channels, kinematics,
**    equations of motion) and of the regressions of Cm, Cn and CZ on the
**    result (target: reduction + regression < 5 ms), at 100 and 400 Hz;
**  - the smoothing's end effects: RMS error of the reduced histories against
**    the simulator's own, by distance from the record's ends, noise-free
**    and with camera-like pose noise (0.1 deg, 0.5 mm, white; *assumed*,
**    ../shared/design/methods.md);
**  - the regression estimates against the trimmed length (mean and std
**    over noise realisations), the figures of docs/free_flight.md.
**  - one 6DOF output-error fit (sid/output_error/oe_free_flight.c) on the
**    same noisy 10 s record: CPU time (target < 0.5 s), and over a few
**    records the estimates' mean, scatter and 2σ coverage of its bounds.
** Prints; nothing is asserted. Arguments: --quick (fewer records),
** --timing (the reduction timings only), --oe N (N output-error fits only).
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../tests/c/vst_record.h"
#include "estimate.h"
#include "ff_reduce.h"
#include "oe_model.h"
#include "output_error.h"
#include "regression.h"
#include "rng.h"

static double cpu(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static ds_dataset *flight(double rate_hz, ds_body *b, ds_aero *a) {
  ds_free_flight_spec s;
  ds_free_flight_defaults(&s);
  vst_capsule(b);
  s.body = b;
  s.aero = a;
  ds_air_tunnel(&s.air, DS_GAS_AIR, 293.15, 101325.0, NAN, NULL);
  s.ode.rtol = 1e-11;
  s.ode.atol = 1e-13;
  s.ode.method = DS_ODE_DOP853;
  s.duration_s = 10;
  s.sample_rate_hz = rate_hz;
  s.euler_rad[0] = 20 * M_PI / 180;
  s.euler_rad[1] = 10 * M_PI / 180;
  s.euler_rad[2] = 5 * M_PI / 180;
  s.rates_rad_s[0] = 0.5;
  s.rates_rad_s[1] = 0.3;
  double CA;
  ds_aero_get(a, "CA", &CA);
  double V = sqrt(2 * b->mass_kg * s.gravity_m_s2 / (s.air.density_kg_m3 * b->area_m2 * CA));
  ds_error err;
  ds_dataset *r = vst_record(&s, V, &err);
  if (!r) fprintf(stderr, "%s\n", err.message);
  return r;
}

/* pose noise: angles (deg) and nose position (ft) */
static void add_noise(ds_dataset *rec, const ds_dataset *clean, double deg_sd, double mm_sd, uint64_t run) {
  static const char *const names[6] = { "RX", "RY", "RZ", "TX", "TY", "TZ" };
  ds_rng r;
  ds_rng_init_named(&r, 11, run, "camera");
  for (int c = 0; c < 6; c++) {
    double *v = ds_dataset_add(rec, names[c], c < 3 ? "deg" : "ft", NULL);
    const double *v0 = ds_dataset_values(clean, names[c], NULL);
    double sd = c < 3 ? deg_sd : mm_sd * 1e-3 / VST_FT;
    for (size_t k = 0; k < rec->nsamples; k++) v[k] = v0[k] + sd * ds_rng_normal(&r);
  }
}

static void timing(double rate_hz, ds_aero *a) {
  ds_body b;
  ds_dataset *clean = flight(rate_hz, &b, a), *rec = ds_dataset_copy(clean);
  add_noise(rec, clean, 0.1, 0.5, 1);
  enum { REPS = 60 };
  double tr[REPS], tg[REPS];
  ds_error err;
  sid_ff_options o;
  sid_ff_defaults(&o);
  o.trim_s = 0.5;
  for (int k = 0; k < REPS; k++) {
    ds_dataset *red = NULL;
    double c0 = cpu();
    if (sid_free_flight(rec, &o, &red, NULL, &err)) {
      fprintf(stderr, "%s\n", err.message);
      exit(1);
    }
    double c1 = cpu();
    const char *forms[3] = { "Cm ~ 1 + alpha + qhat", "Cn ~ 1 + beta + rhat", "CZ ~ 1 + alpha" };
    for (int f = 0; f < 3; f++) {
      sid_estimate e;
      sid_estimate_init(&e, "regression");
      const ds_dataset *runs[1] = { red };
      if (sid_regression(runs, 1, forms[f], NULL, &e, &err)) {
        fprintf(stderr, "%s\n", err.message);
        exit(1);
      }
      sid_estimate_clear(&e);
    }
    double c2 = cpu();
    tr[k] = c1 - c0;
    tg[k] = c2 - c1;
    ds_dataset_free(red);
  }
  qsort(tr, REPS, sizeof *tr, cmp);
  qsort(tg, REPS, sizeof *tg, cmp);
  printf("10 s record at %g Hz (%zu samples): reduction cpu median %.3f ms (min %.3f); 3 regressions with "
         "coloured bounds median %.3f ms; total %.3f ms (target < 5 ms)\n",
         rate_hz, rec->nsamples, 1e3 * tr[REPS / 2], 1e3 * tr[0], 1e3 * tg[REPS / 2], 1e3 * (tr[REPS / 2] + tg[REPS / 2]));
  ds_dataset_free(rec);
  ds_dataset_free(clean);
}

static void end_effects(double rate_hz, ds_aero *a, double deg_sd, double mm_sd, int runs) {
  ds_body b;
  ds_dataset *clean = flight(rate_hz, &b, a);
  static const char *const ch[] = { "alpha", "q", "Cm", "Cn", "CX", "CZ" };
  enum { NCH = 6, NBIN = 6 };
  static const double edge[NBIN + 1] = { 0, 0.1, 0.25, 0.5, 1.0, 2.0, 5.01 };
  double se[NCH][NBIN] = { { 0 } }, cnt[NBIN] = { 0 };
  for (int run = 0; run < runs; run++) {
    ds_dataset *rec = ds_dataset_copy(clean), *red = NULL;
    if (deg_sd > 0 || mm_sd > 0) add_noise(rec, clean, deg_sd, mm_sd, (uint64_t)run);
    ds_error err;
    sid_ff_options o;
    sid_ff_defaults(&o);
    o.trim_s = 0;   /* every sample, aligned with the record's */
    if (sid_free_flight(rec, &o, &red, NULL, &err)) {
      fprintf(stderr, "%s\n", err.message);
      exit(1);
    }
    const double *t = ds_dataset_values(red, "t", NULL);
    double T = t[red->nsamples - 1];
    for (size_t k = 0; k < red->nsamples; k++) {
      double d = fmin(t[k], T - t[k]);
      int bin = 0;
      while (bin < NBIN - 1 && d >= edge[bin + 1]) bin++;
      cnt[bin]++;
      for (int c = 0; c < NCH; c++) {
        double e = ds_dataset_values(red, ch[c], NULL)[k] - ds_dataset_values(rec, ch[c], NULL)[k];
        se[c][bin] += e * e;
      }
    }
    ds_dataset_free(rec);
    ds_dataset_free(red);
  }
  printf("end effects at %g Hz, pose noise %.2g deg / %.2g mm (%d records): RMS error by distance from the nearer end\n",
         rate_hz, deg_sd, mm_sd, runs);
  printf("  %-6s", "");
  for (int i = 0; i < NBIN; i++) printf("  %4.2f-%4.2f s", edge[i], fmin(edge[i + 1], 5.0));
  printf("\n");
  for (int c = 0; c < NCH; c++) {
    printf("  %-6s", ch[c]);
    for (int i = 0; i < NBIN; i++) printf("  %11.2e", sqrt(se[c][i] / cnt[i]));
    printf("\n");
  }
  ds_dataset_free(clean);
}

static void estimates_vs_trim(double rate_hz, ds_aero *a, int runs) {
  ds_body b;
  ds_dataset *clean = flight(rate_hz, &b, a);
  static const double trims[] = { 0, 0.1, 0.25, 0.5, 1.0, -1 };
  static const char *const pn[4] = { "Cma", "Cmq", "Cnb", "Cnr" };
  double truth[4] = { -0.003 * 180 / M_PI, -0.125, 0.003 * 180 / M_PI, -0.125 };
  printf("estimates against trim at %g Hz, pose noise 0.1 deg / 0.5 mm, %d records (mean ± std; truth Cma %.4f, "
         "Cmq %.3f, Cnb %.4f, Cnr %.3f)\n",
         rate_hz, runs, truth[0], truth[1], truth[2], truth[3]);
  for (size_t it = 0; it < sizeof trims / sizeof trims[0]; it++) {
    double s1[4] = { 0 }, s2[4] = { 0 }, cover[4] = { 0 }, trim_used = 0, cut_lo = INFINITY, cut_hi = 0;
    for (int run = 0; run < runs; run++) {
      ds_dataset *rec = ds_dataset_copy(clean), *red = NULL;
      add_noise(rec, clean, 0.1, 0.5, (uint64_t)run);
      ds_error err;
      sid_ff_options o;
      sid_ff_defaults(&o);
      o.trim_s = trims[it];
      sid_ff_result res;
      if (sid_free_flight(rec, &o, &red, &res, &err)) {
        fprintf(stderr, "%s\n", err.message);
        exit(1);
      }
      trim_used += res.trim_s / runs;
      for (int c = 0; c < SID_FF_NSMOOTH; c++)
        cut_lo = fmin(cut_lo, res.smooth[c].cutoff_hz), cut_hi = fmax(cut_hi, res.smooth[c].cutoff_hz);
      const char *forms[2] = { "Cm ~ 1 + alpha + qhat", "Cn ~ 1 + beta + rhat" };
      for (int f = 0; f < 2; f++) {
        sid_estimate e;
        sid_estimate_init(&e, "regression");
        const ds_dataset *rr[1] = { red };
        if (sid_regression(rr, 1, forms[f], NULL, &e, &err)) {
          fprintf(stderr, "%s\n", err.message);
          exit(1);
        }
        for (int j = 0; j < 2; j++) {
          sid_param *p = sid_estimate_find(&e, pn[2 * f + j]);
          s1[2 * f + j] += p->value;
          s2[2 * f + j] += p->value * p->value;
          cover[2 * f + j] += fabs(p->value - truth[2 * f + j]) <= 2 * p->std_error_colored;
        }
        sid_estimate_clear(&e);
      }
      ds_dataset_free(rec);
      ds_dataset_free(red);
    }
    if (trims[it] < 0)
      printf("  trim auto (mean %.3f s; cutoffs %.1f-%.1f Hz):\n", trim_used, cut_lo, cut_hi);
    else
      printf("  trim %.2f s:\n", trims[it]);
    for (int j = 0; j < 4; j++) {
      double m = s1[j] / runs, sd = sqrt(fmax(0, s2[j] / runs - m * m) * runs / (runs - 1));
      printf("    %s mean %.5f std %.5f  bias %+.2f %% (%+.1f SE of the mean), coloured 2σ coverage %.0f %%\n", pn[j], m,
             sd, 100 * (m / truth[j] - 1), (m - truth[j]) / (sd / sqrt(runs)), 100 * cover[j] / runs);
    }
  }
  ds_dataset_free(clean);
}

static void output_error(double rate_hz, ds_aero *a, int runs, sid_oe_integrator integrator) {
  ds_body b;
  ds_dataset *clean = flight(rate_hz, &b, a);
  static const char *const pn[5] = { "Cma", "Cmq", "Cnb", "Cnr", "CA" };
  double s1[5] = { 0 }, s2[5] = { 0 }, cov_crb[5] = { 0 }, cov_col[5] = { 0 }, truth[5] = { 0 };
  double *cpus = malloc((size_t)runs * sizeof *cpus);
  int nconv = 0, iters = 0;
  for (int run = 0; run < runs; run++) {
    ds_dataset *rec = ds_dataset_copy(clean);
    add_noise(rec, clean, 0.1, 0.5, (uint64_t)run);
    ds_error err;
    double c0 = cpu();
    sid_oe_model *m = sid_oe_model_for_dataset("free_flight", rec, &err);
    if (!m) {
      fprintf(stderr, "%s\n", err.message);
      exit(1);
    }
    sid_oe_options o;
    sid_oe_options_init(&o);
    o.integrator = integrator;
    for (size_t i = 0; i < m->np; i++) sid_oe_options_estimate(&o, m->param[i].name, NULL);
    sid_estimate e;
    sid_estimate_init(&e, "output_error");
    sid_oe_report rep;
    sid_oe_report_init(&rep);
    const ds_dataset *dd[1] = { rec };
    ds_status st = sid_output_error(&m, dd, 1, &o, &e, &rep, &err);
    cpus[run] = cpu() - c0;
    if (st) {
      fprintf(stderr, "run %d: %s\n", run, err.message);
    } else {
      nconv += e.converged;
      iters += rep.iterations;
      for (int j = 0; j < 5; j++) {
        sid_param *p = sid_estimate_find(&e, pn[j]);
        truth[j] = p->truth;
        s1[j] += p->value;
        s2[j] += p->value * p->value;
        cov_crb[j] += fabs(p->value - p->truth) <= 2 * p->crb;
        cov_col[j] += fabs(p->value - p->truth) <= 2 * p->std_error_colored;
      }
    }
    sid_estimate_clear(&e);
    sid_oe_report_free(&rep);
    sid_oe_model_free(m);
    ds_dataset_free(rec);
  }
  qsort(cpus, (size_t)runs, sizeof *cpus, cmp);
  printf("6DOF output error (%s) at %g Hz, pose noise 0.1 deg / 0.5 mm, %d records (all 23 parameters free): cpu "
         "per fit median %.3f s (min %.3f; target < 0.5 s), %d converged, %.1f Ipopt iterations on average\n",
         integrator == SID_OE_CVODES ? "CVODES" : "DOP853", rate_hz, runs, cpus[runs / 2], cpus[0], nconv,
         (double)iters / runs);
  for (int j = 0; j < 5; j++) {
    double m = s1[j] / runs, sd = sqrt(fmax(0, s2[j] / runs - m * m) * runs / (runs > 1 ? runs - 1 : 1));
    printf("    %s mean %.5f std %.5f  bias %+.3f %% (%+.1f SE), 2σ coverage: CRB %.0f %%, coloured %.0f %%\n", pn[j], m,
           sd, 100 * (m / truth[j] - 1), (m - truth[j]) / (sd / sqrt(runs)), 100 * cov_crb[j] / runs,
           100 * cov_col[j] / runs);
  }
  free(cpus);
  ds_dataset_free(clean);
}

int main(int argc, char **argv) {
  int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
  ds_aero *a = vst_truth();
  if (argc > 1 && strcmp(argv[1], "--oe") == 0) {
    /* --oe [runs [cvodes]]: the fit alone, with either integrator */
    output_error(100, a, argc > 2 ? atoi(argv[2]) : 40,
                 argc > 3 && strcmp(argv[3], "cvodes") == 0 ? SID_OE_CVODES : SID_OE_DOP853);
    ds_aero_free(a);
    return 0;
  }
  timing(100, a);
  timing(400, a);
  if (argc > 1 && strcmp(argv[1], "--timing") == 0) {   /* the two timings alone */
    ds_aero_free(a);
    return 0;
  }
  end_effects(100, a, 0, 0, 1);
  end_effects(400, a, 0, 0, 1);
  end_effects(100, a, 0.1, 0.5, quick ? 5 : 40);
  estimates_vs_trim(100, a, quick ? 10 : 100);
  output_error(100, a, quick ? 3 : 40, SID_OE_DOP853);
  ds_aero_free(a);
  return 0;
}
