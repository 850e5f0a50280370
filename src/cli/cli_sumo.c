/* cli_sumo.c - the SUMO scenario options shared by `aevsim sumo` and
 * `aevsim compare`: equipment rules, backend, run control, and the progress
 * bar. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

/* The signal that asked the run to stop (0: none). A signal handler can
 * only reach static storage: the CLI's is here, written by the handlers
 * (run_returned by the CLI once the run has returned) and read between
 * steps. */
static volatile sig_atomic_t stop_signal;

/* After the first signal the run ends its step and closes its outputs. A
 * SUMO that does not answer (a TraCI server stopped, or waiting for a
 * client that never comes) would hold aevsim in a socket read for ever: a
 * read the signal did not cut short because it came between two reads, or
 * the close's wait for SUMO's answer after a step it did cut short. So the
 * grace alarm cuts such waits short too: STOP_GRACE_S after the signal and
 * then every STOP_RECUT_S s, STOP_CUTS times in all, its handler just
 * returns, the wait in progress fails with EINTR, and the run goes on to
 * end as interrupted, with its outputs closed (a step cut short, then the
 * close: two cuts; a --connect whose TCP connect hangs: three). Only a run
 * still not returned STOP_LAST_S s after the last cut ends the process. */
#define STOP_GRACE_S 10
#define STOP_RECUT_S 3
#define STOP_CUTS 3
#define STOP_LAST_S 4
#define STOP_GIVE_UP_S                                                         \
  (STOP_GRACE_S + (STOP_CUTS - 1) * STOP_RECUT_S + STOP_LAST_S)

/* The grace alarms rung since the signal, and whether the run has returned
 * (an alarm then does nothing). */
static volatile sig_atomic_t grace_alarms;
static volatile sig_atomic_t run_returned;

/* What the end of the grace time says, one line per signal (SIGINT,
 * SIGTERM), made before the handlers are installed: the handler may only
 * write(2) it. The run's own message is not printed then. */
static char grace_line[2][384];
static size_t grace_len[2];

/* First SIGINT/SIGTERM: finish the step, close the outputs (marked
 * incomplete), exit 128 + signal. A second one ends the process at once, as
 * the default action would; so does the end of the grace time, after one
 * line that says so (the run has not come back to print its own). */
static void on_stop_signal(int sig) {
  if (stop_signal) {
    signal(sig, SIG_DFL);
    raise(sig);
    return;
  }
  stop_signal = sig;
  alarm(STOP_GRACE_S);
}

static void on_grace_over(int sig) {
  (void)sig;
  if (run_returned) return;
  if (grace_alarms < STOP_CUTS) {
    /* A cut: returning is the point (no SA_RESTART). */
    grace_alarms++;
    alarm(grace_alarms < STOP_CUTS ? STOP_RECUT_S : STOP_LAST_S);
    return;
  }
  int s = stop_signal ? (int)stop_signal : SIGTERM;
  int k = s == SIGTERM;
  ssize_t n = write(STDERR_FILENO, grace_line[k], grace_len[k]);
  (void)n; /* nothing to do if stderr is gone */
  signal(s, SIG_DFL);
  raise(s);
}

/* The grace line for each signal, after a progress bar's line if one is
 * drawn. */
static void make_grace_lines(const cli_command *cmd, int progress) {
  static const char *const names[2] = {"SIGINT", "SIGTERM"};
  for (int k = 0; k < 2; k++) {
    int n = snprintf(grace_line[k], sizeof grace_line[k],
                     "%saevsim %s: gave up waiting for SUMO %d s after %s "
                     "(the run did not end, though its waits for SUMO were "
                     "cut short from %d s on): the outputs, if any, end at "
                     "the last finished step; run.json says \"incomplete\" "
                     "if they were closed, \"running\" if not\n",
                     progress ? "\n" : "", cmd->name, STOP_GIVE_UP_S, names[k],
                     STOP_GRACE_S);
    if (n < 0) n = 0;
    if ((size_t)n >= sizeof grace_line[k]) n = (int)sizeof grace_line[k] - 1;
    grace_len[k] = (size_t)n;
  }
}

