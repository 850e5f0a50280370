/* fuzz/fuzz_table_csv.c - libFuzzer target: the CSV tables aevsim writes
 * (traces, soc-trace.csv, vehicles.csv), read with aev/table.h.
 *
 * The header is read, up to 16 numeric columns are requested (one twice)
 * with the "id" column when there is one, and every other id is left out by the
 * keep callback. Whether the rows load or fail part way, the accessors must
 * agree with each other: values for every requested column, row ids within the
 * id table, ids that find themselves, kept rows whose id the callback kept. */
#include "fuzz_util.h"

#include <math.h>

#include "aev/table.h"

#define MAX_REQUEST 16

static int keep_even(void *user, size_t id, const char *name) {
  FUZZ_CHECK(name != NULL, "keep called without a name");
  ++*(size_t *)user;
  return id % 2 == 0;
}

static void check_columns(const aev_table *t) {
  const size_t n = aev_table_column_count(t);
  FUZZ_CHECK(n >= 1, "no columns");
  FUZZ_CHECK(aev_table_column_name(t, n) == NULL, "a name past the end");
  for (size_t i = 0; i < n; i++) {
    const char *name = aev_table_column_name(t, i);
    size_t col = (size_t)-1, base = (size_t)-1;
    FUZZ_CHECK(name != NULL && name[0] != '\0', "column %zu has no name", i);
    FUZZ_CHECK(aev_table_has_column(t, name, &col) && col <= i,
               "'%s' not found as column %zu", name, i);
    if (aev_table_unit(name, &base) != NULL)
      FUZZ_CHECK(base > 0 && base < strlen(name) && name[base] == '_',
                 "unit of '%s' after %zu bytes", name, base);
  }
}

/* aev_table_find_column by a few names: a column, or a message. */
static void check_find(const aev_table *t) {
  static const char *const names[] = {"time", "speed", "soc", "id", "grade"};
  for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
    size_t col = (size_t)-1;
    aev_error err;
    fuzz_error_init(&err);
    aev_status st = aev_table_find_column(t, names[i], &col, &err);
    if (st == AEV_OK) {
      FUZZ_CHECK(col < aev_table_column_count(t), "column %zu", col);
    } else {
      FUZZ_CHECK(st == AEV_ERR_MISSING || st == AEV_ERR_ARGUMENT, "%s",
                 aev_status_name(st));
      /* These messages carry no path: the caller knows who asked. */
      fuzz_check_error(st, &err, "");
    }
  }
}

static void check_rows(const aev_table *t, size_t n_req, int with_ids) {
  const size_t n = aev_table_row_count(t), n_ids = aev_table_id_count(t);
  for (size_t k = 0; k < n_req; k++)
    FUZZ_CHECK((aev_table_values(t, k) != NULL) == (n > 0),
               "values of column %zu with %zu rows", k, n);
  FUZZ_CHECK(aev_table_values(t, n_req) == NULL, "values past the request");
  const size_t *ids = aev_table_row_ids(t);
  FUZZ_CHECK((ids != NULL) == (with_ids && n > 0), "row ids");
  for (size_t r = 0; ids != NULL && r < n; r++)
    FUZZ_CHECK(ids[r] < n_ids && ids[r] % 2 == 0, "row %zu: id %zu of %zu", r,
               ids[r], n_ids);
  if (!with_ids) FUZZ_CHECK(n_ids == 0, "%zu ids without an id column", n_ids);
  for (size_t i = 0; i < n_ids; i++) {
    const char *name = aev_table_id_name(t, i);
    size_t found = (size_t)-1;
    FUZZ_CHECK(name != NULL, "id %zu has no name", i);
    FUZZ_CHECK(aev_table_find_id(t, name, &found) && found == i,
               "id '%s' (%zu) finds %zu", name, i, found);
  }
  FUZZ_CHECK(aev_table_id_name(t, n_ids) == NULL, "an id past the end");
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const char *path = fuzz_input_path(data, size);
  aev_table *t = NULL;
  aev_error err;
  fuzz_error_init(&err);
  aev_status st = aev_table_open(path, &t, &err);
  if (st != AEV_OK) {
    fuzz_note(st, &err);
    FUZZ_CHECK(t == NULL, "a table with %s", aev_status_name(st));
    fuzz_check_error(st, &err, path);
    return 0;
  }
  FUZZ_CHECK(t != NULL && strcmp(aev_table_path(t), path) == 0, "path");
  check_columns(t);
  check_find(t);

  /* The numeric columns as aevsim names them (a unit suffix, or one of the
   * unitless ones), else the first that is not the id; one of them twice. */
  static const char *const unitless[] = {"soc", "grade", "pedal",
                                         "regen_share"};
  size_t cols[MAX_REQUEST + 1], n_req = 0, id_col = AEV_TABLE_NO_COLUMN;
  const int with_ids = aev_table_has_column(t, "id", &id_col);
  for (size_t i = 0; i < aev_table_column_count(t) && n_req < MAX_REQUEST;
       i++) {
    const char *name = aev_table_column_name(t, i);
    int numeric = aev_table_unit(name, NULL) != NULL;
    for (size_t k = 0; k < sizeof unitless / sizeof unitless[0]; k++)
      numeric = numeric || strcmp(name, unitless[k]) == 0;
    if (numeric) cols[n_req++] = i;
  }
  if (n_req == 0 && !(with_ids && id_col == 0)) cols[n_req++] = 0;
  if (n_req > 0) {
    cols[n_req] = cols[0];
    n_req++;
  }
  size_t calls = 0;
  aev_table_request req = {.columns = cols,
                           .n_columns = n_req,
                           .id_column = with_ids ? id_col : AEV_TABLE_NO_COLUMN,
                           .keep = keep_even,
                           .user = &calls};
  fuzz_error_init(&err);
  st = aev_table_read(t, &req, &err);
  fuzz_note(st, &err);
  if (st != AEV_OK) fuzz_check_error(st, &err, path);
  if (!with_ids) FUZZ_CHECK(calls == 0, "keep called without an id column");
  check_rows(t, n_req, with_ids);

  fuzz_error_init(&err);
  st = aev_table_read(t, &req, &err);
  FUZZ_CHECK(st == AEV_ERR_ARGUMENT, "a second read gave %s",
             aev_status_name(st));
  fuzz_check_error(st, &err, path);
  aev_table_free(&t);
  FUZZ_CHECK(t == NULL, "aev_table_free left the handle");
  return 0;
}
