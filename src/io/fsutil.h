/* io/fsutil.h - private file-system and file-output helpers of the I/O and
 * app layers. */
#ifndef AEV_IO_FSUTIL_H
#define AEV_IO_FSUTIL_H

#include <stdio.h>

#include "aev/status.h"

/* mkdir -p: creates dir and every missing parent (mode 0777 & umask);
 * AEV_ERR_IO naming the folder when that fails or a component is not a
 * directory. */
aev_status aev__make_dirs(const char *dir, aev_error *err);

/* A file written under PATH.tmp and renamed to PATH once whole, so that a
 * file under PATH is never half-written (a PATH that exists and is not a
 * regular file, such as /dev/null, is written in place; a PATH that is a
 * symbolic link to a file replaces that file, beside it, and the link
 * stays). what names it in
 * messages
 * ("PATH: cannot write WHAT: reason"; NULL: "PATH: cannot write: reason"). */
typedef struct {
  FILE *fp;
  const char *what;
  int direct;      /* PATH is a device or FIFO: written in place, no rename */
  char path[4096]; /* as given, for messages */
  char dest[4096]; /* what is replaced: PATH, or the file a link names */
  char tmp[4104];
} aev__out_file;

/* Opens PATH.tmp for writing: AEV_ERR_ARGUMENT for a path too long,
 * AEV_ERR_IO naming PATH.tmp when it cannot be created. */
aev_status aev__out_open(aev__out_file *f, const char *path, const char *what,
                         aev_error *err);
/* Closes and renames to PATH; failed != 0 (the caller's own error, with
 * errno set) or any write, close or rename error instead removes PATH.tmp
 * and gives AEV_ERR_IO naming PATH. */
aev_status aev__out_close(aev__out_file *f, int failed, aev_error *err);

/* Whether a and b name one existing file (the same device and inode). */
int aev__same_file(const char *a, const char *b);

/* path as an absolute path without ".", ".." or repeated slashes, with the
 * links of its longest existing part resolved (realpath) and the rest, which
 * does not exist yet, taken as written: two ways of naming one place that
 * may not exist give the same text. 0, or -1 when it does not fit in n
 * bytes or the working directory cannot be read. */
int aev__canonical_path(const char *path, char *out, size_t n);

/* AEV_ERR_PARSE "PATH:LINE: not a text CSV file (byte 0xXX)" for the byte
 * that no text has (a control byte other than tab) at offset pos of line
 * lineno, after the bytes line[0, pos) (line may be NULL when pos is 0).
 * A NUL at the start of the first line, after a UTF-16 byte order mark (FF
 * FE or FE FF) or beside the first character, is named as UTF-16 text
 * (what spreadsheets save as "Unicode text"), with what to do. */
aev_status aev__not_text(aev_error *err, const char *path, size_t lineno,
                         unsigned char byte, const char *line, size_t pos);

/* s as one CSV field in double quotes, inner quotes doubled. */
void aev__csv_quoted(FILE *fp, const char *s);

#endif