const char *cli_sumo_stop_name(void) {
  return stop_signal == SIGTERM ? "SIGTERM" : "SIGINT";
}

void cli_sumo_run_returned(void) {
  run_returned = 1;
  alarm(0);
}

static int stop_requested(void *user) {
  (void)user;
  return stop_signal != 0;
}

static void catch_stop_signals(aev_couple_options *o) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0; /* no SA_RESTART: a TraCI read returns at once */
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  sa.sa_handler = on_grace_over;
  sigaction(SIGALRM, &sa, NULL);
  o->should_stop = stop_requested;
  o->stop_user = NULL;
}

static const char *const backend_words[] = {"libsumo", "traci", NULL};
static const char *const empty_words[] = {"stop", "limp", "ignore", NULL};

static int add_rule(cli_sumo_args *a, aev_equip_kind kind, const char *spec) {
  if (a->o.n_rules >= CLI_MAX_RULES)
    return cli_usage_error(a->cmd, "at most %d --equip-* rules", CLI_MAX_RULES);
  a->rules[a->o.n_rules].kind = kind;
  a->rules[a->o.n_rules].spec = spec;
  a->o.n_rules++;
  return 0;
}

/* "HOST:PORT" (HOST may be empty: localhost). */
static int parse_connect(cli_sumo_args *a, const cli_option *opt,
                         const char *arg) {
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

int cli_sumo_option(cli_sumo_args *a, const cli_command *cmd,
                    const cli_option *opt, const char *arg, int *handled) {
  aev_couple_options *o = &a->o;
  *handled = 1;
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
  case CLI_OPT_SET:
    return cli_add_set(cmd, a->sets, &o->n_sets, arg);
  case CLI_OPT_SUMO_ARG:
    if (o->n_sumo_args >= CLI_MAX_SUMO_ARGS)
      return cli_usage_error(cmd, "at most %d --sumo-arg", CLI_MAX_SUMO_ARGS);
    a->sumo_args[o->n_sumo_args++] = arg;
    return 0;
  case CLI_OPT_QUIET:
    a->quiet = 1;
    return 0;
  case CLI_OPT_JSON:
    a->json = 1;
    return 0;
  default:
    *handled = 0;
    return 0;
  }
}

void cli_sumo_args_init(cli_sumo_args *a, const cli_command *cmd,
                        const char *outdir) {
  memset(a, 0, sizeof *a);
  a->cmd = cmd;
  aev_couple_options_init(&a->o);
  a->o.rules = a->rules;
  a->o.sumo_args = a->sumo_args;
  a->o.sets = a->sets;
  a->o.outdir = outdir;
}

