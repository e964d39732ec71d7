/* SPDX-License-Identifier: GPL-3.0-or-later */
/* analyze.c: gd_analyze: spectra, impacts, 0-1 test, periodicity, Lyapunov, regime of an OUTDIR */
#define _POSIX_C_SOURCE 200809L
#include <cjson/cJSON.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>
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
}

static int column_index(const char *name) {
  for (int i = 0; i < GD_COLUMNS; i++) {
    const char *n = gd_column_name(i);
    if (n && strcmp(n, name) == 0) return i;
  }
  return -1;
}

/* resample column x of (t, x) at from + k h, k < m, with a cubic spline (exact at the nodes
   when the output steps are uniform already) */
static int resample(const double *t, const double *x, size_t n, double from, double h, size_t m,
                    double *y, gd_error *err) {
  gsl_set_error_handler_off(); /* GSL must return errors, never abort */
  gsl_interp *sp = gsl_interp_alloc(gsl_interp_cspline, n);
  gsl_interp_accel *acc = gsl_interp_accel_alloc();
  int rc = GD_OK;
  if (!sp || !acc || gsl_interp_init(sp, t, x, n) != GSL_SUCCESS) {
    rc = gdi_fail(err, GD_EFORMAT, "analyze: the time series cannot be interpolated "
                                   "(times not increasing?)");
  } else {
    for (size_t k = 0; k < m; k++) {
      double tk = fmin(from + (double)k * h, t[n - 1]);
      y[k] = gsl_interp_eval(sp, t, x, tk, acc);
    }
  }
  gsl_interp_accel_free(acc);
  gsl_interp_free(sp);
  return rc;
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
  const char *outdir;            /* NULL: the series in memory, mts and mps */
  const gd_series *mts, *mps;    /* the caller's series (not owned), when outdir is NULL */
  gd_analyze_opts o;
  int ic_t, ic_obs, ic_p, ic_th; /* column indices of t, the observable, p and thx1 */
  int ic_T1, ic_F, ic_w1;        /* ... of T1, mesh_force and dthx1 (the fatigue spectra) */
  gd_case c;                     /* the case stored in OUTDIR */
  char run_status[16];           /* of its summary.json; "" if there is none */
  double t_stop;
  char ts_path[GD_PATH_MAX + 64]; /* the time series' file, or "the time series" */
  gd_series ts, ps;   /* the time series and the Poincare samples (the caller's columns when
                         outdir is NULL) */
  gd_strobe strobe;   /* the case's strobe (gd_case_strobe) */
  double period, from, h; /* strobe period, window start, output step */
  size_t m;           /* samples in the window */
  double *y, *th;     /* observable and absolute gear-1 angle on the window's uniform grid */
  gd_spectrum sp, so; /* spectrum and order spectrum */
  size_t p0, np;      /* the Poincare samples in the window: their first and their count */
  const double *pobs; /* the observable at them: poincare.csv's from p0, or pz */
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
  if (r->outdir) {
    gd_series_free(&r->ts);
    gd_series_free(&r->ps);
  }
}

