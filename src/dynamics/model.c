/* SPDX-License-Identifier: GPL-3.0-or-later */
/* model.c: the immutable 12-DOF model: mass, supports, mesh vector and loads (doc/theory.md
   §1-4) */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gd_internal.h"
#include "pem.h"

struct gd_model {
  gd_case c;              /* private copy of the case */
  gd_geometry g;          /* derived geometry */
  gd_mesh *mesh;          /* owned mesh-stiffness table */
  gd_model_matrices mat;  /* linear parts, mesh vector, loads */
  double *drive_t, *drive_T; /* owned drive.table (drive.law table), drive_n rows */
  size_t drive_n;
  double drive_mean;      /* N m, the table's time average over its span */
  gd_inputs in;           /* the callbacks of gd_model_create_inputs (its arrays are copied
                             above: the pointers here are NULL) */
  unsigned sources;       /* GD_INPUT_* bits */
};

static const char *const dof_names[GD_NDOF] = {"y1", "z1", "x1", "thy1", "thz1", "thx1",
                                               "y2", "z2", "x2", "thy2", "thz2", "thx2"};

const char *gd_dof_name(int i) {
  if (i < 0 || i >= GD_NDOF) return NULL;
  return dof_names[i];
}

/* fill the supports of gear i (0 or 1) into the diagonal stiffness and damping */
static void fill_support(const gd_support_def *s, int base, double *k, double *c) {
  k[base + 0] = s->k_y;
  k[base + 1] = s->k_z;
  k[base + 2] = s->k_x;
  k[base + 3] = s->k_tilt;
  k[base + 4] = s->k_tilt;
  k[base + 5] = 0.0; /* the rotation is free */
  c[base + 0] = s->c_y;
  c[base + 1] = s->c_z;
  c[base + 2] = s->c_x;
  c[base + 3] = s->c_tilt;
  c[base + 4] = s->c_tilt;
  c[base + 5] = 0.0;
}

void gdi_mesh_vector(const gd_case *c, const gd_geometry *g, double v[GD_NDOF]) {
  /* base helix (consistent) or beta as printed (paper); the hand flips the helix part */
  double psi = c->mesh.position_angle_deg * M_PI / 180.0;
  double beta = c->mesh.projection == GD_PROJECTION_PAPER ? g->helix_angle : g->base_helix_angle;
  double hand = c->pair.helix_hand == GD_HAND_LEFT ? -1.0 : 1.0;
  double sp = sin(psi), cp = cos(psi), cb = cos(beta), sb = hand * sin(beta);
  double rb1 = g->gear[0].base_radius, rb2 = g->gear[1].base_radius;
  double w[GD_NDOF] = {sp * cb,       cp * cb,       -sb, rb1 * sp * sb, rb1 * cp * sb, rb1 * cb,
                       -sp * cb,      -cp * cb,      sb,  rb2 * sp * sb, rb2 * cp * sb, rb2 * cb};
  memcpy(v, w, sizeof w);
}

void gdi_ste_at(const gd_case *c, double theta1, double dtheta1, double *e, double *de) {
  double n = (double)c->mesh.ste_order, er = c->mesh.ste_amplitude;
  *e = c->mesh.ste_mean + er * sin(n * theta1);
  *de = er * n * cos(n * theta1) * dtheta1;
}

