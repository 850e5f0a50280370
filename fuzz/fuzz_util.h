/* fuzz/fuzz_util.h - what the fuzz harnesses share: the input as a file that
 * the path-based loaders can open, and the checks every harness makes on an
 * aev_error. Header-only, so that a harness is one file plus this one.
 *
 * A broken invariant prints what and where and aborts: libFuzzer reports it
 * as a crash, and the replay of the corpus (replay_main.c) fails its test. */
#ifndef AEV_FUZZ_UTIL_H
#define AEV_FUZZ_UTIL_H

#ifndef _GNU_SOURCE
#define _GNU_SOURCE /* memfd_create */
#endif

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "aev/status.h"

#define FUZZ_CHECK(cond, ...)                                                  \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "%s:%d: fuzz invariant failed: %s: ", __FILE__,          \
              __LINE__, #cond);                                                \
      fprintf(stderr, __VA_ARGS__);                                            \
      fputc('\n', stderr);                                                     \
      abort();                                                                 \
    }                                                                          \
  } while (0)

/* Writes the input to one file per process and returns its path: a memfd
 * seen through /proc/self/fd (nothing touches the disk), else a temporary
 * file removed at exit. The same path serves every call. */
static char fuzz_tmp_path_[64];

static inline void fuzz_remove_tmp_(void) {
  if (fuzz_tmp_path_[0] != '\0') unlink(fuzz_tmp_path_);
}

static inline const char *fuzz_input_path(const uint8_t *data, size_t size) {
  static int fd = -1;
  static char path[64];
  if (fd < 0) {
    fd = memfd_create("aev-fuzz-input", MFD_CLOEXEC);
    if (fd >= 0) {
      snprintf(path, sizeof path, "/proc/self/fd/%d", fd);
      if (access(path, R_OK) != 0) { /* no /proc */
        close(fd);
        fd = -1;
      }
    }
    if (fd < 0) {
      const char *dir = getenv("TMPDIR");
      snprintf(fuzz_tmp_path_, sizeof fuzz_tmp_path_, "%s/aev-fuzz-XXXXXX",
               dir != NULL && strlen(dir) < 40 ? dir : "/tmp");
      fd = mkstemp(fuzz_tmp_path_);
      FUZZ_CHECK(fd >= 0, "cannot create %s: %s", fuzz_tmp_path_,
                 strerror(errno));
      atexit(fuzz_remove_tmp_);
      snprintf(path, sizeof path, "%s", fuzz_tmp_path_);
    }
  }
  FUZZ_CHECK(ftruncate(fd, 0) == 0, "ftruncate: %s", strerror(errno));
  for (size_t done = 0; done < size;) {
    ssize_t n = pwrite(fd, data + done, size - done, (off_t)done);
    FUZZ_CHECK(n > 0, "pwrite: %s", strerror(errno));
    done += (size_t)n;
  }
  return path;
}

/* Fills the record with garbage, so that a loader that leaves the message
 * unterminated or the status unset is caught. */
static inline void fuzz_error_init(aev_error *err) {
  memset(err, 'X', sizeof *err);
}

/* A failure: a real status, recorded in err, with a terminated, non-empty
 * message that starts with the name of the input (every input error names
 * its file). */
static inline void fuzz_check_error(aev_status st, const aev_error *err,
                                    const char *name) {
  FUZZ_CHECK(st > AEV_OK && st < AEV_STATUS_COUNT_, "status %d", (int)st);
  FUZZ_CHECK(err->status == st, "err->status %d, returned %d", (int)err->status,
             (int)st);
  FUZZ_CHECK(memchr(err->message, '\0', sizeof err->message) != NULL,
             "the message is not terminated");
  FUZZ_CHECK(err->message[0] != '\0', "empty message for %s",
             aev_status_name(st));
  FUZZ_CHECK(strncmp(err->message, name, strlen(name)) == 0,
             "the message does not start with the input's name '%s': %s", name,
             err->message);
}

/* With AEV_FUZZ_VERBOSE set, says what a loader made of the input (to see
 * what a corpus exercises: replay_TARGET prints one line per input). */
static inline void fuzz_note(aev_status st, const aev_error *err) {
  static int verbose = -1;
  if (verbose < 0) verbose = getenv("AEV_FUZZ_VERBOSE") != NULL;
  if (verbose)
    printf("  -> %s%s%s\n", aev_status_name(st), st != AEV_OK ? ": " : "",
           st != AEV_OK ? err->message : "");
}

#endif