/* the options in use (defaults for what is unset), the result cleared and the columns */
static int analyze_setup(const gd_analyze_opts *opts, analyze_run *r, gd_analysis *out,
                         gd_error *err) {
  gd_analyze_opts_default(&r->o);
  if (opts) r->o = *opts;
  if (!r->o.observable) r->o.observable = "dte";
  if (!(r->o.lyapunov_max_s > 0)) r->o.lyapunov_max_s = 2.0;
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

/* inputs: the case stored in OUTDIR, its run status and its two series */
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
  /* whole columns only where the whole window is needed: t and the observable, which the
     spectra resample (thx1 follows in resample_window, one column at a time; p, T1,
     mesh_force and dthx1 are streamed in chunks by stream_rows); the Poincare samples: t
     and the observable. Each index once (the observable may be t). */
  const int ts_use[2] = {r->ic_t, r->ic_obs};
  const int ps_use[2] = {r->ic_t, r->ic_obs};
  int ts_cols[GD_COLUMNS], ps_cols[GD_COLUMNS];
  size_t nts = column_set(ts_use, 2, ts_cols), nps = column_set(ps_use, 2, ps_cols);
  rc = gd_series_read_columns(outdir, "timeseries", ts_cols, nts, &r->ts, err);
  if (rc != GD_OK) return rc;
  return gd_series_read_columns(outdir, "poincare", ps_cols, nps, &r->ps, err);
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

/* the steady-state window: an integer number of strobe periods */
static int steady_window(analyze_run *r, gd_analysis *out, gd_error *err) {
  const double *t = r->ts.col[r->ic_t];
  size_t n = r->ts.n;
  double from = gdi_steady_from(&r->c);
  double period = strobe_period(r, from);
  if (n < 8)
    GD_FAIL(err, GD_EFORMAT, "%s: holds %zu rows, too few to analyse (at least 8)", r->ts_path,
            n);
  from = fmax(from, t[0]);
  double nper = floor((t[n - 1] - from) / period + 1e-9);
  /* a run that stopped early is analysed as far as it went: when it stopped before its steady
     window held one drive period, over the second half of what it wrote (the auto window's
     rule on the time it reached) */
  bool partial = !r->run_status[0] || strcmp(r->run_status, "complete") != 0;
  double from_case = from;
  if (partial && nper < 1) {
    from = 0.5 * (t[0] + t[n - 1]);
    nper = floor((t[n - 1] - from) / period + 1e-9);
  }
  if (nper < 1)
    GD_FAIL(err, GD_ERANGE,
            "analyze: the steady-state window (%g s to %g s) is shorter than one %s "
            "period (%g s)", from, t[n - 1], r->strobe == GD_STROBE_REVOLUTION ? "revolution"
            : r->strobe == GD_STROBE_MESH ? "mesh" : "drive", period);
  double span = nper * period, h = (t[n - 1] - t[0]) / (double)(n - 1);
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
             what, r->run_status, isfinite(r->t_stop) ? r->t_stop : t[n - 1],
             out->window_from, out->window_to, moved);
  if (partial) {
    r->c.solver.duration = t[n - 1];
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
  return GD_OK;
}

/* the first Poincare sample in the steady window (r->ps.n if there is none) */
static size_t poincare_first(const analyze_run *r) {
  const double *pt = r->ps.col[r->ic_t];
  size_t p0 = 0;
  while (p0 < r->ps.n && pt[p0] < r->from - 1e-9 * r->period) p0++;
  return p0;
}

/* observable and absolute gear-1 angle on a uniform grid over the window; the mesh
   frequency from the gear's mean speed */
static int resample_window(analyze_run *r, gd_analysis *out, gd_error *err) {
  const double *t = r->ts.col[r->ic_t];
  size_t n = r->ts.n, m = r->m;
  double from = r->from, h = r->h;
  r->y = malloc(m * sizeof *r->y);
  r->th = malloc(m * sizeof *r->th);
  if (!r->y || !r->th) GD_FAIL(err, GD_ENOMEM, "analyze: out of memory for %zu samples", m);
  int rc;
  if ((rc = resample(t, r->ts.col[r->ic_obs], n, from, h, m, r->y, err)) != GD_OK) return rc;
  /* the observable's column is needed again only to interpolate the strobe samples of a run
     that stopped before poincare.csv reached its window (interpolated_strobes) */
  if (r->outdir && r->ic_obs != r->ic_t && !(out->partial && poincare_first(r) == r->ps.n)) {
    free(r->ts.col[r->ic_obs]);
    r->ts.col[r->ic_obs] = NULL;
  }
  if (r->ts.col[r->ic_th]) {
    rc = resample(t, r->ts.col[r->ic_th], n, from, h, m, r->th, err);
  } else {
    gd_series one;
    rc = gd_series_read_columns(r->outdir, "timeseries", &r->ic_th, 1, &one, err);
    if (rc == GD_OK && one.n != n)
      rc = gdi_fail(err, GD_EFORMAT, "%s: changed while it was read", r->ts_path);
    if (rc == GD_OK) rc = resample(t, one.col[r->ic_th], n, from, h, m, r->th, err);
    gd_series_free(&one);
  }
  if (rc != GD_OK) return rc;
  double *th = r->th;
  double w10 = 2.0 * M_PI * gd_case_speed_hz(&r->c);
  for (size_t k = 0; k < m; k++) th[k] += w10 * (from + (double)k * h);
  int z1 = r->c.gear1.teeth;
  double mean_speed = (th[m - 1] - th[0]) / ((double)(m - 1) * h);
  out->mesh_frequency = z1 * mean_speed / (2.0 * M_PI);
  return GD_OK;
}

/* the spectrum and the order spectrum of the observable, their peaks labelled */
static int spectra(analyze_run *r, gd_analysis *out, gd_error *err) {
  int z1 = r->c.gear1.teeth;
  /* spectrum with labels (0.3 bin: well above the interpolation bias of isolated lines) */
  int rc = gd_spectrum_compute(r->y, r->m, r->h, &r->sp, err);
  if (rc != GD_OK) return rc;
  out->resolution_hz = r->sp.df;
  out->n_peaks = gd_spectrum_peaks(&r->sp, 1e-3, out->peaks, GD_ANALYSIS_MAX_PEAKS);
  gd_spectrum_label(out->peaks, out->n_peaks, out->mesh_frequency, out->drive_frequency,
                    0.3 * r->sp.df);
  gd_spectrum_lines(&r->sp, &out->spectral_lines, &out->broadband_floor);

  /* order spectrum in the gear-1 angle (needs a forward-turning gear and one revolution) */
  gd_error oe = gdi_error_child(err); /* its failure is the warning below */
  int orc = gd_order_spectrum(r->th, r->y, r->m, 0, &r->so, &oe);
  if (orc == GD_OK) {
    out->order_resolution = r->so.df;
    out->n_order_peaks = gd_spectrum_peaks(&r->so, 1e-3, out->order_peaks, GD_ANALYSIS_MAX_PEAKS);
    gd_order_label(out->order_peaks, out->n_order_peaks, z1, 0.3 * r->so.df);
  } else {
    gdi_warn(err, "analyze: no order spectrum (gear 1 turns less than one revolution in the "
                  "window, or not monotonically)");
  }
  return GD_OK;
}

/* rows per chunk of the streamed pass: 2 MB per column */
enum { STREAM_ROWS = 65536 };

/* one pass over the rows in chunks: the impact regimes per strobe period (p) and the fatigue
   load spectra (T1, mesh_force, dthx1) of the stored rows from the window's start to the last
   row (the summary's window, at the rows written: every output.every-th step), each the
   numbers of its one-call form (gd_impacts_compute, gd_fatigue_series). The fatigue's
   outcome is kept for its stage (fatigue below). */
typedef struct stream_pass {
  gdi_impacts_acc ia;
  double T1a, Fa, wa; /* the row before the chunk's first */
} stream_pass;

/* the rows r0 .. r0 + ch->n - 1 of the pass (t: the whole time column) */
static void stream_chunk(analyze_run *r, gd_analysis *out, stream_pass *sp, const double *t,
                         const gd_series *ch, size_t r0) {
  const double *tc = t + r0, *T1 = ch->col[r->ic_T1], *F = ch->col[r->ic_F];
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
      gd_fatigue_step(fat, r->from, t[r0 + i - 1], sp->T1a, sp->Fa, sp->wa, tc[i], T1[i], F[i],
                      w1[i]);
    if (tc[i] >= r->from) gd_rainflow_add(&fat->rainflow, F[i]);
    sp->T1a = T1[i];
    sp->Fa = F[i];
    sp->wa = w1[i];
  }
}

