/*
** doe_factorial.c — factorial designs (doe.h): full factorials (two-level
** and multi-level), two-level fractions by generators or by minimum
** aberration, their defining relation and word length pattern, blocking by
** confounding high-order interactions, and Plackett–Burman screening designs
** from the generating rows of Plackett & Burman (1946).
*/
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "doe.h"
#include "doe_internal.h"

static int popcount32(uint32_t x) { return __builtin_popcount(x); }

/* ---------------------------------------------------------------- words */

void doe_word_string(doe_word w, char *buf, size_t size) {
  size_t u = 0;
  if (size == 0) return;
  if (w.sign < 0 && u + 1 < size) buf[u++] = '-';
  for (size_t i = 0; i < 32 && u + 1 < size; i++)
    if (w.mask & ((uint32_t)1 << i)) buf[u++] = doe_letter(i);
  if (w.mask == 0 && u + 1 < size) buf[u++] = 'I';
  buf[u] = '\0';
}

static int letter_index(char ch, size_t k) {
  const char *p = strchr(DOE_LETTERS, ch >= 'a' && ch <= 'z' ? ch - 'a' + 'A' : ch);
  if (!p || !*p) return -1;
  size_t i = (size_t)(p - DOE_LETTERS);
  return i < k ? (int)i : -1;
}

/* "D=ABC", "D = -ABC": lhs factor, rhs mask and sign. */
static ds_status parse_gen(const char *g, size_t k, int *lhs, uint32_t *rhs, int *sign, ds_error *err) {
  const char *p = g;
  while (*p == ' ') p++;
  int l = letter_index(*p, k);
  if (l < 0)
    return ds_fail(err, DS_EINVAL, "generator '%s': '%c' is not one of the %zu factor letters %.*s", g, *p ? *p : ' ',
                   k, (int)(k < DOE_MAX_LETTERS ? k : DOE_MAX_LETTERS), DOE_LETTERS);
  p++;
  while (*p == ' ') p++;
  if (*p != '=') return ds_fail(err, DS_EINVAL, "generator '%s' must read like 'D=ABC'", g);
  p++;
  while (*p == ' ') p++;
  int s = 1;
  if (*p == '-' || *p == '+') {
    s = *p == '-' ? -1 : 1;
    p++;
  }
  uint32_t m = 0;
  for (; *p && *p != ' '; p++) {
    int i = letter_index(*p, k);
    if (i < 0) return ds_fail(err, DS_EINVAL, "generator '%s': '%c' is not a factor letter (factors are %.*s)", g, *p,
                              (int)(k < DOE_MAX_LETTERS ? k : DOE_MAX_LETTERS), DOE_LETTERS);
    if (m & ((uint32_t)1 << i)) return ds_fail(err, DS_EINVAL, "generator '%s' repeats '%c'", g, *p);
    m |= (uint32_t)1 << i;
  }
  while (*p == ' ') p++;
  if (*p) return ds_fail(err, DS_EINVAL, "generator '%s' must read like 'D=ABC'", g);
  if (m & ((uint32_t)1 << l)) return ds_fail(err, DS_EINVAL, "generator '%s' uses its own factor on the right", g);
  if (popcount32(m) < 2)
    return ds_fail(err, DS_EINVAL, "generator '%s' needs an interaction of at least two factors on the right (one factor would alias two main effects)", g);
  *lhs = l;
  *rhs = m;
  *sign = s;
  return DS_OK;
}

ds_status doe_parse_generator(const char *g, size_t k, doe_word *w, ds_error *err) {
  int l, s;
  uint32_t m;
  ds_status st = parse_gen(g, k, &l, &m, &s, err);
  if (st) return st;
  w->mask = m | ((uint32_t)1 << l);
  w->sign = s;
  return DS_OK;
}

void doe_defining_relation(const doe_word *gens, size_t p, doe_word *words) {
  size_t nw = ((size_t)1 << p) - 1;
  for (size_t s = 1; s <= nw; s++) {
    doe_word w = { 0, 1 };
    for (size_t i = 0; i < p; i++)
      if (s & ((size_t)1 << i)) {
        w.mask ^= gens[i].mask;
        w.sign *= gens[i].sign;
      }
    words[s - 1] = w;
  }
}

