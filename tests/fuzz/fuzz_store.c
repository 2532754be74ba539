/*
** fuzz_store.c — libFuzzer harness of the campaign store reader
** (dsl_store_read, what campaign.open calls): the input bytes are written to
** a file and read as a store. Whatever the bytes, the reader must return an
** error with a message or a result whose invariants hold; a crash, a leak
** or a sanitizer report is a finding. Built and run, time-boxed, by
** tests/sh/test_fuzz_store.sh; a longer run is documented in
** tests/bad_input/README.md.
*/
#include <assert.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "campaign.h"
#include "store.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static char path[64];
  if (!path[0]) snprintf(path, sizeof path, "fuzz_store_%d.sqlite", (int)getpid());
  FILE *f = fopen(path, "wb");
  if (!f) abort();
  if (size && fwrite(data, 1, size, f) != size) abort();
  if (fclose(f) != 0) abort();
  dsl_campaign_result *r = NULL;
  ds_error err;
  memset(&err, 0, sizeof err);
  ds_status st = dsl_store_read(path, &r, &err);
  if (st == DS_OK) {
    /* what a successful read promises */
    if (!r || r->nfinished > r->runs || r->nfailed > r->nfinished || r->resumed != r->nfinished) abort();
    size_t finished = 0;
    for (size_t i = 0; i < r->runs; i++) finished += r->finished[i] != 0;
    if (finished != r->nfinished) abort();
    for (size_t i = 0; i < r->runs * r->nestimators; i++)
      if (r->finished[i / r->nestimators] && r->est[i].nparams > SID_MAX_PARAMS) abort();
    dsl_campaign_result_free(r);
  } else {
    /* an error always says what is wrong */
    if (r != NULL || err.message[0] == '\0') abort();
  }
  char aux[80];
  snprintf(aux, sizeof aux, "%s-wal", path);
  unlink(aux);
  snprintf(aux, sizeof aux, "%s-shm", path);
  unlink(aux);
  return 0;
}
