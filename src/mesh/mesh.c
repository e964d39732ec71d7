/* SPDX-License-Identifier: GPL-3.0-or-later */
/* mesh.c: the mesh-stiffness table over one mesh period: slicing PEM, constant, CSV table */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>
#include <gsl/gsl_spline.h>

#include "gd_internal.h"
#include "pem.h"

struct gd_mesh {
  gd_mesh_model model;
  size_t n;           /* positions per period */
  double period;      /* rad of gear 1, 2 pi / z1 */
  double step;        /* period / n */
  int cubic;          /* 1: periodic cubic spline, 0: linear (spur k_m jumps) */
  double *k;          /* n + 1 node values, k[n] = k[0] */
  double *k2;         /* n + 1 second derivatives of the periodic spline (cubic only) */
  int pairs;          /* tooth pairs tracked */
  gd_mesh_sample *sample; /* n */
  double k_min, k_mean, k_max;
};

/* ------------------------------------------------------------------ tooth inputs */

void gdi_mesh_tooth_defs(const gd_case *c, gdi_pem_tooth_def *d1, gdi_pem_tooth_def *d2) {
  const gd_gear_def *gd[2] = {&c->gear1, &c->gear2};
  gdi_pem_tooth_def *d[2] = {d1, d2};
  for (int i = 0; i < 2; i++) {
    gdi_pem_tooth_def t = {
        .teeth = gd[i]->teeth,
        .normal_module = c->pair.normal_module,
        .pressure_angle = c->pair.normal_pressure_angle_deg * M_PI / 180.0,
        .helix_angle = c->pair.helix_angle_deg * M_PI / 180.0,
        .profile_shift = gd[i]->profile_shift,
        .rack_addendum = gd[i]->dedendum_coef,
        .rack_tip_radius = gd[i]->tip_radius_coef,
        .bore_radius = gdi_gear_bore_radius(c, i),
        .youngs_modulus = c->material.youngs_modulus,
        .poisson_ratio = c->material.poisson_ratio,
        .root_model = c->mesh.root_model,
        .fillet_foundation = c->mesh.fillet_foundation,
        .quadrature_points = c->mesh.quadrature_points};
    *d[i] = t;
  }
}

int gdi_mesh_pair_unit(const gdi_pem_tooth *t1, const gdi_pem_tooth *t2, double n1n2,
                       double s, double *kunit, gdi_pem_compliance *sum) {
  /* load angles of the two teeth at LOA coordinate s (doc/mesh-stiffness.md §1) */
  gdi_pem_compliance c1, c2;
  int rc = gdi_pem_tooth_compliance(t1, s / t1->rb - t1->alpha2, &c1);
  if (rc) return rc;
  rc = gdi_pem_tooth_compliance(t2, (n1n2 - s) / t2->rb - t2->alpha2, &c2);
  if (rc) return rc;
  gdi_pem_compliance c = {c1.bending + c2.bending, c1.shear + c2.shear, c1.axial + c2.axial,
                          c1.fillet + c2.fillet};
  /* Hertz and both teeth in series (doc/mesh-stiffness.md §1, "Combination") */
  double total = 1.0 / gdi_pem_hertz(t1->E, t1->def.poisson_ratio) + c.bending + c.shear +
                 c.axial + c.fillet;
  *kunit = 1.0 / total;
  if (sum) *sum = c;
  return GD_OK;
}

/* ------------------------------------------------------------------ splines */

/* second derivatives of GSL's spline at its nodes: with the node values they define the
   cubic on every interval, evaluated below in O(1) on a uniform grid (no search) */
static int spline_second(const gsl_interp_type *type, const double *x, const double *y,
                         size_t n, double *y2) {
  gsl_spline *sp = gsl_spline_alloc(type, n);
  gsl_interp_accel *acc = gsl_interp_accel_alloc();
  int rc = (!sp || !acc) ? GD_ENOMEM : GD_OK;
  if (!rc && gsl_spline_init(sp, x, y, n) != GSL_SUCCESS) rc = GD_EINVAL;
  for (size_t i = 0; !rc && i < n; i++) y2[i] = gsl_spline_eval_deriv2(sp, x[i], acc);
  gsl_spline_free(sp);
  gsl_interp_accel_free(acc);
  return rc;
}

