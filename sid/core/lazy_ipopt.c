/*
** lazy_ipopt.c — the Ipopt C interface, loaded on first use.
**
** Defines the seven functions of coin/IpStdCInterface.h that dynstab calls;
** each forwards to the real Ipopt, which the first call opens (see
** lazy_library.h). When Ipopt cannot be loaded, CreateIpoptProblem answers
** NULL (Ipopt's own "could not create" result) after the reason has been
** printed, and the output-error engine reports the failure.
*/
#include <IpStdCInterface.h>

#include "lazy_library.h"

static const char *const files[] = { "libipopt.so.1", "libipopt.so", NULL };
static const char *const symbols[] = { "CreateIpoptProblem", "FreeIpoptProblem", "AddIpoptStrOption",
                                       "AddIpoptNumOption", "AddIpoptIntOption", "SetIntermediateCallback",
                                       "IpoptSolve", NULL };
static void *slots[7];

ds_lazy_library ds_ipopt_library = {
  .what = "Ipopt",
  .env = "DYNSTAB_IPOPT_LIBRARY",
  .files = files,
  .package = "coinor-libipopt1v5",
  .symbols = symbols,
  .slots = slots,
};

/* POSIX guarantees that dlsym's void * converts to a function pointer. */
#define REAL(i, fn) ((__typeof__(fn) *)slots[i])
static int ready(void) { return ds_lazy_library_ready(&ds_ipopt_library); }

IpoptProblem CreateIpoptProblem(Index n, Number *x_L, Number *x_U, Index m, Number *g_L, Number *g_U,
                                Index nele_jac, Index nele_hess, Index index_style, Eval_F_CB eval_f,
                                Eval_G_CB eval_g, Eval_Grad_F_CB eval_grad_f, Eval_Jac_G_CB eval_jac_g,
                                Eval_H_CB eval_h) {
  if (!ready()) return NULL;
  return REAL(0, CreateIpoptProblem)(n, x_L, x_U, m, g_L, g_U, nele_jac, nele_hess, index_style, eval_f, eval_g, eval_grad_f,
                  eval_jac_g, eval_h);
}

/* The rest can only be reached with a problem CreateIpoptProblem made, so
** the library is loaded by then. */
void FreeIpoptProblem(IpoptProblem problem) {
  if (problem && ready()) REAL(1, FreeIpoptProblem)(problem);
}
Bool AddIpoptStrOption(IpoptProblem problem, char *keyword, char *val) {
  return ready() ? REAL(2, AddIpoptStrOption)(problem, keyword, val) : FALSE;
}
Bool AddIpoptNumOption(IpoptProblem problem, char *keyword, Number val) {
  return ready() ? REAL(3, AddIpoptNumOption)(problem, keyword, val) : FALSE;
}
Bool AddIpoptIntOption(IpoptProblem problem, char *keyword, Int val) {
  return ready() ? REAL(4, AddIpoptIntOption)(problem, keyword, val) : FALSE;
}
Bool SetIntermediateCallback(IpoptProblem problem, Intermediate_CB cb) {
  return ready() ? REAL(5, SetIntermediateCallback)(problem, cb) : FALSE;
}
enum ApplicationReturnStatus IpoptSolve(IpoptProblem problem, Number *x, Number *g, Number *obj_val, Number *mult_g,
                                        Number *mult_x_L, Number *mult_x_U, UserDataPtr user_data) {
  if (!ready()) return Internal_Error;
  return REAL(6, IpoptSolve)(problem, x, g, obj_val, mult_g, mult_x_L, mult_x_U, user_data);
}
