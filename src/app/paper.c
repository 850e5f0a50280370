/* paper.c - every experiment of the paper (section "Simulation and
 * Evaluation") with one vehicle, side by side with the paper's figures. */
#include <math.h>
#include <string.h>

#include "aev/sim.h"
#include "aev/units.h"

#define RANGE_MAX_REPEATS 1000
#define ACCEL_MAX_TIME_S 120.0
#define TOPSPEED_TIME_S 300.0

static void add_row(aev_paper_results *r, const char *key, const char *what,
                    const char *unit, double paper, double ours,
                    const char *note) {
  aev_paper_row *row = &r->rows[r->n_rows++];
  row->key = key;
  row->what = what;
  row->unit = unit;
  row->paper = paper;
  row->ours = ours;
  row->paper_note = note;
}

/* Repeats UDDS from the vehicle's initial SoC down to its SoC floor. */
static aev_status range_run(const aev_vehicle *v, const aev_cycle *udds,
                            aev_run_summary *out, aev_error *err) {
  aev_run_options o;
  aev_run_options_init(&o);
  o.repeat = RANGE_MAX_REPEATS;
  o.stop_soc = v->pt.battery.soc_min;
  return aev_run_cycle(v, udds, &o, out, err);
}

aev_status aev_paper_run(const aev_vehicle *v, double dt_s,
                         aev_paper_results *r, aev_error *err) {
  aev_cycle *udds = NULL;
  aev_run_options o;
  aev_status st;
  memset(r, 0, sizeof *r);
  st = aev_cycle_builtin("udds", dt_s, &udds, err);
  if (st != AEV_OK) return st;

  aev_run_options_init(&o);
  st = aev_run_cycle(v, udds, &o, &r->tracking, err);
  if (st == AEV_OK) st = range_run(v, udds, &r->range_regen, err);
  if (st == AEV_OK) {
    aev_vehicle no_regen = *v;
    no_regen.pt.brakes.regen_enabled = 0;
    st = range_run(&no_regen, udds, &r->range_noregen, err);
  }
  aev_cycle_free(&udds);
  if (st == AEV_OK)
    st = aev_run_accel(v, 100.0 / AEV_KMH_PER_MPS, dt_s, ACCEL_MAX_TIME_S, NULL,
                       NULL, &r->accel, err);
  if (st == AEV_OK)
    st = aev_run_topspeed(v, 200.0 / AEV_KMH_PER_MPS, dt_s, TOPSPEED_TIME_S,
                          NULL, NULL, &r->topspeed, err);
  if (st != AEV_OK) return st;

  const aev_run_summary *t = &r->tracking;
  /* A range run that did not reach the SoC floor within its repeats has no
   * range: NAN, shown as not reached. */
  const int full_regen = r->range_regen.stopped_by_soc;
  const int full_plain = r->range_noregen.stopped_by_soc;
  double km_regen = full_regen ? r->range_regen.distance_m / 1000.0 : NAN;
  double km_plain = full_plain ? r->range_noregen.distance_m / 1000.0 : NAN;
  add_row(r, "tracking_max_error_pct",
          "UDDS max speed error, % of the cycle's peak speed", "%", 1.5,
          100.0 * t->max_error_mps / t->cycle_max_speed_mps,
          "\"does not exceed 1.5 %\"");
  add_row(r, "tracking_max_error_kmh", "UDDS max speed error", "km/h",
          1.5 / 100.0 * t->cycle_max_speed_mps * 3.6, t->max_error_mps * 3.6,
          "1.5 % of the UDDS peak (91.25 km/h)");
  add_row(r, "range_regen_cycles", "UDDS cycles to the SoC floor, regen",
          "cycles", 32.0, full_regen ? r->range_regen.cycles : NAN,
          "\"32 UDDS cycles\" (SoC 0.9 to 0.1)");
  add_row(r, "range_regen_km", "Range with regen", "km", 352.0, km_regen,
          "\"approximately 352 km\" (regen 0.5)");
  add_row(r, "range_noregen_km", "Range without regen", "km", 286.0, km_plain,
          "\"approximately 286 km\"");
  add_row(r, "regen_gain_pct", "Range gained by regen", "%", 23.0,
          km_plain > 0.0 ? 100.0 * (km_regen / km_plain - 1.0) : NAN,
          "23 % (Sec. 5.2); 25.5 % (Conclusion)");
  add_row(r, "accel_0_100_s", "0-100 km/h, full throttle", "s", 9.5,
          r->accel.reached ? r->accel.time_s : -1.0, "\"approximately 9.5 s\"");
  add_row(r, "top_speed_kmh", "Top speed (target 200 km/h)", "km/h", 190.0,
          r->topspeed.top_speed_mps * 3.6, "\"approximately 190 km/h\"");
  add_row(r, "time_to_top_s", "Time to top speed (within 1 %)", "s", 19.0,
          r->topspeed.time_to_top_s, "\"about 19 seconds\"");
  add_row(r, "udds_wh_per_km", "UDDS consumption, regen (battery)", "Wh/km",
          (0.8 * 216.0 * 360.0) / 352.0, t->wh_per_km,
          "implied: 0.8 x 216 Ah x 360 V / 352 km");
  return AEV_OK;
}
