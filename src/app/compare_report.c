/* compare_report.c - the outputs of aev_compare_run: compare.csv,
 * vehicles-counted.csv, the six figures (PLplot), report.md and a
 * self-contained report.html (the PNGs embedded as data URIs). Every file
 * is written under a temporary name and renamed when whole. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aev/plot.h"
#include "app/compare_impl.h"
#include "io/cycle_impl.h"
#include "io/fsutil.h"

/* How a figure is shown: SI value * scale, in unit, with fmt. */
typedef struct {
  double scale;
  const char *unit, *fmt;
} show;

static const show energy_show[AEV_CMP_ENERGY_FIGURES] = {
    {1.0, "Wh/km", "%.1f"},
    {100.0, "%", "%.1f"},
    {100.0, "% SoC", "%.2f"},
    {1.0, "km", "%.0f"}};
static const show pattern_show[AEV_CMP_PATTERN_FIGURES] = {
    {3.6, "km/h", "%.1f"}, {3.6, "km/h", "%.1f"}, {100.0, "%", "%.1f"},
    {1.0, "1/km", "%.2f"}, {1.0, "m/s²", "%.3f"}, {1.0, "m/s²", "%.3f"},
    {100.0, "%", "%.1f"}};

#define PNG_W 1000
#define PNG_H 600

/* DIR/NAME, written whole or not at all (io/fsutil.h). */
static aev_status out_open_in(aev__out_file *f, const char *dir,
                              const char *name, aev_error *err) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  return aev__out_open(f, path, NULL, err);
}

/* A number as shown, or "-" when undefined. */
static const char *fmt_num(char *buf, size_t size, const show *s, double x) {
  if (!isfinite(x)) return "-";
  snprintf(buf, size, s->fmt, x * s->scale);
  return buf;
}

/* ---- compare.csv and vehicles-counted.csv ---- */

static void csv_num(FILE *fp, double x) {
  if (isfinite(x))
    fprintf(fp, ",%.6g", x);
  else
    fputs(",", fp);
}

static void csv_dist(FILE *fp, const char *figure, const char *unit,
                     const char *source, const aev_compare_dist *d) {
  fprintf(fp, "%s,%s,", figure, unit);
  aev__csv_quoted(fp, source);
  csv_num(fp, d->mean);
  csv_num(fp, d->p10);
  csv_num(fp, d->p50);
  csv_num(fp, d->p90);
  csv_num(fp, d->ci_lo);
  csv_num(fp, d->ci_hi);
  csv_num(fp, d->vehicle_mean);
  fputc('\n', fp);
}

static aev_status write_compare_csv(const cmp_ctx *c, aev_error *err) {
  const aev_compare_result *r = c->r;
  aev__out_file f;
  aev_status st = out_open_in(&f, c->o->outdir, "compare.csv", err);
  if (st != AEV_OK) return st;
  fputs("figure,unit,source,value,p10,p50,p90,ci95_lo,ci95_hi,vehicle_mean\n",
        f.fp);
  const aev_compare_dist none = {NAN, NAN, NAN, NAN, NAN, NAN, NAN};
  for (int k = 0; k < AEV_CMP_ENERGY_FIGURES; k++) {
    const char *name = aev_compare_energy_name(k);
    const char *unit = aev_compare_energy_unit(k);
    for (int j = 0; j < r->n_cycles; j++) {
      aev_compare_dist d = none;
      d.mean = r->cycles[j].energy[k];
      csv_dist(f.fp, name, unit, r->cycles[j].name, &d);
    }
    csv_dist(f.fp, name, unit, "traffic", &r->energy[k]);
    for (int j = 0; j < r->n_cycles; j++) {
      char src[sizeof r->cycles[j].name + 8];
      snprintf(src, sizeof src, "traffic/%s", r->cycles[j].name);
      csv_dist(f.fp, name, "ratio", src, &r->cycles[j].ratio[k]);
    }
  }
  for (int k = 0; k < AEV_CMP_PATTERN_FIGURES; k++) {
    const char *name = aev_compare_pattern_name(k);
    const char *unit = aev_compare_pattern_unit(k);
    for (int j = 0; j < r->n_cycles; j++) {
      aev_compare_dist d = none;
      d.mean = r->cycles[j].pattern[k];
      csv_dist(f.fp, name, unit, r->cycles[j].name, &d);
    }
    csv_dist(f.fp, name, unit, "traffic", &r->pattern[k]);
  }
  return aev__out_close(&f, 0, err);
}

