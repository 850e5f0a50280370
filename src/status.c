/* status.c - names and texts of aev_status, and the error-record setter,
 * which cuts a message too long for its record in its longest texts. */
#include "aev/status.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "status_impl.h"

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

/* ---- messages cut in their longest texts ---------------------------------
 *
 * A message that does not fit in its record is cut in its longest %s
 * arguments (the paths, in a message about a file), each in its middle with
 * "...", so that the fixed text and the other arguments (the line, the field,
 * the reason) are kept whole. No allocation: the format is walked twice, once
 * to measure the texts and once to write them. Conversions are those of C11's
 * printf but %n, %lc and %ls; a format with any of them, or with more than
 * CUT_MAX_STRINGS strings, is cut at its end as vsnprintf cuts it. */

#define CUT_MARK "..."
#define CUT_MARK_LEN 3
#define CUT_MAX_STRINGS 16
#define CUT_MIN_KEEP 32 /* a text is never cut below this */

typedef struct {
  const char *s;
  size_t len;  /* its length as the format shows it (precision applied) */
  size_t keep; /* its bytes kept: len, or fewer and the mark */
} cut_text;

typedef struct {
  char *buf; /* NULL: measure only */
  size_t size, pos;
} cut_out;

static void cut_put(cut_out *o, const char *s, size_t n) {
  if (o->buf && o->pos < o->size - 1) {
    size_t room = o->size - 1 - o->pos;
    memcpy(o->buf + o->pos, s, n < room ? n : room);
  }
  o->pos += n;
}

static void cut_pad(cut_out *o, size_t n) {
  while (n--)
    cut_put(o, " ", 1);
}

/* The decimal number at *p (advanced past it), or -1 if none. */
static int cut_digits(const char **p) {
  int n = -1;
  for (; **p >= '0' && **p <= '9'; (*p)++)
    if (n < 100000) n = (n < 0 ? 0 : n) * 10 + (**p - '0');
  return n;
}

/* A text's first len bytes, cut to keep bytes in its middle: a third before
 * the mark, the rest (a file's name, at the end of its path) after it, cut
 * so as not to split a UTF-8 sequence. */
static void cut_put_text(cut_out *o, const cut_text *t) {
  if (t->keep >= t->len) {
    cut_put(o, t->s, t->len);
    return;
  }
  size_t head = t->keep / 3, tail = t->len - (t->keep - head);
  while (head > 0 && ((unsigned char)t->s[head] & 0xC0) == 0x80)
    head--;
  while (tail < t->len && ((unsigned char)t->s[tail] & 0xC0) == 0x80)
    tail++;
  cut_put(o, t->s, head);
  cut_put(o, CUT_MARK, CUT_MARK_LEN);
  cut_put(o, t->s + tail, t->len - tail);
}

/* One numeric, character or pointer conversion, spec rebuilt with its '*'
 * resolved, written at the end of o (or measured): -1 if C cannot print it. */
static int cut_number(cut_out *o, const char *spec, char conv, char len,
                      va_list *ap) {
  char *dst = NULL;
  size_t room = 0;
  if (o->buf && o->pos < o->size - 1) {
    dst = o->buf + o->pos;
    room = o->size - o->pos; /* snprintf writes its own '\0' */
  }
  int n;
  switch (conv) {
  case 'd':
  case 'i':
    n = len == 'l'   ? snprintf(dst, room, spec, va_arg(*ap, long))
        : len == 'q' ? snprintf(dst, room, spec, va_arg(*ap, long long))
        : len == 'z' ? snprintf(dst, room, spec, va_arg(*ap, ptrdiff_t))
        : len == 't' ? snprintf(dst, room, spec, va_arg(*ap, ptrdiff_t))
        : len == 'j' ? snprintf(dst, room, spec, va_arg(*ap, intmax_t))
                     : snprintf(dst, room, spec, va_arg(*ap, int));
    break;
  case 'u':
  case 'o':
  case 'x':
  case 'X':
    n = len == 'l' ? snprintf(dst, room, spec, va_arg(*ap, unsigned long))
        : len == 'q'
            ? snprintf(dst, room, spec, va_arg(*ap, unsigned long long))
        : len == 'z' ? snprintf(dst, room, spec, va_arg(*ap, size_t))
        : len == 't' ? snprintf(dst, room, spec, va_arg(*ap, size_t))
        : len == 'j' ? snprintf(dst, room, spec, va_arg(*ap, uintmax_t))
                     : snprintf(dst, room, spec, va_arg(*ap, unsigned));
    break;
  case 'f':
  case 'F':
  case 'e':
  case 'E':
  case 'g':
  case 'G':
  case 'a':
  case 'A':
    n = len == 'L' ? snprintf(dst, room, spec, va_arg(*ap, long double))
                   : snprintf(dst, room, spec, va_arg(*ap, double));
    break;
  case 'c':
    if (len != 0) return -1;
    n = snprintf(dst, room, spec, va_arg(*ap, int));
    break;
  case 'p':
    n = snprintf(dst, room, spec, va_arg(*ap, void *));
    break;
  default:
    return -1;
  }
  if (n < 0) return -1;
  o->pos += (size_t)n;
  return 0;
}

/* Walks fmt once: measures it (o->buf NULL), recording its strings in
 * texts, or writes it with the texts as cut. -1 if it cannot. */
