/*
** report.c — the report engine (report.h): blocks, the reproducibility
** stamp, number formatting with uncertainty, and the HTML and Markdown
** writers. Prose goes through libcmark (safe mode); code blocks get a small
** Lua highlighter so literate reports read like the script.
*/
#include "report.h"

#include <cmark.h>
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sha256.h"
#include "versions.h"

typedef enum bkind { B_TEXT, B_CODE, B_OUTPUT, B_ERROR, B_FIGURE, B_TABLE } bkind;

typedef struct block {
  bkind kind;
  char *text;     /* markdown, code, output, error text, or SVG */
  char *caption;  /* figure, table */
  char *lang;     /* code */
  int flags;
  size_t ncol, nrow;
  char **header;
  rpt_cell *cells; /* text cells own their strings */
} block;

typedef struct kv {
  char *k, *v;
} kv;

struct rpt_report {
  char *title;
  block *b;
  size_t n, cap;
  kv *seeds, *notes;
  size_t nseeds, nnotes;
  char *script;
  char hash[65];
  int has_hash;
};

rpt_report *rpt_new(const char *title) {
  rpt_report *r = calloc(1, sizeof *r);
  if (!r) return NULL;
  r->title = ds_strdup(title && *title ? title : "dynstab report");
  if (!r->title) {
    free(r);
    return NULL;
  }
  return r;
}

static void block_free(block *b) {
  free(b->text);
  free(b->caption);
  free(b->lang);
  for (size_t i = 0; i < b->ncol; i++) free(b->header ? b->header[i] : NULL);
  free(b->header);
  if (b->cells)
    for (size_t i = 0; i < b->ncol * b->nrow; i++)
      if (b->cells[i].kind == RPT_CELL_TEXT) free((char *)b->cells[i].text);
  free(b->cells);
}

static void kv_free(kv *a, size_t n) {
  for (size_t i = 0; i < n; i++) {
    free(a[i].k);
    free(a[i].v);
  }
  free(a);
}

void rpt_free(rpt_report *r) {
  if (!r) return;
  for (size_t i = 0; i < r->n; i++) block_free(&r->b[i]);
  free(r->b);
  kv_free(r->seeds, r->nseeds);
  kv_free(r->notes, r->nnotes);
  free(r->script);
  free(r->title);
  free(r);
}

const char *rpt_title(const rpt_report *r) { return r->title; }

void rpt_set_title(rpt_report *r, const char *title) {
  char *t = ds_strdup(title && *title ? title : "dynstab report");
  if (!t) return;
  free(r->title);
  r->title = t;
}

size_t rpt_block_count(const rpt_report *r) { return r->n; }

size_t rpt_figure_count(const rpt_report *r) {
  size_t k = 0;
  for (size_t i = 0; i < r->n; i++) k += r->b[i].kind == B_FIGURE;
  return k;
}

static block *push_block(rpt_report *r, bkind kind, ds_error *err) {
  if (r->n == r->cap) {
    size_t cap = r->cap ? 2 * r->cap : 16;
    block *b = realloc(r->b, cap * sizeof *b);
    if (!b) {
      ds_fail(err, DS_ENOMEM, "out of memory adding to the report");
      return NULL;
    }
    r->b = b;
    r->cap = cap;
  }
  block *b = &r->b[r->n];
  memset(b, 0, sizeof *b);
  b->kind = kind;
  return b;
}

static ds_status add_text_block(rpt_report *r, bkind kind, const char *text, ds_error *err) {
  block *b = push_block(r, kind, err);
  if (!b) return DS_ENOMEM;
  b->text = ds_strdup(text ? text : "");
  if (!b->text) return ds_fail(err, DS_ENOMEM, "out of memory adding to the report");
  r->n++;
  return DS_OK;
}

ds_status rpt_text(rpt_report *r, const char *md, ds_error *err) { return add_text_block(r, B_TEXT, md, err); }
ds_status rpt_output(rpt_report *r, const char *t, ds_error *err) { return add_text_block(r, B_OUTPUT, t, err); }
ds_status rpt_error(rpt_report *r, const char *t, ds_error *err) { return add_text_block(r, B_ERROR, t, err); }

ds_status rpt_code(rpt_report *r, const char *code, const char *lang, int flags, ds_error *err) {
  ds_status st = add_text_block(r, B_CODE, code, err);
  if (st != DS_OK) return st;
  block *b = &r->b[r->n - 1];
  b->flags = flags;
  b->lang = ds_strdup(lang && *lang ? lang : "lua");
  if (!b->lang) return ds_fail(err, DS_ENOMEM, "out of memory adding to the report");
  return DS_OK;
}

/* ------------------------------------------------ SVG handed in as text */

/* A figure's SVG is copied into the HTML and written as an .svg file beside
** the Markdown, where no Content-Security-Policy protects the reader: so
** only drawing is let in. Elements come from an allow-list; event
** attributes (on...), links other than to "#fragment" or an embedded
** raster image, CSS that fetches (url() to anything but #fragment,
** @import, expression()), DOCTYPE/ENTITY declarations, processing
** instructions and CDATA are refused with a message saying what and where
** — refused rather than stripped, so the author learns the figure is not
** what they meant. Names compare case-insensitively, as an HTML parser
** reads inline SVG. */
static const char *const svg_elements[] = {
  "svg", "g", "path", "line", "polyline", "polygon", "rect", "circle", "ellipse", "text", "tspan", "title",
  "desc", "defs", "clippath", "mask", "pattern", "marker", "symbol", "use", "lineargradient", "radialgradient",
  "stop", "metadata", "image", "style", NULL,
};

static int ascii_lower(int c) { return c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c; }

static int starts_with_ci(const char *s, size_t n, const char *prefix) {
  size_t k = strlen(prefix);
  if (n < k) return 0;
  for (size_t i = 0; i < k; i++)
    if (ascii_lower((unsigned char)s[i]) != prefix[i]) return 0;
  return 1;
}

static size_t line_of(const char *start, const char *at) {
  size_t line = 1;
  for (const char *p = start; p < at; p++) line += *p == '\n';
  return line;
}

/* CSS (a style attribute or a <style> element's text) that could fetch or run. */
static const char *css_problem(const char *s, size_t n) {
  for (size_t i = 0; i < n; i++) {
    if (starts_with_ci(s + i, n - i, "@import")) return "@import";
    if (starts_with_ci(s + i, n - i, "expression(")) return "expression()";
    if (starts_with_ci(s + i, n - i, "javascript:")) return "javascript:";
    if (starts_with_ci(s + i, n - i, "url(")) {
      size_t j = i + 4;
      while (j < n && (s[j] == ' ' || s[j] == '\'' || s[j] == '"')) j++;
      if (j >= n || s[j] != '#') return "url() to something other than #fragment";
    }
  }
  return NULL;
}

