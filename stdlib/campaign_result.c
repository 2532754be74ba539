/*
** campaign_result.c — the campaign result (campaign.h): allocation, the
** estimate of one run rebuilt as a sid_estimate, the Monte Carlo figures of
** merit, and the byte encoding of finished runs that MPI ranks send to
** rank 0 (campaign_internal.h).
*/
#include "campaign_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

dsl_campaign_result *dsl_campaign_result_new(size_t runs, size_t nestimators, size_t ninputs) {
  dsl_campaign_result *r = calloc(1, sizeof *r);
  if (!r) return NULL;
  r->runs = runs;
  r->nestimators = nestimators;
  r->ninputs = ninputs;
  r->estimator_name = calloc(nestimators ? nestimators : 1, sizeof *r->estimator_name);
  r->estimator_method = calloc(nestimators ? nestimators : 1, sizeof *r->estimator_method);
  r->estimator_model = calloc(nestimators ? nestimators : 1, sizeof *r->estimator_model);
  r->input_name = calloc(ninputs ? ninputs : 1, sizeof *r->input_name);
  r->inputs = malloc((runs * ninputs > 0 ? runs * ninputs : 1) * sizeof *r->inputs);
  r->finished = calloc(runs ? runs : 1, 1);
  r->est = calloc(runs * nestimators > 0 ? runs * nestimators : 1, sizeof *r->est);
  if (!r->estimator_name || !r->estimator_method || !r->estimator_model || !r->input_name || !r->inputs ||
      !r->finished || !r->est) {
    dsl_campaign_result_free(r);
    return NULL;
  }
  for (size_t i = 0; i < runs * ninputs; i++) r->inputs[i] = NAN;
  return r;
}

void dsl_run_estimate_clear(dsl_run_estimate *e) {
  free(e->reason);
  free(e->param);
  memset(e, 0, sizeof *e);
}

void dsl_campaign_result_free(dsl_campaign_result *r) {
  if (!r) return;
  if (r->est)
    for (size_t i = 0; i < r->runs * r->nestimators; i++) dsl_run_estimate_clear(&r->est[i]);
  if (r->estimator_model)
    for (size_t e = 0; e < r->nestimators; e++) free(r->estimator_model[e]);
  free(r->estimator_name);
  free(r->estimator_method);
  free(r->estimator_model);
  free(r->input_name);
  free(r->inputs);
  free(r->finished);
  free(r->est);
  free(r->spec_json);
  free(r);
}

int dsl_campaign_result_estimator(const dsl_campaign_result *r, const char *name) {
  for (size_t e = 0; e < r->nestimators; e++)
    if (strcmp(r->estimator_name[e], name) == 0) return (int)e;
  return -1;
}

int dsl_campaign_result_input(const dsl_campaign_result *r, const char *name) {
  for (size_t i = 0; i < r->ninputs; i++)
    if (strcmp(r->input_name[i], name) == 0) return (int)i;
  return -1;
}

ds_status dsl_campaign_result_estimate(const dsl_campaign_result *r, size_t run, size_t e,
                                       sid_estimate *out, ds_error *err) {
  sid_estimate_init(out, e < r->nestimators ? r->estimator_method[e] : "?");
  if (run >= r->runs || e >= r->nestimators)
    return ds_fail(err, DS_EINVAL, "run %zu / estimator %zu is outside the campaign (%zu runs, %zu estimators)",
                   run + 1, e + 1, r->runs, r->nestimators);
  if (!r->finished[run]) return ds_fail(err, DS_ENOTFOUND, "run %zu has not been run", run + 1);
  const dsl_run_estimate *re = &r->est[run * r->nestimators + e];
  if (re->status) return ds_fail(err, re->status, "run %zu failed: %s", run + 1, re->reason ? re->reason : "?");
  if (r->estimator_model[e]) snprintf(out->model, sizeof out->model, "%s", r->estimator_model[e]);
  out->nparams = re->nparams < SID_MAX_PARAMS ? re->nparams : SID_MAX_PARAMS;
  memcpy(out->param, re->param, out->nparams * sizeof *out->param);
  out->nsamples = re->nsamples;
  out->fit_error = re->fit_error;
  out->r2 = re->r2;
  out->converged = re->converged;
  out->iterations = re->iterations;
  return DS_OK;
}

