/* test_cycle.c - drive cycles: the built-in schedules against their published
 * durations and distances, NEDC against its regulation, resampling, the CSV
 * loader (units, separators, headers) and one test per input error. */
#define _POSIX_C_SOURCE 200809L /* mkdir, rmdir (deep_dir.h) */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h> /* after the four above, which it needs */

#include "deep_dir.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aev/cycle.h"

#define KMH 3.6

/* ---- helpers ---- */

static double trapezoid(const double *v, size_t from, size_t to, double dt) {
  double d = 0.0;
  for (size_t k = from; k < to; k++)
    d += 0.5 * (v[k] + v[k + 1]) * dt;
  return d;
}

static aev_cycle *builtin(const char *name, double dt_s) {
  aev_cycle *c = NULL;
  aev_error err = {0};
  aev_status st = aev_cycle_builtin(name, dt_s, &c, &err);
  if (st != AEV_OK) {
    print_error("%s: %s\n", name, err.message);
    fail();
  }
  assert_non_null(c);
  return c;
}

static void tmp_path(char *buf, size_t size, const char *name) {
  snprintf(buf, size, "%s/test_cycle_%s.csv", AEV_TEST_TMPDIR, name);
}

/* Writes text to a temp file named after the test and loads it at 1 s. */
static aev_status load_text(const char *name, const char *text,
                            aev_speed_unit unit, aev_cycle **c, aev_error *err,
                            char *path, size_t path_size) {
  tmp_path(path, path_size, name);
  write_file(path, text);
  aev_status st = aev_cycle_load_csv(path, unit, 1.0, c, err);
  remove(path);
  return st;
}

static aev_cycle *load_ok(const char *name, const char *text,
                          aev_speed_unit unit) {
  char path[512];
  aev_cycle *c = NULL;
  aev_error err = {0};
  aev_status st = load_text(name, text, unit, &c, &err, path, sizeof path);
  if (st != AEV_OK) {
    print_error("%s\n", err.message);
    fail();
  }
  assert_non_null(c);
  return c;
}

/* The load fails with want, and the message names the file, the line (0: no
 * line) and the column (NULL: none). */
static void expect_csv_error(const char *name, const char *text,
                             aev_status want, int line, const char *column) {
  char path[512], needle[600];
  aev_cycle *c = (aev_cycle *)&c; /* must be reset to NULL */
  aev_error err = {0};
  aev_status st =
      load_text(name, text, AEV_UNIT_MPS, &c, &err, path, sizeof path);
  assert_int_equal(st, want);
  assert_int_equal(err.status, want);
  assert_null(c);
  assert_contains(err.message, path);
  if (line > 0) {
    snprintf(needle, sizeof needle, "%s:%d:", path, line);
    assert_contains(err.message, needle);
  }
  if (column != NULL) {
    snprintf(needle, sizeof needle, "column '%s'", column);
    assert_contains(err.message, needle);
  }
}

/* The load (in unit) fails with want, and the message names the file and
 * holds fragment, and also (unless NULL). */
static void expect_csv_message(const char *name, const char *text,
                               aev_speed_unit unit, aev_status want,
                               const char *fragment, const char *also) {
  char path[512];
  aev_cycle *c = (aev_cycle *)&c; /* must be reset to NULL */
  aev_error err = {0};
  assert_int_equal(load_text(name, text, unit, &c, &err, path, sizeof path),
                   want);
  assert_null(c);
  assert_contains(err.message, path);
  assert_contains(err.message, fragment);
  if (also) assert_contains(err.message, also);
}

/* ---- built-in cycles ---- */

static void test_builtin_names(void **state) {
  (void)state;
  const char *want[] = {"udds", "hwfet", "us06", "wltc3b", "nedc"};
  for (int i = 0; i < 5; i++)
    assert_string_equal(aev_cycle_builtin_name(i), want[i]);
  assert_null(aev_cycle_builtin_name(5));
  assert_null(aev_cycle_builtin_name(-1));
}

/* Published figures (shared/README.md), to 0.1 %. */
static void check_published(const char *name, double duration_s,
                            double distance_km) {
  aev_cycle *c = builtin(name, 1.0);
  assert_string_equal(aev_cycle_name(c), name);
  assert_rel(aev_cycle_duration_s(c), duration_s, 1e-12);
  assert_int_equal(aev_cycle_length(c), (size_t)duration_s + 1);
  assert_rel(aev_cycle_dt_s(c), 1.0, 0.0);
  assert_rel(aev_cycle_distance_m(c), distance_km * 1000.0, 1e-3);
  /* the accessor agrees with the samples */
  assert_rel(aev_cycle_distance_m(c),
             trapezoid(aev_cycle_speed_mps(c), 0, aev_cycle_length(c) - 1, 1.0),
             1e-12);
  const double *v = aev_cycle_speed_mps(c);
  const double *g = aev_cycle_grade(c);
  double vmax = 0.0;
  for (size_t k = 0; k < aev_cycle_length(c); k++) {
    assert_true(v[k] >= 0.0);
    assert_true(g[k] == 0.0); /* the published schedules are flat */
    vmax = fmax(vmax, v[k]);
  }
  assert_rel(aev_cycle_max_speed_mps(c), vmax, 0.0);
  assert_rel(v[0], 0.0, 0.0);
  assert_rel(v[aev_cycle_length(c) - 1], 0.0, 0.0);
  aev_cycle_free(&c);
  assert_null(c);
}

static void test_builtin_udds(void **state) {
  (void)state;
  check_published("udds", 1369.0, 11.990);
}

static void test_builtin_hwfet(void **state) {
  (void)state;
  check_published("hwfet", 765.0, 16.507);
}

static void test_builtin_us06(void **state) {
  (void)state;
  check_published("us06", 600.0, 12.888);
}

static void test_builtin_wltc3b(void **state) {
  (void)state;
  check_published("wltc3b", 1800.0, 23.266);
}

static void test_builtin_case_and_alias(void **state) {
  (void)state;
  const char *names[] = {"UDDS", "Hwfet", "uS06", "wltc_3b", "WLTC3B", "NEDC"};
  const char *canonical[] = {"udds",   "hwfet",  "us06",
                             "wltc3b", "wltc3b", "nedc"};
  for (int i = 0; i < 6; i++) {
    aev_cycle *c = builtin(names[i], 1.0);
    assert_string_equal(aev_cycle_name(c), canonical[i]);
    aev_cycle_free(&c);
  }
}

