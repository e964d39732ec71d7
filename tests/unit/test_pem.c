/* SPDX-License-Identifier: GPL-3.0-or-later */
/* test_pem.c: tooth compliances against adaptive quadrature, fillet geometry, error paths */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <gsl/gsl_deriv.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include "gd_test.h"
#include "pem.h"

/* the seed pair's teeth (the values the paper leaves out: doc/paper-reproduction.md) */
static gdi_pem_tooth_def seed_tooth(int gear, gd_root_model root, bool fillet, int nq) {
  gdi_pem_tooth_def d = {.teeth = gear == 1 ? 54 : 21,
                         .normal_module = 7e-3,
                         .pressure_angle = 20.0 * M_PI / 180.0,
                         .helix_angle = 15.0 * M_PI / 180.0,
                         .profile_shift = 0,
                         .rack_addendum = 1.25,
                         .rack_tip_radius = 0.38,
                         .bore_radius = gear == 1 ? 0.075 : 0.027,
                         .youngs_modulus = 206e9,
                         .poisson_ratio = 0.3,
                         .root_model = root,
                         .fillet_foundation = fillet,
                         .quadrature_points = nq};
  return d;
}

/* ---- independent integrands: Yang & Lin / Tian in the angle alpha, per unit width
   (doc/mesh-stiffness.md §1) ---- */
typedef struct integ {
  const gdi_pem_tooth *t;
  double a1, a2, E, nu;
  int which; /* 0 bending, 1 shear, 2 axial */
  double yc, xc;
} integ;

static double involute_integrand(double al, void *p) {
  const integ *q = p;
  double a2 = q->a2, h = sin(al) + (a2 - al) * cos(al), g = (a2 - al) * cos(al);
  if (q->which == 0) {
    double m = 1.0 + cos(q->a1) * ((a2 - al) * sin(al) - cos(al));
    return 3.0 * m * m * g / (2.0 * q->E * h * h * h);
  }
  if (q->which == 1) return 1.2 * (1.0 + q->nu) * g * cos(q->a1) * cos(q->a1) / (q->E * h);
  return g * sin(q->a1) * sin(q->a1) / (2.0 * q->E * h);
}

/* y of the fillet as a function of gamma, differentiated numerically below */
static double fillet_y(double g, void *p) {
  const integ *q = p;
  double x, y, dx, dy;
  gdi_pem_fillet_point(q->t, g, &x, &y, &dx, &dy);
  return y;
}

static double fillet_integrand(double g, void *p) {
  const integ *q = p;
  double x, y, dx, dy, dyn, abserr;
  gdi_pem_fillet_point(q->t, g, &x, &y, &dx, &dy);
  gsl_function F = {fillet_y, p};
  gsl_deriv_central(&F, g, 1e-4, &dyn, &abserr);
  double G = q->E / (2.0 * (1.0 + q->nu));
  if (q->which == 0) {
    double m = cos(q->a1) * (q->yc - y) - q->xc * sin(q->a1);
    return m * m / (q->E * (2.0 / 3.0) * x * x * x) * (-dyn);
  }
  if (q->which == 1) return 1.2 * cos(q->a1) * cos(q->a1) / (G * 2.0 * x) * (-dyn);
  return sin(q->a1) * sin(q->a1) / (q->E * 2.0 * x) * (-dyn);
}

static double rect_integrand(double y, void *p) {
  const integ *q = p;
  double hr = q->t->rect_half, G = q->E / (2.0 * (1.0 + q->nu));
  if (q->which == 0) {
    double m = cos(q->a1) * (q->yc - y) - q->xc * sin(q->a1);
    return m * m / (q->E * (2.0 / 3.0) * hr * hr * hr);
  }
  if (q->which == 1) return 1.2 * cos(q->a1) * cos(q->a1) / (G * 2.0 * hr);
  return sin(q->a1) * sin(q->a1) / (q->E * 2.0 * hr);
}

static gsl_integration_workspace *ws;

