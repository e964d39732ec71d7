/* SPDX-License-Identifier: GPL-3.0-or-later */
/* cmd_continue.c: "geardyn continue": the branch of the gear pair's periodic orbits through a
   numeric case key (gd_continue_case), its stability, folds, period doublings,
   Neimark-Sacker and grazing points, into OUTDIR/branch.csv (one row per point, written as
   it comes) and OUTDIR/branch.json */
#define _POSIX_C_SOURCE 200809L

#include <cjson/cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cli.h"
#include "orbit_common.h"

typedef struct cont_args {
  const char *param, *from, *to, *step, *max_points, *periods, *outdir;
  bool force, quiet;
} cont_args;

/* the outputs as the branch comes: OUTDIR/branch.csv and the table's lines */
typedef struct cli_branch {
  const cont_args *a;
  FILE *csv;
  char csv_path[4096];
  bool print;
  bool start_failed; /* OUTDIR or branch.csv could not be made (after the message) */
} cli_branch;

/* a number that has to be all of text, finite: CLI_OK or CLI_USAGE after the message */
static int parse_number(const char *option, const char *text, double *v) {
  char *end = NULL;
  errno = 0;
  *v = strtod(text, &end);
  if (end == text || *end || errno == ERANGE || !isfinite(*v))
    return cli_usage_error("continue", "%s: must be a finite number, got '%s'", option, text);
  return CLI_OK;
}

/* once the first orbit is found: OUTDIR, branch.csv with its header, the table's heading,
   and the stop signals caught from here on */
static int on_start(void *ctx, gd_error *err) {
  cli_branch *b = ctx;
  if (gd_fs_make_dirs(b->a->outdir, err) != GD_OK) {
    cli_error("%s", err->msg);
    b->start_failed = true;
    return err->code;
  }
  snprintf(b->csv_path, sizeof b->csv_path, "%s/branch.csv", b->a->outdir);
  b->csv = fopen(b->csv_path, "w");
  if (!b->csv || fputs("param,arclength,mean_speed,stable,max_abs_multiplier,dynamic_factor,"
                       "dte_rms,h_min,h_max,contact_loss_fraction,label\n", b->csv) < 0) {
    cli_error("%s: cannot write: %s", b->csv_path, strerror(errno));
    b->start_failed = true;
    return GD_EIO;
  }
  cli_catch_stop_signals();
  if (b->print)
    printf("point  %14s  %-8s %12s  %9s  %12s  %3s  %s\n", b->a->param, "", "max |mu|",
           "dyn.fact.", "h_min [m]", "it", "label");
  return GD_OK;
}

/* each point: its row of branch.csv, a line on stdout */
static int on_point(void *ctx, const gd_continue_case_point *p, gd_error *err) {
  cli_branch *b = ctx;
  if (fputs(p->csv_row, b->csv) < 0 || fflush(b->csv) != 0 || ferror(b->csv)) {
    snprintf(err->msg, sizeof err->msg, "%.400s: cannot write: %s", b->csv_path,
             strerror(errno));
    err->code = GD_EIO;
    return GD_EIO;
  }
  if (b->print) {
    printf("%5d  %14.9g  %-8s %12.9f  %9.6f  %12.5g  %3d  %s\n", p->index, p->param,
           p->orbit->stable ? "stable" : "unstable", p->orbit->max_abs_multiplier,
           p->measures->dynamic_factor, p->measures->h_min, p->orbit->iterations,
           p->label_name);
    fflush(stdout);
  }
  return 0;
}

/* OUTDIR before any work: a directory that can be written and holds no branch (unless
   --force), or a path that gd_fs_make_dirs can create later */
