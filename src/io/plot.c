/* plot.c - figures for the reports, drawn with PLplot (aev/plot.h).
 *
 * Each figure gets a fresh PLplot stream (plmkstrm ... plend1), so figures
 * written one after another share nothing. PLplot calls exit() on some
 * failures (a file it cannot open, an unknown device), so everything it could
 * trip on is checked here first: the arguments, that the device exists and
 * that the file can be written. Its recoverable errors go to a buffer
 * (plsError) and come back as AEV_ERR_IO.
 *
 * The layout is computed in millimetres of the PLplot page (72 dpi for the
 * cairo devices) in units of the character height, so text keeps its size
 * in pixels whatever the figure's size. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <plplot.h>

#include "aev/plot.h"

#define PLOT_MAX_PANELS 8
#define PLOT_MIN_PX 100
#define PLOT_MAX_PX 10000
#define PLOT_TEXT_MAX 512
/* Character height in mm of the page: digits 12 px tall at 72 dpi. PLplot's
 * default grows with the page, this stays put. */
#define PLOT_CHAR_MM 4.2
/* Text widths in character heights, measured for the cairo sans font. */
#define PLOT_DIGIT_W 0.85
#define PLOT_LETTER_W 0.75
/* Auto ranges get this share of the data span on each side. */
#define PLOT_MARGIN 0.04
/* Lines are drawn in pieces of at most this many points (PLINT counts). */
#define PLOT_CHUNK 65536
#define PLOT_MAX_LEGEND 64

/* Colour map 0: background, text and axes, grid, the white of bar edges and
 * (translucent) behind marker labels, then the series palette. */
enum {
  COL_BG = 0,
  COL_FG = 1,
  COL_GRID = 2,
  COL_BAR_EDGE = 3,
  COL_LABEL_BG = 4,
  COL_SERIES = 5,
  N_PALETTE = 8,
  N_COLORS = COL_SERIES + N_PALETTE
};

/* Distinct on white: Tableau 10 without its grey (the grid's) and olive
 * (close to the green). */
static const PLINT palette[N_PALETTE][3] = {
    {31, 119, 180},  {255, 127, 14}, {44, 160, 44},   {214, 39, 40},
    {148, 103, 189}, {140, 86, 75},  {227, 119, 194}, {23, 190, 207}};

typedef struct {
  double lo, hi;
} plot_range;

/* Where everything goes, in mm of the page; ch is the character height. */
typedef struct {
  double page_w, page_h, ch, scale;
  double left, right; /* margins shared by all panels */
  double ylabel_disp; /* y-label distance from the box, in ch */
  double top;         /* space above the first panel (figure title) */
  double box_h;       /* height of every panel's box */
  double band_above[PLOT_MAX_PANELS], band_below[PLOT_MAX_PANELS];
} plot_layout;

/* Per panel: the ranges and ticks drawn. */
typedef struct {
  plot_range x, y;
  double xstep, ystep;
  int xdec, ydec;
  double zlo, zhi; /* density: the colour scale */
  double zstep;
  int zdec;
} plot_axes;

/* ---- small helpers ---- */

static int fin(double v) {
  return isfinite(v);
}

static int range_given(double lo, double hi) {
  return fin(lo) && fin(hi) && lo < hi;
}

/* PLplot reads '#' as an escape: double it; never cut a UTF-8 sequence. */
static const char *plot_text(const char *s, char *buf, size_t size) {
  size_t n = 0;
  if (!s) s = "";
  for (const char *p = s; *p; p++) {
    size_t need = *p == '#' ? 2 : 1;
    if (n + need >= size) {
      /* Cut inside a character: drop its first bytes too. */
      if (((unsigned char)*p & 0xC0) == 0x80) {
        while (n > 0 && ((unsigned char)buf[n - 1] & 0xC0) == 0x80)
          n--;
        if (n > 0) n--;
      }
      break;
    }
    buf[n++] = *p;
    if (*p == '#') buf[n++] = '#';
  }
  buf[n] = '\0';
  return buf;
}

/* Display width of s in character heights (UTF-8 characters counted once). */
static double text_width_ch(const char *s) {
  double w = 0.0;
  if (!s) return 0.0;
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    if ((*p & 0xC0) == 0x80) continue;
    if (*p >= '0' && *p <= '9')
      w += PLOT_DIGIT_W;
    else if (*p == 'M' || *p == 'W' || *p == 'm' || *p == 'w')
      w += 1.1;
    else if (*p == ' ' || *p == '.' || *p == ',' || *p == 'i' || *p == 'l')
      w += 0.4;
    else
      w += PLOT_LETTER_W;
  }
  return w;
}

static int has_text(const char *s) {
  return s && s[0];
}

static plot_range widen(plot_range r, int margin) {
  if (!(r.lo < r.hi)) { /* one value: make room around it */
    double d = r.lo != 0.0 ? 0.1 * fabs(r.lo) : 1.0;
    r.lo -= d;
    r.hi += d;
  } else if (margin) {
    double d = PLOT_MARGIN * (r.hi - r.lo);
    r.lo -= d;
    r.hi += d;
  }
  return r;
}

