/* SPDX-License-Identifier: GPL-3.0-or-later */
/* analyze.c: gd_analyze: spectra, impacts, 0-1 test, periodicity, Lyapunov, regime of an OUTDIR */
#define _POSIX_C_SOURCE 200809L
#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fsutil.h"
#include "gd_internal.h"
#include "geardyn/gd_json.h"
#include "json_text.h"
#include "summary.h"

/* ------------------------------------------------------------ gd_analyze */

/* OUTDIR/summary.json: GD_OK with the run's status ("complete", "interrupted", "diverged")
   and where it stopped; a missing file leaves status "" (the run never finished: warned by
   the caller); a corrupt one is GD_EFORMAT naming FILE:LINE */
static int read_run_status(const char *outdir, char *status, size_t sz, double *t_stop,
                           char strobe[GD_SUMMARY_STROBE_MAX], gd_error *err) {
  char path[GD_PATH_MAX + 64];
  status[0] = '\0';
  strobe[0] = '\0';
  *t_stop = GD_NAN;
  int rc = gdi_path_join(path, sizeof path, outdir, "summary.json", err);
  if (rc) return rc;
  if (!gdi_fs_exists(path)) return GD_OK;
  char *text = NULL;
  size_t len = 0;
  rc = gdi_fs_read_all(path, &text, &len, err);
  if (rc) return rc;
  if (len == 0) {
    free(text);
    GD_FAIL(err, GD_EFORMAT, "%s: empty file (a damaged output directory)", path);
  }
  /* the parse end from cJSON_ParseWithOpts (thread-safe, unlike cJSON_GetErrorPtr) */
  const char *end = NULL;
  cJSON *root = cJSON_ParseWithOpts(text, &end, 1);
  if (!root) {
    size_t line = 1;
    for (const char *q = text; end && q < end && *q; q++) line += *q == '\n';
    free(text);
    GD_FAIL(err, GD_EFORMAT, "%s:%zu: not valid JSON (a damaged output directory)", path, line);
  }
  free(text);
  const cJSON *st = cJSON_GetObjectItemCaseSensitive(root, "status");
  const cJSON *run = cJSON_GetObjectItemCaseSensitive(root, "run");
  const cJSON *sim = cJSON_GetObjectItemCaseSensitive(run, "simulated_s");
  if (!cJSON_IsString(st) || !st->valuestring[0]) {
    cJSON_Delete(root);
    GD_FAIL(err, GD_EFORMAT, "%s:1: status: missing (not a summary of geardyn simulate)", path);
  }
  snprintf(status, sz, "%s", st->valuestring);
  if (cJSON_IsNumber(sim)) *t_stop = sim->valuedouble;
  /* the strobe its samples were taken with; absent in the summaries of earlier versions */
  const cJSON *pc = cJSON_GetObjectItemCaseSensitive(root, "poincare");
  const cJSON *sn = cJSON_GetObjectItemCaseSensitive(pc, "strobe");
  if (cJSON_IsString(sn)) snprintf(strobe, GD_SUMMARY_STROBE_MAX, "%s", sn->valuestring);
  cJSON_Delete(root);
  return GD_OK;
}

void gd_analyze_opts_default(gd_analyze_opts *o) {
  if (!o) return;
  o->lyapunov = true;
  o->lyapunov_max_s = 2.0;
  o->observable = "dte";
  o->write_json = true;
  o->spectrum_samples_max = GDI_SPECTRUM_SEGMENT;
}

static int column_index(const char *name) {
  for (int i = 0; i < GD_COLUMNS; i++) {
    const char *n = gd_column_name(i);
    if (n && strcmp(n, name) == 0) return i;
  }
  return -1;
}

/* the distinct column indices of use[0..n-1] into cols, in column order; their count */
static size_t column_set(const int *use, size_t n, int *cols) {
  bool want[GD_COLUMNS] = {false};
  for (size_t k = 0; k < n; k++) want[use[k]] = true;
  size_t m = 0;
  for (int c = 0; c < GD_COLUMNS; c++)
    if (want[c]) cols[m++] = c;
  return m;
}

/* one analysis of an OUTDIR or of series in memory: its inputs, the steady window and the
   series resampled on it */
typedef struct {
  const char *outdir;            /* NULL: the series in memory, mts and ps */
  const gd_series *mts;          /* the caller's time series (not owned), when outdir is NULL */
  gd_analyze_opts o;
  int ic_t, ic_obs, ic_p, ic_th; /* column indices of t, the observable, p and thx1 */
  int ic_T1, ic_F, ic_w1;        /* ... of T1, mesh_force and dthx1 (the fatigue spectra) */
  gd_case c;                     /* the case stored in OUTDIR */
  char run_status[16];           /* of its summary.json; "" if there is none */
  double t_stop;
  char ts_path[GD_PATH_MAX + 64]; /* the time series' file, or "the time series" */
  gd_series ps;       /* the Poincare samples (the caller's columns when outdir is NULL) */
  size_t n_rows;      /* the time series' rows, ... */
  double t_first, t_last; /* ... its first and last time (s) */
  gd_strobe strobe;   /* the case's strobe (gd_case_strobe) */
  double period, from, h; /* strobe period, window start, output step */
  size_t m;           /* samples in the window */
  size_t segments, seg; /* the spectra's segments and their samples (one: seg = m) */
  double *y, *th;     /* observable and absolute gear-1 angle on the window's uniform grid:
                         the whole window (one segment) or the current segment */
  double th_first, th_last; /* the angle at the window's first and last sample */
  gd_spectrum sp, so; /* spectrum and order spectrum */
  int order_rc;       /* the order spectrum's outcome (its failure is a warning) */
  size_t np;          /* the Poincare samples in the window: their count, */
  const double *pobs; /* the observable at them: poincare.csv's from the window on, or pz */
  double *pz;         /* strobe samples interpolated in the time series (run stopped early) */
  double lo, hi;      /* the observable's range over the window */
  int fatigue_rc;     /* the fatigue spectra's outcome in the streamed pass ... */
  gd_error fatigue_err; /* ... and its message */
} analyze_run;

