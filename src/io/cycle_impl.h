/* io/cycle_impl.h - private to the library: the drive cycles embedded in it,
 * and the names and files of the cycles aev_cycle_save_csv writes (which the
 * SUMO coupling's --export-cycles and compare's cycles/ share). The tables
 * are generated from the CSV files in data/cycles/ by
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

/* Whether ch may stand in the name of an exported cycle (the first
 * character when first != 0): a letter, a digit, '-', '_', or a '.' that
 * is not the first. */
int aev__cycle_name_char(unsigned char ch, int first);

/* Removes from dir what an earlier export left there: every NAME.csv whose
 * NAME is made of aev__cycle_name_char characters and whose first line is
 * aev_cycle_save_csv's header. Any other file stays; a dir that does not
 * exist has nothing to remove. */
void aev__cycle_remove_saved(const char *dir);

#endif
