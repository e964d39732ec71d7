/* SPDX-License-Identifier: GPL-3.0-or-later */
/* cmd_sweep.c: `geardyn sweep`: parameter grids on all cores (OpenMP) and across ranks (MPI) */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cJSON.h>

#ifdef GD_WITH_MPI
#include <mpi.h>
#endif

#include "cli.h"

/* progress on stderr, only when it is a terminal; the sweep goes on (0) */
static int progress(void *ctx, size_t done, size_t total) {
  (void)ctx;
  fprintf(stderr, "\rgeardyn: sweep: %zu/%zu points", done, total);
  if (done == total) fputc('\n', stderr);
  fflush(stderr);
  return 0;
}

/* launched by mpirun (Open MPI, MPICH/hydra or a PMIx launcher)? */
static int under_mpi(void) {
  return getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMI_SIZE") || getenv("PMIX_RANK");
}

typedef struct sweep_args {
  cli_args common;          /* CASE, --set, --json */
  const char *outdir, *resume, *threads, *continuation;
  const char *keys[GD_SWEEP_MAX_PARAMS + 1];
  const char *values[GD_SWEEP_MAX_PARAMS + 1];
  int nkeys, nvalues;
  bool force, no_lyapunov, quiet;
} sweep_args;

/* --param KEY and --values A:B:N come in pairs, in order */
static int take_grid(void *user, const char *name, const char *v) {
  sweep_args *a = user;
  if (strcmp(name, "--param") == 0) {
    if (a->nkeys >= GD_SWEEP_MAX_PARAMS)
      return cli_usage_error("sweep", "at most %d --param", (int)GD_SWEEP_MAX_PARAMS);
    if (a->nvalues != a->nkeys)
      return cli_usage_error("sweep", "--param %s: the previous --param has no --values", v);
    a->keys[a->nkeys++] = v;
  } else {
    if (a->nvalues != a->nkeys - 1)
      return cli_usage_error("sweep", "--values %s: give --param KEY first", v);
    a->values[a->nvalues++] = v;
  }
  return CLI_OK;
}

/* the arguments: CLI_OK, CLI_HELP_SHOWN or CLI_USAGE (printed) */
static int parse_args(int argc, char **argv, sweep_args *a) {
  memset(a, 0, sizeof *a);
  const cli_opt own[] = {{"--param", NULL, NULL, NULL, take_grid, "a KEY"},
                         {"--values", NULL, NULL, NULL, take_grid, "A:B:N"},
                         {"--output", "-o", NULL, &a->outdir, NULL, "OUTDIR"},
                         {"--threads", NULL, NULL, &a->threads, NULL, "N"},
                         {"--continuation", NULL, NULL, &a->continuation, NULL,
                          "up, down or both"},
                         {"--resume", NULL, NULL, &a->resume, NULL, "OUTDIR"},
                         {"--force", NULL, &a->force, NULL, NULL, NULL},
                         {"--no-lyapunov", NULL, &a->no_lyapunov, NULL, NULL, NULL},
                         {"--quiet", "-q", &a->quiet, NULL, NULL, NULL},
                         {NULL, NULL, NULL, NULL, NULL, NULL}};
  int rc = cli_parse_args("sweep", argc, argv, CLI_ARGS_SET | CLI_ARGS_JSON, 1, "CASE", own, a,
                          &a->common);
  if (rc != CLI_OK) return rc;
  if (a->resume) {
    if (a->common.npos || a->nkeys || a->common.nsets || a->outdir || a->continuation ||
        a->force || a->no_lyapunov)
      return cli_usage_error("sweep", "--resume OUTDIR takes no CASE, --set, --param, -o, "
                             "--continuation, --force or --no-lyapunov (the sweep is OUTDIR's)");
    return CLI_OK;
  }
  if (a->nkeys == 0) return cli_usage_error("sweep", "give at least one --param KEY --values A:B:N");
  if (a->nvalues != a->nkeys)
    return cli_usage_error("sweep", "--param %s has no --values A:B:N", a->keys[a->nkeys - 1]);
  if (!a->outdir) return cli_usage_error("sweep", "-o OUTDIR is required");
  return CLI_OK;
}

