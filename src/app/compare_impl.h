/* app/compare_impl.h - private to compare.c and compare_report.c: what the
 * runs collect for the statistics, the figures and the report. */
#ifndef AEV_APP_COMPARE_IMPL_H
#define AEV_APP_COMPARE_IMPL_H

#include <limits.h>
#include <stddef.h>

#include "aev/compare.h"
#include "aev/vehicle.h"

/* The speed x acceleration grid: 1 m/s by 0.25 m/s^2 cells. */
#define CMP_DENS_NV 36
#define CMP_DENS_VMIN 0.0
#define CMP_DENS_VMAX 36.0
#define CMP_DENS_NA 32
#define CMP_DENS_AMIN (-4.0)
#define CMP_DENS_AMAX 4.0

typedef struct {
  double *x, *y;
  size_t n, cap;
} cmp_series;

typedef struct {
  double cell_s[CMP_DENS_NV * CMP_DENS_NA]; /* time in each cell */
  double total_s, outside_s;
} cmp_density;

/* Why a vehicle is not counted (CMP_COUNTED when it is). */
enum {
  CMP_COUNTED,
  CMP_OTHER_VEHICLE,
  CMP_RUNNING,
  CMP_TELEPORTED,
  CMP_REMOVED,
  CMP_STRANDED,
  CMP_SHORT
};

typedef struct {
  char *id;
  int reason;
  double distance_m, duration_s, out_wh, in_wh, soc_start, soc_end, window;
  double speed_first_mps, speed_last_mps; /* SUMO's, at the ends of the trip */
  double energy[AEV_CMP_ENERGY_FIGURES];  /* NAN where undefined */
  double pattern[AEV_CMP_PATTERN_FIGURES];
  aev_drive_metrics drive;
  cmp_series soc; /* SoC over time since departure (counted vehicles) */
  char *cycle_path;
} cmp_vehicle;

typedef struct {
  const aev_compare_options *o;
  aev_compare_result *r;
  aev_vehicle vehicle;
  char vehicle_real[PATH_MAX];
  char cycles_dir[PATH_MAX], sumo_dir[PATH_MAX];
  /* the first cycle */
  cmp_series track_target, track_actual, track_error, cycle_soc;
  cmp_density cycle_density, traffic_density;
  /* the range experiment on the first cycle */
  cmp_series soc_dist_regen, soc_dist_noregen;
  /* full throttle */
  cmp_series accel_run, top_run;
  cmp_vehicle *veh;
  size_t n_veh, cap_veh;
  int nomem;
} cmp_ctx;

int cmp_series_push(cmp_series *s, double x, double y);
void cmp_series_free(cmp_series *s);
const char *cmp_reason_text(int reason);

/* compare_report.c: compare.csv, vehicles-counted.csv, the figures,
 * report.md and report.html. */
aev_status cmp_write_outputs(cmp_ctx *c, aev_error *err);

/* Removes what an earlier run into the same outdir wrote (the reports, the
 * tables, the figures, the exported cycles: files aevsim names, and cycle
 * CSVs with its header), so that nothing of it passes for this run's. */
void cmp_clear_outputs(const char *outdir);

#endif