static void test_builtin_unknown(void **state) {
  (void)state;
  aev_cycle *c = (aev_cycle *)&c;
  aev_error err = {0};
  assert_int_equal(aev_cycle_builtin("ftp75", 1.0, &c, &err),
                   AEV_ERR_UNKNOWN_CYCLE);
  assert_int_equal(err.status, AEV_ERR_UNKNOWN_CYCLE);
  assert_null(c);
  assert_contains(err.message, "'ftp75'");
  for (int i = 0; aev_cycle_builtin_name(i) != NULL; i++)
    assert_contains(err.message, aev_cycle_builtin_name(i));

  assert_int_equal(aev_cycle_builtin(NULL, 1.0, &c, &err), AEV_ERR_ARGUMENT);
  assert_int_equal(aev_cycle_builtin("udds", 1.0, NULL, &err),
                   AEV_ERR_ARGUMENT);
  /* a NULL error record is allowed */
  assert_int_equal(aev_cycle_builtin("wltc 3b", 1.0, &c, NULL),
                   AEV_ERR_UNKNOWN_CYCLE);
}

/* The embedded tables are the committed CSV files, number for number. */
static void test_builtin_matches_csv(void **state) {
  (void)state;
  const char *names[] = {"udds", "hwfet", "us06", "wltc3b"};
  const char *files[] = {"udds", "hwfet", "us06", "wltc_3b"};
  for (int i = 0; i < 4; i++) {
    char path[512];
    snprintf(path, sizeof path, "%s/data/cycles/%s.csv", AEV_SOURCE_DIR,
             files[i]);
    aev_cycle *file = NULL;
    aev_error err = {0};
    if (aev_cycle_load_csv(path, AEV_UNIT_MPS, 1.0, &file, &err) != AEV_OK) {
      print_error("%s\n", err.message);
      fail();
    }
    aev_cycle *embedded = builtin(names[i], 1.0);
    assert_int_equal(aev_cycle_length(file), aev_cycle_length(embedded));
    assert_memory_equal(aev_cycle_speed_mps(file),
                        aev_cycle_speed_mps(embedded),
                        aev_cycle_length(file) * sizeof(double));
    assert_memory_equal(aev_cycle_grade(file), aev_cycle_grade(embedded),
                        aev_cycle_length(file) * sizeof(double));
    assert_string_equal(aev_cycle_name(file), path);
    aev_cycle_free(&file);
    aev_cycle_free(&embedded);
  }
}

/* ---- NEDC, built from UN R83 ---- */

static void test_nedc_totals(void **state) {
  (void)state;
  aev_cycle *c = builtin("nedc", 1.0);
  assert_int_equal(aev_cycle_length(c), 1181);
  assert_rel(aev_cycle_duration_s(c), 1180.0, 1e-12);
  assert_rel(aev_cycle_distance_m(c), 11020.0, 5e-3);
  assert_rel(aev_cycle_max_speed_mps(c), 120.0 / KMH, 1e-12);
  const double *v = aev_cycle_speed_mps(c);
  /* 4 x ECE-15 = 4.052 km, EUDC = 6.955 km (the regulation's figures) */
  assert_rel(trapezoid(v, 0, 780, 1.0), 4052.0, 5e-3);
  assert_rel(trapezoid(v, 780, 1180, 1.0), 6955.0, 5e-3);
  assert_rel(v[1180], 0.0, 0.0);
  aev_cycle_free(&c);
}

static void test_nedc_ece15_segment(void **state) {
  (void)state;
  aev_cycle *c = builtin("nedc", 1.0);
  const double *v = aev_cycle_speed_mps(c);
  /* One ECE-15: 195 s, 1.013 km, max 50 km/h, ending at rest after 188 s. */
  assert_rel(trapezoid(v, 0, 195, 1.0), 1013.0, 5e-3);
  for (size_t k = 188; k <= 195; k++)
    assert_rel(v[k], 0.0, 0.0);
  double vmax = 0.0;
  for (size_t k = 0; k <= 195; k++)
    vmax = fmax(vmax, v[k]);
  assert_rel(vmax, 50.0 / KMH, 1e-12);
  /* The phase table: 0-15-32-50 km/h plateaus at the published times. */
  assert_rel(v[11], 0.0, 0.0);
  assert_rel(v[15] * KMH, 15.0, 1e-12);
  assert_rel(v[61] * KMH, 32.0, 1e-12);
  assert_rel(v[143] * KMH, 50.0, 1e-12);
  assert_rel(v[176] * KMH, 35.0, 1e-12);
  /* repeated four times */
  for (size_t k = 0; k <= 195; k++) {
    for (size_t r = 1; r < 4; r++)
      assert_rel(v[k + 195 * r], v[k], 1e-12);
  }
  /* the EUDC reaches 120 km/h only between 336 s and 346 s of its 400 */
  assert_rel(v[780 + 336] * KMH, 120.0, 1e-12);
  assert_rel(v[780 + 346] * KMH, 120.0, 1e-12);
  assert_true(v[780 + 335] * KMH < 120.0);
  assert_true(v[780 + 347] * KMH < 120.0);
  aev_cycle_free(&c);
}

static void test_nedc_resampled(void **state) {
  (void)state;
  aev_cycle *fine = builtin("nedc", 0.1);
  aev_cycle *coarse = builtin("nedc", 1.0);
  assert_int_equal(aev_cycle_length(fine), 11801);
  assert_rel(aev_cycle_distance_m(fine), aev_cycle_distance_m(coarse), 1e-9);
  /* mid-ramp of the first acceleration, 0 -> 15 km/h over 11..15 s */
  assert_rel(aev_cycle_speed_mps(fine)[130] * KMH, 7.5, 1e-9);
  aev_cycle_free(&fine);
  aev_cycle_free(&coarse);
}

/* ---- resampling ---- */

static void test_resample_count(void **state) {
  (void)state;
  aev_cycle *c = builtin("udds", 0.1);
  assert_int_equal(aev_cycle_length(c), 10 * 1369 + 1);
  assert_rel(aev_cycle_duration_s(c), 1369.0, 1e-9);
  assert_rel(aev_cycle_dt_s(c), 0.1, 0.0);
  aev_cycle_free(&c);
}

static void test_resample_midpoint(void **state) {
  (void)state;
  const double t[] = {0.0, 1.0, 2.0};
  const double v[] = {2.0, 5.0, 1.0};
  const double g[] = {0.0, 0.02, -0.04};
  aev_cycle *c = NULL;
  aev_error err = {0};
  assert_int_equal(aev_cycle_from_samples("mid", t, v, g, 3, 0.5, &c, &err),
                   AEV_OK);
  assert_int_equal(aev_cycle_length(c), 5);
  const double *sv = aev_cycle_speed_mps(c);
  const double *sg = aev_cycle_grade(c);
  const double want_v[] = {2.0, 3.5, 5.0, 3.0, 1.0};
  const double want_g[] = {0.0, 0.01, 0.02, -0.01, -0.04};
  for (size_t k = 0; k < 5; k++) {
    assert_true(fabs(sv[k] - want_v[k]) < 1e-12);
    assert_true(fabs(sg[k] - want_g[k]) < 1e-12);
  }
  assert_rel(aev_cycle_max_speed_mps(c), 5.0, 0.0);
  assert_string_equal(aev_cycle_name(c), "mid");
  aev_cycle_free(&c);
}

