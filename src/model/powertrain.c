/* powertrain.c - one step of the whole vehicle: demand -> wheel force within
 * the motor, battery, regen and friction limits -> acceleration -> speed,
 * distance, powers and SoC.
 *
 * Forces are held over the step and every work term is taken at the
 * step-average speed v_avg = (v0 + v1) / 2. Then m (v1^2 - v0^2) / 2 equals
 * the net force times v_avg dt exactly, so the energy bookkeeping closes to
 * rounding. Power limits are imposed on F * v_avg(F), which is quadratic in
 * F and solved in closed form. */
#include <math.h>
#include <stddef.h>

#include "aev/model.h"

/* Largest F >= 0 with F * (v0 + slope * (F - f_off)) <= power_w, where
 * slope = dt / (2 m) is how the step-average speed grows with F. */
static double force_for_power(double power_w, double v0, double slope,
                              double f_off) {
  if (isinf(power_w)) return INFINITY;
  if (power_w <= 0.0) return 0.0;
  double b = v0 - slope * f_off;
  double disc = b * b + 4.0 * slope * power_w;
  return 2.0 * power_w / (b + sqrt(disc));
}

typedef struct {
  double m_eff, slope, v0, w0, dt_s;
  double wheel_per_motor_torque; /* G eta_t / r, motoring */
  double max_discharge_w, max_charge_w;
  uint32_t discharge_flag; /* which battery limit sets max_discharge_w */
  uint32_t charge_flag;    /* and max_charge_w */
} step_ctx;

/* Step-average speed for a net force: (v0 + v1) / 2, or v0 / 2 when the
 * vehicle stops within the step (v1 < 0 is held at 0). */
static double avg_speed(const step_ctx *c, double net_n) {
  double v = c->v0 + c->slope * net_n;
  return v < 0.5 * c->v0 ? 0.5 * c->v0 : v;
}

/* Largest traction force F >= 0 with F * avg_speed(F - f_res) <= power_w. */
static double force_at_power(const step_ctx *c, double power_w, double f_res) {
  double f = force_for_power(power_w, c->v0, c->slope, f_res);
  /* Below the force that keeps v1 >= 0, the work is taken at v0 / 2. */
  if (isfinite(f) && c->v0 > 0.0 &&
      c->v0 + c->slope * (f - f_res) < 0.5 * c->v0)
    f = 2.0 * power_w / c->v0;
  return f;
}

/* The speed at which a (nearly) stopped vehicle's braking is rated. */
#define BRAKE_RATING_MPS 1.0

/* Regen fades linearly from full at fade_high to none at fade_low. */
static double regen_fade(const aev_brake_params *b, double speed_mps) {
  if (speed_mps <= 0.0) return 0.0;
  if (speed_mps >= b->regen_fade_high_mps) return 1.0;
  if (speed_mps <= b->regen_fade_low_mps) return 0.0;
  return (speed_mps - b->regen_fade_low_mps) /
         (b->regen_fade_high_mps - b->regen_fade_low_mps);
}

/* The end speed, relative to the start speed, below which a step that
 * slows the vehicle ends at rest: what rounding leaves of a deceleration
 * to 0 is a few ulp (1e-16 of v0). */
#define STOP_REL_TOL 1e-9

/* The motion of a step with these forces held: a vehicle that would
 * reverse stops within the step and is held, the brakes, then the regen,
 * then the (static) road load giving back what would reverse it. (A
 * braking demand comes cut to the force that stops the vehicle, in
 * split_braking: there the brakes give back only rounding.) */
typedef struct {
  double drive_n, friction_n, accel_mps2, v1_mps, v_avg_mps;
  aev_road_load road;
} step_motion;

