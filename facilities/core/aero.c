/*
** aero.c — the "true" aerodynamic models of a simulation (aero.h): linear
** derivatives, total-angle-of-attack tables for axisymmetric capsules, and
** the nonlinear capsule damping Cmq(αT) = C0 [1 − (αT/αz)²].
**
** Every model is linear in α̇̂ and β̇̂, so ds_aero_eval returns those partials
** and the equations of motion solve for α̇, β̇ implicitly (rigid_body.c).
** Parameters live in one array of doubles addressed by name, so that a
** clone is a memcpy and estimators/campaigns reach every number by name.
*/
#include "aero.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "angles.h"
/* Linear model parameters, in this order in ds_aero.p. */
enum {
  P_CA, P_CN0, P_CNa, P_CNadot, P_CY0, P_CYb, P_CYbdot, P_Cl0, P_Clp, P_Cm0, P_Cma, P_Cmq, P_Cmadot,
  P_Cn0, P_Cnb, P_Cnr, P_Cnbdot, P_C0, P_alpha_z, P_LINEAR_COUNT
};
static const char *const linear_names[P_LINEAR_COUNT] = {
  "CA",  "CN0", "CNa", "CNadot", "CY0", "CYb", "CYbdot", "Cl0", "Clp", "Cm0",
  "Cma", "Cmq", "Cmadot", "Cn0", "Cnb", "Cnr", "Cnbdot", "C0", "alpha_z",
};

/* Table models: these scalars first, then the columns CA[1..n], CN[..],
** Cm[..], Cmq[..] (1-based names, as a Lua user counts). */
enum { T_Cl0, T_Clp, T_Cmadot, T_C0, T_alpha_z, T_SCALAR_COUNT };
static const char *const table_scalar_names[T_SCALAR_COUNT] = { "Cl0", "Clp", "Cmadot", "C0", "alpha_z" };
static const char *const table_columns[4] = { "CA", "CN", "Cm", "Cmq" };

#define NAME_LEN 24

struct ds_aero {
  ds_aero_kind kind;
  size_t nparam;
  double *p;            /* nparam values */
  char (*names)[NAME_LEN]; /* nparam names */
  /* table only */
  size_t n;
  double *alpha;        /* n angles, rad */
  int extrapolate;
};

static ds_aero *alloc_aero(ds_aero_kind kind, size_t nparam, size_t ntable) {
  ds_aero *a = calloc(1, sizeof *a);
  if (!a) return NULL;
  a->kind = kind;
  a->nparam = nparam;
  a->n = ntable;
  a->p = calloc(nparam, sizeof *a->p);
  a->names = calloc(nparam, sizeof *a->names);
  a->alpha = ntable ? calloc(ntable, sizeof *a->alpha) : NULL;
  if (!a->p || !a->names || (ntable && !a->alpha)) {
    ds_aero_free(a);
    return NULL;
  }
  return a;
}

void ds_aero_free(ds_aero *a) {
  if (!a) return;
  free(a->p);
  free(a->names);
  free(a->alpha);
  free(a);
}

ds_aero *ds_aero_clone(const ds_aero *a) {
  if (!a) return NULL;
  ds_aero *c = alloc_aero(a->kind, a->nparam, a->n);
  if (!c) return NULL;
  memcpy(c->p, a->p, a->nparam * sizeof *a->p);
  memcpy(c->names, a->names, a->nparam * sizeof *a->names);
  if (a->n) memcpy(c->alpha, a->alpha, a->n * sizeof *a->alpha);
  c->extrapolate = a->extrapolate;
  return c;
}

ds_aero *ds_aero_linear_new(void) {
  ds_aero *a = alloc_aero(DS_AERO_LINEAR, P_LINEAR_COUNT, 0);
  if (!a) return NULL;
  for (size_t i = 0; i < P_LINEAR_COUNT; i++) snprintf(a->names[i], NAME_LEN, "%s", linear_names[i]);
  return a;
}

