/* SPDX-License-Identifier: GPL-3.0-or-later */
/* pem.h: potential-energy compliances of one spur tooth (or transverse slice), internal */
#ifndef GEARDYN_SRC_PEM_H_
#define GEARDYN_SRC_PEM_H_

#include <stdbool.h>

#include "gd_internal.h"

/* Inputs of one tooth, all explicit so that the module can be used (and tested) without a
   case or a geometry. Lengths in m, angles in rad. A helical gear is handled through its
   transverse section (doc/mesh-stiffness.md §1): z, m_t = m_n / cos(beta), alpha_t; heights
   from m_n. */
typedef struct gdi_pem_tooth_def {
  int teeth;               /* z */
  double normal_module;    /* m_n, m */
  double pressure_angle;   /* alpha_n of the generating rack, rad */
  double helix_angle;      /* beta at the reference circle, rad (0 = spur) */
  double profile_shift;    /* x (-) */
  double rack_addendum;    /* hf*: addendum of the generating rack = the gear's dedendum (-) */
  double rack_tip_radius;  /* rho_f* = rack tip radius / m_n (-) */
  double bore_radius;      /* r_int, m (fillet foundation only) */
  double youngs_modulus;   /* E, Pa */
  double poisson_ratio;    /* nu (-) */
  gd_root_model root_model;
  bool fillet_foundation;  /* add the Sainsot et al. (2004) term */
  int quadrature_points;   /* Gauss-Legendre points per integral segment */
} gdi_pem_tooth_def;

enum { GDI_PEM_MAX_QUAD = 256 };

/* Derived data of one tooth (plain data: read-only after gdi_pem_tooth_init, shareable). */
typedef struct gdi_pem_tooth {
  gdi_pem_tooth_def def;
  double mt, alpha_t;      /* transverse module (m) and pressure angle (rad) */
  double r, rb, rf;        /* reference, base and root radius, m */
  double alpha2;           /* half tooth angle at the base circle, rad (doc/mesh-stiffness.md §1) */
  double E, G;             /* Pa */
  /* rack-generated fillet (Ma et al. 2014, any rack tip radius: doc/mesh-stiffness.md §1) */
  double rho;              /* rack tip radius, m */
  double fa;               /* height of the rolling point above the tip-radius centre, m */
  double fb;               /* distance of the tip-radius centre from the tooth axis along the
                              rolling line at the centred position, m */
  double rc;               /* form radius: start of the involute, m */
  double tau_c;            /* involute parameter at the form radius, rad */
  bool undercut;           /* the rack's straight flank reaches below the base circle */
  /* the lowest involute parameter a contact may have (form circle, base circle or root) */
  double tau_min;
  /* simple model */
  double alpha3;           /* involute cut off at the root circle (r_f > r_b), rad */
  double rect_length;      /* d_r of the rectangle below the base circle (r_f < r_b), m */
  double rect_half;        /* h_r, m */
  /* fillet moments about y = r_f (ma2014): int (y - r_f)^k / x^3 dy, k = 0..2, int dy / x */
  double fillet_m3[3];
  double fillet_m1;
  double y_root;           /* height of the clamped end on the tooth axis, m */
  /* Sainsot fillet foundation */
  double theta_f;          /* half angle of the tooth at the root circle, rad */
  double s_f;              /* root thickness 2 r_f theta_f, m */
  double h_fi;             /* r_f / r_int */
  double sainsot[4];       /* L*, M*, P*, Q* */
  unsigned sainsot_out;    /* bit i set: coefficient i outside the range of the fit */
  /* Gauss-Legendre nodes and weights on [-1, 1] (from gsl_integration_glfixed_table) */
  int nq;
  double gl_x[GDI_PEM_MAX_QUAD], gl_w[GDI_PEM_MAX_QUAD];
} gdi_pem_tooth;

/* Per-unit-width compliances of one tooth at one load position, m^2/N (= L / k). */
typedef struct gdi_pem_compliance {
  double bending, shear, axial, fillet;
} gdi_pem_compliance;

