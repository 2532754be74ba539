/*
** stepwise.c — stepwise regression by partial F and PSE (stepwise.h).
** The candidate matrix is built once; each trial fit gathers its columns
** and runs sid_ls_fit without the colour correction (only the final model
** needs it), so a step costs one QR per candidate.
*/
#include "stepwise.h"

#include <assert.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formula.h"

void sid_stepwise_defaults(sid_stepwise_options *o) {
  o->f_in = 4.0;
  o->f_out = 4.0;
  sid_regression_defaults(&o->reg);
}

typedef struct text {
  char *s;
  size_t len, cap;
} text;

static void put(text *t, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  char line[1024];
  int n = vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  if (n < 0) return;
  if ((size_t)n >= sizeof line) n = sizeof line - 1;
  if (t->len + (size_t)n + 1 > t->cap) {
    size_t cap = (t->cap ? 2 * t->cap : 1024) + (size_t)n;
    char *g = realloc(t->s, cap);
    if (!g) return;   /* the trace is informative; a lost line is not fatal */
    t->s = g;
    t->cap = cap;
  }
  memcpy(t->s + t->len, line, (size_t)n + 1);
  t->len += (size_t)n;
}

typedef struct problem {
  const double *X, *y;
  size_t n, p;
  const size_t *rs;
  size_t nruns;
  int intercept;
  double *Xs;                  /* n × p scratch for gathered columns */
  sid_regression_options opt;
} problem;

/* Fit of the columns flagged in `in`; partial F of each (θ²/var θ) into f. */
static ds_status fit(problem *pb, const int *in, double *f, double *sse, size_t *k, ds_error *err) {
  size_t cols[SID_FORMULA_MAX_TERMS], m = 0;
  for (size_t j = 0; j < pb->p; j++)
    if (in[j]) cols[m++] = j;
  *k = m;
  if (m == 0) {               /* no terms: the residual is the response itself */
    double s = 0;
    for (size_t i = 0; i < pb->n; i++) s += pb->y[i] * pb->y[i];
    *sse = s;
    return DS_OK;
  }
  for (size_t c = 0; c < m; c++) memcpy(pb->Xs + c * pb->n, pb->X + cols[c] * pb->n, pb->n * sizeof(double));
  sid_ls_result res;
  ds_status st = sid_ls_fit(pb->Xs, pb->y, pb->n, m, pb->rs, pb->nruns, pb->intercept, NULL, &pb->opt, &res, err);
  if (st) return st;
  *sse = res.sse;
  for (size_t c = 0; c < m; c++) {
    double v = res.cov[c * m + c];
    f[cols[c]] = v > 0 ? res.theta[c] * res.theta[c] / v : HUGE_VAL;
  }
  sid_ls_result_free(&res);
  return DS_OK;
}

static void model_text(const sid_formula *fo, const int *in, size_t p, char *buf, size_t size) {
  size_t used = (size_t)snprintf(buf, size, "%s ~ ", sid_formula_response(fo));
  int first = 1;
  if (!sid_formula_has_intercept(fo)) used += (size_t)snprintf(buf + used, used < size ? size - used : 0, "0");
  else {
    used += (size_t)snprintf(buf + used, used < size ? size - used : 0, "1");
  }
  first = 0;
  for (size_t j = 0; j < p; j++) {
    if (!in[j] || sid_formula_term_is_intercept(fo, j)) continue;
    used += (size_t)snprintf(buf + used, used < size ? size - used : 0, "%s%s", first ? "" : " + ",
                             sid_formula_term_label(fo, j));
  }
}

