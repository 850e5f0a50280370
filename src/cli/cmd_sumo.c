/* cmd_sumo.c - `aevsim sumo`: the powertrain attached to the vehicles of a
 * SUMO scenario (libsumo in this process by default, or TraCI). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "aev/couple.h"
#include "cli.h"

static int on_option(void *ctx, const cli_command *cmd, const cli_option *opt,
                     const char *arg) {
  cli_sumo_args *a = ctx;
  int handled;
  switch (opt->id) {
  case CLI_OPT_OUTDIR:
    if (!arg[0]) return cli_usage_error(cmd, "--outdir: empty path");
    a->o.outdir = arg;
    return 0;
  case CLI_OPT_EXPORT_CYCLES:
    if (!arg[0]) return cli_usage_error(cmd, "--export-cycles: empty path");
    a->o.export_cycles_dir = arg;
    return 0;
  default: {
    int rc = cli_sumo_option(a, cmd, opt, arg, &handled);
    if (!handled)
      return cli_usage_error(cmd, "option '--%s' is not handled", opt->name);
    return rc;
  }
  }
}

/* A time as run.json has it (to the millisecond), without trailing zeros:
 * 399.5, 599, 0.25. */
static const char *time_text(double t_s, char *buf, size_t size) {
  snprintf(buf, size, "%.3f", t_s);
  char *end = buf + strlen(buf);
  while (end > buf && end[-1] == '0')
    *--end = '\0';
  if (end > buf && end[-1] == '.') *--end = '\0';
  if (strcmp(buf, "-0") == 0) strcpy(buf, "0");
  return buf;
}

/* What was simulated: the steps, each step_s long, stamped with the time
 * they start at (run.json's last_step_s is the last of them). */
static void print_span(const aev_couple_summary *s) {
  char span[32], dt[32], first[32], last[32];
  if (s->steps <= 0 || !isfinite(s->begin_s)) {
    printf("no step simulated");
    return;
  }
  printf("%s s simulated (%ld step%s of %s s, t = %s to %s s)",
         time_text((double)s->steps * s->step_s, span, sizeof span), s->steps,
         s->steps == 1 ? "" : "s", time_text(s->step_s, dt, sizeof dt),
         time_text(s->begin_s, first, sizeof first),
         time_text(s->time_s, last, sizeof last));
}

static void print_text(const cli_sumo_args *a, const aev_couple_summary *s) {
  const aev_couple_options *o = &a->o;
  double rate = s->wall_s > 0.0 ? (double)s->steps / s->wall_s : 0.0;
  printf("aevsim sumo: %s with %s%s, ",
         o->connect_host ? "a running SUMO" : o->sumocfg,
         s->backend[0] ? s->backend : "-", o->gui ? " (sumo-gui)" : "");
  print_span(s);
  printf(" in %.1f s (%.0f steps/s)%s\n", s->wall_s, rate,
         s->completed ? "" : " - INCOMPLETE");
  cli_sumo_print_sets(stdout, o);
  cli_line(stdout, "vehicles",
           "%ld departed, %ld equipped, %ld of them "
           "arrived",
           s->vehicles_seen, s->vehicles_equipped, s->vehicles_arrived);
  cli_line(stdout, "start SoC",
           "%ld from SUMO's battery device charge, %ld from the vehicle "
           "file's soc_initial%s",
           s->soc_from_device, s->vehicles_equipped - s->soc_from_device,
           s->soc_device_overridden > 0
               ? " (--set battery.soc_initial: the battery device's charge "
                 "of every vehicle left unused)"
               : "");
  if (s->soc_below_floor.n > 0 || s->soc_above_max.n > 0)
    cli_line(stdout, "start SoC outside",
             "at or below the floor soc_min %ld (empty from departure), "
             "above soc_max %ld (started at soc_max)",
             s->soc_below_floor.n, s->soc_above_max.n);
  cli_line(stdout, "trip ends",
           "%ld of %ld equipped departed and %ld of %ld arrived above %g m/s "
           "(a drive cycle starts and ends at rest)",
           s->departed_moving, s->vehicles_equipped, s->arrived_moving,
           s->vehicles_arrived, AEV_COUPLE_MOVING_MPS);
  cli_line(stdout, "most at once", "%d running, %d equipped", s->max_running,
           s->max_equipped);
  cli_line(stdout, "distance (equipped)", "%.2f km", s->distance_km);
  cli_line(stdout, "battery energy out", "%.3f kWh", s->energy_out_kwh);
  cli_line(stdout, "regen energy in", "%.3f kWh", s->energy_in_kwh);
  if (s->distance_km > 0.0)
    cli_line(stdout, "net consumption", "%.1f Wh/km",
             1000.0 * (s->energy_out_kwh - s->energy_in_kwh) / s->distance_km);
  if (isfinite(s->soc_min)) cli_line(stdout, "lowest SoC", "%.4f", s->soc_min);
  cli_line(stdout, "SoC-floor events", "%d", s->strandings);
  cli_line(stdout, "teleported by SUMO", "%d", s->teleports);
  if (s->collisions > 0)
    cli_line(stdout, "collisions", "%d (equipped vehicles in one)",
             s->collisions);
  if (s->removed > 0)
    cli_line(stdout, "removed by SUMO", "%d before their destination",
             s->removed);
  cli_line(stdout, "SUMO values rejected",
           "%ld speeds, %ld slopes (not physical: the last good value used)",
           s->sumo_speeds_rejected, s->sumo_slopes_rejected);
  cli_line(stdout, "time at a limit",
           "%.1f %% of equipped vehicle-time "
           "(%ld limit commands sent)",
           100.0 * s->limited_share, s->limit_commands);
  cli_line(stdout, "outputs",
           "%s/{soc-trace.csv, battery.xml, vehicles.csv, "
           "strandings.csv, run.json}",
           o->outdir);
}

