/* io/table_csv.c - the CSV tables aevsim writes, read column by column: a
 * header, then rows of which only the requested columns are parsed and kept.
 *
 * Lines are read with getline, so no line is too long; each is split in
 * place at commas into a pointer array that is reused from line to line.
 * Ids are interned in an open-addressing hash table (FNV-1a, linear probing,
 * at most half full) so that a row stores an index, not a string. */
#define _POSIX_C_SOURCE 200809L

#include "aev/table.h"
#include "io/fsutil.h"
#include "strutil.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct aev_table {
  char *path;
  FILE *fp;      /* open between aev_table_open and aev_table_read */
  size_t lineno; /* lines read so far */
  int rows_read; /* aev_table_read was called */

  char *header; /* the header line; names point into it */
  char **names;
  size_t n_cols;

  /* the kept rows: one array per requested column, and the id of each */
  size_t n_req;
  double **values;
  size_t *row_ids; /* NULL without an id column */
  int with_ids;
  size_t n_rows, cap, skipped;

  /* the distinct ids, in order of first appearance, with a hash index */
  char **ids;
  size_t n_ids, ids_cap;
  size_t *slot; /* index + 1, 0 = free */
  size_t n_slots;
};

/* ---- units ---- */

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

const char *aev_table_unit(const char *column, size_t *base_len) {
  if (column == NULL) return NULL;
  const char *us = strrchr(column, '_');
  const char *unit = us != NULL && us > column ? unit_of(us + 1) : NULL;
  if (unit != NULL && base_len != NULL) *base_len = (size_t)(us - column);
  return unit;
}

/* ---- lines and fields ---- */

static void chomp(char *line) {
  size_t n = strlen(line);
  while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r'))
    line[--n] = '\0';
}

/* The offset of the first byte of line[0, n) that text does not have (a
 * control byte other than tab, or a '\r' before the line end), or -1. */
static long binary_byte(const char *line, size_t n) {
  while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r'))
    n--;
  for (size_t i = 0; i < n; i++) {
    const unsigned char c = (unsigned char)line[i];
    if ((c < 0x20 && c != '\t') || c == 0x7f) return (long)i;
  }
  return -1;
}

/* Splits line in place at commas; *fields grows as needed. Returns the
 * number of fields, or 0 when out of memory (a line has at least one). */
static size_t split_fields(char *line, char ***fields, size_t *cap) {
  size_t n = 0;
  for (char *p = line;;) {
    if (n == *cap) {
      size_t c = *cap != 0 ? 2 * *cap : 32;
      char **f =
          c <= SIZE_MAX / sizeof *f ? realloc(*fields, c * sizeof *f) : NULL;
      if (f == NULL) return 0;
      *fields = f;
      *cap = c;
    }
    (*fields)[n++] = p;
    if (*p == '"') {
      /* A quoted field (aevsim quotes ids and reasons): unquoted in place,
       * "" for a quote; what follows the closing quote up to the comma is
       * kept. A quote left open runs to the end of the line. */
      char *out = p;
      const char *in = p + 1;
      while (*in != '\0') {
        if (in[0] == '"' && in[1] == '"') {
          *out++ = '"';
          in += 2;
        } else if (in[0] == '"') {
          in++;
          break;
        } else {
          *out++ = *in++;
        }
      }
      while (*in != '\0' && *in != ',')
        *out++ = *in++;
      const int more = *in == ',';
      *out = '\0';
      if (!more) return n;
      p = (char *)in + 1;
      continue;
    }
    char *comma = strchr(p, ',');
    if (comma == NULL) return n;
    *comma = '\0';
    p = comma + 1;
  }
}

/* A number; an empty cell (aevsim writes one for a missing value) is NaN. */
static int parse_value(const char *s, double *out) {
  while (*s == ' ')
    s++;
  if (*s == '\0') {
    *out = NAN;
    return 0;
  }
  if (aev__hex_like(s)) return -1;
  char *end = NULL;
  double v = strtod(s, &end);
  if (end == s) return -1;
  while (*end == ' ')
    end++;
  if (*end != '\0') return -1;
  *out = v;
  return 0;
}

/* ---- opening ---- */

