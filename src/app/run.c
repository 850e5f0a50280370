/* run.c - the loops over the powertrain step: drive cycles (PI or exact
 * driver), full-throttle acceleration and top speed, with the summary and
 * energy bookkeeping of each run. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "aev/sim.h"
#include "aev/units.h"

#define EPA_SPEED_TOL_MPS (2.0 * AEV_MPS_PER_MPH)
#define EPA_TIME_TOL_S 1.0

void aev_run_options_init(aev_run_options *o) {
  memset(o, 0, sizeof *o);
  o->driver = AEV_DRIVER_PI;
  o->repeat = 1;
  o->soc_start = -1.0;
  o->stop_soc = -1.0;
}

double aev_run_pi_stable_dt_s(const aev_vehicle *v) {
  const aev_powertrain_params *p = &v->pt;
  double m_eff = aev_body_inertial_mass_kg(&p->body);
  double a_brake = p->brakes.full_pedal_decel_mps2 * p->body.mass_kg / m_eff;
  double a_drive = p->motor.max_torque_nm * p->transmission.gear_ratio *
                   p->transmission.efficiency / p->body.wheel_radius_m / m_eff;
  double a_ref = a_brake > a_drive ? a_brake : a_drive;
  if (!(v->driver.kp_per_mps > 0.0)) return INFINITY;
  return 2.0 / (v->driver.kp_per_mps * a_ref);
}

static void init_state(const aev_vehicle *v, double soc_start,
                       aev_powertrain_state *s) {
  memset(s, 0, sizeof *s);
  s->battery.soc = soc_start >= 0.0 ? soc_start : v->pt.battery.soc_initial;
}

/* Adds one step's powers (times dt) into the energy record. */
static void energy_add(aev_energy *e, const aev_powertrain_output *o,
                       double dt_s) {
  double term = o->battery.power_w * dt_s;
  e->chemical_j += o->battery.chemical_power_w * dt_s;
  if (term >= 0.0)
    e->terminal_out_j += term;
  else
    e->terminal_in_j -= term;
  e->battery_loss_j += o->battery.loss_w * dt_s;
  e->aux_j += o->aux_power_w * dt_s;
  e->motor_elec_j += o->motor_elec_power_w * dt_s;
  e->motor_loss_j += o->motor_loss_w * dt_s;
  e->motor_mech_j += o->motor_mech_power_w * dt_s;
  e->transmission_loss_j += o->transmission_loss_w * dt_s;
  e->wheel_j += o->wheel_power_w * dt_s;
  if (o->wheel_power_w >= 0.0)
    e->wheel_drive_j += o->wheel_power_w * dt_s;
  else
    e->wheel_regen_j -= o->wheel_power_w * dt_s;
  e->friction_j += o->friction_power_w * dt_s;
  double dx_m = o->avg_speed_mps * dt_s;
  e->rolling_j += o->road.rolling_n * dx_m;
  e->aero_j += o->road.aero_n * dx_m;
  e->grade_j += o->road.grade_n * dx_m;
}

static void limits_add(aev_run_summary *r, uint32_t flags, double dt_s) {
  for (int b = 0; b < AEV_LIMIT_BITS; b++)
    if (flags & (1u << b)) r->limit_time_s[b] += dt_s;
  if (flags & AEV_LIMIT_ANY) r->limited_time_s += dt_s;
}

/* The EPA trace band around every sample: the schedule's min and max over
 * +-1 s, widened by 2 mph. Built once per run (n values each). */
static int epa_band(const double *target, size_t n, double dt_s, double **lo,
                    double **hi) {
  size_t w = (size_t)lround(EPA_TIME_TOL_S / dt_s);
  *lo = malloc(n * sizeof **lo);
  *hi = malloc(n * sizeof **hi);
  if (!*lo || !*hi) {
    free(*lo);
    free(*hi);
    return -1;
  }
  for (size_t k = 0; k < n; k++) {
    size_t a = k > w ? k - w : 0, b = k + w < n ? k + w : n - 1;
    double vmin = target[a], vmax = target[a];
    for (size_t j = a + 1; j <= b; j++) {
      if (target[j] < vmin) vmin = target[j];
      if (target[j] > vmax) vmax = target[j];
    }
    (*lo)[k] = vmin - EPA_SPEED_TOL_MPS;
    (*hi)[k] = vmax + EPA_SPEED_TOL_MPS;
  }
  return 0;
}

