/* test_vehicle.c - vehicle XML files: every field and default of a good file,
 * the efficiency map and OCV table, one test per input error (status, and a
 * message naming file, line, element and attribute), the line reported for
 * a start tag spread over several lines, aev_vehicle_validate on structs
 * built in code, aev_vehicle_set, and the coast-down <road_load>, the
 * motor's <loss_model> and the <charger>, with their errors.
 *
 * Most documents are the seven-line BASE below with one line replaced or one
 * inserted, so that each test knows the line its error is on. */
#define _POSIX_C_SOURCE 200809L /* mkdir, rmdir (deep_dir.h) */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
/* cmocka.h needs the four headers above first. */
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "aev/vehicle.h"
#include "deep_dir.h"

#ifndef AEV_TEST_TMPDIR
#define AEV_TEST_TMPDIR "/tmp"
#endif

#define PI 3.14159265358979323846
#define RPM (PI / 30.0)

/* Parenthesised pieces are single lines split for width. */
static const char *const BASE[] = {
    /* 1 */ "<aev-vehicle id=\"test-car\">",
    /* 2 */
    ("  <body mass_kg=\"1549\" wheel_radius_m=\"0.284\" "
     "frontal_area_m2=\"1.87\""
     " drag_coefficient=\"0.42\" rolling_f0=\"0.021\" rolling_f1=\"0\""
     " rolling_f4=\"0\"/>"),
    /* 3 */ "  <transmission gear_ratio=\"4.5\" efficiency=\"0.9\"/>",
    /* 4 */
    ("  <motor max_torque_nm=\"230\" rated_torque_nm=\"95.5\""
     " max_power_w=\"75000\" rated_power_w=\"30000\" rated_speed_rpm=\"3000\""
     " max_speed_rpm=\"8000\" efficiency=\"0.9\"/>"),
    /* 5 */
    ("  <battery capacity_ah=\"216\" nominal_voltage_v=\"360\""
     " internal_resistance_ohm=\"0\" soc_initial=\"0.9\" soc_min=\"0.1\"/>"),
    /* 6 */ "  <brakes max_friction_force_n=\"800\" regen_efficiency=\"0.5\"/>",
    /* 7 */ "</aev-vehicle>",
};
#define BASE_LINES ((int)(sizeof BASE / sizeof BASE[0]))

/* Line 4 of BASE as an opening tag, for a motor with an efficiency map
 * (which replaces its efficiency attribute). */
#define MOTOR_OPEN                                                             \
  "  <motor max_torque_nm=\"230\" rated_torque_nm=\"95.5\""                    \
  " max_power_w=\"75000\" rated_power_w=\"30000\" rated_speed_rpm=\"3000\""    \
  " max_speed_rpm=\"8000\">\n"
/* Line 5 of BASE as an opening tag, for a battery with an OCV table. */
#define BATTERY_OPEN                                                           \
  "  <battery capacity_ah=\"216\" nominal_voltage_v=\"360\""                   \
  " internal_resistance_ohm=\"0\" soc_initial=\"0.9\" soc_min=\"0.1\">\n"

/* ---- helpers --------------------------------------------------------------
 */

/* BASE with line `line` replaced by text (insert == 0) or with text added as
 * new lines after it (insert == 1). text may span several lines. */
static void build(char *buf, size_t size, int line, const char *text,
                  int insert) {
  size_t n = 0;
  int i;
  buf[0] = '\0';
  for (i = 1; i <= BASE_LINES; i++) {
    const char *own = (i == line && !insert) ? text : BASE[i - 1];
    n += (size_t)snprintf(buf + n, size - n, "%s\n", own);
    if (i == line && insert)
      n += (size_t)snprintf(buf + n, size - n, "%s\n", text);
    assert_true(n < size);
  }
}

static aev_status load_replaced(int line, const char *text, aev_vehicle *v,
                                aev_error *err) {
  char xml[8192];
  build(xml, sizeof xml, line, text, 0);
  return aev_vehicle_load_string(xml, "t.xml", v, err);
}

static aev_status load_inserted(int after, const char *text, aev_vehicle *v,
                                aev_error *err) {
  char xml[8192];
  build(xml, sizeof xml, after, text, 1);
  return aev_vehicle_load_string(xml, "t.xml", v, err);
}

static void expect_error_(aev_status got, aev_status want, const aev_error *err,
                          const char *const *parts, const char *file,
                          int line) {
  if (got != want) {
    print_error("%s:%d: status %s, expected %s; message: %s\n", file, line,
                aev_status_name(got), aev_status_name(want),
                got == AEV_OK ? "(none)" : err->message);
    _fail(file, line);
  }
  if (err->status != want) {
    print_error("%s:%d: err.status %s, expected %s\n", file, line,
                aev_status_name(err->status), aev_status_name(want));
    _fail(file, line);
  }
  for (; *parts; parts++)
    if (!strstr(err->message, *parts)) {
      print_error("%s:%d: message \"%s\" lacks \"%s\"\n", file, line,
                  err->message, *parts);
      _fail(file, line);
    }
}
/* Checks the status and that the message contains every given string. */
#define expect_error(got, want, err, ...)                                      \
  expect_error_((got), (want), (err),                                          \
                (const char *const[]){__VA_ARGS__, NULL}, __FILE__, __LINE__)

static void near_(double got, double want, const char *what, const char *file,
                  int line) {
  if (fabs(got - want) <= 1e-12 * fmax(1.0, fabs(want))) return;
  print_error("%s:%d: %s = %.17g, expected %.17g\n", file, line, what, got,
              want);
  _fail(file, line);
}
#define assert_near(got, want) near_((got), (want), #got, __FILE__, __LINE__)

static void assert_ok_(aev_status st, const aev_error *err, const char *file,
                       int line) {
  if (st == AEV_OK) return;
  print_error("%s:%d: %s: %s\n", file, line, aev_status_name(st), err->message);
  _fail(file, line);
}
#define assert_ok(st, err) assert_ok_((st), (err), __FILE__, __LINE__)

/* ---- good files ------------------------------------------------------------
 */

static void test_base_fields_and_defaults(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  assert_ok(load_replaced(0, NULL, &v, &err), &err);
  assert_string_equal(v.id, "test-car");

  assert_near(v.pt.body.mass_kg, 1549);
  assert_near(v.pt.body.wheel_radius_m, 0.284);
  assert_near(v.pt.body.frontal_area_m2, 1.87);
  assert_near(v.pt.body.drag_coefficient, 0.42);
  assert_near(v.pt.body.rolling_f0, 0.021);
  assert_near(v.pt.body.rolling_f1, 0);
  assert_near(v.pt.body.rolling_f4, 0);
  assert_near(v.pt.body.air_density_kg_m3, 1.2255);
  assert_near(v.pt.body.rotating_mass_factor, 1.0);
  assert_near(v.pt.body.gravity_mps2, 9.80665);

  assert_near(v.pt.transmission.gear_ratio, 4.5);
  assert_near(v.pt.transmission.efficiency, 0.9);

  assert_near(v.pt.motor.max_torque_nm, 230);
  assert_near(v.pt.motor.rated_torque_nm, 95.5);
  assert_near(v.pt.motor.max_power_w, 75000);
  assert_near(v.pt.motor.rated_power_w, 30000);
  assert_near(v.pt.motor.rated_speed_radps, 3000 * RPM);
  assert_true(fabs(v.pt.motor.rated_speed_radps - 314.159) < 1e-3);
  assert_near(v.pt.motor.max_speed_radps, 8000 * RPM);
  assert_near(v.pt.motor.efficiency, 0.9);
  assert_near(v.pt.motor.regen_max_torque_nm, 230);
  assert_near(v.pt.motor.regen_max_power_w, 75000);
  assert_int_equal(v.pt.motor.map.n_speed, 0);
  assert_int_equal(v.pt.motor.map.n_torque, 0);

  assert_near(v.pt.battery.capacity_ah, 216);
  assert_near(v.pt.battery.nominal_voltage_v, 360);
  assert_near(v.pt.battery.internal_resistance_ohm, 0);
  assert_near(v.pt.battery.soc_initial, 0.9);
  assert_near(v.pt.battery.soc_min, 0.1);
  assert_near(v.pt.battery.soc_max, 1.0);
  assert_near(v.pt.battery.coulombic_efficiency, 1.0);
  assert_true(isinf(v.pt.battery.max_discharge_current_a) &&
              v.pt.battery.max_discharge_current_a > 0);
  assert_true(isinf(v.pt.battery.max_charge_current_a) &&
              v.pt.battery.max_charge_current_a > 0);
  assert_near(v.pt.battery.min_voltage_v, 0);
  assert_near(v.pt.battery.max_voltage_v, 0);
  assert_int_equal(v.pt.battery.n_ocv, 0);

  assert_near(v.pt.brakes.max_friction_force_n, 800);
  assert_near(v.pt.brakes.regen_efficiency, 0.5);
  assert_int_equal(v.pt.brakes.regen_enabled, 1);
  assert_near(v.pt.brakes.regen_fade_low_mps, 0);
  assert_near(v.pt.brakes.regen_fade_high_mps, 0);
  assert_near(v.pt.brakes.full_pedal_decel_mps2, 3.0);

  assert_near(v.pt.auxiliary_power_w, 0);
  assert_near(v.driver.kp_per_mps, 1.0);
  assert_near(v.driver.ki_per_m, 0.1);
  assert_near(v.driver.ff_pedal_per_mps2, 0);

  assert_ok(aev_vehicle_validate(&v, "base", &err), &err);
}

/* Every optional attribute and element given, none at its default. */
static const char FULL[] =
    "<?xml version=\"1.0\"?>\n"
    "<!-- a comment before the root -->\n"
    "<aev-vehicle id=\"full\">\n"
    "  <body mass_kg=\"1200.5\" wheel_radius_m=\"0.3\" frontal_area_m2=\"2\"\n"
    "        drag_coefficient=\"0.3\" rolling_f0=\"0.01\" "
    "rolling_f1=\"0.002\"\n"
    "        rolling_f4=\"0.0004\" air_density_kg_m3=\"1.2\"\n"
    "        rotating_mass_factor=\"1.05\" gravity_mps2=\"9.81\"/>\n"
    "  <transmission gear_ratio=\"7.9\" efficiency=\"0.97\"/>\n"
    "  <!-- motor -->\n"
    "  <motor max_torque_nm=\"300\" rated_torque_nm=\"150\" "
    "max_power_w=\"1.2e5\"\n"
    "         rated_power_w=\"60000\" rated_speed_rpm=\"4500\"\n"
    "         max_speed_rpm=\" 12000 \" efficiency=\"0.92\"\n"
    "         regen_max_torque_nm=\"200\" regen_max_power_w=\"50000\"/>\n"
    "  <battery capacity_ah=\"60\" nominal_voltage_v=\"400\"\n"
    "           internal_resistance_ohm=\"0.05\" soc_initial=\"0.8\"\n"
    "           soc_min=\"0.2\" soc_max=\"0.95\" "
    "coulombic_efficiency=\"0.98\"\n"
    "           max_discharge_current_a=\"300\" max_charge_current_a=\"120\"\n"
    "           min_voltage_v=\"280\" max_voltage_v=\"420\"/>\n"
    "  <brakes max_friction_force_n=\"5000\" regen_efficiency=\"0.7\"\n"
    "          regen=\"false\" regen_fade_low_mps=\"1\"\n"
    "          regen_fade_high_mps=\"3\" full_pedal_decel_mps2=\"8\"/>\n"
    "  <auxiliary power_w=\"350\"/>\n"
    "  <driver kp_per_mps=\"2\" ki_per_m=\"0.3\" ff_pedal_per_mps2=\"0.1\"/>\n"
    "</aev-vehicle>\n";

static void test_full_optional_values(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  assert_ok(aev_vehicle_load_string(FULL, "full.xml", &v, &err), &err);
  assert_string_equal(v.id, "full");
  assert_near(v.pt.body.mass_kg, 1200.5);
  assert_near(v.pt.body.wheel_radius_m, 0.3);
  assert_near(v.pt.body.frontal_area_m2, 2);
  assert_near(v.pt.body.drag_coefficient, 0.3);
  assert_near(v.pt.body.rolling_f0, 0.01);
  assert_near(v.pt.body.rolling_f1, 0.002);
  assert_near(v.pt.body.rolling_f4, 0.0004);
  assert_near(v.pt.body.air_density_kg_m3, 1.2);
  assert_near(v.pt.body.rotating_mass_factor, 1.05);
  assert_near(v.pt.body.gravity_mps2, 9.81);
  assert_near(v.pt.transmission.gear_ratio, 7.9);
  assert_near(v.pt.transmission.efficiency, 0.97);
  assert_near(v.pt.motor.max_torque_nm, 300);
  assert_near(v.pt.motor.rated_torque_nm, 150);
  assert_near(v.pt.motor.max_power_w, 120000);
  assert_near(v.pt.motor.rated_power_w, 60000);
  assert_near(v.pt.motor.rated_speed_radps, 4500 * RPM);
  assert_near(v.pt.motor.max_speed_radps, 12000 * RPM);
  assert_near(v.pt.motor.efficiency, 0.92);
  assert_near(v.pt.motor.regen_max_torque_nm, 200);
  assert_near(v.pt.motor.regen_max_power_w, 50000);
  assert_near(v.pt.battery.capacity_ah, 60);
  assert_near(v.pt.battery.nominal_voltage_v, 400);
  assert_near(v.pt.battery.internal_resistance_ohm, 0.05);
  assert_near(v.pt.battery.soc_initial, 0.8);
  assert_near(v.pt.battery.soc_min, 0.2);
  assert_near(v.pt.battery.soc_max, 0.95);
  assert_near(v.pt.battery.coulombic_efficiency, 0.98);
  assert_near(v.pt.battery.max_discharge_current_a, 300);
  assert_near(v.pt.battery.max_charge_current_a, 120);
  assert_near(v.pt.battery.min_voltage_v, 280);
  assert_near(v.pt.battery.max_voltage_v, 420);
  assert_near(v.pt.brakes.max_friction_force_n, 5000);
  assert_near(v.pt.brakes.regen_efficiency, 0.7);
  assert_int_equal(v.pt.brakes.regen_enabled, 0);
  assert_near(v.pt.brakes.regen_fade_low_mps, 1);
  assert_near(v.pt.brakes.regen_fade_high_mps, 3);
  assert_near(v.pt.brakes.full_pedal_decel_mps2, 8);
  assert_near(v.pt.auxiliary_power_w, 350);
  assert_near(v.driver.kp_per_mps, 2);
  assert_near(v.driver.ki_per_m, 0.3);
  assert_near(v.driver.ff_pedal_per_mps2, 0.1);
}

