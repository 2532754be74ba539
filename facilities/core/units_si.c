/*
** units_si.c — unit strings to SI through UDUNITS-2 (units_si.h).
**
** A unit string is first rewritten token by token with the alias table (the
** spellings of wind-tunnel files UDUNITS does not know), then parsed by
** UDUNITS-2; its definition (UT_DEFINITION: "0.3048 m.s-1", "0.5556 K @
** 459.67") tells whether it is an angle (UDUNITS keeps "rad" there) and
** gives the base-unit product that names SI units outside the table below.
*/
#include "units_si.h"

#include <ctype.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <udunits2.h>

/* Spellings of DAQ and wind-tunnel files, as UDUNITS expressions. */
static const struct { const char *alias, *udunits; } aliases[] = {
  { "deg", "degree" },     { "degs", "degree" },        { "Deg", "degree" },
  { "psf", "(lbf/ft^2)" }, { "PSF", "(lbf/ft^2)" },     { "psfa", "(lbf/ft^2)" },
  { "fps", "(ft/s)" },     { "mps", "(m/s)" },          { "mph", "(mile/hour)" },
  { "RPM", "rpm" },        { "lbm", "lb" },             { "kts", "knot" },
  { "KTS", "knot" },       { "g0", "(9.80665 m/s^2)" }, { NULL, NULL },
};

/* Names that stand for no unit at all. */
static const char *const no_unit[] = { "", "-", "1", "nd", "ND", "none", "N/A", "n/a", NULL };

/* SI names dynstab writes itself: identity, no database needed. */
static const char *const si_names[] = {
  "s", "rad", "rad/s", "rad/s^2", "m", "m/s", "m/s^2", "m^2", "Pa", "N", "N m", "K", "kg", "kg m^2", "kg/m^3",
  "Hz", "1/s", NULL,
};

/* The SI names tried in order for a parsed unit; `angle` says whether the
** unit's definition must contain the radian (UDUNITS treats rad as
** dimensionless for convertibility, so deg would convert to "1" too). */
static const struct { const char *name, *udunits; int angle; } si_targets[] = {
  { "rad", "rad", 1 },       { "rad/s", "rad/s", 1 },   { "rad/s^2", "rad/s^2", 1 },
  { "s", "s", 0 },           { "m", "m", 0 },           { "m/s", "m/s", 0 },
  { "m/s^2", "m/s^2", 0 },   { "m^2", "m^2", 0 },       { "kg", "kg", 0 },
  { "kg/m^3", "kg/m^3", 0 }, { "N", "N", 0 },           { "N m", "N m", 0 },
  { "Pa", "Pa", 0 },         { "K", "K", 0 },           { "kg m^2", "kg m^2", 0 },
  { "Hz", "1/s", 0 },        { "1", "1", 0 },           { NULL, NULL, 0 },
};

static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static ut_system *units_system;   /* read once, kept for the process */
static int units_system_failed;

static int in_list(const char *s, const char *const *list) {
  for (; *list; list++)
    if (strcmp(s, *list) == 0) return 1;
  return 0;
}

/* Called with the lock held. */
static ut_system *get_system(ds_error *err) {
  if (!units_system && !units_system_failed) {
    ut_set_error_message_handler(ut_ignore);   /* messages come back as ds_error */
    units_system = ut_read_xml(NULL);
    if (!units_system) units_system_failed = 1;
  }
  if (!units_system)
    ds_fail(err, DS_EIO, "cannot read the UDUNITS-2 unit database (set UDUNITS2_XML_PATH, or install "
            "libudunits2-data: tools/setup-deps.sh)");
  return units_system;
}

/* The unit string with aliases replaced, in out (size bytes); 0 when too long. */
static int rewrite_aliases(const char *unit, char *out, size_t size) {
  size_t n = 0;
  for (const char *p = unit; *p;) {
    if (isalpha((unsigned char)*p) || *p == '_') {
      const char *q = p;
      while (isalnum((unsigned char)*q) || *q == '_') q++;
      const char *rep = NULL;
      size_t len = (size_t)(q - p);
      for (int i = 0; aliases[i].alias; i++)
        if (strlen(aliases[i].alias) == len && strncmp(p, aliases[i].alias, len) == 0) rep = aliases[i].udunits;
      size_t rl = rep ? strlen(rep) : len;
      if (n + rl + 1 > size) return 0;
      memcpy(out + n, rep ? rep : p, rl);
      n += rl;
      p = q;
    } else {
      if (n + 2 > size) return 0;
      out[n++] = *p++;
    }
  }
  out[n] = 0;
  return 1;
}

/* Is `unit` exactly a standalone token `tok` (ignoring spaces)? */
static int is_token(const char *unit, const char *tok) {
  while (isspace((unsigned char)*unit)) unit++;
  size_t l = strlen(tok);
  if (strncmp(unit, tok, l) != 0) return 0;
  for (unit += l; *unit; unit++)
    if (!isspace((unsigned char)*unit)) return 0;
  return 1;
}

