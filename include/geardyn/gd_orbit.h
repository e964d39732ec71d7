/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_orbit.h: periodic steady states of periodically forced systems: shooting, Floquet
   multipliers and pseudo-arclength continuation, on a generic system interface that the gear
   pair (gd_gear_orbit_*) and textbook systems both implement (doc/theory.md §10) */
#ifndef GEARDYN_GD_ORBIT_H_
#define GEARDYN_GD_ORBIT_H_

#include <stddef.h>

#include "gd_status.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
  GD_ORBIT_MAX_EXTRA = 4, ///< most extra unknowns (and phase conditions) of a system
  GD_ORBIT_MAX_DIM = 64   ///< largest state dimension
};

/// A system whose forcing has period T(lambda) at parameter lambda, seen through its flow
/// map. The periodic orbit is x(0) = x0 with x(N T) = x0 (N = periods). The shooting
/// unknowns are x0 less the n_extra components fixed by phase conditions (fixed[], held at
/// their given values), plus n_extra extra unknowns xe (for example a balancing torque
/// that makes a neutral mean speed determinate): a square system of n equations.
typedef struct gd_periodic_ops {
  int n;                         ///< state dimension, 1..GD_ORBIT_MAX_DIM
  int n_extra;                   ///< extra unknowns, 0..GD_ORBIT_MAX_EXTRA
  int fixed[GD_ORBIT_MAX_EXTRA]; ///< the components of x0 held fixed, one per extra unknown
  int n_trivial;                 ///< multipliers at +1 by a symmetry, reported apart (0..n)
  /// The forcing's period at lambda (> 0); 0 or a gd_status.
  int (*period)(void *ctx, double lambda, double *T, gd_error *err);
  /// The flow from x0 at time t0 to time t1 (0 <= t0 < t1 <= N T, times from the orbit's
  /// start, where the forcing's phase is 0; multiple shooting asks for t0 > 0) at lambda
  /// with the extra unknowns xe (NULL when n_extra = 0): x1[n]; when J is not NULL also the
  /// sensitivity d x1 / d (x0, xe), n rows of n + n_extra columns, row-major. 0 or a
  /// gd_status (GD_ENOCONV, GD_EDIVERGE end a Newton step; the caller shortens its step).
  int (*flow)(void *ctx, double lambda, const double *xe, double t0, double t1,
              const double *x0, double *x1, double *J, gd_error *err);
  /// nullable: for a system discretised on a grid that depends on lambda (a whole number of
  /// steps per period), on = 1 keeps the grid it has at lambda for every flow until the call
  /// with on = 0, so that the flow is smooth in lambda over the solver's difference quotients
  /// and corrector iterations (doc/theory.md §10.4); 0 or a gd_status.
  int (*hold_grid)(void *ctx, int on, double lambda, gd_error *err);
} gd_periodic_ops;

/// Options of the shooting solver (zero-initialised fields take the defaults in brackets).
typedef struct gd_orbit_opts {
  int periods;    ///< N, the orbit's period in forcing periods [1]
  int segments;   ///< multiple-shooting segments per orbit [1: single shooting]
  double tol;     ///< Newton converged at a relative residual below this [1e-10]
  int max_iter;   ///< Newton iterations [20]
  /// nullable: the typical sizes (> 0) of the n states, the n_extra extra unknowns and
  /// lambda, n + n_extra + 1 values, in which the residual's norm and the arclength are
  /// measured (states of very different sizes, such as metres and radians a second, need
  /// them) [all 1]
  const double *scale;
} gd_orbit_opts;

/// One Floquet multiplier.
typedef struct gd_multiplier {
  double re, im, abs;
} gd_multiplier;

/// A periodic orbit found by shooting.
typedef struct gd_orbit {
  double lambda;                        ///< parameter
  double period;                        ///< N T(lambda)
  int n, n_extra;
  double x0[GD_ORBIT_MAX_DIM];          ///< start state (all n components)
  double xe[GD_ORBIT_MAX_EXTRA];        ///< extra unknowns
  /// nontrivial multipliers, largest |mu| first (n - n_trivial of them)
  gd_multiplier multipliers[GD_ORBIT_MAX_DIM];
  int n_multipliers;
  gd_multiplier trivial[GD_ORBIT_MAX_DIM]; ///< the n_trivial nearest +1
  int n_trivial;
  double max_abs_multiplier;            ///< of the nontrivial ones
  int stable;                           ///< all nontrivial |mu| < 1
  double residual;                      ///< |x(NT) - x0| / max(1, |x0|) at the solution
                                        ///< (each component over its scale)
  int iterations;                       ///< Newton iterations taken
} gd_orbit;

