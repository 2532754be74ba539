/*
** rng.c — Philox streams (rng.h).
*/
#include "rng.h"

#include "angles.h"

#include <assert.h>
#include <math.h>
#include <pthread.h>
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
  r->aux_block = 0;
  r->aux_used = 4;
  r->has_half = 0;
  r->half = 0;
}

void ds_rng_init_named(ds_rng *r, uint64_t seed, uint64_t run_index, const char *source) {
  ds_rng_init(r, seed, run_index, ds_rng_source_id(source));
}

/* The next block of four outputs. Inlined into the samplers' loops (the
** Philox rounds are ~150 instructions a block; a call and the buffer
** bookkeeping were another ~15 a draw). */
static inline __attribute__((always_inline)) void refill(ds_rng *r) {
  philox4x64_ctr_t c = { { r->ctr[0], r->ctr[1], r->ctr[2], r->ctr[3] } };
  philox4x64_key_t k = { { r->key[0], r->key[1] } };
  philox4x64_ctr_t o = philox4x64(c, k);
  for (int i = 0; i < 4; i++) r->out[i] = o.v[i];
  r->ctr[2]++;
  r->used = 0;
}

static inline __attribute__((always_inline)) uint64_t next_u64(ds_rng *r) {
  if (r->used == 4) refill(r);
  return r->out[r->used++];
}

uint64_t ds_rng_u64(ds_rng *r) { return next_u64(r); }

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

/* ---------------------------------------------------------------- ziggurat */

/* 256 layers of equal area V under f(x) = exp(−x²/2): the base layer (the
** rectangle [0, r] × [0, f(r)] and the tail beyond r) and 255 rectangles
** stacked on it. r and V are the pair for which the top layer closes at
** x = 0 (NumPy's ziggurat constants; tests/c/test_rng.c checks that the
** recursion below closes). A draw is 32 bits: 8 pick the layer i, 1 the
** sign, 23 the abscissa j. */
#define ZIG_R 3.6541528853610088
#define ZIG_V 4.92867323399e-3
#define ZIG_SCALE 0x1p23                 /* abscissa steps per layer width */
static uint32_t zig_k[256];   /* accept the 23-bit abscissa j of layer i at once when j < zig_k[i] */
static uint32_t zig_ks[512];  /* zig_k[i] at i and 256 + i: indexed by the layer and sign bits together, as zig_ws */
static double zig_w[256];     /* x = j · zig_w[i] */
static double zig_ws[512];    /* zig_w[i] at i, −zig_w[i] at 256 + i: the sign bit above the layer's picks it (no branch) */
static double zig_f[256];     /* f at the layer's right edge x_i */
static pthread_once_t zig_once = PTHREAD_ONCE_INIT;

/* Marsaglia & Tsang's zigset for 256 layers and 23-bit abscissae: from the
** base layer up, x_{i−1} solves f(x_{i−1}) = f(x_i) + V / x_i. */
static void zig_init(void) {
  const double m1 = ZIG_SCALE;
  double dn = ZIG_R, tn = dn;
  const double q = ZIG_V / exp(-0.5 * dn * dn);
  zig_k[0] = (uint32_t)((dn / q) * m1);
  zig_k[1] = 0;
  zig_w[0] = q / m1;
  zig_w[255] = dn / m1;
  zig_f[0] = 1;
  zig_f[255] = exp(-0.5 * dn * dn);
  for (int i = 254; i >= 1; i--) {
    dn = sqrt(-2 * log(ZIG_V / dn + exp(-0.5 * dn * dn)));
    zig_k[i + 1] = (uint32_t)((dn / tn) * m1);
    tn = dn;
    zig_f[i] = exp(-0.5 * dn * dn);
    zig_w[i] = dn / m1;
  }
  for (int i = 0; i < 256; i++) {
    zig_ws[i] = zig_w[i], zig_ws[256 + i] = -zig_w[i];
    zig_ks[i] = zig_ks[256 + i] = zig_k[i];
  }
}

double ds_rng_ziggurat_top_area(void) {
  int rc = pthread_once(&zig_once, zig_init);
  assert(rc == 0);
  (void)rc;
  return zig_w[1] * ZIG_SCALE * (1 - zig_f[1]);
}

/* The auxiliary stream of the ziggurat's rejections (rng.h): counters
** (run index, 0, aux_block, 1), never those of the main outputs. */
static uint64_t aux_u64(ds_rng *r) {
  if (r->aux_used == 4) {
    philox4x64_ctr_t c = { { r->ctr[0], r->ctr[1], r->aux_block, 1 } };
    philox4x64_key_t k = { { r->key[0], r->key[1] } };
    philox4x64_ctr_t o = philox4x64(c, k);
    for (int i = 0; i < 4; i++) r->aux_out[i] = o.v[i];
    r->aux_block++;
    r->aux_used = 0;
  }
  return r->aux_out[r->aux_used++];
}