ds_status dsl_run_estimate_take(dsl_run_estimate *dst, const sid_estimate *src, ds_error *err) {
  memset(dst, 0, sizeof *dst);
  dst->param = malloc((src->nparams ? src->nparams : 1) * sizeof *dst->param);
  if (!dst->param) return ds_fail(err, DS_ENOMEM, "out of memory storing an estimate");
  memcpy(dst->param, src->param, src->nparams * sizeof *dst->param);
  dst->nparams = src->nparams;
  dst->nsamples = src->nsamples;
  dst->fit_error = src->fit_error;
  dst->r2 = src->r2;
  dst->converged = src->converged;
  dst->iterations = src->iterations;
  return DS_OK;
}

ds_status dsl_run_estimate_fail(dsl_run_estimate *dst, ds_status st, const char *reason) {
  memset(dst, 0, sizeof *dst);
  dst->status = st ? st : DS_EINVAL;
  dst->reason = strdup(reason && reason[0] ? reason : ds_status_string(dst->status));
  return dst->reason ? DS_OK : DS_ENOMEM;
}

/* ----------------------------------------------------------------- summary */

typedef struct acc {
  char name[SID_NAME_MAX];
  size_t n;                        /* finite estimates */
  double sum, dev2;                /* sum, then Σ (x − mean)² in a second pass */
  size_t ntruth;
  double truth_sum, err_sum, err_sq_sum;
  size_t ncov, hits;               /* runs with truth and a finite std_error */
  size_t ncov_colored, hits_colored;
  size_t nse, nse_colored;
  double se_sum, se_colored_sum;
} acc;

static int find_acc(const acc *a, size_t na, const char *name) {
  for (size_t i = 0; i < na; i++)
    if (strcmp(a[i].name, name) == 0) return (int)i;
  return -1;
}

static double ratio(double num, size_t den) { return den ? num / (double)den : NAN; }

