/* io/epa_csv.c - the EPA BEV dynamometer results CSV (aev/epa.h), and the
 * US customary to SI conversions its users need.
 *
 * Parsing. Lines are read whole into a growing buffer (no length limit); a
 * NUL byte means the file is not text. A field is either unquoted (its text,
 * trimmed of spaces and tabs) or starts with '"' and runs to the next lone
 * '"', with "" standing for a quote; only blanks may follow the closing quote.
 * A quoted field must close on its line: make and model names never span
 * lines, and an open quote is far more often a typo, which is then reported
 * on the line that has it instead of swallowing the rest of the file.
 *
 * The header is the first line that is not blank or a '#' comment. It is a
 * header when at least one of its fields is a known column name; otherwise
 * the file is not this layout (or has no header) and is rejected. Columns are
 * found by name, so their order does not matter and unknown columns are
 * ignored; a known column given twice is an error, as the loader could not
 * know which to use.
 *
 * Errors read "FILE:LINE: column 'NAME': ...", NAME as written in the header,
 * so that the user can find the cell. Numbers are read with strtod (C locale
 * decimal point) and must use the whole field. */
#include "aev/epa.h"
#include "aev/units.h"
#include "io/fsutil.h"
#include "strutil.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The road load must stay positive over the speeds of the test cycles (US06
 * peaks at 80.3 mph), with a margin. */
#define ROAD_LOAD_CHECK_MPH 100.0

double aev_lbf_to_n(double lbf) {
  return lbf * AEV_N_PER_LBF;
}
double aev_mph_to_mps(double mph) {
  return mph * AEV_MPS_PER_MPH;
}
double aev_lb_to_kg(double lb) {
  return lb * AEV_KG_PER_LB;
}

void aev_epa_road_load_si(const aev_epa_row *r, double *a_n,
                          double *b_n_per_mps, double *c_n_per_mps2) {
  if (a_n != NULL) *a_n = r->a_lbf * AEV_N_PER_LBF;
  if (b_n_per_mps != NULL)
    *b_n_per_mps = r->b_lbf_per_mph * AEV_N_PER_LBF / AEV_MPS_PER_MPH;
  if (c_n_per_mps2 != NULL)
    *c_n_per_mps2 =
        r->c_lbf_per_mph2 * AEV_N_PER_LBF / (AEV_MPS_PER_MPH * AEV_MPS_PER_MPH);
}

aev_cycle_wheel_energy aev_epa_wheel_energy(const aev_epa_row *row,
                                            const aev_cycle *c) {
  double a_n, b_n, c_n;
  aev_epa_road_load_si(row, &a_n, &b_n, &c_n);
  double m = aev_lb_to_kg(row->etw_lb), dt = aev_cycle_dt_s(c);
  const double *v = aev_cycle_speed_mps(c);
  size_t n = aev_cycle_length(c);
  double pos = 0.0, neg = 0.0, peak = 0.0;
  for (size_t i = 1; i < n; i++) {
    double va = 0.5 * (v[i - 1] + v[i]), acc = (v[i] - v[i - 1]) / dt;
    double f = va > 0.0 ? a_n + b_n * va + c_n * va * va + m * acc : m * acc;
    if (f * va > peak) peak = f * va;
    double w = f * va * dt;
    if (w > 0.0)
      pos += w;
    else
      neg -= w;
  }
  double mi = aev_cycle_distance_m(c) / AEV_M_PER_MI;
  aev_cycle_wheel_energy e = {pos / 3600.0 / mi, neg / 3600.0 / mi, peak};
  return e;
}

/* ---- columns ---- */

enum {
  COL_MAKE,
  COL_MODEL,
  COL_TEST_ID,
  COL_CONFIG,
  COL_DRIVE,
  COL_RATED_HP,
  COL_ETW,
  COL_A,
  COL_B,
  COL_C,
  COL_UDDS_MPGE,
  COL_HWFET_MPGE,
  COL_UDDS_WH,
  COL_HWFET_WH,
  COL_COUNT
};

/* The columns a file may leave out: the identity of the test (a car that was
 * never tested has none) and the four results (a missing one reads as empty
 * cells in every row: predicted, not compared). */
