/* SPDX-License-Identifier: GPL-3.0-or-later */
/* report_figures.c: the figures of one case: the whole run and its steady-state zoom, the
   phase portraits and the mesh stiffness here, the spectra and the Lyapunov convergence in
   report_spectra.c */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <plplot.h>

#include "cli.h"
#include "figures.h"

/* ---- figure: whole run, and the steady-state zoom (paper Figs 3, 4, 11, 12) ---- */

typedef struct series_fig {
  case_data *d;
  bool zoom;          /* the steady-state zoom instead of the whole run */
  char title[256];
} series_fig;

/* the horizontal dashed lines of a time-series panel (the speed limit, the relay's levels),
   with their legend when labelled, and whether to shade the load torque's sliding intervals */
typedef struct panel_refs {
  size_t n;
  double v[2];
  int colour[2];
  const char *label[2]; /* NULL: no legend entry */
  bool shade_sliding;   /* rows with T2 strictly between v[0] and v[1] (Filippov sliding) */
} panel_refs;

/* shade the window's sliding intervals (T2 strictly between the levels: runs of rows, each
   widened to its neighbours' times, runs closer than a pixel column merged: a 100 s run
   slides tens of thousands of times; the band shows where, at the figure's resolution),
   from lo to hi (the levels in display units), each at least a pixel column wide */
static void shade_sliding(const series_window *w, double lo, double hi) {
  double x0 = w->x0, x1 = w->x1, px = (x1 - x0) / PLOT_COLUMNS;
  for (size_t k = 0; k < w->nshade; k++) {
    double a = w->shade_a[k], b = w->shade_b[k];
    plot_rect(fmax(a, x0), fmin(fmax(b, a + px), x1), lo, hi, PLOT_SLIDE);
  }
}

/* one time-series panel of window w: its panel p's min/max envelope, with the reference
   lines of refs (NULL: none) */
static void time_panel(case_data *d, int row, int rows, const series_window *w, int p,
                       const char *si, const char *name, const char *title,
                       const panel_refs *refs, bool shade_ss) {
  double x0 = w->x0, x1 = w->x1;
  size_t m = w->env[p].m;
  const double *ex = w->env[p].x, *ey = w->env[p].y;
  size_t nref = refs ? refs->n : 0, nlegend = 0;
  double vmin = INFINITY, vmax = -INFINITY;
  for (size_t k = 0; k < m; k++) {
    vmin = fmin(vmin, ey[k]);
    vmax = fmax(vmax, ey[k]);
  }
  for (size_t k = 0; k < nref; k++) {
    vmin = fmin(vmin, refs->v[k]);
    vmax = fmax(vmax, refs->v[k]);
    nlegend += refs->label[k] != NULL;
  }
  if (refs && refs->shade_sliding) nlegend++;
  /* a signal that varies by less than 1e-3 of its size is shown less a round offset, or
     five-digit tick labels could not tell its values apart */
  double off = 0.0, amax = fmax(fabs(vmin), fabs(vmax)), span = vmax - vmin;
  if (m > 0 && span > 0 && span < 1e-3 * amax) {
    double q = pow(10.0, floor(log10(span)));
    off = q * round(0.5 * (vmin + vmax) / q);
    amax = fmax(fabs(vmin - off), fabs(vmax - off));
  }
  plot_unit uy = plot_unit_for(si, amax), ux = {1.0, "s"};
  double lo, hi;
  plot_range(ey, 0, m, uy, off, &lo, &hi);
  for (size_t k = 0; k < nref; k++) {
    double v = (refs->v[k] - off) * uy.factor;
    if (v > hi) hi = v + 0.02 * (hi - lo);
    if (v < lo) lo = v - 0.02 * (hi - lo);
  }
  char ylabel[160];
  if (off != 0.0)
    snprintf(ylabel, sizeof ylabel, "%s − %.10g [%s]", name, off, uy.label);
  else
    snprintf(ylabel, sizeof ylabel, "%s [%s]", name, uy.label);
  plot_panel(row, 0, rows, 1);
  /* room above the data for the legend */
  if (nlegend > 0) {
    double fl = fmin(plot_legend_height(nlegend), 0.6);
    hi = lo + (hi - lo) / (1.0 - fl);
  }
  plot_axes xa = {x0, x1, lo, hi, row == rows - 1 ? "time t [s]" : NULL, ylabel, title};
  /* the steady-state window and the sliding intervals, shaded behind the grid and the data */
  plwind(x0, x1, lo, hi);
  if (shade_ss && d->ss_from < x1) plot_rect(d->ss_from > x0 ? d->ss_from : x0, x1, lo, hi, PLOT_SHADE);
  if (refs && refs->shade_sliding)
    shade_sliding(w, (refs->v[0] - off) * uy.factor, (refs->v[1] - off) * uy.factor);
  plot_axes_draw(&xa);
  plot_line(m, ex, ux, 0.0, ey, uy, off, PLOT_DARKBLUE, 1.2);
  plot_legend_entry e[3];
  size_t ne = 0;
  for (size_t k = 0; k < nref; k++) {
    double lx[2] = {x0, x1}, ly[2] = {refs->v[k], refs->v[k]};
    pllsty(2);
    plot_line(2, lx, ux, 0.0, ly, uy, off, refs->colour[k], 1.2);
    pllsty(1);
    if (refs->label[k]) e[ne++] = (plot_legend_entry){refs->label[k], refs->colour[k], 0, 2};
  }
  if (refs && refs->shade_sliding)
    e[ne++] = (plot_legend_entry){"sliding (Filippov): T#d2#u strictly between the levels",
                                  PLOT_SLIDE, 2, 0};
  plot_legend(ne, e, 0);
}

