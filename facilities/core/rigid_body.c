/*
** rigid_body.c — the 13-state fixed-mass equations of motion, their
** providers (gravity, aerodynamics), and the implicit α̇/β̇ solution
** (rigid_body.h). Called from the integrator's right-hand side, so nothing
** here allocates.
*/
#include "rigid_body.h"

#include <assert.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "angles.h"
#include "quaternion.h"

/* The small vector helpers compute into locals and store last: their
** output often lies in the same struct as their input (the kinematics),
** and stores that might alias the input would make the compiler reload it
** after each (the same arithmetic either way). */
static inline void cross(const double a[3], const double b[3], double c[3]) {
  const double c0 = a[1] * b[2] - a[2] * b[1], c1 = a[2] * b[0] - a[0] * b[2], c2 = a[0] * b[1] - a[1] * b[0];
  c[0] = c0, c[1] = c1, c[2] = c2;
}

static inline double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static inline void matvec(const double m[3][3], const double v[3], double o[3]) {
  const double v0 = v[0], v1 = v[1], v2 = v[2];
  const double o0 = m[0][0] * v0 + m[0][1] * v1 + m[0][2] * v2, o1 = m[1][0] * v0 + m[1][1] * v1 + m[1][2] * v2,
               o2 = m[2][0] * v0 + m[2][1] * v1 + m[2][2] * v2;
  o[0] = o0, o[1] = o1, o[2] = o2;
}

static inline void matTvec(const double m[3][3], const double v[3], double o[3]) {
  const double v0 = v[0], v1 = v[1], v2 = v[2];
  const double o0 = m[0][0] * v0 + m[1][0] * v1 + m[2][0] * v2, o1 = m[0][1] * v0 + m[1][1] * v1 + m[2][1] * v2,
               o2 = m[0][2] * v0 + m[1][2] * v1 + m[2][2] * v2;
  o[0] = o0, o[1] = o1, o[2] = o2;
}

/* Is any α̇/β̇ partial of l nonzero? x != 0 for a double (±0 give 0;
** subnormals, infinities and NaNs not) is its bit pattern without the sign
** bit being nonzero: the twelve OR-ed as integers, which vectorises, where
** twelve floating-point comparisons did not (~40 instructions). */
static inline uint64_t nonzero_bits(double x) {
  uint64_t b;
  memcpy(&b, &x, sizeof b);
  return b << 1;
}
static inline int has_rate_partials(const ds_rb_loads *l) {
  uint64_t acc = 0;
  for (int i = 0; i < 3; i++)
    acc |= nonzero_bits(l->dforce_dadot[i]) | nonzero_bits(l->dforce_dbdot[i]) | nonzero_bits(l->dmoment_dadot[i]) |
           nonzero_bits(l->dmoment_dbdot[i]);
  return acc != 0;
}

ds_status ds_rb_init(ds_rigid_body *rb, const ds_body *body, ds_error *err) {
  memset(rb, 0, sizeof *rb);
  ds_status st = ds_body_check(body, err);
  if (st != DS_OK) return st;
  rb->body = *body;
  rb->quat_gain = 1.0;
  int none[3] = { 0, 0, 0 };
  return ds_rb_set_constraints(rb, 0, none, err);
}

ds_status ds_rb_add_provider(ds_rigid_body *rb, const char *name, ds_rb_provider_fn fn, void *ctx, ds_error *err) {
  if (rb->nproviders >= DS_RB_MAX_PROVIDERS)
    return ds_fail(err, DS_EINVAL, "too many force providers (at most %d)", DS_RB_MAX_PROVIDERS);
  rb->provider[rb->nproviders++] = (ds_rb_provider){ name, fn, ctx };
  return DS_OK;
}