/* the rows of OUTDIR's time series in chunks through stream_chunk: the count of rows read */
static int stream_file(analyze_run *r, gd_analysis *out, stream_pass *sp, size_t *rows,
                       gd_error *err) {
  const double *t = r->ts.col[r->ic_t];
  const int use[4] = {r->ic_p, r->ic_T1, r->ic_F, r->ic_w1};
  int cols[GD_COLUMNS];
  size_t ncols = column_set(use, 4, cols);
  gdi_series_chunks *rd = NULL;
  int rc = gdi_series_chunks_open(r->outdir, "timeseries", cols, ncols, STREAM_ROWS, &rd, err);
  size_t row = 0;
  while (rc == GD_OK) {
    gd_series ch;
    size_t r0 = 0;
    rc = gdi_series_chunks_next(rd, &ch, &r0, err);
    if (rc != GD_OK || ch.n == 0) break;
    if (r0 + ch.n > r->ts.n) {
      rc = gdi_fail(err, GD_EFORMAT, "%s: changed while it was read", r->ts_path);
      break;
    }
    stream_chunk(r, out, sp, t, &ch, r0);
    row = r0 + ch.n;
  }
  gdi_series_chunks_close(rd);
  *rows = row;
  return rc;
}

static int stream_rows(analyze_run *r, gd_analysis *out, gd_error *err) {
  const double *t = r->ts.col[r->ic_t];
  size_t n = r->ts.n, m = r->m;
  double mesh_cycles = r->c.gear1.teeth * (r->th[m - 1] - r->th[0]) / (2.0 * M_PI);
  stream_pass sp = {.T1a = 0, .Fa = 0, .wa = 0};
  int rc = gdi_impacts_begin(&sp.ia, 0.5 * r->c.pair.backlash, r->from, r->period, mesh_cycles,
                             t[0], t[n - 1], &out->impacts, err);
  if (rc != GD_OK) return rc;
  const double sn = r->c.analysis.sn_exponent;
  r->fatigue_err = gdi_error_child(err);
  r->fatigue_rc = GD_OK;
  if (!(sn > 1.0 && sn <= 50.0))
    r->fatigue_rc = gdi_fail(&r->fatigue_err, GD_EINVAL,
                             "gd_fatigue_series: sn_exponent %g is outside (1, 50]", sn);
  gd_fatigue *fat = &out->fatigue;
  gd_fatigue_init(fat, sn);
  size_t row = n;
  if (r->outdir)
    rc = stream_file(r, out, &sp, &row, err);
  else
    stream_chunk(r, out, &sp, t, r->mts, 0);
  if (rc == GD_OK && row != n)
    rc = gdi_fail(err, GD_EFORMAT, "%s: changed while it was read", r->ts_path);
  if (rc != GD_OK) return rc;
  gdi_impacts_finish(&sp.ia);
  if (r->fatigue_rc == GD_OK)
    gd_fatigue_finish(fat);
  else
    memset(fat, 0, sizeof *fat);
  return GD_OK;
}