int cli_sumo_prepare(cli_sumo_args *a) {
  if (!a->o.sumocfg && !a->o.connect_host)
    return cli_usage_error(a->cmd, "missing required option -c SUMOCFG (or "
                                   "--connect HOST:PORT)");
  if (a->o.connect_host && (a->o.gui || a->o.sumocfg))
    return cli_usage_error(a->cmd, "--connect talks to a running SUMO: it does "
                                   "not go with -c or --gui");
  if (a->o.client_order && !a->o.connect_host)
    return cli_usage_error(a->cmd, "--client-order needs --connect");
  if (a->o.gui && a->o.backend != AEV_BACKEND_TRACI)
    return cli_usage_error(a->cmd, "--gui needs the traci backend");
  for (int i = 0; a->o.end_s >= 0.0 && i < a->o.n_sumo_args; i++) {
    const char *w = a->o.sumo_args[i];
    /* SUMO's forms: --end V, --end=V, -e V, -e=V, -eV */
    if (!strcmp(w, "--end") || !strncmp(w, "--end=", 6) ||
        (w[0] == '-' && w[1] == 'e'))
      return cli_usage_error(a->cmd,
                             "the end is given twice, as --end and "
                             "as --sumo-arg %s: give one of them",
                             w);
  }
  for (int i = 0; a->o.seed_given && i < a->o.n_sumo_args; i++) {
    const char *w = a->o.sumo_args[i];
    if (!strcmp(w, "--seed") || !strncmp(w, "--seed=", 7))
      return cli_usage_error(a->cmd,
                             "SUMO's seed is given twice, as --seed (which "
                             "aevsim passes to SUMO) and as --sumo-arg %s: "
                             "give one of them",
                             w);
  }
  if (!a->o.vehicle && a->o.n_rules == 0)
    cli_error(a->cmd,
              "warning: no --vehicle and no --equip-* rule: only vTypes "
              "with an aev.vehicle parameter will be equipped");
  /* A SUMO started through TraCI validates its XML against SUMO_HOME. */
  if (!getenv("SUMO_HOME") && access("/usr/share/sumo", F_OK) == 0)
    setenv("SUMO_HOME", "/usr/share/sumo", 0);
  a->o.shim_path = getenv("AEVSIM_SUMO_SHIM");
  /* A TraCI peer that went away must give an error, not kill the process:
   * libtraci still writes its close command to the dead socket. */
  signal(SIGPIPE, SIG_IGN);
  if (!a->quiet && isatty(STDERR_FILENO))
    a->o.on_progress = cli_sumo_draw_progress;
  make_grace_lines(a->cmd, a->o.on_progress != NULL);
  catch_stop_signals(&a->o);

  return 0;
}

/* "t 1234/5400 s [#####.....]  51 %  running 830 (equipped 700)  612 steps/s
 * ETA 0:12" on one line of stderr, redrawn in place. */
