/* cmd_plot.c - `aevsim plot`: a figure of columns of a CSV file that aevsim
 * wrote (a cycle trace, SUMO's soc-trace.csv, vehicles.csv), one panel per
 * column, one line per vehicle when the file has an id column.
 *
 * The file is read with aev/table.h, which keeps only the plotted columns
 * (and the ids); the other columns are never parsed, so a text column such
 * as `limits` only matters when it is asked for. The rows of vehicles not
 * plotted are left out as they are read. */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aev/plot.h"
#include "aev/table.h"
#include "cli.h"

#define PLOT_MAX_Y 8 /* panels in a figure */
#define PLOT_MAX_IDS 64
#define PLOT_DEFAULT_LINES 10
#define PLOT_DEFAULT_W 1000
#define PLOT_DEFAULT_H 600
#define PLOT_PANEL_H 320 /* default height per panel from two panels */

typedef struct {
  const char *trace;
  const char *y, *x, *ids, *title, *out;
  int max_lines, width, height; /* height 0: from the number of panels */
  int points; /* every row a point of one series, ids ignored */
} plot_args;

/* ---- options ---- */

static int has_figure_ext(const char *path) {
  size_t n = strlen(path);
  return n > 4 && (strcmp(path + n - 4, ".png") == 0 ||
                   strcmp(path + n - 4, ".svg") == 0);
}

static int plot_option(void *ctx, const cli_command *cmd, const cli_option *opt,
                       const char *arg) {
  plot_args *a = ctx;
  switch (opt->id) {
  case CLI_OPT_Y:
    a->y = arg;
    return 0;
  case CLI_OPT_X:
    if (arg[0] == '\0') return cli_usage_error(cmd, "--x: empty column name");
    a->x = arg;
    return 0;
  case CLI_OPT_IDS:
    a->ids = arg;
    return 0;
  case CLI_OPT_MAX_LINES:
    return cli_parse_int(cmd, opt, arg, 1, PLOT_MAX_IDS, &a->max_lines);
  case CLI_OPT_TITLE:
    a->title = arg;
    return 0;
  case CLI_OPT_POINTS:
    a->points = 1;
    return 0;
  case CLI_OPT_WIDTH:
    return cli_parse_int(cmd, opt, arg, 100, 10000, &a->width);
  case CLI_OPT_HEIGHT:
    return cli_parse_int(cmd, opt, arg, 100, 10000, &a->height);
  case CLI_OPT_OUT:
    if (!has_figure_ext(arg))
      return cli_usage_error(cmd,
                             "--out %s: unknown figure format (the name must "
                             "end in .png or .svg)",
                             arg);
    a->out = arg;
    return 0;
  default:
    return cli_usage_error(cmd, "option '--%s' is not handled", opt->name);
  }
}

/* Splits a comma list in place; empty items are a usage error. */
static int split_list(const cli_command *cmd, const char *opt, char *list,
                      char **items, int max, int *n) {
  *n = 0;
  for (char *p = list;;) {
    char *comma = strchr(p, ',');
    if (comma) *comma = '\0';
    if (p[0] == '\0')
      return cli_usage_error(cmd, "--%s: empty name in the list", opt);
    if (*n >= max)
      return cli_usage_error(cmd, "--%s: at most %d names", opt, max);
    for (int k = 0; k < *n; k++)
      if (strcmp(items[k], p) == 0)
        return cli_usage_error(cmd, "--%s: '%s' is given twice", opt, p);
    items[(*n)++] = p;
    if (!comma) return 0;
    p = comma + 1;
  }
}

/* ---- columns and units ---- */

/* "speed_mps" -> "speed (m/s)"; a name without a unit suffix stays. */
static void axis_label(const char *col, char *buf, size_t size) {
  size_t base = 0;
  const char *unit = aev_table_unit(col, &base);
  if (unit)
    snprintf(buf, size, "%.*s (%s)", (int)base, col, unit);
  else
    snprintf(buf, size, "%s", col);
}

