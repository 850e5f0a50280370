/* test_epa.c - EPA BEV results: unit conversions against hand values, the
 * loader on the training file and one test per input error, and the data-
 * error detector on crafted rows and on the training file, with the wheel
 * energy integrated here from the library's UDDS and HWFET traces. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h> /* after the four above, which it needs */

#include "test_util.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aev/cycle.h"
#include "aev/epa.h"
#include "aev/status.h"

#define TRAIN_CSV AEV_SOURCE_DIR "/tests/fixtures/epa-2022-bev-train.csv"
#define WH_PER_J (1.0 / 3600.0)
#define M_PER_MI 1609.344

static const char HEADER[] =
    "make,model,test_vehicle_id,config,drive,rated_hp,etw_lb,target_a_lbf,"
    "target_b_lbf_per_mph,target_c_lbf_per_mph2,udds_mpge_unadj,"
    "hwfet_mpge_unadj,udds_wh_per_mi_ac,hwfet_wh_per_mi_ac\n";
static const char GOOD_ROW[] =
    "Ford,Mach-E RWD,MMA30159,0,\"2-Wheel Drive, Rear\",266,4750,31.430,"
    "0.12790,0.021520,157.4,136.9,214.1,246.2\n";

/* ---- helpers ---- */

static void tmp_path(char *buf, size_t size, const char *name) {
  snprintf(buf, size, "%s/test_epa_%s.csv", AEV_TEST_TMPDIR, name);
}

static aev_status load_text(const char *name, const char *text,
                            aev_epa_row **rows, size_t *n, aev_error *err,
                            char *path, size_t path_size) {
  tmp_path(path, path_size, name);
  write_bytes(path, text, strlen(text));
  aev_status st = aev_epa_load(path, rows, n, err);
  remove(path);
  return st;
}

static aev_epa_row *load_ok(const char *name, const char *text, size_t *n) {
  char path[512];
  aev_epa_row *rows = NULL;
  aev_error err = {0};
  if (load_text(name, text, &rows, n, &err, path, sizeof path) != AEV_OK) {
    print_error("%s\n", err.message);
    fail();
  }
  assert_non_null(rows);
  return rows;
}

/* The load fails with want; the message names the file, the line (0: no
 * line) and the column (NULL: none) and contains text (NULL: nothing). */
static void expect_error(const char *name, const char *text, aev_status want,
                         int line, const char *column, const char *more) {
  char path[512], needle[600];
  aev_epa_row *rows = (aev_epa_row *)&rows; /* must be reset to NULL */
  size_t n = 99;
  aev_error err = {0};
  assert_int_equal(load_text(name, text, &rows, &n, &err, path, sizeof path),
                   want);
  assert_int_equal(err.status, want);
  assert_null(rows);
  assert_int_equal(n, 0);
  assert_contains(err.message, path);
  if (line > 0) {
    snprintf(needle, sizeof needle, "%s:%d:", path, line);
    assert_contains(err.message, needle);
  }
  if (column != NULL) {
    snprintf(needle, sizeof needle, "column '%s'", column);
    assert_contains(err.message, needle);
  }
  if (more != NULL) assert_contains(err.message, more);
}

/* HEADER and GOOD_ROW with one field of the row replaced. */
static void row_with(char *buf, size_t size, int field, const char *value) {
  static const char *const fields[14] = {
      "Ford",  "Mach-E RWD", "MMA30159", "0",       "\"2-Wheel Drive, Rear\"",
      "266",   "4750",       "31.430",   "0.12790", "0.021520",
      "157.4", "136.9",      "214.1",    "246.2"};
  snprintf(buf, size, "%s", HEADER);
  for (int i = 0; i < 14; i++) {
    size_t used = strlen(buf);
    snprintf(buf + used, size - used, "%s%s", i > 0 ? "," : "",
             i == field ? value : fields[i]);
  }
  size_t used = strlen(buf);
  snprintf(buf + used, size - used, "\n");
}

/* The wheel work of the row's car over a cycle: F = A + B v + C v^2 + m a,
 * power F v at both ends of each 1 s step with that step's acceleration,
 * trapezoid, positive and negative parts summed apart; per mile. */
static aev_cycle_wheel_energy wheel_energy(const aev_cycle *c,
                                           const aev_epa_row *r) {
  double a_n, b, cc;
  aev_epa_road_load_si(r, &a_n, &b, &cc);
  const double m = aev_lb_to_kg(r->etw_lb);
  const double *v = aev_cycle_speed_mps(c);
  const double dt = aev_cycle_dt_s(c);
  double pos = 0.0, neg = 0.0, dist = 0.0, peak = 0.0;
  for (size_t k = 0; k + 1 < aev_cycle_length(c); k++) {
    const double acc = (v[k + 1] - v[k]) / dt;
    const double p0 = (a_n + b * v[k] + cc * v[k] * v[k] + m * acc) * v[k];
    const double p1 =
        (a_n + b * v[k + 1] + cc * v[k + 1] * v[k + 1] + m * acc) * v[k + 1];
    peak = fmax(peak, fmax(p0, p1));
    const double e = 0.5 * (p0 + p1) * dt;
    if (e > 0.0)
      pos += e;
    else
      neg -= e;
    dist += 0.5 * (v[k] + v[k + 1]) * dt;
  }
  const double miles = dist / M_PER_MI;
  aev_cycle_wheel_energy w = {pos * WH_PER_J / miles, neg * WH_PER_J / miles,
                              peak};
  return w;
}

static aev_cycle *builtin(const char *name) {
  aev_cycle *c = NULL;
  aev_error err = {0};
  if (aev_cycle_builtin(name, 1.0, &c, &err) != AEV_OK) {
    print_error("%s\n", err.message);
    fail();
  }
  return c;
}

/* ---- unit conversions ---- */

static void test_units(void **state) {
  (void)state;
  assert_rel(aev_lbf_to_n(1.0), 4.4482216152605, 1e-15);
  assert_rel(aev_mph_to_mps(1.0), 0.44704, 1e-15);
  assert_rel(aev_lb_to_kg(1.0), 0.45359237, 1e-15);
  /* 1 lbf = 1 lb x g_n, by definition */
  assert_rel(aev_lbf_to_n(1.0), aev_lb_to_kg(1.0) * 9.80665, 1e-15);
  /* 1 mph = 1609.344 m / 3600 s */
  assert_rel(aev_mph_to_mps(60.0), 1609.344 / 60.0, 1e-15);
  assert_rel(aev_lb_to_kg(5500.0), 2494.758035, 1e-15);
}

