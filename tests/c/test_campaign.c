/*
** test_campaign.c — the campaign engine (stdlib/campaign.h) on the synthetic
** line facility (line_facility.h): results bit-identical for 1, 2 and 3
** threads; failing runs recorded with their reason while the campaign goes
** on; the Monte Carlo figures of merit against the statistics of least
** squares; design points; spec errors; Ctrl-C keeping finished runs.
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "campaign.h"
#include "line_facility.h"
#include "unit.h"

/* Every number of two results, bit for bit (NaN compared as bits too). */
static int same_results(const dsl_campaign_result *x, const dsl_campaign_result *y) {
  if (x->runs != y->runs || x->nestimators != y->nestimators || x->ninputs != y->ninputs) return 0;
  if (memcmp(x->finished, y->finished, x->runs)) return 0;
  for (size_t i = 0; i < x->runs * x->ninputs; i++)
    if (memcmp(&x->inputs[i], &y->inputs[i], sizeof(double))) return 0;
  for (size_t i = 0; i < x->runs * x->nestimators; i++) {
    const dsl_run_estimate *a = &x->est[i], *b = &y->est[i];
    if (a->status != b->status || a->nparams != b->nparams) return 0;
    if ((a->reason == NULL) != (b->reason == NULL) || (a->reason && strcmp(a->reason, b->reason))) return 0;
    for (size_t p = 0; p < a->nparams; p++) {
      const sid_param *pa = &a->param[p], *pb = &b->param[p];
      if (strcmp(pa->name, pb->name) || memcmp(&pa->value, &pb->value, sizeof(double)) ||
          memcmp(&pa->std_error, &pb->std_error, sizeof(double)) || memcmp(&pa->truth, &pb->truth, sizeof(double)))
        return 0;
    }
  }
  return 1;
}

static dsl_campaign_result *run(const dsl_campaign_spec *spec, int threads, ds_error *err) {
  dsl_campaign_options o;
  dsl_campaign_options_init(&o);
  o.threads = threads;
  o.progress = 0;
  dsl_campaign_result *r = NULL;
  ds_status st = dsl_campaign_run(spec, &o, &r, err);
  if (st) fprintf(stderr, "campaign failed: %s\n", err->message);
  return r;
}