static aev_status write_vehicles_csv(const cmp_ctx *c, aev_error *err) {
  aev__out_file f;
  aev_status st = out_open_in(&f, c->o->outdir, "vehicles-counted.csv", err);
  if (st != AEV_OK) return st;
  fputs("id,counted,reason,distance_m,duration_s,wh_per_km,regen_share,"
        "soc_drop_per_100km,range_km,mean_speed_mps,max_speed_mps,"
        "idle_share,stops_per_km,pke_mps2,rpa_mps2,limited_share\n",
        f.fp);
  for (size_t i = 0; i < c->n_veh; i++) {
    const cmp_vehicle *e = &c->veh[i];
    aev__csv_quoted(f.fp, e->id);
    fprintf(f.fp, ",%d,%s", e->reason == CMP_COUNTED,
            cmp_reason_text(e->reason));
    csv_num(f.fp, e->distance_m);
    csv_num(f.fp, e->duration_s);
    for (int k = 0; k < AEV_CMP_ENERGY_FIGURES; k++)
      csv_num(f.fp, e->energy[k]);
    for (int k = 0; k < AEV_CMP_PATTERN_FIGURES; k++)
      csv_num(f.fp, e->pattern[k]);
    fputc('\n', f.fp);
  }
  return aev__out_close(&f, 0, err);
}

/* ---- the figures ---- */

/* A scaled copy of an array (freed by the caller). */
static double *scaled(const double *x, size_t n, double s) {
  double *y = malloc((n ? n : 1) * sizeof *y);
  if (y)
    for (size_t i = 0; i < n; i++)
      y[i] = x[i] * s;
  return y;
}

typedef struct {
  double *p[64];
  int n;
  int nomem;
} scratch;

static double *keep(scratch *s, double *p) {
  if (!p || s->n == 64) {
    s->nomem = 1;
    free(p);
    return NULL;
  }
  return s->p[s->n++] = p;
}

static void scratch_free(scratch *s) {
  for (int i = 0; i < s->n; i++)
    free(s->p[i]);
  s->n = 0;
}

static aev_plot_panel xy_panel(const char *title, const char *xl,
                               const char *yl) {
  aev_plot_panel p;
  memset(&p, 0, sizeof p);
  p.kind = AEV_PANEL_XY;
  p.title = title;
  p.xlabel = xl;
  p.ylabel = yl;
  return p;
}

static aev_status draw(const cmp_ctx *c, const aev_plot_figure *f,
                       const char *stem, aev_error *err) {
  char path[4096];
  snprintf(path, sizeof path, "%s/plots/%s", c->o->outdir, stem);
  return aev_plot_write_both(f, path, err);
}

static aev_status fig_tracking(const cmp_ctx *c, scratch *s, aev_error *err) {
  const cmp_series *tg = &c->track_target, *ac = &c->track_actual,
                   *er = &c->track_error;
  double *t = keep(s, scaled(tg->x, tg->n, 1.0));
  double *vt = keep(s, scaled(tg->y, tg->n, 3.6));
  double *va = keep(s, scaled(ac->y, ac->n, 3.6));
  double *ve = keep(s, scaled(er->y, er->n, 3.6));
  if (s->nomem) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  aev_plot_series top[2] = {{t, vt, tg->n, "target", AEV_PLOT_DASHED, 0},
                            {t, va, ac->n, "vehicle", AEV_PLOT_LINE, 1}};
  aev_plot_series bottom[1] = {{t, ve, er->n, NULL, AEV_PLOT_LINE, 3}};
  char title[160];
  snprintf(title, sizeof title, "Speed tracking on %.100s (PI driver)",
           c->r->cycles[0].name);
  aev_plot_panel p[2];
  p[0] = xy_panel(title, "time (s)", "speed (km/h)");
  p[0].series = top;
  p[0].n_series = 2;
  p[1] =
      xy_panel("Tracking error (target - vehicle)", "time (s)", "error (km/h)");
  p[1].series = bottom;
  p[1].n_series = 1;
  aev_plot_figure f = {NULL, p, 2, PNG_W, 700};
  return draw(c, &f, "1-speed-tracking", err);
}

static aev_status fig_soc_distance(const cmp_ctx *c, scratch *s,
                                   aev_error *err) {
  const cmp_series *a = &c->soc_dist_regen, *b = &c->soc_dist_noregen;
  double *ya = keep(s, scaled(a->y, a->n, 100.0));
  double *yb = keep(s, scaled(b->y, b->n, 100.0));
  if (s->nomem) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  char la[96], lb[96], title[160];
  snprintf(la, sizeof la, "with regen (%.0f km)", c->r->range_regen_km);
  snprintf(lb, sizeof lb, "without regen (%.0f km)", c->r->range_noregen_km);
  aev_plot_series ser[2] = {{a->x, ya, a->n, la, AEV_PLOT_LINE, 1},
                            {b->x, yb, b->n, lb, AEV_PLOT_DASHED, 0}};
  snprintf(title, sizeof title,
           "SoC over distance, %.100s repeated down to the SoC floor",
           c->r->cycles[0].name);
  aev_plot_panel p = xy_panel(title, "distance (km)", "state of charge (%)");
  p.series = ser;
  p.n_series = 2;
  aev_plot_figure f = {NULL, &p, 1, PNG_W, PNG_H};
  return draw(c, &f, "2-soc-distance", err);
}