static void test_road_load_si(void **state) {
  (void)state;
  aev_epa_row r = {0};
  r.a_lbf = 30.0;
  r.b_lbf_per_mph = 0.2;
  r.c_lbf_per_mph2 = 0.02;
  double a, b, c;
  aev_epa_road_load_si(&r, &a, &b, &c);
  /* by hand: 30 x 4.4482216152605; 0.2 x 4.4482216152605 / 0.44704;
   * 0.02 x 4.4482216152605 / 0.44704^2 */
  assert_rel(a, 133.446648457815, 1e-14);
  assert_rel(b, 1.99007767325541, 1e-14);
  assert_rel(c, 0.445167697131222, 1e-14);
  /* At 50 mph = 22.352 m/s: 30 + 0.2 x 50 + 0.02 x 50^2 = 90 lbf
   * = 400.339945373445 N, in both unit systems. */
  const double v = aev_mph_to_mps(50.0);
  assert_rel(v, 22.352, 1e-15);
  const double f_lbf =
      r.a_lbf + r.b_lbf_per_mph * 50.0 + r.c_lbf_per_mph2 * 50.0 * 50.0;
  assert_rel(f_lbf, 90.0, 1e-15);
  assert_rel(aev_lbf_to_n(f_lbf), 400.339945373445, 1e-14);
  assert_rel(a + b * v + c * v * v, 400.339945373445, 1e-14);
  /* NULL outputs are skipped */
  aev_epa_road_load_si(&r, NULL, &b, NULL);
  assert_rel(b, 1.99007767325541, 1e-14);
}

/* The integrator of this test on a trace with a known answer: a triangle
 * 0 -> 20 m/s -> 0 with only inertia drives and brakes 1/2 m v^2 each. */
static void test_wheel_energy_by_hand(void **state) {
  (void)state;
  double t[41], v[41];
  for (int i = 0; i <= 40; i++) {
    t[i] = i;
    v[i] = i <= 20 ? i : 40 - i;
  }
  aev_cycle *c = NULL;
  aev_error err = {0};
  assert_int_equal(aev_cycle_from_samples("tri", t, v, NULL, 41, 1.0, &c, &err),
                   AEV_OK);
  aev_epa_row r = {0};
  r.etw_lb = 1000.0 / 0.45359237; /* 1000 kg */
  aev_cycle_wheel_energy w = wheel_energy(c, &r);
  const double miles = 400.0 / 1609.344; /* 2 x 1/2 x 20 s x 20 m/s */
  assert_rel(w.pos_wh_per_mi, 0.5 * 1000.0 * 400.0 / 3600.0 / miles, 1e-12);
  assert_rel(w.neg_wh_per_mi, w.pos_wh_per_mi, 1e-12);
  /* A constant force of 100 N over the distance only adds to pos. */
  r.a_lbf = 100.0 / 4.4482216152605;
  aev_cycle_wheel_energy w2 = wheel_energy(c, &r);
  assert_rel(w2.pos_wh_per_mi - w2.neg_wh_per_mi,
             100.0 * 400.0 / 3600.0 / miles, 1e-12);
  /* The library's integral (midpoint speeds): the same work, and the peak
   * power in the last second of the climb, at 19.5 m/s: 1000 N x 19.5 m/s
   * without A, 1100 N x 19.5 m/s with it. */
  r.a_lbf = 0.0;
  aev_cycle_wheel_energy l = aev_epa_wheel_energy(&r, c);
  assert_rel(l.pos_wh_per_mi, w.pos_wh_per_mi, 1e-12);
  assert_rel(l.peak_w, 19500.0, 1e-12);
  r.a_lbf = 100.0 / 4.4482216152605;
  l = aev_epa_wheel_energy(&r, c);
  assert_rel(l.peak_w, 21450.0, 1e-12);
  aev_cycle_free(&c);
}

/* ---- the training file ---- */

static void test_load_training(void **state) {
  (void)state;
  aev_epa_row *rows = NULL;
  size_t n = 0;
  aev_error err = {0};
  if (aev_epa_load(TRAIN_CSV, &rows, &n, &err) != AEV_OK) {
    print_error("%s\n", err.message);
    fail();
  }
  assert_int_equal(n, 56);
  /* a quoted make with a comma */
  assert_string_equal(rows[0].make, "Lucid USA, Inc");
  assert_int_equal(rows[0].line, 2);
  assert_string_equal(rows[0].model, "Lucid Air Dream P");
  assert_string_equal(rows[0].test_id, "2022111");
  assert_int_equal(rows[0].config, 0);
  assert_string_equal(rows[0].drive, "All Wheel Drive");
  assert_rel(rows[0].rated_hp, 1111.0, 0.0);
  assert_rel(rows[0].etw_lb, 5500.0, 0.0);
  assert_rel(rows[0].a_lbf, 34.190, 1e-15);
  assert_rel(rows[0].b_lbf_per_mph, 0.13310, 1e-15);
  assert_rel(rows[0].c_lbf_per_mph2, 0.014440, 1e-15);
  assert_rel(rows[0].udds_mpge, 155.4, 1e-15);
  assert_rel(rows[0].hwfet_mpge, 152.6, 1e-15);
  assert_rel(rows[0].udds_wh_per_mi, 216.9, 1e-15);
  assert_rel(rows[0].hwfet_wh_per_mi, 220.9, 1e-15);
  /* a quoted field with "" inside and one with a comma */
  assert_string_equal(rows[17].model, "i4 M50 Gran Coupe (19\" Wheels)");
  assert_int_equal(rows[17].line, 19);
  assert_string_equal(rows[16].drive, "2-Wheel Drive, Front");
  /* a negative B (Hyundai Kona Electric, line 37) */
  assert_string_equal(rows[35].model, "Kona Electric");
  assert_int_equal(rows[35].line, 37);
  assert_rel(rows[35].b_lbf_per_mph, -0.20036, 1e-15);
  /* the last row */
  assert_string_equal(rows[55].model, "XC40 Recharge twin");
  assert_int_equal(rows[55].line, 57);
  assert_rel(rows[55].hwfet_wh_per_mi, 306.7, 1e-15);
  aev_epa_free(&rows);
  assert_null(rows);
  aev_epa_free(&rows);
  aev_epa_free(NULL);
}

/* Columns by name in another order, an extra column, an empty result cell,
 * CRLF, a byte order mark, comments and blank lines, a very long line. */
static void test_load_layout(void **state) {
  (void)state;
  const size_t note_len = 20000;
  char *text = malloc(note_len + 2048);
  assert_non_null(text);
  strcpy(text, "\xEF\xBB\xBF# EPA 2022, reordered\r\n"
               "\r\n"
               "HWFET_WH_PER_MI_AC;note;make;model;test_vehicle_id;config;"
               "drive;rated_hp;etw_lb;target_a_lbf;target_b_lbf_per_mph;"
               "target_c_lbf_per_mph2;udds_mpge_unadj;hwfet_mpge_unadj;"
               "udds_wh_per_mi_ac\r\n"
               "246.2;\"");
  size_t len = strlen(text);
  memset(text + len, 'x', note_len);
  strcpy(text + len + note_len,
         "\"; Ford ;\"Mach-E; RWD\";MMA30159;0;2-Wheel Drive;266;4750;31.43;"
         "-0.1279;0.02152;157.4;;214.1\r\n");
  size_t n = 0;
  aev_epa_row *rows = load_ok("layout", text, &n);
  free(text);
  assert_int_equal(n, 1);
  assert_int_equal(rows[0].line, 4);
  assert_string_equal(rows[0].make, "Ford");
  assert_string_equal(rows[0].model, "Mach-E; RWD");
  assert_rel(rows[0].b_lbf_per_mph, -0.1279, 1e-15);
  assert_rel(rows[0].udds_mpge, 157.4, 1e-15);
  assert_true(isnan(rows[0].hwfet_mpge));
  assert_rel(rows[0].hwfet_wh_per_mi, 246.2, 1e-15);
  assert_rel(rows[0].udds_wh_per_mi, 214.1, 1e-15);
  aev_epa_free(&rows);
}