static int print_json(const cli_sumo_args *a, const aev_couple_summary *s) {
  const aev_couple_options *o = &a->o;
  json_t *j =
      json_pack("{s:o, s:s, s:b, s:b, s:o}", "sumocfg",
                cli_json_text(o->sumocfg), "backend", s->backend, "gui", o->gui,
                "completed", s->completed, "outdir", cli_json_text(o->outdir));
  json_object_set_new(j, "sets", cli_sumo_sets_json(o));
  json_object_set_new(j, "begin_s", cli_json_real(s->begin_s));
  json_object_set_new(j, "time_s", cli_json_real(s->time_s));
  json_object_set_new(j, "wall_s", cli_json_real(s->wall_s));
  json_object_set_new(j, "steps", json_integer(s->steps));
  json_object_set_new(j, "step_s", cli_json_real(s->step_s));
  json_object_set_new(j, "trace_period_s", cli_json_real(s->trace_period_s));
  json_object_set_new(j, "vehicles_departed", json_integer(s->vehicles_seen));
  json_object_set_new(j, "vehicles_equipped",
                      json_integer(s->vehicles_equipped));
  json_object_set_new(j, "vehicles_arrived", json_integer(s->vehicles_arrived));
  json_object_set_new(j, "departed_moving", json_integer(s->departed_moving));
  json_object_set_new(j, "arrived_moving", json_integer(s->arrived_moving));
  json_object_set_new(j, "max_running", json_integer(s->max_running));
  json_object_set_new(j, "max_equipped", json_integer(s->max_equipped));
  json_object_set_new(j, "distance_km", cli_json_real(s->distance_km));
  json_object_set_new(j, "energy_out_kwh", cli_json_real(s->energy_out_kwh));
  json_object_set_new(j, "energy_in_kwh", cli_json_real(s->energy_in_kwh));
  json_object_set_new(j, "soc_min", cli_json_real(s->soc_min));
  json_object_set_new(j, "soc_floor_events", json_integer(s->strandings));
  json_object_set_new(j, "teleports", json_integer(s->teleports));
  json_object_set_new(j, "collisions", json_integer(s->collisions));
  json_object_set_new(j, "removed", json_integer(s->removed));
  json_object_set_new(j, "undeclared_ids", json_integer(s->undeclared_ids));
  json_object_set_new(
      j, "start_soc",
      json_pack("{s:I, s:I, s:I, s:I, s:I, s:I}", "from_battery_device",
                (json_int_t)s->soc_from_device, "from_soc_initial",
                (json_int_t)(s->vehicles_equipped - s->soc_from_device),
                "battery_device_overridden",
                (json_int_t)s->soc_device_overridden, "pack_mismatches",
                (json_int_t)s->pack_mismatches, "below_floor",
                (json_int_t)s->soc_below_floor.n, "above_soc_max",
                (json_int_t)s->soc_above_max.n));
  json_object_set_new(j, "sumo_speeds_rejected",
                      json_integer(s->sumo_speeds_rejected));
  json_object_set_new(j, "sumo_slopes_rejected",
                      json_integer(s->sumo_slopes_rejected));
  json_object_set_new(j, "limited_share", cli_json_real(s->limited_share));
  json_object_set_new(j, "limit_commands", json_integer(s->limit_commands));
  return cli_json_print(a->cmd, j, NULL);
}

