/* test_table.c - the CSV table reader: header and rows, column resolution
 * (exact, NAME_unit, ambiguity, absence), empty cells, id interning and the
 * row filter, long lines, CRLF and a byte order mark, and one test per input
 * error with its message. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h> /* after the four above, which it needs */

#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aev/table.h"

/* ---- helpers ---- */

static void tmp_path(char *buf, size_t size, const char *name) {
  snprintf(buf, size, "%s/test_table_%s.csv", AEV_TEST_TMPDIR, name);
}

/* Writes text to a temp file named after the test and opens it. */
static aev_status open_text(const char *name, const char *text, aev_table **t,
                            aev_error *err, char *path, size_t path_size) {
  tmp_path(path, path_size, name);
  write_file(path, text);
  aev_status st = aev_table_open(path, t, err);
  remove(path);
  return st;
}

static aev_table *open_ok(const char *name, const char *text) {
  char path[512];
  aev_table *t = NULL;
  aev_error err = {AEV_OK, ""};
  aev_status st = open_text(name, text, &t, &err, path, sizeof path);
  if (st != AEV_OK) {
    print_error("%s: %s\n", name, err.message);
    fail();
  }
  assert_non_null(t);
  return t;
}

static size_t column(const aev_table *t, const char *name) {
  size_t col = 0;
  aev_error err = {AEV_OK, ""};
  if (aev_table_find_column(t, name, &col, &err) != AEV_OK) {
    print_error("%s: %s\n", name, err.message);
    fail();
  }
  return col;
}

static aev_status read_cols(aev_table *t, const size_t *cols, size_t n,
                            size_t id_col, aev_error *err) {
  aev_table_request req = {cols, n, id_col, NULL, NULL};
  return aev_table_read(t, &req, err);
}

static void read_ok(aev_table *t, const size_t *cols, size_t n, size_t id_col) {
  aev_error err = {AEV_OK, ""};
  if (read_cols(t, cols, n, id_col, &err) != AEV_OK) {
    print_error("%s\n", err.message);
    fail();
  }
}

/* ---- header and rows ---- */

static void test_header_and_rows(void **state) {
  (void)state;
  aev_table *t = open_ok("rows", "time_s,speed_mps,limits,soc\n"
                                 "0,1.5,,0.9\n"
                                 "1, 2.5 ,regen|tracking,0.89\n"
                                 "\n"
                                 "2,-3e1,x,0.88\n");
  assert_int_equal(aev_table_column_count(t), 4);
  assert_string_equal(aev_table_column_name(t, 0), "time_s");
  assert_string_equal(aev_table_column_name(t, 3), "soc");
  assert_null(aev_table_column_name(t, 4));
  assert_non_null(strstr(aev_table_path(t), "test_table_rows.csv"));
  size_t col = 99;
  assert_int_equal(aev_table_has_column(t, "limits", &col), 1);
  assert_int_equal(col, 2);
  assert_int_equal(aev_table_has_column(t, "speed", &col), 0);

  /* soc twice and time: the text column is never parsed. */
  size_t cols[3] = {3, 0, 3};
  read_ok(t, cols, 3, AEV_TABLE_NO_COLUMN);
  assert_int_equal(aev_table_row_count(t), 3);
  assert_int_equal(aev_table_skipped_count(t), 0);
  const double *soc = aev_table_values(t, 0), *time = aev_table_values(t, 1);
  assert_non_null(soc);
  assert_non_null(time);
  assert_float_equal(soc[0], 0.9, 0);
  assert_float_equal(soc[2], 0.88, 0);
  assert_float_equal(time[2], 2.0, 0);
  assert_memory_equal(aev_table_values(t, 2), soc, 3 * sizeof *soc);
  assert_null(aev_table_values(t, 3));
  assert_null(aev_table_row_ids(t));
  assert_int_equal(aev_table_id_count(t), 0);

  size_t speed = column(t, "speed_mps");
  assert_int_equal(speed, 1);

  /* Once per table. */
  aev_error err = {AEV_OK, ""};
  assert_int_equal(read_cols(t, cols, 1, AEV_TABLE_NO_COLUMN, &err),
                   AEV_ERR_ARGUMENT);
  assert_contains(err.message, "already been read");
  aev_table_free(&t);
  assert_null(t);
  aev_table_free(&t); /* accepts NULL */
  aev_table_free(NULL);
}

