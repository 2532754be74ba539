/*
** doe.h — designs of experiments, plain C (no Lua): generation of full and
** fractional factorials (by generators or minimum aberration), Plackett–
** Burman, central composite, Box–Behnken, maximin Latin hypercube and
** D-optimal (Fedorov exchange) designs; the coded model matrices of the
** linear / interactions / quadratic response-surface models; alias structure
** of two-level fractions; D-efficiency.
**
** A design holds its factors (name, display unit, SI low/high at coded -1/+1),
** its rows in run order (natural SI values and coded values), the Minitab-
** style bookkeeping columns run_order / std_order / block / pt_type, the
** responses appended to it, and its provenance (type, generators, alpha,
** seed), which is what the design file's sidecar records (stdlib/doe_file.h).
** Generation is a pure function of its arguments (the run-order shuffle is a
** Philox stream keyed by the seed), so a campaign can rebuild a design on
** any rank. The Lua binding is stdlib/l_doe.c; the methods are in docs/doe.md.
*/
#ifndef SID_DOE_H
#define SID_DOE_H

#include <stddef.h>
#include <stdint.h>

#include "ds_status.h"

#define DOE_NAME_MAX 64
#define DOE_UNIT_MAX 16
#define DOE_GEN_MAX 64
#define DOE_MAX_LEVELS 64
#define DOE_MAX_FACTORS 64
/* Letters name two-level factors in generators and words: A..Z without I
** (I is the identity of the defining relation), as in Montgomery. */
#define DOE_LETTERS "ABCDEFGHJKLMNOPQRSTUVWXYZ"
#define DOE_MAX_LETTERS 25

typedef enum doe_type {
  DOE_FULL_FACTORIAL,
  DOE_FRACTIONAL_FACTORIAL,
  DOE_PLACKETT_BURMAN,
  DOE_CENTRAL_COMPOSITE,
  DOE_BOX_BEHNKEN,
  DOE_LATIN_HYPERCUBE,
  DOE_D_OPTIMAL,
  DOE_EXTERNAL          /* read from a file written by another tool */
} doe_type;

/* Point types (the pt_type column), Minitab's convention so that designs
** exchange with other tools: 1 corner, 0 centre, -1 axial; dynstab adds 2
** for a Box–Behnken edge midpoint and 3 for a space-filling / candidate point. */
enum { DOE_PT_CENTER = 0, DOE_PT_CORNER = 1, DOE_PT_AXIAL = -1, DOE_PT_EDGE = 2, DOE_PT_SPACE = 3 };

typedef struct doe_factor {
  char name[DOE_NAME_MAX];
  char unit[DOE_UNIT_MAX];  /* display unit ("deg"); "" shows SI */
  double low, high;         /* SI values at coded -1 and +1 (low < high) */
  size_t nlevels;           /* full factorial levels; 0 means two (low, high) */
  double levels[DOE_MAX_LEVELS]; /* explicit SI levels, ascending; used when nlevels > 2
                                 ** and levels_given */
  int levels_given;
} doe_factor;

typedef struct doe_design {
  doe_type type;
  size_t k, n;              /* factors, runs */
  doe_factor *factors;      /* k */
  double *x;                /* n*k natural SI values, row-major, rows in run order */
  double *coded;            /* n*k coded values */
  int *run_order, *std_order, *block, *pt_type;   /* n each, 1-based orders */
  size_t nresp;
  char (*resp_name)[DOE_NAME_MAX];
  double *resp;             /* column j at resp + j*n; NaN = not measured */
  /* provenance, recorded in the sidecar */
  size_t ngen;
  char (*generators)[DOE_GEN_MAX];   /* "D=ABC" (fractions, CCD cores, blocks "b1=ABC") */
  double alpha;             /* CCD axial distance in coded units (circumscribed); NaN otherwise */
  int inscribed;            /* CCD scaled so the axial points sit at +-1 */
  uint64_t seed;
  int randomized;
  size_t center;            /* centre points (per block when blocked) */
  size_t nblocks;
  size_t replicates;
  char model[16];           /* D-optimal: the model it is optimal for */
} doe_design;

/* Options common to every generator. */
typedef struct doe_common {
  uint64_t seed;            /* run-order shuffle (and random starts) */
  int randomize;            /* 1: shuffle run order within blocks */
  size_t center;            /* centre points (CCD, Box–Behnken, factorials); per block */
  size_t blocks;            /* 1: none */
  size_t replicates;        /* copies of the whole design; 1: none */
} doe_common;

