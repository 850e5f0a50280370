/* fsutil.c - file-system helpers of the I/O and app layers. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io/fsutil.h"

/* ---- the output folder ---- */

static aev_status make_dir(const char *dir, aev_error *err) {
  struct stat st;
  if (stat(dir, &st) == 0) {
    if (S_ISDIR(st.st_mode)) return AEV_OK;
    return aev_error_set(err, AEV_ERR_IO,
                         "%s: cannot create the output folder: exists and is "
                         "not a directory",
                         dir);
  }
  if (errno != ENOENT)
    return aev_error_set(err, AEV_ERR_IO,
                         "%s: cannot create the output folder: %s", dir,
                         strerror(errno));
  if (mkdir(dir, 0777) == 0) return AEV_OK;
  int e = errno;
  if (e == EEXIST && stat(dir, &st) == 0 && S_ISDIR(st.st_mode))
    return AEV_OK; /* created meanwhile by someone else */
  return aev_error_set(err, AEV_ERR_IO,
                       "%s: cannot create the output folder: %s", dir,
                       strerror(e));
}

/* mkdir -p: every missing component, with mode 0777 & umask. */
aev_status aev__make_dirs(const char *outdir, aev_error *err) {
  size_t n = strlen(outdir);
  char *tmp = malloc(n + 1);
  if (!tmp)
    return aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", outdir);
  memcpy(tmp, outdir, n + 1);
  aev_status st = AEV_OK;
  for (char *p = tmp + 1; *p && st == AEV_OK; p++) {
    if (*p != '/' || p[-1] == '/') continue;
    *p = '\0';
    st = make_dir(tmp, err);
    *p = '/';
  }
  if (st == AEV_OK) st = make_dir(tmp, err);
  free(tmp);
  return st;
}