/* Linear interpolation keeps the trapezoid area: the same distance at any
 * dt that divides the source step. */
static void test_resample_distance_preserved(void **state) {
  (void)state;
  for (int i = 0; aev_cycle_builtin_name(i) != NULL; i++) {
    aev_cycle *coarse = builtin(aev_cycle_builtin_name(i), 1.0);
    aev_cycle *fine = builtin(aev_cycle_builtin_name(i), 0.1);
    assert_rel(aev_cycle_distance_m(fine), aev_cycle_distance_m(coarse), 1e-9);
    aev_cycle_free(&coarse);
    aev_cycle_free(&fine);
  }
}

static void test_resample_partial_last_step(void **state) {
  (void)state;
  const double t[] = {0.0, 10.0};
  const double v[] = {0.0, 10.0};
  aev_cycle *c = NULL;
  aev_error err = {0};
  /* 10 / 3 is not an integer: stop at 9 s */
  assert_int_equal(aev_cycle_from_samples("p", t, v, NULL, 2, 3.0, &c, &err),
                   AEV_OK);
  assert_int_equal(aev_cycle_length(c), 4);
  assert_rel(aev_cycle_duration_s(c), 9.0, 1e-12);
  assert_rel(aev_cycle_speed_mps(c)[3], 9.0, 1e-12);
  assert_rel(aev_cycle_grade(c)[3], 0.0, 0.0);
  aev_cycle_free(&c);

  /* 0.3 / 0.1 = 2.9999999999999996 in binary: still 4 samples, to 0.3 s */
  const double t2[] = {0.0, 0.3};
  const double v2[] = {1.0, 4.0};
  assert_int_equal(aev_cycle_from_samples("q", t2, v2, NULL, 2, 0.1, &c, &err),
                   AEV_OK);
  assert_int_equal(aev_cycle_length(c), 4);
  assert_rel(aev_cycle_speed_mps(c)[3], 4.0, 1e-12);
  aev_cycle_free(&c);
}

/* A source starting after 0 s is shifted to start at its first sample. */
static void test_resample_shifted_start(void **state) {
  (void)state;
  const double t[] = {5.0, 6.0, 8.0};
  const double v[] = {3.0, 4.0, 0.0};
  aev_cycle *c = NULL;
  aev_error err = {0};
  assert_int_equal(aev_cycle_from_samples("s", t, v, NULL, 3, 1.0, &c, &err),
                   AEV_OK);
  assert_int_equal(aev_cycle_length(c), 4);
  assert_rel(aev_cycle_duration_s(c), 3.0, 0.0);
  const double want[] = {3.0, 4.0, 2.0, 0.0};
  for (size_t k = 0; k < 4; k++)
    assert_rel(aev_cycle_speed_mps(c)[k], want[k], 1e-12);
  assert_rel(aev_cycle_distance_m(c), 3.5 + 3.0 + 1.0, 1e-12);
  aev_cycle_free(&c);
}

static void test_resample_bad_dt(void **state) {
  (void)state;
  const double bad[] = {0.0, -1.0, NAN, INFINITY, 2000.0};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    aev_cycle *c = (aev_cycle *)&c;
    aev_error err = {0};
    assert_int_equal(aev_cycle_builtin("udds", bad[i], &c, &err),
                     AEV_ERR_ARGUMENT);
    assert_null(c);
    assert_contains(err.message, "dt_s");
  }
  /* also before the file is read */
  aev_cycle *c = NULL;
  aev_error err = {0};
  assert_int_equal(
      aev_cycle_load_csv("/nonexistent.csv", AEV_UNIT_MPS, 0.0, &c, &err),
      AEV_ERR_ARGUMENT);
  assert_contains(err.message, "dt_s");
  const double t[] = {0.0, 1.0};
  const double v[] = {0.0, 1.0};
  assert_int_equal(aev_cycle_from_samples("x", t, v, NULL, 2, -0.1, &c, &err),
                   AEV_ERR_ARGUMENT);
  assert_contains(err.message, "dt_s");
  assert_int_equal(aev_cycle_from_samples("x", t, v, NULL, 2, 1e-12, &c, &err),
                   AEV_ERR_ARGUMENT);
  assert_contains(err.message, "dt_s");
}

/* ---- aev_cycle_from_samples: validation ---- */

static void expect_samples_error(const double *t, const double *v,
                                 const double *g, size_t n, aev_status want,
                                 const char *sample, const char *column) {
  aev_cycle *c = (aev_cycle *)&c;
  aev_error err = {0};
  assert_int_equal(aev_cycle_from_samples("arr", t, v, g, n, 1.0, &c, &err),
                   want);
  assert_null(c);
  assert_contains(err.message, "arr");
  if (sample != NULL) assert_contains(err.message, sample);
  if (column != NULL) assert_contains(err.message, column);
}

static void test_samples_errors(void **state) {
  (void)state;
  const double t[] = {0.0, 1.0, 2.0};
  const double v[] = {0.0, 1.0, 2.0};
  const double g[] = {0.0, 0.0, 0.0};
  const double t_flat[] = {0.0, 1.0, 1.0};
  const double t_neg[] = {-1.0, 1.0, 2.0};
  const double v_neg[] = {0.0, -1.0, 2.0};
  const double v_nan[] = {0.0, 1.0, NAN};
  const double g_big[] = {0.0, 1.5, 0.0};
  expect_samples_error(t, v, g, 1, AEV_ERR_ARGUMENT, NULL, NULL);
  expect_samples_error(NULL, v, g, 3, AEV_ERR_ARGUMENT, NULL, NULL);
  expect_samples_error(t, NULL, g, 3, AEV_ERR_ARGUMENT, NULL, NULL);
  expect_samples_error(t_flat, v, g, 3, AEV_ERR_RANGE, "sample 2", "'time_s'");
  expect_samples_error(t_neg, v, g, 3, AEV_ERR_RANGE, "sample 0", "'time_s'");
  expect_samples_error(t, v_neg, g, 3, AEV_ERR_RANGE, "sample 1",
                       "'speed_mps'");
  expect_samples_error(t, v_nan, g, 3, AEV_ERR_RANGE, "sample 2",
                       "'speed_mps'");
  expect_samples_error(t, v, g_big, 3, AEV_ERR_RANGE, "sample 1", "'grade'");
  assert_int_equal(aev_cycle_from_samples("x", t, v, g, 3, 1.0, NULL, NULL),
                   AEV_ERR_ARGUMENT);
}

/* ---- CSV: units, separators, headers ---- */

static void test_csv_kmh(void **state) {
  (void)state;
  aev_cycle *c =
      load_ok("kmh", "time,speed_kmh\n0,0\n1,36\n2,72\n3,0\n", AEV_UNIT_KMH);
  const double *v = aev_cycle_speed_mps(c);
  assert_rel(v[1], 10.0, 1e-15);
  assert_rel(v[2], 20.0, 1e-15);
  assert_rel(aev_cycle_max_speed_mps(c), 20.0, 1e-15);
  assert_rel(aev_cycle_distance_m(c), 5.0 + 15.0 + 10.0, 1e-12);
  aev_cycle_free(&c);
}

