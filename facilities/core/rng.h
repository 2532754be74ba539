/*
** rng.h — reproducible random streams. Each noise source of each run draws
** from its own Philox4x64-10 stream (Random123) keyed by (campaign seed,
** noise-source id) with the run index in the counter, so run 137 gives the
** same numbers on 1 thread, 2 threads or 64 MPI ranks, and switching one
** source off does not change the numbers any other source draws.
*/
#ifndef DS_RNG_H
#define DS_RNG_H

#include <stdint.h>

typedef struct ds_rng {
  uint64_t key[2];       /* seed, source id */
  uint64_t ctr[4];       /* run index, 0, block counter, 0 */
  uint64_t out[4];       /* current block of 4 outputs */
  int used;              /* outputs of `out` consumed */
  int has_spare;         /* Box–Muller produces normals in pairs */
  double spare;
} ds_rng;

/* Stable id of a noise-source name (64-bit FNV-1a). */
uint64_t ds_rng_source_id(const char *name);

void ds_rng_init(ds_rng *r, uint64_t seed, uint64_t run_index, uint64_t source_id);
/* Shorthand: stream for the named source. */
void ds_rng_init_named(ds_rng *r, uint64_t seed, uint64_t run_index, const char *source);

uint64_t ds_rng_u64(ds_rng *r);
/* Uniform on the open interval (0, 1), 53-bit resolution. */
double ds_rng_uniform(ds_rng *r);
/* Standard normal (Box–Muller on two uniforms). */
double ds_rng_normal(ds_rng *r);

#endif
