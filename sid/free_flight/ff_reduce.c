/*
** ff_reduce.c — the free-flight data reduction (ff_reduce.h): reads and
** converts the Table-1 channels, smooths the pose, and evaluates the
** kinematics and equations of motion sample by sample into the output
** channels.
*/
#include "ff_reduce.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "angles.h"
#include "ff_kinematics.h"
#include "record_keys.h"
#include "units_si.h"

const char *const sid_ff_smoothed_names[SID_FF_NSMOOTH] = { "RX", "RY", "RZ", "TX", "TY", "TZ" };

void sid_ff_defaults(sid_ff_options *o) {
  memset(o, 0, sizeof *o);
  o->end_fit = 1;
  o->qbar = SID_FF_QBAR_SCALED;
  o->trim_s = -1;
  o->mass_kg = NAN;
  for (int i = 0; i < 6; i++) o->inertia[i] = NAN;
  for (int i = 0; i < 3; i++) o->cg_m[i] = NAN;
  o->diameter_m = o->area_m2 = o->gravity_m_s2 = NAN;
}

/* ------------------------------------------------------------ units */

typedef enum quantity { Q_ANGLE, Q_LENGTH, Q_SPEED, Q_PRESSURE } quantity;

/* The SI unit each quantity must convert to, and the words of the error. */
static const char *const quantity_si[] = { "rad", "m", "m/s", "Pa" };
static const char *const quantity_name[] = { "an angle (deg, rad, ...)", "a length (ft, inch, mm, cm, m, ...)",
                                             "a speed (ft/s, fps, m/s, knots, ...)",
                                             "a pressure (psf, Pa, kPa, psi, ...)" };

/* The values of channel `name` and the factor to SI from its unit label,
** through the project's converter (units_si.h, UDUNITS-2), so every unit
** the CSV reader accepts is accepted here too. The four quantities are
** linear (no offset), so the factor is the converted value of 1; that the
** converted 0 is 0 is checked all the same. A channel without a unit is
** refused: the reduction cannot tell degrees from radians or feet from
** metres, and guessing SI would be silently wrong for a raw Table-1 file. */
ds_status sid_ff_channel(const ds_dataset *in, const char *name, int kind, const double **values, double *scale,
                         ds_error *err) {
  assert(in && name && values);
  const ds_channel *c = ds_dataset_find(in, name);
  if (!c) {
    ds_dataset_values(in, name, err);
    ds_error_prefix(err, "free-flight reduction needs the Table-1 channels: ");
    return DS_ENOTFOUND;
  }
  if (kind < (int)Q_ANGLE || kind > (int)Q_PRESSURE) return ds_fail(err, DS_EINVAL, "unknown quantity %d", kind);
  quantity q = (quantity)kind;
  if (!c->unit[0])
    return ds_fail(err, DS_EINVAL, "channel '%s' has no unit; it must be %s", name, quantity_name[q]);
  double probe[2] = { 1.0, 0.0 };
  ds_unit_si u;
  ds_status st = ds_unit_convert_to_si(c->unit, probe, 2, &u, err);
  if (st != DS_OK) {
    ds_error_prefix(err, "channel '%s': ", name);
    return st;
  }
  if (strcmp(u.si_unit, quantity_si[q]) != 0 || probe[1] != 0 || !(probe[0] > 0) || !isfinite(probe[0]))
    return ds_fail(err, DS_EINVAL, "channel '%s' has unit '%s' (SI: %s); it must be %s", name, c->unit, u.si_unit,
                   quantity_name[q]);
  *scale = probe[0];
  *values = c->values;
  return DS_OK;
}

/* An option when given (finite), else metadata `key`; missing both is an
** error naming the key and the option. */
static ds_status body_value(const ds_dataset *in, double option, const char *key, const char *option_name,
                            double *out, ds_error *err) {
  if (isfinite(option)) {
    *out = option;
    return DS_OK;
  }
  if (!ds_dataset_get_number(in, key, out))
    return ds_fail(err, DS_EINVAL, "the record has no metadata '%s'; give it as option '%s'", key, option_name);
  if (!isfinite(*out)) return ds_fail(err, DS_EINVAL, "metadata '%s' is %g; it must be finite", key, *out);
  return DS_OK;
}