/* A 1-2-2.5-5 step giving about target intervals over span. */
static double nice_step(double span, int target) {
  double raw = span / target;
  double mag = pow(10.0, floor(log10(raw)));
  double f = raw / mag;
  double nice = f < 1.5    ? 1.0
                : f < 2.25 ? 2.0
                : f < 3.5  ? 2.5
                : f < 7.5  ? 5.0
                           : 10.0;
  return nice * mag;
}

/* The decimals that print every multiple of step exactly. */
static int step_decimals(double step) {
  for (int d = 0; d < 8; d++) {
    double s = step * pow(10.0, d);
    if (fabs(s - round(s)) < 1e-6 * s) return d;
  }
  return 8;
}

/* Widest tick label, in character heights. */
static double ticks_width_ch(plot_range r, double step, int dec) {
  double w = 0.0;
  char buf[64];
  double first = ceil(r.lo / step - 1e-9) * step;
  for (int i = 0; i < 64; i++) {
    double v = first + i * step;
    if (v > r.hi + 1e-9 * step) break;
    if (fabs(v) < 1e-12 * step) v = 0.0;
    snprintf(buf, sizeof buf, "%.*f", dec, v);
    double t = text_width_ch(buf);
    if (t > w) w = t;
  }
  return w;
}

/* ---- validation ---- */

static aev_status check_series(const aev_plot_series *s, int panel, int i,
                               size_t *finite, aev_error *err) {
  if (s->n > 0 && (!s->x || !s->y))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "plot: panel %d series %d: %zu points but no x or y "
                         "array",
                         panel + 1, i + 1, s->n);
  if (s->style < AEV_PLOT_LINE || s->style > AEV_PLOT_POINTS)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "plot: panel %d series %d: unknown style %d",
                         panel + 1, i + 1, (int)s->style);
  for (size_t k = 0; k < s->n; k++)
    if (fin(s->x[k]) && fin(s->y[k])) (*finite)++;
  return AEV_OK;
}

static aev_status check_panel(const aev_plot_panel *p, int i, aev_error *err) {
  const char *title = has_text(p->title) ? p->title : "untitled";
  if (p->n_vlines < 0 || (p->n_vlines > 0 && !p->vlines))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "plot: panel %d (%s): %d vertical lines but no array",
                         i + 1, title, p->n_vlines);
  switch (p->kind) {
  case AEV_PANEL_XY: {
    size_t finite = 0;
    if (p->n_series <= 0 || !p->series)
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "plot: panel %d (%s): no series to draw", i + 1,
                           title);
    for (int k = 0; k < p->n_series; k++) {
      aev_status st = check_series(&p->series[k], i, k, &finite, err);
      if (st != AEV_OK) return st;
    }
    if (finite == 0)
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "plot: panel %d (%s): no finite data points", i + 1,
                           title);
    /* Values whose span overflows a double (1e308 and -1e308) leave no
     * axis to draw on. */
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int k = 0; k < p->n_series; k++)
      for (size_t j = 0; j < p->series[k].n; j++) {
        double v[2] = {p->series[k].x[j], p->series[k].y[j]};
        if (!fin(v[0]) || !fin(v[1])) continue;
        for (int a = 0; a < 2; a++) {
          if (v[a] < lo[a]) lo[a] = v[a];
          if (v[a] > hi[a]) hi[a] = v[a];
        }
      }
    for (int a = 0; a < 2; a++)
      if (!isfinite(hi[a] - lo[a]))
        return aev_error_set(
            err, AEV_ERR_RANGE,
            "plot: panel %d (%s): the %s values (%s) span more than an axis "
            "can (%g to %g)",
            i + 1, title, a ? "y" : "x",
            has_text(a ? p->ylabel : p->xlabel) ? (a ? p->ylabel : p->xlabel)
                                                : "unnamed",
            lo[a], hi[a]);
    return AEV_OK;
  }
  case AEV_PANEL_HIST:
    if (p->n_bins <= 0 || !p->edges || !p->counts)
      return aev_error_set(
          err, AEV_ERR_ARGUMENT,
          "plot: panel %d (%s): a histogram needs n_bins >= 1, "
          "edges and counts",
          i + 1, title);
    for (int k = 0; k <= p->n_bins; k++)
      if (!fin(p->edges[k]) || (k > 0 && !(p->edges[k] > p->edges[k - 1])))
        return aev_error_set(err, AEV_ERR_ARGUMENT,
                             "plot: panel %d (%s): histogram edges must be "
                             "finite and increasing (edge %d)",
                             i + 1, title, k);
    for (int k = 0; k < p->n_bins; k++)
      if (!fin(p->counts[k]))
        return aev_error_set(err, AEV_ERR_ARGUMENT,
                             "plot: panel %d (%s): histogram count %d is not "
                             "finite",
                             i + 1, title, k);
    return AEV_OK;
  case AEV_PANEL_DENSITY:
    if (p->nx <= 0 || p->ny <= 0 || !p->values)
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "plot: panel %d (%s): a density needs nx, ny >= 1 "
                           "and values (nx %d, ny %d)",
                           i + 1, title, p->nx, p->ny);
    if ((size_t)p->nx > SIZE_MAX / sizeof(double) / (size_t)p->ny)
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "plot: panel %d (%s): density grid too large", i + 1,
                           title);
    if (!range_given(p->xmin, p->xmax) || !range_given(p->ymin, p->ymax))
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "plot: panel %d (%s): a density needs its ranges "
                           "(xmin < xmax and ymin < ymax, finite)",
                           i + 1, title);
    return AEV_OK;
  default:
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "plot: panel %d (%s): unknown kind %d", i + 1, title,
                         (int)p->kind);
  }
}