/* ---- one test per input error ---- */

static void test_error_io(void **state) {
  (void)state;
  char path[512];
  tmp_path(path, sizeof path, "does_not_exist");
  remove(path);
  aev_epa_row *rows = (aev_epa_row *)&rows;
  size_t n = 7;
  aev_error err = {0};
  assert_int_equal(aev_epa_load(path, &rows, &n, &err), AEV_ERR_IO);
  assert_null(rows);
  assert_int_equal(n, 0);
  assert_contains(err.message, path);
  assert_contains(err.message, strerror(ENOENT));
  /* a directory opens but does not read */
  assert_int_equal(aev_epa_load(AEV_TEST_TMPDIR, &rows, &n, &err), AEV_ERR_IO);
  assert_contains(err.message, AEV_TEST_TMPDIR);
}

static void test_error_arguments(void **state) {
  (void)state;
  aev_epa_row *rows = NULL;
  size_t n = 0;
  aev_error err = {0};
  assert_int_equal(aev_epa_load(NULL, &rows, &n, &err), AEV_ERR_ARGUMENT);
  assert_int_equal(aev_epa_load(TRAIN_CSV, NULL, &n, &err), AEV_ERR_ARGUMENT);
  assert_int_equal(aev_epa_load(TRAIN_CSV, &rows, NULL, &err),
                   AEV_ERR_ARGUMENT);
  assert_null(rows);
  /* err may be NULL */
  assert_int_equal(aev_epa_load(NULL, &rows, &n, NULL), AEV_ERR_ARGUMENT);
}

static void test_error_empty(void **state) {
  (void)state;
  expect_error("empty", "", AEV_ERR_PARSE, 0, NULL, "empty file");
  expect_error("blank", "\n  \n# only a comment\n", AEV_ERR_PARSE, 0, NULL,
               "empty file");
  /* a header and no rows */
  expect_error("header_only", HEADER, AEV_ERR_PARSE, 0, NULL,
               "no data rows after the header (line 1)");
}

static void test_error_not_csv(void **state) {
  (void)state;
  /* binary: a gzip header */
  char path[512];
  tmp_path(path, sizeof path, "binary");
  static const char gz[] = "\x1f\x8b\x08\0\0\0\0\0\0\x03make,model";
  write_bytes(path, gz, sizeof gz - 1);
  aev_epa_row *rows = NULL;
  size_t n = 0;
  aev_error err = {0};
  assert_int_equal(aev_epa_load(path, &rows, &n, &err), AEV_ERR_PARSE);
  assert_contains(err.message, path);
  assert_contains(err.message, ":1: not a text CSV file (byte 0x1F)");
  remove(path);
  /* UTF-16 ("Unicode text" from a spreadsheet): named, with what to do */
  static const char u16[] = UTF16LE_BOM "m\0a\0k\0e\0";
  write_bytes(path, u16, sizeof u16 - 1);
  assert_int_equal(aev_epa_load(path, &rows, &n, &err), AEV_ERR_PARSE);
  assert_contains(err.message, UTF16_BOM_MESSAGE);
  static const char u16be[] = "\0m\0a\0k\0e";
  write_bytes(path, u16be, sizeof u16be - 1);
  assert_int_equal(aev_epa_load(path, &rows, &n, &err), AEV_ERR_PARSE);
  assert_contains(err.message, UTF16_NO_BOM_MESSAGE);
  /* a NUL further into the line is not taken for UTF-16 */
  static const char nul[] = "make\0model";
  write_bytes(path, nul, sizeof nul - 1);
  assert_int_equal(aev_epa_load(path, &rows, &n, &err), AEV_ERR_PARSE);
  assert_contains(err.message, ":1: not a text CSV file (byte 0x00)");
  assert_null(strstr(err.message, "UTF-16"));
  remove(path);
  /* a PNG: its first line is text-like, but no header */
  tmp_path(path, sizeof path, "png");
  static const char png[] = "\x89PNG\r\n\x1a\n\0\0\0\rIHDR";
  write_bytes(path, png, sizeof png - 1);
  assert_int_equal(aev_epa_load(path, &rows, &n, &err), AEV_ERR_PARSE);
  assert_contains(err.message, "no header");
  remove(path);
  /* '\r'-only line ends */
  char text[1024];
  snprintf(text, sizeof text, "%.*s\r%s", (int)strlen(HEADER) - 1, HEADER,
           GOOD_ROW);
  expect_error("cr_only", text, AEV_ERR_PARSE, 1, NULL, "inside a line");
  /* text without a header */
  expect_error("no_header", "1,2,3\n4,5,6\n", AEV_ERR_PARSE, 1, NULL,
               "no header");
  /* a cycle file is not this layout */
  expect_error("cycle", "cycSecs,cycMps,cycGrade\n0,0,0\n", AEV_ERR_PARSE, 1,
               NULL, "no header");
}

static void test_error_missing_column(void **state) {
  (void)state;
  char text[1024];
  /* the header without etw_lb, the row without its value */
  snprintf(text, sizeof text,
           "make,model,test_vehicle_id,config,drive,rated_hp,target_a_lbf,"
           "target_b_lbf_per_mph,target_c_lbf_per_mph2,udds_mpge_unadj,"
           "hwfet_mpge_unadj,udds_wh_per_mi_ac,hwfet_wh_per_mi_ac\n"
           "Ford,Mach-E RWD,MMA30159,0,RWD,266,31.43,0.1279,0.02152,157.4,"
           "136.9,214.1,246.2\n");
  expect_error("missing_column", text, AEV_ERR_MISSING, 1, "etw_lb",
               "missing required column");
  /* several missing: the first is named, the others counted (the optional
   * columns are not among them) */
  expect_error("missing_columns", "make,model,etw_lb\nA,B,5000\n",
               AEV_ERR_MISSING, 1, "drive", "and 4 others");
}

/* The test's identity and the results may be left out: a list of cars never
 * tested is predicted, not compared. */
static void test_optional_columns(void **state) {
  (void)state;
  size_t n = 0;
  aev_epa_row *rows = load_ok(
      "untested",
      "make,model,drive,rated_hp,etw_lb,target_a_lbf,target_b_lbf_per_mph,"
      "target_c_lbf_per_mph2\n"
      "Ford,Mach-E RWD,RWD,266,4500,31.43,0.1279,0.02152\n",
      &n);
  assert_int_equal(n, 1);
  assert_string_equal(rows[0].test_id, "");
  assert_int_equal(rows[0].config, 0);
  assert_float_equal(rows[0].etw_lb, 4500.0, 0.0);
  assert_true(isnan(rows[0].udds_mpge) && isnan(rows[0].hwfet_mpge));
  assert_true(isnan(rows[0].udds_wh_per_mi) && isnan(rows[0].hwfet_wh_per_mi));
  aev_epa_free(&rows);
  /* MPGe alone: the Wh/mi read as empty cells */
  rows = load_ok("mpge_only",
                 "make,model,test_vehicle_id,config,drive,rated_hp,etw_lb,"
                 "target_a_lbf,target_b_lbf_per_mph,target_c_lbf_per_mph2,"
                 "udds_mpge_unadj,hwfet_mpge_unadj\n"
                 "Ford,Mach-E RWD,MMA30159,2,RWD,266,4500,31.43,0.1279,"
                 "0.02152,157.4,136.9\n",
                 &n);
  assert_int_equal(n, 1);
  assert_string_equal(rows[0].test_id, "MMA30159");
  assert_int_equal(rows[0].config, 2);
  assert_float_equal(rows[0].udds_mpge, 157.4, 0.0);
  assert_float_equal(rows[0].hwfet_mpge, 136.9, 0.0);
  assert_true(isnan(rows[0].udds_wh_per_mi) && isnan(rows[0].hwfet_wh_per_mi));
  aev_epa_free(&rows);
}

