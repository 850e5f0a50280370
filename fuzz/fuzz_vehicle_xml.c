/* fuzz/fuzz_vehicle_xml.c - libFuzzer target: vehicle definition files.
 *
 * The input is loaded twice, from memory (aev_vehicle_load_string) and from
 * a file (aev_vehicle_load), which must agree. A loaded vehicle must pass
 * aev_vehicle_validate and hold no NaN or infinity where a number is
 * required (only the battery current limits may be +inf: "unlimited"); a
 * rejected one must come with a message naming the input. */
#include "fuzz_util.h"

#include <math.h>

#include "aev/vehicle.h"

#define NAME "fuzz.xml"

#define FINITE(x) FUZZ_CHECK(isfinite(x), "%s = %g", #x, (double)(x))
#define LIMIT(x) FUZZ_CHECK(isfinite(x) || (x) == INFINITY, "%s = %g", #x, (x))

static void check_list(const double *x, int n, int max, const char *what) {
  FUZZ_CHECK(n >= 0 && n <= max, "%s: %d entries", what, n);
  for (int i = 0; i < n; i++)
    FUZZ_CHECK(isfinite(x[i]), "%s entry %d = %g", what, i, x[i]);
}

static void check_table(const double (*t)[AEV_MAP_MAX], int n_torque,
                        int n_speed, const char *what) {
  for (int i = 0; i < n_torque; i++)
    for (int j = 0; j < n_speed; j++)
      FUZZ_CHECK(isfinite(t[i][j]), "%s[%d][%d] = %g", what, i, j, t[i][j]);
}

static void check_vehicle(const aev_vehicle *v) {
  const aev_body_params *b = &v->pt.body;
  const aev_transmission_params *tr = &v->pt.transmission;
  const aev_motor_params *m = &v->pt.motor;
  const aev_battery_params *ba = &v->pt.battery;
  const aev_brake_params *br = &v->pt.brakes;
  size_t id_len = strnlen(v->id, sizeof v->id);
  FUZZ_CHECK(id_len > 0 && id_len < sizeof v->id, "id of %zu bytes", id_len);

  FINITE(b->mass_kg);
  FINITE(b->wheel_radius_m);
  FUZZ_CHECK(b->coastdown == 0 || b->coastdown == 1, "coastdown %d",
             b->coastdown);
  FINITE(b->coast_a_n);
  FINITE(b->coast_b_n_per_mps);
  FINITE(b->coast_c_n_per_mps2);
  FINITE(b->frontal_area_m2);
  FINITE(b->drag_coefficient);
  FINITE(b->rolling_f0);
  FINITE(b->rolling_f1);
  FINITE(b->rolling_f4);
  FINITE(b->air_density_kg_m3);
  FINITE(b->rotating_mass_factor);
  FINITE(b->gravity_mps2);

  FINITE(tr->gear_ratio);
  FINITE(tr->efficiency);

  FINITE(m->max_torque_nm);
  FINITE(m->max_power_w);
  FINITE(m->rated_torque_nm);
  FINITE(m->rated_power_w);
  FINITE(m->rated_speed_radps);
  FINITE(m->max_speed_radps);
  FINITE(m->efficiency);
  FINITE(m->regen_max_torque_nm);
  FINITE(m->regen_max_power_w);
  check_list(m->map.speed_radps, m->map.n_speed, AEV_MAP_MAX, "map speeds");
  check_list(m->map.torque_nm, m->map.n_torque, AEV_MAP_MAX, "map torques");
  FUZZ_CHECK((m->map.n_speed == 0) == (m->map.n_torque == 0),
             "map of %d speeds and %d torques", m->map.n_speed,
             m->map.n_torque);
  check_table(m->map.eff, m->map.n_torque, m->map.n_speed, "map eff");
  if (m->losses.enabled) {
    FINITE(m->losses.fixed_w);
    FINITE(m->losses.copper_w_per_nm2);
    FINITE(m->losses.iron_w_per_radps_k);
    FINITE(m->losses.iron_exponent);
    FUZZ_CHECK(m->losses.units >= 0 && m->losses.units <= 2, "units %d",
               m->losses.units);
  }
  check_list(m->loss_map.speed_radps, m->loss_map.n_speed, AEV_MAP_MAX,
             "loss map speeds");
  check_list(m->loss_map.torque_nm, m->loss_map.n_torque, AEV_MAP_MAX,
             "loss map torques");
  check_table(m->loss_map.loss_w, m->loss_map.n_torque, m->loss_map.n_speed,
              "loss map");
  FUZZ_CHECK(!(m->losses.enabled && m->loss_map.n_torque > 0),
             "a loss model and a loss map");

  FINITE(ba->capacity_ah);
  FINITE(ba->nominal_voltage_v);
  check_list(ba->ocv_soc, ba->n_ocv, AEV_OCV_MAX, "ocv soc");
  check_list(ba->ocv_v, ba->n_ocv, AEV_OCV_MAX, "ocv voltage");
  FINITE(ba->internal_resistance_ohm);
  FINITE(ba->coulombic_efficiency);
  LIMIT(ba->max_discharge_current_a);
  LIMIT(ba->max_charge_current_a);
  FINITE(ba->min_voltage_v);
  FINITE(ba->max_voltage_v);
  FINITE(ba->soc_initial);
  FINITE(ba->soc_min);
  FINITE(ba->soc_max);

  FINITE(br->max_friction_force_n);
  FINITE(br->regen_efficiency);
  FINITE(br->regen_share);
  FUZZ_CHECK(br->regen_enabled == 0 || br->regen_enabled == 1, "regen %d",
             br->regen_enabled);
  FINITE(br->regen_fade_low_mps);
  FINITE(br->regen_fade_high_mps);
  FINITE(br->full_pedal_decel_mps2);

  FINITE(v->pt.auxiliary_power_w);
  FINITE(v->driver.kp_per_mps);
  FINITE(v->driver.ki_per_m);
  FINITE(v->driver.ff_pedal_per_mps2);
  FINITE(v->charger_efficiency);
}

