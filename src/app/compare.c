/* compare.c - the vehicle on standard cycles and in SUMO traffic, side by
 * side (aev/compare.h). The cycles run first (quick, and a bad cycle file
 * fails before SUMO starts), then the coupled run, whose per-vehicle
 * records arrive through the couple layer's callback; the statistics
 * follow, and compare_report.c writes the figures and the report. */
#define _XOPEN_SOURCE 700
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aev/compare.h"
#include "aev/cycle.h"
#include "aev/sim.h"
#include "app/compare_impl.h"
#include "io/fsutil.h"

#define RANGE_MAX_REPEATS 1000
#define SOC_KEEP_POINTS 240    /* per SUMO vehicle, for the SoC figure */
#define RANGE_SAMPLE_S 10.0    /* SoC-over-distance sample period */
#define ACCEL_MAX_TIME_S 120.0 /* full-throttle runs */
#define TOPSPEED_MAX_TIME_S 300.0

void aev_compare_options_init(aev_compare_options *o) {
  memset(o, 0, sizeof *o);
  o->cycle_dt_s = 0.1;
  aev_couple_options_init(&o->sumo);
  o->min_trip_m = 1000.0;
  o->soc_sample = 7;
  o->bootstrap = 1000;
  o->seed = 1;
  o->plots = 1;
}

static const char *const energy_names[AEV_CMP_ENERGY_FIGURES] = {
    "energy per km", "regen share", "SoC drop per 100 km", "projected range"};
static const char *const energy_units[AEV_CMP_ENERGY_FIGURES] = {
    "Wh/km", "-", "1/100 km", "km"};
static const char *const pattern_names[AEV_CMP_PATTERN_FIGURES] = {
    "mean speed",
    "max speed",
    "idle share",
    "stops per km",
    "PKE",
    "RPA",
    "time at a powertrain limit"};
static const char *const pattern_units[AEV_CMP_PATTERN_FIGURES] = {
    "m/s", "m/s", "-", "1/km", "m/s2", "m/s2", "-"};

const char *aev_compare_energy_name(int i) {
  return i >= 0 && i < AEV_CMP_ENERGY_FIGURES ? energy_names[i] : "?";
}
const char *aev_compare_energy_unit(int i) {
  return i >= 0 && i < AEV_CMP_ENERGY_FIGURES ? energy_units[i] : "?";
}
const char *aev_compare_pattern_name(int i) {
  return i >= 0 && i < AEV_CMP_PATTERN_FIGURES ? pattern_names[i] : "?";
}
const char *aev_compare_pattern_unit(int i) {
  return i >= 0 && i < AEV_CMP_PATTERN_FIGURES ? pattern_units[i] : "?";
}

const char *cmp_reason_text(int reason) {
  switch (reason) {
  case CMP_COUNTED:
    return "counted";
  case CMP_OTHER_VEHICLE:
    return "equipped with another vehicle file";
  case CMP_RUNNING:
    return "still driving at the end of the run";
  case CMP_TELEPORTED:
    return "teleported by SUMO";
  case CMP_REMOVED:
    return "removed before its destination (by SUMO: a collision, "
           "time-to-teleport.remove; or by another TraCI client)";
  case CMP_STRANDED:
    return "stranded at the SoC floor";
  case CMP_SHORT:
    return "trip shorter than the minimum (or of no distance)";
  default:
    return "?";
  }
}

/* ---- small containers ---- */

int cmp_series_push(cmp_series *s, double x, double y) {
  if (s->n == s->cap) {
    size_t cap = s->cap ? 2 * s->cap : 256;
    double *nx = realloc(s->x, cap * sizeof *nx);
    if (!nx) return -1;
    s->x = nx;
    double *ny = realloc(s->y, cap * sizeof *ny);
    if (!ny) return -1;
    s->y = ny;
    s->cap = cap;
  }
  s->x[s->n] = x;
  s->y[s->n] = y;
  s->n++;
  return 0;
}

void cmp_series_free(cmp_series *s) {
  free(s->x);
  free(s->y);
  memset(s, 0, sizeof *s);
}

