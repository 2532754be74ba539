/*
** l_data.h — the data set as a Lua object (class "dynstab.dataset") and its
** channel views ("dynstab.channel"). Every binding that produces or consumes
** a data set goes through these two functions.
*/
#ifndef DSL_L_DATA_H
#define DSL_L_DATA_H

#include <lua.h>
#include "dataset.h"

#define DSL_DATASET "dynstab.dataset"
#define DSL_CHANNEL "dynstab.channel"

/* Pushes a data set object holding nothing yet and returns its slot: the
** data set is made into it (ds_facility_run(f, &rq, dsl_new_dataset(L),
** &err)), so the object exists before the resource and an error in
** between (a failed run, out of memory in Lua) leaves nothing leaked; the
** object frees what the slot holds. */
ds_dataset **dsl_new_dataset(lua_State *L);
/* Tells Lua's collector about the memory of a data set a binding has just
** filled (its channels are C memory the collector does not see): the
** collector advances as if the script had allocated that much, so a loop
** of simulations frees the data sets it no longer holds instead of each
** one taking fresh pages (a 10 s, 1 kHz free flight is 2.7 MB; without
** this, 30 flights grew the process by 80 MB, ~700 page faults a flight). */
void dsl_dataset_account(lua_State *L, const ds_dataset *ds);
/* The data set at argument idx, or a Lua error naming fname. */
ds_dataset *dsl_check_dataset(lua_State *L, int idx, const char *fname);
/* Same, NULL when the value is not a data set. */
ds_dataset *dsl_test_dataset(lua_State *L, int idx);
/* The data set at idx as it stands, its pending channels (values NULL)
** left pending, NULL when not a data set: for code that reads names,
** units or metadata only (and tests of what is pending). */
const ds_dataset *dsl_test_dataset_as_is(lua_State *L, int idx);
/* Channel `name` of the data set at idx with its values, computed now if
** it was pending (with its group only: the rest stay pending); NULL when
** the value is not a data set or has no such channel. For a binding that
** reads a few channels by name (plot), where dsl_test_dataset would
** compute all of them. *nsamples gets the data set's sample count. */
const ds_channel *dsl_test_dataset_channel(lua_State *L, int idx, const char *name, const char *fname,
                                           size_t *nsamples);

#endif
