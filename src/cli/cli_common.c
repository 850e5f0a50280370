/* cli_common.c - what the aevsim subcommands share: option parsing from the
 * command's option list, --help, checked number parsing, loading with error
 * messages, traces, and the text and JSON forms of the run results. */
#define _GNU_SOURCE
#define _POSIX_C_SOURCE 200809L

#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "aev/units.h"
#include "cli.h"

#define HELP_WIDTH 79
#define J_PER_KWH 3.6e6

/* ---- messages ---- */

static void verror(const cli_command *cmd, const char *fmt, va_list ap) {
  fprintf(stderr, "aevsim %s: ", cmd->name);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
}

void cli_error(const cli_command *cmd, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  verror(cmd, fmt, ap);
  va_end(ap);
}

int cli_usage_error(const cli_command *cmd, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  verror(cmd, fmt, ap);
  va_end(ap);
  fprintf(stderr, "Try 'aevsim %s --help'.\n", cmd->name);
  return CLI_EXIT_USAGE;
}

/* ---- help ---- */

/* Writes text word by word from column col, continuing lines at indent. */
static void print_wrapped(FILE *fp, const char *text, int col, int indent) {
  const char *p = text;
  while (*p) {
    while (*p == ' ')
      p++;
    size_t len = strcspn(p, " ");
    if (len == 0) break;
    if (col > indent && col + 1 + (int)len > HELP_WIDTH) {
      fprintf(fp, "\n%*s", indent, "");
      col = indent;
    } else if (col > indent) {
      fputc(' ', fp);
      col++;
    }
    fwrite(p, 1, len, fp);
    col += (int)len;
    p += len;
  }
  fputc('\n', fp);
}

/* Options whose id is a letter also have that short form (-c). */
static int has_short(const cli_option *o) {
  return o->id > 0 && o->id < 128;
}

static int option_label(const cli_option *o, char *buf, size_t size) {
  char shortname[8] = "";
  if (has_short(o)) snprintf(shortname, sizeof shortname, "-%c, ", o->id);
  if (o->arg)
    return snprintf(buf, size, "%s--%s %s", shortname, o->name, o->arg);
  return snprintf(buf, size, "%s--%s", shortname, o->name);
}

static int has_option(const cli_command *cmd, int id) {
  for (const cli_option *o = cmd->options; o->name; o++)
    if (o->id == id) return 1;
  return 0;
}

void cli_print_help(const cli_command *cmd, FILE *fp) {
  char label[64], text[1024];
  int width = (int)strlen("-h, --help");
  for (const cli_option *o = cmd->options; o->name; o++) {
    int n = option_label(o, label, sizeof label);
    if (n > width) width = n;
  }
  int indent = 2 + width + 2;
  fprintf(fp, "Usage: aevsim %s %s\n\n", cmd->name, cmd->synopsis);
  print_wrapped(fp, cmd->description, 0, 0);
  fprintf(fp, "\nOptions:\n");
  for (const cli_option *o = cmd->options; o->name; o++) {
    option_label(o, label, sizeof label);
    if (strcmp(o->def, "required") == 0)
      snprintf(text, sizeof text, "%s (required)", o->help);
    else
      snprintf(text, sizeof text, "%s (default: %s)", o->help, o->def);
    fprintf(fp, "  %-*s  ", width, label);
    print_wrapped(fp, text, indent, indent);
  }
  fprintf(fp, "  %-*s  ", width, "-h, --help");
  print_wrapped(fp, "print this help and exit", indent, indent);
  if (has_option(cmd, CLI_OPT_CYCLE)) {
    fprintf(fp, "\nBuilt-in cycles:");
    for (int i = 0; aev_cycle_builtin_name(i); i++)
      fprintf(fp, "%s %s", i ? "," : "", aev_cycle_builtin_name(i));
    fprintf(fp, "\n");
  }
  fprintf(fp, "\nExit status: 0 ok; 1 the run failed or did not reach its "
              "goal (what was\ncomputed is still printed); 2 usage error; 3 "
              "an input file (vehicle, cycle,\nscenario) failed to load; 4 "
              "internal error (out of memory, or a bug).\nSee "
              "docs/errors.md.\n");
  fprintf(fp, "\nExample:\n%s\n", cmd->example);
}

/* ---- option parsing ---- */

static const cli_option *find_option(const cli_command *cmd, int id) {
  for (const cli_option *o = cmd->options; o->name; o++)
    if (o->id == id) return o;
  return NULL;
}

