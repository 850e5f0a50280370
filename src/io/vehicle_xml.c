/* io/vehicle_xml.c - vehicle definition files: XML read with libxml2 into an
 * aev_vehicle, every value validated at load time.
 *
 * Each element is described by a table (element_spec) of its numeric
 * attributes with their range rule, unit conversion and default. The loader
 * and aev_vehicle_validate walk the same tables, so a vehicle built in code
 * is held to exactly the rules of a vehicle read from a file. Attributes
 * carry their unit in the name; rpm becomes rad/s here and nowhere else.
 * Anything the tables do not name (an element, an attribute, text) is an
 * error, so that a typo cannot silently leave a default in place.
 * aev_vehicle_set parses one value by the same tables, so an override from
 * the command line is held to the rules of the file.
 * The format is documented in docs/vehicle-format.md. */
#include "aev/units.h"
#include "aev/vehicle.h"
#include "status_impl.h"
#include "strutil.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/SAX2.h>
#include <libxml/parser.h>
#include <libxml/parserInternals.h> /* xmlCreateMemoryParserCtxt */
#include <libxml/tree.h>
#include <libxml/xmlerror.h>
#include <libxml/xmlversion.h>

#define COUNT_OF(a) (sizeof(a) / sizeof((a)[0]))
#define MAX_CHILDREN 8
/* A vehicle file is a few kilobytes; a file this big is the wrong file. */
#define MAX_FILE_BYTES (16L * 1024 * 1024)
/* Errors go to the parser context only: libxml2 prints nothing and no global
 * handler is touched. No network, and line numbers beyond 65535. */
#define PARSE_OPTIONS                                                          \
  (XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING |                 \
   XML_PARSE_BIG_LINES)

typedef enum {
  RULE_POSITIVE,   /* > 0 */
  RULE_NONNEG,     /* >= 0 */
  RULE_EFFICIENCY, /* (0, 1] */
  RULE_FRACTION,   /* [0, 1] */
  RULE_FACTOR,     /* >= 1 */
  RULE_LIMIT,      /* > 0; INFINITY (the default) = unlimited */
  RULE_FINITE      /* any finite number */
} range_rule;

typedef enum { REQUIRED, OPTIONAL, SAME_AS } presence;

typedef struct {
  const char *attr;
  size_t offset; /* of the double inside aev_vehicle */
  range_rule rule;
  double to_si; /* file unit -> SI; the rule applies to the file's value */
  presence presence;
  double fallback; /* value when absent, or when the whole element is */
  size_t same_as;  /* SAME_AS: offset of the field that is the default */
} field_spec;

/* Where messages go and what they are about. */
typedef struct {
  const char *name; /* file name, for messages */
  aev_error *err;
  /* aev_vehicle_set: the parameter being set ("el.attr") and its text;
   * NULL otherwise. Messages then name the parameter instead of a file. */
  const char *set_el, *set_attr, *set_text;
} report;

/* A scalar attribute that is not a plain number (a boolean): parse turns
 * its text into the struct, or sets the default when text is NULL. */
typedef struct {
  const char *attr;
  aev_status (*parse)(const report *r, long line, const char *el,
                      const char *attr, const char *text, aev_vehicle *v);
} text_spec;

typedef struct element_spec element_spec;
struct element_spec {
  const char *name;
  int required;
  const field_spec *fields;
  size_t n_fields;
  const text_spec *texts;
  size_t n_texts;
  const char *const *extra_attrs; /* accepted, read by load_extra */
  size_t n_extra;
  const element_spec *children; /* each at most once */
  size_t n_children;
  int own_children; /* load_extra reads the children (repeated <row>) */
  aev_status (*load_extra)(const report *r, const xmlNode *el, aev_vehicle *v);
  /* Cross-field checks; line 0 when called on a struct built in code. */
  aev_status (*check)(const report *r, long line, const aev_vehicle *v);
};

/* ---- messages ------------------------------------------------------------ */

static const char *skip_space(const char *s) {
  while (isspace((unsigned char)*s))
    s++;
  return s;
}

/* The text without surrounding whitespace, as start and length (at most 60
 * characters), so that messages quote what the user meant. */
static const char *trimmed(const char *s, int *len) {
  const char *start = skip_space(s);
  size_t n = strlen(start);
  while (n > 0 && isspace((unsigned char)start[n - 1]))
    n--;
  *len = n > 60 ? 60 : (int)n;
  return start;
}

static int is_set_key(const report *r, const char *el, const char *attr) {
  return r->set_attr && !strcmp(el, r->set_el) && !strcmp(attr, r->set_attr);
}

/* Every message is built here. A message about an attribute (el != NULL)
 * starts with "<el> attribute 'attr'" in a file and "parameter 'el.attr'"
 * for aev_vehicle_set; fmt continues it. A set that breaks a rule of some
 * other attribute names the parameter set first, then that rule. */
#if defined(__GNUC__)
__attribute__((format(printf, 6, 0)))
#endif
static aev_status
vfail(const report *r, long line, aev_status status, const char *el,
      const char *attr, const char *fmt, va_list ap) {
  char msg[AEV_ERROR_MESSAGE_SIZE], subject[160] = "";
  int len;
  const char *shown;
  aev__vformat_cut(msg, sizeof msg, fmt, ap);
  if (r->set_attr) {
    if (el && is_set_key(r, el, attr))
      return aev_error_set(r->err, status, "parameter '%s.%s'%s", el, attr,
                           msg);
    shown = trimmed(r->set_text, &len);
    if (el) snprintf(subject, sizeof subject, "%s.%s", el, attr);
    return aev_error_set(r->err, status, "parameter '%s.%s' = %.*s: %s%s",
                         r->set_el, r->set_attr, len, shown, subject, msg);
  }
  if (el) snprintf(subject, sizeof subject, "<%s> attribute '%s'", el, attr);
  if (line > 0)
    return aev_error_set(r->err, status, "%s:%ld: %s%s", r->name, line, subject,
                         msg);
  return aev_error_set(r->err, status, "%s: %s%s", r->name, subject, msg);
}

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static aev_status
fail(const report *r, long line, aev_status status, const char *fmt, ...) {
  aev_status st;
  va_list ap;
  va_start(ap, fmt);
  st = vfail(r, line, status, NULL, NULL, fmt, ap);
  va_end(ap);
  return st;
}

/* A message about attribute attr of element el; fmt follows its name. */
#if defined(__GNUC__)
__attribute__((format(printf, 6, 7)))
#endif
static aev_status
fail_attr(const report *r, long line, aev_status status, const char *el,
          const char *attr, const char *fmt, ...) {
  aev_status st;
  va_list ap;
  va_start(ap, fmt);
  st = vfail(r, line, status, el, attr, fmt, ap);
  va_end(ap);
  return st;
}

/* The line on which an element's start tag begins, recorded by
 * start_element; libxml2's own line (xmlGetLineNo) is where the start tag
 * ends, the last line of a tag spread over several. Text has only the
 * latter: the line where the parser read it. */
static long line_of(const xmlNode *node, long fallback) {
  long line = node->type == XML_ELEMENT_NODE && node->_private
                  ? (long)(intptr_t)node->_private
                  : xmlGetLineNo(node);
  return line > 0 ? line : fallback;
}

static const char *name_of(const xmlNode *node) {
  return (const char *)node->name;
}

static void append_name(char *buf, size_t size, const char *name) {
  size_t n = strlen(buf);
  if (n + 1 < size) snprintf(buf + n, size - n, "%s%s", n ? ", " : "", name);
}

/* ---- scalars and lists --------------------------------------------------- */

/* strtod alone accepts "inf", "nan" and "1.5kg" (stopping at the unit), so
 * the whole text must be consumed and the result finite. */
static int parse_number(const char *text, double *out) {
  char *end;
  double x = strtod(text, &end);
  if (end == text) return 0;
  if (*skip_space(end) != '\0' || !isfinite(x)) return 0;
  *out = x;
  return 1;
}

static int parse_bool(const char *text, int *out) {
  int n;
  const char *s = trimmed(text, &n);
  if ((n == 4 && !strncmp(s, "true", 4)) || (n == 1 && *s == '1'))
    *out = 1;
  else if ((n == 5 && !strncmp(s, "false", 5)) || (n == 1 && *s == '0'))
    *out = 0;
  else
    return 0;
  return 1;
}

static int rule_ok(range_rule rule, double x) {
  switch (rule) {
  case RULE_POSITIVE:
  case RULE_LIMIT:
    return x > 0;
  case RULE_NONNEG:
    return x >= 0;
  case RULE_EFFICIENCY:
    return x > 0 && x <= 1;
  case RULE_FRACTION:
    return x >= 0 && x <= 1;
  case RULE_FACTOR:
    return x >= 1;
  case RULE_FINITE:
    return isfinite(x);
  }
  return 0;
}

static const char *rule_text(range_rule rule) {
  switch (rule) {
  case RULE_POSITIVE:
  case RULE_LIMIT:
    return "> 0";
  case RULE_NONNEG:
    return ">= 0";
  case RULE_EFFICIENCY:
    return "in (0, 1]";
  case RULE_FRACTION:
    return "in [0, 1]";
  case RULE_FACTOR:
    return ">= 1";
  case RULE_FINITE:
    return "finite";
  }
  return "valid";
}

/* The magnitudes a vehicle can physically have, in the file's units: none
 * beyond 1e9 (a gigawatt, a million tonnes, a billion ohms), and no value
 * that must be > 0 below 1e-9. Far beyond any real vehicle, the model's
 * arithmetic overflows or underflows (1e-300 Ah, 1e20 ohm give NaN
 * results), so such a value is a typo or a unit mistake. */
#define MAX_MAGNITUDE 1e9
#define MIN_POSITIVE 1e-9

static int positive_rule(range_rule rule) {
  return rule == RULE_POSITIVE || rule == RULE_LIMIT || rule == RULE_EFFICIENCY;
}

static int magnitude_ok(range_rule rule, double x) {
  return fabs(x) <= MAX_MAGNITUDE && !(positive_rule(rule) && x < MIN_POSITIVE);
}

static const char *magnitude_text(range_rule rule) {
  if (positive_rule(rule)) return "at least 1e-09 and at most 1e+09";
  if (rule == RULE_FINITE) return "within [-1e+09, 1e+09]";
  return "at most 1e+09";
}