static int col_optional(int k) {
  return k == COL_TEST_ID || k == COL_CONFIG || k >= COL_UDDS_MPGE;
}

static const char *const col_names[COL_COUNT] = {"make",
                                                 "model",
                                                 "test_vehicle_id",
                                                 "config",
                                                 "drive",
                                                 "rated_hp",
                                                 "etw_lb",
                                                 "target_a_lbf",
                                                 "target_b_lbf_per_mph",
                                                 "target_c_lbf_per_mph2",
                                                 "udds_mpge_unadj",
                                                 "hwfet_mpge_unadj",
                                                 "udds_wh_per_mi_ac",
                                                 "hwfet_wh_per_mi_ac"};

/* ---- the reader ---- */

typedef struct {
  FILE *fp;
  const char *path;
  char *buf;
  size_t cap;
  size_t line; /* of the line in buf, from 1 */
  char **fields;
  size_t nfields, fields_cap;
  char sep;
  size_t header_line, header_fields;
  size_t index[COL_COUNT];     /* field of each column */
  const char *name[COL_COUNT]; /* as written in the header */
  char *header;                /* a copy of the header line's fields */
} epa_reader;

/* Reads the next line into r->buf from offset len (0: a new line; more: the
 * continuation of a quoted cell), without its "\n" or "\r\n". Returns 1 on
 * a line, 0 at the end of the file, or the failure status (err is set). */
static int read_line_at(epa_reader *r, size_t len, aev_status *st,
                        aev_error *err) {
  int c;
  while ((c = getc(r->fp)) != EOF && c != '\n') {
    /* Control bytes other than tab (and the '\r' of "\r\n", checked
     * below) do not occur in text: binary data, or '\r'-only line ends. */
    if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7f) {
      *st = aev__not_text(err, r->path, r->line + 1, (unsigned char)c, r->buf,
                          len);
      return -1;
    }
    if (len > 0 && r->buf[len - 1] == '\r') {
      *st = aev_error_set(err, AEV_ERR_PARSE,
                          "%s:%zu: not a text CSV file ('\\r' inside a line: "
                          "save it with \"\\n\" or \"\\r\\n\" line ends)",
                          r->path, r->line + 1);
      return -1;
    }
    if (len + 1 >= r->cap) {
      size_t cap = r->cap != 0 ? 2 * r->cap : 256;
      char *buf = cap > r->cap ? realloc(r->buf, cap) : NULL;
      if (buf == NULL) {
        *st = aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory",
                            r->path, r->line + 1);
        return -1;
      }
      r->buf = buf;
      r->cap = cap;
    }
    r->buf[len++] = (char)c;
  }
  if (ferror(r->fp)) {
    *st = aev_error_set(err, AEV_ERR_IO, "%s:%zu: read error: %s", r->path,
                        r->line + 1, strerror(errno));
    return -1;
  }
  if (c == EOF && len == 0) return 0;
  if (c == EOF && r->buf != NULL && len > 0 && r->buf[len - 1] == '\n')
    return 0;           /* nothing after the line break inside a quoted cell */
  if (r->buf == NULL) { /* an empty first line */
    r->buf = malloc(1);
    if (r->buf == NULL) {
      *st = aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", r->path);
      return -1;
    }
    r->cap = 1;
  }
  if (len > 0 && r->buf[len - 1] == '\r') len--;
  r->buf[len] = '\0';
  r->line++;
  if (r->line == 1 && strncmp(r->buf, "\xEF\xBB\xBF", 3) == 0)
    memmove(r->buf, r->buf + 3, len - 2); /* a UTF-8 byte order mark */
  return 1;
}

static int read_line(epa_reader *r, aev_status *st, aev_error *err) {
  return read_line_at(r, 0, st, err);
}

static int is_content(const char *line) {
  while (*line == ' ' || *line == '\t')
    line++;
  return *line != '\0' && *line != '#';
}

static int is_blank(char c, char sep) {
  return (c == ' ' || c == '\t') && c != sep;
}

