/* io/cycle_impl.h - private to the cycle module: the drive cycles embedded in
 * the library. The tables are generated from the CSV files in data/cycles/ by
 * scripts/gen-cycle-data.sh into cycle_data.c; cycle.c resamples them. */
#ifndef AEV_IO_CYCLE_IMPL_H
#define AEV_IO_CYCLE_IMPL_H

#include <stddef.h>

/* One schedule as published: 1 Hz samples, time from 0, speed in m/s, grade
 * as rise/run. */
typedef struct {
  const char *name; /* built-in name, e.g. "wltc3b" */
  const char *file; /* source file under data/cycles/ */
  const double *time_s;
  const double *speed_mps;
  const double *grade;
  size_t n;
} aev__cycle_table;

extern const aev__cycle_table aev__cycle_tables[];
extern const size_t aev__cycle_table_count;

#endif
