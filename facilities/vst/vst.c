/*
** vst.c — the Vertical Spin Tunnel facility's declaration (vst.h): every
** field once (name, unit, default, range, doc, vary), the default noise
** set, the cross-field checks and the trim speed. The run is vst_run.c.
** Values without a published source are *assumed* (docs/vst.md lists them).
*/
#include "vst.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "pose.h"
#include "vst_internal.h"

#define F(member) .offset = offsetof(ds_vst, member)
#define POS (DS_FIELD_GT_MIN)
#define NONNEG (DS_FIELD_GE_MIN)
#define V DS_FIELD_VARY

static const ds_field vst_decl[] = {
  { .name = "velocity", F(velocity), .unit = "mps", .default_value = NAN, .min = 0, .max = 25,
    .flags = POS | DS_FIELD_LE_MAX | DS_FIELD_AUTO | V,
    .doc = "release airspeed, the airspeed operator's starting point (auto: the trim speed, drag = weight)" },
  { .name = "pose", .type = DS_FIELD_OPTION, F(pose), .default_value = DS_POSE_LEAST_SQUARES,
    .options = ds_pose_method_names,
    .doc = "pose from the dots: \"paper\" (averaging and plane normals) or \"least_squares\" (bundle adjustment)" },
  { .name = "duration", F(duration), .unit = "sec", .default_value = 10, .min = 0, .flags = POS | V,
    .doc = "longest run (a wall, the floor or the top ends it sooner)" },
  { .name = "sample_rate", F(sample_rate), .unit = "Hz", .default_value = 100, .min = 0, .max = 1000,
    .flags = POS | DS_FIELD_LE_MAX | V, .doc = "camera frame rate = record rate" },
  { .name = "temperature", F(temperature), .unit = "K", .default_value = 294.261, .min = 200, .max = 350,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | V, .doc = "air temperature (default 70 degF)" },
  { .name = "dewpoint", F(dewpoint), .unit = "K", .default_value = 283.15, .min = 150, .max = 350,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_AUTO | V,
    .doc = "dew point (default 50 degF; NaN: dry air)" },
  { .name = "pressure", F(pressure), .unit = "Pa", .default_value = 101325, .min = 50000, .max = 120000,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | V, .doc = "ambient pressure (the tunnel runs at atmospheric)" },
  { .name = "max_speed", F(max_speed), .unit = "mps", .default_value = 25, .min = 0, .flags = POS,
    .doc = "the fan's sustained limit (paper: ~25 m/s)" },
  { .name = "tunnel.across_flats", F(across_flats), .unit = "ft", .default_value = 20 * 0.3048, .min = 0,
    .flags = POS, .doc = "test section across the flats of its 12 sides (paper: 20 ft)" },
  { .name = "tunnel.length", F(length), .unit = "ft", .default_value = 25 * 0.3048, .min = 0, .flags = POS,
    .doc = "test section length (paper: 25 ft); the floor and top end a run" },
  { .name = "release.roll_sd", F(release_roll_sd), .unit = "deg", .default_value = 30 * M_PI / 180, .min = 0,
    .flags = NONNEG | V, .doc = "1-sigma of RX at release (*assumed*)" },
  { .name = "release.pitch", F(release_pitch), .unit = "deg", .default_value = 10 * M_PI / 180, .min = -M_PI / 3,
    .max = M_PI / 3, .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | V, .doc = "mean RY at release (*assumed*)" },
  { .name = "release.pitch_sd", F(release_pitch_sd), .unit = "deg", .default_value = 3 * M_PI / 180, .min = 0,
    .flags = NONNEG | V, .doc = "1-sigma of RY at release (*assumed*)" },
  { .name = "release.yaw", F(release_yaw), .unit = "deg", .default_value = 0, .min = -M_PI / 3, .max = M_PI / 3,
    .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | V, .doc = "mean RZ at release" },
  { .name = "release.yaw_sd", F(release_yaw_sd), .unit = "deg", .default_value = 3 * M_PI / 180, .min = 0,
    .flags = NONNEG | V, .doc = "1-sigma of RZ at release (*assumed*)" },
  { .name = "release.rate_sd", F(release_rate_sd), .unit = "deg", .default_value = 5 * M_PI / 180, .min = 0,
    .flags = NONNEG | V, .doc = "1-sigma of each body rate at release, per second (*assumed*)" },
  { .name = "release.speed_sd", F(release_speed_sd), .unit = "mps", .default_value = 0.05, .min = 0,
    .flags = NONNEG | V, .doc = "1-sigma of each velocity component at release, tunnel frame (*assumed*)" },
  { .name = "operator.closed", .type = DS_FIELD_BOOLEAN, F(operator_closed), .default_value = 1,
    .doc = "the airspeed operator's loop is closed (false: the fan holds the release speed)" },
  { .name = "operator.delay", F(operator_delay), .unit = "sec", .default_value = 0.3, .min = 0, .max = 5,
    .flags = NONNEG | DS_FIELD_LE_MAX | V, .doc = "reaction delay (*assumed*)" },
  { .name = "operator.gain", F(operator_gain), .default_value = 1.0, .min = 0, .flags = NONNEG | V,
    .doc = "airspeed change per metre of height error, m/s per m (*assumed*)" },
  { .name = "operator.rate_gain", F(operator_rate_gain), .default_value = 1.0, .min = 0, .flags = NONNEG | V,
    .doc = "airspeed change per m/s of the model's sink rate, m/s per m/s (*assumed*)" },
  { .name = "operator.integral", F(operator_integral), .default_value = 0.1, .min = 0, .flags = NONNEG | V,
    .doc = "airspeed change per metre-second of height error, m/s per m s (*assumed*)" },
  { .name = "operator.dead_band", F(operator_dead_band), .unit = "meter", .default_value = 0.15, .min = 0,
    .flags = NONNEG | V, .doc = "height error the operator ignores (*assumed*)" },
  { .name = "operator.period", F(operator_period), .unit = "sec", .default_value = 0.1, .min = 0, .flags = POS | V,
    .doc = "interval between the operator's adjustments (rounded to whole samples; *assumed*)" },
  { .name = "fan.time_constant", F(fan_time_constant), .unit = "sec", .default_value = 1.0, .min = 0,
    .flags = POS | V, .doc = "lag of the flow behind the fan command (*assumed*)" },
  { .name = "fan.rpm_per_speed", F(fan_rpm_per_speed), .default_value = 12, .min = 0, .flags = POS | V,
    .doc = "fan speed per unit airspeed, rpm per m/s (*assumed*)" },
  { .name = "camera.max_incidence", F(camera_max_incidence), .unit = "deg", .default_value = 80 * M_PI / 180,
    .min = 0, .max = M_PI, .flags = POS | DS_FIELD_LE_MAX,
    .doc = "a dot is seen when its normal is within this angle of the line of sight (*assumed*)" },
  { .name = "q_full_scale", F(q_full_scale), .unit = "Pa", .default_value = 1000, .min = 0, .flags = POS | V,
    .doc = "dynamic-pressure transducer full scale (its white noise is a fraction of it)" },
};
#undef F
#undef POS
#undef NONNEG
#undef V

