/*
** fo_methods.c — integration method, specific point method and decay
** envelope (fo_methods.h).
*/
#include "fo_methods.h"

#include "response_surface.h"   /* sid_t_quantile */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "angles.h"
#include "record_keys.h"
#include "regression.h"
#include "smooth.h"
#include "tdt_reduce.h"

void sid_fo_opts_default(sid_fo_opts *o) {
  o->moment = "Cm";
  o->trim = 1;
  o->window = 0;
  o->coulomb = 0;
  o->tare = 1;
  o->smooth_cutoff = 0;
}

/* The whole-cycle window of a forced-oscillation record and its motion. */
typedef struct fo_window {
  const double *t, *cm;
  size_t n;          /* samples with t <= te */
  double t0, te;     /* te = t0 + N T */
  int ncycles;
  double trimmed;    /* fraction of a cycle dropped */
  double omega, A, phi, alpha0, k, V, cbar;
} fo_window;

static ds_status meta(const ds_dataset *ds, const char *key, double *v, ds_error *err) {
  return ds_record_need(ds, key, v, "a record of facility.tdt_fo or facility.tdt_fto", err);
}

static ds_status open_window(const ds_dataset *ds, const sid_fo_opts *o, const char *method, fo_window *w,
                             ds_error *err) {
  memset(w, 0, sizeof *w);
  double f;
  ds_status st;
  if ((st = meta(ds, DS_KEY_FREQUENCY, &f, err)) || (st = meta(ds, DS_KEY_REFERENCE_LENGTH, &w->cbar, err))) return st;
  if (!ds_dataset_get_number(ds, DS_KEY_VELOCITY_MEASURED, &w->V) && (st = meta(ds, DS_KEY_VELOCITY, &w->V, err))) return st;
  if (!(f > 0) || !(w->V > 0)) return ds_fail(err, DS_EINVAL, "frequency and velocity must be positive");
  const double *t = ds_dataset_values(ds, "t", err);
  const double *alpha = t ? ds_dataset_values(ds, "alpha", err) : NULL;
  const double *cm = alpha ? ds_dataset_values(ds, o->moment, err) : NULL;
  if (!cm) return err ? err->status : DS_ENOTFOUND;
  size_t n = ds->nsamples;
  if (n < 8) return ds_fail(err, DS_EINVAL, "the record has only %zu samples", n);
  double T = 1 / f;
  double span = (t[n - 1] - t[0]) / T;
  int N = (int)floor(span + 1e-6);
  if (N < 1) return ds_fail(err, DS_EINVAL, "%s: the record holds %.3g cycles; the method needs at least one whole cycle", method, span);
  w->trimmed = span - N;
  if (w->trimmed < 1e-6) w->trimmed = 0;
  if (w->trimmed > 0 && !o->trim)
    return ds_fail(err, DS_EINVAL,
                   "%s: the record holds %.4g cycles; the method uses whole cycles only (an incomplete cycle biases the "
                   "result towards one side of the alpha sweep): trim it, or pass trim = true to use the first %d",
                   method, span, N);
  w->t = t, w->cm = cm;
  w->t0 = t[0];
  w->te = t[0] + N * T;
  w->ncycles = N;
  size_t m = 0;
  while (m < n && t[m] <= w->te + 1e-9 * T) m++;
  w->n = m;
  w->omega = 2 * M_PI * f;
  /* Motion from the encoder over the same window: the first harmonic of a
  ** three-harmonic fit, so the higher harmonics a torque-driven motion may
  ** carry do not leak into it (the sampled window is not exactly
  ** orthogonal for them: it holds both end points, and the period need
  ** not be a whole number of samples). */
  double coef[15];
  if ((st = ds_harmonic_fit(t, alpha, m, w->omega, 3, coef, err)) != DS_OK) return st;
  w->alpha0 = coef[0];
  w->A = hypot(coef[1], coef[2]);
  w->phi = atan2(coef[2], coef[1]);
  if (!(w->A > 0)) return ds_fail(err, DS_EINVAL, "%s: the encoder shows no oscillation", method);
  w->k = w->omega * w->cbar / (2 * w->V);
  return DS_OK;
}

static void note_trim(const fo_window *w, sid_estimate *e) {
  if (w->trimmed > 0)
    snprintf(e->message, sizeof e->message, "trimmed %.3g of a cycle at the end: used %d whole cycles", w->trimmed, w->ncycles);
}