static double aux_uniform(ds_rng *r) { return ((double)(aux_u64(r) >> 11) + 0.5) * (1.0 / 9007199254740992.0); }

/* A draw that fell outside its layer's inner rectangle (1.2 % of them):
** the tail (layer 0) or a wedge, by exact rejection; retries with new
** draws (the low 32 bits of an auxiliary output) until one is accepted. */
static double zig_slow(ds_rng *r, uint32_t u) {
  for (;;) {
    const int i = (int)(u & 0xff);
    const int negative = (int)((u >> 8) & 1);
    const uint32_t j = u >> 9;
    double x = (double)(int32_t)j * zig_w[i];
    if (j < zig_k[i]) return negative ? -x : x;   /* a retry's draw inside its rectangle */
    if (i == 0) {
      /* the tail beyond r: x = r + E1/r accepted when 2 E2 > (E1/r)², E exponential */
      for (;;) {
        double xx = -log(aux_uniform(r)) / ZIG_R, yy = -log(aux_uniform(r));
        if (yy + yy > xx * xx) return negative ? -(ZIG_R + xx) : ZIG_R + xx;
      }
    }
    /* the wedge: y uniform between f(x_i) and f(x_{i−1}) */
    if (zig_f[i] + aux_uniform(r) * (zig_f[i - 1] - zig_f[i]) < exp(-0.5 * x * x)) return negative ? -x : x;
    u = (uint32_t)aux_u64(r);
  }
}

/* One normal from the 32-bit draw u. */
static inline __attribute__((always_inline)) double zig_one(ds_rng *r, uint32_t u) {
  const uint32_t j = u >> 9, ls = u & 0x1ff;   /* the abscissa; the layer and sign bits */
  /* j < 2^23: the signed conversion is exact (and one instruction); the
  ** sign by the table (j · (−w) is −(j · w) exactly), where a branch on a
  ** random bit would be mispredicted every other draw */
  if (__builtin_expect(j < zig_ks[ls], 1)) return (double)(int32_t)j * zig_ws[ls];
  return zig_slow(r, u);
}

/* Compiled twice, for processors with BMI2 and for the baseline, the one
** to run picked at load time: BMI2's mulx takes the Philox rounds' 64×64 →
** 128-bit products into any registers (the baseline's mul ties them to
** rax:rdx, and the rounds then shuffle their four words through it). The
** integer arithmetic is exact either way: the same bits. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define ZIG_HOT __attribute__((target_clones("bmi2", "default")))
#else
#define ZIG_HOT
#endif

ZIG_HOT void ds_rng_normals(ds_rng *r, double *out, size_t n) {
  int rc = pthread_once(&zig_once, zig_init);
  assert(rc == 0);
  (void)rc;
  size_t k = 0;
  /* the half an odd piece left, what is left of the current block, then
  ** whole blocks as Philox gives them (the buffer is not touched: it stays
  ** consumed), then a last partial block through the buffer: draw by draw,
  ** the same sequence */
  if (k < n && r->has_half) out[k++] = zig_one(r, r->half), r->has_half = 0;
  while (k < n && r->used < 4) {
    const uint64_t o = r->out[r->used++];
    out[k++] = zig_one(r, (uint32_t)o);
    if (k < n) out[k++] = zig_one(r, (uint32_t)(o >> 32));
    else r->half = (uint32_t)(o >> 32), r->has_half = 1;
  }
  const philox4x64_key_t kk = { { r->key[0], r->key[1] } };
  for (; n - k >= 8; k += 8) {
    philox4x64_ctr_t c = { { r->ctr[0], r->ctr[1], r->ctr[2], r->ctr[3] } };
    philox4x64_ctr_t o = philox4x64(c, kk);
    r->ctr[2]++;
    for (int q = 0; q < 4; q++) {
      out[k + 2 * q] = zig_one(r, (uint32_t)o.v[q]);
      out[k + 2 * q + 1] = zig_one(r, (uint32_t)(o.v[q] >> 32));
    }
  }
  while (k < n) {
    const uint64_t o = next_u64(r);
    out[k++] = zig_one(r, (uint32_t)o);
    if (k < n) out[k++] = zig_one(r, (uint32_t)(o >> 32));
    else r->half = (uint32_t)(o >> 32), r->has_half = 1;
  }
}