/* "--d" may be the start of several long names: say which. */
static int unknown_option(const cli_command *cmd, const char *given) {
  char names[256] = "";
  size_t len = strcspn(given + 2, "=");
  int n = 0;
  if (strncmp(given, "--", 2) == 0 && len > 0) {
    for (const cli_option *o = cmd->options; o->name; o++) {
      if (strncmp(o->name, given + 2, len) != 0) continue;
      snprintf(names + strlen(names), sizeof names - strlen(names), "%s--%s",
               n++ ? ", " : "", o->name);
    }
  }
  if (n > 1)
    return cli_usage_error(cmd, "ambiguous option '%.*s' (could be %s)",
                           (int)len + 2, given, names);
  if (strncmp(given, "--", 2) == 0)
    return cli_usage_error(cmd, "unknown option '%.*s'", (int)len + 2, given);
  return cli_usage_error(cmd, "unknown option '%s'", given);
}

int cli_parse(const cli_command *cmd, int argc, char **argv, cli_option_fn fn,
              void *ctx) {
  return cli_parse_args(cmd, argc, argv, fn, ctx, NULL, 0, NULL);
}

int cli_parse_args(const cli_command *cmd, int argc, char **argv,
                   cli_option_fn fn, void *ctx, const char **pos, int max_pos,
                   int *n_pos) {
  struct option longopts[CLI_MAX_OPTIONS + 2];
  int n = 0;
  for (const cli_option *o = cmd->options; o->name && n < CLI_MAX_OPTIONS;
       o++, n++) {
    longopts[n].name = o->name;
    longopts[n].has_arg = o->arg ? required_argument : no_argument;
    longopts[n].flag = NULL;
    longopts[n].val = o->id;
  }
  longopts[n++] = (struct option){"help", no_argument, NULL, CLI_OPT_HELP};
  longopts[n] = (struct option){NULL, 0, NULL, 0};

  char shortopts[2 * CLI_MAX_OPTIONS + 4] = ":h";
  size_t ns = 2;
  for (const cli_option *o = cmd->options; o->name; o++)
    if (has_short(o) && ns + 3 < sizeof shortopts) {
      shortopts[ns++] = (char)o->id;
      if (o->arg) shortopts[ns++] = ':';
      shortopts[ns] = '\0';
    }

  opterr = 0; /* the messages below replace getopt's */
  optind = 1;
  /* A value given twice to an option that takes one (a second --vehicle)
   * would silently replace the first: only those whose help says
   * "repeatable" may come again. */
  const char *first[CLI_MAX_OPTIONS] = {NULL};
  for (;;) {
    int c = getopt_long(argc, argv, shortopts, longopts, NULL);
    if (c == -1) break;
    const char *given = argv[optind - 1];
    const cli_option *o = find_option(cmd, c == ':' || c == '?' ? optopt : c);
    if (c == CLI_OPT_HELP) {
      cli_print_help(cmd, stdout);
      return -1;
    }
    if (c == ':')
      return o ? cli_usage_error(cmd, "option '--%s' needs a value", o->name)
               : cli_usage_error(cmd, "option '%s' needs a value", given);
    if (c == '?') {
      if (o) /* a flag given a value, e.g. --json=1 */
        return cli_usage_error(cmd, "option '--%s' takes no value", o->name);
      if (optopt != 0)
        return cli_usage_error(cmd, "unknown option '-%c'", optopt);
      return unknown_option(cmd, given);
    }
    if (!o) return cli_usage_error(cmd, "unexpected option '%s'", given);
    size_t at = (size_t)(o - cmd->options);
    if (o->arg && at < CLI_MAX_OPTIONS && !strstr(o->help, "repeatable")) {
      if (first[at])
        return cli_usage_error(cmd,
                               "--%s given twice ('%s', then '%s'): it takes "
                               "one value",
                               o->name, first[at], optarg);
      first[at] = optarg;
    }
    int rc = fn(ctx, cmd, o, optarg);
    if (rc != 0) return rc;
  }
  /* getopt_long has moved the arguments that are not options to the end. */
  if (argc - optind > max_pos)
    return cli_usage_error(cmd, "unexpected argument '%s'",
                           argv[optind + max_pos]);
  for (int i = optind; i < argc; i++)
    pos[i - optind] = argv[i];
  if (n_pos) *n_pos = argc - optind;
  return 0;
}

