/* SPDX-License-Identifier: GPL-3.0-or-later */
/* report_stream.c: what the time-series figures and the phase portraits draw, taken from a
   case's rows chunk by chunk (gd_series_chunks), so that the report's memory does not grow
   with the run's length (doc/report.md, "Memory"): the span of the run, one pass for the
   whole run's envelopes, the zoom window and the portraits' extremes, one for the zoom's
   envelopes, and one per portrait that strokes its trajectory into the figure's layer */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "figures.h"

/* rows per chunk: one HDF5 chunk of the writer's (io/series.c), so that each is inflated
   once */
enum { STREAM_ROWS = 8192 };

/* rows of the first pass remembered for the second to start from: a chunk's first row and
   its time, every stride-th chunk (the stride doubles when the table is full) */
enum { MARKS = 128 };

typedef struct marks {
  size_t row[MARKS];
  double t[MARKS];
  int n;
  size_t stride, chunk;
} marks;

static void marks_add(marks *k, size_t row, double t) {
  if (k->chunk++ % k->stride != 0) return;
  if (k->n == MARKS) {
    for (int i = 0; i < MARKS / 2; i++) {
      k->row[i] = k->row[2 * i];
      k->t[i] = k->t[2 * i];
    }
    k->n = MARKS / 2;
    k->stride *= 2;
    if ((k->chunk - 1) % k->stride != 0) return;
  }
  k->row[k->n] = row;
  k->t[k->n++] = t;
}

/* the last remembered row whose time lies before x (0 if none) */
static size_t marks_before(const marks *k, double x) {
  size_t row = 0;
  for (int i = 0; i < k->n; i++)
    if (k->t[i] < x) row = k->row[i];
  return row;
}

/* a read of the time series failed: a damaged or changed file is the input's fault */
static void series_error(const case_data *d, const gd_error *err) {
  report_error("%s: %s", d->rc->outdir, err->msg);
  if (err->code == GD_EFORMAT || err->code == GD_EIO) d->rc->bad_series = true;
}

static int open_reader(const case_data *d, const int *cols, size_t ncols, gd_series_chunks **r) {
  gd_error err = {0};
  if (gd_series_chunks_open(d->rc->outdir, "timeseries", cols, ncols, STREAM_ROWS, r, &err) !=
      GD_OK) {
    series_error(d, &err);
    return -1;
  }
  return 0;
}

static int read_failed(const case_data *d, gd_series_chunks *r, const gd_error *err) {
  series_error(d, err);
  gd_series_chunks_close(r);
  return -1;
}

/* the time series holds other rows than it did at load: r (nullable) closed, -1 */
static int series_changed(const case_data *d, gd_series_chunks *r) {
  report_error("%s: the time series changed while the report read it", d->rc->outdir);
  d->rc->bad_series = true;
  gd_series_chunks_close(r);
  return -1;
}

int report_stream_span(case_data *d) {
  const int cols[3] = {d->c_t, d->c_T2, d->c_dthx2};
  gd_series_chunks *r = NULL;
  if (open_reader(d, cols, 3, &r) != 0) return -1;
  gd_error err = {0};
  gd_series ch;
  size_t n = 0;
  if (gd_series_chunks_rows(r, &n, &err) != GD_OK) return read_failed(d, r, &err);
  d->n = n;
  if (n < 2) {
    gd_series_chunks_close(r);
    return 0;
  }
  if (gd_series_chunks_next(r, &ch, NULL, &err) != GD_OK) return read_failed(d, r, &err);
  if (ch.n == 0) {
    return series_changed(d, r);
  }
  d->t0 = ch.col[d->c_t][0];
  d->T2_first = ch.col[d->c_T2][0];
  d->speed_first = fabs(ch.col[d->c_dthx2][0]);
  if (gd_series_chunks_seek(r, n - 2, &err) != GD_OK ||
      gd_series_chunks_next(r, &ch, NULL, &err) != GD_OK)
    return read_failed(d, r, &err);
  if (ch.n != 2) {
    return series_changed(d, r);
  }
  d->t_before_last = ch.col[d->c_t][0];
  d->t1 = ch.col[d->c_t][1];
  gd_series_chunks_close(r);
  return 0;
}

/* ---- a window's sliding intervals, row by row ---- */

/* the rows of [x0, x1] whose T2 lies strictly between the levels, each widened to its
   neighbours' times [t(i-1), t(i+1)]: runs of them closer than a pixel column px merged
   into intervals; a row's interval is settled when the next row arrives */
