/* cmd_compare.c - `aevsim compare`: one vehicle on standard cycles and in a
 * SUMO scenario, side by side, with a report and its figures. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "aev/compare.h"
#include "cli.h"

typedef struct {
  cli_sumo_args s;
  aev_compare_options c;
  /* the names, each with its NUL: every one that aev_compare_run takes */
  char cycles_buf[AEV_COMPARE_MAX_CYCLES * AEV_COMPARE_NAME_SIZE];
  const char *cycles[AEV_COMPARE_MAX_CYCLES];
  size_t cycles_used; /* bytes of cycles_buf taken */
  int cycles_given;   /* a --cycles has replaced the default list */
} compare_args;

/* One cycle name into the list (copied into cycles_buf). */
static int add_cycle(compare_args *a, const cli_command *cmd, const char *name,
                     size_t len) {
  if (a->c.n_cycles == AEV_COMPARE_MAX_CYCLES)
    return cli_usage_error(cmd, "--cycles: at most %d cycles",
                           AEV_COMPARE_MAX_CYCLES);
  if (len >= AEV_COMPARE_NAME_SIZE)
    return cli_usage_error(cmd,
                           "--cycles: cycle %d's name is %zu bytes long, "
                           "longer than a path can be (at most %d): "
                           "'%.40s...'",
                           a->c.n_cycles + 1, len, AEV_COMPARE_NAME_SIZE - 1,
                           name);
  char *to = a->cycles_buf + a->cycles_used;
  memcpy(to, name, len);
  to[len] = '\0';
  a->cycles[a->c.n_cycles++] = to;
  a->cycles_used += len + 1;
  return 0;
}

/* "udds,hwfet,my.csv" into the cycle list. The first --cycles replaces the
 * default list, each further one adds to it. An argument that names an
 * existing file is one cycle, commas and all ("runs/a,b.csv"). */
static int parse_cycles(compare_args *a, const cli_command *cmd,
                        const char *arg) {
  if (!a->cycles_given) {
    a->c.n_cycles = 0;
    a->cycles_used = 0;
    a->cycles_given = 1;
  }
  struct stat st;
  if (strchr(arg, ',') && stat(arg, &st) == 0 && !S_ISDIR(st.st_mode))
    return add_cycle(a, cmd, arg, strlen(arg));
  for (const char *p = arg;; p++) {
    size_t len = strcspn(p, ",");
    if (len == 0) return cli_usage_error(cmd, "--cycles %s: empty name", arg);
    int rc = add_cycle(a, cmd, p, len);
    if (rc != 0) return rc;
    p += len;
    if (*p == '\0') return 0;
  }
}

static int on_option(void *ctx, const cli_command *cmd, const cli_option *opt,
                     const char *arg) {
  compare_args *a = ctx;
  double x;
  int rc, handled;
  switch (opt->id) {
  case CLI_OPT_CYCLES:
    return parse_cycles(a, cmd, arg);
  case CLI_OPT_OUTDIR:
    if (!arg[0]) return cli_usage_error(cmd, "--outdir: empty path");
    a->c.outdir = arg;
    return 0;
  case CLI_OPT_CYCLE_DT:
    return cli_parse_double(cmd, opt, arg, 0.0, 1, 1.0, &a->c.cycle_dt_s);
  case CLI_OPT_MIN_TRIP_KM:
    rc = cli_parse_double(cmd, opt, arg, 0.0, 0, 1000.0, &x);
    a->c.min_trip_m = x * 1000.0;
    return rc;
  case CLI_OPT_SOC_SAMPLE:
    return cli_parse_int(cmd, opt, arg, 0, 7, &a->c.soc_sample);
  case CLI_OPT_BOOTSTRAP:
    return cli_parse_int(cmd, opt, arg, 0, 100000, &a->c.bootstrap);
  case CLI_OPT_NO_PLOTS:
    a->c.plots = 0;
    return 0;
  default:
    rc = cli_sumo_option(&a->s, cmd, opt, arg, &handled);
    if (!handled)
      return cli_usage_error(cmd, "option '--%s' is not handled", opt->name);
    return rc;
  }
}

