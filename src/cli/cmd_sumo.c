/* cmd_sumo.c - `aevsim sumo`: the powertrain attached to the vehicles of a
 * SUMO scenario (libsumo in this process by default, or TraCI). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "aev/couple.h"
#include "cli.h"

#define MAX_RULES 64
#define MAX_SUMO_ARGS 32

typedef struct {
  aev_couple_options o;
  aev_equip_rule rules[MAX_RULES];
  const char *sumo_args[MAX_SUMO_ARGS];
  char host[256];
  int json, quiet;
  const cli_command *cmd;
} sumo_args;

static const char *const backend_words[] = {"libsumo", "traci", NULL};
static const char *const empty_words[] = {"stop", "limp", "ignore", NULL};

static int add_rule(sumo_args *a, aev_equip_kind kind, const char *spec) {
  if (a->o.n_rules >= MAX_RULES)
    return cli_usage_error(a->cmd, "at most %d --equip-* rules", MAX_RULES);
  a->rules[a->o.n_rules].kind = kind;
  a->rules[a->o.n_rules].spec = spec;
  a->o.n_rules++;
  return 0;
}

/* "HOST:PORT" (HOST may be empty: localhost). */
static int parse_connect(sumo_args *a, const cli_option *opt, const char *arg) {
  const char *colon = strrchr(arg, ':');
  double port;
  if (!colon)
    return cli_usage_error(a->cmd, "--connect %s: expected HOST:PORT", arg);
  size_t len = (size_t)(colon - arg);
  if (len >= sizeof a->host)
    return cli_usage_error(a->cmd, "--connect %s: host name too long", arg);
  memcpy(a->host, arg, len);
  a->host[len] = '\0';
  if (!len) strcpy(a->host, "localhost");
  int rc = cli_parse_double(a->cmd, opt, colon + 1, 1.0, 0, 65535.0, &port);
  if (rc != 0) return rc;
  if (port != floor(port))
    return cli_usage_error(a->cmd, "--connect %s: port must be a whole number",
                           arg);
  a->o.connect_host = a->host;
  a->o.connect_port = (int)port;
  a->o.backend = AEV_BACKEND_TRACI;
  return 0;
}

static int on_option(void *ctx, const cli_command *cmd, const cli_option *opt,
                     const char *arg) {
  sumo_args *a = ctx;
  aev_couple_options *o = &a->o;
  int i, rc;
  double x;
  switch (opt->id) {
  case CLI_OPT_CONFIG:
    o->sumocfg = arg;
    return 0;
  case CLI_OPT_VEHICLE:
    o->vehicle = arg;
    return 0;
  case CLI_OPT_EQUIP_TYPE:
    return add_rule(a, AEV_EQUIP_BY_TYPE, arg);
  case CLI_OPT_EQUIP_PROB:
    return add_rule(a, AEV_EQUIP_BY_PROB, arg);
  case CLI_OPT_EQUIP_IDS:
    return add_rule(a, AEV_EQUIP_BY_IDS, arg);
  case CLI_OPT_SEED:
    rc = cli_parse_double(cmd, opt, arg, 0.0, 0, 4294967295.0, &x);
    if (rc == 0 && x != floor(x))
      return cli_usage_error(cmd, "--seed %s: must be a whole number", arg);
    o->seed = (uint64_t)x;
    o->seed_given = 1;
    return rc;
  case CLI_OPT_BACKEND:
    rc = cli_parse_word(cmd, opt, arg, backend_words, &i);
    o->backend = i == 1 ? AEV_BACKEND_TRACI : AEV_BACKEND_LIBSUMO;
    return rc;
  case CLI_OPT_GUI:
    o->gui = 1;
    o->backend = AEV_BACKEND_TRACI;
    return 0;
  case CLI_OPT_CONNECT:
    return parse_connect(a, opt, arg);
  case CLI_OPT_CLIENT_ORDER:
    return cli_parse_int(cmd, opt, arg, 1, 1000, &o->client_order);
  case CLI_OPT_OUTDIR:
    if (!arg[0]) return cli_usage_error(cmd, "--outdir: empty path");
    o->outdir = arg;
    return 0;
  case CLI_OPT_TRACE_PERIOD:
    return cli_parse_double(cmd, opt, arg, 0.0, 0, 86400.0, &o->trace_period_s);
  case CLI_OPT_END:
    return cli_parse_double(cmd, opt, arg, 0.0, 1, 1e9, &o->end_s);
  case CLI_OPT_ON_EMPTY:
    rc = cli_parse_word(cmd, opt, arg, empty_words, &i);
    o->on_empty = (aev_empty_policy)i;
    return rc;
  case CLI_OPT_LIMP_KMH:
    rc = cli_parse_double(cmd, opt, arg, 0.0, 1, 200.0, &x);
    o->limp_speed_mps = x / 3.6;
    return rc;
  case CLI_OPT_COLOR_BY_SOC:
    o->color_by_soc = 1;
    return 0;
  case CLI_OPT_SUMO_ARG:
    if (o->n_sumo_args >= MAX_SUMO_ARGS)
      return cli_usage_error(cmd, "at most %d --sumo-arg", MAX_SUMO_ARGS);
    a->sumo_args[o->n_sumo_args++] = arg;
    return 0;
  case CLI_OPT_QUIET:
    a->quiet = 1;
    return 0;
  case CLI_OPT_JSON:
    a->json = 1;
    return 0;
  default:
    return cli_usage_error(cmd, "option '--%s' is not handled", opt->name);
  }
}

