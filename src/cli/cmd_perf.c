/* cmd_perf.c - `aevsim accel` (full throttle from standstill to a speed) and
 * `aevsim topspeed` (the PI driver asked for a speed it may not reach). */
#include <string.h>

#include "aev/units.h"
#include "cli.h"

#define SPEED_MAX_KMH 1000.0
#define TIME_MAX_S 86400.0

typedef struct {
  cli_common_args common;
  double speed_kmh; /* --to-kmh or --target-kmh */
  double time_s;    /* --max-time or --time */
} perf_args;

typedef struct {
  aev_vehicle vehicle;
  aev_trace *trace;
} perf_run;

static int on_option(void *ctx, const cli_command *cmd, const cli_option *opt,
                     const char *arg) {
  perf_args *a = ctx;
  int handled;
  int rc = cli_common_option(&a->common, cmd, opt, arg, &handled);
  if (handled) return rc;
  switch (opt->id) {
  case CLI_OPT_TO_KMH:
  case CLI_OPT_TARGET_KMH:
    return cli_parse_double(cmd, opt, arg, 0.0, 1, SPEED_MAX_KMH,
                            &a->speed_kmh);
  case CLI_OPT_MAX_TIME:
  case CLI_OPT_TIME:
    return cli_parse_double(cmd, opt, arg, 0.0, 1, TIME_MAX_S, &a->time_s);
  default:
    return cli_usage_error(cmd, "option '--%s' is not handled", opt->name);
  }
}

static int setup(const cli_command *cmd, int argc, char **argv, perf_args *a,
                 perf_run *r) {
  int rc = cli_parse(cmd, argc, argv, on_option, a);
  if (rc != 0) return rc;
  if ((rc = cli_common_check(&a->common, cmd)) != 0) return rc;
  if ((rc = cli_load_vehicle(cmd, &a->common, &r->vehicle)) != 0) return rc;
  if ((rc = cli_refuse_clobber(cmd, "--trace", a->common.trace, "--vehicle",
                               a->common.vehicle)) != 0)
    return rc;
  return cli_trace_open(cmd, a->common.trace, a->common.dt_s, &r->trace);
}

/* The exit status of a run and of closing its trace. */
static int finish(const cli_command *cmd, perf_run *r, aev_status st,
                  const aev_error *err) {
  int rc = cli_run_status(cmd, st, err);
  int rc_trace = cli_trace_close(cmd, &r->trace);
  return rc != 0 ? rc : rc_trace;
}

/* Runs the experiment and prints its results. */
typedef int (*perf_fn)(const cli_command *cmd, const perf_args *a, perf_run *r);

/* Both commands: set up, run and report, clean up. */
static int perf_drive(const cli_command *cmd, int argc, char **argv,
                      perf_args *a, perf_fn body) {
  perf_run r;
  memset(&r, 0, sizeof r);
  int rc = setup(cmd, argc, argv, a, &r);
  if (rc == 0) rc = body(cmd, a, &r);
  aev_trace_close(&r.trace, NULL);
  return rc < 0 ? 0 : rc; /* -1: --help was printed */
}

/* Prints {vehicle, dt_s, time_key: time, ...body}; keeps a run failure. */
static int print_json(const cli_command *cmd, const perf_run *r,
                      const perf_args *a, const char *time_key, json_t *body,
                      int rc) {
  json_t *head = json_pack("{s:s, s:f, s:f}", "vehicle", r->vehicle.id, "dt_s",
                           a->common.dt_s, time_key, a->time_s);
  int rc_out = cli_json_print(cmd, head, body);
  return rc != 0 ? rc : rc_out;
}

/* "time to 100 km/h   9.50 s"; t_s < 0: not reached (within within_s, if
 * that is > 0). */
static void time_to_line(FILE *out, double kmh, double t_s, double within_s) {
  char label[48];
  snprintf(label, sizeof label, "time to %g km/h", kmh);
  if (t_s >= 0.0)
    cli_line(out, label, "%.2f s", t_s);
  else if (within_s > 0.0)
    cli_line(out, label, "not reached within %g s", within_s);
  else
    cli_line(out, label, "not reached");
}

/* ---- aevsim accel ---- */

static int accel_body(const cli_command *cmd, const perf_args *a, perf_run *r) {
  aev_accel_result res;
  aev_error err = {AEV_OK, ""};
  double to_mps = a->speed_kmh / AEV_KMH_PER_MPS;
  aev_status st = aev_run_accel(&r->vehicle, to_mps, a->common.dt_s, a->time_s,
                                cli_trace_fn(r->trace), r->trace, &res, &err);
  int rc = finish(cmd, r, st, &err);
  if (rc == 0 && !res.reached) {
    cli_error(cmd, "%g km/h not reached within %g s", a->speed_kmh, a->time_s);
    rc = CLI_EXIT_RUN;
  }
  if (a->common.json)
    return print_json(cmd, r, a, "max_time_s", cli_accel_json(&res, to_mps),
                      rc);
  FILE *out = cli_text_out(&a->common);
  fprintf(out,
          "aevsim accel: %s, full throttle from standstill to %g km/h at dt "
          "%g s\n",
          r->vehicle.id, a->speed_kmh, a->common.dt_s);
  time_to_line(out, a->speed_kmh, res.reached ? res.time_s : -1.0, a->time_s);
  cli_line(out, "distance", "%.1f m", res.distance_m);
  cli_line(out, "battery energy", "%.4f kWh", res.energy_j / 3.6e6);
  cli_limits_seen(out, res.flags_seen);
  return rc;
}