static void test_request_out_of_range(void **state) {
  (void)state;
  aev_table *t = open_ok("range", "a,b\n1,2\n");
  size_t cols[1] = {2};
  aev_error err = {AEV_OK, ""};
  assert_int_equal(read_cols(t, cols, 1, AEV_TABLE_NO_COLUMN, &err),
                   AEV_ERR_ARGUMENT);
  assert_int_equal(read_cols(t, cols, 0, 5, &err), AEV_ERR_ARGUMENT);
  /* Nothing was read: a valid request still works. */
  cols[0] = 1;
  read_ok(t, cols, 1, AEV_TABLE_NO_COLUMN);
  assert_int_equal(aev_table_row_count(t), 1);
  assert_float_equal(aev_table_values(t, 0)[0], 2.0, 0);
  aev_table_free(&t);
}

/* ---- columns ---- */

static void test_name_unit_resolution(void **state) {
  (void)state;
  aev_table *t = open_ok("units", "time_s,speed_mps,accel_mps2,"
                                  "motor_torque_nm,soc,speed_limit,pedal_x\n");
  assert_int_equal(column(t, "time"), 0);
  assert_int_equal(column(t, "time_s"), 0);
  assert_int_equal(column(t, "speed"), 1);
  assert_int_equal(column(t, "accel"), 2);
  assert_int_equal(column(t, "motor_torque"), 3);
  assert_int_equal(column(t, "soc"), 4);
  /* An unknown suffix is not a unit. */
  size_t col = 0;
  aev_error err = {AEV_OK, ""};
  assert_int_equal(aev_table_find_column(t, "pedal", &col, &err),
                   AEV_ERR_MISSING);

  size_t base = 0;
  assert_string_equal(aev_table_unit("speed_mps", &base), "m/s");
  assert_int_equal(base, 5);
  assert_string_equal(aev_table_unit("accel_mps2", NULL), "m/s²");
  assert_string_equal(aev_table_unit("motor_torque_nm", &base), "N·m");
  assert_int_equal(base, 12);
  assert_null(aev_table_unit("soc", NULL));
  assert_null(aev_table_unit("_s", NULL));
  assert_null(aev_table_unit("pedal_x", NULL));
  aev_table_free(&t);
}

static void test_exact_name_wins(void **state) {
  (void)state;
  aev_table *t = open_ok("exact", "speed_mps,speed,speed_v\n");
  assert_int_equal(column(t, "speed"), 1);
  aev_table_free(&t);
}

static void test_ambiguous_column(void **state) {
  (void)state;
  aev_table *t = open_ok("ambiguous", "time_s,speed_mps,speed_v\n");
  size_t col = 42;
  aev_error err = {AEV_OK, ""};
  assert_int_equal(aev_table_find_column(t, "speed", &col, &err),
                   AEV_ERR_ARGUMENT);
  assert_int_equal(err.status, AEV_ERR_ARGUMENT);
  assert_string_equal(err.message, "speed: several columns match (columns: "
                                   "time_s, speed_mps, speed_v)");
  assert_int_equal(col, 42);
  aev_table_free(&t);
}

static void test_missing_column_lists_columns(void **state) {
  (void)state;
  aev_table *t = open_ok("missing", "time_s,id,soc\n");
  size_t col = 0;
  aev_error err = {AEV_OK, ""};
  assert_int_equal(aev_table_find_column(t, "nope", &col, &err),
                   AEV_ERR_MISSING);
  assert_string_equal(err.message,
                      "unknown column 'nope' (columns: time_s, id, soc)");
  aev_table_free(&t);
}

static void test_long_column_list_is_cut(void **state) {
  (void)state;
  /* 800 names of 10 or 11 bytes: more than the record holds */
  char header[16384] = "";
  for (int i = 0; i < 800; i++) {
    char name[32];
    snprintf(name, sizeof name, "%scolumn_%03d", i ? "," : "", i);
    strcat(header, name);
  }
  strcat(header, "\n");
  aev_table *t = open_ok("wide", header);
  assert_int_equal(aev_table_column_count(t), 800);
  size_t col = 0;
  aev_error err = {AEV_OK, ""};
  assert_int_equal(aev_table_find_column(t, "nope", &col, &err),
                   AEV_ERR_MISSING);
  assert_contains(err.message, "unknown column 'nope' (columns: column_000, ");
  size_t len = strlen(err.message);
  assert_true(len < sizeof err.message);
  assert_string_equal(err.message + len - 4, "...)");
  aev_table_free(&t);
}