typedef struct shade_pass {
  double x0, x1, px, a, b;
  double r0, t_pend;   /* the pending row's left end and time */
  bool pending, stopped;
} shade_pass;

static void shade_begin(shade_pass *s, double x0, double x1) {
  memset(s, 0, sizeof *s);
  s->x0 = x0;
  s->x1 = x1;
  s->px = (x1 - x0) / PLOT_COLUMNS;
  s->a = s->b = NAN;
}

static int shade_push(series_window *w, double a, double b) {
  if (w->nshade == w->shade_cap) {
    size_t cap = w->shade_cap ? 2 * w->shade_cap : 64;
    double *na = realloc(w->shade_a, cap * sizeof *na);
    if (na) w->shade_a = na;
    double *nb = na ? realloc(w->shade_b, cap * sizeof *nb) : NULL;
    if (nb) w->shade_b = nb;
    if (!na || !nb) return -1;
    w->shade_cap = cap;
  }
  w->shade_a[w->nshade] = a;
  w->shade_b[w->nshade++] = b;
  return 0;
}

/* one row's interval [r0, r1]: joins the current run, or closes it and starts the next */
static int shade_interval(shade_pass *s, series_window *w, double r0, double r1) {
  if (!isnan(s->b) && r0 <= s->b + s->px) {
    s->b = r1;
    return 0;
  }
  int rc = !isnan(s->a) ? shade_push(w, s->a, s->b) : 0;
  s->a = r0;
  s->b = r1;
  return rc;
}

/* row (t, between) with the time of the row before (have_prev); -1 out of memory */
static int shade_row(shade_pass *s, series_window *w, double t, bool between, bool have_prev,
                     double t_prev) {
  int rc = 0;
  if (s->pending) {
    rc = shade_interval(s, w, s->r0, t);
    s->pending = false;
  }
  if (s->stopped) return rc;
  if (t > s->x1) {
    s->stopped = true;
    return rc;
  }
  if (t >= s->x0 && between) {
    s->r0 = have_prev ? t_prev : t;
    s->t_pend = t;
    s->pending = true;
  }
  return rc;
}

static int shade_end(shade_pass *s, series_window *w) {
  int rc = 0;
  if (s->pending) rc = shade_interval(s, w, s->r0, s->t_pend);
  s->pending = false;
  if (!isnan(s->a)) rc |= shade_push(w, s->a, s->b);
  s->a = NAN;
  return rc;
}

/* a row of the load torque strictly between the relay's levels a and b (either order: a
   negative T2(0) has its raised level below it): the equivalent torque of a sliding
   interval (at a level, the relay holds it; the tolerance keeps a level's rounding out) */
static bool between_levels(double T2, double a, double b) {
  double lo = fmin(a, b), hi = fmax(a, b), tol = 1e-9 * fmax(fabs(lo), fabs(hi));
  return T2 > lo + tol && T2 < hi - tol;
}

/* ---- the passes over the rows ---- */

/* the zoom window's search: the last six starts of a load-torque oscillation (rising edges
   of T2 after the steady state's first row, edges closer than gap one burst) */
typedef struct zoom_pass {
  double starts[6];
  int nstarts;
  double last_edge, gap;
} zoom_pass;

static void zoom_row(zoom_pass *z, double t, double T2, double T2_prev) {
  double tol = 1e-9 * (fabs(T2) + fabs(T2_prev)) + 1e-12;
  if (!(T2 > T2_prev + tol)) return;
  if (t - z->last_edge > z->gap) {
    if (z->nstarts == 6) {
      memmove(z->starts, z->starts + 1, 5 * sizeof z->starts[0]);
      z->nstarts = 5;
    }
    z->starts[z->nstarts++] = t;
  }
  z->last_edge = t;
}

/* the window of five load-torque oscillations: from six starts, the oscillations between
   them; when T2 chatters without pause, five drive-torque periods; without a known period,
   3 % of the run */
