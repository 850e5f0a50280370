/* io/cycle.c - drive cycles: the built-in schedules, CSV files and sample
 * arrays, each resampled to the simulation step.
 *
 * Resampling. A source is the piecewise-linear trace through its samples.
 * Speed and grade are interpolated linearly at t = 0, dt, 2 dt, ... up to and
 * including the last multiple of dt that is not after the last source time
 * (with a relative tolerance of 1e-9, so that 1369 s at 0.1 s gives 13691
 * samples despite rounding). A source whose first time t0 is > 0 is shifted
 * to start at 0: the cycle begins at its first sample, rather than inventing
 * a speed for [0, t0). A negative first time is rejected. Because the
 * interpolation is linear, the trapezoidal distance of the resampled cycle
 * equals that of the source whenever the source times fall on multiples of
 * dt. A dt longer than the whole cycle is rejected (it would leave a single
 * sample).
 *
 * NEDC is not a data file: it is built at 1 s from the phase table of its
 * regulation (below) and then resampled like the others.
 *
 * CSV. Blank lines and lines starting with '#' are skipped, "\r\n" and a
 * UTF-8 byte order mark are tolerated. The first remaining line sets the
 * separator (tab if it has one, else ';', else ',') and is a header when its
 * first field is not a number. Header names (trimmed, unquoted, any case) pick
 * the time, speed and grade columns; a role not named falls back to the first
 * two columns (time, then speed), and without a header there is no grade.
 * The speed unit is the one asked for, or with AEV_UNIT_AUTO the one the
 * speed column's name states (speed_kmh, mph, ...; m/s when it states none);
 * asking for one the name contradicts is an error. A control
 * byte (a binary file) or a '\r' inside a line is an error, and so is a row
 * with more non-empty fields than the first line (a decimal comma, say).
 * Times are seconds: a first time above CYCLE_MAX_START_S or a span above
 * CYCLE_MAX_SPAN_S is refused (milliseconds read as seconds), in sample
 * arrays too. UTF-16 text is named as such (aev__not_text).
 *
 * Errors name what the user must fix: "FILE:LINE: column 'speed': ..." for
 * CSV files (the column as named in the header, else its role) and "NAME:
 * sample I: column 'time_s': ..." for arrays. Statuses: AEV_ERR_IO (open or
 * read), AEV_ERR_PARSE (not a number; fewer than 2 rows), AEV_ERR_MISSING (a
 * row without the column), AEV_ERR_RANGE (bad time order, negative or
 * non-finite values, grade outside [-1, 1]), AEV_ERR_ARGUMENT (dt_s, NULLs,
 * fewer than 2 array samples). Numbers are read with strtod, so the C locale's
 * decimal point is expected. */
#define _POSIX_C_SOURCE 200809L /* getline */
#include "aev/cycle.h"
#include "strutil.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aev/units.h"
#include "cycle_impl.h"
#include "io/fsutil.h"
#include "status_impl.h"

struct aev_cycle {
  char *name;
  size_t n; /* samples, including t = 0 */
  double dt_s;
  double *speed_mps;
  double *grade;
  double distance_m;
  double max_speed_mps;
  double source_duration_s; /* of the samples it was resampled from */
};

/* A sanity bound on the resampled length, far above any real use (a day at
 * 0.01 s is 8.6e6); it keeps the size computations away from overflow when
 * dt_s is absurdly small, and a typo in a time from costing gigabytes (1e8
 * samples took 1.6 GB and 10 s for an 18-byte file, docs/fuzzing.md). */
#define CYCLE_MAX_SAMPLES 1e7

/* The longest a source may last, from its first time to its last: 1e6 s
 * (11.6 days), beyond any drive trace (a day's SUMO run is 86,400 s). And
 * the latest its first time may be: 1e11 s, 3,170 years, where Unix time
 * in seconds (1.8e9 in 2026, which a logger's trace may start at) will not
 * be for three thousand years, while in milliseconds it is 1.8e12. More is
 * a file's fault, not the step's: times in milliseconds (epoch timestamps)
 * in a column read as seconds. */
#define CYCLE_MAX_SPAN_S 1e6
#define CYCLE_MAX_START_S 1e11

/* The fastest a cycle file's speed may be: 200 m/s (720 km/h), beyond any
 * road vehicle; more is a unit error or garbage. */
#define CSV_MAX_SPEED_MPS 200.0

/* ---- small helpers ---- */

static char *str_dup(const char *s) {
  size_t len = strlen(s) + 1;
  char *copy = malloc(len);
  if (copy != NULL) memcpy(copy, s, len);
  return copy;
}

static aev_status check_dt(const char *who, double dt_s, aev_error *err) {
  if (!(isfinite(dt_s) && dt_s > 0.0))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: dt_s must be finite and > 0, got %g", who, dt_s);
  return AEV_OK;
}

/* A `where`: a path of PATH_MAX (4096) bytes and its line number, which a
 * longer name keeps too (aev__format_cut cuts the name in its middle). */
#define WHERE_SIZE (4096 + 32)

/* Checks one source sample. `where` locates it ("FILE:LINE" or "NAME: sample
 * I"), col[] names the time, speed and grade columns, prev_t is NULL for the
 * first sample. Speed is checked in the unit it was given in. */
static aev_status check_sample(const char *where, const char *const col[3],
                               double t, const double *prev_t, double v,
                               double g, aev_error *err) {
  if (!isfinite(t))
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s: column '%s': time %g is not a finite number",
                         where, col[0], t);
  if (t < 0.0)
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s: column '%s': time %.10g is negative", where,
                         col[0], t);
  if (prev_t != NULL && !(t > *prev_t))
    return aev_error_set(
        err, AEV_ERR_RANGE,
        "%s: column '%s': time %.10g is not after the previous %.10g", where,
        col[0], t, *prev_t);
  if (!isfinite(v))
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s: column '%s': speed %g is not a finite number",
                         where, col[1], v);
  if (v < 0.0)
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s: column '%s': speed %.10g is negative", where,
                         col[1], v);
  if (isnan(g))
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s: column '%s': grade nan is not a number", where,
                         col[2]);
  if (!(g >= -1.0 && g <= 1.0))
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s: column '%s': grade %.10g is outside [-1, 1]",
                         where, col[2], g);
  return AEV_OK;
}

/* Checks that time t of the sample at `where` is at most CYCLE_MAX_SPAN_S
 * after the first sample's, t0, which `first` locates ("line 2", "sample
 * 0"), and the first time at most CYCLE_MAX_START_S. */
static aev_status check_time_scale(const char *where, const char *col, double t,
                                   double t0, const char *first,
                                   aev_error *err) {
  static const char hint[] = "are the times in milliseconds? (divide them "
                             "by 1000)";
  if (t0 > CYCLE_MAX_START_S)
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s: column '%s': time %.15g s would be %.0f years "
                         "after 1970 (a first time is at most %.0e s); %s",
                         where, col, t0, t0 / (365.25 * 86400.0),
                         CYCLE_MAX_START_S, hint);
  if (t - t0 > CYCLE_MAX_SPAN_S)
    return aev_error_set(err, AEV_ERR_RANGE,
                         "%s: column '%s': time %.10g s is %.4g days after "
                         "the first, %.10g s (%s): no drive cycle lasts more "
                         "than %.4g days (%.0f s); %s",
                         where, col, t, (t - t0) / 86400.0, t0, first,
                         CYCLE_MAX_SPAN_S / 86400.0, CYCLE_MAX_SPAN_S, hint);
  return AEV_OK;
}