/* ---- cells ---- */

static void test_empty_cell_is_nan(void **state) {
  (void)state;
  aev_table *t = open_ok("nan", "a,b,c\n1,,3\n,  ,\n");
  size_t cols[3] = {0, 1, 2};
  read_ok(t, cols, 3, AEV_TABLE_NO_COLUMN);
  assert_int_equal(aev_table_row_count(t), 2);
  assert_float_equal(aev_table_values(t, 0)[0], 1.0, 0);
  assert_true(isnan(aev_table_values(t, 1)[0]));
  assert_float_equal(aev_table_values(t, 2)[0], 3.0, 0);
  for (size_t k = 0; k < 3; k++)
    assert_true(isnan(aev_table_values(t, k)[1]));
  aev_table_free(&t);
}

static void test_not_a_number(void **state) {
  (void)state;
  char path[512];
  aev_table *t = NULL;
  aev_error err = {AEV_OK, ""};
  assert_int_equal(open_text("nonum",
                             "time_s,id,soc\n0,car0,0.9\n1,car0,abc\n"
                             "2,car0,0.8\n",
                             &t, &err, path, sizeof path),
                   AEV_OK);
  size_t cols[2] = {0, 2};
  assert_int_equal(read_cols(t, cols, 2, AEV_TABLE_NO_COLUMN, &err),
                   AEV_ERR_PARSE);
  char want[700];
  snprintf(want, sizeof want, "%s:3:3: column 'soc': 'abc' is not a number",
           path);
  assert_string_equal(err.message, want);
  /* The rows before the failing line stay. */
  assert_int_equal(aev_table_row_count(t), 1);
  assert_float_equal(aev_table_values(t, 1)[0], 0.9, 0);
  aev_table_free(&t);

  /* Trailing garbage after a number, and a cell of a column not asked for
   * that is not a number either. */
  assert_int_equal(
      open_text("nonum2", "a,b\n1x,abc\n", &t, &err, path, sizeof path),
      AEV_OK);
  assert_int_equal(read_cols(t, cols, 1, AEV_TABLE_NO_COLUMN, &err),
                   AEV_ERR_PARSE);
  assert_contains(err.message, ":2:1: column 'a': '1x' is not a number");
  aev_table_free(&t);
}

static void test_wrong_field_count(void **state) {
  (void)state;
  char path[512];
  aev_table *t = NULL;
  aev_error err = {AEV_OK, ""};
  assert_int_equal(
      open_text("fields", "a,b,c\n1,2,3\n\n4,5\n", &t, &err, path, sizeof path),
      AEV_OK);
  size_t cols[1] = {0};
  assert_int_equal(read_cols(t, cols, 1, AEV_TABLE_NO_COLUMN, &err),
                   AEV_ERR_PARSE);
  char want[700];
  snprintf(want, sizeof want, "%s:4: 2 fields, but the header has 3 columns",
           path);
  assert_string_equal(err.message, want);
  aev_table_free(&t);

  /* Too many fields, too. */
  assert_int_equal(
      open_text("fields2", "a,b\n1,2,3\n", &t, &err, path, sizeof path),
      AEV_OK);
  assert_int_equal(read_cols(t, cols, 1, AEV_TABLE_NO_COLUMN, &err),
                   AEV_ERR_PARSE);
  assert_contains(err.message, ":2: 3 fields, but the header has 2 columns");
  aev_table_free(&t);
}

/* ---- ids ---- */