static double qags(double (*f)(double, void *), void *p, double a, double b) {
  gsl_function F = {f, p};
  double r, e;
  int st = gsl_integration_qags(&F, a, b, 0.0, 1e-13, 1000, ws, &r, &e);
  if (st != GSL_SUCCESS && st != GSL_EROUND) fprintf(stderr, "qags status %d\n", st);
  return r;
}

/* reference compliance of component `which` by adaptive quadrature of the original integrals */
static double reference(const gdi_pem_tooth *t, double a1, int which) {
  integ q = {.t = t, .a1 = a1, .a2 = t->alpha2, .E = t->E, .nu = t->def.poisson_ratio,
             .which = which};
  q.yc = t->rb * (cos(a1) + (a1 + t->alpha2) * sin(a1));
  q.xc = t->rb * ((a1 + t->alpha2) * cos(a1) - sin(a1));
  double c = qags(involute_integrand, &q, -a1, -t->tau_min);
  if (t->def.root_model == GD_ROOT_MA2014)
    c += qags(fillet_integrand, &q, t->alpha_t, 0.5 * M_PI);
  else if (t->rf < t->rb)
    c += qags(rect_integrand, &q, t->rf, t->rb * cos(t->alpha2));
  return c;
}

/* the contact range of a tooth of the seed pair: from just above its lowest point to the tip */
static double tip_alpha1(const gdi_pem_tooth *t, double ra) {
  return sqrt(ra * ra / (t->rb * t->rb) - 1.0) - t->alpha2;
}

/* each compliance against qags of its integral, over the whole flank */
static void test_against_qags(void) {
  const double ra[2] = {0.2026672, 0.0830928}; /* tip radii of the seed pair */
  for (int gear = 1; gear <= 2; gear++)
    for (int root = 0; root < 2; root++) {
      gdi_pem_tooth t;
      gdi_pem_tooth_def d = seed_tooth(gear, root ? GD_ROOT_SIMPLE : GD_ROOT_MA2014, true, 32);
      GD_CHECK_STATUS(gdi_pem_tooth_init(&t, &d, NULL), GD_OK);
      double lo = t.tau_min + 0.02, hi = tip_alpha1(&t, ra[gear - 1]);
      double worst = 0;
      for (int k = 0; k <= 6; k++) {
        double a1 = lo + (hi - lo) * k / 6.0;
        gdi_pem_compliance c;
        GD_CHECK_STATUS(gdi_pem_tooth_compliance(&t, a1, &c), GD_OK);
        double ref[3] = {reference(&t, a1, 0), reference(&t, a1, 1), reference(&t, a1, 2)};
        double got[3] = {c.bending, c.shear, c.axial};
        /* 32-point Gauss-Legendre on smooth integrands over one (involute) or two (fillet)
           segments: exact to rounding (test_quadrature_order shows ~1e-15 by n = 24); qags
           asked for 1e-13; the numerical derivative in the fillet reference is good to
           ~1e-11 relative (central difference, step 1e-4 rad, error ~h^4 f^(5) estimated by GSL) */
        for (int w = 0; w < 3; w++) {
          /* the axial term vanishes at the pitch point: compare against the shear scale */
          double scale = w == 2 ? ref[1] : ref[w];
          GD_CHECK_CLOSE(got[w], ref[w], 0, 1e-10 * scale);
          double e = fabs(got[w] - ref[w]) / scale;
          if (e > worst) worst = e;
        }
        /* the foundation term against Sainsot et al.'s formula written out here */
        double yc = t.rb * (cos(a1) + (a1 + t.alpha2) * sin(a1));
        double xc = t.rb * ((a1 + t.alpha2) * cos(a1) - sin(a1));
        double uf = yc - xc * tan(a1) - t.rf, q = uf / (2.0 * t.rf * t.theta_f);
        double kf = cos(a1) * cos(a1) / t.E *
                    (t.sainsot[0] * q * q + t.sainsot[1] * q +
                     t.sainsot[2] * (1.0 + t.sainsot[3] * tan(a1) * tan(a1)));
        GD_CHECK_CLOSE(c.fillet, kf, 1e-13, 0);
      }
      printf("gear %d root %s: worst relative difference to qags %.2e\n", gear,
             root ? "simple" : "ma2014", worst);
    }
}

