/*
** lazy_lapacke.c — the LAPACKE functions dynstab uses, loaded on first use.
**
** Each function below has LAPACKE's own name and prototype (lapacke.h) and
** forwards to liblapacke, which the first call opens together with the
** OpenBLAS it is built on (see lazy_library.h). When the library cannot be
** loaded the functions return LAPACK_WORK_MEMORY_ERROR after the reason has
** been printed, so every caller's existing "LAPACK ... failed (info N)" path
** reports it. A LAPACKE routine not listed here fails at link time: add it
** to the list (symbol name and a forwarding definition).
*/
#include <lapacke.h>

#include "lazy_library.h"

#define LAPACKE_FUNCTIONS(X)                                                                                   \
  X(0, dgels, (int l, char trans, lapack_int m, lapack_int n, lapack_int nrhs, double *a, lapack_int lda,       \
               double *b, lapack_int ldb),                                                                      \
    (l, trans, m, n, nrhs, a, lda, b, ldb))                                                                     \
  X(1, dgelsd, (int l, lapack_int m, lapack_int n, lapack_int nrhs, double *a, lapack_int lda, double *b,       \
                lapack_int ldb, double *s, double rcond, lapack_int *rank),                                     \
    (l, m, n, nrhs, a, lda, b, ldb, s, rcond, rank))                                                            \
  X(2, dgeqrf, (int l, lapack_int m, lapack_int n, double *a, lapack_int lda, double *tau),                     \
    (l, m, n, a, lda, tau))                                                                                     \
  X(3, dormqr, (int l, char side, char trans, lapack_int m, lapack_int n, lapack_int k, const double *a,        \
                lapack_int lda, const double *tau, double *c, lapack_int ldc),                                  \
    (l, side, trans, m, n, k, a, lda, tau, c, ldc))                                                             \
  X(4, dtrtrs, (int l, char uplo, char trans, char diag, lapack_int n, lapack_int nrhs, const double *a,        \
                lapack_int lda, double *b, lapack_int ldb),                                                     \
    (l, uplo, trans, diag, n, nrhs, a, lda, b, ldb))                                                            \
  X(5, dtrtri, (int l, char uplo, char diag, lapack_int n, double *a, lapack_int lda), (l, uplo, diag, n, a, lda)) \
  X(6, dgesdd, (int l, char jobz, lapack_int m, lapack_int n, double *a, lapack_int lda, double *s, double *u,  \
                lapack_int ldu, double *vt, lapack_int ldvt),                                                   \
    (l, jobz, m, n, a, lda, s, u, ldu, vt, ldvt))                                                               \
  X(7, dgesvd, (int l, char jobu, char jobvt, lapack_int m, lapack_int n, double *a, lapack_int lda,            \
                double *s, double *u, lapack_int ldu, double *vt, lapack_int ldvt, double *superb),             \
    (l, jobu, jobvt, m, n, a, lda, s, u, ldu, vt, ldvt, superb))                                                \
  X(8, dpotrf, (int l, char uplo, lapack_int n, double *a, lapack_int lda), (l, uplo, n, a, lda))               \
  X(9, dpotri, (int l, char uplo, lapack_int n, double *a, lapack_int lda), (l, uplo, n, a, lda))               \
  X(10, dpotrs, (int l, char uplo, lapack_int n, lapack_int nrhs, const double *a, lapack_int lda, double *b,   \
                 lapack_int ldb),                                                                               \
    (l, uplo, n, nrhs, a, lda, b, ldb))                                                                         \
  X(11, dsyev, (int l, char jobz, char uplo, lapack_int n, double *a, lapack_int lda, double *w),               \
    (l, jobz, uplo, n, a, lda, w))                                                                              \
  X(12, dsyevd, (int l, char jobz, char uplo, lapack_int n, double *a, lapack_int lda, double *w),              \
    (l, jobz, uplo, n, a, lda, w))                                                                              \
  X(13, dgesv, (int l, lapack_int n, lapack_int nrhs, double *a, lapack_int lda, lapack_int *ipiv, double *b,   \
                lapack_int ldb),                                                                                \
    (l, n, nrhs, a, lda, ipiv, b, ldb))                                                                         \
  X(14, dgetrf, (int l, lapack_int m, lapack_int n, double *a, lapack_int lda, lapack_int *ipiv),               \
    (l, m, n, a, lda, ipiv))                                                                                    \
  X(15, dgetri, (int l, lapack_int n, double *a, lapack_int lda, const lapack_int *ipiv), (l, n, a, lda, ipiv)) \
  X(16, dgetrs, (int l, char trans, lapack_int n, lapack_int nrhs, const double *a, lapack_int lda,             \
                 const lapack_int *ipiv, double *b, lapack_int ldb),                                            \
    (l, trans, n, nrhs, a, lda, ipiv, b, ldb))                                                                  \
  X(17, dgeqrf_work, (int l, lapack_int m, lapack_int n, double *a, lapack_int lda, double *tau, double *work,   \
                      lapack_int lwork),                                                                        \
    (l, m, n, a, lda, tau, work, lwork))                                                                        \
  X(18, dormqr_work, (int l, char side, char trans, lapack_int m, lapack_int n, lapack_int k, const double *a,   \
                      lapack_int lda, const double *tau, double *c, lapack_int ldc, double *work,               \
                      lapack_int lwork),                                                                        \
    (l, side, trans, m, n, k, a, lda, tau, c, ldc, work, lwork))

#define NAME(i, f, params, args) "LAPACKE_" #f,
/* LAPACK's own version query (Fortran ilaver) comes last. */
static const char *const symbols[] = { LAPACKE_FUNCTIONS(NAME) "ilaver_", NULL };
static void *slots[sizeof symbols / sizeof *symbols - 1];
static const char *const files[] = { "liblapacke.so.3", "liblapacke.so", NULL };

ds_lazy_library ds_lapacke_library = {
  .what = "LAPACKE",
  .env = "DYNSTAB_LAPACKE_LIBRARY",
  .files = files,
  .package = "liblapacke",
  .symbols = symbols,
  .slots = slots,
};

/* POSIX guarantees that dlsym's void * converts to a function pointer. */
#define FORWARD(i, f, params, args)                                                    \
  lapack_int LAPACKE_##f params {                                                      \
    if (!ds_lazy_library_ready(&ds_lapacke_library)) return LAPACK_WORK_MEMORY_ERROR; \
    return ((__typeof__(LAPACKE_##f) *)slots[i]) args;                                 \
  }
LAPACKE_FUNCTIONS(FORWARD)

/* --version and report stamps ask for the LAPACK version; 0.0.0 when the
** library cannot be loaded (the reason has been printed). */
void LAPACK_ilaver(lapack_int *major, lapack_int *minor, lapack_int *patch) {
  *major = *minor = *patch = 0;
  if (ds_lazy_library_ready(&ds_lapacke_library))
    ((__typeof__(LAPACK_ilaver) *)slots[sizeof slots / sizeof *slots - 1])(major, minor, patch);
}
