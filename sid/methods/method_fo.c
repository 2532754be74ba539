/*
** method_fo.c — the oscillatory-test reductions as estimator specs
** (method.h): sid.method.integration(), sid.method.specific_point() and
** sid.method.decay_envelope(), which a campaign clones to its workers and
** applies to each run's data set. Plain data: the options and the name of
** the moment channel.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fo_methods.h"
#include "method.h"
#include "method_fo.h"

typedef struct fo_method {
  sid_method base;
  int which;            /* SID_FO_INTEGRATION, ... */
  char moment[DS_NAME_MAX];
  int trim;
  double window;
  int coulomb, tare;
  double smooth_cutoff;
} fo_method;

static const char *const names[] = { "integration", "specific_point", "decay_envelope", "fto_regression" };

static sid_method *fo_clone(const sid_method *m) {
  fo_method *c = malloc(sizeof *c);
  if (c) memcpy(c, m, sizeof *c);
  return c ? &c->base : NULL;
}

static void fo_destroy(sid_method *m) { free(m); }

static void opts_of(const fo_method *f, sid_fo_opts *o) {
  sid_fo_opts_default(o);
  o->moment = f->moment;
  o->trim = f->trim;
  o->window = f->window;
  o->coulomb = f->coulomb;
  o->tare = f->tare;
  o->smooth_cutoff = f->smooth_cutoff;
}

static ds_status fo_run(const sid_method *m, const ds_dataset *ds, sid_estimate *e, ds_error *err) {
  const fo_method *f = (const fo_method *)m;
  sid_fo_opts o;
  opts_of(f, &o);
  snprintf(e->method, sizeof e->method, "%s", names[f->which]);
  switch (f->which) {
  case SID_FO_INTEGRATION: return sid_fo_integration(ds, &o, e, err);
  case SID_FO_SPECIFIC_POINT: return sid_fo_specific_point(ds, &o, e, err);
  case SID_FTO_REGRESSION: return sid_fto_regression(ds, &o, e, err);
  default: return sid_fto_decay(ds, &o, e, err);
  }
}

static void fo_describe(const sid_method *m, char *buf, size_t size) {
  const fo_method *f = (const fo_method *)m;
  if (f->which == SID_FO_DECAY)
    snprintf(buf, size, "decay_envelope(coulomb = %s, tare = %s)", f->coulomb ? "true" : "false", f->tare ? "true" : "false");
  else if (f->which == SID_FTO_REGRESSION)
    snprintf(buf, size, "fto_regression(coulomb = %s, tare = %s, smooth_cutoff = %g Hz)", f->coulomb ? "true" : "false",
             f->tare ? "true" : "false", f->smooth_cutoff);
  else if (f->which == SID_FO_SPECIFIC_POINT)
    snprintf(buf, size, "specific_point(moment = \"%s\", window = %g, trim = %s)", f->moment,
             f->window > 0 ? f->window : 0.025, f->trim ? "true" : "false");
  else
    snprintf(buf, size, "integration(moment = \"%s\", trim = %s)", f->moment, f->trim ? "true" : "false");
}

static const sid_method_ops ops_by_kind[4] = {
  { .name = "integration", .clone = fo_clone, .destroy = fo_destroy, .run = fo_run, .describe = fo_describe },
  { .name = "specific_point", .clone = fo_clone, .destroy = fo_destroy, .run = fo_run, .describe = fo_describe },
  { .name = "decay_envelope", .clone = fo_clone, .destroy = fo_destroy, .run = fo_run, .describe = fo_describe },
  { .name = "fto_regression", .clone = fo_clone, .destroy = fo_destroy, .run = fo_run, .describe = fo_describe },
};

sid_method *sid_method_fo_new(int which, const sid_fo_opts *o, ds_error *err) {
  if (which < 0 || which > 3) {
    ds_fail(err, DS_EINVAL, "unknown oscillatory method %d", which);
    return NULL;
  }
  fo_method *f = calloc(1, sizeof *f);
  if (!f) {
    ds_fail(err, DS_ENOMEM, "out of memory creating a method");
    return NULL;
  }
  f->base.ops = &ops_by_kind[which];
  f->which = which;
  sid_fo_opts def;
  if (!o) sid_fo_opts_default(&def), o = &def;
  snprintf(f->moment, sizeof f->moment, "%s", o->moment ? o->moment : "Cm");
  f->trim = o->trim;
  f->window = o->window;
  f->coulomb = o->coulomb;
  f->tare = o->tare;
  f->smooth_cutoff = o->smooth_cutoff;
  return &f->base;
}
