/*
** vst_table1.c — Table-1 names and units and the "vst" CSV format
** (vst_table1.h), on top of the data-set CSV reader and writer.
*/
#include "vst_table1.h"

#include <stdio.h>
#include <string.h>

#include "dataset_csv.h"

const char *const ds_vst_table1_names[VST_TABLE1_COUNT] = { "t",  "RX",  "RY", "RZ", "TX",   "TY", "TZ",
                                                            "RPM", "V",  "Q",  "T",  "Tdew", "Pa" };
const char *const ds_vst_table1_units[VST_TABLE1_COUNT] = { "s",   "deg",  "deg", "deg", "ft",   "ft", "ft",
                                                            "rpm", "ft/s", "psf", "degF", "degF", "psf" };

ds_status ds_vst_record_check(const ds_dataset *ds, ds_error *err) {
  char missing[256] = "";
  size_t used = 0, nmiss = 0;
  for (int c = 0; c < VST_TABLE1_COUNT; c++) {
    if (c == VST_TDEW || ds_dataset_find(ds, ds_vst_table1_names[c])) continue;
    used += (size_t)snprintf(missing + used, sizeof missing - used, "%s%s", nmiss ? ", " : "", ds_vst_table1_names[c]);
    nmiss++;
  }
  if (nmiss)
    return ds_fail(err, DS_ENOTFOUND, "not a VST record: Table-1 channel%s %s missing", nmiss > 1 ? "s" : "", missing);
  return DS_OK;
}

ds_status ds_vst_table1_before_save(const ds_dataset *ds, ds_dataset **out, ds_error *err) {
  *out = NULL;
  ds_status st = ds_vst_record_check(ds, err);
  if (st != DS_OK) return st;
  ds_dataset *c = ds_dataset_new(ds->nsamples);
  if (!c) return ds_fail(err, DS_ENOMEM, "out of memory");
  for (int k = 0; k < VST_TABLE1_COUNT; k++) {
    const ds_channel *ch = ds_dataset_find(ds, ds_vst_table1_names[k]);
    if (ch && (st = ds_dataset_add_copy(c, ch->name, ch->unit, ch->values, err)) != DS_OK) goto fail;
  }
  for (size_t i = 0; i < ds->nchannels; i++) {
    const ds_channel *ch = &ds->channels[i];
    int table1 = 0;
    for (int k = 0; k < VST_TABLE1_COUNT; k++) table1 |= strcmp(ch->name, ds_vst_table1_names[k]) == 0;
    if (!table1 && (st = ds_dataset_add_copy(c, ch->name, ch->unit, ch->values, err)) != DS_OK) goto fail;
  }
  if ((st = ds_dataset_copy_meta(c, ds)) != DS_OK) {
    st = ds_fail(err, st, "out of memory copying metadata");
    goto fail;
  }
  *out = c;
  return DS_OK;
fail:
  ds_dataset_free(c);
  return st;
}

ds_status ds_vst_table1_after_load(ds_dataset *ds, ds_error *err) {
  (void)err;
  for (size_t i = 0; i < ds->nchannels; i++) {
    ds_channel *ch = &ds->channels[i];
    if (ch->unit[0]) continue;
    for (int c = 0; c < VST_TABLE1_COUNT; c++)
      if (strcmp(ch->name, ds_vst_table1_names[c]) == 0) snprintf(ch->unit, sizeof ch->unit, "%s", ds_vst_table1_units[c]);
  }
  return DS_OK;
}

ds_status ds_vst_record_save(const ds_dataset *ds, const char *path, char delimiter, ds_error *err) {
  ds_dataset *c = NULL;
  ds_status st = ds_vst_table1_before_save(ds, &c, err);
  if (st != DS_OK) return st;
  ds_csv_options o;
  ds_csv_defaults(&o);
  o.delimiter = delimiter;
  st = ds_csv_save(c, path, &o, err);
  ds_dataset_free(c);
  return st;
}

ds_dataset *ds_vst_record_load(const char *path, char delimiter, int require_time, ds_error *err) {
  ds_csv_options o;
  ds_csv_defaults(&o);
  o.delimiter = delimiter;
  o.require_time = require_time;
  o.convert_units = 0;   /* exactly as written; the caller converts */
  ds_dataset *ds = ds_csv_load(path, &o, err);
  if (!ds) return NULL;
  if (ds_vst_table1_after_load(ds, err) != DS_OK) {
    ds_dataset_free(ds);
    return NULL;
  }
  return ds;
}