/* the load-torque panel's references: the relay's two levels, dashed, and under filippov the
   sliding intervals; labels written into lab (two of 96 bytes) */
static panel_refs load_refs(const case_data *d, char lab[2][96]) {
  panel_refs r = {0};
  if (!d->relay) return r;
  double step = d->rc->kase.load.torque_step_ratio;
  snprintf(lab[0], 96, "T#d2#u(0) = %.4g N·m", d->level0);
  snprintf(lab[1], 96, "(1 + %.3g) T#d2#u(0) = %.4g N·m", step, d->level1);
  r.n = 2;
  r.v[0] = d->level0;
  r.v[1] = d->level1;
  r.colour[0] = PLOT_GREEN;
  r.colour[1] = PLOT_RED;
  r.label[0] = lab[0];
  r.label[1] = lab[1];
  r.shade_sliding = d->filippov;
  return r;
}

static void draw_series(void *ctx) {
  series_fig *f = ctx;
  case_data *d = f->d;
  plot_page_title(f->title);
  const series_window *w = f->zoom ? &d->zoom : &d->whole;
  int rows = f->zoom ? 3 : 4, r = 0;
  bool shade = !f->zoom;
  char lab[2][96];
  panel_refs lr = load_refs(d, lab);
  panel_refs sr = {1, {d->speed_limit, 0}, {PLOT_RED, 0}, {NULL, NULL}, false};
  if (!f->zoom)
    time_panel(d, r++, rows, w, PANEL_T1, "N·m", "drive torque T#d1#u",
               "(a) drive torque (shaded: the steady-state window analysed)", NULL, shade);
  time_panel(d, r, rows, w, PANEL_T2, "N·m", "load torque T#d2#u",
             d->relay ? (f->zoom ? "(a) load torque (dashed: the relay's levels)"
                                 : "(b) load torque (dashed: the relay's levels)")
                      : (f->zoom ? "(a) load torque" : "(b) load torque"),
             d->relay ? &lr : NULL, shade);
  r++;
  time_panel(d, r++, rows, w, PANEL_SPEED, "rad/s", "|dθ#dx2#u/dt|",
             f->zoom ? "(b) driven gear speed (red dashes: the load controller's limit)"
                     : "(c) driven gear speed (red dashes: the load controller's limit)",
             d->speed_limit > 0 ? &sr : NULL, shade);
  time_panel(d, r++, rows, w, PANEL_H, "m", "h[p(t)]",
             f->zoom ? "(c) line-of-action displacement h[p(t)] (0: teeth out of contact)"
                     : "(d) line-of-action displacement h[p(t)]",
             NULL, shade);
}

