/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_json.h: the results of the commands as the JSON text the program prints or writes, and
   the analysis of a run held in memory (doc/api.md, "Results as JSON text") */
#ifndef GEARDYN_GD_JSON_H_
#define GEARDYN_GD_JSON_H_

#include <signal.h>

#include "gd_analysis.h"
#include "gd_case.h"
#include "gd_io.h"
#include "gd_mesh.h"
#include "gd_orbit.h"
#include "gd_sim.h"
#include "gd_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/// Free what the library allocated for the caller (the texts below); NULL is fine.
GD_API void gd_free(void *p);

/* Each text is malloc'd (gd_free it) and holds exactly the bytes that the program prints or
 * writes, its trailing newline included: the same keys, the same numbers to the bit (17
 * significant digits where 15 do not give the double back; non-finite values as null).
 * On failure *json is NULL and err says why. */

/// `geardyn geometry --json`: every derived quantity of the pair and of both gears.
GD_API int gd_geometry_json(const gd_case *c, char **json, gd_error *err);

/// `geardyn stiffness --json`: the mesh stiffness's summary, ISO 6336-1's method B, the
/// contact-line length and the components' means (computes the geometry and the mesh).
GD_API int gd_stiffness_json(const gd_case *c, char **json, gd_error *err);

/// gd_stiffness_json of a mesh already made from c (gd_mesh_create(c, geometry of c)).
GD_API int gd_stiffness_json_mesh(const gd_case *c, const gd_mesh *m, char **json,
                                  gd_error *err);

/// `geardyn modes --json`: the undamped modes, their dominant DOFs, the damped eigenvalues,
/// the mesh mode and the speeds at which harmonics 1, 2, 3 of the mesh frequency meet it.
GD_API int gd_modes_json(const gd_case *c, char **json, gd_error *err);

/// What gd_case_write_json writes.
GD_API int gd_case_json(const gd_case *c, char **json, gd_error *err);

/// What gd_analysis_write_json writes (OUTDIR/analysis.json, `geardyn analyze --json`).
GD_API int gd_analysis_json(const gd_analysis *a, char **json, gd_error *err);

/// The analysis that gd_analyze makes of an OUTDIR, of a run held in memory: the case c that
/// was run, its time series ts and its Poincaré samples pc (the columns of gd_io.h, as
/// timeseries.h5 and poincare.csv hold them), and the run's status as summary.json names it
/// ("complete", "interrupted", "diverged"; NULL or "": unknown, analysed as a run that did
/// not finish). ts needs the columns t, p, thx1, T1, mesh_force, dthx1 and the observable;
/// pc needs t and the observable (other columns may be NULL). The Lyapunov re-run (when
/// opts asks for it) needs the case only. opts->write_json is not read (there is no
/// OUTDIR): gd_analysis_json gives the text. Nullable: opts (defaults), err.
GD_API int gd_analyze_series(const gd_case *c, const gd_series *ts, const gd_series *pc,
                             const char *run_status, const gd_analyze_opts *opts,
                             gd_analysis *out, gd_error *err);

/* ------------------------------------------------ periodic orbits (`geardyn orbit`) */

/// Options of gd_orbit_case (gd_orbit_case_opts_default; zero fields take the defaults in
/// brackets).
typedef struct gd_orbit_case_opts {
  int periods;                        ///< the orbit's period in forcing periods, 1..1000 [1]
  const volatile sig_atomic_t *stop;  ///< nullable: non-zero before the shooting or before
                                      ///< the orbit is sampled ends the call, GD_EINTERRUPT
  /// nullable: the state at t = 0 and at every step end over the orbit's period (the rows
  /// of orbit.csv); non-zero stops the sampling (the measures fail with GD_ECALLBACK)
  int (*sample)(void *ctx, const gd_state *s);
  void *sample_ctx;
} gd_orbit_case_opts;

/// Default options: periods 1, no stop flag, no sample callback.
GD_API void gd_orbit_case_opts_default(gd_orbit_case_opts *o);

/// What `geardyn orbit` finds.
typedef struct gd_orbit_case_result {
  gd_orbit orbit;                   ///< the orbit by shooting, its multipliers
  gd_gear_orbit_measures measures;  ///< what it does over its period (when measured)
  int converged;                    ///< the shooting converged
  int measured;                     ///< measures hold the orbit's
  char status[32];                  ///< "converged", "measures failed" or "no convergence"
} gd_orbit_case_result;