static aev_status check_figure(const aev_plot_figure *f, aev_error *err) {
  if (f->n_panels < 1 || f->n_panels > PLOT_MAX_PANELS || !f->panels)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "plot: a figure has 1 to %d panels, not %d",
                         PLOT_MAX_PANELS, f->n_panels);
  if (f->width_px < PLOT_MIN_PX || f->width_px > PLOT_MAX_PX ||
      f->height_px < PLOT_MIN_PX || f->height_px > PLOT_MAX_PX)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "plot: the size must be %d to %d pixels each way, not "
                         "%d x %d",
                         PLOT_MIN_PX, PLOT_MAX_PX, f->width_px, f->height_px);
  for (int i = 0; i < f->n_panels; i++) {
    aev_status st = check_panel(&f->panels[i], i, err);
    if (st != AEV_OK) return st;
  }
  return AEV_OK;
}

/* "pngcairo" or "svgcairo" from the extension, or NULL. */
static const char *device_for(const char *path) {
  const char *dot = strrchr(path, '.');
  const char *slash = strrchr(path, '/');
  if (!dot || (slash && dot < slash) || dot == path || dot[-1] == '/')
    return NULL;
  if (strcmp(dot, ".png") == 0) return "pngcairo";
  if (strcmp(dot, ".svg") == 0) return "svgcairo";
  return NULL;
}

static int device_available(const char *dev) {
  /* plgDevs fills the caller's arrays (PLplot has about 40 devices). */
  const char *menu_buf[128], *name_buf[128];
  const char **menu = menu_buf, **names = name_buf;
  int n = 128;
  plgDevs(&menu, &names, &n);
  for (int i = 0; i < n; i++)
    if (names[i] && strcmp(names[i], dev) == 0) return 1;
  return 0;
}

/* ---- ranges and ticks ---- */

static void xy_ranges(const aev_plot_panel *p, plot_range *xr, plot_range *yr) {
  int xgiven = range_given(p->xmin, p->xmax);
  int ygiven = range_given(p->ymin, p->ymax);
  plot_range x = {INFINITY, -INFINITY}, y = {INFINITY, -INFINITY};
  for (int k = 0; k < p->n_series; k++) {
    const aev_plot_series *s = &p->series[k];
    for (size_t i = 0; i < s->n; i++) {
      double xv = s->x[i], yv = s->y[i];
      if (!fin(xv) || !fin(yv)) continue;
      if (xv < x.lo) x.lo = xv;
      if (xv > x.hi) x.hi = xv;
      /* With a given x range, y fits what is visible in it. */
      if (xgiven && (xv < p->xmin || xv > p->xmax)) continue;
      if (yv < y.lo) y.lo = yv;
      if (yv > y.hi) y.hi = yv;
    }
  }
  for (int k = 0; k < p->n_vlines; k++) {
    double xv = p->vlines[k].x;
    if (!fin(xv)) continue;
    if (xv < x.lo) x.lo = xv;
    if (xv > x.hi) x.hi = xv;
  }
  if (!(y.lo <= y.hi)) y = (plot_range){0.0, 1.0}; /* nothing visible */
  *xr = xgiven ? (plot_range){p->xmin, p->xmax} : widen(x, 1);
  *yr = ygiven ? (plot_range){p->ymin, p->ymax} : widen(y, 1);
}

static void hist_ranges(const aev_plot_panel *p, plot_range *xr,
                        plot_range *yr) {
  plot_range x = {p->edges[0], p->edges[p->n_bins]};
  double lo = 0.0, hi = 0.0;
  for (int k = 0; k < p->n_bins; k++) {
    if (p->counts[k] < lo) lo = p->counts[k];
    if (p->counts[k] > hi) hi = p->counts[k];
  }
  for (int k = 0; k < p->n_vlines; k++) {
    double xv = p->vlines[k].x;
    if (!fin(xv)) continue;
    if (xv < x.lo) x.lo = xv;
    if (xv > x.hi) x.hi = xv;
  }
  *xr = range_given(p->xmin, p->xmax) ? (plot_range){p->xmin, p->xmax}
                                      : widen(x, 1);
  if (range_given(p->ymin, p->ymax)) {
    *yr = (plot_range){p->ymin, p->ymax};
  } else if (lo == hi) {
    *yr = (plot_range){0.0, 1.0}; /* all counts zero */
  } else { /* bars stand on zero: the margin only away from it */
    double d = PLOT_MARGIN * (hi - lo);
    *yr = (plot_range){lo < 0.0 ? lo - d : 0.0, hi > 0.0 ? hi + d : 0.0};
  }
}

static void density_zrange(const aev_plot_panel *p, double *zlo, double *zhi) {
  double lo = INFINITY, hi = -INFINITY;
  size_t n = (size_t)p->nx * (size_t)p->ny;
  for (size_t i = 0; i < n; i++) {
    double v = p->values[i];
    if (!fin(v) || v == 0.0) continue;
    if (v < lo) lo = v;
    if (v > hi) hi = v;
  }
  if (!(lo <= hi)) { /* all zero: an empty scale from 0 to 1 */
    lo = 0.0;
    hi = 1.0;
  }
  if (lo > 0.0) lo = 0.0; /* counts: the scale starts at white = 0 */
  if (hi < 0.0) hi = 0.0;
  if (lo == hi) hi = lo + 1.0;
  *zlo = lo;
  *zhi = hi;
}