static void zoom_choose(case_data *d, const zoom_pass *z) {
  if (z->nstarts >= 6) {
    double mean = (z->starts[5] - z->starts[0]) / 5.0;
    d->zoom0 = z->starts[0] - 0.1 * mean;
    d->zoom1 = z->starts[5] + 0.1 * mean;
    d->zoom_how = "five load-torque oscillations (from the rises of T2)";
  } else if (d->period_T > 0 && 5 * d->period_T < d->t1 - d->ss_from) {
    d->zoom0 = d->t1 - 5 * d->period_T;
    d->zoom1 = d->t1;
    d->zoom_how = "five drive-torque periods (T2 switches without distinct oscillations)";
  } else {
    d->zoom0 = fmax(d->ss_from, d->t1 - 0.03 * (d->t1 - d->t0));
    d->zoom1 = d->t1;
    d->zoom_how = "a short window (no load-torque oscillations found)";
  }
  if (d->zoom0 < d->t0) d->zoom0 = d->t0;
  if (d->zoom1 > d->t1) d->zoom1 = d->t1;
}

/* the envelopes of window w's panels (T1 with_T1 only) over the chunk's rows */
static void window_chunk(plot_envelope *e, const gd_series *ch, const case_data *d,
                         const double *speed, bool with_T1) {
  const double *t = ch->col[d->c_t];
  if (with_T1) plot_envelope_add(&e[PANEL_T1], ch->n, t, ch->col[d->c_T1]);
  plot_envelope_add(&e[PANEL_T2], ch->n, t, ch->col[d->c_T2]);
  plot_envelope_add(&e[PANEL_SPEED], ch->n, t, speed);
  plot_envelope_add(&e[PANEL_H], ch->n, t, ch->col[d->c_h]);
}

static void window_begin(plot_envelope *e, series_window *w, bool with_T1) {
  for (int p = 0; p < SERIES_PANELS; p++)
    if (with_T1 || p != PANEL_T1)
      plot_envelope_begin(&e[p], w->x0, w->x1, PLOT_COLUMNS, w->env[p].x, w->env[p].y);
}

static void window_end(plot_envelope *e, series_window *w, bool with_T1) {
  for (int p = 0; p < SERIES_PANELS; p++)
    w->env[p].m = with_T1 || p != PANEL_T1 ? plot_envelope_end(&e[p]) : 0;
}

static void extremes(double x, double *lo, double *hi, double *flo, double *fhi, bool *fin) {
  if (isnan(x)) return;
  if (isnan(*lo) || x < *lo) *lo = x;
  if (isnan(*hi) || x > *hi) *hi = x;
  if (!isfinite(x)) return;
  if (!*fin || x < *flo) *flo = x;
  if (!*fin || x > *fhi) *fhi = x;
  *fin = true;
}

/* the columns of the first pass: t, T1, T2, h, dthx2 and the portraits' (each once) */
static size_t first_pass_columns(const case_data *d, int *cols) {
  bool want[GD_COLUMNS] = {false};
  want[d->c_t] = want[d->c_T1] = want[d->c_T2] = want[d->c_h] = want[d->c_dthx2] = true;
  for (int k = 0; k < PHASE_DOFS; k++)
    if (d->dof[k].cq >= 0) want[d->dof[k].cq] = want[d->dof[k].cv] = true;
  size_t n = 0;
  for (int c = 0; c < GD_COLUMNS; c++)
    if (want[c]) cols[n++] = c;
  return n;
}

/* the state of the first pass over and above the windows */
typedef struct first_pass {
  plot_envelope env[SERIES_PANELS];
  shade_pass shade;
  zoom_pass zoom;
  marks marks;
  size_t tail_cap;
  bool ss_known;      /* i_ss fixed before the pass (else the first row of t >= ss_from) */
  bool ss_found;
  bool have_prev;
  double t_prev, T2_prev;
  double speed[STREAM_ROWS]; /* the chunk's |dthx2| */
} first_pass;

/* row i's portrait values kept when it lies in the run's last seg seconds */
static int tail_row(case_data *d, first_pass *p, const gd_series *ch, size_t k) {
  if (d->ntail == p->tail_cap) {
    size_t cap = p->tail_cap ? 2 * p->tail_cap : 1024;
    for (int j = 0; j < PHASE_DOFS; j++) {
      phase_dof *f = &d->dof[j];
      if (f->cq < 0) continue;
      double *q = realloc(f->tail_q, cap * sizeof *q);
      if (q) f->tail_q = q;
      double *v = q ? realloc(f->tail_v, cap * sizeof *v) : NULL;
      if (v) f->tail_v = v;
      if (!q || !v) return -1;
    }
    p->tail_cap = cap;
  }
  for (int j = 0; j < PHASE_DOFS; j++) {
    phase_dof *f = &d->dof[j];
    if (f->cq < 0) continue;
    f->tail_q[d->ntail] = ch->col[f->cq][k];
    f->tail_v[d->ntail] = ch->col[f->cv][k];
  }
  d->ntail++;
  return 0;
}