static void motion_of(const step_ctx *c, double drive_n, double friction_n,
                      aev_road_load road, step_motion *k) {
  double f_res = road.rolling_n + road.aero_n + road.grade_n;
  double net = drive_n - friction_n - f_res;
  double a = net / c->m_eff;
  double v1 = c->v0 + a * c->dt_s;
  if (v1 < 0.0) {
    double excess = c->m_eff * c->v0 / c->dt_s + net; /* < 0 */
    double give = friction_n < -excess ? friction_n : -excess;
    friction_n -= give;
    excess += give;
    if (excess < 0.0 && drive_n < 0.0) {
      give = -drive_n < -excess ? -drive_n : -excess;
      drive_n += give;
      excess += give;
    }
    if (excess < 0.0 && f_res > 0.0) {
      double s = (f_res + excess) / f_res;
      road.rolling_n *= s;
      road.aero_n *= s;
      road.grade_n *= s;
    }
  }
  /* Ends at rest: one that would reverse, and a stop that rounding leaves
   * a few ulp short (a deceleration to rest from 0.008 m/s in 1 s ended at
   * 1.7e-18 m/s). A speed left above 0 is a vehicle still rolling, and the
   * motor then held its rolling resistance at stall, with the losses of
   * that torque, for as long as it stood (the standstill hold is for v0 <=
   * 0). The force the second drops is 1e-9 of m v0 / dt at most. */
  if (v1 < 0.0 || (v1 > 0.0 && v1 <= STOP_REL_TOL * c->v0)) {
    v1 = 0.0;
    a = -c->v0 / c->dt_s;
  }
  k->drive_n = drive_n;
  k->friction_n = friction_n;
  k->accel_mps2 = a;
  k->v1_mps = v1;
  k->v_avg_mps = 0.5 * (c->v0 + v1);
  k->road = road;
}

/* Electrical power the motor takes from the bus (< 0: gives to it) for a
 * wheel force held at a step-average speed. */
static double motor_bus_w(const aev_powertrain_params *p, double drive_n,
                          double v_avg_mps) {
  double w = v_avg_mps * p->transmission.gear_ratio / p->body.wheel_radius_m;
  double torque = aev_transmission_motor_torque_nm(
      &p->transmission, drive_n * p->body.wheel_radius_m);
  return aev_motor_electrical_power_w(&p->motor, torque, w, torque * w);
}

/* Bus power of a traction force with the motion the step will have. */
static double traction_bus_w(const aev_powertrain_params *p, const step_ctx *c,
                             aev_road_load road, double f) {
  step_motion k;
  motion_of(c, f, 0.0, road, &k);
  return motor_bus_w(p, k.drive_n, k.v_avg_mps);
}

/* Largest F in [f_lo, f_hi] whose bus power is within bus_w, by bisection
 * (f_lo within it, f_hi not): the closed forms take the efficiency at one
 * point and the predicted average speed, which a loss model, a map or a
 * step that stops the vehicle (averaged at v0 / 2) make inexact. F = 0
 * takes nothing. The bus power rises with F. */