/* Iterates the entries of a list attribute. Entries are separated by
 * whitespace or by one comma (with optional whitespace around it); an empty
 * entry ("1,,2", "1,") is returned as such, so that the caller rejects it
 * rather than silently shortening the list. */
typedef struct {
  const char *p;
  int done;
} list_iter;

static void list_begin(list_iter *it, const char *s) {
  it->p = skip_space(s);
  it->done = *it->p == '\0';
}

static int list_next(list_iter *it, const char **entry, int *len) {
  const char *q = it->p;
  if (it->done) return 0;
  while (*q && !isspace((unsigned char)*q) && *q != ',')
    q++;
  *entry = it->p;
  *len = (int)(q - it->p);
  q = skip_space(q);
  if (*q == ',')
    q = skip_space(q + 1);
  else if (*q == '\0')
    it->done = 1;
  it->p = q;
  return 1;
}

static aev_status parse_entry(const report *r, long line, const char *el,
                              const char *attr, int index, const char *entry,
                              int len, range_rule rule, double *out) {
  char buf[64];
  if (len < (int)sizeof buf) {
    memcpy(buf, entry, (size_t)len);
    buf[len] = '\0';
  }
  if (len < (int)sizeof buf && aev__hex_like(buf))
    return fail_attr(r, line, AEV_ERR_PARSE, el, attr,
                     " entry %d: '%s' is not a decimal number", index, buf);
  if (len >= (int)sizeof buf || !parse_number(buf, out))
    return fail_attr(r, line, AEV_ERR_PARSE, el, attr,
                     " entry %d: expected a number, got '%.*s'", index,
                     len > 60 ? 60 : len, entry);
  if (!rule_ok(rule, *out))
    return fail_attr(r, line, AEV_ERR_RANGE, el, attr,
                     " entry %d = %s: must be %s", index, buf, rule_text(rule));
  if (!magnitude_ok(rule, *out))
    return fail_attr(r, line, AEV_ERR_RANGE, el, attr,
                     " entry %d = %s: out of physical range: must be %s", index,
                     buf, magnitude_text(rule));
  return AEV_OK;
}

static aev_status parse_list(const report *r, long line, const char *el,
                             const char *attr, const char *text,
                             range_rule rule, double *vals, int max,
                             int *count) {
  list_iter it;
  const char *entry;
  int len, n = 0;
  list_begin(&it, text);
  while (list_next(&it, &entry, &len))
    n++;
  if (n > max)
    return fail_attr(r, line, AEV_ERR_RANGE, el, attr,
                     " has %d entries: at most %d allowed", n, max);
  n = 0;
  list_begin(&it, text);
  while (list_next(&it, &entry, &len)) {
    aev_status st =
        parse_entry(r, line, el, attr, n + 1, entry, len, rule, &vals[n]);
    if (st != AEV_OK) return st;
    n++;
  }
  *count = n;
  return AEV_OK;
}

/* A required list attribute of el: numbers, each passing rule. */
static aev_status load_list(const report *r, const xmlNode *el,
                            const char *attr, range_rule rule, double *vals,
                            int max, int *count) {
  long line = line_of(el, 0);
  xmlChar *text = xmlGetNoNsProp(el, BAD_CAST attr);
  aev_status st;
  if (!text)
    return fail_attr(r, line, AEV_ERR_MISSING, name_of(el), attr,
                     " is missing");
  st = parse_list(r, line, name_of(el), attr, (const char *)text, rule, vals,
                  max, count);
  xmlFree(text);
  return st;
}

/* ---- fields from the tables ---------------------------------------------- */

static double *field_at(aev_vehicle *v, size_t offset) {
  return (double *)(void *)((char *)v + offset);
}

static double field_value(const aev_vehicle *v, size_t offset) {
  return *(const double *)(const void *)((const char *)v + offset);
}

static double default_value(const field_spec *f, const aev_vehicle *v) {
  return f->presence == SAME_AS ? field_value(v, f->same_as) : f->fallback;
}

/* A number attribute's text, in file units: parsed, then its rule and its
 * physical range checked on the value as written. Shared by every scalar
 * attribute (the tables' fields, aev_vehicle_set and the optional numbers). */
static aev_status parse_value(const report *r, long line, const char *el,
                              const char *attr, const char *text,
                              range_rule rule, double *out) {
  int len;
  const char *shown = trimmed(text, &len);
  if (aev__hex_like(text))
    return fail_attr(r, line, AEV_ERR_PARSE, el, attr,
                     ": '%.*s' is not a decimal number", len, shown);
  if (!parse_number(text, out))
    return fail_attr(r, line, AEV_ERR_PARSE, el, attr,
                     ": expected a number, got '%.*s'", len, shown);
  if (!rule_ok(rule, *out))
    return fail_attr(r, line, AEV_ERR_RANGE, el, attr, " = %.*s: must be %s",
                     len, shown, rule_text(rule));
  if (!magnitude_ok(rule, *out))
    return fail_attr(r, line, AEV_ERR_RANGE, el, attr,
                     " = %.*s: out of physical range: must be %s", len, shown,
                     magnitude_text(rule));
  return AEV_OK;
}

/* A value of f as text, in file units: the rule applies to it as written,
 * the struct gets it in SI. Shared by the loader and aev_vehicle_set. */
static aev_status parse_field(const report *r, long line, const char *el,
                              const field_spec *f, const char *text,
                              aev_vehicle *v) {
  double x;
  aev_status st = parse_value(r, line, el, f->attr, text, f->rule, &x);
  if (st == AEV_OK) *field_at(v, f->offset) = x * f->to_si;
  return st;
}

static aev_status load_field(const report *r, const xmlNode *el,
                             const field_spec *f, aev_vehicle *v) {
  long line = line_of(el, 0);
  xmlChar *text = xmlGetNoNsProp(el, BAD_CAST f->attr);
  aev_status st;
  if (!text) {
    if (f->presence == REQUIRED)
      return fail_attr(r, line, AEV_ERR_MISSING, name_of(el), f->attr,
                       " is missing");
    *field_at(v, f->offset) = default_value(f, v);
    return AEV_OK;
  }
  st = parse_field(r, line, name_of(el), f, (const char *)text, v);
  xmlFree(text);
  return st;
}

static aev_status load_text(const report *r, const xmlNode *el,
                            const text_spec *t, aev_vehicle *v) {
  xmlChar *text = xmlGetNoNsProp(el, BAD_CAST t->attr);
  aev_status st =
      t->parse(r, line_of(el, 0), name_of(el), t->attr, (const char *)text, v);
  if (text) xmlFree(text);
  return st;
}

/* The same rule on a value already in the struct (SI units): NaN fails every
 * comparison, and only limits may be infinite. */
static aev_status check_field(const report *r, const element_spec *s,
                              const field_spec *f, const aev_vehicle *v) {
  double x = field_value(v, f->offset);
  int finite_ok = isfinite(x) || (f->rule == RULE_LIMIT && x == INFINITY);
  if (finite_ok && rule_ok(f->rule, x) &&
      (x == INFINITY || magnitude_ok(f->rule, x / f->to_si)))
    return AEV_OK;
  if (finite_ok && rule_ok(f->rule, x))
    return fail_attr(r, 0, AEV_ERR_RANGE, s->name, f->attr,
                     " = %g: out of physical range: must be %s", x / f->to_si,
                     magnitude_text(f->rule));
  return fail_attr(r, 0, AEV_ERR_RANGE, s->name, f->attr, " = %g: must be %s%s",
                   x / f->to_si, finite_ok ? "" : "finite and ",
                   rule_text(f->rule));
}

/* ---- structure: attributes and child elements ---------------------------- */

static int attr_known(const element_spec *s, const xmlAttr *a) {
  size_t i;
  if (a->ns) return 0;
  for (i = 0; i < s->n_fields; i++)
    if (xmlStrEqual(a->name, BAD_CAST s->fields[i].attr)) return 1;
  for (i = 0; i < s->n_texts; i++)
    if (xmlStrEqual(a->name, BAD_CAST s->texts[i].attr)) return 1;
  for (i = 0; i < s->n_extra; i++)
    if (xmlStrEqual(a->name, BAD_CAST s->extra_attrs[i])) return 1;
  return 0;
}

static aev_status check_attributes(const report *r, const xmlNode *el,
                                   const element_spec *s) {
  const xmlAttr *a;
  char accepted[320] = "";
  size_t i;
  for (a = el->properties; a; a = a->next)
    if (!attr_known(s, a)) break;
  if (!a) return AEV_OK;
  for (i = 0; i < s->n_fields; i++)
    append_name(accepted, sizeof accepted, s->fields[i].attr);
  for (i = 0; i < s->n_texts; i++)
    append_name(accepted, sizeof accepted, s->texts[i].attr);
  for (i = 0; i < s->n_extra; i++)
    append_name(accepted, sizeof accepted, s->extra_attrs[i]);
  return fail(r, line_of(el, 0), AEV_ERR_PARSE,
              "<%s> has unknown attribute '%s%s%s' (accepted: %s)", s->name,
              a->ns && a->ns->prefix ? (const char *)a->ns->prefix : "",
              a->ns && a->ns->prefix ? ":" : "", (const char *)a->name,
              accepted);
}

/* Comments and whitespace are layout; text would be a value the loader
 * ignores, so it is an error like an unknown attribute. */
static aev_status check_non_element(const report *r, const char *parent,
                                    const xmlNode *node, long parent_line) {
  long line = line_of(node, parent_line);
  int len, cut = 0;
  const char *text;
  switch (node->type) {
  case XML_COMMENT_NODE:
  case XML_PI_NODE:
    return AEV_OK;
  case XML_TEXT_NODE:
  case XML_CDATA_SECTION_NODE:
    if (xmlIsBlankNode(node)) return AEV_OK;
    text = trimmed((const char *)node->content, &len);
    while (cut < len && cut < 20 && text[cut] != '\n')
      cut++;
    return fail(r, line, AEV_ERR_PARSE,
                "<%s> contains text '%.*s': values go in attributes", parent,
                cut, text);
  default:
    return fail(r, line, AEV_ERR_PARSE, "<%s> has unexpected content", parent);
  }
}