/* cubic spline on a uniform grid from node values y and second derivatives y2: u is the
   position in units of the step h (0 <= u <= n - 1) */
static inline double spline_eval(const double *y, const double *y2, double h, size_t nmax,
                                 double u) {
  size_t i = (size_t)u;
  if (i >= nmax) i = nmax - 1;
  double b = u - (double)i, a = 1.0 - b;
  return a * y[i] + b * y[i + 1] +
         ((a * a * a - a) * y2[i] + (b * b * b - b) * y2[i + 1]) * (h * h) / 6.0;
}

/* ------------------------------------------------------------------ slicing */

/* per-unit-width quantities along the path of contact, tabulated or direct */
typedef struct path_fn {
  const gdi_pem_tooth *t1, *t2;
  double n1n2, s_a, s_e, kh;
  size_t m;                /* nodes; 0 = direct evaluation */
  double h;                /* node spacing */
  double *y[5], *y2[5];    /* k', c_b, c_s, c_a, c_f and their second derivatives */
} path_fn;

static int path_eval(const path_fn *p, double s, double out[5]) {
  if (p->m == 0) {
    gdi_pem_compliance c;
    int rc = gdi_mesh_pair_unit(p->t1, p->t2, p->n1n2, s, &out[0], &c);
    out[1] = c.bending, out[2] = c.shear, out[3] = c.axial, out[4] = c.fillet;
    return rc;
  }
  double u = (s - p->s_a) / p->h;
  if (u < 0) u = 0;
  if (u > (double)(p->m - 1)) u = (double)(p->m - 1);
  for (int q = 0; q < 5; q++) out[q] = spline_eval(p->y[q], p->y2[q], p->h, p->m - 1, u);
  return GD_OK;
}

static void path_free(path_fn *p) {
  for (int q = 0; q < 5; q++) {
    free(p->y[q]);
    free(p->y2[q]);
  }
}

/* tabulate k'(s) and the component compliances on m uniform nodes of [s_A, s_E] */
static int path_build(path_fn *p, size_t m, gd_error *err) {
  p->m = m;
  if (m == 0) return GD_OK;
  p->h = (p->s_e - p->s_a) / (double)(m - 1);
  double *x = malloc(m * sizeof *x);
  for (int q = 0; q < 5; q++) {
    p->y[q] = malloc(m * sizeof(double));
    p->y2[q] = malloc(m * sizeof(double));
    if (!p->y[q] || !p->y2[q]) x = (free(x), NULL);
  }
  if (!x) GD_FAIL(err, GD_ENOMEM, "mesh: no memory for the stiffness table");
  for (size_t i = 0; i < m; i++) {
    x[i] = i + 1 == m ? p->s_e : p->s_a + p->h * (double)i;
    gdi_pem_compliance c;
    double k;
    int rc = gdi_mesh_pair_unit(p->t1, p->t2, p->n1n2, x[i], &k, &c);
    if (rc) {
      /* the message needs the position: read it before x is freed */
      double s = x[i];
      free(x);
      GD_FAIL(err, GD_EGEOMETRY,
              "the path of contact at s = %g m reaches below the active flank (form circle) "
              "of a tooth: tip interference", s);
    }
    p->y[0][i] = k, p->y[1][i] = c.bending, p->y[2][i] = c.shear, p->y[3][i] = c.axial,
    p->y[4][i] = c.fillet;
  }
  /* natural cubic splines (GSL); the wrong end condition costs O(h^2) only within a few
     nodes of s_A and s_E (measured in test_mesh against the direct path) */
  int rc = GD_OK;
  gdi_gsl_errors_off();
  for (int q = 0; q < 5 && !rc; q++) rc = spline_second(gsl_interp_cspline, x, p->y[q], m, p->y2[q]);
  free(x);
  if (rc) GD_FAIL(err, rc, "mesh: spline of the stiffness table failed");
  return GD_OK;
}

