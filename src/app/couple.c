/* couple.c - the SUMO coupling loop: equip departing vehicles, run each
 * equipped vehicle's powertrain on the motion SUMO realised, feed back its
 * acceleration/deceleration limits and SoC, write the traces as the run goes.
 *
 * Memory is bounded by the vehicles present at once (a hash table whose
 * entries are freed on arrival), never by simulated time. */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "aev/couple.h"
#include "aev/cycle.h"
#include "aev/metrics.h"
#include "aev/model.h"
#include "aev/units.h"
#include "aev/vehicle.h"
#include "app/equip.h"
#include "io/couple_out.h"
#include "io/cycle_impl.h"
#include "io/fsutil.h"
#include "sumo/sumo_shim.h"

#define STOPPED_MPS 0.1
#define MIN_LIMIT_MPS2 0.01 /* SUMO wants positive accel/decel values */
#define SOC_EPS 1e-9
#define STRANDED_FOR_S 1e9  /* a stop that outlasts any scenario */
#define LIMP_DECEL_MPS2 1.0 /* how gently a car slows into limp mode */

/* ---- vehicle definitions, loaded once per file ----------------------------
 */

typedef struct {
  char *path;
  aev_vehicle v;      /* as loaded */
  aev_vehicle limp;   /* reserve below the floor, down to SoC 0 */
  aev_vehicle ignore; /* no floor at all */
  double top_speed_mps;
  double capacity_wh; /* at nominal voltage, for battery.xml */
} vdef;

/* Each definition is its own allocation: fleet entries point at them, so
 * they must not move when the list grows. */
typedef struct {
  vdef **items;
  size_t n, cap;
  const char *const *sets; /* overrides for every file (options' sets) */
  int n_sets;
} vdef_list;

static const vdef *vdef_get(vdef_list *l, const char *path, aev_error *err) {
  for (size_t i = 0; i < l->n; i++)
    if (strcmp(l->items[i]->path, path) == 0) return l->items[i];
  if (l->n == l->cap) {
    size_t cap = l->cap ? 2 * l->cap : 4;
    vdef **p = realloc(l->items, cap * sizeof *p);
    if (!p) {
      aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
      return NULL;
    }
    l->items = p;
    l->cap = cap;
  }
  vdef *d = calloc(1, sizeof *d);
  if (!d || !(d->path = strdup(path))) {
    free(d);
    aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
    return NULL;
  }
  if (aev_vehicle_load_overridden(path, l->sets, l->n_sets, &d->v, err) !=
      AEV_OK) {
    free(d->path);
    free(d);
    return NULL;
  }
  d->limp = d->v;
  d->limp.pt.battery.soc_min = 0.0;
  d->ignore = d->v;
  d->ignore.pt.battery.soc_min = -1e9;
  /* The speed cap: where the envelope still leaves the least acceleration
   * the coupling sends. At the top speed itself, which the vehicle only
   * approaches, SUMO (accelerating at that floor) would hold it at a speed
   * the powertrain cannot quite reach, flagged every step. */
  d->top_speed_mps =
      aev_powertrain_speed_for_accel_mps(&d->v.pt, MIN_LIMIT_MPS2);
  d->capacity_wh =
      d->v.pt.battery.capacity_ah * d->v.pt.battery.nominal_voltage_v;
  l->items[l->n++] = d;
  return d;
}

static void vdef_free(vdef_list *l) {
  for (size_t i = 0; i < l->n; i++) {
    free(l->items[i]->path);
    free(l->items[i]);
  }
  free(l->items);
  memset(l, 0, sizeof *l);
}

/* ---- the fleet: equipped vehicles present now ------------------------------
 */

typedef enum {
  EMPTY_NO,
  EMPTY_HALTING,
  EMPTY_STRANDED,
  EMPTY_LIMP,
  EMPTY_IGNORED
} empty_state;

typedef struct {
  char *id; /* NULL = free slot; TOMBSTONE = deleted */
  char *type_id;
  const vdef *def;
  const aev_vehicle *active; /* def->v, ->limp or ->ignore */
  aev_powertrain_state st;
  double depart_s, grade, time_s;
  double accel_sent, decel_sent, soc_sent, color_soc;
  double accel_limit, decel_limit; /* in force during the last step */
  double vtype_accel, vtype_decel;
  double out_wh, in_wh, soc_start, soc_min, limited_s, stopped_s;
  double sample_out_wh; /* net since the last sample */
  int has_battery;
  double battery_max_wh;
  empty_state empty;
  int binding;          /* during the last step */
  int speed_imposed;    /* setSpeed holds SUMO to what full power gives */
  int limp_cap_pending; /* slowing down into limp mode */
  double limp_cap_mps;  /* the maximum speed set while slowing down */
  int teleported;       /* SUMO teleported it in this step */
  int removed;          /* SUMO (or another TraCI client) removed it before
                           its destination */
  double removed_s;     /* when */
  double waiting_s;     /* SUMO's waiting time (AEV_SUMO_SUB_WAITING) */
  double sumo_speed_mps, accel_mps2; /* SUMO's, over the last step */
  double speed_first_mps;            /* SUMO's, when equipped */
  int teleports;
  long rejected;         /* SUMO values not used (checked_state) */
  double slope_deg;      /* SUMO's last good slope */
  aev_drive_stats drive; /* of SUMO's speeds */
  /* per-step speed, grade and SoC from the departure on, when kept */
  double *hist_v, *hist_g, *hist_soc;
  size_t hist_n, hist_cap;
} fleet_entry;

static char tombstone_;
#define TOMBSTONE (&tombstone_)

typedef struct {
  fleet_entry *slots;
  size_t cap, used, live; /* used counts live + tombstones */
} fleet;

static uint64_t hash_str(const char *s) {
  uint64_t h = 1469598103934665603ull;
  for (; *s; s++)
    h = (h ^ (unsigned char)*s) * 1099511628211ull;
  return h;
}

static fleet_entry *fleet_find(fleet *f, const char *id) {
  if (!f->cap) return NULL;
  size_t i = hash_str(id) & (f->cap - 1);
  for (;; i = (i + 1) & (f->cap - 1)) {
    fleet_entry *e = &f->slots[i];
    if (!e->id) return NULL;
    if (e->id != TOMBSTONE && strcmp(e->id, id) == 0) return e;
  }
}

/* Rehashes into a table sized for the live entries: grows only when they
 * fill it, otherwise just sweeps the tombstones of vehicles that left. */
static int fleet_grow(fleet *f) {
  size_t cap = f->cap ? f->cap : 64;
  if ((f->live + 1) * 4 > cap) cap *= 2;
  fleet_entry *slots = calloc(cap, sizeof *slots);
  if (!slots) return -1;
  for (size_t i = 0; i < f->cap; i++) {
    fleet_entry *e = &f->slots[i];
    if (!e->id || e->id == TOMBSTONE) continue;
    size_t j = hash_str(e->id) & (cap - 1);
    while (slots[j].id)
      j = (j + 1) & (cap - 1);
    slots[j] = *e;
  }
  free(f->slots);
  f->slots = slots;
  f->cap = cap;
  f->used = f->live;
  return 0;
}

/* A new zeroed entry for id (not present), or NULL when out of memory. */
static fleet_entry *fleet_add(fleet *f, const char *id) {
  if ((f->used + 1) * 2 > f->cap && fleet_grow(f) != 0) return NULL;
  size_t i = hash_str(id) & (f->cap - 1);
  while (f->slots[i].id && f->slots[i].id != TOMBSTONE)
    i = (i + 1) & (f->cap - 1);
  char *copy = strdup(id);
  if (!copy) return NULL;
  fleet_entry *e = &f->slots[i];
  int reuse = e->id == TOMBSTONE;
  memset(e, 0, sizeof *e);
  e->id = copy;
  if (!reuse) f->used++;
  f->live++;
  return e;
}

static void fleet_remove(fleet *f, fleet_entry *e) {
  free(e->id);
  free(e->type_id);
  free(e->hist_v);
  free(e->hist_g);
  free(e->hist_soc);
  memset(e, 0, sizeof *e);
  e->id = TOMBSTONE;
  f->live--;
}

static void fleet_free(fleet *f) {
  for (size_t i = 0; i < f->cap; i++)
    if (f->slots[i].id && f->slots[i].id != TOMBSTONE) {
      free(f->slots[i].id);
      free(f->slots[i].type_id);
      free(f->slots[i].hist_v);
      free(f->slots[i].hist_g);
      free(f->slots[i].hist_soc);
    }
  free(f->slots);
  memset(f, 0, sizeof *f);
}

/* ---- the shim
 * ---------------------------------------------------------------- */