static void test_regen_booleans(void **state) {
  static const struct {
    const char *text;
    int want;
  } cases[] = {{"true", 1}, {"1", 1}, {"false", 0}, {"0", 0}, {" true ", 1}};
  char line[200];
  aev_vehicle v;
  aev_error err;
  size_t i;
  (void)state;
  for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    snprintf(line, sizeof line,
             "  <brakes max_friction_force_n=\"800\" regen_efficiency=\"0.5\""
             " regen=\"%s\"/>",
             cases[i].text);
    assert_ok(load_replaced(6, line, &v, &err), &err);
    assert_int_equal(v.pt.brakes.regen_enabled, cases[i].want);
  }
}

static void test_paper_file(void **state) {
  const char *path = AEV_SOURCE_DIR "/vehicles/paper-aev.xml";
  FILE *f = fopen(path, "r");
  aev_vehicle v;
  aev_error err;
  (void)state;
  if (!f) skip();
  fclose(f);
  assert_ok(aev_vehicle_load(path, &v, &err), &err);
  assert_string_equal(v.id, "paper-aev");
  /* Tables 2 and 3 of the paper. */
  assert_near(v.pt.body.mass_kg, 1549);
  assert_near(v.pt.transmission.gear_ratio, 4.5);
  assert_near(v.pt.motor.max_torque_nm, 230);
  assert_near(v.pt.motor.rated_speed_radps, 3000 * RPM);
  assert_near(v.pt.battery.capacity_ah, 216);
  assert_ok(aev_vehicle_validate(&v, path, &err), &err);
}

static void test_efficiency_map(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  assert_ok(load_replaced(4,
                          MOTOR_OPEN
                          "    <efficiency_map speeds_rpm=\"0 2000 4000 8000\""
                          " torques_nm=\"0, 100, 230\">\n"
                          "      <row efficiency=\"0.80 0.85 0.88 0.86\"/>\n"
                          "      <!-- commas work too -->\n"
                          "      <row efficiency=\"0.82,0.90 , 0.93,0.91\"/>\n"
                          "      <row efficiency=\"0.81 0.89 0.92 1\"/>\n"
                          "    </efficiency_map>\n"
                          "  </motor>",
                          &v, &err),
            &err);
  const aev_efficiency_map *m = &v.pt.motor.map;
  assert_int_equal(m->n_speed, 4);
  assert_int_equal(m->n_torque, 3);
  assert_near(m->speed_radps[0], 0);
  assert_near(m->speed_radps[1], 2000 * RPM);
  assert_near(m->speed_radps[2], 4000 * RPM);
  assert_near(m->speed_radps[3], 8000 * RPM);
  assert_near(m->torque_nm[0], 0);
  assert_near(m->torque_nm[1], 100);
  assert_near(m->torque_nm[2], 230);
  assert_near(m->eff[0][0], 0.80);
  assert_near(m->eff[0][3], 0.86);
  assert_near(m->eff[1][1], 0.90);
  assert_near(m->eff[1][2], 0.93);
  assert_near(m->eff[2][0], 0.81);
  assert_near(m->eff[2][3], 1.0);
  assert_near(v.pt.motor.efficiency, 1.0); /* replaced by the map, unused */
}

static void test_ocv_table(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  assert_ok(load_replaced(5,
                          BATTERY_OPEN "    <ocv soc=\"0 0.1 0.5 0.9 1\""
                                       " voltage_v=\"300 330 360 380 400\"/>\n"
                                       "  </battery>",
                          &v, &err),
            &err);
  assert_int_equal(v.pt.battery.n_ocv, 5);
  assert_near(v.pt.battery.ocv_soc[0], 0);
  assert_near(v.pt.battery.ocv_soc[2], 0.5);
  assert_near(v.pt.battery.ocv_soc[4], 1);
  assert_near(v.pt.battery.ocv_v[0], 300);
  assert_near(v.pt.battery.ocv_v[3], 380);
  assert_near(v.pt.battery.ocv_v[4], 400);
}

/* ---- errors: files and XML -------------------------------------------------
 */

static void test_missing_file(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      aev_vehicle_load("/nonexistent/dir/car.xml", &v, &err), AEV_ERR_IO, &err,
      "/nonexistent/dir/car.xml:", "cannot open vehicle file", "No such file");
}

static void test_directory_is_not_a_file(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(aev_vehicle_load(AEV_TEST_TMPDIR, &v, &err), AEV_ERR_IO, &err,
               AEV_TEST_TMPDIR ":", "vehicle file");
}

/* The path, not a made-up name, appears in messages of aev_vehicle_load. */
static void test_file_error_names_path(void **state) {
  const char *path = AEV_TEST_TMPDIR "/test_vehicle_bad.xml";
  char xml[8192];
  FILE *f;
  aev_vehicle v;
  aev_error err;
  aev_status st;
  (void)state;
  build(xml, sizeof xml, 3,
        "  <transmission gear_ratio=\"0\" efficiency=\"0.9\"/>", 0);
  f = fopen(path, "w");
  assert_non_null(f);
  fputs(xml, f);
  fclose(f);
  st = aev_vehicle_load(path, &v, &err);
  remove(path);
  expect_error(st, AEV_ERR_RANGE, &err,
               AEV_TEST_TMPDIR "/test_vehicle_bad.xml:3:", "<transmission>",
               "'gear_ratio'");
}

/* A file in a folder nested 1000 and 4000 bytes deep (PATH_MAX is 4096):
 * the message gives the whole path, then the line, element, attribute and
 * reason. One longer than PATH_MAX cannot be opened and says so whole, the
 * path cut in its middle. */
static void test_long_paths(void **state) {
  (void)state;
  static const char reason[] =
      ":3: <transmission> attribute 'gear_ratio': expected a number, got "
      "'high'";
  char xml[8192];
  build(xml, sizeof xml, 3,
        "  <transmission gear_ratio=\"high\" efficiency=\"0.9\"/>", 0);
  const size_t lengths[] = {1000, 4000};
  for (size_t i = 0; i < 2; i++) {
    deep_dir d;
    char want[4300];
    const char *path =
        deep_dir_file(&d, AEV_TEST_TMPDIR, lengths[i], "car.xml", xml);
    aev_vehicle v;
    aev_error err;
    aev_status st = aev_vehicle_load(path, &v, &err);
    snprintf(want, sizeof want, "%s%s", path, reason);
    deep_dir_remove(&d);
    expect_error(st, AEV_ERR_PARSE, &err, want);
    assert_string_equal(err.message, want);
  }

  static char name[10001];
  memset(name, 'n', 10000);
  memcpy(name + 10000 - 8, "/car.xml", 9);
  aev_vehicle v;
  aev_error err;
  static const char too_long[] =
      "nn/car.xml: cannot open vehicle file: File name too long";
  expect_error(aev_vehicle_load(name, &v, &err), AEV_ERR_IO, &err, "nnn...nnn",
               too_long);
  assert_true(strlen(err.message) < sizeof err.message);
  assert_string_equal(err.message + strlen(err.message) - strlen(too_long),
                      too_long);
}

static void test_malformed_unclosed_tag(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  /* <transmission> opened on line 3 is never closed: the parser finds out
   * at </aev-vehicle> on line 7 and names the open tag and its line. */
  expect_error(
      load_replaced(3, "  <transmission gear_ratio=\"4.5\" efficiency=\"0.9\">",
                    &v, &err),
      AEV_ERR_PARSE, &err, "t.xml:7:", "XML error", "transmission line 3");
  assert_null(strchr(err.message, '\n'));
}

static void test_malformed_attribute(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_replaced(3, "  <transmission gear_ratio=4.5 efficiency=\"0.9\"/>",
                    &v, &err),
      AEV_ERR_PARSE, &err, "t.xml:3:", "XML error");
}

static void test_empty_document(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(aev_vehicle_load_string("", "empty.xml", &v, &err),
               AEV_ERR_PARSE, &err, "empty.xml:", "XML error");
}

static void test_wrong_root(void **state) {
  char xml[8192];
  aev_vehicle v;
  aev_error err;
  (void)state;
  build(xml, sizeof xml, 1, "<vehicle id=\"x\">", 0);
  strcpy(strstr(xml, "</aev-vehicle>"), "</vehicle>\n");
  expect_error(aev_vehicle_load_string(xml, "t.xml", &v, &err), AEV_ERR_PARSE,
               &err, "t.xml:1:", "<vehicle>", "<aev-vehicle>");
}

/* ---- line numbers: where the start tag begins ------------------------------
 */

/* <body> on lines 2-4, with its error on line 4: reported on line 2. */
#define BODY_3_LINES(extra)                                                    \
  "  <body mass_kg=\"1549\" wheel_radius_m=\"0.284\"\n"                        \
  "        frontal_area_m2=\"1.87\" drag_coefficient=\"0.42\"\n"               \
  "        rolling_f0=\"0.021\" rolling_f1=\"0\" rolling_f4=\"0\"" extra "/>"

static void test_line_multiline_empty_element(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(2, BODY_3_LINES(" colour=\"red\""), &v, &err),
               AEV_ERR_PARSE, &err, "t.xml:2:", "<body>", "'colour'");
  expect_error(load_replaced(2, BODY_3_LINES(" mass_kg=\"1\""), &v, &err),
               AEV_ERR_PARSE, &err, "XML error", "mass_kg");
  /* A second <body>, on lines 5-6, after the first on lines 2-4. */
  expect_error(load_replaced(2,
                             BODY_3_LINES("") "\n  <body\n"
                                              "      mass_kg=\"1\"/>",
                             &v, &err),
               AEV_ERR_PARSE, &err, "t.xml:5:", "second <body>",
               "first is on line 2");
  /* A '>' in a value does not end the tag; '<' cannot be in one. */
  expect_error(
      load_replaced(2, BODY_3_LINES("\n        colour=\"a>b\""), &v, &err),
      AEV_ERR_PARSE, &err, "t.xml:2:", "'colour'");
}

/* <motor> on lines 4-6 with torque_nm (240 > max 230 breaks a cross-field
 * rule), a comment on line 7 and its <efficiency_map> on lines 8-9. */
#define MOTOR_WITH_MAP(torque_nm, rows)                                        \
  "  <motor max_torque_nm=\"230\" rated_torque_nm=\"" torque_nm "\"\n"         \
  "         max_power_w=\"75000\" rated_power_w=\"30000\"\n"                   \
  "         rated_speed_rpm=\"3000\" max_speed_rpm=\"8000\">\n"                \
  "    <!-- a map -->\n"                                                       \
  "    <efficiency_map speeds_rpm=\"0 8000\"\n"                                \
  "                    torques_nm=\"0 100 230\">\n" rows                       \
  "    </efficiency_map>\n"                                                    \
  "  </motor>"
#define ROW2 "      <row efficiency=\"0.9 0.9\"/>\n"