static int cmp_wh(const void *a, const void *b) {
  const cmp_vehicle *x = *(const cmp_vehicle *const *)a;
  const cmp_vehicle *y = *(const cmp_vehicle *const *)b;
  double u = x->energy[AEV_CMP_WH_PER_KM], v = y->energy[AEV_CMP_WH_PER_KM];
  return (u > v) - (u < v);
}

/* The counted vehicles, ascending in Wh/km (caller frees). */
static const cmp_vehicle **counted_sorted(const cmp_ctx *c, size_t *n) {
  const cmp_vehicle **v = malloc((c->n_veh ? c->n_veh : 1) * sizeof *v);
  *n = 0;
  if (!v) return NULL;
  for (size_t i = 0; i < c->n_veh; i++)
    if (c->veh[i].reason == CMP_COUNTED) v[(*n)++] = &c->veh[i];
  qsort(v, *n, sizeof *v, cmp_wh);
  return v;
}

#define MAX_SAMPLE 7 /* + the cycle: the eight colours of the palette */

static aev_status fig_soc_time(const cmp_ctx *c, scratch *s, aev_error *err) {
  size_t n;
  const cmp_vehicle **v = counted_sorted(c, &n);
  if (!v) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  aev_plot_series ser[MAX_SAMPLE + 1];
  char labels[MAX_SAMPLE + 1][96];
  int ns = 0;
  const cmp_series *cs = &c->cycle_soc;
  snprintf(labels[0], sizeof labels[0], "%.80s (cycle)", c->r->cycles[0].name);
  double *y0 = keep(s, scaled(cs->y, cs->n, 100.0));
  ser[ns++] = (aev_plot_series){cs->x, y0, cs->n, labels[0], AEV_PLOT_LINE, 0};
  int want = c->o->soc_sample < MAX_SAMPLE ? c->o->soc_sample : MAX_SAMPLE;
  if ((size_t)want > n) want = (int)n;
  for (int i = 0; i < want; i++) {
    /* evenly spread over the Wh/km ranks, from the lowest to the highest */
    size_t k =
        want > 1 ? (size_t)((double)i * (double)(n - 1) / (want - 1)) : n / 2;
    const cmp_vehicle *e = v[k];
    snprintf(labels[ns], sizeof labels[ns], "%.24s (%.0f Wh/km)", e->id,
             e->energy[AEV_CMP_WH_PER_KM]);
    double *y = keep(s, scaled(e->soc.y, e->soc.n, 100.0));
    ser[ns] =
        (aev_plot_series){e->soc.x, y, e->soc.n, labels[ns], AEV_PLOT_LINE, ns};
    ns++;
  }
  free(v);
  if (s->nomem) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  aev_plot_panel p =
      xy_panel("SoC over time: the cycle and SUMO vehicles (spread over Wh/km)",
               "time since departure (s)", "state of charge (%)");
  p.series = ser;
  p.n_series = ns;
  aev_plot_figure f = {NULL, &p, 1, PNG_W, PNG_H};
  return draw(c, &f, "3-soc-time", err);
}

#define HIST_BINS 30