ds_status ds_rb_set_constraints(ds_rigid_body *rb, int fix_translation, const int lock[3], ds_error *err) {
  rb->fix_translation = fix_translation != 0;
  int idx[3], n = 0;
  for (int i = 0; i < 3; i++) {
    rb->lock_rotation[i] = lock[i] != 0;
    if (!lock[i]) idx[n++] = i;
  }
  memset(rb->inertia_inv_free, 0, sizeof rb->inertia_inv_free);
  const double (*I)[3] = rb->body.inertia;
  double a[3][3], inv[3][3];
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) a[i][j] = I[idx[i]][idx[j]];
  if (n == 1) {
    inv[0][0] = 1.0 / a[0][0];
  } else if (n == 2) {
    double det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    if (!(det > 0)) return ds_fail(err, DS_EINVAL, "the free block of the inertia tensor is singular");
    inv[0][0] = a[1][1] / det, inv[1][1] = a[0][0] / det;
    inv[0][1] = -a[0][1] / det, inv[1][0] = -a[1][0] / det;
  } else if (n == 3) {
    double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                 a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    if (!(det > 0)) return ds_fail(err, DS_EINVAL, "the inertia tensor is singular");
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) {
        /* cofactor transpose */
        int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
        inv[i][j] = (a[r0][c0] * a[r1][c1] - a[r0][c1] * a[r1][c0]) / det;
      }
  }
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) rb->inertia_inv_free[idx[i]][idx[j]] = inv[i][j];
  return DS_OK;
}

void ds_rb_state_init(double y[DS_RB_NSTATE], const double pos[3], const double vel[3], double phi, double theta,
                      double psi, const double omega[3]) {
  for (int i = 0; i < 3; i++) {
    y[DS_RB_POS + i] = pos[i];
    y[DS_RB_VEL + i] = vel[i];
    y[DS_RB_RATE + i] = omega[i];
  }
  ds_quat_from_euler321(phi, theta, psi, y + DS_RB_QUAT);
}

void ds_rb_force_at(const ds_body *body, const double F[3], const double r[3], ds_rb_loads *l) {
  double arm[3] = { r[0] - body->cg_m[0], r[1] - body->cg_m[1], r[2] - body->cg_m[2] }, m[3];
  cross(arm, F, m);
  for (int i = 0; i < 3; i++) {
    l->force[i] += F[i];
    l->moment[i] += m[i];
  }
}

/* The bodies of the two providers of this file (gravity, aerodynamics),
** inline: ds_rb_derivatives calls them directly when a rigid body has them
** (provider_loads below), and the provider functions are these. */
static inline __attribute__((always_inline)) void gravity_loads(const ds_rb_gravity *g, const ds_rb_kin *k,
                                                                ds_rb_loads *out) {
  double gb[3];
  matTvec(k->dcm, g->g_earth, gb);
  for (int i = 0; i < 3; i++) out->force[i] = k->body->mass_kg * gb[i];
}

static inline __attribute__((always_inline)) ds_status aero_loads(ds_rb_aero *a, const ds_rb_kin *k,
                                                                  ds_rb_loads *out, ds_error *err) {
  double V = k->airspeed;
  if (!(V > 0)) return DS_OK;
  double rho = a->air.density_kg_m3, sound = a->air.speed_of_sound_m_s;
  if (a->use_atmosphere) {
    /* density and speed of sound only: the rest of the gas state (a second
    ** pow() for the viscosity) is not needed for the loads */
    ds_status st = ds_air_standard_flow(a->altitude0_m - k->pos_m[2], &rho, &sound, err);
    if (st != DS_OK) return st;
  }
  a->last_density_kg_m3 = rho, a->last_speed_of_sound_m_s = sound;
  const double cbar = k->body->diameter_m;
  ds_aero_state s;
  /* α and β as the kinematics computed them (one arctangent each per
  ** evaluation, not two); αT and φA only for models that read them. */
  ds_aero_state_from_angles_inline(k->v_air_body, k->omega, V, k->alpha, k->beta, cbar, 0, 0, V / sound,
                                   ds_aero_uses_total_angle(a->aero), &s);
  ds_aero_coeffs c, da, db;
  ds_status st = ds_aero_eval(a->aero, &s, &c, &da, &db, err);
  if (st != DS_OK) return st;
  double qS = 0.5 * rho * V * V * k->body->area_m2;
  double qSc = qS * cbar, hat = cbar / (2 * V);   /* α̇̂ = α̇ c̄/(2V) */
  out->force[0] = qS * c.CX, out->force[1] = qS * c.CY, out->force[2] = qS * c.CZ;
  out->moment[0] = qSc * c.Cl, out->moment[1] = qSc * c.Cm, out->moment[2] = qSc * c.Cn;
  out->dforce_dadot[0] = qS * hat * da.CX, out->dforce_dadot[1] = qS * hat * da.CY;
  out->dforce_dadot[2] = qS * hat * da.CZ;
  out->dforce_dbdot[0] = qS * hat * db.CX, out->dforce_dbdot[1] = qS * hat * db.CY;
  out->dforce_dbdot[2] = qS * hat * db.CZ;
  out->dmoment_dadot[0] = qSc * hat * da.Cl, out->dmoment_dadot[1] = qSc * hat * da.Cm;
  out->dmoment_dadot[2] = qSc * hat * da.Cn;
  out->dmoment_dbdot[0] = qSc * hat * db.Cl, out->dmoment_dbdot[1] = qSc * hat * db.Cm;
  out->dmoment_dbdot[2] = qSc * hat * db.Cn;
  return DS_OK;
}

