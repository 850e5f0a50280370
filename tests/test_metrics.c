/* test_metrics.c - the driving-pattern statistics (aev/metrics.h) on tiny
 * synthetic speed histories whose figures are worked out by hand in the
 * comment above each assertion, and the type-7 quantile and its sort.
 *
 * Tolerances: every speed, dt and sum below is a small dyadic rational
 * (integers, halves, sixteenths), so the accumulated sums are exact in
 * binary and only the final divisions round (correctly, to half an ulp,
 * ~1e-16 relative). The figures are all below 1000, so an absolute
 * tolerance of 1e-12 (EXACT) is rounding with 3-4 orders to spare, and still
 * catches any definitional slip (a wrong step counted moves a figure by at
 * least ~1e-3). Where an input is not dyadic (0.1, 0.05, p = 0.1, 0.9) the
 * error is a few ulps of numbers of order 1, so the same 1e-12 holds. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h> /* after the four above, which it needs */

#include <math.h>
#include <stdio.h>

#include "aev/metrics.h"

#define EXACT 1e-12 /* absolute: exact dyadic sums, one rounded division */

/* cmocka 1.1.5 has no assert_double_equal (its assert_float_equal casts to
 * float, which would hide errors below ~1e-7); this one has the same
 * arguments and an absolute tolerance, and fails on NaN. */
#ifndef assert_double_equal
#define assert_double_equal(got, want, tol)                                    \
  do {                                                                         \
    double g_ = (got), w_ = (want), t_ = (tol);                                \
    if (!(fabs(g_ - w_) <= t_)) {                                              \
      print_error("%s = %.17g, want %.17g (abs tol %g, diff %g)\n", #got, g_,  \
                  w_, t_, g_ - w_);                                            \
      fail();                                                                  \
    }                                                                          \
  } while (0)
#endif

#define N_OF(a) (sizeof(a) / sizeof((a)[0]))

/* ---- helpers ---- */

/* Feeds samples v[0..n-1] as n - 1 steps of dt; limited[i] (or 0 when
 * limited is NULL) flags step i, from v[i] to v[i + 1]. */
static void feed(aev_drive_stats *s, const double *v, size_t n, double dt,
                 const int *limited) {
  aev_drive_stats_init(s, v[0]);
  for (size_t i = 0; i + 1 < n; i++)
    aev_drive_stats_add(s, dt, v[i], v[i + 1], limited ? limited[i] : 0);
}

/* Every metric finite (no 0/0 or x/0 leaked out). */
static void assert_metrics_finite(const aev_drive_metrics *m) {
  assert_true(isfinite(m->duration_s));
  assert_true(isfinite(m->distance_m));
  assert_true(isfinite(m->mean_speed_mps));
  assert_true(isfinite(m->max_speed_mps));
  assert_true(isfinite(m->idle_share));
  assert_true(isfinite(m->stops_per_km));
  assert_true(isfinite(m->pke_mps2));
  assert_true(isfinite(m->rpa_mps2));
  assert_true(isfinite(m->limited_share));
}

/* ---- 1. trapezoid ---- */

/* dt = 1 s: 0 -> 10 m/s at 2 m/s^2 (5 steps), 10 s at 10 m/s (10 steps),
 * 10 -> 0 at 2 m/s^2 (5 steps), 5 s standing (5 steps): 26 samples, 25
 * steps. Steps 0..6 (the launch and the first 2 s of cruise) are flagged
 * limited. */
