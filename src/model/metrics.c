/* metrics.c - driving-pattern statistics and quantiles (see aev/metrics.h
 * for the definitions). */
#include <math.h>
#include <stdlib.h>

#include "aev/metrics.h"

void aev_drive_stats_init(aev_drive_stats *s, double v0_mps) {
  *s = (aev_drive_stats){0};
  s->max_speed_mps = v0_mps > 0.0 ? v0_mps : 0.0;
  s->moving = v0_mps >= AEV_STOP_SPEED_MPS;
}

void aev_drive_stats_add(aev_drive_stats *s, double dt_s, double v0_mps,
                         double v1_mps, int limited) {
  if (!(dt_s > 0.0)) return;
  double vbar = 0.5 * (v0_mps + v1_mps);
  double a = (v1_mps - v0_mps) / dt_s;
  s->duration_s += dt_s;
  s->distance_m += vbar * dt_s;
  if (v0_mps < AEV_STOP_SPEED_MPS && v1_mps < AEV_STOP_SPEED_MPS)
    s->idle_s += dt_s;
  if (limited) s->limited_s += dt_s;
  if (v1_mps > s->max_speed_mps) s->max_speed_mps = v1_mps;
  double dke = v1_mps * v1_mps - v0_mps * v0_mps;
  if (dke > 0.0) s->pke_sum_m2ps2 += dke;
  if (a > AEV_RPA_MIN_MPS2) s->rpa_sum_m2ps2 += vbar * a * dt_s;
  if (v1_mps < AEV_STOP_SPEED_MPS) {
    if (s->moving) s->stops++;
    s->moving = 0;
  } else {
    s->moving = 1;
  }
}

void aev_drive_stats_metrics(const aev_drive_stats *s, aev_drive_metrics *m) {
  double x = s->distance_m, t = s->duration_s;
  *m = (aev_drive_metrics){0};
  m->duration_s = t;
  m->distance_m = x;
  m->max_speed_mps = s->max_speed_mps;
  if (t > 0.0) {
    m->mean_speed_mps = x / t;
    m->idle_share = s->idle_s / t;
    m->limited_share = s->limited_s / t;
  }
  if (x > 0.0) {
    m->stops_per_km = (double)s->stops / (x / 1000.0);
    m->pke_mps2 = s->pke_sum_m2ps2 / x;
    m->rpa_mps2 = s->rpa_sum_m2ps2 / x;
  }
}

double aev_quantile_sorted(const double *sorted, size_t n, double p) {
  if (n == 0 || isnan(p)) return NAN;
  if (p <= 0.0) return sorted[0];
  if (p >= 1.0) return sorted[n - 1];
  double h = p * (double)(n - 1);
  size_t i = (size_t)h;
  if (i + 1 >= n) return sorted[n - 1];
  return sorted[i] + (h - (double)i) * (sorted[i + 1] - sorted[i]);
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

void aev_sort_doubles(double *x, size_t n) {
  if (n > 1) qsort(x, n, sizeof *x, cmp_double);
}

uint64_t aev_rng_next(uint64_t *state) {
  uint64_t x = *state;
  x ^= x >> 12;
  x ^= x << 25;
  x ^= x >> 27;
  *state = x;
  return x * 2685821657736338717ull;
}

void aev_group_bootstrap_medians(const double *values, const size_t *start,
                                 size_t n_groups, size_t draws, uint64_t *state,
                                 double *pool, double *medians) {
  for (size_t d = 0; d < draws; d++) {
    size_t m = 0;
    for (size_t i = 0; i < n_groups; i++) {
      size_t g = (size_t)(aev_rng_next(state) % n_groups);
      for (size_t j = start[g]; j < start[g + 1]; j++)
        pool[m++] = values[j];
    }
    aev_sort_doubles(pool, m);
    medians[d] = aev_quantile_sorted(pool, m, 0.5);
  }
  /* NaNs last: qsort's comparison would leave them anywhere */
  size_t k = 0;
  for (size_t d = 0; d < draws; d++)
    if (!isnan(medians[d])) medians[k++] = medians[d];
  aev_sort_doubles(medians, k);
  for (; k < draws; k++)
    medians[k] = NAN;
}
