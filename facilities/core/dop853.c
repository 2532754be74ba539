/*
** dop853.c — Dormand–Prince 8(5,3) with 7th-order dense output (dop853.h):
** the tableau of Hairer, Nørsett & Wanner (their DOP853), Hairer's error
** norm and step-size controller (with a small PI term), his starting-step
** heuristic, samples and events from the continuous extension.
**
** The coefficients are the published ones (17–30 digits; rounded to double
** here). tests/c/test_dop853.c checks them through the observed order of the
** solution and of the dense output on a problem with a known solution.
*/
#include "dop853.h"

#include <assert.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "interrupt.h"

/* ------------------------------------------------------------- tableau */

/* Nodes c, stages a (rows 0–11 the method, row 12 the 8th-order weights b,
** rows 13–15 the three extra stages of the dense output), the 3rd-order
** weights bhh (the 3rd-order estimator is b − bhh), the 5th-order error
** weights e5, and the four free rows d of the 7th-degree interpolant. */
static const double C[16] = {
  0.0, 0.526001519587677318785587544488e-01, 0.789002279381515978178381316732e-01, 0.118350341907227396726757197510,
  0.281649658092772603273242802490, 0.333333333333333333333333333333, 0.25, 0.307692307692307692307692307692,
  0.651282051282051282051282051282, 0.6, 0.857142857142857142857142857142, 1.0,
  1.0, 0.1, 0.2, 0.777777777777777777777777777778,
};
static const double A[16][16] = {
  [1] = { [0] = 5.26001519587677318785587544488e-2 },
  [2] = { [0] = 1.97250569845378994544595329183e-2, [1] = 5.91751709536136983633785987549e-2 },
  [3] = { [0] = 2.95875854768068491816892993775e-2, [2] = 8.87627564304205475450678981324e-2 },
  [4] = { [0] = 2.41365134159266685502369798665e-1, [2] = -8.84549479328286085344864962717e-1, [3] = 9.24834003261792003115737966543e-1 },
  [5] = { [0] = 3.7037037037037037037037037037e-2, [3] = 1.70828608729473871279604482173e-1, [4] = 1.25467687566822425016691814123e-1 },
  [6] = { [0] = 3.7109375e-2, [3] = 1.70252211019544039314978060272e-1, [4] = 6.02165389804559606850219397283e-2, [5] = -1.7578125e-2 },
  [7] = { [0] = 3.70920001185047927108779319836e-2, [3] = 1.70383925712239993810214054705e-1, [4] = 1.07262030446373284651809199168e-1, [5] = -1.53194377486244017527936158236e-2, [6] = 8.27378916381402288758473766002e-3 },
  [8] = { [0] = 6.24110958716075717114429577812e-1, [3] = -3.36089262944694129406857109825, [4] = -8.68219346841726006818189891453e-1, [5] = 2.75920996994467083049415600797e1, [6] = 2.01540675504778934086186788979e1, [7] = -4.34898841810699588477366255144e1 },
  [9] = { [0] = 4.77662536438264365890433908527e-1, [3] = -2.48811461997166764192642586468, [4] = -5.90290826836842996371446475743e-1, [5] = 2.12300514481811942347288949897e1, [6] = 1.52792336328824235832596922938e1, [7] = -3.32882109689848629194453265587e1, [8] = -2.03312017085086261358222928593e-2 },
  [10] = { [0] = -9.3714243008598732571704021658e-1, [3] = 5.18637242884406370830023853209, [4] = 1.09143734899672957818500254654, [5] = -8.14978701074692612513997267357, [6] = -1.85200656599969598641566180701e1, [7] = 2.27394870993505042818970056734e1, [8] = 2.49360555267965238987089396762, [9] = -3.0467644718982195003823669022 },
  [11] = { [0] = 2.27331014751653820792359768449, [3] = -1.05344954667372501984066689879e1, [4] = -2.00087205822486249909675718444, [5] = -1.79589318631187989172765950534e1, [6] = 2.79488845294199600508499808837e1, [7] = -2.85899827713502369474065508674, [8] = -8.87285693353062954433549289258, [9] = 1.23605671757943030647266201528e1, [10] = 6.43392746015763530355970484046e-1 },
  [12] = { [0] = 5.42937341165687622380535766363e-2, [5] = 4.45031289275240888144113950566, [6] = 1.89151789931450038304281599044, [7] = -5.8012039600105847814672114227, [8] = 3.1116436695781989440891606237e-1, [9] = -1.52160949662516078556178806805e-1, [10] = 2.01365400804030348374776537501e-1, [11] = 4.47106157277725905176885569043e-2 },
  [13] = { [0] = 5.61675022830479523392909219681e-2, [6] = 2.53500210216624811088794765333e-1, [7] = -2.46239037470802489917441475441e-1, [8] = -1.24191423263816360469010140626e-1, [9] = 1.5329179827876569731206322685e-1, [10] = 8.20105229563468988491666602057e-3, [11] = 7.56789766054569976138603589584e-3, [12] = -8.298e-3 },
  [14] = { [0] = 3.18346481635021405060768473261e-2, [5] = 2.83009096723667755288322961402e-2, [6] = 5.35419883074385676223797384372e-2, [7] = -5.49237485713909884646569340306e-2, [10] = -1.08347328697249322858509316994e-4, [11] = 3.82571090835658412954920192323e-4, [12] = -3.40465008687404560802977114492e-4, [13] = 1.41312443674632500278074618366e-1 },
  [15] = { [0] = -4.28896301583791923408573538692e-1, [5] = -4.69762141536116384314449447206, [6] = 7.68342119606259904184240953878, [7] = 4.06898981839711007970213554331, [8] = 3.56727187455281109270669543021e-1, [12] = -1.39902416515901462129418009734e-3, [13] = 2.9475147891527723389556272149, [14] = -9.15095847217987001081870187138 },
};
static const double BHH[12] = { [0] = 0.244094488188976377952755905512, [8] = 0.733846688281611857341361741547, [11] = 0.220588235294117647058823529412e-1 };
static const double E5[12] = { [0] = 0.1312004499419488073250102996e-1, [5] = -0.1225156446376204440720569753e1, [6] = -0.4957589496572501915214079952, [7] = 0.1664377182454986536961530415e1, [8] = -0.3503288487499736816886487290, [9] = 0.3341791187130174790297318841, [10] = 0.8192320648511571246570742613e-1, [11] = -0.2235530786388629525884427845e-1 };
static const double D[4][16] = {
  [0] = { [0] = -0.84289382761090128651353491142e1, [5] = 0.56671495351937776962531783590, [6] = -0.30689499459498916912797304727e1, [7] = 0.23846676565120698287728149680e1, [8] = 0.21170345824450282767155149946e1, [9] = -0.87139158377797299206789907490, [10] = 0.22404374302607882758541771650e1, [11] = 0.63157877876946881815570249290, [12] = -0.88990336451333310820698117400e-1, [13] = 0.18148505520854727256656404962e2, [14] = -0.91946323924783554000451984436e1, [15] = -0.44360363875948939664310572000e1 },
  [1] = { [0] = 0.10427508642579134603413151009e2, [5] = 0.24228349177525818288430175319e3, [6] = 0.16520045171727028198505394887e3, [7] = -0.37454675472269020279518312152e3, [8] = -0.22113666853125306036270938578e2, [9] = 0.77334326684722638389603898808e1, [10] = -0.30674084731089398182061213626e2, [11] = -0.93321305264302278729567221706e1, [12] = 0.15697238121770843886131091075e2, [13] = -0.31139403219565177677282850411e2, [14] = -0.93529243588444783865713862664e1, [15] = 0.35816841486394083752465898540e2 },
  [2] = { [0] = 0.19985053242002433820987653617e2, [5] = -0.38703730874935176555105901742e3, [6] = -0.18917813819516756882830838328e3, [7] = 0.52780815920542364900561016686e3, [8] = -0.11573902539959630126141871134e2, [9] = 0.68812326946963000169666922661e1, [10] = -0.10006050966910838403183860980e1, [11] = 0.77771377980534432092869265740, [12] = -0.27782057523535084065932004339e1, [13] = -0.60196695231264120758267380846e2, [14] = 0.84320405506677161018159903784e2, [15] = 0.11992291136182789328035130030e2 },
  [3] = { [0] = -0.25693933462703749003312586129e2, [5] = -0.15418974869023643374053993627e3, [6] = -0.23152937917604549567536039109e3, [7] = 0.35763911791061412378285349910e3, [8] = 0.93405324183624310003907691704e2, [9] = -0.37458323136451633156875139351e2, [10] = 0.10409964950896230045147246184e3, [11] = 0.29840293426660503123344363579e2, [12] = -0.43533456590011143754432175058e2, [13] = 0.96324553959188282948394950600e2, [14] = -0.39177261675615439165231486172e2, [15] = -0.14972683625798562581422125276e3 },
};