ds_status ds_aero_table_new(size_t n, const double *alpha_rad, const double *CA, const double *CN,
                            const double *Cm, const double *Cmq, int extrapolate, ds_aero **out,
                            ds_error *err) {
  *out = NULL;
  if (n < 2) return ds_fail(err, DS_EINVAL, "an aerodynamic table needs at least 2 angles (got %zu)", n);
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(alpha_rad[i]))
      return ds_fail(err, DS_EINVAL, "table angle %zu is not finite", i + 1);
    if (i > 0 && !(alpha_rad[i] > alpha_rad[i - 1]))
      return ds_fail(err, DS_EINVAL,
                     "table angles must increase strictly (angle %zu = %g deg follows %g deg)", i + 1,
                     alpha_rad[i] * 180 / M_PI, alpha_rad[i - 1] * 180 / M_PI);
    const double *cols[4] = { CA, CN, Cm, Cmq };
    for (int c = 0; c < 4; c++)
      if (cols[c] && !isfinite(cols[c][i]))
        return ds_fail(err, DS_EINVAL, "table value %s[%zu] is not finite", table_columns[c], i + 1);
  }
  if (alpha_rad[0] < 0)
    return ds_fail(err, DS_EINVAL,
                   "the table is in total angle of attack, which is never negative (first angle %g deg)",
                   alpha_rad[0] * 180 / M_PI);
  ds_aero *a = alloc_aero(DS_AERO_TABLE, T_SCALAR_COUNT + 4 * n, n);
  if (!a) return ds_fail(err, DS_ENOMEM, "out of memory for an aerodynamic table");
  for (size_t i = 0; i < T_SCALAR_COUNT; i++) snprintf(a->names[i], NAME_LEN, "%s", table_scalar_names[i]);
  const double *cols[4] = { CA, CN, Cm, Cmq };
  for (int c = 0; c < 4; c++)
    for (size_t i = 0; i < n; i++) {
      size_t k = T_SCALAR_COUNT + (size_t)c * n + i;
      snprintf(a->names[k], NAME_LEN, "%s[%zu]", table_columns[c], i + 1);
      a->p[k] = cols[c] ? cols[c][i] : 0.0;
    }
  memcpy(a->alpha, alpha_rad, n * sizeof *alpha_rad);
  a->extrapolate = extrapolate != 0;
  *out = a;
  return DS_OK;
}

ds_aero_kind ds_aero_kind_of(const ds_aero *a) { return a->kind; }
size_t ds_aero_table_size(const ds_aero *a) { return a->kind == DS_AERO_TABLE ? a->n : 0; }
const double *ds_aero_table_alpha(const ds_aero *a) { return a->kind == DS_AERO_TABLE ? a->alpha : NULL; }
int ds_aero_table_extrapolates(const ds_aero *a) { return a->kind == DS_AERO_TABLE && a->extrapolate; }

static long find_param(const ds_aero *a, const char *name) {
  for (size_t i = 0; i < a->nparam; i++)
    if (strcmp(a->names[i], name) == 0) return (long)i;
  return -1;
}

ds_status ds_aero_set(ds_aero *a, const char *name, double value, ds_error *err) {
  assert(a && name);
  long i = find_param(a, name);
  if (i < 0) {
    char list[512] = "";
    size_t used = 0;
    size_t shown = a->kind == DS_AERO_TABLE ? T_SCALAR_COUNT : a->nparam;
    for (size_t k = 0; k < shown && used + NAME_LEN + 2 < sizeof list; k++)
      used += (size_t)snprintf(list + used, sizeof list - used, "%s%s", k ? ", " : "", a->names[k]);
    return ds_fail(err, DS_ENOTFOUND, "the %s aerodynamic model has no parameter '%s' (it has %s%s)",
                   a->kind == DS_AERO_TABLE ? "table" : "linear", name, list,
                   a->kind == DS_AERO_TABLE ? ", CA[i], CN[i], Cm[i], Cmq[i]" : "");
  }
  if (!isfinite(value)) return ds_fail(err, DS_EINVAL, "aerodynamic parameter '%s' must be finite", name);
  int is_alpha_z = strcmp(name, "alpha_z") == 0;
  if (is_alpha_z && value < 0)
    return ds_fail(err, DS_EINVAL, "alpha_z must be positive (or 0: no nonlinear damping), got %g rad", value);
  a->p[i] = value;
  return DS_OK;
}