/* Everything read from the file and chosen by the options. */
typedef struct {
  aev_table *t;
  int has_id;
  size_t idcol, xcol, ycol[PLOT_MAX_Y];
  int ny;
  /* lines: with --ids the listed ids, else the first --max-lines ids */
  char *sel[PLOT_MAX_IDS];
  int n_sel;
  size_t sel_id[PLOT_MAX_IDS]; /* the table's index of each, after reading */
  int sel_found[PLOT_MAX_IDS];
  size_t sel_rows[PLOT_MAX_IDS];
} plot_data;

/* The exit status for a failed table call; prints the message. */
static int table_error(const cli_command *cmd, const aev_error *err) {
  if (err->status == AEV_ERR_NOMEM) {
    cli_error(cmd, "out of memory");
    return CLI_EXIT_RUN;
  }
  cli_error(cmd, "%s", err->message);
  return CLI_EXIT_INPUT;
}

/* The column called name, or name_UNIT; a usage error if none or several. */
static int find_column(const cli_command *cmd, const char *opt,
                       const aev_table *t, const char *name, size_t *out) {
  aev_error err = {AEV_OK, ""};
  aev_status st = aev_table_find_column(t, name, out, &err);
  if (st == AEV_OK) return 0;
  if (st == AEV_ERR_MISSING)
    return cli_usage_error(cmd, "--%s: %s", opt, err.message);
  if (st == AEV_ERR_ARGUMENT)
    return cli_usage_error(cmd, "--%s %s", opt, err.message);
  return table_error(cmd, &err);
}

static int resolve_columns(const cli_command *cmd, const plot_args *a,
                           char **ynames, int ny, plot_data *d) {
  int rc;
  if ((rc = find_column(cmd, "x", d->t, a->x, &d->xcol)) != 0) return rc;
  for (int k = 0; k < ny; k++)
    if ((rc = find_column(cmd, "y", d->t, ynames[k], &d->ycol[k])) != 0)
      return rc;
  d->ny = ny;
  d->has_id = aev_table_has_column(d->t, "id", &d->idcol);
  /* --points: a table of one row per vehicle is one cloud of points. */
  if (a->points && a->ids)
    return cli_usage_error(cmd, "--points draws every row: not with --ids");
  if (a->points) d->has_id = 0;
  if (d->has_id) {
    if (d->xcol == d->idcol)
      return cli_usage_error(cmd, "--x: the id column holds names, not "
                                  "numbers");
    for (int k = 0; k < ny; k++)
      if (d->ycol[k] == d->idcol)
        return cli_usage_error(cmd, "--y: the id column holds names, not "
                                    "numbers");
  } else if (a->ids) {
    return cli_usage_error(cmd, "--ids: %s has no id column", a->trace);
  }
  return 0;
}

typedef struct {
  const plot_args *a;
  const plot_data *d;
} row_filter;

/* Keeps the rows of the ids listed in --ids, else of the first --max-lines
 * ids; the other rows are not parsed. */
static int keep_row(void *user, size_t id, const char *name) {
  const row_filter *f = user;
  if (f->a->ids) {
    for (int k = 0; k < f->d->n_sel; k++)
      if (strcmp(f->d->sel[k], name) == 0) return 1;
    return 0;
  }
  return id < (size_t)f->a->max_lines;
}

static int read_rows(const cli_command *cmd, const plot_args *a, plot_data *d) {
  size_t cols[1 + PLOT_MAX_Y];
  cols[0] = d->xcol;
  for (int k = 0; k < d->ny; k++)
    cols[1 + k] = d->ycol[k];
  row_filter f = {a, d};
  aev_table_request req = {cols, 1 + (size_t)d->ny,
                           d->has_id ? d->idcol : AEV_TABLE_NO_COLUMN, keep_row,
                           &f};
  aev_error err = {AEV_OK, ""};
  if (aev_table_read(d->t, &req, &err) != AEV_OK) return table_error(cmd, &err);
  if (d->has_id && a->ids) {
    for (int k = 0; k < d->n_sel; k++)
      d->sel_found[k] = aev_table_find_id(d->t, d->sel[k], &d->sel_id[k]);
    const size_t *ids = aev_table_row_ids(d->t);
    size_t n = aev_table_row_count(d->t);
    for (size_t i = 0; i < n; i++)
      for (int k = 0; k < d->n_sel; k++)
        if (d->sel_found[k] && d->sel_id[k] == ids[i]) {
          d->sel_rows[k]++;
          break;
        }
  }
  return 0;
}