/* Provider p's loads into *l, zeroed first. Gravity and the aerodynamics
** (every facility has them) are called directly, inline, which is what
** made the provider bookkeeping ~180 instructions an evaluation; a
** facility's own providers (a sting, the MSBS magnet) through the pointer.
** The same functions either way, so the same bits. */
static inline __attribute__((always_inline)) ds_status provider_loads(const ds_rb_provider *p, const ds_rb_kin *k,
                                                                      ds_rb_loads *l, ds_error *err) {
  *l = (ds_rb_loads){ .force = { 0 } };   /* inline stores, not a memset call per provider */
  if (p->fn == ds_rb_gravity_provider) {
    gravity_loads(p->ctx, k, l);
    return DS_OK;
  }
  if (p->fn == ds_rb_aero_provider) return aero_loads(p->ctx, k, l, err);
  return p->fn(p->ctx, k, l, err);
}

/* Gradients of α = atan2(w, u) and β = asin(v / V) with respect to the
** air-relative body velocity. */
static void angle_gradients(const double va[3], double ga[3], double gb[3]) {
  double uw2 = va[0] * va[0] + va[2] * va[2];
  double V2 = uw2 + va[1] * va[1];
  memset(ga, 0, 3 * sizeof *ga);
  memset(gb, 0, 3 * sizeof *gb);
  if (!(uw2 > 1e-300)) return;
  double uw = sqrt(uw2);
  ga[0] = -va[2] / uw2;
  ga[2] = va[0] / uw2;
  gb[0] = -va[1] * va[0] / (V2 * uw);
  gb[1] = uw / V2;
  gb[2] = -va[1] * va[2] / (V2 * uw);
}

/* The kinematics at (t, y) into k, and the wind's rate (earth frame) and
** velocity (body axes) for the α̇/β̇ solution. `full` (a constant where
** inlined): also the normalised quaternion and the earth velocity, which
** providers and the state derivatives may read; output code's sample
** evaluation (ds_rb_sample_eval) needs neither. */
static inline __attribute__((always_inline)) void kinematics(const ds_rigid_body *rb, double t, const double *y,
                                                             ds_rb_kin *k, double wind_rate[3], double wind_body[3],
                                                             const int full) {
  k->t = t;
  k->body = &rb->body;
  for (int i = 0; i < 3; i++) {
    k->pos_m[i] = y[DS_RB_POS + i];
    k->vel_body[i] = y[DS_RB_VEL + i];
    k->omega[i] = y[DS_RB_RATE + i];
  }
  if (full) {
    double qn = sqrt(y[6] * y[6] + y[7] * y[7] + y[8] * y[8] + y[9] * y[9]);
    for (int i = 0; i < 4; i++) k->quat[i] = y[DS_RB_QUAT + i] / qn;
  }
  ds_quat_to_dcm_inline(y + DS_RB_QUAT, k->dcm);
  if (full) matvec(k->dcm, k->vel_body, k->vel_earth);
  for (int i = 0; i < 3; i++) wind_rate[i] = wind_body[i] = 0;
  if (rb->wind) {
    double we[3], wr[3];   /* (locals: k need not be in memory for the call) */
    rb->wind(rb->wind_ctx, t, k->pos_m, we, wr);
    for (int i = 0; i < 3; i++) k->wind_earth[i] = we[i], wind_rate[i] = wr[i];
    matTvec(k->dcm, k->wind_earth, wind_body);
  } else {
    k->wind_earth[0] = k->wind_earth[1] = k->wind_earth[2] = 0;
  }
  for (int i = 0; i < 3; i++) k->v_air_body[i] = k->vel_body[i] - wind_body[i];
  const double *va = k->v_air_body;
  k->airspeed = sqrt(dot(va, va));
  if (k->airspeed > 0) {
    k->alpha = ds_atan2(va[2], va[0]);
    double sb = va[1] / k->airspeed;
    k->beta = asin(sb > 1 ? 1 : sb < -1 ? -1 : sb);
  } else {
    k->alpha = k->beta = 0;
  }
  k->alpha_dot = k->beta_dot = 0;
}

