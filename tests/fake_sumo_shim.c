/* fake_sumo_shim.c - a SUMO shim (src/sumo/sumo_shim.h) without SUMO, for
 * the fault tests (tests/test_faults.sh): it plays a scripted scenario and
 * hands aevsim the values and failures a real SUMO can produce but does not
 * produce on demand. Loaded with AEVSIM_SUMO_SHIM=path/libfake_sumo_shim.so;
 * the script is the environment variable AEV_FAKE_SUMO, a comma-separated
 * list of KEY=VALUE:
 *   vehicles=N        N cars (default 3); car i departs at step i + 1 and
 *                     speeds up at 1 m/s^2 to 10 m/s on a flat road
 *   steps=S           every car arrives at step S (default 60)
 *   speed=I@T:V       car I's speed at step T is V ("nan", "inf", -3, 900)
 *   slope=I@T:D       car I's slope at step T is D degrees ("nan", -80)
 *   teleport=I@T      SUMO teleports car I in step T
 *   vanish=I@T        car I (departed before T) leaves in step T without
 *                     arriving, as when another TraCI client removes it:
 *                     from then on no state and in no arrived list; listed
 *                     by vanished() in step T, equipped or not (as the
 *                     TraCI shim lists it with --connect)
 *   fail=T            the step to time T fails as libsumo's throw does
 *   fail_call=T       at time T, the first command (setAccel...) fails
 *   refuse_stop=1     every setStop fails, as SUMO's does for a stop it
 *                     cannot make
 *   term_on_close=1   closing the simulation sends this process SIGTERM: a
 *                     signal that comes just after the SUMO run has ended
 *   start_fail=1      starting or connecting fails, as the TraCI shim's
 *                     does when a stop signal cut its wait for SUMO's
 *                     first answer short
 *   end=T             SUMO's end time (getEndTime) is T s (default: none)
 *   at=T              SUMO is at T s when aevsim connects (other clients ran
 *                     it there; the cars departing before T never appear)
 *   stopped=T         SUMO stops answering in the step to T s (as a TraCI
 *                     SUMO stopped with SIGSTOP): that step says so on
 *                     stderr ("fake: the step to T s waits for SUMO"),
 *                     waits until a signal interrupts it and fails as
 *                     libtraci's interrupted read does; closing the
 *                     simulation then says "fake: the close waits for SUMO"
 *                     and waits, as libtraci's close waits for SUMO's
 *                     answer, until a signal cuts it short ("fake: the
 *                     close was cut short")
 *   between=T         the same, but the step to T waits on through the
 *                     first signal, as a read that a signal did not reach
 *                     (it came between two reads), and fails at the next
 *   hang=T            the step to T waits for ever, whatever signal comes
 *                     (as a libsumo step that does not end)
 *   battery=W         every car has SUMO's battery device, its
 *                     maximumBatteryCapacity W Wh, full unless charges
 *                     says otherwise
 *   charges=A/B/...   car 0's actualBatteryCapacity is A Wh, car 1's B, ...
 *                     ("x": car i has no battery device)
 * A car told setSpeed(0) brakes at 2 m/s^2 to a halt and stays there.
 * One of each key, and one of stopped, between and hang. Time is the step
 * number (dt = 1 s). */
#define _POSIX_C_SOURCE 200809L /* pause */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sumo/sumo_shim.h"

#define MAX_CARS 64

/* How the step to stopped_step waits: the signals it takes to fail. */
enum { STOPPED = 1, BETWEEN = 2, HANG = -1 };

typedef struct {
  int car, step;
  double value;
  int set;
} fake_event;

struct aev_sumo {
  int cars, steps, step, fail_step, fail_call, calls_failed, refuse_stop;
  int term_on_close;
  double end_s;     /* getEndTime; < 0: none */
  int stopped_step; /* SUMO answers nothing from this step on; 0: never */
  int stop_mode;    /* how: STOPPED, BETWEEN or HANG */
  int halted[MAX_CARS];
  double battery_wh;          /* maximumBatteryCapacity; 0: no device */
  double charge_wh[MAX_CARS]; /* actualBatteryCapacity; NAN: no device */
  fake_event speed, slope, teleport, vanish;
  double v[MAX_CARS];
  char ids[MAX_CARS][16];
  const char *departed[MAX_CARS], *arrived[MAX_CARS], *teleported[1];
  const char *vanished[1];
  size_t n_departed, n_arrived, n_teleported, n_vanished, n_state;
  aev_sumo_vehicle_state state[MAX_CARS];
  char error[128];
};

