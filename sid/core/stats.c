/*
** stats.c — Welford running statistics (stats.h).
*/
#include "stats.h"

#include <assert.h>
#include <math.h>

void sid_running_init(sid_running *r) {
  r->n = 0;
  r->mean = 0.0;
  r->m2 = 0.0;
}

void sid_running_add(sid_running *r, double x) {
  r->n++;
  double d = x - r->mean;
  r->mean += d / (double)r->n;
  r->m2 += d * (x - r->mean);
}

double sid_running_variance(const sid_running *r) {
  return r->n < 2 ? NAN : r->m2 / (double)(r->n - 1);
}

double sid_mean(const double *x, size_t n) {
  assert(x || n == 0);
  sid_running r;
  sid_running_init(&r);
  for (size_t i = 0; i < n; i++) sid_running_add(&r, x[i]);
  return n ? r.mean : NAN;
}

double sid_std(const double *x, size_t n) {
  assert(x || n == 0);
  sid_running r;
  sid_running_init(&r);
  for (size_t i = 0; i < n; i++) sid_running_add(&r, x[i]);
  return sqrt(sid_running_variance(&r));
}
