/*
** tdt_rig.c — gas, aerodynamic state, balance loads and pivot dynamics of
** the TDT pitch rigs (tdt_rig.h). Pure functions of their arguments.
*/
#include "tdt_rig.h"

#include <math.h>

static void cross(const double a[3], const double b[3], double c[3]) {
  double x = a[1] * b[2] - a[2] * b[1];
  double y = a[2] * b[0] - a[0] * b[2];
  double z = a[0] * b[1] - a[1] * b[0];
  c[0] = x, c[1] = y, c[2] = z;
}

ds_status ds_tdt_aero_loads(const ds_aero *aero, const ds_body *b, const ds_tdt_flow *flow,
                            double theta, double q, double force[3], double moment_cg[3],
                            ds_error *err) {
  double V = flow->velocity + flow->gust_u;
  if (!(flow->velocity > 0) || !aero) {
    for (int i = 0; i < 3; i++) force[i] = moment_cg[i] = 0;
    return DS_OK;
  }
  /* α = θ + w′/V: the gust tilts the relative wind; the model itself stays
  ** on the tunnel axis (see the assumptions in tdt_rig.h). */
  double alpha = flow->gust_w != 0 ? theta + atan2(flow->gust_w, V) : theta;
  ds_aero_state s = { 0 };
  s.alpha_rad = alpha;
  s.beta_rad = 0;
  s.alpha_total_rad = fabs(alpha);
  s.phi_aero_rad = alpha >= 0 ? 0 : M_PI;   /* atan2(v, w) with v = 0 */
  s.qhat = q * b->diameter_m / (2 * V);
  s.alpha_dot_hat = s.qhat;                 /* α = θ, so α̇ = q */
  s.mach = flow->speed_of_sound > 0 ? V / flow->speed_of_sound : 0;
  ds_aero_coeffs c;
  ds_status st = ds_aero_eval(aero, &s, &c, NULL, NULL, err);
  if (st != DS_OK) return st;
  double qS = 0.5 * flow->density * V * V * b->area_m2;
  double qSc = qS * b->diameter_m;
  force[0] = qS * c.CX, force[1] = qS * c.CY, force[2] = qS * c.CZ;
  moment_cg[0] = qSc * c.Cl, moment_cg[1] = qSc * c.Cm, moment_cg[2] = qSc * c.Cn;
  return DS_OK;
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
  const double rx = b->cg_m[0] - geo->pivot_x, rz = b->cg_m[2];
  return b->inertia[1][1] + b->mass_kg * (rx * rx + rz * rz);
}

void ds_tdt_loads_to_coefficients(const ds_body *b, const ds_tdt_geometry *geo, double qbar,
                                  const double tared[6], double coeff[6]) {
  const double rb[3] = { b->cg_m[0] - geo->balance_x, b->cg_m[1], b->cg_m[2] };
  double rxF[3];
  cross(rb, tared, rxF);
  const double qS = qbar * b->area_m2, qSc = qS * b->diameter_m;
  for (int i = 0; i < 3; i++) {
    coeff[i] = tared[i] / qS;
    coeff[3 + i] = (tared[3 + i] - rxF[i]) / qSc;
  }
}

/* ------------------------------------------------------------ CVODES wrapper */
#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <stdio.h>

#include "integrator.h"
#include "interrupt.h"

typedef struct ode_ctx {
  ds_tdt_rhs rhs;
  void *user;
  int n;
  char message[256];   /* CVODES's own words for its last error (not on stderr) */
} ode_ctx;

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *ud) {
  ode_ctx *c = ud;
  return c->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), c->user) ? -1 : 0;
}

/* SUNDIALS prints its errors on stderr unless given a handler: keep the
** message for the ds_error instead. */
static void cv_error_handler(int code, const char *module, const char *function, char *msg,
                             void *ud) {
  ode_ctx *c = ud;
  if (code < 0) snprintf(c->message, sizeof c->message, "%s: %s", function, msg);
}

