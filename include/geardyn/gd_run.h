/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_run.h: the simulate driver: one case run into an output directory */
#ifndef GEARDYN_GD_RUN_H_
#define GEARDYN_GD_RUN_H_

#include <signal.h>
#include <stdbool.h>

#include "gd_case.h"
#include "gd_io.h"
#include "gd_sim.h"

#ifdef __cplusplus
extern "C" {
#endif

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
  /// nullable: called with the fraction done and the simulated time t (s), first after 1024
  /// steps, then about every 0.5 s of wall time, from the thread that called gd_run. Its
  /// return value is a status, as SUNDIALS' CVRhsFn: 0 goes on; > 0 stops the run cleanly
  /// after the current step, as *stop does (gd_run returns GD_EINTERRUPT, summary.json says
  /// "interrupted", a checkpoint is written when checkpoint_every > 0); < 0 stops it the same
  /// way but gd_run returns GD_ECALLBACK, its message giving the value. Outputs are complete
  /// and valid in both cases.
  int (*progress)(void *ctx, double fraction, double t);
  void *progress_ctx;
} gd_run_opts;

/// Result of a run (also in summary.json).
typedef struct gd_run_result {
  int status;             ///< GD_OK (complete), GD_EDIVERGE, GD_ENOCONV, GD_EINTERRUPT,
                          ///< GD_ECALLBACK (the progress callback failed), or an I/O error
  double t_end;           ///< s, where the run stopped
  double wall_s;          ///< s of wall time
  gd_sim_stats stats;
} gd_run_result;

/// Check that opts->outdir can be written (and is empty of results unless force; with force,
/// that it is empty or holds only what geardyn wrote), before any work. A missing OUTDIR needs
/// a writable nearest existing ancestor. GD_EEXIST, GD_EIO. Creates nothing. Nullable: err.
GD_API int gd_run_check_outdir(const gd_run_opts *opts, gd_error *err);

/// Run case c into opts->outdir: time series, Poincaré samples, summary. Outputs are complete
/// and valid whatever the status (complete, diverged, interrupted: by *stop or the progress
/// callback, GD_ECALLBACK when that callback failed). err's warning sink receives the
/// warnings of the model and the run. GD_EOUTDIR when OUTDIR (or
/// its parents, or the sibling that --force fills) cannot be created (GD_EIO if the system
/// failed there: a full disk): nothing was written then.
/// Nullable: err, result.
GD_API int gd_run(const gd_case *c, const gd_run_opts *opts, gd_run_result *result,
                  gd_error *err);

#ifdef __cplusplus
}
#endif
#endif