/* the linear parts of the model from case and geometry (doc/theory.md §2-3) */
static void build_matrices(gd_model *m) {
  const gd_case *c = &m->c;
  const gd_geometry *g = &m->g;
  gd_model_matrices *o = &m->mat;
  memset(o, 0, sizeof *o);

  /* mass: translations m, tilts I (diametral), rotation J (polar) */
  for (int i = 0; i < 2; i++) {
    const gd_gear_geometry *gg = &g->gear[i];
    int b = 6 * i;
    o->mass[b + 0] = o->mass[b + 1] = o->mass[b + 2] = gg->mass;
    o->mass[b + 3] = o->mass[b + 4] = gg->diametral_inertia;
    o->mass[b + 5] = gg->polar_inertia;
  }
  fill_support(&c->support1, 0, o->stiffness, o->damping);
  fill_support(&c->support2, 6, o->stiffness, o->damping);

  double v[GD_NDOF];
  gdi_mesh_vector(c, g, v);
  memcpy(o->mesh_vector, v, sizeof v);
  double beta = c->mesh.projection == GD_PROJECTION_PAPER ? g->helix_angle : g->base_helix_angle;
  double cb = cos(beta);
  double rb1 = g->gear[0].base_radius, rb2 = g->gear[1].base_radius;

  /* k in the EOM: k_n = k_t / cos^2 beta_b along the tooth normal, or k_t as printed */
  o->mesh_stiffness_normal_factor =
      c->mesh.projection == GD_PROJECTION_PAPER ? 1.0 : 1.0 / (cb * cb);

  /* mesh damping: zeta of the torsional mesh mode; with u = rb1 thx1 + rb2 thx2 the mode is
     m_e u'' + cb^2 c u' + cb^2 k u = 0, so c = 2 zeta sqrt(k m_e) / cb with k the EOM value */
  double k_min = 0.0, k_mean = 0.0, k_max = 0.0;
  gd_mesh_stats(m->mesh, &k_min, &k_mean, &k_max);
  double m_e = 1.0 / (rb1 * rb1 / o->mass[GD_DOF_THX1] + rb2 * rb2 / o->mass[GD_DOF_THX2]);
  double k_eom = o->mesh_stiffness_normal_factor * k_mean;
  o->mesh_damping = 2.0 * c->mesh.damping_ratio * sqrt(k_eom * m_e) / cb;

  /* static mesh force at the mean drive torque (T_m + T_f, or the table's time average), along
     the direction of k */
  double T1_mean = c->drive.law == GD_DRIVE_TABLE ? m->drive_mean
                                                  : c->drive.mean_torque + c->drive.floating_torque;
  o->static_mesh_force = T1_mean / v[GD_DOF_THX1];

  /* load torque at t = 0: given, or the equilibrium with T1(0) referred to base radii */
  if (GD_IS_AUTO(c->load.initial_torque))
    o->load_torque0 = gd_model_drive_torque(m, 0.0) * rb2 / rb1;
  else
    o->load_torque0 = c->load.initial_torque;
  o->half_backlash = 0.5 * c->pair.backlash;
}

/* a step too long for what drives the pair is legal but gives an answer the case does not
   mean: the mesh-stiffness period (z1 teeth per turn of gear 1), the STE period (ste_order per
   turn) and the drive-torque period (2 pi / frequency) each want about 20 steps or more, so
   that Newmark's period error (h^2 w^2 / 12, 0.2 % of the phase per period at 20 steps) and the
   sampling of k_m(t) stay small; the paper's 1e-5 s gives 74 per mesh period */
static void warn_resolution(const gd_model *m, gd_error *err) {
  enum { STEPS_MIN = 20 };
  const gd_case *c = &m->c;
  double w1 = fabs(m->g.gear[0].initial_speed), dt = c->solver.dt;
  struct {
    bool on;
    double period; /* s */
    const char *what;
  } p[3] = {
      {c->mesh.model != GD_MESH_CONSTANT && w1 > 0.0,
       2.0 * M_PI / (w1 * (double)c->gear1.teeth), "mesh period at the initial speed"},
      {c->mesh.ste_amplitude != 0.0 && c->mesh.ste_order > 0 && w1 > 0.0,
       2.0 * M_PI / (w1 * (double)c->mesh.ste_order), "period of the transmission error"},
      {gdi_has_ripple(c) && w1 > 0.0, gdi_ripple_period(c), "drive-torque period"},
  };
  /* a step of exactly 1/20 of a period in decimals gives 20 to within the rounding of the
     period's few operations (a few ulp): it is not "fewer than 20" */
  const double below = (double)STEPS_MIN * (1.0 - 1e-12);
  char where[GD_PATH_MAX + 64];
  for (int k = 0; k < 3; k++)
    if (p[k].on && p[k].period / dt < below)
      gdi_warn(err, "%s: %g s gives %.3g steps per %s (%.4g ms); fewer than %d resolve it poorly",
               gd_case_where(c, "solver.dt", where, sizeof where), dt, p[k].period / dt,
               p[k].what, 1e3 * p[k].period, (int)STEPS_MIN);
}

/* a paper-preset case whose gear geometry is not the paper's but whose masses and inertias
   are still the paper's fixed values: a warning naming both sets of keys */