static void test_trapezoid(void **state) {
  (void)state;
  static const double v[] = {0,  2,  4,  6,  8,  10, /* launch */
                             10, 10, 10, 10, 10, 10,
                             10, 10, 10, 10,        /* cruise */
                             8,  6,  4,  2,  0,     /* braking */
                             0,  0,  0,  0,  0};    /* standing */
  static const int lim[25] = {1, 1, 1, 1, 1, 1, 1}; /* steps 0..6 */
  assert_int_equal(N_OF(v), 26);
  aev_drive_stats s;
  aev_drive_metrics m;
  feed(&s, v, N_OF(v), 1.0, lim);
  aev_drive_stats_metrics(&s, &m);
  assert_metrics_finite(&m);

  /* 25 steps * 1 s = 25 s */
  assert_double_equal(m.duration_s, 25.0, EXACT);
  /* launch: (1 + 3 + 5 + 7 + 9) * 1 = 25 m; cruise: 10 * 10 * 1 = 100 m;
   * braking: (9 + 7 + 5 + 3 + 1) * 1 = 25 m; standing 0: 150 m */
  assert_double_equal(m.distance_m, 150.0, EXACT);
  /* 150 m / 25 s = 6 m/s (standing time included) */
  assert_double_equal(m.mean_speed_mps, 6.0, EXACT);
  /* the cruise speed */
  assert_double_equal(m.max_speed_mps, 10.0, EXACT);
  /* idle steps: only the 5 standing ones (the braking step 2 -> 0 has v0 =
   * 2, and the launch step 0 -> 2 has v1 = 2): 5 s / 25 s = 0.2 */
  assert_double_equal(s.idle_s, 5.0, EXACT);
  assert_double_equal(m.idle_share, 0.2, EXACT);
  /* one moving-to-standing transition, at the step 2 -> 0; the 5 standing
   * steps after it do not count again, nor does the standing start */
  assert_int_equal(s.stops, 1);
  assert_false(s.moving);
  /* 1 stop / 0.150 km = 20/3 = 6.666... per km */
  assert_double_equal(m.stops_per_km, 20.0 / 3.0, EXACT);
  /* positive v^2 increments, launch only: 4 + 12 + 20 + 28 + 36 = 100 =
   * 10^2 - 0^2 (telescoping); braking and cruise add nothing */
  assert_double_equal(s.pke_sum_m2ps2, 100.0, EXACT);
  /* PKE = 100 / 150 = 2/3 m/s^2 */
  assert_double_equal(m.pke_mps2, 2.0 / 3.0, EXACT);
  /* RPA sum: launch steps, a = 2 > 0.1: vbar * a * dt = (1 + 3 + 5 + 7 + 9)
   * * 2 * 1 = 50 = sum (v1^2 - v0^2) / 2 = 100 / 2; cruise (a = 0) and
   * braking (a = -2) excluded */
  assert_double_equal(s.rpa_sum_m2ps2, 50.0, EXACT);
  /* RPA = 50 / 150 = 1/3 m/s^2 */
  assert_double_equal(m.rpa_mps2, 1.0 / 3.0, EXACT);
  /* limited: steps 0..6 = 7 s; 7 / 25 = 0.28 */
  assert_double_equal(s.limited_s, 7.0, EXACT);
  assert_double_equal(m.limited_share, 0.28, EXACT);
}

/* The same trapezoid with no step flagged: limited share 0, the rest as
 * above (the flag feeds nothing else). */
static void test_trapezoid_unlimited(void **state) {
  (void)state;
  static const double v[] = {0,  2,  4,  6, 8, 10, 10, 10, 10, 10, 10, 10, 10,
                             10, 10, 10, 8, 6, 4,  2,  0,  0,  0,  0,  0,  0};
  aev_drive_stats s;
  aev_drive_metrics m;
  feed(&s, v, N_OF(v), 1.0, NULL);
  aev_drive_stats_metrics(&s, &m);
  /* no flagged step: 0 s / 25 s */
  assert_double_equal(m.limited_share, 0.0, EXACT);
  /* unchanged from test_trapezoid: 150 m, 1 stop, 100 / 150, 50 / 150 */
  assert_double_equal(m.distance_m, 150.0, EXACT);
  assert_int_equal(s.stops, 1);
  assert_double_equal(m.pke_mps2, 2.0 / 3.0, EXACT);
  assert_double_equal(m.rpa_mps2, 1.0 / 3.0, EXACT);
}

/* ---- 2. stop-go ---- */

/* dt = 0.5 s, three times: 0 -> 5 m/s at 1 m/s^2 (5 s, 10 steps), 5 -> 0 at
 * 1 m/s^2 (5 s, 10 steps), 2 s standing (4 steps). 1 + 3 * 24 = 73 samples,
 * 72 steps. Speeds are k * 0.5, exact in binary. */
