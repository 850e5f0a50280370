/* fuzz/replay_main.c - runs a fuzz harness over files, without libFuzzer,
 * so that any compiler's test build replays the seed corpus and the crash
 * regressions through the loaders.
 *
 *   replay_TARGET [--optional] PATH...
 *
 * Each PATH is a file or a directory, whose regular files are run in name
 * order (names starting with '.' are skipped). A PATH after --optional may
 * be missing (a target without regressions has no fuzz/regress/ folder).
 * A broken invariant aborts, as under libFuzzer; the exit status is 0 when
 * every input ran, 2 for a usage or read error. */
#define _POSIX_C_SOURCE 200809L

#include <dirent.h>
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int run_file(const char *path) {
  FILE *fp = fopen(path, "rb");
  if (fp == NULL) {
    fprintf(stderr, "replay: %s: %s\n", path, strerror(errno));
    return -1;
  }
  size_t size = 0, cap = 4096;
  uint8_t *data = malloc(cap);
  while (data != NULL) {
    size += fread(data + size, 1, cap - size, fp);
    if (size < cap) break;
    uint8_t *grown = realloc(data, 2 * cap);
    if (grown == NULL) free(data);
    data = grown;
    cap *= 2;
  }
  int bad = data == NULL || ferror(fp);
  fclose(fp);
  if (bad) {
    fprintf(stderr, "replay: %s: cannot read\n", path);
    free(data);
    return -1;
  }
  printf("replay: %s (%zu bytes)\n", path, size);
  fflush(stdout);
  /* Exactly the input's bytes, as libFuzzer passes them: a harness that
   * reads past the end is caught by AddressSanitizer here too. */
  uint8_t *exact = malloc(size != 0 ? size : 1);
  if (exact == NULL) {
    free(data);
    return -1;
  }
  memcpy(exact, data, size);
  free(data);
  LLVMFuzzerTestOneInput(exact, size);
  free(exact);
  return 0;
}

static int by_name(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Runs the regular files of dir in name order; returns how many, or -1. */
static long run_dir(const char *dir) {
  DIR *d = opendir(dir);
  if (d == NULL) {
    fprintf(stderr, "replay: %s: %s\n", dir, strerror(errno));
    return -1;
  }
  char **names = NULL;
  size_t n = 0, cap = 0;
  const struct dirent *e;
  long status = 0;
  while (status == 0 && (e = readdir(d)) != NULL) {
    if (e->d_name[0] == '.') continue;
    if (n == cap) {
      cap = cap != 0 ? 2 * cap : 64;
      char **grown = realloc(names, cap * sizeof *names);
      if (grown == NULL) {
        status = -1;
        break;
      }
      names = grown;
    }
    size_t len = strlen(dir) + strlen(e->d_name) + 2;
    if ((names[n] = malloc(len)) == NULL) {
      status = -1;
      break;
    }
    snprintf(names[n++], len, "%s/%s", dir, e->d_name);
  }
  closedir(d);
  if (n > 0) qsort(names, n, sizeof *names, by_name);
  long count = 0;
  for (size_t i = 0; i < n; i++) {
    struct stat sb;
    if (status == 0 && stat(names[i], &sb) == 0 && S_ISREG(sb.st_mode)) {
      if (run_file(names[i]) != 0)
        status = -1;
      else
        count++;
    }
    free(names[i]);
  }
  free(names);
  if (status != 0) fprintf(stderr, "replay: %s: failed\n", dir);
  return status != 0 ? -1 : count;
}

int main(int argc, char **argv) {
  int optional = 0;
  long total = 0;
  if (argc < 2) {
    fprintf(stderr, "usage: %s [--optional] PATH...\n", argv[0]);
    return 2;
  }
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--optional") == 0) {
      optional = 1;
      continue;
    }
    struct stat sb;
    if (stat(argv[i], &sb) != 0) {
      if (optional && errno == ENOENT) continue;
      fprintf(stderr, "replay: %s: %s\n", argv[i], strerror(errno));
      return 2;
    }
    long n = S_ISDIR(sb.st_mode) ? run_dir(argv[i]) : run_file(argv[i]) + 1;
    if (n < 0) return 2;
    total += n;
  }
  printf("replay: %ld input%s, all passed\n", total, total == 1 ? "" : "s");
  return 0;
}
