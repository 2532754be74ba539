/*
** field_map.c — gaussmeter survey and harmonic-potential fit of the coil
** fields (field_map.h): the basis, the survey, a Householder QR least
** squares, the survey-error fit and the no-allocation evaluator.
*/
#include "field_map.h"

#include <assert.h>
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#define DMAX DS_FIELD_MAP_MAX_DEGREE

/* The evaluator's dense dot products are the run's hot loop (bench/
** bench_msbs.c). On x86-64 with GCC they are compiled twice, for AVX2
** and for the baseline, and the loader picks one for the machine (function
** multi-versioning); elsewhere the baseline alone. Without FMA and with the
** four partial sums in the same order in both, the two give identical
** bits, so a run does not depend on the machine's vector unit. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define HOT __attribute__((target_clones("avx2", "default")))
#else
#define HOT
#endif

/* One term of a derivative of the potential: coefficient pot[p] times
** mult times the monomial table entry t. */
typedef struct dterm {
  int p, t;
  double mult;
} dterm;

struct ds_field_map {
  atomic_int refs;
  ds_field_map_spec spec;
  size_t ncirc, nmono, nbasis, nstations, nrows;
  size_t nlow;                             /* monomials of degree <= degree − 1 (the first nlow: ordered by degree) */
  size_t nlow2;                            /* ... <= degree − 2: what second derivatives reach */
  int idx[DMAX + 1][DMAX + 1][DMAX + 1];   /* monomial index of x^a y^b z^c, −1 beyond the degree */
  int (*expo)[3];                          /* exponents of each monomial */
  double *basis;                           /* nbasis × nmono: harmonic polynomials */
  double *qr;                              /* nrows × nbasis, column-major: Householder vectors below, R above */
  double *rdiag;                           /* nbasis */
  double *readings;                        /* ncirc × nrows: error-free survey, T per A */
  double *coeffs;                          /* ncirc × nmono: fitted potentials */
  double max_residual;
  dterm *terms;                            /* the 9 derivatives' terms, grouped */
  size_t group[10];                        /* group g is terms[group[g] .. group[g+1]) */
  /* the derivative tables in slot order (ds_field_map_derivs): slot k of
  ** group g (k < 3 nlow + 6 nlow2 in all, groups packed) is
  ** slot_coef × pot[slot_p], its scale folded in; every other slot is zero */
  int *slot_p;
  double *slot_coef;
};

/* Derivative groups: first derivatives x, y, z; second xx xy xz yy yz zz. */
static const int second_pairs[6][2] = { { 0, 0 }, { 0, 1 }, { 0, 2 }, { 1, 1 }, { 1, 2 }, { 2, 2 } };

static void free_map(ds_field_map *m) {
  if (!m) return;
  free(m->expo);
  free(m->basis);
  free(m->qr);
  free(m->rdiag);
  free(m->readings);
  free(m->coeffs);
  free(m->terms);
  free(m->slot_p);
  free(m->slot_coef);
  free(m);
}

void ds_field_map_retain(ds_field_map *m) {
  if (m) atomic_fetch_add(&m->refs, 1);
}

void ds_field_map_release(ds_field_map *m) {
  if (m && atomic_fetch_sub(&m->refs, 1) == 1) free_map(m);
}

size_t ds_field_map_ncircuits(const ds_field_map *m) { return m->ncirc; }
size_t ds_field_map_ncoeffs(const ds_field_map *m) { return m->nmono; }
const double *ds_field_map_true_coeffs(const ds_field_map *m) { return m->coeffs; }
const ds_field_map_spec *ds_field_map_get_spec(const ds_field_map *m) { return &m->spec; }
double ds_field_map_fit_residual(const ds_field_map *m) { return m->max_residual; }

/* ---------------------------------------------------------- polynomials */

/* poly (nmono values) += scale × Δxy of the z-free polynomial src. */
static void add_laplacian_xy(const ds_field_map *m, const double *src, double scale, double *dst) {
  for (size_t i = 0; i < m->nmono; i++) {
    if (src[i] == 0) continue;
    int a = m->expo[i][0], b = m->expo[i][1], c = m->expo[i][2];
    if (a >= 2) dst[m->idx[a - 2][b][c]] += scale * a * (a - 1) * src[i];
    if (b >= 2) dst[m->idx[a][b - 2][c]] += scale * b * (b - 1) * src[i];
  }
}