/* ---- figure: phase portrait of one DOF (paper Figs 5-10, 13-18) ---- */

typedef struct phase_fig {
  case_data *d;
  const phase_dof *dof; /* the DOF's columns and its streamed steady-state values */
  int cq, cv;           /* columns of the displacement and the velocity */
  bool rotation;        /* thx: rate minus its mean */
  double vmean;         /* mean rate over the steady state (rotation only) */
  char title[256], xname[96], yname[96];
  double seg;           /* s, the light-blue segment */
  /* the steady-state trajectory and the Poincaré dots as raster layers, rendered at the
     first draw (the PNG's) and composited into both files */
  plot_layer layer, dots;
  bool layer_tried;
  /* what the layer's own page draws: the panel's window and the trajectory */
  double xlo, xhi, ylo, yhi;
  plot_unit uq, uv;
  double voff;
  bool read_failed;     /* the trajectory's rows could not be read (why in msg) */
  char msg[256];
} phase_fig;

/* the steady-state trajectory, every segment, in the panel's window: streamed from the rows
   into the raster layer of the figure (an image surface, which keeps nothing of what it
   draws) */
static void draw_phase_trajectory(void *ctx) {
  phase_fig *f = ctx;
  plot_panel(0, 0, 1, 1);
  plwind(f->xlo, f->xhi, f->ylo, f->yhi);
  f->read_failed = report_stream_trajectory(f->d, f->cq, f->cv, f->uq, f->uv, f->voff, f->msg,
                                            sizeof f->msg) != 0;
}

/* the Poincaré samples, every one, in the panel's window: drawn into their layer */
static void draw_phase_dots(void *ctx) {
  phase_fig *f = ctx;
  case_data *d = f->d;
  plot_panel(0, 0, 1, 1);
  plwind(f->xlo, f->xhi, f->ylo, f->yhi);
  plot_points(d->pc.n, d->pc.col[f->cq], f->uq, 0.0, d->pc.col[f->cv], f->uv, f->voff,
              PLOT_BLACK, 0.9);
}

/* the largest of |lo - off| and |hi - off| and 0 (NAN ends left out): over a series with
   these extremes, the largest |x - off| of its values, as subtracting off keeps their order */
static double max_abs(double lo, double hi, double off) {
  double a = 0;
  if (fabs(lo - off) > a) a = fabs(lo - off);
  if (fabs(hi - off) > a) a = fabs(hi - off);
  return a;
}