/* Does line end inside a quoted field? As split reads it: a quote opens a
 * field only at its start (after blanks); "" inside is one quote. */
static int ends_in_quote(const char *line, char sep) {
  const char *p = line;
  for (;;) {
    while (is_blank(*p, sep))
      p++;
    if (*p == '"') {
      for (p++;; p++) {
        if (*p == '\0') return 1;
        if (*p == '"' && p[1] == '"')
          p++;
        else if (*p == '"')
          break;
      }
      p++;
    }
    while (*p != '\0' && *p != sep)
      p++;
    if (*p == '\0') return 0;
    p++;
  }
}

/* A record whose quoted cell holds line breaks (RFC 4180) spans lines: they
 * are joined into r->buf with '\n'. Bounded, as a stray quote would
 * otherwise take the rest of the file into one cell. */
#define MAX_RECORD_LINES 100

static aev_status join_quoted_lines(epa_reader *r, size_t first_line,
                                    aev_error *err) {
  aev_status st = AEV_OK;
  while (ends_in_quote(r->buf, r->sep)) {
    if (r->line - first_line + 1 >= MAX_RECORD_LINES)
      return aev_error_set(err, AEV_ERR_PARSE,
                           "%s:%zu: a quoted field that starts on this line "
                           "is still open %d lines later: a quote is likely "
                           "unmatched",
                           r->path, first_line, MAX_RECORD_LINES);
    size_t len = strlen(r->buf);
    if (len + 2 > r->cap) {
      char *buf = realloc(r->buf, len + 256);
      if (buf == NULL)
        return aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory",
                             r->path, r->line);
      r->buf = buf;
      r->cap = len + 256;
    }
    r->buf[len] = '\n';
    r->buf[len + 1] = '\0';
    int rc = read_line_at(r, len + 1, &st, err);
    if (rc < 0) return st;
    if (rc == 0) { /* the file ends inside it: split says so */
      r->buf[len] = '\0';
      return AEV_OK;
    }
  }
  return AEV_OK;
}

/* The header's name of field i, for messages. */
static const char *field_name(const epa_reader *r, size_t i) {
  for (int k = 0; k < COL_COUNT; k++) {
    if (r->name[k] != NULL && r->index[k] == i) return r->name[k];
  }
  return NULL;
}

static aev_status push_field(epa_reader *r, char *field, aev_error *err) {
  if (r->nfields == r->fields_cap) {
    size_t cap = r->fields_cap != 0 ? 2 * r->fields_cap : 16;
    char **fields = realloc(r->fields, cap * sizeof *fields);
    if (fields == NULL)
      return aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory", r->path,
                           r->line);
    r->fields = fields;
    r->fields_cap = cap;
  }
  r->fields[r->nfields++] = field;
  return AEV_OK;
}

/* Splits r->buf in place into unquoted, trimmed fields. */
static aev_status split(epa_reader *r, aev_error *err) {
  r->nfields = 0;
  char *p = r->buf;
  for (;;) {
    while (is_blank(*p, r->sep))
      p++;
    char *field = p;
    aev_status st;
    if (*p == '"') {
      char *in;
      int how = aev__csv_unquote(p, r->sep, &in);
      if (how != AEV__QUOTE_OK) {
        const char *name = field_name(r, r->nfields);
        char col[160] = "";
        if (name != NULL) snprintf(col, sizeof col, " (column '%s')", name);
        if (how == AEV__QUOTE_OPEN)
          return aev_error_set(err, AEV_ERR_PARSE,
                               "%s:%zu: field %zu%s: unterminated quote: a "
                               "field that starts with '\"' must end with "
                               "'\"', and the file ends inside it",
                               r->path, r->line, r->nfields + 1, col);
        return aev_error_set(err, AEV_ERR_PARSE,
                             "%s:%zu: field %zu%s: unexpected '%c' after the "
                             "closing quote (write a quote inside a quoted "
                             "field as \"\")",
                             r->path, r->line, r->nfields + 1, col, *in);
      }
      const int more = *in == r->sep;
      /* blanks inside the quotes too: " 5500 " is 5500 */
      while (*field == ' ' || *field == '\t')
        field++;
      char *stop = field + strlen(field);
      while (stop > field && (stop[-1] == ' ' || stop[-1] == '\t'))
        stop--;
      *stop = '\0';
      if ((st = push_field(r, field, err)) != AEV_OK) return st;
      if (!more) return AEV_OK;
      p = in + 1;
    } else {
      char *end = p;
      while (*end != '\0' && *end != r->sep)
        end++;
      const int more = *end == r->sep;
      char *stop = end;
      while (stop > field && is_blank(stop[-1], r->sep))
        stop--;
      *stop = '\0';
      if ((st = push_field(r, field, err)) != AEV_OK) return st;
      if (!more) return AEV_OK;
      p = end + 1;
    }
  }
}

