/*
** dataset_csv.c — CSV reader and writer of data sets (dataset_csv.h).
**
** The reader takes the whole file into memory and walks it line by line,
** keeping line and column for messages; rows go into one growing row-major
** buffer that is transposed into channels at the end (one allocation per
** doubling, not per value). The writer formats with %.17g, which is the
** shortest format guaranteed to read back to the same double.
*/
#include "dataset_csv.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

void ds_csv_defaults(ds_csv_options *o) {
  o->delimiter = ',';
  o->require_time = 1;
}

typedef struct cursor {
  const char *name;          /* file name for messages */
  const char *line;          /* start of the current line */
  const char *end;           /* end of the current line (before \r?\n) */
  size_t lineno;
  ds_error *err;
} cursor;

static ds_status parse_fail(cursor *c, const char *at, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 3, 4)))
#endif
  ;

static ds_status parse_fail(cursor *c, const char *at, const char *fmt, ...) {
  char msg[DS_ERROR_MAX];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return ds_fail(c->err, DS_EPARSE, "%s:%zu:%zu: %s", c->name, c->lineno, (size_t)(at - c->line) + 1, msg);
}

/* The token at p for "found '...'" (up to the delimiter, at most 24 chars). */
static void token(const char *p, const char *end, char delim, char *out, size_t size) {
  size_t n = 0;
  while (p + n < end && p[n] != delim && n < 24) n++;
  while (n > 0 && isspace((unsigned char)p[n - 1])) n--;
  if (n == 0)
    snprintf(out, size, "nothing");
  else
    snprintf(out, size, "'%.*s%s'", (int)n, p, p + n < end && p[n] != delim ? "..." : "");
}

static int is_blank(const char *p, const char *end) {
  for (; p < end; p++)
    if (!isspace((unsigned char)*p)) return 0;
  return 1;
}

static const char *skip_ws(const char *p, const char *end, char delim) {
  while (p < end && *p != delim && (*p == ' ' || *p == '\t')) p++;
  return p;
}