static ds_status svg_refuse(ds_error *err, const char *svg, const char *at, const char *what, const char *name,
                            size_t len) {
  return ds_fail(err, DS_EINVAL,
                 "the figure's SVG has %s '%.*s' (line %zu): a report carries drawings only — no scripts, event "
                 "attributes, foreign objects or links that fetch. Remove it, or draw the figure with plot.*",
                 what, (int)(len > 60 ? 60 : len), name, line_of(svg, at));
}

static ds_status svg_check(const char *svg, size_t n, ds_error *err) {
  const char *p = svg, *end = svg + n;
  while ((p = memchr(p, '<', (size_t)(end - p))) != NULL) {
    const char *tag = p;
    if (end - p >= 4 && !memcmp(p, "<!--", 4)) {
      const char *close = NULL;
      for (const char *q = p + 4; q + 3 <= end; q++)
        if (!memcmp(q, "-->", 3)) { close = q; break; }
      if (!close) return svg_refuse(err, svg, tag, "an unclosed", "<!--", 4);
      p = close + 3;
      continue;
    }
    if (end - p >= 2 && (p[1] == '!' || p[1] == '?'))
      return svg_refuse(err, svg, tag, p[1] == '!' ? "a declaration" : "a processing instruction", p,
                        (size_t)(memchr(p, '>', (size_t)(end - p)) ? (const char *)memchr(p, '>', (size_t)(end - p)) - p + 1 : 2));
    if (end - p >= 2 && p[1] == '/') {
      const char *gt = memchr(p, '>', (size_t)(end - p));
      p = gt ? gt + 1 : end;
      continue;
    }
    /* element name, without an svg: prefix */
    const char *name = ++p;
    while (p < end && (isalnum((unsigned char)*p) || *p == ':' || *p == '_' || *p == '-' || *p == '.')) p++;
    size_t nlen = (size_t)(p - name);
    const char *local = name;
    if (starts_with_ci(name, nlen, "svg:")) local += 4;
    size_t llen = (size_t)(p - local);
    int allowed = 0;
    for (int i = 0; svg_elements[i] && !allowed; i++)
      allowed = llen == strlen(svg_elements[i]) && starts_with_ci(local, llen, svg_elements[i]);
    if (!allowed) return svg_refuse(err, svg, tag, "the element", name, nlen);
    int is_style = llen == 5 && starts_with_ci(local, llen, "style");
    /* attributes */
    for (;;) {
      while (p < end && isspace((unsigned char)*p)) p++;
      if (p >= end) return svg_refuse(err, svg, tag, "an unclosed tag", name, nlen);
      if (*p == '>' || (*p == '/' && p + 1 < end && p[1] == '>')) break;
      const char *an = p;
      while (p < end && !isspace((unsigned char)*p) && *p != '=' && *p != '>' && *p != '/') p++;
      size_t alen = (size_t)(p - an);
      if (alen == 0) return svg_refuse(err, svg, tag, "a malformed tag", name, nlen);
      const char *val = NULL;
      size_t vlen = 0;
      while (p < end && isspace((unsigned char)*p)) p++;
      if (p < end && *p == '=') {
        p++;
        while (p < end && isspace((unsigned char)*p)) p++;
        if (p < end && (*p == '"' || *p == '\'')) {
          char q = *p++;
          val = p;
          while (p < end && *p != q) p++;
          if (p >= end) return svg_refuse(err, svg, tag, "an unclosed attribute", an, alen);
          vlen = (size_t)(p - val);
          p++;
        } else {
          val = p;
          while (p < end && !isspace((unsigned char)*p) && *p != '>') p++;
          vlen = (size_t)(p - val);
        }
      }
      /* the local name of the attribute, without a prefix such as xlink: */
      const char *colon = memchr(an, ':', alen);
      const char *aloc = colon ? colon + 1 : an;
      size_t aloclen = (size_t)(an + alen - aloc);
      if (starts_with_ci(aloc, aloclen, "on")) return svg_refuse(err, svg, tag, "the event attribute", an, alen);
      if (aloclen == 4 && starts_with_ci(aloc, aloclen, "href") && val) {
        const char *v = val;
        size_t k = vlen;
        while (k && isspace((unsigned char)*v)) v++, k--;
        int ok = (k && v[0] == '#') || starts_with_ci(v, k, "data:image/png") || starts_with_ci(v, k, "data:image/jpeg") ||
                 starts_with_ci(v, k, "data:image/gif") || starts_with_ci(v, k, "data:image/webp");
        if (!ok) return svg_refuse(err, svg, tag, "a link", val, vlen);
      }
      if (val && css_problem(val, vlen)) return svg_refuse(err, svg, tag, "CSS with", css_problem(val, vlen), strlen(css_problem(val, vlen)));
    }
    const char *gt = memchr(p, '>', (size_t)(end - p));
    p = gt ? gt + 1 : end;
    if (is_style && !(gt > tag && gt[-1] == '/')) {
      /* the style sheet's text, up to </style> */
      const char *close = NULL;
      for (const char *q = p; q + 8 <= end; q++)
        if (starts_with_ci(q, (size_t)(end - q), "</style")) { close = q; break; }
      if (!close) return svg_refuse(err, svg, tag, "an unclosed", "<style>", 7);
      const char *why = css_problem(p, (size_t)(close - p));
      if (why) return svg_refuse(err, svg, tag, "CSS with", why, strlen(why));
      if (memchr(p, '<', (size_t)(close - p))) return svg_refuse(err, svg, tag, "markup inside", "<style>", 7);
      p = close;
    }
  }
  return DS_OK;
}

ds_status rpt_figure(rpt_report *r, const char *svg, const char *caption, ds_error *err) {
  if (!svg) return ds_fail(err, DS_EINVAL, "the figure has no SVG text");
  const char *start = strstr(svg, "<svg");
  if (!start) return ds_fail(err, DS_EINVAL, "the figure is not SVG (no <svg> element)");
  const char *end = strstr(start, "</svg>");
  if (!end) return ds_fail(err, DS_EINVAL, "the figure's SVG is not closed (no </svg>)");
  /* only the element is kept (what comes before or after it is dropped), and checked */
  ds_status st = svg_check(start, (size_t)(end + 6 - start), err);
  if (st != DS_OK) return st;
  st = add_text_block(r, B_FIGURE, start, err);
  if (st != DS_OK) return st;
  block *b = &r->b[r->n - 1];
  b->text[end + 6 - start] = '\0'; /* drop anything after the element */
  if (caption && *caption) {
    b->caption = ds_strdup(caption);
    if (!b->caption) return ds_fail(err, DS_ENOMEM, "out of memory adding to the report");
  }
  return DS_OK;
}

