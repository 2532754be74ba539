/*
** dataset_csv.c — CSV reader and writer of data sets (dataset_csv.h).
**
** The reader takes the whole file into memory and walks it line by line,
** keeping line and column for messages. Each line is split into fields once
** (quoted fields unescaped into a scratch buffer); a number is parsed from a
** bounded, NUL-terminated copy of its field, so no parse ever runs past its
** cell or past the end of the file. Rows go into one growing row-major
** buffer that is transposed into channels at the end (one allocation per
** doubling, not per value). Duplicate channel names are found with a hash
** set, so a header of 100,000 columns costs linear time. The writer formats
** with %.17g, which is the shortest format guaranteed to read back to the
** same double.
*/
#include "dataset_csv.h"

#include "atomic_file.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "record_keys.h"
#include "units_si.h"

void ds_csv_defaults(ds_csv_options *o) {
  o->delimiter = 0;
  o->require_time = 1;
  o->time_name = NULL;
  o->convert_units = 1;
  o->missing = DS_CSV_MISSING_ERROR;
}

typedef struct cursor {
  const char *name;          /* file name for messages */
  const char *line;          /* start of the current line */
  const char *end;           /* end of the current line (before its line end) */
  size_t lineno;
  ds_error *err;
} cursor;

static ds_status parse_fail(cursor *c, size_t col, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 3, 4)))
#endif
  ;

static ds_status parse_fail(cursor *c, size_t col, const char *fmt, ...) {
  char msg[DS_ERROR_MAX];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return ds_fail(c->err, DS_EPARSE, "%s:%zu:%zu: %s", c->name, c->lineno, col, msg);
}

static size_t col_of(const cursor *c, const char *at) { return (size_t)(at - c->line) + 1; }

static const char *delim_name(char d) { return d == '\t' ? "tab" : d == ';' ? "';'" : d == ',' ? "','" : "?"; }

/* "'text'" for messages: at most 24 characters, "..." when cut; "nothing" when empty. */
static void quote_token(const char *p, size_t n, char *out, size_t size) {
  if (n == 0) {
    snprintf(out, size, "nothing");
    return;
  }
  snprintf(out, size, "'%.*s%s'", (int)(n < 24 ? n : 24), p, n > 24 ? "..." : "");
}

static int is_blank(const char *p, const char *end) {
  for (; p < end; p++)
    if (!isspace((unsigned char)*p)) return 0;
  return 1;
}

/* "# key = value" → metadata; other comment lines are ignored. */
static ds_status parse_meta(cursor *c, ds_dataset *ds) {
  const char *p = c->line + 1, *end = c->end;
  const char *eq = memchr(p, '=', (size_t)(end - p));
  if (!eq) return DS_OK;                       /* a plain comment */
  const char *k0 = p, *k1 = eq;
  while (k0 < k1 && isspace((unsigned char)*k0)) k0++;
  while (k1 > k0 && isspace((unsigned char)k1[-1])) k1--;
  if (k0 == k1) return parse_fail(c, col_of(c, eq), "expected a metadata key before '=', found nothing");
  if ((size_t)(k1 - k0) >= DS_NAME_MAX)
    return parse_fail(c, col_of(c, k0), "expected a metadata key of at most %d characters", DS_NAME_MAX - 1);
  for (const char *q = k0; q < k1; q++)
    if (isspace((unsigned char)*q)) return DS_OK; /* "# some words = x": prose, not a key */
  char key[DS_NAME_MAX];
  memcpy(key, k0, (size_t)(k1 - k0));
  key[k1 - k0] = 0;
  for (size_t i = 0; i < ds->nmeta; i++)
    if (strcmp(ds->meta[i].key, key) == 0) return parse_fail(c, col_of(c, k0), "duplicate metadata key '%s'", key);
  const char *v0 = eq + 1, *v1 = end;
  while (v0 < v1 && isspace((unsigned char)*v0)) v0++;
  while (v1 > v0 && isspace((unsigned char)v1[-1])) v1--;
  if (v0 < v1 && *v0 == '"') {
    /* quoted text with \" \\ \n escapes */
    char *text = malloc((size_t)(v1 - v0) + 1);
    if (!text) return ds_fail(c->err, DS_ENOMEM, "out of memory reading %s", c->name);
    size_t n = 0;
    const char *q = v0 + 1;
    for (; q < v1 && *q != '"'; q++) {
      if (*q == '\\' && q + 1 < v1) {
        q++;
        text[n++] = *q == 'n' ? '\n' : *q;
      } else {
        text[n++] = *q;
      }
    }
    text[n] = 0;
    if (q >= v1 || q + 1 != v1) {
      free(text);
      return parse_fail(c, col_of(c, q < v1 ? q + 1 : v1), "expected the closing '\"' to end the line");
    }
    ds_status st = ds_dataset_set_text(ds, key, text);
    free(text);
    return st ? ds_fail(c->err, DS_ENOMEM, "out of memory reading %s", c->name) : DS_OK;
  }
  char buf[128];
  size_t vn = (size_t)(v1 - v0);
  if (vn > 0 && vn < sizeof buf) {
    memcpy(buf, v0, vn);
    buf[vn] = 0;
    char *e;
    errno = 0;
    double x = strtod(buf, &e);
    if (*e == 0 && errno != ERANGE && isfinite(x))
      return ds_dataset_set_number(ds, key, x) ? ds_fail(c->err, DS_ENOMEM, "out of memory") : DS_OK;
  }
  char *text = strndup(v0, vn);
  if (!text) return ds_fail(c->err, DS_ENOMEM, "out of memory reading %s", c->name);
  ds_status st = ds_dataset_set_text(ds, key, text);
  free(text);
  return st ? ds_fail(c->err, DS_ENOMEM, "out of memory reading %s", c->name) : DS_OK;
}