/* ---- resampling: the one place a cycle is made ---- */

/* Builds a cycle from validated samples (n >= 2, time strictly increasing
 * from t[0] >= 0, speeds >= 0, grade NULL or in [-1, 1]). */
static aev_status cycle_build(const char *name, const double *t,
                              const double *v, const double *g, size_t n,
                              double dt_s, aev_cycle **out, aev_error *err) {
  const double span = t[n - 1] - t[0];
  const double ratio = span / dt_s;
  if (!(ratio <= CYCLE_MAX_SAMPLES))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: dt_s = %g s is too small for a %g s cycle "
                         "(more than %.0f samples)",
                         name, dt_s, span, CYCLE_MAX_SAMPLES);
  const size_t steps = (size_t)floor(ratio + 1e-9 * fmax(1.0, ratio));
  if (steps < 1)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: dt_s = %g s is longer than the cycle (%g s)",
                         name, dt_s, span);

  aev_cycle *c = calloc(1, sizeof *c);
  if (c == NULL)
    return aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", name);
  c->n = steps + 1;
  c->dt_s = dt_s;
  c->source_duration_s = span;
  c->name = str_dup(name);
  c->speed_mps = malloc(c->n * sizeof *c->speed_mps);
  c->grade = malloc(c->n * sizeof *c->grade);
  if (c->name == NULL || c->speed_mps == NULL || c->grade == NULL) {
    aev_cycle_free(&c);
    return aev_error_set(err, AEV_ERR_NOMEM,
                         "%s: out of memory for %zu samples", name, steps + 1);
  }

  double distance = 0.0; /* trapezoidal */
  double vmax = 0.0;     /* speeds are >= 0 */
  size_t j = 0;          /* source interval [j, j + 1] holding tk */
  for (size_t k = 0; k < c->n; k++) {
    double tk = (double)k * dt_s;
    if (tk > span) tk = span; /* the last sample, within the tolerance */
    while (j + 2 < n && t[j + 1] - t[0] <= tk)
      j++;
    const double a = t[j] - t[0];
    const double b = t[j + 1] - t[0];
    /* The shift by t[0] can round two times to one (t = 2^-53, 1.5,
     * 1.5 + 2^-52): a <= tk always, so such an interval gives its end. */
    double f = b > a ? (tk - a) / (b - a) : 1.0;
    f = f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
    /* Convex weights: exact at the ends, never negative. */
    c->speed_mps[k] = (1.0 - f) * v[j] + f * v[j + 1];
    c->grade[k] = g != NULL ? (1.0 - f) * g[j] + f * g[j + 1] : 0.0;
    if (k > 0) distance += 0.5 * (c->speed_mps[k - 1] + c->speed_mps[k]) * dt_s;
    if (c->speed_mps[k] > vmax) vmax = c->speed_mps[k];
  }

  c->distance_m = distance;
  c->max_speed_mps = vmax;
  *out = c;
  return AEV_OK;
}

aev_status aev_cycle_from_samples(const char *name, const double *time_s,
                                  const double *speed_mps, const double *grade,
                                  size_t n, double dt_s, aev_cycle **out,
                                  aev_error *err) {
  static const char *const col[3] = {"time_s", "speed_mps", "grade"};
  const char *label = name != NULL ? name : "samples";
  if (out == NULL)
    return aev_error_set(err, AEV_ERR_ARGUMENT, "%s: out must not be NULL",
                         label);
  *out = NULL;
  aev_status st = check_dt(label, dt_s, err);
  if (st != AEV_OK) return st;
  if (time_s == NULL || speed_mps == NULL)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: time_s and speed_mps must not be NULL", label);
  if (n < 2)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: a cycle needs at least 2 samples, got %zu", label,
                         n);
  for (size_t i = 0; i < n; i++) {
    char where[WHERE_SIZE];
    aev__format_cut(where, sizeof where, "%s: sample %zu", label, i);
    st = check_sample(where, col, time_s[i], i > 0 ? &time_s[i - 1] : NULL,
                      speed_mps[i], grade != NULL ? grade[i] : 0.0, err);
    if (st == AEV_OK)
      st = check_time_scale(where, col[0], time_s[i], time_s[0], "sample 0",
                            err);
    if (st != AEV_OK) return st;
  }
  return cycle_build(label, time_s, speed_mps, grade, n, dt_s, out, err);
}

/* ---- NEDC from its regulation ---- */

/* One operation of a regulation test cycle: the speed goes linearly from the
 * end speed of the previous operation to end_kmh in duration_s (the same
 * speed for idling, steady speed and most gear changes). */
typedef struct {
  int duration_s;
  double end_kmh;
} cycle_phase;

/* NEDC = 4 x ECE-15 + EUDC, as defined for the Type I test by UN Regulation
 * No. 83 (emissions), Annex 4a, Appendix 1, and used unchanged by Regulation
 * No. 101 (CO2 and energy consumption). Operation numbers are those of the
 * regulation's tables; the comments give its nominal accelerations.
 *
 * Part One, the elementary urban cycle (ECE-15): 195 s, nominally 1.013 km. */
static const cycle_phase nedc_ece15[] = {
    {11, 0},  /*  1 idling */
    {4, 15},  /*  2 acceleration, 1.04 m/s2 */
    {8, 15},  /*  3 steady speed */
    {2, 10},  /*  4 deceleration, -0.69 m/s2 */
    {3, 0},   /*  5 deceleration, clutch disengaged, -0.92 m/s2 */
    {21, 0},  /*  6 idling */
    {5, 15},  /*  7 acceleration, 0.83 m/s2 */
    {2, 15},  /*  8 gear change */
    {5, 32},  /*  9 acceleration, 0.94 m/s2 */
    {24, 32}, /* 10 steady speed */
    {8, 10},  /* 11 deceleration, -0.75 m/s2 */
    {3, 0},   /* 12 deceleration, clutch disengaged, -0.92 m/s2 */
    {21, 0},  /* 13 idling */
    {5, 15},  /* 14 acceleration, 0.83 m/s2 */
    {2, 15},  /* 15 gear change */
    {9, 35},  /* 16 acceleration, 0.62 m/s2 */
    {2, 35},  /* 17 gear change */
    {8, 50},  /* 18 acceleration, 0.52 m/s2 */
    {12, 50}, /* 19 steady speed */
    {8, 35},  /* 20 deceleration, -0.52 m/s2 */
    {13, 35}, /* 21 steady speed */
    {2, 32},  /* 22 gear change (35 -> 32 km/h on the way down) */
    {7, 10},  /* 23 deceleration, -0.86 m/s2 */
    {3, 0},   /* 24 deceleration, clutch disengaged, -0.92 m/s2 */
    {7, 0},   /* 25 idling */
};

/* Part Two, the extra-urban cycle (EUDC): 400 s, nominally 6.955 km, the
 * 120 km/h version. */