/// Shooting from the guess (x0, xe) at lambda: Newton on x(NT) - x0 with the monodromy
/// matrix from ops->flow, then the Floquet multipliers (eigenvalues of the monodromy, LAPACKE
/// dgeev). x0 and xe: the guess (xe NULL when n_extra = 0). GD_ENOCONV when Newton fails.
GD_API int gd_orbit_shoot(const gd_periodic_ops *ops, void *ctx, double lambda,
                          const double *x0, const double *xe, const gd_orbit_opts *opts,
                          gd_orbit *out, gd_error *err);

/// Labels of a branch point.
typedef enum gd_branch_label {
  GD_LABEL_NONE = 0,
  GD_LABEL_FOLD,            ///< a real multiplier through +1: the parameter turns
  GD_LABEL_PERIOD_DOUBLING, ///< a real multiplier through -1
  GD_LABEL_NEIMARK_SACKER,  ///< a complex pair through |mu| = 1
  GD_LABEL_GRAZING          ///< the system's own label (gd_continue_opts.grazing)
} gd_branch_label;

/// Name of a label ("fold", ... ; "" for none).
GD_API const char *gd_branch_label_name(int label);

/// Options of pseudo-arclength continuation (defaults in brackets).
typedef struct gd_continue_opts {
  gd_orbit_opts orbit;  ///< the orbits' shooting (periods, segments, scale) and the corrector
                        ///< (tol, max_iter)
  double from, to;      ///< parameter range, either order; the branch starts at from and ends
                        ///< at the bound it crosses
  double step;          ///< initial arclength step, in the parameter's unit (over its scale)
                        ///< [|to - from|/100]
  double step_min;      ///< least step before the branch ends [step * 1e-4]
  double step_max;      ///< largest step [10 step]
  int max_points;       ///< most points [1000]
  /// the flow's relative accuracy, which sets the central-difference step of dR/dlambda,
  /// cbrt(3 flow_tol) max(|from|, |to|, |to - from|) [1e-12]
  double flow_tol;
  /// nullable: a scalar of the orbit whose sign change along the branch labels a point
  /// GD_LABEL_GRAZING (for the gear pair: the least backlash function over the orbit)
  int (*grazing)(void *ctx, const gd_orbit *o, double *value, gd_error *err);
} gd_continue_opts;

/// Called once per point of the branch (labelled points included) with its arclength from
/// the start; non-zero stops the continuation: the call returns GD_EINTERRUPT when on_point
/// returned GD_EINTERRUPT, GD_ECALLBACK for any other non-zero value.
typedef int (*gd_branch_fn)(void *user, const gd_orbit *o, double arclength, int label);

/// Why a branch ended.
typedef struct gd_continue_result {
  int points;          ///< points passed to on_point
  int folds, period_doublings, neimark_sacker, grazings;
  int status;          ///< GD_OK: the parameter left [from, to] or max_points was reached;
                       ///< GD_ENOCONV: the branch cannot go on (the call still returns GD_OK)
  char reason[256];    ///< where and why it ended, for the branch's status
} gd_continue_result;

/// Pseudo-arclength continuation in lambda from the orbit shot at opts->from with start's
/// x0, xe as the guess (start->lambda is not read; an orbit from gd_orbit_shoot at from is
/// the usual start), with the tangent from the extended Jacobian's null vector, an adaptive
/// step from the corrector's iterations, and labelled points located on the branch. The
/// last point is the orbit at the bound of [from, to] that the branch crosses. A branch that
/// cannot go on (the corrector fails at step_min) returns GD_OK with the points kept,
/// res->status GD_ENOCONV and res->reason saying where; errors of on_point or the system are
/// returned. on_point is nullable.
GD_API int gd_orbit_continue(const gd_periodic_ops *ops, void *ctx, const gd_orbit *start,
                             const gd_continue_opts *opts, gd_branch_fn on_point, void *user,
                             gd_continue_result *res, gd_error *err);


/* ---------------------------------------------------------------- the gear pair */

#include "gd_case.h"
#include "gd_sim.h"

/// The gear pair of a case as a periodic system (doc/theory.md, "The gear pair's flow and its
/// sensitivity"): the state x = (q, v less the rigid-rolling rates), 24 components, thx
/// relative to the rigid rolling at gear 1's speed; the phase condition fixes thx1(0) (the
/// orbit starts at mesh phase 0 at t = 0); the one extra unknown is an offset of the constant
/// load torque (N m) that makes the neutral mean speed determinate; two trivial multipliers
/// (the shift along the orbit and the neutral speed). Its period is the mesh period 1 / (z1
/// f), or 1 / (gcd(z1, mesh.ste_order) f) with an STE amplitude. Opaque.
typedef struct gd_gear_orbit gd_gear_orbit;