/* --threads N: 0 (not given) or 1 .. 4096; -1 after printing the error */
static int thread_count(const char *v) {
  if (!v) return 0;
  char *end;
  long n = strtol(v, &end, 10);
  if (*end || n < 1 || n > 4096) {
    cli_usage_error("sweep", "--threads: '%s' must be an integer from 1 to 4096", v);
    return -1;
  }
  return (int)n;
}

/* the sweep definition from the arguments; prints the error and returns CLI_USAGE on failure */
static int build_def(const sweep_args *a, gd_sweep_def *d, int quiet_errors) {
  gd_sweep_def_default(d);
  gd_error err = {0};
  if (a->resume) {
    if (gd_sweep_load(a->resume, d, &err) != GD_OK) {
      if (!quiet_errors) cli_error("%s", err.msg);
      return CLI_USAGE;
    }
    return CLI_OK;
  }
  int rc = cli_args_case(&a->common, &d->base);
  if (rc) return rc;
  for (int j = 0; j < a->nkeys; j++) {
    if (gd_sweep_param_parse(a->keys[j], a->values[j], &d->param[j], &err) != GD_OK) {
      if (!quiet_errors) cli_error("%s", err.msg);
      return CLI_USAGE;
    }
  }
  d->nparams = (size_t)a->nkeys;
  if (a->continuation) {
    if (strcmp(a->continuation, "up") == 0) d->continuation = GD_CONTINUATION_UP;
    else if (strcmp(a->continuation, "down") == 0) d->continuation = GD_CONTINUATION_DOWN;
    else if (strcmp(a->continuation, "both") == 0) d->continuation = GD_CONTINUATION_BOTH;
    else if (strcmp(a->continuation, "none") == 0) d->continuation = GD_CONTINUATION_NONE;
    else {
      if (!quiet_errors)
        cli_usage_error("sweep", "--continuation: '%s' is not up, down or both", a->continuation);
      return CLI_USAGE;
    }
  }
  d->lyapunov = !a->no_lyapunov;
  if (gd_sweep_validate(d, &err) != GD_OK) {
    if (!quiet_errors) cli_error("%s", err.msg);
    return CLI_USAGE;
  }
  return CLI_OK;
}

/* the result on stdout (a completed or interrupted sweep; a failed one prints nothing there):
   one JSON object with --json (cJSON escapes OUTDIR), a few lines otherwise */
static void print_result(const sweep_args *a, const char *outdir, const gd_sweep_summary *s,
                         int status, int nranks) {
  if (a->common.json) {
    cJSON *o = cJSON_CreateObject();
    char *text = NULL;
    if (o) {
      cJSON_AddStringToObject(o, "outdir", outdir);
      cJSON_AddStringToObject(o, "status", status == GD_OK ? "complete" : "interrupted");
      cJSON_AddNumberToObject(o, "rows", (double)s->rows);
      cJSON_AddNumberToObject(o, "done", (double)s->done);
      cJSON_AddNumberToObject(o, "resumed", (double)s->resumed);
      cJSON_AddNumberToObject(o, "diverged", (double)s->diverged);
      cJSON_AddNumberToObject(o, "wall_s", s->wall_s);
      cJSON_AddNumberToObject(o, "ranks", nranks);
      text = cJSON_PrintUnformatted(o);
      cJSON_Delete(o);
    }
    if (text) printf("%s\n", text);
    else cli_error("sweep: out of memory for the JSON result");
    cJSON_free(text);
  } else if (!a->quiet) {
    printf("sweep      %s\n", outdir);
    printf("rows       %zu (%zu done, %zu from the journal, %zu diverged)\n", s->rows, s->done,
           s->resumed, s->diverged);
    printf("wall       %.3f s on %d rank%s\n", s->wall_s, nranks, nranks == 1 ? "" : "s");
    if (status == GD_OK) printf("tables     sweep.h5, sweep.csv, poincare.csv\n");
  }
}