static void print_dist_line(const char *label, double scale, const char *unit,
                            const aev_compare_dist *d) {
  if (!isfinite(d->mean)) {
    cli_line(stdout, label, "-");
    return;
  }
  cli_line(stdout, label, "%.4g %s (p10 %.4g, p50 %.4g, p90 %.4g)",
           d->mean * scale, unit, d->p10 * scale, d->p50 * scale,
           d->p90 * scale);
}

/* x with the printf format fmt into buf, or "-" when it is not a number
 * (a car that drove no distance has no Wh/km). */
static const char *shown_or_dash(char *buf, size_t size, const char *fmt,
                                 double x) {
  if (!isfinite(x)) return "-";
  snprintf(buf, size, fmt, x);
  return buf;
}

static void print_cycle_lines(const aev_compare_result *r) {
  for (int j = 0; j < r->n_cycles; j++) {
    const aev_compare_cycle *cy = &r->cycles[j];
    char wh[32], regen[32], range[32], speed[32];
    cli_line(
        stdout, cy->name,
        "%s Wh/km, regen share %s %%, range %s km, mean speed %s km/h",
        shown_or_dash(wh, sizeof wh, "%.1f", cy->energy[AEV_CMP_WH_PER_KM]),
        shown_or_dash(regen, sizeof regen, "%.1f",
                      100.0 * cy->energy[AEV_CMP_REGEN_SHARE]),
        shown_or_dash(range, sizeof range, "%.0f",
                      cy->energy[AEV_CMP_RANGE_KM]),
        shown_or_dash(speed, sizeof speed, "%.1f",
                      3.6 * cy->pattern[AEV_CMP_MEAN_SPEED]));
  }
}

static void print_text(const compare_args *a, const aev_compare_result *r) {
  printf("aevsim compare: %s on %d cycle%s and in %s\n", a->c.vehicle,
         r->n_cycles, r->n_cycles == 1 ? "" : "s",
         a->s.o.sumocfg ? a->s.o.sumocfg : "a running SUMO");
  cli_sumo_print_sets(stdout, &a->s.o);
  print_cycle_lines(r);
  cli_line(stdout, "traffic vehicles",
           "%ld counted of %ld equipped (%ld short, %ld running at the end, "
           "%ld teleported, %ld stranded, %ld other vehicle file)",
           r->counted, r->equipped, r->excluded_short, r->excluded_running,
           r->excluded_teleported, r->excluded_stranded,
           r->excluded_other_vehicle);
  if (r->excluded_removed > 0)
    cli_line(stdout, "", "and %ld removed by SUMO before their destination",
             r->excluded_removed);
  if (r->counted > 0)
    cli_line(stdout, "trip ends",
             "%ld start and %ld end above %g m/s; kinetic energy in %.1f %%, "
             "out %.1f %% of the traffic energy",
             r->trips_start_moving, r->trips_end_moving, AEV_COUPLE_MOVING_MPS,
             100.0 * r->start_kinetic_share, 100.0 * r->end_kinetic_share);
  print_dist_line("traffic energy", 1.0, "Wh/km",
                  &r->energy[AEV_CMP_WH_PER_KM]);
  print_dist_line("traffic regen share", 100.0, "%",
                  &r->energy[AEV_CMP_REGEN_SHARE]);
  print_dist_line("traffic range", 1.0, "km", &r->energy[AEV_CMP_RANGE_KM]);
  print_dist_line("traffic mean speed", 3.6, "km/h",
                  &r->pattern[AEV_CMP_MEAN_SPEED]);
  for (int j = 0; j < r->n_cycles; j++) {
    const aev_compare_dist *q = &r->cycles[j].ratio[AEV_CMP_WH_PER_KM];
    char label[sizeof r->cycles[j].name + 16];
    snprintf(label, sizeof label, "Wh/km traffic/%s", r->cycles[j].name);
    if (isfinite(q->mean) && isfinite(q->ci_lo) && isfinite(q->ci_hi))
      cli_line(stdout, label,
               "%.3f (95 %% CI %.3f-%.3f; vehicles p10-p90 %.2f-%.2f)", q->mean,
               q->ci_lo, q->ci_hi, q->p10, q->p90);
    else if (isfinite(q->mean)) /* --bootstrap 0: no interval */
      cli_line(stdout, label, "%.3f (vehicles p10-p90 %.2f-%.2f)", q->mean,
               q->p10, q->p90);
    else
      cli_line(stdout, label, "-");
  }
  if (r->representative_id[0])
    cli_line(stdout, "representative", "%s (%.1f Wh/km)", r->representative_id,
             r->representative_wh_per_km);
  cli_line(stdout, "report", "%s", r->report_path);
}

