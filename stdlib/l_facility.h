/*
** l_facility.h — test techniques as Lua objects ("dynstab.facility"). Each
** technique's constructor (facility.tdt_fo{...}, facility.vst{...}) builds a
** C spec (facilities/core/facility.h) and pushes it with dsl_push_facility; the
** class provides the rest: f:run{ body, aero, seed }, fields by name
** (f.frequency), f:with{ frequency = 3*Hz } (a modified copy), printing.
*/
#ifndef DSL_L_FACILITY_H
#define DSL_L_FACILITY_H

#include <lua.h>
#include "facility.h"

#define DSL_FACILITY "dynstab.facility"

/* Pushes an object owning f (destroyed with the object). */
void dsl_push_facility(lua_State *L, ds_facility *f);
const ds_facility *dsl_check_facility(lua_State *L, int idx, const char *fname, const char *what);

#endif
