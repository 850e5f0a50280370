/* cmd_paper.c - `aevsim paper`: every experiment of the paper with one
 * vehicle, side by side with the paper's figures. */
#include <math.h>
#include <string.h>

#include "aev/units.h"
#include "cli.h"

#ifndef AEV_DEFAULT_VEHICLE
#define AEV_DEFAULT_VEHICLE "vehicles/paper-aev.xml"
#endif

#define PAPER_SOC_START 0.9
#define PAPER_SOC_FLOOR 0.1

/* A time the experiment never reached comes back negative. */
static int row_missing(const aev_paper_row *row) {
  return !isfinite(row->ours) ||
         (strcmp(row->unit, "s") == 0 && row->ours < 0.0);
}

static void print_table(const aev_paper_results *res) {
  int w_what = (int)strlen("experiment"), w_unit = (int)strlen("unit");
  for (int i = 0; i < res->n_rows; i++) {
    int n = (int)strlen(res->rows[i].what), u = (int)strlen(res->rows[i].unit);
    if (n > w_what) w_what = n;
    if (u > w_unit) w_unit = u;
  }
  printf("%-*s | %-*s | %9s | %9s | %-23s | %s\n", w_what, "experiment", w_unit,
         "unit", "paper", "ours", "difference (% of paper)", "the paper says");
  for (int i = 0; i < res->n_rows; i++) {
    const aev_paper_row *row = &res->rows[i];
    char ours[32], diff[48];
    double d = row->ours - row->paper;
    if (row_missing(row)) {
      snprintf(ours, sizeof ours, "%s", "-");
      snprintf(diff, sizeof diff, "%s", "not reached");
    } else if (row->paper != 0.0) {
      snprintf(ours, sizeof ours, "%.2f", row->ours);
      snprintf(diff, sizeof diff, "%+.2f (%+.1f %%)", d,
               100.0 * d / fabs(row->paper));
    } else {
      snprintf(ours, sizeof ours, "%.2f", row->ours);
      snprintf(diff, sizeof diff, "%+.2f", d);
    }
    printf("%-*s | %-*s | %9.2f | %9s | %-23s | %s\n", w_what, row->what,
           w_unit, row->unit, row->paper, ours, diff, row->paper_note);
  }
}

static void print_range(const char *label, const aev_run_summary *s) {
  char wh[32] = "-";
  if (isfinite(s->wh_per_km)) snprintf(wh, sizeof wh, "%.1f", s->wh_per_km);
  cli_line(stdout, label,
           "%.2f km, %.2f cycles, %s Wh/km, regen in %.3f kWh, SoC %.4f -> "
           "%.4f",
           s->distance_m / 1000.0, s->cycles, wh,
           s->energy.terminal_in_j / 3.6e6, s->soc_start, s->soc_end);
  if (!s->stopped_by_soc)
    cli_line(stdout, "",
             "not a range: the SoC floor was not reached in %.0f UDDS cycles, "
             "where the runs stop",
             s->cycles);
  /* A range is only comparable where the schedule was followed. */
  cli_line(stdout, "",
           "tracking: max error %.2f km/h, %d EPA violations "
           "(%.0f s outside the band), friction-limited %.1f %% of the time",
           s->max_error_mps * 3.6, s->epa_violations, s->epa_time_outside_s,
           s->duration_s > 0.0
               ? 100.0 * s->limit_time_s[AEV_LIMIT_FRICTION_BIT] / s->duration_s
               : 0.0);
}

static json_t *rows_json(const aev_paper_results *res) {
  json_t *rows = json_array();
  for (int i = 0; i < res->n_rows; i++) {
    const aev_paper_row *row = &res->rows[i];
    int missing = row_missing(row);
    double d = row->ours - row->paper;
    json_t *o = json_pack("{s:s, s:s, s:s}", "key", row->key, "what", row->what,
                          "unit", row->unit);
    json_object_set_new(o, "paper", cli_json_real(row->paper));
    json_object_set_new(o, "ours",
                        missing ? json_null() : cli_json_real(row->ours));
    json_object_set_new(o, "diff", missing ? json_null() : cli_json_real(d));
    json_object_set_new(o, "diff_pct",
                        missing || row->paper == 0.0
                            ? json_null()
                            : cli_json_real(100.0 * d / fabs(row->paper)));
    json_object_set_new(o, "paper_note", cli_json_text(row->paper_note));
    json_array_append_new(rows, o);
  }
  return rows;
}