static double number(const char *s) {
  if (strcmp(s, "nan") == 0) return NAN;
  if (strcmp(s, "inf") == 0) return INFINITY;
  return strtod(s, NULL);
}

/* "I@T:V" or "I@T" */
static void event(const char *s, fake_event *e) {
  e->car = atoi(s);
  const char *at = strchr(s, '@');
  e->step = at ? atoi(at + 1) : 0;
  const char *colon = strchr(s, ':');
  e->value = colon ? number(colon + 1) : 0.0;
  e->set = 1;
}

static aev_sumo *fake_new(void) {
  aev_sumo *s = calloc(1, sizeof *s);
  if (!s) return NULL;
  s->cars = 3;
  s->steps = 60;
  s->fail_step = s->fail_call = -1;
  s->end_s = -1.0;
  for (int i = 0; i < MAX_CARS; i++)
    s->charge_wh[i] = INFINITY; /* full */
  const char *env = getenv("AEV_FAKE_SUMO");
  char script[512];
  snprintf(script, sizeof script, "%s", env ? env : "");
  for (char *tok = strtok(script, ","); tok; tok = strtok(NULL, ",")) {
    char *eq = strchr(tok, '=');
    if (!eq) continue;
    *eq = '\0';
    const char *val = eq + 1;
    if (strcmp(tok, "vehicles") == 0) s->cars = atoi(val);
    if (strcmp(tok, "steps") == 0) s->steps = atoi(val);
    if (strcmp(tok, "fail") == 0) s->fail_step = atoi(val);
    if (strcmp(tok, "fail_call") == 0) s->fail_call = atoi(val);
    if (strcmp(tok, "refuse_stop") == 0) s->refuse_stop = atoi(val);
    if (strcmp(tok, "term_on_close") == 0) s->term_on_close = atoi(val);
    if (strcmp(tok, "end") == 0) s->end_s = number(val);
    if (strcmp(tok, "at") == 0) s->step = atoi(val);
    if (strcmp(tok, "stopped") == 0)
      s->stopped_step = atoi(val), s->stop_mode = STOPPED;
    if (strcmp(tok, "between") == 0)
      s->stopped_step = atoi(val), s->stop_mode = BETWEEN;
    if (strcmp(tok, "hang") == 0)
      s->stopped_step = atoi(val), s->stop_mode = HANG;
    if (strcmp(tok, "speed") == 0) event(val, &s->speed);
    if (strcmp(tok, "slope") == 0) event(val, &s->slope);
    if (strcmp(tok, "teleport") == 0) event(val, &s->teleport);
    if (strcmp(tok, "vanish") == 0) event(val, &s->vanish);
    if (strcmp(tok, "battery") == 0) s->battery_wh = number(val);
    if (strcmp(tok, "charges") == 0)
      for (int i = 0; i < MAX_CARS && *val; i++) {
        s->charge_wh[i] = *val == 'x' ? NAN : number(val);
        const char *slash = strchr(val, '/');
        val = slash ? slash + 1 : "";
      }
  }
  if (s->cars > MAX_CARS) s->cars = MAX_CARS;
  for (int i = 0; i < s->cars; i++)
    snprintf(s->ids[i], sizeof s->ids[i], "car%d", i);
  return s;
}

static int fake_start(const char *const *argv, int argc, aev_sumo **out,
                      char *msg, size_t msg_size) {
  (void)argv;
  (void)argc;
  const char *env = getenv("AEV_FAKE_SUMO");
  *out = NULL;
  if (env && strstr(env, "start_fail=1")) {
    snprintf(msg, msg_size, "fake: a signal came before SUMO had answered");
    return -1;
  }
  *out = fake_new();
  if (!*out) snprintf(msg, msg_size, "out of memory");
  return *out ? 0 : -1;
}

static int fake_connect(const char *host, int port, int order, aev_sumo **out,
                        char *msg, size_t msg_size) {
  (void)host;
  (void)port;
  (void)order;
  return fake_start(NULL, 0, out, msg, msg_size);
}

static void fake_close(aev_sumo *s) {
  int term = s->term_on_close;
  int stopped = s->stopped_step > 0 && s->step + 1 >= s->stopped_step;
  free(s);
  if (stopped) {
    fprintf(stderr, "fake: the close waits for SUMO\n");
    pause();
    fprintf(stderr, "fake: the close was cut short\n");
  }
  if (term) raise(SIGTERM);
}
static const char *fake_last_error(const aev_sumo *s) {
  return s->error;
}
static double fake_delta_t(aev_sumo *s) {
  (void)s;
  return 1.0;
}
static int fake_end_time(aev_sumo *s, double *end_s) {
  *end_s = s->end_s;
  return 0;
}
static int fake_time(aev_sumo *s, double *time_s) {
  *time_s = s->step; /* dt = 1 s */
  return 0;
}

