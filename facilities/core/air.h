/*
** air.h — the test gas: dry and moist air (density from temperature,
** pressure and dew point), R-134a heavy gas for the TDT, Sutherland
** viscosity, speed of sound, Mach and Reynolds numbers, and the 1976 US
** Standard Atmosphere (to 32 km geopotential) for free flight outside a
** tunnel. Sources and assumptions: docs/methods.md, "Air and test gases".
*/
#ifndef DS_AIR_H
#define DS_AIR_H

#include "ds_status.h"

typedef enum ds_gas { DS_GAS_AIR, DS_GAS_R134A } ds_gas;

typedef struct ds_air {
  ds_gas gas;
  double temperature_K;
  double pressure_Pa;
  double dewpoint_K;          /* NaN for a dry gas */
  double vapour_pressure_Pa;  /* partial pressure of water vapour (0 when dry) */
  double density_kg_m3;
  double viscosity_Pa_s;
  double speed_of_sound_m_s;
  double gas_constant_J_kgK;  /* effective specific gas constant p / (ρ T) */
  double gamma;               /* ratio of specific heats */
} ds_air;

/* Specific gas constants (J/kg/K). */
#define DS_R_DRY_AIR 287.0531    /* 1976 US Standard Atmosphere: 8314.32 / 28.9644 */
#define DS_R_WATER 461.523       /* 8314.46 / 18.01528 */
#define DS_R_R134A 81.4904       /* 8314.46 / 102.03 */

/* Tunnel conditions. dewpoint_K = NaN means dry air; a dew point above the
** temperature is an error (supersaturated), as is one given for R-134a. */
ds_status ds_air_tunnel(ds_air *a, ds_gas gas, double temperature_K, double pressure_Pa,
                        double dewpoint_K, ds_error *err);

/* 1976 US Standard Atmosphere at geometric altitude h (m, −5 km ≤ h, and
** geopotential altitude ≤ 32 km; DS_ERANGE beyond). Dry air. */
ds_status ds_air_standard(ds_air *a, double altitude_m, ds_error *err);
/* The two numbers a flight's equations of motion need from the standard
** atmosphere at h — density and speed of sound, equal to the bit to
** ds_air_standard's — without the rest of the gas state (viscosity is a
** second pow()); called at every right-hand side evaluation. */
ds_status ds_air_standard_flow(double altitude_m, double *density_kg_m3, double *speed_of_sound_m_s, ds_error *err);

double ds_air_mach(const ds_air *a, double speed_m_s);
/* Reynolds number V L ρ / μ. */
double ds_air_reynolds(const ds_air *a, double speed_m_s, double length_m);
double ds_air_dynamic_pressure(const ds_air *a, double speed_m_s);

/* Saturation vapour pressure over water (Pa) at T (K): Buck (1981, 1996
** constants), e = 611.21 exp((18.678 − t/234.5) t / (257.14 + t)), t in °C. */
double ds_saturation_vapour_pressure(double temperature_K);
/* Sutherland's law for air: μ = 1.716e-5 (T/273.15)^1.5 (273.15 + 110.4)/(T + 110.4). */
double ds_sutherland_viscosity(double temperature_K);

#endif
