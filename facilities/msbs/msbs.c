/*
** msbs.c — the magnetic suspension facility (msbs.h): field declaration,
** map sharing, and the run — 6DOF body with gravity, aerodynamics and the
** core's magnetic loads, integrated by fixed-step RK4 between controller
** ticks with the amplifier currents exact within each tick.
*/
#include "msbs.h"

#include <assert.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "air.h"
#include "camera.h"
#include "dot_pattern.h"
#include "ds_limits.h"
#include "eps.h"
#include "magnet.h"
#include "pose.h"
#include "quaternion.h"
#include "record_keys.h"
#include "rigid_body.h"
#include "rng.h"
#include "sensors.h"
#include "solve3.h"

/* ------------------------------------------------------------ declaration */

static const char *const step_axes[] = { "none", "x", "y", "z", NULL };

#define F(member) .offset = offsetof(ds_msbs, member)
#define POS (DS_FIELD_GT_MIN | DS_FIELD_VARY)
static const ds_field msbs_decl[] = {
  { .name = "velocity", F(velocity), .unit = "mps", .default_value = 20, .min = 0, .max = 175,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY,
    .doc = "free-stream speed with the wind on (the tunnel reaches Mach 0.5)" },
  { .name = "wind", F(wind), .type = DS_FIELD_BOOLEAN, .default_value = 1, .flags = DS_FIELD_VARY,
    .doc = "wind on (true) or a wind-off release" },
  { .name = "tare", F(tare), .type = DS_FIELD_BOOLEAN, .default_value = 0, .flags = DS_FIELD_VARY,
    .doc = "also record a wind-off release from the same yaw (channels tare_<name>), for the joint reduction" },
  { .name = "release_yaw", F(release_yaw), .unit = "deg", .default_value = 8 * M_PI / 180, .min = -M_PI / 6,
    .max = M_PI / 6, .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY,
    .doc = "yaw angle the model is released from (free to oscillate in yaw)" },
  { .name = "release_pitch", F(release_pitch), .unit = "deg", .default_value = 0, .min = -M_PI / 18,
    .max = M_PI / 18, .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY,
    .doc = "pitch angle at release (nonzero: the pitch compass needle is released too)" },
  { .name = "release_roll", F(release_roll), .unit = "deg", .default_value = 0, .min = -M_PI / 18,
    .max = M_PI / 18, .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY,
    .doc = "roll angle at release (the core has no roll stiffness: it stays, and tilts the yaw and pitch needles)" },
  { .name = "duration", F(duration), .unit = "sec", .default_value = 5, .min = 0, .flags = POS,
    .doc = "record length" },
  { .name = "sample_rate", F(sample_rate), .unit = "Hz", .default_value = 1000, .min = 0, .flags = POS,
    .doc = "controller tick and record rate (*assumed* 1 kHz, the Speedgoat loop)" },
  { .name = "substeps", F(substeps), .type = DS_FIELD_INTEGER, .default_value = 2, .min = 1, .max = 64,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY, .doc = "RK4 steps per controller tick" },
  { .name = "temperature", F(temperature), .unit = "K", .default_value = 293.15, .min = 150, .max = 400,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY, .doc = "ambient temperature (open circuit)" },
  { .name = "pressure", F(pressure), .unit = "Pa", .default_value = 101325, .min = 0, .flags = POS,
    .doc = "ambient pressure (open circuit)" },
  { .name = "contraction_ratio", F(contraction_ratio), .default_value = 20, .min = 1,
    .flags = DS_FIELD_GT_MIN | DS_FIELD_VARY, .doc = "area ratio of the contraction whose static-pressure difference gives q" },
  { .name = "q_calibration", F(q_calibration), .default_value = NAN, .min = 0,
    .flags = DS_FIELD_GT_MIN | DS_FIELD_AUTO | DS_FIELD_VARY,
    .doc = "q = factor × Δp (auto: 1/(1 − 1/ratio²), the ideal contraction)" },
  { .name = "q_full_scale", F(q_full_scale), .unit = "Pa", .default_value = NAN, .min = 0,
    .flags = DS_FIELD_GT_MIN | DS_FIELD_AUTO | DS_FIELD_VARY,
    .doc = "Δp transducer range (auto: 2 × q at the velocity)" },
  { .name = "core.volume", F(core_volume), .default_value = 5.655e-6, .min = 0, .flags = POS,
    .doc = "core volume, m³ (*assumed*: 12 mm × 50 mm cylinder)" },
  { .name = "core.magnetization", F(core_magnetization), .default_value = 1.0e6, .min = 0, .flags = POS,
    .doc = "core magnetisation along body x, A/m (*assumed*: NdFeB, Br ≈ 1.26 T)" },
  { .name = "bx", F(bx), .unit = "tesla", .default_value = 0.004, .min = 0, .flags = POS,
    .doc = "axial field held at the centre (*assumed*): the magnetic yaw/pitch spring k_m = V M Bx" },
  { .name = "control.enabled", F(control), .type = DS_FIELD_BOOLEAN, .default_value = 1, .flags = DS_FIELD_VARY,
    .doc = "position control on; off: the currents stay at their holding values (fields frozen)" },
  { .name = "control.frequency", F(control_frequency), .unit = "Hz", .default_value = 10, .min = 0, .flags = POS,
    .doc = "closed-loop natural frequency f_c of the position loops (*assumed*)" },
  { .name = "control.damping", F(control_damping), .default_value = 0.8, .min = 0, .flags = POS,
    .doc = "damping ratio ζ of the position loops (*assumed*)" },
  { .name = "control.integral_time", F(control_integral_time), .unit = "sec", .default_value = 0.3, .min = 0,
    .flags = POS, .doc = "integral time T_i (*assumed*)" },
  { .name = "control.derivative_cutoff", F(control_derivative_cutoff), .unit = "Hz", .default_value = 100, .min = 0,
    .flags = POS, .doc = "cut-off of the derivative's first-order filter (*assumed*)" },
  { .name = "amplifier.limit", F(amplifier_limit), .unit = "ampere", .default_value = 120, .min = 0, .flags = POS,
    .doc = "current limit of each amplifier (120 A continuous)" },
  { .name = "amplifier.bandwidth", F(amplifier_bandwidth), .unit = "Hz", .default_value = 200, .min = 0, .flags = POS,
    .doc = "first-order current bandwidth of the amplifier and coil (*assumed*)" },
  { .name = "step.axis", F(step_axis), .type = DS_FIELD_OPTION, .options = step_axes, .default_value = 0,
    .flags = DS_FIELD_VARY, .doc = "position set-point step: none, x, y or z" },
  { .name = "step.size", F(step_size), .unit = "mm", .default_value = 0.5e-3, .min = -5e-3, .max = 5e-3,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY, .doc = "set-point step" },
  { .name = "step.time", F(step_time), .unit = "sec", .default_value = 0.5, .min = 0,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_VARY, .doc = "time of the set-point step" },
  { .name = "forcing.amplitude", F(forcing_amplitude), .unit = "deg", .default_value = 0, .min = 0, .max = M_PI / 6,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY,
    .doc = "forced yaw: the field direction swings ± this in the horizontal plane (By = Bx tan(A sin ωt)); 0: free" },
  { .name = "forcing.frequency", F(forcing_frequency), .unit = "Hz", .default_value = 2, .min = 0, .flags = POS,
    .doc = "forced-yaw frequency" },
  { .name = "eps.resolution", F(eps_resolution), .unit = "mm", .default_value = 0, .min = 0,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_VARY, .doc = "EPS quantisation step (0: none)" },
  { .name = "camera.frame_rate", F(camera_frame_rate), .unit = "Hz", .default_value = 250, .min = 0,
    .flags = DS_FIELD_GT_MIN | DS_FIELD_VARY,
    .doc = "camera frames per second (*assumed*); must divide sample_rate; the angles are interpolated linearly between frames" },
  { .name = "camera.pose", F(camera_pose), .type = DS_FIELD_OPTION, .options = ds_pose_method_names,
    .default_value = DS_POSE_LEAST_SQUARES, .flags = DS_FIELD_VARY,
    .doc = "pose from the dots: least_squares (bundle adjustment) or paper (the source paper's averaging)" },
  { .name = "camera.distance", F(camera_distance), .unit = "mm", .default_value = 0.5, .min = 0.1, .max = 5,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY, .doc = "cameras' distance from the centre (*assumed*)" },
  { .name = "camera.off_axis", F(camera_off_axis), .unit = "deg", .default_value = M_PI / 4, .min = 0.05, .max = 1.4,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY,
    .doc = "angle of the three cameras' lines of sight from the upstream axis (*assumed*)" },
  { .name = "camera.focal_length", F(camera_focal_length), .unit = "mm", .default_value = 0.025, .min = 0,
    .flags = POS, .doc = "lens focal length (*assumed*; 5.5 µm pixels, 1280 × 1024)" },
  { .name = "camera.max_incidence", F(camera_max_incidence), .unit = "deg", .default_value = 75 * M_PI / 180,
    .min = 0, .max = M_PI / 2, .flags = DS_FIELD_GT_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY,
    .doc = "a dot is seen when its normal is within this of the line of sight (*assumed*)" },
  { .name = "field_map.half_width", F(map_half_width), .unit = "mm", .default_value = 0.015, .min = 0, .max = 0.06,
    .flags = DS_FIELD_GT_MIN | DS_FIELD_LE_MAX, .doc = "the survey covers the cube ± this about the centre (*assumed*)" },
  { .name = "field_map.stations", F(map_stations), .type = DS_FIELD_INTEGER, .default_value = 7, .min = 3, .max = 41,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX, .doc = "survey stations per axis (*assumed*)" },
  { .name = "field_map.degree", F(map_degree), .type = DS_FIELD_INTEGER, .default_value = 8, .min = 2,
    .max = DS_FIELD_MAP_MAX_DEGREE, .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX,
    .doc = "degree of the harmonic potential fitted to the survey" },
  { .name = "field_map.survey_current", F(map_survey_current), .unit = "ampere", .default_value = 50, .min = 0,
    .flags = POS, .doc = "current each circuit carries during the survey (the gaussmeter error is per reading)" },
#define COIL(n, def, u, d) { .name = "coils." #n, F(coils.n), .unit = u, .default_value = def, .min = 0, \
                             .flags = DS_FIELD_GT_MIN, .doc = d " (*assumed*)" }
  COIL(hcs_radius, 0.16, "mm", "Helmholtz coil radius"),
  COIL(hcs_separation, 0.16, "mm", "Helmholtz coil spacing (= radius: Helmholtz)"),
  COIL(hcs_turns, 300, "", "turns of each Helmholtz coil"),
  COIL(hcs_grad_turns, 300, "", "turns of the HCS gradient (drag) winding per coil"),
  COIL(scs_radius, 0.115, "mm", "saddle-coil cylinder radius"),
  COIL(scs_length, 0.24, "mm", "saddle-coil length"),
  COIL(scs_span, 120 * M_PI / 180, "deg", "angular span of each saddle"),
  COIL(scs_turns, 150, "", "turns of each saddle"),
  COIL(slcs_radius, 0.05, "mm", "side/lift loop radius"),
  COIL(slcs_axial, 0.07, "mm", "side/lift loops' axial station (±)"),
  COIL(slcs_offset, 0.13, "mm", "side/lift loops' distance from the axis"),
  COIL(slcs_turns, 400, "", "turns of each side/lift loop"),
