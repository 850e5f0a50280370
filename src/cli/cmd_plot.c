/* cmd_plot.c - `aevsim plot`: a figure of columns of a CSV file that aevsim
 * wrote (a cycle trace, SUMO's soc-trace.csv, vehicles.csv), one panel per
 * column, one line per vehicle when the file has an id column.
 *
 * The file is read line by line (getline, so no line is too long) and only
 * the plotted columns are kept; the other columns are never parsed, so a
 * text column such as `limits` only matters when it is asked for. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aev/plot.h"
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
    items[(*n)++] = p;
    if (!comma) return 0;
    p = comma + 1;
  }
}

/* ---- columns and units ---- */

static const struct {
  const char *suffix, *unit;
} units[] = {{"mps2", "m/s²"}, {"mps", "m/s"},     {"s", "s"}, {"m", "m"},
             {"nm", "N·m"},    {"radps", "rad/s"}, {"a", "A"}, {"v", "V"},
             {"w", "W"},       {"n", "N"}};

static const char *unit_of(const char *suffix) {
  for (size_t i = 0; i < sizeof units / sizeof units[0]; i++)
    if (strcmp(units[i].suffix, suffix) == 0) return units[i].unit;
  return NULL;
}

/* "speed_mps" -> "speed (m/s)"; a name without a unit suffix stays. */
static void axis_label(const char *col, char *buf, size_t size) {
  const char *us = strrchr(col, '_');
  const char *unit = us && us > col ? unit_of(us + 1) : NULL;
  if (unit)
    snprintf(buf, size, "%.*s (%s)", (int)(us - col), col, unit);
  else
    snprintf(buf, size, "%s", col);
}

typedef struct {
  char **names;
  int n;
  int id; /* index of the "id" column, or -1 */
} csv_header;

static void list_columns(const csv_header *h, char *buf, size_t size) {
  size_t len = 0;
  buf[0] = '\0';
  for (int i = 0; i < h->n && len + 1 < size; i++) {
    int w = snprintf(buf + len, size - len, "%s%s", i ? ", " : "", h->names[i]);
    if (w < 0) break;
    len += (size_t)w;
  }
  if (len >= size && size > 4) strcpy(buf + size - 4, "...");
}

/* The column called name, or name_UNIT; a usage error if none or several. */
static int find_column(const cli_command *cmd, const char *opt,
                       const csv_header *h, const char *name, int *out) {
  int found = -1, n_found = 0;
  size_t len = strlen(name);
  char cols[512];
  for (int i = 0; i < h->n; i++)
    if (strcmp(h->names[i], name) == 0) {
      *out = i;
      return 0;
    }
  for (int i = 0; i < h->n; i++) {
    const char *c = h->names[i];
    if (strncmp(c, name, len) == 0 && c[len] == '_' && unit_of(c + len + 1)) {
      if (n_found++ == 0) found = i;
    }
  }
  if (n_found == 1) {
    *out = found;
    return 0;
  }
  list_columns(h, cols, sizeof cols);
  if (n_found > 1)
    return cli_usage_error(cmd, "--%s %s: several columns match (columns: %s)",
                           opt, name, cols);
  return cli_usage_error(cmd, "--%s: unknown column '%s' (columns: %s)", opt,
                         name, cols);
}

/* ---- reading ---- */

/* Splits line in place at commas; *fields grows as needed. Returns the
 * number of fields or -1 when out of memory. */
static int split_fields(char *line, char ***fields, size_t *cap) {
  size_t n = 0;
  for (char *p = line;;) {
    if (n == *cap) {
      size_t c = *cap ? 2 * *cap : 32;
      char **f = realloc(*fields, c * sizeof *f);
      if (!f) return -1;
      *fields = f;
      *cap = c;
    }
    (*fields)[n++] = p;
    char *comma = strchr(p, ',');
    if (!comma) break;
    *comma = '\0';
    p = comma + 1;
  }
  return n > INT32_MAX ? -1 : (int)n;
}

static void chomp(char *line) {
  size_t n = strlen(line);
  while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r'))
    line[--n] = '\0';
}

/* Distinct vehicle ids, in order of appearance, with a hash index. */
typedef struct {
  char **names;
  size_t n, cap;
  size_t *slot; /* index + 1, 0 = free */
  size_t n_slots;
} id_table;

static size_t id_hash(const char *s) {
  size_t h = 1469598103934665603u;
  for (; *s; s++)
    h = (h ^ (unsigned char)*s) * 1099511628211u;
  return h;
}

