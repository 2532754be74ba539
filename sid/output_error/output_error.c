/*
** output_error.c — the output-error engine (output_error.h): the CVODES
** simulation with forward sensitivities, the cost with its exact gradient
** and Gauss–Newton Hessian, the Ipopt solve inside the relaxation loop for
** R, the NLopt global start, and the uncertainty (Cramér–Rao bounds,
** residual-colour correction by FFT, correlation, identifiability warnings).
**
** Memory: everything a fit needs (CVODES memory and sensitivity vectors,
** output/residual/gradient buffers, the cost history) is allocated when the
** problem is built; evaluations only ReInit CVODES and overwrite buffers.
** Callbacks from CVODES, Ipopt and NLopt never raise: they record the failure
** in the problem and return the library's failure code.
*/
#include "output_error.h"

#include <IpStdCInterface.h>
#include <cvodes/cvodes.h>
#include <lapacke.h>
#include <math.h>
#include <nlopt.h>
#include <nvector/nvector_serial.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "dop853.h"
#include "integrator.h"
#include "interrupt.h"
#include "kiss_fftr.h"
#include "lazy_library.h"

#define NMAX SID_MAX_PARAMS
#define NXMAX SID_OE_MAX_STATES
#define NPMAX SID_OE_MAX_MODEL_PARAMS
#define NYMAX SID_OE_MAX_IO

/* A residual variance this many times the measured noise variance is not
** noise: the fit has missed the response (a local minimum, or a held
** parameter that is wrong). Coloured noise raises the ratio of a right fit
** above 1 — the fourth differences see only the noise's high frequencies:
** an AR(1) ρ = 0.9 sequence gives (1 + ρ)/(1 − ρ) ≈ 19, ρ = 0.95 ≈ 39 —
** while a missed oscillation leaves residuals of the order of the signal,
** 10³–10⁶ noise variances on the rigs' records. The default of
** opt.max_noise_ratio. */
#define OE_NOISE_RATIO_MAX 100.0
/* The model must explain more of the record than fitting noise could: a
** fit of n parameters to pure white noise removes about n noise variances
** from the residual sum of squares, up to ~2 ln N per frequency-like
** parameter when it searches frequencies (the periodogram's maximum, 17 at
** N = 6000); a real record's response is 10⁴–10⁹ noise variances. */
#define OE_EXPLAINED_MIN_PER_PARAM 25.0

/* ------------------------------------------------------------------ types */

typedef struct oe_free {
  char name[SID_NAME_MAX];   /* "Cmq", "alpha0", "alpha0_run2" */
  int pidx;                  /* index in the model's parameter vector */
  int run;                   /* -1: shared by all runs */
  double start, lo, hi;
  double scale;              /* finite-difference steps, tolerances */
  double search_lo, search_hi;
} oe_free;

typedef struct oe_run {
  struct sid_oe_problem *p;
  const sid_oe_model *model;
  const ds_dataset *ds;
  size_t n;                  /* samples */
  const double *t;
  const double *z[NYMAX];    /* measured outputs (NULL in sid_oe_simulate) */
  const double *u[NYMAX];    /* input channels */
  const double *ut;          /* times of the input channels */
  size_t nut;
  size_t uhint;              /* last interval found, for the interpolation */
  double theta[NPMAX];       /* this run's full parameter vector */
  double theta_default[NPMAX];
  int ns;                    /* sensitivity parameters of this run */
  int loc_pidx[NMAX];        /* sensitivity j → model parameter */
  int loc_gidx[NMAX];        /* sensitivity j → free parameter */
  size_t offset;             /* first sample of this run in the stacked buffers */
  size_t nvalid;             /* finite samples (all outputs) */
  /* scratch for the callbacks (no allocation inside CVODES) */
  double A[NXMAX * NXMAX], B[NXMAX * NPMAX];
  double jac_t, jac_x[NXMAX];
  int jac_valid;
  double ubuf[NYMAX];
} oe_run;

/* The integrator of every simulation of a fit, made once per fit and reused
** by every run (they share nx and Ns).
**
** DOP853 (the default) integrates the augmented system z = [x; s_1 … s_Ns]
** (ṡ_j = A s_j + B[:, p_j]) as one explicit Runge–Kutta problem and hands
** every sample to dp_sample from the dense output: for the rigs' 2-state
** model CVODES's own bookkeeping on vectors of length 2 (Nordsieck history,
** Newton corrector, one interpolation call per sample) was 85 % of a fit's
** time (docs/output_error.md, "Cost"). The sensitivities take part in the
** error test with CVODES's estimated tolerances (rtol, atol/p̄_j), so one
** rtol means the same in both.
**
** CVODES (option, and the fallback when DOP853 reaches its step limit) has
** user data = the integrator itself, and `run` says which run is being
** simulated: CVODES copies the user-data pointer into the sensitivity
** callback's data when CVodeSensInit1 attaches it, so a later
** CVodeSetUserData(run) would not reach it, and a joint fit's second run
** would get the sensitivities of the first run's model (tests/c/test_oe_fto.c).
** Its memory is made on first use. */
typedef struct oe_integrator {
  oe_run *run;               /* the run being simulated */
  size_t nx;
  int ns;
  sid_oe_integrator method;
  double rtol, atol;
  double pbar[NMAX];
  /* DOP853: workspaces for the states alone and with the sensitivities */
  ds_dop853 *dp_state, *dp_sens;
  double *atol_vec;          /* nx (1 + ns) absolute tolerances */
  int ns_run;                /* sensitivities in the current DOP853 run */
  size_t nfree_run;
  double *y_out, *J_out;     /* the current run's destination (dp_sample) */
  ds_error rhs_err;          /* why the model's rhs ended a DOP853 run */
  long dp_max_steps;
  int fallbacks;             /* DOP853 simulations repeated with CVODES */
  unsigned rhs_polls;        /* right-hand sides since the last look at the clock */
  /* CVODES */
  int cv_ready;
  SUNContext ctx;
  void *cv;
  N_Vector y;
  N_Vector *yS;
  int sens_on;
  SUNMatrix A;
  SUNLinearSolver LS;
  char message[DS_CVODE_MESSAGE_MAX];   /* last CVODES error, for the report (ds_cvode_keep_message) */
} oe_integrator;

struct sid_oe_problem {
  size_t nruns;
  oe_run *runs;
  size_t nx, ny, nu, np;
  size_t nfree;
  oe_free fr[NMAX];
  sid_oe_options opt;
  /* prior, in free-parameter coordinates */
  int has_prior;
  double prior_mean[NMAX];
  int prior_on[NMAX];
  double prior_info[NMAX * NMAX];   /* P⁻¹ */
  /* noise */
  double R[NYMAX * NYMAX], W[NYMAX * NYMAX];
  double zscale[NYMAX];
  /* stacked buffers over all runs: ntot samples */
  size_t ntot;
  double *y;       /* ntot × ny */
  double *v;       /* residuals, 0 where the measurement is missing */
  double *J;       /* ∂y/∂θ: ntot × ny × nfree */
  double *ysave;   /* finite-difference work: ntot × ny */
  /* evaluation cache */
  double xc[NMAX];
  int cache_state; /* 0 none, 1 cost, 2 cost + gradient + Hessian (with the current W) */
  double xs[NMAX];
  int sim_state;   /* y (1), y and J (2) in the buffers are those of xs; 0: neither */
  double cost, data_cost, grad[NMAX], H[NMAX * NMAX];
  oe_integrator integ;
  /* callback failures */
  int cb_failed;
  ds_error cb_err;
  int interrupted;
  int nl_stop_refused;       /* nlopt_force_stop failed inside the global search (nl_stop) */
  int timed_out;          /* the fit passed its time limit */
  int in_solver;          /* inside Ipopt or NLopt: the time limit may end a simulation */
  double deadline;        /* thread CPU seconds; 0: none */
  double best_cost;       /* the lowest cost this Ipopt solve has evaluated (+inf: none) */
  double best_x[NMAX];    /* and where: what a solve stopped by the time limit returns */
  double noise_var[NYMAX]; /* measurement-noise variance of each output, from the data */
  /* report */
  double *history;
  size_t nhist, hist_cap;
  int iterations, iter_this_solve, simulations;
  int gn_converged;
  int gn_stalled;        /* gn_converged by the stalled-line-search rule: take gn_step */
  int gn_active[NMAX];   /* at the last test: held on a bound (-1 lower, +1 upper) */
  double gn_step[NMAX];  /* at the last test: the Gauss–Newton step (0 for the held) */
  double last[NMAX];
  int have_last;
  /* global search */
  nlopt_opt nl;
  int nl_evals;
  int nl_dim[NMAX];
  double nl_x[NMAX];
};

/* The Gauss–Newton test's threshold, in standard errors of each parameter:
** a step below it is negligible. GN_STALL_SIGMA: the largest step taken when
** Ipopt's line search has just failed to lower the cost along it (see
** ip_intermediate): one standard error, inside the region where the bounds
** themselves take the model as linear in the parameters. GN_STALL_SOLVES:
** how many times a solve may end so before its end point is left as it is. */
#define GN_NEGLIGIBLE_SIGMA 1e-2
#define GN_STALL_SIGMA 1.0
#define GN_STALL_SOLVES 3

static int gn_step_negligible(sid_oe_problem *p, double sigma_fraction);

static double thread_seconds(void) {
  struct timespec ts;
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0.0;
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The fit's time limit (opt.max_seconds of this thread's CPU time). */
static int out_of_time(sid_oe_problem *p) {
  if (p->timed_out) return 1;
  if (p->deadline > 0 && thread_seconds() > p->deadline) p->timed_out = 1;
  return p->timed_out;
}

/* The time limit inside one simulation, looked at every RHS_POLL
** right-hand sides (≈ 0.05–0.5 ms of work; a thread-CPU clock read costs
** about one right-hand side): between two samples, where the per-sample
** check cannot look, DOP853 may take up to its step limit and CVODES creep
** through a stiff stretch for seconds. Only inside the solvers, where a
** failed simulation is a rejected point: the fit's own simulations after
** the limit (the estimate's) must finish. */
enum { RHS_POLL = 1024 };
#define RHS_OUT_OF_TIME(it, r) \
  ((++(it)->rhs_polls & (RHS_POLL - 1)) == 0 && (r)->p && (r)->p->in_solver && out_of_time((r)->p))


/* --------------------------------------------------------------- options */

void sid_oe_options_init(sid_oe_options *o) {
  memset(o, 0, sizeof *o);
  o->noise_cov = SID_OE_NOISE_DIAGONAL;
  o->global = SID_OE_GLOBAL_NONE;
  o->global_seed = 2026;
  o->gradient = SID_OE_SENSITIVITIES;
  o->max_iterations = 100;
  o->max_relaxations = 10;
  o->tol = 1e-10;
  o->rtol = 1e-7;
  o->atol = 1e-10;
  o->integrator = SID_OE_DOP853;
  o->warn_correlation = 0.95;
  o->warn_condition = 1e8;
  o->max_seconds = 60;
  o->max_noise_ratio = OE_NOISE_RATIO_MAX;
  o->restart = 1;
}

sid_oe_setting *sid_oe_options_setting(sid_oe_options *o, const char *name) {
  for (size_t i = 0; i < o->nsettings; i++)
    if (strcmp(o->setting[i].name, name) == 0) return &o->setting[i];
  if (o->nsettings == SID_MAX_PARAMS) return NULL;
  sid_oe_setting *s = &o->setting[o->nsettings++];
  snprintf(s->name, sizeof s->name, "%s", name);
  s->start = NAN;
  s->lo = -INFINITY;
  s->hi = INFINITY;
  s->fix = NAN;
  s->prior_mean = NAN;
  s->prior_sigma = NAN;
  return s;
}

ds_status sid_oe_options_estimate(sid_oe_options *o, const char *name, ds_error *err) {
  if (o->nestimate == SID_MAX_PARAMS)
    return ds_fail(err, DS_EINVAL, "output error: at most %d free parameters", SID_MAX_PARAMS);
  snprintf(o->estimate[o->nestimate++], SID_NAME_MAX, "%s", name);
  return DS_OK;
}

void sid_oe_report_init(sid_oe_report *r) {
  memset(r, 0, sizeof *r);
  r->global_cost = NAN;
  r->cost = NAN;
  r->start_cost = NAN;
  r->condition = NAN;
}

void sid_oe_report_free(sid_oe_report *r) {
  free(r->cost_history);
  r->cost_history = NULL;
  r->nhistory = 0;
}

const char *sid_oe_ipopt_status_string(int status) {
  switch (status) {
  case Solve_Succeeded: return "optimal solution found";
  case Solved_To_Acceptable_Level: return "solved to an acceptable level (not to the full tolerance)";
  case Infeasible_Problem_Detected: return "the problem is infeasible (bounds inconsistent?)";
  case Search_Direction_Becomes_Too_Small: return "the search direction became too small to make progress";
  case Diverging_Iterates: return "the iterates diverged (the cost is unbounded or the model left its domain)";
  case User_Requested_Stop: return "stopped on request";
  case Feasible_Point_Found: return "a feasible point was found";
  case Maximum_Iterations_Exceeded: return "the maximum number of iterations was reached";
  case Restoration_Failed: return "the restoration phase failed (no acceptable step from this point)";
  case Error_In_Step_Computation: return "the step could not be computed (singular Hessian?)";
  case Maximum_CpuTime_Exceeded: return "the time limit was reached";
  case Not_Enough_Degrees_Of_Freedom: return "not enough degrees of freedom";
  case Invalid_Problem_Definition: return "the problem definition is invalid";
  case Invalid_Option: return "an option is invalid";
  case Invalid_Number_Detected: return "the cost or its derivatives were not a number (the simulation failed)";
  case Unrecoverable_Exception: return "an unrecoverable exception occurred";
  case NonIpopt_Exception_Thrown: return "an exception was thrown outside Ipopt";
  case Insufficient_Memory: return "out of memory";
  case Internal_Error: return "internal error";
  default: return "unknown status";
  }
}

static const char *nlopt_words(nlopt_result r) {
  switch (r) {
  case NLOPT_SUCCESS: return "finished";
  case NLOPT_STOPVAL_REACHED: return "reached the target cost";
  case NLOPT_FTOL_REACHED: return "the cost stopped changing";
  case NLOPT_XTOL_REACHED: return "the parameters stopped changing";
  case NLOPT_MAXEVAL_REACHED: return "used its evaluation budget";
  case NLOPT_MAXTIME_REACHED: return "reached its time limit";
  case NLOPT_FAILURE: return "failed";
  case NLOPT_INVALID_ARGS: return "was given invalid arguments (bounds?)";
  case NLOPT_OUT_OF_MEMORY: return "ran out of memory";
  case NLOPT_ROUNDOFF_LIMITED: return "was limited by round-off";
  case NLOPT_FORCED_STOP: return "was stopped";
  default: return "returned an unknown status";
  }
}

/* -------------------------------------------------------------- the model */

/* Linear interpolation of the inputs at t, held at the ends. The hint makes
** the search O(1) for the nearly monotonic times CVODES asks for. */
static void inputs_at(oe_run *r, double t, double *u) {
  size_t nu = r->model->nu;
  if (nu == 0) return;
  const double *ts = r->ut;
  size_t n = r->nut, i = r->uhint;
  if (t <= ts[0]) {
    for (size_t j = 0; j < nu; j++) u[j] = r->u[j][0];
    return;
  }
  if (t >= ts[n - 1]) {
    for (size_t j = 0; j < nu; j++) u[j] = r->u[j][n - 1];
    return;
  }
  if (i >= n - 1) i = n - 2;
  while (i > 0 && ts[i] > t) i--;
  while (i + 2 < n && ts[i + 1] <= t) i++;
  r->uhint = i;
  double w = (t - ts[i]) / (ts[i + 1] - ts[i]);
  for (size_t j = 0; j < nu; j++) u[j] = r->u[j][i] + w * (r->u[j][i + 1] - r->u[j][i]);
}

static int cv_rhs(realtype t, N_Vector y, N_Vector ydot, void *ud) {
  oe_integrator *it = ud;
  oe_run *r = it->run;
  if (RHS_OUT_OF_TIME(it, r)) {
    snprintf(it->message, sizeof it->message, "the fit's time limit (max_seconds = %g s) was reached",
             r->p->opt.max_seconds);
    return -1;   /* unrecoverable: CVode returns at once */
  }
  inputs_at(r, t, r->ubuf);
  int st = r->model->ops->rhs(r->model, t, N_VGetArrayPointer(y), r->theta, r->ubuf,
                              N_VGetArrayPointer(ydot));
  /* positive: recoverable, CVODES retries with a smaller step; negative:
  ** the model's domain is left, the simulation ends */
  return st > 0 ? 1 : st < 0 ? -1 : 0;
}

/* A and B at (t, x), computed once for all the sensitivity equations CVODES
** asks for at the same point. */
static int jac_at(oe_run *r, double t, const double *x) {
  size_t nx = r->model->nx;
  if (r->jac_valid && r->jac_t == t && memcmp(r->jac_x, x, nx * sizeof *x) == 0) return 0;
  inputs_at(r, t, r->ubuf);
  int st = r->model->ops->jac(r->model, t, x, r->theta, r->ubuf, r->A, r->B);
  if (st) return 1;
  r->jac_t = t;
  memcpy(r->jac_x, x, nx * sizeof *x);
  r->jac_valid = 1;
  return 0;
}

static int cv_jac(realtype t, N_Vector y, N_Vector fy, SUNMatrix Jm, void *ud, N_Vector t1,
                  N_Vector t2, N_Vector t3) {
  oe_run *r = ((oe_integrator *)ud)->run;
  size_t nx = r->model->nx;
  if (jac_at(r, t, N_VGetArrayPointer(y))) return 1;
  for (size_t i = 0; i < nx; i++)
    for (size_t j = 0; j < nx; j++) SM_ELEMENT_D(Jm, i, j) = r->A[i * nx + j];
  return 0;
}