/* ∫_{t0}^{te} g dt by the trapezoidal rule on the samples g[0..], the last
** (partial) interval closed by linear interpolation at te between the last
** sample of the window and the next (g must hold that one when the record
** has it: ntot > w->n). */
static double integrate(const fo_window *w, size_t ntot, const double *g) {
  double s = 0;
  size_t m = w->n;
  for (size_t i = 0; i + 1 < m; i++) s += 0.5 * (w->t[i + 1] - w->t[i]) * (g[i] + g[i + 1]);
  double tl = w->t[m - 1];
  if (w->te > tl + 1e-12 && m < ntot) {
    double fr = (w->te - tl) / (w->t[m] - tl);
    double gl = g[m - 1], gn = g[m];
    double ge = gl + fr * (gn - gl);
    s += 0.5 * (w->te - tl) * (gl + ge);
  }
  return s;
}

/* The record's phase table: sin, cos of ωt_i + φ. */
typedef struct phase_tab {
  const double *s, *c;
  double mean;
} phase_tab;

static void put(sid_estimate *e, const char *name, double v, double se) {
  sid_param *p = sid_estimate_add(e, name);
  if (p) p->value = v, p->std_error = se;
}

ds_status sid_fo_integration(const ds_dataset *ds, const sid_fo_opts *o, sid_estimate *e, ds_error *err) {
  sid_fo_opts def;
  if (!o) sid_fo_opts_default(&def), o = &def;
  fo_window w;
  ds_status st = open_window(ds, o, "integration method", &w, err);
  if (st != DS_OK) return st;
  double NT = w.te - w.t0;
  /* sin and cos of the motion phase at each sample used (the window and
  ** the one sample past its end that closes the last partial interval). */
  size_t nt = w.n < ds->nsamples ? w.n + 1 : w.n;
  double *tab = malloc(4 * nt * sizeof *tab);
  if (!tab) return ds_fail(err, DS_ENOMEM, "out of memory");
  const double turns_per_s = w.omega / (2 * M_PI), phase_turns = w.phi / (2 * M_PI);
  for (size_t i = 0; i < nt; i++) ds_sincos_turn(turns_per_s * w.t[i] + phase_turns, &tab[i], &tab[nt + i]);
  phase_tab pt = { tab, tab + nt, 0 };
  double cm0 = integrate(&w, ds->nsamples, w.cm) / NT;
  pt.mean = cm0;
  /* the integrands (Cm − mean) sin and (Cm − mean) cos of the phase */
  double *gs = tab + 2 * nt, *gc = tab + 3 * nt;
  for (size_t i = 0; i < nt; i++) gs[i] = (w.cm[i] - pt.mean) * pt.s[i], gc[i] = (w.cm[i] - pt.mean) * pt.c[i];
  double in = 2 * integrate(&w, ds->nsamples, gs) / (w.A * NT);
  double out = 2 * integrate(&w, ds->nsamples, gc) / (w.A * NT);
  double cmq = out / w.k;
  /* Standard errors: the integrals are the least-squares projections of Cm on
  ** {1, sin, cos} over whole cycles, so with residual variance s² over n
  ** samples var(in-phase) = 2 s²/(n A²), var(Cm0) = s²/n. */
  double ss = 0;
  for (size_t i = 0; i < w.n; i++) {
    double r = w.cm[i] - (cm0 + in * w.A * pt.s[i] + out * w.A * pt.c[i]);
    ss += r * r;
  }
  free(tab);
  size_t n = w.n;
  double s2 = n > 3 ? ss / (double)(n - 3) : NAN;
  snprintf(e->model, sizeof e->model, "%s = Cm0 + Cma (alpha - alpha0) + Cmq qhat, %d whole cycles", o->moment, w.ncycles);
  /* The mean is the paper's Cm0(α0), the moment at the mean attitude; Cm0
  ** proper is the intercept at α = 0 of the linear model, comparable with
  ** regression's and with the truth. */
  double se_a = sqrt(2 * s2 / (double)n) / w.A;
  put(e, "Cm0", cm0 - in * w.alpha0, hypot(sqrt(s2 / (double)n), se_a * w.alpha0));
  put(e, "Cm_alpha0", cm0, sqrt(s2 / (double)n));
  put(e, "Cma", in, se_a);
  put(e, "Cmq", cmq, sqrt(2 * s2 / (double)n) / (w.A * w.k));
  e->nsamples = n;
  e->fit_error = sqrt(s2);
  note_trim(&w, e);
  sid_estimate_set_truth(e, ds);
  return DS_OK;
}