/* The second sample's speed, m/s, of text loaded in unit. */
static double second_speed(const char *name, const char *text,
                           aev_speed_unit unit) {
  aev_cycle *c = load_ok(name, text, unit);
  double v = aev_cycle_speed_mps(c)[1];
  aev_cycle_free(&c);
  return v;
}

/* AEV_UNIT_AUTO reads the unit the speed column's name states (else m/s);
 * an explicit unit the name contradicts is refused, naming the column. */
static void test_csv_unit_from_header(void **state) {
  (void)state;
  aev_cycle *c = NULL;
  assert_rel(
      second_speed("auto_kmh", "time,speed_kmh\n0,0\n1,36\n", AEV_UNIT_AUTO),
      10.0, 1e-15);
  assert_rel(second_speed("auto_mph", "t,MPH\n0,0\n1,10\n", AEV_UNIT_AUTO),
             4.4704, 1e-15);
  assert_rel(
      second_speed("auto_plain", "time,speed\n0,0\n1,10\n", AEV_UNIT_AUTO),
      10.0, 1e-15);
  assert_rel(second_speed("auto_headerless", "0,0\n1,10\n", AEV_UNIT_AUTO),
             10.0, 1e-15);
  /* a unit inside a longer name, and a quoted name with the separator in
   * it (EPA's "Target Speed, mph"; had been read as m/s) */
  assert_rel(second_speed("in_name_kmh", "time_s,Speed (km/h)\n0,0\n1,36\n",
                          AEV_UNIT_AUTO),
             10.0, 1e-15);
  assert_rel(
      second_speed("in_name_kph", "t,speed_kph\n0,0\n1,36\n", AEV_UNIT_AUTO),
      10.0, 1e-15);
  assert_rel(second_speed("quoted_mph",
                          "\"Test Time, secs\",\"Target Speed, mph\"\n0,0\n"
                          "1,10\n",
                          AEV_UNIT_AUTO),
             4.4704, 1e-15);
  assert_rel(second_speed("tab_mph",
                          "Test Time, secs\tTarget Speed, mph\n0\t0\n1\t10\n",
                          AEV_UNIT_AUTO),
             4.4704, 1e-15);
  assert_rel(
      second_speed("mps_named", "time,speed_mps\n0,0\n1,10\n", AEV_UNIT_MPS),
      10.0, 1e-15);
  expect_csv_error("kmh_as_mps", "time,speed_kmh\n0,0\n1,36\n", AEV_ERR_PARSE,
                   1, "speed_kmh");
  char path[512];
  aev_error err = {0};
  load_text("kmh_as_mps2", "time,speed_kmh\n0,0\n1,36\n", AEV_UNIT_MPS, &c,
            &err, path, sizeof path);
  assert_contains(err.message, "is in km/h, but the speed unit asked for is "
                               "m/s (--unit mps): give --unit kmh or none");
}

static void test_csv_mph(void **state) {
  (void)state;
  aev_cycle *c = load_ok("mph", "t,mph\n0,0\n1,10\n2,60\n", AEV_UNIT_MPH);
  const double *v = aev_cycle_speed_mps(c);
  assert_rel(v[1], 4.4704, 1e-15);
  assert_rel(v[2], 26.8224, 1e-15);
  aev_cycle_free(&c);
}

static void test_csv_mps_fastsim_layout(void **state) {
  (void)state;
  /* the FASTSim columns, grade included, with comments, blanks and CRLF */
  aev_cycle *c = load_ok("fastsim",
                         "# a comment\r\n"
                         "\r\n"
                         "cycSecs,cycMps,cycGrade,cycRoadType\r\n"
                         "0,0,0,0\r\n"
                         "  # an indented comment\r\n"
                         "1,1.5,0.02,0\r\n"
                         "\r\n"
                         "2,3.0,-0.01,0",
                         AEV_UNIT_MPS);
  assert_int_equal(aev_cycle_length(c), 3);
  assert_rel(aev_cycle_speed_mps(c)[1], 1.5, 0.0);
  assert_rel(aev_cycle_speed_mps(c)[2], 3.0, 0.0);
  assert_rel(aev_cycle_grade(c)[1], 0.02, 0.0);
  assert_rel(aev_cycle_grade(c)[2], -0.01, 0.0);
  aev_cycle_free(&c);
}

static void test_csv_semicolon(void **state) {
  (void)state;
  aev_cycle *c = load_ok(
      "semicolon", "Time;Speed;Grade\n0;0;0\n1;2;0.1\n2;4;0.2\n", AEV_UNIT_MPS);
  assert_int_equal(aev_cycle_length(c), 3);
  assert_rel(aev_cycle_speed_mps(c)[2], 4.0, 0.0);
  assert_rel(aev_cycle_grade(c)[2], 0.2, 0.0);
  aev_cycle_free(&c);
}

static void test_csv_tab_headerless(void **state) {
  (void)state;
  aev_cycle *c = load_ok("tab", "0\t0\n1\t2\n2\t4\n", AEV_UNIT_MPS);
  assert_int_equal(aev_cycle_length(c), 3);
  assert_rel(aev_cycle_speed_mps(c)[1], 2.0, 0.0);
  assert_rel(aev_cycle_grade(c)[1], 0.0, 0.0); /* no header: no grade */
  aev_cycle_free(&c);
  /* empty trailing fields are not columns */
  c = load_ok("tab_trailing", "0\t0\t\n1\t2\t\n", AEV_UNIT_MPS);
  assert_rel(aev_cycle_speed_mps(c)[1], 2.0, 0.0);
  aev_cycle_free(&c);
  /* a third column without a name is not dropped without a word (SUMO's
   * emissionsDrivingCycle timeline: time;speed;acceleration;slope) */
  expect_csv_message("timeline", "0;0;0;0\n1;1;1;5\n2;2;1;5\n", AEV_UNIT_AUTO,
                     AEV_ERR_PARSE, ":1: no header, and 4 columns",
                     "add a header line naming them");
  expect_csv_message("tab3", "0\t0\t9\n1\t2\t9\n", AEV_UNIT_MPS, AEV_ERR_PARSE,
                     ":1: no header, and 3 columns", NULL);
  /* with the header, the slope is read (degrees) and the acceleration not */
  c = load_ok("timeline_named",
              "time_s;speed_mps;accel;slope_deg\n0;0;0;0\n1;1;1;45\n",
              AEV_UNIT_AUTO);
  assert_rel(aev_cycle_grade(c)[1], 1.0, 1e-12);
  aev_cycle_free(&c);
}

