/* io/sumocfg.c - the parts of a SUMO configuration file the coupling needs:
 * the network, route and additional files (resolved against the sumocfg's
 * folder) and the begin, end and step length.
 *
 * SUMO reads a configuration as a flat list of options: every element with a
 * "value" (or "v") attribute, or with text, sets the option of its name,
 * whatever section it sits in. The same is done here, with SUMO's synonyms of
 * the options read, so that a file SUMO accepts is read the same way. Empty
 * values are ignored, as SUMO does; an option given twice is an error, as it
 * is for SUMO. The root must be <configuration> or <sumoConfiguration>: other
 * tools' configurations (<duarouterConfiguration>, ...) are not for sumo. */
#include "app/equip.h"
#include "status_impl.h"
#include "strutil.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlerror.h>
#include <libxml/xmlversion.h>

/* Errors go to the parser context only: libxml2 prints nothing and no global
 * handler is touched. No network, and line numbers beyond 65535. */
#define PARSE_OPTIONS                                                          \
  (XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING |                 \
   XML_PARSE_BIG_LINES)

typedef enum {
  OPT_NET,
  OPT_ROUTES,
  OPT_ADDITIONAL,
  OPT_BEGIN,
  OPT_END,
  OPT_STEP,
  OPT_COUNT_
} option_id;

/* The options read, with the names SUMO accepts for them. */
static const struct {
  option_id id;
  const char *name; /* for messages */
  const char *names[4];
} OPTIONS[] = {
    {OPT_NET, "net-file", {"net-file", "net", "n", NULL}},
    {OPT_ROUTES, "route-files", {"route-files", "routes", "r", NULL}},
    {OPT_ADDITIONAL,
     "additional-files",
     {"additional-files", "additional", "a", NULL}},
    {OPT_BEGIN, "begin", {"begin", "b", NULL, NULL}},
    {OPT_END, "end", {"end", "e", NULL, NULL}},
    {OPT_STEP, "step-length", {"step-length", NULL, NULL, NULL}},
};
#define N_OPTIONS (sizeof OPTIONS / sizeof OPTIONS[0])

/* The folder of path: "." for a bare name, "/" for a file at the root. */
static char *folder_of(const char *path) {
  const char *slash = strrchr(path, '/');
  if (!slash) return aev__strdup(".");
  while (slash > path && slash[-1] == '/')
    slash--;
  if (slash == path) return aev__strdup("/");
  return aev__strndup(path, (size_t)(slash - path));
}

/* file (length n) relative to dir, unless absolute; in "." it stays as is. */
static char *resolve(const char *dir, const char *file, size_t n) {
  size_t nd = strlen(dir);
  int sep;
  char *out;
  if (file[0] == '/' || !strcmp(dir, ".")) return aev__strndup(file, n);
  sep = nd > 0 && dir[nd - 1] != '/';
  out = malloc(nd + (size_t)sep + n + 1);
  if (!out) return NULL;
  memcpy(out, dir, nd);
  if (sep) out[nd] = '/';
  memcpy(out + nd + sep, file, n);
  out[nd + (size_t)sep + n] = '\0';
  return out;
}

/* ---- reading the document ------------------------------------------------ */

typedef struct {
  const char *path;
  aev_error *err;
  xmlChar *value[OPT_COUNT_];
  long line[OPT_COUNT_];
} reading;

static long line_of(const xmlNode *node) {
  long line = xmlGetLineNo(node);
  return line > 0 ? line : 0;
}

#if defined(__GNUC__)
__attribute__((format(printf, 4, 5)))
#endif
static aev_status
fail(const reading *rd, long line, aev_status status, const char *fmt, ...) {
  char msg[AEV_ERROR_MESSAGE_SIZE];
  va_list ap;
  va_start(ap, fmt);
  aev__vformat_cut(msg, sizeof msg, fmt, ap);
  va_end(ap);
  if (line > 0)
    return aev_error_set(rd->err, status, "%s:%ld: %s", rd->path, line, msg);
  return aev_error_set(rd->err, status, "%s: %s", rd->path, msg);
}