/* interpolated_strobes for an angle strobe: the observable where gear 1's absolute angle on
   the window's uniform grid (r->th) crosses a multiple of the strobe's angle upwards, linear
   between grid points */
static int interpolated_angle_strobes(analyze_run *r, gd_error *err) {
  double step = 2.0 * M_PI / (r->strobe == GD_STROBE_MESH ? (double)r->c.gear1.teeth : 1.0);
  size_t m = r->m, cap = 0;
  for (size_t k = 1; k < m; k++) {
    double a = floor(r->th[k - 1] / step), b = floor(r->th[k] / step);
    if (b > a) cap += (size_t)(b - a);
  }
  if (cap == 0) return GD_OK;
  r->pz = malloc(cap * sizeof *r->pz);
  if (!r->pz) GD_FAIL(err, GD_ENOMEM, "analyze: out of memory for %zu strobe samples", cap);
  size_t np = 0;
  for (size_t k = 1; k < m && np < cap; k++) {
    double a = floor(r->th[k - 1] / step), b = floor(r->th[k] / step);
    for (double lev = a + 1; lev <= b && np < cap; lev++) {
      double u = (lev * step - r->th[k - 1]) / (r->th[k] - r->th[k - 1]);
      r->pz[np++] = r->y[k - 1] + u * (r->y[k] - r->y[k - 1]);
    }
  }
  r->pobs = r->pz;
  r->np = np;
  gdi_warn(err, "analyze: poincare.csv holds no sample from %g s (the run stopped before its "
           "steady window): the %zu %s-strobe samples of the window are interpolated in the "
           "time series", r->from, np, gd_strobe_name(r->strobe));
  return GD_OK;
}

