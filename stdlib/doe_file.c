/*
** doe_file.c — reading and writing design files (doe_file.h): the CSV
** table in dynstab's, Minitab's or JMP's layout, and its cJSON sidecar.
** Nothing read is trusted: every number of the sidecar is range-checked
** before it is converted to an integer type, generators are parsed, and
** every bookkeeping cell of the table is checked (positive, unique run
** orders; known point types) with file, line and column in the message.
*/
#include "doe_file.h"

#include "atomic_file.h"
#include "text_buf.h"

#include <cjson/cJSON.h>
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const bookkeeping[4] = { "run_order", "std_order", "block", "pt_type" };

/* Shortest of %.15g, %.16g, %.17g that reads back to the same double. */
static void fmt_number(char *buf, size_t size, double v) {
  for (int prec = 15; prec <= 17; prec++) {
    snprintf(buf, size, "%.*g", prec, v);
    if (strtod(buf, NULL) == v) return;
  }
}

/* ---------------------------------------------------------------- save */

static cJSON *sidecar_json(const doe_design *d) {
  cJSON *root = cJSON_CreateObject();
  if (!root) return NULL;
  cJSON_AddStringToObject(root, "format", "dynstab-design");
  cJSON_AddNumberToObject(root, "version", 1);
  cJSON_AddStringToObject(root, "type", doe_type_name(d->type));
  cJSON_AddNumberToObject(root, "runs", (double)d->n);
  cJSON *fs = cJSON_AddArrayToObject(root, "factors");
  for (size_t j = 0; j < d->k; j++) {
    const doe_factor *f = &d->factors[j];
    cJSON *o = cJSON_CreateObject();
    cJSON_AddStringToObject(o, "name", f->name);
    cJSON_AddStringToObject(o, "unit", f->unit);
    cJSON_AddNumberToObject(o, "low", f->low);
    cJSON_AddNumberToObject(o, "high", f->high);
    /* coded = (x - (low + high)/2) / ((high - low)/2) */
    cJSON_AddStringToObject(o, "coding", "linear");
    if (f->nlevels > 2) {
      cJSON_AddNumberToObject(o, "nlevels", (double)f->nlevels);
      if (f->levels_given) cJSON_AddItemToObject(o, "levels", cJSON_CreateDoubleArray(f->levels, (int)f->nlevels));
    }
    cJSON_AddItemToArray(fs, o);
  }
  cJSON *g = cJSON_AddArrayToObject(root, "generators");
  for (size_t i = 0; i < d->ngen; i++) cJSON_AddItemToArray(g, cJSON_CreateString(d->generators[i]));
  if (isnan(d->alpha)) cJSON_AddNullToObject(root, "alpha");
  else cJSON_AddNumberToObject(root, "alpha", d->alpha);
  cJSON_AddBoolToObject(root, "inscribed", d->inscribed);
  /* seeds above 2^53 would not survive a JSON double: write them as strings */
  if (d->seed <= ((uint64_t)1 << 53)) cJSON_AddNumberToObject(root, "seed", (double)d->seed);
  else {
    char s[32];
    snprintf(s, sizeof s, "%llu", (unsigned long long)d->seed);
    cJSON_AddStringToObject(root, "seed", s);
  }
  cJSON_AddBoolToObject(root, "randomized", d->randomized);
  cJSON_AddNumberToObject(root, "center", (double)d->center);
  cJSON_AddNumberToObject(root, "blocks", (double)d->nblocks);
  cJSON_AddNumberToObject(root, "replicates", (double)d->replicates);
  if (d->model[0]) cJSON_AddStringToObject(root, "model", d->model);
  cJSON *r = cJSON_AddArrayToObject(root, "responses");
  for (size_t i = 0; i < d->nresp; i++) cJSON_AddItemToArray(r, cJSON_CreateString(d->resp_name[i]));
  return root;
}

/* A row and its sort key: rows in run order (Minitab's worksheet order,
** and JMP's only order); the row index breaks ties, so the sort is stable. */
typedef struct keyed_row { long key; size_t row; } keyed_row;

static int cmp_keyed(const void *a, const void *b) {
  const keyed_row *x = a, *y = b;
  if (x->key != y->key) return x->key < y->key ? -1 : 1;
  return x->row < y->row ? -1 : x->row > y->row;
}

/* JMP's pattern character of one coded value. */
static char pattern_char(double c) {
  const double tol = 1e-9;
  if (fabs(c + 1) <= tol) return '-';
  if (fabs(c - 1) <= tol) return '+';
  if (fabs(c) <= tol) return '0';
  if (c < -1) return 'a';
  if (c > 1) return 'A';
  return '.';   /* an interior level: no JMP pattern letter */
}