/* The normal equations of the local polynomial: A = Σ φφᵀ, b = Σ φ Cm over
** samples i0..i1−1, φ = (1, x, …, x^{p−1}). A's lower triangle is its upper
** one mirrored: the same sums of the same products (φ_r φ_c = φ_c φ_r
** exactly), so the same numbers as the full double loop at half its work. */
static inline __attribute__((always_inline)) void local_sums(const double *t, const double *cm, size_t i0, size_t i1,
                                                             double tp, double h, const int p, double *A, double *b) {
  for (size_t i = i0; i < i1; i++) {
    double x = (t[i] - tp) / h, phi[7];
    phi[0] = 1;
    for (int j = 1; j < p; j++) phi[j] = phi[j - 1] * x;
    for (int r = 0; r < p; r++) {
      b[r] += phi[r] * cm[i];
      for (int c = r; c < p; c++) A[r * p + c] += phi[r] * phi[c];
    }
  }
  for (int r = 1; r < p; r++)
    for (int c = 0; c < r; c++) A[r * p + c] = A[c * p + r];
}

/* Value at time tp of a local degree-6 polynomial fitted to the samples
** within ±h (the degree drops when the window holds few samples). */
static ds_status local_value(const fo_window *w, size_t ntot, double tp, double h, double *v, ds_error *err) {
  const double *t = w->t;
  /* First sample >= tp - h by bisection on the uniform-or-not time axis. */
  size_t lo = 0, hi = ntot;
  while (lo < hi) {
    size_t mid = (lo + hi) / 2;
    if (t[mid] < tp - h) lo = mid + 1;
    else hi = mid;
  }
  size_t i0 = lo, i1 = lo;
  while (i1 < ntot && t[i1] <= tp + h) i1++;
  size_t m = i1 - i0;
  int deg = 6;
  while (deg > 0 && (size_t)(deg + 3) > m) deg--;
  if (m < 1) return ds_fail(err, DS_EINVAL, "specific point method: no samples near t=%.4g s", tp);
  int p = deg + 1;
  double A[49] = { 0 }, b[7] = { 0 };
  if (p == 7) local_sums(t, w->cm, i0, i1, tp, h, 7, A, b);   /* the usual degree: the loops unrolled */
  else local_sums(t, w->cm, i0, i1, tp, h, p, A, b);
  ds_status st = ds_small_solve(A, b, p, err);
  if (st != DS_OK) return st;
  *v = b[0];
  return DS_OK;
}

/* t_{dof}(0.97725), the quantile the specific-point bound is widened by:
** the last one kept per thread, since a campaign asks for the same number
** of cycles run after run and the quantile's continued fraction costs a
** tenth of the method. */
static double t_quantile_2sigma(double dof) {
  static _Thread_local double last_dof = -1, last_value;
  if (dof != last_dof) {
    last_value = sid_t_quantile(0.5 * (1 + erf(2 / M_SQRT2)), dof);
    last_dof = dof;
  }
  return last_value;
}

