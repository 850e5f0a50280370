/* aev/couple.h - the powertrain attached to vehicles of a SUMO simulation.
 *
 * SUMO's microscopic traffic supplies each equipped vehicle's realised speed
 * and slope every step; the powertrain runs on that imposed motion (no PI
 * driver) and feeds back what it can deliver next step: the largest
 * acceleration and braking deceleration (Vehicle::setAccel / setDecel, so
 * SUMO's car-following stays in charge and stays safe), a speed cap at the
 * powertrain's top speed, and the state of charge (vehicle parameter
 * "aev.soc", and SUMO's battery device when the vehicle has one).
 *
 * SUMO is reached through a shim library loaded at run time (dlopen), so a
 * build or an installation without SUMO still runs everything else and a
 * SUMO run fails with a clear message. */
#ifndef AEV_COUPLE_H
#define AEV_COUPLE_H

#include <stdint.h>

#include "aev/metrics.h"
#include "aev/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum { AEV_BACKEND_LIBSUMO, AEV_BACKEND_TRACI } aev_backend;

/* What a vehicle does when its battery reaches the SoC floor. */
typedef enum {
  AEV_EMPTY_STOP,  /* no traction: it brakes to a halt and stays stranded */
  AEV_EMPTY_LIMP,  /* drives on at limp_speed_mps from a reserve below the
                      floor, down to SoC 0, then stops */
  AEV_EMPTY_IGNORE /* drives on as SUMO's own battery device does; SoC goes
                      below the floor, and that is recorded */
} aev_empty_policy;

typedef enum {
  AEV_EQUIP_BY_TYPE,
  AEV_EQUIP_BY_PROB,
  AEV_EQUIP_BY_IDS
} aev_equip_kind;

typedef struct {
  aev_equip_kind kind;
  const char *spec; /* "ID=FILE", "P=FILE", "A,B,...=FILE" */
} aev_equip_rule;

/* Progress, for a caller that shows it. */
typedef struct {
  double time_s, end_s; /* end_s < 0 when unknown */
  long steps;
  double wall_s;
  int running, equipped;
} aev_couple_progress;

/* One equipped vehicle, once its record is final (it arrived, or the run
 * ended with it still on the road). */
typedef struct {
  const char *id, *type_id, *vehicle_file;
  double depart_s, arrival_s; /* arrival NAN: still running at the end */
  double distance_m;          /* as the powertrain drove it */
  double energy_out_wh;       /* battery terminal, discharging */
  double energy_in_wh;        /* battery terminal, charging (regen) */
  double soc_start, soc_end, soc_min;
  double soc_floor; /* the vehicle file's soc_min */
  double time_s;    /* time equipped */
  int stranded;     /* reached the SoC floor and stopped */
  int teleports;    /* SUMO teleported it (its history has a jump) */
  /* SUMO removed it before its destination (a collision with
   * --collision.action remove, or --time-to-teleport.remove), or another
   * TraCI client did (--connect); arrival_s is when */
  int removed;
  aev_drive_metrics drive; /* of SUMO's realised speeds */
  /* SUMO's speed when it was equipped and in its last step (a trip from
   * rest to rest has both near 0; AEV_COUPLE_MOVING_MPS) */
  double speed_first_mps, speed_last_mps;
  /* The per-step history from the departure on (n samples, dt_s apart):
   * kept only when the options ask for it, otherwise n = 0 and NULL. */
  size_t n;
  double dt_s;
  const double *speed_mps, *grade, *soc;
  const char *cycle_path; /* the exported cycle file, or NULL */
} aev_couple_vehicle;