void cli_sumo_draw_progress(void *user, const aev_couple_progress *p) {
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

int cli_sumo_exit_code(aev_status st) {
  switch (st) {
  case AEV_OK:
    return CLI_EXIT_OK;
  case AEV_ERR_ARGUMENT:
    return CLI_EXIT_USAGE;
  case AEV_ERR_IO:
  case AEV_ERR_PARSE:
  case AEV_ERR_MISSING:
  case AEV_ERR_RANGE:
  case AEV_ERR_UNKNOWN_CYCLE: /* compare's --cycles */
    return CLI_EXIT_INPUT;
  case AEV_ERR_INTERRUPTED:
    return 128 + (stop_signal ? (int)stop_signal : SIGINT);
  case AEV_ERR_NOMEM:
    return CLI_EXIT_INTERNAL;
  default:
    return CLI_EXIT_RUN;
  }
}

void cli_sumo_report_failure(const cli_sumo_args *a, aev_status st,
                             const aev_error *err,
                             const aev_couple_summary *s) {
  long steps = s->steps;
  if (st == AEV_ERR_INTERRUPTED && s->setup_interrupted) /* the call it cut */
    cli_error(a->cmd, "stopped by %s: %s", cli_sumo_stop_name(), err->message);
  else if (st == AEV_ERR_INTERRUPTED)
    cli_error(a->cmd, "%s by %s", err->message, cli_sumo_stop_name());
  else if (st == AEV_ERR_ARGUMENT) /* an option's value: a usage error */
    cli_usage_error(a->cmd, "%s", err->message);
  else
    cli_error(a->cmd, "%s", err->message);
  if (steps > 0)
    cli_error(a->cmd,
              "the outputs in %s end at the last finished step; run.json "
              "says \"incomplete\"",
              a->o.outdir ? a->o.outdir : ".");
}

void cli_sumo_warn_options(const cli_command *cmd, const aev_couple_options *o,
                           const aev_couple_summary *s) {
  if (s->steps > 0 && s->trace_period_s != o->trace_period_s)
    cli_error(cmd,
              "warning: --trace-period %g s is not a whole number of SUMO "
              "steps (%g s): samples were taken every %g s",
              o->trace_period_s, s->step_s, s->trace_period_s);
  if (s->undeclared_ids > 0)
    cli_error(cmd,
              "warning: --equip-ids: %ld id%s no vehicle, trip or flow "
              "member of the scenario's files, e.g. '%s': %s nothing unless "
              "another TraCI client adds %s",
              s->undeclared_ids, s->undeclared_ids == 1 ? " is" : "s are",
              s->undeclared_id,
              s->undeclared_ids == 1 ? "it equips" : "they equip",
              s->undeclared_ids == 1 ? "it" : "them");
  if (s->steps > 0 && s->step_s > CLI_DT_MAX_S)
    cli_error(cmd,
              "warning: SUMO's step, %g s, is longer than %g s, the longest "
              "--dt that cycle, paper and validate take: the powertrain ran "
              "at %g s steps, coarser than it is checked at (on "
              "scenarios/straight, 2 s steps move a trip's energy by up to "
              "2 %% from 0.1 s steps). Replay an exported cycle with --dt %g "
              "or less: "
              "SUMO's speed is linear within its step, so it drives the same "
              "speeds",
              s->step_s, CLI_DT_MAX_S, s->step_s, CLI_DT_MAX_S);
  if (s->pack_mismatches > 0)
    cli_error(cmd,
              "warning: SUMO's battery device capacity differs from the "
              "vehicle file's pack by more than %g %% for %ld equipped "
              "vehicle%s, e.g. '%s': maximumBatteryCapacity %.0f Wh, pack "
              "(capacity_ah x nominal_voltage_v) %.0f Wh. The pack counts "
              "(SoC, energy, stranding); the device is kept at SoC x its own "
              "capacity",
              100.0 * AEV_COUPLE_PACK_TOLERANCE, s->pack_mismatches,
              s->pack_mismatches == 1 ? "" : "s", s->pack_mismatch_id,
              s->pack_mismatch_device_wh, s->pack_mismatch_pack_wh);
  const aev_couple_soc_outside *low = &s->soc_below_floor;
  if (low->n > 0) {
    static const char *const then[] = {
        [AEV_EMPTY_STOP] = "stop: no traction, halted and stranded where it "
                           "departs (strandings.csv)",
        [AEV_EMPTY_LIMP] = "limp: it limps on the reserve below the floor, "
                           "down to SoC 0",
        [AEV_EMPTY_IGNORE] = "ignore: it drives on below the floor"};
    cli_error(cmd,
              "warning: SUMO's battery device charge is at or below the "
              "vehicle file's floor soc_min for %ld equipped vehicle%s, e.g. "
              "'%s' (vType '%s'): SoC %.4f, soc_min %g. Such a vehicle "
              "starts at that SoC, empty, and --on-empty applies from its "
              "departure: %s",
              low->n, low->n == 1 ? "" : "s", low->id, low->type_id, low->soc,
              low->limit, then[o->on_empty]);
  }
  const aev_couple_soc_outside *high = &s->soc_above_max;
  if (high->n > 0)
    cli_error(cmd,
              "warning: SUMO's battery device charge is above the vehicle "
              "file's soc_max for %ld equipped vehicle%s, e.g. '%s' (vType "
              "'%s'): SoC %.4f, soc_max %g. Such a vehicle starts at soc_max",
              high->n, high->n == 1 ? "" : "s", high->id, high->type_id,
              high->soc, high->limit);
}

void cli_sumo_print_sets(FILE *fp, const aev_couple_options *o) {
  if (o->n_sets == 0) return;
  fprintf(fp, "  %-24s ", "overrides");
  for (int i = 0; i < o->n_sets; i++)
    fprintf(fp, "%s%s", i ? ", " : "", o->sets[i]);
  fputs(" (every vehicle file)\n", fp);
}

json_t *cli_sumo_sets_json(const aev_couple_options *o) {
  json_t *a = json_array();
  for (int i = 0; i < o->n_sets; i++)
    json_array_append_new(a, cli_json_text(o->sets[i]));
  return a;
}