/* Step-size control (Hairer's DOP853 defaults; beta > 0 adds the
** proportional term of a PI controller, which damps step-size oscillation
** when the error estimate is noisy). */
#define SAFE 0.9
#define FAC_MIN 0.333   /* a step shrinks to no less than a third ... */
#define FAC_MAX 6.0     /* ... and grows at most six-fold */
#define BETA 0.04
#define EXPO (1.0 / 8.0 - BETA * 0.2)

/* The nonzero coefficients of one row of the tableau (a stage, the weights
** b and e5, a row of the interpolant), in order of j: made once per
** workspace, so that a step does not scan the zeros. */
typedef struct row_terms {
  int m;
  int j[16];
  double coef[16];
} row_terms;

static void row_terms_of(row_terms *r, const double *coef, int nj) {
  r->m = 0;
  for (int j = 0; j < nj; j++)
    if (coef[j] != 0) r->j[r->m] = j, r->coef[r->m] = coef[j], r->m++;
}

struct ds_dop853 {
  size_t n;
  int nroots;
  double *k[16];   /* stage derivatives; k[12] is f(t + h, y_new) (the next step's k[0]) */
  double *y, *ynew, *ytmp;
  double *ysample; /* a sample handed to a sample callback */
  double *cont;    /* 8 × n: the interpolant of the last step */
  double *g0, *g1, *gt;   /* root functions at the step's start, end, and a trial point */
  double *block;   /* one allocation holding all of the above */
  row_terms stage[16], dense[4], e5;   /* the tableau's nonzero terms: rows of A, D, and E5 */
};