/* ------------------------------------------------------------ fields */

/* One field of a line: its text (trimmed; unquoted into the scratch buffer
** when it was quoted) and the column where it starts. */
typedef struct field {
  size_t off;        /* into the line (unquoted) or into the scratch buffer (quoted) */
  size_t len;
  size_t col;        /* 1-based column of the field's first character */
  int quoted;
} field;

typedef struct splitter {
  field *f;
  size_t n, cap;
  char *scratch;     /* unquoted text of quoted fields */
  size_t used, scratch_cap;
} splitter;

static const char *field_text(const splitter *s, const cursor *c, const field *f) {
  return f->quoted ? s->scratch + f->off : c->line + f->off;
}

static int is_pad(char ch, char delim) { return (ch == ' ' || ch == '\t') && ch != delim; }

/* Splits the current line at `delim` (outside double quotes) into s->f. */
static ds_status split(cursor *c, char delim, splitter *s) {
  s->n = 0;
  s->used = 0;
  size_t need = (size_t)(c->end - c->line) + 1;
  if (need > s->scratch_cap) {
    char *g = realloc(s->scratch, need);
    if (!g) return ds_fail(c->err, DS_ENOMEM, "out of memory reading %s", c->name);
    s->scratch = g;
    s->scratch_cap = need;
  }
  const char *p = c->line;
  for (;;) {
    if (s->n == s->cap) {
      size_t cap = s->cap ? 2 * s->cap : 64;
      field *g = realloc(s->f, cap * sizeof *g);
      if (!g) return ds_fail(c->err, DS_ENOMEM, "out of memory reading %s", c->name);
      s->f = g;
      s->cap = cap;
    }
    field *f = &s->f[s->n++];
    size_t cell_col = col_of(c, p);   /* an empty cell is reported where it starts */
    while (p < c->end && is_pad(*p, delim)) p++;
    f->col = col_of(c, p);
    if (p < c->end && *p == '"') {
      const char *open = p++;
      f->quoted = 1;
      f->off = s->used;
      for (;;) {
        if (p >= c->end)
          return parse_fail(c, col_of(c, open), "expected the closing '\"' of the field that starts here");
        if (*p == '"') {
          if (p + 1 < c->end && p[1] == '"') {
            s->scratch[s->used++] = '"';
            p += 2;
            continue;
          }
          p++;
          break;
        }
        s->scratch[s->used++] = *p++;
      }
      f->len = s->used - f->off;
      s->scratch[s->used++] = 0;
      while (p < c->end && is_pad(*p, delim)) p++;
      if (p < c->end && *p != delim)
        return parse_fail(c, col_of(c, p), "expected the delimiter (%s) after the quoted field", delim_name(delim));
    } else {
      const char *f0 = p;
      while (p < c->end && *p != delim) p++;
      const char *f1 = p;
      while (f1 > f0 && is_pad(f1[-1], delim)) f1--;
      f->quoted = 0;
      f->off = (size_t)(f0 - c->line);
      f->len = (size_t)(f1 - f0);
      if (f->len == 0) f->col = cell_col;
    }
    if (p >= c->end) break;
    p++;   /* the delimiter */
  }
  return DS_OK;
}

/* Counts each candidate delimiter outside quotes: the most frequent wins. */
static char detect_delimiter(const char *p, const char *end) {
  size_t comma = 0, semi = 0, tab = 0;
  int quoted = 0;
  for (; p < end; p++) {
    if (*p == '"') quoted = !quoted;
    else if (!quoted) comma += *p == ',', semi += *p == ';', tab += *p == '\t';
  }
  if (tab > comma && tab >= semi) return '\t';
  if (semi > comma) return ';';
  return ',';
}

/* ------------------------------------------------------------ header */