/* ṡ_j = A s_j + B[:, p_j]: the forward sensitivity equation of parameter j. */
static int cv_sens1(int Ns, realtype t, N_Vector y, N_Vector ydot, int iS, N_Vector yS,
                    N_Vector ySdot, void *ud, N_Vector t1, N_Vector t2) {
  oe_run *r = ((oe_integrator *)ud)->run;
  size_t nx = r->model->nx, np = r->model->np;
  if (jac_at(r, t, N_VGetArrayPointer(y))) return 1;
  const double *s = N_VGetArrayPointer(yS);
  double *ds = N_VGetArrayPointer(ySdot);
  int pj = r->loc_pidx[iS];
  for (size_t i = 0; i < nx; i++) {
    double acc = r->B[i * np + pj];
    for (size_t k = 0; k < nx; k++) acc += r->A[i * nx + k] * s[k];
    ds[i] = acc;
  }
  return 0;
}

/* The CVODES memory alone (the DOP853 path keeps running without it). */
static void cv_release(oe_integrator *it) {
  if (it->cv) CVodeFree(&it->cv);
  if (it->yS) N_VDestroyVectorArray(it->yS, it->ns);
  if (it->LS) SUNLinSolFree(it->LS);
  if (it->A) SUNMatDestroy(it->A);
  if (it->y) N_VDestroy(it->y);
  if (it->ctx) SUNContext_Free(&it->ctx);
  it->cv = NULL, it->yS = NULL, it->LS = NULL, it->A = NULL, it->y = NULL, it->ctx = NULL;
  it->cv_ready = 0;
  it->sens_on = 0;
}

static void integ_free(oe_integrator *it) {
  cv_release(it);
  ds_dop853_free(it->dp_state);
  ds_dop853_free(it->dp_sens);
  free(it->atol_vec);
  memset(it, 0, sizeof *it);
}

/* A SUNDIALS return through the project's translator (integrator.h), with
** CVODES's own words when its error handler recorded some. */
static ds_status cv_check(oe_integrator *it, int flag, const char *call, double t, ds_error *err) {
  return ds_cvode_check_words(flag, call, t, it->message, err);
}

/* CVODES: Adams (the pitch and 6DOF models are not stiff) with a Newton
** iteration on the analytic Jacobian, which the smoothed Coulomb term makes
** worth having near α̇ = 0. Sensitivities are corrected simultaneously and
** take part in the error test, so the gradients are as accurate as the
** states. Made on first use. */
static ds_status cv_setup(oe_integrator *it, ds_error *err) {
  size_t nx = it->nx;
  int ns = it->ns;
  double rtol = it->rtol, atol = it->atol;
  ds_status st = DS_OK;
  it->message[0] = '\0';
  if (SUNContext_Create(NULL, &it->ctx)) goto nomem;
  it->y = N_VNew_Serial((sunindextype)nx, it->ctx);
  if (!it->y) goto nomem;
  N_VConst(0.0, it->y);
  if (N_VEnableFusedOps_Serial(it->y, SUNTRUE) != 0) {
    st = ds_fail(err, DS_ESOLVER, "N_VEnableFusedOps_Serial refused the state vector");
    goto fail;
  }
  it->cv = CVodeCreate(CV_ADAMS, it->ctx);
  if (!it->cv) goto nomem;
  if ((st = cv_check(it, CVodeSetErrHandlerFn(it->cv, ds_cvode_keep_message, it->message),
                     "CVodeSetErrHandlerFn", 0.0, err)) ||
      (st = cv_check(it, CVodeInit(it->cv, cv_rhs, 0.0, it->y), "CVodeInit", 0.0, err)) ||
      (st = cv_check(it, CVodeSStolerances(it->cv, rtol, atol), "CVodeSStolerances", 0.0, err)))
    goto fail;
  it->A = SUNDenseMatrix((sunindextype)nx, (sunindextype)nx, it->ctx);
  if (!it->A) goto nomem;
  it->LS = SUNLinSol_Dense(it->y, it->A, it->ctx);
  if (!it->LS) goto nomem;
  if ((st = cv_check(it, CVodeSetLinearSolver(it->cv, it->LS, it->A), "CVodeSetLinearSolver",
                     0.0, err)) ||
      (st = cv_check(it, CVodeSetJacFn(it->cv, cv_jac), "CVodeSetJacFn", 0.0, err)) ||
      (st = cv_check(it, CVodeSetMaxNumSteps(it->cv, 20000), "CVodeSetMaxNumSteps", 0.0, err)))
    goto fail;
  /* Adams up to order 8, not 12, at ordinary tolerances: the work of a step
  ** and of every output interpolation grows with the order (the Nordsieck
  ** history of the states and of every sensitivity), while above 8 the steps
  ** hardly lengthen. Measured on the 6 s free-decay fit at rtol 1e-7
  ** (callgrind): order 12 568 M instructions, 10 576 M, 8 505 M, 7 496 M,
  ** 6 ~590 M, 4 ~1.2 G; the estimate moved by 1e-3 of its CRB. Tight
  ** tolerances (the noise-free checks) keep the full order. */
  if (rtol >= 1e-9 &&
      (st = cv_check(it, CVodeSetMaxOrd(it->cv, 8), "CVodeSetMaxOrd", 0.0, err)))
    goto fail;
  if ((st = cv_check(it, CVodeSetUserData(it->cv, it), "CVodeSetUserData", 0.0, err))) goto fail;
  if (ns > 0) {
    it->yS = N_VCloneVectorArray(ns, it->y);
    if (!it->yS) goto nomem;
    for (int j = 0; j < ns; j++) N_VConst(0.0, it->yS[j]);
    if ((st = cv_check(it, CVodeSensInit1(it->cv, ns, CV_SIMULTANEOUS, cv_sens1, it->yS),
                       "CVodeSensInit1", 0.0, err)) ||
        (st = cv_check(it, CVodeSensEEtolerances(it->cv), "CVodeSensEEtolerances", 0.0, err)) ||
        (st = cv_check(it, CVodeSetSensErrCon(it->cv, SUNTRUE), "CVodeSetSensErrCon", 0.0, err)))
      goto fail;
    it->sens_on = 1;
  }
  it->cv_ready = 1;
  return DS_OK;
nomem:
  st = ds_fail(err, DS_ENOMEM, "out of memory");
fail:
  cv_release(it);
  ds_error_prefix(err, "output error: CVODES could not be set up: ");
  return st;
}

/* DOP853's step limit for one run: a run of the rigs takes ~10² steps a
** second of record at rtol 1e-9; reaching this many means the parameters
** made the model stiff (or explosive), and CVODES takes over. */
#define OE_DOP853_MAX_STEPS 100000

static ds_status integ_init(oe_integrator *it, size_t nx, int ns, double rtol, double atol,
                            sid_oe_integrator method, oe_run *first, ds_error *err) {
  memset(it, 0, sizeof *it);
  it->run = first;
  it->nx = nx;
  it->rtol = rtol;
  it->atol = atol;
  it->ns = ns;
  it->method = method;
  it->dp_max_steps = OE_DOP853_MAX_STEPS;
  if (nx == 0) return DS_OK;
  if (method == SID_OE_CVODES) return cv_setup(it, err);
  size_t naug = nx * (size_t)(1 + ns);
  ds_status st = ds_dop853_new(nx, 0, &it->dp_state, err);
  if (st == DS_OK && ns > 0) st = ds_dop853_new(naug, 0, &it->dp_sens, err);
  if (st == DS_OK && !(it->atol_vec = malloc(naug * sizeof *it->atol_vec)))
    st = ds_fail(err, DS_ENOMEM, "out of memory");
  if (st) {
    integ_free(it);
    ds_error_prefix(err, "output error: ");
    return st;
  }
  return DS_OK;
}

/* ẑ = [f(x); A s_j + B[:, p_j]] for DOP853 (ctx: the integrator). The
** model's rhs > 0 (cannot evaluate here) is a recoverable failure, DOP853
** shortens the step; < 0 (left its domain) ends the run. */
static int dp_rhs(double t, const double *z, double *f, void *ctx) {
  oe_integrator *it = ctx;
  oe_run *r = it->run;
  const sid_oe_model *m = r->model;
  const size_t nx = m->nx, np = m->np;
  const int ns = it->ns_run;
  if (RHS_OUT_OF_TIME(it, r)) {
    ds_fail(&it->rhs_err, DS_ESOLVER, "the fit's time limit (max_seconds = %g s) was reached",
            r->p->opt.max_seconds);
    return -1;
  }
  inputs_at(r, t, r->ubuf);
  int st;
  if (ns == 0) st = m->ops->rhs(m, t, z, r->theta, r->ubuf, f);
  else if (m->ops->rhs_jac) st = m->ops->rhs_jac(m, t, z, r->theta, r->ubuf, f, r->A, r->B);
  else {
    st = m->ops->rhs(m, t, z, r->theta, r->ubuf, f);
    if (st == 0 && m->ops->jac(m, t, z, r->theta, r->ubuf, r->A, r->B)) st = 1;
  }
  if (st < 0) {
    ds_fail(&it->rhs_err, DS_ESOLVER,
            "the state left the %s model's domain (the parameters make the motion diverge)",
            m->ops->name);
    return -1;
  }
  if (st > 0 || ns == 0) return st > 0;
  const double *restrict A = r->A, *restrict B = r->B;
  const double *restrict s = z + nx;
  double *restrict fs = f + nx;
  if (nx == 2) {
    /* the rigs' pitch model (and any 2-state one): the loops written out,
    ** the same sums in the same order as the general case */
    const double a00 = A[0], a01 = A[1], a10 = A[2], a11 = A[3];
    for (int j = 0; j < ns; j++, s += 2, fs += 2) {
      const size_t pj = (size_t)r->loc_pidx[j];
      fs[0] = B[pj] + a00 * s[0] + a01 * s[1];
      fs[1] = B[np + pj] + a10 * s[0] + a11 * s[1];
    }
    return 0;
  }
  for (int j = 0; j < ns; j++, s += nx, fs += nx) {
    const int pj = r->loc_pidx[j];
    for (size_t i = 0; i < nx; i++) {
      double acc = B[i * np + (size_t)pj];
      const double *Ai = A + i * nx;
      for (size_t k = 0; k < nx; k++) acc += Ai[k] * s[k];
      fs[i] = acc;
    }
  }
  return 0;
}

/* The outputs (and their gradients) of sample k from the state z. */
static ds_status sample_outputs(oe_integrator *it, oe_run *r, size_t k, double tk,
                                const double *x, const double *S, size_t sstride, int ns,
                                ds_error *err) {
  const sid_oe_model *m = r->model;
  size_t nx = m->nx, ny = m->ny, np = m->np, nfree = it->nfree_run;
  double C[NYMAX * NXMAX], D[NYMAX * NPMAX], u[NYMAX];
  /* every sample: a simulation can take long when the parameters make the
  ** model stiff or explosive, and Ctrl-C must answer within a second */
  if (ds_interrupt_pending()) return ds_fail(err, DS_EINTERRUPTED, "interrupted");
  if ((k & 63) == 63 && r->p && r->p->in_solver && out_of_time(r->p))
    return ds_fail(err, DS_ESOLVER, "the fit's time limit (max_seconds = %g s) was reached",
                   r->p->opt.max_seconds);
  inputs_at(r, tk, u);
  double *yk = it->y_out + k * ny;
  m->ops->output(m, tk, x, r->theta, u, yk, ns ? C : NULL, ns ? D : NULL);
  if (ns > 0) {
    /* sensitivity j of state i is S[j * sstride + i] */
    for (size_t o = 0; o < ny; o++) {
      double *row = it->J_out + (k * ny + o) * nfree;
      for (int j = 0; j < ns; j++) {
        const double *sj = S + (size_t)j * sstride;
        double acc = D[o * np + r->loc_pidx[j]];
        for (size_t i = 0; i < nx; i++) acc += C[o * nx + i] * sj[i];
        row[r->loc_gidx[j]] = acc;
      }
    }
  }
  return DS_OK;
}

static ds_status dp_sample(size_t k, double t, const double *z, void *ctx, ds_error *err) {
  oe_integrator *it = ctx;
  size_t nx = it->run->model->nx;
  return sample_outputs(it, it->run, k, t, z, z + nx, nx, it->ns_run, err);
}

/* The sensitivity scales p̄_j = max(|θ_j|, the parameter's scale): CVODES's
** estimated sensitivity tolerances are atol / p̄_j. */
static void sens_scales(oe_integrator *it, const oe_run *r, int ns) {
  for (int j = 0; j < ns; j++) {
    double th = fabs(r->theta[r->loc_pidx[j]]);
    double sc = r->p ? r->p->fr[r->loc_gidx[j]].scale : 1.0;
    it->pbar[j] = th > sc ? th : sc;
  }
}

/* One run by DOP853. *step_limit says whether it ended at the step limit. */
static ds_status integ_run_dop853(oe_integrator *it, oe_run *r, int ns, const double *x0,
                                  const double *X0, int *step_limit, ds_error *err) {
  const sid_oe_model *m = r->model;
  size_t nx = m->nx, np = m->np;
  double z0[NXMAX * (NMAX + 1)];
  memcpy(z0, x0, nx * sizeof *x0);
  ds_ode_options o;
  ds_ode_options_default(&o);
  o.method = DS_ODE_DOP853;
  o.rtol = it->rtol;
  o.atol = it->atol;
  o.max_steps = it->dp_max_steps;
  for (size_t i = 0; i < nx; i++) it->atol_vec[i] = it->atol;
  if (ns > 0) {
    sens_scales(it, r, ns);
    for (int j = 0; j < ns; j++)
      for (size_t i = 0; i < nx; i++) {
        z0[nx * (size_t)(j + 1) + i] = X0[i * np + r->loc_pidx[j]];
        it->atol_vec[nx * (size_t)(j + 1) + i] = it->atol / it->pbar[j];
      }
  }
  o.atol_vec = it->atol_vec;
  it->ns_run = ns;
  it->rhs_err.status = DS_OK;
  it->rhs_err.message[0] = '\0';
  ds_ode_result res;
  ds_status st = ds_dop853_integrate_samples(ns > 0 ? it->dp_sens : it->dp_state, &o, dp_rhs, it,
                                             r->t, r->n, z0, dp_sample, it, &it->rhs_err, &res,
                                             err);
  *step_limit = st == DS_ESOLVER && res.steps + res.error_test_failures >= o.max_steps;
  return st;
}

/* One run by CVODES (made on first use). */
static ds_status integ_run_cvodes(oe_integrator *it, oe_run *r, int ns, const double *x0,
                                  const double *X0, ds_error *err) {
  const sid_oe_model *m = r->model;
  size_t nx = m->nx, np = m->np;
  double S[NXMAX * NMAX];   /* current sensitivities: s_j at S[j * nx] */
  ds_status st;
  if (!it->cv_ready && (st = cv_setup(it, err))) return st;
  for (int j = 0; j < ns; j++)
    for (size_t i = 0; i < nx; i++) S[(size_t)j * nx + i] = X0[i * np + r->loc_pidx[j]];
  double *yv = N_VGetArrayPointer(it->y);
  memcpy(yv, x0, nx * sizeof *x0);
  it->message[0] = '\0';
  if ((st = cv_check(it, CVodeReInit(it->cv, r->t[0], it->y), "CVodeReInit", r->t[0], err)))
    return st;
  it->run = r;
  if (ns > 0) {
    sens_scales(it, r, ns);
    for (int j = 0; j < ns; j++) memcpy(N_VGetArrayPointer(it->yS[j]), S + (size_t)j * nx,
                                        nx * sizeof *S);
    /* pbar scales the sensitivity tolerances to each parameter's size */
    if ((st = cv_check(it, CVodeSensReInit(it->cv, CV_SIMULTANEOUS, it->yS), "CVodeSensReInit",
                       r->t[0], err)) ||
        (st = cv_check(it, CVodeSetSensParams(it->cv, NULL, it->pbar, NULL),
                       "CVodeSetSensParams", r->t[0], err)))
      return st;
    it->sens_on = 1;
  } else if (it->sens_on) {
    if ((st = cv_check(it, CVodeSensToggleOff(it->cv), "CVodeSensToggleOff", r->t[0], err)))
      return st;
    it->sens_on = 0;
  }
  if ((st = cv_check(it, CVodeSetStopTime(it->cv, r->t[r->n - 1]), "CVodeSetStopTime", r->t[0],
                     err)))
    return st;
  double x[NXMAX];
  memcpy(x, x0, nx * sizeof *x0);
  for (size_t k = 0; k < r->n; k++) {
    double tk = r->t[k];
    if (k > 0) {
      realtype tret;
      int flag = CVode(it->cv, tk, it->y, &tret, CV_NORMAL);
      if (flag < 0) {
        st = cv_check(it, flag, "CVode", tk, err);
        ds_error_prefix(err, "the simulation failed (the parameters may have driven the model "
                        "out of its domain): ");
        return st;
      }
      memcpy(x, N_VGetArrayPointer(it->y), nx * sizeof *x);
      if (ns > 0) {
        if ((st = cv_check(it, CVodeGetSens(it->cv, &tret, it->yS), "CVodeGetSens", tk, err)))
          return st;
        for (int j = 0; j < ns; j++)
          memcpy(S + (size_t)j * nx, N_VGetArrayPointer(it->yS[j]), nx * sizeof *S);
      }
    }
    if ((st = sample_outputs(it, r, k, tk, x, S, nx, ns, err))) return st;
  }
  return DS_OK;
}

