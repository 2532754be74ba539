/*
** units_si.h — unit strings as data systems write them ("deg/s", "ft/s",
** "psf", "degF", "lbf ft", "rpm", "knots") converted to SI, through
** UDUNITS-2 (docs/dependencies.md). Used by the CSV reader for channel
** headers and by design files for factor columns.
**
** Every value inside dynstab is SI (m, kg, s, rad, Pa, K, N); a file written
** in engineering units is converted when it is read, or refused naming the
** unit, never kept silently (issue 15). UDUNITS-2 parses the unit algebra
** (products, quotients, powers, prefixes, affine temperatures); a short
** alias table adds the spellings of wind-tunnel files that it does not know
** or reads otherwise ("deg" is not a UDUNITS name; "mph" there is the
** milliphot; "g" is the gram, which in an accelerometer file is almost
** certainly the standard gravity, so "g" is refused as ambiguous).
**
** The SI unit is named as an engineer writes it: rad, rad/s, rad/s^2, m,
** m/s, m/s^2, Pa, N, N m, K, kg, kg m^2, s, Hz, 1 (dimensionless), and for
** any other dimension the name UDUNITS gives its base-unit product (V,
** m2.kg.s-3, ...). Angles stay angles: UDUNITS keeps the radian in a unit's
** definition, so rpm becomes rad/s, not Hz.
**
** The unit database is read on first use of a unit that is not already an
** SI name (~20 ms); the SI names dynstab writes itself convert without it.
** Calls are serialised by a mutex (UDUNITS-2 is not thread-safe).
*/
#ifndef DS_UNITS_SI_H
#define DS_UNITS_SI_H

#include <stddef.h>

#include "ds_status.h"

/* What converting from `unit` to SI does. */
typedef struct ds_unit_si {
  char si_unit[64];   /* the SI unit's name ("rad/s"); the unit itself when identity */
  int identity;       /* 1: values are already SI (unit is an SI name) */
  int dimensionless;  /* 1: "", "-", "1", "%" and the like */
  int is_time;        /* 1: convertible to seconds */
} ds_unit_si;

/* Looks `unit` up. DS_EINVAL with a sentence naming the unit when UDUNITS-2
** cannot parse it, when it is ambiguous ("g") or a time stamp / logarithmic
** unit, which has no SI scale. */
ds_status ds_unit_to_si(const char *unit, ds_unit_si *out, ds_error *err);

/* Converts n values in place from `unit` to SI (affine units such as degF
** included) and writes the SI unit's name to out (may be NULL). */
ds_status ds_unit_convert_to_si(const char *unit, double *values, size_t n, ds_unit_si *out, ds_error *err);

#endif