static aev_status load_shim(const char *path_opt, aev_backend backend,
                            void **handle, const aev_sumo_api **api,
                            aev_error *err) {
  char path[PATH_MAX];
  const char *tried = path_opt;
  *handle = NULL;
  if (path_opt) {
    *handle = dlopen(path_opt, RTLD_NOW | RTLD_LOCAL);
  } else {
    /* Next to the executable first (the build tree), then the search path. */
    ssize_t n = readlink("/proc/self/exe", path, sizeof path - 32);
    if (n > 0) {
      path[n] = '\0';
      char *slash = strrchr(path, '/');
      if (slash) {
        strcpy(slash + 1, "libaev_sumo.so");
        tried = path;
        *handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
      }
    }
    if (!*handle) *handle = dlopen("libaev_sumo.so", RTLD_NOW | RTLD_LOCAL);
  }
  if (!*handle) {
    const char *why = dlerror();
    return aev_error_set(
        err, AEV_ERR_SUMO,
        "SUMO is not available: cannot load the SUMO shim %s (%s). Install "
        "Debian's sumo and sumo-tools packages and rebuild aevsim "
        "(scripts/setup.sh does both)",
        tried ? tried : "libaev_sumo.so", why ? why : "not found");
  }
  aev_sumo_shim_api_fn get;
  *(void **)(&get) = dlsym(*handle, "aev_sumo_shim_api");
  *api = get ? get(backend == AEV_BACKEND_TRACI ? AEV_SUMO_TRACI
                                                : AEV_SUMO_LIBSUMO)
             : NULL;
  if (!*api || (*api)->abi != AEV_SUMO_SHIM_ABI) {
    dlclose(*handle);
    *handle = NULL;
    return aev_error_set(err, AEV_ERR_SUMO,
                         "the SUMO shim %s does not match this aevsim "
                         "(rebuild both)",
                         tried ? tried : "libaev_sumo.so");
  }
  return AEV_OK;
}

/* Is an executable named name on PATH? */
static int on_path(const char *name) {
  const char *p = getenv("PATH");
  char buf[PATH_MAX];
  while (p && *p) {
    const char *colon = strchr(p, ':');
    size_t len = colon ? (size_t)(colon - p) : strlen(p);
    if (len && len + strlen(name) + 2 < sizeof buf) {
      memcpy(buf, p, len);
      buf[len] = '/';
      strcpy(buf + len + 1, name);
      if (access(buf, X_OK) == 0) return 1;
    }
    if (!colon) break;
    p = colon + 1;
  }
  return 0;
}

/* ---- the run ----------------------------------------------------------------
 */

typedef struct {
  const aev_couple_options *o;
  const aev_sumo_api *api;
  aev_sumo *sim;
  aev_sumocfg cfg;
  aev_vtype_index *types;
  aev_equip_rules *rules;
  aev_couple_out *out;
  vdef_list defs;
  fleet fleet;
  aev_couple_summary *sum;
  double dt_s, end_s, next_sample_s, limited_s, equipped_s;
  double trace_period_s; /* --trace-period as a whole number of steps */
  double wall0_s, last_progress_s;
  int stranded_now;
  int cfg_loaded;
  int probe_battery; /* SUMO options may give vehicles a battery device */
  int soc_set;       /* the options' sets fix battery.soc_initial */
  /* vehicles on the road: departed minus arrived, and minus the equipped
   * ones that vanished (another TraCI client's removals of others are not
   * seen) */
  long running;
  /* Positions come with every step's subscription when every step is
   * sampled; otherwise they are fetched for the samples and events only
   * (each subscribed variable costs per vehicle and step, see
   * docs/performance.md). */
  int positions_every_step;
  int keep_history; /* per-step histories, for on_vehicle or the export */
  /* Every lane of the net at one height: the slope is 0 and not
   * subscribed (one variable less per vehicle and step). */
  int flat_net;
  /* SUMO removes (instead of teleporting) a vehicle that waited longer
   * than this (--time-to-teleport with --time-to-teleport.remove); 0: it
   * does not remove any. */
  double remove_waiting_s;
  int collision_removes; /* --collision.action remove */
  int step_started;      /* SUMO made a step whose processing is not done */
  double last_done_s;    /* the last step whose processing is done */
} run_ctx;

static double wall_now_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static aev_status sumo_fail(run_ctx *c, const char *what, const char *id,
                            aev_error *err) {
  return aev_error_set(err, AEV_ERR_SUMO,
                       "SUMO (%s) failed at t = %.1f s%s%s%s: %s", c->api->name,
                       c->sum->time_s, what ? " in " : "", what ? what : "",
                       id ? id : "", c->api->last_error(c->sim));
}

static int type_known(void *ctx, const char *type_id) {
  run_ctx *c = ctx;
  int exists = 0;
  if (c->api->vtype_exists(c->sim, type_id, &exists) != 0) return 0;
  return exists;
}

static double clamp_limit(double x, double cap) {
  if (x > cap) x = cap;
  return x < MIN_LIMIT_MPS2 ? MIN_LIMIT_MPS2 : x;
}

/* Whether to send a new limit: whenever it is tighter than the one in
 * force (SUMO must never be allowed more than the powertrain can do), and
 * when it is looser only by a material change: 2 % or 0.02 m/s^2. */
static int material(double now, double sent) {
  if (sent < 0.0 || now < sent) return 1;
  double d = now - sent;
  return d > 0.02 || d > 0.02 * sent;
}

/* Slows a vehicle gently (LIMP_DECEL_MPS2) down to the limp speed by
 * lowering its maximum speed step by step; capping it at once would make
 * SUMO brake as hard as it can. Not with slowDown: SUMO's speed influencer
 * then never brakes harder than the vehicle's decel, so a car slowing into
 * limp mode could not brake for a stopped car ahead (collisions); under a
 * maximum speed, the car-following model keeps its emergency braking. */
static aev_status lower_limp_cap(run_ctx *c, fleet_entry *e, aev_error *err) {
  double limp = c->o->limp_speed_mps;
  double cap = e->limp_cap_mps - LIMP_DECEL_MPS2 * c->dt_s;
  if (cap <= limp) {
    cap = limp;
    e->limp_cap_pending = 0;
  }
  e->limp_cap_mps = cap;
  if (c->api->set_max_speed(c->sim, e->id, cap) != 0)
    return sumo_fail(c, "setMaxSpeed for ", e->id, err);
  return AEV_OK;
}

static aev_status send_limits(run_ctx *c, fleet_entry *e, double speed_mps,
                              aev_error *err) {
  double a, d;
  const aev_vehicle *v = e->active;
  int cut = e->empty == EMPTY_HALTING || e->empty == EMPTY_STRANDED;
  /* At SUMO's speed, which the next step starts from: where the powertrain
   * fell behind it (a tracking limit), its own speed would give a looser
   * limit at power than SUMO's speed allows. */
  aev_powertrain_state at = e->st;
  at.speed_mps = speed_mps;
  aev_powertrain_accel_limits(&v->pt, &at, e->grade, c->dt_s, cut, &a, &d);
  double accel = clamp_limit(a, e->vtype_accel);
  double decel = clamp_limit(d, e->vtype_decel);
  if (material(accel, e->accel_sent)) {
    if (c->api->set_accel(c->sim, e->id, accel) != 0)
      return sumo_fail(c, "setAccel for ", e->id, err);
    e->accel_sent = accel;
    c->sum->limit_commands++;
  }
  if (material(decel, e->decel_sent)) {
    if (c->api->set_decel(c->sim, e->id, decel) != 0)
      return sumo_fail(c, "setDecel for ", e->id, err);
    e->decel_sent = decel;
    c->sum->limit_commands++;
  }
  /* In force over the next step: what SUMO was last given. */
  e->accel_limit = e->accel_sent;
  e->decel_limit = e->decel_sent;
  if (cut) return AEV_OK; /* the halt below has the speed */
  /* Full power cannot hold the speed (a steep climb for a weak car): SUMO's
   * accel cannot be negative, so impose the speed the powertrain can hold
   * until it can accelerate again. */
  if (a < 0.0) {
    double v_next = speed_mps + a * c->dt_s;
    if (c->api->set_speed(c->sim, e->id, v_next > 0.0 ? v_next : 0.0) != 0)
      return sumo_fail(c, "setSpeed for ", e->id, err);
    e->speed_imposed = 1;
    c->sum->limit_commands++;
  } else if (e->speed_imposed) {
    if (c->api->set_speed(c->sim, e->id, -1.0) != 0)
      return sumo_fail(c, "setSpeed for ", e->id, err);
    e->speed_imposed = 0;
    c->sum->limit_commands++;
  }
  return AEV_OK;
}

/* Publishes SoC (parameter aev.soc, the battery device, the colour) when it
 * moved by 0.001 since the last time. */
static aev_status publish_soc(run_ctx *c, fleet_entry *e, aev_error *err) {
  double soc = e->st.battery.soc;
  char buf[64];
  if (fabs(soc - e->soc_sent) < 1e-3) return AEV_OK;
  snprintf(buf, sizeof buf, "%.4f", soc);
  if (c->api->set_param(c->sim, e->id, "aev.soc", buf) != 0)
    return sumo_fail(c, "setParameter for ", e->id, err);
  if (e->has_battery) {
    double wh = soc * e->battery_max_wh;
    snprintf(buf, sizeof buf, "%.2f", wh > 0.0 ? wh : 0.0);
    if (c->api->set_param(c->sim, e->id, "device.battery.actualBatteryCapacity",
                          buf) != 0)
      return sumo_fail(c, "setParameter for ", e->id, err);
  }
  if (c->o->color_by_soc && fabs(soc - e->color_soc) >= 0.01) {
    /* Red when empty, through yellow, to green when full. */
    double x = soc < 0.0 ? 0.0 : (soc > 1.0 ? 1.0 : soc);
    int r = x < 0.5 ? 255 : (int)(255 * 2 * (1 - x));
    int g = x < 0.5 ? (int)(255 * 2 * x) : 255;
    if (c->api->set_color(c->sim, e->id, r, g, 0, 255) != 0)
      return sumo_fail(c, "setColor for ", e->id, err);
    e->color_soc = soc;
  }
  e->soc_sent = soc;
  return AEV_OK;
}