static void analyze_run_free(analyze_run *r) {
  gd_spectrum_free(&r->sp);
  gd_spectrum_free(&r->so);
  free(r->y);
  free(r->th);
  free(r->pz);
  if (r->outdir) gd_series_free(&r->ps);
}

/* the options in use (defaults for what is unset), the result cleared and the columns */
static int analyze_setup(const gd_analyze_opts *opts, analyze_run *r, gd_analysis *out,
                         gd_error *err) {
  gd_analyze_opts_default(&r->o);
  if (opts) r->o = *opts;
  if (!r->o.observable) r->o.observable = "dte";
  if (!(r->o.lyapunov_max_s > 0)) r->o.lyapunov_max_s = 2.0;
  if (r->o.spectrum_samples_max == 0) r->o.spectrum_samples_max = GDI_SPECTRUM_SEGMENT;
  memset(out, 0, sizeof *out);
  out->zero_one.K = out->zero_one.K_q1 = out->zero_one.K_q3 = GD_NAN;
  out->lyapunov.largest = out->lyapunov.uncertainty = out->lyapunov.block_stderr = GD_NAN;
  out->period_residual = GD_NAN;

  r->ic_t = column_index("t");
  r->ic_obs = column_index(r->o.observable);
  r->ic_p = column_index("p");
  r->ic_th = column_index("thx1");
  r->ic_T1 = column_index("T1");
  r->ic_F = column_index("mesh_force");
  r->ic_w1 = column_index("dthx1");
  if (r->ic_obs < 0) GD_FAIL(err, GD_EINVAL, "analyze: unknown observable '%s'", r->o.observable);
  snprintf(out->observable, sizeof out->observable, "%s", r->o.observable);
  if (r->o.spectrum_samples_max < 64)
    GD_FAIL(err, GD_EINVAL, "analyze: spectrum_samples_max %zu: at least 64 (0: 2^20)",
            r->o.spectrum_samples_max);
  return GD_OK;
}

/* the strobe of an OUTDIR's samples: the one its summary names; the drive's (when it has a
   frequency) for a summary of an earlier version without the key, which strobed there
   whatever the ripple; the case's own without a summary (a run that never finished) */
static gd_strobe samples_strobe(const gd_case *c, const char *run_status, const char *named) {
  for (int k = GD_STROBE_DRIVE; k <= GD_STROBE_REVOLUTION; k++)
    if (strcmp(named, gd_strobe_name((gd_strobe)k)) == 0) return (gd_strobe)k;
  if (run_status[0] && !named[0] && c->drive.frequency > 0) return GD_STROBE_DRIVE;
  return gd_case_strobe(c);
}

/* inputs: the case stored in OUTDIR, its run status and its Poincare samples (the time
   series is streamed by the stages that read it) */
static int load_outdir(analyze_run *r, gd_error *err) {
  const char *outdir = r->outdir;
  gd_case_default(&r->c);
  int rc = gd_outdir_case(outdir, &r->c, err);
  if (rc != GD_OK) return rc;
  /* the run's own summary: a corrupt one is refused, an unfinished run is warned about below */
  char strobe[GD_SUMMARY_STROBE_MAX];
  rc = read_run_status(outdir, r->run_status, sizeof r->run_status, &r->t_stop, strobe, err);
  if (rc != GD_OK) return rc;
  r->strobe = samples_strobe(&r->c, r->run_status, strobe);
  /* both series must be there: OUTDIR is not a complete output otherwise (refused, not a
     read failure) */
  char pc_path[GD_PATH_MAX + 64];
  rc = gdi_path_join(r->ts_path, sizeof r->ts_path, outdir, "timeseries.h5", err);
  if (!rc && !gdi_fs_exists(r->ts_path))
    rc = gdi_path_join(r->ts_path, sizeof r->ts_path, outdir, "timeseries.csv", err);
  if (!rc) rc = gdi_path_join(pc_path, sizeof pc_path, outdir, "poincare.csv", err);
  if (rc) return rc;
  if (!gdi_fs_exists(r->ts_path))
    GD_FAIL(err, GD_EFORMAT, "%s: no timeseries.h5 or timeseries.csv: not a complete output "
            "directory of geardyn simulate", outdir);
  if (!gdi_fs_exists(pc_path))
    GD_FAIL(err, GD_EFORMAT, "%s: no poincare.csv: not a complete output directory of geardyn "
            "simulate", outdir);
  /* the Poincare samples whole (one row per strobe period): t and the observable, each index
     once (the observable may be t) */
  const int ps_use[2] = {r->ic_t, r->ic_obs};
  int ps_cols[GD_COLUMNS];
  size_t nps = column_set(ps_use, 2, ps_cols);
  return gd_series_read_columns(outdir, "poincare", ps_cols, nps, &r->ps, err);
}

/* rows per chunk of the streamed passes: 512 KiB per column */
enum { STREAM_ROWS = 65536 };

/* the time series' rows in chunks: OUTDIR's file, or the caller's series in memory */
typedef struct row_source {
  const analyze_run *r;
  gdi_series_chunks *rd; /* NULL: the series in memory */
  size_t row;
} row_source;

static int rows_open(const analyze_run *r, const int *use, size_t nuse, row_source *s,
                     gd_error *err) {
  memset(s, 0, sizeof *s);
  s->r = r;
  if (!r->outdir) return GD_OK;
  int cols[GD_COLUMNS];
  size_t ncols = column_set(use, nuse, cols);
  return gdi_series_chunks_open(r->outdir, "timeseries", cols, ncols, STREAM_ROWS, &s->rd, err);
}