void doe_word_length_pattern(const doe_word *words, size_t nwords, size_t k, size_t *wlp) {
  for (size_t l = 0; l <= k; l++) wlp[l] = 0;
  for (size_t i = 0; i < nwords; i++) {
    size_t l = (size_t)popcount32(words[i].mask);
    if (l <= k) wlp[l]++;
  }
}

int doe_resolution(const doe_word *words, size_t nwords) {
  int r = 0;
  for (size_t i = 0; i < nwords; i++) {
    int l = popcount32(words[i].mask);
    if (r == 0 || l < r) r = l;
  }
  return r;
}

/* ------------------------------------------------- minimum aberration */

typedef struct ma_search {
  size_t k, m, p, ncand;
  int min_res;
  uint32_t *cand;
  uint32_t *xors;       /* xor of chosen candidates for each subset, 2^p */
  int *sizes;           /* subset sizes */
  size_t choice[32], best_choice[32];
  size_t wlp[33], best_wlp[33];
  int have_best;
  unsigned long long nodes, node_limit;
} ma_search;

/* -1 when a < b lexicographically over word lengths 1..k, 0 equal, 1 greater.
** Aberration compares A_3, A_4, ... in order (shorter words first). */
static int wlp_cmp(const size_t *a, const size_t *b, size_t k) {
  for (size_t l = 1; l <= k; l++) {
    if (a[l] < b[l]) return -1;
    if (a[l] > b[l]) return 1;
  }
  return 0;
}

static void ma_dfs(ma_search *s, size_t depth, size_t start) {
  if (s->nodes++ > s->node_limit) return;
  if (depth == s->p) {
    if (!s->have_best || wlp_cmp(s->wlp, s->best_wlp, s->k) < 0) {
      memcpy(s->best_wlp, s->wlp, sizeof s->wlp);
      memcpy(s->best_choice, s->choice, sizeof s->choice);
      s->have_best = 1;
    }
    return;
  }
  size_t half = (size_t)1 << depth;
  for (size_t c = start; c + (s->p - depth) <= s->ncand; c++) {
    /* The new words are the old subsets times the new generator word. Word
    ** counts only grow as generators are added, so a partial pattern already
    ** worse than the best cannot end better: prune. */
    size_t added[33] = { 0 };
    int bad = 0;
    for (size_t t = 0; t < half; t++) {
      uint32_t x = s->xors[t] ^ s->cand[c];
      int len = popcount32(x) + s->sizes[t] + 1;
      if (len < s->min_res) { bad = 1; break; }
      s->xors[half + t] = x;
      s->sizes[half + t] = s->sizes[t] + 1;
      added[len]++;
    }
    if (bad) continue;
    for (size_t l = 0; l <= s->k; l++) s->wlp[l] += added[l];
    if (!s->have_best || wlp_cmp(s->wlp, s->best_wlp, s->k) <= 0) {
      s->choice[depth] = c;
      ma_dfs(s, depth + 1, c + 1);
    }
    for (size_t l = 0; l <= s->k; l++) s->wlp[l] -= added[l];
  }
}