ds_status doe_file_format_as(const doe_design *d, doe_file_layout layout, char **csv, char **json_out, ds_error *err) {
  *csv = *json_out = NULL;
  ds_buf b;
  ds_buf_init(&b);
  char num[64];
  keyed_row *order = malloc((d->n ? d->n : 1) * sizeof *order);
  char *pattern = malloc(d->k + 1);
  if (!order || !pattern) {
    free(order), free(pattern);
    return ds_fail(err, DS_ENOMEM, "out of memory formatting a %zu-run design", d->n);
  }
  for (size_t r = 0; r < d->n; r++) order[r] = (keyed_row){ layout == DOE_LAYOUT_DYNSTAB ? 0 : d->run_order[r], r };
  int rsm = 0;   /* Minitab names the column PtType in response-surface designs, CenterPt in factorials */
  for (size_t r = 0; r < d->n; r++) rsm |= d->pt_type[r] != DOE_PT_CORNER && d->pt_type[r] != DOE_PT_CENTER;
  if (layout == DOE_LAYOUT_DYNSTAB) {
    for (int i = 0; i < 4; i++) ds_buf_puts(&b, i ? "," : ""), ds_buf_puts(&b, bookkeeping[i]);
  } else {
    qsort(order, d->n, sizeof *order, cmp_keyed);
    ds_buf_puts(&b, layout == DOE_LAYOUT_MINITAB ? (rsm ? "StdOrder,RunOrder,PtType,Blocks" : "StdOrder,RunOrder,CenterPt,Blocks")
                                            : "Pattern");
  }
  for (size_t j = 0; j < d->k; j++) ds_buf_puts(&b, ","), ds_buf_puts(&b, d->factors[j].name);
  for (size_t j = 0; j < d->nresp; j++) ds_buf_puts(&b, ","), ds_buf_puts(&b, d->resp_name[j]);
  ds_buf_puts(&b, "\n");
  for (size_t i = 0; i < d->n; i++) {
    size_t r = order[i].row;
    if (layout == DOE_LAYOUT_DYNSTAB)
      snprintf(num, sizeof num, "%d,%d,%d,%d", d->run_order[r], d->std_order[r], d->block[r], d->pt_type[r]);
    else if (layout == DOE_LAYOUT_MINITAB)
      snprintf(num, sizeof num, "%d,%d,%d,%d", d->std_order[r], d->run_order[r], d->pt_type[r], d->block[r]);
    else {
      for (size_t j = 0; j < d->k; j++) pattern[j] = pattern_char(d->coded[r * d->k + j]);
      pattern[d->k] = 0;
      num[0] = '\0';
      ds_buf_puts(&b, pattern);   /* one letter per factor: may be longer than num */
    }
    ds_buf_puts(&b, num);
    for (size_t j = 0; j < d->k; j++) {
      fmt_number(num, sizeof num, d->x[r * d->k + j]);
      ds_buf_puts(&b, ","), ds_buf_puts(&b, num);
    }
    for (size_t j = 0; j < d->nresp; j++) {
      double v = d->resp[j * d->n + r];
      ds_buf_puts(&b, ",");
      /* a response not measured yet is an empty cell, as in a spreadsheet */
      if (isfinite(v)) fmt_number(num, sizeof num, v), ds_buf_puts(&b, num);
    }
    ds_buf_puts(&b, "\n");
  }
  free(order), free(pattern);
  cJSON *root = sidecar_json(d);
  char *json = root ? cJSON_Print(root) : NULL;
  cJSON_Delete(root);
  char *jn = json ? malloc(strlen(json) + 2) : NULL;
  ds_buf_add(&b, "", 0);   /* the CSV is a C string even when empty */
  if (b.oom || !jn) {
    ds_buf_free(&b), free(jn);
    if (json) cJSON_free(json);
    return ds_fail(err, DS_ENOMEM, "out of memory formatting a %zu-run design", d->n);
  }
  size_t jl = strlen(json);
  memcpy(jn, json, jl);
  jn[jl] = '\n';
  jn[jl + 1] = '\0';
  cJSON_free(json);
  *csv = b.data;   /* the caller frees it */
  *json_out = jn;
  return DS_OK;
}

ds_status doe_file_format(const doe_design *d, char **csv, char **json_out, ds_error *err) {
  return doe_file_format_as(d, DOE_LAYOUT_DYNSTAB, csv, json_out, err);
}

ds_status doe_file_save_as(const doe_design *d, const char *path, doe_file_layout layout, ds_error *err) {
  char side[4096];
  if ((size_t)snprintf(side, sizeof side, "%s.json", path) >= sizeof side) return ds_fail(err, DS_EIO, "path too long: %s", path);
  char *csv, *json;
  ds_status st = doe_file_format_as(d, layout, &csv, &json, err);
  if (st) return st;
  /* sidecar first: a CSV never exists without the sidecar that describes it */
  st = ds_write_file_atomic(side, json, strlen(json), err);
  if (st == DS_OK) st = ds_write_file_atomic(path, csv, strlen(csv), err);
  free(csv), free(json);
  return st;
}

ds_status doe_file_save(const doe_design *d, const char *path, ds_error *err) {
  return doe_file_save_as(d, path, DOE_LAYOUT_DYNSTAB, err);
}

/* ---------------------------------------------------------------- load */

/* line:column of a byte offset in text (1-based). */
static void position(const char *text, size_t off, size_t *line, size_t *col) {
  *line = 1, *col = 1;
  for (size_t i = 0; i < off; i++) {
    if (text[i] == '\n') (*line)++, *col = 1;
    else (*col)++;
  }
}

/* The whole file, NUL-terminated; a NUL byte inside it is an error (the
** line splitter would silently stop there). */
static char *read_file(const char *path, size_t *len, int *missing, ds_error *err) {
  FILE *fp = fopen(path, "rb");
  if (!fp) {
    if (missing) *missing = errno == ENOENT;
    ds_fail(err, DS_EIO, "cannot open %s: %s", path, strerror(errno));
    return NULL;
  }
  char *s = NULL;
  size_t n = 0, cap = 0;
  for (;;) {
    if (n + 4096 + 1 > cap) {
      cap = cap ? cap * 2 : 8192;
      char *t = realloc(s, cap);
      if (!t) {
        free(s);
        fclose(fp);
        ds_fail(err, DS_ENOMEM, "out of memory reading %s", path);
        return NULL;
      }
      s = t;
    }
    size_t got = fread(s + n, 1, 4096, fp);
    n += got;
    if (got < 4096) break;
  }
  int bad = ferror(fp), e = errno;
  fclose(fp);
  if (bad) {
    free(s);
    ds_fail(err, DS_EIO, "error reading %s: %s", path, e == EISDIR ? "it is a directory" : strerror(e));
    return NULL;
  }
  s[n] = '\0';
  const char *nul = memchr(s, 0, n);
  if (nul) {
    size_t line, col;
    position(s, (size_t)(nul - s), &line, &col);
    free(s);
    ds_fail(err, DS_EPARSE, "%s:%zu:%zu: expected text, found a NUL byte (a binary file?)", path, line, col);
    return NULL;
  }
  *len = n;
  return s;
}

