/*
** fuzz_readers.c — libFuzzer harness for the readers of untrusted files
** (issue 14 item 7): the CSV data-set reader (ds_csv_parse, in memory) and
** the design-file reader (doe_file_load: the CSV table, or its JSON
** sidecar beside a fixed valid table). Built with clang
** -fsanitize=fuzzer,address,undefined by tests/sh/test_fuzz_readers.sh;
** any crash, sanitizer report or leak fails the run. The first input byte
** chooses the reader (low two bits) and, for the CSV reader, the options (the other bits), so one corpus
** covers every path.
*/
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dataset_csv.h"
#include "doe_file.h"

static char csv_path[64], side_path[80];

static void write_file(const char *path, const uint8_t *data, size_t size) {
  FILE *f = fopen(path, "wb");
  if (!f) abort();
  if (size && fwrite(data, 1, size, f) != size) abort();
  if (fclose(f) != 0) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  if (!csv_path[0]) {
    snprintf(csv_path, sizeof csv_path, "/tmp/dynstab-fuzz-%d.csv", (int)getpid());
    snprintf(side_path, sizeof side_path, "%s.json", csv_path);
  }
  uint8_t mode = data[0];
  data++, size--;
  ds_error err;
  switch (mode & 3) {
  case 0: {   /* data-set CSV, options from the mode byte */
    ds_csv_options o;
    ds_csv_defaults(&o);
    static const char delims[4] = { 0, ',', ';', '\t' };
    o.delimiter = delims[(mode >> 2) & 3];
    o.require_time = !((mode >> 4) & 1);
    o.convert_units = !((mode >> 5) & 1);
    o.missing = (ds_csv_missing)((mode >> 6) % 3);
    ds_dataset *ds = ds_csv_parse((const char *)data, size, "fuzz.csv", &o, &err);
    ds_dataset_free(ds);
    break;
  }
  case 1: {   /* a design table without a sidecar */
    unlink(side_path);
    write_file(csv_path, data, size);
    doe_design *d = NULL;
    const char *resp[] = { "y" };
    if (doe_file_load(csv_path, resp, 1, &d, NULL, &err) == DS_OK) doe_free(d);
    break;
  }
  default: {  /* a sidecar beside a valid table */
    static const char table[] = "run_order,std_order,block,pt_type,A,B,y\n1,1,1,1,-1,-1,3\n2,2,1,1,1,-1,4\n"
                                "3,3,1,1,-1,1,\n4,4,1,1,1,1,6\n";
    write_file(csv_path, (const uint8_t *)table, sizeof table - 1);
    write_file(side_path, data, size);
    doe_design *d = NULL;
    if (doe_file_load(csv_path, NULL, 0, &d, NULL, &err) == DS_OK) doe_free(d);
    break;
  }
  }
  return 0;
}