static void warn_paper_masses(const gd_case *c, gd_error *err) {
  if (c->preset != GD_PRESET_PAPER) return;
  gd_case p;
  gd_case_default(&p);
  struct {
    const char *key;
    double v, paper;
  } geo[] = {{"pair.normal_module", c->pair.normal_module, p.pair.normal_module},
             {"pair.face_width", c->pair.face_width, p.pair.face_width},
             {"pair.helix_angle_deg", c->pair.helix_angle_deg, p.pair.helix_angle_deg},
             {"gear1.teeth", c->gear1.teeth, p.gear1.teeth},
             {"gear2.teeth", c->gear2.teeth, p.gear2.teeth}},
    fix[] = {{"gear1.mass", c->gear1.mass, p.gear1.mass},
             {"gear1.polar_inertia", c->gear1.polar_inertia, p.gear1.polar_inertia},
             {"gear1.diametral_inertia", c->gear1.diametral_inertia, p.gear1.diametral_inertia},
             {"gear2.mass", c->gear2.mass, p.gear2.mass},
             {"gear2.polar_inertia", c->gear2.polar_inertia, p.gear2.polar_inertia},
             {"gear2.diametral_inertia", c->gear2.diametral_inertia, p.gear2.diametral_inertia}};
  char changed[200] = "", kept[200] = "";
  size_t nc = 0, nk = 0, ngeo = 0, nfix = 0;
  for (size_t i = 0; i < sizeof geo / sizeof geo[0]; i++)
    if (geo[i].v != geo[i].paper) {
      nc += (size_t)snprintf(changed + nc, sizeof changed - nc, "%s%s", nc ? ", " : "", geo[i].key);
      ngeo++;
    }
  for (size_t i = 0; i < sizeof fix / sizeof fix[0]; i++)
    if (fix[i].v == fix[i].paper) {
      nk += (size_t)snprintf(kept + nk, sizeof kept - nk, "%s%s", nk ? ", " : "", fix[i].key);
      nfix++;
    }
  if (!nc || !nk) return;
  gdi_warn(err,
           "%s%s%s %s the paper preset's fixed %s although %s %s from the paper's pair; set "
           "%s to auto (derived from the geometry) or start the case file with `preset: plain`",
           c->source, c->source[0] ? ": " : "", kept, nfix > 1 ? "keep" : "keeps",
           nfix > 1 ? "values" : "value", changed, ngeo > 1 ? "differ" : "differs",
           nfix > 1 ? "them" : "it");
}

void gdi_rigid_speeds(const gd_case *c, double w[2]) {
  w[0] = 2 * M_PI * gd_case_speed_hz(c);
  w[1] = -w[0] * (double)c->gear1.teeth / (double)c->gear2.teeth;
}

/* the checks of drive.table's rows in m (drive.law table; of a file, lines its lines read;
   of arrays, n + 1): at least two rows, times strictly increasing; its time average by the
   trapezoids of the linear interpolation */
static int drive_table_check(gd_model *m, const gdi_csv_pairs_spec *sp, size_t lines,
                             gd_error *err) {
  const size_t n = m->drive_n;
  char msg[256];
  if (n < 2) {
    snprintf(msg, sizeof msg, "%zu row%s; at least 2 are needed (t[s],T1[N*m] rows, "
             "interpolated linearly)", n, n == 1 ? "" : "s");
    return gdi_table_fail(err, sp, lines, msg);
  }
  double area = 0.0;
  for (size_t i = 1; i < n; i++) {
    if (!(m->drive_t[i] > m->drive_t[i - 1])) {
      snprintf(msg, sizeof msg, "t = %.9g s %s the row before (t = %.9g s); times must "
               "increase strictly", m->drive_t[i],
               m->drive_t[i] == m->drive_t[i - 1] ? "repeats" : "is before", m->drive_t[i - 1]);
      return gdi_table_fail(err, sp, i + 2, msg);
    }
    area += 0.5 * (m->drive_T[i] + m->drive_T[i - 1]) * (m->drive_t[i] - m->drive_t[i - 1]);
  }
  m->drive_mean = area / (m->drive_t[n - 1] - m->drive_t[0]);
  return GD_OK;
}