static void panel_axes(const aev_plot_panel *p, plot_axes *a) {
  memset(a, 0, sizeof *a);
  if (p->kind == AEV_PANEL_XY) {
    xy_ranges(p, &a->x, &a->y);
  } else if (p->kind == AEV_PANEL_HIST) {
    hist_ranges(p, &a->x, &a->y);
  } else {
    a->x = (plot_range){p->xmin, p->xmax};
    a->y = (plot_range){p->ymin, p->ymax};
    density_zrange(p, &a->zlo, &a->zhi);
    a->zstep = nice_step(a->zhi - a->zlo, 5);
    a->zdec = step_decimals(a->zstep);
  }
  a->xstep = nice_step(a->x.hi - a->x.lo, 8);
  a->ystep = nice_step(a->y.hi - a->y.lo, 6);
  a->xdec = step_decimals(a->xstep);
  a->ydec = step_decimals(a->ystep);
}

/* Fewer ticks when their labels would not fit: x labels side by side in
 * room_w, y labels one above the other in room_h (both in ch). */
static void fit_ticks(plot_axes *a, double room_w, double room_h) {
  for (int target = 8; target > 2; target--) {
    double n = (a->x.hi - a->x.lo) / a->xstep;
    if (n * (ticks_width_ch(a->x, a->xstep, a->xdec) + 1.5) <= room_w) break;
    a->xstep = nice_step(a->x.hi - a->x.lo, target - 1);
    a->xdec = step_decimals(a->xstep);
  }
  for (int target = 6; target > 2; target--) {
    if ((a->y.hi - a->y.lo) / a->ystep * 1.8 <= room_h) break;
    a->ystep = nice_step(a->y.hi - a->y.lo, target - 1);
    a->ydec = step_decimals(a->ystep);
  }
}

/* ---- layout ---- */

static int legend_count(const aev_plot_panel *p) {
  int n = 0;
  if (p->kind != AEV_PANEL_XY) return 0;
  for (int k = 0; k < p->n_series; k++)
    if (has_text(p->series[k].label)) n++;
  return n > 1 ? n : 0;
}

/* Room right of the box for the legend or the colour bar, in ch. */
static double panel_right_ch(const aev_plot_panel *p, const plot_axes *a) {
  double w = 1.5;
  if (legend_count(p) > 0) {
    double label = 0.0;
    for (int k = 0; k < p->n_series; k++) {
      double t = text_width_ch(p->series[k].label);
      if (t > label) label = t;
    }
    if (label < 7.0) label = 7.0; /* room for "+N more" */
    /* gap, border, sample, text offset, text (PLplot measures it wider
     * than it draws), border */
    w = 1.0 + 0.4 + 2.2 + 0.6 + 1.2 * label + 0.6;
  } else if (p->kind == AEV_PANEL_DENSITY) {
    plot_range z = {a->zlo, a->zhi};
    w = 1.0 + 1.2 + 0.8 + ticks_width_ch(z, a->zstep, a->zdec) +
        (has_text(p->zlabel) ? 2.2 : 0.0) + 1.0;
  }
  return w;
}

static void make_layout(const aev_plot_figure *f, const plot_axes *axes,
                        double page_w, double page_h, double ch_default,
                        plot_layout *L) {
  int n = f->n_panels;
  double left = 0.0, right = 0.0, below = 0.0, above = 0.0;
  memset(L, 0, sizeof *L);
  L->page_w = page_w;
  L->page_h = page_h;
  for (int i = 0; i < n; i++) {
    const aev_plot_panel *p = &f->panels[i];
    double tw = ticks_width_ch(axes[i].y, axes[i].ystep, axes[i].ydec);
    double disp = 0.6 + tw + 1.1;
    if (disp > L->ylabel_disp) L->ylabel_disp = disp;
    double l = 0.6 + tw + (has_text(p->ylabel) ? 2.3 : 0.8) + 0.6;
    if (l > left) left = l;
    double r = panel_right_ch(p, &axes[i]);
    if (r > right) right = r;
    L->band_above[i] = has_text(p->title) ? 2.2 : 1.0;
    L->band_below[i] = has_text(p->xlabel) ? 4.3 : 2.6;
    above += L->band_above[i];
    below += L->band_below[i];
  }
  double title_ch = has_text(f->title) ? 2.4 : 0.3;
  /* Shrink the text when the panels would get too small for it. */
  double scale = PLOT_CHAR_MM / ch_default;
  for (;;) {
    double ch = ch_default * scale;
    double box_h = (page_h - ch * (title_ch + above + below + 0.3)) / n;
    double box_w = page_w - ch * (left + right);
    if ((box_h >= 4.0 * ch && box_w >= 10.0 * ch) || ch < 0.4 * PLOT_CHAR_MM) {
      L->ch = ch;
      L->scale = scale;
      L->left = left * ch;
      L->right = right * ch;
      L->top = title_ch * ch;
      L->box_h = box_h > ch ? box_h : ch;
      return;
    }
    scale *= 0.9;
  }
}

