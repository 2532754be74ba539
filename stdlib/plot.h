/*
** plot.h — dynstab's plotting engine: figures built from plain numbers and
** rendered as clean, self-contained SVG (no scripts, no external fonts, no
** ids, so any number of figures can be inlined into one HTML page).
**
** A figure has a title, a size in CSS pixels and one to three panels stacked
** vertically that share the x range when asked to. A panel has an x axis, a
** y axis (linear or log) and an optional right-hand y2 axis, and holds
** series: lines, points, rectangles (bars, histogram bins), vertical and
** horizontal reference lines, error bars and at most one heat map (drawn
** with contour lines and a colour bar). Ranges, ticks (Heckbert's nice
** numbers), the legend and the colours are worked out at render time, so
** series can be added in any order. Data are copied in: the caller's arrays
** may go away after each call.
**
** The figure kinds dynstab reports use (time histories, smoothing fit and
** residual, spectra with the Wiener cutoff, histograms with the truth and a
** normal fit, scatter, grouped bars, Pareto of effects, response surfaces)
** are builders on top of that model, near the end of this header.
**
** Plain C (no lua.h). Errors come back as ds_status with a message; the
** engine never prints and never exits. docs/plotting.md says why this is our
** own small writer rather than PLplot's SVG driver.
*/
#ifndef DSL_PLOT_H
#define DSL_PLOT_H

#include <stddef.h>

#include "ds_status.h"
#include "text_buf.h"

/* ------------------------------------------------------------ text buffer */

/* Figures and reports are built in a ds_buf (text_buf.h); these two add
** what SVG and HTML need. */
/* Appends s with & < > " ' escaped, and control characters other than tab
** and newline dropped (XML 1.0 forbids them), so any user text is safe in an
** SVG or HTML element or attribute. */
void plot_buf_xml(ds_buf *b, const char *s);
/* Appends a coordinate with one decimal (locale independent, never "nan"). */
void plot_buf_coord(ds_buf *b, double v);

/* Writes data[0..n) to path through a temporary file and a rename. */
ds_status plot_write_file(const char *path, const char *data, size_t n, ds_error *err);

/* ------------------------------------------------------------ nice ticks */

enum { PLOT_MAX_TICKS = 64 };

typedef struct plot_ticks {
  double lo, hi;                  /* the axis range (widened to ticks when loose) */
  size_t n;
  double v[PLOT_MAX_TICKS];
  int decimals;                   /* digits after the point in the labels */
  int exponent;                   /* labels are v / 10^exponent (0: none) */
} plot_ticks;

/* Heckbert's "nice numbers" labelling of [lo, hi] with about `target`
** ticks; `loose` widens the range to the outer ticks. A degenerate range
** (lo == hi) is widened around the value. */
void plot_nice_ticks(double lo, double hi, int target, int loose, plot_ticks *t);
/* Decades (and a stride of decades for wide ranges) for a log axis, lo > 0. */
void plot_log_ticks(double lo, double hi, plot_ticks *t);
/* The label of tick value v in t's style ("0.25", "-3", "1.5" with a
** separate x10^k exponent). */
void plot_tick_label(const plot_ticks *t, double v, char *buf, size_t size);

/* ---------------------------------------------------------------- figures */

typedef struct plot_figure plot_figure;

typedef enum plot_kind {
  PLOT_LINE,        /* polyline through (x, y); NaN breaks the line */
  PLOT_POINTS,      /* markers at (x, y) */
  PLOT_RECTS,       /* rectangles [x0,x1] x [y0,y1] */
  PLOT_VLINE,       /* vertical line at x[0] across the panel */
  PLOT_HLINE,       /* horizontal line at y[0] across the panel */
  PLOT_ERRORBARS,   /* vertical bars at x from y0 to y1 */
  PLOT_HEATMAP      /* z on a grid, colour map + contours + colour bar */
} plot_kind;

enum { PLOT_SOLID = 0, PLOT_DASHED = 1, PLOT_DOTTED = 2 };
enum { PLOT_CIRCLE = 0, PLOT_SQUARE = 1, PLOT_DIAMOND = 2, PLOT_TRIANGLE = 3 };

