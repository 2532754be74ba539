/*
** atomic_file.h — the one way dynstab writes a file: into a temporary file
** beside the target (mkstemp, so two writers never share a name), flushed
** and synced, then renamed over the target. A failure at any step removes
** the temporary and leaves the target as it was: never a partial file.
** Used by data sets (CSV), plots and reports (SVG, HTML) and design files.
*/
#ifndef DS_ATOMIC_FILE_H
#define DS_ATOMIC_FILE_H

#include <stddef.h>
#include <stdio.h>

#include "ds_status.h"

typedef struct ds_atomic_file {
  FILE *fp;          /* write here between open and commit */
  char *tmp;         /* the temporary's name */
  const char *path;  /* the target (not copied: must outlive the writer) */
} ds_atomic_file;

/* Opens a temporary beside `path` (mode 0644, a 64 KiB buffer). */
ds_status ds_atomic_open(ds_atomic_file *af, const char *path, ds_error *err);
/* Checks every write, syncs and renames over the target; on failure removes
** the temporary. Always releases af. */
ds_status ds_atomic_commit(ds_atomic_file *af, ds_error *err);
/* Gives up: closes and removes the temporary. */
void ds_atomic_abort(ds_atomic_file *af);

/* The whole of data[0..n) written to path atomically. */
ds_status ds_write_file_atomic(const char *path, const void *data, size_t n, ds_error *err);

#endif
