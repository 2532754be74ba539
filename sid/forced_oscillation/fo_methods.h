/*
** fo_methods.h — the classical reductions of oscillatory pitch tests
** (source paper Eqs. 11–16), on the coefficient histories a TDT run produces
** (facilities/tdt/tdt_reduce.h): the integration method and the specific point
** method for forced oscillation, and the decay-envelope method for free
** oscillation. The linear dynamic derivative model by regression is
** sid/regression/regression.h's job on the same channels (Cm ~ 1 + alpha + qhat).
**
** Motion: α(t) = α0 + A sin(ωt + φ); A and φ come from a least-squares
** harmonic fit of the encoder angle at the drive frequency over the window
** used, so the methods work on any record (torque mode, real data) without
** assuming the phase. k = ωc̄/(2V) is the reduced frequency.
**
** Integration method (whole cycles t0 .. t0 + N T only):
**   Cm0  = 1/(NT) ∫ Cm dt
**   Cma  = 2/(A NT) ∫ Cm sin(ωt+φ) dt        (in phase: Cmα − k² Cmq̇)
**   Cmq  = 2/(k A NT) ∫ Cm cos(ωt+φ) dt      (out of phase / k: Cmq + Cmα̇)
** The paper's Eq. (11)–(13) omit the 1/T of the mean and write Eq. (13)
** with M = q̄Sc̄ Cm; they are the same integrals. Trapezoidal rule on the
** samples with the end point interpolated at exactly t0 + N T, which for a
** periodic integrand over whole periods is exact to the sampling of the
** signal's harmonics. A record that is not a whole number of cycles is
** trimmed to the whole cycles it holds and the estimate's message says so;
** with trim = 0 it is an error (an incomplete cycle biases the result
** towards one side of the α sweep).
**
** Specific point method, per cycle, then averaged over the cycles:
**   q_max at ωt+φ = 0 (α = α0 rising), q_min at π, q̇_min at π/2 (α max),
**   q̇_max at 3π/2 (α min);
**   Cm0 = ½ [Cm(q_max) + Cm(q_min)]
**   Cmq = [Cm(q_max) − Cm(q_min)] / (2 k A)     (Eq. 15: V/(c̄Aω) [ ... ], with
**                                                the paper's "+" a misprint)
**   Cma = −[Cm(q̇_max) − Cm(q̇_min)] / (2 A)     (Eq. 16)
** Cm at an instant is the value of a local degree-6 polynomial fitted to the
** samples within ±window·T (default window 0.025), which reproduces smooth
** histories to ~1e-9 and averages noise over the window. Standard errors are
** the cycle-to-cycle scatter / √N widened by t_{N−1}(0.97725)/2, so that
** ±2 std_error is the 95.45 % Student interval of N cycles (the plain
** scatter / √N covered 91 % at ±2 with N = 8).
**
** Decay envelope (free oscillation): peaks and troughs of α − ᾱ located by
** parabolic interpolation; the decay rate σ is the slope of ln|peak| against
** time (least squares on all extrema), ω_d from their spacing. A wind-off
** record gives σ_off, ω_off of the mechanism; then, with I_P the pitch
** inertia about the pivot,
**   c_aero = 2 I_P (σ_on − σ_off),   k_aero = I_P (ω_on² + σ_on² − ω_off² − σ_off²)
**   Cmq = −c_aero · 2V / (q̄ S c̄²),   Cma = −k_aero / (q̄ S c̄).
** (the pivot at the CG; otherwise these are the derivatives about the pivot.)
** A yaw record (metadata axis = "yaw": the model rolled 90° on the sting,
** tdt_rig.h) gives Cnb = k_aero/(q̄Sc̄) and Cnr = −c_aero · 2V/(q̄Sc̄²)
** instead (the pivot moment is −q̄Sc̄ Cn, β = θ, r = −θ̇); so does the FTO
** regression (Cn0, Cnb, Cnr on 1, β, r̂).
** Coulomb option (coulomb = 1): bearing friction T_c makes the envelope
** lose a constant d = 2T_c/k per half cycle on top of the viscous ratio,
** so a plain exponential fit reads it as extra damping — more so wind-off,
** where k (the spring alone) is small. The wind-off extrema then give r and
** d, hence σ_off and T_c = d k_off / 2; the wind-on fit uses
** d_on = 2 T_c / k_on and estimates only r.
*/
#ifndef SID_FO_METHODS_H
#define SID_FO_METHODS_H