/* The harmonic polynomial whose z⁰ part is x^a y^b (odd = 0) or whose z¹
** part is x^a y^b z (odd = 1): Σk (−1)^k z^{2k+odd}/(2k+odd)! Δxy^k (x^a y^b). */
static void harmonic(const ds_field_map *m, int a, int b, int odd, double *h, double *work, double *next) {
  memset(h, 0, m->nmono * sizeof *h);
  memset(work, 0, m->nmono * sizeof *work);
  work[m->idx[a][b][0]] = 1;
  double fact = 1;   /* (2k + odd)! */
  if (odd) fact = 1;
  for (int k = 0;; k++) {
    if (k > 0) fact *= (double)(2 * k + odd - 1) * (double)(2 * k + odd);
    double sign = (k % 2) ? -1.0 : 1.0;
    int any = 0;
    for (size_t i = 0; i < m->nmono; i++) {
      if (work[i] == 0) continue;
      any = 1;
      int ea = m->expo[i][0], eb = m->expo[i][1];
      h[m->idx[ea][eb][2 * k + odd]] += sign / fact * work[i];
    }
    if (!any) break;
    memset(next, 0, m->nmono * sizeof *next);
    add_laplacian_xy(m, work, 1, next);
    memcpy(work, next, m->nmono * sizeof *work);
  }
}

/* The same table by looking the exponents up, (ξx^a ξy^b) ξz^c: the
** survey's design matrix uses it, so the fitted maps are those of the
** products as they were first formed (the maps' bits do not depend on the
** evaluator's order). */
static void monomials_lookup(const ds_field_map *m, const double xi[3], size_t n, double *t) {
  double p[3][DMAX + 1];
  for (int d = 0; d < 3; d++) {
    p[d][0] = 1;
    for (int k = 1; k <= m->spec.degree; k++) p[d][k] = p[d][k - 1] * xi[d];
  }
  for (size_t i = 0; i < n; i++) t[i] = p[0][m->expo[i][0]] * p[1][m->expo[i][1]] * p[2][m->expo[i][2]];
}

/* Powers table: t[i] = ξ^expo[i] for the first n monomials (n = the
** count of degree <= some d). The table is ordered by degree, then by the
** x exponent and the y exponent, descending, so the block of degree d is
** ξx × the block of degree d − 1, then ξy × that block's x-free tail (its
** last d entries), then ξz × its last entry (ξz^(d−1)): one product per
** monomial over contiguous runs, where looking the three powers up cost
** three loads and two products each (the evaluator's hot path). Each
** monomial is a product of its factors in a fixed order, within a few
** ulps of any other order (docs/msbs.md §9). */
/* d = a − b and out = b + w d, blocks of four (the straight-line vectoriser) */
static inline void difference(size_t n, const double *restrict a, const double *restrict b, double *restrict d) {
  size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (int j = 0; j < 4; j++) d[i + j] = a[i + j] - b[i + j];
  for (; i < n; i++) d[i] = a[i] - b[i];
}

static inline void decayed(size_t n, const double *restrict b, double w, const double *restrict d,
                           double *restrict out) {
  size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (int j = 0; j < 4; j++) out[i + j] = b[i + j] + w * d[i + j];
  for (; i < n; i++) out[i] = b[i] + w * d[i];
}

/* dst[i] = w src[i], blocks of four for the straight-line vectoriser */
static inline void scaled_copy(size_t n, double w, const double *restrict src, double *restrict dst) {
  size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (int j = 0; j < 4; j++) dst[i + j] = w * src[i + j];
  for (; i < n; i++) dst[i] = w * src[i];
}

HOT static void monomials(const ds_field_map *m, const double xi[3], size_t n, double *t) {
  t[0] = 1;
  size_t prev = 0, len = 1, at = 1;   /* the previous block: t[prev .. prev + len) */
  for (int d = 1; at < n; d++) {
    assert(d <= m->spec.degree);
    const double *src = t + prev;
    double *dst = t + at;
    scaled_copy(len, xi[0], src, dst);
    scaled_copy((size_t)d, xi[1], src + len - (size_t)d, dst + len);
    dst[len + (size_t)d] = xi[2] * src[len - 1];
    prev = at;
    at += len + (size_t)d + 1;
    len += (size_t)d + 1;
  }
  assert(at == n);
}