static void draw_phase(void *ctx) {
  phase_fig *f = ctx;
  case_data *d = f->d;
  const phase_dof *g = f->dof;
  double voff = f->rotation ? f->vmean : 0.0;
  /* display units from the steady-state extremes */
  double qa = max_abs(g->q_lo, g->q_hi, 0.0), va = max_abs(g->v_lo, g->v_hi, voff);
  plot_unit uq = plot_unit_for(f->rotation ? "rad" : "m", qa);
  plot_unit uv = plot_unit_for(f->rotation ? "rad/s" : "m/s", va);
  /* the ranges of the finite values: the mapping (x - off) factor keeps their order, so the
     extremes give what every row gives */
  double xlo, xhi, ylo, yhi;
  const double qf[2] = {g->q_flo, g->q_fhi}, vf[2] = {g->v_flo, g->v_fhi};
  plot_range(qf, 0, g->q_finite ? 2 : 0, uq, 0.0, &xlo, &xhi);
  plot_range(vf, 0, g->v_finite ? 2 : 0, uv, voff, &ylo, &yhi);
  /* room for the legend above the trajectory */
  yhi += 0.18 * (yhi - ylo);
  char xl[160], yl[160];
  snprintf(xl, sizeof xl, "%s [%s]", f->xname, uq.label);
  snprintf(yl, sizeof yl, "%s [%s]", f->yname, uv.label);
  plot_page_title(f->title);
  plot_panel(0, 0, 1, 1);
  plot_axes ax = {xlo, xhi, ylo, yhi, xl, yl, NULL};
  plot_axes_draw(&ax);
  /* the steady-state trajectory: a raster layer of the panel's pixels, so that a figure
     holds one image whatever the run's length (doc/report.md, "Phase portraits at bounded
     memory") */
  f->xlo = xlo;
  f->xhi = xhi;
  f->ylo = ylo;
  f->yhi = yhi;
  f->uq = uq;
  f->uv = uv;
  f->voff = voff;
  if (!f->layer_tried) {
    char msg[256];
    f->layer_tried = true;
    if (plot_layer_render(&f->layer, FIG_W, FIG_H, PLOT_DARKBLUE, draw_phase_trajectory, f, msg,
                          sizeof msg) != 0 ||
        (d->pc.n > 0 && plot_layer_render(&f->dots, FIG_W, FIG_H, PLOT_BLACK, draw_phase_dots, f,
                                          msg, sizeof msg) != 0))
      report_error("%s: %s", d->rc->outdir, msg);
    if (f->read_failed) {
      report_error("%s: %s", d->rc->outdir, f->msg);
      plot_layer_free(&f->layer);
    }
  }
  plot_layer_draw(&f->layer);
  /* the last 0.1 s of the run, over the whole trajectory */
  plot_line(d->ntail, g->tail_q, uq, 0.0, g->tail_v, uv, voff, PLOT_LIGHTBLUE, 1.3);
  /* the Poincaré samples over both */
  plot_layer_draw(&f->dots);
  char seg_label[64], pc_label[64];
  snprintf(seg_label, sizeof seg_label, "the last %.2g s of the run", f->seg);
  snprintf(pc_label, sizeof pc_label, "Poincaré map (%zu points, one per drive period)", d->pc.n);
  plot_legend_entry e[3] = {{"steady-state trajectory", PLOT_DARKBLUE, 0, 0},
                            {seg_label, PLOT_LIGHTBLUE, 0, 0},
                            {pc_label, PLOT_BLACK, 1, 0}};
  plot_legend(d->pc.n > 0 ? 3 : 2, e, 1);
}

/* ---- figure: mesh stiffness over one mesh period ---- */

typedef struct mesh_fig {
  const gd_mesh *mesh;
  int teeth1;
  char title[256];
} mesh_fig;

