/*
** oe_free_flight.c — the 6DOF free flight in the Vertical Spin Tunnel as an
** output-error model (oe_model.h): the estimator that fits the measured
** angles and positions directly, with no numerical differentiation.
**
** States (12): the CG in the tunnel frame T (m), the CG velocity relative
** to T in body axes (m/s), the 1-2-3 angles a b c from T (rad; the VST's
** RX RY RZ, ff_kinematics.h), the body rates p q r (rad/s):
**   ẋ_T = C_bTᵀ U
**   U̇   = F/m − ω × U,        F = q̄S (CX, CY, CZ) + m g C_bT X̂_T
**   [ȧ ḃ ċ] = E(b, c)⁻¹ ω     (singular at b = ±90°, far from VST flight)
**   ω̇   = I⁻¹ (q̄Sc̄ (Cl, Cm, Cn) − ω × I ω)
** with the air moving at (−V(t), 0, 0) in T (V the measured airspeed, an
** input), U_a = U + V C_bT X̂_T, α = atan2(w_a, u_a), β = asin(v_a/V_a),
** q̄ = ½ ρ V_a² with ρ = 2 mean(Q) / mean(V²) from the record, and the
** linear aerodynamics of aero.h (Cmq the combined damping):
**   CX = −CA, CY = CYb β, CZ = −(CN0 + CNa α), Cl = Cl0 + Clp p̂,
**   Cm = Cm0 + Cma α + Cmq q̂, Cn = Cnb β + Cnr r̂   (p̂ = p c̄/(2V_a), …)
** Outputs (6): RX RY RZ and the nose TX TY TZ = x_T − C_bTᵀ r_cg, in the
** record's units. Parameters: the 11 derivatives, and per run the 12
** initial states (x0 … r0, the angles as RX0 RY0 RZ0).
**
** The Jacobians are exact: ∂f/∂x and ∂h/∂x from one evaluation in
** forward-mode dual numbers carrying the derivatives with respect to the 12
** states; ∂f/∂θ in closed form (f is linear in the 11 derivatives: each
** enters one force or moment times q̄S or q̄Sc̄ and its regressor). The
** sensitivity integration evaluates this at every stage, so the duals carry
** no more than they must (with the 11 derivatives as dual directions too it
** took ~60 % of a fit's CPU).
*/
#include "oe_model.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ff_kinematics.h"
#include "ff_reduce.h"
#include "estimate.h"
#include "regression.h"

enum {
  P_CA, P_CN0, P_CNA, P_CYB, P_CL0, P_CLP, P_CM0, P_CMA, P_CMQ, P_CNB, P_CNR, NAERO,
  P_X0 = NAERO, P_COUNT = NAERO + 12
};
enum { NX = 12, ND = NX };

static const sid_oe_param_info ff_params[P_COUNT] = {
  /* name   unit     per_run free  scale  search box */
  { "CA",   "",      0, 1, 0.1,   0.0, 3.0 },
  { "CN0",  "",      0, 0, 0.01, -0.2, 0.2 },
  { "CNa",  "1/rad", 0, 1, 0.1,  -3.0, 3.0 },
  { "CYb",  "1/rad", 0, 1, 0.1,  -3.0, 3.0 },
  { "Cl0",  "",      0, 0, 1e-3, -0.05, 0.05 },
  { "Clp",  "1/rad", 0, 0, 0.01, -1.0, 1.0 },
  { "Cm0",  "",      0, 1, 0.01, -0.2, 0.2 },
  { "Cma",  "1/rad", 0, 1, 0.1,  -3.0, 0.0 },
  { "Cmq",  "1/rad", 0, 1, 0.05, -5.0, 5.0 },
  { "Cnb",  "1/rad", 0, 1, 0.1,   0.0, 3.0 },
  { "Cnr",  "1/rad", 0, 1, 0.05, -5.0, 5.0 },
  { "x0",   "m",     1, 1, 0.01, -0.05, 0.05 },
  { "y0",   "m",     1, 1, 0.01, -0.05, 0.05 },
  { "z0",   "m",     1, 1, 0.01, -0.05, 0.05 },
  { "u0",   "m/s",   1, 1, 0.1,  -0.5, 0.5 },
  { "v0",   "m/s",   1, 1, 0.1,  -0.5, 0.5 },
  { "w0",   "m/s",   1, 1, 0.1,  -0.5, 0.5 },
  { "RX0",  "rad",   1, 1, 0.1,  -0.05, 0.05 },
  { "RY0",  "rad",   1, 1, 0.1,  -0.05, 0.05 },
  { "RZ0",  "rad",   1, 1, 0.1,  -0.05, 0.05 },
  { "p0",   "rad/s", 1, 1, 0.1,  -0.5, 0.5 },
  { "q0",   "rad/s", 1, 1, 0.1,  -0.5, 0.5 },
  { "r0",   "rad/s", 1, 1, 0.1,  -0.5, 0.5 },
};