static int check_outdir(const char *outdir, bool force) {
  struct stat st;
  if (stat(outdir, &st) != 0) {
    if (errno == ENOENT) return CLI_OK;
    cli_error("%s: %s", outdir, strerror(errno));
    return CLI_USAGE;
  }
  if (!S_ISDIR(st.st_mode)) {
    cli_error("%s: exists and is not a directory; give a directory", outdir);
    return CLI_USAGE;
  }
  if (access(outdir, W_OK | X_OK) != 0) {
    cli_error("%s: directory is not writable", outdir);
    return CLI_USAGE;
  }
  static const char *const names[] = {"branch.csv", "branch.json"};
  for (int i = 0; i < 2 && !force; i++) {
    char p[4096];
    snprintf(p, sizeof p, "%s/%s", outdir, names[i]);
    if (access(p, F_OK) == 0) {
      cli_error("%s: already holds a branch (%s); use --force to replace it", outdir, names[i]);
      return CLI_USAGE;
    }
  }
  return CLI_OK;
}

/* the arguments besides the case: CLI_OK or CLI_USAGE after the message */
static int check_args(const cont_args *a, double *from, double *to, double *step,
                      int *max_points, int *periods) {
  if (!a->param) return cli_usage_error("continue", "--param KEY is required");
  if (!a->from) return cli_usage_error("continue", "--from A is required");
  if (!a->to) return cli_usage_error("continue", "--to B is required");
  if (!a->outdir) return cli_usage_error("continue", "-o OUTDIR is required");
  if (parse_number("--from", a->from, from) || parse_number("--to", a->to, to))
    return CLI_USAGE;
  if (*from == *to)
    return cli_usage_error("continue", "--from and --to: must differ, both are %.17g", *from);
  *step = 0.0;
  if (a->step) {
    if (parse_number("--step", a->step, step)) return CLI_USAGE;
    if (!(*step > 0.0) || *step > fabs(*to - *from))
      return cli_usage_error("continue", "--step: must be > 0 and at most |B - A| = %.17g, "
                             "got '%s'", fabs(*to - *from), a->step);
  }
  *max_points = 1000;
  if (a->max_points) {
    char *end = NULL;
    long n = strtol(a->max_points, &end, 10);
    if (end == a->max_points || *end || n < 2 || n > 1000000)
      return cli_usage_error("continue", "--max-points: must be an integer from 2 to 1000000, "
                             "got '%s'", a->max_points);
    *max_points = (int)n;
  }
  return cli_orbit_periods("continue", a->periods, periods);
}

/* the labelled points of branch.json's array key */
static void print_labels(const char *what, const cJSON *j, const char *key) {
  const cJSON *arr = cJSON_GetObjectItemCaseSensitive(j, key), *e;
  printf("%-17s%d", what, cJSON_GetArraySize(arr));
  int i = 0;
  cJSON_ArrayForEach(e, arr) {
    printf("%s%.9g (dynamic factor %.4f)", i++ ? ", " : ": at ", cli_json_number(e, "param"),
           cli_json_number(e, "dynamic_factor"));
  }
  putchar('\n');
}

/* the summary of branch.json's object j */
static void print_summary(const cont_args *a, const cJSON *j) {
  const cJSON *st = cJSON_GetObjectItemCaseSensitive(j, "status");
  int points = (int)cli_json_number(j, "points");
  int stable = (int)cli_json_number(j, "stable_points");
  printf("branch           %s from %s to %s: %s\n", a->param, a->from, a->to,
         cJSON_IsString(st) ? st->valuestring : "");
  printf("points           %d (%d stable, %d unstable)\n", points, stable, points - stable);
  print_labels("folds", j, "folds");
  print_labels("period doublings", j, "period_doublings");
  print_labels("neimark-sacker", j, "neimark_sacker");
  print_labels("grazings", j, "grazings");
  printf("newton           %lld corrector iterations of the points; %lld flows with the "
         "sensitivity, %lld without\n", (long long)cli_json_number(j, "newton_iterations"),
         (long long)cli_json_number(j, "flows_with_sensitivity"),
         (long long)cli_json_number(j, "flows"));
  printf("wall time        %.3f s\n", cli_json_number(j, "wall_time"));
  printf("outputs          %s/{branch.csv,branch.json}\n", a->outdir);
}