int cmd_sweep(int argc, char **argv) {
  sweep_args a;
  int prc = parse_args(argc, argv, &a);
  int nthreads = prc == CLI_OK ? thread_count(a.threads) : 0;
  if (prc != CLI_OK || nthreads < 0) {
    cli_args_free(&a.common);
    return prc == CLI_HELP_SHOWN ? CLI_OK : CLI_USAGE;
  }

  int rank = 0, nranks = 1, mpi = 0;
#ifdef GD_WITH_MPI
  if (under_mpi()) {
    int provided = 0;
    MPI_Init_thread(NULL, NULL, MPI_THREAD_SERIALIZED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &nranks);
    mpi = 1;
    /* without serialised calls from threads, one thread per rank */
    if (provided < MPI_THREAD_SERIALIZED) nthreads = 1;
    /* ranks on one machine would oversubscribe its cores: one thread each unless told */
    if (nranks > 1 && nthreads == 0) nthreads = 1;
  }
#else
  (void)under_mpi;
#endif

  /* refuse before any work: the definition (every rank checks, rank 0 speaks), OUTDIR */
  gd_sweep_def *d = malloc(sizeof *d);
  int rc = CLI_FAIL;
  if (d && a.resume && rank != 0) {
    gd_sweep_def_default(d);  /* rank 0 reads OUTDIR and broadcasts the definition */
    rc = CLI_OK;
  } else if (d) {
    rc = build_def(&a, d, rank != 0);
  }
  gd_sweep_opts o;
  gd_sweep_opts_default(&o);
  o.outdir = a.resume ? a.resume : a.outdir;
  o.force = a.force;
  o.resume = a.resume != NULL;
  o.nthreads = nthreads;
  if (!a.common.json && !a.quiet && rank == 0 && isatty(STDERR_FILENO)) o.progress = progress;
  gd_error err = {0};
  err.warn = cli_warn;
  if (rc == CLI_OK && rank == 0 && gd_sweep_check_outdir(&o, &err) != GD_OK) {
    cli_error("%s", err.msg);
    rc = CLI_USAGE;
  }
#ifdef GD_WITH_MPI
  if (mpi) MPI_Bcast(&rc, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
  if (rc != CLI_OK) {
    free(d);
    cli_args_free(&a.common);
#ifdef GD_WITH_MPI
    if (mpi) MPI_Finalize();
#endif
    return rc;
  }

  /* SIGINT/SIGTERM: finish or drop the running points, keep the journal, exit 130 */
  volatile sig_atomic_t *stop = cli_catch_stop_signals();
  o.stop = stop;

  gd_sweep_summary sum;
  memset(&sum, 0, sizeof sum);
  int st = mpi ? gd_sweep_run_mpi(d, &o, &sum, &err) : gd_sweep_run(d, &o, &sum, &err);
  if (rank == 0) {
    if (st != GD_OK) cli_error("%s", err.msg[0] ? err.msg : gd_strerror(st));
    if (st == GD_OK || st == GD_EINTERRUPT) print_result(&a, o.outdir, &sum, st, nranks);
  }
  free(d);
  cli_args_free(&a.common);
#ifdef GD_WITH_MPI
  if (mpi) MPI_Finalize();
#endif
  if (st == GD_EINTERRUPT || *stop) return st == GD_OK ? CLI_OK : CLI_INTERRUPTED;
  /* OUTDIR not creatable is a refusal before any work (the README's exit statuses: 2); any other status
     of the run itself is a failure during it */
  if (st == GD_EOUTDIR) return CLI_USAGE;
  return st == GD_OK ? CLI_OK : (cli_exit_status(st) == CLI_USAGE ? CLI_FAIL : cli_exit_status(st));
}