/* C's hexadecimal floats ("0x10"), which strtod reads but nobody means. */
static int hex_like(const char *s) {
  if (*s == '+' || *s == '-') s++;
  return s[0] == '0' && (s[1] == 'x' || s[1] == 'X');
}

int cli_parse_double(const cli_command *cmd, const cli_option *opt,
                     const char *arg, double lo, int lo_open, double hi,
                     double *out) {
  char *end = NULL;
  errno = 0;
  double x = strtod(arg, &end);
  if (hex_like(arg))
    return cli_usage_error(cmd, "--%s: '%s' is not a decimal number", opt->name,
                           arg);
  if (arg[0] == '\0' || isspace((unsigned char)arg[0]) || end == arg ||
      *end != '\0' || errno == ERANGE || !isfinite(x))
    return cli_usage_error(cmd, "--%s: '%s' is not a number", opt->name, arg);
  if ((lo_open ? !(x > lo) : !(x >= lo)) || x > hi)
    return cli_usage_error(cmd,
                           "--%s: %s is out of range (must be %s %g and "
                           "<= %g)",
                           opt->name, arg, lo_open ? ">" : ">=", lo, hi);
  *out = x;
  return 0;
}

int cli_parse_int(const cli_command *cmd, const cli_option *opt,
                  const char *arg, long lo, long hi, int *out) {
  char *end = NULL;
  errno = 0;
  long x = strtol(arg, &end, 10);
  if (arg[0] == '\0' || isspace((unsigned char)arg[0]) || end == arg ||
      *end != '\0' || errno == ERANGE)
    return cli_usage_error(cmd, "--%s: '%s' is not a whole number", opt->name,
                           arg);
  if (x < lo || x > hi)
    return cli_usage_error(cmd, "--%s: %s is out of range (must be %ld to %ld)",
                           opt->name, arg, lo, hi);
  *out = (int)x;
  return 0;
}

int cli_parse_word(const cli_command *cmd, const cli_option *opt,
                   const char *arg, const char *const *words, int *out) {
  char valid[128] = "";
  for (int i = 0; words[i]; i++) {
    if (strcmp(arg, words[i]) == 0) {
      *out = i;
      return 0;
    }
    if (i > 0) strncat(valid, ", ", sizeof valid - strlen(valid) - 1);
    strncat(valid, words[i], sizeof valid - strlen(valid) - 1);
  }
  return cli_usage_error(cmd, "--%s: unknown value '%s' (valid: %s)", opt->name,
                         arg, valid);
}

int cli_add_set(const cli_command *cmd, const char **sets, int *n,
                const char *arg) {
  if (!strchr(arg, '=') || arg[0] == '=')
    return cli_usage_error(cmd, "--set %s: expected KEY=VALUE", arg);
  if (*n >= CLI_MAX_SETS)
    return cli_usage_error(cmd, "--set: at most %d overrides", CLI_MAX_SETS);
  sets[(*n)++] = arg;
  return 0;
}

int cli_common_option(cli_common_args *a, const cli_command *cmd,
                      const cli_option *opt, const char *arg, int *handled) {
  *handled = 1;
  switch (opt->id) {
  case CLI_OPT_VEHICLE:
    a->vehicle = arg;
    return 0;
  case CLI_OPT_DT:
    return cli_parse_double(cmd, opt, arg, 0.0, 1, CLI_DT_MAX_S, &a->dt_s);
  case CLI_OPT_TRACE:
    if (arg[0] == '\0') return cli_usage_error(cmd, "--trace: empty path");
    a->trace = arg;
    return 0;
  case CLI_OPT_JSON:
    a->json = 1;
    return 0;
  case CLI_OPT_SET:
    return cli_add_set(cmd, a->sets, &a->n_sets, arg);
  default:
    *handled = 0;
    return 0;
  }
}

int cli_common_only(void *ctx, const cli_command *cmd, const cli_option *opt,
                    const char *arg) {
  int handled;
  int rc = cli_common_option(ctx, cmd, opt, arg, &handled);
  if (handled) return rc;
  return cli_usage_error(cmd, "option '--%s' is not handled", opt->name);
}

int cli_common_check(const cli_common_args *a, const cli_command *cmd) {
  if (!a->vehicle && has_option(cmd, CLI_OPT_VEHICLE) &&
      strcmp(find_option(cmd, CLI_OPT_VEHICLE)->def, "required") == 0)
    return cli_usage_error(cmd, "missing required option --vehicle FILE");
  if (a->trace && a->json && strcmp(a->trace, "-") == 0)
    return cli_usage_error(cmd, "--trace - and --json would both write to "
                                "stdout; give --trace a file");
  return 0;
}