/// The gear pair of case c with the parameter param_key (a numeric case key; NULL:
/// drive.initial_speed_hz). Refused (GD_ERANGE, naming the key): load.law relay (no periodic
/// steady state), a drive ripple at a fixed frequency (drive.floating_torque != 0 with
/// drive.frequency > 0), backlash with solver.transitions: halve (the events must be located);
/// GD_EINVAL for a key that is not numeric. Nullable: err.
GD_API gd_gear_orbit *gd_gear_orbit_create(const gd_case *c, const char *param_key,
                                           gd_error *err);
GD_API void gd_gear_orbit_free(gd_gear_orbit *g);

/// The system's operations and the context to pass with them (valid while g lives).
GD_API const gd_periodic_ops *gd_gear_orbit_ops(const gd_gear_orbit *g);
GD_API void *gd_gear_orbit_ctx(gd_gear_orbit *g);

/// The parameter's value in the case (the key's unit).
GD_API double gd_gear_orbit_param(const gd_gear_orbit *g);

/// A starting guess at lambda: the state after a run of settle seconds (rounded up to whole
/// periods; 0: the case's initial state itself) from the case's initial state (rest or
/// static), with the rigid rotation that thx1 has gathered removed (both gears, so p keeps
/// its value) so that thx1(0) = 0 (the phase condition), and xe = 0. x0 has 24 values, xe 1.
GD_API int gd_gear_orbit_guess(gd_gear_orbit *g, double lambda, double settle, double *x0,
                               double *xe, gd_error *err);

/// What one orbit does over its period, with the definitions of summary.json's steady state
/// (README, "Outputs of simulate"), from the states at every step of the orbit's grid.
typedef struct gd_gear_orbit_measures {
  double period;                ///< s, of the orbit (periods forcing periods)
  double mean_speed;            ///< rad/s, gear 1's mean absolute speed
  double dynamic_factor;        ///< max mesh force / static mesh force
  double dte_rms;               ///< m, about its mean
  double h_min, h_max;          ///< m, of the backlash function
  double p_min, p_max;          ///< m, of the mesh displacement
  double contact_loss_fraction; ///< share of the period with |p| <= b
  int impacts_per_period;       ///< contact-loss episodes per orbit period
  int double_sided;             ///< some episode reaches the back side
} gd_gear_orbit_measures;

/// Run the orbit from (x0, xe) at lambda over `periods` forcing periods and call fn (nullable)
/// with the state at t = 0 and at every step end; the measures into *out (nullable). A
/// non-zero return of fn stops it (GD_ECALLBACK). A call without fn on the orbit (lambda,
/// x0, xe, periods) of the last call that gave measures returns those without running it.
GD_API int gd_gear_orbit_sample(gd_gear_orbit *g, double lambda, const double *x0,
                                const double *xe, int periods,
                                int (*fn)(void *user, const gd_state *st), void *user,
                                gd_gear_orbit_measures *out, gd_error *err);

/// The typical sizes of the gear pair's unknowns for gd_orbit_opts.scale (doc/theory.md,
/// "Continuation of the gear pair"): into w the 24 states', the load offset's and lambda's, 26
/// values. A length L, the half backlash or the static mesh deflection if larger, sizes the
/// coordinates (each the displacement that moves the mesh displacement p by L through its
/// mesh-vector component, at least a tenth of its kind's largest) and, times the mesh's
/// angular frequency, their rates; the load offset's is the load torque; lambda's is
/// lambda_scale (> 0, in the key's unit: a range's width weighs a change of lambda over the
/// range as a change of the state by L). Builds the case's model once. Nullable: err.
GD_API int gd_gear_orbit_scale(const gd_case *c, double lambda_scale, double *w,
                               gd_error *err);

/// The grazing function of the gear pair's branch, for gd_continue_opts.grazing with ctx =
/// gd_gear_orbit_ctx(g): (p_min - b)(p_min + b) / b^2 over the orbit (p_min the least mesh
/// displacement, b the half backlash), whose sign changes where drive-side contact is first
/// lost or regained along the branch (p_min = b) and where the back flank is first reached or
/// left (p_min = -b). One run of the orbit (gd_gear_orbit_sample). Without backlash it is 1.
GD_API int gd_gear_orbit_grazing(void *ctx, const gd_orbit *o, double *value, gd_error *err);

#ifdef __cplusplus
}
#endif
#endif