static int accel_main(const cli_command *cmd, int argc, char **argv) {
  perf_args a = {{NULL, CLI_DT_DEFAULT_S, NULL, 0, {0}, 0}, 100.0, 60.0};
  return perf_drive(cmd, argc, argv, &a, accel_body);
}

static const cli_option accel_options[] = {
    CLI_OPTION_VEHICLE,
    {"to-kmh", CLI_OPT_TO_KMH, "V", "target speed in km/h, > 0", "100"},
    CLI_OPTION_DT,
    {"max-time", CLI_OPT_MAX_TIME, "S", "give up after S seconds", "60"},
    CLI_OPTIONS_OUTPUT};

const cli_command cli_cmd_accel = {
    "accel",
    "full-throttle acceleration from standstill",
    "--vehicle FILE [options]",
    "Full throttle from standstill on a level road until the target speed; "
    "prints the time and distance to it and the limits the powertrain met.",
    accel_options,
    "  aevsim accel --vehicle vehicles/paper-aev.xml --to-kmh 100",
    accel_main};

/* ---- aevsim topspeed ---- */

static int topspeed_body(const cli_command *cmd, const perf_args *a,
                         perf_run *r) {
  aev_topspeed_result res;
  aev_error err = {AEV_OK, ""};
  double target_mps = a->speed_kmh / AEV_KMH_PER_MPS;
  cli_warn_pi_dt(cmd, &r->vehicle, a->common.dt_s);
  aev_status st =
      aev_run_topspeed(&r->vehicle, target_mps, a->common.dt_s, a->time_s,
                       cli_trace_fn(r->trace), r->trace, &res, &err);
  int rc = finish(cmd, r, st, &err);
  if (!res.settled && st == AEV_OK)
    cli_error(cmd,
              "warning: the speed still rose by %.2f km/h in the last second "
              "of the %g s run: %.2f km/h is where it got to, not the top "
              "speed (give a longer --time)",
              res.last_second_gain_mps * AEV_KMH_PER_MPS, a->time_s,
              res.top_speed_mps * AEV_KMH_PER_MPS);
  if (a->common.json)
    return print_json(cmd, r, a, "time_s", cli_topspeed_json(&res, target_mps),
                      rc);
  FILE *out = cli_text_out(&a->common);
  fprintf(out,
          "aevsim topspeed: %s, PI driver asked for %g km/h for %g s at dt "
          "%g s\n",
          r->vehicle.id, a->speed_kmh, a->time_s, a->common.dt_s);
  cli_line(out, "top speed", "%.2f km/h (analytic %.2f km/h)%s",
           res.top_speed_mps * AEV_KMH_PER_MPS,
           res.analytic_top_speed_mps * AEV_KMH_PER_MPS,
           res.settled ? "" : ", NOT SETTLED");
  if (res.time_to_top_s >= 0.0)
    cli_line(out, "time to top speed", "%.2f s (first within 1 %%)",
             res.time_to_top_s);
  else
    cli_line(out, "time to top speed", "not reached");
  time_to_line(out, a->speed_kmh, res.time_to_target_s, 0.0);
  cli_limits_seen(out, res.flags_seen);
  return rc;
}

static int topspeed_main(const cli_command *cmd, int argc, char **argv) {
  perf_args a = {{NULL, CLI_DT_DEFAULT_S, NULL, 0, {0}, 0}, 200.0, 300.0};
  return perf_drive(cmd, argc, argv, &a, topspeed_body);
}

static const cli_option topspeed_options[] = {
    CLI_OPTION_VEHICLE,
    {"target-kmh", CLI_OPT_TARGET_KMH, "V",
     "speed the driver asks for, km/h, > 0 (reached within 0.5 km/h: the "
     "PI driver closes in from below)",
     "200"},
    CLI_OPTION_DT,
    {"time", CLI_OPT_TIME, "S", "length of the run in seconds", "300"},
    CLI_OPTIONS_OUTPUT};

const cli_command cli_cmd_topspeed = {
    "topspeed",
    "top speed with the PI driver asking for a target speed",
    "--vehicle FILE [options]",
    "The PI driver asks for the target speed from standstill on a level road "
    "for the given time; prints the highest speed reached, when it came "
    "within 1 % of it, when (if ever) it reached the target, the analytic top "
    "speed (peak envelope against road load) and the limits met.",
    topspeed_options,
    "  aevsim topspeed --vehicle vehicles/paper-aev.xml --target-kmh 200 "
    "--time 300",
    topspeed_main};
