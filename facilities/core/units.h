/*
** units.h — the unit table of the test-description language. Every quantity
** inside dynstab is SI (m, kg, s, rad, Pa, K); a unit name maps to the SI value
** of one such unit. Used by the unit globals, by units.to(), and by error
** messages that show a value in the unit the user wrote it in.
*/
#ifndef DSL_UNITS_H
#define DSL_UNITS_H

typedef struct dsl_unit {
  const char *name;
  double si;          /* SI value of one unit */
  const char *what;   /* quantity, for help and docs */
} dsl_unit;

extern const dsl_unit dsl_units[];   /* terminated by a NULL name */

/* SI value of one `name`, or 0 when unknown. */
double dsl_unit_si(const char *name);

/* Converts an SI value to `name` (handles the affine degF, degC and K);
** returns 0 and leaves *out alone when the unit is unknown. */
int dsl_unit_from_si(const char *name, double si_value, double *out);

/* Formats a number for messages: %.6g in `unit` (converted from SI) when
** the unit is known, plain SI otherwise. Returns buf. */
#include <stddef.h>
const char *dsl_format_value(char *buf, size_t size, double si_value, const char *unit);

#endif
