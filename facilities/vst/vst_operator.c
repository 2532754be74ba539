/*
** vst_operator.c — the two human operators of a VST free-flight run.
**
** Release operator: lets the model go at the test height when the flow is at
** the release speed, by hand, so attitude, rates and velocity differ from
** run to run (the paper: runs cannot be replicated exactly). The draw is
** normal about the release.* means with the release.*_sd spreads, scaled by
** the "release" noise source (noise.none() releases exactly at the means).
**
** Airspeed operator: looks at the model's height every operator.period,
** with a reaction delay, ignores errors inside a dead band and changes the
** fan command in proportion to the error beyond it, to the sink rate he
** sees (a person reacts to motion as much as to position) and to the
** error's integral (he keeps turning the knob while the model keeps
** sinking), with a random error per adjustment (the "operator" source). The law and its
** numbers are *assumed* (docs/vst.md gives the loop's margins).
*/
#include <math.h>

#include "vst_internal.h"

void vst_release_draw(const ds_vst *f, double factor, ds_rng *rng, double ang[3], double rates[3], double vel[3]) {
  /* draws in a fixed order whatever the factor, so a scaled release changes
  ** only the spread, not which numbers are used */
  double z[9];
  for (int i = 0; i < 9; i++) z[i] = ds_rng_normal(rng);
  ang[0] = factor * f->release_roll_sd * z[0];
  ang[1] = f->release_pitch + factor * f->release_pitch_sd * z[1];
  ang[2] = f->release_yaw + factor * f->release_yaw_sd * z[2];
  for (int i = 0; i < 3; i++) {
    rates[i] = factor * f->release_rate_sd * z[3 + i];
    vel[i] = factor * f->release_speed_sd * z[6 + i];
  }
}

double vst_operator_command(const ds_vst *f, vst_operator *op, double e, double rate, double period, double noise) {
  double db = f->operator_dead_band;
  double e_db = fabs(e) > db ? e - copysign(db, e) : 0;
  op->integral += e_db * period;
  double v = op->base_speed + f->operator_gain * e_db + f->operator_rate_gain * rate + f->operator_integral * op->integral +
             noise;
  return fmin(fmax(v, 0), f->max_speed);
}