/* ---- loading and traces ---- */

int cli_load_vehicle(const cli_command *cmd, const cli_common_args *a,
                     aev_vehicle *v) {
  aev_error err = {AEV_OK, ""};
  aev_status st = aev_vehicle_load(a->vehicle, v, &err);
  if (st != AEV_OK) {
    cli_error(cmd, "%s", err.message);
    return st == AEV_ERR_NOMEM ? CLI_EXIT_INTERNAL : CLI_EXIT_INPUT;
  }
  if (aev_vehicle_set_list(v, a->sets, a->n_sets, &err) != AEV_OK)
    return cli_usage_error(cmd, "--set %s", err.message);
  return 0;
}

FILE *cli_text_out(const cli_common_args *a) {
  return a->trace && strcmp(a->trace, "-") == 0 ? stderr : stdout;
}

void cli_warn_pi_dt(const cli_command *cmd, const aev_vehicle *v, double dt_s) {
  double limit_s = aev_run_pi_stable_dt_s(v);
  if (dt_s > limit_s)
    cli_error(cmd,
              "warning: dt %g s is above the PI driver's stability limit "
              "%.3g s for this vehicle (kp %g per m/s); expect the driver to "
              "oscillate: use a smaller --dt or --driver exact",
              dt_s, limit_s, v->driver.kp_per_mps);
}

int cli_check_vehicle(const cli_command *cmd, const aev_vehicle *v,
                      const char *path) {
  aev_error err = {AEV_OK, ""};
  if (aev_vehicle_validate(v, path, &err) == AEV_OK) return 0;
  return cli_usage_error(cmd, "with these options: %s", err.message);
}

/* Is there a file (not a folder) named path? */
static int is_file(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0 && !S_ISDIR(sb.st_mode);
}

/* Resampling at dt keeps whole steps: a tail shorter than dt is lost. */
static void warn_dropped_tail(const cli_command *cmd,
                              const cli_cycle_facts *f) {
  double src = f->source_duration_s, kept = f->duration_s;
  if (src - kept > 1e-9 * (src > 1.0 ? src : 1.0))
    cli_error(cmd,
              "warning: the last %.3g s of cycle '%s' (from %.10g to %.10g s) "
              "are shorter than %s %g and are not driven: use a %s that "
              "divides the cycle's duration",
              src - kept, f->name, kept, src, f->dt_option, f->dt_s,
              f->dt_option);
}

/* A cycle that does not run from rest to rest: its energy holds the change
 * of the car's kinetic energy, and repeated, its speed jumps at each seam
 * (from the last speed to the first). Above 1 m/s, a walking pace. */
static void warn_not_at_rest(const cli_command *cmd, const cli_cycle_facts *f) {
  double v0 = f->first_speed_mps, v1 = f->last_speed_mps;
  if (v0 <= 1.0 && v1 <= 1.0) return;
  cli_error(cmd,
            "warning: cycle '%s' does not run from rest to rest (it starts "
            "at %.2f m/s and ends at %.2f m/s): its energy includes the "
            "change of the vehicle's kinetic energy, and where it is "
            "repeated (cycle --repeat, range, compare's range of its first "
            "cycle) the speed jumps from %.2f to %.2f m/s at each seam",
            f->name, v0, v1, v1, v0);
}

/* A cycle faster than road cycles go: a speed column in km/h or mph read
 * as m/s (UDDS in mph reaches 204 km/h so, WLTC in km/h 472 km/h). The
 * fastest standard cycles peak at 129 km/h (US06) and 131 km/h (WLTC). */
static void warn_fast_cycle(const cli_command *cmd, const cli_cycle_facts *f) {
  double v = f->max_speed_mps;
  if (v * 3.6 <= 200.0) return;
  cli_error(cmd,
            "warning: cycle '%s' reaches %.0f km/h (%.1f m/s), faster than "
            "road cycles go (US06 and WLTC peak at 129 and 131 km/h): if its "
            "speed column is in km/h or mph, name it speed_kmh or speed_mph, "
            "or give --unit kmh or mph",
            f->name, v * 3.6, v);
}