static void draw_mesh(void *ctx) {
  mesh_fig *f = ctx;
  size_t np = gd_mesh_positions(f->mesh);
  int npairs = gd_mesh_pairs(f->mesh);
  if (npairs > GD_MESH_MAX_PAIRS) npairs = GD_MESH_MAX_PAIRS;
  double period = 2 * M_PI / f->teeth1;
  double kmin, kmean, kmax;
  gd_mesh_stats(f->mesh, &kmin, &kmean, &kmax);
  plot_unit ux = plot_unit_for("rad", period), uk = plot_unit_for("N/m", kmax);
  double ylo = 0.0, yhi = 1.22 * kmax * uk.factor;
  char xl[96], yl[96];
  snprintf(xl, sizeof xl, "gear-1 angle within the mesh period θ#d1#u [%s]", ux.label);
  snprintf(yl, sizeof yl, "mesh stiffness k#dm#u [%s]", uk.label);
  plot_page_title(f->title);
  plot_panel(0, 0, 1, 1);
  plwind(0, period * ux.factor, ylo, yhi);
  /* shade the stretches where more pairs are in contact than the fewest */
  int cmin = 1 << 20;
  for (size_t i = 0; i < np; i++) {
    gd_mesh_sample s;
    if (gd_mesh_sample_at(f->mesh, i, &s) == GD_OK && s.pairs_in_contact < cmin) cmin = s.pairs_in_contact;
  }
  double dth = period / (double)np;
  for (size_t i = 0; i < np; i++) {
    gd_mesh_sample s;
    if (gd_mesh_sample_at(f->mesh, i, &s) != GD_OK || s.pairs_in_contact <= cmin) continue;
    double a = (s.theta1 - 0.5 * dth) * ux.factor, b = (s.theta1 + 0.5 * dth) * ux.factor;
    plot_rect(a < 0 ? 0 : a, b, ylo, yhi, PLOT_SHADE);
  }
  plot_axes ax = {0, period * ux.factor, ylo, yhi, xl, yl, NULL};
  plot_axes_draw(&ax);
  /* per-pair curves (where loaded) and the total, one point per table position (+ wrap) */
  static const int pair_colours[GD_MESH_MAX_PAIRS] = {PLOT_LIGHTBLUE, PLOT_ORANGE, PLOT_GREEN,
                                                      PLOT_PURPLE, PLOT_RED, PLOT_GREY,
                                                      PLOT_LIGHTBLUE, PLOT_ORANGE};
  double th[2], kk[2];
  for (int j = -1; j < npairs; j++) {
    for (size_t i = 0; i < np; i++) {
      gd_mesh_sample a, b;
      if (gd_mesh_sample_at(f->mesh, i, &a) != GD_OK) continue;
      if (gd_mesh_sample_at(f->mesh, (i + 1) % np, &b) != GD_OK) continue;
      th[0] = a.theta1;
      th[1] = i + 1 < np ? b.theta1 : period + b.theta1;
      kk[0] = j < 0 ? a.k : a.pair_k[j];
      kk[1] = j < 0 ? b.k : b.pair_k[j];
      /* a pair is drawn only while loaded; across the period's end the pairs are renumbered */
      if (j >= 0 && (kk[0] <= 0 || kk[1] <= 0 || i + 1 == np)) continue;
      plot_line(2, th, ux, 0.0, kk, uk, 0.0, j < 0 ? PLOT_BLACK : pair_colours[j], j < 0 ? 2.4 : 1.6);
    }
  }
  double mx[2] = {0, period}, my[2] = {kmean, kmean};
  pllsty(2);
  plot_line(2, mx, ux, 0.0, my, uk, 0.0, PLOT_GREY, 1.0);
  pllsty(1);
  char mean_label[96], shade_label[96];
  snprintf(mean_label, sizeof mean_label, "mean %.4g %s (dashed)", kmean * uk.factor, uk.label);
  snprintf(shade_label, sizeof shade_label, "%d pairs in contact (else %d)", cmin + 1, cmin);
  plot_legend_entry e[4] = {{"total k#dm#u", PLOT_BLACK, 0, 0},
                            {"one tooth pair (each colour)", PLOT_LIGHTBLUE, 0, 0},
                            {shade_label, PLOT_SHADE, 2, 0},
                            {mean_label, PLOT_GREY, 0, 2}};
  plot_legend(4, e, 0);
}

/* ---- the figures of one case ---- */

static void window_free(series_window *w);

static void case_data_free(case_data *d) {
  report_stream_free(d);
  window_free(&d->whole);
  window_free(&d->zoom);
  gd_series_free(&d->pc);
  free(d->dx);
  free(d->dy);
}

/* the k_m figure from the case stored in the OUTDIR; skipped with a note if it cannot be built */
static int mesh_figure(const char *stage, report_case *rc) {
  if (!rc->have_case) {
    report_note(rc, "k_m figure skipped: %s", rc->case_msg);
    return 0;
  }
  gd_error err = {0};
  err.warn = cli_warn;
  gd_model *m = gd_model_create(&rc->kase, &err);
  if (!m) {
    report_note(rc, "k_m figure skipped: %s", err.msg);
    return 0;
  }
  int teeth = rc->kase.gear1.teeth;
  mesh_fig f = {gd_model_mesh(m), teeth, ""};
  snprintf(f.title, sizeof f.title, "%s: mesh stiffness over one mesh period (2π/z#d1#u, z#d1#u = %d)",
           rc->name, teeth);
  int status = 0;
  if (f.mesh && gd_mesh_positions(f.mesh) > 1) {
    status = report_draw_figure(stage, rc, "mesh_stiffness",
                    "Mesh stiffness k_m(θ1) over one mesh period: total (black) and each tooth "
                    "pair; shaded where one more pair is in contact.",
                    FIG_H, draw_mesh, &f);
  } else {
    report_note(rc, "k_m figure skipped: the model has no mesh table");
  }
  gd_model_free(m);
  return status;
}