static aev_status write_sample(run_ctx *c, fleet_entry *e, double t,
                               const aev_sumo_vehicle_state *vs,
                               const aev_powertrain_output *po,
                               aev_error *err) {
  aev_couple_sample s;
  memset(&s, 0, sizeof s);
  s.time_s = t;
  s.id = e->id;
  s.speed_mps = vs ? vs->speed_mps : e->st.speed_mps;
  s.accel_mps2 = vs ? e->accel_mps2 : 0.0;
  s.grade = e->grade;
  if (po) {
    s.motor_torque_nm = po->motor_torque_nm;
    s.motor_speed_radps = po->motor_speed_radps;
    s.battery_current_a = po->battery.current_a;
    s.battery_voltage_v = po->battery.voltage_v;
    s.battery_power_w = po->battery.power_w;
    s.flags = po->flags;
  } else {
    s.battery_voltage_v =
        aev_battery_ocv_v(&e->active->pt.battery, e->st.battery.soc);
  }
  s.soc = e->st.battery.soc;
  s.accel_limit_mps2 = e->accel_limit;
  s.decel_limit_mps2 = e->decel_limit;
  s.limit_binding = po ? e->binding : 0;
  s.energy_consumed_wh = e->sample_out_wh;
  s.total_consumed_wh = e->out_wh;
  s.total_regenerated_wh = e->in_wh;
  s.actual_capacity_wh = e->st.battery.soc * e->def->capacity_wh;
  s.max_capacity_wh = e->def->capacity_wh;
  s.x_m = vs ? vs->x_m : 0.0;
  s.y_m = vs ? vs->y_m : 0.0;
  s.lane_id = vs ? vs->lane_id : "";
  s.lane_pos_m = vs ? vs->lane_pos_m : 0.0;
  s.time_stopped_s = e->stopped_s;
  e->sample_out_wh = 0.0;
  return aev_couple_out_sample(c->out, &s, err);
}

/* Appends the state at the end of a step (or at the departure) to the
 * vehicle's history. Memory grows with the vehicle's own trip, and is given
 * back when its record is final. */
static aev_status hist_push(run_ctx *c, fleet_entry *e, double speed_mps,
                            aev_error *err) {
  if (!c->keep_history) return AEV_OK;
  if (e->hist_n == e->hist_cap) {
    size_t cap = e->hist_cap ? 2 * e->hist_cap : 256;
    double *v = realloc(e->hist_v, cap * sizeof *v);
    if (v) e->hist_v = v;
    double *g = v ? realloc(e->hist_g, cap * sizeof *g) : NULL;
    if (g) e->hist_g = g;
    double *q = g ? realloc(e->hist_soc, cap * sizeof *q) : NULL;
    if (!q) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
    e->hist_soc = q;
    e->hist_cap = cap;
  }
  e->hist_v[e->hist_n] = speed_mps;
  e->hist_g[e->hist_n] = e->grade;
  e->hist_soc[e->hist_n] = e->st.battery.soc;
  e->hist_n++;
  return AEV_OK;
}

/* A vehicle id as a file name: letters, digits, '.', '-' and '_' stay; any
 * other byte becomes '_', and then a hash of the id keeps names apart. */
static void cycle_file_name(const char *dir, const char *id, char *buf,
                            size_t size) {
  char safe[160];
  size_t k = 0;
  int changed = 0;
  for (const char *p = id; *p && k + 1 < sizeof safe; p++) {
    int ok = aev__cycle_name_char((unsigned char)*p, k == 0);
    safe[k++] = ok ? *p : '_';
    changed |= !ok;
  }
  safe[k] = '\0';
  if (changed || strlen(id) != k)
    snprintf(buf, size, "%s/%s-%08llx.csv", dir, safe,
             (unsigned long long)(hash_str(id) & 0xffffffffull));
  else
    snprintf(buf, size, "%s/%s.csv", dir, safe);
}

static aev_status write_vehicle_row(run_ctx *c, const fleet_entry *e,
                                    double arrival_s, aev_error *err) {
  aev_couple_vehicle_row r;
  r.id = e->id;
  r.vehicle_file = e->def->path;
  r.type_id = e->type_id;
  r.depart_s = e->depart_s;
  r.arrival_s = arrival_s;
  r.distance_m = e->st.distance_m;
  r.energy_out_wh = e->out_wh;
  r.energy_in_wh = e->in_wh;
  r.regen_share = e->out_wh > 0.0 ? e->in_wh / e->out_wh : 0.0;
  r.soc_start = e->soc_start;
  r.soc_end = e->st.battery.soc;
  r.soc_min = e->soc_min;
  r.time_limited_s = e->limited_s;
  r.time_s = e->time_s;
  r.stranded = e->empty == EMPTY_STRANDED || e->empty == EMPTY_HALTING;
  aev_drive_metrics dm;
  aev_drive_stats_metrics(&e->drive, &dm);
  r.drive = &dm;
  r.teleports = e->teleports;
  r.sumo_values_rejected = e->rejected;
  r.speed_first_mps = e->speed_first_mps;
  r.speed_last_mps = e->sumo_speed_mps;
  r.removed = e->removed;
  c->sum->distance_km += e->st.distance_m / 1000.0;
  c->sum->energy_out_kwh += e->out_wh / 1000.0;
  c->sum->energy_in_kwh += e->in_wh / 1000.0;
  aev_status st = aev_couple_out_vehicle(c->out, &r, err);
  char path[PATH_MAX];
  const char *cycle_path = NULL;
  if (st == AEV_OK && c->o->export_cycles_dir) {
    cycle_file_name(c->o->export_cycles_dir, e->id, path, sizeof path);
    st =
        aev_cycle_save_csv(path, c->dt_s, e->hist_v, e->hist_g, e->hist_n, err);
    cycle_path = path;
  }
  if (st == AEV_OK && c->o->on_vehicle) {
    aev_couple_vehicle v;
    memset(&v, 0, sizeof v);
    v.id = e->id;
    v.type_id = e->type_id;
    v.vehicle_file = e->def->path;
    v.depart_s = e->depart_s;
    v.arrival_s = arrival_s;
    v.distance_m = e->st.distance_m;
    v.energy_out_wh = e->out_wh;
    v.energy_in_wh = e->in_wh;
    v.soc_start = e->soc_start;
    v.soc_end = e->st.battery.soc;
    v.soc_min = e->soc_min;
    v.soc_floor = e->def->v.pt.battery.soc_min;
    v.time_s = e->time_s;
    v.stranded = r.stranded;
    v.teleports = e->teleports;
    v.removed = e->removed;
    v.drive = dm;
    v.speed_first_mps = r.speed_first_mps;
    v.speed_last_mps = r.speed_last_mps;
    v.n = e->hist_n;
    v.dt_s = c->dt_s;
    v.speed_mps = e->hist_v;
    v.grade = e->hist_g;
    v.soc = e->hist_soc;
    v.cycle_path = cycle_path;
    if (c->o->on_vehicle(c->o->user, &v))
      st = aev_error_set(err, AEV_ERR_INCOMPLETE,
                         "run stopped at t = %.1f s by its vehicle callback",
                         c->sum->time_s);
  }
  return st;
}

static aev_status record_event(run_ctx *c, fleet_entry *e, double t,
                               const char *event, const char *edge, double pos,
                               aev_error *err) {
  aev_couple_stranding s = {t, e->id, event, edge, pos, e->st.battery.soc};
  if (strcmp(event, "teleported") == 0)
    c->sum->teleports++;
  else if (strcmp(event, "collision") == 0)
    c->sum->collisions++;
  else if (strcmp(event, "removed") == 0)
    c->sum->removed++;
  else if (strcmp(event, "park-refused") != 0)
    c->sum->strandings++;
  return aev_couple_out_stranding(c->out, &s, err);
}

/* SUMO's values are checked before anything uses them (docs/errors.md): a
 * speed or slope that no vehicle can have is replaced by the vehicle's last
 * good one and counted (vehicles.csv, the summary); it never reaches the
 * powertrain or the SoC. */
static double checked_speed(run_ctx *c, fleet_entry *e, double v,
                            double last_good) {
  if (isfinite(v) && v >= 0.0 && v <= AEV_SUMO_MAX_SPEED_MPS) return v;
  c->sum->sumo_speeds_rejected++;
  e->rejected++;
  return last_good;
}

static double checked_slope(run_ctx *c, fleet_entry *e, double deg,
                            double last_good) {
  if (isfinite(deg) && fabs(deg) <= AEV_SUMO_MAX_SLOPE_DEG) return deg;
  c->sum->sumo_slopes_rejected++;
  e->rejected++;
  return last_good;
}

