/*
** tdt_reduce.c — tare subtraction, coefficient conversion and harmonic-fit
** rates of a TDT forced-oscillation record (tdt_reduce.h).
*/
#include "tdt_reduce.h"

#include <assert.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "angles.h"
#include "record_keys.h"
#include "tdt_rig.h"

ds_status ds_small_solve(double *A, double *b, int n, ds_error *err) {
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int r = c + 1; r < n; r++)
      if (fabs(A[r * n + c]) > fabs(A[p * n + c])) p = r;
    if (!(fabs(A[p * n + c]) > 1e-300)) return ds_fail(err, DS_EINVAL, "singular system in a least-squares fit");
    if (p != c) {
      for (int k = 0; k < n; k++) {
        double tmp = A[c * n + k];
        A[c * n + k] = A[p * n + k];
        A[p * n + k] = tmp;
      }
      double tmp = b[c];
      b[c] = b[p];
      b[p] = tmp;
    }
    for (int r = c + 1; r < n; r++) {
      double f = A[r * n + c] / A[c * n + c];
      for (int k = c; k < n; k++) A[r * n + k] -= f * A[c * n + k];
      b[r] -= f * b[c];
    }
  }
  for (int c = n - 1; c >= 0; c--) {
    double s = b[c];
    for (int k = c + 1; k < n; k++) s -= A[c * n + k] * b[k];
    b[c] = s / A[c * n + c];
  }
  return DS_OK;
}

/* The harmonic basis of a time grid: row k of phi holds 1, sin ωt_k,
** cos ωt_k, ..., sin Hωt_k, cos Hωt_k (m = 2H + 1), and A = Σ_k φ_k φ_kᵀ is
** the normal-equations matrix. Neither depends on the record fitted, only
** on the times and ω — and a campaign fits the encoder of every run on the
** same grid, three times a run (the reduction over the record, the
** integration and specific point methods over their whole-cycle window).
** So the bases are kept, process-wide, in a few slots under a lock, keyed
** on (ω, H, n, the n times byte for byte), and a fit is then only the m
** sums Σ_k φ_k x_k and an m × m solve. The numbers are those of the fused
** loop this replaced to the bit: φ by the same recurrence from the same
** ds_sincos_turn, and A and the sums accumulated sample by sample in the
** same order. A basis in use when its slot is taken stays alive until its
** last user lets it go (refs). */
typedef struct hbasis {
  size_t refs;
  int live;            /* still in a slot */
  unsigned long used;  /* last use, for the slot to replace */
  double omega;
  int H;
  size_t n;
  double *t;           /* n times: the key */
  double *phi;         /* n × m */
  double *phic;        /* the same, m × n (a column a row: the rates' loop over samples reads them in order) */
  double A[15 * 15];   /* m × m, both triangles */
} hbasis;

enum { HBASIS_SLOTS = 4 };
static hbasis *hbasis_slot[HBASIS_SLOTS];
static unsigned long hbasis_clock;
static pthread_mutex_t hbasis_lock = PTHREAD_MUTEX_INITIALIZER;

static void hbasis_free(hbasis *b) {
  if (!b) return;
  free(b->t);
  free(b->phi);
  free(b->phic);
  free(b);
}