static const cycle_phase nedc_eudc[] = {
    {20, 0},   /*  1 idling */
    {5, 15},   /*  2 acceleration, 0.83 m/s2 */
    {2, 15},   /*  3 gear change */
    {9, 35},   /*  4 acceleration, 0.62 m/s2 */
    {2, 35},   /*  5 gear change */
    {8, 50},   /*  6 acceleration, 0.52 m/s2 */
    {2, 50},   /*  7 gear change */
    {13, 70},  /*  8 acceleration, 0.43 m/s2 */
    {50, 70},  /*  9 steady speed */
    {8, 50},   /* 10 deceleration, -0.69 m/s2 */
    {69, 50},  /* 11 steady speed */
    {13, 70},  /* 12 acceleration, 0.43 m/s2 */
    {50, 70},  /* 13 steady speed */
    {35, 100}, /* 14 acceleration, 0.24 m/s2 */
    {30, 100}, /* 15 steady speed */
    {20, 120}, /* 16 acceleration, 0.28 m/s2 */
    {10, 120}, /* 17 steady speed */
    {16, 80},  /* 18 deceleration, -0.69 m/s2 */
    {8, 50},   /* 19 deceleration, -1.04 m/s2 */
    {10, 0},   /* 20 deceleration, clutch disengaged, -1.39 m/s2 */
    {20, 0},   /* 21 idling */
};

#define NEDC_ECE15_REPEATS 4
#define NEDC_DURATION_S 1180 /* 4 x 195 + 400 */

/* Appends the phases to v_kmh (1 s samples; v_kmh[*at] is the start). */
static int phases_append(const cycle_phase *p, size_t np, double *v_kmh,
                         size_t cap, size_t *at) {
  for (size_t i = 0; i < np; i++) {
    const double from = v_kmh[*at];
    const int d = p[i].duration_s;
    if (d <= 0 || *at + (size_t)d >= cap) return 0;
    for (int s = 1; s <= d; s++)
      v_kmh[*at + (size_t)s] = from + (p[i].end_kmh - from) * s / d;
    *at += (size_t)d;
  }
  return 1;
}

static aev_status nedc_build(double dt_s, aev_cycle **out, aev_error *err) {
  enum { N = NEDC_DURATION_S + 1 };
  double t[N], v[N];
  size_t at = 0;
  v[0] = 0.0;
  int ok = 1;
  for (int r = 0; r < NEDC_ECE15_REPEATS; r++)
    ok = ok && phases_append(nedc_ece15, sizeof nedc_ece15 / sizeof *nedc_ece15,
                             v, N, &at);
  ok = ok && phases_append(nedc_eudc, sizeof nedc_eudc / sizeof *nedc_eudc, v,
                           N, &at);
  if (!ok || at != N - 1)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "nedc: phase table does not add up to %d s",
                         NEDC_DURATION_S);
  for (size_t i = 0; i < N; i++) {
    t[i] = (double)i;
    v[i] /= AEV_KMH_PER_MPS;
  }
  return aev_cycle_from_samples("nedc", t, v, NULL, N, dt_s, out, err);
}

/* ---- built-ins ---- */

static const char *const builtin_names[] = {"udds", "hwfet", "us06", "wltc3b",
                                            "nedc"};
#define BUILTIN_COUNT (sizeof builtin_names / sizeof builtin_names[0])

const char *aev_cycle_builtin_name(int index) {
  if (index < 0 || (size_t)index >= BUILTIN_COUNT) return NULL;
  return builtin_names[index];
}

static aev_status unknown_cycle(const char *name, aev_error *err) {
  char valid[128] = "";
  for (size_t i = 0; i < BUILTIN_COUNT; i++) {
    if (i > 0) strncat(valid, ", ", sizeof valid - strlen(valid) - 1);
    strncat(valid, builtin_names[i], sizeof valid - strlen(valid) - 1);
  }
  return aev_error_set(err, AEV_ERR_UNKNOWN_CYCLE,
                       "unknown drive cycle '%s' (valid names: %s)", name,
                       valid);
}

aev_status aev_cycle_builtin(const char *name, double dt_s, aev_cycle **out,
                             aev_error *err) {
  if (out == NULL)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_cycle_builtin: out must not be NULL");
  *out = NULL;
  if (name == NULL)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_cycle_builtin: name must not be NULL");
  const char *canonical = NULL;
  for (size_t i = 0; i < BUILTIN_COUNT; i++) {
    if (aev__str_ieq(name, builtin_names[i])) canonical = builtin_names[i];
  }
  if (aev__str_ieq(name, "wltc_3b")) canonical = "wltc3b";
  if (canonical == NULL) return unknown_cycle(name, err);
  aev_status st = check_dt(canonical, dt_s, err);
  if (st != AEV_OK) return st;

  if (strcmp(canonical, "nedc") == 0) return nedc_build(dt_s, out, err);
  for (size_t i = 0; i < aev__cycle_table_count; i++) {
    const aev__cycle_table *tab = &aev__cycle_tables[i];
    if (strcmp(tab->name, canonical) == 0)
      return aev_cycle_from_samples(canonical, tab->time_s, tab->speed_mps,
                                    tab->grade, tab->n, dt_s, out, err);
  }
  return unknown_cycle(name, err); /* listed but not embedded */
}

/* ---- CSV ---- */

typedef struct {
  FILE *fp;
  const char *path;
  char *buf;
  size_t cap;
  size_t line; /* number of the line in buf, from 1 */
  char **fields;
  size_t nfields;
  size_t fields_cap;
  aev_status status; /* of the last failed read */
  char sep;          /* the field separator */
} csv_reader;

/* Reads the next line into r->buf without its "\n" or "\r\n". Returns 1 on a
 * line, 0 at the end of the file, -1 on an error (err is set). Control bytes
 * other than tab (a NUL, or a '\r' that does not end the line) mean the file
 * is not text: binary data, or '\r'-only line ends. */
static int csv_read_line(csv_reader *r, aev_error *err) {
  errno = 0;
  ssize_t got = getline(&r->buf, &r->cap, r->fp);
  if (got < 0) {
    if (ferror(r->fp)) {
      r->status = aev_error_set(err, AEV_ERR_IO, "%s:%zu: read error: %s",
                                r->path, r->line + 1, strerror(errno));
      return -1;
    }
    if (errno == ENOMEM) {
      r->status = aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory",
                                r->path, r->line + 1);
      return -1;
    }
    return 0;
  }
  size_t len = (size_t)got;
  if (len > 0 && r->buf[len - 1] == '\n') r->buf[--len] = '\0';
  if (len > 0 && r->buf[len - 1] == '\r') r->buf[--len] = '\0';
  r->line++;
  for (size_t i = 0; i < len; i++) {
    const unsigned char c = (unsigned char)r->buf[i];
    if (c == '\r') {
      r->status = aev_error_set(err, AEV_ERR_PARSE,
                                "%s:%zu: not a text CSV file ('\\r' inside a "
                                "line: save it with \"\\n\" or \"\\r\\n\" line "
                                "ends)",
                                r->path, r->line);
      return -1;
    }
    if ((c < 0x20 && c != '\t') || c == 0x7f) {
      r->status = aev__not_text(err, r->path, r->line, c, r->buf, i);
      return -1;
    }
  }
  if (r->line == 1 && strncmp(r->buf, "\xEF\xBB\xBF", 3) == 0)
    memmove(r->buf, r->buf + 3, len - 2); /* a UTF-8 byte order mark */
  return 1;
}

