/* tests/deep_dir.h - a folder nested so deep that its path is about a given
 * number of bytes long, for the messages about files in it (the path as
 * given, then the line, field and reason). Include after cmocka.h, in a file
 * that defines _POSIX_C_SOURCE (mkdir, rmdir). */
#ifndef AEV_TEST_DEEP_DIR_H
#define AEV_TEST_DEEP_DIR_H

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

typedef struct {
  char path[4096]; /* the deepest folder */
  char file[4096]; /* the file in it, "" if none */
  size_t base_len;
} deep_dir;

/* Makes base/deep-TAG-00-xxx.../deep-TAG-01-xxx.../... with names of at most
 * 200 bytes (a name may have 255) until the path is len bytes long. Tests
 * that run at once under one base give each its own tag. */
static inline void deep_dir_make(deep_dir *d, const char *base, const char *tag,
                                 size_t len) {
  assert_true(strlen(base) + 64 < len && len < sizeof d->path);
  snprintf(d->path, sizeof d->path, "%s", base);
  d->file[0] = '\0';
  d->base_len = strlen(base);
  for (int i = 0; strlen(d->path) < len; i++) {
    char name[201];
    size_t n = strlen(d->path),
           k = (size_t)snprintf(name, sizeof name, "/deep-%.20s-%02d-", tag, i);
    while (k < sizeof name - 1)
      name[k++] = 'x';
    if (k > len - n) k = len - n; /* the last one ends at len */
    memcpy(d->path + n, name, k);
    d->path[n + k] = '\0';
    if (mkdir(d->path, 0777) != 0 && errno != EEXIST) {
      print_error("%s: cannot make it: %s\n", d->path, strerror(errno));
      fail();
    }
  }
}

/* Writes text into a file name in folders deep_dir_make makes (tagged with
 * the name) so that the file's path is len bytes long; returns that path. */
static inline const char *deep_dir_file(deep_dir *d, const char *base,
                                        size_t len, const char *name,
                                        const char *text) {
  deep_dir_make(d, base, name, len - 1 - strlen(name));
  int n = snprintf(d->file, sizeof d->file, "%s/%s", d->path, name);
  assert_int_equal(n, (int)len); /* not cut: len < sizeof d->file */
  FILE *fp = fopen(d->file, "w");
  assert_non_null(fp);
  assert_true(fputs(text, fp) >= 0);
  assert_int_equal(fclose(fp), 0);
  return d->file;
}

/* Removes the file deep_dir_file wrote, if any, and the folders. */
static inline void deep_dir_remove(deep_dir *d) {
  if (d->file[0] != '\0') remove(d->file);
  while (strlen(d->path) > d->base_len) {
    rmdir(d->path);
    *strrchr(d->path, '/') = '\0';
  }
}

#endif