static double traction_within(const aev_powertrain_params *p, const step_ctx *c,
                              aev_road_load road, double f_lo, double f_hi,
                              double bus_w) {
  double lo = f_lo, hi = f_hi;
  for (int it = 0; it < 100 && hi - lo > 1e-12 * hi; it++) {
    double mid = 0.5 * (lo + hi);
    if (traction_bus_w(p, c, road, mid) <= bus_w)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

/* The highest speed the vehicle is let reach: the motor's maximum speed
 * through the gear, a hair below it (at the maximum itself the torque
 * envelope has nothing left). */
static double hold_speed_mps(const aev_powertrain_params *p) {
  return (1.0 - 1e-9) * p->motor.max_speed_radps * p->body.wheel_radius_m /
         p->transmission.gear_ratio;
}

/* Traction force limit at the wheels and the flag of the binding limit. */
static double traction_limit(const aev_powertrain_params *p, const step_ctx *c,
                             aev_road_load road, double demand_n,
                             uint32_t *flag) {
  const aev_motor_params *m = &p->motor;
  double eta_t = p->transmission.efficiency;
  double f_res = road.rolling_n + road.aero_n + road.grade_n;
  double dt_s = c->dt_s;
  double bus_w = c->max_discharge_w - p->auxiliary_power_w;
  double f = demand_n;
  *flag = 0;
  if (c->w0 >= m->max_speed_radps) {
    *flag = AEV_LIMIT_MOTOR_SPEED;
    return 0.0;
  }
  /* Do not cross the maximum motor speed within the step. */
  double f_speed = f_res + c->m_eff * (hold_speed_mps(p) - c->v0) / dt_s;
  if (f_speed < f) {
    f = f_speed;
    *flag = AEV_LIMIT_MOTOR_SPEED;
  }
  double f_torque = m->max_torque_nm * c->wheel_per_motor_torque;
  if (f_torque < f) {
    f = f_torque;
    *flag = AEV_LIMIT_TORQUE;
  }
  /* Solve for the power limit only when the candidate breaks it. */
  double p_max_wheel = m->max_power_w * eta_t;
  if (f * avg_speed(c, f - f_res) > p_max_wheel) {
    f = force_at_power(c, p_max_wheel, f_res);
    *flag = AEV_LIMIT_MOTOR_POWER;
  }
  if (bus_w <= 0.0) {
    *flag = c->discharge_flag;
    return 0.0;
  }
  /* Battery: F v_avg <= bus * eta_m * eta_t, with eta_m at the operating
   * point; a map makes it a fixed point, which converges in a few steps. */
  int constant_eta =
      m->map.n_speed < 2 && !m->losses.enabled && m->loss_map.n_torque < 2;
  const double f_motor = f; /* what the motor alone allows */
  for (int it = 0; it < 4; it++) {
    double v_avg = avg_speed(c, f - f_res);
    double torque = f / c->wheel_per_motor_torque;
    double w = v_avg * p->transmission.gear_ratio / p->body.wheel_radius_m;
    double eta_m = aev_motor_efficiency(m, torque, w);
    double elec = f * v_avg / (eta_t * eta_m);
    if (elec <= bus_w * (1.0 + 1e-12)) break;
    f = force_at_power(c, bus_w * eta_m * eta_t, f_res);
    *flag = c->discharge_flag;
    if (constant_eta) break;
  }
  if (f < 0.0) f = 0.0;
  /* The limit, made sure of with the motion and the losses the step will
   * have (a loss model also loses at stall, where eta_m says 1). */
  if (isfinite(f) && traction_bus_w(p, c, road, f) > bus_w * (1.0 + 1e-12)) {
    f = traction_within(p, c, road, 0.0, f, bus_w);
    *flag = c->discharge_flag;
  } else if (*flag == c->discharge_flag && !constant_eta && f < f_motor &&
             isfinite(f_motor)) {
    /* Within the budget but maybe short of it: the fixed point takes the
     * efficiency of the force before it, which at a higher torque is
     * lower, so it can land below the largest force the battery allows
     * (full pedal, and the acceleration limit SUMO is given, fell 1-5 %
     * short in 0-100 km/h with a current limit binding). That force lies
     * between f and what the motor alone allows. */
    f = traction_within(p, c, road, f, f_motor, bus_w);
  }
  return f;
}

/* Regenerative force limit (magnitude at the wheels) at step-average speed
 * v_avg; when it binds, the flag is AEV_LIMIT_REGEN, and *battery (may be
 * NULL) says whether what the battery accepts set it (else the motor's
 * regen envelope). */
static double regen_limit(const aev_powertrain_params *p, const step_ctx *c,
                          double v_avg, int *battery) {
  const aev_motor_params *m = &p->motor;
  double eta_t = p->transmission.efficiency;
  double gr = p->transmission.gear_ratio / p->body.wheel_radius_m;
  double w = v_avg * gr;
  /* Past the maximum speed (a downhill the brakes cannot hold) the motor
   * still brakes within its regen envelope, which falls as power / speed:
   * the drive protects itself by braking, it does not let go. */
  if (v_avg <= 0.0) return 0.0;
  /* Generating: motor torque = wheel torque * eta_t / G. */
  double f_torque = m->regen_max_torque_nm * gr / eta_t;
  double f_power = m->regen_max_power_w / (eta_t * v_avg);
  double f = f_torque < f_power ? f_torque : f_power;
  if (battery) *battery = 0;
  /* Bus acceptance: the battery's charge limit plus what the auxiliaries
   * draw directly. */
  double accept_w = c->max_charge_w + p->auxiliary_power_w;
  double eta_m = aev_motor_efficiency(m, -f * eta_t / gr, w); /* generating */
  /* No charge reaches the bus when the losses take it all: no limit. */
  if (eta_m > 0.0) {
    double f_batt = accept_w / (eta_t * eta_m * v_avg);
    if (f_batt < f) {
      f = f_batt;
      if (battery) *battery = 1;
    }
  }
  if (f < 0.0) f = 0.0;
  /* With a loss model or a map, eta_m at the torque limit is not eta_m at
   * the force the battery allows: make sure of the limit by bisection. */
  if (-motor_bus_w(p, -f, v_avg) > accept_w + 1e-12 * fabs(accept_w)) {
    double lo = 0.0, hi = f;
    for (int it = 0; it < 100 && hi - lo > 1e-12 * hi; it++) {
      double mid = 0.5 * (lo + hi);
      if (-motor_bus_w(p, -mid, v_avg) <= accept_w)
        lo = mid;
      else
        hi = mid;
    }
    f = lo;
    if (battery) *battery = 1;
  }
  return f;
}

static void finish_step(const aev_powertrain_params *p, aev_powertrain_state *s,
                        const step_ctx *c, double drive_n, double friction_n,
                        aev_road_load road, double dt_s,
                        aev_powertrain_output *o) {
  step_motion k;
  motion_of(c, drive_n, friction_n, road, &k);
  drive_n = k.drive_n;
  friction_n = k.friction_n;
  road = k.road;
  double f_res = road.rolling_n + road.aero_n + road.grade_n;
  double a = k.accel_mps2, v1 = k.v1_mps;
  double v_avg = 0.5 * (c->v0 + v1);
  const aev_motor_params *m = &p->motor;
  double gr = p->transmission.gear_ratio / p->body.wheel_radius_m;
  double w_avg = v_avg * gr;
  double wheel_torque = drive_n * p->body.wheel_radius_m;
  double torque =
      aev_transmission_motor_torque_nm(&p->transmission, wheel_torque);
  double p_wheel = drive_n * v_avg;
  double p_mech = torque * w_avg;
  double eta_m = aev_motor_efficiency(m, torque, w_avg);
  double p_elec = aev_motor_electrical_power_w(m, torque, w_avg, p_mech);
  /* With regen off the drive feeds nothing to the bus. Its one braking
   * torque then is the standing hold's (§6), which turns, generating, where
   * a pull beyond the brakes sets the vehicle rolling within the step: the
   * drive dissipates that power (a loss), the battery gains nothing. */
  if (!p->brakes.regen_enabled && p_elec < 0.0) {
    p_elec = 0.0;
    eta_m = 0.0;
  }
  /* Auxiliaries get what the battery can still give beside the motor, and
   * what regen gives them: at the SoC floor they run on regen first. A cut
   * is flagged with the battery limit that made it. */
  double aux = p->auxiliary_power_w;
  if (p_elec + aux > c->max_discharge_w) {
    aux = c->max_discharge_w - p_elec;
    if (aux < 0.0) aux = 0.0;
    if (aux > p->auxiliary_power_w) aux = p->auxiliary_power_w;
    if (aux < p->auxiliary_power_w * (1.0 - 1e-9))
      o->flags |= c->discharge_flag;
  }
  aev_battery_step(&p->battery, &s->battery, p_elec + aux, dt_s, &o->battery);

  o->accel_mps2 = a;
  o->speed_mps = v1;
  o->wheel_force_n = drive_n;
  o->friction_force_n = friction_n;
  o->road = road;
  o->motor_torque_nm = torque;
  o->motor_speed_radps = w_avg;
  o->motor_mech_power_w = p_mech;
  o->motor_elec_power_w = p_elec;
  o->motor_efficiency = eta_m;
  o->motor_loss_w = p_elec - p_mech;
  o->transmission_loss_w = p_mech - p_wheel;
  o->wheel_power_w = p_wheel;
  o->friction_power_w = friction_n * v_avg;
  o->road_power_w = f_res * v_avg;
  o->avg_speed_mps = v_avg;
  o->aux_power_w = aux;
  o->regen_power_w = p_elec < 0.0 ? -p_elec : 0.0;
  o->motor_current_a =
      o->battery.voltage_v > 0.0 ? p_elec / o->battery.voltage_v : 0.0;
  o->flags |= o->battery.flags;
  /* Carried past the maximum motor speed (what the brakes could not hold,
   * or a vehicle that starts there): flagged whatever else bound. */
  if (v1 * gr > m->max_speed_radps) o->flags |= AEV_LIMIT_MOTOR_SPEED;

  s->time_s += dt_s;
  s->speed_mps = v1;
  s->distance_m += v_avg * dt_s;
}

static void init_ctx(const aev_powertrain_params *p,
                     const aev_powertrain_state *s, double dt_s, step_ctx *c) {
  c->m_eff = aev_body_inertial_mass_kg(&p->body);
  c->dt_s = dt_s;
  c->slope = dt_s / (2.0 * c->m_eff);
  c->v0 = s->speed_mps > 0.0 ? s->speed_mps : 0.0;
  c->w0 = c->v0 * p->transmission.gear_ratio / p->body.wheel_radius_m;
  c->wheel_per_motor_torque = p->transmission.gear_ratio *
                              p->transmission.efficiency /
                              p->body.wheel_radius_m;
  aev_battery_power_limits(&p->battery, &s->battery, dt_s, &c->max_discharge_w,
                           &c->max_charge_w, &c->discharge_flag,
                           &c->charge_flag);
}

/* Splits a braking demand (magnitude at the wheels) between regen and
 * friction. Regen takes the share that returns regen_efficiency of the
 * braking work to the bus (or, with regen_share, that share of the force,
 * the return following from the motor's losses), or more when the friction
 * brake cannot cover the rest; friction makes up what regen cannot. */
/* Bus power regen force r gives (> 0 into the bus) with the friction brake
 * taking the rest of the braking demand within its limit, with the motion
 * the step will have. */
static double regen_bus_w(const aev_powertrain_params *p, const step_ctx *c,
                          aev_road_load road, double brake_n, double r) {
  double f = brake_n - r;
  if (f > p->brakes.max_friction_force_n) f = p->brakes.max_friction_force_n;
  step_motion k;
  motion_of(c, -r, f, road, &k);
  return -motor_bus_w(p, k.drive_n, k.v_avg_mps);
}

/* The regen force a share of the braking force asks of the motor: at least
 * what the friction brake, at most f_max, leaves of brake_n. */
static double regen_want_n(double share, double brake_n, double f_max) {
  double want = share * brake_n;
  return brake_n - want > f_max ? brake_n - f_max : want;
}

static void split_braking(const aev_powertrain_params *p, const step_ctx *c,
                          double brake_n, aev_road_load road, double *regen_n,
                          double *friction_n, uint32_t *flags) {
  const aev_brake_params *b = &p->brakes;
  double f_res = road.rolling_n + road.aero_n + road.grade_n;
  double f_max = b->max_friction_force_n;
  double r = 0.0, f = 0.0;
  int regen_limited = 0, by_battery = 0;
  double gr = p->transmission.gear_ratio / p->body.wheel_radius_m;
  double eta_t = p->transmission.efficiency;
  if (c->v0 <= 0.0) {
    /* Standing: the brakes only hold the vehicle. Where the slope pulls
     * harder than the friction brake holds, the motor holds the rest, as a
     * drive unit's hill hold does: torque at zero speed, which costs its
     * losses at stall and returns nothing. Only a pull beyond both moves
     * the vehicle, flagged. */
    double pull = -f_res;
    double want = brake_n < pull ? brake_n : pull;
    f = brake_n < f_max ? brake_n : f_max;
    double hold = 0.0;
    if (pull > f_max) {
      double cap =
          -aev_transmission_wheel_torque_nm(
              &p->transmission, -aev_motor_max_torque_nm(&p->motor, 0.0)) /
          p->body.wheel_radius_m;
      if (want > f_max) hold = want - f_max < cap ? want - f_max : cap;
      if (pull > f_max + cap) *flags |= AEV_LIMIT_FRICTION;
    }
    *regen_n = hold;
    *friction_n = f;
    return;
  }
  /* A stop step: braking beyond what ends the step at rest would reverse
   * the vehicle and is not applied, so the split below is of the braking
   * that acts. Splitting the whole demand and giving the excess back after
   * (friction first) let the motor take more than its share, and brake at
   * a net draw where the share rule leaves it out (docs/model.md §6). */
  double stop_n = c->m_eff * c->v0 / c->dt_s - f_res;
  if (brake_n > stop_n) brake_n = stop_n > 0.0 ? stop_n : 0.0;
  double fade = b->regen_enabled ? regen_fade(b, c->v0) : 0.0;
  double v_avg = c->v0 - c->slope * (brake_n + f_res);
  /* The share the motor's efficiency is taken at: regen_share, or the
   * last pass's (at first the most, 1). */
  double share_at = b->regen_share > 0.0 ? b->regen_share : 1.0;
  for (int it = 0; it < 60; it++) {
    double r_prev = r;
    if (v_avg < 0.0) v_avg = 0.5 * c->v0; /* stops within the step */
    if (fade > 0.0) {
      double lim = regen_limit(p, c, v_avg, &by_battery);
      /* The motor efficiency at the force that share gives (within the
       * limits): the regen operating point. Taken at the whole braking
       * torque instead, the motor was let out where its losses eat the
       * whole demand's power but not its share's: 0 -> 649 W of regen
       * across 0.1 mm/s of speed in the fade. */
      double at = regen_want_n(share_at * fade, brake_n, f_max);
      if (at > lim) at = lim;
      double eta_m =
          aev_motor_efficiency(&p->motor, -at * eta_t / gr, v_avg * gr);
      /* Where the motor's losses eat the whole regen power (a loss model
       * at low speed) regen returns nothing: friction brakes instead. The
       * share that returns regen_efficiency of the braking work to the
       * bus is taken at the next pass's operating point. */
      double share = eta_m <= 0.0 ? 0.0
                     : b->regen_share > 0.0
                         ? b->regen_share
                         : b->regen_efficiency / (eta_t * eta_m);
      share = share > 1.0 ? 1.0 : share;
      if (share > 0.0) share_at = share;
      double want = regen_want_n(share * fade, brake_n, f_max);
      regen_limited = want > lim;
      r = regen_limited ? lim : want;
    }
    f = brake_n - r;
    if (f > f_max) f = f_max;
    v_avg = c->v0 - c->slope * (r + f + f_res);
    /* Settled: the next pass would repeat this one (same r, f, v_avg). */
    if (it >= 1 && fabs(r - r_prev) <= 1e-9 * brake_n) break;
  }
  /* Regen whose losses exceed the power it brakes would draw from the bus
   * (the passes above take eta_m at another torque): the friction brake
   * takes it where it has room, as where eta_m is 0 (docs/model.md §6). */
  if (r > 0.0 && regen_bus_w(p, c, road, brake_n, r) < 0.0) {
    double must = brake_n - f_max; /* what friction cannot take */
    r = must <= 0.0 ? 0.0 : (must < r ? must : r);
    f = brake_n - r;
    if (f > f_max) f = f_max;
  }
  /* What the motor then draws must be there: at the SoC floor the battery
   * gives nothing, and a draw beyond what it gives was braking paid for by
   * no one (the battery cut its current, the motor kept its force: 6.7 kW
   * out of nothing in a probe). Then the motor does not brake; what the
   * friction brake cannot take is flagged with the battery's limit. */
  if (r > 0.0 && -regen_bus_w(p, c, road, brake_n, r) >
                     c->max_discharge_w + 1e-12 * fabs(c->max_discharge_w)) {
    r = 0.0;
    f = brake_n < f_max ? brake_n : f_max;
    *flags |= c->discharge_flag;
  }
  /* The battery's limit was taken at the average speed of the pass before:
   * make sure of it with the motion the step will have. Regen handed to
   * the friction brake leaves the motion as it is while the brake has
   * room. */
  double accept_w = c->max_charge_w + p->auxiliary_power_w;
  if (r > 0.0 &&
      regen_bus_w(p, c, road, brake_n, r) > accept_w + 1e-12 * fabs(accept_w)) {
    double lo = 0.0, hi = r;
    for (int it = 0; it < 100 && hi - lo > 1e-12 * hi; it++) {
      double mid = 0.5 * (lo + hi);
      if (regen_bus_w(p, c, road, brake_n, mid) <= accept_w)
        lo = mid;
      else
        hi = mid;
    }
    r = lo;
    f = brake_n - r;
    if (f > f_max) f = f_max;
    regen_limited = by_battery = 1;
  }
  /* Regen held back by what the battery accepts also names that limit
   * (soc at a full battery, current, battery_power). */
  if (regen_limited)
    *flags |= AEV_LIMIT_REGEN | (by_battery ? c->charge_flag : 0u);
  if (r + f < brake_n * (1.0 - 1e-9)) *flags |= AEV_LIMIT_FRICTION;
  *regen_n = r;
  *friction_n = f;
}

void aev_powertrain_step(const aev_powertrain_params *p,
                         aev_powertrain_state *s,
                         const aev_powertrain_input *in, double dt_s,
                         aev_powertrain_output *out) {
  step_ctx c;
  init_ctx(p, s, dt_s, &c);
  aev_road_load road = aev_body_road_load(&p->body, c.v0, in->grade);
  double f_res = road.rolling_n + road.aero_n + road.grade_n;
  double drive = 0.0, friction = 0.0, demand;
  uint32_t flags = 0;

  if (in->mode == AEV_DEMAND_PEDAL) {
    double u = in->pedal > 1.0 ? 1.0 : (in->pedal < -1.0 ? -1.0 : in->pedal);
    if (u >= 1.0) {
      /* Full pedal asks for all there is, so that whichever limit binds
       * (torque, power, speed, battery) is the one reported. */
      demand = INFINITY;
    } else if (u > 0.0) {
      double t_env = aev_motor_max_torque_nm(&p->motor, c.w0);
      demand = u * t_env * c.wheel_per_motor_torque;
      if (c.w0 >= p->motor.max_speed_radps) flags |= AEV_LIMIT_MOTOR_SPEED;
    } else {
      demand = u * p->body.mass_kg * p->brakes.full_pedal_decel_mps2;
    }
  } else if (c.v0 <= 0.0 && in->accel_mps2 <= 0.0) {
    /* Standing and asked to stay: the brakes hold the vehicle against a
     * downhill pull (split_braking); an uphill one is held below. */
    demand = f_res < 0.0 ? f_res : 0.0;
  } else {
    demand = c.m_eff * in->accel_mps2 + f_res;
  }

  /* The motor never runs above its maximum speed: where the road (a long
   * downhill) or the demand would carry the vehicle past the speed it
   * allows, the brakes hold it there as a drive unit's overspeed
   * protection does (what the brakes cannot hold they flag). Traction
   * below that speed is capped in traction_limit. */
  double f_cap = f_res + c.m_eff * (hold_speed_mps(p) - c.v0) / dt_s;
  /* A demand of the hold itself, as the acceleration limit gives it, is at
   * the limit but met (whatever rounding does to it): flagged, not a
   * tracking miss. */
  const double hold_tol_n = 1e-9 * fabs(f_cap);
  int hold_met = 0;
  if (f_cap <= 0.0 && demand > f_cap - hold_tol_n) {
    hold_met = demand <= f_cap + hold_tol_n;
    demand = f_cap;
    flags |= AEV_LIMIT_MOTOR_SPEED;
  }

  /* Standing on an uphill and not asked to move: the slope pulls back by
   * its grade force less the static rolling load. The model does not let
   * the vehicle roll back; the brakes hold it as a hill hold does, the
   * friction brake up to its limit, then the motor with a forward torque
   * at stall (which costs its losses at stall), as downhill (split_braking).
   * A pull beyond both is flagged: the vehicle would roll back. */
  double back_n = road.grade_n - road.rolling_n, hold_friction_n = -1.0;
  double traction_n = demand; /* asked of the motor, forward */
  uint32_t short_flag = 0;    /* set beside the limit when it falls short */
  if (c.v0 <= 0.0 && demand <= 0.0 && back_n > 0.0) {
    double f_max = p->brakes.max_friction_force_n;
    hold_friction_n = back_n < f_max ? back_n : f_max;
    traction_n = back_n - f_max; /* > 0: the motor holds the rest */
    short_flag = AEV_LIMIT_FRICTION;
  }
  /* (one call of traction_limit, which the compiler then inlines) */
  if (traction_n > 0.0) {
    uint32_t flag = 0;
    if (in->traction_cut) {
      drive = 0.0;
      flag = AEV_LIMIT_SOC;
    } else {
      drive = traction_limit(p, &c, road, traction_n, &flag);
    }
    /* short of it beyond rounding: a demand of the road load itself, as
     * the acceleration limit gives it with no traction (the SoC floor),
     * comes out a few 1e-13 N above 0 */
    if (drive < traction_n * (1.0 - 1e-9) - 1e-9 * c.m_eff)
      flags |= flag | short_flag;
    if (isinf(demand)) demand = drive; /* full pedal: report what it got */
  } else if (demand < 0.0 && hold_friction_n < 0.0) {
    double regen;
    split_braking(p, &c, -demand, road, &regen, &friction, &flags);
    drive = -regen;
  }
  out->flags = flags;
  out->demand_force_n = demand;
  finish_step(p, s, &c, drive, friction, road, dt_s, out);
  /* The holding brake's force (no work: the vehicle stands). */
  if (hold_friction_n >= 0.0) out->friction_force_n = hold_friction_n;
  /* Regen that hit its limit (its own or the battery's) while the friction
   * brake made up the rest met the motion; any other limit did not. */
  uint32_t met = AEV_LIMIT_REGEN;
  if (demand < 0.0 && (flags & AEV_LIMIT_REGEN)) met |= c.charge_flag;
  if (hold_met &&
      !(out->flags & AEV_LIMIT_ANY & ~(AEV_LIMIT_MOTOR_SPEED | met)))
    met |= AEV_LIMIT_MOTOR_SPEED;
  if (in->mode == AEV_DEMAND_ACCEL && (flags & AEV_LIMIT_ANY & ~met))
    out->flags |= AEV_LIMIT_TRACKING;
}

/* The deceleration the brakes and a road load of f_road_n give: regen rated
 * at speed v + friction limit + f_road_n, over m_eff. */
static double brake_capability(const aev_powertrain_params *p,
                               const step_ctx *c, double v, double f_road_n) {
  double regen = 0.0;
  if (p->brakes.regen_enabled && regen_fade(&p->brakes, v) > 0.0) {
    step_ctx moving = *c;
    moving.v0 = v;
    moving.w0 = v * p->transmission.gear_ratio / p->body.wheel_radius_m;
    /* As in a step: the faded share is what the motor takes while the
     * friction brake has room; beyond it the motor takes all it can
     * wherever the fade is not 0. */
    regen = regen_limit(p, &moving, v, NULL);
  }
  return (regen + p->brakes.max_friction_force_n + f_road_n) / c->m_eff;
}

void aev_powertrain_accel_limits(const aev_powertrain_params *p,
                                 const aev_powertrain_state *s, double grade,
                                 double dt_s, int traction_cut,
                                 double *max_accel_mps2,
                                 double *max_decel_mps2) {
  step_ctx c;
  uint32_t flag;
  init_ctx(p, s, dt_s, &c);
  aev_road_load road = aev_body_road_load(&p->body, c.v0, grade);
  double f_res = road.rolling_n + road.aero_n + road.grade_n;
  double drive =
      traction_cut ? 0.0 : traction_limit(p, &c, road, INFINITY, &flag);
  *max_accel_mps2 = (drive - f_res) / c.m_eff; /* < 0: cannot hold speed */
  /* A downhill that would carry the vehicle past the motor's maximum speed
   * within the step: the step's overspeed hold brakes it to that speed, so
   * that is the most it gains (the traction limit, 0 there, leaves the
   * road's pull), or, above it, what the brakes can take off. */
  double a_hold = (hold_speed_mps(p) - c.v0) / dt_s;
  if (*max_accel_mps2 > a_hold) {
    double a_brakes = -brake_capability(p, &c, c.v0, f_res);
    *max_accel_mps2 = a_hold > a_brakes ? a_hold : a_brakes;
  }
  /* Braking is asked of a moving vehicle: from standstill (or crawling),
   * rate it at the speed it is about to move at, not at 0 where regen has
   * nothing to brake. Otherwise a stopped car would report only its
   * friction brake and SUMO would plan every start as if it could hardly
   * stop. And a car-following model plans a stop at one deceleration all
   * the way down, so the limit is the least the brakes give over that
   * stop: at the present speed or at the rating speed at its end (the
   * drag that helps falls away, and so may regen below its fade; with the
   * regen force flat up to the motor's base speed and falling as power /
   * speed beyond it, no speed in between is lower than both until drag
   * grows faster than regen falls: above 160 km/h for the paper car). */
  double v_rate = c.v0 > BRAKE_RATING_MPS ? c.v0 : BRAKE_RATING_MPS;
  double d = brake_capability(p, &c, v_rate, f_res);
  if (v_rate > BRAKE_RATING_MPS) {
    aev_road_load end = aev_body_road_load(&p->body, BRAKE_RATING_MPS, grade);
    double low = brake_capability(p, &c, BRAKE_RATING_MPS,
                                  end.rolling_n + end.aero_n + end.grade_n);
    if (low < d) d = low;
  }
  /* Moving below the fade's low end the motor does not brake (§6): a step
   * gives the friction brake and the road load, or a stop where those end
   * it at rest, which also meets any larger deceleration. Where they do
   * not, the rating's regen is not there to give (it was reported below
   * dt 0.061 s for vehicles/epa-generic.xml, 13.1 m/s^2 for 8.2). */
  if (c.v0 > 0.0 && regen_fade(&p->brakes, c.v0) <= 0.0) {
    double d_fric = brake_capability(p, &c, 0.0, f_res);
    if (c.v0 / dt_s > d_fric && d > d_fric) d = d_fric;
  }
  *max_decel_mps2 = d > 0.0 ? d : 0.0;
}

double aev_powertrain_top_speed_mps(const aev_powertrain_params *p) {
  return aev_powertrain_speed_for_accel_mps(p, 0.0);
}

double aev_powertrain_speed_for_accel_mps(const aev_powertrain_params *p,
                                          double accel_mps2) {
  double gr = p->transmission.gear_ratio / p->body.wheel_radius_m;
  double f_accel = accel_mps2 * aev_body_inertial_mass_kg(&p->body);
  double k = gr * p->transmission.efficiency;
  double v_hi = p->motor.max_speed_radps / gr, v_lo = 0.0;
  /* The surplus force falls with speed: bisect. */
  for (int it = 0; it < 100; it++) {
    double v = 0.5 * (v_lo + v_hi);
    aev_road_load r = aev_body_road_load(&p->body, v, 0.0);
    double surplus = aev_motor_max_torque_nm(&p->motor, v * gr) * k -
                     (r.rolling_n + r.aero_n) - f_accel;
    if (surplus > 0.0)
      v_lo = v;
    else
      v_hi = v;
  }
  return v_lo;
}
