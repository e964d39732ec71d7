/* SPDX-License-Identifier: GPL-3.0-or-later */
/* bench_run.c: the whole simulate path (gd_run: stepping, statistics, Poincaré samples and the
   written time series), as `geardyn simulate` runs it: wall and CPU time, peak RSS, bytes */
/*
 * usage: bench_run [--duration S] [--every N] [--format hdf5|csv] [--repeat N] [--keep DIR]
 *        bench_run --loop [--duration S] [--every N] [--repeat N]
 *   the built-in default case (the paper's, no backlash, 100 s, every 5th step in HDF5) into a
 *   fresh temporary directory that is removed afterwards (--keep DIR: write there instead and
 *   keep it). bench_simulate times the stepping alone; the difference is the run loop's.
 *   --loop: the run loop's own cost, without gd_run's set-up: in turn (one of each per
 *   repeat, so that a drift of the machine's speed moves all three alike) the bare stepping
 *   (gd_sim_step only, as bench_simulate), the loop with its statistics and fatigue spectra
 *   (gdi_loop_run, no sinks: what an in-memory run costs) and the loop with the rows as
 *   simulate writes them (every N-th step a row to the compressed HDF5 writer, the window's
 *   strobe samples to a CSV writer); the median CPU time of each, in ns per step (the
 *   stepping thread's, and the process's with the writer thread). Under
 *   `valgrind --tool=callgrind --toggle-collect=loop_bare` (loop_stats, loop_rows) the
 *   instruction count is that of one variant alone.
 */
#define _XOPEN_SOURCE 700 /* nftw */
#include <ftw.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "fsutil.h"
#include "geardyn/geardyn.h"
#include "loop.h"

