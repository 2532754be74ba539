/*
** method.h — an estimator as a spec (sid.method.regression(formula),
** sid.method.integration(), ...): plain data that a campaign clones to its
** worker threads and applies to each run's data set.
*/
#ifndef SID_METHOD_H
#define SID_METHOD_H

#include "dataset.h"
#include "ds_status.h"
#include "estimate.h"

typedef struct sid_method sid_method;

typedef struct sid_method_ops {
  const char *name;                                  /* "regression", ... */
  sid_method *(*clone)(const sid_method *m);
  void (*destroy)(sid_method *m);
  /* Estimates from one data set into e (initialised by the caller with
  ** sid_estimate_init; the method fills it, truth included). */
  ds_status (*run)(const sid_method *m, const ds_dataset *ds, sid_estimate *e, ds_error *err);
  /* One line describing the spec, for stores and printing. */
  void (*describe)(const sid_method *m, char *buf, size_t size);
} sid_method_ops;

/* Every method spec struct begins with this header. */
struct sid_method {
  const sid_method_ops *ops;
};

static inline sid_method *sid_method_clone(const sid_method *m) { return m->ops->clone(m); }
static inline void sid_method_destroy(sid_method *m) {
  if (m) m->ops->destroy(m);
}

#endif
