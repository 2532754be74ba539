/*
** integrator.h — the CVODES wrapper every simulation integrates through.
**
** Adams–Moulton with fixed-point iteration by default (the 6DOF problems
** are not stiff, and no Jacobian is needed), BDF with Newton and a dense
** direct solver as an option. Outputs at uniformly spaced sample times come
** from CVODES's own interpolating polynomial: CVODES steps in CV_ONE_STEP
** mode and after each step the wrapper builds one polynomial for the step
** (a quintic Hermite from two CVodeGetDky calls, or CVODES's own Taylor
** coefficients) and evaluates every sample inside the step from it — far
** cheaper than one CVodeGetDky per sample, which costs more than a step
** (bench/bench_free_flight.c measures all three).
**
** DS_ODE_DOP853 selects an explicit Runge–Kutta method instead
** (Dormand–Prince 8(5,3) with 7th-order dense output, dop853.h): far less
** overhead per step than Adams on the smooth, non-stiff 6DOF problems, with
** the same samples-from-dense-output, root and reuse contract.
**
** Root functions end the integration (the model leaves the test volume,
** hits a stop); the result says which root and when. The solver memory is
** created once and reused across runs (CVodeReInit); nothing is allocated
** while stepping. Every SUNDIALS return value goes through one translator
** into a sentence a person understands.
*/
#ifndef DS_INTEGRATOR_H
#define DS_INTEGRATOR_H

#include <stddef.h>

#include "ds_status.h"

/* ADAMS (default) and BDF are CVODES's; DOP853 is the explicit 8th-order
** Runge–Kutta method of dop853.h. */
typedef enum ds_ode_method { DS_ODE_ADAMS = 0, DS_ODE_BDF = 1, DS_ODE_DOP853 = 2 } ds_ode_method;
/* How samples are taken from the steps (bench/bench_free_flight.c compares):
** HERMITE (default) — a quintic Hermite polynomial on each step from y, y', y''
**   at both ends (y'' and y' by two CVodeGetDky calls per step): error
**   ~(ωh)⁶/46080, below the solver's own local error at the orders Adams uses;
** TAYLOR — CVODES's own Nordsieck interpolant, its q+1 Taylor coefficients
**   taken once per step and evaluated by Horner's rule for every sample;
** DKY — one CVodeGetDky call per sample (the reference; slowest). */
typedef enum ds_ode_output { DS_OUTPUT_HERMITE = 0, DS_OUTPUT_TAYLOR = 1, DS_OUTPUT_DKY = 2 } ds_ode_output;

/* Right-hand side: returns 0 on success; < 0 an unrecoverable failure (the
** callback records why in the ds_error it was given through its context and
** the integrator reports that message). Never longjmp out of it. */
typedef int (*ds_ode_rhs_fn)(double t, const double *y, double *ydot, void *ctx);
/* Root functions g[0..nroots-1]; a sign change of any ends the run. */
typedef int (*ds_ode_root_fn)(double t, const double *y, double *g, void *ctx);

typedef struct ds_ode_options {
  ds_ode_method method;   /* default Adams */
  double rtol;            /* default 1e-8 */
  double atol;            /* default 1e-10 (scalar, all states) */
  const double *atol_vec; /* per-state absolute tolerances, or NULL */
  double max_step;        /* s; 0 = unlimited */
  double initial_step;    /* s; 0 = CVODES's estimate */
  long max_steps;         /* total steps for one run; default 10,000,000 */
  int max_order;          /* 0: the method's default (see integrator.c); CVODES only */
  ds_ode_output output;   /* HERMITE (default), TAYLOR or DKY; CVODES only (DOP853 has its own interpolant) */
  double fixed_step;      /* s; > 0: DOP853 with this constant step and no error control (order studies,
                             fixed-rate runs); CVODES methods reject it */
  int newton;             /* 1: Newton iteration on a dense difference-quotient Jacobian under Adams too
                             (a stiff mechanism); 0: fixed point. BDF always uses Newton */
} ds_ode_options;