static void test_stop_go(void **state) {
  (void)state;
  double v[73];
  size_t n = 0;
  v[n++] = 0.0;
  for (int rep = 0; rep < 3; rep++) {
    for (int k = 1; k <= 10; k++)
      v[n++] = 0.5 * k; /* 0.5 .. 5 */
    for (int k = 1; k <= 10; k++)
      v[n++] = 5.0 - 0.5 * k; /* 4.5 .. 0 */
    for (int k = 1; k <= 4; k++)
      v[n++] = 0.0; /* standing */
  }
  assert_int_equal(n, 73);
  aev_drive_stats s;
  aev_drive_metrics m;
  feed(&s, v, n, 0.5, NULL);
  aev_drive_stats_metrics(&s, &m);
  assert_metrics_finite(&m);

  /* 3 * (5 + 5 + 2) = 36 s (72 steps * 0.5 s) */
  assert_double_equal(m.duration_s, 36.0, EXACT);
  /* per repetition: up, vbar = 0.25, 0.75, .., 4.75 (10 terms, mean 2.5),
   * sum 25, * 0.5 s = 12.5 m (= 5 * 5 / 2, the triangle); down the same
   * 12.5 m; standing 0: 25 m; three: 75 m */
  assert_double_equal(m.distance_m, 75.0, EXACT);
  /* 75 / 36 = 25/12 = 2.0833.. m/s */
  assert_double_equal(m.mean_speed_mps, 25.0 / 12.0, EXACT);
  assert_double_equal(m.max_speed_mps, 5.0, EXACT);
  /* idle: the 4 standing steps per repetition (0.5 -> 0 has v0 = 0.5 and
   * 0 -> 0.5 has v1 = 0.5, so neither is idle): 3 * 4 * 0.5 = 6 s; 6 / 36
   * = 1/6 */
  assert_double_equal(s.idle_s, 6.0, EXACT);
  assert_double_equal(m.idle_share, 1.0 / 6.0, EXACT);
  /* one stop per repetition at 0.5 -> 0; the standing start is not one */
  assert_int_equal(s.stops, 3);
  /* 3 / 0.075 km = 40 per km */
  assert_double_equal(m.stops_per_km, 40.0, EXACT);
  /* PKE sum: 5^2 - 0^2 = 25 per launch, 3 * 25 = 75; PKE = 75 / 75 = 1 */
  assert_double_equal(s.pke_sum_m2ps2, 75.0, EXACT);
  assert_double_equal(m.pke_mps2, 1.0, EXACT);
  /* RPA sum: launch steps, a = 0.5 / 0.5 = 1 > 0.1: vbar * 1 * 0.5 summed
   * = 25 * 0.5 = 12.5 (= 25 / 2) per launch, 3 * 12.5 = 37.5; RPA = 37.5 /
   * 75 = 0.5 */
  assert_double_equal(s.rpa_sum_m2ps2, 37.5, EXACT);
  assert_double_equal(m.rpa_mps2, 0.5, EXACT);
  assert_double_equal(m.limited_share, 0.0, EXACT);
}

/* ---- 3. edge cases ---- */

/* No step at all: every figure 0, none NaN. */
static void test_empty(void **state) {
  (void)state;
  aev_drive_stats s;
  aev_drive_metrics m;
  aev_drive_stats_init(&s, 0.0);
  aev_drive_stats_metrics(&s, &m);
  assert_metrics_finite(&m);
  assert_double_equal(m.duration_s, 0.0, 0.0);
  assert_double_equal(m.distance_m, 0.0, 0.0);
  assert_double_equal(m.mean_speed_mps, 0.0, 0.0);
  assert_double_equal(m.max_speed_mps, 0.0, 0.0);
  assert_double_equal(m.idle_share, 0.0, 0.0);
  assert_double_equal(m.stops_per_km, 0.0, 0.0);
  assert_double_equal(m.pke_mps2, 0.0, 0.0);
  assert_double_equal(m.rpa_mps2, 0.0, 0.0);
  assert_double_equal(m.limited_share, 0.0, 0.0);
  assert_int_equal(s.stops, 0);
  assert_false(s.moving);

  /* started at 5 m/s, no step: the ratios are still 0 (0 s, 0 m); the start
   * speed is the maximum seen so far */
  aev_drive_stats_init(&s, 5.0);
  aev_drive_stats_metrics(&s, &m);
  assert_metrics_finite(&m);
  assert_double_equal(m.duration_s, 0.0, 0.0);
  assert_double_equal(m.distance_m, 0.0, 0.0);
  assert_double_equal(m.mean_speed_mps, 0.0, 0.0);
  assert_double_equal(m.idle_share, 0.0, 0.0);
  assert_double_equal(m.stops_per_km, 0.0, 0.0);
  assert_double_equal(m.pke_mps2, 0.0, 0.0);
  assert_double_equal(m.rpa_mps2, 0.0, 0.0);
  assert_double_equal(m.limited_share, 0.0, 0.0);
  assert_double_equal(m.max_speed_mps, 5.0, 0.0);
  assert_int_equal(s.stops, 0);
  assert_true(s.moving);
}

