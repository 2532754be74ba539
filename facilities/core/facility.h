/*
** facility.h — the common face of every test technique (tdt_fo, tdt_fto,
** vst, msbs): a spec that is plain data, can be cloned to worker threads,
** exposes its numeric fields by name (what a campaign's `vary` addresses),
** and runs one simulated test into a data set.
**
** Every facility DECLARES its fields once, as a table of ds_field (name,
** type, offset in the spec struct, unit, default, valid range, one-line
** doc, whether campaigns may vary it). From that one declaration come the
** defaults (ds_facility_new), the per-field checks with messages in the
** user's units (ds_facility_check), set/get by name for `:with` and a
** campaign's `vary` (ds_facility_set/get), the Lua constructor, printing,
** help() and the field tables of docs/reference/ (stdlib/l_facility.c).
** What a declaration cannot say (a check across fields: "sample_rate
** must exceed 8 × frequency") is the facility's ops->check.
**
** A run is a pure function of (spec, body, truth aerodynamics, seed, run
** index): all randomness comes from the Philox streams of rng.h keyed by
** (seed, run index, noise-source name), so results do not depend on which
** thread or MPI rank runs them.
*/
#ifndef DS_FACILITY_H
#define DS_FACILITY_H

#include <stddef.h>
#include <stdint.h>

#include "aero.h"
#include "body.h"
#include "dataset.h"
#include "ds_status.h"
#include "noise.h"

typedef struct ds_facility ds_facility;

/* --------------------------------------------------------- field declarations */

typedef enum ds_field_type {
  DS_FIELD_NUMBER = 0,   /* a double in the spec, SI */
  DS_FIELD_INTEGER,      /* a double in the spec that must hold a whole number */
  DS_FIELD_OPTION,       /* an int in the spec: index into `options` */
  DS_FIELD_BOOLEAN,      /* an int in the spec: 0 or 1 */
} ds_field_type;

enum ds_field_flags {
  DS_FIELD_VARY = 1u << 0,     /* a campaign's vary or a design may set it */
  DS_FIELD_AUTO = 1u << 1,     /* NaN is allowed and means "derived at run time" (the doc says how) */
  DS_FIELD_GE_MIN = 1u << 2,   /* value >= min */
  DS_FIELD_GT_MIN = 1u << 3,   /* value >  min */
  DS_FIELD_LE_MAX = 1u << 4,   /* value <= max */
  DS_FIELD_LT_MAX = 1u << 5,   /* value <  max */
};

/* One field of a facility spec. Declarations are static const tables, best
** written with designated initialisers:
**   { .name = "frequency", .offset = offsetof(ds_tdt_fo, frequency), .unit = "Hz",
**     .default_value = 2, .min = 0, .flags = DS_FIELD_GT_MIN | DS_FIELD_VARY,
**     .doc = "oscillation frequency" }
** Dotted names ("balance.station") are nested tables in a script. */
typedef struct ds_field {
  const char *name;
  ds_field_type type;
  size_t offset;               /* of the double (NUMBER, INTEGER) or int (OPTION, BOOLEAN) */
  const char *unit;            /* unit the user thinks in (units.h name: "deg", "Hz", "mps"); NULL or "" dimensionless */
  double default_value;        /* SI; OPTION: the index; NaN with DS_FIELD_AUTO */
  double min, max;             /* SI bounds, applied per flags */
  unsigned flags;
  const char *const *options;  /* OPTION: NULL-ended names */
  const char *doc;             /* one line, for help() and docs/reference */
} ds_field;

typedef struct ds_run_request {
  const ds_body *body;
  const ds_aero *aero;     /* truth */
  uint64_t seed;           /* campaign or script seed */
  uint64_t run_index;      /* 0 for a single run */
} ds_run_request;

/* Receives one plausibility warning (what was computed, the likely slip). */
typedef void (*ds_note_fn)(void *ctx, const char *message);

typedef struct ds_facility_ops {
  const char *name;                      /* "tdt_fo", ... */
  ds_facility *(*clone)(const ds_facility *f);   /* ds_facility_clone_plain unless the spec owns pointers */
  void (*destroy)(ds_facility *f);               /* ds_facility_destroy_plain likewise */
  /* Simulates, measures and (where the facility does so) tares one run; *out
  ** receives a new data set with channels, conditions and truth metadata. */
  ds_status (*run)(const ds_facility *f, const ds_run_request *req, ds_dataset **out, ds_error *err);

  /* The declaration: every field, once. Fields are set and read by name
  ** only through ds_facility_set/get below. */
  const ds_field *decl;
  size_t ndecl;
  size_t spec_size;                      /* sizeof the spec struct, for new and clone */
  const char *doc;                       /* one line: what the technique is */
  const char *const *noise_sources;      /* names its noise set may hold, NULL-ended */
  void (*default_noise)(ds_noise_set *ns);
  /* Checks across fields, after every field passed its own range; may be NULL. */
  ds_status (*check)(const ds_facility *f, ds_error *err);
  /* Warnings, not errors: derived quantities (Mach, Reynolds number,
  ** reduced frequency) outside what the facility can produce with this
  ** body, each said through note() with the value computed and the likely
  ** slip (ds_unit_slip). May be NULL. */
  void (*plausibility)(const ds_facility *f, const ds_body *b, ds_note_fn note, void *ctx);
} ds_facility_ops;