static int sumo_main(const cli_command *cmd, int argc, char **argv) {
  cli_sumo_args a;
  aev_couple_summary s;
  aev_error err = {AEV_OK, ""};
  cli_sumo_args_init(&a, cmd, "out/sumo");
  int rc = cli_parse(cmd, argc, argv, on_option, &a);
  if (rc != 0) return rc < 0 ? 0 : rc;
  if ((rc = cli_sumo_prepare(&a)) != 0) return rc;

  aev_status st = aev_couple_run(&a.o, &s, &err);
  cli_sumo_run_returned();
  if (a.o.on_progress) fprintf(stderr, "\r%*s\r", 100, "");
  if (st != AEV_OK) cli_sumo_report_failure(&a, st, &err, &s);
  int out_rc = 0;
  /* The summary is printed whenever the run got going. */
  if (s.steps > 0 || st == AEV_OK) {
    if (a.json)
      out_rc = print_json(&a, &s);
    else
      print_text(&a, &s);
  }
  cli_sumo_warn_options(cmd, &a.o, &s);
  if (st == AEV_OK && s.vehicles_equipped == 0)
    cli_error(cmd, "warning: no vehicle was equipped%s",
              s.vehicles_seen == 0 ? " (no vehicle departed before the end)"
              : a.o.vehicle && a.o.n_rules == 0
                  ? " (--vehicle alone equips vClass passenger only: "
                    "--equip-type, --equip-prob or --equip-ids equip others)"
                  : "");
  return st != AEV_OK ? cli_sumo_exit_code(st) : out_rc;
}

static const cli_option sumo_options[] = {
    CLI_SUMO_OPTIONS,
    {"outdir", CLI_OPT_OUTDIR, "DIR",
     "where soc-trace.csv, battery.xml, vehicles.csv, strandings.csv and "
     "run.json go",
     "out/sumo"},
    {"export-cycles", CLI_OPT_EXPORT_CYCLES, "DIR",
     "also write each equipped vehicle's speed history as a drive cycle "
     "(time_s,speed_mps,grade) that 'aevsim cycle --cycle FILE' runs "
     "offline, one file per vehicle (the cycles an earlier run left in DIR "
     "are removed first)",
     "none"},
    CLI_OPTION_JSON,
    CLI_OPTION_END};

const cli_command cli_cmd_sumo = {
    "sumo",
    "run a SUMO scenario with the powertrain on its vehicles",
    "-c SUMOCFG (--vehicle FILE | --equip-* RULE...) [options]",
    "Runs a SUMO scenario (libsumo in this process, or TraCI) with the "
    "powertrain attached to the equipped vehicles. Each step, each equipped "
    "vehicle's powertrain runs on the speed and slope SUMO realised, and "
    "sends back its acceleration and braking limits for the next step "
    "(setAccel/setDecel, only when they change), a speed cap at its top "
    "speed, and its SoC (vehicle parameter aev.soc, and SUMO's battery "
    "device if the vehicle has one). Writes per-vehicle SoC traces as it "
    "goes. Rules: --equip-* in the order given, then a vType parameter "
    "aev.vehicle=FILE in the scenario's files, then --vehicle for "
    "passenger cars. The outputs are flushed at every step and run.json says "
    "\"running\", then \"complete\" or \"incomplete\" with the reason: when "
    "SUMO fails or SIGINT/SIGTERM arrives, the files end at the last finished "
    "step and are marked incomplete. Exit status: 0 done, 1 SUMO failed or "
    "the run stopped early, 2 bad command line, 3 bad input file, 4 internal "
    "error, 130/143 interrupted by SIGINT/SIGTERM (docs/errors.md).",
    sumo_options,
    "  aevsim sumo -c scenarios/grid/grid.sumocfg --vehicle "
    "vehicles/paper-aev.xml --outdir out/grid\n"
    "  aevsim sumo -c scenarios/grid/grid.sumocfg --equip-type "
    "mix=vehicles/paper-aev.xml --equip-prob 0.5=my-ev.xml --seed 7\n"
    "  aevsim sumo -c scenarios/corridor/corridor.sumocfg --vehicle "
    "vehicles/paper-aev.xml --gui --color-by-soc",
    sumo_main};