/* The start SoC: that of SUMO's battery device, when the vehicle has one
 * with a charge and no battery.soc_initial among the options' sets fixes
 * it, else the vehicle file's soc_initial. A device charge at or below the
 * file's floor soc_min is taken as it is: the vehicle is empty from its
 * departure and the --on-empty policy applies at once. One above soc_max
 * (SUMO's charge is at most its maximum, so only with soc_max < 1) starts
 * at soc_max. Both are counted, for the warnings, and so is a device
 * capacity off the pack's energy. A negative or non-finite charge is an
 * input error. */
static aev_status start_soc(run_ctx *c, const vdef *d, const char *id,
                            const aev_sumo_vehicle_info *info, double t,
                            double *soc, aev_error *err) {
  const aev_battery_params *b = &d->v.pt.battery;
  aev_couple_summary *s = c->sum;
  double max_wh = info->battery_max_wh, now_wh = info->battery_actual_wh;
  *soc = b->soc_initial;
  if (!info->has_battery || !(max_wh > 0.0)) return AEV_OK;
  if (fabs(max_wh - d->capacity_wh) >
          AEV_COUPLE_PACK_TOLERANCE * d->capacity_wh &&
      s->pack_mismatches++ == 0) {
    snprintf(s->pack_mismatch_id, sizeof s->pack_mismatch_id, "%s", id);
    s->pack_mismatch_device_wh = max_wh;
    s->pack_mismatch_pack_wh = d->capacity_wh;
  }
  if (isnan(now_wh)) return AEV_OK;
  if (c->soc_set) {
    s->soc_device_overridden++;
    return AEV_OK;
  }
  if (!isfinite(now_wh) || !isfinite(max_wh) || now_wh < 0.0)
    return aev_error_set(
        err, AEV_ERR_RANGE,
        "vehicle '%s' (vType '%s', t = %.2f s): SUMO's battery device "
        "holds actualBatteryCapacity %.2f Wh of maximumBatteryCapacity "
        "%.2f Wh: a charge must be finite and not negative (give the "
        "vehicle or its vType an actualBatteryCapacity from 0 to its "
        "maximumBatteryCapacity, or start every vehicle from one SoC with "
        "--set battery.soc_initial=X)",
        id, info->type_id, t, now_wh, max_wh);
  double x = now_wh / max_wh;
  aev_couple_soc_outside *out = x <= b->soc_min  ? &s->soc_below_floor
                                : x > b->soc_max ? &s->soc_above_max
                                                 : NULL;
  if (out && out->n++ == 0) {
    snprintf(out->id, sizeof out->id, "%s", id);
    snprintf(out->type_id, sizeof out->type_id, "%s", info->type_id);
    out->soc = x;
    out->limit = out == &s->soc_below_floor ? b->soc_min : b->soc_max;
  }
  *soc = x > b->soc_max ? b->soc_max : x;
  s->soc_from_device++;
  return AEV_OK;
}

/* A stranded vehicle is parked where it stands with a SUMO stop, so that
 * SUMO does not teleport it for waiting too long. Junction lanes take no
 * stops: there it stays held by its zero speed alone. When SUMO refuses the
 * stop, the vehicle is held the same way and the refusal is recorded (event
 * park-refused): SUMO may then teleport it after --time-to-teleport. */
static aev_status park(run_ctx *c, fleet_entry *e, double t,
                       const aev_sumo_vehicle_state *vs, aev_error *err) {
  const char *lane = vs->lane_id;
  const char *us = strrchr(lane, '_');
  if (lane[0] == ':' || !us) return AEV_OK;
  if (c->api->set_stop(c->sim, e->id, vs->road_id, vs->lane_pos_m + 0.01,
                       atoi(us + 1), STRANDED_FOR_S) == 0)
    return AEV_OK;
  return record_event(c, e, t, "park-refused", vs->road_id, vs->lane_pos_m,
                      err);
}

/* The SoC floor: what the vehicle does next depends on the policy. */
static aev_status check_empty(run_ctx *c, fleet_entry *e, double t,
                              const aev_sumo_vehicle_state *vs,
                              aev_error *err) {
  const aev_couple_options *o = c->o;
  double floor = e->active->pt.battery.soc_min;
  if (e->empty == EMPTY_HALTING && vs->speed_mps < STOPPED_MPS) {
    e->empty = EMPTY_STRANDED;
    aev_status st =
        record_event(c, e, t, "stranded", vs->road_id, vs->lane_pos_m, err);
    return st == AEV_OK ? park(c, e, t, vs, err) : st;
  }
  if (e->limp_cap_pending) {
    aev_status st = lower_limp_cap(c, e, err);
    if (st != AEV_OK) return st;
  }
  if (e->st.battery.soc > floor + SOC_EPS) return AEV_OK;
  if (e->empty == EMPTY_NO && o->on_empty == AEV_EMPTY_LIMP) {
    e->empty = EMPTY_LIMP;
    e->active = &e->def->limp;
    /* from the speed it drives at now, down by LIMP_DECEL_MPS2 a second */
    e->limp_cap_mps = vs->speed_mps > o->limp_speed_mps
                          ? vs->speed_mps + LIMP_DECEL_MPS2 * c->dt_s
                          : o->limp_speed_mps + LIMP_DECEL_MPS2 * c->dt_s;
    e->limp_cap_pending = 1;
    aev_status st = lower_limp_cap(c, e, err);
    if (st != AEV_OK) return st;
    return record_event(c, e, t, "limp", vs->road_id, vs->lane_pos_m, err);
  }
  if (e->empty == EMPTY_NO && o->on_empty == AEV_EMPTY_IGNORE) {
    e->empty = EMPTY_IGNORED;
    e->active = &e->def->ignore;
    return record_event(c, e, t, "floor-ignored", vs->road_id, vs->lane_pos_m,
                        err);
  }
  if (e->empty == EMPTY_NO || e->empty == EMPTY_LIMP) {
    /* No traction any more: brake to a halt (at the braking limit) and
     * stay there. */
    e->empty = EMPTY_HALTING;
    e->limp_cap_pending = 0;
    if (c->api->set_speed(c->sim, e->id, 0.0) != 0)
      return sumo_fail(c, "setSpeed for ", e->id, err);
  }
  return AEV_OK;
}

static aev_status on_departed(run_ctx *c, const char *id, double t,
                              aev_error *err) {
  aev_sumo_vehicle_info info;
  char buf[PATH_MAX];
  c->sum->vehicles_seen++;
  info.probe_battery = c->probe_battery;
  if (c->api->vehicle_info(c->sim, id, &info) != 0)
    return sumo_fail(c, "reading vehicle ", id, err);
  const char *file =
      aev_equip_match(c->rules, c->types, c->cfg.dir, id, info.type_id,
                      info.vclass, info.aev_vehicle, buf, sizeof buf);
  if (!file) return AEV_OK;
  aev_error inner;
  const vdef *d = vdef_get(&c->defs, file, &inner);
  /* Only a file not loaded before SUMO started gets here (an aev.vehicle
   * parameter of a SUMO connected to, whose files aevsim did not read):
   * say whose it is. */
  if (!d)
    return aev_error_set(err, inner.status,
                         "vehicle '%s' (vType '%s', t = %.2f s): %s", id,
                         info.type_id, t, inner.message);
  double soc0;
  aev_status st = start_soc(c, d, id, &info, t, &soc0, err);
  if (st != AEV_OK) return st;
  fleet_entry *e = fleet_add(&c->fleet, id);
  if (!e) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  e->def = d;
  e->active = &d->v;
  if (!(e->type_id = strdup(info.type_id))) {
    fleet_remove(&c->fleet, e);
    return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  }
  e->depart_s = t;
  info.speed_mps = checked_speed(c, e, info.speed_mps, 0.0);
  info.slope_deg = e->slope_deg = checked_slope(c, e, info.slope_deg, 0.0);
  e->st.speed_mps = e->sumo_speed_mps = e->speed_first_mps = info.speed_mps;
  c->sum->departed_moving += info.speed_mps > AEV_COUPLE_MOVING_MPS;
  e->grade = tan(info.slope_deg * AEV_RAD_PER_DEG);
  e->st.battery.soc = soc0;
  e->soc_start = e->soc_min = e->st.battery.soc;
  if (e->soc_start < c->sum->soc_min) c->sum->soc_min = e->soc_start;
  e->vtype_accel = info.accel_mps2;
  e->vtype_decel = info.decel_mps2;
  e->has_battery = info.has_battery;
  e->battery_max_wh = info.battery_max_wh;
  e->accel_sent = e->decel_sent = -1.0;
  e->soc_sent = e->color_soc = -1.0;
  aev_drive_stats_init(&e->drive, info.speed_mps);
  c->sum->vehicles_equipped++;
  if (hist_push(c, e, info.speed_mps, err) != AEV_OK) return err->status;
  e->waiting_s = NAN;
  if (c->api->subscribe(
          c->sim, id,
          (c->positions_every_step ? AEV_SUMO_SUB_POSITION : 0) |
              (c->flat_net ? AEV_SUMO_SUB_NO_SLOPE : 0) |
              (c->remove_waiting_s > 0.0 ? AEV_SUMO_SUB_WAITING : 0)) != 0)
    return sumo_fail(c, "subscribing to ", id, err);
  /* Cap the speed at the powertrain's top speed. */
  if (d->top_speed_mps < info.max_speed_mps &&
      c->api->set_max_speed(c->sim, id, d->top_speed_mps) != 0)
    return sumo_fail(c, "setMaxSpeed for ", id, err);
  /* Where it was inserted, at what speed: for the departure sample, which
   * starts the vehicle's trace, and for the floor's event of a vehicle
   * that departs at its floor (a device charge there), to which the
   * --on-empty policy applies at once, before the first limits. */
  aev_sumo_vehicle_state here;
  memset(&here, 0, sizeof here);
  here.id = e->id;
  here.speed_mps = info.speed_mps;
  if (c->api->position(c->sim, id, &here) != 0)
    return sumo_fail(c, "reading the position of ", id, err);
  st = check_empty(c, e, t, &here, err);
  if (st == AEV_OK) st = send_limits(c, e, info.speed_mps, err);
  if (st == AEV_OK) st = publish_soc(c, e, err);
  if (st == AEV_OK) st = write_sample(c, e, t, &here, NULL, err);
  return st;
}

