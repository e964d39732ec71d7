/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_model.h: the immutable 12-DOF model: geometry, mesh table, matrices, modes (doc/theory.md §3-4) */
#ifndef GEARDYN_GD_MODEL_H_
#define GEARDYN_GD_MODEL_H_

#include <stdbool.h>
#include <stddef.h>

#include "gd_case.h"
#include "gd_geometry.h"
#include "gd_mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { GD_NDOF = 12 };

/// DOF order of q (doc/theory.md §2). thx1, thx2 are relative to the initial rigid rolling.
typedef enum gd_dof {
  GD_DOF_Y1, GD_DOF_Z1, GD_DOF_X1, GD_DOF_THY1, GD_DOF_THZ1, GD_DOF_THX1,
  GD_DOF_Y2, GD_DOF_Z2, GD_DOF_X2, GD_DOF_THY2, GD_DOF_THZ2, GD_DOF_THX2
} gd_dof;

/// Name of DOF i ("y1" ... "thx2"); NULL if out of range.
GD_API const char *gd_dof_name(int i);

/// Immutable model: geometry, mesh table, mass, supports, mesh vector, loads. Shareable.
typedef struct gd_model gd_model;

/// Build the model of case c (geometry, mesh table, matrices). Copies what it needs from c.
/// Returns NULL on failure. Nullable: err.
GD_API gd_model *gd_model_create(const gd_case *c, gd_error *err);

struct gd_state; /* gd_sim.h */

#ifndef GD_INPUTS_DEFINED
#define GD_INPUTS_DEFINED
/// A torque (N m) at time t (s) and state s, for gd_inputs: called once per sub-step with the
/// state predicted at the sub-step's midpoint and held over it (the smooth laws' treatment,
/// doc/theory.md §6.2; doc/api.md "Tables and torques from arrays or callbacks"). It must be
/// a deterministic function of its arguments. A non-finite return stops the step with
/// GD_ECALLBACK.
typedef double (*gd_torque_fn)(void *ctx, double t, const struct gd_state *s);

/// What a model takes from the caller instead of the case's files and laws (all optional;
/// a zeroed struct is none of them). Arrays are copied at creation; callbacks and their
/// contexts must outlive the model and every sim of it.
typedef struct gd_inputs {
  /// mesh.table's columns theta1[rad], k[N/m]; mesh_n = 0: none
  const double *mesh_theta, *mesh_k; size_t mesh_n;
  /// drive.table's columns t[s], T1[N m]; drive_n = 0: none
  const double *drive_t, *drive_T1;  size_t drive_n;
  gd_torque_fn drive; void *drive_ctx;               ///< T1 from a callback (nullable)
  gd_torque_fn load;  void *load_ctx;                ///< T2 from a callback (nullable)
} gd_inputs;
#endif

/// gd_model_create with inputs in (nullable: gd_model_create itself). Mesh arrays act as
/// mesh.model: table with that table, drive arrays as drive.law: table (the model's case
/// then says so, with the file key "(arrays)"); the drive callback replaces the drive law,
/// the load callback the load law. GD_EINVAL for inconsistent inputs (a NULL array, arrays
/// and a callback for T1), and the table readers' refusals for bad tables, naming
/// "mesh table (arrays), row i" or "drive table (arrays), row i" (i 0-based) and the key.
GD_API gd_model *gd_model_create_inputs(const gd_case *c, const gd_inputs *in, gd_error *err);

/// The inputs that model m took from gd_inputs: a sum of these bits (0: all from its case).
enum {
  GD_INPUT_MESH_ARRAYS = 1,
  GD_INPUT_DRIVE_ARRAYS = 2,
  GD_INPUT_DRIVE_CALLBACK = 4,
  GD_INPUT_LOAD_CALLBACK = 8
};
GD_API unsigned gd_model_input_sources(const gd_model *m);
GD_API void gd_model_free(gd_model *m);
GD_API const gd_case *gd_model_case(const gd_model *m);
GD_API const gd_geometry *gd_model_geometry(const gd_model *m);
GD_API const gd_mesh *gd_model_mesh(const gd_model *m);

/// Linear parts of the model, for modal analysis and tests (all 12-vectors, DOF order).
typedef struct gd_model_matrices {
  double mass[GD_NDOF];         ///< diagonal of M (kg, kg m^2)
  double stiffness[GD_NDOF];    ///< diagonal of K_s
  double damping[GD_NDOF];      ///< diagonal of C_s
  double mesh_vector[GD_NDOF];  ///< V: p = V.q - e
  double mesh_stiffness_normal_factor;  ///< k used in the EOM = factor * k_t
  double mesh_damping;          ///< c_m, N s/m (along the same direction as k)
  double static_mesh_force;     ///< N, the static mesh force at the mean drive torque
  double load_torque0;          ///< N m, T2(0)
  double half_backlash;         ///< m, b
} gd_model_matrices;
GD_API void gd_model_get_matrices(const gd_model *m, gd_model_matrices *out);

/// Drive torque T1(t) of eq. (18) or of the drive table, N m. With a drive callback: the
/// case's own law, which still sets the model's reference values (static mesh force, T2(0)).
GD_API double gd_model_drive_torque(const gd_model *m, double t);

/// One natural mode of the undamped, non-gyroscopic system at mean k_m.
typedef struct gd_mode {
  double omega;                 ///< rad/s (0 for the free rotation)
  double frequency_hz;          ///< Hz
  double shape[GD_NDOF];        ///< mass-normalised mode shape
  double energy_share[GD_NDOF]; ///< kinetic-energy share per DOF (sums to 1)
  double damped_real;           ///< 1/s, real part of the damped gyroscopic eigenvalue (nearest)
  double damped_imag;           ///< rad/s, its imaginary part
  double mesh_strain_share;     ///< share of the strain energy phi^T K phi in the mesh spring,
                                ///< k (V.phi)^2 / phi^T K phi, in [0, 1] (0 for the free rotation)
} gd_mode;

/// All 12 modes, sorted by omega. Generalised symmetric eigenproblem (LAPACKE dsygv).
GD_API int gd_model_modes(const gd_model *m, gd_mode modes[GD_NDOF], gd_error *err);

/// The mesh mode of modes (from gd_model_modes): the index (0-based, in their order) of the
/// mode with the largest mesh_strain_share, the first of equal ones; -1 if modes is NULL.
GD_API int gd_modes_mesh_mode(const gd_mode modes[GD_NDOF]);

#ifdef __cplusplus
}
#endif
#endif
