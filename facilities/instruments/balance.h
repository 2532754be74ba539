/*
** balance.h — the 6-component strain-gauge balance between a sting and the
** model: its station and full scale per component, and how its readings are
** corrupted. Components are FX FY FZ (N) and MX MY MZ (N m) in balance axes
** (body axes: the balance rotates with the model) about the balance centre.
**
** Noise sources, each a named member of the facility's noise set:
**   balance              white, per sample, 1σ = fraction_of_full_scale × FS
**                        of each component (default 0.1 % FS);
**   balance_bias         zero offset per component, drawn once per run index
**                        (the same balance in the wind-on and wind-off runs,
**                        so the tare removes it);
**   balance_drift        linear drift per component with a rate drawn per
**                        record (wind-on and wind-off drift differently, so
**                        the tare does not remove it); magnitude as a fraction
**                        of FS per second;
**   balance_interaction  calibration (interaction-matrix) error: reading =
**                        (I + E) × load with E's elements drawn once per run
**                        index, 1σ = sigma, in full-scale-normalised units.
** The white noise is added per output sample (after the anti-alias filter):
** it stands for amplifier and converter noise as it appears in the samples,
** which is how a balance's 0.1 % FS figure is quoted.
**
** Default full scale (assumed, no published source): forces 1.5 q̄S + 2 m g,
** moments 0.1 q̄Sc̄ + 0.25 m g c̄ at the nominal dynamic pressure — a balance
** sized with a factor of about two over the loads a capsule oscillating ±15°
** puts on it. Set balance.full_scale to override.
*/
#ifndef DS_BALANCE_H
#define DS_BALANCE_H

#include <stddef.h>
#include <stdint.h>
#include "body.h"
#include "noise.h"
#include "rng.h"

extern const char *const ds_balance_components[6];   /* "FX" ... "MZ" */

typedef struct ds_balance_errors {
  double bias[6];
  double drift_rate[6];     /* per second */
  double E[6][6];           /* interaction error (dimensionless, in FS units) */
  int has_interaction;
} ds_balance_errors;

void ds_balance_default_full_scale(const ds_body *b, double qbar_nominal, double fs[6]);

/* Per-run errors: bias and interaction from the streams "balance_bias" and
** "balance_interaction" keyed by (seed, run index), drift from
** "balance_drift" + record tag (so wind-on and tare drift independently). */
void ds_balance_draw_errors(const ds_noise_set *ns, const double fs[6], uint64_t seed,
                            uint64_t run_index, const char *record_tag, ds_balance_errors *e);

/* The six channels ch[0..5] (n samples at times t) as the balance reads
** the loads src[0..5] (src == ch: in place): interaction, bias, drift,
** then white noise from `white` (the ziggurat, rng.h ds_rng_normals):
** the components with noise in order, each its n samples in turn. */
void ds_balance_corrupt(const ds_noise_set *ns, const double fs[6], const ds_balance_errors *e,
                        ds_rng *white, const double *t, size_t n, const double *const src[6], double *ch[6]);

#endif