ds_status sid_ff_read_body(const ds_dataset *in, const sid_ff_options *o, sid_ff_result *r, ds_error *err) {
  assert(in && r);
  sid_ff_options defaults;
  if (!o) {
    sid_ff_defaults(&defaults);
    o = &defaults;
  }
  static const char *const ikeys[6] = { DS_KEY_IXX, DS_KEY_IYY, DS_KEY_IZZ, DS_KEY_IXY, DS_KEY_IXZ, DS_KEY_IYZ };
  static const char *const ckeys[3] = { DS_KEY_CG_X, DS_KEY_CG_Y, DS_KEY_CG_Z };
  static const char *const cnames[3] = { "cg[1]", "cg[2]", "cg[3]" };
  ds_status st;
  double I[6];
  if ((st = body_value(in, o->mass_kg, DS_KEY_MASS, "mass", &r->mass_kg, err))) return st;
  for (int i = 0; i < 6; i++)
    if ((st = body_value(in, o->inertia[i], ikeys[i], ikeys[i], &I[i], err))) return st;
  for (int i = 0; i < 3; i++)
    if ((st = body_value(in, o->cg_m[i], ckeys[i], cnames[i], &r->cg_m[i], err))) return st;
  if ((st = body_value(in, o->diameter_m, DS_KEY_DIAMETER, "diameter", &r->diameter_m, err))) return st;
  if (isfinite(o->area_m2) || ds_dataset_get_number(in, DS_KEY_AREA, &r->area_m2)) {
    if ((st = body_value(in, o->area_m2, DS_KEY_AREA, "area", &r->area_m2, err))) return st;
  } else {
    r->area_m2 = M_PI * r->diameter_m * r->diameter_m / 4;
  }
  if ((st = body_value(in, o->gravity_m_s2, DS_KEY_GRAVITY, "gravity", &r->gravity_m_s2, err))) return st;
  if (!(r->mass_kg > 0)) return ds_fail(err, DS_EINVAL, "mass must be positive (got %g kg)", r->mass_kg);
  if (!(r->diameter_m > 0)) return ds_fail(err, DS_EINVAL, "diameter must be positive (got %g m)", r->diameter_m);
  if (!(r->area_m2 > 0)) return ds_fail(err, DS_EINVAL, "area must be positive (got %g m^2)", r->area_m2);
  if (!(r->gravity_m_s2 >= 0)) return ds_fail(err, DS_EINVAL, "gravity must not be negative (got %g m/s^2)", r->gravity_m_s2);
  double (*J)[3] = r->inertia;
  J[0][0] = I[0], J[1][1] = I[1], J[2][2] = I[2];
  J[0][1] = J[1][0] = I[3];
  J[0][2] = J[2][0] = I[4];
  J[1][2] = J[2][1] = I[5];
  /* positive definite by the leading minors (Sylvester) */
  double m1 = J[0][0], m2 = J[0][0] * J[1][1] - J[0][1] * J[0][1];
  double m3 = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[1][2]) - J[0][1] * (J[0][1] * J[2][2] - J[1][2] * J[0][2]) +
              J[0][2] * (J[0][1] * J[1][2] - J[1][1] * J[0][2]);
  if (!(m1 > 0 && m2 > 0 && m3 > 0))
    return ds_fail(err, DS_EINVAL, "the inertia tensor (Ixx %g, Iyy %g, Izz %g, Ixy %g, Ixz %g, Iyz %g kg m^2) is not positive definite",
                   I[0], I[1], I[2], I[3], I[4], I[5]);
  return DS_OK;
}

/* ---------------------------------------------------------- channels */

