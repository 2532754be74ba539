/*
** interrupt.h — the one piece of process-wide state the C libraries read: a
** flag set asynchronously (by the host's SIGINT handler) and polled by long
** loops (campaigns, estimators, integrators) so Ctrl-C stops them cleanly.
** Polling is cheap: an atomic relaxed load.
*/
#ifndef DS_INTERRUPT_H
#define DS_INTERRUPT_H

void ds_interrupt_request(void);   /* async-signal-safe */
void ds_interrupt_clear(void);
int ds_interrupt_pending(void);

#endif