/* Bottom edge of panel i's box, in mm from the bottom of the page. */
static double box_bottom(const plot_layout *L, int i) {
  double y = L->page_h - L->top;
  for (int k = 0; k <= i; k++) {
    y -= L->band_above[k] * L->ch + L->box_h;
    if (k < i) y -= L->band_below[k] * L->ch;
  }
  return y;
}

/* ---- drawing ---- */

static void set_colors(void) {
  PLINT r[N_COLORS], g[N_COLORS], b[N_COLORS];
  r[COL_BG] = g[COL_BG] = b[COL_BG] = 255;
  r[COL_FG] = g[COL_FG] = b[COL_FG] = 0;
  r[COL_GRID] = g[COL_GRID] = b[COL_GRID] = 222;
  r[COL_BAR_EDGE] = g[COL_BAR_EDGE] = b[COL_BAR_EDGE] = 255;
  r[COL_LABEL_BG] = g[COL_LABEL_BG] = b[COL_LABEL_BG] = 255;
  for (int i = 0; i < N_PALETTE; i++) {
    r[COL_SERIES + i] = palette[i][0];
    g[COL_SERIES + i] = palette[i][1];
    b[COL_SERIES + i] = palette[i][2];
  }
  plscmap0(r, g, b, N_COLORS);
  plscol0a(COL_LABEL_BG, 255, 255, 255, 0.8); /* behind marker labels */
  /* cmap1: white to dark blue (ColorBrewer "Blues" ends). */
  PLFLT pos[3] = {0.0, 0.5, 1.0};
  PLFLT cr[3] = {1.0, 107.0 / 255, 8.0 / 255};
  PLFLT cg[3] = {1.0, 174.0 / 255, 48.0 / 255};
  PLFLT cb[3] = {1.0, 214.0 / 255, 107.0 / 255};
  plscmap1n(256);
  plscmap1l(1, 3, pos, cr, cg, cb, NULL);
}

static PLINT series_color(int color) {
  int c = color % N_PALETTE;
  if (c < 0) c += N_PALETTE;
  return COL_SERIES + c;
}

static void set_line_style(aev_plot_style style) {
  if (style == AEV_PLOT_DASHED) {
    PLINT mark = 3500, space = 2200; /* micrometres */
    plstyl(1, &mark, &space);
  } else {
    plstyl(0, NULL, NULL);
  }
}

/* Draws the finite points of a series as markers. */
static void draw_points(const double *x, const double *y, size_t n) {
  size_t i = 0;
  while (i < n) {
    while (i < n && !(fin(x[i]) && fin(y[i])))
      i++;
    size_t j = i;
    while (j < n && j - i < PLOT_CHUNK && fin(x[j]) && fin(y[j]))
      j++;
    if (j > i) plstring((PLINT)(j - i), x + i, y + i, "•");
    i = j;
  }
}

/* Draws the finite runs of a series as lines; a lone point as a marker. */
static void draw_lines(const double *x, const double *y, size_t n) {
  size_t i = 0;
  while (i < n) {
    while (i < n && !(fin(x[i]) && fin(y[i])))
      i++;
    size_t j = i;
    while (j < n && j - i < PLOT_CHUNK && fin(x[j]) && fin(y[j]))
      j++;
    if (j - i == 1)
      plstring(1, x + i, y + i, "•");
    else if (j - i > 1)
      plline((PLINT)(j - i), x + i, y + i);
    /* A chunk boundary inside a run: start the next piece on its end. */
    i = (j < n && j - i == PLOT_CHUNK) ? j - 1 : j;
  }
}

static void draw_series(const aev_plot_series *s, const plot_layout *L) {
  plcol0(series_color(s->color));
  if (s->style == AEV_PLOT_POINTS) {
    plssym(0.0, 0.6 * L->scale);
    draw_points(s->x, s->y, s->n);
    return;
  }
  plwidth(1.8);
  set_line_style(s->style);
  draw_lines(s->x, s->y, s->n);
  set_line_style(AEV_PLOT_LINE);
  plwidth(1.0);
}

static void draw_hist(const aev_plot_panel *p, const plot_axes *a,
                      double box_w) {
  double mm_per_x = box_w / (a->x.hi - a->x.lo);
  for (int k = 0; k < p->n_bins; k++) {
    double c = p->counts[k];
    if (c == 0.0) continue;
    PLFLT bx[4] = {p->edges[k], p->edges[k], p->edges[k + 1], p->edges[k + 1]};
    PLFLT by[4] = {0.0, c, c, 0.0};
    plcol0(COL_SERIES);
    plfill(4, bx, by);
    /* White edges part the bars, unless the bars are too thin for them. */
    if ((p->edges[k + 1] - p->edges[k]) * mm_per_x < 1.5) continue;
    plcol0(COL_BAR_EDGE);
    plwidth(0.8);
    plline(4, bx, by);
    plwidth(1.0);
  }
}

typedef struct {
  double x0, dx, y0, dy;
} density_grid;

/* Index space (cell corners 0..nx, 0..ny) to the panel's coordinates. */
static void density_tr(PLFLT i, PLFLT j, PLFLT *tx, PLFLT *ty, PLPointer d) {
  const density_grid *g = d;
  *tx = g->x0 + i * g->dx;
  *ty = g->y0 + j * g->dy;
}

