/* SPDX-License-Identifier: GPL-3.0-or-later */
/* cli.h: what the subcommands of the geardyn program share (parsing helpers, exit codes) */
#ifndef GEARDYN_CLI_CLI_H_
#define GEARDYN_CLI_CLI_H_

#include <signal.h>
#include <stdbool.h>
#include <stdio.h>

#include <geardyn/geardyn.h>

/* exit statuses (README, "Commands"; doc/geardyn.1, EXIT STATUS) */
enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2, CLI_INTERRUPTED = 130 };

/* every subcommand: argv[0] is the subcommand name; returns an exit status */
typedef int (*cli_command_fn)(int argc, char **argv);

int cmd_init(int argc, char **argv);
int cmd_geometry(int argc, char **argv);
int cmd_stiffness(int argc, char **argv);
int cmd_modes(int argc, char **argv);
int cmd_simulate(int argc, char **argv);
int cmd_analyze(int argc, char **argv);
int cmd_report(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_orbit(int argc, char **argv);
int cmd_continue(int argc, char **argv);

/* print "geardyn: MESSAGE" to stderr */
void cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* warning sink for gd_error.warn: prints "geardyn: warning: MESSAGE" */
void cli_warn(void *ctx, const char *message);

/* load the case: the built-in default, then CASE (if given), then each --set in order.
   Prints the error and returns CLI_USAGE on failure, CLI_OK otherwise. */
int cli_load_case(const char *path, char **sets, int nsets, gd_case *c);

/* ---- the arguments every command shares (cli_parse_args) ---- */

/* an option of one command besides the shared ones: "--name V", "--name=V" or "ALIAS V" */
typedef struct cli_opt {
  const char *name;     /* long form, e.g. "--force"; NULL ends a table */
  const char *alias;    /* short form, e.g. "-o", or NULL */
  bool *flag;           /* an option without a value: set to true */
  const char **value;   /* an option with a value: the last one given */
  /* an option with a value that may repeat or depends on order: called for each (after
     flag/value), returns CLI_OK or CLI_USAGE after printing the error */
  int (*take)(void *user, const char *name, const char *value);
  const char *what;     /* nullable: the value in "NAME needs WHAT" (else "option NAME needs
                           a value") */
} cli_opt;

/* which shared options a command takes */
enum { CLI_ARGS_SET = 1u, CLI_ARGS_JSON = 2u };

/* cli_parse_args returned after printing the command's help: exit with CLI_OK */
enum { CLI_HELP_SHOWN = -1 };

/* what cli_parse_args collected; the strings point into argv */
typedef struct cli_args {
  char **sets;          /* --set KEY=VALUE (or --set=KEY=VALUE), in the order given */
  int nsets;
  bool json;            /* --json */
  const char **pos;     /* positional arguments: CASE, OUTDIR... */
  int npos;
} cli_args;

/* parse argv[1..] of command: -h/--help (prints the help, returns CLI_HELP_SHOWN), the
   shared options named in `shared`, the command's own options in opts (nullable, ends at
   name NULL; user goes to their take), and at most max_pos positional arguments called
   pos_name in messages ("--" ends the options). Returns CLI_OK, CLI_HELP_SHOWN, or
   CLI_USAGE after printing the usage error. Free a with cli_args_free in every case. */
int cli_parse_args(const char *command, int argc, char **argv, unsigned shared, int max_pos,
                   const char *pos_name, const cli_opt *opts, void *user, cli_args *a);
void cli_args_free(cli_args *a);

/* the case of a command that takes [CASE] [--set KEY=VALUE]...: cli_load_case of a's
   positional CASE (if any) and sets */
int cli_args_case(const cli_args *a, gd_case *c);

/* the front of a command taking [CASE] [--set KEY=VALUE]... [--json] and its own options
   (nullable): parse, then load the case into *c (free() it). Returns CLI_OK with *c set,
   CLI_HELP_SHOWN after printing the help, or an exit status after printing the error */
int cli_case_command(const char *command, int argc, char **argv, const cli_opt *own, bool *json,
                     gd_case **c);

/* SIGINT and SIGTERM only raise the returned flag from now on (a run stops at its next
   step with valid outputs) */
volatile sig_atomic_t *cli_catch_stop_signals(void);
/* the number of the library's JSON object o by key, or NaN where it is null or missing (a
   value JSON cannot hold, an eigenvalue not found) */
struct cJSON;
double cli_json_number(const struct cJSON *o, const char *key);

/* the flag cli_catch_stop_signals's handlers set (0 until a handler is installed and a
   signal comes), for a library call that starts catching them midway */
volatile sig_atomic_t *cli_stop_flag(void);

/* exit status for a library status code: 0, 1 (run-time failure), 2 (refused), 130 */
int cli_exit_status(int code);

/* help text of a command of the synopsis (help.c), NULL if there is no such command */
const char *cli_help_text(const char *command);

/* the one-line summary of a command, NULL if there is no such command */
const char *cli_help_summary(const char *command);

/* the program's usage summary (every command with its one-line summary) */
void cli_usage(FILE *out);

/* print the help of a command to stdout and return CLI_OK (for each command's --help) */
int cli_print_help(const char *command);

/* the usage error of a command: "geardyn: COMMAND: MESSAGE" plus a pointer to its help;
   returns CLI_USAGE */
int cli_usage_error(const char *command, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#endif