ds_status dsl_campaign_summary(const dsl_campaign_result *r, size_t e, dsl_summary_row **rows_out,
                               size_t *nrows_out, ds_error *err) {
  *rows_out = NULL;
  *nrows_out = 0;
  if (e >= r->nestimators) return ds_fail(err, DS_EINVAL, "estimator %zu is outside the campaign", e + 1);
  ds_status st = DS_OK;
  size_t na = 0;
  dsl_summary_row *rows = NULL;
  acc *a = calloc(SID_MAX_PARAMS, sizeof *a);
  if (!a) {
    st = ds_fail(err, DS_ENOMEM, "out of memory summarising the campaign");
    goto cleanup;
  }
  size_t finished = 0;
  for (size_t run = 0; run < r->runs; run++) {
    if (!r->finished[run]) continue;
    finished++;
    const dsl_run_estimate *re = &r->est[run * r->nestimators + e];
    if (re->status) continue;
    for (size_t p = 0; p < re->nparams; p++) {
      const sid_param *sp = &re->param[p];
      int k = find_acc(a, na, sp->name);
      if (k < 0) {
        if (na == SID_MAX_PARAMS) continue;
        k = (int)na++;
        snprintf(a[k].name, sizeof a[k].name, "%s", sp->name);
      }
      acc *c = &a[k];
      if (!isfinite(sp->value)) continue;
      c->n++;
      c->sum += sp->value;
      if (isfinite(sp->std_error)) c->nse++, c->se_sum += sp->std_error;
      if (isfinite(sp->std_error_colored)) c->nse_colored++, c->se_colored_sum += sp->std_error_colored;
      if (!isfinite(sp->truth)) continue;
      double d = sp->value - sp->truth;
      c->ntruth++;
      c->truth_sum += sp->truth;
      c->err_sum += d;
      c->err_sq_sum += d * d;
      if (isfinite(sp->std_error)) {
        c->ncov++;
        c->hits += fabs(d) <= 2.0 * sp->std_error;
      }
      if (isfinite(sp->std_error_colored)) {
        c->ncov_colored++;
        c->hits_colored += fabs(d) <= 2.0 * sp->std_error_colored;
      }
    }
  }
  /* second pass for the spread about the mean: accurate when |mean| >> std */
  for (size_t run = 0; run < r->runs; run++) {
    if (!r->finished[run]) continue;
    const dsl_run_estimate *re = &r->est[run * r->nestimators + e];
    if (re->status) continue;
    for (size_t p = 0; p < re->nparams; p++) {
      int k = find_acc(a, na, re->param[p].name);
      if (k < 0 || !isfinite(re->param[p].value)) continue;
      double d = re->param[p].value - a[k].sum / (double)a[k].n;
      a[k].dev2 += d * d;
    }
  }
  rows = calloc(na ? na : 1, sizeof *rows);
  if (!rows) {
    st = ds_fail(err, DS_ENOMEM, "out of memory summarising the campaign");
    goto cleanup;
  }
  for (size_t k = 0; k < na; k++) {
    const acc *c = &a[k];
    dsl_summary_row *w = &rows[k];
    snprintf(w->name, sizeof w->name, "%s", c->name);
    w->n = c->n;
    w->failed = finished - c->n;
    w->mean = ratio(c->sum, c->n);
    w->std = c->n >= 2 ? sqrt(c->dev2 / (double)(c->n - 1)) : NAN;
    w->truth = ratio(c->truth_sum, c->ntruth);
    w->bias = ratio(c->err_sum, c->ntruth);
    w->bias_rel = isfinite(w->truth) && w->truth != 0 ? w->bias / fabs(w->truth) : NAN;
    w->rmse = c->ntruth ? sqrt(c->err_sq_sum / (double)c->ntruth) : NAN;
    w->coverage = ratio((double)c->hits, c->ncov);
    w->coverage_colored = ratio((double)c->hits_colored, c->ncov_colored);
    w->mean_std_error = ratio(c->se_sum, c->nse);
    w->mean_std_error_colored = ratio(c->se_colored_sum, c->nse_colored);
  }
  *rows_out = rows;
  *nrows_out = na;
  rows = NULL;
cleanup:
  free(rows);
  free(a);
  return st;
}

/* ---------------------------------------------------------- wire encoding */

static void put(ds_buf *b, const void *p, size_t n) { ds_buf_add(b, p, n); }
static void put_u64(ds_buf *b, uint64_t v) { put(b, &v, sizeof v); }
static void put_f64(ds_buf *b, double v) { put(b, &v, sizeof v); }
static void put_str(ds_buf *b, const char *s) {
  uint64_t n = s ? strlen(s) : 0;
  put_u64(b, n);
  if (n) put(b, s, n);
}

static int get(dsl_reader *rd, void *p, size_t n) {
  if (rd->pos + n > rd->len) return 0;
  memcpy(p, rd->data + rd->pos, n);
  rd->pos += n;
  return 1;
}
static int get_u64(dsl_reader *rd, uint64_t *v) { return get(rd, v, sizeof *v); }
static int get_f64(dsl_reader *rd, double *v) { return get(rd, v, sizeof *v); }
/* A string into a fixed buffer (truncated to fit) or, with size 0, a new
** malloc'ed copy in *heap. */
static int get_str(dsl_reader *rd, char *fixed, size_t size, char **heap) {
  uint64_t n;
  if (!get_u64(rd, &n) || rd->pos + n > rd->len) return 0;
  if (heap) {
    *heap = NULL;
    if (n) {
      *heap = malloc(n + 1);
      if (!*heap) return 0;
      memcpy(*heap, rd->data + rd->pos, n);
      (*heap)[n] = '\0';
    }
  } else {
    size_t k = n < size - 1 ? n : size - 1;
    memcpy(fixed, rd->data + rd->pos, k);
    fixed[k] = '\0';
  }
  rd->pos += n;
  return 1;
}

