/*
** doe_space.c — designs chosen by a criterion rather than a table (doe.h):
** maximin Latin hypercubes (random starts + column-wise exchanges on the
** Morris–Mitchell phi_p criterion) and D-optimal designs (Fedorov exchange
** over a candidate set); the response-surface model terms and model matrix
** they and the analysis share; determinant and D-efficiency.
*/
#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "doe.h"
#include "doe_internal.h"
#include "doe_rng.h"


/* --------------------------------------------------------------- models */

static const char *const model_names[] = { "linear", "interactions", "quadratic", NULL };

const char *doe_model_name(doe_model_kind m) {
  return (unsigned)m <= DOE_MODEL_QUADRATIC ? model_names[m] : "unknown";
}

int doe_model_from_name(const char *s, doe_model_kind *m) {
  for (int i = 0; model_names[i]; i++)
    if (strcmp(s, model_names[i]) == 0) {
      *m = (doe_model_kind)i;
      return 1;
    }
  return 0;
}

ds_status doe_model_build(size_t k, doe_model_kind kind, doe_model *m, ds_error *err) {
  assert(m);
  size_t p = 1 + k;
  if (kind == DOE_MODEL_INTERACTIONS || kind == DOE_MODEL_QUADRATIC) p += k * (k - 1) / 2;
  if (kind == DOE_MODEL_QUADRATIC) p += k;
  m->k = k;
  m->p = p;
  m->terms = malloc(p * sizeof *m->terms);
  if (!m->terms) return ds_fail(err, DS_ENOMEM, "out of memory");
  size_t t = 0;
  m->terms[t++] = (doe_term){ -1, -1 };
  for (size_t i = 0; i < k; i++) m->terms[t++] = (doe_term){ (int)i, -1 };
  /* Minitab's order: linear, squares, then two-way interactions. */
  if (kind == DOE_MODEL_QUADRATIC)
    for (size_t i = 0; i < k; i++) m->terms[t++] = (doe_term){ (int)i, (int)i };
  if (kind != DOE_MODEL_LINEAR)
    for (size_t i = 0; i < k; i++)
      for (size_t j = i + 1; j < k; j++) m->terms[t++] = (doe_term){ (int)i, (int)j };
  return DS_OK;
}

void doe_model_free(doe_model *m) {
  free(m->terms);
  m->terms = NULL;
}

void doe_model_row(const doe_model *m, const double *x, double *row) {
  assert(m && x && row);
  for (size_t t = 0; t < m->p; t++) {
    const doe_term *q = &m->terms[t];
    double v = 1.0;
    if (q->a >= 0) v *= x[q->a];
    if (q->b >= 0) v *= x[q->b];
    row[t] = v;
  }
}

void doe_model_matrix(const doe_model *m, const double *coded, size_t n, double *X) {
  for (size_t i = 0; i < n; i++) doe_model_row(m, coded + i * m->k, X + i * m->p);
}

void doe_term_name(const doe_design *d, const doe_term *t, char *buf, size_t size) {
  if (t->a < 0) snprintf(buf, size, "intercept");
  else if (t->b < 0) snprintf(buf, size, "%s", d->factors[t->a].name);
  else if (t->a == t->b) snprintf(buf, size, "%s^2", d->factors[t->a].name);
  else snprintf(buf, size, "%s:%s", d->factors[t->a].name, d->factors[t->b].name);
}

/* ------------------------------------------------------ small algebra */

/* In-place Cholesky of the p x p SPD matrix A (lower triangle); returns 0
** when A is not positive definite. */
static int cholesky(double *A, size_t p) {
  for (size_t j = 0; j < p; j++) {
    double s = A[j * p + j];
    for (size_t q = 0; q < j; q++) s -= A[j * p + q] * A[j * p + q];
    if (!(s > 0)) return 0;
    A[j * p + j] = sqrt(s);
    for (size_t i = j + 1; i < p; i++) {
      double t = A[i * p + j];
      for (size_t q = 0; q < j; q++) t -= A[i * p + q] * A[j * p + q];
      A[i * p + j] = t / A[j * p + j];
    }
  }
  return 1;
}

