/* aev/trace.h - per-step CSV trace writer for drive-cycle runs.
 *
 * Each row is written whole (one fprintf per row), so a trace cut short by an
 * error still ends on a complete line. */
#ifndef AEV_TRACE_H
#define AEV_TRACE_H

#include "aev/sim.h"
#include "aev/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct aev_trace aev_trace;

/* Opens path for writing ("-" = stdout) and writes the header row. */
aev_status aev_trace_open(const char *path, aev_trace **out, aev_error *err);
/* The run's time step: time_s is printed with enough decimals that rows
 * dt_s apart never print the same (3, the default, down to dt 1 ms; more
 * below it). */
void aev_trace_set_time_step(aev_trace *t, double dt_s);
/* Writes one row; returns AEV_ERR_IO (with the path in err) on failure. */
aev_status aev_trace_write(aev_trace *t, const aev_step_record *rec,
                           aev_error *err);
/* An aev_step_fn that writes to the aev_trace passed as user; it stops
 * the run (returns 1) on a write error. */
int aev_trace_step_fn(void *user, const aev_step_record *rec);
/* Flushes, closes and nulls *t. Returns AEV_ERR_IO if anything failed. */
aev_status aev_trace_close(aev_trace **t, aev_error *err);

#ifdef __cplusplus
}
#endif
#endif