static json_t *dist_json(const aev_compare_dist *d) {
  json_t *j = json_object();
  json_object_set_new(j, "value", cli_json_real(d->mean));
  json_object_set_new(j, "p10", cli_json_real(d->p10));
  json_object_set_new(j, "p50", cli_json_real(d->p50));
  json_object_set_new(j, "p90", cli_json_real(d->p90));
  json_object_set_new(j, "ci95_lo", cli_json_real(d->ci_lo));
  json_object_set_new(j, "ci95_hi", cli_json_real(d->ci_hi));
  json_object_set_new(j, "vehicle_mean", cli_json_real(d->vehicle_mean));
  return j;
}

static const char *const energy_keys[AEV_CMP_ENERGY_FIGURES] = {
    "wh_per_km", "regen_share", "soc_drop_per_100km", "range_km"};
static const char *const pattern_keys[AEV_CMP_PATTERN_FIGURES] = {
    "mean_speed_mps", "max_speed_mps", "idle_share",   "stops_per_km",
    "pke_mps2",       "rpa_mps2",      "limited_share"};

/* The cycles' figures; with_traffic: and their traffic/cycle ratios. */
static json_t *cycles_json(const aev_compare_result *r, int with_traffic) {
  json_t *cycles = json_array();
  for (int k = 0; k < r->n_cycles; k++) {
    const aev_compare_cycle *cy = &r->cycles[k];
    json_t *c = json_object();
    json_object_set_new(c, "name", cli_json_text(cy->name));
    json_object_set_new(c, "distance_km", cli_json_real(cy->distance_m / 1e3));
    json_object_set_new(c, "max_speed_error_pct",
                        cli_json_real(cy->max_speed_error_pct));
    json_t *ratio = json_object();
    for (int f = 0; f < AEV_CMP_ENERGY_FIGURES; f++) {
      json_object_set_new(c, energy_keys[f], cli_json_real(cy->energy[f]));
      json_object_set_new(ratio, energy_keys[f], dist_json(&cy->ratio[f]));
    }
    for (int f = 0; f < AEV_CMP_PATTERN_FIGURES; f++)
      json_object_set_new(c, pattern_keys[f], cli_json_real(cy->pattern[f]));
    if (with_traffic)
      json_object_set_new(c, "traffic_over_cycle", ratio);
    else
      json_decref(ratio);
    json_array_append_new(cycles, c);
  }
  return cycles;
}

/* A run whose SUMO part failed or was interrupted: what was computed (the
 * cycles) and how far SUMO got; no traffic figures, report or plots. */