/* Simulates run r. y_out: n × ny outputs. With sens, J_out receives the
** output gradients n × ny × nfree (columns of the free parameters that do
** not belong to this run are left untouched: zero from the caller). */
static ds_status integ_run(oe_integrator *it, oe_run *r, int sens, size_t nfree, double *y_out,
                           double *J_out, ds_error *err) {
  const sid_oe_model *m = r->model;
  double x0[NXMAX], X0[NXMAX * NPMAX];
  int ns = sens ? r->ns : 0;
  m->ops->initial(m, r->theta, x0, sens ? X0 : NULL);
  r->jac_valid = 0;
  r->uhint = 0;
  it->run = r;
  it->y_out = y_out;
  it->J_out = J_out;
  it->nfree_run = nfree;
  if (m->nx == 0) {
    /* no states: outputs from the parameters and inputs alone */
    for (size_t k = 0; k < r->n; k++) {
      ds_status st = sample_outputs(it, r, k, r->t[k], x0, X0, 0, 0, err);
      if (st) return st;
    }
    return DS_OK;
  }
  if (it->method == SID_OE_CVODES) return integ_run_cvodes(it, r, ns, x0, X0, err);
  int step_limit = 0;
  ds_status st = integ_run_dop853(it, r, ns, x0, X0, &step_limit, err);
  if (st && !step_limit) {
    ds_error_prefix(err, "the simulation failed (the parameters may have driven the model out of "
                    "its domain): DOP853 ");
    return st;
  }
  if (st == DS_OK) return DS_OK;
  /* the step limit: the parameters made the model stiff; CVODES's Newton
  ** iteration on the analytic Jacobian is the tool for that */
  it->fallbacks++;
  r->uhint = 0;
  return integ_run_cvodes(it, r, ns, x0, X0, err);
}

/* ---------------------------------------------------------- the problem */

void sid_oe_problem_free(sid_oe_problem *p) {
  if (!p) return;
  integ_free(&p->integ);
  if (p->nl) nlopt_destroy(p->nl);
  free(p->runs);
  free(p->y);
  free(p->v);
  free(p->J);
  free(p->ysave);
  free(p->history);
  free(p);
}

size_t sid_oe_problem_nfree(const sid_oe_problem *p) { return p->nfree; }
const char *sid_oe_problem_name(const sid_oe_problem *p, size_t i) {
  return i < p->nfree ? p->fr[i].name : NULL;
}
size_t sid_oe_problem_noutputs(const sid_oe_problem *p) { return p->ntot * p->ny; }

void sid_oe_problem_start(const sid_oe_problem *p, double *theta) {
  for (size_t i = 0; i < p->nfree; i++) theta[i] = p->fr[i].start;
}

/* The user's setting that applies to free parameter f: its own joint name
** first ("alpha0_run2"), then the plain name ("alpha0"). */
static const sid_oe_setting *setting_for(const sid_oe_options *o, const char *joint,
                                         const char *base) {
  for (size_t i = 0; i < o->nsettings; i++)
    if (strcmp(o->setting[i].name, joint) == 0) return &o->setting[i];
  for (size_t i = 0; i < o->nsettings; i++)
    if (strcmp(o->setting[i].name, base) == 0) return &o->setting[i];
  return NULL;
}

static void list_params(const sid_oe_model *m, char *buf, size_t size) {
  size_t len = 0;
  buf[0] = '\0';
  for (size_t i = 0; i < m->np && len + 2 < size; i++)
    len += (size_t)snprintf(buf + len, size - len, "%s%s", i ? ", " : "", m->param[i].name);
}

/* The name of run r's copy of per-run parameter pidx: "alpha0_tare" for a
** labelled run, "alpha0_run2" when several runs are unlabelled, plain
** "alpha0" for the one unlabelled run. */
static void joint_name(const sid_oe_problem *p, int pidx, int run, char *buf, size_t size) {
  const sid_oe_model *m = p->runs[run < 0 ? 0 : run].model;
  const char *base = m->param[pidx].name;
  if (run < 0 || !m->param[pidx].per_run) {
    snprintf(buf, size, "%s", base);
    return;
  }
  if (m->label[0]) {
    snprintf(buf, size, "%s_%s", base, m->label);
    return;
  }
  /* unlabelled runs are numbered among themselves: data sets 1, 2, ... even
  ** when each brings a labelled tare run along */
  size_t unlabelled = 0, ordinal = 0;
  for (size_t r = 0; r < p->nruns; r++)
    if (p->runs[r].model->label[0] == '\0') {
      unlabelled++;
      if ((int)r < run) ordinal++;
    }
  if (unlabelled > 1) snprintf(buf, size, "%s_run%zu", base, ordinal + 1);
  else snprintf(buf, size, "%s", base);
}

/* A user's name → the model's parameter name in base and the run it names
** (-1: a plain name, meaning the shared parameter or every run's copy). */
static int split_run_name(const sid_oe_problem *p, const char *name, char *base, size_t size) {
  const sid_oe_model *m = p->runs[0].model;
  char j[SID_NAME_MAX + 24];
  snprintf(base, size, "%s", name);
  if (sid_oe_model_param_index(m, name) >= 0) return -1;
  for (size_t i = 0; i < m->np; i++) {
    if (!m->param[i].per_run) continue;
    for (size_t r = 0; r < p->nruns; r++) {
      joint_name(p, (int)i, (int)r, j, sizeof j);
      if (strcmp(j, name) == 0) {
        snprintf(base, size, "%s", m->param[i].name);
        return (int)r;
      }
    }
  }
  return -1;
}

static ds_status add_free(sid_oe_problem *p, int pidx, int run, ds_error *err) {
  for (size_t i = 0; i < p->nfree; i++)
    if (p->fr[i].pidx == pidx && p->fr[i].run == run) return DS_OK;   /* named twice */
  if (p->nfree == NMAX)
    return ds_fail(err, DS_EINVAL, "output error: at most %d free parameters", NMAX);
  const sid_oe_model *m = p->runs[run < 0 ? 0 : run].model;
  oe_free *f = &p->fr[p->nfree++];
  memset(f, 0, sizeof *f);
  f->pidx = pidx;
  f->run = run;
  (void)m;
  joint_name(p, pidx, run, f->name, sizeof f->name);
  return DS_OK;
}

static ds_status build_free_list(sid_oe_problem *p, ds_error *err) {
  const sid_oe_options *o = &p->opt;
  const sid_oe_model *m = p->runs[0].model;
  char base[SID_NAME_MAX], known[512];
  if (o->nestimate == 0) {
    for (size_t i = 0; i < m->np; i++) {
      if (!m->param[i].default_free) continue;
      if (m->param[i].per_run) {
        for (size_t r = 0; r < p->nruns; r++)
          if (add_free(p, (int)i, (int)r, err)) return err->status;
      } else if (add_free(p, (int)i, -1, err))
        return err->status;
    }
  }
  for (size_t e = 0; e < o->nestimate; e++) {
    int run = split_run_name(p, o->estimate[e], base, sizeof base);
    int idx = sid_oe_model_param_index(m, base);
    if (idx < 0 || (run >= 0 && (!m->param[idx].per_run || (size_t)run >= p->nruns))) {
      list_params(m, known, sizeof known);
      return ds_fail(err, DS_ENOTFOUND,
                     "output error: the %s model has no parameter '%s' (parameters: %s%s)",
                     m->ops->name, o->estimate[e], known,
                     p->nruns > 1 ? "; per-run copies are named like alpha0_run2" : "");
    }
    if (m->param[idx].per_run && run < 0) {
      for (size_t r = 0; r < p->nruns; r++)
        if (add_free(p, idx, (int)r, err)) return err->status;
    } else if (add_free(p, idx, m->param[idx].per_run ? run : -1, err))
      return err->status;
  }
  if (p->nfree == 0) return ds_fail(err, DS_EINVAL, "output error: no parameter to estimate");
  /* every setting must name a parameter; fixed ones must not be free */
  for (size_t s = 0; s < o->nsettings; s++) {
    const sid_oe_setting *st = &o->setting[s];
    int run = split_run_name(p, st->name, base, sizeof base);
    int idx = sid_oe_model_param_index(m, base);
    if (idx < 0 || (run >= 0 && (size_t)run >= p->nruns)) {
      list_params(m, known, sizeof known);
      return ds_fail(err, DS_ENOTFOUND,
                     "output error: the %s model has no parameter '%s' (parameters: %s)",
                     m->ops->name, st->name, known);
    }
    if (isfinite(st->fix)) {
      for (size_t i = 0; i < p->nfree; i++)
        if (p->fr[i].pidx == idx && (run < 0 || p->fr[i].run == run))
          return ds_fail(err, DS_EINVAL,
                         "output error: '%s' is both estimated and fixed; remove it from one "
                         "of 'estimate' and 'fix'", st->name);
    }
  }
  return DS_OK;
}

/* Per-run full parameter vectors: model defaults, then the fixed values. */
static void apply_fixed(sid_oe_problem *p) {
  char joint[SID_NAME_MAX + 24];
  for (size_t r = 0; r < p->nruns; r++) {
    oe_run *run = &p->runs[r];
    const sid_oe_model *m = run->model;
    for (size_t i = 0; i < m->np; i++) {
      run->theta_default[i] = m->theta[i];
      joint_name(p, (int)i, (int)r, joint, sizeof joint);
      const sid_oe_setting *s = setting_for(&p->opt, joint, m->param[i].name);
      if (s && isfinite(s->fix)) run->theta_default[i] = s->fix;
      else if (s && isfinite(s->start) && !m->param[i].per_run) run->theta_default[i] = s->start;
    }
    memcpy(run->theta, run->theta_default, m->np * sizeof(double));
  }
}

static void set_theta(sid_oe_problem *p, const double *x) {
  for (size_t r = 0; r < p->nruns; r++) {
    oe_run *run = &p->runs[r];
    memcpy(run->theta, run->theta_default, run->model->np * sizeof(double));
  }
  for (size_t i = 0; i < p->nfree; i++) {
    const oe_free *f = &p->fr[i];
    if (f->run < 0)
      for (size_t r = 0; r < p->nruns; r++) p->runs[r].theta[f->pidx] = x[i];
    else
      p->runs[f->run].theta[f->pidx] = x[i];
  }
}

static ds_status build_prior(sid_oe_problem *p, ds_error *err) {
  const sid_oe_options *o = &p->opt;
  size_t n = p->nfree;
  int map[NMAX];
  size_t nprior = 0;
  memset(p->prior_info, 0, sizeof p->prior_info);
  for (size_t s = 0; s < o->nsettings; s++) {
    const sid_oe_setting *st = &o->setting[s];
    if (!isfinite(st->prior_mean)) continue;
    int hit = -1, count = 0;
    char base[SID_NAME_MAX];
    int run = split_run_name(p, st->name, base, sizeof base);
    for (size_t i = 0; i < n; i++) {
      const oe_free *f = &p->fr[i];
      if (strcmp(f->name, st->name) == 0 ||
          (run < 0 && strcmp(p->runs[0].model->param[f->pidx].name, base) == 0)) {
        if (hit < 0) hit = (int)i;
        count++;
      }
    }
    if (hit < 0)
      return ds_fail(err, DS_EINVAL, "output error: a prior on '%s', which is not estimated",
                     st->name);
    if (o->prior_cov && count > 1)
      return ds_fail(err, DS_EINVAL,
                     "output error: a prior covariance on '%s' is ambiguous in a joint fit "
                     "(name the run: %s_run1)", st->name, st->name);
    for (size_t i = 0; i < n; i++) {
      const oe_free *f = &p->fr[i];
      if (strcmp(f->name, st->name) == 0 ||
          (run < 0 && strcmp(p->runs[0].model->param[f->pidx].name, base) == 0)) {
        p->prior_on[i] = 1;
        p->prior_mean[i] = st->prior_mean;
        if (!o->prior_cov) {
          if (!(st->prior_sigma > 0))
            return ds_fail(err, DS_EINVAL,
                           "output error: the prior on '%s' needs a positive standard deviation",
                           st->name);
          p->prior_info[i * n + i] = 1.0 / (st->prior_sigma * st->prior_sigma);
        }
      }
    }
    if (nprior < NMAX) map[nprior] = hit;
    nprior++;
  }
  p->has_prior = nprior > 0;
  if (o->prior_cov && nprior > 0) {
    if (o->nprior_cov != nprior)
      return ds_fail(err, DS_EINVAL,
                     "output error: the prior covariance is %zu × %zu but %zu parameters have a "
                     "prior mean", o->nprior_cov, o->nprior_cov, nprior);
    double Pinv[NMAX * NMAX];
    memcpy(Pinv, o->prior_cov, nprior * nprior * sizeof(double));
    lapack_int info = LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', (lapack_int)nprior, Pinv, (lapack_int)nprior);
    if (info == 0) info = LAPACKE_dpotri(LAPACK_ROW_MAJOR, 'L', (lapack_int)nprior, Pinv, (lapack_int)nprior);
    if (info != 0)
      return ds_fail(err, DS_EINVAL, "output error: the prior covariance is not positive definite");
    for (size_t a = 0; a < nprior; a++)
      for (size_t b = 0; b <= a; b++) {
        double v = Pinv[a * nprior + b];
        p->prior_info[map[a] * n + map[b]] = v;
        p->prior_info[map[b] * n + map[a]] = v;
      }
  }
  return DS_OK;
}

sid_oe_problem *sid_oe_problem_new(sid_oe_model *const *models, const ds_dataset *const *data,
                                   size_t nruns, const sid_oe_options *opt, ds_error *err) {
  if (nruns == 0) {
    ds_fail(err, DS_EINVAL, "output error: no run to fit");
    return NULL;
  }
  sid_oe_problem *p = calloc(1, sizeof *p);
  if (!p) goto nomem;
  p->opt = *opt;
  p->nruns = nruns;
  p->runs = calloc(nruns, sizeof *p->runs);
  if (!p->runs) goto nomem;
  const sid_oe_model *m0 = models[0];
  p->nx = m0->nx, p->ny = m0->ny, p->nu = m0->nu, p->np = m0->np;
  if (p->nx > NXMAX || p->ny > NYMAX || p->nu > NYMAX || p->np > NPMAX || p->ny == 0) {
    ds_fail(err, DS_EINVAL, "output error: model dimensions out of range");
    goto fail;
  }
  size_t r = 0;
  for (r = 0; r < nruns; r++) {
    oe_run *run = &p->runs[r];
    const sid_oe_model *m = models[r];
    if (m->ops != m0->ops || m->nx != m0->nx || m->ny != m0->ny || m->np != m0->np) {
      ds_fail(err, DS_EINVAL, "output error: run %zu has a different kind of model", r + 1);
      goto fail;
    }
    run->p = p;
    run->model = m;
    run->ds = data[r];
    run->n = data[r]->nsamples;
    if (!(run->t = ds_dataset_values(data[r], "t", err))) goto prefix;
    if (run->n < 2) {
      ds_fail(err, DS_EINVAL, "output error: run %zu has %zu samples", r + 1, run->n);
      goto fail;
    }
    for (size_t k = 1; k < run->n; k++)
      if (!(run->t[k] > run->t[k - 1])) {
        ds_fail(err, DS_EINVAL, "output error: run %zu: the times must increase (sample %zu)",
                r + 1, k + 1);
        goto fail;
      }
    for (size_t o = 0; o < p->ny; o++)
      if (!(run->z[o] = ds_dataset_values(data[r], m->output[o], err))) goto prefix;
    for (size_t j = 0; j < m->nu; j++)
      if (!(run->u[j] = ds_dataset_values(data[r], m->input[j], err))) goto prefix;
    run->ut = run->t;
    run->nut = run->n;
    run->offset = p->ntot;
    p->ntot += run->n;
  }
  apply_fixed(p);
  if (build_free_list(p, err)) goto fail;
  /* starts, bounds and the global-search box */
  for (size_t i = 0; i < p->nfree; i++) {
    oe_free *f = &p->fr[i];
    const oe_run *run = &p->runs[f->run < 0 ? 0 : f->run];
    const sid_oe_param_info *pi = &run->model->param[f->pidx];
    const sid_oe_setting *s = setting_for(opt, f->name, pi->name);
    f->start = run->model->theta[f->pidx];
    f->lo = -INFINITY;
    f->hi = INFINITY;
    if (s && isfinite(s->start)) f->start = s->start;
    if (s) f->lo = s->lo, f->hi = s->hi;
    f->scale = pi->scale;
    if (pi->per_run)
      f->search_lo = run->model->theta[f->pidx] + pi->search_lo,
      f->search_hi = run->model->theta[f->pidx] + pi->search_hi;
    else
      f->search_lo = pi->search_lo, f->search_hi = pi->search_hi;
    if (isfinite(f->lo)) f->search_lo = f->lo;
    if (isfinite(f->hi)) f->search_hi = f->hi;
    if (!(f->lo <= f->hi)) {
      ds_fail(err, DS_EINVAL, "output error: the bounds of '%s' are empty [%g, %g]", f->name,
              f->lo, f->hi);
      goto fail;
    }
    if (f->start < f->lo || f->start > f->hi) {
      ds_fail(err, DS_EINVAL, "output error: the start %s = %g is outside its bounds [%g, %g]",
              f->name, f->start, f->lo, f->hi);
      goto fail;
    }
  }
  if (build_prior(p, err)) goto fail;
  /* local sensitivity lists: the global free parameters, then the run's own */
  int ns = -1;
  for (size_t ri = 0; ri < nruns; ri++) {
    oe_run *run = &p->runs[ri];
    run->ns = 0;
    for (size_t i = 0; i < p->nfree; i++)
      if (p->fr[i].run < 0 || p->fr[i].run == (int)ri) {
        run->loc_pidx[run->ns] = p->fr[i].pidx;
        run->loc_gidx[run->ns] = (int)i;
        run->ns++;
      }
    if (ns < 0 || run->ns > ns) ns = run->ns;
  }
  for (size_t ri = 0; ri < nruns; ri++)
    if (p->runs[ri].ns != ns) {
      ds_fail(err, DS_EINVAL,
              "output error: every run must have the same per-run free parameters (run %zu "
              "differs)", ri + 1);
      goto fail;
    }
  size_t nyt = p->ntot * p->ny;
  p->y = malloc(nyt * sizeof *p->y);
  p->v = malloc(nyt * sizeof *p->v);
  p->ysave = malloc(nyt * sizeof *p->ysave);
  p->J = calloc(nyt * p->nfree, sizeof *p->J);
  p->hist_cap = (size_t)(opt->max_iterations + 2) * (size_t)(opt->max_relaxations + 1) + 8;
  p->history = malloc(p->hist_cap * sizeof *p->history);
  if (!p->y || !p->v || !p->J || !p->ysave || !p->history) goto nomem;
  /* output scales: the atol of the states and the floor of R */
  for (size_t o = 0; o < p->ny; o++) {
    double s2 = 0;
    size_t cnt = 0;
    for (size_t ri = 0; ri < nruns; ri++)
      for (size_t k = 0; k < p->runs[ri].n; k++) {
        double z = p->runs[ri].z[o][k];
        if (isfinite(z)) s2 += z * z, cnt++;
      }
    p->zscale[o] = cnt ? sqrt(s2 / cnt) : 1.0;
    if (!(p->zscale[o] > 0)) p->zscale[o] = 1.0;
  }
  for (size_t ri = 0; ri < nruns; ri++) {
    oe_run *run = &p->runs[ri];
    run->nvalid = 0;
    for (size_t k = 0; k < run->n; k++) {
      int ok = 1;
      for (size_t o = 0; o < p->ny; o++) ok &= isfinite(run->z[o][k]) != 0;
      run->nvalid += (size_t)ok;
    }
  }
  if (integ_init(&p->integ, p->nx, opt->gradient == SID_OE_SENSITIVITIES ? ns : 0, opt->rtol,
                 opt->atol, opt->integrator, &p->runs[0], err))
    goto fail;
  for (size_t o = 0; o < p->ny; o++) p->R[o * p->ny + o] = p->W[o * p->ny + o] = 1.0;
  return p;
nomem:
  ds_fail(err, DS_ENOMEM, "output error: out of memory");
  goto fail;
prefix:
  if (nruns > 1) ds_error_prefix(err, "output error: run %zu: ", r + 1);
  else ds_error_prefix(err, "output error: ");
fail:
  sid_oe_problem_free(p);
  return NULL;
}

