/*
** estimate.c — the estimate record shared by every estimator (estimate.h).
*/
#include "estimate.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "record_keys.h"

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
  assert(e && name && e->nparams <= SID_MAX_PARAMS);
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

/* old spelling → current name → the facility's truth key */
static const struct {
  const char *old_name, *name, *truth_key;
} renamed[] = {
  { "friction.viscous", "friction_viscous", DS_KEY_TRUTH_FRICTION_VISCOUS },
  { "friction.coulomb", "friction_coulomb", DS_KEY_TRUTH_FRICTION_COULOMB },
};
enum { NRENAMED = sizeof renamed / sizeof renamed[0] };

const char *sid_param_renamed(const char *old_name) {
  for (size_t i = 0; i < NRENAMED; i++)
    if (strcmp(renamed[i].old_name, old_name) == 0) return renamed[i].name;
  return NULL;
}

sid_param *sid_estimate_find(sid_estimate *e, const char *name) {
  const char *now = sid_param_renamed(name);
  for (size_t i = 0; i < e->nparams; i++)
    if (strcmp(e->param[i].name, name) == 0 || (now && strcmp(e->param[i].name, now) == 0)) return &e->param[i];
  return NULL;
}

int sid_param_truth(const ds_dataset *ds, const char *name, double *value) {
  char key[DS_NAME_MAX + 8];
  snprintf(key, sizeof key, DS_KEY_TRUTH_PREFIX "%s", name);
  if (ds_dataset_get_number(ds, key, value)) return 1;
  for (size_t k = 0; k < NRENAMED; k++)
    if (strcmp(renamed[k].name, name) == 0 && ds_dataset_get_number(ds, renamed[k].truth_key, value)) return 1;
  return 0;
}

void sid_estimate_set_truth(sid_estimate *e, const ds_dataset *ds) {
  for (size_t i = 0; i < e->nparams; i++) {
    double v;
    if (sid_param_truth(ds, e->param[i].name, &v)) e->param[i].truth = v;
  }
}