/* The separator: ',' unless the header has none outside quotes; then a tab,
 * else ';' (as a spreadsheet in a decimal-comma locale writes). */
static char find_separator(const char *line) {
  int quoted = 0, tab = 0, semicolon = 0;
  for (const char *p = line; *p != '\0'; p++) {
    if (*p == '"') quoted = !quoted;
    if (quoted) continue;
    if (*p == ',') return ',';
    tab = tab || *p == '\t';
    semicolon = semicolon || *p == ';';
  }
  return tab ? '\t' : (semicolon ? ';' : ',');
}

/* The separator a spreadsheet's "sep=X" line names (X one of , ; tab |),
 * or '\0' for another line. A sheet saved again pads the line with more
 * separators ("sep=,,,,"), which are accepted. */
static char sep_line(const char *line) {
  if ((line[0] | 0x20) != 's' || (line[1] | 0x20) != 'e' ||
      (line[2] | 0x20) != 'p' || line[3] != '=' || line[4] == '\0' ||
      strchr(",;\t|", line[4]) == NULL)
    return '\0';
  for (const char *p = line + 5; *p != '\0'; p++)
    if (*p != line[4]) return '\0';
  return line[4];
}

static aev_status read_header(epa_reader *r, aev_error *err) {
  aev_status st = AEV_OK;
  int rc;
  while ((rc = read_line(r, &st, err)) == 1 && !is_content(r->buf)) {
  }
  if (rc < 0) return st;
  if (rc == 0)
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s: empty file: expected a header line naming the "
                         "columns (make, model, ..., hwfet_wh_per_mi_ac)",
                         r->path);
  /* A spreadsheet's "sep=;" line names the separator; the header follows. */
  const char sep = sep_line(r->buf);
  if (sep != '\0') {
    while ((rc = read_line(r, &st, err)) == 1 && !is_content(r->buf)) {
    }
    if (rc < 0) return st;
    if (rc == 0)
      return aev_error_set(err, AEV_ERR_PARSE,
                           "%s: no header after the \"sep=%c\" line", r->path,
                           sep);
    r->sep = sep;
  } else {
    r->sep = find_separator(r->buf);
  }
  r->header_line = r->line;
  if ((st = join_quoted_lines(r, r->line, err)) != AEV_OK) return st;
  /* Keep the header's text: the names are used in every later message. */
  const size_t len = strlen(r->buf) + 1;
  r->header = malloc(len);
  if (r->header == NULL)
    return aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", r->path);
  memcpy(r->header, r->buf, len);
  char *line = r->buf;
  r->buf = r->header; /* split the copy */
  st = split(r, err);
  r->buf = line;
  if (st != AEV_OK) return st;
  r->header_fields = r->nfields;

  int known = 0;
  for (size_t i = 0; i < r->nfields; i++) {
    for (int k = 0; k < COL_COUNT; k++) {
      if (!aev__str_ieq(r->fields[i], col_names[k])) continue;
      if (r->name[k] != NULL)
        return aev_error_set(err, AEV_ERR_PARSE,
                             "%s:%zu: column '%s' appears twice in the header "
                             "(fields %zu and %zu)",
                             r->path, r->line, col_names[k], r->index[k] + 1,
                             i + 1);
      r->index[k] = i;
      r->name[k] = r->fields[i];
      known++;
    }
  }
  if (known == 0)
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s:%zu: no header: the first line must name the "
                         "columns (make, model, test_vehicle_id, ..., "
                         "hwfet_wh_per_mi_ac), got '%.*s'%s",
                         r->path, r->line, (int)aev__utf8_prefix(r->buf, 60),
                         r->buf,
                         sep != '\0' ? " (its separator is the one the "
                                       "\"sep=\" line above names)"
                                     : "");
  for (int k = 0; k < COL_COUNT; k++) {
    if (r->name[k] != NULL || col_optional(k)) continue;
    int others = 0;
    for (int j = k + 1; j < COL_COUNT; j++)
      others += r->name[j] == NULL && !col_optional(j);
    char more[64] = "";
    if (others > 0)
      snprintf(more, sizeof more, " (and %d other%s)", others,
               others == 1 ? "" : "s");
    return aev_error_set(err, AEV_ERR_MISSING,
                         "%s:%zu: header: missing required column '%s'%s",
                         r->path, r->line, col_names[k], more);
  }
  return AEV_OK;
}