int ds_aero_get(const ds_aero *a, const char *name, double *value) {
  assert(a && name);
  long i = find_param(a, name);
  if (i < 0) return 0;
  if (value) *value = a->p[i];
  return 1;
}

size_t ds_aero_param_count(const ds_aero *a) { return a->nparam; }
const char *ds_aero_param_name(const ds_aero *a, size_t i) { return i < a->nparam ? a->names[i] : NULL; }
double ds_aero_param_value(const ds_aero *a, size_t i) { return i < a->nparam ? a->p[i] : NAN; }

void ds_aero_describe(const ds_aero *a, char *buf, size_t size) {
  assert(a && buf && size > 0);
  size_t used = 0;
#define PUT(...)                                                                  \
  do {                                                                            \
    if (used < size) used += (size_t)snprintf(buf + used, size - used, __VA_ARGS__); \
  } while (0)
  if (a->kind == DS_AERO_LINEAR) {
    PUT("aero.linear{");
    int first = 1;
    for (size_t i = 0; i < a->nparam; i++) {
      if (a->p[i] == 0 && i != P_CA && i != P_Cma && i != P_Cmq) continue;
      PUT("%s %s = %.6g", first ? "" : ",", a->names[i], a->p[i]);
      first = 0;
    }
    PUT(" }");
  } else {
    PUT("aero.table{ %zu angles %.4g..%.4g deg%s", a->n, a->alpha[0] * 180 / M_PI,
        a->alpha[a->n - 1] * 180 / M_PI, a->extrapolate ? ", extrapolate" : "");
    for (size_t i = 0; i < T_SCALAR_COUNT; i++)
      if (a->p[i] != 0) PUT(", %s = %.6g", a->names[i], a->p[i]);
    PUT(" }");
  }
#undef PUT
}

void ds_aero_state_from_motion(const double v[3], const double w[3], double cbar_m, double alpha_dot,
                               double beta_dot, double mach, ds_aero_state *s) {
  double V = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  memset(s, 0, sizeof *s);
  s->mach = mach;
  if (!(V > 0)) return;
  double k = cbar_m / (2.0 * V);
  s->alpha_rad = ds_atan2(v[2], v[0]);
  double sb = v[1] / V;
  s->beta_rad = asin(sb > 1 ? 1 : sb < -1 ? -1 : sb);
  /* atan2 form of acos(u/V): accurate near αT = 0 where acos loses digits. */
  s->alpha_total_rad = ds_atan2(sqrt(v[1] * v[1] + v[2] * v[2]), v[0]);
  s->phi_aero_rad = ds_atan2(v[1], v[2]);
  s->phat = w[0] * k;
  s->qhat = w[1] * k;
  s->rhat = w[2] * k;
  s->alpha_dot_hat = alpha_dot * k;
  s->beta_dot_hat = beta_dot * k;
}

int ds_aero_uses_total_angle(const ds_aero *a) {
  return a->kind == DS_AERO_TABLE || a->p[P_alpha_z] > 0;
}

void ds_aero_state_from_angles(const double v[3], const double w[3], double V, double alpha, double beta,
                               double cbar_m, double alpha_dot, double beta_dot, double mach, int total_angles,
                               ds_aero_state *s) {
  ds_aero_state_from_angles_inline(v, w, V, alpha, beta, cbar_m, alpha_dot, beta_dot, mach, total_angles, s);
}

/* Nonlinear capsule damping C0 [1 − (αT/αz)²] when enabled (alpha_z > 0). */
static int nonlinear_damping(double C0, double alpha_z, double alpha_total, double *cmq) {
  if (!(alpha_z > 0)) return 0;
  double r = alpha_total / alpha_z;
  *cmq = C0 * (1.0 - r * r);
  return 1;
}

/* (a struct assignment: six stores inline, where memset is a library call
** in every model evaluation) */
static void zero(ds_aero_coeffs *c) {
  if (c) *c = (ds_aero_coeffs){ 0 };
}