static aev_status unknown_element(const report *r, const element_spec *s,
                                  const xmlNode *child) {
  char accepted[160] = "";
  size_t i;
  if (s->n_children == 0)
    return fail(r, line_of(child, 0), AEV_ERR_PARSE,
                "<%s> has unknown element <%s> (it takes no child elements)",
                s->name, name_of(child));
  for (i = 0; i < s->n_children; i++)
    append_name(accepted, sizeof accepted, s->children[i].name);
  return fail(r, line_of(child, 0), AEV_ERR_PARSE,
              "<%s> has unknown element <%s> (accepted: %s)", s->name,
              name_of(child), accepted);
}

/* Sorts the child elements into slots[i] by s->children[i]; slots may be
 * NULL when s takes no children (then any child element is an error). */
static aev_status collect_children(const report *r, const xmlNode *el,
                                   const element_spec *s,
                                   const xmlNode **slots) {
  const xmlNode *c;
  size_t i;
  for (c = el->children; c; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) {
      aev_status st = check_non_element(r, s->name, c, line_of(el, 0));
      if (st != AEV_OK) return st;
      continue;
    }
    for (i = 0; i < s->n_children; i++)
      if (xmlStrEqual(c->name, BAD_CAST s->children[i].name)) break;
    if (i == s->n_children) return unknown_element(r, s, c);
    if (slots[i])
      return fail(r, line_of(c, 0), AEV_ERR_PARSE,
                  "<%s> has a second <%s> element (the first is on line %ld)",
                  s->name, name_of(c), line_of(slots[i], 0));
    slots[i] = c;
  }
  for (i = 0; i < s->n_children; i++)
    if (!slots[i] && s->children[i].required)
      return fail(r, line_of(el, 0), AEV_ERR_MISSING,
                  "<%s> has no <%s> element", s->name, s->children[i].name);
  return AEV_OK;
}

/* ---- cross-field checks (shared by the loader and aev_vehicle_validate) -- */

/* Fails unless a < b (strict) or a <= b; values are shown in file units.
 * When aev_vehicle_set has just set one of the two, the message is about
 * that one: "must be below el.b (B)" or "must be above el.a (A)". */
static aev_status check_order(const report *r, long line, const char *el,
                              const char *a_attr, double a, const char *b_attr,
                              double b, int strict, double to_file) {
  if (strict ? a < b : a <= b) return AEV_OK;
  if (is_set_key(r, el, b_attr))
    return fail_attr(r, line, AEV_ERR_RANGE, el, b_attr,
                     " = %g: must be %s %s.%s (%g)", b * to_file,
                     strict ? "above" : "at least", el, a_attr, a * to_file);
  if (is_set_key(r, el, a_attr))
    return fail_attr(r, line, AEV_ERR_RANGE, el, a_attr,
                     " = %g: must be %s %s.%s (%g)", a * to_file,
                     strict ? "below" : "at most", el, b_attr, b * to_file);
  return fail_attr(r, line, AEV_ERR_RANGE, el, a_attr,
                   " = %g: must be %s %s = %g", a * to_file,
                   strict ? "<" : "<=", b_attr, b * to_file);
}

/* Entries of a table axis: within [lo, hi] and strictly increasing. */
static aev_status check_axis(const report *r, long line, const char *el,
                             const char *attr, const double *x, int n, int max,
                             double lo, double hi, double to_file) {
  int i;
  if (n < 2 || n > max)
    return fail_attr(r, line, AEV_ERR_RANGE, el, attr,
                     " has %d entries: 2 to %d needed", n, max);
  for (i = 0; i < n; i++) {
    if (!(x[i] >= lo && x[i] <= hi)) {
      if (isfinite(hi))
        return fail_attr(r, line, AEV_ERR_RANGE, el, attr,
                         " entry %d = %g: must be in [%g, %g]", i + 1,
                         x[i] * to_file, lo * to_file, hi * to_file);
      return fail_attr(r, line, AEV_ERR_RANGE, el, attr,
                       " entry %d = %g: must be >= %g", i + 1, x[i] * to_file,
                       lo * to_file);
    }
    if (i > 0 && !(x[i] > x[i - 1]))
      return fail_attr(r, line, AEV_ERR_RANGE, el, attr,
                       " must be strictly increasing: entry %d = %g follows "
                       "%g",
                       i + 1, x[i] * to_file, x[i - 1] * to_file);
  }
  return AEV_OK;
}

static aev_status check_id(const report *r, long line, const aev_vehicle *v) {
  if (!memchr(v->id, '\0', sizeof v->id))
    return fail_attr(r, line, AEV_ERR_RANGE, "aev-vehicle", "id",
                     " is not terminated within %d characters", AEV_ID_SIZE);
  if (v->id[0] == '\0')
    return fail_attr(r, line, AEV_ERR_RANGE, "aev-vehicle", "id", " is empty");
  return AEV_OK;
}

static aev_status check_motor_losses(const report *r, long line,
                                     const aev_vehicle *v);

static aev_status check_motor(const report *r, long line,
                              const aev_vehicle *v) {
  const aev_motor_params *m = &v->pt.motor;
  aev_status st = check_motor_losses(r, line, v);
  if (st == AEV_OK)
    st = check_order(r, line, "motor", "rated_speed_rpm", m->rated_speed_radps,
                     "max_speed_rpm", m->max_speed_radps, 1,
                     1 / AEV_RADPS_PER_RPM);
  if (st == AEV_OK)
    st = check_order(r, line, "motor", "rated_torque_nm", m->rated_torque_nm,
                     "max_torque_nm", m->max_torque_nm, 0, 1);
  if (st == AEV_OK)
    st = check_order(r, line, "motor", "rated_power_w", m->rated_power_w,
                     "max_power_w", m->max_power_w, 0, 1);
  return st;
}

static aev_status check_map(const report *r, long line, const aev_vehicle *v) {
  const aev_efficiency_map *m = &v->pt.motor.map;
  aev_status st;
  int i, j;
  if (m->n_speed == 0 && m->n_torque == 0) return AEV_OK;
  st = check_axis(r, line, "efficiency_map", "speeds_rpm", m->speed_radps,
                  m->n_speed, AEV_MAP_MAX, 0, INFINITY, 1 / AEV_RADPS_PER_RPM);
  if (st == AEV_OK)
    st = check_axis(r, line, "efficiency_map", "torques_nm", m->torque_nm,
                    m->n_torque, AEV_MAP_MAX, 0, INFINITY, 1);
  for (i = 0; st == AEV_OK && i < m->n_torque; i++)
    for (j = 0; st == AEV_OK && j < m->n_speed; j++)
      if (!rule_ok(RULE_EFFICIENCY, m->eff[i][j]))
        st = fail(r, line, AEV_ERR_RANGE,
                  "<efficiency_map> <row> %d attribute 'efficiency' entry %d "
                  "= %g: must be in (0, 1]",
                  i + 1, j + 1, m->eff[i][j]);
  return st;
}

static aev_status check_battery(const report *r, long line,
                                const aev_vehicle *v) {
  const aev_battery_params *b = &v->pt.battery;
  aev_status st = check_order(r, line, "battery", "soc_min", b->soc_min,
                              "soc_max", b->soc_max, 1, 1);
  if (st == AEV_OK &&
      !(b->soc_initial >= b->soc_min && b->soc_initial <= b->soc_max))
    st = fail_attr(r, line, AEV_ERR_RANGE, "battery", "soc_initial",
                   " = %g: must be within [soc_min, soc_max] = [%g, %g]",
                   b->soc_initial, b->soc_min, b->soc_max);
  /* Starting at the floor, the vehicle could not move at all. */
  if (st == AEV_OK && b->soc_initial == b->soc_min)
    st = fail_attr(r, line, AEV_ERR_RANGE, "battery", "soc_initial",
                   " = %g: must be above soc_min = %g (a vehicle that starts "
                   "at its SoC floor cannot drive)",
                   b->soc_initial, b->soc_min);
  /* 0 means "no limit", so the order only matters when both are set. */
  if (st == AEV_OK && b->min_voltage_v > 0 && b->max_voltage_v > 0)
    st = check_order(r, line, "battery", "min_voltage_v", b->min_voltage_v,
                     "max_voltage_v", b->max_voltage_v, 1, 1);
  return st;
}

static aev_status check_ocv(const report *r, long line, const aev_vehicle *v) {
  const aev_battery_params *b = &v->pt.battery;
  aev_status st;
  int i;
  if (b->n_ocv == 0) return AEV_OK;
  st = check_axis(r, line, "ocv", "soc", b->ocv_soc, b->n_ocv, AEV_OCV_MAX, 0,
                  1, 1);
  for (i = 0; st == AEV_OK && i < b->n_ocv; i++)
    if (!(isfinite(b->ocv_v[i]) && b->ocv_v[i] > 0))
      st = fail_attr(r, line, AEV_ERR_RANGE, "ocv", "voltage_v",
                     " entry %d = %g: must be > 0", i + 1, b->ocv_v[i]);
  /* A cell's open-circuit voltage rises with its charge: a falling entry is
   * a typo or columns out of order. Flat stretches are allowed. */
  for (i = 1; st == AEV_OK && i < b->n_ocv; i++)
    if (b->ocv_v[i] < b->ocv_v[i - 1])
      st = fail_attr(r, line, AEV_ERR_RANGE, "ocv", "voltage_v",
                     " must not decrease as 'soc' increases: entry %d = %g "
                     "follows %g",
                     i + 1, b->ocv_v[i], b->ocv_v[i - 1]);
  return st;
}

/* After the attributes: regen_efficiency or regen_share, exactly one; with
 * regen_share the unused regen_efficiency is left valid (0). */
static aev_status brakes_regen(const report *r, const xmlNode *el,
                               aev_vehicle *v) {
  aev_brake_params *k = &v->pt.brakes;
  long line = line_of(el, 0);
  int has_eff = xmlHasNsProp(el, BAD_CAST "regen_efficiency", NULL) != NULL;
  int has_share = xmlHasNsProp(el, BAD_CAST "regen_share", NULL) != NULL;
  if (has_eff && has_share)
    return fail_attr(r, line, AEV_ERR_RANGE, "brakes", "regen_share",
                     ": not used with regen_efficiency, which sets the regen "
                     "share another way: give one");
  if (!has_eff && !has_share)
    return fail_attr(r, line, AEV_ERR_MISSING, "brakes", "regen_efficiency",
                     " is missing (or give regen_share)");
  if (has_share && !(k->regen_share > 0.0))
    return fail_attr(r, line, AEV_ERR_RANGE, "brakes", "regen_share",
                     " = %g: must be in (0, 1]", k->regen_share);
  if (has_share) k->regen_efficiency = 0.0;
  return AEV_OK;
}

