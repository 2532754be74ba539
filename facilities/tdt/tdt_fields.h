/*
** tdt_fields.h — the fields both TDT rigs declare alike (tdt_fo.c,
** tdt_fto.c): sampling, test gas and pivot, transducer range and gust
** scale, as ds_field rows for a spec struct T that has the members of the
** same names; and what both do with them: the gas state checked as a whole
** and the plausibility warnings of the TDT's envelope. A field the two rigs
** share is added here once.
*/
#ifndef DS_TDT_FIELDS_H
#define DS_TDT_FIELDS_H

#include <math.h>
#include <stddef.h>

#include "facility.h"
#include "tdt_rig.h"

extern const char *const ds_tdt_gases[];   /* "air", "r134a": ds_gas order */
extern const char *const ds_tdt_axes[];    /* "pitch", "yaw": ds_tdt_axis order (tdt_rig.h) */

/* Which way the model sits on the sting (tdt_rig.h, "The yaw axis"). */
#define DS_TDT_AXIS_FIELD(T)                                                                                      \
  { .name = "axis", .type = DS_FIELD_OPTION, .offset = offsetof(T, axis), .default_value = DS_TDT_AXIS_PITCH,     \
    .options = ds_tdt_axes,                                                                                       \
    .doc = "\"pitch\": the model upright; \"yaw\": rolled 90° on the sting, so the rig's pitch motion is a yaw " \
           "of the model (β = θ, r = −θ̇; the angle fields then set β)" }

/* Internal rate twice the sample rate by default: room for the anti-alias
** filter's roll-off above its fs/4 cut-off, at half the cost of 4×. */
#define DS_TDT_SAMPLING_FIELDS(T)                                                                                 \
  { .name = "oversample", .type = DS_FIELD_INTEGER, .offset = offsetof(T, oversample), .default_value = 2,       \
    .min = 1, .max = 64, .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY,                              \
    .doc = "internal simulation rate = oversample × sample_rate" },                                              \
  { .name = "filter_order", .type = DS_FIELD_INTEGER, .offset = offsetof(T, filter_order), .default_value = 4,   \
    .max = 8, .flags = DS_FIELD_GE_MIN | DS_FIELD_LE_MAX | DS_FIELD_VARY,                                         \
    .doc = "anti-alias Butterworth order on every channel: 0 (off), 2, 4, 6 or 8" }

#define DS_TDT_GAS_FIELDS(T)                                                                                      \
  { .name = "gas", .type = DS_FIELD_OPTION, .offset = offsetof(T, gas), .default_value = DS_GAS_AIR,             \
    .options = ds_tdt_gases, .doc = "test gas (ideal gas): \"air\" or \"r134a\"" },                               \
  { .name = "pressure", .offset = offsetof(T, pressure), .unit = "Pa", .default_value = 101325,                   \
    .flags = DS_FIELD_GT_MIN | DS_FIELD_VARY, .doc = "static pressure of the gas" },                               \
  { .name = "temperature", .offset = offsetof(T, temperature), .unit = "K", .default_value = 293.15,             \
    .flags = DS_FIELD_GT_MIN | DS_FIELD_VARY, .doc = "static temperature of the gas" },                            \
  { .name = "dewpoint", .offset = offsetof(T, dewpoint), .unit = "K", .default_value = NAN,                      \
    .flags = DS_FIELD_AUTO | DS_FIELD_GT_MIN | DS_FIELD_VARY,                                                     \
    .doc = "dew point of moist air, at most the temperature (auto: dry air; not with r134a)" },                  \
  { .name = "density", .offset = offsetof(T, density), .unit = "kg/m^3", .default_value = NAN,                   \
    .flags = DS_FIELD_AUTO | DS_FIELD_GT_MIN | DS_FIELD_VARY,                                                     \
    .doc = "overrides the gas density (auto: from pressure and temperature)" },                                  \
  { .name = "speed_of_sound", .offset = offsetof(T, speed_of_sound), .unit = "mps", .default_value = NAN,        \
    .flags = DS_FIELD_AUTO | DS_FIELD_GT_MIN | DS_FIELD_VARY,                                                     \
    .doc = "overrides the speed of sound (auto: from the gas and temperature)" },                                \
  { .name = "pivot", .offset = offsetof(T, pivot), .unit = "meter", .default_value = NAN, .min = -10, .max = 10,   \
    .flags = DS_FIELD_AUTO | DS_FIELD_VARY | DS_FIELD_GE_MIN | DS_FIELD_LE_MAX,                                    \
    .doc = "pitch pivot station from the nose, negative aft, within 10 m of it (auto: the CG)" }

/* turbulence_length: assumed, of the order of the model size (tunnel-grid scale) */
#define DS_TDT_TRANSDUCER_FIELDS(T)                                                                               \
  { .name = "q_full_scale", .offset = offsetof(T, q_full_scale), .unit = "Pa", .default_value = NAN,             \
    .flags = DS_FIELD_AUTO | DS_FIELD_GT_MIN | DS_FIELD_VARY, .doc = "dynamic-pressure transducer range (auto: 2 q̄)" }, \
  { .name = "turbulence_length", .offset = offsetof(T, turbulence_length), .unit = "meter", .default_value = 0.5, \
    .flags = DS_FIELD_GT_MIN | DS_FIELD_VARY,                                                                     \
    .doc = "gust length scale when `turbulence` is in the noise set (assumed)" }

/* filter_order of the SAMPLING fields is even (a cascade of biquads). */
ds_status ds_tdt_check_filter_order(double filter_order, ds_error *err);

/* The gas state of the GAS fields as a whole (ds_air_tunnel): a dew point
** above the temperature, or a dew point with R-134a, is refused. */
ds_status ds_tdt_check_gas(int gas, double temperature_K, double pressure_Pa, double dewpoint_K, ds_error *err);

/* Every noise source of a rig is read by its channel in the way its kind
** says (a kind the channel cannot take would otherwise be silently
** ignored): the NULL-ended `channels` (balance, q, encoder) take white
** noise or a tone (a tone's own fields checked too), "turbulence" a Dryden
** source. `rig` names the facility in the messages. */
ds_status ds_tdt_check_noise_kinds(const ds_noise_set *ns, const char *const channels[], const char *rig, ds_error *err);

/* The TDT's envelope warnings (ds_note_tunnel) for a run of either rig;
** frequency_hz = 0 when the rig has no drive frequency. */
void ds_tdt_plausibility(const ds_body *b, int gas, double temperature_K, double pressure_Pa, double dewpoint_K,
                         double density_override, double speed_of_sound_override, double velocity_m_s,
                         double frequency_hz, ds_note_fn note, void *ctx);

#endif
