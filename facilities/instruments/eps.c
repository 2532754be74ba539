/*
** eps.c — the Electromagnetic Position Sensor reading (eps.h).
*/
#include "eps.h"

#include <math.h>

void ds_eps_measure(const ds_eps *e, const double p[3], const double off[3], ds_rng *rng, double out[3]) {
  for (int i = 0; i < 3; i++) {
    double v = p[i] - off[i];
    if (e->sigma_m > 0) v += e->sigma_m * ds_rng_normal(rng);
    if (e->resolution_m > 0) v = e->resolution_m * nearbyint(v / e->resolution_m);
    out[i] = v;
  }
}