/* What spreadsheets, R and pandas write: Excel's "sep=" line, quoted header
 * names with blanks inside the quotes, a formatted empty row of separators,
 * an empty config, the words for "no value" in a result cell, and a quoted
 * number with blanks inside. */
static void test_load_spreadsheet_forms(void **state) {
  (void)state;
  size_t n = 0;
  aev_epa_row *rows = load_ok(
      "spreadsheet",
      "sep=;\n"
      "\" make \";\"model \";test_vehicle_id;config;drive;rated_hp;etw_lb;"
      "target_a_lbf;target_b_lbf_per_mph;target_c_lbf_per_mph2;"
      "udds_mpge_unadj;hwfet_mpge_unadj;udds_wh_per_mi_ac;hwfet_wh_per_mi_ac\n"
      "Ford;Mach-E RWD;MMA30159;;RWD;266;\" 4750 \";31.43;0.1279;0.02152;"
      "NA;N/A;214.1;null\n"
      ";;;;;;;;;;;;;\n"
      "Ford;Mach-E RWD;MMA30159;1;RWD;266;4750;31.43;0.1279;0.02152;"
      "-;nan;#N/A;246.2\n"
      " ; ;;\t;;;;;;;;;;\n",
      &n);
  assert_int_equal(n, 2);
  assert_int_equal(rows[0].line, 3);
  assert_string_equal(rows[0].make, "Ford");
  assert_int_equal(rows[0].config, 0);
  assert_float_equal(rows[0].etw_lb, 4750.0, 0.0);
  assert_true(isnan(rows[0].udds_mpge) && isnan(rows[0].hwfet_mpge));
  assert_rel(rows[0].udds_wh_per_mi, 214.1, 1e-15);
  assert_true(isnan(rows[0].hwfet_wh_per_mi));
  assert_int_equal(rows[1].line, 5);
  assert_int_equal(rows[1].config, 1);
  assert_true(isnan(rows[1].udds_mpge) && isnan(rows[1].hwfet_mpge));
  assert_true(isnan(rows[1].udds_wh_per_mi));
  assert_rel(rows[1].hwfet_wh_per_mi, 246.2, 1e-15);
  aev_epa_free(&rows);
  /* a required cell must still hold its number */
  char text[2048];
  row_with(text, sizeof text, 5, "NA");
  expect_error("required_na", text, AEV_ERR_PARSE, 2, "rated_hp",
               "'NA' is not a number");
  expect_error("sep_only", "sep=,\n", AEV_ERR_PARSE, 0, NULL,
               "no header after the \"sep=,\" line");
  /* padded by a spreadsheet that saved it again */
  snprintf(text, sizeof text, "sep=,,,,\n%s%s", HEADER, GOOD_ROW);
  rows = load_ok("sep_padded", text, &n);
  assert_int_equal(n, 1);
  assert_int_equal(rows[0].line, 3);
  aev_epa_free(&rows);
  /* a separator the header does not use: named in the message */
  snprintf(text, sizeof text, "sep=;\n%s%s", HEADER, GOOD_ROW);
  expect_error("sep_wrong", text, AEV_ERR_PARSE, 2, NULL,
               "its separator is the one the \"sep=\" line above names");
  /* "sep=" with no usable separator is no sep= line */
  expect_error("sep_quote", "sep=\"\n", AEV_ERR_PARSE, 1, NULL, "no header");
}

/* A text too long for its field is quoted in the message cut at a whole
 * UTF-8 character, and its length is given in bytes. */
static void test_error_long_text_utf8(void **state) {
  (void)state;
  char model[400] = "x";
  for (int i = 0; i < 150; i++)
    strcat(model, "\xC3\xA9"); /* e acute: 301 bytes, 151 characters */
  char text[2048];
  row_with(text, sizeof text, 1, model);
  char path[512];
  aev_epa_row *rows = NULL;
  size_t n = 0;
  aev_error err = {0};
  assert_int_equal(
      load_text("long_utf8", text, &rows, &n, &err, path, sizeof path),
      AEV_ERR_RANGE);
  assert_contains(err.message, "has 301 bytes");
  assert_true(valid_utf8(err.message));
  /* the cut: 'x' and 19 whole characters (39 bytes), then "..." */
  assert_contains(err.message, "\xC3\xA9...'");
}

static void test_error_duplicate_column(void **state) {
  (void)state;
  char text[1024];
  snprintf(text, sizeof text, "%.*s,etw_lb\n", (int)strlen(HEADER) - 1, HEADER);
  expect_error("duplicate", text, AEV_ERR_PARSE, 1, "etw_lb", "twice");
}

static void test_error_not_a_number(void **state) {
  (void)state;
  char text[1024];
  row_with(text, sizeof text, 6, "abc");
  expect_error("nan_text", text, AEV_ERR_PARSE, 2, "etw_lb",
               "column 'etw_lb': 'abc' is not a number");
  row_with(text, sizeof text, 7, "31.4 lbf");
  expect_error("trailing", text, AEV_ERR_PARSE, 2, "target_a_lbf",
               "'31.4 lbf' is not a number");
  row_with(text, sizeof text, 12, "inf");
  expect_error("inf", text, AEV_ERR_PARSE, 2, "udds_wh_per_mi_ac",
               "'inf' is not a finite number");
  row_with(text, sizeof text, 9, "nan");
  expect_error("nan", text, AEV_ERR_PARSE, 2, "target_c_lbf_per_mph2",
               "not a finite number");
  row_with(text, sizeof text, 3, "1.5");
  expect_error("config", text, AEV_ERR_PARSE, 2, "config", "not an integer");
}

static void test_error_empty_value(void **state) {
  (void)state;
  char text[1024];
  row_with(text, sizeof text, 6, "");
  expect_error("empty_etw", text, AEV_ERR_MISSING, 2, "etw_lb",
               "a value is required");
  /* config is optional: an empty cell reads 0, like a missing column */
  row_with(text, sizeof text, 3, "  ");
  size_t n = 0;
  aev_epa_row *rows = load_ok("empty_config", text, &n);
  assert_int_equal(n, 1);
  assert_int_equal(rows[0].config, 0);
  aev_epa_free(&rows);
}

