/*
** estimate.c — the estimate record shared by every estimator (estimate.h).
*/
#include "estimate.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void sid_estimate_init(sid_estimate *e, const char *method) {
  memset(e, 0, sizeof *e);
  snprintf(e->method, sizeof e->method, "%s", method);
  e->fit_error = NAN;
  e->r2 = NAN;
  e->f_statistic = NAN;
  e->press = NAN;
  e->pse = NAN;
  e->converged = 1;
}

void sid_estimate_clear(sid_estimate *e) {
  free(e->correlation);
  e->correlation = NULL;
}

sid_param *sid_estimate_add(sid_estimate *e, const char *name) {
  if (e->nparams == SID_MAX_PARAMS) return NULL;
  sid_param *p = &e->param[e->nparams++];
  memset(p, 0, sizeof *p);
  snprintf(p->name, sizeof p->name, "%s", name);
  p->value = NAN;
  p->std_error = NAN;
  p->std_error_colored = NAN;
  p->crb = NAN;
  p->truth = NAN;
  return p;
}

sid_param *sid_estimate_find(sid_estimate *e, const char *name) {
  for (size_t i = 0; i < e->nparams; i++)
    if (strcmp(e->param[i].name, name) == 0) return &e->param[i];
  return NULL;
}

void sid_estimate_set_truth(sid_estimate *e, const ds_dataset *ds) {
  char key[DS_NAME_MAX + 8];
  for (size_t i = 0; i < e->nparams; i++) {
    snprintf(key, sizeof key, "truth.%s", e->param[i].name);
    double v;
    if (ds_dataset_get_number(ds, key, &v)) e->param[i].truth = v;
  }
}
