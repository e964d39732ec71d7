/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_sweep_table.h: a finished sweep's tables (sweep.csv, poincare.csv) read back */
#ifndef GEARDYN_GD_SWEEP_TABLE_H_
#define GEARDYN_GD_SWEEP_TABLE_H_

#include <stddef.h>

#include "gd_status.h"
#include "gd_sweep.h"

#ifdef __cplusplus
extern "C" {
#endif

/* gd_sweep_write_tables writes, besides sweep.h5:
 *   sweep.csv     row,point,branch,KEY...,status,continued,t_end[s],contact_loss_fraction,
 *                 single_sided_impacts,double_sided_impacts,dte_rms[m],dynamic_factor,
 *                 driven_speed_min[rad/s],driven_speed_max[rad/s],load_torque_mean[N m],
 *                 load_torque_duty,load_switches,y1_min[m],y1_max[m],z1_min[m],z1_max[m],
 *                 y2_min[m],y2_max[m],z2_min[m],z2_max[m],h_min[m],h_max[m],lyapunov[1/s],
 *                 lyapunov_err[1/s],poincare_points,regime
 *   poincare.csv  row,point,branch,KEY...,t[s], then each observable of gd_sweep_obs_name
 *                 as NAME[UNIT]
 * one line per row of the sweep (KEY: the swept keys, one column each, in the order of the
 * definition), then one line per Poincaré sample in row order. gd_sweep_table_read reads
 * them by these names, so a column renamed or missing is an error naming it. */

/// One line of sweep.csv: the fields of gd_sweep_result that the table carries.
typedef struct gd_sweep_table_row {
  size_t row, point;                   ///< row and grid index
  char branch[16];                     ///< "independent", "up" or "down"
  double value[GD_SWEEP_MAX_PARAMS];   ///< the parameter values (nparams of them)
  char status[16];                     ///< "complete", "diverged" or "failed"
  int continued;                       ///< 1 if started from the previous point's state
  double t_end;                        ///< s
  double contact_loss_fraction, single_sided_impacts, double_sided_impacts;
  double dte_rms, dynamic_factor;      ///< m; -
  double speed_min, speed_max;         ///< rad/s, driven_speed_min/max
  double load_mean, load_duty;         ///< N m; -, load_torque_mean/duty
  double load_switches;
  double range[8];                     ///< m: y1_min, y1_max, z1_min, z1_max, y2_min ... z2_max
  double h_min, h_max;                 ///< m
  double lyapunov, lyapunov_err;       ///< 1/s (NaN when not computed)
  size_t npoincare;                    ///< poincare_points
  char regime[GD_SWEEP_REGIME_MAX];    ///< "" where the table has "-"
} gd_sweep_table_row;

/// One line of the sweep's poincare.csv.
typedef struct gd_sweep_table_sample {
  size_t row;                          ///< the row of sweep.csv it belongs to
  double t;                            ///< s
  double obs[GD_SWEEP_NOBS];           ///< in the order of gd_sweep_obs_name
} gd_sweep_table_sample;

/// Both tables of a sweep OUTDIR.
typedef struct gd_sweep_table {
  size_t nparams;                                  ///< swept keys, 1 .. GD_SWEEP_MAX_PARAMS
  char key[GD_SWEEP_MAX_PARAMS][GD_SWEEP_KEY_MAX]; ///< their names, as in the header
  size_t nrows;
  gd_sweep_table_row *rows;                        ///< nrows, in row order
  size_t nsamples;
  gd_sweep_table_sample *samples;                  ///< nsamples, in file order
} gd_sweep_table;

/// Read OUTDIR/sweep.csv and OUTDIR/poincare.csv (as gd_sweep_write_tables wrote them) into
/// t. GD_EIO when a file cannot be read; GD_EFORMAT, naming the file with its line and the
/// column, when a header lacks a column, a line has another number of fields than its
/// header, a number does not parse, a row index is not the line's position, or a sample
/// names a row (or parameter values) that sweep.csv does not have. A table with a header
/// and no line is valid (nrows 0). Free with gd_sweep_table_free. Nullable: err.
GD_API int gd_sweep_table_read(const char *outdir, gd_sweep_table *t, gd_error *err);

/// Free what t owns and clear it. NULL is a no-op.
GD_API void gd_sweep_table_free(gd_sweep_table *t);

#ifdef __cplusplus
}
#endif
#endif