static aev_status check_brakes(const report *r, long line,
                               const aev_vehicle *v) {
  const aev_brake_params *k = &v->pt.brakes;
  if (k->regen_enabled != 0 && k->regen_enabled != 1)
    return fail_attr(r, line, AEV_ERR_RANGE, "brakes", "regen",
                     " = %d: must be 0 or 1", k->regen_enabled);
  return check_order(r, line, "brakes", "regen_fade_low_mps",
                     k->regen_fade_low_mps, "regen_fade_high_mps",
                     k->regen_fade_high_mps, 0, 1);
}

/* ---- values that are not plain numbers ----------------------------------- */

static aev_status load_id(const report *r, const xmlNode *el, aev_vehicle *v) {
  long line = line_of(el, 0);
  xmlChar *id = xmlGetNoNsProp(el, BAD_CAST "id");
  aev_status st = AEV_OK;
  size_t n;
  if (!id)
    return fail_attr(r, line, AEV_ERR_MISSING, "aev-vehicle", "id",
                     " is missing");
  n = strlen((const char *)id);
  if (n == 0)
    st = fail_attr(r, line, AEV_ERR_RANGE, "aev-vehicle", "id", " is empty");
  else if (n >= AEV_ID_SIZE)
    st = fail_attr(r, line, AEV_ERR_RANGE, "aev-vehicle", "id",
                   " is %zu characters long: at most %d allowed", n,
                   AEV_ID_SIZE - 1);
  else
    memcpy(v->id, id, n + 1);
  xmlFree(id);
  return st;
}

/* <brakes regen>: a boolean, true when absent. */
static aev_status parse_regen(const report *r, long line, const char *el,
                              const char *attr, const char *text,
                              aev_vehicle *v) {
  int len;
  const char *shown;
  if (!text) {
    v->pt.brakes.regen_enabled = 1;
    return AEV_OK;
  }
  if (parse_bool(text, &v->pt.brakes.regen_enabled)) return AEV_OK;
  shown = trimmed(text, &len);
  return fail_attr(r, line, AEV_ERR_PARSE, el, attr,
                   ": expected true, false, 1 or 0, got '%.*s'", len, shown);
}

static const char *const ROW_ATTRS[] = {"efficiency"};
static const element_spec ROW_SPEC = {
    .name = "row", .extra_attrs = ROW_ATTRS, .n_extra = COUNT_OF(ROW_ATTRS)};

/* One <row> per torque, in order, one value per speed; counted here
 * because only here are the rows' own line numbers known. */
static aev_status load_rows(const report *r, const xmlNode *el,
                            const char *what, const char *attr,
                            const element_spec *row_spec, range_rule rule,
                            double (*rows)[AEV_MAP_MAX], int n_speed,
                            int n_torque) {
  const xmlNode *c;
  int n_rows = 0, n = 0;
  aev_status st = AEV_OK;
  long line = line_of(el, 0);
  for (c = el->children; c && st == AEV_OK; c = c->next) {
    if (c->type != XML_ELEMENT_NODE) {
      st = check_non_element(r, what, c, line);
      continue;
    }
    if (!xmlStrEqual(c->name, BAD_CAST "row"))
      return fail(r, line_of(c, 0), AEV_ERR_PARSE,
                  "<%s> has unknown element <%s> (accepted: row)", what,
                  name_of(c));
    if (n_rows == n_torque)
      return fail(r, line_of(c, 0), AEV_ERR_RANGE,
                  "<%s> has more <row> elements than "
                  "'torques_nm' has entries (%d)",
                  what, n_torque);
    st = check_attributes(r, c, row_spec);
    /* A row holds its values in its attribute only: text or an element in
     * it is refused as in any other element. row_spec has no children, so
     * no slot is ever filled. */
    if (st == AEV_OK) st = collect_children(r, c, row_spec, NULL);
    if (st == AEV_OK)
      st = load_list(r, c, attr, rule, rows[n_rows], AEV_MAP_MAX, &n);
    if (st == AEV_OK && n != n_speed)
      st = fail_attr(r, line_of(c, 0), AEV_ERR_RANGE, "row", attr,
                     " has %d entries, expected %d (one per entry of "
                     "'speeds_rpm')",
                     n, n_speed);
    n_rows++;
  }
  if (st == AEV_OK && n_rows != n_torque)
    st = fail(r, line, AEV_ERR_RANGE,
              "<%s> has %d <row> elements, expected %d (one per "
              "entry of 'torques_nm')",
              what, n_rows, n_torque);
  return st;
}

/* The map replaces <motor efficiency>, which would be read and never used:
 * refused, as with <loss_model> and <loss_map>. */
static aev_status load_map(const report *r, const xmlNode *el, aev_vehicle *v) {
  aev_motor_params *mo = &v->pt.motor;
  aev_efficiency_map *m = &mo->map;
  long line = line_of(el, 0);
  int i;
  if (isfinite(mo->efficiency))
    return fail_attr(r, el->parent ? line_of(el->parent, line) : line,
                     AEV_ERR_RANGE, "motor", "efficiency",
                     ": not used with <efficiency_map>: remove one");
  aev_status st = load_list(r, el, "speeds_rpm", RULE_NONNEG, m->speed_radps,
                            AEV_MAP_MAX, &m->n_speed);
  if (st != AEV_OK) return st;
  for (i = 0; i < m->n_speed; i++)
    m->speed_radps[i] *= AEV_RADPS_PER_RPM;
  st = load_list(r, el, "torques_nm", RULE_NONNEG, m->torque_nm, AEV_MAP_MAX,
                 &m->n_torque);
  if (st != AEV_OK) return st;
  st = load_rows(r, el, "efficiency_map", "efficiency", &ROW_SPEC,
                 RULE_EFFICIENCY, m->eff, m->n_speed, m->n_torque);
  if (st == AEV_OK) mo->efficiency = 1.0; /* unused, kept valid */
  return st;
}

static const char *const LOSS_ROW_ATTRS[] = {"loss_w"};
static const element_spec LOSS_ROW_SPEC = {.name = "row",
                                           .extra_attrs = LOSS_ROW_ATTRS,
                                           .n_extra = COUNT_OF(LOSS_ROW_ATTRS)};

/* A torque axis that may run negative (generating): entries any finite
 * number, strictly increasing. */
static aev_status load_loss_map(const report *r, const xmlNode *el,
                                aev_vehicle *v) {
  aev_motor_params *mo = &v->pt.motor;
  aev_loss_map *m = &mo->loss_map;
  long line = line_of(el, 0);
  long motor_line = el->parent ? line_of(el->parent, line) : line;
  if (mo->map.n_speed || mo->map.n_torque || mo->losses.enabled)
    return fail(r, line, AEV_ERR_RANGE,
                "<loss_map> and <%s> both describe the motor's losses: give "
                "one",
                mo->losses.enabled ? "loss_model" : "efficiency_map");
  if (isfinite(mo->efficiency))
    return fail_attr(r, motor_line, AEV_ERR_RANGE, "motor", "efficiency",
                     ": not used with <loss_map>: remove one");
  aev_status st = load_list(r, el, "speeds_rpm", RULE_NONNEG, m->speed_radps,
                            AEV_MAP_MAX, &m->n_speed);
  if (st != AEV_OK) return st;
  for (int i = 0; i < m->n_speed; i++)
    m->speed_radps[i] *= AEV_RADPS_PER_RPM;
  st = load_list(r, el, "torques_nm", RULE_FINITE, m->torque_nm, AEV_MAP_MAX,
                 &m->n_torque);
  if (st == AEV_OK)
    st =
        check_axis(r, line, "loss_map", "speeds_rpm", m->speed_radps,
                   m->n_speed, AEV_MAP_MAX, 0, INFINITY, 1 / AEV_RADPS_PER_RPM);
  if (st == AEV_OK)
    st = check_axis(r, line, "loss_map", "torques_nm", m->torque_nm,
                    m->n_torque, AEV_MAP_MAX, -INFINITY, INFINITY, 1);
  if (st == AEV_OK)
    st = load_rows(r, el, "loss_map", "loss_w", &LOSS_ROW_SPEC, RULE_NONNEG,
                   m->loss_w, m->n_speed, m->n_torque);
  if (st == AEV_OK) mo->efficiency = 1.0; /* unused, kept valid */
  return st;
}

static aev_status load_ocv(const report *r, const xmlNode *el, aev_vehicle *v) {
  aev_battery_params *b = &v->pt.battery;
  int n_soc, n_v;
  aev_status st =
      load_list(r, el, "soc", RULE_FRACTION, b->ocv_soc, AEV_OCV_MAX, &n_soc);
  if (st == AEV_OK)
    st = load_list(r, el, "voltage_v", RULE_POSITIVE, b->ocv_v, AEV_OCV_MAX,
                   &n_v);
  if (st == AEV_OK && n_soc != n_v)
    st = fail(r, line_of(el, 0), AEV_ERR_RANGE,
              "<ocv> attributes 'soc' and 'voltage_v' have %d and %d "
              "entries: they must have the same number",
              n_soc, n_v);
  if (st == AEV_OK) b->n_ocv = n_soc;
  return st;
}

/* ---- the format, as tables ----------------------------------------------- */

#define AT(member) offsetof(aev_vehicle, member)
/* Required attribute; def is used only when its (optional) element is
 * absent. */
#define REQ(attr, member, rule, def)                                           \
  { attr, AT(member), rule, 1.0, REQUIRED, def, 0 }
#define OPT(attr, member, rule, def)                                           \
  { attr, AT(member), rule, 1.0, OPTIONAL, def, 0 }
#define RPM(attr, member)                                                      \
  { attr, AT(member), RULE_POSITIVE, AEV_RADPS_PER_RPM, REQUIRED, 0.0, 0 }
#define SAME(attr, member, rule, other)                                        \
  { attr, AT(member), rule, 1.0, SAME_AS, 0.0, AT(other) }

/* The mass and the eq. (9)-(10) coefficients are required unless
 * <road_load> gives coast-down coefficients (and, in its US form, the
 * equivalent test weight): they default to NaN here, and check_body says
 * which is missing or given twice. */