static void test_line_multiline_element_with_content(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  assert_ok(load_replaced(4, MOTOR_WITH_MAP("95.5", ROW2 ROW2 ROW2), &v, &err),
            &err);
  expect_error(load_replaced(4, MOTOR_WITH_MAP("95.5", ROW2), &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:8:", "<efficiency_map> has 1 <row> elements");
  expect_error(
      load_replaced(4, MOTOR_WITH_MAP("240", ROW2 ROW2 ROW2), &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:4:", "<motor>", "'rated_torque_nm' = 240");
  /* The root too: its start tag on lines 1-2. */
  expect_error(load_replaced(1, "<aev-vehicle\n    id=\"\">", &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:1:", "'id' is empty");
}

static void test_line_crlf(void **state) {
  char xml[8192], crlf[16384];
  size_t i, n = 0;
  aev_vehicle v;
  aev_error err;
  (void)state;
  build(xml, sizeof xml, 3,
        "  <transmission\n      gear_ratio=\"0\"\n      efficiency=\"0.9\"/>",
        0);
  for (i = 0; xml[i] && n + 2 < sizeof crlf; i++) {
    if (xml[i] == '\n') crlf[n++] = '\r';
    crlf[n++] = xml[i];
  }
  crlf[n] = '\0';
  expect_error(aev_vehicle_load_string(crlf, "t.xml", &v, &err), AEV_ERR_RANGE,
               &err, "t.xml:3:", "'gear_ratio' = 0");
}

/* The examples of docs/vehicle-format.md: paper-aev.xml, edited. */
static void test_line_paper_file_examples(void **state) {
  static const struct {
    const char *from, *to, *want;
  } edits[] = {
      {"drag_coefficient=", "drag_coeficient=",
       "car.xml:13: <body> has unknown attribute 'drag_coeficient'"},
      {"rated_speed_rpm=\"3000\"", "rated_speed_rpm=\"9000\"",
       "car.xml:29: <motor> attribute 'rated_speed_rpm' = 9000: must be < "
       "max_speed_rpm = 8000"},
      {"rotating_mass_factor=\"1.0\"/>", "rotating_mass_factor=\"1.0\">",
       "body line 13"},
  };
  static char text[65536], edited[65536];
  const char *path = AEV_SOURCE_DIR "/vehicles/paper-aev.xml";
  FILE *f = fopen(path, "r");
  aev_vehicle v;
  aev_error err;
  size_t n, i;
  (void)state;
  if (!f) skip();
  n = fread(text, 1, sizeof text - 1, f);
  fclose(f);
  text[n] = '\0';
  for (i = 0; i < sizeof edits / sizeof edits[0]; i++) {
    const char *at = strstr(text, edits[i].from);
    assert_non_null(at);
    snprintf(edited, sizeof edited, "%.*s%s%s", (int)(at - text), text,
             edits[i].to, at + strlen(edits[i].from));
    assert_int_not_equal(aev_vehicle_load_string(edited, "car.xml", &v, &err),
                         AEV_OK);
    if (!strstr(err.message, edits[i].want))
      fail_msg("message \"%s\" lacks \"%s\"", err.message, edits[i].want);
  }
}

/* ---- errors: structure -----------------------------------------------------
 */

static void test_missing_element(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(4, "", &v, &err), AEV_ERR_MISSING, &err,
               "t.xml:1:", "<aev-vehicle> has no <motor> element");
}

static void test_duplicate_element(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_inserted(3, "  <transmission gear_ratio=\"4\" efficiency=\"1\"/>",
                    &v, &err),
      AEV_ERR_PARSE, &err, "t.xml:4:", "<transmission>", "line 3");
}

static void test_unknown_element(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_inserted(3, "  <gearbox ratio=\"4\"/>", &v, &err),
               AEV_ERR_PARSE, &err, "t.xml:4:", "<aev-vehicle>", "<gearbox>",
               "accepted: body, transmission, motor");
}

static void test_unknown_child_of_leaf(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(3,
                             "  <transmission gear_ratio=\"4.5\""
                             " efficiency=\"0.9\">\n"
                             "    <gear n=\"1\"/>\n"
                             "  </transmission>",
                             &v, &err),
               AEV_ERR_PARSE, &err, "t.xml:4:", "<transmission>", "<gear>");
}

static void test_text_content(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(3,
                             "  <transmission gear_ratio=\"4.5\""
                             " efficiency=\"0.9\">4.5</transmission>",
                             &v, &err),
               AEV_ERR_PARSE, &err, "t.xml:3:", "<transmission>", "'4.5'");
}

static void test_unknown_attribute(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_replaced(2,
                    "  <body mas_kg=\"1549\" wheel_radius_m=\"0.284\""
                    " frontal_area_m2=\"1.87\" drag_coefficient=\"0.42\""
                    " rolling_f0=\"0.021\" rolling_f1=\"0\""
                    " rolling_f4=\"0\"/>",
                    &v, &err),
      AEV_ERR_PARSE, &err, "t.xml:2:", "<body> has unknown attribute 'mas_kg'",
      "accepted: mass_kg");
}

static void test_unknown_attribute_optional_element(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_inserted(6, "  <driver kp_per_mps=\"1\" ki=\"0.1\"/>", &v, &err),
      AEV_ERR_PARSE, &err, "t.xml:7:", "<driver>", "'ki'");
}

/* ---- errors: attributes ----------------------------------------------------
 */

static void test_missing_attribute(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_replaced(2,
                    "  <body wheel_radius_m=\"0.284\""
                    " frontal_area_m2=\"1.87\" drag_coefficient=\"0.42\""
                    " rolling_f0=\"0.021\" rolling_f1=\"0\""
                    " rolling_f4=\"0\"/>",
                    &v, &err),
      AEV_ERR_MISSING, &err,
      "t.xml:2:", "<body> attribute 'mass_kg' is missing");
}

static void test_missing_attribute_of_optional_element(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_inserted(6, "  <auxiliary/>", &v, &err), AEV_ERR_MISSING,
               &err, "t.xml:7:", "<auxiliary>", "'power_w'");
}

