/*
** method_output_error.c — output error as an estimator spec (method.h):
** what sid.method.output_error{...} builds and a campaign clones to each
** worker and applies to each run. Plain data: the model kind, whether to fit
** the wind-off tare with the record, and the options (the prior covariance
** copied in, so a clone shares nothing with its original). Tolerances left
** NaN are chosen per run by its models (sid_oe_models_default_tolerances).
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "output_error.h"

typedef struct oe_method {
  sid_method base;
  char kind[32];
  int tare;
  sid_oe_options opt;
  double prior_cov[SID_MAX_PARAMS * SID_MAX_PARAMS];
} oe_method;

static sid_method *oe_clone(const sid_method *m);

static void oe_destroy(sid_method *m) { free(m); }

static ds_status oe_run(const sid_method *mm, const ds_dataset *ds, sid_estimate *e, ds_error *err) {
  const oe_method *m = (const oe_method *)mm;
  sid_oe_model *models[2] = { NULL, NULL };
  size_t n = sid_oe_models_for_dataset(m->kind[0] ? m->kind : NULL, ds, m->tare, models, err);
  if (n == 0) return err->status;
  const ds_dataset *data[2] = { ds, ds };
  sid_oe_options opt = m->opt;
  sid_oe_models_default_tolerances(models, n, &opt.rtol, &opt.atol);
  ds_status st = sid_output_error(models, data, n, &opt, e, NULL, err);
  if (st == DS_OK) sid_oe_pitch_add_condition_variance(ds, e);
  for (size_t i = 0; i < n; i++) sid_oe_model_free(models[i]);
  return st;
}

static void oe_describe(const sid_method *mm, char *buf, size_t size) {
  const oe_method *m = (const oe_method *)mm;
  size_t len = (size_t)snprintf(buf, size, "output_error(%s", m->kind[0] ? m->kind : "auto");
  if (m->opt.nestimate) {
    len += (size_t)snprintf(buf + (len < size ? len : size), len < size ? size - len : 0, "; estimate");
    for (size_t i = 0; i < m->opt.nestimate; i++)
      len += (size_t)snprintf(buf + (len < size ? len : size), len < size ? size - len : 0, " %s",
                              m->opt.estimate[i]);
  }
  const char *g = m->opt.global == SID_OE_GLOBAL_CRS2 ? "; global crs2"
                  : m->opt.global == SID_OE_GLOBAL_MULTISTART ? "; global multistart" : "";
  snprintf(buf + (len < size ? len : size), len < size ? size - len : 0, "%s%s%s)", g,
           m->opt.noise_cov == SID_OE_NOISE_FULL ? "; full R" : "",
           m->tare == 0 ? "; no tare" : "");
}

static const sid_method_ops oe_ops = {
  .name = "output_error",
  .clone = oe_clone,
  .destroy = oe_destroy,
  .run = oe_run,
  .describe = oe_describe,
};

static sid_method *oe_clone(const sid_method *mm) {
  const oe_method *m = (const oe_method *)mm;
  oe_method *c = malloc(sizeof *c);
  if (!c) return NULL;
  memcpy(c, m, sizeof *c);
  if (m->opt.prior_cov) c->opt.prior_cov = c->prior_cov;   /* its own copy, not the original's */
  return &c->base;
}

sid_method *sid_method_output_error_new(const char *kind, int tare, const sid_oe_options *opt,
                                        ds_error *err) {
  oe_method *m = calloc(1, sizeof *m);
  if (!m) {
    ds_fail(err, DS_ENOMEM, "out of memory creating an output-error method");
    return NULL;
  }
  m->base.ops = &oe_ops;
  snprintf(m->kind, sizeof m->kind, "%s", kind ? kind : "");
  m->tare = tare;
  m->opt = *opt;
  if (opt->prior_cov) {
    if (opt->nprior_cov > SID_MAX_PARAMS) {
      free(m);
      ds_fail(err, DS_EINVAL, "the prior covariance is larger than %d × %d", SID_MAX_PARAMS,
              SID_MAX_PARAMS);
      return NULL;
    }
    memcpy(m->prior_cov, opt->prior_cov, opt->nprior_cov * opt->nprior_cov * sizeof(double));
    m->opt.prior_cov = m->prior_cov;
  }
  return &m->base;
}
