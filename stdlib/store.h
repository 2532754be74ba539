/*
** store.h — the results store of a campaign: one SQLite file per campaign
** (`store = "fo.sqlite"`) holding the canonical spec and its hash, the
** dynstab version, the seed, and for every finished run its drawn inputs,
** each estimator's estimates and bounds, or the reason it failed.
**
** Runs are committed as they finish (WAL journal, synchronous=NORMAL: a
** commit survives the process being killed), written only by the calling
** thread of the campaign. Reopening the store with the same spec resumes:
** the finished runs are loaded and skipped. A store written by another
** spec is refused with a message naming what differs. The number of runs
** is not part of the identity, so a campaign can be extended.
** The schema is documented in docs/campaigns.md.
*/
#ifndef DSL_STORE_H
#define DSL_STORE_H

#include <stdint.h>
#include "campaign.h"

typedef struct dsl_store dsl_store;

/* Opens or creates the store for the campaign whose canonical spec is
** spec_json (hash `hash`); `shape` gives the estimators and input names of
** a new store. Locks it against a second writing process and validates it
** (integrity check, schema, metadata); writes nothing — a refused file is
** left as it was. Then: dsl_store_load, dsl_store_start. */
ds_status dsl_store_open(const char *path, const char *spec_json, uint64_t hash, const dsl_campaign_result *shape,
                         int threads, int ranks, dsl_store **out, ds_error *err);
/* Loads every finished run with index < r->runs into r, checking every
** value (DS_EPARSE naming table, row and column when one is wrong). */
ds_status dsl_store_load(dsl_store *s, dsl_campaign_result *r, ds_error *err);
/* The first write: creates the schema and metadata of a new store, extends
** `runs`, records a session row (version, threads, ranks). */
ds_status dsl_store_start(dsl_store *s, ds_error *err);
ds_status dsl_store_begin(dsl_store *s, ds_error *err);
/* Writes finished run `run` of r (inputs, estimates or failures). */
ds_status dsl_store_put(dsl_store *s, const dsl_campaign_result *r, size_t run, double seconds, ds_error *err);
ds_status dsl_store_commit(dsl_store *s, ds_error *err);
void dsl_store_close(dsl_store *s);

/* Reads a whole store into a new result without the spec's objects
** (campaign.open): shape from the store's metadata, runs as finished. */
ds_status dsl_store_read(const char *path, dsl_campaign_result **out, ds_error *err);

#endif
