/*
** record_keys.c — the record helpers of record_keys.h.
*/
#include "record_keys.h"

#include <assert.h>
#include <stdio.h>

const char *const ds_channel_balance[6] = { "bal_FX", "bal_FY", "bal_FZ", "bal_MX", "bal_MY", "bal_MZ" };
const char *const ds_channel_tare[6] = { "tare_FX", "tare_FY", "tare_FZ", "tare_MX", "tare_MY", "tare_MZ" };

void ds_record_number(ds_record *r, const char *key, double value) {
  assert(r && r->ds && key);
  if (r->status == DS_OK) r->status = ds_dataset_set_number(r->ds, key, value);
}

void ds_record_text(ds_record *r, const char *key, const char *text) {
  assert(r && r->ds && key);
  if (r->status == DS_OK) r->status = ds_dataset_set_text(r->ds, key, text);
}

void ds_record_body(ds_record *r, const ds_body *b) {
  ds_record_number(r, DS_KEY_REFERENCE_LENGTH, b->diameter_m);
  ds_record_number(r, DS_KEY_REFERENCE_AREA, b->area_m2);
  ds_record_number(r, DS_KEY_MASS, b->mass_kg);
  ds_record_number(r, DS_KEY_IYY, b->inertia[1][1]);
  ds_record_number(r, DS_KEY_CG_X, b->cg_m[0]);
  ds_record_number(r, DS_KEY_CG_Y, b->cg_m[1]);
  ds_record_number(r, DS_KEY_CG_Z, b->cg_m[2]);
}

void ds_record_free_body(ds_record *r, const ds_body *b) {
  ds_record_number(r, DS_KEY_MASS, b->mass_kg);
  ds_record_number(r, DS_KEY_DIAMETER, b->diameter_m);
  ds_record_number(r, DS_KEY_AREA, b->area_m2);
}

void ds_record_inertia_cg(ds_record *r, const ds_body *b) {
  ds_record_number(r, DS_KEY_IXX, b->inertia[0][0]);
  ds_record_number(r, DS_KEY_IYY, b->inertia[1][1]);
  ds_record_number(r, DS_KEY_IZZ, b->inertia[2][2]);
  ds_record_number(r, DS_KEY_IXY, b->inertia[0][1]);
  ds_record_number(r, DS_KEY_IXZ, b->inertia[0][2]);
  ds_record_number(r, DS_KEY_IYZ, b->inertia[1][2]);
  ds_record_number(r, DS_KEY_CG_X, b->cg_m[0]);
  ds_record_number(r, DS_KEY_CG_Y, b->cg_m[1]);
  ds_record_number(r, DS_KEY_CG_Z, b->cg_m[2]);
}

void ds_record_truth(ds_record *r, const ds_aero *aero) {
  if (!aero) return;
  char key[DS_NAME_MAX];
  size_t n = ds_aero_param_count(aero);
  for (size_t i = 0; i < n; i++) {
    const char *name = ds_aero_param_name(aero, i);
    double v;
    if (!ds_aero_get(aero, name, &v)) continue;
    snprintf(key, sizeof key, DS_KEY_TRUTH_PREFIX "%s", name);
    ds_record_number(r, key, v);
  }
}

ds_status ds_record_done(const ds_record *r, const char *who, ds_error *err) {
  if (r->status == DS_OK) return DS_OK;
  return ds_fail(err, r->status, "%s: could not write the record's metadata (%s)", who, ds_status_string(r->status));
}

ds_status ds_record_need(const ds_dataset *ds, const char *key, double *value, const char *what_has_it, ds_error *err) {
  if (ds_dataset_get_number(ds, key, value)) return DS_OK;
  return ds_fail(err, DS_ENOTFOUND, "the data set lacks the metadata '%s' (%s has it)", key, what_has_it);
}