static const char *const vst_noise_sources[] = { "camera",      "q",        "fan_tone", "turbulence", "operator",
                                                 "release",     "temperature", "dewpoint", "pressure", NULL };

void ds_vst_default_noise(ds_noise_set *ns) {
  memset(ns, 0, sizeof *ns);
  ds_noise_source s;
  memset(&s, 0, sizeof s);
  s.scale = 1;
  s.kind = DS_NOISE_WHITE;
  /* methods.md defaults; *assumed* where it says so */
  snprintf(s.name, sizeof s.name, "camera");
  s.sigma = 0.2;   /* px */
  ds_noise_put(ns, &s, NULL);
  snprintf(s.name, sizeof s.name, "q");
  s.sigma = 0;
  s.fraction_of_full_scale = 0.0005;
  ds_noise_put(ns, &s, NULL);
  s.fraction_of_full_scale = 0;
  snprintf(s.name, sizeof s.name, "operator");
  s.sigma = 0.05;   /* m/s per adjustment */
  ds_noise_put(ns, &s, NULL);
  snprintf(s.name, sizeof s.name, "release");
  s.sigma = 1;      /* factor on the release.*_sd fields */
  ds_noise_put(ns, &s, NULL);
  snprintf(s.name, sizeof s.name, "temperature");
  s.sigma = 0.1;    /* K */
  ds_noise_put(ns, &s, NULL);
  snprintf(s.name, sizeof s.name, "dewpoint");
  s.sigma = 0.2;    /* K */
  ds_noise_put(ns, &s, NULL);
  snprintf(s.name, sizeof s.name, "pressure");
  s.sigma = 5;      /* Pa */
  ds_noise_put(ns, &s, NULL);
  memset(&s, 0, sizeof s);
  s.scale = 1;
  snprintf(s.name, sizeof s.name, "fan_tone");
  s.kind = DS_NOISE_TONE;
  s.amplitude = 0.01;
  s.blades = 4;
  ds_noise_put(ns, &s, NULL);
  memset(&s, 0, sizeof s);
  s.scale = 1;
  snprintf(s.name, sizeof s.name, "turbulence");
  s.kind = DS_NOISE_DRYDEN;
  s.intensity = 0.007;
  s.length_scale_m = 1.5;
  ds_noise_put(ns, &s, NULL);
}

