/*
** stepwise.h — stepwise regression (Morelli's, as in SIDPAC's swr): picks
** the regressors of a model from the candidate terms of a formula.
**
** Start from the intercept alone (when the formula has one). Each step:
**  forward  — of the candidates not in the model, the one whose partial F
**             (θ_j² / var θ_j once added) is largest enters if that F
**             exceeds f_in and the predicted squared error
**             PSE = SSE/N + σ²_max p/N goes down;
**  backward — of the terms in the model, the one with the smallest partial
**             F leaves if that F is below f_out.
** It stops when neither happens: at the PSE minimum, with every term
** significant. σ²_max is the response's variance about its mean (the
** residual variance of the constant model). The trace of every step is
** returned as text for the caller to print.
*/
#ifndef SID_STEPWISE_H
#define SID_STEPWISE_H

#include <stddef.h>
#include "dataset.h"
#include "ds_status.h"
#include "estimate.h"
#include "regression.h"

typedef struct sid_stepwise_options {
  double f_in;                  /* partial F to enter (default 4) */
  double f_out;                 /* partial F to stay (default 4) */
  sid_regression_options reg;   /* for the final fit (colour correction etc.) */
} sid_stepwise_options;

void sid_stepwise_defaults(sid_stepwise_options *o);

/* Selects terms of `formula` (the candidate pool) on the stacked runs and
** fits the selected model into e (e->model is the selected formula).
** *trace (may be NULL) gets a malloc'ed text of the steps; free it. */
ds_status sid_stepwise(const ds_dataset *const *runs, size_t nruns, const char *formula,
                       const sid_stepwise_options *opt, sid_estimate *e, char **trace, ds_error *err);

#endif