/* the next chunk (ch->n = 0 at the end) from row *row0; its columns borrowed until the next */
static int rows_next(row_source *s, gd_series *ch, size_t *row0, gd_error *err) {
  if (s->rd) return gdi_series_chunks_next(s->rd, ch, row0, err);
  const gd_series *mem = s->r->mts;
  size_t k = mem->n - s->row < STREAM_ROWS ? mem->n - s->row : STREAM_ROWS;
  for (int c = 0; c < GD_COLUMNS; c++) ch->col[c] = mem->col[c] ? mem->col[c] + s->row : NULL;
  ch->n = k;
  *row0 = s->row;
  s->row += k;
  return GD_OK;
}

static void rows_close(row_source *s) { gdi_series_chunks_close(s->rd); }

/* each chunk of the columns use[0..nuse-1] in order to fn; once the rows are counted
   (r->n_rows > 0), a series that no longer holds that many is GD_EFORMAT */
typedef int (*rows_fn)(void *user, const gd_series *ch, size_t row0, gd_error *err);
static int rows_each(const analyze_run *r, const int *use, size_t nuse, rows_fn fn, void *user,
                     gd_error *err) {
  row_source s;
  int rc = rows_open(r, use, nuse, &s, err);
  size_t rows = 0;
  while (rc == GD_OK) {
    gd_series ch;
    size_t r0 = 0;
    rc = rows_next(&s, &ch, &r0, err);
    if (rc != GD_OK || ch.n == 0) break;
    rows = r0 + ch.n;
    if (r->n_rows > 0 && rows > r->n_rows) break;
    rc = fn(user, &ch, r0, err);
  }
  rows_close(&s);
  if (rc == GD_OK && r->n_rows > 0 && rows != r->n_rows)
    rc = gdi_fail(err, GD_EFORMAT, "%s: changed while it was read", r->ts_path);
  return rc;
}

/* the time series' row count and its first and last time */
typedef struct time_scan {
  const analyze_run *r;
  size_t n;
  double first, last;
} time_scan;

static int scan_chunk(void *user, const gd_series *ch, size_t row0, gd_error *err) {
  (void)err;
  time_scan *ts = user;
  const double *t = ch->col[ts->r->ic_t];
  if (row0 == 0) ts->first = t[0];
  ts->last = t[ch->n - 1];
  ts->n = row0 + ch->n;
  return GD_OK;
}

static int scan_times(analyze_run *r, gd_error *err) {
  r->n_rows = 0;
  time_scan ts = {r, 0, GD_NAN, GD_NAN};
  int rc = rows_each(r, &r->ic_t, 1, scan_chunk, &ts, err);
  r->n_rows = ts.n;
  r->t_first = ts.first;
  r->t_last = ts.last;
  return rc;
}

/* the rows' columns use[0..nuse-1] resampled on the grid from + k h, k < m, each point's
   values (in the order of use) to sink */
typedef struct resample_feed {
  const analyze_run *r;
  gdi_resampler rs;
  const int *use;
  gdi_resample_sink sink;
  void *user;
} resample_feed;

static int feed_chunk(void *user, const gd_series *ch, size_t row0, gd_error *err) {
  (void)row0;
  resample_feed *f = user;
  const double *v[GDI_RESAMPLE_MAX];
  for (int j = 0; j < f->rs.nv; j++) v[j] = ch->col[f->use[j]];
  return gdi_resampler_add(&f->rs, ch->col[f->r->ic_t], v, ch->n, f->sink, f->user, err);
}

static int resample_pass(const analyze_run *r, const int *use, int nuse, double from, double h,
                         size_t m, gdi_resample_sink sink, void *user, gd_error *err) {
  resample_feed f = {.r = r, .use = use, .sink = sink, .user = user};
  int rc = gdi_resampler_init(&f.rs, nuse, from, h, m, r->t_last, r->n_rows, err);
  if (rc != GD_OK) return rc;
  int cols[GDI_RESAMPLE_MAX + 1] = {r->ic_t};
  for (int j = 0; j < nuse; j++) cols[1 + j] = use[j];
  rc = rows_each(r, cols, (size_t)nuse + 1, feed_chunk, &f, err);
  gdi_resampler_free(&f.rs);
  return rc;
}

/* s, the strobe's period: the drive's 2 pi / omega_T, or for an angle strobe the mean
   spacing of its samples from `from` on (its nominal period at the reference speed with
   fewer than two) */
static double strobe_period(const analyze_run *r, double from) {
  if (r->strobe == GD_STROBE_DRIVE) return 2.0 * M_PI / r->c.drive.frequency;
  const double *pt = r->ps.col[r->ic_t];
  size_t first = 0, n = r->ps.n;
  while (first < n && pt[first] < from) first++;
  if (n - first >= 2) return (pt[n - 1] - pt[first]) / (double)(n - 1 - first);
  double turns = r->strobe == GD_STROBE_MESH ? (double)r->c.gear1.teeth : 1.0;
  return 1.0 / (turns * r->c.drive.initial_speed_hz);
}

/* the spectra's segments: the whole window when it holds at most spectrum_samples_max
   samples, else the fewest equal segments of at most that many (doc/analysis.md,
   "Long runs") */
static void spectrum_segments(analyze_run *r) {
  size_t cap = r->o.spectrum_samples_max;
  r->segments = r->m <= cap ? 1 : (r->m + cap - 1) / cap;
  r->seg = r->m / r->segments;
}