static hbasis *hbasis_build(const double *t, size_t n, double omega, int H) {
  const int m = 2 * H + 1;
  hbasis *b = calloc(1, sizeof *b);
  if (!b) return NULL;
  b->t = malloc(n * sizeof *b->t);
  b->phi = malloc(n * (size_t)m * sizeof *b->phi);
  b->phic = malloc(n * (size_t)m * sizeof *b->phic);
  if (!b->t || !b->phi || !b->phic) {
    hbasis_free(b);
    return NULL;
  }
  memcpy(b->t, t, n * sizeof *t);
  b->omega = omega, b->H = H, b->n = n, b->refs = 1;
  /* Harmonics by the recurrence of sin/cos multiples (no 2H trig calls per
  ** sample), the fundamental's phase in turns (angles.h). */
  const double turns_per_s = omega / (2 * M_PI);
  double *A = b->A;
  for (size_t k = 0; k < n; k++) {
    double *phi = b->phi + k * (size_t)m;
    double s1, c1;
    ds_sincos_turn(turns_per_s * t[k], &s1, &c1);
    double s = s1, c = c1;
    phi[0] = 1;
    for (int h = 1; h <= H; h++) {
      phi[2 * h - 1] = s;
      phi[2 * h] = c;
      double sn = s * c1 + c * s1, cn = c * c1 - s * s1;
      s = sn, c = cn;
    }
    for (int i = 0; i < m; i++)
      for (int j = i; j < m; j++) A[i * m + j] += phi[i] * phi[j];
  }
  for (int i = 0; i < m; i++)
    for (int j = 0; j < i; j++) A[i * m + j] = A[j * m + i];
  for (size_t k = 0; k < n; k++)
    for (int i = 0; i < m; i++) b->phic[(size_t)i * n + k] = b->phi[k * (size_t)m + i];
  return b;
}

/* The basis of (t, n, ω, H), from a slot or built (and put in the least
** recently used slot); NULL when out of memory. Give it back with
** hbasis_release. */
static hbasis *hbasis_acquire(const double *t, size_t n, double omega, int H) {
  int rc = pthread_mutex_lock(&hbasis_lock);
  assert(rc == 0);
  hbasis *found = NULL;
  for (int i = 0; i < HBASIS_SLOTS && !found; i++) {
    hbasis *b = hbasis_slot[i];
    if (b && b->n == n && b->H == H && b->omega == omega && memcmp(b->t, t, n * sizeof *t) == 0) {
      b->refs++;
      b->used = ++hbasis_clock;
      found = b;
    }
  }
  rc = pthread_mutex_unlock(&hbasis_lock);
  assert(rc == 0);
  if (found) return found;
  hbasis *b = hbasis_build(t, n, omega, H);
  if (!b) return NULL;
  rc = pthread_mutex_lock(&hbasis_lock);
  assert(rc == 0);
  int victim = 0;
  for (int i = 0; i < HBASIS_SLOTS; i++) {
    if (!hbasis_slot[i]) {
      victim = i;
      break;
    }
    if (hbasis_slot[i]->used < hbasis_slot[victim]->used) victim = i;
  }
  hbasis *old = hbasis_slot[victim];
  if (old) {
    old->live = 0;
    if (old->refs == 0) hbasis_free(old);
  }
  b->live = 1;
  b->used = ++hbasis_clock;
  hbasis_slot[victim] = b;
  rc = pthread_mutex_unlock(&hbasis_lock);
  assert(rc == 0);
  return b;
}

static void hbasis_release(hbasis *b) {
  int rc = pthread_mutex_lock(&hbasis_lock);
  assert(rc == 0);
  assert(b->refs > 0);
  b->refs--;
  if (b->refs == 0 && !b->live) hbasis_free(b);
  rc = pthread_mutex_unlock(&hbasis_lock);
  assert(rc == 0);
}

/* b = Σ_k φ_k x_k with m a constant where it is inlined (the switch in
** basis_fit): the m sums stay in registers. Each is added sample by sample
** in order, as in the plain loop. */
static inline __attribute__((always_inline)) void basis_sums(const double *phi, const double *x, size_t n,
                                                             const int m, double *b) {
  double acc[15] = { 0 };
  for (size_t k = 0; k < n; k++) {
    const double *p = phi + k * (size_t)m;
#pragma GCC unroll 15
    for (int i = 0; i < m; i++) acc[i] += p[i] * x[k];
  }
  for (int i = 0; i < m; i++) b[i] = acc[i];
}

