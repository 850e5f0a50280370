/* cli/cli.h - private to the aevsim tool: the command table, option parsing
 * driven by one option list per command (it makes both the getopt_long table
 * and the --help text), number parsing with range checks, loading with error
 * printing, and the summary printers shared by the subcommands.
 *
 * Every helper that can fail prints its message ("aevsim CMD: ...") itself and
 * returns the process exit status to use, so a command reads as a sequence
 * of `if ((rc = step(...)) != 0) return rc;`. */
#ifndef AEV_CLI_H
#define AEV_CLI_H

#include <stdint.h>
#include <stdio.h>

#include <jansson.h>

#include "aev/couple.h"
#include "aev/cycle.h"
#include "aev/sim.h"
#include "aev/status.h"
#include "aev/trace.h"
#include "aev/vehicle.h"

#define CLI_VERSION "0.1.0"

/* Exit statuses. */
enum {
  CLI_EXIT_OK = 0,
  CLI_EXIT_RUN = 1,     /* the run failed or stopped early */
  CLI_EXIT_USAGE = 2,   /* bad command line */
  CLI_EXIT_INPUT = 3,   /* an input file or value is wrong (docs/errors.md) */
  CLI_EXIT_INTERNAL = 4 /* out of memory, or a bug: please report it */
};

/* Option ids (getopt_long return values); 'h' is --help / -h. */
enum {
  CLI_OPT_HELP = 'h',
  CLI_OPT_VEHICLE = 256,
  CLI_OPT_CYCLE,
  CLI_OPT_DRIVER,
  CLI_OPT_REPEAT,
  CLI_OPT_NO_REGEN,
  CLI_OPT_DT,
  CLI_OPT_UNIT,
  CLI_OPT_SOC_START,
  CLI_OPT_SOC_END,
  CLI_OPT_TRACE,
  CLI_OPT_JSON,
  CLI_OPT_TO_KMH,
  CLI_OPT_MAX_TIME,
  CLI_OPT_TARGET_KMH,
  CLI_OPT_TIME,
  CLI_OPT_SET,
  CLI_OPT_BACKEND,
  CLI_OPT_GUI,
  CLI_OPT_CONNECT,
  CLI_OPT_CLIENT_ORDER,
  CLI_OPT_OUTDIR,
  CLI_OPT_TRACE_PERIOD,
  CLI_OPT_END,
  CLI_OPT_ON_EMPTY,
  CLI_OPT_LIMP_KMH,
  CLI_OPT_COLOR_BY_SOC,
  CLI_OPT_SEED,
  CLI_OPT_EQUIP_TYPE,
  CLI_OPT_EQUIP_PROB,
  CLI_OPT_EQUIP_IDS,
  CLI_OPT_SUMO_ARG,
  CLI_OPT_QUIET,
  CLI_OPT_EXPORT_CYCLES,
  CLI_OPT_CYCLES,
  CLI_OPT_CYCLE_DT,
  CLI_OPT_MIN_TRIP_KM,
  CLI_OPT_SOC_SAMPLE,
  CLI_OPT_BOOTSTRAP,
  CLI_OPT_NO_PLOTS,
  CLI_OPT_EPA,
  CLI_OPT_TRAIN,
  CLI_OPT_ASSUMPTIONS,
  CLI_OPT_FIT,
  CLI_OPT_CROSS_VALIDATE,
  CLI_OPT_BASELINE,
  CLI_OPT_Y,
  CLI_OPT_X,
  CLI_OPT_IDS,
  CLI_OPT_MAX_LINES,
  CLI_OPT_TITLE,
  CLI_OPT_WIDTH,
  CLI_OPT_HEIGHT,
  CLI_OPT_OUT,
  CLI_OPT_POINTS,
  CLI_OPT_CONFIG = 'c' /* letters are also short options */
};

typedef struct {
  const char *name; /* long name without "--" */
  int id;           /* CLI_OPT_* */
  const char *arg;  /* metavariable in the help, NULL for a flag */
  const char *help;
  const char *def; /* default shown in the help; "required" if none */
} cli_option;

#define CLI_MAX_OPTIONS 40

typedef struct cli_command cli_command;
struct cli_command {
  const char *name;     /* "cycle" */
  const char *summary;  /* one line for `aevsim --help` */
  const char *synopsis; /* after "aevsim NAME " in the usage line */
  const char *description;
  const cli_option *options; /* ends with a {NULL} entry; no --help needed */
  const char *example;       /* one or more lines, each a full command */
  int (*run)(const cli_command *cmd, int argc, char **argv);
};