static int cut_walk(cut_out *o, const char *fmt, va_list *ap, cut_text *texts,
                    size_t *ntexts) {
  size_t k = 0;
  for (const char *p = fmt; *p;) {
    if (*p != '%') {
      size_t n = strcspn(p, "%");
      cut_put(o, p, n);
      p += n;
      continue;
    }
    if (p[1] == '%') {
      cut_put(o, "%", 1);
      p += 2;
      continue;
    }
    char spec[64] = "%";
    size_t sl = 1;
    int left = 0, width = -1, prec = -1;
    for (p++; *p && strchr("-+ #0", *p); p++) {
      if (*p == '-')
        left = 1;
      else if (sl < 8)
        spec[sl++] = *p;
    }
    if (*p == '*') {
      width = va_arg(*ap, int);
      if (width < 0) left = 1, width = -width;
      p++;
    } else {
      width = cut_digits(&p);
    }
    if (*p == '.') {
      p++;
      if (*p == '*') {
        prec = va_arg(*ap, int); /* negative: as if none */
        p++;
      } else {
        prec = cut_digits(&p);
        if (prec < 0) prec = 0; /* "." alone: precision 0 */
      }
    }
    char len = 0;
    if (p[0] == 'h' && p[1] == 'h')
      len = 'H', p += 2;
    else if (p[0] == 'l' && p[1] == 'l')
      len = 'q', p += 2;
    else if (*p && strchr("hlzjtL", *p))
      len = *p++;
    const char conv = *p ? *p++ : '\0';
    if (conv == 's') {
      if (len != 0) return -1;
      const char *s = va_arg(*ap, const char *);
      if (s == NULL) s = "(null)"; /* as glibc prints it */
      size_t n = 0;
      while ((prec < 0 || n < (size_t)prec) && s[n] != '\0')
        n++;
      if (!o->buf) {
        if (k == CUT_MAX_STRINGS) return -1;
        texts[k] = (cut_text){s, n, n};
      }
      const size_t shown =
          o->buf ? (texts[k].keep < texts[k].len ? texts[k].keep + CUT_MARK_LEN
                                                 : texts[k].len)
                 : n;
      const size_t pad = width > 0 && (size_t)width > shown ? width - shown : 0;
      if (!left) cut_pad(o, pad);
      if (o->buf)
        cut_put_text(o, &texts[k]);
      else
        cut_put(o, s, n);
      if (left) cut_pad(o, pad);
      k++;
      continue;
    }
    if (left) spec[sl++] = '-';
    if (width > 0)
      sl += (size_t)snprintf(spec + sl, sizeof spec - sl, "%d", width);
    if (prec >= 0)
      sl += (size_t)snprintf(spec + sl, sizeof spec - sl, ".%d", prec);
    if (len == 'H')
      memcpy(spec + sl, "hh", 2), sl += 2;
    else if (len == 'q')
      memcpy(spec + sl, "ll", 2), sl += 2;
    else if (len)
      spec[sl++] = len;
    spec[sl++] = conv;
    spec[sl] = '\0';
    if (cut_number(o, spec, conv, len, ap) != 0) return -1;
  }
  *ntexts = k;
  return 0;
}

/* Cuts over bytes off the longest texts: the longest down to the next, then
 * those together, and so on, none below CUT_MIN_KEEP (what is left over, if
 * any, is cut at the end as vsnprintf cuts). */
static void cut_shorten(cut_text *texts, size_t n, size_t over) {
  while (over > 0) {
    size_t top = 0, next = CUT_MIN_KEEP, at_top = 0, marks = 0;
    for (size_t i = 0; i < n; i++)
      if (texts[i].len > CUT_MIN_KEEP + CUT_MARK_LEN && texts[i].keep > top)
        top = texts[i].keep;
    if (top <= CUT_MIN_KEEP) return;
    for (size_t i = 0; i < n; i++) {
      if (texts[i].len <= CUT_MIN_KEEP + CUT_MARK_LEN) continue;
      if (texts[i].keep == top) {
        at_top++;
        marks += texts[i].keep == texts[i].len; /* not cut yet */
      } else if (texts[i].keep > next) {
        next = texts[i].keep;
      }
    }
    const size_t need = over + marks * CUT_MARK_LEN;
    size_t step = (need + at_top - 1) / at_top;
    if (step > top - next) step = top - next;
    for (size_t i = 0; i < n; i++)
      if (texts[i].len > CUT_MIN_KEEP + CUT_MARK_LEN && texts[i].keep == top)
        texts[i].keep -= step;
    over = step * at_top >= need ? 0 : need - step * at_top;
  }
}

int aev__vformat_cut(char *buf, size_t size, const char *fmt, va_list ap) {
  va_list measure, write;
  va_copy(measure, ap);
  va_copy(write, ap);
  int n = vsnprintf(buf, size, fmt, ap);
  if (size > 0 && n >= 0 && (size_t)n >= size) {
    cut_text texts[CUT_MAX_STRINGS];
    size_t ntexts = 0;
    cut_out m = {NULL, size, 0};
    if (cut_walk(&m, fmt, &measure, texts, &ntexts) == 0 &&
        m.pos == (size_t)n) {
      cut_shorten(texts, ntexts, m.pos - (size - 1));
      cut_out w = {buf, size, 0};
      if (cut_walk(&w, fmt, &write, texts, &ntexts) == 0)
        buf[w.pos < size - 1 ? w.pos : size - 1] = '\0';
    }
  }
  va_end(write);
  va_end(measure);
  return n;
}

int aev__format_cut(char *buf, size_t size, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  int n = aev__vformat_cut(buf, size, fmt, ap);
  va_end(ap);
  return n;
}

aev_status aev_error_set(aev_error *err, aev_status status, const char *fmt,
                         ...) {
  if (err) {
    va_list ap;
    err->status = status;
    va_start(ap, fmt);
    aev__vformat_cut(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
  }
  return status;
}