static int gone(const aev_sumo *s, int i) {
  return s->vanish.set && s->vanish.car == i && s->step >= s->vanish.step;
}

static int present(const aev_sumo *s, int i) {
  return s->step >= i + 1 && s->step < s->steps && !gone(s, i);
}

static int fake_step(aev_sumo *s, double *time_s) {
  if (s->stopped_step > 0 && s->step + 1 >= s->stopped_step) {
    fprintf(stderr, "fake: the step to %d s waits for SUMO\n", s->step + 1);
    for (int n = 0; n != s->stop_mode; n++)
      pause();
    snprintf(s->error, sizeof s->error,
             "fake traci: the connection to the SUMO process broke: "
             "recv: Interrupted system call");
    return -1;
  }
  if (s->step + 1 == s->fail_step) {
    snprintf(s->error, sizeof s->error,
             "fake libsumo: ProcessError thrown in simulationStep at %d s",
             s->fail_step);
    return -1;
  }
  s->step++;
  *time_s = s->step;
  s->n_departed = s->n_arrived = s->n_teleported = s->n_vanished = 0;
  s->n_state = 0;
  for (int i = 0; i < s->cars; i++) {
    if (s->step == i + 1) s->departed[s->n_departed++] = s->ids[i];
    if (s->step == s->steps && s->step > i + 1 && !gone(s, i))
      s->arrived[s->n_arrived++] = s->ids[i];
    if (s->vanish.set && s->vanish.car == i && s->vanish.step == s->step &&
        s->step > i + 1 && s->step < s->steps)
      s->vanished[s->n_vanished++] = s->ids[i];
    if (!present(s, i)) continue;
    int old = s->step > i + 1;
    if (old && s->halted[i])
      s->v[i] = s->v[i] - 2.0 > 0.0 ? s->v[i] - 2.0 : 0.0;
    else if (old)
      s->v[i] = s->v[i] + 1.0 < 10.0 ? s->v[i] + 1.0 : 10.0;
    aev_sumo_vehicle_state *st = &s->state[s->n_state++];
    memset(st, 0, sizeof *st);
    st->id = s->ids[i];
    st->waiting_s = NAN;
    st->speed_mps = s->v[i];
    if (s->speed.set && s->speed.car == i && s->speed.step == s->step)
      st->speed_mps = s->speed.value;
    if (s->slope.set && s->slope.car == i && s->slope.step == s->step)
      st->slope_deg = s->slope.value;
    st->lane_id = "e0_0";
    st->road_id = "e0";
    if (s->teleport.set && s->teleport.car == i && s->teleport.step == s->step)
      s->teleported[s->n_teleported++] = s->ids[i];
  }
  return 0;
}

static int fake_min_expected(const aev_sumo *s) {
  return s->step < s->steps ? s->cars : 0;
}
static size_t fake_departed_count(const aev_sumo *s) {
  return s->n_departed;
}
static const char *fake_departed(const aev_sumo *s, size_t i) {
  return s->departed[i];
}
static size_t fake_arrived_count(const aev_sumo *s) {
  return s->n_arrived;
}
static const char *fake_arrived(const aev_sumo *s, size_t i) {
  return s->arrived[i];
}
static size_t fake_teleported_count(const aev_sumo *s) {
  return s->n_teleported;
}
static const char *fake_teleported(const aev_sumo *s, size_t i) {
  return s->teleported[i];
}
static size_t fake_state_count(const aev_sumo *s) {
  return s->n_state;
}
static const aev_sumo_vehicle_state *fake_state(const aev_sumo *s, size_t i) {
  return &s->state[i];
}
static size_t fake_vanished_count(const aev_sumo *s) {
  return s->n_vanished;
}
static const char *fake_vanished(const aev_sumo *s, size_t i) {
  return s->vanished[i];
}

static int fake_vtype_exists(aev_sumo *s, const char *type_id, int *exists) {
  (void)s;
  *exists = strcmp(type_id, "car") == 0;
  return 0;
}

