/* aev/sim.h - drivers that loop the powertrain step over time: drive cycles
 * (PI or exact driver, repeated, until an SoC floor), full-throttle
 * acceleration, top speed, and the paper's experiments.
 *
 * Like GSL's odeiv2 driver over its stepper: the step is pure (aev/model.h);
 * these functions own the loop, the driver state and the bookkeeping. A
 * per-step callback receives every step (for traces); returning non-zero
 * from it stops the run, which then reports AEV_ERR_INCOMPLETE with the
 * summary filled up to the last finished step. */
#ifndef AEV_SIM_H
#define AEV_SIM_H

#include <stdint.h>

#include "aev/cycle.h"
#include "aev/model.h"
#include "aev/status.h"
#include "aev/vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  AEV_DRIVER_PI,   /* the paper's PI driver (eq. 1), optional feed-forward */
  AEV_DRIVER_EXACT /* imposes the target speed wherever it can be delivered */
} aev_driver_kind;

/* One step as seen by a callback. */
typedef struct {
  double time_s;           /* end of the step */
  double target_speed_mps; /* at the end of the step */
  double pedal;            /* driver output (0 for the exact driver) */
  double grade;            /* rise over run during the step */
  int cycle_index;         /* 0-based repetition */
  const aev_powertrain_state *state;
  const aev_powertrain_output *out;
} aev_step_record;

/* Returns 0 to go on, non-zero to stop the run. */
typedef int (*aev_step_fn)(void *user, const aev_step_record *rec);

typedef struct {
  aev_driver_kind driver;
  int repeat;          /* repetitions of the cycle, >= 1 */
  double soc_start;    /* < 0: the vehicle's soc_initial */
  double stop_soc;     /* stop once SoC <= this (range runs); < 0: never */
  aev_step_fn on_step; /* may be NULL */
  void *user;
} aev_run_options;

/* Fills defaults: PI driver, one repetition, vehicle SoC, no SoC stop. */
void aev_run_options_init(aev_run_options *o);

/* Energy bookkeeping of a run, joules. Electrical side:
 *   chemical = battery_loss + bus, bus = motor_elec + aux,
 *   motor_elec = motor_mech + motor_loss,
 *   motor_mech = wheel + transmission_loss.
 * Mechanical side: wheel = kinetic_delta + rolling + aero + grade + friction.
 */
typedef struct {
  double chemical_j;     /* integral of OCV * I */
  double terminal_out_j; /* battery terminal energy while discharging */
  double terminal_in_j;  /* battery terminal energy while charging (>= 0) */
  double battery_loss_j;
  double aux_j;
  double motor_elec_j;
  double motor_loss_j;
  double motor_mech_j;
  double transmission_loss_j;
  double wheel_j;       /* signed work of the drive/regen force */
  double wheel_drive_j; /* positive part */
  double wheel_regen_j; /* negative part, as a magnitude */
  double friction_j;
  double rolling_j;
  double aero_j;
  double grade_j;
  double kinetic_delta_j;
} aev_energy;

#define AEV_LIMIT_BITS 10

typedef struct {
  double duration_s;
  double distance_m;
  double cycles; /* repetitions completed, fractional */
  double soc_start, soc_end, soc_min;
  double wh_per_km;     /* battery terminal net energy per km; NAN: no km */
  double max_speed_mps; /* reached */
  double max_error_mps; /* max |target - actual| */
  double rms_error_mps;
  double cycle_max_speed_mps; /* reference for the % figures */
  int epa_violations;         /* excursions outside the +-2 mph / +-1 s band */
  double epa_time_outside_s;
  double limited_time_s;               /* time with any AEV_LIMIT_ANY flag */
  double limit_time_s[AEV_LIMIT_BITS]; /* time per flag bit */
  int stopped_by_soc;                  /* 1 if the run ended at stop_soc */
  /* 1 if a run to stop_soc gave up early: at the last whole cycle's SoC
   * drop (soc_drop_per_cycle, <= 0 when it did not drain) the floor is more
   * than twice the repetitions left away. */
  int floor_out_of_reach;
  double soc_drop_per_cycle;
  int completed; /* 1 if every requested step ran */
  aev_energy energy;
} aev_run_summary;

/* Largest step (s) at which the PI driver's discrete loop is stable:
 * 2 / (kp * a_ref), a_ref the larger of the full-pedal braking deceleration
 * and the standstill full-throttle acceleration. Above it the driver
 * oscillates; callers should warn. INFINITY when kp is 0. */
double aev_run_pi_stable_dt_s(const aev_vehicle *v);

/* Runs the cycle (repeated) with the vehicle. */
aev_status aev_run_cycle(const aev_vehicle *v, const aev_cycle *c,
                         const aev_run_options *o, aev_run_summary *out,
                         aev_error *err);

typedef struct {
  int reached;   /* 1 if the speed was reached within max_time_s */
  double time_s; /* interpolated crossing time */
  double distance_m;
  double energy_j;     /* battery terminal energy used */
  uint32_t flags_seen; /* union of limit flags */
} aev_accel_result;

/* Full throttle from standstill on level road until to_speed_mps. */
aev_status aev_run_accel(const aev_vehicle *v, double to_speed_mps, double dt_s,
                         double max_time_s, aev_step_fn on_step, void *user,
                         aev_accel_result *out, aev_error *err);

typedef struct {
  double top_speed_mps; /* highest speed reached */
  double time_to_top_s; /* first time within 1 % of the highest speed */
  /* first time within 0.5 km/h of the target (the PI driver closes in
   * from below); < 0 if never */
  double time_to_target_s;
  double analytic_top_speed_mps; /* aev_powertrain_top_speed_mps */
  /* How much the speed still rose over the run's last second (m/s): above
   * 0.1 % of the top speed the run was too short to find it. */
  double last_second_gain_mps;
  int settled; /* last_second_gain_mps within that 0.1 % */
  uint32_t flags_seen;
} aev_topspeed_result;

/* The PI driver asked for target_mps from standstill for max_time_s (the
 * paper's 200 km/h experiment). */
aev_status aev_run_topspeed(const aev_vehicle *v, double target_mps,
                            double dt_s, double max_time_s, aev_step_fn on_step,
                            void *user, aev_topspeed_result *out,
                            aev_error *err);

/* ---- the paper's experiments ------------------------------------------- */
typedef struct {
  const char *key;  /* stable identifier, e.g. "range_regen_km" */
  const char *what; /* human description */
  const char *unit;
  double paper; /* the paper's figure */
  double ours;
  const char *paper_note; /* how the paper states it */
} aev_paper_row;

#define AEV_PAPER_ROWS 10

typedef struct {
  aev_paper_row rows[AEV_PAPER_ROWS];
  int n_rows;
  aev_run_summary tracking; /* one UDDS with the PI driver */
  aev_run_summary range_regen;
  aev_run_summary range_noregen;
  aev_accel_result accel;
  aev_topspeed_result topspeed;
} aev_paper_results;

/* Runs every experiment of the paper with vehicle v on UDDS at dt_s. */
aev_status aev_paper_run(const aev_vehicle *v, double dt_s,
                         aev_paper_results *out, aev_error *err);

#ifdef __cplusplus
}
#endif
#endif