/* The paper's range figures run from SoC 0.9 down to 0.1; a vehicle with
 * another window runs its own, which the paper's rows do not describe. */
static void warn_soc_window(const cli_command *cmd, const aev_vehicle *v) {
  const aev_battery_params *b = &v->pt.battery;
  if (fabs(b->soc_initial - PAPER_SOC_START) > 1e-9 ||
      fabs(b->soc_min - PAPER_SOC_FLOOR) > 1e-9)
    cli_error(cmd,
              "warning: the paper's range figures are from SoC %.1f down to "
              "%.1f; this vehicle runs from %.4g down to %.4g, so the range "
              "rows do not compare like with like",
              PAPER_SOC_START, PAPER_SOC_FLOOR, b->soc_initial, b->soc_min);
}

static int paper_main(const cli_command *cmd, int argc, char **argv) {
  cli_common_args a = {AEV_DEFAULT_VEHICLE, CLI_DT_DEFAULT_S, NULL, 0, {0}, 0};
  aev_vehicle v;
  aev_error err = {AEV_OK, ""};
  aev_paper_results res;
  int rc = cli_parse(cmd, argc, argv, cli_common_only, &a);
  if (rc != 0) return rc < 0 ? 0 : rc;
  if ((rc = cli_load_vehicle(cmd, &a, &v)) != 0) return rc;
  cli_warn_pi_dt(cmd, &v, a.dt_s);
  warn_soc_window(cmd, &v);
  aev_status st = aev_paper_run(&v, a.dt_s, &res, &err);
  if ((rc = cli_run_status(cmd, st, &err)) != 0) return rc;

  if (a.json) {
    json_t *o = json_pack("{s:s, s:o, s:f}", "vehicle", v.id, "vehicle_file",
                          cli_json_text(a.vehicle), "dt_s", a.dt_s);
    json_object_set_new(o, "rows", rows_json(&res));
    json_object_set_new(o, "tracking", cli_summary_json(&res.tracking));
    json_object_set_new(o, "range_regen", cli_summary_json(&res.range_regen));
    json_object_set_new(o, "range_noregen",
                        cli_summary_json(&res.range_noregen));
    json_object_set_new(o, "accel",
                        cli_accel_json(&res.accel, 100.0 / AEV_KMH_PER_MPS));
    json_object_set_new(
        o, "topspeed",
        cli_topspeed_json(&res.topspeed, 200.0 / AEV_KMH_PER_MPS));
    return cli_json_print(cmd, o, NULL);
  }
  printf("aevsim paper: %s (%s) at dt %g s, UDDS\n\n", v.id, a.vehicle, a.dt_s);
  print_table(&res);
  printf("\nRange runs: UDDS repeated from SoC %.4f down to %.4f\n",
         res.range_regen.soc_start, v.pt.battery.soc_min);
  print_range("with regen", &res.range_regen);
  print_range("without regen", &res.range_noregen);
  return 0;
}

static const cli_option paper_options[] = {{"vehicle", CLI_OPT_VEHICLE, "FILE",
                                            "vehicle definition file in XML",
                                            AEV_DEFAULT_VEHICLE},
                                           CLI_OPTION_DT,
                                           CLI_OPTION_SET,
                                           CLI_OPTION_JSON,
                                           CLI_OPTION_END};

const cli_command cli_cmd_paper = {
    "paper",
    "run every experiment of the paper and compare",
    "[--vehicle FILE] [options]",
    "Runs the paper's experiments with one vehicle: UDDS tracking with the PI "
    "driver, range on repeated UDDS with and without regenerative braking, "
    "0-100 km/h and top speed. Prints our figure beside the paper's for each, "
    "with the difference, then the range runs.",
    paper_options,
    "  aevsim paper\n"
    "  aevsim paper --vehicle vehicles/paper-aev.xml --dt 0.05 --json",
    paper_main};
