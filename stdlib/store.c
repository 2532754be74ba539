/*
** store.c — the SQLite results store of a campaign (store.h). Schema
** version 1 (see docs/campaigns.md):
**
**   meta(key, value)        spec, spec_hash, seed, runs, kind, estimators,
**                           inputs, format, created, dynstab_version, git
**   sessions(id, started, dynstab_version, git, threads, ranks)
**   runs(run, status, session, seconds)
**   inputs(run, field, value)
**   estimates(run, estimator, status, code, reason, nparams, nsamples,
**             fit_error, r2, converged, iterations)
**   params(run, estimator, ord, name, regressor, value, std_error,
**          std_error_colored, crb, truth)
**
** Runs are 0-based in the file (SQL users join on run), 1-based in Lua.
** SQLite stores NaN as NULL; reading maps NULL back to NaN.
**
** Nothing read is trusted: a store is opened with SQLite's quick_check, its
** schema is compared with the one above, every value is checked for its
** type and range as it is read (the message names table, row and column),
** every finished run must have all its estimates and parameters, and every
** sqlite3_step's final code is checked — a damaged file is an error, never
** "0 runs". A store is validated before anything is written to it, so a
** refused file is left as it was. One process at a time writes a store
** (an flock on the file; readers are not blocked).
*/
#include "store.h"

#include <assert.h>
#include <cJSON.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <sqlite3.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
#include <time.h>
#include <unistd.h>

#include "campaign_internal.h"
#include "ds_limits.h"
#include "dynstab_config.h"

struct dsl_store {
  sqlite3 *db;
  char path[1024];
  int lock_fd;                  /* flock'ed by a writer, else -1 */
  int empty;                    /* a new store: no table yet */
  /* what dsl_store_start writes, kept from dsl_store_open */
  char *spec_json, *est_json, *in_json, *stored_runs;
  char hex[17];
  size_t runs;
  uint64_t seed;
  int threads, ranks;
  sqlite3_int64 session;
  sqlite3_stmt *put_run, *put_input, *put_est, *put_param;
};

static const char *schema =
  "CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);"
  "CREATE TABLE IF NOT EXISTS sessions(id INTEGER PRIMARY KEY, started TEXT, dynstab_version TEXT,"
  " git TEXT, threads INTEGER, ranks INTEGER);"
  "CREATE TABLE IF NOT EXISTS runs(run INTEGER PRIMARY KEY, status TEXT NOT NULL, session INTEGER, seconds REAL);"
  "CREATE TABLE IF NOT EXISTS inputs(run INTEGER, field TEXT, value REAL, PRIMARY KEY(run, field));"
  "CREATE TABLE IF NOT EXISTS estimates(run INTEGER, estimator TEXT, status TEXT, code INTEGER, reason TEXT,"
  " nparams INTEGER, nsamples INTEGER, fit_error REAL, r2 REAL, converged INTEGER, iterations INTEGER,"
  " PRIMARY KEY(run, estimator));"
  "CREATE TABLE IF NOT EXISTS params(run INTEGER, estimator TEXT, ord INTEGER, name TEXT, regressor TEXT,"
  " value REAL, std_error REAL, std_error_colored REAL, crb REAL, truth REAL,"
  " PRIMARY KEY(run, estimator, ord));";

/* The tables and columns of schema version 1, for validation. */
static const struct {
  const char *table;
  const char *columns[12];
} schema_columns[] = {
  { "meta", { "key", "value", NULL } },
  { "sessions", { "id", "started", "dynstab_version", "git", "threads", "ranks", NULL } },
  { "runs", { "run", "status", "session", "seconds", NULL } },
  { "inputs", { "run", "field", "value", NULL } },
  { "estimates", { "run", "estimator", "status", "code", "reason", "nparams", "nsamples", "fit_error", "r2",
                   "converged", "iterations", NULL } },
  { "params", { "run", "estimator", "ord", "name", "regressor", "value", "std_error", "std_error_colored", "crb",
                "truth", NULL } },
};
#define NTABLES (sizeof schema_columns / sizeof schema_columns[0])

/* What an SQLite failure means for the user, by its primary code. */
static const char *db_advice(int code) {
  switch (code & 0xff) {
    case SQLITE_FULL:
      return " (the disk is full or a file-size limit was reached: runs committed before this are kept; free "
             "space and run the same campaign again to resume)";
    case SQLITE_IOERR:
      return " (a write or read failed: if the disk is full or a file-size limit was reached, runs committed "
             "before this are kept; fix that and run the same campaign again to resume)";
    case SQLITE_CORRUPT:
      return " (the store file is damaged: restore it from a copy, or move it aside to start over)";
    case SQLITE_NOTADB: return " (the file is not an SQLite database, so not a dynstab store)";
    case SQLITE_READONLY: return " (the store is read-only: check the file's permissions)";
    case SQLITE_BUSY:
    case SQLITE_LOCKED: return " (another process holds the store locked)";
    case SQLITE_CANTOPEN: return " (check that the folder exists and is writable)";
    default: return "";
  }
}

static ds_status db_fail(dsl_store *s, ds_error *err, const char *what) {
  int code = sqlite3_extended_errcode(s->db);
  ds_status st = (code & 0xff) == SQLITE_CORRUPT || (code & 0xff) == SQLITE_NOTADB ? DS_EPARSE : DS_EIO;
  return ds_fail(err, st, "store '%s': %s: %s%s", s->path, what, sqlite3_errmsg(s->db), db_advice(code));
}

static ds_status exec(dsl_store *s, const char *sql, ds_error *err) {
  char *msg = NULL;
  if (sqlite3_exec(s->db, sql, NULL, NULL, &msg) != SQLITE_OK) {
    int code = sqlite3_extended_errcode(s->db);
    ds_status st = (code & 0xff) == SQLITE_CORRUPT || (code & 0xff) == SQLITE_NOTADB ? DS_EPARSE : DS_EIO;
    ds_fail(err, st, "store '%s': %s%s", s->path, msg ? msg : sqlite3_errmsg(s->db), db_advice(code));
    sqlite3_free(msg);
    return st;
  }
  return DS_OK;
}

/* ---------------------------------------------------------- typed reads */

/* A row being read: names it in messages ("table 'inputs', row 17 (run 4)"). */
typedef struct row_ref {
  dsl_store *s;
  const char *table;
  sqlite3_int64 rowid;
  ds_error *err;
} row_ref;

