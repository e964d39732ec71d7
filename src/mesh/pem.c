/* SPDX-License-Identifier: GPL-3.0-or-later */
/* pem.c: potential-energy compliances of one tooth slice (doc/mesh-stiffness.md §1) */
#include "pem.h"

#include <math.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

/* Sainsot, Velex & Duverger (2004) fit X* = A/th^2 + B h^2 + C h/th + D/th + E h + F
   (rows L*, M*, P*, Q*; the table of doc/mesh-stiffness.md §1, "Fillet foundation") */
static const double sainsot_coef[4][6] = {
    {-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045},
    {60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086},
    {-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236},
    {-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904}};

const char *const gdi_pem_sainsot_name[4] = {"L*", "M*", "P*", "Q*"};
const double gdi_pem_sainsot_range[4][2] = {
    {6.82, 6.94}, {1.08, 3.29}, {2.56, 13.47}, {0.141, 0.62}};

/* segments of the fillet integral: its integrand varies fastest near the root */
enum { FILLET_SEGMENTS = 2 };

double gdi_pem_hertz(double youngs_modulus, double poisson_ratio) {
  return M_PI * youngs_modulus / (4.0 * (1.0 - poisson_ratio * poisson_ratio));
}

void gdi_pem_involute_point(const gdi_pem_tooth *t, double tau, double *x, double *y,
                            double *dy) {
  double st = sin(tau), ct = cos(tau), u = tau + t->alpha2;
  *x = t->rb * (u * ct - st);
  *y = t->rb * (u * st + ct);
  *dy = t->rb * u * ct;
}

void gdi_pem_fillet_point(const gdi_pem_tooth *t, double gamma, double *x, double *y,
                          double *dx, double *dy) {
  /* contact of the rack tip circle: its normal passes through the rolling point, at angle
     gamma to the rolling line; the rack has then moved by r phi */
  double sg = sin(gamma), cg = cos(gamma);
  double phi = (t->fb + t->fa * cg / sg) / t->r;
  double dphi = -t->fa / (t->r * sg * sg);
  double w = t->fa / sg + t->rho;
  double dw = -t->fa * cg / (sg * sg);
  double sp = sin(phi), cp = cos(phi), sgp = sin(gamma - phi), cgp = cos(gamma - phi);
  *x = t->r * sp - w * cgp;
  *y = t->r * cp - w * sgp;
  *dx = t->r * cp * dphi - dw * cgp + w * sgp * (1.0 - dphi);
  *dy = -t->r * sp * dphi - dw * sgp - w * cgp * (1.0 - dphi);
}

/* the fit of one Sainsot coefficient */
static double sainsot_fit(const double c[6], double h, double th) {
  return c[0] / (th * th) + c[1] * h * h + c[2] * h / th + c[3] / th + c[4] * h + c[5];
}

