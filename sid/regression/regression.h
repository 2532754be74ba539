/*
** regression.h — equation-error identification: ordinary least squares of a
** named formula (formula.h) on the channels of one or several data sets, with
** the conventional parameter standard errors s²(XᵀX)⁻¹, the residual-colour
** corrected ones (Morelli & Klein), R², F, PRESS and Morelli's predicted
** squared error (PSE).
**
** Two layers: sid_ls_fit works on a regressor matrix (what stepwise
** regression and the facility reductions call), sid_regression evaluates a
** formula on data sets and fills a sid_estimate.
**
** Colour correction: with residuals v and regressor rows x(i),
**   Cov(θ) = (XᵀX)⁻¹ [ Σ_i Σ_j x(i) R_vv(i−j) x(j)ᵀ ] (XᵀX)⁻¹,
**   R_vv(k) = (1/N) Σ_i v(i) v(i+k)        (every lag, per run)
** The double sum is Σ_k R_vv(k) C(k), C(k) the lagged cross-products of the
** regressor columns; by Parseval that sum equals
**   (1/(L N)) Σ_f |V(f)|² X_a(f) conj(X_b(f))
** with the FFTs of length L ≥ N + M of the zero-padded residuals and
** columns (M the lag window below; L ≥ 2N−1 for every lag), so it costs
** p+3 real FFTs per run and never an N×N matrix. With a short window the
** time domain is cheaper — R_vv at lags 0..M, each column filtered by it,
** p(M+1)N multiply-adds — and is used when it costs less than the FFTs
** (the automatic window on white residuals: M ≈ 8–15, a tenth of the
** work); the two are the same sum and agree to ~1e-14 relative. Several
** runs are stacked; the correction sums per run (no lags across runs).
**
** Lag window: summed over every lag, the biased estimate satisfies
** Σ_k R_vv(k) = (Σ v)²/N, which is exactly 0 for a model with an intercept
** (|V(0)|² = 0), so the full sum underestimates the bound of the intercept
** (and of any regressor with a large mean) — about 20 % in σ in the Monte
** Carlo of tests/c/test_regression.c, coverage 86 % instead of 95 %. R_vv is
** therefore taken as zero beyond a lag M where the residual correlation has
** died out: by default M = ln(10⁻³)/ln ρ̂ with ρ̂ = R_vv(1)/R_vv(0) (the
** lag at which an AR(1) process of that lag-one correlation has decayed to
** 10⁻³), at least 8 and at most N−1. In the frequency domain that is two
** more FFTs per run (R_vv by inverse FFT, window, back).
*/
#ifndef SID_REGRESSION_H
#define SID_REGRESSION_H

#include <stddef.h>
#include "dataset.h"
#include "ds_status.h"
#include "estimate.h"
#include "method.h"

typedef enum sid_ls_solver {
  SID_SOLVER_QR = 0,   /* Householder QR (dgeqrf/dormqr/dtrtrs); rank deficiency is an error */
  SID_SOLVER_SVD = 1   /* SVD (dgesdd): minimum-norm solution when rank deficient (warned) */
} sid_ls_solver;

typedef struct sid_regression_options {
  int colored_bounds;   /* 1: compute std_error_colored (default) */
  sid_ls_solver solver; /* default SID_SOLVER_QR */
  double rcond;         /* relative rank tolerance (default 1e-10): a regressor whose
                        ** part independent of the others is below rcond × the
                        ** largest is collinear */
  size_t max_lag;       /* colour correction: R_vv(k) taken as zero beyond this lag.
                        ** 0 (default): chosen from the residuals (below);
                        ** SID_ALL_LAGS: every lag, as SIDPAC's r_colores */
} sid_regression_options;

#define SID_ALL_LAGS ((size_t)-1)

void sid_regression_defaults(sid_regression_options *o);

/* Fits `formula` ("Cm ~ 1 + alpha + qhat + alpha:qhat + I(alpha^2)") to the
** channels of one or several data sets (stacked; several runs estimated
** together) into e (sid_estimate_init'ed by the caller; truth filled from the
** data sets' truth.* metadata; e->correlation allocated). */
ds_status sid_regression(const ds_dataset *const *runs, size_t nruns, const char *formula,
                         const sid_regression_options *opt, sid_estimate *e, ds_error *err);

/* ------------------------------------------------------- matrix layer */

typedef struct sid_ls_result {
  size_t n, p;
  int rank;
  double *theta;        /* p */
  double *xtx_inv;      /* p×p, (XᵀX)⁻¹ (pseudo-inverse when rank deficient) */
  double *cov;          /* p×p, s² (XᵀX)⁻¹ */
  double *cov_colored;  /* p×p, or NULL when not asked */
  double *residual;     /* n, y − Xθ */
  double sse;           /* Σ v² */
  double s2;            /* sse / (n − p) */
  double sst;           /* Σ (y − ȳ)² */
  double r2, f, press, pse;
  size_t max_lag;       /* lag window of the colour correction actually used */
} sid_ls_result;

/* Least squares of y (n) on X (n×p, column-major, leading dimension n).
** run_start (nruns+1 entries, run_start[0] = 0, run_start[nruns] = n) splits
** the samples into runs for the colour correction; NULL means one run.
** has_intercept selects the F statistic's form (regression sum of squares
** about the mean or about zero). labels (may be NULL) name the columns in
** messages. Allocates res's arrays; free with sid_ls_result_free. */
ds_status sid_ls_fit(const double *X, const double *y, size_t n, size_t p, const size_t *run_start,
                     size_t nruns, int has_intercept, const char *const *labels,
                     const sid_regression_options *opt, sid_ls_result *res, ds_error *err);
void sid_ls_result_free(sid_ls_result *res);

/* The colour-corrected covariance alone: X (n×p), residuals v, runs as in
** sid_ls_fit, xtx_inv (p×p), max_lag as in the options; writes p×p into
** cov and the lag window used into *lag_used (may be NULL). */
ds_status sid_colored_covariance(const double *X, const double *v, size_t n, size_t p,
                                 const size_t *run_start, size_t nruns, const double *xtx_inv,
                                 size_t max_lag, double *cov, size_t *lag_used, ds_error *err);

/* Builds the regressor matrix of a formula on stacked runs: *X (n×p
** column-major), *y (n), run_start (nruns+1) — all malloc'ed. */
typedef struct sid_formula sid_formula;
ds_status sid_regression_matrix(const sid_formula *f, const ds_dataset *const *runs, size_t nruns,
                                double **X, double **y, size_t **run_start, size_t *n,
                                ds_error *err);

/* ----------------------------------------------------- method spec */

/* The spec of sid.method.regression(formula): the formula is parsed here
** (NULL with err on a bad formula) so that a campaign fails before its runs. */
sid_method *sid_method_regression_new(const char *formula, const sid_regression_options *opt,
                                      ds_error *err);

#endif