typedef struct ff_model {
  sid_oe_model base;
  double mass, I[3][3], Iinv[3][3], cg[3], S, cbar, g, rho;
  double scale_angle[3], scale_length[3], scale_V;  /* record units → SI */
  /* The record's RX and RZ wrap at ±180°, the model's angles do not: the
  ** output adds the record's own 2π shifts (per sample, in its units) so
  ** the residual is the unwrapped difference (wrap_deg = wrapped − unwrapped). */
  double *wrap_deg;               /* 2 × n: RX then RZ */
  size_t n;
  double t0, dt;
} ff_model;

/* ------------------------------------------------------------ duals */

typedef struct dual {
  double v, d[ND];
} dual;

static dual dconst(double v) {
  dual r;
  memset(&r, 0, sizeof r);
  r.v = v;
  return r;
}
static dual dvar(double v, int i) {
  dual r = dconst(v);
  r.d[i] = 1;
  return r;
}
static dual dadd(dual a, dual b) {
  for (int i = 0; i < ND; i++) a.d[i] += b.d[i];
  a.v += b.v;
  return a;
}
static dual dsub(dual a, dual b) {
  for (int i = 0; i < ND; i++) a.d[i] -= b.d[i];
  a.v -= b.v;
  return a;
}
static dual dmul(dual a, dual b) {
  dual r;
  r.v = a.v * b.v;
  for (int i = 0; i < ND; i++) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  return r;
}
static dual dscale(dual a, double s) {
  for (int i = 0; i < ND; i++) a.d[i] *= s;
  a.v *= s;
  return a;
}
/* a with its value replaced by f(a.v) and derivative f'(a.v) */
static dual dchain(dual a, double f, double df) {
  for (int i = 0; i < ND; i++) a.d[i] *= df;
  a.v = f;
  return a;
}
static dual ddiv(dual a, dual b) {
  dual r;
  r.v = a.v / b.v;
  for (int i = 0; i < ND; i++) r.d[i] = (a.d[i] - r.v * b.d[i]) / b.v;
  return r;
}
static dual dsin(dual a) { return dchain(a, sin(a.v), cos(a.v)); }
static dual dcos(dual a) { return dchain(a, cos(a.v), -sin(a.v)); }
static dual dsqrt(dual a) {
  double s = sqrt(a.v);
  return dchain(a, s, 0.5 / s);
}
static dual dasin(dual a) { return dchain(a, asin(a.v), 1 / sqrt(1 - a.v * a.v)); }
static dual datan2(dual y, dual x) {
  dual r;
  double den = x.v * x.v + y.v * y.v;
  r.v = atan2(y.v, x.v);
  for (int i = 0; i < ND; i++) r.d[i] = (x.v * y.d[i] - y.v * x.d[i]) / den;
  return r;
}