ds_status sid_fo_specific_point(const ds_dataset *ds, const sid_fo_opts *o, sid_estimate *e, ds_error *err) {
  sid_fo_opts def;
  if (!o) sid_fo_opts_default(&def), o = &def;
  fo_window w;
  ds_status st = open_window(ds, o, "specific point method", &w, err);
  if (st != DS_OK) return st;
  double T = 2 * M_PI / w.omega;
  double h = (o->window > 0 ? o->window : 0.025) * T;
  size_t ntot = ds->nsamples;
  /* Phase 0 is reached at t = (2πj − φ)/ω; the first one at or after t0
  ** (+ the half window, so every local fit has its full window). */
  double tstart = w.t0 + h;
  double j0 = ceil((w.omega * tstart + w.phi) / (2 * M_PI) - 1e-9);
  double *val = malloc(4 * (size_t)(w.ncycles + 1) * sizeof *val);
  if (!val) return ds_fail(err, DS_ENOMEM, "out of memory");
  int nc = 0;
  double tend = w.t[ntot - 1] - h;
  for (int j = 0; j <= w.ncycles; j++) {
    double tc = (2 * M_PI * (j0 + j) - w.phi) / w.omega;   /* q_max */
    if (tc + 0.75 * T > tend) break;
    for (int q = 0; q < 4; q++) {
      st = local_value(&w, ntot, tc + q * 0.25 * T, h, &val[4 * nc + q], err);
      if (st != DS_OK) {
        free(val);
        return st;
      }
    }
    nc++;
  }
  if (nc < 1) {
    free(val);
    return ds_fail(err, DS_EINVAL, "specific point method: the record holds no complete cycle of specific points");
  }
  /* Per cycle: q_max (0), q̇_min = α max (T/4), q_min (T/2), q̇_max = α min (3T/4). */
  double s0 = 0, s0q = 0, sq = 0, sqq = 0, sa = 0, saa = 0;
  for (int c = 0; c < nc; c++) {
    double qmax = val[4 * c], qdmin = val[4 * c + 1], qmin = val[4 * c + 2], qdmax = val[4 * c + 3];
    double cm0 = 0.5 * (qmax + qmin);
    double cmq = (qmax - qmin) / (2 * w.k * w.A);
    double cma = -(qdmax - qdmin) / (2 * w.A);
    s0 += cm0, s0q += cm0 * cm0, sq += cmq, sqq += cmq * cmq, sa += cma, saa += cma * cma;
  }
  free(val);
  double N = nc;
  double m0 = s0 / N, mq = sq / N, ma = sa / N;
  /* The cycle scatter / √N is a standard error with only N − 1 (6–7)
  ** degrees of freedom: ±2 of it covers P(|t_{N−1}| < 2) = 91 %, not the
  ** 95.45 % the ±2σ of every other method means. So the bound is widened
  ** by t_{N−1}(0.97725) / 2 (×1.19 for 8 cycles): ±2 std_error is then the
  ** exact 95.45 % Student interval (tests/c/test_fo_coverage.c). */
  double widen = N > 1 ? 0.5 * t_quantile_2sigma(N - 1) : NAN;
  double se = N > 1 ? widen / sqrt(N * (N - 1)) : NAN;
  snprintf(e->model, sizeof e->model, "%s at q_max, q_min, qdot_max, qdot_min; %d cycles", o->moment, nc);
  double se0 = se * sqrt(fmax(0, s0q - N * m0 * m0)), sea = se * sqrt(fmax(0, saa - N * ma * ma));
  put(e, "Cm0", m0 - ma * w.alpha0, hypot(se0, sea * w.alpha0));
  put(e, "Cm_alpha0", m0, se0);
  put(e, "Cma", ma, sea);
  put(e, "Cmq", mq, se * sqrt(fmax(0, sqq - N * mq * mq)));
  e->nsamples = w.n;
  note_trim(&w, e);
  sid_estimate_set_truth(e, ds);
  return DS_OK;
}

/* ------------------------------------------------------------ decay envelope */