static int is_blank(const xmlChar *s) {
  while (isspace(*s))
    s++;
  return *s == '\0';
}

static int find_option(const xmlChar *name) {
  size_t i, k;
  for (i = 0; i < N_OPTIONS; i++)
    for (k = 0; OPTIONS[i].names[k]; k++)
      if (xmlStrEqual(name, BAD_CAST OPTIONS[i].names[k])) return (int)i;
  return -1;
}

/* The option's text as SUMO takes it: the value (or v) attribute, else the
 * element's own text. NULL when there is none or it is blank (SUMO ignores
 * an empty value). */
static xmlChar *value_of(const xmlNode *el) {
  xmlChar *v = xmlGetNoNsProp(el, BAD_CAST "value");
  if (!v) v = xmlGetNoNsProp(el, BAD_CAST "v");
  if (!v) v = xmlNodeListGetString(el->doc, el->children, 1);
  if (v && is_blank(v)) {
    xmlFree(v);
    v = NULL;
  }
  return v;
}

static aev_status collect(reading *rd, const xmlNode *first) {
  const xmlNode *el;
  aev_status st;
  for (el = first; el; el = el->next) {
    int i;
    if (el->type != XML_ELEMENT_NODE) continue;
    if ((i = find_option(el->name)) >= 0) {
      option_id id = OPTIONS[i].id;
      xmlChar *v = value_of(el);
      if (v && rd->value[id]) {
        xmlFree(v);
        return fail(rd, line_of(el), AEV_ERR_PARSE,
                    "option '%s' given twice (first on line %ld)",
                    OPTIONS[i].name, rd->line[id]);
      }
      if (v) {
        rd->value[id] = v;
        rd->line[id] = line_of(el);
      }
    }
    if ((st = collect(rd, el->children)) != AEV_OK) return st;
  }
  return AEV_OK;
}

/* SUMO's times: seconds, or h:m:s, or d:h:m:s. */
static int parse_time(const char *text, double *out) {
  double parts[4], t = 0;
  static const double scale[4] = {86400, 3600, 60, 1};
  int n = 0, i;
  const char *s = text;
  for (;;) {
    char *end;
    while (isspace((unsigned char)*s))
      s++;
    if (!*s || n == 4 ||
        !(isdigit((unsigned char)*s) || *s == '.' || *s == '-' || *s == '+'))
      return 0;
    parts[n++] = strtod(s, &end);
    if (end == s || !isfinite(parts[n - 1])) return 0;
    s = end;
    while (isspace((unsigned char)*s))
      s++;
    if (*s == '\0') break;
    if (*s++ != ':') return 0;
  }
  if (n == 2) return 0;
  for (i = 0; i < n; i++)
    t += parts[i] * scale[4 - n + i];
  *out = t;
  return 1;
}

static aev_status read_time(const reading *rd, option_id id, double *out) {
  const char *v = (const char *)rd->value[id];
  size_t i;
  *out = NAN;
  if (!v) return AEV_OK;
  for (i = 0; OPTIONS[i].id != id; i++)
    ;
  if (!parse_time(v, out))
    return fail(rd, rd->line[id], AEV_ERR_PARSE,
                "option '%s': '%.60s' is not a time in seconds",
                OPTIONS[i].name, v);
  if (id == OPT_STEP && !(*out > 0))
    return fail(rd, rd->line[id], AEV_ERR_RANGE,
                "option '%s': %g s, expected > 0", OPTIONS[i].name, *out);
  /* end -1 is SUMO's "no end": the same as not setting it. */
  if (id == OPT_END && *out < 0) *out = NAN;
  return AEV_OK;
}

static int is_list_separator(char c) {
  return c == ',' || isspace((unsigned char)c);
}

