/* aev/table.h - reading the CSV tables aevsim writes (cycle traces, SUMO's
 * soc-trace.csv, vehicles.csv): a header of column names, then rows.
 *
 * A table is read in two steps, so that columns can be chosen by name once
 * the header is known: aev_table_open reads the header, aev_table_read the
 * rows. Only the requested columns are kept (one array of doubles each, plus
 * one id index per row when an id column is requested); the other cells are
 * never parsed, so a text column only matters when it is asked for. Memory
 * is proportional to the requested columns, and lines have no length limit.
 *
 * Format. Fields are separated by ',' with no quoting; names and cells are
 * taken as they are (a number may have spaces around it). "\r\n" line ends
 * and a UTF-8 byte order mark before the header are accepted. Blank lines
 * are skipped but still counted in line numbers. A numeric cell is read with
 * strtod (the C locale's decimal point); an empty cell (aevsim writes one
 * for a missing value) is NAN.
 *
 * Errors fill the aev_error with a message a user can act on: "FILE: ...",
 * "FILE:LINE: ..." or "FILE:LINE:FIELD: column 'NAME': ..." (LINE and FIELD
 * count from 1). */
#ifndef AEV_TABLE_H
#define AEV_TABLE_H

#include <stddef.h>

#include "aev/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct aev_table aev_table;

/* "no column" for aev_table_request.id_column. */
#define AEV_TABLE_NO_COLUMN ((size_t)-1)

/* Opens path and reads its header line. AEV_ERR_IO when the file cannot be
 * opened or read, AEV_ERR_PARSE for an empty file or a column without a
 * name, AEV_ERR_NOMEM. The file stays open until aev_table_read or
 * aev_table_free. */
aev_status aev_table_open(const char *path, aev_table **out, aev_error *err);

/* Closes the file if still open, frees and nulls *t; accepts NULL and
 * *t == NULL. */
void aev_table_free(aev_table **t);

const char *aev_table_path(const aev_table *t);

/* ---- columns ---- */

size_t aev_table_column_count(const aev_table *t);
/* The header's name of column col (from 0), or NULL if out of range. */
const char *aev_table_column_name(const aev_table *t, size_t col);

/* The first column named exactly name: returns 1 and sets *col, or 0. */
int aev_table_has_column(const aev_table *t, const char *name, size_t *col);

/* The column called name, or else the one column called name + "_" + a unit
 * suffix known to aev_table_unit (so "speed" finds "speed_mps"). When none
 * matches, AEV_ERR_MISSING "unknown column 'NAME' (columns: A, B, ...)";
 * when several NAME_UNIT columns do, AEV_ERR_ARGUMENT "NAME: several columns
 * match (columns: A, B, ...)". The messages carry no path: the caller knows
 * who asked for the column. */
aev_status aev_table_find_column(const aev_table *t, const char *name,
                                 size_t *col, aev_error *err);

/* The unit of a column name with a known suffix ("_mps", "_mps2", "_s",
 * "_m", "_nm", "_radps", "_a", "_v", "_w", "_n"): returns the unit's symbol
 * ("speed_mps" -> "m/s", UTF-8 for "m/s²" and "N·m") and sets *base_len (if
 * not NULL) to the length of the name before the '_' ("speed" -> 5).
 * Returns NULL for a name without a known unit, or one starting with '_'. */
const char *aev_table_unit(const char *column, size_t *base_len);

/* ---- rows ---- */

/* Decides from its id whether a row is kept: nonzero keeps it, 0 leaves it
 * out (its numeric cells are then not parsed). id is the index of the row's
 * id string (see aev_table_id_name), name that string. */
typedef int (*aev_table_keep_fn)(void *user, size_t id, const char *name);

typedef struct {
  const size_t *columns;  /* the numeric columns to keep, in this order */
  size_t n_columns;       /* 0 is allowed; a column may appear twice */
  size_t id_column;       /* a column of id strings, or AEV_TABLE_NO_COLUMN */
  aev_table_keep_fn keep; /* NULL keeps every row; called only with an id
                             column */
  void *user;             /* passed to keep */
} aev_table_request;

/* Reads the rest of the file (once per table) and closes it. Ids are
 * interned in order of first appearance, from every row, kept or not.
 * Errors: AEV_ERR_PARSE "FILE:LINE: N fields, but the header has M columns"
 * and "FILE:LINE:FIELD: column 'soc': 'abc' is not a number"; AEV_ERR_IO
 * "FILE: cannot read: ..."; AEV_ERR_NOMEM; AEV_ERR_ARGUMENT for a column out
 * of range or a second call. On an error the rows before the failing line
 * stay readable through the accessors below. */
aev_status aev_table_read(aev_table *t, const aev_table_request *req,
                          aev_error *err);

size_t aev_table_row_count(const aev_table *t);     /* the kept rows */
size_t aev_table_skipped_count(const aev_table *t); /* rows keep left out */

/* The values of requested column k (the k-th of req->columns), one per kept
 * row; NULL if k is out of range or no row was kept. */
const double *aev_table_values(const aev_table *t, size_t k);

/* The id index of each kept row; NULL without an id column or rows. */
const size_t *aev_table_row_ids(const aev_table *t);

/* The distinct ids, in order of first appearance in the file. */
size_t aev_table_id_count(const aev_table *t);
const char *aev_table_id_name(const aev_table *t, size_t id); /* NULL: none */
/* The index of id string name: returns 1 and sets *id, or 0. */
int aev_table_find_id(const aev_table *t, const char *name, size_t *id);

#ifdef __cplusplus
}
#endif
#endif
