/* io/fsutil.h - private file-system helpers of the I/O and app layers. */
#ifndef AEV_IO_FSUTIL_H
#define AEV_IO_FSUTIL_H

#include "aev/status.h"

/* mkdir -p: creates dir and every missing parent (mode 0777 & umask);
 * AEV_ERR_IO naming the folder when that fails or a component is not a
 * directory. */
aev_status aev__make_dirs(const char *dir, aev_error *err);

#endif
