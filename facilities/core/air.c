/*
** air.c — gas properties and the 1976 US Standard Atmosphere (air.h).
*/
#include "air.h"

#include <assert.h>
#include <math.h>

double ds_saturation_vapour_pressure(double T) {
  double t = T - 273.15;
  return 611.21 * exp((18.678 - t / 234.5) * (t / (257.14 + t)));
}

double ds_sutherland_viscosity(double T) {
  const double mu0 = 1.716e-5, T0 = 273.15, S = 110.4;
  return mu0 * pow(T / T0, 1.5) * (T0 + S) / (T + S);
}

/* R-134a vapour near ambient (assumed fit, docs/methods.md): NIST's
** dilute-gas values are about 11.0 µPa s at 0 °C and 11.9 µPa s at 25 °C. */
static double r134a_viscosity(double T) { return 1.19e-5 + 3.6e-8 * (T - 298.15); }

ds_status ds_air_tunnel(ds_air *a, ds_gas gas, double T, double p, double Td, ds_error *err) {
  assert(a);
  if (!(T > 0) || !isfinite(T)) return ds_fail(err, DS_EINVAL, "temperature must be positive (got %g K)", T);
  /* Sutherland's law and the ideal gas hold well below this; past it the
  ** viscosity overflows long before the model means anything */
  if (T > 5000) return ds_fail(err, DS_EINVAL, "temperature must be below 5000 K, where the gas models end (got %g K)", T);
  if (!(p > 0) || !isfinite(p)) return ds_fail(err, DS_EINVAL, "pressure must be positive (got %g Pa)", p);
  a->gas = gas;
  a->temperature_K = T;
  a->pressure_Pa = p;
  a->dewpoint_K = Td;
  a->vapour_pressure_Pa = 0;
  if (gas == DS_GAS_R134A) {
    if (!isnan(Td))
      return ds_fail(err, DS_EINVAL, "a dew point applies to air, not to R-134a (the heavy gas is dry)");
    /* Ideal gas: at 1 atm and 300 K the compressibility of R-134a vapour is
    ** Z ≈ 0.98, so densities are ~2 % low at atmospheric pressure; the TDT
    ** runs at reduced pressure where Z is closer to 1. */
    a->gas_constant_J_kgK = DS_R_R134A;
    a->gamma = 1.12;
    a->density_kg_m3 = p / (DS_R_R134A * T);
    a->viscosity_Pa_s = r134a_viscosity(T);
  } else {
    double pv = 0;
    if (!isnan(Td)) {
      if (!(Td > 0)) return ds_fail(err, DS_EINVAL, "dew point must be positive (got %g K)", Td);
      if (Td > T + 1e-9)
        return ds_fail(err, DS_EINVAL, "dew point %.2f K is above the temperature %.2f K (supersaturated air)", Td, T);
      pv = ds_saturation_vapour_pressure(Td);
      if (pv >= p) return ds_fail(err, DS_EINVAL, "vapour pressure %g Pa exceeds the total pressure %g Pa", pv, p);
    }
    a->vapour_pressure_Pa = pv;
    /* Dalton: dry air and vapour each fill the volume at their partial pressure. */
    a->density_kg_m3 = (p - pv) / (DS_R_DRY_AIR * T) + pv / (DS_R_WATER * T);
    a->gas_constant_J_kgK = p / (a->density_kg_m3 * T);
    /* Mixture γ from the molar heat capacities (cp/R: dry air 3.5, water
    ** vapour ≈ 4.04 near ambient); vapour changes γ by < 0.3 %. */
    double xv = pv / p, cp = (1 - xv) * 3.5 + xv * 4.04;
    a->gamma = cp / (cp - 1);
    /* Humidity changes air's viscosity by < 0.5 % at tunnel conditions:
    ** ignored (Sutherland for dry air). */
    a->viscosity_Pa_s = ds_sutherland_viscosity(T);
  }
  a->speed_of_sound_m_s = sqrt(a->gamma * a->gas_constant_J_kgK * T);
  return DS_OK;
}