/* Standing throughout: time but no distance, so the per-distance figures
 * must be 0, not 0/0. */
static void test_standing_only(void **state) {
  (void)state;
  static const double v[] = {0, 0, 0, 0};
  aev_drive_stats s;
  aev_drive_metrics m;
  feed(&s, v, N_OF(v), 2.0, NULL);
  aev_drive_stats_metrics(&s, &m);
  assert_metrics_finite(&m);
  /* 3 steps * 2 s = 6 s, all idle: 6 / 6 = 1 */
  assert_double_equal(m.duration_s, 6.0, EXACT);
  assert_double_equal(m.idle_share, 1.0, EXACT);
  /* no distance: 0 m, mean 0 / 6 = 0, per-km and per-m figures 0 */
  assert_double_equal(m.distance_m, 0.0, 0.0);
  assert_double_equal(m.mean_speed_mps, 0.0, 0.0);
  assert_double_equal(m.stops_per_km, 0.0, 0.0);
  assert_double_equal(m.pke_mps2, 0.0, 0.0);
  assert_double_equal(m.rpa_mps2, 0.0, 0.0);
  /* never moved: no stop */
  assert_int_equal(s.stops, 0);
}

/* Starts moving at 10 m/s and never falls below the stop speed. */
static void test_never_stops(void **state) {
  (void)state;
  static const double v[] = {10, 12, 12, 11};
  aev_drive_stats s;
  aev_drive_metrics m;
  feed(&s, v, N_OF(v), 1.0, NULL);
  aev_drive_stats_metrics(&s, &m);
  assert_metrics_finite(&m);
  assert_int_equal(s.stops, 0);
  assert_double_equal(m.stops_per_km, 0.0, 0.0);
  assert_true(s.moving);
  /* no step has both ends below 0.1 */
  assert_double_equal(m.idle_share, 0.0, 0.0);
  /* 3 s; 11 + 12 + 11.5 = 34.5 m; mean 34.5 / 3 = 11.5 m/s; max 12 */
  assert_double_equal(m.duration_s, 3.0, EXACT);
  assert_double_equal(m.distance_m, 34.5, EXACT);
  assert_double_equal(m.mean_speed_mps, 11.5, EXACT);
  assert_double_equal(m.max_speed_mps, 12.0, EXACT);
  /* PKE: only 10 -> 12 rises, 144 - 100 = 44; 44 / 34.5 */
  assert_double_equal(m.pke_mps2, 44.0 / 34.5, EXACT);
  /* RPA: only 10 -> 12 has a = 2 > 0.1: 11 * 2 * 1 = 22; 22 / 34.5 */
  assert_double_equal(m.rpa_mps2, 22.0 / 34.5, EXACT);
}

/* Starts standing, moves off, and only the later stop counts. */
static void test_starts_standing(void **state) {
  (void)state;
  static const double v[] = {0, 0, 0, 1, 2, 2};
  aev_drive_stats s;
  aev_drive_metrics m;
  feed(&s, v, N_OF(v), 1.0, NULL);
  aev_drive_stats_metrics(&s, &m);
  /* the standing start is not a stop */
  assert_int_equal(s.stops, 0);
  assert_true(s.moving);
  /* 5 s, idle the two 0 -> 0 steps: 2 / 5 = 0.4 */
  assert_double_equal(m.duration_s, 5.0, EXACT);
  assert_double_equal(m.idle_share, 0.4, EXACT);
  /* 0 + 0 + 0.5 + 1.5 + 2 = 4 m */
  assert_double_equal(m.distance_m, 4.0, EXACT);

  /* now it stops: 2 -> 0 in 1 s, one stop */
  aev_drive_stats_add(&s, 1.0, 2.0, 0.0, 0);
  aev_drive_stats_metrics(&s, &m);
  assert_int_equal(s.stops, 1);
  assert_false(s.moving);
  /* 4 + 1 = 5 m over 6 s; 1 stop / 0.005 km = 200 per km */
  assert_double_equal(m.distance_m, 5.0, EXACT);
  assert_double_equal(m.duration_s, 6.0, EXACT);
  assert_double_equal(m.stops_per_km, 200.0, EXACT);
}