/* A set of names (open addressing, FNV-1a): linear-time duplicate checks. */
typedef struct name_set { size_t *slot; size_t mask; } name_set;

static uint64_t hash_name(const char *s) {
  uint64_t h = 1469598103934665603u;
  for (; *s; s++) h = (h ^ (unsigned char)*s) * 1099511628211u;
  return h;
}

typedef struct header {
  size_t n;
  char (*name)[DS_NAME_MAX];
  char (*unit)[DS_NAME_MAX];
  size_t *col;        /* column of each header field, for messages */
} header;

static void header_free(header *h) {
  free(h->name), free(h->unit), free(h->col);
}

/* Splits a header field's text into name and unit: "Alpha (deg)", "q [deg/s]". */
static ds_status name_and_unit(cursor *c, const char *text, size_t len, size_t col, char *name, char *unit) {
  size_t ne = len, u0 = 0, u1 = 0;
  char close = len ? text[len - 1] : 0;
  if (close == ']' || close == ')') {
    char open = close == ']' ? '[' : '(';
    int depth = 0;
    size_t i = len;
    while (i > 0) {
      i--;
      if (text[i] == close) depth++;
      else if (text[i] == open && --depth == 0) break;
    }
    if (depth != 0 || text[i] != open)
      return parse_fail(c, col, "expected '%c' to open the unit that '%c' closes in '%.*s'", open, close,
                        (int)(len < 40 ? len : 40), text);
    ne = i, u0 = i + 1, u1 = len - 1;
  } else if (memchr(text, '[', len)) {
    size_t open = (size_t)((const char *)memchr(text, '[', len) - text), nend = open;
    while (nend > 0 && isspace((unsigned char)text[nend - 1])) nend--;
    const char *close_at = memchr(text + open, ']', len - open);
    if (close_at)
      return parse_fail(c, col + (size_t)(close_at - text) + 1, "expected the delimiter after the unit of channel '%.*s'",
                        (int)(nend < 40 ? nend : 40), text);
    return parse_fail(c, col + len, "expected ']' to close the unit of channel '%.*s'", (int)(nend < 40 ? nend : 40),
                      text);
  }
  while (ne > 0 && isspace((unsigned char)text[ne - 1])) ne--;
  while (u0 < u1 && isspace((unsigned char)text[u0])) u0++;
  while (u1 > u0 && isspace((unsigned char)text[u1 - 1])) u1--;
  if (ne == 0) return parse_fail(c, col, "expected a channel name before its unit, found nothing");
  if (ne >= DS_NAME_MAX) return parse_fail(c, col, "expected a channel name of at most %d characters", DS_NAME_MAX - 1);
  if (u1 - u0 >= DS_NAME_MAX) return parse_fail(c, col, "expected a unit of at most %d characters", DS_NAME_MAX - 1);
  memcpy(name, text, ne);
  name[ne] = 0;
  memcpy(unit, text + u0, u1 - u0);
  unit[u1 - u0] = 0;
  return DS_OK;
}

static ds_status parse_header(cursor *c, char delim, splitter *sp, header *h) {
  ds_status st = split(c, delim, sp);
  if (st) return st;
  h->n = sp->n;
  h->name = malloc(h->n * sizeof *h->name);
  h->unit = malloc(h->n * sizeof *h->unit);
  h->col = malloc(h->n * sizeof *h->col);
  size_t nslots = 16;
  while (nslots < 2 * h->n) nslots *= 2;
  name_set set = { calloc(nslots, sizeof(size_t)), nslots - 1 };   /* slot holds index + 1 */
  if (!h->name || !h->unit || !h->col || !set.slot) {
    free(set.slot);
    return ds_fail(c->err, DS_ENOMEM, "out of memory reading %s (%zu columns)", c->name, h->n);
  }
  for (size_t k = 0; k < h->n && st == DS_OK; k++) {
    const field *f = &sp->f[k];
    const char *text = field_text(sp, c, f);
    h->col[k] = f->col;
    if (f->len == 0) {
      st = parse_fail(c, f->col, "expected a channel name in the header, found nothing");
      break;
    }
    /* a header of numbers means the header is missing */
    char num[64], *numend;
    if (k == 0 && !f->quoted && f->len < sizeof num) {
      memcpy(num, text, f->len);
      num[f->len] = 0;
      strtod(num, &numend);
      if (numend > num && *numend == 0) {
        char tok[40];
        quote_token(text, f->len, tok, sizeof tok);
        st = parse_fail(c, f->col, "expected a header line of channel names (such as 't [s],alpha [rad]'), found %s",
                        tok);
        break;
      }
    }
    if ((st = name_and_unit(c, text, f->len, f->col, h->name[k], h->unit[k]))) break;
    size_t i = (size_t)hash_name(h->name[k]) & set.mask;
    while (set.slot[i] && strcmp(h->name[set.slot[i] - 1], h->name[k]) != 0) i = (i + 1) & set.mask;
    if (set.slot[i])
      st = parse_fail(c, f->col, "duplicate channel name '%s' (also column %zu of the header)", h->name[k],
                      set.slot[i]);
    else
      set.slot[i] = k + 1;
  }
  free(set.slot);
  return st;
}