/* tot += l, the sums in the order of the providers. */
static inline void add_loads(ds_rb_loads *tot, const ds_rb_loads *l) {
  for (int i = 0; i < 3; i++) {
    tot->force[i] += l->force[i];
    tot->moment[i] += l->moment[i];
    tot->dforce_dadot[i] += l->dforce_dadot[i];
    tot->dforce_dbdot[i] += l->dforce_dbdot[i];
    tot->dmoment_dadot[i] += l->dmoment_dadot[i];
    tot->dmoment_dbdot[i] += l->dmoment_dbdot[i];
  }
}

/* α̇ and β̇ from the loads tot (with their partials) at the kinematics k.
** v̇_air = V̇ + ω×w_b − Cᵀẇ (the wind seen from rotating body axes);
** V̇ = F/m − ω×V, or −ω×V with the translation fixed (constant earth
** velocity). α̇ = ∇α·v̇_air, β̇ = ∇β·v̇_air with F linear in α̇, β̇. */
static inline __attribute__((always_inline)) ds_status rate_solution(const ds_rigid_body *rb, const ds_rb_kin *k,
                                                                     const ds_rb_loads *tot, const double wxv[3],
                                                                     const double wind_body[3],
                                                                     const double wind_rate[3], double *ad_out,
                                                                     double *bd_out, ds_error *err) {
  const double m = rb->body.mass_kg;
  const int free_tr = !rb->fix_translation;
  double wxw[3], wr_body[3], a0[3];
  cross(k->omega, wind_body, wxw);
  matTvec(k->dcm, wind_rate, wr_body);
  for (int i = 0; i < 3; i++) a0[i] = (free_tr ? tot->force[i] / m : 0) - wxv[i] + wxw[i] - wr_body[i];
  double ga[3], gb[3];
  angle_gradients(k->v_air_body, ga, gb);
  double fa = free_tr ? 1.0 / m : 0.0;
  double A11 = 1 - fa * dot(ga, tot->dforce_dadot), A12 = -fa * dot(ga, tot->dforce_dbdot);
  double A21 = -fa * dot(gb, tot->dforce_dadot), A22 = 1 - fa * dot(gb, tot->dforce_dbdot);
  double r1 = dot(ga, a0), r2 = dot(gb, a0);
  double det = A11 * A22 - A12 * A21;
  if (!(fabs(det) > 1e-12))
    return ds_fail(err, DS_ESOLVER,
                   "at t=%g s the alpha-dot/beta-dot force terms make the equations of motion singular "
                   "(CNadot or CYbdot too large for this mass)", k->t);
  *ad_out = (r1 * A22 - A12 * r2) / det;
  *bd_out = (A11 * r2 - A21 * r1) / det;
  return DS_OK;
}

/* l's loads with the α̇/β̇ terms added (the totals F, M; a provider's own). */
static inline void rate_terms(const ds_rb_loads *l, double ad, double bd, double F[3], double M[3]) {
  for (int i = 0; i < 3; i++) {
    F[i] = l->force[i] + l->dforce_dadot[i] * ad + l->dforce_dbdot[i] * bd;
    M[i] = l->moment[i] + l->dmoment_dadot[i] * ad + l->dmoment_dbdot[i] * bd;
  }
}

/* A provider's own loads with its α̇/β̇ terms: force += (∂F/∂α̇ α̇ + ∂F/∂β̇ β̇),
** the terms summed first (unlike the totals above). */
static inline void add_rate_terms(const ds_rb_loads *l, double ad, double bd, double F[3], double M[3]) {
  for (int i = 0; i < 3; i++) {
    F[i] = l->force[i] + (l->dforce_dadot[i] * ad + l->dforce_dbdot[i] * bd);
    M[i] = l->moment[i] + (l->dmoment_dadot[i] * ad + l->dmoment_dbdot[i] * bd);
  }
}