static void test_id_interning_order(void **state) {
  (void)state;
  aev_table *t = open_ok("ids", "time_s,id,soc\n"
                                "0,car1,0.9\n0,car0,0.8\n0,mix0,0.7\n"
                                "1,car0,0.81\n1,car1,0.91\n1,mix0,0.71\n");
  size_t idcol = 0;
  assert_int_equal(aev_table_has_column(t, "id", &idcol), 1);
  size_t cols[1] = {2};
  read_ok(t, cols, 1, idcol);
  assert_int_equal(aev_table_row_count(t), 6);
  assert_int_equal(aev_table_id_count(t), 3);
  assert_string_equal(aev_table_id_name(t, 0), "car1");
  assert_string_equal(aev_table_id_name(t, 1), "car0");
  assert_string_equal(aev_table_id_name(t, 2), "mix0");
  assert_null(aev_table_id_name(t, 3));
  const size_t *ids = aev_table_row_ids(t);
  assert_non_null(ids);
  const size_t want[6] = {0, 1, 2, 1, 0, 2};
  for (size_t i = 0; i < 6; i++)
    assert_int_equal(ids[i], want[i]);
  size_t id = 99;
  assert_int_equal(aev_table_find_id(t, "mix0", &id), 1);
  assert_int_equal(id, 2);
  assert_int_equal(aev_table_find_id(t, "car9", &id), 0);
  aev_table_free(&t);
}

/* Quoted fields, as aevsim writes ids and reasons in vehicles-counted.csv:
 * unquoted, "" for a quote, a comma inside kept. */
static void test_quoted_fields(void **state) {
  (void)state;
  aev_table *t = open_ok("quoted", "\"id\",reason,wh_per_km\n"
                                   "\"mix80\",\"short, \"\"tiny\"\"\",196.2\n"
                                   "car0,counted,\"198.5\"\n");
  size_t idcol = 0;
  assert_int_equal(aev_table_has_column(t, "id", &idcol), 1);
  size_t cols[1] = {column(t, "wh_per_km")};
  read_ok(t, cols, 1, idcol);
  assert_int_equal(aev_table_row_count(t), 2);
  assert_string_equal(aev_table_id_name(t, 0), "mix80");
  assert_string_equal(aev_table_id_name(t, 1), "car0");
  size_t id = 99;
  assert_int_equal(aev_table_find_id(t, "mix80", &id), 1);
  assert_int_equal(id, 0);
  const double *v = aev_table_values(t, 0);
  assert_true(v[0] == 196.2 && v[1] == 198.5);
  aev_table_free(&t);
}

/* Many ids, so that the hash index grows several times. */
static void test_many_ids(void **state) {
  (void)state;
  const size_t n = 5000;
  char *text = malloc(n * 32 + 32);
  assert_non_null(text);
  size_t len = (size_t)sprintf(text, "id,v\n");
  for (size_t i = 0; i < n; i++)
    len += (size_t)sprintf(text + len, "veh%zu,%zu\n", i % 2500, i);
  aev_table *t = open_ok("many", text);
  free(text);
  size_t cols[1] = {1};
  read_ok(t, cols, 1, 0);
  assert_int_equal(aev_table_id_count(t), 2500);
  const size_t *ids = aev_table_row_ids(t);
  for (size_t i = 0; i < n; i++)
    assert_int_equal(ids[i], i % 2500);
  assert_string_equal(aev_table_id_name(t, 1234), "veh1234");
  aev_table_free(&t);
}

typedef struct {
  size_t max_id;
  size_t calls;
} keep_first;

static int keep_first_ids(void *user, size_t id, const char *name) {
  keep_first *k = user;
  k->calls++;
  assert_non_null(name);
  return id < k->max_id;
}

static void test_filter_skips_rows_unparsed(void **state) {
  (void)state;
  /* mix0's rows have a bad number: left out, they are never parsed. */
  aev_table *t = open_ok("filter", "id,soc\ncar0,0.9\ncar1,0.8\nmix0,abc\n"
                                   "car0,0.7\nmix0,x\ncar1,0.6\n");
  keep_first k = {2, 0};
  size_t cols[1] = {1};
  aev_table_request req = {cols, 1, 0, keep_first_ids, &k};
  aev_error err = {AEV_OK, ""};
  assert_int_equal(aev_table_read(t, &req, &err), AEV_OK);
  assert_int_equal(k.calls, 6);
  assert_int_equal(aev_table_row_count(t), 4);
  assert_int_equal(aev_table_skipped_count(t), 2);
  assert_int_equal(aev_table_id_count(t), 3); /* skipped ids are counted */
  assert_string_equal(aev_table_id_name(t, 2), "mix0");
  const double *soc = aev_table_values(t, 0);
  const size_t *ids = aev_table_row_ids(t);
  assert_float_equal(soc[3], 0.6, 0);
  assert_int_equal(ids[3], 1);
  aev_table_free(&t);
}

