/*
** test_plot_lazy.c — plot.time on a free flight whose channels are still
** pending (dataset.h, lazy channels) computes the channels it draws and
** their group, not the rest (stdlib/l_plot.c reads a data set's channel
** through dsl_test_dataset_channel), and the values it draws and those
** read afterwards are the bits of a flight read directly. A plot that
** completed the data set (dsl_test_dataset, as before) fails the counts.
*/
#include <lauxlib.h>
#include <lualib.h>
#include <string.h>

#include "l_data.h"
#include "stdlib_registry.h"
#include "unit.h"

/* pending(ds): how many of the data set's channels are pending;
** pending(ds, name): whether that one is. */
static int l_pending(lua_State *L) {
  const ds_dataset *ds = dsl_test_dataset_as_is(L, 1);
  if (!ds) return luaL_error(L, "pending: not a data set");
  if (lua_isstring(L, 2)) {
    const ds_channel *c = ds_dataset_find(ds, lua_tostring(L, 2));
    if (!c) return luaL_error(L, "pending: no channel '%s'", lua_tostring(L, 2));
    lua_pushboolean(L, c->values == NULL);
    return 1;
  }
  lua_Integer n = 0;
  for (size_t i = 0; i < ds->nchannels; i++) n += ds->channels[i].values == NULL;
  lua_pushinteger(L, n);
  return 1;
}

int main(void) {
  lua_State *L = luaL_newstate();
  luaL_openlibs(L);
  CHECK(dsl_open_all(L) == LUA_OK);
  lua_register(L, "pending", l_pending);
  const char *chunk =
    "local capsule = model.body { name = 'c', diameter = 8*inch, mass = 0.953*kg,\n"
    "  inertia = { Ixx = 2.9e-3, Iyy = 2.2e-3, Izz = 2.2e-3 }, cg = { -0.30*8*inch, 0, 0 } }\n"
    "local truth = aero.linear { CA = 1.05, CNa = -0.1, Cma = -0.17, Cmq = -0.025, Cnb = 0.17, Cnr = -0.025 }\n"
    "local function fly() return sim.free_flight { body = capsule, aero = truth,\n"
    "  initial = { position = { 0, 0, -100 }, velocity = { 30, 1, 0 }, attitude = { 0, 5*deg, 0 }, rates = { 0, 0.1, 0 } },\n"
    "  duration = 1*sec, sample_rate = 200*Hz } end\n"
    "local ds = fly()\n"
    "local names = ds:channels()\n"
    "assert(#names == 34 and pending(ds) == 33, pending(ds))\n"
    "-- a state: that channel alone\n"
    "local svg = plot.time(ds, 'q'):svg()\n"
    "assert(#svg > 1000)\n"
    "assert(pending(ds) == 32 and not pending(ds, 'q') and pending(ds, 'p'), pending(ds))\n"
    "-- an Euler angle: the three\n"
    "plot.time(ds, { 'theta' }, { units = { theta = 'deg' } })\n"
    "assert(pending(ds) == 29 and not pending(ds, 'phi') and pending(ds, 'alpha'), pending(ds))\n"
    "-- a channel of the equations of motion: its group (alpha .. Cn, 21), in a second panel\n"
    "plot.time(ds, 'x', { panel2 = { 'Cm' } })\n"
    "assert(pending(ds) == 7 and not pending(ds, 'alpha') and pending(ds, 'y'), pending(ds))\n"
    "-- the values: those of a flight read at once\n"
    "local ref = fly():copy()\n"
    "for _, n in ipairs(names) do\n"
    "  local a, b = ds[n], ref[n]\n"
    "  for i = 1, #b do assert(a[i] == b[i] or (a[i] ~= a[i] and b[i] ~= b[i]), n) end\n"
    "end\n"
    "assert(pending(ds) == 0)\n"
    "-- a table of arrays still plots\n"
    "plot.time({ t = { 0, 1, 2 }, y = { 1, 3, 2 } }, 'y')\n"
    "local ok, err = pcall(plot.time, fly(), 'nope')\n"
    "assert(not ok and err:find('nope', 1, true), err)\n";
  int rc = luaL_dostring(L, chunk);
  if (rc != LUA_OK) fprintf(stderr, "%s\n", lua_tostring(L, -1));
  CHECK(rc == LUA_OK);
  lua_close(L);
  return unit_done();
}
