/* sumo/sumo_shim.h - the C face of the SUMO shim, the only C++ in the tree.
 *
 * The shim is built as a shared library (libaev_sumo.so) from one C++ source
 * compiled twice, once against libsumo (SUMO in this process) and once
 * against libtraci (a TCP client of a separate sumo or sumo-gui). The C side
 * loads it with dlopen, so aevsim runs without SUMO installed and says so
 * clearly when a SUMO run is asked for.
 *
 * Every entry point catches every exception (libsumo::TraCIException,
 * libsumo::FatalTraCIError, tcpip::SocketException, std::exception, ...)
 * and returns 0 on success or -1 with a message; nothing C++ crosses here.
 * Per-step data come from subscriptions in both backends (from getters in
 * a step whose subscription results libtraci could not read whole: see
 * vanished). Strings returned by the shim belong to the session and stay
 * valid until the next step. */
#ifndef AEV_SUMO_SHIM_H
#define AEV_SUMO_SHIM_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define AEV_SUMO_SHIM_ABI 14

/* subscribe() flags */
#define AEV_SUMO_SUB_POSITION 1
#define AEV_SUMO_SUB_NO_SLOPE 2
#define AEV_SUMO_SUB_WAITING 4 /* SUMO's waiting time too (waiting_s) */
/* A message of the shim: SUMO's own may name a file of PATH_MAX (4096)
 * bytes (ABI 14: was 512). A longer one is cut in its middle. */
#define AEV_SUMO_MSG_SIZE 8192

typedef struct aev_sumo aev_sumo;

typedef enum { AEV_SUMO_LIBSUMO = 0, AEV_SUMO_TRACI = 1 } aev_sumo_backend;

/* What a vehicle is, read once when it departs. */
typedef struct {
  const char *type_id;
  const char *vclass;      /* "passenger", "delivery", ... */
  const char *aev_vehicle; /* vType parameter "aev.vehicle", "" if none */
  int has_battery;         /* carries SUMO's battery device */
  double battery_max_wh;   /* its maximumBatteryCapacity, 0 if none */
  /* its actualBatteryCapacity at departure (the vType's or the vehicle's
   * parameter actualBatteryCapacity, as SUMO's device took it); NAN if none */
  double battery_actual_wh;
  double accel_mps2; /* the vType's accel, decel and maxSpeed */
  double decel_mps2;
  double max_speed_mps;
  double speed_mps;  /* at departure */
  double slope_deg;  /* at departure */
  int probe_battery; /* in: ask for the battery device even when no
                        has.battery.device parameter says so */
} aev_sumo_vehicle_info;

/* A subscribed vehicle after a step. */
typedef struct {
  const char *id;
  double speed_mps;
  double slope_deg;
  double x_m, y_m;
  double lane_pos_m;
  const char *lane_id;
  const char *road_id; /* the lane's edge */
  double waiting_s; /* SUMO's waiting time; NAN unless AEV_SUMO_SUB_WAITING */
} aev_sumo_vehicle_state;