/* The line (vehicle) of kept row i: the first --ids entry naming its id, or
 * the id's index in the file. */
static int row_line(const plot_args *a, const plot_data *d, size_t i) {
  if (!d->has_id) return 0;
  size_t id = aev_table_row_ids(d->t)[i];
  if (a->ids) {
    for (int k = 0; k < d->n_sel; k++)
      if (d->sel_found[k] && d->sel_id[k] == id) return k;
    return -1; /* not reached: keep_row kept only listed ids */
  }
  return (int)id;
}

/* ---- the figure ---- */

static const char *base_name(const char *path) {
  const char *s = strrchr(path, '/');
  return s ? s + 1 : path;
}

/* The rows of each line, made contiguous (a stable counting sort). */
typedef struct {
  int n_lines;
  size_t *start, *count;
  double *x, *y[PLOT_MAX_Y];
  const char **label;
} line_set;

static int group_lines(const plot_args *a, const plot_data *d, int n_lines,
                       line_set *g) {
  size_t n = aev_table_row_count(d->t);
  memset(g, 0, sizeof *g);
  g->n_lines = n_lines;
  g->start = calloc((size_t)n_lines, sizeof *g->start);
  g->count = calloc((size_t)n_lines, sizeof *g->count);
  g->label = calloc((size_t)n_lines, sizeof *g->label);
  g->x = malloc((n ? n : 1) * sizeof *g->x);
  int ok = g->start && g->count && g->label && g->x;
  for (int k = 0; k < d->ny && ok; k++) {
    g->y[k] = malloc((n ? n : 1) * sizeof *g->y[k]);
    ok = g->y[k] != NULL;
  }
  if (!ok) return -1;
  for (size_t i = 0; i < n; i++)
    g->count[row_line(a, d, i)]++;
  for (int l = 1; l < n_lines; l++)
    g->start[l] = g->start[l - 1] + g->count[l - 1];
  size_t *next = calloc((size_t)n_lines, sizeof *next);
  if (!next) return -1;
  memcpy(next, g->start, (size_t)n_lines * sizeof *next);
  const double *x = aev_table_values(d->t, 0);
  for (size_t i = 0; i < n; i++) {
    size_t j = next[row_line(a, d, i)]++;
    g->x[j] = x[i];
    for (int k = 0; k < d->ny; k++)
      g->y[k][j] = aev_table_values(d->t, 1 + (size_t)k)[i];
  }
  free(next);
  return 0;
}

static void lines_free(line_set *g) {
  free(g->start);
  free(g->count);
  free(g->label);
  free(g->x);
  for (int k = 0; k < PLOT_MAX_Y; k++)
    free(g->y[k]);
  memset(g, 0, sizeof *g);
}

static size_t finite_points(const double *x, const double *y, size_t n) {
  size_t c = 0;
  for (size_t i = 0; i < n; i++)
    if (isfinite(x[i]) && isfinite(y[i])) c++;
  return c;
}

