/* validate.c - the model against the EPA test car list (aev/validate.h).
 *
 * The fits (the two global scalars, on all rows or on all makes but one)
 * search a lattice of (loss-model scale, regen share) points: a coarse
 * grid over the whole range, then a fine window around its best point.
 * Every clean training row is simulated at a lattice point the first time
 * a fit asks for it, and the result is kept for the other fits. The
 * constant-efficiency baseline is linear in its two parameters and fitted
 * by least squares. */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aev/cycle.h"
#include "aev/metrics.h"
#include "aev/plot.h"
#include "aev/sim.h"
#include "aev/units.h"
#include "aev/validate.h"
#include "aev/vehicle.h"
#include "io/fsutil.h"
#include "status_impl.h"

/* The fitted pair: the generic loss model's scale (0.1 .. 4) and the regen
 * share of the braking force (0.40 .. 1). The coarse grid has scales a
 * factor 1.2 apart (21) and shares 0.05 apart (13); the lattice divides a
 * coarse step into FINE_SCALE steps of scale (a factor 1.023) and
 * FINE_REGEN of share (0.025), and the fine window of a fit is the coarse
 * best point plus or minus half a coarse step (9 x 3 points). */
#define N_SCALE 21
#define SCALE_LO 0.1
#define SCALE_HI 4.0
#define N_REGEN 13
#define REGEN_LO 0.40
#define REGEN_STEP 0.05
#define FINE_SCALE 8
#define FINE_REGEN 2
#define N_LAT_SCALE ((N_SCALE - 1) * FINE_SCALE + 1)
#define N_LAT_REGEN ((N_REGEN - 1) * FINE_REGEN + 1)
#define N_POINTS (N_LAT_SCALE * N_LAT_REGEN)
/* 2WD: regen on the driven axle only, capped at this deceleration (a rear
 * axle takes less braking than a front one before the car is unstable).
 * UDDS and HWFET never brake harder than 1.5 m/s^2, so on these cycles the
 * cap does not bind; it is there for other cycles. */
#define REGEN_DECEL_FWD_MPS2 (0.3 * AEV_GRAVITY_MPS2)
#define REGEN_DECEL_RWD_MPS2 (0.2 * AEV_GRAVITY_MPS2)

static const char *const cycle_names[AEV_VAL_CYCLES] = {"udds", "hwfet"};

void aev_validate_options_init(aev_validate_options *o) {
  memset(o, 0, sizeof *o);
  o->dt_s = 0.1;
  o->plots = 1;
  o->bootstrap = 20000;
  o->seed = 1;
}

void aev_validate_result_free(aev_validate_result *r) {
  free(r->rows);
  r->rows = NULL;
  r->n_rows = 0;
}

/* Lattice point g: scale index g / N_LAT_REGEN, share index the rest. */
static double scale_at(int g) {
  int i = g / N_LAT_REGEN;
  return SCALE_LO * pow(SCALE_HI / SCALE_LO, (double)i / (N_LAT_SCALE - 1));
}

static double regen_at(int g) {
  return REGEN_LO + REGEN_STEP / FINE_REGEN * (g % N_LAT_REGEN);
}

/* "Lucid USA, Inc" -> "lucid", "AUDI" -> "audi", "Polestar2 Dual Motor" ->
 * "polestar", "Mercedes-Benz" and "Mercedes Benz" -> "mercedes": the first
 * word (up to a space, hyphen or punctuation), lower case, without trailing
 * digits. Bytes of UTF-8 letters ("Škoda") are part of the word, as they
 * are (only ASCII is lowered). */
static void make_key(const char *make, char *key, size_t size) {
  size_t k = 0;
  while (*make && isspace((unsigned char)*make))
    make++;
  for (; *make && k + 1 < size; make++) {
    unsigned char ch = (unsigned char)*make;
    if (!isalnum(ch) && ch < 0x80) break;
    key[k++] = (char)(ch < 0x80 ? tolower(ch) : ch);
  }
  while (k > 0 && isdigit((unsigned char)key[k - 1]))
    k--;
  key[k] = '\0';
}

typedef enum { LAYOUT_UNKNOWN, LAYOUT_AWD, LAYOUT_FWD, LAYOUT_RWD } layout;

/* The EPA list's drive text: "2-Wheel Drive, Front", "2-Wheel Drive, Rear",
 * "All Wheel Drive", "4-Wheel Drive", "Part-time 4-Wheel Drive", or the
 * abbreviations FWD, RWD, AWD, 4WD, 2WD. A 2WD of no named axle is taken as
 * rear (one drive unit either way; the axle only sets the regen cap, which
 * UDDS and HWFET never reach). */
static layout drive_layout(const char *drive) {
  char low[64];
  size_t i = 0;
  for (; drive[i] && i + 1 < sizeof low; i++)
    low[i] = (char)tolower((unsigned char)drive[i]);
  low[i] = '\0';
  /* All-wheel words first: "Front-biased All Wheel Drive" is AWD. */
  if (strstr(low, "all") || strstr(low, "awd") || strstr(low, "4-wheel") ||
      strstr(low, "4 wheel") || strstr(low, "four") || strstr(low, "4wd"))
    return LAYOUT_AWD;
  if (strstr(low, "front") || strstr(low, "fwd")) return LAYOUT_FWD;
  if (strstr(low, "rear") || strstr(low, "rwd")) return LAYOUT_RWD;
  if (strstr(low, "2-wheel") || strstr(low, "2 wheel") ||
      strstr(low, "two wheel") || strstr(low, "two-wheel") ||
      strstr(low, "2wd"))
    return LAYOUT_RWD;
  return LAYOUT_UNKNOWN;
}

