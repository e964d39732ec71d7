/* SPDX-License-Identifier: GPL-3.0-or-later */
/* bench_runner.c: the run in memory (gd_runner, gd_embed.h) against the bare gd_sim_step loop
   of the same case: CPU and wall ns/step of each way of driving it */
/*
 * usage: bench_runner [--repeat N] [--duration S] [--chunk N] [--case FILE]
 *   --repeat N   N rounds (default 3), each timing every mode once in turn, so that a load
 *                that drifts weighs on all of them alike; the median and the fastest reported
 *   --duration S simulated seconds (default: the case's, 100 s for the paper's)
 *   --chunk N    rows of the buffer gd_runner_advance_rows fills and is called again with
 *                (default 65536, reused; 0: one buffer of every row, as one call)
 *   --case FILE  the case file (default examples/cobem2023.yaml, output.every as in it)
 * Modes: bare (gd_sim_step n times, as bench_simulate), advance (gd_runner_advance with no
 * observer: the statistics and strobes, no rows), observer (a no-op observer at every row),
 * rows (gd_runner_advance_rows into the chunk buffer). The runner's creation (model, sim) is
 * not timed, as bench_simulate does not time the model's.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "geardyn/geardyn.h"

enum { MAX_REPEAT = 15, NMODES = 4 };

#define BIG_TIME 1e300 /* s, beyond any duration: to the end */

static double clock_s(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* the examples directory next to this source (CMake compiles it by its absolute path) */
static void example_path(const char *name, char *buf, size_t n) {
  const char *f = __FILE__;
  const char *slash = strrchr(f, '/');
  if (!slash) {
    snprintf(buf, n, "examples/%s", name);
    return;
  }
  snprintf(buf, n, "%.*s/../examples/%s", (int)(slash - f), f, name);
}

__attribute__((noinline)) static int bare_steps(gd_sim *s, long long n, gd_error *err) {
  int rc = GD_OK;
  for (long long i = 0; i < n && rc == GD_OK; i++) rc = gd_sim_step(s, err);
  return rc;
}

static int noop_observer(void *ctx, const gd_state *s) {
  (void)s;
  ++*(size_t *)ctx;
  return 0;
}

static const char *const mode_names[NMODES] = {"bare gd_sim_step", "gd_runner_advance",
                                               "advance + observer", "gd_runner_advance_rows"};

/* one timed run of mode m; *rows: rows given (the runner's modes) */
static int run_mode(int m, const gd_case *c, gd_sim *bare, long long n, double *buf,
                    size_t chunk, size_t *rows, double *wall, double *cpu, gd_error *err) {
  *rows = 0;
  gd_runner *r = NULL;
  if (m == 0) {
    if (gd_sim_reset(bare, err) != GD_OK) return 1;
  } else {
    r = gd_runner_create(c, NULL, err);
    if (!r) return 1;
  }
  double w0 = clock_s(CLOCK_MONOTONIC), c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
  int rc = GD_OK;
  if (m == 0) {
    rc = bare_steps(bare, n, err);
  } else if (m == 1) {
    rc = gd_runner_advance(r, BIG_TIME, NULL, NULL, err);
  } else if (m == 2) {
    rc = gd_runner_advance(r, BIG_TIME, noop_observer, rows, err);
  } else {
    size_t w = 0;
    do {
      rc = gd_runner_advance_rows(r, BIG_TIME, buf, chunk, &w, err);
      *rows += w;
    } while (rc == GD_OK && !gd_runner_done(r));
  }
  *cpu = clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0;
  *wall = clock_s(CLOCK_MONOTONIC) - w0;
  gd_runner_free(r);
  return rc == GD_OK ? 0 : 1;
}

int main(int argc, char **argv) {
  double duration = 0.0;
  int repeat = 3;
  long chunk_arg = 65536;
  const char *file = NULL;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
      repeat = atoi(argv[++i]);
    } else if (strcmp(argv[i], "--duration") == 0 && i + 1 < argc) {
      duration = atof(argv[++i]);
    } else if (strcmp(argv[i], "--chunk") == 0 && i + 1 < argc) {
      chunk_arg = atol(argv[++i]);
    } else if (strcmp(argv[i], "--case") == 0 && i + 1 < argc) {
      file = argv[++i];
    } else {
      fprintf(stderr, "usage: bench_runner [--repeat N] [--duration S] [--chunk N] "
                      "[--case FILE]\n");
      return 2;
    }
  }
  if (repeat < 1) repeat = 1;
  if (repeat > MAX_REPEAT) repeat = MAX_REPEAT;
  char path[4096];
  if (file) snprintf(path, sizeof path, "%s", file);
  else example_path("cobem2023.yaml", path, sizeof path);
  gd_case c;
  gd_error err = {0};
  gd_case_default(&c);
  if (gd_case_load(&c, path, &err) != GD_OK) goto bad;
  if (duration > 0) {
    char set[128];
    snprintf(set, sizeof set, "solver.duration=%.17g", duration);
    if (gd_case_set(&c, set, &err) != GD_OK) goto bad;
  }
  gd_model *model = gd_model_create(&c, &err);
  if (!model) goto bad;
  gd_sim *bare = gd_sim_create(model, &c.solver, &err);
  if (!bare) goto bad;
  long long n = llround(c.solver.duration / c.solver.dt);
  size_t total = (size_t)(1 + n / c.output.every);
  size_t chunk = chunk_arg > 0 ? (size_t)chunk_arg : total;
  double *buf = malloc(chunk * GD_COLUMNS * sizeof *buf);
  if (!buf) {
    fprintf(stderr, "bench_runner: out of memory for %zu rows\n", chunk);
    return 1;
  }
  double walls[NMODES][MAX_REPEAT], cpus[NMODES][MAX_REPEAT];
  size_t rows[NMODES] = {0};
  for (int k = 0; k < repeat; k++)
    for (int m = 0; m < NMODES; m++)
      if (run_mode(m, &c, bare, n, buf, chunk, &rows[m], &walls[m][k], &cpus[m][k], &err))
        goto bad;
  printf("%s, %g s simulated, %lld steps, output.every %d, %zu rows, chunk %zu rows; "
         "median of %d (min)\n",
         path, c.solver.duration, n, c.output.every, total, chunk, repeat);
  double base = 0;
  for (int m = 0; m < NMODES; m++) {
    qsort(walls[m], (size_t)repeat, sizeof(double), cmp_double);
    qsort(cpus[m], (size_t)repeat, sizeof(double), cmp_double);
    double cpu = 1e9 * cpus[m][repeat / 2] / (double)n, wall = 1e9 * walls[m][repeat / 2] / (double)n;
    if (m == 0) base = cpu;
    printf("  %-24s cpu %7.1f ns/step (min %7.1f)  wall %7.1f ns/step (min %7.1f)  %+6.2f %% cpu"
           "  rows %zu\n",
           mode_names[m], cpu, 1e9 * cpus[m][0] / (double)n, wall, 1e9 * walls[m][0] / (double)n,
           100.0 * (cpu / base - 1.0), rows[m]);
  }
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  printf("  peak RSS %ld KiB\n", ru.ru_maxrss);
  free(buf);
  gd_sim_free(bare);
  gd_model_free(model);
  return 0;
bad:
  fprintf(stderr, "bench_runner: %s\n", err.msg);
  return 1;
}
