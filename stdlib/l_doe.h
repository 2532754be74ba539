/*
** l_doe.h — the design of experiments as a Lua object, for other bindings
** (campaign.doe reads the design a script passes it): push a design the
** binding owns from then on, or check an argument is one and borrow it.
*/
#ifndef DSL_L_DOE_H
#define DSL_L_DOE_H

#include <lua.h>

#include "doe.h"

#define DSL_DESIGN "dynstab.design"
#define DSL_DOE_FIT "dynstab.doe_fit"

/* The design at idx (raises naming fname otherwise); owned by the object. */
doe_design *dsl_check_design(lua_State *L, int idx, const char *fname);
doe_design *dsl_test_design(lua_State *L, int idx);

#endif