/* ------------------------------------------------------------ evaluation */

static ds_status simulate_all(sid_oe_problem *p, const double *x, int sens, double *y, double *J,
                              ds_error *err) {
  set_theta(p, x);
  for (size_t r = 0; r < p->nruns; r++) {
    oe_run *run = &p->runs[r];
    ds_status st = integ_run(&p->integ, run, sens, p->nfree, y + run->offset * p->ny,
                             sens ? J + run->offset * p->ny * p->nfree : NULL, err);
    p->simulations++;
    if (st) {
      if (st != DS_EINTERRUPTED && p->nruns > 1) ds_error_prefix(err, "run %zu: ", r + 1);
      return st;
    }
  }
  return DS_OK;
}

/* Output gradients by central differences (benchmark comparison only). */
static ds_status fd_jacobian(sid_oe_problem *p, const double *x, ds_error *err) {
  size_t n = p->nfree, nyt = p->ntot * p->ny;
  double xp[NMAX];
  memcpy(xp, x, n * sizeof *x);
  for (size_t i = 0; i < n; i++) {
    /* the integration error (~rtol, and not smooth in θ: the step sequence
    ** changes) divided by h against the truncation error ~h²: h ~ rtol^⅓ */
    double h = cbrt(p->opt.rtol) * (fabs(x[i]) > p->fr[i].scale ? fabs(x[i]) : p->fr[i].scale);
    xp[i] = x[i] + h;
    ds_status st = simulate_all(p, xp, 0, p->ysave, NULL, err);
    if (st) return st;
    for (size_t k = 0; k < nyt; k++) p->J[k * n + i] = p->ysave[k];
    xp[i] = x[i] - h;
    st = simulate_all(p, xp, 0, p->ysave, NULL, err);
    if (st) return st;
    for (size_t k = 0; k < nyt; k++) p->J[k * n + i] = (p->J[k * n + i] - p->ysave[k]) / (2 * h);
    xp[i] = x[i];
  }
  set_theta(p, x);
  return DS_OK;
}

/* H[i][j] += w Σ_b Jc[i][b] Jc[j][b] for j ≤ i: one block of evaluate's
** one-output Hessian. */
static void hessian_block(double Jc[][32], size_t n, double w, double *H) {
  for (size_t i = 0; i < n; i++) {
    const double *ji = Jc[i];
    for (size_t j = 0; j <= i; j++) {
      const double *jj = Jc[j];
      /* four partial sums: independent chains the compiler can pair */
      double a0 = 0, a1 = 0, a2 = 0, a3 = 0;
      for (size_t b = 0; b < 32; b += 4) {
        a0 += ji[b] * jj[b];
        a1 += ji[b + 1] * jj[b + 1];
        a2 += ji[b + 2] * jj[b + 2];
        a3 += ji[b + 3] * jj[b + 3];
      }
      H[i * n + j] += w * ((a0 + a1) + (a2 + a3));
    }
  }
}

/* Cost, and with `full` its gradient and Gauss–Newton Hessian, at x. The
** result is cached: Ipopt asks for f, ∇f and the Hessian at the same point. */
static ds_status evaluate(sid_oe_problem *p, const double *x, int full, ds_error *err) {
  size_t n = p->nfree, ny = p->ny;
  if (p->cache_state >= (full ? 2 : 1) && memcmp(p->xc, x, n * sizeof *x) == 0) return DS_OK;
  p->cache_state = 0;
  /* the simulation is kept apart from the weights: a new R (relaxation)
  ** re-weighs the same outputs and gradients without simulating again */
  if (!(p->sim_state >= (full ? 2 : 1) && memcmp(p->xs, x, n * sizeof *x) == 0)) {
    p->sim_state = 0;
    int sens = full && p->opt.gradient == SID_OE_SENSITIVITIES;
    ds_status st = simulate_all(p, x, sens, p->y, p->J, err);
    if (st) return st;
    if (full && !sens && (st = fd_jacobian(p, x, err))) return st;
    memcpy(p->xs, x, n * sizeof *x);
    p->sim_state = full ? 2 : 1;
  }
  double cost = 0;
  double g[NMAX] = { 0 }, H[NMAX * NMAX] = { 0 };
  const double *W = p->W;
  /* One output: the Hessian Σ w J_kᵀ J_k as dot products over blocks of
  ** HBLOCK samples (the block's gradients transposed into Jc), inner loops
  ** of a fixed length the compiler vectorises, instead of a rank-one update
  ** of the whole triangle per sample — a tenth of evaluate's work. */
  enum { HBLOCK = 32 };
  double Jc[NMAX][HBLOCK];
  size_t nb = 0;
  const int blocked = full && ny == 1;
  if (blocked) memset(Jc, 0, sizeof Jc);
  for (size_t r = 0; r < p->nruns; r++) {
    const oe_run *run = &p->runs[r];
    for (size_t k = 0; k < run->n; k++) {
      size_t row = (run->offset + k) * ny;
      int ok = 1;
      for (size_t o = 0; o < ny; o++) ok &= isfinite(run->z[o][k]) != 0;
      double *v = p->v + row;
      double *Jk = p->J + row * n;
      if (!ok) {
        /* a missing sample carries no information: zero residual and gradient */
        for (size_t o = 0; o < ny; o++) v[o] = 0;
        if (full) memset(Jk, 0, ny * n * sizeof *Jk);
        continue;
      }
      double Wv[NYMAX];
      for (size_t o = 0; o < ny; o++) v[o] = run->z[o][k] - p->y[row + o];
      for (size_t a = 0; a < ny; a++) {
        double acc = 0;
        for (size_t b = 0; b < ny; b++) acc += W[a * ny + b] * v[b];
        Wv[a] = acc;
        cost += 0.5 * v[a] * acc;
      }
      if (!full) continue;
      if (blocked) {
        for (size_t i = 0; i < n; i++) g[i] -= Jk[i] * Wv[0];
        for (size_t i = 0; i < n; i++) Jc[i][nb] = Jk[i];
        if (++nb == HBLOCK) {
          hessian_block(Jc, n, W[0], H);
          nb = 0;
        }
        continue;
      }
      for (size_t a = 0; a < ny; a++) {
        const double *ja = Jk + a * n;
        for (size_t i = 0; i < n; i++) g[i] -= ja[i] * Wv[a];
        for (size_t b = 0; b < ny; b++) {
          double w = W[a * ny + b];
          if (w == 0) continue;
          const double *jb = Jk + b * n;
          for (size_t i = 0; i < n; i++) {
            double wi = w * ja[i];
            for (size_t j = 0; j <= i; j++) H[i * n + j] += wi * jb[j];
          }
        }
      }
    }
  }
  if (blocked && nb > 0) {
    /* the last, partial block: the unused columns are zero */
    for (size_t i = 0; i < n; i++)
      for (size_t b = nb; b < HBLOCK; b++) Jc[i][b] = 0;
    hessian_block(Jc, n, W[0], H);
  }
  p->data_cost = cost;
  if (p->has_prior) {
    double d[NMAX];
    for (size_t i = 0; i < n; i++) d[i] = p->prior_on[i] ? x[i] - p->prior_mean[i] : 0;
    for (size_t i = 0; i < n; i++) {
      double acc = 0;
      for (size_t j = 0; j < n; j++) acc += p->prior_info[i * n + j] * d[j];
      cost += 0.5 * d[i] * acc;
      g[i] += acc;
      for (size_t j = 0; j <= i; j++) H[i * n + j] += p->prior_info[i * n + j];
    }
  }
  if (!isfinite(cost)) return ds_fail(err, DS_ESOLVER, "the cost is not a number");
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < i; j++) H[j * n + i] = H[i * n + j];
  p->cost = cost;
  if (full) {
    memcpy(p->grad, g, n * sizeof *g);
    memcpy(p->H, H, n * n * sizeof *H);
  }
  memcpy(p->xc, x, n * sizeof *x);
  p->cache_state = full ? 2 : 1;
  memcpy(p->last, x, n * sizeof *x);
  p->have_last = 1;
  if (p->in_solver && cost < p->best_cost) {
    p->best_cost = cost;
    memcpy(p->best_x, x, n * sizeof *x);
  }
  return DS_OK;
}

ds_status sid_oe_problem_outputs(sid_oe_problem *p, const double *theta, double *y, double *dy,
                                 ds_error *err) {
  size_t nyt = p->ntot * p->ny;
  int sens = dy && p->opt.gradient == SID_OE_SENSITIVITIES;
  if (dy) memset(p->J, 0, nyt * p->nfree * sizeof *p->J);
  p->cache_state = 0;
  p->sim_state = 0;
  ds_status st = simulate_all(p, theta, sens, p->y, p->J, err);
  if (st) return st;
  if (dy && !sens && (st = fd_jacobian(p, theta, err))) return st;
  memcpy(y, p->y, nyt * sizeof *y);
  if (dy) memcpy(dy, p->J, nyt * p->nfree * sizeof *dy);
  return DS_OK;
}

/* R = residual covariance (diagonal or full), floored so that a noise-free
** fit does not divide by zero; W = R⁻¹. */
static ds_status update_noise(sid_oe_problem *p, ds_error *err) {
  size_t ny = p->ny;
  double R[NYMAX * NYMAX] = { 0 };
  size_t cnt = 0;
  for (size_t r = 0; r < p->nruns; r++) {
    const oe_run *run = &p->runs[r];
    for (size_t k = 0; k < run->n; k++) {
      const double *v = p->v + (run->offset + k) * ny;
      int ok = 1;
      for (size_t o = 0; o < ny; o++) ok &= isfinite(run->z[o][k]) != 0;
      if (!ok) continue;
      cnt++;
      for (size_t a = 0; a < ny; a++)
        for (size_t b = 0; b < ny; b++) R[a * ny + b] += v[a] * v[b];
    }
  }
  for (size_t a = 0; a < ny * ny; a++) R[a] = cnt ? R[a] / cnt : 1.0;
  for (size_t a = 0; a < ny; a++) {
    double floor = 1e-24 * p->zscale[a] * p->zscale[a];
    if (!(R[a * ny + a] > floor)) R[a * ny + a] = floor;
    for (size_t b = 0; b < ny; b++)
      if (b != a && p->opt.noise_cov == SID_OE_NOISE_DIAGONAL) R[a * ny + b] = 0;
  }
  memcpy(p->R, R, sizeof R);
  double Wm[NYMAX * NYMAX];
  memcpy(Wm, R, ny * ny * sizeof *Wm);
  lapack_int info = LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', (lapack_int)ny, Wm, (lapack_int)ny);
  if (info == 0) info = LAPACKE_dpotri(LAPACK_ROW_MAJOR, 'L', (lapack_int)ny, Wm, (lapack_int)ny);
  if (info < 0)   /* LAPACK could not run (a missing library, a bad argument): not a property of the data */
    return ds_fail(err, DS_ESOLVER, "output error: LAPACK dpotrf/dpotri failed (info %d) inverting the noise covariance",
                   (int)info);
  if (info != 0) {
    /* residuals of two outputs exactly collinear: fall back to the diagonal */
    memset(Wm, 0, sizeof Wm);
    for (size_t a = 0; a < ny; a++) Wm[a * ny + a] = 1.0 / R[a * ny + a];
  } else {
    for (size_t a = 0; a < ny; a++)
      for (size_t b = 0; b < a; b++) Wm[b * ny + a] = Wm[a * ny + b];
  }
  memcpy(p->W, Wm, ny * ny * sizeof *Wm);
  p->cache_state = 0;
  return DS_OK;
}

/* Adds Σ (Δ⁴z)² and its count over the samples phase, phase + s, ... to *ss, *cnt. */
static void fourth_differences(const double *z, size_t n, size_t s, size_t phase, double *ss, size_t *cnt) {
  for (size_t k = phase + 4 * s; k < n; k += s) {
    double d = z[k] - 4 * z[k - s] + 6 * z[k - 2 * s] - 4 * z[k - 3 * s] + z[k - 4 * s];
    if (isfinite(d)) *ss += d * d, (*cnt)++;
  }
}

/* The measurement-noise variance of each output from its fourth
** differences: for white noise Var(Δ⁴e) = 70 σ², while a signal sampled
** well above its frequencies contributes (ωΔt)⁴ of its amplitude, far less.
** An output the model says is read every s samples and interpolated between
** (output_stride) is differenced on its readings: the interpolated samples
** between them hold almost none of the noise (between linear-interpolation
** knots Δ⁴ vanishes; measured on every sample, a 250 Hz camera in a 1 kHz
** record shows 1/124 of its noise variance). The readings' phase is where
** the differences are largest (any other phase averages neighbouring
** readings). Such an output's noise also holds the interpolation's error
** (below). Diagonal; floored like update_noise. */
static void noise_from_data(sid_oe_problem *p) {
  size_t ny = p->ny;
  memset(p->R, 0, sizeof p->R);
  memset(p->W, 0, sizeof p->W);
  for (size_t o = 0; o < ny; o++) {
    double ss = 0, interp_ss = 0;
    size_t cnt = 0, interp_cnt = 0;
    for (size_t r = 0; r < p->nruns; r++) {
      const double *z = p->runs[r].z[o];
      const size_t n = p->runs[r].n, s = p->runs[r].model->output_stride[o];
      if (s <= 1 || 8 * s > n) {
        fourth_differences(z, n, 1, 0, &ss, &cnt);
        continue;
      }
      double best_ss = 0, best = -1;
      size_t best_cnt = 0, best_phase = 0;
      for (size_t phase = 0; phase < s; phase++) {
        double sp = 0;
        size_t cp = 0;
        fourth_differences(z, n, s, phase, &sp, &cp);
        if (cp && sp / (double)cp > best) best = sp / (double)cp, best_ss = sp, best_cnt = cp, best_phase = phase;
      }
      ss += best_ss, cnt += best_cnt;
      /* the interpolation's own error, a measurement error too: between
      ** readings h apart, at the fraction a, −a(1 − a) h² z''/2, with
      ** h² z'' the readings' second difference; its mean square over the
      ** s positions is c Σ(Δ²)²/count (c = 1/120 for a continuum) */
      double c = 0;
      for (size_t j = 0; j < s; j++) {
        double a = (double)j / (double)s, e = a * (1 - a) / 2;
        c += e * e / (double)s;
      }
      for (size_t k = best_phase + 2 * s; k < n; k += s) {
        double d2 = z[k] - 2 * z[k - s] + z[k - 2 * s];
        if (isfinite(d2)) interp_ss += c * d2 * d2, interp_cnt++;
      }
    }
    double var = cnt ? ss / (70.0 * (double)cnt) : p->zscale[o] * p->zscale[o];
    if (interp_cnt) var += interp_ss / (double)interp_cnt;
    double floor = 1e-24 * p->zscale[o] * p->zscale[o];
    if (!(var > floor)) var = floor;
    p->R[o * ny + o] = var;
    p->W[o * ny + o] = 1.0 / var;
    p->noise_var[o] = var;
  }
  p->cache_state = 0;
}

ds_status sid_oe_problem_cost(sid_oe_problem *p, const double *theta, double *cost, ds_error *err) {
  ds_status st = evaluate(p, theta, 0, err);
  if (st) return st;
  *cost = p->cost;
  return DS_OK;
}

/* ------------------------------------------------------------------ Ipopt */