/* One CSV field: its text (unquoted, in a scratch buffer) and its column. */
typedef struct csv_field { char *text; size_t col; } csv_field;

/* Splits one line (without its newline) into fields. Double-quoted fields
** ("a,b", "say ""hi""") are supported since other tools quote headers. */
static ds_status split_line(const char *path, size_t lineno, char *line, csv_field **fields, size_t *nf,
                            size_t *cap, ds_error *err) {
  *nf = 0;
  char *p = line;
  for (;;) {
    if (*nf == *cap) {
      size_t c = *cap ? *cap * 2 : 16;
      csv_field *t = realloc(*fields, c * sizeof *t);
      if (!t) return ds_fail(err, DS_ENOMEM, "out of memory");
      *fields = t, *cap = c;
    }
    csv_field *f = &(*fields)[(*nf)++];
    f->col = (size_t)(p - line) + 1;
    if (*p == '"') {
      char *w = p, *r = p + 1;
      f->text = w;
      for (;;) {
        if (*r == '\0') return ds_fail(err, DS_EPARSE, "%s:%zu:%zu: unterminated quoted field", path, lineno, f->col);
        if (*r == '"') {
          if (r[1] == '"') { *w++ = '"'; r += 2; continue; }
          r++;
          break;
        }
        *w++ = *r++;
      }
      if (*r != ',' && *r != '\0')
        return ds_fail(err, DS_EPARSE, "%s:%zu:%zu: expected ',' after the quoted field", path, lineno, (size_t)(r - line) + 1);
      char end = *r;
      *w = '\0';
      if (end == '\0') break;
      p = r + 1;
    } else {
      f->text = p;
      char *c = strchr(p, ',');
      if (!c) break;
      *c = '\0';
      p = c + 1;
    }
  }
  /* trim spaces around unquoted values ("1, 2") */
  for (size_t i = 0; i < *nf; i++) {
    char *t = (*fields)[i].text;
    while (*t == ' ' || *t == '\t') t++, (*fields)[i].col++;
    size_t l = strlen(t);
    while (l && (t[l - 1] == ' ' || t[l - 1] == '\t')) t[--l] = '\0';
    (*fields)[i].text = t;
  }
  return DS_OK;
}

static int parse_double(const char *s, double *v) {
  if (!*s) return 0;
  char *end;
  errno = 0;
  *v = strtod(s, &end);
  return *end == '\0' && errno != ERANGE;
}

static int parse_int(const char *s, int *v) {
  if (!*s) return 0;
  char *end;
  errno = 0;
  long l = strtol(s, &end, 10);
  if (*end != '\0' || errno == ERANGE || l < -1000000000L || l > 1000000000L) return 0;
  *v = (int)l;
  return 1;
}

typedef struct sidecar {
  doe_design meta;              /* provenance fields only */
  doe_factor *factors;
  size_t k;
  char (*resp)[DOE_NAME_MAX];
  size_t nresp;
  char (*gens)[DOE_GEN_MAX];
  size_t ngen;
  size_t runs;                  /* "runs", 0 when absent */
} sidecar;

static void sidecar_free(sidecar *s) {
  free(s->factors), free(s->resp), free(s->gens);
}

/* Sidecars come from anywhere: limits on every count before it becomes a size_t. */
#define SIDECAR_MAX_COUNT 1000000.0
#define SIDECAR_MAX_GENERATORS 64

/* An optional integer field in [lo, hi]: absent leaves *out at its default. */
static ds_status json_count(const cJSON *root, const char *path, const char *key, double lo, double hi, size_t *out,
                            ds_error *err) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(root, key);
  if (!v || cJSON_IsNull(v)) return DS_OK;
  if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble) || v->valuedouble != floor(v->valuedouble) ||
      v->valuedouble < lo || v->valuedouble > hi) {
    char got[64];
    if (cJSON_IsNumber(v)) snprintf(got, sizeof got, "%g", v->valuedouble);
    else snprintf(got, sizeof got, "%s", cJSON_IsString(v) ? "a string" : "not a number");
    return ds_fail(err, DS_EPARSE, "%s: expected \"%s\": an integer from %.0f to %.0f, got %s", path, key, lo, hi, got);
  }
  *out = (size_t)v->valuedouble;
  return DS_OK;
}

/* "D=ABC" (a fraction's generator) or "b1=AB" (a block generator), for k factors. */
static ds_status check_generator(const char *path, const char *g, size_t k, ds_error *err) {
  ds_error e;
  if (g[0] == 'b' && isdigit((unsigned char)g[1])) {
    const char *p = g + 1;
    while (isdigit((unsigned char)*p)) p++;
    int ok = *p == '=' && p[1] != 0;
    for (const char *q = p + 1; ok && *q; q++) {
      const char *at = strchr(DOE_LETTERS, *q);
      ok = at && *q && (size_t)(at - DOE_LETTERS) < k && !strchr(q + 1, *q);
    }
    if (!ok)
      return ds_fail(err, DS_EPARSE, "%s: block generator '%s' must read like 'b1=AB' with distinct factor letters of "
                     "the %zu factors", path, g, k);
    return DS_OK;
  }
  doe_word w;
  if (doe_parse_generator(g, k, &w, &e)) return ds_fail(err, DS_EPARSE, "%s: %s", path, e.message);
  return DS_OK;
}