static char *trim(char *s) {
  while (*s == ' ' || *s == '\t')
    s++;
  char *end = s + strlen(s);
  while (end > s && (end[-1] == ' ' || end[-1] == '\t'))
    *--end = '\0';
  if (end - s >= 2 && s[0] == '"' && end[-1] == '"') {
    *--end = '\0';
    s++;
  }
  return s;
}

/* Splits r->buf in place at sep into trimmed fields. */
static aev_status csv_split(csv_reader *r, char sep, aev_error *err) {
  r->nfields = 0;
  char *s = r->buf;
  for (;;) {
    while (*s == ' ' || (*s == '\t' && sep != '\t'))
      s++;
    char *end;
    if (*s == '"') {
      /* a name with the separator in it, as spreadsheets quote it
       * ("Target Speed, mph") */
      if (aev__csv_unquote(s, sep, &end) != AEV__QUOTE_OK)
        return aev_error_set(err, AEV_ERR_PARSE,
                             "%s:%zu: field %zu: a quote that is not closed, "
                             "or text after the closing quote",
                             r->path, r->line, r->nfields + 1);
      if (*end == '\0') end = NULL;
    } else {
      end = strchr(s, sep);
    }
    if (end != NULL) *end = '\0';
    if (r->nfields == r->fields_cap) {
      size_t cap = r->fields_cap != 0 ? 2 * r->fields_cap : 8;
      char **fields = realloc(r->fields, cap * sizeof *fields);
      if (fields == NULL)
        return aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory",
                             r->path, r->line);
      r->fields = fields;
      r->fields_cap = cap;
    }
    r->fields[r->nfields++] = trim(s);
    if (end == NULL) return AEV_OK;
    s = end + 1;
  }
}

/* The separator a line uses: tab, else ';', else ','. */
static char guess_sep(const char *line) {
  return strchr(line, '\t') ? '\t' : strchr(line, ';') ? ';' : ',';
}

static int is_content(const char *line) {
  while (*line == ' ' || *line == '\t')
    line++;
  return *line != '\0' && *line != '#';
}

/* A decimal number using the whole field (not a hexadecimal float). */
static int parse_number(const char *s, double *x) {
  if (*s == '\0' || aev__hex_like(s)) return 0;
  char *end;
  *x = strtod(s, &end);
  return end != s && *end == '\0';
}

static int name_in(const char *name, const char *const *list) {
  for (; *list != NULL; list++) {
    if (aev__str_ieq(name, *list)) return 1;
  }
  return 0;
}

/* The unit of a grade column, from its name. */
typedef enum { GRADE_FRACTION, GRADE_PERCENT, GRADE_DEGREES } grade_unit;

/* The column of each role (time, speed, grade) and its name for messages. */
typedef struct {
  size_t index[3];
  int present[3];
  int by_words[3]; /* found by the words of its name, not its exact name */
  char name[3][64];
  int speed_unit; /* the aev_speed_unit the speed column's name states, or -1 */
  grade_unit grade_unit;
  size_t elevation; /* 1 + the index of an elevation column; 0: none */
  /* an "id" column (aevsim sumo's traces) or "vehicle_id" (SUMO's
   * fcd-output through xml2csv): a trace of several vehicles */
  int has_id;
  size_t id_index;
  char id_name[64];
} csv_columns;

/* The words of a column name, lower case, split at every character that
 * is not a letter or a digit ("Test Time, secs" -> test time secs) and
 * where camel case starts a word ("TimeMs" -> time ms), with '%', the
 * degree sign (deg) and the per mille sign (permille) words of their own;
 * at most AEV_NAME_WORDS of AEV_NAME_WORD_LEN. */
#define AEV_NAME_WORDS 32
#define AEV_NAME_WORD_LEN 24
typedef struct {
  char w[AEV_NAME_WORDS][AEV_NAME_WORD_LEN];
  int n;
} name_words;

/* Signs that are words of their own (UTF-8), and micro signs read as 'u'
 * ("\xc2\xb5s" is us). */
static const struct {
  const char *sign, *word;
} NAME_SIGNS[] = {{"%", "%"},
                  {"\xc2\xb0", "deg"},          /* degree sign */
                  {"\xe2\x80\xb0", "permille"}, /* per mille sign */
                  {"\xc2\xb5", NULL},           /* micro sign */
                  {"\xce\xbc", NULL}};          /* Greek mu */

static void split_name(const char *name, name_words *nw) {
  nw->n = 0;
  size_t k = 0; /* length of the open word, nw->w[nw->n]; 0: none open */
  for (const char *c = name; *c && nw->n < AEV_NAME_WORDS;) {
    const char *word = NULL;
    char letter = 0;
    size_t len = 1;
    for (size_t i = 0; i < sizeof NAME_SIGNS / sizeof NAME_SIGNS[0]; i++) {
      size_t n = strlen(NAME_SIGNS[i].sign);
      if (strncmp(c, NAME_SIGNS[i].sign, n) == 0) {
        len = n;
        word = NAME_SIGNS[i].word;
        letter = word ? 0 : 'u';
        break;
      }
    }
    unsigned char u = (unsigned char)*c;
    if (!word && !letter && isalnum(u)) {
      /* a new word where camel case starts one ("TimeMs") */
      if (k > 0 && isupper(u) && islower((unsigned char)c[-1])) {
        nw->w[nw->n++][k] = '\0';
        k = 0;
        if (nw->n == AEV_NAME_WORDS) break;
      }
      letter = (char)tolower(u);
    }
    if (letter) {
      if (k + 1 < AEV_NAME_WORD_LEN) nw->w[nw->n][k++] = letter;
    } else {
      if (k > 0) {
        nw->w[nw->n++][k] = '\0';
        k = 0;
      }
      if (word && nw->n < AEV_NAME_WORDS)
        snprintf(nw->w[nw->n++], AEV_NAME_WORD_LEN, "%s", word);
    }
    c += len;
  }
  if (k > 0 && nw->n < AEV_NAME_WORDS) nw->w[nw->n++][k] = '\0';
}

/* Whether word i of nw is in list; whether any word is. */
static int has_word_at(const name_words *nw, int i, const char *const *list) {
  for (const char *const *w = list; *w; w++)
    if (strcmp(nw->w[i], *w) == 0) return 1;
  return 0;
}

static int has_word(const name_words *nw, const char *const *list) {
  for (int i = 0; i < nw->n; i++)
    if (has_word_at(nw, i, list)) return 1;
  return 0;
}

/* What a speed column's name states of its unit: an aev_speed_unit, -1
 * for none, or UNIT_NOT_READ for one this reader does not convert (cm/s,
 * km/s, ft/s, knots, rpm: a "m/s" or "mps" inside them is not m/s). The
 * words first ("km h-1", "kilometres per hour", "m s-1"), then a unit
 * written into a longer word ("speedkmh"). */