static aev_status fig_histogram(const cmp_ctx *c, scratch *s, aev_error *err) {
  size_t n;
  const cmp_vehicle **v = counted_sorted(c, &n);
  if (!v) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  double *edges = keep(s, malloc((HIST_BINS + 1) * sizeof *edges));
  double *counts = keep(s, calloc(HIST_BINS, sizeof *counts));
  if (s->nomem) {
    free(v);
    return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  }
  /* From the 1st to the 99th percentile, so that a few extreme short
   * trips do not squeeze the bars; the rest go to the edge bins. */
  double *w = keep(s, malloc((n ? n : 1) * sizeof *w));
  if (!w) {
    free(v);
    return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  }
  for (size_t i = 0; i < n; i++)
    w[i] = v[i]->energy[AEV_CMP_WH_PER_KM];
  free(v);
  double lo = n ? aev_quantile_sorted(w, n, 0.01) : 0.0;
  double hi = n ? aev_quantile_sorted(w, n, 0.99) : 1.0;
  for (int j = 0; j < c->r->n_cycles; j++) {
    double x = c->r->cycles[j].energy[AEV_CMP_WH_PER_KM];
    if (x < lo) lo = x;
    if (x > hi) hi = x;
  }
  lo = floor(lo / 10.0) * 10.0;
  hi = ceil(hi / 10.0) * 10.0;
  if (hi <= lo) hi = lo + 10.0;
  for (int b = 0; b <= HIST_BINS; b++)
    edges[b] = lo + (hi - lo) * b / HIST_BINS;
  for (size_t i = 0; i < n; i++) {
    int b = (int)((w[i] - lo) / (hi - lo) * HIST_BINS);
    counts[b < 0 ? 0 : (b >= HIST_BINS ? HIST_BINS - 1 : b)] += 1.0;
  }
  aev_plot_vline vl[AEV_COMPARE_MAX_CYCLES + 1];
  char labels[AEV_COMPARE_MAX_CYCLES + 1][96];
  int nv = 0;
  for (int j = 0; j < c->r->n_cycles; j++, nv++) {
    snprintf(labels[nv], sizeof labels[nv], "%.60s %.0f", c->r->cycles[j].name,
             c->r->cycles[j].energy[AEV_CMP_WH_PER_KM]);
    vl[nv] = (aev_plot_vline){c->r->cycles[j].energy[AEV_CMP_WH_PER_KM],
                              labels[nv], j + 1};
  }
  snprintf(labels[nv], sizeof labels[nv], "traffic mean %.0f",
           c->r->energy[AEV_CMP_WH_PER_KM].mean);
  vl[nv] = (aev_plot_vline){c->r->energy[AEV_CMP_WH_PER_KM].mean, labels[nv],
                            c->r->n_cycles + 1};
  nv++;
  char title[160];
  snprintf(title, sizeof title,
           "Energy per km over %ld SUMO vehicles (trips >= %.1f km)",
           c->r->counted, c->o->min_trip_m / 1000.0);
  aev_plot_panel p;
  memset(&p, 0, sizeof p);
  p.kind = AEV_PANEL_HIST;
  p.title = title;
  p.xlabel = "battery net energy per km (Wh/km)";
  p.ylabel = "vehicles";
  p.edges = edges;
  p.counts = counts;
  p.n_bins = HIST_BINS;
  p.vlines = vl;
  p.n_vlines = nv;
  aev_plot_figure f = {NULL, &p, 1, PNG_W, PNG_H};
  return draw(c, &f, "4-wh-per-km-histogram", err);
}

static double *density_share(const cmp_density *d) {
  size_t n = CMP_DENS_NV * CMP_DENS_NA;
  double *v = malloc(n * sizeof *v);
  if (v)
    for (size_t i = 0; i < n; i++)
      v[i] = d->total_s > 0.0 ? 100.0 * d->cell_s[i] / d->total_s : 0.0;
  return v;
}

static aev_status fig_density(const cmp_ctx *c, scratch *s, aev_error *err) {
  double *a = keep(s, density_share(&c->cycle_density));
  double *b = keep(s, density_share(&c->traffic_density));
  if (s->nomem) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  char t1[160], t2[160];
  snprintf(t1, sizeof t1, "%.120s (vehicle on the cycle)",
           c->r->cycles[0].name);
  snprintf(t2, sizeof t2, "SUMO traffic (%ld vehicles)", c->r->counted);
  aev_plot_panel p[2];
  for (int i = 0; i < 2; i++) {
    memset(&p[i], 0, sizeof p[i]);
    p[i].kind = AEV_PANEL_DENSITY;
    p[i].title = i ? t2 : t1;
    p[i].xlabel = "speed (km/h)";
    p[i].ylabel = "acceleration (m/s²)";
    p[i].xmin = CMP_DENS_VMIN * 3.6;
    p[i].xmax = CMP_DENS_VMAX * 3.6;
    p[i].ymin = CMP_DENS_AMIN;
    p[i].ymax = CMP_DENS_AMAX;
    p[i].values = i ? b : a;
    p[i].nx = CMP_DENS_NV;
    p[i].ny = CMP_DENS_NA;
    p[i].zlabel = "% of time";
  }
  aev_plot_figure f = {"Speed x acceleration: share of moving time", p, 2,
                       PNG_W, 900};
  return draw(c, &f, "5-speed-accel-density", err);
}

