/*
** tdt_rig.c — gas, aerodynamic state, balance loads and pivot dynamics of
** the TDT pitch rigs (tdt_rig.h). Pure functions of their arguments, and the
** rigs' set-up of the shared ODE layer (ds_integrate_at, integrator.h).
*/
#include "tdt_rig.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static void cross(const double a[3], const double b[3], double c[3]) {
  double x = a[1] * b[2] - a[2] * b[1];
  double y = a[2] * b[0] - a[0] * b[2];
  double z = a[0] * b[1] - a[1] * b[0];
  c[0] = x, c[1] = y, c[2] = z;
}

ds_status ds_tdt_aero_loads(const ds_aero *aero, const ds_body *b, const ds_tdt_flow *flow,
                            double theta, double q, double force[3], double moment_cg[3],
                            ds_error *err) {
  assert(b && flow && force && moment_cg);
  double V = flow->velocity + flow->gust_u;
  if (!(flow->velocity > 0) || !aero) {
    for (int i = 0; i < 3; i++) force[i] = moment_cg[i] = 0;
    return DS_OK;
  }
  /* α = θ + w′/V: the gust tilts the relative wind; the model itself stays
  ** on the tunnel axis (see the assumptions in tdt_rig.h). */
  double alpha = flow->gust_w != 0 ? theta + atan2(flow->gust_w, V) : theta;
  ds_aero_state s = { 0 };
  const double rate_hat = q * b->diameter_m / (2 * V);
  if (!flow->rolled) {
    s.alpha_rad = alpha;
    s.beta_rad = 0;
    s.alpha_total_rad = fabs(alpha);
    s.phi_aero_rad = alpha >= 0 ? 0 : M_PI;   /* atan2(v, w) with v = 0 */
    s.qhat = rate_hat;
    s.alpha_dot_hat = s.qhat;                 /* α = θ, so α̇ = q */
  } else {
    /* The relative wind at angle α in the rig's pitch plane is, in body
    ** axes, v/V = sin α, w = 0: β = α (|α| < 90°), and ω_body = (0, 0, −q). */
    s.alpha_rad = 0;
    s.beta_rad = alpha;
    s.alpha_total_rad = fabs(alpha);
    s.phi_aero_rad = alpha >= 0 ? M_PI / 2 : -M_PI / 2;   /* atan2(v, 0) */
    s.rhat = -rate_hat;
    s.beta_dot_hat = rate_hat;                /* β = θ, so β̇ = q */
  }
  s.mach = flow->speed_of_sound > 0 ? V / flow->speed_of_sound : 0;
  ds_aero_coeffs c;
  ds_status st = ds_aero_eval(aero, &s, &c, NULL, NULL, err);
  if (st != DS_OK) return st;
  double qS = 0.5 * flow->density * V * V * b->area_m2;
  double qSc = qS * b->diameter_m;
  if (!flow->rolled) {
    force[0] = qS * c.CX, force[1] = qS * c.CY, force[2] = qS * c.CZ;
    moment_cg[0] = qSc * c.Cl, moment_cg[1] = qSc * c.Cm, moment_cg[2] = qSc * c.Cn;
  } else {
    /* body → rig: (x, y, z)_rig = (x, −z, y)_body */
    force[0] = qS * c.CX, force[1] = -qS * c.CZ, force[2] = qS * c.CY;
    moment_cg[0] = qSc * c.Cl, moment_cg[1] = -qSc * c.Cn, moment_cg[2] = qSc * c.Cm;
  }
  return DS_OK;
}

void ds_tdt_rig_to_body(const double rig[3], double body[3]) {
  double x = rig[0], y = rig[1], z = rig[2];
  body[0] = x, body[1] = z, body[2] = -y;
}

void ds_tdt_roll_body(const ds_body *b, ds_body *rolled) {
  /* R maps body components to rig components: rig = R body with rows
  ** (1 0 0), (0 0 −1), (0 1 0); the tensor transforms as R I Rᵀ. */
  static const double R[3][3] = { { 1, 0, 0 }, { 0, 0, -1 }, { 0, 1, 0 } };
  *rolled = *b;
  for (int i = 0; i < 3; i++) {
    rolled->cg_m[i] = 0;
    for (int k = 0; k < 3; k++) rolled->cg_m[i] += R[i][k] * b->cg_m[k];
    for (int j = 0; j < 3; j++) {
      double v = 0;
      for (int k = 0; k < 3; k++)
        for (int l = 0; l < 3; l++) v += R[i][k] * b->inertia[k][l] * R[j][l];
      rolled->inertia[i][j] = v;
    }
  }
}