/* The fit on a basis: coef from A coef = Σ_k φ_k x_k. */
static ds_status basis_fit(const hbasis *hb, const double *x, double *coef, ds_error *err) {
  const int m = 2 * hb->H + 1;
  double A[15 * 15], b[15] = { 0 };
  memcpy(A, hb->A, (size_t)(m * m) * sizeof *A);
  switch (hb->H) {
  case 1: basis_sums(hb->phi, x, hb->n, 3, b); break;
  case 2: basis_sums(hb->phi, x, hb->n, 5, b); break;
  case 3: basis_sums(hb->phi, x, hb->n, 7, b); break;
  case 4: basis_sums(hb->phi, x, hb->n, 9, b); break;
  case 5: basis_sums(hb->phi, x, hb->n, 11, b); break;
  case 6: basis_sums(hb->phi, x, hb->n, 13, b); break;
  default: basis_sums(hb->phi, x, hb->n, 15, b); break;
  }
  ds_status st = ds_small_solve(A, b, m, err);
  if (st != DS_OK) return ds_error_prefix(err, "harmonic fit: "), st;
  memcpy(coef, b, (size_t)m * sizeof *coef);
  return DS_OK;
}

static ds_status check_fit(size_t n, int H, ds_error *err) {
  if (H < 1 || H > 7) return ds_fail(err, DS_EINVAL, "harmonics must be 1..7 (got %d)", H);
  int m = 2 * H + 1;
  if (n < (size_t)m) return ds_fail(err, DS_EINVAL, "harmonic fit needs at least %d samples (got %zu)", m, n);
  return DS_OK;
}

ds_status ds_harmonic_fit(const double *t, const double *x, size_t n, double omega, int H,
                          double *coef, ds_error *err) {
  ds_status st = check_fit(n, H, err);
  if (st != DS_OK) return st;
  /* Normal equations; the basis is well conditioned over whole or nearly
  ** whole cycles. */
  hbasis *hb = hbasis_acquire(t, n, omega, H);
  if (!hb) return ds_fail(err, DS_ENOMEM, "out of memory for a harmonic fit of %zu samples", n);
  st = basis_fit(hb, x, coef, err);
  hbasis_release(hb);
  return st;
}

/* Compiled for AVX2 and for the baseline, the one to run picked at load
** time: the four-sample vectors are one register there and two here. No
** fused multiply-add in either (AVX2 does not enable it): the same bits. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define RATES_HOT __attribute__((target_clones("avx2", "default")))
#else
#define RATES_HOT
#endif
typedef double v4d __attribute__((vector_size(32)));

/* ds_harmonic_eval's rate and acceleration sums on the basis' sines and
** cosines (the same numbers: the same recurrence from the same
** fundamental, the harmonics added in the same order), four samples at a
** time from the basis' columns. */
RATES_HOT static void basis_rates(const hbasis *hb, const double *coef, double *rate, double *accel) {
  const size_t n = hb->n;
  const int H = hb->H;
  const double omega = hb->omega;
  size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    v4d d1 = { 0, 0, 0, 0 }, d2 = { 0, 0, 0, 0 };
    for (int h = 1; h <= H; h++) {
      const double w = h * omega, mww = -w * w, a = coef[2 * h - 1], bb = coef[2 * h];
      v4d sv, cv;
      memcpy(&sv, hb->phic + (size_t)(2 * h - 1) * n + k, sizeof sv);
      memcpy(&cv, hb->phic + (size_t)(2 * h) * n + k, sizeof cv);
      d1 += w * (a * cv - bb * sv);
      d2 += mww * (a * sv + bb * cv);
    }
    memcpy(rate + k, &d1, sizeof d1);
    memcpy(accel + k, &d2, sizeof d2);
  }
  const int m = 2 * H + 1;
  for (; k < n; k++) {
    const double *phi = hb->phi + k * (size_t)m;
    double d1 = 0, d2 = 0;
    for (int h = 1; h <= H; h++) {
      double w = h * omega, s = phi[2 * h - 1], c = phi[2 * h];
      double a = coef[2 * h - 1], bb = coef[2 * h];
      d1 += w * (a * c - bb * s);
      d2 += -w * w * (a * s + bb * c);
    }
    rate[k] = d1, accel[k] = d2;
  }
}