int gdi_pem_tooth_init(gdi_pem_tooth *t, const gdi_pem_tooth_def *d, gd_error *err) {
  memset(t, 0, sizeof *t);
  if (!d) GD_FAIL(err, GD_EINVAL, "pem: no tooth definition");
  t->def = *d;

  /* input ranges */
  if (d->teeth < 3) GD_FAIL(err, GD_ERANGE, "teeth: must be >= 3, got %d", d->teeth);
  if (!(d->normal_module > 0) || !isfinite(d->normal_module))
    GD_FAIL(err, GD_ERANGE, "normal_module: must be > 0 m, got %g", d->normal_module);
  if (!(d->pressure_angle > 0 && d->pressure_angle < 0.5 * M_PI))
    GD_FAIL(err, GD_ERANGE, "pressure_angle: must be in (0, pi/2) rad, got %g",
            d->pressure_angle);
  if (!(fabs(d->helix_angle) < 0.5 * M_PI))
    GD_FAIL(err, GD_ERANGE, "helix_angle: must be in (-pi/2, pi/2) rad, got %g",
            d->helix_angle);
  if (!isfinite(d->profile_shift))
    GD_FAIL(err, GD_ERANGE, "profile_shift: must be finite");
  if (!(d->rack_addendum > 0) || !isfinite(d->rack_addendum))
    GD_FAIL(err, GD_ERANGE, "dedendum_coef: must be > 0, got %g", d->rack_addendum);
  if (!(d->rack_tip_radius >= 0) || !isfinite(d->rack_tip_radius))
    GD_FAIL(err, GD_ERANGE, "tip_radius_coef: must be >= 0, got %g", d->rack_tip_radius);
  if (!(d->youngs_modulus > 0) || !isfinite(d->youngs_modulus))
    GD_FAIL(err, GD_ERANGE, "youngs_modulus: must be > 0 Pa, got %g", d->youngs_modulus);
  if (!(d->poisson_ratio > -1 && d->poisson_ratio < 0.5))
    GD_FAIL(err, GD_ERANGE, "poisson_ratio: must be in (-1, 0.5), got %g", d->poisson_ratio);
  if (d->quadrature_points < 1 || d->quadrature_points > GDI_PEM_MAX_QUAD)
    GD_FAIL(err, GD_ERANGE, "quadrature_points: must be in 1..%d, got %d", GDI_PEM_MAX_QUAD,
            d->quadrature_points);

  /* transverse section of the slice (doc/mesh-stiffness.md §1, §6) */
  double mn = d->normal_module, an = d->pressure_angle, beta = fabs(d->helix_angle);
  t->mt = mn / cos(beta);
  t->alpha_t = atan(tan(an) / cos(beta));
  t->r = 0.5 * d->teeth * t->mt;
  t->rb = t->r * cos(t->alpha_t);
  t->rf = t->r - mn * (d->rack_addendum - d->profile_shift);
  t->alpha2 = M_PI / (2.0 * d->teeth) + 2.0 * d->profile_shift * tan(an) / d->teeth +
              (tan(t->alpha_t) - t->alpha_t);
  t->E = d->youngs_modulus;
  t->G = d->youngs_modulus / (2.0 * (1.0 + d->poisson_ratio));
  if (!(t->rf > 0)) GD_FAIL(err, GD_EGEOMETRY, "root radius %g m is not positive", t->rf);

  /* the generating rack in the transverse plane: flank at alpha_t, tip line hf* m_n below
     its reference line (which is x m_n outside the rolling circle), tip rounding of radius
     rho tangent to both (doc/mesh-stiffness.md, "fillet") */
  double at = t->alpha_t, pt = M_PI * t->mt, h = d->rack_addendum * mn;
  t->rho = d->rack_tip_radius * mn;
  t->fa = h - t->rho - d->profile_shift * mn;
  t->fb = 0.25 * pt + (h - t->rho) * tan(at) + t->rho / cos(at);
  if (t->fb > 0.5 * pt)
    GD_FAIL(err, GD_EGEOMETRY,
            "tip_radius_coef: %g leaves no tip land on the generating rack; at most %g",
            d->rack_tip_radius,
            (0.25 * pt - h * tan(at)) * cos(at) / (1.0 - sin(at)) / mn);
  t->theta_f = t->fb / t->r;

  /* form radius: where the straight flank of the rack stops generating the involute */
  double depth = h - d->profile_shift * mn - t->rho * (1.0 - sin(at));
  double along = t->rb * tan(at) - depth / sin(at);
  t->undercut = along < 0;
  t->rc = sqrt(t->rb * t->rb + along * along);
  t->tau_c = fabs(along) / t->rb - t->alpha2;

  /* Gauss-Legendre nodes on [-1, 1], from GSL's fixed table */
  gdi_gsl_errors_off();
  gsl_integration_glfixed_table *gl = gsl_integration_glfixed_table_alloc((size_t)d->quadrature_points);
  if (!gl) {
    GD_FAIL(err, GD_ENOMEM, "pem: no memory for the quadrature table");
  }
  t->nq = d->quadrature_points;
  for (int i = 0; i < t->nq; i++)
    gsl_integration_glfixed_point(-1.0, 1.0, (size_t)i, &t->gl_x[i], &t->gl_w[i], gl);
  gsl_integration_glfixed_table_free(gl);

  /* root model: lower end of the involute and the part of the tooth below it */
  if (d->root_model == GD_ROOT_MA2014) {
    if (t->undercut || t->fa <= 0)
      GD_FAIL(err, GD_EGEOMETRY,
              "the rack undercuts the involute (or x > hf* - rho*): root_model ma2014 does "
              "not model undercut teeth; use mesh.root_model simple");
    t->tau_min = t->tau_c;
    /* fillet moments about y = r_f, from the root (gamma = pi/2) to the form circle */
    double m3[3] = {0, 0, 0}, m1 = 0;
    double g0 = at, g1 = 0.5 * M_PI;
    for (int s = 0; s < FILLET_SEGMENTS; s++) {
      double a = g0 + (g1 - g0) * s / FILLET_SEGMENTS;
      double b = g0 + (g1 - g0) * (s + 1) / FILLET_SEGMENTS;
      double half = 0.5 * (b - a), mid = 0.5 * (a + b);
      for (int i = 0; i < t->nq; i++) {
        double x, y, dx, dy;
        gdi_pem_fillet_point(t, mid + half * t->gl_x[i], &x, &y, &dx, &dy);
        /* y decreases with gamma: |dy| = -dy dgamma */
        double wdy = -dy * half * t->gl_w[i], yr = y - t->rf, ix3 = 1.0 / (x * x * x);
        m3[0] += wdy * ix3;
        m3[1] += wdy * yr * ix3;
        m3[2] += wdy * yr * yr * ix3;
        m1 += wdy / x;
      }
    }
    memcpy(t->fillet_m3, m3, sizeof m3);
    t->fillet_m1 = m1;
    double x, y, dx, dy;
    gdi_pem_fillet_point(t, 0.5 * M_PI, &x, &y, &dx, &dy);
    t->y_root = y;
  } else if (d->root_model == GD_ROOT_SIMPLE) {
    if (t->rf < t->rb) {
      /* rectangle between the base circle and the root circle (Chen & Shao type) */
      t->tau_min = -t->alpha2;
      t->rect_length = t->rb * cos(t->alpha2) - t->rf;
      t->rect_half = t->rb * sin(t->alpha2);
      t->y_root = t->rf;
    } else {
      /* involute cut off where its radius equals r_f */
      t->alpha3 = t->alpha2 - sqrt((t->rf / t->rb) * (t->rf / t->rb) - 1.0);
      t->tau_min = -t->alpha3;
      t->y_root = t->rf;
    }
  } else {
    GD_FAIL(err, GD_EINVAL, "root_model: unknown value %d", (int)d->root_model);
  }

  /* Sainsot coefficients: h_fi = r_f / r_int, theta_f the half angle at the root circle */
  t->s_f = 2.0 * t->rf * t->theta_f;
  if (d->fillet_foundation) {
    if (!(d->bore_radius > 0 && d->bore_radius < t->rf))
      GD_FAIL(err, GD_ERANGE, "bore_radius: must be in (0, r_f = %g m), got %g", t->rf,
              d->bore_radius);
    t->h_fi = t->rf / d->bore_radius;
    for (int k = 0; k < 4; k++) {
      t->sainsot[k] = sainsot_fit(sainsot_coef[k], t->h_fi, t->theta_f);
      if (t->sainsot[k] < gdi_pem_sainsot_range[k][0] ||
          t->sainsot[k] > gdi_pem_sainsot_range[k][1])
        t->sainsot_out |= 1u << k;
    }
  }
  return GD_OK;
}