/* Validate def and derive t. GD_ERANGE (bad input: name in the message is the def field) or
   GD_EGEOMETRY (rack tip radius too large, undercut with root model ma2014). Nullable: err. */
int gdi_pem_tooth_init(gdi_pem_tooth *t, const gdi_pem_tooth_def *def, gd_error *err);

/* Compliances at load angle alpha1 (the roll angle of the contact minus alpha2,
   doc/mesh-stiffness.md §1).
   GD_EGEOMETRY if alpha1 < t->tau_min (contact below the active profile). */
int gdi_pem_tooth_compliance(const gdi_pem_tooth *t, double alpha1, gdi_pem_compliance *out);

/* Hertzian contact stiffness per unit width, k_h / L = pi E / (4 (1 - nu^2)), N/m^2. */
double gdi_pem_hertz(double youngs_modulus, double poisson_ratio);

/* Point of the rack-generated fillet at normal angle gamma in [alpha_t, pi/2]: half thickness
   x, height y on the tooth axis, and their derivatives with respect to gamma. */
void gdi_pem_fillet_point(const gdi_pem_tooth *t, double gamma, double *x, double *y,
                          double *dx, double *dy);

/* Point of the involute at parameter tau (= alpha1 of a contact there): x, y, dy/dtau. */
void gdi_pem_involute_point(const gdi_pem_tooth *t, double tau, double *x, double *y,
                            double *dy);

/* Names of the Sainsot coefficients and the ranges of their fit (doc/mesh-stiffness.md §1). */
extern const char *const gdi_pem_sainsot_name[4];
extern const double gdi_pem_sainsot_range[4][2];

/* ---- internals of mesh.c shared with the tests, the benchmark and the fuzz target ---- */

/* How gd_mesh_create builds a potential-energy table. */
typedef struct gdi_mesh_opts {
  int s_nodes;  /* nodes of the k'(s) spline along the path of contact; 0 = evaluate every
                   slice directly (slow reference path) */
  /* model table from these arrays instead of the file mesh.table (table_n = 0: the file) */
  const double *table_theta, *table_k;
  size_t table_n;
} gdi_mesh_opts;

/* Default s_nodes of gd_mesh_create (doc/mesh-stiffness.md, "tabulation"). */
enum { GDI_MESH_S_NODES = 1024 };

/* gd_mesh_create with explicit options (NULL = defaults). */
gd_mesh *gdi_mesh_create_opts(const gd_case *c, const gd_geometry *g, const gdi_mesh_opts *o,
                              gd_error *err);

/* Parse a mesh table held in memory (text of len bytes, need not be NUL-terminated; name is
   used in messages) over one period (rad). On success *theta and *k are malloc'ed arrays of
   *n values (caller frees). GD_EFORMAT with "NAME:LINE: mesh.table: ..." otherwise. */
int gdi_mesh_table_parse(const char *text, size_t len, const char *name, double period,
                         double **theta, double **k, size_t *n, gd_error *err);

/* the same table from arrays of n rows (copied into *theta, *k, malloc'ed): the same checks,
   GD_EINVAL with "mesh table (arrays), row i: mesh.table: ..." (i 0-based) */
int gdi_mesh_table_arrays(const double *theta, const double *k, size_t n, double period,
                          double **theta_out, double **k_out, gd_error *err);

/* Per-unit-width pair stiffness k'(s) (N/m^2) of the case's teeth at LOA coordinate s,
   computed directly; components (per unit width compliances, both teeth) when nonnull. */
int gdi_mesh_pair_unit(const gdi_pem_tooth *t1, const gdi_pem_tooth *t2, double n1n2,
                       double s, double *kunit, gdi_pem_compliance *sum);

/* Tooth definitions of the two gears of case c (transverse slices, doc/mesh-stiffness.md §1). */
void gdi_mesh_tooth_defs(const gd_case *c, gdi_pem_tooth_def *d1, gdi_pem_tooth_def *d2);

#endif
