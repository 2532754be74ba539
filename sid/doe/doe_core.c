/*
** doe_core.c — the design object (doe.h): allocation, coding, responses,
** names, and doe_finish(), which every generator ends with: replicates,
** natural values, blocks and the seeded run-order shuffle.
*/
#include <assert.h>
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "doe.h"
#include "doe_internal.h"
#include "doe_rng.h"


static const char *const type_names[] = {
  "full_factorial", "fractional_factorial", "plackett_burman", "central_composite",
  "box_behnken", "latin_hypercube", "d_optimal", "external", NULL
};

const char *doe_type_name(doe_type t) {
  return (unsigned)t <= DOE_EXTERNAL ? type_names[t] : "unknown";
}

int doe_type_from_name(const char *s, doe_type *t) {
  for (int i = 0; type_names[i]; i++)
    if (strcmp(s, type_names[i]) == 0) {
      *t = (doe_type)i;
      return 1;
    }
  return 0;
}

char doe_letter(size_t i) {
  return i < DOE_MAX_LETTERS ? DOE_LETTERS[i] : '?';
}

void doe_common_defaults(doe_common *c) {
  c->seed = 1;
  c->randomize = 1;
  c->center = 0;
  c->blocks = 1;
  c->replicates = 1;
}

void doe_free(doe_design *d) {
  if (!d) return;
  free(d->factors);
  free(d->x);
  free(d->coded);
  free(d->run_order);
  free(d->std_order);
  free(d->block);
  free(d->pt_type);
  free(d->resp_name);
  free(d->resp);
  free(d->generators);
  free(d);
}

doe_design *doe_alloc(size_t k, size_t n, const doe_factor *factors) {
  doe_design *d = calloc(1, sizeof *d);
  if (!d) return NULL;
  d->k = k;
  d->n = n;
  d->alpha = NAN;
  d->nblocks = 1;
  d->replicates = 1;
  size_t nk = (n ? n : 1) * (k ? k : 1), nn = n ? n : 1;
  d->factors = calloc(k ? k : 1, sizeof *d->factors);
  d->x = calloc(nk, sizeof *d->x);
  d->coded = calloc(nk, sizeof *d->coded);
  d->run_order = calloc(nn, sizeof(int));
  d->std_order = calloc(nn, sizeof(int));
  d->block = calloc(nn, sizeof(int));
  d->pt_type = calloc(nn, sizeof(int));
  if (!d->factors || !d->x || !d->coded || !d->run_order || !d->std_order || !d->block || !d->pt_type) {
    doe_free(d);
    return NULL;
  }
  if (factors) memcpy(d->factors, factors, k * sizeof *factors);
  return d;
}

doe_design *doe_copy(const doe_design *s) {
  doe_design *d = doe_alloc(s->k, s->n, s->factors);
  if (!d) return NULL;
  double *x = d->x, *coded = d->coded;
  int *ro = d->run_order, *so = d->std_order, *bl = d->block, *pt = d->pt_type;
  doe_factor *f = d->factors;
  *d = *s;
  d->x = x, d->coded = coded, d->run_order = ro, d->std_order = so, d->block = bl, d->pt_type = pt;
  d->factors = f;
  d->resp = NULL, d->resp_name = NULL, d->nresp = 0, d->generators = NULL, d->ngen = 0;
  memcpy(x, s->x, s->n * s->k * sizeof *x);
  memcpy(coded, s->coded, s->n * s->k * sizeof *coded);
  memcpy(ro, s->run_order, s->n * sizeof *ro);
  memcpy(so, s->std_order, s->n * sizeof *so);
  memcpy(bl, s->block, s->n * sizeof *bl);
  memcpy(pt, s->pt_type, s->n * sizeof *pt);
  for (size_t j = 0; j < s->nresp; j++)
    if (doe_add_response(d, s->resp_name[j], s->resp + j * s->n, NULL) != DS_OK) {
      doe_free(d);
      return NULL;
    }
  if (s->ngen) {
    d->generators = malloc(s->ngen * sizeof *d->generators);
    if (!d->generators) {
      doe_free(d);
      return NULL;
    }
    memcpy(d->generators, s->generators, s->ngen * sizeof *d->generators);
    d->ngen = s->ngen;
  }
  return d;
}