ds_status doe_min_aberration(size_t k, size_t m, int min_resolution, doe_word *gens, ds_error *err) {
  if (m == 0 || m > k) return ds_fail(err, DS_EINVAL, "a two-level fraction of %zu factors needs 1 to %zu base factors (got %zu)", k, k, m);
  size_t p = k - m;
  if (p == 0) return DS_OK;
  if (k > DOE_MAX_LETTERS || m > 12 || p > 24)
    return ds_fail(err, DS_EINVAL, "minimum-aberration search covers up to %d factors and 4096 runs; give generators for %zu factors in %zu runs",
                   DOE_MAX_LETTERS, k, (size_t)1 << m);
  ma_search s;
  memset(&s, 0, sizeof s);
  s.k = k;
  s.m = m;
  s.p = p;
  s.min_res = min_resolution < 3 ? 3 : min_resolution;
  /* Candidates: interactions of >= 2 base factors (shorter ones would give
  ** words shorter than 3), highest order first so that ties resolve to the
  ** textbook choices (E=ABCD before E=ABC). */
  size_t total = ((size_t)1 << m);
  s.cand = malloc(total * sizeof *s.cand);
  s.xors = malloc(((size_t)1 << p) * sizeof *s.xors);
  s.sizes = malloc(((size_t)1 << p) * sizeof *s.sizes);
  if (!s.cand || !s.xors || !s.sizes) {
    free(s.cand), free(s.xors), free(s.sizes);
    return ds_fail(err, DS_ENOMEM, "out of memory in the minimum-aberration search");
  }
  for (int w = (int)m; w >= 2; w--)
    for (size_t x = 1; x < total; x++)
      if (popcount32((uint32_t)x) == w && w + 1 >= s.min_res) s.cand[s.ncand++] = (uint32_t)x;
  s.xors[0] = 0;
  s.sizes[0] = 0;
  s.node_limit = 200000000ULL;
  if (s.ncand >= p) ma_dfs(&s, 0, 0);
  ds_status st = DS_OK;
  if (s.nodes > s.node_limit)
    st = ds_fail(err, DS_EINVAL, "minimum-aberration search for %zu factors in %zu runs is too large; give generators",
                 k, (size_t)1 << m);
  else if (!s.have_best)
    st = ds_fail(err, DS_EINVAL, "no two-level fraction of %zu factors in %zu runs has resolution %d or more", k,
                 (size_t)1 << m, s.min_res);
  else
    for (size_t i = 0; i < p; i++) {
      gens[i].mask = s.cand[s.best_choice[i]] | ((uint32_t)1 << (m + i));
      gens[i].sign = 1;
    }
  free(s.cand), free(s.xors), free(s.sizes);
  return st;
}

/* ---------------------------------------------------------------- blocks */

ds_status doe_two_level_blocks(size_t k, size_t m, const uint32_t *colmask, size_t blocks,
                               int *block, char (*gen)[DOE_GEN_MAX], ds_error *err) {
  assert(block);
  size_t b = 0;
  while (((size_t)1 << b) < blocks) b++;
  if (((size_t)1 << b) != blocks || b > 4)
    return ds_fail(err, DS_EINVAL, "blocks of a two-level design must be 1, 2, 4, 8 or 16 (got %zu)", blocks);
  if (b >= m) return ds_fail(err, DS_EINVAL, "%zu blocks need more than %zu runs", blocks, (size_t)1 << m);
  if (k > 20) return ds_fail(err, DS_EINVAL, "blocking covers up to 20 factors");
  size_t nm = (size_t)1 << m;
  /* order[g]: the lowest-order effect (set of factors) whose column is the
  ** base interaction g; blocks confounded with g confound that effect. */
  int *order = malloc(nm * sizeof *order);
  uint32_t *cand = malloc(nm * sizeof *cand);
  if (!order || !cand) {
    free(order), free(cand);
    return ds_fail(err, DS_ENOMEM, "out of memory choosing blocks");
  }
  for (size_t g = 0; g < nm; g++) order[g] = 99;
  for (size_t sset = 1; sset < ((size_t)1 << k); sset++) {
    uint32_t prod = 0;
    for (size_t i = 0; i < k; i++)
      if (sset & ((size_t)1 << i)) prod ^= colmask[i];
    int o = popcount32((uint32_t)sset);
    if (o < order[prod]) order[prod] = o;
  }
  size_t nc = 0;
  for (int w = (int)m; w >= 1; w--)
    for (size_t x = 1; x < nm; x++)
      if (popcount32((uint32_t)x) == w) cand[nc++] = (uint32_t)x;
  /* Exhaustive over b-subsets: maximise the lowest confounded order, then
  ** minimise how many block contrasts reach it. */
  size_t idx[4] = { 0, 1, 2, 3 }, best[4] = { 0 };
  int best_min = -1, best_count = 0;
  if (b == 0) goto assign;
  for (;;) {
    int mn = 99, cnt = 0, ok = 1;
    for (size_t s = 1; s < ((size_t)1 << b); s++) {
      uint32_t g = 0;
      for (size_t i = 0; i < b; i++)
        if (s & ((size_t)1 << i)) g ^= cand[idx[i]];
      if (g == 0) { ok = 0; break; }
      if (order[g] < mn) mn = order[g], cnt = 1;
      else if (order[g] == mn) cnt++;
    }
    if (ok && (mn > best_min || (mn == best_min && cnt < best_count))) {
      best_min = mn, best_count = cnt;
      memcpy(best, idx, sizeof best);
    }
    /* next combination */
    size_t i = b;
    while (i > 0 && idx[i - 1] == nc - b + i - 1) i--;
    if (i == 0) break;
    idx[i - 1]++;
    for (size_t j = i; j < b; j++) idx[j] = idx[j - 1] + 1;
  }
  if (best_min < 2) {
    free(order), free(cand);
    return ds_fail(err, DS_EINVAL, "%zu blocks would confound a main effect with blocks in this %zu-run design", blocks, nm);
  }
assign:
  for (size_t r = 0; r < nm; r++) {
    int bl = 1;
    for (size_t i = 0; i < b; i++) {
      /* The block contrast's sign at base row r: +1 when an even number of
      ** its base factors sit at their low level. */
      uint32_t g = cand[best[i]];
      int low = popcount32(g & ~(uint32_t)r);
      if (low % 2 == 0) bl += 1 << i;
    }
    block[r] = bl;
  }
  for (size_t i = 0; i < b; i++) {
    /* Name each block generator by its lowest-order confounded effect. */
    uint32_t g = cand[best[i]];
    uint32_t effect = 0;
    for (size_t sset = 1; sset < ((size_t)1 << k); sset++) {
      uint32_t prod = 0;
      for (size_t j = 0; j < k; j++)
        if (sset & ((size_t)1 << j)) prod ^= colmask[j];
      if (prod == g && popcount32((uint32_t)sset) == order[g]) {
        effect = (uint32_t)sset;
        break;
      }
    }
    char w[40];
    doe_word_string((doe_word){ effect, 1 }, w, sizeof w);
    snprintf(gen[i], DOE_GEN_MAX, "b%zu=%s", i + 1, w);
  }
  free(order), free(cand);
  return DS_OK;
}

