/* SPDX-License-Identifier: GPL-3.0-or-later */
/* bench_run.c: the whole simulate path (gd_run: stepping, statistics, Poincaré samples and the
   written time series), as `geardyn simulate` runs it: wall and CPU time, peak RSS, bytes */
/*
 * usage: bench_run [--duration S] [--every N] [--format hdf5|csv] [--repeat N] [--keep DIR]
 *   the built-in default case (the paper's, no backlash, 100 s, every 5th step in HDF5) into a
 *   fresh temporary directory that is removed afterwards (--keep DIR: write there instead and
 *   keep it). bench_simulate times the stepping alone; the difference is the run loop's.
 */
#define _XOPEN_SOURCE 700 /* nftw */
#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "geardyn/geardyn.h"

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

int main(int argc, char **argv) {
  double duration = 0.0;
  int every = 0, repeat = 1;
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
    } else {
      fprintf(stderr, "usage: bench_run [--duration S] [--every N] [--format hdf5|csv] "
                      "[--repeat N] [--keep DIR]\n");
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