void doe_common_defaults(doe_common *c);   /* seed 1, randomize, 0 centre, 1 block, 1 replicate */

const char *doe_type_name(doe_type t);     /* "full_factorial", ... */
int doe_type_from_name(const char *s, doe_type *t);
/* Letter of factor i in words ('A'..), or '?' past the alphabet. */
char doe_letter(size_t i);

void doe_free(doe_design *d);
/* An empty design with k factors and n runs, all arrays allocated and zeroed
** (alpha NaN); used by generators and by the file reader. */
doe_design *doe_alloc(size_t k, size_t n, const doe_factor *factors);
doe_design *doe_copy(const doe_design *d);

/* Natural <-> coded for factor f: coded = (x - mid) / half. */
double doe_to_coded(const doe_factor *f, double x);
double doe_to_natural(const doe_factor *f, double coded);

/* Appends (or replaces, when the name exists) a response column of n values. */
ds_status doe_add_response(doe_design *d, const char *name, const double *values, ds_error *err);
/* Index of a response column or -1. */
int doe_find_response(const doe_design *d, const char *name);
int doe_find_factor(const doe_design *d, const char *name);
/* Appends generator strings ("D=ABC", block words "b1=ABC") to the provenance. */
ds_status doe_set_generators(doe_design *d, const char *const *g, size_t n, ds_error *err);
/* A factor or response name: letters, digits, '_' or '.', not starting with
** a digit, shorter than DOE_NAME_MAX, not a bookkeeping column name. */
int doe_valid_name(const char *s);

/* ------------------------------------------------ running a design (campaigns) */
/* The points a campaign runs: every run of d (in run order) repeated
** `replicates` times, campaign run i*replicates + r being replicate r of
** design run i; *values (malloc'ed, runs x k row-major) holds the factor
** values in SI, their field names being d->factors[j].name. This is the
** `point_fields` / `point_values` table of dsl_campaign_spec. */
ds_status doe_run_points(const doe_design *d, size_t replicates, double **values, size_t *runs,
                         ds_error *err);
/* The design with every run repeated `replicates` times in the same layout
** as doe_run_points (run_order renumbered 1..n*replicates, std_order
** continuing r*N + s as for generated replicates, responses copied), so
** that per-campaign-run responses attach with doe_add_response and the
** analysis sees the replicates as pure error. */
doe_design *doe_expand_replicates(const doe_design *d, size_t replicates);

/* ------------------------------------------------------------ generators */
ds_status doe_full_factorial(const doe_factor *f, size_t k, const doe_common *c,
                             doe_design **out, ds_error *err);

/* Two-level fraction. Either `generators` ("D=ABC", "E=-ABD"; letters as
** DOE_LETTERS) or, when ngen == 0, the minimum-aberration fraction with
** `runs` runs (a power of two) or, when runs == 0, the smallest minimum-
** aberration fraction of at least `resolution`. Blocks (power of two) are
** confounded with the interactions of highest order that keep main effects
** and two-factor interactions free where possible. */
ds_status doe_fractional_factorial(const doe_factor *f, size_t k, const char *const *generators,
                                   size_t ngen, size_t runs, int resolution, const doe_common *c,
                                   doe_design **out, ds_error *err);

/* runs = 0 picks the smallest available size > k (8, 12, 16, 20, 24). */
ds_status doe_plackett_burman(const doe_factor *f, size_t k, size_t runs, const doe_common *c,
                              doe_design **out, ds_error *err);

typedef enum doe_alpha_kind { DOE_ALPHA_ROTATABLE, DOE_ALPHA_FACE, DOE_ALPHA_ORTHOGONAL, DOE_ALPHA_VALUE } doe_alpha_kind;
typedef struct doe_ccd_options {
  doe_alpha_kind alpha_kind;
  double alpha;             /* DOE_ALPHA_VALUE */
  int inscribed;            /* CCI: scale so the axial points are at coded +-1 */
  const char *const *generators;   /* fractional core; NULL = full 2^k */
  size_t ngen;
  int core_resolution;      /* > 0: minimum-aberration fractional core of this resolution */
  size_t axial_center;      /* centre points in the axial block when blocked (0: = center) */
} doe_ccd_options;
ds_status doe_central_composite(const doe_factor *f, size_t k, const doe_ccd_options *o,
                                const doe_common *c, doe_design **out, ds_error *err);