static int draw(const cli_command *cmd, const plot_args *a, plot_data *d) {
  int n_lines = 1;
  size_t n_ids = aev_table_id_count(d->t);
  if (d->has_id && a->ids)
    n_lines = d->n_sel;
  else if (d->has_id)
    n_lines = n_ids < (size_t)a->max_lines ? (int)n_ids : a->max_lines;
  line_set g;
  aev_plot_series series[PLOT_MAX_Y * PLOT_MAX_IDS];
  aev_plot_panel panels[PLOT_MAX_Y];
  char ylabel[PLOT_MAX_Y][160], xlabel[160];
  size_t points = 0;
  int rc = 0, n_series = 0;
  if (group_lines(a, d, n_lines, &g) != 0) {
    lines_free(&g);
    cli_error(cmd, "out of memory");
    return CLI_EXIT_RUN;
  }
  for (int l = 0; l < n_lines; l++)
    g.label[l] = !d->has_id ? NULL
                 : a->ids   ? d->sel[l]
                            : aev_table_id_name(d->t, (size_t)l);
  const char *xname = aev_table_column_name(d->t, d->xcol);
  axis_label(xname, xlabel, sizeof xlabel);
  memset(panels, 0, sizeof panels);
  for (int k = 0; k < d->ny; k++) {
    size_t panel_points = 0;
    aev_plot_panel *p = &panels[k];
    const char *yname = aev_table_column_name(d->t, d->ycol[k]);
    axis_label(yname, ylabel[k], sizeof ylabel[k]);
    p->kind = AEV_PANEL_XY;
    p->ylabel = ylabel[k];
    p->xlabel = k == d->ny - 1 ? xlabel : NULL; /* the x axis is shared */
    p->series = &series[n_series];
    p->n_series = n_lines;
    for (int l = 0; l < n_lines; l++) {
      aev_plot_series *s = &series[n_series++];
      s->x = g.x + g.start[l];
      s->y = g.y[k] + g.start[l];
      s->n = g.count[l];
      s->label = k == 0 ? g.label[l] : NULL; /* one legend, at the top */
      /* After the palette's eight colours, the same colours dashed. */
      s->style = a->points     ? AEV_PLOT_POINTS
                 : (l / 8) % 2 ? AEV_PLOT_DASHED
                               : AEV_PLOT_LINE;
      s->color = l;
      panel_points += finite_points(s->x, s->y, s->n);
    }
    if (panel_points == 0) {
      cli_error(cmd, "%s: no row has numbers in both '%s' and '%s' to plot",
                a->trace, xname, yname);
      lines_free(&g);
      return CLI_EXIT_INPUT;
    }
    points += panel_points;
  }
  int height = a->height;
  if (height == 0)
    height = d->ny == 1
                 ? PLOT_DEFAULT_H
                 : (PLOT_PANEL_H * d->ny > PLOT_DEFAULT_H ? PLOT_PANEL_H * d->ny
                                                          : PLOT_DEFAULT_H);
  aev_plot_figure f = {a->title ? a->title : base_name(a->trace), panels, d->ny,
                       a->width, height};
  aev_error err = {AEV_OK, ""};
  aev_status st = aev_plot_write(&f, a->out, &err);
  if (st == AEV_ERR_RANGE) { /* the data: values no axis can show */
    cli_error(cmd, "%s: %s", a->trace, err.message);
    rc = CLI_EXIT_INPUT;
  } else if (st != AEV_OK) {
    cli_error(cmd, "%s", err.message);
    rc = st == AEV_ERR_ARGUMENT ? CLI_EXIT_USAGE : CLI_EXIT_RUN;
  } else {
    printf("wrote %s (%zu points, %d lines)\n", a->out, points, n_series);
  }
  lines_free(&g);
  return rc;
}

static int check_ids(const cli_command *cmd, const plot_args *a,
                     const plot_data *d) {
  if (!d->has_id) return 0;
  if (a->ids) {
    for (int k = 0; k < d->n_sel; k++)
      if (d->sel_rows[k] == 0)
        return cli_usage_error(cmd, "--ids: no rows for id '%s' in %s",
                               d->sel[k], a->trace);
    return 0;
  }
  size_t n_ids = aev_table_id_count(d->t);
  if (n_ids > (size_t)a->max_lines)
    cli_error(cmd,
              "plotting the first %d of %zu ids; %zu left out (use "
              "--max-lines or --ids, or --points for a table of one row per "
              "vehicle)",
              a->max_lines, n_ids, n_ids - (size_t)a->max_lines);
  return 0;
}