aev_status aev_table_open(const char *path, aev_table **out, aev_error *err) {
  if (out == NULL || path == NULL)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_table_open: path and out must not be NULL");
  *out = NULL;
  aev_table *t = calloc(1, sizeof *t);
  size_t len = strlen(path) + 1;
  if (t == NULL || (t->path = malloc(len)) == NULL) {
    free(t);
    return aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", path);
  }
  memcpy(t->path, path, len);
  errno = 0;
  t->fp = fopen(path, "r");
  if (t->fp == NULL) {
    aev_status st = aev_error_set(err, AEV_ERR_IO, "%s: cannot open: %s", path,
                                  strerror(errno));
    aev_table_free(&t);
    return st;
  }

  size_t cap = 0, fcap = 0;
  aev_status st = AEV_OK;
  errno = 0;
  ssize_t got = getline(&t->header, &cap, t->fp);
  long bad = got > 0 ? binary_byte(t->header, (size_t)got) : -1;
  if (bad >= 0) {
    st = aev__not_text(err, path, 1, (unsigned char)t->header[bad], t->header,
                       (size_t)bad);
  } else if (got < 0) {
    if (ferror(t->fp))
      st = aev_error_set(err, AEV_ERR_IO, "%s: cannot read: %s", path,
                         strerror(errno));
    else if (errno == ENOMEM)
      st = aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", path);
    else
      st = aev_error_set(
          err, AEV_ERR_PARSE,
          "%s: empty file (expected a header line of column names)", path);
  } else {
    t->lineno = 1;
    chomp(t->header);
    char *names = t->header;
    if (strncmp(names, "\xEF\xBB\xBF", 3) == 0) names += 3; /* UTF-8 BOM */
    /* battery.xml, say: no CSV header starts with a tag. */
    const char *lead = names + strspn(names, " \t");
    if (*lead == '<')
      st = aev_error_set(err, AEV_ERR_PARSE,
                         "%s:1: not a CSV file: it starts with '%.20s' (XML?); "
                         "expected a header line of column names",
                         path, lead);
    else
      t->n_cols = split_fields(names, &t->names, &fcap);
    if (st == AEV_OK && t->n_cols == 0)
      st = aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", path);
    for (size_t i = 0; i < t->n_cols && st == AEV_OK; i++)
      if (t->names[i][0] == '\0')
        st = aev_error_set(err, AEV_ERR_PARSE, "%s:1: column %zu has no name",
                           path, i + 1);
    /* A name given twice: which of the two is meant cannot be known. */
    for (size_t i = 0; i < t->n_cols && st == AEV_OK; i++)
      for (size_t j = i + 1; j < t->n_cols && st == AEV_OK; j++)
        if (strcmp(t->names[i], t->names[j]) == 0)
          st = aev_error_set(err, AEV_ERR_PARSE,
                             "%s:1: column '%s' appears twice in the header "
                             "(fields %zu and %zu)",
                             path, t->names[i], i + 1, j + 1);
  }
  if (st != AEV_OK) {
    aev_table_free(&t);
    return st;
  }
  *out = t;
  return AEV_OK;
}

void aev_table_free(aev_table **tp) {
  if (tp == NULL || *tp == NULL) return;
  aev_table *t = *tp;
  if (t->fp != NULL) fclose(t->fp);
  free(t->path);
  free(t->header);
  free(t->names);
  for (size_t k = 0; k < t->n_req && t->values != NULL; k++)
    free(t->values[k]);
  free(t->values);
  free(t->row_ids);
  for (size_t i = 0; i < t->n_ids; i++)
    free(t->ids[i]);
  free(t->ids);
  free(t->slot);
  free(t);
  *tp = NULL;
}

const char *aev_table_path(const aev_table *t) {
  return t != NULL ? t->path : NULL;
}

/* ---- columns ---- */

size_t aev_table_column_count(const aev_table *t) {
  return t != NULL ? t->n_cols : 0;
}

const char *aev_table_column_name(const aev_table *t, size_t col) {
  return t != NULL && col < t->n_cols ? t->names[col] : NULL;
}

int aev_table_has_column(const aev_table *t, const char *name, size_t *col) {
  if (t == NULL || name == NULL) return 0;
  for (size_t i = 0; i < t->n_cols; i++)
    if (strcmp(t->names[i], name) == 0) {
      if (col != NULL) *col = i;
      return 1;
    }
  return 0;
}

/* Sets err to the message of fmt (with name) followed by the columns and a
 * closing ')'; a list too long for the record ends in "...)". */
static aev_status column_error(const aev_table *t, aev_error *err,
                               aev_status st, const char *fmt,
                               const char *name) {
  if (err == NULL) return st;
  aev_error_set(err, st, fmt, name);
  char *msg = err->message;
  const size_t size = sizeof err->message;
  size_t len = strlen(msg);
  int cut = 0;
  for (size_t i = 0; i < t->n_cols && !cut; i++) {
    const char *sep = i > 0 ? ", " : "";
    size_t need = strlen(sep) + strlen(t->names[i]);
    int last = i + 1 == t->n_cols;
    /* Room for this name and ")", and for "...)" unless it is the last. */
    if (len + need + (last ? 2 : 5) > size) {
      cut = 1;
    } else {
      snprintf(msg + len, size - len, "%s%s", sep, t->names[i]);
      len += need;
    }
  }
  if (cut && len + 5 > size) len = size - 5;
  snprintf(msg + len, size - len, "%s", cut ? "...)" : ")");
  return st;
}