ds_status ds_harmonic_fit_rates(const double *t, const double *x, size_t n, double omega, int H, double *coef,
                                double *rate, double *accel, ds_error *err) {
  ds_status st = check_fit(n, H, err);
  if (st != DS_OK) return st;
  hbasis *hb = hbasis_acquire(t, n, omega, H);
  if (!hb) return ds_fail(err, DS_ENOMEM, "out of memory for a harmonic fit of %zu samples", n);
  if ((st = basis_fit(hb, x, coef, err)) == DS_OK) basis_rates(hb, coef, rate, accel);
  hbasis_release(hb);
  return st;
}

void ds_harmonic_eval(const double *coef, int H, double omega, double t, double d[3]) {
  d[0] = coef[0], d[1] = 0, d[2] = 0;
  double s1, c1;
  ds_sincos_turn(omega / (2 * M_PI) * t, &s1, &c1);
  double s = s1, c = c1;
  for (int h = 1; h <= H; h++) {
    double w = h * omega;
    if (h > 1) {   /* sin/cos of hωt by the angle-addition recurrence */
      double sn = s * c1 + c * s1;
      c = c * c1 - s * s1;
      s = sn;
    }
    double a = coef[2 * h - 1], bb = coef[2 * h];
    d[0] += a * s + bb * c;
    d[1] += w * (a * c - bb * s);
    d[2] += -w * w * (a * s + bb * c);
  }
}

static ds_status need_meta(const ds_dataset *ds, const char *key, double *v, ds_error *err) {
  return ds_record_need(ds, key, v, "a record of facility.tdt_fo, which the TDT reduction reads,", err);
}

