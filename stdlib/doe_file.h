/*
** doe_file.h — design files, plain C (no Lua): a CSV table with the columns
** run_order, std_order, block, pt_type, then the factors in natural SI
** units, then any responses; and a JSON sidecar `<path>.json` with the
** factor definitions (name, unit, low, high, coding, levels), the design
** type, generators, alpha, seed and the names of the response columns.
**
** Files are written to a temporary name and renamed. Numbers are written
** with the fewest digits that read back to the same double, so a design
** survives save -> load -> save byte for byte. A CSV without a sidecar (a
** design from another tool) is read with every column after the four
** bookkeeping ones taken as a factor (low/high = min/max of the column)
** unless listed as a response. A malformed file is reported with file,
** line and column and what was expected there.
*/
#ifndef DSL_DOE_FILE_H
#define DSL_DOE_FILE_H

#include "doe.h"
#include "ds_status.h"

/* The layouts of the CSV table. Minitab: StdOrder,RunOrder,PtType (or
** CenterPt in a factorial),Blocks,<factors>,<responses>; JMP:
** Pattern,<factors>,<responses>, with no order columns: the rows are the
** run order. Both are written with their rows in run order; the dynstab
** layout keeps the design's own row order. The sidecar is written beside
** each (the other tools ignore it) so that dynstab reads the coding back. */
typedef enum doe_file_layout { DOE_LAYOUT_DYNSTAB, DOE_LAYOUT_MINITAB, DOE_LAYOUT_JMP } doe_file_layout;

ds_status doe_file_save(const doe_design *d, const char *path, ds_error *err);
ds_status doe_file_save_as(const doe_design *d, const char *path, doe_file_layout layout, ds_error *err);
ds_status doe_file_format_as(const doe_design *d, doe_file_layout layout, char **csv, char **json, ds_error *err);

/* The two files' text without writing them (malloc'ed, free() both): for a
** campaign that stores the design with its results and hashes it into the
** spec (dsl_campaign_spec.extra). */
ds_status doe_file_format(const doe_design *d, char **csv, char **json, ds_error *err);

/* Reads any of the three layouts; the header is matched case-insensitively
** and without '_' or spaces (run_order = RunOrder, pt_type = PtType;
** CenterPt stands for pt_type; JMP's Pattern gives the point type, its rows
** the run order and the standard order). Rows keep the file's order.
** responses (may be NULL): names of columns to read as responses when the
** file has no sidecar. *had_sidecar (may be NULL) tells which case it was. */
ds_status doe_file_load(const char *path, const char *const *responses, size_t nresponses,
                        doe_design **out, int *had_sidecar, ds_error *err);

#endif
