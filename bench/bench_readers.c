/*
** bench_readers.c — cost of the CSV data-set reader: headers of 1,000 to
** 100,000 columns (one row; the duplicate-name check must stay linear:
** issue 14 measured 60 s for 100,000 columns before the hash set), and a
** DAQ-sized record, 60 s at 600 Hz of 20 channels, with and without unit
** conversion (UDUNITS-2). Prints ms per parse and MB/s. Built, never run by
** ctest (bench/run.sh runs it).
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "dataset_csv.h"

static double now_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* text grows by appending; exits on out of memory (a benchmark) */
typedef struct text { char *s; size_t n, cap; } text;
static void add(text *t, const char *s) {
  size_t l = strlen(s);
  if (t->n + l + 1 > t->cap) {
    t->cap = 2 * (t->n + l + 1);
    t->s = realloc(t->s, t->cap);
    if (!t->s) exit(1);
  }
  memcpy(t->s + t->n, s, l + 1);
  t->n += l;
}

static void time_parse(const char *what, const text *t, const ds_csv_options *o, int reps) {
  ds_error err;
  double t0 = now_ms();
  for (int k = 0; k < reps; k++) {
    ds_dataset *ds = ds_csv_parse(t->s, t->n, "bench.csv", o, &err);
    if (!ds) {
      fprintf(stderr, "%s: %s\n", what, err.message);
      exit(1);
    }
    ds_dataset_free(ds);
  }
  double ms = (now_ms() - t0) / reps;
  printf("%-52s %9.2f ms  %7.1f MB/s\n", what, ms, (double)t->n / 1e3 / ms);
}

int main(void) {
  ds_csv_options o;
  ds_csv_defaults(&o);
  for (size_t cols = 1000; cols <= 100000; cols *= 10) {
    text t = { 0 };
    char cell[32];
    add(&t, "t");
    for (size_t c = 1; c < cols; c++) snprintf(cell, sizeof cell, ",c%zu", c), add(&t, cell);
    add(&t, "\n0");
    for (size_t c = 1; c < cols; c++) snprintf(cell, sizeof cell, ",%zu", c), add(&t, cell);
    add(&t, "\n");
    char what[64];
    snprintf(what, sizeof what, "header of %zu columns, one row", cols);
    time_parse(what, &t, &o, cols < 100000 ? 20 : 3);
    free(t.s);
  }
  text daq = { 0 };
  add(&daq, "Time (s),Alpha (deg),q (deg/s),Q (psf),V (ft/s),T (degF)");
  for (int c = 6; c < 20; c++) {
    char h[32];
    snprintf(h, sizeof h, ",ch%d [V]", c);
    add(&daq, h);
  }
  add(&daq, "\n");
  char row[512];
  for (int i = 0; i < 36000; i++) {
    int n = snprintf(row, sizeof row, "%.6f", i / 600.0);
    for (int c = 1; c < 20; c++) n += snprintf(row + n, sizeof row - (size_t)n, ",%.9g", 1.0 + 1e-3 * (i % 97) * c);
    snprintf(row + n, sizeof row - (size_t)n, "\n");
    add(&daq, row);
  }
  time_parse("DAQ record 36000 x 20, units converted to SI", &daq, &o, 5);
  o.convert_units = 0;
  time_parse("DAQ record 36000 x 20, convert = false", &daq, &o, 5);
  free(daq.s);
  return 0;
}