static void density_add(cmp_density *d, double dt_s, double v0, double v1) {
  /* Standing time is the idle share; here only the moving time. */
  if (v0 < AEV_STOP_SPEED_MPS && v1 < AEV_STOP_SPEED_MPS) return;
  double v = 0.5 * (v0 + v1), a = (v1 - v0) / dt_s;
  double fx = (v - CMP_DENS_VMIN) / (CMP_DENS_VMAX - CMP_DENS_VMIN);
  double fy = (a - CMP_DENS_AMIN) / (CMP_DENS_AMAX - CMP_DENS_AMIN);
  d->total_s += dt_s;
  if (!(fx >= 0.0 && fx < 1.0 && fy >= 0.0 && fy < 1.0)) {
    d->outside_s += dt_s;
    return;
  }
  int ix = (int)(fx * CMP_DENS_NV), iy = (int)(fy * CMP_DENS_NA);
  d->cell_s[ix * CMP_DENS_NA + iy] += dt_s;
}

/* The energy figures of one trip or one aggregate. */
static void energy_figures(double distance_m, double out_wh, double in_wh,
                           double soc_drop, double window, double *e) {
  double km = distance_m / 1000.0;
  e[AEV_CMP_WH_PER_KM] = km > 0.0 ? (out_wh - in_wh) / km : NAN;
  e[AEV_CMP_REGEN_SHARE] = out_wh > 0.0 ? in_wh / out_wh : NAN;
  e[AEV_CMP_SOC_DROP_100KM] = km > 0.0 ? soc_drop / km * 100.0 : NAN;
  e[AEV_CMP_RANGE_KM] =
      km > 0.0 && soc_drop > 0.0 ? window / (soc_drop / km) : NAN;
}

static void pattern_figures(const aev_drive_metrics *m, double *p) {
  p[AEV_CMP_MEAN_SPEED] = m->mean_speed_mps;
  p[AEV_CMP_MAX_SPEED] = m->max_speed_mps;
  p[AEV_CMP_IDLE_SHARE] = m->idle_share;
  p[AEV_CMP_STOPS_PER_KM] = m->stops_per_km;
  p[AEV_CMP_PKE] = m->pke_mps2;
  p[AEV_CMP_RPA] = m->rpa_mps2;
  p[AEV_CMP_LIMITED_SHARE] = m->limited_share;
}

/* ---- the cycles ---- */

typedef struct {
  double dt_s, v_prev;
  aev_drive_stats stats;
  cmp_density *density;                /* NULL: not collected */
  cmp_series *target, *actual, *error; /* NULL: not collected */
  cmp_series *soc_time, *soc_dist;     /* NULL: not collected */
  double next_sample_s;
  int nomem;
} cycle_obs;

static int observe_step(void *user, const aev_step_record *rec) {
  cycle_obs *ob = user;
  const aev_powertrain_state *s = rec->state;
  double v = s->speed_mps;
  int limited = (rec->out->flags & AEV_LIMIT_ANY) != 0;
  aev_drive_stats_add(&ob->stats, ob->dt_s, ob->v_prev, v, limited);
  if (ob->density) density_add(ob->density, ob->dt_s, ob->v_prev, v);
  ob->v_prev = v;
  int bad = 0;
  if (ob->target) {
    bad |= cmp_series_push(ob->target, rec->time_s, rec->target_speed_mps);
    bad |= cmp_series_push(ob->actual, rec->time_s, v);
    bad |= cmp_series_push(ob->error, rec->time_s, rec->target_speed_mps - v);
  }
  if (ob->soc_time)
    bad |= cmp_series_push(ob->soc_time, rec->time_s, s->battery.soc);
  if (ob->soc_dist && rec->time_s + 1e-9 >= ob->next_sample_s) {
    bad |=
        cmp_series_push(ob->soc_dist, s->distance_m / 1000.0, s->battery.soc);
    ob->next_sample_s += RANGE_SAMPLE_S;
  }
  if (bad) ob->nomem = 1;
  return bad; /* stops the run: out of memory */
}

