/* battery.c - ampere-hour counting, eq. (2); terminal voltage
 * V = OCV(SoC) - R I, eq. (3), generalising the paper's constant V_n; power
 * V I, eq. (4). The current for a requested power solves R I^2 - OCV I + P = 0
 * on the branch that meets I = P / OCV at R = 0. */
#include <math.h>

#include "aev/model.h"

#define SECONDS_PER_HOUR 3600.0

double aev_battery_ocv_v(const aev_battery_params *p, double soc) {
  int n = p->n_ocv;
  if (n < 2) return p->nominal_voltage_v;
  if (soc <= p->ocv_soc[0]) return p->ocv_v[0];
  if (soc >= p->ocv_soc[n - 1]) return p->ocv_v[n - 1];
  int i = 0;
  while (i < n - 2 && soc > p->ocv_soc[i + 1])
    i++;
  double f = (soc - p->ocv_soc[i]) / (p->ocv_soc[i + 1] - p->ocv_soc[i]);
  return p->ocv_v[i] + f * (p->ocv_v[i + 1] - p->ocv_v[i]);
}

/* Largest discharge current (A) and the flag of the limit that sets it. */
static double max_discharge_current(const aev_battery_params *p, double soc,
                                    double ocv, double dt_s, uint32_t *flag) {
  double r = p->internal_resistance_ohm;
  double i_max = p->max_discharge_current_a;
  double i_soc = (soc - p->soc_min) * SECONDS_PER_HOUR * p->capacity_ah / dt_s;
  *flag = AEV_LIMIT_CURRENT;
  if (i_soc < i_max) {
    i_max = i_soc > 0.0 ? i_soc : 0.0;
    *flag = AEV_LIMIT_SOC;
  }
  if (r > 0.0) {
    /* Past OCV / 2R more current yields less power; also the voltage floor. */
    double i_pow = ocv / (2.0 * r);
    if (p->min_voltage_v > 0.0) {
      double i_v = (ocv - p->min_voltage_v) / r;
      if (i_v < i_pow) i_pow = i_v > 0.0 ? i_v : 0.0;
    }
    if (i_pow < i_max) {
      i_max = i_pow;
      *flag = AEV_LIMIT_BATTERY_POWER;
    }
  } else if (p->min_voltage_v > 0.0 && ocv < p->min_voltage_v) {
    i_max = 0.0;
    *flag = AEV_LIMIT_BATTERY_POWER;
  }
  return i_max;
}

/* Largest charge current magnitude (A) and its flag. */
static double max_charge_current(const aev_battery_params *p, double soc,
                                 double ocv, double dt_s, uint32_t *flag) {
  double r = p->internal_resistance_ohm;
  double i_max = p->max_charge_current_a;
  double i_soc = (p->soc_max - soc) * SECONDS_PER_HOUR * p->capacity_ah /
                 (p->coulombic_efficiency * dt_s);
  *flag = AEV_LIMIT_CURRENT;
  if (i_soc < i_max) {
    i_max = i_soc > 0.0 ? i_soc : 0.0;
    *flag = AEV_LIMIT_SOC;
  }
  if (p->max_voltage_v > 0.0) {
    double i_v = r > 0.0 ? (p->max_voltage_v - ocv) / r
                         : (ocv < p->max_voltage_v ? INFINITY : 0.0);
    if (i_v < i_max) {
      i_max = i_v > 0.0 ? i_v : 0.0;
      *flag = AEV_LIMIT_BATTERY_POWER;
    }
  }
  return i_max;
}

static double power_at_current(double ocv, double r, double current_a) {
  if (isinf(current_a)) return INFINITY;
  return current_a * (ocv - r * current_a);
}

void aev_battery_power_limits(const aev_battery_params *p,
                              const aev_battery_state *s, double dt_s,
                              double *max_discharge_w, double *max_charge_w,
                              uint32_t *discharge_flag, uint32_t *charge_flag) {
  uint32_t fd, fc;
  double ocv = aev_battery_ocv_v(p, s->soc);
  double r = p->internal_resistance_ohm;
  double id = max_discharge_current(p, s->soc, ocv, dt_s, &fd);
  double ic = max_charge_current(p, s->soc, ocv, dt_s, &fc);
  if (discharge_flag) *discharge_flag = fd;
  if (charge_flag) *charge_flag = fc;
  *max_discharge_w = power_at_current(ocv, r, id);
  *max_charge_w = -power_at_current(ocv, r, -ic);
}

void aev_battery_step(const aev_battery_params *p, aev_battery_state *s,
                      double power_w, double dt_s, aev_battery_output *out) {
  double ocv = aev_battery_ocv_v(p, s->soc);
  double r = p->internal_resistance_ohm;
  uint32_t flags = 0, flag;
  double current_a;
  /* I = 2P / (OCV + sqrt(OCV^2 - 4 R P)): the stable form of the root. */
  double disc = ocv * ocv - 4.0 * r * power_w;
  if (r == 0.0)
    current_a = power_w / ocv;
  else
    current_a = disc > 0.0 ? 2.0 * power_w / (ocv + sqrt(disc)) : ocv / (2 * r);
  if (power_w > 0.0) {
    double i_max = max_discharge_current(p, s->soc, ocv, dt_s, &flag);
    if (disc < 0.0 || current_a > i_max) {
      current_a = i_max;
      flags |= flag;
    }
  } else if (power_w < 0.0) {
    double i_max = max_charge_current(p, s->soc, ocv, dt_s, &flag);
    if (-current_a > i_max) {
      current_a = -i_max;
      flags |= flag;
    }
  }
  double eta = current_a < 0.0 ? p->coulombic_efficiency : 1.0;
  double soc =
      s->soc - eta * current_a * dt_s / (SECONDS_PER_HOUR * p->capacity_ah);
  /* The limits above keep SoC in its window; clamp only rounding. */
  if (current_a > 0.0 && soc < p->soc_min) soc = p->soc_min;
  if (current_a < 0.0 && soc > p->soc_max) soc = p->soc_max;
  s->soc = soc;
  out->current_a = current_a;
  out->ocv_v = ocv;
  out->voltage_v = ocv - r * current_a;
  out->power_w = out->voltage_v * current_a;
  out->chemical_power_w = ocv * eta * current_a;
  /* R I^2, plus the coulombic loss when charging. */
  out->loss_w = out->chemical_power_w - out->power_w;
  out->flags = flags;
}
