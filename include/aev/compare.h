/* aev/compare.h - one vehicle definition on standard drive cycles and in a
 * SUMO scenario, side by side: how wrong is a cycle for this city?
 *
 * aev_compare_run runs the vehicle on each cycle (the paper's PI driver),
 * then the scenario with the powertrain attached to the equipped vehicles
 * (aev/couple.h), and reports energy per km, regen share, SoC drop per
 * 100 km and projected range for both, the driving-pattern statistics that
 * explain the difference (aev/metrics.h), and the ratio traffic / cycle with
 * an interval over the vehicle population. It writes into outdir:
 *   report.md, report.html     the report (the HTML embeds its plots)
 *   plots/NAME.png and .svg  the six figures
 *   compare.csv                every figure, one row each
 *   vehicles-counted.csv       the per-vehicle figures behind the traffic
 *                              statistics, with the reason of each exclusion
 *   representative-cycle.csv   the speed history of the counted vehicle
 *                              whose Wh/km is closest to the median
 *   cycles/                    every equipped vehicle's history as a cycle
 *   sumo/                      the coupled run's own outputs
 * Per-km figures of short trips are dominated by their start and stop, so
 * trips shorter than min_trip_m are not counted (and reported as such), as
 * are vehicles still driving at the end, teleported by SUMO, stranded at
 * the SoC floor, or equipped with another vehicle file. */
#ifndef AEV_COMPARE_H
#define AEV_COMPARE_H

#include <stdint.h>

#include "aev/couple.h"
#include "aev/metrics.h"
#include "aev/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AEV_COMPARE_MAX_CYCLES 8
/* A cycle's name or path, with its NUL: a path the system can open
 * (PATH_MAX). aev_compare_run refuses a longer one (AEV_ERR_ARGUMENT). */
#define AEV_COMPARE_NAME_SIZE 4096

typedef struct {
  const char *vehicle;       /* the vehicle file (required) */
  const char *const *cycles; /* built-in names or CSV files (m/s), each
                                shorter than AEV_COMPARE_NAME_SIZE */
  int n_cycles;              /* 1..AEV_COMPARE_MAX_CYCLES */
  double cycle_dt_s;         /* step of the cycle runs (default 0.1) */
  /* The scenario. vehicle is set to the vehicle above when no rule and no
   * vehicle is given; outdir, export_cycles_dir, keep_history and
   * on_vehicle are set by aev_compare_run. */
  aev_couple_options sumo;
  const char *outdir;
  double min_trip_m; /* default 1000 */
  int soc_sample;    /* SUMO vehicles in the SoC-over-time figure (7) */
  int bootstrap;     /* resamples of the interval of the mean (1000) */
  uint64_t seed;     /* of the bootstrap (1) */
  int plots;         /* 1: draw the figures (default) */
} aev_compare_options;

void aev_compare_options_init(aev_compare_options *o);

/* A figure over the counted vehicles: the aggregate (ratio of sums where
 * that is the meaningful mean, e.g. net energy over distance), the
 * quantiles of the per-vehicle values, and a bootstrap 95 % interval of the
 * aggregate. */
typedef struct {
  double mean;          /* the aggregate */
  double p10, p50, p90; /* of the per-vehicle values */
  double ci_lo, ci_hi;  /* bootstrap 95 % interval of the aggregate */
  double vehicle_mean;  /* unweighted mean of the per-vehicle values */
} aev_compare_dist;

/* The energy figures of one run or one population. */
enum {
  AEV_CMP_WH_PER_KM,      /* battery terminal net energy per km */
  AEV_CMP_REGEN_SHARE,    /* energy in / energy out at the terminals */
  AEV_CMP_SOC_DROP_100KM, /* SoC points (0..1) per 100 km */
  AEV_CMP_RANGE_KM,       /* SoC window / SoC drop per km */
  AEV_CMP_ENERGY_FIGURES
};