/* ∂Φ/∂ξ_i at the monomial table t for the potential pot. */
static double first_derivative(const ds_field_map *m, const double *pot, const double *t, int g) {
  double s = 0;
  for (size_t k = m->group[g]; k < m->group[g + 1]; k++) s += m->terms[k].mult * pot[m->terms[k].p] * t[m->terms[k].t];
  return s;
}

static ds_status build_terms(ds_field_map *m, ds_error *err) {
  m->terms = malloc(9 * m->nmono * sizeof *m->terms);
  if (!m->terms) return ds_fail(err, DS_ENOMEM, "out of memory building the field map");
  size_t n = 0;
  for (int g = 0; g < 9; g++) {
    m->group[g] = n;
    for (size_t i = 0; i < m->nmono; i++) {
      int e[3] = { m->expo[i][0], m->expo[i][1], m->expo[i][2] };
      double mult;
      if (g < 3) {
        mult = e[g];
        e[g]--;
      } else {
        int a = second_pairs[g - 3][0], b = second_pairs[g - 3][1];
        mult = e[a];
        e[a]--;
        mult *= e[b] < 0 ? 0 : e[b];
        e[b]--;
      }
      if (mult == 0 || e[0] < 0 || e[1] < 0 || e[2] < 0) continue;
      m->terms[n++] = (dterm){ (int)i, m->idx[e[0]][e[1]][e[2]], mult };
    }
  }
  m->group[9] = n;
  /* Each term of a group lands on its own slot (the exponent shift is
  ** one-to-one) and every slot below the group's degree gets one: the
  ** tables are a gather, not a sum (assert-checked). */
  const size_t nused = 3 * m->nlow + 6 * m->nlow2;
  m->slot_p = malloc(nused * sizeof *m->slot_p);
  m->slot_coef = malloc(nused * sizeof *m->slot_coef);
  if (!m->slot_p || !m->slot_coef) return ds_fail(err, DS_ENOMEM, "out of memory building the field map");
  for (size_t k = 0; k < nused; k++) m->slot_p[k] = -1;
  size_t base = 0;
  for (int g = 0; g < 9; g++) {
    const size_t len = g < 3 ? m->nlow : m->nlow2;
    const double sc = g < 3 ? -1 : -1 / m->spec.half_width_m;
    for (size_t k = m->group[g]; k < m->group[g + 1]; k++) {
      const size_t slot = (size_t)m->terms[k].t;
      assert(slot < len && m->slot_p[base + slot] < 0);
      m->slot_p[base + slot] = m->terms[k].p;
      m->slot_coef[base + slot] = sc * m->terms[k].mult;
    }
    base += len;
  }
  for (size_t k = 0; k < nused; k++) assert(m->slot_p[k] >= 0);
  return DS_OK;
}

size_t ds_field_map_nderivs(const ds_field_map *m) { return 9 * m->nlow; }

void ds_field_map_derivs(const ds_field_map *m, const double *pot, double *d) {
  /* slot by slot (build_terms): (scale × mult) × coefficient, added to
  ** zero as the sum it replaces did (so a −0 product is stored as +0) */
  const int *sp = m->slot_p;
  const double *sc = m->slot_coef;
  for (int g = 0; g < 9; g++) {
    const size_t len = g < 3 ? m->nlow : m->nlow2;
    double *dg = d + g * m->nlow;
    for (size_t k = 0; k < len; k++) dg[k] = 0.0 + sc[k] * pot[sp[k]];
    for (size_t k = len; k < m->nlow; k++) dg[k] = 0;
    sp += len, sc += len;
  }
}

