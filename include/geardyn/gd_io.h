/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_io.h: the simulate driver and the files of an output directory (SPEC.md §5) */
#ifndef GEARDYN_GD_IO_H_
#define GEARDYN_GD_IO_H_

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>

#include "gd_case.h"
#include "gd_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* An OUTDIR holds:
 *   case.yaml        the resolved case (gd_case_write_yaml), so analyze and --resume re-run it
 *   timeseries.h5    one 1-D double dataset per column (names below), each with string
 *                    attributes "units" and "description"; or timeseries.csv with the
 *                    header t[s],y1[m],...
 *   poincare.csv     the same columns at t = k 2 pi / omega_T, t >= steady_state_from
 *   summary.json     SPEC.md §5
 *   checkpoint.bin   the last checkpoint (only with --checkpoint-every)
 * Columns, in order: t, y1 z1 x1 thy1 thz1 thx1 y2 z2 x2 thy2 thz2 thx2, dy1 ... dthx2,
 * T1, T2, k_m, p, h, mesh_force, dte. */
enum { GD_COLUMNS = 1 + 2 * GD_NDOF + 7 };

/// Name ("t", "y1", ..., "dte") and unit ("s", "m", ...) of column i; NULL if out of range.
GD_API const char *gd_column_name(int i);
GD_API const char *gd_column_unit(int i);

/// Options of one simulate run.
typedef struct gd_run_opts {
  const char *outdir;          ///< output directory (created with missing parents; must not
                               ///< hold results unless force)
  bool force;                  ///< replace existing results (atomically); only an empty OUTDIR
                               ///< or one geardyn wrote, never "/", ".", an ancestor of ".",
                               ///< or $HOME
  double checkpoint_every;     ///< s of simulated time between checkpoints, 0 = none
  bool resume;                 ///< continue from outdir's checkpoint (case from outdir/case.yaml)
  const volatile sig_atomic_t *stop;  ///< nullable: the run stops (status interrupted) when *stop
  /// nullable: called about every 0.5 s of wall time with the fraction done
  void (*progress)(void *ctx, double fraction, double t);
  void *progress_ctx;
} gd_run_opts;

/// Result of a run (also in summary.json).
typedef struct gd_run_result {
  int status;             ///< GD_OK (complete), GD_EDIVERGE, GD_EINTERRUPT, or an I/O error
  double t_end;           ///< s, where the run stopped
  double wall_s;          ///< s of wall time
  gd_sim_stats stats;
} gd_run_result;

/// Check that opts->outdir can be written (and is empty of results unless force; with force,
/// that it is empty or holds only what geardyn wrote), before any work. A missing OUTDIR needs
/// a writable nearest existing ancestor. GD_EEXIST, GD_EIO. Creates nothing. Nullable: err.
GD_API int gd_run_check_outdir(const gd_run_opts *opts, gd_error *err);

/// Run case c into opts->outdir: time series, Poincaré samples, summary. Outputs are complete
/// and valid whatever the status (complete, diverged, interrupted). GD_EOUTDIR when OUTDIR (or
/// its parents, or the sibling that --force fills) cannot be created (GD_EIO if the system
/// failed there: a full disk): nothing was written then.
/// Nullable: err, result.
GD_API int gd_run(const gd_case *c, const gd_run_opts *opts, gd_run_result *result,
                  gd_error *err);

/// A time series read back from an OUTDIR (timeseries.h5 or .csv, or poincare.csv).
typedef struct gd_series {
  size_t n;                    ///< rows
  double *col[GD_COLUMNS];     ///< each n values, in column order
} gd_series;

/// Read OUTDIR's time series (which = "timeseries" or "poincare"). Free with gd_series_free.
GD_API int gd_series_read(const char *outdir, const char *which, gd_series *out, gd_error *err);
GD_API void gd_series_free(gd_series *s);

/// Read only the columns cols[0..ncols-1] (indices in the column order above, in any order)
/// of OUTDIR's series `which` ("timeseries" or "poincare"): out->n rows, out->col[c] holding
/// n values for every listed c and NULL for every other column (ncols = 0 gives the row count
/// alone). The file is checked as by gd_series_read (every HDF5 dataset present and of one
/// length, every CSV number parsed), so what one refuses the other refuses. An index outside
/// [0, GD_COLUMNS) or listed twice is GD_EINVAL naming it. Free with gd_series_free (which
/// skips the NULL columns). gd_series_read is this call with every column.
/// Nullable: cols (when ncols = 0), err.
GD_API int gd_series_read_columns(const char *outdir, const char *which, const int *cols,
                                  size_t ncols, gd_series *out, gd_error *err);

/// Load OUTDIR/case.yaml into c (over the defaults).
GD_API int gd_outdir_case(const char *outdir, gd_case *c, gd_error *err);

#ifdef __cplusplus
}
#endif
#endif
