/*
** l_facility.h — test techniques as Lua objects ("dynstab.facility"). Each
** technique's constructor (facility.tdt_fo{...}, facility.vst{...}) builds a
** C spec (facilities/core/facility.h) through dsl_facility_construct; the
** class provides the rest: f:run{ body, aero, seed }, fields by name
** (f.frequency), f:with{ frequency = 3*Hz } (a modified copy), printing.
*/
#ifndef DSL_L_FACILITY_H
#define DSL_L_FACILITY_H

#include <lua.h>
#include "facility.h"

#define DSL_FACILITY "dynstab.facility"

/* Builds the facility `ops` (which has a field declaration) from the
** table at argument 1, pushes it and returns the spec: every declared field
** read in its unit and checked against its declaration, unknown names
** (nested ones too) refused with a suggestion, `noise` taken as a noise set.
** `extra_fields` (NULL-ended, may be NULL) are further top-level names the
** facility reads itself in `extra` (may be NULL), called before the final
** ds_facility_check. Errors name `fname` and the field. */
ds_facility *dsl_facility_construct(lua_State *L, const ds_facility_ops *ops, const char *fname,
                                    const char *const *extra_fields,
                                    void (*extra)(lua_State *L, ds_facility *f, const char *fname));

/* Makes a declared technique known to facility.list/declaration/
** field_table and help() (its binding's open function calls this). */
void dsl_register_facility(lua_State *L, const ds_facility_ops *ops);

/* Plausibility warnings (dsl_warning) of running f with b: the facility's
** ops->plausibility (Mach, Reynolds number, reduced frequency), and of a
** body alone (its density: a diameter or mass in the wrong unit). */
void dsl_facility_warn(lua_State *L, const ds_facility *f, const ds_body *b, const char *fname);
void dsl_body_warn(lua_State *L, const ds_body *b, const char *fname);

const ds_facility *dsl_check_facility(lua_State *L, int idx, const char *fname, const char *what);

#endif