ds_status rpt_table(rpt_report *r, const char *const *header, size_t ncol, const rpt_cell *cells, size_t nrow,
                    const char *caption, ds_error *err) {
  if (ncol == 0) return ds_fail(err, DS_EINVAL, "a table needs at least one column");
  block *b = push_block(r, B_TABLE, err);
  if (!b) return DS_ENOMEM;
  b->ncol = ncol;
  b->nrow = nrow;
  b->header = calloc(ncol, sizeof *b->header);
  b->cells = calloc(ncol * (nrow ? nrow : 1), sizeof *b->cells);
  int oom = !b->header || !b->cells;
  for (size_t c = 0; c < ncol && !oom; c++) oom = !(b->header[c] = ds_strdup(header[c] ? header[c] : ""));
  for (size_t i = 0; i < ncol * nrow && !oom; i++) {
    b->cells[i] = cells[i];
    if (cells[i].kind == RPT_CELL_TEXT) {
      b->cells[i].text = ds_strdup(cells[i].text ? cells[i].text : "");
      if (!b->cells[i].text) {
        b->cells[i].kind = RPT_CELL_EMPTY;
        oom = 1;
      }
    }
  }
  if (!oom && caption && *caption) oom = !(b->caption = ds_strdup(caption));
  if (oom) {
    block_free(b);
    return ds_fail(err, DS_ENOMEM, "out of memory adding a table to the report");
  }
  r->n++;
  return DS_OK;
}

static ds_status add_kv(kv **a, size_t *n, const char *k, const char *v, ds_error *err) {
  /* a key given twice keeps the last value: stamping is idempotent */
  for (size_t i = 0; i < *n; i++)
    if (strcmp((*a)[i].k, k) == 0) {
      char *nv = ds_strdup(v ? v : "");
      if (!nv) return ds_fail(err, DS_ENOMEM, "out of memory");
      free((*a)[i].v);
      (*a)[i].v = nv;
      return DS_OK;
    }
  kv *na = realloc(*a, (*n + 1) * sizeof *na);
  if (!na) return ds_fail(err, DS_ENOMEM, "out of memory");
  *a = na;
  na[*n].k = ds_strdup(k);
  na[*n].v = ds_strdup(v ? v : "");
  if (!na[*n].k || !na[*n].v) {
    free(na[*n].k);
    free(na[*n].v);
    return ds_fail(err, DS_ENOMEM, "out of memory");
  }
  (*n)++;
  return DS_OK;
}

ds_status rpt_stamp_seed(rpt_report *r, const char *name, const char *value, ds_error *err) {
  if (!name || !*name) return ds_fail(err, DS_EINVAL, "a seed needs a name");
  return add_kv(&r->seeds, &r->nseeds, name, value, err);
}

ds_status rpt_stamp_note(rpt_report *r, const char *key, const char *value, ds_error *err) {
  if (!key || !*key) return ds_fail(err, DS_EINVAL, "a stamp note needs a key");
  return add_kv(&r->notes, &r->nnotes, key, value, err);
}

ds_status rpt_stamp_script_text(rpt_report *r, const char *path, const char *text, size_t len, ds_error *err) {
  char *p = ds_strdup(path ? path : "(script)");
  if (!p) return ds_fail(err, DS_ENOMEM, "out of memory");
  free(r->script);
  r->script = p;
  dsl_sha256_hex(text, len, r->hash);
  r->has_hash = 1;
  return DS_OK;
}

ds_status rpt_stamp_script(rpt_report *r, const char *path, ds_error *err) {
  FILE *f = fopen(path, "rb");
  if (!f) return ds_fail(err, DS_EIO, "cannot read the script %s: %s", path, strerror(errno));
  dsl_sha256 c;
  dsl_sha256_init(&c);
  char buf[8192];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, f)) > 0) dsl_sha256_update(&c, buf, n);
  int bad = ferror(f);
  fclose(f);
  if (bad) return ds_fail(err, DS_EIO, "cannot read the script %s", path);
  unsigned char d[32];
  dsl_sha256_final(&c, d);
  char *p = ds_strdup(path);
  if (!p) return ds_fail(err, DS_ENOMEM, "out of memory");
  free(r->script);
  r->script = p;
  for (int i = 0; i < 32; i++) snprintf(r->hash + 2 * i, 3, "%02x", d[i]);
  r->has_hash = 1;
  return DS_OK;
}

const char *rpt_script_hash(const rpt_report *r) { return r->has_hash ? r->hash : NULL; }

/* ============================================================== numbers */

static void fix_decimal_comma(char *s) {
  for (; *s; s++)
    if (*s == ',') *s = '.';
}

void rpt_format_number(double v, char *buf, size_t size) {
  double a = fabs(v);
  if (isnan(v)) {
    snprintf(buf, size, "NaN");
  } else if (isinf(v)) {
    snprintf(buf, size, v > 0 ? "inf" : "-inf");
  } else if (v == floor(v) && a < 1e15) {
    snprintf(buf, size, "%.0f", v == 0 ? 0.0 : v);
  } else if (a >= 1e-3 && a < 1e6) {
    /* four significant digits in fixed notation, trailing zeros dropped:
    ** a table is read, not parsed; full precision belongs in the store */
    int dec = 3 - (int)floor(log10(a));
    if (dec < 0) dec = 0;
    snprintf(buf, size, "%.*f", dec, v);
    fix_decimal_comma(buf);
    if (strchr(buf, '.')) {
      size_t n = strlen(buf);
      while (n > 0 && buf[n - 1] == '0') buf[--n] = '\0';
      if (n > 0 && buf[n - 1] == '.') buf[--n] = '\0';
    }
    return;
  } else {
    snprintf(buf, size, "%.4g", v);
  }
  fix_decimal_comma(buf);
}

/* Unicode superscripts for "×10⁻⁵". */
static void superscript(int e, char *buf, size_t size) {
  static const char *const digits[10] = { "\u2070", "\u00b9", "\u00b2", "\u00b3", "\u2074",
                                          "\u2075", "\u2076", "\u2077", "\u2078", "\u2079" };
  char tmp[16];
  snprintf(tmp, sizeof tmp, "%d", e);
  size_t used = 0;
  buf[0] = '\0';
  for (const char *p = tmp; *p && used + 4 < size; p++) {
    const char *s = *p == '-' ? "\u207b" : digits[*p - '0'];
    size_t l = strlen(s);
    memcpy(buf + used, s, l);
    used += l;
    buf[used] = '\0';
  }
}

void rpt_format_uncertain(double v, double u, char *buf, size_t size) {
  if (!isfinite(v) || !isfinite(u) || !(u > 0)) {
    char a[64];
    rpt_format_number(v, a, sizeof a);
    if (u == 0) snprintf(buf, size, "%s \u00b1 0", a);
    else if (isnan(u)) snprintf(buf, size, "%s", a);
    else {
      char b[64];
      rpt_format_number(u, b, sizeof b);
      snprintf(buf, size, "%s \u00b1 %s", a, b);
    }
    return;
  }
  /* two significant digits of u fix the last decimal place shown */
  int eu = (int)floor(log10(u));
  int place = eu - 1;
  double mag = fmax(fabs(v), u);
  int ev = (int)floor(log10(mag));
  if (ev >= 6 || ev < -3) {
    /* engineering notation: a shared power of ten that is a multiple of 3,
    ** the mantissa in [1, 1000), the digits the uncertainty fixes */
    int e3 = 3 * (int)floor(ev / 3.0);
    double s = pow(10, e3);
    int dec = e3 - place;
    if (dec < 0) dec = 0;
    char sup[32];
    superscript(e3, sup, sizeof sup);
    snprintf(buf, size, "(%.*f \u00b1 %.*f)\u00d710%s", dec, v / s, dec, u / s, sup);
  } else if (place >= 0) {
    double q = pow(10, place);
    snprintf(buf, size, "%.0f \u00b1 %.0f", round(v / q) * q + 0.0, round(u / q) * q);
  } else {
    snprintf(buf, size, "%.*f \u00b1 %.*f", -place, v, -place, u);
  }
  fix_decimal_comma(buf);
  /* "-0.000 ± 0.012" reads as negative: drop the sign of a rounded zero */
  if (buf[0] == '-') {
    int allzero = 1;
    for (const char *p = buf + 1; *p && *p != ' '; p++)
      if (*p >= '1' && *p <= '9') allzero = 0;
    if (allzero) memmove(buf, buf + 1, strlen(buf));
  }
}

