/*
** angles.h — ds_atan2, the arctangent of y/x in the right quadrant, for the
** hot paths (angle of attack in every model evaluation; αT, φA and the
** Euler angles of every sample). glibc's atan2 costs ~140 instructions
** here, its atan ~65 (callgrind), so for x != 0 the angle is taken as
** atan(y/x), plus ±π when x < 0 (sign of y, so ±0 map as atan2 maps them).
** The division rounds y/x by <= 0.5 ulp, which moves the angle by at most
** 2^-54 rad (d atan(r)/dr · r <= 1/2); with atan's and the π addition's
** own rounding the result is within 1e-15 rad of atan2 (tests/c/
** test_rigid_body.c checks a grid over all quadrants). x = ±0 and
** non-finite arguments go to atan2 itself.
*/
#ifndef DS_ANGLES_H
#define DS_ANGLES_H

#include <math.h>

static inline double ds_atan2(double y, double x) {
  if (x > 0 && isfinite(x) && isfinite(y)) return atan(y / x);
  if (x < 0 && isfinite(x) && isfinite(y)) return atan(y / x) + copysign(M_PI, y);
  return atan2(y, x);
}

#endif