/* The driving-pattern statistics, in aev_drive_metrics order. */
enum {
  AEV_CMP_MEAN_SPEED,
  AEV_CMP_MAX_SPEED,
  AEV_CMP_IDLE_SHARE,
  AEV_CMP_STOPS_PER_KM,
  AEV_CMP_PKE,
  AEV_CMP_RPA,
  AEV_CMP_LIMITED_SHARE,
  AEV_CMP_PATTERN_FIGURES
};

typedef struct {
  char name[AEV_COMPARE_NAME_SIZE]; /* a built-in's, or the CSV's path */
  int builtin;                      /* a built-in cycle, not a CSV file */
  double distance_m, duration_s;    /* what the car drove */
  double energy[AEV_CMP_ENERGY_FIGURES];
  double pattern[AEV_CMP_PATTERN_FIGURES];
  double max_speed_error_pct; /* tracking: of the cycle's peak speed */
  /* The schedule as resampled at cycle_dt_s (aev/cycle.h): what the
   * warnings of aevsim cycle look at. Its peak, first and last speed (a
   * cycle not from rest to rest), distance, duration, and the duration of
   * the samples it came from (longer by a tail shorter than the step,
   * which is not driven). */
  double cycle_max_speed_mps;
  double cycle_first_speed_mps, cycle_last_speed_mps;
  double cycle_distance_m, cycle_duration_s, cycle_source_duration_s;
  /* The run reached the SoC floor: from there on the car had no traction
   * and did not drive the schedule, so the figures are not the cycle's
   * (a battery window too small for one cycle). */
  int reached_floor;
  /* ratio traffic / cycle of each energy figure: mean = ratio of the
   * aggregates, p10..p90 = per-vehicle values over the cycle's, ci = the
   * bootstrap interval of the aggregate's ratio */
  aev_compare_dist ratio[AEV_CMP_ENERGY_FIGURES];
} aev_compare_cycle;

typedef struct {
  aev_compare_cycle cycles[AEV_COMPARE_MAX_CYCLES];
  int n_cycles;
  /* the range of the first cycle driven from soc_initial to the floor,
   * with and without regen (the paper's range experiment) */
  double range_regen_km, range_noregen_km;
  aev_couple_summary sumo;
  long equipped, counted;
  long excluded_short, excluded_running, excluded_teleported, excluded_stranded,
      excluded_other_vehicle;
  long excluded_removed; /* SUMO removed them (collision, waited too long) */
  aev_compare_dist energy[AEV_CMP_ENERGY_FIGURES];
  aev_compare_dist pattern[AEV_CMP_PATTERN_FIGURES];
  /* Counted trips that do not start or end at rest (first or last sample
   * above AEV_COUPLE_MOVING_MPS): SUMO inserted them at speed (departSpeed
   * "max", a flow entering the net) or they left the net moving. The
   * kinetic energy (inertial mass, incl. the rotating share) they carry in
   * at their first sample and out at their last, as shares of the counted
   * trips' net battery energy: what a rest-to-rest trip would add to pay
   * for the launch, and what it would brake away at the end. NAN when no
   * trip is counted or their net energy is not positive. */
  long trips_start_moving, trips_end_moving;
  double start_kinetic_share, end_kinetic_share;
  double sumo_dt_s; /* the scenario's step */
  char representative_id[128];
  double representative_wh_per_km;
  int plots_written;
  char report_path[4096];
} aev_compare_result;

/* Runs everything and writes the outputs. On failure *r holds what was
 * done, and the files written so far are whole. */
/* The files (paths inside the outdir, NULL-terminated) that a run removes
 * from its outdir before it starts and then writes; besides them it
 * manages plots/ and the saved cycles in cycles/. */
const char *const *aev_compare_output_files(void);

aev_status aev_compare_run(const aev_compare_options *o, aev_compare_result *r,
                           aev_error *err);

/* Names and units for printing ("Wh/km", ...), by index. */
const char *aev_compare_energy_name(int i);
const char *aev_compare_energy_unit(int i);
const char *aev_compare_pattern_name(int i);
const char *aev_compare_pattern_unit(int i);

#ifdef __cplusplus
}
#endif
#endif