static aev_status draw_density(const aev_plot_panel *p, const plot_axes *a,
                               const char *path, aev_error *err) {
  size_t n = (size_t)p->nx * (size_t)p->ny;
  double *z = malloc(n * sizeof *z);
  const double **rows = malloc((size_t)p->nx * sizeof *rows);
  if (!z || !rows) {
    free(z);
    free(rows);
    return aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", path);
  }
  /* Zero cells are not drawn at all, so they show the white background. */
  for (size_t i = 0; i < n; i++) {
    double v = p->values[i];
    z[i] = (fin(v) && v != 0.0) ? v : NAN;
  }
  for (int ix = 0; ix < p->nx; ix++)
    rows[ix] = z + (size_t)ix * (size_t)p->ny;
  density_grid g = {p->xmin, (p->xmax - p->xmin) / p->nx, p->ymin,
                    (p->ymax - p->ymin) / p->ny};
  plimagefr(rows, p->nx, p->ny, p->xmin, p->xmax, p->ymin, p->ymax, a->zlo,
            a->zhi, a->zlo, a->zhi, density_tr, &g);
  free(rows);
  free(z);
  return AEV_OK;
}

static void draw_colorbar(const aev_plot_panel *p, const plot_axes *a,
                          const plot_layout *L, double box_w) {
  enum { N_VALUES = 64 };
  PLFLT values[N_VALUES];
  for (int i = 0; i < N_VALUES; i++)
    values[i] = a->zlo + (a->zhi - a->zlo) * i / (N_VALUES - 1);
  const PLFLT *vrows[1] = {values};
  PLINT n_values[1] = {N_VALUES};
  char label[PLOT_TEXT_MAX];
  const char *labels[1] = {plot_text(p->zlabel, label, sizeof label)};
  PLINT label_opts[1] = {PL_COLORBAR_LABEL_RIGHT};
  const char *axis_opts[1] = {"bcvmt"};
  PLFLT ticks[1] = {a->zstep};
  PLINT sub_ticks[1] = {0};
  PLFLT w, h;
  plcol0(COL_FG);
  plprec(1, a->zdec);
  plcolorbar(&w, &h, PL_COLORBAR_IMAGE,
             PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT,
             L->ch / box_w, 0.0, 1.2 * L->ch / box_w, 1.0, COL_BG, COL_FG, 1,
             0.0, 0.0, COL_FG, 0.0, has_text(p->zlabel) ? 1 : 0, label_opts,
             labels, 1, axis_opts, ticks, sub_ticks, n_values, vrows);
}

/* Vertical markers, labelled inside the top of the box; labels that would
 * overlap go one row down (three rows, then they overlap). */
static void draw_vlines(const aev_plot_panel *p, const plot_axes *a,
                        const plot_layout *L, double box_w) {
  double row_end[3] = {-1.0, -1.0, -1.0}; /* in box fractions */
  double xspan = a->x.hi - a->x.lo, yspan = a->y.hi - a->y.lo;
  double ch_x = L->ch / box_w, ch_y = L->ch / L->box_h;
  char text[PLOT_TEXT_MAX];
  for (int k = 0; k < p->n_vlines; k++) {
    const aev_plot_vline *v = &p->vlines[k];
    if (!fin(v->x) || v->x < a->x.lo || v->x > a->x.hi) continue;
    PLFLT lx[2] = {v->x, v->x}, ly[2] = {a->y.lo, a->y.hi};
    plcol0(series_color(v->color));
    plwidth(1.4);
    set_line_style(AEV_PLOT_DASHED);
    plline(2, lx, ly);
    set_line_style(AEV_PLOT_LINE);
    plwidth(1.0);
    if (!has_text(v->label)) continue;
    double fx = (v->x - a->x.lo) / xspan;
    double w = (text_width_ch(v->label) + 0.4) * ch_x;
    int right_side = fx + 0.3 * ch_x + w <= 1.0;
    double start = right_side ? fx : fx - w - 0.3 * ch_x;
    int row = 0;
    while (row < 2 && row_end[row] > start)
      row++;
    row_end[row] = start + w + 0.3 * ch_x;
    double ty = a->y.hi - (1.25 + 1.3 * row) * ch_y * yspan;
    double tx = v->x + (right_side ? 0.3 : -0.3) * ch_x * xspan;
    double bx0 = a->x.lo + start * xspan + 0.15 * ch_x * xspan;
    double bx1 = bx0 + w * xspan;
    PLFLT rx[4] = {bx0, bx0, bx1, bx1};
    PLFLT ry[4] = {ty - 0.6 * ch_y * yspan, ty + 0.6 * ch_y * yspan,
                   ty + 0.6 * ch_y * yspan, ty - 0.6 * ch_y * yspan};
    plcol0(COL_LABEL_BG);
    plfill(4, rx, ry);
    plcol0(series_color(v->color));
    plptex(tx, ty, 1.0, 0.0, right_side ? 0.0 : 1.0,
           plot_text(v->label, text, sizeof text));
  }
}