/* Ipopt 3.11 with MUMPS is not reentrant: MUMPS keeps its instance table and
** its load-balancing state in Fortran module variables, so two threads inside
** MUMPS at once fail ("Instance Error 2 in DMUMPS_F77", allocation failures in
** DMUMPS_LOAD_INIT; coin-or/Ipopt#733: Ipopt ≥ 3.14 serialises its own MUMPS
** calls, 3.11 does not), and Ipopt 3.11's MUMPS interface counts its instances
** in an unguarded static. So all of Ipopt in the process — creating the
** problem, the solve, freeing it — runs under this one lock, and our
** callbacks release it while they work: fits in several threads (campaign
** workers) overlap their simulations, which are nearly all the time, while
** Ipopt's own code runs in one thread at a time. A callback never touches
** Ipopt, so nothing of Ipopt runs unlocked. */
static pthread_mutex_t ipopt_lock = PTHREAD_MUTEX_INITIALIZER;

/* Around the body of every Ipopt callback that does work. */
#define IPOPT_CALLBACK_ENTER() pthread_mutex_unlock(&ipopt_lock)
#define IPOPT_CALLBACK_LEAVE() pthread_mutex_lock(&ipopt_lock)

static Bool ip_record_failure(sid_oe_problem *p, ds_status st, const ds_error *e) {
  if (st == DS_EINTERRUPTED) p->interrupted = 1;
  if (!p->cb_failed) {
    p->cb_failed = 1;
    p->cb_err = *e;
  }
  return FALSE;
}

static Bool ip_f(Index n, Number *x, Bool new_x, Number *obj, UserDataPtr ud) {
  sid_oe_problem *p = ud;
  ds_error e;
  IPOPT_CALLBACK_ENTER();
  ds_status st = evaluate(p, x, 1, &e);
  Bool ok = st ? ip_record_failure(p, st, &e) : TRUE;
  if (ok) *obj = p->cost;
  IPOPT_CALLBACK_LEAVE();
  return ok;
}

static Bool ip_grad(Index n, Number *x, Bool new_x, Number *g, UserDataPtr ud) {
  sid_oe_problem *p = ud;
  ds_error e;
  IPOPT_CALLBACK_ENTER();
  ds_status st = evaluate(p, x, 1, &e);
  Bool ok = st ? ip_record_failure(p, st, &e) : TRUE;
  if (ok) memcpy(g, p->grad, (size_t)n * sizeof *g);
  IPOPT_CALLBACK_LEAVE();
  return ok;
}

static Bool ip_g(Index n, Number *x, Bool new_x, Index m, Number *g, UserDataPtr ud) { return TRUE; }

static Bool ip_jac_g(Index n, Number *x, Bool new_x, Index m, Index nele, Index *iRow,
                     Index *jCol, Number *values, UserDataPtr ud) {
  return TRUE;
}

/* The Gauss–Newton Hessian JᵀR⁻¹J (+ P⁻¹), lower triangle: positive
** semi-definite, so Ipopt's steps are Gauss–Newton steps and need no
** second derivatives of the model. */
static Bool ip_h(Index n, Number *x, Bool new_x, Number obj_factor, Index m, Number *lambda,
                 Bool new_lambda, Index nele, Index *iRow, Index *jCol, Number *values,
                 UserDataPtr ud) {
  sid_oe_problem *p = ud;
  if (!values) {
    Index k = 0;
    for (Index i = 0; i < n; i++)
      for (Index j = 0; j <= i; j++) iRow[k] = i, jCol[k] = j, k++;
    return TRUE;
  }
  ds_error e;
  IPOPT_CALLBACK_ENTER();
  ds_status st = evaluate(p, x, 1, &e);
  Bool ok = st ? ip_record_failure(p, st, &e) : TRUE;
  if (ok) {
    Index k = 0;
    for (Index i = 0; i < n; i++)
      for (Index j = 0; j <= i; j++) values[k++] = obj_factor * p->H[i * n + j];
  }
  IPOPT_CALLBACK_LEAVE();
  return ok;
}

static Bool ip_intermediate(Index alg_mod, Index iter, Number obj, Number inf_pr, Number inf_du,
                            Number mu, Number d_norm, Number reg, Number alpha_du,
                            Number alpha_pr, Index ls_trials, UserDataPtr ud) {
  sid_oe_problem *p = ud;
  if (p->nhist < p->hist_cap) p->history[p->nhist++] = obj;
  p->iter_this_solve = iter;
  if (ds_interrupt_pending()) {
    p->interrupted = 1;
    return FALSE;
  }
  if (out_of_time(p)) return FALSE;
  /* the iterate's gradient and Hessian are in the cache (evaluate always
  ** computes them with the cost) */
  /* A stalled line search: Ipopt backtracked (ls_trials > 1) to a step of
  ** under 1e-8 of the Gauss–Newton one, so the iterate did not move. Near
  ** the minimum a Gauss–Newton step of a few hundredths of σ lowers the
  ** cost by ~½(step/σ)² ~ 1e-3, less than the cost's own integration error
  ** there; the step itself comes from the sensitivities, integrated with
  ** their own error control, and stays good. Left to itself Ipopt repeats
  ** the failed search from the same point, 45 trials of a simulation with
  ** sensitivities each, until its watchdog accepts the trial step after 10
  ** such iterations (measured on an MSBS yaw record, seed 2026 run 45: 900
  ** of the fit's 920 simulations, 18 s of its 18.5 s CPU, and the end point
  ** the Gauss–Newton step from the stalled one). So when the step the line
  ** search cannot realise is below GN_STALL_SIGMA standard errors in every
  ** parameter the solve stops and takes it (ipopt_solve): the watchdog's
  ** point without the 900 simulations; relax_solve checks the Gauss–Newton
  ** test there and solves again from it if it fails. A larger step is left
  ** to Ipopt as before. (tests/lua/test_msbs_reduce.lua: that record's end
  ** point against a fit whose integration resolves the cost.) */
  const int stalled = alg_mod == 0 && iter > 0 && ls_trials > 1 && alpha_pr < 1e-8;
  IPOPT_CALLBACK_ENTER();
  int done = gn_step_negligible(p, GN_NEGLIGIBLE_SIGMA);
  if (!done && stalled && gn_step_negligible(p, GN_STALL_SIGMA)) done = p->gn_stalled = 1;
  IPOPT_CALLBACK_LEAVE();
  if (done) {
    p->gn_converged = 1;
    return FALSE;
  }
  return TRUE;
}

static int ipopt_solve(sid_oe_problem *p, double *x, double *obj) {
  size_t n = p->nfree;
  double lo[NMAX], hi[NMAX];
  for (size_t i = 0; i < n; i++) {
    lo[i] = isfinite(p->fr[i].lo) ? p->fr[i].lo : -1e20;
    hi[i] = isfinite(p->fr[i].hi) ? p->fr[i].hi : 1e20;
  }
  p->in_solver = 1;
  pthread_mutex_lock(&ipopt_lock);
  IpoptProblem ip = CreateIpoptProblem((Index)n, lo, hi, 0, NULL, NULL, 0,
                                       (Index)(n * (n + 1) / 2), 0, ip_f, ip_g, ip_grad, ip_jac_g,
                                       ip_h);
  if (!ip) {
    pthread_mutex_unlock(&ipopt_lock);
    return Insufficient_Memory;
  }
  /* every option is checked: Ipopt refuses a bad value (a tolerance that is
  ** not positive) by returning FALSE, and would then solve with its default */
  const char *bad = !AddIpoptStrOption(ip, "sb", "yes")                         ? "sb"
                    : !AddIpoptIntOption(ip, "print_level", 0)                  ? "print_level"
                    : !AddIpoptNumOption(ip, "tol", p->opt.tol)                 ? "tol"
                    : !AddIpoptIntOption(ip, "max_iter", p->opt.max_iterations) ? "max_iter"
                    : !AddIpoptStrOption(ip, "mu_strategy", "adaptive")         ? "mu_strategy"
                    : !SetIntermediateCallback(ip, ip_intermediate) ? "the intermediate callback"
                                                                    : NULL;
  if (bad) {
    FreeIpoptProblem(ip);
    pthread_mutex_unlock(&ipopt_lock);
    p->in_solver = 0;
    /* reported through the callback-failure path: relax_solve names it */
    p->cb_failed = 1;
    ds_fail(&p->cb_err, DS_ESOLVER, "Ipopt refused the option %s", bad);
    return Invalid_Option;
  }
  p->iter_this_solve = 0;
  p->gn_converged = p->gn_stalled = 0;
  p->best_cost = INFINITY;
  enum ApplicationReturnStatus st = IpoptSolve(ip, x, NULL, obj, NULL, NULL, NULL, p);
  FreeIpoptProblem(ip);
  pthread_mutex_unlock(&ipopt_lock);
  p->in_solver = 0;
  p->iterations += p->iter_this_solve;
  if (st == User_Requested_Stop && p->gn_converged) {
    /* stopped by the Gauss–Newton test: the estimate is the iterate whose
    ** derivatives the test used, with the parameters it found held by a
    ** bound put on that bound (they are within 1e-2 σ of it) */
    memcpy(x, p->xc, p->nfree * sizeof *x);
    for (size_t i = 0; i < p->nfree; i++)
      if (p->gn_active[i]) x[i] = p->gn_active[i] < 0 ? p->fr[i].lo : p->fr[i].hi;
    /* by the stalled-line-search rule: the step the line search could not
    ** realise, taken (kept inside the bounds; the caller evaluates there) */
    if (p->gn_stalled)
      for (size_t i = 0; i < p->nfree; i++) {
        double v = x[i] + p->gn_step[i];
        x[i] = v < p->fr[i].lo ? p->fr[i].lo : v > p->fr[i].hi ? p->fr[i].hi : v;
      }
    *obj = p->cost;
    return Solve_Succeeded;
  }
  return (int)st;
}

/* ------------------------------------------------------------------ NLopt */

/* Asks NLopt to end the search after this evaluation; the cost to return.
** nlopt_force_stop fails only for a NULL optimiser, which the search never
** has; a refusal is still recorded and global_search reports it. */
static double nl_stop(sid_oe_problem *p) {
  if (nlopt_force_stop(p->nl) < 0) p->nl_stop_refused = 1;
  return HUGE_VAL;
}

/* The global search moves only the dimensions in nl_dim (the shared
** parameters); the others stay at the start in nl_x. */
static double nl_cost(unsigned nd, const double *xd, double *grad, void *ud) {
  sid_oe_problem *p = ud;
  ds_error e;
  p->nl_evals++;
  if (ds_interrupt_pending()) {
    p->interrupted = 1;
    return nl_stop(p);
  }
  if (out_of_time(p)) return nl_stop(p);
  for (unsigned i = 0; i < nd; i++) p->nl_x[p->nl_dim[i]] = xd[i];
  ds_status st = evaluate(p, p->nl_x, grad != NULL, &e);
  if (st == DS_EINTERRUPTED) {
    p->interrupted = 1;
    return nl_stop(p);
  }
  /* a simulation that fails is a bad point, not an error: the search goes on */
  if (st) return HUGE_VAL;
  if (grad)
    for (unsigned i = 0; i < nd; i++) grad[i] = p->grad[p->nl_dim[i]];
  return p->cost;
}

/* Searches a box for the best start: CRS2 (controlled random search with
** local mutation) or MLSL multistart from low-discrepancy points with local
** L-BFGS on the exact gradient. Only the shared parameters (aerodynamics,
** friction) are searched: the cost is multimodal in them (a wrong stiffness
** is a wrong frequency), while the per-run initial states and biases are
** well started from the data and would only multiply the search volume.
** Writes the best point into x when it is better than x. */
static ds_status global_search(sid_oe_problem *p, double *x, sid_oe_global algo_kind,
                               sid_oe_report *rep, ds_error *err) {
  size_t n = p->nfree, nd = 0;
  for (size_t i = 0; i < n; i++)
    if (p->fr[i].run < 0) p->nl_dim[nd++] = (int)i;
  if (nd == 0)
    for (size_t i = 0; i < n; i++) p->nl_dim[nd++] = (int)i;
  double lo[NMAX], hi[NMAX], xg[NMAX], fg = HUGE_VAL;
  for (size_t d = 0; d < nd; d++) {
    const oe_free *f = &p->fr[p->nl_dim[d]];
    lo[d] = f->search_lo;
    hi[d] = f->search_hi;
    if (!(lo[d] < hi[d]) || !isfinite(lo[d]) || !isfinite(hi[d]))
      return ds_fail(err, DS_EINVAL,
                     "output error: the global search needs finite bounds for '%s' (give "
                     "bounds = { %s = { lo, hi } })", f->name, f->name);
    double v = x[p->nl_dim[d]];
    xg[d] = v < lo[d] ? lo[d] : v > hi[d] ? hi[d] : v;
  }
  memcpy(p->nl_x, x, n * sizeof *x);
  int maxeval = p->opt.global_max_evaluations > 0 ? p->opt.global_max_evaluations
                                                  : (int)(300 * (nd + 1));
  /* NLopt's generator is per thread: seeding it makes the search reproducible */
  nlopt_srand(p->opt.global_seed);
  const char *algo = algo_kind == SID_OE_GLOBAL_CRS2 ? "CRS2" : "multistart";
  if (algo_kind == SID_OE_GLOBAL_CRS2) {
    p->nl = nlopt_create(NLOPT_GN_CRS2_LM, (unsigned)nd);
    if (!p->nl) return ds_fail(err, DS_ENOMEM, "output error: NLopt could not be created");
  } else {
    p->nl = nlopt_create(NLOPT_G_MLSL_LDS, (unsigned)nd);
    if (!p->nl) return ds_fail(err, DS_ENOMEM, "output error: NLopt could not be created");
    /* the multistart's local optimiser is part of the method: without it
    ** MLSL cannot run, so a failure here is an error, not a fallback */
    nlopt_opt local = nlopt_create(NLOPT_LD_LBFGS, (unsigned)nd);
    if (!local) {
      nlopt_destroy(p->nl);
      p->nl = NULL;
      return ds_fail(err, DS_ENOMEM, "output error: NLopt's local optimiser could not be created");
    }
    nlopt_result r1 = nlopt_set_xtol_rel(local, 1e-4), r2 = nlopt_set_maxeval(local, 30);
    nlopt_result r3 = r1 < 0 || r2 < 0 ? NLOPT_FAILURE : nlopt_set_local_optimizer(p->nl, local);
    nlopt_destroy(local);   /* nlopt_set_local_optimizer keeps a copy */
    if (r1 < 0 || r2 < 0 || r3 < 0) {
      nlopt_destroy(p->nl);
      p->nl = NULL;
      return ds_fail(err, DS_ESOLVER, "output error: NLopt's local optimiser could not be set up (%s)",
                     nlopt_words(r1 < 0 ? r1 : r2 < 0 ? r2 : r3));
    }
  }
  /* every setting checked: NLopt refuses bounds with lo > hi, for one */
  nlopt_result rs;
  const char *what = (rs = nlopt_set_lower_bounds(p->nl, lo)) < 0          ? "the lower bounds"
                     : (rs = nlopt_set_upper_bounds(p->nl, hi)) < 0        ? "the upper bounds"
                     : (rs = nlopt_set_min_objective(p->nl, nl_cost, p)) < 0 ? "the objective"
                     : (rs = nlopt_set_maxeval(p->nl, maxeval)) < 0        ? "the evaluation budget"
                     /* the search only has to land in the right basin; Ipopt does the rest */
                     : (rs = nlopt_set_xtol_rel(p->nl, 1e-4)) < 0 ? "the tolerance"
                                                                  : NULL;
  if (what) {
    nlopt_destroy(p->nl);
    p->nl = NULL;
    return ds_fail(err, DS_ESOLVER, "output error: NLopt %s refused %s (%s)", algo, what,
                   nlopt_words(rs));
  }
  p->nl_evals = 0;
  p->nl_stop_refused = 0;
  p->in_solver = 1;
  nlopt_result res = nlopt_optimize(p->nl, xg, &fg);
  p->in_solver = 0;
  nlopt_destroy(p->nl);
  p->nl = NULL;
  if (rep) {
    rep->global_evaluations = p->nl_evals;
    rep->global_cost = fg;
    snprintf(rep->global_message, sizeof rep->global_message, "NLopt %s %s after %d evaluations",
             algo, nlopt_words(res), p->nl_evals);
  }
  if (p->interrupted) return ds_fail(err, DS_EINTERRUPTED, "interrupted during the global search");
  if (p->nl_stop_refused)
    return ds_fail(err, DS_ESOLVER, "output error: NLopt %s refused to stop (nlopt_force_stop failed)", algo);
  if (res < 0 && res != NLOPT_ROUNDOFF_LIMITED && res != NLOPT_FORCED_STOP && !(fg < HUGE_VAL))
    return ds_fail(err, DS_ESOLVER, "output error: NLopt %s %s", algo, nlopt_words(res));
  ds_error e;
  double f0 = HUGE_VAL;
  if (evaluate(p, x, 0, &e) == DS_OK) f0 = p->cost;
  if (fg < f0)
    for (size_t d = 0; d < nd; d++) x[p->nl_dim[d]] = xg[d];
  return DS_OK;
}

/* ------------------------------------------------------------ uncertainty */

/* Inverse of the symmetric positive semi-definite M through the eigen-
** decomposition of its correlation scaling D⁻¹MD⁻¹ (so the condition number
** does not depend on parameter units). Near-zero eigenvalues are dropped
** (pseudo-inverse); *cond receives λmax/λmin (inf when singular). */
static int info_inverse(const double *M, size_t n, double *Minv, double *cond) {
  double d[NMAX], S[NMAX * NMAX], lam[NMAX];
  for (size_t i = 0; i < n; i++) d[i] = M[i * n + i] > 0 ? sqrt(M[i * n + i]) : 1.0;
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < n; j++) S[i * n + j] = M[i * n + j] / (d[i] * d[j]);
  if (LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'V', 'L', (lapack_int)n, S, (lapack_int)n, lam) != 0) {
    *cond = INFINITY;
    return 1;
  }
  double lmax = lam[n - 1], lmin = lam[0];
  *cond = lmin > 0 ? lmax / lmin : INFINITY;
  int singular = 0;
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < n; j++) {
      double acc = 0;
      for (size_t k = 0; k < n; k++) {
        if (!(lam[k] > 1e-14 * lmax)) {
          singular = 1;
          continue;
        }
        acc += S[i * n + k] * S[j * n + k] / lam[k];
      }
      Minv[i * n + j] = acc / (d[i] * d[j]);
    }
  return singular;
}