static const field_spec BODY_FIELDS[] = {
    OPT("mass_kg", pt.body.mass_kg, RULE_POSITIVE, NAN),
    REQ("wheel_radius_m", pt.body.wheel_radius_m, RULE_POSITIVE, 0),
    OPT("frontal_area_m2", pt.body.frontal_area_m2, RULE_POSITIVE, NAN),
    OPT("drag_coefficient", pt.body.drag_coefficient, RULE_NONNEG, NAN),
    OPT("rolling_f0", pt.body.rolling_f0, RULE_NONNEG, NAN),
    OPT("rolling_f1", pt.body.rolling_f1, RULE_NONNEG, NAN),
    OPT("rolling_f4", pt.body.rolling_f4, RULE_NONNEG, NAN),
    OPT("air_density_kg_m3", pt.body.air_density_kg_m3, RULE_POSITIVE, NAN),
    OPT("rotating_mass_factor", pt.body.rotating_mass_factor, RULE_FACTOR, 1),
    OPT("gravity_mps2", pt.body.gravity_mps2, RULE_POSITIVE, AEV_GRAVITY_MPS2),
};

static const field_spec TRANSMISSION_FIELDS[] = {
    REQ("gear_ratio", pt.transmission.gear_ratio, RULE_POSITIVE, 0),
    REQ("efficiency", pt.transmission.efficiency, RULE_EFFICIENCY, 0),
};

/* max_* come before regen_*: the regen limits default to them. */
static const field_spec MOTOR_FIELDS[] = {
    REQ("max_torque_nm", pt.motor.max_torque_nm, RULE_POSITIVE, 0),
    REQ("rated_torque_nm", pt.motor.rated_torque_nm, RULE_POSITIVE, 0),
    REQ("max_power_w", pt.motor.max_power_w, RULE_POSITIVE, 0),
    REQ("rated_power_w", pt.motor.rated_power_w, RULE_POSITIVE, 0),
    RPM("rated_speed_rpm", pt.motor.rated_speed_radps),
    RPM("max_speed_rpm", pt.motor.max_speed_radps),
    OPT("efficiency", pt.motor.efficiency, RULE_EFFICIENCY, NAN),
    SAME("regen_max_torque_nm", pt.motor.regen_max_torque_nm, RULE_POSITIVE,
         pt.motor.max_torque_nm),
    SAME("regen_max_power_w", pt.motor.regen_max_power_w, RULE_POSITIVE,
         pt.motor.max_power_w),
};

static const field_spec BATTERY_FIELDS[] = {
    REQ("capacity_ah", pt.battery.capacity_ah, RULE_POSITIVE, 0),
    REQ("nominal_voltage_v", pt.battery.nominal_voltage_v, RULE_POSITIVE, 0),
    REQ("internal_resistance_ohm", pt.battery.internal_resistance_ohm,
        RULE_NONNEG, 0),
    REQ("soc_initial", pt.battery.soc_initial, RULE_FRACTION, 0),
    REQ("soc_min", pt.battery.soc_min, RULE_FRACTION, 0),
    OPT("soc_max", pt.battery.soc_max, RULE_FRACTION, 1),
    OPT("coulombic_efficiency", pt.battery.coulombic_efficiency,
        RULE_EFFICIENCY, 1),
    OPT("max_discharge_current_a", pt.battery.max_discharge_current_a,
        RULE_LIMIT, INFINITY),
    OPT("max_charge_current_a", pt.battery.max_charge_current_a, RULE_LIMIT,
        INFINITY),
    OPT("min_voltage_v", pt.battery.min_voltage_v, RULE_NONNEG, 0),
    OPT("max_voltage_v", pt.battery.max_voltage_v, RULE_NONNEG, 0),
};

static const field_spec BRAKE_FIELDS[] = {
    REQ("max_friction_force_n", pt.brakes.max_friction_force_n, RULE_NONNEG, 0),
    /* one of the two; brakes_regen says which is missing or given twice */
    OPT("regen_efficiency", pt.brakes.regen_efficiency, RULE_FRACTION, NAN),
    OPT("regen_share", pt.brakes.regen_share, RULE_FRACTION, 0),
    OPT("regen_fade_low_mps", pt.brakes.regen_fade_low_mps, RULE_NONNEG, 0),
    OPT("regen_fade_high_mps", pt.brakes.regen_fade_high_mps, RULE_NONNEG, 0),
    OPT("full_pedal_decel_mps2", pt.brakes.full_pedal_decel_mps2, RULE_POSITIVE,
        3),
};

static const field_spec AUX_FIELDS[] = {
    REQ("power_w", pt.auxiliary_power_w, RULE_NONNEG, 0),
};

static const field_spec CHARGER_FIELDS[] = {
    REQ("efficiency", charger_efficiency, RULE_EFFICIENCY, 1.0),
};

static const field_spec DRIVER_FIELDS[] = {
    REQ("kp_per_mps", driver.kp_per_mps, RULE_NONNEG, 1.0),
    REQ("ki_per_m", driver.ki_per_m, RULE_NONNEG, 0.1),
    OPT("ff_pedal_per_mps2", driver.ff_pedal_per_mps2, RULE_NONNEG, 0),
};

static const char *const MAP_ATTRS[] = {"speeds_rpm", "torques_nm"};
static const char *const OCV_ATTRS[] = {"soc", "voltage_v"};
static const element_spec OCV_SPEC = {.name = "ocv",
                                      .extra_attrs = OCV_ATTRS,
                                      .n_extra = COUNT_OF(OCV_ATTRS),
                                      .load_extra = load_ocv,
                                      .check = check_ocv};

static const text_spec BRAKE_TEXTS[] = {{"regen", parse_regen}};

/* ---- <road_load> and <loss_model>: alternatives to other attributes ---- */

/* An optional number attribute of el into *out (unchanged when absent);
 * *given says whether it was there. */
static aev_status opt_number(const report *r, const xmlNode *el,
                             const char *attr, range_rule rule, double to_si,
                             double *out, int *given) {
  xmlChar *text = xmlGetNoNsProp(el, BAD_CAST attr);
  *given = text != NULL;
  if (!text) return AEV_OK;
  double x;
  aev_status st = parse_value(r, line_of(el, 0), name_of(el), attr,
                              (const char *)text, rule, &x);
  if (st == AEV_OK) *out = x * to_si;
  xmlFree(text);
  return st;
}

static const char *const ROAD_LOAD_ATTRS[] = {
    "a_n",           "b_n_per_mps",    "c_n_per_mps2", "a_lbf",
    "b_lbf_per_mph", "c_lbf_per_mph2", "etw_lb"};

/* Either the SI form (a_n, b_n_per_mps, c_n_per_mps2) or the US one
 * (a_lbf, b_lbf_per_mph, c_lbf_per_mph2, optional etw_lb), complete. */
static aev_status load_road_load(const report *r, const xmlNode *el,
                                 aev_vehicle *v) {
  aev_body_params *b = &v->pt.body;
  const double si[3] = {1.0, 1.0, 1.0};
  const double us[3] = {AEV_N_PER_LBF, AEV_N_PER_LBF / AEV_MPS_PER_MPH,
                        AEV_N_PER_LBF / (AEV_MPS_PER_MPH * AEV_MPS_PER_MPH)};
  const range_rule rules[3] = {RULE_NONNEG, RULE_FINITE, RULE_NONNEG};
  double *dst[3] = {&b->coast_a_n, &b->coast_b_n_per_mps,
                    &b->coast_c_n_per_mps2};
  int given_si[3], given_us[3], n_si = 0, n_us = 0, etw;
  aev_status st = AEV_OK;
  long line = line_of(el, 0);
  for (int i = 0; st == AEV_OK && i < 3; i++) {
    st = opt_number(r, el, ROAD_LOAD_ATTRS[i], rules[i], si[i], dst[i],
                    &given_si[i]);
    n_si += given_si[i];
  }
  for (int i = 0; st == AEV_OK && i < 3; i++) {
    double x = 0.0;
    st = opt_number(r, el, ROAD_LOAD_ATTRS[3 + i], rules[i], us[i], &x,
                    &given_us[i]);
    if (given_us[i]) *dst[i] = x;
    n_us += given_us[i];
  }
  if (st != AEV_OK) return st;
  if (n_si && n_us)
    return fail(r, line, AEV_ERR_RANGE,
                "<road_load> mixes the SI attributes (a_n, b_n_per_mps, "
                "c_n_per_mps2) and the US ones (a_lbf, b_lbf_per_mph, "
                "c_lbf_per_mph2): give one form");
  /* etw_lb goes with the US form: alone it says which form was meant. */
  xmlChar *etw_text = xmlGetNoNsProp(el, BAD_CAST "etw_lb");
  int us_form = n_us || (!n_si && etw_text);
  if (etw_text) xmlFree(etw_text);
  const int *given = us_form ? given_us : given_si;
  const char *const *names = us_form ? ROAD_LOAD_ATTRS + 3 : ROAD_LOAD_ATTRS;
  for (int i = 0; i < 3; i++)
    if (!given[i])
      return fail_attr(r, line, AEV_ERR_MISSING, "road_load", names[i],
                       " is missing");
  double mass = NAN;
  st = opt_number(r, el, "etw_lb", RULE_POSITIVE, AEV_KG_PER_LB, &mass, &etw);
  if (st != AEV_OK) return st;
  if (etw && n_si)
    return fail_attr(r, line, AEV_ERR_RANGE, "road_load", "etw_lb",
                     ": goes with the US form; with a_n, b_n_per_mps and "
                     "c_n_per_mps2 give <body mass_kg>");
  if (etw) {
    if (isfinite(b->mass_kg))
      return fail_attr(r, line, AEV_ERR_RANGE, "road_load", "etw_lb",
                       ": the mass is given twice (<body mass_kg> too)");
    b->mass_kg = mass;
  }
  /* The coast-down replaces eq. (9)-(10): none of their coefficients may
   * be given too (named at the <body> line, where they are). */
  const char *const eq[] = {"frontal_area_m2", "drag_coefficient",
                            "rolling_f0",      "rolling_f1",
                            "rolling_f4",      "air_density_kg_m3"};
  const double vals[] = {b->frontal_area_m2, b->drag_coefficient,
                         b->rolling_f0,      b->rolling_f1,
                         b->rolling_f4,      b->air_density_kg_m3};
  long body_line = el->parent ? line_of(el->parent, line) : line;
  for (int i = 0; i < 6; i++)
    if (isfinite(vals[i]))
      return fail_attr(r, body_line, AEV_ERR_RANGE, "body", eq[i],
                       ": not used with <road_load>, which replaces the "
                       "rolling and aerodynamic terms: remove one");
  b->frontal_area_m2 = 1.0; /* unused, kept valid */
  b->drag_coefficient = 0.0;
  b->rolling_f0 = b->rolling_f1 = b->rolling_f4 = 0.0;
  b->air_density_kg_m3 = 1.2255;
  b->coastdown = 1;
  return AEV_OK;
}