int gdi_pem_tooth_compliance(const gdi_pem_tooth *t, double a1, gdi_pem_compliance *out) {
  if (!(a1 >= t->tau_min - 1e-12) || !isfinite(a1)) return GD_EGEOMETRY;
  if (a1 < t->tau_min) a1 = t->tau_min;

  /* contact point and the arms of the load: M(y) = F [A (y_c - y) - B] */
  double ca = cos(a1), sa = sin(a1), u = a1 + t->alpha2;
  double yc = t->rb * (u * sa + ca), xc = t->rb * (u * ca - sa);
  double A = ca, B = xc * sa;

  /* involute part, tau_min .. a1: int M^2 / x^3 dy and int dy / x */
  double bend = 0, ax = 0;
  double half = 0.5 * (a1 - t->tau_min), mid = 0.5 * (a1 + t->tau_min);
  for (int i = 0; i < t->nq; i++) {
    double x, y, dy;
    gdi_pem_involute_point(t, mid + half * t->gl_x[i], &x, &y, &dy);
    double w = half * t->gl_w[i] * dy, m = A * (yc - y) - B;
    bend += w * m * m / (x * x * x);
    ax += w / x;
  }

  /* part below the involute */
  if (t->def.root_model == GD_ROOT_MA2014) {
    /* fillet from its moments: (A (Y_c - Y) - B)^2 expanded in Y = y - r_f */
    double Y = yc - t->rf;
    const double *m = t->fillet_m3;
    bend += A * A * (Y * Y * m[0] - 2.0 * Y * m[1] + m[2]) - 2.0 * A * B * (Y * m[0] - m[1]) +
            B * B * m[0];
    ax += t->fillet_m1;
  } else if (t->rect_length > 0) {
    /* rectangle of half thickness h_r (closed forms of doc/mesh-stiffness.md §1, `simple`) */
    double d = yc - t->rb * cos(t->alpha2), hr = t->rect_half;
    double p1 = A * (d + t->rect_length) - B, p0 = A * d - B;
    bend += (p1 * p1 * p1 - p0 * p0 * p0) / (3.0 * A * hr * hr * hr);
    ax += t->rect_length / hr;
  }

  /* I = (2/3) x^3 and A = 2 x per unit width; shear factor 1.2 (Tian 2004) */
  out->bending = 1.5 * bend / t->E;
  out->shear = 1.2 * ca * ca * 0.5 * ax / t->G;
  out->axial = sa * sa * 0.5 * ax / t->E;

  /* fillet foundation (Sainsot et al. 2004; doc/mesh-stiffness.md §1) */
  out->fillet = 0;
  if (t->def.fillet_foundation) {
    double uf = yc - xc * tan(a1) - t->rf, q = uf / t->s_f, ta = tan(a1);
    const double *c = t->sainsot;
    out->fillet = ca * ca / t->E * (c[0] * q * q + c[1] * q + c[2] * (1.0 + c[3] * ta * ta));
  }
  return GD_OK;
}