enum { UNIT_NOT_READ = -2 };
static int named_unit(const char *name) {
  static const char *const kmh[] = {"speed_kmh", "kmh", NULL};
  static const char *const mph[] = {"speed_mph", "mph", NULL};
  static const char *const mps[] = {"speed_mps", "mps", "cycMps", NULL};
  if (name_in(name, kmh)) return AEV_UNIT_KMH;
  if (name_in(name, mph)) return AEV_UNIT_MPH;
  if (name_in(name, mps)) return AEV_UNIT_MPS;
  static const char *const unknown_w[] = {
      "ft",  "fps", "ftps", "fts",  "feet", "knot",  "knots", "kn",   "kt",
      "kts", "cm",  "cms",  "cmps", "mm",   "mmps",  "kms",   "kmps", "mis",
      "mpm", "min", "ips",  "rpm",  "rad",  "radps", "hz",    "mach", NULL};
  static const char *const kmh_w[] = {"kmh", "kph", "kmph", "kmhr", NULL};
  static const char *const mph_w[] = {"mph", NULL};
  static const char *const mps_w[] = {"mps", NULL};
  static const char *const km_w[] = {"km",        "kilometre",  "kilometres",
                                     "kilometer", "kilometers", NULL};
  static const char *const mi_w[] = {"mi", "mile", "miles", NULL};
  static const char *const m_w[] = {"m",     "metre",  "metres",
                                    "meter", "meters", NULL};
  static const char *const h_w[] = {"h", "hr", "hour", NULL};
  static const char *const s_w[] = {"s", "sec", "second", NULL};
  static const char *const per_w[] = {"per", NULL};
  name_words nw;
  split_name(name, &nw);
  for (int i = 0; i < nw.n; i++) {
    int j = i + 1; /* the word after it, past a "per" */
    if (j < nw.n && has_word_at(&nw, j, per_w)) j++;
    int then_h = j < nw.n && has_word_at(&nw, j, h_w);
    int then_s = j < nw.n && has_word_at(&nw, j, s_w);
    if (has_word_at(&nw, i, kmh_w) || (has_word_at(&nw, i, km_w) && then_h))
      return AEV_UNIT_KMH;
    if (has_word_at(&nw, i, mph_w) || (has_word_at(&nw, i, mi_w) && then_h))
      return AEV_UNIT_MPH;
    if (has_word_at(&nw, i, mps_w) || (has_word_at(&nw, i, m_w) && then_s))
      return AEV_UNIT_MPS;
    if (has_word_at(&nw, i, unknown_w) || has_word_at(&nw, i, km_w) ||
        has_word_at(&nw, i, mi_w) || (has_word_at(&nw, i, m_w) && then_h))
      return UNIT_NOT_READ;
  }
  /* A unit written into a longer word ("speedkmh", "SPEEDKPH"),
   * case-insensitively; km before mph, which "kmph" also holds. */
  char low[256];
  size_t n = 0;
  for (; name[n] && n + 1 < sizeof low; n++)
    low[n] = (char)tolower((unsigned char)name[n]);
  low[n] = '\0';
  static const char *const in_unknown[] = {"cmps", "mmps", "kmps", NULL};
  for (const char *const *w = in_unknown; *w; w++)
    if (strstr(low, *w)) return UNIT_NOT_READ;
  static const char *const in_kmh[] = {"kmh", "kph", "kmph", NULL};
  static const char *const in_mph[] = {"mph", NULL};
  static const char *const in_mps[] = {"mps", NULL};
  const char *const *const lists[3] = {in_kmh, in_mph, in_mps};
  static const int units[3] = {AEV_UNIT_KMH, AEV_UNIT_MPH, AEV_UNIT_MPS};
  for (int u = 0; u < 3; u++)
    for (const char *const *w = lists[u]; *w; w++)
      if (strstr(low, *w)) return units[u];
  return -1;
}

/* What a column name that is none of the exact names says it holds, for
 * the roles still without a column; a name that states a unit this reader
 * does not convert is an error, so that no column is misread or dropped
 * without a word (a grade in a column it ignored would drop the climb). */
static aev_status guess_role(const csv_reader *r, size_t i, csv_columns *cols,
                             aev_error *err) {
  static const char *const time_w[] = {"time", "timestamp", "elapsed", "sec",
                                       "secs", "seconds",   NULL};
  static const char *const not_s[] = {
      "ms",      "msec", "millis", "millisecond", "milliseconds",
      "us",      "usec", "micros", "microsecond", "microseconds",
      "ns",      "nsec", "nanos",  "nanosecond",  "nanoseconds",
      "cs",      "ds",   "min",    "mins",        "minute",
      "minutes", "h",    "hr",     "hrs",         "hour",
      "hours",   "day",  "days",   NULL};
  static const char *const speed_w[] = {"speed", "velocity", "vel", NULL};
  static const char *const grade_w[] = {"grade",   "gradient",    "slope",
                                        "incline", "inclination", NULL};
  static const char *const pct_w[] = {"%", "pct", "percent", NULL};
  static const char *const deg_w[] = {"deg", "degree", "degrees", NULL};
  static const char *const frac_w[] = {"fraction", "frac", "ratio", NULL};
  static const char *const slope_w[] = {"slope", NULL};
  static const char *const other_w[] = {
      "rad",   "radian", "radians",  "permille", "permil",
      "mille", "mil",    "promille", "mrad",     NULL};
  static const char *const elev_w[] = {"elevation", "elev",   "altitude",
                                       "alt",       "height", NULL};
  const char *name = r->fields[i];
  name_words nw;
  split_name(name, &nw);
  /* "t" is a time when a time unit follows it ("t (s)", "t_ms", "t [min]"),
   * and "v" a speed when a speed unit does ("v_kmh", "v [m/s]"): alone or
   * elsewhere they may be anything ("T_amb", a temperature) */
  static const char *const s_w[] = {"s",      "sec",     "secs",
                                    "second", "seconds", NULL};
  int time_named = has_word(&nw, time_w) ||
                   (nw.n > 1 && strcmp(nw.w[0], "t") == 0 &&
                    (has_word_at(&nw, 1, s_w) || has_word_at(&nw, 1, not_s)));
  int speed_named =
      has_word(&nw, speed_w) ||
      (nw.n > 1 && strcmp(nw.w[0], "v") == 0 && named_unit(name) != -1);
  const int role = time_named               ? 0
                   : speed_named            ? 1
                   : has_word(&nw, grade_w) ? 2
                                            : -1;
  if (role >= 0 && cols->present[role]) {
    if (!cols->by_words[role]) return AEV_OK; /* an exact name wins */
    /* two columns named alike ("wind_speed", "vehicle_speed"; EPA's
     * "Actual Speed" and "Target Speed"): which one is meant is not known */
    static const char *const what[3] = {"time", "speed", "grade"};
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s:%zu: columns '%s' and '%s' both name a %s: "
                         "which one to read is not known: remove one, or "
                         "name the one to read %s",
                         r->path, r->line, r->fields[cols->index[role]], name,
                         what[role],
                         role == 0   ? "time_s"
                         : role == 1 ? "speed_mps, speed_kmh or "
                                       "speed_mph"
                                     : "grade, grade_pct or "
                                       "slope_deg");
  }
  if (role >= 0) cols->by_words[role] = 1;
  if (role == 0) {
    if (has_word(&nw, not_s))
      return aev_error_set(err, AEV_ERR_PARSE,
                           "%s:%zu: column '%s': a time in another unit than "
                           "seconds is not read: give seconds (name the "
                           "column time_s)",
                           r->path, r->line, name);
    cols->index[0] = i;
    cols->present[0] = 1;
  } else if (role == 1) {
    /* its unit is checked with the speed column's, in csv_find_columns */
    cols->index[1] = i;
    cols->present[1] = 1;
  } else if (role == 2) {
    /* SUMO's fcd-output through its tools/xml/xml2csv.py: degrees */
    if (aev__str_ieq(name, "vehicle_slope"))
      cols->grade_unit = GRADE_DEGREES;
    else if (has_word(&nw, pct_w))
      cols->grade_unit = GRADE_PERCENT;
    else if (has_word(&nw, deg_w))
      cols->grade_unit = GRADE_DEGREES;
    else if (has_word(&nw, other_w))
      return aev_error_set(err, AEV_ERR_PARSE,
                           "%s:%zu: column '%s': a grade in a unit this reader "
                           "does not know: name the column grade (rise over "
                           "run, 0.05 for 5 %%), grade_pct or slope_deg",
                           r->path, r->line, name);
    else if (has_word(&nw, slope_w) && !has_word(&nw, frac_w))
      return aev_error_set(err, AEV_ERR_PARSE,
                           "%s:%zu: column '%s': a slope without a unit "
                           "(SUMO's slope is in degrees): name the column "
                           "slope_deg, grade_pct, or grade for rise over run",
                           r->path, r->line, name);
    cols->index[2] = i;
    cols->present[2] = 1;
  } else if (!cols->present[2] && has_word(&nw, elev_w)) {
    cols->elevation = i + 1;
  }
  return AEV_OK;
}

