/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_fatigue.c: the rainflow count against ASTM E1049-85's worked example, a cosine's
   cycles, the bounded residue, the online accumulator against the array function, the count
   of the turning points alone against every sample's, the load duration distribution of a
   triangle wave, the damage-equivalent load's closed form, and
   the spectra through summary.json */
#define _XOPEN_SOURCE 700

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fsutil.h"
#include "gd_test.h"
#include "gd_test_tmpdir.h"
#include "summary.h"

static char root[256];

/* the cycles of range S (summed over the mean bins) */
static double cycles_of_range(const gd_rainflow *r, double S) {
  double wr, first, wm;
  size_t nr = gd_rainflow_range_bins(r, &wr), nm = gd_rainflow_mean_bins(r, &first, &wm);
  size_t i = (size_t)floor(S / wr);
  if (i >= nr) return 0.0;
  double sum = 0.0;
  for (size_t j = 0; j < nm; j++) sum += gd_rainflow_cycles(r, i, j);
  return sum;
}

/* the cycles in the cell of range S and mean M */
static double cycles_at(const gd_rainflow *r, double S, double M) {
  double wr, first, wm;
  size_t nr = gd_rainflow_range_bins(r, &wr), nm = gd_rainflow_mean_bins(r, &first, &wm);
  double i = floor(S / wr), j = floor((M - first) / wm);
  if (i < 0 || j < 0 || i >= (double)nr || j >= (double)nm) return 0.0;
  return gd_rainflow_cycles(r, (size_t)i, (size_t)j);
}

/* ASTM E1049-85 §5.4.4, Fig. 6: the load history -2, 1, -3, 5, -1, 3, -4, 4, -2 (its
   reversals) counts, by range, 0.5 cycle of range 3, 1.5 of 4, 0.5 of 6, 1.0 of 8, 0.5 of
   9 and none of ranges 1, 2, 5, 7, 10 (the standard's table of the example; the same counts
   as the test of the rainflow package of iamlikeme/rainflow, which cites it). By range and
   mean: (3, -0.5) 0.5, (4, -1) 0.5, (4, 1) 1, (6, 1) 0.5, (8, 0) 0.5, (8, 1) 0.5, (9, 0.5)
   0.5. */
static void check_astm_example(void) {
  const double x[] = {-2, 1, -3, 5, -1, 3, -4, 4, -2};
  const double expect[11] = {0, 0, 0, 0.5, 1.5, 0, 0.5, 0, 1.0, 0.5, 0}; /* by range 0..10 */
  gd_rainflow r;
  gd_error err = {0};
  const double m = 8.738;
  GD_CHECK_STATUS(gd_rainflow_count(x, 9, m, &r, &err), GD_OK);
  for (int S = 1; S <= 10; S++) {
    double got = cycles_of_range(&r, S);
    GD_CHECK(got == expect[S]);
    if (got != expect[S]) fprintf(stderr, "  range %d: %g cycles, expected %g\n", S, got, expect[S]);
  }
  GD_CHECK(r.half_cycles == 8 && r.capped == 0);
  GD_CHECK(cycles_at(&r, 3, -0.5) == 0.5);
  GD_CHECK(cycles_at(&r, 4, -1) == 0.5);
  GD_CHECK(cycles_at(&r, 4, 1) == 1.0);
  GD_CHECK(cycles_at(&r, 6, 1) == 0.5);
  GD_CHECK(cycles_at(&r, 8, 0) == 0.5);
  GD_CHECK(cycles_at(&r, 8, 1) == 0.5);
  GD_CHECK(cycles_at(&r, 9, 0.5) == 0.5);
  /* the damage-equivalent load of the example's cycles over 10 reference cycles */
  double sum = 0.5 * pow(3, m) + 1.5 * pow(4, m) + 0.5 * pow(6, m) + 1.0 * pow(8, m) +
               0.5 * pow(9, m);
  GD_CHECK_CLOSE(gd_rainflow_del(&r, 10.0), pow(sum / 10.0, 1.0 / m), 1e-13, 0);
  GD_CHECK(isnan(gd_rainflow_del(&r, 0.0)));
  /* the same history sampled densely (straight lines between the reversals, repeated
     levels on the way): the same count */
  double dense[200];
  size_t n = 0;
  for (int k = 0; k + 1 < 9; k++)
    for (int s = 0; s < 8; s++) dense[n++] = x[k] + (x[k + 1] - x[k]) * s / 8.0;
  dense[n++] = x[8];
  dense[n++] = x[8];
  gd_rainflow rd;
  GD_CHECK_STATUS(gd_rainflow_count(dense, n, m, &rd, &err), GD_OK);
  for (int S = 1; S <= 10; S++) GD_CHECK(cycles_of_range(&rd, S) == expect[S]);
}