/* Runs before the children: without a <road_load> child, eq. (9)-(10)'s
 * optional coefficients take their defaults (with one, load_road_load
 * checks that none was given). */
static aev_status body_defaults(const report *r, const xmlNode *el,
                                aev_vehicle *v) {
  aev_body_params *b = &v->pt.body;
  (void)r;
  for (const xmlNode *c = el->children; c; c = c->next)
    if (c->type == XML_ELEMENT_NODE &&
        xmlStrEqual(c->name, BAD_CAST "road_load"))
      return AEV_OK;
  if (isnan(b->rolling_f1)) b->rolling_f1 = 0.0;
  if (isnan(b->rolling_f4)) b->rolling_f4 = 0.0;
  if (isnan(b->air_density_kg_m3)) b->air_density_kg_m3 = 1.2255;
  return AEV_OK;
}

static aev_status check_body(const report *r, long line, const aev_vehicle *v) {
  const aev_body_params *b = &v->pt.body;
  /* A coast-down set in code (aev_vehicle_validate) gets the file's rules. */
  if (b->coastdown) {
    const char *const names[] = {"a_n", "b_n_per_mps", "c_n_per_mps2"};
    const double vals[] = {b->coast_a_n, b->coast_b_n_per_mps,
                           b->coast_c_n_per_mps2};
    for (int i = 0; i < 3; i++)
      if (!isfinite(vals[i]) || (i != 1 && vals[i] < 0.0))
        return fail_attr(r, line, AEV_ERR_RANGE, "road_load", names[i],
                         " = %g: must be %s", vals[i],
                         i == 1 ? "finite" : "finite and >= 0");
  }
  if (!isfinite(b->mass_kg))
    return fail_attr(r, line, AEV_ERR_MISSING, "body", "mass_kg",
                     " is missing (or give <road_load etw_lb>)");
  const char *const eq[] = {"frontal_area_m2", "drag_coefficient",
                            "rolling_f0"};
  const double vals[] = {b->frontal_area_m2, b->drag_coefficient,
                         b->rolling_f0};
  for (int i = 0; !b->coastdown && i < 3; i++)
    if (!isfinite(vals[i]))
      return fail_attr(r, line, AEV_ERR_MISSING, "body", eq[i],
                       " is missing (or give <road_load> coast-down "
                       "coefficients instead)");
  return AEV_OK;
}

static const char *const LOSS_ATTRS[] = {"generic",
                                         "scale",
                                         "fixed_w",
                                         "copper_w_per_nm2",
                                         "iron_w_per_radps_k",
                                         "iron_exponent",
                                         "drive_units",
                                         "reference_power_w"};

/* generic="true" with an optional scale (default 1) and reference_power_w
 * (default: none, the losses scale with the envelope), or the coefficients
 * (fixed_w, copper_w_per_nm2, iron_w_per_radps_k, optional iron_exponent,
 * default 1.5); drive_units 1 (default) or 2 either way. */
static aev_status load_losses(const report *r, const xmlNode *el,
                              aev_vehicle *v) {
  aev_motor_params *m = &v->pt.motor;
  aev_motor_losses *l = &m->losses;
  long line = line_of(el, 0);
  int generic = 0, given, n = 0, g[4];
  xmlChar *text = xmlGetNoNsProp(el, BAD_CAST "generic");
  if (text) {
    int ok = parse_bool((const char *)text, &generic);
    int len;
    const char *shown = trimmed((const char *)text, &len);
    aev_status bad =
        ok ? AEV_OK
           : fail_attr(r, line, AEV_ERR_PARSE, "loss_model", "generic",
                       ": expected true, false, 1 or 0, got '%.*s'", len,
                       shown);
    xmlFree(text);
    if (bad != AEV_OK) return bad;
  }
  double scale = 1.0;
  aev_status st =
      opt_number(r, el, "scale", RULE_POSITIVE, 1.0, &scale, &given);
  double *dst[4] = {&l->fixed_w, &l->copper_w_per_nm2, &l->iron_w_per_radps_k,
                    &l->iron_exponent};
  l->iron_exponent = 1.5;
  for (int i = 0; st == AEV_OK && i < 4; i++) {
    st = opt_number(r, el, LOSS_ATTRS[2 + i],
                    i == 3 ? RULE_POSITIVE : RULE_NONNEG, 1.0, dst[i], &g[i]);
    n += i < 3 && g[i];
  }
  if (st != AEV_OK) return st;
  for (int i = 0; generic && i < 4; i++)
    if (g[i])
      return fail_attr(r, line, AEV_ERR_RANGE, "loss_model", LOSS_ATTRS[2 + i],
                       ": not used with generic=\"true\", which makes the "
                       "coefficients from the motor's envelope (it takes "
                       "scale and reference_power_w only)");
  if (!generic && given)
    return fail_attr(r, line, AEV_ERR_RANGE, "loss_model", "scale",
                     ": goes with generic=\"true\"");
  if (!generic && n < 3)
    for (int i = 0; i < 3; i++)
      if (!g[i])
        return fail_attr(r, line, AEV_ERR_MISSING, "loss_model",
                         LOSS_ATTRS[2 + i],
                         " is missing (or give generic=\"true\")");
  /* Before the efficiency: a map, loaded first, has set it (unused). */
  if (m->map.n_speed || m->map.n_torque)
    return fail(r, line, AEV_ERR_RANGE,
                "<loss_model> and <efficiency_map> both describe the motor's "
                "losses: give one");
  if (isfinite(m->efficiency))
    return fail_attr(r, el->parent ? line_of(el->parent, line) : line,
                     AEV_ERR_RANGE, "motor", "efficiency",
                     ": not used with <loss_model>: remove one");
  /* drive_units: 1 (default) or 2, a unit on each axle */
  double units = 1.0;
  int units_given;
  st = opt_number(r, el, "drive_units", RULE_POSITIVE, 1.0, &units,
                  &units_given);
  if (st != AEV_OK) return st;
  if (units != 1.0 && units != 2.0)
    return fail_attr(r, line, AEV_ERR_RANGE, "loss_model", "drive_units",
                     " = %g: must be 1 or 2", units);
  /* reference_power_w: a reference machine per unit (generic only) */
  double ref = 0.0;
  int ref_given;
  st = opt_number(r, el, "reference_power_w", RULE_POSITIVE, 1.0, &ref,
                  &ref_given);
  if (st != AEV_OK) return st;
  if (!generic && ref_given)
    return fail_attr(r, line, AEV_ERR_RANGE, "loss_model", "reference_power_w",
                     ": goes with generic=\"true\"");
  if (generic)
    aev_motor_losses_generic(m->max_torque_nm, m->max_power_w, scale, ref,
                             (int)units, l);
  l->units = (int)units;
  l->enabled = 1;
  m->efficiency = 1.0; /* unused, kept valid */
  return AEV_OK;
}

static aev_status check_motor_losses(const report *r, long line,
                                     const aev_vehicle *v) {
  const aev_motor_losses *l = &v->pt.motor.losses;
  if (l->enabled) {
    const char *const names[] = {"fixed_w", "copper_w_per_nm2",
                                 "iron_w_per_radps_k", "iron_exponent"};
    const double vals[] = {l->fixed_w, l->copper_w_per_nm2,
                           l->iron_w_per_radps_k, l->iron_exponent};
    for (int i = 0; i < 4; i++)
      if (!isfinite(vals[i]) || vals[i] < 0.0 || (i == 3 && vals[i] == 0.0))
        return fail_attr(r, line, AEV_ERR_RANGE, "loss_model", names[i],
                         " = %g: must be finite and %s", vals[i],
                         i == 3 ? "> 0" : ">= 0");
    if (l->units < 0 || l->units > 2)
      return fail_attr(r, line, AEV_ERR_RANGE, "loss_model", "drive_units",
                       " = %d: must be 1 or 2", l->units);
  }
  if (!v->pt.motor.losses.enabled && v->pt.motor.loss_map.n_torque == 0 &&
      v->pt.motor.map.n_torque == 0 && !isfinite(v->pt.motor.efficiency))
    return fail_attr(r, line, AEV_ERR_MISSING, "motor", "efficiency",
                     " is missing (or give <efficiency_map>, <loss_model> or "
                     "<loss_map>)");
  return AEV_OK;
}

static const element_spec BODY_CHILDREN[] = {
    {.name = "road_load",
     .extra_attrs = ROAD_LOAD_ATTRS,
     .n_extra = COUNT_OF(ROAD_LOAD_ATTRS),
     .load_extra = load_road_load},
};

static const element_spec MOTOR_CHILDREN[] = {
    {.name = "efficiency_map",
     .extra_attrs = MAP_ATTRS,
     .n_extra = COUNT_OF(MAP_ATTRS),
     .own_children = 1,
     .load_extra = load_map,
     .check = check_map},
    {.name = "loss_model",
     .extra_attrs = LOSS_ATTRS,
     .n_extra = COUNT_OF(LOSS_ATTRS),
     .load_extra = load_losses},
    {.name = "loss_map",
     .extra_attrs = MAP_ATTRS,
     .n_extra = COUNT_OF(MAP_ATTRS),
     .own_children = 1,
     .load_extra = load_loss_map},
};

