/* fsutil.c - file-system and file-output helpers of the I/O and app
 * layers. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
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

/* ---- files written whole or not at all ---- */

static aev_status out_error(const aev__out_file *f, const char *path, int e,
                            aev_error *err) {
  return aev_error_set(err, AEV_ERR_IO, "%s: cannot write%s%s: %s", path,
                       f->what ? " " : "", f->what ? f->what : "", strerror(e));
}

aev_status aev__out_open(aev__out_file *f, const char *path, const char *what,
                         aev_error *err) {
  f->fp = NULL;
  f->what = what;
  if (snprintf(f->path, sizeof f->path, "%s", path) >= (int)sizeof f->path)
    return aev_error_set(err, AEV_ERR_ARGUMENT, "%s: path too long", path);
  /* A device, FIFO or other special file (/dev/null, /dev/stdout) is
   * written in place: renaming over it would replace it. */
  struct stat sb;
  f->direct = stat(path, &sb) == 0 && !S_ISREG(sb.st_mode);
  snprintf(f->tmp, sizeof f->tmp, "%s%s", path, f->direct ? "" : ".tmp");
  f->fp = fopen(f->tmp, "w");
  if (!f->fp) return out_error(f, f->tmp, errno, err);
  return AEV_OK;
}

aev_status aev__out_close(aev__out_file *f, int failed, aev_error *err) {
  int e = failed ? errno : 0;
  int bad = failed || ferror(f->fp);
  if (bad && !e) e = errno ? errno : EIO;
  if (fclose(f->fp) != 0 && !bad) bad = 1, e = errno;
  f->fp = NULL;
  if (!bad && !f->direct && rename(f->tmp, f->path) != 0) bad = 1, e = errno;
  if (!bad) return AEV_OK;
  if (!f->direct) remove(f->tmp);
  return out_error(f, f->path, e, err);
}

int aev__same_file(const char *a, const char *b) {
  struct stat sa, sb;
  if (!a || !b || stat(a, &sa) != 0 || stat(b, &sb) != 0) return 0;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void aev__csv_quoted(FILE *fp, const char *s) {
  fputc('"', fp);
  for (; *s; s++) {
    if (*s == '"') fputc('"', fp);
    fputc(*s, fp);
  }
  fputc('"', fp);
}