/* Gauss-Legendre error falls faster than any power of n: measured order between doublings */
static void test_quadrature_order(void) {
  gdi_pem_tooth_def d = seed_tooth(2, GD_ROOT_MA2014, false, 128);
  gdi_pem_tooth ref;
  GD_CHECK_STATUS(gdi_pem_tooth_init(&ref, &d, NULL), GD_OK);
  double a1 = tip_alpha1(&ref, 0.0830928) - 0.01;
  gdi_pem_compliance cr;
  gdi_pem_tooth_compliance(&ref, a1, &cr);
  double err[4];
  const int n[4] = {3, 6, 12, 24};
  for (int k = 0; k < 4; k++) {
    d.quadrature_points = n[k];
    gdi_pem_tooth t;
    GD_CHECK_STATUS(gdi_pem_tooth_init(&t, &d, NULL), GD_OK);
    gdi_pem_compliance c;
    gdi_pem_tooth_compliance(&t, a1, &c);
    err[k] = fabs(c.bending - cr.bending) / cr.bending + 1e-17;
    printf("quadrature n = %2d: relative bending error %.3e\n", n[k], err[k]);
  }
  /* exponential convergence: each doubling gains more than a 4th-order rule would (16x),
     until rounding (~1e-15) is reached */
  double order1 = log(err[0] / err[1]) / log(2.0), order2 = log(err[1] / err[2]) / log(2.0);
  printf("observed orders: %.1f, %.1f\n", order1, order2);
  GD_CHECK(order1 > 4.0);
  GD_CHECK(order2 > order1);
  GD_CHECK(err[3] < 1e-13);
}

