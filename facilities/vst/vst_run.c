/*
** vst_run.c — one Vertical Spin Tunnel run (ds_vst_ops.run): the air from
** T, Tdew, Pa; the release; the flight with the airspeed operator; then the
** data acquisition — every frame's dots through the eight cameras and the
** chosen pose method (RX RY RZ, TX TY TZ), the fan rpm, the probe's Q with
** the fan tone, the measured airspeed V = √(2Q/ρ) from the measured air
** data — and the 6DOF truth under sim.free_flight's names. The CPU time of
** the three stages (flight, projection, pose) is reported to the caller of
** ds_vst_run_timed (bench/bench_vst.c), never stored in the record, which
** stays a pure function of (spec, body, truth, seed, run index).
*/
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "camera.h"
#include "ds_limits.h"
#include "pose.h"
#include "quaternion.h"
#include "record_keys.h"
#include "vst_internal.h"
#include "vst_table1.h"

static double cpu_now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Corrupts x[0..n) by source `name`: white (per sample) or bias (one draw
** per run), σ × scale, from the source's own stream. */
static void sensor_noise(const ds_noise_set *ns, const char *name, const ds_run_request *req, double *x, size_t n) {
  const ds_noise_source *s = ds_noise_find(ns, name);
  if (!s) return;
  double sigma = s->sigma * s->scale;
  if (!(sigma > 0)) return;
  ds_rng r;
  ds_rng_init_named(&r, req->seed, req->run_index, name);
  if (s->kind == DS_NOISE_BIAS) {
    double b = sigma * ds_rng_normal(&r);
    for (size_t k = 0; k < n; k++) x[k] += b;
  } else {
    for (size_t k = 0; k < n; k++) x[k] += sigma * ds_rng_normal(&r);
  }
}

static double kelvin_to_degF(double K) { return K * 1.8 - 459.67; }

/* The truth channels, after the Table-1 ones (vst_table1.h). */
static const char *const truth_names[] = { "x",     "y",  "z",  "phi", "theta", "psi", "p",  "q",  "r",
                                           "u",     "v",  "w",  "alpha", "beta", "qbar", "CX", "CY", "CZ",
                                           "Cl",    "Cm", "Cn", "V_true", "V_tunnel", NULL };
static const char *const truth_units[] = { "m",   "m",   "m",   "rad", "rad", "rad", "rad/s", "rad/s", "rad/s",
                                           "m/s", "m/s", "m/s", "rad", "rad", "Pa",  "",      "",      "",
                                           "",    "",    "",    "m/s", "m/s" };
enum { TR_X, TR_PHI = 3, TR_P = 6, TR_U = 9, TR_ALPHA = 12, TR_BETA, TR_QBAR, TR_CX, TR_VTRUE = 21, TR_VTUN, TR_COUNT };

ds_status ds_vst_run(const ds_facility *fb, const ds_run_request *req, ds_dataset **out, ds_error *err) {
  return ds_vst_run_timed((const ds_vst *)fb, req, out, NULL, err);
}