/* the derived values the paper-values file may point at ("report#/..."): the first load
   switch and the time the driven speed first reaches the controller's limit (streamed) */
static void derive_values(case_data *d) {
  cJSON *o = cJSON_CreateObject();
  double first_switch = d->first_switch, tmax = d->limit_reached;
  if (isfinite(first_switch)) cJSON_AddNumberToObject(o, "first_load_switch_s", first_switch);
  if (isfinite(tmax)) cJSON_AddNumberToObject(o, "speed_limit_reached_s", tmax);
  cJSON_AddNumberToObject(o, "speed_limit_rad_s", d->speed_limit);
  cJSON_AddNumberToObject(o, "zoom_from_s", d->zoom0);
  cJSON_AddNumberToObject(o, "zoom_to_s", d->zoom1);
  cJSON_AddStringToObject(o, "zoom_window", d->zoom_how);
  cJSON_AddNumberToObject(o, "poincare_points", (double)d->pc.n);
  d->rc->derived = o;
}

/* the relay's levels, T2(0) as the series starts and (1 + torque_step_ratio) T2(0), and what
   the law does on its threshold, from the stored case */
static void load_levels(case_data *d) {
  const report_case *rc = d->rc;
  const gd_load_def *ld = &rc->kase.load;
  d->relay = rc->have_case && ld->law == GD_LOAD_RELAY;
  d->level0 = d->T2_first;
  d->level1 = (1.0 + (d->relay ? ld->torque_step_ratio : 0.0)) * d->level0;
  d->filippov = false;
  if (!rc->have_case)
    d->sliding = "load.sliding unknown (the stored case could not be read)";
  else if (ld->law != GD_LOAD_RELAY)
    d->sliding = "load.law constant: T2 does not switch";
  else if (ld->hysteresis_ratio > 0)
    d->sliding =
        "a hysteresis band (load.hysteresis_ratio > 0): the relay never slides, "
        "so load.sliding does not apply";
  else if (ld->sliding == GD_SLIDING_FILIPPOV) {
    d->sliding =
        "load.sliding: filippov: while the driven speed slides on its limit, T2 is "
        "Filippov's equivalent torque between the two levels (shaded green where "
        "strictly between them)";
    d->filippov = true;
  } else {
    d->sliding =
        "load.sliding: chatter: on its limit the relay switches between the two "
        "levels at sub-step ends";
  }
}

/* the phase portraits' DOFs, y, z, thx of both gears (paper Figs 5-10 or 13-18) */
static const struct {
  const char *q, *name, *what;
  int fig_nb, fig_bl;
} dofs[PHASE_DOFS] = {
    {"y1", "y#d1#u", "driving gear, horizontal motion y1", 5, 13},
    {"z1", "z#d1#u", "driving gear, vertical motion z1", 6, 14},
    {"thx1", "θ#dx1#u", "driving gear, rotation thx1", 7, 15},
    {"y2", "y#d2#u", "driven gear, horizontal motion y2", 8, 16},
    {"z2", "z#d2#u", "driven gear, vertical motion z2", 9, 17},
    {"thx2", "θ#dx2#u", "driven gear, rotation thx2", 10, 18},
};

/* the window buffers of the time-series panels (2 * PLOT_COLUMNS points each) */
static int window_alloc(series_window *w) {
  for (int p = 0; p < SERIES_PANELS; p++) {
    w->env[p].x = malloc(2 * PLOT_COLUMNS * sizeof(double));
    w->env[p].y = malloc(2 * PLOT_COLUMNS * sizeof(double));
    if (!w->env[p].x || !w->env[p].y) return -1;
  }
  return 0;
}

static void window_free(series_window *w) {
  for (int p = 0; p < SERIES_PANELS; p++) {
    free(w->env[p].x);
    free(w->env[p].y);
  }
}

/* d from the series of case rc (owned from here: freed by case_data_free; ts holds the row
   count, pc the Poincaré samples' columns): the run span, the steady window, the drive
   period and the load controller's speed limit (from the summary and the stored case),
   then the rows streamed for the time-series figures, the zoom and the portraits; 0, or
   -1 after printing why */
