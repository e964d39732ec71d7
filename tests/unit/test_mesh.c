/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_mesh.c: slicing, tabulation, contact lines, constant/table models, ISO cross-check */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_integration.h>

#include "gd_test.h"
#include "pem.h"

static gd_case seed(void) {
  gd_case c;
  gd_case_default(&c);
  return c;
}

static gd_mesh *build(const gd_case *c, gd_geometry *g, int s_nodes) {
  gd_error err = {0};
  if (gd_geometry_compute(c, g, &err)) {
    fprintf(stderr, "geometry: %s\n", err.msg);
    return NULL;
  }
  gdi_mesh_opts o = {.s_nodes = s_nodes};
  gd_mesh *m = gdi_mesh_create_opts(c, g, s_nodes < 0 ? NULL : &o, &err);
  if (!m) fprintf(stderr, "mesh: %s\n", err.msg);
  return m;
}

/* the seed pair, ISO cross-check, with and without the fillet foundation */
static void test_seed_and_iso(void) {
  gd_case c = seed();
  gd_geometry g;
  double mean[2];
  for (int ff = 0; ff < 2; ff++) {
    c.mesh.fillet_foundation = ff;
    gd_mesh *m = build(&c, &g, -1);
    GD_CHECK(m != NULL);
    if (!m) return;
    double lo, hi;
    gd_mesh_stats(m, &lo, &mean[ff], &hi);
    printf("seed pair, fillet %s: k_min %.5e k_mean %.5e k_max %.5e N/m\n", ff ? "on" : "off",
           lo, mean[ff], hi);
    GD_CHECK(lo > 0 && lo <= mean[ff] && mean[ff] <= hi);
    /* tabulated k'(s) against every slice evaluated directly: the natural spline's end
       error O(h^2) touches a few of 1024 nodes, interior O(h^4): 1e-8 is generous */
    gd_mesh *d = build(&c, &g, 0);
    for (size_t i = 0; d && i < gd_mesh_positions(m); i++) {
      gd_mesh_sample a, b;
      gd_mesh_sample_at(m, i, &a);
      gd_mesh_sample_at(d, i, &b);
      GD_CHECK_CLOSE(a.k, b.k, 1e-8, 0);
      GD_CHECK_CLOSE(a.k_bending, b.k_bending, 1e-8, 0);
      GD_CHECK_EQ_INT(a.pairs_in_contact, b.pairs_in_contact);
    }
    gd_mesh_free(d);
    /* every component alone is stiffer than the mesh */
    for (size_t i = 0; i < gd_mesh_positions(m); i++) {
      gd_mesh_sample s;
      gd_mesh_sample_at(m, i, &s);
      GD_CHECK(s.k < s.k_bending && s.k < s.k_shear && s.k < s.k_axial && s.k < s.k_hertz &&
               s.k < s.k_fillet);
      double sum = 0;
      for (int j = 0; j < gd_mesh_pairs(m); j++) sum += s.pair_k[j] > 0 ? s.pair_k[j] : 0;
      GD_CHECK_CLOSE(sum, s.k, 1e-13, 0);
    }
    gd_mesh_free(m);
  }
  /* ISO 6336-1 at the mean drive torque (T_m + T_f at the reference circle) */
  gd_iso6336 iso;
  double ft = (c.drive.mean_torque + c.drive.floating_torque) / g.gear[0].reference_radius;
  GD_CHECK_STATUS(gd_iso6336_compute(&c, &g, ft, &iso, NULL), GD_OK);
  printf("ISO c_gamma_alpha b = %.4e N/m; PEM/ISO: %.3f with fillet, %.3f without\n",
         iso.mean_mesh_stiffness, mean[1] / iso.mean_mesh_stiffness,
         mean[0] / iso.mean_mesh_stiffness);
  /* the fillet term brings the PEM to ISO's c_gamma (doc/mesh-stiffness.md §5); +-15 % asked */
  GD_CHECK_CLOSE(mean[1], iso.mean_mesh_stiffness, 0.15, 0);
  /* the estimate the paper's case was set up with (doc/mesh-stiffness.md §5): about 4.6e9
     without the fillet and about 2e9 with it */
  GD_CHECK_CLOSE(mean[0], 4.6e9, 0.05, 0);
  GD_CHECK_CLOSE(mean[1], 2.0e9, 0.05, 0);
}