/* After a failed CVode call: the translator's sentence (integrator.h) with
** the time CVODES reached, a hint that fits the rig and the state it was
** in, and CVODES's own message. */
static ds_status ode_failure(void *mem, int flag, const ode_ctx *c, const ds_tdt_ode_opts *opts,
                             N_Vector y, double t_last, ds_error *err) {
  sunrealtype tc = t_last;
  if (CVodeGetCurrentTime(mem, &tc) != CV_SUCCESS) tc = t_last;
  double th = NAN, q = NAN;
  if (CVodeGetDky(mem, tc, 0, y) == CV_SUCCESS) th = NV_Ith_S(y, 0), q = NV_Ith_S(y, 1);
  ds_error base;
  ds_cvode_check(flag, "CVode", tc, &base);
  char hint[200] = "";
  if (!isfinite(th) || fabs(th) > 1.0 || fabs(q) > 200.0)
    snprintf(hint, sizeof hint,
             "; the motion diverges (theta = %.3g rad, q = %.3g rad/s): an unstable aerodynamic "
             "stiffness (Cma > 0 about the pivot) or negative damping?", th, q);
  else if (opts->stiff && (flag == CV_TOO_MUCH_WORK || flag == CV_ERR_FAILURE || flag == CV_CONV_FAILURE))
    snprintf(hint, sizeof hint,
             "; theta = %.3g rad: a stop contact or the friction too stiff for the tolerances?", th);
  const char *when = tc < 0 ? " (during the settling before the record, which starts at t = 0)" : "";
  return ds_fail(err, base.status, "%s%s%s%s%s", base.message, when, hint,
                 c->message[0] ? "; CVODES: " : "", c->message);
}

ds_status ds_tdt_ode_solve(ds_tdt_rhs rhs, void *user, const ds_error *rhs_err, int n,
                           const double *y0, double t0, const double *times, size_t nt,
                           const ds_tdt_ode_opts *opts, double *out, ds_error *err) {
  SUNContext sctx = NULL;
  if (SUNContext_Create(NULL, &sctx) != 0) return ds_fail(err, DS_ENOMEM, "CVODES: cannot create a context");
  ds_status st = DS_OK;
  N_Vector y = N_VNew_Serial(n, sctx);
  void *mem = CVodeCreate(opts->stiff ? CV_BDF : CV_ADAMS, sctx);
  SUNMatrix A = SUNDenseMatrix(n, n, sctx);
  SUNLinearSolver LS = y && A ? SUNLinSol_Dense(y, A, sctx) : NULL;
  ode_ctx c = { rhs, user, n, "" };
  if (!y || !mem || !A || !LS) {
    st = ds_fail(err, DS_ENOMEM, "CVODES: out of memory setting up the pitch integrator");
    goto done;
  }
  for (int i = 0; i < n; i++) NV_Ith_S(y, i) = y0[i];
  /* every set-up call through the one translator (integrator.h) */
  if ((st = ds_cvode_check(CVodeSetErrHandlerFn(mem, cv_error_handler, &c), "CVodeSetErrHandlerFn", t0, err)) ||
      (st = ds_cvode_check(CVodeInit(mem, cv_rhs, t0, y), "CVodeInit", t0, err)) ||
      (st = ds_cvode_check(CVodeSetUserData(mem, &c), "CVodeSetUserData", t0, err)) ||
      (st = ds_cvode_check(CVodeSStolerances(mem, opts->rtol, opts->atol), "CVodeSStolerances", t0, err)) ||
      (st = ds_cvode_check(CVodeSetLinearSolver(mem, LS, A), "CVodeSetLinearSolver", t0, err)) ||
      (st = ds_cvode_check(CVodeSetMaxNumSteps(mem, 2000000), "CVodeSetMaxNumSteps", t0, err)) ||
      (opts->max_step > 0 &&
       (st = ds_cvode_check(CVodeSetMaxStep(mem, opts->max_step), "CVodeSetMaxStep", t0, err))))
    goto done;
  double t = t0;
  for (size_t k = 0; k < nt; k++) {
    /* every output: a CVode call can take long when the motion is stiff or
    ** diverging, and Ctrl-C must answer within a second */
    if (ds_interrupt_pending()) {
      st = ds_fail(err, DS_EINTERRUPTED, "interrupted at t=%.4g s", t);
      goto done;
    }
    if (times[k] > t) {
      int flag = CVode(mem, times[k], y, &t, CV_NORMAL);
      if (flag < 0) {
        if (rhs_err && rhs_err->status != DS_OK) {
          ds_fail(err, rhs_err->status, "%s", rhs_err->message);
          st = rhs_err->status;
        } else {
          st = ode_failure(mem, flag, &c, opts, y, t, err);
        }
        goto done;
      }
    }
    for (int i = 0; i < n; i++) out[k * (size_t)n + (size_t)i] = NV_Ith_S(y, i);
  }
done:
  if (LS) SUNLinSolFree(LS);
  if (A) SUNMatDestroy(A);
  if (mem) CVodeFree(&mem);
  if (y) N_VDestroy(y);
  SUNContext_Free(&sctx);
  return st;
}
