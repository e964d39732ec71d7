/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_sweep.h: parameter sweeps and bifurcation diagrams (grids, continuation, resumable store) */
#ifndef GEARDYN_GD_SWEEP_H_
#define GEARDYN_GD_SWEEP_H_

#include <signal.h>
#include <stdbool.h>
#include <stddef.h>

#include "gd_case.h"
#include "gd_sim.h"
#include "gd_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A sweep is a grid of points over up to GD_SWEEP_MAX_PARAMS numeric case keys. Grid index g
 * runs with the FIRST parameter fastest: g = i0 + n0 (i1 + n1 (i2 + ...)). Each grid point is
 * evaluated once, or twice with continuation "both" (branch 0 = up, branch 1 = down); the
 * results form rows, row = g * branches + branch, and every output lists rows in that order.
 * A row's result depends only on the sweep definition (and, with continuation, on the rows
 * before it in its chain), never on the thread or rank that computed it. */

enum {
  GD_SWEEP_MAX_PARAMS = 4,  ///< parameters of one grid
  GD_SWEEP_KEY_MAX = 96,    ///< bytes of a "section.key" name, NUL included
  GD_SWEEP_NOBS = 6,        ///< Poincaré observables: y1 z1 p h dte dthx2
  GD_SWEEP_REGIME_MAX = 32  ///< bytes of a regime label, NUL included
};

/// How the points of a chain (the first parameter, other parameters fixed) are started.
typedef enum gd_sweep_continuation {
  GD_CONTINUATION_NONE = 0,  ///< every point from the case's own initial state
  GD_CONTINUATION_UP = 1,    ///< along the first parameter in increasing index order
  GD_CONTINUATION_DOWN = 2,  ///< in decreasing index order
  GD_CONTINUATION_BOTH = 3   ///< up (branch 0) and down (branch 1), both recorded
} gd_sweep_continuation;

/// One swept key: n values from `from` to `to` inclusive (n = 1 means `from`).
typedef struct gd_sweep_param {
  char key[GD_SWEEP_KEY_MAX];  ///< "section.key", any numeric case key
  double from, to;             ///< in the key's own unit
  size_t n;                    ///< >= 1
} gd_sweep_param;

/// Definition of a sweep. Fill with gd_sweep_def_default(), then edit.
typedef struct gd_sweep_def {
  unsigned magic;                            ///< set by gd_sweep_def_default()
  gd_case base;                              ///< the case every point starts from
  size_t nparams;                            ///< 1 .. GD_SWEEP_MAX_PARAMS
  gd_sweep_param param[GD_SWEEP_MAX_PARAMS]; ///< the grid, first one fastest
  gd_sweep_continuation continuation;        ///< default GD_CONTINUATION_NONE
  bool lyapunov;                             ///< compute the largest exponent per point (true)
} gd_sweep_def;

/// Defaults: the built-in case, no parameters, independent starts, Lyapunov on.
GD_API void gd_sweep_def_default(gd_sweep_def *d);

/// Parse "A:B:N" for key into out (key copied). GD_EINVAL with a message naming the key when
/// the text is malformed, N < 1, or A, B are not finite. Does not check the key. Nullable: err.
GD_API int gd_sweep_param_parse(const char *key, const char *values, gd_sweep_param *out,
                                gd_error *err);

/// Check the definition: 1..GD_SWEEP_MAX_PARAMS parameters, no key twice, and every grid
/// value accepted by gd_case_set on a copy of the base case (so a bad key or value is
/// refused before any work, with a message naming the key). GD_EINVAL or GD_ERANGE.
GD_API int gd_sweep_validate(const gd_sweep_def *d, gd_error *err);

/// Grid points (product of the n), branches (2 for "both", else 1) and rows (their product).
GD_API size_t gd_sweep_grid_size(const gd_sweep_def *d);
GD_API size_t gd_sweep_branches(const gd_sweep_def *d);
GD_API size_t gd_sweep_rows(const gd_sweep_def *d);