/* SUMO teleported the vehicle: it did not drive there. Its powertrain
 * takes up SUMO's speed without spending energy on the jump, and the event
 * is recorded. A stranded vehicle (one SUMO teleported for waiting, where
 * no stop held it) is parked again where it lands. */
static aev_status on_teleport(run_ctx *c, fleet_entry *e, double t,
                              const aev_sumo_vehicle_state *vs, int sample,
                              aev_error *err) {
  e->st.speed_mps = e->sumo_speed_mps = vs->speed_mps;
  e->accel_mps2 = 0.0;
  e->grade = tan(vs->slope_deg * AEV_RAD_PER_DEG);
  e->teleported = 0;
  e->teleports++;
  aev_status st = hist_push(c, e, vs->speed_mps, err);
  if (st == AEV_OK)
    st = record_event(c, e, t, "teleported", vs->road_id, vs->lane_pos_m, err);
  if (st == AEV_OK && sample) st = write_sample(c, e, t, vs, NULL, err);
  if (st == AEV_OK) st = send_limits(c, e, vs->speed_mps, err);
  if (st == AEV_OK && e->empty == EMPTY_STRANDED) {
    st = park(c, e, t, vs, err);
    c->stranded_now++;
  }
  return st;
}

/* Does this step of e need its position (a sample, or an event)? */
static int needs_position(const fleet_entry *e, int sample) {
  double floor = e->active->pt.battery.soc_min;
  return sample || e->teleported || e->empty == EMPTY_HALTING ||
         e->st.battery.soc <= floor + 1e-3;
}

static aev_status on_state(run_ctx *c, fleet_entry *e, double t,
                           const aev_sumo_vehicle_state *sub, int sample,
                           aev_error *err) {
  aev_sumo_vehicle_state here = *sub;
  const aev_sumo_vehicle_state *vs = &here;
  int fetch = !c->positions_every_step;
  here.speed_mps = checked_speed(c, e, here.speed_mps, e->sumo_speed_mps);
  here.slope_deg = e->slope_deg =
      checked_slope(c, e, here.slope_deg, e->slope_deg);
  e->waiting_s = sub->waiting_s;
  if (e->teleported) {
    if (fetch && c->api->position(c->sim, e->id, &here) != 0)
      return sumo_fail(c, "reading the position of ", e->id, err);
    return on_teleport(c, e, t, vs, sample, err);
  }
  aev_powertrain_input in = {0};
  aev_powertrain_output po;
  in.mode = AEV_DEMAND_ACCEL;
  /* SUMO's acceleration over the step, from its speeds (what its
   * VAR_ACCELERATION reports, without a subscription to pay for). */
  double sumo_v0 = e->sumo_speed_mps;
  e->accel_mps2 = (vs->speed_mps - e->sumo_speed_mps) / c->dt_s;
  e->sumo_speed_mps = vs->speed_mps;
  in.accel_mps2 = (vs->speed_mps - e->st.speed_mps) / c->dt_s;
  in.grade = e->grade; /* the slope at the start of the step */
  in.traction_cut = e->empty == EMPTY_HALTING || e->empty == EMPTY_STRANDED;
  aev_powertrain_step(&e->active->pt, &e->st, &in, c->dt_s, &po);
  /* Positions for the sample or for an event of this step (after the
   * step: the SoC that may trigger an event is the new one). */
  if (fetch && needs_position(e, sample) &&
      c->api->position(c->sim, e->id, &here) != 0)
    return sumo_fail(c, "reading the position of ", e->id, err);
  double wh = po.battery.power_w * c->dt_s / 3600.0;
  if (wh >= 0.0)
    e->out_wh += wh;
  else
    e->in_wh -= wh;
  e->sample_out_wh += wh;
  e->time_s += c->dt_s;
  c->equipped_s += c->dt_s;
  if (e->st.battery.soc < e->soc_min) e->soc_min = e->st.battery.soc;
  if (e->st.battery.soc < c->sum->soc_min) c->sum->soc_min = e->st.battery.soc;
  e->stopped_s = vs->speed_mps < STOPPED_MPS ? e->stopped_s + c->dt_s : 0.0;
  /* Binding: SUMO drove at the limit we set, where that limit was tighter
   * than the vType's own (so the powertrain, not the driver model, held
   * the vehicle back); or the powertrain itself was at a limit. */
  double tol = 0.01 + 1e-3 * e->accel_limit;
  int binding = (e->accel_limit < e->vtype_accel - tol &&
                 e->accel_mps2 >= e->accel_limit - tol) ||
                (e->decel_limit < e->vtype_decel - tol &&
                 -e->accel_mps2 >= e->decel_limit - tol) ||
                (po.flags & AEV_LIMIT_ANY);
  e->binding = binding;
  if (binding) {
    e->limited_s += c->dt_s;
    c->limited_s += c->dt_s;
  }
  aev_drive_stats_add(&e->drive, c->dt_s, sumo_v0, vs->speed_mps, binding);
  e->grade = tan(vs->slope_deg * AEV_RAD_PER_DEG);
  aev_status st = hist_push(c, e, vs->speed_mps, err);
  if (st == AEV_OK && sample) st = write_sample(c, e, t, vs, &po, err);
  if (st == AEV_OK) st = check_empty(c, e, t, vs, err);
  if (st == AEV_OK) st = send_limits(c, e, vs->speed_mps, err);
  if (st == AEV_OK) st = publish_soc(c, e, err);
  if (e->empty == EMPTY_STRANDED) c->stranded_now++;
  return st;
}

/* Is id in one of the step's vehicle lists (count, at: the shim's
 * teleported or collided)? Such lists are empty in almost every step. */
static int listed_now(const run_ctx *c, size_t (*count)(const aev_sumo *),
                      const char *(*at)(const aev_sumo *, size_t),
                      const char *id) {
  for (size_t i = 0; i < count(c->sim); i++)
    if (strcmp(at(c->sim, i), id) == 0) return 1;
  return 0;
}

/* Did SUMO remove e before its destination in this step, instead of letting
 * it arrive? With --collision.action remove a vehicle in a collision is
 * removed; with --time-to-teleport.remove, one that waited longer than
 * --time-to-teleport (SUMO's waiting time is checked after it grows by the
 * step, so the last one known is above the limit minus a step). */
static int removed_now(const run_ctx *c, const fleet_entry *e, int collided) {
  return (collided && c->collision_removes) ||
         (c->remove_waiting_s > 0.0 && isfinite(e->waiting_s) &&
          e->waiting_s > c->remove_waiting_s - c->dt_s - 1e-6);
}

/* Records the collisions of equipped vehicles in this step, where they are.
 * With --collision.action remove SUMO takes them off the net in this step
 * (they are in the arrived list of the next one): they are removed now. */
static aev_status record_collisions(run_ctx *c, double t, aev_error *err) {
  aev_status st = AEV_OK;
  size_t n = c->api->state_count(c->sim);
  for (size_t i = 0; st == AEV_OK && i < c->api->collided_count(c->sim); i++) {
    const char *id = c->api->collided(c->sim, i);
    fleet_entry *e = fleet_find(&c->fleet, id);
    if (!e || e->removed) continue;
    if (c->collision_removes) {
      e->removed = 1;
      e->removed_s = t;
      st = record_event(c, e, t, "collision", "", NAN, err);
      if (st == AEV_OK) st = record_event(c, e, t, "removed", "", NAN, err);
      continue;
    }
    aev_sumo_vehicle_state here = {0};
    here.road_id = "";
    here.lane_pos_m = NAN;
    for (size_t k = 0; k < n; k++) {
      const aev_sumo_vehicle_state *vs = c->api->state(c->sim, k);
      if (strcmp(vs->id, id) != 0) continue;
      here = *vs;
      if (!c->positions_every_step && c->api->position(c->sim, id, &here) != 0)
        return sumo_fail(c, "reading the position of ", id, err);
      break;
    }
    st = record_event(c, e, t, "collision", here.road_id, here.lane_pos_m, err);
  }
  return st;
}