void ds_tdt_balance_loads(const ds_body *b, const ds_tdt_geometry *geo, double theta, double q,
                          double qdot, const double force[3], const double moment_cg[3],
                          double out[6]) {
  ds_tdt_balance_loads_sc(b, geo, sin(theta), cos(theta), q, qdot, force, moment_cg, out);
}

/* The part of the balance loads that does not depend on the aerodynamic
** loads: gravity and the d'Alembert inertia terms of the motion. */
typedef struct inertial_loads {
  double mg[3], ma[3];        /* m g_b and m a_cg */
  double Iwd[3], wIw[3];      /* I ω̇ and ω × I ω */
  double rb[3];               /* balance → CG */
} inertial_loads;

static inline void inertial_part(const ds_body *b, const ds_tdt_geometry *geo, double sin_theta, double cos_theta,
                                 double q, double qdot, inertial_loads *il) {
  const double m = b->mass_kg;
  const double r[3] = { b->cg_m[0] - geo->pivot_x, b->cg_m[1], b->cg_m[2] };   /* pivot → CG */
  const double w[3] = { 0, q, 0 }, wd[3] = { 0, qdot, 0 };
  double a[3], t1[3], t2[3];
  /* The pivot is fixed in the tunnel: a_cg = ω̇ × r + ω × (ω × r). */
  cross(wd, r, a);
  cross(w, r, t1);
  cross(w, t1, t2);
  for (int i = 0; i < 3; i++) a[i] += t2[i];
  /* Gravity in body axes for attitude θ (φ = ψ = 0). */
  const double g[3] = { -DS_G0 * sin_theta, 0, DS_G0 * cos_theta };
  for (int i = 0; i < 3; i++) il->mg[i] = m * g[i], il->ma[i] = m * a[i];
  /* Rate of change of angular momentum I ω̇ + ω × I ω (full tensor, so
  ** products of inertia show up in roll and yaw). */
  double Iw[3];
  for (int i = 0; i < 3; i++) {
    Iw[i] = b->inertia[i][1] * q;
    il->Iwd[i] = b->inertia[i][1] * qdot;
  }
  cross(w, Iw, il->wIw);
  il->rb[0] = b->cg_m[0] - geo->balance_x, il->rb[1] = b->cg_m[1], il->rb[2] = b->cg_m[2];
}

/* F = F_aero + m g_b − m a_cg; couple about the CG: the aerodynamic moment
** minus I ω̇ + ω × I ω; moved to the balance centre. */
static inline void combine(const inertial_loads *il, const double force[3], const double moment_cg[3], double out[6]) {
  double F[3], rxF[3];
  for (int i = 0; i < 3; i++) F[i] = force[i] + il->mg[i] - il->ma[i];
  cross(il->rb, F, rxF);
  for (int i = 0; i < 3; i++) {
    out[i] = F[i];
    out[3 + i] = moment_cg[i] - il->Iwd[i] - il->wIw[i] + rxF[i];
  }
}

void ds_tdt_balance_loads_sc(const ds_body *b, const ds_tdt_geometry *geo, double sin_theta, double cos_theta,
                             double q, double qdot, const double force[3], const double moment_cg[3], double out[6]) {
  inertial_loads il;
  inertial_part(b, geo, sin_theta, cos_theta, q, qdot, &il);
  combine(&il, force, moment_cg, out);
}

void ds_tdt_balance_loads_pair(const ds_body *b, const ds_tdt_geometry *geo, double sin_theta, double cos_theta,
                               double q, double qdot, const double force[3], const double moment_cg[3],
                               double out_on[6], double out_off[6]) {
  static const double zero[3] = { 0, 0, 0 };
  inertial_loads il;
  inertial_part(b, geo, sin_theta, cos_theta, q, qdot, &il);
  combine(&il, force, moment_cg, out_on);
  combine(&il, zero, zero, out_off);
}

double ds_tdt_pivot_moment(const ds_body *b, const ds_tdt_geometry *geo, double theta,
                           const double force[3], const double moment_cg[3]) {
  const double m = b->mass_kg;
  const double rx = b->cg_m[0] - geo->pivot_x, rz = b->cg_m[2];
  const double gx = -DS_G0 * sin(theta), gz = DS_G0 * cos(theta);
  const double Fx = force[0] + m * gx, Fz = force[2] + m * gz;
  /* (r × F)_y = r_z F_x − r_x F_z */
  return moment_cg[1] + rz * Fx - rx * Fz;
}

double ds_tdt_pivot_inertia(const ds_body *b, const ds_tdt_geometry *geo) {
  assert(b && geo);
  const double rx = b->cg_m[0] - geo->pivot_x, rz = b->cg_m[2];
  return b->inertia[1][1] + b->mass_kg * (rx * rx + rz * rz);
}