static int case_data_init(case_data *d, report_case *rc, gd_series *ts, gd_series *pc) {
  memset(d, 0, sizeof *d);
  d->rc = rc;
  d->n = ts->n;
  d->pc = *pc;
  gd_series_free(ts);
  memset(pc, 0, sizeof *pc);
  d->c_t = report_column("t");
  d->c_T1 = report_column("T1");
  d->c_T2 = report_column("T2");
  d->c_h = report_column("h");
  d->c_p = report_column("p");
  d->c_dthx2 = report_column("dthx2");
  for (int k = 0; k < PHASE_DOFS; k++) {
    char vname[16];
    snprintf(vname, sizeof vname, "d%s", dofs[k].q);
    d->dof[k].cq = report_column(dofs[k].q);
    d->dof[k].cv = report_column(vname);
    if (d->dof[k].cq < 0 || d->dof[k].cv < 0) d->dof[k].cq = d->dof[k].cv = -1;
  }
  d->seg = 0.1;
  bool cols = d->c_t >= 0 && d->c_T1 >= 0 && d->c_T2 >= 0 && d->c_h >= 0 && d->c_dthx2 >= 0;
  if (cols && report_stream_span(d) != 0) {
    case_data_free(d);
    return -1;
  }
  if (!cols || d->n < 2) {
    report_error("%s: the time series lacks rows or columns (t, T1, T2, h, dthx2)", rc->outdir);
    case_data_free(d);
    return -1;
  }
  d->dx = malloc(4 * PLOT_COLUMNS * sizeof(double));
  d->dy = malloc(4 * PLOT_COLUMNS * sizeof(double));
  if (!d->dx || !d->dy || window_alloc(&d->whole) != 0 || window_alloc(&d->zoom) != 0) {
    report_error("%s: out of memory", rc->outdir);
    case_data_free(d);
    return -1;
  }
  /* NaN (null in summary.json) fails these tests and takes the fallback */
  const gd_summary *s = &rc->summary;
  d->ss_from = s->steady_state.from_s;
  if (!(d->ss_from >= d->t0 && d->ss_from < d->t1)) d->ss_from = 0.5 * (d->t0 + d->t1);
  d->period_T = s->poincare.period_s;
  if (!(d->period_T > 0)) {
    double om = rc->have_case ? rc->kase.drive.frequency : 0.0;
    d->period_T = om > 0 ? 2 * M_PI / om : 0.0;
  }
  d->speed_limit = (rc->have_case ? rc->kase.load.speed_limit_ratio : 1.01) * d->speed_first;
  d->backlash = rc->have_case && rc->kase.pair.backlash > 0;
  load_levels(d);
  if (report_stream_series(d) != 0) {
    case_data_free(d);
    return -1;
  }
  derive_values(d);
  return 0;
}

/* the whole run and its steady-state zoom (paper Figs 3, 4 or 11, 12) */
static int series_figures(const char *stage, case_data *d) {
  report_case *rc = d->rc;
  series_fig sf = {d, false, ""};
  snprintf(sf.title, sizeof sf.title, "%s: the whole run (cf. paper Fig. %s)", rc->name,
           d->backlash ? "11" : "3");
  char cap[512];
  snprintf(cap, sizeof cap,
           "The whole run: drive torque, load torque%s, "
           "driven-gear speed and LOA displacement h[p(t)] (min/max per pixel "
           "column, no peak lost); the steady-state window shaded. %s.",
           d->relay ? " (dashed: the relay's levels)" : "", d->sliding);
  int status = report_draw_figure(stage, rc, "overview", cap, FIG_TALL_H, draw_series, &sf);
  series_fig zf = {d, true, ""};
  snprintf(zf.title, sizeof zf.title, "%s: steady state, t = %.4f ... %.4f s (cf. paper Fig. %s)",
           rc->name, d->zoom0, d->zoom1, d->backlash ? "12" : "4");
  snprintf(cap, sizeof cap,
           "Steady-state zoom over %s: load torque%s, driven-gear speed, "
           "LOA displacement. %s.",
           d->zoom_how, d->relay ? " (dashed: the relay's levels)" : "", d->sliding);
  status |= report_draw_figure(stage, rc, "steady_zoom", cap, FIG_H + 100, draw_series, &zf);
  return status;
}

