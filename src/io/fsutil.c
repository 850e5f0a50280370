/* fsutil.c - file-system and file-output helpers of the I/O and app
 * layers. */
#define _XOPEN_SOURCE 700 /* realpath, lstat */
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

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
  /* Renaming over a link would replace the link by a file: the file it
   * names is the one replaced. */
  char real[PATH_MAX];
  const char *dest = path;
  if (!f->direct && lstat(path, &sb) == 0 && S_ISLNK(sb.st_mode) &&
      realpath(path, real) && strlen(real) < sizeof f->dest)
    dest = real;
  snprintf(f->dest, sizeof f->dest, "%s", dest);
  if (snprintf(f->tmp, sizeof f->tmp, "%s%s", dest, f->direct ? "" : ".tmp") >=
      (int)sizeof f->tmp)
    return aev_error_set(err, AEV_ERR_ARGUMENT, "%s: path too long", path);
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
  if (!bad && !f->direct && rename(f->tmp, f->dest) != 0) bad = 1, e = errno;
  if (!bad) return AEV_OK;
  if (!f->direct) remove(f->tmp);
  return out_error(f, f->path, e, err);
}

int aev__same_file(const char *a, const char *b) {
  struct stat sa, sb;
  if (!a || !b || stat(a, &sa) != 0 || stat(b, &sb) != 0) return 0;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

int aev__canonical_path(const char *path, char *out, size_t n) {
  char abs[PATH_MAX], real[PATH_MAX];
  if (path[0] == '/') {
    if (snprintf(abs, sizeof abs, "%s", path) >= (int)sizeof abs) return -1;
  } else {
    char cwd[PATH_MAX];
    if (!getcwd(cwd, sizeof cwd) ||
        snprintf(abs, sizeof abs, "%s/%s", cwd, path) >= (int)sizeof abs)
      return -1;
  }
  /* The longest existing prefix, resolved; cut is where the rest starts. */
  size_t len = strlen(abs), cut = len;
  for (;;) {
    char save = abs[cut];
    abs[cut] = '\0';
    int ok = realpath(cut ? abs : "/", real) != NULL;
    abs[cut] = save;
    if (ok) break;
    while (cut > 0 && abs[cut - 1] == '/')
      cut--;
    while (cut > 0 && abs[cut - 1] != '/')
      cut--;
  }
  size_t m = strlen(real);
  if (m >= n) return -1;
  memcpy(out, real, m + 1);
  /* The rest, component by component: "." stays, ".." goes up. */
  for (const char *p = abs + cut; *p;) {
    while (*p == '/')
      p++;
    const char *e = strchr(p, '/');
    size_t k = e ? (size_t)(e - p) : strlen(p);
    if (k == 0 || (k == 1 && p[0] == '.')) {
    } else if (k == 2 && p[0] == '.' && p[1] == '.') {
      char *slash = strrchr(out, '/');
      if (slash) slash[slash == out ? 1 : 0] = '\0';
      m = strlen(out);
    } else {
      int root = m == 1 && out[0] == '/';
      if (m + (root ? 0 : 1) + k >= n) return -1;
      if (!root) out[m++] = '/';
      memcpy(out + m, p, k);
      m += k;
      out[m] = '\0';
    }
    p += k;
  }
  return 0;
}

/* What a NUL at offset pos of line lineno says (aev__not_text), or "". */
static const char *utf16_hint(const char *line, size_t pos, size_t lineno) {
  if (lineno != 1) return "";
  const unsigned char *b = (const unsigned char *)line;
  if (pos >= 2 &&
      ((b[0] == 0xFF && b[1] == 0xFE) || (b[0] == 0xFE && b[1] == 0xFF)))
    return ": UTF-16 text (it opens with a UTF-16 byte order mark); save it "
           "as UTF-8 (Excel: \"CSV UTF-8\")";
  /* the NUL of the first character's two bytes, either order */
  if (pos <= 1)
    return ": UTF-16 text without a byte order mark? save it as UTF-8 "
           "(Excel: \"CSV UTF-8\")";
  return "";
}

aev_status aev__not_text(aev_error *err, const char *path, size_t lineno,
                         unsigned char byte, const char *line, size_t pos) {
  return aev_error_set(
      err, AEV_ERR_PARSE, "%s:%zu: not a text CSV file (byte 0x%02X)%s", path,
      lineno, (unsigned)byte, byte == 0 ? utf16_hint(line, pos, lineno) : "");
}

void aev__csv_quoted(FILE *fp, const char *s) {
  fputc('"', fp);
  for (; *s; s++) {
    if (*s == '"') fputc('"', fp);
    fputc(*s, fp);
  }
  fputc('"', fp);
}