/* The second fitted scalar: the share of braking force regen takes when
 * the assumptions use regen_share, else the paper's return fraction. */
static double *fitted_regen(aev_brake_params *b) {
  return b->regen_share > 0.0 ? &b->regen_share : &b->regen_efficiency;
}

/* The row's vehicle on the generic assumptions, with the loss model at
 * scale. */
static aev_status build_vehicle(const aev_vehicle *tpl, const aev_epa_row *row,
                                double scale, double regen, aev_vehicle *v,
                                aev_error *err) {
  *v = *tpl;
  *fitted_regen(&v->pt.brakes) = regen;
  aev_body_params *b = &v->pt.body;
  aev_motor_params *m = &v->pt.motor;
  b->mass_kg = aev_lb_to_kg(row->etw_lb);
  b->coastdown = 1;
  aev_epa_road_load_si(row, &b->coast_a_n, &b->coast_b_n_per_mps,
                       &b->coast_c_n_per_mps2);
  double base = aev_motor_base_speed_radps(&tpl->pt.motor);
  double p = row->rated_hp * AEV_EPA_W_PER_HP;
  m->max_power_w = p;
  m->max_torque_nm = p / base;
  m->rated_power_w =
      p * tpl->pt.motor.rated_power_w / tpl->pt.motor.max_power_w;
  m->rated_torque_nm = m->max_torque_nm * tpl->pt.motor.rated_torque_nm /
                       tpl->pt.motor.max_torque_nm;
  m->regen_max_power_w = p;
  m->regen_max_torque_nm = m->max_torque_nm;
  layout l = drive_layout(row->drive);
  if (l != LAYOUT_AWD) {
    double a = l == LAYOUT_FWD ? REGEN_DECEL_FWD_MPS2 : REGEN_DECEL_RWD_MPS2;
    double cap =
        a * b->mass_kg * b->wheel_radius_m / v->pt.transmission.gear_ratio;
    if (cap < m->regen_max_torque_nm) m->regen_max_torque_nm = cap;
  }
  /* AWD: a drive unit on each axle (rated_hp is the pair's); with a
   * reference machine in the assumptions, each unit is one. */
  aev_motor_losses_generic(m->max_torque_nm, p, scale,
                           tpl->pt.motor.losses.generic_reference_power_w,
                           l == LAYOUT_AWD ? 2 : 1, &m->losses);
  snprintf(v->id, sizeof v->id, "epa-%.40s", row->test_id);
  return aev_vehicle_validate(v, row->model, err);
}

/* DC energy (what recharging must put back: the chemical energy, OCV x I,
 * net) per mile on each cycle. */
static aev_status simulate(const aev_vehicle *v, aev_cycle *const *cycles,
                           double *dc_wh_per_mi, aev_error *err) {
  for (int k = 0; k < AEV_VAL_CYCLES; k++) {
    aev_run_options ro;
    aev_run_options_init(&ro);
    ro.driver = AEV_DRIVER_EXACT;
    aev_run_summary s;
    aev_status st = aev_run_cycle(v, cycles[k], &ro, &s, err);
    if (st != AEV_OK) return st;
    dc_wh_per_mi[k] =
        s.energy.chemical_j / 3600.0 / (s.distance_m / AEV_M_PER_MI);
  }
  return AEV_OK;
}

/* A row that takes part in the statistics and the fits. */
static int compared(const aev_validate_row *w) {
  return !w->data_error && !w->no_result && !w->input_error;
}

/* The fits (--fit, the baseline) need a clean training row with both
 * results, and leaving one make out needs two makes: otherwise they have
 * nothing to fit on, and the run says so instead of printing NaN or
 * keeping the file's scalars unasked. */
static aev_status check_training_rows(const aev_validate_options *o,
                                      const aev_validate_row *rows,
                                      const int *use, size_t n, int separate,
                                      aev_error *err) {
  const char *path = separate ? o->train_path : o->epa_path;
  const char *what = o->fit        ? "--fit"
                     : o->baseline ? "--baseline"
                                   : "--cross-validate";
  size_t clean = 0, errors = 0, no_result = 0;
  const char *first_make = NULL;
  int makes = 0;
  for (size_t i = 0; i < n; i++) {
    if (rows[i].input_error || rows[i].data_error)
      errors++;
    else if (rows[i].no_result)
      no_result++;
    if (!use[i]) continue;
    clean++;
    if (!first_make) {
      first_make = rows[i].make_key;
      makes = 1;
    } else if (makes == 1 && strcmp(rows[i].make_key, first_make) != 0) {
      makes = 2;
    }
  }
  if (clean == 0)
    return aev_error_set(
        err, AEV_ERR_MISSING,
        "%s: %s has no clean row with a measured result on both cycles to "
        "fit on (%zu rows: %zu refused or data errors, %zu without both "
        "results); without %s the rows are predicted only",
        what, path, n, errors, no_result, what);
  if (o->cross_validate && makes < 2)
    return aev_error_set(
        err, AEV_ERR_MISSING,
        "--cross-validate: the %zu clean rows of %s are all of one make "
        "('%s'): leaving one make out needs two makes or more",
        clean, path, first_make);
  return AEV_OK;
}

/* Marks w refused, with the reason fmt formats (a message naming the file
 * and line; cut to the reason's size). */