ds_status sid_decay_fit(const double *t, const double *x, size_t n, double drop, sid_decay *d, ds_error *err) {
  memset(d, 0, sizeof *d);
  if (n < 16) return ds_fail(err, DS_EINVAL, "decay fit: the record has only %zu samples", n);
  /* The oscillation's centre: the mean of the last half is biased by the
  ** decay; use the midpoint of successive extrema instead once they are
  ** found. Start from the record mean to find the extrema. */
  double mean = 0;
  for (size_t i = 0; i < n; i++) mean += x[i];
  mean /= (double)n;
  /* Extrema: samples that are the maximum (minimum) of a ±3-sample
  ** neighbourhood, refined by a parabola through the three nearest. */
  size_t cap = n / 4 + 4, ne = 0;
  double *te = malloc(2 * cap * sizeof *te), *ve = te ? te + cap : NULL;
  if (!te) return ds_fail(err, DS_ENOMEM, "out of memory");
  const size_t nb = 3;
  for (size_t i = nb; i + nb < n && ne < cap; i++) {
    int ismax = 1, ismin = 1;
    for (size_t j = i - nb; j <= i + nb; j++) {
      if (j == i) continue;
      if (x[j] >= x[i]) ismax = 0;
      if (x[j] <= x[i]) ismin = 0;
    }
    if (!ismax && !ismin) continue;
    double y0 = x[i - 1], y1 = x[i], y2 = x[i + 1];
    double den = y0 - 2 * y1 + y2;
    double dx = den != 0 ? 0.5 * (y0 - y2) / den : 0;
    double h = t[i + 1] - t[i];
    te[ne] = t[i] + dx * h;
    ve[ne] = y1 - 0.25 * (y0 - y2) * dx;
    /* Alternate max/min only: noise can make twin extrema. */
    if (ne > 0 && ((ve[ne] > mean) == (ve[ne - 1] > mean))) {
      if (fabs(ve[ne] - mean) > fabs(ve[ne - 1] - mean)) te[ne - 1] = te[ne], ve[ne - 1] = ve[ne];
      continue;
    }
    ne++;
  }
  if (ne < 4) {
    free(te);
    return ds_fail(err, DS_EINVAL, "decay fit: found only %zu extrema (the record must hold at least two cycles of oscillation)", ne);
  }
  /* Centre from consecutive extrema: for a damped oscillation about c,
  ** (v_i − c) = −r (v_{i−1} − c) with r = e^{−σT/2}; solving for two pairs
  ** is noise-sensitive, so use the least-squares line v_i = a + b v_{i−1}
  ** and c = a / (1 − b). */
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 1; i < ne; i++) {
    sx += ve[i - 1], sy += ve[i], sxx += ve[i - 1] * ve[i - 1], sxy += ve[i - 1] * ve[i];
  }
  double m = (double)(ne - 1);
  double bb = (m * sxy - sx * sy) / (m * sxx - sx * sx);
  double aa = (sy - bb * sx) / m;
  double c = fabs(1 - bb) > 1e-12 ? aa / (1 - bb) : mean;
  double N = (double)ne;
  /* Half periods between extrema: t_i = t_0 + i π/ω_d, least squares. */
  double Si = 0, Sii = 0, Sit = 0, Stt2 = 0;
  for (size_t i = 0; i < ne; i++) Si += (double)i, Sii += (double)i * (double)i, Sit += (double)i * te[i], Stt2 += te[i];
  double dslope = (N * Sit - Si * Stt2) / (N * Sii - Si * Si);
  double dic = (Stt2 - dslope * Si) / N;
  double rr = 0;
  for (size_t i = 0; i < ne; i++) {
    double e = te[i] - (dic + dslope * (double)i);
    rr += e * e;
  }
  double s2t = ne > 2 ? rr / (N - 2) : NAN;
  double dslope_se = sqrt(s2t * N / (N * Sii - Si * Si));
  d->omega_d = M_PI / dslope;
  d->omega_se = M_PI * dslope_se / (dslope * dslope);
  d->mean = c;
  d->nextrema = (int)ne;
  if (!(drop < 0)) {
    /* Amplitude recurrence a_{i+1} = r a_i − d over consecutive extrema. */
    double Sx = 0, Sy = 0, Sxx = 0, Sxy = 0, m2 = 0;
    for (size_t i = 1; i < ne; i++) {
      double xa = fabs(ve[i - 1] - c), ya = fabs(ve[i] - c);
      Sx += xa, Sy += ya, Sxx += xa * xa, Sxy += xa * ya, m2 += 1;
    }
    double r, dd, r_se;
    if (isnan(drop)) {
      double den2 = m2 * Sxx - Sx * Sx;
      r = (m2 * Sxy - Sx * Sy) / den2;
      dd = (r * Sx - Sy) / m2;
      double res2 = 0;
      for (size_t i = 1; i < ne; i++) {
        double e = fabs(ve[i] - c) - (r * fabs(ve[i - 1] - c) - dd);
        res2 += e * e;
      }
      r_se = sqrt(res2 / fmax(1, m2 - 2) * m2 / den2);
    } else {
      dd = drop;
      r = (Sxy + dd * Sx) / Sxx;
      double res2 = 0;
      for (size_t i = 1; i < ne; i++) {
        double e = fabs(ve[i] - c) - (r * fabs(ve[i - 1] - c) - dd);
        res2 += e * e;
      }
      r_se = sqrt(res2 / fmax(1, m2 - 1) / Sxx);
    }
    free(te);
    if (!(r > 0 && r < 1.5)) return ds_fail(err, DS_EINVAL, "decay fit: half-cycle amplitude ratio %g is not a decay", r);
    double half = M_PI / d->omega_d;
    d->sigma = -log(r) / half;
    d->sigma_se = r_se / (r * half);
    d->drop = dd;
    return DS_OK;
  }
  /* ln|v − c| = const − σ t: least squares over all extrema. */
  double St = 0, Sl = 0, Stt = 0, Stl = 0;
  for (size_t i = 0; i < ne; i++) {
    double l = log(fabs(ve[i] - c));
    St += te[i], Sl += l, Stt += te[i] * te[i], Stl += te[i] * l;
  }
  double den = N * Stt - St * St;
  double slope = (N * Stl - St * Sl) / den;
  double icpt = (Sl - slope * St) / N;
  double res = 0;
  for (size_t i = 0; i < ne; i++) {
    double l = log(fabs(ve[i] - c)) - (icpt + slope * te[i]);
    res += l * l;
  }
  double s2 = ne > 2 ? res / (N - 2) : NAN;
  d->sigma = -slope;
  d->sigma_se = sqrt(s2 * N / den);
  d->drop = 0;
  free(te);
  return DS_OK;
}

