/* test_couple_run.c - aev_couple_run's contract when a stop is asked for
 * (options' should_stop), on the fake shim (tests/fake_sumo_shim.c) instead
 * of SUMO: a SUMO call of the set-up that fails while a stop is asked for is
 * the interruption (AEV_ERR_INTERRUPTED, setup_interrupted), not a SUMO
 * failure, for any caller of the library; without a stop it is a SUMO
 * failure; a stop between steps is an interruption of the run. Either
 * stop leaves the outputs, saying that the run was stopped (with no step
 * here). */
#define _POSIX_C_SOURCE 200809L /* setenv */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
/* cmocka.h needs the four headers above first. */
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "aev/couple.h"
#include "test_util.h"

#ifndef AEV_TEST_TMPDIR
#define AEV_TEST_TMPDIR "/tmp"
#endif

#define VEHICLE AEV_SOURCE_DIR "/vehicles/paper-aev.xml"

static int stop_now(void *user) {
  (void)user;
  return 1;
}

/* The options of a run on the fake shim's SCRIPT, connected (no sumocfg),
 * its outputs in a folder of its own, emptied first (path in outdir). */
static void fake_options(const char *name, const char *script, char *outdir,
                         size_t size, aev_couple_options *o) {
  static const char *const files[] = {"soc-trace.csv", "battery.xml",
                                      "vehicles.csv", "strandings.csv",
                                      "run.json"};
  char path[512];
  snprintf(outdir, size, "%s/couple-run-%s", AEV_TEST_TMPDIR, name);
  for (size_t i = 0; i < sizeof files / sizeof *files; i++) {
    snprintf(path, sizeof path, "%s/%s", outdir, files[i]);
    unlink(path);
  }
  assert_int_equal(setenv("AEV_FAKE_SUMO", script, 1), 0);
  aev_couple_options_init(o);
  o->backend = AEV_BACKEND_TRACI;
  o->connect_host = "localhost";
  o->connect_port = 1;
  o->vehicle = VEHICLE;
  o->outdir = outdir;
  o->shim_path = AEV_FAKE_SHIM;
}

/* Such a run; a stop asked for from the start when stop is set. */
static aev_status run_fake(const char *name, const char *script, int stop,
                           char *outdir, size_t size, aev_couple_summary *s,
                           aev_error *err) {
  aev_couple_options o;
  fake_options(name, script, outdir, size, &o);
  if (stop) o.should_stop = stop_now;
  return aev_couple_run(&o, s, err);
}

/* dir/name's text (static storage), or "" when it cannot be read. */
static const char *text_of(const char *dir, const char *name) {
  static char text[8192];
  char path[512];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  FILE *f = fopen(path, "rb");
  size_t n = f ? fread(text, 1, sizeof text - 1, f) : 0;
  if (f) fclose(f);
  text[n] = '\0';
  return text;
}

static int exists(const char *dir, const char *name) {
  char path[512];
  struct stat sb;
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return stat(path, &sb) == 0;
}

/* A connection that fails (the fake's start_fail), with a stop asked for
 * or not: the status expected, the call's own message either way, no step;
 * the outputs' folder in dir. */
static void start_failure(const char *name, int stop, aev_status want,
                          char *dir, size_t size) {
  aev_couple_summary s;
  aev_error err;
  aev_status st = run_fake(name, "start_fail=1", stop, dir, size, &s, &err);
  assert_int_equal(st, want);
  assert_int_equal(err.status, want);
  assert_int_equal(s.setup_interrupted, want == AEV_ERR_INTERRUPTED);
  assert_int_equal(s.completed, 0);
  assert_int_equal(s.steps, 0);
  assert_contains(err.message, "cannot connect to SUMO at localhost:1: fake: "
                               "a signal came before SUMO had answered");
}

/* No stop asked for: SUMO's failure, and no output is opened. */
static void test_start_fails(void **state) {
  (void)state;
  char dir[256];
  start_failure("start-fails", 0, AEV_ERR_SUMO, dir, sizeof dir);
  assert_false(exists(dir, "run.json"));
}

/* A stop asked for (a stop signal cut the wait for SUMO's first answer
 * short): the interruption, with the call's message, and the outputs say
 * so: no step, and every file there, with its header only. */
