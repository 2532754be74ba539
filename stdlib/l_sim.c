/*
** l_sim.c — Lua binding of the low-level free flight (free_flight.h):
** sim.free_flight{ body, aero, air, gravity, gravity_direction, wind,
** initial = { position, velocity, attitude = {phi, theta, psi}, rates =
** {p, q, r} }, duration, sample_rate, rtol, atol, method, turbulence, seed,
** volume, channels } → data set.
*/
#include <lauxlib.h>
#include <math.h>
#include <string.h>

#include "argcheck.h"
#include "free_flight.h"
#include "l_air.h"
#include "l_data.h"
#include "l_model.h"
#include "names.h"

/* A 3-vector field given as {a, b, c} or by name ({phi = .., theta = ..});
** missing components are 0. */
static void get_vec3(lua_State *L, const char *fname, const char *field, const char *const names[3],
                     const char *unit, double out[3]) {
  out[0] = out[1] = out[2] = 0;
  if (!dsl_has_field(L, 1, field)) return;
  int t = dsl_push_field(L, 1, field);               /* v */
  if (t != LUA_TTABLE) dsl_error(L, fname, "field '%s' must be a table {%s, %s, %s}", field, names[0], names[1], names[2]);
  const char *known[4] = { names[0], names[1], names[2], NULL };
  int positional = lua_rawlen(L, -1) > 0;
  if (!positional) dsl_check_known_fields(L, -1, fname, known);
  lua_pop(L, 1);                                     /* (empty) */
  char path[128];
  for (int i = 0; i < 3; i++) {
    if (positional) snprintf(path, sizeof path, "%s.%d", field, i + 1);
    else snprintf(path, sizeof path, "%s.%s", field, names[i]);
    if (positional) {
      dsl_push_field(L, 1, field);                   /* v */
      lua_geti(L, -1, i + 1);                        /* v x */
      int isnum = 0;
      double v = lua_tonumberx(L, -1, &isnum);
      if (!isnum && !lua_isnil(L, -1))
        dsl_error(L, fname, "field '%s' element %d must be a number (got %s)", field, i + 1, luaL_typename(L, -1));
      if (isnum && !isfinite(v)) dsl_error(L, fname, "field '%s' element %d must be finite", field, i + 1);
      out[i] = isnum ? v : 0;
      lua_pop(L, 2);                                 /* (empty) */
    } else {
      out[i] = dsl_get_number(L, 1, fname, path, 0, 0, unit);
    }
  }
}

/* channels = { "t", "theta", "q", ... }: the channels to compute, as bits
** of ds_free_flight_channel_bit. A name that is not a channel is refused
** with the nearest one. */
static void get_channels(lua_State *L, const char *fname, int turbulence, uint64_t *mask) {
  if (dsl_push_field(L, 1, "channels") != LUA_TTABLE) /* list */
    dsl_error(L, fname, "field 'channels' must be a list of channel names, e.g. { \"theta\", \"q\", \"Cm\" }");
  lua_Integer n = (lua_Integer)lua_rawlen(L, -1);
  if (n == 0) dsl_error(L, fname, "field 'channels' must name at least one channel");
  *mask = 0;
  for (lua_Integer i = 1; i <= n; i++) {
    if (lua_rawgeti(L, -1, i) != LUA_TSTRING)       /* list name */
      dsl_error(L, fname, "field 'channels' element %d must be a channel name (got %s)", (int)i, luaL_typename(L, -1));
    const char *name = lua_tostring(L, -1);
    uint64_t bit = ds_free_flight_channel_bit(name);
    if (!bit) {
      const char *near = ds_nearest_name(name, ds_free_flight_channel_names, (size_t)-1);
      if (near) dsl_error(L, fname, "field 'channels': no channel '%s' (did you mean '%s'?)", name, near);
      dsl_error(L, fname, "field 'channels': no channel '%s' (help(sim.free_flight) lists them)", name);
    }
    if (!turbulence && (bit & ds_free_flight_channel_bit("ug") || bit & ds_free_flight_channel_bit("vg") ||
                        bit & ds_free_flight_channel_bit("wg")))
      dsl_error(L, fname, "field 'channels': '%s' is a gust channel, written only with turbulence", name);
    *mask |= bit;
    lua_pop(L, 1);                                   /* list */
  }
  lua_pop(L, 1);                                     /* (empty) */
}