static ds_status read_sidecar(const char *path, sidecar *sc, int *missing, ds_error *err) {
  memset(sc, 0, sizeof *sc);
  size_t len;
  char *text = read_file(path, &len, missing, err);
  if (!text) return err ? err->status : DS_EIO;
  const char *end = NULL;
  cJSON *root = cJSON_ParseWithOpts(text, &end, 1);
  if (!root) {
    size_t line, col;
    position(text, end ? (size_t)(end - text) : 0, &line, &col);
    free(text);
    return ds_fail(err, DS_EPARSE, "%s:%zu:%zu: malformed JSON (expected a JSON object describing the design)", path, line, col);
  }
  free(text);
  ds_status st = DS_OK;
  const cJSON *fmt = cJSON_GetObjectItemCaseSensitive(root, "format");
  const cJSON *fs = cJSON_GetObjectItemCaseSensitive(root, "factors");
  const cJSON *v;
  if (!cJSON_IsObject(root) || !cJSON_IsString(fmt) || strcmp(fmt->valuestring, "dynstab-design") != 0) {
    st = ds_fail(err, DS_EPARSE, "%s: expected \"format\": \"dynstab-design\"", path);
    goto done;
  }
  if (!cJSON_IsArray(fs) || cJSON_GetArraySize(fs) < 1 || cJSON_GetArraySize(fs) > DOE_MAX_LETTERS * 8) {
    st = ds_fail(err, DS_EPARSE, "%s: expected \"factors\": an array of 1 to %d factor objects", path, DOE_MAX_LETTERS * 8);
    goto done;
  }
  sc->k = (size_t)cJSON_GetArraySize(fs);
  sc->factors = calloc(sc->k, sizeof *sc->factors);
  if (!sc->factors) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto done;
  }
  size_t j = 0;
  const cJSON *f;
  cJSON_ArrayForEach(f, fs) {
    const cJSON *name = cJSON_GetObjectItemCaseSensitive(f, "name"), *unit = cJSON_GetObjectItemCaseSensitive(f, "unit");
    const cJSON *lo = cJSON_GetObjectItemCaseSensitive(f, "low"), *hi = cJSON_GetObjectItemCaseSensitive(f, "high");
    const cJSON *coding = cJSON_GetObjectItemCaseSensitive(f, "coding");
    if (!cJSON_IsString(name) || !doe_valid_name(name->valuestring)) {
      st = ds_fail(err, DS_EPARSE, "%s: factor %zu: expected \"name\": letters, digits, '_' or '.' (at most %d characters)",
                   path, j + 1, DOE_NAME_MAX - 1);
      goto done;
    }
    for (size_t q = 0; q < j; q++)
      if (strcmp(sc->factors[q].name, name->valuestring) == 0) {
        st = ds_fail(err, DS_EPARSE, "%s: factor '%s' appears twice", path, name->valuestring);
        goto done;
      }
    if (!cJSON_IsNumber(lo) || !cJSON_IsNumber(hi) || !isfinite(lo->valuedouble) || !isfinite(hi->valuedouble) ||
        !(lo->valuedouble < hi->valuedouble)) {
      st = ds_fail(err, DS_EPARSE, "%s: factor '%s': expected finite numbers \"low\" < \"high\"", path, name->valuestring);
      goto done;
    }
    if (coding && (!cJSON_IsString(coding) || strcmp(coding->valuestring, "linear") != 0)) {
      st = ds_fail(err, DS_EPARSE, "%s: factor '%s': unknown coding (expected \"linear\")", path, name->valuestring);
      goto done;
    }
    if (unit && (!cJSON_IsString(unit) || strlen(unit->valuestring) >= DOE_UNIT_MAX)) {
      st = ds_fail(err, DS_EPARSE, "%s: factor '%s': expected \"unit\": a string of at most %d characters", path,
                   name->valuestring, DOE_UNIT_MAX - 1);
      goto done;
    }
    doe_factor *df = &sc->factors[j];
    snprintf(df->name, sizeof df->name, "%s", name->valuestring);
    if (unit) snprintf(df->unit, sizeof df->unit, "%s", unit->valuestring);
    df->low = lo->valuedouble;
    df->high = hi->valuedouble;
    size_t nl = 0;
    char what[4096 + DOE_NAME_MAX + 16];
    snprintf(what, sizeof what, "%s: factor '%s'", path, df->name);
    if ((st = json_count(f, what, "nlevels", 2, DOE_MAX_LEVELS, &nl, err))) goto done;
    df->nlevels = nl > 2 ? nl : 0;
    const cJSON *lv = cJSON_GetObjectItemCaseSensitive(f, "levels");
    if (lv) {
      if (!cJSON_IsArray(lv) || df->nlevels == 0 || (size_t)cJSON_GetArraySize(lv) != df->nlevels) {
        st = ds_fail(err, DS_EPARSE, "%s: expected \"levels\": an array of \"nlevels\" numbers", what);
        goto done;
      }
      size_t q = 0;
      cJSON_ArrayForEach(v, lv) {
        if (!cJSON_IsNumber(v) || !isfinite(v->valuedouble) || (q > 0 && !(v->valuedouble > df->levels[q - 1]))) {
          st = ds_fail(err, DS_EPARSE, "%s: \"levels\" must be finite numbers in increasing order", what);
          goto done;
        }
        df->levels[q++] = v->valuedouble;
      }
      df->levels_given = 1;
    }
    j++;
  }
  const cJSON *type = cJSON_GetObjectItemCaseSensitive(root, "type");
  sc->meta.type = DOE_EXTERNAL;
  if (type && (!cJSON_IsString(type) || !doe_type_from_name(type->valuestring, &sc->meta.type))) {
    st = ds_fail(err, DS_EPARSE, "%s: unknown design type '%s'", path, cJSON_IsString(type) ? type->valuestring : "?");
    goto done;
  }
  const cJSON *alpha = cJSON_GetObjectItemCaseSensitive(root, "alpha");
  sc->meta.alpha = NAN;
  if (alpha && !cJSON_IsNull(alpha)) {
    if (!cJSON_IsNumber(alpha) || !isfinite(alpha->valuedouble) || !(alpha->valuedouble > 0) || alpha->valuedouble > 100) {
      st = ds_fail(err, DS_EPARSE, "%s: expected \"alpha\": null or a positive number of at most 100", path);
      goto done;
    }
    sc->meta.alpha = alpha->valuedouble;
  }
  sc->meta.inscribed = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(root, "inscribed"));
  const cJSON *seed = cJSON_GetObjectItemCaseSensitive(root, "seed");
  if (cJSON_IsNumber(seed)) {
    if (!(seed->valuedouble >= 0) || seed->valuedouble > 9007199254740992.0 || seed->valuedouble != floor(seed->valuedouble)) {
      st = ds_fail(err, DS_EPARSE, "%s: expected \"seed\": an integer from 0 to 2^53 (larger seeds are written as strings), got %g",
                   path, seed->valuedouble);
      goto done;
    }
    sc->meta.seed = (uint64_t)seed->valuedouble;
  } else if (cJSON_IsString(seed)) {
    char *e;
    errno = 0;
    unsigned long long u = strtoull(seed->valuestring, &e, 10);
    if (!isdigit((unsigned char)seed->valuestring[0]) || *e || errno == ERANGE) {
      st = ds_fail(err, DS_EPARSE, "%s: expected \"seed\": a decimal integer below 2^64, got \"%s\"", path, seed->valuestring);
      goto done;
    }
    sc->meta.seed = (uint64_t)u;
  } else if (seed && !cJSON_IsNull(seed)) {
    st = ds_fail(err, DS_EPARSE, "%s: expected \"seed\": a number or a string of digits", path);
    goto done;
  }
  sc->meta.randomized = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(root, "randomized"));
  sc->meta.nblocks = sc->meta.replicates = 1;
  if ((st = json_count(root, path, "center", 0, SIDECAR_MAX_COUNT, &sc->meta.center, err)) ||
      (st = json_count(root, path, "blocks", 1, SIDECAR_MAX_COUNT, &sc->meta.nblocks, err)) ||
      (st = json_count(root, path, "replicates", 1, SIDECAR_MAX_COUNT, &sc->meta.replicates, err)) ||
      (st = json_count(root, path, "runs", 0, 1e9, &sc->runs, err)))
    goto done;
  if ((v = cJSON_GetObjectItemCaseSensitive(root, "model"))) {
    if (!cJSON_IsString(v) || strlen(v->valuestring) >= sizeof sc->meta.model) {
      st = ds_fail(err, DS_EPARSE, "%s: expected \"model\": a string of at most %zu characters", path, sizeof sc->meta.model - 1);
      goto done;
    }
    snprintf(sc->meta.model, sizeof sc->meta.model, "%s", v->valuestring);
  }
  const cJSON *g = cJSON_GetObjectItemCaseSensitive(root, "generators");
  if (g && !cJSON_IsArray(g)) {
    st = ds_fail(err, DS_EPARSE, "%s: expected \"generators\": an array of strings", path);
    goto done;
  }
  if (cJSON_GetArraySize(g) > SIDECAR_MAX_GENERATORS) {
    st = ds_fail(err, DS_EPARSE, "%s: %d generators (at most %d: one per generated factor and block)", path,
                 cJSON_GetArraySize(g), SIDECAR_MAX_GENERATORS);
    goto done;
  }
  if (cJSON_GetArraySize(g) > 0) {
    sc->gens = calloc((size_t)cJSON_GetArraySize(g), sizeof *sc->gens);
    if (!sc->gens) {
      st = ds_fail(err, DS_ENOMEM, "out of memory");
      goto done;
    }
    cJSON_ArrayForEach(v, g) {
      if (!cJSON_IsString(v) || strlen(v->valuestring) >= DOE_GEN_MAX) {
        st = ds_fail(err, DS_EPARSE, "%s: generators[%zu]: expected a string such as \"D=ABC\"", path, sc->ngen + 1);
        goto done;
      }
      if ((st = check_generator(path, v->valuestring, sc->k, err))) goto done;
      for (size_t q = 0; q < sc->ngen; q++)
        if (strcmp(sc->gens[q], v->valuestring) == 0) {
          st = ds_fail(err, DS_EPARSE, "%s: generator '%s' appears twice in \"generators\"", path, v->valuestring);
          goto done;
        }
      snprintf(sc->gens[sc->ngen++], DOE_GEN_MAX, "%s", v->valuestring);
    }
  }
  const cJSON *r = cJSON_GetObjectItemCaseSensitive(root, "responses");
  if (r && !cJSON_IsArray(r)) {
    st = ds_fail(err, DS_EPARSE, "%s: expected \"responses\": an array of column names", path);
    goto done;
  }
  if (cJSON_GetArraySize(r) > 0) {
    sc->resp = calloc((size_t)cJSON_GetArraySize(r), sizeof *sc->resp);
    if (!sc->resp) {
      st = ds_fail(err, DS_ENOMEM, "out of memory");
      goto done;
    }
    cJSON_ArrayForEach(v, r) {
      if (!cJSON_IsString(v) || !doe_valid_name(v->valuestring)) {
        st = ds_fail(err, DS_EPARSE, "%s: responses[%zu]: expected a column name", path, sc->nresp + 1);
        goto done;
      }
      snprintf(sc->resp[sc->nresp++], DOE_NAME_MAX, "%s", v->valuestring);
    }
  }