#undef COIL
};
#undef POS
#undef F

const char *const ds_msbs_noise_sources[] = {
  "eps", "camera", "q", "amplifier_input", "amplifier_output", "ripple", "field_map", "vibration", NULL,
};

static void put(ds_noise_set *ns, const char *name, ds_noise_kind kind, double sigma, double fraction,
                double amplitude, double frequency_hz) {
  ds_noise_source s;
  memset(&s, 0, sizeof s);
  snprintf(s.name, sizeof s.name, "%s", name);
  s.kind = kind;
  s.sigma = sigma;
  s.fraction_of_full_scale = fraction;
  s.amplitude = amplitude;
  s.frequency_hz = frequency_hz;
  s.scale = 1;
  ds_noise_put(ns, &s, NULL);
}

void ds_msbs_default_noise(ds_noise_set *ns) {
  memset(ns, 0, sizeof *ns);
  put(ns, "eps", DS_NOISE_WHITE, 10e-6, 0, 0, 0);              /* 10 µm, methods.md (*assumed*) */
  put(ns, "camera", DS_NOISE_WHITE, 0.2, 0, 0, 0);             /* px per centroid, as the VST (*assumed*) */
  put(ns, "q", DS_NOISE_WHITE, 0, 0.001, 0, 0);                /* 0.1 % of the Δp range */
  put(ns, "amplifier_input", DS_NOISE_WHITE, 0.02, 0, 0, 0);   /* A, the command as the coil receives it */
  put(ns, "amplifier_output", DS_NOISE_WHITE, 0.01, 0, 0, 0);  /* A, the current as recorded */
  put(ns, "ripple", DS_NOISE_TONE, 0, 0, 0.001, 360);          /* 6-pulse rectifier ripple on a 60 Hz supply */
  put(ns, "field_map", DS_NOISE_WHITE, 1e-5, 0.002, 0, 0);     /* 0.1 G per reading, 0.2 % probe gain */
  put(ns, "vibration", DS_NOISE_TONE, 0, 0, 2e-6, 29.5);       /* m: the motor drive at 1770 rpm */
}

/* --------------------------------------------------------------- the spec */

static void map_spec_of(const ds_msbs *f, ds_field_map_spec *s) {
  s->half_width_m = f->map_half_width;
  s->stations = (int)f->map_stations;
  s->degree = (int)f->map_degree;
}

void ds_msbs_map_spec(const ds_msbs *f, ds_field_map_spec *spec) { map_spec_of(f, spec); }

static int map_fresh(const ds_msbs *f) {
  if (!f->map) return 0;
  ds_field_map_spec s;
  map_spec_of(f, &s);
  return memcmp(&f->map_coils, &f->coils, sizeof f->coils) == 0 && s.half_width_m == f->map_spec.half_width_m &&
         s.stations == f->map_spec.stations && s.degree == f->map_spec.degree;
}

const ds_field_map *ds_msbs_map(const ds_msbs *f) { return map_fresh(f) ? f->map : NULL; }

/* The maps of the last few geometries, shared by every spec of the process:
** a campaign that makes a new facility.msbs{...} per case, or changes a
** coils.* field with f:with{...}, gets the maps built once per geometry
** instead of once per spec or per run. Keyed by the geometry and the map
** specification, which are all a map depends on (ds_field_map_build is a
** pure function of them); each entry holds one reference, kept to the end
** of the process (reachable, so no leak report). The lock guards the table
** alone: a map is built outside it, and when two threads built the same
** one, the second uses the first's. */
#define MAP_CACHE_SIZE 4
static struct map_cache_entry {
  ds_msbs_coils coils;
  ds_field_map_spec spec;
  ds_field_map *map;
  unsigned long last_use;
} map_cache[MAP_CACHE_SIZE];
static unsigned long map_cache_clock;
static pthread_mutex_t map_cache_lock = PTHREAD_MUTEX_INITIALIZER;

static int same_key(const struct map_cache_entry *e, const ds_msbs_coils *g, const ds_field_map_spec *s) {
  return e->map && memcmp(&e->coils, g, sizeof *g) == 0 && e->spec.half_width_m == s->half_width_m &&
         e->spec.stations == s->stations && e->spec.degree == s->degree;
}

