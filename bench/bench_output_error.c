/*
** bench_output_error.c — one free-to-oscillate output-error fit, start to
** finish (model built from the data set, start values from the data, Ipopt
** with forward sensitivities, Cramér–Rao and colour-corrected bounds): 6 s at
** 500 Hz, 4 free parameters (Cma, Cmq, alpha0, alpha_dot0), 0.05° encoder
** noise. Target < 50 ms CPU. The same fit with central finite-difference
** gradients (of the simulated outputs, i.e. of the cost's residuals; step
** rtol^⅓ of the parameter's size; same Ipopt setup and stopping test) is
** timed for comparison, and the two estimates compared in units of their
** Cramér–Rao bound. Prints the median CPU time (CLOCK_PROCESS_CPUTIME_ID:
** the machine is shared) of several repeats and the work counts (Ipopt
** iterations, simulations). The sensitivity fit runs with both integrators
** (DOP853, the default, and CVODES).
**
** The data come from the TDT free-to-oscillate facility when it is built in
** (facility "tdt_fto"), else from the pitch model itself (tests/c/oe_fixture.h).
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../tests/c/oe_fixture.h"

static double now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

typedef struct result {
  double ms, Cma, Cmq, crb, crb_Cma;
  int iterations, simulations, converged;
} result;

static result one_fit(const ds_dataset *ds, sid_oe_gradient g, sid_oe_integrator integ) {
  result res = { 0 };
  double t0 = now_s();
  ds_error err;
  sid_oe_options o;
  sid_oe_options_init(&o);
  o.gradient = g;
  o.integrator = integ;
  sid_oe_options_setting(&o, "Cmq")->start = 0;
  sid_oe_model *m = sid_oe_model_for_dataset(NULL, ds, &err);
  if (!m) {
    fprintf(stderr, "bench: %s\n", err.message);
    exit(1);
  }
  sid_estimate e;
  sid_estimate_init(&e, "output_error");
  sid_oe_report rep;
  sid_oe_report_init(&rep);
  const ds_dataset *dd[1] = { ds };
  if (sid_output_error(&m, dd, 1, &o, &e, &rep, &err) != DS_OK) {
    fprintf(stderr, "bench: %s\n", err.message);
    exit(1);
  }
  res.ms = 1e3 * (now_s() - t0);
  res.Cma = sid_estimate_find(&e, "Cma")->value;
  res.Cmq = sid_estimate_find(&e, "Cmq")->value;
  res.crb = sid_estimate_find(&e, "Cmq")->crb;
  res.crb_Cma = sid_estimate_find(&e, "Cma")->crb;
  res.iterations = rep.iterations;
  res.simulations = rep.simulations;
  res.converged = e.converged;
  sid_estimate_clear(&e);
  sid_oe_report_free(&rep);
  sid_oe_model_free(m);
  return res;
}

static result bench(const char *label, const ds_dataset *ds, sid_oe_gradient g, sid_oe_integrator integ,
                    int repeats) {
  double ms[64];
  result r = { 0 };
  for (int i = 0; i < repeats; i++) {
    r = one_fit(ds, g, integ);
    ms[i] = r.ms;
  }
  qsort(ms, (size_t)repeats, sizeof *ms, cmp);
  printf("%-34s median %8.2f ms CPU (min %7.2f)  iterations %3d  simulations %4d  Cma %.6f  Cmq %.6f ± %.2g%s\n",
         label, ms[repeats / 2], ms[0], r.iterations, r.simulations, r.Cma, r.Cmq, r.crb,
         r.converged ? "" : "  NOT CONVERGED");
  return r;
}

int main(void) {
  sid_oe_pitch_conditions c;
  fix_conditions(&c);
  fix_noise nz = { 0.05 * FIX_DEG, 0, 2026, 0 };
  ds_dataset *ds = fix_decay(&c, fix_Cma, fix_Cmq, 12 * FIX_DEG, 0, 6, 500, &nz);
  printf("output error, FTO-like free decay: 6 s at 500 Hz (%zu samples), 4 free parameters\n",
         ds->nsamples);
  result s = bench("DOP853 sensitivities (target 50 ms)", ds, SID_OE_SENSITIVITIES, SID_OE_DOP853, 9);
  bench("CVODES sensitivities", ds, SID_OE_SENSITIVITIES, SID_OE_CVODES, 5);
  result f = bench("central finite differences (DOP853)", ds, SID_OE_FINITE_DIFFERENCE, SID_OE_DOP853, 5);
  printf("agreement (finite differences − sensitivities): Cma %+.3g CRB, Cmq %+.3g CRB\n",
         (f.Cma - s.Cma) / s.crb_Cma, (f.Cmq - s.Cmq) / s.crb);
  ds_dataset_free(ds);
  return 0;
}