static int id_grow(id_table *t) {
  size_t ns = t->n_slots ? 2 * t->n_slots : 256;
  size_t *slot = calloc(ns, sizeof *slot);
  if (!slot) return -1;
  for (size_t i = 0; i < t->n; i++) {
    size_t k = id_hash(t->names[i]) & (ns - 1);
    while (slot[k])
      k = (k + 1) & (ns - 1);
    slot[k] = i + 1;
  }
  free(t->slot);
  t->slot = slot;
  t->n_slots = ns;
  return 0;
}

/* The index of s, added if new; -1 when out of memory. */
static long id_intern(id_table *t, const char *s) {
  if (2 * (t->n + 1) > t->n_slots && id_grow(t) != 0) return -1;
  size_t k = id_hash(s) & (t->n_slots - 1);
  while (t->slot[k]) {
    if (strcmp(t->names[t->slot[k] - 1], s) == 0) return (long)t->slot[k] - 1;
    k = (k + 1) & (t->n_slots - 1);
  }
  if (t->n == t->cap) {
    size_t c = t->cap ? 2 * t->cap : 64;
    char **names = realloc(t->names, c * sizeof *names);
    if (!names) return -1;
    t->names = names;
    t->cap = c;
  }
  size_t len = strlen(s) + 1;
  char *copy = malloc(len);
  if (!copy) return -1;
  memcpy(copy, s, len);
  t->names[t->n] = copy;
  t->slot[k] = ++t->n;
  return (long)t->n - 1;
}

static void id_free(id_table *t) {
  for (size_t i = 0; i < t->n; i++)
    free(t->names[i]);
  free(t->names);
  free(t->slot);
  memset(t, 0, sizeof *t);
}

/* The kept rows: x, the plotted columns and the line (vehicle) of each. */
typedef struct {
  size_t n, cap;
  double *x, *y[PLOT_MAX_Y];
  int *line;
} row_store;

static int rows_push(row_store *r, int ny, double x, const double *y,
                     int line) {
  if (r->n == r->cap) {
    size_t c = r->cap ? 2 * r->cap : 4096;
    double *nx = realloc(r->x, c * sizeof *nx);
    if (!nx) return -1;
    r->x = nx;
    for (int k = 0; k < ny; k++) {
      double *p = realloc(r->y[k], c * sizeof *p);
      if (!p) return -1;
      r->y[k] = p;
    }
    int *nl = realloc(r->line, c * sizeof *nl);
    if (!nl) return -1;
    r->line = nl;
    r->cap = c;
  }
  r->x[r->n] = x;
  for (int k = 0; k < ny; k++)
    r->y[k][r->n] = y[k];
  r->line[r->n] = line;
  r->n++;
  return 0;
}

static void rows_free(row_store *r) {
  free(r->x);
  for (int k = 0; k < PLOT_MAX_Y; k++)
    free(r->y[k]);
  free(r->line);
  memset(r, 0, sizeof *r);
}

/* A number; an empty cell (aevsim writes one for a missing value) is NaN. */
static int parse_value(const char *s, double *out) {
  while (*s == ' ')
    s++;
  if (*s == '\0') {
    *out = NAN;
    return 0;
  }
  char *end = NULL;
  errno = 0;
  double v = strtod(s, &end);
  if (end == s) return -1;
  while (*end == ' ')
    end++;
  if (*end != '\0') return -1;
  *out = v;
  return 0;
}

/* Everything read from the file and chosen by the options. */
typedef struct {
  csv_header h;
  char *header_line;
  int xcol, ycol[PLOT_MAX_Y], ny;
  /* lines: with --ids the listed ids, else the first --max-lines ids */
  char *sel[PLOT_MAX_IDS];
  int n_sel;
  size_t sel_rows[PLOT_MAX_IDS];
  id_table ids;
  size_t rows_left_out;
  row_store rows;
} plot_data;

static int read_header(const cli_command *cmd, FILE *fp, const char *path,
                       plot_data *d) {
  size_t cap = 0, fcap = 0;
  char **fields = NULL;
  errno = 0;
  if (getline(&d->header_line, &cap, fp) < 0) {
    if (ferror(fp))
      cli_error(cmd, "%s: cannot read: %s", path, strerror(errno));
    else
      cli_error(cmd, "%s: empty file (expected a header line of column names)",
                path);
    return CLI_EXIT_INPUT;
  }
  chomp(d->header_line);
  int n = split_fields(d->header_line, &fields, &fcap);
  if (n < 0) {
    free(fields);
    cli_error(cmd, "out of memory");
    return CLI_EXIT_RUN;
  }
  d->h.names = fields;
  d->h.n = n;
  d->h.id = -1;
  for (int i = 0; i < n; i++) {
    if (fields[i][0] == '\0') {
      cli_error(cmd, "%s:1: column %d has no name", path, i + 1);
      return CLI_EXIT_INPUT;
    }
    if (strcmp(fields[i], "id") == 0 && d->h.id < 0) d->h.id = i;
  }
  return 0;
}