/* C_bT of the 1-2-3 angles (ff_kinematics.c), in duals */
static void ddcm123(dual a, dual b, dual c, dual C[3][3]) {
  dual sa = dsin(a), ca = dcos(a), sb = dsin(b), cb = dcos(b), sc = dsin(c), cc = dcos(c);
  C[0][0] = dmul(cc, cb);
  C[0][1] = dadd(dmul(sc, ca), dmul(dmul(cc, sb), sa));
  C[0][2] = dsub(dmul(sc, sa), dmul(dmul(cc, sb), ca));
  C[1][0] = dscale(dmul(sc, cb), -1);
  C[1][1] = dsub(dmul(cc, ca), dmul(dmul(sc, sb), sa));
  C[1][2] = dadd(dmul(cc, sa), dmul(dmul(sc, sb), ca));
  C[2][0] = sb;
  C[2][1] = dscale(dmul(cb, sa), -1);
  C[2][2] = dmul(cb, ca);
}

static void dcross(const dual a[3], const dual b[3], dual c[3]) {
  c[0] = dsub(dmul(a[1], b[2]), dmul(a[2], b[1]));
  c[1] = dsub(dmul(a[2], b[0]), dmul(a[0], b[2]));
  c[2] = dsub(dmul(a[0], b[1]), dmul(a[1], b[0]));
}

/* What ∂f/∂θ needs besides the model's constants: q̄S, α, β, p̂ q̂ r̂ (values). */
typedef struct aero_terms {
  double qS, alpha, beta, rate_hat[3];
} aero_terms;

/* ẋ in duals: derivatives with respect to x (0..11); the values ∂f/∂θ is
** made of in *at. Returns nonzero outside the model's domain. */
static int eval(const ff_model *m, const double *x, const double *th, const double *u, dual f[NX], aero_terms *at) {
  for (int i = 0; i < NX; i++)
    if (!isfinite(x[i])) return 1;
  if (fabs(cos(x[7])) < 1e-6) return 1;   /* the 1-2-3 singularity */
  dual X[NX], P[NAERO];
  for (int i = 0; i < NX; i++) X[i] = dvar(x[i], i);
  for (int i = 0; i < NAERO; i++) P[i] = dconst(th[i]);
  const dual *U = X + 3, *w = X + 9;
  dual C[3][3];
  ddcm123(X[6], X[7], X[8], C);
  for (int i = 0; i < 3; i++) f[i] = dadd(dadd(dmul(C[0][i], U[0]), dmul(C[1][i], U[1])), dmul(C[2][i], U[2]));
  double V = u[0] * m->scale_V;
  dual Ua[3];
  for (int i = 0; i < 3; i++) Ua[i] = dadd(U[i], dscale(C[i][0], V));
  dual V2 = dadd(dadd(dmul(Ua[0], Ua[0]), dmul(Ua[1], Ua[1])), dmul(Ua[2], Ua[2]));
  if (!(V2.v > 0)) return 1;
  dual Va = dsqrt(V2);
  dual alpha = datan2(Ua[2], Ua[0]), beta = dasin(ddiv(Ua[1], Va));
  dual qS = dscale(V2, 0.5 * m->rho * m->S);
  dual k = ddiv(dconst(0.5 * m->cbar), Va);
  at->qS = qS.v, at->alpha = alpha.v, at->beta = beta.v;
  for (int i = 0; i < 3; i++) at->rate_hat[i] = w[i].v * k.v;
  dual CF[3], CM[3];
  CF[0] = dscale(P[P_CA], -1);
  CF[1] = dmul(P[P_CYB], beta);
  CF[2] = dscale(dadd(P[P_CN0], dmul(P[P_CNA], alpha)), -1);
  CM[0] = dadd(P[P_CL0], dmul(dmul(P[P_CLP], w[0]), k));
  CM[1] = dadd(dadd(P[P_CM0], dmul(P[P_CMA], alpha)), dmul(dmul(P[P_CMQ], w[1]), k));
  CM[2] = dadd(dmul(P[P_CNB], beta), dmul(dmul(P[P_CNR], w[2]), k));
  dual wxU[3];
  dcross(w, U, wxU);
  for (int i = 0; i < 3; i++) {
    dual F = dadd(dmul(qS, CF[i]), dscale(C[i][0], m->mass * m->g));
    f[3 + i] = dsub(dscale(F, 1 / m->mass), wxU[i]);
  }
  /* angle rates: ȧ = (cc p − sc q)/cb, ḃ = sc p + cc q, ċ = r − sb ȧ */
  dual sb = dsin(X[7]), cb = dcos(X[7]), sc = dsin(X[8]), cc = dcos(X[8]);
  f[6] = ddiv(dsub(dmul(cc, w[0]), dmul(sc, w[1])), cb);
  f[7] = dadd(dmul(sc, w[0]), dmul(cc, w[1]));
  f[8] = dsub(w[2], dmul(sb, f[6]));
  dual Iw[3], wxIw[3], rhs[3];
  for (int i = 0; i < 3; i++)
    Iw[i] = dadd(dadd(dscale(w[0], m->I[i][0]), dscale(w[1], m->I[i][1])), dscale(w[2], m->I[i][2]));
  dcross(w, Iw, wxIw);
  dual qSc = dscale(qS, m->cbar);
  for (int i = 0; i < 3; i++) rhs[i] = dsub(dmul(qSc, CM[i]), wxIw[i]);
  for (int i = 0; i < 3; i++)
    f[9 + i] = dadd(dadd(dscale(rhs[0], m->Iinv[i][0]), dscale(rhs[1], m->Iinv[i][1])), dscale(rhs[2], m->Iinv[i][2]));
  return 0;
}

