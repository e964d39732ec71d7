/* SPDX-License-Identifier: GPL-3.0-or-later */
/* resample.c: rows given in chunks resampled on a uniform grid by local cubic splines, so
   that a long series is resampled in bounded memory (doc/analysis.md, "Long runs") */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gd_internal.h"

/* rows kept on each side of the points a piece's spline is evaluated at: the natural cubic
   spline's dependence on a node decays by 2 - sqrt(3) = 0.268 per node, so the cut ends of a
   piece move its values by 0.268^64 = 1e-37 of the data's scale, far below rounding: the
   piece's spline is the whole series' spline */
enum { MARGIN = 64 };

int gdi_resampler_init(gdi_resampler *rs, int nv, double from, double h, size_t m,
                       double t_last, size_t n_rows, gd_error *err) {
  memset(rs, 0, sizeof *rs);
  if (nv < 1 || nv > GDI_RESAMPLE_MAX || !(h > 0) || m == 0 || n_rows < 3)
    GD_FAIL(err, GD_EINVAL, "resample: 1 to %d values, h > 0, a point and 3 rows",
            GDI_RESAMPLE_MAX);
  rs->nv = nv;
  rs->from = from;
  rs->h = h;
  rs->m = m;
  rs->t_last = t_last;
  rs->n_rows = n_rows;
  return GD_OK;
}

void gdi_resampler_free(gdi_resampler *rs) {
  free(rs->t);
  for (int j = 0; j < GDI_RESAMPLE_MAX; j++) free(rs->v[j]);
  memset(rs, 0, sizeof *rs);
}

/* grid point k's time: clamped to the last row's */
static double grid_t(const gdi_resampler *rs, size_t k) {
  return fmin(rs->from + (double)k * rs->h, rs->t_last);
}

/* room for `more` rows after the buffered ones */
static int reserve(gdi_resampler *rs, size_t more, gd_error *err) {
  if (rs->n + more <= rs->cap) return GD_OK;
  size_t cap = rs->n + more + 2 * MARGIN;
  double *t = realloc(rs->t, cap * sizeof *t);
  if (!t) GD_FAIL(err, GD_ENOMEM, "resample: out of memory for %zu rows", cap);
  rs->t = t;
  for (int j = 0; j < rs->nv; j++) {
    double *v = realloc(rs->v[j], cap * sizeof *v);
    if (!v) GD_FAIL(err, GD_ENOMEM, "resample: out of memory for %zu rows", cap);
    rs->v[j] = v;
  }
  rs->cap = cap;
  return GD_OK;
}

/* the buffered rows' splines at the grid points up to time t_lim (all remaining ones when
   all rows are in), each to the sink */
static int emit(gdi_resampler *rs, double t_lim, bool all, gdi_resample_sink sink, void *user,
                gd_error *err) {
  size_t k1 = rs->k;
  while (k1 < rs->m && (all || grid_t(rs, k1) <= t_lim)) k1++;
  if (k1 == rs->k) return GD_OK;
  gsl_set_error_handler_off(); /* GSL must return errors, never abort */
  gsl_interp *sp[GDI_RESAMPLE_MAX] = {NULL};
  gsl_interp_accel *acc = gsl_interp_accel_alloc();
  int rc = acc ? GD_OK : gdi_fail(err, GD_ENOMEM, "resample: out of memory");
  for (int j = 0; rc == GD_OK && j < rs->nv; j++) {
    sp[j] = gsl_interp_alloc(gsl_interp_cspline, rs->n);
    if (!sp[j] || gsl_interp_init(sp[j], rs->t, rs->v[j], rs->n) != GSL_SUCCESS)
      rc = gdi_fail(err, GD_EFORMAT, "analyze: the time series cannot be interpolated "
                                     "(times not increasing?)");
  }
  for (size_t k = rs->k; rc == GD_OK && k < k1; k++) {
    double tk = grid_t(rs, k), v[GDI_RESAMPLE_MAX];
    for (int j = 0; j < rs->nv; j++) v[j] = gsl_interp_eval(sp[j], rs->t, rs->v[j], tk, acc);
    rc = sink(user, k, v, err);
  }
  for (int j = 0; j < rs->nv; j++) gsl_interp_free(sp[j]);
  gsl_interp_accel_free(acc);
  rs->k = k1;
  return rc;
}

/* drop the rows the remaining grid points do not need: all but MARGIN before the row at or
   below the next point */
static void drop(gdi_resampler *rs) {
  if (rs->n <= 2 * MARGIN) return;
  size_t j = 0;
  if (rs->k < rs->m) {
    double tk = grid_t(rs, rs->k);
    size_t lo = 0, hi = rs->n; /* the first row above tk */
    while (lo < hi) {
      size_t mid = lo + (hi - lo) / 2;
      if (rs->t[mid] <= tk) lo = mid + 1;
      else hi = mid;
    }
    j = lo;
  } else {
    j = rs->n;
  }
  size_t cut = j > MARGIN + 1 ? j - MARGIN - 1 : 0;
  if (cut + 2 * MARGIN > rs->n) cut = rs->n > 2 * MARGIN ? rs->n - 2 * MARGIN : 0;
  if (cut == 0) return;
  size_t keep = rs->n - cut;
  memmove(rs->t, rs->t + cut, keep * sizeof *rs->t);
  for (int j2 = 0; j2 < rs->nv; j2++) memmove(rs->v[j2], rs->v[j2] + cut, keep * sizeof(double));
  rs->n = keep;
}

int gdi_resampler_add(gdi_resampler *rs, const double *t, const double *const *v, size_t n,
                      gdi_resample_sink sink, void *user, gd_error *err) {
  if (rs->rows + n > rs->n_rows)
    GD_FAIL(err, GD_EFORMAT, "analyze: the time series changed while it was read");
  int rc = reserve(rs, n, err);
  if (rc != GD_OK) return rc;
  memcpy(rs->t + rs->n, t, n * sizeof *t);
  for (int j = 0; j < rs->nv; j++) memcpy(rs->v[j] + rs->n, v[j], n * sizeof(double));
  rs->n += n;
  rs->rows += n;
  bool all = rs->rows == rs->n_rows;
  /* settled: the points with MARGIN rows after them in the buffer (all at the end) */
  if (!all && rs->n <= MARGIN + 1) return GD_OK;
  double t_lim = all ? rs->t_last : rs->t[rs->n - 1 - MARGIN];
  rc = emit(rs, t_lim, all, sink, user, err);
  if (rc != GD_OK) return rc;
  drop(rs);
  return GD_OK;
}