/* the steady-state window: an integer number of strobe periods */
static int steady_window(analyze_run *r, gd_analysis *out, gd_error *err) {
  size_t n = r->n_rows;
  double t0 = r->t_first, tn = r->t_last;
  double from = gdi_steady_from(&r->c);
  double period = strobe_period(r, from);
  if (n < 8)
    GD_FAIL(err, GD_EFORMAT, "%s: holds %zu rows, too few to analyse (at least 8)", r->ts_path,
            n);
  from = fmax(from, t0);
  double nper = floor((tn - from) / period + 1e-9);
  /* a run that stopped early is analysed as far as it went: when it stopped before its steady
     window held one drive period, over the second half of what it wrote (the auto window's
     rule on the time it reached) */
  bool partial = !r->run_status[0] || strcmp(r->run_status, "complete") != 0;
  double from_case = from;
  if (partial && nper < 1) {
    from = 0.5 * (t0 + tn);
    nper = floor((tn - from) / period + 1e-9);
  }
  if (nper < 1)
    GD_FAIL(err, GD_ERANGE,
            "analyze: the steady-state window (%g s to %g s) is shorter than one %s "
            "period (%g s)", from, tn, r->strobe == GD_STROBE_REVOLUTION ? "revolution"
            : r->strobe == GD_STROBE_MESH ? "mesh" : "drive", period);
  double span = nper * period, h = (tn - t0) / (double)(n - 1);
  size_t m = (size_t)floor(span / h + 1e-6);
  if (m < 8) GD_FAIL(err, GD_ERANGE, "analyze: the steady window holds only %zu samples", m);
  out->window_from = from;
  out->window_to = from + span;
  snprintf(out->run_status, sizeof out->run_status, "%s", r->run_status);
  out->partial = partial;
  /* a run that stopped early: a warning saying so, and the case as far as it went, so that
     the Lyapunov re-run covers the same window */
  char moved[160] = "";
  if (partial && from != from_case)
    snprintf(moved, sizeof moved, " (it stopped before its steady window from %g s held a strobe "
             "period: the second half of what it wrote)", from_case);
  const char *what = r->outdir ? r->outdir : "analyze";
  if (!r->run_status[0])
    gdi_warn(err, "%s: %s: the run did not finish; the analysis covers what it wrote, %g s to "
             "%g s%s", what, r->outdir ? "no summary.json" : "no run status",
             out->window_from, out->window_to, moved);
  else if (partial)
    gdi_warn(err, "%s: the run was %s at t = %g s; the analysis covers %g s to %g s of it%s",
             what, r->run_status, isfinite(r->t_stop) ? r->t_stop : tn,
             out->window_from, out->window_to, moved);
  if (partial) {
    r->c.solver.duration = tn;
    r->c.output.steady_state_from = from;
  }
  /* the drive's period and frequency: labels of the spectrum, none without a ripple */
  double drive_period = gdi_has_ripple(&r->c) ? 2.0 * M_PI / r->c.drive.frequency : GD_NAN;
  out->drive_period = drive_period;
  out->drive_frequency = gdi_has_ripple(&r->c) ? 1.0 / drive_period : 0.0;
  snprintf(out->strobe, sizeof out->strobe, "%s", gd_strobe_name(r->strobe));
  out->strobe_period = period;
  r->period = period;
  r->from = from;
  r->h = h;
  r->m = m;
  spectrum_segments(r);
  out->spectrum_segments = r->segments;
  return GD_OK;
}

/* the first Poincare sample in the steady window (r->ps.n if there is none) */
static size_t poincare_first(const analyze_run *r) {
  const double *pt = r->ps.col[r->ic_t];
  size_t p0 = 0;
  while (p0 < r->ps.n && pt[p0] < r->from - 1e-9 * r->period) p0++;
  return p0;
}

/* the power (squared amplitudes) of the segments' spectra, summed: their mean's square
   root is the averaged amplitude spectrum */
typedef struct power_sum {
  double *pow;
  size_t n, count;
  double df;
} power_sum;

static int power_add(power_sum *ps, gd_spectrum *s, gd_error *err) {
  if (!ps->pow) {
    ps->pow = calloc(s->n, sizeof *ps->pow);
    if (!ps->pow) GD_FAIL(err, GD_ENOMEM, "analyze: out of memory for %zu bins", s->n);
    ps->n = s->n;
    ps->df = s->df;
  }
  for (size_t k = 0; k < ps->n && k < s->n; k++) ps->pow[k] += s->amp[k] * s->amp[k];
  ps->count++;
  gd_spectrum_free(s);
  return GD_OK;
}

/* the mean of the segments' power as an amplitude spectrum into out (the sum's array, moved) */
static void power_mean(power_sum *ps, gd_spectrum *out) {
  for (size_t k = 0; k < ps->n; k++) ps->pow[k] = sqrt(ps->pow[k] / (double)ps->count);
  out->n = ps->n;
  out->df = ps->df;
  out->amp = ps->pow;
  ps->pow = NULL;
}

/* the window pass: the observable and gear 1's absolute angle at each grid point; their
   range and ends; the spectrum of each segment; the angle strobe's samples interpolated
   when poincare.csv does not reach the window */
typedef struct window_pass {
  analyze_run *r;
  double w10;           /* rad/s, gear 1's reference rate */
  power_sum spec;       /* the segments' spectra (more than one segment) */
  double step;          /* rad, the angle strobe's step to interpolate at (0: none) */
  double th_prev, y_prev;
  size_t pz_cap;
} window_pass;

/* an angle strobe's samples between grid points k - 1 and k: the observable where the angle
   crosses a multiple of the step upwards, linear between them */