void ds_ode_options_default(ds_ode_options *o);

typedef struct ds_ode_result {
  size_t nsamples;        /* samples written (fewer than asked when a root ended the run) */
  int root;               /* index of the root function that fired, or −1 */
  double t_end;           /* time reached (the root time when root >= 0) */
  long steps, rhs_evals;
  long error_test_failures, convergence_failures;   /* DOP853: rejected steps, 0 */
  int last_order;                                  /* DOP853: 8 */
  int solver_failed;      /* ds_integrate_at: the run ended in a CVODES failure; t_end is the time CVODES
                             reached and ds_integrator_state() the state there */
  int step_failure;       /* ... because CVODES could not take a step (too much work, the error test or the
                             corrector failed repeatedly), not a bad input or a failed right-hand side */
} ds_ode_result;

typedef struct ds_integrator ds_integrator;

/* An integrator for n states with nroots root functions (0: none). */
ds_status ds_integrator_new(size_t n, int nroots, ds_integrator **out, ds_error *err);
void ds_integrator_free(ds_integrator *it);

/* Integrates from (t0, y0) and writes the state at t0 + k dt, k = 0 ..
** nsamples−1, into out[k*n .. k*n+n−1]. rhs_err is the ds_error the rhs
** callback fills on failure (may be NULL); its message is reported when the
** rhs fails. The first run initialises CVODES, later runs reinitialise the
** same memory (the method can change between runs); DOP853 runs reuse a
** workspace made with the integrator. */
ds_status ds_integrate(ds_integrator *it, const ds_ode_options *opt, ds_ode_rhs_fn rhs, ds_ode_root_fn roots,
                       void *ctx, double t0, const double *y0, double dt, size_t nsamples, double *out,
                       const ds_error *rhs_err, ds_ode_result *res, ds_error *err);

/* Integrates from (t0, y0) to each of the nt non-decreasing times[k] >= t0
** and writes the state there into out[k*n .. k*n+n−1]: CVODES (Adams or BDF)
** in CV_NORMAL mode, which steps past each time and interpolates, with no
** stop time — for output times that are not a uniform grid from t0 (one
** shooting period, a period's quadrature points) and for the TDT rigs,
** whose records were made this way (tdt_rig.h). opt->max_steps is the limit
** for each output interval (CVODES's mxstep); no roots. A right-hand side
** failure reports rhs_err's message; a CVODES failure the translator's
** sentence and CVODES's own words, with res->solver_failed set (the caller
** may add what the state says about the cause). The memory is shared with
** ds_integrate and recreated when the method or the mode changes. */
ds_status ds_integrate_at(ds_integrator *it, const ds_ode_options *opt, ds_ode_rhs_fn rhs, void *ctx, double t0,
                          const double *y0, const double *times, size_t nt, double *out, const ds_error *rhs_err,
                          ds_ode_result *res, ds_error *err);

/* The integrator's state vector (n values): after a failed ds_integrate_at,
** the state at res->t_end (NAN where CVODES could not give it). */
const double *ds_integrator_state(const ds_integrator *it);

/* The translator: DS_OK for a non-negative flag, otherwise fills err with
** "CVODES: <what went wrong> at t=<t> s; <likely cause>". */
ds_status ds_cvode_check(int flag, const char *call, double t, ds_error *err);

/* CVODES's own words for its last error, kept for the ds_error instead of
** printed on stderr: CVodeSetErrHandlerFn(mem, ds_cvode_keep_message, buf)
** with buf a char[DS_CVODE_MESSAGE_MAX] (warnings are not kept). Every
** CVODES user in the tree (this layer, output error's sensitivity path)
** sets it. */
#define DS_CVODE_MESSAGE_MAX 256
void ds_cvode_keep_message(int code, const char *module, const char *function, char *msg, void *buf);

/* ds_cvode_check, then "; CVODES: <words>" when the handler kept some. */
ds_status ds_cvode_check_words(int flag, const char *call, double t, const char *words, ds_error *err);

#endif
