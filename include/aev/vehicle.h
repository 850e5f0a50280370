/* aev/vehicle.h - vehicle definition files (XML, read with libxml2).
 *
 * A vehicle file holds the powertrain parameters and the driver gains. Every
 * parameter is validated once, here: a missing, non-numeric, negative or
 * out-of-range value fails the load with a message naming the file, line,
 * element and attribute. The file format is described in
 * docs/vehicle-format.md. */
#ifndef AEV_VEHICLE_H
#define AEV_VEHICLE_H

#include "aev/model.h"
#include "aev/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define AEV_ID_SIZE 64

typedef struct {
  char id[AEV_ID_SIZE];
  aev_powertrain_params pt;
  aev_driver_params driver;
  /* AC wall to battery when charging (<charger efficiency>), for the
   * wall-energy figures of `aevsim validate`; 1 when not given. */
  double charger_efficiency;
} aev_vehicle;

/* Loads and validates path into *out. On failure *out is unspecified and
 * err says what and where ("FILE:LINE: <element> attribute 'x': ..."). */
aev_status aev_vehicle_load(const char *path, aev_vehicle *out, aev_error *err);

/* The same from a string in memory; name is used in messages. */
aev_status aev_vehicle_load_string(const char *xml, const char *name,
                                   aev_vehicle *out, aev_error *err);

/* Cross-field checks (also run by the loaders): e.g. soc_min < soc_max,
 * fade_low <= fade_high, map axes increasing. name is used in messages. */
aev_status aev_vehicle_validate(const aev_vehicle *v, const char *name,
                                aev_error *err);

/* Sets one parameter by its file name, "element.attribute" (e.g.
 * "transmission.gear_ratio", "brakes.regen", "battery.capacity_ah"), with
 * the value as text, applying the same unit conversion and range rules as
 * the loader, then re-running the cross-field checks. On failure *v is left
 * unchanged and err names the key. Lists (efficiency_map, ocv) cannot be
 * set: an unknown or unsupported key is AEV_ERR_ARGUMENT. A default that
 * the loader took from another parameter (regen_max_torque_nm from
 * max_torque_nm) is not recomputed when that one is set. */
aev_status aev_vehicle_set(aev_vehicle *v, const char *key, const char *value,
                           aev_error *err);

/* Applies n overrides "key=value" in order with aev_vehicle_set. On failure
 * *v holds the ones before the failed one and err's message starts with the
 * override ("battery.capacity_ah=-1: ..."); an override without '=' or with
 * a key longer than 127 characters is AEV_ERR_ARGUMENT. */
aev_status aev_vehicle_set_list(aev_vehicle *v, const char *const *sets, int n,
                                aev_error *err);

/* aev_vehicle_load, then aev_vehicle_set_list: the file as the run uses it.
 * An override the file does not accept is AEV_ERR_ARGUMENT, its message
 * "PATH: override KEY=VALUE: ...". */
aev_status aev_vehicle_load_overridden(const char *path,
                                       const char *const *sets, int n,
                                       aev_vehicle *v, aev_error *err);

#ifdef __cplusplus
}
#endif
#endif