static void ff_destroy(sid_oe_model *m) {
  free(((ff_model *)m)->wrap_deg);
  free(m);
}

static void cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/* The same right-hand side in plain doubles, for CVODES' many value-only
** calls (the duals cost ~20× more); test_oe_free_flight.c differences this
** one against the duals' Jacobians, which checks that the two agree. */
static int ff_rhs(const sid_oe_model *mm, double t, const double *x, const double *th, const double *u, double *f) {
  (void)t;
  const ff_model *m = (const ff_model *)mm;
  for (int i = 0; i < NX; i++)
    if (!isfinite(x[i])) return 1;
  if (fabs(cos(x[7])) < 1e-6) return 1;
  const double *U = x + 3, *w = x + 9;
  double C[3][3];
  sid_ff_dcm123(x[6], x[7], x[8], C);
  for (int i = 0; i < 3; i++) f[i] = C[0][i] * U[0] + C[1][i] * U[1] + C[2][i] * U[2];
  double V = u[0] * m->scale_V, Ua[3];
  for (int i = 0; i < 3; i++) Ua[i] = U[i] + V * C[i][0];
  double V2 = Ua[0] * Ua[0] + Ua[1] * Ua[1] + Ua[2] * Ua[2];
  if (!(V2 > 0)) return 1;
  double Va = sqrt(V2), alpha = atan2(Ua[2], Ua[0]), beta = asin(Ua[1] / Va);
  double qS = 0.5 * m->rho * m->S * V2, k = 0.5 * m->cbar / Va;
  double CF[3] = { -th[P_CA], th[P_CYB] * beta, -(th[P_CN0] + th[P_CNA] * alpha) };
  double CM[3] = { th[P_CL0] + th[P_CLP] * w[0] * k, th[P_CM0] + th[P_CMA] * alpha + th[P_CMQ] * w[1] * k,
                   th[P_CNB] * beta + th[P_CNR] * w[2] * k };
  double wxU[3], Iw[3], wxIw[3], rhs[3];
  cross(w, U, wxU);
  for (int i = 0; i < 3; i++) f[3 + i] = (qS * CF[i] + C[i][0] * m->mass * m->g) / m->mass - wxU[i];
  double sb = sin(x[7]), cb = cos(x[7]), sc = sin(x[8]), cc = cos(x[8]);
  f[6] = (cc * w[0] - sc * w[1]) / cb;
  f[7] = sc * w[0] + cc * w[1];
  f[8] = w[2] - sb * f[6];
  for (int i = 0; i < 3; i++) Iw[i] = m->I[i][0] * w[0] + m->I[i][1] * w[1] + m->I[i][2] * w[2];
  cross(w, Iw, wxIw);
  for (int i = 0; i < 3; i++) rhs[i] = qS * m->cbar * CM[i] - wxIw[i];
  for (int i = 0; i < 3; i++) f[9 + i] = m->Iinv[i][0] * rhs[0] + m->Iinv[i][1] * rhs[1] + m->Iinv[i][2] * rhs[2];
  return 0;
}

