/*
** doe_rng.h — the random streams of design generation and of the Sobol
** sampler, on the project's Philox streams (facilities/core/rng.h): a stream is
** named ("doe.run_order", "sobol.A", ...) and indexed (a row of a sample
** matrix), so a result depends only on (seed, name, index) on any thread or
** rank, and no two uses of one seed share numbers.
*/
#ifndef SID_DOE_RNG_H
#define SID_DOE_RNG_H

#include <stddef.h>
#include <stdint.h>

#include "rng.h"

typedef ds_rng doe_rng;

static inline void doe_rng_init(doe_rng *r, uint64_t seed, const char *stream, uint64_t index) {
  ds_rng_init_named(r, seed, index, stream);
}

/* Uniform on (0, 1), 53 bits. */
static inline double doe_rng_uniform(doe_rng *r) { return ds_rng_uniform(r); }

/* Uniform integer in [0, n), n > 0, without modulo bias (rejection). */
static inline size_t doe_rng_below(doe_rng *r, size_t n) {
  uint64_t lim = UINT64_MAX - UINT64_MAX % (uint64_t)n;
  uint64_t u;
  do u = ds_rng_u64(r);
  while (u >= lim);
  return (size_t)(u % (uint64_t)n);
}

#endif