/* The free-to-oscillate conditions every FTO reduction needs: the rig's
** pivot inertia and reference geometry, and the dynamic pressure and speed
** as the tunnel measured them (the set values when a record has none). */
static ds_status fto_conditions(const ds_dataset *ds, double *IP, double *qbar, double *V, double *cbar, double *S,
                                ds_error *err) {
  ds_status st;
  if ((st = meta(ds, DS_KEY_PIVOT_INERTIA, IP, err)) || (st = meta(ds, DS_KEY_REFERENCE_LENGTH, cbar, err)) ||
      (st = meta(ds, DS_KEY_REFERENCE_AREA, S, err)))
    return st;
  if (!ds_dataset_get_number(ds, DS_KEY_QBAR_MEASURED, qbar) && (st = meta(ds, DS_KEY_QBAR, qbar, err))) return st;
  if (!ds_dataset_get_number(ds, DS_KEY_VELOCITY_MEASURED, V) && (st = meta(ds, DS_KEY_VELOCITY, V, err))) return st;
  return DS_OK;
}

/* A free-to-oscillate record of a model rolled 90° on the sting (metadata
** axis = "yaw", tdt_rig.h): the pivot's θ is β and θ̇ = −r, and the
** aerodynamic moment about the pivot is −q̄Sc̄ Cn. With Cn = Cn0 + Cnβ β +
** Cnr r̂ the pivot sees −Cn0 − Cnβ θ + Cnr θ̇c̄/(2V) where a pitch record
** sees Cm0 + Cmα θ + Cmq θ̇c̄/(2V): the same reduction with
** (Cn0, Cnb, Cnr) = (−Cm0, −Cma, Cmq). */
static int yaw_record(const ds_dataset *ds) {
  const char *axis = ds_dataset_get_text(ds, DS_KEY_AXIS);
  return axis && strcmp(axis, "yaw") == 0;
}