ds_status ds_vst_run_timed(const ds_vst *f, const ds_run_request *req, ds_dataset **out, ds_vst_timing *timing,
                           ds_error *err) {
  const ds_facility *fb = &f->base;
  *out = NULL;
  if (!req->body) return ds_fail(err, DS_EINVAL, "vst: a run needs a body");
  if (!req->aero) return ds_fail(err, DS_EINVAL, "vst: a run needs the truth aerodynamics");
  ds_status st = ds_body_check(req->body, err);
  if (st != DS_OK) return st;
  if ((st = ds_facility_check(fb, err)) != DS_OK) return st;
  const size_t ns = (size_t)floor(f->duration * f->sample_rate + 1e-9) + 1;
  if ((st = ds_check_sample_budget((double)ns, VST_NSTATE + 12 + TR_COUNT + 5, "facility.vst", err)) != DS_OK) return st;

  ds_air air;
  if ((st = ds_air_tunnel(&air, DS_GAS_AIR, f->temperature, f->pressure, f->dewpoint, err)) != DS_OK)
    return ds_error_prefix(err, "vst: air: "), st;
  double v_release = f->velocity;
  if (isnan(v_release)) {
    if ((st = ds_vst_trim_speed(req->body, req->aero, air.density_kg_m3, &v_release, err)) != DS_OK)
      return ds_error_prefix(err, "vst: trim speed: "), st;
    if (v_release > f->max_speed)
      return ds_fail(err, DS_ERANGE, "vst: the model's trim speed %.2f m/s exceeds the fan's %.2f m/s", v_release,
                     f->max_speed);
  }

  /* the release */
  const ds_noise_source *rs = ds_noise_find(&fb->noise, "release");
  double factor = rs ? rs->sigma * rs->scale : 0, ang[3], rates[3], vel_T[3];
  ds_rng rng;
  ds_rng_init_named(&rng, req->seed, req->run_index, "release");
  vst_release_draw(f, factor, &rng, ang, rates, vel_T);
  double C[3][3], vb[3], phi, theta, psi;
  ds_pose_dcm123(ang[0], ang[1], ang[2], C);
  /* C = R1(φ) R2(θ) R3(ψ) in 3-2-1 terms */
  theta = asin(fmax(-1.0, fmin(1.0, -C[0][2])));
  phi = atan2(C[1][2], C[2][2]);
  psi = atan2(C[0][1], C[0][0]);
  for (int i = 0; i < 3; i++) vb[i] = C[i][0] * vel_T[0] + C[i][1] * vel_T[1] + C[i][2] * vel_T[2];
  const double pos0[3] = { 0, 0, 0 };
  double y0[VST_NSTATE];
  ds_rb_state_init(y0, pos0, vb, phi, theta, psi, rates);
  y0[VST_STATE_FAN] = v_release;

  /* everything the run owns, freed at `done` */
  vst_flight *fl = calloc(1, sizeof *fl);
  double *states = malloc(ns * VST_NSTATE * sizeof *states);
  ds_integrator *it = NULL;
  ds_dataset *ds = NULL;
  if (!fl || !states) {
    st = ds_fail(err, DS_ENOMEM, "vst: out of memory for %zu samples", ns);
    goto done;
  }
  double c0 = cpu_now();
  if ((st = vst_flight_init(fl, f, req, &air, v_release, err)) != DS_OK) goto done;
  if ((st = ds_integrator_new(VST_NSTATE, VST_NROOTS, &it, err)) != DS_OK) goto done;
  size_t n = 0, steps = 0;
  int root;
  double t_event;
  if ((st = vst_flight_integrate(fl, req, it, y0, ns, states, &n, &root, &t_event, &steps, err)) != DS_OK) goto done;

  ds = ds_dataset_new(n);
  if (!ds) {
    st = ds_fail(err, DS_ENOMEM, "vst: out of memory for the data set");
    goto done;
  }
  double *tab[VST_TABLE1_COUNT], *tr[TR_COUNT];
  for (int c = 0; c < VST_TABLE1_COUNT; c++)
    if (!(tab[c] = ds_dataset_add_unset(ds, ds_vst_table1_names[c], ds_vst_table1_units[c], err))) goto fail_add;
  for (int c = 0; c < TR_COUNT; c++)
    if (!(tr[c] = ds_dataset_add_unset(ds, truth_names[c], truth_units[c], err))) goto fail_add;
  const int ls = f->pose == DS_POSE_LEAST_SQUARES;
  double *sd[3] = { NULL, NULL, NULL }, *rms = NULL, *ndots = NULL;
  if (!(rms = ds_dataset_add_unset(ds, "pose_rms_px", "", err)) || !(ndots = ds_dataset_add_unset(ds, "pose_dots", "", err)))
    goto fail_add;
  if (ls) {
    static const char *const sdn[3] = { "sd_RX", "sd_RY", "sd_RZ" };
    for (int i = 0; i < 3; i++)
      if (!(sd[i] = ds_dataset_add_unset(ds, sdn[i], "deg", err))) goto fail_add;
  }

  /* truth: one evaluation of the equations of motion per sample */
  const double dt = 1 / f->sample_rate, S = req->body->area_m2, cbar = req->body->diameter_m;
  for (size_t k = 0; k < n; k++) {
    const double *y = states + k * VST_NSTATE, t = (double)k * dt;
    ds_rb_eval ev;
    if ((st = vst_flight_eval(fl, t, y, &ev, err)) != DS_OK) goto done;
    tab[VST_T][k] = t;
    for (int i = 0; i < 3; i++) {
      tr[TR_X + i][k] = y[DS_RB_POS + i];
      tr[TR_U + i][k] = y[DS_RB_VEL + i];
      tr[TR_P + i][k] = y[DS_RB_RATE + i];
    }
    ds_quat_to_euler321(y + DS_RB_QUAT, &tr[TR_PHI][k], &tr[TR_PHI + 1][k], &tr[TR_PHI + 2][k]);
    const double V = ev.kin.airspeed, qbar = 0.5 * air.density_kg_m3 * V * V;
    tr[TR_ALPHA][k] = ev.kin.alpha;
    tr[TR_BETA][k] = ev.kin.beta;
    tr[TR_QBAR][k] = qbar;
    tr[TR_VTRUE][k] = V;
    tr[TR_VTUN][k] = y[VST_STATE_FAN];
    const ds_rb_loads *la = &ev.each[fl->aero_index];
    for (int i = 0; i < 3; i++) {
      tr[TR_CX + i][k] = V > 0 ? la->force[i] / (qbar * S) : 0;
      tr[TR_CX + 3 + i][k] = V > 0 ? la->moment[i] / (qbar * S * cbar) : 0;
    }
    tab[VST_RPM][k] = vst_fan_rpm(f, y[VST_STATE_FAN]);
  }
  double c1 = cpu_now();

  /* cameras and pose */
  ds_camera cams[DS_CAMERAS_MAX];
  size_t ncams = ds_camera_vst_layout(cams);
  for (size_t c = 0; c < ncams; c++) cams[c].frame_rate_hz = f->sample_rate;
  ds_dot_pattern pat = f->dots;
  if (pat.n == 0) ds_dot_pattern_default(&pat, req->body->diameter_m);
  const ds_noise_source *cs = ds_noise_find(&fb->noise, "camera");
  const double sigma_px = cs ? cs->sigma * cs->scale : 0;
  /* the covariance assumes the pixel noise the set says, or (noise off) the
  ** nominal 0.2 px so the reported uncertainty stays meaningful */
  const double sigma_cov = sigma_px > 0 ? sigma_px : 0.2;
  ds_rng crng;
  ds_rng_init_named(&crng, req->seed, req->run_index, "camera");
  double t_proj = 0, t_pose = 0;
  size_t tracked = n;
  char lost[DS_ERROR_MAX + 32] = "";
  for (size_t k = 0; k < n; k++) {
    const double *y = states + k * VST_NSTATE;
    double R[3][3], rc[3], nose[3];
    ds_quat_to_dcm(y + DS_RB_QUAT, R);
    for (int i = 0; i < 3; i++) rc[i] = R[i][0] * req->body->cg_m[0] + R[i][1] * req->body->cg_m[1] + R[i][2] * req->body->cg_m[2];
    for (int i = 0; i < 3; i++) nose[i] = y[DS_RB_POS + i] - rc[i];
    double a = cpu_now();
    ds_dot_obs obs[DS_OBS_MAX];
    size_t no = ds_camera_observe_ziggurat(cams, ncams, &pat, (const double(*)[3])R, nose, f->camera_max_incidence,
                                           sigma_px, &crng, obs);
    double b = cpu_now();
    ds_pose p;
    st = ds_pose_estimate((ds_pose_method)f->pose, cams, ncams, &pat, obs, no, sigma_cov, &p, err);
    t_proj += b - a;
    t_pose += cpu_now() - b;
    if (st == DS_ERANGE && k >= 2) {
      /* The cameras lost the model (it sank below them, turned its dots
      ** away): the record ends with the last tracked frame, as a real
      ** run's usable data does. */
      tracked = k;
      snprintf(lost, sizeof lost, "left the cameras' view (%s)", err->message);
      st = DS_OK;
      break;
    }
    if (st != DS_OK) {
      ds_error_prefix(err, "vst: frame at t = %.3f s: ", (double)k * dt);
      goto done;
    }
    for (int i = 0; i < 3; i++) {
      tab[VST_RX + i][k] = p.angles123_rad[i] * 180 / M_PI;
      tab[VST_TX + i][k] = p.nose_m[i] / DS_VST_FT;
      if (ls) sd[i][k] = sqrt(p.cov_angles[i][i]) * 180 / M_PI;
    }
    rms[k] = p.rms_px;
    ndots[k] = (double)p.ndots;
  }

  /* air data and the probe */
  for (size_t k = 0; k < n; k++) {
    tab[VST_TEMP][k] = f->temperature;
    tab[VST_TDEW][k] = isnan(f->dewpoint) ? NAN : f->dewpoint;
    tab[VST_PA][k] = f->pressure;
  }
  sensor_noise(&fb->noise, "temperature", req, tab[VST_TEMP], n);
  if (!isnan(f->dewpoint)) sensor_noise(&fb->noise, "dewpoint", req, tab[VST_TDEW], n);
  sensor_noise(&fb->noise, "pressure", req, tab[VST_PA], n);
  if ((st = vst_probe_q(f, req, air.density_kg_m3, tab[VST_T], tr[TR_VTUN], tab[VST_RPM], n, tab[VST_Q], err)) != DS_OK)
    goto done;
  for (size_t k = 0; k < n; k++) {
    /* the density the acquisition computes from its own readings; a noisy
    ** dew point above the temperature is taken as saturation */
    ds_air m;
    double Td = isnan(f->dewpoint) ? NAN : fmin(tab[VST_TDEW][k], tab[VST_TEMP][k]);
    if ((st = ds_air_tunnel(&m, DS_GAS_AIR, tab[VST_TEMP][k], tab[VST_PA][k], Td, err)) != DS_OK) {
      ds_error_prefix(err, "vst: measured air at t = %.3f s: ", (double)k * dt);
      goto done;
    }
    double q = tab[VST_Q][k];
    tab[VST_V][k] = copysign(sqrt(2 * fabs(q) / m.density_kg_m3), q) / DS_VST_FT;
    tab[VST_Q][k] = q / DS_VST_PSF;
    tab[VST_TEMP][k] = kelvin_to_degF(tab[VST_TEMP][k]);
    tab[VST_TDEW][k] = isnan(f->dewpoint) ? NAN : kelvin_to_degF(tab[VST_TDEW][k]);
    tab[VST_PA][k] = tab[VST_PA][k] / DS_VST_PSF;
  }
  if (isnan(f->dewpoint)) {
    /* dry air: no dew-point channel rather than a column of NaN */
    ds_dataset_remove(ds, "Tdew");
  }

  /* metadata (names as sim.free_flight writes them; one status for the block) */
  ds_record rec = { ds, DS_OK };
  ds_record_text(&rec, DS_KEY_FACILITY, "vst");
  ds_record_text(&rec, DS_KEY_POSE, ds_pose_method_names[f->pose]);
  ds_record_truth(&rec, req->aero);   /* a parameter the model cannot give is left out, as every facility does */
  const ds_body *b = req->body;
  ds_record_text(&rec, DS_KEY_GAS, "air");
  ds_record_number(&rec, DS_KEY_DENSITY, air.density_kg_m3);
  ds_record_number(&rec, DS_KEY_TEMPERATURE, air.temperature_K);
  ds_record_number(&rec, DS_KEY_PRESSURE, air.pressure_Pa);
  ds_record_number(&rec, DS_KEY_DEWPOINT, air.dewpoint_K);
  ds_record_number(&rec, DS_KEY_SPEED_OF_SOUND, air.speed_of_sound_m_s);
  ds_record_number(&rec, DS_KEY_VISCOSITY, air.viscosity_Pa_s);
  ds_record_number(&rec, DS_KEY_GRAVITY, DS_VST_GRAVITY);
  ds_record_free_body(&rec, b);
  ds_record_inertia_cg(&rec, b);
  ds_record_number(&rec, DS_KEY_SAMPLE_RATE, f->sample_rate);
  ds_record_number(&rec, DS_KEY_RELEASE_SPEED, v_release);
  ds_record_number(&rec, DS_KEY_RELEASE_RX, ang[0]);
  ds_record_number(&rec, DS_KEY_RELEASE_RY, ang[1]);
  ds_record_number(&rec, DS_KEY_RELEASE_RZ, ang[2]);
  ds_record_number(&rec, DS_KEY_SEED, (double)req->seed);
  ds_record_number(&rec, DS_KEY_RUN_INDEX, (double)req->run_index);
  ds_record_number(&rec, DS_KEY_STEPS, (double)steps);
  ds_record_number(&rec, DS_KEY_CAMERAS, (double)ncams);
  ds_record_number(&rec, DS_KEY_DOTS, (double)pat.n);
  if (tracked < n) {
    ds_record_text(&rec, DS_KEY_EVENT, lost);
    ds_record_number(&rec, DS_KEY_EVENT_TIME, (double)tracked * dt);
  } else if (root >= 0) {
    ds_record_text(&rec, DS_KEY_EVENT, vst_tunnel_event(root));
    ds_record_number(&rec, DS_KEY_EVENT_TIME, t_event);
  }
  if ((st = ds_record_done(&rec, "vst", err)) != DS_OK) goto done;
  if (timing) timing->flight_s = c1 - c0, timing->projection_s = t_proj, timing->pose_s = t_pose;
  if (tracked < n) {
    ds_dataset *cut = ds_dataset_slice(ds, 0, ((double)tracked - 0.5) * dt, err);
    if (!cut) {
      st = err ? err->status : DS_ENOMEM;
      goto done;
    }
    ds_dataset_free(ds);
    ds = cut;
  }
  *out = ds;
  ds = NULL;
  st = DS_OK;
  goto done;
fail_add:
  st = err ? err->status : DS_ENOMEM;
done:
  ds_dataset_free(ds);
  ds_integrator_free(it);
  if (fl) vst_flight_free(fl);
  free(fl);
  free(states);
  return st;
}