/* ---- one row ---- */

/* Column k's text in the current row; "" for an optional column the header
 * does not have. */
static const char *cell(const epa_reader *r, int k) {
  return r->name[k] != NULL ? r->fields[r->index[k]] : "";
}

static aev_status get_text(const epa_reader *r, int k, char *dst, size_t size,
                           aev_error *err) {
  const char *s = cell(r, k);
  const size_t len = strlen(s);
  if (len >= size)
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s:%zu: column '%s': '%.*s...' has %zu bytes, "
                         "more than the %zu allowed",
                         r->path, r->line, r->name[k],
                         (int)aev__utf8_prefix(s, 40), s, len, size - 1);
  /* a line break inside a quoted text cell (a wrapped name) reads as a
   * space: names are one line in every output and message */
  for (size_t i = 0; i <= len; i++)
    dst[i] = s[i] == '\n' ? ' ' : s[i];
  return AEV_OK;
}

/* The words spreadsheets, R and pandas write for a value that is not there
 * (an optional result only: a required cell must hold its number). */
static int no_value_word(const char *s) {
  static const char *const words[] = {"na",   "n/a", "nan", "null",
                                      "none", "-",   "--",  "#N/A"};
  for (size_t i = 0; i < sizeof words / sizeof *words; i++)
    if (aev__str_ieq(s, words[i])) return 1;
  return 0;
}

/* Reads column k as a finite number; an empty cell (or a no-value word)
 * gives NAN when optional, else AEV_ERR_MISSING. */
static aev_status get_number(const epa_reader *r, int k, int optional,
                             double *x, aev_error *err) {
  const char *s = cell(r, k);
  if (*s == '\0' || (optional && no_value_word(s))) {
    *x = NAN;
    if (optional) return AEV_OK;
    return aev_error_set(err, AEV_ERR_MISSING,
                         "%s:%zu: column '%s': empty, a value is required",
                         r->path, r->line, r->name[k]);
  }
  char *end;
  *x = strtod(s, &end);
  if (end == s || *end != '\0')
    return aev_error_set(
        err, AEV_ERR_PARSE, "%s:%zu: column '%s': '%.*s' is not a number%s",
        r->path, r->line, r->name[k], (int)aev__utf8_prefix(s, 40), s,
        strchr(s, ',') ? " (a decimal comma? write a point)" : "");
  /* strtod would read "0x157c" as 5500 */
  if (aev__hex_like(s))
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s:%zu: column '%s': '%.*s' is not a decimal "
                         "number",
                         r->path, r->line, r->name[k],
                         (int)aev__utf8_prefix(s, 40), s);
  if (!isfinite(*x))
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s:%zu: column '%s': '%.*s' is not a finite number",
                         r->path, r->line, r->name[k],
                         (int)aev__utf8_prefix(s, 40), s);
  return AEV_OK;
}