extern const cli_command cli_cmd_cycle;
extern const cli_command cli_cmd_range;
extern const cli_command cli_cmd_accel;
extern const cli_command cli_cmd_topspeed;
extern const cli_command cli_cmd_paper;
extern const cli_command cli_cmd_sumo;
extern const cli_command cli_cmd_compare;
extern const cli_command cli_cmd_validate;
extern const cli_command cli_cmd_plot;

/* ---- the SUMO scenario options (cli_sumo.c), shared by sumo and compare */

#define CLI_MAX_RULES 64
#define CLI_MAX_SUMO_ARGS 32
#define CLI_MAX_SETS 32

typedef struct {
  aev_couple_options o;
  aev_equip_rule rules[CLI_MAX_RULES];
  const char *sumo_args[CLI_MAX_SUMO_ARGS];
  const char *sets[CLI_MAX_SETS]; /* --set, applied to every vehicle file */
  char host[256];
  int json, quiet;
  const cli_command *cmd;
} cli_sumo_args;

void cli_sumo_args_init(cli_sumo_args *a, const cli_command *cmd,
                        const char *outdir);
/* Handles the options of CLI_SUMO_OPTIONS (and --json); *handled = 0 for any
 * other option, which the caller handles. */
int cli_sumo_option(cli_sumo_args *a, const cli_command *cmd,
                    const cli_option *opt, const char *arg, int *handled);
/* Checks the combination, sets SUMO_HOME, the shim path, SIGPIPE and the
 * progress bar. 0 or an exit status. */
int cli_sumo_prepare(cli_sumo_args *a);
void cli_sumo_draw_progress(void *user, const aev_couple_progress *p);
/* Prints a failed run's message (and, for a run that got going, where its
 * incomplete outputs are); s is the run's summary. */
void cli_sumo_report_failure(const cli_sumo_args *a, aev_status st,
                             const aev_error *err, const aev_couple_summary *s);
/* The exit status for an aev_couple_run status. */
int cli_sumo_exit_code(aev_status st);
/* Call once the coupled run has returned: a stop signal's grace time (the
 * run must end within it or the process is ended) no longer applies. */
void cli_sumo_run_returned(void);
/* "SIGTERM" or "SIGINT": the signal that asked the run to stop. */
const char *cli_sumo_stop_name(void);
/* The --set overrides: an "overrides" line of the text summary (none
 * without any), and a JSON array of them. */
void cli_sumo_print_sets(FILE *fp, const aev_couple_options *o);
/* Warnings on stderr about the options of a run that did not do quite
 * what they said: --equip-ids named ids no scenario file has;
 * --trace-period was not a whole number of SUMO steps (rounded). */
void cli_sumo_warn_options(const cli_command *cmd, const aev_couple_options *o,
                           const aev_couple_summary *s);
json_t *cli_sumo_sets_json(const aev_couple_options *o);

/* The option-list entries of the scenario options. */
/* CLI_SUMO_OPTIONS_WITH(VEHICLE_HELP, VEHICLE_DEFAULT): --vehicle's text
 * differs (aevsim compare needs it, aevsim sumo does not). */
#define CLI_SUMO_OPTIONS                                                       \
  CLI_SUMO_OPTIONS_WITH(                                                       \
      "equip every passenger-class vehicle with this vehicle file", "none")
