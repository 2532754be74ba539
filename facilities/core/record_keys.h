/*
** record_keys.h — the metadata keys of a run's record, declared once. A
** facility writes them, a reduction reads them back (tdt_reduce.c, the
** forced-oscillation methods, the free-flight reduction), scripts see them
** as ds.meta.<key> and ds.truth.<name>: each key is a constant here, so no
** key string is spelled in two files and a misspelt one is a compile error.
** Also the record helpers every facility uses: a writer that keeps the
** first failure (one check per block of ds_dataset_set_* calls), the body
** and truth blocks, and the reader of a required key.
**
** A new key: add the constant (with its unit and who writes it), use it on
** both sides, list it in docs/reference/facility.md's metadata line.
*/
#ifndef DS_RECORD_KEYS_H
#define DS_RECORD_KEYS_H

#include "aero.h"
#include "body.h"
#include "dataset.h"
#include "ds_status.h"

/* what and how (text) */
#define DS_KEY_FACILITY "facility"            /* "tdt_fo", "tdt_fto", "free_flight", ... */
#define DS_KEY_MODE "mode"                    /* tdt_fo: "motion" or "torque" */
#define DS_KEY_GAS "gas"                      /* "air" or "r134a" */
#define DS_KEY_AXIS "axis"                    /* tdt_fo: "pitch" or "yaw" (the model rolled 90° on the sting) */
#define DS_KEY_REDUCTION "reduction"          /* the reduction that made a derived record */
/* flow (SI) */
#define DS_KEY_VELOCITY "velocity"            /* m/s, as set */
#define DS_KEY_VELOCITY_MEASURED "velocity_measured"   /* m/s, from the measured q̄ and the density */
#define DS_KEY_QBAR "qbar"                    /* Pa, as set */
#define DS_KEY_QBAR_MEASURED "qbar_measured"  /* Pa, mean of the q transducer's record */
#define DS_KEY_DENSITY "density"              /* kg/m^3 */
#define DS_KEY_SPEED_OF_SOUND "speed_of_sound"   /* m/s */
#define DS_KEY_MACH "mach"
#define DS_KEY_REDUCED_FREQUENCY "reduced_frequency"   /* ω d / 2V */
/* motion and sampling */
#define DS_KEY_MEAN_ALPHA "mean_alpha"        /* rad */
#define DS_KEY_AMPLITUDE "amplitude"          /* rad */
#define DS_KEY_FREQUENCY "frequency"          /* Hz */
#define DS_KEY_CYCLES "cycles"
#define DS_KEY_RELEASE_ALPHA "release_alpha"  /* rad */
#define DS_KEY_DURATION "duration"            /* s */
#define DS_KEY_SAMPLE_RATE "sample_rate"      /* Hz */
#define DS_KEY_FILTER_CUTOFF "filter_cutoff"  /* Hz; 0 when the filter is off */
#define DS_KEY_FILTER_ORDER "filter_order"
#define DS_KEY_HARMONICS "harmonics"          /* of the encoder fit in tdt_reduce */
#define DS_KEY_SEED "seed"
#define DS_KEY_RUN_INDEX "run_index"
/* geometry (ds_record_body) */
#define DS_KEY_REFERENCE_LENGTH "reference_length"   /* m: the body's diameter */
#define DS_KEY_REFERENCE_AREA "reference_area"       /* m^2 */
#define DS_KEY_MASS "mass"                    /* kg */
#define DS_KEY_IYY "Iyy"                      /* kg m^2, about the CG */
#define DS_KEY_CG_X "cg_x"                    /* m, body axes from the nose */
#define DS_KEY_CG_Y "cg_y"
#define DS_KEY_CG_Z "cg_z"
#define DS_KEY_PIVOT "pivot"                  /* m, station */
#define DS_KEY_PIVOT_INERTIA "pivot_inertia"  /* kg m^2, about the pivot */
#define DS_KEY_BALANCE_STATION "balance_station"     /* m */
#define DS_KEY_FULL_SCALE_PREFIX "full_scale."       /* + FX..MZ: balance full scale, N or N m */
/* free flight (sim.free_flight, the VST): the body under its own names */
#define DS_KEY_DIAMETER "diameter"            /* m */
#define DS_KEY_AREA "area"                    /* m^2 */
#define DS_KEY_IXX "Ixx"                      /* kg m^2, tensor elements about the CG */
#define DS_KEY_IZZ "Izz"
#define DS_KEY_IXY "Ixy"
#define DS_KEY_IXZ "Ixz"
#define DS_KEY_IYZ "Iyz"
#define DS_KEY_GRAVITY "gravity"              /* m/s^2 */
#define DS_KEY_TEMPERATURE "temperature"      /* K */
#define DS_KEY_PRESSURE "pressure"            /* Pa */
#define DS_KEY_VISCOSITY "viscosity"          /* Pa s */
#define DS_KEY_AERO "aero"                    /* "linear", "table", "none" */
#define DS_KEY_STEPS "steps"                  /* integrator steps */
#define DS_KEY_RHS_EVALS "rhs_evals"
#define DS_KEY_EVENT "event"                  /* text: why the run stopped early */
#define DS_KEY_EVENT_TIME "event_time"        /* s */
/* the VST (facilities/vst/vst_run.c) */
#define DS_KEY_POSE "pose"                    /* text: the pose method, "least_squares" or "paper" */
#define DS_KEY_DEWPOINT "dewpoint"            /* K */
#define DS_KEY_RELEASE_SPEED "release_speed"  /* m/s */
#define DS_KEY_RELEASE_RX "release.RX"        /* rad, the release attitude (123 angles) */
#define DS_KEY_RELEASE_RY "release.RY"
#define DS_KEY_RELEASE_RZ "release.RZ"
#define DS_KEY_CAMERAS "cameras"              /* how many cameras */
#define DS_KEY_DOTS "dots"                    /* how many dots on the model */
/* the MSBS (facilities/msbs/msbs.c; read by sid/two_step and sid/output_error/oe_yaw) */
#define DS_KEY_WIND "wind"                    /* 1 wind on, 0 a wind-off release */
#define DS_KEY_RELEASE_YAW "release_yaw"      /* rad */
#define DS_KEY_RELEASE_PITCH "release_pitch"  /* rad */
#define DS_KEY_RELEASE_ROLL "release_roll"    /* rad */
#define DS_KEY_CONTRACTION_RATIO "contraction_ratio"
#define DS_KEY_Q_CALIBRATION "q_calibration"  /* the q transducer's factor */
#define DS_KEY_CORE_MOMENT "core_moment"      /* A m^2, the magnetised core's moment */
#define DS_KEY_CAMERA_FRAME_RATE "camera_frame_rate"   /* Hz */
#define DS_KEY_CAMERA_FRAMES "camera_frames"
#define DS_KEY_CAMERA_POSE "camera_pose"      /* text: the pose method */
#define DS_KEY_BX "bx"                        /* T, the axial field as set */
#define DS_KEY_CURRENT_NOISE "current_noise"  /* A, the MSBS current recorders' white noise (sid.msbs_yaw) */
#define DS_KEY_MAP_PREFIX "map."              /* + quantity "." circuit: the rig's field maps, T/A or T/(A m) */
#define DS_KEY_TARE "tare"                    /* 1 when the record carries a wind-off release (tare_<channel>) */
/* a derived record (sid/two_step): the filter's tuning and consistency */
#define DS_KEY_TWO_STEP_Q_ROT "two_step.q_rot"
#define DS_KEY_TWO_STEP_Q_TRANS "two_step.q_trans"
#define DS_KEY_TWO_STEP_NIS_ROT "two_step.nis_rot"
#define DS_KEY_TWO_STEP_NIS_TRANS "two_step.nis_trans"
/* a derived record (sid/free_flight/ff_reduce.c) */
#define DS_KEY_TRIM "trim"                    /* s trimmed at each end */
#define DS_KEY_CUTOFF_PREFIX "cutoff."              /* + a smoothed channel: sid.free_flight's Wiener cut-off, Hz */
#define DS_KEY_QBAR_FROM "qbar_from"          /* text: "measured" or "scaled" */
/* a loaded file (dataset_csv.c) */
#define DS_KEY_LOAD_DROPPED_ROWS "load.dropped_rows"
#define DS_KEY_LOAD_INTERPOLATED_SAMPLES "load.interpolated_samples"
/* truth: "truth." + a parameter name (ds_record_truth; read back by
** sid_estimate_set_truth and ds.truth in scripts) */
#define DS_KEY_TRUTH_PREFIX "truth."
#define DS_KEY_TRUTH_FRICTION_VISCOUS DS_KEY_TRUTH_PREFIX "friction.viscous"   /* N m s/rad */
#define DS_KEY_TRUTH_FRICTION_COULOMB DS_KEY_TRUTH_PREFIX "friction.coulomb"   /* N m */
#define DS_KEY_TRUTH_SPRING DS_KEY_TRUTH_PREFIX "spring"                       /* N m/rad */
#define DS_KEY_TRUTH_BX DS_KEY_TRUTH_PREFIX "Bx"                 /* T, the plant's axial field at the centre (MSBS) */
#define DS_KEY_TRUTH_K_M DS_KEY_TRUTH_PREFIX "k_m"               /* N m/rad, the magnetic spring moment * Bx (MSBS) */
#define DS_KEY_TRUTH_CORE_MOMENT DS_KEY_TRUTH_PREFIX "core_moment"   /* A m^2 (MSBS) */
#define DS_KEY_TARE_TRUTH_K_M "tare." DS_KEY_TRUTH_K_M          /* the wind-off release's truth.k_m */