/* geometry of the slicing (doc/mesh-stiffness.md §2) */
typedef struct slicing {
  int n;          /* slices */
  double dy;      /* slice width, m */
  double tb;      /* tan(beta_b) */
  double cb;      /* cos(beta_b) */
  double s_a, s_e, pbt, rb1;
  int pairs;
} slicing;

/* loaded slices of pair j at base coordinate base = s_0 + j p_bt: s_i = base - y_i tan(beta_b)
   in [s_A, s_E], y_i = (i + 1/2) dy; returns the count and the first index */
static int loaded_range(const slicing *sl, double base, int *first) {
  if (sl->tb == 0) {
    *first = 0;
    return (base >= sl->s_a && base <= sl->s_e) ? sl->n : 0;
  }
  double w = sl->dy * sl->tb;
  long lo = (long)ceil((base - sl->s_e) / w - 0.5), hi = (long)floor((base - sl->s_a) / w - 0.5);
  if (lo < 0) lo = 0;
  if (hi > sl->n - 1) hi = sl->n - 1;
  /* settle rounding at the edges with the exact test */
  while (lo <= hi && base - ((double)lo + 0.5) * w > sl->s_e) lo++;
  while (lo > 0 && base - ((double)lo - 0.5) * w <= sl->s_e) lo--;
  while (hi >= lo && base - ((double)hi + 0.5) * w < sl->s_a) hi--;
  while (hi < sl->n - 1 && base - ((double)hi + 1.5) * w >= sl->s_a) hi++;
  *first = (int)lo;
  return hi >= lo ? (int)(hi - lo + 1) : 0;
}

/* fill the samples at theta_p = p step: contact geometry always, stiffness when pf != NULL */
static int slice_positions(gd_mesh *m, const slicing *sl, const path_fn *pf, double scale) {
  for (size_t p = 0; p < m->n; p++) {
    gd_mesh_sample *sm = &m->sample[p];
    memset(sm, 0, sizeof *sm);
    sm->theta1 = m->step * (double)p;
    double s0 = sl->s_a + sl->rb1 * sm->theta1;
    double cb = 0, cs = 0, ca = 0, cf = 0, k = 0;
    int loaded = 0;
    for (int j = 0; j < sl->pairs; j++) {
      int first, cnt = loaded_range(sl, s0 + sl->pbt * j, &first);
      if (cnt == 0) continue;
      sm->pairs_in_contact++;
      loaded += cnt;
      if (!pf) continue;
      double kj = 0;
      for (int i = first; i < first + cnt; i++) {
        double s = s0 + sl->pbt * j - ((double)i + 0.5) * sl->dy * sl->tb, v[5];
        int rc = path_eval(pf, s, v);
        if (rc) return rc;
        kj += v[0];
        cb += 1.0 / v[1], cs += 1.0 / v[2], ca += 1.0 / v[3];
        cf += v[4] > 0 ? 1.0 / v[4] : (double)GD_INF;
      }
      sm->pair_k[j] = kj * sl->dy * scale;
      k += kj;
    }
    sm->contact_length = loaded * sl->dy / sl->cb;
    if (pf) {
      sm->k = k * sl->dy * scale;
      sm->k_bending = cb * sl->dy * scale;
      sm->k_shear = cs * sl->dy * scale;
      sm->k_axial = ca * sl->dy * scale;
      sm->k_fillet = cf * sl->dy * scale;
      sm->k_hertz = loaded * pf->kh * sl->dy * scale;
    } else {
      for (int j = 0; j < GD_MESH_MAX_PAIRS; j++) sm->pair_k[j] = (double)GD_NAN;
      sm->k_bending = sm->k_shear = sm->k_axial = sm->k_fillet = sm->k_hertz = (double)GD_NAN;
    }
  }
  return GD_OK;
}

/* ------------------------------------------------------------------ table of k over theta */

