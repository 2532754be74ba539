/*
** method_regression.c — equation-error regression as an estimator spec
** (method.h): what sid.method.regression(formula) builds and a campaign
** clones to each worker and applies to each run. Plain data: the formula
** text and the options; the formula is re-parsed per run (microseconds)
** so that a spec shares nothing mutable between threads.
*/
#include <assert.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "formula.h"
#include "regression.h"

typedef struct regression_method {
  sid_method base;
  char *formula;
  sid_regression_options opt;
} regression_method;

static sid_method *regression_clone(const sid_method *m);

static void regression_destroy(sid_method *m) {
  regression_method *r = (regression_method *)m;
  free(r->formula);
  free(r);
}

static ds_status regression_run(const sid_method *m, const ds_dataset *ds, sid_estimate *e, ds_error *err) {
  const regression_method *r = (const regression_method *)m;
  return sid_regression(&ds, 1, r->formula, &r->opt, e, err);
}

static void regression_describe(const sid_method *m, char *buf, size_t size) {
  const regression_method *r = (const regression_method *)m;
  snprintf(buf, size, "regression(\"%s\"%s%s)", r->formula, r->opt.solver == SID_SOLVER_SVD ? ", svd" : "",
           r->opt.colored_bounds ? "" : ", no colour correction");
}

static const sid_method_ops regression_ops = {
  .name = "regression",
  .clone = regression_clone,
  .destroy = regression_destroy,
  .run = regression_run,
  .describe = regression_describe,
};

static regression_method *make(const char *formula, const sid_regression_options *opt) {
  regression_method *r = calloc(1, sizeof *r);
  if (!r) return NULL;
  r->base.ops = &regression_ops;
  r->formula = strdup(formula);
  if (!r->formula) {
    free(r);
    return NULL;
  }
  if (opt)
    r->opt = *opt;
  else
    sid_regression_defaults(&r->opt);
  return r;
}

static sid_method *regression_clone(const sid_method *m) {
  const regression_method *r = (const regression_method *)m;
  regression_method *c = make(r->formula, &r->opt);
  return c ? &c->base : NULL;
}

sid_method *sid_method_regression_new(const char *formula, const sid_regression_options *opt, ds_error *err) {
  assert(formula);
  sid_formula *f = sid_formula_parse(formula, err);
  if (!f) return NULL;
  sid_formula_free(f);
  regression_method *r = make(formula, opt);
  if (!r) {
    ds_fail(err, DS_ENOMEM, "out of memory creating a regression method");
    return NULL;
  }
  return &r->base;
}
