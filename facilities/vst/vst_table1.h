/*
** vst_table1.h — the Vertical Spin Tunnel's record layout, the source
** paper's Table 1, and its CSV form (data.save / data.load with
** format = "vst"; docs/vst.md, docs/reference/data.md):
**
**   t (s) RX RY RZ (deg) TX TY TZ (ft) RPM (rpm) V (ft/s) Q (psf)
**   T Tdew (degF) Pa (psf)
**
** RX RY RZ: the X-Y-Z (1-2-3) sequence from the tunnel frame T (X_T down)
** to body axes; TX TY TZ: the nose in T; V: the measured airspeed; Q: the
** probe's dynamic pressure. Values are stored in these engineering units,
** labelled per channel; any further channels (the simulation's truth) follow.
**
** Saving in the "vst" format writes the Table-1 channels first, in this
** order, then the rest, through the data-set CSV writer (atomic, exact);
** a data set without the Table-1 channels is refused, naming the missing
** ones (Tdew may be absent: dry air). Loading reads any data-set CSV and
** gives the Table-1 channels whose header carries no unit (a measured file
** written without units) their Table-1 unit, so the reduction can convert
** them (the CSV reader converts only the units written in the file).
** (Named vst_table1, not vst_record, so as not to be shadowed by the test
** helper tests/c/vst_record.h.)
*/
#ifndef DS_VST_TABLE1_H
#define DS_VST_TABLE1_H

#include "dataset.h"
#include "ds_status.h"

enum { VST_T = 0, VST_RX, VST_RY, VST_RZ, VST_TX, VST_TY, VST_TZ, VST_RPM, VST_V, VST_Q, VST_TEMP, VST_TDEW, VST_PA,
       VST_TABLE1_COUNT };
extern const char *const ds_vst_table1_names[VST_TABLE1_COUNT];
extern const char *const ds_vst_table1_units[VST_TABLE1_COUNT];

/* DS_OK when every Table-1 channel (Tdew optional) is present; else
** DS_ENOTFOUND listing the missing ones. */
ds_status ds_vst_record_check(const ds_dataset *ds, ds_error *err);
/* The data.load / ds:save hooks of format "vst" (stdlib/l_data.c):
** after loading, unit-less Table-1 columns get their Table-1 unit (values
** untouched); before saving, *out is a copy of ds with the Table-1
** channels first (DS_ENOTFOUND, nothing made, when they are missing). */
ds_status ds_vst_table1_after_load(ds_dataset *ds, ds_error *err);
ds_status ds_vst_table1_before_save(const ds_dataset *ds, ds_dataset **out, ds_error *err);

/* Writes ds in the Table-1 layout (see above) to path; delimiter ',' or '\t'. */
ds_status ds_vst_record_save(const ds_dataset *ds, const char *path, char delimiter, ds_error *err);
/* Reads path (delimiter ',' or '\t', require_time as the CSV reader's
** option) and labels unit-less Table-1 channels; NULL with err on failure. */
ds_dataset *ds_vst_record_load(const char *path, char delimiter, int require_time, ds_error *err);

#endif