static gd_mesh *mesh_alloc(size_t n, double period, gd_error *err) {
  gd_mesh *m = calloc(1, sizeof *m);
  if (m) {
    m->n = n;
    m->period = period;
    m->step = period / (double)n;
    m->k = calloc(n + 1, sizeof *m->k);
    m->k2 = calloc(n + 1, sizeof *m->k2);
    m->sample = calloc(n, sizeof *m->sample);
  }
  if (!m || !m->k || !m->k2 || !m->sample) {
    gd_mesh_free(m);
    gdi_fail(err, GD_ENOMEM, "mesh: no memory for %zu positions", n);
    return NULL;
  }
  return m;
}

/* node values from the samples, the periodic spline, and the statistics */
static int table_finish(gd_mesh *m, gd_error *err) {
  double sum = 0;
  m->k_min = (double)GD_INF, m->k_max = -(double)GD_INF;
  for (size_t i = 0; i < m->n; i++) {
    double k = m->sample[i].k;
    m->k[i] = k;
    sum += k;
    if (k < m->k_min) m->k_min = k;
    if (k > m->k_max) m->k_max = k;
  }
  m->k[m->n] = m->k[0];
  m->k_mean = sum / (double)m->n;
  if (!m->cubic) return GD_OK;
  double *x = malloc((m->n + 1) * sizeof *x);
  if (!x) GD_FAIL(err, GD_ENOMEM, "mesh: no memory");
  for (size_t i = 0; i <= m->n; i++) x[i] = m->step * (double)i;
  gdi_gsl_errors_off();
  int rc = spline_second(gsl_interp_cspline_periodic, x, m->k, m->n + 1, m->k2);
  free(x);
  if (rc) GD_FAIL(err, rc, "mesh: periodic spline of k_m failed");
  return GD_OK;
}

/* ------------------------------------------------------------------ CSV table */

/* the checks of a mesh table beyond its numbers (of a file, lines its lines read; of arrays,
   n + 1): every k > 0, at least 8 rows, theta1 on the uniform grid from 0 over one period */
static int table_check(const gdi_csv_pairs_spec *sp, const double *th, const double *kk,
                       size_t n, size_t lines, double period, gd_error *err) {
  char msg[256];
  for (size_t i = 0; i < n; i++)
    if (!(kk[i] > 0)) {
      snprintf(msg, sizeof msg, "k = %g N/m; every stiffness must be > 0", kk[i]);
      return gdi_table_fail(err, sp, i + 2, msg);
    }
  if (n < 8) {
    snprintf(msg, sizeof msg, "%zu rows; at least 8 are needed", n);
    return gdi_table_fail(err, sp, lines, msg);
  }
  /* uniform grid from 0 over one period, last point before the period (periodic) */
  for (size_t i = 0; i < n; i++) {
    double want = period * (double)i / (double)n;
    if (fabs(th[i] - want) > 1e-9 * period) {
      snprintf(msg, sizeof msg,
               "theta1 = %.17g rad; the grid must be uniform from 0 over one mesh period "
               "2 pi/z1 = %.17g rad, i.e. %.17g here (last point < period)",
               th[i], period, want);
      return gdi_table_fail(err, sp, i + 2, msg);
    }
  }
  return GD_OK;
}

int gdi_mesh_table_parse(const char *text, size_t len, const char *name, double period,
                         double **theta_out, double **k_out, size_t *n_out, gd_error *err) {
  *theta_out = *k_out = NULL;
  *n_out = 0;
  const gdi_csv_pairs_spec sp = {name, "mesh.table", "theta1[rad],k[N/m]", "theta1", "k", 0};
  double *th, *kk;
  size_t n, lines;
  int rc = gdi_csv_pairs_parse(text, len, &sp, &th, &kk, &n, &lines, err);
  if (!rc) rc = table_check(&sp, th, kk, n, lines, period, err);
  if (rc) {
    free(th);
    free(kk);
    return rc;
  }
  *theta_out = th, *k_out = kk, *n_out = n;
  return GD_OK;
}

