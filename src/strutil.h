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

#endif
