/* strutil.h - private string helpers of the I/O and app layers (strict C11
 * has no strdup/strndup). */
#ifndef AEV_STRUTIL_H
#define AEV_STRUTIL_H

#include <stdlib.h>
#include <string.h>

/* A malloc'd copy of s, or NULL when out of memory. */
static inline char *aev__strdup(const char *s) {
  size_t n = strlen(s) + 1;
  char *d = malloc(n);
  if (d) memcpy(d, s, n);
  return d;
}

/* A malloc'd, terminated copy of the first n bytes of s. */
static inline char *aev__strndup(const char *s, size_t n) {
  char *d = malloc(n + 1);
  if (d) {
    memcpy(d, s, n);
    d[n] = '\0';
  }
  return d;
}

/* x as printed with digits (0 to 7) decimals: 0 where it rounds to zero, so
 * that a tiny negative value prints as 0.000, not -0.000. */
static inline double aev__shown(double x, int digits) {
  static const double half[8] = {0.5,  0.05, 0.005, 5e-4,
                                 5e-5, 5e-6, 5e-7,  5e-8};
  return (x < 0 ? -x : x) < half[digits & 7] ? 0.0 : x;
}

/* Whether a number field looks like one of C's hexadecimal floats, which
 * strtod reads ("0x10" as 16) but no file aevsim reads writes: such a cell
 * is a mistake, not a number. */
static inline int aev__hex_like(const char *s) {
  while (*s == ' ' || *s == '\t')
    s++;
  if (*s == '+' || *s == '-') s++;
  return s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
}

/* ASCII lower case (locale-independent). */
static inline int aev__ascii_lower(int c) {
  return (c >= 'A' && c <= 'Z') ? c - 'A' + 'a' : c;
}

/* ASCII case-insensitive equality. */
static inline int aev__str_ieq(const char *a, const char *b) {
  for (; *a != '\0' && *b != '\0'; a++, b++)
    if (aev__ascii_lower((unsigned char)*a) !=
        aev__ascii_lower((unsigned char)*b))
      return 0;
  return *a == *b;
}

/* The length of s's first max bytes, cut back so as not to end inside a
 * UTF-8 sequence: a text quoted in a message stays valid UTF-8. */
static inline size_t aev__utf8_prefix(const char *s, size_t max) {
  size_t n = 0;
  while (n < max && s[n] != '\0')
    n++;
  if (s[n] == '\0') return n;
  while (n > 0 && ((unsigned char)s[n] & 0xC0) == 0x80)
    n--; /* s[n] continues a sequence: cut before its lead byte */
  return n;
}

/* How a quoted CSV field ended (aev__csv_unquote). */
enum { AEV__QUOTE_OK, AEV__QUOTE_OPEN, AEV__QUOTE_TRAILING };

/* Unquotes in place the CSV field that starts with '"' at s ("" inside is
 * one quote) and skips the blanks after the closing quote (spaces, and
 * tabs unless sep is a tab). *next is then the separator that ends the
 * field or the line's end ('\0'): AEV__QUOTE_OK; or the text after the
 * closing quote: AEV__QUOTE_TRAILING. AEV__QUOTE_OPEN: the quote is not
 * closed on the line. */
static inline int aev__csv_unquote(char *s, char sep, char **next) {
  char *out = s, *in = s + 1;
  for (;;) {
    if (*in == '\0') return AEV__QUOTE_OPEN;
    if (*in == '"' && in[1] == '"') {
      *out++ = '"';
      in += 2;
    } else if (*in == '"') {
      in++;
      break;
    } else {
      *out++ = *in++;
    }
  }
  *out = '\0'; /* out < in: the closing quote was read */
  while ((*in == ' ' || *in == '\t') && *in != sep)
    in++;
  *next = in;
  return *in == '\0' || *in == sep ? AEV__QUOTE_OK : AEV__QUOTE_TRAILING;
}

#endif
