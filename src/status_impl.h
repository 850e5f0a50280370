/* status_impl.h - the message formatter behind aev_error_set, for the I/O
 * and app layers' own message parts (a "FILE:LINE" prefix, say). */
#ifndef AEV_STATUS_IMPL_H
#define AEV_STATUS_IMPL_H

#include <stdarg.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* vsnprintf into buf (size > 0 bytes), except that a text too long is cut in
 * its longest %s arguments, each in its middle ("/home/a/b...y/z.csv"), not
 * at its end: the fixed text and the other arguments (a line number, a field,
 * a reason) stay whole. Returns vsnprintf's length of the uncut text. */
int aev__vformat_cut(char *buf, size_t size, const char *fmt, va_list ap)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 0)))
#endif
    ;
int aev__format_cut(char *buf, size_t size, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#ifdef __cplusplus
}
#endif
#endif