/* ---- lines ---- */

static void test_very_long_line(void **state) {
  (void)state;
  /* A 100 KiB text cell, then a number after it. */
  const size_t cell = 100 * 1024;
  char *text = malloc(cell + 64);
  assert_non_null(text);
  size_t len = (size_t)sprintf(text, "note,v\n");
  memset(text + len, 'x', cell);
  len += cell;
  len += (size_t)sprintf(text + len, ",42.5\n1,2\n");
  aev_table *t = open_ok("long", text);
  free(text);
  size_t cols[1] = {1};
  read_ok(t, cols, 1, AEV_TABLE_NO_COLUMN);
  assert_int_equal(aev_table_row_count(t), 2);
  assert_float_equal(aev_table_values(t, 0)[0], 42.5, 0);
  assert_float_equal(aev_table_values(t, 0)[1], 2.0, 0);
  aev_table_free(&t);
}

static void test_very_long_header(void **state) {
  (void)state;
  /* 20000 columns (> 64 KiB of header): the last is found and read. */
  const int n = 20000;
  char *text = malloc((size_t)n * 16 + 32);
  assert_non_null(text);
  size_t len = 0;
  for (int i = 0; i < n; i++)
    len += (size_t)sprintf(text + len, "%sc%d", i ? "," : "", i);
  assert_true(len > 64 * 1024);
  text[len++] = '\n';
  for (int i = 0; i < n; i++)
    len += (size_t)sprintf(text + len, "%s%d", i ? "," : "", i);
  text[len++] = '\n';
  text[len] = '\0';
  aev_table *t = open_ok("wideheader", text);
  free(text);
  assert_int_equal(aev_table_column_count(t), (size_t)n);
  size_t cols[1] = {column(t, "c19999")};
  read_ok(t, cols, 1, AEV_TABLE_NO_COLUMN);
  assert_float_equal(aev_table_values(t, 0)[0], 19999.0, 0);
  aev_table_free(&t);
}

static void test_crlf(void **state) {
  (void)state;
  aev_table *t = open_ok("crlf", "time_s,id,soc\r\n0,car0,0.9\r\n"
                                 "1,car1,\r\n\r\n2,car0,0.8\r\n");
  assert_string_equal(aev_table_column_name(t, 2), "soc");
  size_t cols[2] = {0, column(t, "soc")};
  read_ok(t, cols, 2, 1);
  assert_int_equal(aev_table_row_count(t), 3);
  assert_string_equal(aev_table_id_name(t, 1), "car1"); /* no '\r' */
  assert_true(isnan(aev_table_values(t, 1)[1]));
  assert_float_equal(aev_table_values(t, 1)[2], 0.8, 0);
  aev_table_free(&t);
}

static void test_utf8_bom(void **state) {
  (void)state;
  aev_table *t = open_ok("bom", "\xEF\xBB\xBFtime_s,soc\n0,0.9\n");
  assert_string_equal(aev_table_column_name(t, 0), "time_s");
  assert_int_equal(column(t, "time"), 0);
  aev_table_free(&t);
}

static void test_no_rows(void **state) {
  (void)state;
  aev_table *t = open_ok("norows", "time_s,soc\n");
  size_t cols[1] = {1};
  read_ok(t, cols, 1, AEV_TABLE_NO_COLUMN);
  assert_int_equal(aev_table_row_count(t), 0);
  assert_null(aev_table_values(t, 0));
  aev_table_free(&t);
}

/* ---- opening errors ---- */

static void test_missing_file(void **state) {
  (void)state;
  char path[512];
  tmp_path(path, sizeof path, "does_not_exist");
  remove(path);
  aev_table *t = (aev_table *)&path; /* must be nulled */
  aev_error err = {AEV_OK, ""};
  assert_int_equal(aev_table_open(path, &t, &err), AEV_ERR_IO);
  assert_null(t);
  assert_int_equal(err.status, AEV_ERR_IO);
  assert_contains(err.message, path);
  assert_contains(err.message, "cannot open: No such file or directory");
}

