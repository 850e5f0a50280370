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

size_t aev_utf8_sequence(const char *text) {
  const unsigned char *s = (const unsigned char *)text;
  if (s[0] < 0x80) return 1;
  size_t n = s[0] >= 0xF0 ? 4 : s[0] >= 0xE0 ? 3 : s[0] >= 0xC2 ? 2 : 0;
  if (n == 0 || s[0] > 0xF4) return 0;
  unsigned long cp = s[0] & (0x3F >> (n - 1));
  for (size_t i = 1; i < n; i++) {
    if ((s[i] & 0xC0) != 0x80) return 0;
    cp = cp << 6 | (s[i] & 0x3F);
  }
  if ((n == 3 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) ||
      (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)))
    return 0;
  return n;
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