/* drive.table from the file it names */
static int drive_table_load(gd_model *m, gd_error *err) {
  const gd_case *c = &m->c;
  char path[2 * GD_PATH_MAX + 2];
  char *buf;
  size_t len, lines;
  int rc = gdi_case_file_read(c, "drive.table", c->drive.table, &buf, &len, path, sizeof path, err);
  if (rc) return rc;
  const gdi_csv_pairs_spec sp = {path, "drive.table", "t[s],T1[N*m]", "t", "T1", 0};
  rc = gdi_csv_pairs_parse(buf, len, &sp, &m->drive_t, &m->drive_T, &m->drive_n, &lines, err);
  free(buf);
  return rc ? rc : drive_table_check(m, &sp, lines, err);
}

/* drive.table from the arrays of in */
static int drive_table_arrays(gd_model *m, const gd_inputs *in, gd_error *err) {
  const gdi_csv_pairs_spec sp = {"drive table (arrays)", "drive.table", "", "t", "T1", 1};
  int rc = gdi_table_arrays(&sp, in->drive_t, in->drive_T1, in->drive_n, &m->drive_t,
                            &m->drive_T, err);
  if (rc) return rc;
  m->drive_n = in->drive_n;
  return drive_table_check(m, &sp, in->drive_n + 1, err);
}

/* the case as model m runs it: arrays make mesh.model and drive.law table, their file keys
   GDI_ARRAYS_NAME; GD_EINVAL for inputs that contradict each other */
static int inputs_apply(gd_case *c, const gd_inputs *in, unsigned *sources, gd_error *err) {
  *sources = 0;
  if (!in) return GD_OK;
  if (in->mesh_n > 0) {
    if (!in->mesh_theta || !in->mesh_k)
      GD_FAIL(err, GD_EINVAL, "gd_inputs: mesh_n = %zu with a NULL mesh_theta or mesh_k "
              "(mesh.table)", in->mesh_n);
    c->mesh.model = GD_MESH_TABLE;
    snprintf(c->mesh.table, sizeof c->mesh.table, "%s", GDI_ARRAYS_NAME);
    *sources |= GD_INPUT_MESH_ARRAYS;
  }
  if (in->drive_n > 0) {
    if (!in->drive_t || !in->drive_T1)
      GD_FAIL(err, GD_EINVAL, "gd_inputs: drive_n = %zu with a NULL drive_t or drive_T1 "
              "(drive.table)", in->drive_n);
    if (in->drive)
      GD_FAIL(err, GD_EINVAL, "gd_inputs: drive arrays (drive.table) and a drive callback both "
              "give T1; give one of them");
    c->drive.law = GD_DRIVE_TABLE;
    snprintf(c->drive.table, sizeof c->drive.table, "%s", GDI_ARRAYS_NAME);
    *sources |= GD_INPUT_DRIVE_ARRAYS;
  }
  if (in->drive) *sources |= GD_INPUT_DRIVE_CALLBACK;
  if (in->load) *sources |= GD_INPUT_LOAD_CALLBACK;
  return GD_OK;
}

gd_model *gd_model_create(const gd_case *c, gd_error *err) {
  return gd_model_create_inputs(c, NULL, err);
}