/* ------------------------------------------------------- full factorial */

ds_status doe_full_factorial(const doe_factor *f, size_t k, const doe_common *c,
                             doe_design **out, ds_error *err) {
  assert(f && out);
  ds_status st = doe_check_factors(f, k, "full factorial", err);
  if (st) return st;
  size_t n0 = 1, two_level = 1;
  size_t L[DOE_MAX_FACTORS];
  for (size_t j = 0; j < k; j++) {
    L[j] = f[j].nlevels ? f[j].nlevels : 2;
    if (L[j] < 2 || L[j] > DOE_MAX_LEVELS)
      return ds_fail(err, DS_EINVAL, "full factorial: factor '%s' needs 2 to %d levels (got %zu)", f[j].name,
                     DOE_MAX_LEVELS, L[j]);
    if (L[j] != 2) two_level = 0;
    if (n0 > 1000000 / L[j]) return ds_fail(err, DS_EINVAL, "full factorial: more than a million runs");
    n0 *= L[j];
  }
  if (c->blocks > 1 && !two_level)
    return ds_fail(err, DS_EINVAL, "full factorial: blocks need two-level factors (confounded interactions)");
  size_t nb = c->blocks > 1 ? c->blocks : 1;
  size_t ntot = n0 + c->center * nb;
  double *coded = malloc(ntot * k * sizeof *coded), *nat = malloc(ntot * k * sizeof *nat);
  int *pt = malloc(ntot * sizeof *pt), *bl = malloc(ntot * sizeof *bl);
  char gen[4][DOE_GEN_MAX];
  if (!coded || !nat || !pt || !bl) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto done;
  }
  /* Standard order: the first factor changes fastest (Yates). */
  for (size_t r = 0; r < n0; r++) {
    size_t q = r;
    for (size_t j = 0; j < k; j++) {
      size_t l = q % L[j];
      q /= L[j];
      double v;
      if (f[j].levels_given && L[j] > 2) {
        v = f[j].levels[l];
        coded[r * k + j] = doe_to_coded(&f[j], v);
      } else {
        coded[r * k + j] = -1.0 + 2.0 * (double)l / (double)(L[j] - 1);
        v = doe_to_natural(&f[j], coded[r * k + j]);
      }
      nat[r * k + j] = v;
    }
    pt[r] = DOE_PT_CORNER;
    bl[r] = 1;
  }
  size_t ngen = 0;
  if (nb > 1) {
    uint32_t colmask[DOE_MAX_FACTORS];
    if (k > 20) {
      st = ds_fail(err, DS_EINVAL, "full factorial: blocking covers up to 20 factors");
      goto done;
    }
    for (size_t j = 0; j < k; j++) colmask[j] = (uint32_t)1 << j;
    st = doe_two_level_blocks(k, k, colmask, nb, bl, gen, err);
    if (st) goto done;
    while (((size_t)1 << ngen) < nb) ngen++;
  }
  for (size_t i = 0; i < c->center * nb; i++) {
    size_t r = n0 + i;
    for (size_t j = 0; j < k; j++) {
      coded[r * k + j] = 0.0;
      nat[r * k + j] = doe_to_natural(&f[j], 0.0);
    }
    pt[r] = DOE_PT_CENTER;
    bl[r] = (int)(i / (c->center ? c->center : 1)) + 1;
  }
  st = doe_finish(DOE_FULL_FACTORIAL, f, k, coded, nat, pt, bl, ntot, c, out, err);
  if (st == DS_OK && ngen) {
    const char *g[4] = { gen[0], gen[1], gen[2], gen[3] };
    st = doe_set_generators(*out, g, ngen, err);
  }