double doe_to_coded(const doe_factor *f, double x) {
  double mid = 0.5 * (f->low + f->high), half = 0.5 * (f->high - f->low);
  return (x - mid) / half;
}

double doe_to_natural(const doe_factor *f, double coded) {
  /* The ends and the centre are returned as the user wrote them (low, high,
  ** their midpoint) rather than mid + coded * half, which can land an ulp
  ** away: a design file then holds the numbers the user expects. */
  if (coded == -1.0) return f->low;
  if (coded == 1.0) return f->high;
  if (coded == 0.0) return 0.5 * (f->low + f->high);
  return 0.5 * (f->low + f->high) + coded * 0.5 * (f->high - f->low);
}

int doe_find_response(const doe_design *d, const char *name) {
  for (size_t j = 0; j < d->nresp; j++)
    if (strcmp(d->resp_name[j], name) == 0) return (int)j;
  return -1;
}

int doe_find_factor(const doe_design *d, const char *name) {
  for (size_t j = 0; j < d->k; j++)
    if (strcmp(d->factors[j].name, name) == 0) return (int)j;
  return -1;
}

/* A column name must survive the CSV header unquoted and be usable as a Lua
** field: letters, digits, '_' and '.', not starting with a digit. */
static int valid_name(const char *s) {
  if (!*s || isdigit((unsigned char)*s)) return 0;
  for (; *s; s++)
    if (!isalnum((unsigned char)*s) && *s != '_' && *s != '.') return 0;
  return 1;
}

static int reserved_name(const char *s) {
  static const char *const r[] = { "run_order", "std_order", "block", "pt_type", "coded", NULL };
  for (int i = 0; r[i]; i++)
    if (strcmp(s, r[i]) == 0) return 1;
  return 0;
}

int doe_valid_name(const char *s) {
  return strlen(s) < DOE_NAME_MAX && valid_name(s) && !reserved_name(s);
}

ds_status doe_add_response(doe_design *d, const char *name, const double *values, ds_error *err) {
  assert(d && name && values);
  if (strlen(name) >= DOE_NAME_MAX || !valid_name(name))
    return ds_fail(err, DS_EINVAL, "response name '%s' must be letters, digits, '_' or '.' (at most %d characters, not starting with a digit)",
                   name, DOE_NAME_MAX - 1);
  if (reserved_name(name) || doe_find_factor(d, name) >= 0)
    return ds_fail(err, DS_EINVAL, "response name '%s' is already a factor or a design column", name);
  int j = doe_find_response(d, name);
  if (j < 0) {
    double *r = realloc(d->resp, (d->nresp + 1) * (d->n ? d->n : 1) * sizeof *r);
    if (!r) return ds_fail(err, DS_ENOMEM, "out of memory adding response '%s'", name);
    d->resp = r;
    char (*nm)[DOE_NAME_MAX] = realloc(d->resp_name, (d->nresp + 1) * sizeof *nm);
    if (!nm) return ds_fail(err, DS_ENOMEM, "out of memory adding response '%s'", name);
    d->resp_name = nm;
    j = (int)d->nresp++;
    snprintf(d->resp_name[j], DOE_NAME_MAX, "%s", name);
  }
  memcpy(d->resp + (size_t)j * d->n, values, d->n * sizeof *values);
  return DS_OK;
}

