/*
** vst_flight.c — the free flight in the tunnel frame T: the rigid body
** (rigid_body.h) with gravity along +X_T and its aerodynamics in air that
** moves along −X_T at the tunnel speed V(t) plus Dryden gusts, V(t) an
** extra state following the fan command through a first-order lag. The
** airspeed operator is a discrete loop: the command is held between his
** adjustments, so the integration restarts at each one (the command's step
** is a discontinuity in V̇, which a restart handles exactly). Root
** functions on the 14 faces of the test section end the run.
**
** With turbulence the integration also restarts at every point of the gust
** grid, whose step divides the sample interval: inside one grid interval
** the gust is one cubic polynomial in t (ds_turbulence_piece), so every
** DOP853 step sees an analytic right-hand side. Across a grid point the
** interpolant's second derivative jumps; steps straddling the points were
** what the error control rejected (before: 71,300 right-hand sides for a
** default 10 s run, about 36 per grid interval, half the steps rejected;
** now one step of 13 evaluations per interval).
*/
#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "vst_internal.h"

static void flight_wind(void *ctx, double t, const double pos_m[3], double wind[3], double wind_rate[3]) {
  (void)pos_m;
  const vst_flight *fl = ctx;
  if (fl->turbulent) {
    ds_turbulence_piece_eval(&fl->piece, t, wind, wind_rate);
  } else {
    for (int i = 0; i < 3; i++) wind[i] = wind_rate[i] = 0;
  }
  wind[0] -= fl->v_tunnel;
  wind_rate[0] -= vst_fan_speed_rate(fl->spec, fl->v_tunnel, fl->command);
}

static int flight_rhs(double t, const double *y, double *ydot, void *ctx) {
  vst_flight *fl = ctx;
  fl->v_tunnel = y[VST_STATE_FAN];
  if (ds_rb_derivatives(&fl->rb, t, y, ydot, NULL, &fl->err) != DS_OK) return -1;
  ydot[VST_STATE_FAN] = vst_fan_speed_rate(fl->spec, y[VST_STATE_FAN], fl->command);
  return 0;
}

static int flight_roots(double t, const double *y, double *g, void *ctx) {
  (void)t;
  const vst_flight *fl = ctx;
  vst_tunnel_clearances(fl->spec, &fl->walls, fl->radius, y + DS_RB_POS, g);
  return 0;
}

ds_status vst_flight_init(vst_flight *fl, const ds_vst *f, const ds_run_request *req, const ds_air *air,
                          double v_release, ds_error *err) {
  assert(fl && f && req && air);
  memset(fl, 0, sizeof *fl);
  fl->spec = f;
  fl->command = v_release;
  fl->v_tunnel = v_release;
  fl->radius = 0.5 * req->body->diameter_m;
  vst_tunnel_walls(&fl->walls);
  ds_status st = ds_rb_init(&fl->rb, req->body, err);
  if (st != DS_OK) return st;
  fl->gravity.g_earth[0] = DS_VST_GRAVITY;
  if ((st = ds_rb_add_provider(&fl->rb, "gravity", ds_rb_gravity_provider, &fl->gravity, err)) != DS_OK) return st;
  fl->aero.aero = req->aero;
  fl->aero.air = *air;
  fl->aero_index = (int)fl->rb.nproviders;
  if ((st = ds_rb_add_provider(&fl->rb, "aero", ds_rb_aero_provider, &fl->aero, err)) != DS_OK) return st;
  const ds_noise_source *tb = ds_noise_find(&f->base.noise, "turbulence");
  if (tb && tb->scale != 0 && tb->intensity != 0) {
    /* gust axes: u along the flow (−X_T), v along Y_T, w = u × v = −Z_T */
    const double axes[3][3] = { { -1, 0, 0 }, { 0, 1, 0 }, { 0, 0, -1 } };
    ds_dryden_spec dry;
    memset(&dry, 0, sizeof dry);
    dry.airspeed_m_s = v_release;
    dry.intensity = tb->intensity * tb->scale;
    dry.length_m[0] = tb->length_scale_m;
    double sig[3], L[3];
    if ((st = ds_dryden_resolve(&dry, sig, L, err)) != DS_OK) return ds_error_prefix(err, "vst: turbulence: "), st;
    /* grid step: at most τ/10 and a whole fraction of the sample interval,
    ** so the grid points fall on the samples and the operator's restarts */
    double tau = fmin(L[0], fmin(L[1], L[2])) / dry.airspeed_m_s, dt = 1 / f->sample_rate;
    double per = ceil(dt / fmin(dt, tau / 10) - 1e-9);
    if (!(per <= 1e6))
      return ds_fail(err, DS_EINVAL, "vst: turbulence: the gust time scale (%g s) is too short for the sample rate", tau);
    fl->pieces_per_sample = (size_t)per;
    double h = dt / per;
    ds_rng rng;
    ds_rng_init_named(&rng, req->seed, req->run_index, "turbulence");
    if ((st = ds_turbulence_generate(&fl->turb, &dry, f->duration, h, axes, &rng, err)) != DS_OK) return st;
    fl->turbulent = 1;
  }
  fl->rb.wind = flight_wind;
  fl->rb.wind_ctx = fl;
  return DS_OK;
}

void vst_flight_free(vst_flight *fl) { ds_turbulence_free(&fl->turb); }

/* The grid interval starting nearest t (a sample time is a grid point). */
static void select_piece(vst_flight *fl, double t) {
  double k = floor(t / fl->turb.dt + 0.5);
  ds_turbulence_piece_at(&fl->turb, k > 0 ? (size_t)k : 0, &fl->piece);
}