void ds_dop853_free(ds_dop853 *w) {
  if (!w) return;
  free(w->block);
  free(w);
}

ds_status ds_dop853_new(size_t n, int nroots, ds_dop853 **out, ds_error *err) {
  *out = NULL;
  ds_dop853 *w = calloc(1, sizeof *w);
  if (!w) return ds_fail(err, DS_ENOMEM, "out of memory for the DOP853 workspace");
  w->n = n;
  w->nroots = nroots > 0 ? nroots : 0;
  size_t nr = w->nroots ? (size_t)w->nroots : 1;
  w->block = calloc((16 + 4 + 8) * n + 3 * nr, sizeof *w->block);
  if (!w->block) {
    free(w);
    return ds_fail(err, DS_ENOMEM, "out of memory for the DOP853 workspace");
  }
  double *p = w->block;
  for (int s = 0; s < 16; s++, p += n) w->k[s] = p;
  w->y = p, p += n;
  w->ynew = p, p += n;
  w->ytmp = p, p += n;
  w->ysample = p, p += n;
  w->cont = p, p += 8 * n;
  w->g0 = p, p += nr;
  w->g1 = p, p += nr;
  w->gt = p;
  for (int r = 1; r < 16; r++) row_terms_of(&w->stage[r], A[r], r);
  for (int r = 0; r < 4; r++) row_terms_of(&w->dense[r], D[r], 16);
  row_terms_of(&w->e5, E5, 12);
  *out = w;
  return DS_OK;
}

/* The stage sums and the dense output are the integrator's own hot loops.
** On x86-64 with GCC they are compiled twice, for AVX2 and for the
** baseline, and the loader picks one for the machine (function
** multi-versioning, as facilities/msbs/field_map.c); elsewhere the baseline
** alone. Each value is the same expression in the same order either way
** and neither clone may contract into FMA (AVX2 does not enable it), so
** the two give identical bits: a run does not depend on the vector unit. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define HOT __attribute__((target_clones("avx2", "default")))
#else
#define HOT
#endif

/* out[i] = base[i] + c[0] k[0][i] + ... + c[m-1] k[m-1][i] (m <= 4), summed
** left to right: every component in one expression, so that the terms stay
** in registers instead of a pass over the vector per term (and the loop
** vectorises); the sums and their order are those of adding one term at a
** time (bit for bit; measured: a fifth fewer instructions in a fit). Modes:
** FROM_BASE; FROM_ZERO, the sum starts from 0.0 (0.0 + x, as when
** accumulating into a zeroed vector); FROM_OUT, a sum continued in out. */
#define COMBINE_LOOP(INIT)                                                                              \
  switch (m) {                                                                                        \
  case 1: for (size_t i = 0; i < n; i++) out[i] = INIT + c0 * k0[i]; break;                           \
  case 2: for (size_t i = 0; i < n; i++) out[i] = INIT + c0 * k0[i] + c1 * k1[i]; break;              \
  case 3: for (size_t i = 0; i < n; i++) out[i] = INIT + c0 * k0[i] + c1 * k1[i] + c2 * k2[i]; break; \
  default:                                                                                            \
    for (size_t i = 0; i < n; i++) out[i] = INIT + c0 * k0[i] + c1 * k1[i] + c2 * k2[i] + c3 * k3[i];  \
    break;                                                                                            \
  }
enum { FROM_BASE, FROM_ZERO, FROM_OUT };
HOT static void combine(size_t n, double *restrict out, const double *restrict base, int mode, int m,
                    const double *c, const double *const *k) {
  const double *restrict k0 = k[0], *restrict k1 = k[1], *restrict k2 = k[2], *restrict k3 = k[3];
  const double c0 = c[0], c1 = c[1], c2 = c[2], c3 = c[3];
  assert(m >= 1 && m <= 4);
  if (mode == FROM_BASE) {
    COMBINE_LOOP(base[i])
  } else if (mode == FROM_ZERO) {
    COMBINE_LOOP(0.0)
  } else {
    COMBINE_LOOP(out[i])
  }
}
#undef COMBINE_LOOP