/* the phase portraits of y, z, thx of both gears (paper Figs 5-10 or 13-18), from the
   streamed steady-state values and, for the trajectory, the rows streamed once more */
static int phase_figures(const char *stage, case_data *d) {
  report_case *rc = d->rc;
  size_t n = d->n;
  int status = 0;
  for (int k = 0; k < PHASE_DOFS; k++) {
    phase_fig pf;
    memset(&pf, 0, sizeof pf);
    pf.d = d;
    pf.dof = &d->dof[k];
    pf.cq = d->dof[k].cq;
    pf.cv = d->dof[k].cv;
    if (pf.cq < 0 || pf.cv < 0) continue;
    pf.rotation = dofs[k].q[0] == 't';
    pf.seg = d->seg;
    pf.vmean = d->dof[k].vsum / (double)(n - d->i_ss);
    if (pf.rotation) {
      snprintf(pf.xname, sizeof pf.xname, "%s − dθ#dx#u/dt(0)·t (relative to the initial rolling)",
               dofs[k].name);
      snprintf(pf.yname, sizeof pf.yname, "d%s/dt − its mean %.5g rad/s", dofs[k].name, pf.vmean);
    } else {
      snprintf(pf.xname, sizeof pf.xname, "%s", dofs[k].name);
      snprintf(pf.yname, sizeof pf.yname, "d%s/dt", dofs[k].name);
    }
    snprintf(pf.title, sizeof pf.title, "%s: phase portrait, %s (cf. paper Fig. %d)", rc->name,
             dofs[k].what, d->backlash ? dofs[k].fig_bl : dofs[k].fig_nb);
    char name[32], caption[256];
    snprintf(name, sizeof name, "phase_%s", dofs[k].q);
    snprintf(caption, sizeof caption,
             "Phase portrait of %s: steady state (dark blue), the last 0.1 s (light blue), "
             "Poincaré samples at the drive period (black)%s.",
             dofs[k].what, pf.rotation ? "; angle relative to the initial rolling, rate less its mean" : "");
    status |= report_draw_figure(stage, rc, name, caption, FIG_H, draw_phase, &pf);
    if (pf.layer_tried && (!pf.layer.alpha || (d->pc.n > 0 && !pf.dots.alpha))) status = -1;
    plot_layer_free(&pf.layer);
    plot_layer_free(&pf.dots);
  }
  return status;
}

int report_case_figures(const char *stage, report_case *rc, gd_series *ts, gd_series *pc) {
  case_data d;
  if (case_data_init(&d, rc, ts, pc) != 0) return -1;
  int status = series_figures(stage, &d);
  status |= phase_figures(stage, &d);
  /* spectra, the Lyapunov convergence, k_m over one mesh period */
  status |= report_spectrum_figures(stage, &d);
  status |= report_lyapunov_figure(stage, &d);
  status |= report_fatigue_figures(stage, &d);
  case_data_free(&d);
  status |= mesh_figure(stage, rc);
  return status ? -1 : 0;
}

/* the columns of the Poincaré samples the figures draw: each portrait's DOF and its rate,
   with t; their count, each index once (the time series is streamed: report_stream.c) */
size_t report_poincare_columns(int *cols) {
  bool want[GD_COLUMNS] = {false};
  want[0] = true;
  for (int k = 0; k < PHASE_DOFS; k++) {
    char vname[16];
    snprintf(vname, sizeof vname, "d%s", dofs[k].q);
    int cq = report_column(dofs[k].q), cv = report_column(vname);
    if (cq >= 0 && cv >= 0) want[cq] = want[cv] = true;
  }
  size_t n = 0;
  for (int c = 0; c < GD_COLUMNS; c++)
    if (want[c]) cols[n++] = c;
  return n;
}
