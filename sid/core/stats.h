/*
** stats.h — descriptive statistics used by Monte Carlo summaries and tests:
** mean and standard deviation by a one-pass (Welford) update that stays
** accurate when the mean is large compared with the spread.
*/
#ifndef SID_STATS_H
#define SID_STATS_H

#include <stddef.h>

typedef struct sid_running {
  size_t n;
  double mean;
  double m2;   /* sum of squared deviations from the running mean */
} sid_running;

void sid_running_init(sid_running *r);
void sid_running_add(sid_running *r, double x);
/* Sample variance (n - 1 in the denominator); NaN when n < 2. */
double sid_running_variance(const sid_running *r);

double sid_mean(const double *x, size_t n);
/* Sample standard deviation; NaN when n < 2. */
double sid_std(const double *x, size_t n);

#endif