/* out = base + h Σ_t coef_t k[j_t] over a row's terms, in order (base NULL:
** from 0.0), four terms at a time (combine). */
static void weighted_sum(const ds_dop853 *w, double *out, const double *base, const row_terms *r, double h) {
  int mode = base ? FROM_BASE : FROM_ZERO;
  if (r->m == 0) {
    if (base) memcpy(out, base, w->n * sizeof *out);
    else memset(out, 0, w->n * sizeof *out);
    return;
  }
  for (int t0 = 0; t0 < r->m; t0 += 4) {
    double c[4] = { 0 };
    const double *k[4] = { w->y, w->y, w->y, w->y };   /* unused slots: any valid vector */
    int m = r->m - t0 < 4 ? r->m - t0 : 4;
    for (int t = 0; t < m; t++) c[t] = h * r->coef[t0 + t], k[t] = w->k[r->j[t0 + t]];
    combine(w->n, out, base, mode, m, c, k);
    mode = FROM_OUT;
  }
}

/* ytmp = y + h Σ_{j<s} a[s][j] k[j] */
static void stage_point(const ds_dop853 *w, int s, double h) { weighted_sum(w, w->ytmp, w->y, &w->stage[s], h); }

/* Value of the last step's interpolant at θ = (t − t_old)/h in [0, 1]. */
static void dense_eval(const ds_dop853 *w, double th, double *o) {
  const size_t n = w->n;
  const double *c = w->cont, t1 = 1 - th;
  for (size_t i = 0; i < n; i++)
    o[i] = c[i] + th * (c[n + i] + t1 * (c[2 * n + i] + th * (c[3 * n + i] + t1 * (c[4 * n + i] +
           th * (c[5 * n + i] + t1 * (c[6 * n + i] + th * c[7 * n + i]))))));
}

/* An interpolant c (8 × n, a step's cont) at m samples at once: sample j
** at θ = th[j] into out + j n, components i0..i1-1. Each value is
** dense_eval's expression with the same θ and 1 − θ (bit for bit); only
** the loop order differs: per state the eight coefficients are loaded once
** for all the step's samples, and the inner loop over samples vectorises
** (measured: ~160 instructions a sample for 13 states, against ~258 for
** one dense_eval call per sample). */
enum { DENSE_BLOCK = 64 };
HOT static void dense_block(size_t n, const double *c, const double *restrict th, size_t m, double *restrict out,
                        size_t i0, size_t i1) {
  double t1[DENSE_BLOCK];
  assert(m <= DENSE_BLOCK && i1 <= n);
  for (size_t j = 0; j < m; j++) t1[j] = 1 - th[j];
  for (size_t i = i0; i < i1; i++) {
    const double c0 = c[i], c1 = c[n + i], c2 = c[2 * n + i], c3 = c[3 * n + i], c4 = c[4 * n + i],
                 c5 = c[5 * n + i], c6 = c[6 * n + i], c7 = c[7 * n + i];
    for (size_t j = 0; j < m; j++) {
      const double a = th[j], b = t1[j];
      out[j * n + i] = c0 + a * (c1 + b * (c2 + a * (c3 + b * (c4 + a * (c5 + b * (c6 + a * c7))))));
    }
  }
}

/* Samples k0..k0+count-1 of the uniform grid t0 + k dt, inside the step
** [t, t + h] whose interpolant is c, into out (rows k, components
** i0..i1-1), DENSE_BLOCK at a time; θ = (t_k − t)/h as the sample loop
** computes it. */
static void dense_samples(size_t n, const double *c, double t, double h, double t0, double dt, size_t k0,
                          size_t count, double *out, size_t i0, size_t i1) {
  for (size_t j0 = 0; j0 < count; j0 += DENSE_BLOCK) {
    double th[DENSE_BLOCK];
    size_t m = count - j0 < DENSE_BLOCK ? count - j0 : DENSE_BLOCK;
    for (size_t j = 0; j < m; j++) th[j] = (t0 + (double)(k0 + j0 + j) * dt - t) / h;
    dense_block(n, c, th, m, out + (k0 + j0) * n, i0, i1);
  }
}

/* A deferred step (ds_dop853_deferred): t, h, the first sample, the number
** of samples, then the interpolant. */
enum { REC_T, REC_H, REC_K0, REC_COUNT, REC_CONT };
static size_t record_size(size_t n) { return REC_CONT + 8 * n; }

void ds_dop853_deferred_eval(const ds_dop853_deferred *rec, double *out, int component) {
  const size_t n = rec->n, size = record_size(n);
  const size_t i0 = component < 0 ? 0 : (size_t)component, i1 = component < 0 ? n : i0 + 1;
  for (size_t at = 0; at + size <= rec->used; at += size) {
    const double *r = rec->buf + at;
    dense_samples(n, r + REC_CONT, r[REC_T], r[REC_H], rec->t0, rec->dt, (size_t)r[REC_K0], (size_t)r[REC_COUNT],
                  out, i0, i1);
  }
}

/* The run's callbacks and the message of a failed rhs. */
typedef struct run {
  ds_ode_rhs_fn rhs;
  ds_ode_root_fn roots;
  void *ctx;
  long nfev;
  const ds_error *rhs_err;
} run;

static int feval(run *r, double t, const double *y, double *f) {
  r->nfev++;
  return r->rhs(t, y, f, r->ctx);
}