static int print_incomplete(const compare_args *a, const aev_compare_result *r,
                            const char *sumo_dir) {
  if (a->s.json) {
    json_t *j = json_object();
    json_object_set_new(j, "completed", json_false());
    json_object_set_new(j, "vehicle", cli_json_text(a->c.vehicle));
    json_object_set_new(j, "sets", cli_sumo_sets_json(&a->s.o));
    json_object_set_new(j, "outdir", cli_json_text(a->c.outdir));
    json_object_set_new(j, "cycles", cycles_json(r, 0));
    json_t *t = json_object();
    json_object_set_new(t, "steps", json_integer(r->sumo.steps));
    json_object_set_new(t, "last_step_s",
                        r->sumo.steps > 0 ? cli_json_real(r->sumo.time_s)
                                          : json_null());
    json_object_set_new(t, "outdir", cli_json_text(sumo_dir));
    json_object_set_new(t, "completed", json_boolean(r->sumo.completed));
    json_object_set_new(j, "sumo", t);
    return cli_json_print(a->s.cmd, j, NULL);
  }
  printf("aevsim compare: %s on %d cycle%s and in %s - INCOMPLETE\n",
         a->c.vehicle, r->n_cycles, r->n_cycles == 1 ? "" : "s",
         a->s.o.sumocfg ? a->s.o.sumocfg : "a running SUMO");
  cli_sumo_print_sets(stdout, &a->s.o);
  print_cycle_lines(r);
  if (r->sumo.completed)
    cli_line(stdout, "status",
             "INCOMPLETE: stopped after the SUMO run had ended (%ld steps, "
             "t = %.2f s); no traffic statistics, report or plots",
             r->sumo.steps, r->sumo.time_s);
  else if (r->sumo.steps > 0)
    cli_line(stdout, "status",
             "INCOMPLETE: the SUMO run stopped after %ld steps (t = %.2f s); "
             "no traffic statistics, report or plots",
             r->sumo.steps, r->sumo.time_s);
  else
    cli_line(stdout, "status",
             "INCOMPLETE: the SUMO run did not start; no traffic statistics, "
             "report or plots");
  return 0;
}

static int print_json(const compare_args *a, const aev_compare_result *r) {
  json_t *j = json_object();
  /* false only in print_incomplete's object */
  json_object_set_new(j, "completed", json_true());
  json_object_set_new(j, "vehicle", cli_json_text(a->c.vehicle));
  json_object_set_new(j, "sets", cli_sumo_sets_json(&a->s.o));
  json_object_set_new(j, "outdir", cli_json_text(a->c.outdir));
  json_object_set_new(j, "report", cli_json_text(r->report_path));
  json_object_set_new(j, "cycles", cycles_json(r, 1));
  json_t *t = json_object();
  json_object_set_new(t, "equipped", json_integer(r->equipped));
  json_object_set_new(t, "counted", json_integer(r->counted));
  json_t *ex = json_object();
  json_object_set_new(ex, "short_trip", json_integer(r->excluded_short));
  json_object_set_new(ex, "running_at_end", json_integer(r->excluded_running));
  json_object_set_new(ex, "teleported", json_integer(r->excluded_teleported));
  json_object_set_new(ex, "stranded", json_integer(r->excluded_stranded));
  json_object_set_new(ex, "removed", json_integer(r->excluded_removed));
  json_object_set_new(ex, "other_vehicle_file",
                      json_integer(r->excluded_other_vehicle));
  json_object_set_new(t, "excluded", ex);
  json_object_set_new(t, "min_trip_km", cli_json_real(a->c.min_trip_m / 1e3));
  json_t *ends = json_object();
  json_object_set_new(ends, "moving_above_mps",
                      cli_json_real(AEV_COUPLE_MOVING_MPS));
  json_object_set_new(ends, "start_moving",
                      json_integer(r->trips_start_moving));
  json_object_set_new(ends, "end_moving", json_integer(r->trips_end_moving));
  json_object_set_new(ends, "start_kinetic_share",
                      cli_json_real(r->start_kinetic_share));
  json_object_set_new(ends, "end_kinetic_share",
                      cli_json_real(r->end_kinetic_share));
  json_object_set_new(t, "trip_ends", ends);
  for (int f = 0; f < AEV_CMP_ENERGY_FIGURES; f++)
    json_object_set_new(t, energy_keys[f], dist_json(&r->energy[f]));
  for (int f = 0; f < AEV_CMP_PATTERN_FIGURES; f++)
    json_object_set_new(t, pattern_keys[f], dist_json(&r->pattern[f]));
  json_object_set_new(t, "representative_id",
                      r->representative_id[0]
                          ? cli_json_text(r->representative_id)
                          : json_null());
  json_object_set_new(t, "completed", json_boolean(r->sumo.completed));
  json_object_set_new(j, "traffic", t);
  json_object_set_new(j, "range_regen_km", cli_json_real(r->range_regen_km));
  json_object_set_new(j, "range_noregen_km",
                      cli_json_real(r->range_noregen_km));
  return cli_json_print(a->s.cmd, j, NULL);
}

