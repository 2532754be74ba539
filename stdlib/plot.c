/*
** plot.c — the plotting engine (plot.h): the figure model, nice ticks, the
** SVG renderer (layout, clipping, decimation, legend, colour bar, contours)
** and the figure kinds reports use. Plain C, no global state: every figure
** is independent, so figures can be built from any thread.
*/
#include "plot.h"

#include "atomic_file.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ================================================================ buffer */

void plot_buf_xml(ds_buf *b, const char *s) {
  if (!s) return;
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    switch (*p) {
    case '&': ds_buf_puts(b, "&amp;"); break;
    case '<': ds_buf_puts(b, "&lt;"); break;
    case '>': ds_buf_puts(b, "&gt;"); break;
    case '"': ds_buf_puts(b, "&quot;"); break;
    case '\'': ds_buf_puts(b, "&#39;"); break;
    default:
      if (*p < 0x20 && *p != '\t' && *p != '\n') break; /* not allowed in XML 1.0 */
      ds_buf_add(b, (const char *)p, 1);
    }
  }
}

/* Coordinates are written by hand with one decimal: printf("%.1f") would
** follow LC_NUMERIC (a script may call os.setlocale) and is the hot spot of
** a 10,000-point figure. */
void plot_buf_coord(ds_buf *b, double v) {
  if (!isfinite(v)) v = 0;
  if (v > 1e9) v = 1e9;
  if (v < -1e9) v = -1e9;
  char tmp[32];
  int i = (int)sizeof tmp;
  long long t = llround(fabs(v) * 10.0);
  int neg = v < 0 && t != 0;
  int frac = (int)(t % 10);
  t /= 10;
  if (frac) {
    tmp[--i] = (char)('0' + frac);
    tmp[--i] = '.';
  }
  do {
    tmp[--i] = (char)('0' + t % 10);
    t /= 10;
  } while (t);
  if (neg) tmp[--i] = '-';
  ds_buf_add(b, tmp + i, sizeof tmp - (size_t)i);
}

ds_status plot_write_file(const char *path, const char *data, size_t n, ds_error *err) {
  return ds_write_file_atomic(path, data, n, err);
}

/* ================================================================= ticks */

/* Heckbert, "Nice numbers for graph labels", Graphics Gems (1990). */
static double nicenum(double x, int round_it) {
  double e = floor(log10(x));
  double f = x / pow(10, e);
  double nf;
  if (round_it)
    nf = f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10;
  else
    nf = f <= 1 ? 1 : f <= 2 ? 2 : f <= 5 ? 5 : 10;
  return nf * pow(10, e);
}

static int floor_log10(double x) { return (int)floor(log10(x) + 1e-9); }

static void choose_label_style(plot_ticks *t, double step) {
  double maxabs = 0;
  for (size_t i = 0; i < t->n; i++)
    if (fabs(t->v[i]) > maxabs) maxabs = fabs(t->v[i]);
  t->exponent = 0;
  if (maxabs >= 1e5 || (maxabs > 0 && maxabs < 1e-3)) t->exponent = floor_log10(maxabs);
  double s = step / pow(10, t->exponent);
  int d = -floor_log10(s);
  t->decimals = d > 0 ? d : 0;
  if (t->decimals > 12) t->decimals = 12;
}

void plot_nice_ticks(double lo, double hi, int target, int loose, plot_ticks *t) {
  memset(t, 0, sizeof *t);
  if (target < 2) target = 2;
  if (!isfinite(lo) || !isfinite(hi)) {
    lo = 0;
    hi = 1;
  }
  if (hi < lo) {
    double s = lo;
    lo = hi;
    hi = s;
  }
  if (hi - lo <= 1e-12 * fmax(fabs(lo), fabs(hi)) || hi == lo) {
    double d = lo != 0 ? fabs(lo) * 0.1 : 1;
    lo -= d;
    hi += d;
  }
  /* Heckbert rounds the range to a nice number first; stepping straight
  ** from the raw range keeps the tick count near the target (his way, a
  ** histogram of 0.0133 wide gets 3 ticks instead of 7). */
  double d = nicenum((hi - lo) / (target - 1), 1);
  double gmin = floor(lo / d + 1e-9) * d, gmax = ceil(hi / d - 1e-9) * d;
  double first, last;
  if (loose) {
    t->lo = gmin;
    t->hi = gmax;
    first = gmin;
    last = gmax;
  } else {
    t->lo = lo;
    t->hi = hi;
    first = ceil(lo / d - 1e-9) * d;
    last = floor(hi / d + 1e-9) * d;
  }
  long long k0 = llround(first / d), k1 = llround(last / d);
  for (long long k = k0; k <= k1 && t->n < PLOT_MAX_TICKS; k++) {
    double v = (double)k * d;
    if (fabs(v) < d * 1e-9) v = 0;
    t->v[t->n++] = v;
  }
  choose_label_style(t, d);
}

void plot_log_ticks(double lo, double hi, plot_ticks *t) {
  memset(t, 0, sizeof *t);
  if (!(lo > 0) || !isfinite(lo)) lo = 1;
  if (!(hi > lo) || !isfinite(hi)) hi = lo * 10;
  int e0 = (int)floor(log10(lo) + 1e-9), e1 = (int)ceil(log10(hi) - 1e-9);
  if (e1 <= e0) e1 = e0 + 1;
  int stride = (e1 - e0 + 7) / 8;
  if (stride < 1) stride = 1;
  e0 = (int)floor((double)e0 / stride) * stride;
  e1 = (int)ceil((double)e1 / stride) * stride;
  t->lo = pow(10, e0);
  t->hi = pow(10, e1);
  for (int e = e0; e <= e1 && t->n < PLOT_MAX_TICKS; e += stride) t->v[t->n++] = pow(10, e);
  t->decimals = -1; /* marks a log axis: labels are 10^k */
  t->exponent = stride;
}

void plot_tick_label(const plot_ticks *t, double v, char *buf, size_t size) {
  if (t->decimals < 0) {
    snprintf(buf, size, "1e%d", (int)lround(log10(v)));
    return;
  }
  double shown = v / pow(10, t->exponent);
  snprintf(buf, size, "%.*f", t->decimals, shown);
  for (char *p = buf; *p; p++)
    if (*p == ',') *p = '.'; /* a locale with a decimal comma */
  /* "-0.00" reads as a different value from "0.00" */
  int allzero = 1;
  for (const char *p = buf; *p; p++)
    if (*p >= '1' && *p <= '9') allzero = 0;
  if (allzero && buf[0] == '-') memmove(buf, buf + 1, strlen(buf));
}

/* ================================================================ model */

typedef struct plot_axis {
  char *label;
  int has_lim;
  double lo, hi;
  int log;
  char **cats;
  size_t ncat;
} plot_axis;

typedef struct plot_panel {
  plot_axis x, y, y2;
  double weight;
  int legend; /* -1 auto, 0 off, 1 on */
  plot_series **s;
  size_t ns, cap;
} plot_panel;

struct plot_figure {
  char *title;
  char *kind;
  double width, height;
  plot_panel p[PLOT_MAX_PANELS];
  int np;
  int share_x;
  int failed; /* an allocation or index error in a constructor */
};

static void panel_init(plot_panel *p, double weight) {
  memset(p, 0, sizeof *p);
  p->weight = weight > 0 ? weight : 1;
  p->legend = -1;
}

plot_figure *plot_new(const char *title, double width, double height) {
  plot_figure *f = calloc(1, sizeof *f);
  if (!f) return NULL;
  f->title = ds_strdup(title && *title ? title : NULL);
  f->width = width > 0 ? width : 720;
  f->height = height > 0 ? height : 440;
  f->np = 1;
  panel_init(&f->p[0], 1);
  return f;
}

static void series_free(plot_series *s) {
  if (!s) return;
  free(s->label);
  free(s->x);
  free(s->y);
  free(s->x0);
  free(s->x1);
  free(s->y0);
  free(s->y1);
  free(s->z);
  free(s);
}

static void axis_free(plot_axis *a) {
  free(a->label);
  for (size_t i = 0; i < a->ncat; i++) free(a->cats[i]);
  free(a->cats);
}

void plot_free(plot_figure *f) {
  if (!f) return;
  for (int i = 0; i < f->np; i++) {
    plot_panel *p = &f->p[i];
    for (size_t k = 0; k < p->ns; k++) series_free(p->s[k]);
    free(p->s);
    axis_free(&p->x);
    axis_free(&p->y);
    axis_free(&p->y2);
  }
  free(f->title);
  free(f->kind);
  free(f);
}

int plot_add_panel(plot_figure *f, double weight) {
  if (f->np >= PLOT_MAX_PANELS) return -1;
  panel_init(&f->p[f->np], weight);
  return f->np++;
}

int plot_panel_count(const plot_figure *f) { return f->np; }
void plot_share_x(plot_figure *f, int share) { f->share_x = share; }
const char *plot_title(const plot_figure *f) { return f->title ? f->title : ""; }

void plot_set_title(plot_figure *f, const char *title) {
  free(f->title);
  f->title = ds_strdup(title && *title ? title : NULL);
}

void plot_size(const plot_figure *f, double *w, double *h) {
  *w = f->width;
  *h = f->height;
}

void plot_set_kind(plot_figure *f, const char *kind) {
  free(f->kind);
  f->kind = ds_strdup(kind);
}

const char *plot_kind_name(const plot_figure *f) { return f->kind ? f->kind : "figure"; }

static plot_panel *panel_at(plot_figure *f, int panel) {
  if (panel < 0 || panel >= f->np) {
    f->failed = 1;
    return NULL;
  }
  return &f->p[panel];
}

static void set_label(plot_figure *f, char **dst, const char *label) {
  free(*dst);
  *dst = ds_strdup(label && *label ? label : NULL);
  if (label && *label && !*dst) f->failed = 1;
}

void plot_set_xlabel(plot_figure *f, int panel, const char *l) {
  plot_panel *p = panel_at(f, panel);
  if (p) set_label(f, &p->x.label, l);
}
void plot_set_ylabel(plot_figure *f, int panel, const char *l) {
  plot_panel *p = panel_at(f, panel);
  if (p) set_label(f, &p->y.label, l);
}
void plot_set_y2label(plot_figure *f, int panel, const char *l) {
  plot_panel *p = panel_at(f, panel);
  if (p) set_label(f, &p->y2.label, l);
}

static void set_lim(plot_axis *a, double lo, double hi) {
  a->has_lim = isfinite(lo) && isfinite(hi) && hi != lo;
  a->lo = fmin(lo, hi);
  a->hi = fmax(lo, hi);
}