/* The legend goes in its own viewport right of the box, top-aligned. */
static void draw_legend(const aev_plot_panel *p, const plot_layout *L,
                        double y0) {
  PLINT opt[PLOT_MAX_LEGEND], text_col[PLOT_MAX_LEGEND];
  PLINT line_col[PLOT_MAX_LEGEND], line_sty[PLOT_MAX_LEGEND];
  PLINT sym_col[PLOT_MAX_LEGEND], sym_num[PLOT_MAX_LEGEND];
  PLFLT line_w[PLOT_MAX_LEGEND], sym_scale[PLOT_MAX_LEGEND];
  const char *texts[PLOT_MAX_LEGEND], *syms[PLOT_MAX_LEGEND];
  char buf[PLOT_MAX_LEGEND][128];
  char more[64];
  int total = legend_count(p);
  /* As many entries as the box height holds; the rest are counted. */
  int fit = (int)(L->box_h / (1.6 * L->ch));
  if (fit < 2) fit = 2;
  if (fit > PLOT_MAX_LEGEND) fit = PLOT_MAX_LEGEND;
  int shown = total <= fit ? total : fit - 1;
  int n = 0;
  for (int k = 0; k < p->n_series && n < shown; k++) {
    const aev_plot_series *s = &p->series[k];
    if (!has_text(s->label)) continue;
    int pts = s->style == AEV_PLOT_POINTS;
    opt[n] = pts ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE;
    text_col[n] = COL_FG;
    line_col[n] = sym_col[n] = series_color(s->color);
    line_sty[n] = s->style == AEV_PLOT_DASHED ? 3 : 1;
    line_w[n] = 1.8;
    sym_scale[n] = L->scale;
    sym_num[n] = 1;
    syms[n] = "•";
    texts[n] = plot_text(s->label, buf[n], sizeof buf[n]);
    n++;
  }
  if (shown < total) {
    snprintf(more, sizeof more, "+%d more", total - shown);
    opt[n] = PL_LEGEND_NONE;
    text_col[n] = COL_FG;
    line_col[n] = sym_col[n] = COL_FG;
    line_sty[n] = 1;
    line_w[n] = 1.0;
    sym_scale[n] = L->scale;
    sym_num[n] = 0;
    syms[n] = "";
    texts[n] = more;
    n++;
  }
  PLFLT w, h;
  double vx0 = L->page_w - L->right + 1.0 * L->ch;
  double vx1 = L->page_w - 0.2 * L->ch;
  plsvpa(vx0, vx1, y0, y0 + L->box_h);
  plwind(0.0, 1.0, 0.0, 1.0);
  plcol0(COL_FG);
  pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_LEFT | PL_POSITION_TOP | PL_POSITION_INSIDE |
               PL_POSITION_VIEWPORT,
           0.0, 0.0, 2.2 * L->ch / (vx1 - vx0), COL_BG, COL_GRID, 1, 0, 0, n,
           opt, 0.6, L->scale, 1.6, 0.0, text_col, texts, NULL, NULL, NULL,
           NULL, line_col, line_sty, line_w, sym_col, sym_scale, sym_num, syms);
}

static void draw_axes(const plot_axes *a, int grid) {
  plprec(1, a->xdec);
  plsxax(9, 0);
  plsyax(9, 0);
  if (grid) {
    plcol0(COL_GRID);
    plwidth(0.8);
    plbox("g", a->xstep, 0, "g", a->ystep, 0);
    plwidth(1.0);
    return;
  }
  plcol0(COL_FG);
  /* PLplot has one precision for both axes: draw them one at a time. */
  plbox("bcnt", a->xstep, 0, "", 0.0, 0);
  plprec(1, a->ydec);
  plbox("", 0.0, 0, "bcntv", a->ystep, 0);
  plprec(0, 0);
}

static aev_status draw_panel(const aev_plot_panel *p, const plot_axes *a,
                             const plot_layout *L, int i, const char *path,
                             aev_error *err) {
  char text[PLOT_TEXT_MAX];
  double y0 = box_bottom(L, i);
  double box_w = L->page_w - L->left - L->right;
  plsvpa(L->left, L->page_w - L->right, y0, y0 + L->box_h);
  plwind(a->x.lo, a->x.hi, a->y.lo, a->y.hi);
  if (p->kind != AEV_PANEL_DENSITY) draw_axes(a, 1);
  switch (p->kind) {
  case AEV_PANEL_XY:
    for (int k = 0; k < p->n_series; k++)
      draw_series(&p->series[k], L);
    break;
  case AEV_PANEL_HIST:
    draw_hist(p, a, box_w);
    break;
  case AEV_PANEL_DENSITY: {
    aev_status st = draw_density(p, a, path, err);
    if (st != AEV_OK) return st;
    break;
  }
  }
  draw_vlines(p, a, L, box_w);
  draw_axes(a, 0);
  plcol0(COL_FG);
  if (has_text(p->title))
    plmtex("t", 0.9, 0.5, 0.5, plot_text(p->title, text, sizeof text));
  if (has_text(p->xlabel))
    plmtex("b", 3.3, 0.5, 0.5, plot_text(p->xlabel, text, sizeof text));
  if (has_text(p->ylabel))
    plmtex("l", L->ylabel_disp, 0.5, 0.5,
           plot_text(p->ylabel, text, sizeof text));
  if (legend_count(p) > 0) draw_legend(p, L, y0);
  if (p->kind == AEV_PANEL_DENSITY) draw_colorbar(p, a, L, box_w);
  return AEV_OK;
}