static void format_cell(const rpt_cell *c, char *buf, size_t size) {
  switch (c->kind) {
  case RPT_CELL_NUMBER: rpt_format_number(c->value, buf, size); break;
  case RPT_CELL_UNCERTAIN: rpt_format_uncertain(c->value, c->unc, buf, size); break;
  default: buf[0] = '\0';
  }
}

/* ================================================================ stamp */

static void stamp_date(char *buf, size_t size) {
  time_t t = time(NULL);
  const char *sde = getenv("SOURCE_DATE_EPOCH");
  if (sde && *sde) {
    char *end;
    long long v = strtoll(sde, &end, 10);
    if (*end == '\0' && v >= 0) t = (time_t)v;
  }
  struct tm tm;
  gmtime_r(&t, &tm);
  strftime(buf, size, "%Y-%m-%d %H:%M:%S UTC", &tm);
}

typedef struct stamp_row {
  const char *key;
  char value[1024];
} stamp_row;

/* The stamp as key/value rows, shared by the HTML and Markdown writers. */
static size_t stamp_rows(const rpt_report *r, stamp_row *rows, size_t max) {
  size_t n = 0;
  dsl_version_entry v[DSL_NVERSIONS];
  dsl_versions(v);
  rows[n].key = "date";
  stamp_date(rows[n++].value, sizeof rows->value);
  const char *dyn = "", *git = "";
  for (int i = 0; i < DSL_NVERSIONS; i++) {
    if (strcmp(v[i].name, "dynstab") == 0) dyn = v[i].version;
    if (strcmp(v[i].name, "git") == 0) git = v[i].version;
  }
  rows[n].key = "dynstab";
  snprintf(rows[n++].value, sizeof rows->value, "%s (git %s)", dyn, git);
  rows[n].key = "libraries";
  size_t used = 0;
  char *lib = rows[n].value;
  lib[0] = '\0';
  for (int i = 0; i < DSL_NVERSIONS; i++) {
    if (strcmp(v[i].name, "dynstab") == 0 || strcmp(v[i].name, "git") == 0) continue;
    used += (size_t)snprintf(lib + used, sizeof rows->value - used, "%s%s %s", used ? ", " : "", v[i].name,
                             v[i].version);
    if (used >= sizeof rows->value) used = sizeof rows->value - 1;
  }
  snprintf(lib + used, sizeof rows->value - used, ", cmark %s", cmark_version_string());
  n++;
  rows[n].key = "seeds";
  used = 0;
  char *sd = rows[n].value;
  snprintf(sd, sizeof rows->value, "(none given)");
  for (size_t i = 0; i < r->nseeds; i++) {
    used += (size_t)snprintf(sd + used, sizeof rows->value - used, "%s%s = %s", used ? ", " : "", r->seeds[i].k,
                             r->seeds[i].v);
    if (used >= sizeof rows->value) used = sizeof rows->value - 1;
  }
  n++;
  rows[n].key = "script";
  if (r->script) snprintf(rows[n].value, sizeof rows->value, "%s", r->script);
  else snprintf(rows[n].value, sizeof rows->value, "(not given)");
  n++;
  if (r->has_hash) {
    rows[n].key = "script SHA-256";
    snprintf(rows[n++].value, sizeof rows->value, "%s", r->hash);
  }
  for (size_t i = 0; i < r->nnotes && n < max; i++) {
    rows[n].key = r->notes[i].k;
    snprintf(rows[n++].value, sizeof rows->value, "%s", r->notes[i].v);
  }
  return n;
}

/* ================================================================= HTML */

static const char CSS[] =
  ":root{color-scheme:light}"
  "body{margin:0;background:#f6f7f9;color:#1d2430;font:16px/1.55 system-ui,-apple-system,'Segoe UI','DejaVu Sans',"
  "Helvetica,Arial,sans-serif}"
  "main{max-width:980px;margin:0 auto;padding:24px 32px 40px;background:#fff;min-height:100vh;box-sizing:border-box}"
  "h1{font-size:1.9em;margin:.4em 0 .6em;line-height:1.2}h2{font-size:1.4em;margin:1.4em 0 .5em;"
  "border-bottom:1px solid #e3e6ea;padding-bottom:.2em}h3{font-size:1.15em;margin:1.2em 0 .4em}"
  "a{color:#1f5fa8}code{font:.9em 'DejaVu Sans Mono',Menlo,Consolas,monospace;background:#f1f3f5;padding:.1em .3em;"
  "border-radius:3px}"
  "pre{font:13.5px/1.45 'DejaVu Sans Mono',Menlo,Consolas,monospace;overflow-x:auto;padding:10px 14px;"
  "border-radius:4px;margin:.8em 0;white-space:pre-wrap;overflow-wrap:anywhere}"
  "pre code{background:none;padding:0;font:inherit}"
  "pre.code{background:#f4f6f8;border:1px solid #e1e5ea}pre.code.not-run{opacity:.55}"
  "pre.code.not-run::before{content:'not run';display:block;font-style:italic;color:#777}"
  "pre.output{background:#fff;border-left:3px solid #8aa4c8;padding-left:12px;color:#24292f}"
  "pre.error{background:#fdf0f0;border-left:3px solid #c0392b;color:#8b1a1a}"
  ".kw{color:#8959a8;font-weight:600}.str{color:#3e7a25}.com{color:#8e908c;font-style:italic}.num{color:#c76b29}"
  "figure{margin:1.2em 0;text-align:center}figure .svg svg{max-width:100%;height:auto}"
  "figcaption{font-size:.92em;color:#444;margin-top:.3em}"
  "table{border-collapse:collapse;margin:1em 0;font-size:.93em;max-width:100%}"
  "table.data{font-variant-numeric:tabular-nums}caption{caption-side:top;text-align:left;font-size:.92em;"
  "color:#444;padding-bottom:.3em}"
  "th,td{border-bottom:1px solid #e3e6ea;padding:4px 10px;text-align:left;vertical-align:top}"
  "th{border-bottom:2px solid #c9ced6;font-weight:600;overflow-wrap:anywhere}td.n{text-align:right;white-space:nowrap}"
  "table.data+table.data{margin-top:-.4em}caption .part{color:#777;font-size:.9em}"
  "blockquote{margin:1em 0;padding:0 1em;color:#555;border-left:3px solid #d0d4da}"
  "footer.stamp{margin-top:2.5em;padding-top:.5em;border-top:2px solid #c9ced6;font-size:.85em;color:#444}"
  "footer.stamp h2{font-size:1.1em;border:none;margin:.4em 0}footer.stamp td:first-child{font-weight:600;"
  "white-space:nowrap}footer.stamp td{word-break:break-all}";