static aev_status fig_full_throttle(const cmp_ctx *c, scratch *s,
                                    aev_error *err) {
  const cmp_series *a = &c->accel_run, *t = &c->top_run;
  double *ya = keep(s, scaled(a->y, a->n, 3.6));
  double *yt = keep(s, scaled(t->y, t->n, 3.6));
  if (s->nomem) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
  aev_plot_series sa[1] = {{a->x, ya, a->n, NULL, AEV_PLOT_LINE, 1}};
  aev_plot_series st[1] = {{t->x, yt, t->n, NULL, AEV_PLOT_LINE, 2}};
  aev_plot_panel p[2];
  p[0] = xy_panel("Full-throttle acceleration from standstill to 100 km/h",
                  "time (s)", "speed (km/h)");
  p[0].series = sa;
  p[0].n_series = 1;
  p[1] = xy_panel("Full throttle to top speed", "time (s)", "speed (km/h)");
  p[1].series = st;
  p[1].n_series = 1;
  aev_plot_figure f = {NULL, p, 2, PNG_W, 700};
  return draw(c, &f, "6-full-throttle", err);
}

static const char *const fig_stems[] = {
    "1-speed-tracking",      "2-soc-distance",        "3-soc-time",
    "4-wh-per-km-histogram", "5-speed-accel-density", "6-full-throttle"};
static const char *const fig_captions[] = {
    "Speed tracking on the cycle: target and vehicle speed, and the error "
    "(the paper's Fig. 7).",
    "SoC over distance for the cycle repeated down to the SoC floor, with "
    "and without regenerative braking (Figs. 8-9).",
    "SoC over time for the cycle and for SUMO vehicles spread over the "
    "Wh/km distribution (Fig. 11, traffic added).",
    "Energy per km over the counted SUMO vehicles, with each standard cycle "
    "and the traffic mean marked.",
    "Share of moving time (standing excluded: see the idle share) in each "
    "speed x acceleration cell, cycle against traffic.",
    "Full-throttle acceleration and top-speed runs (Figs. 10 and 12)."};
#define N_FIGS 6

const char *const *aev_compare_output_files(void) {
  static const char *const files[] = {"report.md",
                                      "report.html",
                                      "compare.csv",
                                      "vehicles-counted.csv",
                                      "representative-cycle.csv",
                                      "sumo/run.json",
                                      "sumo/soc-trace.csv",
                                      "sumo/battery.xml",
                                      "sumo/vehicles.csv",
                                      "sumo/strandings.csv",
                                      NULL};
  return files;
}

void cmp_clear_outputs(const char *outdir) {
  const char *const *files = aev_compare_output_files();
  char path[4096];
  for (size_t i = 0; files[i]; i++) {
    snprintf(path, sizeof path, "%s/%s", outdir, files[i]);
    remove(path);
  }
  for (int i = 0; i < N_FIGS; i++) {
    snprintf(path, sizeof path, "%s/plots/%s.png", outdir, fig_stems[i]);
    remove(path);
    snprintf(path, sizeof path, "%s/plots/%s.svg", outdir, fig_stems[i]);
    remove(path);
  }
  char dir[4096];
  snprintf(dir, sizeof dir, "%s/cycles", outdir);
  aev__cycle_remove_saved(dir);
}

static aev_status write_figures(const cmp_ctx *c, aev_error *err) {
  char dir[4096];
  snprintf(dir, sizeof dir, "%s/plots", c->o->outdir);
  aev_status st = aev__make_dirs(dir, err);
  scratch s;
  memset(&s, 0, sizeof s);
  if (st == AEV_OK) st = fig_tracking(c, &s, err);
  if (st == AEV_OK) st = fig_soc_distance(c, &s, err);
  if (st == AEV_OK && c->r->counted > 0) st = fig_soc_time(c, &s, err);
  if (st == AEV_OK && c->r->counted > 0) st = fig_histogram(c, &s, err);
  if (st == AEV_OK) st = fig_density(c, &s, err);
  if (st == AEV_OK) st = fig_full_throttle(c, &s, err);
  scratch_free(&s);
  return st;
}

/* ---- report.md and report.html ---- */

typedef struct {
  FILE *fp;
  int html;
} doc;

static void put_esc(doc *d, const char *s) {
  if (!d->html) {
    fputs(s, d->fp);
    return;
  }
  for (; *s; s++) {
    switch (*s) {
    case '<':
      fputs("&lt;", d->fp);
      break;
    case '>':
      fputs("&gt;", d->fp);
      break;
    case '&':
      fputs("&amp;", d->fp);
      break;
    case '"':
      fputs("&quot;", d->fp);
      break;
    default:
      fputc(*s, d->fp);
    }
  }
}

static void heading(doc *d, int level, const char *text) {
  if (d->html) {
    fprintf(d->fp, "<h%d>", level);
    put_esc(d, text);
    fprintf(d->fp, "</h%d>\n", level);
  } else {
    fprintf(d->fp, "\n%.*s %s\n\n", level, "####", text);
  }
}