static ds_status bad_value(const row_ref *w, sqlite3_stmt *q, int i, const char *col, const char *expected) {
  const char *kinds[] = { "?", "integer", "real", "text", "blob", "NULL" };
  int type = sqlite3_column_type(q, i);
  const unsigned char *text = type == SQLITE_TEXT ? sqlite3_column_text(q, i) : NULL;
  char shown[96];
  if (text)
    snprintf(shown, sizeof shown, "text '%.60s'", (const char *)text);
  else if (type == SQLITE_INTEGER)
    snprintf(shown, sizeof shown, "%lld", (long long)sqlite3_column_int64(q, i));
  else if (type == SQLITE_FLOAT)
    snprintf(shown, sizeof shown, "%.17g", sqlite3_column_double(q, i));
  else
    snprintf(shown, sizeof shown, "%s", kinds[type >= 1 && type <= 5 ? type : 0]);
  return ds_fail(w->err, DS_EPARSE,
                 "store '%s' is damaged: table '%s', row %lld, column '%s' holds %s where %s is expected. "
                 "Restore the store from a copy, or move it aside to start over",
                 w->s->path, w->table, (long long)w->rowid, col, shown, expected);
}

/* A number column: REAL or INTEGER, NULL (NaN). */
static ds_status get_real(const row_ref *w, sqlite3_stmt *q, int i, const char *col, double *out) {
  int type = sqlite3_column_type(q, i);
  if (type == SQLITE_NULL) return (*out = NAN), DS_OK;
  if (type != SQLITE_FLOAT && type != SQLITE_INTEGER) return bad_value(w, q, i, col, "a number");
  *out = sqlite3_column_double(q, i);
  if (isinf(*out)) return bad_value(w, q, i, col, "a finite number");
  return DS_OK;
}

/* An integer column within [lo, hi]. */
static ds_status get_int(const row_ref *w, sqlite3_stmt *q, int i, const char *col, sqlite3_int64 lo,
                         sqlite3_int64 hi, sqlite3_int64 *out) {
  char expected[96];
  snprintf(expected, sizeof expected, "a whole number from %lld to %lld", (long long)lo, (long long)hi);
  if (sqlite3_column_type(q, i) != SQLITE_INTEGER) return bad_value(w, q, i, col, expected);
  *out = sqlite3_column_int64(q, i);
  if (*out < lo || *out > hi) return bad_value(w, q, i, col, expected);
  return DS_OK;
}

/* A text column (NULL allowed when may_be_null). *out points into q. */
static ds_status get_text(const row_ref *w, sqlite3_stmt *q, int i, const char *col, int may_be_null,
                          const char **out) {
  int type = sqlite3_column_type(q, i);
  *out = NULL;
  if (type == SQLITE_NULL && may_be_null) return DS_OK;
  if (type != SQLITE_TEXT) return bad_value(w, q, i, col, "text");
  *out = (const char *)sqlite3_column_text(q, i);
  if (!*out) return ds_fail(w->err, DS_ENOMEM, "out of memory reading store '%s'", w->s->path);
  return DS_OK;
}

/* After a `while (step == SQLITE_ROW)` loop: anything but SQLITE_DONE is an
** error (SQLITE_CORRUPT ends the loop as surely as the end of the data). */
static ds_status step_done(dsl_store *s, int rc, const char *what, ds_error *err) {
  return rc == SQLITE_DONE ? DS_OK : db_fail(s, err, what);
}

/* ------------------------------------------------------------------ meta */

/* meta value (malloc'ed) in *out, or NULL when the key is absent. */
static ds_status meta_get(dsl_store *s, const char *key, char **out, ds_error *err) {
  sqlite3_stmt *st = NULL;
  *out = NULL;
  if (sqlite3_prepare_v2(s->db, "SELECT rowid, value FROM meta WHERE key = ?", -1, &st, NULL) != SQLITE_OK)
    return db_fail(s, err, "reading metadata");
  ds_status r = DS_OK;
  if (sqlite3_bind_text(st, 1, key, -1, SQLITE_STATIC) != SQLITE_OK) {
    r = db_fail(s, err, "reading metadata");
    goto done;
  }
  int rc = sqlite3_step(st);
  if (rc == SQLITE_ROW) {
    row_ref w = { s, "meta", sqlite3_column_int64(st, 0), err };
    const char *v = NULL;
    if ((r = get_text(&w, st, 1, "value", 0, &v))) goto done;
    if (!(*out = strdup(v))) r = ds_fail(err, DS_ENOMEM, "out of memory reading store '%s'", s->path);
    rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) rc = SQLITE_DONE;   /* key is the primary key: one row */
  }
  if (!r && rc != SQLITE_DONE) r = db_fail(s, err, "reading metadata");
done:
  sqlite3_finalize(st);
  if (r) {
    free(*out);
    *out = NULL;
  }
  return r;
}

