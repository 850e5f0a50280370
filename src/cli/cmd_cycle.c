/* cmd_cycle.c - `aevsim cycle` (drive a cycle, repeated N times) and
 * `aevsim range` (repeat a cycle until the battery reaches its SoC floor).
 * Both take the same options and share loading, running and printing. */
#include <math.h>
#include <string.h>

#include "cli.h"

#define REPEAT_MAX 100000
#define RANGE_REPEAT 100000

typedef struct {
  cli_common_args common;
  const char *cycle;
  aev_driver_kind driver;
  int repeat;
  int no_regen;
  aev_speed_unit unit;
  double soc_start; /* < 0: the vehicle's soc_initial */
  double soc_end;   /* < 0: the vehicle's soc_min (range only) */
} cycle_args;

/* A loaded run: what both commands set up before aev_run_cycle. */
typedef struct {
  aev_vehicle vehicle;
  aev_cycle *cycle;
  aev_trace *trace;
  aev_run_options options;
  aev_run_summary summary;
} cycle_run;

static const char *const driver_words[] = {"pi", "exact", NULL};
static const char *const unit_words[] = {"mps", "kmh", "mph", NULL};

static int on_option(void *ctx, const cli_command *cmd, const cli_option *opt,
                     const char *arg) {
  cycle_args *a = ctx;
  int handled, i = 0;
  int rc = cli_common_option(&a->common, cmd, opt, arg, &handled);
  if (handled) return rc;
  switch (opt->id) {
  case CLI_OPT_CYCLE:
    a->cycle = arg;
    return 0;
  case CLI_OPT_DRIVER:
    rc = cli_parse_word(cmd, opt, arg, driver_words, &i);
    a->driver = i == 1 ? AEV_DRIVER_EXACT : AEV_DRIVER_PI;
    return rc;
  case CLI_OPT_UNIT:
    rc = cli_parse_word(cmd, opt, arg, unit_words, &i);
    a->unit = i == 2 ? AEV_UNIT_MPH : i == 1 ? AEV_UNIT_KMH : AEV_UNIT_MPS;
    return rc;
  case CLI_OPT_REPEAT:
    return cli_parse_int(cmd, opt, arg, 1, REPEAT_MAX, &a->repeat);
  case CLI_OPT_NO_REGEN:
    a->no_regen = 1;
    return 0;
  case CLI_OPT_SOC_START:
    return cli_parse_double(cmd, opt, arg, 0.0, 0, 1.0, &a->soc_start);
  case CLI_OPT_SOC_END:
    return cli_parse_double(cmd, opt, arg, 0.0, 0, 1.0, &a->soc_end);
  default:
    return cli_usage_error(cmd, "option '--%s' is not handled", opt->name);
  }
}

/* Parses, then loads the vehicle (with the option overrides), the cycle and
 * the trace. range != 0 applies the SoC window of a range run. */
static int setup(const cli_command *cmd, int argc, char **argv, int range,
                 cycle_args *a, cycle_run *r) {
  int rc = cli_parse(cmd, argc, argv, on_option, a);
  if (rc != 0) return rc;
  if ((rc = cli_common_check(&a->common, cmd)) != 0) return rc;
  if (!a->cycle)
    return cli_usage_error(cmd, "missing required option --cycle NAME|FILE");
  if ((rc = cli_load_vehicle(cmd, &a->common, &r->vehicle)) != 0) return rc;
  aev_battery_params *b = &r->vehicle.pt.battery;
  if (a->no_regen) r->vehicle.pt.brakes.regen_enabled = 0;
  aev_run_options_init(&r->options);
  r->options.driver = a->driver;
  if (a->driver == AEV_DRIVER_PI)
    cli_warn_pi_dt(cmd, &r->vehicle, a->common.dt_s);
  r->options.repeat = a->repeat;
  r->options.soc_start = a->soc_start;
  if (!range && a->soc_start >= 0.0 &&
      !(a->soc_start > b->soc_min && a->soc_start <= b->soc_max))
    return cli_usage_error(
        cmd,
        "--soc-start %g: must be within (soc_min, soc_max] = "
        "(%g, %g] of %s (%s)",
        a->soc_start, b->soc_min, b->soc_max, a->common.vehicle,
        a->soc_start > b->soc_max
            ? "a battery is never above its SoC ceiling soc_max"
            : "at its SoC floor a vehicle cannot drive");
  if (range) {
    double start = a->soc_start >= 0.0 ? a->soc_start : b->soc_initial;
    double end = a->soc_end >= 0.0 ? a->soc_end : b->soc_min;
    if (!(end < start))
      return cli_usage_error(cmd,
                             "the SoC floor %g (--soc-end) must be below the "
                             "start SoC %g",
                             end, start);
    /* The run's own window: the file's soc_initial does not matter when
     * --soc-start replaces it. */
    b->soc_min = end;
    b->soc_initial = start;
    if ((rc = cli_check_vehicle(cmd, &r->vehicle, a->common.vehicle)) != 0)
      return rc;
    r->options.soc_start = start;
    r->options.stop_soc = end;
    r->options.repeat = RANGE_REPEAT;
  }
  rc = cli_load_cycle(cmd, a->cycle, a->unit, a->common.dt_s, &r->cycle);
  if (rc != 0) return rc;
  if ((rc = cli_refuse_clobber(cmd, "--trace", a->common.trace, "--vehicle",
                               a->common.vehicle)) != 0 ||
      (rc = cli_refuse_clobber(cmd, "--trace", a->common.trace, "--cycle",
                               a->cycle)) != 0)
    return rc;
  return cli_trace_open(cmd, a->common.trace, a->common.dt_s, &r->trace);
}

