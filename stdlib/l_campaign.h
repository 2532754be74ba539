/*
** l_campaign.h — campaigns as Lua objects (l_campaign.c). Other bindings
** that run studies on the engine (campaign.doe, campaign.sensitivity) build
** a dsl_campaign_spec and run it with dsl_campaign_run into the slot of
** dsl_new_campaign_result, so every study's result has the same
** face: res:summary(), res.Cmq, res:values(), res.inputs, res.failures,
** res:estimates(i), #res. (Or, from Lua, call campaign.monte_carlo with
** `points = { fields = {...}, values = {{...}, ...} }` and `kind = "doe"`.)
*/
#ifndef DSL_L_CAMPAIGN_H
#define DSL_L_CAMPAIGN_H

#include <lua.h>
#include "campaign.h"

#define DSL_CAMPAIGN "dynstab.campaign"
#define DSL_CAMPAIGN_RESULT "dynstab.campaign_result"
#define DSL_CAMPAIGN_SUMMARY "dynstab.campaign_summary"

/* Pushes a result object holding nothing yet and returns its slot, into
** which the result is made (dsl_campaign_run(&spec, &o, slot, &err)): the
** object exists before the result it frees. */
dsl_campaign_result **dsl_new_campaign_result(lua_State *L);
/* The result at idx (a Lua error naming fname otherwise). */
const dsl_campaign_result *dsl_check_campaign_result(lua_State *L, int idx, const char *fname);

#endif
