/*
** oe_model.h — the dynamic model an output-error fit adjusts: the interface
** every facility model implements (the 1-DOF pitch model of the TDT rigs in
** oe_pitch.c today; the VST and MSBS models later) so that one engine
** (output_error.h) serves them all.
**
** A model instance belongs to one run (one data set): it carries that run's
** conditions (dynamic pressure, inertia, geometry, ...), read from the data
** set's metadata when it is built. It has
**   - nx states x, with ẋ = f(t, x, θ, u);
**   - np named parameters θ (aerodynamic coefficients, initial states, sensor
**     biases, friction), each marked global (shared by all runs of a joint
**     fit) or per run (initial states and biases: one copy per run);
**   - nu inputs u(t), taken from measured channels and interpolated linearly;
**   - ny outputs y = h(t, x, θ, u), matched to measured channels.
** It supplies the analytic Jacobians ∂f/∂x, ∂f/∂θ, ∂h/∂x, ∂h/∂θ and the
** initial state x0(θ) with ∂x0/∂θ, so that forward sensitivities
** (ṡ = ∂f/∂x s + ∂f/∂θ, integrated with the states) give exact output
** gradients. Matrices are row-major.
**
** Callbacks are called from inside the integrator (DOP853 or CVODES) and
** Ipopt: they must not allocate, must not fail except by returning nonzero
** (the engine turns that into a recoverable integrator failure), and must
** not touch global state.
*/
#ifndef SID_OE_MODEL_H
#define SID_OE_MODEL_H

#include <stddef.h>
#include "dataset.h"
#include "ds_status.h"

#define SID_OE_MAX_STATES 16
#define SID_OE_MAX_IO 8
#define SID_OE_MAX_MODEL_PARAMS 32

typedef struct sid_oe_param_info {
  const char *name;        /* "Cmq": the name scripts and estimates use */
  const char *unit;        /* for printing: "1/rad", "rad", "N m s/rad" */
  int per_run;             /* 1: one copy per run in a joint fit (initial states, biases) */
  int default_free;        /* estimated when the user names no parameters */
  double scale;            /* typical magnitude: finite-difference steps, sensitivity tolerances */
  double search_lo, search_hi; /* box of the global search when the user gives no bounds
                                 (per-run parameters: offsets from the model's default value) */
} sid_oe_param_info;

typedef struct sid_oe_model sid_oe_model;

typedef struct sid_oe_model_ops {
  const char *name;        /* "pitch" */
  void (*destroy)(sid_oe_model *m);
  /* f = ẋ. Returns 0; > 0 when f cannot be evaluated at this state (CVODES
  ** retries with a smaller step); < 0 when the state has left the model's
  ** domain for good (the simulation ends at once: a diverging motion). */
  int (*rhs)(const sid_oe_model *m, double t, const double *x, const double *theta,
             const double *u, double *f);
  /* A = ∂f/∂x (nx × nx), B = ∂f/∂θ (nx × np). */
  int (*jac)(const sid_oe_model *m, double t, const double *x, const double *theta,
             const double *u, double *A, double *B);
  /* y = h(t, x, θ, u); C = ∂h/∂x (ny × nx), D = ∂h/∂θ (ny × np). */
  void (*output)(const sid_oe_model *m, double t, const double *x, const double *theta,
                 const double *u, double *y, double *C, double *D);
  /* x0(θ) and X0 = ∂x0/∂θ (nx × np). */
  void (*initial)(const sid_oe_model *m, const double *theta, double *x0, double *X0);
  /* Optional (NULL: rhs, then jac): f, A and B in one call, for a model
  ** whose right-hand side and Jacobians share work (the pitch model's sin,
  ** cos and tanh); the sensitivity integration calls it at every stage.
  ** The rhs's return convention; f, A and B as rhs and jac give them. */
  int (*rhs_jac)(const sid_oe_model *m, double t, const double *x, const double *theta,
                 const double *u, double *f, double *A, double *B);
} sid_oe_model_ops;

/* Every model struct begins with this header. */
struct sid_oe_model {
  const sid_oe_model_ops *ops;
  size_t nx, np, nu, ny;
  const sid_oe_param_info *param;     /* np entries */
  double theta[SID_OE_MAX_MODEL_PARAMS]; /* default values: the conditions' friction,
                                       guesses from the data for initial states and Cma */
  char input[SID_OE_MAX_IO][DS_NAME_MAX];   /* channels feeding u */
  char output[SID_OE_MAX_IO][DS_NAME_MAX];  /* channels y is matched to */
  char description[128];              /* "1-DOF pitch, q̄ = 2160 Pa, Iyy = 2.2e-3 kg m²" */
  char label[16];                     /* run label for per-run names ("tare": alpha0_tare);
                                         "" numbers the runs (alpha0_run2) */
  size_t output_stride[SID_OE_MAX_IO];/* an output read every stride samples and interpolated
                                         between (a camera slower than the record): the engine
                                         measures its noise on the readings; 0 or 1: every sample */
};

static inline void sid_oe_model_free(sid_oe_model *m) {
  if (m) m->ops->destroy(m);
}

/* Index of parameter `name` in m, or -1. */
int sid_oe_model_param_index(const sid_oe_model *m, const char *name);