ds_status sid_fto_decay(const ds_dataset *ds, const sid_fo_opts *o, sid_estimate *e, ds_error *err) {
  double IP, qbar, V, cbar, S;
  ds_status st;
  if ((st = fto_conditions(ds, &IP, &qbar, &V, &cbar, &S, err))) return st;
  const double *t = ds_dataset_values(ds, "t", err);
  const double *a = t ? ds_dataset_values(ds, "alpha", err) : NULL;
  if (!a) return err->status;
  sid_fo_opts def;
  if (!o) sid_fo_opts_default(&def), o = &def;
  sid_decay on, off = { 0 };
  const double *ta = o->tare && ds_dataset_find(ds, "tare_alpha") ? ds_dataset_values(ds, "tare_alpha", err) : NULL;
  double Tc = 0;
  if (o->coulomb) {
    /* Mechanism first: the wind-off decay gives σ_off and the Coulomb
    ** torque; the wind-on fit then uses the drop that torque causes at the
    ** wind-on stiffness. */
    if (!ta) return ds_fail(err, DS_EINVAL, "decay envelope with coulomb = true needs the wind-off tare (tare_alpha)");
    if ((st = sid_decay_fit(t, ta, ds->nsamples, NAN, &off, err)) != DS_OK) return ds_error_prefix(err, "wind-off tare: "), st;
    double k_off = IP * (off.omega_d * off.omega_d + off.sigma * off.sigma);
    Tc = fmax(0, off.drop) * k_off / 2;
    sid_decay first;
    if ((st = sid_decay_fit(t, a, ds->nsamples, -1, &first, err)) != DS_OK) return ds_error_prefix(err, "wind on: "), st;
    double k_on = IP * (first.omega_d * first.omega_d + first.sigma * first.sigma);
    if ((st = sid_decay_fit(t, a, ds->nsamples, 2 * Tc / k_on, &on, err)) != DS_OK) return ds_error_prefix(err, "wind on: "), st;
  } else {
    if ((st = sid_decay_fit(t, a, ds->nsamples, -1, &on, err)) != DS_OK) return ds_error_prefix(err, "wind on: "), st;
    if (ta && (st = sid_decay_fit(t, ta, ds->nsamples, -1, &off, err)) != DS_OK)
      return ds_error_prefix(err, "wind-off tare: "), st;
  }
  double c_aero = 2 * IP * (on.sigma - off.sigma);
  double k_aero = IP * (on.omega_d * on.omega_d + on.sigma * on.sigma - off.omega_d * off.omega_d - off.sigma * off.sigma);
  double qSc = qbar * S * cbar;
  double cmq = -c_aero * 2 * V / (qSc * cbar);
  double cma = -k_aero / qSc;
  double se_c = 2 * IP * hypot(on.sigma_se, off.sigma_se);
  double se_k = IP * hypot(2 * on.omega_d * on.omega_se, 2 * off.omega_d * off.omega_se);
  snprintf(e->model, sizeof e->model, "decay envelope: sigma_on %.5g 1/s, sigma_off %.5g 1/s, %d + %d extrema",
           on.sigma, off.sigma, on.nextrema, off.nextrema);
  const int yaw = yaw_record(ds);
  put(e, yaw ? "Cnb" : "Cma", yaw ? -cma : cma, se_k / qSc);
  put(e, yaw ? "Cnr" : "Cmq", cmq, se_c * 2 * V / (qSc * cbar));
  /* The mechanism as the tare saw it (truth.friction.* / truth.spring are
  ** in a simulated data set's metadata for comparison). */
  double c_mech = 2 * IP * off.sigma;
  put(e, "friction_viscous", c_mech, 2 * IP * off.sigma_se);
  if (o->coulomb) put(e, "friction_coulomb", Tc, NAN);
  if (ta) put(e, "spring", IP * (off.omega_d * off.omega_d + off.sigma * off.sigma), se_k);
  e->nsamples = ds->nsamples;
  if (!ta) snprintf(e->message, sizeof e->message, "no wind-off tare used: mechanical damping not removed");
  sid_estimate_set_truth(e, ds);
  return DS_OK;
}

/* ------------------------------------------------------------ FTO regression */

/* Least squares of y on the columns of X (column-major n×p), into theta
** and, when e is given, the named parameters of e (with standard errors). */
static ds_status ls(const double *X, const double *y, size_t n, size_t p, const char *const *labels,
                    double *theta, sid_estimate *e, const char *const *names, ds_error *err) {
  sid_regression_options ro;
  sid_regression_defaults(&ro);
  ro.colored_bounds = e != NULL;
  sid_ls_result r;
  memset(&r, 0, sizeof r);
  ds_status st = sid_ls_fit(X, y, n, p, NULL, 1, 1, labels, &ro, &r, err);
  if (st != DS_OK) return st;
  for (size_t j = 0; j < p; j++) {
    theta[j] = r.theta[j];
    if (e) {
      sid_param *q = sid_estimate_add(e, names[j]);
      if (q) {
        q->value = r.theta[j];
        q->std_error = sqrt(r.cov[j * p + j]);
        if (r.cov_colored) q->std_error_colored = sqrt(r.cov_colored[j * p + j]);
        snprintf(q->regressor, sizeof q->regressor, "%s", labels[j]);
      }
    }
  }
  if (e) {
    e->fit_error = sqrt(r.s2);
    e->r2 = r.r2;
    e->nsamples = n;
  }
  sid_ls_result_free(&r);
  return DS_OK;
}