/* A cos(2 pi i / N) over P periods from a peak: 2P half cycles of range 2A at mean 0, so P
   cycles; the DEL over P reference cycles is 2A whatever the exponent */
static void check_cosine(void) {
  const int N = 20, P = 50;
  const double A = 1234.5;
  double *x = malloc((size_t)(N * P + 1) * sizeof *x);
  if (!x) return;
  for (int i = 0; i <= N * P; i++) x[i] = A * cos(2.0 * M_PI * (double)i / (double)N);
  gd_rainflow r;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_rainflow_count(x, (size_t)(N * P + 1), 3.0, &r, &err), GD_OK);
  GD_CHECK(r.half_cycles == (unsigned long long)(2 * P));
  GD_CHECK(cycles_of_range(&r, 2 * A) == P);
  GD_CHECK(cycles_at(&r, 2 * A, 0.0) == P);
  GD_CHECK_CLOSE(gd_rainflow_del(&r, P), 2 * A, 1e-14, 0);
  /* the DEL for exponent m of one range S in n cycles over N_eq: S (n / N_eq)^(1/m) */
  for (double m = 1.5; m <= 50; m *= 2) {
    GD_CHECK_STATUS(gd_rainflow_count(x, (size_t)(N * P + 1), m, &r, &err), GD_OK);
    GD_CHECK_CLOSE(gd_rainflow_del(&r, 1e7), 2 * A * pow(P / 1e7, 1.0 / m), 1e-13, 0);
  }
  free(x);
}

/* a history whose ranges only shrink keeps every reversal unclosed: beyond
   GD_RAINFLOW_STACK of them the oldest close as half cycles, which is what ASTM counts them
   as at the end anyway */
static void check_bounded_residue(void) {
  enum { N = 3 * GD_RAINFLOW_STACK };
  static double x[N];
  for (int i = 0; i < N; i++) x[i] = (i % 2 ? -1.0 : 1.0) * (double)(N - i);
  gd_rainflow r;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_rainflow_count(x, N, 8.738, &r, &err), GD_OK);
  GD_CHECK(r.capped == (unsigned long long)(N - GD_RAINFLOW_STACK));
  GD_CHECK(r.half_cycles == (unsigned long long)(N - 1));
  GD_CHECK(r.depth == 0);
}

/* a pseudo-random walk fed one sample at a time equals the array function, bit for bit */
static void check_online_equals_array(void) {
  enum { N = 200000 };
  double *x = malloc(N * sizeof *x);
  if (!x) return;
  unsigned long long s = 88172645463325252ULL;
  double v = 300.0;
  for (int i = 0; i < N; i++) {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    v += ((double)(s >> 11) / 9007199254740992.0 - 0.5) * (i < N / 2 ? 1.0 : 40.0);
    x[i] = v;
  }
  gd_rainflow a, *b = malloc(sizeof *b);
  gd_error err = {0};
  if (b) {
    GD_CHECK_STATUS(gd_rainflow_count(x, N, 8.738, &a, &err), GD_OK);
    gd_rainflow_init(b, 8.738);
    for (int i = 0; i < N; i++) gd_rainflow_add(b, x[i]);
    gd_rainflow_finish(b);
    GD_CHECK(memcmp(&a, b, sizeof a) == 0);
    GD_CHECK(a.half_cycles > 1000 && a.capped == 0);
    /* the widths grew with the range: the second half's steps are 40 times the first's */
    double wr;
    GD_CHECK(gd_rainflow_range_bins(&a, &wr) <= GD_RAINFLOW_RANGE_BINS && wr >= 1.0);
  }
  free(b);
  free(x);
}

/* the count of x[0..n) against the count of its turning points only (the first sample, each
   end of a monotone run, plateaus collapsed, the last sample): a sample that continues the
   signal's direction, or repeats it, only moves the run's end, so both counts are the same
   to the bit, the residue and the capped half cycles too */
static int turning_points_same(const double *x, size_t n, double *y) {
  size_t m = 0;
  int dir = 0;
  y[m++] = x[0];
  for (size_t i = 1; i < n; i++) {
    if (x[i] == y[m - 1]) continue;
    int d = x[i] > y[m - 1] ? 1 : -1;
    if (d == dir) {
      y[m - 1] = x[i];
    } else {
      y[m++] = x[i];
      dir = d;
    }
  }
  gd_rainflow *a = malloc(sizeof *a), *b = malloc(sizeof *b);
  int same = 0;
  if (a && b) {
    gd_rainflow_init(a, 8.738);
    gd_rainflow_init(b, 8.738);
    for (size_t i = 0; i < n; i++) gd_rainflow_add(a, x[i]);
    for (size_t i = 0; i < m; i++) gd_rainflow_add(b, y[i]);
    gd_rainflow_finish(a);
    gd_rainflow_finish(b);
    same = memcmp(a, b, sizeof *a) == 0 && a->half_cycles > 0 && m < n;
  }
  free(a);
  free(b);
  return same;
}

