/*
** vst_internal.h — the parts of the Vertical Spin Tunnel facility, one file
** each, composed by vst_run.c: the tunnel (test-section geometry and the
** events that end a run), the two operators (release draw, airspeed
** loop), the fan (flow lag, rpm, the probe's dynamic pressure with the
** blade-passing tone) and the flight (the 6DOF in the moving air, the fan
** state appended, integrated between the operator's adjustments).
*/
#ifndef DS_VST_INTERNAL_H
#define DS_VST_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "air.h"
#include "integrator.h"
#include "rigid_body.h"
#include "rng.h"
#include "turbulence.h"
#include "vst.h"

#define DS_VST_GRAVITY 9.80665
#define DS_VST_FT 0.3048
#define DS_VST_PSF (0.45359237 * 9.80665 / (0.3048 * 0.3048))

ds_status ds_vst_run(const ds_facility *f, const ds_run_request *req, ds_dataset **out, ds_error *err);

/* ---- tunnel (vst_tunnel.c) ---- */

/* Root functions: 12 walls, the floor (bottom of the test section, +X_T)
** and the top; each is the clearance (m) of a sphere of radius_m about the
** CG from that face, positive inside. */
enum { VST_ROOT_WALL0 = 0, VST_ROOT_FLOOR = 12, VST_ROOT_TOP = 13, VST_NROOTS = 14 };
/* The walls' inward normals (cos, sin of their azimuths), computed once per
** run: the root functions are evaluated at every step end. */
typedef struct vst_walls {
  double cos_az[12], sin_az[12];
} vst_walls;
void vst_tunnel_walls(vst_walls *w);
void vst_tunnel_clearances(const ds_vst *f, const vst_walls *w, double radius_m, const double cg_T[3],
                           double g[VST_NROOTS]);
/* Why a run ended at root `root` ("hit the wall", ...). */
const char *vst_tunnel_event(int root);

/* ---- operators (vst_operator.c) ---- */

/* The release: 1-2-3 angles (rad), body rates (rad/s) and CG velocity in
** T (m/s), from the release.* fields with their spreads times `factor`
** (the "release" noise source; 0: exactly the means). */
void vst_release_draw(const ds_vst *f, double factor, ds_rng *rng, double angles123[3], double rates[3],
                      double vel_T[3]);

typedef struct vst_operator {
  double base_speed;   /* m/s, the release speed */
  double integral;     /* ∫ dead-banded height error dt (m s) */
} vst_operator;

/* The airspeed command after one look at the model: height_error_m is the
** CG's X_T as seen `delay` ago (positive: below the test height, so more
** speed) and sink_rate_m_s its rate then, noise_m_s the command noise of
** this adjustment. Clamped to [0, max_speed]. */
double vst_operator_command(const ds_vst *f, vst_operator *op, double height_error_m, double sink_rate_m_s,
                            double period_s, double noise_m_s);

/* ---- fan (vst_fan.c) ---- */

/* d V_tunnel / dt for the first-order flow lag. */
static inline double vst_fan_speed_rate(const ds_vst *f, double v_m_s, double command_m_s) {
  return (command_m_s - v_m_s) / f->fan_time_constant;
}
static inline double vst_fan_rpm(const ds_vst *f, double v_m_s) { return f->fan_rpm_per_speed * v_m_s; }

/* The probe's reading (Pa) per sample into q_Pa: ½ ρ V² of the tunnel
** flow, times (1 + a sin φ(t)) for the "fan_tone" source (frequency blades
** × rpm(t) / 60, the tone API of noise.h), plus the "q" transducer's white
** noise. rpm[] is the fan speed per sample. */
ds_status vst_probe_q(const ds_vst *f, const ds_run_request *req, double rho, const double *t, const double *v_tunnel,
                      const double *rpm, size_t n, double *q_Pa, ds_error *err);

/* ---- flight (vst_flight.c) ---- */

enum { VST_STATE_FAN = DS_RB_NSTATE, VST_NSTATE = DS_RB_NSTATE + 1 };

typedef struct vst_flight {
  const ds_vst *spec;
  ds_rigid_body rb;
  ds_rb_gravity gravity;
  ds_rb_aero aero;
  int aero_index;
  ds_turbulence turb;
  int turbulent;
  size_t pieces_per_sample;    /* turbulence grid intervals in one sample interval (the grid step divides it) */
  ds_turbulence_piece piece;   /* the grid interval being integrated: the gusts the right-hand side sees */
  double command;      /* current fan command (m/s) */
  double v_tunnel;     /* tunnel speed of the state being evaluated */
  double radius;       /* clearance sphere about the CG */
  vst_walls walls;
  ds_error err;
} vst_flight;

/* Sets up the body in the tunnel: gravity, aerodynamics in air, Dryden
** gusts ("turbulence" source, frozen at the release speed) if present. */
ds_status vst_flight_init(vst_flight *fl, const ds_vst *f, const ds_run_request *req, const ds_air *air,
                          double v_release, ds_error *err);
void vst_flight_free(vst_flight *fl);

/* Integrates from y0 (VST_NSTATE states) at the record's rate into states
** (ns × VST_NSTATE), the operator adjusting the fan every operator.period;
** *n_out samples are written (fewer when a root ends the run, *root >= 0,
** at *t_event). `it` is an integrator for VST_NSTATE states, VST_NROOTS roots. */
ds_status vst_flight_integrate(vst_flight *fl, const ds_run_request *req, ds_integrator *it, const double *y0,
                               size_t ns, double *states, size_t *n_out, int *root, double *t_event,
                               size_t *steps, ds_error *err);

/* Evaluates the equations of motion at a stored state (for the channels). */
ds_status vst_flight_eval(vst_flight *fl, double t, const double *y, ds_rb_eval *ev, ds_error *err);

#endif