/* The balance channels of a TDT record, wind on and wind off (tare), in
** balance component order FX FY FZ MX MY MZ (balance.h). */
extern const char *const ds_channel_balance[6];
extern const char *const ds_channel_tare[6];

/* A writer of metadata that keeps the first failure, so a block of keys
** is checked once: ds_record r = { ds }; ds_record_number(&r, ...); ...;
** if (r.status) return ds_fail(err, r.status, ...). */
typedef struct ds_record {
  ds_dataset *ds;
  ds_status status;
} ds_record;

void ds_record_number(ds_record *r, const char *key, double value);
void ds_record_text(ds_record *r, const char *key, const char *text);
/* reference_length, reference_area, mass, Iyy, cg_x/y/z of the body. */
void ds_record_body(ds_record *r, const ds_body *b);
/* mass, diameter, area: the body as free flight names it. */
void ds_record_free_body(ds_record *r, const ds_body *b);
/* Ixx, Iyy, Izz, Ixy, Ixz, Iyz about the CG, then cg_x, cg_y, cg_z. */
void ds_record_inertia_cg(ds_record *r, const ds_body *b);
/* "truth.<name>" for every parameter of the truth model; a parameter the
** model cannot give as one number is left out (never written as 0). */
void ds_record_truth(ds_record *r, const ds_aero *aero);
/* The status of the block, as a ds_error naming `who` ("tdt_fo"). */
ds_status ds_record_done(const ds_record *r, const char *who, ds_error *err);

/* A required key: DS_ENOTFOUND "the data set lacks the metadata 'x' (what
** has it)" when absent. */
ds_status ds_record_need(const ds_dataset *ds, const char *key, double *value, const char *what_has_it, ds_error *err);

#endif