/* the strobe samples of a window that poincare.csv does not reach (a run stopped before its
   steady window, which is where the strobe starts writing): the observable at the strobe times
   k T of the window, interpolated in the time series */
static int interpolated_strobes(analyze_run *r, gd_error *err) {
  if (r->strobe != GD_STROBE_DRIVE) return interpolated_angle_strobes(r, err);
  const double *t = r->ts.col[r->ic_t];
  size_t n = r->ts.n;
  double k0 = ceil(r->from / r->period - 1e-9), k1 = floor(t[n - 1] / r->period + 1e-9);
  if (k1 < k0) return GD_OK;
  size_t m = (size_t)(k1 - k0) + 1;
  r->pz = malloc(m * sizeof *r->pz);
  if (!r->pz) GD_FAIL(err, GD_ENOMEM, "analyze: out of memory for %zu strobe samples", m);
  int rc = resample(t, r->ts.col[r->ic_obs], n, k0 * r->period, r->period, m, r->pz, err);
  if (rc != GD_OK) return rc;
  r->pobs = r->pz;
  r->np = m;
  gdi_warn(err, "analyze: poincare.csv holds no sample from %g s (the run stopped before its "
           "steady window): the %zu strobe samples of the window are interpolated in the time "
           "series", r->from, m);
  return GD_OK;
}

/* Poincare samples of the observable in the window; the observable's range over it */
static int poincare_window(analyze_run *r, gd_analysis *out, gd_error *err) {
  size_t p0 = poincare_first(r);
  r->p0 = p0;
  r->np = r->ps.n - p0;
  r->pobs = r->np ? r->ps.col[r->ic_obs] + p0 : NULL;
  if (r->np == 0 && out->partial) {
    int rc = interpolated_strobes(r, err);
    if (rc != GD_OK) return rc;
  }
  out->poincare_samples = r->np;
  double lo = GD_INF, hi = -GD_INF;
  for (size_t k = 0; k < r->m; k++) {
    lo = fmin(lo, r->y[k]);
    hi = fmax(hi, r->y[k]);
  }
  r->lo = lo;
  r->hi = hi;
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
  if ((rc = steady_window(r, out, err)) != GD_OK) return rc;
  if ((rc = resample_window(r, out, err)) != GD_OK) return rc;
  if ((rc = spectra(r, out, err)) != GD_OK) return rc;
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
  analyze_run r = {.outdir = NULL, .mts = ts, .mps = pc};
  int rc = analyze_setup(opts, &r, out, err);
  if (rc == GD_OK) rc = check_run_status(run_status, err);
  if (rc == GD_OK) rc = check_series(&r, ts, pc, err);
  if (rc == GD_OK) {
    r.c = *c;
    snprintf(r.run_status, sizeof r.run_status, "%s", run_status);
    r.t_stop = GD_NAN;
    r.strobe = gd_case_strobe(&r.c);
    snprintf(r.ts_path, sizeof r.ts_path, "the time series");
    r.ts = *ts;
    r.ps = *pc;
    rc = analyze_window(&r, out, err);
  }
  analyze_run_free(&r);
  return rc;
}

/* ------------------------------------------------------------ JSON */

static void add_num(cJSON *o, const char *key, double v) {
  if (isfinite(v))
    cJSON_AddNumberToObject(o, key, v);
  else
    cJSON_AddNullToObject(o, key);
}