gd_model *gd_model_create_inputs(const gd_case *c, const gd_inputs *in, gd_error *err) {
  if (!c) {
    gdi_fail(err, GD_EINVAL, "gd_model_create: case is NULL");
    return NULL;
  }
  gd_case cc = *c;
  unsigned sources = 0;
  if (inputs_apply(&cc, in, &sources, err) != GD_OK) return NULL;
  if (gd_case_validate(&cc, err) != GD_OK) return NULL;
  gd_model *m = calloc(1, sizeof *m);
  if (!m) {
    gdi_fail(err, GD_ENOMEM, "gd_model_create: out of memory");
    return NULL;
  }
  m->c = cc;
  m->sources = sources;
  if (in) {
    m->in.drive = in->drive;
    m->in.drive_ctx = in->drive_ctx;
    m->in.load = in->load;
    m->in.load_ctx = in->load_ctx;
  }
  if (gd_geometry_compute(&m->c, &m->g, err) != GD_OK) {
    free(m);
    return NULL;
  }
  if (sources & GD_INPUT_MESH_ARRAYS) {
    const gdi_mesh_opts o = {GDI_MESH_S_NODES, in->mesh_theta, in->mesh_k, in->mesh_n};
    m->mesh = gdi_mesh_create_opts(&m->c, &m->g, &o, err);
  } else {
    m->mesh = gd_mesh_create(&m->c, &m->g, err);
  }
  if (!m->mesh) {
    free(m);
    return NULL;
  }
  if (m->c.drive.law == GD_DRIVE_TABLE &&
      ((sources & GD_INPUT_DRIVE_ARRAYS) ? drive_table_arrays(m, in, err)
                                         : drive_table_load(m, err)) != GD_OK) {
    gd_model_free(m);
    return NULL;
  }
  build_matrices(m);
  if (m->c.load.law == GD_LOAD_PI) {
    const double T0 = m->mat.load_torque0, lo = m->c.load.torque_min;
    const double hi = GD_IS_AUTO(m->c.load.torque_max) ? 2.0 * T0 : m->c.load.torque_max;
    if (!(T0 >= lo && T0 <= hi)) {
      char where[GD_PATH_MAX + 64];
      gdi_fail(err, GD_ERANGE,
               "%s: T2(0) = %g N m must lie within the pi law's limits [load.torque_min, "
               "load.torque_max] = [%g, %g] N m",
               gd_case_where(&m->c, "load.initial_torque", where, sizeof where), T0, lo, hi);
      gd_model_free(m);
      return NULL;
    }
  }

  /* refuse what the integrator cannot run: non-positive inertias (the step is the sim's) */
  for (int i = 0; i < GD_NDOF; i++) {
    if (!(m->mat.mass[i] > 0.0) || !isfinite(m->mat.mass[i])) {
      gdi_fail(err, GD_ERANGE, "model: %s: mass or inertia must be > 0, got %g",
               gd_dof_name(i), m->mat.mass[i]);
      gd_model_free(m);
      return NULL;
    }
  }
  warn_resolution(m, err);
  warn_paper_masses(&m->c, err);
  return m;
}

void gd_model_free(gd_model *m) {
  if (!m) return;
  gd_mesh_free(m->mesh);
  free(m->drive_t);
  free(m->drive_T);
  free(m);
}

unsigned gd_model_input_sources(const gd_model *m) { return m ? m->sources : 0u; }

void gdi_model_callbacks(const gd_model *m, gd_torque_fn *drive, void **drive_ctx,
                         gd_torque_fn *load, void **load_ctx) {
  *drive = m->in.drive;
  *drive_ctx = m->in.drive_ctx;
  *load = m->in.load;
  *load_ctx = m->in.load_ctx;
}

const gd_case *gd_model_case(const gd_model *m) { return m ? &m->c : NULL; }
const gd_geometry *gd_model_geometry(const gd_model *m) { return m ? &m->g : NULL; }
const gd_mesh *gd_model_mesh(const gd_model *m) { return m ? m->mesh : NULL; }

void gd_model_get_matrices(const gd_model *m, gd_model_matrices *out) {
  if (!m || !out) return;
  *out = m->mat;
}

double gd_model_drive_torque(const gd_model *m, double t) {
  const gd_case *c = &m->c;
  if (c->drive.law == GD_DRIVE_TABLE)
    return gdi_table_linear(m->drive_t, m->drive_T, m->drive_n, t, NULL);
  /* eq. (18): T_m + T_f (1 + sin(phi - pi/2)) = T_m + T_f (1 - cos phi), phi = omega t, or
     n theta1 along the rigid rolling for a ripple of order n */
  double w[2];
  gdi_rigid_speeds(c, w);
  double phi = c->drive.ripple_order > 0 ? (double)c->drive.ripple_order * fabs(w[0]) * t
                                         : c->drive.frequency * t;
  return c->drive.mean_torque + c->drive.floating_torque * (1.0 - cos(phi));
}

void gdi_model_drive_table(const gd_model *m, const double **t, const double **T, size_t *n) {
  *t = m->drive_t;
  *T = m->drive_T;
  *n = m->drive_n;
}

double gdi_ripple_period(const gd_case *c) {
  if (!gdi_has_ripple(c)) return (double)GD_NAN;
  if (c->drive.ripple_order > 0)
    return 1.0 / ((double)c->drive.ripple_order * gd_case_speed_hz(c));
  return 2.0 * M_PI / c->drive.frequency;
}