#define CLI_SUMO_OPTIONS_WITH(vehicle_help, vehicle_default)                   \
  {"config", CLI_OPT_CONFIG, "SUMOCFG", "the SUMO scenario to run",            \
   "required unless --connect"},                                               \
      {"vehicle", CLI_OPT_VEHICLE, "FILE", vehicle_help, vehicle_default},     \
      {"equip-type", CLI_OPT_EQUIP_TYPE, "ID=FILE",                            \
       "equip vehicles of vType or vTypeDistribution ID (repeatable; rules "   \
       "are "                                                                  \
       "tried in order, first match wins)",                                    \
       "none"},                                                                \
      {"equip-prob", CLI_OPT_EQUIP_PROB, "P=FILE",                             \
       "equip each vehicle with probability P, decided by --seed and its id "  \
       "(repeatable)",                                                         \
       "none"},                                                                \
      {"equip-ids", CLI_OPT_EQUIP_IDS, "A,B,...=FILE",                         \
       "equip these vehicle ids (repeatable)", "none"},                        \
      {"seed", CLI_OPT_SEED, "N",                                              \
       "seed of --equip-prob; when given, also passed to SUMO as --seed",      \
       "42 for --equip-prob; SUMO keeps its own"},                             \
      {"backend", CLI_OPT_BACKEND, "libsumo|traci",                            \
       "libsumo runs SUMO in this process; traci starts sumo and talks TCP",   \
       "libsumo"},                                                             \
      {"gui", CLI_OPT_GUI, NULL, "run in sumo-gui (implies --backend traci)",  \
       "off"},                                                                 \
      {"connect", CLI_OPT_CONNECT, "HOST:PORT",                                \
       "attach to a SUMO already running with --remote-port (traci)", "none"}, \
      {"client-order", CLI_OPT_CLIENT_ORDER, "N",                              \
       "TraCI client order for multi-client set-ups (with --connect)",         \
       "unset"},                                                               \
      {"trace-period", CLI_OPT_TRACE_PERIOD, "S",                              \
       "sample period of soc-trace.csv and battery.xml, a whole number of "    \
       "SUMO steps (else rounded to one, with a warning); 0 = every step",     \
       "1"},                                                                   \
      {"end", CLI_OPT_END, "S",                                                \
       "stop at this simulated time, as SUMO's --end",                         \
       "the scenario's end, or when all vehicles have arrived"},               \
      {"on-empty", CLI_OPT_ON_EMPTY, "stop|limp|ignore",                       \
       "at the SoC floor: stop = brake to a halt and stay stranded; limp = "   \
       "drive on at --limp-kmh from a reserve down to SoC 0; ignore = drive "  \
       "on "                                                                   \
       "(SoC goes below the floor, recorded)",                                 \
       "stop"},                                                                \
      {"limp-kmh", CLI_OPT_LIMP_KMH, "K", "speed cap in limp mode", "20"},     \
      {"color-by-soc", CLI_OPT_COLOR_BY_SOC, NULL,                             \
       "colour equipped vehicles from red (empty) to green (full) for "        \
       "sumo-gui",                                                             \
       "off"},                                                                 \
      {"set", CLI_OPT_SET, "KEY=VALUE",                                        \
       "override a parameter of every vehicle file, e.g. "                     \
       "battery.capacity_ah=100 (repeatable; keys as in "                      \
       "docs/vehicle-format.md)",                                              \
       "none"},                                                                \
      {"sumo-arg", CLI_OPT_SUMO_ARG, "ARG",                                    \
       "pass ARG on to SUMO (repeatable), e.g. --sumo-arg=--time-to-teleport " \
       "--sumo-arg=-1",                                                        \
       "none"},                                                                \
  {                                                                            \
    "quiet", CLI_OPT_QUIET, NULL, "no progress bar on stderr", "off"           \
  }

/* ---- messages and options ---- */