/* fillet geometry: root circle, junction with the involute, envelope of the rack tip circle */
static void test_fillet_geometry(void) {
  for (int gear = 1; gear <= 3; gear++) {
    gdi_pem_tooth_def d = seed_tooth(gear == 3 ? 2 : gear, GD_ROOT_MA2014, false, 16);
    if (gear == 3) { /* a spur gear with a profile shift and a non-full-radius rack tip */
      d.teeth = 19;
      d.helix_angle = 0;
      d.profile_shift = 0.3;
      d.rack_tip_radius = 0.2;
    }
    gdi_pem_tooth t;
    GD_CHECK_STATUS(gdi_pem_tooth_init(&t, &d, NULL), GD_OK);
    double x, y, dx, dy;
    /* gamma = pi/2: on the root circle, tangent to it, at the half angle theta_f */
    gdi_pem_fillet_point(&t, 0.5 * M_PI, &x, &y, &dx, &dy);
    GD_CHECK_CLOSE(hypot(x, y), t.rf, 1e-13, 0);
    GD_CHECK_CLOSE(atan2(x, y), t.theta_f, 1e-12, 0);
    GD_CHECK_CLOSE((x * dx + y * dy) / (hypot(x, y) * hypot(dx, dy)), 0.0, 0, 1e-9);
    /* gamma = alpha_t: on the form circle, on the involute at tau_c, with the same tangent */
    gdi_pem_fillet_point(&t, t.alpha_t, &x, &y, &dx, &dy);
    double xi, yi, dyi;
    gdi_pem_involute_point(&t, t.tau_c, &xi, &yi, &dyi);
    GD_CHECK_CLOSE(hypot(x, y), t.rc, 1e-12, 0);
    GD_CHECK_CLOSE(x, xi, 1e-10, 0);
    GD_CHECK_CLOSE(y, yi, 1e-12, 0);
    /* involute tangent: dx/dtau = -r_b (tau + alpha2) sin tau */
    double u = t.tau_c + t.alpha2, dxi = -t.rb * u * sin(t.tau_c);
    GD_CHECK_CLOSE(dx / dy, dxi / dyi, 1e-8, 1e-10);
    /* the involute's polar angle at r_c is alpha2 - inv(alpha_c) */
    double ac = acos(t.rb / t.rc);
    GD_CHECK_CLOSE(atan2(x, y), t.alpha2 - (tan(ac) - ac), 1e-10, 0);
    /* envelope: at every gamma the tangent is normal to the radius of the rack tip circle,
       whose centre is the rack point traced in the gear frame (rotation by -phi) */
    for (int k = 1; k < 8; k++) {
      double g = t.alpha_t + (0.5 * M_PI - t.alpha_t) * k / 8.0;
      gdi_pem_fillet_point(&t, g, &x, &y, &dx, &dy);
      double phi = (t.fb + t.fa / tan(g)) / t.r;
      double cx0 = t.fb - t.r * phi, cy0 = t.r - t.fa; /* centre at rack position phi */
      double cx = cx0 * cos(phi) + cy0 * sin(phi), cy = -cx0 * sin(phi) + cy0 * cos(phi);
      GD_CHECK_CLOSE(hypot(x - cx, y - cy), t.rho, 1e-11, 0);
      GD_CHECK_CLOSE(((x - cx) * dx + (y - cy) * dy) / (t.rho * hypot(dx, dy)), 0.0, 0, 1e-10);
      GD_CHECK(dy < 0); /* height falls monotonically towards the root */
    }
    /* the rack tip circle is tangent to the rack flank and to the tip line */
    double at = t.alpha_t, h = d.rack_addendum * d.normal_module;
    double cxr = t.fb, cyr = t.r - t.fa; /* centred position, gear frame = rack frame */
    double flank = (cxr - 0.25 * M_PI * t.mt - (t.r + d.profile_shift * d.normal_module - cyr) *
                              tan(at)) * cos(at);
    GD_CHECK_CLOSE(flank, t.rho, 1e-12, 1e-15);
    GD_CHECK_CLOSE(cyr - t.rho, t.r + d.profile_shift * d.normal_module - h, 1e-13, 0);
  }
  /* theta_f of a spur tooth, x = 0, against the closed form of doc/mesh-stiffness.md §1 with
     ha* = hf* of the rack */
  gdi_pem_tooth_def d = seed_tooth(2, GD_ROOT_MA2014, false, 8);
  d.helix_angle = 0;
  gdi_pem_tooth t;
  gdi_pem_tooth_init(&t, &d, NULL);
  double a0 = d.pressure_angle;
  double th = (0.5 * M_PI + 2.0 * tan(a0) * (1.25 - 0.38) + 2.0 * 0.38 / cos(a0)) / 21.0;
  GD_CHECK_CLOSE(t.theta_f, th, 1e-14, 0);
}