static void test_csv_comma_headerless(void **state) {
  (void)state;
  aev_cycle *c = load_ok("headerless", "0,1\n0.5,2\n1.0,3\n", AEV_UNIT_KMH);
  assert_int_equal(aev_cycle_length(c), 2);
  assert_rel(aev_cycle_speed_mps(c)[1], 3.0 / KMH, 1e-15);
  aev_cycle_free(&c);
}

static void test_csv_columns_by_name(void **state) {
  (void)state;
  /* reordered, quoted, spaced, an unnamed index column (pandas) */
  aev_cycle *c = load_ok("byname",
                         ",\"SPEED_MPS\", grade ,TIME_S\n"
                         "0, 1, 0, 10\n"
                         "1, 2, 0.5, 11\n"
                         "2, 3, 0, 12\n",
                         AEV_UNIT_MPS);
  assert_int_equal(aev_cycle_length(c), 3);
  assert_rel(aev_cycle_speed_mps(c)[0], 1.0, 0.0);
  assert_rel(aev_cycle_speed_mps(c)[2], 3.0, 0.0);
  assert_rel(aev_cycle_grade(c)[1], 0.5, 0.0);
  aev_cycle_free(&c);

  /* a header that names no time or speed column: none is guessed (the
   * first two columns may be a distance and a speed) */
  expect_csv_error("unnamed", "foo,bar\n0,1\n1,2\n", AEV_ERR_PARSE, 1, NULL);
  expect_csv_error("distance_first", "distance_m,speed_kmh\n0,36\n1000,36\n",
                   AEV_ERR_PARSE, 1, NULL);
  expect_csv_error("accel_second", "t,accel,vkmh\n0,0.5,36\n100,0.5,36\n",
                   AEV_ERR_PARSE, 1, NULL);
  /* "T_amb" (a temperature) is neither a time nor, beside time_s, a
   * second one */
  c = load_ok("t_amb", "time_s,T_amb,v_kmh\n0,20,0\n1,20,36\n", AEV_UNIT_AUTO);
  assert_rel(aev_cycle_speed_mps(c)[1], 10.0, 1e-12);
  aev_cycle_free(&c);
  c = load_ok("time_words_t_amb",
              "Time (s),T_amb,Speed (km/h)\n0,20,0\n1,20,36\n", AEV_UNIT_AUTO);
  assert_rel(aev_cycle_speed_mps(c)[1], 10.0, 1e-12);
  aev_cycle_free(&c);
  /* "v" first in a name, a speed unit after it, is a speed, as "t" is a
   * time */
  c = load_ok("v_kmh", "t,accel,v_kmh\n0,0.5,36\n100,0.5,36\n", AEV_UNIT_AUTO);
  assert_rel(aev_cycle_speed_mps(c)[1], 10.0, 1e-12);
  aev_cycle_free(&c);
  expect_csv_message("no_speed", "time_s,distance_m\n0,0\n1,10\n",
                     AEV_UNIT_AUTO, AEV_ERR_PARSE,
                     ":1: the header names no speed column", NULL);
  expect_csv_message("no_time", "distance_m,speed_kmh\n0,0\n1,10\n",
                     AEV_UNIT_AUTO, AEV_ERR_PARSE,
                     ":1: the header names no time column", NULL);
}

/* Names that say what a column holds, beyond the exact ones: EPA's
 * descriptive headers in any order, a grade in percent or a slope in
 * degrees (SUMO's), converted to rise over run. */
static void test_csv_columns_by_words(void **state) {
  (void)state;
  /* speed first, time second: the names decide, not the order */
  aev_cycle *c = load_ok("epa_reversed",
                         "\"Target Speed, mph\",\"Test Time, secs\"\n"
                         "0,0\n10,1\n20,2\n",
                         AEV_UNIT_AUTO);
  assert_int_equal(aev_cycle_length(c), 3);
  assert_rel(aev_cycle_speed_mps(c)[2], 20.0 * 0.44704, 1e-12);
  aev_cycle_free(&c);

  c = load_ok("grade_pct", "time_s,speed_mps,slope_%\n0,1,3\n1,1,-12.5\n",
              AEV_UNIT_MPS);
  assert_rel(aev_cycle_grade(c)[0], 0.03, 1e-12);
  assert_rel(aev_cycle_grade(c)[1], -0.125, 1e-12);
  aev_cycle_free(&c);

  c = load_ok("grade_percent", "time,speed,Grade (percent)\n0,1,100\n1,1,0\n",
              AEV_UNIT_MPS);
  assert_rel(aev_cycle_grade(c)[0], 1.0, 1e-12);
  aev_cycle_free(&c);

  /* tan(30 deg) = 1 / sqrt(3); 45 degrees is a grade of 1 exactly */
  c = load_ok("slope_deg", "time,speed,slope_deg\n0,1,30\n1,1,-45\n",
              AEV_UNIT_MPS);
  assert_rel(aev_cycle_grade(c)[0], 1.0 / sqrt(3.0), 1e-12);
  assert_rel(aev_cycle_grade(c)[1], -1.0, 0.0);
  aev_cycle_free(&c);

  /* a speed name without a unit is m/s, like "speed" */
  c = load_ok("vehicle_speed",
              "elapsed time,vehicle speed,gradient\n"
              "0,0,0.02\n1,4,0.02\n",
              AEV_UNIT_AUTO);
  assert_rel(aev_cycle_speed_mps(c)[1], 4.0, 0.0);
  assert_rel(aev_cycle_grade(c)[1], 0.02, 0.0);
  aev_cycle_free(&c);

  /* "t" first in a name is time ("t (s)"), found by name in any order */
  c = load_ok("t_paren", "speed,t (s)\n0,0\n10,1\n", AEV_UNIT_AUTO);
  assert_rel(aev_cycle_speed_mps(c)[1], 10.0, 0.0);
  assert_rel(aev_cycle_duration_s(c), 1.0, 0.0);
  aev_cycle_free(&c);

  /* SUMO's fcd-output through xml2csv.py: its slope is in degrees */
  c = load_ok("fcd",
              "timestep_time,vehicle_id,vehicle_slope,vehicle_speed\n"
              "0,a,30,0\n1,a,0,1\n",
              AEV_UNIT_AUTO);
  assert_rel(aev_cycle_grade(c)[0], 1.0 / sqrt(3.0), 1e-12);
  assert_rel(aev_cycle_speed_mps(c)[1], 1.0, 0.0);
  aev_cycle_free(&c);
  expect_csv_message("fcd_two",
                     "timestep_time,vehicle_id,vehicle_speed\n"
                     "0,a,0\n0,b,0\n1,a,1\n",
                     AEV_UNIT_AUTO, AEV_ERR_PARSE,
                     ":3: column 'vehicle_id': 'b' after 'a'",
                     "the file has an id column, 'vehicle_id'");
  /* times that go on rising across vehicles do not join their trips */
  expect_csv_message("ids_rising",
                     "trip ID,time_s,speed_mps\nv0,0,0\nv0,50,10\n"
                     "v0,100,0\nv1,101,0\nv1,150,20\n",
                     AEV_UNIT_AUTO, AEV_ERR_PARSE,
                     ":5: column 'trip ID': 'v1' after 'v0'", NULL);
  /* one vehicle's rows with its id are a cycle */
  c = load_ok("one_id", "id,time_s,speed_mps\nv0,0,0\nv0,1,1\n", AEV_UNIT_AUTO);
  assert_rel(aev_cycle_speed_mps(c)[1], 1.0, 0.0);
  aev_cycle_free(&c);
  /* Excel's sep= line; EPA's title line before the header */
  c = load_ok("sep_line", "sep=;\ntime_s;speed_kmh\n0;0\n1;36\n",
              AEV_UNIT_AUTO);
  assert_rel(aev_cycle_speed_mps(c)[1], 10.0, 1e-12);
  aev_cycle_free(&c);
  c = load_ok("epa_title",
              "EPA Urban Dynamometer Driving Schedule\n"
              "Test Time, secs\tTarget Speed, mph\n0\t0\n1\t10\n",
              AEV_UNIT_AUTO);
  assert_rel(aev_cycle_speed_mps(c)[1], 4.4704, 1e-12);
  aev_cycle_free(&c);
  /* a one-column header is not taken for a title */
  expect_csv_message("one_column", "time_s\n0\n10\n", AEV_UNIT_AUTO,
                     AEV_ERR_PARSE, ":1: the header names no speed column",
                     NULL);
  /* a decimal comma under a ';' separator */
  expect_csv_message("semicolon_comma", "time_s;speed_kmh\n0;36,0\n",
                     AEV_UNIT_AUTO, AEV_ERR_PARSE,
                     "got '36,0' (a decimal comma? write 1.5", NULL);
  /* a speed beyond any road vehicle: a unit error */
  expect_csv_message("too_fast", "time_s,speed\n0,0\n1,1e300\n", AEV_UNIT_AUTO,
                     AEV_ERR_RANGE,
                     ":3: column 'speed': speed 1e+300 m/s is "
                     "beyond any road vehicle's",
                     NULL);
  c = load_ok("fast_ok", "time_s,speed_kmh\n0,0\n1,720\n", AEV_UNIT_AUTO);
  aev_cycle_free(&c);
  /* fcd-output's empty rows for steps with no vehicle */
  expect_csv_message("fcd_empty",
                     "timestep_time;vehicle_id;vehicle_speed\n"
                     "0.00;;\n1.00;a;0\n2.00;a;1\n",
                     AEV_UNIT_AUTO, AEV_ERR_MISSING,
                     ":2: column 'vehicle_speed': missing value",
                     "its 'vehicle_id' is empty: a row for a step with no "
                     "vehicle");

  /* an exact name wins; other columns that name a role are then ignored */
  c = load_ok("exact_wins",
              "time_s,time_ms,speed_mps,elevation_m,grade\n"
              "0,0,1,100,0.01\n1,1000,1,101,0.01\n",
              AEV_UNIT_MPS);
  assert_rel(aev_cycle_grade(c)[0], 0.01, 0.0);
  aev_cycle_free(&c);
}

