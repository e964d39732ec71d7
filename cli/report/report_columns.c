/* SPDX-License-Identifier: GPL-3.0-or-later */
/* report_columns.c: whole time-series columns of a case, read for the figures that still
   take them so (report_case_columns: the spectra of report_spectra.c); every other figure
   streams the rows in chunks (report_stream.c) */
#include <stdbool.h>
#include <stdlib.h>

#include <geardyn/geardyn.h>

#include "cli.h"
#include "figures.h"

int report_case_columns(case_data *d, const int *cols, size_t ncols) {
  gd_series *s = &d->ts;
  bool keep[GD_COLUMNS] = {false};
  keep[d->c_t] = true;
  for (size_t k = 0; k < ncols; k++)
    if (cols[k] >= 0 && cols[k] < GD_COLUMNS) keep[cols[k]] = true;
  int miss[GD_COLUMNS];
  size_t nmiss = 0;
  for (int c = 0; c < GD_COLUMNS; c++) {
    if (!keep[c]) {
      free(s->col[c]);
      s->col[c] = NULL;
    } else if (!s->col[c]) {
      miss[nmiss++] = c;
    }
  }
  if (nmiss == 0) return 0;
  gd_series more;
  gd_error err = {0};
  if (gd_series_read_columns(d->rc->outdir, "timeseries", miss, nmiss, &more, &err) != GD_OK) {
    report_error("%s: %s", d->rc->outdir, err.msg);
    return -1;
  }
  if (more.n != s->n) {
    report_error("%s: the timeseries series changed while the report read it", d->rc->outdir);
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