static double clock_s(clockid_t id) {
  struct timespec ts;
  clock_gettime(id, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static long long bytes_total;

static int add_size(const char *path, const struct stat *sb, int type, struct FTW *f) {
  (void)path;
  (void)f;
  if (type == FTW_F) bytes_total += (long long)sb->st_size;
  return 0;
}

static int remove_entry(const char *path, const struct stat *sb, int type, struct FTW *f) {
  (void)sb;
  (void)type;
  (void)f;
  return remove(path);
}

/* ---- --loop ---- */

enum { MAX_REPEAT = 15, NVARIANT = 3 };

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* the writers of the third variant, with simulate's row and strobe sinks (run.c) */
typedef struct rows_ctx {
  gdi_writer *ts, *pc;
  unsigned long long every, to_row;
} rows_ctx;

static int rows_strobe(void *user, const gd_state *s, bool in_window, gd_error *err) {
  rows_ctx *x = user;
  if (!in_window) return GD_OK;
  double row[GD_COLUMNS];
  gdi_state_row(s, row);
  return gdi_writer_row(x->pc, row, err);
}

static int rows_step(void *user, const gd_state *s, gd_error *err) {
  rows_ctx *x = user;
  if (--x->to_row != 0) return GD_OK;
  x->to_row = x->every;
  double row[GD_COLUMNS];
  gdi_state_row(s, row);
  return gdi_writer_row(x->ts, row, err);
}

/* the measured loops, out of line so that callgrind can collect each alone */
__attribute__((noinline, noipa)) static int loop_bare(gd_sim *s, unsigned long long n, gd_error *err) {
  int rc = GD_OK;
  for (unsigned long long i = 0; i < n && rc == GD_OK; i++) rc = gd_sim_step(s, err);
  return rc;
}

__attribute__((noinline, noipa)) static int loop_stats(gdi_loop *L, gd_error *err) {
  return gdi_loop_run(L, err);
}

__attribute__((noinline, noipa)) static int loop_rows(gdi_loop *L, gd_error *err) {
  return gdi_loop_run(L, err);
}

/* one run of variant v from the sim's reset: *cpu the stepping thread's CPU seconds, *pcpu
   the process's (the writer thread's included, its close too) */
static int loop_variant(int v, const gd_case *c, gd_model *m, gd_sim *s, const char *dir,
                        double *cpu, double *pcpu, gd_error *err) {
  int rc = gd_sim_reset(s, err);
  if (rc) return rc;
  gd_model_matrices mat;
  gd_model_get_matrices(m, &mat);
  unsigned long long n = (unsigned long long)llround(c->solver.duration / c->solver.dt);
  gdi_loop L;
  rows_ctx x = {0};
  if (v > 0) {
    gdi_loop_init(&L, s, c, mat.half_backlash);
    gdi_stats_fatigue_init(&L.acc, c->analysis.sn_exponent);
  }
  if (v == 2) {
    char ts[4200], pc[4200];
    snprintf(ts, sizeof ts, "%s/timeseries.h5", dir);
    snprintf(pc, sizeof pc, "%s/poincare.csv", dir);
    x.ts = gdi_writer_open(ts, GD_FORMAT_HDF5, c->output.compression, NULL, false, 0, 0, err);
    if (!x.ts) return GD_EIO;
    x.pc = gdi_writer_open(pc, GD_FORMAT_CSV, GD_COMPRESSION_NONE, NULL, false, 0, 0, err);
    if (!x.pc) {
      gdi_writer_discard(x.ts);
      return GD_EIO;
    }
    x.every = x.to_row = (unsigned long long)c->output.every;
    L.sink = (gdi_loop_sinks){&x, rows_strobe, rows_step};
  }
  double c0 = clock_s(CLOCK_THREAD_CPUTIME_ID), p0 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
  if (v == 0) {
    rc = loop_bare(s, n, err);
  } else {
    rc = gdi_loop_start(&L, err);
    if (!rc) rc = v == 1 ? loop_stats(&L, err) : loop_rows(&L, err);
    if (!rc && L.status != GD_OK) rc = gdi_fail(err, L.status, "%s", L.msg);
  }
  *cpu = clock_s(CLOCK_THREAD_CPUTIME_ID) - c0;
  if (v == 2) {
    int rc2 = gdi_writer_close(x.ts, err);
    int rc3 = gdi_writer_close(x.pc, err);
    if (!rc) rc = rc2 ? rc2 : rc3;
  }
  *pcpu = clock_s(CLOCK_PROCESS_CPUTIME_ID) - p0;
  return rc;
}

static int bench_loop(const gd_case *c, int repeat) {
  gd_error err = {0};
  gd_model *m = gd_model_create(c, &err);
  gd_sim *s = m ? gd_sim_create(m, &c->solver, &err) : NULL;
  char tmp[] = "/tmp/bench_run.XXXXXX";
  if (!s || !mkdtemp(tmp)) {
    fprintf(stderr, "bench_run: %s\n", s ? "mkdtemp failed" : err.msg);
    gd_sim_free(s);
    gd_model_free(m);
    return 1;
  }
  if (repeat > MAX_REPEAT) repeat = MAX_REPEAT;
  double cpu[NVARIANT][MAX_REPEAT], pcpu[NVARIANT][MAX_REPEAT];
  int rc = GD_OK;
  for (int r = 0; r < repeat && !rc; r++)
    for (int v = 0; v < NVARIANT && !rc; v++)
      rc = loop_variant(v, c, m, s, tmp, &cpu[v][r], &pcpu[v][r], &err);
  nftw(tmp, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
  gd_sim_free(s);
  gd_model_free(m);
  if (rc) {
    fprintf(stderr, "bench_run: %s\n", err.msg);
    return 1;
  }
  static const char *const what[NVARIANT] = {
      "bare stepping (gd_sim_step)", "loop + statistics + fatigue", "loop + stats + rows to writer"};
  double n = (double)llround(c->solver.duration / c->solver.dt), base = 0.0;
  printf("run loop, paper case, %g s simulated (%.0f steps), every %d, median of %d (CPU "
         "time):\n", c->solver.duration, n, c->output.every, repeat);
  for (int v = 0; v < NVARIANT; v++) {
    qsort(cpu[v], (size_t)repeat, sizeof cpu[v][0], cmp_double);
    qsort(pcpu[v], (size_t)repeat, sizeof pcpu[v][0], cmp_double);
    double ns = 1e9 * cpu[v][repeat / 2] / n, pns = 1e9 * pcpu[v][repeat / 2] / n;
    if (v == 0) base = ns;
    printf("  %-32s %7.1f ns/step (min %.1f)  x%.3f   process %7.1f ns/step  x%.3f\n", what[v],
           ns, 1e9 * cpu[v][0] / n, ns / base, pns, pns / base);
  }
  return 0;
}

int main(int argc, char **argv) {
  double duration = 0.0;
  int every = 0, repeat = 1;
  bool loop = false;
  const char *format = NULL, *keep = NULL;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--duration") == 0 && i + 1 < argc) {
      duration = atof(argv[++i]);
    } else if (strcmp(argv[i], "--every") == 0 && i + 1 < argc) {
      every = atoi(argv[++i]);
    } else if (strcmp(argv[i], "--format") == 0 && i + 1 < argc) {
      format = argv[++i];
    } else if (strcmp(argv[i], "--repeat") == 0 && i + 1 < argc) {
      repeat = atoi(argv[++i]);
    } else if (strcmp(argv[i], "--keep") == 0 && i + 1 < argc) {
      keep = argv[++i];
    } else if (strcmp(argv[i], "--loop") == 0) {
      loop = true;
    } else {
      fprintf(stderr, "usage: bench_run [--duration S] [--every N] [--format hdf5|csv] "
                      "[--repeat N] [--keep DIR]\n       bench_run --loop [--duration S] "
                      "[--every N] [--repeat N]\n");
      return 2;
    }
  }
  if (repeat < 1) repeat = 1;
  gd_case c;
  gd_error err = {0};
  gd_case_default(&c);
  char set[128];
  if (duration > 0) {
    snprintf(set, sizeof set, "solver.duration=%.17g", duration);
    if (gd_case_set(&c, set, &err) != GD_OK) goto bad;
  }
  if (every > 0) {
    snprintf(set, sizeof set, "output.every=%d", every);
    if (gd_case_set(&c, set, &err) != GD_OK) goto bad;
  }
  if (format) {
    snprintf(set, sizeof set, "output.format=%s", format);
    if (gd_case_set(&c, set, &err) != GD_OK) goto bad;
  }
  if (loop) return bench_loop(&c, repeat);
  double best_wall = -1.0, best_cpu = 0.0;
  for (int r = 0; r < repeat; r++) {
    char tmp[] = "/tmp/bench_run.XXXXXX";
    char dir[4096];
    if (keep) {
      snprintf(dir, sizeof dir, "%s", keep);
    } else {
      if (!mkdtemp(tmp)) {
        perror("bench_run: mkdtemp");
        return 1;
      }
      snprintf(dir, sizeof dir, "%s/out", tmp);
    }
    gd_run_opts o = {0};
    o.outdir = dir;
    o.force = keep != NULL;
    gd_run_result res;
    double w0 = clock_s(CLOCK_MONOTONIC), c0 = clock_s(CLOCK_PROCESS_CPUTIME_ID);
    int rc = gd_run(&c, &o, &res, &err);
    double wall = clock_s(CLOCK_MONOTONIC) - w0, cpu = clock_s(CLOCK_PROCESS_CPUTIME_ID) - c0;
    bytes_total = 0;
    nftw(dir, add_size, 16, FTW_PHYS);
    if (!keep) nftw(tmp, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
    if (rc != GD_OK) goto bad;
    if (best_wall < 0 || wall < best_wall) {
      best_wall = wall;
      best_cpu = cpu;
    }
  }
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  long long steps = (long long)(c.solver.duration / c.solver.dt + 0.5);
  printf("gd_run, paper case, %g s simulated (%lld steps), every %d, %s: wall %.3f s (fastest of "
         "%d), cpu %.3f s, %.1f ns/step, output %.1f MB, peak RSS %ld KiB\n",
         c.solver.duration, steps, c.output.every,
         c.output.format == GD_FORMAT_CSV ? "csv" : "hdf5", best_wall, repeat, best_cpu,
         1e9 * best_wall / (double)steps, 1e-6 * (double)bytes_total, ru.ru_maxrss);
  return 0;
bad:
  fprintf(stderr, "bench_run: %s\n", err.msg);
  return 1;
}