static size_t next_pow2(size_t n) {
  size_t L = 2;
  while (L < n) L <<= 1;
  return L;
}

/* Longest autoregression fitted to the residuals of one output. */
#define COLOUR_AR_MAX 30

/* An autoregression of one residual channel: AR(q) by Levinson–Durbin on
** the sample autocovariances r̂(0..qmax), q by AIC. Keeps the predictor of
** every order m ≤ q, phis[m][1..m], and its prediction-error variance E[m]
** (what the exact whitening of colour_whitened needs). r̂ must be the biased
** (1/N) estimate, which keeps the Toeplitz matrix positive definite and the
** model stable. Returns q; r̂(0) ≤ 0 gives q = 0 and E[0] = r̂(0). */
static size_t ar_levinson(const double *rhat, size_t qmax, double nvalid,
                          double phis[][COLOUR_AR_MAX + 1], double *Es) {
  double phi[COLOUR_AR_MAX + 1] = { 0 }, tmp[COLOUR_AR_MAX + 1];
  double E = rhat[0];
  size_t qb = 0;
  memset(phis[0], 0, sizeof phis[0]);
  Es[0] = E;
  if (!(E > 0)) return 0;
  double aic_best = nvalid * log(E);
  for (size_t q = 1; q <= qmax; q++) {
    double acc = rhat[q];
    for (size_t j = 1; j < q; j++) acc -= phi[j] * rhat[q - j];
    double kq = acc / E;
    if (!(fabs(kq) < 1)) break;   /* round-off at the edge of positive definiteness */
    for (size_t j = 1; j < q; j++) tmp[j] = phi[j] - kq * phi[q - j];
    for (size_t j = 1; j < q; j++) phi[j] = tmp[j];
    phi[q] = kq;
    E *= 1 - kq * kq;
    memcpy(phis[q], phi, sizeof phi);
    Es[q] = E;
    double aic = nvalid * log(E) + 2.0 * (double)q;
    if (aic < aic_best) {
      aic_best = aic;
      qb = q;
    }
  }
  return qb;
}

/* The model's autocovariance at every lag 0..N−1 (Yule–Walker: it matches
** r̂ at lags ≤ q and continues r(k) = Σ φ_j r(k−j)). Returns q. */
static size_t ar_autocov(const double *rhat, size_t qmax, double nvalid, size_t N, double *r) {
  double phis[COLOUR_AR_MAX + 1][COLOUR_AR_MAX + 1], Es[COLOUR_AR_MAX + 1];
  size_t qb = ar_levinson(rhat, qmax, nvalid, phis, Es);
  if (!(rhat[0] > 0)) {
    for (size_t k = 0; k < N; k++) r[k] = 0;
    return 0;
  }
  const double *best = phis[qb];
  for (size_t k = 0; k < N; k++) {
    if (k <= qb) {
      r[k] = rhat[k];
      continue;
    }
    double acc = 0;
    for (size_t j = 1; j <= qb; j++) acc += best[j] * r[k - j];
    r[k] = acc;
  }
  return qb;
}

/* aᵀ T b summed into Mid for every pair of the n columns a_p (N samples
** each, stored a_p(i) at a[p * N + i]), T the N × N Toeplitz covariance of
** the AR(q) model of ar_levinson — without forming T and without an FFT.
** N consecutive samples of a stationary AR(q) process are whitened exactly
** by the innovations e = B v (row i < q: the order-i predictor, variance
** E[i]; row i ≥ q: the order-q one, variance E[q]), so T = B⁻¹ D B⁻ᵀ and
** aᵀ T b = (B⁻ᵀ a)ᵀ D (B⁻ᵀ b): one backward substitution of bandwidth q
** per column, O(N q), where the FFT of the general path costs O(L log L)
** with L ≥ 2N (and was a quarter of a 2-record fit's time). Overwrites a
** with B⁻ᵀ a. */
static void colour_whitened(double *a, size_t n, size_t N, size_t q,
                            double phis[][COLOUR_AR_MAX + 1], const double *Es, double *Mid) {
  const double *phq = phis[q];
  for (size_t p = 0; p < n; p++) {
    double *x = a + p * N;
    /* Bᵀ x = a: (Bᵀ x)_k = x_k − Σ_j φ^(m(k+j))_j x_{k+j}, m(i) = min(i, q) */
    for (size_t k = N; k-- > 0;) {
      double acc = x[k];
      for (size_t j = 1; j <= q && k + j < N; j++) {
        size_t i = k + j;
        acc += (i >= q ? phq[j] : phis[i][j]) * x[i];
      }
      x[k] = acc;
    }
  }
  for (size_t p = 0; p < n; p++)
    for (size_t r = 0; r <= p; r++) {
      const double *xp = a + p * N, *xr = a + r * N;
      double acc = 0;
      for (size_t k = 0; k < N; k++) acc += Es[k < q ? k : q] * xp[k] * xr[k];
      Mid[p * n + r] += acc;
      if (r != p) Mid[r * n + p] += acc;
    }
}

/* The middle matrix of the residual-colour correction (Morelli & Klein):
**   Σ_runs Σ_k Σ_{j,l} r_jl(k) c_{jp,lq}(k)
** with r_jl(k) the residual correlations and c_{jp,lq}(k) = Σ_i a_jp(i)
** a_lq(i+k) those of the weighted sensitivities a = R⁻¹ ∂y/∂θ (by FFT,
** zero-padded, so circular = linear).
**
** Why not the sample autocorrelation r̂(k) = (1/N) Σ_i v_j(i) v_j(i+k)
** itself: at the estimate Jᵀ W v = 0, the fit has removed from the
** residuals the noise along the weighted sensitivities — precisely the part
** that moves θ̂. With white noise that is p degrees of freedom out of N; with
** coloured noise whose spectrum overlaps the sensitivities' (an
** oscillation's frequency, a short record) it carves a notch into the
** residual spectrum at the frequencies the sum weighs most, and r̂ then
** makes the bound optimistic exactly when the error is large (measured,
** AR(1) ρ = 0.9, 3 s at 200 Hz, 4 parameters: bounds 25–30 % too small,
** ±2σ coverage 0.84; Siddiqui 1958, Ann. Math. Statist. 29, treats the
** residual variance under correlated errors). Debiasing r̂ lag by lag for
** the projection fixes the mean but not that: the notch is not observable
** in the residuals, the inversion amplifies their noise (coverage 0.88).
** What works is to infer the noise spectrum at those frequencies from the
** neighbouring ones: each output's residual autocovariance is modelled as an
** autoregression of order ≤ 30 chosen by AIC (prewhitening, Andrews &
** Monahan 1992), which a few-parameter notch does not bend, and summed over
** every lag. r̂(0) gets the degrees of freedom the fit took from that
** channel, N/(N − tr P_cc), P = J M⁻¹ Jᵀ W. Cross-correlations between
** outputs are sample correlations summed up to K = 4 × the lag where the
** residual autocorrelation first falls inside its white-noise band 2/√N
** (at most N/4): far lags of r̂ are estimation noise. */
/* colour_middle for one output (the rigs' α): the same sum, through the
** exact whitening of colour_whitened instead of FFTs. */
static ds_status colour_middle_one(sid_oe_problem *p, const double *Minv, double *Mid,
                                   size_t *arorder, ds_error *err) {
  size_t n = p->nfree;
  memset(Mid, 0, n * n * sizeof *Mid);
  *arorder = 0;
  size_t nmax = 0;
  for (size_t r = 0; r < p->nruns; r++)
    if (p->runs[r].n > nmax) nmax = p->runs[r].n;
  double *a = malloc(n * nmax * sizeof *a);
  if (!a) return ds_fail(err, DS_ENOMEM, "output error: out of memory for the colour correction");
  double phis[COLOUR_AR_MAX + 1][COLOUR_AR_MAX + 1], Es[COLOUR_AR_MAX + 1];
  for (size_t r = 0; r < p->nruns; r++) {
    const oe_run *run = &p->runs[r];
    size_t N = run->n;
    if (run->nvalid < 4) continue;
    double Nv = (double)run->nvalid;
    size_t qmax = N / 10 < COLOUR_AR_MAX ? N / 10 : COLOUR_AR_MAX;
    const double *v = p->v + run->offset;
    double rr[COLOUR_AR_MAX + 1];
    for (size_t k = 0; k <= qmax; k++) {
      double acc = 0;
      for (size_t i = 0; i + k < N; i++) acc += v[i] * v[i + k];
      rr[k] = acc / Nv;
    }
    /* r̂ scaled by the degrees of freedom the fit took from the channel */
    double lev = 0;
    for (size_t i = 0; i < N; i++) {
      const double *Jk = p->J + (run->offset + i) * n;
      for (size_t s = 0; s < n; s++) {
        double as = 0;
        for (size_t q = 0; q < n; q++) as += Jk[q] * Minv[q * n + s];
        lev += as * (p->W[0] * Jk[s]);
      }
    }
    double dof = Nv - lev > 1 ? Nv / (Nv - lev) : 1.0;
    double rh[COLOUR_AR_MAX + 1];
    for (size_t k = 0; k <= qmax; k++) rh[k] = dof * rr[k];
    if (!(rh[0] > 0)) continue;   /* no residual: nothing to add */
    size_t q = ar_levinson(rh, qmax, Nv, phis, Es);
    if (q > *arorder) *arorder = q;
    /* the weighted sensitivities a = W J, one column per parameter */
    for (size_t i = 0; i < N; i++) {
      const double *Jk = p->J + (run->offset + i) * n;
      for (size_t s = 0; s < n; s++) a[s * N + i] = p->W[0] * Jk[s];
    }
    colour_whitened(a, n, N, q, phis, Es, Mid);
  }
  free(a);
  return DS_OK;
}

static ds_status colour_middle(sid_oe_problem *p, const double *Minv, double *Mid, size_t *maxlag,
                               size_t *arorder, ds_error *err) {
  size_t n = p->nfree, ny = p->ny, na = n * ny;
  *maxlag = 0;
  /* one output: the exact whitening, no FFT */
  if (ny == 1) return colour_middle_one(p, Minv, Mid, arorder, err);
  memset(Mid, 0, n * n * sizeof *Mid);
  *arorder = 0;
  size_t nmax = 0;
  for (size_t r = 0; r < p->nruns; r++)
    if (p->runs[r].n > nmax) nmax = p->runs[r].n;
  size_t L = next_pow2(2 * nmax);
  size_t nb = L / 2 + 1;
  kiss_fftr_cfg fwd = kiss_fftr_alloc((int)L, 0, NULL, NULL);
  kiss_fftr_cfg inv = kiss_fftr_alloc((int)L, 1, NULL, NULL);
  double *buf = malloc(L * sizeof *buf);
  double *corr = malloc(L * sizeof *corr);
  kiss_fft_cpx *V = malloc(ny * nb * sizeof *V);
  kiss_fft_cpx *A = malloc(na * nb * sizeof *A);
  kiss_fft_cpx *prod = malloc(nb * sizeof *prod);
  double *rjl = malloc(ny * ny * (2 * L) * sizeof *rjl);
  double *rar = malloc(ny * nmax * sizeof *rar);
  kiss_fft_cpx *S = malloc(ny * nb * sizeof *S);
  unsigned char *zero = malloc(na);
  ds_status st = DS_OK;
  if (!fwd || !inv || !buf || !corr || !V || !A || !prod || !rjl || !rar || !S || !zero) {
    st = ds_fail(err, DS_ENOMEM, "output error: out of memory for the colour correction");
    goto done;
  }
  for (size_t r = 0; r < p->nruns; r++) {
    const oe_run *run = &p->runs[r];
    size_t N = run->n;
    if (run->nvalid < 4) continue;
    double Nv = (double)run->nvalid;
    size_t qmax = N / 10 < COLOUR_AR_MAX ? N / 10 : COLOUR_AR_MAX;
    size_t K = 0;
    {
      /* residual spectra; r_jl(k) for all lags, stored at [k + L] for k in (−L, L) */
      for (size_t j = 0; j < ny; j++) {
        memset(buf, 0, L * sizeof *buf);
        for (size_t i = 0; i < N; i++) buf[i] = p->v[(run->offset + i) * ny + j];
        kiss_fftr(fwd, buf, V + j * nb);
      }
      for (size_t j = 0; j < ny; j++)
        for (size_t l = 0; l < ny; l++) {
          for (size_t f = 0; f < nb; f++) {
            kiss_fft_cpx a = V[j * nb + f], b = V[l * nb + f];
            prod[f].r = a.r * b.r + a.i * b.i;   /* conj(a) b */
            prod[f].i = a.r * b.i - a.i * b.r;
          }
          kiss_fftri(inv, prod, corr);
          double *dst = rjl + (j * ny + l) * 2 * L;
          for (size_t k = 0; k < L; k++) {
            double val = corr[k] / ((double)L * Nv);
            if (k < L / 2) dst[L + k] = val;
            else dst[L + k - L] = val;   /* negative lag k − L */
          }
        }
      /* the cut-off lag of the cross-correlations */
      double band = 2.0 / sqrt(Nv);
      size_t kc = 1;
      for (; kc < N / 4; kc++) {
        int inside = 1;
        for (size_t j = 0; j < ny; j++) {
          const double *rr = rjl + (j * ny + j) * 2 * L + L;
          if (rr[0] > 0 && fabs(rr[kc] / rr[0]) >= band) inside = 0;
        }
        if (inside) break;
      }
      K = 4 * kc;
      if (K > N / 4) K = N / 4;
      if (K > *maxlag) *maxlag = K;
    }
    /* each output's autocovariance as an autoregression, r̂ scaled by the
    ** degrees of freedom the fit took from it */
    for (size_t j = 0; j < ny; j++) {
      double lev = 0;
      for (size_t i = 0; i < N; i++) {
        const double *Jk = p->J + (run->offset + i) * ny * n;
        for (size_t s = 0; s < n; s++) {
          double as = 0;
          for (size_t q = 0; q < n; q++) as += Jk[j * n + q] * Minv[q * n + s];
          double bs = 0;
          for (size_t l = 0; l < ny; l++) bs += p->W[j * ny + l] * Jk[l * n + s];
          lev += as * bs;
        }
      }
      double dof = Nv - lev > 1 ? Nv / (Nv - lev) : 1.0;
      double rh[COLOUR_AR_MAX + 1];
      const double *rr = rjl + (j * ny + j) * 2 * L + L;
      for (size_t k = 0; k <= qmax; k++) rh[k] = dof * rr[k];
      size_t q = ar_autocov(rh, qmax, Nv, N, rar + j * nmax);
      if (q > *arorder) *arorder = q;
      /* its spectrum: the sum over lags below is then one over frequencies
      ** (Parseval), instead of one inverse FFT per pair of parameters.
      ** The lag sequence is even, so the spectrum is real. */
      const double *ra = rar + j * nmax;
      memset(buf, 0, L * sizeof *buf);
      buf[0] = ra[0];
      for (size_t k = 1; k < N; k++) buf[k] = buf[L - k] = ra[k];
      kiss_fftr(fwd, buf, S + j * nb);
    }
    /* weighted sensitivities a = W J and their spectra; zero[a]: this
    ** run's a is identically zero (another run's initial state in a joint
    ** fit of many runs), so its pairs add nothing and are skipped */
    for (size_t j = 0; j < ny; j++)
      for (size_t q = 0; q < n; q++) {
        memset(buf, 0, L * sizeof *buf);
        int any = 0;
        for (size_t i = 0; i < N; i++) {
          const double *Jk = p->J + (run->offset + i) * ny * n;
          double acc = 0;
          for (size_t b = 0; b < ny; b++) acc += p->W[j * ny + b] * Jk[b * n + q];
          buf[i] = acc;
          any |= acc != 0;
        }
        zero[j * n + q] = !any;
        if (any) kiss_fftr(fwd, buf, A + (j * n + q) * nb);
      }
    /* Σ_k r_jl(k) c_{jp,lq}(k) for every pair of (output, parameter) */
    for (size_t a = 0; a < na; a++)
      for (size_t b = 0; b < na; b++) {
        if (zero[a] || zero[b]) continue;
        size_t j = a / n, pp = a % n, l = b / n, qq = b % n;
        double acc = 0;
        if (j == l) {
          /* Σ_k r(k) c(k) = (1/L) Σ_f S(f) conj(A_a) A_b over the full
          ** spectrum: the bins f and L − f are conjugate */
          const kiss_fft_cpx *Sj = S + j * nb;
          for (size_t f = 0; f < nb; f++) {
            kiss_fft_cpx x = A[a * nb + f], y = A[b * nb + f];
            double t = Sj[f].r * (x.r * y.r + x.i * y.i);
            acc += (f == 0 || f == L / 2) ? t : 2 * t;
          }
        } else {
          for (size_t f = 0; f < nb; f++) {
            kiss_fft_cpx x = A[a * nb + f], y = A[b * nb + f];
            prod[f].r = x.r * y.r + x.i * y.i;
            prod[f].i = x.r * y.i - x.i * y.r;
          }
          kiss_fftri(inv, prod, corr);
          const double *rr = rjl + (j * ny + l) * 2 * L + L;
          for (size_t k = 0; k <= K; k++) {
            acc += rr[k] * corr[k];
            if (k > 0) acc += rr[-(long)k] * corr[L - k];
          }
        }
        acc /= (double)L;
        Mid[pp * n + qq] += acc;
      }
  }
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < i; j++) {
      double s = 0.5 * (Mid[i * n + j] + Mid[j * n + i]);
      Mid[i * n + j] = Mid[j * n + i] = s;
    }
