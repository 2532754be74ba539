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
**
** ds_sincos_turn, sin and cos of 2πu for an angle u given in turns: the
** noise generator's Box–Muller angle and the harmonic bases of the
** forced-oscillation reduction (ωt = 2π·f·t), where glibc's sincos costs
** ~260 instructions (its general range reduction) and was a quarter of a
** forced-oscillation run. In turns the reduction is exact: n = nearest
** integer to 4u, r = u − n/4 is exact (|r| <= 1/8 and r is a multiple of
** u's ulp whenever that ulp is <= 1/4), so the only rounding before the
** kernel is x = 2π·r (<= 0.5 ulp); sin x and cos x on |x| <= π/4 are
** their Taylor series to x^17 and x^18 (truncation < 1e-19), summed by
** Horner. Result within ~2e-16 of the exact sin/cos of 2πu (tests/c/
** test_angles.c, against long-double libm over a grid and random turns) —
** not bit-equal to sin(2π·u), whose 2π·u is rounded once more before a
** reduction modulo π/2. For |u| >= 2^50 turns (no fractional part left)
** and non-finite u it falls back to libm.
*/
#ifndef DS_ANGLES_H
#define DS_ANGLES_H

#include <math.h>

static inline double ds_atan2(double y, double x) {
  if (x > 0 && isfinite(x) && isfinite(y)) return atan(y / x);
  if (x < 0 && isfinite(x) && isfinite(y)) return atan(y / x) + copysign(M_PI, y);
  return atan2(y, x);
}

static inline void ds_sincos_turn(double u, double *sin_out, double *cos_out) {
  if (!(fabs(u) < 0x1p50)) {
    *sin_out = sin(2 * M_PI * u), *cos_out = cos(2 * M_PI * u);
    return;
  }
  /* nearest quarter turn by truncation (4u ± 0.5 is exact below 2^52, and an
  ** inline conversion, where nearbyint is a libm call that saves the FP
  ** environment) */
  const long long n = (long long)(4 * u + (u >= 0 ? 0.5 : -0.5));
  const double x = (2 * M_PI) * (u - 0.25 * (double)n), x2 = x * x;
  /* 1/k! for the odd (sin) and even (cos) powers, as written they round to the nearest double */
  const double s = x * (1 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 +
                   x2 * (-1.0 / 39916800 + x2 * (1.0 / 6227020800 + x2 * (-1.0 / 1307674368000 +
                   x2 * (1.0 / 355687428096000)))))))));
  const double c = 1 + x2 * (-0.5 + x2 * (1.0 / 24 + x2 * (-1.0 / 720 + x2 * (1.0 / 40320 +
                   x2 * (-1.0 / 3628800 + x2 * (1.0 / 479001600 + x2 * (-1.0 / 87178291200 +
                   x2 * (1.0 / 20922789888000 + x2 * (-1.0 / 6402373705728000)))))))));
  switch ((int)(n & 3)) {   /* 2πu = nπ/2 + x */
  case 0: *sin_out = s, *cos_out = c; break;
  case 1: *sin_out = c, *cos_out = -s; break;
  case 2: *sin_out = -s, *cos_out = -c; break;
  default: *sin_out = -c, *cos_out = s; break;
  }
}

#endif