static int fake_vehicle_info(aev_sumo *s, const char *id,
                             aev_sumo_vehicle_info *out) {
  int car = atoi(id + 3); /* "carI" */
  int probe = out->probe_battery;
  memset(out, 0, sizeof *out);
  out->probe_battery = probe;
  out->type_id = "car";
  out->vclass = "passenger";
  out->aev_vehicle = "";
  out->accel_mps2 = 2.6;
  out->decel_mps2 = 4.5;
  out->max_speed_mps = 50.0;
  out->battery_actual_wh = NAN;
  if (s->battery_wh > 0.0 && car >= 0 && car < MAX_CARS &&
      !isnan(s->charge_wh[car])) {
    out->has_battery = 1;
    out->battery_max_wh = s->battery_wh;
    out->battery_actual_wh =
        isinf(s->charge_wh[car]) ? s->battery_wh : s->charge_wh[car];
  }
  return 0;
}

static int fake_subscribe(aev_sumo *s, const char *id, int flags) {
  (void)s;
  (void)id;
  (void)flags;
  return 0;
}

/* No collisions, and every option at SUMO's default for the coupling: not
 * mesoscopic, teleported vehicles are not removed. */
static size_t fake_collided_count(const aev_sumo *s) {
  (void)s;
  return 0;
}
static const char *fake_collided(const aev_sumo *s, size_t i) {
  (void)s;
  (void)i;
  return "";
}
static int fake_option(aev_sumo *s, const char *name, const char **value) {
  (void)s;
  (void)name;
  *value = "false";
  return 0;
}

static int fake_position(aev_sumo *s, const char *id,
                         aev_sumo_vehicle_state *st) {
  (void)s;
  (void)id;
  st->x_m = st->y_m = st->lane_pos_m = 0.0;
  st->lane_id = "e0_0";
  st->road_id = "e0";
  return 0;
}

/* Every command: fails once at fail_call. */
static int command(aev_sumo *s) {
  if (s->step == s->fail_call && !s->calls_failed) {
    s->calls_failed = 1;
    snprintf(s->error, sizeof s->error,
             "fake libsumo: TraCIException in a command at %d s", s->step);
    return -1;
  }
  return 0;
}

static int fake_set_accel(aev_sumo *s, const char *id, double a) {
  (void)id;
  (void)a;
  return command(s);
}
static int car_index(const aev_sumo *s, const char *id) {
  for (int i = 0; i < s->cars; i++)
    if (strcmp(s->ids[i], id) == 0) return i;
  return -1;
}

static int fake_set_speed(aev_sumo *s, const char *id, double v) {
  int i = car_index(s, id);
  if (i >= 0 && v == 0.0) s->halted[i] = 1;
  return command(s);
}
static int fake_set_stop(aev_sumo *s, const char *id, const char *edge,
                         double pos, int lane, double d) {
  (void)d;
  if (s->refuse_stop) {
    snprintf(s->error, sizeof s->error,
             "fake libsumo: stop for vehicle '%s' on lane '%s_%d' at %.2f "
             "refused",
             id, edge, lane, pos);
    return -1;
  }
  return command(s);
}
static int fake_set_param(aev_sumo *s, const char *id, const char *k,
                          const char *v) {
  (void)id;
  (void)k;
  (void)v;
  return command(s);
}
static int fake_set_color(aev_sumo *s, const char *id, int r, int g, int b,
                          int a) {
  (void)id;
  (void)r;
  (void)g;
  (void)b;
  (void)a;
  return command(s);
}

static const aev_sumo_api fake_api = {
    .abi = AEV_SUMO_SHIM_ABI,
    .name = "fake",
    .start = fake_start,
    .connect = fake_connect,
    .close = fake_close,
    .last_error = fake_last_error,
    .delta_t_s = fake_delta_t,
    .end_time_s = fake_end_time,
    .time_s = fake_time,
    .step = fake_step,
    .min_expected = fake_min_expected,
    .departed_count = fake_departed_count,
    .departed = fake_departed,
    .arrived_count = fake_arrived_count,
    .arrived = fake_arrived,
    .teleported_count = fake_teleported_count,
    .teleported = fake_teleported,
    .collided_count = fake_collided_count,
    .collided = fake_collided,
    .state_count = fake_state_count,
    .state = fake_state,
    .vanished_count = fake_vanished_count,
    .vanished = fake_vanished,
    .vtype_exists = fake_vtype_exists,
    .vehicle_info = fake_vehicle_info,
    .subscribe = fake_subscribe,
    .option = fake_option,
    .position = fake_position,
    .set_accel = fake_set_accel,
    .set_decel = fake_set_accel,
    .set_max_speed = fake_set_speed,
    .set_speed = fake_set_speed,
    .set_stop = fake_set_stop,
    .set_param = fake_set_param,
    .set_color = fake_set_color,
};

__attribute__((visibility("default"))) const aev_sumo_api *
aev_sumo_shim_api(aev_sumo_backend backend) {
  (void)backend;
  return &fake_api;
}