/* ------------------------------------------------------------------ pitch
** The 1-DOF pitch model of the TDT rigs (free-to-oscillate, and forced
** oscillation in torque mode), model pitching about a pivot:
**
**   I α̈ = q̄ S c̄ [Cm0 + Cmα α + Cmq q̂] + Mg(α) − k_s (α − α_s)
**         − c_v α̇ − c_c tanh(α̇/ε) + T(t)
**
** q̂ = α̇ c̄/(2V); Mg the gravity moment of a CG offset from the pivot,
** written Mg = g_s sin α + g_c cos α; k_s a centring spring; T the drive
** torque input (forced oscillation in torque mode). States α, α̇; output the
** measured α plus a bias. Parameters: Cm0, Cma, Cmq, alpha0, alpha_dot0,
** alpha_bias, friction_viscous, friction_coulomb, spring, spring_alpha.
** A yaw record (conditions.yaw) names the first six Cn0, Cnb, Cnr, beta0,
** beta_dot0, beta_bias (oe_pitch.c).
** q̄ = V = 0 is a wind-off record (the tare run): mechanism only. */
typedef struct sid_oe_pitch_conditions {
  double qbar_pa;             /* dynamic pressure q̄ */
  double velocity_mps;        /* V, for q̂ */
  double diameter_m;          /* reference length c̄ */
  double area_m2;             /* reference area S */
  double inertia_kgm2;        /* pitch inertia about the pivot */
  double gravity_sin_nm;      /* g_s of Mg = g_s sin α + g_c cos α */
  double gravity_cos_nm;      /* g_c */
  double friction_viscous;    /* c_v, N m s/rad (default value of the parameter) */
  double friction_coulomb;    /* c_c, N m (default value of the parameter) */
  double coulomb_epsilon;     /* ε of the smooth sign, rad/s */
  double spring_nm_per_rad;   /* k_s (default value of the parameter) */
  double spring_alpha_rad;    /* α_s */
  char alpha_channel[DS_NAME_MAX];   /* measured α; "alpha" by default */
  char torque_channel[DS_NAME_MAX];  /* drive torque input; "" for none */
  int yaw;                    /* 1: the model rolled 90° on the sting (a record with axis = "yaw"):
                                 the parameters are Cn0, Cnb, Cnr, beta0, beta_dot0, beta_bias
                                 and the aerodynamic moment −K (Cn0 + Cnb β − Cnr k β̇) */
} sid_oe_pitch_conditions;

/* Conditions with everything zero, channel "alpha", ε = 0.02 rad/s. */
void sid_oe_pitch_conditions_init(sid_oe_pitch_conditions *c);

/* Reads the conditions from a data set's metadata (see docs/output_error.md
** for the keys: qbar or density with velocity, diameter, area, inertia,
** friction, gravity). Fields already set in c (nonzero) are kept when the
** metadata lacks them. */
ds_status sid_oe_pitch_conditions_from_dataset(sid_oe_pitch_conditions *c, const ds_dataset *ds,
                                               ds_error *err);

/* A pitch model with conditions c. When ds is not NULL, the defaults of the
** initial states come from its first α samples and the default Cma from the
** oscillation frequency seen in the data (so that a fit without a start value
** starts near the right frequency). */
sid_oe_model *sid_oe_pitch_new(const sid_oe_pitch_conditions *c, const ds_dataset *ds,
                               ds_error *err);

/* ------------------------------------------------------------ free flight
** The 6DOF free flight of a Vertical Spin Tunnel record (oe_free_flight.c;
** docs/free_flight.md): states CG position and velocity, the 1-2-3 angles
** and body rates; outputs the record's RX RY RZ TX TY TZ in its units;
** input the measured V; linear aerodynamics CA CN0 CNa CYb Cl0 Clp Cm0 Cma
** Cmq Cnb Cnr and per run the initial states x0 … r0. Mass, inertia, CG,
** diameter, area and gravity from the metadata (as sid.free_flight). */
sid_oe_model *sid_oe_free_flight_new(const ds_dataset *ds, ds_error *err);

/* The model for a data set by its "facility" metadata (tdt_fto, tdt_fo) or by
** name ("pitch"); conditions from the metadata. */
sid_oe_model *sid_oe_model_for_dataset(const char *kind, const ds_dataset *ds, ds_error *err);

/* The models of one data set's runs: its record, and for a TDT
** free-to-oscillate record with a "tare_alpha" channel (tare 1, or < 0 —
** the default — when the channel is there; 0: not) also the wind-off
** release, labelled "tare", so that the mechanism (spring, bearing friction)
** is estimated jointly with the aerodynamics. Fills models[0..1]; returns how
** many (0 on failure). */
size_t sid_oe_models_for_dataset(const char *kind, const ds_dataset *ds, int tare,
                                 sid_oe_model **models, ds_error *err);

/* The CVODES tolerances a fit of these n models needs, for the ones the user
** left unset (NaN): 1e-9 / 1e-12 when a wind-off tare run is among them (a
** free-to-oscillate record with its tare: at 1e-7 the cost is too rough near
** the optimum for Ipopt's line search, docs/output_error.md), otherwise the
** engine's defaults (sid_oe_options_init). Given values are kept. */
void sid_oe_models_default_tolerances(sid_oe_model *const *models, size_t n, double *rtol,
                                      double *atol);

/* The pitch model's q̄ (and V) come from the mean of the measured q record
** (metadata qbar_measured), which carries its own error: adds the variance
** it gives Cm0, Cma (∝ 1/q̄) and Cmq (∝ q̄^(-1/2), V from q̄) — the sample
** variance of channel "qbar" over its length, a white record's — to their
** std_error and std_error_colored (the CRB stays the data's bound). Nothing
** when the data set has no qbar channel or no qbar_measured. For a fit of
** one data set (its record and its tare). */
struct sid_estimate;
void sid_oe_pitch_add_condition_variance(const ds_dataset *ds, struct sid_estimate *e);

#endif
