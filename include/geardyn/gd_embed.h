/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_embed.h: geardyn in another program without files: a simulate run in memory (the
   runner), inputs from arrays and callbacks, cases on the heap (doc/api.md, "Embedding: a run
   in memory") */
#ifndef GEARDYN_GD_EMBED_H_
#define GEARDYN_GD_EMBED_H_

#include <signal.h>
#include <stddef.h>

#include "gd_case.h"
#include "gd_model.h"
#include "gd_run.h"
#include "gd_sim.h"
#include "gd_status.h"
#include "gd_summary.h"

#ifdef __cplusplus
extern "C" {
#endif

/// Free what the library allocated for the caller (the JSON texts of gd_runner_summary_json
/// and the like). Nullable: p.
GD_API void gd_free(void *p);

/* ---- the runner: the simulate run of one case in memory ----
 *
 * The same run as gd_run (the same model, step, statistics and strobes, so the same bits)
 * with no files: the time-series rows go to an observer or into the caller's arrays, the
 * Poincaré samples to a library-owned buffer, the summary into a gd_summary or summary.json's
 * text. The run goes forward in pieces on its fixed grid of nsteps = llround(duration / dt)
 * nominal steps; the pieces give the same bits as one run. One thread at a time per runner.
 */

/// A run in memory (gd_runner_create, gd_runner_free).
typedef struct gd_runner gd_runner;

/// The observer of gd_runner_advance: the state at every time-series row (the initial state,
/// then every output.every-th nominal step end: the rows simulate writes). 0 goes on; > 0
/// stops the advance cleanly after this row (it returns GD_OK, gd_runner_done says 0); < 0
/// stops it with GD_ECALLBACK, the message giving the value. Either way the runner stays
/// usable and a later advance continues from there. s is valid during the call only.
typedef int (*gd_observer)(void *ctx, const gd_state *s);

/* inputs from arrays and callbacks (gd_model_create_inputs) */

/// A torque (N m) at time t (s) and state s: the smooth-law treatment of doc/theory.md §6.2
/// (held over each sub-step at its predicted midpoint); a non-finite return stops the run
/// with GD_ECALLBACK.
typedef double (*gd_torque_fn)(void *ctx, double t, const gd_state *s);

/// What replaces the case's tables and torque laws; zero-initialise it and set what is
/// given. Arrays are copied at creation; callbacks must outlive the model.
typedef struct gd_inputs {
  const double *mesh_theta, *mesh_k; size_t mesh_n;  ///< mesh.table's columns theta1[rad], k[N/m]; n = 0: none
  const double *drive_t, *drive_T1;  size_t drive_n; ///< drive.table's columns t[s], T1[N m]
  gd_torque_fn drive; void *drive_ctx;               ///< T1 from a callback (nullable)
  gd_torque_fn load;  void *load_ctx;                ///< T2 from a callback (nullable)
} gd_inputs;

/// A runner of case c (copied) at t = 0: the model (with inputs in, nullable or all empty:
/// the case's own), the sim at the case's initial state, the statistics and strobes started.
/// A bad case is refused as gd_run refuses it (the message naming the key); err's warning
/// sink receives the model's warnings and gd_run's time-series aliasing warning. NULL on
/// failure (GD_EINVAL, GD_ERANGE, GD_ENOMEM, ...). Nullable: in, err.
GD_API gd_runner *gd_runner_create(const gd_case *c, const gd_inputs *in, gd_error *err);
/// Nullable: r.
GD_API void gd_runner_free(gd_runner *r);

/// Rows of the whole run's time series: 1 + nsteps / output.every (integer division).
GD_API size_t gd_runner_rows_total(const gd_runner *r);
/// s, the last completed nominal step end (0 before the first step).
GD_API double gd_runner_time(const gd_runner *r);
/// 1 once the case's duration is reached or the run failed (diverged), else 0.
GD_API int gd_runner_done(const gd_runner *r);
/// The stop flag read before each step (nullable: none): a raised flag ends the advance with
/// GD_EINTERRUPT, as gd_run_opts.stop ends gd_run; the runner stays usable.
GD_API void gd_runner_set_stop(gd_runner *r, const volatile sig_atomic_t *stop);
/// The progress callback, as gd_run_opts.progress (fraction of the whole run, t): first at
/// the next multiple of 1024 steps after it is set, then about every 0.5 s of wall time
/// across the advances; > 0 ends the advance with GD_EINTERRUPT, < 0 with GD_ECALLBACK, the
/// runner staying usable. Nullable: progress (none).
GD_API void gd_runner_set_progress(gd_runner *r, int (*progress)(void *ctx, double fraction,
                                                                 double t),
                                   void *ctx);

/// Advance to t_end (s): to the last nominal step end n dt <= t_end (a t_end within a
/// relative 1e-9 of a grid point counts as on it; beyond the duration, +inf included: to the
/// end; before the current time: nothing), calling obs (nullable) at every time-series row
/// on the way, the initial state's row on the first advance. GD_OK when t_end is reached or
/// obs stopped it (> 0); GD_EINTERRUPT (stop flag, progress), GD_ECALLBACK (obs or progress
/// < 0): the runner stays usable; GD_EDIVERGE, GD_ENOCONV: the run failed there (done, the
/// summary "diverged"), and every later advance returns the same; GD_EINVAL for a NULL r or
/// a NaN t_end; GD_ESTATE when called from this runner's own observer. Nullable: obs, err.
GD_API int gd_runner_advance(gd_runner *r, double t_end, gd_observer obs, void *ctx,
                             gd_error *err);
/// gd_runner_advance writing the time-series rows into the caller's row-major buffer
/// rows[max_rows][GD_COLUMNS] (the columns of gd_column_name, the values gd_run writes), and
/// their count into *written. It stops early, GD_OK, at the row that fills the buffer: call
/// again with a fresh buffer to go on (the chunks together are the rows of one call).
/// max_rows = 0 does nothing. Nullable: rows (when max_rows = 0), err.
GD_API int gd_runner_advance_rows(gd_runner *r, double t_end, double *rows, size_t max_rows,
                                  size_t *written, gd_error *err);

/// The Poincaré samples of the steady window so far (what poincare.csv holds): *n rows of
/// GD_COLUMNS, row-major; library-owned, valid until the next advance or gd_runner_free.
/// NULL when there are none. Nullable: n.
GD_API const double *gd_runner_strobes(const gd_runner *r, size_t *n);
/// The run so far as gd_run_result: status GD_OK once complete, GD_EINTERRUPT while it has
/// not reached the duration (or was stopped), GD_ECALLBACK after a failed callback, the
/// failure (GD_EDIVERGE, ...) once it failed; t_end, wall_s (creation and the advances), the
/// sim's counters. GD_EINVAL for a NULL argument.
GD_API int gd_runner_result(const gd_runner *r, gd_run_result *out);
/// summary.json's quantities of the run so far: status "complete" once the duration is
/// reached, "interrupted" before (with the message saying where it stands), "diverged" after
/// a failure; the statistics of the window up to gd_runner_time.
GD_API int gd_runner_summary(const gd_runner *r, gd_summary *out, gd_error *err);
/// summary.json's text of the run so far, exactly as gd_run writes it (final newline
/// included), into *json (malloc'd: gd_free it). GD_ENOMEM.
GD_API int gd_runner_summary_json(const gd_runner *r, char **json, gd_error *err);
/// The runner's model and sim (owned by it; the sim is not to be stepped by the caller).
GD_API const gd_model *gd_runner_model(const gd_runner *r);
GD_API const gd_sim *gd_runner_sim(const gd_runner *r);

/* ---- cases on the heap, for callers that cannot size gd_case (Python ctypes) ---- */

/// A case with gd_case_default applied; NULL when out of memory. Free with gd_case_delete.
GD_API gd_case *gd_case_new(void);
/// Nullable: c.
GD_API void gd_case_delete(gd_case *c);
/// A copy of c on the heap; NULL for a NULL c or when out of memory.
GD_API gd_case *gd_case_clone(const gd_case *c);

#ifdef __cplusplus
}
#endif
#endif