static int angle_strobes(window_pass *wp, double th, double y, gd_error *err) {
  analyze_run *r = wp->r;
  double a = floor(wp->th_prev / wp->step), b = floor(th / wp->step);
  for (double lev = a + 1; lev <= b; lev++) {
    if (r->np == wp->pz_cap) {
      size_t cap = wp->pz_cap ? 2 * wp->pz_cap : 1024;
      double *pz = realloc(r->pz, cap * sizeof *pz);
      if (!pz) GD_FAIL(err, GD_ENOMEM, "analyze: out of memory for %zu strobe samples", cap);
      r->pz = pz;
      wp->pz_cap = cap;
    }
    double u = (lev * wp->step - wp->th_prev) / (th - wp->th_prev);
    r->pz[r->np++] = wp->y_prev + u * (y - wp->y_prev);
  }
  return GD_OK;
}

static int window_point(void *user, size_t k, const double *v, gd_error *err) {
  window_pass *wp = user;
  analyze_run *r = wp->r;
  double y = v[0], th = v[1] + wp->w10 * (r->from + (double)k * r->h);
  if (k == 0) {
    r->th_first = th;
    r->lo = r->hi = y;
  }
  r->th_last = th;
  r->lo = fmin(r->lo, y);
  r->hi = fmax(r->hi, y);
  if (wp->step > 0 && k > 0) {
    int rc = angle_strobes(wp, th, y, err);
    if (rc != GD_OK) return rc;
  }
  wp->th_prev = th;
  wp->y_prev = y;
  if (r->segments == 1) {
    r->y[k] = y;
    r->th[k] = th;
    return GD_OK;
  }
  /* segment by segment; the last one's few spare samples (m - segments seg) are left out */
  size_t i = k % r->seg;
  if (k >= r->segments * r->seg) return GD_OK;
  r->y[i] = y;
  if (i + 1 < r->seg) return GD_OK;
  gd_spectrum s = {0};
  int rc = gd_spectrum_compute(r->y, r->seg, r->h, &s, err);
  return rc == GD_OK ? power_add(&wp->spec, &s, err) : rc;
}

/* the order pass (more than one segment): gear 1's angle cut into `segments` runs of R whole
   revolutions from the window's first sample, the observable of each resampled on its
   angle grid of seg samples, their spectra averaged */
typedef struct order_pass {
  analyze_run *r;
  double w10, revs;     /* R */
  size_t done;          /* segments done */
  double start;         /* rad, the current segment's first angle */
  double *th, *y;       /* its samples, and the one before it */
  size_t n, cap;
  power_sum spec;
} order_pass;

static int order_point(void *user, size_t k, const double *v, gd_error *err) {
  order_pass *op = user;
  analyze_run *r = op->r;
  if (op->done == r->segments) return GD_OK;
  double y = v[0], th = v[1] + op->w10 * (r->from + (double)k * r->h);
  if (op->n > 0 && !(th > op->th[op->n - 1]))
    GD_FAIL(err, GD_EINVAL, "order spectrum: the angle must increase strictly (sample %zu)", k);
  if (op->n == op->cap) {
    size_t cap = op->cap ? 2 * op->cap : r->seg + r->seg / 8 + 16;
    double *a = realloc(op->th, cap * sizeof *a);
    if (a) op->th = a;
    double *b = a ? realloc(op->y, cap * sizeof *b) : NULL;
    if (b) op->y = b;
    if (!a || !b) GD_FAIL(err, GD_ENOMEM, "analyze: out of memory for %zu samples", cap);
    op->cap = cap;
  }
  op->th[op->n] = th;
  op->y[op->n++] = y;
  double end = op->start + op->revs * 2.0 * M_PI;
  if (th < end) return GD_OK;
  gd_spectrum s = {0};
  int rc = gdi_order_spectrum_at(op->th, op->y, op->n, op->start, op->revs, r->seg, &s, err);
  if (rc == GD_OK) rc = power_add(&op->spec, &s, err);
  if (rc != GD_OK) return rc;
  op->done++;
  /* the next segment starts at this one's end: from the sample before it */
  op->th[0] = op->th[op->n - 2];
  op->y[0] = op->y[op->n - 2];
  op->th[1] = th;
  op->y[1] = y;
  op->n = 2;
  op->start = end;
  return GD_OK;
}

/* the order spectrum of a window of several segments; GD_EINVAL (the caller's warning)
   when a segment's angle is not monotonic or the window spans less than a revolution a
   segment */
static int order_segments(analyze_run *r, double w10, gd_error *err) {
  order_pass op = {.r = r, .w10 = w10, .start = r->th_first};
  op.revs = floor((r->th_last - r->th_first) / (2.0 * M_PI) / (double)r->segments);
  if (!(op.revs >= 1))
    GD_FAIL(err, GD_EINVAL, "order spectrum: the angle spans less than a revolution a segment");
  const int use[2] = {r->ic_obs, r->ic_th};
  int rc = resample_pass(r, use, 2, r->from, r->h, r->m, order_point, &op, err);
  if (rc == GD_OK && op.done < r->segments)
    rc = gdi_fail(err, GD_EINVAL, "order spectrum: %zu of %zu segments", op.done, r->segments);
  if (rc == GD_OK) power_mean(&op.spec, &r->so);
  free(op.spec.pow);
  free(op.th);
  free(op.y);
  return rc;
}

/* observable and absolute gear-1 angle on a uniform grid over the window, streamed: the
   mesh frequency from the gear's mean speed, the range, the spectrum and the order spectrum
   (a failure of the order spectrum is kept in r->order_rc for the warning) */
