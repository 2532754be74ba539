/*
** estimate.h — the result of every estimator (regression, the forced-
** oscillation methods, output error): named parameters with their value,
** conventional standard error (regression's s²(XᵀX)⁻¹ or output error's
** Cramér–Rao bound), the residual-colour corrected standard error, the truth
** when the data were simulated, and fit statistics. Parameter names are
** aerospace derivative names (Cm0, Cma, Cmq, ...).
*/
#ifndef SID_ESTIMATE_H
#define SID_ESTIMATE_H

#include <stddef.h>
#include "dataset.h"
#include "ds_status.h"

#define SID_NAME_MAX 48
#define SID_MAX_PARAMS 96

typedef struct sid_param {
  char name[SID_NAME_MAX];       /* derivative name: Cmq */
  char regressor[SID_NAME_MAX];  /* regressor it multiplies, when from a formula: qhat */
  double value;
  double std_error;              /* conventional bound (regression s²(XᵀX)⁻¹, or CRB) */
  double std_error_colored;      /* corrected for coloured residuals; NaN if not computed */
  double crb;                    /* Cramér–Rao bound (output error); NaN otherwise */
  double truth;                  /* NaN when unknown */
} sid_param;

typedef struct sid_estimate {
  char method[32];               /* "regression", "integration", "specific_point", "output_error", ... */
  char model[256];               /* formula or model description */
  size_t nparams;
  sid_param param[SID_MAX_PARAMS];
  size_t nsamples;
  double fit_error;              /* standard error of the fit (residual RMS, dof-corrected) */
  double r2;                     /* NaN when not defined */
  double f_statistic, press, pse;/* regression diagnostics; NaN when not computed */
  double *correlation;           /* nparams × nparams row-major, or NULL; owned */
  int converged;                 /* iterative methods; 1 for direct ones */
  int iterations;
  char message[1024];            /* why an iterative method stopped, warnings */
} sid_estimate;

void sid_estimate_init(sid_estimate *e, const char *method);
void sid_estimate_clear(sid_estimate *e);    /* frees correlation */
/* Adds a parameter (NaN-filled uncertainties and truth); NULL when full. */
sid_param *sid_estimate_add(sid_estimate *e, const char *name);
/* By name; a deprecated spelling (sid_param_renamed) finds its parameter. */
sid_param *sid_estimate_find(sid_estimate *e, const char *name);
/* Fills each parameter's truth from the data set's "truth.<name>" metadata
** (for the mechanism, the facility's key: truth.friction.viscous). */
void sid_estimate_set_truth(sid_estimate *e, const ds_dataset *ds);
/* The truth of one parameter, as sid_estimate_set_truth finds it; 0 when
** the data set has none. */
int sid_param_truth(const ds_dataset *ds, const char *name, double *value);

/* One spelling per parameter across estimators, a Lua identifier so that
** fit.friction_viscous works: friction_viscous, friction_coulomb (output
** error's names). The decay envelope and the FTO regression used to say
** friction.viscous / friction.coulomb; those are still accepted for look-ups,
** deprecated. Returns the current name for an old one, NULL otherwise. */
const char *sid_param_renamed(const char *old_name);

#endif