typedef struct {
  const char *sumocfg;
  aev_backend backend;
  int gui;                  /* traci: start sumo-gui */
  const char *connect_host; /* traci: connect instead of starting */
  int connect_port;
  int client_order; /* 0 = do not set */
  const char *outdir;
  double trace_period_s; /* sample period of the traces; <= 0: every step */
  double end_s;          /* < 0: the sumocfg's end, or until empty */
  aev_empty_policy on_empty;
  double limp_speed_mps;
  int color_by_soc;
  uint64_t seed;
  int seed_given;      /* pass --seed to SUMO too */
  const char *vehicle; /* --vehicle: every passenger car (may be NULL) */
  /* "key=value" overrides applied in order to every vehicle file as it is
   * loaded (aev_vehicle_set_list): a parameter study in traffic without
   * editing the files. A file they do not fit fails with AEV_ERR_ARGUMENT. */
  const char *const *sets;
  int n_sets;
  const aev_equip_rule *rules;
  int n_rules;
  const char *const *sumo_args; /* extra arguments for SUMO */
  int n_sumo_args;
  const char *shim_path; /* NULL: next to the executable, then the
                            loader's search path */
  /* Each equipped vehicle's speed history as a drive-cycle CSV
   * (time_s,speed_mps,grade from its departure on) in this directory, one
   * file per vehicle, written when its record is final; NULL: none. */
  const char *export_cycles_dir;
  int keep_history; /* hand on_vehicle the per-step history */
  void (*on_progress)(void *user, const aev_couple_progress *p);
  /* Called for every equipped vehicle once its record is final; a non-zero
   * return stops the run with AEV_ERR_INCOMPLETE. */
  int (*on_vehicle)(void *user, const aev_couple_vehicle *v);
  void *user;
  /* Polled before every step (NULL: never): a non-zero return ends the run
   * after the last finished step with AEV_ERR_INTERRUPTED, the outputs
   * closed and marked incomplete (aevsim: SIGINT, SIGTERM). Also asked
   * when a call to SUMO fails, in a step or while SUMO is started and set
   * up: a stop signal cuts a TraCI wait for SUMO short (the caller's
   * handlers should not restart system calls), so a failure while a stop
   * is asked for is the interruption too (AEV_ERR_INTERRUPTED, not
   * AEV_ERR_SUMO; the summary's setup_interrupted says which). */
  int (*should_stop)(void *stop_user);
  void *stop_user;
} aev_couple_options;

void aev_couple_options_init(aev_couple_options *o);

/* The checks on SUMO's values: 150 m/s (540 km/h) is above any road
 * vehicle's speed; 45 degrees (a 100 % grade) is beyond any road (the
 * steepest public streets are about 35 %, 19 degrees). */
#define AEV_SUMO_MAX_SPEED_MPS 150.0
#define AEV_SUMO_MAX_SLOPE_DEG 45.0

/* Vehicles whose SUMO battery device charge is outside their vehicle
 * file's SoC window (docs/coupling.md, "Start SoC"): how many, and the
 * first of them: its SoC (the device's charge over its capacity) and the
 * bound it is beyond (soc_min or soc_max). */
typedef struct {
  long n;
  char id[64], type_id[64];
  double soc, limit;
} aev_couple_soc_outside;