static void test_error_range(void **state) {
  (void)state;
  char text[1024];
  row_with(text, sizeof text, 6, "0");
  expect_error("etw_zero", text, AEV_ERR_RANGE, 2, "etw_lb", "must be > 0");
  row_with(text, sizeof text, 5, "-266");
  expect_error("hp_negative", text, AEV_ERR_RANGE, 2, "rated_hp",
               "must be > 0");
  row_with(text, sizeof text, 7, "-1");
  expect_error("a_negative", text, AEV_ERR_RANGE, 2, "target_a_lbf",
               "must be >= 0");
  row_with(text, sizeof text, 9, "-0.02");
  expect_error("c_negative", text, AEV_ERR_RANGE, 2, "target_c_lbf_per_mph2",
               "must be >= 0");
  row_with(text, sizeof text, 11, "0");
  expect_error("mpge_zero", text, AEV_ERR_RANGE, 2, "hwfet_mpge_unadj",
               "must be > 0");
  row_with(text, sizeof text, 3, "-1");
  expect_error("config_negative", text, AEV_ERR_RANGE, 2, "config", NULL);
  /* B < 0 is fine while the road load stays positive... */
  row_with(text, sizeof text, 8, "-0.5");
  size_t n;
  aev_epa_row *rows = load_ok("b_negative", text, &n);
  assert_rel(rows[0].b_lbf_per_mph, -0.5, 1e-15);
  aev_epa_free(&rows);
  /* ...but not when it makes the force negative: 31.43 - 2 v + 0.02152 v^2
   * is negative around 46 mph. */
  row_with(text, sizeof text, 8, "-2");
  expect_error("road_load", text, AEV_ERR_RANGE, 2, NULL,
               "road load 31.43 + -2 v + 0.02152 v^2 lbf is not positive");
  /* a text longer than its field */
  char longname[300];
  memset(longname, 'm', 200);
  longname[200] = '\0';
  row_with(text, sizeof text, 1, longname);
  expect_error("long_model", text, AEV_ERR_RANGE, 2, "model",
               "more than the 127 allowed");
}

static void test_error_field_count(void **state) {
  (void)state;
  char text[1024];
  /* a make with a comma, not quoted */
  snprintf(text, sizeof text,
           "%s%sLucid USA, Inc,Lucid Air Dream P,2022111,0,AWD,1111,5500,"
           "34.190,0.13310,0.014440,155.4,152.6,216.9,220.9\n",
           HEADER, GOOD_ROW);
  expect_error("fields_more", text, AEV_ERR_PARSE, 3, NULL,
               "15 fields, but the header (line 1) has 14");
  snprintf(text, sizeof text, "%sFord,Mach-E\n", HEADER);
  expect_error("fields_fewer", text, AEV_ERR_PARSE, 2, NULL, "2 fields");
  /* a row short of required fields, even if the rest are optional */
  snprintf(text, sizeof text, "%sFord,Mach-E RWD,MMA30159,0,RWD,266,4750\n",
           HEADER);
  expect_error("fields_short_required", text, AEV_ERR_PARSE, 2, NULL,
               "7 fields, but the header (line 1) has 14");
}

/* A quoted cell with line breaks (RFC 4180): the record spans lines and is
 * named by its first; the rows after it keep their own line numbers. */
static void test_load_multiline_cell(void **state) {
  (void)state;
  char text[2048];
  snprintf(text, sizeof text,
           "make,model,note,test_vehicle_id,config,drive,rated_hp,etw_lb,"
           "target_a_lbf,target_b_lbf_per_mph,target_c_lbf_per_mph2\r\n"
           "Ford,\"Mach-E\r\nRWD\",\"tested twice\r\n\r\n(see \"\"B\"\")\","
           "MMA30159,0,RWD,266,4750,31.43,0.1279,0.02152\r\n"
           "Ford,Mach-E 19\" wheels,,MMA30160,1,RWD,266,4750,31.43,0.1279,"
           "0.02152\r\n");
  size_t n = 0;
  aev_epa_row *rows = load_ok("multiline", text, &n);
  assert_int_equal(n, 2);
  assert_int_equal(rows[0].line, 2);
  assert_string_equal(rows[0].model, "Mach-E RWD"); /* the break: a space */
  assert_float_equal(rows[0].c_lbf_per_mph2, 0.02152, 0.0);
  assert_int_equal(rows[1].line, 6);
  /* a quote inside an unquoted cell is a character, not a quote */
  assert_string_equal(rows[1].model, "Mach-E 19\" wheels");
  aev_epa_free(&rows);
}

/* What exporters do to a row's ends: trailing empty cells trimmed (the
 * results of a car not tested) or added (",,," up to a wider sheet). */
static void test_load_ragged_rows(void **state) {
  (void)state;
  char text[1024];
  snprintf(text, sizeof text,
           "%sFord,Mach-E RWD,MMA30159,0,RWD,266,4750,31.43,0.1279,0.02152\n"
           "Ford,Mach-E RWD,MMA30159,1,RWD,266,4750,31.43,0.1279,0.02152,"
           "157.4,136.9,214.1,246.2,,,\n",
           HEADER);
  size_t n = 0;
  aev_epa_row *rows = load_ok("ragged", text, &n);
  assert_int_equal(n, 2);
  assert_float_equal(rows[0].c_lbf_per_mph2, 0.02152, 0.0);
  assert_true(isnan(rows[0].udds_mpge) && isnan(rows[0].hwfet_wh_per_mi));
  assert_int_equal(rows[1].config, 1);
  assert_float_equal(rows[1].hwfet_wh_per_mi, 246.2, 0.0);
  aev_epa_free(&rows);
}

static void test_error_quotes(void **state) {
  (void)state;
  char text[1024];
  /* a quote left open to the end of the file */
  snprintf(text, sizeof text,
           "%s%s\"Lucid USA, Inc,Lucid Air,2022111,0,AWD,1111,5500,34.19,"
           "0.1331,0.01444,155.4,152.6,216.9,220.9\n",
           HEADER, GOOD_ROW);
  expect_error("unterminated", text, AEV_ERR_PARSE, 3, "make",
               "unterminated quote: a field that starts with '\"' must end "
               "with '\"', and the file ends inside it");
  /* a stray quote that the next line's first quote closes: named by the
   * line it opens on */
  snprintf(text, sizeof text,
           "%s\"Lucid USA, Inc,Lucid Air,2022111,0,AWD,1111,5500,34.19,0.1331,"
           "0.01444,155.4,152.6,216.9,220.9\n%s",
           HEADER, GOOD_ROW);
  expect_error("stray_quote", text, AEV_ERR_PARSE, 2, "make",
               "after the closing quote");
  /* a stray quote never closed stops after 100 lines, not at the end */
  char *big = malloc(100 * sizeof GOOD_ROW + 2048);
  assert_non_null(big);
  int len = snprintf(big, 2048, "%s\"Lucid,", HEADER);
  for (int i = 0; i < 110; i++)
    len += snprintf(big + len, sizeof GOOD_ROW + 8, "x,%d\n", i);
  expect_error("stray_open", big, AEV_ERR_PARSE, 2, NULL,
               "a quoted field that starts on this line is still open 100 "
               "lines later");
  free(big);
  snprintf(text, sizeof text,
           "%s\"Lucid\" USA,Lucid Air,2022111,0,AWD,1111,5500,34.19,0.1331,"
           "0.01444,155.4,152.6,216.9,220.9\n",
           HEADER);
  expect_error("after_quote", text, AEV_ERR_PARSE, 2, NULL,
               "after the closing quote");
}