/* "t", or "time" in any case ("T" is a temperature as often as a time). */
static int is_time_name(const char *s) { return strcmp(s, "t") == 0 || strcasecmp(s, "time") == 0; }

/* The names of the header for messages: "'a', 'b', 'c' (and 7 more)". */
static void list_names(const header *h, char *out, size_t size) {
  size_t used = 0;
  out[0] = 0;
  for (size_t k = 0; k < h->n && used + DS_NAME_MAX + 24 < size; k++)
    used += (size_t)snprintf(out + used, size - used, "%s'%s'", k ? ", " : "", h->name[k]);
  if (h->n > 8 && used + 24 < size) snprintf(out + used, size - used, " (%zu columns)", h->n);
}

/* Finds the time column: opt->time_name, or the one called t/time (any case). */
static ds_status find_time(cursor *c, const ds_csv_options *opt, const header *h, char delim, int delim_named,
                           size_t *tcol) {
  *tcol = (size_t)-1;
  char names[512];
  if (opt->time_name) {
    for (size_t k = 0; k < h->n && *tcol == (size_t)-1; k++)
      if (strcmp(h->name[k], opt->time_name) == 0) *tcol = k;
    for (size_t k = 0; k < h->n && *tcol == (size_t)-1; k++)
      if (strcasecmp(h->name[k], opt->time_name) == 0) *tcol = k;
    if (*tcol == (size_t)-1) {
      list_names(h, names, sizeof names);
      return parse_fail(c, 1, "expected the time column '%s' (option time) in the header, found %s",
                        opt->time_name, names);
    }
  } else {
    /* "t" (dynstab's own name) wins, so a data set with a "time" channel
    ** reads back; without one, the column called "time" in any case */
    for (size_t k = 0; k < h->n && *tcol == (size_t)-1; k++)
      if (strcmp(h->name[k], "t") == 0) *tcol = k;
    if (*tcol == (size_t)-1)
      for (size_t k = 0; k < h->n; k++) {
        if (!is_time_name(h->name[k])) continue;
        if (*tcol != (size_t)-1)
          return parse_fail(c, h->col[k], "two time columns, '%s' (column %zu) and '%s': name the time column "
                            "with time = \"...\"", h->name[*tcol], *tcol + 1, h->name[k]);
        *tcol = k;
      }
  }
  if (*tcol == (size_t)-1 && opt->require_time) {
    list_names(h, names, sizeof names);
    const char *other = NULL;
    if (h->n == 1)
      for (const char *p = c->line; p < c->end && !other; p++)
        if ((*p == ';' || *p == '\t' || *p == ',') && *p != delim) other = delim_name(*p);
    if (other)
      return parse_fail(c, 1, "the header has a single column with delimiter = %s%s; the file seems separated by "
                        "%s (name that delimiter, or leave the option out to detect it)",
                        delim_name(delim), delim_named ? " (as named)" : "", other);
    return parse_fail(c, (size_t)(c->end - c->line) + 1,
                      "expected a time column ('t', or 'time' or 'Time (s)' in any case; or name it with time = \"...\"), "
                      "found %s", names);
  }
  return DS_OK;
}

/* -------------------------------------------------------------- cells */

/* A cell as a number: 0 with *v set, 1 missing (empty or NaN), -1 not a number. */
static int parse_cell(const char *text, size_t len, double *v) {
  char buf[128];
  if (len == 0) return 1;
  if (len >= sizeof buf) return -1;
  memcpy(buf, text, len);
  buf[len] = 0;
  if (strcasecmp(buf, "nan") == 0 || strcasecmp(buf, "-nan") == 0 || strcmp(buf, "NA") == 0) return 1;
  char *e;
  errno = 0;
  *v = strtod(buf, &e);
  if (e == buf || *e != 0) return -1;
  if (isnan(*v)) return 1;
  return 0;
}