void plot_set_xlim(plot_figure *f, int panel, double lo, double hi) {
  plot_panel *p = panel_at(f, panel);
  if (p) set_lim(&p->x, lo, hi);
}
void plot_set_ylim(plot_figure *f, int panel, double lo, double hi) {
  plot_panel *p = panel_at(f, panel);
  if (p) set_lim(&p->y, lo, hi);
}
void plot_set_y2lim(plot_figure *f, int panel, double lo, double hi) {
  plot_panel *p = panel_at(f, panel);
  if (p) set_lim(&p->y2, lo, hi);
}
void plot_set_ylog(plot_figure *f, int panel, int log) {
  plot_panel *p = panel_at(f, panel);
  if (p) p->y.log = log;
}
void plot_set_legend(plot_figure *f, int panel, int show) {
  plot_panel *p = panel_at(f, panel);
  if (p) p->legend = show ? 1 : 0;
}

void plot_set_categories(plot_figure *f, int panel, const char *const *names, size_t n) {
  plot_panel *p = panel_at(f, panel);
  if (!p) return;
  for (size_t i = 0; i < p->x.ncat; i++) free(p->x.cats[i]);
  free(p->x.cats);
  p->x.cats = NULL;
  p->x.ncat = 0;
  if (n == 0) return;
  p->x.cats = calloc(n, sizeof *p->x.cats);
  if (!p->x.cats) {
    f->failed = 1;
    return;
  }
  p->x.ncat = n;
  for (size_t i = 0; i < n; i++) {
    p->x.cats[i] = ds_strdup(names[i] ? names[i] : "");
    if (!p->x.cats[i]) f->failed = 1;
  }
}

static double *dup_array(const double *v, size_t n, int *failed) {
  if (!v) return NULL;
  double *d = malloc((n ? n : 1) * sizeof *d);
  if (!d) {
    *failed = 1;
    return NULL;
  }
  if (n) memcpy(d, v, n * sizeof *d);
  return d;
}

static plot_series *add_series(plot_figure *f, int panel, plot_kind kind, const char *label, size_t n) {
  plot_panel *p = panel_at(f, panel);
  if (!p) return NULL;
  if (p->ns == p->cap) {
    size_t cap = p->cap ? 2 * p->cap : 8;
    plot_series **s = realloc(p->s, cap * sizeof *s);
    if (!s) {
      f->failed = 1;
      return NULL;
    }
    p->s = s;
    p->cap = cap;
  }
  plot_series *s = calloc(1, sizeof *s);
  if (!s) {
    f->failed = 1;
    return NULL;
  }
  s->kind = kind;
  s->label = ds_strdup(label && *label ? label : NULL);
  s->width = kind == PLOT_LINE ? 1.6 : 1.4;
  s->opacity = 1;
  s->marker_size = 3;
  s->n = n;
  p->s[p->ns++] = s;
  return s;
}

/* Marks the figure failed (and drops the series) when a copy failed. */
static plot_series *check_series(plot_figure *f, int panel, plot_series *s, int failed) {
  if (!failed) return s;
  plot_panel *p = &f->p[panel];
  p->ns--;
  series_free(s);
  f->failed = 1;
  return NULL;
}

plot_series *plot_line(plot_figure *f, int panel, const double *x, const double *y, size_t n, const char *label) {
  plot_series *s = add_series(f, panel, PLOT_LINE, label, n);
  if (!s) return NULL;
  int failed = 0;
  s->x = dup_array(x, n, &failed);
  s->y = dup_array(y, n, &failed);
  return check_series(f, panel, s, failed);
}

plot_series *plot_points(plot_figure *f, int panel, const double *x, const double *y, size_t n,
                         const char *label) {
  plot_series *s = plot_line(f, panel, x, y, n, label);
  if (s) {
    s->kind = PLOT_POINTS;
    s->width = 1;
  }
  return s;
}

plot_series *plot_rects(plot_figure *f, int panel, const double *x0, const double *x1, const double *y0,
                        const double *y1, size_t n, const char *label) {
  plot_series *s = add_series(f, panel, PLOT_RECTS, label, n);
  if (!s) return NULL;
  int failed = 0;
  s->x0 = dup_array(x0, n, &failed);
  s->x1 = dup_array(x1, n, &failed);
  s->y0 = dup_array(y0, n, &failed);
  s->y1 = dup_array(y1, n, &failed);
  s->opacity = 0.85;
  return check_series(f, panel, s, failed);
}

plot_series *plot_vline(plot_figure *f, int panel, double x, const char *label) {
  plot_series *s = add_series(f, panel, PLOT_VLINE, label, 1);
  if (!s) return NULL;
  int failed = 0;
  s->x = dup_array(&x, 1, &failed);
  s->width = 2;
  return check_series(f, panel, s, failed);
}

plot_series *plot_hline(plot_figure *f, int panel, double y, const char *label) {
  plot_series *s = add_series(f, panel, PLOT_HLINE, label, 1);
  if (!s) return NULL;
  int failed = 0;
  s->y = dup_array(&y, 1, &failed);
  s->width = 1.5;
  return check_series(f, panel, s, failed);
}

plot_series *plot_errorbars(plot_figure *f, int panel, const double *x, const double *lo, const double *hi,
                            size_t n) {
  plot_series *s = add_series(f, panel, PLOT_ERRORBARS, NULL, n);
  if (!s) return NULL;
  int failed = 0;
  s->x = dup_array(x, n, &failed);
  s->y0 = dup_array(lo, n, &failed);
  s->y1 = dup_array(hi, n, &failed);
  snprintf(s->color, sizeof s->color, "#333333");
  s->width = 1.2;
  return check_series(f, panel, s, failed);
}

plot_series *plot_heatmap(plot_figure *f, int panel, const double *x, size_t nx, const double *y, size_t ny,
                          const double *z, const char *label, int contours) {
  plot_series *s = add_series(f, panel, PLOT_HEATMAP, label, nx * ny);
  if (!s) return NULL;
  int failed = 0;
  s->x = dup_array(x, nx, &failed);
  s->y = dup_array(y, ny, &failed);
  s->z = dup_array(z, nx * ny, &failed);
  s->nx = nx;
  s->ny = ny;
  s->contours = contours;
  return check_series(f, panel, s, failed);
}

/* ================================================================ render */