done:
  free(fwd);
  free(inv);
  free(buf);
  free(corr);
  free(V);
  free(A);
  free(prod);
  free(rjl);
  free(rar);
  free(S);
  free(zero);
  return st;
}

static void append(char *buf, size_t size, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 3, 4)))
#endif
  ;
static void append(char *buf, size_t size, const char *fmt, ...) {
  size_t len = strlen(buf);
  if (len + 1 >= size) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf + len, size - len, fmt, ap);
  va_end(ap);
}

static void last_values(const sid_oe_problem *p, const double *x, char *buf, size_t size) {
  buf[0] = '\0';
  for (size_t i = 0; i < p->nfree; i++)
    append(buf, size, "%s%s = %.6g", i ? ", " : "", p->fr[i].name, x[i]);
}

/* ----------------------------------------------------------------- solve */

static int ipopt_converged(int st) {
  return st == Solve_Succeeded || st == Solved_To_Acceptable_Level;
}

/* The estimate is reached when the Gauss–Newton step from the current point
** is negligible: below 1e-2 of the parameter's standard error (a shift that
** changes no bound and no coverage, and about what the integration
** tolerance lets the gradient resolve; scaled to the residuals of the
** current point, so that a noise-free fit is not stopped early) or below
** 1e-8 of the parameter's size (the precision the simulation supports).
** Ipopt's own tests act on the scaled gradient, which near an exact fit sits
** at round-off and makes its line search wander. Needs the full cache. */
static int gn_step_negligible(sid_oe_problem *p, double sigma_fraction) {
  size_t n = p->nfree;
  if (p->cache_state != 2) return 0;
  double Hinv[NMAX * NMAX], cond, sig[NMAX];
  info_inverse(p->H, n, Hinv, &cond);
  size_t nvalid = 0;
  for (size_t r = 0; r < p->nruns; r++) nvalid += p->runs[r].nvalid;
  double s2 = nvalid ? 2 * p->data_cost / (double)(nvalid * p->ny) : 1.0;
  if (p->has_prior && s2 > 1) s2 = 1;
  /* Far from the optimum the residuals are far above the noise and these
  ** bounds, scaled to them, call almost any step negligible: a poor start
  ** could stop at its first iterate. Such an end point is caught by assess()
  ** (residuals far above the measured noise, or a singular information
  ** matrix) and restarted; the scale stays the residuals' so that a
  ** minimum whose misfit is real (a held parameter that is wrong) is
  ** recognised as one instead of being polished to round-off. */
  /* A parameter held by a bound: within 1e-2 σ of it, the descent direction
  ** −∇J pointing out. Ipopt's interior iterates approach such a bound only
  ** as its barrier parameter falls, and the unconstrained Gauss–Newton step
  ** keeps pointing through the bound, so the test is made on the step of the
  ** others with the held ones fixed (the reduced Hessian), and the solve
  ** then puts the held ones on their bounds. */
  size_t free_idx[NMAX], nf = 0;
  for (size_t i = 0; i < n; i++) {
    sig[i] = sqrt(fabs(Hinv[i * n + i]) * s2);
    const oe_free *f = &p->fr[i];
    double tol = 1e-2 * sig[i];
    p->gn_active[i] = 0;
    if (isfinite(f->lo) && p->xc[i] - f->lo <= tol && p->grad[i] > 0) p->gn_active[i] = -1;
    else if (isfinite(f->hi) && f->hi - p->xc[i] <= tol && p->grad[i] < 0) p->gn_active[i] = 1;
    else free_idx[nf++] = i;
    p->gn_step[i] = 0;
  }
  double Hf[NMAX * NMAX], Hfinv[NMAX * NMAX];
  const double *Hi = Hinv;
  if (nf < n) {
    for (size_t a = 0; a < nf; a++)
      for (size_t b = 0; b < nf; b++) Hf[a * nf + b] = p->H[free_idx[a] * n + free_idx[b]];
    if (nf > 0) info_inverse(Hf, nf, Hfinv, &cond);
    Hi = Hfinv;
  }
  for (size_t a = 0; a < nf; a++) {
    size_t i = free_idx[a];
    double step = 0;
    for (size_t b = 0; b < nf; b++) step -= Hi[a * nf + b] * p->grad[free_idx[b]];
    p->gn_step[i] = step;
    double size = fabs(p->xc[i]) > p->fr[i].scale ? fabs(p->xc[i]) : p->fr[i].scale;
    if (!(fabs(step) <= sigma_fraction * sig[i] || fabs(step) <= 1e-8 * size)) return 0;
  }
  return 1;
}


/* A message that may be cut short at the buffer's end (messages of
** nested failures can be long). */
static void set_why(char *buf, size_t size, const char *fmt, ...)
#if defined(__GNUC__)
  __attribute__((format(printf, 3, 4)))
#endif
  ;
static void set_why(char *buf, size_t size, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, size, fmt, ap);
  va_end(ap);
}

/* One local solve (the relaxation loop around Ipopt) from one start, and
** what the checks make of its end point. */
typedef struct oe_attempt {
  const char *from;          /* "the given start", "the data-derived start", ... */
  double x[NMAX];
  int status;                /* Ipopt's last status */
  int converged;             /* Ipopt (or the Gauss–Newton test) converged */
  int failed;                /* no usable end point */
  int relax;
  double R[NYMAX * NYMAX], W[NYMAX * NYMAX];
  double score;              /* Σ residual² / measured noise variance (HUGE_VAL: failed) */
  double ratio;              /* largest residual variance / noise variance over runs and outputs */
  double explained;          /* Σ (variance explained / residual variance) over outputs */
  int singular;
  int retry;                 /* another start may do better (not a structural singularity) */
  char brief[96];            /* the reason in a few words, for the list of restarts */
  char why[600];             /* why the end point is not trusted; "" when it is */
} oe_attempt;

/* The relaxation loop from x: Ipopt at fixed R, R from the residuals,
** until R settles. Fails only on Ctrl-C (and a simulation that cannot run
** at a point Ipopt reported converged); a solve that ends badly is an
** attempt with `failed` or without `converged`, for the caller to judge. */
static ds_status relax_solve(sid_oe_problem *p, double *x, oe_attempt *a, ds_error *err) {
  size_t n = p->nfree, ny = p->ny;
  double obj = NAN;
  char vals[200];
  a->failed = 0;
  a->converged = 0;
  a->status = Solve_Succeeded;
  a->relax = 0;
  a->why[0] = '\0';
  noise_from_data(p);
  ds_error e2;
  ds_status st = evaluate(p, x, 1, &e2);
  if (st == DS_EINTERRUPTED) return ds_fail(err, st, "output error: interrupted");
  if (st) {
    last_values(p, x, vals, sizeof vals);
    a->failed = 1;
    set_why(a->why, sizeof a->why, "the simulation at the start failed (%s; %s)", e2.message, vals);
    set_why(a->brief, sizeof a->brief, "its simulation failed");
    return DS_OK;
  }
  int status = Solve_Succeeded, relax, converged = 0;
  int maxrel = p->opt.max_relaxations > 0 ? p->opt.max_relaxations : 1;
  for (relax = 0; relax < maxrel; relax++) {
    double Rold[NYMAX * NYMAX];
    memcpy(Rold, p->R, sizeof Rold);
    p->cb_failed = 0;
    status = ipopt_solve(p, x, &obj);
    /* a solve ended by the stalled-line-search rule took an untested step:
    ** the Gauss–Newton test there, and another solve from it if it fails
    ** (a failed simulation there is left to the checks below) */
    for (int again = 1; again < GN_STALL_SOLVES && status == Solve_Succeeded && p->gn_stalled; again++) {
      if (evaluate(p, x, 1, &e2) != DS_OK || gn_step_negligible(p, GN_NEGLIGIBLE_SIGMA)) break;
      p->cb_failed = 0;
      status = ipopt_solve(p, x, &obj);
    }
    if (p->interrupted) {
      last_values(p, p->have_last ? p->last : x, vals, sizeof vals);
      return ds_fail(err, DS_EINTERRUPTED,
                     "output error: interrupted by the user after %d Ipopt iterations; last "
                     "values: %s", p->iterations, vals);
    }
    converged = ipopt_converged(status);
    /* stopped by the time limit: the estimate is the best point the solve
    ** evaluated (Ipopt's last iterate may be a worse one: the barrier's, or
    ** a restoration phase's after the simulations began to fail) */
    if (!converged && p->timed_out && isfinite(p->best_cost)) memcpy(x, p->best_x, n * sizeof *x);
    if (!converged) {
      /* x is Ipopt's last iterate; is it a usable estimate? */
      if (evaluate(p, x, 1, &e2) != DS_OK) {
        if (e2.status == DS_EINTERRUPTED)
          return ds_fail(err, DS_EINTERRUPTED, "output error: interrupted");
        last_values(p, p->have_last ? p->last : x, vals, sizeof vals);
        a->failed = 1;
        set_why(a->brief, sizeof a->brief, "Ipopt: %s", sid_oe_ipopt_status_string(status));
        set_why(a->why, sizeof a->why, "Ipopt: %s (%s); last values: %s",
                 sid_oe_ipopt_status_string(status), p->cb_failed ? p->cb_err.message : e2.message,
                 vals);
        break;
      }
      if (p->timed_out) {
        set_why(a->brief, sizeof a->brief, "the time limit");
        set_why(a->why, sizeof a->why,
                 "stopped at the time limit (max_seconds = %g s of CPU) after %d Ipopt "
                 "iterations", p->opt.max_seconds, p->iterations);
        break;
      }
      if (status == Search_Direction_Becomes_Too_Small || status == Maximum_Iterations_Exceeded) {
        converged = gn_step_negligible(p, GN_NEGLIGIBLE_SIGMA);
        for (size_t i = 0; i < n && converged; i++)
          if (p->gn_active[i]) x[i] = p->gn_active[i] < 0 ? p->fr[i].lo : p->fr[i].hi;
      }
      if (!converged && status != Maximum_Iterations_Exceeded &&
          status != Search_Direction_Becomes_Too_Small && status != Restoration_Failed &&
          status != Diverging_Iterates) {
        last_values(p, x, vals, sizeof vals);
        a->failed = 1;
        set_why(a->brief, sizeof a->brief, "Ipopt: %s", sid_oe_ipopt_status_string(status));
        set_why(a->why, sizeof a->why, "Ipopt: %s%s%s; last values: %s",
                 sid_oe_ipopt_status_string(status), p->cb_failed ? " — " : "",
                 p->cb_failed ? p->cb_err.message : "", vals);
        break;
      }
      if (!converged) {
        set_why(a->why, sizeof a->why, "Ipopt: %s", sid_oe_ipopt_status_string(status));
        set_why(a->brief, sizeof a->brief, "%s", a->why);
        break;
      }
    }
    if ((st = evaluate(p, x, 1, &e2))) {
      if (st == DS_EINTERRUPTED) return ds_fail(err, st, "output error: interrupted");
      a->failed = 1;
      set_why(a->why, sizeof a->why, "%s", e2.message);
      set_why(a->brief, sizeof a->brief, "its simulation failed");
      break;
    }
    if ((st = update_noise(p, err))) return st;
    /* with one output and no prior, R only scales the cost: θ̂ is final */
    if (ny == 1 && !p->has_prior) {
      relax++;
      break;
    }
    double change = 0;
    for (size_t o = 0; o < ny; o++) {
      double c = fabs(p->R[o * ny + o] - Rold[o * ny + o]) / p->R[o * ny + o];
      if (c > change) change = c;
    }
    if (change < 1e-4) {
      relax++;
      break;
    }
  }
  a->status = status;
  a->converged = converged && !a->failed;
  a->relax = relax;
  memcpy(a->x, x, n * sizeof *x);
  memcpy(a->R, p->R, sizeof a->R);
  memcpy(a->W, p->W, sizeof a->W);
  return DS_OK;
}

/* The names of the parameters that are not estimated (held at the data's,
** the user's or the model's value), for a message. */
static void held_names(const sid_oe_problem *p, char *buf, size_t size) {
  buf[0] = '\0';
  const oe_run *run = &p->runs[0];
  const sid_oe_model *m = run->model;
  int shown = 0;
  /* the free ones a bound holds first: the likeliest culprits */
  for (size_t f = 0; f < p->nfree; f++)
    if (p->last[f] == p->fr[f].lo || p->last[f] == p->fr[f].hi)
      append(buf, size, "%s%s is held on its %s bound %.4g", shown++ ? ", " : "", p->fr[f].name,
             p->last[f] == p->fr[f].lo ? "lower" : "upper", p->last[f]);
  for (size_t i = 0; i < m->np; i++) {
    int is_free = 0;
    for (size_t f = 0; f < p->nfree; f++) is_free |= p->fr[f].pidx == (int)i;
    if (is_free) continue;
    append(buf, size, "%s%s = %.4g", shown++ ? ", " : "", m->param[i].name, run->theta_default[i]);
  }
  if (!shown) append(buf, size, "none");
}

/* The parameters along the null directions of the information matrix H:
** those with a large share in an eigenvector of a (numerically) zero
** eigenvalue of the correlation-scaled H. */
static void unidentified_names(const sid_oe_problem *p, const double *H, char *buf, size_t size) {
  size_t n = p->nfree;
  double d[NMAX], S[NMAX * NMAX], lam[NMAX];
  buf[0] = '\0';
  for (size_t i = 0; i < n; i++) d[i] = H[i * n + i] > 0 ? sqrt(H[i * n + i]) : 1.0;
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < n; j++) S[i * n + j] = H[i * n + j] / (d[i] * d[j]);
  int shown = 0;
  for (size_t i = 0; i < n; i++)
    if (!(H[i * n + i] > 0)) append(buf, size, "%s%s", shown++ ? ", " : "", p->fr[i].name);
  lapack_int info = LAPACKE_dsyev(LAPACK_ROW_MAJOR, 'V', 'L', (lapack_int)n, S, (lapack_int)n, lam);
  if (info != 0) {   /* the names above stand; say why the null directions are missing */
    append(buf, size, "%s(the null directions are unknown: LAPACK dsyev info %d)", shown ? " " : "", (int)info);
    return;
  }
  int named[NMAX] = { 0 };
  for (size_t k = 0; k < n; k++) {
    if (lam[k] > 1e-14 * lam[n - 1]) continue;
    for (size_t i = 0; i < n; i++)
      if (fabs(S[i * n + k]) > 0.3 && !named[i] && H[i * n + i] > 0) {
        named[i] = 1;
        append(buf, size, "%s%s", shown++ ? ", " : "", p->fr[i].name);
      }
  }
  if (!shown) append(buf, size, "(no single parameter dominates)");
}

/* Judges an attempt's end point: the residual level against the measured
** noise (per run and output), how much of the record the model explains,
** whether the information matrix can be inverted. Leaves the attempt's
** weights in p and the cache at a->x. */
static void assess(sid_oe_problem *p, oe_attempt *a) {
  size_t n = p->nfree, ny = p->ny;
  a->score = HUGE_VAL;
  a->ratio = NAN;
  a->explained = NAN;
  a->singular = 0;
  a->retry = 1;
  if (a->failed) return;
  memcpy(p->R, a->R, sizeof p->R);
  memcpy(p->W, a->W, sizeof p->W);
  p->cache_state = 0;
  ds_error e;
  if (evaluate(p, a->x, 1, &e) != DS_OK) {
    a->failed = 1;
    set_why(a->why, sizeof a->why, "%s", e.message);
    set_why(a->brief, sizeof a->brief, "its simulation failed");
    return;
  }
  double score = 0, ratio = 0, explained = 0;
  size_t worst_run = 0, worst_out = 0;
  for (size_t o = 0; o < ny; o++) {
    double ss_all = 0, zsum = 0, zss = 0;
    size_t cnt_all = 0;
    for (size_t r = 0; r < p->nruns; r++) {
      const oe_run *run = &p->runs[r];
      double ss = 0;
      size_t cnt = 0;
      for (size_t k = 0; k < run->n; k++) {
        double z = run->z[o][k];
        if (!isfinite(z)) continue;
        double v = p->v[(run->offset + k) * ny + o];
        ss += v * v;
        cnt++;
      }
      /* the explained variance about each run's own mean: the runs may sit
      ** at different trims */
      double zm = 0;
      for (size_t k = 0; k < run->n; k++)
        if (isfinite(run->z[o][k])) zm += run->z[o][k];
      zm = cnt ? zm / (double)cnt : 0;
      for (size_t k = 0; k < run->n; k++)
        if (isfinite(run->z[o][k])) zss += (run->z[o][k] - zm) * (run->z[o][k] - zm);
      ss_all += ss;
      cnt_all += cnt;
      zsum += zm;
      if (cnt == 0) continue;
      /* below the integration's own precision the residual is no sign of a
      ** missed response, whatever the (noise-free) data's noise estimate */
      /* (and below 1e-4 of the output's rms: a noise-free record made by
      ** another integrator at a looser tolerance than the fit's — the 6DOF
      ** test record's RZ fits to 8e-7 rad against a 6e-8 "noise") */
      double rel = 100.0 * p->opt.rtol > 1e-4 ? 100.0 * p->opt.rtol : 1e-4;
      double floor = rel * p->zscale[o];
      double var = ss / (double)cnt;
      double rr = var > floor * floor ? var / p->noise_var[o] : 0.0;
      if (rr > ratio) ratio = rr, worst_run = r, worst_out = o;
    }
    score += ss_all / p->noise_var[o];
    double s2 = cnt_all > n ? ss_all / (double)(cnt_all - n) : ss_all;
    explained += s2 > 0 ? (zss - ss_all) / s2 : HUGE_VAL;
  }
  a->score = score;
  a->ratio = ratio;
  a->explained = explained;
  double Hinv[NMAX * NMAX], cond;
  a->singular = info_inverse(p->H, n, Hinv, &cond);
  for (size_t i = 0; i < n && !a->singular; i++)
    if (!(Hinv[i * n + i] > 0) || !isfinite(Hinv[i * n + i])) a->singular = 1;
  char names[400];
  a->retry = 1;
  if (a->why[0]) return;   /* Ipopt's own reason stands */
  a->retry = 0;
  if (a->singular && ratio <= p->opt.max_noise_ratio) {
    /* at the noise level: the data cannot tell these parameters apart, and
    ** no other start changes that */
    unidentified_names(p, p->H, names, sizeof names);
    set_why(a->brief, sizeof a->brief, "a singular information matrix");
    set_why(a->why, sizeof a->why,
             "the information matrix is singular (the bounds are not finite): %s cannot be "
             "identified from these data", names);
  } else if (ratio > p->opt.max_noise_ratio) {
    a->retry = 1;
    held_names(p, names, sizeof names);
    set_why(a->brief, sizeof a->brief, "residuals %.3g times the noise", ratio);
    char runname[48] = "";
    if (p->nruns > 1)
      snprintf(runname, sizeof runname, " of run %zu%s%s%s", worst_run + 1,
               p->runs[worst_run].model->label[0] ? " (" : "", p->runs[worst_run].model->label,
               p->runs[worst_run].model->label[0] ? ")" : "");
    set_why(a->why, sizeof a->why,
             "the residuals%s are %.3g times the measured noise variance of '%s' (rms %.3g "
             "against %.3g): the model misses the response — a local minimum, or a held "
             "parameter that is wrong (held: %s)",
             runname, ratio, p->runs[worst_run].model->output[worst_out],
             sqrt(ratio * p->noise_var[worst_out]), sqrt(p->noise_var[worst_out]), names);
  } else if (!(explained >= OE_EXPLAINED_MIN_PER_PARAM * (double)n)) {
    a->retry = 1;
    set_why(a->brief, sizeof a->brief, "no more explained than noise");
    set_why(a->why, sizeof a->why,
             "the model explains no more of the record than a fit of noise would (%.3g residual "
             "variances for %zu parameters; at least %.0f per parameter expected): the record "
             "shows no response this model follows",
             explained, n, OE_EXPLAINED_MIN_PER_PARAM);
  }
}