static int l_sim_free_flight(lua_State *L) {
  static const char *fname = "sim.free_flight";
  static const char *const known[] = { "body", "aero", "air", "altitude", "gravity", "gravity_direction", "wind", "initial", "duration",
                                       "sample_rate", "rtol", "atol", "method", "max_step", "turbulence",
                                       "seed", "run", "volume", "channels", NULL };
  static const char *const known_initial[] = { "position", "velocity", "attitude", "rates", NULL };
  static const char *const known_turb[] = { "intensity", "length_scale", "length_scale_v", "length_scale_w",
                                            "airspeed", NULL };
  static const char *const methods[] = { "adams", "bdf", "dop853", NULL };
  dsl_check_table(L, 1, fname);
  dsl_check_known_fields(L, 1, fname, known);
  ds_free_flight_spec s;
  ds_free_flight_defaults(&s);

  if (dsl_push_field(L, 1, "body") == LUA_TNIL)      /* body */
    dsl_error(L, fname, "field 'body' is required (a model.body{...})");
  s.body = dsl_check_body(L, -1, fname, "field 'body' (a model.body{...})");
  lua_pop(L, 1);                                     /* (empty) */
  if (dsl_push_field(L, 1, "aero") != LUA_TNIL)      /* aero */
    s.aero = dsl_check_aero(L, -1, fname, "field 'aero' (aero.linear{...} or aero.table{...})");
  lua_pop(L, 1);                                     /* (empty) */

  /* Gas: an air.tunnel object holds its conditions; air.standard(h) or no
  ** air at all flies through the standard atmosphere, varying with height. */
  double altitude = dsl_get_number(L, 1, fname, "altitude", 0, 0, "m");
  s.use_atmosphere = 1;
  s.altitude_m = altitude;
  if (dsl_push_field(L, 1, "air") != LUA_TNIL) {     /* air */
    const dsl_air *a = dsl_check_air(L, -1, fname, "field 'air' (air.tunnel{...} or air.standard(h))");
    s.air = a->air;
    if (a->standard) {
      if (dsl_has_field(L, 1, "altitude")) dsl_error(L, fname, "give either 'altitude' or air = air.standard(h), not both");
      s.altitude_m = a->altitude_m;
    } else {
      s.use_atmosphere = 0;
    }
  }
  lua_pop(L, 1);                                     /* (empty) */
  s.gravity_m_s2 = dsl_get_number(L, 1, fname, "gravity", 9.80665, DSL_NONNEGATIVE, "m/s^2");
  {
    static const char *const xyz[3] = { "x", "y", "z" };
    get_vec3(L, fname, "gravity_direction", xyz, NULL, s.gravity_direction);
    if (dsl_has_field(L, 1, "gravity_direction") && s.gravity_direction[0] == 0 && s.gravity_direction[1] == 0 &&
        s.gravity_direction[2] == 0)
      dsl_error(L, fname, "field 'gravity_direction' must not be the zero vector");
    get_vec3(L, fname, "wind", xyz, "m/s", s.wind_m_s);
  }

  if (dsl_has_field(L, 1, "initial")) {
    if (dsl_push_field(L, 1, "initial") != LUA_TTABLE) /* init */
      dsl_error(L, fname, "field 'initial' must be a table { position, velocity, attitude, rates }");
    dsl_check_known_fields(L, -1, fname, known_initial);
    lua_pop(L, 1);                                   /* (empty) */
    static const char *const xyz[3] = { "x", "y", "z" }, *const uvw[3] = { "u", "v", "w" };
    static const char *const att[3] = { "phi", "theta", "psi" }, *const pqr[3] = { "p", "q", "r" };
    get_vec3(L, fname, "initial.position", xyz, "m", s.position_m);
    if (dsl_push_field(L, 1, "initial.velocity") == LUA_TNUMBER) { /* v */
      /* a number: the speed along the body x axis */
      s.velocity_m_s[0] = dsl_get_number(L, 1, fname, "initial.velocity", 0, 0, "m/s");
    } else {
      get_vec3(L, fname, "initial.velocity", uvw, "m/s", s.velocity_m_s);
    }
    lua_pop(L, 1);                                   /* (empty) */
    get_vec3(L, fname, "initial.attitude", att, "deg", s.euler_rad);
    get_vec3(L, fname, "initial.rates", pqr, "deg/s", s.rates_rad_s);
  }
  s.duration_s = dsl_get_number(L, 1, fname, "duration", 10, DSL_POSITIVE, "s");
  s.sample_rate_hz = dsl_get_number(L, 1, fname, "sample_rate", 1000, DSL_POSITIVE, "Hz");
  s.ode.rtol = dsl_get_number(L, 1, fname, "rtol", 1e-8, DSL_POSITIVE, NULL);
  s.ode.atol = dsl_get_number(L, 1, fname, "atol", 1e-10, DSL_POSITIVE, NULL);
  s.ode.max_step = dsl_get_number(L, 1, fname, "max_step", 0, DSL_NONNEGATIVE, "s");
  {
    /* in the order of methods[] */
    static const ds_ode_method by_index[] = { DS_ODE_ADAMS, DS_ODE_BDF, DS_ODE_DOP853 };
    /* DOP853 by default: on these smooth, non-stiff flights it is several
    ** times cheaper than Adams at rtol 1e-8 and more accurate
    ** (bench/bench_free_flight.c; docs/methods.md, "The 6DOF core") */
    s.ode.method = by_index[dsl_get_option(L, 1, fname, "method", methods, 2)];
  }
  s.seed = (uint64_t)dsl_get_integer(L, 1, fname, "seed", 1, DSL_NONNEGATIVE);
  s.run_index = (uint64_t)dsl_get_integer(L, 1, fname, "run", 0, DSL_NONNEGATIVE);

  if (dsl_has_field(L, 1, "turbulence")) {
    if (dsl_push_field(L, 1, "turbulence") != LUA_TTABLE) /* t */
      dsl_error(L, fname, "field 'turbulence' must be a table { intensity = 0.007, length_scale = 1*meter }");
    dsl_check_known_fields(L, -1, fname, known_turb);
    lua_pop(L, 1);                                   /* (empty) */
    s.turbulence = 1;
    s.dryden.intensity = dsl_get_number(L, 1, fname, "turbulence.intensity", 0, DSL_REQUIRED | DSL_NONNEGATIVE, NULL);
    s.dryden.length_m[0] = dsl_get_number(L, 1, fname, "turbulence.length_scale", 1.0, DSL_POSITIVE, "m");
    s.dryden.length_m[1] = dsl_get_number(L, 1, fname, "turbulence.length_scale_v", 0, DSL_POSITIVE, "m");
    s.dryden.length_m[2] = dsl_get_number(L, 1, fname, "turbulence.length_scale_w", 0, DSL_POSITIVE, "m");
    s.dryden.airspeed_m_s = dsl_get_number(L, 1, fname, "turbulence.airspeed", 0, DSL_POSITIVE, "m/s");
  }
  if (dsl_has_field(L, 1, "volume")) {
    static const char *const axes[3] = { "x", "y", "z" };
    if (dsl_push_field(L, 1, "volume") != LUA_TTABLE) /* vol */
      dsl_error(L, fname, "field 'volume' must be a table { x = {min, max}, y = {...}, z = {...} }");
    dsl_check_known_fields(L, -1, fname, axes);
    lua_pop(L, 1);                                   /* (empty) */
    s.has_volume = 1;
    for (int i = 0; i < 3; i++) {
      char f[32];
      snprintf(f, sizeof f, "volume.%s", axes[i]);
      s.volume_min_m[i] = -INFINITY;
      s.volume_max_m[i] = INFINITY;
      int t = dsl_push_field(L, 1, f);               /* range */
      if (t != LUA_TNIL) {
        if (t != LUA_TTABLE || lua_rawlen(L, -1) != 2)
          dsl_error(L, fname, "field '%s' must be {min, max} (m)", f);
        double *lim[2] = { &s.volume_min_m[i], &s.volume_max_m[i] };
        for (int j = 0; j < 2; j++) {
          lua_geti(L, -1, j + 1);                    /* range v */
          int isnum = 0;
          double v = lua_tonumberx(L, -1, &isnum);
          if (!isnum) dsl_error(L, fname, "field '%s' element %d must be a number (got %s)", f, j + 1, luaL_typename(L, -1));
          *lim[j] = v;
          lua_pop(L, 1);                             /* range */
        }
      }
      lua_pop(L, 1);                                 /* (empty) */
      if (!(s.volume_min_m[i] < s.volume_max_m[i]))
        dsl_error(L, fname, "field 'volume.%s' must be {min, max} with min < max", axes[i]);
      if (s.position_m[i] <= s.volume_min_m[i] || s.position_m[i] >= s.volume_max_m[i])
        dsl_error(L, fname, "the initial position is outside 'volume' along %s", axes[i]);
    }
  }
  if (dsl_has_field(L, 1, "channels")) get_channels(L, fname, s.turbulence, &s.channels);
  /* The channels other than t are computed when the script first reads
  ** them (l_data.c fills pending channels): a script that reads four
  ** channels pays for four, and one that reads them all gets the same
  ** values, to the bit, as if they had been written at once. */
  s.lazy = 1;
  ds_dataset **ds = dsl_new_dataset(L);              /* ... ds (empty until run) */
  ds_error err;
  if (ds_free_flight_run(&s, NULL, ds, &err) != DS_OK) dsl_raise(L, fname, &err);
  dsl_dataset_account(L, *ds);
  return 1;
}

int dsl_open_sim(lua_State *L) {
  dsl_push_module(L, "sim");                         /* sim */
  lua_pushcfunction(L, l_sim_free_flight);             /* sim fn */
  lua_setfield(L, -2, "free_flight");                /* sim */
  lua_pop(L, 1);                                     /* (empty) */
  return 0;
}