/* *builtin: 1 when name is a built-in cycle's. */
static aev_status load_cycle(const char *name, double dt_s, aev_cycle **out,
                             int *builtin, aev_error *err) {
  aev_error builtin_err;
  aev_status st = aev_cycle_builtin(name, dt_s, out, &builtin_err);
  *builtin = st != AEV_ERR_UNKNOWN_CYCLE;
  if (st != AEV_ERR_UNKNOWN_CYCLE) {
    if (st != AEV_OK && err) *err = builtin_err;
    return st;
  }
  st = aev_cycle_load_csv(name, AEV_UNIT_AUTO, dt_s, out, err);
  /* A file that is not there may have been meant as a built-in name. */
  if (st == AEV_ERR_IO && err) {
    char why[AEV_ERROR_MESSAGE_SIZE];
    snprintf(why, sizeof why, "%s", err->message);
    return aev_error_set(err, AEV_ERR_UNKNOWN_CYCLE, "%s; %s", why,
                         builtin_err.message);
  }
  return st;
}

static aev_status run_cycle(cmp_ctx *c, int index, aev_error *err) {
  const aev_compare_options *o = c->o;
  aev_compare_cycle *cy = &c->r->cycles[index];
  aev_cycle *cycle = NULL;
  aev_status st =
      load_cycle(o->cycles[index], o->cycle_dt_s, &cycle, &cy->builtin, err);
  if (st != AEV_OK) return st;
  /* A cycle that stands still has no Wh/km to compare traffic with. */
  if (!(aev_cycle_distance_m(cycle) > 0.0)) {
    st = aev_error_set(err, AEV_ERR_RANGE,
                       "%s: the cycle drives no distance (its speeds are all "
                       "0): there is no Wh/km to compare traffic with",
                       o->cycles[index]);
    aev_cycle_free(&cycle);
    return st;
  }
  /* check_options saw that the name fits (a CSV's is its path). */
  snprintf(cy->name, sizeof cy->name, "%s", aev_cycle_name(cycle));
  const double *sched = aev_cycle_speed_mps(cycle);
  cy->cycle_max_speed_mps = aev_cycle_max_speed_mps(cycle);
  cy->cycle_first_speed_mps = sched[0];
  cy->cycle_last_speed_mps = sched[aev_cycle_length(cycle) - 1];
  cy->cycle_distance_m = aev_cycle_distance_m(cycle);
  cy->cycle_duration_s = aev_cycle_duration_s(cycle);
  cy->cycle_source_duration_s = aev_cycle_source_duration_s(cycle);
  cycle_obs ob;
  memset(&ob, 0, sizeof ob);
  ob.dt_s = aev_cycle_dt_s(cycle);
  ob.v_prev = sched[0];
  aev_drive_stats_init(&ob.stats, sched[0]);
  if (index == 0) {
    ob.density = &c->cycle_density;
    ob.target = &c->track_target;
    ob.actual = &c->track_actual;
    ob.error = &c->track_error;
    ob.soc_time = &c->cycle_soc;
  }
  aev_run_options ro;
  aev_run_options_init(&ro);
  ro.on_step = observe_step;
  ro.user = &ob;
  aev_run_summary sum;
  st = aev_run_cycle(&c->vehicle, cycle, &ro, &sum, err);
  if (ob.nomem) st = aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  if (st == AEV_OK) {
    const aev_battery_params *b = &c->vehicle.pt.battery;
    cy->distance_m = sum.distance_m;
    cy->duration_s = sum.duration_s;
    energy_figures(sum.distance_m, sum.energy.terminal_out_j / 3600.0,
                   sum.energy.terminal_in_j / 3600.0,
                   sum.soc_start - sum.soc_end, b->soc_initial - b->soc_min,
                   cy->energy);
    aev_drive_metrics m;
    aev_drive_stats_metrics(&ob.stats, &m);
    pattern_figures(&m, cy->pattern);
    cy->reached_floor = sum.soc_min <= b->soc_min + 1e-9;
    cy->max_speed_error_pct =
        sum.cycle_max_speed_mps > 0.0
            ? 100.0 * sum.max_error_mps / sum.cycle_max_speed_mps
            : 0.0;
  }
  /* The range experiment of the paper on the first cycle, with and
   * without regen, for the SoC-over-distance figure. */
  for (int regen = 1; st == AEV_OK && index == 0 && regen >= 0; regen--) {
    aev_vehicle v = c->vehicle;
    v.pt.brakes.regen_enabled = regen ? v.pt.brakes.regen_enabled : 0;
    cycle_obs rob;
    memset(&rob, 0, sizeof rob);
    rob.dt_s = ob.dt_s;
    rob.v_prev = sched[0];
    aev_drive_stats_init(&rob.stats, sched[0]);
    rob.soc_dist = regen ? &c->soc_dist_regen : &c->soc_dist_noregen;
    if (cmp_series_push(rob.soc_dist, 0.0, v.pt.battery.soc_initial) != 0)
      rob.nomem = 1;
    rob.next_sample_s = RANGE_SAMPLE_S;
    aev_run_options_init(&ro);
    ro.repeat = RANGE_MAX_REPEATS;
    ro.stop_soc = v.pt.battery.soc_min;
    ro.on_step = observe_step;
    ro.user = &rob;
    st = aev_run_cycle(&v, cycle, &ro, &sum, err);
    if (rob.nomem) st = aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
    if (st == AEV_OK) {
      /* no range where the floor was not reached within the repeats */
      double km = sum.stopped_by_soc ? sum.distance_m / 1000.0 : NAN;
      if (regen)
        c->r->range_regen_km = km;
      else
        c->r->range_noregen_km = km;
    }
  }
  aev_cycle_free(&cycle);
  return st;
}