/* Splits a comma- or space-separated list of files and resolves each. */
static aev_status read_list(const reading *rd, const char *dir, const char *v,
                            char ***out, size_t *n_out) {
  size_t n = 0, cap = 0;
  char **list = NULL;
  const char *s = v;
  *out = NULL;
  *n_out = 0;
  if (!v) return AEV_OK;
  for (;;) {
    const char *start;
    while (*s && is_list_separator(*s))
      s++;
    if (!*s) break;
    start = s;
    while (*s && !is_list_separator(*s))
      s++;
    if (n == cap) {
      size_t grown_cap = cap ? cap * 2 : 4;
      char **grown = realloc(list, grown_cap * sizeof *list);
      if (!grown) goto nomem;
      list = grown;
      cap = grown_cap;
    }
    if (!(list[n] = resolve(dir, start, (size_t)(s - start)))) goto nomem;
    n++;
  }
  *out = list;
  *n_out = n;
  return AEV_OK;
nomem:
  while (n > 0)
    free(list[--n]);
  free(list);
  return fail(rd, 0, AEV_ERR_NOMEM, "out of memory");
}

static aev_status read_document(reading *rd, const xmlDoc *doc,
                                aev_sumocfg *out) {
  const xmlNode *root = xmlDocGetRootElement(doc);
  const char *net;
  size_t n;
  aev_status st;
  if (!root) return fail(rd, 0, AEV_ERR_PARSE, "the document has no element");
  if (!xmlStrEqual(root->name, BAD_CAST "configuration") &&
      !xmlStrEqual(root->name, BAD_CAST "sumoConfiguration"))
    return fail(rd, line_of(root), AEV_ERR_PARSE,
                "root element is <%s>, expected <configuration> or "
                "<sumoConfiguration>",
                (const char *)root->name);
  if ((st = collect(rd, root->children)) != AEV_OK) return st;
  if (!rd->value[OPT_NET])
    return fail(rd, 0, AEV_ERR_MISSING, "no net-file in the configuration");
  if ((st = read_time(rd, OPT_BEGIN, &out->begin_s)) != AEV_OK ||
      (st = read_time(rd, OPT_END, &out->end_s)) != AEV_OK ||
      (st = read_time(rd, OPT_STEP, &out->step_length_s)) != AEV_OK)
    return st;
  net = (const char *)rd->value[OPT_NET];
  while (isspace((unsigned char)*net))
    net++;
  n = strlen(net);
  while (n > 0 && isspace((unsigned char)net[n - 1]))
    n--;
  if (!(out->net_file = resolve(out->dir, net, n)))
    return fail(rd, 0, AEV_ERR_NOMEM, "out of memory");
  if ((st = read_list(rd, out->dir, (const char *)rd->value[OPT_ROUTES],
                      &out->route_files, &out->n_route_files)) != AEV_OK)
    return st;
  return read_list(rd, out->dir, (const char *)rd->value[OPT_ADDITIONAL],
                   &out->additional_files, &out->n_additional_files);
}

/* libxml2 keeps only its last error, and after a fatal one it reads on and
 * reports more ("attributes construct error", "Premature end of data"), far
 * from the real mistake. This per-context handler (no global state) keeps the
 * first fatal error and stops the parser there. */
typedef struct {
  int set;
  long line;
  char message[256];
} first_error;

#if LIBXML_VERSION >= 21200
typedef const xmlError *xml_error_arg;
#else
typedef xmlError *xml_error_arg;
#endif
static void stop_at_fatal_error(void *ctx, xml_error_arg e) {
  xmlParserCtxt *ctxt = ctx;
  first_error *first = ctxt->_private;
  size_t n;
  if (!e || e->level != XML_ERR_FATAL) return;
  if (first && !first->set && e->message) {
    first->set = 1;
    first->line = e->line;
    snprintf(first->message, sizeof first->message, "%s", e->message);
    n = strlen(first->message);
    while (n > 0 && isspace((unsigned char)first->message[n - 1]))
      first->message[--n] = '\0';
  }
  xmlStopParser(ctxt);
}