/* Inverse of SPD A from its Cholesky factor L (lower): Ainv = L^-T L^-1. */
static void chol_inverse(const double *L, size_t p, double *Ainv, double *work) {
  /* work = L^-1 (lower) */
  for (size_t j = 0; j < p; j++)
    for (size_t i = 0; i < p; i++) {
      if (i < j) {
        work[i * p + j] = 0.0;
        continue;
      }
      double s = i == j ? 1.0 : 0.0;
      for (size_t q = j; q < i; q++) s -= L[i * p + q] * work[q * p + j];
      work[i * p + j] = s / L[i * p + i];
    }
  for (size_t i = 0; i < p; i++)
    for (size_t j = 0; j <= i; j++) {
      double s = 0.0;
      for (size_t q = i; q < p; q++) s += work[q * p + i] * work[q * p + j];
      Ainv[i * p + j] = Ainv[j * p + i] = s;
    }
}

static void xtx(const double *X, size_t n, size_t p, double *M) {
  for (size_t a = 0; a < p; a++)
    for (size_t b = 0; b <= a; b++) {
      double s = 0.0;
      for (size_t i = 0; i < n; i++) s += X[i * p + a] * X[i * p + b];
      M[a * p + b] = M[b * p + a] = s;
    }
}

ds_status doe_d_efficiency(const doe_design *d, doe_model_kind model, double *logdet,
                           double *efficiency, ds_error *err) {
  doe_model m;
  ds_status st = doe_model_build(d->k, model, &m, err);
  if (st) return st;
  size_t p = m.p, n = d->n;
  double *X = malloc((n ? n : 1) * p * sizeof *X), *M = malloc(p * p * sizeof *M);
  if (!X || !M) {
    free(X), free(M), doe_model_free(&m);
    return ds_fail(err, DS_ENOMEM, "out of memory");
  }
  doe_model_matrix(&m, d->coded, n, X);
  xtx(X, n, p, M);
  if (n < p || !cholesky(M, p)) {
    st = ds_fail(err, DS_EINVAL, "the %s model (%zu terms) cannot be estimated from this %zu-run design: X'X is singular",
                 doe_model_name(model), p, n);
  } else {
    double ld = 0.0;
    for (size_t i = 0; i < p; i++) ld += 2.0 * log(M[i * p + i]);
    if (logdet) *logdet = ld;
    if (efficiency) *efficiency = 100.0 * exp(ld / (double)p) / (double)n;
  }
  free(X), free(M), doe_model_free(&m);
  return st;
}

/* ------------------------------------------------------ Latin hypercube */

typedef struct lhs_state {
  size_t n, k;
  double *u;     /* n x k positions in stratum units: stratum index + offset in [0,1) */
  double *inv;   /* n x n pair terms d^-p (symmetric, diagonal unused) */
  double sum;    /* sum over pairs i<j of d^-p */
} lhs_state;

#define LHS_P 50.0

static double pair_term(const lhs_state *s, size_t a, size_t b) {
  double d2 = 0.0;
  for (size_t j = 0; j < s->k; j++) {
    double t = s->u[a * s->k + j] - s->u[b * s->k + j];
    d2 += t * t;
  }
  /* d^-p with p = 50, in stratum units so that d >= ~1 keeps this in range */
  return d2 > 0 ? pow(d2, -0.5 * LHS_P) : HUGE_VAL;
}

static void lhs_all_terms(lhs_state *s) {
  s->sum = 0.0;
  for (size_t a = 0; a < s->n; a++)
    for (size_t b = a + 1; b < s->n; b++) {
      double t = pair_term(s, a, b);
      s->inv[a * s->n + b] = s->inv[b * s->n + a] = t;
      s->sum += t;
    }
}

double doe_min_distance(const doe_design *d) {
  double best = HUGE_VAL;
  for (size_t a = 0; a < d->n; a++)
    for (size_t b = a + 1; b < d->n; b++) {
      double d2 = 0.0;
      for (size_t j = 0; j < d->k; j++) {
        double t = d->coded[a * d->k + j] - d->coded[b * d->k + j];
        d2 += t * t;
      }
      if (d2 < best) best = d2;
    }
  return sqrt(best);
}