done:
  cJSON_Delete(root);
  if (st) sidecar_free(sc);
  return st;
}

/* A header name compared as Minitab, JMP and dynstab spell it: no case,
** no '_' or spaces ("RunOrder" = "run_order"). */
static void normalise(const char *s, char *out, size_t size) {
  size_t n = 0;
  for (; *s && n + 1 < size; s++)
    if (*s != '_' && *s != ' ') out[n++] = (char)tolower((unsigned char)*s);
  out[n] = 0;
}

enum { COL_RUN, COL_STD, COL_BLOCK, COL_PT, COL_PATTERN, NCOLS };

/* The bookkeeping column a header name stands for, or -1. */
static int bookkeeping_column(const char *name) {
  char n[DOE_NAME_MAX + 8];
  normalise(name, n, sizeof n);
  if (strcmp(n, "runorder") == 0) return COL_RUN;
  if (strcmp(n, "stdorder") == 0) return COL_STD;
  if (strcmp(n, "block") == 0 || strcmp(n, "blocks") == 0) return COL_BLOCK;
  if (strcmp(n, "pttype") == 0 || strcmp(n, "centerpt") == 0) return COL_PT;
  if (strcmp(n, "pattern") == 0) return COL_PATTERN;
  return -1;
}

/* A run order's value and where it was read, to find repeats by sorting. */
typedef struct order_seen { int value; size_t line, col; } order_seen;

