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
** Header: one field per channel, `name` or `name [unit]`. Then one row per
** sample, one number per channel. Blank lines are ignored; CRLF accepted.
** A "t" channel (strictly increasing) is required unless the options say
** otherwise. Values are stored as written: the loader converts no units.
**
** Saving writes every value with %.17g, so a save/load round trip is
** bit-exact; the file is written to a temporary name in the same folder and
** renamed, so a failure never leaves half a file. Loading reports the first
** problem as "file:line:column: expected ..., found ...".
*/
#ifndef DS_DATASET_CSV_H
#define DS_DATASET_CSV_H

#include "dataset.h"
#include "ds_status.h"

typedef struct ds_csv_options {
  char delimiter;        /* ',' (default), '\t' or ';' */
  int require_time;      /* 1 (default): a strictly increasing "t" column is required */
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