int cmd_continue(int argc, char **argv) {
  cont_args a;
  memset(&a, 0, sizeof a);
  const cli_opt own[] = {{"--param", NULL, NULL, &a.param, NULL, "a KEY"},
                         {"--from", NULL, NULL, &a.from, NULL, "A"},
                         {"--to", NULL, NULL, &a.to, NULL, "B"},
                         {"--step", NULL, NULL, &a.step, NULL, "S"},
                         {"--max-points", NULL, NULL, &a.max_points, NULL, "N"},
                         {"--periods", NULL, NULL, &a.periods, NULL, "N"},
                         {"--output", "-o", NULL, &a.outdir, NULL, "OUTDIR"},
                         {"--force", NULL, &a.force, NULL, NULL, NULL},
                         {"--quiet", "-q", &a.quiet, NULL, NULL, NULL},
                         {NULL, NULL, NULL, NULL, NULL, NULL}};
  bool json = false;
  gd_case *c = NULL;
  int status = cli_case_command("continue", argc, argv, own, &json, &c);
  if (status != CLI_OK) return status == CLI_HELP_SHOWN ? CLI_OK : status;
  double from = 0, to = 0, step = 0;
  int max_points = 0, periods = 1;
  char *text = NULL;
  cli_branch b = {.a = &a, .print = !json && !a.quiet};
  gd_continue_case_opts opts;
  gd_continue_case_opts_default(&opts);
  gd_continue_case_result res;
  gd_error err = {0};
  err.warn = cli_warn;
  /* refused before any work: the options, the key and both ends of its range, the gear
     pair's periodic steady state, OUTDIR */
  status = check_args(&a, &from, &to, &step, &max_points, &periods);
  if (status != CLI_OK) goto out;
  double v;
  if (gd_case_get_number(c, a.param, &v, &err) != GD_OK) {
    status = cli_usage_error("continue", "--param %s: not a numeric case key (%s)", a.param,
                             err.msg);
    goto out;
  }
  opts.step = step;
  opts.max_points = max_points;
  opts.periods = periods;
  opts.stop = cli_stop_flag();
  opts.start = on_start;
  opts.point = on_point;
  opts.ctx = &b;
  int rc = gd_continue_case_check(c, a.param, from, to, &opts, &err);
  if (rc != GD_OK) {
    cli_error("%s", err.msg);
    status = cli_exit_status(rc);
    goto out;
  }
  status = check_outdir(a.outdir, a.force);
  if (status != CLI_OK) goto out;

  rc = gd_continue_case(c, a.param, from, to, &opts, &res, &text, NULL, &err);
  if (b.csv && fclose(b.csv) != 0 && rc == GD_OK) {
    cli_error("%s: cannot write: %s", b.csv_path, strerror(errno));
    rc = GD_EIO;
  }
  b.csv = NULL;
  if (!text) { /* no branch: no first orbit, OUTDIR not made, or out of memory */
    if (!b.start_failed) cli_error("%s", err.msg);
    status = cli_exit_status(rc);
    goto out;
  }
  char json_path[4096];
  snprintf(json_path, sizeof json_path, "%s/branch.json", a.outdir);
  if (cli_write_text_file(json_path, text) != CLI_OK && rc == GD_OK) rc = GD_EIO;
  if (strcmp(res.status, "complete") != 0)
    cli_error("continue: the branch ended (%s) after %d points: %s", res.status, res.points,
              res.reason);
  if (json) {
    fputs(text, stdout);
  } else if (!a.quiet) {
    cJSON *j = cJSON_Parse(text);
    if (j) print_summary(&a, j);
    else cli_error("continue: out of memory");
    cJSON_Delete(j);
  }
  if (fflush(stdout) != 0 && rc == GD_OK) rc = GD_EIO;
  status = rc == GD_EINTERRUPT ? CLI_INTERRUPTED : rc == GD_OK ? CLI_OK : CLI_FAIL;

out:
  if (b.csv) fclose(b.csv);
  gd_free(text);
  free(c);
  return status;
}