/* Prints "aevsim CMD: message" on stderr. */
void cli_error(const cli_command *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Prints "aevsim CMD: message" and "Try 'aevsim CMD --help'." on stderr and
 * returns CLI_EXIT_USAGE. */
int cli_usage_error(const cli_command *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Writes the command's --help text. */
void cli_print_help(const cli_command *cmd, FILE *fp);

/* Called once per option given, in order. Returns 0 or an exit status. */
typedef int (*cli_option_fn)(void *ctx, const cli_command *cmd,
                             const cli_option *opt, const char *arg);

/* Parses argv[1..] (argv[0] is the command name) against cmd->options.
 * Returns 0 to go on, -1 after printing --help (exit 0), or an exit status
 * after printing a usage error. Positional arguments are rejected. */
int cli_parse(const cli_command *cmd, int argc, char **argv, cli_option_fn fn,
              void *ctx);
/* The same for a command that takes up to max_pos arguments besides its
 * options (in any order): they go to pos[0..*n_pos-1]. */
int cli_parse_args(const cli_command *cmd, int argc, char **argv,
                   cli_option_fn fn, void *ctx, const char **pos, int max_pos,
                   int *n_pos);

/* Number parsing with full-string and range checks: prints a usage error
 * naming the option and returns CLI_EXIT_USAGE on failure, 0 on success.
 * lo_open: the lower bound itself is excluded. */
int cli_parse_double(const cli_command *cmd, const cli_option *opt,
                     const char *arg, double lo, int lo_open, double hi,
                     double *out);
int cli_parse_int(const cli_command *cmd, const cli_option *opt,
                  const char *arg, long lo, long hi, int *out);
/* One of the NULL-terminated words; *out = its index. */
int cli_parse_word(const cli_command *cmd, const cli_option *opt,
                   const char *arg, const char *const *words, int *out);

/* ---- options shared by several commands ---- */

#define CLI_DT_DEFAULT_S 0.1
#define CLI_DT_MAX_S 1.0

/* Table entries of the options below, the same in every command. */
#define CLI_OPTION_VEHICLE                                                     \
  {                                                                            \
    "vehicle", CLI_OPT_VEHICLE, "FILE", "vehicle definition file in XML",      \
        "required"                                                             \
  }
#define CLI_OPTION_DT                                                          \
  { "dt", CLI_OPT_DT, "S", "time step in seconds, > 0 and <= 1", "0.1" }
#define CLI_OPTION_TRACE                                                       \
  {                                                                            \
    "trace", CLI_OPT_TRACE, "FILE",                                            \
        "write one CSV row per step to FILE ('-' = stdout, the summary then "  \
        "on stderr; not with --json)",                                         \
        "none"                                                                 \
  }
#define CLI_OPTION_JSON                                                        \
  {                                                                            \
    "json", CLI_OPT_JSON, NULL, "print one JSON object instead of the text",   \
        "text"                                                                 \
  }

#define CLI_OPTION_SET                                                         \
  {                                                                            \
    "set", CLI_OPT_SET, "KEY=VALUE",                                           \
        "override a vehicle parameter, e.g. transmission.gear_ratio=7.5 "      \
        "(repeatable; keys as in docs/vehicle-format.md)",                     \
        "none"                                                                 \
  }

#define CLI_OPTION_END                                                         \
  { NULL, 0, NULL, NULL, NULL }
/* The tail of every run command's table. */
#define CLI_OPTIONS_OUTPUT                                                     \
  CLI_OPTION_SET, CLI_OPTION_TRACE, CLI_OPTION_JSON, CLI_OPTION_END

/* The options common to the run commands, with their parsed values. */
typedef struct {
  const char *vehicle; /* path */
  double dt_s;
  const char *trace; /* path, "-" = stdout, NULL = none */
  int json;
  const char *sets[CLI_MAX_SETS]; /* "key=value" overrides, in order */
  int n_sets;
} cli_common_args;

/* Adds a --set KEY=VALUE to sets (at most CLI_MAX_SETS). 0 or an exit
 * status. */
int cli_add_set(const cli_command *cmd, const char **sets, int *n,
                const char *arg);
/* Handles CLI_OPT_VEHICLE, _DT, _SET, _TRACE and _JSON; *handled says whether
 * id was one of them. Returns 0 or an exit status. */
int cli_common_option(cli_common_args *a, const cli_command *cmd,
                      const cli_option *opt, const char *arg, int *handled);
/* A cli_option_fn for commands with only these options; ctx is a
 * cli_common_args. */
int cli_common_only(void *ctx, const cli_command *cmd, const cli_option *opt,
                    const char *arg);
/* Checks --vehicle is given and --trace - does not meet --json. */
int cli_common_check(const cli_common_args *a, const cli_command *cmd);

/* ---- loading and traces ---- */

/* Loads a->vehicle and applies the --set overrides in order. A load failure
 * prints the library's message and returns CLI_EXIT_INPUT; a bad override is
 * a usage error. */
int cli_load_vehicle(const cli_command *cmd, const cli_common_args *a,
                     aev_vehicle *v);
/* Warns on stderr when dt_s is above the PI driver's stability limit. */
void cli_warn_pi_dt(const cli_command *cmd, const aev_vehicle *v, double dt_s);

/* What the warnings about a loaded cycle look at: taken from the aev_cycle
 * by cli_load_cycle, or from what aev_compare_run reports of each cycle
 * (aev_compare_cycle), so that both commands warn alike. */
typedef struct {
  const char *given;     /* the name or path as given */
  const char *name;      /* the cycle's: a built-in's, or the path */
  int builtin;           /* a built-in cycle, not a CSV file */
  const char *dt_option; /* the option that set dt_s ("--dt") */
  double dt_s, duration_s, source_duration_s;
  double first_speed_mps, last_speed_mps, max_speed_mps;
} cli_cycle_facts;

/* Warns on stderr about a cycle as loaded: a built-in name that is also a
 * file here; a tail shorter than dt that resampling dropped; for a CSV
 * file, one not from rest to rest, or one faster than road cycles go (a
 * speed column in km/h or mph read as m/s). */
void cli_warn_cycle(const cli_command *cmd, const cli_cycle_facts *f);
/* Warns when a run that did not reach the SoC floor drove less than half
 * the scheduled_m of cycle name: the vehicle cannot follow it (too weak,
 * or a value in the wrong unit). limited_share: of the time, 0 to 1. */
void cli_warn_cycle_not_followed(const cli_command *cmd, const char *name,
                                 double driven_m, double scheduled_m,
                                 double limited_share);

/* Where the text summary goes: stderr when the trace is written to stdout
 * (--trace -), so that stdout stays one CSV; else stdout. */
FILE *cli_text_out(const cli_common_args *a);
/* Re-validates a vehicle changed by options; a failure is a usage error. */
int cli_check_vehicle(const cli_command *cmd, const aev_vehicle *v,
                      const char *path);
/* name is a built-in cycle or else a CSV file in unit (AEV_UNIT_AUTO: the
 * file's; any other unit with a built-in cycle is warned about). */
int cli_load_cycle(const cli_command *cmd, const char *name,
                   aev_speed_unit unit, double dt_s, aev_cycle **out);

/* Opens path (NULL: *t = NULL, nothing to do) for a run at step dt_s.
 * Returns CLI_EXIT_RUN with a message naming the path on failure. */
int cli_trace_open(const cli_command *cmd, const char *path, double dt_s,
                   aev_trace **t);

/* An output must not replace an input: 1 when a and b name one existing
 * file (the same device and inode, so links and other spellings count). */
int cli_same_file(const char *a, const char *b);
/* 1 when path's folder is the existing folder dir. */
int cli_file_in_dir(const char *path, const char *dir);
/* A usage error (exit 2) when the output out (given as out_opt) is the
 * input in (given as in_opt); 0 otherwise or when either is NULL. */
int cli_refuse_clobber(const cli_command *cmd, const char *out_opt,
                       const char *out, const char *in_opt, const char *in);
/* The same for the files NAMES (NULL-terminated) inside the folder outdir. */
int cli_refuse_clobber_in(const cli_command *cmd, const char *outdir,
                          const char *const *names, const char *in_opt,
                          const char *in);
/* Closes *t (if any) and reports a failure; returns 0 or CLI_EXIT_RUN. */
int cli_trace_close(const cli_command *cmd, aev_trace **t);

/* The step callback for an optional trace (NULL when t is NULL); the user
 * pointer to pass with it is t. */
aev_step_fn cli_trace_fn(const aev_trace *t);

/* Maps the status of a run to an exit code and prints err if it failed. */
int cli_run_status(const cli_command *cmd, aev_status st, const aev_error *err);

/* ---- output ---- */

const char *cli_driver_name(aev_driver_kind d); /* "pi" or "exact" */

/* Prints one "  label                    value" line. */
void cli_line(FILE *fp, const char *label, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* The lines common to cycle and range summaries: energies, consumption,
 * SoC, speed error, EPA band and limited time. */
void cli_summary_text(FILE *fp, const aev_run_summary *s);
/* "limits seen   torque|motor_power" (or "none"). */
void cli_limits_seen(FILE *fp, uint32_t flags);

/* A JSON number, or null when x is not finite. */
json_t *cli_json_real(double x);
/* A JSON string of s (null for NULL); bytes that are not UTF-8 become
 * U+FFFD, so that a text from a user's file is never dropped. */
json_t *cli_json_text(const char *s);
/* Every field of a run summary, in the units of the text output. */
json_t *cli_summary_json(const aev_run_summary *s);
json_t *cli_accel_json(const aev_accel_result *r, double to_speed_mps);
json_t *cli_topspeed_json(const aev_topspeed_result *r, double target_mps);
json_t *cli_flags_json(uint32_t flags);
/* Adds the members of body (may be NULL) to head, writes head to stdout
 * (indented) and releases both; returns 0 or CLI_EXIT_RUN. */
int cli_json_print(const cli_command *cmd, json_t *head, json_t *body);

#endif
