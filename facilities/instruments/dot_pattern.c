/*
** dot_pattern.c — the reflective-target pattern (dot_pattern.h): the
** default asymmetric pattern and its checks.
*/
#include "dot_pattern.h"

#include <assert.h>
#include <math.h>
#include <string.h>

#include "small_linalg.h"

ds_status ds_dot_pattern_add(ds_dot_pattern *p, const double pos_m[3], const double normal[3], int group,
                             ds_error *err) {
  if (p->n >= DS_DOTS_MAX) return ds_fail(err, DS_EINVAL, "a dot pattern holds at most %d dots", DS_DOTS_MAX);
  for (int i = 0; i < 3; i++)
    if (!isfinite(pos_m[i]) || !isfinite(normal[i]))
      return ds_fail(err, DS_EINVAL, "dot %zu: position and normal must be finite", p->n + 1);
  double nn = sqrt(ds_v3_dot(normal, normal));
  if (!(nn > 0)) return ds_fail(err, DS_EINVAL, "dot %zu: the normal must not be zero", p->n + 1);
  if (group != DS_DOT_NOSE && group != DS_DOT_BACK)
    return ds_fail(err, DS_EINVAL, "dot %zu: group must be nose (0) or back shell (1)", p->n + 1);
  ds_dot *d = &p->dot[p->n++];
  for (int i = 0; i < 3; i++) d->pos_m[i] = pos_m[i], d->normal[i] = normal[i] / nn;
  d->group = group;
  return DS_OK;
}

void ds_dot_pattern_default(ds_dot_pattern *p, double d) {
  assert(p);
  memset(p, 0, sizeof *p);
  /* Forebody: a spherical cap of radius Rn = d centred on the axis at
  ** x = −Rn; a dot at radius ρ and azimuth χ (from +y towards +z) sits at
  ** x = −(Rn − √(Rn² − ρ²)) with the outward normal (p − centre) / Rn.
  ** Radii and azimuths are irregular so the pattern has no symmetry. */
  static const double rho_frac[8] = { 0.0, 0.30, 0.52, 0.70, 0.82, 0.45, 0.64, 0.38 };
  static const double chi_deg[8] = { 0, 20, 95, 170, 250, 305, 215, 140 };
  const double Rn = d;
  for (int i = 0; i < 8; i++) {
    double rho = rho_frac[i] * 0.5 * d, chi = chi_deg[i] * M_PI / 180;
    double sx = sqrt(Rn * Rn - rho * rho);
    double pos[3] = { -(Rn - sx), rho * cos(chi), rho * sin(chi) };
    double nrm[3] = { sx / Rn, rho * cos(chi) / Rn, rho * sin(chi) / Rn };
    ds_dot_pattern_add(p, pos, nrm, DS_DOT_NOSE, NULL);
  }
  /* Back shell: a cone narrowing aft at 40° half-angle, dots at x = −0.45 d
  ** where its radius is 0.30 d; outward normal tilted aft by 50°. */
  static const double back_chi_deg[3] = { 35, 160, 275 };
  const double cone = 40 * M_PI / 180;
  for (int i = 0; i < 3; i++) {
    double chi = back_chi_deg[i] * M_PI / 180, rho = 0.30 * d;
    double pos[3] = { -0.45 * d, rho * cos(chi), rho * sin(chi) };
    double nrm[3] = { -sin(cone), cos(cone) * cos(chi), cos(cone) * sin(chi) };
    ds_dot_pattern_add(p, pos, nrm, DS_DOT_BACK, NULL);
  }
}

ds_status ds_dot_pattern_check(const ds_dot_pattern *p, ds_error *err) {
  assert(p);
  if (p->n > DS_DOTS_MAX) return ds_fail(err, DS_EINVAL, "dot pattern: %zu dots (at most %d)", p->n, DS_DOTS_MAX);
  size_t nose = 0;
  double c[3] = { 0, 0, 0 };
  for (size_t i = 0; i < p->n; i++) {
    const ds_dot *d = &p->dot[i];
    for (int k = 0; k < 3; k++)
      if (!isfinite(d->pos_m[k]) || !isfinite(d->normal[k]))
        return ds_fail(err, DS_EINVAL, "dot pattern: dot %zu is not finite", i + 1);
    if (fabs(ds_v3_dot(d->normal, d->normal) - 1) > 1e-9)
      return ds_fail(err, DS_EINVAL, "dot pattern: dot %zu's normal is not a unit vector", i + 1);
    if (d->group == DS_DOT_NOSE) {
      nose++;
      for (int k = 0; k < 3; k++) c[k] += d->pos_m[k];
    }
  }
  if (nose < 3)
    return ds_fail(err, DS_EINVAL, "dot pattern: the nose group needs at least 3 dots for a pose (has %zu)", nose);
  double s[DS_LA_MAX][DS_LA_MAX] = { { 0 } }, w[DS_LA_MAX], v[DS_LA_MAX][DS_LA_MAX];
  for (size_t i = 0; i < p->n; i++) {
    if (p->dot[i].group != DS_DOT_NOSE) continue;
    double r[3];
    for (int k = 0; k < 3; k++) r[k] = p->dot[i].pos_m[k] - c[k] / (double)nose;
    for (int a = 0; a < 3; a++)
      for (int b = 0; b < 3; b++) s[a][b] += r[a] * r[b];
  }
  if (ds_la_sym_eigen(3, (const double(*)[DS_LA_MAX])s, w, v) != 0)
    return ds_fail(err, DS_EINVAL, "dot pattern: the spread of the nose dots could not be decomposed");
  /* Collinear dots leave the roll about their line undetermined. */
  if (!(w[1] > 1e-10 * w[2]))
    return ds_fail(err, DS_EINVAL, "dot pattern: the nose dots are (nearly) collinear; the roll would be undetermined");
  return DS_OK;
}
