/*
** eps.h — the Electromagnetic Position Sensor of the MSBS: the core's
** position in the frame the sensor heads are mounted on (the magnet frame),
** read at every controller tick. Its error is white noise per axis, σ
** *assumed* 10 µm (noise source "eps", methods.md), and an optional
** resolution (quantisation step, 0: none). When the frame vibrates (noise
** source "vibration" of the MSBS) the sensor moves with it and measures the
** core relative to the displaced frame.
*/
#ifndef DS_EPS_H
#define DS_EPS_H

#include "rng.h"

typedef struct ds_eps {
  double sigma_m;        /* white noise per axis */
  double resolution_m;   /* quantisation step; 0: none */
} ds_eps;

/* reading = quantise(position − frame_offset + σ n) per axis; rng may be
** NULL when sigma_m is 0. */
void ds_eps_measure(const ds_eps *e, const double position_m[3], const double frame_offset_m[3], ds_rng *rng,
                    double reading_m[3]);

#endif