static void para(doc *d, const char *fmt, ...) {
  char buf[2048];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (d->html) fputs("<p>", d->fp);
  put_esc(d, buf);
  fputs(d->html ? "</p>\n" : "\n\n", d->fp);
}

/* A table: begin with the header cells, then rows, then end. */
static void table_row(doc *d, int header, const char *const *cells, int n) {
  if (d->html) {
    fputs("<tr>", d->fp);
    for (int i = 0; i < n; i++) {
      fputs(header ? "<th>" : "<td>", d->fp);
      put_esc(d, cells[i]);
      fputs(header ? "</th>" : "</td>", d->fp);
    }
    fputs("</tr>\n", d->fp);
    return;
  }
  fputs("|", d->fp);
  for (int i = 0; i < n; i++)
    fprintf(d->fp, " %s |", cells[i]);
  fputs("\n", d->fp);
  if (header) {
    fputs("|", d->fp);
    for (int i = 0; i < n; i++)
      fputs(i ? "---:|" : "---|", d->fp);
    fputs("\n", d->fp);
  }
}

static void table_begin(doc *d) {
  if (d->html) fputs("<table>\n", d->fp);
}
static void table_end(doc *d) {
  fputs(d->html ? "</table>\n" : "\n", d->fp);
}

#define MAX_COLS (AEV_COMPARE_MAX_CYCLES + 3)
#define CELL (AEV_COMPARE_NAME_SIZE + 64) /* a cycle's name and a caption */

static void dist_cell(char *buf, size_t size, const show *s,
                      const aev_compare_dist *q) {
  char a[32], b[32], m[32];
  if (!isfinite(q->mean)) {
    snprintf(buf, size, "-");
    return;
  }
  char u[32];
  snprintf(buf, size, "%s (vehicle mean %s; p10-p90 %s to %s)",
           fmt_num(m, sizeof m, s, q->mean),
           fmt_num(u, sizeof u, s, q->vehicle_mean),
           fmt_num(a, sizeof a, s, q->p10), fmt_num(b, sizeof b, s, q->p90));
}

static void energy_table(doc *d, const aev_compare_result *r) {
  char cells[MAX_COLS][CELL];
  const char *ptr[MAX_COLS];
  int n = 0;
  for (int i = 0; i < MAX_COLS; i++)
    ptr[i] = cells[i];
  snprintf(cells[n++], CELL, "figure");
  for (int j = 0; j < r->n_cycles; j++)
    snprintf(cells[n++], CELL, "%s", r->cycles[j].name);
  snprintf(cells[n++], CELL, "traffic: aggregate (over vehicles)");
  table_begin(d);
  table_row(d, 1, ptr, n);
  for (int k = 0; k < AEV_CMP_ENERGY_FIGURES; k++) {
    const show *s = &energy_show[k];
    n = 0;
    snprintf(cells[n++], CELL, "%s (%s)", aev_compare_energy_name(k), s->unit);
    for (int j = 0; j < r->n_cycles; j++) {
      char tmp[32];
      snprintf(cells[n++], CELL, "%s",
               fmt_num(tmp, sizeof tmp, s, r->cycles[j].energy[k]));
    }
    dist_cell(cells[n++], CELL, s, &r->energy[k]);
    table_row(d, 0, ptr, n);
  }
  table_end(d);
}

static void ratio_table(doc *d, const aev_compare_result *r) {
  char cells[MAX_COLS][CELL];
  const char *ptr[MAX_COLS];
  int n = 0;
  for (int i = 0; i < MAX_COLS; i++)
    ptr[i] = cells[i];
  snprintf(cells[n++], CELL, "traffic / cycle");
  for (int j = 0; j < r->n_cycles; j++)
    snprintf(cells[n++], CELL, "%s: ratio [95 %% CI] (p10-p90)",
             r->cycles[j].name);
  table_begin(d);
  table_row(d, 1, ptr, n);
  for (int k = 0; k < AEV_CMP_ENERGY_FIGURES; k++) {
    n = 0;
    snprintf(cells[n++], CELL, "%s", aev_compare_energy_name(k));
    for (int j = 0; j < r->n_cycles; j++) {
      const aev_compare_dist *q = &r->cycles[j].ratio[k];
      if (isfinite(q->mean) && isfinite(q->ci_lo) && isfinite(q->ci_hi))
        snprintf(cells[n++], CELL, "%.3f [%.3f, %.3f] (%.2f-%.2f)", q->mean,
                 q->ci_lo, q->ci_hi, q->p10, q->p90);
      else if (isfinite(q->mean)) /* --bootstrap 0: no interval */
        snprintf(cells[n++], CELL, "%.3f [-] (%.2f-%.2f)", q->mean, q->p10,
                 q->p90);
      else
        snprintf(cells[n++], CELL, "-");
    }
    table_row(d, 0, ptr, n);
  }
  table_end(d);
}

