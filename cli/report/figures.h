/* SPDX-License-Identifier: GPL-3.0-or-later */
/* figures.h: what the figure files of the report share: sizes, the data of one case, and
   drawing one figure into the staging directory */
#ifndef GEARDYN_CLI_REPORT_FIGURES_H_
#define GEARDYN_CLI_REPORT_FIGURES_H_

#include "plot.h"
#include "report.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

enum { PLOT_COLUMNS = 1100 };

/* figure sizes in pixels: single plots and the stacked time-series pages */
enum { FIG_W = 1200, FIG_H = 800, FIG_TALL_H = 1100 };

/* ---- the data of one case ---- */

/* the panels of the time-series figures: T1, T2, |dthx2|, h (the zoom leaves T1 out) */
enum { PANEL_T1, PANEL_T2, PANEL_SPEED, PANEL_H, SERIES_PANELS };

/* the DOFs of the phase portraits: y1, z1, thx1, y2, z2, thx2 */
enum { PHASE_DOFS = 6 };

/* one panel's min/max envelope: m points of x, y (2 * PLOT_COLUMNS each) */
typedef struct panel_env {
  size_t m;
  double *x, *y;
} panel_env;

/* what the figure of one window [x0, x1] of the run draws, streamed from the rows (the
   series is never held whole): each panel's envelope, and the load torque's sliding
   intervals [a, b] (runs of rows closer than a pixel column merged; at most about one per
   pixel column) */
typedef struct series_window {
  double x0, x1;
  panel_env env[SERIES_PANELS];
  size_t nshade, shade_cap;
  double *shade_a, *shade_b;
} series_window;

/* one phase portrait's DOF over the steady state, from the streamed rows: its columns (-1:
   none), the sum of its rate in row order (the mean), the extremes of both (lo/hi among the
   values that are not NaN, flo/fhi among the finite ones: the display units and the axis
   ranges follow from them as from every row), and its rows of the run's last seg seconds */
typedef struct phase_dof {
  int cq, cv;
  double vsum;
  double q_lo, q_hi, v_lo, v_hi;
  double q_flo, q_fhi, v_flo, v_fhi;
  bool q_finite, v_finite;
  double *tail_q, *tail_v;
} phase_dof;

typedef struct case_data {
  report_case *rc;
  size_t n;           /* rows of the time series (streamed, never held whole) */
  gd_series pc;       /* Poincaré samples (n = 0 if none), the portraits' columns */
  int c_t, c_T1, c_T2, c_h, c_p, c_dthx2;
  double *dx, *dy;    /* decimation output, 2 * PLOT_COLUMNS each */
  size_t i_ss;        /* first steady-state row */
  double t0, t1;      /* run span, s */
  double t_before_last; /* t of row n - 2, s */
  double T2_first, speed_first; /* T2 and |dthx2| of row 0 */
  double ss_from;     /* steady state from, s */
  double zoom0, zoom1;/* the five-oscillation window, s */
  const char *zoom_how; /* how the window was chosen */
  double speed_limit; /* rad/s, |dthx2| above which T2 steps up */
  bool backlash;      /* the case has backlash (paper Figs 11-18) */
  double period_T;    /* drive-torque period, s (0 if unknown) */
  bool relay;         /* the stored case's load law is the relay (levels known) */
  double level0;      /* N m, the relay's low level T2(0) */
  double level1;      /* N m, its high level (1 + torque_step_ratio) T2(0) */
  const char *sliding; /* what the load law does on its threshold, for the captions */
  bool filippov;      /* load.sliding: filippov, no band: T2 between the levels is sliding */
  double first_switch; /* s, the first row whose T2 differs from row 0's (NAN: none) */
  double limit_reached; /* s, the first row whose |dthx2| reaches speed_limit (NAN: none) */
  series_window whole, zoom; /* the overview's and the steady-state zoom's windows */
  phase_dof dof[PHASE_DOFS];
  double seg;         /* s, the portraits' light-blue stretch at the run's end */
  size_t ntail;       /* rows of it (from row max(i_ss, first row of t >= t1 - seg)) */
} case_data;

/* report_stream.c: the rows of d's time series read in chunks (gd_series_chunks), never
   whole. report_stream_span: the row count into d->n and what rows 0, n - 2 and n - 1
   hold (t0, t1, t_before_last, T2_first, speed_first). report_stream_series (with the
   span, the steady window, the load levels and the portraits' columns set): the whole
   run's envelopes and sliding intervals, the zoom window (find_zoom's rule) and its own,
   first_switch, limit_reached, and each portrait DOF's sums, extremes and tail. 0, or -1
   after printing why. */
int report_stream_span(case_data *d);
int report_stream_series(case_data *d);

/* one portrait's steady-state trajectory, every sample from row i_ss on, streamed into
   plot_stroker strokes of PLOT_TRAJECTORY_STROKE (the current PLplot page, window set);
   0, or -1 with a message in msg */
int report_stream_trajectory(const case_data *d, int cq, int cv, plot_unit uq, plot_unit uv,
                             double voff, char *msg, size_t msgsz);

/* free what the streamed windows and DOFs hold */
void report_stream_free(case_data *d);

/* the index of time-series column name, -1 if none */
int report_column(const char *name);

/* the number at a JSON pointer of root, or fallback */
double report_jnum(const cJSON *root, const char *ptr, double fallback);

/* draw one figure of rc into STAGE/NAME/name.{png,svg} (h pixels high) and list it with
   its caption; 0, or -1 after printing why */
int report_draw_figure(const char *stage, report_case *rc, const char *name, const char *caption,
                       int h, plot_draw_fn draw, void *ctx);

/* report_spectra.c: the spectrum and the order spectrum of the steady state, and the
   Lyapunov running estimate when analysis.json carries it (skipped figures as notes); 0, or
   -1 if a figure could not be written */
int report_spectrum_figures(const char *stage, case_data *d);
int report_lyapunov_figure(const char *stage, case_data *d);

/* report_fatigue.c: the load duration distributions and the rainflow matrix of the summary's
   fatigue spectra (a note when it has none); 0, or -1 if a figure could not be written */
int report_fatigue_figures(const char *stage, case_data *d);

#endif