static void summary_finish(const aev_vehicle *v, const aev_powertrain_state *s,
                           double v_start, double sq_err_sum, long steps,
                           aev_run_summary *r) {
  double m_eff = aev_body_inertial_mass_kg(&v->pt.body);
  r->distance_m = s->distance_m;
  r->duration_s = s->time_s;
  r->soc_end = s->battery.soc;
  r->rms_error_mps = steps > 0 ? sqrt(sq_err_sum / (double)steps) : 0.0;
  r->energy.kinetic_delta_j =
      0.5 * m_eff * (s->speed_mps * s->speed_mps - v_start * v_start);
  double net_wh = (r->energy.terminal_out_j - r->energy.terminal_in_j) / 3600.0;
  /* Over no distance there is no energy per km (not 0). */
  r->wh_per_km = s->distance_m > 0.0 ? net_wh / (s->distance_m / 1000.0) : NAN;
}

aev_status aev_run_cycle(const aev_vehicle *v, const aev_cycle *c,
                         const aev_run_options *o, aev_run_summary *r,
                         aev_error *err) {
  memset(r, 0, sizeof *r);
  if (!v || !c || !o)
    return aev_error_set(err, AEV_ERR_ARGUMENT, "run: NULL argument");
  if (o->repeat < 1)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "run: repeat must be >= 1 (got %d)", o->repeat);
  if (o->soc_start > 1.0)
    return aev_error_set(err, AEV_ERR_RANGE,
                         "run: start SoC %g is outside [0, 1]", o->soc_start);
  size_t n = aev_cycle_length(c);
  double dt = aev_cycle_dt_s(c);
  const double *target = aev_cycle_speed_mps(c);
  const double *grade = aev_cycle_grade(c);
  double *band_lo, *band_hi;
  aev_powertrain_state s;
  aev_driver_state ds = {0.0};
  aev_powertrain_output out;
  init_state(v, o->soc_start, &s);
  s.speed_mps = target[0];
  double v_start = s.speed_mps, sq_err = 0.0;
  long steps = 0;
  int outside = 0, stop = 0;

  if (epa_band(target, n, dt, &band_lo, &band_hi) != 0)
    return aev_error_set(err, AEV_ERR_NOMEM, "run: out of memory");
  r->soc_start = r->soc_min = s.battery.soc;
  r->cycle_max_speed_mps = aev_cycle_max_speed_mps(c);
  r->completed = 1;
  for (int rep = 0; rep < o->repeat && !stop; rep++) {
    double soc_rep = s.battery.soc;
    for (size_t k = 0; k + 1 < n && !stop; k++) {
      aev_powertrain_input in = {0};
      double v_next = target[k + 1];
      double pedal = 0.0;
      in.grade = grade[k];
      if (o->driver == AEV_DRIVER_PI) {
        int clamped = 0;
        /* The driver looks at the schedule one step ahead, like a
         * dynamometer driver reading the trace. */
        pedal = aev_driver_step(&v->driver, &ds, v_next, s.speed_mps,
                                (v_next - target[k]) / dt, dt, &clamped);
        in.mode = AEV_DEMAND_PEDAL;
        in.pedal = pedal;
        if (v_next <= 0.0 && s.speed_mps <= 0.0) {
          /* Stopped and to stay stopped: the driver holds the brake (the
           * standing hold of docs/model.md section 6) whatever the PI
           * output, as a driver waiting at a light does; the controller's
           * state runs on. On a downhill the PI's pedal near 0 let the
           * vehicle creep (0.3 m in 60 s on 5 %), braked back asymptotically.
           */
          in.mode = AEV_DEMAND_ACCEL;
          in.accel_mps2 = 0.0;
        }
        aev_powertrain_step(&v->pt, &s, &in, dt, &out);
        if (clamped) out.flags |= AEV_LIMIT_PEDAL;
      } else {
        in.mode = AEV_DEMAND_ACCEL;
        in.accel_mps2 = (v_next - s.speed_mps) / dt;
        aev_powertrain_step(&v->pt, &s, &in, dt, &out);
      }
      double e = v_next - s.speed_mps;
      if (fabs(e) > r->max_error_mps) r->max_error_mps = fabs(e);
      sq_err += e * e;
      steps++;
      if (s.speed_mps > r->max_speed_mps) r->max_speed_mps = s.speed_mps;
      if (s.battery.soc < r->soc_min) r->soc_min = s.battery.soc;
      if (s.speed_mps < band_lo[k + 1] || s.speed_mps > band_hi[k + 1]) {
        if (!outside) r->epa_violations++;
        outside = 1;
        r->epa_time_outside_s += dt;
      } else {
        outside = 0;
      }
      energy_add(&r->energy, &out, dt);
      limits_add(r, out.flags, dt);
      r->cycles = rep + (double)(k + 1) / (double)(n - 1);
      if (o->on_step) {
        aev_step_record rec = {s.time_s, v_next, pedal, in.grade,
                               rep,      &s,     &out};
        if (o->on_step(o->user, &rec)) {
          r->completed = 0;
          stop = 1;
        }
      }
      if (o->stop_soc >= 0.0 && s.battery.soc <= o->stop_soc + 1e-12) {
        r->stopped_by_soc = 1;
        stop = 1;
      }
    }
    /* A run to the floor that cannot get there (a cycle that does not
     * drain the battery, or barely) stops now rather than after the whole
     * repeat count. */
    if (!stop && o->stop_soc >= 0.0 && rep + 1 < o->repeat) {
      double drop = soc_rep - s.battery.soc;
      r->soc_drop_per_cycle = drop;
      if (!(drop > 0.0) ||
          (s.battery.soc - o->stop_soc) / drop > 2.0 * (o->repeat - rep - 1)) {
        r->floor_out_of_reach = 1;
        stop = 1;
      }
    }
  }
  free(band_lo);
  free(band_hi);
  summary_finish(v, &s, v_start, sq_err, steps, r);
  if (!r->completed)
    return aev_error_set(err, AEV_ERR_INCOMPLETE,
                         "run stopped at t = %.1f s by its step callback",
                         s.time_s);
  return AEV_OK;
}