/* Runs, closes the trace and returns the exit status of the run itself. */
static int run(const cli_command *cmd, cycle_run *r) {
  aev_error err = {AEV_OK, ""};
  r->options.on_step = cli_trace_fn(r->trace);
  r->options.user = r->trace;
  aev_status st =
      aev_run_cycle(&r->vehicle, r->cycle, &r->options, &r->summary, &err);
  int rc = cli_run_status(cmd, st, &err);
  int rc_trace = cli_trace_close(cmd, &r->trace);
  return rc != 0 ? rc : rc_trace;
}

static const char *driver_text(aev_driver_kind d) {
  return d == AEV_DRIVER_EXACT ? "exact driver" : "PI driver";
}

static const char *regen_text(const aev_vehicle *v) {
  return v->pt.brakes.regen_enabled ? "regen on" : "regen off";
}

static void incomplete_text(FILE *out, const aev_run_summary *s) {
  if (!s->completed)
    cli_line(out, "status", "INCOMPLETE (stopped after %.1f s)", s->duration_s);
}

/* The fields that say what was run, first in both JSON objects. */
static json_t *run_json(const cycle_run *r, double dt_s) {
  return json_pack("{s:s, s:o, s:s, s:b, s:f}", "vehicle", r->vehicle.id,
                   "cycle", cli_json_text(aev_cycle_name(r->cycle)), "driver",
                   cli_driver_name(r->options.driver), "regen",
                   r->vehicle.pt.brakes.regen_enabled, "dt_s", dt_s);
}

/* Prints the command's results; rc is the run's exit status so far. */
typedef int (*report_fn)(const cli_command *cmd, const cycle_args *a,
                         const cycle_run *r, int rc);

/* Both commands: set up, run, report, clean up. */
static int drive(const cli_command *cmd, int argc, char **argv, int range,
                 cycle_args *a, report_fn report) {
  cycle_run r;
  memset(&r, 0, sizeof r);
  int rc = setup(cmd, argc, argv, range, a, &r);
  if (rc == 0) rc = report(cmd, a, &r, run(cmd, &r));
  aev_trace_close(&r.trace, NULL);
  aev_cycle_free(&r.cycle);
  return rc < 0 ? 0 : rc; /* -1: --help was printed */
}

#define CYCLE_ARGS_DEFAULT(cycle_name)                                         \
  {                                                                            \
    .common = {.dt_s = CLI_DT_DEFAULT_S}, .cycle = (cycle_name),               \
    .driver = AEV_DRIVER_PI, .repeat = 1, .unit = AEV_UNIT_AUTO,               \
    .soc_start = -1.0, .soc_end = -1.0                                         \
  }

/* ---- aevsim cycle ---- */