static aev_status draw_figure(const aev_plot_figure *f, const char *path,
                              aev_error *err) {
  plot_axes axes[PLOT_MAX_PANELS];
  plot_layout L;
  PLFLT x0, x1, y0, y1, ch_default, ch;
  char text[PLOT_TEXT_MAX];
  for (int i = 0; i < f->n_panels; i++)
    panel_axes(&f->panels[i], &axes[i]);
  pladv(0);
  plgspa(&x0, &x1, &y0, &y1);
  plgchr(&ch_default, &ch);
  make_layout(f, axes, x1 - x0, y1 - y0, ch_default, &L);
  for (int i = 0; i < f->n_panels; i++)
    fit_ticks(&axes[i], (L.page_w - L.left - L.right) / L.ch, L.box_h / L.ch);
  plschr(0.0, L.scale);
  plsmaj(0.0, 0.8);
  plsmin(0.0, 0.8);
  if (has_text(f->title)) {
    plsvpa(0.0, L.page_w, 0.0, L.page_h);
    plwind(0.0, 1.0, 0.0, 1.0);
    plcol0(COL_FG);
    plschr(0.0, L.scale * 1.2);
    plsfont(PL_FCI_SANS, PL_FCI_UPRIGHT, PL_FCI_BOLD);
    plptex(0.5, 1.0 - 1.3 * L.ch / L.page_h, 1.0, 0.0, 0.5,
           plot_text(f->title, text, sizeof text));
    plsfont(PL_FCI_SANS, PL_FCI_UPRIGHT, PL_FCI_MEDIUM);
    plschr(0.0, L.scale);
  }
  for (int i = 0; i < f->n_panels; i++) {
    aev_status st = draw_panel(&f->panels[i], &axes[i], &L, i, path, err);
    if (st != AEV_OK) return st;
  }
  return AEV_OK;
}

/* ---- the public calls ---- */

aev_status aev_plot_write(const aev_plot_figure *f, const char *path,
                          aev_error *err) {
  if (!f || !path || !path[0])
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "plot: no figure or no output path");
  const char *dev = device_for(path);
  if (!dev)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: unknown figure format (the name must end in "
                         ".png or .svg)",
                         path);
  /* PLplot would read "%n" as a family-member number. */
  if (strstr(path, "%n"))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: a figure path may not contain \"%%n\"", path);
  aev_status st = check_figure(f, err);
  if (st != AEV_OK) return st;
  if (!device_available(dev))
    return aev_error_set(err, AEV_ERR_IO,
                         "%s: PLplot has no %s device (is plplot-driver-cairo "
                         "installed?)",
                         path, dev);
  /* Drawn into PATH.tmp and renamed when whole, so that PATH is never a
   * half-drawn figure. PLplot exits when it cannot open its file: try
   * first. */
  char tmp[PATH_MAX];
  if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp)
    return aev_error_set(err, AEV_ERR_ARGUMENT, "%s: path too long", path);
  FILE *fp = fopen(tmp, "wb");
  if (!fp)
    return aev_error_set(err, AEV_ERR_IO, "%s: cannot write figure: %s", path,
                         strerror(errno));
  fclose(fp);

  PLINT prev = 0, strm = -1, pl_code = 0;
  char pl_msg[1024] = "";
  plgstrm(&prev);
  plmkstrm(&strm);
  if (strm < 0) {
    remove(tmp);
    return aev_error_set(err, AEV_ERR_IO, "%s: no free PLplot stream", path);
  }
  plsError(&pl_code, pl_msg);
  plsdev(dev);
  plsfnam(tmp);
  plspage(0.0, 0.0, f->width_px, f->height_px, 0, 0);
  set_colors();
  plinit();
  st = draw_figure(f, path, err);
  plend1();
  plsstrm(prev);
  if (st != AEV_OK) {
    remove(tmp);
    return st;
  }
  if (pl_code != 0) {
    remove(tmp);
    size_t len = strlen(pl_msg);
    while (len > 0 && (pl_msg[len - 1] == '\n' || pl_msg[len - 1] == ' '))
      pl_msg[--len] = '\0';
    return aev_error_set(err, AEV_ERR_IO, "%s: PLplot: %s", path,
                         pl_msg[0] == '\n' ? pl_msg + 1 : pl_msg);
  }
  struct stat sb;
  if (stat(tmp, &sb) != 0)
    return aev_error_set(err, AEV_ERR_IO, "%s: figure not written: %s", path,
                         strerror(errno));
  if (sb.st_size == 0) {
    remove(tmp);
    return aev_error_set(err, AEV_ERR_IO, "%s: PLplot wrote an empty file",
                         path);
  }
  if (rename(tmp, path) != 0) {
    int e = errno;
    remove(tmp);
    return aev_error_set(err, AEV_ERR_IO, "%s: cannot write figure: %s", path,
                         strerror(e));
  }
  return AEV_OK;
}

aev_status aev_plot_write_both(const aev_plot_figure *f, const char *path_stem,
                               aev_error *err) {
  static const char *const ext[] = {".png", ".svg"};
  if (!path_stem || !path_stem[0])
    return aev_error_set(err, AEV_ERR_ARGUMENT, "plot: no output path stem");
  size_t len = strlen(path_stem);
  char *path = malloc(len + 5);
  if (!path)
    return aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", path_stem);
  aev_status st = AEV_OK;
  for (int i = 0; i < 2 && st == AEV_OK; i++) {
    memcpy(path, path_stem, len);
    memcpy(path + len, ext[i], 5);
    st = aev_plot_write(f, path, err);
  }
  free(path);
  return st;
}