ds_status ds_rb_derivatives(const ds_rigid_body *rb, double t, const double *y, double *ydot, ds_rb_eval *ev,
                            ds_error *err) {
  assert(ydot || ev);
  ds_rb_kin kb, *k = ev ? &ev->kin : &kb;
  double wind_rate[3], wind_body[3];
  kinematics(rb, t, y, k, wind_rate, wind_body, 1);

  /* Loads with α̇ = β̇ = 0, and their partials. The first provider writes
  ** the total itself (tot = loads of provider 0, as before, without the
  ** copy) unless the caller keeps each provider's loads (ev). */
  ds_rb_loads tot, lb;
  if (rb->nproviders == 0) memset(&tot, 0, sizeof tot);
  for (size_t j = 0; j < rb->nproviders; j++) {
    ds_rb_loads *l = ev ? &ev->each[j] : j == 0 ? &tot : &lb;
    ds_status st = provider_loads(&rb->provider[j], k, l, err);
    if (st != DS_OK) return st;
    if (j == 0) {
      if (l != &tot) tot = *l;
      continue;
    }
    add_loads(&tot, l);
  }

  const double m = rb->body.mass_kg;
  double wxv[3];
  cross(k->omega, k->vel_body, wxv);
  int free_tr = !rb->fix_translation;
  /* Without α̇/β̇ terms (every partial zero, the common case) the loads do
  ** not depend on α̇, β̇: F and M are the sums as they stand, and α̇, β̇
  ** themselves are only needed when the caller asked for them (ev). */
  const int implicit = has_rate_partials(&tot);
  double F[3], M[3];
  if (!implicit && !ev) {
    memcpy(F, tot.force, sizeof F);
    memcpy(M, tot.moment, sizeof M);
    goto motion;
  }
  double ad = 0, bd = 0;   /* (set by rate_solution; the compiler cannot see it) */
  ds_status st = rate_solution(rb, k, &tot, wxv, wind_body, wind_rate, &ad, &bd, err);
  if (st != DS_OK) return st;
  k->alpha_dot = ad;
  k->beta_dot = bd;
  if (!implicit) {
    memcpy(F, tot.force, sizeof F);
    memcpy(M, tot.moment, sizeof M);
  } else {
    rate_terms(&tot, ad, bd, F, M);
  }
  if (ev) {
    for (size_t j = 0; implicit && j < rb->nproviders; j++) {
      ds_rb_loads *l = &ev->each[j];
      add_rate_terms(l, ad, bd, l->force, l->moment);
    }
    memcpy(ev->force, F, sizeof F);
    memcpy(ev->moment, M, sizeof M);
  }

motion:
  /* Only the kinematics and loads asked for (output channels): the state
  ** derivatives below are not needed. */
  if (!ydot) return DS_OK;
  /* Translation. */
  memcpy(ydot + DS_RB_POS, k->vel_earth, 3 * sizeof(double));
  for (int i = 0; i < 3; i++) ydot[DS_RB_VEL + i] = (free_tr ? F[i] / m : 0) - wxv[i];
  /* Attitude, with norm control. */
  ds_quat_derivative_inline(y + DS_RB_QUAT, k->omega, rb->quat_gain, ydot + DS_RB_QUAT);
  /* Rotation: I ω̇ = M − ω×Iω on the free rates. */
  double Iw[3], wxIw[3], rhs[3];
  matvec(rb->body.inertia, k->omega, Iw);
  cross(k->omega, Iw, wxIw);
  for (int i = 0; i < 3; i++) rhs[i] = M[i] - wxIw[i];
  matvec(rb->inertia_inv_free, rhs, ydot + DS_RB_RATE);
  return DS_OK;
}

int ds_rb_sample_applies(const ds_rigid_body *rb) {
  int aero = 0;
  for (size_t j = 0; j < rb->nproviders; j++) {
    if (rb->provider[j].fn == ds_rb_aero_provider) aero++;
    else if (rb->provider[j].fn != ds_rb_gravity_provider) return 0;
  }
  return rb->nproviders <= DS_RB_SAMPLE_PROVIDERS && aero <= 1;
}