static aev_status get_int(const epa_reader *r, int k, int *x, aev_error *err) {
  const char *s = cell(r, k);
  if (*s == '\0')
    return aev_error_set(err, AEV_ERR_MISSING,
                         "%s:%zu: column '%s': empty, a value is required",
                         r->path, r->line, r->name[k]);
  char *end;
  errno = 0;
  const long v = strtol(s, &end, 10);
  if (end == s || *end != '\0')
    return aev_error_set(
        err, AEV_ERR_PARSE, "%s:%zu: column '%s': '%.*s' is not an integer",
        r->path, r->line, r->name[k], (int)aev__utf8_prefix(s, 40), s);
  if (errno == ERANGE || v < 0 || v > INT_MAX)
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s:%zu: column '%s': %.40s is out of range "
                         "(0 to %d)",
                         r->path, r->line, r->name[k], s, INT_MAX);
  *x = (int)v;
  return AEV_OK;
}

/* x must be > 0 (strict) or >= 0; NAN (an empty optional cell) passes. */
static aev_status check_sign(const epa_reader *r, int k, double x, int strict,
                             const char *what, aev_error *err) {
  if (isnan(x) || (strict ? x > 0.0 : x >= 0.0)) return AEV_OK;
  return aev_error_set(err, AEV_ERR_RANGE,
                       "%s:%zu: column '%s': %g must be %s (%s)", r->path,
                       r->line, r->name[k], x, strict ? "> 0" : ">= 0", what);
}

/* x within [lo, hi]: the physical range of a column, far wider than any
 * car's (the 2022 list has 37 to 1111 hp, 3500 to 6500 lb, A up to 60 lbf,
 * |B| under 1 lbf/mph, C under 0.03 lbf/mph^2). Beyond it the value is a
 * typo or in another unit, and the cycle runs would overflow (a 0.001 hp
 * car gives an infinite Wh/mi). */
static aev_status check_physical(const epa_reader *r, int k, double x,
                                 double lo, double hi, const char *what,
                                 aev_error *err) {
  if (x >= lo && x <= hi) return AEV_OK;
  return aev_error_set(err, AEV_ERR_RANGE,
                       "%s:%zu: column '%s': %g is out of physical range: "
                       "must be within [%g, %g] (%s)",
                       r->path, r->line, r->name[k], x, lo, hi, what);
}

/* A + B v + C v^2 > 0 on (0, ROAD_LOAD_CHECK_MPH]; A, C >= 0 already. Returns
 * the speed where it is not, or -1. */
static double road_load_not_positive_at(double a, double b, double c) {
  const double vmax = ROAD_LOAD_CHECK_MPH;
  if (a + b * vmax + c * vmax * vmax <= 0.0) return vmax;
  if (a == 0.0 && b < 0.0) return 0.0;
  if (a == 0.0 && b == 0.0 && c == 0.0) return 0.0;
  if (b < 0.0 && c > 0.0) {
    const double v = -b / (2.0 * c); /* the minimum */
    if (v < vmax && a + b * v + c * v * v <= 0.0) return v;
  }
  return -1.0;
}

/* Exporters that trim a row's trailing empty cells, or add empty ones: a
 * row short of fields that are all optional columns (or columns aevsim
 * does not read) gets them as empty cells; empty fields beyond the
 * header's are dropped. Anything else is a field count error. */
static int fields_fit(epa_reader *r, aev_error *err) {
  static char empty[1];
  if (r->nfields > r->header_fields) {
    for (size_t i = r->header_fields; i < r->nfields; i++)
      if (r->fields[i][0] != '\0') return 0;
    r->nfields = r->header_fields;
    return 1;
  }
  for (int k = 0; k < COL_COUNT; k++)
    if (r->name[k] != NULL && r->index[k] >= r->nfields && !col_optional(k))
      return 0;
  while (r->nfields < r->header_fields)
    if (push_field(r, empty, err) != AEV_OK) return -1;
  return 1;
}

/* The row's structure: what no row can be read without. */
static aev_status check_fields(epa_reader *r, aev_error *err) {
  const size_t given = r->nfields;
  int fit = r->nfields == r->header_fields ? 1 : fields_fit(r, err);
  if (fit < 0) return AEV_ERR_NOMEM;
  if (!fit)
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s:%zu: %zu field%s, but the header (line %zu) has "
                         "%zu (quote a text that contains '%c')",
                         r->path, r->line, given, given == 1 ? "" : "s",
                         r->header_line, r->header_fields, r->sep);
  if (r->line > INT_MAX)
    return aev_error_set(err, AEV_ERR_RANGE, "%s:%zu: too many lines", r->path,
                         r->line);
  return AEV_OK;
}