/* ---- the detector on crafted rows ---- */

/* A Mach-E-like car: the bands are UDDS 131-506 Wh/mi, HWFET 173-362. */
static const aev_cycle_wheel_energy CAR_U = {250.0, 130.0, 0.0};
static const aev_cycle_wheel_energy CAR_H = {215.0, 29.0, 0.0};

static aev_epa_row crafted(double udds_mpge, double hwfet_mpge, double udds_wh,
                           double hwfet_wh) {
  aev_epa_row r = {0};
  r.line = 2;
  snprintf(r.make, sizeof r.make, "Test");
  r.rated_hp = 266;
  r.etw_lb = 4750;
  r.udds_mpge = udds_mpge;
  r.hwfet_mpge = hwfet_mpge;
  r.udds_wh_per_mi = udds_wh;
  r.hwfet_wh_per_mi = hwfet_wh;
  return r;
}

static int check(const aev_epa_row *r, const aev_cycle_wheel_energy *u,
                 const aev_cycle_wheel_energy *h, char *reason, size_t size) {
  const int flags = aev_epa_check(r, u, h, reason, size);
  printf("    flags %d: %s\n", flags, reason);
  return flags;
}

static void test_check_clean(void **state) {
  (void)state;
  char reason[1024] = "x";
  aev_epa_row r = crafted(157.4, 136.9, 214.1, 246.2);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason), 0);
  assert_string_equal(reason, "");
  /* empty results are not errors */
  r = crafted(NAN, 136.9, NAN, NAN);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason), 0);
  r = crafted(NAN, NAN, NAN, NAN);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason), 0);
  /* without wheel energies only the unit checks run */
  r = crafted(157.4, 136.9, 214.1, 246.2);
  assert_int_equal(check(&r, NULL, NULL, reason, sizeof reason), 0);
}

static void test_check_kwh_per_100mi(void **state) {
  (void)state;
  char reason[1024];
  /* the MPGe column holds kWh/100 mi, the Wh/mi is right */
  aev_epa_row r = crafted(21.4, 136.9, 214.1, 246.2);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE);
  assert_contains(reason, "UDDS");
  assert_contains(reason, "kWh/100 mi");
  assert_contains(reason, "157.4");
  assert_int_equal(check(&r, NULL, NULL, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE);
  /* both figures derived from a kWh/100 mi "MPGe" (the training file's
   * kind): 21.4 x 1575.0 = 33,705 */
  r = crafted(21.4, 24.6, 1575.0, 1370.1);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE | AEV_EPA_UDDS_WH | AEV_EPA_HWFET_MPGE |
                       AEV_EPA_HWFET_WH);
  assert_contains(reason, "UDDS: 21.4 \"MPGe\" is below 50");
  assert_contains(
      reason, "HWFET: 24.6 \"MPGe\" is below 50, which no BEV is "
              "known to be and this car cannot be: it would mean 1370 Wh/mi");
  assert_contains(reason, "it looks like kWh/100 mi");
  assert_contains(reason, "214 Wh/mi");
  assert_true(strstr(reason, "typing error") == NULL);
}

/* "MPGe" below 50 on heavy vehicles. Kept when the car's road load allows
 * it as MPGe and rules out the kWh/100 mi reading; flagged as undecidable
 * (and not re-read) when both fit; flagged as before when the road load
 * rules it out as MPGe. Bands: TRUCK UDDS 252-924, HWFET 335-687 Wh/mi;
 * HEAVY HWFET 587-1132 Wh/mi. */
static void test_check_heavy_low_mpge(void **state) {
  (void)state;
  static const aev_cycle_wheel_energy TRUCK_U = {480.0, 250.0, 0.0};
  static const aev_cycle_wheel_energy TRUCK_H = {420.0, 60.0, 0.0};
  static const aev_cycle_wheel_energy HEAVY_U = {600.0, 250.0, 0.0};
  static const aev_cycle_wheel_energy HEAVY_H = {700.0, 60.0, 0.0};
  char reason[1024];
  double likely[2];
  /* 45 MPGe is 749 Wh/mi, which HEAVY allows; 450 Wh/mi it does not */
  aev_epa_row r = crafted(60.0, 45.0, 561.8, 749.0);
  assert_int_equal(check(&r, &HEAVY_U, &HEAVY_H, reason, sizeof reason), 0);
  /* UDDS 49 MPGe: 688 and 490 Wh/mi both fit TRUCK */
  r = crafted(49.0, 52.0, 687.9, 648.2);
  assert_int_equal(check(&r, &TRUCK_U, &TRUCK_H, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE | AEV_EPA_UDDS_WH);
  assert_contains(reason, "UDDS: 49.0 \"MPGe\" is below 50, which no BEV is "
                          "known to be");
  assert_contains(reason, "as MPGe it would mean 688 Wh/mi, which this car's "
                          "road load allows");
  assert_contains(reason, "the two readings cannot be told apart");
  assert_true(strstr(reason, "re-derive") == NULL);
  assert_int_equal(aev_epa_check_reread(&r, &TRUCK_U, &TRUCK_H, reason,
                                        sizeof reason, likely),
                   AEV_EPA_UDDS_MPGE | AEV_EPA_UDDS_WH);
  assert_true(isnan(likely[0]) && isnan(likely[1]));
  /* HWFET 45 MPGe is 749 Wh/mi, above what TRUCK allows: kWh/100 mi */
  r = crafted(52.0, 45.0, 648.2, 749.0);
  assert_int_equal(check(&r, &TRUCK_U, &TRUCK_H, reason, sizeof reason),
                   AEV_EPA_HWFET_MPGE | AEV_EPA_HWFET_WH);
  assert_contains(reason, "HWFET: 45.0 \"MPGe\" is below 50");
  assert_contains(reason, "this car cannot be: it would mean 749 Wh/mi");
  assert_true(strstr(reason, "UDDS:") == NULL);
  /* without wheel energies the physics cannot vouch for it: flagged */
  r = crafted(60.0, 45.0, 561.8, 749.0);
  assert_int_equal(check(&r, NULL, NULL, reason, sizeof reason),
                   AEV_EPA_HWFET_MPGE | AEV_EPA_HWFET_WH);
}

/* The kWh/100 mi reading as numbers (aev_epa_check_reread), where the
 * reason says "re-derive MPGe and Wh/mi from it", and nowhere else. */
static void test_check_reread(void **state) {
  (void)state;
  char reason[1024];
  double likely[2] = {0.0, 0.0};
  aev_epa_row r = crafted(21.4, 24.6, 1575.0, 1370.1);
  assert_int_equal(
      aev_epa_check_reread(&r, &CAR_U, &CAR_H, reason, sizeof reason, likely),
      15);
  assert_rel(likely[0], 214.0, 1e-12);
  assert_rel(likely[1], 246.0, 1e-12);
  /* the same verdict and reason as aev_epa_check, and NULL is accepted */
  char plain[1024];
  assert_int_equal(aev_epa_check(&r, &CAR_U, &CAR_H, plain, sizeof plain), 15);
  assert_string_equal(plain, reason);
  assert_int_equal(
      aev_epa_check_reread(&r, &CAR_U, &CAR_H, reason, sizeof reason, NULL),
      15);
  /* a clean row, and a low "MPGe" that fits no reading: none */
  r = crafted(157.4, 136.9, 214.1, 246.2);
  assert_int_equal(
      aev_epa_check_reread(&r, &CAR_U, &CAR_H, reason, sizeof reason, likely),
      0);
  assert_true(isnan(likely[0]) && isnan(likely[1]));
  r = crafted(157.4, 3.0, 214.1, 11235.0); /* 30 Wh/mi: below the band */
  assert_true(aev_epa_check_reread(&r, &CAR_U, &CAR_H, reason, sizeof reason,
                                   likely) > 0);
  assert_true(isnan(likely[1]));
  /* without wheel energies nothing can be confirmed */
  r = crafted(21.4, 24.6, 1575.0, 1370.1);
  assert_int_equal(
      aev_epa_check_reread(&r, NULL, NULL, reason, sizeof reason, likely), 15);
  assert_true(isnan(likely[0]) && isnan(likely[1]));
}

/* A rating below the cycle's peak power at the wheels. */
static void test_check_rated_power(void **state) {
  (void)state;
  char reason[1024];
  aev_cycle_wheel_energy u = CAR_U, h = CAR_H;
  u.peak_w = 40000.0;
  h.peak_w = 35000.0;
  aev_epa_row r = crafted(157.4, 136.9, 214.1, 246.2);
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason), 0);
  r.rated_hp = 37.0; /* 27.6 kW */
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason), AEV_EPA_RATED_HP);
  assert_contains(reason, "rated_hp: 37 hp (27.6 kW) is less than the 40.0 kW");
  assert_contains(reason, "UDDS needs at its hardest point");
  assert_contains(reason, "check the source");
  /* just enough for UDDS */
  r.rated_hp = 40000.0 / 745.69987158227 + 0.01;
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason), 0);
  /* HWFET alone */
  h.peak_w = 60000.0;
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason), AEV_EPA_RATED_HP);
  assert_contains(reason, "HWFET needs");
  /* an unknown peak (0) is not checked */
  u.peak_w = h.peak_w = 0.0;
  r.rated_hp = 1.0;
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason), 0);
  /* with other errors, both are reported */
  u.peak_w = 40000.0;
  r = crafted(21.4, 24.6, 1575.0, 1370.1);
  r.rated_hp = 37.0;
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason),
                   15 | AEV_EPA_RATED_HP);
  assert_contains(reason, "kWh/100 mi");
  assert_contains(reason, "rated_hp: 37 hp");
}