static void test_missing_id(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(1, "<aev-vehicle>", &v, &err), AEV_ERR_MISSING,
               &err, "t.xml:1:", "<aev-vehicle>", "'id'");
  expect_error(load_replaced(1, "<aev-vehicle id=\"\">", &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:1:", "'id'", "empty");
  expect_error(load_replaced(1,
                             "<aev-vehicle id=\"0123456789012345678901234567"
                             "890123456789012345678901234567890123\">",
                             &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:1:", "'id'", "at most 63");
}

static void test_non_numeric(void **state) {
  static const char *const bad[] = {"abc",  "",      " ",   "nan",   "inf",
                                    "-inf", "1.5kg", "1,5", "1e999", "12 13"};
  char line[300], quoted[40];
  aev_vehicle v;
  aev_error err;
  size_t i;
  (void)state;
  for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    snprintf(line, sizeof line,
             "  <body mass_kg=\"%s\" wheel_radius_m=\"0.284\""
             " frontal_area_m2=\"1.87\" drag_coefficient=\"0.42\""
             " rolling_f0=\"0.021\" rolling_f1=\"0\" rolling_f4=\"0\"/>",
             bad[i]);
    snprintf(quoted, sizeof quoted, "got '%s'", bad[i][0] == ' ' ? "" : bad[i]);
    expect_error(load_replaced(2, line, &v, &err), AEV_ERR_PARSE, &err,
                 "t.xml:2:", "<body> attribute 'mass_kg': expected a number",
                 quoted);
  }
}

static void test_negative_mass(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_replaced(2,
                    "  <body mass_kg=\"-5\" wheel_radius_m=\"0.284\""
                    " frontal_area_m2=\"1.87\" drag_coefficient=\"0.42\""
                    " rolling_f0=\"0.021\" rolling_f1=\"0\""
                    " rolling_f4=\"0\"/>",
                    &v, &err),
      AEV_ERR_RANGE, &err,
      "t.xml:2: <body> attribute 'mass_kg' = -5: must be > 0");
}

static void test_zero_gear_ratio(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_replaced(3, "  <transmission gear_ratio=\"0\" efficiency=\"0.9\"/>",
                    &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:3:", "<transmission>", "'gear_ratio' = 0",
      "> 0");
}

static void test_efficiency_above_one(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(
                   3, "  <transmission gear_ratio=\"4.5\" efficiency=\"1.1\"/>",
                   &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:3:", "<transmission>",
               "'efficiency' = 1.1", "(0, 1]");
  expect_error(
      load_replaced(3, "  <transmission gear_ratio=\"4.5\" efficiency=\"0\"/>",
                    &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:3:", "'efficiency' = 0");
}

static void test_regen_efficiency_above_one(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(6,
                             "  <brakes max_friction_force_n=\"800\""
                             " regen_efficiency=\"1.5\"/>",
                             &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:6:", "<brakes>",
               "'regen_efficiency' = 1.5", "[0, 1]");
}

static void test_rotating_mass_factor_below_one(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_replaced(2,
                    "  <body mass_kg=\"1549\" wheel_radius_m=\"0.284\""
                    " frontal_area_m2=\"1.87\" drag_coefficient=\"0.42\""
                    " rolling_f0=\"0.021\" rolling_f1=\"0\""
                    " rolling_f4=\"0\" rotating_mass_factor=\"0.9\"/>",
                    &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:2:", "'rotating_mass_factor'", ">= 1");
}

static void test_bad_boolean(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(6,
                             "  <brakes max_friction_force_n=\"800\""
                             " regen_efficiency=\"0.5\" regen=\"yes\"/>",
                             &v, &err),
               AEV_ERR_PARSE, &err, "t.xml:6:", "<brakes>", "'regen'",
               "got 'yes'");
}

/* ---- errors: cross-field ----------------------------------------------------
 */

static void test_soc_min_not_below_soc_max(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_replaced(5,
                    "  <battery capacity_ah=\"216\""
                    " nominal_voltage_v=\"360\""
                    " internal_resistance_ohm=\"0\" soc_initial=\"0.9\""
                    " soc_min=\"0.9\" soc_max=\"0.9\"/>",
                    &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:5:", "<battery>", "'soc_min' = 0.9",
      "soc_max = 0.9");
}

static void test_soc_initial_outside_window(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_replaced(5,
                    "  <battery capacity_ah=\"216\""
                    " nominal_voltage_v=\"360\""
                    " internal_resistance_ohm=\"0\" soc_initial=\"0.05\""
                    " soc_min=\"0.1\"/>",
                    &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:5:", "<battery>", "'soc_initial' = 0.05",
      "[0.1, 1]");
  expect_error(
      load_replaced(5,
                    "  <battery capacity_ah=\"216\""
                    " nominal_voltage_v=\"360\""
                    " internal_resistance_ohm=\"0\" soc_initial=\"0.95\""
                    " soc_min=\"0.1\" soc_max=\"0.9\"/>",
                    &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:5:", "'soc_initial' = 0.95");
}

static void test_voltage_limits_order(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_replaced(5,
                    "  <battery capacity_ah=\"216\""
                    " nominal_voltage_v=\"360\""
                    " internal_resistance_ohm=\"0\" soc_initial=\"0.9\""
                    " soc_min=\"0.1\" min_voltage_v=\"400\""
                    " max_voltage_v=\"300\"/>",
                    &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:5:", "'min_voltage_v' = 400",
      "max_voltage_v = 300");
  /* Only one limit set: 0 means "none", no order to check. */
  assert_ok(load_replaced(5,
                          "  <battery capacity_ah=\"216\""
                          " nominal_voltage_v=\"360\""
                          " internal_resistance_ohm=\"0\" soc_initial=\"0.9\""
                          " soc_min=\"0.1\" min_voltage_v=\"400\"/>",
                          &v, &err),
            &err);
}

static void test_rated_speed_not_below_max(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(4,
                             "  <motor max_torque_nm=\"230\""
                             " rated_torque_nm=\"95.5\" max_power_w=\"75000\""
                             " rated_power_w=\"30000\" rated_speed_rpm=\"8000\""
                             " max_speed_rpm=\"8000\" efficiency=\"0.9\"/>",
                             &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:4:", "<motor>",
               "'rated_speed_rpm' = 8000", "max_speed_rpm = 8000");
}

static void test_rated_torque_above_max(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(4,
                             "  <motor max_torque_nm=\"230\""
                             " rated_torque_nm=\"240\" max_power_w=\"75000\""
                             " rated_power_w=\"30000\" rated_speed_rpm=\"3000\""
                             " max_speed_rpm=\"8000\" efficiency=\"0.9\"/>",
                             &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:4:", "<motor>",
               "'rated_torque_nm' = 240", "max_torque_nm = 230");
}

static void test_fade_speeds_order(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_replaced(6,
                    "  <brakes max_friction_force_n=\"800\""
                    " regen_efficiency=\"0.5\" regen_fade_low_mps=\"3\""
                    " regen_fade_high_mps=\"1\"/>",
                    &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:6:", "'regen_fade_low_mps' = 3",
      "regen_fade_high_mps = 1");
}

/* ---- errors: lists, the map and the OCV table
 * -------------------------------- */

static aev_status load_map(const char *axes, const char *rows, aev_vehicle *v,
                           aev_error *err) {
  char text[4096];
  snprintf(text, sizeof text,
           MOTOR_OPEN "    <efficiency_map %s>\n%s    </efficiency_map>\n"
                      "  </motor>",
           axes, rows);
  return load_replaced(4, text, v, err);
}

#define AXES "speeds_rpm=\"0 2000 4000 8000\" torques_nm=\"0 100 230\""
#define ROW "      <row efficiency=\"0.80 0.85 0.88 0.86\"/>\n"

static void test_map_row_wrong_count(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  /* Line 5 is <efficiency_map>, rows start on line 6. */
  expect_error(load_map(AXES,
                        "      <row efficiency=\"0.80 0.85 0.88\"/>\n" ROW ROW,
                        &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:6:", "<row>", "'efficiency'",
               "3 entries, expected 4");
}

static void test_map_row_count(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_map(AXES, ROW ROW, &v, &err), AEV_ERR_RANGE, &err,
               "t.xml:5:", "<efficiency_map>", "2 <row> elements, expected 3");
  expect_error(load_map(AXES, ROW ROW ROW ROW, &v, &err), AEV_ERR_RANGE, &err,
               "t.xml:9:", "<efficiency_map>", "more <row> elements");
}

static void test_map_value_out_of_range(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_map(AXES,
                        ROW "      <row efficiency=\"0.8 1.2 0.9 0.9\"/>\n" ROW,
                        &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:7:", "<row>", "'efficiency'",
               "entry 2 = 1.2", "(0, 1]");
  expect_error(
      load_map(AXES, ROW "      <row efficiency=\"0.8 x 0.9 0.9\"/>\n" ROW, &v,
               &err),
      AEV_ERR_PARSE, &err, "t.xml:7:", "'efficiency' entry 2", "got 'x'");
  expect_error(load_map(AXES,
                        ROW "      <row efficiency=\"0.8,,0.9 0.9\"/>\n" ROW,
                        &v, &err),
               AEV_ERR_PARSE, &err, "t.xml:7:", "entry 2", "got ''");
}

static void test_map_axis_not_increasing(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(
      load_map("speeds_rpm=\"0 4000 2000 8000\" torques_nm=\"0 100 230\"",
               ROW ROW ROW, &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:5:", "<efficiency_map>", "'speeds_rpm'",
      "strictly increasing", "entry 3 = 2000");
  expect_error(
      load_map("speeds_rpm=\"0 2000 4000 8000\" torques_nm=\"0 100 100\"",
               ROW ROW ROW, &v, &err),
      AEV_ERR_RANGE, &err, "t.xml:5:", "'torques_nm'", "strictly increasing");
  expect_error(load_map("speeds_rpm=\"-1 2000 4000 8000\" torques_nm=\"0 1 2\"",
                        ROW ROW ROW, &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:5:", "'speeds_rpm' entry 1 = -1",
               ">= 0");
}

static void test_map_axis_too_short(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_map("speeds_rpm=\"1000\" torques_nm=\"0 100 230\"",
                        "      <row efficiency=\"0.9\"/>\n"
                        "      <row efficiency=\"0.9\"/>\n"
                        "      <row efficiency=\"0.9\"/>\n",
                        &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:5:", "'speeds_rpm' has 1 entries",
               "2 to 24");
  expect_error(load_map("torques_nm=\"0 100 230\"", ROW ROW ROW, &v, &err),
               AEV_ERR_MISSING, &err, "t.xml:5:", "<efficiency_map>",
               "'speeds_rpm' is missing");
}

/* A <row> holds its values in its attribute: text (CDATA too) or an
 * element inside it is refused as in any other element; comments and
 * whitespace are layout. Line 7 is the second row. */
#define ROW_WITH(content)                                                      \
  "      <row efficiency=\"0.80 0.85 0.88 0.86\">" content "</row>\n"
static void test_map_row_content(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  assert_ok(
      load_map(AXES, ROW ROW_WITH("\n  <!-- at 100 N m -->\n  ") ROW, &v, &err),
      &err);
  expect_error(load_map(AXES, ROW ROW_WITH("0.5") ROW, &v, &err), AEV_ERR_PARSE,
               &err,
               "t.xml:7: <row> contains text '0.5': values go in attributes");
  expect_error(load_map(AXES, ROW ROW_WITH("<![CDATA[0.5]]>") ROW, &v, &err),
               AEV_ERR_PARSE, &err,
               "t.xml:7: <row> contains text '0.5': values go in attributes");
  expect_error(load_map(AXES, ROW ROW_WITH("<y/>") ROW, &v, &err),
               AEV_ERR_PARSE, &err,
               "t.xml:7: <row> has unknown element <y> (it takes no child "
               "elements)");
  /* the first wrong thing is named: here the text before the element */
  expect_error(load_map(AXES, ROW ROW_WITH("0.5<y/>") ROW, &v, &err),
               AEV_ERR_PARSE, &err, "t.xml:7: <row> contains text '0.5'");
  /* an element nested in an element of the row */
  expect_error(load_map(AXES, ROW ROW_WITH("<y><z/></y>") ROW, &v, &err),
               AEV_ERR_PARSE, &err, "t.xml:7: <row> has unknown element <y>");
}

static void test_too_many_list_entries(void **state) {
  char axes[512];
  aev_vehicle v;
  aev_error err;
  int i, n;
  (void)state;
  n = snprintf(axes, sizeof axes, "torques_nm=\"0 100 230\" speeds_rpm=\"");
  for (i = 0; i <= AEV_MAP_MAX; i++)
    n += snprintf(axes + n, sizeof axes - (size_t)n, "%d ", i * 100);
  snprintf(axes + n, sizeof axes - (size_t)n, "\"");
  expect_error(load_map(axes, ROW ROW ROW, &v, &err), AEV_ERR_RANGE, &err,
               "t.xml:5:", "<efficiency_map>", "'speeds_rpm' has 25 entries",
               "at most 24");
}

static void test_ocv_counts_differ(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(5,
                             BATTERY_OPEN "    <ocv soc=\"0 0.5 1\""
                                          " voltage_v=\"300 400\"/>\n"
                                          "  </battery>",
                             &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:6:", "<ocv>", "'soc'", "'voltage_v'",
               "3 and 2");
}

static void test_ocv_soc_invalid(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  expect_error(load_replaced(5,
                             BATTERY_OPEN "    <ocv soc=\"0 0.5 1.2\""
                                          " voltage_v=\"300 350 400\"/>\n"
                                          "  </battery>",
                             &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:6:", "<ocv>", "'soc' entry 3 = 1.2");
  expect_error(load_replaced(5,
                             BATTERY_OPEN "    <ocv soc=\"0 0.6 0.5\""
                                          " voltage_v=\"300 350 400\"/>\n"
                                          "  </battery>",
                             &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:6:", "'soc'", "strictly increasing");
  expect_error(load_replaced(5,
                             BATTERY_OPEN "    <ocv soc=\"0 0.5 1\""
                                          " voltage_v=\"300 0 400\"/>\n"
                                          "  </battery>",
                             &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:6:", "'voltage_v' entry 2 = 0");
}

static void test_null_arguments(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  assert_int_equal(aev_vehicle_load(NULL, &v, &err), AEV_ERR_ARGUMENT);
  assert_int_equal(aev_vehicle_load_string(NULL, "x", &v, &err),
                   AEV_ERR_ARGUMENT);
  assert_int_equal(aev_vehicle_validate(NULL, "x", &err), AEV_ERR_ARGUMENT);
  /* A NULL error record is allowed: the status alone is returned. */
  assert_int_equal(load_replaced(4, "", &v, NULL), AEV_ERR_MISSING);
}

/* ---- aev_vehicle_validate on structs built in code -------------------------
 */

static void base_vehicle(aev_vehicle *v) {
  aev_error err;
  assert_ok(load_replaced(0, NULL, v, &err), &err);
}

static void test_validate_cross_field(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  base_vehicle(&v);
  v.pt.battery.soc_min = 0.95;
  v.pt.battery.soc_max = 0.9;
  expect_error(aev_vehicle_validate(&v, "code", &err), AEV_ERR_RANGE, &err,
               "code: <battery> attribute 'soc_min' = 0.95", "soc_max = 0.9");

  base_vehicle(&v);
  v.pt.motor.rated_speed_radps = v.pt.motor.max_speed_radps;
  expect_error(aev_vehicle_validate(&v, "code", &err), AEV_ERR_RANGE, &err,
               "code: <motor> attribute 'rated_speed_rpm' = 8000",
               "max_speed_rpm = 8000");

  base_vehicle(&v);
  v.pt.brakes.regen_fade_low_mps = 5;
  expect_error(aev_vehicle_validate(&v, NULL, &err), AEV_ERR_RANGE, &err,
               "'regen_fade_low_mps' = 5");
}

static void test_validate_single_fields(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  base_vehicle(&v);
  v.pt.body.mass_kg = NAN;
  expect_error(aev_vehicle_validate(&v, "code", &err), AEV_ERR_RANGE, &err,
               "code: <body> attribute 'mass_kg'", "must be finite and > 0");

  base_vehicle(&v);
  v.pt.battery.max_charge_current_a = -INFINITY;
  expect_error(aev_vehicle_validate(&v, "code", &err), AEV_ERR_RANGE, &err,
               "'max_charge_current_a'");

  base_vehicle(&v);
  v.pt.brakes.regen_enabled = 2;
  expect_error(aev_vehicle_validate(&v, "code", &err), AEV_ERR_RANGE, &err,
               "'regen'");

  base_vehicle(&v);
  v.id[0] = '\0';
  expect_error(aev_vehicle_validate(&v, "code", &err), AEV_ERR_RANGE, &err,
               "'id' is empty");
}

static void test_validate_tables(void **state) {
  aev_vehicle v;
  aev_error err;
  int i, j;
  (void)state;
  base_vehicle(&v);
  v.pt.motor.map.n_speed = 3;
  v.pt.motor.map.n_torque = 2;
  for (j = 0; j < 3; j++)
    v.pt.motor.map.speed_radps[j] = 100.0 * j;
  v.pt.motor.map.torque_nm[0] = 0;
  v.pt.motor.map.torque_nm[1] = 200;
  for (i = 0; i < 2; i++)
    for (j = 0; j < 3; j++)
      v.pt.motor.map.eff[i][j] = 0.9;
  assert_ok(aev_vehicle_validate(&v, "code", &err), &err);
  v.pt.motor.map.eff[1][2] = 0;
  expect_error(aev_vehicle_validate(&v, "code", &err), AEV_ERR_RANGE, &err,
               "<efficiency_map>", "row> 2", "entry 3");
  v.pt.motor.map.eff[1][2] = 0.9;
  v.pt.motor.map.n_torque = 0;
  expect_error(aev_vehicle_validate(&v, "code", &err), AEV_ERR_RANGE, &err,
               "'torques_nm' has 0 entries");

  base_vehicle(&v);
  v.pt.battery.n_ocv = 1;
  v.pt.battery.ocv_soc[0] = 0.5;
  v.pt.battery.ocv_v[0] = 360;
  expect_error(aev_vehicle_validate(&v, "code", &err), AEV_ERR_RANGE, &err,
               "<ocv>", "'soc' has 1 entries");
}

/* ---- aev_vehicle_set
 * ---------------------------------------------------------
 */

/* A failed set must leave every byte of the vehicle as it was. */
static void set_fails_(aev_vehicle *v, const char *key, const char *value,
                       aev_status want, const char *message, const char *file,
                       int line) {
  aev_vehicle before;
  aev_error err;
  memcpy(&before, v, sizeof before);
  expect_error_(aev_vehicle_set(v, key, value, &err), want, &err,
                (const char *const[]){message, NULL}, file, line);
  if (memcmp(&before, v, sizeof before) != 0) {
    print_error("%s:%d: set %s=%s failed but changed the vehicle\n", file, line,
                key, value);
    _fail(file, line);
  }
}
#define set_fails(v, key, value, want, message)                                \
  set_fails_((v), (key), (value), (want), (message), __FILE__, __LINE__)

static void test_set_values(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  base_vehicle(&v);
  assert_ok(aev_vehicle_set(&v, "transmission.gear_ratio", "7.5", &err), &err);
  assert_near(v.pt.transmission.gear_ratio, 7.5);
  /* Same attribute name, other element: only this one changes. */
  assert_ok(aev_vehicle_set(&v, "transmission.efficiency", "0.95", &err), &err);
  assert_near(v.pt.transmission.efficiency, 0.95);
  assert_near(v.pt.motor.efficiency, 0.9);
  /* rpm in, rad/s stored; raising the maximum first lets the rating follow. */
  assert_ok(aev_vehicle_set(&v, "motor.max_speed_rpm", "12000", &err), &err);
  assert_near(v.pt.motor.max_speed_radps, 12000 * RPM);
  assert_ok(aev_vehicle_set(&v, "motor.rated_speed_rpm", " 9e3 ", &err), &err);
  assert_near(v.pt.motor.rated_speed_radps, 9000 * RPM);
  assert_ok(aev_vehicle_set(&v, "brakes.regen", "false", &err), &err);
  assert_int_equal(v.pt.brakes.regen_enabled, 0);
  assert_ok(aev_vehicle_set(&v, "brakes.regen", "1", &err), &err);
  assert_int_equal(v.pt.brakes.regen_enabled, 1);
  assert_ok(aev_vehicle_set(&v, "battery.capacity_ah", "60", &err), &err);
  assert_near(v.pt.battery.capacity_ah, 60);
  /* Parameters of the optional elements, absent from BASE. */
  assert_ok(aev_vehicle_set(&v, "auxiliary.power_w", "350", &err), &err);
  assert_near(v.pt.auxiliary_power_w, 350);
  assert_ok(aev_vehicle_set(&v, "driver.kp_per_mps", "3", &err), &err);
  assert_near(v.driver.kp_per_mps, 3);
  assert_ok(aev_vehicle_validate(&v, "set", &err), &err);
}

static void test_set_bad_number(void **state) {
  aev_vehicle v;
  (void)state;
  base_vehicle(&v);
  set_fails(&v, "body.mass_kg", "abc", AEV_ERR_PARSE,
            "parameter 'body.mass_kg': expected a number, got 'abc'");
  set_fails(&v, "body.mass_kg", "1.5kg", AEV_ERR_PARSE, "got '1.5kg'");
  set_fails(&v, "body.mass_kg", "", AEV_ERR_PARSE, "got ''");
  set_fails(&v, "battery.max_charge_current_a", "inf", AEV_ERR_PARSE,
            "got 'inf'");
  set_fails(&v, "brakes.regen", "yes", AEV_ERR_PARSE,
            "parameter 'brakes.regen': expected true, false, 1 or 0, got "
            "'yes'");
}

static void test_set_out_of_range(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  base_vehicle(&v);
  set_fails(&v, "body.mass_kg", "-5", AEV_ERR_RANGE,
            "parameter 'body.mass_kg' = -5: must be > 0");
  set_fails(&v, "transmission.efficiency", "1.1", AEV_ERR_RANGE,
            "parameter 'transmission.efficiency' = 1.1: must be in (0, 1]");
  set_fails(&v, "body.rotating_mass_factor", "0.9", AEV_ERR_RANGE, ">= 1");
  /* The rule applies to the value as written, in rpm. */
  set_fails(&v, "motor.max_speed_rpm", "0", AEV_ERR_RANGE,
            "parameter 'motor.max_speed_rpm' = 0: must be > 0");
  /* No file, so no "FILE:LINE: " in front. */
  assert_int_equal(aev_vehicle_set(&v, "body.mass_kg", "-5", &err),
                   AEV_ERR_RANGE);
  assert_string_equal(err.message,
                      "parameter 'body.mass_kg' = -5: must be > 0");
}

static void test_set_unknown_key(void **state) {
  aev_vehicle v;
  (void)state;
  base_vehicle(&v);
  set_fails(&v, "body.mas_kg", "1", AEV_ERR_ARGUMENT,
            "unknown parameter 'body.mas_kg' (known: body.mass_kg, "
            "body.wheel_radius_m, ");
  set_fails(&v, "brakes.regen_enabled", "1", AEV_ERR_ARGUMENT, "brakes.regen)");
  set_fails(&v, "gearbox.ratio", "1", AEV_ERR_ARGUMENT,
            "unknown parameter 'gearbox.ratio' (known: body.*, "
            "transmission.*, motor.*, battery.*, brakes.*, auxiliary.*, "
            "charger.*, driver.*)");
  set_fails(&v, "mass_kg", "1", AEV_ERR_ARGUMENT, "known: body.*");
  set_fails(&v, "Body.mass_kg", "1", AEV_ERR_ARGUMENT, "'Body.mass_kg'");
  set_fails(&v, "body.", "1", AEV_ERR_ARGUMENT, "known: body.mass_kg");
  set_fails(&v, "", "1", AEV_ERR_ARGUMENT, "unknown parameter ''");
  /* Lists and the id are not parameters. */
  set_fails(&v, "motor.efficiency_map", "1", AEV_ERR_ARGUMENT,
            "known: motor.max_torque_nm");
  set_fails(&v, "efficiency_map.speeds_rpm", "0 1000", AEV_ERR_ARGUMENT,
            "unknown parameter");
  set_fails(&v, "battery.ocv", "1", AEV_ERR_ARGUMENT, "unknown parameter");
  set_fails(&v, "aev-vehicle.id", "x", AEV_ERR_ARGUMENT, "unknown parameter");
}

static void test_set_cross_field(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  base_vehicle(&v);
  set_fails(&v, "motor.rated_speed_rpm", "9000", AEV_ERR_RANGE,
            "parameter 'motor.rated_speed_rpm' = 9000: must be below "
            "motor.max_speed_rpm (8000)");
  set_fails(&v, "motor.max_speed_rpm", "2000", AEV_ERR_RANGE,
            "parameter 'motor.max_speed_rpm' = 2000: must be above "
            "motor.rated_speed_rpm (3000)");
  set_fails(&v, "motor.rated_torque_nm", "300", AEV_ERR_RANGE,
            "must be at most motor.max_torque_nm (230)");
  set_fails(&v, "brakes.regen_fade_low_mps", "5", AEV_ERR_RANGE,
            "must be at most brakes.regen_fade_high_mps (0)");
  /* A rule of another attribute: the parameter set is named first. */
  set_fails(&v, "battery.soc_min", "0.95", AEV_ERR_RANGE,
            "parameter 'battery.soc_min' = 0.95: battery.soc_initial = 0.9: "
            "must be within [soc_min, soc_max] = [0.95, 1]");
  /* Voltage limits are ordered only when both are set. */
  assert_ok(aev_vehicle_set(&v, "battery.min_voltage_v", "400", &err), &err);
  set_fails(&v, "battery.max_voltage_v", "300", AEV_ERR_RANGE,
            "must be above battery.min_voltage_v (400)");
}

static void test_set_null_arguments(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  base_vehicle(&v);
  assert_int_equal(aev_vehicle_set(NULL, "body.mass_kg", "1", &err),
                   AEV_ERR_ARGUMENT);
  assert_int_equal(aev_vehicle_set(&v, NULL, "1", &err), AEV_ERR_ARGUMENT);
  assert_int_equal(aev_vehicle_set(&v, "body.mass_kg", NULL, &err),
                   AEV_ERR_ARGUMENT);
  assert_int_equal(aev_vehicle_set(&v, "body.mass_kg", "-1", NULL),
                   AEV_ERR_RANGE);
  assert_int_equal(aev_vehicle_set(&v, "body.mass_kg", "1200", NULL), AEV_OK);
  assert_near(v.pt.body.mass_kg, 1200);
}

/* ---- coast-down road load, loss model, charger ----------------------------
 */

#define LBF_N 4.4482216152605 /* exact, by definition of the pound-force */
#define MPH_MPS 0.44704       /* exact */
#define LB_KG 0.45359237      /* exact */

/* Line 2 of BASE as a <body> on line 2 with a <road_load> on line 3; the
 * body has only its wheel radius unless body_attrs add to it. */
#define BODY_ROAD_LOAD(body_attrs, road_attrs)                                 \
  "  <body wheel_radius_m=\"0.284\"" body_attrs ">\n"                          \
  "    <road_load " road_attrs "/>\n"                                          \
  "  </body>"
#define US_ABC "a_lbf=\"30\" b_lbf_per_mph=\"0.2\" c_lbf_per_mph2=\"0.018\""
/* The same coefficients in SI, to 15 digits. */
#define SI_ABC                                                                 \
  "a_n=\"133.446648457815\" b_n_per_mps=\"1.99007767325541\""                  \
  " c_n_per_mps2=\"0.400650927418099\""

/* Line 4 of BASE without its efficiency, on line 4, with a <loss_model> on
 * line 5. */
#define MOTOR_LOSS(motor_attrs, loss_attrs)                                    \
  "  <motor max_torque_nm=\"230\" rated_torque_nm=\"95.5\""                    \
  " max_power_w=\"75000\" rated_power_w=\"30000\" rated_speed_rpm=\"3000\""    \
  " max_speed_rpm=\"8000\"" motor_attrs ">\n"                                  \
  "    <loss_model " loss_attrs "/>\n"                                         \
  "  </motor>"
/* Line 4 of BASE without its efficiency, as an opening tag. */
#define MOTOR_NO_EFFICIENCY_OPEN                                               \
  "  <motor max_torque_nm=\"230\" rated_torque_nm=\"95.5\""                    \
  " max_power_w=\"75000\" rated_power_w=\"30000\" rated_speed_rpm=\"3000\""    \
  " max_speed_rpm=\"8000\">\n"
#define MAP_2X2                                                                \
  "    <efficiency_map speeds_rpm=\"0 8000\" torques_nm=\"0 230\">\n"          \
  "      <row efficiency=\"0.9 0.9\"/>\n"                                      \
  "      <row efficiency=\"0.9 0.9\"/>\n"                                      \
  "    </efficiency_map>\n"

static void rel_(double got, double want, double rel, const char *what,
                 const char *file, int line) {
  if (fabs(got - want) <= rel * fabs(want)) return;
  print_error("%s:%d: %s = %.17g, expected %.17g (rel %g)\n", file, line, what,
              got, want, rel);
  _fail(file, line);
}
#define assert_rel(got, want, rel)                                             \
  rel_((got), (want), (rel), #got, __FILE__, __LINE__)

static void test_road_load_si_and_us(void **state) {
  aev_vehicle si, us, v;
  aev_error err;
  (void)state;
  assert_ok(
      load_replaced(2, BODY_ROAD_LOAD(" mass_kg=\"1549\"", SI_ABC), &si, &err),
      &err);
  assert_ok(load_replaced(2, BODY_ROAD_LOAD("", US_ABC " etw_lb=\"4000\""), &us,
                          &err),
            &err);
  /* The US form converted exactly: 1 lbf = 4.4482216152605 N, 1 mph =
   * 0.44704 m/s. */
  assert_near(us.pt.body.coast_a_n, 30 * LBF_N);
  assert_near(us.pt.body.coast_b_n_per_mps, 0.2 * LBF_N / MPH_MPS);
  assert_near(us.pt.body.coast_c_n_per_mps2,
              0.018 * LBF_N / (MPH_MPS * MPH_MPS));
  /* and the same as the SI form (written to 15 digits) */
  assert_int_equal(si.pt.body.coastdown, 1);
  assert_int_equal(us.pt.body.coastdown, 1);
  assert_rel(si.pt.body.coast_a_n, us.pt.body.coast_a_n, 1e-14);
  assert_rel(si.pt.body.coast_b_n_per_mps, us.pt.body.coast_b_n_per_mps, 1e-14);
  assert_rel(si.pt.body.coast_c_n_per_mps2, us.pt.body.coast_c_n_per_mps2,
             1e-14);
  /* etw_lb sets the mass: 4000 lb = 1814.36948 kg exactly */
  assert_near(us.pt.body.mass_kg, 4000 * LB_KG);
  assert_near(us.pt.body.mass_kg, 1814.36948);
  assert_near(si.pt.body.mass_kg, 1549);
  /* the eq. (9)-(10) coefficients are unused, and left valid */
  assert_near(us.pt.body.drag_coefficient, 0);
  assert_near(us.pt.body.rolling_f0, 0);
  assert_near(us.pt.body.rolling_f1, 0);
  assert_near(us.pt.body.rolling_f4, 0);
  assert_true(us.pt.body.frontal_area_m2 > 0);
  /* the other attributes of <body> keep their defaults */
  assert_near(us.pt.body.wheel_radius_m, 0.284);
  assert_near(us.pt.body.air_density_kg_m3, 1.2255);
  assert_near(us.pt.body.rotating_mass_factor, 1.0);
  assert_ok(aev_vehicle_validate(&si, "si", &err), &err);
  assert_ok(aev_vehicle_validate(&us, "us", &err), &err);

  /* The US form without etw_lb takes the mass from <body mass_kg>. */
  assert_ok(
      load_replaced(2, BODY_ROAD_LOAD(" mass_kg=\"1549\"", US_ABC), &v, &err),
      &err);
  assert_near(v.pt.body.mass_kg, 1549);
  assert_near(v.pt.body.coast_a_n, 30 * LBF_N);
  /* b may be negative, in either form; a and c may be 0 */
  assert_ok(
      load_replaced(2,
                    BODY_ROAD_LOAD("", "a_lbf=\"30\" b_lbf_per_mph=\"-0.2\""
                                       " c_lbf_per_mph2=\"0.018\""
                                       " etw_lb=\"4000\""),
                    &v, &err),
      &err);
  assert_near(v.pt.body.coast_b_n_per_mps, -0.2 * LBF_N / MPH_MPS);
  assert_ok(load_replaced(2,
                          BODY_ROAD_LOAD(" mass_kg=\"1549\"",
                                         "a_n=\"0\" b_n_per_mps=\"-1.5\""
                                         " c_n_per_mps2=\"0\""),
                          &v, &err),
            &err);
  assert_near(v.pt.body.coast_a_n, 0);
  assert_near(v.pt.body.coast_b_n_per_mps, -1.5);
  assert_near(v.pt.body.coast_c_n_per_mps2, 0);
  /* without <road_load>, no coast-down */
  assert_ok(load_replaced(0, NULL, &v, &err), &err);
  assert_int_equal(v.pt.body.coastdown, 0);
}

static void test_loss_model_values(void **state) {
  aev_vehicle v;
  aev_motor_losses want;
  aev_error err;
  (void)state;
  /* generic, nominal scale: aev_motor_losses_generic on the envelope */
  assert_ok(load_replaced(4, MOTOR_LOSS("", "generic=\"true\""), &v, &err),
            &err);
  memset(&want, 0, sizeof want);
  aev_motor_losses_generic(230, 75000, 1.0, 0.0, 1, &want);
  assert_int_equal(v.pt.motor.losses.enabled, 1);
  assert_near(v.pt.motor.losses.generic_scale, 1.0);
  assert_near(v.pt.motor.losses.fixed_w, want.fixed_w);
  assert_near(v.pt.motor.losses.fixed_w, 0.0015 * 75000);
  assert_near(v.pt.motor.losses.copper_w_per_nm2, want.copper_w_per_nm2);
  assert_near(v.pt.motor.losses.iron_w_per_radps_k, want.iron_w_per_radps_k);
  assert_near(v.pt.motor.losses.iron_exponent, 1.5);
  /* the unused constant efficiency is left valid */
  assert_near(v.pt.motor.efficiency, 1.0);
  assert_ok(aev_vehicle_validate(&v, "generic", &err), &err);

  assert_ok(
      load_replaced(4, MOTOR_LOSS("", "generic=\"1\" scale=\"1.3\""), &v, &err),
      &err);
  aev_motor_losses_generic(230, 75000, 1.3, 0.0, 1, &want);
  assert_near(v.pt.motor.losses.generic_scale, 1.3);
  assert_near(v.pt.motor.losses.fixed_w, want.fixed_w);
  assert_near(v.pt.motor.losses.copper_w_per_nm2, want.copper_w_per_nm2);
  assert_near(v.pt.motor.losses.iron_w_per_radps_k, want.iron_w_per_radps_k);

  /* a reference machine per drive unit, whatever the envelope's power */
  assert_ok(load_replaced(4,
                          MOTOR_LOSS("", "generic=\"true\" scale=\"1.1\""
                                         " reference_power_w=\"150000\""
                                         " drive_units=\"2\""),
                          &v, &err),
            &err);
  aev_motor_losses_generic(230, 75000, 1.1, 150000, 2, &want);
  assert_near(v.pt.motor.losses.generic_reference_power_w, 150000);
  assert_int_equal(v.pt.motor.losses.units, 2);
  assert_near(v.pt.motor.losses.fixed_w, want.fixed_w);
  assert_near(v.pt.motor.losses.fixed_w, 2 * 0.0015 * 1.1 * 150000);
  assert_near(v.pt.motor.losses.copper_w_per_nm2, want.copper_w_per_nm2);
  assert_near(v.pt.motor.losses.iron_w_per_radps_k, want.iron_w_per_radps_k);
  assert_ok(aev_vehicle_validate(&v, "reference", &err), &err);

  /* explicit coefficients, the exponent defaulting to 1.5 */
  assert_ok(load_replaced(4,
                          MOTOR_LOSS("", "fixed_w=\"100\""
                                         " copper_w_per_nm2=\"0.1\""
                                         " iron_w_per_radps_k=\"0.05\""),
                          &v, &err),
            &err);
  assert_int_equal(v.pt.motor.losses.enabled, 1);
  assert_near(v.pt.motor.losses.fixed_w, 100);
  assert_near(v.pt.motor.losses.copper_w_per_nm2, 0.1);
  assert_near(v.pt.motor.losses.iron_w_per_radps_k, 0.05);
  assert_near(v.pt.motor.losses.iron_exponent, 1.5);
  assert_near(v.pt.motor.losses.generic_scale, 0);
  assert_ok(load_replaced(4,
                          MOTOR_LOSS("", "generic=\"false\" fixed_w=\"0\""
                                         " copper_w_per_nm2=\"0\""
                                         " iron_w_per_radps_k=\"0.05\""
                                         " iron_exponent=\"2\""),
                          &v, &err),
            &err);
  assert_near(v.pt.motor.losses.iron_exponent, 2);
  assert_ok(aev_vehicle_validate(&v, "explicit", &err), &err);
  /* without <loss_model>, none */
  assert_ok(load_replaced(0, NULL, &v, &err), &err);
  assert_int_equal(v.pt.motor.losses.enabled, 0);
}

static void test_charger(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  assert_ok(load_replaced(0, NULL, &v, &err), &err);
  assert_near(v.charger_efficiency, 1.0); /* no element: 1 */
  assert_ok(load_inserted(6, "  <charger efficiency=\"0.9\"/>", &v, &err),
            &err);
  assert_near(v.charger_efficiency, 0.9);
  assert_ok(load_inserted(6, "  <charger efficiency=\"1\"/>", &v, &err), &err);
  assert_near(v.charger_efficiency, 1.0);
  expect_error(load_inserted(6, "  <charger efficiency=\"0\"/>", &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:7: <charger> attribute 'efficiency' = 0: must be in "
               "(0, 1]");
  expect_error(load_inserted(6, "  <charger efficiency=\"1.5\"/>", &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:7: <charger> attribute 'efficiency' = 1.5: must be in "
               "(0, 1]");
  expect_error(load_inserted(6, "  <charger/>", &v, &err), AEV_ERR_MISSING,
               &err, "t.xml:7: <charger> attribute 'efficiency' is missing");
  expect_error(load_inserted(6, "  <charger efficiency=\"90%\"/>", &v, &err),
               AEV_ERR_PARSE, &err,
               "t.xml:7: <charger> attribute 'efficiency': expected a number, "
               "got '90%'");
  /* and by aev_vehicle_set, held to the same rule */
  assert_ok(load_replaced(0, NULL, &v, &err), &err);
  assert_ok(aev_vehicle_set(&v, "charger.efficiency", "0.85", &err), &err);
  assert_near(v.charger_efficiency, 0.85);
  set_fails(&v, "charger.efficiency", "0", AEV_ERR_RANGE,
            "parameter 'charger.efficiency' = 0: must be in (0, 1]");
  set_fails(&v, "charger.efficiency", "1.5", AEV_ERR_RANGE,
            "parameter 'charger.efficiency' = 1.5: must be in (0, 1]");
}

static void test_epa_generic_file(void **state) {
  const char *path = AEV_SOURCE_DIR "/vehicles/epa-generic.xml";
  FILE *f = fopen(path, "r");
  aev_vehicle v;
  aev_motor_losses want;
  aev_error err;
  (void)state;
  if (!f) skip();
  fclose(f);
  assert_ok(aev_vehicle_load(path, &v, &err), &err);
  assert_string_equal(v.id, "epa-generic");
  assert_int_equal(v.pt.body.coastdown, 1);
  assert_near(v.pt.body.mass_kg, 4000 * LB_KG);
  assert_near(v.pt.body.coast_a_n, 30 * LBF_N);
  assert_near(v.pt.body.coast_b_n_per_mps, 0.2 * LBF_N / MPH_MPS);
  assert_near(v.pt.body.coast_c_n_per_mps2,
              0.018 * LBF_N / (MPH_MPS * MPH_MPS));
  /* the generic loss model on the file's envelope, at its (fitted) scale */
  const aev_motor_params *m = &v.pt.motor;
  assert_int_equal(m->losses.enabled, 1);
  assert_true(m->losses.generic_scale > 0);
  memset(&want, 0, sizeof want);
  aev_motor_losses_generic(
      m->max_torque_nm, m->max_power_w, m->losses.generic_scale,
      m->losses.generic_reference_power_w, m->losses.units, &want);
  assert_near(m->losses.copper_w_per_nm2, want.copper_w_per_nm2);
  assert_near(m->losses.iron_w_per_radps_k, want.iron_w_per_radps_k);
  assert_near(m->losses.fixed_w, want.fixed_w);
  assert_near(m->losses.iron_exponent, 1.5);
  assert_int_equal(m->map.n_speed, 0);
  /* a <charger> is given: not the default */
  assert_true(v.charger_efficiency > 0 && v.charger_efficiency < 1);
  assert_ok(aev_vehicle_validate(&v, path, &err), &err);
}

/* <road_load> on line 3, inside the <body> of line 2. */
static void test_road_load_errors(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  /* one form or the other */
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD(" mass_kg=\"1549\"",
                                            "a_n=\"133\" b_lbf_per_mph=\"0.2\""
                                            " c_lbf_per_mph2=\"0.018\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:3: <road_load> mixes the SI attributes (a_n, "
               "b_n_per_mps, c_n_per_mps2) and the US ones (a_lbf, "
               "b_lbf_per_mph, c_lbf_per_mph2): give one form");
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD("", US_ABC " etw_lb=\"4000\""
                                                       " c_n_per_mps2=\"0.4\""),
                             &v, &err),
               AEV_ERR_RANGE, &err, "t.xml:3: <road_load> mixes");
  /* complete */
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD(" mass_kg=\"1549\"",
                                            "a_n=\"133\" b_n_per_mps=\"2\""),
                             &v, &err),
               AEV_ERR_MISSING, &err,
               "t.xml:3: <road_load> attribute 'c_n_per_mps2' is missing");
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD("", "a_lbf=\"30\""
                                                " c_lbf_per_mph2=\"0.018\""
                                                " etw_lb=\"4000\""),
                             &v, &err),
               AEV_ERR_MISSING, &err,
               "t.xml:3: <road_load> attribute 'b_lbf_per_mph' is missing");
  expect_error(
      load_replaced(2, BODY_ROAD_LOAD(" mass_kg=\"1549\"", ""), &v, &err),
      AEV_ERR_MISSING, &err, "t.xml:3: <road_load> attribute 'a_n' is missing");
  /* the mass once */
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD(" mass_kg=\"1549\"",
                                            US_ABC " etw_lb=\"4000\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:3: <road_load> attribute 'etw_lb': the mass is given "
               "twice (<body mass_kg> too)");
  /* etw_lb only with the US form */
  expect_error(
      load_replaced(2, BODY_ROAD_LOAD("", SI_ABC " etw_lb=\"4000\""), &v, &err),
      AEV_ERR_RANGE, &err,
      "t.xml:3: <road_load> attribute 'etw_lb': goes with the US "
      "form; with a_n, b_n_per_mps and c_n_per_mps2 give <body "
      "mass_kg>");
  /* numbers and ranges */
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD(" mass_kg=\"1549\"",
                                            "a_n=\"abc\" b_n_per_mps=\"2\""
                                            " c_n_per_mps2=\"0.4\""),
                             &v, &err),
               AEV_ERR_PARSE, &err,
               "t.xml:3: <road_load> attribute 'a_n': expected a number, got "
               "'abc'");
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD("", "a_lbf=\"-30\""
                                                " b_lbf_per_mph=\"0.2\""
                                                " c_lbf_per_mph2=\"0.018\""
                                                " etw_lb=\"4000\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:3: <road_load> attribute 'a_lbf' = -30: must be >= 0");
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD(" mass_kg=\"1549\"",
                                            "a_n=\"133\" b_n_per_mps=\"2\""
                                            " c_n_per_mps2=\"-0.4\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:3: <road_load> attribute 'c_n_per_mps2' = -0.4: must "
               "be >= 0");
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD(" mass_kg=\"1549\"",
                                            "a_n=\"133\" b_n_per_mps=\"inf\""
                                            " c_n_per_mps2=\"0.4\""),
                             &v, &err),
               AEV_ERR_PARSE, &err,
               "t.xml:3: <road_load> attribute 'b_n_per_mps': expected a "
               "number, got 'inf'");
  expect_error(
      load_replaced(2, BODY_ROAD_LOAD("", US_ABC " etw_lb=\"0\""), &v, &err),
      AEV_ERR_RANGE, &err,
      "t.xml:3: <road_load> attribute 'etw_lb' = 0: must be > 0");
  /* structure */
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD(" mass_kg=\"1549\"",
                                            SI_ABC " d_n_per_mps3=\"0\""),
                             &v, &err),
               AEV_ERR_PARSE, &err,
               "t.xml:3: <road_load> has unknown attribute 'd_n_per_mps3' "
               "(accepted: a_n, b_n_per_mps, c_n_per_mps2, a_lbf, "
               "b_lbf_per_mph, c_lbf_per_mph2, etw_lb)");
  expect_error(
      load_replaced(2,
                    "  <body mass_kg=\"1549\" wheel_radius_m=\"0.284\">"
                    "\n    <road_load " SI_ABC "/>"
                    "\n    <road_load " SI_ABC "/>\n  </body>",
                    &v, &err),
      AEV_ERR_PARSE, &err,
      "t.xml:4: <body> has a second <road_load> element (the first "
      "is on line 3)");
}

/* <road_load> replaces some attributes of <body> and makes others optional. */
static void test_road_load_body_attributes(void **state) {
  static const char *const names[] = {"drag_coefficient", "frontal_area_m2",
                                      "rolling_f0"};
  char body[512], want[256];
  aev_vehicle v;
  aev_error err;
  size_t i;
  (void)state;
  /* The eq. (9)-(10) coefficients are not allowed with a coast-down; the
   * message has the line of <body> (line 2), where the attribute is. */
  for (i = 0; i < sizeof names / sizeof names[0]; i++) {
    snprintf(body, sizeof body,
             "  <body mass_kg=\"1549\" wheel_radius_m=\"0.284\" %s=\"0.5\">\n"
             "    <road_load " SI_ABC "/>\n"
             "  </body>",
             names[i]);
    snprintf(want, sizeof want,
             "t.xml:2: <body> attribute '%s': not used with <road_load>, "
             "which replaces the rolling and aerodynamic terms: remove one",
             names[i]);
    expect_error(load_replaced(2, body, &v, &err), AEV_ERR_RANGE, &err, want);
  }
  /* rolling_f1, rolling_f4 and air_density_kg_m3 would be ignored with a
   * coast-down: errors too, not silently dropped */
  expect_error(load_replaced(
                   2,
                   BODY_ROAD_LOAD(" mass_kg=\"1549\" rolling_f1=\"0\"", SI_ABC),
                   &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:2: <body> attribute 'rolling_f1': not used with "
               "<road_load>");
  expect_error(load_replaced(2,
                             BODY_ROAD_LOAD(" mass_kg=\"1549\""
                                            " air_density_kg_m3=\"1.2\"",
                                            SI_ABC),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:2: <body> attribute 'air_density_kg_m3': not used with "
               "<road_load>");
  /* no mass: neither <body mass_kg> nor <road_load etw_lb> */
  expect_error(load_replaced(2, BODY_ROAD_LOAD("", US_ABC), &v, &err),
               AEV_ERR_MISSING, &err,
               "t.xml:2: <body> attribute 'mass_kg' is missing (or give "
               "<road_load etw_lb>)");
  expect_error(load_replaced(2,
                             "  <body wheel_radius_m=\"0.284\""
                             " frontal_area_m2=\"1.87\""
                             " drag_coefficient=\"0.42\""
                             " rolling_f0=\"0.021\"/>",
                             &v, &err),
               AEV_ERR_MISSING, &err,
               "t.xml:2: <body> attribute 'mass_kg' is missing (or give "
               "<road_load etw_lb>)");
  /* without <road_load>, each of the eq. (9)-(10) coefficients is required */
  expect_error(load_replaced(2,
                             "  <body mass_kg=\"1549\" wheel_radius_m=\"0.284\""
                             " frontal_area_m2=\"1.87\" rolling_f0=\"0.021\"/>",
                             &v, &err),
               AEV_ERR_MISSING, &err,
               "t.xml:2: <body> attribute 'drag_coefficient' is missing (or "
               "give <road_load> coast-down coefficients instead)");
  expect_error(
      load_replaced(2,
                    "  <body mass_kg=\"1549\" wheel_radius_m=\"0.284\""
                    " drag_coefficient=\"0.42\" rolling_f0=\"0.021\"/>",
                    &v, &err),
      AEV_ERR_MISSING, &err,
      "t.xml:2: <body> attribute 'frontal_area_m2' is missing (or "
      "give <road_load> coast-down coefficients instead)");
  expect_error(load_replaced(2,
                             "  <body mass_kg=\"1549\" wheel_radius_m=\"0.284\""
                             " frontal_area_m2=\"1.87\""
                             " drag_coefficient=\"0.42\"/>",
                             &v, &err),
               AEV_ERR_MISSING, &err,
               "t.xml:2: <body> attribute 'rolling_f0' is missing (or give "
               "<road_load> coast-down coefficients instead)");
  /* and the wheel radius is required in either case */
  expect_error(load_replaced(2,
                             "  <body mass_kg=\"1549\">\n"
                             "    <road_load " SI_ABC "/>\n"
                             "  </body>",
                             &v, &err),
               AEV_ERR_MISSING, &err,
               "t.xml:2: <body> attribute 'wheel_radius_m' is missing");
}

/* <loss_model> on line 5, inside the <motor> of line 4. */
static void test_loss_model_errors(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  /* generic or coefficients, not both */
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "generic=\"true\""
                                            " copper_w_per_nm2=\"0.1\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_model> attribute 'copper_w_per_nm2': not used "
               "with generic=\"true\", which makes the coefficients from "
               "the motor's envelope (it takes scale and reference_power_w "
               "only)");
  expect_error(
      load_replaced(4, MOTOR_LOSS("", "generic=\"true\" iron_exponent=\"2\""),
                    &v, &err),
      AEV_ERR_RANGE, &err,
      "t.xml:5: <loss_model> attribute 'iron_exponent': not used with "
      "generic=\"true\"");
  /* etw_lb alone means the US form: its first coefficient is missing */
  expect_error(
      load_replaced(2, BODY_ROAD_LOAD("", "etw_lb=\"4000\""), &v, &err),
      AEV_ERR_MISSING, &err,
      "t.xml:3: <road_load> attribute 'a_lbf' is missing");
  /* without generic, the three coefficients */
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "fixed_w=\"100\""
                                            " iron_w_per_radps_k=\"0.05\""),
                             &v, &err),
               AEV_ERR_MISSING, &err,
               "t.xml:5: <loss_model> attribute 'copper_w_per_nm2' is "
               "missing (or give generic=\"true\")");
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "generic=\"false\" fixed_w=\"100\""
                                            " copper_w_per_nm2=\"0.1\""),
                             &v, &err),
               AEV_ERR_MISSING, &err,
               "t.xml:5: <loss_model> attribute 'iron_w_per_radps_k' is "
               "missing (or give generic=\"true\")");
  expect_error(load_replaced(4, MOTOR_LOSS("", ""), &v, &err), AEV_ERR_MISSING,
               &err,
               "t.xml:5: <loss_model> attribute 'fixed_w' is missing (or give "
               "generic=\"true\")");
  /* reference_power_w > 0, and only with generic */
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "fixed_w=\"100\""
                                            " copper_w_per_nm2=\"0.1\""
                                            " iron_w_per_radps_k=\"0.05\""
                                            " reference_power_w=\"150000\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_model> attribute 'reference_power_w': goes "
               "with generic=\"true\"");
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "generic=\"true\""
                                            " reference_power_w=\"0\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_model> attribute 'reference_power_w' = 0: "
               "must be > 0");
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "generic=\"true\""
                                            " reference_power_w=\"150 kW\""),
                             &v, &err),
               AEV_ERR_PARSE, &err,
               "t.xml:5: <loss_model> attribute 'reference_power_w': "
               "expected a number, got '150 kW'");
  /* scale > 0, and only with generic */
  expect_error(load_replaced(4, MOTOR_LOSS("", "generic=\"true\" scale=\"0\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_model> attribute 'scale' = 0: must be > 0");
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "generic=\"true\" scale=\"-0.5\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_model> attribute 'scale' = -0.5: must be > 0");
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "scale=\"2\" fixed_w=\"100\""
                                            " copper_w_per_nm2=\"0.1\""
                                            " iron_w_per_radps_k=\"0.05\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_model> attribute 'scale': goes with "
               "generic=\"true\"");
  /* values */
  expect_error(
      load_replaced(4, MOTOR_LOSS("", "generic=\"yes\""), &v, &err),
      AEV_ERR_PARSE, &err,
      "t.xml:5: <loss_model> attribute 'generic': expected true, false, 1 or "
      "0, got 'yes'");
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "fixed_w=\"-1\""
                                            " copper_w_per_nm2=\"0.1\""
                                            " iron_w_per_radps_k=\"0.05\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_model> attribute 'fixed_w' = -1: must be >= 0");
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "fixed_w=\"100\""
                                            " copper_w_per_nm2=\"0.1\""
                                            " iron_w_per_radps_k=\"0.05\""
                                            " iron_exponent=\"0\""),
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_model> attribute 'iron_exponent' = 0: must be "
               "> 0");
  expect_error(load_replaced(4,
                             MOTOR_LOSS("", "fixed_w=\"100\""
                                            " copper_w_per_nm2=\"x\""
                                            " iron_w_per_radps_k=\"0.05\""),
                             &v, &err),
               AEV_ERR_PARSE, &err,
               "t.xml:5: <loss_model> attribute 'copper_w_per_nm2': expected "
               "a number, got 'x'");
}

