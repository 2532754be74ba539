/*
** interrupt.c — the Ctrl-C flag of interrupt.h. Lock-free atomics are
** async-signal-safe, so the signal handler may set the flag directly.
*/
#include "interrupt.h"

#include <stdatomic.h>

static atomic_int interrupt_flag;

void ds_interrupt_request(void) { atomic_store_explicit(&interrupt_flag, 1, memory_order_relaxed); }
void ds_interrupt_clear(void) { atomic_store_explicit(&interrupt_flag, 0, memory_order_relaxed); }
int ds_interrupt_pending(void) { return atomic_load_explicit(&interrupt_flag, memory_order_relaxed); }
