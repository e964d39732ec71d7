/* SPDX-License-Identifier: GPL-3.0-or-later */
/* bench_sweep.c: sweep throughput (points per second) on 1 and 2 OpenMP threads */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <geardyn/geardyn.h>

/* 2 MPI ranks are measured from the command line (the figure is "wall" of the output):
 *   OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \
 *   mpirun -n 2 --oversubscribe geardyn sweep --set solver.duration=0.3 \
 *     --set output.steady_state_from=0.15 --param mesh.stiffness_scale --values 0.05:1:24 \
 *     --no-lyapunov -o /tmp/bench-mpi --force
 * and points per second = 24 / wall. */

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* one run of the fixed sweep into dir on nthreads; returns points per second, < 0 on error */
static double run(const gd_sweep_def *d, const char *dir, int nthreads) {
  gd_sweep_opts o;
  gd_sweep_opts_default(&o);
  o.outdir = dir;
  o.force = true;
  o.nthreads = nthreads;
  gd_sweep_summary s;
  gd_error e = {0};
  double t0 = now();
  int rc = gd_sweep_run(d, &o, &s, &e);
  double t1 = now();
  if (rc) {
    fprintf(stderr, "bench_sweep: %s\n", e.msg);
    return -1;
  }
  return (double)s.rows / (t1 - t0);
}

/* best-of-three points per second on 1 and on 2 threads of a fixed sweep of n points of
   `duration` s each (steady state from half of it), no Lyapunov re-runs */
static int measure(const char *label, int n, double duration, const char *out) {
  gd_sweep_def d;
  gd_sweep_def_default(&d);
  gd_error e = {0};
  char a[64], b[64], values[64];
  snprintf(a, sizeof a, "solver.duration=%g", duration);
  snprintf(b, sizeof b, "output.steady_state_from=%g", 0.5 * duration);
  snprintf(values, sizeof values, "0.05:1:%d", n);
  if (gd_case_set(&d.base, a, &e) || gd_case_set(&d.base, b, &e) ||
      gd_sweep_param_parse("mesh.stiffness_scale", values, &d.param[0], &e)) {
    fprintf(stderr, "bench_sweep: %s\n", e.msg);
    return 1;
  }
  d.nparams = 1;
  d.lyapunov = false;
  run(&d, out, 1); /* warm-up */
  double p1 = 0, p2 = 0;
  for (int i = 0; i < 3; i++) {
    double x = run(&d, out, 1), y = run(&d, out, 2);
    if (x < 0 || y < 0) return 1;
    if (x > p1) p1 = x;
    if (y > p2) p2 = y;
  }
  printf("sweep_%s_points_per_s_1thread %.2f\n", label, p1);
  printf("sweep_%s_points_per_s_2threads %.2f\n", label, p2);
  printf("sweep_%s_speedup_2threads %.3f\n", label, p2 / p1);
  return 0;
}

int main(void) {
  char dir[] = "/tmp/geardyn-bench-sweep-XXXXXX";
  if (!mkdtemp(dir)) return 1;
  char out[64];
  snprintf(out, sizeof out, "%s/s", dir);
  /* short points (0.3 s, 30000 steps): the serial part (validation, files) weighs most; and
     points of 3 s, closer to a real sweep's */
  int rc = measure("short", 24, 0.3, out);
  if (!rc) rc = measure("long", 8, 3.0, out);
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  return system(cmd) == 0 ? rc : 1;
}
