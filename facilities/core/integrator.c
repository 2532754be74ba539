/*
** integrator.c — CVODES (SUNDIALS 6.4) behind a small interface
** (integrator.h): one-step mode, samples from the Nordsieck polynomial,
** root events, memory reuse, and the translation of every return flag;
** DS_ODE_DOP853 runs go to dop853.c with the same checks and first sample.
*/
#include "integrator.h"

#include <assert.h>
#include <cvodes/cvodes.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "dop853.h"
#include "interrupt.h"

#define QMAX 12   /* Adams' maximum order; BDF's is 5 */

struct ds_integrator {
  size_t n;
  int nroots;
  SUNContext sun;
  void *mem;
  int mem_config;        /* mem_config() of the method, iteration and mode mem was created for, or −1 */
  int initialised;       /* CVodeInit done (later runs use CVodeReInit) */
  N_Vector y, dky, atol;
  SUNNonlinearSolver nls;
  SUNMatrix jac;
  SUNLinearSolver ls;
  double *taylor;        /* (QMAX+1) × n: Taylor coefficients of the last step */
  double *herm;          /* 6 × n: y, y', y'' at the step's start, then at its end */
  int *rootsfound;
  ds_dop853 *rk;         /* the DOP853 workspace */
  /* the current run */
  ds_ode_rhs_fn rhs;
  ds_ode_root_fn roots;
  void *ctx;
  double herm_t0;        /* time of the Hermite start values */
  int rhs_failed;        /* the rhs returned < 0 during this run */
  double rhs_fail_t;
  char cvmsg[DS_CVODE_MESSAGE_MAX];   /* CVODES's own last error (ds_cvode_keep_message) */
};

void ds_cvode_keep_message(int code, const char *module, const char *function, char *msg, void *buf) {
  if (code < 0) snprintf(buf, DS_CVODE_MESSAGE_MAX, "%s: %s", function ? function : "?", msg ? msg : "");
}

ds_status ds_cvode_check_words(int flag, const char *call, double t, const char *words, ds_error *err) {
  if (flag >= 0) return DS_OK;
  ds_error base;
  ds_cvode_check(flag, call, t, &base);
  return ds_fail(err, base.status, "%s%s%s", base.message, words && words[0] ? "; CVODES: " : "",
                 words ? words : "");
}

/* The counters of a run into res (the step count too when steps_too). The
** getters fail only on NULL memory, which no caller passes; the first
** failure's flag is returned, for the caller to report (or, on a path that
** already reports a failure, to leave the counters it could not read at 0). */
static int read_counters(void *mem, int steps_too, ds_ode_result *res) {
  long nst = 0, nfe = 0, netf = 0, ncf = 0;
  int q = 0, flag = 0;
  if (steps_too && (flag = CVodeGetNumSteps(mem, &nst)) >= 0) res->steps = nst;
  if (flag >= 0 && (flag = CVodeGetNumRhsEvals(mem, &nfe)) >= 0) res->rhs_evals = nfe;
  if (flag >= 0 && (flag = CVodeGetNumErrTestFails(mem, &netf)) >= 0) res->error_test_failures = netf;
  if (flag >= 0 && (flag = CVodeGetNumNonlinSolvConvFails(mem, &ncf)) >= 0) res->convergence_failures = ncf;
  if (flag >= 0 && (flag = CVodeGetLastOrder(mem, &q)) >= 0) res->last_order = q;
  return flag;
}

/* A failure of the right-hand side sticks for the rest of the run: CVODES
** treats a failed evaluation inside the corrector as recoverable and would
** shrink the step towards the edge of the model's envelope for as long as
** its step limit allows (minutes in CV_NORMAL mode, where the layer does not
** see the steps); failing every later call ends the step at once. */
static int rhs_wrap(realtype t, N_Vector y, N_Vector ydot, void *data) {
  ds_integrator *it = data;
  if (it->rhs_failed) return -1;
  int rc = it->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), it->ctx);
  if (rc < 0 && !it->rhs_failed) {
    it->rhs_failed = 1;
    it->rhs_fail_t = t;
  }
  return rc;
}

static int root_wrap(realtype t, N_Vector y, realtype *g, void *data) {
  ds_integrator *it = data;
  if (!it->roots) {
    for (int i = 0; i < it->nroots; i++) g[i] = 1;
    return 0;
  }
  return it->roots(t, N_VGetArrayPointer(y), g, it->ctx);
}

