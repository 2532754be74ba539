/*
** l_method.h — estimator specs as Lua objects ("dynstab.method"):
** sid.method.regression(formula), sid.method.integration(), ... Campaigns
** take them in their `estimator` / `estimators` fields; m:apply(ds) runs one
** on a data set and returns an estimate.
*/
#ifndef DSL_L_METHOD_H
#define DSL_L_METHOD_H

#include <lua.h>
#include "method.h"

#define DSL_METHOD "dynstab.method"

/* Pushes an estimator object holding nothing yet and returns its slot,
** into which the spec is made (*dsl_new_method(L) = sid_method_..._new()):
** the object exists before the spec, which it destroys. */
sid_method **dsl_new_method(lua_State *L);
const sid_method *dsl_check_method(lua_State *L, int idx, const char *fname, const char *what);
/* The spec at idx, or NULL when the value is not an estimator. */
const sid_method *dsl_test_method(lua_State *L, int idx);

#endif