ds_status doe_latin_hypercube(const doe_factor *f, size_t k, size_t n, size_t starts,
                              size_t iterations, int centred, const doe_common *c,
                              doe_design **out, ds_error *err) {
  assert(f && out);
  ds_status st = doe_check_factors(f, k, "Latin hypercube", err);
  if (st) return st;
  if (n < 2) return ds_fail(err, DS_EINVAL, "a Latin hypercube needs at least 2 runs (got %zu)", n);
  if (n > 20000) return ds_fail(err, DS_EINVAL, "a Latin hypercube here has at most 20000 runs (got %zu)", n);
  if (starts == 0) starts = 1;
  lhs_state s = { n, k, malloc(n * k * sizeof(double)), malloc(n * n * sizeof(double)), 0 };
  double *best = malloc(n * k * sizeof *best), *rows = malloc(n * k * sizeof *rows);
  int *pt = malloc(n * sizeof *pt);
  size_t *perm = malloc(n * sizeof *perm);
  if (!s.u || !s.inv || !best || !rows || !pt || !perm) {
    st = ds_fail(err, DS_ENOMEM, "out of memory for a %zu-run Latin hypercube", n);
    goto done;
  }
  doe_rng rng;
  doe_rng_init(&rng, c->seed, "doe.latin_hypercube", 0);
  double best_sum = HUGE_VAL;
  for (size_t start = 0; start < starts; start++) {
    /* A random Latin hypercube: each column a random permutation of the
    ** strata, each point uniform inside its stratum (or at its centre). */
    for (size_t j = 0; j < k; j++) {
      for (size_t i = 0; i < n; i++) perm[i] = i;
      for (size_t i = n; i > 1; i--) {
        size_t q = doe_rng_below(&rng, i), t = perm[i - 1];
        perm[i - 1] = perm[q];
        perm[q] = t;
      }
      for (size_t i = 0; i < n; i++)
        s.u[i * k + j] = (double)perm[i] + (centred ? 0.5 : doe_rng_uniform(&rng));
    }
    lhs_all_terms(&s);
    /* Exchanges keep the Latin property: swapping two points' positions in
    ** one column permutes that column's strata. Only the pairs involving the
    ** two rows change, so the criterion updates in O(n k). */
    for (size_t it = 0; it < iterations && k > 0; it++) {
      size_t a = doe_rng_below(&rng, n), b = doe_rng_below(&rng, n), j = doe_rng_below(&rng, k);
      if (a == b) continue;
      double old = 0.0, neu = 0.0;
      for (size_t q = 0; q < n; q++) {
        if (q != a) old += s.inv[a * n + q];
        if (q != b && q != a) old += s.inv[b * n + q];
      }
      double t = s.u[a * k + j];
      s.u[a * k + j] = s.u[b * k + j];
      s.u[b * k + j] = t;
      for (size_t q = 0; q < n; q++) {
        if (q != a) neu += pair_term(&s, a, q);
        if (q != b && q != a) neu += pair_term(&s, b, q);
      }
      if (neu < old) {
        for (size_t q = 0; q < n; q++) {
          if (q != a) s.inv[a * n + q] = s.inv[q * n + a] = pair_term(&s, a, q);
          if (q != b) s.inv[b * n + q] = s.inv[q * n + b] = pair_term(&s, b, q);
        }
        s.sum += neu - old;
      } else {
        s.u[b * k + j] = s.u[a * k + j];
        s.u[a * k + j] = t;
      }
    }
    lhs_all_terms(&s);   /* drop the rounding of the incremental updates */
    if (s.sum < best_sum) {
      best_sum = s.sum;
      memcpy(best, s.u, n * k * sizeof *best);
    }
  }
  for (size_t i = 0; i < n; i++) {
    for (size_t j = 0; j < k; j++) rows[i * k + j] = 2.0 * best[i * k + j] / (double)n - 1.0;
    pt[i] = DOE_PT_SPACE;
  }
  st = doe_finish(DOE_LATIN_HYPERCUBE, f, k, rows, NULL, pt, NULL, n, c, out, err);
done:
  free(s.u), free(s.inv), free(best), free(rows), free(pt), free(perm);
  return st;
}