typedef struct aev_sumo_api {
  int abi;          /* AEV_SUMO_SHIM_ABI */
  const char *name; /* "libsumo" or "traci" */

  /* Starts SUMO with argv (argv[0] = "sumo" or "sumo-gui"). libsumo runs it
   * in this process (one per process); traci starts the binary and
   * connects. On failure *out is NULL and msg holds SUMO's message; a
   * signal that cuts short the wait for SUMO's first answer fails it at
   * once, and the SUMO started is killed. */
  int (*start)(const char *const *argv, int argc, aev_sumo **out, char *msg,
               size_t msg_size);
  /* traci only: connects to a running SUMO, then sets the client order
   * (0 = do not set). */
  int (*connect)(const char *host, int port, int client_order, aev_sumo **out,
                 char *msg, size_t msg_size);
  /* Closes the simulation (if still open) and frees s. traci: the SUMO the
   * shim started is waited for (10 s, then killed), or killed at once if it
   * did not answer the close (a signal cut that wait short after 1 s or
   * more). */
  void (*close)(aev_sumo *s);
  const char *(*last_error)(const aev_sumo *s);

  double (*delta_t_s)(aev_sumo *s);
  /* SUMO's end time (Simulation::getEndTime: its --end or the sumocfg's),
   * negative when it has none. SUMO 1.15 run through TraCI or libsumo does
   * not stop there by itself. */
  int (*end_time_s)(aev_sumo *s, double *end_s);
  /* SUMO's current time (Simulation::getTime): before the first step of a
   * run that aevsim started, its begin; with --connect, where the other
   * clients have brought it. */
  int (*time_s)(aev_sumo *s, double *time_s);
  /* Advances one step; then the lists below describe that step. */
  int (*step)(aev_sumo *s, double *time_s);
  int (*min_expected)(const aev_sumo *s);
  size_t (*departed_count)(const aev_sumo *s);
  const char *(*departed)(const aev_sumo *s, size_t i);
  size_t (*arrived_count)(const aev_sumo *s);
  const char *(*arrived)(const aev_sumo *s, size_t i);
  /* Vehicles that SUMO teleported (jam, waited too long) in the step: those
   * whose teleport ended, and those whose teleport ended their trip (they
   * are in the arrived list of the same step too). */
  size_t (*teleported_count)(const aev_sumo *s);
  const char *(*teleported)(const aev_sumo *s, size_t i);
  /* Vehicles in a collision in the step (whatever --collision.action does
   * with them: with "remove" they are in the arrived list too). */
  size_t (*collided_count)(const aev_sumo *s);
  const char *(*collided)(const aev_sumo *s, size_t i);
  /* Subscribed vehicles present after the step. */
  size_t (*state_count)(const aev_sumo *s);
  const aev_sumo_vehicle_state *(*state)(const aev_sumo *s, size_t i);
  /* Vehicles that left the simulation in the step without arriving
   * (removed by another TraCI client): they have no state and are in no
   * arrived list. Subscribed ones always; with connect, any vehicle. */
  size_t (*vanished_count)(const aev_sumo *s);
  const char *(*vanished)(const aev_sumo *s, size_t i);

  /* Known vType ids (after start). */
  int (*vtype_exists)(aev_sumo *s, const char *type_id, int *exists);
  int (*vehicle_info)(aev_sumo *s, const char *id, aev_sumo_vehicle_info *out);
  /* Subscribes to the vehicle's speed and, unless AEV_SUMO_SUB_NO_SLOPE,
   * its slope, and with AEV_SUMO_SUB_POSITION also to its position, lane
   * position and lane, every step. An unsubscribed slope reads 0. */
  int (*subscribe)(aev_sumo *s, const char *id, int flags);
  /* SUMO's value of one of its options (Simulation::getOption), as text;
   * *value stays valid until the next call. */
  int (*option)(aev_sumo *s, const char *name, const char **value);
  /* Fills st's position, lane position, lane and road for one vehicle
   * (getters: for the occasional sample of a vehicle subscribed without
   * positions). The strings stay valid until the next call or step. */
  int (*position)(aev_sumo *s, const char *id, aev_sumo_vehicle_state *st);
  int (*set_accel)(aev_sumo *s, const char *id, double accel_mps2);
  int (*set_decel)(aev_sumo *s, const char *id, double decel_mps2);
  int (*set_max_speed)(aev_sumo *s, const char *id, double speed_mps);
  /* speed_mps < 0 hands the speed back to the car-following model. */
  int (*set_speed)(aev_sumo *s, const char *id, double speed_mps);
  /* A stop at pos_m on lane lane_index of edge, lasting duration_s. */
  int (*set_stop)(aev_sumo *s, const char *id, const char *edge, double pos_m,
                  int lane_index, double duration_s);
  int (*set_param)(aev_sumo *s, const char *id, const char *key,
                   const char *value);
  int (*set_color)(aev_sumo *s, const char *id, int r, int g, int b, int a);
} aev_sumo_api;

/* The one symbol the shim library exports. */
const aev_sumo_api *aev_sumo_shim_api(aev_sumo_backend backend);
typedef const aev_sumo_api *(*aev_sumo_shim_api_fn)(aev_sumo_backend);

#ifdef __cplusplus
}
#endif
#endif