/* A cycle runs from rest to rest; traffic trips that SUMO inserts or
 * removes at speed leave out a launch or a last stop. Warned about when the
 * kinetic energy at either end is a noticeable share of the energy. */
#define TRIP_ENDS_WARN_SHARE 0.01

static void warn_trip_ends(const cli_command *cmd,
                           const aev_compare_result *r) {
  if (r->start_kinetic_share > TRIP_ENDS_WARN_SHARE)
    cli_error(cmd,
              "warning: %ld of %ld counted trips start above %g m/s (SUMO "
              "inserted them moving, e.g. departSpeed=\"max\"): the kinetic "
              "energy they bring in, %.1f %% of the traffic energy, is a "
              "launch no powertrain paid for, so the traffic figures are low "
              "against a cycle that starts at rest (scripts/rest-to-rest.py "
              "in aevsim's source writes a copy of the scenario whose trips "
              "start and end at rest; docs/compare.md)",
              r->trips_start_moving, r->counted, AEV_COUPLE_MOVING_MPS,
              100.0 * r->start_kinetic_share);
  if (r->end_kinetic_share > TRIP_ENDS_WARN_SHARE)
    cli_error(cmd,
              "warning: %ld of %ld counted trips end above %g m/s (they left "
              "the net moving; arrivalSpeed=\"0\" stops them): the kinetic "
              "energy they take out, %.1f %% of the traffic energy, is never "
              "braked, so no regen returns any of it and the traffic figures "
              "are high against a cycle that ends at rest "
              "(scripts/rest-to-rest.py in aevsim's source writes a copy of "
              "the scenario whose trips start and end at rest; "
              "docs/compare.md)",
              r->trips_end_moving, r->counted, AEV_COUPLE_MOVING_MPS,
              100.0 * r->end_kinetic_share);
}

/* The warnings aevsim cycle gives about each cycle that was driven, as
 * loaded (cli_warn_cycle) and as driven: one the car could not finish (the
 * SoC floor) or could not follow has figures that are not the cycle's. */
static void warn_cycles(const cli_command *cmd, const compare_args *a,
                        const aev_compare_result *r) {
  for (int j = 0; j < r->n_cycles; j++) {
    const aev_compare_cycle *cy = &r->cycles[j];
    cli_cycle_facts f = {a->cycles[j],
                         cy->name,
                         cy->builtin,
                         "--cycle-dt",
                         a->c.cycle_dt_s,
                         cy->cycle_duration_s,
                         cy->cycle_source_duration_s,
                         cy->cycle_first_speed_mps,
                         cy->cycle_last_speed_mps,
                         cy->cycle_max_speed_mps};
    cli_warn_cycle(cmd, &f);
    if (cy->reached_floor)
      cli_error(cmd,
                "warning: the %s run reached the SoC floor, and from there "
                "the car had no traction: it covered %.2f km in %.0f s and "
                "missed the schedule by up to %.0f %% of its peak speed, so "
                "its figures are not those of the cycle (the battery window "
                "is too small for one cycle)",
                cy->name, cy->distance_m / 1000.0, cy->duration_s,
                cy->max_speed_error_pct);
    else
      cli_warn_cycle_not_followed(cmd, cy->name, cy->distance_m,
                                  cy->cycle_distance_m,
                                  cy->pattern[AEV_CMP_LIMITED_SHARE]);
  }
}

/* compare first removes its earlier outputs from --outdir: none of them
 * may be an input (a representative-cycle.csv or cycles/ID.csv of an
 * earlier run given to --cycles, say). */
static int refuse_clobber(const cli_command *cmd, const compare_args *a) {
  const char *const *outputs = aev_compare_output_files();
  char dir[4096];
  int rc;
  if ((rc = cli_refuse_clobber_in(cmd, a->c.outdir, outputs, "--vehicle",
                                  a->s.o.vehicle)) != 0 ||
      (rc = cli_refuse_clobber_in(cmd, a->c.outdir, outputs, "-c",
                                  a->s.o.sumocfg)) != 0)
    return rc;
  snprintf(dir, sizeof dir, "%s/cycles", a->c.outdir);
  for (int i = 0; i < a->c.n_cycles; i++) {
    const char *p = a->cycles[i];
    size_t n = strlen(p);
    if ((rc = cli_refuse_clobber_in(cmd, a->c.outdir, outputs, "--cycles",
                                    p)) != 0)
      return rc;
    if (n > 4 && strcmp(p + n - 4, ".csv") == 0 && cli_file_in_dir(p, dir))
      return cli_usage_error(cmd,
                             "--cycles %s is in %s, where compare writes "
                             "the vehicles' cycles (an earlier run's are "
                             "removed first): copy it elsewhere or choose "
                             "another --outdir",
                             p, dir);
  }
  return 0;
}

