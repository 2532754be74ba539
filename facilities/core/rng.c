/*
** rng.c — Philox streams (rng.h).
*/
#include "rng.h"

#include "angles.h"

#include <math.h>
#include <Random123/philox.h>

uint64_t ds_rng_source_id(const char *name) {
  uint64_t h = 1469598103934665603ULL;
  for (const unsigned char *p = (const unsigned char *)name; *p; p++) {
    h ^= *p;
    h *= 1099511628211ULL;
  }
  return h;
}

void ds_rng_init(ds_rng *r, uint64_t seed, uint64_t run_index, uint64_t source_id) {
  r->key[0] = seed;
  r->key[1] = source_id;
  r->ctr[0] = run_index;
  r->ctr[1] = 0;
  r->ctr[2] = 0;
  r->ctr[3] = 0;
  r->used = 4;
  r->has_spare = 0;
  r->spare = 0.0;
}

void ds_rng_init_named(ds_rng *r, uint64_t seed, uint64_t run_index, const char *source) {
  ds_rng_init(r, seed, run_index, ds_rng_source_id(source));
}

uint64_t ds_rng_u64(ds_rng *r) {
  if (r->used == 4) {
    philox4x64_ctr_t c = { { r->ctr[0], r->ctr[1], r->ctr[2], r->ctr[3] } };
    philox4x64_key_t k = { { r->key[0], r->key[1] } };
    philox4x64_ctr_t o = philox4x64(c, k);
    for (int i = 0; i < 4; i++) r->out[i] = o.v[i];
    r->ctr[2]++;
    r->used = 0;
  }
  return r->out[r->used++];
}

double ds_rng_uniform(ds_rng *r) {
  /* (k + 0.5) / 2^53: never 0 or 1, so log() below is always finite */
  return ((double)(ds_rng_u64(r) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

double ds_rng_normal(ds_rng *r) {
  if (r->has_spare) {
    r->has_spare = 0;
    return r->spare;
  }
  double u1 = ds_rng_uniform(r), u2 = ds_rng_uniform(r);
  double rad = sqrt(-2.0 * log(u1)), s, c;
  ds_sincos_turn(u2, &s, &c);   /* the angle 2π·u2, in turns: exact reduction, no libm range reduction */
  r->spare = rad * s;
  r->has_spare = 1;
  return rad * c;
}
