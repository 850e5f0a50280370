/* main.c - the aevsim command line: finds the subcommand and hands it the
 * rest of argv. The commands themselves live in cmd_*.c. */
#include <stdio.h>
#include <string.h>

#include "cli.h"

static const cli_command *const commands[] = {
    &cli_cmd_cycle,    &cli_cmd_range,    &cli_cmd_accel,
    &cli_cmd_topspeed, &cli_cmd_paper,    &cli_cmd_sumo,
    &cli_cmd_compare,  &cli_cmd_validate, &cli_cmd_plot};
#define N_COMMANDS (sizeof commands / sizeof commands[0])

static const cli_command *find_command(const char *name) {
  for (size_t i = 0; i < N_COMMANDS; i++)
    if (strcmp(commands[i]->name, name) == 0) return commands[i];
  return NULL;
}

static void print_usage(FILE *fp) {
  fprintf(fp, "Usage: aevsim <command> [options]\n\n"
              "Simulates a battery electric vehicle's longitudinal powertrain "
              "on drive cycles,\nin the experiments of the paper, in SUMO "
              "traffic, and against EPA\ndynamometer results.\n\n"
              "Commands:\n");
  for (size_t i = 0; i < N_COMMANDS; i++)
    fprintf(fp, "  %-10s %s\n", commands[i]->name, commands[i]->summary);
  fprintf(fp, "\nOptions:\n"
              "  -h, --help  print this help and exit\n"
              "  --version   print the version and exit\n\n"
              "Run 'aevsim <command> --help' for the options of a command.\n"
              "Example:\n"
              "  aevsim cycle --vehicle vehicles/paper-aev.xml --cycle udds\n");
}

/* "aevsim: WHAT 'ARG'" (or just WHAT) and the hint; returns the exit code. */
static int top_usage_error(const char *what, const char *arg) {
  if (arg)
    fprintf(stderr, "aevsim: %s '%s'\n", what, arg);
  else
    fprintf(stderr, "aevsim: %s\n", what);
  fprintf(stderr, "Try 'aevsim --help'.\n");
  return CLI_EXIT_USAGE;
}

static int dispatch(int argc, char **argv) {
  if (argc < 2) return top_usage_error("missing command", NULL);
  const char *name = argv[1];
  if (strcmp(name, "-h") == 0 || strcmp(name, "--help") == 0 ||
      (strcmp(name, "help") == 0 && argc == 2)) {
    print_usage(stdout);
    return CLI_EXIT_OK;
  }
  if (strcmp(name, "--version") == 0) {
    printf("aevsim %s\n", CLI_VERSION);
    return CLI_EXIT_OK;
  }
  if (strcmp(name, "help") == 0) { /* aevsim help CMD */
    const cli_command *cmd = find_command(argv[2]);
    if (!cmd) return top_usage_error("unknown command", argv[2]);
    cli_print_help(cmd, stdout);
    return CLI_EXIT_OK;
  }
  const cli_command *cmd = find_command(name);
  if (!cmd)
    return top_usage_error(
        name[0] == '-' ? "unknown option" : "unknown command", name);
  return cmd->run(cmd, argc - 1, argv + 1);
}

int main(int argc, char **argv) {
  int rc = dispatch(argc, argv);
  if (fflush(stdout) != 0 || ferror(stdout)) {
    fprintf(stderr, "aevsim: cannot write the output\n");
    if (rc == CLI_EXIT_OK) rc = CLI_EXIT_RUN;
  }
  return rc;
}