static int window_spectra(analyze_run *r, gd_analysis *out, gd_error *err) {
  size_t cap = r->segments == 1 ? r->m : r->seg;
  r->y = malloc(cap * sizeof *r->y);
  r->th = r->segments == 1 ? malloc(cap * sizeof *r->th) : NULL;
  if (!r->y || (r->segments == 1 && !r->th))
    GD_FAIL(err, GD_ENOMEM, "analyze: out of memory for %zu samples", cap);
  window_pass wp = {.r = r, .w10 = 2.0 * M_PI * gd_case_speed_hz(&r->c)};
  /* the strobe samples of a window that poincare.csv does not reach (a run stopped before
     its steady window, which is where the strobe starts writing): an angle strobe's from
     the grid's angle here, a drive strobe's by interpolated_strobes */
  if (r->strobe != GD_STROBE_DRIVE && out->partial && poincare_first(r) == r->ps.n)
    wp.step = 2.0 * M_PI / (r->strobe == GD_STROBE_MESH ? (double)r->c.gear1.teeth : 1.0);
  const int use[2] = {r->ic_obs, r->ic_th};
  int rc = resample_pass(r, use, 2, r->from, r->h, r->m, window_point, &wp, err);
  if (rc == GD_OK && r->segments > 1) power_mean(&wp.spec, &r->sp);
  free(wp.spec.pow);
  if (rc != GD_OK) return rc;
  int z1 = r->c.gear1.teeth;
  double mean_speed = (r->th_last - r->th_first) / ((double)(r->m - 1) * r->h);
  out->mesh_frequency = z1 * mean_speed / (2.0 * M_PI);
  if (r->segments == 1) rc = gd_spectrum_compute(r->y, r->m, r->h, &r->sp, err);
  if (rc != GD_OK) return rc;
  gd_error oe = gdi_error_child(err); /* its failure is the warning of spectra() */
  if (r->segments == 1)
    r->order_rc = gd_order_spectrum(r->th, r->y, r->m, 0, &r->so, &oe);
  else
    r->order_rc = order_segments(r, wp.w10, &oe);
  /* the grid's samples are not needed after the spectra */
  free(r->y);
  free(r->th);
  r->y = r->th = NULL;
  if (wp.step > 0 && r->np > 0) {
    r->pobs = r->pz;
    gdi_warn(err, "analyze: poincare.csv holds no sample from %g s (the run stopped before "
             "its steady window): the %zu %s-strobe samples of the window are interpolated "
             "in the time series", r->from, r->np, gd_strobe_name(r->strobe));
  }
  return GD_OK;
}

/* the peaks of the spectrum and the order spectrum, labelled */
static void spectra(analyze_run *r, gd_analysis *out, gd_error *err) {
  int z1 = r->c.gear1.teeth;
  /* spectrum with labels (0.3 bin: well above the interpolation bias of isolated lines) */
  out->resolution_hz = r->sp.df;
  out->n_peaks = gd_spectrum_peaks(&r->sp, 1e-3, out->peaks, GD_ANALYSIS_MAX_PEAKS);
  gd_spectrum_label(out->peaks, out->n_peaks, out->mesh_frequency, out->drive_frequency,
                    0.3 * r->sp.df);
  gd_spectrum_lines(&r->sp, &out->spectral_lines, &out->broadband_floor);

  /* order spectrum in the gear-1 angle (needs a forward-turning gear and one revolution) */
  if (r->order_rc == GD_OK) {
    out->order_resolution = r->so.df;
    out->n_order_peaks = gd_spectrum_peaks(&r->so, 1e-3, out->order_peaks, GD_ANALYSIS_MAX_PEAKS);
    gd_order_label(out->order_peaks, out->n_order_peaks, z1, 0.3 * r->so.df);
  } else {
    gdi_warn(err, "analyze: no order spectrum (gear 1 turns less than one revolution in the "
                  "window, or not monotonically)");
  }
}

/* one pass over the rows in chunks: the impact regimes per strobe period (p) and the fatigue
   load spectra (T1, mesh_force, dthx1) of the stored rows from the window's start to the last
   row (the summary's window, at the rows written: every output.every-th step), each the
   numbers of its one-call form (gd_impacts_compute, gd_fatigue_series). The fatigue's
   outcome is kept for its stage (fatigue below). */
typedef struct stream_pass {
  gdi_impacts_acc ia;
  double ta, T1a, Fa, wa; /* the row before the chunk's first */
} stream_pass;

/* the rows r0 .. r0 + ch->n - 1 of the pass */
static void stream_chunk(analyze_run *r, gd_analysis *out, stream_pass *sp, const gd_series *ch,
                         size_t r0) {
  const double *tc = ch->col[r->ic_t], *T1 = ch->col[r->ic_T1], *F = ch->col[r->ic_F];
  const double *w1 = ch->col[r->ic_w1];
  gd_fatigue *fat = &out->fatigue;
  gdi_impacts_add(&sp->ia, tc, ch->col[r->ic_p], ch->n);
  for (size_t i = 0; i < ch->n && r->fatigue_rc == GD_OK; i++) {
    if (!isfinite(tc[i]) || !isfinite(T1[i]) || !isfinite(F[i]) || !isfinite(w1[i])) {
      r->fatigue_rc = gdi_fail(&r->fatigue_err, GD_EINVAL,
                               "gd_fatigue_series: row %zu is not finite", r0 + i);
      break;
    }
    if (r0 + i > 0)
      gd_fatigue_step(fat, r->from, sp->ta, sp->T1a, sp->Fa, sp->wa, tc[i], T1[i], F[i], w1[i]);
    if (tc[i] >= r->from) gd_rainflow_add(&fat->rainflow, F[i]);
    sp->ta = tc[i];
    sp->T1a = T1[i];
    sp->Fa = F[i];
    sp->wa = w1[i];
  }
}

typedef struct stream_ctx {
  analyze_run *r;
  gd_analysis *out;
  stream_pass *sp;
} stream_ctx;

static int stream_each(void *user, const gd_series *ch, size_t row0, gd_error *err) {
  (void)err;
  stream_ctx *x = user;
  stream_chunk(x->r, x->out, x->sp, ch, row0);
  return GD_OK;
}

