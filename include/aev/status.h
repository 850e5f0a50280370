/* aev/status.h - status codes and the error record every fallible call fills.
 *
 * The library never exits or aborts: a fallible function returns an aev_status
 * and, when given a non-NULL aev_error, writes a message there that names the
 * file, line and field for input errors. */
#ifndef AEV_STATUS_H
#define AEV_STATUS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* One list, so that codes and their names never drift apart. */
#define AEV_STATUS_LIST(X)                                                     \
  X(AEV_OK, "ok")                                                              \
  X(AEV_ERR_IO, "input/output error")                                          \
  X(AEV_ERR_PARSE, "malformed input")                                          \
  X(AEV_ERR_MISSING, "missing value")                                          \
  X(AEV_ERR_RANGE, "value out of range")                                       \
  X(AEV_ERR_ARGUMENT, "invalid argument")                                      \
  X(AEV_ERR_NOMEM, "out of memory")                                            \
  X(AEV_ERR_UNKNOWN_CYCLE, "unknown drive cycle")                              \
  X(AEV_ERR_SUMO, "SUMO error")                                                \
  X(AEV_ERR_INCOMPLETE, "run incomplete")                                      \
  X(AEV_ERR_INTERRUPTED, "interrupted")

typedef enum {
#define AEV_STATUS_ENUM_(name, text) name,
  AEV_STATUS_LIST(AEV_STATUS_ENUM_)
#undef AEV_STATUS_ENUM_
      AEV_STATUS_COUNT_
} aev_status;

/* Room for a path of PATH_MAX (4096 bytes on Linux) with its line, field
 * and reason, and for a second path or a wrapped message beside it. A
 * message longer still is cut in its longest texts (its paths), in their
 * middle with "...", never at its end: the reason stays whole. */
#define AEV_ERROR_MESSAGE_SIZE 8192

/* The caller owns this record; functions only write into it. */
typedef struct {
  aev_status status;
  char message[AEV_ERROR_MESSAGE_SIZE];
} aev_error;

/* Static, never NULL. */
const char *aev_status_name(aev_status status);
const char *aev_status_text(aev_status status);

/* Fills err (if not NULL) with status and a printf-style message; returns
 * status so that callers can write `return aev_error_set(err, ...)`. */
aev_status aev_error_set(aev_error *err, aev_status status, const char *fmt,
                         ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* The length in bytes of the valid UTF-8 sequence that starts at s, or 0
 * when s[0] starts none (a Windows-1252 byte, say): for writing a user's
 * text into JSON, which must be UTF-8. Overlong forms, surrogates and code
 * points above U+10FFFF are not valid. */
size_t aev_utf8_sequence(const char *s);

#ifdef __cplusplus
}
#endif
#endif
