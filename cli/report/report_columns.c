/* SPDX-License-Identifier: GPL-3.0-or-later */
/* report_columns.c: a case's time-series columns read figure by figure (report_case_columns),
   so that a long run's columns are never all held at once; the figures of report_figures.c
   and report_spectra.c both read theirs here */
#include <stdbool.h>
#include <stdlib.h>

#include <geardyn/geardyn.h>

#include "cli.h"
#include "figures.h"

/* the columns of both series that every figure of the case uses (report_columns reads them);
   after the time-series figures, t alone (the phase portraits and the spectra need no more of
   them, and a long run's columns are the report's memory) */
static bool base_column(const case_data *d, int c) {
  if (d->series_done) return c == d->c_t;
  return c == d->c_t || c == d->c_T1 || c == d->c_T2 || c == d->c_h || c == d->c_dthx2;
}

/* one series' columns: those not in keep freed, the missing ones of cols read from OUTDIR
   (which of "timeseries", "poincare"); 0, or -1 after printing why */
static int series_columns(const case_data *d, const char *which, gd_series *s, const bool *keep,
                          const int *cols, size_t ncols) {
  for (int c = 0; c < GD_COLUMNS; c++)
    if (!keep[c]) {
      free(s->col[c]);
      s->col[c] = NULL;
    }
  int miss[GD_COLUMNS];
  size_t nmiss = 0;
  for (size_t k = 0; k < ncols; k++)
    if (cols[k] >= 0 && !s->col[cols[k]]) {
      bool dup = false;
      for (size_t j = 0; j < nmiss; j++) dup |= miss[j] == cols[k];
      if (!dup) miss[nmiss++] = cols[k];
    }
  if (nmiss == 0) return 0;
  gd_series more;
  gd_error err = {0};
  if (gd_series_read_columns(d->rc->outdir, which, miss, nmiss, &more, &err) != GD_OK) {
    report_error("%s: %s", d->rc->outdir, err.msg);
    return -1;
  }
  if (more.n != s->n) {
    report_error("%s: the %s series changed while the report read it", d->rc->outdir, which);
    gd_series_free(&more);
    return -1;
  }
  for (size_t j = 0; j < nmiss; j++) {
    s->col[miss[j]] = more.col[miss[j]];
    more.col[miss[j]] = NULL;
  }
  gd_series_free(&more);
  return 0;
}

int report_case_columns(case_data *d, const int *cols, size_t ncols) {
  bool keep[GD_COLUMNS];
  for (int c = 0; c < GD_COLUMNS; c++) keep[c] = base_column(d, c);
  for (size_t k = 0; k < ncols; k++)
    if (cols[k] >= 0 && cols[k] < GD_COLUMNS) keep[cols[k]] = true;
  if (series_columns(d, "timeseries", &d->ts, keep, cols, ncols) != 0) return -1;
  return series_columns(d, "poincare", &d->pc, keep, cols, ncols);
}
