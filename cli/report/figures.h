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

typedef struct case_data {
  report_case *rc;
  gd_series ts;       /* time series */
  gd_series pc;       /* Poincaré samples (n = 0 if none) */
  int c_t, c_T1, c_T2, c_h, c_p, c_dthx2;
  double *work;       /* n scratch values (|dthx2|) */
  double *dx, *dy;    /* decimation output, 2 * PLOT_COLUMNS each */
  size_t i_ss;        /* first steady-state row */
  double t0, t1;      /* run span, s */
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
  bool series_done;   /* the time-series figures are drawn: of the columns all figures use,
                         only t is kept from here (report_case_columns frees the others) */
} case_data;

/* make the columns cols[0..ncols-1] (indices; -1 ignored) of both series of d present,
   reading them from the OUTDIR, and free every other column but those all figures use
   (report_columns; once d->series_done, t alone); 0, or -1 after printing why */
int report_case_columns(case_data *d, const int *cols, size_t ncols);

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