static void test_start_cut_short(void **state) {
  (void)state;
  char dir[256];
  start_failure("start-cut", 1, AEV_ERR_INTERRUPTED, dir, sizeof dir);
  const char *run = text_of(dir, "run.json");
  assert_contains(run, "\"status\": \"incomplete\"");
  assert_contains(run, "\"backend\": \"fake\"");
  assert_contains(run, "\"last_step_s\": null,\n  \"steps\": 0,");
  assert_contains(run, "\"reason\": \"interrupted before the first step: "
                       "cannot connect to SUMO at localhost:1: fake: a "
                       "signal came before SUMO had answered\"");
  assert_contains(text_of(dir, "battery.xml"),
                  "SUMO had answered. No step was finished; see run.json "
                  "-->\n</battery-export>\n");
  assert_string_equal(text_of(dir, "strandings.csv"),
                      "time_s,id,event,edge,pos_m,soc\n");
  assert_non_null(strchr(text_of(dir, "vehicles.csv"), '\n'));
  assert_non_null(strchr(text_of(dir, "soc-trace.csv"), '\n'));
}

/* SUMO answered, and the stop was asked for before the first step: the run
 * is interrupted between steps (after none), not in its set-up. */
static void test_stop_before_first_step(void **state) {
  (void)state;
  char dir[256];
  aev_couple_summary s;
  aev_error err;
  /* SUMO stands at its begin, 3600 s (the fake's at=): the message says
   * so, where it used to give the summary's unset 0.00 s. */
  aev_status st = run_fake("stop-first", "vehicles=2,steps=3610,at=3600", 1,
                           dir, sizeof dir, &s, &err);
  assert_int_equal(st, AEV_ERR_INTERRUPTED);
  assert_int_equal(s.setup_interrupted, 0);
  assert_int_equal(s.steps, 0);
  assert_string_equal(err.message, "interrupted before the first step, at "
                                   "t = 3600.00 s (after 0 steps)");
  assert_contains(text_of(dir, "run.json"),
                  "\"last_step_s\": null,\n  \"steps\": 0,");
}

/* No stop: the run goes to its end. */
static void test_no_stop(void **state) {
  (void)state;
  char dir[256];
  aev_couple_summary s;
  aev_error err;
  aev_status st =
      run_fake("no-stop", "vehicles=2,steps=10", 0, dir, sizeof dir, &s, &err);
  assert_int_equal(st, AEV_OK);
  assert_int_equal(s.completed, 1);
  assert_int_equal(s.setup_interrupted, 0);
  assert_int_equal(s.steps, 10);
}

/* Each vehicle's start and end SoC and distance, by its number (carI). */
typedef struct {
  double soc_start[8], soc_end[8], distance_m[8];
} start_socs;

static int record_start(void *user, const aev_couple_vehicle *v) {
  start_socs *r = user;
  int car = atoi(v->id + 3);
  if (car >= 0 && car < 8) {
    r->soc_start[car] = v->soc_start;
    r->soc_end[car] = v->soc_end;
    r->distance_m[car] = v->distance_m;
  }
  return 0;
}

/* A run whose cars carry SUMO's battery device at the charges of SCRIPT,
 * with the options' sets (n of them) and --on-empty policy: each car's
 * start SoC in r; dir (when not NULL) gets the outdir. */
static aev_status run_charges_policy(const char *name, const char *script,
                                     const char *const *sets, int n,
                                     aev_empty_policy policy, start_socs *r,
                                     aev_couple_summary *s, aev_error *err,
                                     char *dir_out) {
  char dir[256];
  aev_couple_options o;
  fake_options(name, script, dir, sizeof dir, &o);
  o.sets = sets;
  o.n_sets = n;
  o.on_empty = policy;
  o.on_vehicle = record_start;
  o.user = r;
  for (int i = 0; i < 8; i++)
    r->soc_start[i] = r->soc_end[i] = r->distance_m[i] = -1.0;
  aev_status st = aev_couple_run(&o, s, err);
  if (st == AEV_OK) {
    const char *run = text_of(dir, "run.json");
    char want[256];
    snprintf(want, sizeof want,
             "\"start_soc\": {\"from_battery_device\": %ld, "
             "\"from_soc_initial\": %ld, \"battery_device_overridden\": %ld, "
             "\"pack_mismatches\": %ld, \"below_floor\": %ld, "
             "\"above_soc_max\": %ld}",
             s->soc_from_device, s->vehicles_equipped - s->soc_from_device,
             s->soc_device_overridden, s->pack_mismatches, s->soc_below_floor.n,
             s->soc_above_max.n);
    assert_contains(run, want);
  }
  if (dir_out) snprintf(dir_out, 256, "%s", dir);
  return st;
}

static aev_status run_charges(const char *name, const char *script,
                              const char *const *sets, int n, start_socs *r,
                              aev_couple_summary *s, aev_error *err) {
  return run_charges_policy(name, script, sets, n, AEV_EMPTY_STOP, r, s, err,
                            NULL);
}

/* A run of SCRIPT with the options' sets that ends well, the cars' start
 * SoCs want[0..n_want), and the counts of the summary (s). */