/* "# key = value" → metadata; other comment lines are ignored. */
static ds_status parse_meta(cursor *c, ds_dataset *ds) {
  const char *p = c->line + 1, *end = c->end;
  const char *eq = memchr(p, '=', (size_t)(end - p));
  if (!eq) return DS_OK;                       /* a plain comment */
  const char *k0 = p, *k1 = eq;
  while (k0 < k1 && isspace((unsigned char)*k0)) k0++;
  while (k1 > k0 && isspace((unsigned char)k1[-1])) k1--;
  if (k0 == k1) return parse_fail(c, eq, "expected a metadata key before '=', found nothing");
  if ((size_t)(k1 - k0) >= DS_NAME_MAX)
    return parse_fail(c, k0, "expected a metadata key of at most %d characters", DS_NAME_MAX - 1);
  for (const char *q = k0; q < k1; q++)
    if (isspace((unsigned char)*q)) return DS_OK; /* "# some words = x": prose, not a key */
  char key[DS_NAME_MAX];
  memcpy(key, k0, (size_t)(k1 - k0));
  key[k1 - k0] = 0;
  for (size_t i = 0; i < ds->nmeta; i++)
    if (strcmp(ds->meta[i].key, key) == 0) return parse_fail(c, k0, "duplicate metadata key '%s'", key);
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
      return parse_fail(c, q < v1 ? q + 1 : v1, "expected the closing '\"' to end the line");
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

typedef struct header {
  size_t n;
  char (*name)[DS_NAME_MAX];
  char (*unit)[DS_NAME_MAX];
} header;

static ds_status parse_header(cursor *c, char delim, header *h) {
  size_t cap = 16;
  h->n = 0;
  h->name = malloc(cap * sizeof *h->name);
  h->unit = malloc(cap * sizeof *h->unit);
  if (!h->name || !h->unit) return ds_fail(c->err, DS_ENOMEM, "out of memory reading %s", c->name);
  const char *p = c->line;
  for (;;) {
    const char *f0 = skip_ws(p, c->end, delim);
    const char *f1 = f0;
    while (f1 < c->end && *f1 != delim) f1++;
    const char *fe = f1;
    while (fe > f0 && isspace((unsigned char)fe[-1])) fe--;
    if (fe == f0) return parse_fail(c, f0, "expected a channel name in the header, found nothing");
    /* a header of numbers means the header is missing */
    char *numend;
    strtod(f0, &numend);
    if (numend > f0 && skip_ws(numend, c->end, delim) >= fe) {
      char tok[40];
      token(f0, c->end, delim, tok, sizeof tok);
      return parse_fail(c, f0, "expected a header line of channel names (such as 't [s],alpha [rad]'), found %s",
                        tok);
    }
    const char *n1 = f0;
    while (n1 < fe && *n1 != '[') n1++;
    const char *ne = n1;
    while (ne > f0 && isspace((unsigned char)ne[-1])) ne--;
    if (ne == f0) return parse_fail(c, f0, "expected a channel name before '[', found nothing");
    if ((size_t)(ne - f0) >= DS_NAME_MAX)
      return parse_fail(c, f0, "expected a channel name of at most %d characters", DS_NAME_MAX - 1);
    if (h->n == cap) {
      cap *= 2;
      void *a = realloc(h->name, cap * sizeof *h->name), *b = a ? realloc(h->unit, cap * sizeof *h->unit) : NULL;
      if (a) h->name = a;
      if (b) h->unit = b;
      if (!a || !b) return ds_fail(c->err, DS_ENOMEM, "out of memory reading %s", c->name);
    }
    char *name = h->name[h->n], *unit = h->unit[h->n];
    memcpy(name, f0, (size_t)(ne - f0));
    name[ne - f0] = 0;
    unit[0] = 0;
    if (n1 < fe) {
      /* "[unit]" must close and end the field */
      const char *u0 = n1 + 1, *u1 = memchr(u0, ']', (size_t)(fe - u0));
      if (!u1) return parse_fail(c, fe, "expected ']' to close the unit of channel '%s'", name);
      if (u1 + 1 != fe) return parse_fail(c, u1 + 1, "expected the delimiter after the unit of channel '%s'", name);
      while (u0 < u1 && isspace((unsigned char)*u0)) u0++;
      while (u1 > u0 && isspace((unsigned char)u1[-1])) u1--;
      if ((size_t)(u1 - u0) >= DS_NAME_MAX)
        return parse_fail(c, u0, "expected a unit of at most %d characters", DS_NAME_MAX - 1);
      memcpy(unit, u0, (size_t)(u1 - u0));
      unit[u1 - u0] = 0;
    }
    for (size_t i = 0; i < h->n; i++)
      if (strcmp(h->name[i], name) == 0)
        return parse_fail(c, f0, "duplicate channel name '%s' (also column %zu of the header)", name, i + 1);
    h->n++;
    if (f1 >= c->end) break;
    p = f1 + 1;
  }
  return DS_OK;
}

ds_dataset *ds_csv_parse(const char *text, size_t size, const char *name, const ds_csv_options *opt,
                         ds_error *err) {
  ds_csv_options defaults;
  if (!opt) {
    ds_csv_defaults(&defaults);
    opt = &defaults;
  }
  char delim = opt->delimiter ? opt->delimiter : ',';
  cursor c = { .name = name ? name : "(text)", .err = err };
  ds_dataset *meta = ds_dataset_new(0);        /* collects metadata until the size is known */
  header h = { 0 };
  double *rows = NULL;
  size_t nrows = 0, cap = 0;
  ds_dataset *ds = NULL;
  int have_header = 0, saw_anything = 0;
  size_t tcol = (size_t)-1;
  size_t t_line = 0;
  if (!meta) {
    ds_fail(err, DS_ENOMEM, "out of memory reading %s", c.name);
    goto fail;
  }
  const char *p = text, *end = text + size;
  while (p < end) {
    const char *nl = memchr(p, '\n', (size_t)(end - p));
    c.line = p;
    c.end = nl ? nl : end;
    if (c.end > c.line && c.end[-1] == '\r') c.end--;
    c.lineno++;
    p = nl ? nl + 1 : end;
    if (memchr(c.line, 0, (size_t)(c.end - c.line))) {
      parse_fail(&c, memchr(c.line, 0, (size_t)(c.end - c.line)), "expected text, found a NUL byte (a binary file?)");
      goto fail;
    }
    if (is_blank(c.line, c.end)) continue;
    saw_anything = 1;
    if (!have_header) {
      if (c.line[0] == '#') {
        if (parse_meta(&c, meta)) goto fail;
        continue;
      }
      if (parse_header(&c, delim, &h)) goto fail;
      have_header = 1;
      for (size_t i = 0; i < h.n; i++)
        if (strcmp(h.name[i], "t") == 0) tcol = i;
      if (opt->require_time && tcol == (size_t)-1) {
        c.line = c.end; /* column: end of the header line */
        ds_fail(err, DS_EPARSE, "%s:%zu: expected a 't' column (the sample times) in the header", c.name,
                c.lineno);
        goto fail;
      }
      continue;
    }
    if (c.line[0] == '#') {
      parse_fail(&c, c.line, "expected a data row, found a comment (metadata goes before the header)");
      goto fail;
    }
    if (nrows == cap) {
      cap = cap ? 2 * cap : 1024;
      double *grown = realloc(rows, cap * h.n * sizeof *grown);
      if (!grown) {
        ds_fail(err, DS_ENOMEM, "out of memory reading %s (%zu rows)", c.name, nrows);
        goto fail;
      }
      rows = grown;
    }
    double *row = rows + nrows * h.n;
    const char *q = c.line;
    for (size_t k = 0; k < h.n; k++) {
      const char *f0 = skip_ws(q, c.end, delim);
      char *e;
      double v = strtod(f0, &e);
      const char *after = skip_ws(e, c.end, delim);
      char tok[40];
      if (e == f0 || (after < c.end && *after != delim)) {
        token(f0, c.end, delim, tok, sizeof tok);
        parse_fail(&c, f0, "expected a number for channel '%s', found %s", h.name[k], tok);
        goto fail;
      }
      if (!isfinite(v)) {
        token(f0, c.end, delim, tok, sizeof tok);
        parse_fail(&c, f0, "expected a finite number for channel '%s', found %s", h.name[k], tok);
        goto fail;
      }
      row[k] = v;
      if (k + 1 < h.n) {
        if (after >= c.end) {
          parse_fail(&c, after, "expected %zu fields as in the header, found %zu", h.n, k + 1);
          goto fail;
        }
        q = after + 1;
      } else if (after < c.end) {
        size_t extra = 0;
        for (const char *s = after; s < c.end; s++) extra += *s == delim;
        parse_fail(&c, after + 1, "expected %zu fields as in the header, found %zu", h.n, h.n + extra);
        goto fail;
      }
    }
    if (tcol != (size_t)-1 && nrows > 0) {
      double prev = rows[(nrows - 1) * h.n + tcol];
      if (!(row[tcol] > prev)) {
        const char *f0 = c.line;
        for (size_t k = 0; k < tcol; k++) f0 = memchr(f0, delim, (size_t)(c.end - f0)) + 1;
        parse_fail(&c, skip_ws(f0, c.end, delim),
                   "expected the sample time to increase: t = %.17g is not after t = %.17g (line %zu)", row[tcol],
                   prev, t_line);
        goto fail;
      }
    }
    t_line = c.lineno;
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
  ds = ds_dataset_new(nrows);
  if (!ds) {
    ds_fail(err, DS_ENOMEM, "out of memory reading %s", c.name);
    goto fail;
  }
  /* "t" first, as every data set has it; the others in file order */
  for (int pass = 0; pass < 2; pass++)
    for (size_t k = 0; k < h.n; k++) {
      if ((pass == 0) != (k == tcol)) continue;
      double *v = ds_dataset_add(ds, h.name[k], h.unit[k], err);
      if (!v) goto fail;
      for (size_t i = 0; i < nrows; i++) v[i] = rows[i * h.n + k];
    }
  for (size_t i = 0; i < meta->nmeta; i++) {
    const ds_meta *m = &meta->meta[i];
    if (m->text ? ds_dataset_set_text(ds, m->key, m->text) : ds_dataset_set_number(ds, m->key, m->number)) {
      ds_fail(err, DS_ENOMEM, "out of memory reading %s", c.name);
      goto fail;
    }
  }
  ds_dataset_free(meta);
  free(rows);
  free(h.name);
  free(h.unit);
  return ds;
fail:
  ds_dataset_free(ds);
  ds_dataset_free(meta);
  free(rows);
  free(h.name);
  free(h.unit);
  return NULL;
}

ds_dataset *ds_csv_load(const char *path, const ds_csv_options *opt, ds_error *err) {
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
  int failed = ferror(f);
  fclose(f);
  if (!buf) {
    ds_fail(err, DS_ENOMEM, "out of memory reading '%s'", path);
    return NULL;
  }
  if (failed) {
    free(buf);
    ds_fail(err, DS_EIO, "error reading '%s'", path);
    return NULL;
  }
  /* messages name the file as the caller gave it, as compilers do */
  ds_dataset *ds = ds_csv_parse(buf, n, path, opt, err);
  free(buf);
  return ds;
}

static int bad_name(const char *s, char delim) {
  for (; *s; s++)
    if (*s == delim || *s == '[' || *s == ']' || *s == '\n' || *s == '\r') return 1;
  return 0;
}

ds_status ds_csv_save(const ds_dataset *ds, const char *path, const ds_csv_options *opt, ds_error *err) {
  ds_csv_options defaults;
  if (!opt) {
    ds_csv_defaults(&defaults);
    opt = &defaults;
  }
  char delim = opt->delimiter ? opt->delimiter : ',';
  for (size_t k = 0; k < ds->nchannels; k++) {
    if (bad_name(ds->channels[k].name, delim) || ds->channels[k].name[0] == '#')
      return ds_fail(err, DS_EINVAL, "channel name '%s' cannot be written to a CSV header (it contains '%c', '[', ']', "
                     "a line break or starts with '#')", ds->channels[k].name, delim);
    if (bad_name(ds->channels[k].unit, delim))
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
  size_t plen = strlen(path);
  char *tmp = malloc(plen + 16);
  if (!tmp) return ds_fail(err, DS_ENOMEM, "out of memory");
  snprintf(tmp, plen + 16, "%s.tmp-XXXXXX", path);
  int fd = mkstemp(tmp);
  if (fd < 0) {
    ds_status st = ds_fail(err, DS_EIO, "cannot create a temporary file beside '%s': %s", path, strerror(errno));
    free(tmp);
    return st;
  }
  fchmod(fd, 0644); /* mkstemp makes 0600; a data file is for others to read */
  FILE *f = fdopen(fd, "w");
  if (!f) {
    close(fd);
    unlink(tmp);
    free(tmp);
    return ds_fail(err, DS_EIO, "cannot write '%s': %s", path, strerror(errno));
  }
  /* a big buffer: the rows are many small writes */
  setvbuf(f, NULL, _IOFBF, 1 << 16);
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
  int bad = ferror(f);
  if (fflush(f) != 0) bad = 1;
  if (fsync(fileno(f)) != 0 && errno != EINVAL) bad = 1;
  if (fclose(f) != 0) bad = 1;
  if (bad) {
    int e = errno;
    unlink(tmp);
    free(tmp);
    return ds_fail(err, DS_EIO, "error writing '%s': %s (nothing was written)", path, strerror(e));
  }
  if (rename(tmp, path) != 0) {
    int e = errno;
    unlink(tmp);
    free(tmp);
    return ds_fail(err, DS_EIO, "cannot rename the temporary file to '%s': %s", path, strerror(e));
  }
  free(tmp);
  return DS_OK;
}