static void refuse(aev_validate_row *w, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void refuse(aev_validate_row *w, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  aev__vformat_cut(w->reason, sizeof w->reason, fmt, ap);
  va_end(ap);
  w->input_error = 1;
  w->data_error = 0;
  w->no_result = 0;
  for (int k = 0; k < AEV_VAL_CYCLES; k++) {
    w->predicted[k] = w->error_pct[k] = w->baseline[k] = NAN;
    w->baseline_error_pct[k] = w->cv[k] = w->cv_error_pct[k] = NAN;
    w->baseline_cv[k] = w->baseline_cv_error_pct[k] = NAN;
  }
  w->ratio_predicted = w->ratio_error_pct = NAN;
}

/* Simulates row w's car at (scale, regen) into dc_wh_per_mi (may be NULL).
 * A car that cannot be built from the row, or covers no distance on a
 * cycle, refuses w (AEV_OK is returned); only running out of memory fails. */
static aev_status drivable(const aev_vehicle *tpl, aev_cycle *const *cycles,
                           aev_validate_row *w, const char *path, double scale,
                           double regen, double *dc_wh_per_mi, aev_error *err) {
  aev_vehicle v;
  double d[AEV_VAL_CYCLES];
  aev_error e = {AEV_OK, ""};
  aev_status st = build_vehicle(tpl, &w->epa, scale, regen, &v, &e);
  if (st == AEV_OK) st = simulate(&v, cycles, d, &e);
  if (st == AEV_ERR_NOMEM) return aev_error_set(err, st, "%s", e.message);
  /* A data error stays one: its reason already says what is wrong with the
   * row, and a car it describes may well not drive (shown as no figure). */
  if (w->data_error) {
    for (int k = 0; dc_wh_per_mi && k < AEV_VAL_CYCLES; k++)
      dc_wh_per_mi[k] = st == AEV_OK ? d[k] : NAN;
    return AEV_OK;
  }
  if (st != AEV_OK) {
    refuse(w, "%s:%d: %s %s: %s", path, w->epa.line, w->epa.make, w->epa.model,
           e.message);
    return AEV_OK;
  }
  for (int k = 0; k < AEV_VAL_CYCLES; k++)
    if (!isfinite(d[k])) {
      refuse(w,
             "%s:%d: %s %s: the car of this row cannot drive %s (its "
             "predicted energy per mile is not a number): check rated_hp, "
             "etw_lb and the road-load targets, and the assumptions' "
             "transmission and motor",
             path, w->epa.line, w->epa.make, w->epa.model,
             k == 0 ? "UDDS" : "HWFET");
      return AEV_OK;
    }
  if (dc_wh_per_mi)
    for (int k = 0; k < AEV_VAL_CYCLES; k++)
      dc_wh_per_mi[k] = d[k];
  return AEV_OK;
}

/* ---- fits ---- */

typedef struct {
  const aev_vehicle *tpl;
  aev_cycle *const *cycles;
  aev_validate_row *rows;                 /* the training rows */
  double (*dc)[N_POINTS][AEV_VAL_CYCLES]; /* per row and lattice point */
  unsigned char *have;                    /* per point: dc holds it */
  const int *clean;                       /* per row: 1 = clean */
  size_t n;
  double *scratch; /* n + 1 */
} fit_table;

/* The DC energies of every clean row at lattice point g, simulated the
 * first time they are needed. */
static aev_status table_point(fit_table *t, int g, aev_error *err) {
  if (t->have[g]) return AEV_OK;
  for (size_t i = 0; i < t->n; i++) {
    if (!t->clean[i]) continue;
    aev_vehicle v;
    aev_status st = build_vehicle(t->tpl, &t->rows[i].epa, scale_at(g),
                                  regen_at(g), &v, err);
    if (st == AEV_OK) st = simulate(&v, t->cycles, t->dc[i][g], err);
    if (st != AEV_OK) return st;
  }
  t->have[g] = 1;
  return AEV_OK;
}

/* The fit's objective at point g over the rows in use: the sum over both
 * cycles of the median absolute relative error, the statistic the target
 * is stated in (docs/validation.md, "The fit"); *tie is the sum of
 * absolute relative errors, which decides between equal medians. */
static double objective(const fit_table *t, const int *use, int g,
                        double *tie) {
  double j = 0.0, charger = t->tpl->charger_efficiency;
  *tie = 0.0;
  for (int k = 0; k < AEV_VAL_CYCLES; k++) {
    size_t m = 0;
    for (size_t i = 0; i < t->n; i++) {
      if (!use[i]) continue;
      double e = fabs(t->dc[i][g][k] / charger / t->rows[i].measured[k] - 1.0);
      t->scratch[m++] = e;
      *tie += e;
    }
    aev_sort_doubles(t->scratch, m);
    j += aev_quantile_sorted(t->scratch, m, 0.5);
  }
  return j;
}

/* Of the lattice points with scale index in [s0, s1] and share index in
 * [r0, r1], stepping ds and dr, the best for the rows in use (or -1). */
static aev_status best_in(fit_table *t, const int *use, int s0, int s1, int ds,
                          int r0, int r1, int dr, int *g_best, aev_error *err) {
  double best = INFINITY, best_tie = INFINITY;
  for (int is = s0 < 0 ? 0 : s0; is <= s1 && is < N_LAT_SCALE; is += ds) {
    for (int ir = r0 < 0 ? 0 : r0; ir <= r1 && ir < N_LAT_REGEN; ir += dr) {
      int g = is * N_LAT_REGEN + ir;
      aev_status st = table_point(t, g, err);
      if (st != AEV_OK) return st;
      double tie, j = objective(t, use, g, &tie);
      if (j < best || (j == best && tie < best_tie))
        best = j, best_tie = tie, *g_best = g;
    }
  }
  return AEV_OK;
}

/* The fitted point for the rows in use: the best of the coarse grid, then
 * the best of the fine window around it; -1 when no row is in use. */
static aev_status fit_ours(fit_table *t, const int *use, int *g_best,
                           aev_error *err) {
  *g_best = -1;
  size_t m = 0;
  for (size_t i = 0; i < t->n; i++)
    m += use[i] != 0;
  if (m == 0) return AEV_OK;
  int gc = -1;
  aev_status st = best_in(t, use, 0, N_LAT_SCALE - 1, FINE_SCALE, 0,
                          N_LAT_REGEN - 1, FINE_REGEN, &gc, err);
  if (st != AEV_OK || gc < 0) return st;
  int is = gc / N_LAT_REGEN, ir = gc % N_LAT_REGEN;
  return best_in(t, use, is - FINE_SCALE / 2, is + FINE_SCALE / 2, 1,
                 ir - FINE_REGEN / 2, ir + FINE_REGEN / 2, 1, g_best, err);
}

/* Baseline: wall = pos / eta_drive - eta_regen * neg, least squares on the
 * relative errors: [pos/m, -neg/m] . [1/eta_drive, eta_regen] = 1. */
static void fit_baseline(const aev_validate_row *rows, const int *use, size_t n,
                         double *x1, double *x2) {
  double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
  for (size_t i = 0; i < n; i++) {
    if (!use[i]) continue;
    for (int k = 0; k < AEV_VAL_CYCLES; k++) {
      double p = rows[i].wheel_pos_wh_per_mi[k] / rows[i].measured[k];
      double q = -rows[i].wheel_neg_wh_per_mi[k] / rows[i].measured[k];
      a11 += p * p, a12 += p * q, a22 += q * q, b1 += p, b2 += q;
    }
  }
  double det = a11 * a22 - a12 * a12;
  if (fabs(det) < 1e-300) {
    *x1 = NAN, *x2 = NAN;
    return;
  }
  *x1 = (b1 * a22 - b2 * a12) / det;
  *x2 = (a11 * b2 - a12 * b1) / det;
}

static double baseline_predict(const aev_validate_row *r, int k, double x1,
                               double x2) {
  return x1 * r->wheel_pos_wh_per_mi[k] - x2 * r->wheel_neg_wh_per_mi[k];
}

static double pct(double pred, double meas) {
  return 100.0 * (pred - meas) / meas;
}

static void abs_stats(const aev_validate_row *rows, size_t n, size_t offset_pct,
                      int k, aev_abs_error *out, double *scratch) {
  size_t m = 0;
  for (size_t i = 0; i < n; i++) {
    if (!compared(&rows[i])) continue;
    const double *e =
        (const double *)(const void *)((const char *)&rows[i] + offset_pct);
    if (isfinite(e[k])) scratch[m++] = fabs(e[k]);
  }
  aev_sort_doubles(scratch, m);
  out->n = (int)m;
  out->median = aev_quantile_sorted(scratch, m, 0.5);
  out->p90 = aev_quantile_sorted(scratch, m, 0.9);
  out->max = m ? scratch[m - 1] : NAN;
}

/* The make bootstrap of the leave-one-make-out medians of cycle k: the
 * clean rows with a leave-one-make-out error, grouped by make. */
static aev_status make_spread(const aev_validate_row *rows, size_t n, int k,
                              const aev_validate_options *o,
                              aev_make_spread *out, aev_error *err) {
  *out = (aev_make_spread){0, NAN, NAN, NAN};
  if (o->bootstrap <= 0) return AEV_OK;
  size_t *start = malloc((n + 1) * sizeof *start);
  double *vals = malloc((n ? n : 1) * sizeof *vals);
  unsigned char *taken = calloc(n ? n : 1, 1);
  double *pool = NULL, *med = NULL;
  aev_status st = AEV_OK;
  if (!start || !vals || !taken) {
    st = aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
    goto done;
  }
  /* the groups in the order their makes first appear */
  size_t nv = 0, ng = 0, largest = 0;
  for (size_t i = 0; i < n; i++) {
    if (taken[i]) continue;
    start[ng] = nv;
    for (size_t j = i; j < n; j++) {
      if (strcmp(rows[j].make_key, rows[i].make_key) != 0) continue;
      taken[j] = 1;
      if (compared(&rows[j]) && isfinite(rows[j].cv_error_pct[k]))
        vals[nv++] = fabs(rows[j].cv_error_pct[k]);
    }
    if (nv == start[ng]) continue; /* no row of this make counts */
    if (nv - start[ng] > largest) largest = nv - start[ng];
    ng++;
  }
  start[ng] = nv;
  if (ng == 0) goto done;
  pool = malloc(ng * largest * sizeof *pool);
  med = malloc((size_t)o->bootstrap * sizeof *med);
  if (!pool || !med) {
    st = aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
    goto done;
  }
  uint64_t state = o->seed ? o->seed : 1;
  aev_group_bootstrap_medians(vals, start, ng, (size_t)o->bootstrap, &state,
                              pool, med);
  out->draws = o->bootstrap;
  out->p05 = aev_quantile_sorted(med, (size_t)o->bootstrap, 0.05);
  out->p50 = aev_quantile_sorted(med, (size_t)o->bootstrap, 0.5);
  out->p95 = aev_quantile_sorted(med, (size_t)o->bootstrap, 0.95);
done:
  free(start);
  free(vals);
  free(taken);
  free(pool);
  free(med);
  return st;
}

/* ---- outputs ---- */

static void csv_num(FILE *fp, double x) {
  if (isfinite(x))
    fprintf(fp, ",%.4f", x);
  else
    fputs(",", fp);
}

/* make,model,test_id,config,drive of a row, as CSV fields. */
static void csv_ident(FILE *fp, const aev_epa_row *e) {
  aev__csv_quoted(fp, e->make);
  fputc(',', fp);
  aev__csv_quoted(fp, e->model);
  fputc(',', fp);
  aev__csv_quoted(fp, e->test_id);
  fprintf(fp, ",%d,", e->config);
  aev__csv_quoted(fp, e->drive);
}

static aev_status write_csv(const aev_validate_options *o,
                            aev_validate_result *r, aev_error *err) {
  snprintf(r->csv_path, sizeof r->csv_path, "%s/validation.csv", o->outdir);
  aev__out_file f;
  aev_status st = aev__out_open(&f, r->csv_path, NULL, err);
  if (st != AEV_OK) return st;
  FILE *fp = f.fp;
  fputs("line,make,model,test_id,config,drive,data_error,input_error,reason,"
        "udds_measured_wh_per_mi,udds_predicted_wh_per_mi,udds_error_pct,"
        "hwfet_measured_wh_per_mi,hwfet_predicted_wh_per_mi,hwfet_error_pct,"
        "ratio_measured,ratio_predicted,ratio_error_pct,"
        "udds_baseline_wh_per_mi,udds_baseline_error_pct,"
        "hwfet_baseline_wh_per_mi,hwfet_baseline_error_pct,"
        "udds_cv_error_pct,hwfet_cv_error_pct,udds_baseline_cv_error_pct,"
        "hwfet_baseline_cv_error_pct,udds_wheel_pos_wh_per_mi,"
        "hwfet_wheel_pos_wh_per_mi\n",
        fp);
  for (size_t i = 0; i < r->n_rows; i++) {
    const aev_validate_row *w = &r->rows[i];
    fprintf(fp, "%d,", w->epa.line);
    csv_ident(fp, &w->epa);
    fprintf(fp, ",%d,%d,", w->data_error ? 1 : 0, w->input_error ? 1 : 0);
    aev__csv_quoted(fp, w->reason);
    for (int k = 0; k < AEV_VAL_CYCLES; k++) {
      csv_num(fp, w->measured[k]);
      csv_num(fp, w->predicted[k]);
      csv_num(fp, w->error_pct[k]);
    }
    csv_num(fp, w->ratio_measured);
    csv_num(fp, w->ratio_predicted);
    csv_num(fp, w->ratio_error_pct);
    for (int k = 0; k < AEV_VAL_CYCLES; k++) {
      csv_num(fp, w->baseline[k]);
      csv_num(fp, w->baseline_error_pct[k]);
    }
    for (int k = 0; k < AEV_VAL_CYCLES; k++)
      csv_num(fp, w->cv_error_pct[k]);
    for (int k = 0; k < AEV_VAL_CYCLES; k++)
      csv_num(fp, w->baseline_cv_error_pct[k]);
    for (int k = 0; k < AEV_VAL_CYCLES; k++)
      csv_num(fp, w->wheel_pos_wh_per_mi[k]);
    fputc('\n', fp);
  }
  return aev__out_close(&f, 0, err);
}

static int rereadable(const aev_validate_row *w) {
  return w->data_error && isfinite(w->reread_wh_per_mi[0]) &&
         isfinite(w->reread_wh_per_mi[1]);
}

/* The rows whose "MPGe" are kWh/100 mi on both cycles, with MPGe and Wh/mi
 * re-derived, in the columns aev_epa_load reads (source_line extra). */
static aev_status write_reread(const aev_validate_options *o,
                               aev_validate_result *r, aev_error *err) {
  r->n_reread = 0;
  r->reread_path[0] = '\0';
  for (size_t i = 0; i < r->n_rows; i++)
    r->n_reread += (size_t)rereadable(&r->rows[i]);
  if (r->n_reread == 0) return AEV_OK;
  snprintf(r->reread_path, sizeof r->reread_path, "%s/reread.csv", o->outdir);
  aev__out_file f;
  aev_status st = aev__out_open(&f, r->reread_path, NULL, err);
  if (st != AEV_OK) return st;
  FILE *fp = f.fp;
  fputs("# aevsim validate: the rows of ", fp);
  for (const char *c = o->epa_path; *c; c++)
    fputc(*c == '\n' || *c == '\r' ? ' ' : *c, fp);
  fputs(" whose \"MPGe\" columns are kWh/100 mi (data errors there),\n"
        "# re-derived: Wh/mi = 10 x the figure, MPGe = 33,705 / Wh/mi; "
        "source_line is the row's line in that file\n",
        fp);
  fputs("make,model,test_vehicle_id,config,drive,rated_hp,etw_lb,"
        "target_a_lbf,target_b_lbf_per_mph,target_c_lbf_per_mph2,"
        "udds_mpge_unadj,hwfet_mpge_unadj,udds_wh_per_mi_ac,"
        "hwfet_wh_per_mi_ac,source_line\n",
        fp);
  for (size_t i = 0; i < r->n_rows; i++) {
    const aev_validate_row *w = &r->rows[i];
    if (!rereadable(w)) continue;
    const aev_epa_row *e = &w->epa;
    csv_ident(fp, e);
    fprintf(fp, ",%.10g,%.10g,%.10g,%.10g,%.10g", e->rated_hp, e->etw_lb,
            e->a_lbf, e->b_lbf_per_mph, e->c_lbf_per_mph2);
    const double *wh = w->reread_wh_per_mi;
    fprintf(fp, ",%.1f,%.1f,%.1f,%.1f,%d\n", AEV_EPA_WH_PER_GALLON / wh[0],
            AEV_EPA_WH_PER_GALLON / wh[1], wh[0], wh[1], e->line);
  }
  return aev__out_close(&f, 0, err);
}

static aev_status write_plot(const aev_validate_options *o,
                             aev_validate_result *r, aev_error *err) {
  size_t n = r->n_rows;
  double *buf = malloc((n ? n : 1) * 8 * sizeof *buf);
  if (!buf) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  aev_plot_panel p[AEV_VAL_CYCLES];
  aev_plot_series s[AEV_VAL_CYCLES][3];
  double diag[AEV_VAL_CYCLES][2][2];
  char titles[AEV_VAL_CYCLES][160];
  for (int k = 0; k < AEV_VAL_CYCLES; k++) {
    double *mx = buf + (size_t)(4 * k) * n, *py = mx + n, *bx = py + n,
           *by = bx + n;
    size_t m = 0;
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < n; i++) {
      const aev_validate_row *w = &r->rows[i];
      if (!compared(w) || !isfinite(w->predicted[k])) continue;
      mx[m] = w->measured[k];
      py[m] = w->predicted[k];
      bx[m] = w->measured[k];
      by[m] = w->baseline[k];
      lo = fmin(lo, fmin(mx[m], py[m]));
      hi = fmax(hi, fmax(mx[m], py[m]));
      m++;
    }
    if (!m) lo = 0.0, hi = 1.0;
    lo = floor(lo / 20.0) * 20.0;
    hi = ceil(hi / 20.0) * 20.0;
    diag[k][0][0] = lo, diag[k][0][1] = hi;
    diag[k][1][0] = lo, diag[k][1][1] = hi;
    int ns = 0;
    s[k][ns++] = (aev_plot_series){
        diag[k][0], diag[k][1], 2, "measured = predicted", AEV_PLOT_DASHED, 7};
    s[k][ns++] = (aev_plot_series){mx, py, m, "aevsim", AEV_PLOT_POINTS, 0};
    if (o->baseline)
      s[k][ns++] = (aev_plot_series){
          bx, by, m, "constant-efficiency baseline", AEV_PLOT_POINTS, 1};
    snprintf(titles[k], sizeof titles[k],
             "%s: %d clean rows, median |error| %.1f %% (ours)",
             k ? "HWFET" : "UDDS", r->ours[k].n, r->ours[k].median);
    memset(&p[k], 0, sizeof p[k]);
    p[k].kind = AEV_PANEL_XY;
    p[k].title = titles[k];
    p[k].xlabel = "measured AC energy (Wh/mi)";
    p[k].ylabel = "predicted (Wh/mi)";
    p[k].xmin = p[k].ymin = lo;
    p[k].xmax = p[k].ymax = hi;
    p[k].series = s[k];
    p[k].n_series = ns;
  }
  aev_plot_figure f = {"aevsim validate: predicted against measured", p,
                       AEV_VAL_CYCLES, 1000, 1100};
  snprintf(r->plot_path, sizeof r->plot_path, "%s/validation", o->outdir);
  aev_status st = aev_plot_write_both(&f, r->plot_path, err);
  strncat(r->plot_path, ".png", sizeof r->plot_path - strlen(r->plot_path) - 1);
  free(buf);
  return st;
}

