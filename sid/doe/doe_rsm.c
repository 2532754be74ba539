/*
** doe_rsm.c — second-order (response-surface) designs (doe.h): central
** composite designs (circumscribed, inscribed, face-centred; rotatable,
** orthogonal or given alpha; full or fractional core; centre points; blocks)
** and Box–Behnken designs for 3 to 7 factors from Box & Behnken (1960).
*/
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "doe.h"
#include "doe_internal.h"

ds_status doe_central_composite(const doe_factor *f, size_t k, const doe_ccd_options *o,
                                const doe_common *c, doe_design **out, ds_error *err) {
  assert(f && out);
  ds_status st = doe_check_factors(f, k, "central composite", err);
  if (st) return st;
  if (k < 2) return ds_fail(err, DS_EINVAL, "a central composite design needs at least 2 factors (got %zu)", k);
  if (k > 20) return ds_fail(err, DS_EINVAL, "central composite designs here cover up to 20 factors (got %zu)", k);
  /* --- the two-level core */
  double *core = NULL;
  size_t F = 0, p = 0, m = k;
  char gstr[32][DOE_GEN_MAX];
  uint32_t colmask[32];
  if (o->ngen || o->core_resolution > 0) {
    st = doe_fraction_core(k, o->generators, o->ngen, o->core_resolution, &core, &F, gstr, &p, colmask, &m, err);
    if (st) return ds_error_prefix(err, "central composite core: ");
    if (p > 0 && o->core_resolution == 0) {
      /* A core below resolution V aliases two-factor interactions with each
      ** other, which a quadratic model cannot then separate. */
      doe_word gw[32], words[1024];
      for (size_t i = 0; i < p && o->ngen; i++) doe_parse_generator(gstr[i], k, &gw[i], NULL);
      if (p <= 10) {
        doe_defining_relation(gw, p, words);
        int res = doe_resolution(words, ((size_t)1 << p) - 1);
        if (res < 5) {
          free(core);
          return ds_fail(err, DS_EINVAL, "central composite core of resolution %d aliases two-factor interactions; use generators giving resolution V or more", res);
        }
      }
    }
  } else {
    F = (size_t)1 << k;
    core = malloc(F * k * sizeof *core);
    if (!core) return ds_fail(err, DS_ENOMEM, "out of memory");
    doe_two_level_rows(k, core);
    for (size_t j = 0; j < k; j++) colmask[j] = (uint32_t)1 << j;
  }
  /* --- blocks: 1; 2 (core | axial); 1 + 2^j (core split in 2^j blocks | axial) */
  size_t blocks = c->blocks ? c->blocks : 1, core_blocks = 1;
  if (blocks > 1) {
    core_blocks = blocks - 1;
    if (core_blocks & (core_blocks - 1) || core_blocks > 8) {
      free(core);
      return ds_fail(err, DS_EINVAL, "a central composite design has 1, 2, 3, 5 or 9 blocks (axial block plus 1, 2, 4 or 8 core blocks; got %zu)", blocks);
    }
  }
  size_t nc0 = c->center * core_blocks;                 /* centre points with the core */
  size_t na0 = blocks > 1 ? (o->axial_center ? o->axial_center : c->center) : 0;
  size_t n0 = blocks > 1 ? nc0 + na0 : c->center;        /* all centre points */
  size_t N = F + 2 * k + n0;
  /* --- alpha */
  double alpha = 1.0;
  switch (o->alpha_kind) {
    case DOE_ALPHA_ROTATABLE: alpha = pow((double)F, 0.25); break;
    case DOE_ALPHA_FACE: alpha = 1.0; break;
    case DOE_ALPHA_ORTHOGONAL:
      if (blocks > 1)
        /* Orthogonal blocking: the block effects are orthogonal to the model
        ** when the axial block carries the share sum(x_i^2) it would have in
        ** proportion to its size (Box & Hunter 1957). */
        alpha = sqrt((double)F * (double)(2 * k + na0) / (2.0 * (double)(F + nc0)));
      else
        /* Orthogonal quadratic columns: centred x_i^2 and x_j^2 orthogonal
        ** when (F + 2 alpha^2)^2 = F N. */
        alpha = sqrt((sqrt((double)F * (double)N) - (double)F) / 2.0);
      break;
    case DOE_ALPHA_VALUE: alpha = o->alpha; break;
  }
  if (!(alpha > 0) || !isfinite(alpha)) {
    free(core);
    return ds_fail(err, DS_EINVAL, "central composite: alpha must be positive (got %g)", alpha);
  }
  if (o->inscribed && alpha < 1.0) {
    free(core);
    return ds_fail(err, DS_EINVAL, "an inscribed central composite design needs alpha >= 1 (got %g)", alpha);
  }
  double scale = o->inscribed ? 1.0 / alpha : 1.0;
  double *rows = calloc(N * k, sizeof *rows);
  int *pt = malloc(N * sizeof *pt), *bl = malloc(N * sizeof *bl), *core_bl = malloc(F * sizeof *core_bl);
  char bgen[4][DOE_GEN_MAX];
  size_t nbg = 0;
  if (!rows || !pt || !bl || !core_bl) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto done;
  }
  for (size_t r = 0; r < F; r++) core_bl[r] = 1;
  if (core_blocks > 1) {
    st = doe_two_level_blocks(k, m, colmask, core_blocks, core_bl, bgen, err);
    if (st) {
      ds_error_prefix(err, "central composite core: ");
      goto done;
    }
    while (((size_t)1 << nbg) < core_blocks) nbg++;
  }
  size_t r = 0;
  /* Standard order: core, core-block centres, axial, axial centres when
  ** blocked; core, axial, centres when not. */
  for (size_t i = 0; i < F; i++, r++) {
    for (size_t j = 0; j < k; j++) rows[r * k + j] = core[i * k + j] * scale;
    pt[r] = DOE_PT_CORNER;
    bl[r] = core_bl[i];
  }
  if (blocks > 1)
    for (size_t i = 0; i < nc0; i++, r++) pt[r] = DOE_PT_CENTER, bl[r] = (int)(i / c->center) + 1;
  for (size_t j = 0; j < k; j++)
    for (int s = -1; s <= 1; s += 2, r++) {
      rows[r * k + j] = o->inscribed ? (double)s : s * alpha;   /* exactly +-1 when inscribed */
      pt[r] = DOE_PT_AXIAL;
      bl[r] = blocks > 1 ? (int)blocks : 1;
    }
  size_t rest = blocks > 1 ? na0 : c->center;
  for (size_t i = 0; i < rest; i++, r++) pt[r] = DOE_PT_CENTER, bl[r] = blocks > 1 ? (int)blocks : 1;
  st = doe_finish(DOE_CENTRAL_COMPOSITE, f, k, rows, NULL, pt, bl, r, c, out, err);
  if (st == DS_OK) {
    (*out)->alpha = alpha;
    (*out)->inscribed = o->inscribed;
    const char *g[40];
    for (size_t i = 0; i < p; i++) g[i] = gstr[i];
    for (size_t i = 0; i < nbg; i++) g[p + i] = bgen[i];
    st = doe_set_generators(*out, g, p + nbg, err);
    if (st) doe_free(*out), *out = NULL;
  }