/* The thresholds are strict: a speed of exactly AEV_STOP_SPEED_MPS is
 * moving (not idle, no stop), an acceleration of exactly AEV_RPA_MIN_MPS2
 * is not counted in RPA. dt = 1 s; (0.1 - 0) / 1 is the same double as the
 * macro 0.1, so the comparison is exact.) */
static void test_thresholds(void **state) {
  (void)state;
  static const double v[] = {0, 0.1, 0.1, 0.05, 0};
  aev_drive_stats s;
  aev_drive_metrics m;
  feed(&s, v, N_OF(v), 1.0, NULL);
  aev_drive_stats_metrics(&s, &m);
  assert_metrics_finite(&m);
  /* 0 -> 0.1: v1 = 0.1 is moving; 0.1 -> 0.1 moving; 0.1 -> 0.05: v1 below
   * after a moving sample, a stop; 0.05 -> 0: still standing, no second */
  assert_int_equal(s.stops, 1);
  /* idle: only 0.05 -> 0 (0 -> 0.1, 0.1 -> 0.1 and 0.1 -> 0.05 each have an
   * end at 0.1): 1 s / 4 s = 0.25 */
  assert_double_equal(s.idle_s, 1.0, EXACT);
  assert_double_equal(m.idle_share, 0.25, EXACT);
  /* distance: 0.05 + 0.1 + 0.075 + 0.025 = 0.25 m */
  assert_double_equal(m.distance_m, 0.25, EXACT);
  /* RPA: 0 -> 0.1 has a = 0.1, not > 0.1; the rest do not rise: 0 */
  assert_double_equal(s.rpa_sum_m2ps2, 0.0, 0.0);
  assert_double_equal(m.rpa_mps2, 0.0, 0.0);
  /* PKE: 0.1^2 - 0 = 0.01; 0.01 / 0.25 = 0.04 */
  assert_double_equal(s.pke_sum_m2ps2, 0.01, EXACT);
  assert_double_equal(m.pke_mps2, 0.04, EXACT);
  assert_double_equal(m.max_speed_mps, 0.1, EXACT);
}

/* Steps with dt <= 0 change nothing (not even the maximum or the stop
 * state); a later valid step counts normally. */
static void test_nonpositive_dt(void **state) {
  (void)state;
  aev_drive_stats s;
  aev_drive_metrics m;
  aev_drive_stats_init(&s, 3.0);
  aev_drive_stats_add(&s, 0.0, 3.0, 50.0, 1);  /* a would be +inf */
  aev_drive_stats_add(&s, -1.0, 3.0, 0.0, 1);  /* would be a stop */
  aev_drive_stats_add(&s, -0.0, 3.0, 50.0, 1); /* -0 is not > 0 */
  aev_drive_stats_metrics(&s, &m);
  assert_metrics_finite(&m);
  assert_double_equal(s.duration_s, 0.0, 0.0);
  assert_double_equal(s.distance_m, 0.0, 0.0);
  assert_double_equal(s.idle_s, 0.0, 0.0);
  assert_double_equal(s.limited_s, 0.0, 0.0);
  assert_double_equal(s.pke_sum_m2ps2, 0.0, 0.0);
  assert_double_equal(s.rpa_sum_m2ps2, 0.0, 0.0);
  /* still the start speed, 3, not 50 */
  assert_double_equal(s.max_speed_mps, 3.0, 0.0);
  assert_int_equal(s.stops, 0);
  assert_true(s.moving);
  assert_double_equal(m.limited_share, 0.0, 0.0);

  /* a real step 3 -> 0 in 1 s: 1.5 m, 1 s, one stop, not limited */
  aev_drive_stats_add(&s, 1.0, 3.0, 0.0, 0);
  aev_drive_stats_metrics(&s, &m);
  assert_double_equal(m.duration_s, 1.0, EXACT);
  assert_double_equal(m.distance_m, 1.5, EXACT);
  assert_int_equal(s.stops, 1);
  assert_double_equal(m.limited_share, 0.0, 0.0);
}