static aev_status csv_find_columns(const csv_reader *r, int header,
                                   csv_columns *cols, aev_error *err) {
  static const char *const names_time[] = {"time", "t", "time_s", "cycSecs",
                                           "secs", "s", NULL};
  static const char *const names_speed[] = {
      "speed",  "v",   "speed_mps", "speed_kmh", "speed_mph",
      "cycMps", "mps", "kmh",       "mph",       NULL};
  static const char *const names_grade[] = {"grade", "cycGrade", NULL};
  static const char *const *const names[3] = {names_time, names_speed,
                                              names_grade};
  static const char *const roles[3] = {"time", "speed", "grade"};

  memset(cols, 0, sizeof *cols);
  cols->speed_unit = -1;
  if (!header) {
    /* Without names the first two columns are time and speed; what more
     * there is (SUMO's emissionsDrivingCycle timeline: time;speed;
     * acceleration;slope) cannot be told apart, so it is not dropped
     * without a word. Empty trailing fields do not count. */
    size_t used = r->nfields;
    while (used > 2 && r->fields[used - 1][0] == '\0')
      used--;
    if (used > 2)
      return aev_error_set(
          err, AEV_ERR_PARSE,
          "%s:%zu: no header, and %zu columns: without names the first two "
          "are time (s) and speed, and what the others hold (a grade? an "
          "acceleration? in which unit?) is not known: add a header line "
          "naming them (e.g. time_s,speed_mps,accel,slope_deg), or keep only "
          "time and speed",
          r->path, r->line, used);
  }
  for (size_t i = 0; header && i < r->nfields; i++) {
    for (int role = 0; role < 3; role++) {
      if (!cols->present[role] && name_in(r->fields[i], names[role])) {
        cols->index[role] = i;
        cols->present[role] = 1;
        break;
      }
    }
  }
  /* Then the names that say what they hold ("Test Time, secs",
   * "slope_deg"), for the roles still without a column. */
  for (size_t i = 0; header && i < r->nfields; i++) {
    int taken = 0;
    for (int role = 0; role < 3; role++)
      taken |= cols->present[role] && cols->index[role] == i;
    if (taken) continue;
    aev_status st = guess_role(r, i, cols, err);
    if (st != AEV_OK) return st;
  }
  if (!cols->present[2] && cols->elevation)
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s:%zu: column '%s': an elevation is not read: give "
                         "the grade (rise over run) in a column named grade, "
                         "or leave the column out for a flat road",
                         r->path, r->line, r->fields[cols->elevation - 1]);
  /* A header that names no time or no speed column: its first two columns
   * may be anything (a distance, an acceleration), so none is guessed. */
  for (int role = 0; header && role < 2; role++)
    if (!cols->present[role])
      return aev_error_set(
          err, AEV_ERR_PARSE,
          "%s:%zu: the header names no %s column: name the column of %s",
          r->path, r->line, roles[role],
          role == 0 ? "times in seconds time_s (or 'Time (s)')"
                    : "speeds speed_mps, speed_kmh or speed_mph (or 'Speed "
                      "(km/h)')");
  /* Otherwise (no header) the first two columns: time, then speed. */
  if (!cols->present[0]) {
    cols->index[0] = (cols->present[1] && cols->index[1] == 0) ? 1 : 0;
    cols->present[0] = 1;
  }
  if (!cols->present[1]) {
    cols->index[1] = cols->index[0] == 0 ? 1 : 0;
    cols->present[1] = 1;
  }
  for (int role = 0; role < 3; role++) {
    const char *name = roles[role];
    if (header && cols->present[role] && cols->index[role] < r->nfields &&
        r->fields[cols->index[role]][0] != '\0')
      name = r->fields[cols->index[role]];
    snprintf(cols->name[role], sizeof cols->name[role], "%s", name);
  }
  if (header && cols->index[1] < r->nfields)
    cols->speed_unit = named_unit(r->fields[cols->index[1]]);
  if (cols->speed_unit == UNIT_NOT_READ)
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s:%zu: column '%s': a speed unit this reader "
                         "does not know: give m/s, km/h or mph (name the "
                         "column speed_mps, speed_kmh or speed_mph)",
                         r->path, r->line, r->fields[cols->index[1]]);
  /* an id column: "id", "vehicle_id" (SUMO's fcd-output), "trip ID" */
  for (size_t i = 0; header && i < r->nfields && !cols->has_id; i++) {
    name_words nw;
    split_name(r->fields[i], &nw);
    if (nw.n > 0 && strcmp(nw.w[nw.n - 1], "id") == 0) {
      cols->has_id = 1;
      cols->id_index = i;
      snprintf(cols->id_name, sizeof cols->id_name, "%s", r->fields[i]);
    }
  }
  return AEV_OK;
}

/* A grade read in the unit its column's name states, as rise over run:
 * percent / 100, or the tangent of an angle in degrees (SUMO's slope). Its
 * range is checked in that unit, where the message can name the value
 * read: up to 100 % or 45 degrees, a grade of 1. */
static aev_status grade_from_unit(const char *where, const char *col,
                                  grade_unit unit, double *g, aev_error *err) {
  if (unit == GRADE_FRACTION || !isfinite(*g)) return AEV_OK;
  if (unit == GRADE_PERCENT) {
    if (!(*g >= -100.0 && *g <= 100.0))
      return aev_error_set(err, AEV_ERR_RANGE,
                           "%s: column '%s': grade %.10g %% is outside [-100 "
                           "%%, 100 %%]",
                           where, col, *g);
    *g /= 100.0;
  } else {
    if (!(*g >= -45.0 && *g <= 45.0))
      return aev_error_set(err, AEV_ERR_RANGE,
                           "%s: column '%s': slope %.10g degrees is outside "
                           "[-45, 45] (a grade of 1 at most)",
                           where, col, *g);
    *g = *g == 45.0 ? 1.0 : (*g == -45.0 ? -1.0 : tan(*g * AEV_RAD_PER_DEG));
  }
  return AEV_OK;
}

/* Growable sample arrays. */
typedef struct {
  double *t, *v, *g;
  size_t n, cap;
} sample_buf;