/* "t 1234/5400 s [#####.....]  51 %  running 830 (equipped 700)  612 steps/s
 * ETA 0:12" on one line of stderr, redrawn in place. */
static void draw_progress(void *user, const aev_couple_progress *p) {
  (void)user;
  double rate = p->wall_s > 0.0 ? (double)p->steps / p->wall_s : 0.0;
  if (p->end_s > 0.0) {
    double f = p->time_s / p->end_s;
    char bar[21];
    int full = (int)(20.0 * (f > 1.0 ? 1.0 : f));
    for (int i = 0; i < 20; i++)
      bar[i] = i < full ? '#' : '.';
    bar[20] = '\0';
    double eta = f > 0.0 ? p->wall_s * (1.0 - f) / f : 0.0;
    fprintf(stderr,
            "\r  t %.0f/%.0f s [%s] %3.0f %%  running %d (equipped %d)  "
            "%.0f steps/s  ETA %d:%02d ",
            p->time_s, p->end_s, bar, 100.0 * f, p->running, p->equipped, rate,
            (int)eta / 60, (int)eta % 60);
  } else {
    fprintf(stderr, "\r  t %.0f s  running %d (equipped %d)  %.0f steps/s ",
            p->time_s, p->running, p->equipped, rate);
  }
}

static void print_text(const sumo_args *a, const aev_couple_summary *s) {
  const aev_couple_options *o = &a->o;
  double rate = s->wall_s > 0.0 ? (double)s->steps / s->wall_s : 0.0;
  printf("aevsim sumo: %s with %s%s, %.0f s simulated in %.1f s (%.0f "
         "steps/s)%s\n",
         o->connect_host ? "a running SUMO" : o->sumocfg,
         s->backend[0] ? s->backend : "-", o->gui ? " (sumo-gui)" : "",
         s->time_s, s->wall_s, rate, s->completed ? "" : " - INCOMPLETE");
  cli_line(stdout, "vehicles",
           "%ld departed, %ld equipped, %ld of them "
           "arrived",
           s->vehicles_seen, s->vehicles_equipped, s->vehicles_arrived);
  cli_line(stdout, "most at once", "%d running, %d equipped", s->max_running,
           s->max_equipped);
  cli_line(stdout, "distance (equipped)", "%.2f km", s->distance_km);
  cli_line(stdout, "battery energy out", "%.3f kWh", s->energy_out_kwh);
  cli_line(stdout, "regen energy in", "%.3f kWh", s->energy_in_kwh);
  if (s->distance_km > 0.0)
    cli_line(stdout, "net consumption", "%.1f Wh/km",
             1000.0 * (s->energy_out_kwh - s->energy_in_kwh) / s->distance_km);
  if (isfinite(s->soc_min)) cli_line(stdout, "lowest SoC", "%.4f", s->soc_min);
  cli_line(stdout, "SoC-floor events", "%d", s->strandings);
  cli_line(stdout, "teleported by SUMO", "%d", s->teleports);
  cli_line(stdout, "time at a limit",
           "%.1f %% of equipped vehicle-time "
           "(%ld limit commands sent)",
           100.0 * s->limited_share, s->limit_commands);
  cli_line(stdout, "outputs",
           "%s/{soc-trace.csv, battery.xml, vehicles.csv, "
           "strandings.csv}",
           o->outdir);
}

