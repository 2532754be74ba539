/*
** report.h — dynstab's report engine: a report is an ordered list of blocks
** (Markdown prose, tables, figures as SVG text, code, printed output,
** errors) plus a reproducibility stamp, rendered as one self-contained
** HTML file (inline CSS and SVG, a Content-Security-Policy that forbids
** every fetch, no scripts, no external fonts) or as Markdown with the
** figures as .svg files beside it.
**
** Prose is CommonMark rendered by libcmark in its safe mode (raw HTML and
** javascript: links are dropped), so a report can be sent on without
** carrying anything active. The stamp always records the date (UTC, or
** SOURCE_DATE_EPOCH when set, for reproducible output), dynstab's version
** and git revision and the library versions; the caller adds seeds and the
** script, whose SHA-256 is recorded.
**
** Plain C (no lua.h); the Lua binding is l_report.c, the literate-script
** driver stdlib/lua/report.lua.
*/
#ifndef DSL_REPORT_H
#define DSL_REPORT_H

#include <stddef.h>

#include "ds_status.h"
#include "plot.h"

typedef struct rpt_report rpt_report;

typedef enum rpt_cell_kind {
  RPT_CELL_EMPTY,
  RPT_CELL_TEXT,
  RPT_CELL_NUMBER,     /* value */
  RPT_CELL_UNCERTAIN   /* value ± unc */
} rpt_cell_kind;

typedef struct rpt_cell {
  rpt_cell_kind kind;
  const char *text;   /* RPT_CELL_TEXT (copied by rpt_table) */
  double value, unc;
} rpt_cell;

enum { RPT_CODE_NOT_RUN = 1 }; /* a chunk after a failed one: shown greyed */

/* NULL when out of memory. */
rpt_report *rpt_new(const char *title);
void rpt_free(rpt_report *r);
const char *rpt_title(const rpt_report *r);
void rpt_set_title(rpt_report *r, const char *title);
size_t rpt_block_count(const rpt_report *r);
size_t rpt_figure_count(const rpt_report *r);

ds_status rpt_text(rpt_report *r, const char *markdown, ds_error *err);
ds_status rpt_code(rpt_report *r, const char *code, const char *lang, int flags, ds_error *err);
ds_status rpt_output(rpt_report *r, const char *text, ds_error *err);
ds_status rpt_error(rpt_report *r, const char *text, ds_error *err);
/* svg must be one <svg> element (an <?xml?> line before it is dropped). */
ds_status rpt_figure(rpt_report *r, const char *svg, const char *caption, ds_error *err);
/* ncol header names and nrow rows of ncol cells, row-major. */
ds_status rpt_table(rpt_report *r, const char *const *header, size_t ncol, const rpt_cell *cells, size_t nrow,
                    const char *caption, ds_error *err);

/* Stamp entries. A seed is shown as given ("campaign" = "2026"); a note is
** any other key/value the caller wants recorded. */
ds_status rpt_stamp_seed(rpt_report *r, const char *name, const char *value, ds_error *err);
ds_status rpt_stamp_note(rpt_report *r, const char *key, const char *value, ds_error *err);
/* Reads the script and records its path and SHA-256. */
ds_status rpt_stamp_script(rpt_report *r, const char *path, ds_error *err);
/* The same for a script already in memory. */
ds_status rpt_stamp_script_text(rpt_report *r, const char *path, const char *text, size_t len, ds_error *err);
/* The recorded hash (64 hex digits) or NULL. */
const char *rpt_script_hash(const rpt_report *r);

/* "-0.02503 ± 0.00041": the uncertainty to two significant digits and the
** value to the same decimal place, in fixed notation for magnitudes from
** 1e-3 to 1e6 however many digits that takes ("-0.1200041 ± 0.0000025"),
** else in engineering notation ("(12.35 ± 0.21)×10⁻⁶"). */
void rpt_format_uncertain(double value, double unc, char *buf, size_t size);
/* A table number: integers as integers, else 4 significant digits (fixed
** notation between 1e-3 and 1e6). */
void rpt_format_number(double value, char *buf, size_t size);

ds_status rpt_render_html(const rpt_report *r, ds_buf *out, ds_error *err);
/* Markdown; figures are referenced as <figure_stem>-fig<N>.svg. */
ds_status rpt_render_markdown(const rpt_report *r, const char *figure_stem, ds_buf *out, ds_error *err);
/* Writes path by its extension: .html/.htm, or .md plus <stem>-fig<N>.svg
** beside it. Every file goes through a temporary name and a rename. */
ds_status rpt_save(const rpt_report *r, const char *path, ds_error *err);

#endif