/* Doubles travel as raw IEEE bytes: rank 0 must store exactly the bits the
** computing rank produced (the ranks share one architecture under mpirun). */
void dsl_wire_put_run(ds_buf *b, size_t run, size_t ninputs, const double *inputs, size_t nestimators,
                      const dsl_run_estimate *est, double seconds) {
  put_u64(b, run);
  put_f64(b, seconds);
  for (size_t i = 0; i < ninputs; i++) put_f64(b, inputs[i]);
  for (size_t e = 0; e < nestimators; e++) {
    const dsl_run_estimate *re = &est[e];
    put_u64(b, (uint64_t)re->status);
    put_str(b, re->reason);
    put_u64(b, re->nparams);
    for (size_t p = 0; p < re->nparams; p++) {
      const sid_param *sp = &re->param[p];
      put_str(b, sp->name);
      put_str(b, sp->regressor);
      put_f64(b, sp->value);
      put_f64(b, sp->std_error);
      put_f64(b, sp->std_error_colored);
      put_f64(b, sp->crb);
      put_f64(b, sp->truth);
    }
    put_u64(b, re->nsamples);
    put_f64(b, re->fit_error);
    put_f64(b, re->r2);
    put_u64(b, (uint64_t)(int64_t)re->converged);
    put_u64(b, (uint64_t)(int64_t)re->iterations);
  }
}

int dsl_wire_get_run(dsl_reader *rd, size_t *run, size_t ninputs, double *inputs, size_t nestimators,
                     dsl_run_estimate *est, double *seconds) {
  uint64_t u;
  memset(est, 0, nestimators * sizeof *est);
  if (!get_u64(rd, &u)) return 0;
  *run = (size_t)u;
  if (!get_f64(rd, seconds)) return 0;
  for (size_t i = 0; i < ninputs; i++)
    if (!get_f64(rd, &inputs[i])) return 0;
  for (size_t e = 0; e < nestimators; e++) {
    dsl_run_estimate *re = &est[e];
    if (!get_u64(rd, &u)) return 0;
    re->status = (ds_status)u;
    if (!get_str(rd, NULL, 0, &re->reason)) return 0;
    if (!get_u64(rd, &u) || u > SID_MAX_PARAMS) return 0;
    re->nparams = (size_t)u;
    re->param = calloc(re->nparams ? re->nparams : 1, sizeof *re->param);
    if (!re->param) return 0;
    for (size_t p = 0; p < re->nparams; p++) {
      sid_param *sp = &re->param[p];
      if (!get_str(rd, sp->name, sizeof sp->name, NULL) || !get_str(rd, sp->regressor, sizeof sp->regressor, NULL) ||
          !get_f64(rd, &sp->value) || !get_f64(rd, &sp->std_error) || !get_f64(rd, &sp->std_error_colored) ||
          !get_f64(rd, &sp->crb) || !get_f64(rd, &sp->truth))
        return 0;
    }
    if (!get_u64(rd, &u)) return 0;
    re->nsamples = (size_t)u;
    if (!get_f64(rd, &re->fit_error) || !get_f64(rd, &re->r2)) return 0;
    if (!get_u64(rd, &u)) return 0;
    re->converged = (int)(int64_t)u;
    if (!get_u64(rd, &u)) return 0;
    re->iterations = (int)(int64_t)u;
  }
  return 1;
}

void dsl_wire_put_u64(ds_buf *b, uint64_t v) { put_u64(b, v); }
int dsl_wire_get_u64(dsl_reader *rd, uint64_t *v) { return get_u64(rd, v); }