aev_status aev_table_find_column(const aev_table *t, const char *name,
                                 size_t *col, aev_error *err) {
  if (t == NULL || name == NULL || col == NULL)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_table_find_column: NULL argument");
  if (aev_table_has_column(t, name, col)) return AEV_OK;
  size_t len = strlen(name), found = 0, n_found = 0;
  for (size_t i = 0; i < t->n_cols; i++) {
    const char *c = t->names[i];
    if (strncmp(c, name, len) == 0 && c[len] == '_' &&
        unit_of(c + len + 1) != NULL && n_found++ == 0)
      found = i;
  }
  if (n_found == 1) {
    *col = found;
    return AEV_OK;
  }
  if (n_found > 1)
    return column_error(t, err, AEV_ERR_ARGUMENT,
                        "%s: several columns match (columns: ", name);
  return column_error(t, err, AEV_ERR_MISSING,
                      "unknown column '%s' (columns: ", name);
}

/* ---- ids ---- */

static size_t id_hash(const char *s) {
  size_t h = (size_t)1469598103934665603u;
  for (; *s; s++)
    h = (h ^ (unsigned char)*s) * (size_t)1099511628211u;
  return h;
}

static int id_grow(aev_table *t) {
  size_t ns = t->n_slots != 0 ? 2 * t->n_slots : 256;
  size_t *slot =
      ns <= SIZE_MAX / sizeof *slot ? calloc(ns, sizeof *slot) : NULL;
  if (slot == NULL) return -1;
  for (size_t i = 0; i < t->n_ids; i++) {
    size_t k = id_hash(t->ids[i]) & (ns - 1);
    while (slot[k])
      k = (k + 1) & (ns - 1);
    slot[k] = i + 1;
  }
  free(t->slot);
  t->slot = slot;
  t->n_slots = ns;
  return 0;
}

/* The slot of s: the one holding it, or the free one where it goes. */
static size_t id_slot(const aev_table *t, const char *s) {
  size_t k = id_hash(s) & (t->n_slots - 1);
  while (t->slot[k] && strcmp(t->ids[t->slot[k] - 1], s) != 0)
    k = (k + 1) & (t->n_slots - 1);
  return k;
}

/* Sets *id to the index of s, adding it if new; -1 when out of memory. */
static int id_intern(aev_table *t, const char *s, size_t *id) {
  if (2 * (t->n_ids + 1) > t->n_slots && id_grow(t) != 0) return -1;
  size_t k = id_slot(t, s);
  if (t->slot[k]) {
    *id = t->slot[k] - 1;
    return 0;
  }
  if (t->n_ids == t->ids_cap) {
    size_t c = t->ids_cap != 0 ? 2 * t->ids_cap : 64;
    char **ids = realloc(t->ids, c * sizeof *ids);
    if (ids == NULL) return -1;
    t->ids = ids;
    t->ids_cap = c;
  }
  size_t len = strlen(s) + 1;
  char *copy = malloc(len);
  if (copy == NULL) return -1;
  memcpy(copy, s, len);
  t->ids[t->n_ids] = copy;
  t->slot[k] = ++t->n_ids;
  *id = t->n_ids - 1;
  return 0;
}

size_t aev_table_id_count(const aev_table *t) {
  return t != NULL ? t->n_ids : 0;
}

const char *aev_table_id_name(const aev_table *t, size_t id) {
  return t != NULL && id < t->n_ids ? t->ids[id] : NULL;
}

int aev_table_find_id(const aev_table *t, const char *name, size_t *id) {
  if (t == NULL || name == NULL || t->n_slots == 0) return 0;
  size_t k = id_slot(t, name);
  if (!t->slot[k]) return 0;
  if (id != NULL) *id = t->slot[k] - 1;
  return 1;
}

/* ---- rows ---- */

static int rows_grow(aev_table *t) {
  size_t c = t->cap != 0 ? 2 * t->cap : 1024;
  if (c > SIZE_MAX / sizeof(double) || c > SIZE_MAX / sizeof(size_t)) return -1;
  for (size_t k = 0; k < t->n_req; k++) {
    double *v = realloc(t->values[k], c * sizeof *v);
    if (v == NULL) return -1;
    t->values[k] = v;
  }
  if (t->with_ids) {
    size_t *ids = realloc(t->row_ids, c * sizeof *ids);
    if (ids == NULL) return -1;
    t->row_ids = ids;
  }
  t->cap = c;
  return 0;
}

