/* SPDX-License-Identifier: GPL-3.0-or-later */
/* cmd_orbit.c: "geardyn orbit": the periodic steady state of the gear pair (gd_orbit_case),
   its Floquet multipliers and stability, and the orbit's measures, as a table or JSON; with
   -o, orbit.json and orbit.csv sampled over one orbit period */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "orbit_common.h"

static void print_table(const gd_orbit_case_result *r) {
  const gd_orbit *o = &r->orbit;
  const gd_gear_orbit_measures *me = r->measured ? &r->measures : NULL;
  printf("periodic orbit: %s after %d Newton iterations (residual %.3g)\n", r->status,
         o->iterations, o->residual);
  if (me) {
    printf("  period                 %.9g s\n", me->period);
    printf("  mean speed (gear 1)    %.9g rad/s\n", me->mean_speed);
    printf("  dynamic factor         %.6f\n", me->dynamic_factor);
    printf("  dte rms                %.6g m\n", me->dte_rms);
    printf("  h                      %.6g .. %.6g m\n", me->h_min, me->h_max);
    printf("  p                      %.6g .. %.6g m\n", me->p_min, me->p_max);
    printf("  contact loss fraction  %.6f\n", me->contact_loss_fraction);
    printf("  impacts per period     %d%s\n", me->impacts_per_period,
           me->double_sided ? " (double-sided)" : "");
  }
  printf("  stable                 %s (max |mu| %.9f of %d nontrivial multipliers)\n",
         o->stable ? "yes" : "no", o->max_abs_multiplier, o->n_multipliers);
  printf("  multipliers            re, im, |mu|\n");
  for (int i = 0; i < o->n_multipliers; i++)
    printf("    %+.9f %+.9f  %.9f\n", o->multipliers[i].re, o->multipliers[i].im,
           o->multipliers[i].abs);
  printf("  trivial multipliers    (shift along the orbit, neutral speed)\n");
  for (int i = 0; i < o->n_trivial; i++)
    printf("    %+.9f %+.9f  %.9f\n", o->trivial[i].re, o->trivial[i].im, o->trivial[i].abs);
}

/* orbit.csv: the time-series columns of simulate at every step of the orbit's grid, the
   file made (with OUTDIR) at the first row, once the orbit is found */
typedef struct csv_sink {
  const char *outdir;
  char path[4096];
  FILE *f;
  int failed; /* the status of a failure to make OUTDIR (1) or the file (2), after its message */
  int code;   /* OUTDIR's gd_status */
} csv_sink;

static int csv_open(csv_sink *c) {
  gd_error err = {0};
  if (gd_fs_make_dirs(c->outdir, &err) != GD_OK) {
    cli_error("%s", err.msg);
    c->failed = 1;
    c->code = err.code;
    return 1;
  }
  snprintf(c->path, sizeof c->path, "%s/orbit.csv", c->outdir);
  c->f = fopen(c->path, "w");
  if (!c->f) {
    cli_error("%s: cannot write: %s", c->path, strerror(errno));
    c->failed = 2;
    return 1;
  }
  for (int i = 0; i < GD_COLUMNS; i++)
    fprintf(c->f, "%s%s[%s]", i ? "," : "", gd_column_name(i), gd_column_unit(i));
  fputc('\n', c->f);
  return 0;
}

static int csv_row(void *user, const gd_state *st) {
  csv_sink *c = user;
  if (!c->f && (c->failed || csv_open(c))) return 1;
  double row[GD_COLUMNS];
  int k = 0;
  row[k++] = st->t;
  for (int i = 0; i < GD_NDOF; i++) row[k++] = st->q[i];
  for (int i = 0; i < GD_NDOF; i++) row[k++] = st->v[i];
  row[k++] = st->T1;
  row[k++] = st->T2;
  row[k++] = st->k_m;
  row[k++] = st->p;
  row[k++] = st->h;
  row[k++] = st->mesh_force;
  row[k++] = st->dte;
  for (int i = 0; i < k; i++) fprintf(c->f, "%s%.17g", i ? "," : "", row[i]);
  return fputc('\n', c->f) == EOF;
}

int cmd_orbit(int argc, char **argv) {
  bool json = false;
  gd_case *c = NULL;
  const char *outdir = NULL, *periods_text = NULL;
  const cli_opt own[] = {{"--output", "-o", NULL, &outdir, NULL, "OUTDIR"},
                         {"--periods", NULL, NULL, &periods_text, NULL, "N"},
                         {NULL, NULL, NULL, NULL, NULL, NULL}};
  int status = cli_case_command("orbit", argc, argv, own, &json, &c);
  if (status != CLI_OK) return status == CLI_HELP_SHOWN ? CLI_OK : status;
  gd_orbit_case_opts opts;
  gd_orbit_case_opts_default(&opts);
  if (cli_orbit_periods("orbit", periods_text, &opts.periods) != CLI_OK) {
    free(c);
    return CLI_USAGE;
  }
  csv_sink sink = {.outdir = outdir};
  if (outdir) {
    opts.sample = csv_row;
    opts.sample_ctx = &sink;
  }
  gd_error err = {0};
  err.warn = cli_warn;
  gd_orbit_case_result *r = malloc(sizeof *r);
  char *text = NULL;
  int rc = r ? gd_orbit_case(c, &opts, r, &text, &err) : GD_ENOMEM;
  if (!r) cli_error("orbit: out of memory");
  else if (!text) cli_error("%s", err.msg); /* refused, or out of memory */
  else if (rc != GD_OK && !sink.failed) cli_error("%s", err.msg);
  /* a converged orbit whose sampling failed before its first row: OUTDIR and orbit.csv's
     header all the same, as for the rows */
  if (outdir && r && text && r->converged && !sink.f && !sink.failed) csv_open(&sink);
  if (sink.failed == 2) rc = GD_EIO;
  if (sink.f && fclose(sink.f) != 0 && rc == GD_OK) {
    cli_error("%s: cannot write: %s", sink.path, strerror(errno));
    rc = GD_EIO;
  }
  if (sink.failed == 1) rc = sink.code; /* OUTDIR could not be made: nothing else is done */
  const int converged = r && text && r->converged && sink.failed != 1;
  if (outdir && converged) {
    char path[4096];
    snprintf(path, sizeof path, "%s/orbit.json", outdir);
    if (cli_write_text_file(path, text) != CLI_OK && rc == GD_OK) rc = GD_EIO;
  }
  if (text && sink.failed != 1) {
    if (json) fputs(text, stdout);
    else if (converged) print_table(r);
  }
  gd_free(text);
  free(r);
  free(c);
  return cli_exit_status(rc);
}