static void test_empty_file(void **state) {
  (void)state;
  char path[512];
  aev_table *t = NULL;
  aev_error err = {AEV_OK, ""};
  assert_int_equal(open_text("empty", "", &t, &err, path, sizeof path),
                   AEV_ERR_PARSE);
  assert_null(t);
  char want[700];
  snprintf(want, sizeof want,
           "%s: empty file (expected a header line of column names)", path);
  assert_string_equal(err.message, want);
}

static void test_unnamed_column(void **state) {
  (void)state;
  char path[512];
  aev_table *t = NULL;
  aev_error err = {AEV_OK, ""};
  assert_int_equal(
      open_text("unnamed", "a,,c\n1,2,3\n", &t, &err, path, sizeof path),
      AEV_ERR_PARSE);
  assert_null(t);
  assert_contains(err.message, ":1: column 2 has no name");
}

/* An XML file (battery.xml beside soc-trace.csv, say) is not read as a CSV
 * whose one column is named '<?xml ...'. */
static void test_xml_is_not_csv(void **state) {
  (void)state;
  char path[512];
  aev_table *t = NULL;
  aev_error err = {AEV_OK, ""};
  assert_int_equal(open_text("xml",
                             "<?xml version=\"1.0\"?>\n<battery-export>\n"
                             "</battery-export>\n",
                             &t, &err, path, sizeof path),
                   AEV_ERR_PARSE);
  assert_null(t);
  assert_contains(err.message, ":1: not a CSV file: it starts with '<?xml");
}

/* UTF-16 ("Unicode text" from a spreadsheet) is named, with what to do;
 * a NUL further into the first line is just binary. */
static void test_utf16_is_named(void **state) {
  (void)state;
  char path[512];
  aev_table *t = NULL;
  aev_error err = {AEV_OK, ""};
  tmp_path(path, sizeof path, "utf16");
  static const char le[] = UTF16LE_BOM UTF16LE_T "\0,\0";
  write_bytes(path, le, sizeof le - 1);
  assert_int_equal(aev_table_open(path, &t, &err), AEV_ERR_PARSE);
  assert_null(t);
  assert_contains(err.message, UTF16_BOM_MESSAGE);
  static const char be[] = UTF16BE_T "\0,";
  write_bytes(path, be, sizeof be - 1);
  assert_int_equal(aev_table_open(path, &t, &err), AEV_ERR_PARSE);
  assert_contains(err.message, UTF16_NO_BOM_MESSAGE);
  static const char later[] = "time_s,\0soc\n";
  write_bytes(path, later, sizeof later - 1);
  assert_int_equal(aev_table_open(path, &t, &err), AEV_ERR_PARSE);
  assert_contains(err.message, ":1: not a text CSV file (byte 0x00)");
  assert_null(strstr(err.message, "UTF-16"));
  remove(path);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_header_and_rows),
      cmocka_unit_test(test_xml_is_not_csv),
      cmocka_unit_test(test_utf16_is_named),
      cmocka_unit_test(test_request_out_of_range),
      cmocka_unit_test(test_name_unit_resolution),
      cmocka_unit_test(test_exact_name_wins),
      cmocka_unit_test(test_ambiguous_column),
      cmocka_unit_test(test_missing_column_lists_columns),
      cmocka_unit_test(test_long_column_list_is_cut),
      cmocka_unit_test(test_empty_cell_is_nan),
      cmocka_unit_test(test_not_a_number),
      cmocka_unit_test(test_wrong_field_count),
      cmocka_unit_test(test_id_interning_order),
      cmocka_unit_test(test_quoted_fields),
      cmocka_unit_test(test_many_ids),
      cmocka_unit_test(test_filter_skips_rows_unparsed),
      cmocka_unit_test(test_very_long_line),
      cmocka_unit_test(test_very_long_header),
      cmocka_unit_test(test_crlf),
      cmocka_unit_test(test_utf8_bom),
      cmocka_unit_test(test_no_rows),
      cmocka_unit_test(test_missing_file),
      cmocka_unit_test(test_empty_file),
      cmocka_unit_test(test_unnamed_column),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