HOT void ds_field_map_eval_derivs(const ds_field_map *m, const double *da, double wa, const double *db, double wb,
                              const double x_m[3], ds_bfield *v) {
  double xi[3], t[(DMAX + 1) * (DMAX + 2) * (DMAX + 3) / 6], r[9];
  const size_t n = m->nlow;
  for (int i = 0; i < 3; i++) xi[i] = x_m[i] / m->spec.half_width_m;
  monomials(m, xi, n, t);
  for (int g = 0; g < 9; g++) {
    /* four partial sums: the compiler may not reorder a floating-point
    ** reduction, and one chain waits on every addition */
    const double *a = da + g * n, *b = db ? db + g * n : NULL;
    const size_t len = g < 3 ? n : m->nlow2;
    double sa[4] = { 0, 0, 0, 0 }, sb[4] = { 0, 0, 0, 0 };
    size_t i = 0;
    if (b) {
      for (; i + 4 <= len; i += 4)
        for (int j = 0; j < 4; j++) sa[j] += a[i + j] * t[i + j], sb[j] += b[i + j] * t[i + j];
      for (; i < len; i++) sa[0] += a[i] * t[i], sb[0] += b[i] * t[i];
    } else {
      for (; i + 4 <= len; i += 4)
        for (int j = 0; j < 4; j++) sa[j] += a[i + j] * t[i + j];
      for (; i < len; i++) sa[0] += a[i] * t[i];
    }
    r[g] = wa * ((sa[0] + sa[1]) + (sa[2] + sa[3])) + wb * ((sb[0] + sb[1]) + (sb[2] + sb[3]));
  }
  for (int i = 0; i < 3; i++) v->B[i] = r[i];
  for (int k = 0; k < 6; k++) {
    int a = second_pairs[k][0], b = second_pairs[k][1];
    v->G[a][b] = v->G[b][a] = r[3 + k];
  }
}

/* The used slots of each group (the rest stay as they are: zero). */
HOT void ds_field_map_derivs_difference(const ds_field_map *m, const double *a, const double *b, double *d) {
  for (int g = 0; g < 9; g++) {
    const size_t at = (size_t)g * m->nlow, len = g < 3 ? m->nlow : m->nlow2;
    difference(len, a + at, b + at, d + at);
  }
}

HOT void ds_field_map_derivs_decayed(const ds_field_map *m, const double *b, double w, const double *d, double *out) {
  for (int g = 0; g < 9; g++) {
    const size_t at = (size_t)g * m->nlow, len = g < 3 ? m->nlow : m->nlow2;
    decayed(len, b + at, w, d + at, out + at);
  }
}

void ds_field_map_eval(const ds_field_map *m, const double *pot, const double x_m[3], ds_bfield *v) {
  double d[9 * (DMAX + 1) * (DMAX + 2) * (DMAX + 3) / 6];
  ds_field_map_derivs(m, pot, d);
  ds_field_map_eval_derivs(m, d, 1, NULL, 0, x_m, v);
}

/* out[i] += I p[i]: blocks of four so that the compiler's straight-line
** vectoriser (on at -O2, unlike the loop vectoriser's alias checks) uses
** the vector unit; the same operations per element in either case. */
static inline void axpy(size_t n, double I, const double *restrict p, double *restrict out) {
  size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (int j = 0; j < 4; j++) out[i + j] += I * p[i + j];
  for (; i < n; i++) out[i] += I * p[i];
}

HOT void ds_field_map_combine(const ds_field_map *m, const double *coeffs, const double *currents_A, double *out) {
  for (size_t i = 0; i < m->nmono; i++) out[i] = 0;
  for (size_t c = 0; c < m->ncirc; c++) axpy(m->nmono, currents_A[c], coeffs + c * m->nmono, out);
}

void ds_field_map_eval_point(const ds_field_map *m, const double *pot, const double x_m[3], ds_bfield *v) {
  double xi[3], t[(DMAX + 1) * (DMAX + 2) * (DMAX + 3) / 6];
  for (int i = 0; i < 3; i++) xi[i] = x_m[i] / m->spec.half_width_m;
  monomials(m, xi, m->nlow, t);
  for (int i = 0; i < 3; i++) v->B[i] = -first_derivative(m, pot, t, i);
  memset(v->G, 0, sizeof v->G);
}

int ds_field_map_contains(const ds_field_map *m, const double x_m[3]) {
  double h = m->spec.half_width_m * (1 + 1e-12);
  return fabs(x_m[0]) <= h && fabs(x_m[1]) <= h && fabs(x_m[2]) <= h;
}

/* ------------------------------------------------------------ least squares */