static int compare_main(const cli_command *cmd, int argc, char **argv) {
  static compare_args a; /* large; one per process */
  aev_compare_result *r = NULL;
  aev_error err = {AEV_OK, ""};
  memset(&a, 0, sizeof a);
  cli_sumo_args_init(&a.s, cmd, NULL);
  aev_compare_options_init(&a.c);
  a.cycles[0] = "udds";
  a.cycles[1] = "hwfet";
  a.c.n_cycles = 2;
  int rc = cli_parse(cmd, argc, argv, on_option, &a);
  if (rc != 0) return rc < 0 ? 0 : rc;
  if (!a.s.o.vehicle)
    return cli_usage_error(cmd, "missing required option --vehicle FILE");
  if (!a.c.outdir)
    return cli_usage_error(cmd, "missing required option --outdir DIR");
  if ((rc = cli_sumo_prepare(&a.s)) != 0) return rc;
  if ((rc = refuse_clobber(cmd, &a)) != 0) return rc;
  /* The cycles are driven by the PI driver at --cycle-dt: above its
   * stability limit their figures are wrong (the traffic's are not). */
  aev_vehicle v;
  if (aev_vehicle_load(a.s.o.vehicle, &v, &err) == AEV_OK) {
    if (aev_vehicle_set_list(&v, a.s.sets, a.s.o.n_sets, &err) != AEV_OK)
      return cli_usage_error(cmd, "--set %s", err.message);
    cli_warn_pi_dt(cmd, &v, a.c.cycle_dt_s);
  }
  a.c.vehicle = a.s.o.vehicle;
  a.c.cycles = a.cycles;
  a.c.sumo = a.s.o;
  r = calloc(1, sizeof *r);
  if (!r) {
    cli_error(cmd, "out of memory");
    return CLI_EXIT_INTERNAL;
  }
  aev_status st = aev_compare_run(&a.c, r, &err);
  cli_sumo_run_returned();
  if (a.s.o.on_progress) fprintf(stderr, "\r%*s\r", 100, "");
  if (st != AEV_OK) {
    warn_cycles(cmd, &a, r); /* those that ran, before why the run failed */
    /* Every cycle ran, and then the SUMO part failed or was stopped. */
    int sumo_failed = r->n_cycles == a.c.n_cycles && !r->sumo.completed &&
                      st != AEV_ERR_ARGUMENT && st != AEV_ERR_PARSE &&
                      st != AEV_ERR_MISSING && st != AEV_ERR_RANGE &&
                      st != AEV_ERR_UNKNOWN_CYCLE && st != AEV_ERR_NOMEM;
    char sumo_dir[4096];
    snprintf(sumo_dir, sizeof sumo_dir, "%s/sumo", a.c.outdir);
    if (st == AEV_ERR_INTERRUPTED && r->sumo.completed) {
      /* Stopped after SUMO's part: its outputs are whole, nothing after. */
      print_incomplete(&a, r, sumo_dir);
      cli_error(cmd, "%s: %s", cli_sumo_stop_name(), err.message);
    } else if (sumo_failed) {
      /* What was computed is still printed; the failure says where the
       * outputs of the SUMO run end. */
      print_incomplete(&a, r, sumo_dir);
      cli_sumo_args sa = a.s;
      sa.o.outdir = sumo_dir;
      cli_sumo_report_failure(&sa, st, &err, &r->sumo);
    } else if (st == AEV_ERR_ARGUMENT) /* an option's value: a usage error */
      cli_usage_error(cmd, "%s", err.message);
    else
      cli_error(cmd, "%s", err.message);
    free(r);
    return cli_sumo_exit_code(st);
  }
  rc = a.s.json ? print_json(&a, r) : (print_text(&a, r), 0);
  if (r->counted == 0)
    cli_error(cmd, "warning: no SUMO vehicle was counted (see "
                   "vehicles-counted.csv for the reasons)");
  warn_trip_ends(cmd, r);
  cli_sumo_warn_options(cmd, &a.s.o, &r->sumo);
  warn_cycles(cmd, &a, r);
  free(r);
  return rc;
}