static ds_status meta_put(dsl_store *s, const char *key, const char *value, ds_error *err) {
  sqlite3_stmt *st = NULL;
  if (sqlite3_prepare_v2(s->db, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)", -1, &st, NULL) != SQLITE_OK)
    return db_fail(s, err, "writing metadata");
  int rc = sqlite3_bind_text(st, 1, key, -1, SQLITE_STATIC);
  if (rc == SQLITE_OK) rc = sqlite3_bind_text(st, 2, value, -1, SQLITE_STATIC);
  if (rc == SQLITE_OK) rc = sqlite3_step(st);
  ds_status r = rc == SQLITE_DONE ? DS_OK : db_fail(s, err, "writing metadata");
  sqlite3_finalize(st);
  return r;
}

/* meta.runs (or another count): a whole number in [1, max_runs]. */
static ds_status parse_count(dsl_store *s, const char *key, const char *text, size_t *out, ds_error *err) {
  char *end = NULL;
  errno = 0;
  double v = text ? strtod(text, &end) : NAN;
  if (!text || end == text || *end || errno || !(v >= 1) || v != floor(v))
    return ds_fail(err, DS_EPARSE,
                   "store '%s' is damaged: table 'meta', key '%s' holds '%.60s' where a whole number >= 1 is "
                   "expected",
                   s->path, key, text ? text : "(nothing)");
  ds_status st = ds_check_run_budget(v, (double)sizeof(dsl_run_estimate), "the store's meta.runs", err);
  if (st) return ds_error_prefix(err, "store '%s': ", s->path);
  *out = (size_t)v;
  return DS_OK;
}

static void now_utc(char *buf, size_t size) {
  time_t t = time(NULL);
  struct tm tm;
  gmtime_r(&t, &tm);
  strftime(buf, size, "%Y-%m-%dT%H:%M:%SZ", &tm);
}

/* ------------------------------------------------------- open, validate */

static ds_status open_db(const char *path, int writable, dsl_store **out, ds_error *err) {
  *out = NULL;
  dsl_store *s = calloc(1, sizeof *s);
  if (!s) return ds_fail(err, DS_ENOMEM, "out of memory opening store '%s'", path);
  s->lock_fd = -1;
  if (snprintf(s->path, sizeof s->path, "%s", path) >= (int)sizeof s->path) {
    free(s);
    return ds_fail(err, DS_EINVAL, "store path is longer than %zu bytes", sizeof s->path - 1);
  }
  /* A reader opens read-write too, without creating, and writes nothing:
  ** the last connection to close a WAL database then removes the -wal and
  ** -shm files it made, where a read-only one would leave them behind. A
  ** file the user may not write is opened read-only. */
  int flags = SQLITE_OPEN_READWRITE | (writable ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_FULLMUTEX;
  int rc = sqlite3_open_v2(path, &s->db, flags, NULL);
  if (rc != SQLITE_OK && !writable && access(path, W_OK) != 0) {
    sqlite3_close(s->db);
    s->db = NULL;
    rc = sqlite3_open_v2(path, &s->db, SQLITE_OPEN_READONLY | SQLITE_OPEN_FULLMUTEX, NULL);
  }
  if (rc != SQLITE_OK) {
    ds_fail(err, DS_EIO, "cannot open store '%s': %s%s", path, s->db ? sqlite3_errmsg(s->db) : "out of memory",
            s->db ? db_advice(sqlite3_extended_errcode(s->db)) : "");
    dsl_store_close(s);
    return DS_EIO;
  }
  if (sqlite3_busy_timeout(s->db, 10000) != SQLITE_OK) {
    ds_status st = db_fail(s, err, "setting the busy timeout");
    dsl_store_close(s);
    return st;
  }
  *out = s;
  return DS_OK;
}

/* One writer per store: an flock on a second descriptor of the file (SQLite
** itself uses fcntl locks, which do not interact with flock on Linux). The
** lock goes with the process, so a kill -9 leaves no stale lock. */
static ds_status lock_writer(dsl_store *s, ds_error *err) {
  s->lock_fd = open(s->path, O_RDONLY | O_CLOEXEC);
  if (s->lock_fd < 0) return ds_fail(err, DS_EIO, "store '%s': cannot open it to lock it: %s", s->path, strerror(errno));
  if (flock(s->lock_fd, LOCK_EX | LOCK_NB) != 0) {
    int e = errno;
    close(s->lock_fd);
    s->lock_fd = -1;
    if (e == EWOULDBLOCK)
      return ds_fail(err, DS_EIO,
                     "store '%s' is in use by another dynstab process: two campaigns on one store would compute "
                     "the same runs. Wait for the other to finish (it keeps its runs in the store), or give this "
                     "one another store file",
                     s->path);
    return ds_fail(err, DS_EIO, "store '%s': cannot lock it: %s", s->path, strerror(e));
  }
  return DS_OK;
}

/* PRAGMA quick_check: "ok", or the first problem it finds. */
static ds_status check_integrity(dsl_store *s, ds_error *err) {
  sqlite3_stmt *q = NULL;
  if (sqlite3_prepare_v2(s->db, "PRAGMA quick_check(1)", -1, &q, NULL) != SQLITE_OK)
    return db_fail(s, err, "checking the file");
  char first[300] = "";
  int rc;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW)
    if (!first[0]) snprintf(first, sizeof first, "%s", sqlite3_column_text(q, 0) ? (const char *)sqlite3_column_text(q, 0) : "?");
  ds_status st = DS_OK;
  if (rc != SQLITE_DONE)
    st = db_fail(s, err, "checking the file");
  else if (strcmp(first, "ok") != 0)
    st = ds_fail(err, DS_EPARSE,
                 "store '%s' is damaged: SQLite's integrity check says \"%s\". Its runs cannot be trusted: "
                 "restore it from a copy, or move it aside to start over",
                 s->path, first);
  sqlite3_finalize(q);
  return st;
}

/* Compares the file's tables with schema version 1. *empty is set for a
** database with no table at all (a new store). A database with tables but
** no dynstab metadata is someone else's: refused, for reading and writing. */
static ds_status check_schema(dsl_store *s, int *empty, ds_error *err) {
  sqlite3_stmt *q = NULL;
  ds_status st = DS_OK;
  char others[400] = "";
  int have[NTABLES] = { 0 }, ntables = 0, rc;
  *empty = 0;
  if (sqlite3_prepare_v2(s->db, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name", -1, &q, NULL) !=
      SQLITE_OK)
    return db_fail(s, err, "reading the list of tables");
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    const char *name = (const char *)sqlite3_column_text(q, 0);
    if (!name) continue;
    ntables++;
    int known = 0;
    for (size_t t = 0; t < NTABLES; t++)
      if (strcmp(name, schema_columns[t].table) == 0) have[t] = known = 1;
    size_t used = strlen(others), len = strlen(name);
    if (!known && strncmp(name, "sqlite_", 7) != 0 && used + len + 5 < sizeof others) {
      if (used) memcpy(others + used, ", ", 2), used += 2;
      others[used] = '\'';
      memcpy(others + used + 1, name, len);
      memcpy(others + used + 1 + len, "'", 2);
    }
  }
  if ((st = step_done(s, rc, "reading the list of tables", err))) goto cleanup;
  if (ntables == 0) {
    *empty = 1;
    goto cleanup;
  }
  if (!have[0]) {
    st = ds_fail(err, DS_EPARSE,
                 "'%s' is not a dynstab campaign store: it is an SQLite database with tables %s and no 'meta' "
                 "table. Refusing to read or write it: give the campaign another store file",
                 s->path, others[0] ? others : "(none of a store's)");
    goto cleanup;
  }
  for (size_t t = 0; t < NTABLES; t++) {
    if (!have[t]) {
      st = ds_fail(err, DS_EPARSE,
                   "store '%s' is damaged: it has no table '%s' (a dynstab store, format 1, has meta, sessions, "
                   "runs, inputs, estimates and params)",
                   s->path, schema_columns[t].table);
      goto cleanup;
    }
    sqlite3_finalize(q);
    q = NULL;
    char sql[80];
    snprintf(sql, sizeof sql, "PRAGMA table_info(%s)", schema_columns[t].table);
    if (sqlite3_prepare_v2(s->db, sql, -1, &q, NULL) != SQLITE_OK) {
      st = db_fail(s, err, "reading a table's columns");
      goto cleanup;
    }
    unsigned seen = 0;
    while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
      const char *col = (const char *)sqlite3_column_text(q, 1);
      for (int c = 0; col && schema_columns[t].columns[c]; c++)
        if (strcmp(col, schema_columns[t].columns[c]) == 0) seen |= 1u << c;
    }
    if ((st = step_done(s, rc, "reading a table's columns", err))) goto cleanup;
    for (int c = 0; schema_columns[t].columns[c]; c++)
      if (!(seen & (1u << c))) {
        st = ds_fail(err, DS_EPARSE, "store '%s' is damaged: table '%s' has no column '%s'", s->path,
                     schema_columns[t].table, schema_columns[t].columns[c]);
        goto cleanup;
      }
  }
cleanup:
  sqlite3_finalize(q);
  return st;
}