static void test_check_inconsistent(void **state) {
  (void)state;
  char reason[1024];
  /* a Wh/mi typed with a digit too many: the MPGe fits, the Wh/mi cannot */
  aev_epa_row r = crafted(157.4, 136.9, 2141.0, 246.2);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_UDDS_WH);
  assert_contains(reason, "not 33,705");
  assert_contains(reason, "the Wh/mi is wrong");
  /* an MPGe typo (57.4 for 157.4): 587 Wh/mi is too much for this car */
  r = crafted(57.4, 136.9, 214.1, 246.2);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE);
  assert_contains(reason, "the MPGe is wrong, as it means 587.2 Wh/mi");
  /* both fit the band, and the other cycle accepts both: both reported */
  r = crafted(130.0, 136.9, 214.1, 246.2);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE | AEV_EPA_UDDS_WH);
  assert_contains(reason, "one of them is wrong, and each fits");
  assert_contains(reason, "check both against the source");
  /* both fit the band, but only the Wh/mi fits the HWFET figure: the MPGe
   * (400 Wh/mi, ratio 2.22 > 1.81) is the wrong one */
  r = crafted(84.3, 187.3, 214.1, 180.0);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE);
  assert_contains(reason, "only the Wh/mi fits, so the MPGe");
  /* neither fits the band (60 MPGe is 561.8 Wh/mi, above 506; 125 Wh/mi is
   * below 131): both stay flagged even though 125 Wh/mi would fit the
   * HWFET figure's ratio (found by review: the ratio cleared one) */
  r = crafted(60.0, 136.9, 125.0, 246.2);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE | AEV_EPA_UDDS_WH);
  assert_contains(reason, "one of them is wrong, and neither fits");
  assert_null(strstr(reason, "only the"));
  r = crafted(130.0, 136.9, 214.1, 246.2);
  /* without the physics nothing can tell which */
  assert_int_equal(check(&r, NULL, NULL, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE | AEV_EPA_UDDS_WH);
}

static void test_check_label_adjusted(void **state) {
  (void)state;
  char reason[1024];
  /* An e-tron GT-like car (wheel energy from its road load): unadjusted
   * 113.1 / 116.3 MPGe, 298.0 / 289.8 Wh/mi; on the label x 0.7 in MPGe.
   * On HWFET 289.8 / 0.7 = 414 Wh/mi needs a drive below 0.63 wall to
   * wheel; on UDDS 425.7 stays possible. */
  const aev_cycle_wheel_energy u = {284.9, 147.7, 0.0}, h = {231.6, 34.9, 0.0};
  aev_epa_row r = crafted(113.1, 116.3, 298.0, 289.8);
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason), 0);
  r = crafted(0.7 * 113.1, 0.7 * 116.3, 298.0 / 0.7, 289.8 / 0.7);
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason),
                   AEV_EPA_HWFET_MPGE | AEV_EPA_HWFET_WH);
  assert_contains(reason, "HWFET: 414.0 Wh/mi");
  assert_contains(reason, "looks label-adjusted");
  assert_contains(reason, "289.8 Wh/mi");
  assert_contains(reason, "The UDDS figures are likely adjusted too");
  /* Only the MPGe adjusted: the product is 0.7 x 33,705. */
  r = crafted(0.7 * 113.1, 116.3, 298.0, 289.8);
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason), AEV_EPA_UDDS_MPGE);
  assert_contains(reason, "the MPGe looks label-adjusted");
  /* Only the Wh/mi adjusted. */
  r = crafted(113.1, 116.3, 298.0 / 0.7, 289.8);
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason), AEV_EPA_UDDS_WH);
  assert_contains(reason, "the Wh/mi looks label-adjusted");
  /* The limit of a physical test: a car with a modest drive efficiency
   * stays possible after / 0.7 (Mach-E RWD: 246.2 / 0.7 = 352 Wh/mi on
   * HWFET, under its 362 ceiling), so it is not flagged. */
  r = crafted(0.7 * 157.4, 0.7 * 136.9, 214.1 / 0.7, 246.2 / 0.7);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason), 0);
}

static void test_check_impossibly_low(void **state) {
  (void)state;
  char reason[1024];
  /* 100 Wh/mi on UDDS: the road load alone needs 0.9 x (250 - 0.8 x 130) */
  aev_epa_row r = crafted(337.1, 136.9, 100.0, 246.2);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE | AEV_EPA_UDDS_WH);
  assert_contains(reason, "UDDS: 100.0 Wh/mi is below the 131 Wh/mi");
  assert_contains(reason, "impossible");
  /* from the MPGe alone */
  r = crafted(NAN, 250.0, NAN, NAN);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_HWFET_MPGE);
}

