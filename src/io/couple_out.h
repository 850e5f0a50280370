/* io/couple_out.h - the output files of a coupled SUMO run, written as the
 * run goes (memory does not grow with simulated time):
 *   soc-trace.csv    one row per equipped vehicle and sample
 *   battery.xml      the same samples in the layout of SUMO's
 *                    --battery-output (same element and attribute names)
 *   vehicles.csv     one row per vehicle, when it arrives or the run ends
 *   strandings.csv   every time a vehicle reached its SoC floor
 *   run.json         "running" while the run goes, then "complete" or
 *                    "incomplete" with the reason and the last step
 * Each row is written with one call, rows are flushed at every timestep, and
 * close ends battery.xml properly, so a run that stops early leaves complete,
 * valid files up to the last finished step. */
#ifndef AEV_IO_COUPLE_OUT_H
#define AEV_IO_COUPLE_OUT_H

#include <stdint.h>

#include "aev/metrics.h"
#include "aev/status.h"

typedef struct aev_couple_out aev_couple_out;

/* The names of the files aev_couple_out_open writes in its folder,
 * NULL-terminated (so that a caller can refuse an input among them). */
const char *const *aev_couple_out_file_names(void);

/* Creates outdir (and parents) if needed and opens the four files, writing
 * their headers. Errors name the path. */
aev_status aev_couple_out_open(const char *outdir, aev_couple_out **out,
                               aev_error *err);

/* What the run was, for run.json (so that its outputs say how they were
 * made): the scenario (NULL: a running SUMO), the backend, the vehicle
 * files and the --set overrides applied to each. Copied; call after open,
 * before the first step. run.json also gets the working directory, which
 * relative paths are relative to ("cwd", absolute; null when it cannot be
 * read). */
typedef struct {
  const char *sumocfg;
  const char *backend;
  const char *const *vehicle_files;
  int n_vehicle_files;
  const char *const *sets;
  int n_sets;
} aev_couple_run_info;
aev_status aev_couple_out_describe(aev_couple_out *o,
                                   const aev_couple_run_info *info,
                                   aev_error *err);

typedef struct {
  double time_s;
  const char *id;
  double speed_mps, accel_mps2, grade;
  double motor_torque_nm, motor_speed_radps;
  double battery_current_a, battery_voltage_v, battery_power_w;
  double soc;
  double accel_limit_mps2; /* the limit that was set on the vehicle */
  double decel_limit_mps2;
  int limit_binding; /* the vehicle drove at its accel/decel limit */
  uint32_t flags;    /* AEV_LIMIT_* of the step */
  /* battery.xml, in SUMO's units (Wh) */
  double energy_consumed_wh;   /* since the previous sample, net */
  double total_consumed_wh;    /* discharge at the terminals so far */
  double total_regenerated_wh; /* charge at the terminals so far */
  double actual_capacity_wh;   /* SoC * capacity */
  double max_capacity_wh;
  double x_m, y_m;
  const char *lane_id;
  double lane_pos_m;
  double time_stopped_s; /* consecutive time at speed < 0.1 m/s */
} aev_couple_sample;

/* Starts the samples of one time (closes the previous <timestep>). Call once
 * per sampled time, before its samples; a time without samples writes
 * nothing. */
aev_status aev_couple_out_timestep(aev_couple_out *o, double time_s,
                                   aev_error *err);
aev_status aev_couple_out_sample(aev_couple_out *o, const aev_couple_sample *s,
                                 aev_error *err);

typedef struct {
  const char *id;
  const char *vehicle_file;
  const char *type_id;
  double depart_s;
  double arrival_s; /* NAN: still running when the run ended */
  double distance_m;
  double energy_out_wh; /* battery terminal, discharging */
  double energy_in_wh;  /* battery terminal, charging (regen) */
  double regen_share;   /* energy_in / energy_out */
  double soc_start, soc_end, soc_min;
  double time_limited_s;          /* a powertrain limit was binding */
  double time_s;                  /* time equipped */
  int stranded;                   /* reached the SoC floor and stopped */
  const aev_drive_metrics *drive; /* NULL: those cells stay empty */
  int teleports;
  long sumo_values_rejected; /* speeds and slopes from SUMO not used */
  /* SUMO's speed when the vehicle was equipped and in its last step: a trip
   * from rest to rest has both near 0 (docs/coupling.md) */
  double speed_first_mps, speed_last_mps;
  /* SUMO removed it before its destination (a collision with
   * --collision.action remove, or --time-to-teleport.remove; or another
   * TraCI client did): arrival_s is
   * when, and completed is 0 */
  int removed;
} aev_couple_vehicle_row;

aev_status aev_couple_out_vehicle(aev_couple_out *o,
                                  const aev_couple_vehicle_row *r,
                                  aev_error *err);

typedef struct {
  double time_s;
  const char *id;
  const char *event; /* "stranded", "limp", "floor-ignored" */
  const char *edge;
  double pos_m;
  double soc;
} aev_couple_stranding;

aev_status aev_couple_out_stranding(aev_couple_out *o,
                                    const aev_couple_stranding *s,
                                    aev_error *err);

/* Remembers where the traces stand before a step is processed (flushes
 * them). */
aev_status aev_couple_out_mark(aev_couple_out *o, aev_error *err);

/* Says how the run ended (completed 0: reason says why, last_step_s is the
 * last finished step, steps how many finished: with none, run.json's
 * last_step_s is null; step_unfinished: a step failed half-way, so close
 * cuts soc-trace.csv and battery.xml back to the last mark, and the traces
 * end at the last finished step). vehicles.csv and strandings.csv keep
 * every row: they are records of vehicles and events, not of steps.
 * Without this call, close marks the run incomplete. */
void aev_couple_out_set_end(aev_couple_out *o, int completed,
                            const char *reason, double last_step_s, long steps,
                            int step_unfinished);

/* Where the equipped vehicles' start SoC came from, for run.json's
 * "start_soc" (written with the end): from SUMO's battery device, or from
 * the vehicle file's soc_initial (of those, device_overridden had a device
 * charge that --set battery.soc_initial left unused); pack_mismatches:
 * devices whose capacity is off the pack's energy; below_floor and
 * above_soc_max: device charges at or below the floor soc_min, and above
 * soc_max. */
typedef struct {
  long from_device, from_file, device_overridden, pack_mismatches;
  long below_floor, above_soc_max; /* device charges outside the window */
} aev_couple_start_socs;

/* Without this call run.json has no "start_soc". */
void aev_couple_out_set_start_soc(aev_couple_out *o,
                                  const aev_couple_start_socs *counts);

/* Ends battery.xml (an incomplete run gets a comment before its end tag),
 * writes run.json ("running" since open; now "complete" or "incomplete"
 * with the reason), flushes and closes everything, frees and nulls *o.
 * Safe on NULL. Reports the first write error if any happened. */
aev_status aev_couple_out_close(aev_couple_out **o, aev_error *err);

#endif