/* f, A = ∂f/∂x (duals) and B = ∂f/∂θ (closed form): the force rows
** 3..5 get q̄S/m times the regressor of CA (−1), CYb (β), CN0 (−1), CNa
** (−α); the rate rows 9..11 get I⁻¹ column j times q̄Sc̄ times the
** regressor of the moment coefficient j. The angle and position rows do
** not depend on θ; nor does anything on the initial states. */
static int ff_rhs_jac(const sid_oe_model *mm, double t, const double *x, const double *th, const double *u,
                      double *f, double *A, double *B) {
  (void)t;
  const ff_model *m = (const ff_model *)mm;
  dual d[NX];
  aero_terms at;
  if (eval(m, x, th, u, d, &at)) return 1;
  for (int i = 0; i < NX; i++) {
    if (f) f[i] = d[i].v;
    for (int j = 0; j < NX; j++) A[i * NX + j] = d[i].d[j];
  }
  if (B) {
    memset(B, 0, NX * P_COUNT * sizeof *B);
    double fq = at.qS / m->mass, mq = at.qS * m->cbar;
    B[3 * P_COUNT + P_CA] = -fq;
    B[4 * P_COUNT + P_CYB] = fq * at.beta;
    B[5 * P_COUNT + P_CN0] = -fq;
    B[5 * P_COUNT + P_CNA] = -fq * at.alpha;
    static const struct { int param, axis, regressor; } moment_terms[] = {
      /* regressor: -1 one, 0 α, 1 β, 2.. p̂ q̂ r̂ */
      { P_CL0, 0, -1 }, { P_CLP, 0, 2 }, { P_CM0, 1, -1 }, { P_CMA, 1, 0 },
      { P_CMQ, 1, 3 },  { P_CNB, 2, 1 }, { P_CNR, 2, 4 },
    };
    for (size_t k = 0; k < sizeof moment_terms / sizeof moment_terms[0]; k++) {
      int r = moment_terms[k].regressor;
      double reg = r < 0 ? 1.0 : r == 0 ? at.alpha : r == 1 ? at.beta : at.rate_hat[r - 2];
      for (int i = 0; i < 3; i++)
        B[(9 + i) * P_COUNT + moment_terms[k].param] = m->Iinv[i][moment_terms[k].axis] * mq * reg;
    }
  }
  return 0;
}

static int ff_jac(const sid_oe_model *mm, double t, const double *x, const double *th, const double *u, double *A,
                  double *B) {
  return ff_rhs_jac(mm, t, x, th, u, NULL, A, B);
}