ds_status ds_rb_sample_eval(const ds_rigid_body *rb, double t, const double *y, ds_rb_sample *o, ds_error *err) {
  assert(rb->nproviders <= DS_RB_SAMPLE_PROVIDERS);
  ds_rb_kin k;
  double wind_rate[3], wind_body[3];
  kinematics(rb, t, y, &k, wind_rate, wind_body, 0);
  /* ds_rb_derivatives' sums, in its order (tot = provider 0's loads, then
  ** each further one added), on locals */
  ds_rb_loads each[DS_RB_SAMPLE_PROVIDERS], tot;
  const ds_rb_loads *la = NULL;
  const ds_rb_aero *aero = NULL;
  if (rb->nproviders == 0) memset(&tot, 0, sizeof tot);
  for (size_t j = 0; j < rb->nproviders; j++) {
    const ds_rb_provider *p = &rb->provider[j];
    each[j] = (ds_rb_loads){ .force = { 0 } };
    if (p->fn == ds_rb_gravity_provider) {
      gravity_loads(p->ctx, &k, &each[j]);
    } else {
      assert(p->fn == ds_rb_aero_provider);
      ds_status st = aero_loads(p->ctx, &k, &each[j], err);
      if (st != DS_OK) return st;
      la = &each[j], aero = p->ctx;
    }
    if (j == 0) tot = each[j];
    else add_loads(&tot, &each[j]);
  }
  double wxv[3], ad = 0, bd = 0;
  cross(k.omega, k.vel_body, wxv);
  const int implicit = has_rate_partials(&tot);
  ds_status st = rate_solution(rb, &k, &tot, wxv, wind_body, wind_rate, &ad, &bd, err);
  if (st != DS_OK) return st;
  o->alpha = k.alpha, o->beta = k.beta, o->airspeed = k.airspeed, o->alpha_dot = ad, o->beta_dot = bd;
  for (int i = 0; i < 3; i++) o->v_air_body[i] = k.v_air_body[i], o->wind_earth[i] = k.wind_earth[i];
  if (!implicit) {
    memcpy(o->force, tot.force, sizeof o->force);
    memcpy(o->moment, tot.moment, sizeof o->moment);
  } else {
    rate_terms(&tot, ad, bd, o->force, o->moment);
  }
  o->has_aero = la && k.airspeed > 0;
  if (o->has_aero) {
    if (implicit) {
      add_rate_terms(la, ad, bd, o->aero_force, o->aero_moment);
    } else {
      memcpy(o->aero_force, la->force, sizeof o->aero_force);
      memcpy(o->aero_moment, la->moment, sizeof o->aero_moment);
    }
    o->density_kg_m3 = aero->last_density_kg_m3, o->speed_of_sound_m_s = aero->last_speed_of_sound_m_s;
  }
  return DS_OK;
}

double ds_rb_kinetic_energy(const ds_rigid_body *rb, const double *y) {
  const double *v = y + DS_RB_VEL, *w = y + DS_RB_RATE;
  double Iw[3];
  matvec(rb->body.inertia, w, Iw);
  return 0.5 * rb->body.mass_kg * dot(v, v) + 0.5 * dot(w, Iw);
}

void ds_rb_angular_momentum_earth(const ds_rigid_body *rb, const double *y, double h[3]) {
  double c[3][3], Iw[3];
  ds_quat_to_dcm(y + DS_RB_QUAT, c);
  matvec(rb->body.inertia, y + DS_RB_RATE, Iw);
  matvec(c, Iw, h);
}

ds_status ds_rb_gravity_provider(void *ctx, const ds_rb_kin *k, ds_rb_loads *out, ds_error *err) {
  gravity_loads(ctx, k, out);
  return DS_OK;
}

ds_status ds_rb_aero_air(const ds_rb_aero *a, const ds_rb_kin *k, ds_air *air, ds_error *err) {
  if (!a->use_atmosphere) {
    *air = a->air;
    return DS_OK;
  }
  return ds_air_standard(air, a->altitude0_m - k->pos_m[2], err);
}

ds_status ds_rb_aero_coeffs(const ds_rb_aero *a, const ds_rb_kin *k, ds_aero_state *s, ds_aero_coeffs *c,
                            ds_error *err) {
  ds_air air;
  ds_status st = ds_rb_aero_air(a, k, &air, err);
  if (st != DS_OK) return st;
  ds_aero_state_from_motion(k->v_air_body, k->omega, k->body->diameter_m, k->alpha_dot, k->beta_dot,
                            k->airspeed / air.speed_of_sound_m_s, s);
  return ds_aero_eval(a->aero, s, c, NULL, NULL, err);
}

ds_status ds_rb_aero_provider(void *ctx, const ds_rb_kin *k, ds_rb_loads *out, ds_error *err) {
  return aero_loads(ctx, k, out, err);
}
