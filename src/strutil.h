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

#endif