/* The message after its "NAME" prefix, or NULL when it may have been cut. */
static const char *message_rest(const aev_error *err, const char *name) {
  size_t len = strlen(err->message);
  if (len + 1 >= sizeof err->message) return NULL;
  return err->message + strlen(name);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char *xml = malloc(size + 1);
  if (xml == NULL) return 0;
  memcpy(xml, data, size);
  xml[size] = '\0';

  aev_vehicle v;
  aev_error err;
  fuzz_error_init(&err);
  aev_status st = aev_vehicle_load_string(xml, NAME, &v, &err);
  fuzz_note(st, &err);
  if (st == AEV_OK) {
    check_vehicle(&v);
    aev_error verr;
    fuzz_error_init(&verr);
    aev_status vst = aev_vehicle_validate(&v, NAME, &verr);
    FUZZ_CHECK(vst == AEV_OK, "loaded, but aev_vehicle_validate says: %s",
               verr.message);
  } else {
    fuzz_check_error(st, &err, NAME);
  }

  /* From a file: the same bytes, so the same outcome (the string loader
   * stops at a NUL, the file loader does not). */
  if (memchr(data, '\0', size) == NULL) {
    const char *path = fuzz_input_path(data, size);
    aev_vehicle fv;
    aev_error ferr;
    fuzz_error_init(&ferr);
    aev_status fst = aev_vehicle_load(path, &fv, &ferr);
    FUZZ_CHECK(fst == st, "from a file %s, from memory %s: %s",
               aev_status_name(fst), aev_status_name(st),
               fst != AEV_OK ? ferr.message : err.message);
    if (fst == AEV_OK) {
      FUZZ_CHECK(memcmp(&fv, &v, sizeof v) == 0,
                 "the file and the string give different vehicles");
    } else {
      fuzz_check_error(fst, &ferr, path);
      const char *a = message_rest(&err, NAME), *b = message_rest(&ferr, path);
      FUZZ_CHECK(a == NULL || b == NULL || strcmp(a, b) == 0,
                 "different messages: '%s' and '%s'", err.message,
                 ferr.message);
    }
  }
  free(xml);
  return 0;
}
