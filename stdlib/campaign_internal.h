/*
** campaign_internal.h — what the campaign engine's files share and nobody
** else needs: moving estimates into the compact per-run record, and the
** byte encoding of finished runs that MPI ranks send to rank 0 and rank 0
** broadcasts back (raw IEEE doubles, so every rank ends with the same bits).
*/
#ifndef DSL_CAMPAIGN_INTERNAL_H
#define DSL_CAMPAIGN_INTERNAL_H

#include <stdint.h>
#include "campaign.h"
#include "text_buf.h"

/* Copies src's parameters and fit statistics into dst (dst is overwritten). */
ds_status dsl_run_estimate_take(dsl_run_estimate *dst, const sid_estimate *src, ds_error *err);
/* Records a failure with its reason (dst is overwritten). */
ds_status dsl_run_estimate_fail(dsl_run_estimate *dst, ds_status st, const char *reason);
void dsl_run_estimate_clear(dsl_run_estimate *e);

/* Runs are encoded into a ds_buf (text_buf.h; oom set: the encoding is
** incomplete and must not be sent) and decoded from a reader. */
typedef struct dsl_reader {
  const unsigned char *data;
  size_t len, pos;
} dsl_reader;

void dsl_wire_put_u64(ds_buf *b, uint64_t v);
int dsl_wire_get_u64(dsl_reader *rd, uint64_t *v);
void dsl_wire_put_run(ds_buf *b, size_t run, size_t ninputs, const double *inputs, size_t nestimators,
                      const dsl_run_estimate *est, double seconds);
/* Decodes one run; est[0..nestimators-1] receive new allocations (also on
** failure, when they must be cleared by the caller). 0 on a short buffer. */
int dsl_wire_get_run(dsl_reader *rd, size_t *run, size_t ninputs, double *inputs, size_t nestimators,
                     dsl_run_estimate *est, double *seconds);

#endif