static int samples_push(sample_buf *s, double t, double v, double g) {
  if (s->n == s->cap) {
    size_t cap = s->cap != 0 ? 2 * s->cap : 1024;
    double *nt = realloc(s->t, cap * sizeof *nt);
    if (nt == NULL) return 0;
    s->t = nt;
    double *nv = realloc(s->v, cap * sizeof *nv);
    if (nv == NULL) return 0;
    s->v = nv;
    double *ng = realloc(s->g, cap * sizeof *ng);
    if (ng == NULL) return 0;
    s->g = ng;
    s->cap = cap;
  }
  s->t[s->n] = t;
  s->v[s->n] = v;
  s->g[s->n] = g;
  s->n++;
  return 1;
}

/* Reads one field of the current row as a number. */
static aev_status csv_field(const csv_reader *r, const csv_columns *cols,
                            int role, double *x, aev_error *err) {
  const size_t i = cols->index[role];
  if (i >= r->nfields || r->fields[i][0] == '\0')
    return aev_error_set(
        err, AEV_ERR_MISSING,
        "%s:%zu: column '%s': missing value (the row has %zu field%s)", r->path,
        r->line, cols->name[role], r->nfields, r->nfields == 1 ? "" : "s");
  if (!parse_number(r->fields[i], x))
    return aev_error_set(
        err, AEV_ERR_PARSE,
        "%s:%zu: column '%s': expected a number, got '%.40s'%s", r->path,
        r->line, cols->name[role], r->fields[i],
        r->sep != ',' && strchr(r->fields[i], ',')
            ? " (a decimal comma? write 1.5, not 1,5)"
            : "");
  return AEV_OK;
}

static aev_status csv_read_samples(csv_reader *r, aev_speed_unit *unit,
                                   sample_buf *s, aev_error *err) {
  int rc;
  while ((rc = csv_read_line(r, err)) == 1 && !is_content(r->buf)) {
  }
  if (rc < 0) return r->status;
  if (rc == 0)
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s: no samples (a cycle needs at least 2)", r->path);

  /* Excel's "sep=;" first line sets the separator; otherwise the first
   * line's is taken (guess_sep). */
  char forced = 0;
  if (tolower((unsigned char)r->buf[0]) == 's' &&
      tolower((unsigned char)r->buf[1]) == 'e' &&
      tolower((unsigned char)r->buf[2]) == 'p' && r->buf[3] == '=' &&
      r->buf[4] != '\0' && r->buf[5] == '\0') {
    forced = r->buf[4];
    while ((rc = csv_read_line(r, err)) == 1 && !is_content(r->buf)) {
    }
    if (rc < 0) return r->status;
    if (rc == 0)
      return aev_error_set(err, AEV_ERR_PARSE,
                           "%s: no samples after the \"sep=%c\" line", r->path,
                           forced);
  }
  r->sep = forced ? forced : guess_sep(r->buf);
  aev_status st = csv_split(r, r->sep, err);
  if (st != AEV_OK) return st;
  double x;
  int header = !parse_number(r->fields[0], &x);
  csv_columns cols;
  st = csv_find_columns(r, header, &cols, err);
  if (st != AEV_OK && header && r->nfields == 1) {
    /* EPA's schedule files open with a title line ("EPA Urban
     * Dynamometer Driving Schedule"): a line of one field, then the
     * header. Otherwise it was the header, and its error stands. */
    const aev_status title_st = st;
    aev_error title_err = err ? *err : (aev_error){0};
    while ((rc = csv_read_line(r, err)) == 1 && !is_content(r->buf)) {
    }
    if (rc < 0) return r->status;
    if (!forced) r->sep = guess_sep(r->buf);
    if (rc == 1 && (st = csv_split(r, r->sep, err)) != AEV_OK) return st;
    if (rc == 0 || r->nfields < 2 || parse_number(r->fields[0], &x)) {
      if (err) *err = title_err;
      return title_st;
    }
    st = csv_find_columns(r, header, &cols, err);
  }
  if (st != AEV_OK) return st;
  const char sep = r->sep;
  const size_t first_line = r->line, first_fields = r->nfields;
  const char *const col_names[3] = {cols.name[0], cols.name[1], cols.name[2]};
  static const char *const unit_names[3] = {"m/s", "km/h", "mph"};
  static const char *const unit_words[3] = {"mps", "kmh", "mph"};
  if (*unit == AEV_UNIT_AUTO)
    *unit =
        cols.speed_unit >= 0 ? (aev_speed_unit)cols.speed_unit : AEV_UNIT_MPS;
  else if (cols.speed_unit >= 0 && cols.speed_unit != (int)*unit)
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s:%zu: column '%s' is in %s, but the speed unit "
                         "asked for is %s (--unit %s): give --unit %s or "
                         "none, or rename the column",
                         r->path, first_line, cols.name[1],
                         unit_names[cols.speed_unit], unit_names[*unit],
                         unit_words[*unit], unit_words[cols.speed_unit]);

  char first_id[128] = "", first_row[32] = "";
  /* Without a header the first line, already split, is the first row. */
  int split = !header;
  for (rc = split ? 1 : csv_read_line(r, err); rc == 1;
       rc = csv_read_line(r, err), split = 0) {
    if (!split) {
      if (!is_content(r->buf)) continue;
      if ((st = csv_split(r, sep, err)) != AEV_OK) return st;
    }
    /* A row longer than the first line (empty trailing fields aside) was
     * shifted: one field too many, or a decimal comma ("1,5") split in
     * two, which would otherwise be read as two other numbers. */
    size_t used = r->nfields;
    while (used > first_fields && r->fields[used - 1][0] == '\0')
      used--;
    if (used > first_fields)
      return aev_error_set(err, AEV_ERR_PARSE,
                           "%s:%zu: %zu fields, but line %zu has %zu: a field "
                           "too many%s",
                           r->path, r->line, used, first_line, first_fields,
                           sep == ',' ? ", or a decimal comma (write 1.5, not "
                                        "1,5)"
                                      : "");
    double t, v, g = 0.0;
    if ((st = csv_field(r, &cols, 0, &t, err)) != AEV_OK ||
        (st = csv_field(r, &cols, 1, &v, err)) != AEV_OK ||
        (cols.present[2] && (st = csv_field(r, &cols, 2, &g, err)) != AEV_OK)) {
      if (cols.has_id && cols.id_index < r->nfields &&
          r->fields[cols.id_index][0] == '\0') {
        /* SUMO's fcd-output through xml2csv: one empty row per step with
         * no vehicle in the network, then one row per vehicle and step */
        char msg[AEV_ERROR_MESSAGE_SIZE];
        snprintf(msg, sizeof msg, "%s", err ? err->message : "");
        return aev_error_set(err, st,
                             "%s (its '%s' is empty: a row for a step with no "
                             "vehicle, as SUMO's fcd-output through xml2csv "
                             "writes; a cycle is one vehicle's rows: keep the "
                             "header and the rows of one %s)",
                             msg, cols.id_name, cols.id_name);
      }
      return st;
    }
    char where[WHERE_SIZE];
    aev__format_cut(where, sizeof where, "%s:%zu", r->path, r->line);
    /* One vehicle's rows: the id stays the same (times that go on rising
     * across vehicles would join their trips into one cycle). */
    if (cols.has_id && cols.id_index < r->nfields) {
      const char *id = r->fields[cols.id_index];
      if (s->n == 0)
        snprintf(first_id, sizeof first_id, "%s", id);
      else if (strncmp(id, first_id, sizeof first_id - 1) != 0)
        return aev_error_set(err, AEV_ERR_PARSE,
                             "%s: column '%s': '%.60s' after '%.60s' (the "
                             "file has an id column, '%s': a trace of several "
                             "vehicles; a cycle is one vehicle's rows, as "
                             "aevsim sumo --export-cycles writes them)",
                             where, cols.id_name, id, first_id, cols.id_name);
    }
    /* Beyond any road vehicle: a speed in another unit than its column
     * says (km/h read as m/s reaches 131 m/s on WLTC; this is more). */
    const double v_mps = *unit == AEV_UNIT_KMH   ? v / AEV_KMH_PER_MPS
                         : *unit == AEV_UNIT_MPH ? v * AEV_MPS_PER_MPH
                                                 : v;
    if (isfinite(v_mps) && v_mps > CSV_MAX_SPEED_MPS)
      return aev_error_set(err, AEV_ERR_RANGE,
                           "%s: column '%s': speed %.10g %s is beyond any road "
                           "vehicle's (at most %.0f m/s, %.0f km/h): is the "
                           "column in another unit?",
                           where, cols.name[1], v, unit_names[*unit],
                           CSV_MAX_SPEED_MPS,
                           CSV_MAX_SPEED_MPS * AEV_KMH_PER_MPS);
    if ((st = grade_from_unit(where, cols.name[2], cols.grade_unit, &g, err)) !=
        AEV_OK)
      return st;
    st = check_sample(where, col_names, t, s->n > 0 ? &s->t[s->n - 1] : NULL, v,
                      g, err);
    if (st != AEV_OK) return st;
    if (s->n == 0) snprintf(first_row, sizeof first_row, "line %zu", r->line);
    st = check_time_scale(where, cols.name[0], t, s->n > 0 ? s->t[0] : t,
                          first_row, err);
    if (st != AEV_OK) return st;
    if (!samples_push(s, t, v, g))
      return aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory", r->path,
                           r->line);
  }
  if (rc < 0) return r->status;
  if (s->n < 2)
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s: a cycle needs at least 2 samples, found %zu",
                         r->path, s->n);
  return AEV_OK;
}