/* random walks on a coarse grid (steps of -2 to 2 levels: runs, plateaus, plateaus at the
   turns), some with long plateaus, and a swing that narrows (its reversals never close: the
   capped stack) */
static void check_turning_points(void) {
  enum { N = 100000 };
  double *x = malloc(N * sizeof *x), *y = malloc(N * sizeof *y);
  if (!x || !y) {
    free(x);
    free(y);
    GD_CHECK(0);
    return;
  }
  unsigned long long s = 0x9E3779B97F4A7C15ULL;
  for (int k = 0; k < 4; k++) {
    double v = 0.0;
    for (int i = 0; i < N; i++) {
      s ^= s << 13;
      s ^= s >> 7;
      s ^= s << 17;
      int step = (int)(s % 5) - 2, hold = k >= 2 && (s >> 20) % 50 == 0;
      if (!hold) v += 0.25 * step;
      x[i] = v;
      if (hold) /* a plateau of up to 200 samples */
        for (int j = (int)((s >> 30) % 200); j > 0 && i + 1 < N; j--) x[++i] = v;
    }
    GD_CHECK(turning_points_same(x, N, y));
  }
  for (int i = 0; i < N; i++) /* 3 samples a half swing, the first two equal */
    x[i] = (i / 3 % 2 ? 1.0 : -1.0) * (1.0 + (double)(N / 3 - i / 3)) * (i % 3 == 2 ? 1.0 : 0.5);
  GD_CHECK(turning_points_same(x, N, y));
  free(x);
  free(y);
}

/* a triangle wave sampled at its bins' midpoints spends the same time in each bin; at a
   constant speed of one revolution per second the revolutions equal the seconds */
static void check_ldd_triangle(void) {
  enum { HALF = 1024, P = 6, N = 2 * HALF * P };
  static double t[N], x[N], w[N], T1[N];
  const double dt = 1.0 / 1024.0; /* binary: the times and their sums are exact */
  for (int i = 0; i < N; i++) {
    int j = i % (2 * HALF);
    t[i] = i * dt;
    x[i] = ((j < HALF ? j : 2 * HALF - 1 - j) + 0.5) / HALF;
    w[i] = 2.0 * M_PI;
    T1[i] = 100.0;
  }
  gd_fatigue *f = malloc(sizeof *f);
  gd_error err = {0};
  if (!f) return;
  GD_CHECK_STATUS(gd_fatigue_series(t, T1, x, w, N, 0.0, 8.738, f, &err), GD_OK);
  double first, width;
  size_t nb = gd_ldd_bins(&f->force, &first, &width);
  /* the finest power-of-two width that holds (0, 1) in 64 bins: 1/64 */
  GD_CHECK_EQ_INT(nb, GD_LDD_BINS);
  GD_CHECK(width == 1.0 / 64 && first == 0.0);
  long long s0 = f->force.axis.kmin - f->force.axis.k0;
  /* 32 samples of each bin per period, each dt but the first and the last (both in bin 0) */
  for (size_t k = 0; k < nb; k++) {
    double want = 32.0 * P * dt - (k == 0 ? dt : 0.0);
    GD_CHECK(f->force.time_s[s0 + (long long)k] == want);
    GD_CHECK_CLOSE(f->force.revolutions[s0 + (long long)k], want, 1e-13, 0);
  }
  GD_CHECK(f->force.total_time_s == t[N - 1]);
  /* a constant T1: one bin, all the time */
  GD_CHECK_EQ_INT(gd_ldd_bins(&f->torque, &first, &width), 1);
  GD_CHECK(first <= 100.0 && 100.0 < first + width);
  GD_CHECK(f->torque.total_time_s == t[N - 1]);
  GD_CHECK_CLOSE(f->reference_cycles, t[N - 1], 1e-13, 0);
  /* the window from the middle: half the time, a step split at the window start */
  double from = t[N / 2] - 0.25 * dt;
  GD_CHECK_STATUS(gd_fatigue_series(t, T1, x, w, N, from, 8.738, f, &err), GD_OK);
  GD_CHECK(f->torque.total_time_s == t[N - 1] - from);
  /* refused: an exponent outside (1, 50], a non-finite row */
  GD_CHECK_STATUS(gd_fatigue_series(t, T1, x, w, N, 0.0, 1.0, f, &err), GD_EINVAL);
  GD_CHECK_STATUS(gd_fatigue_series(t, T1, x, w, N, 0.0, 50.5, f, &err), GD_EINVAL);
  x[7] = GD_NAN;
  GD_CHECK_STATUS(gd_fatigue_series(t, T1, x, w, N, 0.0, 8.738, f, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "row 7") != NULL);
  free(f);
}