ds_status doe_check_factors(const doe_factor *f, size_t k, const char *what, ds_error *err) {
  if (k == 0) return ds_fail(err, DS_EINVAL, "%s needs at least one factor", what);
  if (k > DOE_MAX_FACTORS) return ds_fail(err, DS_EINVAL, "%s: at most %d factors (got %zu)", what, DOE_MAX_FACTORS, k);
  for (size_t i = 0; i < k; i++) {
    if (!valid_name(f[i].name))
      return ds_fail(err, DS_EINVAL, "%s: factor name '%s' must be letters, digits, '_' or '.', not starting with a digit",
                     what, f[i].name);
    if (reserved_name(f[i].name))
      return ds_fail(err, DS_EINVAL, "%s: factor name '%s' is a design column name", what, f[i].name);
    for (size_t j = 0; j < i; j++)
      if (strcmp(f[i].name, f[j].name) == 0)
        return ds_fail(err, DS_EINVAL, "%s: factor '%s' appears twice", what, f[i].name);
    if (!isfinite(f[i].low) || !isfinite(f[i].high) || !(f[i].low < f[i].high))
      return ds_fail(err, DS_EINVAL, "%s: factor '%s' needs finite low < high (got %g, %g)", what, f[i].name,
                     f[i].low, f[i].high);
  }
  return DS_OK;
}

ds_status doe_set_generators(doe_design *d, const char *const *g, size_t n, ds_error *err) {
  if (n == 0) return DS_OK;
  char (*gen)[DOE_GEN_MAX] = realloc(d->generators, (d->ngen + n) * sizeof *gen);
  if (!gen) return ds_fail(err, DS_ENOMEM, "out of memory");
  d->generators = gen;
  for (size_t i = 0; i < n; i++) snprintf(d->generators[d->ngen + i], DOE_GEN_MAX, "%s", g[i]);
  d->ngen += n;
  return DS_OK;
}

void doe_two_level_rows(size_t k, double *rows) {
  size_t n = (size_t)1 << k;
  for (size_t r = 0; r < n; r++)
    for (size_t j = 0; j < k; j++) rows[r * k + j] = (r >> j) & 1 ? 1.0 : -1.0;
}

ds_status doe_finish(doe_type type, const doe_factor *f, size_t k, const double *coded,
                     const double *natural, const int *pt_type, const int *block, size_t n0,
                     const doe_common *c, doe_design **out, ds_error *err) {
  assert(f && coded && out);
  size_t reps = c->replicates ? c->replicates : 1;
  size_t n = n0 * reps;
  doe_design *d = doe_alloc(k, n, f);
  size_t *perm = malloc((n ? n : 1) * sizeof *perm);
  if (!d || !perm) {
    doe_free(d);
    free(perm);
    return ds_fail(err, DS_ENOMEM, "out of memory for a %zu-run design", n);
  }
  d->type = type;
  d->seed = c->seed;
  d->randomized = c->randomize;
  d->center = c->center;
  d->replicates = reps;
  int maxblock = 1;
  for (size_t i = 0; i < n0; i++)
    if (block && block[i] > maxblock) maxblock = block[i];
  d->nblocks = (size_t)maxblock;

  /* Standard order: replicate r of base row i has std_order r*n0 + i + 1. */
  for (size_t s = 0; s < n; s++) perm[s] = s;
  if (c->randomize) {
    doe_rng rng;
    doe_rng_init(&rng, c->seed, "doe.run_order", 0);
    /* Fisher–Yates within each block: blocks run in sequence, the order of
    ** the runs inside a block is random. Sort by block first (stable). */
    size_t w = 0;
    for (int b = 1; b <= maxblock; b++) {
      size_t start = w;
      for (size_t s = 0; s < n; s++) {
        int bs = block ? block[s % n0] : 1;
        if (bs == b) perm[w++] = s;
      }
      for (size_t i = w - start; i > 1; i--) {
        size_t j = doe_rng_below(&rng, i);
        size_t t = perm[start + i - 1];
        perm[start + i - 1] = perm[start + j];
        perm[start + j] = t;
      }
    }
  } else if (block) {
    size_t w = 0;
    for (int b = 1; b <= maxblock; b++)
      for (size_t s = 0; s < n; s++)
        if (block[s % n0] == b) perm[w++] = s;
  }
  for (size_t r = 0; r < n; r++) {
    size_t s = perm[r], base = s % n0;
    d->run_order[r] = (int)(r + 1);
    d->std_order[r] = (int)(s + 1);
    d->block[r] = block ? block[base] : 1;
    d->pt_type[r] = pt_type ? pt_type[base] : DOE_PT_CORNER;
    for (size_t j = 0; j < k; j++) {
      double cv = coded[base * k + j];
      d->coded[r * k + j] = cv;
      d->x[r * k + j] = natural ? natural[base * k + j] : doe_to_natural(&f[j], cv);
    }
  }
  free(perm);
  *out = d;
  return DS_OK;
}