/* 3 to 7 factors, Box & Behnken (1960) tables. */
ds_status doe_box_behnken(const doe_factor *f, size_t k, const doe_common *c, doe_design **out,
                          ds_error *err);

/* Maximin Latin hypercube: `starts` random hypercubes, each improved by
** column-wise pair exchanges (Morris–Mitchell phi_p, p = 50) for `iterations`
** proposals; centred = 1 puts points at stratum centres. */
ds_status doe_latin_hypercube(const doe_factor *f, size_t k, size_t n, size_t starts,
                              size_t iterations, int centred, const doe_common *c,
                              doe_design **out, ds_error *err);

/* Smallest distance between two runs in coded units (the maximin criterion). */
double doe_min_distance(const doe_design *d);

typedef enum doe_model_kind { DOE_MODEL_LINEAR, DOE_MODEL_INTERACTIONS, DOE_MODEL_QUADRATIC } doe_model_kind;
const char *doe_model_name(doe_model_kind m);
int doe_model_from_name(const char *s, doe_model_kind *m);

/* Model terms: each is a product of at most two coded factors. */
typedef struct doe_term {
  int a, b;                 /* factor indices, -1 when absent (intercept: both -1;
                            ** main effect a; interaction a:b; square a == b) */
} doe_term;
typedef struct doe_model {
  size_t k, p;
  doe_term *terms;          /* p; terms[0] is the intercept */
} doe_model;
ds_status doe_model_build(size_t k, doe_model_kind kind, doe_model *m, ds_error *err);
void doe_model_free(doe_model *m);
/* Row of the model matrix for coded point x. */
void doe_model_row(const doe_model *m, const double *x, double *row);
/* n x p model matrix, row-major. */
void doe_model_matrix(const doe_model *m, const double *coded, size_t n, double *X);
/* "frequency", "frequency:mean_alpha", "frequency^2", "(intercept)". */
void doe_term_name(const doe_design *d, const doe_term *t, char *buf, size_t size);

/* D-optimal design of n runs for `model` by Fedorov exchange over candidate
** points (coded, ncand x k, or NULL for the full grid of `levels` levels per
** factor; levels 0 = 2 for linear/interactions, 3 for quadratic); `tries`
** random starts, the best determinant kept. */
ds_status doe_d_optimal(const doe_factor *f, size_t k, size_t n, doe_model_kind model,
                        const double *candidates, size_t ncand, size_t levels, size_t tries,
                        const doe_common *c, doe_design **out, ds_error *err);

/* log det(X'X) of the coded model matrix and the D-efficiency
** 100 det(X'X)^(1/p) / n (100 % for an orthogonal +-1 design). */
ds_status doe_d_efficiency(const doe_design *d, doe_model_kind model, double *logdet,
                           double *efficiency, ds_error *err);

/* ------------------------------------------------- two-level alias structure */
/* A word is a set of factors (bit i = factor i) with a sign. */
typedef struct doe_word { uint32_t mask; int sign; } doe_word;

/* Parses "D=ABC" / "D = -ABC" into the defining word (D*ABC) with its sign;
** k bounds the letters. */
ds_status doe_parse_generator(const char *g, size_t k, doe_word *w, ds_error *err);
/* All 2^p - 1 words of the defining relation generated by p words; words
** must hold 2^p - 1 entries. */
void doe_defining_relation(const doe_word *gens, size_t p, doe_word *words);
/* Word length pattern: wlp[L] = number of words of length L, L = 0..k. */
void doe_word_length_pattern(const doe_word *words, size_t nwords, size_t k, size_t *wlp);
/* Resolution: the shortest word length (0 for no words, i.e. a full factorial). */
int doe_resolution(const doe_word *words, size_t nwords);
/* Formats a word with letters: "ABCE", "-ABD". */
void doe_word_string(doe_word w, char *buf, size_t size);

/* Minimum-aberration choice of p = k - m generators for a 2^(k-p) fraction
** with m base factors (exhaustive search with pruning over the interaction
** columns of the base factorial; fails when no design of `min_resolution`
** exists). gens receives the p defining words (generated factor m+i). */
ds_status doe_min_aberration(size_t k, size_t m, int min_resolution, doe_word *gens, ds_error *err);

#endif