done:
  free(coded), free(nat), free(pt), free(bl);
  return st;
}

/* ------------------------------------------------- fractional factorial */

/* Builds the coded rows of a 2^(k-p) fraction: base factors (not generated)
** take the Yates order of a 2^m factorial, each generated factor the signed
** product of its generator. colmask[i] is factor i's column as a set of base
** factors (bit = base index), for blocking. */
static void fraction_rows(size_t k, const int *is_gen, const uint32_t *rhs, const int *sign,
                          double *rows, uint32_t *colmask, size_t *m_out) {
  int base_index[32];
  size_t m = 0;
  for (size_t i = 0; i < k; i++) base_index[i] = is_gen[i] ? -1 : (int)m++;
  for (size_t i = 0; i < k; i++) {
    if (!is_gen[i]) colmask[i] = (uint32_t)1 << base_index[i];
    else {
      colmask[i] = 0;
      for (size_t j = 0; j < k; j++)
        if (rhs[i] & ((uint32_t)1 << j)) colmask[i] ^= (uint32_t)1 << base_index[j];
    }
  }
  size_t n = (size_t)1 << m;
  for (size_t r = 0; r < n; r++)
    for (size_t i = 0; i < k; i++) {
      int low = popcount32(colmask[i] & ~(uint32_t)r);
      double v = low % 2 ? -1.0 : 1.0;
      if (is_gen[i]) v *= sign[i];
      else v = (r >> base_index[i]) & 1 ? 1.0 : -1.0;
      rows[r * k + i] = v;
    }
  *m_out = m;
}