/// The periodic steady state of case c as `geardyn orbit` finds it (doc/theory.md §10): the
/// first guess after a settling run, shooting, the Floquet multipliers, then the measures of
/// the orbit over its period. res (nullable) and json (nullable: the text of orbit.json and
/// of `geardyn orbit --json`) are filled once the shooting ran, also when it failed (status
/// says so); a case without a periodic steady state is refused (GD_ERANGE naming the key),
/// json NULL. Returns the first failure: the refusal, the shooting's GD_ENOCONV, the
/// measures' failure, GD_EINTERRUPT. Nullable: opts (defaults), res, json, err.
GD_API int gd_orbit_case(const gd_case *c, const gd_orbit_case_opts *opts,
                         gd_orbit_case_result *res, char **json, gd_error *err);

/// gd_orbit_case giving the text only.
GD_API int gd_orbit_case_json(const gd_case *c, const gd_orbit_case_opts *opts, char **json,
                              gd_error *err);

/* --------------------------------------- branches of orbits (`geardyn continue`) */

/// One point of a branch, as it comes.
typedef struct gd_continue_case_point {
  int index;                                ///< 1, 2, ...
  double param, arclength;                  ///< the key's value; arclength from the start
  const gd_orbit *orbit;                    ///< the orbit there (multipliers, iterations)
  const gd_gear_orbit_measures *measures;   ///< what it does over its period
  int label;                                ///< a gd_branch_label
  const char *label_name;                   ///< "fold", ..., "" for none
  const char *csv_row;                      ///< its row of branch.csv, newline included
} gd_continue_case_point;

/// Options of gd_continue_case (gd_continue_case_opts_default; zero fields take the
/// defaults in brackets).
typedef struct gd_continue_case_opts {
  double step;        ///< the first step, in the key's unit, (0, |to - from|] [|to - from| / 100]
  int max_points;     ///< most points, 2..1000000 [1000]
  int periods;        ///< the orbits' period in forcing periods, 1..1000 [1]
  /// nullable: non-zero before a point ends the branch, status "interrupted" (the call
  /// returns GD_EINTERRUPT with the texts of what it has)
  const volatile sig_atomic_t *stop;
  /// nullable: called once the first orbit is found, before any point (e.g. to create the
  /// outputs); a non-zero gd_status ends the call with it, before any text
  int (*start)(void *ctx, gd_error *err);
  /// nullable: each point as it comes; a non-zero gd_status ends the branch, status
  /// "failed" with err's message as the reason (GD_EINTERRUPT: "interrupted")
  int (*point)(void *ctx, const gd_continue_case_point *p, gd_error *err);
  void *ctx;          ///< of start and point
} gd_continue_case_opts;

/// Default options: step 0 (|to - from| / 100), max_points 1000, periods 1, no callbacks.
GD_API void gd_continue_case_opts_default(gd_continue_case_opts *o);

/// How a branch ended (what branch.json says of it).
typedef struct gd_continue_case_result {
  int points, stable_points;
  int folds, period_doublings, neimark_sacker, grazings;
  long long newton_iterations;        ///< the corrector's, over the points
  long long flows, flows_with_sensitivity;
  double wall_time;                   ///< s
  /// complete (the bound reached), max_points, stopped (the corrector failed at the least
  /// step), interrupted, failed
  char status[16];
  char reason[600];                   ///< where and why it ended
} gd_continue_case_result;

/// The arguments of gd_continue_case checked as it checks them, before any work: key a
/// numeric case key, from and to finite and different and each a valid value of key in c,
/// the options in their ranges, the gear pair at from with a periodic steady state
/// (gd_gear_orbit_create's refusal naming the key). Nullable: opts (defaults), err.
GD_API int gd_continue_case_check(const gd_case *c, const char *key, double from, double to,
                                  const gd_continue_case_opts *opts, gd_error *err);

/// The branch of periodic orbits of case c through key from `from` to `to`, as `geardyn
/// continue` follows it (doc/theory.md §10): the first orbit as gd_orbit_case finds it at
/// from, then pseudo-arclength continuation with folds, period doublings, Neimark-Sacker and
/// grazing points labelled. Once the first orbit is found, branch_json (branch.json's
/// text) and branch_csv (branch.csv's: its header and a row per point) are filled however
/// the branch ends, res (nullable) says how; before that (a refusal, no first orbit) they
/// are NULL. Returns GD_OK for a branch that is complete, reached max_points or stopped;
/// GD_EINTERRUPT when interrupted; the failure otherwise. Nullable: opts (defaults), res,
/// branch_json, branch_csv, err.
GD_API int gd_continue_case(const gd_case *c, const char *key, double from, double to,
                            const gd_continue_case_opts *opts, gd_continue_case_result *res,
                            char **branch_json, char **branch_csv, gd_error *err);

#ifdef __cplusplus
}
#endif
#endif
