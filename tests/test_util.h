/* tests/test_util.h - checks shared by the cmocka test files. */
#ifndef AEV_TEST_UTIL_H
#define AEV_TEST_UTIL_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "aev/status.h"

/* |got - want| <= rel |want|. */
static inline void assert_rel(double got, double want, double rel) {
  if (!(fabs(got - want) <= rel * fabs(want))) {
    print_error("got %.15g, want %.15g (relative tolerance %g)\n", got, want,
                rel);
    fail();
  }
}

static inline void assert_contains(const char *haystack, const char *needle) {
  if (strstr(haystack, needle) == NULL) {
    print_error("message \"%s\" does not contain \"%s\"\n", haystack, needle);
    fail();
  }
}

/* Whether s is valid UTF-8 (as JSON and messages must be). */
static inline int valid_utf8(const char *s) {
  while (*s) {
    size_t k = aev_utf8_sequence(s);
    if (k == 0) return 0;
    s += k;
  }
  return 1;
}

static inline void write_bytes(const char *path, const char *data, size_t len) {
  FILE *fp = fopen(path, "wb");
  assert_non_null(fp);
  assert_int_equal(fwrite(data, 1, len, fp), len);
  assert_int_equal(fclose(fp), 0);
}

/* A UTF-16 byte order mark, FF FE */
#define UTF16LE_BOM "\xff\xfe"
/* "t" in UTF-16, little endian (LE) and big endian (BE) */
#define UTF16LE_T "t\0"
#define UTF16BE_T "\0t"
/* what the CSV readers say of such a first line, with and without the mark */
#define UTF16_BOM_MESSAGE                                                      \
  ":1: not a text CSV file (byte 0x00): UTF-16 text (it opens with a UTF-16 "  \
  "byte order mark); save it as UTF-8"
#define UTF16_NO_BOM_MESSAGE                                                   \
  ":1: not a text CSV file (byte 0x00): UTF-16 text without a byte order "     \
  "mark? save it as UTF-8"

static inline void write_file(const char *path, const char *text) {
  FILE *fp = fopen(path, "wb");
  assert_non_null(fp);
  assert_int_equal(fputs(text, fp) >= 0, 1);
  assert_int_equal(fclose(fp), 0);
}

#endif