static aev_status xml_error(const reading *rd, xmlParserCtxt *ctxt,
                            const first_error *first) {
  const xmlError *e = xmlCtxtGetLastError(ctxt);
  size_t n;
  if (first->set)
    return fail(rd, first->line, AEV_ERR_PARSE, "XML error: %s",
                first->message);
  if (!e || !e->message)
    return fail(rd, 0, AEV_ERR_PARSE, "XML error: the document was rejected");
  n = strlen(e->message);
  while (n > 0 && isspace((unsigned char)e->message[n - 1]))
    n--;
  return fail(rd, e->line, AEV_ERR_PARSE, "XML error: %.*s", (int)n,
              e->message);
}

/* fopen first, so that a missing or unreadable file (or a folder) gets a
 * plain strerror message rather than libxml2's wording. */
static aev_status check_readable(const char *path, aev_error *err) {
  FILE *f = fopen(path, "rb");
  int e;
  if (!f)
    return aev_error_set(err, AEV_ERR_IO,
                         "%s: cannot open SUMO configuration: %s", path,
                         strerror(errno));
  errno = 0;
  (void)getc(f);
  e = ferror(f) ? errno : 0;
  fclose(f);
  if (e)
    return aev_error_set(err, AEV_ERR_IO,
                         "%s: cannot read SUMO configuration: %s", path,
                         strerror(e));
  return AEV_OK;
}

aev_status aev_sumocfg_read(const char *path, aev_sumocfg *out,
                            aev_error *err) {
  reading rd;
  first_error first = {0, 0, ""};
  xmlParserCtxt *ctxt;
  xmlDoc *doc;
  aev_status st;
  int i;
  if (out) memset(out, 0, sizeof *out);
  if (!path || !out)
    return aev_error_set(err, AEV_ERR_ARGUMENT,
                         "aev_sumocfg_read: path and out must not be NULL");
  if ((st = check_readable(path, err)) != AEV_OK) return st;
  memset(&rd, 0, sizeof rd);
  rd.path = path;
  rd.err = err;
  out->begin_s = out->end_s = out->step_length_s = NAN;
  if (!(out->path = aev__strdup(path)) || !(out->dir = folder_of(path))) {
    aev_sumocfg_free(out);
    return fail(&rd, 0, AEV_ERR_NOMEM, "out of memory");
  }
  ctxt = xmlNewParserCtxt();
  if (!ctxt || !ctxt->sax) {
    xmlFreeParserCtxt(ctxt);
    aev_sumocfg_free(out);
    return fail(&rd, 0, AEV_ERR_NOMEM, "out of memory creating the parser");
  }
  /* Error handlers are passed ctxt->userData, which is the context. */
  ctxt->sax->serror = stop_at_fatal_error;
  ctxt->_private = &first;
  doc = xmlCtxtReadFile(ctxt, path, NULL, PARSE_OPTIONS);
  if (doc && ctxt->wellFormed)
    st = read_document(&rd, doc, out);
  else
    st = xml_error(&rd, ctxt, &first);
  for (i = 0; i < OPT_COUNT_; i++)
    xmlFree(rd.value[i]);
  xmlFreeDoc(doc);
  xmlFreeParserCtxt(ctxt);
  if (st != AEV_OK) aev_sumocfg_free(out);
  return st;
}

static void free_list(char **list, size_t n) {
  size_t i;
  for (i = 0; i < n; i++)
    free(list[i]);
  free(list);
}

/* The value of option id among SUMO command-line args, under any of the
 * names SUMO accepts for it ("--net-file", "--net", "-n"): "--name VALUE",
 * "--name=VALUE", "-s VALUE", "-s=VALUE" or "-sVALUE" (SUMO 1.15 takes
 * all five); the last one given, or NULL. */