int main(void) {
  ds_error err;
  line_facility *fac = line_new(2.0, 0.5, 50, 0.1);
  sid_method *fit = linefit_new();
  dsl_campaign_estimator est = { "fit", fit };
  dsl_vary vary[2];
  memset(vary, 0, sizeof vary);
  strcpy(vary[0].field, "b");
  dsl_dist_make(&vary[0].dist, DSL_DIST_NORMAL, 0.5, 0.2, 0, 0, &err);
  strcpy(vary[1].field, "noise.meas");
  dsl_dist_make(&vary[1].dist, DSL_DIST_UNIFORM, 0.5, 2.0, 0, 0, &err);
  dsl_campaign_spec spec = { 0 };
  spec.kind = "monte_carlo";
  spec.facility = &fac->base;
  spec.runs = 400;
  spec.seed = 2026;
  spec.nvary = 2;
  spec.vary = vary;
  spec.nestimators = 1;
  spec.estimators = &est;

  /* thread-count invariance, bit for bit */
  dsl_campaign_result *r1 = run(&spec, 1, &err), *r2 = run(&spec, 2, &err), *r3 = run(&spec, 3, &err);
  CHECK(r1 && r2 && r3);
  if (!r1 || !r2 || !r3) return unit_done();
  CHECK(r1->nfinished == 400 && r1->nfailed == 0 && r1->computed == 400);
  CHECK(same_results(r1, r2));
  CHECK(same_results(r1, r3));
  CHECK(r3->threads == 3);
  /* the drawn inputs are the Philox draws of (seed, run, "vary.<field>") */
  ds_rng g;
  ds_rng_init_named(&g, 2026, 137, "vary.b");
  CHECK(r1->inputs[137 * 2 + 0] == dsl_dist_draw(&vary[0].dist, &g));
  CHECK(dsl_campaign_result_input(r1, "noise.meas") == 1);

  /* figures of merit, recounted here from the runs' own estimates (an
  ** independent two-pass computation): every field of the summary must
  ** match the recount to rounding, and the hits exactly. Then the
  ** statistics themselves: the slope is unbiased (|bias| < 3 standard
  ** errors of the mean, the recounted std), the ±2σ coverage of both
  ** parameters is P(|t48| <= 2) = 0.949 within the binomial band
  ** 3 √(0.949 · 0.051 / 400) = 0.033. */
  dsl_summary_row *rows = NULL;
  size_t nrows = 0;
  CHECK_OK(dsl_campaign_summary(r1, 0, &rows, &nrows, &err), err);
  CHECK(nrows == 2 && !strcmp(rows[0].name, "a") && !strcmp(rows[1].name, "b"));
  CHECK(rows[0].n == 400 && rows[0].failed == 0);
  CHECK(rows[0].truth == 2.0);
  for (size_t k = 0; k < 2 && nrows == 2; k++) {
    double sum = 0, sum_truth = 0, sum_d = 0, sum_d2 = 0, sum_se = 0;
    size_t hits = 0, n = 0;
    for (size_t run = 0; run < r1->runs; run++) {
      const sid_param *sp = &r1->est[run].param[k];
      double d = sp->value - sp->truth;
      sum += sp->value, sum_truth += sp->truth, sum_d += d, sum_d2 += d * d, sum_se += sp->std_error;
      hits += fabs(d) <= 2.0 * sp->std_error;
      n++;
    }
    double mean = sum / (double)n, dev2 = 0;
    for (size_t run = 0; run < r1->runs; run++) dev2 += pow(r1->est[run].param[k].value - mean, 2);
    double sd = sqrt(dev2 / (double)(n - 1)), bias = sum_d / (double)n;
    CHECK(rows[k].n == n);
    CHECK(rows[k].coverage == (double)hits / (double)n);
    CHECK_NEAR(rows[k].mean, mean, 1e-13, 1e-15);
    CHECK_NEAR(rows[k].std, sd, 1e-12, 0);
    CHECK_NEAR(rows[k].truth, sum_truth / (double)n, 1e-13, 0);
    CHECK_NEAR(rows[k].bias, bias, 1e-12, 1e-15);
    CHECK_NEAR(rows[k].rmse, sqrt(sum_d2 / (double)n), 1e-12, 0);
    CHECK_NEAR(rows[k].mean_std_error, sum_se / (double)n, 1e-13, 0);
    CHECK(isnan(rows[k].coverage_colored));
    const double pc = 0.949, band = 3 * sqrt(pc * (1 - pc) / 400.0);
    CHECK(fabs(rows[k].coverage - pc) < band);
    /* unbiased: the errors' own scatter (for b, which varies with its
    ** truth, that is the estimator's, not the spread of the drawn b) */
    double sd_err = sqrt(fmax(0, sum_d2 / (double)n - bias * bias) * (double)n / (double)(n - 1));
    CHECK(fabs(bias) < 3 * sd_err / sqrt((double)n));
  }
  CHECK(rows[1].std > 0.15);   /* dominated by the spread of the drawn b (0.2) */
  free(rows);

  /* an estimate rebuilt from the compact record */
  sid_estimate e;
  CHECK_OK(dsl_campaign_result_estimate(r1, 5, 0, &e, &err), err);
  CHECK(e.nparams == 2 && e.nsamples == 50 && !strcmp(e.param[0].name, "a"));
  sid_estimate_clear(&e);

  /* failing runs: the slope varies and runs with a > 3 "diverge" */
  dsl_vary va = { "a", { 0 } };
  dsl_dist_make(&va.dist, DSL_DIST_NORMAL, 2.0, 1.0, 0, 0, &err);
  fac->fail_above = 3.0;
  dsl_campaign_spec fspec = spec;
  fspec.vary = &va;
  fspec.nvary = 1;
  fspec.runs = 200;
  dsl_campaign_result *rf = run(&fspec, 2, &err), *rf1 = run(&fspec, 1, &err);
  CHECK(rf && rf1);
  if (rf && rf1) {
    size_t expect = 0;
    int reasons_ok = 1, ok_where_expected = 1;
    for (size_t i = 0; i < rf->runs; i++) {
      int diverges = rf->inputs[i] > 3.0;
      expect += (size_t)diverges;
      const dsl_run_estimate *re = &rf->est[i];
      if (diverges)
        reasons_ok &= re->status == DS_ERANGE && re->reason && strstr(re->reason, "model diverged") != NULL;
      else
        ok_where_expected &= re->status == DS_OK && re->nparams == 2;
    }
    CHECK(expect > 15 && expect < 50);   /* P(a > 3) = 0.159 */
    CHECK(rf->nfailed == expect && rf->nfinished == 200);
    CHECK(reasons_ok && ok_where_expected);
    CHECK(same_results(rf, rf1));
    CHECK(dsl_campaign_result_estimate(rf, 0, 0, &e, &err) == (rf->est[0].status ? DS_ERANGE : DS_OK));
    sid_estimate_clear(&e);
    CHECK_OK(dsl_campaign_summary(rf, 0, &rows, &nrows, &err), err);
    CHECK(rows[0].n == 200 - expect && rows[0].failed == expect);
    free(rows);
  }
  dsl_campaign_result_free(rf);
  dsl_campaign_result_free(rf1);
  fac->fail_above = NAN;   /* never fails */

  /* a setting the facility refuses fails that run only */
  dsl_vary vn = { "n", { 0 } };
  dsl_dist_make(&vn.dist, DSL_DIST_UNIFORM, 1.0, 10.0, 0, 0, &err);
  dsl_campaign_spec nspec = spec;
  nspec.vary = &vn;
  nspec.nvary = 1;
  nspec.runs = 40;
  dsl_campaign_result *rn = run(&nspec, 2, &err);
  CHECK(rn && rn->nfailed > 0 && rn->nfailed < 40);
  if (rn)
    for (size_t i = 0; i < rn->runs; i++)
      if (rn->est[i].status) CHECK(strstr(rn->est[i].reason, "setting n = ") && strstr(rn->est[i].reason, "at least 3"));
  dsl_campaign_result_free(rn);

  /* spec errors */
  dsl_vary bad = { "mean_alpha", { 0 } };
  dsl_dist_make(&bad.dist, DSL_DIST_FIXED, 1, 0, 0, 0, &err);
  dsl_campaign_spec bspec = spec;
  bspec.vary = &bad;
  bspec.nvary = 1;
  dsl_campaign_result *rb = NULL;
  dsl_campaign_options o;
  dsl_campaign_options_init(&o);
  o.progress = 0;
  CHECK(dsl_campaign_run(&bspec, &o, &rb, &err) == DS_ENOTFOUND && !rb);
  CHECK(strstr(err.message, "vary 'mean_alpha'") && strstr(err.message, "a, b, n, span, fail_above, delay"));
  bspec = spec;
  bspec.runs = 0;
  CHECK(dsl_campaign_run(&bspec, &o, &rb, &err) == DS_EINVAL && strstr(err.message, "'runs'"));
  dsl_campaign_estimator two[2] = { { "x", fit }, { "x", fit } };
  bspec = spec;
  bspec.estimators = two;
  bspec.nestimators = 2;
  CHECK(dsl_campaign_run(&bspec, &o, &rb, &err) == DS_EINVAL && strstr(err.message, "named 'x'"));

  /* design points (what campaign.doe uses): fixed a per run, then vary */
  const char *pf[] = { "a" };
  double pv[12];
  for (int i = 0; i < 12; i++) pv[i] = (double)(i / 4);   /* 3 points × 4 replicates */
  dsl_campaign_spec dspec = spec;
  dspec.runs = 12;
  dspec.npoint_fields = 1;
  dspec.point_fields = pf;
  dspec.point_values = pv;
  dsl_campaign_result *rd = run(&dspec, 2, &err);
  CHECK(rd && rd->ninputs == 3 && !strcmp(rd->input_name[0], "a") && !strcmp(rd->input_name[1], "b"));
  if (rd) {
    int truth_ok = 1;
    for (size_t i = 0; i < 12; i++) truth_ok &= rd->est[i].param[0].truth == (double)(i / 4) && rd->inputs[i * 3] == pv[i];
    CHECK(truth_ok);
  }
  /* the design is part of the spec's identity */
  char *j1 = NULL, *j2 = NULL;
  uint64_t h1, h2;
  CHECK_OK(dsl_campaign_canonical(&dspec, &j1, &h1, &err), err);
  pv[11] = 7;
  CHECK_OK(dsl_campaign_canonical(&dspec, &j2, &h2, &err), err);
  CHECK(h1 != h2 && strstr(j1, "\"points\""));
  free(j1);
  free(j2);
  dsl_campaign_result_free(rd);

  /* the run count is not: a longer campaign extends a shorter one */
  dsl_campaign_spec longer = spec;
  longer.runs = 500;
  CHECK_OK(dsl_campaign_canonical(&spec, &j1, &h1, &err), err);
  CHECK_OK(dsl_campaign_canonical(&longer, &j2, &h2, &err), err);
  CHECK(h1 == h2 && !strcmp(j1, j2));
  free(j1);
  free(j2);

  /* Ctrl-C during run 30 (one thread): runs handed out before stay, the
  ** rest are not run, and none is half-recorded */
  fac->interrupt_at = 30;
  dsl_campaign_result *ri = run(&spec, 1, &err);
  ds_interrupt_clear();
  fac->interrupt_at = -1;
  CHECK(ri && ri->interrupted && ri->nfinished == 31 && ri->computed == 31);
  if (ri) {
    int prefix_ok = 1;
    for (size_t i = 0; i < 400; i++) prefix_ok &= ri->finished[i] == (i <= 30);
    CHECK(prefix_ok);
    CHECK(memcmp(ri->est[30].param, r1->est[30].param, 2 * sizeof(sid_param)) == 0);
  }
  dsl_campaign_result_free(ri);

  dsl_campaign_result_free(r1);
  dsl_campaign_result_free(r2);
  dsl_campaign_result_free(r3);
  sid_method_destroy(fit);
  ds_facility_destroy(&fac->base);
  return unit_done();
}