static int observe_speed(void *user, const aev_step_record *rec) {
  cmp_series *s = user;
  return cmp_series_push(s, rec->time_s, rec->state->speed_mps) != 0;
}

static aev_status run_full_throttle(cmp_ctx *c, aev_error *err) {
  aev_accel_result acc;
  aev_topspeed_result top;
  double dt = c->o->cycle_dt_s;
  /* Both runs start from standstill: the curves begin at (0, 0). */
  if (cmp_series_push(&c->accel_run, 0.0, 0.0) != 0 ||
      cmp_series_push(&c->top_run, 0.0, 0.0) != 0)
    return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  aev_status st = aev_run_accel(&c->vehicle, 100.0 / 3.6, dt, ACCEL_MAX_TIME_S,
                                observe_speed, &c->accel_run, &acc, err);
  if (st == AEV_OK)
    st = aev_run_topspeed(&c->vehicle, 300.0 / 3.6, dt, TOPSPEED_MAX_TIME_S,
                          observe_speed, &c->top_run, &top, err);
  return st;
}

/* ---- the coupled run ---- */

static int same_file(const cmp_ctx *c, const char *path) {
  char real[PATH_MAX];
  if (strcmp(path, c->o->vehicle) == 0) return 1;
  return realpath(path, real) && strcmp(real, c->vehicle_real) == 0;
}

static int on_vehicle(void *user, const aev_couple_vehicle *v) {
  cmp_ctx *c = user;
  if (c->n_veh == c->cap_veh) {
    size_t cap = c->cap_veh ? 2 * c->cap_veh : 256;
    cmp_vehicle *p = realloc(c->veh, cap * sizeof *p);
    if (!p) return c->nomem = 1;
    c->veh = p;
    c->cap_veh = cap;
  }
  cmp_vehicle *e = &c->veh[c->n_veh];
  memset(e, 0, sizeof *e);
  if (!(e->id = malloc(strlen(v->id) + 1))) return c->nomem = 1;
  strcpy(e->id, v->id);
  c->n_veh++;
  c->r->sumo_dt_s = v->dt_s;
  e->distance_m = v->distance_m;
  e->duration_s = v->time_s;
  e->out_wh = v->energy_out_wh;
  e->in_wh = v->energy_in_wh;
  e->soc_start = v->soc_start;
  e->soc_end = v->soc_end;
  e->window = v->soc_start - v->soc_floor;
  e->drive = v->drive;
  e->speed_first_mps = v->speed_first_mps;
  e->speed_last_mps = v->speed_last_mps;
  energy_figures(v->distance_m, v->energy_out_wh, v->energy_in_wh,
                 v->soc_start - v->soc_end, e->window, e->energy);
  pattern_figures(&v->drive, e->pattern);
  if (v->cycle_path) {
    if (!(e->cycle_path = malloc(strlen(v->cycle_path) + 1)))
      return c->nomem = 1;
    strcpy(e->cycle_path, v->cycle_path);
  }
  /* The first reason that applies, most telling first: a stranded vehicle
   * that SUMO keeps until the end is stranded, not still driving. */
  if (!same_file(c, v->vehicle_file))
    e->reason = CMP_OTHER_VEHICLE;
  else if (v->stranded)
    e->reason = CMP_STRANDED;
  else if (v->removed)
    e->reason = CMP_REMOVED;
  else if (v->teleports > 0)
    e->reason = CMP_TELEPORTED;
  else if (isnan(v->arrival_s))
    e->reason = CMP_RUNNING;
  else if (v->distance_m < c->o->min_trip_m || !(v->distance_m > 0.0))
    e->reason = CMP_SHORT; /* a trip of no distance has no Wh/km */
  else
    e->reason = CMP_COUNTED;
  if (e->reason != CMP_COUNTED) return 0;
  for (size_t k = 1; k < v->n; k++)
    density_add(&c->traffic_density, v->dt_s, v->speed_mps[k - 1],
                v->speed_mps[k]);
  size_t every = v->n / SOC_KEEP_POINTS + 1;
  for (size_t k = 0; k < v->n; k++)
    if ((k % every == 0 || k + 1 == v->n) &&
        cmp_series_push(&e->soc, (double)k * v->dt_s, v->soc[k]) != 0)
      return c->nomem = 1;
  return 0;
}