static ds_status vst_check(const ds_facility *fb, ds_error *err) {
  const ds_vst *f = (const ds_vst *)fb;
  ds_status st;
  static const struct { const char *name; unsigned kinds; } k[] = {
    { "camera", DS_NOISE_KIND(DS_NOISE_WHITE) },
    { "q", DS_NOISE_KIND(DS_NOISE_WHITE) },
    { "fan_tone", DS_NOISE_KIND(DS_NOISE_TONE) },
    { "turbulence", DS_NOISE_KIND(DS_NOISE_DRYDEN) },
    { "operator", DS_NOISE_KIND(DS_NOISE_WHITE) },
    { "release", DS_NOISE_KIND(DS_NOISE_WHITE) },
    { "temperature", DS_NOISE_KIND(DS_NOISE_WHITE) | DS_NOISE_KIND(DS_NOISE_BIAS) },
    { "dewpoint", DS_NOISE_KIND(DS_NOISE_WHITE) | DS_NOISE_KIND(DS_NOISE_BIAS) },
    { "pressure", DS_NOISE_KIND(DS_NOISE_WHITE) | DS_NOISE_KIND(DS_NOISE_BIAS) },
  };
  for (size_t i = 0; i < sizeof k / sizeof k[0]; i++)
    if ((st = ds_noise_check_kind(&fb->noise, k[i].name, k[i].kinds, "vst", err)) != DS_OK) return st;
  const ds_noise_source *tone = ds_noise_find(&fb->noise, "fan_tone");
  if (tone && (st = ds_noise_tone_check(tone, 1, err)) != DS_OK) return st;
  if (!isnan(f->dewpoint) && f->dewpoint > f->temperature)
    return ds_fail(err, DS_EINVAL, "field 'dewpoint' (%.2f K) must not exceed 'temperature' (%.2f K)", f->dewpoint,
                   f->temperature);
  if (!isnan(f->velocity) && f->velocity > f->max_speed)
    return ds_fail(err, DS_EINVAL, "field 'velocity' (%g m/s) exceeds 'max_speed' (%g m/s)", f->velocity,
                   f->max_speed);
  if (f->dots.n) {
    if ((st = ds_dot_pattern_check(&f->dots, err)) != DS_OK) return ds_error_prefix(err, "field 'dots': "), st;
  }
  return DS_OK;
}

const ds_facility_ops ds_vst_ops = {
  .name = "vst",
  .clone = ds_facility_clone_plain,
  .destroy = ds_facility_destroy_plain,
  .run = ds_vst_run,
  .decl = vst_decl,
  .ndecl = sizeof vst_decl / sizeof vst_decl[0],
  .spec_size = sizeof(ds_vst),
  .doc = "Vertical Spin Tunnel free flight: operators, fan, cameras tracking dots, Table-1 records",
  .noise_sources = vst_noise_sources,
  .default_noise = ds_vst_default_noise,
  .check = vst_check,
};

ds_vst *ds_vst_new(void) { return (ds_vst *)ds_facility_new(&ds_vst_ops); }

ds_status ds_vst_trim_speed(const ds_body *body, const ds_aero *aero, double rho, double *v, ds_error *err) {
  assert(body && aero && v);
  ds_aero_state s;
  memset(&s, 0, sizeof s);
  ds_aero_coeffs c;
  ds_status st = ds_aero_eval(aero, &s, &c, NULL, NULL, err);
  if (st != DS_OK) return st;
  if (!(c.CX < 0))
    return ds_fail(err, DS_EINVAL, "the model has no drag at zero incidence (CX = %g); give 'velocity'", c.CX);
  *v = sqrt(2 * body->mass_kg * DS_VST_GRAVITY / (rho * body->area_m2 * -c.CX));
  return DS_OK;
}
