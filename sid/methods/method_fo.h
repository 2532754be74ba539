/*
** method_fo.h — estimator specs (method.h) for the oscillatory reductions
** of fo_methods.h, for campaigns: the integration method, the specific
** point method and the free-oscillation decay envelope.
*/
#ifndef SID_METHOD_FO_H
#define SID_METHOD_FO_H

#include "fo_methods.h"
#include "method.h"

enum { SID_FO_INTEGRATION = 0, SID_FO_SPECIFIC_POINT = 1, SID_FO_DECAY = 2, SID_FTO_REGRESSION = 3 };

/* A new spec (free with sid_method_destroy); o may be NULL (defaults). */
sid_method *sid_method_fo_new(int which, const sid_fo_opts *o, ds_error *err);

#endif