/* ---- statistics over the counted vehicles ---- */

/* Sums over a set of vehicles (an index list, so the bootstrap can reuse
 * it), turned into the aggregate figures. */
static void aggregate(const cmp_ctx *c, const size_t *idx, size_t n,
                      double *energy, double *pattern) {
  double dist = 0, dur = 0, out = 0, in = 0, drop = 0, window = 0;
  double idle = 0, stops = 0, pke = 0, rpa = 0, lim = 0, vmax = 0;
  for (size_t i = 0; i < n; i++) {
    const cmp_vehicle *e = &c->veh[idx[i]];
    const aev_drive_metrics *m = &e->drive;
    dist += e->distance_m;
    dur += e->duration_s;
    out += e->out_wh;
    in += e->in_wh;
    drop += e->soc_start - e->soc_end;
    window += e->window;
    idle += m->idle_share * m->duration_s;
    lim += m->limited_share * m->duration_s;
    stops += m->stops_per_km * m->distance_m / 1000.0;
    pke += m->pke_mps2 * m->distance_m;
    rpa += m->rpa_mps2 * m->distance_m;
    vmax += m->max_speed_mps;
  }
  if (energy)
    energy_figures(dist, out, in, drop, n ? window / (double)n : 0.0, energy);
  if (pattern) {
    double km = dist / 1000.0;
    pattern[AEV_CMP_MEAN_SPEED] = dur > 0 ? dist / dur : NAN;
    pattern[AEV_CMP_MAX_SPEED] = n ? vmax / (double)n : NAN;
    pattern[AEV_CMP_IDLE_SHARE] = dur > 0 ? idle / dur : NAN;
    pattern[AEV_CMP_STOPS_PER_KM] = km > 0 ? stops / km : NAN;
    pattern[AEV_CMP_PKE] = dist > 0 ? pke / dist : NAN;
    pattern[AEV_CMP_RPA] = dist > 0 ? rpa / dist : NAN;
    pattern[AEV_CMP_LIMITED_SHARE] = dur > 0 ? lim / dur : NAN;
  }
}

/* Quantiles of the per-vehicle values (NaN ones left out). */
static void quantiles(double *vals, size_t n, aev_compare_dist *d) {
  size_t m = 0;
  double sum = 0.0;
  for (size_t i = 0; i < n; i++)
    if (isfinite(vals[i])) sum += vals[m++] = vals[i];
  d->vehicle_mean = m ? sum / (double)m : NAN;
  aev_sort_doubles(vals, m);
  d->p10 = aev_quantile_sorted(vals, m, 0.10);
  d->p50 = aev_quantile_sorted(vals, m, 0.50);
  d->p90 = aev_quantile_sorted(vals, m, 0.90);
}