static void expect_starts(const char *name, const char *script,
                          const char *const *sets, int n_sets,
                          const double *want, int n_want, long from_device,
                          long overridden, long mismatches,
                          aev_couple_summary *s) {
  start_socs r;
  aev_error err;
  assert_int_equal(run_charges(name, script, sets, n_sets, &r, s, &err),
                   AEV_OK);
  for (int i = 0; i < n_want; i++)
    assert_float_equal(r.soc_start[i], want[i], 1e-12);
  assert_int_equal(s->vehicles_equipped, n_want);
  assert_int_equal(s->soc_from_device, from_device);
  assert_int_equal(s->soc_device_overridden, overridden);
  assert_int_equal(s->pack_mismatches, mismatches);
}

/* Two cars whose SUMO battery devices hold different charges start from
 * them; a car without the device starts from the vehicle file's
 * soc_initial (0.9). The device's 40 kWh is not the paper car's pack
 * (77.76 kWh): counted, the first named. */
static void test_start_soc_from_device(void **state) {
  (void)state;
  static const double want[] = {0.5, 0.75, 0.9};
  aev_couple_summary s;
  expect_starts("soc-device",
                "vehicles=3,steps=10,battery=40000,charges=20000/30000/x", NULL,
                0, want, 3, 2, 0, 2, &s);
  assert_string_equal(s.pack_mismatch_id, "car0");
  assert_float_equal(s.pack_mismatch_device_wh, 40000.0, 1e-9);
  assert_float_equal(s.pack_mismatch_pack_wh, 77760.0, 1e-6);
}

/* A device of the pack's own size (within 5 %) is no mismatch; a car
 * without a charge of its own is full. */
static void test_start_soc_same_pack(void **state) {
  (void)state;
  static const double want[] = {0.8, 1.0};
  aev_couple_summary s;
  expect_starts("soc-same-pack",
                "vehicles=2,steps=10,battery=75000,charges=60000", NULL, 0,
                want, 2, 2, 0, 0, &s);
}

/* --set battery.soc_initial wins over the device's charge, and says so. */
static void test_start_soc_set_wins(void **state) {
  (void)state;
  static const char *const sets[] = {"battery.soc_initial=0.7"};
  static const double want[] = {0.7, 0.7};
  aev_couple_summary s;
  expect_starts("soc-set", "vehicles=2,steps=10,battery=40000,charges=20000/x",
                sets, 1, want, 2, 0, 1, 1, &s);
}

/* A device charge at or below the floor soc_min 0.1 (car 1 at it, car 2
 * below it) is taken as it is: with --on-empty stop such a car has no
 * traction from its departure, is halted and stranded where it departs
 * (the fake's car stands at its departure), and draws nothing; the normal
 * car 0 drives. Counted, the first named. (Until 2026-12-24 such a charge
 * stopped the run, exit 3.) */
static void test_start_soc_below_floor_stop(void **state) {
  (void)state;
  start_socs r;
  aev_couple_summary s;
  aev_error err;
  char dir[256];
  assert_int_equal(run_charges_policy("soc-below-stop",
                                      "vehicles=3,steps=10,battery=40000,"
                                      "charges=20000/4000/2000",
                                      NULL, 0, AEV_EMPTY_STOP, &r, &s, &err,
                                      dir),
                   AEV_OK);
  assert_float_equal(r.soc_start[0], 0.5, 1e-12);
  assert_float_equal(r.soc_start[1], 0.1, 1e-12);
  assert_float_equal(r.soc_start[2], 0.05, 1e-12);
  assert_true(r.distance_m[0] > 20.0);
  assert_float_equal(r.distance_m[1], 0.0, 1e-12);
  assert_float_equal(r.distance_m[2], 0.0, 1e-12);
  assert_float_equal(r.soc_end[1], 0.1, 1e-12); /* no draw at the floor */
  assert_float_equal(r.soc_end[2], 0.05, 1e-12);
  assert_true(r.soc_end[0] < 0.5);
  assert_int_equal(s.soc_from_device, 3);
  assert_int_equal(s.soc_below_floor.n, 2);
  assert_int_equal(s.soc_above_max.n, 0);
  assert_string_equal(s.soc_below_floor.id, "car1");
  assert_string_equal(s.soc_below_floor.type_id, "car");
  assert_float_equal(s.soc_below_floor.soc, 0.1, 1e-12);
  assert_float_equal(s.soc_below_floor.limit, 0.1, 1e-12);
  assert_int_equal(s.strandings, 2);
  assert_float_equal(s.soc_min, 0.05, 1e-12);
  /* stranded the step after departure (car i departs at step i + 1), at
   * its start SoC */
  const char *strand = text_of(dir, "strandings.csv");
  assert_contains(strand, "3.000,car1,stranded,");
  assert_contains(strand, "4.000,car2,stranded,");
  assert_contains(strand, ",0.100000");
  assert_contains(strand, ",0.050000");
}

