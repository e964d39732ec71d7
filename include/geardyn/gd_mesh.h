/* SPDX-License-Identifier: GPL-3.0-or-later */
/* gd_mesh.h: time-varying mesh stiffness over one mesh period (doc/mesh-stiffness.md §1-3) */
#ifndef GEARDYN_GD_MESH_H_
#define GEARDYN_GD_MESH_H_

#include "gd_case.h"
#include "gd_geometry.h"

#ifdef __cplusplus
extern "C" {
#endif

/// Immutable mesh-stiffness table over one angular mesh period of gear 1, 2 pi / z1.
/// Every stiffness is the transverse-plane value along the line of action (doc/mesh-stiffness.md),
/// with mesh.stiffness_scale applied. Shareable between threads once built.
typedef struct gd_mesh gd_mesh;

enum { GD_MESH_MAX_PAIRS = 8 };

/// Details at one table position (for `geardyn stiffness`).
typedef struct gd_mesh_sample {
  double theta1;        ///< rad, gear-1 angle within the period
  double k;             ///< N/m, total mesh stiffness
  int pairs_in_contact; ///< tooth pairs with at least one loaded slice
  double pair_k[GD_MESH_MAX_PAIRS];  ///< N/m per tooth pair, j = 0..n_pairs-1
  double contact_length;///< m, total contact-line length
  /// Share of the compliance per component, stiffness-weighted over loaded slices:
  /// the stiffness the mesh would have if only that component were compliant (N/m).
  double k_bending, k_shear, k_axial, k_hertz, k_fillet;
} gd_mesh_sample;

/// Build the table for case c (model potential_energy, constant or table). The table file
/// is resolved relative to c->source. Warns through err->warn when the fillet-foundation fit
/// leaves its range. Returns NULL on failure. Free with gd_mesh_free. Nullable: err.
GD_API gd_mesh *gd_mesh_create(const gd_case *c, const gd_geometry *g, gd_error *err);

/// Free a table (NULL is a no-op).
GD_API void gd_mesh_free(gd_mesh *m);

/// k_m at gear-1 angle theta1 (any value; reduced modulo the period), N/m. Thread-safe.
GD_API double gd_mesh_stiffness(const gd_mesh *m, double theta1);

/// Number of table positions per mesh period.
GD_API size_t gd_mesh_positions(const gd_mesh *m);

/// Number of tooth pairs tracked (columns of pair_k).
GD_API int gd_mesh_pairs(const gd_mesh *m);

/// Details at table position i (0 <= i < positions). GD_ERANGE if i is out of range.
GD_API int gd_mesh_sample_at(const gd_mesh *m, size_t i, gd_mesh_sample *out);

/// Minimum, mean and maximum of k_m over the period (N/m).
GD_API void gd_mesh_stats(const gd_mesh *m, double *k_min, double *k_mean, double *k_max);

#ifdef __cplusplus
}
#endif
#endif
