/* status.c - names and texts of aev_status, and the error-record setter. */
#include "aev/status.h"

#include <stdarg.h>
#include <stdio.h>

static const char *const status_names[] = {
#define AEV_STATUS_NAME_(name, text) #name,
    AEV_STATUS_LIST(AEV_STATUS_NAME_)
#undef AEV_STATUS_NAME_
};

static const char *const status_texts[] = {
#define AEV_STATUS_TEXT_(name, text) text,
    AEV_STATUS_LIST(AEV_STATUS_TEXT_)
#undef AEV_STATUS_TEXT_
};

const char *aev_status_name(aev_status status) {
  if ((int)status < 0 || status >= AEV_STATUS_COUNT_) return "AEV_ERR_UNKNOWN";
  return status_names[status];
}

const char *aev_status_text(aev_status status) {
  if ((int)status < 0 || status >= AEV_STATUS_COUNT_) return "unknown status";
  return status_texts[status];
}

aev_status aev_error_set(aev_error *err, aev_status status, const char *fmt,
                         ...) {
  if (err) {
    va_list ap;
    err->status = status;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
  }
  return status;
}