/* the rows of one chunk of the first pass (row0 its first row; speed its |dthx2|) */
static int first_chunk(case_data *d, first_pass *p, const gd_series *ch, size_t row0,
                       const double *speed) {
  const double *t = ch->col[d->c_t], *T2 = ch->col[d->c_T2];
  window_chunk(p->env, ch, d, speed, true);
  marks_add(&p->marks, row0, t[0]);
  int rc = 0;
  for (size_t k = 0; k < ch->n; k++) {
    size_t i = row0 + k;
    if (d->filippov)
      rc |= shade_row(&p->shade, &d->whole, t[k], between_levels(T2[k], d->level0, d->level1),
                      p->have_prev, p->t_prev);
    if (isnan(d->first_switch) && i >= 1 && T2[k] != d->T2_first) d->first_switch = t[k];
    if (isnan(d->limit_reached) && d->speed_limit > 0 && speed[k] >= d->speed_limit)
      d->limit_reached = t[k];
    if (!p->ss_known && !p->ss_found && t[k] >= d->ss_from) {
      p->ss_found = true;
      d->i_ss = i;
    }
    bool steady = p->ss_known ? i >= d->i_ss : p->ss_found;
    if (steady && i > d->i_ss) zoom_row(&p->zoom, t[k], T2[k], p->T2_prev);
    if (steady) {
      for (int j = 0; j < PHASE_DOFS; j++) {
        phase_dof *f = &d->dof[j];
        if (f->cq < 0) continue;
        double q = ch->col[f->cq][k], v = ch->col[f->cv][k];
        f->vsum += v;
        extremes(q, &f->q_lo, &f->q_hi, &f->q_flo, &f->q_fhi, &f->q_finite);
        extremes(v, &f->v_lo, &f->v_hi, &f->v_flo, &f->v_fhi, &f->v_finite);
      }
      if (t[k] >= d->t1 - d->seg) rc |= tail_row(d, p, ch, k);
    }
    p->have_prev = true;
    p->t_prev = t[k];
    p->T2_prev = T2[k];
  }
  return rc;
}

/* the zoom window's envelopes and sliding intervals, from a remembered row before it */
static int zoom_pass_rows(case_data *d, size_t from) {
  const int cols[4] = {d->c_t, d->c_T2, d->c_h, d->c_dthx2};
  gd_series_chunks *r = NULL;
  if (open_reader(d, cols, 4, &r) != 0) return -1;
  gd_error err = {0};
  if (gd_series_chunks_seek(r, from, &err) != GD_OK) return read_failed(d, r, &err);
  plot_envelope env[SERIES_PANELS];
  shade_pass sh;
  window_begin(env, &d->zoom, false);
  shade_begin(&sh, d->zoom.x0, d->zoom.x1);
  double *speed = malloc(STREAM_ROWS * sizeof *speed);
  if (!speed) {
    report_error("%s: out of memory", d->rc->outdir);
    gd_series_chunks_close(r);
    return -1;
  }
  bool have_prev = false, past = false;
  double t_prev = 0;
  int rc = 0;
  while (!past) {
    gd_series ch;
    if (gd_series_chunks_next(r, &ch, NULL, &err) != GD_OK) {
      free(speed);
      return read_failed(d, r, &err);
    }
    if (ch.n == 0) break;
    const double *t = ch.col[d->c_t], *T2 = ch.col[d->c_T2];
    for (size_t k = 0; k < ch.n; k++) speed[k] = fabs(ch.col[d->c_dthx2][k]);
    window_chunk(env, &ch, d, speed, false);
    for (size_t k = 0; k < ch.n && d->filippov; k++) {
      rc |= shade_row(&sh, &d->zoom, t[k], between_levels(T2[k], d->level0, d->level1),
                      have_prev, t_prev);
      have_prev = true;
      t_prev = t[k];
    }
    /* the rows after the window change nothing but the last interval's end, settled by the
       first of them */
    past = t[ch.n - 1] > d->zoom.x1;
  }
  gd_series_chunks_close(r);
  free(speed);
  window_end(env, &d->zoom, false);
  if (d->filippov) rc |= shade_end(&sh, &d->zoom);
  if (rc) report_error("%s: out of memory", d->rc->outdir);
  return rc ? -1 : 0;
}