static int cycle_report(const cli_command *cmd, const cycle_args *a,
                        const cycle_run *r, int rc) {
  const aev_run_summary *s = &r->summary;
  double cycle_km = aev_cycle_distance_m(r->cycle) / 1000.0;
  double floor_soc = r->vehicle.pt.battery.soc_min;
  int at_floor = s->soc_min <= floor_soc + 1e-9;
  if (at_floor)
    cli_error(cmd,
              "warning: the battery reached its SoC floor %.4f during the "
              "run: from then on the vehicle had no traction (%.2f of %.2f "
              "km driven), so these are not the cycle's figures (a larger "
              "battery, --soc-start, or 'aevsim range' for the distance "
              "to the floor)",
              floor_soc, s->distance_m / 1000.0, cycle_km * a->repeat);
  if (!at_floor)
    cli_warn_cycle_not_followed(
        cmd, aev_cycle_name(r->cycle), s->distance_m,
        aev_cycle_distance_m(r->cycle) * a->repeat,
        s->duration_s > 0.0 ? s->limited_time_s / s->duration_s : 0.0);
  if (a->common.json) {
    json_t *head = run_json(r, a->common.dt_s);
    json_object_set_new(head, "repeat", json_integer(a->repeat));
    json_object_set_new(head, "reached_soc_floor", json_boolean(at_floor));
    json_object_set_new(head, "cycle_distance_km", cli_json_real(cycle_km));
    int rc_out = cli_json_print(cmd, head, cli_summary_json(s));
    return rc != 0 ? rc : rc_out;
  }
  FILE *out = cli_text_out(&a->common);
  fprintf(out, "aevsim cycle: %s on %s, %d x %.1f s at dt %g s, %s, %s\n",
          r->vehicle.id, aev_cycle_name(r->cycle), a->repeat,
          aev_cycle_duration_s(r->cycle), a->common.dt_s,
          driver_text(a->driver), regen_text(&r->vehicle));
  incomplete_text(out, s);
  if (a->repeat == 1)
    cli_line(out, "distance", "%.2f km (cycle %.2f km)", s->distance_m / 1000.0,
             cycle_km);
  else
    cli_line(out, "distance", "%.2f km (cycle %d x %.2f km)",
             s->distance_m / 1000.0, a->repeat, cycle_km);
  cli_summary_text(out, s);
  return rc;
}

static int cycle_main(const cli_command *cmd, int argc, char **argv) {
  cycle_args a = CYCLE_ARGS_DEFAULT(NULL);
  return drive(cmd, argc, argv, 0, &a, cycle_report);
}

#define OPTION_DRIVER                                                          \
  {                                                                            \
    "driver", CLI_OPT_DRIVER, "pi|exact",                                      \
        "pi: the paper's PI driver; exact: impose the cycle's speed wherever " \
        "the "                                                                 \
        "vehicle can",                                                         \
        "pi"                                                                   \
  }
#define OPTION_NO_REGEN                                                        \
  {                                                                            \
    "no-regen", CLI_OPT_NO_REGEN, NULL,                                        \
        "brake by friction only (regenerative braking off)",                   \
        "as in the vehicle file"                                               \
  }
#define OPTION_UNIT                                                            \
  {                                                                            \
    "unit", CLI_OPT_UNIT, "mps|kmh|mph",                                       \
        "speed unit of a CSV cycle file; one its speed column's name "         \
        "contradicts is an error",                                             \
        "the one the column's name states (speed_kmh, kph, km/h, mph, "        \
        "m/s, ...), else mps"                                                  \
  }
#define OPTION_SOC_START                                                       \
  {                                                                            \
    "soc-start", CLI_OPT_SOC_START, "X",                                       \
        "state of charge at the start, 0 to 1", "the vehicle's soc_initial"    \
  }

static const cli_option cycle_options[] = {
    CLI_OPTION_VEHICLE,
    {"cycle", CLI_OPT_CYCLE, "NAME|FILE",
     "a built-in cycle (see below) or a CSV file with time (s) and speed "
     "columns",
     "required"},
    OPTION_DRIVER,
    {"repeat", CLI_OPT_REPEAT, "N", "drive the cycle N times, 1 to 100000",
     "1"},
    OPTION_NO_REGEN,
    CLI_OPTION_DT,
    OPTION_UNIT,
    OPTION_SOC_START,
    CLI_OPTIONS_OUTPUT};

const cli_command cli_cmd_cycle = {
    "cycle",
    "drive a cycle and report tracking, energy and limits",
    "--vehicle FILE --cycle NAME|FILE [options]",
    "Drives a vehicle over a drive cycle (repeated --repeat times) and prints "
    "the distance, battery energy, consumption, SoC, speed-tracking error, EPA "
    "trace-band violations and the share of time the vehicle was at a limit.",
    cycle_options,
    "  aevsim cycle --vehicle vehicles/paper-aev.xml --cycle udds\n"
    "  aevsim cycle --vehicle vehicles/paper-aev.xml --cycle udds --dt 0.05 "
    "--json\n"
    "  aevsim cycle --vehicle my.xml --cycle speeds.csv --unit kmh --trace "
    "t.csv",
    cycle_main};

/* ---- aevsim range ---- */

