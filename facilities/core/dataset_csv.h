/*
** dataset_csv.h — data sets to and from CSV files (documented for users in
** docs/reference/data.md):
**
**   # dynstab data set
**   # facility = "TDT"
**   # truth.Cmq = -0.025
**   t [s],alpha [rad],qhat,Cm
**   0,0.069813170079773182,0,-0.011868238913561441
**   ...
**
** Metadata: '#' lines before the header of the form `# key = value`; a value
** in double quotes is text (\" \\ \n escapes), a bare value is a number when
** it parses as one entirely, text otherwise. Other '#' lines are comments.
**
** Header: one field per channel, `name`, `name [unit]` or `name (unit)`
** (a field may be double-quoted, as spreadsheets write them); the channel
** is named by the text before its unit. A UTF-8 byte-order mark is skipped;
** line ends may be LF, CRLF or CR alone; the delimiter (',', ';' or tab) is
** detected from the header unless named. Then one row per sample, one number
** per channel. Blank lines are ignored.
**
** The time column is the one named by the options, or else the one called
** "t", or else the one called "time" in any case (any unit: "Time (s)"); it
** becomes channel "t" and must increase strictly. Units are converted to
** SI through units_si.h unless the options say otherwise; a unit that
** cannot be converted is refused naming channel and unit. An empty cell or
** NaN is an error naming line and column, unless the options drop such rows
** or interpolate such samples (the counts go into metadata
** load.dropped_rows / load.interpolated_samples).
**
** Saving writes every value with %.17g, so a save/load round trip is
** bit-exact; the file is written to a temporary name in the same folder and
** renamed, so a failure never leaves half a file. Loading reports the first
** problem as "file:line:column: expected ..., found ...". Parsing is linear
** in the size of the file (a 100,000-column header included).
*/
#ifndef DS_DATASET_CSV_H
#define DS_DATASET_CSV_H

#include "dataset.h"
#include "ds_status.h"

typedef enum ds_csv_missing {
  DS_CSV_MISSING_ERROR = 0,   /* an empty cell or NaN is an error (default) */
  DS_CSV_MISSING_DROP,        /* rows with one are dropped */
  DS_CSV_MISSING_INTERPOLATE  /* such samples are interpolated linearly in time */
} ds_csv_missing;

typedef struct ds_csv_options {
  char delimiter;        /* loading: 0 (default) detects ',', ';' or '\t' from the header;
                         ** saving: 0 or ',' writes commas */
  int require_time;      /* 1 (default): a strictly increasing time column is required */
  const char *time_name; /* the time column's name in the header; NULL: t, time or Time, any case */
  int convert_units;     /* 1 (default): units converted to SI, or the file refused */
  ds_csv_missing missing;
} ds_csv_options;

void ds_csv_defaults(ds_csv_options *o);

/* Parses a whole file; NULL with err (DS_EIO: cannot read; DS_EPARSE:
** malformed, message "path:line:col: ..."). */
ds_dataset *ds_csv_load(const char *path, const ds_csv_options *opt, ds_error *err);
/* Parses text already in memory; `name` stands for the file in messages. */
ds_dataset *ds_csv_parse(const char *text, size_t size, const char *name, const ds_csv_options *opt,
                         ds_error *err);

/* Writes ds (all channels, all metadata) to path via a temporary file and
** rename. Channel names and units must not contain the delimiter, '[', ']'
** or line breaks (DS_EINVAL naming the channel). */
ds_status ds_csv_save(const ds_dataset *ds, const char *path, const ds_csv_options *opt, ds_error *err);

#endif