static void ff_output(const sid_oe_model *mm, double t, const double *x, const double *th, const double *u, double *y,
                      double *Cy, double *D) {
  (void)th, (void)u;
  const ff_model *m = (const ff_model *)mm;
  dual X[NX], C[3][3];
  for (int i = 0; i < NX; i++) X[i] = dvar(x[i], i);
  ddcm123(X[6], X[7], X[8], C);
  dual out[6];
  size_t k = 0;
  if (m->n) {
    double kk = round((t - m->t0) / m->dt);
    k = kk < 0 ? 0 : kk >= (double)m->n ? m->n - 1 : (size_t)kk;
  }
  for (int i = 0; i < 3; i++) {
    out[i] = dscale(X[6 + i], 1 / m->scale_angle[i]);
    if (i != 1 && m->n) out[i].v += m->wrap_deg[(i / 2) * m->n + k];
    dual rn = dadd(dadd(dscale(C[0][i], m->cg[0]), dscale(C[1][i], m->cg[1])), dscale(C[2][i], m->cg[2]));
    out[3 + i] = dscale(dsub(X[i], rn), 1 / m->scale_length[i]);
  }
  for (int i = 0; i < 6; i++) {
    y[i] = out[i].v;
    if (Cy)
      for (int j = 0; j < NX; j++) Cy[i * NX + j] = out[i].d[j];
  }
  if (D) memset(D, 0, 6 * P_COUNT * sizeof *D);
}

static void ff_initial(const sid_oe_model *mm, const double *th, double *x0, double *X0) {
  (void)mm;
  for (int i = 0; i < NX; i++) x0[i] = th[P_X0 + i];
  if (X0) {
    memset(X0, 0, NX * P_COUNT * sizeof *X0);
    for (int i = 0; i < NX; i++) X0[i * P_COUNT + P_X0 + i] = 1;
  }
}

static const sid_oe_model_ops ff_ops = {
  .name = "free_flight",
  .destroy = ff_destroy,
  .rhs = ff_rhs,
  .jac = ff_jac,
  .output = ff_output,
  .initial = ff_initial,
  .rhs_jac = ff_rhs_jac,
};

/* Value and slope at the first sample of a least-squares parabola through
** the first m samples (x in samples). */
static void start_fit(const double *z, size_t m, double *value, double *slope) {
  double S[5] = { 0 }, T[3] = { 0 };
  for (size_t i = 0; i < m; i++) {
    double x = (double)i, x2 = x * x;
    S[0] += 1, S[1] += x, S[2] += x2, S[3] += x2 * x, S[4] += x2 * x2;
    T[0] += z[i], T[1] += x * z[i], T[2] += x2 * z[i];
  }
  double a = S[0], b = S[1], c = S[2], d = S[3], e = S[4];
  double det = a * (c * e - d * d) - b * (b * e - d * c) + c * (b * d - c * c);
  *value = (T[0] * (c * e - d * d) - b * (T[1] * e - d * T[2]) + c * (T[1] * d - c * T[2])) / det;
  *slope = (a * (T[1] * e - d * T[2]) - T[0] * (b * e - d * c) + c * (b * T[2] - T[1] * c)) / det;
}

/* Start values of the derivatives from the equation-error chain
** (sid.free_flight + regression, ~2 ms): an output-error fit of an
** oscillation must start within a fraction of a cycle of the right
** frequency over the record, which a fixed guess does not. Best effort: a
** record the chain cannot reduce keeps the fixed guesses. */
static void start_from_regression(const ds_dataset *ds, double *theta) {
  ds_dataset *red = NULL;
  ds_error err;
  if (sid_free_flight(ds, NULL, &red, NULL, &err) != DS_OK) return;
  static const struct { const char *formula, *term[3]; int param[3]; double sign[3]; } fits[] = {
    { "CX ~ 1", { "CX0" }, { P_CA }, { -1 } },
    { "CZ ~ 1 + alpha", { "CZ0", "CZa" }, { P_CN0, P_CNA }, { -1, -1 } },
    { "CY ~ 1 + beta", { "CYb" }, { P_CYB }, { 1 } },
    { "Cl ~ 1 + phat", { "Cl0", "Clp" }, { P_CL0, P_CLP }, { 1, 1 } },
    { "Cm ~ 1 + alpha + qhat", { "Cm0", "Cma", "Cmq" }, { P_CM0, P_CMA, P_CMQ }, { 1, 1, 1 } },
    { "Cn ~ 1 + beta + rhat", { "Cnb", "Cnr" }, { P_CNB, P_CNR }, { 1, 1 } },
  };
  sid_regression_options ro;
  sid_regression_defaults(&ro);
  ro.colored_bounds = 0;
  const ds_dataset *runs[1] = { red };
  for (size_t f = 0; f < sizeof fits / sizeof fits[0]; f++) {
    sid_estimate e;
    sid_estimate_init(&e, "regression");
    if (sid_regression(runs, 1, fits[f].formula, &ro, &e, &err) == DS_OK) {
      for (int j = 0; j < 3 && fits[f].term[j]; j++) {
        sid_param *p = sid_estimate_find(&e, fits[f].term[j]);
        if (p && isfinite(p->value)) theta[fits[f].param[j]] = fits[f].sign[j] * p->value;
      }
    }
    sid_estimate_clear(&e);
  }
  ds_dataset_free(red);
}