/* A new reference to the cached maps of (g, s), or NULL. Call with the lock held. */
static ds_field_map *cache_find(const ds_msbs_coils *g, const ds_field_map_spec *s) {
  for (int i = 0; i < MAP_CACHE_SIZE; i++)
    if (same_key(&map_cache[i], g, s)) {
      map_cache[i].last_use = ++map_cache_clock;
      ds_field_map_retain(map_cache[i].map);
      return map_cache[i].map;
    }
  return NULL;
}

static ds_status build_map(const ds_msbs *f, ds_field_map **out, ds_error *err) {
  ds_circuit c[DS_MSBS_NCIRCUITS];
  ds_field_map_spec s;
  ds_status st = ds_msbs_coils_check(&f->coils, err);
  if (st != DS_OK) return st;
  map_spec_of(f, &s);
  int rc = pthread_mutex_lock(&map_cache_lock);
  assert(rc == 0);
  *out = cache_find(&f->coils, &s);
  rc = pthread_mutex_unlock(&map_cache_lock);
  assert(rc == 0);
  if (*out) return DS_OK;
  ds_field_map *built = NULL;
  ds_msbs_circuits(&f->coils, c);
  if ((st = ds_field_map_build(c, DS_MSBS_NCIRCUITS, &s, &built, err)) != DS_OK) return st;
  rc = pthread_mutex_lock(&map_cache_lock);
  assert(rc == 0);
  ds_field_map *evicted = NULL;
  if ((*out = cache_find(&f->coils, &s)) != NULL) {
    evicted = built;   /* another thread's arrived first: use that one */
  } else {
    int lru = 0;
    for (int i = 1; i < MAP_CACHE_SIZE; i++)
      if (map_cache[i].last_use < map_cache[lru].last_use) lru = i;
    evicted = map_cache[lru].map;
    map_cache[lru] = (struct map_cache_entry){ f->coils, s, built, ++map_cache_clock };
    ds_field_map_retain(built);   /* the table's reference; the caller's is the build's */
    *out = built;
  }
  rc = pthread_mutex_unlock(&map_cache_lock);
  assert(rc == 0);
  (void)rc;
  ds_field_map_release(evicted);
  return DS_OK;
}

ds_status ds_msbs_prepare(ds_msbs *f, ds_error *err) {
  if (map_fresh(f)) return DS_OK;
  ds_field_map *m = NULL;
  ds_status st = build_map(f, &m, err);
  if (st != DS_OK) return st;
  ds_field_map_release(f->map);
  f->map = m;
  f->map_coils = f->coils;
  map_spec_of(f, &f->map_spec);
  return DS_OK;
}

static ds_facility *msbs_clone(const ds_facility *fb) {
  ds_msbs *c = (ds_msbs *)ds_facility_clone_plain(fb);
  if (c) ds_field_map_retain(c->map);   /* the copy shares the maps */
  return &c->base;
}

static void msbs_destroy(ds_facility *fb) {
  if (!fb) return;
  ds_field_map_release(((ds_msbs *)fb)->map);
  free(fb);
}

ds_msbs *ds_msbs_new(void) { return (ds_msbs *)ds_facility_new(&ds_msbs_ops); }

static ds_status msbs_check(const ds_facility *fb, ds_error *err) {
  const ds_msbs *f = (const ds_msbs *)fb;
  ds_status st;
  if ((st = ds_msbs_coils_check(&f->coils, err)) != DS_OK) return st;
  if (f->wind && !(f->velocity > 0))
    return ds_fail(err, DS_EINVAL, "msbs: a wind-on run needs a positive velocity (or wind = false)");
  if (f->duration * f->sample_rate < 2)
    return ds_fail(err, DS_EINVAL, "msbs: the record must hold at least 2 ticks (duration × sample_rate = %g)",
                   f->duration * f->sample_rate);
  {
    double r = f->sample_rate / f->camera_frame_rate;
    if (!(r >= 1) || fabs(r - nearbyint(r)) > 1e-9 * r)
      return ds_fail(err, DS_EINVAL,
                     "msbs: camera.frame_rate %g Hz must divide the sample_rate %g Hz (a frame every whole number of ticks)",
                     f->camera_frame_rate, f->sample_rate);
  }
  if (f->forcing_amplitude > 0 && !(f->forcing_frequency < f->sample_rate / 2))
    return ds_fail(err, DS_EINVAL, "msbs: forcing.frequency %g Hz is not below the Nyquist frequency %g Hz",
                   f->forcing_frequency, f->sample_rate / 2);
  unsigned white = DS_NOISE_KIND(DS_NOISE_WHITE), tone = DS_NOISE_KIND(DS_NOISE_TONE);
  const char *whites[] = { "eps", "camera", "q", "amplifier_input", "amplifier_output", "field_map" };
  for (size_t i = 0; i < sizeof whites / sizeof whites[0]; i++)
    if ((st = ds_noise_check_kind(&fb->noise, whites[i], white, "msbs", err)) != DS_OK) return st;
  const char *tones[] = { "ripple", "vibration" };
  for (size_t i = 0; i < 2; i++) {
    if ((st = ds_noise_check_kind(&fb->noise, tones[i], tone, "msbs", err)) != DS_OK) return st;
    const ds_noise_source *s = ds_noise_find(&fb->noise, tones[i]);
    if (!s) continue;
    /* the MSBS tunnel's fan speed is not simulated: a tone needs its own frequency */
    if ((st = ds_noise_tone_check(s, 0, err)) != DS_OK) return ds_error_prefix(err, "msbs: ");
    double fz = s->frequency_hz > 0 ? s->frequency_hz : s->blades * s->rpm / 60;
    if (!(fz < f->sample_rate / 2))
      return ds_fail(err, DS_EINVAL,
                     "msbs: noise source '%s' at %g Hz is not below the Nyquist frequency %g Hz of the record",
                     tones[i], fz, f->sample_rate / 2);
  }
  return DS_OK;
}

/* ---------------------------------------------------------------- the run */

typedef struct msbs_sim {
  ds_rigid_body rb;
  ds_rb_gravity gravity;
  ds_rb_aero aero;
  const ds_field_map *map;
  const double *plant;          /* the plant's coefficients (error-free fit) */
  double *pot, *pot_target, *pot_rig;
  /* derivative polynomials (field_map.h fast path) of the potential of the
  ** currents now (start of the tick), of the tick's target, and of their
  ** difference, which decays: pot(t) = target + e^{−(t−t0)/τ} (now − target) */
  double *der_now, *der_target, *der_decay;
  /* decay, ripple and frame displacement at the RK4 stage times of a tick,
  ** t0 + j h/2 (j = 0 .. 2 substeps): three transcendentals per stage time
  ** instead of per evaluation */
  double half_step;
  int nstage;
  double tab_decay[129], tab_ripple[129], tab_vib[129];
  double t0, tau;               /* start of the tick, amplifier time constant */
  double moment;                /* V M, A m² */
  double ripple_amp, ripple_w, ripple_phase;
  double vib_amp, vib_w, vib_phase;
  double wind_x;                /* tunnel frame air velocity along x */
  int magnet_on;
  /* 1 while the sample at a tick's start is evaluated: the currents are
  ** der_now there (e = 1, target + difference), so the field is taken from
  ** der_now alone and the tick's tables need not be set up for it */
  int field_now;
} msbs_sim;

/* Frame displacement (the motor drive's vibration), tunnel z. */
static double vibration_z(const msbs_sim *s, double t) {
  return s->vib_amp != 0 ? s->vib_amp * sin(s->vib_phase + s->vib_w * t) : 0;
}

static void msbs_wind(void *ctx, double t, const double pos_m[3], double wind[3], double wind_rate[3]) {
  const msbs_sim *s = ctx;
  (void)t, (void)pos_m;
  wind[0] = s->wind_x;
  wind[1] = wind[2] = 0;
  wind_rate[0] = wind_rate[1] = wind_rate[2] = 0;
}

