/* SPDX-License-Identifier: GPL-3.0-or-later */
/* common.c: what every subcommand shares: messages, argument parsing, case loading, exit statuses, stop signals */
#define _POSIX_C_SOURCE 200809L

#include <cjson/cJSON.h>
#include <ctype.h>
#include <math.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

void cli_error(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("geardyn: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

/* each distinct warning once per process: a command may build the same model twice (checked
   before the outputs are touched, then run), and a sweep's points share their warnings */
void cli_warn(void *ctx, const char *message) {
  enum { SEEN_MAX = 64 };
  static unsigned long long seen[SEEN_MAX];
  static int nseen;
  static atomic_flag lock = ATOMIC_FLAG_INIT; /* sweeps warn from their threads */
  (void)ctx;
  unsigned long long h = 1469598103934665603ULL; /* FNV-1a */
  for (const unsigned char *p = (const unsigned char *)message; *p; p++)
    h = (h ^ *p) * 1099511628211ULL;
  while (atomic_flag_test_and_set(&lock)) {
  }
  int dup = 0;
  for (int i = 0; i < nseen && !dup; i++) dup = seen[i] == h;
  if (!dup) {
    if (nseen < SEEN_MAX) seen[nseen++] = h;
    fprintf(stderr, "geardyn: warning: %s\n", message);
  }
  atomic_flag_clear(&lock);
}

int cli_load_case(const char *path, char **sets, int nsets, gd_case *c) {
  gd_error err = {0};
  err.warn = cli_warn;

  /* the built-in default, then the file, then each --set in order, then the whole check */
  gd_case_default(c);
  if (path && gd_case_load(c, path, &err) != GD_OK) {
    cli_error("%s", err.msg);
    return CLI_USAGE;
  }
  for (int i = 0; i < nsets; i++) {
    if (gd_case_set(c, sets[i], &err) != GD_OK) {
      cli_error("%s", err.msg);
      return CLI_USAGE;
    }
  }
  if (gd_case_validate(c, &err) != GD_OK) {
    cli_error("%s", err.msg);
    return CLI_USAGE;
  }
  return CLI_OK;
}

int cli_exit_status(int code) {
  switch (code) {
    case GD_OK:
      return CLI_OK;
    case GD_EINTERRUPT:
      return CLI_INTERRUPTED;
    /* refused before any work starts */
    case GD_EINVAL:
    case GD_ERANGE:
    case GD_EFORMAT:
    case GD_EGEOMETRY:
    case GD_EEXIST:
    case GD_EOUTDIR:
    case GD_EUNSUP:
      return CLI_USAGE;
    /* failures during the run */
    default:
      return CLI_FAIL;
  }
}

/* ---- the arguments every command shares ---- */

void cli_args_free(cli_args *a) {
  if (!a) return;
  free(a->sets);
  free(a->pos);
  memset(a, 0, sizeof *a);
}

/* the option of opts that arg names (its value after '=' in *inline_value), or NULL */
static const cli_opt *find_opt(const cli_opt *opts, const char *arg, const char **inline_value) {
  *inline_value = NULL;
  for (const cli_opt *o = opts; o && o->name; o++) {
    bool with_value = o->value || o->take;
    size_t n = strlen(o->name);
    if (strcmp(arg, o->name) == 0 || (o->alias && strcmp(arg, o->alias) == 0)) return o;
    if (with_value && strncmp(arg, o->name, n) == 0 && arg[n] == '=') {
      *inline_value = arg + n + 1;
      return o;
    }
  }
  return NULL;
}

/* an argument that is an option, not a value: "-x", "--x", but not "-" or a negative number */
static bool looks_like_option(const char *s) {
  return s[0] == '-' && s[1] != '\0' && !isdigit((unsigned char)s[1]) && s[1] != '.';
}

int cli_parse_args(const char *command, int argc, char **argv, unsigned shared, int max_pos,
                   const char *pos_name, const cli_opt *opts, void *user, cli_args *a) {
  memset(a, 0, sizeof *a);
  a->sets = calloc((size_t)argc + 1, sizeof *a->sets);
  a->pos = calloc((size_t)argc + 1, sizeof *a->pos);
  if (!a->sets || !a->pos) {
    cli_error("%s: out of memory", command);
    return CLI_USAGE;
  }
  bool options_done = false;
  for (int i = 1; i < argc; i++) {
    const char *s = argv[i];
    /* positional arguments: anything not starting with '-' ("-" alone too), all after "--" */
    if (options_done || s[0] != '-' || s[1] == '\0') {
      if (a->npos >= max_pos) {
        if (max_pos == 0)
          return cli_usage_error(command, "takes no %s ('%s')", pos_name, s);
        if (max_pos == 1)
          return cli_usage_error(command, "takes at most one %s, got 2 or more ('%s', '%s')",
                                 pos_name, a->pos[0], s);
        return cli_usage_error(command, "takes at most %d %s", max_pos, pos_name);
      }
      a->pos[a->npos++] = s;
      continue;
    }
    if (strcmp(s, "--") == 0) {
      options_done = true;
      continue;
    }
    if (strcmp(s, "-h") == 0 || strcmp(s, "--help") == 0) {
      cli_print_help(command);
      return CLI_HELP_SHOWN;
    }
    /* the shared options */
    if ((shared & CLI_ARGS_JSON) && strcmp(s, "--json") == 0) {
      a->json = true;
      continue;
    }
    if ((shared & CLI_ARGS_SET) && (strcmp(s, "--set") == 0 || strncmp(s, "--set=", 6) == 0)) {
      const char *v = s[5] == '=' ? s + 6 : (i + 1 < argc ? argv[++i] : NULL);
      if (!v) return cli_usage_error(command, "option %s needs a value", s);
      if (!*v) return cli_usage_error(command, "--set needs KEY=VALUE");
      /* "--set KEY VALUE" would take VALUE for the CASE: refuse it here, in the words of
         gd_case_set's refusal, with the assignment meant (without a next argument the
         library's own check refuses it) */
      if (!strchr(v, '=') && i + 1 < argc && !looks_like_option(argv[i + 1]))
        return cli_usage_error(command, "--set: \"%s\": expected section.key=value, e.g. %s=%s",
                               v, v, argv[i + 1]);
      a->sets[a->nsets++] = (char *)v;
      continue;
    }
    /* the command's own */
    const char *v = NULL;
    const cli_opt *o = find_opt(opts, s, &v);
    if (!o) return cli_usage_error(command, "unknown option %s", s);
    if (!o->value && !o->take) {
      if (o->flag) *o->flag = true;
      continue;
    }
    if (!v) {
      if (i + 1 >= argc)
        return o->what ? cli_usage_error(command, "%s needs %s", s, o->what)
                       : cli_usage_error(command, "option %s needs a value", s);
      /* the next argument is itself a long option: a careless "-o --force" would otherwise run
         into a directory named "--force". A value that starts with "--" can still be given as
         NAME=VALUE (or a path as ./--x) */
      const char *nx = argv[i + 1];
      if (nx[0] == '-' && nx[1] == '-' && nx[2] != '\0')
        return cli_usage_error(command, "%s needs %s, got the option %s (a value that starts "
                               "with -- is given as %s=VALUE)", s,
                               o->what ? o->what : "a value", nx, o->name);
      v = argv[++i];
    }
    if (o->value) *o->value = v;
    if (o->take) {
      int rc = o->take(user, o->name, v);
      if (rc != CLI_OK) return rc;
    }
  }
  return CLI_OK;
}

int cli_args_case(const cli_args *a, gd_case *c) {
  return cli_load_case(a->npos > 0 ? a->pos[0] : NULL, a->sets, a->nsets, c);
}

int cli_case_command(const char *command, int argc, char **argv, const cli_opt *own, bool *json,
                     gd_case **out) {
  *out = NULL;
  cli_args args;
  int status = cli_parse_args(command, argc, argv, CLI_ARGS_SET | CLI_ARGS_JSON, 1, "CASE file",
                              own, NULL, &args);
  if (json) *json = args.json;
  /* the case is large (paths, line table): on the heap */
  gd_case *c = status == CLI_OK ? malloc(sizeof *c) : NULL;
  if (status == CLI_OK && !c) {
    cli_error("%s: out of memory", command);
    status = CLI_FAIL;
  }
  if (status == CLI_OK) status = cli_args_case(&args, c);
  cli_args_free(&args);
  if (status != CLI_OK) {
    free(c);
    return status;
  }
  *out = c;
  return CLI_OK;
}

/* ---- stop signals ---- */

static volatile sig_atomic_t stop_flag = 0;

static void on_stop_signal(int sig) {
  (void)sig;
  stop_flag = 1;
}

volatile sig_atomic_t *cli_catch_stop_signals(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  return &stop_flag;
}

volatile sig_atomic_t *cli_stop_flag(void) { return &stop_flag; }

double cli_json_number(const cJSON *o, const char *key) {
  const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
  return cJSON_IsNumber(v) ? v->valuedouble : (double)NAN;
}