/* A series handle: style fields may be changed after creation. */
typedef struct plot_series {
  plot_kind kind;
  char *label;                /* legend text; NULL: not in the legend */
  char color[24];             /* "" = next colour of the palette */
  int dash;                   /* PLOT_SOLID, PLOT_DASHED, PLOT_DOTTED */
  double width;               /* stroke width, px */
  double opacity;             /* fill/stroke opacity, 0..1 */
  int marker;                 /* PLOT_CIRCLE ... for PLOT_POINTS */
  double marker_size;         /* radius, px */
  int y2;                     /* plotted against the right-hand axis */
  size_t n;
  double *x, *y;              /* LINE, POINTS, VLINE (x), HLINE (y), ERRORBARS (x) */
  double *x0, *x1, *y0, *y1;  /* RECTS; ERRORBARS use y0, y1 */
  size_t nx, ny;              /* HEATMAP: z[j*nx + i] at (x[i], y[j]) */
  double *z;
  int contours;               /* HEATMAP: number of contour levels (0: none) */
} plot_series;

enum { PLOT_MAX_PANELS = 3 };

/* A new figure with one panel. width/height in px (<= 0: 720 x 440).
** NULL when out of memory. */
plot_figure *plot_new(const char *title, double width, double height);
void plot_free(plot_figure *f);

/* Adds a panel below the others; weight is its share of the height.
** Returns its index, or -1 when there are already PLOT_MAX_PANELS. */
int plot_add_panel(plot_figure *f, double weight);
int plot_panel_count(const plot_figure *f);
/* Panels share one x range (time histories, fit + residual). */
void plot_share_x(plot_figure *f, int share);

const char *plot_title(const plot_figure *f);
void plot_set_title(plot_figure *f, const char *title);
void plot_size(const plot_figure *f, double *width, double *height);
/* A word for __tostring ("histogram", "time history"). */
void plot_set_kind(plot_figure *f, const char *kind);
const char *plot_kind_name(const plot_figure *f);

void plot_set_xlabel(plot_figure *f, int panel, const char *label);
void plot_set_ylabel(plot_figure *f, int panel, const char *label);
void plot_set_y2label(plot_figure *f, int panel, const char *label);
void plot_set_xlim(plot_figure *f, int panel, double lo, double hi);
void plot_set_ylim(plot_figure *f, int panel, double lo, double hi);
void plot_set_y2lim(plot_figure *f, int panel, double lo, double hi);
void plot_set_ylog(plot_figure *f, int panel, int log);
/* A categorical x axis: category i is centred at x = i (0-based). */
void plot_set_categories(plot_figure *f, int panel, const char *const *names, size_t n);
/* Show a legend for the panel (on by default when a series has a label). */
void plot_set_legend(plot_figure *f, int panel, int show);

/* Series constructors: the arrays are copied. They return the new series or
** NULL when out of memory or `panel` is out of range (the figure records
** the failure and plot_svg reports it). */
plot_series *plot_line(plot_figure *f, int panel, const double *x, const double *y, size_t n, const char *label);
plot_series *plot_points(plot_figure *f, int panel, const double *x, const double *y, size_t n, const char *label);
plot_series *plot_rects(plot_figure *f, int panel, const double *x0, const double *x1, const double *y0,
                        const double *y1, size_t n, const char *label);
plot_series *plot_vline(plot_figure *f, int panel, double x, const char *label);
plot_series *plot_hline(plot_figure *f, int panel, double y, const char *label);
plot_series *plot_errorbars(plot_figure *f, int panel, const double *x, const double *lo, const double *hi, size_t n);
/* z is ny rows of nx values (row j at y[j]); x and y increasing. */
plot_series *plot_heatmap(plot_figure *f, int panel, const double *x, size_t nx, const double *y, size_t ny,
                          const double *z, const char *label, int contours);