/* The field the core sees at time t and position x (tunnel frame). */
static double ripple_at(const msbs_sim *s, double t) {
  return s->ripple_amp != 0 ? 1 + s->ripple_amp * sin(s->ripple_phase + s->ripple_w * t) : 1;
}

static void tick_tables(msbs_sim *s, double t0) {
  s->t0 = t0;
  for (int j = 0; j < s->nstage; j++) {
    double t = t0 + j * s->half_step;
    s->tab_decay[j] = exp(-(t - t0) / s->tau);
    s->tab_ripple[j] = ripple_at(s, t);
    s->tab_vib[j] = vibration_z(s, t);
  }
}

static ds_status field_at(msbs_sim *s, double t, const double pos[3], ds_bfield *v, ds_error *err) {
  double e, rip, vib, u = (t - s->t0) / s->half_step;
  long j = lround(u);
  if (j >= 0 && j < s->nstage && fabs(u - (double)j) < 1e-6) {
    e = s->tab_decay[j], rip = s->tab_ripple[j], vib = s->tab_vib[j];
  } else {
    e = exp(-(t - s->t0) / s->tau), rip = ripple_at(s, t), vib = vibration_z(s, t);
  }
  double x[3] = { pos[0], pos[1], pos[2] - vib };
  if (!ds_field_map_contains(s->map, x))
    return ds_fail(err, DS_ERANGE,
                   "msbs: the core left the surveyed volume (±%g mm) at t = %.4f s, at (%.3f, %.3f, %.3f) mm: "
                   "the suspension lost the model",
                   ds_field_map_get_spec(s->map)->half_width_m * 1e3, t, x[0] * 1e3, x[1] * 1e3, x[2] * 1e3);
  if (s->field_now) ds_field_map_eval_derivs(s->map, s->der_now, rip, NULL, 0, x, v);
  else ds_field_map_eval_derivs(s->map, s->der_target, rip, s->der_decay, rip * e, x, v);
  return DS_OK;
}

static ds_status magnet_provider(void *ctx, const ds_rb_kin *k, ds_rb_loads *out, ds_error *err) {
  msbs_sim *s = ctx;
  if (!s->magnet_on) return DS_OK;
  ds_bfield v;
  ds_status st = field_at(s, k->t, k->pos_m, &v, err);
  if (st != DS_OK) return st;
  double m[3], F[3], T[3];
  for (int i = 0; i < 3; i++) m[i] = s->moment * k->dcm[i][0];   /* body x in the tunnel frame */
  ds_core_loads(&v, m, F, T);
  for (int i = 0; i < 3; i++) {
    out->force[i] = k->dcm[0][i] * F[0] + k->dcm[1][i] * F[1] + k->dcm[2][i] * F[2];
    out->moment[i] = k->dcm[0][i] * T[0] + k->dcm[1][i] * T[1] + k->dcm[2][i] * T[2];
  }
  return DS_OK;
}

/* Classical RK4 over [t, t + h]; no allocation (k1..k4 on the stack).
** k1_given: the derivative at (t, y) when the caller has it (the sample at
** the tick's start evaluates it), else NULL. */
static ds_status rk4_step(const ds_rigid_body *rb, double t, double h, double *y, const double *k1_given,
                          ds_error *err) {
  double k1b[DS_RB_NSTATE], k2[DS_RB_NSTATE], k3[DS_RB_NSTATE], k4[DS_RB_NSTATE], w[DS_RB_NSTATE];
  const double *k1 = k1_given;
  ds_status st;
  if (!k1) {
    if ((st = ds_rb_derivatives(rb, t, y, k1b, NULL, err)) != DS_OK) return st;
    k1 = k1b;
  }
  for (int i = 0; i < DS_RB_NSTATE; i++) w[i] = y[i] + 0.5 * h * k1[i];
  if ((st = ds_rb_derivatives(rb, t + 0.5 * h, w, k2, NULL, err)) != DS_OK) return st;
  for (int i = 0; i < DS_RB_NSTATE; i++) w[i] = y[i] + 0.5 * h * k2[i];
  if ((st = ds_rb_derivatives(rb, t + 0.5 * h, w, k3, NULL, err)) != DS_OK) return st;
  for (int i = 0; i < DS_RB_NSTATE; i++) w[i] = y[i] + h * k3[i];
  if ((st = ds_rb_derivatives(rb, t + h, w, k4, NULL, err)) != DS_OK) return st;
  for (int i = 0; i < DS_RB_NSTATE; i++) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  return DS_OK;
}

/* Channels: measured first, then the truth. */
enum {
  CH_T, CH_I0, CH_EPS = CH_I0 + DS_MSBS_NCIRCUITS, CH_CAM = CH_EPS + 3, CH_FLD = CH_CAM + 3, CH_DP = CH_FLD + 3, CH_QM,
  CH_X, CH_PHI = CH_X + 3, CH_P = CH_PHI + 3, CH_U = CH_P + 3, CH_ALPHA = CH_U + 3, CH_BETA, CH_V, CH_QBAR,
  CH_CX, CH_MAG = CH_CX + 6, CH_COUNT = CH_MAG + 6
};
static const char *const truth_names[] = { "x", "y", "z", "phi", "theta", "psi", "p", "q", "r", "u", "v", "w",
                                           "alpha", "beta", "V", "qbar", "CX", "CY", "CZ", "Cl", "Cm", "Cn",
                                           "mag_X", "mag_Y", "mag_Z", "mag_L", "mag_M", "mag_N" };
static const char *const truth_units[] = { "m", "m", "m", "rad", "rad", "rad", "rad/s", "rad/s", "rad/s",
                                           "m/s", "m/s", "m/s", "rad", "rad", "m/s", "Pa", "", "", "", "", "", "",
                                           "N", "N", "N", "N m", "N m", "N m" };

static const char *const quantity_names[DS_MSBS_NQ] = { "Bx", "By", "Bz", "Bxx", "Byx", "Bzx" };

/* The quantities q (controller.h) of each circuit at the centre per ampere. */
static void centre_quantities(const ds_field_map *m, const double *coeffs, double G[DS_MSBS_NQ][DS_MSBS_NCIRCUITS]) {
  const double zero[3] = { 0, 0, 0 };
  for (int c = 0; c < DS_MSBS_NCIRCUITS; c++) {
    ds_bfield v;
    double q[DS_MSBS_NQ];
    ds_field_map_eval(m, coeffs + (size_t)c * ds_field_map_ncoeffs(m), zero, &v);
    ds_msbs_field_quantities(&v, q);
    for (int j = 0; j < DS_MSBS_NQ; j++) G[j][c] = q[j];
  }
}

/* Force on the core (tunnel frame) at the centre, attitude dcm, for the
** currents the controller commands for the force demand Fd. */
static void centre_force(const ds_msbs_controller *c, const ds_field_map *m, const double *plant, double moment,
                         const double dcm[3][3], const double Fd[3], double by, double *pot, double F[3]) {
  double I[DS_MSBS_NCIRCUITS], mv[3], T[3];
  const double zero[3] = { 0, 0, 0 };
  ds_bfield v;
  ds_msbs_currents_for(c, Fd, by, I);
  ds_field_map_combine(m, plant, I, pot);
  ds_field_map_eval(m, pot, zero, &v);
  for (int i = 0; i < 3; i++) mv[i] = moment * dcm[i][0];
  ds_core_loads(&v, mv, F, T);
}