static aev_status one_step(run_ctx *c, aev_error *err) {
  double t;
  aev_status st = aev_couple_out_mark(c->out, err);
  if (st != AEV_OK) return st;
  if (c->api->step(c->sim, &t) != 0)
    return aev_error_set(
        err, AEV_ERR_SUMO, "SUMO (%s) failed in the step after t = %.1f s: %s",
        c->api->name, c->sum->time_s, c->api->last_error(c->sim));
  c->step_started = 1;
  c->sum->time_s = t;
  if (c->sum->steps == 0) c->sum->begin_s = t;
  c->sum->steps++;
  c->running += (long)c->api->departed_count(c->sim) -
                (long)c->api->arrived_count(c->sim);
  /* Arrivals first: their rows are final. */
  for (size_t i = 0; st == AEV_OK && i < c->api->arrived_count(c->sim); i++) {
    fleet_entry *e = fleet_find(&c->fleet, c->api->arrived(c->sim, i));
    if (!e) continue;
    int collided = !e->removed && listed_now(c, c->api->collided_count,
                                             c->api->collided, e->id);
    double arrival_s = e->removed ? e->removed_s : t;
    if (e->removed) {
      /* removed in an earlier step (record_collisions) */
    } else if (listed_now(c, c->api->teleported_count, c->api->teleported,
                          e->id)) {
      /* A teleport past the arrival edge: the rest of the route was not
       * driven. The vehicle has left the net, so the event has no place. */
      e->teleports++;
      st = record_event(c, e, t, "teleported", "", NAN, err);
    } else if (removed_now(c, e, collided)) {
      /* Gone from the net as well: no place either. */
      e->removed = 1;
      if (collided) st = record_event(c, e, t, "collision", "", NAN, err);
      if (st == AEV_OK) st = record_event(c, e, t, "removed", "", NAN, err);
    } else if (collided) {
      st = record_event(c, e, t, "collision", "", NAN, err);
    }
    if (st == AEV_OK) st = write_vehicle_row(c, e, arrival_s, err);
    if (!e->removed) {
      c->sum->vehicles_arrived++;
      c->sum->arrived_moving += e->sumo_speed_mps > AEV_COUPLE_MOVING_MPS;
    }
    fleet_remove(&c->fleet, e);
  }
  /* Equipped vehicles another TraCI client removed: gone without arriving
   * (and without a state), like one SUMO removed. */
  for (size_t i = 0; st == AEV_OK && i < c->api->vanished_count(c->sim); i++) {
    fleet_entry *e = fleet_find(&c->fleet, c->api->vanished(c->sim, i));
    c->running--; /* its departure was counted */
    if (!e) continue;
    if (!e->removed) {
      e->removed = 1;
      e->removed_s = t;
      st = record_event(c, e, t, "removed", "", NAN, err);
    }
    if (st == AEV_OK) st = write_vehicle_row(c, e, e->removed_s, err);
    fleet_remove(&c->fleet, e);
  }
  if (st == AEV_OK && c->api->collided_count(c->sim) > 0)
    st = record_collisions(c, t, err);
  if (!isfinite(c->next_sample_s)) c->next_sample_s = t; /* first step */
  for (size_t i = 0; i < c->api->teleported_count(c->sim); i++) {
    fleet_entry *e = fleet_find(&c->fleet, c->api->teleported(c->sim, i));
    if (e) e->teleported = 1;
  }
  int sample = c->trace_period_s <= 0.0 || t + 1e-9 >= c->next_sample_s;
  if (sample && c->trace_period_s > 0.0) {
    while (c->next_sample_s <= t + 1e-9)
      c->next_sample_s += c->trace_period_s;
  }
  if (st == AEV_OK) st = aev_couple_out_timestep(c->out, t, err);
  /* Vehicles that were already there moved over the step just done. */
  c->stranded_now = 0;
  size_t n = c->api->state_count(c->sim);
  for (size_t i = 0; st == AEV_OK && i < n; i++) {
    const aev_sumo_vehicle_state *vs = c->api->state(c->sim, i);
    fleet_entry *e = fleet_find(&c->fleet, vs->id);
    /* A vehicle SUMO removed is still reported in that step, off the net
     * (no lane, an invalid position): it has no state to drive. */
    if (e && e->depart_s < t && !e->removed)
      st = on_state(c, e, t, vs, sample, err);
  }
  for (size_t i = 0; st == AEV_OK && i < c->api->departed_count(c->sim); i++)
    st = on_departed(c, c->api->departed(c->sim, i), t, err);
  if ((int)c->fleet.live > c->sum->max_equipped)
    c->sum->max_equipped = (int)c->fleet.live;
  if (c->running > c->sum->max_running) c->sum->max_running = (int)c->running;
  return st;
}

static void report_progress(run_ctx *c) {
  if (!c->o->on_progress) return;
  double now = wall_now_s();
  if (now - c->last_progress_s < 0.25) return;
  c->last_progress_s = now;
  aev_couple_progress p = {c->sum->time_s,  c->end_s,
                           c->sum->steps,   now - c->wall0_s,
                           (int)c->running, (int)c->fleet.live};
  c->o->on_progress(c->o->user, &p);
}

static aev_status start_sumo(run_ctx *c, aev_error *err) {
  const aev_couple_options *o = c->o;
  char msg[AEV_SUMO_MSG_SIZE] = "";
  const char *argv[64];
  char seed[32], end[32];
  int argc = 0;
  if (o->connect_host) {
    if (c->api->connect(o->connect_host, o->connect_port, o->client_order,
                        &c->sim, msg, sizeof msg) != 0)
      return aev_error_set(err, AEV_ERR_SUMO,
                           "cannot connect to SUMO at %s:%d: %s",
                           o->connect_host, o->connect_port, msg);
    return AEV_OK;
  }
  const char *binary = o->gui ? "sumo-gui" : "sumo";
  if (o->backend == AEV_BACKEND_TRACI && !on_path(binary))
    return aev_error_set(err, AEV_ERR_SUMO,
                         "%s not found on PATH: install Debian's sumo "
                         "package (scripts/setup.sh does)",
                         binary);
  argv[argc++] = binary;
  argv[argc++] = "-c";
  argv[argc++] = o->sumocfg;
  argv[argc++] = "--no-step-log";
  argv[argc++] = "true";
  if (o->gui) {
    argv[argc++] = "--start";
    argv[argc++] = "--quit-on-end";
  }
  if (o->seed_given) {
    snprintf(seed, sizeof seed, "%llu", (unsigned long long)o->seed);
    argv[argc++] = "--seed";
    argv[argc++] = seed;
  }
  if (o->end_s >= 0.0) {
    snprintf(end, sizeof end, "%.17g", o->end_s);
    argv[argc++] = "--end";
    argv[argc++] = end;
  }
  for (int i = 0; i < o->n_sumo_args && argc < 63; i++) {
    argv[argc++] = o->sumo_args[i];
    if (strstr(o->sumo_args[i], "device.battery")) c->probe_battery = 1;
  }
  if (c->api->start(argv, argc, &c->sim, msg, sizeof msg) != 0)
    return aev_error_set(err, AEV_ERR_SUMO, "SUMO (%s) could not load %s: %s",
                         c->api->name, o->sumocfg, msg);
  return AEV_OK;
}

static aev_status make_export_dir(const char *dir, aev_error *err) {
  aev_error inner;
  if (aev__make_dirs(dir, &inner) == AEV_OK) return AEV_OK;
  return aev_error_set(err, inner.status, "--export-cycles %s: %s", dir,
                       inner.message);
}

static int option_true(const char *v) {
  return strcmp(v, "true") == 0 || strcmp(v, "1") == 0;
}

/* SUMO's value of option name into *v. */
static aev_status sumo_option(run_ctx *c, const char *name, const char **v,
                              aev_error *err) {
  if (c->api->option(c->sim, name, v) != 0)
    return sumo_fail(c, "reading the option ", name, err);
  return AEV_OK;
}

/* What SUMO's options (from the sumocfg, --sumo-arg or SUMO's defaults)
 * mean for the coupling, read back from SUMO once it has started. */
static aev_status read_sumo_options(run_ctx *c, aev_error *err) {
  const char *v;
  const char *src =
      c->o->connect_host ? "the SUMO connected to" : c->o->sumocfg;
  aev_status st;
  if ((st = sumo_option(c, "mesosim", &v, err)) != AEV_OK) return st;
  if (option_true(v))
    return aev_error_set(
        err, AEV_ERR_RANGE,
        "%s: SUMO runs its mesoscopic model (option mesosim), which ignores "
        "the limits aevsim sets on each vehicle (setAccel, setDecel, "
        "setSpeed): the coupling needs the microscopic model; remove "
        "--mesosim or <mesosim value=\"true\"/>",
        src);
  if ((st = sumo_option(c, "collision.action", &v, err)) != AEV_OK) return st;
  c->collision_removes = strcmp(v, "remove") == 0;
  if ((st = sumo_option(c, "time-to-teleport.remove", &v, err)) != AEV_OK)
    return st;
  if (!option_true(v)) return AEV_OK;
  /* The shortest wait after which SUMO removes a vehicle (the highway rule
   * has its own limit). */
  const char *limits[] = {"time-to-teleport", "time-to-teleport.highways"};
  for (size_t i = 0; i < sizeof limits / sizeof *limits; i++) {
    if ((st = sumo_option(c, limits[i], &v, err)) != AEV_OK) return st;
    double w = strtod(v, NULL);
    if (w > 0.0 && (c->remove_waiting_s <= 0.0 || w < c->remove_waiting_s))
      c->remove_waiting_s = w;
  }
  return AEV_OK;
}