ds_status doe_run_points(const doe_design *d, size_t replicates, double **values, size_t *runs,
                         ds_error *err) {
  assert(d && values && runs);
  if (replicates == 0) replicates = 1;
  if (d->n == 0 || d->k == 0) return ds_fail(err, DS_EINVAL, "the design has no runs");
  if (d->n > SIZE_MAX / replicates / d->k / sizeof(double)) return ds_fail(err, DS_EINVAL, "too many runs");
  size_t n = d->n * replicates;
  double *v = malloc(n * d->k * sizeof *v);
  if (!v) return ds_fail(err, DS_ENOMEM, "out of memory for %zu design points", n);
  for (size_t i = 0; i < d->n; i++)
    for (size_t r = 0; r < replicates; r++) memcpy(v + (i * replicates + r) * d->k, d->x + i * d->k, d->k * sizeof *v);
  *values = v;
  *runs = n;
  return DS_OK;
}

doe_design *doe_expand_replicates(const doe_design *s, size_t replicates) {
  assert(s);
  if (replicates == 0) replicates = 1;
  size_t n = s->n * replicates;
  doe_design *d = doe_alloc(s->k, n, s->factors);
  if (!d) return NULL;
  double *x = d->x, *coded = d->coded;
  int *ro = d->run_order, *so = d->std_order, *bl = d->block, *pt = d->pt_type;
  doe_factor *f = d->factors;
  *d = *s;   /* provenance; the arrays are replaced below */
  d->x = x, d->coded = coded, d->run_order = ro, d->std_order = so, d->block = bl, d->pt_type = pt, d->factors = f;
  d->n = n;
  d->resp = NULL, d->resp_name = NULL, d->nresp = 0, d->generators = NULL, d->ngen = 0;
  d->replicates = s->replicates * replicates;
  int maxstd = 0;
  for (size_t i = 0; i < s->n; i++)
    if (s->std_order[i] > maxstd) maxstd = s->std_order[i];
  double *col = malloc((n ? n : 1) * sizeof *col);
  int ok = col != NULL;
  for (size_t i = 0; i < s->n; i++)
    for (size_t r = 0; r < replicates; r++) {
      size_t q = i * replicates + r;
      memcpy(x + q * s->k, s->x + i * s->k, s->k * sizeof *x);
      memcpy(coded + q * s->k, s->coded + i * s->k, s->k * sizeof *coded);
      ro[q] = (int)q + 1;
      so[q] = (int)r * maxstd + s->std_order[i];
      bl[q] = s->block[i];
      pt[q] = s->pt_type[i];
    }
  for (size_t j = 0; ok && j < s->nresp; j++) {
    for (size_t q = 0; q < n; q++) col[q] = s->resp[j * s->n + q / replicates];
    ok = doe_add_response(d, s->resp_name[j], col, NULL) == DS_OK;
  }
  if (ok && s->ngen) {
    const char *g[64];
    for (size_t i = 0; i < s->ngen && i < 64; i++) g[i] = s->generators[i];
    ok = doe_set_generators(d, g, s->ngen < 64 ? s->ngen : 64, NULL) == DS_OK;
  }
  free(col);
  if (!ok) {
    doe_free(d);
    return NULL;
  }
  return d;
}