/* exact integral over the face of k'(s) for the continuous face (N -> infinity) */
typedef struct ctx {
  gdi_pem_tooth t[2];
  double n1n2;
} ctx;
static double kunit_fn(double s, void *p) {
  const ctx *q = p;
  double k;
  gdi_mesh_pair_unit(&q->t[0], &q->t[1], q->n1n2, s, &k, NULL);
  return k;
}

/* convergence of k_m with the slice count: midpoint rule of an integrand with jumps (slices
   entering and leaving): first order */
static void test_slice_convergence(void) {
  gd_case c = seed();
  c.mesh.positions = 16;
  gd_geometry g;
  gd_geometry_compute(&c, &g, NULL);
  ctx q;
  gdi_pem_tooth_def d1, d2;
  gdi_mesh_tooth_defs(&c, &d1, &d2);
  gdi_pem_tooth_init(&q.t[0], &d1, NULL);
  gdi_pem_tooth_init(&q.t[1], &d2, NULL);
  q.n1n2 = g.line_of_action_length;
  gsl_integration_workspace *ws = gsl_integration_workspace_alloc(200);
  double exact[16];
  double tb = tan(g.base_helix_angle);
  for (int p = 0; p < 16; p++) {
    double s0 = g.path_start + q.t[0].rb * g.mesh_angle_period * p / 16.0, k = 0;
    for (int j = 0; j < 4; j++) {
      double base = s0 + j * g.transverse_base_pitch;
      double lo = fmax(g.path_start, base - g.face_width * tb), hi = fmin(g.path_end, base);
      if (hi <= lo) continue;
      gsl_function F = {kunit_fn, &q};
      double r, e;
      gsl_integration_qags(&F, lo, hi, 0, 1e-12, 200, ws, &r, &e);
      k += r / tb;
    }
    exact[p] = k;
  }
  gsl_integration_workspace_free(ws);
  const int ns[6] = {25, 50, 100, 200, 400, 800};
  double lx[6], ly[6], lm[6];
  for (int k = 0; k < 6; k++) {
    c.mesh.slices = ns[k];
    gd_mesh *m = build(&c, &g, -1);
    double worst = 0, msum = 0, esum = 0;
    for (int p = 0; p < 16; p++) {
      gd_mesh_sample s;
      gd_mesh_sample_at(m, (size_t)p, &s);
      worst = fmax(worst, fabs(s.k - exact[p]) / exact[p]);
      msum += s.k, esum += exact[p];
    }
    lx[k] = log((double)ns[k]);
    ly[k] = log(worst);
    lm[k] = fabs(msum - esum) / esum;
    printf("slices %4d: max relative error %.3e, error of the mean %.3e\n", ns[k], worst, lm[k]);
    gd_mesh_free(m);
  }
  double c0, c1, cov00, cov01, cov11, sumsq;
  gsl_fit_linear(lx, 1, ly, 1, 6, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  printf("observed order in the slice count: %.2f\n", -c1);
  GD_CHECK(-c1 > 0.7 && -c1 < 1.4);
  /* 100 slices give k_m to within 1 % at the worst position (doc/mesh-stiffness.md §2,
     "Convergence") */
  GD_CHECK(exp(ly[2]) < 1e-2);
}

/* beta = 0: every slice identical, k_m = b sum_j k'(s_0 + j p_bt); double and single contact */
static void test_spur(void) {
  gd_case c = seed();
  c.pair.helix_angle_deg = 0;
  c.mesh.positions = 1000;
  c.mesh.slices = 7;
  gd_geometry g;
  gd_mesh *m = build(&c, &g, -1);
  if (!m) return;
  gdi_pem_tooth t[2];
  gdi_pem_tooth_def d1, d2;
  gdi_mesh_tooth_defs(&c, &d1, &d2);
  gdi_pem_tooth_init(&t[0], &d1, NULL);
  gdi_pem_tooth_init(&t[1], &d2, NULL);
  size_t doubles = 0, first_single = 0;
  double ea = g.transverse_contact_ratio;
  for (size_t i = 0; i < 1000; i++) {
    gd_mesh_sample s;
    gd_mesh_sample_at(m, i, &s);
    double s0 = g.path_start + t[0].rb * s.theta1, k = 0;
    for (int j = 0; j < 3; j++) {
      double sj = s0 + j * g.transverse_base_pitch, ku;
      if (sj < g.path_start || sj > g.path_end) continue;
      gdi_mesh_pair_unit(&t[0], &t[1], g.line_of_action_length, sj, &ku, NULL);
      k += ku * g.face_width;
    }
    /* the s table: O(h^4) inside, but the natural end condition leaves an O(h^2) error in
       the last intervals, which spur contact at s_A, s_E samples directly (~2e-8 seen) */
    GD_CHECK_CLOSE(s.k, k, 1e-7, 0);
    doubles += s.pairs_in_contact == 2;
    if (s.pairs_in_contact == 1 && !first_single) first_single = i;
    GD_CHECK(s.pairs_in_contact == 1 || s.pairs_in_contact == 2);
    GD_CHECK_CLOSE(s.contact_length, s.pairs_in_contact * g.face_width, 1e-12, 0);
  }
  /* double contact for a fraction eps_alpha - 1 of the period, from its start (roll
     r_b1 theta1 = (eps_alpha - 1) p_bt); single for 2 - eps_alpha; one position of slack */
  printf("spur: double-contact fraction %.4f (eps_alpha - 1 = %.4f), single from %.4f\n",
         doubles / 1000.0, ea - 1, first_single / 1000.0);
  GD_CHECK_CLOSE(doubles / 1000.0, ea - 1, 0, 1.0 / 1000.0);
  GD_CHECK_CLOSE(first_single / 1000.0, ea - 1, 0, 1.0 / 1000.0);
  /* one slice or seven: identical */
  c.mesh.slices = 1;
  gd_mesh *m1 = build(&c, &g, 0); /* direct evaluation: components exact, not interpolated */
  for (size_t i = 0; m1 && i < 1000; i++) {
    gd_mesh_sample a, b;
    gd_mesh_sample_at(m, i, &a);
    gd_mesh_sample_at(m1, i, &b);
    GD_CHECK_CLOSE(a.k, b.k, 1e-7, 0);
    /* one slice, single contact: the components are exactly in series */
    if (b.pairs_in_contact == 1 && !c.mesh.fillet_foundation) {
      double inv = 1 / b.k_bending + 1 / b.k_shear + 1 / b.k_axial + 1 / b.k_hertz;
      GD_CHECK_CLOSE(1 / b.k, inv, 1e-13, 0);
    }
  }
  /* spur k_m jumps: linear interpolation between nodes, no overshoot */
  double h = g.mesh_angle_period / 1000;
  for (size_t i = 0; i < 999; i++) {
    double mid = gd_mesh_stiffness(m, (i + 0.5) * h);
    gd_mesh_sample a, b;
    gd_mesh_sample_at(m, i, &a);
    gd_mesh_sample_at(m, i + 1, &b);
    GD_CHECK(mid >= fmin(a.k, b.k) - 1e-6 * a.k && mid <= fmax(a.k, b.k) + 1e-6 * a.k);
  }
  gd_mesh_free(m);
  gd_mesh_free(m1);
  /* a tiny helix angle: the spur values, except at the nodes that sit exactly on a jump
     (s_0 = s_A at theta1 = 0 is loaded in the spur case, inclusive, and just unloaded with
     the stagger); the stagger moves the slices by up to g_beta = b tan(beta_b) = 1.6e-9 m,
     i.e. k' by ~g_beta/(10 mm) = 2e-7 relative; the transverse geometry by O(beta^2) */
  gd_case cs = seed();
  cs.pair.helix_angle_deg = 0;
  gd_mesh *ms = build(&cs, &g, -1);
  cs.pair.helix_angle_deg = 1e-6;
  gd_mesh *mt = build(&cs, &g, -1);
  int skipped = 0;
  for (size_t i = 0; ms && mt && i < gd_mesh_positions(ms); i++) {
    gd_mesh_sample a, b;
    gd_mesh_sample_at(ms, i, &a);
    gd_mesh_sample_at(mt, i, &b);
    if (a.pairs_in_contact != b.pairs_in_contact) {
      skipped++;
      continue;
    }
    GD_CHECK_CLOSE(b.k, a.k, 1e-6, 0);
  }
  GD_CHECK(skipped <= 2);
  gd_mesh_free(ms);
  gd_mesh_free(mt);
}

/* contact-line length of one line, as in doc/mesh-stiffness.md §2 */
static double line_length(double s, double ga, double gb, double b, double bb) {
  /* leading end at s from A; plateau min(g_alpha, g_beta) / sin(beta_b) */
  if (s <= 0 || s >= ga + gb) return 0;
  double l = fmin(fmin(s, ga + gb - s), fmin(ga, gb)) / sin(bb);
  return fmin(l, b / cos(bb));
}

static void test_contact_lines(void) {
  gd_case c = seed();
  c.mesh.model = GD_MESH_CONSTANT; /* the geometry only; any stiffness */
  c.mesh.stiffness = 1e9;
  c.mesh.slices = 2000;
  c.mesh.positions = 2048;
  gd_geometry g;
  gd_mesh *m = build(&c, &g, -1);
  if (!m) return;
  double lmin = (double)GD_INF, lmax = 0, lsum = 0, bb = g.base_helix_angle, b = g.face_width;
  double ga = g.path_of_contact, gb = g.face_advance, pbt = g.transverse_base_pitch;
  double dy = b / 2000;
  for (size_t i = 0; i < 2048; i++) {
    gd_mesh_sample s;
    gd_mesh_sample_at(m, i, &s);
    double s0 = pbt * i / 2048.0, exact = 0;
    for (int j = 0; j < 4; j++) exact += line_length(s0 + j * pbt, ga, gb, b, bb);
    /* each of at most 3 lines is quantised to whole slices: +-dy / cos(beta_b) per line */
    GD_CHECK_CLOSE(s.contact_length, exact, 0, 3 * dy / cos(bb) + 1e-12);
    lmin = fmin(lmin, s.contact_length), lmax = fmax(lmax, s.contact_length);
    lsum += s.contact_length;
  }
  double ea = g.transverse_contact_ratio, eb = g.overlap_ratio;
  double na = eb - floor(eb), nr = ea - floor(ea), px = g.axial_pitch;
  double cmin = (na <= 1 - nr ? ea * b - na * nr * px : ea * b - (1 - na) * (1 - nr) * px) / cos(bb);
  printf("contact line: min %.3f mean %.3f max %.3f mm (closed forms %.3f, %.3f)\n", lmin * 1e3,
         lsum / 2048 * 1e3, lmax * 1e3, cmin * 1e3, ea * b / cos(bb) * 1e3);
  /* slice quantisation (3 dy/cos beta_b) plus the sampling of s_0 (2 lines x step/sin) */
  double tol = 3 * dy / cos(bb) + 2 * pbt / 2048 / sin(bb);
  GD_CHECK_CLOSE(lmin, cmin, 0, tol);
  GD_CHECK_CLOSE(lmin, 0.15482, 0, tol + 5e-6);
  GD_CHECK_CLOSE(lmax, 0.17032, 0, tol + 5e-6);
  GD_CHECK_CLOSE(lsum / 2048, ea * b / cos(bb), 0, 3 * dy / cos(bb));
  gd_mesh_sample s;
  gd_mesh_sample_at(m, 5, &s);
  GD_CHECK_CLOSE(s.k, 1e9, 1e-15, 0);
  GD_CHECK(isnan(s.k_bending));
  gd_mesh_free(m);
}

/* gear 2 driving: the same stiffness values over its own period */
static void test_swap(void) {
  gd_case c = seed(), d = seed();
  d.gear1 = c.gear2;
  d.gear2 = c.gear1;
  gd_geometry g1, g2;
  gd_mesh *a = build(&c, &g1, -1), *b = build(&d, &g2, -1);
  if (!a || !b) return;
  double a0, a1, a2, b0, b1, b2, step = 0;
  gd_mesh_stats(a, &a0, &a1, &a2);
  gd_mesh_stats(b, &b0, &b1, &b2);
  GD_CHECK_CLOSE(g2.mesh_angle_period, 2 * M_PI / 21, 1e-15, 0);
  /* the samples fall at other phases of the same periodic curve: extremes may move by the
     largest change between neighbouring samples, the trapezoidal mean by O(step^2) */
  for (size_t i = 0; i + 1 < gd_mesh_positions(a); i++) {
    gd_mesh_sample s, t;
    gd_mesh_sample_at(a, i, &s);
    gd_mesh_sample_at(a, i + 1, &t);
    step = fmax(step, fabs(t.k - s.k));
  }
  printf("swapped: min %.6e/%.6e mean %.9e/%.9e max %.6e/%.6e\n", a0, b0, a1, b1, a2, b2);
  GD_CHECK_CLOSE(b1, a1, 1e-5, 0);
  GD_CHECK_CLOSE(b0, a0, 0, step);
  GD_CHECK_CLOSE(b2, a2, 0, step);
  gd_mesh_free(a);
  gd_mesh_free(b);
}

/* constant, scale, hand, periodic evaluation */
static void test_models(void) {
  gd_case c = seed();
  gd_geometry g;
  gd_mesh *pe = build(&c, &g, -1);
  if (!pe) return;
  double kmean, kmin, kmax;
  gd_mesh_stats(pe, &kmin, &kmean, &kmax);
  /* periodic evaluation: nodes, wrap, negative angles; cubic between nodes within the range
     of the neighbours' variation */
  double P = g.mesh_angle_period;
  size_t n = gd_mesh_positions(pe);
  for (size_t i = 0; i < n; i += 17) {
    gd_mesh_sample s;
    gd_mesh_sample_at(pe, i, &s);
    GD_CHECK_CLOSE(gd_mesh_stiffness(pe, s.theta1), s.k, 1e-14, 0);
    GD_CHECK_CLOSE(gd_mesh_stiffness(pe, s.theta1 + 7 * P), s.k, 1e-9, 0);
    GD_CHECK_CLOSE(gd_mesh_stiffness(pe, s.theta1 - 3 * P), s.k, 1e-9, 0);
  }
  /* the constant model: auto is the potential-energy mean */
  c.mesh.model = GD_MESH_CONSTANT;
  c.mesh.stiffness = GD_AUTO;
  c.mesh.stiffness_scale = 0.5;
  gd_mesh *k = build(&c, &g, -1);
  double c0, c1, c2;
  gd_mesh_stats(k, &c0, &c1, &c2);
  GD_CHECK_CLOSE(c1, 0.5 * kmean, 1e-15, 0);
  GD_CHECK_CLOSE(c0, c2, 0, 0);
  GD_CHECK_CLOSE(gd_mesh_stiffness(k, 0.0123), 0.5 * kmean, 1e-15, 0);
  gd_mesh_free(k);
  /* the scale multiplies the potential-energy model too; the hand changes nothing */
  c = seed();
  c.mesh.stiffness_scale = 0.072;
  c.pair.helix_hand = GD_HAND_LEFT;
  gd_mesh *s = build(&c, &g, -1);
  gd_mesh_stats(s, &c0, &c1, &c2);
  GD_CHECK_CLOSE(c1, 0.072 * kmean, 1e-14, 0);
  GD_CHECK_CLOSE(c0, 0.072 * kmin, 1e-14, 0);
  gd_mesh_free(s);
  /* refusals */
  gd_error err = {0};
  c = seed();
  c.mesh.slices = 0;
  GD_CHECK(gd_mesh_create(&c, &g, &err) == NULL);
  GD_CHECK_EQ_INT(err.code, GD_ERANGE);
  GD_CHECK(strstr(err.msg, "mesh.slices") != NULL);
  c = seed();
  c.mesh.positions = 4;
  GD_CHECK(gd_mesh_create(&c, &g, &err) == NULL);
  GD_CHECK(strstr(err.msg, "mesh.positions") != NULL);
  gd_mesh_free(pe);
}

/* write the table of m in the format of `geardyn stiffness -o` (first two columns) */
static void write_table(const gd_mesh *m, const char *path, const char *extra) {
  FILE *f = fopen(path, "w");
  fprintf(f, "theta1[rad],k[N/m]%s\n", extra ? ",pairs_in_contact[-]" : "");
  for (size_t i = 0; i < gd_mesh_positions(m); i++) {
    gd_mesh_sample s;
    gd_mesh_sample_at(m, i, &s);
    if (extra) fprintf(f, "%.17g,%.17g,%d\n", s.theta1, s.k, s.pairs_in_contact);
    else fprintf(f, "%.17g,%.17g\n", s.theta1, s.k);
  }
  fclose(f);
}

static void test_table(void) {
  gd_case c = seed();
  gd_geometry g;
  gd_mesh *pe = build(&c, &g, -1);
  if (!pe) return;
  const char *path = GD_BINARY_DIR "/test_mesh_table.csv";
  write_table(pe, path, "x");
  c.mesh.model = GD_MESH_TABLE;
  snprintf(c.mesh.table, sizeof c.mesh.table, "%s", path);
  gd_error err = {0};
  gd_mesh *t = gd_mesh_create(&c, &g, &err);
  GD_CHECK(t != NULL);
  if (!t) {
    fprintf(stderr, "%s\n", err.msg);
    return;
  }
  /* %.17g round-trips doubles: the same nodes give the same spline, bit for bit */
  GD_CHECK_EQ_INT(gd_mesh_positions(t), gd_mesh_positions(pe));
  for (size_t i = 0; i < gd_mesh_positions(pe); i++) {
    gd_mesh_sample a;
    gd_mesh_sample_at(pe, i, &a);
    GD_CHECK(gd_mesh_stiffness(t, a.theta1) == gd_mesh_stiffness(pe, a.theta1));
    double mid = a.theta1 + 0.5 * g.mesh_angle_period / gd_mesh_positions(pe);
    GD_CHECK_CLOSE(gd_mesh_stiffness(t, mid), gd_mesh_stiffness(pe, mid), 1e-14, 0);
  }
  gd_mesh_free(t);
  /* malformed tables: code, FILE:LINE and the key */
  struct bad { const char *text; int line; const char *what; } bad[] = {
      {"theta[rad],k[N/m]\n", 1, "header"},
      {"", 1, "empty"},
      {"theta1[rad],k[N/m]\n0,1\n", 2, "at least 8"},
      {"theta1[rad],k[N/m]\n0,1e9\n0.01,1e9\n0.02,-1e9\n", 4, "> 0"},
      {"theta1[rad],k[N/m]\n0,1e9\n0.01,abc\n", 3, "finite numbers"},
      {"theta1[rad],k[N/m]\n0,1e9\n0.01,1e9,5\n", 3, "fields"},
      {"theta1[rad],k[N/m]\n0,nan\n", 2, "finite"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    double *th, *k;
    size_t nr;
    int rc = gdi_mesh_table_parse(bad[i].text, strlen(bad[i].text), "t.csv", 0.1, &th, &k, &nr, &err);
    GD_CHECK_EQ_INT(rc, GD_EFORMAT);
    char want[64];
    snprintf(want, sizeof want, "t.csv:%d: mesh.table: ", bad[i].line);
    GD_CHECK(strstr(err.msg, want) == err.msg);
    GD_CHECK(strstr(err.msg, bad[i].what) != NULL);
    if (strstr(err.msg, want) != err.msg) fprintf(stderr, "got: %s\n", err.msg);
  }
  /* a non-uniform grid of 8 rows: row 5 (line 6) is off */
  char buf[512] = "theta1[rad],k[N/m]\n";
  for (int i = 0; i < 8; i++) {
    char row[64];
    snprintf(row, sizeof row, "%.17g,1e9\n", 0.1 * i / 8 + (i == 4 ? 1e-4 : 0));
    strcat(buf, row);
  }
  double *th, *k;
  size_t nr;
  GD_CHECK_EQ_INT(gdi_mesh_table_parse(buf, strlen(buf), "u.csv", 0.1, &th, &k, &nr, &err),
                  GD_EFORMAT);
  GD_CHECK(strstr(err.msg, "u.csv:6: mesh.table: ") == err.msg && strstr(err.msg, "uniform"));
  /* the period is the case's: a table over another period is refused */
  GD_CHECK_EQ_INT(gdi_mesh_table_parse(buf, strlen(buf), "u.csv", 0.2, &th, &k, &nr, &err),
                  GD_EFORMAT);
  /* a valid one, CRLF line ends and a trailing blank line */
  strcpy(buf, "theta1[rad],k[N/m]\r\n");
  for (int i = 0; i < 8; i++) {
    char row[64];
    snprintf(row, sizeof row, "%.17g, %d\r\n", 0.1 * i / 8, i + 1);
    strcat(buf, row);
  }
  strcat(buf, "\n");
  GD_CHECK_EQ_INT(gdi_mesh_table_parse(buf, strlen(buf), "v.csv", 0.1, &th, &k, &nr, &err), GD_OK);
  GD_CHECK_EQ_INT(nr, 8);
  if (nr == 8) GD_CHECK(k[7] == 8 && th[0] == 0);
  free(th);
  free(k);
  /* a missing file is an I/O error naming the key */
  snprintf(c.mesh.table, sizeof c.mesh.table, "%s", GD_BINARY_DIR "/no-such-table.csv");
  GD_CHECK(gd_mesh_create(&c, &g, &err) == NULL);
  GD_CHECK_EQ_INT(err.code, GD_EIO);
  GD_CHECK(strstr(err.msg, "mesh.table") != NULL);
  remove(path);
  gd_mesh_free(pe);
}

int main(void) {
  gsl_set_error_handler_off();
  test_seed_and_iso();
  test_slice_convergence();
  test_spur();
  test_contact_lines();
  test_swap();
  test_models();
  test_table();
  return gd_test_summary();
}