static void pattern_table(doc *d, const aev_compare_result *r) {
  char cells[MAX_COLS][CELL];
  const char *ptr[MAX_COLS];
  int n = 0;
  for (int i = 0; i < MAX_COLS; i++)
    ptr[i] = cells[i];
  snprintf(cells[n++], CELL, "statistic");
  for (int j = 0; j < r->n_cycles; j++)
    snprintf(cells[n++], CELL, "%s", r->cycles[j].name);
  snprintf(cells[n++], CELL, "traffic: aggregate (over vehicles)");
  table_begin(d);
  table_row(d, 1, ptr, n);
  for (int k = 0; k < AEV_CMP_PATTERN_FIGURES; k++) {
    const show *s = &pattern_show[k];
    n = 0;
    snprintf(cells[n++], CELL, "%s (%s)", aev_compare_pattern_name(k), s->unit);
    for (int j = 0; j < r->n_cycles; j++) {
      char tmp[32];
      snprintf(cells[n++], CELL, "%s",
               fmt_num(tmp, sizeof tmp, s, r->cycles[j].pattern[k]));
    }
    dist_cell(cells[n++], CELL, s, &r->pattern[k]);
    table_row(d, 0, ptr, n);
  }
  table_end(d);
}

static const char b64[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/* The PNG as a data URI; 0 when it could not be read. */
static int embed_png(FILE *out, const char *path) {
  FILE *in = fopen(path, "rb");
  if (!in) return 0;
  fputs("data:image/png;base64,", out);
  unsigned char buf[3 * 1024];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, in)) > 0) {
    for (size_t i = 0; i < n; i += 3) {
      unsigned v = (unsigned)buf[i] << 16;
      if (i + 1 < n) v |= (unsigned)buf[i + 1] << 8;
      if (i + 2 < n) v |= buf[i + 2];
      fputc(b64[(v >> 18) & 63], out);
      fputc(b64[(v >> 12) & 63], out);
      fputc(i + 1 < n ? b64[(v >> 6) & 63] : '=', out);
      fputc(i + 2 < n ? b64[v & 63] : '=', out);
    }
  }
  fclose(in);
  return 1;
}

static void figures_section(doc *d, const cmp_ctx *c) {
  heading(d, 2, "Figures");
  for (int i = 0; i < N_FIGS; i++) {
    if ((i == 2 || i == 3) && c->r->counted == 0) continue;
    if (d->html) {
      char path[4096];
      snprintf(path, sizeof path, "%s/plots/%s.png", c->o->outdir,
               fig_stems[i]);
      fputs("<figure><img alt=\"", d->fp);
      put_esc(d, fig_stems[i]);
      fputs("\" src=\"", d->fp);
      if (!embed_png(d->fp, path)) fprintf(d->fp, "plots/%s.png", fig_stems[i]);
      fputs("\"><figcaption>", d->fp);
      put_esc(d, fig_captions[i]);
      fprintf(d->fp,
              " (<a href=\"plots/%s.svg\">SVG</a>)</figcaption></figure>\n",
              fig_stems[i]);
    } else {
      fprintf(d->fp, "![%s](plots/%s.png)\n\n%s ([SVG](plots/%s.svg))\n\n",
              fig_stems[i], fig_stems[i], fig_captions[i], fig_stems[i]);
    }
  }
}