/* Drops rows with a missing value, or interpolates the missing values of each
** channel linearly in time (in the row number when the file has no time
** column); the counts go into the metadata. */
static ds_status mend_missing(cursor *c, const ds_csv_options *opt, const header *h, size_t tcol, double *rows,
                              size_t *nrows, const size_t *lines, ds_dataset *meta) {
  size_t n = *nrows, w = h->n;
  if (opt->missing == DS_CSV_MISSING_DROP) {
    size_t kept = 0;
    for (size_t i = 0; i < n; i++) {
      int bad = 0;
      for (size_t k = 0; k < w; k++) bad |= isnan(rows[i * w + k]);
      if (bad) continue;
      if (kept != i) memmove(rows + kept * w, rows + i * w, w * sizeof *rows);
      kept++;
    }
    if (kept == 0)
      return ds_fail(c->err, DS_EPARSE, "%s: every row has a missing value: nothing left after missing = \"drop\"",
                     c->name);
    *nrows = kept;
    return ds_dataset_set_number(meta, DS_KEY_LOAD_DROPPED_ROWS, (double)(n - kept))
             ? ds_fail(c->err, DS_ENOMEM, "out of memory") : DS_OK;
  }
  size_t touched = 0;
  for (size_t k = 0; k < w; k++) {
    if (k == tcol) continue;
    size_t prev = (size_t)-1;
    for (size_t i = 0; i < n; i++) {
      if (!isnan(rows[i * w + k])) {
        prev = i;
        continue;
      }
      size_t next = i + 1;
      while (next < n && isnan(rows[next * w + k])) next++;
      if (prev == (size_t)-1 || next == n) {
        c->lineno = lines[i];
        return parse_fail(c, h->col[k], "cannot interpolate the missing value of channel '%s': no valid sample %s it",
                          h->name[k], prev == (size_t)-1 ? "before" : "after");
      }
      /* without a time column (time = false) the rows are the abscissa:
      ** equally spaced samples, the only spacing such a file states */
      const int by_row = tcol == (size_t)-1;
      double t0 = by_row ? (double)prev : rows[prev * w + tcol], t1 = by_row ? (double)next : rows[next * w + tcol];
      double y0 = rows[prev * w + k], y1 = rows[next * w + k];
      for (size_t j = i; j < next; j++) {
        double s = ((by_row ? (double)j : rows[j * w + tcol]) - t0) / (t1 - t0);
        rows[j * w + k] = y0 + s * (y1 - y0);
        touched++;
      }
      i = next - 1;
    }
  }
  return ds_dataset_set_number(meta, DS_KEY_LOAD_INTERPOLATED_SAMPLES, (double)touched)
           ? ds_fail(c->err, DS_ENOMEM, "out of memory") : DS_OK;
}

/* Finds the end of the line starting at p: LF, CRLF or CR alone. */
static const char *line_end(const char *p, const char *end, const char **next) {
  for (const char *q = p; q < end; q++) {
    if (*q == '\n') {
      *next = q + 1;
      return q;
    }
    if (*q == '\r') {
      *next = q + 1 < end && q[1] == '\n' ? q + 2 : q + 1;
      return q;
    }
  }
  *next = end;
  return end;
}