static int resolve_columns(const cli_command *cmd, const plot_args *a,
                           char **ynames, int ny, plot_data *d) {
  int rc;
  if ((rc = find_column(cmd, "x", &d->h, a->x, &d->xcol)) != 0) return rc;
  for (int k = 0; k < ny; k++)
    if ((rc = find_column(cmd, "y", &d->h, ynames[k], &d->ycol[k])) != 0)
      return rc;
  d->ny = ny;
  if (d->h.id >= 0) {
    if (d->xcol == d->h.id)
      return cli_usage_error(cmd, "--x: the id column holds names, not "
                                  "numbers");
    for (int k = 0; k < ny; k++)
      if (d->ycol[k] == d->h.id)
        return cli_usage_error(cmd, "--y: the id column holds names, not "
                                    "numbers");
  } else if (a->ids) {
    return cli_usage_error(cmd, "--ids: %s has no id column", a->trace);
  }
  return 0;
}

/* The line (vehicle) a row belongs to, or -1 to leave it out. */
static int row_line(const plot_args *a, plot_data *d, const char *id,
                    int *oom) {
  if (d->h.id < 0) return 0;
  if (a->ids) {
    for (int k = 0; k < d->n_sel; k++)
      if (strcmp(d->sel[k], id) == 0) return k;
    return -1;
  }
  long i = id_intern(&d->ids, id);
  if (i < 0) {
    *oom = 1;
    return -1;
  }
  return i < a->max_lines ? (int)i : -1;
}