/* Three cameras looking at the nose from upstream through windows in the
** contraction (*assumed*: the paper says only "a camera system and dot
** tracking"): lines of sight at off_axis from the upstream axis, at
** azimuths 120° apart about it (above, and below to either side), distance D from
** the centre, aimed at the centre, image "up" towards −z. */
static ds_status camera_layout(const ds_msbs *f, ds_camera cams[3], ds_error *err) {
  const double az[3] = { -M_PI / 2, M_PI / 6, 5 * M_PI / 6 }, up[3] = { 0, 0, -1 }, target[3] = { 0, 0, 0 };
  for (int k = 0; k < 3; k++) {
    double c = cos(f->camera_off_axis), s = sin(f->camera_off_axis);
    double pos[3] = { f->camera_distance * c, f->camera_distance * s * cos(az[k]), f->camera_distance * s * sin(az[k]) };
    const double *u = up;
    const double alt[3] = { 1, 0, 0 };
    if (fabs(pos[2]) > 0.999 * f->camera_distance) u = alt;
    ds_status st = ds_camera_look_at(&cams[k], pos, target, u, f->camera_focal_length, 5.5e-6, 1280, 1024,
                                     f->camera_frame_rate, err);
    if (st != DS_OK) return ds_error_prefix(err, "msbs camera %d: ", k + 1);
  }
  return DS_OK;
}

/* Euler 3-2-1 angles of a body → tunnel rotation C_be = Rz(ψ) Ry(θ) Rx(φ). */
static void euler321_of(const double C[3][3], double *phi, double *theta, double *psi) {
  double s = -C[2][0];
  *theta = asin(s > 1 ? 1 : s < -1 ? -1 : s);
  *phi = atan2(C[2][1], C[2][2]);
  *psi = atan2(C[1][0], C[0][0]);
}

static double forcing_by(const ds_msbs *f, double t) {
  if (f->forcing_amplitude == 0) return 0;
  return f->bx * tan(f->forcing_amplitude * sin(2 * M_PI * f->forcing_frequency * t));
}

/* A random stream of this release: the source's name, with the tag of a
** wind-off release recorded alongside (":tare"), so its draws are its own. */
static void stream(ds_rng *r, const ds_run_request *req, const char *name, const char *tag) {
  char full[64];
  snprintf(full, sizeof full, "%s%s", name, tag);
  ds_rng_init_named(r, req->seed, req->run_index, full);
}

static double tone_phase(const ds_run_request *req, const char *name, const char *tag) {
  char full[64];
  snprintf(full, sizeof full, "%s%s", name, tag);
  return ds_noise_tone_phase(req->seed, req->run_index, full);
}

/* What both releases of a run share: the maps, the rig's survey of them
** (drawn once per run from the "field_map" stream), the quantities at the
** centre per ampere (rig's and true) and the controller's allocation. */
typedef struct msbs_rig {
  const ds_field_map *map;
  ds_field_map *own_map;   /* built for this run when the spec's were not prepared */
  double *measured;        /* the rig's maps: DS_MSBS_NCIRCUITS × ncoeffs */
  double Gm[DS_MSBS_NQ][DS_MSBS_NCIRCUITS], Gt[DS_MSBS_NQ][DS_MSBS_NCIRCUITS];
  double alloc[DS_MSBS_NCIRCUITS][DS_MSBS_NQ];
} msbs_rig;

static void rig_free(msbs_rig *rig) {
  free(rig->measured);
  ds_field_map_release(rig->own_map);
  memset(rig, 0, sizeof *rig);
}

static ds_status rig_prepare(const ds_msbs *f, const ds_run_request *req, msbs_rig *rig, ds_error *err) {
  ds_status st;
  memset(rig, 0, sizeof *rig);
  rig->map = ds_msbs_map(f);
  if (!rig->map) {
    if ((st = build_map(f, &rig->own_map, err)) != DS_OK) return st;
    rig->map = rig->own_map;
  }
  const size_t nc = ds_field_map_ncoeffs(rig->map);
  rig->measured = malloc(DS_MSBS_NCIRCUITS * nc * sizeof *rig->measured);
  if (!rig->measured) {
    rig_free(rig);
    return ds_fail(err, DS_ENOMEM, "out of memory");
  }
  /* the rig's maps: this run's survey */
  const ds_noise_source *fm = ds_noise_find(&f->base.noise, "field_map");
  double sigma = fm ? fm->scale * fm->sigma / f->map_survey_current : 0, gain[3] = { 0, 0, 0 };
  ds_rng r;
  ds_rng_init_named(&r, req->seed, req->run_index, "field_map");
  if (fm)
    for (int i = 0; i < 3; i++) gain[i] = fm->scale * fm->fraction_of_full_scale * ds_rng_normal(&r);
  if ((st = ds_field_map_survey(rig->map, sigma, gain, &r, rig->measured, err)) != DS_OK) {
    rig_free(rig);
    return st;
  }
  centre_quantities(rig->map, rig->measured, rig->Gm);
  centre_quantities(rig->map, ds_field_map_true_coeffs(rig->map), rig->Gt);
  if ((st = ds_msbs_allocation((const double(*)[DS_MSBS_NCIRCUITS])rig->Gm, rig->alloc, err)) != DS_OK) {
    rig_free(rig);
    return st;
  }
  return DS_OK;
}

