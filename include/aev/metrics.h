/* aev/metrics.h - driving-pattern statistics of a speed history, and the
 * population statistics used to compare cycles with traffic.
 *
 * A history is fed step by step (dt, the speed at the start and at the end
 * of the step, whether a powertrain limit was binding), so the same code
 * serves a drive-cycle run, a SUMO vehicle and a test. Pure: no I/O, no
 * allocation. Speeds are >= 0 (SUMO's and the cycles' are). Definitions
 * (docs/model.md, section "Driving-pattern statistics"): distance      sum of
 * (v0 + v1) / 2 * dt (trapezoid) mean speed    distance / duration, standing
 * time included idle share    time of steps with v0 and v1 both below
 * AEV_STOP_SPEED_MPS, over the duration stops         moving-to-standing
 * transitions: v1 below the stop speed after a moving sample (a history that
 * starts standing does not count a stop for it) PKE           positive kinetic
 * energy per unit mass and distance: sum of max(0, v1^2 - v0^2) / distance, in
 * m/s^2 RPA           relative positive acceleration: sum of (v0 + v1) / 2 * a
 * * dt over steps with a = (v1 - v0) / dt > AEV_RPA_MIN_MPS2, over the
 * distance, in m/s^2 (the RDE definition's threshold) limited share time of
 * steps flagged limited, over the duration */
#ifndef AEV_METRICS_H
#define AEV_METRICS_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define AEV_STOP_SPEED_MPS 0.1
#define AEV_RPA_MIN_MPS2 0.1

typedef struct {
  double duration_s, distance_m, idle_s, limited_s;
  double max_speed_mps;
  double pke_sum_m2ps2; /* sum of the positive v^2 increments */
  double rpa_sum_m2ps2; /* sum of v * a * dt over accelerating steps */
  long stops;
  int moving; /* the last speed was at or above the stop speed */
} aev_drive_stats;

typedef struct {
  double duration_s, distance_m;
  double mean_speed_mps, max_speed_mps;
  double idle_share;   /* 0..1 */
  double stops_per_km; /* 0 when the distance is 0 */
  double pke_mps2, rpa_mps2;
  double limited_share; /* 0..1 */
} aev_drive_metrics;

/* Starts a history at speed v0_mps. */
void aev_drive_stats_init(aev_drive_stats *s, double v0_mps);

/* One step of dt_s from v0_mps to v1_mps. */
void aev_drive_stats_add(aev_drive_stats *s, double dt_s, double v0_mps,
                         double v1_mps, int limited);

/* The figures so far (per-km and per-time figures are 0 on an empty
 * history). */
void aev_drive_stats_metrics(const aev_drive_stats *s, aev_drive_metrics *m);

/* The p-quantile (0 <= p <= 1) of n >= 1 ascending values, linear between
 * order statistics (Hyndman & Fan type 7, what numpy and R use by
 * default). NAN when n == 0 or p is NaN. */
double aev_quantile_sorted(const double *sorted, size_t n, double p);

/* The ascending sort used with it (in place). */
void aev_sort_doubles(double *x, size_t n);

/* xorshift64*: a small, seeded generator for the bootstraps. *state must
 * not be 0 (a 0 state stays 0); returns the next 64-bit value. */
uint64_t aev_rng_next(uint64_t *state);

/* The spread of a median when whole groups are resampled (a cluster
 * bootstrap, as leave-one-group-out errors call for: the rows of one group
 * share its error). Group g's values are values[start[g] .. start[g + 1]),
 * g = 0 .. n_groups - 1 (start has n_groups + 1 entries, ascending). Each of
 * the draws takes n_groups groups with replacement (aev_rng_next(state)
 * modulo n_groups), pools their values and takes the median (type 7);
 * medians[0 .. draws) gets the draws' medians, ascending, ready for
 * aev_quantile_sorted. pool must hold n_groups times the largest group's
 * size. A draw whose groups hold no values gives NAN, sorted last; none
 * does when every group has a value. No allocation. */
void aev_group_bootstrap_medians(const double *values, const size_t *start,
                                 size_t n_groups, size_t draws, uint64_t *state,
                                 double *pool, double *medians);

#ifdef __cplusplus
}
#endif
#endif