/* Where the run ends (c->end_s; -1: when no vehicle is left): --end, else
 * the scenario's end (the sumocfg's, or --sumo-arg --end), else, with
 * --connect, the end the running SUMO was given, which it does not keep by
 * itself under TraCI (SUMO 1.15); SUMO says -1 when it has none. */
static aev_status run_end(run_ctx *c, aev_error *err) {
  const aev_couple_options *o = c->o;
  double end, now;
  c->end_s = -1.0;
  if (o->end_s >= 0.0) {
    c->end_s = o->end_s;
  } else if (c->cfg_loaded && isfinite(c->cfg.end_s)) {
    c->end_s = c->cfg.end_s;
  } else if (o->connect_host) {
    if (c->api->end_time_s(c->sim, &end) != 0)
      return sumo_fail(c, "reading the end time", NULL, err);
    if (isfinite(end) && end >= 0.0) c->end_s = end;
  }
  /* A running SUMO may be anywhere in its run: an end it has reached
   * already would still cost it a step (the loop stops after one). */
  if (o->connect_host && c->end_s >= 0.0) {
    if (c->api->time_s(c->sim, &now) != 0)
      return sumo_fail(c, "reading the time", NULL, err);
    if (isfinite(now) && c->end_s <= now + 1e-9)
      return aev_error_set(
          err, AEV_ERR_ARGUMENT,
          o->end_s >= 0.0
              ? "--end %g s is not after the running SUMO's time, %g s: no "
                "step would be run (give a later --end)"
              : "the running SUMO's end, %g s, is not after its time, %g s: "
                "no step would be run (give a later --end)",
          c->end_s, now);
  }
  return AEV_OK;
}

static aev_status build_rules(run_ctx *c, aev_error *err) {
  const aev_couple_options *o = c->o;
  aev_status st = aev_equip_rules_create(o->seed, &c->rules, err);
  for (int i = 0; st == AEV_OK && i < o->n_rules; i++) {
    const aev_equip_rule *r = &o->rules[i];
    if (r->kind == AEV_EQUIP_BY_TYPE)
      st = aev_equip_add_type(c->rules, r->spec, err);
    else if (r->kind == AEV_EQUIP_BY_PROB)
      st = aev_equip_add_prob(c->rules, r->spec, err);
    else
      st = aev_equip_add_ids(c->rules, r->spec, err);
  }
  if (st == AEV_OK && o->vehicle)
    st = aev_equip_set_default(c->rules, o->vehicle, err);
  return st;
}

/* Every vehicle file named on the command line or by a vType's aev.vehicle
 * parameter in the scenario's files is loaded (and validated) before SUMO
 * starts, so that a bad file fails fast; a parameter's error names where
 * it was written. */
static aev_status preload(run_ctx *c, aev_error *err) {
  const aev_couple_options *o = c->o;
  if (o->vehicle && !vdef_get(&c->defs, o->vehicle, err)) return err->status;
  for (int i = 0; i < o->n_rules; i++) {
    const char *eq = strrchr(o->rules[i].spec, '=');
    if (eq && eq[1] && !vdef_get(&c->defs, eq + 1, err)) return err->status;
  }
  for (size_t i = 0; i < aev_vtype_index_param_count(c->types); i++) {
    const aev_vtype_param *p = aev_vtype_index_param(c->types, i);
    char buf[PATH_MAX];
    if (!p->value[0])
      return aev_error_set(err, AEV_ERR_MISSING,
                           "%s:%ld: vType '%s': parameter aev.vehicle is "
                           "empty: give a vehicle file, or remove the "
                           "parameter",
                           p->file, p->line, p->type_id);
    const char *path =
        aev_equip_param_path(c->cfg.dir, p->value, buf, sizeof buf);
    aev_error inner;
    if (!vdef_get(&c->defs, path, &inner))
      return aev_error_set(err, inner.status,
                           "%s:%ld: vType '%s' parameter aev.vehicle: %s",
                           p->file, p->line, p->type_id, inner.message);
  }
  return AEV_OK;
}

/* --outdir may hold an input under the name of an output (a vehicle file
 * called battery.xml, a sumocfg called run.json): the run would replace it,
 * so it is refused before SUMO starts, naming both. */
static aev_status refuse_one(const char *outdir, const char *what,
                             const char *in, aev_error *err) {
  const char *const *names = aev_couple_out_file_names();
  char path[4096];
  if (!in) return AEV_OK;
  for (size_t i = 0; names[i]; i++) {
    if (snprintf(path, sizeof path, "%s/%s", outdir, names[i]) >=
        (int)sizeof path)
      continue;
    if (aev__same_file(path, in))
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "--outdir %s: its %s is the %s %s: the run would "
                           "replace the input; choose another --outdir or "
                           "move the input",
                           outdir, names[i], what, in);
  }
  return AEV_OK;
}

static aev_status refuse_clobber(const run_ctx *c, aev_error *err) {
  const aev_couple_options *o = c->o;
  const char *out = o->outdir;
  aev_status st = AEV_OK;
  if (o->export_cycles_dir) {
    /* Either folder may not exist yet: compare where they would be. */
    char a[4096], b[4096];
    if (aev__same_file(o->export_cycles_dir, out) ||
        (aev__canonical_path(o->export_cycles_dir, a, sizeof a) == 0 &&
         aev__canonical_path(out, b, sizeof b) == 0 && strcmp(a, b) == 0))
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "--export-cycles %s is the --outdir: a vehicle's "
                           "cycle (ID.csv) could replace the run's own "
                           "vehicles.csv, soc-trace.csv or strandings.csv; "
                           "give another folder (e.g. %s/cycles)",
                           o->export_cycles_dir, out);
  }
  if (!o->connect_host) {
    st = refuse_one(out, "-c file", o->sumocfg, err);
    if (st == AEV_OK) st = refuse_one(out, "net file", c->cfg.net_file, err);
    for (size_t i = 0; st == AEV_OK && i < c->cfg.n_route_files; i++)
      st = refuse_one(out, "route file", c->cfg.route_files[i], err);
    for (size_t i = 0; st == AEV_OK && i < c->cfg.n_additional_files; i++)
      st = refuse_one(out, "additional file", c->cfg.additional_files[i], err);
  }
  for (size_t i = 0; st == AEV_OK && i < c->defs.n; i++)
    st = refuse_one(out, "vehicle file", c->defs.items[i]->path, err);
  return st;
}

/* run.json names the scenario, the backend, every vehicle file loaded
 * (preload loaded them all) and the overrides. */
static aev_status describe_run(run_ctx *c, const char *backend,
                               aev_error *err) {
  const char **files = calloc(c->defs.n ? c->defs.n : 1, sizeof *files);
  if (!files) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  for (size_t i = 0; i < c->defs.n; i++)
    files[i] = c->defs.items[i]->path;
  aev_couple_run_info info = {c->o->connect_host ? NULL : c->o->sumocfg,
                              backend,
                              files,
                              (int)c->defs.n,
                              c->o->sets,
                              c->o->n_sets};
  aev_status st = aev_couple_out_describe(c->out, &info, err);
  free(files);
  return st;
}

/* The net file must be there before SUMO is asked to load it: an input
 * error (exit 3), not a SUMO failure. */
static aev_status check_net(const aev_sumocfg *cfg, aev_error *err) {
  FILE *f = cfg->net_file ? fopen(cfg->net_file, "rb") : NULL;
  if (!f)
    return aev_error_set(err, AEV_ERR_IO, "%s: net-file %s: cannot open: %s",
                         cfg->path, cfg->net_file ? cfg->net_file : "(none)",
                         strerror(errno));
  fclose(f);
  return AEV_OK;
}

/* The sampling period in whole steps: samples a step apart or a multiple
 * of it are even, so --trace-period is rounded to the nearest multiple of
 * the step (at least one; 0 stays every step). */
static double sample_period(double period_s, double dt_s) {
  if (period_s <= 0.0 || !(dt_s > 0.0)) return period_s;
  double n = floor(period_s / dt_s + 0.5);
  if (fabs(n * dt_s - period_s) <= 1e-9 * period_s) return period_s;
  return (n < 1.0 ? 1.0 : n) * dt_s;
}

static int stop_asked(const aev_couple_options *o) {
  return o->should_stop && o->should_stop(o->stop_user);
}

void aev_couple_options_init(aev_couple_options *o) {
  memset(o, 0, sizeof *o);
  o->backend = AEV_BACKEND_LIBSUMO;
  o->trace_period_s = 1.0;
  o->end_s = -1.0;
  o->on_empty = AEV_EMPTY_STOP;
  o->limp_speed_mps = 20.0 / 3.6;
  o->seed = 42;
}

