/*
** doe_internal.h — helpers shared by the design generators (doe_*.c), not
** part of the public API: checking factor lists, and turning a coded matrix
** in standard order into a finished design (replicates, natural values,
** blocks, randomised run order).
*/
#ifndef SID_DOE_INTERNAL_H
#define SID_DOE_INTERNAL_H

#include "doe.h"

/* Checks names (non-empty, unique, CSV-safe) and ranges (finite, low < high). */
ds_status doe_check_factors(const doe_factor *f, size_t k, const char *what, ds_error *err);

/* Builds the design from n0 coded rows in standard order (row-major n0 x k),
** their point types and blocks (1-based; NULL = all 1); applies replicates,
** shuffles run order within blocks when c->randomize. `natural` (n0 x k or
** NULL) gives exact natural values where the coding would round (explicit
** factorial levels). Takes no ownership. */
ds_status doe_finish(doe_type type, const doe_factor *f, size_t k, const double *coded,
                     const double *natural, const int *pt_type, const int *block, size_t n0,
                     const doe_common *c, doe_design **out, ds_error *err);


/* Full two-level factorial in coded units, standard (Yates) order: the first
** factor alternates fastest. rows must hold 2^k * k values. */
void doe_two_level_rows(size_t k, double *rows);

/* Blocks of a two-level design given as base columns: chooses b = log2(blocks)
** block words over the m base factors (each factor i has word colmask[i]),
** maximising the shortest effect confounded with blocks; fills block[] (1-based)
** for the 2^m base rows and writes "B1=ABC"-style strings. */
ds_status doe_two_level_blocks(size_t k, size_t m, const uint32_t *colmask, size_t blocks,
                               int *block, char (*gen)[DOE_GEN_MAX], ds_error *err);

/* Coded rows of a two-level fraction (generators or minimum aberration of
** the given resolution), for the CCD core: *rows is malloc'ed (n x k);
** gstr gets the p generator strings, colmask/m the base columns. */
ds_status doe_fraction_core(size_t k, const char *const *generators, size_t ngen, int resolution,
                            double **rows, size_t *n, char (*gstr)[DOE_GEN_MAX], size_t *p,
                            uint32_t *colmask, size_t *m, ds_error *err);

#endif