#define FIELDS(table) .fields = table, .n_fields = COUNT_OF(table)
static const element_spec VEHICLE_CHILDREN[] = {
    {.name = "body",
     .required = 1,
     FIELDS(BODY_FIELDS),
     .children = BODY_CHILDREN,
     .n_children = COUNT_OF(BODY_CHILDREN),
     .load_extra = body_defaults,
     .check = check_body},
    {.name = "transmission", .required = 1, FIELDS(TRANSMISSION_FIELDS)},
    {.name = "motor",
     .required = 1,
     FIELDS(MOTOR_FIELDS),
     .children = MOTOR_CHILDREN,
     .n_children = COUNT_OF(MOTOR_CHILDREN),
     .check = check_motor},
    {.name = "battery",
     .required = 1,
     FIELDS(BATTERY_FIELDS),
     .children = &OCV_SPEC,
     .n_children = 1,
     .check = check_battery},
    {.name = "brakes",
     .required = 1,
     FIELDS(BRAKE_FIELDS),
     .texts = BRAKE_TEXTS,
     .n_texts = COUNT_OF(BRAKE_TEXTS),
     .load_extra = brakes_regen,
     .check = check_brakes},
    {.name = "auxiliary", FIELDS(AUX_FIELDS)},
    {.name = "charger", FIELDS(CHARGER_FIELDS)},
    {.name = "driver", FIELDS(DRIVER_FIELDS)},
};
_Static_assert(COUNT_OF(VEHICLE_CHILDREN) <= MAX_CHILDREN,
               "MAX_CHILDREN too small");

static const char *const ROOT_ATTRS[] = {"id"};
static const element_spec ROOT_SPEC = {.name = "aev-vehicle",
                                       .required = 1,
                                       .extra_attrs = ROOT_ATTRS,
                                       .n_extra = COUNT_OF(ROOT_ATTRS),
                                       .children = VEHICLE_CHILDREN,
                                       .n_children = COUNT_OF(VEHICLE_CHILDREN),
                                       .load_extra = load_id,
                                       .check = check_id};

/* ---- walking the tables -------------------------------------------------- */

static void apply_defaults(const report *r, const element_spec *s,
                           aev_vehicle *v) {
  size_t i;
  for (i = 0; i < s->n_fields; i++)
    *field_at(v, s->fields[i].offset) = default_value(&s->fields[i], v);
  for (i = 0; i < s->n_texts; i++) /* cannot fail without text */
    (void)s->texts[i].parse(r, 0, s->name, s->texts[i].attr, NULL, v);
  for (i = 0; i < s->n_children; i++)
    apply_defaults(r, &s->children[i], v);
}

/* el == NULL: an absent optional element, which leaves its defaults. */
static aev_status load_element(const report *r, const xmlNode *el,
                               const element_spec *s, aev_vehicle *v) {
  const xmlNode *slots[MAX_CHILDREN] = {NULL};
  aev_status st;
  size_t i;
  if (!el) {
    apply_defaults(r, s, v);
    return AEV_OK;
  }
  st = check_attributes(r, el, s);
  if (st == AEV_OK && !s->own_children) st = collect_children(r, el, s, slots);
  for (i = 0; st == AEV_OK && i < s->n_fields; i++)
    st = load_field(r, el, &s->fields[i], v);
  for (i = 0; st == AEV_OK && i < s->n_texts; i++)
    st = load_text(r, el, &s->texts[i], v);
  if (st == AEV_OK && s->load_extra) st = s->load_extra(r, el, v);
  for (i = 0; st == AEV_OK && i < s->n_children; i++)
    st = load_element(r, slots[i], &s->children[i], v);
  if (st == AEV_OK && s->check) st = s->check(r, line_of(el, 0), v);
  return st;
}

static aev_status validate_element(const report *r, const element_spec *s,
                                   const aev_vehicle *v) {
  aev_status st = AEV_OK;
  size_t i;
  for (i = 0; st == AEV_OK && i < s->n_fields; i++)
    st = check_field(r, s, &s->fields[i], v);
  for (i = 0; st == AEV_OK && i < s->n_children; i++)
    st = validate_element(r, &s->children[i], v);
  if (st == AEV_OK && s->check) st = s->check(r, 0, v);
  return st;
}

/* ---- documents, files and the public functions --------------------------- */

static aev_status load_document(const report *r, const xmlDoc *doc,
                                aev_vehicle *v) {
  const xmlNode *root = xmlDocGetRootElement(doc);
  aev_status st;
  if (!root) return fail(r, 0, AEV_ERR_PARSE, "the document has no element");
  if (!xmlStrEqual(root->name, BAD_CAST ROOT_SPEC.name))
    return fail(r, line_of(root, 0), AEV_ERR_PARSE,
                "root element is <%s>, expected <%s>", name_of(root),
                ROOT_SPEC.name);
  memset(v, 0, sizeof *v);
  st = load_element(r, root, &ROOT_SPEC, v);
  /* Every check already ran with line numbers; this keeps the loader from
   * ever returning a vehicle that aev_vehicle_validate would reject. */
  if (st == AEV_OK) st = validate_element(r, &ROOT_SPEC, v);
  return st;
}

/* What a parse keeps in its context's _private: whether start_element may
 * record lines (for this context only), and the first fatal error. */
typedef struct {
  const xmlParserCtxt *ctxt;
  int track_lines;
  int error_set;
  long error_line;
  char error[256];
} parse_state;

static aev_status xml_error(const report *r, xmlParserCtxt *ctxt) {
  const xmlError *e = xmlCtxtGetLastError(ctxt);
  const parse_state *ps = ctxt->_private;
  size_t n;
  if (ps && ps->error_set)
    return fail(r, ps->error_line, AEV_ERR_PARSE, "XML error: %s", ps->error);
  if (!e || !e->message)
    return fail(r, 0, AEV_ERR_PARSE, "XML error: the document was rejected");
  n = strlen(e->message);
  while (n > 0 && isspace((unsigned char)e->message[n - 1]))
    n--;
  return fail(r, e->line, AEV_ERR_PARSE, "XML error: %.*s", (int)n, e->message);
}

/* libxml2 keeps only its last error, and after a fatal one it reads on and
 * usually ends with "Premature end of data" or "attributes construct error",
 * far from the real mistake. This per-context handler (no global state)
 * keeps the first fatal error and stops the parser there. */
#if LIBXML_VERSION >= 21200
typedef const xmlError *xml_error_arg;
#else
typedef xmlError *xml_error_arg;
#endif
static void stop_at_fatal_error(void *ctx, xml_error_arg e) {
  xmlParserCtxt *ctxt = ctx;
  parse_state *ps = ctxt->_private;
  size_t n;
  if (!e || e->level != XML_ERR_FATAL) return;
  /* Entity content is parsed in a context of its own, sharing _private.
   * Stopping that one would let the document's parser expand the entity
   * again at every reference, exponentially for nested ones (a "billion
   * laughs": minutes for 400 bytes); left alone, libxml2 detects the loop
   * and halts the document's parser, whose error is then the first. */
  if (!ps || ps->ctxt != ctxt) return;
  if (!ps->error_set && e->message) {
    ps->error_set = 1;
    ps->error_line = e->line;
    snprintf(ps->error, sizeof ps->error, "%s", e->message);
    n = strlen(ps->error);
    while (n > 0 && isspace((unsigned char)ps->error[n - 1]))
      ps->error[--n] = '\0';
  }
  xmlStopParser(ctxt);
}

/* Records in each element's _private the line on which its start tag
 * begins. libxml2 calls this with its position inside the start tag, just
 * before the closing '>' or '/>', and has counted every newline up to
 * there; a start tag cannot contain '<' (not even in an attribute value),
 * so the last '<' before the position is where the tag begins. (The
 * parser's record_info cannot be used: libxml2 2.9 leaves the begin line
 * of an element with content uninitialised.) The new element is the
 * innermost last node of the tree. Elements of entity content, parsed in
 * another context or input, are not in the tree and are left alone. */
static void start_element(void *ctx, const xmlChar *localname,
                          const xmlChar *prefix, const xmlChar *URI,
                          int nb_namespaces, const xmlChar **namespaces,
                          int nb_attributes, int nb_defaulted,
                          const xmlChar **attributes) {
  xmlParserCtxt *ctxt = ctx;
  const parse_state *ps = ctxt->_private;
  const xmlParserInput *in = ctxt->input;
  const xmlChar *p = in && in->base ? in->cur : NULL;
  long line = in ? in->line : 0;
  xmlNode *n;
  while (p && p > in->base && *--p != '<')
    if (*p == '\n') line--;
  xmlSAX2StartElementNs(ctx, localname, prefix, URI, nb_namespaces, namespaces,
                        nb_attributes, nb_defaulted, attributes);
  if (!p || *p != '<' || line < 1 || !ps || ps->ctxt != ctxt ||
      !ps->track_lines || ctxt->inputNr != 1 || !ctxt->myDoc)
    return;
  for (n = (xmlNode *)ctxt->myDoc; n->last; n = n->last)
    ;
  if (n->type == XML_ELEMENT_NODE && !n->_private &&
      xmlStrEqual(n->name, localname))
    n->_private = (void *)(intptr_t)line;
}

/* The context is set up and run by hand, rather than by xmlCtxtReadMemory
 * (which resets the context first), so that its handlers and _private are
 * the ones set here for the whole parse. */
static aev_status load_buffer(const char *data, size_t size, const char *name,
                              aev_vehicle *out, aev_error *err) {
  const report r = {.name = name, .err = err};
  parse_state ps = {NULL, 0, 0, 0, ""};
  xmlParserCtxt *ctxt;
  xmlDoc *doc;
  aev_status st;
  if (size > INT_MAX)
    return fail(&r, 0, AEV_ERR_IO, "vehicle file is too large");
  /* xmlCreateMemoryParserCtxt refuses an empty buffer; this is what
   * libxml2 says of one. */
  if (size == 0)
    return fail(&r, 1, AEV_ERR_PARSE, "XML error: Document is empty");
  ctxt = xmlCreateMemoryParserCtxt(data, (int)size);
  if (!ctxt || !ctxt->sax || !ctxt->input) {
    xmlFreeParserCtxt(ctxt);
    return fail(&r, 0, AEV_ERR_NOMEM, "out of memory creating the parser");
  }
  xmlCtxtUseOptions(ctxt, PARSE_OPTIONS);
  /* The SAX2 handlers are passed ctxt->userData, which is the context. */
  ctxt->sax->serror = stop_at_fatal_error;
  ps.ctxt = ctxt; /* marks this context for the handlers */
  ctxt->_private = &ps;
  if (ctxt->sax->startElementNs == xmlSAX2StartElementNs) {
    ctxt->sax->startElementNs = start_element;
    ps.track_lines = 1;
  }
  /* As xmlCtxtReadMemory does: the name is the document's base URL. */
  if (!ctxt->input->filename)
    ctxt->input->filename = (char *)xmlStrdup(BAD_CAST name);
  xmlParseDocument(ctxt);
  doc = ctxt->myDoc;
  ctxt->myDoc = NULL;
  /* A stopped parse may leave a partial tree: trust only well-formed ones. */
  if (doc && ctxt->wellFormed)
    st = load_document(&r, doc, out);
  else
    st = xml_error(&r, ctxt);
  xmlFreeDoc(doc);
  xmlFreeParserCtxt(ctxt);
  return st;
}