void ds_ode_options_default(ds_ode_options *o) {
  memset(o, 0, sizeof *o);
  o->method = DS_ODE_ADAMS;
  o->rtol = 1e-8;
  o->atol = 1e-10;
  o->max_steps = 10000000;
  o->output = DS_OUTPUT_HERMITE;
}

ds_status ds_cvode_check(int flag, const char *call, double t, ds_error *err) {
  if (flag >= 0) return DS_OK;
  switch (flag) {
  case CV_TOO_MUCH_WORK:
    return ds_fail(err, DS_ESOLVER,
                   "CVODES: too many steps before t=%g s; the motion is diverging or much faster than expected", t);
  case CV_TOO_MUCH_ACC:
    return ds_fail(err, DS_ESOLVER,
                   "CVODES: the requested accuracy cannot be reached at t=%g s (rtol/atol near machine precision); "
                   "loosen the tolerances", t);
  case CV_ERR_FAILURE:
    return ds_fail(err, DS_ESOLVER,
                   "CVODES: step size underflow at t=%g s (the error test failed repeatedly); the model left the "
                   "working envelope, or a force jumps?", t);
  case CV_CONV_FAILURE:
  case CV_NLS_FAIL:
    return ds_fail(err, DS_ESOLVER,
                   "CVODES: the corrector iteration did not converge at t=%g s; the problem may be stiff here "
                   "(try method = \"bdf\")", t);
  case CV_LINIT_FAIL:
  case CV_LSETUP_FAIL:
  case CV_LSOLVE_FAIL:
    return ds_fail(err, DS_ESOLVER, "CVODES: the linear solver failed in %s at t=%g s (singular Jacobian?)", call, t);
  case CV_RTFUNC_FAIL:
    return ds_fail(err, DS_ESOLVER, "CVODES: the event (root) function failed at t=%g s", t);
  case CV_MEM_FAIL:
    return ds_fail(err, DS_ENOMEM, "CVODES: out of memory in %s", call);
  case CV_ILL_INPUT:
    return ds_fail(err, DS_EINVAL, "CVODES: %s rejected its input at t=%g s (tolerances, times or step limits)",
                   call, t);
  case CV_TOO_CLOSE:
    return ds_fail(err, DS_EINVAL, "CVODES: the integration interval is too short (t=%g s)", t);
  case CV_RHSFUNC_FAIL:
  case CV_FIRST_RHSFUNC_ERR:
  case CV_REPTD_RHSFUNC_ERR:
  case CV_UNREC_RHSFUNC_ERR:
    return ds_fail(err, DS_ESOLVER, "CVODES: the equations of motion failed after t=%g s", t);
  default: {
    char *name = CVodeGetReturnFlagName(flag);
    ds_fail(err, DS_ESOLVER, "CVODES: %s failed at t=%g s (%s)", call, t, name ? name : "unknown flag");
    free(name);
    return DS_ESOLVER;
  }
  }
}

void ds_integrator_free(ds_integrator *it) {
  if (!it) return;
  if (it->mem) CVodeFree(&it->mem);
  if (it->nls) SUNNonlinSolFree(it->nls);
  if (it->ls) SUNLinSolFree(it->ls);
  if (it->jac) SUNMatDestroy(it->jac);
  if (it->y) N_VDestroy(it->y);
  if (it->dky) N_VDestroy(it->dky);
  if (it->atol) N_VDestroy(it->atol);
  if (it->sun) SUNContext_Free(&it->sun);
  free(it->taylor);
  free(it->herm);
  free(it->rootsfound);
  ds_dop853_free(it->rk);
  free(it);
}

