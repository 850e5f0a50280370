/* fuzz/fuzz_cycle_csv.c - libFuzzer target: drive cycle CSV files.
 *
 * The speed unit and the step come from the input's length, so that every
 * input has one fixed outcome and all three units are exercised. A loaded
 * cycle must hold finite speeds >= 0 and grades in [-1, 1], its length,
 * step, distance and maximum must agree with its samples; a rejected one
 * comes with a message naming the file and no cycle. */
#include "fuzz_util.h"

#include <math.h>

#include "aev/cycle.h"

static void check_cycle(const aev_cycle *c, const char *path, double dt_s) {
  const size_t n = aev_cycle_length(c);
  const double *v = aev_cycle_speed_mps(c), *g = aev_cycle_grade(c);
  FUZZ_CHECK(n >= 2, "%zu samples", n);
  FUZZ_CHECK(v != NULL && g != NULL, "no arrays");
  FUZZ_CHECK(aev_cycle_dt_s(c) == dt_s, "dt %g, asked for %g",
             aev_cycle_dt_s(c), dt_s);
  FUZZ_CHECK(strcmp(aev_cycle_name(c), path) == 0, "name '%s'",
             aev_cycle_name(c));
  double vmax = 0.0, dist = 0.0;
  for (size_t k = 0; k < n; k++) {
    FUZZ_CHECK(isfinite(v[k]) && v[k] >= 0.0, "speed[%zu] = %g", k, v[k]);
    FUZZ_CHECK(isfinite(g[k]) && g[k] >= -1.0 && g[k] <= 1.0, "grade[%zu] = %g",
               k, g[k]);
    if (v[k] > vmax) vmax = v[k];
    if (k > 0) dist += 0.5 * (v[k - 1] + v[k]) * dt_s;
  }
  FUZZ_CHECK(aev_cycle_max_speed_mps(c) == vmax, "max %g, samples %g",
             aev_cycle_max_speed_mps(c), vmax);
  const double d = aev_cycle_distance_m(c);
  FUZZ_CHECK(d >= 0.0 &&
                 (isfinite(dist) ? fabs(d - dist) <= 1e-9 * dist : d == dist),
             "distance %.17g, samples %.17g", d, dist);
  const double duration = aev_cycle_duration_s(c);
  FUZZ_CHECK(isfinite(duration) && duration > 0.0, "duration %g", duration);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static const aev_speed_unit units[3] = {AEV_UNIT_MPS, AEV_UNIT_KMH,
                                          AEV_UNIT_MPH};
  static const double steps_s[3] = {1.0, 0.1, 0.5};
  const aev_speed_unit unit = units[size % 3];
  const double dt_s = steps_s[(size / 3) % 3];
  const char *path = fuzz_input_path(data, size);

  aev_cycle *c = NULL;
  aev_error err;
  fuzz_error_init(&err);
  aev_status st = aev_cycle_load_csv(path, unit, dt_s, &c, &err);
  fuzz_note(st, &err);
  if (st == AEV_OK) {
    FUZZ_CHECK(c != NULL, "AEV_OK without a cycle");
    check_cycle(c, path, dt_s);
  } else {
    FUZZ_CHECK(c == NULL, "a cycle with %s", aev_status_name(st));
    fuzz_check_error(st, &err, path);
  }
  aev_cycle_free(&c);
  FUZZ_CHECK(c == NULL, "aev_cycle_free left the handle");
  return 0;
}