static const char *const palette[] = { "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                       "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf" };
enum { NPALETTE = 10 };

#define FONT "DejaVu Sans, Verdana, Arial, Helvetica, sans-serif"
enum { FS_TITLE = 15, FS_LABEL = 13, FS_TICK = 11, FS_LEGEND = 12 };

/* Text width estimate: DejaVu Sans averages about 0.6 em per character;
** the layout only needs it to leave room, not to measure exactly. */
static double text_width(const char *s, double size) {
  size_t n = 0;
  for (const unsigned char *p = (const unsigned char *)s; *p; p++)
    if ((*p & 0xC0) != 0x80) n++; /* count UTF-8 characters, not bytes */
  return (double)n * size * 0.6;
}

typedef struct range {
  double lo, hi;
  int any;
} range;

static void range_add(range *r, double v, int log) {
  if (!isfinite(v) || (log && !(v > 0))) return;
  if (!r->any) {
    r->lo = r->hi = v;
    r->any = 1;
  } else {
    if (v < r->lo) r->lo = v;
    if (v > r->hi) r->hi = v;
  }
}

/* An axis as laid out: data range, ticks and pixel span. */
typedef struct scale {
  double lo, hi;
  double p0, p1; /* pixels of lo and hi */
  int log;
  int cat;
  plot_ticks ticks;
} scale;

static double map(const scale *s, double v) {
  double a, b, x;
  if (s->log) {
    a = log10(s->lo);
    b = log10(s->hi);
    x = v > 0 ? log10(v) : -HUGE_VAL;
  } else {
    a = s->lo;
    b = s->hi;
    x = v;
  }
  return s->p0 + (x - a) / (b - a) * (s->p1 - s->p0);
}

static void x_range(const plot_panel *p, range *r, int *has_points) {
  for (size_t k = 0; k < p->ns; k++) {
    const plot_series *s = p->s[k];
    switch (s->kind) {
    case PLOT_LINE:
    case PLOT_POINTS:
    case PLOT_ERRORBARS:
      for (size_t i = 0; i < s->n; i++) range_add(r, s->x[i], 0);
      if (s->kind == PLOT_POINTS) *has_points = 1;
      break;
    case PLOT_VLINE: range_add(r, s->x[0], 0); break;
    case PLOT_RECTS:
      for (size_t i = 0; i < s->n; i++) {
        range_add(r, s->x0[i], 0);
        range_add(r, s->x1[i], 0);
      }
      break;
    case PLOT_HEATMAP:
      for (size_t i = 0; i < s->nx; i++) range_add(r, s->x[i], 0);
      break;
    default: break;
    }
  }
}

static void y_range(const plot_panel *p, int y2, int log, range *r) {
  for (size_t k = 0; k < p->ns; k++) {
    const plot_series *s = p->s[k];
    if (!!s->y2 != y2) continue;
    switch (s->kind) {
    case PLOT_LINE:
    case PLOT_POINTS:
      for (size_t i = 0; i < s->n; i++) range_add(r, s->y[i], log);
      break;
    case PLOT_HLINE: range_add(r, s->y[0], log); break;
    case PLOT_RECTS:
    case PLOT_ERRORBARS:
      for (size_t i = 0; i < s->n; i++) {
        range_add(r, s->y0[i], log);
        range_add(r, s->y1[i], log);
      }
      break;
    case PLOT_HEATMAP:
      for (size_t i = 0; i < s->ny; i++) range_add(r, s->y[i], log);
      break;
    default: break;
    }
  }
}

static int panel_has_y2(const plot_panel *p) {
  for (size_t k = 0; k < p->ns; k++)
    if (p->s[k]->y2) return 1;
  return 0;
}

static const plot_series *panel_heatmap(const plot_panel *p) {
  for (size_t k = 0; k < p->ns; k++)
    if (p->s[k]->kind == PLOT_HEATMAP) return p->s[k];
  return NULL;
}

/* The colour of series k: its own, or the next palette colour among the
** panel's series that take one. */
static const char *series_color(const plot_panel *p, size_t k) {
  if (p->s[k]->color[0]) return p->s[k]->color;
  size_t auto_index = 0;
  for (size_t j = 0; j < k; j++)
    if (!p->s[j]->color[0] && p->s[j]->kind != PLOT_HEATMAP) auto_index++;
  return palette[auto_index % NPALETTE];
}

static const char *dash_attr(int dash) {
  return dash == PLOT_DASHED ? " stroke-dasharray=\"7 4\"" : dash == PLOT_DOTTED ? " stroke-dasharray=\"2 3\"" : "";
}

/* Legend entries laid out in rows across the plot width. */
typedef struct legend_layout {
  int rows;
  double height;
} legend_layout;

static int legend_shown(const plot_panel *p) {
  if (p->legend == 0) return 0;
  for (size_t k = 0; k < p->ns; k++)
    if (p->s[k]->label && p->s[k]->kind != PLOT_HEATMAP) return 1;
  return 0;
}

static double legend_entry_width(const plot_series *s) { return 26 + text_width(s->label, FS_LEGEND) + 14; }

static legend_layout layout_legend(const plot_panel *p, double width) {
  legend_layout l = { 0, 0 };
  if (!legend_shown(p)) return l;
  double x = 0;
  l.rows = 1;
  for (size_t k = 0; k < p->ns; k++) {
    const plot_series *s = p->s[k];
    if (!s->label || s->kind == PLOT_HEATMAP) continue;
    double w = legend_entry_width(s);
    if (x > 0 && x + w > width) {
      l.rows++;
      x = 0;
    }
    x += w;
  }
  l.height = l.rows * 18.0 + 4;
  return l;
}

/* Liang-Barsky: clips the segment to the box; 0 when nothing is left. */
static int clip_segment(double *x0, double *y0, double *x1, double *y1, double xmin, double ymin, double xmax,
                        double ymax) {
  double t0 = 0, t1 = 1, dx = *x1 - *x0, dy = *y1 - *y0;
  double pp[4] = { -dx, dx, -dy, dy };
  double qq[4] = { *x0 - xmin, xmax - *x0, *y0 - ymin, ymax - *y0 };
  for (int i = 0; i < 4; i++) {
    if (pp[i] == 0) {
      if (qq[i] < 0) return 0;
    } else {
      double r = qq[i] / pp[i];
      if (pp[i] < 0) {
        if (r > t1) return 0;
        if (r > t0) t0 = r;
      } else {
        if (r < t0) return 0;
        if (r < t1) t1 = r;
      }
    }
  }
  double nx0 = *x0 + t0 * dx, ny0 = *y0 + t0 * dy, nx1 = *x0 + t1 * dx, ny1 = *y0 + t1 * dy;
  *x0 = nx0;
  *y0 = ny0;
  *x1 = nx1;
  *y1 = ny1;
  return 1;
}

typedef struct box {
  double l, t, r, b; /* plot area in px */
} box;

/* Path writer that joins consecutive segments into one subpath. */
typedef struct pathw {
  ds_buf *b;
  double lx, ly;
  int open;
} pathw;

static void path_seg(pathw *w, double x0, double y0, double x1, double y1, const box *bx) {
  if (!clip_segment(&x0, &y0, &x1, &y1, bx->l, bx->t, bx->r, bx->b)) {
    w->open = 0;
    return;
  }
  if (!w->open || fabs(w->lx - x0) > 0.05 || fabs(w->ly - y0) > 0.05) {
    ds_buf_puts(w->b, "M");
    plot_buf_coord(w->b, x0);
    ds_buf_puts(w->b, " ");
    plot_buf_coord(w->b, y0);
  }
  ds_buf_puts(w->b, "L");
  plot_buf_coord(w->b, x1);
  ds_buf_puts(w->b, " ");
  plot_buf_coord(w->b, y1);
  w->lx = x1;
  w->ly = y1;
  w->open = 1;
}

/* Writes the path data of a polyline in pixels. When x is increasing and
** there are many more points than pixel columns, each column keeps its
** first, lowest, highest and last point (M4 decimation): the drawn line is
** the same to the pixel, the file a fraction of the size. */
static void line_path(ds_buf *b, const double *px, const double *py, size_t n, const box *bx) {
  pathw w = { b, 0, 0, 0 };
  int monotone = 1;
  for (size_t i = 1; i < n && monotone; i++)
    if (isfinite(px[i]) && isfinite(px[i - 1]) && px[i] < px[i - 1]) monotone = 0;
  double width = bx->r - bx->l;
  int decimate = monotone && (double)n > 4 * width;
  double lastx = NAN, lasty = NAN;
  size_t i = 0;
  while (i < n) {
    if (!isfinite(px[i]) || !isfinite(py[i])) {
      lastx = lasty = NAN;
      i++;
      continue;
    }
    if (!decimate) {
      if (isfinite(lastx)) path_seg(&w, lastx, lasty, px[i], py[i], bx);
      else w.open = 0;
      lastx = px[i];
      lasty = py[i];
      i++;
      continue;
    }
    /* one pixel column [col, col+1) of finite points */
    double col = floor(px[i]);
    size_t j = i, imin = i, imax = i;
    while (j < n && isfinite(px[j]) && isfinite(py[j]) && floor(px[j]) == col) {
      if (py[j] < py[imin]) imin = j;
      if (py[j] > py[imax]) imax = j;
      j++;
    }
    size_t keep[4] = { i, imin < imax ? imin : imax, imin < imax ? imax : imin, j - 1 };
    for (int k = 0; k < 4; k++) {
      if (k > 0 && keep[k] == keep[k - 1]) continue;
      size_t q = keep[k];
      if (isfinite(lastx)) path_seg(&w, lastx, lasty, px[q], py[q], bx);
      else w.open = 0;
      lastx = px[q];
      lasty = py[q];
    }
    i = j;
  }
}

/* Viridis at 9 stops (matplotlib's, CC0): perceptually uniform and
** readable in grey and by colour-blind readers. */
static void colormap(double t, char out[8]) {
  static const unsigned char stops[9][3] = { { 68, 1, 84 },    { 71, 45, 123 },  { 59, 82, 139 },
                                             { 44, 114, 142 }, { 33, 145, 140 }, { 40, 174, 128 },
                                             { 94, 201, 98 },  { 173, 220, 48 }, { 253, 231, 37 } };
  if (!(t >= 0)) t = 0;
  if (t > 1) t = 1;
  double u = t * 8;
  int i = (int)u;
  if (i > 7) i = 7;
  double a = u - i;
  int c[3];
  for (int k = 0; k < 3; k++) c[k] = (int)lround(stops[i][k] * (1 - a) + stops[i + 1][k] * a);
  snprintf(out, 8, "#%02x%02x%02x", c[0], c[1], c[2]);
}

static void text_el(ds_buf *b, double x, double y, const char *anchor, int size, const char *cls,
                    const char *extra, const char *text) {
  ds_buf_puts(b, "<text x=\"");
  plot_buf_coord(b, x);
  ds_buf_puts(b, "\" y=\"");
  plot_buf_coord(b, y);
  ds_buf_printf(b, "\" font-size=\"%d\"", size);
  if (anchor) ds_buf_printf(b, " text-anchor=\"%s\"", anchor);
  if (cls) ds_buf_printf(b, " class=\"%s\"", cls);
  if (extra) ds_buf_puts(b, extra);
  ds_buf_puts(b, ">");
  plot_buf_xml(b, text);
  ds_buf_puts(b, "</text>");
}

static void line_el(ds_buf *b, double x0, double y0, double x1, double y1, const char *stroke, double width,
                    const char *extra) {
  ds_buf_puts(b, "<line x1=\"");
  plot_buf_coord(b, x0);
  ds_buf_puts(b, "\" y1=\"");
  plot_buf_coord(b, y0);
  ds_buf_puts(b, "\" x2=\"");
  plot_buf_coord(b, x1);
  ds_buf_puts(b, "\" y2=\"");
  plot_buf_coord(b, y1);
  ds_buf_printf(b, "\" stroke=\"%s\" stroke-width=\"%g\"%s/>", stroke, width, extra ? extra : "");
}

static void rect_el(ds_buf *b, double x, double y, double w, double h, const char *fill, const char *extra) {
  ds_buf_puts(b, "<rect x=\"");
  plot_buf_coord(b, x);
  ds_buf_puts(b, "\" y=\"");
  plot_buf_coord(b, y);
  ds_buf_puts(b, "\" width=\"");
  plot_buf_coord(b, w);
  ds_buf_puts(b, "\" height=\"");
  plot_buf_coord(b, h);
  ds_buf_printf(b, "\" fill=\"%s\"%s/>", fill, extra ? extra : "");
}

static void marker_el(ds_buf *b, int marker, double x, double y, double r) {
  switch (marker) {
  case PLOT_SQUARE:
    ds_buf_puts(b, "<rect x=\"");
    plot_buf_coord(b, x - r);
    ds_buf_puts(b, "\" y=\"");
    plot_buf_coord(b, y - r);
    ds_buf_puts(b, "\" width=\"");
    plot_buf_coord(b, 2 * r);
    ds_buf_puts(b, "\" height=\"");
    plot_buf_coord(b, 2 * r);
    ds_buf_puts(b, "\"/>");
    break;
  case PLOT_DIAMOND:
  case PLOT_TRIANGLE:
    ds_buf_puts(b, "<path d=\"M");
    if (marker == PLOT_DIAMOND) {
      plot_buf_coord(b, x);
      ds_buf_puts(b, " ");
      plot_buf_coord(b, y - 1.3 * r);
      ds_buf_puts(b, "L");
      plot_buf_coord(b, x + 1.3 * r);
      ds_buf_puts(b, " ");
      plot_buf_coord(b, y);
      ds_buf_puts(b, "L");
      plot_buf_coord(b, x);
      ds_buf_puts(b, " ");
      plot_buf_coord(b, y + 1.3 * r);
      ds_buf_puts(b, "L");
      plot_buf_coord(b, x - 1.3 * r);
      ds_buf_puts(b, " ");
      plot_buf_coord(b, y);
    } else {
      plot_buf_coord(b, x);
      ds_buf_puts(b, " ");
      plot_buf_coord(b, y - 1.3 * r);
      ds_buf_puts(b, "L");
      plot_buf_coord(b, x + 1.2 * r);
      ds_buf_puts(b, " ");
      plot_buf_coord(b, y + 0.9 * r);
      ds_buf_puts(b, "L");
      plot_buf_coord(b, x - 1.2 * r);
      ds_buf_puts(b, " ");
      plot_buf_coord(b, y + 0.9 * r);
    }
    ds_buf_puts(b, "Z\"/>");
    break;
  default:
    ds_buf_puts(b, "<circle cx=\"");
    plot_buf_coord(b, x);
    ds_buf_puts(b, "\" cy=\"");
    plot_buf_coord(b, y);
    ds_buf_puts(b, "\" r=\"");
    plot_buf_coord(b, r);
    ds_buf_puts(b, "\"/>");
  }
}

/* Per-panel layout worked out before drawing. */
typedef struct panel_layout {
  box bx;
  scale xs, ys, y2s;
  int has_y2;
  int show_x_ticks;
  int rotate_cats;
  legend_layout legend;
  double legend_top;
  const plot_series *heat;
  double zlo, zhi;
  plot_ticks zt;
} panel_layout;

static ds_status finish_scale(scale *s, const plot_axis *a, range r, int loose, double pad, int log,
                              int target, const char *what, int panel, ds_error *err) {
  s->log = log;
  if (a->has_lim) {
    r.lo = a->lo;
    r.hi = a->hi;
    r.any = 1;
    loose = 0;
    pad = 0;
    if (log && !(r.lo > 0))
      return ds_fail(err, DS_EINVAL, "panel %d: the %s axis is logarithmic but its limits include %g", panel + 1,
                     what, r.lo);
  }
  if (!r.any) {
    if (log) return ds_fail(err, DS_EINVAL, "panel %d: a log %s axis needs a positive value", panel + 1, what);
    r.lo = 0;
    r.hi = 1;
  }
  if (log) {
    plot_log_ticks(r.lo, r.hi, &s->ticks);
    s->lo = s->ticks.lo;
    s->hi = s->ticks.hi;
    return DS_OK;
  }
  if (pad > 0 && r.hi > r.lo) {
    double d = (r.hi - r.lo) * pad;
    r.lo -= d;
    r.hi += d;
  }
  plot_nice_ticks(r.lo, r.hi, target, loose, &s->ticks);
  s->lo = s->ticks.lo;
  s->hi = s->ticks.hi;
  return DS_OK;
}

static double tick_label_width(const plot_ticks *t) {
  double w = 0;
  char buf[64];
  for (size_t i = 0; i < t->n; i++) {
    if (t->decimals < 0) {
      snprintf(buf, sizeof buf, "10%d", (int)lround(log10(t->v[i])));
    } else {
      plot_tick_label(t, t->v[i], buf, sizeof buf);
    }
    double tw = text_width(buf, FS_TICK);
    if (tw > w) w = tw;
  }
  return w;
}

/* A tick label; log axes get 10 with a superscript exponent. */
static void tick_text(ds_buf *b, const plot_ticks *t, double v, double x, double y, const char *anchor) {
  if (t->decimals < 0) {
    char e[16];
    snprintf(e, sizeof e, "%d", (int)lround(log10(v)));
    ds_buf_puts(b, "<text x=\"");
    plot_buf_coord(b, x);
    ds_buf_puts(b, "\" y=\"");
    plot_buf_coord(b, y);
    ds_buf_printf(b, "\" font-size=\"%d\" text-anchor=\"%s\">10<tspan dy=\"-5\" font-size=\"%d\">%s</tspan></text>",
                    FS_TICK, anchor, FS_TICK - 2, e);
    return;
  }
  char buf[64];
  plot_tick_label(t, v, buf, sizeof buf);
  text_el(b, x, y, anchor, FS_TICK, NULL, NULL, buf);
}

static void exponent_text(ds_buf *b, const plot_ticks *t, double x, double y, const char *anchor) {
  if (t->decimals < 0 || t->exponent == 0) return;
  ds_buf_puts(b, "<text x=\"");
  plot_buf_coord(b, x);
  ds_buf_puts(b, "\" y=\"");
  plot_buf_coord(b, y);
  ds_buf_printf(b, "\" font-size=\"%d\" text-anchor=\"%s\" class=\"exponent\">&#215;10<tspan dy=\"-5\" font-size=\"%d\">%d</tspan></text>",
                  FS_TICK, anchor, FS_TICK - 2, t->exponent);
}

static void draw_heatmap(ds_buf *b, const plot_series *s, const panel_layout *pl) {
  const scale *xs = &pl->xs, *ys = &pl->ys;
  double zlo = pl->zlo, zhi = pl->zhi;
  ds_buf_puts(b, "<g class=\"series heatmap\" shape-rendering=\"crispEdges\">");
  for (size_t j = 0; j < s->ny; j++) {
    double ya = j == 0 ? s->y[0] : 0.5 * (s->y[j - 1] + s->y[j]);
    double yb = j + 1 == s->ny ? s->y[j] : 0.5 * (s->y[j] + s->y[j + 1]);
    double py0 = map(ys, yb), py1 = map(ys, ya);
    for (size_t i = 0; i < s->nx; i++) {
      double z = s->z[j * s->nx + i];
      if (!isfinite(z)) continue;
      double xa = i == 0 ? s->x[0] : 0.5 * (s->x[i - 1] + s->x[i]);
      double xb = i + 1 == s->nx ? s->x[i] : 0.5 * (s->x[i] + s->x[i + 1]);
      double px0 = map(xs, xa), px1 = map(xs, xb);
      char c[8];
      colormap(zhi > zlo ? (z - zlo) / (zhi - zlo) : 0.5, c);
      /* a quarter pixel of overlap hides the seams anti-aliasing leaves */
      rect_el(b, px0, py0, px1 - px0 + 0.25, py1 - py0 + 0.25, c, NULL);
    }
  }
  ds_buf_puts(b, "</g>");
  if (s->contours <= 0 || s->nx < 2 || s->ny < 2) return;
  /* Marching squares over the node grid, one path per level. */
  ds_buf_puts(b, "<g class=\"contour\" fill=\"none\" stroke=\"#ffffff\" stroke-opacity=\"0.75\" stroke-width=\"1\">");
  for (size_t li = 0; li < pl->zt.n; li++) {
    double lev = pl->zt.v[li];
    if (!(lev > zlo && lev < zhi)) continue;
    ds_buf_puts(b, "<path d=\"");
    size_t start = b->len;
    for (size_t j = 0; j + 1 < s->ny; j++) {
      for (size_t i = 0; i + 1 < s->nx; i++) {
        double z00 = s->z[j * s->nx + i], z10 = s->z[j * s->nx + i + 1];
        double z01 = s->z[(j + 1) * s->nx + i], z11 = s->z[(j + 1) * s->nx + i + 1];
        if (!isfinite(z00) || !isfinite(z10) || !isfinite(z01) || !isfinite(z11)) continue;
        int c = (z00 > lev) | (z10 > lev) << 1 | (z11 > lev) << 2 | (z01 > lev) << 3;
        if (c == 0 || c == 15) continue;
        double x0 = s->x[i], x1 = s->x[i + 1], y0 = s->y[j], y1 = s->y[j + 1];
        /* crossing points on the four edges: bottom, right, top, left */
        double ex[4], ey[4];
        ex[0] = x0 + (lev - z00) / (z10 - z00) * (x1 - x0);
        ey[0] = y0;
        ex[1] = x1;
        ey[1] = y0 + (lev - z10) / (z11 - z10) * (y1 - y0);
        ex[2] = x0 + (lev - z01) / (z11 - z01) * (x1 - x0);
        ey[2] = y1;
        ex[3] = x0;
        ey[3] = y0 + (lev - z00) / (z01 - z00) * (y1 - y0);
        static const signed char segs[16][4] = {
          { -1, -1, -1, -1 }, { 0, 3, -1, -1 }, { 0, 1, -1, -1 }, { 1, 3, -1, -1 },
          { 1, 2, -1, -1 },   { 0, 1, 2, 3 },   { 0, 2, -1, -1 }, { 2, 3, -1, -1 },
          { 2, 3, -1, -1 },   { 0, 2, -1, -1 }, { 0, 3, 1, 2 },   { 1, 2, -1, -1 },
          { 1, 3, -1, -1 },   { 0, 1, -1, -1 }, { 0, 3, -1, -1 }, { -1, -1, -1, -1 } };
        const signed char *sg = segs[c];
        if (c == 5 || c == 10) {
          /* saddle: the cell centre decides which corners connect. With the
          ** centre above the level the two high corners join, so the cut
          ** isolates the low ones (and the other way round). */
          static const signed char cut_a[4] = { 0, 1, 2, 3 }, cut_b[4] = { 0, 3, 1, 2 };
          double mid = 0.25 * (z00 + z10 + z01 + z11);
          sg = (c == 5) == (mid > lev) ? cut_a : cut_b;
        }
        for (int q = 0; q < 4 && sg[q] >= 0; q += 2) {
          ds_buf_puts(b, "M");
          plot_buf_coord(b, map(xs, ex[sg[q]]));
          ds_buf_puts(b, " ");
          plot_buf_coord(b, map(ys, ey[sg[q]]));
          ds_buf_puts(b, "L");
          plot_buf_coord(b, map(xs, ex[sg[q + 1]]));
          ds_buf_puts(b, " ");
          plot_buf_coord(b, map(ys, ey[sg[q + 1]]));
        }
      }
    }
    if (b->len == start) ds_buf_puts(b, "M0 0"); /* an empty d is invalid */
    ds_buf_puts(b, "\"/>");
  }
  ds_buf_puts(b, "</g>");
}

static void draw_colorbar(ds_buf *b, const panel_layout *pl) {
  const box *bx = &pl->bx;
  double x = bx->r + 14, w = 14, top = bx->t, bot = bx->b;
  ds_buf_puts(b, "<g class=\"colorbar\" shape-rendering=\"crispEdges\">");
  int steps = 64;
  for (int i = 0; i < steps; i++) {
    char c[8];
    colormap((i + 0.5) / steps, c);
    double y0 = bot - (bot - top) * (i + 1) / steps;
    rect_el(b, x, y0, w, (bot - top) / steps + 0.5, c, NULL);
  }
  ds_buf_puts(b, "</g><g class=\"axis z\" font-size=\"11\">");
  rect_el(b, x, top, w, bot - top, "none", " stroke=\"#444444\" stroke-width=\"1\"");
  scale zs = { pl->zlo, pl->zhi, bot, top, 0, 0, pl->zt };
  double lw = 0;
  for (size_t i = 0; i < pl->zt.n; i++) {
    double v = pl->zt.v[i];
    if (v < pl->zlo - 1e-12 * fabs(pl->zlo) || v > pl->zhi + 1e-12 * fabs(pl->zhi)) continue;
    double y = map(&zs, v);
    line_el(b, x + w, y, x + w + 4, y, "#444444", 1, NULL);
    tick_text(b, &pl->zt, v, x + w + 6, y + 4, "start");
    char buf[64];
    plot_tick_label(&pl->zt, v, buf, sizeof buf);
    if (text_width(buf, FS_TICK) > lw) lw = text_width(buf, FS_TICK);
  }
  exponent_text(b, &pl->zt, x, top - 6, "start");
  if (pl->heat->label) {
    double lx = x + w + 10 + lw + 12, ly = 0.5 * (top + bot);
    char rot[96];
    snprintf(rot, sizeof rot, " transform=\"rotate(90 %.1f %.1f)\"", lx, ly);
    text_el(b, lx, ly, "middle", FS_LABEL, "zlabel", rot, pl->heat->label);
  }
  ds_buf_puts(b, "</g>");
}

static void draw_series(ds_buf *b, const plot_panel *p, size_t k, const panel_layout *pl) {
  const plot_series *s = p->s[k];
  const scale *xs = &pl->xs, *ys = s->y2 ? &pl->y2s : &pl->ys;
  const box *bx = &pl->bx;
  const char *color = series_color(p, k);
  switch (s->kind) {
  case PLOT_LINE: {
    double *px = malloc((s->n ? s->n : 1) * 2 * sizeof *px);
    if (!px) {
      b->oom = 1;
      return;
    }
    double *py = px + (s->n ? s->n : 1);
    for (size_t i = 0; i < s->n; i++) {
      px[i] = map(xs, s->x[i]);
      py[i] = isfinite(s->y[i]) && (!ys->log || s->y[i] > 0) ? map(ys, s->y[i]) : NAN;
    }
    ds_buf_printf(b, "<path class=\"series line\" fill=\"none\" stroke=\"%s\" stroke-width=\"%g\"%s"
                       " stroke-linejoin=\"round\" stroke-linecap=\"round\"",
                    color, s->width, dash_attr(s->dash));
    if (s->opacity < 1) ds_buf_printf(b, " stroke-opacity=\"%g\"", s->opacity);
    ds_buf_puts(b, " d=\"");
    size_t start = b->len;
    line_path(b, px, py, s->n, bx);
    if (b->len == start) ds_buf_puts(b, "M0 0");
    ds_buf_puts(b, "\"/>");
    free(px);
    break;
  }
  case PLOT_POINTS:
    ds_buf_printf(b, "<g class=\"series points\" fill=\"%s\"", color);
    if (s->opacity < 1) ds_buf_printf(b, " fill-opacity=\"%g\"", s->opacity);
    ds_buf_puts(b, " stroke=\"#ffffff\" stroke-width=\"0.6\">");
    for (size_t i = 0; i < s->n; i++) {
      if (!isfinite(s->x[i]) || !isfinite(s->y[i]) || (ys->log && !(s->y[i] > 0))) continue;
      double x = map(xs, s->x[i]), y = map(ys, s->y[i]);
      if (x < bx->l - 0.5 || x > bx->r + 0.5 || y < bx->t - 0.5 || y > bx->b + 0.5) continue;
      marker_el(b, s->marker, x, y, s->marker_size);
    }
    ds_buf_puts(b, "</g>");
    break;
  case PLOT_RECTS:
    ds_buf_printf(b, "<g class=\"series rects\" fill=\"%s\" fill-opacity=\"%g\" stroke=\"#ffffff\" stroke-width=\"0.5\">",
                    color, s->opacity);
    for (size_t i = 0; i < s->n; i++) {
      double ya = s->y0[i], yb = s->y1[i];
      if (ys->log) {
        if (!(ya > 0)) ya = ys->lo;
        if (!(yb > 0)) continue;
      }
      double x0 = map(xs, s->x0[i]), x1 = map(xs, s->x1[i]), y0 = map(ys, ya), y1 = map(ys, yb);
      if (!isfinite(x0) || !isfinite(x1) || !isfinite(y0) || !isfinite(y1)) continue;
      double l = fmax(fmin(x0, x1), bx->l), r = fmin(fmax(x0, x1), bx->r);
      double t = fmax(fmin(y0, y1), bx->t), bt = fmin(fmax(y0, y1), bx->b);
      if (r <= l || bt <= t) continue;
      rect_el(b, l, t, r - l, bt - t, "inherit", NULL);
    }
    ds_buf_puts(b, "</g>");
    break;
  case PLOT_ERRORBARS:
    ds_buf_printf(b, "<g class=\"series errorbars\" stroke=\"%s\" stroke-width=\"%g\">", color, s->width);
    for (size_t i = 0; i < s->n; i++) {
      if (!isfinite(s->x[i]) || !isfinite(s->y0[i]) || !isfinite(s->y1[i])) continue;
      double x = map(xs, s->x[i]), y0 = map(ys, s->y0[i]), y1 = map(ys, s->y1[i]);
      double ya = y0, yb = y1, xa = x, xb = x;
      if (!clip_segment(&xa, &ya, &xb, &yb, bx->l, bx->t, bx->r, bx->b)) continue;
      line_el(b, xa, ya, xb, yb, color, s->width, NULL);
      if (y0 >= bx->t && y0 <= bx->b) line_el(b, x - 4, y0, x + 4, y0, color, s->width, NULL);
      if (y1 >= bx->t && y1 <= bx->b) line_el(b, x - 4, y1, x + 4, y1, color, s->width, NULL);
    }
    ds_buf_puts(b, "</g>");
    break;
  case PLOT_VLINE: {
    double x = map(xs, s->x[0]);
    if (!(x >= bx->l - 0.5 && x <= bx->r + 0.5)) break;
    char extra[64];
    snprintf(extra, sizeof extra, " class=\"series vline\"%s", dash_attr(s->dash));
    line_el(b, x, bx->t, x, bx->b, color, s->width, extra);
    break;
  }
  case PLOT_HLINE: {
    if (ys->log && !(s->y[0] > 0)) break;
    double y = map(ys, s->y[0]);
    if (!(y >= bx->t - 0.5 && y <= bx->b + 0.5)) break;
    char extra[64];
    snprintf(extra, sizeof extra, " class=\"series hline\"%s", dash_attr(s->dash));
    line_el(b, bx->l, y, bx->r, y, color, s->width, extra);
    break;
  }
  case PLOT_HEATMAP: draw_heatmap(b, s, pl); break;
  }
}

static void draw_legend(ds_buf *b, const plot_panel *p, const panel_layout *pl) {
  if (!pl->legend.rows) return;
  ds_buf_printf(b, "<g class=\"legend\" font-size=\"%d\">", FS_LEGEND);
  double x = pl->bx.l, y = pl->legend_top + 12, width = pl->bx.r - pl->bx.l;
  for (size_t k = 0; k < p->ns; k++) {
    const plot_series *s = p->s[k];
    if (!s->label || s->kind == PLOT_HEATMAP) continue;
    double w = legend_entry_width(s);
    if (x > pl->bx.l && x + w > pl->bx.l + width) {
      x = pl->bx.l;
      y += 18;
    }
    const char *c = series_color(p, k);
    switch (s->kind) {
    case PLOT_POINTS:
      ds_buf_printf(b, "<g fill=\"%s\">", c);
      marker_el(b, s->marker, x + 10, y - 4, 3.5);
      ds_buf_puts(b, "</g>");
      break;
    case PLOT_RECTS: rect_el(b, x + 3, y - 10, 14, 11, c, NULL); break;
    case PLOT_ERRORBARS: line_el(b, x + 10, y - 10, x + 10, y + 1, c, s->width, NULL); break;
    default: line_el(b, x, y - 4, x + 20, y - 4, c, s->kind == PLOT_LINE ? fmax(s->width, 2) : s->width, dash_attr(s->dash));
    }
    text_el(b, x + 26, y, "start", FS_LEGEND, NULL, NULL, s->label);
    x += w;
  }
  ds_buf_puts(b, "</g>");
}

static void draw_axes(ds_buf *b, const plot_panel *p, const panel_layout *pl) {
  const box *bx = &pl->bx;
  /* grid */
  ds_buf_puts(b, "<g class=\"grid\" stroke=\"#e6e6e6\" stroke-width=\"1\">");
  if (!pl->xs.cat)
    for (size_t i = 0; i < pl->xs.ticks.n; i++) {
      double x = map(&pl->xs, pl->xs.ticks.v[i]);
      if (x > bx->l + 0.5 && x < bx->r - 0.5) line_el(b, x, bx->t, x, bx->b, "#e6e6e6", 1, NULL);
    }
  for (size_t i = 0; i < pl->ys.ticks.n; i++) {
    double y = map(&pl->ys, pl->ys.ticks.v[i]);
    if (y > bx->t + 0.5 && y < bx->b - 0.5) line_el(b, bx->l, y, bx->r, y, "#e6e6e6", 1, NULL);
  }
  ds_buf_puts(b, "</g>");
  (void)p;
}

static void draw_frame(ds_buf *b, const plot_panel *p, const panel_layout *pl) {
  const box *bx = &pl->bx;
  rect_el(b, bx->l, bx->t, bx->r - bx->l, bx->b - bx->t, "none", " class=\"frame\" stroke=\"#444444\" stroke-width=\"1\"");
  /* x axis */
  ds_buf_printf(b, "<g class=\"axis x\" font-size=\"%d\" fill=\"#222222\">", FS_TICK);
  if (pl->xs.cat) {
    for (size_t i = 0; i < p->x.ncat; i++) {
      double x = map(&pl->xs, (double)i);
      line_el(b, x, bx->b, x, bx->b + 4, "#444444", 1, " class=\"tick\"");
      if (!pl->show_x_ticks) continue;
      if (pl->rotate_cats) {
        char rot[96];
        snprintf(rot, sizeof rot, " transform=\"rotate(-35 %.1f %.1f)\"", x, bx->b + 14);
        text_el(b, x, bx->b + 14, "end", FS_TICK, NULL, rot, p->x.cats[i]);
      } else {
        text_el(b, x, bx->b + 16, "middle", FS_TICK, NULL, NULL, p->x.cats[i]);
      }
    }
  } else {
    for (size_t i = 0; i < pl->xs.ticks.n; i++) {
      double v = pl->xs.ticks.v[i], x = map(&pl->xs, v);
      if (x < bx->l - 0.5 || x > bx->r + 0.5) continue;
      line_el(b, x, bx->b, x, bx->b + 4, "#444444", 1, " class=\"tick\"");
      if (pl->show_x_ticks) tick_text(b, &pl->xs.ticks, v, x, bx->b + 16, "middle");
    }
    if (pl->show_x_ticks) exponent_text(b, &pl->xs.ticks, bx->r, bx->b + 30, "end");
  }
  ds_buf_puts(b, "</g>");
  /* y axes */
  for (int side = 0; side < 2; side++) {
    if (side == 1 && !pl->has_y2) break;
    const scale *ys = side ? &pl->y2s : &pl->ys;
    double x = side ? bx->r : bx->l, dir = side ? 1 : -1;
    ds_buf_printf(b, "<g class=\"axis %s\" font-size=\"%d\" fill=\"#222222\">", side ? "y2" : "y", FS_TICK);
    for (size_t i = 0; i < ys->ticks.n; i++) {
      double v = ys->ticks.v[i], y = map(ys, v);
      if (y < bx->t - 0.5 || y > bx->b + 0.5) continue;
      line_el(b, x, y, x + 4 * dir, y, "#444444", 1, " class=\"tick\"");
      tick_text(b, &ys->ticks, v, x + 7 * dir, y + 4, side ? "start" : "end");
    }
    exponent_text(b, &ys->ticks, x, bx->t - 5, side ? "end" : "start");
    ds_buf_puts(b, "</g>");
  }
}

static void draw_axis_labels(ds_buf *b, const plot_panel *p, const panel_layout *pl, double ylabel_x,
                             double y2label_x) {
  const box *bx = &pl->bx;
  if (p->x.label && pl->show_x_ticks) {
    double y = bx->b + (pl->rotate_cats ? 14 + pl->rotate_cats : 34);
    text_el(b, 0.5 * (bx->l + bx->r), y, "middle", FS_LABEL, "xlabel", NULL, p->x.label);
  }
  if (p->y.label) {
    double cy = 0.5 * (bx->t + bx->b);
    char rot[96];
    snprintf(rot, sizeof rot, " transform=\"rotate(-90 %.1f %.1f)\"", ylabel_x, cy);
    text_el(b, ylabel_x, cy, "middle", FS_LABEL, "ylabel", rot, p->y.label);
  }
  if (pl->has_y2 && p->y2.label) {
    double cy = 0.5 * (bx->t + bx->b);
    char rot[96];
    snprintf(rot, sizeof rot, " transform=\"rotate(90 %.1f %.1f)\"", y2label_x, cy);
    text_el(b, y2label_x, cy, "middle", FS_LABEL, "y2label", rot, p->y2.label);
  }
}

ds_status plot_svg(const plot_figure *f, int xml_decl, ds_buf *out, ds_error *err) {
  if (f->failed) return ds_fail(err, DS_ENOMEM, "the figure is incomplete: out of memory or a bad panel number");
  panel_layout pl[PLOT_MAX_PANELS];
  memset(pl, 0, sizeof pl);
  double W = f->width, H = f->height;

  /* ranges and scales */
  range shared = { 0, 0, 0 };
  int shared_points = 0;
  /* tick density follows the axis length (about one per 100 px across and
  ** 55 px up), estimated before the exact layout is known */
  double wsum0 = 0;
  for (int i = 0; i < f->np; i++) wsum0 += f->p[i].weight;
  int xtarget = (int)fmax(4, lround(W / 100));
  if (f->share_x)
    for (int i = 0; i < f->np; i++) x_range(&f->p[i], &shared, &shared_points);
  for (int i = 0; i < f->np; i++) {
    const plot_panel *p = &f->p[i];
    panel_layout *L = &pl[i];
    ds_status st;
    if (p->x.ncat) {
      L->xs.cat = 1;
      L->xs.lo = -0.5;
      L->xs.hi = (double)p->x.ncat - 0.5;
    } else {
      range xr = { 0, 0, 0 };
      int has_points = 0;
      if (f->share_x) {
        xr = shared;
        has_points = shared_points;
      } else {
        x_range(p, &xr, &has_points);
      }
      /* lines and heat maps fill the x range exactly (a time axis reads
      ** 0..10 s); points get a margin so none sits on the frame */
      st = finish_scale(&L->xs, &p->x, xr, 0, has_points ? 0.04 : 0, 0, xtarget, "x", i, err);
      if (st != DS_OK) return st;
    }
    range yr = { 0, 0, 0 };
    y_range(p, 0, p->y.log, &yr);
    L->heat = panel_heatmap(p);
    int loose = !L->heat; /* a heat map fills the panel: tight y like x */
    int ytarget = (int)fmax(3, lround((H - 110) * p->weight / wsum0 / 55));
    int ypoints = 0;
    for (size_t k = 0; k < p->ns; k++)
      if (p->s[k]->kind == PLOT_POINTS && !p->s[k]->y2) ypoints = 1;
    /* markers get a margin so none sits on the frame */
    st = finish_scale(&L->ys, &p->y, yr, loose, ypoints && !L->heat ? 0.04 : 0, p->y.log, ytarget, "y", i, err);
    if (st != DS_OK) return st;
    L->has_y2 = panel_has_y2(p);
    if (L->has_y2) {
      range y2r = { 0, 0, 0 };
      y_range(p, 1, 0, &y2r);
      st = finish_scale(&L->y2s, &p->y2, y2r, 1, 0, 0, 6, "y2", i, err);
      if (st != DS_OK) return st;
    }
    if (L->heat) {
      range zr = { 0, 0, 0 };
      for (size_t k = 0; k < L->heat->nx * L->heat->ny; k++) range_add(&zr, L->heat->z[k], 0);
      if (!zr.any) return ds_fail(err, DS_EINVAL, "panel %d: the surface has no finite value", i + 1);
      L->zlo = zr.lo;
      L->zhi = zr.hi;
      if (L->zhi == L->zlo) {
        L->zlo -= 0.5;
        L->zhi += 0.5;
      }
      plot_nice_ticks(L->zlo, L->zhi, L->heat->contours > 0 ? L->heat->contours + 1 : 6, 0, &L->zt);
    }
  }

  /* horizontal layout: the widest y tick labels of all panels set one left
  ** margin so stacked panels line up */
  double ylab_w = 0, y2lab_w = 0;
  int any_ylabel = 0, any_y2 = 0, any_y2label = 0, any_heat = 0;
  double heat_w = 0;
  for (int i = 0; i < f->np; i++) {
    double w = tick_label_width(&pl[i].ys.ticks);
    if (w > ylab_w) ylab_w = w;
    if (f->p[i].y.label) any_ylabel = 1;
    if (pl[i].has_y2) {
      any_y2 = 1;
      double w2 = tick_label_width(&pl[i].y2s.ticks);
      if (w2 > y2lab_w) y2lab_w = w2;
      if (f->p[i].y2.label) any_y2label = 1;
    }
    if (pl[i].heat) {
      any_heat = 1;
      double wz = tick_label_width(&pl[i].zt) + 14 + 14 + 10 + (pl[i].heat->label ? 24 : 0);
      if (wz > heat_w) heat_w = wz;
    }
  }
  double left = 12 + (any_ylabel ? 22 : 0) + ylab_w + 10;
  double right = 18;
  if (any_y2) right = 10 + y2lab_w + (any_y2label ? 24 : 0) + 8;
  if (any_heat) right = fmax(right, heat_w + 16);
  double ylabel_x = 12 + 9;
  double y2label_x = W - 8 - 9;

  /* vertical layout */
  double top = f->title ? 34 : 10;
  double fixed = top + 8;
  for (int i = 0; i < f->np; i++) {
    panel_layout *L = &pl[i];
    L->legend = layout_legend(&f->p[i], W - left - right);
    L->show_x_ticks = !f->share_x || i == f->np - 1;
    double bottom_space = 8;
    if (L->show_x_ticks) {
      bottom_space = 22 + (f->p[i].x.label ? 20 : 0);
      if (L->xs.cat) {
        /* categories rotate when their labels would collide */
        double slot = (W - left - right) / (double)f->p[i].x.ncat, widest = 0;
        for (size_t c = 0; c < f->p[i].x.ncat; c++)
          widest = fmax(widest, text_width(f->p[i].x.cats[c], FS_TICK));
        if (widest > slot - 6) {
          L->rotate_cats = (int)fmin(widest * 0.6 + 14, 110);
          bottom_space = L->rotate_cats + 10 + (f->p[i].x.label ? 20 : 0);
        }
      }
    }
    fixed += L->legend.height + bottom_space + 6;
    L->bx.b = bottom_space; /* stash until heights are known */
  }
  double avail = H - fixed;
  if (avail < 40 * f->np) return ds_fail(err, DS_EINVAL, "the figure is too small (%gx%g px) for its panels and legend", W, H);
  double wsum = 0;
  for (int i = 0; i < f->np; i++) wsum += f->p[i].weight;
  double y = top;
  for (int i = 0; i < f->np; i++) {
    panel_layout *L = &pl[i];
    double bottom_space = L->bx.b;
    L->legend_top = y;
    y += L->legend.height + 6;
    double h = avail * f->p[i].weight / wsum;
    L->bx.l = left;
    L->bx.r = W - right;
    L->bx.t = y;
    L->bx.b = y + h;
    y += h + bottom_space;
    L->xs.p0 = L->bx.l;
    L->xs.p1 = L->bx.r;
    L->ys.p0 = L->bx.b;
    L->ys.p1 = L->bx.t;
    L->y2s.p0 = L->bx.b;
    L->y2s.p1 = L->bx.t;
  }

  /* document */
  if (xml_decl) ds_buf_puts(out, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
  ds_buf_printf(out, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%g\" height=\"%g\" viewBox=\"0 0 %g %g\""
                       " font-family=\"" FONT "\" role=\"img\"",
                  W, H, W, H);
  if (f->title) {
    ds_buf_puts(out, " aria-label=\"");
    plot_buf_xml(out, f->title);
    ds_buf_puts(out, "\"");
  }
  ds_buf_puts(out, ">\n");
  if (f->title) {
    ds_buf_puts(out, "<title>");
    plot_buf_xml(out, f->title);
    ds_buf_puts(out, "</title>\n");
  }
  rect_el(out, 0, 0, W, H, "#ffffff", " class=\"background\"");
  ds_buf_puts(out, "\n");
  if (f->title) {
    text_el(out, W / 2, 22, "middle", FS_TITLE, "title", " font-weight=\"bold\"", f->title);
    ds_buf_puts(out, "\n");
  }
  for (int i = 0; i < f->np; i++) {
    const plot_panel *p = &f->p[i];
    panel_layout *L = &pl[i];
    ds_buf_printf(out, "<g class=\"panel\" data-panel=\"%d\">\n", i + 1);
    draw_axes(out, p, L);
    /* heat maps and bars first, lines and points over them, reference
    ** lines on top so the truth is never hidden */
    static const plot_kind order[] = { PLOT_HEATMAP, PLOT_RECTS, PLOT_ERRORBARS, PLOT_LINE, PLOT_POINTS, PLOT_HLINE, PLOT_VLINE };
    for (size_t o = 0; o < sizeof order / sizeof order[0]; o++)
      for (size_t k = 0; k < p->ns; k++)
        if (p->s[k]->kind == order[o]) {
          draw_series(out, p, k, L);
          ds_buf_puts(out, "\n");
        }
    draw_frame(out, p, L);
    ds_buf_puts(out, "\n");
    draw_axis_labels(out, p, L, ylabel_x, y2label_x);
    draw_legend(out, p, L);
    if (L->heat) draw_colorbar(out, L);
    ds_buf_puts(out, "</g>\n");
  }
  ds_buf_puts(out, "</svg>\n");
  if (out->oom) return ds_fail(err, DS_ENOMEM, "out of memory rendering the figure");
  return DS_OK;
}

ds_status plot_save(const plot_figure *f, const char *path, ds_error *err) {
  ds_buf b;
  ds_buf_init(&b);
  ds_status st = plot_svg(f, 1, &b, err);
  if (st == DS_OK) st = plot_write_file(path, b.data, b.len, err);
  ds_buf_free(&b);
  return st;
}

/* ================================================================= kinds */

static ds_status need(plot_figure *f, ds_error *err) {
  if (f->failed) return ds_fail(err, DS_ENOMEM, "out of memory building the figure");
  return DS_OK;
}

static ds_status check_finite_any(const double *v, size_t n, const char *what, ds_error *err) {
  for (size_t i = 0; i < n; i++)
    if (isfinite(v[i])) return DS_OK;
  return ds_fail(err, DS_EINVAL, "%s has no finite value to plot", what);
}

ds_status plot_time_history(plot_figure *f, const double *t, size_t n, const plot_channel *ch, size_t nch,
                            const plot_channel *ch2, size_t nch2, ds_error *err) {
  if (n == 0) return ds_fail(err, DS_EINVAL, "the time history has no samples");
  if (nch == 0) return ds_fail(err, DS_EINVAL, "no channel to plot");
  ds_status st = check_finite_any(t, n, "the time channel", err);
  if (st != DS_OK) return st;
  plot_set_kind(f, "time history");
  for (size_t c = 0; c < nch; c++) plot_line(f, 0, t, ch[c].y, n, ch[c].name);
  if (nch == 1) plot_set_ylabel(f, 0, ch[0].name);
  if (nch2 > 0) {
    int p2 = plot_add_panel(f, 1);
    if (p2 < 0) return ds_fail(err, DS_EINVAL, "the figure already has %d panels", PLOT_MAX_PANELS);
    plot_share_x(f, 1);
    /* the second panel continues the palette so no two channels share a colour */
    for (size_t c = 0; c < nch2; c++) {
      plot_series *s = plot_line(f, p2, t, ch2[c].y, n, ch2[c].name);
      if (s) snprintf(s->color, sizeof s->color, "%s", palette[(nch + c) % NPALETTE]);
    }
    if (nch2 == 1) plot_set_ylabel(f, p2, ch2[0].name);
    plot_set_xlabel(f, p2, "t [s]");
  } else {
    plot_set_xlabel(f, 0, "t [s]");
  }
  return need(f, err);
}

ds_status plot_smoothing(plot_figure *f, const double *t, const double *measured, const double *smoothed,
                         size_t n, const char *name, ds_error *err) {
  if (n == 0) return ds_fail(err, DS_EINVAL, "nothing to plot: no samples");
  double *res = malloc(n * sizeof *res);
  if (!res) return ds_fail(err, DS_ENOMEM, "out of memory (%zu samples)", n);
  for (size_t i = 0; i < n; i++) res[i] = measured[i] - smoothed[i];
  plot_set_kind(f, "smoothing");
  f->p[0].weight = 2;
  int p2 = plot_add_panel(f, 1);
  if (p2 < 0) {
    free(res);
    return ds_fail(err, DS_EINVAL, "the figure already has %d panels", PLOT_MAX_PANELS);
  }
  plot_share_x(f, 1);
  /* thousands of markers make a heavy page; past that the measured signal
  ** is drawn as a thin translucent line, which reads the same */
  int dense = n > 1500;
  plot_series *m = dense ? plot_line(f, 0, t, measured, n, "measured") : plot_points(f, 0, t, measured, n, "measured");
  if (m) {
    snprintf(m->color, sizeof m->color, "#7f7f7f");
    m->opacity = dense ? 0.6 : 0.7;
    m->width = 1;
    m->marker_size = 2.2;
  }
  plot_series *s = plot_line(f, 0, t, smoothed, n, "smoothed");
  if (s) {
    snprintf(s->color, sizeof s->color, "%s", palette[0]);
    s->width = 2;
  }
  plot_series *r = dense ? plot_line(f, p2, t, res, n, "residual") : plot_points(f, p2, t, res, n, "residual");
  if (r) {
    snprintf(r->color, sizeof r->color, "%s", palette[3]);
    r->width = 1;
    r->marker_size = 2;
  }
  plot_series *z = plot_hline(f, p2, 0, NULL);
  if (z) {
    snprintf(z->color, sizeof z->color, "#444444");
    z->dash = PLOT_DOTTED;
    z->width = 1;
  }
  free(res);
  char label[160];
  const char *nm = name && *name ? name : "signal";
  plot_set_ylabel(f, 0, nm);
  snprintf(label, sizeof label, "%s - smoothed", nm);
  plot_set_ylabel(f, p2, label);
  plot_set_legend(f, p2, 0);
  plot_set_xlabel(f, p2, "t [s]");
  return need(f, err);
}

ds_status plot_spectrum(plot_figure *f, const double *freq, const double *power, size_t n, double cutoff,
                        ds_error *err) {
  if (n == 0) return ds_fail(err, DS_EINVAL, "the spectrum has no values");
  double *p = malloc(n * sizeof *p);
  if (!p) return ds_fail(err, DS_ENOMEM, "out of memory (%zu values)", n);
  int any = 0;
  for (size_t i = 0; i < n; i++) {
    p[i] = power[i] > 0 && isfinite(power[i]) ? power[i] : NAN;
    if (p[i] > 0) any = 1;
  }
  if (!any) {
    free(p);
    return ds_fail(err, DS_EINVAL, "the spectrum has no positive value for its log axis");
  }
  plot_set_kind(f, "spectrum");
  plot_series *s = plot_line(f, 0, freq, p, n, "power");
  free(p);
  if (s) s->width = 1.3;
  plot_set_ylog(f, 0, 1);
  if (isfinite(cutoff) && cutoff > 0) {
    char label[96];
    snprintf(label, sizeof label, "Wiener cutoff %.4g Hz", cutoff);
    plot_series *v = plot_vline(f, 0, cutoff, label);
    if (v) {
      snprintf(v->color, sizeof v->color, "%s", palette[3]);
      v->dash = PLOT_DASHED;
    }
  } else if (!isnan(cutoff)) {
    return ds_fail(err, DS_EINVAL, "the cutoff must be a positive frequency (got %g)", cutoff);
  }
  plot_set_xlabel(f, 0, "frequency [Hz]");
  plot_set_ylabel(f, 0, "power");
  return need(f, err);
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* Linear-interpolation quantile of sorted v (type 7, as R's default). */
static double quantile(const double *v, size_t n, double q) {
  double h = (double)(n - 1) * q;
  size_t i = (size_t)floor(h);
  if (i + 1 >= n) return v[n - 1];
  return v[i] + (h - (double)i) * (v[i + 1] - v[i]);
}

ds_status plot_histogram(plot_figure *f, const double *v, size_t n, const plot_hist_opts *o, double *mean_out,
                         double *sd_out, ds_error *err) {
  if (n == 0) return ds_fail(err, DS_EINVAL, "no values to put in a histogram");
  /* Non-finite values (a campaign marks failed runs with NaN) have no bin:
  ** they are left out and the legend says how many. */
  double *s = malloc(n * sizeof *s);
  if (!s) return ds_fail(err, DS_ENOMEM, "out of memory (%zu values)", n);
  size_t dropped = 0, m = 0;
  for (size_t i = 0; i < n; i++) {
    if (isfinite(v[i])) s[m++] = v[i];
    else dropped++;
  }
  if (m == 0) {
    free(s);
    return ds_fail(err, DS_EINVAL, "none of the %zu values is finite: nothing to put in a histogram", n);
  }
  n = m;
  qsort(s, n, sizeof *s, cmp_double);
  double mean = 0;
  for (size_t i = 0; i < n; i++) mean += s[i];
  mean /= (double)n;
  double ss = 0;
  for (size_t i = 0; i < n; i++) ss += (s[i] - mean) * (s[i] - mean);
  double sd = n > 1 ? sqrt(ss / (double)(n - 1)) : 0;
  if (mean_out) *mean_out = mean;
  if (sd_out) *sd_out = sd;
  double lo = s[0], hi = s[n - 1];
  int bins = o->bins;
  if (bins <= 0) {
    double iqr = quantile(s, n, 0.75) - quantile(s, n, 0.25);
    if (iqr > 0 && hi > lo) {
      double h = 2 * iqr / cbrt((double)n); /* Freedman-Diaconis */
      bins = (int)ceil((hi - lo) / h);
    } else {
      bins = (int)ceil(log2((double)n)) + 1; /* Sturges */
    }
    if (bins < 1) bins = 1;
    if (bins > 100) bins = 100;
  }
  if (bins > 10000) {
    free(s);
    return ds_fail(err, DS_EINVAL, "%d bins is too many (at most 10000)", bins);
  }
  if (!(hi > lo)) {
    double d = lo != 0 ? fabs(lo) * 0.05 : 0.5;
    lo -= d;
    hi += d;
  }
  double w = (hi - lo) / bins;
  double *x0 = calloc((size_t)bins * 4, sizeof *x0);
  if (!x0) {
    free(s);
    return ds_fail(err, DS_ENOMEM, "out of memory (%d bins)", bins);
  }
  double *x1 = x0 + bins, *y0 = x1 + bins, *y1 = y0 + bins;
  for (size_t i = 0; i < n; i++) {
    int k = (int)floor((s[i] - lo) / w);
    if (k >= bins) k = bins - 1; /* the top edge belongs to the last bin */
    if (k < 0) k = 0;
    y1[k] += 1;
  }
  double yscale = o->density ? 1.0 / ((double)n * w) : 1.0;
  for (int k = 0; k < bins; k++) {
    x0[k] = lo + k * w;
    x1[k] = lo + (k + 1) * w;
    y0[k] = 0;
    y1[k] *= yscale;
  }
  plot_set_kind(f, "histogram");
  char label[128];
  if (dropped)
    snprintf(label, sizeof label, "estimates (n = %zu; %zu not finite, left out)", n, dropped);
  else
    snprintf(label, sizeof label, "estimates (n = %zu)", n);
  plot_series *r = plot_rects(f, 0, x0, x1, y0, y1, (size_t)bins, label);
  if (r) snprintf(r->color, sizeof r->color, "%s", palette[0]);
  free(x0);
  if (o->normal_fit && sd > 0) {
    enum { NP = 200 };
    double xs[NP], ys[NP];
    double a = fmin(lo, mean - 3.5 * sd), b = fmax(hi, mean + 3.5 * sd);
    /* keep the curve to the histogram's neighbourhood */
    a = fmax(a, lo - 0.5 * (hi - lo));
    b = fmin(b, hi + 0.5 * (hi - lo));
    double k = o->density ? 1.0 : (double)n * w;
    for (int i = 0; i < NP; i++) {
      xs[i] = a + (b - a) * i / (NP - 1);
      double zz = (xs[i] - mean) / sd;
      ys[i] = k * exp(-0.5 * zz * zz) / (sd * sqrt(2 * M_PI));
    }
    snprintf(label, sizeof label, "normal fit (mean %.4g, sd %.3g)", mean, sd);
    plot_series *c = plot_line(f, 0, xs, ys, NP, label);
    if (c) {
      snprintf(c->color, sizeof c->color, "#222222");
      c->width = 1.8;
    }
  }
  if (isfinite(o->truth)) {
    snprintf(label, sizeof label, "truth = %.6g", o->truth);
    plot_series *t = plot_vline(f, 0, o->truth, label);
    if (t) {
      snprintf(t->color, sizeof t->color, "%s", palette[3]);
      t->dash = PLOT_DASHED;
      t->width = 2.2;
    }
  }
  free(s);
  plot_set_ylabel(f, 0, o->density ? "density" : "count");
  return need(f, err);
}

ds_status plot_scatter(plot_figure *f, const double *x, const double *y, size_t n, const char *label,
                       int has_ref, double ref_slope, double ref_intercept, const char *ref_label, int fit,
                       ds_error *err) {
  if (n == 0) return ds_fail(err, DS_EINVAL, "no points to plot");
  double xmin = HUGE_VAL, xmax = -HUGE_VAL, sx = 0, sy = 0;
  size_t m = 0;
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(x[i]) || !isfinite(y[i])) continue;
    xmin = fmin(xmin, x[i]);
    xmax = fmax(xmax, x[i]);
    sx += x[i];
    sy += y[i];
    m++;
  }
  if (m == 0) return ds_fail(err, DS_EINVAL, "no point has finite x and y");
  plot_set_kind(f, "scatter");
  plot_series *p = plot_points(f, 0, x, y, n, label);
  if (p) {
    p->opacity = 0.8;
    p->marker_size = 3.2;
  }
  if (has_ref) {
    if (!isfinite(ref_slope) || !isfinite(ref_intercept))
      return ds_fail(err, DS_EINVAL, "the reference line needs a finite slope and intercept");
    if (ref_slope == 0) {
      plot_series *h = plot_hline(f, 0, ref_intercept, ref_label ? ref_label : "reference");
      if (h) {
        snprintf(h->color, sizeof h->color, "%s", palette[3]);
        h->dash = PLOT_DASHED;
        h->width = 2;
      }
    } else {
      double lx[2] = { xmin, xmax }, ly[2] = { ref_intercept + ref_slope * xmin, ref_intercept + ref_slope * xmax };
      plot_series *l = plot_line(f, 0, lx, ly, 2, ref_label ? ref_label : "reference");
      if (l) {
        snprintf(l->color, sizeof l->color, "%s", palette[3]);
        l->dash = PLOT_DASHED;
        l->width = 2;
      }
    }
  }
  if (fit && m >= 2) {
    double mx = sx / (double)m, my = sy / (double)m, sxx = 0, sxy = 0;
    for (size_t i = 0; i < n; i++) {
      if (!isfinite(x[i]) || !isfinite(y[i])) continue;
      sxx += (x[i] - mx) * (x[i] - mx);
      sxy += (x[i] - mx) * (y[i] - my);
    }
    if (sxx > 0) {
      double b = sxy / sxx, a = my - b * mx;
      double lx[2] = { xmin, xmax }, ly[2] = { a + b * xmin, a + b * xmax };
      char lab[128];
      snprintf(lab, sizeof lab, "least squares: y = %.4g %s %.4g x", a, b < 0 ? "-" : "+", fabs(b));
      plot_series *l = plot_line(f, 0, lx, ly, 2, lab);
      if (l) {
        snprintf(l->color, sizeof l->color, "#222222");
        l->width = 1.5;
      }
    }
  }
  return need(f, err);
}

ds_status plot_bars(plot_figure *f, const char *const *cats, size_t ncat, const char *const *series_names,
                    size_t nser, const double *values, const double *err_hw, ds_error *err) {
  if (ncat == 0 || nser == 0) return ds_fail(err, DS_EINVAL, "a bar chart needs at least one category and one series");
  for (size_t i = 0; i < ncat * nser; i++)
    if (!isfinite(values[i])) return ds_fail(err, DS_EINVAL, "bar value %zu is %g: bars need finite values", i + 1, values[i]);
  plot_set_kind(f, "bar chart");
  plot_set_categories(f, 0, cats, ncat);
  double *x0 = malloc(ncat * 6 * sizeof *x0);
  if (!x0) return ds_fail(err, DS_ENOMEM, "out of memory");
  double *x1 = x0 + ncat, *y0 = x1 + ncat, *y1 = y0 + ncat, *xc = y1 + ncat, *lo = xc + ncat;
  double group = 0.8, w = group / (double)nser;
  int negative = 0;
  for (size_t s = 0; s < nser; s++) {
    for (size_t c = 0; c < ncat; c++) {
      double v = values[s * ncat + c];
      x0[c] = (double)c - group / 2 + (double)s * w + 0.04 * w;
      x1[c] = x0[c] + 0.92 * w;
      y0[c] = 0;
      y1[c] = v;
      if (v < 0) negative = 1;
    }
    plot_rects(f, 0, x0, x1, y0, y1, ncat, series_names ? series_names[s] : NULL);
  }
  if (err_hw) {
    double *hi = malloc(ncat * sizeof *hi);
    if (!hi) {
      free(x0);
      return ds_fail(err, DS_ENOMEM, "out of memory");
    }
    for (size_t s = 0; s < nser; s++) {
      for (size_t c = 0; c < ncat; c++) {
        double v = values[s * ncat + c], e = fabs(err_hw[s * ncat + c]);
        xc[c] = (double)c - group / 2 + ((double)s + 0.5) * w;
        lo[c] = v - e;
        hi[c] = v + e;
      }
      plot_errorbars(f, 0, xc, lo, hi, ncat);
    }
    free(hi);
  }
  free(x0);
  if (negative) {
    plot_series *z = plot_hline(f, 0, 0, NULL);
    if (z) {
      snprintf(z->color, sizeof z->color, "#444444");
      z->width = 1;
    }
  }
  if (nser == 1 || !series_names) plot_set_legend(f, 0, 0);
  return need(f, err);
}

typedef struct idx_abs {
  size_t i;
  double a;
} idx_abs;

static int cmp_abs_desc(const void *pa, const void *pb) {
  const idx_abs *a = pa, *b = pb;
  if (a->a != b->a) return a->a < b->a ? 1 : -1;
  return a->i < b->i ? -1 : a->i > b->i; /* stable: equal effects keep their order */
}

ds_status plot_pareto(plot_figure *f, const char *const *names, const double *effects, size_t n,
                      double significance, int cumulative, ds_error *err) {
  if (n == 0) return ds_fail(err, DS_EINVAL, "no effects to plot");
  for (size_t i = 0; i < n; i++)
    if (!isfinite(effects[i])) return ds_fail(err, DS_EINVAL, "effect %zu (%s) is %g", i + 1, names[i], effects[i]);
  idx_abs *o = malloc(n * sizeof *o);
  const char **sorted = malloc(n * sizeof *sorted);
  double *buf = malloc(n * 7 * sizeof *buf);
  if (!o || !sorted || !buf) {
    free(o);
    free(sorted);
    free(buf);
    return ds_fail(err, DS_ENOMEM, "out of memory");
  }
  double total = 0;
  for (size_t i = 0; i < n; i++) {
    o[i].i = i;
    o[i].a = fabs(effects[i]);
    total += o[i].a;
  }
  qsort(o, n, sizeof *o, cmp_abs_desc);
  for (size_t k = 0; k < n; k++) sorted[k] = names[o[k].i];
  plot_set_kind(f, "Pareto chart");
  plot_set_categories(f, 0, sorted, n);
  double *x0 = buf, *x1 = x0 + n, *y0 = x1 + n, *y1 = y0 + n, *cx = y1 + n, *cy = cx + n;
  for (int sign = 0; sign < 2; sign++) {
    size_t m = 0;
    for (size_t k = 0; k < n; k++) {
      int positive = effects[o[k].i] >= 0;
      if (positive != (sign == 0)) continue;
      x0[m] = (double)k - 0.38;
      x1[m] = (double)k + 0.38;
      y0[m] = 0;
      y1[m] = o[k].a;
      m++;
    }
    if (m == 0) continue;
    plot_series *r = plot_rects(f, 0, x0, x1, y0, y1, m, sign == 0 ? "positive effect" : "negative effect");
    if (r) snprintf(r->color, sizeof r->color, "%s", palette[sign == 0 ? 0 : 1]);
  }
  if (cumulative && total > 0) {
    double acc = 0;
    for (size_t k = 0; k < n; k++) {
      acc += o[k].a;
      cx[k] = (double)k;
      cy[k] = 100 * acc / total;
    }
    plot_series *l = plot_line(f, 0, cx, cy, n, "cumulative %");
    plot_series *p = plot_points(f, 0, cx, cy, n, NULL);
    if (l) {
      snprintf(l->color, sizeof l->color, "#444444");
      l->y2 = 1;
    }
    if (p) {
      snprintf(p->color, sizeof p->color, "#444444");
      p->y2 = 1;
    }
    plot_set_y2lim(f, 0, 0, 100);
    plot_set_y2label(f, 0, "cumulative [%]");
  }
  if (isfinite(significance) && significance > 0) {
    char label[96];
    snprintf(label, sizeof label, "significance %.4g", significance);
    plot_series *h = plot_hline(f, 0, significance, label);
    if (h) {
      snprintf(h->color, sizeof h->color, "%s", palette[3]);
      h->dash = PLOT_DASHED;
      h->width = 1.8;
    }
  }
  plot_set_ylabel(f, 0, "|effect|");
  free(o);
  free(sorted);
  free(buf);
  return need(f, err);
}

ds_status plot_surface(plot_figure *f, const double *x, size_t nx, const double *y, size_t ny, const double *z,
                       const char *zlabel, int contours, const double *px, const double *py, size_t np,
                       ds_error *err) {
  if (nx < 2 || ny < 2) return ds_fail(err, DS_EINVAL, "a surface needs at least a 2 x 2 grid (got %zu x %zu)", nx, ny);
  for (size_t i = 1; i < nx; i++)
    if (!(x[i] > x[i - 1])) return ds_fail(err, DS_EINVAL, "the x grid must increase (x[%zu] = %g after %g)", i + 1, x[i], x[i - 1]);
  for (size_t j = 1; j < ny; j++)
    if (!(y[j] > y[j - 1])) return ds_fail(err, DS_EINVAL, "the y grid must increase (y[%zu] = %g after %g)", j + 1, y[j], y[j - 1]);
  int any = 0;
  for (size_t k = 0; k < nx * ny && !any; k++) any = isfinite(z[k]);
  if (!any) return ds_fail(err, DS_EINVAL, "the surface has no finite value");
  if (contours < 0 || contours > 40) return ds_fail(err, DS_EINVAL, "contours must be between 0 and 40 (got %d)", contours);
  plot_set_kind(f, "response surface");
  plot_heatmap(f, 0, x, nx, y, ny, z, zlabel, contours);
  if (np > 0) {
    plot_series *p = plot_points(f, 0, px, py, np, "design points");
    if (p) {
      snprintf(p->color, sizeof p->color, "#111111");
      p->marker_size = 4;
      p->marker = PLOT_CIRCLE;
    }
  }
  /* the grid sets the range: design points outside it are clipped */
  plot_set_xlim(f, 0, x[0], x[nx - 1]);
  plot_set_ylim(f, 0, y[0], y[ny - 1]);
  return need(f, err);
}