static aev_status check_dt(double dt_s, double max_time_s, aev_error *err) {
  if (!(dt_s > 0.0) || !isfinite(dt_s))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "time step must be a positive number (got %g)", dt_s);
  if (!(max_time_s > 0.0) || !isfinite(max_time_s))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "time limit must be a positive number (got %g)",
                         max_time_s);
  return AEV_OK;
}

aev_status aev_run_accel(const aev_vehicle *v, double to_speed_mps, double dt_s,
                         double max_time_s, aev_step_fn on_step, void *user,
                         aev_accel_result *r, aev_error *err) {
  aev_status st = check_dt(dt_s, max_time_s, err);
  memset(r, 0, sizeof *r);
  if (st != AEV_OK) return st;
  if (!(to_speed_mps > 0.0))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "target speed must be positive (got %g m/s)",
                         to_speed_mps);
  aev_powertrain_state s;
  aev_powertrain_output out;
  aev_powertrain_input in = {0};
  init_state(v, -1.0, &s);
  in.mode = AEV_DEMAND_PEDAL;
  in.pedal = 1.0;
  /* Steps that end within max_time_s (to rounding of the summed time). */
  while (s.time_s < max_time_s - 0.5 * dt_s) {
    double t0 = s.time_s, v0 = s.speed_mps, x0 = s.distance_m;
    double e0 = r->energy_j;
    aev_powertrain_step(&v->pt, &s, &in, dt_s, &out);
    r->flags_seen |= out.flags;
    r->energy_j += out.battery.power_w * dt_s;
    if (on_step) {
      aev_step_record rec = {s.time_s, to_speed_mps, 1.0, 0.0, 0, &s, &out};
      if (on_step(user, &rec))
        return aev_error_set(err, AEV_ERR_INCOMPLETE,
                             "run stopped at t = %.1f s by its callback",
                             s.time_s);
    }
    if (s.speed_mps >= to_speed_mps) {
      /* The crossing within the step, whose acceleration and power are
       * constant: time, distance and energy all at that instant. */
      double f = (to_speed_mps - v0) / (s.speed_mps - v0);
      double a = (s.speed_mps - v0) / dt_s, tf = f * dt_s;
      r->reached = 1;
      r->time_s = t0 + tf;
      r->distance_m = x0 + v0 * tf + 0.5 * a * tf * tf;
      r->energy_j = e0 + f * (r->energy_j - e0);
      return AEV_OK;
    }
  }
  r->distance_m = s.distance_m;
  r->time_s = s.time_s;
  return AEV_OK;
}