ds_status ds_integrator_new(size_t n, int nroots, ds_integrator **out, ds_error *err) {
  *out = NULL;
  if (n == 0) return ds_fail(err, DS_EINVAL, "an integrator needs at least one state");
  ds_integrator *it = calloc(1, sizeof *it);
  if (!it) return ds_fail(err, DS_ENOMEM, "out of memory for the integrator");
  it->n = n;
  it->nroots = nroots > 0 ? nroots : 0;
  it->mem_config = -1;
  if (SUNContext_Create(NULL, &it->sun) != 0) {
    ds_integrator_free(it);
    return ds_fail(err, DS_ENOMEM, "could not create a SUNDIALS context");
  }
  it->y = N_VNew_Serial((sunindextype)n, it->sun);
  it->dky = N_VNew_Serial((sunindextype)n, it->sun);
  it->atol = N_VNew_Serial((sunindextype)n, it->sun);
  /* Fused vector operations: one loop for a linear combination instead of a
  ** chain of N_VScale/N_VLinearSum calls (CVODES's vectors are clones of y,
  ** so they inherit it). For 13 states the call overhead is the cost. */
  if ((it->y && N_VEnableFusedOps_Serial(it->y, 1) != 0) || (it->dky && N_VEnableFusedOps_Serial(it->dky, 1) != 0)) {
    ds_integrator_free(it);
    return ds_fail(err, DS_ESOLVER, "SUNDIALS: N_VEnableFusedOps_Serial refused the integrator's vectors");
  }
  it->taylor = calloc((QMAX + 1) * n, sizeof *it->taylor);
  it->herm = calloc(6 * n, sizeof *it->herm);
  it->rootsfound = calloc(it->nroots ? (size_t)it->nroots : 1, sizeof *it->rootsfound);
  if (!it->y || !it->dky || !it->atol || !it->taylor || !it->herm || !it->rootsfound) {
    ds_integrator_free(it);
    return ds_fail(err, DS_ENOMEM, "out of memory for the integrator");
  }
  ds_status st = ds_dop853_new(n, it->nroots, &it->rk, err);
  if (st != DS_OK) {
    ds_integrator_free(it);
    return st;
  }
  *out = it;
  return DS_OK;
}

/* One number per CVODES set-up: the method, Newton or fixed point under
** Adams, and whether the memory serves ds_integrate_at (CV_NORMAL, no stop
** time: a stop time survives CVodeReInit, so the two modes never share). */
static int mem_config(ds_ode_method method, int newton, int normal_mode) {
  return (int)method + 3 * (newton != 0) + 6 * (normal_mode != 0);
}

/* (Re)creates the CVODES memory for the set-up (only when it changes). */
static ds_status ensure_memory(ds_integrator *it, ds_ode_method method, int newton, int normal_mode, double t0,
                               ds_error *err) {
  int flag;
  const int config = mem_config(method, newton, normal_mode);
  if (it->mem && it->mem_config == config) {
    flag = CVodeReInit(it->mem, t0, it->y);
    return ds_cvode_check(flag, "CVodeReInit", t0, err);
  }
  if (it->mem) CVodeFree(&it->mem);
  if (it->nls) SUNNonlinSolFree(it->nls), it->nls = NULL;
  if (it->ls) SUNLinSolFree(it->ls), it->ls = NULL;
  if (it->jac) SUNMatDestroy(it->jac), it->jac = NULL;
  it->mem = CVodeCreate(method == DS_ODE_BDF ? CV_BDF : CV_ADAMS, it->sun);
  if (!it->mem) return ds_fail(err, DS_ENOMEM, "CVODES: CVodeCreate failed (out of memory)");
  it->mem_config = config;
  flag = CVodeSetErrHandlerFn(it->mem, ds_cvode_keep_message, it->cvmsg);
  if (flag < 0) return ds_cvode_check(flag, "CVodeSetErrHandlerFn", t0, err);
  flag = CVodeInit(it->mem, rhs_wrap, t0, it->y);
  if (flag < 0) return ds_cvode_check(flag, "CVodeInit", t0, err);
  flag = CVodeSetUserData(it->mem, it);
  if (flag < 0) return ds_cvode_check(flag, "CVodeSetUserData", t0, err);
  if (method == DS_ODE_ADAMS && !newton) {
    /* Non-stiff: fixed-point iteration needs no Jacobian. */
    it->nls = SUNNonlinSol_FixedPoint(it->y, 0, it->sun);
    if (!it->nls) return ds_fail(err, DS_ENOMEM, "SUNDIALS: could not create the fixed-point solver");
    flag = CVodeSetNonlinearSolver(it->mem, it->nls);
    if (flag < 0) return ds_cvode_check(flag, "CVodeSetNonlinearSolver", t0, err);
  } else {
    it->jac = SUNDenseMatrix((sunindextype)it->n, (sunindextype)it->n, it->sun);
    it->ls = it->jac ? SUNLinSol_Dense(it->y, it->jac, it->sun) : NULL;
    if (!it->ls) return ds_fail(err, DS_ENOMEM, "SUNDIALS: could not create the dense linear solver");
    flag = CVodeSetLinearSolver(it->mem, it->ls, it->jac);
    if (flag < 0) return ds_cvode_check(flag, "CVodeSetLinearSolver", t0, err);
  }
  if (it->nroots > 0) {
    flag = CVodeRootInit(it->mem, it->nroots, root_wrap);
    if (flag < 0) return ds_cvode_check(flag, "CVodeRootInit", t0, err);
  }
  return DS_OK;
}