ds_status vst_flight_eval(vst_flight *fl, double t, const double *y, ds_rb_eval *ev, ds_error *err) {
  double ydot[DS_RB_NSTATE];
  if (fl->turbulent) select_piece(fl, t);
  fl->v_tunnel = y[VST_STATE_FAN];
  return ds_rb_derivatives(&fl->rb, t, y, ydot, ev, err);
}

/* The CG's X_T at time t from the stored samples (linear between them; the
** release height before the release). */
static double seen_height(const double *states, size_t n, double dt, double t) {
  if (t <= 0 || n == 1) return states[DS_RB_POS];
  double s = t / dt;
  size_t k = (size_t)floor(s);
  if (k + 1 >= n) return states[(n - 1) * VST_NSTATE + DS_RB_POS];
  double w = s - (double)k;
  return (1 - w) * states[k * VST_NSTATE + DS_RB_POS] + w * states[(k + 1) * VST_NSTATE + DS_RB_POS];
}

ds_status vst_flight_integrate(vst_flight *fl, const ds_run_request *req, ds_integrator *it, const double *y0,
                               size_t ns, double *states, size_t *n_out, int *root, double *t_event,
                               size_t *steps, ds_error *err) {
  const ds_vst *f = fl->spec;
  const double dt = 1 / f->sample_rate;
  size_t m = (size_t)fmax(1, floor(f->operator_period * f->sample_rate + 0.5));
  ds_ode_options opt;
  ds_ode_options_default(&opt);
  opt.method = DS_ODE_DOP853;
  /* 1e-7: the states to ~1e-7 rad and m, four orders below the cameras'
  ** noise. With turbulence the grid interval sets the step (one step an
  ** interval is accepted; the states are then within ~1e-9 deg of an
  ** rtol 1e-12 flight); without, ~300 steps for a default 10 s run. */
  opt.rtol = 1e-7;
  opt.atol = 1e-9;
  double *seg = malloc((m + 1) * VST_NSTATE * sizeof *seg);
  if (!seg) return ds_fail(err, DS_ENOMEM, "out of memory");
  vst_operator op = { .base_speed = fl->command, .integral = 0 };
  ds_rng rng;
  ds_rng_init_named(&rng, req->seed, req->run_index, "operator");
  const ds_noise_source *on = ds_noise_find(&f->base.noise, "operator");
  const double op_sigma = on ? on->sigma * on->scale : 0;
  memcpy(states, y0, VST_NSTATE * sizeof *states);
  size_t n = 1;
  *root = -1;
  *t_event = NAN;
  *steps = 0;
  ds_status st = DS_OK;
  while (n < ns) {
    const double t0 = (double)(n - 1) * dt;
    if (f->operator_closed) {
      /* the adjustment made now, from what was seen `delay` ago */
      double noise = op_sigma > 0 ? op_sigma * ds_rng_normal(&rng) : 0;
      const double ts = t0 - f->operator_delay;
      const double h = seen_height(states, n, dt, ts);
      const double rate = (h - seen_height(states, n, dt, ts - dt)) / dt;
      fl->command = vst_operator_command(f, &op, h, ts - dt > 0 ? rate : 0, f->operator_period, noise);
    }
    size_t k = m < ns - n ? m : ns - n;   /* samples to add */
    ds_ode_result res;
    if (fl->turbulent) {
      /* grid interval by grid interval (the header says why); the step is
      ** first tried over the whole interval */
      const size_t per = fl->pieces_per_sample;
      const double hg = fl->turb.dt;
      opt.initial_step = hg;
      const double *ya = states + (n - 1) * VST_NSTATE;
      double ymid[VST_NSTATE];   /* the state at a grid point between samples */
      size_t added = 0;
      int ended = 0;
      for (size_t j = (n - 1) * per; added < k && !ended; j++) {
        ds_turbulence_piece_at(&fl->turb, j, &fl->piece);
        const double ta = (double)j * hg;
        ds_error_clear(&fl->err);
        st = ds_integrate(it, &opt, flight_rhs, flight_roots, fl, ta, ya, hg, 2, seg, &fl->err, &res, err);
        if (st != DS_OK) {
          ds_error_prefix(err, "vst: flight at t = %.3f s: ", ta);
          break;
        }
        *steps += (size_t)res.steps;
        if (res.root >= 0) {
          *root = res.root;
          *t_event = res.t_end;
          ended = 1;
        } else if ((j + 1) % per == 0) {
          memcpy(states + (n + added) * VST_NSTATE, seg + VST_NSTATE, VST_NSTATE * sizeof *seg);
          ya = states + (n + added) * VST_NSTATE;
          added++;
        } else {
          memcpy(ymid, seg + VST_NSTATE, sizeof ymid);
          ya = ymid;
        }
      }
      n += added;
      if (st != DS_OK || ended) break;
      continue;
    }
    ds_error_clear(&fl->err);
    st = ds_integrate(it, &opt, flight_rhs, flight_roots, fl, t0, states + (n - 1) * VST_NSTATE, dt, k + 1, seg,
                      &fl->err, &res, err);
    if (st != DS_OK) {
      ds_error_prefix(err, "vst: flight at t = %.3f s: ", t0);
      break;
    }
    *steps += (size_t)res.steps;
    size_t got = res.nsamples > 0 ? res.nsamples - 1 : 0;   /* the first is the start state */
    memcpy(states + n * VST_NSTATE, seg + VST_NSTATE, got * VST_NSTATE * sizeof *seg);
    n += got;
    if (res.root >= 0) {
      *root = res.root;
      *t_event = res.t_end;
      break;
    }
  }
  free(seg);
  *n_out = n;
  return st;
}
