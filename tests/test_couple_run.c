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

/* A run on the fake shim's SCRIPT, connected (no sumocfg), its outputs in a
 * folder of its own, emptied first (path in outdir); a stop asked for from
 * the start when stop is set. */
static aev_status run_fake(const char *name, const char *script, int stop,
                           char *outdir, size_t size, aev_couple_summary *s,
                           aev_error *err) {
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
  aev_couple_options o;
  aev_couple_options_init(&o);
  o.backend = AEV_BACKEND_TRACI;
  o.connect_host = "localhost";
  o.connect_port = 1;
  o.vehicle = VEHICLE;
  o.outdir = outdir;
  o.shim_path = AEV_FAKE_SHIM;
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
  aev_status st = run_fake("stop-first", "vehicles=2,steps=10", 1, dir,
                           sizeof dir, &s, &err);
  assert_int_equal(st, AEV_ERR_INTERRUPTED);
  assert_int_equal(s.setup_interrupted, 0);
  assert_int_equal(s.steps, 0);
  assert_contains(err.message, "interrupted at t = ");
  assert_contains(err.message, "(after 0 steps)");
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

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_start_fails),
      cmocka_unit_test(test_start_cut_short),
      cmocka_unit_test(test_stop_before_first_step),
      cmocka_unit_test(test_no_stop),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