ds_status sid_stepwise(const ds_dataset *const *runs, size_t nruns, const char *formula,
                       const sid_stepwise_options *opt, sid_estimate *e, char **trace, ds_error *err) {
  assert((runs || nruns == 0) && formula && e);
  sid_stepwise_options defaults;
  if (!opt) {
    sid_stepwise_defaults(&defaults);
    opt = &defaults;
  }
  if (trace) *trace = NULL;
  sid_formula *fo = sid_formula_parse(formula, err);
  if (!fo) return err ? err->status : DS_EINVAL;
  problem pb = { 0 };
  size_t *rs = NULL;
  double *X = NULL, *y = NULL;
  text tr = { 0 };
  ds_status st = sid_regression_matrix(fo, runs, nruns, &X, &y, &rs, &pb.n, err);
  if (st) goto done;
  pb.X = X;
  pb.y = y;
  pb.p = sid_formula_nterms(fo);
  pb.rs = rs;
  pb.nruns = nruns;
  pb.intercept = sid_formula_has_intercept(fo);
  pb.opt = opt->reg;
  pb.opt.colored_bounds = 0;
  pb.Xs = malloc(pb.n * pb.p * sizeof *pb.Xs);
  if (!pb.Xs) {
    st = ds_fail(err, DS_ENOMEM, "out of memory in stepwise regression");
    goto done;
  }
  size_t p = pb.p, n = pb.n;
  double ybar = 0, sst = 0;
  for (size_t i = 0; i < n; i++) ybar += y[i];
  ybar /= (double)n;
  for (size_t i = 0; i < n; i++) sst += (y[i] - ybar) * (y[i] - ybar);
  double s2max = sst / (double)n;
  int in[SID_FORMULA_MAX_TERMS] = { 0 };
  double f[SID_FORMULA_MAX_TERMS], ftry[SID_FORMULA_MAX_TERMS];
  if (pb.intercept) in[0] = 1;
  double sse;
  size_t k;
  st = fit(&pb, in, f, &sse, &k, err);
  if (st) goto done;
  double pse = sse / (double)n + s2max * (double)k / (double)n;
  char model[1024];
  put(&tr, "stepwise regression of %s: %zu candidate terms, %zu samples; F to enter %g, F to stay %g\n",
      sid_formula_response(fo), p - (size_t)pb.intercept, n, opt->f_in, opt->f_out);
  put(&tr, "  step  action                        partial F        R2         PSE  model\n");
  model_text(fo, in, p, model, sizeof model);
  put(&tr, "  %4d  %-28s  %9s  %8.5f  %10.4g  %s\n", 0, "start", "-", sst > 0 ? 1 - sse / sst : NAN, pse, model);
  int step = 0, max_steps = 4 * (int)p + 10;
  for (;;) {
    if (++step > max_steps) {
      put(&tr, "  stopped after %d steps (the selection cycles)\n", max_steps);
      break;
    }
    /* forward */
    size_t best = p;
    double bestf = 0, best_sse = 0;
    for (size_t j = 0; j < p; j++) {
      if (in[j]) continue;
      in[j] = 1;
      double s;
      size_t kk;
      ds_error trial;
      ds_status ts = fit(&pb, in, ftry, &s, &kk, &trial);
      in[j] = 0;
      if (ts) continue;   /* a candidate collinear with the model cannot enter */
      if (ftry[j] > bestf) {
        bestf = ftry[j];
        best = j;
        best_sse = s;
      }
    }
    int changed = 0;
    if (best < p && bestf > opt->f_in) {
      double pse_new = best_sse / (double)n + s2max * (double)(k + 1) / (double)n;
      if (pse_new < pse) {
        in[best] = 1;
        st = fit(&pb, in, f, &sse, &k, err);
        if (st) goto done;
        pse = sse / (double)n + s2max * (double)k / (double)n;
        char what[160];
        snprintf(what, sizeof what, "add %s", sid_formula_term_label(fo, best));
        model_text(fo, in, p, model, sizeof model);
        put(&tr, "  %4d  %-28s  %9.4g  %8.5f  %10.4g  %s\n", step, what, bestf, sst > 0 ? 1 - sse / sst : NAN, pse,
            model);
        changed = 1;
      } else {
        put(&tr, "  %4d  %-28s  %9.4g  (PSE would rise from %.4g to %.4g: stop)\n", step, "not adding", bestf, pse,
            pse_new);
      }
    }
    /* backward */
    size_t worst = p;
    double worstf = HUGE_VAL;
    for (size_t j = 0; j < p; j++)
      if (in[j] && !sid_formula_term_is_intercept(fo, j) && f[j] < worstf) worstf = f[j], worst = j;
    if (worst < p && worstf < opt->f_out) {
      in[worst] = 0;
      st = fit(&pb, in, f, &sse, &k, err);
      if (st) goto done;
      pse = sse / (double)n + s2max * (double)k / (double)n;
      char what[160];
      snprintf(what, sizeof what, "remove %s", sid_formula_term_label(fo, worst));
      model_text(fo, in, p, model, sizeof model);
      put(&tr, "  %4d  %-28s  %9.4g  %8.5f  %10.4g  %s\n", step, what, worstf, sst > 0 ? 1 - sse / sst : NAN, pse,
          model);
      changed = 1;
    }
    if (!changed) break;
  }
  /* the candidates left out, with the partial F each would have */
  put(&tr, "  candidates not selected:");
  int any = 0;
  for (size_t j = 0; j < p; j++) {
    if (in[j]) continue;
    in[j] = 1;
    double s;
    size_t kk;
    ds_error trial;
    int ok = fit(&pb, in, ftry, &s, &kk, &trial) == DS_OK;
    in[j] = 0;
    if (ok)
      put(&tr, " %s (F %.3g)", sid_formula_term_label(fo, j), ftry[j]);
    else
      put(&tr, " %s (collinear)", sid_formula_term_label(fo, j));
    any = 1;
  }
  put(&tr, any ? "\n" : " none\n");
  model_text(fo, in, p, model, sizeof model);
  put(&tr, "  selected: %s\n", model);
  if (k == 0) {
    st = ds_fail(err, DS_EINVAL, "stepwise regression selected no terms (formula '%s' has no intercept)", formula);
    goto done;
  }
  st = sid_regression(runs, nruns, model, &opt->reg, e, err);
  if (!st) snprintf(e->method, sizeof e->method, "stepwise");
done:
  if (trace && !st)
    *trace = tr.s;
  else
    free(tr.s);
  free(pb.Xs);
  free(X);
  free(y);
  free(rs);
  sid_formula_free(fo);
  return st;
}
