/*
** facility.h — the common face of every test technique (tdt_fo, tdt_fto,
** vst, msbs): a spec that is plain data, can be cloned to worker threads,
** exposes its numeric fields by name (what a campaign's `vary` addresses),
** and runs one simulated test into a data set.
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

typedef struct ds_run_request {
  const ds_body *body;
  const ds_aero *aero;     /* truth */
  uint64_t seed;           /* campaign or script seed */
  uint64_t run_index;      /* 0 for a single run */
} ds_run_request;

typedef struct ds_facility_ops {
  const char *name;                      /* "tdt_fo", ... */
  const char *const *fields;             /* addressable numeric fields, NULL-ended */
  ds_facility *(*clone)(const ds_facility *f);
  void (*destroy)(ds_facility *f);
  /* Field by name: a spec field ("mean_alpha"), or a noise parameter
  ** ("noise.balance" = scale, "noise.balance.sigma", ...). SI values. */
  ds_status (*set)(ds_facility *f, const char *field, double value, ds_error *err);
  ds_status (*get)(const ds_facility *f, const char *field, double *value, ds_error *err);
  /* Simulates, measures and (where the facility does so) tares one run; *out
  ** receives a new data set with channels, conditions and truth metadata. */
  ds_status (*run)(const ds_facility *f, const ds_run_request *req, ds_dataset **out, ds_error *err);
  /* Unit of each field, parallel to `fields` (a DSL unit name such as "deg",
  ** "Hz", "mps", or "" when dimensionless); may be NULL. For printing. */
  const char *const *field_units;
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

/* Generic handling of "noise.<source>[.<param>]" fields, for the set/get
** of every facility. Returns DS_ENOTFOUND when `field` is not a noise field. */
ds_status ds_facility_noise_set(ds_noise_set *set, const char *field, double value, ds_error *err);
ds_status ds_facility_noise_get(const ds_noise_set *set, const char *field, double *value, ds_error *err);

/* Every source of `set` must be named in `known` (NULL-ended); otherwise
** DS_EINVAL: "<facility> has no noise source 'x' (a, b, c)". */
ds_status ds_facility_check_noise_names(const ds_noise_set *set, const char *const known[],
                                        const char *facility, ds_error *err);

#endif
