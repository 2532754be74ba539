/*
** coils.c — current paths of the MSBS electromagnets and their Biot–Savart
** field (coils.h): closed form for straight segments, composite
** Gauss–Legendre quadrature for arcs, and the *assumed* default geometry.
*/
#include "coils.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const ds_msbs_circuit_names[DS_MSBS_NCIRCUITS + 1] = {
  "hcs", "hcs_grad", "scs_1", "scs_2", "scs_3", "slcs_side", "slcs_lift", NULL,
};

/* The test section's corners: 6¼ in across the flats of a regular hexagon
** is 0.15875 m, so the corners are 0.15875/√3 = 91.65 mm from the axis. */
#define SECTION_CORNER_M 0.0917

void ds_msbs_coils_default(ds_msbs_coils *g) {
  g->hcs_radius = 0.16;
  g->hcs_separation = 0.16;   /* = radius: the Helmholtz condition, uniform Bx */
  g->hcs_turns = 300;
  g->hcs_grad_turns = 300;
  g->scs_radius = 0.115;
  g->scs_length = 0.24;
  g->scs_span = 120 * M_PI / 180;   /* 120° saddles: the sextupole term of the transverse field vanishes */
  g->scs_turns = 150;
  g->slcs_radius = 0.05;
  g->slcs_axial = 0.07;
  g->slcs_offset = 0.13;
  g->slcs_turns = 400;
}

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void cross3(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

static ds_status add_path(ds_circuit *c, const ds_coil_path *p, ds_error *err) {
  if (c->npaths >= DS_CIRCUIT_MAX_PATHS)
    return ds_fail(err, DS_EINVAL, "circuit '%s' has more than %d paths", c->name, DS_CIRCUIT_MAX_PATHS);
  c->path[c->npaths++] = *p;
  return DS_OK;
}

ds_status ds_circuit_add_arc(ds_circuit *c, const double centre[3], const double axis[3], const double ref[3],
                             double radius, double angle0, double angle1, double turns, ds_error *err) {
  ds_coil_path p;
  memset(&p, 0, sizeof p);
  p.kind = DS_PATH_ARC;
  p.turns = turns;
  double na = sqrt(dot3(axis, axis));
  if (!(na > 0) || !(radius > 0) || !isfinite(radius) || !isfinite(angle0) || !isfinite(angle1) || !isfinite(turns))
    return ds_fail(err, DS_EINVAL, "circuit '%s': an arc needs a nonzero axis, a positive radius and finite angles",
                   c->name);
  for (int i = 0; i < 3; i++) p.centre[i] = centre[i], p.axis[i] = axis[i] / na;
  /* Gram–Schmidt: the reference direction in the loop's plane */
  double d = dot3(ref, p.axis), nr = 0;
  for (int i = 0; i < 3; i++) p.ref[i] = ref[i] - d * p.axis[i], nr += p.ref[i] * p.ref[i];
  if (!(nr > 1e-24)) return ds_fail(err, DS_EINVAL, "circuit '%s': an arc's reference direction lies along its axis", c->name);
  for (int i = 0; i < 3; i++) p.ref[i] /= sqrt(nr);
  p.radius = radius;
  p.angle0 = angle0;
  p.angle1 = angle1;
  return add_path(c, &p, err);
}

ds_status ds_circuit_add_segment(ds_circuit *c, const double a[3], const double b[3], double turns, ds_error *err) {
  ds_coil_path p;
  memset(&p, 0, sizeof p);
  p.kind = DS_PATH_SEGMENT;
  p.turns = turns;
  for (int i = 0; i < 3; i++) p.a[i] = a[i], p.b[i] = b[i];
  return add_path(c, &p, err);
}

ds_status ds_circuit_add_loop(ds_circuit *c, const double centre[3], const double axis[3], double radius,
                              double turns, ds_error *err) {
  /* any direction not along the axis serves as the reference */
  double ref[3] = { 1, 0, 0 };
  if (fabs(axis[0]) > 0.9 * sqrt(dot3(axis, axis))) ref[0] = 0, ref[1] = 1;
  return ds_circuit_add_arc(c, centre, axis, ref, radius, 0, 2 * M_PI, turns, err);
}

ds_status ds_circuit_add_saddle(ds_circuit *c, double radius, double length, double centre_angle, double span,
                                double turns, ds_error *err) {
  double t1 = centre_angle - span / 2, t2 = centre_angle + span / 2, h = length / 2;
  double p1a[3] = { -h, radius * cos(t1), radius * sin(t1) }, p1b[3] = { h, radius * cos(t1), radius * sin(t1) };
  double p2a[3] = { h, radius * cos(t2), radius * sin(t2) }, p2b[3] = { -h, radius * cos(t2), radius * sin(t2) };
  double ax[3] = { 1, 0, 0 }, ref[3] = { 0, 1, 0 }, front[3] = { h, 0, 0 }, back[3] = { -h, 0, 0 };
  ds_status st;
  /* +x along the edge at t1, the front arc t1 → t2, −x along t2, the back arc t2 → t1 */
  if ((st = ds_circuit_add_segment(c, p1a, p1b, turns, err)) != DS_OK) return st;
  if ((st = ds_circuit_add_arc(c, front, ax, ref, radius, t1, t2, turns, err)) != DS_OK) return st;
  if ((st = ds_circuit_add_segment(c, p2a, p2b, turns, err)) != DS_OK) return st;
  return ds_circuit_add_arc(c, back, ax, ref, radius, t2, t1, turns, err);
}

/* ------------------------------------------------------------ Biot–Savart */

/* Straight segment a → b: B = μ0 I/(4π) (r1 × r2)(|r1| + |r2|) / (|r1||r2|(|r1||r2| + r1·r2)),
** r1 = p − a, r2 = p − b (the finite-wire formula in a form without angles). */
static void segment_field(const ds_coil_path *s, const double p[3], double B[3]) {
  double r1[3], r2[3], c[3];
  for (int i = 0; i < 3; i++) r1[i] = p[i] - s->a[i], r2[i] = p[i] - s->b[i];
  double n1 = sqrt(dot3(r1, r1)), n2 = sqrt(dot3(r2, r2)), den = n1 * n2 * (n1 * n2 + dot3(r1, r2));
  if (!(den > 0)) return;   /* on the wire's line outside it: no field; on the wire: undefined, skipped */
  cross3(r1, r2, c);
  double k = DS_MU0 / (4 * M_PI) * s->turns * (n1 + n2) / den;
  for (int i = 0; i < 3; i++) B[i] += k * c[i];
}

/* 8-point Gauss–Legendre nodes and weights on [−1, 1]. */
static const double gl_x[8] = { -0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                                0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363 };
static const double gl_w[8] = { 0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                                0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763 };

/* dB = μ0 I/(4π) dl × (p − s) / |p − s|³ along the arc. */
static void arc_field(const ds_coil_path *a, const double p[3], double B[3]) {
  double v[3];
  cross3(a->axis, a->ref, v);
  double sweep = a->angle1 - a->angle0;
  int nsub = (int)ceil(fabs(sweep) / (M_PI / 6) - 1e-9);
  if (nsub < 1) nsub = 1;
  double h = sweep / nsub, acc[3] = { 0, 0, 0 };
  for (int k = 0; k < nsub; k++) {
    double mid = a->angle0 + (k + 0.5) * h;
    for (int j = 0; j < 8; j++) {
      double phi = mid + 0.5 * h * gl_x[j], c = cos(phi), s = sin(phi), w = gl_w[j] * 0.5 * h;
      double r[3], dl[3], x[3];
      for (int i = 0; i < 3; i++) {
        double src = a->centre[i] + a->radius * (c * a->ref[i] + s * v[i]);
        r[i] = p[i] - src;
        dl[i] = a->radius * (-s * a->ref[i] + c * v[i]);   /* d(src)/dφ */
      }
      double r2 = dot3(r, r), ir3 = 1 / (r2 * sqrt(r2));
      cross3(dl, r, x);
      for (int i = 0; i < 3; i++) acc[i] += w * x[i] * ir3;
    }
  }
  double k = DS_MU0 / (4 * M_PI) * a->turns;
  for (int i = 0; i < 3; i++) B[i] += k * acc[i];
}

void ds_circuit_field(const ds_circuit *c, const double p[3], double B[3]) {
  B[0] = B[1] = B[2] = 0;
  for (size_t k = 0; k < c->npaths; k++) {
    if (c->path[k].kind == DS_PATH_SEGMENT)
      segment_field(&c->path[k], p, B);
    else
      arc_field(&c->path[k], p, B);
  }
}

/* The survey's many points at once: the quadrature nodes (source point,
** dl/dφ, weight) of an arc and the vertices of its clearance polygon do not
** depend on the field point, so they are computed once per path instead of
** once per path and point (the sines and cosines were most of a map's build).
** Every node and vertex is computed by the same expressions, and each
** point's sums are taken in the same order as ds_circuit_field and
** ds_circuit_clearance, so the results are the same to the bit
** (tests/c/test_msbs_maps.c checks it). */
static size_t arc_nsub(const ds_coil_path *a) {
  int nsub = (int)ceil(fabs(a->angle1 - a->angle0) / (M_PI / 6) - 1e-9);
  return nsub < 1 ? 1 : (size_t)nsub;
}

/* vertices of the clearance polygon, one more than its chords */
static size_t arc_nvert(const ds_coil_path *q) { return (size_t)ceil(fabs(q->angle1 - q->angle0) / (M_PI / 36)) + 2; }

static double segment_distance(const double a[3], const double b[3], const double p[3]);

ds_status ds_circuit_field_many(const ds_circuit *c, size_t npoints, const double (*points)[3], double (*B)[3],
                                double *clearance, ds_error *err) {
  size_t most = 0;
  for (size_t k = 0; k < c->npaths; k++) {
    const ds_coil_path *q = &c->path[k];
    if (q->kind != DS_PATH_ARC) continue;
    size_t need = 8 * arc_nsub(q) * 7;
    if (arc_nvert(q) * 3 > need) need = arc_nvert(q) * 3;
    if (need > most) most = need;
  }
  double *work = most ? malloc(most * sizeof *work) : NULL;
  if (most && !work) return ds_fail(err, DS_ENOMEM, "out of memory surveying circuit '%s'", c->name);
  for (size_t j = 0; j < npoints; j++) {
    B[j][0] = B[j][1] = B[j][2] = 0;
    clearance[j] = INFINITY;
  }
  for (size_t k = 0; k < c->npaths; k++) {
    const ds_coil_path *q = &c->path[k];
    if (q->kind == DS_PATH_SEGMENT) {
      for (size_t j = 0; j < npoints; j++) {
        segment_field(q, points[j], B[j]);
        clearance[j] = fmin(clearance[j], segment_distance(q->a, q->b, points[j]));
      }
      continue;
    }
    double v[3];
    cross3(q->axis, q->ref, v);
    /* the field: nodes as arc_field makes them, 7 numbers each (src, dl, w) */
    const double sweep = q->angle1 - q->angle0;
    const size_t nsub = arc_nsub(q), nnode = 8 * nsub;
    const double h = sweep / (double)nsub;
    for (size_t s = 0; s < nsub; s++) {
      double mid = q->angle0 + ((double)s + 0.5) * h;
      for (int n = 0; n < 8; n++) {
        double phi = mid + 0.5 * h * gl_x[n], cs = cos(phi), sn = sin(phi), *node = work + 7 * (8 * s + (size_t)n);
        for (int i = 0; i < 3; i++) {
          node[i] = q->centre[i] + q->radius * (cs * q->ref[i] + sn * v[i]);
          node[3 + i] = q->radius * (-sn * q->ref[i] + cs * v[i]);
        }
        node[6] = gl_w[n] * 0.5 * h;
      }
    }
    const double kq = DS_MU0 / (4 * M_PI) * q->turns;
    for (size_t j = 0; j < npoints; j++) {
      const double *p = points[j];
      double acc[3] = { 0, 0, 0 };
      for (size_t n = 0; n < nnode; n++) {
        const double *node = work + 7 * n;
        double r[3], x[3];
        for (int i = 0; i < 3; i++) r[i] = p[i] - node[i];
        double r2 = dot3(r, r), ir3 = 1 / (r2 * sqrt(r2));
        cross3(node + 3, r, x);
        for (int i = 0; i < 3; i++) acc[i] += node[6] * x[i] * ir3;
      }
      for (int i = 0; i < 3; i++) B[j][i] += kq * acc[i];
    }
    /* the clearance: the polygon of ds_circuit_clearance */
    const int nv = (int)ceil(fabs(q->angle1 - q->angle0) / (M_PI / 36)) + 1;
    for (int m = 0; m <= nv; m++) {
      double phi = q->angle0 + (q->angle1 - q->angle0) * m / nv, *pt = work + 3 * m;
      for (int i = 0; i < 3; i++) pt[i] = q->centre[i] + q->radius * (cos(phi) * q->ref[i] + sin(phi) * v[i]);
    }
    for (size_t j = 0; j < npoints; j++) {
      for (int m = 1; m <= nv; m++)
        clearance[j] = fmin(clearance[j], segment_distance(work + 3 * (m - 1), work + 3 * m, points[j]));
    }
  }
  free(work);
  return DS_OK;
}

/* Distance from p to the segment a–b. */
static double segment_distance(const double a[3], const double b[3], const double p[3]) {
  double d[3], w[3];
  for (int i = 0; i < 3; i++) d[i] = b[i] - a[i], w[i] = p[i] - a[i];
  double dd = dot3(d, d), t = dd > 0 ? dot3(w, d) / dd : 0;
  t = t < 0 ? 0 : t > 1 ? 1 : t;
  double e = 0;
  for (int i = 0; i < 3; i++) e += (w[i] - t * d[i]) * (w[i] - t * d[i]);
  return sqrt(e);
}

double ds_circuit_clearance(const ds_circuit *c, const double p[3]) {
  double best = INFINITY;
  for (size_t k = 0; k < c->npaths; k++) {
    const ds_coil_path *q = &c->path[k];
    if (q->kind == DS_PATH_SEGMENT) {
      best = fmin(best, segment_distance(q->a, q->b, p));
      continue;
    }
    /* arcs: polygon of 5° chords, within R(1 − cos 2.5°) = 1e-3 R of the arc */
    double v[3], prev[3];
    cross3(q->axis, q->ref, v);
    int n = (int)ceil(fabs(q->angle1 - q->angle0) / (M_PI / 36)) + 1;
    for (int j = 0; j <= n; j++) {
      double phi = q->angle0 + (q->angle1 - q->angle0) * j / n, pt[3];
      for (int i = 0; i < 3; i++) pt[i] = q->centre[i] + q->radius * (cos(phi) * q->ref[i] + sin(phi) * v[i]);
      if (j) best = fmin(best, segment_distance(prev, pt, p));
      memcpy(prev, pt, sizeof prev);
    }
  }
  return best;
}

/* ------------------------------------------------------ the default rig */

void ds_msbs_circuits(const ds_msbs_coils *g, ds_circuit c[DS_MSBS_NCIRCUITS]) {
  memset(c, 0, DS_MSBS_NCIRCUITS * sizeof *c);
  for (int i = 0; i < DS_MSBS_NCIRCUITS; i++) snprintf(c[i].name, sizeof c[i].name, "%s", ds_msbs_circuit_names[i]);
  const double ex[3] = { 1, 0, 0 }, ey[3] = { 0, 1, 0 }, ez[3] = { 0, 0, 1 };
  double h = g->hcs_separation / 2;
  /* The geometry was checked (ds_msbs_coils_check), so the adds cannot fail
  ** for a bad value; at most 16 paths per circuit. */
  ds_status st = DS_OK;
  for (int s = -1; s <= 1; s += 2) {
    double centre[3] = { s * h, 0, 0 };
    st |= ds_circuit_add_loop(&c[0], centre, ex, g->hcs_radius, g->hcs_turns, NULL);
    st |= ds_circuit_add_loop(&c[1], centre, ex, g->hcs_radius, s * g->hcs_grad_turns, NULL);
  }
  for (int k = 0; k < 3; k++) {
    double theta = k * M_PI / 3;
    /* the opposite saddle runs the other way round, so the two add */
    st |= ds_circuit_add_saddle(&c[2 + k], g->scs_radius, g->scs_length, theta, g->scs_span, g->scs_turns, NULL);
    st |= ds_circuit_add_saddle(&c[2 + k], g->scs_radius, g->scs_length, theta + M_PI, g->scs_span, -g->scs_turns, NULL);
  }
  /* Side and lift: loops fore (+x) and aft (−x) wound in opposition, on
  ** both sides of the section (±offset), aiding across it: zero field at
  ** the centre, a gradient ∂By/∂x (side) or ∂Bz/∂x (lift). */
  for (int fa = -1; fa <= 1; fa += 2)
    for (int side = -1; side <= 1; side += 2) {
      double cs[3] = { fa * g->slcs_axial, side * g->slcs_offset, 0 };
      double cl[3] = { fa * g->slcs_axial, 0, side * g->slcs_offset };
      st |= ds_circuit_add_loop(&c[5], cs, ey, g->slcs_radius, fa * g->slcs_turns, NULL);
      st |= ds_circuit_add_loop(&c[6], cl, ez, g->slcs_radius, fa * g->slcs_turns, NULL);
    }
  assert(st == DS_OK);
  (void)st;
}

ds_status ds_msbs_coils_check(const ds_msbs_coils *g, ds_error *err) {
  const double v[] = { g->hcs_radius, g->hcs_separation, g->scs_radius, g->scs_length, g->scs_span,
                       g->slcs_radius, g->slcs_axial, g->slcs_offset };
  const char *names[] = { "hcs_radius", "hcs_separation", "scs_radius", "scs_length", "scs_span",
                          "slcs_radius", "slcs_axial", "slcs_offset" };
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
    if (!(v[i] > 0) || !isfinite(v[i]))
      return ds_fail(err, DS_EINVAL, "field 'coils.%s' must be positive (got %g)", names[i], v[i]);
  if (!(g->scs_span < M_PI))
    return ds_fail(err, DS_EINVAL, "field 'coils.scs_span' must be less than 180 deg (the two saddles of a pair would overlap)");
  ds_circuit c[DS_MSBS_NCIRCUITS];
  ds_msbs_circuits(g, c);
  /* Every conductor outside the test section: sample each path and measure
  ** its distance from the axis. */
  for (int k = 0; k < DS_MSBS_NCIRCUITS; k++)
    for (size_t j = 0; j < c[k].npaths; j++) {
      const ds_coil_path *q = &c[k].path[j];
      double vv[3];
      cross3(q->axis, q->ref, vv);
      for (int s = 0; s <= 72; s++) {
        double pt[3];
        if (q->kind == DS_PATH_SEGMENT) {
          for (int i = 0; i < 3; i++) pt[i] = q->a[i] + (q->b[i] - q->a[i]) * s / 72.0;
        } else {
          double phi = q->angle0 + (q->angle1 - q->angle0) * s / 72.0;
          for (int i = 0; i < 3; i++) pt[i] = q->centre[i] + q->radius * (cos(phi) * q->ref[i] + sin(phi) * vv[i]);
        }
        double rad = sqrt(pt[1] * pt[1] + pt[2] * pt[2]);
        if (rad < SECTION_CORNER_M && fabs(pt[0]) < 0.5)
          return ds_fail(err, DS_EINVAL,
                         "coil circuit '%s' passes %.1f mm from the axis, inside the hexagonal test section "
                         "(%.1f mm to its corners): check the coils.* fields",
                         c[k].name, rad * 1e3, SECTION_CORNER_M * 1e3);
      }
    }
  return DS_OK;
}
