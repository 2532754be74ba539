/*
** output_error.h — maximum-likelihood output-error estimation: the
** parameters of a facility's dynamic model (oe_model.h) that make its
** simulated outputs match the measured channels of one or several runs.
**
**   J(θ) = ½ Σ_runs Σ_k v_kᵀ R⁻¹ v_k  [+ ½ (θ − θp)ᵀ P⁻¹ (θ − θp)],   v = z − y(θ)
**
** R (the output-noise covariance) is estimated by relaxation: minimise J at
** fixed R, set R to the residual covariance, repeat. Output gradients come
** from forward sensitivities (integrated with the states by DOP853, or by
** CVODES for a stiff model); Ipopt minimises J with the exact
** gradient and the Gauss–Newton Hessian Σ JₖᵀR⁻¹Jₖ (+ P⁻¹); an optional
** NLopt global search (CRS2 or multistart) supplies Ipopt's start. Results:
** Cramér–Rao bounds, the residual-colour corrected bounds (Morelli & Klein),
** the correlation matrix, identifiability warnings and a convergence report.
** docs/output_error.md has the equations.
**
** Every run has its own model instance (its own conditions) and data set;
** global parameters (aerodynamics, friction) are shared, per-run parameters
** (initial states, biases) get one copy per run, named "alpha0_run2" in a
** joint fit (plain "alpha0" when there is one run). Settings given for a
** plain per-run name apply to every run's copy.
**
** Plain C, reentrant: all state lives in the fit's workspace, allocated once
** per fit; the simulation loop does not allocate. Polls ds_interrupt_pending().
** Fits may run in several threads at once: Ipopt 3.11 with MUMPS is not
** reentrant, so Ipopt's own code runs under one process-wide lock, released
** in the callbacks (the simulations run in parallel; output_error.c).
*/
#ifndef SID_OUTPUT_ERROR_H
#define SID_OUTPUT_ERROR_H

#include <stddef.h>
#include "dataset.h"
#include "ds_status.h"
#include "estimate.h"
#include "method.h"
#include "oe_model.h"

typedef enum sid_oe_noise { SID_OE_NOISE_DIAGONAL, SID_OE_NOISE_FULL } sid_oe_noise;
typedef enum sid_oe_global { SID_OE_GLOBAL_NONE, SID_OE_GLOBAL_CRS2, SID_OE_GLOBAL_MULTISTART } sid_oe_global;
typedef enum sid_oe_gradient { SID_OE_SENSITIVITIES, SID_OE_FINITE_DIFFERENCE } sid_oe_gradient;
/* The integrator of the simulations and their sensitivities: DOP853 (the
** default: the explicit 8th-order Runge–Kutta of dop853.h on the states and
** sensitivities together, for the small non-stiff models of the rigs) or
** CVODES (Adams–Moulton with Newton on the analytic Jacobian and
** simultaneous corrected sensitivities, for a model that is stiff). A
** DOP853 simulation that reaches its step limit (the sign of stiffness) is
** repeated with CVODES. */
typedef enum sid_oe_integrator { SID_OE_DOP853, SID_OE_CVODES } sid_oe_integrator;

/* What the user says about one parameter, by name. NaN / ±inf mean "not given". */
typedef struct sid_oe_setting {
  char name[SID_NAME_MAX];
  double start;
  double lo, hi;
  double fix;
  double prior_mean;       /* with prior_sigma: an independent prior; see also prior_cov */
  double prior_sigma;
} sid_oe_setting;

typedef struct sid_oe_options {
  /* Free parameters by name; none given → the model's default free set. */
  size_t nestimate;
  char estimate[SID_MAX_PARAMS][SID_NAME_MAX];
  size_t nsettings;
  sid_oe_setting setting[SID_MAX_PARAMS];
  /* A full prior covariance over the parameters that have a prior_mean, in
  ** the order of their settings (nprior_cov × nprior_cov, row-major); NULL:
  ** independent priors with prior_sigma. Borrowed, not owned. */
  const double *prior_cov;
  size_t nprior_cov;
  sid_oe_noise noise_cov;          /* R diagonal (default) or full */
  sid_oe_global global;            /* global start before Ipopt */
  int global_max_evaluations;      /* cost evaluations of the global search; 0: automatic */
  unsigned global_seed;
  sid_oe_gradient gradient;        /* sensitivities; finite differences only for comparison */
  int max_iterations;              /* Ipopt iterations per relaxation step (default 100) */
  int max_relaxations;             /* outer R updates (default 10) */
  double tol;                      /* Ipopt's tolerance (default 1e-10) */
  double rtol, atol;               /* integration tolerances (default 1e-7, 1e-10) */
  sid_oe_integrator integrator;    /* DOP853 (default) or CVODES */
  double warn_correlation;         /* 0.95 */
  double warn_condition;           /* 1e8: condition number of the scaled information matrix */
  double max_seconds;              /* CPU time of the fitting thread for the whole fit, restarts
                                      included (default 60; 0: no limit): past it the fit ends
                                      with converged = 0, says so, and returns the lowest-cost
                                      point the solve evaluated. Looked at inside the
                                      simulations too (every 64 samples and 1024 right-hand
                                      sides), so it holds to within one simulation at that
                                      point. CPU, not wall-clock: a loaded machine waits longer */
  double max_noise_ratio;          /* a residual variance above this many times the measured
                                      noise variance (any run and output) is a missed response:
                                      converged = 0 (default 100). A model without process noise
                                      fitted to a record with it (sid.free_flight_oe: gust-driven
                                      drift) sets it higher and judges its fit otherwise */
  int restart;                     /* 1 (default): a local solve that ends badly is restarted
                                      from the data-derived start, then from an NLopt CRS2 start
                                      in the model's default box */
} sid_oe_options;