static cJSON *peaks_json(const gd_peak *pk, size_t n, const char *fkey) {
  cJSON *arr = cJSON_CreateArray();
  for (size_t i = 0; arr && i < n; i++) {
    cJSON *p = cJSON_CreateObject();
    add_num(p, fkey, pk[i].frequency);
    add_num(p, "amplitude", pk[i].amplitude);
    if (pk[i].label[0])
      cJSON_AddStringToObject(p, "label", pk[i].label);
    else
      cJSON_AddNullToObject(p, "label");
    cJSON_AddItemToArray(arr, p);
  }
  return arr;
}

/* the evidence the regime rests on */
static void evidence_json(cJSON *root, const gd_analysis *a) {
  cJSON *ev = cJSON_AddObjectToObject(root, "evidence");
  cJSON_AddStringToObject(ev, "reason", a->reason);
  cJSON *per = cJSON_AddObjectToObject(ev, "periodicity");
  if (a->period > 0)
    cJSON_AddNumberToObject(per, "period", a->period);
  else
    cJSON_AddNullToObject(per, "period");
  add_num(per, "residual", a->period_residual);
  cJSON_AddNumberToObject(per, "max_period", a->period_max);
  cJSON_AddNumberToObject(per, "tolerance", 1e-3);
  cJSON_AddStringToObject(per, "strobe", a->strobe);
  add_num(per, "strobe_period_s", a->strobe_period);
  add_num(ev, "zero_one_K", a->zero_one.K);
  add_num(ev, "lyapunov_largest", a->lyapunov_done ? a->lyapunov.largest : (double)GD_NAN);
  add_num(ev, "lyapunov_uncertainty", a->lyapunov_done ? a->lyapunov.uncertainty : (double)GD_NAN);
  cJSON_AddNumberToObject(ev, "spectral_lines", (double)a->spectral_lines);
  add_num(ev, "broadband_floor", a->broadband_floor);
}

/* the Lyapunov exponent and its running estimate; null when there is none */
static void lyapunov_json(cJSON *root, const gd_analysis *a) {
  if (!a->lyapunov_done) {
    cJSON_AddNullToObject(root, "lyapunov");
    return;
  }
  cJSON *ly = cJSON_AddObjectToObject(root, "lyapunov");
  add_num(ly, "largest", a->lyapunov.largest);
  add_num(ly, "uncertainty", a->lyapunov.uncertainty);
  add_num(ly, "block_stderr", a->lyapunov.block_stderr);
  add_num(ly, "running_final", a->lyapunov.running_final);
  add_num(ly, "running_spread", a->lyapunov.running_spread);
  add_num(ly, "fit_offset", a->lyapunov.fit_offset);
  add_num(ly, "fit_from_s", a->lyapunov.fit_from);
  add_num(ly, "window_s", a->lyapunov.window);
  add_num(ly, "interval_s", a->lyapunov.interval);
  cJSON_AddNumberToObject(ly, "intervals", (double)a->lyapunov.intervals);
  cJSON_AddBoolToObject(ly, "open_loop_load", !a->lyapunov_load_closed);
  cJSON_AddStringToObject(ly, "metric",
                          "mass-weighted (q, v), rigid rotation projected out");
  /* the running estimate (decimated), for the convergence figure of geardyn report */
  const gd_lyap_running *lr = &a->lyapunov_running;
  if (lr->n > 0) {
    cJSON *run = cJSON_AddObjectToObject(ly, "running");
    cJSON *ts = cJSON_AddArrayToObject(run, "t_s");
    cJSON *es = cJSON_AddArrayToObject(run, "estimate");
    for (size_t k = 0; k < lr->n && ts && es; k++) {
      cJSON_AddItemToArray(ts, cJSON_CreateNumber(lr->t[k]));
      cJSON_AddItemToArray(es, isfinite(lr->estimate[k]) ? cJSON_CreateNumber(lr->estimate[k])
                                                          : cJSON_CreateNull());
    }
  }
}