ds_dataset *ds_csv_parse(const char *text, size_t size, const char *name, const ds_csv_options *opt,
                         ds_error *err) {
  ds_csv_options defaults;
  if (!opt) {
    ds_csv_defaults(&defaults);
    opt = &defaults;
  }
  char delim = opt->delimiter;
  int delim_named = delim != 0;
  cursor c = { .name = name ? name : "(text)", .err = err };
  ds_dataset *meta = ds_dataset_new(0);        /* collects metadata until the size is known */
  header h = { 0 };
  splitter sp = { 0 };
  double *rows = NULL;
  size_t *lines = NULL;                        /* the line of each row, for messages after parsing */
  size_t nrows = 0, cap = 0;
  ds_dataset *ds = NULL;
  int have_header = 0, saw_anything = 0, any_missing = 0;
  size_t tcol = (size_t)-1;
  size_t t_line = 0;
  if (!meta) {
    ds_fail(err, DS_ENOMEM, "out of memory reading %s", c.name);
    goto fail;
  }
  const char *p = text, *end = text + size;
  if (size >= 2 && (((unsigned char)p[0] == 0xFF && (unsigned char)p[1] == 0xFE) ||
                    ((unsigned char)p[0] == 0xFE && (unsigned char)p[1] == 0xFF))) {
    ds_fail(err, DS_EPARSE, "%s:1:1: expected UTF-8 text, found a UTF-16 byte-order mark (save the file as UTF-8)",
            c.name);
    goto fail;
  }
  if (size >= 3 && (unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB && (unsigned char)p[2] == 0xBF)
    p += 3;   /* UTF-8 byte-order mark from spreadsheet exports */
  while (p < end) {
    const char *next;
    c.line = p;
    c.end = line_end(p, end, &next);
    c.lineno++;
    p = next;
    const char *nul = c.end > c.line ? memchr(c.line, 0, (size_t)(c.end - c.line)) : NULL;
    if (nul) {
      parse_fail(&c, col_of(&c, nul), "expected text, found a NUL byte (a binary file?)");
      goto fail;
    }
    if (is_blank(c.line, c.end)) continue;
    saw_anything = 1;
    if (!have_header) {
      if (c.line[0] == '#') {
        if (parse_meta(&c, meta)) goto fail;
        continue;
      }
      if (!delim) delim = detect_delimiter(c.line, c.end);
      if (delim != ',' && delim != ';' && delim != '\t') {
        ds_fail(err, DS_EINVAL, "%s: delimiter %s: expected ',', ';' or a tab", c.name, delim_name(delim));
        goto fail;
      }
      if (parse_header(&c, delim, &sp, &h)) goto fail;
      if (find_time(&c, opt, &h, delim, delim_named, &tcol)) goto fail;
      have_header = 1;
      continue;
    }
    if (c.line[0] == '#') {
      parse_fail(&c, 1, "expected a data row, found a comment (metadata goes before the header)");
      goto fail;
    }
    if (split(&c, delim, &sp)) goto fail;
    if (sp.n != h.n) {
      size_t col = sp.n > h.n ? sp.f[h.n].col : (size_t)(c.end - c.line) + 1;
      parse_fail(&c, col, "expected %zu fields as in the header, found %zu", h.n, sp.n);
      goto fail;
    }
    if (nrows == cap) {
      size_t grown_cap = cap ? 2 * cap : (h.n < 4096 ? 4096 / h.n : 1);
      if (grown_cap > SIZE_MAX / sizeof(double) / h.n) {
        ds_fail(err, DS_ENOMEM, "%s: too many values (%zu rows of %zu)", c.name, nrows, h.n);
        goto fail;
      }
      double *grown = realloc(rows, grown_cap * h.n * sizeof *grown);
      if (grown) rows = grown;
      size_t *gl = grown ? realloc(lines, grown_cap * sizeof *gl) : NULL;
      if (gl) lines = gl;
      if (!grown || !gl) {
        ds_fail(err, DS_ENOMEM, "out of memory reading %s (%zu rows)", c.name, nrows);
        goto fail;
      }
      cap = grown_cap;
    }
    double *row = rows + nrows * h.n;
    for (size_t k = 0; k < h.n; k++) {
      const field *f = &sp.f[k];
      const char *ft = field_text(&sp, &c, f);
      char tok[40];
      int r = parse_cell(ft, f->len, &row[k]);
      if (r < 0) {
        quote_token(ft, f->len, tok, sizeof tok);
        double alt;
        char fixed[128];
        int decimal_comma = 0;
        if (delim != ',' && f->len < sizeof fixed && memchr(ft, ',', f->len)) {
          for (size_t i = 0; i < f->len; i++) fixed[i] = ft[i] == ',' ? '.' : ft[i];
          decimal_comma = parse_cell(fixed, f->len, &alt) == 0;
        }
        parse_fail(&c, f->col, "expected a number for channel '%s', found %s%s", h.name[k], tok,
                   decimal_comma ? " (a decimal comma? the decimal mark must be '.')" : "");
        goto fail;
      }
      if (r == 0 && !isfinite(row[k])) {
        quote_token(ft, f->len, tok, sizeof tok);
        parse_fail(&c, f->col, "expected a finite number for channel '%s', found %s", h.name[k], tok);
        goto fail;
      }
      if (r == 1) {
        if (k == tcol) {
          parse_fail(&c, f->col, "expected a sample time in the time column '%s', found %s", h.name[k],
                     f->len ? "NaN" : "an empty cell");
          goto fail;
        }
        if (opt->missing == DS_CSV_MISSING_ERROR) {
          if (f->len == 0)
            parse_fail(&c, f->col, "empty cell for channel '%s' (a missing value: load with missing = \"drop\" "
                       "or \"interpolate\" to accept missing values)", h.name[k]);
          else {
            quote_token(ft, f->len, tok, sizeof tok);
            parse_fail(&c, f->col, "expected a finite number for channel '%s', found %s (a dropout? load with "
                       "missing = \"drop\" or \"interpolate\")", h.name[k], tok);
          }
          goto fail;
        }
        row[k] = NAN;
        any_missing = 1;
      }
    }
    if (tcol != (size_t)-1 && nrows > 0) {
      double prev = rows[(nrows - 1) * h.n + tcol];
      if (!(row[tcol] > prev)) {
        parse_fail(&c, sp.f[tcol].col,
                   "expected the sample time to increase: t = %.17g is not after t = %.17g (line %zu)", row[tcol],
                   prev, t_line);
        goto fail;
      }
    }
    t_line = c.lineno;
    lines[nrows] = c.lineno;
    nrows++;
  }
  if (!saw_anything) {
    ds_fail(err, DS_EPARSE, "%s:1:1: expected a header line such as 't [s],alpha [rad]', found an empty file",
            c.name);
    goto fail;
  }
  if (!have_header) {
    ds_fail(err, DS_EPARSE, "%s:%zu: expected a header line after the comments, found the end of the file", c.name,
            c.lineno);
    goto fail;
  }
  if (nrows == 0) {
    ds_fail(err, DS_EPARSE, "%s:%zu: expected data rows after the header, found the end of the file", c.name,
            c.lineno);
    goto fail;
  }
  if (opt->missing != DS_CSV_MISSING_ERROR) {
    (void)any_missing;
    if (mend_missing(&c, opt, &h, tcol, rows, &nrows, lines, meta)) goto fail;
  }
  ds = ds_dataset_new(nrows);
  ds_channel *chans = ds ? calloc(h.n, sizeof *chans) : NULL;
  if (!chans) {
    ds_fail(err, DS_ENOMEM, "out of memory reading %s", c.name);
    goto fail;
  }
  /* The names are unique (checked with the hash set), so the channels are
  ** placed directly rather than through ds_dataset_add, whose look-up by
  ** name would make a wide file quadratic. Time first, as "t"; the others
  ** in file order. */
  ds->channels = chans;
  ds->channel_capacity = h.n;
  c.lineno = 1;
  for (int pass = 0; pass < 2; pass++)
    for (size_t k = 0; k < h.n; k++) {
      if ((pass == 0) != (k == tcol)) continue;
      ds_channel *ch = &ds->channels[ds->nchannels];
      ch->values = malloc(nrows * sizeof *ch->values);
      if (!ch->values) {
        ds_fail(err, DS_ENOMEM, "out of memory reading %s", c.name);
        goto fail;
      }
      ds->nchannels++;
      snprintf(ch->name, sizeof ch->name, "%s", k == tcol ? "t" : h.name[k]);
      snprintf(ch->unit, sizeof ch->unit, "%s", h.unit[k]);
      for (size_t i = 0; i < nrows; i++) ch->values[i] = rows[i * h.n + k];
      if (k == tcol && strcmp(h.name[k], "t") != 0)
        for (size_t j = 0; j < h.n; j++)
          if (strcmp(h.name[j], "t") == 0) {
            parse_fail(&c, h.col[j], "channel 't' is not the time column '%s': name the time column with "
                       "time = \"...\" or rename channel 't'", h.name[k]);
            goto fail;
          }
      if (!opt->convert_units) continue;
      ds_unit_si si;
      ds_error uerr;
      if (ds_unit_convert_to_si(ch->unit, ch->values, nrows, &si, &uerr)) {
        parse_fail(&c, h.col[k], "channel '%s': %s (load with convert = false to keep the values as written)",
                   h.name[k], uerr.message);
        goto fail;
      }
      if (k == tcol && !si.is_time && !(si.dimensionless && si.identity)) {
        parse_fail(&c, h.col[k], "the time column '%s' has unit '%s', expected a time unit such as s or ms",
                   h.name[k], ch->unit);
        goto fail;
      }
      snprintf(ch->unit, sizeof ch->unit, "%s", k == tcol ? "s" : si.si_unit);
    }
  if (ds_dataset_copy_meta(ds, meta)) {
    ds_fail(err, DS_ENOMEM, "out of memory reading %s", c.name);
    goto fail;
  }
  ds_dataset_free(meta);
  free(rows);
  free(lines);
  free(sp.f);
  free(sp.scratch);
  header_free(&h);
  return ds;
fail:
  ds_dataset_free(ds);
  ds_dataset_free(meta);
  free(rows);
  free(lines);
  free(sp.f);
  free(sp.scratch);
  header_free(&h);
  return NULL;
}

ds_dataset *ds_csv_load(const char *path, const ds_csv_options *opt, ds_error *err) {
  struct stat sb;
  if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode)) {
    ds_fail(err, DS_EIO, "'%s' is a directory, expected a CSV file", path);
    return NULL;
  }
  FILE *f = fopen(path, "rb");
  if (!f) {
    ds_fail(err, DS_EIO, "cannot open '%s': %s", path, strerror(errno));
    return NULL;
  }
  size_t cap = 1 << 16, n = 0;
  char *buf = malloc(cap);
  while (buf) {
    if (n == cap) {
      char *grown = realloc(buf, cap * 2);
      if (!grown) {
        free(buf);
        buf = NULL;
        break;
      }
      buf = grown;
      cap *= 2;
    }
    size_t got = fread(buf + n, 1, cap - n, f);
    n += got;
    if (got == 0) break;
  }
  int failed = ferror(f), read_errno = errno;
  fclose(f);
  if (!buf) {
    ds_fail(err, DS_ENOMEM, "out of memory reading '%s'", path);
    return NULL;
  }
  if (failed) {
    free(buf);
    ds_fail(err, DS_EIO, "error reading '%s': %s", path, strerror(read_errno));
    return NULL;
  }
  /* messages name the file as the caller gave it, as compilers do */
  ds_dataset *ds = ds_csv_parse(buf, n, path, opt, err);
  free(buf);
  return ds;
}