int report_stream_series(case_data *d) {
  size_t n = d->n;
  for (int j = 0; j < PHASE_DOFS; j++) {
    phase_dof *f = &d->dof[j];
    f->q_lo = f->q_hi = f->v_lo = f->v_hi = NAN;
  }
  d->first_switch = d->limit_reached = NAN;
  first_pass *p = calloc(1, sizeof *p);
  if (!p) {
    report_error("%s: out of memory", d->rc->outdir);
    return -1;
  }
  p->marks.stride = 1;
  p->zoom.last_edge = -INFINITY;
  p->zoom.gap = d->period_T > 0 ? 0.6 * d->period_T : 0.0;
  if (p->zoom.gap == 0.0) p->zoom.gap = 0.002 * (d->t1 - d->t0);
  /* the first row of t >= ss_from is n - 1 (ss_from < t1) when row n - 2 lies before it:
     then the steady state is the second half of the rows */
  p->ss_known = d->t_before_last < d->ss_from;
  if (p->ss_known) d->i_ss = n / 2;
  d->whole.x0 = d->t0;
  d->whole.x1 = d->t1;
  window_begin(p->env, &d->whole, true);
  shade_begin(&p->shade, d->t0, d->t1);
  int cols[GD_COLUMNS];
  size_t ncols = first_pass_columns(d, cols);
  gd_series_chunks *r = NULL;
  if (open_reader(d, cols, ncols, &r) != 0) {
    free(p);
    return -1;
  }
  size_t rows = 0;
  int rc = 0;
  gd_error err = {0};
  for (;;) {
    gd_series ch;
    size_t row0 = 0;
    if (gd_series_chunks_next(r, &ch, &row0, &err) != GD_OK) {
      free(p);
      return read_failed(d, r, &err);
    }
    if (ch.n == 0) break;
    for (size_t k = 0; k < ch.n; k++) p->speed[k] = fabs(ch.col[d->c_dthx2][k]);
    rc |= first_chunk(d, p, &ch, row0, p->speed);
    rows += ch.n;
  }
  gd_series_chunks_close(r);
  window_end(p->env, &d->whole, true);
  if (d->filippov) rc |= shade_end(&p->shade, &d->whole);
  if (rows != n) {
    free(p);
    return series_changed(d, NULL);
  }
  if (rc) {
    report_error("%s: out of memory", d->rc->outdir);
    free(p);
    return -1;
  }
  zoom_choose(d, &p->zoom);
  d->zoom.x0 = d->zoom0;
  d->zoom.x1 = d->zoom1;
  size_t from = marks_before(&p->marks, d->zoom0);
  free(p);
  return zoom_pass_rows(d, from);
}

int report_stream_trajectory(const case_data *d, int cq, int cv, plot_unit uq, plot_unit uv,
                             double voff, char *msg, size_t msgsz) {
  const int cols[2] = {cq, cv};
  gd_series_chunks *r = NULL;
  gd_error err = {0};
  plot_stroker st;
  plot_stroker_begin(&st, uq, 0.0, uv, voff, PLOT_DARKBLUE, 0.6, PLOT_TRAJECTORY_STROKE);
  int rc = gd_series_chunks_open(d->rc->outdir, "timeseries", cols, 2, STREAM_ROWS, &r, &err);
  if (rc == GD_OK) rc = gd_series_chunks_seek(r, d->i_ss, &err);
  while (rc == GD_OK) {
    gd_series ch;
    rc = gd_series_chunks_next(r, &ch, NULL, &err);
    if (rc != GD_OK || ch.n == 0) break;
    plot_stroker_add(&st, ch.n, ch.col[cq], ch.col[cv]);
  }
  plot_stroker_end(&st);
  gd_series_chunks_close(r);
  if (rc != GD_OK) snprintf(msg, msgsz, "%s", err.msg);
  return rc == GD_OK ? 0 : -1;
}

void report_stream_free(case_data *d) {
  series_window *w[2] = {&d->whole, &d->zoom};
  for (int k = 0; k < 2; k++) {
    free(w[k]->shade_a);
    free(w[k]->shade_b);
    w[k]->shade_a = w[k]->shade_b = NULL;
    w[k]->nshade = w[k]->shade_cap = 0;
  }
  for (int j = 0; j < PHASE_DOFS; j++) {
    free(d->dof[j].tail_q);
    free(d->dof[j].tail_v);
    d->dof[j].tail_q = d->dof[j].tail_v = NULL;
  }
}