ds_status ds_tdt_fo_reduce(ds_dataset *ds, ds_error *err) {
  const char *const *on = ds_channel_balance, *const *off = ds_channel_tare;
  static const char *const cn[6] = { "CX", "CY", "CZ", "Cl", "Cm", "Cn" };
  const double *t = ds_dataset_values(ds, "t", err);
  const double *alpha = t ? ds_dataset_values(ds, "alpha", err) : NULL;
  const double *qbar = alpha ? ds_dataset_values(ds, "qbar", err) : NULL;
  if (!qbar) return err ? err->status : DS_ENOTFOUND;
  const double *Fon[6], *Foff[6];
  for (int i = 0; i < 6; i++) {
    if (!(Fon[i] = ds_dataset_values(ds, on[i], err))) return DS_ENOTFOUND;
    if (!(Foff[i] = ds_dataset_values(ds, off[i], err))) return DS_ENOTFOUND;
  }
  double freq, rho, H = 3;
  ds_body b;
  ds_tdt_geometry geo = { 0, 0 };
  memset(&b, 0, sizeof b);
  ds_status st;
  if ((st = need_meta(ds, DS_KEY_FREQUENCY, &freq, err)) || (st = need_meta(ds, DS_KEY_DENSITY, &rho, err)) ||
      (st = need_meta(ds, DS_KEY_REFERENCE_LENGTH, &b.diameter_m, err)) ||
      (st = need_meta(ds, DS_KEY_REFERENCE_AREA, &b.area_m2, err)) || (st = need_meta(ds, DS_KEY_CG_X, &b.cg_m[0], err)) ||
      (st = need_meta(ds, DS_KEY_CG_Y, &b.cg_m[1], err)) || (st = need_meta(ds, DS_KEY_CG_Z, &b.cg_m[2], err)) ||
      (st = need_meta(ds, DS_KEY_BALANCE_STATION, &geo.balance_x, err)))
    return st;
  ds_dataset_get_number(ds, DS_KEY_HARMONICS, &H);
  size_t n = ds->nsamples;
  if (n < 16) return ds_fail(err, DS_EINVAL, "the record has only %zu samples", n);

  /* q̄ is steady in a forced-oscillation run: its record mean is the
  ** transducer's best value and keeps transducer noise out of the
  ** coefficient histories. */
  double qm = 0;
  for (size_t k = 0; k < n; k++) qm += qbar[k];
  qm /= (double)n;
  if (!(qm > 0)) return ds_fail(err, DS_EINVAL, "mean dynamic pressure is %g Pa: a wind-off record cannot be reduced to coefficients", qm);
  double V = sqrt(2 * qm / rho);

  /* Channel storage may move when channels are added: add all first. */
  double *C[6], *CA, *CN, *ad, *add, *qh, *Vc;
  /* The coefficients and V are written by the first loops below, which
  ** cannot fail, and the rates by the harmonic fit (zeroed when it fails on
  ** a user's record): no zeroing pass. */
  for (int i = 0; i < 6; i++)
    if (!(C[i] = ds_dataset_add_unset(ds, cn[i], i < 3 ? "1" : "1", err))) return DS_ENOMEM;
  if (!(CA = ds_dataset_add_unset(ds, "CA", "1", err)) || !(CN = ds_dataset_add_unset(ds, "CN", "1", err)) ||
      !(ad = ds_dataset_add_unset(ds, "alpha_dot", "rad/s", err)) ||
      !(add = ds_dataset_add_unset(ds, "alpha_ddot", "rad/s^2", err)) || !(qh = ds_dataset_add_unset(ds, "qhat", "1", err)) ||
      !(Vc = ds_dataset_add_unset(ds, "V", "m/s", err)))
    return DS_ENOMEM;
  /* Re-fetch the inputs: ds_dataset_add may have reallocated the channel
  ** array (values themselves are separate allocations, but stay safe). */
  t = ds_dataset_values(ds, "t", err);
  alpha = ds_dataset_values(ds, "alpha", err);
  for (int i = 0; i < 6; i++) Fon[i] = ds_dataset_values(ds, on[i], err), Foff[i] = ds_dataset_values(ds, off[i], err);

  ds_tdt_tared_coefficients(&b, &geo, qm, Fon, Foff, n, C);
  for (size_t k = 0; k < n; k++) {
    CA[k] = -C[0][k];
    CN[k] = -C[2][k];
    Vc[k] = V;
  }
  int nh = (int)H;
  double coef[15];
  if ((st = ds_harmonic_fit_rates(t, alpha, n, 2 * M_PI * freq, nh, coef, ad, add, err)) != DS_OK) {
    /* a user's record the fit refused keeps its rate channels, zeroed */
    memset(ad, 0, n * sizeof *ad), memset(add, 0, n * sizeof *add), memset(qh, 0, n * sizeof *qh);
    return st;
  }
  for (size_t k = 0; k < n; k++) qh[k] = ad[k] * b.diameter_m / (2 * V);
  /* A model rolled 90° on the sting (tdt_rig.h): the sting's angle and
  ** rate are the model's sideslip and yaw rate, β = θ, r = −θ̇. */
  const char *axis = ds_dataset_get_text(ds, DS_KEY_AXIS);
  if (axis && strcmp(axis, "yaw") == 0) {
    double *be, *bd, *rh;
    if (!(be = ds_dataset_add(ds, "beta", "rad", err)) || !(bd = ds_dataset_add(ds, "beta_dot", "rad/s", err)) ||
        !(rh = ds_dataset_add(ds, "rhat", "1", err)))
      return DS_ENOMEM;
    const double *th = ds_dataset_values(ds, "alpha", err), *thd = ds_dataset_values(ds, "alpha_dot", err);
    const double *thh = ds_dataset_values(ds, "qhat", err);
    if (!th || !thd || !thh) return DS_ENOTFOUND;
    for (size_t k = 0; k < n; k++) be[k] = th[k], bd[k] = thd[k], rh[k] = -thh[k];
  }
  ds_record rec = { ds, DS_OK };
  ds_record_number(&rec, DS_KEY_QBAR_MEASURED, qm);
  ds_record_number(&rec, DS_KEY_VELOCITY_MEASURED, V);
  return ds_record_done(&rec, "tdt_reduce", err);
}