static ds_status rhs_failure(const run *r, double t, ds_error *err) {
  if (r->rhs_err && r->rhs_err->status != DS_OK)
    return ds_fail(err, r->rhs_err->status, "at t=%g s: %s", t, r->rhs_err->message);
  return ds_fail(err, DS_ESOLVER, "the equations of motion failed at t=%g s", t);
}

static double tol_scale(const ds_ode_options *o, size_t i, double a, double b) {
  return (o->atol_vec ? o->atol_vec[i] : o->atol) + o->rtol * fmax(fabs(a), fabs(b));
}

/* Hairer's starting step for an order-8 method: from the sizes of y, f and
** a difference estimate of f' (one extra evaluation). */
static int initial_step(ds_dop853 *w, run *r, const ds_ode_options *o, double t0, double hmax, double *h_out) {
  const size_t n = w->n;
  const double *y = w->y, *f0 = w->k[0];
  double dnf = 0, dny = 0;
  for (size_t i = 0; i < n; i++) {
    double sk = tol_scale(o, i, y[i], 0);
    dnf += (f0[i] / sk) * (f0[i] / sk);
    dny += (y[i] / sk) * (y[i] / sk);
  }
  double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : sqrt(dny / dnf) * 0.01;
  h = fmin(h, hmax);
  for (size_t i = 0; i < n; i++) w->ytmp[i] = y[i] + h * f0[i];
  double *f1 = w->k[1];
  int rc = feval(r, t0 + h, w->ytmp, f1);
  if (rc != 0) return rc;
  double der2 = 0;
  for (size_t i = 0; i < n; i++) {
    double sk = tol_scale(o, i, y[i], 0), d = (f1[i] - f0[i]) / sk;
    der2 += d * d;
  }
  der2 = sqrt(der2) / h;
  double der12 = fmax(fabs(der2), sqrt(dnf));
  double h1 = der12 <= 1e-15 ? fmax(1e-6, h * 1e-3) : pow(0.01 / der12, 1.0 / 8.0);
  *h_out = fmin(fmin(100 * h, h1), hmax);
  return 0;
}

/* Builds the interpolant of the accepted step [t, t + h] (three more
** evaluations); needs k[0..12]. */
static int build_dense(ds_dop853 *w, run *r, double t, double h) {
  const size_t n = w->n;
  for (int s = 13; s < 16; s++) {
    stage_point(w, s, h);
    int rc = feval(r, t + C[s] * h, w->ytmp, w->k[s]);
    if (rc != 0) return rc;
  }
  double *c = w->cont;
  const double *y = w->y, *yn = w->ynew, *f0 = w->k[0], *f1 = w->k[12];
  for (size_t i = 0; i < n; i++) {
    double dy = yn[i] - y[i], bspl = h * f0[i] - dy;
    c[i] = y[i];
    c[n + i] = dy;
    c[2 * n + i] = bspl;
    c[3 * n + i] = dy - h * f1[i] - bspl;
  }
  for (int row = 0; row < 4; row++) weighted_sum(w, c + (size_t)(4 + row) * n, NULL, &w->dense[row], h);
  return 0;
}

/* Does root function i change sign over the step? A function that starts
** at exactly zero (the run began on the boundary) is not an event until it
** has left zero, as in CVODES. */
static int crosses(double a, double b) { return (a < 0 && b >= 0) || (a > 0 && b <= 0); }

/* The earliest root in the step [t, t + h] on the interpolant: for each
** function that changes sign, the Illinois variant of regula falsi (the
** retained end's value halved when the same end is kept twice), to
** |Δt| <= 100 ε (|t| + |h|) as CVODES; the result is the end of the final
** bracket on the far side of the crossing, where g has changed sign. */
static ds_status locate_root(ds_dop853 *w, run *r, double t, double h, int *which, double *t_root, ds_error *err) {
  const double ttol = 100 * DBL_EPSILON * (fabs(t) + fabs(h));
  double best = t + h;
  int idx = -1;
  for (int i = 0; i < w->nroots; i++) {
    if (!crosses(w->g0[i], w->g1[i])) continue;
    double ta = t, tb = t + h, ga = w->g0[i], gb = w->g1[i];
    if (gb == 0) { /* exactly on the boundary at the step's end */
      if (tb < best || idx < 0) best = tb, idx = i;
      continue;
    }
    int side = 0;
    for (int it = 0; it < 200 && tb - ta > ttol; it++) {
      double tm = tb - gb * (tb - ta) / (gb - ga);
      /* keep the trial strictly inside the bracket */
      if (!(tm > ta + 0.5 * ttol)) tm = ta + 0.5 * ttol;
      if (!(tm < tb - 0.5 * ttol)) tm = tb - 0.5 * ttol;
      dense_eval(w, (tm - t) / h, w->ytmp);
      if (r->roots(tm, w->ytmp, w->gt, r->ctx) != 0)
        return ds_fail(err, DS_ESOLVER, "DOP853: the event (root) function failed at t=%g s", tm);
      double gm = w->gt[i];
      if (gm == 0) {
        ta = tb = tm;
        break;
      }
      if ((gm < 0) == (ga < 0)) {
        ta = tm, ga = gm;
        if (side == -1) gb *= 0.5;
        side = -1;
      } else {
        tb = tm, gb = gm;
        if (side == 1) ga *= 0.5;
        side = 1;
      }
    }
    if (idx < 0 || tb < best) best = tb, idx = i;
  }
  *which = idx;
  *t_root = best;
  return DS_OK;
}

