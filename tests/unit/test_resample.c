/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_resample.c: the streamed resampler against one spline over the whole series, in
   chunks of every size; the segment-averaged spectra of a long window against segments
   taken here, and an order tone on a segment's bin read at its amplitude */
#include <gsl/gsl_interp.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gd_internal.h"
#include "gd_test.h"

/* deterministic uniform numbers in [-1, 1) (a 64-bit LCG; the test needs no quality) */
static unsigned long long lcg_state = 987654321;
static double urand(void) {
  lcg_state = lcg_state * 6364136223846793005ULL + 1442695040888963407ULL;
  return (double)(lcg_state >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

typedef struct collect {
  double *v[2];
  size_t next, m;
  int out_of_order;
} collect;

static int collect_point(void *user, size_t k, const double *v, gd_error *err) {
  (void)err;
  collect *c = user;
  if (k != c->next || k >= c->m) c->out_of_order++;
  if (k < c->m) {
    c->v[0][k] = v[0];
    c->v[1][k] = v[1];
  }
  c->next = k + 1;
  return GD_OK;
}

/* n rows at jittered times, a smooth signal with noise and an angle-like ramp; the grid
   starts between rows, is finer than them and runs past the last row (clamped there). The
   piece splines equal the whole series' spline: the cut ends move a value by 0.268^64 of
   the data's scale, so what remains is the rounding of two tridiagonal solves (diagonally
   dominant, condition below 3): a few tens of eps of the data's scale, bounded by 64 eps */
static void check_against_whole_spline(void) {
  const size_t n = 200000;
  double *t = malloc(n * sizeof *t), *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b);
  GD_CHECK(t && a && b);
  if (!t || !a || !b) return;
  const double dt = 1e-4;
  double scale_a = 0, scale_b = 0;
  for (size_t i = 0; i < n; i++) {
    t[i] = (double)i * dt + 0.3 * dt * sin(0.7 * (double)i);
    a[i] = sin(2 * M_PI * 3.0 * t[i]) + 0.2 * sin(2 * M_PI * 370.0 * t[i]) + 0.01 * urand();
    b[i] = 150.0 * t[i] + 1e-3 * sin(2 * M_PI * 25.0 * t[i]);
    scale_a = fmax(scale_a, fabs(a[i]));
    scale_b = fmax(scale_b, fabs(b[i]));
  }
  const double from = t[1000] + 0.37 * dt, h = 0.9 * dt;
  const size_t m = (size_t)floor((t[n - 1] - from) / h) + 3;
  /* the reference: one spline over every row */
  gsl_interp *sa = gsl_interp_alloc(gsl_interp_cspline, n);
  gsl_interp *sb = gsl_interp_alloc(gsl_interp_cspline, n);
  gsl_interp_accel *acc = gsl_interp_accel_alloc();
  double *ra = malloc(m * sizeof *ra), *rb = malloc(m * sizeof *rb);
  double *ga = malloc(m * sizeof *ga), *gb = malloc(m * sizeof *gb);
  GD_CHECK(sa && sb && acc && ra && rb && ga && gb);
  if (!sa || !sb || !acc || !ra || !rb || !ga || !gb) return;
  gsl_interp_init(sa, t, a, n);
  gsl_interp_init(sb, t, b, n);
  for (size_t k = 0; k < m; k++) {
    double tk = fmin(from + (double)k * h, t[n - 1]);
    ra[k] = gsl_interp_eval(sa, t, a, tk, acc);
    rb[k] = gsl_interp_eval(sb, t, b, tk, acc);
  }
  const size_t chunks[] = {1, 7, 129, 1000, 65536, 200000};
  for (size_t c = 0; c < sizeof chunks / sizeof chunks[0]; c++) {
    gdi_resampler rs;
    gd_error err = {0};
    GD_CHECK_STATUS(gdi_resampler_init(&rs, 2, from, h, m, t[n - 1], n, &err), GD_OK);
    collect col = {{ga, gb}, 0, m, 0};
    for (size_t i = 0; i < n; i += chunks[c]) {
      size_t k = n - i < chunks[c] ? n - i : chunks[c];
      const double *v[2] = {a + i, b + i};
      GD_CHECK_STATUS(gdi_resampler_add(&rs, t + i, v, k, collect_point, &col, &err), GD_OK);
    }
    GD_CHECK_EQ_INT(col.next, m);
    GD_CHECK_EQ_INT(col.out_of_order, 0);
    double ea = 0, eb = 0;
    for (size_t k = 0; k < m; k++) {
      ea = fmax(ea, fabs(ga[k] - ra[k]));
      eb = fmax(eb, fabs(gb[k] - rb[k]));
    }
    GD_CHECK(ea <= 64 * 2.2e-16 * scale_a);
    GD_CHECK(eb <= 64 * 2.2e-16 * scale_b);
    /* a row more than the series holds is refused */
    const double *v[2] = {a, b};
    GD_CHECK_STATUS(gdi_resampler_add(&rs, t, v, 1, collect_point, &col, &err), GD_EFORMAT);
    gdi_resampler_free(&rs);
  }
  /* times that do not increase cannot be interpolated */
  t[5000] = t[4999];
  gdi_resampler rs;
  gd_error err = {0};
  GD_CHECK_STATUS(gdi_resampler_init(&rs, 2, from, h, m, t[n - 1], n, &err), GD_OK);
  collect col = {{ga, gb}, 0, m, 0};
  const double *v[2] = {a, b};
  GD_CHECK_STATUS(gdi_resampler_add(&rs, t, v, n, collect_point, &col, &err), GD_EFORMAT);
  gdi_resampler_free(&rs);
  gsl_interp_free(sa);
  gsl_interp_free(sb);
  gsl_interp_accel_free(acc);
  free(t), free(a), free(b), free(ra), free(rb), free(ga), free(gb);
}

/* a steady 40 s series at 10 kHz (no motion beyond the rigid rotation: thx1 = 0, so gear
   1's angle is w t), analysed with spectra of at most 2^15 samples: the 20 s window of
   ~200 k samples in 7 segments. The dte signal is two tones: one exactly on an order bin
   of the order spectrum's segments (R whole revolutions each), one in between */
static void check_segments(void) {
  gd_case c;
  gd_case_default(&c);
  gd_error err = {0};
  GD_CHECK_STATUS(gd_case_set(&c, "solver.duration=40", &err), GD_OK);
  const double h = 1e-4, w = 2 * M_PI * gd_case_speed_hz(&c);
  const size_t n = 400001;
  gd_series ts = {0}, pc = {0};
  ts.n = n;
  const char *names[] = {"t", "dte", "p", "thx1", "T1", "mesh_force", "dthx1"};
  int idx[7];
  for (int j = 0; j < 7; j++) {
    idx[j] = -1;
    for (int k = 0; k < GD_COLUMNS; k++)
      if (strcmp(gd_column_name(k), names[j]) == 0) idx[j] = k;
    GD_CHECK(idx[j] >= 0);
    if (idx[j] < 0) return;
    ts.col[idx[j]] = calloc(n, sizeof(double));
    GD_CHECK(ts.col[idx[j]] != NULL);
    if (!ts.col[idx[j]]) return;
  }
  /* the analysis' own window and segments, computed here as doc/analysis.md states them */
  const double period = 2 * M_PI / c.drive.frequency, t_last = (double)(n - 1) * h;
  const double from = 0.5 * 40.0, span = floor((t_last - from) / period + 1e-9) * period;
  const double hh = t_last / (double)(n - 1);
  const size_t m = (size_t)floor(span / hh + 1e-6), cap = (size_t)1 << 15;
  const size_t K = (m + cap - 1) / cap, seg = m / K;
  const double revs = floor(w * (double)(m - 1) * hh / (2 * M_PI) / (double)K);
  const double order_on_bin = 400.0 / revs * 1.0; /* 400 bins of 1/R orders */
  const double A1 = 2e-6, A2 = 5e-7, f2 = 1234.567;
  for (size_t i = 0; i < n; i++) {
    double t = (double)i * h;
    ts.col[idx[0]][i] = t;
    ts.col[idx[1]][i] = A1 * sin(order_on_bin * w * t) + A2 * sin(2 * M_PI * f2 * t);
    ts.col[idx[4]][i] = 50.0;
    ts.col[idx[5]][i] = 1000.0;
    ts.col[idx[6]][i] = w;
  }
  /* Poincare samples at the drive's period */
  size_t np = (size_t)floor(t_last / period) + 1;
  pc.n = np;
  pc.col[idx[0]] = malloc(np * sizeof(double));
  pc.col[idx[1]] = malloc(np * sizeof(double));
  GD_CHECK(pc.col[idx[0]] && pc.col[idx[1]]);
  if (!pc.col[idx[0]] || !pc.col[idx[1]]) return;
  for (size_t k = 0; k < np; k++) {
    double t = (double)k * period;
    pc.col[idx[0]][k] = t;
    pc.col[idx[1]][k] = A1 * sin(order_on_bin * w * t) + A2 * sin(2 * M_PI * f2 * t);
  }
  gd_analyze_opts o;
  gd_analyze_opts_default(&o);
  o.lyapunov = false;
  o.write_json = false;
  o.spectrum_samples_max = cap;
  gd_analysis *a = malloc(sizeof *a);
  GD_CHECK(a != NULL);
  if (!a) return;
  GD_CHECK_STATUS(gd_analyze_series(&c, &ts, &pc, "complete", &o, a, &err), GD_OK);
  GD_CHECK_EQ_INT(a->spectrum_segments, K);
  GD_CHECK(K == 7);
  GD_CHECK_CLOSE(a->resolution_hz, 1.0 / ((double)seg * hh), 1e-12, 0);
  GD_CHECK_CLOSE(a->order_resolution, 1.0 / revs, 1e-12, 0);

  /* the time spectrum: the mean power of the K segments' spectra, taken here from the rows
     (the grid falls on them: resampling returns their values to rounding) */
  double *pow = NULL;
  size_t nb = 0;
  double df = 0;
  for (size_t s = 0; s < K; s++) {
    size_t i0 = (size_t)llround(from / h) + s * seg;
    gd_spectrum sp = {0};
    GD_CHECK_STATUS(gd_spectrum_compute(ts.col[idx[1]] + i0, seg, hh, &sp, &err), GD_OK);
    if (!pow) {
      nb = sp.n;
      df = sp.df;
      pow = calloc(nb, sizeof *pow);
      if (!pow) return;
    }
    for (size_t k = 0; k < nb; k++) pow[k] += sp.amp[k] * sp.amp[k] / (double)K;
    gd_spectrum_free(&sp);
  }
  for (size_t k = 0; k < nb; k++) pow[k] = sqrt(pow[k]);
  gd_spectrum mine = {nb, df, pow};
  gd_peak pk[GD_ANALYSIS_MAX_PEAKS];
  size_t npk = gd_spectrum_peaks(&mine, 1e-3, pk, GD_ANALYSIS_MAX_PEAKS);
  GD_CHECK_EQ_INT(a->n_peaks, npk);
  for (size_t k = 0; k < npk && k < a->n_peaks; k++) {
    GD_CHECK_CLOSE(a->peaks[k].frequency, pk[k].frequency, 1e-9, 0);
    GD_CHECK_CLOSE(a->peaks[k].amplitude, pk[k].amplitude, 1e-9, 0);
  }
  gd_spectrum_free(&mine);

  /* the order spectrum: the on-bin tone at its order and amplitude (the spline's error on a
     tone sampled ~ 45 times a cycle is ~ (2 pi / 45)^4 / 384 of it, 1e-6), the other tone
     at f2 / (w / 2 pi) orders */
  bool on_bin = false, other = false;
  for (size_t k = 0; k < a->n_order_peaks; k++) {
    double o_k = a->order_peaks[k].frequency, amp = a->order_peaks[k].amplitude;
    if (fabs(o_k - order_on_bin) < 1e-9 * order_on_bin && fabs(amp - A1) < 1e-6 * A1)
      on_bin = true;
    if (fabs(o_k - f2 / (w / (2 * M_PI))) < 0.3 / revs) other = true;
  }
  GD_CHECK(on_bin);
  GD_CHECK(other);
  free(a);
  for (int j = 0; j < 7; j++) free(ts.col[idx[j]]);
  free(pc.col[idx[0]]);
  free(pc.col[idx[1]]);
}

/* an option below the least segment is refused, naming it */
static void check_bad_option(void) {
  gd_case c;
  gd_case_default(&c);
  gd_series ts = {0}, pc = {0};
  gd_analyze_opts o;
  gd_analyze_opts_default(&o);
  o.spectrum_samples_max = 10;
  gd_analysis *a = malloc(sizeof *a);
  if (!a) return;
  gd_error err = {0};
  GD_CHECK_STATUS(gd_analyze_series(&c, &ts, &pc, "complete", &o, a, &err), GD_EINVAL);
  GD_CHECK(strstr(err.msg, "spectrum_samples_max") != NULL);
  free(a);
}

int main(void) {
  check_against_whole_spline();
  check_segments();
  check_bad_option();
  return gd_test_summary();
}