/* One release, wind on or off, into a new data set. The rig (its survey
** and maps) is the run's, the same for both releases. */
static ds_status simulate(const ds_msbs *f, const ds_run_request *req, const msbs_rig *rig, int wind, const char *tag,
                          ds_dataset **out, ds_error *err) {
  const ds_facility *fb = &f->base;
  *out = NULL;
  ds_status st;
  size_t nticks = (size_t)floor(f->duration * f->sample_rate + 1e-9), ns = nticks + 1;

  const ds_field_map *map = rig->map;
  const double *measured = rig->measured;
  msbs_sim *s = calloc(1, sizeof *s);
  double *work = NULL;
  ds_dataset *ds = NULL;
  if (!s) return ds_fail(err, DS_ENOMEM, "out of memory");
  const size_t nc = ds_field_map_ncoeffs(map);
  const size_t nd = ds_field_map_nderivs(map);
  work = calloc(3 * nc + 3 * nd, sizeof *work);   /* zero: the tables' unused slots stay zero */
  if (!work) {
    st = ds_fail(err, DS_ENOMEM, "out of memory");
    goto done;
  }
  s->map = map;
  s->plant = ds_field_map_true_coeffs(map);
  s->pot = work, s->pot_target = work + nc, s->pot_rig = work + 2 * nc;
  s->der_now = work + 3 * nc, s->der_target = s->der_now + nd, s->der_decay = s->der_target + nd;
  s->tau = 1 / (2 * M_PI * f->amplifier_bandwidth);
  s->moment = f->core_volume * f->core_magnetization;
  const double T = 1 / f->sample_rate, h = T / f->substeps;
  s->half_step = h / 2;
  s->nstage = 2 * (int)f->substeps + 1;
  const ds_noise_set *noise = &fb->noise;
  const ds_body *body = req->body;

  /* the gas and the flow */
  ds_air air;
  if ((st = ds_air_tunnel(&air, DS_GAS_AIR, f->temperature, f->pressure, NAN, err)) != DS_OK) goto done;
  const double V = wind ? f->velocity : 0, q_true = 0.5 * air.density_kg_m3 * V * V;
  s->wind_x = -V;   /* the model faces upstream (+x): the air moves along −x */

  const double(*Gm)[DS_MSBS_NCIRCUITS] = rig->Gm, (*Gt)[DS_MSBS_NCIRCUITS] = rig->Gt;
  ds_msbs_controller ctl;
  memset(&ctl, 0, sizeof ctl);
  memcpy(ctl.alloc, rig->alloc, sizeof ctl.alloc);

  /* the body: gravity, aerodynamics, the core */
  if ((st = ds_rb_init(&s->rb, body, err)) != DS_OK) goto done;
  s->gravity.g_earth[2] = 9.80665;
  s->aero.aero = req->aero;
  s->aero.air = air;
  if ((st = ds_rb_add_provider(&s->rb, "gravity", ds_rb_gravity_provider, &s->gravity, err)) != DS_OK) goto done;
  int aero_index = -1, mag_index;
  if (req->aero) {
    aero_index = (int)s->rb.nproviders;
    if ((st = ds_rb_add_provider(&s->rb, "aero", ds_rb_aero_provider, &s->aero, err)) != DS_OK) goto done;
  }
  mag_index = (int)s->rb.nproviders;
  if ((st = ds_rb_add_provider(&s->rb, "magnet", magnet_provider, s, err)) != DS_OK) goto done;
  if (V != 0) {
    s->rb.wind = msbs_wind;
    s->rb.wind_ctx = s;
  }
  double y[DS_RB_NSTATE], ydot[DS_RB_NSTATE];
  const double zero3[3] = { 0, 0, 0 };
  ds_rb_state_init(y, zero3, zero3, f->release_roll, f->release_pitch, f->release_yaw, zero3);

  /* noise streams and tones */
  const double sig_eps = ds_noise_magnitude(noise, "eps", 0), sig_in = ds_noise_magnitude(noise, "amplifier_input", 0),
               sig_out = ds_noise_magnitude(noise, "amplifier_output", 0);
  double dp_fs = isnan(f->q_full_scale) ? 2 * 0.5 * air.density_kg_m3 * f->velocity * f->velocity : f->q_full_scale;
  const double sig_q = ds_noise_magnitude(noise, "q", dp_fs);
  const double q_factor = isnan(f->q_calibration) ? 1 / (1 - 1 / (f->contraction_ratio * f->contraction_ratio))
                                                  : f->q_calibration;
  const ds_noise_source *rip = ds_noise_find(noise, "ripple"), *vib = ds_noise_find(noise, "vibration");
  if (rip) {
    s->ripple_amp = rip->scale * rip->amplitude;
    s->ripple_w = 2 * M_PI * (rip->frequency_hz > 0 ? rip->frequency_hz : rip->blades * rip->rpm / 60);
    s->ripple_phase = tone_phase(req, "ripple", tag);
  }
  if (vib) {
    s->vib_amp = vib->scale * vib->amplitude;
    s->vib_w = 2 * M_PI * (vib->frequency_hz > 0 ? vib->frequency_hz : vib->blades * vib->rpm / 60);
    s->vib_phase = tone_phase(req, "vibration", tag);
  }
  ds_rng r_eps, r_in, r_out, r_q;
  stream(&r_eps, req, "eps", tag);
  stream(&r_in, req, "amplifier_input", tag);
  stream(&r_out, req, "amplifier_output", tag);
  stream(&r_q, req, "q", tag);
  const ds_eps eps = { sig_eps, f->eps_resolution };
  /* the cameras and the model's dots */
  ds_camera cams[3];
  ds_dot_pattern pattern;
  ds_rng r_cam;
  const double sig_px = ds_noise_magnitude(noise, "camera", 0);
  const size_t cam_every = (size_t)nearbyint(f->sample_rate / f->camera_frame_rate);
  stream(&r_cam, req, "camera", tag);
  if ((st = camera_layout(f, cams, err)) != DS_OK) goto done;
  ds_dot_pattern_default(&pattern, body->diameter_m);
  if ((st = ds_dot_pattern_check(&pattern, err)) != DS_OK) goto done;
  size_t cam_frames = 0;

  /* The model was held at release: the controller's integral state is the
  ** demand whose currents (through the rig's maps, at the rig's assumed
  ** zero yaw) give the plant's force that balances gravity and the
  ** aerodynamics at the release attitude. The force is affine in the
  ** demand, so four evaluations give it exactly. */
  ds_rb_eval ev;
  s->magnet_on = 0;
  if ((st = ds_rb_derivatives(&s->rb, 0, y, ydot, &ev, err)) != DS_OK) goto done;
  double hold[3], dcm[3][3];
  memcpy(dcm, ev.kin.dcm, sizeof dcm);
  for (int i = 0; i < 3; i++) hold[i] = -(dcm[i][0] * ev.force[0] + dcm[i][1] * ev.force[1] + dcm[i][2] * ev.force[2]);
  const ds_msbs_control_gains gains = { f->sample_rate, f->control_frequency, f->control_damping,
                                        f->control_integral_time, f->control_derivative_cutoff };
  double demand[3];
  {
    const double by0 = forcing_by(f, 0);
    double F0[3], A[3][3], rhs[3];
    ds_msbs_controller_init(&ctl, &gains, body->mass_kg, s->moment, f->bx, 9.80665, zero3);
    centre_force(&ctl, map, s->plant, s->moment, dcm, zero3, by0, s->pot, F0);
    for (int k = 0; k < 3; k++) {
      double e[3] = { 0, 0, 0 }, Fk[3];
      e[k] = 1;
      centre_force(&ctl, map, s->plant, s->moment, dcm, e, by0, s->pot, Fk);
      for (int i = 0; i < 3; i++) A[i][k] = Fk[i] - F0[i];
    }
    for (int i = 0; i < 3; i++) rhs[i] = hold[i] - F0[i];
    if (!ds_solve3((const double(*)[3])A, rhs, demand)) {
      st = ds_fail(err, DS_EINVAL, "msbs: the coils cannot produce a force on the core at the release attitude");
      goto done;
    }
  }
  ds_msbs_controller_init(&ctl, &gains, body->mass_kg, s->moment, f->bx, 9.80665, demand);
  double I[DS_MSBS_NCIRCUITS], target[DS_MSBS_NCIRCUITS];
  ds_msbs_currents_for(&ctl, demand, forcing_by(f, 0), I);
  for (int c = 0; c < DS_MSBS_NCIRCUITS; c++)
    if (!(fabs(I[c]) <= f->amplifier_limit)) {
      st = ds_fail(err, DS_ERANGE,
                   "msbs: holding the model needs %.1f A in circuit '%s', beyond the amplifier limit of %g A "
                   "(model %g kg, core moment %.3g A m², bx %g T): use a lighter model, a stronger core or less field",
                   I[c], ds_msbs_circuit_names[c], f->amplifier_limit, body->mass_kg, s->moment, f->bx);
      goto done;
    }
  s->magnet_on = 1;

  ds = ds_dataset_new(ns);
  if (!ds) {
    st = ds_fail(err, DS_ENOMEM, "out of memory for the data set");
    goto done;
  }
  double *ch[CH_COUNT];
  {
    char name[DS_NAME_MAX];
    int k = 0;
    ch[k++] = ds_dataset_add_unset(ds, "t", "s", err);
    for (int c = 0; c < DS_MSBS_NCIRCUITS; c++) {
      snprintf(name, sizeof name, "I_%s", ds_msbs_circuit_names[c]);
      ch[k++] = ds_dataset_add_unset(ds, name, "A", err);
    }
    ch[k++] = ds_dataset_add_unset(ds, "eps_x", "m", err);
    ch[k++] = ds_dataset_add_unset(ds, "eps_y", "m", err);
    ch[k++] = ds_dataset_add_unset(ds, "eps_z", "m", err);
    ch[k++] = ds_dataset_add_unset(ds, "cam_phi", "rad", err);
    ch[k++] = ds_dataset_add_unset(ds, "cam_theta", "rad", err);
    ch[k++] = ds_dataset_add_unset(ds, "cam_psi", "rad", err);
    ch[k++] = ds_dataset_add_unset(ds, "map_Bx", "T", err);
    ch[k++] = ds_dataset_add_unset(ds, "map_By", "T", err);
    ch[k++] = ds_dataset_add_unset(ds, "map_Bz", "T", err);
    ch[k++] = ds_dataset_add_unset(ds, "dp_contraction", "Pa", err);
    ch[k++] = ds_dataset_add_unset(ds, "qbar_measured", "Pa", err);
    for (size_t j = 0; j < sizeof truth_names / sizeof truth_names[0]; j++)
      ch[k++] = ds_dataset_add_unset(ds, truth_names[j], truth_units[j], err);
    assert(k == CH_COUNT);
    for (int j = 0; j < CH_COUNT; j++)
      if (!ch[j]) {
        st = err ? err->status : DS_ENOMEM;
        goto done;
      }
  }

  const double S = body->area_m2, cbar = body->diameter_m, decay = exp(-T / s->tau);
  double ref[3] = { 0, 0, 0 };
  ds_field_map_combine(map, s->plant, I, s->pot);
  ds_field_map_derivs(map, s->pot, s->der_now);
  for (size_t k = 0;; k++) {
    const double t = (double)k * T;
    tick_tables(s, t);
    /* the sample at t sees the currents I now; the tick's target is set
    ** below (without control, the currents stay: target = now) */
    for (int c = 0; c < DS_MSBS_NCIRCUITS; c++) target[c] = I[c];
    if (!f->control) {
      /* held currents: the tick's stages see target = now, no decay (with
      ** control the tick below writes both tables whole) */
      memcpy(s->der_target, s->der_now, nd * sizeof *s->der_now);
      memset(s->der_decay, 0, nd * sizeof *s->der_decay);
    }
    s->field_now = 1;
    st = ds_rb_derivatives(&s->rb, t, y, ydot, &ev, err);
    s->field_now = 0;
    if (st != DS_OK) goto done;
    /* record the truth at t */
    const ds_rb_kin *kin = &ev.kin;
    ch[CH_T][k] = t;
    for (int i = 0; i < 3; i++) {
      ch[CH_X + i][k] = y[DS_RB_POS + i];
      ch[CH_U + i][k] = y[DS_RB_VEL + i];
      ch[CH_P + i][k] = y[DS_RB_RATE + i];
      ch[CH_MAG + i][k] = ev.each[mag_index].force[i];
      ch[CH_MAG + 3 + i][k] = ev.each[mag_index].moment[i];
    }
    ds_quat_to_euler321(y + DS_RB_QUAT, &ch[CH_PHI][k], &ch[CH_PHI + 1][k], &ch[CH_PHI + 2][k]);
    const double Va = kin->airspeed, qa = 0.5 * air.density_kg_m3 * Va * Va;
    ch[CH_ALPHA][k] = kin->alpha;
    ch[CH_BETA][k] = kin->beta;
    ch[CH_V][k] = Va;
    ch[CH_QBAR][k] = qa;
    for (int i = 0; i < 6; i++) ch[CH_CX + i][k] = 0;
    if (aero_index >= 0 && Va > 0)
      for (int i = 0; i < 3; i++) {
        ch[CH_CX + i][k] = ev.each[aero_index].force[i] / (qa * S);
        ch[CH_CX + 3 + i][k] = ev.each[aero_index].moment[i] / (qa * S * cbar);
      }
    /* the measurements at t */
    const double rip_t = s->tab_ripple[0];
    for (int c = 0; c < DS_MSBS_NCIRCUITS; c++)
      ch[CH_I0 + c][k] = I[c] * rip_t + (sig_out > 0 ? sig_out * ds_rng_normal(&r_out) : 0);
    double reading[3], frame[3] = { 0, 0, s->tab_vib[0] };
    ds_eps_measure(&eps, y + DS_RB_POS, frame, &r_eps, reading);
    for (int i = 0; i < 3; i++) ch[CH_EPS + i][k] = reading[i];
    {
      /* the field as the rig knows it: its maps at the EPS position with
      ** the recorded currents (for the reduction's magnetic moments) */
      double Irec[DS_MSBS_NCIRCUITS];
      ds_bfield vr;
      for (int c = 0; c < DS_MSBS_NCIRCUITS; c++) Irec[c] = ch[CH_I0 + c][k];
      ds_field_map_combine(map, measured, Irec, s->pot_rig);
      ds_field_map_eval_point(map, s->pot_rig, reading, &vr);
      for (int i = 0; i < 3; i++) ch[CH_FLD + i][k] = vr.B[i];
    }
    if (k % cam_every == 0) {
      /* a camera frame: the dots where the model is, seen, located, and
      ** the pose solved; held until the next frame */
      ds_dot_obs obs[DS_OBS_MAX];
      ds_pose pose;
      double nose[3];
      for (int i = 0; i < 3; i++)
        nose[i] = y[DS_RB_POS + i] - (kin->dcm[i][0] * body->cg_m[0] + kin->dcm[i][1] * body->cg_m[1] +
                                      kin->dcm[i][2] * body->cg_m[2]);
      size_t nobs = ds_camera_observe(cams, 3, &pattern, (const double(*)[3])kin->dcm, nose, f->camera_max_incidence,
                                      sig_px, &r_cam, obs);
      if ((st = ds_pose_estimate((ds_pose_method)f->camera_pose, cams, 3, &pattern, obs, nobs, sig_px, &pose, err)) !=
          DS_OK) {
        ds_error_prefix(err, "msbs: the cameras lost the model at t = %.3f s (yaw %.1f deg): ", t,
                        ch[CH_PHI + 2][k] * 180 / M_PI);
        goto done;
      }
      euler321_of((const double(*)[3])pose.R_wb, &ch[CH_CAM][k], &ch[CH_CAM + 1][k], &ch[CH_CAM + 2][k]);
      cam_frames++;
    }
    double dp = q_true * (1 - 1 / (f->contraction_ratio * f->contraction_ratio));
    if (sig_q > 0) dp += sig_q * ds_rng_normal(&r_q);
    ch[CH_DP][k] = dp;
    ch[CH_QM][k] = q_factor * dp;
    if (k == nticks) break;

    /* the controller's tick */
    if (f->control) {
      double Fd[3], cmd[DS_MSBS_NCIRCUITS];
      if (f->step_axis > 0 && t >= f->step_time) ref[f->step_axis - 1] = f->step_size;
      ds_msbs_controller_step(&ctl, reading, ref, forcing_by(f, t), Fd, cmd);
      for (int c = 0; c < DS_MSBS_NCIRCUITS; c++) {
        double v = cmd[c] + (sig_in > 0 ? sig_in * ds_rng_normal(&r_in) : 0);
        target[c] = fmax(-f->amplifier_limit, fmin(f->amplifier_limit, v));
      }
      /* linear in the currents: the difference's polynomials are the
      ** difference of the polynomials, and the end of the tick's are
      ** target + decay × difference — one combination per tick */
      ds_field_map_combine(map, s->plant, target, s->pot_target);
      ds_field_map_derivs(map, s->pot_target, s->der_target);
      ds_field_map_derivs_difference(map, s->der_now, s->der_target, s->der_decay);
    }
    /* the first stage is the sample's derivative: the same time, state and
    ** currents (the field from the currents now rather than from target +
    ** 1 × difference: the same polynomial to rounding) */
    for (int j = 0; j < (int)f->substeps; j++)
      if ((st = rk4_step(&s->rb, t + j * h, h, y, j == 0 ? ydot : NULL, err)) != DS_OK) goto done;
    for (int c = 0; c < DS_MSBS_NCIRCUITS; c++) I[c] = target[c] + (I[c] - target[c]) * decay;
    ds_field_map_derivs_decayed(map, s->der_target, decay, s->der_decay, s->der_now);
  }

  /* the camera angles between frames: linear interpolation, as the
  ** post-processing does (the camera is read after the run); after the
  ** last frame, held */
  for (int i = 0; i < 3; i++) {
    double *a = ch[CH_CAM + i];
    for (size_t k = 0; k <= nticks; k++) {
      size_t k0 = k - k % cam_every, k1 = k0 + cam_every;
      if (k == k0) continue;
      a[k] = k1 <= nticks ? a[k0] + (a[k1] - a[k0]) * (double)(k - k0) / (double)cam_every : a[k0];
    }
  }
  /* metadata: the measured flow, the test, the conditions, the body, the
  ** rig's maps, the truth (one status for the block) */
  ds_record rec = { ds, DS_OK };
  {
    /* the measured q̄ as an analyst has it: the record's mean, and V from it */
    double mean = 0;
    for (size_t k = 0; k <= nticks; k++) mean += ch[CH_QM][k];
    mean /= (double)(nticks + 1);
    ds_record_number(&rec, DS_KEY_QBAR_MEASURED, mean);
    ds_record_number(&rec, DS_KEY_VELOCITY_MEASURED, mean > 0 ? sqrt(2 * mean / air.density_kg_m3) : 0);
  }
  ds_record_text(&rec, DS_KEY_FACILITY, "msbs");
  ds_record_number(&rec, DS_KEY_WIND, wind);
  ds_record_number(&rec, DS_KEY_VELOCITY, V);
  ds_record_number(&rec, DS_KEY_RELEASE_YAW, f->release_yaw);
  ds_record_number(&rec, DS_KEY_RELEASE_PITCH, f->release_pitch);
  ds_record_number(&rec, DS_KEY_RELEASE_ROLL, f->release_roll);
  ds_record_number(&rec, DS_KEY_DENSITY, air.density_kg_m3);
  ds_record_number(&rec, DS_KEY_TEMPERATURE, air.temperature_K);
  ds_record_number(&rec, DS_KEY_PRESSURE, air.pressure_Pa);
  ds_record_number(&rec, DS_KEY_SPEED_OF_SOUND, air.speed_of_sound_m_s);
  ds_record_number(&rec, DS_KEY_MACH, V / air.speed_of_sound_m_s);
  ds_record_number(&rec, DS_KEY_QBAR, q_true);
  ds_record_number(&rec, DS_KEY_CONTRACTION_RATIO, f->contraction_ratio);
  ds_record_number(&rec, DS_KEY_Q_CALIBRATION, q_factor);
  ds_record_number(&rec, DS_KEY_GRAVITY, 9.80665);
  ds_record_free_body(&rec, body);
  ds_record_number(&rec, DS_KEY_REFERENCE_LENGTH, body->diameter_m);
  ds_record_number(&rec, DS_KEY_REFERENCE_AREA, body->area_m2);
  ds_record_inertia_cg(&rec, body);
  ds_record_number(&rec, DS_KEY_SAMPLE_RATE, f->sample_rate);
  ds_record_number(&rec, DS_KEY_SEED, (double)req->seed);
  ds_record_number(&rec, DS_KEY_RUN_INDEX, (double)req->run_index);
  ds_record_number(&rec, DS_KEY_CORE_MOMENT, s->moment);
  ds_record_number(&rec, DS_KEY_CAMERA_FRAME_RATE, f->sample_rate / (double)cam_every);
  ds_record_number(&rec, DS_KEY_CAMERA_FRAMES, (double)cam_frames);
  ds_record_text(&rec, DS_KEY_CAMERA_POSE, ds_pose_method_names[f->camera_pose]);
  ds_record_number(&rec, DS_KEY_BX, f->bx);
  /* the current recorders' white noise (A per channel): the data system's
  ** specification, with the maps what the reduction needs to know how much
  ** noise the recorded currents put in the field it computes from them */
  ds_record_number(&rec, DS_KEY_CURRENT_NOISE, sig_out);
  for (int j = 0; j < DS_MSBS_NQ; j++)
    for (int c = 0; c < DS_MSBS_NCIRCUITS; c++) {
      char key[DS_NAME_MAX];
      snprintf(key, sizeof key, DS_KEY_MAP_PREFIX "%s.%s", quantity_names[j], ds_msbs_circuit_names[c]);
      ds_record_number(&rec, key, Gm[j][c]);
    }
  ds_record_truth(&rec, req->aero);   /* a parameter the model cannot give is left out, as every facility does */
  {
    /* the plant's axial field at the centre with the holding currents:
    ** the magnetic spring of the compass needle */
    double I0[DS_MSBS_NCIRCUITS], bx_true = 0;
    ds_msbs_currents_for(&ctl, demand, 0, I0);
    for (int c = 0; c < DS_MSBS_NCIRCUITS; c++) bx_true += Gt[0][c] * I0[c];
    ds_record_number(&rec, DS_KEY_TRUTH_BX, bx_true);
    ds_record_number(&rec, DS_KEY_TRUTH_K_M, s->moment * bx_true);
    ds_record_number(&rec, DS_KEY_TRUTH_CORE_MOMENT, s->moment);
  }
  if ((st = ds_record_done(&rec, "msbs", err)) != DS_OK) goto done;
  *out = ds;
  ds = NULL;
  st = DS_OK;
done:
  ds_dataset_free(ds);
  free(work);
  free(s);
  return st;
}