/// Value of parameter j at grid point g: from + (to - from) i / (n - 1), exactly `to` at the
/// last index, where i is g's index along j.
GD_API double gd_sweep_value(const gd_sweep_def *d, size_t j, size_t g);

/// The case of grid point g: the base case with each parameter set through gd_case_set
/// ("key=%.17g"). GD_EINVAL/GD_ERANGE as gd_case_set. Nullable: err.
GD_API int gd_sweep_point_case(const gd_sweep_def *d, size_t g, gd_case *out, gd_error *err);

/// Scalar results of one row (the steady-state summary of doc/sweeps.md, What each point
/// computes, over [steady_state_from, duration] of the point's run, the exponent and the regime).
typedef struct gd_sweep_result {
  size_t row, point;       ///< row index, grid index
  int branch;              ///< 0 (independent or up), 1 (down)
  double value[GD_SWEEP_MAX_PARAMS];  ///< the parameter values of the point
  int status;              ///< GD_OK, GD_EDIVERGE (the run diverged at t_end), or another error
  int continued;           ///< 1 if started from the previous point's final state
  double t_end;            ///< s, where the run stopped (the duration when complete)
  double contact_loss_fraction;       ///< share of steady time with |p| <= b
  double single_sided_impacts;        ///< gap entries that stayed within p >= -b
  double double_sided_impacts;        ///< gap entries that reached p < -b
  double dte_rms;          ///< m, rms of dte about its mean
  double dynamic_factor;   ///< max mesh force / static mesh force
  double speed_min, speed_max;        ///< rad/s, of |dthx2| (driven speed)
  double load_mean, load_duty;        ///< N m time mean of T2; share of time at the raised torque
  double load_switches;    ///< controller switches inside the window
  double range[8];         ///< m: y1 min, y1 max, z1 min, max, y2 min, max, z2 min, max
  double h_min, h_max;     ///< m, of h(p)
  double lyapunov;         ///< 1/s, largest exponent transverse to the rotation (NaN if off)
  double lyapunov_err;     ///< 1/s, its uncertainty (NaN if off)
  char regime[GD_SWEEP_REGIME_MAX];   ///< "periodic-N", "quasi-periodic", "chaotic", "diverged", ...
  size_t npoincare;        ///< Poincaré samples
  double *poincare;        ///< npoincare x (1 + GD_SWEEP_NOBS): t, y1, z1, p, h, dte, dthx2; owned
  int has_final;           ///< final_q/final_v hold the continuation state
  double final_q[GD_NDOF]; ///< state handed to the next point of a chain (see doc/sweeps.md)
  double final_v[GD_NDOF];
} gd_sweep_result;

/// Free what a result owns (poincare) and clear it. NULL is a no-op.
GD_API void gd_sweep_result_free(gd_sweep_result *r);

/// Evaluate one row in memory: build the point's case and model, run it (from `start_q`,
/// `start_v` at t = 0 if both are non-NULL, else from the case's initial state), sample the
/// Poincaré section and the summary, and compute the exponent and regime. Writes only *out
/// (which it owns until gd_sweep_result_free). A diverged run is a result (status
/// GD_EDIVERGE), not an error. Returns GD_OK, GD_EINTERRUPT (when *stop became set; out is
/// then empty) or the error of building the model. err's warning sink receives the point's
/// warnings (model, Lyapunov re-run, regime test). Nullable: start_q, start_v, stop, err.
GD_API int gd_sweep_point(const gd_sweep_def *d, size_t row, const double *start_q,
                          const double *start_v, const volatile sig_atomic_t *stop,
                          gd_sweep_result *out, gd_error *err);