/* With --on-empty limp the car below the floor drives on its reserve,
 * down from its start SoC; with ignore it drives on below the floor. */
static void test_start_soc_below_floor_limp_ignore(void **state) {
  (void)state;
  static const aev_empty_policy policies[] = {AEV_EMPTY_LIMP, AEV_EMPTY_IGNORE};
  static const char *const events[] = {"2.000,car1,limp,",
                                       "2.000,car1,floor-ignored,"};
  for (int i = 0; i < 2; i++) {
    start_socs r;
    aev_couple_summary s;
    aev_error err;
    char dir[256];
    assert_int_equal(run_charges_policy("soc-below-limp",
                                        "vehicles=2,steps=10,battery=40000,"
                                        "charges=20000/2000",
                                        NULL, 0, policies[i], &r, &s, &err,
                                        dir),
                     AEV_OK);
    assert_float_equal(r.soc_start[1], 0.05, 1e-12);
    assert_true(r.distance_m[1] > 20.0);
    assert_true(r.soc_end[1] < 0.05);
    assert_true(r.soc_end[1] > 0.0);
    assert_int_equal(s.soc_below_floor.n, 1);
    /* at its departure (step 2) */
    assert_contains(text_of(dir, "strandings.csv"), events[i]);
  }
}

/* A charge above soc_max (SUMO holds at most its maximum, so only with
 * soc_max < 1: car 1 is full, 40000 Wh, soc_max 0.95) starts at soc_max,
 * counted. (Until 2026-12-24 it stopped the run, exit 3.) */
static void test_start_soc_above_max(void **state) {
  (void)state;
  static const char *const sets[] = {"battery.soc_max=0.95"};
  start_socs r;
  aev_couple_summary s;
  aev_error err;
  assert_int_equal(run_charges("soc-above",
                               "vehicles=2,steps=10,battery=40000,"
                               "charges=20000",
                               sets, 1, &r, &s, &err),
                   AEV_OK);
  assert_float_equal(r.soc_start[0], 0.5, 1e-12);
  assert_float_equal(r.soc_start[1], 0.95, 1e-12);
  assert_int_equal(s.soc_above_max.n, 1);
  assert_int_equal(s.soc_below_floor.n, 0);
  assert_string_equal(s.soc_above_max.id, "car1");
  assert_float_equal(s.soc_above_max.soc, 1.0, 1e-12);
  assert_float_equal(s.soc_above_max.limit, 0.95, 1e-12);
}

/* A negative charge is no charge a battery holds: the run stops when the
 * vehicle departs, naming it and the figures; --set battery.soc_initial
 * still wins over it. (The fake's "inf" is a full device, so the check of
 * a non-finite charge is not driven from here.) */
static void test_start_soc_negative(void **state) {
  (void)state;
  {
    start_socs r;
    aev_couple_summary s;
    aev_error err;
    aev_status st = run_charges("soc-negative",
                                "vehicles=2,steps=10,battery=40000,"
                                "charges=20000/-5",
                                NULL, 0, &r, &s, &err);
    assert_int_equal(st, AEV_ERR_RANGE);
    assert_int_equal(s.completed, 0);
    assert_string_equal(
        err.message,
        "vehicle 'car1' (vType 'car', t = 2.00 s): SUMO's battery device "
        "holds actualBatteryCapacity -5.00 Wh of maximumBatteryCapacity "
        "40000.00 Wh: a charge must be finite and not negative (give the "
        "vehicle or its vType an actualBatteryCapacity from 0 to its "
        "maximumBatteryCapacity, or start every vehicle from one SoC with "
        "--set battery.soc_initial=X)");
    assert_float_equal(r.soc_start[0], 0.5, 1e-12); /* its row was written */
  }
  static const char *const sets[] = {"battery.soc_initial=0.7"};
  static const double want[] = {0.7, 0.7};
  aev_couple_summary s;
  expect_starts("soc-negative-set",
                "vehicles=2,steps=10,battery=40000,charges=20000/-5", sets, 1,
                want, 2, 0, 2, 2, &s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_start_fails),
      cmocka_unit_test(test_start_cut_short),
      cmocka_unit_test(test_stop_before_first_step),
      cmocka_unit_test(test_no_stop),
      cmocka_unit_test(test_start_soc_from_device),
      cmocka_unit_test(test_start_soc_same_pack),
      cmocka_unit_test(test_start_soc_set_wins),
      cmocka_unit_test(test_start_soc_below_floor_stop),
      cmocka_unit_test(test_start_soc_below_floor_limp_ignore),
      cmocka_unit_test(test_start_soc_above_max),
      cmocka_unit_test(test_start_soc_negative),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