static int plot_main(const cli_command *cmd, int argc, char **argv) {
  plot_args a = {NULL, NULL, "time_s",           NULL,
                 NULL, NULL, PLOT_DEFAULT_LINES, PLOT_DEFAULT_W,
                 0,    0};
  const char *pos[1] = {NULL};
  char *ylist = NULL, *idlist = NULL, *ynames[PLOT_MAX_Y];
  int n_pos = 0, ny = 0, rc;
  plot_data d;
  memset(&d, 0, sizeof d);
  rc = cli_parse_args(cmd, argc, argv, plot_option, &a, pos, 1, &n_pos);
  if (rc != 0) return rc < 0 ? 0 : rc;
  if (n_pos == 0) return cli_usage_error(cmd, "missing the CSV file to plot");
  a.trace = pos[0];
  if (!a.y) return cli_usage_error(cmd, "missing required option --y COL");
  if (!a.out) return cli_usage_error(cmd, "missing required option --out FILE");
  if ((rc = cli_refuse_clobber(cmd, "--out", a.out, "input", a.trace)) != 0)
    return rc;
  ylist = malloc(strlen(a.y) + 1);
  idlist = a.ids ? malloc(strlen(a.ids) + 1) : NULL;
  if (!ylist || (a.ids && !idlist)) {
    cli_error(cmd, "out of memory");
    rc = CLI_EXIT_RUN;
    goto done;
  }
  strcpy(ylist, a.y);
  if ((rc = split_list(cmd, "y", ylist, ynames, PLOT_MAX_Y, &ny)) != 0)
    goto done;
  if (a.ids) {
    strcpy(idlist, a.ids);
    if ((rc = split_list(cmd, "ids", idlist, d.sel, PLOT_MAX_IDS, &d.n_sel)) !=
        0)
      goto done;
  }
  aev_error err = {AEV_OK, ""};
  if (aev_table_open(a.trace, &d.t, &err) != AEV_OK) {
    rc = table_error(cmd, &err);
    goto done;
  }
  if ((rc = resolve_columns(cmd, &a, ynames, ny, &d)) != 0 ||
      (rc = read_rows(cmd, &a, &d)) != 0)
    goto done;
  if (aev_table_row_count(d.t) == 0 && aev_table_skipped_count(d.t) == 0) {
    cli_error(cmd, "%s: no data rows after the header", a.trace);
    rc = CLI_EXIT_INPUT;
    goto done;
  }
  if ((rc = check_ids(cmd, &a, &d)) != 0) goto done;
  rc = draw(cmd, &a, &d);
done:
  free(ylist);
  free(idlist);
  aev_table_free(&d.t);
  return rc;
}

static const cli_option plot_options[] = {
    {"y", CLI_OPT_Y, "COL[,COL...]",
     "the columns to plot, one panel each (up to 8); NAME also finds the "
     "column NAME_UNIT, e.g. speed finds speed_mps",
     "required"},
    {"x", CLI_OPT_X, "COL", "the column on the x axis", "time_s"},
    {"ids", CLI_OPT_IDS, "ID[,ID...]",
     "the vehicles to plot, one line each (files with an id column; up to 64)",
     "the first --max-lines ids"},
    {"max-lines", CLI_OPT_MAX_LINES, "N",
     "at most N vehicles, the first in the file, 1 to 64", "10"},
    {"points", CLI_OPT_POINTS, NULL,
     "draw every row as a point of one series, the id column ignored: for "
     "tables of one row per vehicle (vehicles.csv, vehicles-counted.csv)",
     "off: lines, one per id"},
    {"title", CLI_OPT_TITLE, "TEXT", "the figure's title", "the file name"},
    {"width", CLI_OPT_WIDTH, "PX", "figure width in pixels, 100 to 10000",
     "1000"},
    {"height", CLI_OPT_HEIGHT, "PX", "figure height in pixels, 100 to 10000",
     "600, or 320 per panel"},
    {"out", CLI_OPT_OUT, "FILE",
     "the figure to write: FILE.png or FILE.svg (the same size in points)",
     "required"},
    CLI_OPTION_END};

const cli_command cli_cmd_plot = {
    "plot",
    "plot columns of a trace CSV (PNG or SVG)",
    "TRACE.csv --y COL[,COL...] --out FILE.png|FILE.svg [options]",
    "Plots columns of a CSV file that aevsim wrote (a cycle --trace, a SUMO "
    "run's soc-trace.csv, ...) against --x: one panel per --y column, with the "
    "unit from the column name on the axis. When the file has an id column, "
    "each vehicle is a line of its own. Prints one line on success: wrote "
    "FILE (N points, K lines), counted over all panels. Exit status 1 means "
    "the figure could not be written, 3 that the CSV file could not be "
    "read.",
    plot_options,
    "  aevsim plot out/udds-trace.csv --y speed,soc --out udds.png\n"
    "  aevsim plot out/grid/soc-trace.csv --y soc --ids car0,car1 --out "
    "soc.svg\n"
    "  aevsim plot out/compare/vehicles-counted.csv --x distance_m --y "
    "wh_per_km --points --out wh.png",
    plot_main};