/* The checks every open makes, before anything is written: the file is
** sound, and it is a dynstab store of format 1 (or an empty database). */
static ds_status validate(dsl_store *s, int *empty, ds_error *err) {
  ds_status st = check_integrity(s, err);
  if (!st) st = check_schema(s, empty, err);
  if (st || *empty) return st;
  char *format = NULL;
  if ((st = meta_get(s, "format", &format, err))) return st;
  if (!format || strcmp(format, "1") != 0)
    st = ds_fail(err, DS_EPARSE,
                 "store '%s': table 'meta', key 'format' holds '%.40s'; this dynstab reads store format 1%s", s->path,
                 format ? format : "(nothing)", format ? " (written by another version?)" : " (the store is damaged)");
  free(format);
  return st;
}

/* Names the first top-level key of two canonical specs that differs. */
static void describe_difference(const char *stored, const char *mine, char *buf, size_t size) {
  cJSON *a = cJSON_Parse(stored), *b = cJSON_Parse(mine);
  buf[0] = '\0';
  if (a && b) {
    for (cJSON *it = b->child; it; it = it->next) {
      cJSON *other = cJSON_GetObjectItemCaseSensitive(a, it->string);
      if (other && cJSON_Compare(it, other, 1)) continue;
      char *sa = other ? cJSON_PrintUnformatted(other) : NULL, *sb = cJSON_PrintUnformatted(it);
      snprintf(buf, size, "'%s' differs: store has %.300s, this campaign has %.300s", it->string,
               sa ? sa : "nothing", sb ? sb : "?");
      free(sa);
      free(sb);
      break;
    }
  }
  if (!buf[0]) snprintf(buf, size, "the specs differ");
  cJSON_Delete(a);
  cJSON_Delete(b);
}