aev_status aev_couple_run(const aev_couple_options *o, aev_couple_summary *s,
                          aev_error *err) {
  run_ctx c;
  void *shim = NULL;
  aev_error local;
  if (!err) err = &local;
  memset(&c, 0, sizeof c);
  memset(s, 0, sizeof *s);
  c.o = o;
  c.defs.sets = o->sets;
  c.defs.n_sets = o->n_sets;
  for (int i = 0; i < o->n_sets; i++)
    if (o->sets[i] && strncmp(o->sets[i], "battery.soc_initial=", 20) == 0)
      c.soc_set = 1;
  c.sum = s;
  s->soc_min = 1.0;
  s->begin_s = s->step_s = NAN;
  s->trace_period_s = o->trace_period_s;
  c.wall0_s = wall_now_s();
  aev_status st = AEV_OK;

  if (!o->connect_host) {
    st = aev_sumocfg_read(o->sumocfg, &c.cfg, err);
    c.cfg_loaded = st == AEV_OK;
    if (st == AEV_OK)
      st = aev_sumocfg_apply_args(&c.cfg, o->sumo_args, o->n_sumo_args, err);
    if (st == AEV_OK) st = check_net(&c.cfg, err);
    if (st == AEV_OK) st = aev_vtype_index_build(&c.cfg, &c.types, err);
    if (st == AEV_OK) c.flat_net = aev_net_is_flat(c.cfg.net_file);
    if (st == AEV_OK && o->end_s >= 0.0 && isfinite(c.cfg.begin_s) &&
        o->end_s <= c.cfg.begin_s) /* SUMO refuses its own end so too */
      st = aev_error_set(err, AEV_ERR_ARGUMENT,
                         "--end %g s is not after the scenario's begin time, "
                         "%g s (%s): no step would be run",
                         o->end_s, c.cfg.begin_s, o->sumocfg);
  }
  if (st == AEV_OK) st = build_rules(&c, err);
  if (st == AEV_OK) st = preload(&c, err);
  if (st == AEV_OK) st = refuse_clobber(&c, err);
  if (st == AEV_OK)
    st = load_shim(o->shim_path, o->backend, &shim, &c.api, err);
  if (st == AEV_OK) {
    snprintf(s->backend, sizeof s->backend, "%s", c.api->name);
    st = start_sumo(&c, err);
  }
  if (st == AEV_OK) st = read_sumo_options(&c, err);
  if (st == AEV_OK) st = run_end(&c, err);
  if (st == AEV_OK) st = aev_equip_check(c.rules, c.types, type_known, &c, err);
  if (st == AEV_OK) {
    const char *first;
    s->undeclared_ids =
        (long)aev_equip_undeclared_ids(c.rules, c.types, &first);
    if (first) snprintf(s->undeclared_id, sizeof s->undeclared_id, "%s", first);
  }
  /* A stop that made a call of the set-up fail (a signal cuts short the
   * wait for SUMO's first answer, as it does in a step) is the
   * interruption, not a SUMO failure. */
  if (st == AEV_ERR_SUMO && stop_asked(o)) {
    st = err->status = AEV_ERR_INTERRUPTED;
    s->setup_interrupted = 1;
  }
  /* Such a stop, once SUMO was being started, still leaves the outputs,
   * saying that the run was stopped with no step: a script that reads
   * run.json finds this run's end, not an earlier run's (as with libsumo,
   * whose start no signal cuts short: its stop is seen before the first
   * step). The inputs were checked before SUMO's start, so the folder
   * holds none of them. That the outputs cannot be opened is not reported
   * over the interruption, as a failed close is not over a failure. */
  if (s->setup_interrupted && c.api) {
    aev_error out_err;
    if (aev_couple_out_open(o->outdir, &c.out, &out_err) == AEV_OK)
      describe_run(&c, s->backend, &out_err);
  }
  /* Before the outputs: a folder that cannot be made leaves nothing. */
  if (st == AEV_OK && o->export_cycles_dir)
    st = make_export_dir(o->export_cycles_dir, err);
  if (st == AEV_OK) st = aev_couple_out_open(o->outdir, &c.out, err);
  if (st == AEV_OK) st = describe_run(&c, s->backend, err);
  /* Once the run goes ahead: an earlier export's cycles would pass for
   * this run's vehicles. */
  if (st == AEV_OK && o->export_cycles_dir)
    aev__cycle_remove_saved(o->export_cycles_dir);
  if (st == AEV_OK) {
    c.dt_s = s->step_s = c.api->delta_t_s(c.sim);
    c.trace_period_s = s->trace_period_s =
        sample_period(o->trace_period_s, c.dt_s);
    c.positions_every_step = c.trace_period_s <= c.dt_s + 1e-9;
    c.keep_history = o->keep_history || o->export_cycles_dir != NULL;
    c.next_sample_s = NAN;
    for (;;) {
      if (stop_asked(o)) {
        /* Before the first step the summary holds no time yet: SUMO's
         * own (its begin, say 25200 s) is where the run stood. */
        double t0 = 0.0;
        if (s->steps == 0 && c.api->time_s(c.sim, &t0) == 0)
          st = aev_error_set(err, AEV_ERR_INTERRUPTED,
                             "interrupted before the first step, at t = "
                             "%.2f s (after 0 steps)",
                             t0);
        else
          st = aev_error_set(err, AEV_ERR_INTERRUPTED,
                             "interrupted at t = %.2f s (after %ld steps)",
                             s->time_s, s->steps);
        break;
      }
      st = one_step(&c, err);
      /* A signal that also reached a TraCI SUMO (Ctrl-C goes to the whole
       * process group) ends its connection: that is the interruption. */
      if (st != AEV_OK && stop_asked(o)) {
        /* The step it cut short is dropped (the outputs end before it). */
        st = aev_error_set(err, AEV_ERR_INTERRUPTED,
                           "interrupted at t = %.2f s (after %ld steps)",
                           c.step_started ? c.last_done_s : s->time_s,
                           c.step_started ? s->steps - 1 : s->steps);
        break;
      }
      if (st != AEV_OK) break;
      c.step_started = 0;
      c.last_done_s = s->time_s;
      report_progress(&c);
      /* As plain SUMO: the last step is the one that starts before the
       * end (end 100 at 1 s steps: 0..99), as libsumo does not stop by
       * itself. */
      if (c.end_s >= 0.0 && s->time_s + c.dt_s + 1e-9 >= c.end_s) break;
      int expected = c.api->min_expected(c.sim);
      /* Done when nothing is left to move but stranded vehicles. */
      if (expected <= c.stranded_now && (c.end_s < 0.0 || expected == 0)) break;
    }
  }
  /* Vehicles still present get their rows; outputs close whatever
   * happened, so that what was written stays valid. */
  aev_error close_err;
  for (size_t i = 0; c.out && i < c.fleet.cap; i++) {
    fleet_entry *e = &c.fleet.slots[i];
    if (e->id && e->id != TOMBSTONE) {
      /* (one SUMO removed in the last step is not in an arrived list yet) */
      aev_status w =
          write_vehicle_row(&c, e, e->removed ? e->removed_s : NAN, &close_err);
      if (st == AEV_OK && w != AEV_OK) st = w, *err = close_err;
    }
  }
  if (c.out) {
    char reason[sizeof err->message + 48];
    snprintf(reason, sizeof reason, "%s%s",
             s->setup_interrupted ? "interrupted before the first step: " : "",
             st == AEV_OK ? "" : err->message);
    aev_couple_start_socs socs = {
        s->soc_from_device,       s->vehicles_equipped - s->soc_from_device,
        s->soc_device_overridden, s->pack_mismatches,
        s->soc_below_floor.n,     s->soc_above_max.n};
    aev_couple_out_set_start_soc(c.out, &socs);
    aev_couple_out_set_end(
        c.out, st == AEV_OK, reason, c.step_started ? c.last_done_s : s->time_s,
        c.step_started ? s->steps - 1 : s->steps, c.step_started);
    aev_status w = aev_couple_out_close(&c.out, &close_err);
    if (st == AEV_OK && w != AEV_OK) st = w, *err = close_err;
  }
  /* A step that failed half-way is not in the outputs: nor in the summary's
   * time and step count. */
  if (c.step_started) {
    s->time_s = c.last_done_s;
    s->steps--;
  }
  if (c.sim) c.api->close(c.sim);
  s->completed = st == AEV_OK;
  s->wall_s = wall_now_s() - c.wall0_s;
  s->limited_share = c.equipped_s > 0.0 ? c.limited_s / c.equipped_s : 0.0;
  if (s->vehicles_equipped == 0) s->soc_min = NAN;
  fleet_free(&c.fleet);
  vdef_free(&c.defs);
  aev_equip_rules_free(&c.rules);
  aev_vtype_index_free(&c.types);
  if (c.cfg_loaded) aev_sumocfg_free(&c.cfg);
  /* libsumo keeps process-wide state; unloading it is not safe. */
  (void)shim;
  return st;
}