static int stream_rows(analyze_run *r, gd_analysis *out, gd_error *err) {
  double mesh_cycles = r->c.gear1.teeth * (r->th_last - r->th_first) / (2.0 * M_PI);
  stream_pass sp = {.ta = 0, .T1a = 0, .Fa = 0, .wa = 0};
  int rc = gdi_impacts_begin(&sp.ia, 0.5 * r->c.pair.backlash, r->from, r->period, mesh_cycles,
                             r->t_first, r->t_last, &out->impacts, err);
  if (rc != GD_OK) return rc;
  const double sn = r->c.analysis.sn_exponent;
  r->fatigue_err = gdi_error_child(err);
  r->fatigue_rc = GD_OK;
  if (!(sn > 1.0 && sn <= 50.0))
    r->fatigue_rc = gdi_fail(&r->fatigue_err, GD_EINVAL,
                             "gd_fatigue_series: sn_exponent %g is outside (1, 50]", sn);
  gd_fatigue *fat = &out->fatigue;
  gd_fatigue_init(fat, sn);
  const int use[5] = {r->ic_t, r->ic_p, r->ic_T1, r->ic_F, r->ic_w1};
  stream_ctx x = {r, out, &sp};
  rc = rows_each(r, use, 5, stream_each, &x, err);
  if (rc != GD_OK) return rc;
  gdi_impacts_finish(&sp.ia);
  if (r->fatigue_rc == GD_OK)
    gd_fatigue_finish(fat);
  else
    memset(fat, 0, sizeof *fat);
  return GD_OK;
}

/* a drive strobe's sample k (user: the samples) */
static int strobe_point(void *user, size_t k, const double *v, gd_error *err) {
  (void)err;
  ((double *)user)[k] = v[0];
  return GD_OK;
}

/* the drive strobe's samples of a window that poincare.csv does not reach (a run stopped
   before its steady window, which is where the strobe starts writing): the observable at
   the strobe times k T of the window, interpolated in the time series */
static int interpolated_strobes(analyze_run *r, gd_error *err) {
  double k0 = ceil(r->from / r->period - 1e-9), k1 = floor(r->t_last / r->period + 1e-9);
  if (k1 < k0) return GD_OK;
  size_t m = (size_t)(k1 - k0) + 1;
  r->pz = malloc(m * sizeof *r->pz);
  if (!r->pz) GD_FAIL(err, GD_ENOMEM, "analyze: out of memory for %zu strobe samples", m);
  int rc = resample_pass(r, &r->ic_obs, 1, k0 * r->period, r->period, m, strobe_point, r->pz,
                         err);
  if (rc != GD_OK) return rc;
  r->pobs = r->pz;
  r->np = m;
  gdi_warn(err, "analyze: poincare.csv holds no sample from %g s (the run stopped before its "
           "steady window): the %zu strobe samples of the window are interpolated in the time "
           "series", r->from, m);
  return GD_OK;
}

/* Poincare samples of the observable in the window (the angle strobe's interpolated ones
   were taken by window_spectra) */
static int poincare_window(analyze_run *r, gd_analysis *out, gd_error *err) {
  size_t p0 = poincare_first(r);
  if (r->pobs == r->pz && r->pz) {
    out->poincare_samples = r->np;
    return GD_OK;
  }
  r->np = r->ps.n - p0;
  r->pobs = r->np ? r->ps.col[r->ic_obs] + p0 : NULL;
  if (r->np == 0 && out->partial && r->strobe == GD_STROBE_DRIVE) {
    int rc = interpolated_strobes(r, err);
    if (rc != GD_OK) return rc;
  }
  out->poincare_samples = r->np;
  return GD_OK;
}

/* largest Lyapunov exponent from a re-run of the case; its failure is a warning */
static void lyapunov(const analyze_run *r, gd_analysis *out, gd_error *err) {
  gd_error e2 = gdi_error_child(err);
  int lrc = gd_lyapunov_gear_running(&r->c, 0, r->o.lyapunov_max_s, &out->lyapunov_running,
                                     &out->lyapunov, &e2);
  out->lyapunov_done = lrc == GD_OK;
  out->lyapunov_load_closed = gdi_lyap_closed(&r->c);
  out->lyapunov_load_relay = r->c.load.law == GD_LOAD_RELAY;
  if (lrc != GD_OK) gdi_warn(err, "analyze: no Lyapunov exponent: %s", e2.msg);
}

/* periodicity, 0-1 test and the regime: the rule the sweeps use too (regime.c), the
   motion's size being the observable's peak-to-peak over the window */
static void regime(const analyze_run *r, gd_analysis *out, gd_error *err) {
  gd_regime reg;
  gd_regime_classify_strobe(r->pobs, r->np, r->hi - r->lo, r->c.analysis.seed,
                            out->lyapunov_done ? out->lyapunov.largest : (double)GD_NAN,
                            out->lyapunov_done ? out->lyapunov.uncertainty : (double)GD_NAN,
                            r->strobe, &reg, err);
  snprintf(out->regime, sizeof out->regime, "%s", reg.regime);
  snprintf(out->reason, sizeof out->reason, "%s", reg.reason);
  out->period = reg.period;
  out->period_max = reg.period_max;
  out->period_residual = reg.period_residual;
  out->zero_one = reg.zero_one;
}

/* OUTDIR/analysis.json, atomically */
static int write_analysis_json(const char *outdir, const gd_analysis *out, gd_error *err) {
  char path[GD_PATH_MAX + 32];
  int rc = gdi_path_join(path, sizeof path, outdir, "analysis.json", err);
  if (rc != GD_OK) return rc;
  char *buf = NULL;
  rc = gd_analysis_json(out, &buf, err);
  if (rc == GD_OK) rc = gdi_fs_write_atomic(path, buf, strlen(buf), err);
  gd_free(buf);
  return rc;
}