static ds_status prepare_writers(dsl_store *s, ds_error *err) {
  if (sqlite3_prepare_v2(s->db, "INSERT OR REPLACE INTO runs(run, status, session, seconds) VALUES(?, ?, ?, ?)", -1,
                         &s->put_run, NULL) != SQLITE_OK ||
      sqlite3_prepare_v2(s->db, "INSERT OR REPLACE INTO inputs(run, field, value) VALUES(?, ?, ?)", -1,
                         &s->put_input, NULL) != SQLITE_OK ||
      sqlite3_prepare_v2(s->db,
                         "INSERT OR REPLACE INTO estimates(run, estimator, status, code, reason, nparams, nsamples,"
                         " fit_error, r2, converged, iterations) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                         -1, &s->put_est, NULL) != SQLITE_OK ||
      sqlite3_prepare_v2(s->db,
                         "INSERT OR REPLACE INTO params(run, estimator, ord, name, regressor, value, std_error,"
                         " std_error_colored, crb, truth) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                         -1, &s->put_param, NULL) != SQLITE_OK)
    return db_fail(s, err, "preparing statements");
  return DS_OK;
}

static char *shape_estimators_json(const dsl_campaign_result *r) {
  cJSON *arr = cJSON_CreateArray();
  for (size_t e = 0; arr && e < r->nestimators; e++) {
    cJSON *o = cJSON_CreateObject();
    if (!o || !cJSON_AddItemToArray(arr, o) || !cJSON_AddStringToObject(o, "name", r->estimator_name[e]) ||
        !cJSON_AddStringToObject(o, "method", r->estimator_method[e]) ||
        !cJSON_AddStringToObject(o, "model", r->estimator_model[e] ? r->estimator_model[e] : "")) {
      cJSON_Delete(arr);
      return NULL;
    }
  }
  char *s = arr ? cJSON_PrintUnformatted(arr) : NULL;
  cJSON_Delete(arr);
  return s;
}

static char *shape_inputs_json(const dsl_campaign_result *r) {
  cJSON *arr = cJSON_CreateArray();
  for (size_t i = 0; arr && i < r->ninputs; i++) {
    cJSON *v = cJSON_CreateString(r->input_name[i]);
    if (!v || !cJSON_AddItemToArray(arr, v)) {
      cJSON_Delete(v);
      cJSON_Delete(arr);
      return NULL;
    }
  }
  char *s = arr ? cJSON_PrintUnformatted(arr) : NULL;
  cJSON_Delete(arr);
  return s;
}

ds_status dsl_store_open(const char *path, const char *spec_json, uint64_t hash, const dsl_campaign_result *shape,
                         int threads, int ranks, dsl_store **out, ds_error *err) {
  dsl_store *s = NULL;
  char *stored_hash = NULL, *stored_spec = NULL;
  *out = NULL;
  ds_status st = open_db(path, 1, &s, err);
  if (st) goto cleanup;
  if ((st = lock_writer(s, err))) goto cleanup;
  /* everything is checked before the first write (dsl_store_start): a
  ** refused file stays as it was */
  if ((st = validate(s, &s->empty, err))) goto cleanup;
  snprintf(s->hex, sizeof s->hex, "%016llx", (unsigned long long)hash);
  if (!s->empty) {
    if ((st = meta_get(s, "spec_hash", &stored_hash, err))) goto cleanup;
    if (!stored_hash) {
      st = ds_fail(err, DS_EPARSE, "store '%s' is damaged: table 'meta' has no key 'spec_hash'", path);
      goto cleanup;
    }
    if (strcmp(stored_hash, s->hex) != 0) {
      if ((st = meta_get(s, "spec", &stored_spec, err))) goto cleanup;
      char diff[800];
      describe_difference(stored_spec ? stored_spec : "{}", spec_json, diff, sizeof diff);
      st = ds_fail(err, DS_EINVAL,
                   "store '%s' was written by a different campaign (spec hash %s, this campaign %s): %s. "
                   "Use another store file, or delete this one to start over",
                   path, stored_hash, s->hex, diff);
      goto cleanup;
    }
    size_t stored = 0;
    if ((st = meta_get(s, "runs", &s->stored_runs, err)) ||
        (st = parse_count(s, "runs", s->stored_runs, &stored, err)))
      goto cleanup;
  }
  s->spec_json = strdup(spec_json);
  s->est_json = shape_estimators_json(shape);
  s->in_json = shape_inputs_json(shape);
  if (!s->spec_json || !s->est_json || !s->in_json) {
    st = ds_fail(err, DS_ENOMEM, "out of memory opening store '%s'", path);
    goto cleanup;
  }
  s->runs = shape->runs;
  s->seed = shape->seed;
  s->threads = threads;
  s->ranks = ranks;
  *out = s;
  s = NULL;
cleanup:
  free(stored_hash);
  free(stored_spec);
  dsl_store_close(s);
  return st;
}

ds_status dsl_store_start(dsl_store *s, ds_error *err) {
  char num[32], when[32];
  /* WAL + NORMAL: each commit is durable against the process dying (kill
  ** -9); only an OS crash may lose the last commits, never corrupt. */
  ds_status st = exec(s, "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;", err);
  if (st) return st;
  if ((st = exec(s, "BEGIN IMMEDIATE", err))) return st;
  if ((st = exec(s, schema, err))) goto rollback;
  snprintf(num, sizeof num, "%zu", s->runs);
  if (s->empty) {
    now_utc(when, sizeof when);
    char seed[32];
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)s->seed);
    if ((st = meta_put(s, "format", "1", err)) || (st = meta_put(s, "spec", s->spec_json, err)) ||
        (st = meta_put(s, "spec_hash", s->hex, err)) || (st = meta_put(s, "seed", seed, err)) ||
        (st = meta_put(s, "runs", num, err)) || (st = meta_put(s, "estimators", s->est_json, err)) ||
        (st = meta_put(s, "inputs", s->in_json, err)) || (st = meta_put(s, "created", when, err)) ||
        (st = meta_put(s, "dynstab_version", DYNSTAB_VERSION, err)) || (st = meta_put(s, "git", DYNSTAB_GIT_REV, err)))
      goto rollback;
  } else if (strtoull(s->stored_runs, NULL, 10) < s->runs) {
    /* a larger run count extends the campaign; a smaller one reads a prefix */
    if ((st = meta_put(s, "runs", num, err))) goto rollback;
  }
  {
    sqlite3_stmt *ins = NULL;
    now_utc(when, sizeof when);
    if (sqlite3_prepare_v2(s->db, "INSERT INTO sessions(started, dynstab_version, git, threads, ranks) VALUES(?,?,?,?,?)",
                           -1, &ins, NULL) != SQLITE_OK) {
      st = db_fail(s, err, "recording the session");
      goto rollback;
    }
    int rc = sqlite3_bind_text(ins, 1, when, -1, SQLITE_STATIC);
    if (rc == SQLITE_OK) rc = sqlite3_bind_text(ins, 2, DYNSTAB_VERSION, -1, SQLITE_STATIC);
    if (rc == SQLITE_OK) rc = sqlite3_bind_text(ins, 3, DYNSTAB_GIT_REV, -1, SQLITE_STATIC);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(ins, 4, s->threads);
    if (rc == SQLITE_OK) rc = sqlite3_bind_int(ins, 5, s->ranks);
    if (rc == SQLITE_OK) rc = sqlite3_step(ins);
    if (rc != SQLITE_DONE) st = db_fail(s, err, "recording the session");
    sqlite3_finalize(ins);
    if (st) goto rollback;
    s->session = sqlite3_last_insert_rowid(s->db);
  }
  if ((st = exec(s, "COMMIT", err))) goto rollback;
  s->empty = 0;
  return prepare_writers(s, err);
rollback:
  sqlite3_exec(s->db, "ROLLBACK", NULL, NULL, NULL);   /* best effort: the error above is the one to report */
  return st;
}

void dsl_store_close(dsl_store *s) {
  if (!s) return;
  /* sqlite3_finalize returns the statement's last step error, which its
  ** caller has reported already; closing then succeeds because every
  ** statement of the store is finalized (an invariant: asserted). */
  sqlite3_finalize(s->put_run);
  sqlite3_finalize(s->put_input);
  sqlite3_finalize(s->put_est);
  sqlite3_finalize(s->put_param);
  int close_rc = sqlite3_close(s->db);
  assert(close_rc == SQLITE_OK);
  (void)close_rc;
  if (s->lock_fd >= 0) close(s->lock_fd);   /* releases the flock */
  free(s->spec_json);
  free(s->est_json);
  free(s->in_json);
  free(s->stored_runs);
  free(s);
}

ds_status dsl_store_begin(dsl_store *s, ds_error *err) { return exec(s, "BEGIN IMMEDIATE", err); }
ds_status dsl_store_commit(dsl_store *s, ds_error *err) {
  ds_status st = exec(s, "COMMIT", err);
  /* a failed COMMIT may leave the transaction open: end it, so the next
  ** BEGIN does not fail with a second, misleading message */
  if (st && !sqlite3_get_autocommit(s->db)) sqlite3_exec(s->db, "ROLLBACK", NULL, NULL, NULL);
  return st;
}

/* ----------------------------------------------------------------- write */

static int bind_double(sqlite3_stmt *st, int i, double v) {
  return isnan(v) ? sqlite3_bind_null(st, i) : sqlite3_bind_double(st, i, v);
}

/* Steps a bound insert and resets it; rc carries the first bind failure.
** sqlite3_reset repeats a failed step's code (already in rc) and fails on
** its own only then; sqlite3_clear_bindings always succeeds: both checked. */
static int step_reset(sqlite3_stmt *st, int rc) {
  if (rc == SQLITE_OK) rc = sqlite3_step(st);
  int reset_rc = sqlite3_reset(st), clear_rc = sqlite3_clear_bindings(st);
  return rc == SQLITE_DONE && reset_rc == SQLITE_OK && clear_rc == SQLITE_OK;
}

#define BIND(call) (rc = rc == SQLITE_OK ? (call) : rc)

ds_status dsl_store_put(dsl_store *s, const dsl_campaign_result *r, size_t run, double seconds, ds_error *err) {
  int failed = 0, rc;
  for (size_t e = 0; e < r->nestimators; e++) failed |= r->est[run * r->nestimators + e].status != DS_OK;
  for (size_t i = 0; i < r->ninputs; i++) {
    sqlite3_stmt *q = s->put_input;
    rc = SQLITE_OK;
    BIND(sqlite3_bind_int64(q, 1, (sqlite3_int64)run));
    BIND(sqlite3_bind_text(q, 2, r->input_name[i], -1, SQLITE_STATIC));
    BIND(bind_double(q, 3, r->inputs[run * r->ninputs + i]));
    if (!step_reset(q, rc)) return db_fail(s, err, "writing inputs");
  }
  for (size_t e = 0; e < r->nestimators; e++) {
    const dsl_run_estimate *re = &r->est[run * r->nestimators + e];
    sqlite3_stmt *q = s->put_est;
    rc = SQLITE_OK;
    BIND(sqlite3_bind_int64(q, 1, (sqlite3_int64)run));
    BIND(sqlite3_bind_text(q, 2, r->estimator_name[e], -1, SQLITE_STATIC));
    BIND(sqlite3_bind_text(q, 3, re->status ? "failed" : "ok", -1, SQLITE_STATIC));
    BIND(sqlite3_bind_int(q, 4, (int)re->status));
    if (re->reason) BIND(sqlite3_bind_text(q, 5, re->reason, -1, SQLITE_STATIC));
    BIND(sqlite3_bind_int64(q, 6, (sqlite3_int64)re->nparams));
    BIND(sqlite3_bind_int64(q, 7, (sqlite3_int64)re->nsamples));
    BIND(bind_double(q, 8, re->fit_error));
    BIND(bind_double(q, 9, re->r2));
    BIND(sqlite3_bind_int(q, 10, re->converged));
    BIND(sqlite3_bind_int(q, 11, re->iterations));
    if (!step_reset(q, rc)) return db_fail(s, err, "writing estimates");
    for (size_t p = 0; p < re->nparams; p++) {
      const sid_param *sp = &re->param[p];
      q = s->put_param;
      rc = SQLITE_OK;
      BIND(sqlite3_bind_int64(q, 1, (sqlite3_int64)run));
      BIND(sqlite3_bind_text(q, 2, r->estimator_name[e], -1, SQLITE_STATIC));
      BIND(sqlite3_bind_int64(q, 3, (sqlite3_int64)p));
      BIND(sqlite3_bind_text(q, 4, sp->name, -1, SQLITE_STATIC));
      BIND(sqlite3_bind_text(q, 5, sp->regressor, -1, SQLITE_STATIC));
      BIND(bind_double(q, 6, sp->value));
      BIND(bind_double(q, 7, sp->std_error));
      BIND(bind_double(q, 8, sp->std_error_colored));
      BIND(bind_double(q, 9, sp->crb));
      BIND(bind_double(q, 10, sp->truth));
      if (!step_reset(q, rc)) return db_fail(s, err, "writing parameters");
    }
  }
  /* the runs row last: a run counts as finished only with everything else */
  sqlite3_stmt *q = s->put_run;
  rc = SQLITE_OK;
  BIND(sqlite3_bind_int64(q, 1, (sqlite3_int64)run));
  BIND(sqlite3_bind_text(q, 2, failed ? "failed" : "ok", -1, SQLITE_STATIC));
  BIND(sqlite3_bind_int64(q, 3, s->session));
  BIND(bind_double(q, 4, seconds));
  if (!step_reset(q, rc)) return db_fail(s, err, "writing a run");
  return DS_OK;
}

/* ------------------------------------------------------------------ load */

static ds_status prepare_read(dsl_store *s, const char *sql, size_t runs, sqlite3_stmt **q, const char *what,
                              ds_error *err) {
  if (sqlite3_prepare_v2(s->db, sql, -1, q, NULL) != SQLITE_OK) return db_fail(s, err, what);
  if (sqlite3_bind_int64(*q, 1, (sqlite3_int64)runs) != SQLITE_OK) return db_fail(s, err, what);
  return DS_OK;
}

ds_status dsl_store_load(dsl_store *s, dsl_campaign_result *r, ds_error *err) {
  sqlite3_stmt *q = NULL;
  ds_status st = DS_OK;
  size_t ne = r->nestimators;
  int rc;
  if (s->empty) return DS_OK;   /* a new store holds no run yet */
  /* which (run, estimator) rows were seen, and how many parameters each */
  unsigned char *seen = calloc(r->runs * ne + 1, 1);
  unsigned char *run_failed = calloc(r->runs + 1, 1);
  size_t *nparams_seen = calloc(r->runs * ne + 1, sizeof *nparams_seen);
  if (!seen || !run_failed || !nparams_seen) {
    st = ds_fail(err, DS_ENOMEM, "out of memory reading store '%s'", s->path);
    goto cleanup;
  }
  const sqlite3_int64 last_run = (sqlite3_int64)r->runs - 1;
  /* runs (rows of later runs are kept for a longer campaign, not read) */
  if ((st = prepare_read(s, "SELECT rowid, run, status FROM runs WHERE run < ?", r->runs, &q, "reading runs", err)))
    goto cleanup;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    row_ref w = { s, "runs", sqlite3_column_int64(q, 0), err };
    sqlite3_int64 run;
    const char *status;
    if ((st = get_int(&w, q, 1, "run", 0, last_run, &run)) || (st = get_text(&w, q, 2, "status", 0, &status)))
      goto cleanup;
    if (strcmp(status, "ok") && strcmp(status, "failed")) {
      st = bad_value(&w, q, 2, "status", "'ok' or 'failed'");
      goto cleanup;
    }
    run_failed[run] = status[0] == 'f';
    if (!r->finished[run]) {
      r->finished[run] = 1;
      r->nfinished++;
      r->resumed++;
    }
  }
  if ((st = step_done(s, rc, "reading runs", err))) goto cleanup;
  sqlite3_finalize(q);
  q = NULL;
  /* inputs */
  if ((st = prepare_read(s, "SELECT rowid, run, field, value FROM inputs WHERE run < ?", r->runs, &q,
                         "reading inputs", err)))
    goto cleanup;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    row_ref w = { s, "inputs", sqlite3_column_int64(q, 0), err };
    sqlite3_int64 run;
    const char *field;
    double v;
    if ((st = get_int(&w, q, 1, "run", 0, last_run, &run)) || (st = get_text(&w, q, 2, "field", 0, &field)) ||
        (st = get_real(&w, q, 3, "value", &v)))
      goto cleanup;
    int k = dsl_campaign_result_input(r, field);
    if (k < 0) {
      st = bad_value(&w, q, 2, "field", "one of the campaign's inputs (meta 'inputs')");
      goto cleanup;
    }
    if (r->finished[run]) r->inputs[(size_t)run * r->ninputs + (size_t)k] = v;
  }
  if ((st = step_done(s, rc, "reading inputs", err))) goto cleanup;
  sqlite3_finalize(q);
  q = NULL;
  /* estimates */
  if ((st = prepare_read(s,
                         "SELECT rowid, run, estimator, status, code, reason, nparams, nsamples, fit_error, r2,"
                         " converged, iterations FROM estimates WHERE run < ?",
                         r->runs, &q, "reading estimates", err)))
    goto cleanup;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    row_ref w = { s, "estimates", sqlite3_column_int64(q, 0), err };
    sqlite3_int64 run, code, np, nsamples, converged, iterations;
    const char *name, *status, *reason;
    double fit_error, r2;
    if ((st = get_int(&w, q, 1, "run", 0, last_run, &run)) || (st = get_text(&w, q, 2, "estimator", 0, &name)) ||
        (st = get_text(&w, q, 3, "status", 0, &status)) ||
        (st = get_int(&w, q, 4, "code", DS_OK, DS_EINTERRUPTED, &code)) ||
        (st = get_text(&w, q, 5, "reason", 1, &reason)) || (st = get_int(&w, q, 6, "nparams", 0, SID_MAX_PARAMS, &np)) ||
        (st = get_int(&w, q, 7, "nsamples", 0, INT64_MAX, &nsamples)) ||
        (st = get_real(&w, q, 8, "fit_error", &fit_error)) || (st = get_real(&w, q, 9, "r2", &r2)) ||
        (st = get_int(&w, q, 10, "converged", 0, 1, &converged)) ||
        (st = get_int(&w, q, 11, "iterations", 0, INT32_MAX, &iterations)))
      goto cleanup;
    int e = dsl_campaign_result_estimator(r, name);
    if (e < 0) {
      st = bad_value(&w, q, 2, "estimator", "one of the campaign's estimators (meta 'estimators')");
      goto cleanup;
    }
    if (strcmp(status, code ? "failed" : "ok") != 0) {
      st = bad_value(&w, q, 3, "status", code ? "'failed' (column 'code' is not 0)" : "'ok' (column 'code' is 0)");
      goto cleanup;
    }
    if (!r->finished[run]) continue;   /* written by a run killed before its commit: not finished */
    size_t slot = (size_t)run * ne + (size_t)e;
    dsl_run_estimate *re = &r->est[slot];
    dsl_run_estimate_clear(re);
    seen[slot] = 1;
    re->status = (ds_status)code;
    re->nparams = (size_t)np;
    re->param = calloc(re->nparams ? re->nparams : 1, sizeof *re->param);
    if (reason) re->reason = strdup(reason);
    if (!re->param || (reason && !re->reason)) {
      st = ds_fail(err, DS_ENOMEM, "out of memory reading store '%s'", s->path);
      goto cleanup;
    }
    for (size_t p = 0; p < re->nparams; p++) {
      re->param[p].value = re->param[p].std_error = re->param[p].std_error_colored = NAN;
      re->param[p].crb = re->param[p].truth = NAN;
    }
    re->nsamples = (size_t)nsamples;
    re->fit_error = fit_error;
    re->r2 = r2;
    re->converged = (int)converged;
    re->iterations = (int)iterations;
  }
  if ((st = step_done(s, rc, "reading estimates", err))) goto cleanup;
  sqlite3_finalize(q);
  q = NULL;
  /* parameters */
  if ((st = prepare_read(s,
                         "SELECT rowid, run, estimator, ord, name, regressor, value, std_error, std_error_colored,"
                         " crb, truth FROM params WHERE run < ?",
                         r->runs, &q, "reading parameters", err)))
    goto cleanup;
  while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
    row_ref w = { s, "params", sqlite3_column_int64(q, 0), err };
    sqlite3_int64 run, ord;
    const char *est_name, *name, *regressor;
    double v[5];
    if ((st = get_int(&w, q, 1, "run", 0, last_run, &run)) || (st = get_text(&w, q, 2, "estimator", 0, &est_name)) ||
        (st = get_int(&w, q, 3, "ord", 0, SID_MAX_PARAMS - 1, &ord)) || (st = get_text(&w, q, 4, "name", 0, &name)) ||
        (st = get_text(&w, q, 5, "regressor", 0, &regressor)) || (st = get_real(&w, q, 6, "value", &v[0])) ||
        (st = get_real(&w, q, 7, "std_error", &v[1])) || (st = get_real(&w, q, 8, "std_error_colored", &v[2])) ||
        (st = get_real(&w, q, 9, "crb", &v[3])) || (st = get_real(&w, q, 10, "truth", &v[4])))
      goto cleanup;
    int e = dsl_campaign_result_estimator(r, est_name);
    if (e < 0) {
      st = bad_value(&w, q, 2, "estimator", "one of the campaign's estimators (meta 'estimators')");
      goto cleanup;
    }
    if (!r->finished[run]) continue;
    size_t slot = (size_t)run * ne + (size_t)e;
    dsl_run_estimate *re = &r->est[slot];
    if (!seen[slot]) {
      st = ds_fail(err, DS_EPARSE,
                   "store '%s' is damaged: run %lld is in table 'runs' but table 'estimates' has no row for it and "
                   "estimator '%s' (table 'params', row %lld, has its parameters)",
                   s->path, (long long)run, est_name, (long long)w.rowid);
      goto cleanup;
    }
    if ((size_t)ord >= re->nparams) {
      char expected[120];
      snprintf(expected, sizeof expected, "an index below the estimate's nparams (%zu in table 'estimates')",
               re->nparams);
      st = bad_value(&w, q, 3, "ord", expected);
      goto cleanup;
    }
    sid_param *sp = &re->param[ord];
    snprintf(sp->name, sizeof sp->name, "%s", name);
    snprintf(sp->regressor, sizeof sp->regressor, "%s", regressor);
    sp->value = v[0];
    sp->std_error = v[1];
    sp->std_error_colored = v[2];
    sp->crb = v[3];
    sp->truth = v[4];
    nparams_seen[slot]++;
  }
  if ((st = step_done(s, rc, "reading parameters", err))) goto cleanup;
  /* every finished run has all its estimates and parameters, and its
  ** status agrees with them (rows deleted or mangled are caught here) */
  for (size_t run = 0; run < r->runs; run++) {
    if (!r->finished[run]) continue;
    int failed = 0;
    for (size_t e = 0; e < ne; e++) {
      const dsl_run_estimate *re = &r->est[run * ne + e];
      if (!seen[run * ne + e]) {
        st = ds_fail(err, DS_EPARSE,
                     "store '%s' is damaged: run %zu is in table 'runs' but table 'estimates' has no row for it "
                     "and estimator '%s'",
                     s->path, run, r->estimator_name[e]);
        goto cleanup;
      }
      if (nparams_seen[run * ne + e] != re->nparams) {
        st = ds_fail(err, DS_EPARSE,
                     "store '%s' is damaged: run %zu, estimator '%s' has nparams = %zu in table 'estimates' but "
                     "%zu rows in table 'params'",
                     s->path, run, r->estimator_name[e], re->nparams, nparams_seen[run * ne + e]);
        goto cleanup;
      }
      failed |= re->status != DS_OK;
    }
    if (failed != run_failed[run]) {
      st = ds_fail(err, DS_EPARSE,
                   "store '%s' is damaged: run %zu has status '%s' in table 'runs' but its estimates say '%s'",
                   s->path, run, run_failed[run] ? "failed" : "ok", failed ? "failed" : "ok");
      goto cleanup;
    }
    r->nfailed += (size_t)failed;
  }