/* A column that names a time, speed or grade in a unit the reader does not
 * convert, or an elevation without a grade, is an error naming it: read as
 * it is, it would be misread (ms as s) or dropped (a climb). */
static void test_csv_column_units_refused(void **state) {
  (void)state;
  expect_csv_error("time_ms", "time_ms,speed_mps\n0,0\n1000,1\n", AEV_ERR_PARSE,
                   1, "time_ms");
  expect_csv_error("time_min", "Time (min),speed\n0,0\n1,1\n", AEV_ERR_PARSE, 1,
                   "Time (min)");
  expect_csv_error("ftps", "time,velocity_ftps\n0,0\n1,1\n", AEV_ERR_PARSE, 1,
                   "velocity_ftps");
  expect_csv_error("knots", "time,speed_kn\n0,0\n1,1\n", AEV_ERR_PARSE, 1,
                   "speed_kn");
  /* a "m/s" or "mps" inside a smaller or larger unit is not m/s */
  expect_csv_error("cmps", "time,speed_cmps\n0,0\n1,100\n", AEV_ERR_PARSE, 1,
                   "speed_cmps");
  expect_csv_error("cm_s", "time,speed (cm/s)\n0,0\n1,100\n", AEV_ERR_PARSE, 1,
                   "speed (cm/s)");
  expect_csv_error("mm_s", "time,velocity_mm/s\n0,0\n1,100\n", AEV_ERR_PARSE, 1,
                   "velocity_mm/s");
  expect_csv_error("mi_s", "time,speed mi/s\n0,0\n1,0.01\n", AEV_ERR_PARSE, 1,
                   "speed mi/s");
  expect_csv_error("m_min", "time,speed (m/min)\n0,0\n1,60\n", AEV_ERR_PARSE, 1,
                   "speed (m/min)");
  expect_csv_error("km_s", "time,speed km/s\n0,0\n1,0.01\n", AEV_ERR_PARSE, 1,
                   "speed km/s");
  expect_csv_error("t_ms", "t_ms,speed\n0,0\n1000,1\n", AEV_ERR_PARSE, 1,
                   "t_ms");
  expect_csv_error("permille", "time,speed,grade_\xe2\x80\xb0\n0,0,0\n1,1,5\n",
                   AEV_ERR_PARSE, 1, "grade_\xe2\x80\xb0");
  expect_csv_error("slope", "time,speed,slope\n0,0,1\n1,1,1\n", AEV_ERR_PARSE,
                   1, "slope");
  expect_csv_error("grade_rad", "time,speed,grade_rad\n0,0,0\n1,1,0\n",
                   AEV_ERR_PARSE, 1, "grade_rad");
  expect_csv_error("elevation", "time,speed,elevation_m\n0,0,10\n1,1,11\n",
                   AEV_ERR_PARSE, 1, "elevation_m");
  expect_csv_error("pct_range", "time,speed,grade_pct\n0,0,0\n1,1,150\n",
                   AEV_ERR_RANGE, 3, "grade_pct");
  expect_csv_error("deg_range", "time,speed,slope_deg\n0,0,-50\n1,1,0\n",
                   AEV_ERR_RANGE, 2, "slope_deg");
}

/* ---- CSV: one test per input error ---- */

static void test_csv_cannot_open(void **state) {
  (void)state;
  char path[512];
  tmp_path(path, sizeof path, "does_not_exist");
  remove(path);
  aev_cycle *c = (aev_cycle *)&c;
  aev_error err = {0};
  assert_int_equal(aev_cycle_load_csv(path, AEV_UNIT_MPS, 1.0, &c, &err),
                   AEV_ERR_IO);
  assert_null(c);
  assert_contains(err.message, path);
  assert_contains(err.message, "cannot open cycle file");
}