/* Where the samples go: the times (uniform t0 + k dt, or a table), and an
** array (out) or a callback that takes each sample as it is made. */
typedef struct sink {
  double t0, dt;
  const double *times;   /* NULL: uniform */
  double *out;           /* NULL: the callback */
  ds_dop853_sample_fn fn;
  void *fn_ctx;
  ds_dop853_deferred *rec;   /* uniform into out only: the samples inside a step deferred */
} sink;

static double sample_time(const sink *sk, size_t k) {
  return sk->times ? sk->times[k] : sk->t0 + (double)k * sk->dt;
}

static ds_status core(ds_dop853 *w, const ds_ode_options *opt, ds_ode_rhs_fn rhs, ds_ode_root_fn roots,
                      void *ctx, const double *y0, size_t nsamples, const sink *dst, const ds_error *rhs_err,
                      ds_ode_result *res, ds_error *err) {
  const size_t n = w->n;
  run r = { rhs, roots, ctx, 0, rhs_err };
  const double t0 = sample_time(dst, 0);
  const double t_last = sample_time(dst, nsamples - 1);
  const double dt = dst->times ? (t_last - t0) / (double)(nsamples - 1) : dst->dt;   /* (mean) spacing */
  const double span = t_last - t0;
  const double hmax = opt->max_step > 0 ? fmin(opt->max_step, span) : span;
  const long max_steps = opt->max_steps > 0 ? opt->max_steps : 10000000;
  const int fixed = opt->fixed_step > 0;
  const int use_roots = roots && w->nroots > 0;
  const double fuzz = 1e-9 * dt;
  ds_dop853_deferred *rec = dst->rec;   /* NULL once full */
  ds_status st = DS_OK;
  res->last_order = 8;

  memcpy(w->y, y0, n * sizeof *w->y);
  double t = t0;
  int rc = feval(&r, t, w->y, w->k[0]);
  if (rc != 0) {
    st = rhs_failure(&r, t, err);
    goto done;
  }
  if (use_roots && roots(t, w->y, w->g0, ctx) != 0) {
    st = ds_fail(err, DS_ESOLVER, "DOP853: the event (root) function failed at t=%g s", t);
    goto done;
  }
  double h;
  if (fixed) {
    h = opt->fixed_step;
  } else if (opt->initial_step > 0) {
    h = fmin(opt->initial_step, hmax);
  } else if ((rc = initial_step(w, &r, opt, t, hmax, &h)) != 0) {
    st = rhs_failure(&r, t, err);
    goto done;
  }

  size_t k = 1;
  double facold = 1e-4;
  int last_rejected = 0;
  while (k < nsamples) {
    if (res->steps + res->error_test_failures >= max_steps) {
      st = ds_fail(err, DS_ESOLVER, "DOP853: more than %ld steps before t=%g s; the motion is diverging?",
                   max_steps, t);
      goto done;
    }
    /* the last step ends on t_last exactly (no sliver step after it) */
    int last = 0;
    if (t + 1.01 * h >= t_last) h = t_last - t, last = 1;
    if (!(fabs(h) > 16 * DBL_EPSILON * fmax(fabs(t), 1e-300))) {
      st = ds_fail(err, DS_ESOLVER,
                   "DOP853: step size underflow at t=%g s (the error test failed repeatedly); the model left the "
                   "working envelope, or a force jumps?", t);
      goto done;
    }
    /* stages 2..12 */
    int s;
    for (s = 1; s < 12; s++) {
      stage_point(w, s, h);
      if ((rc = feval(&r, t + C[s] * h, w->ytmp, w->k[s])) != 0) break;
    }
    double errn = 0;
    if (rc == 0) {
      /* the 8th-order solution and its two error estimates (Hairer's norm).
      ** The weighted sums of the stages b and d5 (in k[13], k[14]: the dense
      ** output's stages, not yet used in this step) by weighted_sum, each
      ** component summed in the order of j; stages 1–4 have zero weight. */
      double *restrict bsum = w->k[13], *restrict d5sum = w->k[14];
      weighted_sum(w, bsum, NULL, &w->stage[12], 1.0);
      weighted_sum(w, d5sum, NULL, &w->e5, 1.0);
      double e5 = 0, e3 = 0;
      for (size_t i = 0; i < n; i++) {
        double b = bsum[i], d5 = d5sum[i], d3;
        d3 = b - BHH[0] * w->k[0][i] - BHH[8] * w->k[8][i] - BHH[11] * w->k[11][i];
        w->ynew[i] = w->y[i] + h * b;
        if (!fixed) {
          double sk = tol_scale(opt, i, w->y[i], w->ynew[i]);
          e5 += (d5 / sk) * (d5 / sk);
          e3 += (d3 / sk) * (d3 / sk);
        }
      }
      if (!fixed) {
        double deno = e5 + 0.01 * e3;
        if (deno <= 0) deno = 1;
        errn = fabs(h) * e5 / sqrt((double)n * deno);
      }
      if ((errn <= 1 || fixed) && (rc = feval(&r, t + h, w->ynew, w->k[12])) != 0) errn = INFINITY;
    }
    if (rc < 0) {
      st = rhs_failure(&r, t, err);
      goto done;
    }
    if (rc > 0 && fixed) {
      st = ds_fail(err, DS_ESOLVER, "DOP853: the equations of motion could not be evaluated at t=%g s with the "
                   "fixed step %g s", t, h);
      goto done;
    }
    if (rc > 0) errn = INFINITY; /* a recoverable rhs failure: retry with a shorter step */
    if (!fixed && !(errn <= 1)) {
      /* rejected */
      res->error_test_failures++;
      double fac11 = isfinite(errn) ? pow(errn, EXPO) : 1 / FAC_MIN;
      h /= fmin(1 / FAC_MIN, fac11 / SAFE);
      last_rejected = 1;
      continue;
    }
    /* accepted: events, samples, then move on */
    res->steps++;
    double tnew = last ? t_last : t + h;
    int root = -1;
    double t_root = tnew;
    if (use_roots) {
      if (roots(tnew, w->ynew, w->g1, ctx) != 0) {
        st = ds_fail(err, DS_ESOLVER, "DOP853: the event (root) function failed at t=%g s", tnew);
        goto done;
      }
      for (int i = 0; i < w->nroots && root < 0; i++)
        if (crosses(w->g0[i], w->g1[i])) root = i;
    }
    /* the interpolant is needed for samples strictly inside the step (one
    ** on its end is y_new) and for an event */
    const double tend_fuzz = tnew - 16 * DBL_EPSILON * fabs(tnew); /* "on the end": within round-off of it */
    int want = root >= 0 || (k < nsamples && sample_time(dst, k) < tend_fuzz);
    if (want && (rc = build_dense(w, &r, t, h)) != 0) {
      /* the step was accepted; the interpolant's stages lie inside it */
      st = rc < 0 ? rhs_failure(&r, t, err)
                  : ds_fail(err, DS_ESOLVER, "DOP853: the equations of motion could not be evaluated inside the "
                            "step from t=%g s", t);
      goto done;
    }
    if (root >= 0 && (st = locate_root(w, &r, t, h, &root, &t_root, err)) != DS_OK) goto done;
    double tlimit = root >= 0 ? t_root : tnew;
    if (dst->out && !dst->fn) {
      /* into the array: the samples strictly inside the step at once
      ** (dense_samples), or their step kept for later (deferred); one on
      ** the step's end is taken below */
      assert(!dst->times);
      size_t k0 = k;
      while (k < nsamples) {
        double tk = sample_time(dst, k);
        if (tk > tlimit + fuzz || tk >= tend_fuzz) break;
        k++;
      }
      if (k > k0 && rec && rec->capacity - rec->used < record_size(n)) {
        /* no room for another step: the kept ones now, and no more deferring */
        ds_dop853_deferred_eval(rec, dst->out, -1);
        rec->used = 0;
        rec = NULL;
      }
      if (k > k0 && rec) {
        double *slot = rec->buf + rec->used;
        slot[REC_T] = t, slot[REC_H] = h, slot[REC_K0] = (double)k0, slot[REC_COUNT] = (double)(k - k0);
        memcpy(slot + REC_CONT, w->cont, 8 * n * sizeof *slot);
        rec->used += record_size(n);
      } else if (k > k0) {
        dense_samples(n, w->cont, t, h, dst->t0, dst->dt, k0, k - k0, dst->out, 0, n);
      }
    }
    for (; k < nsamples; k++) {
      double tk = sample_time(dst, k);
      if (tk > tlimit + fuzz) break;
      double *o = dst->out ? dst->out + k * n : w->ysample;
      if (tk >= tend_fuzz) memcpy(o, w->ynew, n * sizeof *o);
      else dense_eval(w, (tk - t) / h, o);
      if (dst->fn && (st = dst->fn(k, tk, o, dst->fn_ctx, err)) != DS_OK) {
        k++;
        goto done_count;
      }
    }
    if (root >= 0) {
      res->root = root;
      res->t_end = t_root;
      break;
    }
    /* the next step: FSAL (its first stage is this step's last) */
    double *swap = w->k[0];
    w->k[0] = w->k[12];
    w->k[12] = swap;
    swap = w->y;
    w->y = w->ynew;
    w->ynew = swap;
    if (use_roots) memcpy(w->g0, w->g1, (size_t)w->nroots * sizeof *w->g0);
    t = tnew;
    res->t_end = t;
    if (last) break;
    if (ds_interrupt_pending()) {
      st = ds_fail(err, DS_EINTERRUPTED, "interrupted at t=%g s", t);
      goto done;
    }
    if (!fixed) {
      double fac11 = pow(errn, EXPO);
      double fac = fac11 / pow(facold, BETA);
      fac = fmax(1 / FAC_MAX, fmin(1 / FAC_MIN, fac / SAFE));
      double hnew = h / fac;
      if (hnew > hmax) hnew = hmax;
      if (last_rejected && hnew > h) hnew = h;
      facold = fmax(errn, 1e-4);
      last_rejected = 0;
      h = hnew;
    } else {
      h = opt->fixed_step;
    }
  }
  res->nsamples = k;
done:
  res->rhs_evals = r.nfev;
  return st;
done_count:
  res->nsamples = k;
  res->rhs_evals = r.nfev;
  return st;
}

