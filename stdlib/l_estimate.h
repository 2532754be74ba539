/*
** l_estimate.h — the estimate as a Lua object ("dynstab.estimate"): prints as
** a table (value, standard error, truth, error), indexes by parameter name
** (fit.Cmq.value, .std_error, .std_error_colored, .crb, .truth) and by
** regressor name (fit.qhat, fit["alpha:qhat"]); fit.fit_error, fit.r2, ...
*/
#ifndef DSL_L_ESTIMATE_H
#define DSL_L_ESTIMATE_H

#include <lua.h>
#include "estimate.h"

#define DSL_ESTIMATE "dynstab.estimate"

/* Pushes an estimate object holding an empty estimate (sid_estimate_init
** with method) and returns it for the estimator to fill: the object
** exists before the estimate owns anything, so a failed fit or an error in
** Lua afterwards leaves its buffers to __gc, never leaked. */
sid_estimate *dsl_new_estimate(lua_State *L, const char *method);
const sid_estimate *dsl_check_estimate(lua_State *L, int idx, const char *fname);

#endif