int gdi_mesh_table_arrays(const double *theta, const double *k, size_t n, double period,
                          double **theta_out, double **k_out, gd_error *err) {
  const gdi_csv_pairs_spec sp = {"mesh table (arrays)", "mesh.table", "", "theta1", "k", 1};
  int rc = gdi_table_arrays(&sp, theta, k, n, theta_out, k_out, err);
  if (!rc) rc = table_check(&sp, *theta_out, *k_out, n, n + 1, period, err);
  if (rc) {
    free(*theta_out);
    free(*k_out);
    *theta_out = *k_out = NULL;
  }
  return rc;
}

/* read the table file named by c->mesh.table, relative to the case file's directory */
static int table_read(const gd_case *c, double period, double **th, double **k, size_t *n,
                      gd_error *err) {
  char path[2 * GD_PATH_MAX + 2];
  char *buf;
  size_t len;
  int rc = gdi_case_file_read(c, "mesh.table", c->mesh.table, &buf, &len, path, sizeof path, err);
  if (rc) return rc;
  rc = gdi_mesh_table_parse(buf, len, path, period, th, k, n, err);
  free(buf);
  return rc;
}

/* ------------------------------------------------------------------ create */

static int check_counts(const gd_case *c, gd_error *err) {
  char where[GD_PATH_MAX + 64];
  if (c->mesh.slices < 1)
    GD_FAIL(err, GD_ERANGE, "%s: must be >= 1, got %d",
            gd_case_where(c, "mesh.slices", where, sizeof where), c->mesh.slices);
  if (c->mesh.positions < 8)
    GD_FAIL(err, GD_ERANGE, "%s: must be >= 8, got %d",
            gd_case_where(c, "mesh.positions", where, sizeof where), c->mesh.positions);
  if (!(c->mesh.stiffness_scale > 0) || !isfinite(c->mesh.stiffness_scale))
    GD_FAIL(err, GD_ERANGE, "%s: must be > 0, got %g",
            gd_case_where(c, "mesh.stiffness_scale", where, sizeof where),
            c->mesh.stiffness_scale);
  return GD_OK;
}