ds_status ds_dop853_integrate(ds_dop853 *w, const ds_ode_options *opt, ds_ode_rhs_fn rhs, ds_ode_root_fn roots,
                              void *ctx, double t0, const double *y0, double dt, size_t nsamples, double *out,
                              const ds_error *rhs_err, ds_ode_result *res, ds_error *err) {
  sink sk = { t0, dt, NULL, out, NULL, NULL, NULL };
  return core(w, opt, rhs, roots, ctx, y0, nsamples, &sk, rhs_err, res, err);
}

void ds_dop853_deferred_range(const ds_dop853_deferred *rec, const double *out, size_t nsamples, int component,
                              double *lo, double *hi) {
  const size_t n = rec->n, size = record_size(n), i = (size_t)component;
  assert(component >= 0 && i < n);
  double mn = INFINITY, mx = -INFINITY;
  int finite = 1;
#define TAKE(lo_, hi_)                       \
  do {                                       \
    finite &= isfinite(lo_) && isfinite(hi_); \
    if ((lo_) < mn) mn = (lo_);              \
    if ((hi_) > mx) mx = (hi_);              \
  } while (0)
  size_t k = 0;
  for (size_t at = 0; at + size <= rec->used; at += size) {
    const double *r = rec->buf + at, *c = r + REC_CONT;
    const size_t k0 = (size_t)r[REC_K0], count = (size_t)r[REC_COUNT];
    for (; k < k0 && k < nsamples; k++) TAKE(out[k * n + i], out[k * n + i]);
    /* θ and 1 − θ lie in [0, 1], so |interpolant − c0| <= Σ |c_j|; widened
    ** by 1e-12 of the magnitudes, far more than the rounding of the
    ** interpolant's evaluation (a few ulps of them) */
    double spread = 0;
    for (int j = 1; j < 8; j++) spread += fabs(c[(size_t)j * n + i]);
    spread += 1e-12 * (spread + fabs(c[i]));
    TAKE(c[i] - spread, c[i] + spread);
    k = k0 + count;
  }
  for (; k < nsamples; k++) TAKE(out[k * n + i], out[k * n + i]);
#undef TAKE
  *lo = finite ? mn : NAN, *hi = finite ? mx : NAN;
}

