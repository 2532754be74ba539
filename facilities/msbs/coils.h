/*
** coils.h — the electromagnets of the NASA/ODU 6-inch magnetic suspension
** as current paths, and their field by the Biot–Savart law.
**
** A circuit is what one power amplifier drives: a set of paths (circular
** arcs and straight segments) each carrying the circuit's current times its
** signed turn count. Full circular loops (the Helmholtz coils, the side and
** lift coils) are arcs of 2π; a saddle coil is two straight runs along the
** tunnel axis joined by two arcs on its cylinder. The field of a segment is
** the closed form; the field of an arc is the Biot–Savart line integral by
** composite Gauss–Legendre quadrature (8 points per sub-arc of at most 30°),
** whose error falls like ρ^-16 with ρ ≈ 2 d/(R Δφ) (d: distance from the
** wire): below 1e-15 relative anywhere the field maps are surveyed (more than
** 40 mm from any conductor), so the maps' error is the fit's, not this.
**
** The default geometry (ds_msbs_coils_default) is *assumed*: the source
** paper gives the coil systems and their amplifiers but no dimensions. It is
** built around the hexagonal test section (6¼ in across the flats, so
** 91.6 mm to the corners): every conductor lies outside a 92 mm radius.
** Frame: the tunnel frame of the MSBS (x upstream, along the axis the model's
** nose points at zero yaw; y to starboard; z down), origin at the centre of
** the test section. Seven circuits (docs/msbs.md):
**   hcs        Helmholtz pair on the axis, aiding: the axial field Bx
**   hcs_grad   the HCS formers' second winding, opposing: Bxx (drag)
**   scs_1..3   three saddle pairs at 0°, 60°, 120° about the axis
**              (the hexagon's three pairs of flats): transverse fields By, Bz
**   slcs_side  four loops (axis y) fore and aft, opposing: Bxy (side force)
**   slcs_lift  four loops (axis z) fore and aft, opposing: Bxz (lift)
** The paper counts seven amplifiers and assigns six (one HCS, three SCS,
** two SLCS); the seventh drives hcs_grad here (*assumed*).
*/
#ifndef DS_COILS_H
#define DS_COILS_H

#include <stddef.h>

#include "ds_status.h"

#define DS_MU0 1.25663706212e-6   /* vacuum permeability, N/A² (CODATA 2018) */
#define DS_CIRCUIT_MAX_PATHS 24
#define DS_MSBS_NCIRCUITS 7

typedef enum ds_path_kind { DS_PATH_ARC = 0, DS_PATH_SEGMENT = 1 } ds_path_kind;

typedef struct ds_coil_path {
  ds_path_kind kind;
  double turns;            /* signed: ampere-turns per ampere of the circuit */
  /* segment: from a to b (the current flows a → b) */
  double a[3], b[3];
  /* arc: centre, unit axis n, unit in-plane reference u (u ⊥ n), radius;
  ** points c + R (cos φ u + sin φ (n × u)), φ from angle0 to angle1 (the
  ** current flows with increasing φ when angle1 > angle0) */
  double centre[3], axis[3], ref[3], radius, angle0, angle1;
} ds_coil_path;

typedef struct ds_circuit {
  char name[16];
  size_t npaths;
  ds_coil_path path[DS_CIRCUIT_MAX_PATHS];
} ds_circuit;

/* The coil geometry every MSBS spec carries (all *assumed*, all settable as
** facility fields "coils.<name>"). Lengths in m. */
typedef struct ds_msbs_coils {
  double hcs_radius, hcs_separation, hcs_turns, hcs_grad_turns;
  double scs_radius, scs_length, scs_span, scs_turns;        /* span: angle of each saddle, rad */
  double slcs_radius, slcs_axial, slcs_offset, slcs_turns;   /* loops at x = ±axial, ±offset off the axis */
} ds_msbs_coils;

void ds_msbs_coils_default(ds_msbs_coils *g);
/* Checks positivity and that every conductor clears the test section
** (91.7 mm from the axis to the hexagon's corners). */
ds_status ds_msbs_coils_check(const ds_msbs_coils *g, ds_error *err);
/* The seven circuits of the geometry, in the order listed above. */
void ds_msbs_circuits(const ds_msbs_coils *g, ds_circuit c[DS_MSBS_NCIRCUITS]);
extern const char *const ds_msbs_circuit_names[DS_MSBS_NCIRCUITS + 1];

/* Paths. An arc of angle0..angle1 about axis through centre; a full loop is
** 0..2π. axis and ref are normalised (ref made ⊥ axis) here. */
ds_status ds_circuit_add_arc(ds_circuit *c, const double centre[3], const double axis[3], const double ref[3],
                             double radius, double angle0, double angle1, double turns, ds_error *err);
ds_status ds_circuit_add_segment(ds_circuit *c, const double a[3], const double b[3], double turns, ds_error *err);
/* A circular loop of `turns` (signed about `axis`). */
ds_status ds_circuit_add_loop(ds_circuit *c, const double centre[3], const double axis[3], double radius,
                              double turns, ds_error *err);
/* A saddle on the cylinder of radius R about the x axis, x in [−L/2, L/2],
** spanning centre_angle ± span/2 (angle from +y towards +z). */
ds_status ds_circuit_add_saddle(ds_circuit *c, double radius, double length, double centre_angle, double span,
                                double turns, ds_error *err);

/* B (T) at p (m) for 1 A in the circuit (Biot–Savart). */
void ds_circuit_field(const ds_circuit *c, const double p[3], double B[3]);
/* The nearest distance from p to any conductor of the circuit (for the
** quadrature's range of validity). */
double ds_circuit_clearance(const ds_circuit *c, const double p[3]);

/* The field (T per A, as ds_circuit_field) and the clearance (m, as
** ds_circuit_clearance) at npoints points, identical to the bit to the
** one-point functions and several times faster for a survey (the arcs'
** quadrature nodes are computed once). DS_ENOMEM if its scratch fails. */
ds_status ds_circuit_field_many(const ds_circuit *c, size_t npoints, const double (*points)[3], double (*B)[3],
                                double *clearance, ds_error *err);

#endif