/* the potential-energy table of case c (scale applied) */
static gd_mesh *build_pe(const gd_case *c, const gd_geometry *g, const gdi_mesh_opts *o,
                         double scale, gd_error *err) {
  char where[GD_PATH_MAX + 64];
  gdi_pem_tooth_def d[2];
  gdi_mesh_tooth_defs(c, &d[0], &d[1]);
  gdi_pem_tooth *t = malloc(2 * sizeof *t);
  if (!t) {
    gdi_fail(err, GD_ENOMEM, "mesh: no memory");
    return NULL;
  }
  static const char *const gkey[2] = {"gear1", "gear2"};
  for (int i = 0; i < 2; i++) {
    gd_error e = gdi_error_child(err); /* its message is prefixed below; warnings pass */
    int rc = gdi_pem_tooth_init(&t[i], &d[i], &e);
    if (rc) {
      /* the tooth module names its input; prefix the gear */
      char key[64];
      snprintf(key, sizeof key, "%s.%s", gkey[i],
               strstr(e.msg, "tip_radius_coef") ? "tip_radius_coef" : "teeth");
      gdi_fail(err, rc, "%s: %s", gd_case_where(c, key, where, sizeof where), e.msg);
      free(t);
      return NULL;
    }
    /* the Sainsot fit used outside its range is a warning, not a refusal (doc/geardyn.1,
       DIAGNOSTICS) */
    for (int k = 0; k < 4 && c->mesh.fillet_foundation; k++)
      if (t[i].sainsot_out & (1u << k))
        gdi_warn(err,
                 "%s: fillet-foundation coefficient %s = %.4g of %s lies outside the range "
                 "%.4g..%.4g of the Sainsot et al. (2004) fit (h_fi = r_f/r_int = %.3g, "
                 "theta_f = %.4g rad)",
                 gd_case_where(c, i ? "gear2.bore_radius" : "gear1.bore_radius", where,
                               sizeof where),
                 gdi_pem_sainsot_name[k], t[i].sainsot[k], gkey[i],
                 gdi_pem_sainsot_range[k][0], gdi_pem_sainsot_range[k][1], t[i].h_fi,
                 t[i].theta_f);
  }
  /* the path of contact and the slicing */
  slicing sl = {.n = c->mesh.slices,
                .dy = g->face_width / c->mesh.slices,
                .tb = tan(g->base_helix_angle),
                .cb = cos(g->base_helix_angle),
                .s_a = g->path_start,
                .s_e = g->path_end,
                .pbt = g->transverse_base_pitch,
                .rb1 = t[0].rb};
  sl.pairs = (int)floor((g->path_of_contact + g->face_advance) / sl.pbt) + 1;
  if (sl.pairs > GD_MESH_MAX_PAIRS) {
    free(t);
    gdi_fail(err, GD_EGEOMETRY,
             "%s: %d tooth pairs in contact at once; at most %d are supported",
             gd_case_where(c, "pair.face_width", where, sizeof where), sl.pairs,
             GD_MESH_MAX_PAIRS);
    return NULL;
  }
  path_fn pf = {.t1 = &t[0], .t2 = &t[1], .n1n2 = g->line_of_action_length, .s_a = sl.s_a,
                .s_e = sl.s_e, .kh = gdi_pem_hertz(t[0].E, t[0].def.poisson_ratio)};
  gd_mesh *m = NULL;
  int rc = path_build(&pf, o ? (size_t)o->s_nodes : GDI_MESH_S_NODES, err);
  if (!rc) {
    /* the lowest contact points of both teeth must be on their active flanks */
    double k;
    if (gdi_mesh_pair_unit(&t[0], &t[1], pf.n1n2, sl.s_a, &k, NULL) ||
        gdi_mesh_pair_unit(&t[0], &t[1], pf.n1n2, sl.s_e, &k, NULL))
      rc = gdi_fail(err, GD_EGEOMETRY,
                    "%s: the path of contact reaches below the form circle of a tooth "
                    "(tip interference); reduce the addendum or change the profile shifts",
                    gd_case_where(c, "gear2.addendum_coef", where, sizeof where));
  }
  if (!rc) m = mesh_alloc((size_t)c->mesh.positions, g->mesh_angle_period, err);
  if (m) {
    m->model = GD_MESH_POTENTIAL_ENERGY;
    m->pairs = sl.pairs;
    m->cubic = sl.tb > 0;
    rc = slice_positions(m, &sl, &pf, scale);
    if (rc) gdi_fail(err, rc, "mesh: contact below the active flank");
    if (!rc) rc = table_finish(m, err);
    if (rc) {
      gd_mesh_free(m);
      m = NULL;
    }
  }
  path_free(&pf);
  free(t);
  return m;
}

