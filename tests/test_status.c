/* test_status.c - the error record: aev_error_set writes what vsnprintf
 * writes when it fits, and cuts a message too long for its record in its
 * longest texts (the paths), keeping the fixed text, the numbers and the
 * reason whole. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h> /* after the four above, which it needs */

#include "test_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "aev/status.h"

/* A text of n bytes: "/home/" then c repeated, then "/end.csv". */
static char *long_text(size_t n, char c) {
  char *s = malloc(n + 1);
  assert_non_null(s);
  memset(s, c, n);
  memcpy(s, "/home/", 6);
  memcpy(s + n - 8, "/end.csv", 8);
  s[n] = '\0';
  return s;
}

static int ends_with(const char *s, const char *tail) {
  size_t n = strlen(s), k = strlen(tail);
  return n >= k && strcmp(s + n - k, tail) == 0;
}

/* What fits is written as vsnprintf writes it. */
static void test_fits_as_printf(void **state) {
  (void)state;
  aev_error err;
  char want[256];
  assert_int_equal(aev_error_set(&err, AEV_ERR_PARSE,
                                 "%s:%zu: %-6s|%*d|%.*s|%5.1f|%%|%c|%lu|%x",
                                 "a.csv", (size_t)12, "col", 4, 7, 3, "abcdef",
                                 2.25, 'q', 99ul, 255u),
                   AEV_ERR_PARSE);
  snprintf(want, sizeof want, "%s:%zu: %-6s|%*d|%.*s|%5.1f|%%|%c|%lu|%x",
           "a.csv", (size_t)12, "col", 4, 7, 3, "abcdef", 2.25, 'q', 99ul,
           255u);
  assert_int_equal(err.status, AEV_ERR_PARSE);
  assert_string_equal(err.message, want);
  assert_int_equal(aev_error_set(NULL, AEV_ERR_IO, "%s", "x"), AEV_ERR_IO);
}

/* A path of PATH_MAX (4096) bytes and its reason fit whole. */
static void test_path_max_fits(void **state) {
  (void)state;
  char *path = long_text(4095, 'p');
  aev_error err;
  aev_error_set(&err, AEV_ERR_PARSE,
                "%s:%zu: column '%s': time %.10g is not after the previous "
                "%.10g",
                path, (size_t)4, "time_s", 5.0, 10.0);
  assert_true(strncmp(err.message, path, 4095) == 0);
  assert_string_equal(err.message + 4095, ":4: column 'time_s': time 5 is not "
                                          "after the previous 10");
  free(path);
}

/* A path longer than the record is cut in its middle; the line, field and
 * reason after it stay whole, the path's start and end too. */
static void test_long_path_cut_in_middle(void **state) {
  (void)state;
  char *path = long_text(20000, 'p');
  aev_error err;
  aev_error_set(&err, AEV_ERR_PARSE,
                "%s:%zu: column '%s': time %.10g is not after the previous "
                "%.10g",
                path, (size_t)4, "time_s", 5.0, 10.0);
  size_t len = strlen(err.message);
  assert_true(len < sizeof err.message);
  assert_true(len > sizeof err.message - 64); /* cut no more than needed */
  assert_true(strncmp(err.message, "/home/pppp", 10) == 0);
  assert_non_null(strstr(err.message, "ppp...ppp"));
  assert_true(ends_with(err.message, "pp/end.csv:4: column 'time_s': time 5 "
                                     "is not after the previous 10"));
  free(path);
}

/* The reason is a %s too (strerror, a wrapped message): the longest text is
 * cut first, the others only if that is not enough. */
static void test_longest_text_cut_first(void **state) {
  (void)state;
  char *a = long_text(9000, 'a'), *b = long_text(3000, 'b');
  aev_error err;
  aev_error_set(&err, AEV_ERR_IO, "%s: net-file %s: cannot open: %s", a, b,
                "No such file or directory");
  assert_true(strlen(err.message) < sizeof err.message);
  assert_non_null(strstr(err.message, "aaa...aaa"));
  assert_non_null(strstr(err.message, b)); /* whole */
  assert_true(ends_with(err.message, ": cannot open: No such file or "
                                     "directory"));

  /* two texts, each longer than the record: both cut, both reasons kept */
  char *c = long_text(12000, 'c');
  aev_error_set(&err, AEV_ERR_IO, "%s: cannot open: %s | '%s' (%s)", a,
                "File name too long", c, "not a built-in name");
  assert_true(strlen(err.message) < sizeof err.message);
  const char *first = strstr(err.message, "aaa...aaa");
  assert_non_null(first);
  assert_non_null(strstr(first, "/end.csv: cannot open: File name too long | "
                                "'/home/ccc"));
  assert_non_null(strstr(first, "ccc...ccc"));
  assert_true(ends_with(err.message, "cc/end.csv' (not a built-in name)"));
  free(a);
  free(b);
  free(c);
}

/* Widths, precisions and other conversions beside a cut text print as
 * printf prints them; a cut never splits a UTF-8 sequence. */
static void test_cut_keeps_conversions(void **state) {
  (void)state;
  char *path = long_text(10000, 'p');
  aev_error err;
  aev_error_set(&err, AEV_ERR_RANGE,
                "%s|%-6s|%*d|%.*s|%5.1f|%%|%c|%lu|%zx|%lld|%+.3e|%-*s|", path,
                "col", 4, 7, 3, "abcdef", 2.25, 'q', 99ul, (size_t)255, -5ll,
                1234.5, 5, "ab");
  assert_true(ends_with(err.message, "/end.csv|col   |   7|abc|  2.2|%|q|99|"
                                     "ff|-5|+1.234e+03|ab   |"));

  /* "é" is two bytes: 7000 of them, cut wherever, stay valid UTF-8 */
  char *utf8 = malloc(14001);
  assert_non_null(utf8);
  for (size_t i = 0; i < 7000; i++)
    memcpy(utf8 + 2 * i, "\xc3\xa9", 2);
  utf8[14000] = '\0';
  for (size_t extra = 0; extra < 6; extra++) {
    aev_error_set(&err, AEV_ERR_PARSE, "%.*s%s: line %d: bad", (int)extra,
                  "xxxxxx", utf8, 3);
    assert_true(valid_utf8(err.message));
    assert_true(ends_with(err.message, "\xc3\xa9: line 3: bad"));
  }
  free(utf8);
  free(path);
}

/* Only fixed text too long, or no text long enough to cut: cut at the end,
 * as before. */
static void test_nothing_to_cut(void **state) {
  (void)state;
  char *path = long_text(9000, 'p');
  char fmt[9100];
  snprintf(fmt, sizeof fmt, "%s: %%d", path); /* the path is in the format */
  aev_error err;
  aev_error_set(&err, AEV_ERR_PARSE, fmt, 3);
  assert_int_equal(strlen(err.message), sizeof err.message - 1);
  assert_true(strncmp(err.message, path, sizeof err.message - 1) == 0);
  free(path);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_fits_as_printf),
      cmocka_unit_test(test_path_max_fits),
      cmocka_unit_test(test_long_path_cut_in_middle),
      cmocka_unit_test(test_longest_text_cut_first),
      cmocka_unit_test(test_cut_keeps_conversions),
      cmocka_unit_test(test_nothing_to_cut),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