/* 1976 US Standard Atmosphere, geopotential layers to 32 km: temperature
** and pressure at geometric altitude h. */
static ds_status standard_tp(double h, double *T_out, double *p_out, ds_error *err) {
  static const double Hb[4] = { 0, 11000, 20000, 32000 };
  static const double Lb[3] = { -0.0065, 0.0, 0.001 };
  const double r0 = 6356766.0, g0 = 9.80665, Rstar = 8314.32, M0 = 28.9644;
  if (!isfinite(h) || h < -5000)
    return ds_fail(err, DS_ERANGE, "altitude %g m is below the standard atmosphere's range (-5 km)", h);
  double H = r0 * h / (r0 + h);
  if (H > Hb[3])
    return ds_fail(err, DS_ERANGE,
                   "altitude %.0f m (geopotential %.0f m) is above the modelled standard atmosphere (32 km)", h, H);
  double Tb = 288.15, pb = 101325.0;
  if (H <= Hb[1]) {
    /* The troposphere, where nearly every flight is (this runs at every
    ** right-hand side evaluation and output sample): the loop's first layer
    ** below written out, the same operations on the same constants, so the
    ** same bits, without the loop's indexing and the exponent's division
    ** (folded here). */
    const double dH = (H < Hb[1] ? H : Hb[1]) - Hb[0], T = Tb + Lb[0] * dH;
    *T_out = T, *p_out = pb * pow(Tb / T, g0 * M0 / (Rstar * Lb[0]));
    return DS_OK;
  }
  int layer = 0;
  for (;;) {
    double top = Hb[layer + 1];
    double dH = (H < top || layer == 2 ? H : top) - Hb[layer];
    double T = Tb + Lb[layer] * dH;
    double p = Lb[layer] == 0 ? pb * exp(-g0 * M0 * dH / (Rstar * Tb))
                              : pb * pow(Tb / T, g0 * M0 / (Rstar * Lb[layer]));
    if (H <= top || layer == 2) {
      *T_out = T, *p_out = p;
      return DS_OK;
    }
    Tb = T;
    pb = p;
    layer++;
  }
}

ds_status ds_air_standard(ds_air *a, double h, ds_error *err) {
  assert(a);
  double T, p;
  ds_status st = standard_tp(h, &T, &p, err);
  if (st != DS_OK) return st;
  st = ds_air_tunnel(a, DS_GAS_AIR, T, p, NAN, err);
  if (st == DS_OK) a->gamma = 1.4, a->speed_of_sound_m_s = sqrt(1.4 * DS_R_DRY_AIR * T);
  return st;
}

ds_status ds_air_standard_flow(double h, double *density_kg_m3, double *speed_of_sound_m_s, ds_error *err) {
  double T, p;
  ds_status st = standard_tp(h, &T, &p, err);
  if (st != DS_OK) return st;
  /* ds_air_tunnel's checks and dry-air density (its vapour term is + 0),
  ** and ds_air_standard's speed of sound: the same values to the bit. */
  if (!(T > 0) || T > 5000 || !(p > 0))
    return ds_fail(err, DS_EINVAL, "standard atmosphere: temperature %g K, pressure %g Pa out of the gas model's range", T, p);
  *density_kg_m3 = p / (DS_R_DRY_AIR * T);
  *speed_of_sound_m_s = sqrt(1.4 * DS_R_DRY_AIR * T);
  return DS_OK;
}

double ds_air_mach(const ds_air *a, double V) { return V / a->speed_of_sound_m_s; }
double ds_air_reynolds(const ds_air *a, double V, double L) { return a->density_kg_m3 * V * L / a->viscosity_Pa_s; }
double ds_air_dynamic_pressure(const ds_air *a, double V) { return 0.5 * a->density_kg_m3 * V * V; }
