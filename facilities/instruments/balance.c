/*
** balance.c — full-scale defaults and reading corruption of the strain-gauge
** balance (balance.h).
*/
#include "balance.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sensors.h"

const char *const ds_balance_components[6] = { "FX", "FY", "FZ", "MX", "MY", "MZ" };

void ds_balance_default_full_scale(const ds_body *b, double qbar_nominal, double fs[6]) {
  assert(b && fs);
  const double g = 9.80665;
  double qS = qbar_nominal * b->area_m2, c = b->diameter_m, mg = b->mass_kg * g;
  for (int i = 0; i < 3; i++) {
    fs[i] = 1.5 * qS + 2 * mg;
    fs[3 + i] = 0.1 * qS * c + 0.25 * mg * c;
  }
}

void ds_balance_draw_errors(const ds_noise_set *ns, const double fs[6], uint64_t seed,
                            uint64_t run_index, const char *record_tag, ds_balance_errors *e) {
  memset(e, 0, sizeof *e);
  ds_rng r;
  if (ds_noise_find(ns, "balance_bias")) {
    ds_rng_init_named(&r, seed, run_index, "balance_bias");
    for (int i = 0; i < 6; i++) e->bias[i] = ds_noise_magnitude(ns, "balance_bias", fs[i]) * ds_rng_normal(&r);
  }
  if (ds_noise_find(ns, "balance_drift")) {
    char name[64];
    snprintf(name, sizeof name, "balance_drift:%s", record_tag);
    ds_rng_init_named(&r, seed, run_index, name);
    for (int i = 0; i < 6; i++)
      e->drift_rate[i] = ds_noise_magnitude(ns, "balance_drift", fs[i]) * ds_rng_normal(&r);
  }
  const ds_noise_source *ix = ds_noise_find(ns, "balance_interaction");
  if (ix) {
    double s = ix->scale * ix->sigma;
    ds_rng_init_named(&r, seed, run_index, "balance_interaction");
    for (int i = 0; i < 6; i++)
      for (int j = 0; j < 6; j++) e->E[i][j] = s * ds_rng_normal(&r);
    e->has_interaction = s > 0;
  }
}

/* Compiled for AVX2 and for the baseline, the one to run picked at load
** time: the four-sample vectors are one register there and two here. No
** fused multiply-add in either (AVX2 does not enable it): the same bits. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define BAL_HOT __attribute__((target_clones("avx2", "default")))
#else
#define BAL_HOT
#endif
typedef double v4d __attribute__((vector_size(32)));

BAL_HOT void ds_balance_corrupt(const ds_noise_set *ns, const double fs[6], const ds_balance_errors *e,
                        ds_rng *white, const double *t, size_t n, const double *const src[6], double *ch[6]) {
  double sig[6];
  for (int i = 0; i < 6; i++) sig[i] = ds_noise_magnitude(ns, "balance", fs[i]);
  if (e->has_interaction) {
    /* the interaction mixes the components sample by sample (in place:
    ** each sample's six loads read before any is written) */
    for (size_t k = 0; k < n; k++) {
      double x[6], y[6];
      for (int i = 0; i < 6; i++) x[i] = src[i][k];
      for (int i = 0; i < 6; i++) {
        y[i] = x[i];
        /* E is in full-scale units: a load of one FS on component j leaks
        ** E_ij FS_i into component i. */
        for (int j = 0; j < 6; j++) y[i] += e->E[i][j] * fs[i] * x[j] / fs[j];
        y[i] += e->bias[i] + e->drift_rate[i] * (t[k] - t[0]);
      }
      for (int i = 0; i < 6; i++) ch[i][k] = y[i];
    }
  }
  /* The white noise by the ziggurat (rng.h), component by component (the
  ** components with noise in order, each its n samples: normals
  ** [slot·n, (slot + 1)·n) of the stream), a block at a time; four samples
  ** at a time in vector registers, the same operations on each. */
  enum { BLOCK = 512 };
  double z[BLOCK];
  for (int i = 0; i < 6; i++) {
    double *c = ch[i];
    const double s = sig[i];
    if (e->has_interaction) {   /* c holds the mixed loads with bias and drift */
      if (!(s > 0)) {
        for (size_t k = 0; k < n; k++) c[k] = c[k] + 0;
        continue;
      }
      for (size_t k0 = 0; k0 < n; k0 += BLOCK) {
        const size_t m = n - k0 < BLOCK ? n - k0 : BLOCK;
        ds_rng_normals(white, z, m);
        for (size_t k = 0; k < m; k++) c[k0 + k] = c[k0 + k] + s * z[k];
      }
      continue;
    }
    const double *x = src[i];
    const double bias = e->bias[i], drift = e->drift_rate[i];
    if (!(s > 0)) {
      for (size_t k = 0; k < n; k++) c[k] = (x[k] + (bias + drift * (t[k] - t[0]))) + 0;
      continue;
    }
    const double t0 = t[0];
    for (size_t k0 = 0; k0 < n; k0 += BLOCK) {
      const size_t m = n - k0 < BLOCK ? n - k0 : BLOCK;
      ds_rng_normals(white, z, m);
      size_t k = 0;
      for (; k + 4 <= m; k += 4) {
        v4d xv, tv, zv, out;
        memcpy(&xv, x + k0 + k, sizeof xv);
        memcpy(&tv, t + k0 + k, sizeof tv);
        memcpy(&zv, z + k, sizeof zv);
        out = (xv + (bias + drift * (tv - t0))) + s * zv;
        memcpy(c + k0 + k, &out, sizeof out);
      }
      for (; k < m; k++) c[k0 + k] = (x[k0 + k] + (bias + drift * (t[k0 + k] - t0))) + s * z[k];
    }
  }
}