/* Resolves generators (given or minimum aberration) into per-factor
** generator descriptions and their strings. Shared with the CCD core. */
static ds_status resolve_fraction(size_t k, const char *const *generators, size_t ngen, size_t runs,
                                  int resolution, int *is_gen, uint32_t *rhs, int *sign,
                                  char (*gstr)[DOE_GEN_MAX], size_t *p_out, ds_error *err) {
  if (k > DOE_MAX_LETTERS) return ds_fail(err, DS_EINVAL, "two-level fractions name factors by letters: at most %d factors", DOE_MAX_LETTERS);
  memset(is_gen, 0, k * sizeof *is_gen);
  if (ngen) {
    if (ngen >= k) return ds_fail(err, DS_EINVAL, "%zu generators for %zu factors leave no base factors", ngen, k);
    for (size_t g = 0; g < ngen; g++) {
      int l, s;
      uint32_t m;
      ds_status st = parse_gen(generators[g], k, &l, &m, &s, err);
      if (st) return st;
      if (is_gen[l]) return ds_fail(err, DS_EINVAL, "factor %c is generated twice", doe_letter((size_t)l));
      is_gen[l] = 1;
      rhs[l] = m;
      sign[l] = s;
      snprintf(gstr[g], DOE_GEN_MAX, "%s", generators[g]);
    }
    for (size_t g = 0; g < ngen; g++) {
      int l = letter_index(generators[g][strspn(generators[g], " ")], k);
      for (size_t j = 0; j < k; j++)
        if ((rhs[l] & ((uint32_t)1 << j)) && is_gen[j])
          return ds_fail(err, DS_EINVAL, "generator '%s' uses generated factor %c on the right; use base factors only",
                         generators[g], doe_letter(j));
    }
    *p_out = ngen;
    return DS_OK;
  }
  size_t mmin = 1;
  while (((size_t)1 << mmin) < k + 1) mmin++;
  size_t m_lo = mmin, m_hi = k;
  if (runs) {
    size_t m = 0;
    while (((size_t)1 << m) < runs) m++;
    if (((size_t)1 << m) != runs) return ds_fail(err, DS_EINVAL, "runs of a two-level fraction must be a power of two (got %zu)", runs);
    if (m < mmin) return ds_fail(err, DS_EINVAL, "%zu runs cannot hold %zu factors (a resolution III fraction needs at least %zu)", runs, k, (size_t)1 << mmin);
    if (m > k) return ds_fail(err, DS_EINVAL, "%zu runs is more than the full factorial of %zu factors (%zu runs)", runs, k, (size_t)1 << k);
    m_lo = m_hi = m;
  }
  doe_word gens[32];
  ds_status st = DS_EINVAL;
  size_t m = m_lo;
  for (; m <= m_hi; m++) {
    st = doe_min_aberration(k, m, resolution, gens, err);
    if (st == DS_OK) break;
    if (runs || m == k) return st;
  }
  size_t p = k - m;
  for (size_t i = 0; i < p; i++) {
    size_t l = m + i;
    is_gen[l] = 1;
    rhs[l] = gens[i].mask & ~((uint32_t)1 << l);
    sign[l] = 1;
    char w[40];
    doe_word_string((doe_word){ rhs[l], 1 }, w, sizeof w);
    snprintf(gstr[i], DOE_GEN_MAX, "%c=%s", doe_letter(l), w);
  }
  *p_out = p;
  return DS_OK;
}

ds_status doe_fractional_factorial(const doe_factor *f, size_t k, const char *const *generators,
                                   size_t ngen, size_t runs, int resolution, const doe_common *c,
                                   doe_design **out, ds_error *err) {
  assert(f && out);
  ds_status st = doe_check_factors(f, k, "fractional factorial", err);
  if (st) return st;
  if (k < 3) return ds_fail(err, DS_EINVAL, "a fractional factorial needs at least 3 factors (got %zu); use a full factorial", k);
  if (!ngen && !runs && resolution <= 0)
    return ds_fail(err, DS_EINVAL, "a fractional factorial needs generators, runs or resolution");
  int is_gen[32], sign[32];
  uint32_t rhs[32], colmask[32];
  char gstr[32][DOE_GEN_MAX];
  size_t p = 0, m;
  st = resolve_fraction(k, generators, ngen, runs, resolution, is_gen, rhs, sign, gstr, &p, err);
  if (st) return st;
  size_t nb = c->blocks > 1 ? c->blocks : 1;
  size_t n0 = (size_t)1 << (k - p), ntot = n0 + c->center * nb;
  double *rows = malloc(ntot * k * sizeof *rows);
  int *pt = malloc(ntot * sizeof *pt), *bl = malloc(ntot * sizeof *bl);
  if (!rows || !pt || !bl) {
    free(rows), free(pt), free(bl);
    return ds_fail(err, DS_ENOMEM, "out of memory");
  }
  fraction_rows(k, is_gen, rhs, sign, rows, colmask, &m);
  for (size_t r = 0; r < n0; r++) pt[r] = DOE_PT_CORNER, bl[r] = 1;
  char bgen[4][DOE_GEN_MAX];
  size_t nbg = 0;
  if (nb > 1) {
    st = doe_two_level_blocks(k, m, colmask, nb, bl, bgen, err);
    while (((size_t)1 << nbg) < nb) nbg++;
  }
  for (size_t i = 0; st == DS_OK && i < c->center * nb; i++) {
    for (size_t j = 0; j < k; j++) rows[(n0 + i) * k + j] = 0.0;
    pt[n0 + i] = DOE_PT_CENTER;
    bl[n0 + i] = (int)(i / (c->center ? c->center : 1)) + 1;
  }
  if (st == DS_OK) st = doe_finish(DOE_FRACTIONAL_FACTORIAL, f, k, rows, NULL, pt, bl, ntot, c, out, err);
  if (st == DS_OK) {
    const char *g[40];
    for (size_t i = 0; i < p; i++) g[i] = gstr[i];
    for (size_t i = 0; i < nbg; i++) g[p + i] = bgen[i];
    st = doe_set_generators(*out, g, p + nbg, err);
    if (st) doe_free(*out), *out = NULL;
  }
  free(rows), free(pt), free(bl);
  return st;
}