static void copy_out(double *dst, const double *src, size_t n) { memcpy(dst, src, n * sizeof *dst); }

/* A run's callbacks and start: no failure and no CVODES message yet, y0 in
** the state vector (returned). */
static double *begin_run(ds_integrator *it, ds_ode_rhs_fn rhs, ds_ode_root_fn roots, void *ctx, const double *y0) {
  it->rhs = rhs;
  it->roots = roots;
  it->ctx = ctx;
  it->cvmsg[0] = 0;
  it->rhs_failed = 0;
  double *y = N_VGetArrayPointer(it->y);
  copy_out(y, y0, it->n);
  return y;
}

/* The options of one run on the CVODES memory, for both ways of sampling:
** the tolerances (scalar or per state), the step bounds (0 is CVODES's own
** default: no limit, its estimate of the first step), CVODES's step limit
** per CVode call, the maximum order. Every return checked. */
static ds_status set_run_options(ds_integrator *it, const ds_ode_options *opt, long mxstep, double t0, ds_error *err) {
  void *mem = it->mem;
  int flag;
  if (opt->atol_vec) {
    copy_out(N_VGetArrayPointer(it->atol), opt->atol_vec, it->n);
    flag = CVodeSVtolerances(mem, opt->rtol, it->atol);
  } else {
    flag = CVodeSStolerances(mem, opt->rtol, opt->atol);
  }
  ds_status st;
  if ((st = ds_cvode_check(flag, opt->atol_vec ? "CVodeSVtolerances" : "CVodeSStolerances", t0, err)) ||
      (st = ds_cvode_check(CVodeSetMaxStep(mem, opt->max_step > 0 ? opt->max_step : 0.0), "CVodeSetMaxStep", t0, err)) ||
      (st = ds_cvode_check(CVodeSetInitStep(mem, opt->initial_step > 0 ? opt->initial_step : 0.0), "CVodeSetInitStep",
                           t0, err)) ||
      (st = ds_cvode_check(CVodeSetMaxNumSteps(mem, mxstep), "CVodeSetMaxNumSteps", t0, err)) ||
      (st = ds_cvode_check(CVodeSetMaxOrd(mem, opt->max_order > 0 ? opt->max_order : (opt->method == DS_ODE_BDF ? 5 : 12)),
                           "CVodeSetMaxOrd", t0, err)))
    return st;
  return DS_OK;
}