/* How far the counted trips are from rest to rest (see compare.h). */
static void trip_ends(cmp_ctx *c) {
  aev_compare_result *r = c->r;
  double half_m = 0.5 * aev_body_inertial_mass_kg(&c->vehicle.pt.body);
  double ke_in_j = 0.0, ke_out_j = 0.0, net_wh = 0.0;
  r->trips_start_moving = r->trips_end_moving = 0;
  for (size_t i = 0; i < c->n_veh; i++) {
    const cmp_vehicle *e = &c->veh[i];
    if (e->reason != CMP_COUNTED) continue;
    r->trips_start_moving += e->speed_first_mps > AEV_COUPLE_MOVING_MPS;
    r->trips_end_moving += e->speed_last_mps > AEV_COUPLE_MOVING_MPS;
    ke_in_j += half_m * e->speed_first_mps * e->speed_first_mps;
    ke_out_j += half_m * e->speed_last_mps * e->speed_last_mps;
    net_wh += e->out_wh - e->in_wh;
  }
  int defined = r->counted > 0 && net_wh > 0.0;
  r->start_kinetic_share = defined ? ke_in_j / 3600.0 / net_wh : NAN;
  r->end_kinetic_share = defined ? ke_out_j / 3600.0 / net_wh : NAN;
}