static const cli_option compare_options[] = {
    {"cycles", CLI_OPT_CYCLES, "LIST",
     "comma-separated built-in cycles (udds, hwfet, us06, wltc3b, nedc, ...) "
     "or CSV files (time_s and a speed column, m/s unless its name says "
     "km/h or mph: speed_kmh, kph, 'Speed (km/h)', mph, ...; optional "
     "grade); repeatable, each adding to the list; a value that names an "
     "existing file is one cycle, commas included",
     "udds,hwfet"},
    CLI_SUMO_OPTIONS_WITH("the vehicle compared: driven over the cycles, and "
                          "equipping every passenger-class SUMO vehicle that "
                          "no equip rule matches",
                          "required"),
    {"outdir", CLI_OPT_OUTDIR, "DIR",
     "where the report, plots, CSVs, cycles/ and sumo/ go", "required"},
    {"cycle-dt", CLI_OPT_CYCLE_DT, "S", "time step of the cycle runs", "0.1"},
    {"min-trip-km", CLI_OPT_MIN_TRIP_KM, "KM",
     "SUMO trips shorter than this are not counted in the traffic "
     "statistics (reported as excluded)",
     "1"},
    {"soc-sample", CLI_OPT_SOC_SAMPLE, "N",
     "SUMO vehicles drawn in the SoC-over-time figure (0-7)", "7"},
    {"bootstrap", CLI_OPT_BOOTSTRAP, "N",
     "resamples of the 95 % interval of the traffic aggregates (0 = none)",
     "1000"},
    {"no-plots", CLI_OPT_NO_PLOTS, NULL, "skip the figures", "off"},
    CLI_OPTION_JSON,
    CLI_OPTION_END};

const cli_command cli_cmd_compare = {
    "compare",
    "compare standard cycles with SUMO traffic for one vehicle",
    "--vehicle FILE -c SUMOCFG --outdir DIR [--cycles LIST] [options]",
    "Runs the vehicle on each standard cycle (PI driver) and in the SUMO "
    "scenario (every passenger car equipped with it, unless --equip-* rules "
    "say otherwise), then reports side by side: energy per km, regen share, "
    "SoC drop per 100 km and projected range; the driving-pattern "
    "statistics that explain the difference (mean and max speed, idle "
    "share, stops per km, PKE, RPA, time at a powertrain limit); and the "
    "ratio traffic / cycle with a bootstrap 95 % interval and the p10-p90 "
    "spread over the vehicles. Only trips of --min-trip-km or more that "
    "arrived without teleport or stranding are counted; the rest are listed "
    "with their reason in vehicles-counted.csv. A cycle runs from rest to "
    "rest: how many counted trips start or end above 5 m/s, and the kinetic "
    "energy they carry in and out, are reported ('trip ends'), with a "
    "warning above 1 % of the traffic energy (scripts/rest-to-rest.py "
    "SUMOCFG OUTDIR writes a copy of a scenario whose trips start and end "
    "at rest). Writes report.md, "
    "report.html (self-contained), plots/*.png and *.svg, compare.csv, "
    "representative-cycle.csv (the vehicle closest to the median Wh/km), "
    "cycles/ (every vehicle's speed history) and sumo/ (the coupled run's "
    "traces).",
    compare_options,
    "  aevsim compare --vehicle vehicles/paper-aev.xml --cycles udds,hwfet "
    "-c scenarios/grid/grid.sumocfg --outdir out/compare\n"
    "  aevsim compare --vehicle vehicles/paper-aev.xml --cycles udds "
    "-c scenarios/bologna/bologna.sumocfg --outdir out/bologna --json",
    compare_main};