typedef struct {
  int completed; /* 1: ran to its end; 0: stopped by an error */
  /* With AEV_ERR_INTERRUPTED: 1 when the stop came before the first step,
   * while the shim was loaded or SUMO started and set up, and made a call
   * fail (err is that call's failure, e.g. "SUMO (traci) could not load
   * ...: a signal came before SUMO had answered: the SUMO started was
   * killed"); 0 when it came between steps or cut a step short (err:
   * "interrupted at t = ... s (after N steps)"). Either way the outputs
   * are written and closed, saying the run was stopped (with no step in
   * the first case, unless the shim itself could not be loaded). */
  int setup_interrupted;
  double time_s;  /* simulated time reached (that of the last step) */
  double begin_s; /* that of the first step (NAN: no step) */
  double wall_s;
  long steps;
  long vehicles_seen; /* departed */
  long vehicles_equipped;
  long vehicles_arrived; /* equipped vehicles that arrived */
  /* Equipped vehicles that SUMO inserted above AEV_COUPLE_MOVING_MPS, and
   * arrivals whose last step was above it: trips that do not start or end
   * at rest, as a drive cycle does (docs/coupling.md, "A trip's ends"). */
  long departed_moving, arrived_moving;
  int strandings; /* SoC-floor events (stranded, limp, ignored) */
  int teleports;  /* of equipped vehicles, by SUMO */
  int collisions; /* equipped vehicles in a collision (one per vehicle and
                     step) */
  int removed;    /* equipped vehicles SUMO removed before their
                     destination (collision, time-to-teleport.remove, or
                     another TraCI client's remove) */
  /* --equip-ids ids that no file of the scenario declares (a typo equips
   * nothing), and one of them */
  long undeclared_ids;
  char undeclared_id[64];
  /* Values from SUMO that no vehicle can have, replaced by the vehicle's
   * last good one and never fed to the powertrain (docs/errors.md):
   * speeds that are NaN, infinite, negative or above
   * AEV_SUMO_MAX_SPEED_MPS; slopes that are not finite or steeper than
   * AEV_SUMO_MAX_SLOPE_DEG. */
  long sumo_speeds_rejected;
  long sumo_slopes_rejected;
  /* Where equipped vehicles' start SoC came from (docs/coupling.md, "Start
   * SoC"): SUMO's battery device (actualBatteryCapacity over
   * maximumBatteryCapacity), or the vehicle file's soc_initial; of the
   * latter, soc_device_overridden had a device charge that the options'
   * sets left unused (a battery.soc_initial=X among them wins). */
  long soc_from_device, soc_device_overridden;
  /* Equipped vehicles whose battery device's maximumBatteryCapacity is more
   * than AEV_COUPLE_PACK_TOLERANCE off their vehicle file's pack energy
   * (capacity_ah x nominal_voltage_v), the first of them and both figures:
   * the pack is what counts, the device only shows SoC x its capacity. */
  long pack_mismatches;
  char pack_mismatch_id[64];
  double pack_mismatch_device_wh, pack_mismatch_pack_wh;
  /* Device charges outside the vehicle file's SoC window: at or below its
   * floor soc_min (the vehicle starts there, empty from its departure, and
   * --on-empty applies at once), and above its soc_max (it starts at
   * soc_max); each with the first such vehicle. */
  aev_couple_soc_outside soc_below_floor, soc_above_max;
  /* The sampling period used: --trace-period rounded to a whole number of
   * SUMO steps (at least one) when it is not one; 0: every step. */
  double trace_period_s;
  double step_s;      /* SUMO's step length (NAN: SUMO did not start) */
  double distance_km; /* equipped vehicles */
  double energy_out_kwh, energy_in_kwh;
  double soc_min;       /* lowest SoC of any equipped vehicle */
  double limited_share; /* of equipped vehicle-time at a binding limit */
  long limit_commands;  /* setAccel/setDecel calls sent */
  int max_running, max_equipped;
  char backend[16];
} aev_couple_summary;

/* A trip whose first or last SUMO speed is above this does not start or
 * end at rest. */
#define AEV_COUPLE_MOVING_MPS 5.0

/* A battery device's capacity within this share of the pack's energy is
 * taken as the same pack (SUMO prints capacities to 0.01 Wh; files often
 * round the pack to a whole kWh). */
#define AEV_COUPLE_PACK_TOLERANCE 0.05

/* Runs the scenario to its end (or o->end_s). With TraCI, a SUMO that dies
 * makes libtraci write to a closed socket: a caller that wants the error
 * reported rather than the process killed ignores SIGPIPE (aevsim does).
 * On failure the outputs written
 * so far are complete and valid, *s describes the run up to the last
 * finished step with completed = 0, and err says what happened and where. */
aev_status aev_couple_run(const aev_couple_options *o, aev_couple_summary *s,
                          aev_error *err);

#ifdef __cplusplus
}
#endif
#endif