/* the spectra written to summary.json read back bin for bin */
static void check_summary_round_trip(void) {
  enum { N = 5000 };
  static double t[N], T1[N], F[N], w[N];
  for (int i = 0; i < N; i++) {
    t[i] = 1e-4 * i;
    T1[i] = 50.0 + 2.5 * sin(1065.0 * t[i]);
    F[i] = 300.0 + 12.0 * sin(8482.3 * t[i]) + 3.0 * sin(1065.0 * t[i]) - 1e-3 * i;
    w[i] = 157.08 + 0.01 * cos(1065.0 * t[i]);
  }
  gd_summary *s = calloc(2, sizeof *s);
  if (!s) return;
  gd_error err = {0};
  snprintf(s->status, sizeof s->status, "complete");
  GD_CHECK_STATUS(gd_fatigue_series(t, T1, F, w, N, 0.1, 8.738, &s->steady_state.fatigue, &err),
                  GD_OK);
  char dir[300], path[400];
  snprintf(dir, sizeof dir, "%s/rt", root);
  snprintf(path, sizeof path, "%s/summary.json", dir);
  GD_CHECK_STATUS(gdi_fs_make_dirs(dir, &err), GD_OK);
  gd_case c;
  gd_case_default(&c);
  GD_CHECK_STATUS(gdi_summary_write(path, &c, s, &err), GD_OK);
  GD_CHECK_STATUS(gd_summary_read(dir, &s[1], &err), GD_OK);
  const gd_fatigue *a = &s[0].steady_state.fatigue, *b = &s[1].steady_state.fatigue;
  GD_CHECK(a->present && b->present);
  GD_CHECK(a->del == b->del && a->sn_exponent == b->sn_exponent &&
           a->reference_cycles == b->reference_cycles);
  const gd_ldd *la[2] = {&a->torque, &a->force}, *lb[2] = {&b->torque, &b->force};
  for (int q = 0; q < 2; q++) {
    double fa, wa, fb, wb;
    size_t na = gd_ldd_bins(la[q], &fa, &wa), nb = gd_ldd_bins(lb[q], &fb, &wb);
    GD_CHECK(na == nb && fa == fb && wa == wb && na > 1);
    long long sa = la[q]->axis.kmin - la[q]->axis.k0, sb = lb[q]->axis.kmin - lb[q]->axis.k0;
    for (size_t k = 0; k < na && k < nb; k++) {
      GD_CHECK(la[q]->time_s[sa + (long long)k] == lb[q]->time_s[sb + (long long)k]);
      GD_CHECK(la[q]->revolutions[sa + (long long)k] == lb[q]->revolutions[sb + (long long)k]);
    }
  }
  double wra, wrb, fa, fb, wma, wmb;
  size_t nra = gd_rainflow_range_bins(&a->rainflow, &wra);
  size_t nrb = gd_rainflow_range_bins(&b->rainflow, &wrb);
  size_t nma = gd_rainflow_mean_bins(&a->rainflow, &fa, &wma);
  size_t nmb = gd_rainflow_mean_bins(&b->rainflow, &fb, &wmb);
  GD_CHECK(nra == nrb && wra == wrb && nma == nmb && fa == fb && wma == wmb && nra > 1);
  for (size_t i = 0; i < nra; i++)
    for (size_t j = 0; j < nma; j++)
      GD_CHECK(gd_rainflow_cycles(&a->rainflow, i, j) == gd_rainflow_cycles(&b->rainflow, i, j));
  GD_CHECK(a->rainflow.half_cycles == b->rainflow.half_cycles);
  /* a damaged object is refused naming its key */
  char *text = NULL;
  GD_CHECK_STATUS(gdi_fs_read_all(path, &text, NULL, &err), GD_OK);
  char *at = text ? strstr(text, "\"range_bin_width\"") : NULL;
  if (at) {
    memcpy(at + 1, "range_bin_wXdth", 15);
    FILE *fo = fopen(path, "w");
    if (fo) {
      fputs(text, fo);
      fclose(fo);
    }
    GD_CHECK_STATUS(gd_summary_read(dir, &s[1], &err), GD_EFORMAT);
    GD_CHECK(strstr(err.msg, "/steady_state/fatigue") != NULL);
  }
  free(text);
  free(s);
}

int main(void) {
  if (!gd_test_make_tmpdir(root, sizeof root, "fatigue")) return 1;
  check_astm_example();
  check_cosine();
  check_bounded_residue();
  check_online_equals_array();
  check_turning_points();
  check_ldd_triangle();
  check_summary_round_trip();
  if (!getenv("GD_TEST_KEEP")) gdi_fs_remove_tree(root);
  return gd_test_summary();
}