/* Parses unit and finds its SI target. On success *from and *to are set
** (free both with ut_free) unless the result is an identity. Lock held. */
static ds_status lookup(const char *unit, ds_unit_si *out, ut_unit **from, ut_unit **to, ds_error *err) {
  *from = *to = NULL;
  memset(out, 0, sizeof *out);
  if (in_list(unit, no_unit)) {
    snprintf(out->si_unit, sizeof out->si_unit, "%s", unit);
    out->identity = out->dimensionless = 1;
    return DS_OK;
  }
  if (in_list(unit, si_names)) {
    snprintf(out->si_unit, sizeof out->si_unit, "%s", unit);
    out->identity = 1;
    out->is_time = strcmp(unit, "s") == 0;
    return DS_OK;
  }
  if (is_token(unit, "g") || is_token(unit, "G"))
    return ds_fail(err, DS_EINVAL, "unit '%s' is ambiguous (the gram, or the standard gravity of an "
                   "accelerometer): write 'g0' for 9.80665 m/s^2 or 'gram'", unit);
  char text[256];
  if (!rewrite_aliases(unit, text, sizeof text)) return ds_fail(err, DS_EINVAL, "unit '%s' is too long", unit);
  ut_system *sys = get_system(err);
  if (!sys) return DS_EIO;
  ut_unit *u = ut_parse(sys, text, UT_UTF8);
  if (!u) return ds_fail(err, DS_EINVAL, "unknown unit '%s' (UDUNITS-2 cannot parse it)", unit);
  char def[256];
  const char *offset = NULL;
  int bad_def = ut_format(u, def, sizeof def, UT_ASCII | UT_DEFINITION) < 0;
  if (!bad_def) offset = strstr(def, " @ ");
  if (bad_def || strchr(def, '(') || (offset && strchr(offset, ':'))) {
    ut_free(u);
    return ds_fail(err, DS_EINVAL, "unit '%s' is a time stamp or logarithmic unit, which has no SI scale", unit);
  }
  int angle = strstr(def, "rad") != NULL;
  ut_unit *target = NULL;
  for (int i = 0; si_targets[i].name && !target; i++) {
    if (si_targets[i].angle != angle) continue;
    ut_unit *cand = ut_parse(sys, si_targets[i].udunits, UT_ASCII);
    if (cand && ut_are_convertible(u, cand)) {
      target = cand;
      snprintf(out->si_unit, sizeof out->si_unit, "%s", si_targets[i].name);
    } else if (cand) {
      ut_free(cand);
    }
  }
  if (!target) {
    /* another dimension: its base-unit product, the definition without its
    ** scale ("1000 m-1.kg.s-2" -> "m-1.kg.s-2") and offset */
    char base[256];
    const char *b = def;
    if (isdigit((unsigned char)*b) || *b == '-' || *b == '.') {
      while (*b && *b != ' ') b++;
      while (*b == ' ') b++;
    }
    snprintf(base, sizeof base, "%s", b);
    char *at = strstr(base, " @ ");
    if (at) *at = 0;
    target = ut_parse(sys, base, UT_ASCII);
    char name[256];
    if (!target || !ut_are_convertible(u, target) || ut_format(target, name, sizeof name, UT_ASCII) < 0 ||
        strlen(name) >= sizeof out->si_unit) {
      if (target) ut_free(target);
      ut_free(u);
      return ds_fail(err, DS_EINVAL, "unit '%s' (%s) has no SI name dynstab can give it", unit, def);
    }
    snprintf(out->si_unit, sizeof out->si_unit, "%s", name);
  }
  out->dimensionless = strcmp(out->si_unit, "1") == 0;
  out->is_time = strcmp(out->si_unit, "s") == 0;
  *from = u;
  *to = target;
  return DS_OK;
}

ds_status ds_unit_to_si(const char *unit, ds_unit_si *out, ds_error *err) {
  ut_unit *from, *to;
  pthread_mutex_lock(&lock);
  ds_status st = lookup(unit, out, &from, &to, err);
  if (from) ut_free(from);
  if (to) ut_free(to);
  pthread_mutex_unlock(&lock);
  return st;
}

ds_status ds_unit_convert_to_si(const char *unit, double *values, size_t n, ds_unit_si *out, ds_error *err) {
  ds_unit_si local;
  if (!out) out = &local;
  ut_unit *from, *to;
  pthread_mutex_lock(&lock);
  ds_status st = lookup(unit, out, &from, &to, err);
  if (st == DS_OK && from) {
    cv_converter *cv = ut_get_converter(from, to);
    if (!cv) {
      st = ds_fail(err, DS_EINVAL, "cannot convert unit '%s' to %s", unit, out->si_unit);
    } else {
      cv_convert_doubles(cv, values, n, values);
      cv_free(cv);
    }
  }
  if (from) ut_free(from);
  if (to) ut_free(to);
  pthread_mutex_unlock(&lock);
  return st;
}
