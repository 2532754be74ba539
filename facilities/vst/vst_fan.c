/*
** vst_fan.c — the fan as the dynamic-pressure probe sees it. The probe at
** the top of the test section (downstream of the model, towards the fan)
** reads the tunnel flow's ½ρV² with the blade-passing tone on top,
** frequency blades × rpm(t) / 60 with the recorded rpm (so the line moves
** as the operator moves the fan), applied through the tone API of noise.h
** (phase = ∫ 2π f dt, a random start phase per run), then the transducer's
** white noise. The flow lag and rpm are inline in vst_internal.h.
*/
#include "vst_internal.h"

#include <assert.h>

ds_status vst_probe_q(const ds_vst *f, const ds_run_request *req, double rho, const double *t, const double *v,
                      const double *rpm, size_t n, double *q, ds_error *err) {
  assert(f && req && q && (v || n == 0));
  for (size_t k = 0; k < n; k++) q[k] = 0.5 * rho * v[k] * v[k];
  const ds_noise_source *tone = ds_noise_find(&f->base.noise, "fan_tone");
  if (tone && tone->scale != 0 && tone->amplitude != 0 && n > 1) {
    ds_status st = ds_noise_tone_corrupt(tone, req->seed, req->run_index, NULL, t, rpm, n, q, err);
    if (st != DS_OK) return ds_error_prefix(err, "vst: fan_tone: "), st;
  }
  const ds_noise_source *w = ds_noise_find(&f->base.noise, "q");
  if (w) {
    double sigma = (w->sigma + w->fraction_of_full_scale * f->q_full_scale) * w->scale;
    if (sigma > 0) {
      ds_rng r;
      ds_rng_init_named(&r, req->seed, req->run_index, "q");
      for (size_t k = 0; k < n; k++) q[k] += sigma * ds_rng_normal(&r);
    }
  }
  return DS_OK;
}