aev_status aev_cycle_load_csv(const char *path, aev_speed_unit unit,
                              double dt_s, aev_cycle **out, aev_error *err) {
  if (out == NULL)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_cycle_load_csv: out must not be NULL");
  *out = NULL;
  if (path == NULL)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_cycle_load_csv: path must not be NULL");
  if (unit != AEV_UNIT_MPS && unit != AEV_UNIT_KMH && unit != AEV_UNIT_MPH &&
      unit != AEV_UNIT_AUTO)
    return aev_error_set(err, AEV_ERR_ARGUMENT, "%s: unknown speed unit %d",
                         path, (int)unit);
  aev_status st = check_dt(path, dt_s, err);
  if (st != AEV_OK) return st;

  csv_reader r = {0};
  r.path = path;
  r.fp = fopen(path, "r");
  if (r.fp == NULL)
    return aev_error_set(err, AEV_ERR_IO, "%s: cannot open cycle file: %s",
                         path, strerror(errno));
  sample_buf s = {0};
  st = csv_read_samples(&r, &unit, &s, err);
  fclose(r.fp);
  free(r.buf);
  free(r.fields);

  if (st == AEV_OK) {
    for (size_t i = 0; i < s.n; i++) {
      if (unit == AEV_UNIT_KMH)
        s.v[i] /= AEV_KMH_PER_MPS;
      else if (unit == AEV_UNIT_MPH)
        s.v[i] *= AEV_MPS_PER_MPH;
    }
    st = cycle_build(path, s.t, s.v, s.g, s.n, dt_s, out, err);
  }
  free(s.t);
  free(s.v);
  free(s.g);
  return st;
}

/* ---- the handle ---- */

void aev_cycle_free(aev_cycle **c) {
  if (c == NULL || *c == NULL) return;
  free((*c)->name);
  free((*c)->speed_mps);
  free((*c)->grade);
  free(*c);
  *c = NULL;
}

const char *aev_cycle_name(const aev_cycle *c) {
  return c != NULL ? c->name : NULL;
}

size_t aev_cycle_length(const aev_cycle *c) {
  return c != NULL ? c->n : 0;
}

double aev_cycle_dt_s(const aev_cycle *c) {
  return c != NULL ? c->dt_s : 0.0;
}

double aev_cycle_duration_s(const aev_cycle *c) {
  return c != NULL ? (double)(c->n - 1) * c->dt_s : 0.0;
}

double aev_cycle_source_duration_s(const aev_cycle *c) {
  return c != NULL ? c->source_duration_s : 0.0;
}

const double *aev_cycle_speed_mps(const aev_cycle *c) {
  return c != NULL ? c->speed_mps : NULL;
}

const double *aev_cycle_grade(const aev_cycle *c) {
  return c != NULL ? c->grade : NULL;
}

double aev_cycle_distance_m(const aev_cycle *c) {
  return c != NULL ? c->distance_m : 0.0;
}

double aev_cycle_max_speed_mps(const aev_cycle *c) {
  return c != NULL ? c->max_speed_mps : 0.0;
}

static const char saved_header[] = "time_s,speed_mps,grade\n";

aev_status aev_cycle_save_csv(const char *path, double dt_s,
                              const double *speed_mps, const double *grade,
                              size_t n, aev_error *err) {
  if (!(dt_s > 0.0) || (n > 0 && !speed_mps))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: a cycle needs dt > 0 and its speeds", path);
  aev__out_file f;
  aev_status st = aev__out_open(&f, path, "the cycle", err);
  if (st != AEV_OK) return st;
  fputs(saved_header, f.fp);
  for (size_t k = 0; k < n; k++)
    fprintf(f.fp, "%.3f,%.6f,%.8f\n", (double)k * dt_s, speed_mps[k],
            grade ? grade[k] : 0.0);
  return aev__out_close(&f, 0, err);
}

int aev__cycle_name_char(unsigned char ch, int first) {
  return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
         (ch >= '0' && ch <= '9') || ch == '-' || ch == '_' ||
         (ch == '.' && !first);
}

/* NAME.csv with a NAME an export could have given a vehicle. */
static int saved_name(const char *name) {
  size_t len = strlen(name);
  if (len < 5 || strcmp(name + len - 4, ".csv") != 0) return 0;
  for (size_t i = 0; i + 4 < len; i++)
    if (!aev__cycle_name_char((unsigned char)name[i], i == 0)) return 0;
  return 1;
}

static int has_saved_header(const char *path) {
  char buf[sizeof saved_header] = "";
  FILE *f = fopen(path, "r");
  if (!f) return 0;
  size_t n = fread(buf, 1, sizeof saved_header - 1, f);
  fclose(f);
  return n == sizeof saved_header - 1 && memcmp(buf, saved_header, n) == 0;
}

void aev__cycle_remove_saved(const char *dir) {
  char path[4096];
  DIR *d = opendir(dir);
  if (!d) return;
  for (struct dirent *e; (e = readdir(d)) != NULL;) {
    if (!saved_name(e->d_name)) continue;
    if (snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >=
        (int)sizeof path)
      continue; /* a path too long is none of ours */
    if (has_saved_header(path)) remove(path);
  }
  closedir(d);
}