static int print_json(const sumo_args *a, const aev_couple_summary *s) {
  const aev_couple_options *o = &a->o;
  json_t *j = json_pack("{s:s?, s:s, s:b, s:b, s:s}", "sumocfg", o->sumocfg,
                        "backend", s->backend, "gui", o->gui, "completed",
                        s->completed, "outdir", o->outdir);
  json_object_set_new(j, "time_s", cli_json_real(s->time_s));
  json_object_set_new(j, "wall_s", cli_json_real(s->wall_s));
  json_object_set_new(j, "steps", json_integer(s->steps));
  json_object_set_new(j, "vehicles_departed", json_integer(s->vehicles_seen));
  json_object_set_new(j, "vehicles_equipped",
                      json_integer(s->vehicles_equipped));
  json_object_set_new(j, "vehicles_arrived", json_integer(s->vehicles_arrived));
  json_object_set_new(j, "max_running", json_integer(s->max_running));
  json_object_set_new(j, "max_equipped", json_integer(s->max_equipped));
  json_object_set_new(j, "distance_km", cli_json_real(s->distance_km));
  json_object_set_new(j, "energy_out_kwh", cli_json_real(s->energy_out_kwh));
  json_object_set_new(j, "energy_in_kwh", cli_json_real(s->energy_in_kwh));
  json_object_set_new(j, "soc_min", cli_json_real(s->soc_min));
  json_object_set_new(j, "soc_floor_events", json_integer(s->strandings));
  json_object_set_new(j, "teleports", json_integer(s->teleports));
  json_object_set_new(j, "limited_share", cli_json_real(s->limited_share));
  json_object_set_new(j, "limit_commands", json_integer(s->limit_commands));
  return cli_json_print(a->cmd, j, NULL);
}

static int exit_code(aev_status st) {
  switch (st) {
  case AEV_OK:
    return CLI_EXIT_OK;
  case AEV_ERR_ARGUMENT:
    return CLI_EXIT_USAGE;
  case AEV_ERR_IO:
  case AEV_ERR_PARSE:
  case AEV_ERR_MISSING:
  case AEV_ERR_RANGE:
    return CLI_EXIT_INPUT;
  default:
    return CLI_EXIT_RUN;
  }
}

static int sumo_main(const cli_command *cmd, int argc, char **argv) {
  sumo_args a;
  aev_couple_summary s;
  aev_error err = {AEV_OK, ""};
  memset(&a, 0, sizeof a);
  a.cmd = cmd;
  aev_couple_options_init(&a.o);
  a.o.rules = a.rules;
  a.o.sumo_args = a.sumo_args;
  a.o.outdir = "out/sumo";
  int rc = cli_parse(cmd, argc, argv, on_option, &a);
  if (rc != 0) return rc < 0 ? 0 : rc;
  if (!a.o.sumocfg && !a.o.connect_host)
    return cli_usage_error(cmd, "missing required option -c SUMOCFG (or "
                                "--connect HOST:PORT)");
  if (a.o.connect_host && (a.o.gui || a.o.sumocfg))
    return cli_usage_error(cmd, "--connect talks to a running SUMO: it does "
                                "not go with -c or --gui");
  if (a.o.client_order && !a.o.connect_host)
    return cli_usage_error(cmd, "--client-order needs --connect");
  if (a.o.gui && a.o.backend != AEV_BACKEND_TRACI)
    return cli_usage_error(cmd, "--gui needs the traci backend");
  if (!a.o.vehicle && a.o.n_rules == 0)
    cli_error(cmd, "warning: no --vehicle and no --equip-* rule: only vTypes "
                   "with an aev.vehicle parameter will be equipped");
  /* A SUMO started through TraCI validates its XML against SUMO_HOME. */
  if (!getenv("SUMO_HOME") && access("/usr/share/sumo", F_OK) == 0)
    setenv("SUMO_HOME", "/usr/share/sumo", 0);
  a.o.shim_path = getenv("AEVSIM_SUMO_SHIM");
  /* A TraCI peer that went away must give an error, not kill the process:
   * libtraci still writes its close command to the dead socket. */
  signal(SIGPIPE, SIG_IGN);
  if (!a.quiet && isatty(STDERR_FILENO)) a.o.on_progress = draw_progress;

  aev_status st = aev_couple_run(&a.o, &s, &err);
  if (a.o.on_progress) fprintf(stderr, "\r%*s\r", 100, "");
  if (st != AEV_OK) cli_error(cmd, "%s", err.message);
  int out_rc = 0;
  /* The summary is printed whenever the run got going. */
  if (s.steps > 0 || st == AEV_OK) {
    if (a.json)
      out_rc = print_json(&a, &s);
    else
      print_text(&a, &s);
  }
  if (st == AEV_OK && s.vehicles_equipped == 0)
    cli_error(cmd, "warning: no vehicle was equipped");
  return st != AEV_OK ? exit_code(st) : out_rc;
}