gd_mesh *gdi_mesh_create_opts(const gd_case *c, const gd_geometry *g, const gdi_mesh_opts *o,
                              gd_error *err) {
  if (!c || !g) {
    gdi_fail(err, GD_EINVAL, "gd_mesh_create: NULL argument");
    return NULL;
  }
  if (check_counts(c, err)) return NULL;
  double scale = c->mesh.stiffness_scale;
  if (c->mesh.model == GD_MESH_POTENTIAL_ENERGY) return build_pe(c, g, o, scale, err);

  /* constant and table: the contact geometry of the slicing, stiffness from elsewhere */
  slicing sl = {.n = c->mesh.slices, .dy = g->face_width / c->mesh.slices,
                .tb = tan(g->base_helix_angle), .cb = cos(g->base_helix_angle),
                .s_a = g->path_start, .s_e = g->path_end, .pbt = g->transverse_base_pitch,
                .rb1 = g->gear[0].base_radius};
  sl.pairs = (int)floor((g->path_of_contact + g->face_advance) / sl.pbt) + 1;
  if (sl.pairs > GD_MESH_MAX_PAIRS) sl.pairs = GD_MESH_MAX_PAIRS;
  gd_mesh *m = NULL;
  if (c->mesh.model == GD_MESH_CONSTANT) {
    double k = c->mesh.stiffness;
    if (GD_IS_AUTO(k)) {
      /* auto: the potential-energy mean of the same case */
      gd_mesh *pe = build_pe(c, g, o, 1.0, err);
      if (!pe) return NULL;
      k = pe->k_mean;
      gd_mesh_free(pe);
    } else if (!(k > 0) || !isfinite(k)) {
      char where[GD_PATH_MAX + 64];
      gdi_fail(err, GD_ERANGE, "%s: must be > 0 N/m, got %g",
               gd_case_where(c, "mesh.stiffness", where, sizeof where), k);
      return NULL;
    }
    m = mesh_alloc((size_t)c->mesh.positions, g->mesh_angle_period, err);
    if (!m) return NULL;
    slice_positions(m, &sl, NULL, scale);
    for (size_t i = 0; i < m->n; i++) m->sample[i].k = k * scale;
  } else if (c->mesh.model == GD_MESH_TABLE) {
    double *th, *kk;
    size_t n;
    if (o && o->table_n > 0) {
      n = o->table_n;
      if (gdi_mesh_table_arrays(o->table_theta, o->table_k, n, g->mesh_angle_period, &th, &kk,
                                err))
        return NULL;
    } else if (table_read(c, g->mesh_angle_period, &th, &kk, &n, err)) {
      return NULL;
    }
    m = mesh_alloc(n, g->mesh_angle_period, err);
    if (m) {
      slice_positions(m, &sl, NULL, scale);
      for (size_t i = 0; i < n; i++) m->sample[i].theta1 = th[i], m->sample[i].k = kk[i] * scale;
    }
    free(th);
    free(kk);
    if (!m) return NULL;
  } else {
    gdi_fail(err, GD_EINVAL, "mesh.model: unknown value %d", (int)c->mesh.model);
    return NULL;
  }
  m->model = c->mesh.model;
  m->pairs = sl.pairs;
  m->cubic = sl.tb > 0;
  if (table_finish(m, err)) {
    gd_mesh_free(m);
    return NULL;
  }
  return m;
}

gd_mesh *gd_mesh_create(const gd_case *c, const gd_geometry *g, gd_error *err) {
  return gdi_mesh_create_opts(c, g, NULL, err);
}

void gd_mesh_free(gd_mesh *m) {
  if (!m) return;
  free(m->k);
  free(m->k2);
  free(m->sample);
  free(m);
}

double gd_mesh_stiffness(const gd_mesh *m, double theta1) {
  /* reduce into [0, period), index by floor */
  double t = fmod(theta1, m->period);
  if (t < 0) t += m->period;
  double u = t / m->step;
  if (!(u < (double)m->n)) u = 0; /* t rounded up to the period */
  if (m->cubic) return spline_eval(m->k, m->k2, m->step, m->n, u);
  size_t i = (size_t)u;
  double b = u - (double)i;
  return m->k[i] + b * (m->k[i + 1] - m->k[i]);
}

size_t gd_mesh_positions(const gd_mesh *m) { return m->n; }

int gdi_mesh_interpolant(const gd_mesh *m, const double **k, const double **k2) {
  *k = m->k;
  *k2 = m->cubic ? m->k2 : NULL;
  return m->cubic;
}

int gd_mesh_pairs(const gd_mesh *m) { return m->pairs; }

int gd_mesh_sample_at(const gd_mesh *m, size_t i, gd_mesh_sample *out) {
  if (!m || i >= m->n) return GD_ERANGE;
  *out = m->sample[i];
  return GD_OK;
}

void gd_mesh_stats(const gd_mesh *m, double *k_min, double *k_mean, double *k_max) {
  if (k_min) *k_min = m->k_min;
  if (k_mean) *k_mean = m->k_mean;
  if (k_max) *k_max = m->k_max;
}