/* ------------------------------------------------------------ D-optimal */

static int point_type(const double *x, size_t k) {
  int all_zero = 1, all_unit = 1;
  for (size_t j = 0; j < k; j++) {
    if (x[j] != 0.0) all_zero = 0;
    if (fabs(x[j]) != 1.0) all_unit = 0;
  }
  return all_zero ? DOE_PT_CENTER : all_unit ? DOE_PT_CORNER : DOE_PT_SPACE;
}

ds_status doe_d_optimal(const doe_factor *f, size_t k, size_t n, doe_model_kind model,
                        const double *candidates, size_t ncand, size_t levels, size_t tries,
                        const doe_common *c, doe_design **out, ds_error *err) {
  assert(f && out);
  ds_status st = doe_check_factors(f, k, "D-optimal", err);
  if (st) return st;
  doe_model m;
  st = doe_model_build(k, model, &m, err);
  if (st) return st;
  size_t p = m.p;
  if (n < p) {
    doe_model_free(&m);
    return ds_fail(err, DS_EINVAL, "a D-optimal design for the %s model of %zu factors needs at least %zu runs (got %zu)",
                   doe_model_name(model), k, p, n);
  }
  if (levels == 0) levels = model == DOE_MODEL_QUADRATIC ? 3 : 2;
  if (model == DOE_MODEL_QUADRATIC && levels < 3 && !candidates) {
    doe_model_free(&m);
    return ds_fail(err, DS_EINVAL, "a quadratic model needs at least 3 levels per factor in the candidate grid (got %zu)", levels);
  }
  double *cand = NULL;
  if (candidates) {
    if (ncand == 0) {
      doe_model_free(&m);
      return ds_fail(err, DS_EINVAL, "D-optimal: the candidate set is empty");
    }
    cand = malloc(ncand * k * sizeof *cand);
    if (cand) memcpy(cand, candidates, ncand * k * sizeof *cand);
  } else {
    ncand = 1;
    for (size_t j = 0; j < k; j++) {
      if (ncand > 200000 / levels) {
        doe_model_free(&m);
        return ds_fail(err, DS_EINVAL, "D-optimal: the %zu-level grid of %zu factors has over 200000 candidates; give candidates",
                       levels, k);
      }
      ncand *= levels;
    }
    cand = malloc(ncand * k * sizeof *cand);
    if (cand)
      for (size_t r = 0; r < ncand; r++) {
        size_t q = r;
        for (size_t j = 0; j < k; j++) {
          cand[r * k + j] = -1.0 + 2.0 * (double)(q % levels) / (double)(levels - 1);
          q /= levels;
        }
      }
  }
  double *F = malloc(ncand * p * sizeof *F), *MF = malloc(ncand * p * sizeof *MF);
  double *M = malloc(p * p * sizeof *M), *Minv = malloc(p * p * sizeof *Minv), *W = malloc(p * p * sizeof *W);
  double *dc = malloc(ncand * sizeof *dc);
  size_t *idx = malloc(n * sizeof *idx), *best_idx = malloc(n * sizeof *best_idx);
  double *rows = malloc(n * k * sizeof *rows);
  int *pt = malloc(n * sizeof *pt);
  if (!cand || !F || !MF || !M || !Minv || !W || !dc || !idx || !best_idx || !rows || !pt) {
    st = ds_fail(err, DS_ENOMEM, "out of memory for %zu candidates", ncand);
    goto done;
  }
  doe_model_matrix(&m, cand, ncand, F);
  doe_rng rng;
  doe_rng_init(&rng, c->seed, "doe.d_optimal", 0);
  double best_logdet = -HUGE_VAL;
  if (tries == 0) tries = 1;
  for (size_t t = 0; t < tries; t++) {
    for (size_t i = 0; i < n; i++) idx[i] = doe_rng_below(&rng, ncand);
    for (int iter = 0; iter < 1000; iter++) {
      /* M = X'X + eps I: the ridge lets a singular random start be improved
      ** by the same exchange formulas; it is negligible once M is regular. */
      for (size_t a = 0; a < p * p; a++) M[a] = 0.0;
      for (size_t i = 0; i < n; i++) {
        const double *fi = F + idx[i] * p;
        for (size_t a = 0; a < p; a++)
          for (size_t b = 0; b <= a; b++) M[a * p + b] += fi[a] * fi[b];
      }
      for (size_t a = 0; a < p; a++) {
        M[a * p + a] += 1e-9 * (double)n;
        for (size_t b = 0; b < a; b++) M[b * p + a] = M[a * p + b];
      }
      if (!cholesky(M, p)) break;
      chol_inverse(M, p, Minv, W);
      for (size_t r = 0; r < ncand; r++) {
        const double *fr = F + r * p;
        double *mr = MF + r * p, d = 0.0;
        for (size_t a = 0; a < p; a++) {
          double s = 0.0;
          for (size_t b = 0; b < p; b++) s += Minv[a * p + b] * fr[b];
          mr[a] = s;
          d += s * fr[a];
        }
        dc[r] = d;
      }
      /* Fedorov: swapping design point i for candidate j multiplies det M by
      ** 1 + delta, delta = d(j) - d(i) - d(i)d(j) + d(i,j)^2. */
      double best_delta = 1e-9;
      size_t bi = n, bj = 0;
      for (size_t i = 0; i < n; i++) {
        size_t ri = idx[i];
        const double *mi = MF + ri * p;
        for (size_t j = 0; j < ncand; j++) {
          if (j == ri) continue;
          const double *fj = F + j * p;
          double dij = 0.0;
          for (size_t a = 0; a < p; a++) dij += mi[a] * fj[a];
          double delta = dc[j] - dc[ri] - dc[ri] * dc[j] + dij * dij;
          if (delta > best_delta) best_delta = delta, bi = i, bj = j;
        }
      }
      if (bi == n) break;
      idx[bi] = bj;
    }
    /* Exact determinant of the final design (no ridge). */
    for (size_t a = 0; a < p * p; a++) M[a] = 0.0;
    for (size_t i = 0; i < n; i++) {
      const double *fi = F + idx[i] * p;
      for (size_t a = 0; a < p; a++)
        for (size_t b = 0; b < p; b++) M[a * p + b] += fi[a] * fi[b];
    }
    double ld = -HUGE_VAL;
    if (cholesky(M, p)) {
      ld = 0.0;
      for (size_t a = 0; a < p; a++) ld += 2.0 * log(M[a * p + a]);
    }
    if (ld > best_logdet + 1e-9) {
      best_logdet = ld;
      memcpy(best_idx, idx, n * sizeof *idx);
    }
  }
  if (best_logdet == -HUGE_VAL) {
    st = ds_fail(err, DS_EINVAL, "D-optimal: no nonsingular %zu-run design for the %s model was found in the candidate set (too few distinct candidates?)",
                 n, doe_model_name(model));
    goto done;
  }
  /* Standard order: candidate order, so that equal designs print alike. */
  for (size_t i = 1; i < n; i++)
    for (size_t j = i; j > 0 && best_idx[j - 1] > best_idx[j]; j--) {
      size_t t = best_idx[j];
      best_idx[j] = best_idx[j - 1];
      best_idx[j - 1] = t;
    }
  for (size_t i = 0; i < n; i++) {
    memcpy(rows + i * k, cand + best_idx[i] * k, k * sizeof *rows);
    pt[i] = point_type(rows + i * k, k);
  }
  st = doe_finish(DOE_D_OPTIMAL, f, k, rows, NULL, pt, NULL, n, c, out, err);
  if (st == DS_OK) snprintf((*out)->model, sizeof (*out)->model, "%s", doe_model_name(model));
done:
  free(cand), free(F), free(MF), free(M), free(Minv), free(W), free(dc), free(idx), free(best_idx);
  free(rows), free(pt);
  doe_model_free(&m);
  return st;
}