/* <loss_model> replaces the motor's efficiency and its map. */
static void test_loss_model_motor_attributes(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  /* The message has the line of <motor> (line 4), where the attribute is. */
  expect_error(
      load_replaced(4, MOTOR_LOSS(" efficiency=\"0.9\"", "generic=\"true\""),
                    &v, &err),
      AEV_ERR_RANGE, &err,
      "t.xml:4: <motor> attribute 'efficiency': not used with <loss_model>: "
      "remove one");
  /* with an efficiency map, after the <loss_model> or before it: the line
   * is that of <loss_model> */
  expect_error(load_replaced(4,
                             MOTOR_NO_EFFICIENCY_OPEN
                             "    <loss_model generic=\"true\"/>\n" MAP_2X2
                             "  </motor>",
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_model> and <efficiency_map> both describe the "
               "motor's losses: give one");
  expect_error(load_replaced(4,
                             MOTOR_NO_EFFICIENCY_OPEN MAP_2X2
                             "    <loss_model generic=\"true\"/>\n"
                             "  </motor>",
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:9: <loss_model> and <efficiency_map> both describe");
  /* neither an efficiency nor a loss model */
  expect_error(load_replaced(4,
                             "  <motor max_torque_nm=\"230\""
                             " rated_torque_nm=\"95.5\" max_power_w=\"75000\""
                             " rated_power_w=\"30000\" rated_speed_rpm=\"3000\""
                             " max_speed_rpm=\"8000\"/>",
                             &v, &err),
               AEV_ERR_MISSING, &err,
               "t.xml:4: <motor> attribute 'efficiency' is missing (or give "
               "<efficiency_map>, <loss_model> or <loss_map>)");
  /* an efficiency map replaces the efficiency too: a map alone loads; a
   * map with the attribute is refused (the attribute would be read and
   * never used), on the line of <motor> */
  assert_ok(
      load_replaced(4, MOTOR_NO_EFFICIENCY_OPEN MAP_2X2 "  </motor>", &v, &err),
      &err);
  assert_int_equal(v.pt.motor.map.n_torque, 2);
  assert_near(v.pt.motor.efficiency, 1.0); /* unused, kept valid */
  expect_error(
      load_replaced(4,
                    "  <motor max_torque_nm=\"230\""
                    " rated_torque_nm=\"95.5\" max_power_w=\"75000\""
                    " rated_power_w=\"30000\" rated_speed_rpm=\"3000\""
                    " max_speed_rpm=\"8000\" efficiency=\"0.3\">\n" MAP_2X2
                    "  </motor>",
                    &v, &err),
      AEV_ERR_RANGE, &err,
      "t.xml:4: <motor> attribute 'efficiency': not used with "
      "<efficiency_map>: remove one");
  /* a second <loss_model> */
  expect_error(load_replaced(4,
                             MOTOR_NO_EFFICIENCY_OPEN
                             "    <loss_model generic=\"true\"/>\n"
                             "    <loss_model generic=\"true\"/>\n"
                             "  </motor>",
                             &v, &err),
               AEV_ERR_PARSE, &err,
               "t.xml:6: <motor> has a second <loss_model> element (the first "
               "is on line 5)");
}

#define LOSS_MAP_3X2                                                           \
  "    <loss_map speeds_rpm=\"0 6000\" torques_nm=\"-200 0 200\">\n"           \
  "      <row loss_w=\"400 1200\"/>\n"                                         \
  "      <row loss_w=\"100 500\"/>\n"                                          \
  "      <row loss_w=\"600 2000\"/>\n"                                         \
  "    </loss_map>\n"

/* <loss_map>: a measured loss table over both quadrants. */
static void test_loss_map(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  assert_ok(load_replaced(4, MOTOR_NO_EFFICIENCY_OPEN LOSS_MAP_3X2 "  </motor>",
                          &v, &err),
            &err);
  const aev_motor_params *m = &v.pt.motor;
  assert_int_equal(m->loss_map.n_torque, 3);
  assert_int_equal(m->loss_map.n_speed, 2);
  double w = 6000.0 * 2.0 * 3.14159265358979323846 / 60.0; /* 628.3 rad/s */
  /* table points: motoring at 200 N m, generating at -200 N m */
  assert_true(fabs(aev_motor_loss_w(m, 200.0, w) - 2000.0) < 1e-9);
  assert_true(fabs(aev_motor_loss_w(m, -200.0, w) - 1200.0) < 1e-9);
  /* bilinear: T = 100 (half way 0..200), w half way: (100 + 500 + 600 +
   * 2000) / 4 = 800 W */
  assert_true(fabs(aev_motor_loss_w(m, 100.0, w / 2.0) - 800.0) < 1e-9);
  /* no loss at zero torque; clamped beyond the axes */
  assert_true(aev_motor_loss_w(m, 0.0, w) == 0.0);
  assert_true(fabs(aev_motor_loss_w(m, 400.0, 2.0 * w) - 2000.0) < 1e-9);
  /* reverse rotation mirrors the torque: motoring in reverse is T < 0 */
  assert_true(fabs(aev_motor_loss_w(m, -200.0, -w) - 2000.0) < 1e-9);
  /* efficiency from the loss: motoring P / (P + L), generating (P - L) / P */
  double p = 200.0 * w;
  assert_true(fabs(aev_motor_efficiency(m, 200.0, w) - p / (p + 2000.0)) <
              1e-12);
  assert_true(fabs(aev_motor_efficiency(m, -200.0, w) - (p - 1200.0) / p) <
              1e-12);
  /* errors */
  expect_error(
      load_replaced(4,
                    "  <motor max_torque_nm=\"230\""
                    " rated_torque_nm=\"95.5\" max_power_w=\"75000\""
                    " rated_power_w=\"30000\" rated_speed_rpm=\"3000\""
                    " max_speed_rpm=\"8000\" efficiency=\"0.9\">\n" LOSS_MAP_3X2
                    "  </motor>",
                    &v, &err),
      AEV_ERR_RANGE, &err,
      "t.xml:4: <motor> attribute 'efficiency': not used with "
      "<loss_map>: remove one");
  expect_error(load_replaced(4,
                             MOTOR_NO_EFFICIENCY_OPEN
                             "    <loss_model generic=\"true\"/>\n" LOSS_MAP_3X2
                             "  </motor>",
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "<loss_map> and <loss_model> both describe the motor's losses");
  expect_error(load_replaced(4,
                             MOTOR_NO_EFFICIENCY_OPEN
                             "    <loss_map speeds_rpm=\"0 6000\""
                             " torques_nm=\"0 -200\">\n"
                             "      <row loss_w=\"1 1\"/>\n"
                             "      <row loss_w=\"1 1\"/>\n"
                             "    </loss_map>\n  </motor>",
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_map> attribute 'torques_nm' must be strictly "
               "increasing: entry 2 = -200 follows 0");
  expect_error(load_replaced(4,
                             MOTOR_NO_EFFICIENCY_OPEN
                             "    <loss_map speeds_rpm=\"0 6000\""
                             " torques_nm=\"-200 200\">\n"
                             "      <row loss_w=\"1 -1\"/>\n"
                             "      <row loss_w=\"1 1\"/>\n"
                             "    </loss_map>\n  </motor>",
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:6: <row> attribute 'loss_w' entry 2 = -1: must be >= 0");
  expect_error(load_replaced(4,
                             MOTOR_NO_EFFICIENCY_OPEN
                             "    <loss_map speeds_rpm=\"0 6000\""
                             " torques_nm=\"-200 200\">\n"
                             "      <row loss_w=\"1 1\"/>\n"
                             "    </loss_map>\n  </motor>",
                             &v, &err),
               AEV_ERR_RANGE, &err,
               "t.xml:5: <loss_map> has 1 <row> elements, expected 2 (one per "
               "entry of 'torques_nm')");
  /* a row holds its values in its attribute only (line 6: the first row) */
  const char *const contents[] = {"7", "<![CDATA[7]]>", "<y/>"};
  const char *const messages[] = {
      "t.xml:6: <row> contains text '7': values go in attributes",
      "t.xml:6: <row> contains text '7': values go in attributes",
      "t.xml:6: <row> has unknown element <y> (it takes no child elements)"};
  for (int i = 0; i < 3; i++) {
    char text[1024];
    snprintf(text, sizeof text,
             MOTOR_NO_EFFICIENCY_OPEN
             "    <loss_map speeds_rpm=\"0 6000\" torques_nm=\"-200 200\">\n"
             "      <row loss_w=\"100 500\">%s</row>\n"
             "      <row loss_w=\"100 500\"/>\n"
             "    </loss_map>\n  </motor>",
             contents[i]);
    expect_error(load_replaced(4, text, &v, &err), AEV_ERR_PARSE, &err,
                 messages[i]);
  }
}

/* <loss_model drive_units>: 1 or 2. */
static void test_loss_model_drive_units(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  assert_ok(load_replaced(4,
                          MOTOR_LOSS("", "generic=\"true\" drive_units=\"2\""),
                          &v, &err),
            &err);
  assert_int_equal(v.pt.motor.losses.units, 2);
  assert_ok(load_replaced(4, MOTOR_LOSS("", "generic=\"true\""), &v, &err),
            &err);
  assert_int_equal(v.pt.motor.losses.units, 1);
  expect_error(
      load_replaced(4, MOTOR_LOSS("", "generic=\"true\" drive_units=\"3\""), &v,
                    &err),
      AEV_ERR_RANGE, &err,
      "t.xml:5: <loss_model> attribute 'drive_units' = 3: must be 1 "
      "or 2");
}

/* vehicles/epa-generic.xml, the validate assumptions: a coast-down body and
 * a generic reference-unit loss model. */
static void load_epa_generic(aev_vehicle *v) {
  aev_error err;
  assert_ok(
      aev_vehicle_load(AEV_SOURCE_DIR "/vehicles/epa-generic.xml", v, &err),
      &err);
}

/* aev_vehicle_validate on a coast-down or a loss model set in code. */
static void test_validate_coastdown_and_losses(void **state) {
  aev_vehicle v, w;
  aev_error err;
  (void)state;
  load_epa_generic(&v);
  assert_ok(aev_vehicle_validate(&v, "x", &err), &err);
  w = v;
  w.pt.body.coast_a_n = -1.0;
  expect_error(aev_vehicle_validate(&w, "x", &err), AEV_ERR_RANGE, &err,
               "x: <road_load> attribute 'a_n' = -1: must be finite and >= 0");
  w = v;
  w.pt.body.coast_b_n_per_mps = NAN;
  expect_error(aev_vehicle_validate(&w, "x", &err), AEV_ERR_RANGE, &err,
               "<road_load> attribute 'b_n_per_mps' = nan: must be finite");
  w = v;
  w.pt.motor.losses.copper_w_per_nm2 = -0.1;
  expect_error(aev_vehicle_validate(&w, "x", &err), AEV_ERR_RANGE, &err,
               "<loss_model> attribute 'copper_w_per_nm2' = -0.1: must be "
               "finite and >= 0");
  w = v;
  w.pt.motor.losses.units = 3;
  expect_error(aev_vehicle_validate(&w, "x", &err), AEV_ERR_RANGE, &err,
               "<loss_model> attribute 'drive_units' = 3: must be 1 or 2");
}

/* <brakes regen_share>: instead of regen_efficiency, exactly one. */
static void test_regen_share_xml(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  load_epa_generic(&v);
  assert_near(v.pt.brakes.regen_share, 1.0);
  assert_near(v.pt.brakes.regen_efficiency, 0.0); /* unused, left valid */
  set_fails(&v, "brakes.regen_efficiency", "0.5", AEV_ERR_ARGUMENT,
            "parameter 'brakes.regen_efficiency': not used by this vehicle, "
            "whose brakes have regen_share");
  assert_ok(aev_vehicle_set(&v, "brakes.regen_share", "0.6", &err), &err);
  assert_near(v.pt.brakes.regen_share, 0.6);
  /* the paper's form leaves regen_share 0 (unused) */
  assert_ok(load_replaced(0, NULL, &v, &err), &err);
  assert_near(v.pt.brakes.regen_share, 0.0);
  const char *both = "<aev-vehicle id=\"b\">\n"
                     "  <body mass_kg=\"1549\" wheel_radius_m=\"0.284\""
                     " frontal_area_m2=\"1.87\" drag_coefficient=\"0.42\""
                     " rolling_f0=\"0.021\"/>\n"
                     "  <transmission gear_ratio=\"4.5\" efficiency=\"0.9\"/>\n"
                     "  <motor max_torque_nm=\"230\" rated_torque_nm=\"95.5\""
                     " max_power_w=\"75000\" rated_power_w=\"30000\""
                     " rated_speed_rpm=\"3000\" max_speed_rpm=\"8000\""
                     " efficiency=\"0.9\"/>\n"
                     "  <battery capacity_ah=\"216\" nominal_voltage_v=\"360\""
                     " internal_resistance_ohm=\"0\" soc_initial=\"0.9\""
                     " soc_min=\"0.1\"/>\n"
                     "  <brakes max_friction_force_n=\"800\" %s/>\n"
                     "</aev-vehicle>\n";
  char xml[2048];
  snprintf(xml, sizeof xml, both, "regen_share=\"0.9\"");
  assert_ok(aev_vehicle_load_string(xml, "s.xml", &v, &err), &err);
  assert_near(v.pt.brakes.regen_share, 0.9);
  snprintf(xml, sizeof xml, both,
           "regen_efficiency=\"0.5\" regen_share=\"0.9\"");
  expect_error(aev_vehicle_load_string(xml, "s.xml", &v, &err), AEV_ERR_RANGE,
               &err,
               "s.xml:6: <brakes> attribute 'regen_share': not used with "
               "regen_efficiency, which sets the regen share another way: "
               "give one");
  snprintf(xml, sizeof xml, both, "");
  expect_error(aev_vehicle_load_string(xml, "s.xml", &v, &err), AEV_ERR_MISSING,
               &err,
               "s.xml:6: <brakes> attribute 'regen_efficiency' is missing (or "
               "give regen_share)");
  snprintf(xml, sizeof xml, both, "regen_share=\"0\"");
  expect_error(aev_vehicle_load_string(xml, "s.xml", &v, &err), AEV_ERR_RANGE,
               &err,
               "s.xml:6: <brakes> attribute 'regen_share' = 0: must be in "
               "(0, 1]");
  snprintf(xml, sizeof xml, both, "regen_share=\"1.5\"");
  expect_error(aev_vehicle_load_string(xml, "s.xml", &v, &err), AEV_ERR_RANGE,
               &err,
               "s.xml:6: <brakes> attribute 'regen_share' = 1.5: must be");
}

/* --set on a coast-down / generic-loss vehicle: replaced parameters are
 * refused, and the generic losses follow a new envelope. */
static void test_set_coastdown_and_losses(void **state) {
  aev_vehicle v;
  aev_error err;
  (void)state;
  load_epa_generic(&v);
  set_fails(&v, "body.drag_coefficient", "0.3", AEV_ERR_ARGUMENT,
            "parameter 'body.drag_coefficient': not used by this vehicle, "
            "whose <road_load> replaces the rolling and aerodynamic terms");
  set_fails(&v, "motor.efficiency", "0.9", AEV_ERR_ARGUMENT,
            "parameter 'motor.efficiency': not used by this vehicle, whose "
            "motor has a <loss_model>");
  /* an efficiency map replaces it as well */
  aev_vehicle mapped;
  assert_ok(load_replaced(4, MOTOR_NO_EFFICIENCY_OPEN MAP_2X2 "  </motor>",
                          &mapped, &err),
            &err);
  set_fails(&mapped, "motor.efficiency", "0.5", AEV_ERR_ARGUMENT,
            "parameter 'motor.efficiency': not used by this vehicle, whose "
            "motor has an <efficiency_map>");
  /* a value out of range is named as such first, as for the other keys */
  set_fails(&mapped, "motor.efficiency", "2", AEV_ERR_RANGE,
            "parameter 'motor.efficiency' = 2: must be in (0, 1]");
  /* An OCV table replaces nominal_voltage_v as the open-circuit voltage,
   * but not where aevsim sumo converts the charge to Wh (battery.xml's
   * capacities, src/app/couple.c): the override stays allowed. */
  aev_vehicle with_ocv;
  assert_ok(load_replaced(5,
                          BATTERY_OPEN "    <ocv soc=\"0 1\""
                                       " voltage_v=\"300 400\"/>\n"
                                       "  </battery>",
                          &with_ocv, &err),
            &err);
  assert_ok(
      aev_vehicle_set(&with_ocv, "battery.nominal_voltage_v", "400", &err),
      &err);
  assert_near(with_ocv.pt.battery.nominal_voltage_v, 400);
  /* the file's generic model is a 150 kW reference machine: twice the
   * peak power at the same peak torque leaves its fixed losses, and doubles
   * the base speed, so the reference machine's torque at it halves and its
   * copper coefficient is four times as large */
  double fixed = v.pt.motor.losses.fixed_w;
  double copper = v.pt.motor.losses.copper_w_per_nm2;
  assert_true(v.pt.motor.losses.generic_reference_power_w == 150000.0);
  assert_ok(aev_vehicle_set(&v, "motor.max_power_w", "372000", &err), &err);
  assert_true(fabs(v.pt.motor.losses.fixed_w - fixed) < 1e-9 * fixed);
  assert_true(fabs(v.pt.motor.losses.copper_w_per_nm2 - 4.0 * copper) <
              1e-9 * copper);
  assert_true(v.pt.motor.losses.generic_reference_power_w == 150000.0);
  /* without a reference the losses are shares of the peak power: twice
   * the power, twice the fixed losses */
  assert_ok(load_replaced(4, MOTOR_LOSS("", "generic=\"true\""), &v, &err),
            &err);
  fixed = v.pt.motor.losses.fixed_w;
  assert_ok(aev_vehicle_set(&v, "motor.max_power_w", "150000", &err), &err);
  assert_true(fabs(v.pt.motor.losses.fixed_w - 2.0 * fixed) < 1e-9 * fixed);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_base_fields_and_defaults),
      cmocka_unit_test(test_full_optional_values),
      cmocka_unit_test(test_regen_booleans),
      cmocka_unit_test(test_paper_file),
      cmocka_unit_test(test_efficiency_map),
      cmocka_unit_test(test_ocv_table),
      cmocka_unit_test(test_missing_file),
      cmocka_unit_test(test_directory_is_not_a_file),
      cmocka_unit_test(test_file_error_names_path),
      cmocka_unit_test(test_long_paths),
      cmocka_unit_test(test_malformed_unclosed_tag),
      cmocka_unit_test(test_malformed_attribute),
      cmocka_unit_test(test_empty_document),
      cmocka_unit_test(test_wrong_root),
      cmocka_unit_test(test_line_multiline_empty_element),
      cmocka_unit_test(test_line_multiline_element_with_content),
      cmocka_unit_test(test_line_crlf),
      cmocka_unit_test(test_line_paper_file_examples),
      cmocka_unit_test(test_missing_element),
      cmocka_unit_test(test_duplicate_element),
      cmocka_unit_test(test_unknown_element),
      cmocka_unit_test(test_unknown_child_of_leaf),
      cmocka_unit_test(test_text_content),
      cmocka_unit_test(test_unknown_attribute),
      cmocka_unit_test(test_unknown_attribute_optional_element),
      cmocka_unit_test(test_missing_attribute),
      cmocka_unit_test(test_missing_attribute_of_optional_element),
      cmocka_unit_test(test_missing_id),
      cmocka_unit_test(test_non_numeric),
      cmocka_unit_test(test_negative_mass),
      cmocka_unit_test(test_zero_gear_ratio),
      cmocka_unit_test(test_efficiency_above_one),
      cmocka_unit_test(test_regen_efficiency_above_one),
      cmocka_unit_test(test_rotating_mass_factor_below_one),
      cmocka_unit_test(test_bad_boolean),
      cmocka_unit_test(test_soc_min_not_below_soc_max),
      cmocka_unit_test(test_soc_initial_outside_window),
      cmocka_unit_test(test_voltage_limits_order),
      cmocka_unit_test(test_rated_speed_not_below_max),
      cmocka_unit_test(test_rated_torque_above_max),
      cmocka_unit_test(test_fade_speeds_order),
      cmocka_unit_test(test_map_row_wrong_count),
      cmocka_unit_test(test_map_row_count),
      cmocka_unit_test(test_map_value_out_of_range),
      cmocka_unit_test(test_map_axis_not_increasing),
      cmocka_unit_test(test_map_axis_too_short),
      cmocka_unit_test(test_map_row_content),
      cmocka_unit_test(test_too_many_list_entries),
      cmocka_unit_test(test_ocv_counts_differ),
      cmocka_unit_test(test_ocv_soc_invalid),
      cmocka_unit_test(test_null_arguments),
      cmocka_unit_test(test_validate_cross_field),
      cmocka_unit_test(test_validate_single_fields),
      cmocka_unit_test(test_validate_tables),
      cmocka_unit_test(test_set_values),
      cmocka_unit_test(test_set_bad_number),
      cmocka_unit_test(test_set_out_of_range),
      cmocka_unit_test(test_set_unknown_key),
      cmocka_unit_test(test_set_cross_field),
      cmocka_unit_test(test_set_null_arguments),
      cmocka_unit_test(test_road_load_si_and_us),
      cmocka_unit_test(test_loss_model_values),
      cmocka_unit_test(test_charger),
      cmocka_unit_test(test_epa_generic_file),
      cmocka_unit_test(test_road_load_errors),
      cmocka_unit_test(test_road_load_body_attributes),
      cmocka_unit_test(test_loss_model_errors),
      cmocka_unit_test(test_loss_model_motor_attributes),
      cmocka_unit_test(test_loss_map),
      cmocka_unit_test(test_loss_model_drive_units),
      cmocka_unit_test(test_validate_coastdown_and_losses),
      cmocka_unit_test(test_set_coastdown_and_losses),
      cmocka_unit_test(test_regen_share_xml),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
