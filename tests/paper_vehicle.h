/* paper_vehicle.h - the paper's AEV built in code (the same values as
 * vehicles/paper-aev.xml), so that physics tests do not depend on the
 * XML loader. */
#ifndef AEV_TEST_PAPER_VEHICLE_H
#define AEV_TEST_PAPER_VEHICLE_H

#include <math.h>
#include <string.h>

#include "aev/vehicle.h"

#define RPM_RADPS (3.14159265358979323846 / 30.0)

static inline void paper_vehicle(aev_vehicle *v) {
  memset(v, 0, sizeof *v);
  strcpy(v->id, "paper-aev");
  aev_body_params *b = &v->pt.body;
  b->mass_kg = 1549.0;
  b->wheel_radius_m = 0.284;
  b->frontal_area_m2 = 1.87;
  b->drag_coefficient = 0.42;
  b->rolling_f0 = 0.021;
  b->air_density_kg_m3 = 1.2255;
  b->rotating_mass_factor = 1.0;
  b->gravity_mps2 = AEV_GRAVITY_MPS2;
  v->pt.transmission.gear_ratio = 4.5;
  v->pt.transmission.efficiency = 0.9;
  aev_motor_params *m = &v->pt.motor;
  m->max_torque_nm = 230.0;
  m->rated_torque_nm = 95.5;
  m->max_power_w = 75000.0;
  m->rated_power_w = 30000.0;
  m->rated_speed_radps = 3000.0 * RPM_RADPS;
  m->max_speed_radps = 8000.0 * RPM_RADPS;
  m->efficiency = 0.9;
  m->regen_max_torque_nm = 230.0;
  m->regen_max_power_w = 75000.0;
  aev_battery_params *bt = &v->pt.battery;
  bt->capacity_ah = 216.0;
  bt->nominal_voltage_v = 360.0;
  bt->internal_resistance_ohm = 0.0;
  bt->coulombic_efficiency = 1.0;
  bt->max_discharge_current_a = INFINITY;
  bt->max_charge_current_a = INFINITY;
  bt->soc_initial = 0.9;
  bt->soc_min = 0.1;
  bt->soc_max = 1.0;
  v->pt.brakes.max_friction_force_n = 800.0;
  v->pt.brakes.regen_efficiency = 0.5;
  v->pt.brakes.regen_enabled = 1;
  v->pt.brakes.full_pedal_decel_mps2 = 3.0;
  v->driver.kp_per_mps = 3.0;
  v->driver.ki_per_m = 0.3;
  v->charger_efficiency = 1.0; /* the paper has no charger */
}

#endif