/* The PI driver closes in on a target from below and may never cross it
 * exactly (the paper car asked for 100 km/h is at 99.5 km/h after 16.2 s,
 * 99.9 after 27.7 s, 99.99 after 50.3 s): within this of it, it is
 * reached, a quarter of the EPA's 2 mph trace tolerance. */
#define TARGET_REACHED_MPS (0.5 / 3.6)

/* One top-speed pass: the PI driver asked for target from standstill.
 * With threshold > 0 it records the first time speed >= threshold. */
static aev_status topspeed_pass(const aev_vehicle *v, double target_mps,
                                double dt_s, double max_time_s,
                                double threshold_mps, aev_step_fn on_step,
                                void *user, aev_topspeed_result *r,
                                double *t_threshold, aev_error *err) {
  aev_powertrain_state s;
  aev_driver_state ds = {0.0};
  aev_powertrain_output out;
  aev_powertrain_input in = {0};
  init_state(v, -1.0, &s);
  in.mode = AEV_DEMAND_PEDAL;
  *t_threshold = -1.0;
  double v_last_second = 0.0;
  while (s.time_s < max_time_s - 0.5 * dt_s) {
    if (s.time_s <= max_time_s - 1.0 + 0.5 * dt_s) v_last_second = s.speed_mps;
    in.pedal = aev_driver_step(&v->driver, &ds, target_mps, s.speed_mps, 0.0,
                               dt_s, NULL);
    aev_powertrain_step(&v->pt, &s, &in, dt_s, &out);
    r->flags_seen |= out.flags;
    if (s.speed_mps > r->top_speed_mps) r->top_speed_mps = s.speed_mps;
    if (r->time_to_target_s < 0.0 &&
        s.speed_mps >= target_mps - TARGET_REACHED_MPS)
      r->time_to_target_s = s.time_s;
    if (threshold_mps > 0.0 && *t_threshold < 0.0 &&
        s.speed_mps >= threshold_mps)
      *t_threshold = s.time_s;
    if (on_step) {
      aev_step_record rec = {s.time_s, target_mps, in.pedal, 0.0, 0, &s, &out};
      if (on_step(user, &rec))
        return aev_error_set(err, AEV_ERR_INCOMPLETE,
                             "run stopped at t = %.1f s by its callback",
                             s.time_s);
    }
  }
  r->last_second_gain_mps = s.speed_mps - v_last_second;
  return AEV_OK;
}

aev_status aev_run_topspeed(const aev_vehicle *v, double target_mps,
                            double dt_s, double max_time_s, aev_step_fn on_step,
                            void *user, aev_topspeed_result *r,
                            aev_error *err) {
  aev_status st = check_dt(dt_s, max_time_s, err);
  double t_unused, t_top;
  memset(r, 0, sizeof *r);
  if (st != AEV_OK) return st;
  if (!(target_mps > 0.0))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "target speed must be positive (got %g m/s)",
                         target_mps);
  /* First pass finds the top speed, the second when it came within 1 %. */
  r->time_to_target_s = -1.0;
  st = topspeed_pass(v, target_mps, dt_s, max_time_s, 0.0, NULL, NULL, r,
                     &t_unused, err);
  if (st != AEV_OK) return st;
  double top = r->top_speed_mps;
  r->time_to_target_s = -1.0;
  st = topspeed_pass(v, target_mps, dt_s, max_time_s, 0.99 * top, on_step, user,
                     r, &t_top, err);
  r->top_speed_mps = top;
  r->time_to_top_s = t_top;
  r->analytic_top_speed_mps = aev_powertrain_top_speed_mps(&v->pt);
  r->settled = r->last_second_gain_mps <= 1e-3 * top;
  return st;
}