/* the 0-1 test and the impact counts */
static void zero_one_impacts_json(cJSON *root, const gd_analysis *a) {
  cJSON *zo = cJSON_AddObjectToObject(root, "zero_one_test");
  add_num(zo, "K", a->zero_one.K);
  add_num(zo, "K_q1", a->zero_one.K_q1);
  add_num(zo, "K_q3", a->zero_one.K_q3);
  cJSON_AddStringToObject(zo, "observable", a->observable);
  cJSON_AddNumberToObject(zo, "samples", (double)a->zero_one.samples);
  cJSON_AddNumberToObject(zo, "n_cut", (double)a->zero_one.n_cut);

  cJSON *im = cJSON_AddObjectToObject(root, "impacts");
  cJSON_AddNumberToObject(im, "periods", (double)a->impacts.periods);
  cJSON_AddNumberToObject(im, "none", (double)a->impacts.none);
  cJSON_AddNumberToObject(im, "single_sided", (double)a->impacts.single_sided);
  cJSON_AddNumberToObject(im, "double_sided", (double)a->impacts.double_sided);
  add_num(im, "contact_loss_fraction", a->impacts.contact_loss_fraction);
  add_num(im, "back_contact_fraction", a->impacts.back_contact_fraction);
  cJSON_AddNumberToObject(im, "separations", (double)a->impacts.separations);
  add_num(im, "separations_per_mesh_cycle", a->impacts.separations_per_mesh_cycle);
}

/* the spectrum and the order spectrum with their peaks */
static void spectra_json(cJSON *root, const gd_analysis *a) {
  cJSON *sp = cJSON_AddObjectToObject(root, "spectrum");
  cJSON_AddStringToObject(sp, "observable", a->observable);
  add_num(sp, "window_s", a->window_to - a->window_from);
  add_num(sp, "from_s", a->window_from);
  add_num(sp, "to_s", a->window_to);
  add_num(sp, "resolution_hz", a->resolution_hz);
  add_num(sp, "mesh_frequency_hz", a->mesh_frequency);
  add_num(sp, "drive_frequency_hz", a->drive_frequency);
  cJSON_AddItemToObject(sp, "peaks", peaks_json(a->peaks, a->n_peaks, "frequency_hz"));

  cJSON *os = cJSON_AddObjectToObject(root, "order_spectrum");
  cJSON_AddStringToObject(os, "observable", a->observable);
  add_num(os, "resolution_orders", a->order_resolution);
  cJSON_AddItemToObject(os, "peaks", peaks_json(a->order_peaks, a->n_order_peaks, "order"));
}

int gd_analysis_json(const gd_analysis *a, char **json, gd_error *err) {
  if (json) *json = NULL;
  if (!a || !json) GD_FAIL(err, GD_EINVAL, "analysis json: nothing to write");
  cJSON *root = cJSON_CreateObject();
  if (!root) GD_FAIL(err, GD_ENOMEM, "analysis json: out of memory");
  cJSON_AddStringToObject(root, "regime", a->regime);
  /* a run that did not complete, analysed as far as it went */
  cJSON_AddBoolToObject(root, "partial", a->partial);
  if (a->run_status[0])
    cJSON_AddStringToObject(root, "run_status", a->run_status);
  else
    cJSON_AddNullToObject(root, "run_status");
  evidence_json(root, a);
  lyapunov_json(root, a);
  zero_one_impacts_json(root, a);
  spectra_json(root, a);
  cJSON *fat = gdi_fatigue_json(&a->fatigue);
  if (fat) cJSON_AddItemToObject(root, "fatigue", fat);
  return gdi_json_text(root, json, "analysis json", err);
}

int gd_analysis_write_json(const gd_analysis *a, FILE *out, gd_error *err) {
  if (!a || !out) GD_FAIL(err, GD_EINVAL, "analysis json: nothing to write");
  char *text = NULL;
  int rc = gd_analysis_json(a, &text, err);
  if (rc != GD_OK) return rc;
  int ok = fputs(text, out) >= 0;
  gd_free(text);
  if (!ok) GD_FAIL(err, GD_EIO, "analysis json: write failed");
  return GD_OK;
}