static const char *arg_value(const char *const *args, int n, option_id id) {
  size_t o = 0;
  while (OPTIONS[o].id != id)
    o++;
  const char *const *names = OPTIONS[o].names;
  const char *v = NULL;
  for (int i = 0; i < n; i++) {
    const char *a = args[i];
    for (int k = 0; k < 4 && names[k]; k++) {
      size_t len = strlen(names[k]);
      int shrt = len == 1;
      if (strncmp(a, "--", shrt ? 1 : 2) != 0 ||
          strncmp(a + (shrt ? 1 : 2), names[k], len) != 0)
        continue;
      const char *rest = a + (shrt ? 1 : 2) + len;
      if (*rest == '\0') {
        if (i + 1 < n) v = args[++i];
        break;
      }
      if (*rest == '=') {
        v = rest + 1;
        break;
      }
      if (shrt && a[1] != '-') { /* "-nFILE": the value attached */
        v = rest;
        break;
      }
    }
  }
  return v;
}

static int list_sep(char ch) {
  return ch == ',' || ch == ' ' || ch == '\t';
}

/* Replaces *list by the files of value, separated by commas or blanks as in
 * a sumocfg. */
static aev_status set_list(const char *value, char ***list, size_t *n,
                           aev_error *err) {
  size_t m = 1;
  for (const char *p = value; *p; p++)
    m += list_sep(*p);
  char **out = calloc(m, sizeof *out);
  size_t k = 0;
  const char *start = value;
  for (const char *p = value; out; p++) {
    if (!list_sep(*p) && *p != '\0') continue;
    if (p > start) {
      if (!(out[k] = malloc((size_t)(p - start) + 1))) break;
      memcpy(out[k], start, (size_t)(p - start));
      out[k++][p - start] = '\0';
    }
    if (*p == '\0') {
      free_list(*list, *n);
      *list = out;
      *n = k;
      return AEV_OK;
    }
    start = p + 1;
  }
  free_list(out, k);
  return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
}

aev_status aev_sumocfg_apply_args(aev_sumocfg *c, const char *const *args,
                                  int n, aev_error *err) {
  const char *net = arg_value(args, n, OPT_NET);
  const char *routes = arg_value(args, n, OPT_ROUTES);
  const char *adds = arg_value(args, n, OPT_ADDITIONAL);
  const char *end = arg_value(args, n, OPT_END);
  const char *begin = arg_value(args, n, OPT_BEGIN);
  if (begin) {
    double t;
    if (!parse_time(begin, &t))
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "--sumo-arg --begin: '%.60s' is not a time in "
                           "seconds",
                           begin);
    c->begin_s = t;
  }
  if (end) {
    double t;
    if (!parse_time(end, &t))
      return aev_error_set(err, AEV_ERR_ARGUMENT,
                           "--sumo-arg --end: '%.60s' is not a time in seconds",
                           end);
    /* -1 is SUMO's "no end", as in the file */
    c->end_s = t < 0 ? NAN : t;
  }
  if (net) {
    char *copy = aev__strdup(net);
    if (!copy) return aev_error_set(err, AEV_ERR_NOMEM, "out of memory");
    free(c->net_file);
    c->net_file = copy;
  }
  aev_status st = AEV_OK;
  if (routes) st = set_list(routes, &c->route_files, &c->n_route_files, err);
  if (st == AEV_OK && adds)
    st = set_list(adds, &c->additional_files, &c->n_additional_files, err);
  return st;
}

void aev_sumocfg_free(aev_sumocfg *c) {
  if (!c) return;
  free(c->path);
  free(c->dir);
  free(c->net_file);
  free_list(c->route_files, c->n_route_files);
  free_list(c->additional_files, c->n_additional_files);
  memset(c, 0, sizeof *c);
  c->begin_s = c->end_s = c->step_length_s = NAN;
}