static int is_lua_keyword(const char *s, size_t n) {
  static const char *const kw[] = { "and", "break", "do", "else", "elseif", "end", "false", "for", "function",
                                    "goto", "if", "in", "local", "nil", "not", "or", "repeat", "return", "then",
                                    "true", "until", "while", NULL };
  for (int i = 0; kw[i]; i++)
    if (strlen(kw[i]) == n && memcmp(kw[i], s, n) == 0) return 1;
  return 0;
}

static void add_escaped_n(ds_buf *b, const char *s, size_t n) {
  char *tmp = malloc(n + 1);
  if (!tmp) {
    b->oom = 1;
    return;
  }
  memcpy(tmp, s, n);
  tmp[n] = '\0';
  plot_buf_xml(b, tmp);
  free(tmp);
}

static void span(ds_buf *b, const char *cls, const char *s, size_t n) {
  ds_buf_printf(b, "<span class=\"%s\">", cls);
  add_escaped_n(b, s, n);
  ds_buf_puts(b, "</span>");
}

/* Length of a Lua long bracket opening "[==[" at s, or 0; level in *lvl. */
static size_t long_open(const char *s, int *lvl) {
  if (s[0] != '[') return 0;
  size_t i = 1;
  while (s[i] == '=') i++;
  if (s[i] != '[') return 0;
  *lvl = (int)(i - 1);
  return i + 1;
}

static const char *long_close(const char *s, int lvl) {
  for (const char *p = strchr(s, ']'); p; p = strchr(p + 1, ']')) {
    int k = 0;
    while (p[1 + k] == '=') k++;
    if (k == lvl && p[1 + k] == ']') return p + 2 + k;
  }
  return s + strlen(s);
}