/* The row's values (its fields are the header's in number). */
static aev_status parse_row(const epa_reader *r, aev_epa_row *row,
                            aev_error *err) {
  memset(row, 0, sizeof *row);
  row->line = (int)r->line;
  aev_status st;
  if ((st = get_text(r, COL_MAKE, row->make, sizeof row->make, err)) ||
      (st = get_text(r, COL_MODEL, row->model, sizeof row->model, err)) ||
      (st = get_text(r, COL_TEST_ID, row->test_id, sizeof row->test_id, err)) ||
      (st = get_text(r, COL_DRIVE, row->drive, sizeof row->drive, err)) ||
      (*cell(r, COL_CONFIG) != '\0' &&
       (st = get_int(r, COL_CONFIG, &row->config, err)) != AEV_OK) ||
      (st = get_number(r, COL_RATED_HP, 0, &row->rated_hp, err)) ||
      (st = get_number(r, COL_ETW, 0, &row->etw_lb, err)) ||
      (st = get_number(r, COL_A, 0, &row->a_lbf, err)) ||
      (st = get_number(r, COL_B, 0, &row->b_lbf_per_mph, err)) ||
      (st = get_number(r, COL_C, 0, &row->c_lbf_per_mph2, err)) ||
      (st = get_number(r, COL_UDDS_MPGE, 1, &row->udds_mpge, err)) ||
      (st = get_number(r, COL_HWFET_MPGE, 1, &row->hwfet_mpge, err)) ||
      (st = get_number(r, COL_UDDS_WH, 1, &row->udds_wh_per_mi, err)) ||
      (st = get_number(r, COL_HWFET_WH, 1, &row->hwfet_wh_per_mi, err)))
    return st;
  if ((st = check_sign(r, COL_RATED_HP, row->rated_hp, 1, "rated power, hp",
                       err)) ||
      (st = check_sign(r, COL_ETW, row->etw_lb, 1, "equivalent test weight, lb",
                       err)) ||
      (st = check_sign(r, COL_A, row->a_lbf, 0, "road-load target A, lbf",
                       err)) ||
      (st = check_sign(r, COL_C, row->c_lbf_per_mph2, 0,
                       "road-load target C, lbf/mph^2", err)) ||
      (st = check_sign(r, COL_UDDS_MPGE, row->udds_mpge, 1, "or empty", err)) ||
      (st = check_sign(r, COL_HWFET_MPGE, row->hwfet_mpge, 1, "or empty",
                       err)) ||
      (st = check_sign(r, COL_UDDS_WH, row->udds_wh_per_mi, 1, "or empty",
                       err)) ||
      (st = check_sign(r, COL_HWFET_WH, row->hwfet_wh_per_mi, 1, "or empty",
                       err)))
    return st;
  if ((st = check_physical(r, COL_RATED_HP, row->rated_hp, 10, 5000,
                           "rated power, hp", err)) ||
      (st = check_physical(r, COL_ETW, row->etw_lb, 500, 50000,
                           "equivalent test weight, lb", err)) ||
      (st = check_physical(r, COL_A, row->a_lbf, 0, 1000,
                           "road-load target A, lbf", err)) ||
      (st = check_physical(r, COL_B, row->b_lbf_per_mph, -10, 10,
                           "road-load target B, lbf/mph", err)) ||
      (st = check_physical(r, COL_C, row->c_lbf_per_mph2, 0, 1,
                           "road-load target C, lbf/mph^2", err)))
    return st;
  const double v = road_load_not_positive_at(row->a_lbf, row->b_lbf_per_mph,
                                             row->c_lbf_per_mph2);
  if (v >= 0.0)
    return aev_error_set(
        err, AEV_ERR_RANGE,
        "%s:%zu: columns '%s', '%s', '%s': the road load %g + %g v + %g v^2 "
        "lbf is not positive at %.1f mph (it must be from 0 to %.0f mph)",
        r->path, r->line, r->name[COL_A], r->name[COL_B], r->name[COL_C],
        row->a_lbf, row->b_lbf_per_mph, row->c_lbf_per_mph2, v,
        ROAD_LOAD_CHECK_MPH);
  return AEV_OK;
}