/* Every facility spec struct begins with this header. */
struct ds_facility {
  const ds_facility_ops *ops;
  ds_noise_set noise;
};

static inline ds_facility *ds_facility_clone(const ds_facility *f) { return f->ops->clone(f); }
static inline void ds_facility_destroy(ds_facility *f) {
  if (f) f->ops->destroy(f);
}
static inline ds_status ds_facility_run(const ds_facility *f, const ds_run_request *req,
                                        ds_dataset **out, ds_error *err) {
  return f->ops->run(f, req, out, err);
}

/* ------------------------------------------------- the shared machinery */

/* A new spec of ops->spec_size bytes: every declared field at its default,
** the default noise set; NULL when out of memory. */
ds_facility *ds_facility_new(const ds_facility_ops *ops);
/* A byte copy of a spec (specs own no pointers; a facility that does
** supplies its own clone/destroy). */
ds_facility *ds_facility_clone_plain(const ds_facility *f);
void ds_facility_destroy_plain(ds_facility *f);

/* The declared field `name`, or NULL. */
const ds_field *ds_facility_find_field(const ds_facility_ops *ops, const char *name);
/* The value of a declared field as a double (OPTION and BOOLEAN as their index). */
double ds_field_value(const ds_facility *f, const ds_field *d);
/* Checks one value against its declaration: "field 'frequency' must be
** positive (got -2 Hz)" (the value shown in the field's unit). */
ds_status ds_field_check(const ds_field *d, double value, ds_error *err);
/* Every declared field, then ops->check, then the noise-source names. */
ds_status ds_facility_check(const ds_facility *f, ds_error *err);
/* Set/get by name: a declared field or "noise.<source>[.<param>]". A set is
** validated on a copy (ds_facility_check) and leaves f unchanged on error;
** with `campaign` set, a field without DS_FIELD_VARY is refused. */
ds_status ds_facility_set(ds_facility *f, const char *name, double value, int campaign, ds_error *err);
ds_status ds_facility_get(const ds_facility *f, const char *name, double *value, ds_error *err);
/* The declared fields by position: for i = 0.. until NULL. */
const char *ds_facility_field_name(const ds_facility_ops *ops, size_t i);
/* Texts of a declaration for help() and docs/reference (numbers in the
** field's unit, without it): the default ("4", "auto", "\"motion\"") and the
** valid range ("> 0", "[1, 64], whole", "(-90, 90)", "\"air\", \"r134a\"",
** "any"). Return buf. */
const char *ds_field_default_text(const ds_field *d, char *buf, size_t size);
const char *ds_field_range_text(const ds_field *d, char *buf, size_t size);
/* The option name of an OPTION field's current value ("motion"). */
const char *ds_field_option_name(const ds_facility *f, const ds_field *d);

/* ------------------------------------------------ plausibility warnings */

/* When value_si is exactly a whole number (or a tenth) of one of the
** `suspects` units (NULL-ended), writes " (it is exactly 60*rpm: was 60*mps
** meant?)" with `intended` the unit the field wants, and returns 1; else
** writes "" and returns 0. */
int ds_unit_slip(double value_si, const char *const suspects[], const char *intended, char *buf, size_t size);
/* The body's density, mass / volume of the sphere of its diameter
** (kg/m^3); warns (note) outside [10, 20000] kg/m^3: from balsa to
** tungsten, so a model outside it has a diameter or mass in the wrong unit. */
void ds_note_body(const ds_body *b, ds_note_fn note, void *ctx);
/* Mach, Reynolds number (on the diameter) and, with frequency_hz > 0, the
** reduced frequency ω d / 2V of a tunnel run, each checked against the
** range given (the facility's own); `facility` names it in the messages. */
typedef struct ds_tunnel_range {
  double mach_min, mach_max, reynolds_min, reynolds_max, k_min, k_max;
} ds_tunnel_range;
void ds_note_tunnel(const char *facility, const ds_tunnel_range *range, const ds_body *b, double velocity_m_s,
                    double density_kg_m3, double speed_of_sound_m_s, double viscosity_Pa_s, double frequency_hz,
                    ds_note_fn note, void *ctx);

/* Generic handling of "noise.<source>[.<param>]" fields, for the set/get
** of every facility. Returns DS_ENOTFOUND when `field` is not a noise field. */
ds_status ds_facility_noise_set(ds_noise_set *set, const char *field, double value, ds_error *err);
ds_status ds_facility_noise_get(const ds_noise_set *set, const char *field, double *value, ds_error *err);

/* Every source of `set` must be named in `known` (NULL-ended); otherwise
** DS_EINVAL: "<facility> has no noise source 'x' (a, b, c)". */
ds_status ds_facility_check_noise_names(const ds_noise_set *set, const char *const known[],
                                        const char *facility, ds_error *err);

#endif
