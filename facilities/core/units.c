/*
** units.c — the unit table (units.h). Conversion factors are exact where the
** definition is exact (inch, ft, lbm, lbf) and from NIST SP 811 otherwise.
*/
#include "units.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define LBM_KG 0.45359237
#define G0 9.80665
#define FT_M 0.3048

const dsl_unit dsl_units[] = {
  { "deg", M_PI / 180.0, "angle" },
  { "rad", 1.0, "angle" },
  { "inch", 0.0254, "length" },
  { "ft", FT_M, "length" },
  { "meter", 1.0, "length" },
  { "cm", 0.01, "length" },
  { "mm", 0.001, "length" },
  { "sec", 1.0, "time" },
  { "msec", 0.001, "time" },
  { "Hz", 1.0, "frequency (cycles per second)" },
  { "rpm", 2.0 * M_PI / 60.0, "angular speed (rad/s)" },
  { "kg", 1.0, "mass" },
  { "lbm", LBM_KG, "mass" },
  { "slug", LBM_KG * G0 / FT_M, "mass" },
  { "N", 1.0, "force" },
  { "lbf", LBM_KG * G0, "force" },
  { "Pa", 1.0, "pressure" },
  { "kPa", 1000.0, "pressure" },
  { "psf", LBM_KG * G0 / (FT_M * FT_M), "pressure" },
  { "psi", LBM_KG * G0 / (0.0254 * 0.0254), "pressure" },
  { "mps", 1.0, "speed" },
  { "fps", FT_M, "speed" },
  { "knot", 1852.0 / 3600.0, "speed" },
  { "tesla", 1.0, "magnetic flux density" },
  { "gauss", 1e-4, "magnetic flux density" },
  { "ampere", 1.0, "electric current" },
  { NULL, 0, NULL },
};

double dsl_unit_si(const char *name) {
  for (const dsl_unit *u = dsl_units; u->name; u++)
    if (strcmp(u->name, name) == 0) return u->si;
  return 0.0;
}

int dsl_unit_from_si(const char *name, double si_value, double *out) {
  if (strcmp(name, "K") == 0) {
    *out = si_value;
    return 1;
  }
  if (strcmp(name, "degC") == 0) {
    *out = si_value - 273.15;
    return 1;
  }
  if (strcmp(name, "degF") == 0) {
    *out = si_value * 9.0 / 5.0 - 459.67;
    return 1;
  }
  double si = dsl_unit_si(name);
  if (si == 0.0) return 0;
  *out = si_value / si;
  return 1;
}

const char *dsl_format_value(char *buf, size_t size, double si_value, const char *unit) {
  /* A unit that is no name of the table ("N m", "kg/m^3") is an SI label:
  ** the value is shown as it is, with the label. */
  double shown = si_value;
  const char *label = unit && *unit ? unit : NULL;
  if (label) dsl_unit_from_si(label, si_value, &shown);
  char num[40];
  if (isnan(shown))
    snprintf(num, sizeof num, "NaN");   /* printf's "-nan" says nothing to a user */
  else
    snprintf(num, sizeof num, "%.6g", shown);
  if (label && !isnan(shown))
    snprintf(buf, size, "%s %s", num, label);
  else
    snprintf(buf, size, "%s", num);
  return buf;
}