static ds_status msbs_run(const ds_facility *fb, const ds_run_request *req, ds_dataset **out, ds_error *err) {
  const ds_msbs *f = (const ds_msbs *)fb;
  *out = NULL;
  ds_status st = ds_facility_check(fb, err);
  if (st != DS_OK) return st;
  if (!req->body) return ds_fail(err, DS_EINVAL, "msbs: the run needs a body");
  if ((st = ds_body_check(req->body, err)) != DS_OK) return st;
  double ns = floor(f->duration * f->sample_rate + 1e-9) + 1;
  if ((st = ds_check_sample_budget(ns, f->tare ? 2 * CH_COUNT : CH_COUNT, "msbs run", err)) != DS_OK) return st;
  ds_dataset *ds = NULL, *off = NULL;
  msbs_rig rig;
  if ((st = rig_prepare(f, req, &rig, err)) != DS_OK) return st;
  if ((st = simulate(f, req, &rig, f->wind, "", &ds, err)) != DS_OK) {
    rig_free(&rig);
    return st;
  }
  if (!f->tare) {
    rig_free(&rig);
    *out = ds;
    return DS_OK;
  }
  /* the wind-off release recorded with the run, as the TDT's tare: every
  ** channel but t as tare_<name> */
  st = simulate(f, req, &rig, 0, ":tare", &off, err);
  rig_free(&rig);
  if (st != DS_OK) {
    ds_error_prefix(err, "the wind-off release: ");
    ds_dataset_free(ds);
    return st;
  }
  for (size_t c = 0; c < off->nchannels && st == DS_OK; c++) {
    const ds_channel *chn = &off->channels[c];
    if (strcmp(chn->name, "t") == 0) continue;
    char name[DS_NAME_MAX + 8];
    snprintf(name, sizeof name, "tare_%s", chn->name);
    st = strlen(name) < DS_NAME_MAX ? ds_dataset_add_copy(ds, name, chn->unit, chn->values, err)
                                    : ds_fail(err, DS_EINVAL, "msbs: channel name '%s' too long", name);
  }
  double v;
  ds_record rec = { ds, DS_OK };
  if (st == DS_OK && ds_dataset_get_number(off, DS_KEY_TRUTH_K_M, &v)) ds_record_number(&rec, DS_KEY_TARE_TRUTH_K_M, v);
  ds_record_number(&rec, DS_KEY_TARE, 1);
  if (st == DS_OK) st = ds_record_done(&rec, "msbs", err);
  ds_dataset_free(off);
  if (st != DS_OK) {
    ds_dataset_free(ds);
    return st;
  }
  *out = ds;
  return DS_OK;
}

const ds_facility_ops ds_msbs_ops = {
  .name = "msbs",
  .clone = msbs_clone,
  .destroy = msbs_destroy,
  .run = msbs_run,
  .decl = msbs_decl,
  .ndecl = sizeof msbs_decl / sizeof msbs_decl[0],
  .spec_size = sizeof(ds_msbs),
  .doc = "NASA/ODU 6-inch magnetic suspension: the model levitated, free in yaw (compass needle)",
  .noise_sources = ds_msbs_noise_sources,
  .default_noise = ds_msbs_default_noise,
  .check = msbs_check,
};