/* Reads the whole stream, so that an unreadable file (or a directory) gets a
 * plain strerror message rather than libxml2's wording. */
static aev_status read_stream(FILE *f, const char *path, char **data,
                              size_t *size, aev_error *err) {
  size_t cap = 4096, n = 0;
  char *buf = malloc(cap), *grown;
  while (buf) {
    n += fread(buf + n, 1, cap - n, f);
    if (n < cap || n > (size_t)MAX_FILE_BYTES) break;
    grown = realloc(buf, cap * 2);
    if (!grown) free(buf);
    buf = grown;
    cap *= 2;
  }
  if (!buf) return aev_error_set(err, AEV_ERR_NOMEM, "%s: out of memory", path);
  if (ferror(f)) {
    int read_errno = errno;
    free(buf);
    return aev_error_set(err, AEV_ERR_IO, "%s: cannot read vehicle file: %s",
                         path, strerror(read_errno));
  }
  if (n > (size_t)MAX_FILE_BYTES) {
    free(buf);
    return aev_error_set(err, AEV_ERR_IO,
                         "%s: vehicle file is larger than %ld bytes", path,
                         MAX_FILE_BYTES);
  }
  *data = buf;
  *size = n;
  return AEV_OK;
}

aev_status aev_vehicle_load(const char *path, aev_vehicle *out,
                            aev_error *err) {
  FILE *f;
  char *data = NULL;
  size_t size = 0;
  aev_status st;
  if (!path || !out)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_vehicle_load: path and out must not be NULL");
  f = fopen(path, "rb");
  if (!f)
    return aev_error_set(err, AEV_ERR_IO, "%s: cannot open vehicle file: %s",
                         path, strerror(errno));
  st = read_stream(f, path, &data, &size, err);
  fclose(f);
  if (st != AEV_OK) return st;
  st = load_buffer(data, size, path, out, err);
  free(data);
  return st;
}

aev_status aev_vehicle_load_string(const char *xml, const char *name,
                                   aev_vehicle *out, aev_error *err) {
  if (!xml || !out)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_vehicle_load_string: xml and out must not be "
                         "NULL");
  return load_buffer(xml, strlen(xml), name ? name : "(string)", out, err);
}

aev_status aev_vehicle_validate(const aev_vehicle *v, const char *name,
                                aev_error *err) {
  const report r = {.name = name ? name : "(vehicle)", .err = err};
  if (!v)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_vehicle_validate: v must not be NULL");
  return validate_element(&r, &ROOT_SPEC, v);
}

/* ---- one parameter by name ----------------------------------------------- */

/* The scalar parameters are the numbers and texts of the root's children;
 * their own children (<efficiency_map>, <ocv>) hold only lists. */
static const element_spec *parameter_element(const char *name, size_t len) {
  size_t i;
  for (i = 0; i < ROOT_SPEC.n_children; i++) {
    const element_spec *s = &ROOT_SPEC.children[i];
    if (strlen(s->name) == len && !strncmp(s->name, name, len)) return s;
  }
  return NULL;
}

/* Lists the keys of element s, or the elements ("body.*") without one. */
static aev_status unknown_parameter(aev_error *err, const char *key,
                                    const element_spec *s) {
  char known[400] = "", name[96];
  size_t i;
  for (i = 0; !s && i < ROOT_SPEC.n_children; i++) {
    const element_spec *c = &ROOT_SPEC.children[i];
    if (c->n_fields + c->n_texts == 0) continue;
    snprintf(name, sizeof name, "%s.*", c->name);
    append_name(known, sizeof known, name);
  }
  for (i = 0; s && i < s->n_fields; i++) {
    snprintf(name, sizeof name, "%s.%s", s->name, s->fields[i].attr);
    append_name(known, sizeof known, name);
  }
  for (i = 0; s && i < s->n_texts; i++) {
    snprintf(name, sizeof name, "%s.%s", s->name, s->texts[i].attr);
    append_name(known, sizeof known, name);
  }
  return aev_error_set(err, AEV_ERR_ARGUMENT,
                       "unknown parameter '%.60s' (known: %s)", key, known);
}

aev_status aev_vehicle_set(aev_vehicle *v, const char *key, const char *value,
                           aev_error *err) {
  report r = {.err = err};
  const char *dot, *attr;
  const element_spec *s;
  const field_spec *f = NULL;
  const text_spec *t = NULL;
  aev_vehicle copy;
  aev_status st;
  size_t i;
  if (!v || !key || !value)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_vehicle_set: v, key and value must not be NULL");
  dot = strchr(key, '.');
  s = dot ? parameter_element(key, (size_t)(dot - key)) : NULL;
  if (!s) return unknown_parameter(err, key, NULL);
  attr = dot + 1;
  for (i = 0; !f && i < s->n_fields; i++)
    if (!strcmp(attr, s->fields[i].attr)) f = &s->fields[i];
  for (i = 0; !f && !t && i < s->n_texts; i++)
    if (!strcmp(attr, s->texts[i].attr)) t = &s->texts[i];
  if (!f && !t) return unknown_parameter(err, key, s);
  r.set_el = s->name;
  r.set_attr = f ? f->attr : t->attr;
  r.set_text = value;
  /* On a copy: a value that breaks a rule leaves *v as it was. */
  copy = *v;
  if (f)
    st = parse_field(&r, 0, s->name, f, value, &copy);
  else
    st = t->parse(&r, 0, s->name, t->attr, value, &copy);
  /* Parameters that a coast-down, a motor map or a loss model replaces
   * would be set and then ignored: refused, as in a file. (With an OCV
   * table battery.nominal_voltage_v is not one of them: the SUMO coupling
   * still counts battery.xml's Wh at it, src/app/couple.c.) */
  const aev_vehicle *o = v;
  if (st == AEV_OK && o->pt.body.coastdown && !strcmp(s->name, "body") &&
      (!strcmp(attr, "frontal_area_m2") || !strcmp(attr, "drag_coefficient") ||
       !strncmp(attr, "rolling_f", 9) || !strcmp(attr, "air_density_kg_m3")))
    st = aev_error_set(err, AEV_ERR_ARGUMENT,
                       "parameter '%s': not used by this vehicle, whose "
                       "<road_load> replaces the rolling and aerodynamic "
                       "terms",
                       key);
  if (st == AEV_OK && !strcmp(key, "motor.efficiency") &&
      (o->pt.motor.losses.enabled || o->pt.motor.loss_map.n_torque ||
       o->pt.motor.map.n_torque))
    st = aev_error_set(err, AEV_ERR_ARGUMENT,
                       "parameter '%s': not used by this vehicle, whose "
                       "motor has %s",
                       key,
                       o->pt.motor.losses.enabled      ? "a <loss_model>"
                       : o->pt.motor.loss_map.n_torque ? "a <loss_map>"
                                                       : "an <efficiency_map>");
  if (st == AEV_OK && !strcmp(key, "brakes.regen_efficiency") &&
      o->pt.brakes.regen_share > 0.0)
    st = aev_error_set(err, AEV_ERR_ARGUMENT,
                       "parameter '%s': not used by this vehicle, whose "
                       "brakes have regen_share",
                       key);
  /* and the other way round: a file gives one of the two (docs/model.md
   * section 6), so --set does not switch the braking rule either */
  if (st == AEV_OK && !strcmp(key, "brakes.regen_share") &&
      !(o->pt.brakes.regen_share > 0.0))
    st = aev_error_set(err, AEV_ERR_ARGUMENT,
                       "parameter '%s': not used by this vehicle, whose "
                       "brakes have regen_efficiency",
                       key);
  /* The generic loss model follows a new envelope. */
  aev_motor_losses *l = &copy.pt.motor.losses;
  if (st == AEV_OK && l->generic_scale > 0.0 && !strcmp(s->name, "motor") &&
      (!strcmp(attr, "max_torque_nm") || !strcmp(attr, "max_power_w"))) {
    aev_motor_losses_generic(copy.pt.motor.max_torque_nm,
                             copy.pt.motor.max_power_w, l->generic_scale,
                             l->generic_reference_power_w, l->units, l);
  }
  if (st == AEV_OK) st = validate_element(&r, &ROOT_SPEC, &copy);
  if (st == AEV_OK) *v = copy;
  return st;
}

aev_status aev_vehicle_set_list(aev_vehicle *v, const char *const *sets, int n,
                                aev_error *err) {
  for (int i = 0; i < n; i++) {
    char key[128];
    aev_error e = {AEV_OK, ""};
    const char *eq = sets[i] ? strchr(sets[i], '=') : NULL;
    if (!eq)
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "%s: expected KEY=VALUE, e.g. "
                           "transmission.gear_ratio=7.5",
                           sets[i] ? sets[i] : "(null)");
    size_t len = (size_t)(eq - sets[i]);
    if (len >= sizeof key)
      return aev_error_set(err, AEV_ERR_ARGUMENT, "%s: key too long", sets[i]);
    memcpy(key, sets[i], len);
    key[len] = '\0';
    aev_status st = aev_vehicle_set(v, key, eq + 1, &e);
    if (st != AEV_OK)
      return aev_error_set(err, st, "%s: %s", sets[i], e.message);
  }
  return AEV_OK;
}

aev_status aev_vehicle_load_overridden(const char *path,
                                       const char *const *sets, int n,
                                       aev_vehicle *v, aev_error *err) {
  aev_error e = {AEV_OK, ""};
  aev_status st = aev_vehicle_load(path, v, err);
  if (st == AEV_OK && aev_vehicle_set_list(v, sets, n, &e) != AEV_OK)
    st = aev_error_set(err, AEV_ERR_ARGUMENT, "%s: override %s", path,
                       e.message);
  return st;
}