static int range_report(const cli_command *cmd, const cycle_args *a,
                        const cycle_run *r, int rc) {
  const aev_run_summary *s = &r->summary;
  double floor_soc = r->options.stop_soc;
  double whole = floor(s->cycles + 1e-9);
  int reached = s->stopped_by_soc;
  if (rc == 0 && !reached && s->floor_out_of_reach) {
    if (s->soc_drop_per_cycle > 0.0)
      cli_error(cmd,
                "the SoC floor %.4f is out of reach: cycle %.0f lowered the "
                "SoC by only %.3g, so the floor is about %.3g cycles away "
                "(the limit is %d); stopped there",
                floor_soc, floor(s->cycles + 1e-9), s->soc_drop_per_cycle,
                (s->soc_end - floor_soc) / s->soc_drop_per_cycle, RANGE_REPEAT);
    else if (s->soc_drop_per_cycle < 0.0)
      cli_error(cmd,
                "the SoC floor %.4f is out of reach: cycle %.0f raised the "
                "SoC by %.3g (the cycle charges the battery); stopped there",
                floor_soc, floor(s->cycles + 1e-9), -s->soc_drop_per_cycle);
    else
      cli_error(cmd,
                "the SoC floor %.4f is out of reach: cycle %.0f did not "
                "change the SoC (the cycle does not drain the battery); "
                "stopped there",
                floor_soc, floor(s->cycles + 1e-9));
    rc = CLI_EXIT_RUN;
  } else if (rc == 0 && !reached) {
    cli_error(cmd, "the SoC floor %.4f was not reached in %d cycles", floor_soc,
              RANGE_REPEAT);
    rc = CLI_EXIT_RUN;
  }
  if (a->common.json) {
    json_t *head = run_json(r, a->common.dt_s);
    json_object_set_new(head, "soc_floor", cli_json_real(floor_soc));
    json_object_set_new(head, "reached_floor", json_boolean(reached));
    json_object_set_new(head, "floor_out_of_reach",
                        json_boolean(s->floor_out_of_reach));
    json_object_set_new(head, "range_km", cli_json_real(s->distance_m / 1e3));
    json_object_set_new(head, "whole_cycles", json_integer((json_int_t)whole));
    int rc_out = cli_json_print(cmd, head, cli_summary_json(s));
    return rc != 0 ? rc : rc_out;
  }
  FILE *out = cli_text_out(&a->common);
  fprintf(out,
          "aevsim range: %s on %s repeated from SoC %.4f down to %.4f at dt "
          "%g s, %s, %s\n",
          r->vehicle.id, aev_cycle_name(r->cycle), s->soc_start, floor_soc,
          a->common.dt_s, driver_text(a->driver), regen_text(&r->vehicle));
  incomplete_text(out, s);
  if (!reached) cli_line(out, "status", "SoC floor NOT reached");
  cli_line(out, "range", "%.2f km", s->distance_m / 1000.0);
  cli_line(out, "cycles", "%.2f (%.0f whole cycles)", s->cycles, whole);
  cli_line(out, "duration", "%.1f s (%.2f h)", s->duration_s,
           s->duration_s / 3600.0);
  cli_summary_text(out, s);
  return rc;
}

static int range_main(const cli_command *cmd, int argc, char **argv) {
  cycle_args a = CYCLE_ARGS_DEFAULT("udds");
  return drive(cmd, argc, argv, 1, &a, range_report);
}

static const cli_option range_options[] = {
    CLI_OPTION_VEHICLE,
    {"cycle", CLI_OPT_CYCLE, "NAME|FILE",
     "the cycle to repeat: a built-in name or a CSV file", "udds"},
    OPTION_SOC_START,
    {"soc-end", CLI_OPT_SOC_END, "Y",
     "stop at this SoC (sets the battery's soc_min); below the start SoC",
     "the vehicle's soc_min"},
    OPTION_NO_REGEN,
    OPTION_DRIVER,
    CLI_OPTION_DT,
    OPTION_UNIT,
    CLI_OPTIONS_OUTPUT};

const cli_command cli_cmd_range = {
    "range",
    "repeat a cycle until the battery reaches its SoC floor",
    "--vehicle FILE [options]",
    "Repeats a drive cycle from the start SoC until the battery reaches the "
    "SoC floor and prints the range, the number of cycles driven, the energy "
    "and the consumption. It gives up (exit 1, 'out of reach') after a whole "
    "cycle that did not lower the SoC, or lowered it so little that reaching "
    "the floor would take more than twice the cycles left of the 100000 "
    "allowed.",
    range_options,
    "  aevsim range --vehicle vehicles/paper-aev.xml\n"
    "  aevsim range --vehicle vehicles/paper-aev.xml --cycle hwfet --soc-start "
    "0.9 --soc-end 0.2 --no-regen --json",
    range_main};