void cli_warn_cycle(const cli_command *cmd, const cli_cycle_facts *f) {
  if (f->builtin && is_file(f->given))
    cli_error(cmd,
              "warning: '%s' is a built-in cycle name, and it is used, not "
              "the file of that name here: give ./%s for the file",
              f->given, f->given);
  warn_dropped_tail(cmd, f);
  if (f->builtin) return; /* no built-in one starts moving or is that fast */
  warn_not_at_rest(cmd, f);
  warn_fast_cycle(cmd, f);
}

/* A car that covers much less than the cycle could not follow it: too
 * weak, or a value in the wrong unit (a wheel radius in mm), which no
 * range check of its own can tell from an odd vehicle. */
void cli_warn_cycle_not_followed(const cli_command *cmd, const char *name,
                                 double driven_m, double scheduled_m,
                                 double limited_share) {
  if (!(scheduled_m > 0.0) || !(driven_m < 0.5 * scheduled_m)) return;
  cli_error(cmd,
            "warning: the vehicle drove %.2f of the cycle's %.2f km (%.0f "
            "%%), limited %.1f %% of the time: it cannot follow cycle '%s'; "
            "check its values and their units (a wheel radius in m, a "
            "gear ratio, the motor's torque and power)",
            driven_m / 1000.0, scheduled_m / 1000.0,
            100.0 * driven_m / scheduled_m, 100.0 * limited_share, name);
}

/* The facts of a loaded cycle; given is the name it was loaded by. */
static cli_cycle_facts cycle_facts(const char *given, int builtin,
                                   const aev_cycle *c) {
  const double *v = aev_cycle_speed_mps(c);
  cli_cycle_facts f = {given,
                       aev_cycle_name(c),
                       builtin,
                       "--dt",
                       aev_cycle_dt_s(c),
                       aev_cycle_duration_s(c),
                       aev_cycle_source_duration_s(c),
                       v[0],
                       v[aev_cycle_length(c) - 1],
                       aev_cycle_max_speed_mps(c)};
  return f;
}

int cli_load_cycle(const cli_command *cmd, const char *name,
                   aev_speed_unit unit, double dt_s, aev_cycle **out) {
  aev_error err = {AEV_OK, ""}, builtin_err = {AEV_OK, ""};
  aev_status st = aev_cycle_builtin(name, dt_s, out, &builtin_err);
  if (st == AEV_OK && unit != AEV_UNIT_AUTO)
    cli_error(cmd,
              "warning: --unit applies to CSV cycle files; the built-in cycle "
              "'%s' is used as it is",
              name);
  if (st == AEV_OK) {
    cli_cycle_facts f = cycle_facts(name, 1, *out);
    cli_warn_cycle(cmd, &f);
    return 0;
  }
  if (st != AEV_ERR_UNKNOWN_CYCLE) {
    /* A valid cycle with a --dt it cannot be resampled at. */
    if (st == AEV_ERR_ARGUMENT)
      return cli_usage_error(cmd, "--dt %g: %s", dt_s, builtin_err.message);
    cli_error(cmd, "%s", builtin_err.message);
    return st == AEV_ERR_NOMEM ? CLI_EXIT_INTERNAL : CLI_EXIT_INPUT;
  }
  st = aev_cycle_load_csv(name, unit, dt_s, out, &err);
  if (st == AEV_OK) {
    cli_cycle_facts f = cycle_facts(name, 0, *out);
    cli_warn_cycle(cmd, &f);
    return 0;
  }
  if (st == AEV_ERR_ARGUMENT)
    return cli_usage_error(cmd, "--dt %g: %s", dt_s, err.message);
  cli_error(cmd, "%s", err.message);
  /* A file that cannot be opened may have been meant as a built-in name. */
  if (st == AEV_ERR_IO && strstr(err.message, "cannot open"))
    cli_error(cmd, "%s", builtin_err.message);
  return st == AEV_ERR_NOMEM ? CLI_EXIT_INTERNAL : CLI_EXIT_INPUT;
}

int cli_trace_open(const cli_command *cmd, const char *path, double dt_s,
                   aev_trace **t) {
  aev_error err = {AEV_OK, ""};
  *t = NULL;
  if (!path) return 0;
  if (aev_trace_open(path, t, &err) == AEV_OK) {
    aev_trace_set_time_step(*t, dt_s);
    return 0;
  }
  cli_error(cmd, "%s", err.message);
  return CLI_EXIT_RUN;
}