/* Renders the figure. The SVG has a viewBox, a <title>, real <text> for
** every label, and class names on the groups a test or a stylesheet may
** look for: "title", "axis x", "axis y", "axis y2", "tick", "xlabel",
** "ylabel", "legend", "series line|points|rects|vline|hline|errorbars|
** heatmap", "contour", "colorbar". `xml_decl` adds the <?xml?> line a
** stand-alone .svg file wants. Fails on empty or non-finite ranges (e.g. a
** log axis with no positive value) and after an allocation failure. */
ds_status plot_svg(const plot_figure *f, int xml_decl, ds_buf *out, ds_error *err);
/* Renders and writes an .svg file (temporary file + rename). */
ds_status plot_save(const plot_figure *f, const char *path, ds_error *err);

/* ------------------------------------------------------------ the kinds */

/* A channel of a time history: its samples and legend name. */
typedef struct plot_channel {
  const char *name;
  const double *y;
} plot_channel;

/* Time histories: channels[0..nch) against t in the top panel and, when
** nch2 > 0, channels2 in a second panel sharing the time axis. */
ds_status plot_time_history(plot_figure *f, const double *t, size_t n, const plot_channel *ch, size_t nch,
                            const plot_channel *ch2, size_t nch2, ds_error *err);

/* Smoothing: measured points and the smooth curve on top, the residual
** measured - smoothed in a second panel. Sets the panels' y labels from
** `name` ("alpha", "alpha - smooth"). */
ds_status plot_smoothing(plot_figure *f, const double *t, const double *measured, const double *smoothed,
                         size_t n, const char *name, ds_error *err);

/* Spectrum on a log y axis; cutoff > 0 (or NaN for none) draws the Wiener
** cutoff as a labelled vertical line. Non-positive powers are skipped. */
ds_status plot_spectrum(plot_figure *f, const double *freq, const double *power, size_t n, double cutoff,
                        ds_error *err);

typedef struct plot_hist_opts {
  int bins;            /* <= 0: Freedman-Diaconis (Sturges when IQR = 0) */
  double truth;        /* NaN: no truth line */
  int normal_fit;      /* overlay the normal pdf with the sample mean and sd */
  int density;         /* y is probability density instead of counts */
} plot_hist_opts;

/* Histogram. Non-finite values (failed runs) are left out and counted in
** the legend; none finite is an error. On return *mean and *sd (may be
** NULL) hold the sample mean and standard deviation of the finite values. */
ds_status plot_histogram(plot_figure *f, const double *v, size_t n, const plot_hist_opts *o, double *mean,
                         double *sd, ds_error *err);

/* Scatter of y against x; a reference line y = ref_slope x + ref_intercept
** when has_ref (slope 0 gives a horizontal truth line), and a least-squares
** fit line when fit. */
ds_status plot_scatter(plot_figure *f, const double *x, const double *y, size_t n, const char *label,
                       int has_ref, double ref_slope, double ref_intercept, const char *ref_label, int fit,
                       ds_error *err);

/* Grouped bars: nser series of ncat values, values[s*ncat + c], with
** optional error half-widths err_hw (same layout, NULL for none). */
ds_status plot_bars(plot_figure *f, const char *const *cats, size_t ncat, const char *const *series_names,
                    size_t nser, const double *values, const double *err_hw, ds_error *err);

/* Pareto of effects: bars of |effect| sorted largest first (coloured by
** sign), the cumulative share of the total on the right axis (percent), and
** a dashed significance line when significance > 0 (NaN: none). */
ds_status plot_pareto(plot_figure *f, const char *const *names, const double *effects, size_t n,
                      double significance, int cumulative, ds_error *err);

/* Response surface over two factors: z[j*nx+i] on the grid (x[i], y[j])
** as a heat map with `contours` contour levels, the design points
** (px, py)[0..np) overlaid as markers. */
ds_status plot_surface(plot_figure *f, const double *x, size_t nx, const double *y, size_t ny, const double *z,
                       const char *zlabel, int contours, const double *px, const double *py, size_t np,
                       ds_error *err);

#endif