/* An acceleration below the RPA threshold counts in PKE but not in RPA; the
 * same history with a above the threshold counts in both. For one step, PKE
 * = (v1^2 - v0^2) / ((v0 + v1) / 2 * dt) = 2 (v1 - v0) / dt = 2 a, and RPA
 * = a. Speeds are sixteenths, exact in binary. */
static void test_rpa_threshold(void **state) {
  (void)state;
  aev_drive_stats s;
  aev_drive_metrics m;

  /* 8 -> 8.0625 in 1 s: a = 0.0625 < 0.1 */
  aev_drive_stats_init(&s, 8.0);
  aev_drive_stats_add(&s, 1.0, 8.0, 8.0625, 0);
  aev_drive_stats_metrics(&s, &m);
  /* distance (8 + 8.0625) / 2 = 8.03125 m */
  assert_double_equal(m.distance_m, 8.03125, EXACT);
  /* PKE sum 8.0625^2 - 64 = 65.00390625 - 64 = 1.00390625; PKE 1.00390625 /
   * 8.03125 = 0.125 = 2 * 0.0625 */
  assert_double_equal(s.pke_sum_m2ps2, 1.00390625, EXACT);
  assert_double_equal(m.pke_mps2, 0.125, EXACT);
  /* not in RPA */
  assert_double_equal(s.rpa_sum_m2ps2, 0.0, 0.0);
  assert_double_equal(m.rpa_mps2, 0.0, 0.0);

  /* 8 -> 8.25 in 1 s: a = 0.25 > 0.1 */
  aev_drive_stats_init(&s, 8.0);
  aev_drive_stats_add(&s, 1.0, 8.0, 8.25, 0);
  aev_drive_stats_metrics(&s, &m);
  /* distance 8.125 m; PKE sum 68.0625 - 64 = 4.0625; PKE 4.0625 / 8.125 =
   * 0.5 = 2 * 0.25 */
  assert_double_equal(m.pke_mps2, 0.5, EXACT);
  /* RPA sum 8.125 * 0.25 * 1 = 2.03125 (= 4.0625 / 2); RPA 2.03125 / 8.125
   * = 0.25 = a */
  assert_double_equal(s.rpa_sum_m2ps2, 2.03125, EXACT);
  assert_double_equal(m.rpa_mps2, 0.25, EXACT);
}

/* ---- 4. quantiles and sort ---- */

static void test_quantile_single(void **state) {
  (void)state;
  static const double x[] = {7.5};
  /* n = 1: h = p * 0 = 0, the only value, for any p */
  assert_double_equal(aev_quantile_sorted(x, 1, 0.0), 7.5, 0.0);
  assert_double_equal(aev_quantile_sorted(x, 1, 0.3), 7.5, 0.0);
  assert_double_equal(aev_quantile_sorted(x, 1, 0.5), 7.5, 0.0);
  assert_double_equal(aev_quantile_sorted(x, 1, 1.0), 7.5, 0.0);
}

static void test_quantile_type7(void **state) {
  (void)state;
  static const double x[] = {1, 2, 3, 4};
  /* h = p * (n - 1) = 3p; q = x[floor h] + (h - floor h) * (next - that) */
  /* p = 0: h = 0, x[0] = 1 */
  assert_double_equal(aev_quantile_sorted(x, 4, 0.0), 1.0, EXACT);
  /* p = 0.1: h = 0.3, 1 + 0.3 * (2 - 1) = 1.3 (numpy: 1.3) */
  assert_double_equal(aev_quantile_sorted(x, 4, 0.1), 1.3, EXACT);
  /* p = 0.5: h = 1.5, 2 + 0.5 * (3 - 2) = 2.5 */
  assert_double_equal(aev_quantile_sorted(x, 4, 0.5), 2.5, EXACT);
  /* p = 0.9: h = 2.7, 3 + 0.7 * (4 - 3) = 3.7 (numpy: 3.7) */
  assert_double_equal(aev_quantile_sorted(x, 4, 0.9), 3.7, EXACT);
  /* p = 1: h = 3, x[3] = 4 */
  assert_double_equal(aev_quantile_sorted(x, 4, 1.0), 4.0, EXACT);

  /* uneven gaps {10, 20, 40}: h = 2p */
  static const double y[] = {10, 20, 40};
  /* p = 0.25: h = 0.5, 10 + 0.5 * 10 = 15 */
  assert_double_equal(aev_quantile_sorted(y, 3, 0.25), 15.0, EXACT);
  /* p = 0.75: h = 1.5, 20 + 0.5 * 20 = 30 */
  assert_double_equal(aev_quantile_sorted(y, 3, 0.75), 30.0, EXACT);
}

