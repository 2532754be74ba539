/*
** vst_tunnel.c — the VST test section as the run sees it: a right prism
** whose cross-section is a regular 12-gon (across_flats between opposite
** sides, flats at azimuths 0°, 30°, ... from Y_T) and whose ends are the
** floor (X_T = +length/2, downstream of nothing: the bottom, where a
** sinking model lands in the net) and the top (X_T = −length/2, towards the
** fan). A run ends when a sphere of the model's radius about the CG touches
** a face (root functions of the integrator, one per face, so the event
** names which).
*/
#include <math.h>

#include "vst_internal.h"

void vst_tunnel_walls(vst_walls *w) {
  for (int k = 0; k < 12; k++) {
    double az = k * M_PI / 6;
    w->cos_az[k] = cos(az);
    w->sin_az[k] = sin(az);
  }
}

void vst_tunnel_clearances(const ds_vst *f, const vst_walls *w, double radius_m, const double cg[3],
                           double g[VST_NROOTS]) {
  const double inradius = 0.5 * f->across_flats;
  for (int k = 0; k < 12; k++)
    g[VST_ROOT_WALL0 + k] = inradius - radius_m - (cg[1] * w->cos_az[k] + cg[2] * w->sin_az[k]);
  g[VST_ROOT_FLOOR] = 0.5 * f->length - radius_m - cg[0];
  g[VST_ROOT_TOP] = cg[0] + 0.5 * f->length - radius_m;
}

const char *vst_tunnel_event(int root) {
  if (root >= VST_ROOT_WALL0 && root < VST_ROOT_WALL0 + 12) return "hit the wall";
  if (root == VST_ROOT_FLOOR) return "fell to the floor of the test section";
  if (root == VST_ROOT_TOP) return "rose to the top of the test section";
  return "unknown event";
}