/* Exposed to doe_rsm.c for the CCD's fractional core. */
ds_status doe_fraction_core(size_t k, const char *const *generators, size_t ngen, int resolution,
                            double **rows, size_t *n, char (*gstr)[DOE_GEN_MAX], size_t *p,
                            uint32_t *colmask, size_t *m, ds_error *err) {
  int is_gen[32], sign[32];
  uint32_t rhs[32];
  ds_status st = resolve_fraction(k, generators, ngen, 0, resolution, is_gen, rhs, sign, gstr, p, err);
  if (st) return st;
  *n = (size_t)1 << (k - *p);
  *rows = malloc(*n * k * sizeof **rows);
  if (!*rows) return ds_fail(err, DS_ENOMEM, "out of memory");
  fraction_rows(k, is_gen, rhs, sign, *rows, colmask, m);
  return DS_OK;
}

/* ------------------------------------------------------ Plackett–Burman */

/* Generating rows of Plackett & Burman (1946) as printed in Montgomery,
** Design and Analysis of Experiments, Table 8.22: each later row is the
** previous one shifted one place to the right, and a row of minuses ends
** the design. N = 8 and 16 coincide with regular fractions. */
static const struct { size_t n; const char *row; } pb_rows[] = {
  { 8, "+++-+--" },
  { 12, "++-+++---+-" },
  { 16, "++++-+-++--+---" },
  { 20, "++--++++-+-+----++-" },
  { 24, "+++++-+-++--++--+-+----" },
  { 0, NULL }
};

ds_status doe_plackett_burman(const doe_factor *f, size_t k, size_t runs, const doe_common *c,
                              doe_design **out, ds_error *err) {
  assert(f && out);
  ds_status st = doe_check_factors(f, k, "Plackett-Burman", err);
  if (st) return st;
  const char *row = NULL;
  size_t n = 0;
  for (int i = 0; pb_rows[i].n; i++) {
    if (runs ? pb_rows[i].n == runs : pb_rows[i].n > k) {
      row = pb_rows[i].row;
      n = pb_rows[i].n;
      break;
    }
  }
  if (!row) {
    if (runs) return ds_fail(err, DS_EINVAL, "Plackett-Burman designs are available in 8, 12, 16, 20 or 24 runs (got %zu)", runs);
    return ds_fail(err, DS_EINVAL, "Plackett-Burman designs screen at most 23 factors (got %zu)", k);
  }
  if (k > n - 1) return ds_fail(err, DS_EINVAL, "a %zu-run Plackett-Burman design screens at most %zu factors (got %zu)", n, n - 1, k);
  if (c->blocks > 1) return ds_fail(err, DS_EINVAL, "Plackett-Burman designs are not blocked here");
  size_t ntot = n + c->center;
  double *rows = malloc(ntot * k * sizeof *rows);
  int *pt = malloc(ntot * sizeof *pt);
  if (!rows || !pt) {
    free(rows), free(pt);
    return ds_fail(err, DS_ENOMEM, "out of memory");
  }
  size_t w = n - 1;
  for (size_t r = 0; r < n; r++) {
    for (size_t j = 0; j < k; j++) {
      /* row r is the generating row shifted right r places */
      double v = -1.0;
      if (r < w) v = row[(j + w - r) % w] == '+' ? 1.0 : -1.0;
      rows[r * k + j] = v;
    }
    pt[r] = DOE_PT_CORNER;
  }
  for (size_t i = 0; i < c->center; i++) {
    for (size_t j = 0; j < k; j++) rows[(n + i) * k + j] = 0.0;
    pt[n + i] = DOE_PT_CENTER;
  }
  st = doe_finish(DOE_PLACKETT_BURMAN, f, k, rows, NULL, pt, NULL, ntot, c, out, err);
  free(rows), free(pt);
  return st;
}