/* the fatigue load spectra of the streamed pass: its failure, if any, reported here */
static int fatigue(const analyze_run *r, gd_error *err) {
  if (r->fatigue_rc == GD_OK) return GD_OK;
  GD_FAIL(err, r->fatigue_rc, "%s", r->fatigue_err.msg);
}

/* the stages after the inputs are read, each on the results of those before */
static int analyze_window(analyze_run *r, gd_analysis *out, gd_error *err) {
  int rc;
  if ((rc = scan_times(r, err)) != GD_OK) return rc;
  if ((rc = steady_window(r, out, err)) != GD_OK) return rc;
  if ((rc = window_spectra(r, out, err)) != GD_OK) return rc;
  spectra(r, out, err);
  if ((rc = stream_rows(r, out, err)) != GD_OK) return rc;
  if ((rc = poincare_window(r, out, err)) != GD_OK) return rc;
  if ((rc = fatigue(r, err)) != GD_OK) return rc;
  if (r->o.lyapunov) lyapunov(r, out, err);
  regime(r, out, err);
  if (r->outdir && r->o.write_json) return write_analysis_json(r->outdir, out, err);
  return GD_OK;
}

int gd_analyze(const char *outdir, const gd_analyze_opts *opts, gd_analysis *out,
               gd_error *err) {
  if (!outdir || !out) GD_FAIL(err, GD_EINVAL, "analyze: no output directory or result");
  analyze_run r = {.outdir = outdir};
  int rc = analyze_setup(opts, &r, out, err);
  if (rc == GD_OK) rc = load_outdir(&r, err);
  if (rc == GD_OK) rc = analyze_window(&r, out, err);
  analyze_run_free(&r);
  return rc;
}

int gd_analyze_spectra(const char *outdir, const gd_analyze_opts *opts, gd_analysis *out,
                       gd_spectrum *spectrum, gd_spectrum *order, gd_error *err) {
  if (spectrum) *spectrum = (gd_spectrum){0};
  if (order) *order = (gd_spectrum){0};
  if (!outdir || !out) GD_FAIL(err, GD_EINVAL, "analyze: no output directory or result");
  analyze_run r = {.outdir = outdir};
  int rc = analyze_setup(opts, &r, out, err);
  if (rc == GD_OK) rc = load_outdir(&r, err);
  if (rc == GD_OK) rc = scan_times(&r, err);
  if (rc == GD_OK) rc = steady_window(&r, out, err);
  if (rc == GD_OK) rc = window_spectra(&r, out, err);
  if (rc == GD_OK) {
    spectra(&r, out, err);
    if (spectrum) {
      *spectrum = r.sp;
      r.sp = (gd_spectrum){0};
    }
    if (order && r.order_rc == GD_OK) {
      *order = r.so;
      r.so = (gd_spectrum){0};
    }
  }
  analyze_run_free(&r);
  return rc;
}

/* the columns of the series in memory that the analysis reads: present, one length */
static int check_series(const analyze_run *r, const gd_series *ts, const gd_series *pc,
                        gd_error *err) {
  const int ts_use[7] = {r->ic_t, r->ic_obs, r->ic_p, r->ic_th, r->ic_T1, r->ic_F, r->ic_w1};
  for (int k = 0; k < 7; k++)
    if (ts->n > 0 && !ts->col[ts_use[k]])
      GD_FAIL(err, GD_EINVAL, "gd_analyze_series: the time series has no column %s (needed: "
              "t, p, thx1, T1, mesh_force, dthx1 and the observable %s)",
              gd_column_name(ts_use[k]), r->o.observable);
  const int pc_use[2] = {r->ic_t, r->ic_obs};
  for (int k = 0; k < 2; k++)
    if (pc->n > 0 && !pc->col[pc_use[k]])
      GD_FAIL(err, GD_EINVAL, "gd_analyze_series: the Poincare samples have no column %s "
              "(needed: t and the observable %s)", gd_column_name(pc_use[k]), r->o.observable);
  return GD_OK;
}

/* the run's status of gd_analyze_series: one that summary.json can hold, or none */
static int check_run_status(const char *run_status, gd_error *err) {
  static const char *const known[] = {"", "complete", "interrupted", "diverged"};
  for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
    if (strcmp(run_status, known[i]) == 0) return GD_OK;
  GD_FAIL(err, GD_EINVAL, "gd_analyze_series: run_status '%s': expected complete, "
          "interrupted, diverged, or \"\" (NULL) when unknown", run_status);
}

int gd_analyze_series(const gd_case *c, const gd_series *ts, const gd_series *pc,
                      const char *run_status, const gd_analyze_opts *opts, gd_analysis *out,
                      gd_error *err) {
  if (!c || !ts || !pc || !out)
    GD_FAIL(err, GD_EINVAL, "gd_analyze_series: NULL case, time series, Poincare samples or "
            "result");
  if (!run_status) run_status = "";
  analyze_run r = {.outdir = NULL, .mts = ts};
  int rc = analyze_setup(opts, &r, out, err);
  if (rc == GD_OK) rc = check_run_status(run_status, err);
  if (rc == GD_OK) rc = check_series(&r, ts, pc, err);
  if (rc == GD_OK) {
    r.c = *c;
    snprintf(r.run_status, sizeof r.run_status, "%s", run_status);
    r.t_stop = GD_NAN;
    r.strobe = gd_case_strobe(&r.c);
    snprintf(r.ts_path, sizeof r.ts_path, "the time series");
    r.ps = *pc;
    rc = analyze_window(&r, out, err);
  }
  analyze_run_free(&r);
  return rc;
}