ds_status sid_oe_problem_solve(sid_oe_problem *p, sid_estimate *e, sid_oe_report *rep,
                               ds_error *err) {
  size_t n = p->nfree, ny = p->ny;
  double x[NMAX];
  /* Ipopt is opened on first use (lazy_library.h): say so if it cannot be */
  if (ds_lazy_library_require(&ds_ipopt_library, err)) return ds_error_prefix(err, "output error: ");
  sid_oe_problem_start(p, x);
  p->nhist = 0;
  p->iterations = 0;
  p->interrupted = 0;
  p->cb_failed = 0;
  p->timed_out = 0;
  p->deadline = p->opt.max_seconds > 0 ? thread_seconds() + p->opt.max_seconds : 0;
  /* the first weights from the noise seen in the data, not from the
  ** residuals of the start: a poor start would make R huge and the cost
  ** tiny, and Ipopt's barrier terms would then outweigh the data */
  noise_from_data(p);
  ds_status st;
  if (p->opt.global != SID_OE_GLOBAL_NONE) {
    ds_error e0;
    if (evaluate(p, x, 0, &e0) == DS_EINTERRUPTED) return ds_fail(err, DS_EINTERRUPTED, "output error: interrupted");
    if ((st = global_search(p, x, p->opt.global, rep, err))) {
      if (st == DS_EINTERRUPTED) {
        char vals[200];
        last_values(p, p->have_last ? p->last : x, vals, sizeof vals);
        return ds_fail(err, st, "output error: interrupted by the user during the global search; "
                       "last values: %s", vals);
      }
      return st;
    }
  }
  if (rep) {
    rep->nfree = n;
    memcpy(rep->start, x, n * sizeof *x);
    ds_error e0;
    if (evaluate(p, x, 0, &e0) == DS_OK) rep->start_cost = p->cost;
  }
  /* Up to three local solves. The candidate starts are the one given (or
  ** the global search's) and the one the data suggest (the model's guesses:
  ** initial states from the first samples, stiffness from the frequency,
  ** clipped to the bounds); the one with the lower cost goes first, and when
  ** its solve ends badly the other follows, then a CRS2 global search of the
  ** model's default box. The best trusted end point wins; with none
  ** trusted, the best end point is returned not converged. */
  oe_attempt att[3];
  size_t na = 0;
  memset(att, 0, sizeof att);
  double cand[2][NMAX], ccost[2] = { HUGE_VAL, HUGE_VAL };
  const char *cfrom[2] = { p->opt.global == SID_OE_GLOBAL_NONE ? "the given start"
                                                                : "the global search's start",
                           "the data-derived start" };
  size_t ncand = 1;
  memcpy(cand[0], x, n * sizeof *x);
  int differs = 0;
  for (size_t i = 0; i < n; i++) {
    const oe_free *f = &p->fr[i];
    double v = p->runs[f->run < 0 ? 0 : f->run].model->theta[f->pidx];
    v = v < f->lo ? f->lo : v > f->hi ? f->hi : v;
    cand[1][i] = v;
    differs |= v != x[i];
  }
  int order[2] = { 0, 1 };
  if (p->opt.restart && differs) {
    ncand = 2;
    for (size_t c = 0; c < 2; c++) {
      ds_error ec;
      st = evaluate(p, cand[c], 0, &ec);
      if (st == DS_EINTERRUPTED) return ds_fail(err, st, "output error: interrupted");
      if (st == DS_OK) ccost[c] = p->cost;
    }
    if (ccost[1] < ccost[0]) order[0] = 1, order[1] = 0;
  }
  char started[240] = "";
  if (order[0] == 1)
    set_why(started, sizeof started,
            "started from the data-derived start (cost %.4g) rather than the given one (%s)",
            ccost[1], ccost[0] < HUGE_VAL ? "higher cost" : "its simulation failed");
  for (size_t c = 0; c < ncand; c++) {
    if (c > 0 && (!att[na - 1].retry || p->timed_out)) break;
    memcpy(x, cand[order[c]], n * sizeof *x);
    att[na].from = cfrom[order[c]];
    if ((st = relax_solve(p, x, &att[na], err))) return st;
    assess(p, &att[na]);
    na++;
  }
  /* two local solves from different starts that end at the same point have
  ** found the minimum the model has: a global search would find it again */
  int same = na == 2 && !att[0].failed && !att[1].failed;
  for (size_t i = 0; i < n && same; i++) {
    double sc = fabs(att[0].x[i]) > p->fr[i].scale ? fabs(att[0].x[i]) : p->fr[i].scale;
    same = fabs(att[0].x[i] - att[1].x[i]) <= 1e-3 * sc;
  }
  if (same)
    set_why(started + strlen(started), sizeof started - strlen(started),
            "%sboth starts end at the same point (no global search)", started[0] ? "; " : "");
  if (p->opt.restart && att[na - 1].retry && !p->timed_out && !same &&
      p->opt.global == SID_OE_GLOBAL_NONE) {
    memcpy(x, cand[1], n * sizeof *x);
    noise_from_data(p);
    ds_error eg;
    st = global_search(p, x, SID_OE_GLOBAL_CRS2, rep, &eg);
    if (st == DS_EINTERRUPTED)
      return ds_fail(err, st, "output error: interrupted during the global search");
    if (st == DS_OK) {
      att[na].from = "an NLopt CRS2 global start";
      if ((st = relax_solve(p, x, &att[na], err))) return st;
      assess(p, &att[na]);
      na++;
    }
  }
  /* the best: trusted before untrusted, then the lowest cost under the
  ** measured noise */
  size_t best = 0;
  for (size_t i = 1; i < na; i++) {
    int ti = !att[i].why[0], tb = !att[best].why[0];
    if ((ti && !tb) || (ti == tb && att[i].score < att[best].score)) best = i;
  }
  oe_attempt *A = &att[best];
  if (A->failed) {
    char more[400] = "";
    for (size_t i = 1; i < na; i++)
      append(more, sizeof more, "; from %s: %s", att[i].from, att[i].why);
    return ds_fail(err, DS_ESOLVER, "output error: %s%s", att[0].why, more);
  }
  memcpy(x, A->x, n * sizeof *x);
  memcpy(p->R, A->R, sizeof p->R);
  memcpy(p->W, A->W, sizeof p->W);
  p->cache_state = 0;
  int status = A->status, relax = A->relax;
  int converged = A->converged && !A->why[0];
  char restarts[700] = "";
  if (started[0]) append(restarts, sizeof restarts, "%s", started);
  if (na > 1) {
    if (restarts[0]) append(restarts, sizeof restarts, "; ");
    append(restarts, sizeof restarts, "restarted: from %s: %s", att[0].from, att[0].brief);
    for (size_t i = 1; i < na; i++)
      append(restarts, sizeof restarts, "; from %s: %s", att[i].from,
             att[i].why[0] ? att[i].brief : "a trusted end point");
    append(restarts, sizeof restarts, "; the estimate is the one from %s", A->from);
  }
  if ((st = evaluate(p, x, 1, err))) return st;
  /* uncertainty at the estimate with the final R */
  double M[NMAX * NMAX], Cov[NMAX * NMAX], cond;
  memcpy(M, p->H, n * n * sizeof *M);
  int singular = info_inverse(M, n, Cov, &cond);
  double Mid[NMAX * NMAX], CovC[NMAX * NMAX], T[NMAX * NMAX];
  size_t maxlag = 0;
  size_t arorder = 0;
  if ((st = colour_middle(p, Cov, Mid, &maxlag, &arorder, err))) return st;
  if (p->has_prior)
    for (size_t i = 0; i < n * n; i++) Mid[i] += p->prior_info[i];
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < n; j++) {
      double acc = 0;
      for (size_t k = 0; k < n; k++) acc += Cov[i * n + k] * Mid[k * n + j];
      T[i * n + j] = acc;
    }
  for (size_t i = 0; i < n; i++)
    for (size_t j = 0; j < n; j++) {
      double acc = 0;
      for (size_t k = 0; k < n; k++) acc += T[i * n + k] * Cov[k * n + j];
      CovC[i * n + j] = acc;
    }
  /* the estimate */
  snprintf(e->method, sizeof e->method, "output_error");
  snprintf(e->model, sizeof e->model, "%s", p->runs[0].model->description);
  if (p->nruns > 1) append(e->model, sizeof e->model, "; %zu runs jointly", p->nruns);
  e->nparams = 0;
  free(e->correlation);
  e->correlation = malloc(n * n * sizeof *e->correlation);
  for (size_t i = 0; i < n; i++) {
    sid_param *sp = sid_estimate_add(e, p->fr[i].name);
    if (!sp) break;
    const oe_free *f = &p->fr[i];
    sp->value = x[i];
    double var = Cov[i * n + i];
    sp->crb = var > 0 && !singular ? sqrt(var) : (singular ? INFINITY : 0.0);
    sp->std_error = sp->crb;
    double vc = CovC[i * n + i];
    sp->std_error_colored = vc > 0 && !singular ? sqrt(vc) : sp->crb;
    const ds_dataset *ds = p->runs[f->run < 0 ? 0 : f->run].ds;
    double tv;
    /* truth.<name>, or the facility's key of a renamed parameter (truth.friction.viscous) */
    if (sid_param_truth(ds, p->runs[0].model->param[f->pidx].name, &tv)) sp->truth = tv;
  }
  if (e->correlation)
    for (size_t i = 0; i < n; i++)
      for (size_t j = 0; j < n; j++) {
        double d = sqrt(fabs(Cov[i * n + i] * Cov[j * n + j]));
        e->correlation[i * n + j] = i == j ? 1.0 : (d > 0 ? Cov[i * n + j] / d : NAN);
      }
  size_t nvalid = 0;
  double ss = 0, zm = 0, zss = 0;
  for (size_t r = 0; r < p->nruns; r++) nvalid += p->runs[r].nvalid;
  e->nsamples = nvalid;
  if (ny == 1) {
    for (size_t r = 0; r < p->nruns; r++) {
      const oe_run *run = &p->runs[r];
      for (size_t k = 0; k < run->n; k++)
        if (isfinite(run->z[0][k])) ss += p->v[run->offset + k] * p->v[run->offset + k], zm += run->z[0][k];
    }
    zm /= nvalid ? (double)nvalid : 1.0;
    for (size_t r = 0; r < p->nruns; r++) {
      const oe_run *run = &p->runs[r];
      for (size_t k = 0; k < run->n; k++)
        if (isfinite(run->z[0][k])) zss += (run->z[0][k] - zm) * (run->z[0][k] - zm);
    }
    e->fit_error = nvalid > n ? sqrt(ss / (double)(nvalid - n)) : NAN;
    e->r2 = zss > 0 ? 1.0 - ss / zss : NAN;
  }
  /* a bound that is not a finite positive number is no bound */
  for (size_t i = 0; i < e->nparams && converged; i++)
    if (!(e->param[i].crb > 0) || !isfinite(e->param[i].crb) ||
        !isfinite(e->param[i].std_error_colored)) {
      converged = 0;
      set_why(A->why, sizeof A->why, "the bound of %s is not finite", e->param[i].name);
    }
  e->converged = converged;
  e->iterations = p->iterations;
  e->message[0] = '\0';
  if (converged)
    append(e->message, sizeof e->message, "Ipopt: %s (%d iterations)",
           status == Solve_Succeeded ? "converged" : sid_oe_ipopt_status_string(status),
           p->iterations);
  else if (A->why[0])
    append(e->message, sizeof e->message, "NOT CONVERGED: %s (Ipopt: %s, %d iterations)",
           A->why, sid_oe_ipopt_status_string(status), p->iterations);
  else
    append(e->message, sizeof e->message, "NOT CONVERGED: Ipopt: %s (%d iterations)",
           sid_oe_ipopt_status_string(status), p->iterations);
  if (restarts[0]) append(e->message, sizeof e->message, "; %s", restarts);
  /* identifiability warnings */
  if (singular)
    append(e->message, sizeof e->message,
           "; warning: the information matrix is singular: some parameters cannot be "
           "identified from these data");
  else if (cond > p->opt.warn_condition)
    append(e->message, sizeof e->message,
           "; warning: the information matrix is nearly singular (condition number %.2g)", cond);
  int shown = 0;
  for (size_t i = 0; i < n && e->correlation; i++)
    for (size_t j = 0; j < i; j++) {
      double c = e->correlation[i * n + j];
      if (fabs(c) > p->opt.warn_correlation) {
        if (shown < 3)
          append(e->message, sizeof e->message, "; warning: %s and %s are correlated (r = %.3f)",
                 p->fr[j].name, p->fr[i].name, c);
        shown++;
      }
    }
  if (shown > 3) append(e->message, sizeof e->message, " (and %d more pairs)", shown - 3);
  for (size_t i = 0; i < n; i++)
    if (x[i] == p->fr[i].lo || x[i] == p->fr[i].hi)
      append(e->message, sizeof e->message, "; %s is held on its %s bound %g", p->fr[i].name,
             x[i] == p->fr[i].lo ? "lower" : "upper", x[i]);
  if (rep) {
    rep->solver_status = status;
    snprintf(rep->solver_message, sizeof rep->solver_message, "Ipopt: %s",
             sid_oe_ipopt_status_string(status));
    rep->iterations = p->iterations;
    rep->relaxations = relax;
    rep->simulations = p->simulations;
    free(rep->cost_history);
    rep->cost_history = malloc((p->nhist ? p->nhist : 1) * sizeof *rep->cost_history);
    if (rep->cost_history) memcpy(rep->cost_history, p->history, p->nhist * sizeof *p->history);
    rep->nhistory = rep->cost_history ? p->nhist : 0;
    rep->cost = p->cost;
    rep->ny = ny;
    memcpy(rep->R, p->R, sizeof p->R);
    rep->condition = cond;
    rep->nfree = n;
    memcpy(rep->last, x, n * sizeof *x);
    rep->max_colour_lag = maxlag;
    rep->restarts = (int)na - 1;
    snprintf(rep->restart_message, sizeof rep->restart_message, "%s", restarts);
    rep->noise_ratio = A->ratio;
    rep->colour_ar_order = arorder;
  }
  return DS_OK;
}

ds_status sid_output_error(sid_oe_model *const *models, const ds_dataset *const *data,
                           size_t nruns, const sid_oe_options *opt, sid_estimate *e,
                           sid_oe_report *rep, ds_error *err) {
  sid_oe_problem *p = sid_oe_problem_new(models, data, nruns, opt, err);
  if (!p) return err ? err->status : DS_EINVAL;
  ds_status st = sid_oe_problem_solve(p, e, rep, err);
  sid_oe_problem_free(p);
  return st;
}

/* ------------------------------------------------------------- simulate */

ds_status sid_oe_simulate(const sid_oe_model *m, const double *theta, const double *t, size_t n,
                          const ds_dataset *inputs, double rtol, double atol, double *y,
                          ds_error *err) {
  if (n == 0) return DS_OK;
  oe_run run;
  memset(&run, 0, sizeof run);
  run.model = m;
  run.n = n;
  run.t = t;
  memcpy(run.theta, theta, m->np * sizeof *theta);
  if (m->nu > 0) {
    if (!inputs)
      return ds_fail(err, DS_EINVAL, "simulate: the model needs input channels (%s)", m->input[0]);
    for (size_t j = 0; j < m->nu; j++)
      if (!(run.u[j] = ds_dataset_values(inputs, m->input[j], err))) return err->status;
    if (!(run.ut = ds_dataset_values(inputs, "t", err))) return err->status;
    run.nut = inputs->nsamples;
  }
  oe_integrator it;
  ds_status st = integ_init(&it, m->nx, 0, rtol, atol, SID_OE_DOP853, &run, err);
  if (st) return st;
  st = integ_run(&it, &run, 0, 0, y, NULL, err);
  integ_free(&it);
  return st;
}