static ds_status eval_linear(const ds_aero *a, const ds_aero_state *s, ds_aero_coeffs *c,
                             ds_aero_coeffs *da, ds_aero_coeffs *db) {
  const double *p = a->p;
  double cmq = p[P_Cmq], cnr = p[P_Cnr];
  double nl;
  if (nonlinear_damping(p[P_C0], p[P_alpha_z], s->alpha_total_rad, &nl)) cmq = cnr = nl;
  c->CX = -p[P_CA];
  c->CY = p[P_CY0] + p[P_CYb] * s->beta_rad + p[P_CYbdot] * s->beta_dot_hat;
  c->CZ = -(p[P_CN0] + p[P_CNa] * s->alpha_rad + p[P_CNadot] * s->alpha_dot_hat);
  c->Cl = p[P_Cl0] + p[P_Clp] * s->phat;
  c->Cm = p[P_Cm0] + p[P_Cma] * s->alpha_rad + cmq * s->qhat + p[P_Cmadot] * s->alpha_dot_hat;
  c->Cn = p[P_Cn0] + p[P_Cnb] * s->beta_rad + cnr * s->rhat + p[P_Cnbdot] * s->beta_dot_hat;
  zero(da);
  zero(db);
  if (da) {
    da->CZ = -p[P_CNadot];
    da->Cm = p[P_Cmadot];
  }
  if (db) {
    db->CY = p[P_CYbdot];
    db->Cn = p[P_Cnbdot];
  }
  return DS_OK;
}

/* Linear interpolation in the table column col at angle x (index bracket
** found once for all columns by the caller). */
static double interp(const ds_aero *a, int col, size_t i, double f) {
  const double *y = a->p + T_SCALAR_COUNT + (size_t)col * a->n;
  return y[i] + f * (y[i + 1] - y[i]);
}

static ds_status eval_table(const ds_aero *a, const ds_aero_state *s, ds_aero_coeffs *c,
                            ds_aero_coeffs *da, ds_aero_coeffs *db, ds_error *err) {
  double x = s->alpha_total_rad;
  size_t n = a->n;
  const double *al = a->alpha;
  if ((x < al[0] || x > al[n - 1]) && !a->extrapolate)
    return ds_fail(err, DS_ERANGE,
                   "aero.table: total angle of attack %.4g deg is outside the table (%.4g to %.4g deg); "
                   "widen the table or set extrapolate = true",
                   x * 180 / M_PI, al[0] * 180 / M_PI, al[n - 1] * 180 / M_PI);
  size_t i = 0;
  if (x >= al[n - 1])
    i = n - 2;
  else if (x > al[0]) {
    size_t lo = 0, hi = n - 1; /* al[lo] <= x < al[hi] */
    while (hi - lo > 1) {
      size_t mid = (lo + hi) / 2;
      if (al[mid] <= x) lo = mid; else hi = mid;
    }
    i = lo;
  }
  double f = (x - al[i]) / (al[i + 1] - al[i]);
  double CA = interp(a, 0, i, f), CN = interp(a, 1, i, f), CmT = interp(a, 2, i, f);
  double cmq = interp(a, 3, i, f);
  double nl;
  if (nonlinear_damping(a->p[T_C0], a->p[T_alpha_z], x, &nl)) cmq = nl;
  double sp = sin(s->phi_aero_rad), cp = cos(s->phi_aero_rad);
  double cmadot = a->p[T_Cmadot];
  /* Axisymmetric: yaw mirrors pitch with w→v, q→−r, M→−N, so Cnr = Cmq and
  ** Cnβ̇ = −Cmα̇. */
  c->CX = -CA;
  c->CY = -CN * sp;
  c->CZ = -CN * cp;
  c->Cl = a->p[T_Cl0] + a->p[T_Clp] * s->phat;
  c->Cm = CmT * cp + cmq * s->qhat + cmadot * s->alpha_dot_hat;
  c->Cn = -CmT * sp + cmq * s->rhat - cmadot * s->beta_dot_hat;
  zero(da);
  zero(db);
  if (da) da->Cm = cmadot;
  if (db) db->Cn = -cmadot;
  return DS_OK;
}

ds_status ds_aero_eval(const ds_aero *a, const ds_aero_state *s, ds_aero_coeffs *c,
                       ds_aero_coeffs *d_dadot, ds_aero_coeffs *d_dbdot, ds_error *err) {
  if (a->kind == DS_AERO_LINEAR) return eval_linear(a, s, c, d_dadot, d_dbdot);
  return eval_table(a, s, c, d_dadot, d_dbdot, err);
}
