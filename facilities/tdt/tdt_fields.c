/*
** tdt_fields.c — what both TDT rigs do with their shared fields
** (tdt_fields.h).
*/
#include "tdt_fields.h"

#include "air.h"

const char *const ds_tdt_gases[] = { "air", "r134a", NULL };
const char *const ds_tdt_axes[] = { "pitch", "yaw", NULL };

ds_status ds_tdt_check_filter_order(double order, ds_error *err) {
  if ((int)order % 2 != 0)
    return ds_fail(err, DS_EINVAL, "field 'filter_order' must be 0 (off), 2, 4, 6 or 8 (got %g)", order);
  return DS_OK;
}

ds_status ds_tdt_check_gas(int gas, double T, double p, double Td, ds_error *err) {
  ds_air state;
  ds_status st = ds_air_tunnel(&state, gas, T, p, Td, err);
  if (st != DS_OK) ds_error_prefix(err, "fields 'gas', 'temperature', 'pressure', 'dewpoint': ");
  return st;
}

/* The TDT's envelope, for warnings: Mach 0.03 (≈ 10 m/s, where a
** balance-sized model's loads vanish in the noise) to 1.2 (the tunnel's top
** speed); Reynolds number on a model diameter 1e4 to 3e7 (R-134a at full
** pressure on a 0.3 m model is ~1e7); reduced frequency 1e-3 to 1. */
static const ds_tunnel_range tdt_range = { 0.03, 1.2, 1e4, 3e7, 1e-3, 1 };

void ds_tdt_plausibility(const ds_body *b, int gas, double T, double p, double Td, double rho_override,
                         double a_override, double V, double frequency_hz, ds_note_fn note, void *ctx) {
  ds_air state;
  ds_error err;
  if (ds_air_tunnel(&state, gas, T, p, Td, &err) != DS_OK) return;   /* the check says why */
  double rho = isnan(rho_override) ? state.density_kg_m3 : rho_override;
  double a = isnan(a_override) ? state.speed_of_sound_m_s : a_override;
  ds_note_tunnel("TDT", &tdt_range, b, V, rho, a, state.viscosity_Pa_s, frequency_hz, note, ctx);
}

ds_status ds_tdt_check_noise_kinds(const ds_noise_set *ns, const char *const channels[], const char *rig, ds_error *err) {
  const unsigned white_or_tone = DS_NOISE_KIND(DS_NOISE_WHITE) | DS_NOISE_KIND(DS_NOISE_TONE);
  ds_status st = DS_OK;
  for (int c = 0; channels[c] && st == DS_OK; c++) {
    st = ds_noise_check_kind(ns, channels[c], white_or_tone, rig, err);
    const ds_noise_source *src = ds_noise_find(ns, channels[c]);
    if (st == DS_OK && src && src->kind == DS_NOISE_TONE && (st = ds_noise_tone_check(src, 0, err)) != DS_OK)
      ds_error_prefix(err, "%s: ", rig);
  }
  if (st == DS_OK) st = ds_noise_check_kind(ns, "turbulence", DS_NOISE_KIND(DS_NOISE_DRYDEN), rig, err);
  return st;
}