static aev_status statistics(cmp_ctx *c, aev_error *err) {
  aev_compare_result *r = c->r;
  size_t n = 0;
  for (size_t i = 0; i < c->n_veh; i++) {
    switch (c->veh[i].reason) {
    case CMP_COUNTED:
      n++;
      break;
    case CMP_OTHER_VEHICLE:
      r->excluded_other_vehicle++;
      break;
    case CMP_RUNNING:
      r->excluded_running++;
      break;
    case CMP_TELEPORTED:
      r->excluded_teleported++;
      break;
    case CMP_REMOVED:
      r->excluded_removed++;
      break;
    case CMP_STRANDED:
      r->excluded_stranded++;
      break;
    default:
      r->excluded_short++;
    }
  }
  r->equipped = (long)c->n_veh;
  r->counted = (long)n;
  trip_ends(c);
  for (int f = 0; f < AEV_CMP_ENERGY_FIGURES; f++)
    r->energy[f] = (aev_compare_dist){NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  for (int f = 0; f < AEV_CMP_PATTERN_FIGURES; f++)
    r->pattern[f] = (aev_compare_dist){NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  for (int j = 0; j < r->n_cycles; j++)
    for (int f = 0; f < AEV_CMP_ENERGY_FIGURES; f++)
      r->cycles[j].ratio[f] =
          (aev_compare_dist){NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  if (n == 0) return AEV_OK; /* nothing to aggregate: all undefined */
  size_t *idx = malloc(n * sizeof *idx);
  size_t *pick = malloc(n * sizeof *pick);
  double *vals =
      malloc((n > (size_t)c->o->bootstrap ? n : (size_t)c->o->bootstrap) *
             sizeof *vals);
  int nb = c->o->bootstrap;
  double *boot =
      malloc((size_t)(nb > 0 ? nb : 1) * AEV_CMP_ENERGY_FIGURES * sizeof *boot);
  if (!idx || !pick || !vals || !boot) {
    free(idx), free(pick), free(vals), free(boot);
    return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  }
  size_t k = 0;
  for (size_t i = 0; i < c->n_veh; i++)
    if (c->veh[i].reason == CMP_COUNTED) idx[k++] = i;
  double energy[AEV_CMP_ENERGY_FIGURES], pattern[AEV_CMP_PATTERN_FIGURES];
  aggregate(c, idx, n, energy, pattern);
  for (int f = 0; f < AEV_CMP_ENERGY_FIGURES; f++) {
    r->energy[f].mean = energy[f];
    for (size_t i = 0; i < n; i++)
      vals[i] = c->veh[idx[i]].energy[f];
    quantiles(vals, n, &r->energy[f]);
  }
  for (int f = 0; f < AEV_CMP_PATTERN_FIGURES; f++) {
    r->pattern[f].mean = pattern[f];
    for (size_t i = 0; i < n; i++)
      vals[i] = c->veh[idx[i]].pattern[f];
    quantiles(vals, n, &r->pattern[f]);
  }
  /* The bootstrap interval of the aggregates: resample the vehicles. */
  uint64_t state = c->o->seed ? c->o->seed : 1;
  for (int b = 0; b < nb; b++) {
    for (size_t i = 0; i < n; i++)
      pick[i] = idx[aev_rng_next(&state) % n];
    aggregate(c, pick, n, &boot[(size_t)b * AEV_CMP_ENERGY_FIGURES], NULL);
  }
  for (int f = 0; f < AEV_CMP_ENERGY_FIGURES && nb > 0; f++) {
    size_t m = 0;
    for (int b = 0; b < nb; b++) {
      double x = boot[(size_t)b * AEV_CMP_ENERGY_FIGURES + f];
      if (isfinite(x)) vals[m++] = x;
    }
    aev_sort_doubles(vals, m);
    r->energy[f].ci_lo = aev_quantile_sorted(vals, m, 0.025);
    r->energy[f].ci_hi = aev_quantile_sorted(vals, m, 0.975);
  }
  /* Ratios to each cycle. */
  for (int j = 0; j < r->n_cycles; j++) {
    aev_compare_cycle *cy = &r->cycles[j];
    for (int f = 0; f < AEV_CMP_ENERGY_FIGURES; f++) {
      double ref = cy->energy[f];
      aev_compare_dist *q = &cy->ratio[f];
      if (!(fabs(ref) > 0.0) || !isfinite(ref)) {
        *q = (aev_compare_dist){NAN, NAN, NAN, NAN, NAN, NAN, NAN};
        continue;
      }
      /* Dividing by a positive constant keeps the order: the quantiles of
       * the ratios are those of the values over ref. */
      const aev_compare_dist *t = &r->energy[f];
      double s = 1.0 / ref;
      int flip = s < 0.0;
      q->mean = t->mean * s;
      q->p10 = (flip ? t->p90 : t->p10) * s;
      q->p50 = t->p50 * s;
      q->p90 = (flip ? t->p10 : t->p90) * s;
      q->ci_lo = (flip ? t->ci_hi : t->ci_lo) * s;
      q->ci_hi = (flip ? t->ci_lo : t->ci_hi) * s;
      q->vehicle_mean = t->vehicle_mean * s;
    }
  }
  /* The representative vehicle: Wh/km closest to the median. */
  double best = INFINITY;
  const cmp_vehicle *rep = NULL;
  for (size_t i = 0; i < n; i++) {
    const cmp_vehicle *e = &c->veh[idx[i]];
    double d = fabs(e->energy[AEV_CMP_WH_PER_KM] - r->energy[0].p50);
    if (d < best) best = d, rep = e;
  }
  if (rep) {
    snprintf(r->representative_id, sizeof r->representative_id, "%s", rep->id);
    r->representative_wh_per_km = rep->energy[AEV_CMP_WH_PER_KM];
  }
  free(idx), free(pick), free(vals), free(boot);
  return AEV_OK;
}

static aev_status copy_file(const char *from, const char *to, aev_error *err) {
  FILE *in = fopen(from, "rb");
  if (!in)
    return aev_error_set(err, AEV_ERR_IO, "%s: cannot read: %s", from,
                         strerror(errno));
  aev__out_file out;
  aev_status st = aev__out_open(&out, to, NULL, err);
  if (st != AEV_OK) {
    fclose(in);
    return st;
  }
  char buf[65536];
  size_t n;
  int bad = 0;
  while (!bad && (n = fread(buf, 1, sizeof buf, in)) > 0)
    bad = fwrite(buf, 1, n, out.fp) != n;
  bad |= ferror(in);
  fclose(in);
  return aev__out_close(&out, bad, err);
}

static void ctx_free(cmp_ctx *c) {
  cmp_series *all[] = {
      &c->track_target,   &c->track_actual,     &c->track_error, &c->cycle_soc,
      &c->soc_dist_regen, &c->soc_dist_noregen, &c->accel_run,   &c->top_run};
  for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
    cmp_series_free(all[i]);
  for (size_t i = 0; i < c->n_veh; i++) {
    free(c->veh[i].id);
    free(c->veh[i].cycle_path);
    cmp_series_free(&c->veh[i].soc);
  }
  free(c->veh);
}

static aev_status check_options(const aev_compare_options *o, aev_error *err) {
  if (!o->vehicle)
    return aev_error_set(err, AEV_ERR_ARGUMENT, "compare: no vehicle file");
  if (o->n_cycles < 1 || o->n_cycles > AEV_COMPARE_MAX_CYCLES)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "compare: %d cycles (1 to %d can be compared)",
                         o->n_cycles, AEV_COMPARE_MAX_CYCLES);
  /* A name is written whole into every output, or refused. */
  for (int j = 0; j < o->n_cycles; j++) {
    const char *name = o->cycles && o->cycles[j] ? o->cycles[j] : "";
    size_t len = strlen(name);
    if (len == 0 || len >= AEV_COMPARE_NAME_SIZE)
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "compare: cycle %d's name is %zu bytes long (1 to "
                           "%d allowed): '%.40s%s'",
                           j + 1, len, AEV_COMPARE_NAME_SIZE - 1, name,
                           len > 40 ? "..." : "");
  }
  if (!o->outdir || !o->outdir[0])
    return aev_error_set(err, AEV_ERR_ARGUMENT, "compare: no output folder");
  if (!(o->cycle_dt_s > 0.0 && o->cycle_dt_s <= 1.0))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "compare: cycle step %g s is outside (0, 1]",
                         o->cycle_dt_s);
  if (!(o->min_trip_m >= 0.0))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "compare: minimum trip %g m is negative",
                         o->min_trip_m);
  if (!o->sumo.sumocfg && !o->sumo.connect_host)
    return aev_error_set(err, AEV_ERR_ARGUMENT, "compare: no SUMO scenario");
  return AEV_OK;
}