enum {
  O_T,
  O_SMOOTH,                                 /* RX_smooth .. TZ_smooth */
  O_DOT = O_SMOOTH + SID_FF_NSMOOTH,        /* RX_dot .. TZ_dot */
  O_DDOT = O_DOT + SID_FF_NSMOOTH,          /* RX_ddot .. TZ_ddot */
  O_PHI = O_DDOT + SID_FF_NSMOOTH, O_THETA, O_PSI,
  O_X, O_Y, O_Z,
  O_P, O_Q, O_R, O_PDOT, O_QDOT, O_RDOT,
  O_U0, O_V0, O_W0, O_U0DOT, O_V0DOT, O_W0DOT,
  O_U, O_V, O_W, O_UDOT, O_VDOT, O_WDOT,
  O_AX, O_AY, O_AZ,
  O_FX, O_FY, O_FZ, O_MX, O_MY, O_MZ,
  O_XG, O_YG, O_ZG,
  O_XA, O_YA, O_ZA,
  O_UA, O_VA, O_WA, O_VAIR, O_ALPHA, O_BETA, O_QBAR,
  O_PHAT, O_QHAT, O_RHAT,
  O_CX, O_CY, O_CZ, O_CL, O_CM, O_CN,
  O_COUNT
};

static const struct { const char *name, *unit; } fixed_channels[] = {
  { "phi", "rad" },       { "theta", "rad" },     { "psi", "rad" },
  { "x", "m" },           { "y", "m" },           { "z", "m" },
  { "p", "rad/s" },       { "q", "rad/s" },       { "r", "rad/s" },
  { "p_dot", "rad/s^2" }, { "q_dot", "rad/s^2" }, { "r_dot", "rad/s^2" },
  { "u0", "m/s" },        { "v0", "m/s" },        { "w0", "m/s" },
  { "u0_dot", "m/s^2" },  { "v0_dot", "m/s^2" },  { "w0_dot", "m/s^2" },
  { "u", "m/s" },         { "v", "m/s" },         { "w", "m/s" },
  { "u_dot", "m/s^2" },   { "v_dot", "m/s^2" },   { "w_dot", "m/s^2" },
  { "ax", "m/s^2" },      { "ay", "m/s^2" },      { "az", "m/s^2" },
  { "X", "N" },           { "Y", "N" },           { "Z", "N" },
  { "L", "N m" },         { "M", "N m" },         { "N", "N m" },
  { "Xg", "N" },          { "Yg", "N" },          { "Zg", "N" },
  { "Xa", "N" },          { "Ya", "N" },          { "Za", "N" },
  { "u_air", "m/s" },     { "v_air", "m/s" },     { "w_air", "m/s" },
  { "V", "m/s" },         { "alpha", "rad" },     { "beta", "rad" },    { "qbar", "Pa" },
  { "phat", "" },         { "qhat", "" },         { "rhat", "" },
  { "CX", "" },           { "CY", "" },           { "CZ", "" },
  { "Cl", "" },           { "Cm", "" },           { "Cn", "" },
};

static void cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

/* Removes the 2π jumps of an angle record that crossed ±180° (a roll or
** yaw that turns through), so the series smooths a continuous signal. */
static void unwrap(double *a, size_t n) {
  double shift = 0, prev = a[0];
  for (size_t i = 1; i < n; i++) {
    double d = a[i] - prev;   /* step of the raw record */
    prev = a[i];
    if (d > M_PI) shift -= 2 * M_PI;
    else if (d < -M_PI) shift += 2 * M_PI;
    a[i] += shift;
  }
}