static void test_check_far_too_high(void **state) {
  (void)state;
  char reason[1024];
  aev_epa_row r = crafted(157.4, 60.0, 214.1, 561.8);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_HWFET_MPGE | AEV_EPA_HWFET_WH);
  assert_contains(reason, "too high to be a label-adjusted value");
}

static void test_check_ratio(void **state) {
  (void)state;
  char reason[1024];
  /* each possible alone, not together: the drive that spends 480 Wh/mi on
   * UDDS cannot do HWFET on 180 (ratio 2.67, this car allows 0.62-1.81) */
  aev_epa_row r = crafted(70.2, 187.3, 480.0, 180.0);
  assert_int_equal(check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE | AEV_EPA_UDDS_WH | AEV_EPA_HWFET_MPGE |
                       AEV_EPA_HWFET_WH);
  assert_contains(reason, "contradict each other");
  assert_contains(reason, "0.62-1.81");
  /* a "MPGe" of 38.1 with Wh/mi derived from it (EQS 450+ in the training
   * file): as kWh/100 mi 381 Wh/mi fits HWFET alone, not with UDDS */
  const aev_cycle_wheel_energy u = {300.8, 164.7, 0.0}, h = {229.2, 40.5, 0.0};
  r = crafted(138.0, 38.1, 244.2, 884.6);
  assert_int_equal(check(&r, &u, &h, reason, sizeof reason),
                   AEV_EPA_HWFET_MPGE | AEV_EPA_HWFET_WH);
  assert_contains(reason, "fits this cycle alone (177-385 Wh/mi) but not "
                          "the UDDS figure (244.2 Wh/mi)");
  assert_contains(reason, "typing error");
}

static void test_check_arguments(void **state) {
  (void)state;
  char reason[16];
  aev_epa_row r = crafted(157.4, 136.9, 214.1, 246.2);
  const aev_cycle_wheel_energy bad = {NAN, 1.0, 0.0}, zero = {0.0, 0.0, 0.0};
  assert_int_equal(aev_epa_check(NULL, &CAR_U, &CAR_H, reason, sizeof reason),
                   -1);
  assert_int_equal(aev_epa_check(&r, &bad, &CAR_H, reason, sizeof reason), -1);
  assert_int_equal(aev_epa_check(&r, &CAR_U, &zero, reason, sizeof reason), -1);
  assert_int_equal(aev_epa_check(&r, &CAR_U, &CAR_H, NULL, 0), 0);
  /* a short buffer is cut and terminated */
  r = crafted(21.4, 136.9, 214.1, 246.2);
  assert_int_equal(aev_epa_check(&r, &CAR_U, &CAR_H, reason, sizeof reason),
                   AEV_EPA_UDDS_MPGE);
  assert_int_equal(strlen(reason), sizeof reason - 1);
}

/* ---- the detector on the training file ---- */

static void test_check_training(void **state) {
  (void)state;
  aev_epa_row *rows = NULL;
  size_t n = 0;
  aev_error err = {0};
  if (aev_epa_load(TRAIN_CSV, &rows, &n, &err) != AEV_OK) {
    print_error("%s\n", err.message);
    fail();
  }
  aev_cycle *udds = builtin("udds"), *hwfet = builtin("hwfet");
  /* The rows whose "MPGe" are kWh/100 mi (17-30, Wh/mi = 33,705 / them) and
   * the EQS 450+ with 38.1 HWFET "MPGe". */
  static const int want[] = {33, 36, 37, 38, 39, 40, 41,
                             42, 43, 44, 45, 46, 48};
  const size_t nwant = sizeof want / sizeof *want;
  size_t flagged = 0;
  for (size_t i = 0; i < n; i++) {
    const aev_cycle_wheel_energy u = wheel_energy(udds, &rows[i]);
    const aev_cycle_wheel_energy h = wheel_energy(hwfet, &rows[i]);
    char reason[2048];
    const int flags = aev_epa_check(&rows[i], &u, &h, reason, sizeof reason);
    assert_true(flags >= 0);
    int expected = 0;
    for (size_t k = 0; k < nwant; k++)
      expected = expected || want[k] == rows[i].line;
    if (flags != 0) {
      printf("    line %d %s %s (config %d): flags %d: %s\n", rows[i].line,
             rows[i].make, rows[i].model, rows[i].config, flags, reason);
      flagged++;
    }
    if ((flags != 0) != expected) {
      print_error("line %d %s: flags %d, expected %s\n", rows[i].line,
                  rows[i].model, flags, expected ? "flagged" : "clean");
      fail();
    }
    if (rows[i].line == 48)
      assert_int_equal(flags, AEV_EPA_HWFET_MPGE | AEV_EPA_HWFET_WH);
    else if (rows[i].line == 37 || rows[i].line == 46)
      /* the Kona and Niro rows also say 37 and 38 hp (both have 201 hp,
       * 150 kW), too little to drive UDDS */
      assert_int_equal(flags, 15 | AEV_EPA_RATED_HP);
    else if (expected)
      assert_int_equal(flags, 15);
  }
  assert_int_equal(flagged, nwant);
  aev_cycle_free(&udds);
  aev_cycle_free(&hwfet);
  aev_epa_free(&rows);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_units),
      cmocka_unit_test(test_road_load_si),
      cmocka_unit_test(test_wheel_energy_by_hand),
      cmocka_unit_test(test_load_training),
      cmocka_unit_test(test_load_layout),
      cmocka_unit_test(test_error_io),
      cmocka_unit_test(test_error_arguments),
      cmocka_unit_test(test_error_empty),
      cmocka_unit_test(test_error_not_csv),
      cmocka_unit_test(test_error_missing_column),
      cmocka_unit_test(test_optional_columns),
      cmocka_unit_test(test_load_spreadsheet_forms),
      cmocka_unit_test(test_load_ragged_rows),
      cmocka_unit_test(test_load_multiline_cell),
      cmocka_unit_test(test_error_long_text_utf8),
      cmocka_unit_test(test_error_duplicate_column),
      cmocka_unit_test(test_error_not_a_number),
      cmocka_unit_test(test_error_empty_value),
      cmocka_unit_test(test_error_range),
      cmocka_unit_test(test_error_field_count),
      cmocka_unit_test(test_error_quotes),
      cmocka_unit_test(test_check_clean),
      cmocka_unit_test(test_check_kwh_per_100mi),
      cmocka_unit_test(test_check_heavy_low_mpge),
      cmocka_unit_test(test_check_reread),
      cmocka_unit_test(test_check_rated_power),
      cmocka_unit_test(test_check_inconsistent),
      cmocka_unit_test(test_check_label_adjusted),
      cmocka_unit_test(test_check_impossibly_low),
      cmocka_unit_test(test_check_far_too_high),
      cmocka_unit_test(test_check_ratio),
      cmocka_unit_test(test_check_arguments),
      cmocka_unit_test(test_check_training),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