ds_status ds_integrate(ds_integrator *it, const ds_ode_options *opt, ds_ode_rhs_fn rhs, ds_ode_root_fn roots,
                       void *ctx, double t0, const double *y0, double dt, size_t nsamples, double *out,
                       const ds_error *rhs_err, ds_ode_result *res, ds_error *err) {
  ds_ode_options defaults;
  if (!opt) {
    ds_ode_options_default(&defaults);
    opt = &defaults;
  }
  memset(res, 0, sizeof *res);
  assert(it && rhs && y0 && res && (nsamples == 0 || out));
  res->root = -1;
  res->t_end = t0;
  const size_t n = it->n;
  if (nsamples == 0) return DS_OK;
  if (nsamples > 1 && !(dt > 0)) return ds_fail(err, DS_EINVAL, "the sample interval must be positive (got %g s)", dt);
  if (!(opt->rtol > 0) || !(opt->atol > 0 || opt->atol_vec))
    return ds_fail(err, DS_EINVAL, "tolerances must be positive (rtol %g, atol %g)", opt->rtol, opt->atol);
  if (opt->method != DS_ODE_ADAMS && opt->method != DS_ODE_BDF && opt->method != DS_ODE_DOP853)
    return ds_fail(err, DS_EINVAL, "ds_integrate: unknown ODE method %d", (int)opt->method);
  if (!(opt->fixed_step >= 0) || !isfinite(opt->fixed_step))
    return ds_fail(err, DS_EINVAL, "ds_integrate: fixed_step must be a finite step (s) or 0 (got %g)",
                   opt->fixed_step);
  if (opt->fixed_step > 0 && opt->method != DS_ODE_DOP853)
    return ds_fail(err, DS_EINVAL, "ds_integrate: fixed_step needs method DOP853 (CVODES always controls its step)");
  double *y = begin_run(it, rhs, roots, ctx, y0);
  copy_out(out, y0, n);
  res->nsamples = 1;
  if (nsamples == 1) return DS_OK;
  if (opt->method == DS_ODE_DOP853)
    return ds_dop853_integrate(it->rk, opt, rhs, roots, ctx, t0, y0, dt, nsamples, out, rhs_err, res, err);

  ds_status st = ensure_memory(it, opt->method, 0, 0, t0, err);
  if (st != DS_OK) return st;
  void *mem = it->mem;
  int flag;
  double t_last = t0 + (double)(nsamples - 1) * dt;
  /* CVODES's step limit per CVode call: one step per call here (the run's
  ** total is max_steps, counted below) */
  if ((st = set_run_options(it, opt, 100000, t0, err)) ||
      (st = ds_cvode_check(CVodeSetStopTime(mem, t_last), "CVodeSetStopTime", t0, err)))
    return st;

  long max_steps = opt->max_steps > 0 ? opt->max_steps : 10000000;
  size_t k = 1;
  double fuzz = 1e-9 * dt;
  double *dky = N_VGetArrayPointer(it->dky);
  while (k < nsamples) {
    double tret = t0;
    int sflag = CVode(mem, t_last, it->y, &tret, CV_ONE_STEP);
    flag = sflag;
    if (it->rhs_failed) {
      /* CVODES treats a failed right-hand side inside the corrector as
      ** recoverable and shrinks the step, creeping towards the edge of the
      ** envelope forever; a failure of the physics ends the run instead. */
      read_counters(mem, 1, res);   /* the failure below is what is reported */
      if (rhs_err && rhs_err->status != DS_OK)
        return ds_fail(err, rhs_err->status, "at t=%g s: %s", it->rhs_fail_t, rhs_err->message);
      return ds_fail(err, DS_ESOLVER, "the equations of motion failed at t=%g s", it->rhs_fail_t);
    }
    if (flag < 0) {
      sunrealtype tc = tret;
      if (CVodeGetCurrentTime(mem, &tc) < 0) tc = tret;   /* the time of the last return, then */
      st = ds_cvode_check_words(flag, "CVode", tc, it->cvmsg, err);
      if ((flag == CV_RHSFUNC_FAIL || flag == CV_FIRST_RHSFUNC_ERR || flag == CV_REPTD_RHSFUNC_ERR ||
           flag == CV_UNREC_RHSFUNC_ERR) &&
          rhs_err && rhs_err->status != DS_OK) {
        st = ds_fail(err, rhs_err->status, "at t=%g s: %s", it->rhs_failed ? it->rhs_fail_t : tc, rhs_err->message);
      }
      read_counters(mem, 1, res);   /* the failure above is what is reported */
      return st;
    }
    res->steps++;
    double tcur = tret;
    flag = CVodeGetCurrentTime(mem, &tcur);
    if (flag < 0) return ds_cvode_check(flag, "CVodeGetCurrentTime", tret, err);
    double tlimit = sflag == CV_ROOT_RETURN ? tret : tcur;
    if (opt->output == DS_OUTPUT_HERMITE) {
      /* End values of this step: y (CVode's output, unless a root moved it),
      ** y' and y'' from the interpolant. The start values are the previous
      ** step's end values (at the first step, taken now at t0). */
      double *y0h = it->herm, *y1h = it->herm + 3 * n;
      if (res->steps == 1) {
        copy_out(y0h, y0, n);
        for (int j = 1; j <= 2; j++) {
          flag = CVodeGetDky(mem, t0, j, it->dky);
          if (flag == CV_BAD_K) { /* an order-1 start: its interpolant has no curvature */
            memset(y0h + (size_t)j * n, 0, n * sizeof *y0h);
            continue;
          }
          if (flag < 0) return ds_cvode_check(flag, "CVodeGetDky", t0, err);
          copy_out(y0h + (size_t)j * n, dky, n);
        }
        it->herm_t0 = t0;
      }
      for (int j = sflag == CV_ROOT_RETURN ? 0 : 1; j <= 2; j++) {
        flag = CVodeGetDky(mem, tcur, j, it->dky);
        if (flag == CV_BAD_K) { /* order 1 (the first, tiny steps): zero curvature, as CVODES's own interpolant */
          memset(y1h + (size_t)j * n, 0, n * sizeof *y1h);
          continue;
        }
        if (flag < 0) return ds_cvode_check(flag, "CVodeGetDky", tcur, err);
        copy_out(y1h + (size_t)j * n, dky, n);
      }
      if (sflag != CV_ROOT_RETURN) copy_out(y1h, y, n);
      double ta = it->herm_t0, h = tcur - ta;
      for (; k < nsamples; k++) {
        double tk = t0 + (double)k * dt;
        if (tk > tlimit + fuzz) break;
        double sv = (tk - ta) / h, s2 = sv * sv, s3 = s2 * sv, s4 = s3 * sv, s5 = s4 * sv;
        double b0 = 1 - 10 * s3 + 15 * s4 - 6 * s5, b1 = h * (sv - 6 * s3 + 8 * s4 - 3 * s5);
        double b2 = h * h * (0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5), b3 = 10 * s3 - 15 * s4 + 6 * s5;
        double b4 = h * (-4 * s3 + 7 * s4 - 3 * s5), b5 = h * h * (0.5 * s3 - s4 + 0.5 * s5);
        double *o = out + k * n;
        for (size_t i = 0; i < n; i++)
          o[i] = b0 * y0h[i] + b1 * y0h[n + i] + b2 * y0h[2 * n + i] + b3 * y1h[i] + b4 * y1h[n + i] +
                 b5 * y1h[2 * n + i];
      }
      /* this step's end is the next step's start */
      memcpy(y0h, y1h, 3 * n * sizeof *y0h);
      it->herm_t0 = tcur;
    } else if (opt->output == DS_OUTPUT_DKY) {
      for (; k < nsamples; k++) {
        double tk = t0 + (double)k * dt;
        if (tk > tlimit + fuzz) break;
        if (tk > tcur) tk = tcur;
        flag = CVodeGetDky(mem, tk, 0, it->dky);
        if (flag < 0) return ds_cvode_check(flag, "CVodeGetDky", tk, err);
        copy_out(out + k * n, dky, n);
      }
    } else if (k < nsamples && t0 + (double)k * dt <= tlimit + fuzz) {
      /* Taylor coefficients of CVODES's interpolant about tcur, once per step;
      ** q is the order of the step just taken (valid on [tcur − h, tcur]). */
      int q = 1;
      flag = CVodeGetLastOrder(mem, &q);
      if (flag < 0) return ds_cvode_check(flag, "CVodeGetLastOrder", tcur, err);
      if (q > QMAX) q = QMAX;
      double fact = 1;
      int kmax = 0;
      for (int j = 0; j <= q; j++) {
        if (j > 0) fact *= j;
        flag = CVodeGetDky(mem, tcur, j, it->dky);
        if (flag == CV_BAD_K) break;
        if (flag < 0) return ds_cvode_check(flag, "CVodeGetDky", tcur, err);
        double *c = it->taylor + (size_t)j * n;
        for (size_t i = 0; i < n; i++) c[i] = dky[i] / fact;
        kmax = j;
      }
      for (; k < nsamples; k++) {
        double tk = t0 + (double)k * dt;
        if (tk > tlimit + fuzz) break;
        double s = tk - tcur;
        double *o = out + k * n;
        const double *top = it->taylor + (size_t)kmax * n;
        for (size_t i = 0; i < n; i++) o[i] = top[i];
        for (int j = kmax - 1; j >= 0; j--) {
          const double *c = it->taylor + (size_t)j * n;
          for (size_t i = 0; i < n; i++) o[i] = o[i] * s + c[i];
        }
      }
    }
    if (sflag == CV_ROOT_RETURN) {
      flag = CVodeGetRootInfo(mem, it->rootsfound);
      if (flag < 0) return ds_cvode_check(flag, "CVodeGetRootInfo", tret, err);
      for (int r = 0; r < it->nroots; r++)
        if (it->rootsfound[r]) {
          res->root = r;
          break;
        }
      res->t_end = tret;
      break;
    }
    res->t_end = tcur;
    if (tcur >= t_last) break;
    if (ds_interrupt_pending()) return ds_fail(err, DS_EINTERRUPTED, "interrupted at t=%g s", tcur);
    if (res->steps >= max_steps)
      return ds_fail(err, DS_ESOLVER, "CVODES: more than %ld steps before t=%g s; the motion is diverging?",
                     max_steps, tcur);
  }
  res->nsamples = k;
  /* the steps were counted above */
  return ds_cvode_check(read_counters(mem, 0, res), "CVodeGet* (the run's counters)", res->t_end, err);
}