cleanup:
  sqlite3_finalize(q);
  free(seen);
  free(run_failed);
  free(nparams_seen);
  return st;
}

/* ------------------------------------------------------------------ read */

ds_status dsl_store_read(const char *path, dsl_campaign_result **out, ds_error *err) {
  dsl_store *s = NULL;
  dsl_campaign_result *r = NULL;
  cJSON *ej = NULL, *ij = NULL;
  char *runs = NULL, *est = NULL, *in = NULL, *hash = NULL, *seed = NULL, *spec = NULL;
  int empty = 0;
  size_t nruns = 0;
  *out = NULL;
  FILE *probe = fopen(path, "rb");
  if (!probe) return ds_fail(err, DS_EIO, "campaign.open: no store '%s'", path);
  fclose(probe);
  ds_status st = open_db(path, 0, &s, err);
  if (!st) st = validate(s, &empty, err);
  if (st) goto cleanup;
  if (empty) {
    st = ds_fail(err, DS_EPARSE, "'%s' is not a dynstab campaign store (it is an SQLite database with no tables)", path);
    goto cleanup;
  }
  if ((st = meta_get(s, "runs", &runs, err)) || (st = meta_get(s, "estimators", &est, err)) ||
      (st = meta_get(s, "inputs", &in, err)) || (st = meta_get(s, "spec_hash", &hash, err)) ||
      (st = meta_get(s, "seed", &seed, err)) || (st = meta_get(s, "spec", &spec, err)))
    goto cleanup;
  if ((st = parse_count(s, "runs", runs, &nruns, err))) goto cleanup;
  ej = est ? cJSON_Parse(est) : NULL;
  ij = in ? cJSON_Parse(in) : NULL;
  const char *bad = !cJSON_IsArray(ej) || cJSON_GetArraySize(ej) < 1 ? "estimators"
                    : !cJSON_IsArray(ij)                               ? "inputs"
                    : !hash || strlen(hash) != 16                      ? "spec_hash"
                    : !spec                                            ? "spec"
                                                                       : NULL;
  if (bad) {
    st = ds_fail(err, DS_EPARSE, "store '%s' is damaged: table 'meta', key '%s' is missing or malformed", path, bad);
    goto cleanup;
  }
  char *seed_end = NULL;
  unsigned long long seed_value = seed ? strtoull(seed, &seed_end, 10) : 0;
  if (!seed || seed_end == seed || *seed_end || seed[0] == '-') {
    st = ds_fail(err, DS_EPARSE, "store '%s' is damaged: table 'meta', key 'seed' holds '%.40s' where a whole number "
                 "is expected", path, seed ? seed : "(nothing)");
    goto cleanup;
  }
  r = dsl_campaign_result_new(nruns, (size_t)cJSON_GetArraySize(ej), (size_t)cJSON_GetArraySize(ij));
  if (!r) {
    st = ds_fail(err, DS_ENOMEM, "out of memory reading '%s'", path);
    goto cleanup;
  }
  size_t k = 0;
  for (cJSON *it = ej->child; it; it = it->next, k++) {
    const char *n = cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(it, "name"));
    const char *m = cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(it, "method"));
    const char *mo = cJSON_GetStringValue(cJSON_GetObjectItemCaseSensitive(it, "model"));
    if (!n || !*n || !m || strlen(n) >= sizeof r->estimator_name[k] || dsl_campaign_result_estimator(r, n) >= 0) {
      st = ds_fail(err, DS_EPARSE, "store '%s' is damaged: table 'meta', key 'estimators': entry %zu has no usable "
                   "name and method (or repeats a name)", path, k + 1);
      goto cleanup;
    }
    snprintf(r->estimator_name[k], sizeof r->estimator_name[k], "%s", n);
    snprintf(r->estimator_method[k], sizeof r->estimator_method[k], "%s", m);
    if (!(r->estimator_model[k] = strdup(mo ? mo : ""))) {
      st = ds_fail(err, DS_ENOMEM, "out of memory reading '%s'", path);
      goto cleanup;
    }
  }
  k = 0;
  for (cJSON *it = ij->child; it; it = it->next, k++) {
    const char *n = cJSON_GetStringValue(it);
    if (!n || !*n || strlen(n) >= sizeof r->input_name[k] || dsl_campaign_result_input(r, n) >= 0) {
      st = ds_fail(err, DS_EPARSE, "store '%s' is damaged: table 'meta', key 'inputs': entry %zu is not a usable "
                   "name (or repeats one)", path, k + 1);
      goto cleanup;
    }
    snprintf(r->input_name[k], sizeof r->input_name[k], "%s", n);
  }
  snprintf(r->spec_hash, sizeof r->spec_hash, "%s", hash);
  r->seed = seed_value;
  r->spec_json = spec;
  spec = NULL;
  if ((st = dsl_store_load(s, r, err))) goto cleanup;
  r->resumed = r->nfinished;
  *out = r;
  r = NULL;
cleanup:
  cJSON_Delete(ej);
  cJSON_Delete(ij);
  free(runs);
  free(est);
  free(in);
  free(hash);
  free(seed);
  free(spec);
  dsl_campaign_result_free(r);
  dsl_store_close(s);
  return st;
}