#include "dataset.h"
#include "ds_status.h"
#include "estimate.h"

typedef struct sid_fo_opts {
  const char *moment;       /* coefficient channel, default "Cm" */
  int trim;                 /* 1 (default): trim to whole cycles; 0: error */
  double window;            /* specific point: half window as a fraction of T (0: 0.025) */
  int coulomb;              /* decay envelope: 1 = model the bearing's Coulomb friction (below) */
  int tare;                 /* FTO: 1 (default) = subtract the wind-off mechanism; 0 = ignore it */
  double smooth_cutoff;     /* FTO regression: smoothing cutoff (Hz); 0 = chosen by the Wiener filter */
} sid_fo_opts;

void sid_fo_opts_default(sid_fo_opts *o);

/* e must be initialised by the caller (sid_estimate_init); fills Cm0, Cma,
** Cmq with std errors, truth from the data set, and nsamples, fit_error. */
ds_status sid_fo_integration(const ds_dataset *ds, const sid_fo_opts *o, sid_estimate *e, ds_error *err);
ds_status sid_fo_specific_point(const ds_dataset *ds, const sid_fo_opts *o, sid_estimate *e, ds_error *err);

/* Damped-oscillation fit of one record's channel: decay rate σ (1/s),
** damped frequency ω_d (rad/s), mean, their standard errors, number of
** extrema used. Fails with fewer than 4 extrema. */
typedef struct sid_decay {
  double sigma, omega_d, mean;
  double sigma_se, omega_se;
  double drop;              /* Coulomb fit: amplitude drop per half cycle (rad); 0 otherwise */
  int nextrema;
} sid_decay;

/* drop < 0: viscous envelope only (ln|extremum| linear in t). drop = NaN:
** fit the half-cycle recurrence a_{i+1} = r a_i − d of the extrema
** amplitudes, which holds for viscous (r = e^{−σπ/ω_d}) plus Coulomb
** (d = 2 T_c / k) damping, estimating r and d. drop >= 0: the same with d
** fixed (the wind-on record, with T_c known from the tare). */
ds_status sid_decay_fit(const double *t, const double *x, size_t n, double drop, sid_decay *d, ds_error *err);

/* FTO decay-envelope method on a tdt_fto data set: channels alpha (wind on)
** and tare_alpha (wind off, when present; without it the mechanism is
** assumed lossless and springless), metadata pivot_inertia, qbar,
** velocity, reference_length, reference_area. Fills Cma and Cmq. */
ds_status sid_fto_decay(const ds_dataset *ds, const sid_fo_opts *o, sid_estimate *e, ds_error *err);

/* FTO regression: α, α̇, α̈ of both records by Fourier–Wiener smoothing
** (smooth.h); the wind-off record identifies the mechanism by least squares,
**   I_P α̈ = m0 + m1 α + m2 α̇ [+ m3 tanh(α̇/ε)]   (spring, viscous [, Coulomb]),
** and the wind-on aerodynamic moment coefficient
**   Cm = (I_P α̈ − M_mech(α, α̇)) / (q̄ S c̄)
** is regressed on 1, α, q̂ = α̇ c̄/(2V) (sid_ls_fit: conventional and
** colour-corrected bounds). 5 % of the record at each end is left out (the
** smoothed derivatives' end errors). Fills Cm0, Cma, Cmq and the
** mechanism's spring, friction_viscous [, friction_coulomb]. */
ds_status sid_fto_regression(const ds_dataset *ds, const sid_fo_opts *o, sid_estimate *e, ds_error *err);

#endif
