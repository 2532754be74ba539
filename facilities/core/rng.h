/*
** rng.h — reproducible random streams. Each noise source of each run draws
** from its own Philox4x64-10 stream (Random123) keyed by (campaign seed,
** noise-source id) with the run index in the counter, so run 137 gives the
** same numbers on 1 thread, 2 threads or 64 MPI ranks, and switching one
** source off does not change the numbers any other source draws.
*/
#ifndef DS_RNG_H
#define DS_RNG_H

#include <stddef.h>
#include <stdint.h>

typedef struct ds_rng {
  uint64_t key[2];       /* seed, source id */
  uint64_t ctr[4];       /* run index, 0, block counter, 0 */
  uint64_t out[4];       /* current block of 4 outputs */
  int used;              /* outputs of `out` consumed */
  int has_spare;         /* Box–Muller produces normals in pairs */
  double spare;
  /* the ziggurat's rejection draws: the same key, counters (run index, 0,
  ** aux_block, 1), disjoint from the main ones */
  uint64_t aux_block;
  uint64_t aux_out[4];
  int aux_used;
  /* the ziggurat makes two normals of each output: the high half of the
  ** last one, when an odd count was drawn */
  int has_half;
  uint32_t half;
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

/* n standard normals into out, by the ziggurat (Marsaglia & Tsang 2000,
** J. Stat. Softw. 5(8); 256 layers, as NumPy's Generator), two normals from
** each 64-bit output of the stream: its low 32 bits make normal 2k, its high
** 32 bits normal 2k + 1, each 8 bits for the layer, 1 for the sign and 23
** for the abscissa (NumPy's single-precision ziggurat's split; a normal is
** then a multiple of its layer's width / 2^23, ≤ 4.4e-7 σ apart: far below
** any transducer's resolution, and invisible to the moments, tails and KS
** distance of tests/c/test_rng.c). The same distribution as ds_rng_normal
** from other numbers of the stream, at about a quarter of the cost: 98.8 % of
** the draws are one multiplication and one comparison (no logarithm, no
** sine), the rest an exact rejection step (the wedges, and the tail beyond
** r = 3.654 by Marsaglia's exponential method). What a rejection needs
** beyond its draw (uniforms, a new draw) comes from the stream's auxiliary
** counters, so the main outputs go four at a time straight from each
** Philox block, and n normals drawn in pieces are the n drawn at once (an
** odd piece keeps the high half of its last output for the next). For the
** sources that draw tens of thousands of normals a run (tdt_fo's balance,
** encoder and q̄ noise). A stream is read by one of the two normal samplers,
** not both (the Box–Muller spare is not consumed here). */
void ds_rng_normals(ds_rng *r, double *out, size_t n);
/* The area of the ziggurat's top layer, [0, x_1] × [f(x_1), 1] after the
** recursion from the base: equal to every layer's area V exactly when the
** constants r and V belong together (a check for tests/c/test_rng.c). */
double ds_rng_ziggurat_top_area(void);

#endif