static ds_status qr_factor(ds_field_map *m, ds_error *err) {
  size_t n = m->nrows, p = m->nbasis;
  double *A = m->qr, rmax = 0;
  for (size_t k = 0; k < p; k++) {
    double *col = A + k * n, norm = 0;
    for (size_t i = k; i < n; i++) norm += col[i] * col[i];
    norm = sqrt(norm);
    double alpha = col[k] > 0 ? -norm : norm;
    m->rdiag[k] = alpha;
    rmax = fmax(rmax, fabs(alpha));
    if (!(fabs(alpha) > 1e-13 * rmax) || norm == 0)
      return ds_fail(err, DS_EINVAL,
                     "field map: the survey cannot determine a degree-%d potential (basis function %zu is "
                     "unresolved by %d stations per axis); use more stations or a lower degree",
                     m->spec.degree, k, m->spec.stations);
    col[k] -= alpha;   /* v = x − α e1, stored in place */
    double vnorm2 = 0;
    for (size_t i = k; i < n; i++) vnorm2 += col[i] * col[i];
    for (size_t j = k + 1; j < p; j++) {
      double *cj = A + j * n, d = 0;
      for (size_t i = k; i < n; i++) d += col[i] * cj[i];
      d = 2 * d / vnorm2;
      for (size_t i = k; i < n; i++) cj[i] -= d * col[i];
    }
  }
  return DS_OK;
}

/* x (nbasis) = R⁻¹ Qᵀ b; b (nrows) is overwritten. */
static void qr_solve(const ds_field_map *m, double *b, double *x) {
  size_t n = m->nrows, p = m->nbasis;
  const double *A = m->qr;
  for (size_t k = 0; k < p; k++) {
    const double *col = A + k * n;
    double d = 0, vn = 0;
    for (size_t i = k; i < n; i++) d += col[i] * b[i], vn += col[i] * col[i];
    d = 2 * d / vn;
    for (size_t i = k; i < n; i++) b[i] -= d * col[i];
  }
  for (size_t k = p; k-- > 0;) {
    double s = b[k];
    for (size_t j = k + 1; j < p; j++) s -= A[j * n + k] * x[j];
    x[k] = s / m->rdiag[k];
  }
}

/* Potential coefficients (nmono) of basis coefficients a (nbasis). */
static void to_monomials(const ds_field_map *m, const double *a, double *pot) {
  memset(pot, 0, m->nmono * sizeof *pot);
  for (size_t j = 0; j < m->nbasis; j++) {
    const double *h = m->basis + j * m->nmono;
    for (size_t i = 0; i < m->nmono; i++) pot[i] += a[j] * h[i];
  }
}

/* ------------------------------------------------------------------ build */

static void station(const ds_field_map *m, size_t s, double xi[3]) {
  size_t ns = (size_t)m->spec.stations, k[3] = { s % ns, (s / ns) % ns, s / (ns * ns) };
  for (int d = 0; d < 3; d++) xi[d] = -1 + 2.0 * (double)k[d] / (double)(ns - 1);
}