ds_status ds_dop853_integrate_deferred(ds_dop853 *w, const ds_ode_options *opt, ds_ode_rhs_fn rhs,
                                       ds_ode_root_fn roots, void *ctx, double t0, const double *y0, double dt,
                                       size_t nsamples, double *out, ds_dop853_deferred *rec,
                                       const ds_error *rhs_err, ds_ode_result *res, ds_error *err) {
  assert(rec && rec->n == w->n && rec->buf);
  rec->used = 0;
  rec->t0 = t0, rec->dt = dt;
  sink sk = { t0, dt, NULL, out, NULL, NULL, rec };
  return core(w, opt, rhs, roots, ctx, y0, nsamples, &sk, rhs_err, res, err);
}

ds_status ds_dop853_integrate_samples(ds_dop853 *w, const ds_ode_options *opt, ds_ode_rhs_fn rhs, void *ctx,
                                      const double *times, size_t nsamples, const double *y0,
                                      ds_dop853_sample_fn sample, void *sample_ctx, const ds_error *rhs_err,
                                      ds_ode_result *res, ds_error *err) {
  memset(res, 0, sizeof *res);
  res->root = -1;
  res->t_end = times[0];
  for (size_t k = 1; k < nsamples; k++)
    if (!(times[k] > times[k - 1]))
      return ds_fail(err, DS_EINVAL, "DOP853: the sample times must increase (sample %zu)", k + 1);
  ds_status st = sample(0, times[0], y0, sample_ctx, err);
  if (st != DS_OK || nsamples < 2) {
    res->nsamples = st == DS_OK ? nsamples : 0;
    return st;
  }
  sink sk = { times[0], 0, times, NULL, sample, sample_ctx, NULL };
  return core(w, opt, rhs, NULL, ctx, y0, nsamples, &sk, rhs_err, res, err);
}