/* ---- the run ---- */

const char *const *aev_validate_output_files(void) {
  static const char *const names[] = {"validation.csv", "reread.csv",
                                      "validation.png", "validation.svg", NULL};
  return names;
}

static int same_path(const char *a, const char *b) {
  return !b || strcmp(a, b) == 0;
}

aev_status aev_validate_run(const aev_validate_options *o,
                            aev_validate_result *r, aev_error *err) {
  aev_error local;
  if (!err) err = &local;
  memset(r, 0, sizeof *r);
  if (!o->epa_path || !o->assumptions_path)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "validate: an EPA file and an assumptions file are "
                         "needed");
  aev_vehicle tpl;
  aev_status st = aev_vehicle_load(o->assumptions_path, &tpl, err);
  if (st != AEV_OK) return st;
  if (!tpl.pt.motor.losses.enabled || !(tpl.pt.motor.losses.generic_scale > 0))
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s: <motor> needs <loss_model generic=\"true\">: "
                         "validate scales the generic loss model to each "
                         "car's power",
                         o->assumptions_path);
  if (!tpl.pt.body.coastdown)
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s: <body> needs <road_load>: validate replaces it "
                         "with each car's coast-down coefficients",
                         o->assumptions_path);
  aev_cycle *cycles[AEV_VAL_CYCLES] = {NULL, NULL};
  for (int k = 0; st == AEV_OK && k < AEV_VAL_CYCLES; k++)
    st = aev_cycle_builtin(cycle_names[k], o->dt_s, &cycles[k], err);
  aev_epa_row *epa = NULL, *train = NULL;
  size_t n_epa = 0, n_train = 0;
  int separate = !same_path(o->epa_path, o->train_path);
  if (st == AEV_OK) st = aev_epa_load_keep(o->epa_path, &epa, &n_epa, err);
  if (st == AEV_OK && separate)
    st = aev_epa_load_keep(o->train_path, &train, &n_train, err);
  aev_validate_row *rows = NULL, *trows = NULL;
  double(*dc)[N_POINTS][AEV_VAL_CYCLES] = NULL;
  unsigned char *have = NULL;
  int need_table = o->fit || o->cross_validate;
  int *use = NULL;
  double *scratch = NULL;
  if (st == AEV_OK) {
    rows = calloc(n_epa ? n_epa : 1, sizeof *rows);
    trows = separate ? calloc(n_train ? n_train : 1, sizeof *trows) : rows;
    size_t nt = separate ? n_train : n_epa;
    if (need_table) {
      dc = calloc(nt ? nt : 1, sizeof *dc);
      have = calloc(N_POINTS, sizeof *have);
    }
    use = calloc(nt ? nt : 1, sizeof *use);
    scratch = calloc((n_epa > nt ? n_epa : nt) + 1, sizeof *scratch);
    if (!rows || !trows || (need_table && (!dc || !have)) || !use || !scratch)
      st = aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  }
  /* Rows: wheel energy, data errors, measured figures. */
  for (int pass = 0; st == AEV_OK && pass < 1 + separate; pass++) {
    aev_validate_row *set = pass ? trows : rows;
    const aev_epa_row *src = pass ? train : epa;
    size_t n = pass ? n_train : n_epa;
    for (size_t i = 0; i < n; i++) {
      aev_validate_row *w = &set[i];
      w->epa = src[i];
      make_key(src[i].make, w->make_key, sizeof w->make_key);
      for (int k = 0; k < AEV_VAL_CYCLES; k++)
        w->measured[k] = w->wheel_pos_wh_per_mi[k] = w->wheel_neg_wh_per_mi[k] =
            w->reread_wh_per_mi[k] = NAN;
      w->ratio_measured = NAN;
      if (src[i].refused != AEV_OK) {
        refuse(w, "%s", src[i].refused_why);
        continue;
      }
      if (drive_layout(src[i].drive) == LAYOUT_UNKNOWN) {
        refuse(w,
               "%s:%d: column 'drive': '%s' is not a drive layout (expected "
               "front, rear, 2-wheel, all-wheel or 4-wheel drive, or FWD, "
               "RWD, 2WD, AWD, 4WD)",
               pass ? o->train_path : o->epa_path, src[i].line, src[i].drive);
        continue;
      }
      aev_cycle_wheel_energy e[AEV_VAL_CYCLES];
      for (int k = 0; k < AEV_VAL_CYCLES; k++) {
        e[k] = aev_epa_wheel_energy(&src[i], cycles[k]);
        w->wheel_pos_wh_per_mi[k] = e[k].pos_wh_per_mi;
        w->wheel_neg_wh_per_mi[k] = e[k].neg_wh_per_mi;
        w->predicted[k] = w->error_pct[k] = w->baseline[k] = NAN;
        w->baseline_error_pct[k] = w->cv[k] = w->cv_error_pct[k] = NAN;
        w->baseline_cv[k] = w->baseline_cv_error_pct[k] = NAN;
      }
      int bits = aev_epa_check_reread(&src[i], &e[0], &e[1], w->reason,
                                      sizeof w->reason, w->reread_wh_per_mi);
      w->data_error = bits != 0;
      /* The measured figure: the Wh/mi, or from the MPGe where the list
       * gives only that (the detector judged it so). A row with neither
       * on a cycle is predicted and shown but cannot be compared: a list
       * of cars to predict may give no results at all. */
      const double wh[AEV_VAL_CYCLES] = {src[i].udds_wh_per_mi,
                                         src[i].hwfet_wh_per_mi};
      const double mpge[AEV_VAL_CYCLES] = {src[i].udds_mpge, src[i].hwfet_mpge};
      w->no_result = 0;
      for (int k = 0; k < AEV_VAL_CYCLES; k++) {
        w->measured[k] = isfinite(wh[k]) ? wh[k]
                         : isfinite(mpge[k]) && mpge[k] > 0.0
                             ? AEV_EPA_WH_PER_GALLON / mpge[k]
                             : NAN;
        if (!isfinite(w->measured[k])) w->no_result = 1;
      }
      w->ratio_measured = w->measured[0] / w->measured[1];
      w->ratio_predicted = w->ratio_error_pct = NAN;
    }
  }
  size_t nt = separate ? n_train : n_epa;
  for (size_t i = 0; st == AEV_OK && i < nt; i++)
    use[i] = compared(&trows[i]);
  /* A training row whose car cannot be built or cannot drive a cycle on
   * the assumptions is refused before a fit (ours, the baseline's) uses it.
   * Without a fit these are the predictions of the rows. */
  double(*tdc)[AEV_VAL_CYCLES] =
      st == AEV_OK ? calloc(nt ? nt : 1, sizeof *tdc) : NULL;
  if (st == AEV_OK && !tdc)
    st = aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  for (size_t i = 0; st == AEV_OK && i < nt; i++) {
    if (!use[i]) continue;
    st = drivable(&tpl, cycles, &trows[i],
                  separate ? o->train_path : o->epa_path,
                  tpl.pt.motor.losses.generic_scale,
                  *fitted_regen(&tpl.pt.brakes), tdc[i], err);
    use[i] = compared(&trows[i]);
  }
  if (st == AEV_OK && (o->fit || o->baseline || o->cross_validate))
    st = check_training_rows(o, trows, use, nt, separate, err);
  /* The DC energies of the clean training rows at the lattice points the
   * fits visit. */
  fit_table tab = {&tpl, cycles, trows, dc, have, use, nt, scratch};
  r->loss_scale = tpl.pt.motor.losses.generic_scale;
  r->regen_share = *fitted_regen(&tpl.pt.brakes);
  r->regen_by_share =
      fitted_regen(&tpl.pt.brakes) == &tpl.pt.brakes.regen_share;
  r->charger_efficiency = tpl.charger_efficiency;
  if (st == AEV_OK && o->fit) {
    int g;
    st = fit_ours(&tab, use, &g, err);
    if (st == AEV_OK && g >= 0) {
      r->loss_scale = scale_at(g);
      r->regen_share = regen_at(g);
      r->fitted = 1;
    }
  }
  double x1 = NAN, x2 = NAN;
  if (st == AEV_OK) {
    fit_baseline(trows, use, nt, &x1, &x2);
    r->base_drive_efficiency = 1.0 / x1;
    r->base_regen_efficiency = x2;
  }
  /* Predictions of every row (data errors too: shown, not counted). */
  for (size_t i = 0; st == AEV_OK && i < n_epa; i++) {
    aev_validate_row *w = &rows[i];
    double d[AEV_VAL_CYCLES];
    if (w->input_error) continue;
    if (!separate && !r->fitted && use[i])
      memcpy(d, tdc[i], sizeof d); /* simulated above, at these scalars */
    else
      st = drivable(&tpl, cycles, w, o->epa_path, r->loss_scale, r->regen_share,
                    d, err);
    if (w->input_error) continue;
    for (int k = 0; st == AEV_OK && k < AEV_VAL_CYCLES; k++) {
      w->predicted[k] = d[k] / r->charger_efficiency;
      w->error_pct[k] = pct(w->predicted[k], w->measured[k]);
      w->baseline[k] = baseline_predict(w, k, x1, x2);
      w->baseline_error_pct[k] = pct(w->baseline[k], w->measured[k]);
    }
    if (st == AEV_OK) {
      w->ratio_predicted = w->predicted[0] / w->predicted[1];
      w->ratio_error_pct = pct(w->ratio_predicted, w->ratio_measured);
    }
  }
  /* Leave one make out, on the training rows. */
  if (st == AEV_OK && o->cross_validate) {
    int *keep = calloc(nt ? nt : 1, sizeof *keep);
    int *done = calloc(nt ? nt : 1, sizeof *done);
    if (!keep || !done) st = aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
    for (size_t i = 0; st == AEV_OK && i < nt; i++) {
      if (!use[i] || done[i]) continue;
      const char *mk = trows[i].make_key;
      for (size_t j = 0; j < nt; j++)
        keep[j] = use[j] && strcmp(trows[j].make_key, mk) != 0;
      double b1, b2, charger = r->charger_efficiency;
      int g;
      st = fit_ours(&tab, keep, &g, err);
      if (st != AEV_OK) break;
      fit_baseline(trows, keep, nt, &b1, &b2);
      if (g < 0) continue;
      r->n_makes++;
      for (size_t j = 0; j < nt; j++) {
        if (!use[j] || strcmp(trows[j].make_key, mk) != 0) continue;
        done[j] = 1;
        aev_validate_row *w = &trows[j];
        for (int k = 0; k < AEV_VAL_CYCLES; k++) {
          w->cv[k] = dc[j][g][k] / charger;
          w->cv_error_pct[k] = pct(w->cv[k], w->measured[k]);
          w->baseline_cv[k] = baseline_predict(w, k, b1, b2);
          w->baseline_cv_error_pct[k] = pct(w->baseline_cv[k], w->measured[k]);
        }
      }
    }
    free(keep);
    free(done);
  }
  if (st == AEV_OK) {
    r->rows = rows;
    r->n_rows = n_epa;
    rows = NULL;
    for (size_t i = 0; i < r->n_rows; i++) {
      const aev_validate_row *w = &r->rows[i];
      r->n_clean += compared(w);
      r->n_no_result += !w->data_error && w->no_result;
      r->n_input_errors += w->input_error != 0;
    }
    for (int k = 0; k < AEV_VAL_CYCLES; k++) {
      abs_stats(r->rows, r->n_rows, offsetof(aev_validate_row, error_pct), k,
                &r->ours[k], scratch);
      abs_stats(r->rows, r->n_rows,
                offsetof(aev_validate_row, baseline_error_pct), k,
                &r->baseline[k], scratch);
      abs_stats(trows, nt, offsetof(aev_validate_row, cv_error_pct), k,
                &r->cv[k], scratch);
      abs_stats(trows, nt, offsetof(aev_validate_row, baseline_cv_error_pct), k,
                &r->baseline_cv[k], scratch);
    }
    abs_stats(r->rows, r->n_rows, offsetof(aev_validate_row, ratio_error_pct),
              0, &r->ratio, scratch);
  }
  for (int k = 0; st == AEV_OK && o->cross_validate && k < AEV_VAL_CYCLES; k++)
    st = make_spread(trows, nt, k, o, &r->cv_spread[k], err);
  if (st == AEV_OK && o->outdir) st = aev__make_dirs(o->outdir, err);
  if (st == AEV_OK && o->outdir) {
    /* An earlier run's reread.csv or plot that this run does not write
     * would contradict its validation.csv. Never an input of this run (the
     * CLI refuses those names; a library caller may not), nor a cut path. */
    const char *const *names = aev_validate_output_files();
    for (size_t i = 1; names[i]; i++) {
      char stale[sizeof r->reread_path];
      int len = snprintf(stale, sizeof stale, "%s/%s", o->outdir, names[i]);
      if (len < 0 || (size_t)len >= sizeof stale ||
          aev__same_file(stale, o->epa_path) ||
          aev__same_file(stale, o->train_path) ||
          aev__same_file(stale, o->assumptions_path))
        continue;
      remove(stale);
    }
    st = write_csv(o, r, err);
    if (st == AEV_OK) st = write_reread(o, r, err);
    if (st == AEV_OK && o->plots) st = write_plot(o, r, err);
    r->write_failed = st != AEV_OK;
  }
  if (separate) free(trows);
  free(rows);
  free(dc);
  free(tdc);
  free(have);
  free(use);
  free(scratch);
  aev_epa_free(&epa);
  aev_epa_free(&train);
  for (int k = 0; k < AEV_VAL_CYCLES; k++)
    aev_cycle_free(&cycles[k]);
  if (st != AEV_OK) aev_validate_result_free(r);
  return st;
}