/// Options of a sweep run into an output directory.
typedef struct gd_sweep_opts {
  unsigned magic;       ///< set by gd_sweep_opts_default()
  const char *outdir;   ///< OUTDIR: sweep.yaml, points.journal, sweep.h5, sweep.csv, poincare.csv
  bool force;           ///< replace existing results (an OUTDIR only geardyn wrote, or empty)
  bool resume;          ///< continue outdir's journal (the definition must be outdir's)
  int nthreads;         ///< OpenMP threads, 0 = all cores
  const volatile sig_atomic_t *stop;  ///< nullable: stop taking points when *stop is set
  /// nullable: called after each completed row (serialised, from any of the threads), with
  /// rows done and total. Its return value is a status, as SUNDIALS' CVRhsFn: 0 goes on;
  /// > 0 stops the sweep cleanly, as *stop does (no more rows are taken, the running ones are
  /// dropped, the journal stays valid for --resume, gd_sweep_run returns GD_EINTERRUPT);
  /// < 0 stops it the same way but gd_sweep_run returns GD_ECALLBACK, its message giving the
  /// value. After the last row a stop changes nothing (the tables are written); a failure is
  /// still returned. Under MPI it is called on rank 0 and stops rank 0's share.
  int (*progress)(void *ctx, size_t done, size_t total);
  void *progress_ctx;
} gd_sweep_opts;

GD_API void gd_sweep_opts_default(gd_sweep_opts *o);

/// Outcome of gd_sweep_run.
typedef struct gd_sweep_summary {
  size_t rows;          ///< rows of the sweep
  size_t done;          ///< rows in the journal at the end
  size_t resumed;       ///< rows found in the journal at the start (not recomputed)
  size_t diverged;      ///< rows whose run diverged
  double wall_s;        ///< s of wall time of this call
} gd_sweep_summary;

/// Check opts->outdir before any work: GD_EEXIST if it holds sweep results (unless force or
/// resume) or, with force, files geardyn did not write (or is "/", ".", an ancestor of ".",
/// $HOME); GD_EIO if it cannot be created (with its missing parents) or written. Creates
/// nothing. Nullable: err.
GD_API int gd_sweep_check_outdir(const gd_sweep_opts *o, gd_error *err);

/// Run the sweep into opts->outdir with OpenMP: writes sweep.yaml (new sweeps), appends each
/// completed row to points.journal (fsync'd), and when every row is done writes sweep.h5,
/// sweep.csv and poincare.csv atomically. With opts->resume the rows in the journal are kept.
/// Returns GD_OK, GD_EINTERRUPT (journal intact, tables not written), GD_ECALLBACK (the
/// progress callback failed; journal intact), GD_EIO, GD_EOUTDIR (OUTDIR could not be
/// created; nothing written), or a build error. err's warning sink receives the warnings of
/// the definition and of every point (its model, Lyapunov re-run and regime test), each
/// distinct text once, one call at a time whatever the thread count.
/// Nullable: sum, err.
GD_API int gd_sweep_run(const gd_sweep_def *d, const gd_sweep_opts *o, gd_sweep_summary *sum,
                        gd_error *err);

/// Same, distributed over the ranks of MPI_COMM_WORLD (MPI must be initialised by the caller,
/// with at least MPI_THREAD_SERIALIZED). Tasks (points, or chains with continuation) go to
/// ranks round-robin; each rank uses o->nthreads threads; rank 0 owns the journal and the
/// outputs, the other ranks write nothing. Every rank must call it with the same arguments.
/// GD_EUNSUP in a build without MPI.
GD_API int gd_sweep_run_mpi(const gd_sweep_def *d, const gd_sweep_opts *o,
                            gd_sweep_summary *sum, gd_error *err);

/// Load OUTDIR/sweep.yaml into d (base case, grid, continuation, options). Nullable: err.
GD_API int gd_sweep_load(const char *outdir, gd_sweep_def *d, gd_error *err);

/// Write the final tables (sweep.h5, sweep.csv, poincare.csv) from rows results[0..rows-1]
/// into outdir, atomically. Used by gd_sweep_run; public for tools and tests.
GD_API int gd_sweep_write_tables(const gd_sweep_def *d, const gd_sweep_result *results,
                                 const char *outdir, gd_error *err);

/// Names of the Poincaré observables ("y1", "z1", "p", "h", "dte", "dthx2") and their units.
GD_API const char *gd_sweep_obs_name(int i);
GD_API const char *gd_sweep_obs_unit(int i);

#ifdef __cplusplus
}
#endif
#endif