static void test_quantile_clamp_and_empty(void **state) {
  (void)state;
  static const double x[] = {1, 2, 3, 4};
  /* p below 0 is the minimum, above 1 the maximum */
  assert_double_equal(aev_quantile_sorted(x, 4, -0.5), 1.0, 0.0);
  assert_double_equal(aev_quantile_sorted(x, 4, 1.5), 4.0, 0.0);
  assert_double_equal(aev_quantile_sorted(x, 4, -INFINITY), 1.0, 0.0);
  assert_double_equal(aev_quantile_sorted(x, 4, INFINITY), 4.0, 0.0);
  /* n = 0: NaN, whatever p (x is a valid pointer, never read) */
  assert_true(isnan(aev_quantile_sorted(x, 0, 0.5)));
  assert_true(isnan(aev_quantile_sorted(x, 0, 0.0)));
  assert_true(isnan(aev_quantile_sorted(x, 0, 1.0)));
}

static void test_sort(void **state) {
  (void)state;
  double x[] = {3, -1.5, 2, -1.5, 0, 3, -7, 2};
  static const double want[] = {-7, -1.5, -1.5, 0, 2, 2, 3, 3};
  aev_sort_doubles(x, N_OF(x));
  for (size_t i = 0; i < N_OF(x); i++)
    assert_double_equal(x[i], want[i], 0.0);
  /* median of the sorted 8: h = 0.5 * 7 = 3.5, 0 + 0.5 * (2 - 0) = 1 */
  assert_double_equal(aev_quantile_sorted(x, N_OF(x), 0.5), 1.0, EXACT);

  /* n = 1 and n = 0 leave the array alone */
  double one[] = {42.0, -1.0};
  aev_sort_doubles(one, 1);
  assert_double_equal(one[0], 42.0, 0.0);
  assert_double_equal(one[1], -1.0, 0.0);
  aev_sort_doubles(one, 0);
  assert_double_equal(one[0], 42.0, 0.0);
  assert_double_equal(one[1], -1.0, 0.0);
}

/* xorshift64* (Vigna 2016: shifts 12, 25, 27, multiplier
 * 2685821657736338717) from state 1, by hand in 64-bit arithmetic: 1 ^ 0
 * = 1, 1 ^ (1 << 25) = 33554433, then ^ (x >> 27) = 0 leaves 33554433;
 * times the multiplier modulo 2^64 = 5180492295206395165. The next two
 * states and outputs were worked out the same way. */
static void test_rng_sequence(void **state) {
  (void)state;
  uint64_t s = 1;
  assert_true(aev_rng_next(&s) == 5180492295206395165ull);
  assert_true(s == 33554433ull);
  assert_true(aev_rng_next(&s) == 12380297144915551517ull);
  assert_true(s == 1126174793148417ull);
  assert_true(aev_rng_next(&s) == 13389498078930870103ull);
  assert_true(s == 3659449627584515ull);
}

/* Two groups of one value each, {1} and {3}: a draw of two groups is
 * {1,1} (median 1), {1,3} or {3,1} (median 2) or {3,3} (median 3), with
 * probabilities 1/4, 1/2, 1/4. Over 40000 draws each share is within 0.02
 * of that (binomial sd 0.0025, so 8 sd); the medians come back sorted and
 * every one is 1, 2 or 3. */