const double *ds_integrator_state(const ds_integrator *it) { return N_VGetArrayPointer(it->y); }

ds_status ds_integrate_at(ds_integrator *it, const ds_ode_options *opt, ds_ode_rhs_fn rhs, void *ctx, double t0,
                          const double *y0, const double *times, size_t nt, double *out, const ds_error *rhs_err,
                          ds_ode_result *res, ds_error *err) {
  ds_ode_options defaults;
  if (!opt) {
    ds_ode_options_default(&defaults);
    opt = &defaults;
  }
  assert(it && rhs && y0 && res && (nt == 0 || (times && out)));
  memset(res, 0, sizeof *res);
  res->root = -1;
  res->t_end = t0;
  const size_t n = it->n;
  if (opt->method != DS_ODE_ADAMS && opt->method != DS_ODE_BDF)
    return ds_fail(err, DS_EINVAL, "ds_integrate_at: a CVODES method (Adams or BDF) is needed (got method %d)",
                   (int)opt->method);
  if (!(opt->rtol > 0) || !(opt->atol > 0 || opt->atol_vec))
    return ds_fail(err, DS_EINVAL, "tolerances must be positive (rtol %g, atol %g)", opt->rtol, opt->atol);
  if (opt->fixed_step != 0)
    return ds_fail(err, DS_EINVAL, "ds_integrate_at: fixed_step needs method DOP853 (CVODES always controls its step)");
  for (size_t k = 0; k < nt; k++)
    if (!(times[k] >= (k ? times[k - 1] : t0)))
      return ds_fail(err, DS_EINVAL, "ds_integrate_at: output time %zu (%g s) is before the one preceding it (%g s)", k,
                     times[k], k ? times[k - 1] : t0);
  double *y = begin_run(it, rhs, NULL, ctx, y0);
  if (nt == 0) return DS_OK;

  ds_status st = ensure_memory(it, opt->method, opt->newton, 1, t0, err);
  if (st != DS_OK) return st;
  void *mem = it->mem;
  int flag;
  /* max_steps is the limit of each output interval: CVODES's own mxstep */
  if ((st = set_run_options(it, opt, opt->max_steps > 0 ? opt->max_steps : 10000000, t0, err))) return st;

  double t = t0;
  for (size_t k = 0; k < nt; k++) {
    /* every output: a CVode call can take long when the motion is stiff or
    ** diverging, and Ctrl-C must answer within a second */
    if (ds_interrupt_pending()) return ds_fail(err, DS_EINTERRUPTED, "interrupted at t=%.4g s", t);
    if (times[k] > t) {
      flag = CVode(mem, times[k], it->y, &t, CV_NORMAL);
      if (flag < 0) {
        read_counters(mem, 1, res);   /* the failure below is what is reported */
        if (rhs_err && rhs_err->status != DS_OK) return ds_fail(err, rhs_err->status, "%s", rhs_err->message);
        if (it->rhs_failed) return ds_fail(err, DS_ESOLVER, "the equations of motion failed at t=%g s", it->rhs_fail_t);
        sunrealtype tc = t;
        if (CVodeGetCurrentTime(mem, &tc) != CV_SUCCESS) tc = t;
        if (CVodeGetDky(mem, tc, 0, it->y) != CV_SUCCESS)
          for (size_t i = 0; i < n; i++) y[i] = NAN;
        res->t_end = tc;
        res->solver_failed = 1;
        res->step_failure = flag == CV_TOO_MUCH_WORK || flag == CV_ERR_FAILURE || flag == CV_CONV_FAILURE;
        return ds_cvode_check_words(flag, "CVode", tc, it->cvmsg, err);
      }
    }
    copy_out(out + k * n, y, n);
  }
  res->nsamples = nt;
  res->t_end = t;
  return ds_cvode_check(read_counters(mem, 1, res), "CVodeGet* (the run's counters)", t, err);
}