static int cmp_seen(const void *a, const void *b) {
  const order_seen *x = a, *y = b;
  if (x->value != y->value) return x->value < y->value ? -1 : 1;
  return x->line < y->line ? -1 : x->line > y->line;
}

/* JMP's pattern: one character per factor; the point type it stands for. */
static int pattern_point_type(const char *p) {
  int any_axial = 0, all_zero = 1, all_pm = 1, other = 0;
  for (; *p; p++) {
    any_axial |= *p == 'a' || *p == 'A';
    all_zero &= *p == '0';
    all_pm &= *p == '+' || *p == '-';
    other |= !strchr("+-0aA", *p);
  }
  if (other) return DOE_PT_SPACE;
  if (all_zero) return DOE_PT_CENTER;
  if (any_axial) return DOE_PT_AXIAL;
  if (all_pm) return DOE_PT_CORNER;
  return DOE_PT_EDGE;
}

ds_status doe_file_load(const char *path, const char *const *responses, size_t nresponses,
                        doe_design **out, int *had_sidecar, ds_error *err) {
  *out = NULL;
  size_t len;
  char *text = read_file(path, &len, NULL, err);
  if (!text) return err ? err->status : DS_EIO;
  char side[4096];
  snprintf(side, sizeof side, "%s.json", path);
  sidecar sc;
  int missing = 0, have_sc;
  ds_status st = read_sidecar(side, &sc, &missing, err);
  if (st && !missing) {
    free(text);
    return st;
  }
  have_sc = st == DS_OK;
  if (had_sidecar) *had_sidecar = have_sc;
  ds_error_clear(err);
  st = DS_OK;

  /* split into lines (LF, CRLF or CR alone); keep each line's number */
  size_t nlines = 0, cap = 0;
  char **lines = NULL;
  size_t *linenos = NULL;
  char *p = text;
  size_t lineno = 0;
  if ((unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB && (unsigned char)p[2] == 0xBF)
    p += 3;   /* UTF-8 byte-order mark from spreadsheet exports */
  while (*p) {
    char *nl = strpbrk(p, "\r\n");
    char *next = NULL;
    if (nl) {
      next = nl + (nl[0] == '\r' && nl[1] == '\n' ? 2 : 1);
      *nl = '\0';
    }
    lineno++;
    size_t l = strlen(p);
    if (l > 0) {
      if (nlines == cap) {
        cap = cap ? 2 * cap : 64;
        char **t = realloc(lines, cap * sizeof *t);
        size_t *u = realloc(linenos, cap * sizeof *u);
        if (t) lines = t;
        if (u) linenos = u;
        if (!t || !u) {
          st = ds_fail(err, DS_ENOMEM, "out of memory reading %s", path);
          goto fail;
        }
      }
      lines[nlines] = p;
      linenos[nlines++] = lineno;
    }
    if (!nl) break;
    p = next;
  }
  if (nlines == 0) {
    st = ds_fail(err, DS_EPARSE, "%s:1:1: empty file (expected a header line run_order,std_order,block,pt_type,<factors>...)", path);
    goto fail;
  }
  csv_field *fields = NULL;
  size_t nf = 0, fcap = 0;
  char *header_copy = strdup(lines[0]);   /* the header as written, for messages */
  if (!header_copy) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto fail;
  }
  st = split_line(path, linenos[0], lines[0], &fields, &nf, &fcap, err);
  if (st) goto fail_fields;
  /* header: the bookkeeping columns wherever they are (dynstab writes them
  ** first, Minitab first in its own order, JMP has only Pattern); the other
  ** columns are factors and responses */
  size_t ncol = nf;
  int where[NCOLS];
  for (int i = 0; i < NCOLS; i++) where[i] = -1;
  for (size_t c = 0; c < ncol; c++) {
    int b = bookkeeping_column(fields[c].text);
    if (b < 0) continue;
    if (where[b] >= 0) {
      st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: column '%s' repeats column %d ('%s')", path, linenos[0], fields[c].col,
                   fields[c].text, where[b] + 1, fields[where[b]].text);
      goto fail_fields;
    }
    where[b] = (int)c;
  }
  int jmp = where[COL_PATTERN] >= 0;
  const char *need = NULL;
  if (!jmp) {
    static const char *const names[4] = { "run_order", "std_order", "block", "pt_type" };
    for (int i = 0; i < 4 && !need; i++)
      if (where[i] < 0) need = names[i];
  } else if (where[COL_RUN] >= 0 || where[COL_STD] >= 0 || where[COL_PT] >= 0) {
    st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: a JMP table (with Pattern) has no order or point-type columns", path,
                 linenos[0], fields[where[COL_RUN] >= 0 ? where[COL_RUN] : where[COL_STD] >= 0 ? where[COL_STD] : where[COL_PT]].col);
    goto fail_fields;
  }
  if (need) {
    st = ds_fail(err, DS_EPARSE, "%s:%zu:1: expected column '%s' (a design file has run_order,std_order,block,pt_type,<factors>; "
                 "Minitab's StdOrder,RunOrder,PtType or CenterPt,Blocks,<factors>; JMP's Pattern,<factors>), got '%.200s'",
                 path, linenos[0], need, header_copy);
    goto fail_fields;
  }
  size_t nbook = 0;
  for (int i = 0; i < NCOLS; i++) nbook += where[i] >= 0;
  if (ncol <= nbook) {
    st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: expected at least one factor column after the bookkeeping columns", path,
                 linenos[0], fields[nf - 1].col + strlen(fields[nf - 1].text));
    goto fail_fields;
  }
  char (*names)[DOE_NAME_MAX] = calloc(ncol, sizeof *names);
  int *role = calloc(ncol, sizeof *role);   /* 0 bookkeeping, 1 factor, 2 response */
  int *index = calloc(ncol, sizeof *index);
  order_seen *seen = NULL;
  if (!names || !role || !index) {
    free(names), free(role), free(index);
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto fail_fields;
  }
  size_t k = 0, nr = 0;
  for (size_t c = 0; c < ncol; c++) {
    if (bookkeeping_column(fields[c].text) >= 0) continue;
    if (!doe_valid_name(fields[c].text)) {
      st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: expected a column name of letters, digits, '_' or '.' (not starting with a digit, at most %d characters), got '%s'",
                   path, linenos[0], fields[c].col, DOE_NAME_MAX - 1, fields[c].text);
      goto fail_cols;
    }
    snprintf(names[c], DOE_NAME_MAX, "%s", fields[c].text);
    for (size_t q = 0; q < c; q++)
      if (role[q] && strcmp(names[q], names[c]) == 0) {
        st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: column '%s' appears twice", path, linenos[0], fields[c].col, names[c]);
        goto fail_cols;
      }
    int is_resp = 0;
    if (have_sc) {
      int is_factor = 0;
      for (size_t j = 0; j < sc.k; j++) is_factor |= strcmp(sc.factors[j].name, names[c]) == 0;
      is_resp = !is_factor;
    } else
      for (size_t j = 0; j < nresponses; j++) is_resp |= strcmp(responses[j], names[c]) == 0;
    role[c] = is_resp ? 2 : 1;
    index[c] = is_resp ? (int)nr++ : (int)k++;
  }
  if (have_sc) {
    for (size_t j = 0; j < sc.k; j++) {
      int found = 0;
      for (size_t c = 0; c < ncol; c++) found |= role[c] == 1 && strcmp(names[c], sc.factors[j].name) == 0;
      if (!found) {
        st = ds_fail(err, DS_EPARSE, "%s:%zu: the sidecar %s names factor '%s', which has no column in the header", path,
                     linenos[0], side, sc.factors[j].name);
        goto fail_cols;
      }
    }
    if (sc.runs && sc.runs != nlines - 1) {
      st = ds_fail(err, DS_EPARSE, "%s: the sidecar says \"runs\": %zu, the table %s has %zu rows", side, sc.runs, path,
                   nlines - 1);
      goto fail_cols;
    }
  } else if (k == 0) {
    st = ds_fail(err, DS_EPARSE, "%s:%zu: every column after the bookkeeping columns is a response: no factors", path, linenos[0]);
    goto fail_cols;
  }
  size_t n = nlines - 1;
  doe_factor *factors = calloc(k, sizeof *factors);
  doe_design *d = NULL;
  double *resp = NULL;
  if (!factors) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto fail_cols;
  }
  for (size_t c = 0; c < ncol; c++)
    if (role[c] == 1) {
      doe_factor *f = &factors[index[c]];
      if (have_sc) {
        for (size_t j = 0; j < sc.k; j++)
          if (strcmp(sc.factors[j].name, names[c]) == 0) *f = sc.factors[j];
      } else {
        snprintf(f->name, sizeof f->name, "%s", names[c]);
        f->low = HUGE_VAL, f->high = -HUGE_VAL;
      }
    }
  d = doe_alloc(k, n, factors);
  resp = calloc((n ? n : 1) * (nr ? nr : 1), sizeof *resp);
  seen = malloc((n ? n : 1) * sizeof *seen);
  if (!d || !resp || !seen) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto fail_design;
  }
  for (size_t r = 0; r < n; r++) {
    size_t ln = linenos[r + 1];
    st = split_line(path, ln, lines[r + 1], &fields, &nf, &fcap, err);
    if (st) goto fail_design;
    if (nf != ncol) {
      /* split_line cut the line at its commas: a short line ends where its
      ** last field ends; a long one is wrong from its first extra field */
      size_t col = nf > ncol ? fields[ncol].col : fields[nf - 1].col + strlen(fields[nf - 1].text);
      st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: expected %zu fields as in the header, found %zu", path, ln, col, ncol, nf);
      goto fail_design;
    }
    /* bookkeeping: positive orders and blocks, known point types */
    int *targets[4] = { &d->run_order[r], &d->std_order[r], &d->block[r], &d->pt_type[r] };
    static const char *const what[4] = { "run_order", "std_order", "block", "pt_type" };
    for (int b = 0; b < 4; b++) {
      if (where[b] < 0) {
        *targets[b] = b == COL_BLOCK ? 1 : (int)(r + 1);   /* JMP: rows are the run (and standard) order */
        continue;
      }
      const csv_field *fb = &fields[where[b]];
      if (!parse_int(fb->text, targets[b])) {
        st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: expected an integer in column '%s', got '%s'", path, ln, fb->col,
                     what[b], fb->text);
        goto fail_design;
      }
      int v = *targets[b];
      if (b == COL_PT ? (v < -1 || v > 3) : v < 1) {
        st = b == COL_PT
               ? ds_fail(err, DS_EPARSE, "%s:%zu:%zu: pt_type %d: expected -1 (axial), 0 (centre), 1 (corner), 2 (edge) "
                         "or 3 (space-filling)", path, ln, fb->col, v)
               : ds_fail(err, DS_EPARSE, "%s:%zu:%zu: %s %d: expected a positive integer", path, ln, fb->col, what[b], v);
        goto fail_design;
      }
      if (b == COL_BLOCK && (size_t)v > n) {
        st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: block %d: a %zu-run design has at most %zu blocks", path, ln, fb->col, v, n, n);
        goto fail_design;
      }
      if (b == COL_RUN) seen[r] = (order_seen){ v, ln, fb->col };
    }
    if (where[COL_RUN] < 0) seen[r] = (order_seen){ (int)(r + 1), ln, 1 };
    if (jmp) {
      const csv_field *fp = &fields[where[COL_PATTERN]];
      if (strlen(fp->text) != k) {
        st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: pattern '%s' has %zu characters for %zu factor%s (list the response "
                     "columns with responses = {...})", path, ln, fp->col, fp->text, strlen(fp->text), k, k == 1 ? "" : "s");
        goto fail_design;
      }
      d->pt_type[r] = pattern_point_type(fp->text);
    }
    for (size_t c = 0; c < ncol; c++) {
      if (!role[c]) continue;
      double v;
      if (role[c] == 2 && fields[c].text[0] == '\0') v = NAN;   /* not measured yet */
      else if (!parse_double(fields[c].text, &v) || (role[c] == 1 && !isfinite(v))) {
        st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: expected a %s in column '%s', got '%s'", path, ln, fields[c].col,
                     role[c] == 1 ? "finite number (factor value)" : "number or an empty cell (response)", names[c],
                     fields[c].text);
        goto fail_design;
      }
      if (role[c] == 1) {
        d->x[r * k + (size_t)index[c]] = v;
        if (!have_sc) {
          doe_factor *f = &d->factors[index[c]];
          if (v < f->low) f->low = v;
          if (v > f->high) f->high = v;
        }
      } else
        resp[(size_t)index[c] * n + r] = v;
    }
  }
  /* run orders are unique: sorted, a repeat sits next to its first use */
  qsort(seen, n, sizeof *seen, cmp_seen);
  for (size_t r = 1; r < n; r++)
    if (seen[r].value == seen[r - 1].value) {
      st = ds_fail(err, DS_EPARSE, "%s:%zu:%zu: run_order %d repeats line %zu (every run has its own place in the run order)",
                   path, seen[r].line, seen[r].col, seen[r].value, seen[r - 1].line);
      goto fail_design;
    }
  for (size_t j = 0; j < k; j++)
    if (!(d->factors[j].low < d->factors[j].high)) {
      st = ds_fail(err, DS_EPARSE, "%s: factor column '%s' %s; give a sidecar %s with its low and high", path, d->factors[j].name,
                   n ? "is constant, so it cannot be coded" : "has no values", side);
      goto fail_design;
    }
  for (size_t r = 0; r < n; r++)
    for (size_t j = 0; j < k; j++) d->coded[r * k + j] = doe_to_coded(&d->factors[j], d->x[r * k + j]);
  if (have_sc) {
    if (sc.meta.center > n || sc.meta.nblocks > n || sc.meta.replicates > n) {
      st = ds_fail(err, DS_EPARSE, "%s: \"center\" %zu, \"blocks\" %zu and \"replicates\" %zu cannot exceed the %zu runs of %s",
                   side, sc.meta.center, sc.meta.nblocks, sc.meta.replicates, n, path);
      goto fail_design;
    }
    d->type = sc.meta.type;
    d->alpha = sc.meta.alpha;
    d->inscribed = sc.meta.inscribed;
    d->seed = sc.meta.seed;
    d->randomized = sc.meta.randomized;
    d->center = sc.meta.center;
    d->nblocks = sc.meta.nblocks;
    d->replicates = sc.meta.replicates;
    memcpy(d->model, sc.meta.model, sizeof d->model);
    const char *g[SIDECAR_MAX_GENERATORS];
    for (size_t i = 0; i < sc.ngen; i++) g[i] = sc.gens[i];
    st = doe_set_generators(d, g, sc.ngen, err);
    if (st) goto fail_design;
  } else {
    d->type = DOE_EXTERNAL;
    int maxb = 1;
    for (size_t r = 0; r < n; r++)
      if (d->block[r] > maxb) maxb = d->block[r];
    d->nblocks = (size_t)maxb;
  }
  /* responses in file order */
  for (size_t c = 0; c < ncol; c++)
    if (role[c] == 2) {
      st = doe_add_response(d, names[c], resp + (size_t)index[c] * n, err);
      if (st) {
        ds_error_prefix(err, "%s:%zu:%zu: ", path, linenos[0], fields[0].col);
        goto fail_design;
      }
    }
  free(seen), free(resp), free(factors), free(names), free(role), free(index), free(fields), free(header_copy);
  free(lines), free(linenos), free(text);
  if (have_sc) sidecar_free(&sc);
  *out = d;
  return DS_OK;
fail_design:
  free(seen);
  free(resp);
  doe_free(d);
  free(factors);
fail_cols:
  free(names), free(role), free(index);
fail_fields:
  free(fields);
  free(header_copy);
fail:
  free(lines), free(linenos), free(text);
  if (have_sc) sidecar_free(&sc);
  return st;
}