ds_status sid_free_flight(const ds_dataset *in, const sid_ff_options *opt_in, ds_dataset **out, sid_ff_result *res_out,
                          ds_error *err) {
  assert(in && out);
  *out = NULL;
  sid_ff_options defaults;
  if (!opt_in) {
    sid_ff_defaults(&defaults);
    opt_in = &defaults;
  }
  const sid_ff_options *o = opt_in;
  sid_ff_result res_local, *res = res_out ? res_out : &res_local;
  memset(res, 0, sizeof *res);
  ds_status st;
  double *work = NULL;
  sid_smooth_plan *plan = NULL;
  ds_dataset *ds = NULL, *sliced = NULL;

  double dt;
  if ((st = ds_dataset_sample_interval(in, &dt, err))) return st;
  size_t N = in->nsamples;
  if (N < 8) return ds_fail(err, DS_EINVAL, "free-flight reduction needs at least 8 samples (got %zu)", N);
  if (isnan(o->trim_s) || !isfinite(o->trim_s)) return ds_fail(err, DS_EINVAL, "trim must be a finite time (got %g s)", o->trim_s);
  const double *raw[SID_FF_NSMOOTH], *Vm, *Qm;
  double scale[SID_FF_NSMOOTH], sV, sQ;
  for (int c = 0; c < SID_FF_NSMOOTH; c++)
    if ((st = sid_ff_channel(in, sid_ff_smoothed_names[c], c < 3 ? Q_ANGLE : Q_LENGTH, &raw[c], &scale[c], err)))
      return st;
  if ((st = sid_ff_channel(in, "V", Q_SPEED, &Vm, &sV, err))) return st;
  if ((st = sid_ff_channel(in, "Q", Q_PRESSURE, &Qm, &sQ, err))) return st;
  if ((st = sid_ff_read_body(in, o, res, err))) return st;
  const double *t_in = ds_dataset_find(in, "t")->values;
  for (size_t k = 0; k < N; k++) {
    if (!(Vm[k] > 0) || !isfinite(Vm[k]))
      return ds_fail(err, DS_EINVAL, "channel 'V' is %g at sample %zu (t = %g s); the measured airspeed must be positive",
                     Vm[k], k + 1, t_in[k]);
    if (!isfinite(Qm[k]))
      return ds_fail(err, DS_EINVAL, "channel 'Q' is %g at sample %zu; it must be finite", Qm[k], k + 1);
  }

  ds = ds_dataset_new(N);
  if (!ds) return ds_fail(err, DS_ENOMEM, "out of memory for the reduced data set");
  double *ch[O_COUNT];
  if ((st = ds_dataset_add_copy(ds, "t", "s", t_in, err))) goto done;
  ch[O_T] = ds->channels[0].values;
  for (int c = 0; c < SID_FF_NSMOOTH; c++) {
    static const char *const suffix[3] = { "_smooth", "_dot", "_ddot" };
    static const char *const units[2][3] = { { "rad", "rad/s", "rad/s^2" }, { "m", "m/s", "m/s^2" } };
    for (int d = 0; d < 3; d++) {
      char name[DS_NAME_MAX];
      snprintf(name, sizeof name, "%s%s", sid_ff_smoothed_names[c], suffix[d]);
      ch[O_SMOOTH + d * SID_FF_NSMOOTH + c] = ds_dataset_add_unset(ds, name, units[c >= 3][d], err);
      if (!ch[O_SMOOTH + d * SID_FF_NSMOOTH + c]) {
        st = err ? err->status : DS_ENOMEM;
        goto done;
      }
    }
  }
  for (int c = O_PHI; c < O_COUNT; c++) {
    ch[c] = ds_dataset_add_unset(ds, fixed_channels[c - O_PHI].name, fixed_channels[c - O_PHI].unit, err);
    if (!ch[c]) {
      st = err ? err->status : DS_ENOMEM;
      goto done;
    }
  }

  /* smoothing: the SI record of each channel, angles unwrapped */
  work = malloc(N * sizeof *work);
  plan = sid_smooth_plan_new(N, err);
  if (!work || !plan) {
    st = work ? (err ? err->status : DS_ENOMEM) : ds_fail(err, DS_ENOMEM, "out of memory");
    goto done;
  }
  /* With cutoff_highest, a first pass finds the six Wiener cutoffs and the
  ** second smooths every channel with the highest: a channel that carries
  ** little of the motion (the roll of a capsule that hardly rolls) gets a
  ** Wiener cutoff below the pitch–yaw frequency, which the 1-2-3 angles mix
  ** into it, and would lose that part of the motion (docs/free_flight.md,
  ** "The VST study"). */
  double highest = 0;
  for (int pass = o->cutoff_highest ? 0 : 1; pass < 2; pass++) {
    for (int c = 0; c < SID_FF_NSMOOTH; c++) {
      for (size_t k = 0; k < N; k++) work[k] = raw[c][k] * scale[c];
      if (c < 3) unwrap(work, N);
      sid_smooth_options so;
      sid_smooth_defaults(&so);
      so.cutoff_hz = o->cutoff_highest ? (pass == 1 ? highest : 0) : (o->cutoff_hz[c] > 0 ? o->cutoff_hz[c] : 0);
      so.end_fit = o->end_fit;
      so.end_errors = 0;   /* the reduction does not report them; they would be 7 of its 8 smoothing passes */
      st = sid_smooth_run(plan, work, dt, &so, ch[O_SMOOTH + c], ch[O_DOT + c], ch[O_DDOT + c], &res->smooth[c], err);
      if (st) {
        ds_error_prefix(err, "channel '%s': ", sid_ff_smoothed_names[c]);
        goto done;
      }
      if (res->smooth[c].cutoff_hz > highest) highest = res->smooth[c].cutoff_hz;
    }
  }

  /* kinematics and equations of motion, sample by sample */
  const double m = res->mass_kg, S = res->area_m2, cbar = res->diameter_m, g = res->gravity_m_s2;
  const double (*I)[3] = (const double (*)[3])res->inertia;
  const double *r_cg = res->cg_m;
  for (size_t k = 0; k < N; k++) {
    double a[3], ad[3], add[3], xn[3], xd[3], xdd[3];
    for (int i = 0; i < 3; i++) {
      a[i] = ch[O_SMOOTH + i][k], ad[i] = ch[O_DOT + i][k], add[i] = ch[O_DDOT + i][k];
      xn[i] = ch[O_SMOOTH + 3 + i][k], xd[i] = ch[O_DOT + 3 + i][k], xdd[i] = ch[O_DDOT + 3 + i][k];
    }
    double C[3][3], w[3], wd[3];
    sid_ff_dcm123(a[0], a[1], a[2], C);
    sid_ff_rates123(a[1], a[2], ad, w);
    sid_ff_rate_derivs123(a[1], a[2], ad, add, wd);
    sid_ff_angles321(C, &ch[O_PHI][k], &ch[O_THETA][k], &ch[O_PSI][k]);
    /* Eq. 6–7: U0 = C Ṫ; U̇0 = Ċ Ṫ + C T̈, Ċ = −[ω×] C */
    double U0[3], CT2[3], U0d[3], wxU0[3];
    for (int i = 0; i < 3; i++) {
      U0[i] = C[i][0] * xd[0] + C[i][1] * xd[1] + C[i][2] * xd[2];
      CT2[i] = C[i][0] * xdd[0] + C[i][1] * xdd[1] + C[i][2] * xdd[2];
    }
    cross(w, U0, wxU0);
    for (int i = 0; i < 3; i++) U0d[i] = -wxU0[i] + CT2[i];
    /* Eq. 3–5: the CG */
    double wxr[3], wdxr[3], U[3], Ud[3], wxU[3], acc[3];
    cross(w, r_cg, wxr);
    cross(wd, r_cg, wdxr);
    for (int i = 0; i < 3; i++) U[i] = U0[i] + wxr[i], Ud[i] = U0d[i] + wdxr[i];
    cross(w, U, wxU);
    for (int i = 0; i < 3; i++) acc[i] = Ud[i] + wxU[i];
    /* CG position in T: nose + C_bTᵀ r_cg */
    for (int i = 0; i < 3; i++) ch[O_X + i][k] = xn[i] + C[0][i] * r_cg[0] + C[1][i] * r_cg[1] + C[2][i] * r_cg[2];
    /* Eq. 10 */
    double Iw[3], Iwd[3], wxIw[3];
    for (int i = 0; i < 3; i++) {
      Iw[i] = I[i][0] * w[0] + I[i][1] * w[1] + I[i][2] * w[2];
      Iwd[i] = I[i][0] * wd[0] + I[i][1] * wd[1] + I[i][2] * wd[2];
    }
    cross(w, Iw, wxIw);
    /* the air: free stream (−V, 0, 0) in T */
    double Vfree = Vm[k] * sV, Ua[3];
    for (int i = 0; i < 3; i++) Ua[i] = U[i] + Vfree * C[i][0];
    double Va = sqrt(Ua[0] * Ua[0] + Ua[1] * Ua[1] + Ua[2] * Ua[2]);
    double qbar = Qm[k] * sQ;
    if (o->qbar == SID_FF_QBAR_SCALED) qbar *= (Va / Vfree) * (Va / Vfree);
    double iqS = 1 / (qbar * S), iqSc = iqS / cbar, h = cbar / (2 * Va);
    for (int i = 0; i < 3; i++) {
      ch[O_P + i][k] = w[i];
      ch[O_PDOT + i][k] = wd[i];
      ch[O_U0 + i][k] = U0[i];
      ch[O_U0DOT + i][k] = U0d[i];
      ch[O_U + i][k] = U[i];
      ch[O_UDOT + i][k] = Ud[i];
      ch[O_AX + i][k] = acc[i];
      double F = m * acc[i], Fg = m * g * C[i][0], Mi = Iwd[i] + wxIw[i];
      ch[O_FX + i][k] = F;
      ch[O_MX + i][k] = Mi;
      ch[O_XG + i][k] = Fg;
      ch[O_XA + i][k] = F - Fg;
      ch[O_UA + i][k] = Ua[i];
      ch[O_PHAT + i][k] = w[i] * h;
      ch[O_CX + i][k] = (F - Fg) * iqS;
      ch[O_CL + i][k] = Mi * iqSc;
    }
    ch[O_VAIR][k] = Va;
    ch[O_ALPHA][k] = ds_atan2(Ua[2], Ua[0]);
    ch[O_BETA][k] = asin(Ua[1] / Va);
    ch[O_QBAR][k] = qbar;
  }

  if ((st = ds_dataset_copy_meta(ds, in))) {
    st = ds_fail(err, st, "out of memory copying metadata");
    goto done;
  }
  ds_record rec = { ds, DS_OK };
  ds_record_text(&rec, DS_KEY_REDUCTION, "free_flight");
  for (int c = 0; c < SID_FF_NSMOOTH; c++) {
    char key[DS_NAME_MAX];
    snprintf(key, sizeof key, DS_KEY_CUTOFF_PREFIX "%s", sid_ff_smoothed_names[c]);
    ds_record_number(&rec, key, res->smooth[c].cutoff_hz);
  }
  double trim = o->trim_s;
  if (trim < 0) {
    trim = 0;
    for (int c = 0; c < SID_FF_NSMOOTH; c++) trim = fmax(trim, 1.0 / res->smooth[c].cutoff_hz);
  }
  res->trim_s = trim;
  ds_record_number(&rec, DS_KEY_TRIM, trim);
  ds_record_text(&rec, DS_KEY_QBAR_FROM, o->qbar == SID_FF_QBAR_SCALED ? "scaled" : "measured");
  if ((st = ds_record_done(&rec, "free-flight reduction", err))) goto done;

  res->first = 0;
  res->count = N;
  if (trim > 0) {
    double t0 = t_in[0] + trim, t1 = t_in[N - 1] - trim;
    if (!(t1 - t0 >= 7 * dt)) {
      st = ds_fail(err, DS_EINVAL, "trim %g s%s leaves fewer than 8 samples of the %g s record", trim,
                   o->trim_s < 0 ? " (automatic: one period of the lowest cutoff)" : "", t_in[N - 1] - t_in[0]);
      goto done;
    }
    /* a half-sample tolerance keeps sample times that are t0 up to rounding */
    sliced = ds_dataset_slice(ds, t0 - 0.5 * dt, t1 + 0.5 * dt, err);
    if (!sliced) {
      st = err ? err->status : DS_ENOMEM;
      goto done;
    }
    res->first = (size_t)lround((ds_dataset_find(sliced, "t")->values[0] - t_in[0]) / dt);
    res->count = sliced->nsamples;
    ds_dataset_free(ds);
    ds = sliced;
  }
  *out = ds;
  ds = NULL;
  st = DS_OK;
done:
  ds_dataset_free(ds);
  sid_smooth_plan_free(plan);
  free(work);
  return st;
}