static void write_doc(doc *d, const cmp_ctx *c) {
  static const show km_show = {1.0, "km", "%.1f"};
  char rr[32], rn[32];
  const aev_compare_result *r = c->r;
  const aev_compare_options *o = c->o;
  if (d->html)
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
          "<title>aevsim compare</title><style>body{font-family:sans-serif;"
          "max-width:1100px;margin:2em auto;color:#111;background:#fff}"
          "table{border-collapse:collapse;margin:1em 0}td,th{border:1px "
          "solid #bbb;padding:4px 8px;text-align:right}td:first-child,"
          "th:first-child{text-align:left}img{max-width:100%}figure{margin:"
          "2em 0}</style></head><body>\n",
          d->fp);
  heading(d, 1, "aevsim compare: standard cycles against simulated traffic");
  para(d,
       "Vehicle %s (%s). Cycles run with the vehicle's PI driver at %.2f s. "
       "Scenario %s with the %s backend: %ld vehicles departed, %ld equipped, "
       "%.0f s simulated%s.",
       c->vehicle.id, o->vehicle, o->cycle_dt_s,
       o->sumo.sumocfg ? o->sumo.sumocfg : "(a running SUMO)", r->sumo.backend,
       r->sumo.vehicles_seen, r->equipped, r->sumo.time_s,
       r->sumo.completed ? "" : " (INCOMPLETE)");
  heading(d, 2, "Energy");
  energy_table(d, r);
  para(d,
       "Traffic aggregates are ratios of sums over the counted vehicles "
       "(net energy over distance, regen in over energy out, SoC drop over "
       "distance); the projected range is the SoC window over the SoC drop "
       "per km. For the paper's range experiment the first cycle was also "
       "driven from the initial SoC to the floor: %s km with regen, %s km "
       "without (- where the floor was not reached in 1000 repeats).",
       fmt_num(rr, sizeof rr, &km_show, r->range_regen_km),
       fmt_num(rn, sizeof rn, &km_show, r->range_noregen_km));
  heading(d, 2, "How wrong is each cycle for this traffic");
  ratio_table(d, r);
  para(d,
       "Ratio = traffic aggregate / cycle figure. The 95 %% interval is a "
       "bootstrap over the vehicles (%d resamples, seed %llu): the "
       "uncertainty of the aggregate. p10-p90 is the spread of the single "
       "vehicles' own figures over the cycle's.",
       o->bootstrap, (unsigned long long)o->seed);
  heading(d, 2, "Driving patterns");
  pattern_table(d, r);
  para(d, "Definitions in docs/model.md (driving-pattern statistics): idle = "
          "both ends of a step below 0.1 m/s; PKE = sum of positive v^2 "
          "increments over distance; RPA = sum of v a dt over steps with a > "
          "0.1 m/s^2, over distance. For the cycles they are of the speed the "
          "vehicle drove; for traffic, of the speed SUMO realised.");
  heading(d, 2, "Which vehicles are counted");
  para(d,
       "%ld of %ld equipped vehicles counted. Not counted: %ld trips shorter "
       "than %.2f km (per-km figures of short trips are dominated by their "
       "start and stop), %ld still driving at the end, %ld teleported by "
       "SUMO, %ld removed by SUMO before their destination, %ld stranded at "
       "the SoC floor, %ld equipped with another vehicle file. Every vehicle "
       "and its reason: vehicles-counted.csv.",
       r->counted, r->equipped, r->excluded_short, o->min_trip_m / 1000.0,
       r->excluded_running, r->excluded_teleported, r->excluded_removed,
       r->excluded_stranded, r->excluded_other_vehicle);
  if (r->counted > 0)
    para(d,
         "Trip ends: a cycle runs from rest to rest. Of the counted trips, "
         "%ld start and %ld end above %g m/s (SUMO's speed at their first "
         "and last step). The kinetic energy they carry in at the start is "
         "%.1f %% of their net battery energy (a launch no powertrain paid "
         "for), and out at the end %.1f %% (never braked, so regen returns "
         "none of it).",
         r->trips_start_moving, r->trips_end_moving, AEV_COUPLE_MOVING_MPS,
         100.0 * r->start_kinetic_share, 100.0 * r->end_kinetic_share);
  if (r->representative_id[0])
    para(d,
         "Representative vehicle: %s, %.1f Wh/km, the closest to the median "
         "(%.1f Wh/km). Its speed history is representative-cycle.csv; run it "
         "again like a standard cycle with: aevsim cycle --vehicle %s "
         "--cycle %s/representative-cycle.csv --dt %g --driver exact",
         r->representative_id, r->representative_wh_per_km,
         r->energy[AEV_CMP_WH_PER_KM].p50, o->vehicle, o->outdir, r->sumo_dt_s);
  if (o->plots) figures_section(d, c);
  if (d->html) fputs("</body></html>\n", d->fp);
}

aev_status cmp_write_outputs(cmp_ctx *c, aev_error *err) {
  aev_status st = write_compare_csv(c, err);
  if (st == AEV_OK) st = write_vehicles_csv(c, err);
  if (st == AEV_OK && c->o->plots) {
    st = write_figures(c, err);
    c->r->plots_written = st == AEV_OK;
  }
  for (int html = 0; st == AEV_OK && html <= 1; html++) {
    aev__out_file f;
    st = out_open_in(&f, c->o->outdir, html ? "report.html" : "report.md", err);
    if (st != AEV_OK) break;
    doc d = {f.fp, html};
    write_doc(&d, c);
    st = aev__out_close(&f, 0, err);
    if (st == AEV_OK && html)
      snprintf(c->r->report_path, sizeof c->r->report_path, "%s", f.path);
  }
  return st;
}