/* The record now in r->fields: appended to rows (refused alone when keep and
 * its values cannot be used); a record of nothing but empty cells (",,,,,"
 * : a spreadsheet's formatted empty row) is skipped as blank. */
static aev_status add_record(epa_reader *r, int keep, aev_epa_row **rows,
                             size_t *n, size_t *cap, aev_error *err) {
  size_t filled = 0;
  for (size_t i = 0; i < r->nfields; i++)
    filled += r->fields[i][0] != '\0';
  if (filled == 0) return AEV_OK;
  aev_status st = check_fields(r, err);
  if (st != AEV_OK) return st;
  if (*n == *cap) {
    size_t ncap = *cap != 0 ? 2 * *cap : 64;
    aev_epa_row *grown = ncap < SIZE_MAX / sizeof **rows
                             ? realloc(*rows, ncap * sizeof **rows)
                             : NULL;
    if (grown == NULL)
      return aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory", r->path,
                           r->line);
    *rows = grown;
    *cap = ncap;
  }
  aev_epa_row *row = &(*rows)[*n];
  aev_error why = {AEV_OK, ""};
  if ((st = parse_row(r, row, &why)) != AEV_OK) {
    if (!keep || st == AEV_ERR_NOMEM) {
      if (err) *err = why;
      return st;
    }
    row->refused = st;
    snprintf(row->refused_why, sizeof row->refused_why, "%s", why.message);
  }
  (*n)++;
  return AEV_OK;
}

static aev_status read_rows(epa_reader *r, int keep, aev_epa_row **rows,
                            size_t *n, aev_error *err) {
  aev_status st = read_header(r, err);
  if (st != AEV_OK) return st;
  size_t cap = 0;
  int rc;
  while ((rc = read_line(r, &st, err)) == 1) {
    if (!is_content(r->buf)) continue;
    /* A record over several lines is named by its first. */
    const size_t first_line = r->line;
    if ((st = join_quoted_lines(r, first_line, err)) != AEV_OK) return st;
    const size_t last_line = r->line;
    r->line = first_line;
    st = split(r, err);
    if (st == AEV_OK) st = add_record(r, keep, rows, n, &cap, err);
    r->line = last_line;
    if (st != AEV_OK) return st;
  }
  if (rc < 0) return st;
  if (*n == 0)
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s: no data rows after the header (line %zu)",
                         r->path, r->header_line);
  return AEV_OK;
}

static aev_status load(const char *path, int keep, aev_epa_row **rows,
                       size_t *n, aev_error *err) {
  if (rows != NULL) *rows = NULL;
  if (n != NULL) *n = 0;
  if (path == NULL || rows == NULL || n == NULL)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_epa_load: path, rows and n must not be NULL");
  epa_reader r = {0};
  r.path = path;
  r.fp = fopen(path, "rb");
  if (r.fp == NULL)
    return aev_error_set(err, AEV_ERR_IO, "%s: cannot open EPA results: %s",
                         path, strerror(errno));
  aev_status st = read_rows(&r, keep, rows, n, err);
  fclose(r.fp);
  free(r.buf);
  free(r.fields);
  free(r.header);
  if (st != AEV_OK) {
    free(*rows);
    *rows = NULL;
    *n = 0;
  }
  return st;
}

aev_status aev_epa_load(const char *path, aev_epa_row **rows, size_t *n,
                        aev_error *err) {
  return load(path, 0, rows, n, err);
}

aev_status aev_epa_load_keep(const char *path, aev_epa_row **rows, size_t *n,
                             aev_error *err) {
  return load(path, 1, rows, n, err);
}

void aev_epa_free(aev_epa_row **rows) {
  if (rows == NULL) return;
  free(*rows);
  *rows = NULL;
}