void sid_oe_options_init(sid_oe_options *o);
/* The setting for `name`, added (all unset) when absent; NULL when full. */
sid_oe_setting *sid_oe_options_setting(sid_oe_options *o, const char *name);
/* Appends a free parameter; DS_EINVAL when the list is full. */
ds_status sid_oe_options_estimate(sid_oe_options *o, const char *name, ds_error *err);

/* The convergence report that goes with an estimate. */
typedef struct sid_oe_report {
  int solver_status;               /* Ipopt's ApplicationReturnStatus of the last solve */
  char solver_message[160];        /* that status in words */
  int iterations;                  /* Ipopt iterations, all relaxation steps */
  int relaxations;                 /* Ipopt solves (R updates + 1) */
  int simulations;                 /* model simulations (with or without sensitivities) */
  size_t nhistory;                 /* cost after each Ipopt iteration, in order */
  double *cost_history;            /* owned */
  double cost;                     /* final J (data part + prior) */
  double start_cost;               /* J at the start handed to Ipopt */
  size_t ny;
  double R[SID_OE_MAX_IO * SID_OE_MAX_IO]; /* final noise covariance, ny × ny */
  double condition;                /* of the correlation-scaled information matrix */
  int global_evaluations;          /* cost evaluations of the global search */
  double global_cost;              /* best cost the global search found (NaN if none) */
  char global_message[128];
  size_t nfree;
  double start[SID_MAX_PARAMS];    /* the point handed to Ipopt */
  double last[SID_MAX_PARAMS];     /* the last point (also on failure) */
  size_t max_colour_lag;           /* lags of the cross-output correlations in the colour correction */
  size_t colour_ar_order;          /* highest order of the residual autoregressions (0: white) */
  int restarts;                    /* local solves after the first (0, 1 or 2) */
  char restart_message[700];       /* why, from where, and which end point won; "" without */
  double noise_ratio;              /* largest residual variance / measured noise variance
                                      (per run and output) at the estimate */
} sid_oe_report;

void sid_oe_report_init(sid_oe_report *r);
void sid_oe_report_free(sid_oe_report *r);

/* Fits `nruns` runs jointly: models[i] describes data[i] (both borrowed).
** On DS_OK, e (initialised by the caller with sid_estimate_init) holds the
** parameters, CRBs, corrected bounds, correlation, truth and a message with
** the stop reason and the identifiability warnings; e->converged says
** whether Ipopt converged (a fit that stopped at the iteration limit is still
** returned, with converged = 0). rep may be NULL. Fails with DS_EINTERRUPTED
** on Ctrl-C and DS_ESOLVER when the solver cannot produce an estimate; the
** message then says why in words and gives the last parameter values. */
ds_status sid_output_error(sid_oe_model *const *models, const ds_dataset *const *data,
                           size_t nruns, const sid_oe_options *opt, sid_estimate *e,
                           sid_oe_report *rep, ds_error *err);

/* ------------------------------------------------------------ lower level
** The problem object behind sid_output_error, for tests and tools: the
** simulated outputs and their exact parameter gradients at a point. */
typedef struct sid_oe_problem sid_oe_problem;

sid_oe_problem *sid_oe_problem_new(sid_oe_model *const *models, const ds_dataset *const *data,
                                   size_t nruns, const sid_oe_options *opt, ds_error *err);
void sid_oe_problem_free(sid_oe_problem *p);
size_t sid_oe_problem_nfree(const sid_oe_problem *p);
const char *sid_oe_problem_name(const sid_oe_problem *p, size_t i);
/* Total samples × outputs over all runs (the length of y). */
size_t sid_oe_problem_noutputs(const sid_oe_problem *p);
/* The start point (user start, or the model's defaults). */
void sid_oe_problem_start(const sid_oe_problem *p, double *theta);
/* Simulated outputs y (noutputs) at theta and, when dy is not NULL, their
** gradients dy (noutputs × nfree, row-major) from the sensitivities. */
ds_status sid_oe_problem_outputs(sid_oe_problem *p, const double *theta, double *y, double *dy,
                                 ds_error *err);
/* Cost J at theta (with the current R; R starts as the residual covariance
** at the start point). */
ds_status sid_oe_problem_cost(sid_oe_problem *p, const double *theta, double *cost, ds_error *err);
ds_status sid_oe_problem_solve(sid_oe_problem *p, sid_estimate *e, sid_oe_report *rep,
                               ds_error *err);

/* Simulates one model at its full parameter vector theta (np values) at the
** times t[0..n-1] (inputs from `inputs`, which may be NULL for a model with
** none) into y (n × ny). For generating data and for residual plots. */
ds_status sid_oe_simulate(const sid_oe_model *m, const double *theta, const double *t, size_t n,
                          const ds_dataset *inputs, double rtol, double atol, double *y,
                          ds_error *err);

/* ---------------------------------------------------------- campaign spec
** sid.method.output_error{...}: the options and the model kind as plain
** data; each run builds its models from its data set (with the wind-off
** tare run when `tare` says so: < 0 when the data set has one). */
sid_method *sid_method_output_error_new(const char *kind, int tare, const sid_oe_options *opt,
                                        ds_error *err);

/* Ipopt's ApplicationReturnStatus in words. */
const char *sid_oe_ipopt_status_string(int status);

#endif