static void test_csv_not_a_number(void **state) {
  (void)state;
  expect_csv_error("nan_field", "time,speed\n0,0\n1,abc\n2,0\n", AEV_ERR_PARSE,
                   3, "speed");
  char path[512];
  aev_cycle *c = NULL;
  aev_error err = {0};
  load_text("nan_field2", "time,speed\n0,0\n1,abc\n", AEV_UNIT_MPS, &c, &err,
            path, sizeof path);
  assert_contains(err.message, "expected a number, got 'abc'");
  /* a number with trailing garbage, in the time column */
  expect_csv_error("trailing", "time,speed\n0,0\n1s,1\n", AEV_ERR_PARSE, 3,
                   "time");
}

static void test_csv_missing_column(void **state) {
  (void)state;
  expect_csv_error("missing", "time,speed\n0,0\n1\n2,0\n", AEV_ERR_MISSING, 3,
                   "speed");
  expect_csv_error("empty_field", "time;speed;grade\n0;0;0\n1;;0\n",
                   AEV_ERR_MISSING, 3, "speed");
  expect_csv_error("missing_grade", "t,v,grade\n0,0,0\n1,1\n", AEV_ERR_MISSING,
                   3, "grade");
}

static void test_csv_time_not_increasing(void **state) {
  (void)state;
  const char *text = "# header follows\ntime,speed\n11,0\n12,1\n12,2\n";
  expect_csv_error("flat_time", text, AEV_ERR_RANGE, 5, "time");
  char path[512];
  aev_cycle *c = NULL;
  aev_error err = {0};
  load_text("flat_time2", text, AEV_UNIT_MPS, &c, &err, path, sizeof path);
  assert_contains(err.message, "time 12 is not after the previous 12");
  expect_csv_error("back_time", "0,0\n2,1\n1,2\n", AEV_ERR_RANGE, 3, "time");
}

static void test_csv_negative_time(void **state) {
  (void)state;
  expect_csv_error("neg_time", "cycSecs,cycMps\n-1,0\n0,1\n", AEV_ERR_RANGE, 2,
                   "cycSecs");
}

static void test_csv_bad_speed(void **state) {
  (void)state;
  expect_csv_error("neg_speed", "time,speed\n0,0\n1,-0.5\n", AEV_ERR_RANGE, 3,
                   "speed");
  expect_csv_error("inf_speed", "time,speed\n0,0\n1,inf\n", AEV_ERR_RANGE, 3,
                   "speed");
  expect_csv_error("nan_speed", "time\tspeed\n0\tnan\n1\t0\n", AEV_ERR_RANGE, 2,
                   "speed");
  expect_csv_error("huge_speed", "0,1e999\n1,0\n", AEV_ERR_RANGE, 1, "speed");
}

static void test_csv_grade_out_of_range(void **state) {
  (void)state;
  expect_csv_error("grade", "time,speed,grade\n0,0,0\n1,1,1.5\n", AEV_ERR_RANGE,
                   3, "grade");
  expect_csv_error("grade_neg", "time,speed,cycGrade\n0,0,-1.01\n1,1,0\n",
                   AEV_ERR_RANGE, 2, "cycGrade");
  expect_csv_message("grade_nan", "time,speed,grade_pct\n0,0,nan\n",
                     AEV_UNIT_AUTO, AEV_ERR_RANGE,
                     ":2: column 'grade_pct': grade nan is not a "
                     "number",
                     NULL);
}

static void test_csv_too_few_samples(void **state) {
  (void)state;
  expect_csv_error("one_row", "time,speed\n0,0\n", AEV_ERR_PARSE, 0, NULL);
  expect_csv_error("header_only", "time,speed\n", AEV_ERR_PARSE, 0, NULL);
  expect_csv_error("empty", "", AEV_ERR_PARSE, 0, NULL);
  expect_csv_error("comments_only", "# nothing\n\n", AEV_ERR_PARSE, 0, NULL);
}

/* Times are seconds: epoch milliseconds (a first time beyond 1e11 s, or a
 * span beyond 1e6 s) are refused as the file's fault, while Unix time in
 * seconds is a start like any other. */
static void test_csv_time_scale(void **state) {
  (void)state;
  aev_cycle *c = load_ok("epoch_s",
                         "time,speed\n1766570000,0\n1766570010,5\n"
                         "1766570020,0\n",
                         AEV_UNIT_MPS);
  assert_rel(aev_cycle_duration_s(c), 20.0, 1e-12);
  aev_cycle_free(&c);
  expect_csv_message("epoch_ms",
                     "time,speed\n1766570000000,0\n1766570001000,5\n",
                     AEV_UNIT_MPS, AEV_ERR_RANGE,
                     ":2: column 'time': time 1766570000000 s would be 55979 "
                     "years after 1970 (a first time is at most 1e+11 s)",
                     "are the times in milliseconds?");
  expect_csv_message("span", "time,speed\n0,0\n999999,1\n1000001,0\n",
                     AEV_UNIT_MPS, AEV_ERR_RANGE,
                     ":4: column 'time': time 1000001 s is 11.57 days after "
                     "the first, 0 s (line 2): no drive cycle lasts more "
                     "than 11.57 days (1000000 s)",
                     "milliseconds");
  /* sample arrays alike */
  aev_error err = {0};
  const double v[] = {0.0, 1.0};
  const double late[] = {2e11, 2e11 + 1.0}, long_span[] = {5.0, 5.0 + 2e6};
  assert_int_equal(
      aev_cycle_from_samples("late", late, v, NULL, 2, 1.0, &c, &err),
      AEV_ERR_RANGE);
  assert_null(c);
  assert_contains(err.message, "late: sample 0: column 'time_s': time "
                               "200000000000 s would be 6338 years after "
                               "1970");
  assert_int_equal(
      aev_cycle_from_samples("long", long_span, v, NULL, 2, 1.0, &c, &err),
      AEV_ERR_RANGE);
  assert_null(c);
  assert_contains(err.message, "long: sample 1: column 'time_s': time "
                               "2000005 s is 23.15 days after the first, 5 s "
                               "(sample 0)");
}

/* UTF-16 ("Unicode text" from a spreadsheet) is named, with what to do. */
static void test_csv_utf16(void **state) {
  (void)state;
  char path[512];
  aev_cycle *c = NULL;
  aev_error err = {0};
  tmp_path(path, sizeof path, "utf16");
  static const char le[] = UTF16LE_BOM UTF16LE_T "\0,\0";
  write_bytes(path, le, sizeof le - 1);
  assert_int_equal(aev_cycle_load_csv(path, AEV_UNIT_AUTO, 1.0, &c, &err),
                   AEV_ERR_PARSE);
  assert_null(c);
  assert_contains(err.message, UTF16_BOM_MESSAGE);
  static const char le_no_bom[] = UTF16LE_T "\0,\0";
  write_bytes(path, le_no_bom, sizeof le_no_bom - 1);
  assert_int_equal(aev_cycle_load_csv(path, AEV_UNIT_AUTO, 1.0, &c, &err),
                   AEV_ERR_PARSE);
  assert_contains(err.message, UTF16_NO_BOM_MESSAGE);
  static const char far[] = "time\0,speed\n";
  write_bytes(path, far, sizeof far - 1);
  assert_int_equal(aev_cycle_load_csv(path, AEV_UNIT_AUTO, 1.0, &c, &err),
                   AEV_ERR_PARSE);
  assert_contains(err.message, ":1: not a text CSV file (byte 0x00)");
  assert_null(strstr(err.message, "UTF-16"));
  remove(path);
}