ds_status sid_fto_regression(const ds_dataset *ds, const sid_fo_opts *o, sid_estimate *e, ds_error *err) {
  sid_fo_opts def;
  if (!o) sid_fo_opts_default(&def), o = &def;
  double IP, qbar, V, cbar, S, dt;
  ds_status st;
  if ((st = fto_conditions(ds, &IP, &qbar, &V, &cbar, &S, err))) return st;
  if ((st = ds_dataset_sample_interval(ds, &dt, err)) != DS_OK) return st;
  const double *a = ds_dataset_values(ds, "alpha", err);
  if (!a) return err->status;
  const double *ta = o->tare && ds_dataset_find(ds, "tare_alpha") ? ds_dataset_values(ds, "tare_alpha", err) : NULL;
  size_t n = ds->nsamples;
  /* Smoothing leaves its largest errors at the record ends: the regression
  ** uses the middle, dropping 5 % at each end. */
  size_t i0 = n / 20, m = n - 2 * i0;
  if (m < 32) return ds_fail(err, DS_EINVAL, "FTO regression: the record has only %zu samples", n);
  double *w = malloc((6 * n + 5 * m) * sizeof *w);
  if (!w) return ds_fail(err, DS_ENOMEM, "out of memory");
  double *as = w, *ad = w + n, *add = w + 2 * n, *bs = w + 3 * n, *bd = w + 4 * n, *bdd = w + 5 * n;
  double *X = w + 6 * n, *y = X + 4 * m;
  sid_smooth_options so;
  sid_smooth_defaults(&so);
  if (o->smooth_cutoff > 0) so.cutoff_hz = o->smooth_cutoff;
  sid_smooth_result sr;
  double mech[4] = { 0, 0, 0, 0 }, eps = 1;
  int pm = o->coulomb ? 4 : 3;
  if ((st = sid_smooth(a, n, dt, &so, as, ad, add, &sr, err)) != DS_OK) goto done;
  if (ta) {
    /* The mechanism from the wind-off decay: I_P α̈ = m0 + m1 α + m2 α̇
    ** [+ m3 tanh(α̇/ε)], spring, viscous and (optionally) Coulomb. */
    if ((st = sid_smooth(ta, n, dt, &so, bs, bd, bdd, NULL, err)) != DS_OK) goto done;
    double rmax = 0;
    for (size_t i = 0; i < n; i++) rmax = fmax(rmax, fabs(bd[i]));
    eps = 0.01 * fmax(rmax, 1e-9);   /* sign(α̇) smoothed over 1 % of the peak rate */
    for (size_t k = 0; k < m; k++) {
      size_t i = i0 + k;
      X[k] = 1, X[m + k] = bs[i], X[2 * m + k] = bd[i];
      if (pm == 4) X[3 * m + k] = tanh(bd[i] / eps);
      y[k] = IP * bdd[i];
    }
    static const char *const mlab[] = { "1", "alpha", "alpha_dot", "sign(alpha_dot)" };
    if ((st = ls(X, y, m, (size_t)pm, mlab, mech, NULL, NULL, err)) != DS_OK) {
      ds_error_prefix(err, "FTO regression, wind-off mechanism: ");
      goto done;
    }
  }
  /* Aerodynamic moment coefficient: what the mechanism does not explain.
  ** On a yaw record (yaw_record) the pivot moment is −q̄Sc̄ Cn, β = θ and
  ** r̂ = −θ̇c̄/(2V). */
  const int yaw = yaw_record(ds);
  const double sign = yaw ? -1 : 1;
  double qSc = qbar * S * cbar;
  for (size_t k = 0; k < m; k++) {
    size_t i = i0 + k;
    double Mm = mech[0] + mech[1] * as[i] + mech[2] * ad[i] + (pm == 4 ? mech[3] * tanh(ad[i] / eps) : 0);
    y[k] = sign * (IP * add[i] - Mm) / qSc;
    X[k] = 1, X[m + k] = as[i], X[2 * m + k] = sign * ad[i] * cbar / (2 * V);
  }
  static const char *const lab[] = { "1", "alpha", "qhat" }, *const lab_yaw[] = { "1", "beta", "rhat" };
  static const char *const names[] = { "Cm0", "Cma", "Cmq" }, *const names_yaw[] = { "Cn0", "Cnb", "Cnr" };
  double th[3];
  if ((st = ls(X, y, m, 3, yaw ? lab_yaw : lab, th, e, yaw ? names_yaw : names, err)) != DS_OK) goto done;
  if (ta) {
    sid_param *q;
    if ((q = sid_estimate_add(e, "spring"))) q->value = -mech[1];
    if ((q = sid_estimate_add(e, "friction_viscous"))) q->value = -mech[2];
    if (pm == 4 && (q = sid_estimate_add(e, "friction_coulomb"))) q->value = -mech[3];
  }
  snprintf(e->model, sizeof e->model, "%s; smoothing cutoff %.3g Hz",
           yaw ? "I_P beta_ddot - M_mech = -qbar S c (Cn0 + Cnb beta + Cnr rhat)"
               : "I_P alpha_ddot - M_mech = qbar S c (Cm0 + Cma alpha + Cmq qhat)",
           sr.cutoff_hz);
  if (!ta) snprintf(e->message, sizeof e->message, "no wind-off tare used: mechanical damping not removed");
  sid_estimate_set_truth(e, ds);
done:
  free(w);
  return st;
}