static inline void coefficients(const double rb[3], double qS, double qSc, const double tared[6], double coeff[6]) {
  double rxF[3];
  cross(rb, tared, rxF);
  for (int i = 0; i < 3; i++) {
    coeff[i] = tared[i] / qS;
    coeff[3 + i] = (tared[3 + i] - rxF[i]) / qSc;
  }
}

void ds_tdt_loads_to_coefficients(const ds_body *b, const ds_tdt_geometry *geo, double qbar,
                                  const double tared[6], double coeff[6]) {
  const double rb[3] = { b->cg_m[0] - geo->balance_x, b->cg_m[1], b->cg_m[2] };
  const double qS = qbar * b->area_m2, qSc = qS * b->diameter_m;
  coefficients(rb, qS, qSc, tared, coeff);
}

/* Compiled for AVX2 and for the baseline, the one to run picked at load
** time: the four-sample vectors are one register there and two here. No
** fused multiply-add in either (AVX2 does not enable it): the same bits. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define RIG_HOT __attribute__((target_clones("avx2", "default")))
#else
#define RIG_HOT
#endif
typedef double v4d __attribute__((vector_size(32)));

RIG_HOT void ds_tdt_tared_coefficients(const ds_body *b, const ds_tdt_geometry *geo, double qbar, const double *const on[6],
                                       const double *const off[6], size_t n, double *const coeff[6]) {
  assert(b && geo && on && off && coeff);
  const double rb[3] = { b->cg_m[0] - geo->balance_x, b->cg_m[1], b->cg_m[2] };
  const double qS = qbar * b->area_m2, qSc = qS * b->diameter_m;
  /* coefficients() four samples at a time in vector registers: the same
  ** operations on each sample (no fused multiply-add), so the same numbers */
  size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    v4d T[6], c[6];
    for (int i = 0; i < 6; i++) {
      v4d won, woff;
      memcpy(&won, on[i] + k, sizeof won);
      memcpy(&woff, off[i] + k, sizeof woff);
      T[i] = won - woff;
    }
    const v4d rxF[3] = { rb[1] * T[2] - rb[2] * T[1], rb[2] * T[0] - rb[0] * T[2], rb[0] * T[1] - rb[1] * T[0] };
    for (int i = 0; i < 3; i++) {
      c[i] = T[i] / qS;
      c[3 + i] = (T[3 + i] - rxF[i]) / qSc;
    }
    for (int i = 0; i < 6; i++) memcpy(coeff[i] + k, &c[i], sizeof c[i]);
  }
  for (; k < n; k++) {
    double tared[6], c[6];
    for (int i = 0; i < 6; i++) tared[i] = on[i][k] - off[i][k];
    coefficients(rb, qS, qSc, tared, c);
    for (int i = 0; i < 6; i++) coeff[i][k] = c[i];
  }
}

/* ------------------------------------------------ pitch ODE (integrator.h) */

ds_status ds_tdt_ode_solve(ds_integrator *it, ds_ode_rhs_fn rhs, void *user, const ds_error *rhs_err,
                           const double *y0, double t0, const double *times, size_t nt,
                           const ds_tdt_ode_opts *opts, double *out, ds_error *err) {
  assert(it && rhs && y0 && opts && (nt == 0 || (times && out)));
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = opts->stiff ? DS_ODE_BDF : DS_ODE_ADAMS;
  o.newton = 1;   /* a dense Newton iteration under Adams too: the stops and the Coulomb sign are stiff */
  o.rtol = opts->rtol, o.atol = opts->atol;
  o.max_step = opts->max_step;
  o.max_steps = 2000000;   /* per output interval */
  ds_ode_result res;
  ds_status st = ds_integrate_at(it, &o, rhs, user, t0, y0, times, nt, out, rhs_err, &res, err);
  if (st == DS_OK || !res.solver_failed) return st;
  /* The layer's sentence (the cause, the time, CVODES's words) and what
  ** the rig's state at that time says: a diverging motion, or a contact
  ** too stiff for the tolerances. */
  const double *y = ds_integrator_state(it);
  const double th = y[0], q = y[1];
  char hint[200] = "";
  if (!isfinite(th) || fabs(th) > 1.0 || fabs(q) > 200.0)
    snprintf(hint, sizeof hint,
             "; the motion diverges (theta = %.3g rad, q = %.3g rad/s): an unstable aerodynamic "
             "stiffness (Cma > 0 about the pivot) or negative damping?", th, q);
  else if (opts->stiff && res.step_failure)
    snprintf(hint, sizeof hint,
             "; theta = %.3g rad: a stop contact or the friction too stiff for the tolerances?", th);
  const char *when = res.t_end < 0 ? "; t < 0 is the settling before the record, which starts at t = 0" : "";
  if (*when || *hint) {
    ds_error base = *err;
    ds_fail(err, st, "%s%s%s", base.message, when, hint);
  }
  return st;
}