/* A file in a folder nested 1000 and 4000 bytes deep (PATH_MAX is 4096):
 * the message gives the whole path, then the line, column and reason. A path
 * longer than PATH_MAX cannot be opened, and the message says so whole, the
 * path cut in its middle; so does one about a cycle with a name that long. */
static void test_csv_long_paths(void **state) {
  (void)state;
  static const char reason[] =
      ":4: column 'time_s': time 5 is not after the previous 10";
  const size_t lengths[] = {1000, 4000};
  for (size_t i = 0; i < 2; i++) {
    deep_dir d;
    char want[4300];
    const char *path =
        deep_dir_file(&d, AEV_TEST_TMPDIR, lengths[i], "back.csv",
                      "time_s,speed_mps\n0,0\n10,1\n5,2\n");
    aev_cycle *c = NULL;
    aev_error err = {0};
    aev_status st = aev_cycle_load_csv(path, AEV_UNIT_MPS, 1.0, &c, &err);
    snprintf(want, sizeof want, "%s%s", path, reason);
    deep_dir_remove(&d);
    assert_int_equal(st, AEV_ERR_RANGE);
    assert_null(c);
    assert_string_equal(err.message, want);
  }

  char *name = malloc(10001);
  assert_non_null(name);
  memset(name, 'n', 10000);
  memcpy(name + 10000 - 8, "/end.csv", 9);
  aev_cycle *c = NULL;
  aev_error err = {0};
  assert_int_equal(aev_cycle_load_csv(name, AEV_UNIT_MPS, 1.0, &c, &err),
                   AEV_ERR_IO);
  assert_true(strlen(err.message) < sizeof err.message);
  assert_non_null(strstr(err.message, "nnn...nnn"));
  static const char too_long[] =
      "nn/end.csv: cannot open cycle file: File name too long";
  assert_string_equal(err.message + strlen(err.message) - strlen(too_long),
                      too_long);

  const double t[] = {0, 10, 5}, v[] = {0, 1, 2};
  assert_int_equal(aev_cycle_from_samples(name, t, v, NULL, 3, 1.0, &c, &err),
                   AEV_ERR_RANGE);
  static const char sample[] = "nn/end.csv: sample 2: column 'time_s': time 5 "
                               "is not after the previous 10";
  assert_true(strlen(err.message) < sizeof err.message);
  assert_non_null(strstr(err.message, "nnn...nnn"));
  assert_string_equal(err.message + strlen(err.message) - strlen(sample),
                      sample);
  free(name);
}

static void test_csv_bad_arguments(void **state) {
  (void)state;
  aev_cycle *c = NULL;
  aev_error err = {0};
  assert_int_equal(aev_cycle_load_csv(NULL, AEV_UNIT_MPS, 1.0, &c, &err),
                   AEV_ERR_ARGUMENT);
  assert_int_equal(aev_cycle_load_csv("x.csv", AEV_UNIT_MPS, 1.0, NULL, &err),
                   AEV_ERR_ARGUMENT);
  assert_int_equal(
      aev_cycle_load_csv("x.csv", (aev_speed_unit)42, 1.0, &c, &err),
      AEV_ERR_ARGUMENT);
  assert_null(c);
}

/* ---- the handle ---- */

static void test_free_null(void **state) {
  (void)state;
  aev_cycle_free(NULL);
  aev_cycle *c = NULL;
  aev_cycle_free(&c);
  assert_null(c);
  assert_null(aev_cycle_name(NULL));
  assert_int_equal(aev_cycle_length(NULL), 0);
  assert_null(aev_cycle_speed_mps(NULL));
  assert_null(aev_cycle_grade(NULL));
  assert_rel(aev_cycle_distance_m(NULL), 0.0, 0.0);
  assert_rel(aev_cycle_duration_s(NULL), 0.0, 0.0);
  assert_rel(aev_cycle_max_speed_mps(NULL), 0.0, 0.0);
  assert_rel(aev_cycle_dt_s(NULL), 0.0, 0.0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_builtin_names),
      cmocka_unit_test(test_builtin_udds),
      cmocka_unit_test(test_builtin_hwfet),
      cmocka_unit_test(test_builtin_us06),
      cmocka_unit_test(test_builtin_wltc3b),
      cmocka_unit_test(test_builtin_case_and_alias),
      cmocka_unit_test(test_builtin_unknown),
      cmocka_unit_test(test_builtin_matches_csv),
      cmocka_unit_test(test_nedc_totals),
      cmocka_unit_test(test_nedc_ece15_segment),
      cmocka_unit_test(test_nedc_resampled),
      cmocka_unit_test(test_resample_count),
      cmocka_unit_test(test_resample_midpoint),
      cmocka_unit_test(test_resample_distance_preserved),
      cmocka_unit_test(test_resample_partial_last_step),
      cmocka_unit_test(test_resample_shifted_start),
      cmocka_unit_test(test_resample_bad_dt),
      cmocka_unit_test(test_samples_errors),
      cmocka_unit_test(test_csv_kmh),
      cmocka_unit_test(test_csv_unit_from_header),
      cmocka_unit_test(test_csv_mph),
      cmocka_unit_test(test_csv_mps_fastsim_layout),
      cmocka_unit_test(test_csv_semicolon),
      cmocka_unit_test(test_csv_tab_headerless),
      cmocka_unit_test(test_csv_comma_headerless),
      cmocka_unit_test(test_csv_columns_by_name),
      cmocka_unit_test(test_csv_columns_by_words),
      cmocka_unit_test(test_csv_column_units_refused),
      cmocka_unit_test(test_csv_cannot_open),
      cmocka_unit_test(test_csv_not_a_number),
      cmocka_unit_test(test_csv_missing_column),
      cmocka_unit_test(test_csv_time_not_increasing),
      cmocka_unit_test(test_csv_negative_time),
      cmocka_unit_test(test_csv_bad_speed),
      cmocka_unit_test(test_csv_grade_out_of_range),
      cmocka_unit_test(test_csv_too_few_samples),
      cmocka_unit_test(test_csv_time_scale),
      cmocka_unit_test(test_csv_utf16),
      cmocka_unit_test(test_csv_long_paths),
      cmocka_unit_test(test_csv_bad_arguments),
      cmocka_unit_test(test_free_null),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