int cli_same_file(const char *a, const char *b) {
  struct stat sa, sb;
  if (!a || !b || stat(a, &sa) != 0 || stat(b, &sb) != 0) return 0;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

int cli_file_in_dir(const char *path, const char *dir) {
  char parent[4096];
  const char *slash = strrchr(path, '/');
  if (!slash)
    snprintf(parent, sizeof parent, ".");
  else if (slash == path)
    snprintf(parent, sizeof parent, "/");
  else if (snprintf(parent, sizeof parent, "%.*s", (int)(slash - path), path) >=
           (int)sizeof parent)
    return 0;
  return cli_same_file(parent, dir);
}

int cli_refuse_clobber(const cli_command *cmd, const char *out_opt,
                       const char *out, const char *in_opt, const char *in) {
  if (!out || !in || strcmp(out, "-") == 0 || !cli_same_file(out, in)) return 0;
  return cli_usage_error(cmd,
                         "%s %s is the %s file %s: the output would replace "
                         "the input; write it elsewhere",
                         out_opt, out, in_opt, in);
}

int cli_refuse_clobber_in(const cli_command *cmd, const char *outdir,
                          const char *const *names, const char *in_opt,
                          const char *in) {
  char path[4096];
  if (!outdir || !in) return 0;
  for (size_t i = 0; names[i]; i++) {
    if (snprintf(path, sizeof path, "%s/%s", outdir, names[i]) >=
        (int)sizeof path)
      continue;
    if (cli_same_file(path, in))
      return cli_usage_error(cmd,
                             "--outdir %s: its %s is the %s file %s: the "
                             "run would replace the input; choose another "
                             "--outdir or move the input",
                             outdir, names[i], in_opt, in);
  }
  return 0;
}

int cli_trace_close(const cli_command *cmd, aev_trace **t) {
  aev_error err = {AEV_OK, ""};
  if (!*t) return 0;
  if (aev_trace_close(t, &err) == AEV_OK) return 0;
  cli_error(cmd, "%s", err.message);
  return CLI_EXIT_RUN;
}

aev_step_fn cli_trace_fn(const aev_trace *t) {
  return t ? aev_trace_step_fn : NULL;
}

int cli_run_status(const cli_command *cmd, aev_status st,
                   const aev_error *err) {
  if (st == AEV_OK) return 0;
  cli_error(cmd, "%s", err->message[0] ? err->message : aev_status_text(st));
  return CLI_EXIT_RUN;
}

/* ---- text output ---- */

const char *cli_driver_name(aev_driver_kind d) {
  return d == AEV_DRIVER_EXACT ? "exact" : "pi";
}

void cli_line(FILE *fp, const char *label, const char *fmt, ...) {
  va_list ap;
  fprintf(fp, "  %-24s ", label);
  va_start(ap, fmt);
  vfprintf(fp, fmt, ap);
  va_end(ap);
  fputc('\n', fp);
}

static double percent(double part, double whole) {
  return whole > 0.0 ? 100.0 * part / whole : 0.0;
}

static const char *limit_name(int bit, char *buf, int size) {
  return aev_limit_format(1u << bit, buf, size);
}

/* "12.3 %", or "<0.1 %" for a share that is not zero but rounds to it. */
static const char *share_text(double part, double whole, char *buf,
                              size_t size) {
  double pct = percent(part, whole);
  if (pct > 0.0 && pct < 0.05)
    snprintf(buf, size, "<0.1 %%");
  else
    snprintf(buf, size, "%.1f %%", pct);
  return buf;
}

/* "time limited  3.2 % (torque 1.0 %, ...)": bit 0 (the driver's pedal) is
 * not a vehicle limit, so it gets a line of its own. */
static void limits_text(FILE *fp, const aev_run_summary *s) {
  char list[512] = "", name[32], pct[16];
  for (int b = 1; b < AEV_LIMIT_BITS; b++) {
    if (!(s->limit_time_s[b] > 0.0)) continue;
    size_t used = strlen(list);
    snprintf(list + used, sizeof list - used, "%s%s %s", used ? ", " : "",
             limit_name(b, name, sizeof name),
             share_text(s->limit_time_s[b], s->duration_s, pct, sizeof pct));
  }
  share_text(s->limited_time_s, s->duration_s, pct, sizeof pct);
  if (list[0])
    cli_line(fp, "time limited", "%s (%s)", pct, list);
  else
    cli_line(fp, "time limited", "%s", pct);
  if (s->limit_time_s[0] > 0.0)
    cli_line(fp, "driver pedal saturated", "%s",
             share_text(s->limit_time_s[0], s->duration_s, pct, sizeof pct));
}

void cli_summary_text(FILE *fp, const aev_run_summary *s) {
  double peak_kmh = s->cycle_max_speed_mps * AEV_KMH_PER_MPS;
  cli_line(fp, "battery energy out", "%.3f kWh",
           s->energy.terminal_out_j / J_PER_KWH);
  cli_line(fp, "regen energy in", "%.3f kWh",
           s->energy.terminal_in_j / J_PER_KWH);
  if (isfinite(s->wh_per_km))
    cli_line(fp, "net consumption", "%.1f Wh/km", s->wh_per_km);
  else
    cli_line(fp, "net consumption", "- (no distance driven)");
  cli_line(fp, "SoC", "%.4f -> %.4f (min %.4f)", s->soc_start, s->soc_end,
           s->soc_min);
  cli_line(fp, "speed error",
           "max %.2f km/h (%.2f %% of %.1f km/h peak), RMS %.2f km/h "
           "(%.2f %%)",
           s->max_error_mps * AEV_KMH_PER_MPS,
           percent(s->max_error_mps, s->cycle_max_speed_mps), peak_kmh,
           s->rms_error_mps * AEV_KMH_PER_MPS,
           percent(s->rms_error_mps, s->cycle_max_speed_mps));
  cli_line(fp, "EPA trace violations",
           "%d (%.1f s outside the +-2 mph / +-1 s band)", s->epa_violations,
           s->epa_time_outside_s);
  limits_text(fp, s);
}

void cli_limits_seen(FILE *fp, uint32_t flags) {
  char buf[256];
  aev_limit_format(flags, buf, sizeof buf);
  cli_line(fp, "limits seen", "%s", buf[0] ? buf : "none");
}

/* ---- JSON output ---- */

json_t *cli_json_real(double x) {
  return isfinite(x) ? json_real(x) : json_null();
}

json_t *cli_json_text(const char *s) {
  if (s == NULL) return json_null();
  json_t *j = json_string(s);
  if (j != NULL) return j;
  /* Not UTF-8 (a Windows-1252 file, say): each byte that is not part of a
   * valid sequence becomes U+FFFD, rather than the key going missing. */
  size_t len = strlen(s);
  char *out = malloc(3 * len + 1);
  if (out == NULL) return json_null();
  size_t o = 0;
  for (const unsigned char *p = (const unsigned char *)s; *p != '\0';) {
    size_t n = aev_utf8_sequence((const char *)p);
    if (n == 0) {
      memcpy(out + o, "\xEF\xBF\xBD", 3);
      o += 3;
      p++;
    } else {
      memcpy(out + o, p, n);
      o += n;
      p += n;
    }
  }
  out[o] = '\0';
  j = json_string(out);
  free(out);
  return j != NULL ? j : json_null();
}

static void set_real(json_t *o, const char *key, double x) {
  json_object_set_new(o, key, cli_json_real(x));
}

#define AEV_ENERGY_FIELDS(X)                                                   \
  X(chemical_j)                                                                \
  X(terminal_out_j)                                                            \
  X(terminal_in_j)                                                             \
  X(battery_loss_j)                                                            \
  X(aux_j)                                                                     \
  X(motor_elec_j)                                                              \
  X(motor_loss_j)                                                              \
  X(motor_mech_j)                                                              \
  X(transmission_loss_j)                                                       \
  X(wheel_j)                                                                   \
  X(wheel_drive_j)                                                             \
  X(wheel_regen_j)                                                             \
  X(friction_j)                                                                \
  X(rolling_j)                                                                 \
  X(aero_j)                                                                    \
  X(grade_j)                                                                   \
  X(kinetic_delta_j)

static json_t *energy_json(const aev_energy *e) {
  json_t *o = json_object();
#define ENERGY_SET_(field) set_real(o, #field, e->field);
  AEV_ENERGY_FIELDS(ENERGY_SET_)
#undef ENERGY_SET_
  return o;
}

json_t *cli_summary_json(const aev_run_summary *s) {
  json_t *o = json_object();
  json_t *limits = json_object();
  char name[32];
  double peak = s->cycle_max_speed_mps;
  set_real(o, "distance_km", s->distance_m / 1000.0);
  set_real(o, "duration_s", s->duration_s);
  set_real(o, "cycles", s->cycles);
  set_real(o, "energy_out_kwh", s->energy.terminal_out_j / J_PER_KWH);
  set_real(o, "regen_in_kwh", s->energy.terminal_in_j / J_PER_KWH);
  set_real(o, "wh_per_km", s->wh_per_km);
  set_real(o, "soc_start", s->soc_start);
  set_real(o, "soc_end", s->soc_end);
  set_real(o, "soc_min", s->soc_min);
  set_real(o, "max_error_kmh", s->max_error_mps * AEV_KMH_PER_MPS);
  set_real(o, "max_error_pct", percent(s->max_error_mps, peak));
  set_real(o, "rms_error_kmh", s->rms_error_mps * AEV_KMH_PER_MPS);
  set_real(o, "rms_error_pct", percent(s->rms_error_mps, peak));
  set_real(o, "max_speed_kmh", s->max_speed_mps * AEV_KMH_PER_MPS);
  set_real(o, "cycle_max_speed_kmh", peak * AEV_KMH_PER_MPS);
  json_object_set_new(o, "epa_violations", json_integer(s->epa_violations));
  set_real(o, "epa_time_outside_s", s->epa_time_outside_s);
  set_real(o, "limited_time_s", s->limited_time_s);
  set_real(o, "limited_share",
           s->duration_s > 0.0 ? s->limited_time_s / s->duration_s : 0.0);
  for (int b = 0; b < AEV_LIMIT_BITS; b++)
    set_real(limits, limit_name(b, name, sizeof name), s->limit_time_s[b]);
  json_object_set_new(o, "limit_time_s", limits);
  json_object_set_new(o, "energy_j", energy_json(&s->energy));
  json_object_set_new(o, "completed", json_boolean(s->completed));
  json_object_set_new(o, "stopped_by_soc", json_boolean(s->stopped_by_soc));
  return o;
}

json_t *cli_flags_json(uint32_t flags) {
  json_t *a = json_array();
  char name[32];
  for (int b = 0; b < AEV_LIMIT_BITS; b++)
    if (flags & (1u << b))
      json_array_append_new(a, cli_json_text(limit_name(b, name, sizeof name)));
  return a;
}

json_t *cli_accel_json(const aev_accel_result *r, double to_speed_mps) {
  json_t *o = json_object();
  set_real(o, "to_kmh", to_speed_mps * AEV_KMH_PER_MPS);
  json_object_set_new(o, "reached", json_boolean(r->reached));
  json_object_set_new(o, "time_s",
                      r->reached ? cli_json_real(r->time_s) : json_null());
  set_real(o, "distance_m", r->distance_m);
  set_real(o, "energy_kwh", r->energy_j / J_PER_KWH);
  json_object_set_new(o, "limits_seen", cli_flags_json(r->flags_seen));
  return o;
}

json_t *cli_topspeed_json(const aev_topspeed_result *r, double target_mps) {
  json_t *o = json_object();
  int reached = r->time_to_target_s >= 0.0;
  set_real(o, "target_kmh", target_mps * AEV_KMH_PER_MPS);
  set_real(o, "top_speed_kmh", r->top_speed_mps * AEV_KMH_PER_MPS);
  json_object_set_new(o, "time_to_top_s",
                      r->time_to_top_s >= 0.0 ? cli_json_real(r->time_to_top_s)
                                              : json_null());
  json_object_set_new(o, "target_reached", json_boolean(reached));
  json_object_set_new(o, "time_to_target_s",
                      reached ? cli_json_real(r->time_to_target_s)
                              : json_null());
  set_real(o, "analytic_top_speed_kmh",
           r->analytic_top_speed_mps * AEV_KMH_PER_MPS);
  json_object_set_new(o, "settled", json_boolean(r->settled));
  set_real(o, "last_second_gain_kmh",
           r->last_second_gain_mps * AEV_KMH_PER_MPS);
  json_object_set_new(o, "limits_seen", cli_flags_json(r->flags_seen));
  return o;
}

int cli_json_print(const cli_command *cmd, json_t *head, json_t *body) {
  int rc = 0;
  if (head && body) json_object_update(head, body);
  json_decref(body);
  if (!head || json_dumpf(head, stdout,
                          JSON_INDENT(2) | JSON_REAL_PRECISION(10) |
                              JSON_PRESERVE_ORDER) != 0) {
    cli_error(cmd, "cannot write the JSON output");
    rc = CLI_EXIT_RUN;
  } else {
    fputc('\n', stdout);
  }
  json_decref(head);
  return rc;
}