static aev_status check_request(const aev_table *t, const aev_table_request *r,
                                aev_error *err) {
  if (r == NULL || (r->columns == NULL && r->n_columns > 0))
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: aev_table_read: NULL request or columns",
                         t->path);
  if (t->rows_read)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: the rows have already been read", t->path);
  for (size_t k = 0; k < r->n_columns; k++)
    if (r->columns[k] >= t->n_cols)
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "%s: requested column %zu, but the header has %zu",
                           t->path, r->columns[k] + 1, t->n_cols);
  if (r->id_column != AEV_TABLE_NO_COLUMN && r->id_column >= t->n_cols)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "%s: id column %zu, but the header has %zu", t->path,
                         r->id_column + 1, t->n_cols);
  return AEV_OK;
}

/* One data line, split into fields: checked, then kept or left out. */
static aev_status read_row(aev_table *t, const aev_table_request *r,
                           char **fields, size_t n, aev_error *err) {
  if (n != t->n_cols)
    return aev_error_set(err, AEV_ERR_PARSE,
                         "%s:%zu: %zu fields, but the header has %zu columns",
                         t->path, t->lineno, n, t->n_cols);
  size_t id = 0;
  if (t->with_ids) {
    const char *name = fields[r->id_column];
    if (id_intern(t, name, &id) != 0)
      return aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory", t->path,
                           t->lineno);
    if (r->keep != NULL && !r->keep(r->user, id, name)) {
      t->skipped++;
      return AEV_OK;
    }
  }
  if (t->n_rows == t->cap && rows_grow(t) != 0)
    return aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory", t->path,
                         t->lineno);
  for (size_t k = 0; k < r->n_columns; k++) {
    size_t c = r->columns[k];
    if (parse_value(fields[c], &t->values[k][t->n_rows]) != 0)
      return aev_error_set(err, AEV_ERR_PARSE,
                           "%s:%zu:%zu: column '%s': '%s' is not a number",
                           t->path, t->lineno, c + 1, t->names[c], fields[c]);
  }
  if (t->with_ids) t->row_ids[t->n_rows] = id;
  t->n_rows++;
  return AEV_OK;
}

aev_status aev_table_read(aev_table *t, const aev_table_request *req,
                          aev_error *err) {
  if (t == NULL)
    return aev_error_set(err, AEV_ERR_ARGUMENT, "aev_table_read: NULL table");
  aev_status st = check_request(t, req, err);
  if (st != AEV_OK) return st;
  t->rows_read = 1;
  t->with_ids = req->id_column != AEV_TABLE_NO_COLUMN;
  t->n_req = req->n_columns;
  if (t->n_req > 0 && (t->values = calloc(t->n_req, sizeof *t->values)) == NULL)
    st = aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", t->path);

  char *line = NULL, **fields = NULL;
  size_t cap = 0, fcap = 0;
  while (st == AEV_OK) {
    errno = 0;
    ssize_t got = getline(&line, &cap, t->fp);
    if (got < 0) {
      if (ferror(t->fp))
        st = aev_error_set(err, AEV_ERR_IO, "%s: cannot read: %s", t->path,
                           strerror(errno));
      else if (errno == ENOMEM)
        st = aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory", t->path,
                           t->lineno + 1);
      break;
    }
    t->lineno++;
    long bad = binary_byte(line, (size_t)got);
    if (bad >= 0) {
      st = aev__not_text(err, t->path, t->lineno, (unsigned char)line[bad],
                         line, (size_t)bad);
      break;
    }
    chomp(line);
    if (line[0] == '\0') continue; /* a blank line, e.g. at the end */
    size_t n = split_fields(line, &fields, &fcap);
    if (n == 0)
      st = aev_error_set(err, AEV_ERR_NOMEM, "%s:%zu: out of memory", t->path,
                         t->lineno);
    else
      st = read_row(t, req, fields, n, err);
  }
  free(line);
  free(fields);
  fclose(t->fp);
  t->fp = NULL;
  return st;
}

size_t aev_table_row_count(const aev_table *t) {
  return t != NULL ? t->n_rows : 0;
}

size_t aev_table_skipped_count(const aev_table *t) {
  return t != NULL ? t->skipped : 0;
}

const double *aev_table_values(const aev_table *t, size_t k) {
  return t != NULL && k < t->n_req && t->n_rows > 0 ? t->values[k] : NULL;
}

const size_t *aev_table_row_ids(const aev_table *t) {
  return t != NULL && t->n_rows > 0 ? t->row_ids : NULL;
}