/* A stop asked for after the SUMO run had ended (its outputs are whole and
 * say "completed"): the statistics and the report are left unwritten, as
 * the SUMO part's own stop leaves them, rather than the signal ignored. */
static aev_status stopped_after_sumo(const cmp_ctx *c, aev_error *err) {
  const aev_couple_options *so = &c->o->sumo;
  if (!so->should_stop || !so->should_stop(so->stop_user)) return AEV_OK;
  return aev_error_set(err, AEV_ERR_INTERRUPTED,
                       "stopped after the SUMO run had ended: the traffic "
                       "statistics and the report were not written (the SUMO "
                       "outputs in %s are complete)",
                       c->sumo_dir);
}

aev_status aev_compare_run(const aev_compare_options *o, aev_compare_result *r,
                           aev_error *err) {
  aev_error local;
  if (!err) err = &local;
  memset(r, 0, sizeof *r);
  aev_status st = check_options(o, err);
  if (st != AEV_OK) return st;
  cmp_ctx *c = calloc(1, sizeof *c);
  if (!c) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  c->o = o;
  c->r = r;
  /* The cycles' car is the traffic's: the same overrides. */
  st = aev_vehicle_load_overridden(o->vehicle, o->sumo.sets, o->sumo.n_sets,
                                   &c->vehicle, err);
  if (st == AEV_OK && !realpath(o->vehicle, c->vehicle_real))
    snprintf(c->vehicle_real, sizeof c->vehicle_real, "%s", o->vehicle);
  if (st == AEV_OK) st = aev__make_dirs(o->outdir, err);
  if (st == AEV_OK) cmp_clear_outputs(o->outdir);
  for (int j = 0; st == AEV_OK && j < o->n_cycles; j++) {
    st = run_cycle(c, j, err);
    r->n_cycles = j + (st == AEV_OK);
  }
  if (st == AEV_OK) st = run_full_throttle(c, err);
  if (st == AEV_OK) {
    aev_couple_options so = o->sumo;
    snprintf(c->sumo_dir, sizeof c->sumo_dir, "%s/sumo", o->outdir);
    snprintf(c->cycles_dir, sizeof c->cycles_dir, "%s/cycles", o->outdir);
    if (!so.vehicle && so.n_rules == 0) so.vehicle = o->vehicle;
    so.outdir = c->sumo_dir;
    so.export_cycles_dir = c->cycles_dir;
    so.keep_history = 1;
    so.on_vehicle = on_vehicle;
    so.user = c;
    st = aev_couple_run(&so, &r->sumo, err);
    if (c->nomem) st = aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  }
  if (st == AEV_OK) st = stopped_after_sumo(c, err);
  if (st == AEV_OK) st = statistics(c, err);
  if (st == AEV_OK) st = stopped_after_sumo(c, err);
  if (st == AEV_OK && r->representative_id[0]) {
    for (size_t i = 0; i < c->n_veh; i++) {
      const cmp_vehicle *e = &c->veh[i];
      if (strcmp(e->id, r->representative_id) != 0 || !e->cycle_path) continue;
      char to[PATH_MAX];
      snprintf(to, sizeof to, "%s/representative-cycle.csv", o->outdir);
      st = copy_file(e->cycle_path, to, err);
      break;
    }
  }
  if (st == AEV_OK) st = cmp_write_outputs(c, err);
  ctx_free(c);
  free(c);
  return st;
}