/* closed forms: Hertz, the simple model's rectangle and cut-off, Sainsot coefficients */
static void test_closed_forms(void) {
  GD_CHECK_CLOSE(gdi_pem_hertz(206e9, 0.3), M_PI * 206e9 / (4.0 * 0.91), 1e-15, 0);
  gdi_pem_tooth t1, t2;
  gdi_pem_tooth_def d1 = seed_tooth(1, GD_ROOT_SIMPLE, true, 32);
  gdi_pem_tooth_def d2 = seed_tooth(2, GD_ROOT_SIMPLE, true, 32);
  GD_CHECK_STATUS(gdi_pem_tooth_init(&t1, &d1, NULL), GD_OK);
  GD_CHECK_STATUS(gdi_pem_tooth_init(&t2, &d2, NULL), GD_OK);
  /* doc/mesh-stiffness.md §6: gear 1 has r_f > r_b (cut-off branch), gear 2 r_f < r_b
     (rectangle) */
  GD_CHECK_CLOSE(t1.rb, 0.1830997, 0, 1e-7);
  GD_CHECK_CLOSE(t1.rf, 0.1869172, 0, 1e-7);
  GD_CHECK_CLOSE(t2.rb, 0.0712055, 0, 1e-7);
  GD_CHECK_CLOSE(t2.rf, 0.0673428, 0, 1e-7);
  GD_CHECK(t1.rect_length == 0 && t1.alpha3 < t1.alpha2);
  GD_CHECK(t2.rect_length > 0);
  /* the involute point at -alpha3 has radius r_f */
  double x, y, dy;
  gdi_pem_involute_point(&t1, -t1.alpha3, &x, &y, &dy);
  GD_CHECK_CLOSE(hypot(x, y), t1.rf, 1e-13, 0);
  /* Sainsot coefficients of the seed with its bore radii (75 and 27 mm): inside the fit's
     ranges, and near a hand evaluation with r_int = 0.4 r_f, rounded (doc/mesh-stiffness.md §1) */
  const double want[2][4] = {{6.92, 1.12, 3.63, 0.486}, {6.89, 1.30, 3.17, 0.426}};
  for (int k = 0; k < 4; k++) {
    printf("Sainsot %s: gear 1 %.4f, gear 2 %.4f\n", gdi_pem_sainsot_name[k], t1.sainsot[k],
           t2.sainsot[k]);
    /* the hand figures are rounded and for r_int = 0.4 r_f exactly: agree to a few percent */
    GD_CHECK_CLOSE(t1.sainsot[k], want[0][k], 0.05, 0);
    GD_CHECK_CLOSE(t2.sainsot[k], want[1][k], 0.05, 0);
  }
  GD_CHECK_EQ_INT(t1.sainsot_out, 0);
  GD_CHECK_EQ_INT(t2.sainsot_out, 0);
  /* a tiny bore leaves the fit's range and is flagged */
  d2.bore_radius = 0.005;
  gdi_pem_tooth_init(&t2, &d2, NULL);
  GD_CHECK(t2.sainsot_out != 0);
}

/* refusals: contact below the active profile, undercut with ma2014, bad inputs */
static void test_error_paths(void) {
  gdi_pem_tooth t;
  gdi_pem_tooth_def d = seed_tooth(2, GD_ROOT_MA2014, false, 16);
  GD_CHECK_STATUS(gdi_pem_tooth_init(&t, &d, NULL), GD_OK);
  gdi_pem_compliance c;
  GD_CHECK_STATUS(gdi_pem_tooth_compliance(&t, t.tau_min - 0.01, &c), GD_EGEOMETRY);
  GD_CHECK_STATUS(gdi_pem_tooth_compliance(&t, GD_NAN, &c), GD_EGEOMETRY);
  gd_error err = {0};
  d.teeth = 8; /* undercut by a standard rack */
  GD_CHECK_STATUS(gdi_pem_tooth_init(&t, &d, &err), GD_EGEOMETRY);
  GD_CHECK(strstr(err.msg, "undercut") != NULL);
  d.root_model = GD_ROOT_SIMPLE; /* the simple model accepts it */
  GD_CHECK_STATUS(gdi_pem_tooth_init(&t, &d, NULL), GD_OK);
  d = seed_tooth(2, GD_ROOT_MA2014, false, 16);
  d.rack_tip_radius = 0.9;
  GD_CHECK_STATUS(gdi_pem_tooth_init(&t, &d, &err), GD_EGEOMETRY);
  GD_CHECK(strstr(err.msg, "tip_radius_coef") != NULL);
  d = seed_tooth(2, GD_ROOT_MA2014, false, 0);
  GD_CHECK_STATUS(gdi_pem_tooth_init(&t, &d, NULL), GD_ERANGE);
  d = seed_tooth(2, GD_ROOT_MA2014, false, 16);
  d.poisson_ratio = 0.5;
  GD_CHECK_STATUS(gdi_pem_tooth_init(&t, &d, NULL), GD_ERANGE);
  d = seed_tooth(2, GD_ROOT_MA2014, true, 16);
  d.bore_radius = 0.2;
  GD_CHECK_STATUS(gdi_pem_tooth_init(&t, &d, NULL), GD_ERANGE);
}

int main(void) {
  gsl_set_error_handler_off();
  ws = gsl_integration_workspace_alloc(1000);
  test_fillet_geometry();
  test_against_qags();
  test_quadrature_order();
  test_closed_forms();
  test_error_paths();
  gsl_integration_workspace_free(ws);
  return gd_test_summary();
}