done:
  free(core), free(rows), free(pt), free(bl), free(core_bl);
  return st;
}

/* Box & Behnken (1960): for 3 to 5 factors every pair of factors runs a 2^2
** factorial with the others at their centre; for 6 and 7 factors the
** published designs use the triples below, each a 2^3 factorial (7 factors:
** the balanced incomplete block design in which every pair meets once). */
static const int bb6[6][3] = { { 0, 1, 3 }, { 1, 2, 4 }, { 2, 3, 5 }, { 0, 3, 4 }, { 1, 4, 5 }, { 0, 2, 5 } };
static const int bb7[7][3] = { { 3, 4, 5 }, { 0, 5, 6 }, { 1, 4, 6 }, { 0, 1, 3 }, { 2, 3, 6 }, { 0, 2, 4 }, { 1, 2, 5 } };
/* Four factors in three orthogonal blocks: pairs (AB, CD), (AD, BC), (AC, BD). */
static const int bb4_blocked[6][2] = { { 0, 1 }, { 2, 3 }, { 0, 3 }, { 1, 2 }, { 0, 2 }, { 1, 3 } };

ds_status doe_box_behnken(const doe_factor *f, size_t k, const doe_common *c, doe_design **out,
                          ds_error *err) {
  assert(f && out);
  ds_status st = doe_check_factors(f, k, "Box-Behnken", err);
  if (st) return st;
  if (k < 3 || k > 7) return ds_fail(err, DS_EINVAL, "Box-Behnken designs are tabulated for 3 to 7 factors (got %zu)", k);
  size_t blocks = c->blocks ? c->blocks : 1;
  if (blocks > 1 && !(k == 4 && blocks == 3))
    return ds_fail(err, DS_EINVAL, "Box-Behnken blocking is available for 4 factors in 3 blocks only (got %zu factors, %zu blocks)", k, blocks);
  int groups[21][3];
  size_t ng = 0, gs = 2;
  if (k <= 5) {
    if (blocks == 3)
      for (size_t i = 0; i < 6; i++) groups[ng][0] = bb4_blocked[i][0], groups[ng][1] = bb4_blocked[i][1], ng++;
    else
      for (size_t i = 0; i < k; i++)
        for (size_t j = i + 1; j < k; j++) groups[ng][0] = (int)i, groups[ng][1] = (int)j, ng++;
  } else {
    gs = 3;
    const int (*t)[3] = k == 6 ? bb6 : bb7;
    ng = k == 6 ? 6 : 7;
    for (size_t i = 0; i < ng; i++) memcpy(groups[i], t[i], sizeof groups[i]);
  }
  size_t per = (size_t)1 << gs, nedge = ng * per, ncent = c->center * blocks, n0 = nedge + ncent;
  double *rows = calloc(n0 * k, sizeof *rows);
  int *pt = malloc(n0 * sizeof *pt), *bl = malloc(n0 * sizeof *bl);
  if (!rows || !pt || !bl) {
    free(rows), free(pt), free(bl);
    return ds_fail(err, DS_ENOMEM, "out of memory");
  }
  size_t r = 0;
  for (size_t g = 0; g < ng; g++)
    for (size_t q = 0; q < per; q++, r++) {
      for (size_t e = 0; e < gs; e++) rows[r * k + (size_t)groups[g][e]] = (q >> e) & 1 ? 1.0 : -1.0;
      pt[r] = DOE_PT_EDGE;
      bl[r] = blocks == 3 ? (int)(g / 2) + 1 : 1;
    }
  for (size_t i = 0; i < ncent; i++, r++) {
    pt[r] = DOE_PT_CENTER;
    bl[r] = blocks == 3 ? (int)(i / c->center) + 1 : 1;
  }
  st = doe_finish(DOE_BOX_BEHNKEN, f, k, rows, NULL, pt, bl, n0, c, out, err);
  free(rows), free(pt), free(bl);
  return st;
}