ds_status ds_field_map_build(const ds_circuit *circuits, size_t ncircuits, const ds_field_map_spec *spec,
                             ds_field_map **out, ds_error *err) {
  *out = NULL;
  if (!(spec->half_width_m > 0) || !isfinite(spec->half_width_m))
    return ds_fail(err, DS_EINVAL, "field map: half_width must be positive (got %g m)", spec->half_width_m);
  if (spec->stations < 3 || spec->stations > 41)
    return ds_fail(err, DS_EINVAL, "field map: stations per axis must lie in [3, 41] (got %d)", spec->stations);
  if (spec->degree < 2 || spec->degree > DMAX)
    return ds_fail(err, DS_EINVAL, "field map: degree must lie in [2, %d] (got %d)", DMAX, spec->degree);
  ds_status st = DS_OK;
  double *scratch = NULL, (*points)[3] = NULL;   /* the stations, m */
  /* per basis function and component: the nonzero derivative terms */
  int *sparse_t = NULL;
  double *sparse_c = NULL;
  size_t *sparse_n = NULL;
  ds_field_map *m = calloc(1, sizeof *m);
  if (!m) return ds_fail(err, DS_ENOMEM, "out of memory building the field map");
  atomic_init(&m->refs, 1);
  m->spec = *spec;
  m->ncirc = ncircuits;
  int D = spec->degree;
  m->nmono = (size_t)(D + 1) * (D + 2) * (D + 3) / 6;
  m->nbasis = (size_t)(D + 1) * (D + 1) - 1;
  m->nlow = (size_t)D * (D + 1) * (D + 2) / 6;
  m->nlow2 = (size_t)(D - 1) * D * (D + 1) / 6;
  m->nstations = (size_t)spec->stations * spec->stations * spec->stations;
  m->nrows = 3 * m->nstations;
  if (m->nrows < 2 * m->nbasis) {
    st = ds_fail(err, DS_EINVAL, "field map: %zu readings cannot fit %zu basis functions well; use more stations",
                 m->nrows, m->nbasis);
    goto fail;
  }
  m->expo = malloc(m->nmono * sizeof *m->expo);
  m->basis = calloc(m->nbasis * m->nmono, sizeof *m->basis);
  m->qr = malloc(m->nrows * m->nbasis * sizeof *m->qr);
  m->rdiag = malloc(m->nbasis * sizeof *m->rdiag);
  m->readings = malloc(ncircuits * m->nrows * sizeof *m->readings);
  m->coeffs = malloc(ncircuits * m->nmono * sizeof *m->coeffs);
  scratch = malloc((3 * m->nmono + m->nrows + m->nbasis + 9 * m->nlow + m->nstations) * sizeof *scratch);
  points = malloc(m->nstations * sizeof *points);
  sparse_t = malloc(3 * m->nbasis * m->nmono * sizeof *sparse_t);
  sparse_c = malloc(3 * m->nbasis * m->nmono * sizeof *sparse_c);
  sparse_n = malloc(3 * m->nbasis * sizeof *sparse_n);
  if (!m->expo || !m->basis || !m->qr || !m->rdiag || !m->readings || !m->coeffs || !scratch || !points || !sparse_t ||
      !sparse_c || !sparse_n) {
    st = ds_fail(err, DS_ENOMEM, "out of memory building the field map");
    goto fail;
  }
  memset(m->idx, -1, sizeof m->idx);
  size_t n = 0;
  for (int deg = 0; deg <= D; deg++)
    for (int a = deg; a >= 0; a--)
      for (int b = deg - a; b >= 0; b--) {
        int c = deg - a - b;
        m->idx[a][b][c] = (int)n;
        m->expo[n][0] = a, m->expo[n][1] = b, m->expo[n][2] = c;
        n++;
      }
  assert(n == m->nmono);
  if ((st = build_terms(m, err)) != DS_OK) goto fail;
  /* the harmonic basis, degrees 1..D: 2n + 1 per degree */
  double *work = scratch, *next = scratch + m->nmono, *t = scratch + 2 * m->nmono;
  double *derivs = scratch + 3 * m->nmono + m->nrows + m->nbasis, *clearance = derivs + 9 * m->nlow;
  size_t j = 0;
  for (int deg = 1; deg <= D; deg++) {
    for (int a = deg; a >= 0; a--) harmonic(m, a, deg - a, 0, m->basis + (j++) * m->nmono, work, next);
    for (int a = deg - 1; a >= 0; a--) harmonic(m, a, deg - 1 - a, 1, m->basis + (j++) * m->nmono, work, next);
  }
  assert(j == m->nbasis);
  /* design matrix: rows are the components of −∇h_j at each station. The
  ** harmonic polynomials are sparse: each one's first-derivative terms with
  ** a nonzero coefficient are listed once (in first_derivative's order, the
  ** products mult × h[p] formed as it forms them), so each entry is the
  ** same sum without its zero terms */
  for (size_t k = 0; k < m->nbasis; k++) {
    const double *h = m->basis + k * m->nmono;
    for (int i = 0; i < 3; i++) {
      size_t *cnt = &sparse_n[3 * k + (size_t)i], at = (3 * k + (size_t)i) * m->nmono;
      *cnt = 0;
      for (size_t q = m->group[i]; q < m->group[i + 1]; q++) {
        double cf = m->terms[q].mult * h[m->terms[q].p];
        if (cf == 0) continue;
        sparse_t[at + *cnt] = m->terms[q].t;
        sparse_c[at + *cnt] = cf;
        (*cnt)++;
      }
    }
  }
  for (size_t s = 0; s < m->nstations; s++) {
    double xi[3];
    station(m, s, xi);
    monomials_lookup(m, xi, m->nmono, t);
    for (size_t k = 0; k < m->nbasis; k++)
      for (int i = 0; i < 3; i++) {
        const size_t at = (3 * k + (size_t)i) * m->nmono, cnt = sparse_n[3 * k + (size_t)i];
        double sum = 0;
        for (size_t q = 0; q < cnt; q++) sum += sparse_c[at + q] * t[sparse_t[at + q]];
        m->qr[k * m->nrows + 3 * s + i] = -sum;
      }
  }
  /* the survey: Biot–Savart at every station, 1 A per circuit */
  for (size_t s = 0; s < m->nstations; s++) {
    double xi[3];
    station(m, s, xi);
    for (int i = 0; i < 3; i++) points[s][i] = xi[i] * spec->half_width_m;
  }
  for (size_t c = 0; c < ncircuits; c++) {
    double(*Bc)[3] = (double(*)[3])(m->readings + c * m->nrows);
    if ((st = ds_circuit_field_many(&circuits[c], m->nstations, (const double(*)[3])points, Bc, clearance, err)) != DS_OK)
      goto fail;
    for (size_t s = 0; s < m->nstations; s++)
      if (clearance[s] < 0.02) {
        const double *x = points[s];
        st = ds_fail(err, DS_EINVAL,
                     "field map: station (%g, %g, %g) mm is within 20 mm of circuit '%s'; survey a smaller volume",
                     x[0] * 1e3, x[1] * 1e3, x[2] * 1e3, circuits[c].name);
        goto fail;
      }
  }
  if ((st = qr_factor(m, err)) != DS_OK) goto fail;
  double *b = scratch + 2 * m->nmono, *a = b + m->nrows;
  m->max_residual = 0;
  for (size_t c = 0; c < ncircuits; c++) {
    memcpy(b, m->readings + c * m->nrows, m->nrows * sizeof *b);
    qr_solve(m, b, a);
    to_monomials(m, a, m->coeffs + c * m->nmono);
    /* residual at the stations (ds_field_map_eval's work, its derivative
    ** polynomials formed once per circuit) */
    ds_field_map_derivs(m, m->coeffs + c * m->nmono, derivs);
    for (size_t s = 0; s < m->nstations; s++) {
      ds_bfield v;
      ds_field_map_eval_derivs(m, derivs, 1, NULL, 0, points[s], &v);
      for (int i = 0; i < 3; i++)
        m->max_residual = fmax(m->max_residual, fabs(v.B[i] - m->readings[c * m->nrows + 3 * s + i]));
    }
  }
  free(scratch);
  free(points);
  free(sparse_t);
  free(sparse_c);
  free(sparse_n);
  *out = m;
  return DS_OK;
fail:
  free(scratch);
  free(points);
  free(sparse_t);
  free(sparse_c);
  free(sparse_n);
  free_map(m);
  return st;
}

ds_status ds_field_map_survey(const ds_field_map *m, double sigma_T, const double gain[3], ds_rng *rng, double *out,
                              ds_error *err) {
  memcpy(out, m->coeffs, m->ncirc * m->nmono * sizeof *out);
  if (sigma_T == 0 && gain[0] == 0 && gain[1] == 0 && gain[2] == 0) return DS_OK;
  double *b = malloc((m->nrows + m->nbasis + m->nmono) * sizeof *b);
  if (!b) return ds_fail(err, DS_ENOMEM, "out of memory for the field-map survey");
  double *a = b + m->nrows, *dp = a + m->nbasis;
  for (size_t c = 0; c < m->ncirc; c++) {
    const double *r = m->readings + c * m->nrows;
    /* the error of each reading: probe gain on its axis, white noise */
    for (size_t k = 0; k < m->nrows; k++) b[k] = gain[k % 3] * r[k] + sigma_T * ds_rng_normal(rng);
    qr_solve(m, b, a);
    to_monomials(m, a, dp);
    for (size_t i = 0; i < m->nmono; i++) out[c * m->nmono + i] += dp[i];
  }
  free(b);
  return DS_OK;
}
