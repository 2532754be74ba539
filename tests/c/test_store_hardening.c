/*
** test_store_hardening.c — the store under adverse conditions (issue 14,
** items 1 and 6): a second process (here a second open file description,
** which flock treats alike) writing the same store is refused while a
** reader is not; a file-size limit reached mid-campaign (RLIMIT_FSIZE with
** SIGXFSZ ignored, as dynstab does) is an error saying how many runs are
** kept and how to resume, and resuming after the limit is lifted gives the
** uninterrupted result bit for bit. Damaged stores: tests/bad_input/store/.
*/
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "campaign.h"
#include "line_facility.h"
#include "store.h"
#include "unit.h"

static void rm_store(const char *path) {
  char buf[512];
  unlink(path);
  snprintf(buf, sizeof buf, "%s-wal", path);
  unlink(buf);
  snprintf(buf, sizeof buf, "%s-shm", path);
  unlink(buf);
}

static ds_status go(const dsl_campaign_spec *spec, const char *store, dsl_campaign_result **r, ds_error *err) {
  dsl_campaign_options o;
  dsl_campaign_options_init(&o);
  o.threads = 1;
  o.progress = 0;
  o.store = store;
  *r = NULL;
  return dsl_campaign_run(spec, &o, r, err);
}

static int same_values(const dsl_campaign_result *x, const dsl_campaign_result *y) {
  if (x->runs != y->runs || x->nfinished != y->nfinished || x->nfailed != y->nfailed) return 0;
  for (size_t i = 0; i < x->runs * x->nestimators; i++) {
    const dsl_run_estimate *a = &x->est[i], *b = &y->est[i];
    if (a->status != b->status || a->nparams != b->nparams) return 0;
    for (size_t p = 0; p < a->nparams; p++)
      if (memcmp(&a->param[p].value, &b->param[p].value, sizeof(double))) return 0;
  }
  return 1;
}

int main(void) {
  ds_error err;
  const char *path = "test_store_hardening.sqlite";
  rm_store(path);
  line_facility *fac = line_new(2.0, 0.5, 400, 0.1);
  fac->delay = 0.003;   /* several commits (one per 0.2 s) before the file-size limit below */
  sid_method *fit = linefit_new();
  dsl_campaign_estimator est[1] = { { "fit", fit } };
  dsl_vary vary[1];
  memset(vary, 0, sizeof vary);
  strcpy(vary[0].field, "a");
  dsl_dist_make(&vary[0].dist, DSL_DIST_NORMAL, 2.0, 0.1, 0, 0, &err);
  dsl_campaign_spec spec = { 0 };
  spec.kind = "monte_carlo";
  spec.facility = &fac->base;
  spec.runs = 400;
  spec.seed = 11;
  spec.nvary = 1;
  spec.vary = vary;
  spec.nestimators = 1;
  spec.estimators = est;
  dsl_campaign_result *plain = NULL, *part = NULL, *again = NULL, *opened = NULL;
  CHECK_OK(go(&spec, NULL, &plain, &err), err);

  /* two writers: the second is refused while the first holds the store */
  dsl_campaign_result *shape = dsl_campaign_result_new(4, 1, 1);
  strcpy(shape->estimator_name[0], "fit");
  strcpy(shape->estimator_method[0], "linefit");
  shape->estimator_model[0] = strdup("");
  strcpy(shape->input_name[0], "a");
  dsl_store *one = NULL, *two = NULL;
  CHECK_OK(dsl_store_open(path, "{}", 1, shape, 1, 1, &one, &err), err);
  CHECK_OK(dsl_store_load(one, shape, &err), err);
  CHECK_OK(dsl_store_start(one, &err), err);
  CHECK(dsl_store_open(path, "{}", 1, shape, 1, 1, &two, &err) == DS_EIO && two == NULL);
  CHECK(strstr(err.message, "is in use by another dynstab process") != NULL);
  printf("second writer: %s\n", err.message);
  /* a reader is not blocked */
  CHECK_OK(dsl_store_read(path, &opened, &err), err);
  CHECK(opened && opened->nfinished == 0 && opened->runs == 4);
  dsl_campaign_result_free(opened);
  dsl_store_close(one);
  /* the lock goes with the writer */
  CHECK_OK(dsl_store_open(path, "{}", 1, shape, 1, 1, &two, &err), err);
  dsl_store_close(two);
  dsl_campaign_result_free(shape);
  rm_store(path);

  /* a file-size limit reached mid-campaign: an error saying what is kept */
  signal(SIGXFSZ, SIG_IGN);
  struct rlimit was;
  CHECK(getrlimit(RLIMIT_FSIZE, &was) == 0);
  struct rlimit small = was;
  small.rlim_cur = 256 * 1024;  /* room for the schema and some commits, not for 400 runs */
  CHECK(setrlimit(RLIMIT_FSIZE, &small) == 0);
  ds_status st = go(&spec, path, &part, &err);
  CHECK(setrlimit(RLIMIT_FSIZE, &was) == 0);
  printf("file-size limit: %s\n", err.message);
  CHECK(st == DS_EIO && part == NULL);
  CHECK(strstr(err.message, "file-size limit") != NULL);
  CHECK(strstr(err.message, "runs are finished and kept in 'test_store_hardening.sqlite'; run the same campaign "
                            "again to resume") != NULL);
  size_t kept = 0;
  const char *of = strstr(err.message, " of 400 runs are finished");
  CHECK(of != NULL);
  if (of) {
    const char *p = of;
    while (p > err.message && p[-1] >= '0' && p[-1] <= '9') p--;
    kept = strtoul(p, NULL, 10);
  }
  CHECK(kept > 0 && kept < 400);
  /* what the message says is kept is what the store holds */
  CHECK_OK(dsl_store_read(path, &opened, &err), err);
  CHECK(opened && opened->nfinished == kept);
  dsl_campaign_result_free(opened);
  /* limit lifted: resumed to the uninterrupted result */
  CHECK_OK(go(&spec, path, &again, &err), err);
  CHECK(again && again->resumed == kept && again->computed == 400 - kept);
  CHECK(again && same_values(plain, again));
  dsl_campaign_result_free(again);

  dsl_campaign_result_free(plain);
  rm_store(path);
  sid_method_destroy(fit);
  ds_facility_destroy(&fac->base);
  return unit_done();
}