static const cli_option sumo_options[] = {
    {"config", CLI_OPT_CONFIG, "SUMOCFG", "the SUMO scenario to run",
     "required unless --connect"},
    {"vehicle", CLI_OPT_VEHICLE, "FILE",
     "equip every passenger-class vehicle with this vehicle file", "none"},
    {"equip-type", CLI_OPT_EQUIP_TYPE, "ID=FILE",
     "equip vehicles of vType or vTypeDistribution ID (repeatable; rules are "
     "tried in order, first match wins)",
     "none"},
    {"equip-prob", CLI_OPT_EQUIP_PROB, "P=FILE",
     "equip each vehicle with probability P, decided by --seed and its id "
     "(repeatable)",
     "none"},
    {"equip-ids", CLI_OPT_EQUIP_IDS, "A,B,...=FILE",
     "equip these vehicle ids (repeatable)", "none"},
    {"seed", CLI_OPT_SEED, "N",
     "seed of --equip-prob; when given, also passed to SUMO as --seed",
     "42 for --equip-prob; SUMO keeps its own"},
    {"backend", CLI_OPT_BACKEND, "libsumo|traci",
     "libsumo runs SUMO in this process; traci starts sumo and talks TCP",
     "libsumo"},
    {"gui", CLI_OPT_GUI, NULL, "run in sumo-gui (implies --backend traci)",
     "off"},
    {"connect", CLI_OPT_CONNECT, "HOST:PORT",
     "attach to a SUMO already running with --remote-port (traci)", "none"},
    {"client-order", CLI_OPT_CLIENT_ORDER, "N",
     "TraCI client order for multi-client set-ups (with --connect)", "unset"},
    {"outdir", CLI_OPT_OUTDIR, "DIR",
     "where soc-trace.csv, battery.xml, vehicles.csv and strandings.csv go",
     "out/sumo"},
    {"trace-period", CLI_OPT_TRACE_PERIOD, "S",
     "sample period of soc-trace.csv and battery.xml; 0 = every step", "1"},
    {"end", CLI_OPT_END, "S", "stop at this simulated time",
     "the scenario's end, or when all vehicles have arrived"},
    {"on-empty", CLI_OPT_ON_EMPTY, "stop|limp|ignore",
     "at the SoC floor: stop = brake to a halt and stay stranded; limp = "
     "drive on at --limp-kmh from a reserve down to SoC 0; ignore = drive on "
     "(SoC goes below the floor, recorded)",
     "stop"},
    {"limp-kmh", CLI_OPT_LIMP_KMH, "K", "speed cap in limp mode", "20"},
    {"color-by-soc", CLI_OPT_COLOR_BY_SOC, NULL,
     "colour equipped vehicles from red (empty) to green (full) for sumo-gui",
     "off"},
    {"sumo-arg", CLI_OPT_SUMO_ARG, "ARG",
     "pass ARG on to SUMO (repeatable), e.g. --sumo-arg=--time-to-teleport "
     "--sumo-arg=-1",
     "none"},
    {"quiet", CLI_OPT_QUIET, NULL, "no progress bar on stderr", "off"},
    CLI_OPTION_JSON,
    CLI_OPTION_END};

const cli_command cli_cmd_sumo = {
    "sumo",
    "run a SUMO scenario with the powertrain on its vehicles",
    "-c SUMOCFG (--vehicle FILE | --equip-* RULE...) [options]",
    "Runs a SUMO scenario (libsumo in this process, or TraCI) with the "
    "powertrain attached to the equipped vehicles. Each step, each equipped "
    "vehicle's powertrain runs on the speed and slope SUMO realised, and "
    "sends back its acceleration and braking limits for the next step "
    "(setAccel/setDecel, only when they change), a speed cap at its top "
    "speed, and its SoC (vehicle parameter aev.soc, and SUMO's battery "
    "device if the vehicle has one). Writes per-vehicle SoC traces as it "
    "goes. Rules: --equip-* in the order given, then a vType parameter "
    "aev.vehicle=FILE in the scenario's files, then --vehicle for "
    "passenger cars.",
    sumo_options,
    "  aevsim sumo -c scenarios/grid/grid.sumocfg --vehicle "
    "vehicles/paper-aev.xml --outdir out/grid\n"
    "  aevsim sumo -c scenarios/grid/grid.sumocfg --equip-type "
    "mix=vehicles/paper-aev.xml --equip-prob 0.5=my-ev.xml --seed 7\n"
    "  aevsim sumo -c scenarios/corridor/corridor.sumocfg --vehicle "
    "vehicles/paper-aev.xml --gui --color-by-soc",
    sumo_main};