/* A Lua highlighter: comments, strings, numbers and keywords; everything
** else escaped as is. Good enough for reading, never wrong about text. */
static void highlight_lua(ds_buf *b, const char *s) {
  const char *p = s;
  while (*p) {
    int lvl;
    size_t lo;
    if (p[0] == '-' && p[1] == '-') {
      const char *e;
      if ((lo = long_open(p + 2, &lvl)) > 0) e = long_close(p + 2 + lo, lvl);
      else {
        e = strchr(p, '\n');
        if (!e) e = p + strlen(p);
      }
      span(b, "com", p, (size_t)(e - p));
      p = e;
    } else if (*p == '"' || *p == '\'') {
      const char *e = p + 1;
      while (*e && *e != *p && *e != '\n') {
        if (*e == '\\' && e[1]) e++;
        e++;
      }
      if (*e == *p) e++;
      span(b, "str", p, (size_t)(e - p));
      p = e;
    } else if ((lo = long_open(p, &lvl)) > 0) {
      const char *e = long_close(p + lo, lvl);
      span(b, "str", p, (size_t)(e - p));
      p = e;
    } else if ((*p >= '0' && *p <= '9') || (*p == '.' && p[1] >= '0' && p[1] <= '9')) {
      const char *e = p;
      while ((*e >= '0' && *e <= '9') || *e == '.' || *e == 'x' || *e == 'X' || (*e >= 'a' && *e <= 'f') ||
             (*e >= 'A' && *e <= 'F') || ((*e == '-' || *e == '+') && (e[-1] == 'e' || e[-1] == 'E' || e[-1] == 'p')) ||
             *e == 'p' || *e == 'P')
        e++;
      span(b, "num", p, (size_t)(e - p));
      p = e;
    } else if ((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || *p == '_') {
      const char *e = p;
      while ((*e >= 'a' && *e <= 'z') || (*e >= 'A' && *e <= 'Z') || *e == '_' || (*e >= '0' && *e <= '9')) e++;
      if (is_lua_keyword(p, (size_t)(e - p))) span(b, "kw", p, (size_t)(e - p));
      else add_escaped_n(b, p, (size_t)(e - p));
      p = e;
    } else {
      add_escaped_n(b, p, 1);
      p++;
    }
  }
}

static ds_status markdown_html(ds_buf *b, const char *md, ds_error *err) {
  /* Safe mode (cmark's default since 0.29): raw HTML and javascript: links
  ** are dropped, so prose cannot smuggle a script into a report. */
  char *html = cmark_markdown_to_html(md, strlen(md), CMARK_OPT_DEFAULT | CMARK_OPT_SMART | CMARK_OPT_VALIDATE_UTF8);
  if (!html) return ds_fail(err, DS_ENOMEM, "out of memory rendering Markdown");
  ds_buf_puts(b, html);
  free(html);
  return DS_OK;
}

/* A caption is inline Markdown (`**balance**` is bold): rendered by cmark in
** safe mode like the prose, its paragraph wrapper dropped. Block syntax
** (a leading "# ", a list) is not meant in a caption: only the inline
** content of the first paragraph is kept, so a caption is one line. */
static void caption_html(ds_buf *b, const char *caption) {
  char *html = cmark_markdown_to_html(caption, strlen(caption), CMARK_OPT_DEFAULT | CMARK_OPT_SMART | CMARK_OPT_VALIDATE_UTF8);
  if (!html) {
    b->oom = 1;
    return;
  }
  const char *p = strstr(html, "<p>"), *q = p ? strstr(p, "</p>") : NULL;
  if (p && q)
    ds_buf_add(b, p + 3, (size_t)(q - p - 3));
  else
    plot_buf_xml(b, caption);   /* block syntax only (a heading, a rule): shown as typed */
  free(html);
}

/* Display width of a cell in characters (UTF-8 code points). */
static size_t text_width(const char *s) {
  size_t n = 0;
  for (; *s; s++) n += ((unsigned char)*s & 0xC0) != 0x80;
  return n;
}

/* Estimated width of column c in px: its widest cell at the table font
** (0.93 × 16 px, ~0.56 em a character for digits and lower case), plus the
** cell padding. A header wraps at spaces and underscores, so it counts by
** its longest word. */
static double column_px(const block *t, size_t c) {
  size_t w = 0;
  const char *h = t->header[c];
  size_t word = 0;
  for (const char *p = h; ; p++) {
    if (!*p || *p == ' ' || *p == '_') {
      if (word > w) w = word;
      word = 0;
      if (!*p) break;
    } else if (((unsigned char)*p & 0xC0) != 0x80) {
      word++;
    }
  }
  for (size_t r = 0; r < t->nrow; r++) {
    const rpt_cell *cell = &t->cells[r * t->ncol + c];
    char buf[128];
    size_t cw;
    if (cell->kind == RPT_CELL_TEXT) cw = text_width(cell->text);
    else {
      format_cell(cell, buf, sizeof buf);
      cw = text_width(buf);
    }
    if (cw > w) w = cw;
  }
  return (double)w * 0.56 * 16 * 0.93 + 20;
}

/* The width a table may take: main's content box in a window of 800 px
** (800 less main's 2 × 32 px padding, less a margin for the estimate). */
#define TABLE_BUDGET_PX 700.0

static void html_table_part(ds_buf *b, const block *t, size_t number, const size_t *cols, size_t ncols,
                            size_t part, size_t nparts) {
  ds_buf_puts(b, "<table class=\"data\">");
  ds_buf_printf(b, "<caption><b>Table %zu%s.</b>", number, part > 1 ? " (continued)" : "");
  if (t->caption && part == 1) {
    ds_buf_puts(b, " ");
    caption_html(b, t->caption);
  }
  if (nparts > 1) ds_buf_printf(b, " <span class=\"part\">(part %zu of %zu: the table is wider than the page)</span>", part, nparts);
  ds_buf_puts(b, "</caption>\n<thead><tr>");
  for (size_t k = 0; k < ncols; k++) {
    size_t c = cols[k];
    /* a column of numbers is right-aligned, its header too */
    int numeric = t->nrow > 0;
    for (size_t r = 0; r < t->nrow && numeric; r++) {
      rpt_cell_kind kind = t->cells[r * t->ncol + c].kind;
      numeric = kind == RPT_CELL_NUMBER || kind == RPT_CELL_UNCERTAIN || kind == RPT_CELL_EMPTY;
    }
    ds_buf_puts(b, numeric ? "<th style=\"text-align:right\">" : "<th>");
    plot_buf_xml(b, t->header[c]);
    ds_buf_puts(b, "</th>");
  }
  ds_buf_puts(b, "</tr></thead>\n<tbody>\n");
  for (size_t r = 0; r < t->nrow; r++) {
    ds_buf_puts(b, "<tr>");
    for (size_t k = 0; k < ncols; k++) {
      const rpt_cell *cell = &t->cells[r * t->ncol + cols[k]];
      if (cell->kind == RPT_CELL_TEXT) {
        ds_buf_puts(b, "<td>");
        plot_buf_xml(b, cell->text);
      } else {
        char buf[128];
        format_cell(cell, buf, sizeof buf);
        ds_buf_puts(b, "<td class=\"n\">");
        plot_buf_xml(b, buf);
      }
      ds_buf_puts(b, "</td>");
    }
    ds_buf_puts(b, "</tr>\n");
  }
  ds_buf_puts(b, "</tbody></table>\n");
}

/* A table wider than the page is cut into parts stacked one under the
** other, each repeating the first column (the row's name), so every value
** is on the page without a horizontal scroll bar. */
static void html_table(ds_buf *b, const block *t, size_t number) {
  double *px = malloc((t->ncol ? t->ncol : 1) * sizeof *px);
  size_t *cols = malloc((t->ncol ? t->ncol : 1) * sizeof *cols);
  if (!px || !cols) {
    free(px);
    free(cols);
    b->oom = 1;
    return;
  }
  double total = 0;
  for (size_t c = 0; c < t->ncol; c++) total += px[c] = column_px(t, c);
  if (total <= TABLE_BUDGET_PX || t->ncol < 3) {
    for (size_t c = 0; c < t->ncol; c++) cols[c] = c;
    html_table_part(b, t, number, cols, t->ncol, 1, 1);
  } else {
    /* count the parts first, for the captions */
    size_t nparts = 0;
    for (size_t c = 1; c < t->ncol;) {
      double used = px[0];
      size_t k = 0;
      while (c < t->ncol && (k == 0 || used + px[c] <= TABLE_BUDGET_PX)) used += px[c++], k++;
      nparts++;
    }
    size_t part = 0;
    for (size_t c = 1; c < t->ncol;) {
      double used = px[0];
      size_t k = 0;
      cols[k++] = 0;
      while (c < t->ncol && (k == 1 || used + px[c] <= TABLE_BUDGET_PX)) used += px[c], cols[k++] = c++;
      html_table_part(b, t, number, cols, k, ++part, nparts);
    }
  }
  free(px);
  free(cols);
}

ds_status rpt_render_html(const rpt_report *r, ds_buf *b, ds_error *err) {
  ds_buf_puts(b, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n"
                   "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n"
                   /* nothing in a report may be fetched: the policy makes the
                   ** browser refuse any attempt, so "self-contained" is enforced */
                   "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
                   "style-src 'unsafe-inline'; img-src data:\"/>\n"
                   "<meta name=\"generator\" content=\"dynstab\"/>\n<title>");
  plot_buf_xml(b, r->title);
  ds_buf_puts(b, "</title>\n<style>");
  ds_buf_puts(b, CSS);
  ds_buf_puts(b, "</style>\n</head>\n<body>\n<main>\n<h1>");
  plot_buf_xml(b, r->title);
  ds_buf_puts(b, "</h1>\n");
  size_t nfig = 0, ntab = 0;
  for (size_t i = 0; i < r->n; i++) {
    const block *k = &r->b[i];
    ds_status st;
    switch (k->kind) {
    case B_TEXT:
      ds_buf_puts(b, "<div class=\"prose\">\n");
      st = markdown_html(b, k->text, err);
      if (st != DS_OK) return st;
      ds_buf_puts(b, "</div>\n");
      break;
    case B_CODE:
      ds_buf_printf(b, "<pre class=\"code%s\"><code class=\"language-", k->flags & RPT_CODE_NOT_RUN ? " not-run" : "");
      plot_buf_xml(b, k->lang);
      ds_buf_puts(b, "\">");
      if (strcmp(k->lang, "lua") == 0) highlight_lua(b, k->text);
      else plot_buf_xml(b, k->text);
      ds_buf_puts(b, "</code></pre>\n");
      break;
    case B_OUTPUT:
      ds_buf_puts(b, "<pre class=\"output\">");
      plot_buf_xml(b, k->text);
      ds_buf_puts(b, "</pre>\n");
      break;
    case B_ERROR:
      ds_buf_puts(b, "<pre class=\"error\">");
      plot_buf_xml(b, k->text);
      ds_buf_puts(b, "</pre>\n");
      break;
    case B_FIGURE:
      nfig++;
      ds_buf_printf(b, "<figure class=\"figure\" id=\"figure-%zu\">\n<div class=\"svg\">", nfig);
      ds_buf_puts(b, k->text);
      ds_buf_printf(b, "</div>\n<figcaption><b>Figure %zu.</b>", nfig);
      if (k->caption) {
        ds_buf_puts(b, " ");
        caption_html(b, k->caption);
      }
      ds_buf_puts(b, "</figcaption>\n</figure>\n");
      break;
    case B_TABLE: html_table(b, k, ++ntab); break;
    }
  }
  stamp_row rows[32];
  size_t nr = stamp_rows(r, rows, 32);
  ds_buf_puts(b, "<footer class=\"stamp\">\n<h2>Reproducibility</h2>\n<table>\n");
  for (size_t i = 0; i < nr; i++) {
    ds_buf_printf(b, "<tr class=\"stamp-%s\"><td>", strcmp(rows[i].key, "script SHA-256") == 0 ? "sha256" : "row");
    plot_buf_xml(b, rows[i].key);
    ds_buf_puts(b, "</td><td>");
    plot_buf_xml(b, rows[i].value);
    ds_buf_puts(b, "</td></tr>\n");
  }
  ds_buf_puts(b, "</table>\n</footer>\n</main>\n</body>\n</html>\n");
  if (b->oom) return ds_fail(err, DS_ENOMEM, "out of memory rendering the report");
  return DS_OK;
}

/* ============================================================= Markdown */

/* A fence longer than any run of backticks inside the text. */
static int fence_length(const char *s) {
  int best = 0, run = 0;
  for (; *s; s++) {
    run = *s == '`' ? run + 1 : 0;
    if (run > best) best = run;
  }
  return best >= 3 ? best + 1 : 3;
}

static void md_fenced(ds_buf *b, const char *text, const char *info) {
  int n = fence_length(text);
  for (int i = 0; i < n; i++) ds_buf_puts(b, "`");
  ds_buf_puts(b, info);
  ds_buf_puts(b, "\n");
  ds_buf_puts(b, text);
  size_t l = strlen(text);
  if (l == 0 || text[l - 1] != '\n') ds_buf_puts(b, "\n");
  for (int i = 0; i < n; i++) ds_buf_puts(b, "`");
  ds_buf_puts(b, "\n\n");
}

/* Plain text into Markdown (a title, a table cell, a stamp entry): shown
** exactly as given, never read as markup — HTML's <, > and & as entities
** (so no tag reaches a renderer that passes raw HTML), Markdown's
** punctuation backslash-escaped, line breaks as spaces, a pipe escaped for
** tables. */
static void md_text(ds_buf *b, const char *s) {
  for (; *s; s++) {
    switch (*s) {
    case '<': ds_buf_puts(b, "&lt;"); break;
    case '>': ds_buf_puts(b, "&gt;"); break;
    case '&': ds_buf_puts(b, "&amp;"); break;
    case '\n':
    case '\r': ds_buf_puts(b, " "); break;
    case '\\': case '`': case '*': case '_': case '[': case ']': case '(': case ')': case '#': case '|':
    case '!': case '~': case '{': case '}':
      ds_buf_add(b, "\\", 1);
      ds_buf_add(b, s, 1);
      break;
    default: ds_buf_add(b, s, 1);
    }
  }
}

static void md_cell(ds_buf *b, const char *s) { md_text(b, s); }

/* A caption into Markdown: inline Markdown kept (emphasis, code), raw HTML
** neutralised (< and & as entities outside code spans), one line. */
static void md_caption(ds_buf *b, const char *s) {
  int in_code = 0;
  for (; *s; s++) {
    if (*s == '`') in_code = !in_code;
    if (*s == '\n' || *s == '\r') ds_buf_puts(b, " ");
    else if (!in_code && *s == '<') ds_buf_puts(b, "&lt;");
    else if (!in_code && *s == '&') ds_buf_puts(b, "&amp;");
    else ds_buf_add(b, s, 1);
  }
}

/* A link or image destination that cannot run or fetch anything unasked. */
static int url_is_safe(const char *url) {
  if (!url) return 1;
  while (*url == ' ') url++;
  static const char *const bad[] = { "javascript:", "vbscript:", "file:", "data:", NULL };
  for (int i = 0; bad[i]; i++)
    if (starts_with_ci(url, strlen(url), bad[i])) return starts_with_ci(url, strlen(url), "data:image/png") ||
                                                          starts_with_ci(url, strlen(url), "data:image/jpeg") ||
                                                          starts_with_ci(url, strlen(url), "data:image/gif");
  return 1;
}

/* cmark writes a literal < in text as \<, which CommonMark reads as text
** but older Markdown renderers pass on as the start of a tag: outside code
** (fenced blocks, backtick spans) \< and \> become &lt; and &gt;. */
static void md_entities(ds_buf *b, const char *s) {
  int fenced = 0, at_line_start = 1;
  size_t ticks = 0;   /* length of the open code span's backtick run, 0 outside */
  while (*s) {
    if (at_line_start && (!strncmp(s, "```", 3) || !strncmp(s, "~~~", 3))) fenced = !fenced;
    at_line_start = 0;
    if (*s == '\n') {
      at_line_start = 1;
      ds_buf_add(b, s++, 1);
      continue;
    }
    if (!fenced && *s == '`') {
      size_t run = 0;
      while (s[run] == '`') run++;
      if (ticks == 0) ticks = run;
      else if (run == ticks) ticks = 0;
      ds_buf_add(b, s, run);
      s += run;
      continue;
    }
    if (!fenced && !ticks && s[0] == '\\' && (s[1] == '<' || s[1] == '>')) {
      ds_buf_puts(b, s[1] == '<' ? "&lt;" : "&gt;");
      s += 2;
      continue;
    }
    ds_buf_add(b, s++, 1);
  }
}

/* Prose into the Markdown export as the HTML shows it: parsed by cmark, raw
** HTML turned into literal text and unsafe link destinations emptied (what
** safe mode does for HTML), rendered back to CommonMark. */
static ds_status md_prose(ds_buf *b, const char *md, ds_error *err) {
  cmark_node *doc = cmark_parse_document(md, strlen(md), CMARK_OPT_DEFAULT | CMARK_OPT_VALIDATE_UTF8);
  if (!doc) return ds_fail(err, DS_ENOMEM, "out of memory rendering Markdown");
  cmark_iter *it = cmark_iter_new(doc);
  ds_status st = DS_OK;
  cmark_event_type ev;
  while (it && (ev = cmark_iter_next(it)) != CMARK_EVENT_DONE) {
    cmark_node *n = cmark_iter_get_node(it);
    cmark_node_type type = cmark_node_get_type(n);
    if (ev != CMARK_EVENT_ENTER) continue;
    if (type == CMARK_NODE_HTML_INLINE || type == CMARK_NODE_HTML_BLOCK) {
      /* the raw HTML becomes text: shown, not interpreted */
      cmark_node *text = cmark_node_new(CMARK_NODE_TEXT);
      cmark_node *holder = text;
      if (text && type == CMARK_NODE_HTML_BLOCK) {
        holder = cmark_node_new(CMARK_NODE_PARAGRAPH);
        if (holder && !cmark_node_append_child(holder, text)) holder = NULL;
      }
      /* the literal without its trailing line break (rendered as &#10;) */
      const char *lit = cmark_node_get_literal(n);
      size_t ll = lit ? strlen(lit) : 0;
      while (ll && (lit[ll - 1] == '\n' || lit[ll - 1] == '\r')) ll--;
      char *trimmed = malloc(ll + 1);
      if (trimmed) {
        if (ll) memcpy(trimmed, lit, ll);
        trimmed[ll] = '\0';
      }
      int set = text && trimmed && cmark_node_set_literal(text, trimmed);
      free(trimmed);
      if (!text || !holder || !set ||
          !cmark_node_replace(n, holder)) {
        st = ds_fail(err, DS_ENOMEM, "out of memory rendering Markdown");
        break;
      }
      /* n is detached: the iterator must not visit it again */
      cmark_iter_reset(it, holder, CMARK_EVENT_EXIT);
      cmark_node_free(n);
    } else if ((type == CMARK_NODE_LINK || type == CMARK_NODE_IMAGE) && !url_is_safe(cmark_node_get_url(n))) {
      if (!cmark_node_set_url(n, "")) {
        st = ds_fail(err, DS_ENOMEM, "out of memory rendering Markdown");
        break;
      }
    }
  }
  if (!it) st = ds_fail(err, DS_ENOMEM, "out of memory rendering Markdown");
  cmark_iter_free(it);
  if (!st) {
    char *out = cmark_render_commonmark(doc, CMARK_OPT_DEFAULT, 0);
    if (!out) st = ds_fail(err, DS_ENOMEM, "out of memory rendering Markdown");
    else md_entities(b, out);
    free(out);
  }
  cmark_node_free(doc);
  return st;
}

ds_status rpt_render_markdown(const rpt_report *r, const char *stem, ds_buf *b, ds_error *err) {
  ds_buf_puts(b, "# ");
  md_text(b, r->title);
  ds_buf_puts(b, "\n\n");
  size_t nfig = 0, ntab = 0;
  for (size_t i = 0; i < r->n; i++) {
    const block *k = &r->b[i];
    switch (k->kind) {
    case B_TEXT: {
      ds_status st = md_prose(b, k->text, err);
      if (st != DS_OK) return st;
      ds_buf_puts(b, "\n");
      break;
    }
    case B_CODE:
      if (k->flags & RPT_CODE_NOT_RUN) ds_buf_puts(b, "*(not run)*\n\n");
      md_fenced(b, k->text, k->lang);
      break;
    case B_OUTPUT: md_fenced(b, k->text, "text"); break;
    case B_ERROR: md_fenced(b, k->text, "text error"); break;
    case B_FIGURE:
      nfig++;
      /* the alt text is plain; the caption inline Markdown after a bold label
      ** (not inside emphasis, which the caption's own markup would break) */
      ds_buf_printf(b, "![Figure %zu](", nfig);
      md_text(b, stem);
      ds_buf_printf(b, "-fig%zu.svg)\n\n**Figure %zu.**", nfig, nfig);
      if (k->caption) {
        ds_buf_puts(b, " ");
        md_caption(b, k->caption);
      }
      ds_buf_puts(b, "\n\n");
      break;
    case B_TABLE: {
      ntab++;
      ds_buf_printf(b, "**Table %zu.**", ntab);
      if (k->caption) {
        ds_buf_puts(b, " ");
        md_caption(b, k->caption);
      }
      ds_buf_puts(b, "\n\n|");
      for (size_t c = 0; c < k->ncol; c++) {
        ds_buf_puts(b, " ");
        md_cell(b, k->header[c]);
        ds_buf_puts(b, " |");
      }
      ds_buf_puts(b, "\n|");
      for (size_t c = 0; c < k->ncol; c++) ds_buf_puts(b, " --- |");
      ds_buf_puts(b, "\n");
      for (size_t rr = 0; rr < k->nrow; rr++) {
        ds_buf_puts(b, "|");
        for (size_t c = 0; c < k->ncol; c++) {
          const rpt_cell *cell = &k->cells[rr * k->ncol + c];
          char buf[128];
          ds_buf_puts(b, " ");
          if (cell->kind == RPT_CELL_TEXT) md_cell(b, cell->text);
          else {
            format_cell(cell, buf, sizeof buf);
            md_cell(b, buf);
          }
          ds_buf_puts(b, " |");
        }
        ds_buf_puts(b, "\n");
      }
      ds_buf_puts(b, "\n");
      break;
    }
    }
  }
  stamp_row rows[32];
  size_t nr = stamp_rows(r, rows, 32);
  ds_buf_puts(b, "---\n\n## Reproducibility\n\n");
  for (size_t i = 0; i < nr; i++) {
    ds_buf_puts(b, "- **");
    md_text(b, rows[i].key);
    ds_buf_puts(b, "**: ");
    md_text(b, rows[i].value);
    ds_buf_puts(b, "\n");
  }
  if (b->oom) return ds_fail(err, DS_ENOMEM, "out of memory rendering the report");
  return DS_OK;
}

static int ends_with(const char *s, const char *suffix) {
  size_t a = strlen(s), b = strlen(suffix);
  if (a < b) return 0;
  for (size_t i = 0; i < b; i++) {
    char c = s[a - b + i];
    if (c >= 'A' && c <= 'Z') c = (char)(c - 'A' + 'a');
    if (c != suffix[i]) return 0;
  }
  return 1;
}

ds_status rpt_save(const rpt_report *r, const char *path, ds_error *err) {
  ds_buf b;
  ds_buf_init(&b);
  ds_status st;
  if (ends_with(path, ".html") || ends_with(path, ".htm")) {
    st = rpt_render_html(r, &b, err);
    if (st == DS_OK) st = plot_write_file(path, b.data, b.len, err);
    ds_buf_free(&b);
    return st;
  }
  if (!ends_with(path, ".md")) {
    return ds_fail(err, DS_EINVAL, "cannot tell the format of '%s': save as .html (or .htm) or .md", path);
  }
  /* figures beside the Markdown: <dir>/<stem>-fig<N>.svg, linked by the
  ** relative name so the folder can be moved as a whole */
  size_t len = strlen(path);
  char *full = malloc(len + 32);
  if (!full) return ds_fail(err, DS_ENOMEM, "out of memory");
  memcpy(full, path, len - 3);
  full[len - 3] = '\0';
  const char *slash = strrchr(full, '/');
  const char *stem = slash ? slash + 1 : full;
  st = rpt_render_markdown(r, stem, &b, err);
  size_t nfig = 0;
  for (size_t i = 0; i < r->n && st == DS_OK; i++) {
    if (r->b[i].kind != B_FIGURE) continue;
    nfig++;
    char *fp = malloc(len + 40);
    if (!fp) {
      st = ds_fail(err, DS_ENOMEM, "out of memory");
      break;
    }
    snprintf(fp, len + 40, "%s-fig%zu.svg", full, nfig);
    ds_buf svg;
    ds_buf_init(&svg);
    ds_buf_puts(&svg, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    ds_buf_puts(&svg, r->b[i].text);
    ds_buf_puts(&svg, "\n");
    st = svg.oom ? ds_fail(err, DS_ENOMEM, "out of memory") : plot_write_file(fp, svg.data, svg.len, err);
    ds_buf_free(&svg);
    free(fp);
  }
  if (st == DS_OK) st = plot_write_file(path, b.data, b.len, err);
  free(full);
  ds_buf_free(&b);
  return st;
}