sid_oe_model *sid_oe_free_flight_new(const ds_dataset *ds, ds_error *err) {
  static const char *const out_names[6] = { "RX", "RY", "RZ", "TX", "TY", "TZ" };
  ff_model *m = calloc(1, sizeof *m);
  if (!m) {
    ds_fail(err, DS_ENOMEM, "out of memory");
    return NULL;
  }
  sid_ff_result body;
  const double *val[6], *Vv, *Qv;
  double sQ;
  if (sid_ff_read_body(ds, NULL, &body, err)) goto fail;
  for (int i = 0; i < 6; i++)
    if (sid_ff_channel(ds, out_names[i], i < 3 ? 0 : 1, &val[i], i < 3 ? &m->scale_angle[i] : &m->scale_length[i - 3],
                       err))
      goto fail;
  if (sid_ff_channel(ds, "V", 2, &Vv, &m->scale_V, err) || sid_ff_channel(ds, "Q", 3, &Qv, &sQ, err)) goto fail;
  double dt;
  if (ds_dataset_sample_interval(ds, &dt, err)) goto fail;
  size_t n = ds->nsamples;
  if (n < 16) {
    ds_fail(err, DS_EINVAL, "a free-flight output-error fit needs at least 16 samples (got %zu)", n);
    goto fail;
  }
  double sq = 0, sv2 = 0;
  for (size_t k = 0; k < n; k++) sq += Qv[k] * sQ, sv2 += (Vv[k] * m->scale_V) * (Vv[k] * m->scale_V);
  if (!(sv2 > 0) || !(sq > 0)) {
    ds_fail(err, DS_EINVAL, "the record's mean V and Q must be positive");
    goto fail;
  }
  m->rho = 2 * sq / sv2;
  /* the record's wrap shifts of RX and RZ: wrapped − unwrapped, per sample */
  m->wrap_deg = malloc(2 * n * sizeof *m->wrap_deg);
  if (!m->wrap_deg) {
    ds_fail(err, DS_ENOMEM, "out of memory");
    goto fail;
  }
  m->n = n;
  m->t0 = ds_dataset_find(ds, "t")->values[0];
  m->dt = dt;
  for (int j = 0; j < 2; j++) {
    const double *z = val[j == 0 ? 0 : 2];
    double turn = 2 * M_PI / m->scale_angle[j == 0 ? 0 : 2], shift = 0;
    double *wr = m->wrap_deg + (size_t)j * n;
    wr[0] = 0;
    for (size_t k = 1; k < n; k++) {
      double d = z[k] - z[k - 1];
      if (d > turn / 2) shift += turn;
      else if (d < -turn / 2) shift -= turn;
      wr[k] = shift;
    }
  }
  m->mass = body.mass_kg;
  memcpy(m->I, body.inertia, sizeof m->I);
  memcpy(m->cg, body.cg_m, sizeof m->cg);
  m->S = body.area_m2;
  m->cbar = body.diameter_m;
  m->g = body.gravity_m_s2;
  {
    /* inverse of the symmetric positive-definite tensor by cofactors */
    double (*J)[3] = m->I, (*K)[3] = m->Iinv;
    K[0][0] = J[1][1] * J[2][2] - J[1][2] * J[2][1];
    K[0][1] = J[0][2] * J[2][1] - J[0][1] * J[2][2];
    K[0][2] = J[0][1] * J[1][2] - J[0][2] * J[1][1];
    K[1][0] = J[1][2] * J[2][0] - J[1][0] * J[2][2];
    K[1][1] = J[0][0] * J[2][2] - J[0][2] * J[2][0];
    K[1][2] = J[0][2] * J[1][0] - J[0][0] * J[1][2];
    K[2][0] = J[1][0] * J[2][1] - J[1][1] * J[2][0];
    K[2][1] = J[0][1] * J[2][0] - J[0][0] * J[2][1];
    K[2][2] = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    double det = J[0][0] * K[0][0] + J[0][1] * K[1][0] + J[0][2] * K[2][0];
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) K[i][j] /= det;
  }
  sid_oe_model *b = &m->base;
  b->ops = &ff_ops;
  b->nx = NX;
  b->np = P_COUNT;
  b->nu = 1;
  b->ny = 6;
  b->param = ff_params;
  snprintf(b->input[0], DS_NAME_MAX, "V");
  for (int i = 0; i < 6; i++) snprintf(b->output[i], DS_NAME_MAX, "%s", out_names[i]);
  snprintf(b->description, sizeof b->description, "6DOF free flight (VST): m %.4g kg, d %.4g m, rho %.5g kg/m^3",
           m->mass, m->cbar, m->rho);
  /* start values: the equation-error estimates (else a blunt capsule's
  ** aerodynamics), the initial state from parabolas through the first
  ** samples (a tenth of a second or 8 samples) */
  static const double aero0[NAERO] = { 1.0, 0, 0, 0, 0, 0, 0, -0.1, 0, 0.1, 0 };
  for (int i = 0; i < NAERO; i++) b->theta[i] = aero0[i];
  start_from_regression(ds, b->theta);
  size_t mfit = (size_t)fmax(8, round(0.1 / dt));
  if (mfit > n) mfit = n;
  double a[3], ad[3], xn[3], xd[3];
  for (int i = 0; i < 3; i++) {
    start_fit(val[i], mfit, &a[i], &ad[i]);
    a[i] *= m->scale_angle[i], ad[i] *= m->scale_angle[i] / dt;
    start_fit(val[3 + i], mfit, &xn[i], &xd[i]);
    xn[i] *= m->scale_length[i], xd[i] *= m->scale_length[i] / dt;
  }
  double C[3][3], w[3], wxr[3];
  sid_ff_dcm123(a[0], a[1], a[2], C);
  sid_ff_rates123(a[1], a[2], ad, w);
  wxr[0] = w[1] * m->cg[2] - w[2] * m->cg[1];
  wxr[1] = w[2] * m->cg[0] - w[0] * m->cg[2];
  wxr[2] = w[0] * m->cg[1] - w[1] * m->cg[0];
  for (int i = 0; i < 3; i++) {
    b->theta[P_X0 + i] = xn[i] + C[0][i] * m->cg[0] + C[1][i] * m->cg[1] + C[2][i] * m->cg[2];
    b->theta[P_X0 + 3 + i] = C[i][0] * xd[0] + C[i][1] * xd[1] + C[i][2] * xd[2] + wxr[i];
    b->theta[P_X0 + 6 + i] = a[i];
    b->theta[P_X0 + 9 + i] = w[i];
  }
  return b;
fail:
  ds_error_prefix(err, "free-flight output-error model: ");
  free(m->wrap_deg);
  free(m);
  return NULL;
}
