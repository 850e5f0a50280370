/* aev/plot.h - figures for the reports, drawn with PLplot.
 *
 * A figure is one or more panels stacked top to bottom; a panel is either a
 * set of x-y series (lines or markers), a histogram, or a density image.
 * Every panel has labelled axes (with units in the label text), a legend
 * when it has more than one named series, and a white background. The
 * output format follows the file name: ".png" (cairo, width_px x height_px
 * pixels) or ".svg" (cairo, the same size in points).
 *
 * This is an I/O edge: PLplot keeps its own state, so figures are drawn one
 * at a time (not thread-safe). Nothing here keeps state between calls. */
#ifndef AEV_PLOT_H
#define AEV_PLOT_H

#include <stddef.h>

#include "aev/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  AEV_PLOT_LINE,   /* solid line */
  AEV_PLOT_DASHED, /* dashed line */
  AEV_PLOT_POINTS  /* small markers, no line */
} aev_plot_style;

typedef struct {
  const double *x, *y; /* n values each; non-finite points are skipped */
  size_t n;
  const char *label; /* legend text; NULL = not in the legend */
  aev_plot_style style;
  int color; /* index into the figure palette (0 = first colour) */
} aev_plot_series;

/* A vertical marker line across the panel, labelled at its top. */
typedef struct {
  double x;
  const char *label;
  int color;
} aev_plot_vline;

typedef enum {
  AEV_PANEL_XY,     /* series */
  AEV_PANEL_HIST,   /* bars of counts[i] over [edges[i], edges[i+1]) */
  AEV_PANEL_DENSITY /* nx x ny grid of values, shaded, with a colour bar */
} aev_panel_kind;

typedef struct {
  aev_panel_kind kind;
  const char *title;
  const char *xlabel, *ylabel;
  /* Axis ranges; when min >= max the range is taken from the data (with a
   * small margin). */
  double xmin, xmax, ymin, ymax;
  /* AEV_PANEL_XY */
  const aev_plot_series *series;
  int n_series;
  /* AEV_PANEL_HIST: n_bins bars, edges has n_bins + 1 values */
  const double *edges;
  const double *counts;
  int n_bins;
  /* both XY and HIST */
  const aev_plot_vline *vlines;
  int n_vlines;
  /* AEV_PANEL_DENSITY: values[ix * ny + iy] for the cell centred at
   * (xmin + (ix + 0.5) * (xmax - xmin) / nx, ymin + (iy + 0.5) * ...);
   * xmin..ymax are required here. Zero cells are drawn white. */
  const double *values;
  int nx, ny;
  const char *zlabel; /* colour-bar label */
} aev_plot_panel;

typedef struct {
  const char *title; /* drawn above the first panel; may be NULL */
  const aev_plot_panel *panels;
  int n_panels; /* 1..8, stacked vertically */
  int width_px, height_px;
} aev_plot_figure;

/* Writes the figure to path (".png" or ".svg"). AEV_ERR_IO if the file
 * cannot be written; AEV_ERR_ARGUMENT for an unknown extension, an empty or
 * inconsistent panel. */
aev_status aev_plot_write(const aev_plot_figure *f, const char *path,
                          aev_error *err);

/* Writes path_stem + ".png" and path_stem + ".svg". */
aev_status aev_plot_write_both(const aev_plot_figure *f, const char *path_stem,
                               aev_error *err);

#ifdef __cplusplus
}
#endif
#endif