static int read_rows(const cli_command *cmd, const plot_args *a, FILE *fp,
                     const char *path, plot_data *d) {
  char *line = NULL, **fields = NULL;
  size_t cap = 0, fcap = 0;
  long lineno = 1;
  int rc = 0;
  for (;;) {
    errno = 0;
    if (getline(&line, &cap, fp) < 0) {
      if (ferror(fp)) {
        cli_error(cmd, "%s: cannot read: %s", path, strerror(errno));
        rc = CLI_EXIT_INPUT;
      }
      break;
    }
    lineno++;
    chomp(line);
    if (line[0] == '\0') continue; /* a blank line, e.g. at the end */
    int n = split_fields(line, &fields, &fcap);
    if (n < 0) {
      cli_error(cmd, "out of memory");
      rc = CLI_EXIT_RUN;
      break;
    }
    if (n != d->h.n) {
      cli_error(cmd, "%s:%ld: %d fields, but the header has %d columns", path,
                lineno, n, d->h.n);
      rc = CLI_EXIT_INPUT;
      break;
    }
    int oom = 0;
    int ln = row_line(a, d, d->h.id >= 0 ? fields[d->h.id] : "", &oom);
    if (oom) {
      cli_error(cmd, "out of memory");
      rc = CLI_EXIT_RUN;
      break;
    }
    if (ln < 0) {
      d->rows_left_out++;
      continue;
    }
    double x, y[PLOT_MAX_Y];
    int bad = parse_value(fields[d->xcol], &x) != 0 ? d->xcol : -1;
    for (int k = 0; k < d->ny && bad < 0; k++)
      if (parse_value(fields[d->ycol[k]], &y[k]) != 0) bad = d->ycol[k];
    if (bad >= 0) {
      cli_error(cmd, "%s:%ld:%d: column '%s': '%s' is not a number", path,
                lineno, bad + 1, d->h.names[bad], fields[bad]);
      rc = CLI_EXIT_INPUT;
      break;
    }
    if (rows_push(&d->rows, d->ny, x, y, ln) != 0) {
      cli_error(cmd, "out of memory");
      rc = CLI_EXIT_RUN;
      break;
    }
    if (a->ids) d->sel_rows[ln]++;
  }
  free(line);
  free(fields);
  return rc;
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

static int group_lines(const plot_data *d, int n_lines, line_set *g) {
  size_t n = d->rows.n;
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
    g->count[d->rows.line[i]]++;
  for (int l = 1; l < n_lines; l++)
    g->start[l] = g->start[l - 1] + g->count[l - 1];
  size_t *next = calloc((size_t)n_lines, sizeof *next);
  if (!next) return -1;
  memcpy(next, g->start, (size_t)n_lines * sizeof *next);
  for (size_t i = 0; i < n; i++) {
    size_t j = next[d->rows.line[i]]++;
    g->x[j] = d->rows.x[i];
    for (int k = 0; k < d->ny; k++)
      g->y[k][j] = d->rows.y[k][i];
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
  if (d->h.id >= 0 && a->ids)
    n_lines = d->n_sel;
  else if (d->h.id >= 0)
    n_lines = d->ids.n < (size_t)a->max_lines ? (int)d->ids.n : a->max_lines;
  line_set g;
  aev_plot_series series[PLOT_MAX_Y * PLOT_MAX_IDS];
  aev_plot_panel panels[PLOT_MAX_Y];
  char ylabel[PLOT_MAX_Y][160], xlabel[160];
  size_t points = 0;
  int rc = 0, n_series = 0;
  if (group_lines(d, n_lines, &g) != 0) {
    lines_free(&g);
    cli_error(cmd, "out of memory");
    return CLI_EXIT_RUN;
  }
  for (int l = 0; l < n_lines; l++)
    g.label[l] = d->h.id < 0 ? NULL : a->ids ? d->sel[l] : d->ids.names[l];
  axis_label(d->h.names[d->xcol], xlabel, sizeof xlabel);
  memset(panels, 0, sizeof panels);
  for (int k = 0; k < d->ny; k++) {
    size_t panel_points = 0;
    aev_plot_panel *p = &panels[k];
    axis_label(d->h.names[d->ycol[k]], ylabel[k], sizeof ylabel[k]);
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
      s->style = (l / 8) % 2 ? AEV_PLOT_DASHED : AEV_PLOT_LINE;
      s->color = l;
      panel_points += finite_points(s->x, s->y, s->n);
    }
    if (panel_points == 0) {
      cli_error(cmd, "%s: no row has numbers in both '%s' and '%s' to plot",
                a->trace, d->h.names[d->xcol], d->h.names[d->ycol[k]]);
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
  if (st != AEV_OK) {
    cli_error(cmd, "%s", err.message);
    rc = st == AEV_ERR_ARGUMENT ? CLI_EXIT_USAGE : CLI_EXIT_RUN;
  } else {
    printf("wrote %s (%zu points, %d lines)\n", a->out, points, n_series);
  }
  lines_free(&g);
  return rc;
}

static int check_ids(const cli_command *cmd, const plot_args *a, plot_data *d) {
  if (d->h.id < 0) return 0;
  if (a->ids) {
    for (int k = 0; k < d->n_sel; k++)
      if (d->sel_rows[k] == 0)
        return cli_usage_error(cmd, "--ids: no rows for id '%s' in %s",
                               d->sel[k], a->trace);
    return 0;
  }
  if (d->ids.n > (size_t)a->max_lines)
    cli_error(cmd,
              "plotting the first %d of %zu ids; %zu left out (use "
              "--max-lines or --ids)",
              a->max_lines, d->ids.n, d->ids.n - (size_t)a->max_lines);
  return 0;
}

static int plot_main(const cli_command *cmd, int argc, char **argv) {
  plot_args a = {NULL, NULL, "time_s",           NULL,
                 NULL, NULL, PLOT_DEFAULT_LINES, PLOT_DEFAULT_W,
                 0};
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
  FILE *fp = NULL;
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
  fp = fopen(a.trace, "r");
  if (!fp) {
    cli_error(cmd, "%s: cannot open: %s", a.trace, strerror(errno));
    rc = CLI_EXIT_INPUT;
    goto done;
  }
  if ((rc = read_header(cmd, fp, a.trace, &d)) != 0 ||
      (rc = resolve_columns(cmd, &a, ynames, ny, &d)) != 0 ||
      (rc = read_rows(cmd, &a, fp, a.trace, &d)) != 0)
    goto done;
  if (d.rows.n == 0 && d.rows_left_out == 0) {
    cli_error(cmd, "%s: no data rows after the header", a.trace);
    rc = CLI_EXIT_INPUT;
    goto done;
  }
  if ((rc = check_ids(cmd, &a, &d)) != 0) goto done;
  rc = draw(cmd, &a, &d);
done:
  if (fp) fclose(fp);
  free(ylist);
  free(idlist);
  free(d.header_line);
  free(d.h.names);
  id_free(&d.ids);
  rows_free(&d.rows);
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
    "soc.svg",
    plot_main};