/* Text a header field could not hold: the delimiter, brackets, quotes or
** line breaks. */
static int bad_text(const char *s, char delim) {
  for (; *s; s++)
    if (*s == delim || *s == '[' || *s == ']' || *s == '"' || *s == '\n' || *s == '\r') return 1;
  return 0;
}

/* A channel name also must not end in ')' (the reader would take "a (b)" as
** channel a in unit b) nor begin or end with a space (trimmed on reading). */
static int bad_name(const char *s, char delim) {
  size_t n = strlen(s);
  return bad_text(s, delim) || (n && (s[n - 1] == ')' || s[0] == ' ' || s[n - 1] == ' '));
}

ds_status ds_csv_save(const ds_dataset *ds, const char *path, const ds_csv_options *opt, ds_error *err) {
  ds_csv_options defaults;
  if (!opt) {
    ds_csv_defaults(&defaults);
    opt = &defaults;
  }
  char delim = opt->delimiter ? opt->delimiter : ',';
  if (delim != ',' && delim != ';' && delim != '\t')
    return ds_fail(err, DS_EINVAL, "delimiter '%c': expected ',', ';' or a tab", delim);
  for (size_t k = 0; k < ds->nchannels; k++) {
    if (bad_name(ds->channels[k].name, delim) || ds->channels[k].name[0] == '#')
      return ds_fail(err, DS_EINVAL, "channel name '%s' cannot be written to a CSV header (it contains '%c', '[', ']', "
                     "'\"' or a line break, ends in ')' or a space, or starts with '#' or a space)", ds->channels[k].name, delim);
    if (bad_text(ds->channels[k].unit, delim))
      return ds_fail(err, DS_EINVAL, "the unit '%s' of channel '%s' cannot be written to a CSV header",
                     ds->channels[k].unit, ds->channels[k].name);
  }
  for (size_t i = 0; i < ds->nmeta; i++)
    if (strpbrk(ds->meta[i].key, "=\n\r \t") || !ds->meta[i].key[0])
      return ds_fail(err, DS_EINVAL, "metadata key '%s' cannot be written (it contains '=', a space or a line break)",
                     ds->meta[i].key);
  for (size_t i = 0; i < ds->nmeta; i++)
    if (!ds->meta[i].text && !isfinite(ds->meta[i].number))
      return ds_fail(err, DS_EINVAL, "metadata '%s' is %g, which a CSV file cannot hold (set it as text)",
                     ds->meta[i].key, ds->meta[i].number);
  /* the loader refuses NaN and infinities (a NaN in a file is almost always
  ** a broken acquisition), so refuse to write one rather than write a file
  ** that cannot be read back */
  for (size_t k = 0; k < ds->nchannels; k++)
    for (size_t i = 0; i < ds->nsamples; i++)
      if (!isfinite(ds->channels[k].values[i]))
        return ds_fail(err, DS_EINVAL, "channel '%s' sample %zu is %g, which a CSV file cannot hold",
                       ds->channels[k].name, i + 1, ds->channels[k].values[i]);
  if (ds->nsamples == 0) return ds_fail(err, DS_EINVAL, "the data set has no samples to save");
  if (ds->nchannels == 0) return ds_fail(err, DS_EINVAL, "the data set has no channels to save");
  ds_atomic_file af;
  ds_status ast = ds_atomic_open(&af, path, err);
  if (ast != DS_OK) return ast;
  FILE *f = af.fp;
  fprintf(f, "# dynstab data set\n");
  for (size_t i = 0; i < ds->nmeta; i++) {
    const ds_meta *m = &ds->meta[i];
    if (m->text) {
      fprintf(f, "# %s = \"", m->key);
      for (const char *s = m->text; *s; s++) {
        if (*s == '"' || *s == '\\') fputc('\\', f), fputc(*s, f);
        else if (*s == '\n') fputs("\\n", f);
        else if (*s != '\r') fputc(*s, f);
      }
      fputs("\"\n", f);
    } else {
      fprintf(f, "# %s = %.17g\n", m->key, m->number);
    }
  }
  for (size_t k = 0; k < ds->nchannels; k++) {
    if (k) fputc(delim, f);
    fputs(ds->channels[k].name, f);
    if (ds->channels[k].unit[0]) fprintf(f, " [%s]", ds->channels[k].unit);
  }
  fputc('\n', f);
  char num[40];
  for (size_t i = 0; i < ds->nsamples; i++) {
    for (size_t k = 0; k < ds->nchannels; k++) {
      if (k) fputc(delim, f);
      int len = snprintf(num, sizeof num, "%.17g", ds->channels[k].values[i]);
      fwrite(num, 1, (size_t)len, f);
    }
    fputc('\n', f);
  }
  return ds_atomic_commit(&af, err);
}