static void test_group_bootstrap_two_groups(void **state) {
  (void)state;
  static const double v[] = {1.0, 3.0};
  static const size_t start[] = {0, 1, 2};
  enum { DRAWS = 40000 };
  static double med[DRAWS];
  double pool[2];
  uint64_t s = 1;
  aev_group_bootstrap_medians(v, start, 2, DRAWS, &s, pool, med);
  size_t count[3] = {0, 0, 0};
  for (size_t d = 0; d < DRAWS; d++) {
    assert_true(med[d] == 1.0 || med[d] == 2.0 || med[d] == 3.0);
    if (d) assert_true(med[d - 1] <= med[d]);
    count[(int)med[d] - 1]++;
  }
  assert_double_equal((double)count[0] / DRAWS, 0.25, 0.02);
  assert_double_equal((double)count[1] / DRAWS, 0.50, 0.02);
  assert_double_equal((double)count[2] / DRAWS, 0.25, 0.02);
  /* the quantiles a caller takes: 5 % is 1, 50 % is 2, 95 % is 3 */
  assert_double_equal(aev_quantile_sorted(med, DRAWS, 0.05), 1.0, 0.0);
  assert_double_equal(aev_quantile_sorted(med, DRAWS, 0.5), 2.0, 0.0);
  assert_double_equal(aev_quantile_sorted(med, DRAWS, 0.95), 3.0, 0.0);
}

/* Groups are drawn whole: one group {1, 5, 9} gives median 5 in every
 * draw, and groups that all hold the same value give that value, whatever
 * their sizes (2, 1, 3 rows: pooled up to 9 values, so the pool holds 3
 * groups x 3). */
static void test_group_bootstrap_degenerate(void **state) {
  (void)state;
  static const double one[] = {9.0, 1.0, 5.0};
  static const size_t one_start[] = {0, 3};
  double pool[9], med[50];
  uint64_t s = 7;
  aev_group_bootstrap_medians(one, one_start, 1, 50, &s, pool, med);
  for (int d = 0; d < 50; d++)
    assert_double_equal(med[d], 5.0, 0.0);
  static const double same[] = {2.5, 2.5, 2.5, 2.5, 2.5, 2.5};
  static const size_t same_start[] = {0, 2, 3, 6};
  aev_group_bootstrap_medians(same, same_start, 3, 50, &s, pool, med);
  for (int d = 0; d < 50; d++)
    assert_double_equal(med[d], 2.5, 0.0);
  /* groups with no values: NAN for every draw */
  static const size_t empty_start[] = {0, 0, 0};
  aev_group_bootstrap_medians(same, empty_start, 2, 50, &s, pool, med);
  for (int d = 0; d < 50; d++)
    assert_true(isnan(med[d]));
}

/* The same seed gives the same draws; another seed other draws. Four
 * groups {0}, {10}, {20}, {30}: 35 distinct multisets, so 200 draws from
 * two seeds cannot all agree unless the seed is ignored. */
static void test_group_bootstrap_seeded(void **state) {
  (void)state;
  static const double v[] = {0, 10, 20, 30};
  static const size_t start[] = {0, 1, 2, 3, 4};
  double pool[4], a[200], b[200], c[200];
  uint64_t s1 = 1, s2 = 1, s3 = 2;
  aev_group_bootstrap_medians(v, start, 4, 200, &s1, pool, a);
  aev_group_bootstrap_medians(v, start, 4, 200, &s2, pool, b);
  aev_group_bootstrap_medians(v, start, 4, 200, &s3, pool, c);
  int differ = 0;
  for (int d = 0; d < 200; d++) {
    assert_double_equal(a[d], b[d], 0.0);
    differ += a[d] != c[d];
    /* every median of 4 values drawn from 0, 10, 20, 30 is in 0..30 */
    assert_true(a[d] >= 0.0 && a[d] <= 30.0);
  }
  assert_true(differ > 0);
  assert_true(s1 == s2 && s1 != s3);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_trapezoid),
      cmocka_unit_test(test_trapezoid_unlimited),
      cmocka_unit_test(test_stop_go),
      cmocka_unit_test(test_empty),
      cmocka_unit_test(test_standing_only),
      cmocka_unit_test(test_never_stops),
      cmocka_unit_test(test_starts_standing),
      cmocka_unit_test(test_thresholds),
      cmocka_unit_test(test_nonpositive_dt),
      cmocka_unit_test(test_rpa_threshold),
      cmocka_unit_test(test_quantile_single),
      cmocka_unit_test(test_quantile_type7),
      cmocka_unit_test(test_quantile_clamp_and_empty),
      cmocka_unit_test(test_sort),
      cmocka_unit_test(test_rng_sequence),
      cmocka_unit_test(test_group_bootstrap_two_groups),
      cmocka_unit_test(test_group_bootstrap_degenerate),
      cmocka_unit_test(test_group_bootstrap_seeded),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
